//! What the realistic study writes: the claims table (each claim of the paper's Section 5
//! re-tested with the voltage limit and the sensor noise), the tidy CSV files and
//! `REALISTIC.md`. Everything here works on [`Realistic`]; nothing simulates.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use scenarios::{ControllerKind, SampleOutcome, Stats, StudyResult};

use super::compute::{Eval, KINDS, LayerCase, NoiseCase, ParetoPoint, Realistic, SweepRow, names};
use crate::Error;
use crate::figures::analysis;
use crate::figures::claims::{Claim, Verdict, settled_error};
use crate::figures::data::{Run, significant};
use crate::figures::markdown::{cell, claims_table};
use crate::output::Csv;

/// "Tracks the reference": |e| ≤ 1 % of r over the last second of every step (as FIGURES.md).
const TRACKING_TOLERANCE: f64 = 0.01;
/// "Chatters": the chattering index is at least ten times that of sat, Δ = 0.05.
const CHATTER_RATIO: f64 = 10.0;
/// "Keeps its margin" under model uncertainty: completed and ISE at most this many times the
/// nominal ISE (as Fig. 14).
const MARGIN_FACTOR: f64 = 10.0;
/// The onset of the pulse disturbance \[s\] (SPEC §4).
const PULSE_ONSET: f64 = 12.0;

/// Four significant digits.
fn n(v: f64) -> String {
    significant(v, 4)
}

fn find<'a>(runs: &'a [Run], series: &str) -> Option<&'a Run> {
    runs.iter().find(|r| r.series == series)
}

fn noise_case<'a>(data: &'a Realistic, series: &str) -> Option<&'a NoiseCase> {
    data.noise.iter().find(|c| c.series == series)
}

/// The claims table, in the paper's order (as FIGURES.md), then the sweep.
pub(crate) fn claims(data: &Realistic) -> Vec<Claim> {
    vec![
        tuned_gains(data),
        tracking(data),
        sign_chatters(data),
        boundary_layer(data),
        finite_time(data),
        accuracy(data),
        disturbance(data),
        robustness(data),
        sweep(data),
        pareto(data),
    ]
    .into_iter()
    .chain(data.layer_cases.iter().map(adaptive_layer))
    .collect()
}

/// The fixed-Δ run with the lowest ISE (completed runs only).
fn best_fixed(case: &LayerCase) -> Option<(f64, Eval)> {
    case.fixed
        .iter()
        .filter(|(_, e)| e.completed)
        .min_by(|a, b| a.1.ise.total_cmp(&b.1.ise))
        .copied()
}

