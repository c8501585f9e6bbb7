//! The optimizer on cheap fitness functions: 30 particles × 500 generations of the
//! 30-dimensional sphere and Rastrigin functions over `[-5.12, 5.12]`, with the default
//! settings, each run one `Pso::minimize` inside a rayon pool of 1 and of 2 threads (the
//! configuration `cargo xtask bench` times in `xtask/src/bench/functions.rs`). A third group
//! times the random stream alone: the 900 000 64-bit draws of such a run (`m · l · 2 · G_max`)
//! from 30 `ChaCha8Rng` streams, one at a time and in bulk, and the same words from pso's own
//! streams as its update draws them.
//!
//! Run with `cargo bench -p ismc-rrcf-pso --bench functions -- --quick`.

#![expect(clippy::unwrap_used, reason = "a bench's configurations are valid")]

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pso::{Config, Pso};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Dimensions, particles and generations of every run.
const DIMENSION: usize = 30;
const SWARM_SIZE: usize = 30;
const GENERATIONS: usize = 500;

/// A fitness function of the bench.
type Function = fn(&[f64]) -> f64;

/// The sphere function `Σ x_i²`.
fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// The Rastrigin function `10 l + Σ (x_i² − 10 cos 2π x_i)`.
fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
            .sum::<f64>()
}

fn functions(c: &mut Criterion) {
    let pso = Pso::new(
        Config::builder(vec![(-5.12, 5.12); DIMENSION])
            .swarm_size(SWARM_SIZE)
            .max_generations(GENERATIONS)
            .build()
            .unwrap(),
    );
    let mut group = c.benchmark_group("functions");
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let functions: [(&str, Function); 2] = [("sphere30", sphere), ("rastrigin30", rastrigin)];
        for (name, function) in functions {
            group.bench_function(format!("{name}_m30_g500_{threads}thread"), |b| {
                b.iter(|| pool.install(|| pso.minimize(&function).unwrap().best_fitness))
            });
        }
    }
    group.finish();
}

/// The draws of one run, `2 · l` per particle and generation, from streams set up as the
/// solver sets up its own.
fn stream(c: &mut Criterion) {
    let streams = || -> Vec<ChaCha8Rng> {
        (0..SWARM_SIZE as u64)
            .map(|i| {
                let mut rng = ChaCha8Rng::seed_from_u64(0);
                rng.set_stream(i);
                rng
            })
            .collect()
    };
    let mut group = c.benchmark_group("stream");
    group.bench_function("chacha8_900k_next_u64", |b| {
        b.iter(|| {
            let mut rngs = streams();
            let mut sum = 0u64;
            for _ in 0..GENERATIONS {
                for rng in &mut rngs {
                    for _ in 0..2 * DIMENSION {
                        sum = sum.wrapping_add(rng.next_u64());
                    }
                }
            }
            sum
        })
    });
    group.bench_function("chacha8_900k_fill", |b| {
        b.iter(|| {
            let mut rngs = streams();
            let mut words = [0u64; 2 * DIMENSION];
            for _ in 0..GENERATIONS {
                for rng in &mut rngs {
                    rng.fill(&mut words[..]);
                    black_box(&mut words);
                }
            }
            words[0]
        })
    });
    group.bench_function("pso_900k_fill", |b| {
        b.iter(|| pso::bench_draws(0, SWARM_SIZE, 4 * DIMENSION, GENERATIONS))
    });
    group.finish();
}

criterion_group!(benches, functions, stream);
criterion_main!(benches);
