//! The runs behind the figures: the PSO tunings and the closed-loop simulations, from the
//! workspace crates `scenarios`, `ismc` and `pso`. This is the only module of the figures job
//! that runs them; it fills the plain structs of [`super::data`].

use ismc::{IsmcGains, OddPower, reaching_time_bound};
use pso::{Config, Evaluation, Fitness, Pso, Recorder};
use scenarios::{
    ControllerConfig, ControllerKind, Criterion, Cutoff, Evaluator, Outcome, Scenario,
    ScenarioError, SwitchingKind, convergence_time,
};

use super::data::{
    FigureData, FiniteTime, Generation, ISMC_GAINS, Metrics, NamedGains, Run, Sample, Tuning,
    series,
};
use crate::Error;

/// The PSO budget of `--quick`: a small swarm for a few generations (CI only).
const QUICK_SWARM: usize = 8;
/// Generations of `--quick`.
const QUICK_GENERATIONS: usize = 3;
/// The window of Fig. 13 [s].
const FIG13_WINDOW: f64 = 1.0;
/// Fig. 13's convergence band, as a fraction of |s(0)|.
const CONVERGENCE_BAND: f64 = 0.01;

/// The search box of SPEC §5 for k, ξ, μ, c, δ.
const ISMC_BOUNDS: [(&str, f64, f64); 5] = [
    ("reaching_gain", 1.0, 60.0),
    ("switching_gain", 1.0, 100.0),
    ("terminal_gain", 0.01, 1.0),
    ("surface_gain", 0.1, 20.0),
    ("integral_gain", 0.001, 0.01),
];
/// PID's gains.
const PID_GAINS: [(&str, &str); 3] = [
    ("proportional_gain", "Kp"),
    ("integral_gain", "Ki"),
    ("derivative_gain", "Kd"),
];
/// PI-RRCF's gains.
const PI_GAINS: [(&str, &str); 2] = [("proportional_gain", "Kp"), ("integral_gain", "Ki")];
/// Provisional search box for PID (the paper gives none; see `/work/notes/requests.md`).
const PID_BOUNDS: [(&str, f64, f64); 3] = [
    ("proportional_gain", 0.0, 10.0),
    ("integral_gain", 0.0, 100.0),
    ("derivative_gain", 0.0, 0.1),
];
/// Provisional search box for PI-RRCF.
const PI_BOUNDS: [(&str, f64, f64); 2] = [
    ("proportional_gain", 0.0, 10.0),
    ("integral_gain", 0.0, 200.0),
];

/// A scenario error as a run error.
fn scenario_err(what: &str) -> impl Fn(ScenarioError) -> Error + '_ {
    move |e| Error::run(what, e)
}

/// The ISE of a closed-loop run on a fixed scenario: the PSO fitness. Monotone, so the PSO may
/// abandon a run once its partial ISE exceeds the particle's personal best; a diverged run costs
/// +∞.
struct IseFitness {
    evaluator: Evaluator,
}

impl Fitness for IseFitness {
    type Error = ScenarioError;

    fn cost(&self, position: &[f64]) -> Result<f64, ScenarioError> {
        self.cost_with_cutoff(position, f64::INFINITY)
            .map(Evaluation::value)
    }

    fn monotone(&self) -> bool {
        true
    }

    fn cost_with_cutoff(&self, position: &[f64], cutoff: f64) -> Result<Evaluation, ScenarioError> {
        let cutoff = if cutoff.is_finite() {
            Some(Cutoff::new(Criterion::Ise, cutoff)?)
        } else {
            None
        };
        let run = self.evaluator.evaluate(position, cutoff)?;
        Ok(match run.outcome {
            Outcome::Completed => Evaluation::Complete(run.metrics.ise),
            Outcome::Abandoned { lower_bound, .. } => Evaluation::Abandoned { lower_bound },
            _ => Evaluation::Complete(f64::INFINITY),
        })
    }
}

