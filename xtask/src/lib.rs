//! Project automation for the workspace (the rust-analyzer xtask pattern): `cargo xtask figures`
//! reruns the paper's Figs. 8–13 and the robustness study of Fig. 14, `cargo xtask study
//! realistic` re-tests its claims at the IPMC's voltage limit with sensor noise, and `cargo xtask
//! bench` times the tuning.
//!
//! This crate is a library with a thin binary, so its integration test can run a command without
//! spawning a process. It is the only crate, besides the `scenarios` command (`scenarios-cli`),
//! that writes files.
//!
//! # Brief overview
//!
//! - [`Cli`] / [`Command`]: the command line, parsed by clap; [`run`] dispatches it.
//! - [`FiguresArgs`] / [`figures()`]: the figures job. It tunes ISMC-RRCF, PID and PI-RRCF with
//!   the `pso` crate, simulates the paper's scenario with `scenarios` (plant: `ipmc-plant`,
//!   controller law: `ismc`), and writes CSV data, `summary.json`, SVG/PNG pictures (plotters)
//!   and `FIGURES.md`, each file atomically.
//! - [`BenchArgs`] / [`bench()`]: `cargo xtask bench`, the paper's whole PSO tuning timed on 1
//!   and 2 threads with the simulator's ns per control period against its floor, early-abandon
//!   savings and the scaling with swarm size and horizon; writes `docs/PERFORMANCE.md` on a
//!   CPU with AVX-512, else `docs/PERFORMANCE-AVX2.md` or `docs/PERFORMANCE-portable.md`
//!   ([`BenchReport`]).
//! - [`StudyArgs`] / [`study()`]: `cargo xtask study realistic`, the paper's comparison with a
//!   2 V actuator limit and sensor noise: the three controllers tuned there, evaluated on fresh
//!   noise seeds, over Fig. 14's uncertainty set and over a sweep of U_max and σ against the
//!   physical ISE floor; writes `docs/REALISTIC.md` with its claims table ([`StudyReport`]).
//! - [`SwarmArgs`] / [`swarm()`]: `cargo xtask swarm`, the `pso` crate on CEC 2006 g01–g24 and
//!   two engineering designs against scipy's differential evolution (run by xtask in its own
//!   Python environment); writes the `## Constraints` table of `crates/pso/README.md` and
//!   `docs/SWARM.md` ([`SwarmReport`]).
//! - [`project_root`]: the workspace root, from `CARGO_MANIFEST_DIR`.
//! - [`Error`]: every failure, printed by the binary on one line with exit code 2.
//!
//! # Example
//!
//! ```
//! let root = xtask::project_root();
//! assert!(root.join("Cargo.toml").exists());
//! assert_eq!(xtask::default_out(), root.join("target").join("figures"));
//! Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod bench;
mod cli;
mod error;
mod figures;
mod output;
mod study;
mod swarm;

pub use crate::bench::{BenchArgs, BenchReport, run as bench};
pub use crate::cli::{Cli, Command, run};
pub use crate::error::Error;
pub use crate::figures::{FiguresArgs, FiguresReport, default_out, run as figures};
pub use crate::study::{Study, StudyArgs, StudyReport, run as study};
pub use crate::swarm::{SwarmArgs, SwarmReport, run as swarm};

use std::path::{Path, PathBuf};

/// The workspace root: the parent of this crate's manifest directory.
#[must_use]
pub fn project_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .map_or_else(|| manifest.to_path_buf(), Path::to_path_buf)
}
