//! `scenarios tune`: PSO tuning of one controller's gains (SPEC §5), result as JSON.

use std::io::IsTerminal as _;
use std::path::PathBuf;

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use pso::{Generation, Observer, StopReason};
use scenarios::{ControllerConfig, ControllerKind, Criterion, Scenario, TuneSettings, tune};

use crate::CliError;

/// Tune a controller's gains by PSO on a scenario (default: the paper's, nominal).
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The controller to tune; its search box is `ControllerKind::search_bounds`.
    #[arg(long, value_enum)]
    controller: Kind,
    /// Seed of the swarm's random streams.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Swarm size m.
    #[arg(long, default_value_t = 20)]
    particles: usize,
    /// G_max, the number of generations after the initial swarm.
    #[arg(long, default_value_t = 200)]
    generations: usize,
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
    /// Write the result here as JSON (atomically).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Kind {
    IsmcRrcf,
    PiRrcf,
    Pid,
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
    criterion: Criterion,
    early_abandon: bool,
    threads: usize,
    disturbed: bool,
    gain_names: Vec<&'static str>,
    /// [lower, upper] per gain.
    bounds: Vec<[f64; 2]>,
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

pub(crate) fn run(args: &Args) -> Result<(), CliError> {
    let mut scenario = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        None => Scenario::paper(),
    };
    scenario.disturbed |= args.disturbed;
    let kind = match args.controller {
        Kind::IsmcRrcf => ControllerKind::IsmcRrcf,
        Kind::PiRrcf => ControllerKind::PiRrcf,
        Kind::Pid => ControllerKind::Pid,
    };
    let controller = if scenario.controller.kind == kind {
        scenario.controller.clone()
    } else {
        ControllerConfig::new(kind, Vec::new())
    };
    let settings = TuneSettings {
        seed: args.seed,
        particles: args.particles,
        generations: args.generations,
        criterion: match args.fitness {
            FitnessArg::Ise => Criterion::Ise,
            FitnessArg::Iae => Criterion::Iae,
            FitnessArg::Itae => Criterion::Itae,
            FitnessArg::Itse => Criterion::Itse,
        },
        early_abandon: !args.no_early_abandon,
        ..TuneSettings::default()
    };
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = args.threads {
        if threads == 0 {
            return Err("--threads must be at least 1".into());
        }
        builder = builder.num_threads(threads);
    }
    let pool = builder.build()?;
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(args.generations as u64 + 1);
        bar.set_style(ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} generations {msg} ({elapsed})",
        )?);
        bar.set_prefix(format!("tune {}", kind.name()));
        Some(bar)
    } else {
        None
    };
    let mut progress = bar.clone().map(Progress);
    let result = pool.install(|| match progress.as_mut() {
        Some(p) => tune(&scenario, &controller, &settings, p),
        None => tune(&scenario, &controller, &settings, &mut ()),
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let result = result?;
    if !result.fitness.is_finite() {
        return Err(format!(
            "all {} candidate runs diverged: no gains to report; try another --seed or more \
             --particles",
            result.evaluations
        )
        .into());
    }
    let stop_reason = match result.stop_reason {
        StopReason::MaxGenerations => "max_generations",
        StopReason::TargetReached => "target_reached",
        StopReason::Stalled => "stalled",
        _ => "other",
    };
    let report = Report {
        controller: result.controller.name(),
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
        criterion: result.criterion,
        early_abandon: settings.early_abandon,
        threads: pool.current_num_threads(),
        disturbed: scenario.disturbed,
        gain_names: result.bounds.iter().map(|b| b.name).collect(),
        bounds: result.bounds.iter().map(|b| [b.lower, b.upper]).collect(),
    };
    crate::write_atomically(&args.out, |w| {
        serde_json::to_writer_pretty(&mut *w, &report)?;
        writeln!(w)
    })?;
    Ok(())
}