/// Tunes `controller` on `nominal` with the PSO of SPEC §5 (or the quick budget).
fn tune(
    nominal: &Scenario,
    controller: ControllerConfig,
    bounds: &[(&'static str, f64, f64)],
    names: &[(&'static str, &'static str)],
    seed: u64,
    quick: bool,
) -> Result<Tuning, Error> {
    let name = controller.kind.name();
    let what = format!("tuning {name}");
    let mut scenario = nominal.clone();
    scenario.controller = controller;
    let fitness = IseFitness {
        evaluator: scenario.evaluator().map_err(scenario_err(&what))?,
    };
    let mut builder = Config::builder(bounds.iter().map(|&(_, lo, hi)| (lo, hi))).seed(seed);
    if quick {
        builder = builder
            .swarm_size(QUICK_SWARM)
            .max_generations(QUICK_GENERATIONS);
    }
    let config = builder.build().map_err(|e| Error::run(&what, e))?;
    let swarm_size = config.swarm_size();
    let mut recorder = Recorder::new();
    let result = Pso::new(config)
        .run(&fitness, &mut recorder)
        .map_err(|e| Error::run(&what, e))?;
    if !result.best_fitness.is_finite() {
        return Err(Error::run(
            &what,
            "no particle completed a run; widen or move the search box",
        ));
    }
    let history = recorder
        .into_records()
        .into_iter()
        .map(|g| Generation {
            generation: g.generation,
            w: g.inertia,
            best_fitness: g.best_fitness,
            best: g.best_position,
            mean_fitness: g.mean_fitness,
        })
        .collect();
    Ok(Tuning {
        controller: name.to_string(),
        gains: NamedGains::new(names, &result.best_position),
        fitness: result.best_fitness,
        bounds: bounds.to_vec(),
        swarm_size,
        evaluations: result.evaluations,
        history,
    })
}

/// One recorded closed-loop run.
struct Spec<'a> {
    series: &'a str,
    label: String,
    controller: ControllerConfig,
    names: &'a [(&'static str, &'static str)],
    description: String,
}

/// Simulates `spec` on `scenario` and records every period.
fn simulate(scenario: &Scenario, spec: Spec<'_>) -> Result<Run, Error> {
    simulate_raw(scenario, spec).map(|(run, _)| run)
}

/// As [`simulate`], also returning the simulator's own samples.
fn simulate_raw(
    scenario: &Scenario,
    spec: Spec<'_>,
) -> Result<(Run, Vec<scenarios::Sample>), Error> {
    let what = format!("simulating {}", spec.series);
    let err = scenario_err(&what);
    let model = scenario.model().map_err(&err)?;
    let mut controller = spec
        .controller
        .build_with_gains(&spec.controller.gains, model)
        .map_err(&err)?;
    let closed_loop = scenario.closed_loop().map_err(&err)?;
    let mut trajectory: Vec<scenarios::Sample> = Vec::new();
    let run = closed_loop.run(&mut controller, None, &mut trajectory);
    let outcome = match &run.outcome {
        Outcome::Completed => String::from("completed"),
        Outcome::Diverged { t, reason } => format!("diverged at t = {t} s: {reason}"),
        other => format!("{other:?}"),
    };
    let m = &run.metrics;
    let ours = Run {
        series: spec.series.to_string(),
        label: spec.label,
        scenario: if scenario.disturbed {
            "disturbed"
        } else {
            "nominal"
        }
        .into(),
        controller: spec.description,
        gains: NamedGains::new(spec.names, &spec.controller.gains),
        metrics: Metrics {
            ise: m.ise,
            iae: m.iae,
            itae: m.itae,
            itse: m.itse,
            control_variation: m.control_variation,
        },
        outcome,
        samples: trajectory
            .iter()
            .map(|s| Sample {
                t: s.t,
                r: s.reference,
                y: s.output,
                u: s.input,
                e: s.error,
                s: s.surface,
            })
            .collect(),
    };
    Ok((ours, trajectory))
}

/// ISMC-RRCF with `gains` and a switching function.
fn ismc(gains: &[f64], switching: SwitchingKind, boundary_layer: Option<f64>) -> ControllerConfig {
    let mut c = ControllerConfig::new(ControllerKind::IsmcRrcf, gains.to_vec());
    c.switching = Some(switching);
    c.boundary_layer = boundary_layer;
    c
}

/// An ISMC run of the figures.
fn ismc_spec<'a>(
    series: &'a str,
    gains: &[f64],
    switching: SwitchingKind,
    boundary_layer: Option<f64>,
    which: &str,
) -> Spec<'a> {
    let sw = match (switching, boundary_layer) {
        (SwitchingKind::Sign, _) => "sign(·)".to_string(),
        (_, Some(d)) => format!("sat, Δ = {d}"),
        (_, None) => format!("sat, Δ = {}", ControllerConfig::BOUNDARY_LAYER),
    };
    Spec {
        series,
        label: format!("ISMC-RRCF, {sw}, {which} gains"),
        controller: ismc(gains, switching, boundary_layer),
        names: &ISMC_GAINS,
        description: format!("ISMC-RRCF (Eqs. 22–23), {sw}, p/q = 5/7"),
    }
}

