//! The command line: `cargo xtask <command> [options]`.

use clap::{Parser, Subcommand};

use crate::{Error, FiguresArgs};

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
    /// Rerun the paper's Figs. 8–13: PSO tunings, simulations, CSV data, summary.json,
    /// SVG/PNG pictures and FIGURES.md.
    Figures(FiguresArgs),
}

/// Runs `cli`, printing progress and the result on stdout.
///
/// # Errors
/// The command's [`Error`].
#[allow(clippy::print_stdout)]
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Figures(args) => {
            let report = crate::figures(&args, &mut |line| println!("{line}"))?;
            for (claim, verdict) in &report.verdicts {
                println!("  [{verdict}] {claim}");
            }
            println!(
                "wrote {} files to {}{}",
                report.files.len(),
                report.out.display(),
                if report.docs_written {
                    " and docs/FIGURES.md, docs/figures/"
                } else {
                    ""
                }
            );
            println!("wall time {:.1} s", report.wall_time.as_secs_f64());
            Ok(())
        }
    }
}
