//! `cargo xtask bench`: the paper's whole PSO tuning timed, with the simulator's
//! throughput, the controller's overhead over the bare loop, the work saved by exact early
//! abandon and how the cost scales with swarm size and horizon; writes `docs/PERFORMANCE.md`
//! on a CPU with AVX-512, else `docs/PERFORMANCE-AVX2.md` or `docs/PERFORMANCE-portable.md`
//! (`docs_file`), so that each instruction set's record is kept.

mod functions;
mod kernels;
mod robust;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use pso::{Batch, Evaluation, Fitness};

use scenarios::{
    Action, AnyController, ClosedLoop, ControllerConfig, ControllerKind, Divergence,
    InstructionSet, Objective, Observation, SampleOrder, Scenario, ScenarioError, SimdPath,
    TuneResult, TuneSettings, TuningFitness, Waveform, tune,
};

use crate::Error;

/// Options of `cargo xtask bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Print the figures only; do not rewrite the performance document (`docs_file`).
    #[arg(long)]
    pub no_docs: bool,
}

/// What `cargo xtask bench` measured: the printed lines and the document written, if any.
#[derive(Debug)]
pub struct BenchReport {
    /// The figures, one per line, as printed.
    pub lines: Vec<String>,
    /// The performance document (`docs_file`), when written.
    pub docs: Option<PathBuf>,
}

/// No controller logic: u held constant. The loop's floor: output and RK4 stages only.
#[derive(Debug, Clone, Copy)]
struct Hold(f64);

impl scenarios::Controller for Hold {
    fn reset(&mut self, _ts: f64) {}
    fn control(&mut self, _obs: &Observation) -> Result<Action, Divergence> {
        Ok(Action {
            u: self.0,
            surface: None,
        })
    }
}

/// Lanes of the per-period measurement: the tuner's batch size.
const LANES: usize = 5;

/// Rounds of the full tunings (1 and 2 threads, interleaved); the fastest of each is reported.
const TUNING_ROUNDS: usize = 3;

/// Generations of each scaling row (m·(G + 1) simulations).
const SCALING_GENERATIONS: usize = 3;

/// Rounds of each scaling row; the fastest is reported.
const SCALING_ROUNDS: usize = 5;

/// Rounds of the ns-per-period measurement (about 10 ms each); the fastest is reported.
const NS_ROUNDS: usize = 25;

/// A change of the speed probe between the start and the end of the run ([`speed_probe`])
/// beyond which the document warns that the machine's speed changed during the run.
const PROBE_TOLERANCE: f64 = 0.1;

/// Generations of the every-controller tuning table (the budget `docs/CONTROLLERS.md` uses).
const CONTROLLER_GENERATIONS: usize = 60;

/// Rounds of the ns-per-period table by lanes and kernel, interleaved; the fastest is kept.
const KERNEL_ROUNDS: usize = 9;

/// Rounds of each benchmark-function run (about 5 ms each).
const FUNCTION_ROUNDS: usize = 15;

/// One full tuning in a pool of `threads`.
fn timed_tune(
    scenario: &Scenario,
    kind: ControllerKind,
    settings: &TuneSettings,
    threads: usize,
) -> Result<TuneResult, Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::run("rayon pool", e))?;
    let controller = ControllerConfig::new(kind, Vec::new());
    pool.install(|| tune(scenario, &controller, settings, &mut ()))
        .map_err(|e| Error::run(format!("tune {}", kind.name()), e))
}

/// The tuning fitness, recording how many control periods each batch simulates, in call
/// order (meaningful on one thread, where the batches of a generation run in order).
struct Counted {
    inner: TuningFitness,
    batches: Mutex<Vec<u64>>,
}

impl Fitness for Counted {
    type Error = ScenarioError;

    fn cost(&self, position: &[f64]) -> Result<f64, ScenarioError> {
        self.inner.cost(position)
    }

    fn monotone(&self) -> bool {
        self.inner.monotone()
    }

    fn cost_with_cutoff(&self, position: &[f64], cutoff: f64) -> Result<Evaluation, ScenarioError> {
        self.inner.cost_with_cutoff(position, cutoff)
    }

    fn cost_batch(&self, batch: Batch<'_>, results: &mut [Result<Evaluation, ScenarioError>]) {
        let before = self.inner.simulated_periods();
        self.inner.cost_batch(batch, results);
        let periods = self.inner.simulated_periods() - before;
        if let Ok(mut batches) = self.batches.lock() {
            batches.push(periods);
        }
    }
}

/// How evenly a generation's work splits over two threads, from the periods of each batch.
#[derive(Debug, Clone, Copy)]
struct Balance {
    /// Σ work / Σ max(first half, second half): the speed-up of the static halving rayon
    /// starts from.
    halves: f64,
    /// Σ work / Σ max(work / 2, largest batch): the best any two-thread schedule could do.
    best: f64,
}

/// The paper's ISMC-RRCF tuning on one thread, the swarm of `scenarios::tune`
/// (`scenarios::run_swarm`) on a [`TuningFitness`] that records the work of every batch;
/// returns the result and the two-thread balance bound.
fn counted_tune(scenario: &Scenario, settings: &TuneSettings) -> Result<(Timed, Balance), Error> {
    let kind = ControllerKind::IsmcRrcf;
    let (sc, evaluator) = kernels::tuning_evaluator(scenario, ControllerKind::IsmcRrcf)?;
    let fitness = Counted {
        inner: TuningFitness::new(evaluator, settings.criterion),
        batches: Mutex::new(Vec::new()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| Error::run("rayon pool", e))?;
    let full = sc.simulation.periods().unwrap_or(0) as u64;
    let before = cpu_seconds();
    let result = pool
        .install(|| {
            scenarios::run_swarm(kind, &fitness, settings, &mut (), full, || {
                fitness.inner.simulated_periods()
            })
        })
        .map_err(|e| Error::run("tune ismc-rrcf", e))?;
    let cpu = cpu_seconds()
        .zip(before)
        .map(|(after, before)| after - before);
    let batches = fitness.batches.into_inner().unwrap_or_default();
    let per_generation = settings
        .particles
        .div_ceil(settings.batch_size.max(1))
        .max(1);
    let (mut total, mut halves, mut best) = (0.0, 0.0, 0.0);
    for generation in batches.chunks(per_generation) {
        let work: Vec<f64> = generation.iter().map(|&p| p as f64).collect();
        let sum: f64 = work.iter().sum();
        let first = work.get(..work.len().div_ceil(2)).unwrap_or(&[]);
        let first: f64 = first.iter().sum();
        total += sum;
        halves += first.max(sum - first);
        best += (sum / 2.0).max(work.iter().copied().fold(0.0, f64::max));
    }
    let balance = Balance {
        halves: total / halves.max(1.0),
        best: total / best.max(1.0),
    };
    Ok((Timed { result, cpu }, balance))
}

/// [`ns_per_period`] on the controller's concrete type, as the tuner runs it
/// (`scenarios::tuning` monomorphizes its lockstep the same way).
fn ns_per_period_of(closed_loop: &ClosedLoop<Waveform, Waveform>, c: &AnyController) -> f64 {
    match c {
        AnyController::IsmcRrcf(c) => ns_per_period(closed_loop, c),
        AnyController::PiRrcf(c) => ns_per_period(closed_loop, c),
        AnyController::Pid(c) => ns_per_period(closed_loop, c),
        _ => ns_per_period(closed_loop, c),
    }
}

/// ns per control period of one lockstep of `LANES` simulations of `controller` on this
/// thread.
fn ns_per_period<C: scenarios::Controller + Clone>(
    closed_loop: &ClosedLoop<Waveform, Waveform>,
    controller: &C,
) -> f64 {
    ns_per_period_lanes(closed_loop, controller, LANES)
}

/// ns per control period of one lockstep of `lanes` simulations of `controller`.
fn ns_per_period_lanes<C: scenarios::Controller + Clone>(
    closed_loop: &ClosedLoop<Waveform, Waveform>,
    controller: &C,
    lanes: usize,
) -> f64 {
    let periods = (closed_loop.periods() * lanes) as f64;
    let mut lanes = vec![controller.clone(); lanes];
    let start = Instant::now();
    let runs = closed_loop.evaluate_lockstep(&mut lanes, &[]);
    std::hint::black_box(runs);
    start.elapsed().as_secs_f64() * 1e9 / periods
}

/// The machine's speed now: the floor loop ([`Hold`], [`LANES`] lanes, this thread), the
/// fastest of [`NS_ROUNDS`], in ns per period. The run measures it at its start and at its
/// end: the same work both times, so a machine that slowed down or sped up during the run
/// (another tenant of the host, a clock that changed) shows as a difference, which the load
/// average of this machine's own processes does not show.
fn speed_probe(closed_loop: &ClosedLoop<Waveform, Waveform>) -> f64 {
    (0..NS_ROUNDS)
        .map(|_| ns_per_period(closed_loop, &Hold(0.1)))
        .fold(f64::INFINITY, f64::min)
}

/// The speed probe's relative change from `start` to `end` ([`speed_probe`]).
fn probe_change([start, end]: [f64; 2]) -> f64 {
    end / start - 1.0
}

/// `change` in per cent, rounded to a tenth, with no sign left on a zero (a change a hair
/// below 0 printed as "-0.0").
fn percent(change: f64) -> f64 {
    (1000.0 * change).round() / 10.0 + 0.0
}

/// One row of a scaling table: wall time and CPU-normalized ns per simulated period.
struct Row {
    label: String,
    evaluations: usize,
    periods: u64,
    wall: f64,
    ns_per_period: f64,
}

fn scaling_row(
    label: String,
    scenario: &Scenario,
    settings: &TuneSettings,
    threads: usize,
) -> Result<Row, Error> {
    // Best of `SCALING_ROUNDS`: the rows are short, and one hiccup of another process would
    // bend the line.
    let mut wall = f64::INFINITY;
    let mut result = timed_tune(scenario, ControllerKind::IsmcRrcf, settings, threads)?;
    for _ in 1..SCALING_ROUNDS {
        wall = wall.min(result.wall_seconds);
        result = timed_tune(scenario, ControllerKind::IsmcRrcf, settings, threads)?;
    }
    let wall = wall.min(result.wall_seconds);
    Ok(Row {
        label,
        evaluations: result.evaluations,
        periods: result.simulated_periods,
        wall,
        ns_per_period: wall * threads as f64 * 1e9 / result.simulated_periods.max(1) as f64,
    })
}

/// CPU seconds this process has used so far, all threads (`/proc/self/stat` utime + stime,
/// in USER_HZ = 100 ticks); `None` where that file does not exist.
/// The batches of one generation of the default tuning (`TuneSettings::default`).
fn batches_per_generation() -> usize {
    let settings = TuneSettings::default();
    settings.particles.div_ceil(settings.batch_size.max(1))
}

fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name may hold spaces; the fields after its closing parenthesis are fixed.
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name.
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// A tuning with its CPU time.
struct Timed {
    result: TuneResult,
    cpu: Option<f64>,
}

fn timed(
    scenario: &Scenario,
    kind: ControllerKind,
    settings: &TuneSettings,
    threads: usize,
) -> Result<Timed, Error> {
    let before = cpu_seconds();
    let result = timed_tune(scenario, kind, settings, threads)?;
    let cpu = cpu_seconds()
        .zip(before)
        .map(|(after, before)| after - before);
    Ok(Timed { result, cpu })
}

/// "CPU 12.3 s, 1.9 cores busy" for a timed run.
fn cpu_note(t: &Timed) -> String {
    t.cpu.map_or_else(String::new, |cpu| {
        format!(
            " (CPU {cpu:.1} s: {:.2} cores busy on average)",
            cpu / t.result.wall_seconds
        )
    })
}

/// The machine's logical cores.
pub(crate) fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
}

