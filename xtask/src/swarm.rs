//! `cargo xtask swarm`: the `pso` crate on constrained problems with known optima — CEC 2006
//! g01–g24 (`cec2006`), the welded beam and the pressure vessel (`engineering`) — against
//! scipy's differential evolution with the same budget, written as markdown tables into
//! `crates/pso/README.md` (between `<!-- swarm:constrained:start -->` and
//! `<!-- swarm:constrained:end -->`) and `docs/SWARM.md`.
//!
//! Budget of every run: 30 candidates per generation and 1000 generations. `pso` runs
//! generation 0 plus `max_generations(999)` more, 30 × 1000 = 30 000 evaluations; scipy runs a
//! population of exactly 30 (a seeded `init=` array) for `maxiter=999` iterations plus its
//! polish (`xtask/swarm/reference.py`, in the environment of [`python::python`]). Seeds 1..=10.
//!
//! Each `pso` setting is a [`Setting`] in [`PSO_SETTINGS`]: a label and a function from a
//! problem and a seed to a [`pso::Config`]; each gives one group of columns.

mod cec2006;
mod engineering;
mod fronts;
mod problem;
pub(crate) mod python;
mod reference;
mod report;

use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;

use crate::{Error, project_root};
pub(crate) use problem::{AsFitness, Problem};

/// Options of `cargo xtask swarm`.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct SwarmArgs {
    /// Seeds 1..=N of every problem and solver.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub seeds: u64,
    /// A smoke run: four problems (g06, g08, g11, welded beam) and at most 3 seeds; never
    /// rewrites the README or docs/SWARM.md.
    #[arg(long)]
    pub quick: bool,
    /// Skip the Python reference (scipy's differential evolution); the README and
    /// docs/SWARM.md are left alone.
    #[arg(long)]
    pub no_python: bool,
    /// Python worker processes for the reference runs.
    #[arg(long, default_value_t = 2, value_name = "N")]
    pub workers: usize,
}

impl SwarmArgs {
    /// The command line that reproduces this run.
    #[must_use]
    pub fn command(&self) -> String {
        let mut cmd = String::from("cargo xtask swarm");
        if self.seeds != 10 {
            cmd.push_str(&format!(" --seeds {}", self.seeds));
        }
        if self.quick {
            cmd.push_str(" --quick");
        }
        if self.no_python {
            cmd.push_str(" --no-python");
        }
        if self.workers != 2 {
            cmd.push_str(&format!(" --workers {}", self.workers));
        }
        cmd
    }

    /// The seeds of the run.
    fn seed_list(&self) -> Vec<u64> {
        let n = if self.quick {
            self.seeds.min(3)
        } else {
            self.seeds
        };
        (1..=n).collect()
    }
}

/// What `cargo xtask swarm` measured.
#[derive(Debug, Clone)]
pub struct SwarmReport {
    /// The table, one markdown line per entry, as printed.
    pub table: Vec<String>,
    /// Notes under the table (definition checks, runs below `f*`).
    pub notes: Vec<String>,
    /// The files rewritten (the README and docs/SWARM.md), if any.
    pub written: Vec<PathBuf>,
    /// Wall time of the `pso` runs, seconds.
    pub rust_seconds: f64,
    /// Wall time of the Python reference, seconds, when it ran.
    pub python_seconds: Option<f64>,
}

/// The outcome of one run: the best cost, whether the best is feasible by the CEC 2006 rule,
/// and the evaluations spent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Run {
    /// The best cost (NaN when the solver returned none).
    pub(crate) f: f64,
    /// Every `g <= 0` and every `|h| <= 1e-4` at the best.
    pub(crate) feasible: bool,
    /// Objective evaluations.
    pub(crate) evaluations: u64,
}

/// One solver's runs: `runs[p][s]` is problem `p`, seed `s`.
#[derive(Debug, Clone)]
pub(crate) struct Column {
    /// The column group's label in the table.
    pub(crate) label: String,
    /// The runs by problem (in suite order) and seed.
    pub(crate) runs: Vec<Vec<Run>>,
    /// What the evaluation count means, for the table's header.
    pub(crate) evaluations: &'static str,
}

