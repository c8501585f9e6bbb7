//! `cargo xtask` — project automation (the rust-analyzer xtask pattern).
//!
//! Subcommands: `figures` (being built, issue 5).

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    match args.next().as_deref() {
        Some("figures") => {
            eprintln!("error: `cargo xtask figures` is not built yet (issue 5)");
            ExitCode::from(2)
        }
        Some(other) => {
            eprintln!("error: unknown xtask `{other}`; available: figures");
            ExitCode::from(2)
        }
        None => {
            eprintln!("usage: cargo xtask <figures>");
            ExitCode::from(2)
        }
    }
}
