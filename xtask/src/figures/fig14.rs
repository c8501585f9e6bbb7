//! Fig. 14 (not in the paper): robustness against bounded model uncertainty, measured.
//!
//! PID, PI-RRCF and ISMC-RRCF, each with its nominal-tuned gains (the PSO of Figs. 8 and 12) and
//! with robust-tuned gains (`scenarios::tune_robust`: nominal ISE + worst ISE over the first 8
//! samples of the tuning set of `crates/scenarios/scenarios/robust.toml`, 20 × 12), plus the
//! paper's ISMC gains, run over one evaluation set drawn from the same distribution with another
//! seed (128 samples). The budget keeps the figures job well under a minute; docs/ROBUSTNESS.md
//! has the 16-sample, 20 × 40, 256-sample study. The
//! picture shows each case's ISE distribution (log scale, one dot per completed sample, the
//! 5/50/95th percentiles as a box) and its completion rate.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use scenarios::{
    ControllerConfig, ControllerKind, Objective, RobustSettings, RobustTuneResult, SampleOutcome,
    Scenario, StudyCase, StudyResult, TuneSettings, UncertaintySet, robustness_study, tune_robust,
};
use serde::Serialize;

use super::claims::{Claim, Verdict};
use super::data::{FigureData, significant};
use crate::output::{self, Csv};
use crate::{Error, project_root};

/// The set file, relative to the project root.
pub(crate) const SET_FILE: &str = "crates/scenarios/scenarios/robust.toml";
/// The evaluation set: the tuning set's distribution, another seed, more samples.
pub(crate) const EVALUATION_SEED: u64 = 2;
/// Samples of the evaluation set.
pub(crate) const EVALUATION_SAMPLES: usize = 128;
/// The robust tunings score candidates on the first this many samples of the set file's
/// tuning set (the figures job's budget: the whole job must run in well under a minute; the
/// first samples of a set do not depend on its size).
const TUNING_SAMPLES: usize = 8;
/// G_max of the robust tunings (20 particles, as SPEC §5; see docs/ROBUSTNESS.md for the cost).
const ROBUST_GENERATIONS: usize = 12;
/// The weight of the robust term.
const ROBUST_WEIGHT: f64 = 1.0;
/// `--quick`: one generation of the SPEC swarm (fewer particles leave no PI-RRCF candidate
/// that runs, which is an error), a short horizon and few samples (CI only).
const QUICK: (usize, usize, usize, usize, f64) = (20, 1, 4, 16, 10.0);
/// "Keeps its margin": completed and ISE at most this many times its nominal ISE.
const MARGIN_FACTOR: f64 = 10.0;

/// Everything fig14 shows.
#[derive(Debug, Clone)]
pub(crate) struct Fig14 {
    /// The cases in drawing order, with their Monte Carlo results.
    pub results: Vec<StudyResult>,
    /// The robust tunings, one per controller (PID, PI-RRCF, ISMC-RRCF).
    pub robust: Vec<RobustTuneResult>,
    /// The tuning set.
    pub tuning_set: UncertaintySet,
    /// The evaluation set.
    pub evaluation_set: UncertaintySet,
    /// The robust swarm's (particles, generations).
    pub robust_budget: (usize, usize),
    /// The horizon of every run \[s\].
    pub horizon: f64,
}

/// The nominal-tuned controllers of the figures job (Figs. 8 and 12), in fig14's order: PID,
/// PI-RRCF (model realization), ISMC-RRCF (sat, Δ = 0.05), each with its default options.
pub(crate) fn nominal(data: &FigureData) -> Vec<ControllerConfig> {
    let tunings: Vec<&super::data::Tuning> = data
        .baseline_tunings
        .iter()
        .chain([&data.ismc_tuning])
        .collect();
    [
        ControllerKind::Pid,
        ControllerKind::PiRrcf,
        ControllerKind::IsmcRrcf,
    ]
    .into_iter()
    .filter_map(|kind| {
        tunings
            .iter()
            .find(|t| t.controller == kind.name())
            .map(|t| ControllerConfig::new(kind, t.gains.values()))
    })
    .collect()
}

