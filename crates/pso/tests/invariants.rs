//! Invariants of every run: positions in bounds, |v| <= v_max, non-increasing best.

use proptest::prelude::*;
use pso::{Boundary, Config, Generation, Observer, Pso};

use crate::functions::rastrigin;

struct Checker {
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity_max: Vec<f64>,
    previous_best: f64,
    violations: Vec<String>,
}

impl Observer for Checker {
    fn observe_generation(&mut self, g: &Generation<'_>) {
        for (i, (x, v)) in g.positions().zip(g.velocities()).enumerate() {
            for d in 0..x.len() {
                if !(self.lower[d]..=self.upper[d]).contains(&x[d]) {
                    self.violations
                        .push(format!("G{} particle {i}: x[{d}] = {}", g.generation, x[d]));
                }
                if !(-self.velocity_max[d]..=self.velocity_max[d]).contains(&v[d]) {
                    self.violations
                        .push(format!("G{} particle {i}: v[{d}] = {}", g.generation, v[d]));
                }
            }
        }
        if g.best_fitness > self.previous_best {
            self.violations.push(format!(
                "G{}: best rose to {}",
                g.generation, g.best_fitness
            ));
        }
        if g.personal_best_fitness()
            .iter()
            .any(|p| *p < g.best_fitness)
        {
            self.violations.push(format!(
                "G{}: a personal best beats the global",
                g.generation
            ));
        }
        self.previous_best = g.best_fitness;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn runs_respect_bounds_and_never_lose_the_best(
        seed in any::<u64>(),
        bounds in prop::collection::vec((-10.0..10.0f64, 0.01..20.0f64), 1..4),
        swarm in 1..8usize,
        generations in 1..15usize,
        fraction in 0.05..3.0f64,
        reflect in any::<bool>(),
        batch in 1..5usize,
    ) {
        let bounds: Vec<(f64, f64)> = bounds.into_iter().map(|(lo, width)| (lo, lo + width)).collect();
        let config = Config::builder(bounds)
            .seed(seed)
            .swarm_size(swarm)
            .max_generations(generations)
            .velocity_fraction(fraction)
            .boundary(if reflect { Boundary::Reflect } else { Boundary::Clamp })
            .batch_size(batch)
            .build()
            .unwrap();
        let mut checker = Checker {
            lower: config.lower().to_vec(),
            upper: config.upper().to_vec(),
            velocity_max: config.velocity_max().to_vec(),
            previous_best: f64::INFINITY,
            violations: Vec::new(),
        };
        let result = Pso::new(config).run(&rastrigin, &mut checker).unwrap();
        prop_assert!(checker.violations.is_empty(), "{:?}", checker.violations);
        prop_assert_eq!(result.best_fitness, checker.previous_best);
        prop_assert_eq!(result.best_fitness, rastrigin(&result.best_position));
    }
}
