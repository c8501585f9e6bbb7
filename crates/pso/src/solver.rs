//! The solver: Algorithm 1 with synchronous updates (Eqs. 11–13), ranking candidates by Deb's
//! feasibility rules when the fitness has constraints.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::stream::{Isa, Portable, Stream, WithIsa, dispatch};
use crate::{
    Batch, Boundary, Config, Evaluation, Fitness, Generation, Inertia, Observer, Parallelism,
    PsoError,
};

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum StopReason {
    /// `G_max` generations were run.
    MaxGenerations,
    /// The best fitness reached the target (and the best is feasible).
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
    /// Fitness evaluations, `m·(generations + 1)` plus `polish_evaluations`, abandoned and
    /// failed ones included.
    pub evaluations: usize,
    /// Evaluations that failed (NaN or `Err`), ranked as `+∞`.
    pub failed_evaluations: usize,
    /// Evaluations abandoned early at their cutoff.
    pub abandoned_evaluations: usize,
    /// Which rule ended the run.
    pub stop_reason: StopReason,
    /// Whether the best satisfies every constraint `g_j(p_g) <= 0` (always `true` for an
    /// unconstrained fitness).
    pub best_feasible: bool,
    /// The best's total violation `Σ_j max(0, g_j(p_g))`: 0 when feasible, `+∞` if every
    /// evaluation of a constrained fitness failed.
    pub best_violation: f64,
    /// The best's constraint values `g_j(p_g)`, `j = 0 .. k` (empty when unconstrained, NaN if
    /// no evaluation succeeded).
    pub best_constraints: Vec<f64>,
    /// Evaluations spent by the polish ([`crate::ConfigBuilder::polish`]), included in
    /// `evaluations` (0 without polish).
    pub polish_evaluations: usize,
}

/// The stabilizing particle swarm optimizer of Algorithm 1.
///
/// See the crate documentation for the algorithm, the random streams, constraints and early
/// abandon.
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
    /// The instruction set the update is compiled for.
    arch: pulp::Arch,
}

/// The ε-level comparison (Takahama & Sakai), a strict order on `(violation, cost)`: a
/// candidate replaces an incumbent only if both violations are `<= epsilon` or equal and its
/// cost is strictly lower, or otherwise its violation is lower. With `epsilon = 0` these are
/// Deb's feasibility rules: feasible (violation 0) beats infeasible, two feasible compare by
/// cost, two infeasible by violation and then by cost; full ties keep the incumbent.
#[inline]
pub(crate) fn better(
    violation: f64,
    cost: f64,
    incumbent_violation: f64,
    incumbent_cost: f64,
    epsilon: f64,
) -> bool {
    if (violation <= epsilon && incumbent_violation <= epsilon) || violation == incumbent_violation
    {
        cost < incumbent_cost
    } else {
        violation < incumbent_violation
    }
}

/// Total violation `Σ_j max(0, g_j)`, summed in `j` order: [`Ranking::violation`] without
/// scales and equalities (the multi-objective solver's).
#[inline]
pub(crate) fn violation(constraints: &[f64]) -> f64 {
    Ranking {
        scales: Vec::new(),
        equalities: 0,
        tolerance: 0.0,
    }
    .violation(constraints)
}

/// How constraint values make one total violation: the last `equalities` values are equality
/// constraints, violated by `|h| − tolerance` where positive, and each constraint's violation
/// is divided by its scale (1 where `scales` is shorter, as it is without scaling).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ranking {
    pub(crate) scales: Vec<f64>,
    pub(crate) equalities: usize,
    pub(crate) tolerance: f64,
}

impl Ranking {
    /// Total violation `φ = Σ_j max(0, g_j)/s_j`, summed in `j` order, with `g_j = |h_j| − δ`
    /// for the equalities. Without scales and equalities, `Σ_j max(0, g_j)` bit for bit.
    #[inline]
    pub(crate) fn violation(&self, constraints: &[f64]) -> f64 {
        let first_equality = constraints.len().saturating_sub(self.equalities);
        constraints.iter().enumerate().fold(0.0, |sum, (j, &g)| {
            let g = if j >= first_equality {
                g.abs() - self.tolerance
            } else {
                g
            };
            if g > 0.0 {
                sum + g / self.scales.get(j).copied().unwrap_or(1.0)
            } else {
                sum
            }
        })
    }

    /// The scales of [`crate::ConfigBuilder::violation_scaling`]: per constraint, the largest
    /// finite violation among the successful evaluations `rows` (`k` values each), 1 where
    /// there is none.
    fn scales<'a>(&self, rows: impl Iterator<Item = &'a [f64]>, k: usize) -> Vec<f64> {
        let first_equality = k.saturating_sub(self.equalities);
        let mut scales = vec![0.0f64; k];
        for row in rows {
            for (j, (scale, &g)) in scales.iter_mut().zip(row).enumerate() {
                let v = if j >= first_equality {
                    g.abs() - self.tolerance
                } else {
                    g
                };
                if v.is_finite() && v > *scale {
                    *scale = v;
                }
            }
        }
        scales
            .into_iter()
            .map(|s| if s > 0.0 { s } else { 1.0 })
            .collect()
    }
}

/// Row `i` of a row-major buffer of rows `width` long (empty if out of range).
#[inline]
fn row(values: &[f64], i: usize, width: usize) -> &[f64] {
    values.get(i * width..(i + 1) * width).unwrap_or_default()
}

/// The stall rule's memory: the global best's key at the last improvement that counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StallMemory {
    pub(crate) reference_violation: f64,
    pub(crate) reference_fitness: f64,
    pub(crate) count: usize,
}

/// The whole state of a run after a generation: everything the next generations depend on.
///
/// It holds the configuration, the generation `G`, the positions and velocities, the personal
/// bests (position, cost, violation, constraint values), the index of the global best, each
/// particle's position in its random stream, the evaluation counters, the stall rule's memory
/// and, once a stopping rule has fired, its reason. [`Pso::start`] makes one,
/// [`Pso::step`] advances it by one generation, [`Pso::resume`] runs it to the end, and
/// [`Observer::observe_state`] sees it after every generation.
///
/// With the `serde` feature it implements `Serialize` and `Deserialize`: a checkpoint.
/// Resuming a state saved after any generation ends bit-identical to the uninterrupted run.
/// Floats are stored as their IEEE-754 bit patterns (`u64`), so every serde format restores
/// them exactly (serde_json, for one, would write `+∞` as `null` and could round the last
/// bit); random streams are stored as word positions (`u128`) in the documented streams.
/// Deserializing checks the state's internal consistency ([`PsoError::InvalidCheckpoint`]);
/// [`Pso::resume`] checks that it belongs to the solver's configuration and the fitness.
#[derive(Debug, Clone)]
pub struct State {
    pub(crate) config: Config,
    /// `k`, the constraint values per particle.
    pub(crate) constraint_count: usize,
    /// The last generation evaluated.
    pub(crate) generation: usize,
    pub(crate) positions: Vec<f64>,
    pub(crate) velocities: Vec<f64>,
    pub(crate) rngs: Vec<Stream>,
    pub(crate) best_positions: Vec<f64>,
    pub(crate) best_fitness: Vec<f64>,
    pub(crate) best_violation: Vec<f64>,
    /// `m·k` constraint values of the personal bests (NaN before the first success).
    pub(crate) best_constraints: Vec<f64>,
    /// The rule that makes constraint values a violation (scales fixed after generation 0).
    pub(crate) ranking: Ranking,
    /// `ε(0)` of the ε-constrained method, set after generation 0 (0 without it).
    pub(crate) epsilon0: f64,
    /// Evaluations the polish spent (0 before it ran).
    pub(crate) polish_evaluations: usize,
    pub(crate) global_index: usize,
    pub(crate) evaluations: usize,
    pub(crate) failed: usize,
    pub(crate) abandoned: usize,
    pub(crate) stall: StallMemory,
    /// Set when a stopping rule fired at `generation`.
    pub(crate) stop: Option<StopReason>,
    /// The cost of the last generation's batches on one thread, as measured under
    /// [`Parallelism::Auto`], and whether they went to the pool (`None` before a
    /// measurement). It steers only where the next generation runs, never what it computes,
    /// and is not checkpointed.
    pub(crate) work: Option<(Duration, bool)>,
}

