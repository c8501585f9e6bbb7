//! The tables of `cargo xtask swarm` and the two files they go into: the section of
//! `crates/pso/README.md` between its markers and `docs/SWARM.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::reference::Reference;
use super::{Column, GENERATIONS, Problem, Run, SWARM};
use crate::{Error, output};

/// The marker before the generated part of the README's `## Constraints` section.
pub(crate) const START: &str = "<!-- swarm:constrained:start -->";
/// The marker after it.
pub(crate) const END: &str = "<!-- swarm:constrained:end -->";
/// The markers of the multi-objective table in the README.
const FRONTS_START: &str = "<!-- swarm:fronts:start -->";
/// Its end marker.
const FRONTS_END: &str = "<!-- swarm:fronts:end -->";

/// One solver on one problem, over its seeds.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Summary {
    /// Median, best and worst cost over the feasible runs (`None` without one).
    costs: Option<[f64; 3]>,
    /// Runs whose best is feasible.
    feasible: usize,
    /// All runs.
    runs: usize,
    /// Mean evaluations per run.
    evaluations: f64,
}

impl Summary {
    /// The summary of `runs`.
    fn of(runs: &[Run]) -> Self {
        let mut costs: Vec<f64> = runs
            .iter()
            .filter(|r| r.feasible && r.f.is_finite())
            .map(|r| r.f)
            .collect();
        costs.sort_by(f64::total_cmp);
        let n = costs.len();
        let median = match n {
            0 => None,
            n if n % 2 == 1 => Some(costs[n / 2]),
            n => Some(0.5 * (costs[n / 2 - 1] + costs[n / 2])),
        };
        let evaluations = if runs.is_empty() {
            0.0
        } else {
            runs.iter().map(|r| r.evaluations as f64).sum::<f64>() / runs.len() as f64
        };
        Self {
            costs: median
                .zip(costs.first().zip(costs.last()))
                .map(|(m, (&best, &worst))| [m, best, worst]),
            feasible: n,
            runs: runs.len(),
            evaluations,
        }
    }
}

/// `v` with 10 significant digits, trailing zeros dropped.
fn value(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_owned();
    }
    let magnitude = v.abs().log10().floor() as i32;
    let decimals = (9 - magnitude).clamp(0, 15) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// The cells of one column group for one problem.
fn cells(problem: &Problem, summary: &Summary) -> [String; 6] {
    let dash = || "—".to_owned();
    let (median, best, worst, within) = match summary.costs {
        Some([m, b, w]) => (
            value(m),
            value(b),
            value(w),
            if problem.within(m) { "yes" } else { "no" }.to_owned(),
        ),
        None => (dash(), dash(), dash(), dash()),
    };
    [
        median,
        best,
        worst,
        format!("{}/{}", summary.feasible, summary.runs),
        within,
        format!("{:.0}", summary.evaluations),
    ]
}

/// The problem's name in the table, with † when no feasible solution is known.
fn name(problem: &Problem) -> String {
    if problem.feasible_known {
        problem.name.to_owned()
    } else {
        format!("{} †", problem.name)
    }
}

/// The markdown table: one row per problem, one group of six columns per solver.
pub(crate) fn table(problems: &[Problem], columns: &[Column]) -> Vec<String> {
    let mut header = String::from("| problem | f* |");
    let mut rule = String::from("|---|---:|");
    for column in columns {
        let _ = write!(
            header,
            " {}: median | best | worst | feasible | within 1e-6 | {} |",
            column.label, column.evaluations
        );
        rule.push_str("---:|---:|---:|---:|:---:|---:|");
    }
    let mut lines = vec![header, rule];
    for (p, problem) in problems.iter().enumerate() {
        let mut row = format!("| {} | {} |", name(problem), problem.optimum);
        for column in columns {
            let summary = Summary::of(column.runs.get(p).map_or(&[][..], Vec::as_slice));
            for cell in cells(problem, &summary) {
                let _ = write!(row, " {cell} |");
            }
        }
        lines.push(row);
    }
    lines
}

