//! The command line: `cargo xtask <command> [options]`.

use clap::{Parser, Subcommand};

use crate::{BenchArgs, Error, FiguresArgs, StudyArgs, SwarmArgs};

/// `cargo xtask`: project automation.
#[derive(Debug, Parser)]
#[command(
    name = "cargo xtask",
    bin_name = "cargo xtask",
    about = "Project automation for the ISMC-RRCF-PSO workspace"
)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The xtask commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Rerun the paper's Figs. 8–13 and the robustness study of Fig. 14: PSO tunings,
    /// simulations, CSV data, summary.json, SVG/PNG pictures and FIGURES.md.
    Figures(FiguresArgs),
    /// Time the paper's whole PSO tuning (1 and 2 threads, with and without early abandon),
    /// the simulator per control period against its floor, and the scaling with swarm size
    /// and horizon; writes docs/PERFORMANCE.md on a CPU with AVX-512, else
    /// docs/PERFORMANCE-AVX2.md or docs/PERFORMANCE-portable.md.
    Bench(BenchArgs),
    /// Re-test the paper's claims as the IPMC is driven in a lab (`study realistic`: |u| ≤ 2 V,
    /// sensor noise, against the physical ISE floor): PSO tunings, Monte Carlo over noise seeds
    /// and model uncertainty, a sweep of U_max and σ; CSV data, pictures and REALISTIC.md.
    Study(StudyArgs),
    /// Measure the `pso` crate on CEC 2006 g01–g24, the welded beam and the pressure vessel
    /// against scipy's differential evolution (same budget, seeds 1..=10); writes the table into
    /// crates/pso/README.md and docs/SWARM.md.
    Swarm(SwarmArgs),
}

/// Runs `cli`, printing progress and the result on stdout.
///
/// # Errors
/// The command's [`Error`].
#[expect(
    clippy::print_stdout,
    reason = "the commands report their progress and results on stdout"
)]
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Bench(args) => {
            let report = crate::bench(&args, &mut |line| println!("{line}"))?;
            for line in &report.lines {
                println!("{line}");
            }
            if let Some(path) = &report.docs {
                println!("wrote {}", path.display());
            }
            Ok(())
        }
        Command::Study(args) => {
            let report = timed(|progress| crate::study(&args, progress))?;
            print_report(
                &report.verdicts,
                report.files.len(),
                &report.out,
                report.docs_written.then_some("docs/REALISTIC.md"),
                report.wall_time,
            );
            Ok(())
        }
        Command::Swarm(args) => {
            let report = timed(|progress| crate::swarm(&args, progress))?;
            for line in report.table.iter().chain(&report.notes) {
                println!("{line}");
            }
            for path in &report.written {
                println!("wrote {}", path.display());
            }
            Ok(())
        }
        Command::Figures(args) => {
            let report = timed(|progress| crate::figures(&args, progress))?;
            print_report(
                &report.verdicts,
                report.files.len(),
                &report.out,
                report.docs_written.then_some("docs/FIGURES.md"),
                report.wall_time,
            );
            Ok(())
        }
    }
}

/// Runs a job whose every stage line is printed with the time since its start, so each phase's
/// cost shows.
#[expect(
    clippy::print_stdout,
    reason = "the jobs report their progress on stdout"
)]
fn timed<R>(job: impl FnOnce(&mut dyn FnMut(&str)) -> Result<R, Error>) -> Result<R, Error> {
    let start = std::time::Instant::now();
    job(&mut |line| println!("[{:6.1} s] {line}", start.elapsed().as_secs_f64()))
}

/// Prints a job's claims with their verdicts, what it wrote (`page`: the docs page it rewrote
/// with `docs/figures/`) and its wall time.
#[expect(
    clippy::print_stdout,
    reason = "the jobs report their results on stdout"
)]
fn print_report(
    verdicts: &[(String, String)],
    files: usize,
    out: &std::path::Path,
    page: Option<&str>,
    wall_time: std::time::Duration,
) {
    for (claim, verdict) in verdicts {
        println!("  [{verdict}] {claim}");
    }
    let docs = page.map_or_else(String::new, |p| format!(" and {p}, docs/figures/"));
    println!("wrote {files} files to {}{docs}", out.display());
    println!("wall time {:.1} s", wall_time.as_secs_f64());
}
