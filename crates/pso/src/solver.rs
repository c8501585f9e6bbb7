//! The solver: Algorithm 1 with synchronous updates (Eqs. 11–13).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::{
    Batch, Boundary, Config, Evaluation, Fitness, Generation, Inertia, Observer, PsoError,
};

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// `G_max` generations were run.
    MaxGenerations,
    /// The best fitness reached the target.
    TargetReached,
    /// The stall rule fired.
    Stalled,
}

/// The outcome of a run (Algorithm 1's "Ensure" line).
#[derive(Debug, Clone, PartialEq)]
pub struct PsoResult {
    /// The global best position `p_g`.
    pub best_position: Vec<f64>,
    /// Its fitness `Fit(p_g)`; `+∞` if every evaluation failed.
    pub best_fitness: f64,
    /// The last generation run (`G_max` unless a stopping rule fired earlier).
    pub generations: usize,
    /// Fitness evaluations, `m·(generations + 1)`, abandoned and failed ones included.
    pub evaluations: usize,
    /// Evaluations that failed (NaN or `Err`), ranked as `+∞`.
    pub failed_evaluations: usize,
    /// Evaluations abandoned early at their cutoff.
    pub abandoned_evaluations: usize,
    /// Which rule ended the run.
    pub stop_reason: StopReason,
}

/// The stabilizing particle swarm optimizer of Algorithm 1.
///
/// See the crate documentation for the algorithm, the random streams and early abandon.
#[derive(Debug, Clone)]
pub struct Pso {
    config: Config,
}

/// The per-generation constants of the update, Eqs. (11)–(12).
struct Update<'a> {
    inertia: f64,
    c1: f64,
    c2: f64,
    global_best: &'a [f64],
    lower: &'a [f64],
    upper: &'a [f64],
    velocity_max: &'a [f64],
    boundary: Boundary,
}

