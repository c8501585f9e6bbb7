//! `Parallelism`: serial, parallel and automatic evaluation give bit-identical runs on any
//! pool, hand a batched fitness the configured batches on every path, and the automatic choice
//! follows the cost of a generation.

use std::convert::Infallible;
use std::sync::Mutex;
use std::thread::ThreadId;
use std::time::{Duration, Instant};

use proptest::prelude::*;
use pso::{
    Batch, Config, Evaluation, Fitness, Generation, Observer, Parallelism, Pso, PsoResult, Recorder,
};

use crate::common::{Snapshot, on_threads};
use crate::functions::{rastrigin, sphere};

const PATHS: [Parallelism; 3] = [
    Parallelism::Auto,
    Parallelism::Serial,
    Parallelism::Parallel,
];

/// Everything a run reports: the result, the history, the swarm of every generation, and
/// which generations went to the pool.
#[derive(Debug, Default)]
struct Run {
    result: Option<PsoResult>,
    history: Recorder,
    swarm: Snapshot,
    parallel: Vec<bool>,
}

impl Observer for Run {
    fn observe_generation(&mut self, generation: &Generation<'_>) {
        self.history.observe_generation(generation);
        self.swarm.observe_generation(generation);
        self.parallel.push(generation.parallel);
    }
}

/// `fitness` under `config` with `parallelism`, in a pool of `threads` threads.
fn run<F: Fitness>(config: &Config, parallelism: Parallelism, threads: usize, fitness: &F) -> Run {
    let config = rebuild(config, parallelism);
    on_threads(threads, || {
        let mut run = Run::default();
        run.result = Some(Pso::new(config).run(fitness, &mut run).unwrap());
        run
    })
}

/// `config` with another parallelism (the settings the tests use, copied through the builder).
fn rebuild(config: &Config, parallelism: Parallelism) -> Config {
    let bounds = config
        .lower()
        .iter()
        .copied()
        .zip(config.upper().iter().copied());
    let mut builder = Config::builder(bounds)
        .swarm_size(config.swarm_size())
        .max_generations(config.max_generations())
        .batch_size(config.batch_size())
        .seed(config.seed())
        .early_abandon(config.early_abandon())
        .parallelism(parallelism);
    if let Some(target) = config.target_fitness() {
        builder = builder.target_fitness(target);
    }
    builder.build().unwrap()
}

/// Asserts that `other` is bit for bit the run `reference` (parallel flags aside).
fn assert_same(reference: &Run, other: &Run, what: &str) {
    let bits = |r: &PsoResult| {
        (
            r.best_fitness.to_bits(),
            r.best_position
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>(),
        )
    };
    let (a, b) = (reference.result.as_ref(), other.result.as_ref());
    assert_eq!(a, b, "{what}: results");
    assert_eq!(a.map(bits), b.map(bits), "{what}: result bits");
    assert_eq!(reference.history, other.history, "{what}: histories");
    assert_eq!(reference.swarm, other.swarm, "{what}: swarms");
}

/// Every path on pools of 1 and 2 threads, compared with the serial run on one thread;
/// returns the runs by (path, threads).
fn every_path<F: Fitness>(config: &Config, fitness: &F) -> Vec<(Parallelism, usize, Run)> {
    let reference = run(config, Parallelism::Serial, 1, fitness);
    let mut runs = Vec::new();
    for parallelism in PATHS {
        for threads in [1, 2] {
            let other = run(config, parallelism, threads, fitness);
            assert_same(
                &reference,
                &other,
                &format!("{parallelism:?} on {threads} threads"),
            );
            runs.push((parallelism, threads, other));
        }
    }
    runs
}

#[test]
fn auto_is_the_default() {
    let config = Config::paper([(0.0, 1.0)]).unwrap();
    assert_eq!(config.parallelism(), Parallelism::Auto);
}

#[test]
fn cheap_functions_run_identically_on_every_path_and_pool() {
    // 11 particles in batches of 4: the last batch is shorter.
    let config = Config::builder(vec![(-5.12, 5.12); 6])
        .swarm_size(11)
        .max_generations(60)
        .seed(41)
        .build()
        .unwrap();
    let runs = every_path(&config, &sphere);
    let (_, _, first) = &runs[0];
    assert_eq!(first.history.records().len(), 61);
    assert_eq!(first.result.as_ref().unwrap().evaluations, 11 * 61);
    every_path(&config, &rastrigin);
    for (parallelism, threads, run) in &runs {
        match (parallelism, threads) {
            (Parallelism::Serial, _) | (Parallelism::Auto, 1) => {
                assert!(
                    run.parallel.iter().all(|p| !p),
                    "{parallelism:?}, {threads}"
                );
            }
            (Parallelism::Parallel, _) => assert!(run.parallel.iter().all(|p| *p)),
            _ => {}
        }
    }
}

