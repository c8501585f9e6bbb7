//! The multi-objective part of `cargo xtask swarm`: the `pso` crate's MOPSO-CD on ZDT1, ZDT2,
//! ZDT3 (30 variables) and DTLZ2 (3 objectives, 12 variables), beside pymoo's MOPSO-CD and
//! NSGA-II at the same number of evaluations, as a markdown table of hypervolumes.
//!
//! The pymoo runs go through `xtask/swarm/fronts.py`, which prints the final non-dominated
//! sets as JSON; every front, ours and pymoo's, is measured by the same [`pso::hypervolume`].

use std::convert::Infallible;
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use pso::{Config, Mopso, MopsoConfig, MultiFitness, Parallelism};
use rayon::prelude::*;

use crate::Error;

/// Particles of every run (ours and pymoo's population).
const SWARM: usize = 100;
/// Archive capacity (ours and pymoo's MOPSO-CD).
const ARCHIVE: usize = 100;
/// Generations of our runs: `SWARM · (GENERATIONS + 1)` evaluations, the budget of all.
const GENERATIONS: usize = 250;
/// Our velocity bounds, a fraction of each range (pymoo's MOPSO-CD default is also 0.5).
const VELOCITY_FRACTION: f64 = 0.5;

/// The benchmark problems, all minimized over `[0, 1]^n` as pymoo defines them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Front {
    /// ZDT1 (Zitzler, Deb and Thiele 2000): convex front `f2 = 1 − √f1`.
    Zdt1,
    /// ZDT2: concave front `f2 = 1 − f1²`.
    Zdt2,
    /// ZDT3: disconnected front `f2 = 1 − √f1 − f1·sin(10π f1)`.
    Zdt3,
    /// DTLZ2 (Deb, Thiele, Laumanns and Zitzler 2002) in 3 objectives: the unit sphere's
    /// positive octant.
    Dtlz2,
}

impl Front {
    /// All four, in table order.
    pub(crate) const ALL: [Front; 4] = [Front::Zdt1, Front::Zdt2, Front::Zdt3, Front::Dtlz2];

    /// pymoo's name of the problem.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Front::Zdt1 => "zdt1",
            Front::Zdt2 => "zdt2",
            Front::Zdt3 => "zdt3",
            Front::Dtlz2 => "dtlz2",
        }
    }

    /// Number of variables.
    pub(crate) fn variables(self) -> usize {
        match self {
            Front::Dtlz2 => 12,
            _ => 30,
        }
    }

    /// The true front's hypervolume against [`Front::reference`], where it has a closed form:
    /// the area above the front `f2 = h(f1)` in the unit square, `∫₀¹ (1 − h)`, is
    /// `∫ √x = 2/3` for ZDT1 and `∫ x² = 1/3` for ZDT2; DTLZ2's is the unit cube less the
    /// sphere's octant, `1 − π/6`. ZDT3's front is five curved pieces (`None`: it is measured
    /// on pymoo's sample of it).
    pub(crate) fn exact_hypervolume(self) -> Option<f64> {
        match self {
            Front::Zdt1 => Some(2.0 / 3.0),
            Front::Zdt2 => Some(1.0 / 3.0),
            Front::Zdt3 => None,
            Front::Dtlz2 => Some(1.0 - PI / 6.0),
        }
    }

    /// The hypervolume's reference point: 1 in every objective.
    pub(crate) fn reference(self) -> Vec<f64> {
        vec![1.0; self.objective_count()]
    }
}

impl MultiFitness for Front {
    type Error = Infallible;

    fn objective_count(&self) -> usize {
        match self {
            Front::Dtlz2 => 3,
            _ => 2,
        }
    }

    fn evaluate(&self, x: &[f64], f: &mut [f64]) -> Result<(), Infallible> {
        let rest = x.get(1..).unwrap_or_default();
        match self {
            Front::Zdt1 | Front::Zdt2 | Front::Zdt3 => {
                let f1 = x.first().copied().unwrap_or(0.0);
                let g = 1.0 + 9.0 * rest.iter().sum::<f64>() / rest.len().max(1) as f64;
                let ratio = f1 / g;
                let h = match self {
                    Front::Zdt1 => 1.0 - ratio.sqrt(),
                    Front::Zdt2 => 1.0 - ratio * ratio,
                    _ => 1.0 - ratio.sqrt() - ratio * (10.0 * PI * f1).sin(),
                };
                if let [a, b] = f {
                    (*a, *b) = (f1, g * h);
                }
            }
            Front::Dtlz2 => {
                let (angles, tail) = x.split_at(2.min(x.len()));
                let g: f64 = tail.iter().map(|v| (v - 0.5) * (v - 0.5)).sum();
                let (a, b) = match angles {
                    [a, b] => (a * FRAC_PI_2, b * FRAC_PI_2),
                    _ => (0.0, 0.0),
                };
                if let [f1, f2, f3] = f {
                    *f1 = (1.0 + g) * a.cos() * b.cos();
                    *f2 = (1.0 + g) * a.cos() * b.sin();
                    *f3 = (1.0 + g) * a.sin();
                }
            }
        }
        Ok(())
    }
}