/// Per-generation buffers, allocated once per run; none of it survives a generation.
struct Scratch<E> {
    fitness: Vec<f64>,
    cutoffs: Vec<f64>,
    /// `m·max(k, 1)` values, so that batches split evenly even for `k = 0`.
    constraints: Vec<f64>,
    results: Vec<Result<Evaluation, E>>,
}

/// One batch's share of the per-generation buffers.
struct Lane<'a, E> {
    positions: &'a mut [f64],
    velocities: &'a mut [f64],
    best_positions: &'a [f64],
    rngs: &'a mut [Stream],
    cutoffs: &'a [f64],
    results: &'a mut [Result<Evaluation, E>],
    constraints: &'a mut [f64],
}

/// Consecutive particles of the swarm, cut into batches of `batch` (the last may be shorter)
/// on every path: [`Lanes::serial`] and [`Lanes::parallel`] hand the same [`Lane`]s to the
/// work, so where a batch runs never changes what it computes.
struct Lanes<'a, E> {
    batch: usize,
    dimension: usize,
    /// Constraint values per particle in `constraints`, `max(k, 1)`.
    stride: usize,
    positions: &'a mut [f64],
    velocities: &'a mut [f64],
    best_positions: &'a [f64],
    rngs: &'a mut [Stream],
    cutoffs: &'a [f64],
    results: &'a mut [Result<Evaluation, E>],
    constraints: &'a mut [f64],
}

/// `values` split after `mid` elements (all of them if there are fewer).
fn split_mut<T>(values: &mut [T], mid: usize) -> (&mut [T], &mut [T]) {
    values.split_at_mut(mid.min(values.len()))
}

/// Eqs. (11)–(12) on a run of consecutive particles: their positions, velocities, personal
/// bests and streams.
trait UpdateWork: Fn(&mut [f64], &mut [f64], &[f64], &mut [Stream]) {}

impl<T: Fn(&mut [f64], &mut [f64], &[f64], &mut [Stream])> UpdateWork for T {}

/// A generation's work on the particles: the update, which is particle by particle and so
/// runs on as many of them per call as the path allows (all of them on the calling thread),
/// and the evaluation, which always gets the configured batches.
struct Work<U, V> {
    update: U,
    evaluate: V,
}

