//! The multi-objective solver: quality on ZDT1, bit-identical runs on any pool and any
//! `Parallelism`, checkpoint and resume, constraints, failures and validation.

use std::convert::Infallible;

use pso::{
    Config, Mopso, MopsoConfig, MopsoGeneration, MopsoObserver, MopsoResult, MultiFitness,
    Objectives, Parallelism, PsoError, hypervolume,
};

use crate::common::{Failure, on_threads};

/// ZDT1 (Zitzler, Deb and Thiele 2000) in `n` variables over `[0, 1]^n`: the front is
/// `f_2 = 1 − √f_1`, of hypervolume 2/3 against (1, 1).
pub(crate) fn zdt1(x: &[f64]) -> [f64; 2] {
    let f1 = x[0];
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
    [f1, g * (1.0 - (f1 / g).sqrt())]
}

/// BNH (Binh and Korn 1997; Deb's book): two objectives, two constraints over [0, 5] × [0, 3].
struct Bnh;

impl MultiFitness for Bnh {
    type Error = Infallible;
    fn objective_count(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64]) -> Result<(), Infallible> {
        f[0] = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
        f[1] = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
        Ok(())
    }
    fn constraint_count(&self) -> usize {
        2
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), Infallible> {
        g[0] = (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0;
        g[1] = 7.7 - (x[0] - 8.0).powi(2) - (x[1] + 3.0).powi(2);
        Ok(())
    }
}

/// ZDT1 whose evaluations fail (NaN for `x_0 < 0.1`, `Err` for `x_0 > 0.9`).
struct Failing;

impl MultiFitness for Failing {
    type Error = Failure;
    fn objective_count(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64]) -> Result<(), Failure> {
        if x[0] > 0.9 {
            return Err(Failure("diverged"));
        }
        let [f1, f2] = zdt1(x);
        f[0] = if x[0] < 0.1 { f64::NAN } else { f1 };
        f[1] = f2;
        Ok(())
    }
}

/// `[0, 1]^dimension` with velocity bounds of half the range (the crate's default, a tenth,
/// converges more slowly on the ZDT problems).
fn config(dimension: usize, swarm: usize, generations: usize, seed: u64) -> Config {
    Config::builder(vec![(0.0, 1.0); dimension])
        .velocity_fraction(0.5)
        .swarm_size(swarm)
        .max_generations(generations)
        .seed(seed)
        .build()
        .unwrap()
}

fn zdt1_config(parallelism: Parallelism) -> MopsoConfig {
    let config = Config::builder(vec![(0.0, 1.0); 30])
        .swarm_size(40)
        .max_generations(60)
        .seed(3)
        .batch_size(3)
        .parallelism(parallelism)
        .build()
        .unwrap();
    MopsoConfig::new(config, 40).unwrap()
}

/// The bits of everything a result holds.
fn bits(result: &MopsoResult) -> Vec<u64> {
    let mut out = vec![
        result.generations as u64,
        result.evaluations as u64,
        result.failed_evaluations as u64,
    ];
    for s in &result.front {
        out.extend(s.position.iter().map(|v| v.to_bits()));
        out.extend(s.objectives.iter().map(|v| v.to_bits()));
        out.extend(s.constraints.iter().map(|v| v.to_bits()));
        out.push(s.violation.to_bits());
    }
    out
}

/// Archive sizes, evaluations, and the archive's objectives' bits, every generation.
#[derive(Debug, Default, PartialEq)]
struct Trace {
    sizes: Vec<usize>,
    evaluations: Vec<usize>,
    archives: Vec<Vec<u64>>,
    positions: Vec<Vec<u64>>,
}

impl MopsoObserver for Trace {
    fn observe_generation(&mut self, g: &MopsoGeneration<'_>) {
        self.sizes.push(g.archive_size);
        self.evaluations.push(g.evaluations);
        self.archives.push(
            g.archive_objectives()
                .flatten()
                .map(|v| v.to_bits())
                .collect(),
        );
        self.positions
            .push(g.positions().flatten().map(|v| v.to_bits()).collect());
    }
}

