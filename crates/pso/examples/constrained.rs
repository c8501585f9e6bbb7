//! The constrained preset against the defaults on three standard benchmarks with known optima:
//! the welded beam, the continuous pressure vessel and CEC 2006 g06 (definitions and sources in
//! `tests/problems.rs`, shared with the test suite).
//!
//! Each problem runs over the seeds 1..=10 with the same budget: a swarm of `m = 30` and
//! `G_max = 999`, so 30 × 1000 swarm evaluations per run (generation 0, then 999 updates),
//! first with [`Config::builder`]'s defaults (Deb's rules), then with [`Config::constrained`]
//! (a wider velocity limit, reflection at the bounds, violation scaling, the ε-constrained
//! method and a COBYLA polish, whose evaluations are added and reported). The table gives the median and the best of the best feasible costs over
//! the seeds, the runs whose best is feasible, and the runs within 1e-6 (relative) of the
//! known optimum.
//!
//! Run with `cargo run --release -p ismc-rrcf-pso --example constrained`. The whole CEC 2006
//! suite, against scipy's differential evolution, is `cargo xtask swarm`.

#![allow(clippy::print_stdout, clippy::unwrap_used)]

use pso::{Config, ConfigBuilder, Pso};

#[path = "../tests/problems.rs"]
#[allow(dead_code)]
mod problems;

/// Swarm size `m`.
const SWARM: usize = 30;
/// `G_max`: generations after generation 0.
const GENERATIONS: usize = 999;
/// Seeds 1..=SEEDS.
const SEEDS: u64 = 10;

/// A named way to start a configuration from the bounds.
type Preset = fn(Vec<(f64, f64)>) -> ConfigBuilder;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("m = {SWARM}, G_max = {GENERATIONS}, seeds 1..={SEEDS}\n");
    println!(
        "| problem | known optimum | setting | median | best | feasible | within 1e-6 | mean evaluations |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---:|");
    for problem in problems::PROBLEMS {
        let settings: [(&str, Preset); 2] = [
            ("defaults", |b| Config::builder(b)),
            ("constrained preset", |b| Config::constrained(b)),
        ];
        for (name, builder) in settings {
            let mut costs = Vec::new();
            let mut evaluations = 0;
            for seed in 1..=SEEDS {
                let config = builder(problem.bounds.to_vec())
                    .swarm_size(SWARM)
                    .max_generations(GENERATIONS)
                    .seed(seed)
                    .build()?;
                let result = Pso::new(config).minimize(&problem)?;
                evaluations += result.evaluations;
                if result.best_feasible {
                    costs.push(result.best_fitness);
                }
            }
            costs.sort_by(f64::total_cmp);
            let feasible = costs.len();
            let median = match feasible {
                0 => f64::NAN,
                n if n % 2 == 1 => costs[n / 2],
                n => 0.5 * (costs[n / 2 - 1] + costs[n / 2]),
            };
            let best = costs.first().copied().unwrap_or(f64::NAN);
            let within = costs
                .iter()
                .filter(|c| (*c - problem.optimum).abs() <= 1e-6 * problem.optimum.abs())
                .count();
            println!(
                "| {} | {} | {name} | {median:.9} | {best:.9} | {feasible}/{SEEDS} | {within}/{SEEDS} | {} |",
                problem.name,
                problem.optimum,
                evaluations / SEEDS as usize
            );
        }
    }
    Ok(())
}