impl<U: UpdateWork, V> Work<U, V> {
    /// The update and then the evaluation of one batch, as a task in the pool runs them.
    fn batch<E>(&self, lane: Lane<'_, E>)
    where
        V: Fn(Lane<'_, E>),
    {
        (self.update)(
            &mut *lane.positions,
            &mut *lane.velocities,
            lane.best_positions,
            &mut *lane.rngs,
        );
        (self.evaluate)(lane);
    }
}

/// `values` split after `mid` elements (all of them if there are fewer).
fn split<T>(values: &[T], mid: usize) -> (&[T], &[T]) {
    values.split_at(mid.min(values.len()))
}

/// How often [`Parallelism::Auto`] times a generation that costs less than half of
/// [`Parallelism::AUTO_THRESHOLD_IN_POOL`]: every this many generations.
const AUTO_RETIME: usize = 8;

/// Whether a generation costing `cost` on one thread is worth handing to the pool: never in a
/// one-thread pool; from a worker of the pool above [`Parallelism::AUTO_THRESHOLD_IN_POOL`],
/// from any other thread above [`Parallelism::AUTO_THRESHOLD`], and after a generation that
/// went to the pool (`was_parallel`) above three quarters of that, so that a cost near the
/// threshold does not switch the path every few generations. Below the threshold rayon is
/// not asked for the pool's size.
fn worth_parallel(cost: Duration, was_parallel: bool) -> bool {
    let threshold = if rayon::current_thread_index().is_some() {
        Parallelism::AUTO_THRESHOLD_IN_POOL
    } else {
        Parallelism::AUTO_THRESHOLD
    };
    let threshold = if was_parallel {
        threshold * 3 / 4
    } else {
        threshold
    };
    cost >= threshold && rayon::current_num_threads() > 1
}

/// `work` on every batch of `$lanes` (a `Lanes`), the slices cut into batches by `$mut` and
/// `$shared` (`chunks_mut`/`chunks` on the calling thread, their `par_` forms in the pool).
macro_rules! for_each_batch {
    ($lanes:expr, $work:expr, $mut:ident, $shared:ident) => {{
        let lanes = $lanes;
        let (n, l) = (lanes.batch, lanes.batch * lanes.dimension);
        lanes
            .positions
            .$mut(l)
            .zip(lanes.velocities.$mut(l))
            .zip(lanes.best_positions.$shared(l))
            .zip(lanes.rngs.$mut(n))
            .zip(lanes.cutoffs.$shared(n))
            .zip(lanes.results.$mut(n))
            .zip(lanes.constraints.$mut(n * lanes.stride))
            .for_each(
                |(
                    (((((positions, velocities), best_positions), rngs), cutoffs), results),
                    constraints,
                )| {
                    $work(Lane {
                        positions,
                        velocities,
                        best_positions,
                        rngs,
                        cutoffs,
                        results,
                        constraints,
                    });
                },
            );
    }};
}

impl<'a, E: Send> Lanes<'a, E> {
    /// Number of batches.
    fn batches(&self) -> usize {
        self.rngs.len().div_ceil(self.batch)
    }

    /// The first batch and the rest.
    fn split_first(self) -> (Self, Self) {
        let Lanes {
            batch,
            dimension,
            stride,
            ..
        } = self;
        let (n, l) = (batch, batch * dimension);
        let (positions, positions_rest) = split_mut(self.positions, l);
        let (velocities, velocities_rest) = split_mut(self.velocities, l);
        let (best_positions, best_positions_rest) = split(self.best_positions, l);
        let (rngs, rngs_rest) = split_mut(self.rngs, n);
        let (cutoffs, cutoffs_rest) = split(self.cutoffs, n);
        let (results, results_rest) = split_mut(self.results, n);
        let (constraints, constraints_rest) = split_mut(self.constraints, n * stride);
        let lanes =
            |positions, velocities, best_positions, rngs, cutoffs, results, constraints| Lanes {
                batch,
                dimension,
                stride,
                positions,
                velocities,
                best_positions,
                rngs,
                cutoffs,
                results,
                constraints,
            };
        (
            lanes(
                positions,
                velocities,
                best_positions,
                rngs,
                cutoffs,
                results,
                constraints,
            ),
            lanes(
                positions_rest,
                velocities_rest,
                best_positions_rest,
                rngs_rest,
                cutoffs_rest,
                results_rest,
                constraints_rest,
            ),
        )
    }

    /// Every batch on the calling thread, in order: the update of all of them in one call,
    /// then the evaluation batch by batch.
    fn serial<U: UpdateWork, V: Fn(Lane<'_, E>)>(self, work: &Work<U, V>) {
        (work.update)(
            &mut *self.positions,
            &mut *self.velocities,
            self.best_positions,
            &mut *self.rngs,
        );
        for_each_batch!(self, &work.evaluate, chunks_mut, chunks);
    }

    /// The batches handed to the current rayon pool, `batch` on each in its task (the update
    /// and evaluation of [`Work::batch`]).
    fn parallel(self, batch: &(impl Fn(Lane<'_, E>) + Sync)) {
        for_each_batch!(self, batch, par_chunks_mut, par_chunks);
    }

    /// [`Parallelism::Auto`]: serial while the last generation's cost `last` (and whether it
    /// went to the pool) is below the threshold ([`worth_parallel`]), parallel above it;
    /// without a measurement, the first batch runs alone and
    /// its duration times the number of batches stands for the cost. Returns whether any batch
    /// went to the pool, and the cost of this generation on one thread (the sum of its
    /// batches' durations). A generation costing less than half of the lower threshold is
    /// timed only when `retime` (every [`AUTO_RETIME`]-th generation): the clock's two reads
    /// would otherwise cost a few per cent of it; in between, its cost is taken as `last`. So is
    /// a generation after one that went to the pool while the cost that sent it there still
    /// holds ([`worth_parallel`]): it goes to the pool again, untimed, unless `retime`.
    fn auto<U: UpdateWork + Sync, V: Fn(Lane<'_, E>) + Sync>(
        self,
        last: Option<(Duration, bool)>,
        retime: bool,
        work: &Work<U, V>,
    ) -> (bool, Duration) {
        let (first, rest, estimate, was_parallel) = match last {
            Some((cost, _)) if !retime && cost < Parallelism::AUTO_THRESHOLD_IN_POOL / 2 => {
                self.serial(work);
                return (false, cost);
            }
            // The pool again, untimed: reading the clock around every batch costs a few per
            // cent of a generation near the threshold.
            Some((cost, true)) if !retime && worth_parallel(cost, true) => {
                self.parallel(&|lane: Lane<'_, E>| work.batch(lane));
                return (true, cost);
            }
            Some((cost, was_parallel)) => (Duration::ZERO, self, cost, was_parallel),
            None => {
                let batches = u32::try_from(self.batches()).unwrap_or(u32::MAX);
                let (first, rest) = self.split_first();
                let start = Instant::now();
                first.serial(work);
                let first = start.elapsed();
                (first, rest, first.saturating_mul(batches), false)
            }
        };
        if rest.rngs.is_empty() || !worth_parallel(estimate, was_parallel) {
            let start = Instant::now();
            rest.serial(work);
            return (false, first.saturating_add(start.elapsed()));
        }
        let nanos = AtomicU64::new(0);
        rest.parallel(&|lane: Lane<'_, E>| {
            let start = Instant::now();
            work.batch(lane);
            let elapsed = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
            nanos.fetch_add(elapsed, Ordering::Relaxed);
        });
        (
            true,
            first.saturating_add(Duration::from_nanos(nanos.into_inner())),
        )
    }
}

impl<E> Scratch<E> {
    fn new(m: usize, k: usize) -> Self {
        Scratch {
            fitness: vec![f64::INFINITY; m],
            cutoffs: vec![f64::INFINITY; m],
            constraints: vec![f64::NAN; m * k.max(1)],
            results: (0..m)
                .map(|_| Ok(Evaluation::Complete(f64::INFINITY)))
                .collect(),
        }
    }
}

impl State {
    /// The configuration the state was made with.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.config
    }
    /// The last generation evaluated, `G` (0 after [`Pso::start`]).
    #[must_use]
    pub fn generation(&self) -> usize {
        self.generation
    }
    /// The number `k` of constraint values per particle.
    #[must_use]
    pub fn constraint_count(&self) -> usize {
        self.constraint_count
    }
    /// Why the run stopped at [`State::generation`], or `None` while it goes on.
    #[must_use]
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.stop
    }
    /// Fitness evaluations so far.
    #[must_use]
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
    /// The global best position `p_g^G`.
    #[must_use]
    pub fn best_position(&self) -> &[f64] {
        self.global_position()
    }
    /// The global best fitness `Fit(p_g^G)`.
    #[must_use]
    pub fn best_fitness(&self) -> f64 {
        self.global_fitness()
    }
    /// The global best's total violation (0 when feasible).
    #[must_use]
    pub fn best_violation(&self) -> f64 {
        self.global_violation()
    }
    /// The result, once a stopping rule has fired (`None` before).
    #[must_use]
    pub fn result(&self) -> Option<PsoResult> {
        self.stop.map(|stop_reason| self.result_with(stop_reason))
    }

    /// Generation 0 before its evaluation: per-particle streams, uniform positions in bounds,
    /// uniform velocities in ±v_max, no personal best yet.
    fn initial(config: &Config, constraint_count: usize, equalities: usize) -> State {
        let m = config.swarm_size;
        let dimension = config.dimension();
        let mut rngs: Vec<Stream> = (0..m)
            .map(|i| Stream::new(config.seed, i as u64, 0))
            .collect();
        let mut positions = Vec::with_capacity(m * dimension);
        let mut velocities = Vec::with_capacity(m * dimension);
        let mut words = vec![0u32; 2 * dimension];
        for rng in &mut rngs {
            rng.fill(&mut words, Portable);
            for ((lo, hi), pair) in config.lower.iter().zip(&config.upper).zip(words.chunks(2)) {
                let u = unit(draw(pair));
                positions.push((lo + (hi - lo) * u).clamp(*lo, *hi));
            }
            rng.fill(&mut words, Portable);
            for (v_max, pair) in config.velocity_max.iter().zip(words.chunks(2)) {
                let u = unit(draw(pair));
                velocities.push(v_max * (2.0 * u - 1.0));
            }
        }
        // No evaluation yet: cost +∞ and, under constraints, violation +∞, so that any
        // successful evaluation replaces it. Unconstrained, every violation is 0 and the order
        // is the plain cost order.
        let empty_violation = if constraint_count == 0 {
            0.0
        } else {
            f64::INFINITY
        };
        State {
            config: config.clone(),
            constraint_count,
            generation: 0,
            best_positions: positions.clone(),
            positions,
            velocities,
            rngs,
            best_fitness: vec![f64::INFINITY; m],
            best_violation: vec![empty_violation; m],
            best_constraints: vec![f64::NAN; m * constraint_count],
            ranking: Ranking {
                scales: Vec::new(),
                equalities,
                tolerance: config.equality_tolerance,
            },
            epsilon0: 0.0,
            polish_evaluations: 0,
            global_index: 0,
            evaluations: 0,
            failed: 0,
            abandoned: 0,
            stall: StallMemory {
                reference_violation: f64::INFINITY,
                reference_fitness: f64::INFINITY,
                count: 0,
            },
            stop: None,
            work: None,
        }
    }

    /// `ε(G)` of the ε-constrained method (0 without it).
    pub(crate) fn epsilon(&self, generation: usize) -> f64 {
        self.config.epsilon.map_or(0.0, |level| {
            level.level(self.epsilon0, generation, self.config.max_generations)
        })
    }

    /// `ε(0)`: the violation at rank `⌈θ·m⌉` of the personal bests after generation 0, among
    /// the finite ones (0 if none is finite).
    fn initial_epsilon(&self, theta: f64) -> f64 {
        let mut finite: Vec<f64> = self
            .best_violation
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        finite.sort_by(f64::total_cmp);
        let rank = (theta * self.config.swarm_size as f64).ceil() as usize;
        finite
            .get(rank.saturating_sub(1).min(finite.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0)
    }

    /// The index of the global best: the best personal best by the ε-level order at `epsilon`,
    /// the lowest index on ties.
    pub(crate) fn global_best(best_fitness: &[f64], best_violation: &[f64], epsilon: f64) -> usize {
        let mut index = 0;
        for (i, (cost, v)) in best_fitness.iter().zip(best_violation).enumerate() {
            let incumbent_cost = best_fitness.get(index).copied().unwrap_or(f64::INFINITY);
            let incumbent_violation = best_violation.get(index).copied().unwrap_or(f64::INFINITY);
            if better(*v, *cost, incumbent_violation, incumbent_cost, epsilon) {
                index = i;
            }
        }
        index
    }

    fn global_fitness(&self) -> f64 {
        self.best_fitness
            .get(self.global_index)
            .copied()
            .unwrap_or(f64::INFINITY)
    }

    fn global_violation(&self) -> f64 {
        self.best_violation
            .get(self.global_index)
            .copied()
            .unwrap_or(f64::INFINITY)
    }

    fn global_position(&self) -> &[f64] {
        row(
            &self.best_positions,
            self.global_index,
            self.config.dimension(),
        )
    }

    fn global_constraints(&self) -> &[f64] {
        row(
            &self.best_constraints,
            self.global_index,
            self.constraint_count,
        )
    }

    /// The result of the run as it stands.
    fn result_with(&self, stop_reason: StopReason) -> PsoResult {
        let best_violation = self.global_violation();
        PsoResult {
            best_position: self.global_position().to_vec(),
            best_fitness: self.global_fitness(),
            generations: self.generation,
            evaluations: self.evaluations,
            failed_evaluations: self.failed,
            abandoned_evaluations: self.abandoned,
            stop_reason,
            best_feasible: best_violation == 0.0,
            best_violation,
            best_constraints: self.global_constraints().to_vec(),
            polish_evaluations: self.polish_evaluations,
        }
    }

    /// Runs generation `generation` (0 for the initial swarm): the update of Eqs. (11)–(12)
    /// from generation 1 on, the evaluation, the bests (Algorithm 1, steps 6–8), the observer,
    /// and the stopping rules. Fails, before changing anything, if a custom inertia schedule
    /// leaves its range.
    fn advance<F, O>(
        &mut self,
        generation: usize,
        fitness: &F,
        scratch: &mut Scratch<F::Error>,
        observer: &mut O,
    ) -> Result<(), PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        let config = &self.config;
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
        self.generation = generation;
        let dimension = config.dimension();
        let m = config.swarm_size;
        let k = self.constraint_count;
        let stride = k.max(1);
        // A batch larger than the swarm is one batch (and `batch · l` cannot overflow).
        let batch = config.batch_size.min(m);

        // Exact early abandon under the ε-level order (Deb's rules at ε = 0): a candidate whose
        // cost is >= its personal best's can still win only by a lower violation, impossible
        // when the personal best's violation is <= ε (if the candidate's is too, they compare
        // by cost; if not, the personal best's is the lower). So the cutoff is the
        // personal-best cost when that best is within ε, and +∞ otherwise.
        let epsilon = self.epsilon(generation);
        let cutoffs_on = config.early_abandon && fitness.monotone() && generation > 0;
        if cutoffs_on {
            for ((cutoff, cost), violation) in scratch
                .cutoffs
                .iter_mut()
                .zip(&self.best_fitness)
                .zip(&self.best_violation)
            {
                *cutoff = if *violation <= epsilon {
                    *cost
                } else {
                    f64::INFINITY
                };
            }
        }

        let global_best = row(&self.best_positions, self.global_index, dimension);
        let update = (generation > 0).then_some(Update {
            inertia,
            c1: config.individual_acceleration,
            c2: config.social_acceleration,
            global_best,
            lower: &config.lower,
            upper: &config.upper,
            velocity_max: &config.velocity_max,
            boundary: config.boundary,
            arch: arch(),
        });
        // Eqs. (11)-(12) and the evaluation, in the fixed batches of particles, on the path
        // the parallelism chooses; every path runs the same batches through `evaluate`.
        let update_particles = |positions: &mut [f64],
                                velocities: &mut [f64],
                                best_positions: &[f64],
                                rngs: &mut [Stream]| {
            if let Some(update) = &update {
                dispatch(
                    update.arch,
                    UpdateBatch {
                        positions,
                        velocities,
                        best_positions,
                        rngs,
                        dimension,
                        update,
                    },
                );
            }
        };
        let evaluate = |lane: Lane<'_, F::Error>| {
            // A result the fitness leaves unwritten counts as failed, never stale; so do
            // unwritten constraint values.
            for result in lane.results.iter_mut() {
                *result = Ok(Evaluation::Complete(f64::NAN));
            }
            let constraints = lane
                .constraints
                .get_mut(..lane.results.len() * k)
                .unwrap_or_default();
            constraints.fill(f64::NAN);
            let cutoffs = cutoffs_on.then_some(lane.cutoffs);
            fitness.cost_batch_with_constraints(
                Batch::new(lane.positions, dimension, cutoffs),
                constraints,
                lane.results,
            );
        };
        let work = Work {
            update: update_particles,
            evaluate,
        };
        let lanes = Lanes {
            batch,
            dimension,
            stride,
            positions: &mut self.positions,
            velocities: &mut self.velocities,
            best_positions: &self.best_positions,
            rngs: &mut self.rngs,
            cutoffs: &scratch.cutoffs,
            results: &mut scratch.results,
            constraints: &mut scratch.constraints,
        };
        let parallel = match config.parallelism {
            Parallelism::Serial => {
                lanes.serial(&work);
                self.work = None;
                false
            }
            Parallelism::Parallel => {
                lanes.parallel(&|lane| work.batch(lane));
                self.work = None;
                true
            }
            Parallelism::Auto => {
                let retime = generation.is_multiple_of(AUTO_RETIME);
                let (parallel, cost) = lanes.auto(self.work, retime, &work);
                self.work = Some((cost, parallel));
                parallel
            }
        };
        self.evaluations += m;
        if generation == 0 && config.violation_scaling && k > 0 {
            let rows = scratch
                .results
                .iter()
                .zip(scratch.constraints.chunks_exact(stride))
                .filter(|(result, g)| {
                    matches!(result, Ok(Evaluation::Complete(c)) if !c.is_nan())
                        && !g.iter().any(|g| g.is_nan())
                })
                .map(|(_, g)| g);
            self.ranking.scales = self.ranking.scales(rows, k);
        }

        // Personal bests by the ε-level order (a strictly better key replaces), then the
        // global best (the best key, lowest index on ties). In generation 0 every success
        // replaces the empty best whatever ε, which is set after it.
        let ranking = &self.ranking;
        let mut failed = 0;
        let mut abandoned = 0;
        let mut feasible = 0;
        for (i, ((((result, current), best), best_violation), best_x)) in scratch
            .results
            .iter()
            .zip(&mut scratch.fitness)
            .zip(&mut self.best_fitness)
            .zip(&mut self.best_violation)
            .zip(self.best_positions.chunks_exact_mut(dimension))
            .enumerate()
        {
            let constraints = row(&scratch.constraints, i, stride)
                .get(..k)
                .unwrap_or_default();
            match result {
                Ok(Evaluation::Complete(cost))
                    if !cost.is_nan() && !constraints.iter().any(|g| g.is_nan()) =>
                {
                    *current = *cost;
                    let v = ranking.violation(constraints);
                    if v == 0.0 {
                        feasible += 1;
                    }
                    if better(v, *cost, *best_violation, *best, epsilon) {
                        *best = *cost;
                        *best_violation = v;
                        best_x.copy_from_slice(row(&self.positions, i, dimension));
                        if let Some(best_g) = self.best_constraints.get_mut(i * k..(i + 1) * k) {
                            best_g.copy_from_slice(constraints);
                        }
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
        self.failed += failed;
        self.abandoned += abandoned;
        if generation == 0
            && let Some(level) = config.epsilon
        {
            self.epsilon0 = self.initial_epsilon(level.theta);
        }
        let epsilon = self.epsilon(generation);
        self.global_index = State::global_best(&self.best_fitness, &self.best_violation, epsilon);
        self.stop = self.stopping_rules(self.global_violation(), self.global_fitness());
        if self.stop.is_some() && self.config.polish > 0 {
            self.polish(fitness, epsilon);
        }
        let index = self.global_index;
        let global_fitness = self.global_fitness();
        let global_violation = self.global_violation();

        let (mean_fitness, fitness_spread) = statistics(&scratch.fitness);
        observer.observe_generation(&Generation {
            generation,
            inertia,
            best_fitness: global_fitness,
            best_position: self.global_position(),
            best_particle: index,
            mean_fitness,
            fitness_spread,
            parallel,
            evaluations: self.evaluations,
            abandoned,
            failed,
            feasible,
            best_violation: global_violation,
            dimension,
            best_constraints: self.global_constraints(),
            personal_best_violation: &self.best_violation,
            positions: &self.positions,
            velocities: &self.velocities,
            fitness: &scratch.fitness,
            personal_best_fitness: &self.best_fitness,
        });
        observer.observe_state(self);
        Ok(())
    }

    /// The polish of the global best after the last generation (see
    /// [`crate::ConfigBuilder::polish`]): its evaluations are counted, and a polished point
    /// better by Deb's order and by the ε-level order at `epsilon` replaces the global best's
    /// personal best, so the global best stays that particle.
    fn polish<F: Fitness + ?Sized>(&mut self, fitness: &F, epsilon: f64) {
        let i = self.global_index;
        let dimension = self.config.dimension();
        let k = self.constraint_count;
        let start = crate::polish::Point {
            position: self.global_position().to_vec(),
            cost: self.global_fitness(),
            constraints: self.global_constraints().to_vec(),
            violation: self.global_violation(),
        };
        let outcome = crate::polish::polish(
            fitness,
            &start,
            &self.config.lower,
            &self.config.upper,
            self.config.polish,
            &self.ranking,
        );
        self.evaluations += outcome.evaluations;
        self.failed += outcome.failed;
        self.polish_evaluations = outcome.evaluations;
        if let Some(best) = outcome.best
            && better(best.violation, best.cost, start.violation, start.cost, 0.0)
            && better(
                best.violation,
                best.cost,
                start.violation,
                start.cost,
                epsilon,
            )
        {
            if let Some(x) = self
                .best_positions
                .get_mut(i * dimension..(i + 1) * dimension)
            {
                x.copy_from_slice(&best.position);
            }
            if let Some(g) = self.best_constraints.get_mut(i * k..(i + 1) * k) {
                g.copy_from_slice(&best.constraints);
            }
            if let (Some(f), Some(v)) =
                (self.best_fitness.get_mut(i), self.best_violation.get_mut(i))
            {
                *f = best.cost;
                *v = best.violation;
            }
        }
    }

    /// The stopping rules after generation `self.generation`; updates the stall memory.
    fn stopping_rules(&mut self, violation: f64, fitness: f64) -> Option<StopReason> {
        let config = &self.config;
        if violation == 0.0 && config.target_fitness.is_some_and(|t| fitness <= t) {
            return Some(StopReason::TargetReached);
        }
        if let Some(stall) = config.stall {
            let memory = &mut self.stall;
            let (reference_violation, reference) =
                (memory.reference_violation, memory.reference_fitness);
            let improved = if reference_violation > 0.0 {
                // The reference is infeasible: becoming feasible counts, and so does a relative
                // decrease of the violation.
                violation == 0.0
                    || if reference_violation.is_finite() {
                        violation < reference_violation - stall.tolerance * reference_violation
                    } else {
                        violation < reference_violation
                    }
            } else if reference.is_finite() {
                fitness < reference - stall.tolerance * reference.abs()
            } else {
                fitness < reference
            };
            if improved || self.generation == 0 {
                memory.reference_violation = violation;
                memory.reference_fitness = fitness;
                memory.count = 0;
            } else {
                memory.count += 1;
                if memory.count >= stall.generations {
                    return Some(StopReason::Stalled);
                }
            }
        }
        if self.generation >= config.max_generations {
            return Some(StopReason::MaxGenerations);
        }
        None
    }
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
    /// Runs on the calling thread and, as [`Parallelism`] decides, on the current rayon pool;
    /// the result is the same for any number of threads and any [`Parallelism`].
    /// Equivalent to [`Pso::start`] then [`Pso::resume`].
    ///
    /// # Errors
    /// [`PsoError::ScheduleOutOfRange`] if a custom inertia schedule leaves its declared range;
    /// [`PsoError::TooManyConstraints`] if `m · k` constraint values cannot be allocated.
    /// Fitness failures are not errors: they rank as `+∞` and are counted.
    pub fn run<F, O>(&self, fitness: &F, observer: &mut O) -> Result<PsoResult, PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        let k = self.constraint_count(fitness)?;
        let mut scratch = Scratch::new(self.config.swarm_size, k);
        let state = self.start_with(fitness, k, &mut scratch, observer)?;
        self.finish(state, fitness, &mut scratch, observer)
    }

    /// Starts a run: calls [`Observer::observe_init`], runs generation 0 (the initial swarm
    /// and its evaluation), reports it, and returns the state after it.
    ///
    /// # Errors
    /// As [`Pso::run`].
    pub fn start<F, O>(&self, fitness: &F, observer: &mut O) -> Result<State, PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        let k = self.constraint_count(fitness)?;
        let mut scratch = Scratch::new(self.config.swarm_size, k);
        self.start_with(fitness, k, &mut scratch, observer)
    }

    /// Runs one more generation of `state` (Eqs. 11–13, evaluation, bests, stopping rules)
    /// and reports it to `observer`. Each call allocates its per-generation buffers;
    /// [`Pso::resume`] allocates them once.
    ///
    /// # Errors
    /// [`PsoError::RunFinished`] if a stopping rule already fired (then
    /// [`State::result`] is the result); the errors of [`Pso::resume`] for a state of another
    /// configuration or fitness; [`PsoError::ScheduleOutOfRange`], leaving `state` unchanged.
    ///
    /// The solver's [`Parallelism`] replaces the state's (it is not part of a run's identity).
    pub fn step<F, O>(
        &self,
        state: &mut State,
        fitness: &F,
        observer: &mut O,
    ) -> Result<(), PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        self.check(state, fitness)?;
        state.config.parallelism = self.config.parallelism;
        if state.stop.is_some() {
            return Err(PsoError::RunFinished {
                generation: state.generation,
            });
        }
        let mut scratch = Scratch::new(self.config.swarm_size, state.constraint_count);
        let next = state.generation + 1;
        state.advance(next, fitness, &mut scratch, observer)
    }

    /// Runs `state` to its end, reporting each further generation and the result to
    /// `observer` (without [`Observer::observe_init`]: the run was started before), and
    /// returns the result. A state saved after generation `G` of a run and resumed gives, bit
    /// for bit, the result and the generations `G+1 ..` of the uninterrupted run, on any
    /// number of threads. The solver's [`Parallelism`] replaces the state's: it is no part of
    /// the checkpoint's identity and does not change the result.
    ///
    /// # Errors
    /// [`PsoError::CheckpointMismatch`] if `state` was made with another configuration (the
    /// error names the first setting that differs; a custom inertia schedule is compared by its
    /// range and its weights at `G = 0 ..= G_max`);
    /// [`PsoError::CheckpointConstraints`] if `fitness` declares another number of
    /// constraints; otherwise as [`Pso::run`].
    pub fn resume<F, O>(
        &self,
        mut state: State,
        fitness: &F,
        observer: &mut O,
    ) -> Result<PsoResult, PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        self.check(&state, fitness)?;
        state.config.parallelism = self.config.parallelism;
        let mut scratch = Scratch::new(self.config.swarm_size, state.constraint_count);
        self.finish(state, fitness, &mut scratch, observer)
    }

    fn start_with<F, O>(
        &self,
        fitness: &F,
        k: usize,
        scratch: &mut Scratch<F::Error>,
        observer: &mut O,
    ) -> Result<State, PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        observer.observe_init(&self.config);
        let mut state = State::initial(&self.config, k, fitness.equality_count());
        state.advance(0, fitness, scratch, observer)?;
        Ok(state)
    }