/// The Eq. (9) check of an ISMC run, from its recorded trajectory.
fn finite_time(run: Run, trajectory: &[scenarios::Sample]) -> Result<FiniteTime, Error> {
    let k = run.gains.get("reaching_gain").unwrap_or(f64::NAN);
    let mu = run.gains.get("terminal_gain").unwrap_or(f64::NAN);
    let s0 = trajectory
        .first()
        .and_then(|s| s.surface)
        .map_or(f64::NAN, f64::abs);
    let bound = reaching_time_bound(0.0, s0, k, mu, OddPower::PAPER)
        .map_err(|e| Error::run("the Eq. (9) bound", e))?;
    let band = CONVERGENCE_BAND * s0;
    Ok(FiniteTime {
        convergence_time: convergence_time(trajectory, band, FIG13_WINDOW),
        run,
        s0,
        bound,
        band,
    })
}

/// Tunes the controllers and runs every simulation of Figs. 8–13.
///
/// # Errors
/// Any failure of the workspace crates, as [`Error::Run`].
pub(crate) fn compute(
    seed: u64,
    quick: bool,
    progress: &mut dyn FnMut(&str),
) -> Result<FigureData, Error> {
    let nominal = Scenario::paper();
    let mut disturbed = nominal.clone();
    disturbed.disturbed = true;
    let paper = IsmcGains::PAPER.to_array();

    progress("tuning ismc-rrcf (sat, Δ = 0.05) by PSO on the nominal ISE");
    let ismc_tuning = tune(
        &nominal,
        ismc(&paper, SwitchingKind::Sat, None),
        &ISMC_BOUNDS,
        &ISMC_GAINS,
        seed,
        quick,
    )?;
    progress(&format!(
        "  {} (ISE {:e})",
        ismc_tuning.gains.describe(4),
        ismc_tuning.fitness
    ));
    progress("tuning pid with the same PSO budget, seed and fitness");
    let pid_tuning = tune(
        &nominal,
        ControllerConfig::new(ControllerKind::Pid, vec![0.0; 3]),
        &PID_BOUNDS,
        &PID_GAINS,
        seed,
        quick,
    )?;
    progress(&format!(
        "  {} (ISE {:e})",
        pid_tuning.gains.describe(4),
        pid_tuning.fitness
    ));
    progress("tuning pi-rrcf (model realization) with the same PSO budget, seed and fitness");
    let pi_tuning = tune(
        &nominal,
        ControllerConfig::new(ControllerKind::PiRrcf, vec![0.0; 2]),
        &PI_BOUNDS,
        &PI_GAINS,
        seed,
        quick,
    )?;
    progress(&format!(
        "  {} (ISE {:e})",
        pi_tuning.gains.describe(4),
        pi_tuning.fitness
    ));

    progress("simulating the figures' runs");
    let tuned = ismc_tuning.gains.values();
    let fig09 = vec![
        simulate(
            &nominal,
            ismc_spec(series::ISMC_SAT, &tuned, SwitchingKind::Sat, None, "tuned"),
        )?,
        simulate(
            &nominal,
            ismc_spec(
                series::ISMC_PAPER,
                &paper,
                SwitchingKind::Sat,
                None,
                "paper's",
            ),
        )?,
    ];
    let fig10 = vec![
        simulate(
            &nominal,
            ismc_spec(
                series::ISMC_SIGN,
                &tuned,
                SwitchingKind::Sign,
                None,
                "tuned",
            ),
        )?,
        simulate(
            &nominal,
            ismc_spec(
                series::ISMC_SIGN_PAPER,
                &paper,
                SwitchingKind::Sign,
                None,
                "paper's",
            ),
        )?,
    ];
    let layer_names: Vec<String> = series::BOUNDARY_LAYERS
        .iter()
        .map(|&d| series::ismc_sat(d))
        .collect();
    let fig11 = series::BOUNDARY_LAYERS
        .iter()
        .zip(&layer_names)
        .map(|(&d, name)| {
            simulate(
                &nominal,
                ismc_spec(name, &tuned, SwitchingKind::Sat, Some(d), "tuned"),
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut pid = ControllerConfig::new(ControllerKind::Pid, pid_tuning.gains.values());
    pid.derivative_filter = None;
    let mut fig12 = vec![
        simulate(
            &disturbed,
            Spec {
                series: series::PID,
                label: "PID, tuned gains".into(),
                controller: pid,
                names: &PID_GAINS,
                description: "PID, derivative filter τ_d = 10 ms".into(),
            },
        )?,
        simulate(
            &disturbed,
            Spec {
                series: series::PI_RRCF,
                label: "PI-RRCF (model), tuned gains".into(),
                controller: ControllerConfig::new(ControllerKind::PiRrcf, pi_tuning.gains.values()),
                names: &PI_GAINS,
                description: "PI-RRCF, model realization u = D(v)".into(),
            },
        )?,
    ];
    let (ismc_disturbed, trajectory) = simulate_raw(
        &disturbed,
        ismc_spec(series::ISMC_SAT, &tuned, SwitchingKind::Sat, None, "tuned"),
    )?;
    fig12.push(ismc_disturbed.clone());
    let (paper_disturbed, paper_trajectory) = simulate_raw(
        &disturbed,
        ismc_spec(
            series::ISMC_PAPER,
            &paper,
            SwitchingKind::Sat,
            None,
            "paper's",
        ),
    )?;
    let fig13 = vec![
        finite_time(ismc_disturbed, &trajectory)?,
        finite_time(paper_disturbed, &paper_trajectory)?,
    ];

    Ok(FigureData {
        seed,
        quick,
        scenario: format!(
            "IPMC plant of Eq. (16) with Table 1 (SPEC §1 sign), Ts = {} s with zero-order hold, \
             one RK4 step per period, x(0) = 0, {} s; reference r = 0.2, 0.5, 0.3, 0.6, 0.4 \
             1/m switching every 10 s; nominal: d = 0; disturbed: d = 0.2 on [12, 13) s plus \
             0.02·sin t on [25, 50] s, added to ẋ",
            nominal.simulation.ts, nominal.simulation.horizon
        ),
        ismc_tuning,
        baseline_tunings: vec![pid_tuning, pi_tuning],
        paper_gains: NamedGains::new(&ISMC_GAINS, &paper),
        fig09,
        fig10,
        fig11,
        fig12,
        fig13,
        fig13_window: FIG13_WINDOW,
    })
}
