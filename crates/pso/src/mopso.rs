//! The multi-objective solver: MOPSO-CD (Raquel and Naval 2005) over a [`MultiFitness`], with
//! constrained domination, on the crate's [`Config`] and per-particle random streams.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::archive::{
    Archive, Candidate, crowding_distances, dominates, least_crowded_first, tenth,
};
use crate::solver::{clamp_at, draw, move_dimension, reflect_at, unit_converted, violation};
use crate::stream::{Portable, Stream};
use crate::{Batch, Boundary, Config, Inertia, MultiFitness, Parallelism, PsoError};

/// The stream number of the solver's own random stream (the archive's truncation draws): the
/// last stream of the seed, which no particle (`0 .. m`) has.
pub(crate) const SOLVER_STREAM: u64 = u64::MAX;

/// A validated configuration of the multi-objective solver: the crate's [`Config`] (bounds,
/// swarm size, `G_max`, inertia schedule, `C1`, `C2`, velocity bounds, [`Boundary`], seed,
/// batch size, [`Parallelism`]) and the archive's capacity.
///
/// [`Config`]'s early-abandon setting does not apply (there are no cutoffs) and is ignored; its
/// stopping rules other than `G_max` are refused ([`PsoError::UnsupportedSetting`]).
#[derive(Debug, Clone)]
pub struct MopsoConfig {
    pub(crate) config: Config,
    pub(crate) archive_size: usize,
}

impl MopsoConfig {
    /// The mutation rate `p_m` of the mutation operator (Coello, Pulido and Lechuga 2004; the
    /// value of Raquel and Naval 2005): particles are mutated during the first `p_m · G_max`
    /// generations.
    pub const MUTATION_RATE: f64 = 0.5;

    /// `config` with an archive of at most `archive_size` non-dominated solutions (the
    /// swarm size is a common choice; MOPSO-CD used 100 particles and 100 archive members).
    ///
    /// # Errors
    /// [`PsoError::ZeroArchive`] for `archive_size == 0`; [`PsoError::UnsupportedSetting`] if
    /// `config` has a target fitness or a stall rule.
    pub fn new(config: Config, archive_size: usize) -> Result<MopsoConfig, PsoError> {
        if archive_size == 0 {
            return Err(PsoError::ZeroArchive);
        }
        if config.target_fitness.is_some() {
            return Err(PsoError::UnsupportedSetting {
                setting: "target_fitness",
            });
        }
        if config.stall.is_some() {
            return Err(PsoError::UnsupportedSetting { setting: "stall" });
        }
        Ok(MopsoConfig {
            config,
            archive_size,
        })
    }

    /// The swarm's configuration.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The archive's capacity.
    #[must_use]
    pub fn archive_size(&self) -> usize {
        self.archive_size
    }
}

/// The multi-objective particle swarm optimizer, MOPSO-CD; see the crate documentation,
/// [Multiple objectives](crate#multiple-objectives).
#[derive(Debug, Clone)]
pub struct Mopso {
    config: MopsoConfig,
}

/// One solution of the archive: a position, its objectives and its constraints.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The position `x`.
    pub position: Vec<f64>,
    /// Its objective values `f_1(x) … f_M(x)`.
    pub objectives: Vec<f64>,
    /// Its constraint values `g_j(x)` (empty when unconstrained).
    pub constraints: Vec<f64>,
    /// Its total violation `Σ_j max(0, g_j(x))`, 0 when feasible.
    pub violation: f64,
}

