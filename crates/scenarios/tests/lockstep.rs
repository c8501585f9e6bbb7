//! The tuner's lockstep path against the plain `ClosedLoop::run`, sample by sample and bit for
//! bit (one kernel), and both against SPEC §4's independent trajectory.

use scenarios::{
    AnyController, ClosedLoop, ControllerConfig, ControllerKind, Criterion, Cutoff, Outcome,
    RealizationKind, Sample, Scenario, Waveform,
};

/// Relative difference, with an absolute floor for values that pass through 0 (against the
/// independent reference of SPEC §4, which rounds differently).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-6)
}

/// The two trajectories bit for bit: `run` is the one-lane case of the lockstep kernel.
fn assert_same_trajectory(plain: &[Sample], lockstep: &[Sample], what: &str) {
    assert_eq!(plain.len(), lockstep.len(), "{what}: length");
    for (p, l) in plain.iter().zip(lockstep) {
        for (name, a, b) in [
            ("t", p.t, l.t),
            ("r", p.reference, l.reference),
            ("y", p.output, l.output),
            ("x", p.state, l.state),
            ("e", p.error, l.error),
            ("u", p.input, l.input),
            ("s", p.surface.unwrap_or(0.0), l.surface.unwrap_or(0.0)),
        ] {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{what}: {name} at t = {}: {a} vs {b}",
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

/// Every kind of controller: ISMC-RRCF (the paper's gains and others), PI-RRCF (model and
/// measured realizations) and PID (two gain sets). The kernel tests use them too.
pub(crate) fn paper_controllers() -> Vec<ControllerConfig> {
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
        ControllerConfig::new(
            ControllerKind::IsmcRrcfAdaptive,
            vec![22.76, 48.87, 0.0744, 0.1, 0.001, 977.4],
        ),
    ]
}

#[test]
fn the_lockstep_list_has_every_controller_the_ipmc_takes() {
    let listed: Vec<ControllerKind> = paper_controllers().iter().map(|c| c.kind).collect();
    for kind in scenarios::PlantKind::Ipmc.controllers() {
        assert!(listed.contains(kind), "{} is not in the list", kind.name());
    }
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

/// SPEC §4 written out from scratch with the unoptimized forms: the closed-form K(x) and N(x)
/// (`Plant::rhs`, `Plant::output`), libm's `powf` for s^{5/7}, and Eq. (23) with its divisions
/// as printed. Returns (y_k, u_k) for every period.
fn spec_reference(horizon: f64) -> Vec<(f64, f64)> {
    let plant = ipmc_plant::Plant::default();
    let (kappa, a) = (plant.kappa(), plant.a());
    let [k, xi, mu, c, delta] = [42.02, 90.68, 0.89, 0.34, 0.0013];
    let ts = 1e-3;
    let reference = |t: f64| match t {
        t if t < 10.0 => 0.2,
        t if t < 20.0 => 0.5,
        t if t < 30.0 => 0.3,
        t if t < 40.0 => 0.6,
        _ => 0.4,
    };
    let (mut x, mut integral) = (0.0f64, 0.0f64);
    let mut out = Vec::new();
    for step in 0..(horizon / ts).round() as usize {
        let t = step as f64 * ts;
        let y = plant.output(x);
        let e1 = y - reference(t);
        let s = c * e1 + delta * integral;
        let sat = (s / 0.05).clamp(-1.0, 1.0);
        let power = s.abs().powf(5.0 / 7.0).copysign(s);
        let u = -(c * (-x / kappa) + delta * e1 + k * s + xi * sat + mu * power) / (c * a / kappa);
        integral += e1 * ts;
        out.push((y, u));
        let f = |x: f64| plant.rhs(x, u, 0.0);
        let k1 = f(x);
        let k2 = f(x + 0.5 * ts * k1);
        let k3 = f(x + 0.5 * ts * k2);
        let k4 = f(x + ts * k3);
        x += ts / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    out
}

#[test]
fn the_optimized_paths_keep_the_spec_trajectory_to_1e_9() {
    // The speed-ups of the tuning (the interpolation table for K and N, the table-driven
    // s^{5/7} and the cached reciprocals of the ISMC law) must not move SPEC §4's trajectory by
    // more than 1e-9 relative, on the plain path and on the tuner's lockstep.
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = 12.0;
    let reference = spec_reference(scenario.simulation.horizon);
    let closed_loop = scenario.closed_loop().unwrap();
    let model = scenario.model().unwrap();
    let mut plain = Vec::new();
    closed_loop.run(
        &mut ControllerConfig::paper().build(model).unwrap(),
        None,
        &mut plain,
    );
    let mut lockstep = Vec::new();
    let mut controllers = vec![ControllerConfig::paper().build(model).unwrap()];
    closed_loop.run_lockstep(&mut controllers, &[], |_, s| lockstep.push(*s));
    let peak_u = reference.iter().map(|(_, u)| u.abs()).fold(0.0, f64::max);
    for samples in [&plain, &lockstep] {
        assert_eq!(samples.len(), reference.len());
        for (sample, &(y, u)) in samples.iter().zip(&reference) {
            assert!(
                close(sample.output, y),
                "y at {}: {} vs {y}",
                sample.t,
                sample.output
            );
            assert!(
                (sample.input - u).abs() <= 1e-9 * peak_u,
                "u at {}: {} vs {u}",
                sample.t,
                sample.input
            );
        }
    }
}
