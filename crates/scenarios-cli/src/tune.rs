//! `scenarios tune`: PSO tuning of one controller's gains (SPEC §5), result as JSON.

use std::io::IsTerminal as _;
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use pso::{Generation, Observer, StopReason};
use scenarios::{
    Checkpoints, ControllerConfig, ControllerKind, Criterion, Objective, RobustSettings, Scenario,
    ScenarioError, TuneCheckpoint, TuneSettings, tune, tune_robust, tune_robust_with_checkpoints,
    tune_with_checkpoints,
};

use crate::{CliError, Kind};

/// Tune a controller's gains by PSO on a scenario (default: the paper's, nominal).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    #[command(flatten)]
    stages: crate::StageArgs,
    /// The controller to tune; its search box is `ControllerKind::search_bounds`. The
    /// scenario's plant decides which it takes (ipmc: ismc-rrcf, pi-rrcf, pid; pendulum: ismc,
    /// pid).
    #[arg(long, value_enum)]
    controller: Kind,
    /// Seed of the swarm's random streams.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Swarm size m.
    #[arg(long, default_value_t = 20)]
    particles: usize,
    /// G_max, the number of generations after the initial swarm; default 200 (SPEC §5), or
    /// 40 with --robust (each candidate then runs 1 + samples simulations).
    #[arg(long)]
    generations: Option<usize>,
    /// Worker threads (a rayon pool of this size); default all cores. The result does not
    /// depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// The cost minimized.
    #[arg(long, value_enum, default_value_t = FitnessArg::Ise)]
    fitness: FitnessArg,
    /// Tune on the scenario's disturbed run (Figs. 12–13) instead of the nominal one.
    #[arg(long)]
    disturbed: bool,
    /// Scenario TOML file; default the embedded paper scenario. Its controller options
    /// (switching, boundary layer, realization, filters) are kept when the kind matches.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Simulate every candidate to the end (the result is the same; only slower).
    #[arg(long)]
    no_early_abandon: bool,
    /// An upper bound the tuned gains must respect, METRIC<=LIMIT, with METRIC one of
    /// chattering (Σ|Δu| per second, V/s), peak_u (max |u|, V) or overshoot (past the
    /// reference, output unit); repeatable, and added to the scenario's [constraints]. The
    /// swarm ranks candidates by Deb's rules (feasible first, then cost; infeasible by total
    /// violation).
    #[arg(long, value_name = "METRIC<=LIMIT")]
    constraint: Vec<scenarios::Bound>,
    /// Write the result here as JSON (atomically).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Robust tuning over the `[uncertainty_set]` of this scenario file (docs/ROBUSTNESS.md):
    /// cost = nominal criterion + weight · objective over the set's samples. The file is also
    /// the scenario unless --scenario is given.
    #[arg(long, value_name = "SET.toml")]
    robust: Option<PathBuf>,
    /// Robust objective over the sample costs: worst case, 95th percentile, or mean + k·std.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Worst, requires = "robust")]
    objective: ObjectiveArg,
    /// k of `--objective mean` (mean + k·std).
    #[arg(
        long,
        default_value_t = 1.0,
        requires = "robust",
        allow_negative_numbers = true
    )]
    std_weight: f64,
    /// Weight of the robust term against the nominal criterion.
    #[arg(
        long,
        default_value_t = 1.0,
        requires = "robust",
        allow_negative_numbers = true
    )]
    robust_weight: f64,
    /// Save the swarm's state to this file (atomically) after every --checkpoint-every
    /// generations, so that an interrupted run can be continued with --resume.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Generations between two checkpoints (default 1; the last generation is always saved).
    #[arg(long, value_name = "N")]
    checkpoint_every: Option<usize>,
    /// Continue the run saved in this checkpoint (made with the same options), and go on
    /// saving to it unless --checkpoint names another file. The result equals the
    /// uninterrupted run's, except wall_seconds.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
}

/// The default G_max of a robust tuning: 20 × 41 candidates × (1 + 16) runs (docs/ROBUSTNESS.md).
const ROBUST_GENERATIONS: usize = 40;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ObjectiveArg {
    Worst,
    Q95,
    Mean,
}