/// The configuration of one of our runs.
fn mopso(front: Front, seed: u64) -> Result<Mopso, Error> {
    let config = Config::builder(vec![(0.0, 1.0); front.variables()])
        .swarm_size(SWARM)
        .max_generations(GENERATIONS)
        .velocity_fraction(VELOCITY_FRACTION)
        .seed(seed)
        .parallelism(Parallelism::Serial)
        .build()
        .and_then(|config| MopsoConfig::new(config, ARCHIVE))
        .map_err(|e| Error::run("the MOPSO configuration", e))?;
    Ok(Mopso::new(config))
}

/// Our run of `front` with `seed`: its hypervolume and evaluations.
fn ours(front: Front, seed: u64) -> Result<(f64, usize), Error> {
    let what = || format!("MOPSO-CD on {} (seed {seed})", front.name());
    let result = mopso(front, seed)?
        .run(&front, &mut ())
        .map_err(|e| Error::run(what(), e))?;
    let hv = result
        .hypervolume(&front.reference())
        .map_err(|e| Error::run(what(), e))?;
    Ok((hv, result.evaluations))
}

/// Hypervolumes of one algorithm on one problem, one per seed, with the evaluations used.
#[derive(Debug, Clone, Default)]
struct Runs {
    hypervolumes: Vec<f64>,
    evaluations: Vec<usize>,
}

impl Runs {
    /// `median / best / worst`, or why there is none.
    fn summary(&self) -> String {
        let mut sorted = self.hypervolumes.clone();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let (Some(worst), Some(best)) = (sorted.first(), sorted.last()) else {
            return "—".to_owned();
        };
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        format!("{median:.4} / {best:.4} / {worst:.4}")
    }

    /// The evaluation count, or its range if the runs differ.
    fn evaluations(&self) -> String {
        let low = self.evaluations.iter().min();
        let high = self.evaluations.iter().max();
        match (low, high) {
            (Some(low), Some(high)) if low == high => low.to_string(),
            (Some(low), Some(high)) => format!("{low}–{high}"),
            _ => "—".to_owned(),
        }
    }
}

/// The pymoo side of one problem, measured.
#[derive(Debug, Clone, Default)]
struct Theirs {
    nsga2: Runs,
    mopso_cd: Runs,
    front: f64,
}

