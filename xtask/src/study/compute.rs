//! The runs of `cargo xtask study realistic`: the PSO tunings on the realistic scenario and at
//! the points of the sweep, and the evaluations of the tuned gains (fresh noise seeds, the model
//! uncertainty of Fig. 14, sign(·) against sat(·), the boundary layers, Eq. 9). This is the only
//! module of the study that runs the workspace crates; it fills [`Realistic`].

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use ismc::IsmcGains;
use pso::{Observer, PsoResult};
use rayon::prelude::*;
use scenarios::{
    ConstraintMetric, ControllerConfig, ControllerKind, Floor, Outcome, Scenario, Stats, StudyCase,
    StudyResult, SwitchingKind, UncertaintySet, ise_floor, robustness_study,
};

use crate::figures::compute::{
    Spec, finite_time, gain_names, ismc, simulate, simulate_raw, tune, tune_settings,
};
use crate::figures::data::{FiniteTime, ISMC_GAINS, Run, Tuning, series};
use crate::figures::{GenerationBar, fig14};
use crate::{Error, project_root};

/// The scenario file, relative to the project root.
pub(crate) const SCENARIO_FILE: &str = "crates/scenarios/scenarios/realistic.toml";
/// The actuator limits of the sweep, |u| ≤ U_max \[V\] (∞: none).
pub(crate) const U_MAX: [f64; 5] = [0.5, 1.0, 2.0, 5.0, f64::INFINITY];
/// The sensor noise levels of the sweep, σ \[1/m\].
pub(crate) const SIGMA: [f64; 4] = [0.0, 1e-3, 3e-3, 1e-2];
/// The fresh noise seeds the tuned gains are evaluated on: this many, from [`FIRST_NOISE_SEED`].
const NOISE_SEEDS: u64 = 32;
/// The first fresh noise seed (the tunings use the scenario's seed 1).
const FIRST_NOISE_SEED: u64 = 1001;
/// `--quick` (CI only): U_max and σ of the sweep, noise seeds, uncertainty samples, horizon
/// \[s\], swarm size and generations (the SPEC swarm for one generation: with fewer particles
/// no PI-RRCF candidate runs, and a tuning in which every evaluation fails is an error).
const QUICK_U_MAX: [f64; 2] = [2.0, f64::INFINITY];
const QUICK_SIGMA: [f64; 2] = [0.0, 1e-3];
const QUICK_NOISE_SEEDS: u64 = 4;
const QUICK_SAMPLES: usize = 8;
const QUICK_HORIZON: f64 = 14.0;
const QUICK_SWARM: (usize, usize) = (20, 1);
/// The chattering bounds of the ε-constraint front of ISMC-RRCF \[V/s\], and `--quick`'s.
pub(crate) const PARETO_BOUNDS: [f64; 8] = [2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0];
const QUICK_PARETO_BOUNDS: [f64; 2] = [20.0, 200.0];

/// The controllers compared, in the order of every table and picture.
pub(crate) const KINDS: [ControllerKind; 3] = [
    ControllerKind::Pid,
    ControllerKind::PiRrcf,
    ControllerKind::IsmcRrcf,
];

/// One operating point: the actuator's |u| ≤ `u_max` and the sensor's noise σ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    /// U_max \[V\] (∞: no limit).
    pub u_max: f64,
    /// σ \[1/m\].
    pub sigma: f64,
}

impl Point {
    /// `scenario` with this actuator limit and noise level (its noise seed kept).
    fn apply(self, scenario: &Scenario) -> Scenario {
        let mut s = scenario.clone();
        s.actuator.lower = -self.u_max;
        s.actuator.upper = self.u_max;
        s.sensor.noise = self.sigma;
        s
    }
}

/// A run's tracking and effort numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Eval {
    /// Whether the run completed.
    pub completed: bool,
    /// ISE on the true output.
    pub ise: f64,
    /// IAE on the true output.
    pub iae: f64,
    /// The chattering index, Σ|u_k − u_{k−1}| per second \[V/s\].
    pub chattering: f64,
    /// max |u| \[V\].
    pub peak_control: f64,
    /// max |e| over the 2 s after the pulse disturbance's onset at 12 s.
    pub pulse_peak: Option<f64>,
}