/// A `pso` setting of the benchmark: its label and its configuration for a problem and a seed.
pub(crate) type Setting = (
    &'static str,
    fn(&Problem, u64) -> Result<pso::Config, pso::PsoError>,
);

/// The `pso` settings measured, one column group each, in table order.
pub(crate) const PSO_SETTINGS: &[Setting] = &[
    ("pso defaults", defaults),
    ("pso constrained preset", constrained),
];

/// The budget: candidates per generation.
pub(crate) const SWARM: usize = 30;
/// The budget: generations after generation 0 (`pso`'s `max_generations`, scipy's `maxiter`).
pub(crate) const GENERATIONS: usize = 999;

/// The crate's defaults with the benchmark's budget and the seed.
fn defaults(problem: &Problem, seed: u64) -> Result<pso::Config, pso::PsoError> {
    pso::Config::builder(problem.bounds.iter().copied())
        .swarm_size(SWARM)
        .max_generations(GENERATIONS)
        .seed(seed)
        .build()
}

/// `pso::Config::constrained` (velocities to 30 % of the range, reflection at the bounds,
/// violation scaling, the ε level, the COBYLA polish) with the
/// benchmark's budget and the seed; the polish's evaluations come on top.
fn constrained(problem: &Problem, seed: u64) -> Result<pso::Config, pso::PsoError> {
    pso::Config::constrained(problem.bounds.iter().copied())
        .swarm_size(SWARM)
        .max_generations(GENERATIONS)
        .seed(seed)
        .build()
}

/// Every problem of the benchmark: g01–g24, then the welded beam and the pressure vessel.
pub(crate) fn suite() -> Vec<Problem> {
    cec2006::PROBLEMS
        .into_iter()
        .chain(engineering::PROBLEMS)
        .collect()
}

/// The problems of `--quick`.
fn quick_suite() -> Vec<Problem> {
    suite()
        .into_iter()
        .filter(|p| matches!(p.name, "g06" | "g08" | "g11" | "welded-beam"))
        .collect()
}

/// Runs one `pso` setting on every problem and seed, the runs in parallel.
fn pso_column(
    (label, setting): Setting,
    problems: &[Problem],
    seeds: &[u64],
) -> Result<Column, Error> {
    let runs = problems
        .iter()
        .map(|problem| {
            seeds
                .par_iter()
                .map(|&seed| {
                    let config = setting(problem, seed)
                        .map_err(|e| Error::run(format!("{label} on {}", problem.name), e))?;
                    let result = pso::Pso::new(config)
                        .minimize(&AsFitness(problem))
                        .map_err(|e| Error::run(format!("{label} on {}", problem.name), e))?;
                    Ok(Run {
                        f: result.best_fitness,
                        feasible: problem.is_feasible(&result.best_position),
                        evaluations: result.evaluations as u64,
                    })
                })
                .collect::<Result<Vec<_>, Error>>()
        })
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(Column {
        label: label.to_owned(),
        runs,
        evaluations: "evaluations",
    })
}

/// Runs the benchmark; `progress` receives a line before each step.
///
/// # Errors
/// A `pso` configuration that does not build, a failure of the Python reference (no
/// `python3`, pip, the script) or a file that cannot be written, as one [`Error`].
pub fn run(args: &SwarmArgs, progress: &mut dyn FnMut(&str)) -> Result<SwarmReport, Error> {
    let root = project_root();
    let problems = if args.quick { quick_suite() } else { suite() };
    let seeds = args.seed_list();
    let mut columns = Vec::new();
    let start = Instant::now();
    for &setting in PSO_SETTINGS {
        progress(&format!(
            "{}: {} problems × {} seeds, {SWARM} × {} evaluations each",
            setting.0,
            problems.len(),
            seeds.len(),
            GENERATIONS + 1
        ));
        columns.push(pso_column(setting, &problems, &seeds)?);
    }
    let rust_seconds = start.elapsed().as_secs_f64();
    progress(&format!("pso runs took {rust_seconds:.2} s"));
    let reference = if args.no_python {
        None
    } else {
        let reference = reference::run(&root, &problems, &seeds, args.workers, progress)?;
        columns.push(reference.column.clone());
        Some(reference)
    };
    progress("multiple objectives: ZDT1–3 and DTLZ2 against pymoo's MOPSO-CD and NSGA-II");
    let interpreter = if args.no_python {
        None
    } else {
        Some(python::python(&root)?)
    };
    let fronts = fronts::section(interpreter.as_deref(), &seeds)?;
    let table = report::table(&problems, &columns);
    let notes = report::notes(&problems, &columns, reference.as_ref());
    let mut written = Vec::new();
    if !args.quick && reference.is_some() {
        let page = report::Page {
            command: args.command(),
            problems: &problems,
            seeds: seeds.len(),
            table: &table,
            notes: &notes,
            reference: reference.as_ref(),
            rust_seconds,
            fronts: &fronts,
        };
        written = report::write(&root, &page)?;
    }
    Ok(SwarmReport {
        table,
        notes,
        written,
        rust_seconds,
        python_seconds: reference.map(|r| r.wall_seconds),
    })
}

