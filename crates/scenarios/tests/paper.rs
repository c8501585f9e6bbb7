//! The paper's nominal results under SPEC §4.

use approx::assert_relative_eq;
use ismc::{IsmcGains, OddPower, Switching, reaching_time_bound};
use scenarios::{Outcome, Scenario, convergence_time};

use crate::{ismc_run, sat};

#[test]
fn spec_self_check_ise() {
    let (run, samples) = ismc_run(&Scenario::paper(), sat(0.05));
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(samples.len(), 50_000);
    // SPEC §4: ISE ≈ 3.6761e-4 (±0.05 %); a Python prototype of SPEC §4 gives 3.6760780e-4.
    assert_relative_eq!(run.metrics.ise, 3.6761e-4, max_relative = 5e-4);
    assert_relative_eq!(run.metrics.ise, 3.676_078_0e-4, max_relative = 1e-6);
    // The embedded scenario runs the same controller through the Evaluator.
    let evaluator = Scenario::paper().evaluator().unwrap();
    let same = evaluator
        .evaluate(&IsmcGains::PAPER.to_array(), None)
        .unwrap();
    assert_eq!(same.metrics, run.metrics);
}

#[test]
fn sign_chatters_and_tracks_worse_than_sat_fig_10() {
    let paper = Scenario::paper();
    let (with_sat, _) = ismc_run(&paper, sat(0.05));
    let (with_sign, _) = ismc_run(&paper, Switching::Sign);
    assert_eq!(with_sign.outcome, Outcome::Completed);
    // Measured: TV 6.15e6 V against 2.11e3 V; ISE 0.930 against 3.68e-4. At Ts = 1 ms the
    // ±ξ/(c·L_g h) ≈ ±60 V switching never settles: the loop locks into a period-2 chatter.
    assert!(
        with_sign.metrics.control_variation > 100.0 * with_sat.metrics.control_variation,
        "sign TV {} vs sat TV {}",
        with_sign.metrics.control_variation,
        with_sat.metrics.control_variation
    );
    assert!(with_sign.metrics.ise > 10.0 * with_sat.metrics.ise);
}

#[test]
fn too_thin_and_too_thick_boundary_layers_track_worse_fig_11() {
    let paper = Scenario::paper();
    let ise = |delta: f64| {
        let (run, _) = ismc_run(&paper, sat(delta));
        assert_eq!(run.outcome, Outcome::Completed);
        run.metrics.ise
    };
    let (thin, right, thick) = (ise(0.005), ise(0.05), ise(2.0));
    // Measured: 0.930 (Δ = 0.005 behaves exactly like sign: |s| never enters the layer),
    // 3.68e-4, 1.76e-3.
    assert!(thin > right, "Δ = 0.005: {thin} vs {right}");
    assert!(thick > right, "Δ = 2: {thick} vs {right}");
}

#[test]
fn surface_converges_before_the_eq_9_bound_fig_13() {
    // Fig. 13 runs with the disturbance; it starts at 12 s, after the first convergence.
    let mut scenario = Scenario::paper();
    scenario.disturbed = true;
    let (run, samples) = ismc_run(&scenario, sat(0.05));
    assert_eq!(run.outcome, Outcome::Completed);
    let s0 = samples[0].surface.unwrap().abs();
    assert_relative_eq!(s0, 0.068, max_relative = 1e-12);
    let g = IsmcGains::PAPER;
    let bound =
        reaching_time_bound(0.0, s0, g.reaching_gain, g.terminal_gain, OddPower::PAPER).unwrap();
    assert_relative_eq!(bound, 0.2608, max_relative = 1e-3);
    // Convergence time: the first t_k after which |s| stays within 1 % of |s(0)| until the
    // next reference step at 10 s. Measured: 0.025 s (0.041 s for 0.1 %, 0.058 s for 0.01 %).
    let band = 0.01 * s0;
    let t_conv = convergence_time(&samples, band, 10.0).unwrap();
    assert!(t_conv < bound, "converged at {t_conv} s, bound {bound} s");
    assert!(t_conv > 0.0);
    // The disturbance is rejected: the peak error after each onset stays small.
    let peaks = &run.metrics.disturbance_peaks;
    assert_eq!(peaks.len(), 2);
    assert!(peaks.iter().all(|p| p.peak_error < 1e-3), "{peaks:?}");
}

#[test]
fn rk4_substeps_are_converged_and_ts_sets_the_ise() {
    let mut scenario = Scenario::paper();
    let (one, _) = ismc_run(&scenario, sat(0.05));
    scenario.simulation.substeps = 2;
    let (two, _) = ismc_run(&scenario, sat(0.05));
    // Measured: 3.6760780e-4 → 3.6761021e-4 (6.6e-6 relative).
    assert_relative_eq!(two.metrics.ise, one.metrics.ise, max_relative = 1e-4);
    // The control period, not the integrator, sets the ISE: halving Ts halves it
    // (an independent implementation: 3.68e-4 at 1 ms, 1.82e-4 at 0.5 ms).
    scenario.simulation.substeps = 1;
    scenario.simulation.ts = 5e-4;
    let (half, samples) = ismc_run(&scenario, sat(0.05));
    assert_eq!(samples.len(), 100_000);
    assert_relative_eq!(half.metrics.ise, 1.82e-4, max_relative = 5e-3);
}