#[test]
fn zdt1_reaches_the_front() {
    // 100 particles, 100 archive members, 150 generations: 15 100 evaluations.
    let mopso = Mopso::new(MopsoConfig::new(config(30, 100, 150, 1), 100).unwrap());
    let mut trace = Trace::default();
    let result = mopso.run(&zdt1, &mut trace).unwrap();
    assert_eq!(result.evaluations, 100 * 151);
    assert_eq!(result.generations, 150);
    assert_eq!(result.failed_evaluations, 0);
    assert_eq!(result.front.len(), 100);
    assert_eq!(trace.sizes.len(), 151);
    assert_eq!(trace.evaluations.last(), Some(&15_100));
    let hv = result.hypervolume(&[1.0, 1.0]).unwrap();
    assert!(hv > 0.6, "hypervolume {hv}");
    // Seeded regression: the exact value of this run, 0.6508681484281053 (the true front's
    // is 2/3; 100 points on it reach about 0.662). The update uses no fused multiply-add and
    // ZDT1 only `sqrt`, so every instruction set gives these bits.
    assert_eq!(
        hv.to_bits(),
        4_604_037_718_646_732_695,
        "hypervolume {hv:?}"
    );
    // The front is sorted and mutually non-dominated.
    for pair in result.front.windows(2) {
        assert!(pair[0].objectives[0] <= pair[1].objectives[0]);
        assert!(pair[0].objectives[1] > pair[1].objectives[1]);
    }
}

#[test]
fn runs_are_bit_identical_on_any_pool_and_parallelism() {
    let run = |parallelism: Parallelism, threads: usize| {
        on_threads(threads, || {
            let mut trace = Trace::default();
            let result = Mopso::new(zdt1_config(parallelism))
                .run(&zdt1, &mut trace)
                .unwrap();
            (bits(&result), trace)
        })
    };
    let reference = run(Parallelism::Serial, 1);
    for parallelism in [
        Parallelism::Serial,
        Parallelism::Parallel,
        Parallelism::Auto,
    ] {
        for threads in [1, 2] {
            assert!(
                run(parallelism, threads) == reference,
                "{parallelism:?} on {threads} threads"
            );
        }
    }
}

/// ZDT1 made costly (a spin of about 20 µs per evaluation), so that `Parallelism::Auto` goes
/// to a pool of two threads.
fn slow_zdt1(x: &[f64]) -> [f64; 2] {
    let start = std::time::Instant::now();
    while start.elapsed() < std::time::Duration::from_micros(20) {
        std::hint::spin_loop();
    }
    zdt1(x)
}

#[test]
fn auto_goes_parallel_for_a_costly_problem_with_the_same_bits() {
    /// Which generations went to the pool.
    #[derive(Default)]
    struct Paths(Vec<bool>, Trace);
    impl MopsoObserver for Paths {
        fn observe_generation(&mut self, g: &MopsoGeneration<'_>) {
            self.0.push(g.parallel);
            self.1.observe_generation(g);
        }
    }
    let config = |parallelism| {
        let config = Config::builder(vec![(0.0, 1.0); 30])
            .swarm_size(24)
            .max_generations(8)
            .seed(9)
            .parallelism(parallelism)
            .build()
            .unwrap();
        MopsoConfig::new(config, 24).unwrap()
    };
    let run = |parallelism| {
        on_threads(2, || {
            let mut paths = Paths::default();
            let result = Mopso::new(config(parallelism))
                .run(&slow_zdt1, &mut paths)
                .unwrap();
            (bits(&result), paths)
        })
    };
    let (auto, auto_paths) = run(Parallelism::Auto);
    let (serial, serial_paths) = run(Parallelism::Serial);
    assert_eq!(auto, serial);
    assert_eq!(auto_paths.1, serial_paths.1);
    // Generation 0 has no measurement yet and runs serially; every later one costs about
    // 24 · 20 µs, far above the threshold.
    assert!(!auto_paths.0[0]);
    assert!(auto_paths.0[1..].iter().all(|p| *p), "{:?}", auto_paths.0);
    assert!(serial_paths.0.iter().all(|p| !*p));
}