/// A lockstep fitness: each particle's cost depends on its place in its batch and on the
/// batch's length, so other batch boundaries would change the run. It records every batch it
/// sees (positions and cutoffs, as bits) and the thread of every call, and takes at least
/// `spin` per batch, so that [`Parallelism::Auto`] goes parallel for a long spin.
struct Lockstep {
    spin: Duration,
    batches: Mutex<Vec<Vec<u64>>>,
    threads: Mutex<Vec<ThreadId>>,
}

impl Lockstep {
    fn new(spin: Duration) -> Self {
        Lockstep {
            spin,
            batches: Mutex::new(Vec::new()),
            threads: Mutex::new(Vec::new()),
        }
    }

    /// The batches seen, sorted (the order of the calls differs between paths).
    fn batches(&self) -> Vec<Vec<u64>> {
        let mut batches = self.batches.lock().unwrap().clone();
        batches.sort();
        batches
    }
}

impl Fitness for Lockstep {
    type Error = Infallible;

    fn cost(&self, position: &[f64]) -> Result<f64, Infallible> {
        Ok(sphere(position))
    }

    fn monotone(&self) -> bool {
        true
    }

    fn cost_batch(&self, batch: Batch<'_>, results: &mut [Result<Evaluation, Infallible>]) {
        let start = Instant::now();
        let n = batch.len();
        let mut seen = vec![n as u64];
        for (j, ((position, cutoff), result)) in batch
            .positions()
            .zip(batch.cutoffs())
            .zip(results)
            .enumerate()
        {
            seen.extend(position.iter().map(|x| x.to_bits()));
            seen.push(cutoff.to_bits());
            let cost = sphere(position) * (1.0 + (j as f64 + 1.0) / n as f64);
            *result = Ok(if cost >= cutoff {
                Evaluation::Abandoned { lower_bound: cost }
            } else {
                Evaluation::Complete(cost)
            });
        }
        self.batches.lock().unwrap().push(seen);
        self.threads
            .lock()
            .unwrap()
            .push(std::thread::current().id());
        while start.elapsed() < self.spin {
            std::hint::spin_loop();
        }
    }
}

fn lockstep_config() -> Config {
    // 10 particles in batches of 3: batches of 3, 3, 3 and 1.
    Config::builder(vec![(-5.12, 5.12); 4])
        .swarm_size(10)
        .max_generations(15)
        .batch_size(3)
        .seed(5)
        .build()
        .unwrap()
}

#[test]
fn a_costly_lockstep_fitness_sees_the_same_batches_on_every_path() {
    let config = lockstep_config();
    // A batch takes at least 200 µs, a generation of 4 batches at least 800 µs, far above the
    // 50 µs threshold of Auto.
    let spin = Duration::from_micros(200);
    assert!(spin >= Parallelism::AUTO_THRESHOLD);
    let reference = Lockstep::new(spin);
    let expected = run(&config, Parallelism::Serial, 1, &reference);
    let batches = reference.batches();
    assert_eq!(batches.len(), 4 * 16);
    let mut lengths: Vec<u64> = batches.iter().map(|b| b[0]).collect();
    lengths.sort_unstable();
    lengths.dedup();
    assert_eq!(lengths, [1, 3]);
    // Early abandon did happen: the cutoffs matter.
    assert!(expected.history.records().iter().any(|r| r.abandoned > 0));
    for parallelism in PATHS {
        for threads in [1, 2] {
            let what = format!("{parallelism:?} on {threads} threads");
            let fitness = Lockstep::new(spin);
            let other = run(&config, parallelism, threads, &fitness);
            assert_same(&expected, &other, &what);
            assert_eq!(fitness.batches(), batches, "{what}: batches");
            let parallel = parallelism == Parallelism::Parallel
                || (parallelism == Parallelism::Auto && threads > 1);
            assert_eq!(other.parallel, vec![parallel; 16], "{what}: paths");
        }
    }
}

/// The sphere, taking at least `first` a call for the first `calls_first` calls and at least
/// `then` a call after them.
struct TwoPhase {
    calls_first: usize,
    first: Duration,
    then: Duration,
    calls: std::sync::atomic::AtomicUsize,
}