/// The notes under the table: per solver, how many problems it solved; runs whose best is
/// below `f*` by more than the tolerance; the reference's disagreements with the Rust
/// definitions.
pub(crate) fn notes(
    problems: &[Problem],
    columns: &[Column],
    reference: Option<&Reference>,
) -> Vec<String> {
    let mut notes = Vec::new();
    for column in columns {
        let summaries: Vec<Summary> = column.runs.iter().map(|r| Summary::of(r)).collect();
        let within = problems
            .iter()
            .zip(&summaries)
            .filter(|(p, s)| s.costs.is_some_and(|[m, _, _]| p.within(m)))
            .count();
        let all_feasible = summaries
            .iter()
            .filter(|s| s.runs > 0 && s.feasible == s.runs)
            .count();
        notes.push(format!(
            "{}: median within 1e-6 of f* on {within} of {} problems; every run feasible on \
             {all_feasible}.",
            column.label,
            problems.len()
        ));
        for (problem, summary) in problems.iter().zip(&summaries) {
            if let Some([_, best, _]) = summary.costs
                && best < problem.optimum
                && !problem.within(best)
            {
                notes.push(format!(
                    "{}: the best feasible run on {} reaches {}, below f* = {} (the 1e-4 \
                     tolerance on its equalities lets it).",
                    column.label,
                    problem.name,
                    value(best),
                    problem.optimum
                ));
            }
        }
    }
    if problems.iter().any(|p| !p.feasible_known) {
        notes.push(
            "†: no feasible solution of g20 is known; its f* is the cost of the best known \
             point, which violates the constraints."
                .to_owned(),
        );
    }
    if let Some(reference) = reference {
        if reference.disagreements.is_empty() {
            notes.push(format!(
                "Every best point of scipy's runs, evaluated again with the Rust definitions, \
                 has the same cost (to 1e-9 relative) and{} the same feasibility.",
                if reference.rounding.is_empty() {
                    ""
                } else {
                    ", up to the rounding below,"
                }
            ));
        }
        for (name, runs, worst) in &reference.rounding {
            notes.push(format!(
                "{name}: in {runs} runs scipy's best sits on an active constraint, which one \
                 side evaluates to at most {worst:.1e} above 0 and the other to at most 0 \
                 (another order of operations); the table keeps the script's verdict."
            ));
        }
        for (name, runs) in &reference.failed_polish {
            notes.push(format!(
                "scipy DE on {name}: its polish (trust-constr) raised an error in {runs} runs, \
                 which scipy's own `polish=True` would lose; the script keeps their DE result."
            ));
        }
        for d in &reference.disagreements {
            notes.push(format!("Definitions disagree: {d}."));
        }
    }
    notes
}

/// Everything `docs/SWARM.md` shows.
#[derive(Debug)]
pub(crate) struct Page<'a> {
    /// The command line of the run.
    pub(crate) command: String,
    /// The problems, in table order.
    pub(crate) problems: &'a [Problem],
    /// Seeds per problem and solver.
    pub(crate) seeds: usize,
    /// The table's lines.
    pub(crate) table: &'a [String],
    /// The notes.
    pub(crate) notes: &'a [String],
    /// The reference run.
    pub(crate) reference: Option<&'a Reference>,
    /// Wall time of the `pso` runs, seconds.
    pub(crate) rust_seconds: f64,
    /// The multi-objective section (`fronts::section`).
    pub(crate) fronts: &'a str,
}

/// The budget sentence shared by the README and the document.
fn budget(seeds: usize) -> String {
    format!(
        "Seeds 1..={seeds} per problem and solver; every run has {SWARM} candidates per \
         generation and {} generations: `pso` with `swarm_size({SWARM})` and \
         `max_generations({GENERATIONS})` evaluates generation 0 and {GENERATIONS} more, \
         {} evaluations; scipy's `differential_evolution` gets a population of exactly {SWARM} \
         (a seeded `init=` array) and `maxiter={GENERATIONS}`, `tol=0`, plus its default polish \
         (trust-constr), and evaluates the objective only at candidates that satisfy the \
         constraints, hence fewer evaluations. A run counts as feasible when its best point has \
         every g ≤ 0 and every |h| ≤ 1e-4 (the CEC 2006 rule; `pso` receives each equality \
         h = 0 as the inequality |h| − 1e-4 ≤ 0); median, best and worst are over \
         the feasible runs, and \"within 1e-6\" means |median − f*| ≤ 1e-6·|f*|.",
        GENERATIONS + 1,
        SWARM * (GENERATIONS + 1),
    )
}

