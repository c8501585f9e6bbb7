//! The tuner's lockstep path against the plain `ClosedLoop::run`, sample by sample.

use scenarios::{
    AnyController, ClosedLoop, ControllerConfig, ControllerKind, Criterion, Cutoff, Outcome,
    RealizationKind, Sample, Scenario, Waveform,
};

/// Relative difference, with an absolute floor for values that pass through 0.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-6)
}

/// y and x pointwise to 1e-9 relative; e, u and s, which cross 0 (e = y − r cancels), to
/// 1e-9 of their peak over the run.
fn assert_same_trajectory(plain: &[Sample], lockstep: &[Sample], what: &str) {
    assert_eq!(plain.len(), lockstep.len(), "{what}: length");
    let peak = |f: fn(&Sample) -> f64| plain.iter().map(|s| f(s).abs()).fold(0.0, f64::max);
    let (peak_e, peak_u) = (peak(|s| s.error), peak(|s| s.input));
    let peak_s = peak(|s| s.surface.unwrap_or(0.0));
    for (p, l) in plain.iter().zip(lockstep) {
        assert_eq!(p.t, l.t, "{what}");
        assert_eq!(p.reference, l.reference, "{what}");
        for (name, a, b) in [("y", p.output, l.output), ("x", p.state, l.state)] {
            assert!(close(a, b), "{what}: {name} at t = {}: {a} vs {b}", p.t);
        }
        for (name, a, b, scale) in [
            ("e", p.error, l.error, peak_e),
            ("u", p.input, l.input, peak_u),
            (
                "s",
                p.surface.unwrap_or(0.0),
                l.surface.unwrap_or(0.0),
                peak_s,
            ),
        ] {
            assert!(
                (a - b).abs() <= 1e-9 * scale,
                "{what}: {name} at t = {}: {a} vs {b} (peak {scale})",
                p.t
            );
        }
        assert_eq!(p.surface.is_some(), l.surface.is_some(), "{what}");
    }
}

/// Each controller of `configs` plain, one at a time, and all together in lockstep.
fn compare(scenario: &Scenario, configs: &[ControllerConfig], what: &str) {
    let closed_loop: ClosedLoop<Waveform, Waveform> = scenario.closed_loop().unwrap();
    let model = scenario.model().unwrap();
    let mut controllers: Vec<AnyController> =
        configs.iter().map(|c| c.build(model).unwrap()).collect();
    let mut lockstep: Vec<Vec<Sample>> = vec![Vec::new(); configs.len()];
    let runs = closed_loop.run_lockstep(&mut controllers, &[], |i, s| lockstep[i].push(*s));
    for ((config, run), samples) in configs.iter().zip(&runs).zip(&lockstep) {
        let mut plain = Vec::new();
        let mut controller = config.build(model).unwrap();
        let reference = closed_loop.run(&mut controller, None, &mut plain);
        let what = format!("{what} {:?} {:?}", config.kind, config.gains);
        assert_eq!(
            reference.outcome.is_completed(),
            run.outcome.is_completed(),
            "{what}"
        );
        assert_same_trajectory(&plain, samples, &what);
        assert_eq!(reference.metrics.periods, run.metrics.periods);
        assert!(close(reference.metrics.ise, run.metrics.ise), "{what}");
        assert!(close(reference.metrics.itae, run.metrics.itae), "{what}");
    }
}

fn paper_controllers() -> Vec<ControllerConfig> {
    let mut measured = ControllerConfig::new(ControllerKind::PiRrcf, vec![2.0, 40.0]);
    measured.realization = Some(RealizationKind::Measured);
    vec![
        ControllerConfig::paper(),
        ControllerConfig::new(
            ControllerKind::IsmcRrcf,
            vec![22.76, 48.87, 0.0744, 0.1, 0.001],
        ),
        ControllerConfig::new(ControllerKind::PiRrcf, vec![8.57, 8669.0]),
        measured,
        ControllerConfig::new(ControllerKind::Pid, vec![225.8, 208.7, 0.000_265]),
        ControllerConfig::new(ControllerKind::Pid, vec![2.0, 20.0, 0.01]),
    ]
}

#[test]
fn lockstep_matches_the_plain_loop_for_every_controller() {
    // The whole SPEC §4 run, nominal and disturbed.
    let mut scenario = Scenario::paper();
    compare(&scenario, &paper_controllers(), "nominal");
    scenario.disturbed = true;
    compare(&scenario, &paper_controllers(), "disturbed");
}

#[test]
fn lockstep_matches_with_substeps_and_output_uncertainty() {
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = 12.0;
    scenario.simulation.substeps = 3;
    scenario.uncertainty.output = 0.05;
    compare(&scenario, &paper_controllers(), "substeps + Δ");
}

#[test]
fn lockstep_ends_lanes_as_the_plain_loop_does() {
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = 5.0;
    let closed_loop = scenario.closed_loop().unwrap();
    let model = scenario.model().unwrap();
    // A PID with a huge gain drives x out of its domain; the paper's ISMC completes.
    let configs = [
        ControllerConfig::new(ControllerKind::Pid, vec![5000.0, 0.0, 0.0]),
        ControllerConfig::paper(),
        ControllerConfig::paper(),
    ];
    let full = scenario
        .evaluator()
        .unwrap()
        .evaluate(&[42.02, 90.68, 0.89, 0.34, 0.0013], None);
    let limit = full.unwrap().metrics.ise / 2.0;
    let cutoffs = [
        None,
        None,
        Some(Cutoff::new(Criterion::Ise, limit).unwrap()),
    ];
    let mut controllers: Vec<AnyController> =
        configs.iter().map(|c| c.build(model).unwrap()).collect();
    let runs = closed_loop.evaluate_lockstep(&mut controllers, &cutoffs);
    for ((config, cutoff), run) in configs.iter().zip(cutoffs).zip(&runs) {
        let plain = closed_loop.evaluate(&mut config.build(model).unwrap(), cutoff);
        match (&plain.outcome, &run.outcome) {
            (Outcome::Diverged { t: a, reason: ra }, Outcome::Diverged { t: b, reason: rb }) => {
                assert_eq!(a, b);
                assert_eq!(
                    std::mem::discriminant(ra),
                    std::mem::discriminant(rb),
                    "{ra} vs {rb}"
                );
            }
            (Outcome::Abandoned { t: a, .. }, Outcome::Abandoned { t: b, .. }) => assert_eq!(a, b),
            (Outcome::Completed, Outcome::Completed) => {}
            (a, b) => panic!("{a:?} vs {b:?}"),
        }
        assert_eq!(plain.metrics.periods, run.metrics.periods);
    }
    assert!(matches!(runs[0].outcome, Outcome::Diverged { .. }));
    assert!(matches!(runs[2].outcome, Outcome::Abandoned { .. }));
}
