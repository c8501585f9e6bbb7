//! The one closed-loop kernel: one-lane runs are bit-identical to batch runs for every
//! controller on both shipped plants, and the actuator and sensor stages do what they say.

use scenarios::{
    Actuator, AnyController, ClosedLoop, ContinuousPlant, Controller, ControllerConfig,
    ControllerKind, Outcome, Pendulum, PiGains, PiRrcf, Pid, PidGains, Realization, Run, Sample,
    Scenario, Sensor, Signal, Waveform,
};

/// Every run of `controllers` alone and all together in one lockstep batch: the samples and
/// the runs must be equal bit for bit.
fn assert_one_lane_equals_batch<R, D, P, C>(
    closed_loop: &ClosedLoop<R, D, P>,
    controllers: &[C],
    what: &str,
) where
    R: Signal,
    D: Signal,
    P: ContinuousPlant,
    C: Controller<P::State> + Clone,
{
    let mut batch = controllers.to_vec();
    let mut batch_samples: Vec<Vec<Sample<P::State>>> = vec![Vec::new(); batch.len()];
    let batch_runs = closed_loop.run_lockstep(&mut batch, &[], |i, s| batch_samples[i].push(*s));
    for (i, controller) in controllers.iter().enumerate() {
        let mut alone = controller.clone();
        let mut samples = Vec::new();
        let run: Run = closed_loop.run(&mut alone, None, &mut samples);
        assert_eq!(run, batch_runs[i], "{what}: run {i}");
        assert_eq!(
            samples.len(),
            batch_samples[i].len(),
            "{what}: run {i} length"
        );
        for (a, b) in samples.iter().zip(&batch_samples[i]) {
            // Bit for bit (PartialEq on f64 would let −0 equal 0).
            let bits = |s: &Sample<P::State>| {
                let mut v = vec![s.t, s.output, s.measured, s.command, s.input, s.error];
                v.extend(scenarios::StateVector::components(&s.state));
                v.push(s.surface.unwrap_or(f64::NAN));
                v.into_iter().map(f64::to_bits).collect::<Vec<_>>()
            };
            assert_eq!(bits(a), bits(b), "{what}: run {i} at t = {}", a.t);
        }
    }
}

fn short_paper(horizon: f64) -> Scenario {
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = horizon;
    scenario.disturbed = true;
    scenario
}

/// The lockstep tests' controllers of every kind, and one more that diverges.
fn ipmc_controllers(scenario: &Scenario) -> Vec<AnyController> {
    let model = scenario.model().unwrap();
    let mut configs = crate::lockstep::paper_controllers();
    // Diverges (x leaves its domain): the lane must leave the batch cleanly.
    configs.push(ControllerConfig::new(
        ControllerKind::Pid,
        vec![500.0, 10_000.0, 5.0],
    ));
    configs.iter().map(|c| c.build(model).unwrap()).collect()
}

#[test]
fn ipmc_one_lane_runs_equal_the_batch_for_every_controller() {
    let scenario = short_paper(13.5);
    let closed_loop = scenario.closed_loop().unwrap();
    assert_one_lane_equals_batch(&closed_loop, &ipmc_controllers(&scenario), "ideal stages");
    // With the stages on (a different kernel instance).
    let mut real = scenario.clone();
    real.actuator = Actuator::symmetric(2.0).unwrap();
    real.sensor = Sensor {
        noise: 1e-3,
        quantization: 0.0,
        seed: 3,
        ..Sensor::IDEAL
    };
    let closed_loop = real.closed_loop().unwrap();
    assert_one_lane_equals_batch(&closed_loop, &ipmc_controllers(&real), "real stages");
}

fn pendulum_loop() -> ClosedLoop<Waveform, Waveform, Pendulum> {
    let plant = Pendulum::new(9.81, 0.5, 1.0, [1.0, 0.0]).unwrap();
    let reference = Waveform::step(0.0, 0.5);
    let config = scenarios::SimulationConfig {
        ts: 1e-3,
        horizon: 10.0,
        substeps: 1,
    };
    ClosedLoop::new(plant, reference, Waveform::default(), config).unwrap()
}

