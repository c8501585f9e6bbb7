//! The vector kernel: its builds for this CPU's instruction sets (AVX-512 and AVX2 where the
//! CPU has them), its portable build and the scalar lockstep give the same runs bit for bit,
//! for ISMC-RRCF (fixed and adaptive boundary layer), PI-RRCF (both realizations) and PID
//! batches of any size, with and without the actuator and sensor
//! stages, early abandon and divergence; a loop's later runs, which read its signals from a
//! table, match its first; and a tuning gives the same gains on every path.
//! The AVX2 build's blocks (4 to 16 lanes, as the batch needs) are all exercised: batches of
//! 1, 3, 5, 9, 11, 16, 20 and 33 lanes.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scenarios::{
    Actuator, AnyController, ControllerConfig, ControllerKind, Criterion, Cutoff, Evaluator,
    InstructionSet, Pulse, RealizationKind, Run, Scenario, Sensor, SimdPath, Sinusoid,
    SwitchingKind, TuneSettings, TuningFitness, Uncertainty, Waveform,
};

/// Every f64 of the runs, bit for bit (Debug prints each float's shortest round-trip form).
fn bits(runs: &[Run]) -> String {
    format!("{runs:?}")
}

/// Scalar, portable, AVX2 and AVX-512 (each where the CPU has it, else the portable build).
const PATHS: [SimdPath; 4] = [
    SimdPath::Scalar,
    SimdPath::Portable,
    SimdPath::Force(InstructionSet::Avx2),
    SimdPath::Force(InstructionSet::Avx512),
];

/// The runs of `gains` on `scenario` by each path of [`PATHS`].
fn runs_by_path(
    scenario: &Scenario,
    gains: &[Vec<f64>],
    cutoffs: &[Option<Cutoff>],
) -> [(SimdPath, Vec<Run>); 4] {
    PATHS.map(|path| {
        let evaluator = scenario.evaluator().unwrap().with_simd(path);
        let mut controllers: Vec<AnyController> = gains
            .iter()
            .map(|g| evaluator.controller(g).unwrap())
            .collect();
        let expected = InstructionSet::of(path, gains.len());
        assert_eq!(
            evaluator.closed_loop().vector_path(&controllers, cutoffs),
            expected,
            "{path:?} runs on the kernel it names"
        );
        (path, evaluator.evaluate_lockstep(&mut controllers, cutoffs))
    })
}

fn assert_paths_agree(
    scenario: &Scenario,
    gains: &[Vec<f64>],
    cutoffs: &[Option<Cutoff>],
    what: &str,
) {
    let [(_, scalar), rest @ ..] = runs_by_path(scenario, gains, cutoffs);
    assert_eq!(scalar.len(), gains.len());
    for (path, runs) in rest {
        assert_eq!(
            bits(&runs),
            bits(&scalar),
            "{what}: {path:?} against the scalar lockstep"
        );
    }
}

/// `n` gain vectors drawn in `controller`'s search box (seeded).
fn draws(kind: ControllerKind, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let bounds = kind.search_bounds();
    (0..n)
        .map(|_| {
            bounds
                .iter()
                .map(|b| rng.random_range(b.lower..=b.upper))
                .collect()
        })
        .collect()
}

fn short(mut scenario: Scenario, horizon: f64) -> Scenario {
    scenario.simulation.horizon = horizon;
    scenario
}

/// The paper's loop, disturbed, and a lab's: ±2 V at 500 V/s, noise and quantization, ΔN.
/// The paper's disturbance starts at 12 s, past these runs, so theirs is its pulse and
/// sinusoid moved into them.
fn settings() -> Vec<(&'static str, Scenario)> {
    let paper = short(Scenario::paper(), 12.0);
    let mut disturbed = paper.clone();
    disturbed.disturbed = true;
    let mut d = Waveform::paper_disturbance();
    d.pulses[0] = Pulse {
        start: 4.0,
        end: Some(5.0),
        ..d.pulses[0]
    };
    d.sinusoids[0].start = 8.0;
    disturbed.disturbance = d;
    let mut lab = disturbed.clone();
    lab.actuator = Actuator {
        rate_limit: 500.0,
        ..Actuator::symmetric(2.0).unwrap()
    };
    lab.sensor = Sensor {
        noise: 1e-3,
        quantization: 1e-4,
        seed: 5,
        ..Sensor::IDEAL
    };
    lab.uncertainty = Uncertainty {
        output: 0.05,
        ..Uncertainty::default()
    };
    vec![("paper", paper), ("disturbed", disturbed), ("lab", lab)]
}

