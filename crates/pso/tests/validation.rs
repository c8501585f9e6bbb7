//! Every configuration error, its payload and its message.

use pso::{Config, Inertia, Pso, PsoError};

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

#[test]
fn eq_15_tolerance_is_relative_and_tight() {
    // Exactly on the boundary (2.8 = 2(1 + 0.4)) and within 1e-12 relative: accepted.
    let limit = 2.0 * (1.0 + 0.4);
    let inside = base()
        .individual_acceleration(1.4)
        .social_acceleration(1.4 + 1e-13 * limit);
    assert!(inside.build().is_ok());
    // Beyond it: refused, with the margin to remove.
    let (err, message) = error(
        base()
            .individual_acceleration(1.4)
            .social_acceleration(1.4 + 1e-9),
    );
    let PsoError::Unstable { excess, .. } = err else {
        panic!("{err:?}")
    };
    approx::assert_relative_eq!(excess, 1e-9, max_relative = 1e-3);
    assert!(message.starts_with(
        "unstable PSO (Eq. 15 at r1 = r2 = 1, w = w_min): C1 + C2 = 2.800000001 exceeds \
         2(1 + w_min) = 2.8 by"
    ));
    // The worst case uses w_min, whatever w_max is.
    let config = base()
        .inertia(Inertia::Linear { max: 1.0, min: 0.4 })
        .build()
        .unwrap();
    assert!(config.stability_margin().abs() < 1e-12);
}

#[test]
fn ranges_that_overflow_eq_11_are_refused() {
    // Finite bounds whose range (times C1 = 1.4) exceeds f64: Eq. (11) would sample
    // lower + ∞·u and compute ∞ − ∞ = NaN positions.
    let (err, message) =
        error(Config::builder([(0.0, 1.0), (-f64::MAX, f64::MAX)]).velocity_max([0.1, 1.0]));
    assert_eq!(
        err,
        PsoError::RangeOverflow {
            dimension: 1,
            lower: -f64::MAX,
            upper: f64::MAX
        }
    );
    assert!(
        message.starts_with("bound of dimension 1 spans too much")
            && message.ends_with("rescale this dimension (for example search its logarithm)"),
        "{message}"
    );
    // A range of f64::MAX overflows only through C1 = 1.4 > 1.
    let (err, _) = error(Config::builder([(0.0, f64::MAX)]));
    assert!(matches!(err, PsoError::RangeOverflow { dimension: 0, .. }));
    let ok = Config::builder([(0.0, f64::MAX / 2.0)]).build().unwrap();
    let result = Pso::new(ok).minimize(&|x: &[f64]| x[0] / f64::MAX).unwrap();
    assert!(result.best_position[0].is_finite() && result.best_fitness.is_finite());
}

#[test]
fn swarms_too_large_to_allocate_are_refused() {
    let (err, message) = error(Config::builder([(0.0, 1.0); 3]).swarm_size(usize::MAX / 2));
    assert_eq!(
        err,
        PsoError::SwarmTooLarge {
            swarm_size: usize::MAX / 2,
            dimension: 3
        }
    );
    assert!(message.contains("use a smaller swarm or fewer dimensions"));
    // A batch larger than the swarm is one batch, not an overflow of batch · l.
    let config = Config::builder([(0.0, 1.0); 3])
        .swarm_size(3)
        .max_generations(2)
        .batch_size(usize::MAX)
        .build()
        .unwrap();
    let result = Pso::new(config).minimize(&|x: &[f64]| x[0]).unwrap();
    assert_eq!(result.evaluations, 9);
}

#[test]
fn every_message_names_the_value_and_a_fix() {
    let cases: Vec<(pso::ConfigBuilder, &str)> = vec![
        (
            Config::builder(Vec::new()),
            "give at least one (lower, upper) bound",
        ),
        (
            Config::builder([(f64::NAN, 1.0)]),
            "is not finite ([NaN, 1]): give finite lower and upper values",
        ),
        (
            Config::builder([(2.0, 1.0)]),
            "swap them, or remove the dimension",
        ),
        (
            base().swarm_size(0),
            "the swarm size m is 0: use at least 1 particle",
        ),
        (
            base().max_generations(0),
            "generations G_max is 0: use at least 1",
        ),
        (base().batch_size(0), "use at least 1 (default 4)"),
        (
            base().inertia(Inertia::Constant(1.5)),
            "inertia weight w = 1.5 is outside (0, 1]: choose a value in (0, 1]",
        ),
        (
            base().inertia(Inertia::Linear { max: 0.3, min: 0.5 }),
            "w_min = 0.5 > w_max = 0.3; swap them",
        ),
        (
            base().individual_acceleration(f64::NAN),
            "C1 = NaN is negative or not finite: use a finite value >= 0",
        ),
        (
            base().velocity_max([1.0, f64::INFINITY]),
            "velocity bound of dimension 1 is inf: use a finite value > 0",
        ),
        (
            base().velocity_fraction(f64::NAN),
            "velocity fraction NaN is not a finite value > 0",
        ),
        (
            base().velocity_max([1.0; 3]),
            "3 velocity bounds given for 2 dimensions",
        ),
        (
            base().target_fitness(f64::NAN),
            "the target fitness is NaN: give a number",
        ),
        (
            base().stall(3, f64::INFINITY),
            "stall rule (3 generations, tolerance inf) is invalid",
        ),
    ];
    for (builder, expected) in cases {
        let message = builder.build().unwrap_err().to_string();
        assert!(message.contains(expected), "{message:?} lacks {expected:?}");
    }
}