/// The generated part of the README's section.
fn readme_section(page: &Page<'_>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{START}");
    let _ = writeln!(
        s,
        "Seeds 1..={}; every run has {SWARM} × {} evaluations (scipy: a population of {SWARM}, \
         `maxiter={GENERATIONS}`, plus its polish). Feasible: every g ≤ 0 and every \
         |h| ≤ 1e-4 at the best point (`pso` receives each h as an equality, |h| ≤ 1e-4); median, \
         best and worst over the feasible runs; within 1e-6: |median − f*| ≤ 1e-6·|f*|.\n",
        page.seeds,
        GENERATIONS + 1
    );
    for line in page.table {
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(s);
    for note in page.notes {
        let _ = writeln!(s, "- {note}");
    }
    let _ = writeln!(
        s,
        "\nGenerated by `{}`; the machine, the package versions and the wall times are in \
         `docs/SWARM.md`.",
        page.command
    );
    let _ = write!(s, "{END}");
    s
}

/// `readme` with the part between the markers replaced by `section` (markers included); a
/// README without them gets a `## Constraints` section before its `Paper:` paragraph, or at
/// its end.
pub(crate) fn replace_section(readme: &str, section: &str) -> String {
    if let (Some(start), Some(end)) = (readme.find(START), readme.find(END))
        && start < end
    {
        return format!(
            "{}{section}{}",
            &readme[..start],
            &readme[end + END.len()..]
        );
    }
    let block = format!(
        "## Constraints\n\n`pso` ranks constrained candidates by Deb's feasibility rules. \
         `cargo xtask swarm` measures it on CEC 2006 g01–g24 and two engineering designs \
         against scipy's differential evolution:\n\n{section}\n\n"
    );
    match readme.find("\nPaper:") {
        Some(i) => format!("{}\n{block}{}", &readme[..i], &readme[i + 1..]),
        None => format!("{}\n\n{block}", readme.trim_end()),
    }
}

/// `docs/SWARM.md`.
fn document(page: &Page<'_>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# The swarm on constrained problems\n\n\
         Generated by the command below (release build); every number comes from that run. Do \
         not edit by hand.\n\n```sh\n{}\n```\n",
        page.command
    );
    let _ = writeln!(
        s,
        "Machine: {} logical cores ({}); 1-minute load average {} at the end of the run.\n",
        crate::bench::cores(),
        crate::bench::cpu_name().as_deref().unwrap_or("CPU unknown"),
        crate::bench::load_average().as_deref().unwrap_or("unknown"),
    );
    if let Some(r) = page.reference {
        let versions: Vec<String> = r.versions.iter().map(|(n, v)| format!("{n} {v}")).collect();
        let _ = writeln!(
            s,
            "Reference: `xtask/swarm/reference.py` with {}; pymoo's definitions of g01–g24 \
             (g11 with the report's equality), the script's own welded beam and pressure \
             vessel. Settings: {}.\n",
            versions.join(", "),
            r.settings.join(", ")
        );
        let _ = writeln!(
            s,
            "Wall time: the `pso` runs {:.2} s (rayon over the seeds), the Python reference \
             {:.1} s ({:.1} CPU-seconds over its runs).\n",
            page.rust_seconds, r.wall_seconds, r.cpu_seconds
        );
    }
    let _ = writeln!(s, "{}\n", budget(page.seeds));
    let _ = writeln!(
        s,
        "Problems: {}.\n",
        page.problems
            .iter()
            .map(|p| p.name)
            .collect::<Vec<_>>()
            .join(", ")
    );
    for line in page.table {
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(s);
    for note in page.notes {
        let _ = writeln!(s, "- {note}");
    }
    s
}

/// Writes the README section and `docs/SWARM.md` under `root`; returns their paths.
///
/// # Errors
/// A file that cannot be read or written.
pub(crate) fn write(root: &Path, page: &Page<'_>) -> Result<Vec<PathBuf>, Error> {
    let readme = root.join("crates").join("pso").join("README.md");
    let text = std::fs::read_to_string(&readme).map_err(|e| Error::io(&readme, e))?;
    let text = replace_section(&text, &readme_section(page));
    let fronts = format!("{FRONTS_START}\n{}\n{FRONTS_END}", page.fronts.trim());
    let text = match (text.find(FRONTS_START), text.find(FRONTS_END)) {
        (Some(start), Some(end)) if start < end => format!(
            "{}{fronts}{}",
            &text[..start],
            &text[end + FRONTS_END.len()..]
        ),
        _ => format!(
            "{}\n\n## Multiple objectives\n\n{fronts}\n",
            text.trim_end()
        ),
    };
    output::write_bytes(&readme, text.as_bytes())?;
    let docs = root.join("docs").join("SWARM.md");
    let document = format!(
        "{}\n\n## Multiple objectives\n\n{}\n",
        document(page).trim_end(),
        page.fronts.trim()
    );
    output::write_bytes(&docs, document.as_bytes())?;
    Ok(vec![readme, docs])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_keep_ten_significant_digits() {
        assert_eq!(value(-15.0), "-15");
        assert_eq!(value(-14.999999860776434), "-14.99999986");
        assert_eq!(value(-30665.538671783317), "-30665.53867");
        assert_eq!(value(0.053941514041898), "0.05394151404");
        assert_eq!(value(f64::NAN), "NaN");
    }

    #[test]
    fn the_section_is_replaced_between_its_markers_or_added() {
        let section = format!("{START}\nnew\n{END}");
        let readme = format!("# x\n\n## Constraints\n\n{START}\nold\n{END}\n\nPaper: p\n");
        assert_eq!(
            replace_section(&readme, &section),
            format!("# x\n\n## Constraints\n\n{START}\nnew\n{END}\n\nPaper: p\n")
        );
        let added = replace_section("# x\n\nText.\n\nPaper: p\n", &section);
        assert!(added.starts_with("# x\n\nText.\n\n## Constraints\n\n"));
        assert!(added.ends_with(&format!("{section}\n\nPaper: p\n")));
        assert_eq!(replace_section(&added, &section), added);
    }

    #[test]
    fn a_summary_covers_the_feasible_runs_only() {
        let run = |f, feasible| Run {
            f,
            feasible,
            evaluations: 10,
        };
        let s = Summary::of(&[
            run(3.0, true),
            run(1.0, true),
            run(0.0, false),
            run(2.0, true),
        ]);
        assert_eq!(s.costs, Some([2.0, 1.0, 3.0]));
        assert_eq!((s.feasible, s.runs), (3, 4));
        assert_eq!(s.evaluations, 10.0);
        assert_eq!(Summary::of(&[run(0.0, false)]).costs, None);
    }
}