fn with_controller(scenario: &Scenario, config: ControllerConfig) -> Scenario {
    let mut s = scenario.clone();
    s.controller = config;
    s
}

#[test]
fn ismc_rrcf_batches_of_every_size_are_bit_identical_on_every_path() {
    for (name, scenario) in settings() {
        for (n, seed) in [(1, 1), (3, 2), (5, 4), (9, 5), (16, 6), (20, 3), (33, 7)] {
            let mut gains = draws(ControllerKind::IsmcRrcf, n, seed);
            gains[0] = vec![42.02, 90.68, 0.89, 0.34, 0.0013];
            let config = ControllerConfig::new(ControllerKind::IsmcRrcf, gains[0].clone());
            assert_paths_agree(&with_controller(&scenario, config), &gains, &[], name);
        }
    }
}

#[test]
fn sign_switching_and_anti_windup_off_are_bit_identical_on_every_path() {
    let (_, lab) = settings().pop().unwrap();
    let gains = draws(ControllerKind::IsmcRrcf, 6, 7);
    let mut sign = ControllerConfig::new(ControllerKind::IsmcRrcf, gains[0].clone());
    sign.switching = Some(SwitchingKind::Sign);
    assert_paths_agree(&with_controller(&lab, sign), &gains, &[], "sign");
    let mut windup = ControllerConfig::new(ControllerKind::IsmcRrcf, gains[0].clone());
    windup.anti_windup = Some(false);
    assert_paths_agree(
        &with_controller(&lab, windup),
        &gains,
        &[],
        "no anti-windup",
    );
}

#[test]
fn abandoned_lanes_leave_the_vector_with_the_same_bits() {
    for (name, scenario) in settings() {
        let gains = draws(ControllerKind::IsmcRrcf, 11, 8);
        let config = ControllerConfig::new(ControllerKind::IsmcRrcf, gains[0].clone());
        let scenario = with_controller(&scenario, config);
        // The full costs, then cutoffs between them: about half the lanes stop early, at
        // different periods; one lane without a cutoff.
        let [(_, full), ..] = runs_by_path(&scenario, &gains, &[]);
        let mut costs: Vec<f64> = full.iter().map(|r| r.metrics.ise).collect();
        costs.sort_by(f64::total_cmp);
        let median = costs[costs.len() / 2];
        let cutoffs: Vec<Option<Cutoff>> = (0..gains.len())
            .map(|j| {
                (j != 3)
                    .then(|| Cutoff::new(Criterion::Ise, median * (0.5 + 0.1 * j as f64)).unwrap())
            })
            .collect();
        let [(_, scalar), ..] = runs_by_path(&scenario, &gains, &cutoffs);
        let abandoned = scalar.iter().filter(|r| !r.outcome.is_completed()).count();
        assert!(
            (2..gains.len()).contains(&abandoned),
            "{name}: {abandoned} abandoned"
        );
        assert_paths_agree(&scenario, &gains, &cutoffs, name);
    }
}

#[test]
fn pid_batches_with_diverging_lanes_are_bit_identical_on_every_path() {
    for (name, scenario) in settings() {
        let mut gains = draws(ControllerKind::Pid, 9, 9);
        // These drive x out of its domain in the paper's loop: the lanes leave mid-run.
        gains[2] = vec![500.0, 10_000.0, 5.0];
        gains[6] = vec![480.0, 9_000.0, 4.0];
        let config = ControllerConfig::new(ControllerKind::Pid, gains[0].clone());
        let scenario = with_controller(&scenario, config);
        if name == "paper" {
            let [(_, scalar), ..] = runs_by_path(&scenario, &gains, &[]);
            assert!(
                scalar.iter().any(|r| !r.outcome.is_completed()),
                "a PID lane diverges"
            );
        }
        assert_paths_agree(&scenario, &gains, &[], name);
    }
}