impl Solution {
    /// Whether every constraint holds, `g_j(x) <= 0`.
    #[must_use]
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

/// The outcome of a multi-objective run.
#[derive(Debug, Clone, PartialEq)]
pub struct MopsoResult {
    /// The archive: the non-dominated solutions found (under constrained domination, so all
    /// feasible once any feasible solution was found), sorted by their objectives
    /// lexicographically.
    pub front: Vec<Solution>,
    /// The last generation run, `G_max`.
    pub generations: usize,
    /// Evaluations, `m·(G_max + 1)`, failed ones included.
    pub evaluations: usize,
    /// Evaluations that failed (an `Err` or a NaN value); none of them entered the archive.
    pub failed_evaluations: usize,
}

impl MopsoResult {
    /// The hypervolume ([`crate::hypervolume()`]) of the feasible solutions of the front against
    /// `reference`.
    ///
    /// # Errors
    /// As [`crate::hypervolume()`].
    pub fn hypervolume(&self, reference: &[f64]) -> Result<f64, PsoError> {
        let points: Vec<&[f64]> = self
            .front
            .iter()
            .filter(|s| s.feasible())
            .map(|s| s.objectives.as_slice())
            .collect();
        crate::hypervolume(&points, reference)
    }
}

/// One generation of the multi-objective solver, as its observer sees it after the archive
/// and the personal bests are updated.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct MopsoGeneration<'a> {
    /// The generation `G` (0 for the initial swarm).
    pub generation: usize,
    /// The inertia weight `w^G` of this generation's update.
    pub inertia: f64,
    /// Evaluations so far, this generation included.
    pub evaluations: usize,
    /// Evaluations of this generation that failed.
    pub failed: usize,
    /// Evaluations of this generation that succeeded and are feasible.
    pub feasible: usize,
    /// Solutions in the archive.
    pub archive_size: usize,
    /// Whether this generation's batches went to the rayon pool (nothing else depends on it).
    pub parallel: bool,
    objective_count: usize,
    dimension: usize,
    archive_objectives: &'a [f64],
    positions: &'a [f64],
}

impl<'a> MopsoGeneration<'a> {
    /// The objective values of the archive's solutions, one slice each, in archive order.
    pub fn archive_objectives(&self) -> impl ExactSizeIterator<Item = &'a [f64]> + 'a {
        self.archive_objectives.chunks_exact(self.objective_count)
    }
    /// The particles' positions `x_i^G`, one slice each.
    pub fn positions(&self) -> impl ExactSizeIterator<Item = &'a [f64]> + 'a {
        self.positions.chunks_exact(self.dimension)
    }
}

/// Watches a multi-objective run without taking part in it; every method has an empty default.
pub trait MopsoObserver {
    /// Called once at the start of a run (not on resume).
    fn observe_init(&mut self, config: &MopsoConfig) {
        let _ = config;
    }
    /// Called after every generation, 0 included.
    fn observe_generation(&mut self, generation: &MopsoGeneration<'_>) {
        let _ = generation;
    }
    /// Called after every generation with the whole state, for checkpoints
    /// ([`Mopso::resume`]).
    fn observe_state(&mut self, state: &MopsoState) {
        let _ = state;
    }
    /// Called once with the result.
    fn observe_final(&mut self, result: &MopsoResult) {
        let _ = result;
    }
}

impl MopsoObserver for () {}

impl<O: MopsoObserver + ?Sized> MopsoObserver for &mut O {
    fn observe_init(&mut self, config: &MopsoConfig) {
        (**self).observe_init(config);
    }
    fn observe_generation(&mut self, generation: &MopsoGeneration<'_>) {
        (**self).observe_generation(generation);
    }
    fn observe_state(&mut self, state: &MopsoState) {
        (**self).observe_state(state);
    }
    fn observe_final(&mut self, result: &MopsoResult) {
        (**self).observe_final(result);
    }
}

impl<A: MopsoObserver, B: MopsoObserver> MopsoObserver for (A, B) {
    fn observe_init(&mut self, config: &MopsoConfig) {
        self.0.observe_init(config);
        self.1.observe_init(config);
    }
    fn observe_generation(&mut self, generation: &MopsoGeneration<'_>) {
        self.0.observe_generation(generation);
        self.1.observe_generation(generation);
    }
    fn observe_state(&mut self, state: &MopsoState) {
        self.0.observe_state(state);
        self.1.observe_state(state);
    }
    fn observe_final(&mut self, result: &MopsoResult) {
        self.0.observe_final(result);
        self.1.observe_final(result);
    }
}

