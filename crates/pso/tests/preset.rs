//! The constrained preset (`Config::constrained`): the generation count, equality constraints,
//! the ε level, violation scaling and the polish; reproducibility on any thread count.

use pso::{Config, EpsilonLevel, Fitness, Problem, Pso, PsoError, Recorder};

use crate::problems::{G06, PRESSURE_VESSEL, WELDED_BEAM};

fn preset(bounds: &[(f64, f64)], seed: u64) -> Config {
    Config::constrained(bounds.iter().copied())
        .swarm_size(30)
        .max_generations(999)
        .seed(seed)
        .build()
        .unwrap()
}

fn within(cost: f64, optimum: f64) -> bool {
    (cost - optimum).abs() <= 1e-6 * optimum.abs()
}

#[test]
fn generation_count_is_generation_zero_plus_g_max() {
    for (m, g_max) in [(1, 1), (7, 3), (30, 999)] {
        let config = Config::builder([(-1.0, 1.0)])
            .swarm_size(m)
            .max_generations(g_max)
            .build()
            .unwrap();
        assert_eq!(config.evaluation_budget(), m * (g_max + 1));
        let mut history = Recorder::new();
        let result = Pso::new(config.clone())
            .run(&|x: &[f64]| x[0] * x[0], &mut history)
            .unwrap();
        assert_eq!(result.generations, g_max);
        assert_eq!(result.evaluations, config.evaluation_budget());
        assert_eq!(history.records().len(), g_max + 1);
        assert_eq!(history.records()[0].generation, 0);
    }
    // With the polish: the swarm's evaluations plus the polish's, within the budget.
    let config = preset(WELDED_BEAM.bounds, 1);
    let result = Pso::new(config.clone()).minimize(&WELDED_BEAM).unwrap();
    assert!(result.polish_evaluations > 0);
    assert_eq!(result.evaluations, 30 * 1000 + result.polish_evaluations);
    assert!(result.evaluations <= config.evaluation_budget());
}

#[test]
fn preset_reaches_the_known_optima_to_1e_6() {
    for problem in [WELDED_BEAM, PRESSURE_VESSEL, G06] {
        let result = Pso::new(preset(problem.bounds, 1))
            .minimize(&problem)
            .unwrap();
        assert!(result.best_feasible, "{}", problem.name);
        assert!(
            within(result.best_fitness, problem.optimum),
            "{}: {} against {}",
            problem.name,
            result.best_fitness,
            problem.optimum
        );
    }
}

#[test]
fn preset_results_are_pinned_and_thread_count_free() {
    // Seeded exact-value regression of the preset (violation scaling, ε level, polish).
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Pso::new(preset(G06.bounds, 3)).minimize(&G06).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert!(one.best_feasible);
    assert_eq!(
        one.best_fitness.to_bits(),
        PINNED_G06_SEED_3,
        "{}",
        one.best_fitness
    );
}

/// `best_fitness` of `preset_results_are_pinned_and_thread_count_free`.
const PINNED_G06_SEED_3: u64 = 13887748646845011423;

#[test]
fn equality_constraints_hold_within_their_tolerance() {
    // CEC 2006 g11: minimize x0² + (x1 − 1)² on x1 = x0²; f* = 0.7499 with |h| <= 1e-4.
    let g11 = Problem::new(|x: &[f64]| x[0] * x[0] + (x[1] - 1.0) * (x[1] - 1.0))
        .equality(|x: &[f64]| x[1] - x[0] * x[0]);
    assert_eq!((g11.constraint_count(), g11.equality_count()), (1, 1));
    let result = Pso::new(preset(&[(-1.0, 1.0), (-1.0, 1.0)], 2))
        .minimize(&g11)
        .unwrap();
    assert!(result.best_feasible);
    assert!(result.best_constraints[0].abs() <= 1e-4);
    assert!(
        within(result.best_fitness, 0.7499),
        "{}",
        result.best_fitness
    );
    // A tighter tolerance moves the optimum towards the exact 0.75.
    let tight = Config::constrained([(-1.0, 1.0), (-1.0, 1.0)])
        .swarm_size(30)
        .max_generations(999)
        .seed(2)
        .equality_tolerance(1e-8)
        .build()
        .unwrap();
    let result = Pso::new(tight).minimize(&g11).unwrap();
    assert!(result.best_feasible && result.best_constraints[0].abs() <= 1e-8);
    assert!(
        (result.best_fitness - 0.75).abs() < 1e-6,
        "{}",
        result.best_fitness
    );
}

#[test]
fn scaling_and_epsilon_change_the_ranking_not_the_unconstrained_run() {
    // An unconstrained fitness runs bit-identically under the preset's ranking settings.
    let rastrigin = |x: &[f64]| {
        x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos() + 10.0)
            .sum::<f64>()
    };
    let bounds = vec![(-5.12, 5.12); 4];
    let plain = Config::builder(bounds.clone()).seed(5).build().unwrap();
    let ranked = Config::builder(bounds)
        .seed(5)
        .violation_scaling(true)
        .epsilon_level(EpsilonLevel::CONSTRAINED)
        .build()
        .unwrap();
    assert_eq!(
        Pso::new(plain).minimize(&rastrigin).unwrap(),
        Pso::new(ranked).minimize(&rastrigin).unwrap()
    );
}

#[test]
fn invalid_constraint_settings_are_typed_errors() {
    let level = EpsilonLevel {
        theta: 0.0,
        ..EpsilonLevel::CONSTRAINED
    };
    assert!(matches!(
        Config::builder([(0.0, 1.0)]).epsilon_level(level).build(),
        Err(PsoError::InvalidEpsilonLevel { .. })
    ));
    for tolerance in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            Config::builder([(0.0, 1.0)])
                .equality_tolerance(tolerance)
                .build(),
            Err(PsoError::InvalidEqualityTolerance { .. })
        ));
    }
    /// Declares more equalities than constraints.
    struct Bad;
    impl Fitness for Bad {
        type Error = std::convert::Infallible;
        fn cost(&self, x: &[f64]) -> Result<f64, Self::Error> {
            Ok(x[0])
        }
        fn constraint_count(&self) -> usize {
            1
        }
        fn equality_count(&self) -> usize {
            2
        }
    }
    let error = Pso::new(Config::builder([(0.0, 1.0)]).build().unwrap())
        .minimize(&Bad)
        .unwrap_err();
    assert_eq!(
        error,
        PsoError::EqualityCount {
            equalities: 2,
            constraints: 1
        }
    );
    assert!(error.to_string().contains("equality_count"));
}