/// The CPU's name and x86 family and model from `/proc/cpuinfo` (for example "AMD EPYC, x86
/// family 23 model 49"), so that figures from different machines are not read as changes of
/// the code; `None` where the file is missing.
pub(crate) fn cpu_name() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let field = |key: &str| {
        text.lines()
            .find(|line| line.split(':').next().is_some_and(|k| k.trim() == key))
            .and_then(|line| line.split_once(':'))
            .map(|(_, v)| v.trim().to_owned())
    };
    let name = field("model name")?;
    Some(match (field("cpu family"), field("model")) {
        (Some(family), Some(model)) => format!("{name}, x86 family {family} model {model}"),
        _ => name,
    })
}

/// The 1-minute load average, to show how busy the machine was (other processes distort
/// wall times).
pub(crate) fn load_average() -> Option<String> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    text.split_whitespace().next().map(str::to_owned)
}

/// Runs the benchmark; `progress` receives a line before each step.
///
/// # Errors
/// A tuning that fails, a rayon pool that cannot be built, or `docs/PERFORMANCE.md` that
/// cannot be written.
pub fn run(args: &BenchArgs, progress: &mut dyn FnMut(&str)) -> Result<BenchReport, Error> {
    let scenario = Scenario::paper();
    let cores = cores();
    let threads = cores.clamp(1, 2);
    let load_before = load_average();
    let paper = TuneSettings::default();
    let closed_loop = scenario
        .closed_loop()
        .map_err(|e| Error::run("paper scenario", e))?;
    progress("speed probe (the floor loop) ...");
    let probe_start = speed_probe(&closed_loop);

    // Interleaved rounds, the fastest of each kept: another process on the machine slows
    // whichever run it meets, and the two kinds of run meet it alike.
    let mut one_timed: Option<(Timed, Balance)> = None;
    let mut two_timed: Option<Timed> = None;
    // The same on the portable build, where the CPU has a better one: what `SimdPath::Auto`
    // gains by choosing it.
    let mut portable: Option<TuneResult> = None;
    for round in 1..=TUNING_ROUNDS {
        progress(&format!(
            "full tuning, ISMC-RRCF 20 x 200, 1 thread (round {round} of {TUNING_ROUNDS}) ..."
        ));
        let one = counted_tune(&scenario, &paper)?;
        if one_timed
            .as_ref()
            .is_none_or(|(best, _)| one.0.result.wall_seconds < best.result.wall_seconds)
        {
            one_timed = Some(one);
        }
        progress(&format!(
            "full tuning, {threads} threads (round {round} of {TUNING_ROUNDS}) ..."
        ));
        let two = timed(&scenario, ControllerKind::IsmcRrcf, &paper, threads)?;
        if two_timed
            .as_ref()
            .is_none_or(|best| two.result.wall_seconds < best.result.wall_seconds)
        {
            two_timed = Some(two);
        }
        if InstructionSet::preferred() != InstructionSet::Portable {
            progress(&format!(
                "full tuning on the portable build, {threads} threads (round {round} of {TUNING_ROUNDS}) ..."
            ));
            let run = kernels::tune_on(
                &scenario,
                ControllerKind::IsmcRrcf,
                &paper,
                SimdPath::Portable,
                threads,
            )?;
            if portable
                .as_ref()
                .is_none_or(|best| run.wall_seconds < best.wall_seconds)
            {
                portable = Some(run);
            }
        }
    }
    let ((one_timed, balance), two_timed) = one_timed
        .zip(two_timed)
        .ok_or_else(|| Error::run("bench", "no tuning round ran"))?;
    let (one, two) = (&one_timed.result, &two_timed.result);
    progress(&format!(
        "full tuning without early abandon, {threads} threads ..."
    ));
    let without = timed_tune(
        &scenario,
        ControllerKind::IsmcRrcf,
        &TuneSettings {
            early_abandon: false,
            ..paper
        },
        threads,
    )?;
    let identical = one.gains == two.gains
        && one.gains == without.gains
        && one.fitness.to_bits() == without.fitness.to_bits();
    let saved = without
        .simulated_periods
        .saturating_sub(two.simulated_periods);

    progress("ns per control period (lockstep of 5, one thread) ...");
    let model = scenario.model().map_err(|e| Error::run("paper model", e))?;
    let configs = [
        ControllerConfig::new(ControllerKind::IsmcRrcf, one.gains.clone()),
        ControllerConfig::new(ControllerKind::PiRrcf, vec![8.57, 8669.0]),
        ControllerConfig::new(ControllerKind::Pid, vec![225.8, 208.7, 0.000_265]),
    ];
    let mut controllers = Vec::new();
    for config in &configs {
        controllers.push(
            config
                .build(model)
                .map_err(|e| Error::run(config.kind.name(), e))?,
        );
    }
    // Interleaved, best of `NS_ROUNDS`: the floor and each controller see the same
    // disturbances from other processes.
    let mut floor = f64::INFINITY;
    let mut best = vec![f64::INFINITY; controllers.len()];
    for _ in 0..NS_ROUNDS {
        floor = floor.min(ns_per_period(&closed_loop, &Hold(0.1)));
        for (b, controller) in best.iter_mut().zip(&controllers) {
            *b = b.min(ns_per_period_of(&closed_loop, controller));
        }
    }
    let per_controller: Vec<(&'static str, f64)> =
        configs.iter().map(|c| c.kind.name()).zip(best).collect();

    progress("floor by lanes in lockstep ...");
    let mut lane_floor = Vec::new();
    for lanes in [1, 2, 5, 10] {
        let mut ns = f64::INFINITY;
        for _ in 0..NS_ROUNDS.div_ceil(5) {
            ns = ns.min(ns_per_period_lanes(&closed_loop, &Hold(0.1), lanes));
        }
        lane_floor.push((lanes, ns));
    }

    progress("ns per control period by lanes and kernel (one thread) ...");
    let kernel_list = kernels::kernels();
    let mut kernel_ns = vec![vec![f64::INFINITY; kernel_list.len()]; kernels::LANES.len()];
    for _ in 0..KERNEL_ROUNDS {
        for (row, &lanes) in kernel_ns.iter_mut().zip(&kernels::LANES) {
            for (cell, (_, path)) in row.iter_mut().zip(&kernel_list) {
                *cell = cell.min(kernels::ns_per_period(&scenario, &one.gains, lanes, *path)?);
            }
        }
    }

    progress(&format!(
        "batch sizes by kernel, 20 particles x 20 generations, {threads} threads ..."
    ));
    let vector = SimdPath::Force(InstructionSet::preferred());
    let mut batch_rows = Vec::new();
    for batch_size in [1, 2, 3, 4, 5, 10, 20] {
        let settings = TuneSettings {
            generations: 20,
            batch_size,
            ..paper
        };
        let mut walls = [f64::INFINITY; 2];
        for _ in 0..2 {
            for (wall, path) in walls.iter_mut().zip([SimdPath::Scalar, vector]) {
                let r = kernels::tune_on(
                    &scenario,
                    ControllerKind::IsmcRrcf,
                    &settings,
                    path,
                    threads,
                )?;
                *wall = wall.min(r.wall_seconds);
            }
        }
        batch_rows.push((batch_size, walls));
    }

    progress(&format!(
        "every controller's tuning, 20 x {CONTROLLER_GENERATIONS}, scalar lockstep and auto, {threads} threads ..."
    ));
    let controller_settings = TuneSettings {
        generations: CONTROLLER_GENERATIONS,
        ..paper
    };
    let mut controller_rows = Vec::new();
    for kind in kernels::CONTROLLERS {
        let mut walls = [f64::INFINITY; 2];
        let mut results = Vec::new();
        for _ in 0..2 {
            for (wall, path) in walls.iter_mut().zip([SimdPath::Scalar, SimdPath::Auto]) {
                let r = kernels::tune_on(&scenario, kind, &controller_settings, path, threads)?;
                *wall = wall.min(r.wall_seconds);
                results.push(r);
            }
        }
        let identical = results.iter().all(|r| {
            r.gains == results[0].gains && r.fitness.to_bits() == results[0].fitness.to_bits()
        });
        controller_rows.push(ControllerRow {
            kind,
            walls,
            identical,
        });
    }

    progress(&format!(
        "robust tuning, 20 x 200 over {} samples, worst case: samples worst first side by side on 1 and {threads} threads, worst first and in their given order one at a time on {threads} ...",
        robust::SAMPLES
    ));
    let worst = Objective::Worst;
    let robust_one = robust::robust_tune(worst, SampleOrder::WorstFirst, SimdPath::Auto, 1)?;
    let robust_two = robust::robust_tune(worst, SampleOrder::WorstFirst, SimdPath::Auto, threads)?;
    let robust_serial =
        robust::robust_tune(worst, SampleOrder::WorstFirst, SimdPath::Scalar, threads)?;
    let robust_given = robust::robust_tune(worst, SampleOrder::Given, SimdPath::Scalar, threads)?;
    let same = |a: &robust::RobustRun, b: &robust::RobustRun| {
        a.result.gains == b.result.gains && a.result.fitness.to_bits() == b.result.fitness.to_bits()
    };
    let robust_identical = [&robust_two, &robust_serial, &robust_given]
        .iter()
        .all(|r| same(r, &robust_one));
    let mut objective_rows = Vec::new();
    for (name, objective) in [
        ("q95", Objective::Q95),
        ("mean + 1·std", Objective::MeanStd(1.0)),
    ] {
        progress(&format!(
            "robust tuning, 20 x 200 over {} samples, {name}: side by side and one at a time on {threads} threads ...",
            robust::SAMPLES
        ));
        let lanes =
            robust::robust_tune(objective, SampleOrder::WorstFirst, SimdPath::Auto, threads)?;
        let scalar = robust::robust_tune(
            objective,
            SampleOrder::WorstFirst,
            SimdPath::Scalar,
            threads,
        )?;
        objective_rows.push(ObjectiveRow {
            name,
            identical: same(&lanes, &scalar),
            runs: [lanes, scalar],
        });
    }

    progress("benchmark functions, 30 x 500, 1 and 2 threads ...");
    let function_rows = functions::benchmark_functions(FUNCTION_ROUNDS)?;

    progress("scaling with swarm size and horizon ...");
    let mut swarm_rows = Vec::new();
    let mut short = scenario.clone();
    short.simulation.horizon = 5.0;
    for particles in [20, 200, 2000] {
        let settings = TuneSettings {
            particles,
            generations: SCALING_GENERATIONS,
            early_abandon: false,
            ..paper
        };
        swarm_rows.push(scaling_row(
            format!("{particles} particles × {SCALING_GENERATIONS} generations, 5 s"),
            &short,
            &settings,
            1,
        )?);
    }
    let mut horizon_rows = Vec::new();
    for horizon in [10.0, 50.0, 250.0] {
        let mut sc = scenario.clone();
        sc.simulation.horizon = horizon;
        let settings = TuneSettings {
            generations: SCALING_GENERATIONS,
            early_abandon: false,
            ..paper
        };
        horizon_rows.push(scaling_row(
            format!("20 particles × {SCALING_GENERATIONS} generations, {horizon} s"),
            &sc,
            &settings,
            1,
        )?);
    }
    progress("speed probe (the floor loop) ...");
    let probe = [probe_start, speed_probe(&closed_loop)];
    let load_after = load_average();

    let speedup = one.wall_seconds / two.wall_seconds;
    let ismc_ns = per_controller.first().map_or(f64::NAN, |c| c.1);
    let verdict = |ok: bool| if ok { "met" } else { "missed" };
    let mut lines = vec![
        format!(
            "machine: {cores} logical cores; load average {} before, {} after; speed probe {:.1} ns/period at the start, {:.1} at the end ({:+.1} %)",
            load_before.as_deref().unwrap_or("?"),
            load_after.as_deref().unwrap_or("?"),
            probe[0],
            probe[1],
            percent(probe_change(probe))
        ),
        format!(
            "full tuning (ISMC-RRCF, 20 × 200 = {} simulations of 50 s): {:.2} s on 1 thread{}, {:.2} s on {threads} threads{} [target ≤ 5 s: {}]",
            two.evaluations,
            one.wall_seconds,
            cpu_note(&one_timed),
            two.wall_seconds,
            cpu_note(&two_timed),
            verdict(two.wall_seconds <= 5.0)
        ),
        format!(
            "speed-up 1 → {threads} threads: {speedup:.2}× [target ≥ 1.8×: {}]",
            verdict(speedup >= 1.8)
        ),
        format!(
            "work balance of the {} batches per generation over 2 threads (from the periods each batch simulated): speed-up bound {:.2}× for rayon's static halves, {:.2}× for the best schedule",
            batches_per_generation(),
            balance.halves,
            balance.best
        ),
        format!(
            "simulations/s: {:.0} on {threads} threads, {:.0} on 1",
            two.evaluations as f64 / two.wall_seconds,
            one.evaluations as f64 / one.wall_seconds
        ),
        format!(
            "ns per control period, one thread, 5 in lockstep: ISMC-RRCF {ismc_ns:.1} ({:.2} ms per 50-s simulation) [target ≤ 80 ns: {}]",
            ismc_ns * 50_000.0 * 1e-6,
            verdict(ismc_ns <= 80.0)
        ),
    ];
    for (name, ns) in &per_controller {
        lines.push(format!(
            "  {name:9} {ns:6.1} ns/period, floor {floor:6.1}, ratio {:.2} [target ≤ 1.5: {}]",
            ns / floor,
            verdict(ns / floor <= 1.5)
        ));
    }
    lines.push(format!(
        "early abandon: {} of {} periods simulated ({} saved, {:.1} %); {} of {} evaluations abandoned; tuned gains {} with and without",
        two.simulated_periods,
        without.simulated_periods,
        saved,
        100.0 * saved as f64 / without.simulated_periods.max(1) as f64,
        two.abandoned,
        two.evaluations,
        if identical { "bit-identical" } else { "DIFFERENT" }
    ));
    lines.push(format!(
        "tuned gains {:?}, ISE {:.6e} (paper's gains: 3.6761e-4)",
        one.gains, one.fitness
    ));
    lines.push(format!(
        "floor by lanes in lockstep (ns/period): {}",
        lane_floor
            .iter()
            .map(|(lanes, ns)| format!("{lanes} lanes {ns:.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    lines.push(format!(
        "instruction set: {} detected, {} preferred by the vector kernel",
        InstructionSet::detect().name(),
        InstructionSet::preferred().name()
    ));
    for (lanes, row) in kernels::LANES.iter().zip(&kernel_ns) {
        lines.push(format!(
            "  ns/period, ISMC-RRCF, {lanes:2} lanes: {}",
            kernel_list
                .iter()
                .zip(row)
                .map(|((name, _), ns)| format!("{name} {ns:.1}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    lines.push(format!(
        "batch size, 20 particles × 20 generations on {threads} threads (s, scalar lockstep / vector): {}",
        batch_rows
            .iter()
            .map(|(batch, [scalar, vector])| format!("{batch}: {scalar:.2} / {vector:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    for row in &controller_rows {
        lines.push(format!(
            "tuning {} 20 × {CONTROLLER_GENERATIONS} on {threads} threads: scalar lockstep {:.2} s, auto {:.2} s, gains {}",
            row.kind.name(),
            row.walls[0],
            row.walls[1],
            if row.identical { "bit-identical" } else { "DIFFERENT" }
        ));
    }
    for (label, run) in [
        ("worst first, side by side, 1 thread", &robust_one),
        ("worst first, side by side, 2 threads", &robust_two),
        ("worst first, one at a time, 2 threads", &robust_serial),
        ("given order, one at a time, 2 threads", &robust_given),
    ] {
        lines.push(format!(
            "robust tuning 20 × 200 × {} samples, {label}: {:.1} s{}, {} periods",
            robust::SAMPLES,
            run.result.wall_seconds,
            run.cpu
                .map_or_else(String::new, |c| format!(" (CPU {c:.1} s)")),
            run.result.simulated_periods
        ));
    }
    for row in &objective_rows {
        let [lanes, scalar] = &row.runs;
        lines.push(format!(
            "robust tuning 20 × 200 × {} samples, {}, {threads} threads: side by side {:.1} s, one at a time {:.1} s, gains {}",
            robust::SAMPLES,
            row.name,
            lanes.result.wall_seconds,
            scalar.result.wall_seconds,
            if row.identical { "bit-identical" } else { "DIFFERENT" }
        ));
    }
    lines.push(format!(
        "robust tuned gains {:?}, fitness {:.6e}, {} on every run",
        robust_one.result.gains,
        robust_one.result.fitness,
        if robust_identical {
            "bit-identical"
        } else {
            "DIFFERENT"
        }
    ));
    for row in &function_rows {
        lines.push(format!(
            "  {} 30 × 500, {} thread(s), {}: best {:.2} ms, median {:.2} ms",
            row.function, row.threads, row.setting, row.best_ms, row.median_ms
        ));
    }
    for row in swarm_rows.iter().chain(&horizon_rows) {
        lines.push(format!(
            "  scaling {:32} {:6} sims {:11} periods {:7.2} s {:6.1} ns/period",
            row.label, row.evaluations, row.periods, row.wall, row.ns_per_period
        ));
    }

    let docs = if args.no_docs {
        None
    } else {
        let path = crate::project_root()
            .join("docs")
            .join(docs_file(InstructionSet::preferred()));
        let text = document(&Document {
            cores,
            threads,
            cpu: cpu_name(),
            load_before,
            load_after,
            probe,
            one: &one_timed,
            two: &two_timed,
            balance,
            without: &without,
            identical,
            floor,
            per_controller: &per_controller,
            swarm_rows: &swarm_rows,
            horizon_rows: &horizon_rows,
            lane_floor: &lane_floor,
            batch_rows: &batch_rows,
            controller_rows: &controller_rows,
            kernel_list: &kernel_list,
            kernel_ns: &kernel_ns,
            portable: portable.as_ref(),
            robust: [&robust_one, &robust_two, &robust_serial, &robust_given],
            robust_identical,
            objective_rows: &objective_rows,
            function_rows: &function_rows,
        });
        crate::output::write_bytes(&path, text.as_bytes())?;
        Some(path)
    };
    Ok(BenchReport { lines, docs })
}

/// One controller's tuning on both kernels.
struct ControllerRow {
    kind: ControllerKind,
    /// Best wall seconds on the scalar lockstep and on `SimdPath::Auto`.
    walls: [f64; 2],
    /// Whether every run found the same gains and fitness, bit for bit.
    identical: bool,
}

/// Everything the performance document shows.
struct Document<'a> {
    cores: usize,
    threads: usize,
    /// [`cpu_name`].
    cpu: Option<String>,
    load_before: Option<String>,
    load_after: Option<String>,
    /// [`speed_probe`] at the start and at the end of the run.
    probe: [f64; 2],
    one: &'a Timed,
    two: &'a Timed,
    balance: Balance,
    without: &'a TuneResult,
    identical: bool,
    floor: f64,
    per_controller: &'a [(&'static str, f64)],
    swarm_rows: &'a [Row],
    horizon_rows: &'a [Row],
    /// (lanes, floor ns/period).
    lane_floor: &'a [(usize, f64)],
    /// (batch size, best wall seconds of the short tuning on the scalar lockstep and on the
    /// vector kernel).
    batch_rows: &'a [(usize, [f64; 2])],
    controller_rows: &'a [ControllerRow],
    kernel_list: &'a [(&'static str, SimdPath)],
    /// ns/period by `kernels::LANES` (rows) and `kernel_list` (columns).
    kernel_ns: &'a [Vec<f64>],
    /// The paper's tuning on the portable build, on `threads` threads (none if that is the
    /// build `SimdPath::Auto` takes).
    portable: Option<&'a TuneResult>,
    /// Robust tunings: worst first on 1 and 2 threads, given order on 2.
    robust: [&'a robust::RobustRun; 4],
    robust_identical: bool,
    objective_rows: &'a [ObjectiveRow],
    function_rows: &'a [functions::FunctionTiming],
}

/// A robust tuning under another objective than the worst case, worst first on `threads`.
struct ObjectiveRow {
    name: &'static str,
    /// Side by side (`SimdPath::Auto`) and one at a time (`SimdPath::Scalar`).
    runs: [robust::RobustRun; 2],
    /// Whether both found the same gains and fitness, bit for bit.
    identical: bool,
}

/// The document under `docs/` that the bench writes on a CPU whose vector kernel prefers
/// `isa`: one per instruction set, each regenerated only on such a CPU.
pub(crate) fn docs_file(isa: InstructionSet) -> &'static str {
    match isa {
        InstructionSet::Avx512 => "PERFORMANCE.md",
        InstructionSet::Avx2 => "PERFORMANCE-AVX2.md",
        _ => "PERFORMANCE-portable.md",
    }
}

fn document(d: &Document<'_>) -> String {
    let mut s = String::new();
    let threads = d.threads;
    let (one, two) = (&d.one.result, &d.two.result);
    let speedup = one.wall_seconds / two.wall_seconds;
    let saved = d
        .without
        .simulated_periods
        .saturating_sub(two.simulated_periods);
    let ismc = d.per_controller.first().map_or(f64::NAN, |c| c.1);
    let verdict = |ok: bool| if ok { "met" } else { "**missed**" };
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        "# Performance\n\n\
         Regenerated by `cargo xtask bench` (release build); every number below comes from that \
         run. Do not edit by hand.\n\n\
         Machine: {} logical cores ({}); 1-minute load average {} before the run and {} after it \
         (other processes on the machine inflate wall times, so every figure is the fastest of \
         interleaved rounds: {TUNING_ROUNDS} of each full tuning, {NS_ROUNDS} of each ns/period \
         figure). The CPU time next to each full tuning says how many cores the run actually \
         got: when the {threads}-thread run keeps well under {threads} cores busy, other \
         processes held them, and its wall time and speed-up say more about the machine than \
         about the code.\n",
        d.cores,
        d.cpu.as_deref().unwrap_or("CPU unknown"),
        d.load_before.as_deref().unwrap_or("unknown"),
        d.load_after.as_deref().unwrap_or("unknown"),
    );
    let change = probe_change(d.probe);
    let _ = writeln!(
        s,
        "Speed probe: the floor loop ({LANES} lanes on one thread, the fastest of {NS_ROUNDS}) ran \
         {:.1} ns per period at the start of the run and {:.1} at its end ({:+.1} %). The load \
         average counts only this machine's processes; a virtual machine also shares its host, \
         whose other tenants can slow it for minutes at a time. Compare two of these files by \
         their probes before reading a difference in their figures as a change of the code.{}\n",
        d.probe[0],
        d.probe[1],
        percent(change),
        if change.abs() > PROBE_TOLERANCE {
            format!(
                " **The machine's speed changed by more than {:.0} % during this run**: \
                 figures measured early in it and late in it are not comparable.",
                100.0 * PROBE_TOLERANCE
            )
        } else {
            String::new()
        }
    );
    let best_vector_ns = d
        .kernel_ns
        .iter()
        .flat_map(|row| row.iter().skip(1))
        .copied()
        .fold(f64::INFINITY, f64::min);
    let scalar_ns_16 = d
        .kernel_ns
        .iter()
        .zip(kernels::LANES)
        .find(|(_, lanes)| *lanes == 16)
        .and_then(|(row, _)| row.first().copied())
        .unwrap_or(f64::NAN);
    let [robust_one, robust_two, robust_serial, robust_given] = d.robust;
    let sphere = |threads: usize| {
        d.function_rows
            .iter()
            .find(|r| {
                r.function == "sphere-30"
                    && r.threads == threads
                    && r.setting.starts_with("default")
            })
            .map_or(f64::NAN, |r| r.best_ms)
    };
    let robust_cpu = |r: &robust::RobustRun| {
        r.cpu.map_or_else(String::new, |c| {
            format!(
                " (CPU {c:.1} s: {:.2} cores busy)",
                c / r.result.wall_seconds
            )
        })
    };
    let _ = writeln!(
        s,
        "Instruction set: **{}** detected; the vector kernel prefers **{}** (`scenarios::InstructionSet::preferred`).\n\n\
         ## Targets of the speed work: vector lanes, the robust race, cheap fitness\n\n\
         | Figure | Measured | Target | |\n|---|---|---|---|\n\
         | The paper's nominal tuning, 20 × 200, {threads} threads | {:.2} s{} | ≤ 1.5 s (stretch ≤ 0.5 s) | {} |\n\
         | Robust ISMC-RRCF tuning, 20 × 200 over {} samples (worst case), {threads} threads | {:.1} s{} | ≤ 20 s | {} |\n\
         | The same, 1 thread | {:.1} s{} | | |\n\
         | The same, samples one at a time (`SimdPath::Scalar`), {threads} threads | {:.1} s{} | (side by side: {:.2}×) | |\n\
         | The same, one at a time in their given order, {threads} threads | {:.1} s{} | (the race and side by side: {:.2}×) | |\n\
         | Robust tuned gains, all four runs | {} | bit-identical | {} |\n\
         | ns/period, ISMC-RRCF, amortized over full vectors (best vector kernel and lane count below) | {best_vector_ns:.1} (scalar lockstep at 16 lanes: {scalar_ns_16:.1}) | ≤ 12 | {} |\n\
         | sphere-30, 30 × 500, default settings, 1 / 2 threads | {:.2} / {:.2} ms | ≤ 2 ms | {} |\n\
         {}",
        InstructionSet::detect().name(),
        InstructionSet::preferred().name(),
        two.wall_seconds,
        cpu_note(d.two),
        verdict(two.wall_seconds <= 1.5),
        robust::SAMPLES,
        robust_two.result.wall_seconds,
        robust_cpu(robust_two),
        verdict(robust_two.result.wall_seconds <= 20.0),
        robust_one.result.wall_seconds,
        robust_cpu(robust_one),
        robust_serial.result.wall_seconds,
        robust_cpu(robust_serial),
        robust_serial.result.wall_seconds / robust_two.result.wall_seconds,
        robust_given.result.wall_seconds,
        robust_cpu(robust_given),
        robust_given.result.wall_seconds / robust_two.result.wall_seconds,
        if d.robust_identical {
            "bit-identical"
        } else {
            "different"
        },
        verdict(d.robust_identical),
        verdict(best_vector_ns <= 12.0),
        sphere(1),
        sphere(2),
        verdict(sphere(1) <= 2.0 && sphere(2) <= 2.0),
        d.portable.map_or(String::new(), |p| format!(
            "\nThe paper's nominal tuning on the portable build (`SimdPath::Portable`), {threads} \
             threads: {:.2} s, {:.2}× the time of `SimdPath::Auto` ({}); tuned gains {}.\n",
            p.wall_seconds,
            p.wall_seconds / two.wall_seconds,
            InstructionSet::preferred().name(),
            if p.gains == two.gains && p.fitness.to_bits() == two.fitness.to_bits() {
                "bit-identical"
            } else {
                "**different**"
            }
        )),
    );
    let _ = writeln!(
        s,
        "## Earlier targets\n\n\
         | Figure | Measured | Target | |\n|---|---|---|---|\n\
         | Full tuning, ISMC-RRCF 20 × 200 ({} simulations of 50 s), {threads} threads | {:.2} s{} | ≤ 5 s | {} |\n\
         | Full tuning, 1 thread (`scenarios::run_swarm`, recording each batch's work) | {:.2} s{} | | |\n\
         | Speed-up 1 → {threads} threads | {speedup:.2}× | ≥ 1.8× | {} |\n\
         | Speed-up bound from the work balance ({} batches per generation: static halves / best schedule) | {:.2}× / {:.2}× | | |\n\
         | Simulations/s, {threads} threads | {:.0} | | |\n\
         | ns per control period, ISMC-RRCF, one thread, 5 lanes in lockstep | {ismc:.1} ({:.2} ms per 50-s simulation) | ≤ 80 ns (≤ 4 ms) | {} |\n\
         | Floor: the same loop without controller logic | {:.1} ns | | |\n\
         | Steps saved by exact early abandon | {saved} of {} ({:.1} %) | reported | |\n\
         | Tuned gains with and without early abandon, 1 and {threads} threads | {} | bit-identical | {} |\n",
        two.evaluations,
        two.wall_seconds,
        cpu_note(d.two),
        verdict(two.wall_seconds <= 5.0),
        one.wall_seconds,
        cpu_note(d.one),
        verdict(speedup >= 1.8),
        batches_per_generation(),
        d.balance.halves,
        d.balance.best,
        two.evaluations as f64 / two.wall_seconds,
        ismc * 50_000.0 * 1e-6,
        verdict(ismc <= 80.0),
        d.floor,
        d.without.simulated_periods,
        100.0 * saved as f64 / d.without.simulated_periods.max(1) as f64,
        if d.identical {
            "bit-identical"
        } else {
            "different"
        },
        verdict(d.identical),
    );
    let _ = writeln!(
        s,
        "## Controller overhead over the floor\n\n\
         One thread, five simulations of the paper's 50-s run on the scalar lockstep, \
         each controller as its concrete type (as the tuner runs it), best of {NS_ROUNDS}. The \
         floor holds u constant: y = N(x) and the four RK4 stages only.\n\n\
         | Controller | ns/period | floor | ratio | target ≤ 1.5 |\n|---|---|---|---|---|"
    );
    for (name, ns) in d.per_controller {
        let _ = writeln!(
            s,
            "| {name} | {ns:.1} | {:.1} | {:.2} | {} |",
            d.floor,
            ns / d.floor,
            verdict(ns / d.floor <= 1.5)
        );
    }
    let _ = writeln!(
        s,
        "\n## Scaling\n\n\
         ISMC-RRCF tunings of {SCALING_GENERATIONS} generations (generation 0 and {SCALING_GENERATIONS} updates: {}·m simulations) without early abandon on one thread (best of {SCALING_ROUNDS}), so the \
         work is exactly evaluations × periods. Cost is linear when ns/period (wall / periods) \
         stays constant down each table.\n\n\
         | Swarm | Simulations | Periods | Wall [s] | ns/period |\n|---|---|---|---|---|",
        SCALING_GENERATIONS + 1
    );
    let table = |s: &mut String, rows: &[Row]| {
        for r in rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2} | {:.1} |",
                r.label, r.evaluations, r.periods, r.wall, r.ns_per_period
            );
        }
    };
    table(&mut s, d.swarm_rows);
    let _ = writeln!(
        s,
        "\n| Horizon | Simulations | Periods | Wall [s] | ns/period |\n|---|---|---|---|---|"
    );
    table(&mut s, d.horizon_rows);
    let _ = writeln!(
        s,
        "\n## Lanes and batches\n\n\
         The floor loop by the number of simulations in one lockstep (one thread, best of {}): \
         more lanes overlap more dependency chains, until the core's throughput is the limit.\n\n\
         | Lanes | ns/period |\n|---|---|",
        NS_ROUNDS.div_ceil(5)
    );
    for (lanes, ns) in d.lane_floor {
        let _ = writeln!(s, "| {lanes} | {ns:.1} |");
    }
    let _ = writeln!(
        s,
        "\n## Kernels, lanes and instruction sets\n\n\
         ns per control period and lane, ISMC-RRCF on the paper's 50-s run, one lockstep of \
         that many lanes on one thread, the lanes' gains spread ±15 % around the tuned gains \
         (k, ξ, μ; `xtask/src/bench/kernels.rs`), best of {KERNEL_ROUNDS} interleaved rounds. \
         The scalar lockstep computes lane by lane; the vector kernel (`scenarios::SimdPath`) \
         computes blocks of {} lanes ({}; {} for batches of more than {}), of {} to {} as the \
         batch needs (AVX2: a batch of 10 in one block of {}, 20 in two of {}) or of {} (the \
         portable build; `scenarios::InstructionSet::block`), and every kernel gives the same \
         bits (`crates/scenarios/tests/vector.rs`). A block costs about the same however few \
         of its lanes are live.\n",
        InstructionSet::Avx512.block(1),
        InstructionSet::Avx512.name(),
        InstructionSet::Avx512.block(usize::MAX),
        InstructionSet::Avx512.block(1),
        InstructionSet::Avx2.block(1),
        InstructionSet::Avx2.block(16),
        InstructionSet::Avx2.block(10),
        InstructionSet::Avx2.block(20),
        InstructionSet::Portable.block(1),
    );
    let mut header = String::from("| Lanes |");
    let mut rule = String::from("|---|");
    for (name, _) in d.kernel_list {
        let _ = write!(header, " {name} |");
        rule.push_str("---|");
    }
    let _ = writeln!(s, "{header}\n{rule}");
    for (lanes, row) in kernels::LANES.iter().zip(d.kernel_ns) {
        let cells: String = row.iter().map(|ns| format!(" {ns:.1} |")).collect();
        let _ = writeln!(s, "| {lanes} |{cells}");
    }
    let _ = writeln!(
        s,
        "\nThe batch size of the tuning (`TuneSettings::batch_size`, the lanes of each \
         lockstep), on a tenth of the paper's run (20 particles × 20 generations, early abandon \
         on) and {threads} threads, best of two, on the scalar lockstep and on the vector kernel \
         ({}, forced with `SimdPath::Force`). Early abandon empties the lanes of a batch one by \
         one, which the scalar lockstep turns into saved work and a vector block does not, so \
         `SimdPath::Auto` keeps batches of fewer than `InstructionSet::auto_min_lanes` ({} \
         here; {} with AVX-512, {} with AVX2, {} with the portable build) on the scalar \
         lockstep; the default batch is 10 (`TuneSettings::default`). The result does not \
         depend on either choice.\n\n\
         | Batch size | Scalar lockstep [s] | Vector kernel [s] |\n|---|---|---|",
        InstructionSet::preferred().name(),
        InstructionSet::preferred().auto_min_lanes(),
        InstructionSet::Avx512.auto_min_lanes(),
        InstructionSet::Avx2.auto_min_lanes(),
        InstructionSet::Portable.auto_min_lanes(),
    );
    for (batch, [scalar, vector]) in d.batch_rows {
        let _ = writeln!(s, "| {batch} | {scalar:.2} | {vector:.2} |");
    }
    let _ = writeln!(
        s,
        "\nEvery IPMC controller has a lane form of its law on the vector kernel. Each one's \
         tuning on the paper's scenario, 20 particles × {CONTROLLER_GENERATIONS} generations \
         (the budget `docs/CONTROLLERS.md` explores the PI-RRCF and PID boxes with), the default batch, \
         {threads} threads, best of two interleaved runs on the scalar lockstep \
         (`SimdPath::Scalar`) and on the default `SimdPath::Auto`:\n\n\
         | Controller | Scalar lockstep [s] | Auto [s] | Speed-up | Tuned gains |\n|---|---|---|---|---|"
    );
    for row in d.controller_rows {
        let [scalar, auto] = row.walls;
        let _ = writeln!(
            s,
            "| {} | {scalar:.2} | {auto:.2} | {:.2}× | {} |",
            row.kind.name(),
            scalar / auto,
            if row.identical {
                "bit-identical"
            } else {
                "**different**"
            }
        );
    }
    let _ = writeln!(
        s,
        "\n## The optimizer on cheap functions\n\n\
         30 particles × 500 generations of the 30-dimensional sphere and Rastrigin functions \
         (`xtask/src/bench/functions.rs`), each run inside a rayon pool of 1 or 2 threads, \
         best and median of {FUNCTION_ROUNDS} interleaved rounds. The default \
         (`pso::Parallelism::Auto`) evaluates a generation cheaper than \
         `Parallelism::AUTO_THRESHOLD_IN_POOL` (12 µs: the solver runs on a worker of the \
         pool) on the calling thread; the old default handed every \
         generation's batches of 4 to the pool. Both give bit-identical runs.\n\n\
         | Function | Threads | Setting | Best [ms] | Median [ms] |\n|---|---|---|---|---|"
    );
    for r in d.function_rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {:.2} |",
            r.function, r.threads, r.setting, r.best_ms, r.median_ms
        );
    }
    let _ = writeln!(
        s,
        "\n## Robust tuning\n\n\
         ISMC-RRCF, 20 × 200 (SPEC §5's budget), worst case over {} samples of \
         `crates/scenarios/scenarios/robust.toml`'s set, weight 1: cost = nominal ISE + the \
         worst sample's. Samples raced worst first (the default, `SampleOrder::WorstFirst`: \
         the order the global best's sample costs give, fixed per generation) abandon a \
         candidate sooner than in their given order. Side by side (the default, \
         `SimdPath::Auto`), a batch's candidates run the first two samples together, one at a time, then every \
         sample after it at once on the vector kernel, a lane per candidate and sample, a \
         candidate's lanes ending together; one at a time (`SimdPath::Scalar`), every sample \
         runs for the batch's candidates still in the race on the scalar lockstep. The tuned \
         gains are bit-identical.\n\n\
         | Order, samples, threads | Wall [s] | CPU [s] | Periods simulated |\n|---|---|---|---|",
        robust::SAMPLES
    );
    for (label, r) in [
        ("worst first, side by side, 1", robust_one),
        (
            &format!("worst first, side by side, {threads}")[..],
            robust_two,
        ),
        (
            &format!("worst first, one at a time, {threads}")[..],
            robust_serial,
        ),
        (
            &format!("given, one at a time, {threads}")[..],
            robust_given,
        ),
    ] {
        let _ = writeln!(
            s,
            "| {label} | {:.1} | {} | {} |",
            r.result.wall_seconds,
            r.cpu.map_or_else(|| "—".to_owned(), |c| format!("{c:.1}")),
            r.result.simulated_periods
        );
    }
    let _ = writeln!(
        s,
        "\nRobust tuned gains {:?}, fitness {:.6e}.",
        robust_one.result.gains, robust_one.result.fitness
    );
    let _ = writeln!(
        s,
        "\nThe other objectives over the same samples, worst first, {threads} threads: side by \
         side (`SimdPath::Auto`; under mean + 1·std, which abandons no candidate, every sample \
         of a batch at once) against one at a time (`SimdPath::Scalar`).\n\n\
         | Objective | Side by side [s] | One at a time [s] | Speed-up | Tuned gains |\n\
         |---|---|---|---|---|"
    );
    for row in d.objective_rows {
        let [lanes, scalar] = &row.runs;
        let _ = writeln!(
            s,
            "| {} | {:.1} | {:.1} | {:.2}× | {} |",
            row.name,
            lanes.result.wall_seconds,
            scalar.result.wall_seconds,
            scalar.result.wall_seconds / lanes.result.wall_seconds,
            if row.identical {
                "bit-identical"
            } else {
                "**DIFFERENT**"
            }
        );
    }
    let _ = writeln!(
        s,
        "\n## The tuned gains\n\n\
         ISMC-RRCF, seed 1, 20 × 200, ISE: {:?}, ISE = {:.6e}; the paper's gains give \
         3.6761e-4 (SPEC §4 self-check). {} of {} evaluations were abandoned early, {} \
         diverged.\n",
        one.gains, one.fitness, two.abandoned, two.evaluations, two.failed
    );
    if InstructionSet::preferred() == InstructionSet::Avx512 {
        s.push_str(NOTES);
    } else {
        s.push_str(OTHER_NOTES);
    }
    s
}