#[test]
fn adaptive_boundary_layer_batches_are_bit_identical_on_every_path() {
    for (name, scenario) in settings() {
        for (n, seed) in [(1, 11), (7, 12), (17, 13)] {
            let mut gains = draws(ControllerKind::IsmcRrcfAdaptive, n, seed);
            // The paper's gains with Δ's steady state ξ/λ = 0.05, its fixed Δ.
            gains[0] = vec![42.02, 90.68, 0.89, 0.34, 0.0013, 1813.6];
            let mut config =
                ControllerConfig::new(ControllerKind::IsmcRrcfAdaptive, gains[0].clone());
            // Δ(0) away from the steady states, so that every lane's Δ moves.
            config.boundary_layer = Some(0.2);
            assert_paths_agree(&with_controller(&scenario, config), &gains, &[], name);
        }
    }
}

#[test]
fn pi_rrcf_batches_of_both_realizations_are_bit_identical_on_every_path() {
    for (name, scenario) in settings() {
        for (realization, tau) in [
            (RealizationKind::Model, None),
            (RealizationKind::Measured, Some(0.02)),
        ] {
            let mut gains = draws(ControllerKind::PiRrcf, 9, 10);
            // The tuned gains, and gains past the edge where the loop loses stability.
            gains[0] = vec![8.6, 8669.0];
            gains[4] = vec![50.0, 20_000.0];
            let mut config = ControllerConfig::new(ControllerKind::PiRrcf, gains[0].clone());
            config.realization = Some(realization);
            config.tau = tau;
            let scenario = with_controller(&scenario, config);
            if name == "paper" && realization == RealizationKind::Model {
                let [(_, scalar), ..] = runs_by_path(&scenario, &gains, &[]);
                assert!(
                    scalar.iter().any(|r| !r.outcome.is_completed()),
                    "a PI-RRCF lane diverges"
                );
            }
            assert_paths_agree(&scenario, &gains, &[], &format!("{name}, {realization:?}"));
        }
    }
}

#[test]
fn batches_without_a_vector_form_or_too_small_for_auto_run_on_the_scalar_lockstep() {
    let scenario = short(Scenario::paper(), 1.0);
    let evaluator: Evaluator = scenario.evaluator().unwrap().with_simd(SimdPath::Portable);
    let model = scenario.model().unwrap();
    let ismc = ControllerConfig::new(
        ControllerKind::IsmcRrcf,
        vec![42.02, 90.68, 0.89, 0.34, 0.0013],
    );
    let pid = ControllerConfig::new(ControllerKind::Pid, vec![200.0, 200.0, 0.0]);
    let pi = ControllerConfig::new(ControllerKind::PiRrcf, vec![8.6, 8669.0]);
    let mut measured = pi.clone();
    measured.realization = Some(RealizationKind::Measured);
    let adaptive = ControllerConfig::new(
        ControllerKind::IsmcRrcfAdaptive,
        ControllerKind::IsmcRrcfAdaptive
            .search_bounds()
            .iter()
            .map(|b| b.upper)
            .collect(),
    );
    let vector_path = |controllers: &[AnyController], cutoffs: &[Option<Cutoff>]| {
        evaluator.closed_loop().vector_path(controllers, cutoffs)
    };
    let mixed = [ismc.build(model).unwrap(), pid.build(model).unwrap()];
    assert_eq!(vector_path(&mixed, &[]), None);
    // A batch shares its kind of boundary layer.
    assert_eq!(
        vector_path(&[adaptive.build(model).unwrap()], &[]),
        Some(InstructionSet::Portable)
    );
    let layers = [ismc.build(model).unwrap(), adaptive.build(model).unwrap()];
    assert_eq!(vector_path(&layers, &[]), None);
    // PI-RRCF lanes share their realization.
    assert_eq!(
        vector_path(&[pi.build(model).unwrap()], &[]),
        Some(InstructionSet::Portable)
    );
    let realizations = [pi.build(model).unwrap(), measured.build(model).unwrap()];
    assert_eq!(vector_path(&realizations, &[]), None);
    let two = [
        Some(Cutoff::new(Criterion::Ise, 1.0).unwrap()),
        Some(Cutoff::new(Criterion::Iae, 1.0).unwrap()),
    ];
    let both = [ismc.build(model).unwrap(), ismc.build(model).unwrap()];
    assert_eq!(vector_path(&both, &two), None);
    assert_eq!(
        vector_path(&both, &two[..1]),
        Some(InstructionSet::Portable)
    );
    // Auto: batches of `auto_min_lanes` or more on the preferred instruction set, smaller
    // ones on the scalar lockstep.
    let auto = evaluator.clone().with_simd(SimdPath::Auto);
    let min = InstructionSet::preferred().auto_min_lanes();
    let lanes = |n: usize| vec![ismc.build(model).unwrap(); n];
    assert_eq!(auto.closed_loop().vector_path(&lanes(min - 1), &[]), None);
    for n in [min, 16, 33] {
        assert_eq!(
            auto.closed_loop().vector_path(&lanes(n), &[]),
            Some(InstructionSet::preferred())
        );
    }
}

