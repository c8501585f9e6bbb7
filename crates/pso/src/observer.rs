//! Observers: watch a run without taking part in it (argmin style).

use crate::{Config, PsoResult, State};

/// One generation of the swarm, as seen by an [`Observer`] after the bests are updated.
///
/// Swarm statistics ([`Generation::mean_fitness`], [`Generation::fitness_spread`]) are over the
/// finite values of this generation's evaluations; an abandoned evaluation contributes its lower
/// bound (see [`crate::Evaluation::Abandoned`]), a failed one (NaN or `Err`) nothing.
#[derive(Debug, Clone, Copy)]
pub struct Generation<'a> {
    /// The generation `G` (0 for the initial swarm).
    pub generation: usize,
    /// The inertia weight `w^G` used for this generation's update (Eq. 13 by default; `w^0` for
    /// generation 0, where no update happens).
    pub inertia: f64,
    /// The global best fitness `Fit(p_g^G)` so far.
    pub best_fitness: f64,
    /// The global best position `p_g^G` so far.
    pub best_position: &'a [f64],
    /// Index of the particle holding the global best (lowest index on ties).
    pub best_particle: usize,
    /// Mean of the finite fitness values of this generation, `None` if there are none.
    pub mean_fitness: Option<f64>,
    /// Population standard deviation of the same values, `None` if there are none.
    pub fitness_spread: Option<f64>,
    /// Whether any batch of this generation was handed to the rayon pool (see
    /// [`crate::Parallelism`]); `false` when every batch ran on the calling thread. Nothing
    /// else in a generation depends on it.
    pub parallel: bool,
    /// Fitness evaluations so far, this generation included.
    pub evaluations: usize,
    /// Evaluations of this generation that were abandoned early.
    pub abandoned: usize,
    /// Evaluations of this generation that failed (NaN or `Err`).
    pub failed: usize,
    /// Evaluations of this generation that completed and are feasible (every `g_j(x) <= 0`);
    /// for an unconstrained fitness, every completed evaluation. Abandoned and failed
    /// evaluations are not counted: the constraints of an abandoned one are unknown.
    pub feasible: usize,
    /// The total violation `Σ_j max(0, g_j(p_g))` of the global best (0 when it is feasible,
    /// `+∞` while no evaluation has succeeded under constraints).
    pub best_violation: f64,
    pub(crate) dimension: usize,
    pub(crate) best_constraints: &'a [f64],
    pub(crate) personal_best_violation: &'a [f64],
    pub(crate) positions: &'a [f64],
    pub(crate) velocities: &'a [f64],
    pub(crate) fitness: &'a [f64],
    pub(crate) personal_best_fitness: &'a [f64],
}

impl<'a> Generation<'a> {
    /// Particle positions `x_i^G`, one slice per particle.
    pub fn positions(&self) -> impl ExactSizeIterator<Item = &'a [f64]> + 'a {
        self.positions.chunks_exact(self.dimension)
    }
    /// Particle velocities `v_i^G`, one slice per particle.
    pub fn velocities(&self) -> impl ExactSizeIterator<Item = &'a [f64]> + 'a {
        self.velocities.chunks_exact(self.dimension)
    }
    /// This generation's fitness per particle: the cost, the lower bound if abandoned, `+∞` if
    /// failed.
    #[must_use]
    pub fn fitness(&self) -> &'a [f64] {
        self.fitness
    }
    /// Personal best fitness `Fit(p_i^G)` per particle.
    #[must_use]
    pub fn personal_best_fitness(&self) -> &'a [f64] {
        self.personal_best_fitness
    }
    /// Total constraint violation of each personal best (all 0 when unconstrained).
    #[must_use]
    pub fn personal_best_violation(&self) -> &'a [f64] {
        self.personal_best_violation
    }
    /// The constraint values `g_j(p_g)` of the global best (empty when unconstrained).
    #[must_use]
    pub fn best_constraints(&self) -> &'a [f64] {
        self.best_constraints
    }
    /// Whether the global best is feasible.
    #[must_use]
    pub fn best_feasible(&self) -> bool {
        self.best_violation == 0.0
    }
}