/// The robust part of the report.
#[derive(serde::Serialize)]
struct RobustReport {
    set: String,
    objective: String,
    weight: f64,
    samples: usize,
    seed: u64,
    /// The best gains' nominal criterion, robust term and per-sample costs.
    nominal: f64,
    robust: f64,
    sample_costs: Vec<f64>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FitnessArg {
    Ise,
    Iae,
    Itae,
    Itse,
}

/// The JSON written to `--out`, in this order.
#[derive(serde::Serialize)]
struct Report<'a> {
    controller: &'static str,
    gains: &'a [f64],
    fitness: f64,
    evaluations: usize,
    generations: usize,
    stop_reason: &'static str,
    seed: u64,
    wall_seconds: f64,
    /// Control periods simulated over all evaluations.
    simulated_periods: u64,
    /// evaluations × N: what a run without early abandon or divergence would simulate.
    full_periods: u64,
    abandoned: usize,
    failed: usize,
    /// The failed evaluations per reason (numbers in the reason left out).
    failures: &'a std::collections::BTreeMap<String, usize>,
    criterion: Criterion,
    early_abandon: bool,
    threads: usize,
    disturbed: bool,
    gain_names: Vec<&'static str>,
    /// [lower, upper] per gain.
    bounds: Vec<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    robust: Option<RobustReport>,
    /// Whether the gains satisfy every constraint (true without constraints).
    feasible: bool,
    /// Each constraint: its metric, bound and the gains' value of the metric.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    constraints: Vec<ConstraintReport>,
}

/// One constraint of the report.
#[derive(serde::Serialize)]
struct ConstraintReport {
    metric: &'static str,
    limit: f64,
    value: f64,
}

/// A progress bar on stderr, one tick per generation.
struct Progress(ProgressBar);

impl Observer for Progress {
    fn observe_generation(&mut self, generation: &Generation<'_>) {
        self.0.set_position(generation.generation as u64 + 1);
        self.0
            .set_message(format!("best {:.6e}", generation.best_fitness));
    }
}

/// Reads a checkpoint file: a one-line error naming the file if it cannot be read or parsed.
fn load_checkpoint(path: &Path) -> Result<TuneCheckpoint, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    TuneCheckpoint::from_json(&text).map_err(|e| format!("{}: {e}", path.display()).into())
}

