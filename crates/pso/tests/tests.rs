//! The integration tests of `pso` (one binary).
#![expect(
    clippy::unwrap_used,
    reason = "a test fails on the first unexpected error"
)]

mod abandon;
mod checkpoint;
mod common;
mod constrained;
mod functions;
mod fuzz;
mod invariants;
mod mopso;
mod parallelism;
mod preset;
mod problems;
mod quality;
mod reproducibility;
mod robustness;
mod validation;
