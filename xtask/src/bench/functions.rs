//! The optimizer's own cost on cheap fitness functions: 30 particles × 500 generations of the
//! 30-dimensional sphere and Rastrigin functions, with the default settings (`pso`'s
//! [`Parallelism::Auto`], which evaluates a cheap generation on the calling thread) against the
//! old default (every generation's batches of 4 handed to the rayon pool,
//! [`Parallelism::Parallel`]), in rayon pools of 1 and 2 threads.
//!
//! Both settings give bit-identical runs: only the wall time differs. Each run is one
//! `Pso::minimize` inside `ThreadPool::install`, so the solver runs on a worker of the pool.

use std::f64::consts::PI;
use std::time::Instant;

use pso::{Config, Parallelism, Pso};

use crate::Error;

/// Dimensions of both functions.
pub(crate) const DIMENSION: usize = 30;
/// Particles per run.
pub(crate) const SWARM_SIZE: usize = 30;
/// Generations per run (`G_max`; the run evaluates `G_max + 1` generations).
pub(crate) const GENERATIONS: usize = 500;
/// The rayon pools timed.
pub(crate) const THREADS: [usize; 2] = [1, 2];

/// The sphere function `Σ x_i²`, minimum 0 at the origin.
pub(crate) fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// The Rastrigin function `10 l + Σ (x_i² − 10 cos 2π x_i)`, minimum 0 at the origin.
pub(crate) fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
            .sum::<f64>()
}

/// A benchmark function over `[-bound, bound]` in every dimension.
#[derive(Debug, Clone, Copy)]
struct Function {
    name: &'static str,
    cost: fn(&[f64]) -> f64,
    bound: f64,
}

/// The functions timed.
const FUNCTIONS: [Function; 2] = [
    Function {
        name: "sphere-30",
        cost: sphere,
        bound: 5.12,
    },
    Function {
        name: "Rastrigin-30",
        cost: rastrigin,
        bound: 5.12,
    },
];

/// The settings compared: a label and the [`Parallelism`] (the batch size is the default, 4).
const SETTINGS: [(&str, Parallelism); 2] = [
    ("default (auto)", Parallelism::Auto),
    ("old default (parallel, batch 4)", Parallelism::Parallel),
];

/// One function, pool and setting: wall times of its runs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FunctionTiming {
    /// The function, e.g. `sphere-30`.
    pub(crate) function: &'static str,
    /// Threads of the rayon pool the run was installed in.
    pub(crate) threads: usize,
    /// The setting: `default (auto)` or `old default (parallel, batch 4)`.
    pub(crate) setting: &'static str,
    /// The fastest run, in milliseconds of wall time.
    pub(crate) best_ms: f64,
    /// The median run, in milliseconds of wall time.
    pub(crate) median_ms: f64,
}

/// The configuration of every run: `SWARM_SIZE` particles, `GENERATIONS` generations, the
/// default settings otherwise, with `parallelism`.
fn config(bound: f64, parallelism: Parallelism) -> Result<Config, Error> {
    Config::builder(vec![(-bound, bound); DIMENSION])
        .swarm_size(SWARM_SIZE)
        .max_generations(GENERATIONS)
        .parallelism(parallelism)
        .build()
        .map_err(|e| Error::run("the function benchmark's configuration", e))
}

/// The median of `values` (the mean of the two middle ones for an even count); 0 if empty.
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => values[n / 2],
        _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

/// Times 30 × 500 runs of sphere-30 and Rastrigin-30 with the default settings and with the
/// old default (forced parallel, batches of 4), in rayon pools of 1 and 2 threads: `rounds`
/// runs of each (at least 1), interleaved so that another process on the machine slows every
/// row alike, after one untimed warm-up run of each. Measure in release mode.
///
/// Rows are ordered by function, then threads, then setting.
///
/// # Errors
/// A rayon pool that cannot be built, or a run that fails (neither happens on a sane machine).
pub(crate) fn benchmark_functions(rounds: usize) -> Result<Vec<FunctionTiming>, Error> {
    let rounds = rounds.max(1);
    let pools = THREADS
        .iter()
        .map(|&threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map(|pool| (threads, pool))
                .map_err(|e| Error::run(format!("a rayon pool of {threads} threads"), e))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let mut cells = Vec::new();
    for function in FUNCTIONS {
        for (threads, pool) in &pools {
            for (setting, parallelism) in SETTINGS {
                let pso = Pso::new(config(function.bound, parallelism)?);
                cells.push((function, *threads, pool, setting, pso, Vec::new()));
            }
        }
    }
    for round in 0..=rounds {
        for (function, threads, pool, setting, pso, times) in &mut cells {
            let start = Instant::now();
            let result = pool.install(|| pso.minimize(&function.cost));
            let ms = start.elapsed().as_secs_f64() * 1e3;
            result.map_err(|e| {
                Error::run(
                    format!("{} on {threads} threads, {setting}", function.name),
                    e,
                )
            })?;
            // Round 0 warms up the pools and the caches.
            if round > 0 {
                times.push(ms);
            }
        }
    }
    Ok(cells
        .into_iter()
        .map(
            |(function, threads, _, setting, _, mut times)| FunctionTiming {
                function: function.name,
                threads,
                setting,
                best_ms: times.iter().copied().fold(f64::INFINITY, f64::min),
                median_ms: median(&mut times),
            },
        )
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn functions_are_zero_at_the_origin() {
        let origin = [0.0; DIMENSION];
        assert_eq!(sphere(&origin), 0.0);
        assert_eq!(rastrigin(&origin), 0.0);
        assert_eq!(sphere(&[1.0, 2.0]), 5.0);
        assert!((rastrigin(&[1.0]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut []), 0.0);
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    }

    #[test]
    fn every_function_pool_and_setting_is_timed() {
        let rows = benchmark_functions(1).unwrap();
        assert_eq!(rows.len(), FUNCTIONS.len() * THREADS.len() * SETTINGS.len());
        for row in &rows {
            assert!(row.best_ms > 0.0 && row.best_ms.is_finite(), "{row:?}");
            assert!(row.best_ms <= row.median_ms, "{row:?}");
        }
        assert_eq!(
            (rows[0].function, rows[0].threads, rows[0].setting),
            ("sphere-30", 1, "default (auto)")
        );
    }

    #[test]
    fn settings_compare_the_same_runs() {
        // Auto and forced parallel give bit-identical results: the table compares the same
        // work.
        let short = |parallelism| {
            let config = Config::builder(vec![(-5.12, 5.12); DIMENSION])
                .swarm_size(SWARM_SIZE)
                .max_generations(20)
                .parallelism(parallelism)
                .build()
                .unwrap();
            Pso::new(config).minimize(&rastrigin).unwrap()
        };
        assert_eq!(short(Parallelism::Auto), short(Parallelism::Parallel));
    }
}