#[cfg(test)]
mod tests {
    use super::problem::EQUALITY_TOLERANCE;
    use super::*;

    /// Every problem at its best known solution: feasible (equalities within 1e-4 up to the
    /// digits `x*` is given with, inequalities within 1e-6 of their scale) and at `f*` to 1e-6
    /// relative; g20's best known point is infeasible, only its cost is checked.
    #[test]
    fn every_problem_is_feasible_at_its_known_optimum_with_the_known_cost() {
        let problems = suite();
        assert_eq!(problems.len(), 26);
        for p in &problems {
            let x = p.solution;
            assert_eq!(x.len(), p.dimension(), "{}", p.name);
            assert!(
                p.bounds
                    .iter()
                    .zip(x)
                    .all(|(&(lo, hi), &v)| lo <= v && v <= hi),
                "{}: x* outside the bounds",
                p.name
            );
            let f = (p.cost)(x);
            let scale = p.optimum.abs().max(1.0);
            assert!(
                (f - p.optimum).abs() <= 1e-6 * scale,
                "{}: f(x*) = {f}, f* = {}",
                p.name,
                p.optimum
            );
            if !p.feasible_known {
                assert!(!p.is_feasible(x), "{}", p.name);
                continue;
            }
            let values = p.constraint_values(x);
            let (g, h) = values.split_at(p.inequalities);
            for (j, &v) in g.iter().enumerate() {
                assert!(v <= 1e-6 * scale, "{}: g{} = {v}", p.name, j + 1);
            }
            for (k, &v) in h.iter().enumerate() {
                assert!(
                    v.abs() <= EQUALITY_TOLERANCE * (1.0 + 1e-7),
                    "{}: h{} = {v}",
                    p.name,
                    k + 1
                );
            }
        }
    }

    /// The adapter hands the raw values to `pso`, the equalities last and counted as such.
    #[test]
    fn the_adapter_hands_equalities_to_pso_as_equalities() {
        use pso::Fitness;
        let problems = suite();
        let g05 = problems.iter().find(|p| p.name == "g05").unwrap();
        let fitness = AsFitness(g05);
        assert_eq!(fitness.constraint_count(), 5);
        assert_eq!(fitness.equality_count(), 3);
        let x = g05.solution;
        let mut values = vec![0.0; 5];
        fitness.constraints(x, &mut values).unwrap();
        assert_eq!(values, g05.constraint_values(x));
    }

    /// The quick run without Python: every problem gets one run per seed and a table row.
    #[test]
    fn a_quick_run_without_python_fills_the_pso_columns() {
        let args = SwarmArgs {
            seeds: 2,
            quick: true,
            no_python: true,
            workers: 1,
        };
        let report = run(&args, &mut |_| {}).unwrap();
        assert!(report.written.is_empty());
        assert_eq!(report.python_seconds, None);
        // Header, separator, four problems.
        assert_eq!(report.table.len(), 2 + 4);
        assert!(report.table[2].starts_with("| g06 |"));
        assert_eq!(
            args.command(),
            "cargo xtask swarm --seeds 2 --quick --no-python --workers 1"
        );
    }
}