/// The notes of a document for a CPU without AVX-512.
const OTHER_NOTES: &str = "## Notes\n\n\
How the loop was made fast, what did not pay and what the profile shows: \
`docs/PERFORMANCE.md`, written on a CPU with AVX-512 (a Zen 4 EPYC). On a CPU with AVX2 and \
without AVX-512 (a Zen 3 EPYC, where this file was first written), these choices were measured \
again, in throwaway runs of the paper's tuning on two threads, interleaved, then in the tables \
above. `SimdPath::Auto` had taken the portable build there (the AVX2 build had been measured \
slower only when forced on the AVX-512 machine, where it ran with AVX-512 enabled), and the \
AVX2 build ran the paper's tuning about twice as fast (2.6–3.0 s against 4.7–5.4 s). A batch \
of 10 ran faster in one block of 12 lanes than in two of 8 or one of 16 (2.6–3.3, 3.5–4.0 \
and 3.1–4.2 s), hence `InstructionSet::block`'s blocks of 4 to 16 lanes. The AVX2 build beat \
the scalar lockstep from batches of 3 (the batch table above; at 2 it was faster in two of \
four runs), hence `InstructionSet::auto_min_lanes`. The swarm's random streams transpose their ChaCha blocks \
with AVX2 shuffles (they had done it word by word): sphere-30 on one thread about 17 % \
faster in interleaved throwaway runs. The AVX2 kernel has almost no gathers (the compiler \
loads the odd power's rows lane by lane) and no fused multiply-adds, like the others, so \
every path gives the same bits. Tried and dropped there: the odd power's i64 → f64 \
conversion by the exact 1.5·2⁵² addition in place of the scalar conversions that AVX2 and \
SSE2 lack (2 % faster at 10 lanes on AVX2, 15 % slower on the portable build). What \
stayed later: the odd power makes that float from the biased exponent and M_i through the \
fraction bits of 2⁵² (two small integers, no carry into the exponent), and tests for special \
inputs with float comparisons (AVX2 has no unsigned 64-bit one); and the kernel reads r(t) \
and d(t) from a table the loop keeps after its first run, where each run had evaluated them \
four times a period (off the lanes' chains, but about 7 % of a 10-lane period's \
instructions); and the RK4 stages' table lookups skip the inside-the-table check when every \
lane holds a kept interval inside the table; and each block of lanes as one struct of \
arrays (`LoopBlock` and the laws' blocks, where every value had had its own vector of \
blocks, whose pointer and length were reloaded and whose index was checked after every \
store), and the lane reductions (the kept-interval check, the odd power's special-lane test, \
the kernel's finite-command and early-abandon tests) four lanes, one AVX2 vector, at a time \
with an exit at the first four that decide (a fold over a block of 12 had packed the flags to \
bytes first, and `contains` had tested and branched lane by lane): 695.7M → 603.8M \
instructions for seven 50-s runs at 10 lanes (commits 4c34505 and bfccf52); the struct \
blocks alone took the Zen 3 from 15.6–17.0 to 13.5–13.6 ns per lane-period at 64 lanes and \
the paper's tuning from 1.89–1.97 to 1.79–1.85 s (interleaved runs in commit 4c34505). Then \
the table's lane lookups report one all-inside flag rather than a `[bool; B]` (for blocks of \
8, the portable build's and AVX2's for batches of 5 to 8, the compiler had built the flags \
bit by bit in a general register): on the Zen 2, 8 lanes 145–151 → 132–145 ns per period with \
AVX2 and 321 → 293 on the portable build, and the paper's tuning 2.36–2.65 → 2.26–2.30 s \
(interleaved runs in commit a28c633; the same bits). Tried and dropped later: the table's four-lane \
reductions as one closure-generic helper (slower at 10 lanes); the same reduction for the RK4 \
stages' domain count (more instructions) and for the per-lane inside flags before they became \
one flag (0.1 % fewer); \
the kept-interval check as a sum of the centres' differences (more); blocks of 4 for a batch \
of 10 (the paper's tuning about 3.0 s against 2.0); the swarm's ChaCha blocks in two halves \
of eight, one register per row (8 % more instructions: AVX2 rotates by 12 and 7 in three \
instructions); and the swarm update's last partial block of 8 as blocks of 4, 2 and 1 (4 % \
fewer instructions, 6 % slower). Each was measured in its commit: instruction counts from \
`valgrind --tool=callgrind` and interleaved wall times of 10 and 64 lanes, on AVX2 and the \
portable build.\n";