/// The whole state of a multi-objective run after a generation: the configuration, the
/// generation, positions, velocities, personal bests (positions, objectives, constraints,
/// violations), the archive, every particle's and the solver's position in its random stream,
/// and the evaluation counters.
///
/// With the `serde` feature it implements `Serialize` and `Deserialize` (floats as IEEE-754
/// bit patterns, streams as word positions; deserialization checks consistency and returns
/// [`PsoError::InvalidCheckpoint`] inside the format's error); [`Mopso::resume`] of the state
/// after generation `G` ends bit-identical to the uninterrupted run.
#[derive(Debug, Clone)]
pub struct MopsoState {
    pub(crate) config: MopsoConfig,
    pub(crate) objective_count: usize,
    pub(crate) constraint_count: usize,
    pub(crate) generation: usize,
    pub(crate) positions: Vec<f64>,
    pub(crate) velocities: Vec<f64>,
    pub(crate) rngs: Vec<Stream>,
    pub(crate) solver_rng: Stream,
    pub(crate) best_positions: Vec<f64>,
    pub(crate) best_objectives: Vec<f64>,
    pub(crate) best_constraints: Vec<f64>,
    pub(crate) best_violation: Vec<f64>,
    pub(crate) archive: Archive,
    pub(crate) evaluations: usize,
    pub(crate) failed: usize,
    /// The last generation's cost on one thread under [`Parallelism::Auto`]; steers where the
    /// next one runs, never what it computes; not checkpointed.
    pub(crate) work: Option<Duration>,
}

/// Per-generation buffers.
struct Scratch<E> {
    objectives: Vec<f64>,
    /// `m·max(k, 1)` values, so that batches split evenly for `k = 0` too.
    constraints: Vec<f64>,
    results: Vec<Result<(), E>>,
    /// Each particle's draw for its personal-best choice.
    choices: Vec<f64>,
}

impl<E> Scratch<E> {
    fn new(m: usize, objective_count: usize, constraint_count: usize) -> Self {
        Scratch {
            objectives: vec![f64::NAN; m * objective_count],
            constraints: vec![f64::NAN; m * constraint_count.max(1)],
            results: (0..m).map(|_| Ok(())).collect(),
            choices: vec![1.0; m],
        }
    }
}

/// The `f64` in `[0, 1)` of two consecutive words, the first one low: `rand`'s
/// `StandardUniform` of the 64-bit draw (its top 53 bits times `2^-53`).
#[inline]
pub(crate) fn unit_of(pair: &[u32]) -> f64 {
    unit_converted(draw(pair))
}

/// The next uniform draw in `[0, 1)` of `rng` (two words).
pub(crate) fn next_unit(rng: &mut Stream) -> f64 {
    let mut pair = [0u32; 2];
    rng.fill(&mut pair, Portable);
    unit_of(&pair)
}

/// The per-generation constants of the particles' moves.
struct Step<'a> {
    inertia: f64,
    c1: f64,
    c2: f64,
    lower: &'a [f64],
    upper: &'a [f64],
    velocity_max: &'a [f64],
    boundary: Boundary,
    archive: &'a Archive,
    /// The archive's least crowded tenth, least crowded first: the leaders.
    leaders: &'a [usize],
    /// `(1 − G/(p_m·G_max))^1.5` during the mutation's generations.
    mutation: Option<f64>,
}

/// One batch's share of the swarm and of the per-generation buffers.
struct Lane<'a, E> {
    positions: &'a mut [f64],
    velocities: &'a mut [f64],
    best_positions: &'a [f64],
    rngs: &'a mut [Stream],
    objectives: &'a mut [f64],
    constraints: &'a mut [f64],
    results: &'a mut [Result<(), E>],
    choices: &'a mut [f64],
}