/// The controllers fig14 robust-tunes, in its order, with their default options (those of the
/// nominal tunings: PI-RRCF model realization, ISMC-RRCF sat with Δ = 0.05).
const KINDS: [ControllerKind; 3] = [
    ControllerKind::Pid,
    ControllerKind::PiRrcf,
    ControllerKind::IsmcRrcf,
];

/// What the robust tunings and the evaluation run on: the scenario, both sets, the swarm.
#[derive(Debug, Clone)]
pub(crate) struct Setup {
    scenario: Scenario,
    tuning_set: UncertaintySet,
    evaluation_set: UncertaintySet,
    settings: TuneSettings,
}

/// Loads the set file and fixes the budget (`quick`: CI's tiny one); announces the tunings.
pub(crate) fn setup(
    seed: u64,
    quick: bool,
    progress: &mut dyn FnMut(&str),
) -> Result<Setup, Error> {
    let path = project_root().join(SET_FILE);
    let what = "fig14 (robustness)";
    let mut scenario = Scenario::load(&path).map_err(|e| Error::run(what, e))?;
    let mut tuning_set = scenario
        .uncertainty_set
        .clone()
        .ok_or_else(|| {
            Error::Data(format!(
                "{} has no [uncertainty_set] section",
                path.display()
            ))
        })?
        .with_samples(TUNING_SAMPLES)
        .map_err(|e| Error::run(what, e))?;
    let mut evaluation_set = tuning_set
        .clone()
        .with_seed(EVALUATION_SEED)
        .with_samples(EVALUATION_SAMPLES)
        .map_err(|e| Error::run(what, e))?;
    let mut settings = TuneSettings {
        seed,
        generations: ROBUST_GENERATIONS,
        ..TuneSettings::default()
    };
    if quick {
        let (particles, generations, tuning, evaluation, horizon) = QUICK;
        settings.particles = particles;
        settings.generations = generations;
        tuning_set = tuning_set
            .with_samples(tuning)
            .map_err(|e| Error::run(what, e))?;
        evaluation_set = evaluation_set
            .with_samples(evaluation)
            .map_err(|e| Error::run(what, e))?;
        scenario.simulation.horizon = horizon;
    }
    for kind in KINDS {
        progress(&format!(
            "fig14: robust tuning of {} (nominal ISE + worst ISE over {} samples, {}×{})",
            kind.name(),
            tuning_set.samples(),
            settings.particles,
            settings.generations
        ));
    }
    Ok(Setup {
        scenario,
        tuning_set,
        evaluation_set,
        settings,
    })
}