/// Watches a run. All methods default to doing nothing.
pub trait Observer {
    /// Called once before generation 0.
    fn observe_init(&mut self, config: &Config) {
        let _ = config;
    }
    /// Called after every generation, 0 included.
    fn observe_generation(&mut self, generation: &Generation<'_>) {
        let _ = generation;
    }
    /// Called after every generation, right after [`Observer::observe_generation`], with the
    /// solver's whole state: the checkpoint hook. Clone it (or, with the `serde` feature,
    /// serialize it) to resume later with [`crate::Pso::resume`]. The state of the last
    /// generation has its [`State::stop_reason`] set.
    fn observe_state(&mut self, state: &State) {
        let _ = state;
    }
    /// Called once with the result.
    fn observe_final(&mut self, result: &PsoResult) {
        let _ = result;
    }
}

/// The observer that watches nothing.
impl Observer for () {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn observe_init(&mut self, config: &Config) {
        (**self).observe_init(config);
    }
    fn observe_generation(&mut self, generation: &Generation<'_>) {
        (**self).observe_generation(generation);
    }
    fn observe_state(&mut self, state: &State) {
        (**self).observe_state(state);
    }
    fn observe_final(&mut self, result: &PsoResult) {
        (**self).observe_final(result);
    }
}

/// Two observers, called in order.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn observe_init(&mut self, config: &Config) {
        self.0.observe_init(config);
        self.1.observe_init(config);
    }
    fn observe_generation(&mut self, generation: &Generation<'_>) {
        self.0.observe_generation(generation);
        self.1.observe_generation(generation);
    }
    fn observe_state(&mut self, state: &State) {
        self.0.observe_state(state);
        self.1.observe_state(state);
    }
    fn observe_final(&mut self, result: &PsoResult) {
        self.0.observe_final(result);
        self.1.observe_final(result);
    }
}

/// The owned scalar summary of one [`Generation`], as kept by [`Recorder`].
#[derive(Debug, Clone, PartialEq)]
pub struct GenerationRecord {
    /// See [`Generation::generation`].
    pub generation: usize,
    /// See [`Generation::inertia`].
    pub inertia: f64,
    /// See [`Generation::best_fitness`].
    pub best_fitness: f64,
    /// See [`Generation::best_position`].
    pub best_position: Vec<f64>,
    /// See [`Generation::mean_fitness`].
    pub mean_fitness: Option<f64>,
    /// See [`Generation::fitness_spread`].
    pub fitness_spread: Option<f64>,
    /// See [`Generation::evaluations`].
    pub evaluations: usize,
    /// See [`Generation::abandoned`].
    pub abandoned: usize,
    /// See [`Generation::failed`].
    pub failed: usize,
    /// See [`Generation::feasible`].
    pub feasible: usize,
    /// See [`Generation::best_violation`].
    pub best_violation: f64,
}

impl From<&Generation<'_>> for GenerationRecord {
    fn from(g: &Generation<'_>) -> Self {
        GenerationRecord {
            generation: g.generation,
            inertia: g.inertia,
            best_fitness: g.best_fitness,
            best_position: g.best_position.to_vec(),
            mean_fitness: g.mean_fitness,
            fitness_spread: g.fitness_spread,
            evaluations: g.evaluations,
            abandoned: g.abandoned,
            failed: g.failed,
            feasible: g.feasible,
            best_violation: g.best_violation,
        }
    }
}

/// Records a [`GenerationRecord`] per generation: the history of a run (the data of the paper's
/// Figure 8).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recorder {
    records: Vec<GenerationRecord>,
}

impl Recorder {
    /// An empty recorder.
    #[must_use]
    pub fn new() -> Self {
        Recorder::default()
    }
    /// The records, generation 0 first.
    #[must_use]
    pub fn records(&self) -> &[GenerationRecord] {
        &self.records
    }
    /// The records, by value.
    #[must_use]
    pub fn into_records(self) -> Vec<GenerationRecord> {
        self.records
    }
}

impl Observer for Recorder {
    fn observe_init(&mut self, config: &Config) {
        self.records.clear();
        self.records.reserve(config.max_generations() + 1);
    }
    fn observe_generation(&mut self, generation: &Generation<'_>) {
        self.records.push(GenerationRecord::from(generation));
    }
}