#[test]
fn pendulum_one_lane_runs_equal_the_batch_for_every_output_controller() {
    let closed_loop = pendulum_loop();
    let pids: Vec<Pid> = [[20.0, 10.0, 5.0], [5.0, 1.0, 1.0], [50.0, 0.0, 10.0]]
        .iter()
        .map(|g| Pid::new(PidGains::new(g[0], g[1], g[2]).unwrap()))
        .collect();
    assert_one_lane_equals_batch(&closed_loop, &pids, "pendulum, pid");
    let model = Scenario::paper().model().unwrap();
    let pis = vec![PiRrcf::new(PiGains::new(2.0, 5.0).unwrap(), Realization::Model, model); 2];
    assert_one_lane_equals_batch(&closed_loop, &pis, "pendulum, pi-rrcf");
    // A PID tracks the step on the pendulum (it is only the output-feedback baseline).
    let mut pid = pids[0];
    let run = closed_loop.evaluate(&mut pid, None);
    assert_eq!(run.outcome, Outcome::Completed);
    let limited = pendulum_loop()
        .with_actuator(Actuator::symmetric(1.0).unwrap())
        .unwrap();
    assert_one_lane_equals_batch(&limited, &pids, "pendulum, pid, |u| <= 1");
}

/// The paper's controller on `scenario`: the controller after the run, the run and its samples.
fn paper_run(scenario: &Scenario) -> (AnyController, Run, Vec<Sample>) {
    let closed_loop = scenario.closed_loop().unwrap();
    let mut controller = ControllerConfig::paper()
        .build(scenario.model().unwrap())
        .unwrap();
    let mut samples = Vec::new();
    let run = closed_loop.run(&mut controller, None, &mut samples);
    (controller, run, samples)
}

#[test]
fn the_actuator_clips_and_the_metrics_use_the_true_output() {
    let mut scenario = short_paper(12.5);
    scenario.actuator = Actuator::symmetric(2.0).unwrap();
    scenario.sensor = Sensor {
        noise: 1e-3,
        quantization: 0.0,
        seed: 11,
        ..Sensor::IDEAL
    };
    let (mut controller, run, samples) = paper_run(&scenario);
    assert_eq!(run.outcome, Outcome::Completed);
    assert!(samples.iter().all(|s| s.input.abs() <= 2.0));
    // The paper's gains ask for far more than 2 V at the first step.
    assert!(samples.iter().any(|s| s.command.abs() > 2.0));
    let clipped = samples.iter().filter(|s| s.command != s.input).count();
    assert!(clipped > 0);
    // The controller saw noisy measurements; e and the metrics are on the true output.
    let ise: f64 = samples.iter().map(|s| s.error * s.error).sum::<f64>() * 1e-3;
    assert!((ise - run.metrics.ise).abs() <= 1e-12 * ise);
    let noise: Vec<f64> = samples.iter().map(|s| s.measured - s.output).collect();
    let sd = (noise.iter().map(|n| n * n).sum::<f64>() / noise.len() as f64).sqrt();
    assert!((sd / 1e-3 - 1.0).abs() < 0.05, "noise sd {sd}");
    assert!(samples.iter().all(|s| s.error == s.output - s.reference));
    // The same seed gives the same run; another seed another one.
    let closed_loop = scenario.closed_loop().unwrap();
    assert_eq!(closed_loop.evaluate(&mut controller, None), run);
    let mut other = scenario.clone();
    other.sensor.seed = 12;
    let other_run = other.closed_loop().unwrap().evaluate(&mut controller, None);
    assert_ne!(other_run.metrics.ise, run.metrics.ise);
}

#[test]
fn a_rate_limit_bounds_the_input_slope() {
    let mut scenario = short_paper(1.0);
    scenario.actuator = Actuator {
        lower: -2.0,
        upper: 3.0,
        rate_limit: 50.0,
    };
    let (_, _, samples) = paper_run(&scenario);
    let mut previous = 0.0;
    for s in &samples {
        assert!(
            (s.input - previous).abs() <= 50.0 * 1e-3 * (1.0 + 1e-12),
            "t = {}",
            s.t
        );
        assert!((-2.0..=3.0).contains(&s.input));
        previous = s.input;
    }
    // From u_{−1} = 0 it can only ramp: 50 V/s allows 0.05 V in the first period, 0.1 V in
    // the second (the command asks for far more).
    assert!((samples[0].input - 0.05).abs() < 1e-12);
    assert!((samples[1].input - 0.1).abs() < 1e-12);
}

#[test]
fn stage_sections_parse_and_are_validated() {
    let text = format!(
        "{}\n[actuator]\nlower = -2.0\nupper = 2.0\n\n[sensor]\nnoise = 1e-3\nseed = 5\n",
        Scenario::paper_toml()
    );
    let scenario = Scenario::from_toml_str(&text, "stages.toml").unwrap();
    assert_eq!(scenario.actuator, Actuator::symmetric(2.0).unwrap());
    assert_eq!(scenario.sensor.noise, 1e-3);
    assert_eq!(scenario.sensor.seed, 5);
    assert_eq!(Scenario::paper().actuator, Actuator::IDEAL);
    let bad = format!("{}\n[actuator]\nlower = 1.0\n", Scenario::paper_toml());
    let e = Scenario::from_toml_str(&bad, "bad.toml").unwrap_err();
    assert!(e.to_string().contains("actuator `lower`"), "{e}");
    let unknown = format!("{}\n[sensor]\nsigma = 1.0\n", Scenario::paper_toml());
    assert!(Scenario::from_toml_str(&unknown, "bad.toml").is_err());
}