/// How the loop is made fast, and what the profile showed; fixed text under the measured
/// figures.
const NOTES: &str = "## How the loop is made fast\n\n\
Each step below was measured before it stayed (instruction counts from \
`valgrind --tool=callgrind` of five lanes of the paper run, which do not depend on what else \
the machine is doing, and best-of-N wall times). The figures before this work (102 ns per \
period, 11.2 s for the full tuning on two threads) are this file at commit eb78e43.\n\n\
- **Lockstep.** `TuningFitness::cost_batch` runs each PSO batch (10 particles by default; two \
batches split over two threads) in lockstep: the simulations advance period by period and \
stage by stage together, so the CPU overlaps their independent dependency chains (the lanes \
table above), on the scalar lockstep (`ClosedLoop::evaluate_lockstep`) or, for batches of 8 \
or more, on the vector kernel below. Finished lanes (abandoned or \
diverged) leave the loop at once. The path is monomorphized on the controller type. \
`tests/lockstep.rs` holds it to the plain `ClosedLoop::run` sample by sample (1e-9) for every \
controller.\n\
- **K(x) and N(x) from a table.** `Plant::output_and_gain` reads √G/x and √G/G′ from 257 \
degree-5 interpolants on [0, 16) (Estrin's scheme; `ipmc-plant/src/model/table.rs`, accuracy \
in `docs/MODEL.md`): 3.8 ns per evaluation in throughput (`cargo bench -p ismc-rrcf-scenarios --bench \
simulation -- --quick output_and_gain`) against 17–24 ns for the fused `exp`/`ln` closed form \
it replaced (this file at commit eb78e43), with no libm call left in the plant's stages. y = N(x_k) \
shares its evaluation with the first RK4 stage.\n\
- **s^{5/7} without libm `pow`.** `ismc::OddPower::apply` is table-driven (`ismc/src/power.rs`: \
an exact split of the exponent part, a 256-entry log table, a 512-entry double-double exp2 \
table, short polynomials), within 1 ulp of `powf`: 5.7 ns against 11.1 ns per call over five \
independent lanes (`cargo bench -p ismc-rrcf-ismc --bench odd_power -- --quick`).\n\
- **No per-stage domain search.** The stage loops only raise a flag when a state leaves \
x ≥ 0; the lanes are searched only then (a fifth fewer instructions in the floor loop).\n\
- **Outputs before controls.** y_k of every lane first, then the controllers, so the control \
chains, which start from y, overlap better.\n\
- **Reciprocals cached.** ISMC-RRCF multiplies by −1/κ and −1/(c·L_g h) instead of dividing \
(the same u to an ulp).\n\
- **Exact early abandon.** Each particle's personal best is its cutoff; the tuned gains are \
bit-identical with and without.\n\
- **The vector kernel** (`crates/scenarios/src/simulate/vector.rs`): the loop by \
blocks of lanes, each step the scalar step lane by lane in the same order (no FMA), inlined \
under `pulp`'s run-time dispatch so the compiler vectorizes it for AVX-512 or AVX2 (the \
`unsafe` stays in `pulp`). What stayed, each measured with throwaway examples on this machine \
(best of 9): the dispatch through `pulp::WithSimd` (a closure given to `vectorize` was not \
inlined and ran as scalar code), one gather per coefficient with provably in-range indices, \
only K(x) in the RK4 stages (half the table work), the four stages in registers block by \
block, and blocks of 16 lanes with AVX-512 (about 35 ns per lane-period at 16 and 32 lanes, \
against about 50 for blocks of 8 and for the scalar lockstep, before the next two steps). Then \
two loops that the compiler had left scalar: the metrics, stored through the blocks of \
separate vectors it could not prove apart (now updated on local copies), and the RK4 \
step's domain flags with their branchy select (now counted without branches, the rare select \
out of line): about 30 % less time per lane-period (interleaved runs of 32 lanes of the same \
gains on a loaded machine, best of 5 each). Then the kept intervals \
(`ipmc_plant::model::LaneIntervals`): a block's table coefficients stay in a small buffer \
and are read from there, instead of gathered, while every lane's state stays in the interval \
it was last evaluated in, which is almost always the case from one RK4 stage to the next and \
from one period to the next; the gathers had been nearly half of the profile, and this took \
about a quarter off per lane-period, measured the same way (the same bits: the coefficients \
are the table's). Then plain lane loops instead of `core::array::from_fn` in the laws and the \
RK4 gain: the compiler had left some of those calls out of line, as baseline SSE2 code on \
the loop's critical path (about 5 % of the profile; interleaved runs in commit 5206f92). \
Then blocks of 32 lanes (four vectors) with AVX-512 for batches of more than 16 \
(`scenarios::InstructionSet::block`): at 16 lanes the kernel still waits on its dependency \
chains, and four vectors per step give the core more of them to overlap (the kernels table: \
20, 32 and 64 lanes; the runs against blocks of 16 in commit 96cd5cc). Then the kept \
intervals by their centre: the check that every lane is still in its interval had compiled \
to scalar code (each lane's index moved out of the vector and compared in a general \
register, about 100 instructions per table evaluation, four evaluations per period); each \
lane's interval centre n is now kept as the exact float (s + R) − R and compared in vector \
registers with one AND-reduced flag, and t = 16·x − n takes n from the kept centre, so t \
no longer waits for the rounding that finds the interval; the lanes outside the table take \
the closed forms in one cold out-of-line function (the inlined per-lane copies of `exp`, \
`ln` and `sqrt` had spread the hot loop over 53 KB of code, now 26 KB): about 13 % less \
time per lane-period at 10 lanes and 20 % at 32 (interleaved runs in commit 5e95b2c; the \
same bits). Then loads the store buffer can forward: the compiler had stored some 16-lane \
arrays as two vectors and read them back in pieces of 1 + 8 + 4 + 2 + 1 lanes, which wait \
until the stores reach the cache (the table's output interpolant, computed in a loop of its \
own before the product with x; the table results kept in memory for the cold closed-form \
call; the ISMC-RRCF integral, stored lane by lane under a condition); now one lane loop, \
values in and out of the cold call, and a select on every lane: about 11 % less at 10 lanes \
(interleaved runs in commit ca94ab6; the same bits; the same select in the PID lanes \
measured no faster and was left out). Then the table's s = 16·x from x itself rather than \
from the value selected inside the table, so that t no longer waits for the inside test at \
each of the four evaluations (a lane outside gets a meaningless s, and the closed forms \
replace its values): 195.5 → 182.6 ns per period at 1 lane, 20.3 → 19.3 per lane-period \
at 10 lanes (interleaved runs in commit cd61b49; the same bits). What did not pay: copying each lane's interval row instead of gathering \
(slower), the AVX2 build against the portable one (slower here, its gathers), blocks of 24 \
(slower at 32 lanes) and of 64 (no faster at 64 and 128 lanes), the RK4 slopes summed as \
they come so that fewer values stay live (no faster), the kept centres checked by a count \
of differing lanes (no faster: the compiler counted the mask bit by bit), one all-inside \
flag in place of the per-lane inside flags (much slower, 34.7 against 23.6 ns at 10 lanes), \
the reference and disturbance computed for the whole run before the loop (no faster), \
the odd power's special-lane test taken off its chain (slower: the compiler's code for \
the rest changed), its R·y split into a 32-bit product that waits for the table and one \
that does not (the compiler joined them again), and the odd power's table rows kept from \
the last period like the intervals (s moves too much: 2.6 % of periods in the same row). \
Early abandon empties a batch lane \
by lane, and a block costs the same until its last lane ends, so `SimdPath::Auto` keeps \
small batches on the scalar lockstep (`InstructionSet::auto_min_lanes`: fewer than 4 lanes \
with AVX-512, fewer than 8 with AVX2 and the portable build; 8 for all before the steps \
above, the batch table above).\n\
- **Robust races** (`crates/scenarios/src/robust.rs`): the samples of a robust candidate run \
worst first, in the order the global best's sample costs give (fixed per generation, so it \
does not depend on the threads), each sample's cost kept at its index so that a completed \
candidate costs the same bits in any order.\n\
- **Robust samples side by side.** One at a time, the samples after the first ran for the \
few candidates of a batch still in the race, one or two lanes, where a lockstep is slowest \
(the lanes table). Under the worst case a sample's cutoff does not change as the others \
complete, so after the first two samples (which abandon most candidates; one or three \
measured slower, `ONE_AT_A_TIME` in `robust.rs`) every remaining sample of every candidate \
still in the race runs at once: \
one batch on the vector kernel with each lane on its own sample's plant (per-lane \
coefficients of N, K and a, and Δ), a candidate's lanes one group that ends together when \
one of them passes its cutoff. A candidate whose lanes all complete steps through the race \
as before, so costs and tuned gains are bit-identical to one at a time (the robust table). \
Under q95 and mean + k·std the lanes have no cutoff and run to their end; the candidate's \
bound is then checked sample by sample in the race's order, as one at a time, and under mean \
+ k·std with k > 0, which abandons nothing, every sample runs side by side from the first \
(the objectives table).\n\
- **Serial generations for cheap fitness** (`crates/pso/src/solver.rs`, `Parallelism::Auto`): \
a generation measured below the hand-off threshold runs on the calling thread with no rayon \
call; the same batches either way. There the update of Eqs. (11)-(12) runs for the whole \
swarm in one call (it had been one call per batch of 4), and a generation below 6 µs is \
timed again only every eighth generation (reading the clock twice had been about 2 % of a \
sphere-30 generation): sphere-30 on one thread 2.05 → 1.97 ms in interleaved runs (commit \
c7eb805; the same bits). On a worker of the pool the threshold is 12 µs \
(`Parallelism::AUTO_THRESHOLD_IN_POOL`; 50 µs from other threads, which must wake the \
workers): Rastrigin-30 on two threads 6.9 → 6.0 ms in throwaway runs, sphere-30 still \
serial (parallel it takes 3.3 ms against 2.0). A generation after one in the pool comes back \
to the calling thread only below three quarters of the threshold: Rastrigin-30's 14 µs had \
sent about a fifth of its generations back and forth (7.2 → 6.5 ms on two threads, best of 4 \
interleaved throwaway runs on a busy machine, where `Parallel` took 6.0). Later a generation \
in the pool is timed only every eighth generation as well: reading the clock around each of \
Rastrigin-30's 8 batches had left `Auto` 0.19-0.49 ms behind `Parallel` (5.4-7.9 ms) on two \
threads of a Zen 2, and -0.02-0.14 ms behind after (interleaved throwaway runs; the same bits).\n\
- **The update in blocks** (`crates/pso/src/solver.rs`, `update_dims`): Eqs. (11)-(12) by \
blocks of 8 dimensions as arrays, the last partial block taken from the block that ends the \
particle, so a 30-dimension particle runs as vector code throughout (the compiler had run \
its tail as scalar code with branches), and the words of as many dimensions as the \
stream's buffer holds read in place (`Stream::take_most`), where every second generation \
had copied a particle's words with `memmove` (about 5 % less time on sphere-30, interleaved \
runs in commit cb399e4); the same bits (`bulk_update_is_the_update_one_draw_at_a_time`).\n\
- **Tried and dropped.** A structure-of-arrays lockstep (one vector per quantity, zipped \
iterators): more instructions than the per-lane structs (callgrind). Inlined polynomial \
`exp`/`ln` for the closed form: slower than libm (this file at commit eb78e43); the table \
removed both instead. Forcing `numerator` of the ISMC law inline: no change. Other batch \
sizes: the batch table above. A refilling lockstep (each lane with its own period index and \
the reference and disturbance precomputed for the run, so a finished lane takes the next \
particle at once and both threads share one queue per generation): the per-lane bookkeeping \
cost more per period than the better balance saved, in alternating runs against this code. \
In the swarm's streams: the ChaCha rotations by 16 and 8 as byte shuffles, to take them off \
the port that `vprold` shares (1.42 against 1.27 cycles per word); a particle's words copied \
across the buffer's refill so that its dimensions run as one range (sphere-30 2.28 against \
1.97 ms).\n\n\
## What the profile shows\n\n\
`perf record -e cpu-clock` of the vector kernel (AVX-512, 32 lanes in one block of 32 with \
spread gains, a throwaway example): 96 % in the inlined kernel and flat. The largest are the \
kept-interval checks (about 12 %: the first instruction that waits on each stage's state), \
Estrin's polynomials (about 12 %), the odd power (about 10 %) and the RK4 stage arithmetic; \
the reference and disturbance waveforms (once per period for all lanes) about 4 %. No libm \
function and almost no gather is left. The paper's tuning runs 10 lanes per thread in a \
block of 16, and a block of 16 costs about the same per period with 1 live lane as with 16 \
(about 195 ns, throwaway runs after the steps above), against about 135–150 ns for one lane \
on the scalar lockstep, which is that lane's dependency chain. What holds the block is not \
that chain's control half: before the last two steps, with the law fed the previous \
period's output (off the chain, a throwaway that changes the run) and without the metrics, \
the abandon check and the waveforms, a block of 16 still cost about 80 % of its full \
period. The samples gather on loads and on the first use of long-latency results (the \
boundary layer's division, the odd power's table reads); this machine has no hardware \
counters to tell the front end from memory ordering. Ablations (throwaway builds that change \
the run, interleaved, one lane in a block of 16, after the table step above: 183 ns against \
134 on the scalar lockstep) put most of the gap in the odd power: without it the block's \
period falls by about 51 ns, the scalar lane's by 17. Alone in a loop, s^{5/7} of 16 lanes \
has a latency of about 160 cycles against 90 for one scalar lane: its two levels of table \
reads are gathers (the exp2 row's index needs the log row's M_i, through a 64-bit `vpmullq`), \
where the scalar code has 5-cycle loads. Dropping the three RK4 table evaluations saves \
about 16 ns each. So a period of the paper's tuning is bounded by a chain of about 180 ns \
on this kernel, 1.8 s for its 201 generations of 50 000 periods before the swarm's own work \
and the batches' imbalance; the 1.5-s target needs about 150 ns, close to the scalar lane's \
own chain, and the bits fix the arithmetic of both. The \
two-thread wall time depends on how evenly the batches of \
a generation split (the balance bound above) and on other processes: a process that holds one \
core for part of the run stalls every generation's second half, which is why the full \
tunings are run in interleaved rounds and the fastest is kept.\n";

#[cfg(test)]
mod tests {
    use super::{percent, probe_change};

    #[test]
    fn a_probe_change_prints_in_tenths_of_a_per_cent_without_a_signed_zero() {
        let show = |probe: [f64; 2]| format!("{:+.1}", percent(probe_change(probe)));
        assert_eq!(show([40.1, 40.09]), "+0.0");
        assert_eq!(show([40.1, 40.1]), "+0.0");
        assert_eq!(show([40.0, 40.6]), "+1.5");
        assert_eq!(show([40.0, 35.0]), "-12.5");
    }
}
