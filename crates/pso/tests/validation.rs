//! Every configuration error, its payload and its message.

use pso::{Config, Inertia, PsoError};

fn error(builder: pso::ConfigBuilder) -> (PsoError, String) {
    let err = builder.build().unwrap_err();
    let message = err.to_string();
    (err, message)
}

fn base() -> pso::ConfigBuilder {
    Config::builder([(1.0, 60.0), (0.01, 1.0)])
}

#[test]
fn the_paper_setting_passes_on_the_eq_15_boundary() {
    let config = Config::paper([
        (1.0, 60.0),
        (1.0, 100.0),
        (0.01, 1.0),
        (0.1, 20.0),
        (0.001, 0.01),
    ])
    .unwrap();
    assert!(config.stability_margin().abs() < 1e-12);
    assert_eq!(config.dimension(), 5);
    // SPEC §5: 20 + 200·20 = 4 020 fitness evaluations.
    let result = pso::Pso::new(config).minimize(&|x: &[f64]| x[0]).unwrap();
    assert_eq!(result.evaluations, 4020);
    assert_eq!(result.generations, 200);
    assert_eq!(result.best_fitness, 1.0);
}

#[test]
fn eq_15_reports_its_margin() {
    let (err, message) = error(base().individual_acceleration(1.5).social_acceleration(1.5));
    let PsoError::Unstable { sum, limit, excess } = err else {
        panic!("{err:?}")
    };
    assert_eq!(sum, 3.0);
    approx::assert_relative_eq!(limit, 2.8);
    approx::assert_relative_eq!(excess, 0.2, epsilon = 1e-12);
    assert!(
        message.contains("Eq. 15") && message.contains("lower C1 or C2, or raise w_min"),
        "{message}"
    );
    // Raising w_min fixes it: 3.0 <= 2 (1 + 0.5).
    let fixed = base()
        .individual_acceleration(1.5)
        .social_acceleration(1.5)
        .inertia(Inertia::Linear { max: 0.9, min: 0.5 });
    assert!(fixed.build().is_ok());
    // A constant weight is its own w_min.
    let (err, _) = error(base().inertia(Inertia::Constant(0.3)));
    assert!(matches!(err, PsoError::Unstable { .. }));
}

#[test]
fn bounds_are_checked() {
    let (err, message) = error(Config::builder(Vec::new()));
    assert_eq!(err, PsoError::EmptyBounds);
    assert!(message.contains("at least one"));
    let (err, message) = error(Config::builder([(0.0, 1.0), (0.0, f64::INFINITY)]));
    assert!(matches!(
        err,
        PsoError::NonFiniteBound {
            dimension: 1,
            lower: 0.0,
            ..
        }
    ));
    assert!(message.contains("dimension 1") && message.contains("finite"));
    let (err, _) = error(Config::builder([(f64::NAN, 1.0)]));
    assert!(matches!(err, PsoError::NonFiniteBound { dimension: 0, .. }));
    let (err, message) = error(Config::builder([(2.0, 1.0)]));
    assert_eq!(
        err,
        PsoError::InvertedBound {
            dimension: 0,
            lower: 2.0,
            upper: 1.0
        }
    );
    assert!(message.contains("swap"));
    let (err, _) = error(Config::builder([(1.0, 1.0)]));
    assert!(matches!(err, PsoError::InvertedBound { .. }));
}

#[test]
fn sizes_are_checked() {
    let (err, message) = error(base().swarm_size(0));
    assert_eq!(err, PsoError::ZeroSwarm);
    assert!(message.contains("at least 1"));
    let (err, message) = error(base().max_generations(0));
    assert_eq!(err, PsoError::ZeroGenerations);
    assert!(message.contains("G_max"));
    let (err, message) = error(base().batch_size(0));
    assert_eq!(err, PsoError::ZeroBatchSize);
    assert!(message.contains("batch"));
}

#[test]
fn inertia_is_checked() {
    let (err, message) = error(base().inertia(Inertia::Linear { max: 1.2, min: 0.4 }));
    assert_eq!(
        err,
        PsoError::InertiaOutOfRange {
            name: "w_max",
            value: 1.2
        }
    );
    assert!(message.contains("(0, 1]"));
    let (err, _) = error(base().inertia(Inertia::Linear { max: 0.9, min: 0.0 }));
    assert_eq!(
        err,
        PsoError::InertiaOutOfRange {
            name: "w_min",
            value: 0.0
        }
    );
    let (err, _) = error(base().inertia(Inertia::Constant(f64::NAN)));
    assert!(matches!(err, PsoError::InertiaOutOfRange { name: "w", .. }));
    let (err, message) = error(base().inertia(Inertia::Linear { max: 0.4, min: 0.9 }));
    assert_eq!(err, PsoError::InertiaInverted { min: 0.9, max: 0.4 });
    assert!(message.contains("swap"));
    assert!(
        base()
            .inertia(Inertia::Constant(1.0))
            .social_acceleration(1.0)
            .build()
            .is_ok()
    );
}

#[test]
fn coefficients_are_checked() {
    let (err, message) = error(base().individual_acceleration(-0.1));
    assert_eq!(
        err,
        PsoError::InvalidCoefficient {
            name: "C1",
            value: -0.1
        }
    );
    assert!(message.contains(">= 0"));
    let (err, _) = error(base().social_acceleration(f64::INFINITY));
    assert!(matches!(
        err,
        PsoError::InvalidCoefficient { name: "C2", .. }
    ));
}

#[test]
fn velocity_bounds_are_checked() {
    let (err, message) = error(base().velocity_max([1.0, 0.0]));
    assert_eq!(
        err,
        PsoError::InvalidVelocityBound {
            dimension: 1,
            value: 0.0
        }
    );
    assert!(message.contains("> 0"));
    let (err, _) = error(base().velocity_max([-1.0, 1.0]));
    assert!(matches!(
        err,
        PsoError::InvalidVelocityBound { dimension: 0, .. }
    ));
    let (err, message) = error(base().velocity_max([1.0]));
    assert_eq!(
        err,
        PsoError::VelocityBoundsLength {
            expected: 2,
            found: 1
        }
    );
    assert!(message.contains("one per dimension"));
    let (err, _) = error(base().velocity_fraction(0.0));
    assert_eq!(err, PsoError::InvalidVelocityFraction { value: 0.0 });
    let config = base().velocity_max([2.0, 0.5]).build().unwrap();
    assert_eq!(config.velocity_max(), [2.0, 0.5]);
}

#[test]
fn stopping_rules_are_checked() {
    let (err, _) = error(base().target_fitness(f64::NAN));
    assert_eq!(err, PsoError::InvalidTarget);
    let (err, message) = error(base().stall(0, 1e-6));
    assert!(matches!(err, PsoError::InvalidStall { generations: 0, .. }));
    assert!(message.contains("at least 1 generation"));
    let (err, _) = error(base().stall(5, -1.0));
    assert!(matches!(err, PsoError::InvalidStall { generations: 5, .. }));
}