/// Writes `checkpoint` to `path` atomically (temporary file, fsync, rename).
fn save_checkpoint(path: &Path, checkpoint: &TuneCheckpoint) -> Result<(), ScenarioError> {
    let text = checkpoint.to_json()?;
    crate::write_atomically_io(path, |w| writeln!(w, "{text}")).map_err(|e| ScenarioError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

pub(crate) fn run(args: &Args) -> Result<(), CliError> {
    let checkpoint_path = args.checkpoint.as_ref().or(args.resume.as_ref());
    let every = match (args.checkpoint_every, checkpoint_path) {
        (Some(_), None) => {
            return Err("--checkpoint-every needs --checkpoint FILE (or --resume FILE)".into());
        }
        (Some(n), Some(_)) => NonZeroUsize::new(n)
            .ok_or("--checkpoint-every must be at least 1 (generations between checkpoints)")?,
        (None, _) => NonZeroUsize::MIN,
    };
    let resume = args.resume.as_deref().map(load_checkpoint).transpose()?;
    let robust_set = args
        .robust
        .as_deref()
        .map(crate::montecarlo::load_set)
        .transpose()?;
    let mut scenario = match (&args.scenario, &robust_set) {
        (Some(path), _) => Scenario::load(path)?,
        (None, Some((set_scenario, _))) => set_scenario.clone(),
        (None, None) => Scenario::paper(),
    };
    scenario.disturbed |= args.disturbed;
    args.stages.apply(&mut scenario)?;
    for bound in &args.constraint {
        scenario.constraints = scenario.constraints.with(bound.metric, bound.limit)?;
    }
    let kind = ControllerKind::from(args.controller);
    let controller = if scenario.controller.kind == kind {
        scenario.controller.clone()
    } else {
        ControllerConfig::new(kind, Vec::new())
    };
    let generations = args.generations.unwrap_or(if args.robust.is_some() {
        ROBUST_GENERATIONS
    } else {
        TuneSettings::default().generations
    });
    let settings = TuneSettings {
        seed: args.seed,
        particles: args.particles,
        generations,
        criterion: match args.fitness {
            FitnessArg::Ise => Criterion::Ise,
            FitnessArg::Iae => Criterion::Iae,
            FitnessArg::Itae => Criterion::Itae,
            FitnessArg::Itse => Criterion::Itse,
        },
        early_abandon: !args.no_early_abandon,
        ..TuneSettings::default()
    };
    // An option that does not apply is an error, not silently ignored (as a NaN would be).
    if !matches!(args.objective, ObjectiveArg::Mean) && args.std_weight.to_bits() != 1_f64.to_bits()
    {
        return Err(format!(
            "--std-weight {} applies to --objective mean only; remove it or use --objective mean",
            args.std_weight
        )
        .into());
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = args.threads {
        if threads == 0 {
            return Err("--threads must be at least 1".into());
        }
        builder = builder.num_threads(threads);
    }
    let pool = builder.build()?;
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(generations as u64 + 1);
        bar.set_style(ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} generations {msg} ({elapsed})",
        )?);
        bar.set_prefix(format!("tune {}", kind.name()));
        Some(bar)
    } else {
        None
    };
    let mut progress = bar.clone().map(Progress);
    let robust = robust_set.as_ref().map(|(_, set)| RobustSettings {
        set: set.clone(),
        objective: match args.objective {
            ObjectiveArg::Worst => Objective::Worst,
            ObjectiveArg::Q95 => Objective::Q95,
            ObjectiveArg::Mean => Objective::MeanStd(args.std_weight),
        },
        weight: args.robust_weight,
    });
    let result = pool.install(|| {
        let observer: &mut dyn Observer = match progress.as_mut() {
            Some(p) => p,
            None => &mut (),
        };
        let Some(path) = checkpoint_path else {
            return match &robust {
                Some(r) => tune_robust(&scenario, &controller, r, &settings, observer)
                    .map(|t| (t.tuning, t.cost)),
                None => tune(&scenario, &controller, &settings, observer).map(|t| (t, None)),
            };
        };
        let mut save = |checkpoint: &TuneCheckpoint| save_checkpoint(path, checkpoint);
        let mut checkpoints = Checkpoints::new(every, &mut save);
        if let Some(checkpoint) = resume {
            checkpoints = checkpoints.resume_from(checkpoint);
        }
        match &robust {
            Some(r) => tune_robust_with_checkpoints(
                &scenario,
                &controller,
                r,
                &settings,
                observer,
                checkpoints,
            )
            .map(|t| (t.tuning, t.cost)),
            None => tune_with_checkpoints(&scenario, &controller, &settings, observer, checkpoints)
                .map(|t| (t, None)),
        }
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let (result, robust_cost) = result?;
    let stop_reason = match result.stop_reason {
        StopReason::MaxGenerations => "max_generations",
        StopReason::TargetReached => "target_reached",
        StopReason::Stalled => "stalled",
        _ => "other",
    };
    let report = Report {
        controller: result.controller_name(),
        gains: &result.gains,
        fitness: result.fitness,
        evaluations: result.evaluations,
        generations: result.generations,
        stop_reason,
        seed: result.seed,
        wall_seconds: result.wall_seconds,
        simulated_periods: result.simulated_periods,
        full_periods: result.full_periods,
        abandoned: result.abandoned,
        failed: result.failed,
        failures: &result.failures,
        criterion: result.criterion,
        early_abandon: settings.early_abandon,
        threads: pool.current_num_threads(),
        disturbed: scenario.disturbed,
        gain_names: result.bounds.iter().map(|b| b.name).collect(),
        bounds: result.bounds.iter().map(|b| [b.lower, b.upper]).collect(),
        robust: match (&robust, robust_cost, &args.robust) {
            (Some(r), Some(cost), Some(path)) => Some(RobustReport {
                set: path.display().to_string(),
                objective: format!("{:?}", r.objective),
                weight: r.weight,
                samples: r.set.samples(),
                seed: r.set.seed(),
                nominal: cost.nominal,
                robust: cost.robust,
                sample_costs: cost.samples,
            }),
            _ => None,
        },
        feasible: result.feasible,
        constraints: scenario
            .constraints
            .bounds()
            .into_iter()
            .zip(&result.constraint_values)
            .map(|((metric, limit), g)| ConstraintReport {
                metric: metric.name(),
                limit,
                value: limit + g,
            })
            .collect(),
    };
    crate::write_atomically(&args.out, |w| {
        serde_json::to_writer_pretty(&mut *w, &report)?;
        writeln!(w)
    })?;
    Ok(())
}
