//! The Python side: runs `xtask/swarm/reference.py` (scipy's differential evolution on pymoo's
//! definitions) in the project's environment and reads its JSON; every best point it reports
//! is evaluated again with the Rust definitions, so a disagreement between the two
//! implementations shows in the notes.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use serde::Deserialize;

use super::{Column, Problem, Run, python};
use crate::Error;

/// What the script prints.
#[derive(Debug, Clone, Deserialize)]
struct Output {
    /// The script's settings (population, maxiter, tol, polish, …).
    settings: serde_json::Map<String, serde_json::Value>,
    /// One entry per problem and seed.
    runs: Vec<ScriptRun>,
}

/// One run as the script reports it.
#[derive(Debug, Clone, Deserialize)]
struct ScriptRun {
    /// The problem's name.
    problem: String,
    /// The seed.
    seed: u64,
    /// The best cost (`null` when not finite).
    f: Option<f64>,
    /// Feasible by the script's own definitions and the CEC 2006 rule.
    feasible: bool,
    /// The largest excess of a constraint by the script's definitions (`null` when NaN).
    violation: Option<f64>,
    /// Objective evaluations, polish included.
    nfev: u64,
    /// The best point.
    x: Vec<f64>,
    /// What scipy's polish did: "improved", "kept" or "failed" (it raised; the DE result
    /// stands).
    polish: String,
    /// CPU seconds of the run.
    cpu_seconds: f64,
}

/// The reference runs, ready for the table.
#[derive(Debug, Clone)]
pub(crate) struct Reference {
    /// The DE column group.
    pub(crate) column: Column,
    /// `name version` of Python, numpy, scipy and pymoo.
    pub(crate) versions: Vec<(String, String)>,
    /// The script's settings, as `key = value`.
    pub(crate) settings: Vec<String>,
    /// Wall time of the script, seconds.
    pub(crate) wall_seconds: f64,
    /// CPU seconds summed over the runs.
    pub(crate) cpu_seconds: f64,
    /// Runs whose best point the Rust definitions judge differently (cost or feasibility
    /// beyond rounding).
    pub(crate) disagreements: Vec<String>,
    /// Per problem whose verdicts differ by rounding only (the same cost, a violation of at
    /// most [`ROUNDING`] on either side): its name, the runs and the largest violation.
    pub(crate) rounding: Vec<(String, usize, f64)>,
    /// Per problem with a failed polish: its name and the runs whose polish raised.
    pub(crate) failed_polish: Vec<(String, usize)>,
}