/// `$work` on every batch of `$batch` particles, the buffers cut by `$mut` and `$shared`
/// (`chunks_mut`/`chunks` on the calling thread, their `par_` forms in the pool).
macro_rules! for_each_lane {
    ($s:expr, $batch:expr, $work:expr, $mut:ident, $shared:ident) => {{
        let (n, l, m, k) = (
            $batch,
            $batch * $s.dimension,
            $batch * $s.objective_count,
            $batch * $s.stride,
        );
        $s.positions
            .$mut(l)
            .zip($s.velocities.$mut(l))
            .zip($s.best_positions.$shared(l))
            .zip($s.rngs.$mut(n))
            .zip($s.objectives.$mut(m))
            .zip($s.constraints.$mut(k))
            .zip($s.results.$mut(n))
            .zip($s.choices.$mut(n))
            .for_each(
                |(
                    (
                        (
                            ((((positions, velocities), best_positions), rngs), objectives),
                            constraints,
                        ),
                        results,
                    ),
                    choices,
                )| {
                    $work(Lane {
                        positions,
                        velocities,
                        best_positions,
                        rngs,
                        objectives,
                        constraints,
                        results,
                        choices,
                    })
                },
            );
    }};
}

/// The swarm's buffers of a generation, to be cut into lanes.
struct Swarm<'a, E> {
    dimension: usize,
    objective_count: usize,
    stride: usize,
    positions: &'a mut [f64],
    velocities: &'a mut [f64],
    best_positions: &'a [f64],
    rngs: &'a mut [Stream],
    objectives: &'a mut [f64],
    constraints: &'a mut [f64],
    results: &'a mut [Result<(), E>],
    choices: &'a mut [f64],
}

/// Moves one particle (generation `G >= 1`), drawing from its stream, in order: the leader
/// (one draw), `r1` and `r2` per dimension, the three draws of the mutation during its
/// generations (whether to mutate, the dimension, the new value), and the draw of the
/// personal-best choice, returned.
fn move_particle(
    x: &mut [f64],
    v: &mut [f64],
    p: &[f64],
    rng: &mut Stream,
    step: &Step<'_>,
    words: &mut Vec<u32>,
) -> f64 {
    let l = x.len();
    let mutation_words = if step.mutation.is_some() { 6 } else { 0 };
    words.clear();
    words.resize(2 + 4 * l + mutation_words + 2, 0);
    rng.fill(words, Portable);
    let (leader_words, rest) = words.split_at(2);
    let (dimension_words, rest) = rest.split_at(4 * l);
    let (mutation_draws, choice) = rest.split_at(mutation_words);
    // The leader: uniform over the least crowded tenth of the archive; the particle's own
    // personal best while the archive is empty.
    let g = match step.leaders.len() {
        0 => p,
        n => {
            let pick = ((unit_of(leader_words) * n as f64) as usize).min(n - 1);
            step.archive.position_of(step.leaders[pick])
        }
    };
    let bound = match step.boundary {
        Boundary::Clamp => clamp_at,
        Boundary::Reflect => reflect_at,
    };
    for (j, draws) in dimension_words.chunks_exact(4).enumerate() {
        (x[j], v[j]) = move_dimension(
            (x[j], v[j], p[j], g[j]),
            (step.lower[j], step.upper[j], step.velocity_max[j]),
            (unit_of(&draws[..2]), unit_of(&draws[2..])),
            [step.inertia, step.c1, step.c2],
            &bound,
        );
    }
    if let Some(factor) = step.mutation
        && unit_of(&mutation_draws[..2]) < factor
    {
        // Coello, Pulido and Lechuga (2004): one dimension, redrawn uniformly within a range
        // that shrinks with the generations, inside the bounds.
        let j = ((unit_of(&mutation_draws[2..4]) * l as f64) as usize).min(l - 1);
        let (lo, hi) = (step.lower[j], step.upper[j]);
        let range = (hi - lo) * factor;
        let low = (x[j] - range).max(lo);
        let high = (x[j] + range).min(hi);
        x[j] = (low + (high - low) * unit_of(&mutation_draws[4..6])).clamp(lo, hi);
    }
    unit_of(choice)
}

