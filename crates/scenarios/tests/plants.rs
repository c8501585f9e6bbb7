//! The second plant through the whole toolkit: `scenarios/pendulum.toml` parses to its pinned
//! values, a controller the plant does not take is refused with a typed error, and a seeded
//! tuning and a Monte Carlo run on it give pinned results.

use scenarios::{
    ControllerConfig, ControllerKind, Criterion, MonteCarlo, Outcome, PendulumParameters,
    PlantConfig, PlantKind, Scenario, ScenarioError, TuneSettings, Waveform, tune,
};

const PENDULUM_TOML: &str = include_str!("../scenarios/pendulum.toml");

fn pendulum() -> Scenario {
    Scenario::from_toml_str(PENDULUM_TOML, "pendulum.toml").unwrap()
}

#[test]
fn pendulum_toml_is_the_pinned_scenario() {
    let sc = pendulum();
    assert_eq!(sc.plant.kind(), PlantKind::Pendulum);
    assert_eq!(
        sc.plant,
        PlantConfig::Pendulum(PendulumParameters {
            gravity_over_length: 9.81,
            damping: 0.1,
            inertia: 1.0,
            initial_angle: 0.0,
            initial_rate: 0.0,
        })
    );
    assert_eq!(
        sc.plant,
        PlantConfig::Pendulum(PendulumParameters::default())
    );
    assert_eq!(sc.simulation.ts, 1e-3);
    assert_eq!(sc.simulation.horizon, 4.0);
    assert_eq!(
        sc.reference,
        Waveform {
            steps: vec![[0.0, 0.5], [2.0, 1.0]],
            ..Waveform::default()
        }
    );
    assert!(sc.disturbed);
    assert_eq!((sc.actuator.lower, sc.actuator.upper), (-20.0, 20.0));
    assert_eq!(sc.controller.kind, ControllerKind::Ismc);
    assert_eq!(sc.controller.gains, [10.0, 2.0, 0.5, 10.0, 20.0]);
    let set = sc.uncertainty_set.as_ref().unwrap();
    assert_eq!((set.samples(), set.seed()), (16, 1));
    let names: Vec<&str> = set.relative().keys().map(String::as_str).collect();
    assert_eq!(names, ["damping", "gravity_over_length", "inertia"]);
    // The plant prints as its parameters (run and checkpoint fingerprints hash this).
    assert!(format!("{:?}", sc.plant).starts_with("PendulumParameters { "));
    assert!(format!("{:?}", Scenario::paper().plant).starts_with("Parameters { length: "));
    // The IPMC files still parse to the IPMC with Table 1.
    assert_eq!(
        Scenario::paper().plant,
        PlantConfig::Ipmc(ipmc_plant::Parameters::default())
    );
}

#[test]
fn pendulum_keys_are_checked_with_their_line() {
    let bad = PENDULUM_TOML.replacen("damping = 0.1", "dampin = 0.1", 1);
    let e = Scenario::from_toml_str(&bad, "p.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown plant parameter `dampin`"), "{e}");
    assert!(e.contains("line 14, "), "{e}");
    assert!(e.contains("gravity_over_length, damping, inertia"), "{e}");
    // An IPMC parameter is not the pendulum's, and the kind must be registered.
    let bad = PENDULUM_TOML.replacen("damping = 0.1", "width = 0.1", 1);
    assert!(Scenario::from_toml_str(&bad, "p.toml").is_err());
    let bad = PENDULUM_TOML.replacen("kind = \"pendulum\"", "kind = \"cartpole\"", 1);
    let e = Scenario::from_toml_str(&bad, "p.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown plant kind \"cartpole\"; the plants are: ipmc, pendulum"),
        "{e}"
    );
    let bad = PENDULUM_TOML.replacen(
        "damping = { distribution",
        "youngs_modulus = { distribution",
        1,
    );
    let e = Scenario::from_toml_str(&bad, "p.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown parameter `youngs_modulus`"), "{e}");
    // ΔN of Eq. 19 is the IPMC's.
    let with_output = PENDULUM_TOML.replacen(
        "[uncertainty.relative]",
        "[uncertainty]\noutput = 0.05\n[uncertainty.relative]",
        1,
    );
    assert!(matches!(
        Scenario::from_toml_str(&with_output, "p.toml"),
        Err(ScenarioError::NotForPlant {
            plant: "pendulum",
            ..
        })
    ));
    let mut negative = pendulum();
    if let PlantConfig::Pendulum(p) = &mut negative.plant {
        p.inertia = -1.0;
    }
    assert!(matches!(
        negative.validate(),
        Err(ScenarioError::InvalidPlantParameter {
            name: "inertia",
            ..
        })
    ));
}