/// Runs the reference on `problems` and `seeds` with `workers` processes.
///
/// # Errors
/// The environment cannot be made ([`python::python`]), the script fails (its last line on
/// stderr) or prints something other than the expected JSON.
pub(crate) fn run(
    root: &Path,
    problems: &[Problem],
    seeds: &[u64],
    workers: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Reference, Error> {
    progress("python: checking target/swarm-venv (numpy, scipy, pymoo)");
    let interpreter = python::python(root)?;
    let versions = python::versions(&interpreter)?;
    let names: Vec<&str> = problems.iter().map(|p| p.name).collect();
    let count = seeds.len();
    progress(&format!(
        "scipy differential evolution: {} problems × {count} seeds on {workers} processes",
        names.len()
    ));
    let script = root.join("xtask").join("swarm").join("reference.py");
    let start = Instant::now();
    let output = Command::new(&interpreter)
        .arg(&script)
        .args(["--seeds", &count.to_string()])
        .args(["--workers", &workers.max(1).to_string()])
        .args(["--problems", &names.join(",")])
        .output()
        .map_err(|e| Error::run(format!("{}", interpreter.display()), e))?;
    let wall_seconds = start.elapsed().as_secs_f64();
    python::check("xtask/swarm/reference.py", &output)?;
    let parsed: Output = serde_json::from_slice(&output.stdout)
        .map_err(|e| Error::run("reading the output of xtask/swarm/reference.py", e))?;
    progress(&format!("python runs took {wall_seconds:.1} s"));
    let mut runs = vec![vec![None; count]; problems.len()];
    let mut disagreements = Vec::new();
    let mut cpu_seconds = 0.0;
    let mut failed_polish: Vec<(String, usize)> = Vec::new();
    let mut rounding: Vec<(String, usize, f64)> = Vec::new();
    for r in &parsed.runs {
        let p = names.iter().position(|&n| n == r.problem);
        let s = seeds.iter().position(|&s| s == r.seed);
        let (Some(p), Some(s)) = (p, s) else {
            return Err(Error::run(
                "xtask/swarm/reference.py",
                format!("unexpected run {} seed {}", r.problem, r.seed),
            ));
        };
        cpu_seconds += r.cpu_seconds;
        if r.polish == "failed" {
            match failed_polish.iter_mut().find(|(n, _)| *n == r.problem) {
                Some((_, k)) => *k += 1,
                None => failed_polish.push((r.problem.clone(), 1)),
            }
        }
        let f = r.f.unwrap_or(f64::NAN);
        match judge(&problems[p], r, f) {
            Judgement::Same => {}
            Judgement::Rounding(v) => match rounding.iter_mut().find(|(n, _, _)| *n == r.problem) {
                Some((_, k, worst)) => {
                    *k += 1;
                    *worst = worst.max(v);
                }
                None => rounding.push((r.problem.clone(), 1, v)),
            },
            Judgement::Different(note) => disagreements.push(note),
        }
        runs[p][s] = Some(Run {
            f,
            feasible: r.feasible,
            evaluations: r.nfev,
        });
    }
    let runs = runs
        .into_iter()
        .zip(problems)
        .map(|(by_seed, problem)| {
            by_seed
                .into_iter()
                .collect::<Option<Vec<Run>>>()
                .ok_or_else(|| {
                    Error::run(
                        "xtask/swarm/reference.py",
                        format!("runs of {} missing", problem.name),
                    )
                })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(Reference {
        column: Column {
            label: "scipy DE".to_owned(),
            runs,
            evaluations: "mean nfev",
        },
        versions,
        settings: parsed
            .settings
            .iter()
            .map(|(key, value)| format!("{key} = {value}"))
            .collect(),
        wall_seconds,
        cpu_seconds,
        disagreements,
        rounding,
        failed_polish,
    })
}

/// A violation this small is rounding: the two implementations evaluate a constraint that is
/// active at the point in another order of operations.
pub(crate) const ROUNDING: f64 = 1e-9;

/// How the Rust definitions judge a point of the script.
#[derive(Debug, Clone, PartialEq)]
enum Judgement {
    /// The same cost (to 1e-9 relative) and the same verdict.
    Same,
    /// The same cost; the verdicts differ, but both violations are at most [`ROUNDING`]. Holds
    /// the larger.
    Rounding(f64),
    /// Anything else, described.
    Different(String),
}

/// The Rust definition of `problem` on the script's best point `run` (cost `f` by the script).
fn judge(problem: &Problem, run: &ScriptRun, f: f64) -> Judgement {
    if run.x.len() != problem.dimension() {
        return Judgement::Different(format!(
            "{} seed {}: the script's point has {} coordinates, not {}",
            problem.name,
            run.seed,
            run.x.len(),
            problem.dimension()
        ));
    }
    let ours = (problem.cost)(&run.x);
    let feasible = problem.is_feasible(&run.x);
    let same_cost = (ours - f).abs() <= 1e-9 * f.abs().max(1.0) || (ours.is_nan() && f.is_nan());
    if same_cost && feasible == run.feasible {
        return Judgement::Same;
    }
    let violation = problem.violation(&run.x);
    let theirs = run.violation.unwrap_or(f64::NAN);
    if same_cost && violation <= ROUNDING && theirs <= ROUNDING {
        return Judgement::Rounding(violation.max(theirs));
    }
    Judgement::Different(format!(
        "{} seed {}: the script's best has f = {f} ({}, violation {theirs:e}), the Rust \
         definition gives {ours} ({}, violation {violation:e})",
        problem.name,
        run.seed,
        verdict(run.feasible),
        verdict(feasible)
    ))
}

/// "feasible" or "infeasible".
fn verdict(feasible: bool) -> &'static str {
    if feasible { "feasible" } else { "infeasible" }
}