/// Keeps the state after generation `at`.
#[cfg(feature = "serde")]
struct Keep {
    at: usize,
    state: Option<pso::MopsoState>,
}

#[cfg(feature = "serde")]
impl MopsoObserver for Keep {
    fn observe_state(&mut self, state: &pso::MopsoState) {
        if state.generation() == self.at {
            self.state = Some(state.clone());
        }
    }
}

#[cfg(feature = "serde")]
#[test]
fn checkpoint_and_resume_is_the_uninterrupted_run() {
    for (config, at) in [
        (zdt1_config(Parallelism::Auto), 17),
        (zdt1_config(Parallelism::Serial), 0),
    ] {
        let mopso = Mopso::new(config);
        let mut observers = (Trace::default(), Keep { at, state: None });
        let full = mopso.run(&zdt1, &mut observers).unwrap();
        let (full_trace, keep) = observers;
        let state = keep.state.unwrap();
        let json = serde_json::to_string(&state).unwrap();
        let restored: pso::MopsoState = serde_json::from_str(&json).unwrap();
        assert_eq!(serde_json::to_string(&restored).unwrap(), json);
        let mut trace = Trace::default();
        let resumed = on_threads(2, || mopso.resume(restored, &zdt1, &mut trace)).unwrap();
        assert_eq!(bits(&resumed), bits(&full));
        assert_eq!(trace.archives[..], full_trace.archives[at + 1..]);
        assert_eq!(trace.positions[..], full_trace.positions[at + 1..]);
    }
}

#[cfg(feature = "serde")]
#[test]
fn corrupted_checkpoints_are_typed_errors() {
    let mopso = Mopso::new(zdt1_config(Parallelism::Serial));
    let mut keep = Keep { at: 5, state: None };
    mopso.run(&zdt1, &mut keep).unwrap();
    let json = serde_json::to_value(keep.state.unwrap()).unwrap();
    let corrupt = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut value = json.clone();
        edit(&mut value);
        serde_json::from_value::<pso::MopsoState>(value)
            .unwrap_err()
            .to_string()
    };
    let message = corrupt(&|v| v["positions"].as_array_mut().unwrap().truncate(3));
    assert!(message.contains("checkpoint is invalid"), "{message}");
    let message = corrupt(&|v| v["generation"] = 60.into());
    assert!(message.contains("checkpoint is invalid"), "{message}");
    let message = corrupt(&|v| v["archive_objectives"][0] = f64::NAN.to_bits().into());
    assert!(message.contains("checkpoint is invalid"), "{message}");
    let message = corrupt(&|v| v["format"] = 99.into());
    assert!(message.contains("format"), "{message}");
    // A state of another configuration or problem.
    let state: pso::MopsoState = serde_json::from_value(json.clone()).unwrap();
    let other = Mopso::new(
        MopsoConfig::new(zdt1_config(Parallelism::Serial).config().clone(), 41).unwrap(),
    );
    assert_eq!(
        other.resume(state.clone(), &zdt1, &mut ()).unwrap_err(),
        PsoError::CheckpointMismatch {
            field: "archive_size"
        }
    );
    let three = |x: &[f64]| [x[0], x[1], x[2]];
    assert_eq!(
        mopso.resume(state, &three, &mut ()).unwrap_err(),
        PsoError::CheckpointObjectives {
            saved: 2,
            problem: 3
        }
    );
}

#[test]
fn constrained_fronts_are_feasible() {
    let config = Config::builder([(0.0, 5.0), (0.0, 3.0)])
        .swarm_size(50)
        .max_generations(100)
        .seed(8)
        .build()
        .unwrap();
    let mut trace = Trace::default();
    let result = Mopso::new(MopsoConfig::new(config, 50).unwrap())
        .run(&Bnh, &mut trace)
        .unwrap();
    assert!(result.front.len() > 20, "{} solutions", result.front.len());
    let mut g = [0.0; 2];
    for s in &result.front {
        assert!(s.feasible(), "{s:?}");
        Bnh.constraints(&s.position, &mut g).unwrap();
        assert!(g.iter().all(|g| *g <= 0.0), "{s:?}");
        assert_eq!(s.constraints, g);
    }
    // BNH's front runs from (0, 50) to (136, 4), of hypervolume about 5 260 against
    // (140, 50) (Deb's book: f1 in [0, 136], f2 in [4, 50]).
    let hv = result.hypervolume(&[140.0, 50.0]).unwrap();
    assert!(hv > 5000.0, "hypervolume {hv}");
}