#[test]
fn avx2_blocks_are_the_fewest_of_at_most_16_lanes_each_of_whole_vectors_no_wider_than_needed() {
    for (lanes, block) in [
        (1, 4),
        (4, 4),
        (5, 8),
        (10, 12),
        (16, 16),
        (17, 12),
        (20, 12),
    ] {
        assert_eq!(InstructionSet::Avx2.block(lanes), block, "{lanes} lanes");
    }
    for lanes in 1..=200 {
        let block = InstructionSet::Avx2.block(lanes);
        assert!([4, 8, 12, 16].contains(&block), "{lanes} lanes: {block}");
        let blocks = lanes.div_ceil(block);
        assert_eq!(
            blocks,
            lanes.div_ceil(16),
            "{lanes} lanes: {blocks} blocks of {block}"
        );
        // One vector fewer per block would not hold the lanes.
        assert!(
            (block - 4) * blocks < lanes,
            "{lanes} lanes: {blocks} of {block}"
        );
    }
}

#[test]
fn later_runs_of_a_loop_read_its_signals_from_the_table_with_the_same_bits() {
    // The vector kernel evaluates r(t) and d(t) itself on a loop's first lockstep and reads
    // them from the loop's table on later ones: with three substeps a period and a
    // disturbance that changes within the run (a pulse, a ramp and a sinusoid), the lab
    // loop's runs stay those of the scalar lockstep, run after run.
    let (_, mut lab) = settings().pop().unwrap();
    lab.simulation.substeps = 3;
    lab.simulation.horizon = 6.0;
    lab.disturbance = Waveform {
        table: vec![[3.0, 0.0], [4.0, -0.1]],
        pulses: vec![Pulse {
            value: 0.2,
            start: 1.0,
            end: Some(2.0),
        }],
        sinusoids: vec![Sinusoid {
            amplitude: 0.05,
            angular_frequency: 3.0,
            phase: 0.0,
            start: 2.5,
            end: None,
            include_end: false,
        }],
        ..Waveform::default()
    };
    let gains = draws(ControllerKind::IsmcRrcf, 9, 11);
    let lab = with_controller(
        &lab,
        ControllerConfig::new(ControllerKind::IsmcRrcf, gains[0].clone()),
    );
    let runs = |evaluator: &Evaluator| {
        let mut controllers: Vec<AnyController> = gains
            .iter()
            .map(|g| evaluator.controller(g).unwrap())
            .collect();
        bits(&evaluator.evaluate_lockstep(&mut controllers, &[]))
    };
    let scalar = runs(&lab.evaluator().unwrap().with_simd(SimdPath::Scalar));
    for path in &PATHS[1..] {
        let evaluator = lab.evaluator().unwrap().with_simd(*path);
        for run in 0..3 {
            assert_eq!(runs(&evaluator), scalar, "{path:?}, run {run}");
        }
    }
}

