//! Bad input gives a typed error that names the offending value and says how to fix it:
//! the simulation grid, the PID and PI-RRCF gains and filters, and scenario files
//! (unknown key, wrong type, missing field: the message names the key and its line).
//! (The TOML error texts themselves are unit tests in `src/scenario.rs`.)

use scenarios::{
    ControllerConfig, ControllerKind, PiGains, PidGains, Realization, Scenario, ScenarioError,
    SimulationConfig,
};

const NOT_POSITIVE: [f64; 6] = [0.0, -0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

fn grid(ts: f64, horizon: f64, substeps: u32) -> SimulationConfig {
    SimulationConfig {
        ts,
        horizon,
        substeps,
    }
}

#[test]
fn a_bad_control_period_is_named_with_a_fix() {
    for ts in NOT_POSITIVE {
        let e = grid(ts, 1.0, 1).periods().unwrap_err();
        assert!(matches!(e, ScenarioError::InvalidPeriod(v) if v.to_bits() == ts.to_bits()));
        assert_eq!(
            e.to_string(),
            format!(
                "control period ts must be positive and finite (seconds), got {ts}; give the \
                 sampling period of your controller"
            )
        );
    }
}

#[test]
fn a_bad_horizon_is_named_with_a_fix() {
    // Not positive and finite, shorter than half a period (0 periods), or beyond 2³² periods.
    for horizon in NOT_POSITIVE.into_iter().chain([4e-4, 1e9]) {
        let e = grid(1e-3, horizon, 1).periods().unwrap_err();
        assert!(matches!(e, ScenarioError::InvalidHorizon(v) if v.to_bits() == horizon.to_bits()));
        assert_eq!(
            e.to_string(),
            format!(
                "simulation horizon must be positive, finite and at least one control period \
                 (seconds), got {horizon}, and horizon/ts at most 2^32 periods"
            )
        );
    }
}

#[test]
fn zero_substeps_are_refused() {
    let e = grid(1e-3, 1.0, 0).periods().unwrap_err();
    assert_eq!(e, ScenarioError::InvalidSubsteps(0));
    assert_eq!(
        e.to_string(),
        "substeps (RK4 steps per control period) must be at least 1, got 0; use more for a \
         plant faster than the control period"
    );
    // The grid of a scenario is checked when it is loaded, not when it runs.
    let text = Scenario::paper_toml().replacen("substeps = 1", "substeps = 0", 1);
    assert_ne!(text, Scenario::paper_toml());
    assert_eq!(
        Scenario::from_toml_str(&text, "t"),
        Err(ScenarioError::InvalidSubsteps(0))
    );
}

#[test]
fn pid_and_pi_gains_are_named() {
    let names = ["proportional_gain", "integral_gain", "derivative_gain"];
    for bad in [-1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (i, name) in names.into_iter().enumerate() {
            let mut g = [1.0, 2.0, 0.01];
            g[i] = bad;
            let e = PidGains::from_slice(&g).unwrap_err();
            assert!(
                matches!(e, ScenarioError::InvalidGain { controller: "pid", name: n, value } if n == name && value.to_bits() == bad.to_bits())
            );
            assert_eq!(
                e.to_string(),
                format!(
                    "pid gain `{name}` must be finite and >= 0, got {bad}; give a non-negative number"
                )
            );
            if i < 2 {
                let e = PiGains::from_slice(&g[..2]).unwrap_err();
                assert!(
                    matches!(e, ScenarioError::InvalidGain { controller: "pi-rrcf", name: n, .. } if n == name)
                );
            }
        }
    }
    // The count, with the order the gains go in.
    for (kind, gains, message) in [
        (
            ControllerKind::Pid,
            vec![1.0, 2.0],
            "pid takes 3 gains (Kp, Ki, Kd), got 2",
        ),
        (
            ControllerKind::PiRrcf,
            vec![1.0; 3],
            "pi-rrcf takes 2 gains (Kp, Ki), got 3",
        ),
    ] {
        let e = ControllerConfig::new(kind, gains)
            .build(ipmc_plant::Plant::default())
            .unwrap_err();
        assert!(matches!(e, ScenarioError::WrongGainCount { .. }));
        assert_eq!(e.to_string(), message);
    }
    let e = ControllerConfig::new(ControllerKind::IsmcRrcf, vec![1.0; 4])
        .build(ipmc_plant::Plant::default())
        .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("expected 5 gains in the order k, ξ, μ, c, δ")
    );
}