impl MopsoState {
    /// The configuration the state was made with.
    #[must_use]
    pub fn config(&self) -> &MopsoConfig {
        &self.config
    }
    /// The last generation evaluated, `G`.
    #[must_use]
    pub fn generation(&self) -> usize {
        self.generation
    }
    /// Whether the run has reached `G_max`.
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.generation >= self.config.config.max_generations
    }
    /// The number of objectives.
    #[must_use]
    pub fn objective_count(&self) -> usize {
        self.objective_count
    }
    /// The number of constraints.
    #[must_use]
    pub fn constraint_count(&self) -> usize {
        self.constraint_count
    }
    /// Evaluations so far.
    #[must_use]
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
    /// Solutions in the archive.
    #[must_use]
    pub fn archive_size(&self) -> usize {
        self.archive.len()
    }
    /// The result as it stands: the archive so far.
    #[must_use]
    pub fn result(&self) -> MopsoResult {
        let archive = &self.archive;
        let mut front: Vec<Solution> = (0..archive.len())
            .map(|i| Solution {
                position: archive.position_of(i).to_vec(),
                objectives: archive.objectives_of(i).to_vec(),
                constraints: archive.constraints_of(i).to_vec(),
                violation: archive.violations.get(i).copied().unwrap_or(f64::INFINITY),
            })
            .collect();
        front.sort_by(|a, b| {
            let objectives = a
                .objectives
                .iter()
                .zip(&b.objectives)
                .map(|(a, b)| a.total_cmp(b))
                .find(|o| o.is_ne());
            objectives
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.violation.total_cmp(&b.violation))
        });
        MopsoResult {
            front,
            generations: self.generation,
            evaluations: self.evaluations,
            failed_evaluations: self.failed,
        }
    }

    /// Generation 0 before its evaluation: each particle's stream gives its `l` positions and
    /// its `l` velocities, as for [`crate::Pso`]; no personal best yet.
    fn initial(config: &MopsoConfig, objective_count: usize, constraint_count: usize) -> Self {
        let c = &config.config;
        let (m, l) = (c.swarm_size, c.dimension());
        let mut rngs: Vec<Stream> = (0..m).map(|i| Stream::new(c.seed, i as u64, 0)).collect();
        let mut positions = Vec::with_capacity(m * l);
        let mut velocities = Vec::with_capacity(m * l);
        let mut words = vec![0u32; 2 * l];
        for rng in &mut rngs {
            rng.fill(&mut words, Portable);
            for ((lo, hi), pair) in c.lower.iter().zip(&c.upper).zip(words.chunks(2)) {
                positions.push((lo + (hi - lo) * unit_of(pair)).clamp(*lo, *hi));
            }
            rng.fill(&mut words, Portable);
            for (v_max, pair) in c.velocity_max.iter().zip(words.chunks(2)) {
                velocities.push(v_max * (2.0 * unit_of(pair) - 1.0));
            }
        }
        MopsoState {
            objective_count,
            constraint_count,
            generation: 0,
            best_positions: positions.clone(),
            positions,
            velocities,
            rngs,
            solver_rng: Stream::new(c.seed, SOLVER_STREAM, 0),
            // No personal best yet: infinitely violating, so that any success dominates it.
            best_objectives: vec![f64::INFINITY; m * objective_count],
            best_constraints: vec![f64::NAN; m * constraint_count],
            best_violation: vec![f64::INFINITY; m],
            archive: Archive::new(config.archive_size, l, objective_count, constraint_count),
            evaluations: 0,
            failed: 0,
            work: None,
            config: config.clone(),
        }
    }

    /// Runs generation `generation`: the moves (from generation 1 on) and the evaluation in
    /// batches, then, serially in particle order, the personal bests and the archive, then
    /// the observer.
    fn advance<F, O>(
        &mut self,
        generation: usize,
        problem: &F,
        scratch: &mut Scratch<F::Error>,
        observer: &mut O,
    ) -> Result<(), PsoError>
    where
        F: MultiFitness + ?Sized,
        O: MopsoObserver + ?Sized,
    {
        let c = &self.config.config;
        let inertia = c.inertia.weight(generation, c.max_generations);
        if let Inertia::Custom(_) = c.inertia {
            let (min, max) = c.inertia.range();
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
        let parallel = self.move_and_evaluate(generation, inertia, problem, scratch);
        let (failed, feasible) = self.absorb(generation, scratch);
        observer.observe_generation(&MopsoGeneration {
            generation,
            inertia,
            evaluations: self.evaluations,
            failed,
            feasible,
            archive_size: self.archive.len(),
            parallel,
            objective_count: self.objective_count,
            dimension: self.config.config.dimension(),
            archive_objectives: &self.archive.objectives,
            positions: &self.positions,
        });
        observer.observe_state(self);
        Ok(())
    }

    /// The moves of generation `generation >= 1` and the evaluation of every particle, in the
    /// configured batches, on the calling thread or in the rayon pool as the parallelism
    /// decides; returns whether the pool ran them.
    fn move_and_evaluate<F: MultiFitness + ?Sized>(
        &mut self,
        generation: usize,
        inertia: f64,
        problem: &F,
        scratch: &mut Scratch<F::Error>,
    ) -> bool {
        let c = &self.config.config;
        let (m, l) = (c.swarm_size, c.dimension());
        let (objective_count, k) = (self.objective_count, self.constraint_count);
        let batch = c.batch_size.min(m).max(1);
        let distances = crowding_distances(&self.archive.objectives, objective_count);
        let mut leaders = least_crowded_first(&distances);
        leaders.truncate(tenth(leaders.len()));
        let window = MopsoConfig::MUTATION_RATE * c.max_generations as f64;
        let mutation = (generation as f64) < window;
        let step = Step {
            inertia,
            c1: c.individual_acceleration,
            c2: c.social_acceleration,
            lower: &c.lower,
            upper: &c.upper,
            velocity_max: &c.velocity_max,
            boundary: c.boundary,
            archive: &self.archive,
            leaders: &leaders,
            mutation: mutation.then(|| {
                let t = 1.0 - generation as f64 / window;
                t * t.sqrt()
            }),
        };
        let work = |lane: Lane<'_, F::Error>| {
            if generation > 0 {
                let mut words = Vec::new();
                for (((x, v), p), (rng, choice)) in lane
                    .positions
                    .chunks_exact_mut(l)
                    .zip(lane.velocities.chunks_exact_mut(l))
                    .zip(lane.best_positions.chunks_exact(l))
                    .zip(lane.rngs.iter_mut().zip(lane.choices.iter_mut()))
                {
                    *choice = move_particle(x, v, p, rng, &step, &mut words);
                }
            }
            lane.objectives.fill(f64::NAN);
            let n = lane.results.len();
            let constraints = lane.constraints.get_mut(..n * k).unwrap_or_default();
            constraints.fill(f64::NAN);
            for result in lane.results.iter_mut() {
                *result = Ok(());
            }
            problem.evaluate_batch(
                Batch::new(lane.positions, l, None),
                lane.objectives,
                constraints,
                lane.results,
            );
        };
        let parallel = match c.parallelism {
            Parallelism::Serial => false,
            Parallelism::Parallel => true,
            _ => {
                let threshold = if rayon::current_thread_index().is_some() {
                    Parallelism::AUTO_THRESHOLD_IN_POOL
                } else {
                    Parallelism::AUTO_THRESHOLD
                };
                self.work.is_some_and(|cost| cost >= threshold) && rayon::current_num_threads() > 1
            }
        };
        let swarm = Swarm {
            dimension: l,
            objective_count,
            stride: k.max(1),
            positions: &mut self.positions,
            velocities: &mut self.velocities,
            best_positions: &self.best_positions,
            rngs: &mut self.rngs,
            objectives: &mut scratch.objectives,
            constraints: &mut scratch.constraints,
            results: &mut scratch.results,
            choices: &mut scratch.choices,
        };
        let cost = if parallel {
            let nanos = AtomicU64::new(0);
            for_each_lane!(
                swarm,
                batch,
                |lane| {
                    let start = Instant::now();
                    work(lane);
                    let elapsed = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
                    nanos.fetch_add(elapsed, Ordering::Relaxed);
                },
                par_chunks_mut,
                par_chunks
            );
            Duration::from_nanos(nanos.into_inner())
        } else {
            let start = Instant::now();
            for_each_lane!(swarm, batch, work, chunks_mut, chunks);
            start.elapsed()
        };
        self.work = Some(cost);
        self.evaluations += m;
        parallel
    }

    /// Serially in particle order: counts the failures, replaces personal bests (by
    /// constrained domination, and by the particle's draw, with probability 1/2, when neither
    /// dominates) and offers every successful evaluation to the archive. Returns the failed
    /// and the feasible evaluations of the generation.
    fn absorb<E>(&mut self, generation: usize, scratch: &Scratch<E>) -> (usize, usize) {
        let (m, l) = (
            self.config.config.swarm_size,
            self.config.config.dimension(),
        );
        let (mo, k) = (self.objective_count, self.constraint_count);
        let stride = k.max(1);
        let (mut failed, mut feasible) = (0, 0);
        for i in 0..m {
            let f = scratch
                .objectives
                .get(i * mo..(i + 1) * mo)
                .unwrap_or_default();
            let g = scratch
                .constraints
                .get(i * stride..i * stride + k)
                .unwrap_or_default();
            let ok = scratch.results.get(i).is_some_and(Result::is_ok);
            if !ok || f.iter().chain(g).any(|v| v.is_nan()) {
                failed += 1;
                continue;
            }
            let v = violation(g);
            if v == 0.0 {
                feasible += 1;
            }
            let best_f = self
                .best_objectives
                .get(i * mo..(i + 1) * mo)
                .unwrap_or_default();
            let best_v = self.best_violation.get(i).copied().unwrap_or(f64::INFINITY);
            let replace = if dominates(f, v, best_f, best_v) {
                true
            } else if dominates(best_f, best_v, f, v) {
                false
            } else {
                generation > 0 && scratch.choices.get(i).is_some_and(|u| *u < 0.5)
            };
            let x = self.positions.get(i * l..(i + 1) * l).unwrap_or_default();
            if replace {
                if let Some(best) = self.best_positions.get_mut(i * l..(i + 1) * l) {
                    best.copy_from_slice(x);
                }
                if let Some(best) = self.best_objectives.get_mut(i * mo..(i + 1) * mo) {
                    best.copy_from_slice(f);
                }
                if let Some(best) = self.best_constraints.get_mut(i * k..(i + 1) * k) {
                    best.copy_from_slice(g);
                }
                if let Some(best) = self.best_violation.get_mut(i) {
                    *best = v;
                }
            }
            let candidate = Candidate {
                position: x,
                objectives: f,
                constraints: g,
                violation: v,
            };
            self.archive.offer(candidate, &mut self.solver_rng);
        }
        self.failed += failed;
        (failed, feasible)
    }
}