impl Eval {
    /// The ISE, +∞ if the run did not complete.
    pub(crate) fn cost(&self) -> f64 {
        if self.completed {
            self.ise
        } else {
            f64::INFINITY
        }
    }
}

/// One gain set evaluated on the fresh noise seeds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NoiseCase {
    /// The series name (as in the CSV files).
    pub series: String,
    /// The controller, its options and gains.
    pub controller: ControllerConfig,
    /// One evaluation per seed, in seed order.
    pub runs: Vec<(u64, Eval)>,
}

impl NoiseCase {
    /// Statistics of the completed runs' values.
    pub(crate) fn stats(&self, value: impl Fn(&Eval) -> f64) -> Option<Stats> {
        let values: Vec<f64> = self
            .runs
            .iter()
            .filter(|(_, e)| e.completed)
            .map(|(_, e)| value(e))
            .collect();
        Stats::of(&values)
    }

    /// How many runs completed.
    pub(crate) fn completed(&self) -> usize {
        self.runs.iter().filter(|(_, e)| e.completed).count()
    }
}

/// One controller at one point of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SweepRow {
    /// The point.
    pub point: Point,
    /// The physical floor of the ISE there ([`ise_floor`]; it does not depend on σ).
    pub floor: f64,
    /// The controller.
    pub kind: ControllerKind,
    /// The gains tuned at this point and their run (noise seed 1), on the tuned points only.
    pub tuned: Option<(Vec<f64>, Eval)>,
    /// The gains tuned at the design point (|u| ≤ 2 V, σ = 1e-3), run here.
    pub design: Eval,
}

/// One point of the ε-constraint front: ISMC-RRCF tuned with its chattering index bounded.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ParetoPoint {
    /// The bound ε on the chattering index \[V/s\].
    pub bound: f64,
    /// The tuned gains.
    pub gains: Vec<f64>,
    /// Their run at the design point (noise seed 1).
    pub eval: Eval,
    /// The evaluations of its tuning.
    pub evaluations: usize,
}

/// ISMC-RRCF's ISE–chattering front from one run of the multi-objective swarm.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MopsoPoints {
    /// The archive's gains with their runs at the design point (noise seed 1), ISE ascending.
    pub points: Vec<(Vec<f64>, Eval)>,
    /// The run's evaluations.
    pub evaluations: usize,
    /// Its wall time \[s\].
    pub wall_seconds: f64,
}

impl ParetoPoint {
    /// Whether the gains respect the bound.
    pub(crate) fn feasible(&self) -> bool {
        self.eval.completed && self.eval.chattering <= self.bound
    }
}

/// Fixed boundary layers against the adaptive one, in one setting: each controller tuned
/// there by the same PSO (ISMC-RRCF's tuned gains with every fixed Δ; `ismc-rrcf-adaptive`
/// tuned with its bandwidth λ).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LayerCase {
    /// The setting in words.
    pub setting: String,
    /// ISMC-RRCF's tuned gains (sat, Δ = 0.05 in the tuning).
    pub fixed_gains: Vec<f64>,
    /// Those gains with each Δ of [`series::BOUNDARY_LAYERS`].
    pub fixed: Vec<(f64, Eval)>,
    /// The adaptive kind's tuned gains k, ξ, μ, c, δ, λ.
    pub adaptive_gains: Vec<f64>,
    /// Their run.
    pub adaptive: Eval,
}