    /// Checks that `state` belongs to this configuration and to `fitness`.
    fn check<F: Fitness + ?Sized>(&self, state: &State, fitness: &F) -> Result<(), PsoError> {
        if let Some(field) = self.config.first_difference(&state.config) {
            return Err(PsoError::CheckpointMismatch { field });
        }
        let k = fitness.constraint_count();
        if k != state.constraint_count {
            return Err(PsoError::CheckpointConstraints {
                saved: state.constraint_count,
                fitness: k,
            });
        }
        let e = fitness.equality_count();
        if e != state.ranking.equalities {
            return Err(PsoError::CheckpointEqualities {
                saved: state.ranking.equalities,
                fitness: e,
            });
        }
        Ok(())
    }

    /// Runs generations until a stopping rule fires, then reports the result.
    fn finish<F, O>(
        &self,
        mut state: State,
        fitness: &F,
        scratch: &mut Scratch<F::Error>,
        observer: &mut O,
    ) -> Result<PsoResult, PsoError>
    where
        F: Fitness + ?Sized,
        O: Observer + ?Sized,
    {
        loop {
            if let Some(stop_reason) = state.stop {
                let result = state.result_with(stop_reason);
                observer.observe_final(&result);
                return Ok(result);
            }
            let next = state.generation + 1;
            state.advance(next, fitness, scratch, observer)?;
        }
    }

