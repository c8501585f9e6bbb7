//! The `scenarios` integration tests: the paper's closed-loop results (SPEC §4 self-check,
//! Figs. 10, 11, 13), model uncertainty, integration convergence, PSO tuning and robustness
//! studies; `validation` and `divergence` show that bad input and numerical faults are reported
//! as typed errors and outcomes, never hidden. The command line's tests are in the
//! `scenarios-cli` package.

#![expect(
    clippy::unwrap_used,
    reason = "a test fails on the first unexpected error"
)]

mod adaptive_boundary_layer;
mod anti_windup;
mod constrained;
mod divergence;
mod kernel;
mod lockstep;
mod paper;
mod plants;
mod properties;
mod robust_order;
mod robustness;
mod tuning;
mod uncertainty;
mod user_plant;
mod validation;
mod vector;

use ismc::{IsmcGains, OddPower, Switching};
use scenarios::{IsmcRrcf, Run, Sample, Scenario};

/// ISMC-RRCF with the paper's gains and `switching` on a (possibly edited) scenario,
/// recording the trajectory.
fn ismc_run(scenario: &Scenario, switching: Switching) -> (Run, Vec<Sample>) {
    let closed_loop = scenario.closed_loop().unwrap();
    let mut controller = IsmcRrcf::new(
        IsmcGains::PAPER,
        switching,
        OddPower::PAPER,
        scenario.model().unwrap(),
    );
    let mut samples = Vec::new();
    let run = closed_loop.run(&mut controller, None, &mut samples);
    (run, samples)
}

fn sat(boundary_layer: f64) -> Switching {
    Switching::saturation(boundary_layer).unwrap()
}