fn adaptive_layer(case: &LayerCase) -> Claim {
    let paper = "the tracking performance may be further enhanced with the adaptive boundary \
                 layer method instead of the fixed ones";
    let a = case.adaptive;
    let Some((delta, best)) = best_fixed(case).filter(|_| a.completed) else {
        return unchecked(
            "Section 6 (adaptive Δ)",
            paper,
            "completed boundary-layer runs",
        );
    };
    let dominates = a.ise <= best.ise
        && a.chattering <= best.chattering
        && (a.ise < best.ise || a.chattering < best.chattering);
    Claim {
        source: "Section 6 (adaptive Δ)",
        paper: paper.into(),
        ours: format!(
            "{}: adaptive (λ = {}) ISE {}, chattering {} V/s; best fixed Δ = {delta}: ISE {}, \
             chattering {} V/s; {}",
            case.setting,
            n(case.adaptive_gains.get(5).copied().unwrap_or(f64::NAN)),
            significant(a.ise, 7),
            significant(a.chattering, 7),
            significant(best.ise, 7),
            significant(best.chattering, 7),
            case.fixed
                .iter()
                .map(|(d, e)| format!("Δ = {d}: {} / {} V/s", n(e.cost()), n(e.chattering)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        criterion: "each tuned by the same PSO in this setting (the fixed Δ ∈ {0.005, 0.05, 0.5, \
                    2} with ISMC-RRCF's tuned gains): the adaptive layer's ISE and chattering \
                    index are both no higher than those of the fixed Δ with the lowest ISE, \
                    one of them lower"
            .into(),
        verdict: Verdict::from_bool(dominates),
    }
}

fn pareto(data: &Realistic) -> Claim {
    let paper = "PSO determines the optimal gains k = 42.02, ξ = 90.68, μ = 0.89, c = 0.34, \
                 δ = 0.0013";
    let (_, theirs) = data.pareto_marks;
    let front: Vec<&ParetoPoint> = data.pareto.iter().filter(|p| p.feasible()).collect();
    if front.is_empty() || !theirs.completed {
        return unchecked("Section 6", paper, "a feasible front point");
    }
    let dominating: Vec<&&ParetoPoint> = front
        .iter()
        .filter(|p| p.eval.ise <= theirs.ise && p.eval.chattering <= theirs.chattering)
        .collect();
    let floor = data.floor.ise;
    Claim {
        source: "Section 6 (front)",
        paper: paper.into(),
        ours: format!(
            "the paper's gains: chattering {} V/s, ISE {}× the floor; {} of {} front points \
             (chattering ≤ ε, ε = {} … {} V/s) have both lower, e.g. ε = {}: {} V/s, {}×",
            n(theirs.chattering),
            n(theirs.ise / floor),
            dominating.len(),
            front.len(),
            n(front.first().map_or(f64::NAN, |p| p.bound)),
            n(front.last().map_or(f64::NAN, |p| p.bound)),
            dominating
                .first()
                .map_or_else(|| "—".into(), |p| n(p.bound)),
            dominating
                .first()
                .map_or_else(|| "—".into(), |p| n(p.eval.chattering)),
            dominating
                .first()
                .map_or_else(|| "—".into(), |p| n(p.eval.ise / floor)),
        ),
        criterion: "with the voltage limit and the noise, no point of ISMC-RRCF's ISE–chattering \
                    front (ε-constraint tunings of the same PSO budget) has both a lower ISE and \
                    a lower chattering index than the paper's gains"
            .into(),
        verdict: Verdict::from_bool(dominating.is_empty()),
    }
}

fn tuned_gains(data: &Realistic) -> Claim {
    let paper = "PSO determines the gains that minimize the tracking error (ISE)";
    let (Some(tuned), Some(theirs)) = (
        noise_case(data, &names::tuned(ControllerKind::IsmcRrcf)),
        noise_case(data, names::PAPER),
    ) else {
        return unchecked("Fig. 8", paper, "ismc-rrcf noise cases");
    };
    let median = |c: &NoiseCase| c.stats(|e| e.ise).map_or(f64::INFINITY, |s| s.p50);
    let (ours, paper_ise) = (median(tuned), median(theirs));
    let floor = data.floor.ise;
    Claim {
        source: "Fig. 8",
        paper: paper.into(),
        ours: format!(
            "median ISE over {} fresh noise seeds: tuned {} ({}× the floor), the paper's gains \
             {} ({}×)",
            tuned.runs.len(),
            n(ours),
            n(ours / floor),
            n(paper_ise),
            n(paper_ise / floor)
        ),
        criterion: "the tuned gains' median ISE over fresh noise seeds is below the paper's \
                    gains'"
            .into(),
        verdict: Verdict::from_bool(ours < paper_ise),
    }
}

fn tracking(data: &Realistic) -> Claim {
    let paper = "ISMC-RRCF tracks the time-varying step reference";
    let mut parts = Vec::new();
    let mut ok = true;
    for name in [names::tuned(ControllerKind::IsmcRrcf), names::PAPER.into()] {
        let Some(run) = find(&data.tracking, &name) else {
            return unchecked("Fig. 9", paper, &name);
        };
        if run.completed {
            let worst = settled_error(run);
            ok &= worst <= TRACKING_TOLERANCE;
            parts.push(format!("{name}: max |e|/r = {} %", n(100.0 * worst)));
        } else {
            ok = false;
            parts.push(format!("{name}: {}", run.short_outcome()));
        }
    }
    Claim {
        source: "Fig. 9",
        paper: paper.into(),
        ours: format!("noise seed 1: {}", parts.join("; ")),
        criterion: format!(
            "for the tuned and the paper's gains: |e| ≤ {} % of r on the true output over the \
             last second of every step",
            100.0 * TRACKING_TOLERANCE
        ),
        verdict: Verdict::from_bool(ok),
    }
}

fn sign_chatters(data: &Realistic) -> Claim {
    let paper = "with sign(·) the fast discontinuous switching (chattering) decreases tracking \
                 accuracy";
    let pairs = [
        (names::tuned(ControllerKind::IsmcRrcf), names::SIGN, "tuned"),
        (names::PAPER.to_string(), names::SIGN_PAPER, "paper's"),
    ];
    let mut ours = Vec::new();
    let mut holds = true;
    for (sat, sign, which) in &pairs {
        let (Some(sat), Some(sign)) = (find(&data.tracking, sat), find(&data.switching, sign))
        else {
            return unchecked("Fig. 10", paper, sign);
        };
        let (c_sat, c_sign) = (analysis::chattering(sat), analysis::chattering(sign));
        let ok = !sign.completed || (c_sign >= CHATTER_RATIO * c_sat && sign.ise() > sat.ise());
        holds &= ok;
        ours.push(format!(
            "{which} gains: sign {} V/s, ISE {} vs sat {} V/s, ISE {}",
            n(c_sign),
            n(sign.ise()),
            n(c_sat),
            n(sat.ise())
        ));
    }
    Claim {
        source: "Fig. 10",
        paper: paper.into(),
        ours: ours.join("; "),
        criterion: format!(
            "for the tuned and the paper's gains: chattering index of sign ≥ {CHATTER_RATIO}× \
             that of sat Δ = 0.05 and a larger ISE (or the sign run diverges)"
        ),
        verdict: Verdict::from_bool(holds),
    }
}

fn boundary_layer(data: &Realistic) -> Claim {
    let paper = "too thin a boundary layer does not suppress chattering; thicker ones remove it \
                 at the expense of tracking performance";
    if data.layers.len() < 4 {
        return unchecked("Fig. 11", paper, "boundary-layer runs");
    }
    let chatter: Vec<f64> = data
        .layers
        .iter()
        .map(|r| {
            if r.completed {
                analysis::chattering(r)
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let ise: Vec<f64> = data.layers.iter().map(Run::ise).collect();
    let falls = chatter.windows(2).all(|w| w[1] < w[0]);
    let rises = ise[1..].windows(2).all(|w| w[1] > w[0]);
    Claim {
        source: "Fig. 11",
        paper: paper.into(),
        ours: data
            .layers
            .iter()
            .zip(chatter.iter().zip(&ise))
            .map(|(r, (c, i))| format!("{}: {} V/s, ISE {}", r.label, n(*c), n(*i)))
            .collect::<Vec<_>>()
            .join("; "),
        criterion: "tuned gains: the chattering index falls strictly as Δ grows through 0.005, \
                    0.05, 0.5, 2 (a diverged run counts as infinite) and the ISE rises strictly \
                    from Δ = 0.05 to 0.5 to 2"
            .into(),
        verdict: Verdict::from_bool(falls && rises),
    }
}

fn finite_time(data: &Realistic) -> Claim {
    let paper = "the sliding variable reaches s = 0 in finite time, within the bound of Eq. (9)";
    if data.finite_time.is_empty() {
        return unchecked("Fig. 13", paper, "ismc runs");
    }
    let holds = data
        .finite_time
        .iter()
        .all(|f| f.convergence_time.is_some_and(|t| t <= f.bound));
    Claim {
        source: "Fig. 13",
        paper: paper.into(),
        ours: data
            .finite_time
            .iter()
            .map(|f| {
                format!(
                    "{}: converged {} (bound {} s)",
                    f.run.series,
                    f.convergence_time
                        .map_or_else(|| "never".to_string(), |t| format!("at {} s", n(t))),
                    n(f.bound)
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        criterion: "for the tuned and the paper's gains: |s| stays within 1 % of |s(0)| from a \
                    time no later than the Eq. (9) bound (the bound assumes an unlimited input)"
            .into(),
        verdict: Verdict::from_bool(holds),
    }
}

/// The ISE statistics of the tuned controllers over the fresh noise seeds, in [`KINDS`] order.
fn tuned_ise(data: &Realistic, value: impl Fn(&Eval) -> f64 + Copy) -> Vec<Option<Stats>> {
    KINDS
        .iter()
        .map(|&k| noise_case(data, &names::tuned(k)).and_then(|c| c.stats(value)))
        .collect()
}

fn accuracy(data: &Realistic) -> Claim {
    let paper = "ISMC-RRCF gives better tracking accuracy than PID and PI-RRCF";
    let stats = tuned_ise(data, |e| e.ise);
    let [Some(pid), Some(pi), Some(ismc)] = stats.as_slice() else {
        return unchecked("Fig. 12", paper, "tuned noise cases");
    };
    let separable = ismc.p95 < pid.p5 && ismc.p95 < pi.p5;
    Claim {
        source: "Fig. 12",
        paper: paper.into(),
        ours: format!(
            "ISE / floor over the fresh noise seeds (p5–p50–p95): pid {}–{}–{}, pi-rrcf {}–{}–{}, \
             ismc-rrcf {}–{}–{}",
            n(pid.p5 / data.floor.ise),
            n(pid.p50 / data.floor.ise),
            n(pid.p95 / data.floor.ise),
            n(pi.p5 / data.floor.ise),
            n(pi.p50 / data.floor.ise),
            n(pi.p95 / data.floor.ise),
            n(ismc.p5 / data.floor.ise),
            n(ismc.p50 / data.floor.ise),
            n(ismc.p95 / data.floor.ise),
        ),
        criterion: "each controller tuned by the same PSO on the realistic scenario: ISMC-RRCF's \
                    95th-percentile ISE over the fresh noise seeds is below the 5th percentile \
                    of both PID's and PI-RRCF's (the difference is not noise)"
            .into(),
        verdict: Verdict::from_bool(separable),
    }
}

fn disturbance(data: &Realistic) -> Claim {
    let paper = "ISMC-RRCF rejects the disturbance better than PID and PI-RRCF";
    let stats = tuned_ise(data, |e| e.pulse_peak.unwrap_or(f64::NAN));
    let [Some(pid), Some(pi), Some(ismc)] = stats.as_slice() else {
        return unchecked("Fig. 12", paper, "pulse peaks");
    };
    Claim {
        source: "Fig. 12",
        paper: paper.into(),
        ours: format!(
            "median peak |e| within 2 s of the pulse at {PULSE_ONSET} s over the fresh noise \
             seeds: pid {}, pi-rrcf {}, ismc-rrcf {} 1/m",
            n(pid.p50),
            n(pi.p50),
            n(ismc.p50)
        ),
        criterion: "ISMC-RRCF's median peak error after the pulse onset is below PID's and \
                    PI-RRCF's"
            .into(),
        verdict: Verdict::from_bool(ismc.p50 < pid.p50 && ismc.p50 < pi.p50),
    }
}

/// Samples that completed with ISE ≤ [`MARGIN_FACTOR`] × the nominal ISE, as a fraction.
fn margin_rate(r: &StudyResult) -> f64 {
    let kept = r
        .records
        .iter()
        .filter(|s| {
            s.outcome == SampleOutcome::Completed
                && r.nominal_ise
                    .is_some_and(|nominal| s.ise <= MARGIN_FACTOR * nominal)
        })
        .count();
    kept as f64 / r.records.len().max(1) as f64
}

fn robustness(data: &Realistic) -> Claim {
    let paper = "ISMC-RRCF is robust against the model uncertainty (and the disturbance)";
    let Some(ismc) = data
        .uncertainty
        .iter()
        .find(|r| r.case.controller.kind == ControllerKind::IsmcRrcf && r.case.tuning == "tuned")
    else {
        return unchecked("Section 5", paper, "uncertainty study");
    };
    let ours = data
        .uncertainty
        .iter()
        .map(|r| {
            format!(
                "{} ({}): complete {} %, within {MARGIN_FACTOR}× nominal {} %",
                r.case.controller.kind.name(),
                r.case.tuning,
                n(100.0 * r.summary.completion_rate),
                n(100.0 * margin_rate(r))
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Claim {
        source: "Section 5 (Fig. 14)",
        paper: paper.into(),
        ours,
        criterion: format!(
            "over the {} plants of Fig. 14's set (Δ ∈ [−0.05, 0.05], Table 1 ±10 %) with the \
             voltage limit and the noise: every run of the tuned ISMC-RRCF completes with ISE \
             ≤ {MARGIN_FACTOR}× its nominal ISE",
            data.evaluation_set.samples()
        ),
        verdict: Verdict::from_bool(margin_rate(ismc) >= 1.0),
    }
}

fn sweep(data: &Realistic) -> Claim {
    let paper = "ISMC-RRCF outperforms the other controllers (Section 5, conclusion)";
    let mut worse = Vec::new();
    let mut points = 0;
    let tuned = |r: &SweepRow| r.tuned.as_ref().map(|(_, e)| e.cost());
    for r in data
        .sweep
        .iter()
        .filter(|r| r.kind == ControllerKind::IsmcRrcf)
    {
        let Some(ismc) = tuned(r) else { continue };
        points += 1;
        for other in data
            .sweep
            .iter()
            .filter(|o| o.point == r.point && o.kind != ControllerKind::IsmcRrcf)
        {
            if let Some(cost) = tuned(other)
                && cost < ismc
            {
                worse.push(format!(
                    "U_max = {} V, σ = {}: {} {} < ismc-rrcf {}",
                    r.point.u_max,
                    r.point.sigma,
                    other.kind.name(),
                    significant(cost / r.floor, 7),
                    significant(ismc / r.floor, 7)
                ));
            }
        }
    }
    Claim {
        source: "Section 6",
        paper: paper.into(),
        ours: if worse.is_empty() {
            format!("ISMC-RRCF has the lowest ISE at all {points} tuned points")
        } else {
            format!(
                "lower ISE / floor than ISMC-RRCF at {} of {points} tuned points: {}",
                worse.len(),
                worse.join("; ")
            )
        },
        criterion: "at every tuned point of the sweep (each controller tuned there by the same \
                    PSO), ISMC-RRCF's ISE is the lowest of the three"
            .into(),
        verdict: Verdict::from_bool(worse.is_empty() && points > 0),
    }
}

fn unchecked(source: &'static str, paper: &str, missing: &str) -> Claim {
    Claim {
        source,
        paper: paper.into(),
        ours: String::new(),
        criterion: String::new(),
        verdict: Verdict::NotChecked(format!("`{missing}` missing")),
    }
}

fn encode_err(path: &Path) -> impl Fn(csv::Error) -> Error + '_ {
    move |e| Error::Encode {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{v}"))
}

fn gains_text(gains: &[f64]) -> String {
    gains
        .iter()
        .map(|g| format!("{g}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The tidy CSV files: the sweep, the noise seeds, the uncertainty set. Returns their paths.
pub(crate) fn write_csv(dir: &Path, data: &Realistic) -> Result<Vec<PathBuf>, Error> {
    let sweep_path = dir.join("realistic_sweep.csv");
    let err = encode_err(&sweep_path);
    let mut csv = Csv::new(&[
        "u_max",
        "sigma",
        "controller",
        "gains_from",
        "gains",
        "completed",
        "ise",
        "floor",
        "ise_over_floor",
        "iae",
        "chattering",
        "peak_control",
    ])
    .map_err(&err)?;
    for r in &data.sweep {
        let design_gains = data
            .tunings
            .iter()
            .find(|t| t.controller == r.kind.name())
            .map(|t| t.gains.values())
            .unwrap_or_default();
        let rows = r
            .tuned
            .as_ref()
            .map(|(g, e)| ("this point", g.clone(), *e))
            .into_iter()
            .chain([("design point", design_gains, r.design)]);
        for (from, gains, e) in rows {
            csv.row([
                format!("{}", r.point.u_max),
                format!("{}", r.point.sigma),
                r.kind.name().to_string(),
                from.to_string(),
                gains_text(&gains),
                e.completed.to_string(),
                format!("{}", e.ise),
                format!("{}", r.floor),
                format!("{}", e.ise / r.floor),
                format!("{}", e.iae),
                format!("{}", e.chattering),
                format!("{}", e.peak_control),
            ])
            .map_err(&err)?;
        }
    }
    csv.write(&sweep_path)?;

    let noise_path = dir.join("realistic_noise.csv");
    let err = encode_err(&noise_path);
    let mut csv = Csv::new(&[
        "series",
        "controller",
        "noise_seed",
        "completed",
        "ise",
        "iae",
        "chattering",
        "peak_control",
        "pulse_peak_error",
    ])
    .map_err(&err)?;
    for case in &data.noise {
        for (seed, e) in &case.runs {
            csv.row([
                case.series.clone(),
                case.controller.kind.name().to_string(),
                seed.to_string(),
                e.completed.to_string(),
                format!("{}", e.ise),
                format!("{}", e.iae),
                format!("{}", e.chattering),
                format!("{}", e.peak_control),
                opt(e.pulse_peak),
            ])
            .map_err(&err)?;
        }
    }
    csv.write(&noise_path)?;

    let set_path = dir.join("realistic_uncertainty.csv");
    crate::figures::fig14::write_records(&set_path, &data.uncertainty, "gains_from")?;

    let pareto_path = dir.join("realistic_pareto.csv");
    let err = encode_err(&pareto_path);
    let mut csv = Csv::new(&[
        "series",
        "chattering_bound",
        "feasible",
        "gains",
        "ise",
        "ise_over_floor",
        "chattering",
        "peak_control",
    ])
    .map_err(&err)?;
    let tuned_gains = data
        .tunings
        .iter()
        .find(|t| t.controller == ControllerKind::IsmcRrcf.name())
        .map(|t| t.gains.values())
        .unwrap_or_default();
    let marks = [
        ("unconstrained", tuned_gains, data.pareto_marks.0),
        ("paper-gains", data.paper_gains.clone(), data.pareto_marks.1),
    ];
    let rows = data
        .pareto
        .iter()
        .map(|p| {
            (
                "front",
                Some(p.bound),
                p.feasible(),
                p.gains.clone(),
                p.eval,
            )
        })
        .chain(
            data.mopso
                .points
                .iter()
                .map(|(g, e)| ("mopso", None, e.completed, g.clone(), *e)),
        )
        .chain(
            marks
                .into_iter()
                .map(|(name, g, e)| (name, None, true, g, e)),
        );
    for (series, bound, feasible, gains, e) in rows {
        csv.row([
            series.to_string(),
            opt(bound),
            feasible.to_string(),
            gains_text(&gains),
            format!("{}", e.ise),
            format!("{}", e.ise / data.floor.ise),
            format!("{}", e.chattering),
            format!("{}", e.peak_control),
        ])
        .map_err(&err)?;
    }
    csv.write(&pareto_path)?;
    Ok(vec![
        sweep_path.clone(),
        noise_path.clone(),
        set_path.clone(),
        pareto_path.clone(),
    ])
}

fn stats_text(s: Option<Stats>, scale: f64) -> [String; 3] {
    s.map_or_else(
        || ["—".into(), "—".into(), "—".into()],
        |s| [n(s.p5 / scale), n(s.p50 / scale), n(s.p95 / scale)],
    )
}

/// `REALISTIC.md`. `images` is the path prefix of the PNGs (`figures/` in `docs/`, empty in
/// the output directory).
pub(crate) fn page(data: &Realistic, claims: &[Claim], command: &str, images: &str) -> String {
    let mut out = String::new();
    let floor = data.floor.ise;
    let (particles, generations) = data.budget;
    let _ = write!(
        out,
        "# The IPMC as it is driven in a lab: the paper's claims at the physical limit\n\n\
         <!-- Generated by `{command}`. Do not edit by hand: rerun the command. -->\n\n\
         Every number and picture on this page comes from one command, run from the project \
         root:\n\n```sh\n{command}\n```\n\n\
         It writes the data (`realistic_sweep.csv`, `realistic_noise.csv`, \
         `realistic_uncertainty.csv`, `realistic_pareto.csv`, `realistic_tracking.csv`) and the pictures to \
         `target/study/realistic/`; the full run with the default output directory also \
         rewrites this page and `docs/figures/realistic_*.png`. `--quick` cuts the budget (for \
         CI) and `--out DIR` writes elsewhere; neither touches `docs/`.\n\n"
    );
    if data.quick {
        out.push_str(
            "> **Quick run.** The PSO budget, the horizon and the sample counts were cut; no \
             number below is the study's.\n\n",
        );
    }
    let _ = write!(
        out,
        "## Setting\n\n\
         - Scenario: {}.\n\
         - The controllers condition their integrators while the actuator saturates \
         (anti-windup, on by default; see `docs/CONTROLLERS.md`). They see the measured output \
         and the applied input; the metrics use the true output.\n\
         - PSO (SPEC §5): {particles} particles, {generations} generations, seed {}, fitness = \
         ISE on the true output of the disturbed realistic run, the same noise seed for every \
         candidate. PID, PI-RRCF (model realization) and ISMC-RRCF (sat, Δ = 0.05) are each \
         tuned so, within the boxes of `ControllerKind::search_bounds`.\n\
         - **The physical floor** (`scenarios floor`, `ise_floor` in \
         `crates/scenarios/src/floor.rs`): the ISE of the one-step-ahead greedy controller \
         that knows the nominal plant and has no preview; no controller within the voltage \
         limit does better on the undisturbed nominal plant (`docs/CONTROLLERS.md` gives the \
         argument). Here it is {} with |u| ≤ {} V and {} without a limit ({} of {} periods \
         saturated at {} V). The runs below are disturbed, noisy and sometimes on other \
         plants, to which the bound does not apply: a disturbance that pushes the output \
         toward the reference during a saturated transient (the pulse d = 0.2 at 12 s while a \
         slow rise to r = 0.5 is still under way) can bring a ratio slightly below 1.\n\n",
        data.scenario,
        data.seed,
        significant(floor, 8),
        data.design.u_max,
        significant(data.floor_unlimited.ise, 8),
        data.floor.saturated_periods,
        data.floor.periods,
        data.design.u_max,
    );

    out.push_str(
        "## Tuned gains at the design point\n\n\
         | controller | gains | ISE (seed 1) | ISE / floor | chattering [V/s] | peak \\|u\\| [V] |\n\
         |---|---|---|---|---|---|\n",
    );
    for (t, run) in data.tunings.iter().zip(&data.tracking) {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} |",
            t.controller,
            t.gains.describe(4),
            significant(t.fitness, 6),
            n(t.fitness / floor),
            n(analysis::chattering(run)),
            n(peak(run)),
        );
    }
    if let Some(paper) = find(&data.tracking, names::PAPER) {
        let _ = writeln!(
            out,
            "| ismc-rrcf, the paper's gains | {} | {} | {} | {} | {} |",
            paper.gains.describe(4),
            significant(paper.ise(), 6),
            n(paper.ise() / floor),
            n(analysis::chattering(paper)),
            n(peak(paper)),
        );
    }
    out.push('\n');

    out.push_str(
        "## Claims\n\nEach row re-tests a claim of the paper's Sections 5–6 with the voltage \
         limit and the sensor noise. The verdict is computed from the data by the criterion \
         shown (see `xtask/src/study/report.rs`); `docs/FIGURES.md` has the same claims in the \
         paper's idealized setting.\n\n",
    );
    claims_table(&mut out, claims);

    let _ = write!(
        out,
        "## Tracking with the voltage limit and the noise\n\n\
         ![tracking]({images}realistic_tracking.png)\n\n\
         The three tuned controllers at the design point, noise seed 1: curvature (true \
         output) with the reference, the applied voltage and the error. Data: \
         `realistic_tracking.csv` (`series,t,r,y,u,e,s`).\n\n"
    );

    let _ = write!(
        out,
        "## Fresh noise seeds\n\nEach gain set run with the {} noise seeds {}–{} (the tunings \
         saw seed 1). Percentiles p5 / p50 / p95 over the completed runs. Data: \
         `realistic_noise.csv`.\n\n\
         | series | completed | ISE / floor p5 | p50 | p95 | chattering [V/s] p5 | p50 | p95 |\n\
         |---|---|---|---|---|---|---|---|\n",
        data.noise.first().map_or(0, |c| c.runs.len()),
        data.noise
            .first()
            .and_then(|c| c.runs.first())
            .map_or(0, |r| r.0),
        data.noise
            .first()
            .and_then(|c| c.runs.last())
            .map_or(0, |r| r.0),
    );
    for c in &data.noise {
        let [i5, i50, i95] = stats_text(c.stats(|e| e.ise), floor);
        let [c5, c50, c95] = stats_text(c.stats(|e| e.chattering), 1.0);
        let _ = writeln!(
            out,
            "| `{}` | {}/{} | {i5} | {i50} | {i95} | {c5} | {c50} | {c95} |",
            c.series,
            c.completed(),
            c.runs.len()
        );
    }
    out.push('\n');

    let _ = write!(
        out,
        "## Model uncertainty\n\nThe design-point gains over the {} plants of Fig. 14's \
         evaluation set (`crates/scenarios/scenarios/robust.toml`, seed {}: Δ of Eq. 19 in \
         [−0.05, 0.05], every identified Table 1 parameter ±10 %), with the voltage limit, the \
         noise (seed 1) and the disturbance. Data: `realistic_uncertainty.csv`.\n\n\
         | controller | gains | nominal ISE / floor | completed | within {MARGIN_FACTOR}× nominal | \
         ISE / floor p5 | p50 | p95 | worst |\n|---|---|---|---|---|---|---|---|---|\n",
        data.evaluation_set.samples(),
        data.evaluation_set.seed(),
    );
    for r in &data.uncertainty {
        let [p5, p50, p95] = stats_text(r.summary.ise, floor);
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} % | {} % | {p5} | {p50} | {p95} | {} |",
            r.case.controller.kind.name(),
            r.case.tuning,
            r.nominal_ise.map_or_else(|| "—".into(), |v| n(v / floor)),
            n(100.0 * r.summary.completion_rate),
            n(100.0 * margin_rate(r)),
            r.summary
                .ise
                .map_or_else(|| "—".into(), |s| n(s.worst / floor)),
        );
    }
    out.push('\n');

    out.push_str(
        "## sign(·) against sat(·), and the boundary layer\n\nISMC-RRCF at the design point, \
         noise seed 1.\n\n\
         | series | outcome | ISE / floor | chattering [V/s] | peak \\|u\\| [V] |\n\
         |---|---|---|---|---|\n",
    );
    let ismc_runs = data
        .tracking
        .iter()
        .filter(|r| r.gains.0.len() == 5)
        .chain(&data.switching)
        .chain(&data.layers);
    for r in ismc_runs {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} |",
            r.series,
            cell(r.short_outcome()),
            n(r.ise() / floor),
            n(analysis::chattering(r)),
            n(peak(r))
        );
    }
    out.push_str("\n**Eq. (9).** | series | s₀ | bound [s] | measured [s] |\n|---|---|---|---|\n");
    for f in &data.finite_time {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} |",
            f.run.series,
            n(f.s0),
            n(f.bound),
            f.convergence_time.map_or_else(|| "not converged".into(), n)
        );
    }
    out.push('\n');

    out.push_str(
        "## The adaptive boundary layer\n\nThe paper's outlook (Section 6): an adaptive \
         boundary layer instead of the fixed ones. `ismc-rrcf-adaptive` steps Δ by Slotine's \
         balance condition Δ̇ + λΔ = ξ within [0.01, 1] (`docs/ISMC.md`), with λ tuned by the \
         PSO beside the paper's five gains; it is compared with ISMC-RRCF's tuned gains under \
         each fixed Δ, in Fig. 11's setting and at the design point.\n\n\
         | setting | switching | gains | ISE | chattering [V/s] |\n|---|---|---|---|---|\n",
    );
    for case in &data.layer_cases {
        let fixed = crate::figures::data::NamedGains::new(
            &crate::figures::data::ISMC_GAINS,
            &case.fixed_gains,
        )
        .describe(4);
        for (d, e) in &case.fixed {
            let _ = writeln!(
                out,
                "| {} | sat, Δ = {d} | {fixed} | {} | {} |",
                case.setting,
                significant(e.cost(), 7),
                significant(e.chattering, 5)
            );
        }
        let _ = writeln!(
            out,
            "| {} | adaptive Δ | {} | {} | {} |",
            case.setting,
            case.adaptive_gains
                .iter()
                .zip(["k", "ξ", "μ", "c", "δ", "λ"])
                .map(|(v, name)| format!("{name} = {}", n(*v)))
                .collect::<Vec<_>>()
                .join(", "),
            significant(case.adaptive.cost(), 7),
            significant(case.adaptive.chattering, 5)
        );
    }
    out.push('\n');

    let _ = write!(
        out,
        "## The ISE–chattering front\n\n\
         ![Pareto front]({images}realistic_pareto.png)\n\n\
         The paper's outlook (Section 6) asks for a PSO whose fitness takes \"certain \
         constraints of control objectives\". Here ISMC-RRCF is tuned at the design point with \
         the same budget under `chattering <= ε` (`scenarios tune --constraint \
         chattering<=ε`, Deb's feasibility rules in `pso`), one tuning per ε: the ε-constraint \
         method. Data: `realistic_pareto.csv`.\n\n\
         | ε [V/s] | feasible | gains | ISE / floor | chattering [V/s] |\n|---|---|---|---|---|\n"
    );
    for p in &data.pareto {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} |",
            p.bound,
            if p.feasible() { "yes" } else { "no" },
            crate::figures::data::NamedGains::new(&crate::figures::data::ISMC_GAINS, &p.gains)
                .describe(4),
            n(p.eval.ise / floor),
            n(p.eval.chattering)
        );
    }
    let _ = writeln!(
        out,
        "| unconstrained | yes | {} | {} | {} |\n| the paper's gains | — | {} | {} | {} |\n",
        data.tunings
            .iter()
            .find(|t| t.controller == ControllerKind::IsmcRrcf.name())
            .map_or_else(String::new, |t| t.gains.describe(4)),
        n(data.pareto_marks.0.ise / floor),
        n(data.pareto_marks.0.chattering),
        crate::figures::data::NamedGains::new(&crate::figures::data::ISMC_GAINS, &data.paper_gains)
            .describe(4),
        n(data.pareto_marks.1.ise / floor),
        n(data.pareto_marks.1.chattering),
    );
    mopso_section(&mut out, data);

    let (u_axis, sigma_axis) = &data.axes;
    let _ = write!(
        out,
        "## The sweep: U_max ∈ {u_axis:?} V × σ ∈ {sigma_axis:?} 1/m\n\n\
         ![ISE / floor against U_max]({images}realistic_umax.png)\n\n\
         ![ISE and chattering against σ]({images}realistic_sigma.png)\n\n\
         **Design of the sweep.** The three controllers are PSO-tuned (the full budget above) at \
         every point of the two slices through the design point (U_max swept at σ = {}, σ swept \
         at U_max = {} V): those are what the pictures show, {} tunings in all. At every point \
         of the grid the design point's gains are also run (dashed), which shows what a tuning \
         loses away from the conditions it was made for. Tuning the {} off-slice points too \
         would cost {} more tunings of the same budget and feed no picture. Data: \
         `realistic_sweep.csv`.\n\n\
         | U_max [V] | σ [1/m] | floor | pid tuned | pi-rrcf tuned | ismc-rrcf tuned | pid design | \
         pi-rrcf design | ismc-rrcf design |\n|---|---|---|---|---|---|---|---|---|\n",
        data.design.sigma,
        data.design.u_max,
        data.sweep.iter().filter(|r| r.tuned.is_some()).count(),
        u_axis.len() * sigma_axis.len()
            - data
                .sweep
                .iter()
                .filter(|r| r.tuned.is_some() && r.kind == ControllerKind::IsmcRrcf)
                .count(),
        (u_axis.len() * sigma_axis.len()) * KINDS.len()
            - data.sweep.iter().filter(|r| r.tuned.is_some()).count(),
    );
    for &u in u_axis {
        for &s in sigma_axis {
            let rows: Vec<&SweepRow> = data
                .sweep
                .iter()
                .filter(|r| r.point.u_max == u && r.point.sigma == s)
                .collect();
            let Some(first) = rows.first() else { continue };
            let ratio = |e: &Eval| {
                if e.completed {
                    n(e.ise / first.floor)
                } else {
                    "diverged".into()
                }
            };
            let tuned: Vec<String> = rows
                .iter()
                .map(|r| {
                    r.tuned
                        .as_ref()
                        .map_or_else(|| "—".into(), |(_, e)| ratio(e))
                })
                .collect();
            let design: Vec<String> = rows.iter().map(|r| ratio(&r.design)).collect();
            let _ = writeln!(
                out,
                "| {u} | {s} | {} | {} | {} |",
                significant(first.floor, 6),
                tuned.join(" | "),
                design.join(" | ")
            );
        }
    }
    out.push_str(
        "\nCells: ISE / floor at that point (noise seed 1); \"tuned\": gains tuned there, \
         \"design\": the design point's gains.\n",
    );
    out
}

/// max |u| of a recorded run \[V\].
fn peak(run: &Run) -> f64 {
    run.samples.iter().map(|s| s.u.abs()).fold(0.0, f64::max)
}

/// The front from one multi-objective run against the ε-constraint front's tunings.
fn mopso_section(out: &mut String, data: &Realistic) {
    use crate::study::front::{REFERENCE, hypervolume};
    let floor = data.floor.ise;
    let scaled = |e: &Eval| [e.ise / floor, e.chattering];
    let epsilon: Vec<[f64; 2]> = data
        .pareto
        .iter()
        .filter(|p| p.feasible())
        .map(|p| scaled(&p.eval))
        .collect();
    let mopso: Vec<[f64; 2]> = data
        .mopso
        .points
        .iter()
        .filter(|(_, e)| e.completed)
        .map(|(_, e)| scaled(e))
        .collect();
    let epsilon_evaluations: usize = data.pareto.iter().map(|p| p.evaluations).sum();
    let _ = write!(
        out,
        "**The same front from one run.** `pso::Mopso` (MOPSO-CD, Raquel & Naval 2005, with \
         an archive bounded by crowding distance) minimizes ISE and the chattering index \
         together, with one tuning's swarm, generations and seed; the picture shows its \
         archive as open circles. Hypervolume in (ISE / floor, chattering [V/s]) against the \
         reference point ({}, {} V/s), larger is better (points beyond the reference count \
         nothing), each front's points run at the design point (noise seed 1):\n\n\
         | method | runs | evaluations | points | hypervolume |\n|---|---|---|---|---|\n\
         | ε-constraint tunings | {} | {} | {} | {} |\n\
         | one MOPSO-CD run | 1 | {} | {} | {} |\n\n",
        REFERENCE[0],
        REFERENCE[1],
        data.pareto.len(),
        epsilon_evaluations,
        epsilon.len(),
        n(hypervolume(&epsilon)),
        data.mopso.evaluations,
        mopso.len(),
        n(hypervolume(&mopso)),
    );
}