    /// `k` of `fitness`, checked to fit in memory with the swarm.
    fn constraint_count<F: Fitness + ?Sized>(&self, fitness: &F) -> Result<usize, PsoError> {
        let k = fitness.constraint_count();
        let equalities = fitness.equality_count();
        if equalities > k {
            return Err(PsoError::EqualityCount {
                equalities,
                constraints: k,
            });
        }
        let m = self.config.swarm_size;
        let values = m.checked_mul(k.max(1));
        if values.is_none_or(|n| n > isize::MAX as usize / std::mem::size_of::<f64>()) {
            return Err(PsoError::TooManyConstraints {
                swarm_size: m,
                constraints: k,
            });
        }
        Ok(k)
    }
}

/// The `f64` that `rand`'s `StandardUniform` makes of the 64-bit draw `word` (`rng.random()`):
/// its top 53 bits, converted exactly, times `2^-53`; uniform in `[0, 1)`.
///
/// The same value without an integer conversion, which AVX2 and SSE2 have no vector
/// instruction for (the compiler converted lane by lane): the low 52 of the 53 bits as the
/// fraction of a float in `[1, 2)`, minus 1, plus the top bit, halved, each step exact. Where
/// the instruction set has the conversion, the update uses [`unit_converted`].
#[inline(always)]
fn unit(word: u64) -> f64 {
    let low = f64::from_bits(0x3ff0_0000_0000_0000 | ((word >> 11) & ((1 << 52) - 1))) - 1.0;
    let top = if word >> 63 == 1 { 1.0 } else { 0.0 };
    (low + top) * 0.5
}

/// [`unit()`] with the integer conversion: `StandardUniform`'s own formula.
#[inline(always)]
pub(crate) fn unit_converted(word: u64) -> f64 {
    (1.0 / (1u64 << 53) as f64) * (word >> 11) as f64
}