/// The robust tunings of [`KINDS`], side by side on rayon's pool (each result is the same as
/// alone). They do not need the nominal tunings, so the figures job runs them alongside.
pub(crate) fn tune(
    setup: &Setup,
    bars: &indicatif::MultiProgress,
) -> Result<Vec<RobustTuneResult>, Error> {
    let robust_settings = RobustSettings {
        set: setup.tuning_set.clone(),
        objective: Objective::Worst,
        weight: ROBUST_WEIGHT,
    };
    let tunings: Vec<Result<RobustTuneResult, Error>> = std::thread::scope(|scope| {
        let handles: Vec<_> = KINDS
            .iter()
            .map(|&kind| {
                let robust_settings = &robust_settings;
                let mut bar = super::GenerationBar::new(
                    bars,
                    &format!("robust {}", kind.name()),
                    setup.settings.generations,
                );
                scope.spawn(move || {
                    let controller = ControllerConfig::new(kind, Vec::new());
                    tune_robust(
                        &setup.scenario,
                        &controller,
                        robust_settings,
                        &setup.settings,
                        &mut bar,
                    )
                    .map_err(|e| Error::run(format!("robust tuning of {}", kind.name()), e))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(Error::Data("a robust tuning thread panicked".into())))
            })
            .collect()
    });
    tunings.into_iter().collect()
}

/// Runs every case over the evaluation set: each `nominal` controller (PID, PI-RRCF,
/// ISMC-RRCF with their nominal-tuned gains), its `robust` tuning, and the paper's ISMC gains.
pub(crate) fn compute(
    setup: Setup,
    robust: Vec<RobustTuneResult>,
    nominal: &[ControllerConfig],
    progress: &mut dyn FnMut(&str),
) -> Result<Fig14, Error> {
    let what = "fig14 (robustness)";
    let mut cases = Vec::new();
    for controller in nominal {
        let name = controller.kind.name();
        let Some(tuned) = robust
            .iter()
            .find(|r| r.tuning.controller == Some(controller.kind))
        else {
            return Err(Error::Data(format!("fig14: no robust tuning of {name}")));
        };
        progress(&format!(
            "  {name} robust: fitness {:e}, {} evaluations ({} abandoned), {:.1} s",
            tuned.tuning.fitness,
            tuned.tuning.evaluations,
            tuned.tuning.abandoned,
            tuned.tuning.wall_seconds
        ));
        if controller.kind == ControllerKind::IsmcRrcf {
            cases.push(StudyCase {
                tuning: "paper".into(),
                controller: ControllerConfig {
                    gains: ismc::IsmcGains::PAPER.to_array().to_vec(),
                    ..controller.clone()
                },
            });
        }
        cases.push(StudyCase {
            tuning: "nominal-tuned".into(),
            controller: controller.clone(),
        });
        if tuned.tuning.fitness.is_finite() {
            cases.push(StudyCase {
                tuning: "robust-tuned".into(),
                controller: ControllerConfig {
                    gains: tuned.tuning.gains.clone(),
                    ..controller.clone()
                },
            });
        } else {
            // Only a tiny `--quick` swarm gets here: no candidate's nominal run completed.
            progress(&format!(
                "fig14: no robust candidate of {name} completed its nominal run; case left out"
            ));
        }
    }
    progress(&format!(
        "fig14: {} cases over {} samples",
        cases.len(),
        setup.evaluation_set.samples()
    ));
    let results = robustness_study(&setup.scenario, &cases, &setup.evaluation_set)
        .map_err(|e| Error::run(what, e))?;
    Ok(Fig14 {
        results,
        robust,
        robust_budget: (setup.settings.particles, setup.settings.generations),
        horizon: setup.scenario.simulation.horizon,
        tuning_set: setup.tuning_set,
        evaluation_set: setup.evaluation_set,
    })
}

/// The axis label of a case: `ISMC robust` for ISMC-RRCF with robust-tuned gains.
fn label(r: &StudyResult) -> String {
    let name = match r.case.controller.kind {
        ControllerKind::IsmcRrcf => "ISMC",
        ControllerKind::PiRrcf => "PI-RRCF",
        ControllerKind::Pid => "PID",
        ControllerKind::IsmcRrcfAdaptive => "ISMC adaptive-Δ",
        ControllerKind::Ismc => "state ISMC",
    };
    let tuning = r.case.tuning.trim_end_matches("-tuned");
    format!("{name} {tuning}")
}

/// Samples that completed with ISE ≤ [`MARGIN_FACTOR`] × the case's nominal ISE.
fn kept_margin(r: &StudyResult) -> usize {
    let Some(nominal) = r.nominal_ise else {
        return 0;
    };
    r.records
        .iter()
        .filter(|s| s.outcome == SampleOutcome::Completed && s.ise <= MARGIN_FACTOR * nominal)
        .count()
}

/// One row of the per-case table (CSV, summary.json, FIGURES.md).
#[derive(Debug, Clone, Serialize)]
pub(crate) struct CaseRow {
    pub controller: &'static str,
    pub tuning: String,
    pub gains: Vec<f64>,
    pub nominal_ise: Option<f64>,
    pub samples: usize,
    pub completion_rate: f64,
    /// Completed with ISE ≤ 10 × nominal.
    pub margin_rate: f64,
    pub ise_p5: Option<f64>,
    pub ise_p50: Option<f64>,
    pub ise_p95: Option<f64>,
    pub ise_worst: Option<f64>,
    pub worst_sample: usize,
}

/// The per-case rows.
pub(crate) fn rows(fig: &Fig14) -> Vec<CaseRow> {
    fig.results
        .iter()
        .map(|r| {
            let s = &r.summary;
            CaseRow {
                controller: r.case.controller.kind.name(),
                tuning: r.case.tuning.clone(),
                gains: r.case.controller.gains.clone(),
                nominal_ise: r.nominal_ise,
                samples: s.run.samples,
                completion_rate: s.completion_rate,
                margin_rate: kept_margin(r) as f64 / s.run.samples as f64,
                ise_p5: s.ise.map(|i| i.p5),
                ise_p50: s.ise.map(|i| i.p50),
                ise_p95: s.ise.map(|i| i.p95),
                ise_worst: s.ise.map(|i| i.worst),
                worst_sample: s.worst.index,
            }
        })
        .collect()
}

/// One robust tuning, for summary.json.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct RobustTuningRow {
    pub controller: &'static str,
    pub gains: Vec<f64>,
    /// nominal ISE + weight · worst sample ISE over the tuning set.
    pub fitness: f64,
    pub nominal_ise: Option<f64>,
    pub worst_tuning_sample_ise: Option<f64>,
    pub evaluations: usize,
}