#[test]
fn ismc_rrcf_conditions_its_integral_while_the_actuator_saturates() {
    // |u| <= 0.2 V holds x below the 0.5 1/m step for about half a second (the steady state
    // needs 0.097 V), and a large δ makes the integral matter. Measured: overshoot 4e-5 with
    // the conditioning, 0.13 (26 % of the step) without, the windup unwinding through it.
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = 16.0;
    scenario.actuator = Actuator::symmetric(0.2).unwrap();
    let closed_loop = scenario.closed_loop().unwrap();
    let model = scenario.model().unwrap();
    let gains = ismc::IsmcGains::new(20.0, 5.0, 0.1, 1.0, 5.0).unwrap();
    let run = |anti_windup: bool| {
        let mut c =
            scenarios::IsmcRrcf::new(gains, ismc::Switching::PAPER, ismc::OddPower::PAPER, model)
                .with_anti_windup(anti_windup);
        let mut samples = Vec::new();
        let run = closed_loop.run(&mut c, None, &mut samples);
        assert_eq!(run.outcome, Outcome::Completed);
        // The overshoot after the 0.3 → 0.5 step at 10 s (e > 0: above the reference).
        let overshoot = samples
            .iter()
            .filter(|s| s.t >= 10.0)
            .map(|s| s.error)
            .fold(0.0, f64::max);
        (run.metrics.ise, overshoot)
    };
    let (ise_on, overshoot_on) = run(true);
    let (ise_off, overshoot_off) = run(false);
    assert!(overshoot_on < 1e-3, "{overshoot_on}");
    assert!(overshoot_off > 0.1, "{overshoot_off}");
    assert!(ise_on < 0.8 * ise_off, "{ise_on} vs {ise_off}");
}

fn pendulum_controllers(scenario: &Scenario) -> Vec<scenarios::PendulumController> {
    let evaluator = scenario
        .evaluator_of::<scenarios::PendulumParameters>()
        .unwrap();
    let mut smooth = scenario.clone();
    smooth.controller.switching = Some(scenarios::SwitchingKind::Smooth);
    let smooth = smooth
        .evaluator_of::<scenarios::PendulumParameters>()
        .unwrap();
    vec![
        evaluator.controller(&[10.0, 2.0, 0.5, 10.0, 20.0]).unwrap(),
        evaluator
            .controller(&[40.0, 15.0, 4.0, 25.0, 90.0])
            .unwrap(),
        smooth.controller(&[5.0, 1.0, 0.1, 3.0, 1.0]).unwrap(),
    ]
}

#[test]
fn pendulum_scenario_one_lane_runs_equal_the_batch_for_every_controller() {
    let mut scenario =
        Scenario::from_toml_str(include_str!("../scenarios/pendulum.toml"), "p").unwrap();
    scenario.simulation.horizon = 2.5;
    let mut ideal = scenario.clone();
    ideal.actuator = Actuator::IDEAL;
    for (sc, what) in [(&scenario, "|u| <= 20"), (&ideal, "ideal stages")] {
        let closed_loop = sc
            .closed_loop_of::<scenarios::PendulumParameters>()
            .unwrap();
        let mut controllers = pendulum_controllers(sc);
        let mut pid = sc.clone();
        pid.controller = ControllerConfig::new(ControllerKind::Pid, vec![100.0, 50.0, 10.0]);
        controllers.push(
            pid.evaluator_of::<scenarios::PendulumParameters>()
                .unwrap()
                .controller(&pid.controller.gains)
                .unwrap(),
        );
        // The enum in a mixed batch.
        assert_one_lane_equals_batch(&closed_loop, &controllers, what);
        // Each kind alone: the monomorphized fast path of the evaluator.
        let evaluator = sc.evaluator_of::<scenarios::PendulumParameters>().unwrap();
        let ismc = pendulum_controllers(sc);
        assert_eq!(
            evaluator.evaluate_lockstep(&mut ismc.clone(), &[]),
            ismc.iter()
                .map(|c| closed_loop.evaluate(&mut c.clone(), None))
                .collect::<Vec<_>>(),
            "{what}"
        );
        assert_eq!(
            evaluator
                .evaluate(&[10.0, 2.0, 0.5, 10.0, 20.0], None)
                .unwrap(),
            closed_loop.evaluate(&mut ismc[0].clone(), None)
        );
    }
}

