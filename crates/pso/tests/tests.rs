//! The integration tests of `pso` (one binary).
#![allow(clippy::unwrap_used, clippy::print_stdout)]

mod abandon;
mod common;
mod functions;
mod fuzz;
mod invariants;
mod quality;
mod reproducibility;
mod robustness;
mod validation;