impl TwoPhase {
    fn new(calls_first: usize, first: Duration, then: Duration) -> Self {
        TwoPhase {
            calls_first,
            first,
            then,
            calls: 0.into(),
        }
    }
}

impl Fitness for TwoPhase {
    type Error = Infallible;

    fn cost(&self, position: &[f64]) -> Result<f64, Infallible> {
        let call = self
            .calls
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let spin = if call < self.calls_first {
            self.first
        } else {
            self.then
        };
        let start = Instant::now();
        while start.elapsed() < spin {
            std::hint::spin_loop();
        }
        Ok(sphere(position))
    }
}

#[test]
fn auto_follows_a_fitness_that_turns_costly_within_eight_generations() {
    // 4 particles: generations 0–9 cost nothing, from generation 10 on at least 800 µs.
    let config = Config::builder(vec![(-5.12, 5.12); 3])
        .swarm_size(4)
        .max_generations(30)
        .seed(3)
        .build()
        .unwrap();
    let spin = Duration::from_micros(200);
    let auto = run(
        &config,
        Parallelism::Auto,
        2,
        &TwoPhase::new(4 * 10, Duration::ZERO, spin),
    );
    // A cheap generation is timed every eighth generation (and generation 0), so the first
    // costly one, 10, is timed at 16 at the latest, and 17 goes to the pool. (Which of the
    // cheap ones run serially is left unchecked: a busy machine can stretch a timed one past
    // the threshold.)
    assert!(
        auto.parallel[17..].iter().all(|p| *p),
        "{:?}",
        auto.parallel
    );
    let serial = run(
        &config,
        Parallelism::Serial,
        1,
        &TwoPhase::new(4 * 10, Duration::ZERO, spin),
    );
    assert_same(&serial, &auto, "auto against serial");
}

#[test]
fn auto_in_the_pool_times_every_eighth_generation_and_comes_back_when_cheap() {
    // 4 particles: generations 0–9 cost at least 800 µs, the later ones next to nothing.
    let config = Config::builder(vec![(-5.12, 5.12); 3])
        .swarm_size(4)
        .max_generations(40)
        .seed(3)
        .build()
        .unwrap();
    let spin = Duration::from_micros(200);
    let fitness = || TwoPhase::new(4 * 10, spin, Duration::ZERO);
    let auto = run(&config, Parallelism::Auto, 2, &fitness());
    // Generation 0 is one batch, timed on the calling thread. In the pool, a generation is
    // timed only every eighth one: 8 measures a costly generation, so 9–16 go to the pool
    // whatever they cost, and 16 is the first cheap one measured.
    assert!(
        auto.parallel[1..=16].iter().all(|p| *p),
        "{:?}",
        auto.parallel
    );
    // Then the calling thread. (Each of the timed cheap generations 16, 24, 32 and 40 would
    // have to be stretched past the threshold by the machine to keep it in the pool.)
    assert!(auto.parallel[17..].contains(&false), "{:?}", auto.parallel);
    let serial = run(&config, Parallelism::Serial, 1, &fitness());
    assert_same(&serial, &auto, "auto against serial");
}

#[test]
fn inside_the_pool_auto_goes_parallel_above_the_lower_threshold() {
    // 4 particles of at least 5 µs: a generation costs at least 20 µs, above the 12 µs of a
    // solver on a worker of the pool (as `run` installs it), below the 50 µs from outside.
    let spin = Duration::from_micros(5);
    assert!(4 * spin > Parallelism::AUTO_THRESHOLD_IN_POOL);
    assert!(4 * spin < Parallelism::AUTO_THRESHOLD);
    let config = Config::builder(vec![(-5.12, 5.12); 3])
        .swarm_size(4)
        .max_generations(10)
        .seed(3)
        .build()
        .unwrap();
    let auto = run(&config, Parallelism::Auto, 2, &TwoPhase::new(0, spin, spin));
    // Generation 0 is one batch, timed on the calling thread; every later one goes to the pool.
    assert!(auto.parallel[1..].iter().all(|p| *p), "{:?}", auto.parallel);
    let serial = run(
        &config,
        Parallelism::Serial,
        1,
        &TwoPhase::new(0, spin, spin),
    );
    assert_same(&serial, &auto, "auto against serial");
}