/// The 64-bit draw of two consecutive words of a stream, the first one low (`next_u64`).
#[inline(always)]
pub(crate) fn draw(pair: &[u32]) -> u64 {
    u64::from(pair[0]) | (u64::from(pair[1]) << 32)
}

/// The instruction set of the update: the CPU's best one (`pulp::Arch::new`), or, in this
/// crate's unit tests, the portable build when a test asks for it. The results are the same
/// on every instruction set.
fn arch() -> pulp::Arch {
    #[cfg(test)]
    if tests::PORTABLE.get() {
        return pulp::Arch::Scalar;
    }
    pulp::Arch::new()
}

/// Eqs. (11)–(12) for the particles of a batch, compiled (everything below [`WithIsa::run`] is
/// inlined) for the instruction set it is dispatched on.
struct UpdateBatch<'a> {
    positions: &'a mut [f64],
    velocities: &'a mut [f64],
    best_positions: &'a [f64],
    rngs: &'a mut [Stream],
    dimension: usize,
    update: &'a Update<'a>,
}

impl WithIsa for UpdateBatch<'_> {
    type Output = ();

    #[inline(always)]
    fn run<I: Isa>(self, isa: I) {
        let dimension = self.dimension;
        for (((x, v), p), rng) in self
            .positions
            .chunks_exact_mut(dimension)
            .zip(self.velocities.chunks_exact_mut(dimension))
            .zip(self.best_positions.chunks_exact(dimension))
            .zip(self.rngs.iter_mut())
        {
            update_particle(x, v, p, rng, self.update, isa);
        }
    }
}

/// Eqs. (11) and (12) for one particle, then the velocity and position bounds.
///
/// Per dimension, `r1` then `r2` are drawn from the particle's stream, each from two words
/// ([`draw`], made an `f64` by [`unit()`] or [`unit_converted`]); the words of as many
/// dimensions as the stream's buffer holds are read there at once (`Stream::take_most`), never
/// copied. Inlined, so that it is compiled for the caller's instruction set, whose steps `isa`
/// gives.
#[inline(always)]
fn update_particle(
    position: &mut [f64],
    velocity: &mut [f64],
    personal_best: &[f64],
    rng: &mut Stream,
    update: &Update<'_>,
    isa: impl Isa,
) {
    // The position bounds as selects, without branches, so that the loop vectorizes: clamp
    // stops a position past a bound there with velocity 0, reflect mirrors it back inside and
    // reverses the velocity.
    match update.boundary {
        Boundary::Clamp => update_within(
            position,
            velocity,
            personal_best,
            rng,
            update,
            isa,
            clamp_at,
        ),
        Boundary::Reflect => update_within(
            position,
            velocity,
            personal_best,
            rng,
            update,
            isa,
            reflect_at,
        ),
    }
}

/// [`Boundary::Clamp`] for one dimension: a position past a bound stops there with velocity
/// 0. Selects without control flow, so that a block's lanes vectorize.
#[inline(always)]
pub(crate) fn clamp_at(pos: f64, vel: f64, lo: f64, hi: f64) -> (f64, f64) {
    let below = pos < lo;
    let above = pos > hi;
    let x = if above { hi } else { pos };
    let x = if below { lo } else { x };
    let v = if below | above { 0.0 } else { vel };
    (x, v)
}

/// [`Boundary::Reflect`] for one dimension: a position past a bound is mirrored back inside
/// (clamped at the opposite bound if it overshoots) and the velocity reverses.
#[inline(always)]
pub(crate) fn reflect_at(pos: f64, vel: f64, lo: f64, hi: f64) -> (f64, f64) {
    let below = pos < lo;
    let above = pos > hi;
    let low = (2.0 * lo - pos).min(hi);
    let high = (2.0 * hi - pos).max(lo);
    let x = if above { high } else { pos };
    let x = if below { low } else { x };
    let v = if below | above { -vel } else { vel };
    (x, v)
}

/// [`update_particle`] with the position bound `bound(position, velocity, lower, upper)`, which
/// returns the bounded position and velocity.
#[inline(always)]
fn update_within(
    position: &mut [f64],
    velocity: &mut [f64],
    personal_best: &[f64],
    rng: &mut Stream,
    update: &Update<'_>,
    isa: impl Isa,
    bound: impl Fn(f64, f64, f64, f64) -> (f64, f64),
) {
    let Update {
        inertia,
        c1,
        c2,
        global_best,
        lower,
        upper,
        velocity_max,
        boundary: _,
        arch: _,
    } = *update;
    let coefficients = [inertia, c1, c2];
    let n = position.len();
    let mut j = 0;
    while j < n {
        // The words of as many of the next dimensions as the stream's buffer holds, read
        // there; a dimension whose words the buffer splits (never, when every draw takes
        // whole dimensions) gets its words copied.
        let mut split = [0u32; 4];
        let words = match rng.take_most(4 * (n - j), 4, isa) {
            Some(words) => words,
            None => {
                rng.fill(&mut split, isa);
                &split
            }
        };
        let m = words.len() / 4;
        let range = j..j + m;
        update_dims(
            &mut position[range.clone()],
            &mut velocity[range.clone()],
            [
                &personal_best[range.clone()],
                &global_best[range.clone()],
                &lower[range.clone()],
                &upper[range.clone()],
                &velocity_max[range],
            ],
            words,
            coefficients,
            &bound,
            isa,
        );
        j += m;
    }
}

/// Eqs. (11) and (12) and the bounds on every dimension of `x` and `v`, with `[p, g, lower,
/// upper, v_max]` and four words per dimension (`r1`, then `r2`).
///
/// By blocks of [`LANES`] dimensions as arrays, so that every block compiles to straight
/// vector code (left to itself, the compiler ran the tail of a 30-dimension particle past its
/// unrolled vector loop as scalar code with branches). The last `r` dimensions come from the
/// block that ends the range, computed from the values before the blocks in place change its
/// first dimensions; a range shorter than a block runs dimension by dimension.
#[inline(always)]
fn update_dims(
    x: &mut [f64],
    v: &mut [f64],
    [p, g, lo, hi, v_max]: [&[f64]; 5],
    words: &[u32],
    coefficients: [f64; 3],
    bound: &impl Fn(f64, f64, f64, f64) -> (f64, f64),
    isa: impl Isa,
) {
    let n = x.len();
    if n < LANES {
        for j in 0..n {
            (x[j], v[j]) = update_one(
                (x[j], v[j], p[j], g[j]),
                (lo[j], hi[j], v_max[j]),
                &words[4 * j..4 * j + 4],
                coefficients,
                bound,
                isa,
            );
        }
        return;
    }
    let r = n % LANES;
    let rows = |j: usize| [&p[j..], &g[j..], &lo[j..], &hi[j..], &v_max[j..]];
    let tail = (r > 0).then(|| {
        let j = n - LANES;
        update_block(
            &x[j..],
            &v[j..],
            rows(j),
            &words[4 * j..],
            coefficients,
            bound,
            isa,
        )
    });
    for j in (0..n - r).step_by(LANES) {
        let (xs, vs) = update_block(
            &x[j..],
            &v[j..],
            rows(j),
            &words[4 * j..],
            coefficients,
            bound,
            isa,
        );
        x[j..j + LANES].copy_from_slice(&xs);
        v[j..j + LANES].copy_from_slice(&vs);
    }
    if let Some((xs, vs)) = tail {
        let j = n - LANES;
        #[expect(
            clippy::manual_memcpy,
            reason = "measured faster than `copy_from_slice`, whose variable length calls `memmove`, \
                      and than selects over the whole block"
        )]
        for i in LANES - r..LANES {
            x[j + i] = xs[i];
            v[j + i] = vs[i];
        }
    }
}

/// Eqs. (11) and (12) and the bounds on the first [`LANES`] dimensions of `x` and `v`, with
/// `[p, g, lower, upper, v_max]` and four words per dimension (`r1`, then `r2`): the new
/// positions and velocities.
#[inline(always)]
fn update_block(
    x: &[f64],
    v: &[f64],
    [p, g, lo, hi, v_max]: [&[f64]; 5],
    words: &[u32],
    coefficients: [f64; 3],
    bound: &impl Fn(f64, f64, f64, f64) -> (f64, f64),
    isa: impl Isa,
) -> ([f64; LANES], [f64; LANES]) {
    let (x, v, p, g) = (&x[..LANES], &v[..LANES], &p[..LANES], &g[..LANES]);
    let (lo, hi, v_max) = (&lo[..LANES], &hi[..LANES], &v_max[..LANES]);
    let words = &words[..4 * LANES];
    let (mut xs, mut vs) = ([0.0; LANES], [0.0; LANES]);
    for j in 0..LANES {
        (xs[j], vs[j]) = update_one(
            (x[j], v[j], p[j], g[j]),
            (lo[j], hi[j], v_max[j]),
            &words[4 * j..4 * j + 4],
            coefficients,
            bound,
            isa,
        );
    }
    (xs, vs)
}