/// Everything the realistic study shows.
#[derive(Debug, Clone)]
pub(crate) struct Realistic {
    /// Seed of the PSO streams.
    pub seed: u64,
    /// Whether the budget was cut (`--quick`).
    pub quick: bool,
    /// The scenario in words.
    pub scenario: String,
    /// The design point: the scenario file's actuator and sensor.
    pub design: Point,
    /// The floor at the design point.
    pub floor: Floor,
    /// The floor without an actuator limit.
    pub floor_unlimited: Floor,
    /// The three tunings at the design point, in [`KINDS`] order.
    pub tunings: Vec<Tuning>,
    /// The paper's ISMC gains.
    pub paper_gains: Vec<f64>,
    /// The tracking runs at the design point (noise seed 1): the three tuned controllers,
    /// then ISMC-RRCF with the paper's gains.
    pub tracking: Vec<Run>,
    /// ISMC-RRCF with sign(·): the tuned gains, then the paper's.
    pub switching: Vec<Run>,
    /// ISMC-RRCF with the tuned gains and sat(·) of each Δ of [`series::BOUNDARY_LAYERS`].
    pub layers: Vec<Run>,
    /// Eq. (9) on the tuned and the paper's ISMC runs.
    pub finite_time: Vec<FiniteTime>,
    /// The tuned gains (and the paper's, and ISMC-RRCF tuned with sign) over the fresh noise
    /// seeds.
    pub noise: Vec<NoiseCase>,
    /// The tuned gains and the paper's over the uncertainty set of Fig. 14.
    pub uncertainty: Vec<StudyResult>,
    /// That set.
    pub evaluation_set: UncertaintySet,
    /// Every (point, controller) of the sweep, points in (U_max, σ) order.
    pub sweep: Vec<SweepRow>,
    /// The sweep's U_max and σ values.
    pub axes: (Vec<f64>, Vec<f64>),
    /// The ε-constraint front of ISMC-RRCF at the design point, bounds ascending.
    pub pareto: Vec<ParetoPoint>,
    /// The tuned and the paper's ISMC gains at the design point (noise seed 1).
    pub pareto_marks: (Eval, Eval),
    /// The same front from one MOPSO-CD run with one tuning's budget.
    pub mopso: MopsoPoints,
    /// Fixed against adaptive boundary layers: Fig. 11's setting, then the design point.
    pub layer_cases: Vec<LayerCase>,
    /// The PSO's (particles, generations) of every tuning.
    pub budget: (usize, usize),
}

/// Series names of the study's runs.
pub(crate) mod names {
    use scenarios::ControllerKind;

    /// The tuned controller `kind`.
    pub(crate) fn tuned(kind: ControllerKind) -> String {
        format!("{}-tuned", kind.name())
    }
    /// ISMC-RRCF with the paper's gains.
    pub(crate) const PAPER: &str = "ismc-rrcf-paper-gains";
    /// ISMC-RRCF, tuned gains, sign(·).
    pub(crate) const SIGN: &str = "ismc-rrcf-tuned-sign";
    /// ISMC-RRCF, the paper's gains, sign(·).
    pub(crate) const SIGN_PAPER: &str = "ismc-rrcf-paper-gains-sign";
}

/// The points whose three controllers are PSO-tuned: the two slices through the design point
/// (U_max swept at its σ, σ swept at its U_max). The other points evaluate the design point's
/// gains only (see the page's "Design of the sweep").
pub(crate) fn tuned_points(design: Point, u_max: &[f64], sigma: &[f64]) -> Vec<Point> {
    let mut points: Vec<Point> = u_max
        .iter()
        .map(|&u| Point {
            u_max: u,
            sigma: design.sigma,
        })
        .collect();
    points.extend(
        sigma
            .iter()
            .filter(|&&s| s != design.sigma)
            .map(|&s| Point {
                u_max: design.u_max,
                sigma: s,
            }),
    );
    points
}

/// Ticks a progress bar once per finished tuning.
struct Finished<'a>(&'a ProgressBar);

impl Observer for Finished<'_> {
    fn observe_final(&mut self, _: &PsoResult) {
        self.0.inc(1);
    }
}