/// A front of the JSON (`[[f1, f2, …], …]`) as points.
fn points(value: &serde_json::Value) -> Vec<Vec<f64>> {
    value
        .as_array()
        .map(|rows| {
            rows.iter()
                .map(|row| {
                    row.as_array()
                        .map(|r| r.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
                        .unwrap_or_default()
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The hypervolumes of the runs of one algorithm in the JSON.
fn measure(runs: &serde_json::Value, reference: &[f64], what: &str) -> Result<Runs, Error> {
    let mut out = Runs::default();
    for run in runs.as_array().into_iter().flatten() {
        let hv = pso::hypervolume(&points(&run["F"]), reference)
            .map_err(|e| Error::run(format!("the hypervolume of {what}"), e))?;
        out.hypervolumes.push(hv);
        let evaluations = run["evaluations"].as_u64().unwrap_or(0);
        out.evaluations
            .push(usize::try_from(evaluations).unwrap_or(usize::MAX));
    }
    Ok(out)
}

/// Starts `fronts.py` under `python` for `seeds` (it runs while our runs do).
fn spawn_pymoo(python: &Path, seeds: &[u64]) -> Result<std::process::Child, Error> {
    let evaluations = SWARM * (GENERATIONS + 1);
    let problems: Vec<serde_json::Value> = Front::ALL
        .iter()
        .map(|front| {
            serde_json::json!({
                "name": front.name(),
                "n_var": front.variables(),
                "n_obj": front.objective_count(),
                "evaluations": evaluations,
            })
        })
        .collect();
    let spec = serde_json::json!({
        "pop_size": SWARM,
        "archive_size": ARCHIVE,
        "seeds": seeds,
        "problems": problems,
    });
    let script = crate::project_root()
        .join("xtask")
        .join("swarm")
        .join("fronts.py");
    Command::new(python)
        .arg(&script)
        .arg(spec.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| Error::run(format!("`{} {}`", python.display(), script.display()), e))
}

/// pymoo's side of the table, measured.
#[derive(Debug, Clone)]
struct Pymoo {
    /// Per problem, in [`Front::ALL`]'s order.
    problems: Vec<Theirs>,
    /// Whether pymoo has MOPSO-CD, or why not.
    mopso_cd: Result<(), String>,
    version: String,
    seconds: f64,
}

/// Waits for `fronts.py` and measures its fronts.
fn collect_pymoo(child: std::process::Child) -> Result<Pymoo, Error> {
    let what = "pymoo's runs (xtask/swarm/fronts.py)";
    let output = child.wait_with_output().map_err(|e| Error::run(what, e))?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(5).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(Error::run(
            what,
            format!("{}: {}", output.status, tail.join(" | ")),
        ));
    }
    let json: serde_json::Value =
        serde_json::from_slice(&output.stdout).map_err(|e| Error::run(what, e))?;
    let mopso_cd = match &json["mopso_cd"] {
        serde_json::Value::Bool(true) => Ok(()),
        other => Err(other.as_str().unwrap_or("not available").to_owned()),
    };
    let mut problems = Vec::new();
    for front in Front::ALL {
        let entry = &json["problems"][front.name()];
        let reference = front.reference();
        let name = front.name();
        problems.push(Theirs {
            nsga2: measure(&entry["nsga2"], &reference, &format!("NSGA-II on {name}"))?,
            mopso_cd: measure(
                &entry["mopso_cd"],
                &reference,
                &format!("pymoo's MOPSO-CD on {name}"),
            )?,
            front: match front.exact_hypervolume() {
                Some(exact) => exact,
                None => pso::hypervolume(&points(&entry["front"]), &reference)
                    .map_err(|e| Error::run(format!("the true front of {name}"), e))?,
            },
        });
    }
    Ok(Pymoo {
        problems,
        mopso_cd,
        version: json["pymoo"].as_str().unwrap_or("?").to_owned(),
        seconds: json["seconds"].as_f64().unwrap_or(f64::NAN),
    })
}

/// The paragraph above the table.
fn setting(seeds: &[u64], pymoo: Option<&Pymoo>) -> String {
    let seed_list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let theirs = match pymoo {
        Some(pymoo) => format!(
            "pymoo {} at its defaults otherwise: MOPSO-CD (`pymoo.algorithms.moo.mopso_cd`, \
             w = 0.6, c1 = c2 = 2, v_max = 0.5 of each range, archive {ARCHIVE}; no mutation) \
             and NSGA-II (SBX and polynomial mutation).",
            pymoo.version
        ),
        None => "pymoo was not run (no Python interpreter given).".to_owned(),
    };
    format!(
        "Hypervolume (exact, `pso::hypervolume`, larger is better) of the final non-dominated \
         set against the reference point (1, 1) or (1, 1, 1): median / best / worst over {} \
         seeds ({}). Every algorithm has a population of {SWARM} and the same budget of \
         evaluations. This crate's `pso::Mopso` (MOPSO-CD, Raquel and Naval 2005): archive \
         {ARCHIVE}, G_max = {GENERATIONS}, C1 = C2 = 1.4, inertia 0.9 → 0.4 (Eq. 13), \
         v_max = {VELOCITY_FRACTION} of each range, clamp at the bounds, mutation rate 0.5. \
         {theirs} The last column is the true front's hypervolume: exact for ZDT1 (2/3), ZDT2 \
         (1/3) and DTLZ2 (1 − π/6), measured on pymoo's sample of 2000 points for ZDT3; a \
         front of 100 points stays somewhat below it. A hypervolume of 0 means that no point \
         of the final set lies strictly inside the reference box (on ZDT2, a set collapsed onto \
         the front's end (0, 1)).\n",
        seeds.len(),
        seed_list.join(", "),
    )
}

/// Runs our MOPSO-CD on ZDT1, ZDT2, ZDT3 (30 variables) and DTLZ2 (3 objectives, 12
/// variables) with each of `seeds`, and, given an interpreter `python` (with numpy and pymoo),
/// pymoo's MOPSO-CD and NSGA-II through `xtask/swarm/fronts.py` with the same seeds and
/// number of evaluations, at the same time; returns a markdown section: a `###` heading, the
/// setting, the table of hypervolumes (median / best / worst over the seeds, reference points
/// (1, 1) and (1, 1, 1)) and the wall times. Without `python` the pymoo columns say "not run".
///
/// Our runs go to the current rayon pool, one run per task (each run serial and bit-identical
/// anywhere).
///
/// # Errors
/// If `python` cannot run the script, the script fails or prints something else than its
/// JSON, or a run or a hypervolume fails.
pub(crate) fn section(python: Option<&Path>, seeds: &[u64]) -> Result<String, Error> {
    let start = Instant::now();
    let child = python
        .map(|python| spawn_pymoo(python, seeds))
        .transpose()?;
    let jobs: Vec<(Front, u64)> = Front::ALL
        .iter()
        .flat_map(|&front| seeds.iter().map(move |&seed| (front, seed)))
        .collect();
    let results: Vec<(f64, usize)> = jobs
        .par_iter()
        .map(|&(front, seed)| ours(front, seed))
        .collect::<Result<_, _>>()?;
    let ours_seconds = start.elapsed().as_secs_f64();
    let pymoo = child.map(collect_pymoo).transpose()?;
    let total_seconds = start.elapsed().as_secs_f64();

    let mut out = String::new();
    let _ = writeln!(out, "### Multi-objective fronts: MOPSO-CD beside pymoo\n");
    let _ = writeln!(out, "{}", setting(seeds, pymoo.as_ref()));
    if let Some(Pymoo {
        mopso_cd: Err(why), ..
    }) = &pymoo
    {
        let _ = writeln!(out, "pymoo's MOPSO-CD is missing: {why}.\n");
    }
    let _ = writeln!(
        out,
        "| problem | variables | evaluations | pso MOPSO-CD | pymoo MOPSO-CD | pymoo NSGA-II | true front |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|---:|");
    for (i, front) in Front::ALL.iter().enumerate() {
        let mine = results
            .get(i * seeds.len()..(i + 1) * seeds.len())
            .unwrap_or_default();
        let mine = Runs {
            hypervolumes: mine.iter().map(|r| r.0).collect(),
            evaluations: mine.iter().map(|r| r.1).collect(),
        };
        let mut evaluations = mine.evaluations();
        let theirs = pymoo.as_ref().and_then(|p| p.problems.get(i));
        if let Some(theirs) = theirs {
            for (name, runs) in [
                ("pymoo MOPSO-CD", &theirs.mopso_cd),
                ("NSGA-II", &theirs.nsga2),
            ] {
                if !runs.evaluations.is_empty() && runs.evaluations() != evaluations {
                    let _ = write!(evaluations, " ({name}: {})", runs.evaluations());
                }
            }
        }
        let (pymoo_mopso, nsga2) = match (&pymoo, theirs) {
            (Some(p), Some(theirs)) => (
                match p.mopso_cd {
                    Ok(()) => theirs.mopso_cd.summary(),
                    Err(_) => "not in this pymoo".to_owned(),
                },
                theirs.nsga2.summary(),
            ),
            _ => ("not run".to_owned(), "not run".to_owned()),
        };
        let true_front = theirs
            .map(|t| t.front)
            .or(front.exact_hypervolume())
            .map_or_else(|| "—".to_owned(), |hv| format!("{hv:.4}"));
        let _ = writeln!(
            out,
            "| {} | {} | {evaluations} | {} | {pymoo_mopso} | {nsga2} | {true_front} |",
            front.name().to_uppercase(),
            front.variables(),
            mine.summary(),
        );
    }
    let theirs = pymoo.as_ref().map_or_else(String::new, |p| {
        format!(", pymoo's (one process, beside them) {:.1} s", p.seconds)
    });
    let _ = writeln!(
        out,
        "\nWall time: {total_seconds:.1} s in all; this crate's {} runs {ours_seconds:.1} s on \
         {} rayon threads{theirs}.",
        jobs.len(),
        rayon::current_num_threads(),
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_match_their_fronts() {
        let mut f = [0.0; 2];
        // On the front (x_2.. = 0, g = 1).
        let mut x = vec![0.0; 30];
        x[0] = 0.25;
        Front::Zdt1.evaluate(&x, &mut f).unwrap();
        assert_eq!(f, [0.25, 0.5]);
        Front::Zdt2.evaluate(&x, &mut f).unwrap();
        assert_eq!(f, [0.25, 1.0 - 0.0625]);
        Front::Zdt3.evaluate(&x, &mut f).unwrap();
        assert!((f[1] - (0.5 - 0.25 * (2.5 * PI).sin())).abs() < 1e-15);
        // DTLZ2 on the sphere for x_3.. = 0.5.
        let mut x = vec![0.5; 12];
        x[0] = 0.3;
        x[1] = 0.7;
        let mut f = [0.0; 3];
        Front::Dtlz2.evaluate(&x, &mut f).unwrap();
        let norm: f64 = f.iter().map(|v| v * v).sum();
        assert!((norm - 1.0).abs() < 1e-12);
    }

    #[test]
    fn summaries() {
        let runs = Runs {
            hypervolumes: vec![0.5, 0.7, 0.6, 0.2],
            evaluations: vec![10, 10, 10, 10],
        };
        assert_eq!(runs.summary(), "0.5500 / 0.7000 / 0.2000");
        assert_eq!(runs.evaluations(), "10");
        assert_eq!(Runs::default().summary(), "—");
    }
}