#[test]
fn a_controller_the_plant_does_not_take_is_refused() {
    for kind in [ControllerKind::IsmcRrcf, ControllerKind::PiRrcf] {
        let mut sc = pendulum();
        sc.controller =
            ControllerConfig::new(kind, kind.search_bounds().iter().map(|b| b.upper).collect());
        let e = sc.validate().unwrap_err();
        assert_eq!(
            e,
            ScenarioError::WrongController {
                controller: kind.name(),
                plant: "pendulum",
                takes: "ismc, pid".to_owned(),
            }
        );
        assert!(e.to_string().contains("that plant takes: ismc, pid"), "{e}");
    }
    let mut ipmc = Scenario::paper();
    ipmc.controller = ControllerConfig::new(ControllerKind::Ismc, vec![1.0; 5]);
    assert!(matches!(
        ipmc.validate(),
        Err(ScenarioError::WrongController { plant: "ipmc", .. })
    ));
    // The IPMC-only entry points say so.
    assert!(matches!(
        pendulum().evaluator(),
        Err(ScenarioError::NotForPlant {
            plant: "pendulum",
            ..
        })
    ));
    assert_eq!(
        PlantKind::Pendulum.controllers(),
        [ControllerKind::Ismc, ControllerKind::Pid]
    );
}

#[test]
fn the_pendulum_scenario_tracks_its_reference() {
    let sc = pendulum();
    let evaluator = sc.evaluator_of::<PendulumParameters>().unwrap();
    let mut samples = Vec::new();
    let run = evaluator.run(&sc.controller.gains, &mut samples).unwrap();
    assert_eq!(run.outcome, Outcome::Completed);
    assert_eq!(samples.len(), 4000);
    let last = samples.last().unwrap();
    assert!(last.error.abs() < 1e-2, "final error {}", last.error);
    assert!(samples.iter().all(|s| s.input.abs() <= 20.0));
    assert_eq!(sc.evaluate(&sc.controller.gains, None).unwrap(), run);
    // PID on the same plant, through the same scenario.
    let mut pid = sc.clone();
    pid.controller = ControllerConfig::new(ControllerKind::Pid, vec![100.0, 50.0, 10.0]);
    let pid_run = pid.evaluate(&pid.controller.gains, None).unwrap();
    assert_eq!(pid_run.outcome, Outcome::Completed);
    // The pendulum's PID honours `anti_windup` too: with a high integral gain its integral
    // winds up against the ±20 N·m limit unless conditioned.
    pid.controller.gains = vec![100.0, 2000.0, 10.0];
    pid.controller.anti_windup = Some(false);
    let wound = pid.evaluate(&pid.controller.gains, None).unwrap();
    pid.controller.anti_windup = None;
    let conditioned = pid.evaluate(&pid.controller.gains, None).unwrap();
    assert_ne!(
        wound.metrics, conditioned.metrics,
        "anti_windup reaches the PID"
    );
    assert!(conditioned.metrics.overshoot < wound.metrics.overshoot);
}

#[test]
fn a_short_seeded_pendulum_tuning_is_pinned() {
    let mut sc = pendulum();
    sc.simulation.horizon = 0.5;
    let settings = TuneSettings {
        particles: 6,
        generations: 3,
        batch_size: 3,
        ..TuneSettings::default()
    };
    let result = tune(&sc, &sc.controller, &settings, &mut ()).unwrap();
    assert_eq!(result.controller, Some(ControllerKind::Ismc));
    assert_eq!(result.criterion, Criterion::Ise);
    assert_eq!(result.evaluations, 24);
    let bits: Vec<u64> = result.gains.iter().map(|g| g.to_bits()).collect();
    assert_eq!(
        (bits, result.fitness.to_bits()),
        (
            vec![
                4_629_903_211_650_717_660, // 33.440943107750826
                4_620_785_046_001_943_837, // 8.163119863953904
                4_611_854_667_676_362_659, // 2.0748953117190054
                4_627_526_074_019_609_914, // 24.275182175447505
                4_633_278_812_839_434_595, // 57.4260321424106
            ],
            4_584_468_913_784_899_716 // ISE 3.0571699257116794e-2
        ),
        "gains {:?}, fitness {:e}",
        result.gains,
        result.fitness
    );
    // Without early abandon: the same result, more work.
    let full = tune(
        &sc,
        &sc.controller,
        &TuneSettings {
            early_abandon: false,
            ..settings
        },
        &mut (),
    )
    .unwrap();
    assert_eq!(full.gains, result.gains);
    assert_eq!(full.fitness, result.fitness);
}

#[test]
fn monte_carlo_runs_over_the_pendulum_set() {
    let mut sc = pendulum();
    sc.simulation.horizon = 0.5;
    let set = sc.uncertainty_set.clone().unwrap().with_samples(4).unwrap();
    let mc = MonteCarlo::new(&sc, &set).unwrap();
    let (records, summary) = mc.run_all().unwrap();
    assert_eq!(records.len(), 4);
    assert_eq!(summary.completed, 4);
    // Every sample is its own plant; sample i is a pure function of (seed, i).
    assert_ne!(records[0].ise, records[1].ise);
    assert_eq!(mc.sample(2).unwrap(), records[2]);
    assert_eq!(records[0].relative.len(), 3);
    // Robust tuning stays the IPMC's and says what to do instead.
    let e =
        scenarios::RobustFitness::new(&sc, &set, scenarios::Objective::Worst, 1.0, Criterion::Ise)
            .unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::NotForPlant {
                what: "robust tuning",
                ..
            }
        ),
        "{e}"
    );
}