/// The controller `kind` with `gains` and its default options (sat with Δ = 0.05 for
/// ISMC-RRCF, the `model` realization for PI-RRCF).
fn config(kind: ControllerKind, gains: &[f64]) -> ControllerConfig {
    if kind == ControllerKind::IsmcRrcf {
        ismc(gains, SwitchingKind::Sat, None)
    } else {
        ControllerConfig::new(kind, gains.to_vec())
    }
}

/// Runs `controller` on `scenario` without recording.
fn evaluate(scenario: &Scenario, controller: &ControllerConfig) -> Result<Eval, Error> {
    let mut s = scenario.clone();
    s.controller = controller.clone();
    let what = format!("evaluating {}", controller.kind.name());
    let run = s
        .evaluator()
        .and_then(|e| e.evaluate(&controller.gains, None))
        .map_err(|e| Error::run(&what, e))?;
    let m = &run.metrics;
    let span = (m.periods.saturating_sub(1)) as f64 * s.simulation.ts;
    Ok(Eval {
        completed: matches!(run.outcome, Outcome::Completed),
        ise: m.ise,
        iae: m.iae,
        chattering: if span > 0.0 {
            m.control_variation / span
        } else {
            0.0
        },
        peak_control: m.peak_control,
        pulse_peak: m
            .disturbance_peaks
            .iter()
            .find(|p| (p.onset - 12.0).abs() < 1e-9)
            .map(|p| p.peak_error),
    })
}

/// A recorded run of `controller` on `scenario` named `series`.
fn record(
    scenario: &Scenario,
    series: &str,
    label: String,
    controller: ControllerConfig,
) -> Result<(Run, Vec<scenarios::Sample>), Error> {
    let kind = controller.kind;
    simulate_raw(
        scenario,
        Spec {
            series,
            label,
            description: describe(&controller),
            controller,
            names: gain_names(kind),
        },
    )
}

/// The controller in words.
fn describe(c: &ControllerConfig) -> String {
    match c.kind {
        ControllerKind::IsmcRrcf => {
            let sw = match c.switching {
                Some(SwitchingKind::Sign) => "sign(·)".to_string(),
                _ => format!(
                    "sat, Δ = {}",
                    c.boundary_layer.unwrap_or(ControllerConfig::BOUNDARY_LAYER)
                ),
            };
            format!("ISMC-RRCF (Eqs. 22–23), {sw}, p/q = 5/7, anti-windup")
        }
        ControllerKind::IsmcRrcfAdaptive => {
            "ISMC-RRCF (Eqs. 22–23) with Slotine's adaptive boundary layer, anti-windup".into()
        }
        ControllerKind::PiRrcf => "PI-RRCF, model realization, anti-windup".into(),
        ControllerKind::Ismc => "state-feedback ISMC (Eq. 7), anti-windup".into(),
        ControllerKind::Pid => "PID, τ_d = 10 ms, anti-windup".into(),
    }
}