impl Pso {
    /// A solver for a validated configuration.
    #[must_use]
    pub fn new(config: Config) -> Self {
        Pso { config }
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Minimizes `fitness` without observing.
    ///
    /// # Errors
    /// As [`Pso::run`].
    pub fn minimize<F: Fitness + ?Sized>(&self, fitness: &F) -> Result<PsoResult, PsoError> {
        self.run(fitness, &mut ())
    }

    /// Minimizes `fitness`, reporting every generation to `observer`.
    ///
    /// Runs on the current rayon pool; the result is the same for any number of threads.
    ///
    /// # Errors
    /// [`PsoError::ScheduleOutOfRange`] if a custom inertia schedule leaves its declared range.
    /// Fitness failures are not errors: they rank as `+∞` and are counted.
    pub fn run<F, O>(&self, fitness: &F, observer: &mut O) -> Result<PsoResult, PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        let config = &self.config;
        let dimension = config.dimension();
        let m = config.swarm_size;
        // A batch larger than the swarm is one batch (and `batch · l` cannot overflow).
        let batch = config.batch_size.min(m);
        let use_cutoffs = config.early_abandon && fitness.monotone();
        observer.observe_init(config);

        // Generation 0: per-particle streams, uniform positions in bounds, uniform velocities
        // in ±v_max.
        let mut rngs: Vec<ChaCha8Rng> = (0..m)
            .map(|i| {
                let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
                rng.set_stream(i as u64);
                rng
            })
            .collect();
        let mut positions = Vec::with_capacity(m * dimension);
        let mut velocities = Vec::with_capacity(m * dimension);
        for rng in &mut rngs {
            for (lo, hi) in config.lower.iter().zip(&config.upper) {
                let u: f64 = rng.random();
                positions.push((lo + (hi - lo) * u).clamp(*lo, *hi));
            }
            for v_max in &config.velocity_max {
                let u: f64 = rng.random();
                velocities.push(v_max * (2.0 * u - 1.0));
            }
        }
        let mut best_positions = positions.clone();
        let mut best_fitness = vec![f64::INFINITY; m];
        let mut current_fitness = vec![f64::INFINITY; m];
        let mut results: Vec<Result<Evaluation, F::Error>> = (0..m)
            .map(|_| Ok(Evaluation::Complete(f64::INFINITY)))
            .collect();
        let mut global_best = positions.get(..dimension).unwrap_or_default().to_vec();

        let mut evaluations = 0;
        let mut failed_total = 0;
        let mut abandoned_total = 0;
        let mut stall_reference = f64::INFINITY;
        let mut stall_count = 0;

        let mut generation = 0;
        loop {
            let inertia = config.inertia.weight(generation, config.max_generations);
            if let Inertia::Custom(_) = config.inertia {
                let (min, max) = config.inertia.range();
                if !(inertia >= min && inertia <= max) {
                    return Err(PsoError::ScheduleOutOfRange {
                        generation,
                        value: inertia,
                        min,
                        max,
                    });
                }
            }
            let update = (generation > 0).then_some(Update {
                inertia,
                c1: config.individual_acceleration,
                c2: config.social_acceleration,
                global_best: &global_best,
                lower: &config.lower,
                upper: &config.upper,
                velocity_max: &config.velocity_max,
                boundary: config.boundary,
            });
            // Eqs. (11)-(12) and the evaluation, in fixed batches of particles.
            let chunk = batch * dimension;
            let cutoffs_on = use_cutoffs && generation > 0;
            positions
                .par_chunks_mut(chunk)
                .zip(velocities.par_chunks_mut(chunk))
                .zip(best_positions.par_chunks(chunk))
                .zip(rngs.par_chunks_mut(batch))
                .zip(best_fitness.par_chunks(batch))
                .zip(results.par_chunks_mut(batch))
                .for_each(|(((((x, v), p), rngs), cutoffs), results)| {
                    if let Some(update) = &update {
                        for (((x, v), p), rng) in x
                            .chunks_exact_mut(dimension)
                            .zip(v.chunks_exact_mut(dimension))
                            .zip(p.chunks_exact(dimension))
                            .zip(rngs.iter_mut())
                        {
                            update_particle(x, v, p, rng, update);
                        }
                    }
                    // A result the fitness leaves unwritten counts as failed, never stale.
                    for result in results.iter_mut() {
                        *result = Ok(Evaluation::Complete(f64::NAN));
                    }
                    let cutoffs = cutoffs_on.then_some(cutoffs);
                    fitness.cost_batch(Batch::new(x, dimension, cutoffs), results);
                });
            evaluations += m;

            // Personal bests (strictly lower replaces), then the global best (lowest index on ties).
            let mut failed = 0;
            let mut abandoned = 0;
            for ((((result, current), best), best_x), x) in results
                .iter()
                .zip(&mut current_fitness)
                .zip(&mut best_fitness)
                .zip(best_positions.chunks_exact_mut(dimension))
                .zip(positions.chunks_exact(dimension))
            {
                match result {
                    Ok(Evaluation::Complete(cost)) if !cost.is_nan() => {
                        *current = *cost;
                        if *cost < *best {
                            *best = *cost;
                            best_x.copy_from_slice(x);
                        }
                    }
                    Ok(Evaluation::Abandoned { lower_bound }) => {
                        abandoned += 1;
                        *current = if lower_bound.is_nan() {
                            f64::INFINITY
                        } else {
                            *lower_bound
                        };
                    }
                    Ok(Evaluation::Complete(_)) | Err(_) => {
                        failed += 1;
                        *current = f64::INFINITY;
                    }
                }
            }
            failed_total += failed;
            abandoned_total += abandoned;
            let mut index = 0;
            for (i, cost) in best_fitness.iter().enumerate() {
                if *cost < best_fitness.get(index).copied().unwrap_or(f64::INFINITY) {
                    index = i;
                }
            }
            let global_index = index;
            let global_fitness = best_fitness.get(index).copied().unwrap_or(f64::INFINITY);
            if let Some(x) = best_positions.chunks_exact(dimension).nth(index) {
                global_best.copy_from_slice(x);
            }

            let (mean_fitness, fitness_spread) = statistics(&current_fitness);
            observer.observe_generation(&Generation {
                generation,
                inertia,
                best_fitness: global_fitness,
                best_position: &global_best,
                best_particle: global_index,
                mean_fitness,
                fitness_spread,
                evaluations,
                abandoned,
                failed,
                dimension,
                positions: &positions,
                velocities: &velocities,
                fitness: &current_fitness,
                personal_best_fitness: &best_fitness,
            });

            // Stopping rules.
            let mut stop = None;
            if config.target_fitness.is_some_and(|t| global_fitness <= t) {
                stop = Some(StopReason::TargetReached);
            } else if let Some(stall) = config.stall {
                let improved = if stall_reference.is_finite() {
                    global_fitness < stall_reference - stall.tolerance * stall_reference.abs()
                } else {
                    global_fitness < stall_reference
                };
                if improved || generation == 0 {
                    stall_reference = global_fitness;
                    stall_count = 0;
                } else {
                    stall_count += 1;
                    if stall_count >= stall.generations {
                        stop = Some(StopReason::Stalled);
                    }
                }
            }
            if stop.is_none() && generation >= config.max_generations {
                stop = Some(StopReason::MaxGenerations);
            }
            if let Some(stop_reason) = stop {
                let result = PsoResult {
                    best_position: global_best,
                    best_fitness: global_fitness,
                    generations: generation,
                    evaluations,
                    failed_evaluations: failed_total,
                    abandoned_evaluations: abandoned_total,
                    stop_reason,
                };
                observer.observe_final(&result);
                return Ok(result);
            }
            generation += 1;
        }
    }
}