#[test]
fn filter_time_constants_are_named() {
    for tau in NOT_POSITIVE {
        let e = Realization::measured(tau).unwrap_err();
        assert!(matches!(
            e,
            ScenarioError::InvalidTimeConstant { name: "tau", .. }
        ));
        assert_eq!(
            e.to_string(),
            format!(
                "filter time constant `tau` must be positive and finite (seconds), got {tau}; \
                 the defaults are tau = 0.05 and derivative_filter = 0.01"
            )
        );
        let pid = scenarios::Pid::new(PidGains::new(1.0, 1.0, 0.0).unwrap());
        assert!(matches!(
            pid.with_derivative_filter(tau),
            Err(ScenarioError::InvalidTimeConstant {
                name: "derivative_filter",
                ..
            })
        ));
    }
}

/// A scenario file with one edit, loaded from disk: the error names the file, the key and
/// its line.
fn load_edited(from: &str, to: &str) -> (String, usize) {
    let text = Scenario::paper_toml().replacen(from, to, 1);
    assert_ne!(text, Scenario::paper_toml(), "`{from}` not in paper.toml");
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("validation-toml");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("edited.toml");
    std::fs::write(&path, &text).unwrap();
    let e = Scenario::load(&path).unwrap_err();
    assert!(matches!(e, ScenarioError::Toml { .. }), "{e:?}");
    let message = e.to_string();
    assert!(
        message.starts_with(&format!("scenario {}: line ", path.display())),
        "{message}"
    );
    let line = message
        .split("line ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    (message, line)
}

fn line_of(needle: &str, in_text: &str) -> usize {
    in_text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn scenario_files_name_the_key_and_line() {
    let paper = Scenario::paper_toml();
    // An unknown key (a typo).
    let (message, line) = load_edited("horizon = 50.0", "horizn = 50.0");
    assert!(message.contains("unknown field `horizn`"), "{message}");
    assert_eq!(line, line_of("horizon = 50.0", paper));
    // A wrong type.
    let (message, line) = load_edited("horizon = 50.0", "horizon = \"long\"");
    assert!(
        message.contains("invalid type") && message.contains("horizon"),
        "{message}"
    );
    assert_eq!(line, line_of("horizon = 50.0", paper));
    // A missing field: the table it belongs to is named.
    let (message, _) = load_edited("ts = 0.001", "");
    assert!(message.contains("missing field `ts`"), "{message}");
}

#[test]
fn a_closed_loop_refuses_a_waveform_its_own_validate_rejects() {
    let plant = ipmc_plant::Plant::default();
    let config = grid(1e-3, 1.0, 1);
    let decreasing = scenarios::Waveform {
        steps: vec![[0.5, 0.1], [0.2, 0.3]],
        ..scenarios::Waveform::default()
    };
    let expected = decreasing.validate().unwrap_err();
    assert_eq!(
        expected,
        ScenarioError::InvalidWaveform {
            field: "steps",
            index: 1,
            value: 0.2,
            reason: "times must increase strictly from row to row",
        }
    );
    let as_reference = scenarios::ClosedLoop::new(
        scenarios::TruePlant::exact(plant),
        decreasing.clone(),
        scenarios::Waveform::default(),
        config,
    );
    assert_eq!(as_reference.err(), Some(expected.clone()));
    let as_disturbance = scenarios::ClosedLoop::new(
        scenarios::TruePlant::exact(plant),
        scenarios::Waveform::paper_reference(),
        decreasing,
        config,
    );
    assert_eq!(as_disturbance.err(), Some(expected));
    // A valid pair still builds.
    assert!(
        scenarios::ClosedLoop::new(
            scenarios::TruePlant::exact(plant),
            scenarios::Waveform::paper_reference(),
            scenarios::Waveform::paper_disturbance(),
            config,
        )
        .is_ok()
    );
}