/// Tunes, evaluates and sweeps. `bars` draws one bar per design-point tuning and one for the
/// sweep's tunings.
///
/// # Errors
/// Any failure of the workspace crates, as [`Error::Run`].
pub(crate) fn compute(
    seed: u64,
    quick: bool,
    bars: &MultiProgress,
    progress: &mut dyn FnMut(&str),
) -> Result<Realistic, Error> {
    let path = project_root().join(SCENARIO_FILE);
    let what = "the realistic scenario";
    let mut scenario = Scenario::load(&path).map_err(|e| Error::run(what, e))?;
    let (u_axis, sigma_axis, seeds, samples) = if quick {
        scenario.simulation.horizon = QUICK_HORIZON;
        (
            QUICK_U_MAX.to_vec(),
            QUICK_SIGMA.to_vec(),
            QUICK_NOISE_SEEDS,
            QUICK_SAMPLES,
        )
    } else {
        (
            U_MAX.to_vec(),
            SIGMA.to_vec(),
            NOISE_SEEDS,
            fig14::EVALUATION_SAMPLES,
        )
    };
    let design = Point {
        u_max: scenario.actuator.upper,
        sigma: scenario.sensor.noise,
    };
    if scenario.actuator.lower != -design.u_max
        || !u_axis.contains(&design.u_max)
        || !sigma_axis.contains(&design.sigma)
    {
        return Err(Error::Data(format!(
            "{SCENARIO_FILE}: the actuator must be symmetric and its U_max and the sensor's σ \
             on the sweep's axes {u_axis:?} V × {sigma_axis:?} 1/m"
        )));
    }
    let mut settings = tune_settings(seed, false);
    if quick {
        (settings.particles, settings.generations) = QUICK_SWARM;
    }

    progress("floors: the one-step-ahead greedy controller on the nominal plant");
    let floor_at = |u_max: f64| {
        ise_floor(&Point { u_max, sigma: 0.0 }.apply(&scenario)).map_err(|e| Error::run(what, e))
    };
    let floors: Vec<Floor> = u_axis
        .iter()
        .map(|&u| floor_at(u))
        .collect::<Result<_, _>>()?;
    let floor_of = |u_max: f64| {
        u_axis
            .iter()
            .position(|&u| u == u_max)
            .map_or(f64::NAN, |i| floors[i].ise)
    };
    let floor = floor_at(design.u_max)?;
    let floor_unlimited = floor_at(f64::INFINITY)?;

    // Every tuning at once on rayon's pool: the design point's three with generation bars,
    // the sweep's with one counter. Each result is the same as alone (the PSO does not depend
    // on scheduling), so the order of completion changes nothing.
    let points = tuned_points(design, &u_axis, &sigma_axis);
    let jobs: Vec<(Point, ControllerKind)> =
        points.iter().flat_map(|&p| KINDS.map(|k| (p, k))).collect();
    let pareto_bounds: &[f64] = if quick {
        &QUICK_PARETO_BOUNDS
    } else {
        &PARETO_BOUNDS
    };
    progress(&format!(
        "tuning {} controllers at {} points by PSO ({}×{}, ISE on the true output, noise \
         seed {})",
        KINDS.len(),
        points.len(),
        settings.particles,
        settings.generations,
        scenario.sensor.seed
    ));
    let design_bars: Vec<GenerationBar> = KINDS
        .iter()
        .map(|k| {
            GenerationBar::new(
                bars,
                &format!("realistic {}", k.name()),
                settings.generations,
            )
        })
        .collect();
    let sweep_bar = bars.add(ProgressBar::new(
        (jobs.len() - KINDS.len() + pareto_bounds.len() + 3) as u64,
    ));
    if let Ok(style) = ProgressStyle::with_template("{prefix:>24} [{bar:30}] {pos}/{len} tunings") {
        sweep_bar.set_style(style.progress_chars("=> "));
    }
    sweep_bar.set_prefix("sweep");
    let mut design_bars = design_bars.into_iter().map(Some).collect::<Vec<_>>();
    // Every tuning as (scenario, kind, its bar): the sweep's slices, the ε-constraint front,
    // then the adaptive boundary layer at the design point and on the paper's nominal run (with
    // ISMC-RRCF there, the fixed-Δ gains it is compared with).
    let bounded = |bound: f64| -> Result<Scenario, Error> {
        let mut at = design.apply(&scenario);
        at.constraints = at
            .constraints
            .with(ConstraintMetric::Chattering, bound)
            .map_err(|e| Error::run("the ε-constraint front", e))?;
        Ok(at)
    };
    let mut nominal = Scenario::paper();
    nominal.simulation.horizon = scenario.simulation.horizon;
    let mut tasks: Vec<(Scenario, ControllerKind, Option<GenerationBar>)> = jobs
        .iter()
        .map(|&(p, k)| {
            let bar = if p == design {
                KINDS
                    .iter()
                    .position(|&x| x == k)
                    .and_then(|i| design_bars[i].take())
            } else {
                None
            };
            (p.apply(&scenario), k, bar)
        })
        .collect();
    for &bound in pareto_bounds {
        tasks.push((bounded(bound)?, ControllerKind::IsmcRrcf, None));
    }
    tasks.push((
        design.apply(&scenario),
        ControllerKind::IsmcRrcfAdaptive,
        None,
    ));
    tasks.push((nominal.clone(), ControllerKind::IsmcRrcf, None));
    tasks.push((nominal.clone(), ControllerKind::IsmcRrcfAdaptive, None));
    let mut tuned: Vec<Result<Tuning, Error>> = tasks
        .into_par_iter()
        .map(|(at, kind, bar)| {
            let start = config(kind, &vec![0.0; kind.search_bounds().len()]);
            match bar {
                Some(bar) => tune(&at, &start, &settings, bar),
                None => tune(&at, &start, &settings, Finished(&sweep_bar)),
            }
        })
        .collect();
    sweep_bar.finish();
    let extras: Vec<Tuning> = tuned
        .split_off(jobs.len() + pareto_bounds.len())
        .into_iter()
        .collect::<Result<_, _>>()?;
    let front: Vec<Tuning> = tuned
        .split_off(jobs.len())
        .into_iter()
        .collect::<Result<_, _>>()?;
    let tuned: Vec<Tuning> = tuned.into_iter().collect::<Result<_, _>>()?;
    let tuning_at = |p: Point, kind: ControllerKind| {
        jobs.iter()
            .position(|&(q, k)| q == p && k == kind)
            .map(|i| &tuned[i])
    };
    let tunings: Vec<Tuning> = KINDS
        .iter()
        .map(|&k| {
            tuning_at(design, k)
                .cloned()
                .ok_or_else(|| Error::Data(format!("no design-point tuning of {}", k.name())))
        })
        .collect::<Result<_, _>>()?;
    for t in &tunings {
        progress(&format!(
            "  {}: {} (ISE {:e} = {:.4}× the floor, {} evaluations)",
            t.controller,
            t.gains.describe(4),
            t.fitness,
            t.fitness / floor.ise,
            t.evaluations
        ));
    }
    let design_gains: Vec<ControllerConfig> = tunings
        .iter()
        .zip(KINDS)
        .map(|(t, k)| config(k, &t.gains.values()))
        .collect();
    let paper_gains = IsmcGains::PAPER.to_array().to_vec();
    let ismc_tuned = &design_gains[2];
    let tuned_values = ismc_tuned.gains.clone();
    let with_switching = |gains: &[f64], sw: SwitchingKind, layer: Option<f64>| {
        let mut c = ismc(gains, sw, layer);
        if sw == SwitchingKind::Sign {
            c.boundary_layer = None;
        }
        c
    };

    let pareto = pareto_bounds
        .iter()
        .zip(&front)
        .map(|(&bound, t)| {
            let gains = t.gains.values();
            let eval = evaluate(&scenario, &config(ControllerKind::IsmcRrcf, &gains))?;
            Ok(ParetoPoint {
                bound,
                gains,
                eval,
                evaluations: t.evaluations,
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    progress("the ISE–chattering front from one MOPSO-CD run (one tuning's budget)");
    let run = crate::study::front::mopso_front(&design.apply(&scenario), &settings)?;
    let mopso = MopsoPoints {
        points: run
            .gains
            .into_iter()
            .map(|g| {
                let eval = evaluate(&scenario, &config(ControllerKind::IsmcRrcf, &g))?;
                Ok((g, eval))
            })
            .collect::<Result<_, Error>>()?,
        evaluations: run.evaluations,
        wall_seconds: run.wall_seconds,
    };
    let pareto_marks = (
        evaluate(&scenario, ismc_tuned)?,
        evaluate(&scenario, &ismc(&paper_gains, SwitchingKind::Sat, None))?,
    );

    let [adaptive_design, ismc_nominal, adaptive_nominal] = extras.as_slice() else {
        return Err(Error::Data("expected three boundary-layer tunings".into()));
    };
    let layer_case = |setting: &str,
                      at: &Scenario,
                      fixed_gains: &[f64],
                      adaptive: &Tuning|
     -> Result<LayerCase, Error> {
        let fixed = series::BOUNDARY_LAYERS
            .iter()
            .map(|&d| {
                Ok((
                    d,
                    evaluate(at, &ismc(fixed_gains, SwitchingKind::Sat, Some(d)))?,
                ))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let gains = adaptive.gains.values();
        Ok(LayerCase {
            setting: setting.to_string(),
            fixed_gains: fixed_gains.to_vec(),
            fixed,
            adaptive: evaluate(at, &config(ControllerKind::IsmcRrcfAdaptive, &gains))?,
            adaptive_gains: gains,
        })
    };
    let layer_cases = vec![
        layer_case(
            "Fig. 11's: the paper's nominal run, ideal actuator",
            &nominal,
            &ismc_nominal.gains.values(),
            adaptive_nominal,
        )?,
        layer_case(
            "realistic, design point",
            &scenario,
            &tuned_values,
            adaptive_design,
        )?,
    ];

    progress("recorded runs at the design point: tracking, sign(·), boundary layers, Eq. (9)");
    let mut tracking = Vec::new();
    let mut trajectories = Vec::new();
    for (kind, c) in KINDS.iter().zip(&design_gains) {
        let (run, traj) = record(
            &scenario,
            &names::tuned(*kind),
            format!("{}, tuned", kind.name()),
            c.clone(),
        )?;
        tracking.push(run);
        trajectories.push(traj);
    }
    let (paper_run, paper_traj) = record(
        &scenario,
        names::PAPER,
        "ismc-rrcf, the paper's gains".into(),
        ismc(&paper_gains, SwitchingKind::Sat, None),
    )?;
    tracking.push(paper_run);
    let finite_time = vec![
        finite_time(tracking[2].clone(), &trajectories[2])?,
        finite_time(tracking[3].clone(), &paper_traj)?,
    ];
    let switching = vec![
        record(
            &scenario,
            names::SIGN,
            "ismc-rrcf, tuned, sign(·)".into(),
            with_switching(&tuned_values, SwitchingKind::Sign, None),
        )?
        .0,
        record(
            &scenario,
            names::SIGN_PAPER,
            "ismc-rrcf, the paper's gains, sign(·)".into(),
            with_switching(&paper_gains, SwitchingKind::Sign, None),
        )?
        .0,
    ];
    let layers = series::BOUNDARY_LAYERS
        .iter()
        .map(|&d| {
            simulate(
                &scenario,
                Spec {
                    series: &series::ismc_sat(d),
                    label: format!("ismc-rrcf, tuned, Δ = {d}"),
                    controller: ismc(&tuned_values, SwitchingKind::Sat, Some(d)),
                    names: &ISMC_GAINS,
                    description: format!("ISMC-RRCF (Eqs. 22–23), sat, Δ = {d}, anti-windup"),
                },
            )
        })
        .collect::<Result<Vec<_>, _>>()?;

    progress(&format!(
        "fresh noise: {seeds} seeds from {FIRST_NOISE_SEED} (the tunings saw seed {})",
        scenario.sensor.seed
    ));
    let mut noise_cases: Vec<(String, ControllerConfig)> = KINDS
        .iter()
        .zip(&design_gains)
        .map(|(k, c)| (names::tuned(*k), c.clone()))
        .collect();
    noise_cases.push((
        names::PAPER.into(),
        ismc(&paper_gains, SwitchingKind::Sat, None),
    ));
    noise_cases.push((
        names::SIGN.into(),
        with_switching(&tuned_values, SwitchingKind::Sign, None),
    ));
    let noise_seeds: Vec<u64> = (FIRST_NOISE_SEED..FIRST_NOISE_SEED + seeds).collect();
    let noise = noise_cases
        .into_iter()
        .map(|(series, controller)| {
            let runs = noise_seeds
                .par_iter()
                .map(|&s| {
                    let mut at = scenario.clone();
                    at.sensor.seed = s;
                    evaluate(&at, &controller).map(|e| (s, e))
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(NoiseCase {
                series,
                controller,
                runs,
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;

    let set_path = project_root().join(fig14::SET_FILE);
    let set_what = "the uncertainty set of Fig. 14";
    let evaluation_set = Scenario::load(&set_path)
        .map_err(|e| Error::run(set_what, e))?
        .uncertainty_set
        .ok_or_else(|| Error::Data(format!("{} has no [uncertainty_set]", fig14::SET_FILE)))?
        .with_seed(fig14::EVALUATION_SEED)
        .with_samples(samples)
        .map_err(|e| Error::run(set_what, e))?;
    progress(&format!(
        "model uncertainty: {} plants of Fig. 14's set (seed {}), noise seed {}",
        evaluation_set.samples(),
        evaluation_set.seed(),
        scenario.sensor.seed
    ));
    let mut cases: Vec<StudyCase> = design_gains
        .iter()
        .map(|c| StudyCase {
            tuning: "tuned".into(),
            controller: c.clone(),
        })
        .collect();
    cases.push(StudyCase {
        tuning: "paper".into(),
        controller: ismc(&paper_gains, SwitchingKind::Sat, None),
    });
    let uncertainty = robustness_study(&scenario, &cases, &evaluation_set)
        .map_err(|e| Error::run(set_what, e))?;

    progress(&format!(
        "sweep: {} U_max × {} σ, the design point's gains everywhere",
        u_axis.len(),
        sigma_axis.len()
    ));
    let grid: Vec<(Point, ControllerKind)> = u_axis
        .iter()
        .flat_map(|&u_max| sigma_axis.iter().map(move |&sigma| Point { u_max, sigma }))
        .flat_map(|p| KINDS.map(|k| (p, k)))
        .collect();
    let sweep = grid
        .par_iter()
        .map(|&(p, kind)| {
            let at = p.apply(&scenario);
            let i = KINDS.iter().position(|&k| k == kind).unwrap_or(0);
            let design_eval = evaluate(&at, &design_gains[i])?;
            let tuned = match tuning_at(p, kind) {
                Some(t) => {
                    let gains = t.gains.values();
                    Some((gains.clone(), evaluate(&at, &config(kind, &gains))?))
                }
                None => None,
            };
            Ok(SweepRow {
                point: p,
                floor: floor_of(p.u_max),
                kind,
                tuned,
                design: design_eval,
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;

    Ok(Realistic {
        seed,
        quick,
        scenario: format!(
            "`{SCENARIO_FILE}`: the IPMC of Eq. (16) with Table 1, SPEC §4's reference and \
             disturbance (d = 0.2 on [12, 13) s, 0.02·sin t on [25, 50] s), Ts = {} s, {} s, \
             |u| ≤ {} V, measured y = y + n with n ~ N(0, σ²), σ = {} 1/m, noise seed {}; the \
             metrics are computed on the true output",
            scenario.simulation.ts,
            scenario.simulation.horizon,
            design.u_max,
            design.sigma,
            scenario.sensor.seed
        ),
        design,
        floor,
        floor_unlimited,
        tunings,
        paper_gains,
        tracking,
        switching,
        layers,
        finite_time,
        noise,
        uncertainty,
        evaluation_set,
        sweep,
        axes: (u_axis, sigma_axis),
        pareto,
        pareto_marks,
        mopso,
        layer_cases,
        budget: (settings.particles, settings.generations),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tuned_points_are_the_two_slices_through_the_design_point() {
        let design = Point {
            u_max: 2.0,
            sigma: 1e-3,
        };
        let points = tuned_points(design, &U_MAX, &SIGMA);
        assert_eq!(points.len(), U_MAX.len() + SIGMA.len() - 1);
        assert_eq!(points.iter().filter(|&&p| p == design).count(), 1);
        assert!(
            points
                .iter()
                .all(|p| p.u_max == design.u_max || p.sigma == design.sigma)
        );
    }

    #[test]
    fn gain_names_cover_the_compared_controllers() {
        for kind in KINDS {
            assert_eq!(gain_names(kind).len(), kind.search_bounds().len());
        }
    }
}
