//! The crate's single error type.

/// Everything that can go wrong when configuring or running the optimizer.
///
/// Every variant carries the offending value and its message says how to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PsoError {
    /// No search dimension was given.
    #[error("the search space has no dimension: give at least one (lower, upper) bound")]
    EmptyBounds,
    /// A position bound is NaN or infinite.
    #[error(
        "bound of dimension {dimension} is not finite ([{lower}, {upper}]): give finite lower and upper values"
    )]
    NonFiniteBound {
        /// Index of the dimension.
        dimension: usize,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// A position bound has `lower >= upper`.
    #[error(
        "bound of dimension {dimension} is inverted or empty ([{lower}, {upper}]): \
         lower must be below upper; swap them, or remove the dimension if the value is fixed"
    )]
    InvertedBound {
        /// Index of the dimension.
        dimension: usize,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// A dimension's range `upper − lower`, or that range times an acceleration coefficient,
    /// exceeds the float range, so Eq. (11) could compute ∞ − ∞ = NaN.
    #[error(
        "bound of dimension {dimension} spans too much ([{lower}, {upper}]): upper − lower, times \
         C1 or C2, overflows f64; rescale this dimension (for example search its logarithm)"
    )]
    RangeOverflow {
        /// Index of the dimension.
        dimension: usize,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// The swarm's positions (`m · l` numbers) cannot be allocated at all.
    #[error(
        "a swarm of {swarm_size} particles in {dimension} dimensions has more positions than \
         memory can address: use a smaller swarm or fewer dimensions (m · l positions must \
         fit in memory)"
    )]
    SwarmTooLarge {
        /// The swarm size `m` given.
        swarm_size: usize,
        /// The number of dimensions `l`.
        dimension: usize,
    },
    /// The swarm size `m` is zero.
    #[error("the swarm size m is 0: use at least 1 particle")]
    ZeroSwarm,
    /// The maximum number of generations `G_max` is zero.
    #[error("the maximum number of generations G_max is 0: use at least 1")]
    ZeroGenerations,
    /// The batch size is zero.
    #[error("the evaluation batch size is 0: use at least 1 (default 4)")]
    ZeroBatchSize,
    /// An inertia weight lies outside `(0, 1]`.
    #[error("inertia weight {name} = {value} is outside (0, 1]: choose a value in (0, 1]")]
    InertiaOutOfRange {
        /// Which weight (`w_min`, `w_max` or `w`).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The inertia bounds are inverted, `w_min > w_max`.
    #[error("inertia bounds are inverted: w_min = {min} > w_max = {max}; swap them")]
    InertiaInverted {
        /// The `w_min` given.
        min: f64,
        /// The `w_max` given.
        max: f64,
    },
    /// A user inertia schedule returned a weight outside the range it declared.
    #[error(
        "the inertia schedule returned w = {value} at generation {generation}, outside its declared \
         range [{min}, {max}]: fix the schedule's weight() or range()"
    )]
    ScheduleOutOfRange {
        /// The generation `G`.
        generation: usize,
        /// The weight returned.
        value: f64,
        /// The declared `w_min`.
        min: f64,
        /// The declared `w_max`.
        max: f64,
    },
    /// An acceleration coefficient is negative or not finite.
    #[error(
        "acceleration coefficient {name} = {value} is negative or not finite: use a finite value >= 0"
    )]
    InvalidCoefficient {
        /// Which coefficient (`C1` or `C2`).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The stability condition of Eq. (15) fails at its worst case `r1 = r2 = 1`, `w = w_min`.
    #[error(
        "unstable PSO (Eq. 15 at r1 = r2 = 1, w = w_min): C1 + C2 = {sum} exceeds 2(1 + w_min) = {limit} \
         by {excess}; lower C1 or C2, or raise w_min"
    )]
    Unstable {
        /// `C1 + C2`.
        sum: f64,
        /// `2 (1 + w_min)`.
        limit: f64,
        /// `sum - limit`, the (positive) amount to remove.
        excess: f64,
    },
    /// A velocity bound is not positive and finite.
    #[error(
        "velocity bound of dimension {dimension} is {value}: use a finite value > 0 (default: 10 % of the range)"
    )]
    InvalidVelocityBound {
        /// Index of the dimension.
        dimension: usize,
        /// The value given (or derived from the fraction).
        value: f64,
    },
    /// The velocity fraction is not positive and finite.
    #[error(
        "velocity fraction {value} is not a finite value > 0: use e.g. 0.1 (10 % of each range)"
    )]
    InvalidVelocityFraction {
        /// The value given.
        value: f64,
    },
    /// The number of velocity bounds differs from the number of dimensions.
    #[error("{found} velocity bounds given for {expected} dimensions: give one per dimension")]
    VelocityBoundsLength {
        /// The number of dimensions.
        expected: usize,
        /// The number of velocity bounds given.
        found: usize,
    },
    /// The target fitness is NaN.
    #[error("the target fitness is NaN: give a number (or no target)")]
    InvalidTarget,
    /// The fitness declares more constraints than can be stored for the swarm.
    #[error(
        "the fitness declares {constraints} constraints for {swarm_size} particles, more values \
         than memory can address: check Fitness::constraint_count"
    )]
    TooManyConstraints {
        /// The swarm size `m`.
        swarm_size: usize,
        /// The constraint count `k` the fitness declared.
        constraints: usize,
    },
    /// A checkpoint ([`crate::State`]) was made with another configuration than the solver's.
    #[error(
        "the checkpoint was saved with another configuration ({field} differs): resume it with \
         a Pso built from the configuration it was saved with (State::config), or start a new run"
    )]
    CheckpointMismatch {
        /// The first setting that differs, as named by the [`crate::Config`] accessors.
        field: &'static str,
    },
    /// A checkpoint holds another number of constraint values than the fitness declares.
    #[error(
        "the checkpoint holds {saved} constraint values per particle but the fitness declares \
         {fitness}: resume it with the fitness it was saved with"
    )]
    CheckpointConstraints {
        /// `k` of the checkpoint.
        saved: usize,
        /// `k` of the fitness ([`crate::Fitness::constraint_count`]).
        fitness: usize,
    },
    /// A checkpoint is not internally consistent (corrupted, edited, or from another format).
    #[error(
        "the checkpoint is invalid: {reason}; use a state saved by this version of pso, unmodified"
    )]
    InvalidCheckpoint {
        /// What is wrong with it.
        reason: String,
    },
    /// [`crate::Pso::step`] was called on a run whose stopping rule already fired.
    #[error(
        "the run already stopped at generation {generation}: take State::result, or call \
         Pso::resume, instead of Pso::step"
    )]
    RunFinished {
        /// The generation at which the run stopped.
        generation: usize,
    },
    /// The stall rule has zero generations or a tolerance that is negative or not finite.
    #[error(
        "stall rule ({generations} generations, tolerance {tolerance}) is invalid: \
         use at least 1 generation and a finite tolerance >= 0"
    )]
    InvalidStall {
        /// Generations without improvement given.
        generations: usize,
        /// Relative tolerance given.
        tolerance: f64,
    },
    /// An [`crate::EpsilonLevel`] out of range.
    #[error(
        "ε level (θ = {theta}, cp = {exponent}, fraction = {fraction}) is invalid: use \
         0 < θ <= 1, a finite cp > 0 and 0 < fraction <= 1 (EpsilonLevel::CONSTRAINED is \
         θ = 0.2, cp = 5, fraction = 0.2)"
    )]
    InvalidEpsilonLevel {
        /// θ given.
        theta: f64,
        /// cp given.
        exponent: f64,
        /// `T_c / G_max` given.
        fraction: f64,
    },
    /// The equality tolerance is not positive and finite.
    #[error(
        "equality tolerance {value} is invalid: use a finite δ > 0 (|h(x)| <= δ counts as \
         satisfied; the CEC 2006 rule is 1e-4)"
    )]
    InvalidEqualityTolerance {
        /// The tolerance given.
        value: f64,
    },
    /// The fitness declares more equality constraints than constraints.
    #[error(
        "the fitness declares {equalities} equality constraints among {constraints} \
         constraints: Fitness::equality_count counts the last values of \
         Fitness::constraints, so it must be <= Fitness::constraint_count"
    )]
    EqualityCount {
        /// [`crate::Fitness::equality_count`].
        equalities: usize,
        /// [`crate::Fitness::constraint_count`].
        constraints: usize,
    },
    /// A checkpoint holds another number of equality constraints than the fitness declares.
    #[error(
        "the checkpoint was saved with {saved} equality constraints but the fitness declares \
         {fitness}: resume it with the fitness it was saved with"
    )]
    CheckpointEqualities {
        /// The checkpoint's count.
        saved: usize,
        /// [`crate::Fitness::equality_count`].
        fitness: usize,
    },
    /// The archive of the multi-objective solver ([`crate::MopsoConfig`]) has room for no
    /// solution.
    #[error(
        "the archive size of the multi-objective solver is 0: use at least 1 (typically the \
         swarm size, e.g. 100)"
    )]
    ZeroArchive,
    /// A [`crate::MultiFitness`] declares no objective.
    #[error(
        "the problem declares 0 objectives: MultiFitness::objective_count must return at least 1 \
         (2 or more for a Pareto front; use Pso for a single cost)"
    )]
    NoObjectives,
    /// A [`crate::MultiFitness`] declares more objective or constraint values than can be
    /// stored for the swarm.
    #[error(
        "the problem declares {objectives} objectives and {constraints} constraints for \
         {swarm_size} particles, more values than memory can address: check \
         MultiFitness::objective_count and constraint_count, or use a smaller swarm"
    )]
    TooManyObjectives {
        /// The swarm size `m`.
        swarm_size: usize,
        /// The objective count the problem declared.
        objectives: usize,
        /// The constraint count the problem declared.
        constraints: usize,
    },
    /// A setting of the [`crate::Config`] that the multi-objective solver cannot honour.
    #[error(
        "the multi-objective solver does not support {setting}: it always runs G_max \
         generations; build the Config without it"
    )]
    UnsupportedSetting {
        /// The setting (`target_fitness` or `stall`).
        setting: &'static str,
    },
    /// A multi-objective checkpoint holds another number of objective values than the problem
    /// declares.
    #[error(
        "the checkpoint holds {saved} objective values per solution but the problem declares \
         {problem}: resume it with the problem it was saved with"
    )]
    CheckpointObjectives {
        /// The objective count of the checkpoint.
        saved: usize,
        /// The objective count of the problem ([`crate::MultiFitness::objective_count`]).
        problem: usize,
    },
    /// The reference point of [`crate::hypervolume()`] is empty or not finite.
    #[error(
        "the hypervolume reference point {reference:?} is empty or has a NaN or infinite \
         coordinate: give one finite coordinate per objective"
    )]
    InvalidReference {
        /// The reference point given.
        reference: Vec<f64>,
    },
    /// A point given to [`crate::hypervolume()`] has another length than the reference point, a
    /// NaN, or a coordinate of `−∞`.
    #[error(
        "hypervolume point {index} ({point:?}) is invalid for a reference point of {expected} \
         objectives: give {expected} coordinates, none NaN or −∞ (+∞ is allowed: such a point \
         is ignored)"
    )]
    InvalidPoint {
        /// Index of the point.
        index: usize,
        /// The point given.
        point: Vec<f64>,
        /// The number of objectives of the reference point.
        expected: usize,
    },
}