/// Eqs. (11) and (12) for one particle, then the velocity and position bounds.
///
/// Per dimension, `r1` then `r2` are drawn from the particle's stream.
fn update_particle(
    position: &mut [f64],
    velocity: &mut [f64],
    personal_best: &[f64],
    rng: &mut ChaCha8Rng,
    update: &Update<'_>,
) {
    let Update {
        inertia,
        c1,
        c2,
        global_best,
        lower,
        upper,
        velocity_max,
        boundary,
    } = *update;
    for (((((x, v), p), g), (lo, hi)), v_max) in position
        .iter_mut()
        .zip(velocity.iter_mut())
        .zip(personal_best)
        .zip(global_best)
        .zip(lower.iter().zip(upper))
        .zip(velocity_max)
    {
        let r1: f64 = rng.random();
        let r2: f64 = rng.random();
        // Eq. (11) with χ1 = C1·r1, χ2 = C2·r2.
        let mut vel = inertia * *v + c1 * r1 * (p - *x) + c2 * r2 * (g - *x);
        vel = vel.clamp(-v_max, *v_max);
        // Eq. (12).
        let mut pos = *x + vel;
        if pos < *lo {
            match boundary {
                Boundary::Clamp => {
                    pos = *lo;
                    vel = 0.0;
                }
                Boundary::Reflect => {
                    pos = (2.0 * lo - pos).min(*hi);
                    vel = -vel;
                }
            }
        } else if pos > *hi {
            match boundary {
                Boundary::Clamp => {
                    pos = *hi;
                    vel = 0.0;
                }
                Boundary::Reflect => {
                    pos = (2.0 * hi - pos).max(*lo);
                    vel = -vel;
                }
            }
        }
        *x = pos;
        *v = vel;
    }
}

/// Mean and population standard deviation of the finite values.
fn statistics(values: &[f64]) -> (Option<f64>, Option<f64>) {
    let finite = || values.iter().copied().filter(|v| v.is_finite());
    let n = finite().count();
    if n == 0 {
        return (None, None);
    }
    let mean = finite().sum::<f64>() / n as f64;
    let variance = finite().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
    (Some(mean), Some(variance.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_skip_non_finite_values() {
        let (mean, spread) = statistics(&[1.0, f64::INFINITY, 3.0]);
        assert_eq!(mean, Some(2.0));
        assert_eq!(spread, Some(1.0));
        assert_eq!(statistics(&[f64::INFINITY]), (None, None));
    }

    #[test]
    fn clamp_zeroes_velocity_and_reflect_mirrors() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let update = |boundary| Update {
            inertia: 1.0,
            c1: 0.0,
            c2: 0.0,
            global_best: &[0.0],
            lower: &[0.0],
            upper: &[1.0],
            velocity_max: &[0.5],
            boundary,
        };
        let (mut x, mut v) = ([0.9], [0.4]);
        update_particle(&mut x, &mut v, &[0.0], &mut rng, &update(Boundary::Clamp));
        assert_eq!((x, v), ([1.0], [0.0]));
        let (mut x, mut v) = ([0.9], [0.4]);
        update_particle(&mut x, &mut v, &[0.0], &mut rng, &update(Boundary::Reflect));
        assert!((x[0] - 0.7).abs() < 1e-12 && v == [-0.4]);
        let (mut x, mut v) = ([0.1], [-0.9]);
        update_particle(&mut x, &mut v, &[0.0], &mut rng, &update(Boundary::Reflect));
        assert!((x[0] - 0.4).abs() < 1e-12 && v == [0.5], "{x:?} {v:?}");
    }
}