#[test]
fn an_infeasible_start_becomes_feasible() {
    // Feasible only in a thin band around x_0 = 0.5: the archive starts with the least
    // violating solutions and holds only feasible ones at the end.
    struct Band;
    impl MultiFitness for Band {
        type Error = Infallible;
        fn objective_count(&self) -> usize {
            2
        }
        fn evaluate(&self, x: &[f64], f: &mut [f64]) -> Result<(), Infallible> {
            f.copy_from_slice(&zdt1(x));
            Ok(())
        }
        fn constraint_count(&self) -> usize {
            1
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), Infallible> {
            g[0] = (x[0] - 0.5).abs() - 0.001;
            Ok(())
        }
    }
    let mopso = Mopso::new(MopsoConfig::new(config(5, 20, 80, 2), 20).unwrap());
    let result = mopso.run(&Band, &mut ()).unwrap();
    assert!(!result.front.is_empty());
    assert!(result.front.iter().all(|s| s.feasible()));
    assert!(
        result
            .front
            .iter()
            .all(|s| (s.position[0] - 0.5).abs() <= 0.001)
    );
}

#[test]
fn failed_evaluations_are_counted_and_never_archived() {
    let mopso = Mopso::new(MopsoConfig::new(config(5, 20, 30, 4), 20).unwrap());
    let result = mopso.run(&Failing, &mut ()).unwrap();
    assert!(result.failed_evaluations > 0);
    assert_eq!(result.evaluations, 20 * 31);
    assert!(!result.front.is_empty());
    for s in &result.front {
        assert!((0.1..=0.9).contains(&s.position[0]), "{s:?}");
        assert!(s.objectives.iter().all(|f| f.is_finite()));
    }
    // A closure returning the wrong number of values fails every evaluation.
    let wrong = Objectives::new(2, |x: &[f64]| vec![x[0]]);
    let result = mopso.run(&wrong, &mut ()).unwrap();
    assert_eq!(result.failed_evaluations, 20 * 31);
    assert!(result.front.is_empty());
    assert_eq!(result.hypervolume(&[1.0, 1.0]).unwrap(), 0.0);
}

#[test]
fn closures_and_three_objectives() {
    // DTLZ2 with 3 objectives and 7 variables: the front is the unit sphere's octant,
    // hypervolume 1 − π/6 ≈ 0.476 against (1, 1, 1); this short run reaches about 0.30
    // (crowding distance, which picks the leaders, favours the front's edges in three
    // objectives).
    let dtlz2 = Objectives::new(3, |x: &[f64]| {
        let g: f64 = x[2..].iter().map(|v| (v - 0.5) * (v - 0.5)).sum();
        let (a, b) = (
            x[0] * std::f64::consts::FRAC_PI_2,
            x[1] * std::f64::consts::FRAC_PI_2,
        );
        vec![
            (1.0 + g) * a.cos() * b.cos(),
            (1.0 + g) * a.cos() * b.sin(),
            (1.0 + g) * a.sin(),
        ]
    });
    let mopso = Mopso::new(MopsoConfig::new(config(7, 50, 100, 5), 50).unwrap());
    let result = mopso.run(&dtlz2, &mut ()).unwrap();
    assert_eq!(result.front.len(), 50);
    let hv = result.hypervolume(&[1.0, 1.0, 1.0]).unwrap();
    assert!(hv > 0.25, "hypervolume {hv}");
    let points: Vec<&[f64]> = result
        .front
        .iter()
        .map(|s| s.objectives.as_slice())
        .collect();
    assert_eq!(hypervolume(&points, &[1.0, 1.0, 1.0]).unwrap(), hv);
}