impl Mopso {
    /// A solver for a validated configuration.
    #[must_use]
    pub fn new(config: MopsoConfig) -> Self {
        Mopso { config }
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &MopsoConfig {
        &self.config
    }

    /// Runs `problem` for `G_max` generations, reporting every generation to `observer`, and
    /// returns the archive. The result is bit-identical on any number of threads and for any
    /// [`Parallelism`].
    ///
    /// # Errors
    /// [`PsoError::NoObjectives`] if the problem declares no objective;
    /// [`PsoError::TooManyObjectives`] if its values cannot be stored for the swarm;
    /// [`PsoError::ScheduleOutOfRange`] if a custom inertia schedule leaves its range. Failed
    /// evaluations are not errors: they are counted.
    pub fn run<F, O>(&self, problem: &F, observer: &mut O) -> Result<MopsoResult, PsoError>
    where
        F: MultiFitness + ?Sized,
        O: MopsoObserver + ?Sized,
    {
        let state = self.start(problem, observer)?;
        self.resume(state, problem, observer)
    }

    /// Starts a run: [`MopsoObserver::observe_init`], generation 0 (the initial swarm, its
    /// evaluation, the first archive), and the state after it.
    ///
    /// # Errors
    /// As [`Mopso::run`].
    pub fn start<F, O>(&self, problem: &F, observer: &mut O) -> Result<MopsoState, PsoError>
    where
        F: MultiFitness + ?Sized,
        O: MopsoObserver + ?Sized,
    {
        let (objective_count, k) = self.counts(problem)?;
        observer.observe_init(&self.config);
        let mut state = MopsoState::initial(&self.config, objective_count, k);
        let m = self.config.config.swarm_size;
        let mut scratch = Scratch::new(m, objective_count, k);
        state.advance(0, problem, &mut scratch, observer)?;
        Ok(state)
    }

    /// Runs one more generation of `state`.
    ///
    /// # Errors
    /// [`PsoError::RunFinished`] if the state has reached `G_max`; otherwise as
    /// [`Mopso::resume`].
    pub fn step<F, O>(
        &self,
        state: &mut MopsoState,
        problem: &F,
        observer: &mut O,
    ) -> Result<(), PsoError>
    where
        F: MultiFitness + ?Sized,
        O: MopsoObserver + ?Sized,
    {
        self.check(state, problem)?;
        if state.is_finished() {
            return Err(PsoError::RunFinished {
                generation: state.generation,
            });
        }
        state.config.config.parallelism = self.config.config.parallelism;
        let m = self.config.config.swarm_size;
        let mut scratch = Scratch::new(m, state.objective_count, state.constraint_count);
        let next = state.generation + 1;
        state.advance(next, problem, &mut scratch, observer)
    }

    /// Runs `state` to `G_max`, reporting each further generation and the result to
    /// `observer` (not [`MopsoObserver::observe_init`]), and returns the result: bit-identical
    /// to the uninterrupted run's, on any number of threads. The solver's [`Parallelism`]
    /// replaces the state's.
    ///
    /// # Errors
    /// [`PsoError::CheckpointMismatch`] if `state` was made with another configuration (or
    /// archive size); [`PsoError::CheckpointObjectives`] or
    /// [`PsoError::CheckpointConstraints`] if `problem` declares other counts; otherwise as
    /// [`Mopso::run`].
    pub fn resume<F, O>(
        &self,
        mut state: MopsoState,
        problem: &F,
        observer: &mut O,
    ) -> Result<MopsoResult, PsoError>
    where
        F: MultiFitness + ?Sized,
        O: MopsoObserver + ?Sized,
    {
        self.check(&state, problem)?;
        state.config.config.parallelism = self.config.config.parallelism;
        let m = self.config.config.swarm_size;
        let mut scratch = Scratch::new(m, state.objective_count, state.constraint_count);
        while !state.is_finished() {
            let next = state.generation + 1;
            state.advance(next, problem, &mut scratch, observer)?;
        }
        let result = state.result();
        observer.observe_final(&result);
        Ok(result)
    }

    /// The problem's objective and constraint counts, checked.
    fn counts<F: MultiFitness + ?Sized>(&self, problem: &F) -> Result<(usize, usize), PsoError> {
        let (objectives, constraints) = (problem.objective_count(), problem.constraint_count());
        if objectives == 0 {
            return Err(PsoError::NoObjectives);
        }
        let m = self.config.config.swarm_size;
        let fits = |width: usize| {
            m.checked_mul(width)
                .is_some_and(|n| n <= isize::MAX as usize / std::mem::size_of::<f64>())
        };
        if !fits(objectives) || !fits(constraints.max(1)) {
            return Err(PsoError::TooManyObjectives {
                swarm_size: m,
                objectives,
                constraints,
            });
        }
        Ok((objectives, constraints))
    }

    /// Checks that `state` belongs to this configuration and to `problem`.
    fn check<F: MultiFitness + ?Sized>(
        &self,
        state: &MopsoState,
        problem: &F,
    ) -> Result<(), PsoError> {
        if let Some(field) = self.config.config.first_difference(&state.config.config) {
            return Err(PsoError::CheckpointMismatch { field });
        }
        if self.config.archive_size != state.config.archive_size {
            return Err(PsoError::CheckpointMismatch {
                field: "archive_size",
            });
        }
        if problem.objective_count() != state.objective_count {
            return Err(PsoError::CheckpointObjectives {
                saved: state.objective_count,
                problem: problem.objective_count(),
            });
        }
        if problem.constraint_count() != state.constraint_count {
            return Err(PsoError::CheckpointConstraints {
                saved: state.constraint_count,
                fitness: problem.constraint_count(),
            });
        }
        Ok(())
    }
}