/// Eqs. (11) and (12) and the bounds for one dimension: `(x, v, p, g)`, `(lower, upper,
/// v_max)`, its four words (`r1`, then `r2`) and `[inertia, c1, c2]`; the new `(x, v)`.
#[inline(always)]
fn update_one(
    (x0, v0, p, g): (f64, f64, f64, f64),
    (lo, hi, v_max): (f64, f64, f64),
    words: &[u32],
    [inertia, c1, c2]: [f64; 3],
    bound: &impl Fn(f64, f64, f64, f64) -> (f64, f64),
    isa: impl Isa,
) -> (f64, f64) {
    let unit = |word| {
        if isa.converts_u64() {
            unit_converted(word)
        } else {
            unit(word)
        }
    };
    let (r1, r2) = (unit(draw(&words[..2])), unit(draw(&words[2..4])));
    move_dimension(
        (x0, v0, p, g),
        (lo, hi, v_max),
        (r1, r2),
        [inertia, c1, c2],
        bound,
    )
}

/// Eqs. (11) and (12) and the bounds for one dimension with its draws `(r1, r2)`: the law of
/// the particle move, shared by [`Pso`] and [`crate::Mopso`] (whose `g` is its leader).
#[inline(always)]
pub(crate) fn move_dimension(
    (x0, v0, p, g): (f64, f64, f64, f64),
    (lo, hi, v_max): (f64, f64, f64),
    (r1, r2): (f64, f64),
    [inertia, c1, c2]: [f64; 3],
    bound: &impl Fn(f64, f64, f64, f64) -> (f64, f64),
) -> (f64, f64) {
    // Eq. (11) with χ1 = C1·r1, χ2 = C2·r2.
    let vel = inertia * v0 + c1 * r1 * (p - x0) + c2 * r2 * (g - x0);
    // `vel.clamp(-v_max, v_max)` without its check that `-v_max <= v_max`, which the builder
    // guarantees (`v_max > 0`); the check's panic path would keep the loop from being
    // vectorized.
    let vel = if vel < -v_max { -v_max } else { vel };
    let vel = if vel > v_max { v_max } else { vel };
    // Eq. (12).
    bound(x0 + vel, vel, lo, hi)
}