/// fig14's entry of summary.json.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Fig14Summary {
    pub set_file: &'static str,
    pub horizon: f64,
    pub tuning_set: (usize, u64),
    pub evaluation_set: (usize, u64),
    pub objective: &'static str,
    pub weight: f64,
    /// (particles, generations) of the robust swarms.
    pub robust_budget: (usize, usize),
    pub robust_tunings: Vec<RobustTuningRow>,
    pub cases: Vec<CaseRow>,
}

/// The summary.json entry.
pub(crate) fn summary(fig: &Fig14) -> Fig14Summary {
    Fig14Summary {
        set_file: SET_FILE,
        horizon: fig.horizon,
        tuning_set: (fig.tuning_set.samples(), fig.tuning_set.seed()),
        evaluation_set: (fig.evaluation_set.samples(), fig.evaluation_set.seed()),
        objective: "worst",
        weight: ROBUST_WEIGHT,
        robust_budget: fig.robust_budget,
        robust_tunings: fig
            .robust
            .iter()
            .map(|r| RobustTuningRow {
                controller: r.tuning.controller_name(),
                gains: r.tuning.gains.clone(),
                fitness: r.tuning.fitness,
                nominal_ise: r.cost.as_ref().map(|c| c.nominal),
                worst_tuning_sample_ise: r.cost.as_ref().map(|c| c.robust),
                evaluations: r.tuning.evaluations,
            })
            .collect(),
        cases: rows(fig),
    }
}