#[test]
fn a_tuning_finds_the_same_gains_on_every_path() {
    let mut scenario = short(Scenario::paper(), 4.0);
    scenario.disturbed = true;
    let settings = TuneSettings {
        particles: 12,
        generations: 6,
        batch_size: 6,
        ..TuneSettings::default()
    };
    let results = PATHS.map(|path| {
        let evaluator = scenario.evaluator().unwrap().with_simd(path);
        let fitness = TuningFitness::new(evaluator, settings.criterion);
        let result = scenarios::run_swarm(
            ControllerKind::IsmcRrcf,
            &fitness,
            &settings,
            &mut (),
            0,
            || 0,
        )
        .unwrap();
        (
            result.gains.iter().map(|g| g.to_bits()).collect::<Vec<_>>(),
            result.fitness.to_bits(),
            result.evaluations,
        )
    });
    for (path, result) in PATHS.iter().zip(&results) {
        assert_eq!(result, &results[0], "{path:?} against the scalar lockstep");
    }
}

#[test]
fn lanes_whose_output_turns_non_finite_leave_with_the_same_bits_on_every_path() {
    // An output uncertainty of ±f64::MAX makes Δ·√G(x) overflow once x has left 0 far enough:
    // in period 1 some lanes' y is ±∞ (ended before their controller runs), others' command
    // is (ended on it), and some PI-RRCF lanes leave the domain; with and without the sensor
    // stage (the lab's actuator would hold x too close to 0 for y to overflow).
    for (name, mut scenario) in settings() {
        scenario.actuator = Actuator::IDEAL;
        for (kind, delta) in [
            (ControllerKind::Pid, -f64::MAX),
            (ControllerKind::PiRrcf, f64::MAX),
        ] {
            let gains = draws(kind, 9, 3);
            let mut scenario = with_controller(
                &short(scenario.clone(), 1.0),
                ControllerConfig::new(kind, gains[0].clone()),
            );
            scenario.uncertainty.output = delta;
            let [(_, scalar), ..] = runs_by_path(&scenario, &gains, &[]);
            let output = |r: &Run| {
                matches!(
                    r.outcome,
                    scenarios::Outcome::Diverged {
                        t: 0.001,
                        reason: scenarios::Divergence::NonFiniteOutput { .. }
                    }
                )
            };
            assert!(scalar.iter().any(output), "{name}, {kind:?}: {scalar:?}");
            assert!(
                !scalar.iter().all(output),
                "{name}, {kind:?}: other lanes end otherwise"
            );
            assert!(
                scalar
                    .iter()
                    .filter(|r| output(r))
                    .all(|r| { r.metrics.periods == 1 && r.metrics.ise.is_finite() })
            );
            assert_paths_agree(&scenario, &gains, &[], &format!("{name}, {kind:?}"));
        }
    }
}

#[test]
fn state_noise_reaches_ismc_rrcf_lanes_with_the_same_bits_on_every_path() {
    // ISMC-RRCF reads the state (L_f h = −x/κ): the sensor's state noise changes its runs,
    // and every path adds the same draw to every lane's x.
    let (_, lab) = settings().pop().unwrap();
    let lab = short(lab, 4.0);
    let mut gains = draws(ControllerKind::IsmcRrcf, 9, 14);
    gains[0] = vec![42.02, 90.68, 0.89, 0.34, 0.0013];
    let config = ControllerConfig::new(ControllerKind::IsmcRrcf, gains[0].clone());
    let quiet = with_controller(&lab, config);
    let mut noisy = quiet.clone();
    noisy.sensor.state_noise = 1e-3;
    assert_paths_agree(&noisy, &gains, &[], "state noise");
    let [(_, with), ..] = runs_by_path(&noisy, &gains, &[]);
    let [(_, without), ..] = runs_by_path(&quiet, &gains, &[]);
    for (j, (a, b)) in with.iter().zip(&without).enumerate() {
        assert_ne!(format!("{a:?}"), format!("{b:?}"), "lane {j}");
    }
}