#[test]
fn ipmc_evaluator_batches_equal_one_lane_runs() {
    let scenario = short_paper(2.0);
    let evaluator = scenario.evaluator().unwrap();
    let gains = [
        [42.02, 90.68, 0.89, 0.34, 0.0013],
        [22.76, 48.87, 0.0744, 0.1, 0.001],
    ];
    let mut controllers: Vec<AnyController> = gains
        .iter()
        .map(|g| evaluator.controller(g).unwrap())
        .collect();
    let batch = evaluator.evaluate_lockstep(&mut controllers, &[]);
    for (g, run) in gains.iter().zip(&batch) {
        assert_eq!(&evaluator.evaluate(g, None).unwrap(), run);
    }
}

/// The run of the pendulum's state-feedback ISMC ([`scenarios::StateIsmc`], the scenario's
/// gains) on `scenario`, with its samples.
fn pendulum_ismc_run(scenario: &Scenario) -> (Run, Vec<Sample<[f64; 2]>>) {
    let closed_loop = scenario
        .closed_loop_of::<scenarios::PendulumParameters>()
        .unwrap();
    let controller = scenario
        .evaluator_of::<scenarios::PendulumParameters>()
        .unwrap()
        .controller(&scenario.controller.gains)
        .unwrap();
    let scenarios::PendulumController::Ismc(mut ismc) = controller else {
        panic!("the pendulum scenario's controller is its ISMC, got {controller:?}")
    };
    let mut samples = Vec::new();
    let run = closed_loop.run(&mut ismc, None, &mut samples);
    (run, samples)
}

/// The bits of a run's scalar metrics.
fn metric_bits(run: &Run) -> [u64; 7] {
    let m = &run.metrics;
    [
        m.ise,
        m.iae,
        m.itae,
        m.itse,
        m.control_variation,
        m.peak_control,
        m.overshoot,
    ]
    .map(f64::to_bits)
}

#[test]
fn state_noise_reaches_the_pendulums_state_feedback_ismc_seeded_and_reproducible_bit_for_bit() {
    // `[sensor] state_noise` in TOML: σ_x on θ [rad] and θ̇ [rad/s], no output noise.
    let text = format!(
        "{}\n[sensor]\nstate_noise = 0.01\nseed = 3\n",
        include_str!("../scenarios/pendulum.toml")
    );
    let mut noisy = Scenario::from_toml_str(&text, "noisy.toml").unwrap();
    assert_eq!(
        noisy.sensor,
        Sensor {
            state_noise: 0.01,
            seed: 3,
            ..Sensor::IDEAL
        }
    );
    noisy.simulation.horizon = 2.0;
    let mut quiet = noisy.clone();
    quiet.sensor = Sensor::IDEAL;
    let (clean, clean_samples) = pendulum_ismc_run(&quiet);
    let (run, samples) = pendulum_ismc_run(&noisy);
    assert_eq!(clean.outcome, Outcome::Completed);
    assert_eq!(run.outcome, Outcome::Completed);
    // The ISMC reads only the state, so the run differs only because the noise reaches it.
    assert_ne!(metric_bits(&run), metric_bits(&clean));
    assert_ne!(
        samples[0].command.to_bits(),
        clean_samples[0].command.to_bits()
    );
    // The output is not touched, and the samples and metrics are on the true output and state.
    for s in &samples {
        assert_eq!(s.measured.to_bits(), s.output.to_bits());
        assert_eq!(s.output.to_bits(), s.state[0].to_bits());
    }
    // The same seed: the same run, bit for bit, from a freshly built loop.
    let (again, again_samples) = pendulum_ismc_run(&noisy);
    assert_eq!(metric_bits(&again), metric_bits(&run));
    assert_eq!(
        again_samples
            .iter()
            .map(|s| s.input.to_bits())
            .collect::<Vec<_>>(),
        samples
            .iter()
            .map(|s| s.input.to_bits())
            .collect::<Vec<_>>()
    );
    // Another seed: another run.
    let mut reseeded = noisy.clone();
    reseeded.sensor.seed = 4;
    let (other, _) = pendulum_ismc_run(&reseeded);
    assert_eq!(other.outcome, Outcome::Completed);
    assert_ne!(metric_bits(&other), metric_bits(&run));
    // One lane alone equals the batch with the state noise on (the stages' kernel instance).
    let closed_loop = noisy
        .closed_loop_of::<scenarios::PendulumParameters>()
        .unwrap();
    assert_one_lane_equals_batch(&closed_loop, &pendulum_controllers(&noisy), "state noise");
    // A sensor without state noise prints as before the field existed (fingerprints hash it).
    assert!(
        format!("{quiet:?}").contains("sensor: Sensor { noise: 0.0, quantization: 0.0, seed: 0 }"),
        "{quiet:?}"
    );
    assert!(format!("{noisy:?}").contains("seed: 3, state_noise: 0.01 }"));
}