/// Writes `fig14_robustness.csv` (one row per case and sample), `fig14_cases.csv` (one row per
/// case) and the picture into `dir`; returns the files written.
pub(crate) fn write(dir: &Path, fig: &Fig14) -> Result<Vec<PathBuf>, Error> {
    let samples_path = dir.join("fig14_robustness.csv");
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |e: csv::Error| Error::Encode {
            path: path.clone(),
            message: e.to_string(),
        }
    };
    write_records(&samples_path, &fig.results, "tuning")?;
    let cases_path = dir.join("fig14_cases.csv");
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
    let mut csv = Csv::new(&[
        "controller",
        "tuning",
        "gains",
        "nominal_ise",
        "samples",
        "completion_rate",
        "margin_rate",
        "ise_p5",
        "ise_p50",
        "ise_p95",
        "ise_worst",
        "worst_sample",
    ])
    .map_err(err(&cases_path))?;
    for row in rows(fig) {
        let gains: Vec<String> = row.gains.iter().map(|g| format!("{g}")).collect();
        csv.row([
            row.controller.to_string(),
            row.tuning,
            gains.join(" "),
            opt(row.nominal_ise),
            row.samples.to_string(),
            format!("{}", row.completion_rate),
            format!("{}", row.margin_rate),
            opt(row.ise_p5),
            opt(row.ise_p50),
            opt(row.ise_p95),
            opt(row.ise_worst),
            row.worst_sample.to_string(),
        ])
        .map_err(err(&cases_path))?;
    }
    csv.write(&cases_path)?;
    save(dir, "fig14_robustness", fig)?;
    Ok(vec![
        samples_path,
        cases_path,
        dir.join("fig14_robustness.svg"),
        dir.join("fig14_robustness.png"),
    ])
}