#[test]
fn auto_stays_in_the_pool_while_a_generation_costs_above_three_quarters_of_the_threshold() {
    // 4 particles: at least 20 µs a generation for generations 0–4 (to the pool, above the
    // 12 µs of a solver on a worker), then at least 10 µs, below 12 µs but above 9.
    let config = Config::builder(vec![(-5.12, 5.12); 3])
        .swarm_size(4)
        .max_generations(20)
        .seed(3)
        .build()
        .unwrap();
    let (first, then) = (Duration::from_micros(5), Duration::from_nanos(2_500));
    assert!(4 * then < Parallelism::AUTO_THRESHOLD_IN_POOL);
    assert!(4 * then > Parallelism::AUTO_THRESHOLD_IN_POOL * 3 / 4);
    let auto = run(
        &config,
        Parallelism::Auto,
        2,
        &TwoPhase::new(4 * 5, first, then),
    );
    assert!(auto.parallel[1..].iter().all(|p| *p), "{:?}", auto.parallel);
    let serial = run(
        &config,
        Parallelism::Serial,
        1,
        &TwoPhase::new(4 * 5, first, then),
    );
    assert_same(&serial, &auto, "auto against serial");
}

#[test]
fn serial_never_leaves_the_calling_thread() {
    let config = lockstep_config();
    let fitness = Lockstep::new(Duration::from_micros(200));
    let caller = on_threads(2, || {
        let pso = Pso::new(rebuild(&config, Parallelism::Serial));
        pso.minimize(&fitness).unwrap();
        std::thread::current().id()
    });
    let threads = fitness.threads.lock().unwrap();
    assert_eq!(threads.len(), 4 * 16);
    assert!(threads.iter().all(|t| *t == caller));
}

/// Keeps the state after `at`.
struct Keep {
    at: usize,
    state: Option<pso::State>,
}

impl Observer for Keep {
    fn observe_state(&mut self, state: &pso::State) {
        if state.generation() == self.at {
            self.state = Some(state.clone());
        }
    }
}

#[test]
fn a_run_resumes_under_another_parallelism() {
    let config = lockstep_config();
    let fitness = Lockstep::new(Duration::ZERO);
    let full = Pso::new(config.clone()).minimize(&fitness).unwrap();
    for (saved, resumed) in [
        (Parallelism::Serial, Parallelism::Parallel),
        (Parallelism::Parallel, Parallelism::Auto),
        (Parallelism::Auto, Parallelism::Serial),
    ] {
        let mut keep = Keep { at: 5, state: None };
        Pso::new(rebuild(&config, saved))
            .run(&fitness, &mut keep)
            .unwrap();
        let mut state = keep.state.unwrap();
        assert_eq!(state.config().parallelism(), saved);
        let pso = Pso::new(rebuild(&config, resumed));
        pso.step(&mut state, &fitness, &mut ()).unwrap();
        assert_eq!(state.config().parallelism(), resumed);
        let result = on_threads(2, || pso.resume(state, &fitness, &mut ()).unwrap());
        assert_eq!(result, full, "{saved:?} resumed {resumed:?}");
    }
}

#[cfg(feature = "serde")]
mod serialized {
    use super::*;

    #[test]
    fn auto_is_left_out_and_other_settings_round_trip() {
        let auto = lockstep_config();
        let json = serde_json::to_string(&auto).unwrap();
        assert!(!json.contains("parallelism"), "{json}");
        let back: Config = serde_json::from_str(&json).unwrap();
        assert_eq!(back.parallelism(), Parallelism::Auto);
        for parallelism in [Parallelism::Serial, Parallelism::Parallel] {
            let config = rebuild(&auto, parallelism);
            let json = serde_json::to_string(&config).unwrap();
            assert!(json.contains("parallelism"), "{json}");
            let back: Config = serde_json::from_str(&json).unwrap();
            assert_eq!(back.parallelism(), parallelism);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5EED),
        ..ProptestConfig::default()
    })]

    /// Any swarm, batch size, dimension, seed, pool and path: the run of the serial path on
    /// one thread.
    #[test]
    fn every_path_matches_the_serial_run(
        swarm in 1usize..14,
        batch in 1usize..7,
        dimension in 1usize..5,
        seed in any::<u64>(),
        threads in 1usize..4,
        path in 0usize..3,
    ) {
        let config = Config::builder(vec![(-5.12, 5.12); dimension])
            .swarm_size(swarm)
            .max_generations(12)
            .batch_size(batch)
            .seed(seed)
            .build()
            .unwrap();
        let reference = run(&config, Parallelism::Serial, 1, &rastrigin);
        let other = run(&config, PATHS[path], threads, &rastrigin);
        prop_assert_eq!(&reference.result, &other.result);
        prop_assert_eq!(&reference.history, &other.history);
        prop_assert_eq!(&reference.swarm, &other.swarm);
    }
}