#[test]
fn validation_errors_are_typed() {
    let base = config(2, 10, 10, 0);
    assert_eq!(
        MopsoConfig::new(base.clone(), 0).unwrap_err(),
        PsoError::ZeroArchive
    );
    let target = Config::builder([(0.0, 1.0)])
        .target_fitness(0.0)
        .build()
        .unwrap();
    assert_eq!(
        MopsoConfig::new(target, 10).unwrap_err(),
        PsoError::UnsupportedSetting {
            setting: "target_fitness"
        }
    );
    let stall = Config::builder([(0.0, 1.0)]).stall(5, 0.0).build().unwrap();
    assert_eq!(
        MopsoConfig::new(stall, 10).unwrap_err(),
        PsoError::UnsupportedSetting { setting: "stall" }
    );
    let mopso = Mopso::new(MopsoConfig::new(base, 10).unwrap());
    let none = |_: &[f64]| [0.0f64; 0];
    assert_eq!(
        mopso.run(&none, &mut ()).unwrap_err(),
        PsoError::NoObjectives
    );
    let huge = Objectives::new(usize::MAX, |_: &[f64]| Vec::new());
    assert!(matches!(
        mopso.run(&huge, &mut ()).unwrap_err(),
        PsoError::TooManyObjectives { .. }
    ));
    // Every message says what to do.
    for error in [PsoError::ZeroArchive, PsoError::NoObjectives] {
        assert!(error.to_string().contains("use") || error.to_string().contains("must"));
    }
    // Stepping past G_max.
    let mut state = mopso.start(&zdt1, &mut ()).unwrap();
    for _ in 0..10 {
        mopso.step(&mut state, &zdt1, &mut ()).unwrap();
    }
    assert_eq!(
        mopso.step(&mut state, &zdt1, &mut ()).unwrap_err(),
        PsoError::RunFinished { generation: 10 }
    );
    assert_eq!(state.result(), mopso.run(&zdt1, &mut ()).unwrap());
}

#[cfg(feature = "serde")]
mod fuzz {
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;
    use pso::{Mopso, MopsoState, Parallelism};

    use super::{Keep, zdt1, zdt1_config};

    /// The numeric arrays and counters of a checkpoint.
    const FIELDS: [&str; 16] = [
        "positions",
        "velocities",
        "stream_positions",
        "best_positions",
        "best_objectives",
        "best_violation",
        "archive_positions",
        "archive_objectives",
        "archive_violations",
        "generation",
        "evaluations",
        "failed",
        "objective_count",
        "constraint_count",
        "solver_stream_position",
        "format",
    ];

    fn checkpoint() -> serde_json::Value {
        let mopso = Mopso::new(zdt1_config(Parallelism::Serial));
        let mut keep = Keep {
            at: 50,
            state: None,
        };
        mopso.run(&zdt1, &mut keep).unwrap();
        serde_json::to_value(keep.state.unwrap()).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 64,
            rng_seed: RngSeed::Fixed(0x3500_0035),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        /// A checkpoint with one number replaced by any `u64` (floats: any bit pattern)
        /// deserializes to a typed error or to a state that resumes to the end: never a panic.
        #[test]
        fn corrupted_checkpoints_never_panic(
            field in 0..FIELDS.len(),
            index in any::<prop::sample::Index>(),
            value in prop_oneof![any::<u64>(), Just(f64::NAN.to_bits()), Just(f64::INFINITY.to_bits()), 0u64..4],
        ) {
            let mut json = checkpoint();
            let slot = &mut json[FIELDS[field]];
            match slot.as_array_mut() {
                Some(items) if !items.is_empty() => {
                    let at = index.index(items.len());
                    items[at] = value.into();
                }
                Some(_) => {}
                None => *slot = value.into(),
            }
            if let Ok(state) = serde_json::from_value::<MopsoState>(json) {
                let mopso = Mopso::new(zdt1_config(Parallelism::Serial));
                let _ = mopso.resume(state, &zdt1, &mut ());
            }
        }
    }
}