/// One CSV row per sample of every study result: the controller, how its gains were obtained
/// (column `tuning_column`), the index, the outcome and the sample's metrics.
pub(crate) fn write_records(
    path: &Path,
    results: &[StudyResult],
    tuning_column: &str,
) -> Result<(), Error> {
    let err = |e: csv::Error| Error::Encode {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut csv = Csv::new(&[
        "controller",
        tuning_column,
        "index",
        "outcome",
        "ise",
        "peak_control",
        "control_variation",
    ])
    .map_err(err)?;
    for r in results {
        for s in &r.records {
            let outcome = match s.outcome {
                SampleOutcome::Completed => "completed",
                SampleOutcome::Diverged => "diverged",
                SampleOutcome::Abandoned => "abandoned",
            };
            csv.row([
                r.case.controller.kind.name().to_string(),
                r.case.tuning.clone(),
                s.index.to_string(),
                outcome.to_string(),
                format!("{}", s.ise),
                format!("{}", s.peak_control),
                format!("{}", s.control_variation),
            ])
            .map_err(err)?;
        }
    }
    csv.write(path)
}

/// The claims-table row "robust against bounded model uncertainty".
pub(crate) fn claim(fig: &Fig14) -> Claim {
    let rows = rows(fig);
    let ismc: Vec<&CaseRow> = rows
        .iter()
        .filter(|r| r.controller == ControllerKind::IsmcRrcf.name())
        .collect();
    let listing = ismc
        .iter()
        .map(|r| {
            format!(
                "{}: {:.1} % complete, {:.1} % within 10× nominal, median ISE {}, p95 {}",
                r.tuning,
                100.0 * r.completion_rate,
                100.0 * r.margin_rate,
                r.ise_p50.map_or("—".into(), |v| significant(v, 3)),
                r.ise_p95.map_or("—".into(), |v| significant(v, 3)),
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let verdict = if ismc.iter().all(|r| r.margin_rate >= 0.95) {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    };
    Claim {
        source: "Title, Section 2",
        paper: "robust against bounded model uncertainty (the RRCF condition; ISMC-RRCF)".into(),
        ours: format!(
            "over {} plants (Δ of Eq. 19 ∈ [−0.05, 0.05], 10 Table 1 parameters ±10 %, \
             disturbance on; {}, seed {}), ISMC-RRCF {listing} (PID and PI-RRCF: Fig. 14)",
            fig.evaluation_set.samples(),
            SET_FILE,
            fig.evaluation_set.seed()
        ),
        criterion: "every ISMC-RRCF gain set (the paper's, nominal-tuned, robust-tuned) keeps its \
                    margin: ≥ 95 % of the samples complete with ISE ≤ 10× its nominal ISE"
            .into(),
        verdict,
    }
}

/// The FIGURES.md section: the picture, the per-case table and how it was made. `images` is
/// the picture's directory prefix (`""` or `"figures/"`).
pub(crate) fn markdown(fig: &Fig14, images: &str) -> String {
    let n = |v: Option<f64>| v.map_or("—".into(), |v| significant(v, 4));
    let mut page = format!(
        "## Fig. 14 — robustness over bounded model uncertainty (not in the paper)\n\n\
         ![Fig. 14]({images}fig14_robustness.png)\n\n\
         Each controller with its nominal-tuned gains (the PSO above), with gains robust-tuned \
         for nominal ISE + {ROBUST_WEIGHT} × worst ISE over the first {tuning} samples of `{SET_FILE}` \
         (seed {tseed}; {particles} particles × {generations} generations), and ISMC-RRCF with the \
         paper's gains, over {samples} other plants of the same set (seed {eseed}): Δ of Eq. 19 \
         uniform on [−0.05, 0.05], the ten identified Table 1 parameters ±10 %, the disturbance \
         of SPEC §4 on; {horizon} s each. \"Within 10×\": completed with ISE ≤ 10 × the case's \
         nominal ISE. Method, commands and a wider set: \
         [`ROBUSTNESS.md`](ROBUSTNESS.md). Data: `fig14_robustness.csv` (per sample), \
         `fig14_cases.csv` (this table).\n\n\
         | controller | gains | nominal ISE | complete | within 10× | median ISE | p95 ISE | \
         worst ISE |\n|---|---|---|---|---|---|---|---|\n",
        tuning = fig.tuning_set.samples(),
        tseed = fig.tuning_set.seed(),
        particles = fig.robust_budget.0,
        generations = fig.robust_budget.1,
        samples = fig.evaluation_set.samples(),
        eseed = fig.evaluation_set.seed(),
        horizon = fig.horizon,
    );
    for r in rows(fig) {
        let gains: Vec<String> = r.gains.iter().map(|g| significant(*g, 4)).collect();
        page.push_str(&format!(
            "| {} | {}: {} | {} | {:.1} % | {:.1} % | {} | {} | {} |\n",
            r.controller,
            r.tuning,
            gains.join(", "),
            n(r.nominal_ise),
            100.0 * r.completion_rate,
            100.0 * r.margin_rate,
            n(r.ise_p50),
            n(r.ise_p95),
            n(r.ise_worst),
        ));
    }
    page.push('\n');
    page
}

const SIZE: (u32, u32) = (1200, 760);

/// Writes `{stem}.svg` and `{stem}.png` into `dir`, each atomically.
fn save(dir: &Path, stem: &str, fig: &Fig14) -> Result<(), Error> {
    super::plot::register_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        draw(&root, fig, stem)?;
        root.present().map_err(|e| plot_err(stem, &e))?;
    }
    output::write_bytes(&dir.join(format!("{stem}.svg")), svg.as_bytes())?;
    output::replace_with(&dir.join(format!("{stem}.png")), |tmp| {
        let root = BitMapBackend::new(tmp, SIZE).into_drawing_area();
        draw(&root, fig, stem)?;
        root.present().map_err(|e| plot_err(stem, &e))
    })
}

/// Any displayable plotters error as an error of `figure`.
pub(crate) fn plot_err(figure: &str, e: &dyn std::fmt::Display) -> Error {
    Error::Plot {
        figure: figure.to_string(),
        message: e.to_string(),
    }
}

/// The colour of a controller.
pub(crate) fn color(kind: ControllerKind) -> RGBColor {
    match kind {
        ControllerKind::Pid => RGBColor(44, 160, 44),
        ControllerKind::PiRrcf => RGBColor(255, 127, 14),
        ControllerKind::IsmcRrcf => RGBColor(31, 119, 180),
        ControllerKind::IsmcRrcfAdaptive => RGBColor(148, 103, 189),
        ControllerKind::Ismc => RGBColor(140, 86, 75),
    }
}

/// A deterministic horizontal offset in [−0.3, 0.3) for sample `index`.
fn jitter(index: usize) -> f64 {
    let golden = 0.618_033_988_749_895;
    ((index as f64 * golden).fract() - 0.5) * 0.6
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Fig14,
    name: &str,
) -> Result<(), Error> {
    let err = |e: &dyn std::fmt::Display| plot_err(name, e);
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let log = |v: f64| v.max(1e-300).log10();
    let values: Vec<f64> = fig
        .results
        .iter()
        .flat_map(|r| &r.records)
        .filter(|s| s.outcome == SampleOutcome::Completed)
        .map(|s| log(s.ise))
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(Error::Data("fig14: no sample completed".into()));
    }
    // Room above the data for the diverged row and the rates.
    let (y0, y1) = ((lo - 0.2).floor(), (hi + 0.2).ceil() + 1.0);
    let diverged_y = y1 - 0.75;
    let n = fig.results.len();
    let labels: Vec<String> = fig.results.iter().map(label).collect();
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "Fig. 14 — ISE over {} uncertain plants (Δ ∈ [−0.05, 0.05], Table 1 ±10 %, \
                 disturbed), log scale",
                fig.evaluation_set.samples()
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .margin_right(24)
        .x_label_area_size(70)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_labels((y1 - y0) as usize + 1)
        .y_label_formatter(&|v: &f64| {
            if (v - v.round()).abs() < 1e-9 && *v < diverged_y - 0.3 {
                format!("1e{:.0}", v.round())
            } else {
                String::new()
            }
        })
        .y_desc("ISE (completed samples)")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, r) in fig.results.iter().enumerate() {
        let x = i as f64;
        let c = color(r.case.controller.kind);
        let dots = r
            .records
            .iter()
            .filter(|s| s.outcome == SampleOutcome::Completed)
            .map(|s| Circle::new((x + jitter(s.index), log(s.ise)), 2, c.mix(0.5).filled()));
        chart.draw_series(dots).map_err(|e| err(&e))?;
        let diverged = r
            .records
            .iter()
            .filter(|s| s.outcome != SampleOutcome::Completed)
            .map(|s| Cross::new((x + jitter(s.index), diverged_y), 3, RED.stroke_width(1)));
        chart.draw_series(diverged).map_err(|e| err(&e))?;
        if let Some(stats) = r.summary.ise {
            let (p5, p50, p95) = (log(stats.p5), log(stats.p50), log(stats.p95));
            let w = 0.35;
            let stroke = c.stroke_width(2);
            chart
                .draw_series([
                    PathElement::new(vec![(x - w, p5), (x + w, p5)], stroke),
                    PathElement::new(vec![(x - w, p95), (x + w, p95)], stroke),
                    PathElement::new(vec![(x - w, p5), (x - w, p95)], stroke),
                    PathElement::new(vec![(x + w, p5), (x + w, p95)], stroke),
                    PathElement::new(vec![(x - w, p50), (x + w, p50)], BLACK.stroke_width(3)),
                ])
                .map_err(|e| err(&e))?;
        }
        if let Some(nominal) = r.nominal_ise {
            chart
                .draw_series([Cross::new((x, log(nominal)), 6, BLACK.stroke_width(2))])
                .map_err(|e| err(&e))?;
        }
        let rates = [
            format!("complete {:.0} %", 100.0 * r.summary.completion_rate),
            format!(
                "≤ 10× nominal {:.0} %",
                100.0 * kept_margin(r) as f64 / r.summary.run.samples as f64
            ),
        ];
        for (line, text) in rates.into_iter().enumerate() {
            chart
                .draw_series([Text::new(
                    text,
                    (x - 0.42, y1 - 0.08 - 0.22 * line as f64),
                    ("sans-serif", 14).into_font(),
                )])
                .map_err(|e| err(&e))?;
        }
    }
    chart
        .draw_series([Text::new(
            "red × (top row): diverged samples; black ×: nominal ISE; box: 5–95 %, bar: median",
            (-0.45, y0 + 0.25),
            ("sans-serif", 14).into_font(),
        )])
        .map_err(|e| err(&e))?;
    Ok(())
}