/// Dimensions per block of [`update_block`]: one AVX-512 vector of `f64`.
const LANES: usize = 8;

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
    use std::cell::Cell;

    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    thread_local! {
        /// Whether [`arch`] gives the portable build on this thread.
        pub(super) static PORTABLE: Cell<bool> = const { Cell::new(false) };
    }

    #[test]
    fn deb_rules_order_feasibility_then_violation_then_cost() {
        let deb = |v: f64, c: f64, vi: f64, ci: f64| better(v, c, vi, ci, 0.0);
        // Feasible beats infeasible, whatever the costs.
        assert!(deb(0.0, 100.0, 0.1, -100.0));
        assert!(!deb(0.1, -100.0, 0.0, 100.0));
        // Two feasible: by cost, strictly.
        assert!(deb(0.0, 1.0, 0.0, 2.0));
        assert!(!deb(0.0, 2.0, 0.0, 2.0));
        // Two infeasible: by violation, then by cost; a full tie keeps the incumbent.
        assert!(deb(0.5, 9.0, 1.0, 0.0));
        assert!(deb(1.0, 0.0, 1.0, 9.0));
        assert!(!deb(1.0, 9.0, 1.0, 9.0));
        // The empty best (+∞, +∞) loses to any success, even one of infinite violation.
        assert!(deb(f64::INFINITY, 3.0, f64::INFINITY, f64::INFINITY));
        assert!(!deb(
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY,
            f64::INFINITY
        ));
    }

    #[test]
    fn epsilon_level_compares_by_cost_within_epsilon() {
        // Both within ε: by cost, even against a feasible incumbent.
        assert!(better(0.05, 1.0, 0.0, 2.0, 0.1));
        assert!(!better(0.05, 2.0, 0.0, 2.0, 0.1));
        // One outside ε: by violation.
        assert!(!better(0.2, 1.0, 0.0, 2.0, 0.1));
        assert!(better(0.0, 2.0, 0.2, 1.0, 0.1));
    }

    #[test]
    fn equalities_and_scales_enter_the_violation() {
        let ranking = Ranking {
            scales: vec![2.0, 1.0, 10.0],
            equalities: 1,
            tolerance: 1e-4,
        };
        // g0 = 1 (scale 2), g1 satisfied, |h| = 0.5 → 0.5 − 1e-4 (scale 10).
        let expected = 0.5 + (0.5 - 1e-4) / 10.0;
        assert_eq!(ranking.violation(&[1.0, -1.0, -0.5]), expected);
        assert_eq!(ranking.violation(&[0.0, 0.0, 5e-5]), 0.0);
        let rows = [[3.0, -1.0, 0.2], [1.0, -2.0, -4.0]];
        let scales = ranking.scales(rows.iter().map(|r| &r[..]), 3);
        assert_eq!(scales, vec![3.0, 1.0, 4.0 - 1e-4]);
    }

    #[test]
    fn violation_sums_positive_parts_only() {
        let violation = |g: &[f64]| {
            Ranking {
                scales: Vec::new(),
                equalities: 0,
                tolerance: 1e-4,
            }
            .violation(g)
        };
        assert_eq!(violation(&[]), 0.0);
        assert_eq!(violation(&[-1.0, 0.0, -0.0]), 0.0);
        assert_eq!(violation(&[0.5, -3.0, 0.25]), 0.75);
        assert_eq!(violation(&[f64::NEG_INFINITY, 1.0]), 1.0);
        assert_eq!(violation(&[f64::INFINITY]), f64::INFINITY);
    }

    #[test]
    fn statistics_skip_non_finite_values() {
        let (mean, spread) = statistics(&[1.0, f64::INFINITY, 3.0]);
        assert_eq!(mean, Some(2.0));
        assert_eq!(spread, Some(1.0));
        assert_eq!(statistics(&[f64::INFINITY]), (None, None));
    }

    /// The update as it was written before the draws were taken in bulk: per dimension
    /// `rng.random::<f64>()` for `r1`, then for `r2`, and `f64::clamp`, with branches.
    fn update_one_draw_at_a_time(
        position: &mut [f64],
        velocity: &mut [f64],
        personal_best: &[f64],
        rng: &mut ChaCha8Rng,
        update: &Update<'_>,
    ) {
        for (j, (x, v)) in position.iter_mut().zip(velocity.iter_mut()).enumerate() {
            let r1: f64 = rng.random();
            let r2: f64 = rng.random();
            let (p, g, lo, hi) = (
                personal_best[j],
                update.global_best[j],
                update.lower[j],
                update.upper[j],
            );
            let v_max = update.velocity_max[j];
            let mut vel =
                update.inertia * *v + update.c1 * r1 * (p - *x) + update.c2 * r2 * (g - *x);
            vel = vel.clamp(-v_max, v_max);
            let mut pos = *x + vel;
            if pos < lo {
                match update.boundary {
                    Boundary::Clamp => (pos, vel) = (lo, 0.0),
                    Boundary::Reflect => (pos, vel) = ((2.0 * lo - pos).min(hi), -vel),
                }
            } else if pos > hi {
                match update.boundary {
                    Boundary::Clamp => (pos, vel) = (hi, 0.0),
                    Boundary::Reflect => (pos, vel) = ((2.0 * hi - pos).max(lo), -vel),
                }
            }
            *x = pos;
            *v = vel;
        }
    }

    /// `ChaCha8Rng::seed_from_u64(seed)` on `stream` at the 32-bit word `word`.
    fn stream_at(seed: u64, stream: u64, word: u128) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        rng.set_word_pos(word);
        rng
    }

    #[test]
    fn draws_are_chacha8rngs_random_f64() {
        // Every start in the first three 64-word buffers of rand_chacha's stream (odd ones too,
        // where a 64-bit draw straddles two words of different buffers), and counts that cross
        // one or more buffer boundaries; `fill`, `draw` then `unit` give the bits of
        // `random::<f64>()`, and both leave the stream at the same word.
        for word in 0..192 {
            for count in [1, 2, 31, 32, 33, 64, 65, 130] {
                let mut ours = Stream::new(7, 3, word);
                let mut reference = stream_at(7, 3, word);
                let mut words = vec![0u32; 2 * count];
                ours.fill(&mut words, Portable);
                for (i, pair) in words.chunks_exact(2).enumerate() {
                    let expected: f64 = reference.random();
                    assert_eq!(
                        unit(draw(pair)).to_bits(),
                        expected.to_bits(),
                        "word {word}, draw {i} of {count}"
                    );
                }
                assert_eq!(ours.word_pos(), reference.get_word_pos());
                assert_eq!(ours.word_pos(), word + 2 * count as u128);
            }
        }
    }

    #[test]
    fn unit_is_standard_uniform_at_the_extremes() {
        for word in [
            0,
            1,
            1 << 11,
            (1 << 11) - 1,
            u64::MAX,
            u64::MAX >> 1,
            1 << 63,
        ] {
            let expected = (word >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            assert_eq!(unit(word).to_bits(), expected.to_bits(), "{word:#x}");
            assert_eq!(
                unit_converted(word).to_bits(),
                expected.to_bits(),
                "{word:#x}"
            );
        }
        assert!(unit(u64::MAX) < 1.0);
    }

    proptest::proptest! {
        #[test]
        fn unit_is_standard_uniform(word: u64) {
            let expected = (word >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            proptest::prop_assert_eq!(unit(word).to_bits(), expected.to_bits());
        }
    }

    #[test]
    fn bulk_update_is_the_update_one_draw_at_a_time() {
        // Dimensions around the block of the update and the stream's buffer (64 dimensions),
        // both boundaries, positions and velocities that leave the bounds on either side and
        // pass through NaN, streams at odd and even words.
        for dimension in [1, 2, 5, 7, 8, 9, 15, 30, 31, 32, 33, 64, 65, 100] {
            let lower: Vec<f64> = (0..dimension).map(|j| -1.0 - j as f64 * 0.1).collect();
            let upper: Vec<f64> = (0..dimension).map(|j| 2.0 + j as f64 * 0.05).collect();
            let velocity_max: Vec<f64> = (0..dimension).map(|j| 0.5 + j as f64 * 0.3).collect();
            let global_best: Vec<f64> = (0..dimension).map(|j| (j as f64).sin()).collect();
            let personal_best: Vec<f64> = (0..dimension).map(|j| (j as f64).cos()).collect();
            for boundary in [Boundary::Clamp, Boundary::Reflect] {
                for (word, arch) in [0, 1, 63, 64, 100, 127]
                    .into_iter()
                    .flat_map(|word| [(word, pulp::Arch::Scalar), (word, pulp::Arch::new())])
                {
                    let update = Update {
                        inertia: 0.73,
                        c1: 1.49,
                        c2: 1.51,
                        global_best: &global_best,
                        lower: &lower,
                        upper: &upper,
                        velocity_max: &velocity_max,
                        boundary,
                        arch,
                    };
                    let mut x: Vec<f64> = (0..dimension)
                        .map(|j| match j % 7 {
                            0 => lower[j] + 0.01,
                            1 => upper[j] - 0.01,
                            2 if j == 9 => f64::NAN,
                            _ => (j as f64 * 0.37).sin(),
                        })
                        .collect();
                    let mut v: Vec<f64> = (0..dimension)
                        .map(|j| match j % 5 {
                            0 => -velocity_max[j] * 3.0,
                            1 => velocity_max[j] * 3.0,
                            _ => (j as f64 * 0.71).cos(),
                        })
                        .collect();
                    let (mut x_ref, mut v_ref) = (x.clone(), v.clone());
                    let mut rng = Stream::new(11, 2, word);
                    let mut rng_ref = stream_at(11, 2, word);
                    // Several generations, so the stream runs across buffers.
                    for generation in 0..4 {
                        dispatch(
                            arch,
                            UpdateBatch {
                                positions: &mut x,
                                velocities: &mut v,
                                best_positions: &personal_best,
                                rngs: std::slice::from_mut(&mut rng),
                                dimension,
                                update: &update,
                            },
                        );
                        update_one_draw_at_a_time(
                            &mut x_ref,
                            &mut v_ref,
                            &personal_best,
                            &mut rng_ref,
                            &update,
                        );
                        let bits =
                            |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        let at = format!(
                            "l {dimension}, {boundary:?}, word {word}, G {generation}, {arch:?}"
                        );
                        assert_eq!(bits(&x), bits(&x_ref), "positions, {at}");
                        assert_eq!(bits(&v), bits(&v_ref), "velocities, {at}");
                        assert_eq!(rng.word_pos(), rng_ref.get_word_pos(), "{at}");
                    }
                }
            }
        }
    }

    /// Every generation's positions and velocities, as bits.
    #[derive(Default)]
    struct Trace(Vec<Vec<u64>>);

    impl Observer for Trace {
        fn observe_generation(&mut self, generation: &Generation<'_>) {
            let bits = generation.positions.iter().chain(generation.velocities);
            self.0.push(bits.map(|v| v.to_bits()).collect());
        }
    }

    /// The trace and result of a run, with the update compiled portably or for the CPU.
    fn traced(config: &Config, portable: bool) -> (Trace, PsoResult) {
        let rastrigin = |x: &[f64]| {
            x.iter()
                .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos() + 10.0)
                .sum::<f64>()
        };
        PORTABLE.set(portable);
        let mut trace = Trace::default();
        let result = Pso::new(config.clone()).run(&rastrigin, &mut trace);
        PORTABLE.set(false);
        (trace, result.expect("the run succeeds"))
    }

    #[test]
    fn runs_are_the_same_portable_and_for_the_cpu() {
        // Dimensions below, at and above the block of the update, both boundaries, serial and
        // in a pool of two threads: every position and velocity of every generation has the
        // same bits whether the update is the portable build or the CPU's (AVX-512 here).
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool of two threads");
        for dimension in [1, 5, 30, 33, 70] {
            for boundary in [Boundary::Clamp, Boundary::Reflect] {
                for parallelism in [Parallelism::Serial, Parallelism::Parallel] {
                    let config = Config::builder(vec![(-5.12, 5.12); dimension])
                        .swarm_size(7)
                        .max_generations(30)
                        .batch_size(3)
                        .boundary(boundary)
                        .parallelism(parallelism)
                        .seed(dimension as u64)
                        .build()
                        .expect("a valid configuration");
                    let (portable, portable_result) = pool.install(|| traced(&config, true));
                    let (native, native_result) = pool.install(|| traced(&config, false));
                    let at = format!("l {dimension}, {boundary:?}, {parallelism:?}");
                    assert_eq!(portable.0.len(), 31, "{at}");
                    assert!(portable.0 == native.0, "{at}");
                    assert_eq!(
                        portable_result.best_fitness.to_bits(),
                        native_result.best_fitness.to_bits(),
                        "{at}"
                    );
                }
            }
        }
    }

    #[test]
    fn clamp_zeroes_velocity_and_reflect_mirrors() {
        let mut rng = Stream::new(1, 0, 0);
        let update = |boundary| Update {
            inertia: 1.0,
            c1: 0.0,
            c2: 0.0,
            global_best: &[0.0],
            lower: &[0.0],
            upper: &[1.0],
            velocity_max: &[0.5],
            boundary,
            arch: pulp::Arch::new(),
        };
        let (mut x, mut v) = ([0.9], [0.4]);
        update_particle(
            &mut x,
            &mut v,
            &[0.0],
            &mut rng,
            &update(Boundary::Clamp),
            Portable,
        );
        assert_eq!((x, v), ([1.0], [0.0]));
        let (mut x, mut v) = ([0.9], [0.4]);
        update_particle(
            &mut x,
            &mut v,
            &[0.0],
            &mut rng,
            &update(Boundary::Reflect),
            Portable,
        );
        assert!((x[0] - 0.7).abs() < 1e-12 && v == [-0.4]);
        let (mut x, mut v) = ([0.1], [-0.9]);
        update_particle(
            &mut x,
            &mut v,
            &[0.0],
            &mut rng,
            &update(Boundary::Reflect),
            Portable,
        );
        assert!((x[0] - 0.4).abs() < 1e-12 && v == [0.5], "{x:?} {v:?}");
    }
}
