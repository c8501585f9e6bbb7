//! Validated optimizer configuration (Algorithm 1's "Require" line, Eqs. 13 and 15).

use std::fmt::Debug;
use std::sync::Arc;

use crate::PsoError;

/// Relative tolerance of the Eq. (15) check, so that the paper's `1.4 + 1.4 <= 2 (1 + 0.4)` holds
/// in floating point.
const STABILITY_TOLERANCE: f64 = 1e-12;

/// A user-defined inertia schedule `w^G`.
///
/// The schedule declares the range its weights stay in; `range().0` is the `w_min` of the
/// Eq. (15) check. The solver checks every weight it returns against that range and stops with
/// [`PsoError::ScheduleOutOfRange`] if it leaves it.
pub trait InertiaSchedule: Debug + Send + Sync {
    /// The weight `w^G` at generation `generation` (1 ..= `max_generations`; 0 is reported too).
    fn weight(&self, generation: usize, max_generations: usize) -> f64;
    /// The range `[w_min, w_max]` of the weights this schedule returns.
    fn range(&self) -> (f64, f64);
}

/// The inertia weight schedule `w^G` of Eq. (11).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum Inertia {
    /// Linear time-varying weight of Eq. (13): `w^G = w_max − (w_max − w_min)·G/G_max`.
    /// The default, with the paper's `W = [0.4, 0.9]`.
    Linear {
        /// `w_max`, the weight at `G = 0`.
        max: f64,
        /// `w_min`, the weight at `G = G_max`.
        min: f64,
    },
    /// A constant weight `w`.
    Constant(f64),
    /// A user schedule.
    Custom(Arc<dyn InertiaSchedule>),
}

impl Inertia {
    /// The paper's schedule: Eq. (13) over `W = [0.4, 0.9]`.
    pub const PAPER: Inertia = Inertia::Linear { max: 0.9, min: 0.4 };

    /// The weight at generation `generation` of `max_generations`.
    #[must_use]
    pub fn weight(&self, generation: usize, max_generations: usize) -> f64 {
        match self {
            Inertia::Linear { max, min } => {
                // Eq. (13).
                max - (max - min) / max_generations as f64 * generation as f64
            }
            Inertia::Constant(w) => *w,
            Inertia::Custom(schedule) => schedule.weight(generation, max_generations),
        }
    }

    /// The range `[w_min, w_max]` of the weights.
    #[must_use]
    pub fn range(&self) -> (f64, f64) {
        match self {
            Inertia::Linear { max, min } => (*min, *max),
            Inertia::Constant(w) => (*w, *w),
            Inertia::Custom(schedule) => schedule.range(),
        }
    }
}

/// What happens to a particle that leaves the position bounds (Algorithm 1, step 5: "within the
/// related bounds").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Boundary {
    /// The position component is clamped to the violated bound and the velocity component is set
    /// to zero, so the particle does not keep pushing against the wall. The default.
    #[default]
    Clamp,
    /// The position component is mirrored at the violated bound (`x ← 2·lower − x`) and the
    /// velocity component changes sign. If the mirrored position overshoots the opposite bound
    /// (possible only when `v_max` exceeds the range), it is clamped there.
    Reflect,
}

/// How the solver spreads a generation's batches (the update of Eqs. 11–12 and the evaluation of
/// [`ConfigBuilder::batch_size`] consecutive particles each) over the current rayon pool.
///
/// The choice changes only where the work runs, never what it computes: the batches are the
/// configured ones on every path (a [`crate::Fitness::cost_batch`] sees the same batches with
/// the same positions and cutoffs), each particle draws from its own random stream, and the
/// bests are updated serially in particle order afterwards. Positions, velocities, bests,
/// fitness values, evaluation counts, the history and the result are bit-identical for every
/// setting and every number of threads. Only [`crate::Generation::parallel`] tells which path
/// ran.
///
/// Handing a generation's batches to the pool costs from about a microsecond, when the solver
/// already runs on a worker of the pool (inside `ThreadPool::install`), to tens of microseconds
/// when it runs on a thread outside the pool, whose workers must be woken every generation.
/// For a cheap fitness that hand-off can take longer than the whole generation; [`Auto`]
/// avoids it.
///
/// [`Auto`]: Parallelism::Auto
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Parallelism {
    /// Decide every generation from the measured cost of an earlier one (the default).
    ///
    /// The solver times a generation's batches and adds up their durations, the cost of the
    /// generation on one thread. While that cost is below the threshold, or the pool has one
    /// thread, the next generation runs serially on the calling thread, without any rayon
    /// call; above it, the batches go to the pool as with [`Parallelism::Parallel`]. The
    /// threshold is [`Parallelism::AUTO_THRESHOLD_IN_POOL`] (12 µs) when the solver runs on a
    /// worker of the pool, whose hand-off is cheap, and [`Parallelism::AUTO_THRESHOLD`]
    /// (50 µs) from any other thread. After a generation that went to the pool, the next one
    /// comes back to the calling thread only below three quarters of the threshold, so that a
    /// cost near it does not switch the path every few generations. With no measurement yet
    /// (generation 0, or the first generation after a checkpoint is deserialized), the first
    /// batch runs alone on the calling thread and its duration times the number of batches
    /// estimates the generation's cost.
    ///
    /// Two kinds of generation are timed only every eighth generation (0, 8, 16, …), their
    /// cost taken in between as the last one measured:
    /// - one measured below half of [`Parallelism::AUTO_THRESHOLD_IN_POOL`], so cheap that
    ///   reading the clock costs a few per cent of it, so a fitness that turns costly goes to
    ///   the pool at most 8 generations late;
    /// - one that went to the pool, whose batches each read the clock twice (that had made
    ///   Rastrigin-30 on two threads about 5 % slower under `Auto` than under `Parallel`: the
    ///   function table of `cargo xtask bench`), so a fitness that turns cheap comes back at
    ///   most 8 generations late.
    ///
    /// On the calling thread, the update of Eqs. (11)–(12) runs for the whole swarm at once,
    /// and the fitness still gets the configured batches.
    #[default]
    Auto,
    /// Every batch on the calling thread, one after another; rayon is never called.
    Serial,
    /// Every generation's batches handed to the current rayon pool (the behaviour before
    /// [`Parallelism::Auto`]).
    Parallel,
}

impl Parallelism {
    /// The generation cost above which [`Parallelism::Auto`] goes parallel when the solver runs
    /// on a thread outside the pool: 50 µs, a few times the cost of waking the pool's workers.
    pub const AUTO_THRESHOLD: std::time::Duration = std::time::Duration::from_micros(50);

    /// The same when the solver runs on a worker of the pool (inside `ThreadPool::install`),
    /// whose hand-off costs about a microsecond: 12 µs. Chosen from runs on two cores (the
    /// function table of `cargo xtask bench` and throwaway runs of 10, 30 and 60 dimensions):
    /// a 30-dimensional Rastrigin generation of 30 particles costs about 14 µs and runs about
    /// a fifth faster on two threads, while sphere generations of 30 and 60 dimensions (4 and
    /// 7 µs) run slower there, as the particles' streams and positions move between the
    /// cores' caches.
    pub const AUTO_THRESHOLD_IN_POOL: std::time::Duration = std::time::Duration::from_micros(12);
}

/// Stop when the best fitness has not improved by a relative `tolerance` for `generations`
/// consecutive generations.
///
/// An improvement counts when `best < reference − tolerance·|reference|`, where `reference` is
/// the best fitness at the last improvement that counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stall {
    /// Consecutive generations without improvement that stop the run.
    pub generations: usize,
    /// Relative improvement that counts.
    pub tolerance: f64,
}

/// The ε level of the ε-constrained method (Takahama & Sakai, "Constrained optimization by
/// ε constrained particle swarm optimizer with ε-level control", 2005; the same control as
/// their ε-constrained differential evolution, CEC 2006).
///
/// Two candidates whose total violations are both `<= ε` (or equal) compare by cost, otherwise
/// by violation; with `ε = 0` this is exactly Deb's order. The level starts at the violation
/// `ε(0)` of the particle at rank `⌈θ·m⌉` (by violation) of the initial swarm and falls as
/// `ε(G) = ε(0)·(1 − G/T_c)^cp` to 0 at generation `T_c = ⌈fraction·G_max⌉`, after which
/// the order is Deb's. Early in the run the swarm can cross infeasible regions towards a
/// better feasible basin; at the end every comparison is Deb's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpsilonLevel {
    /// θ in `(0, 1]`: which fraction of the initial swarm is inside `ε(0)`.
    pub theta: f64,
    /// The exponent `cp > 0` of the decrease.
    pub exponent: f64,
    /// `T_c / G_max` in `(0, 1]`: the share of the run during which `ε > 0`.
    pub fraction: f64,
}

impl EpsilonLevel {
    /// The setting of [`Config::constrained`]: `θ = 0.2`, `cp = 5`, `T_c = 0.2·G_max`, as
    /// Takahama & Sakai's ε-constrained differential evolution (CEC 2006) controls it; its
    /// results are those of the preset, measured by `cargo xtask swarm`.
    pub const CONSTRAINED: EpsilonLevel = EpsilonLevel {
        theta: 0.2,
        exponent: 5.0,
        fraction: 0.2,
    };

    /// `T_c = ⌈fraction·G_max⌉`, at least 1.
    #[must_use]
    pub fn control_generations(&self, max_generations: usize) -> usize {
        let tc = (self.fraction * max_generations as f64).ceil();
        if tc >= 1.0 { tc as usize } else { 1 }
    }

    /// `ε(G)` for the initial level `epsilon0`.
    #[must_use]
    pub fn level(&self, epsilon0: f64, generation: usize, max_generations: usize) -> f64 {
        let tc = self.control_generations(max_generations);
        if generation >= tc {
            0.0
        } else {
            epsilon0 * (1.0 - generation as f64 / tc as f64).powf(self.exponent)
        }
    }
}

/// A validated configuration. Build it with [`Config::builder`] or [`Config::paper`].
#[derive(Debug, Clone)]
pub struct Config {
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) velocity_max: Vec<f64>,
    pub(crate) swarm_size: usize,
    pub(crate) max_generations: usize,
    pub(crate) individual_acceleration: f64,
    pub(crate) social_acceleration: f64,
    pub(crate) inertia: Inertia,
    pub(crate) boundary: Boundary,
    pub(crate) seed: u64,
    pub(crate) batch_size: usize,
    pub(crate) parallelism: Parallelism,
    pub(crate) early_abandon: bool,
    pub(crate) target_fitness: Option<f64>,
    pub(crate) stall: Option<Stall>,
    pub(crate) violation_scaling: bool,
    pub(crate) epsilon: Option<EpsilonLevel>,
    pub(crate) equality_tolerance: f64,
    pub(crate) polish: usize,
}

impl Config {
    /// A builder with the paper's settings (SPEC §5): `m = 20`, `G_max = 200`, `C1 = C2 = 1.4`,
    /// Eq. (13) over `W = [0.4, 0.9]`, `|v| <= 10 %` of each range, clamp at the bounds, seed 0,
    /// batch size 4, [`Parallelism::Auto`], early abandon on, no target, no stall rule.
    ///
    /// `bounds` gives `(lower, upper)` per dimension.
    pub fn builder(bounds: impl IntoIterator<Item = (f64, f64)>) -> ConfigBuilder {
        ConfigBuilder {
            bounds: bounds.into_iter().collect(),
            velocity: VelocitySpec::Fraction(0.1),
            swarm_size: 20,
            max_generations: 200,
            individual_acceleration: 1.4,
            social_acceleration: 1.4,
            inertia: Inertia::PAPER,
            boundary: Boundary::Clamp,
            seed: 0,
            batch_size: 4,
            parallelism: Parallelism::Auto,
            early_abandon: true,
            target_fitness: None,
            stall: None,
            violation_scaling: false,
            epsilon: None,
            equality_tolerance: Config::EQUALITY_TOLERANCE,
            polish: 0,
        }
    }

    /// The tolerance of equality constraints `|h(x)| <= δ` unless set: `δ = 1e-4`, the
    /// rule of the CEC 2006 suite.
    pub const EQUALITY_TOLERANCE: f64 = 1e-4;

    /// The preset for constrained problems: [`Config::builder`]'s settings with a wider
    /// velocity limit ([`Config::CONSTRAINED_VELOCITY_FRACTION`] of each range) and
    /// [`Boundary::Reflect`] at the bounds, plus per-constraint violation scaling
    /// ([`ConfigBuilder::violation_scaling`]), the ε-constrained method with
    /// [`EpsilonLevel::CONSTRAINED`] ([`ConfigBuilder::epsilon_level`]) and a COBYLA polish of
    /// the best at the end ([`ConfigBuilder::polish`], [`Config::CONSTRAINED_POLISH`]
    /// evaluations). Every setting can still be changed on the returned builder.
    ///
    /// Reflection keeps a particle that hits a bound moving back into the box, where clamping
    /// stops it on the wall (Helwig, Branke & Mostaghim, "Experimental analysis of bound
    /// handling techniques in particle swarm optimization", IEEE TEVC 17(2), 2013, find
    /// clamping-type strategies trap swarms at the bounds); the optima of constrained problems
    /// often lie near a bound, and swarms that clamp gather there at infeasible corners.
    ///
    /// Measured on the CEC 2006 suite and two engineering problems against scipy's
    /// differential evolution by `cargo xtask swarm` (the crate README's "Constraints"
    /// section). The paper's tuning uses [`Config::paper`], not this preset.
    pub fn constrained(bounds: impl IntoIterator<Item = (f64, f64)>) -> ConfigBuilder {
        Config::builder(bounds)
            .velocity_fraction(Config::CONSTRAINED_VELOCITY_FRACTION)
            .boundary(Boundary::Reflect)
            .violation_scaling(true)
            .epsilon_level(EpsilonLevel::CONSTRAINED)
            .polish(Config::CONSTRAINED_POLISH)
    }

    /// The polish budget of [`Config::constrained`]: 2000 evaluations.
    pub const CONSTRAINED_POLISH: usize = 2000;

    /// The velocity limit of [`Config::constrained`]: `|v| <= 30 %` of each range, with
    /// [`Boundary::Reflect`]. Chosen on `cargo xtask swarm`'s suite (30 particles × 1000
    /// generations), where the paper's 10 % with clamping left more problems short of f* and
    /// more runs infeasible; wider limits up to 70 % did no better.
    pub const CONSTRAINED_VELOCITY_FRACTION: f64 = 0.3;

    /// The paper's configuration (SPEC §5) over `bounds`; see [`Config::builder`].
    ///
    /// # Errors
    /// If a bound is invalid.
    pub fn paper(bounds: impl IntoIterator<Item = (f64, f64)>) -> Result<Config, PsoError> {
        Config::builder(bounds).build()
    }

    /// Number of dimensions `l`.
    #[must_use]
    pub fn dimension(&self) -> usize {
        self.lower.len()
    }
    /// Lower position bounds `x_min`, one per dimension.
    #[must_use]
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    /// Upper position bounds `x_max`, one per dimension.
    #[must_use]
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    /// Velocity bounds `v_max` (|v| <= v_max), one per dimension.
    #[must_use]
    pub fn velocity_max(&self) -> &[f64] {
        &self.velocity_max
    }
    /// Swarm size `m`.
    #[must_use]
    pub fn swarm_size(&self) -> usize {
        self.swarm_size
    }
    /// Maximum number of generations `G_max`.
    #[must_use]
    pub fn max_generations(&self) -> usize {
        self.max_generations
    }
    /// Individual acceleration coefficient `C1`.
    #[must_use]
    pub fn individual_acceleration(&self) -> f64 {
        self.individual_acceleration
    }
    /// Social acceleration coefficient `C2`.
    #[must_use]
    pub fn social_acceleration(&self) -> f64 {
        self.social_acceleration
    }
    /// The inertia schedule.
    #[must_use]
    pub fn inertia(&self) -> &Inertia {
        &self.inertia
    }
    /// The boundary handling.
    #[must_use]
    pub fn boundary(&self) -> Boundary {
        self.boundary
    }
    /// The seed of the random streams.
    #[must_use]
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Particles per evaluation batch.
    #[must_use]
    pub fn batch_size(&self) -> usize {
        self.batch_size
    }
    /// How the batches are spread over the rayon pool; the result does not depend on it.
    #[must_use]
    pub fn parallelism(&self) -> Parallelism {
        self.parallelism
    }
    /// Whether monotone fitness functions receive the personal best as a cutoff.
    #[must_use]
    pub fn early_abandon(&self) -> bool {
        self.early_abandon
    }
    /// The target fitness, if any.
    #[must_use]
    pub fn target_fitness(&self) -> Option<f64> {
        self.target_fitness
    }
    /// The stall rule, if any.
    #[must_use]
    pub fn stall(&self) -> Option<Stall> {
        self.stall
    }
    /// Whether each constraint's violation is divided by its largest violation in the initial
    /// swarm ([`ConfigBuilder::violation_scaling`]).
    #[must_use]
    pub fn violation_scaling(&self) -> bool {
        self.violation_scaling
    }
    /// The ε level, if the ε-constrained method is on ([`ConfigBuilder::epsilon_level`]).
    #[must_use]
    pub fn epsilon_level(&self) -> Option<EpsilonLevel> {
        self.epsilon
    }
    /// The tolerance `δ` of equality constraints, `|h(x)| <= δ`.
    #[must_use]
    pub fn equality_tolerance(&self) -> f64 {
        self.equality_tolerance
    }
    /// The COBYLA polish's evaluation budget (0: no polish).
    #[must_use]
    pub fn polish(&self) -> usize {
        self.polish
    }
    /// The evaluations of a run that no stopping rule ends early: `m·(G_max + 1)` (generation 0
    /// evaluates the initial swarm, generations `1 ..= G_max` each evaluate it again), plus at
    /// most [`Config::polish`] for the polish. [`crate::PsoResult::evaluations`] counts them.
    #[must_use]
    pub fn evaluation_budget(&self) -> usize {
        self.swarm_size
            .saturating_mul(self.max_generations.saturating_add(1))
            .saturating_add(self.polish)
    }
    /// The margin `2(1 + w_min) − (C1 + C2)` of the Eq. (15) worst case; `>= 0` when stable.
    #[must_use]
    pub fn stability_margin(&self) -> f64 {
        stability_margin(
            self.individual_acceleration,
            self.social_acceleration,
            self.inertia.range().0,
        )
    }
}

impl Config {
    /// The name of the first setting in which `other` differs from `self`, comparing floats
    /// bit for bit; `None` if the two would run identically. A custom inertia schedule is
    /// compared by its range and its weights at `G = 0 ..= G_max`. The [`Parallelism`] is not
    /// compared: it does not change the run.
    pub(crate) fn first_difference(&self, other: &Config) -> Option<&'static str> {
        fn floats(a: &[f64], b: &[f64]) -> bool {
            a.len() == b.len() && a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits())
        }
        let bits = |a: f64, b: f64| a.to_bits() == b.to_bits();
        if !floats(&self.lower, &other.lower) {
            return Some("lower bounds");
        }
        if !floats(&self.upper, &other.upper) {
            return Some("upper bounds");
        }
        if !floats(&self.velocity_max, &other.velocity_max) {
            return Some("velocity_max");
        }
        if self.swarm_size != other.swarm_size {
            return Some("swarm_size");
        }
        if self.max_generations != other.max_generations {
            return Some("max_generations");
        }
        if !bits(self.individual_acceleration, other.individual_acceleration) {
            return Some("individual_acceleration (C1)");
        }
        if !bits(self.social_acceleration, other.social_acceleration) {
            return Some("social_acceleration (C2)");
        }
        let (range, other_range) = (self.inertia.range(), other.inertia.range());
        let weights_differ = (0..=self.max_generations).any(|g| {
            !bits(
                self.inertia.weight(g, self.max_generations),
                other.inertia.weight(g, other.max_generations),
            )
        });
        if !bits(range.0, other_range.0) || !bits(range.1, other_range.1) || weights_differ {
            return Some("inertia");
        }
        if self.boundary != other.boundary {
            return Some("boundary");
        }
        if self.seed != other.seed {
            return Some("seed");
        }
        if self.batch_size != other.batch_size {
            return Some("batch_size");
        }
        if self.early_abandon != other.early_abandon {
            return Some("early_abandon");
        }
        if self.target_fitness.map(f64::to_bits) != other.target_fitness.map(f64::to_bits) {
            return Some("target_fitness");
        }
        let stall = |s: Option<Stall>| s.map(|s| (s.generations, s.tolerance.to_bits()));
        if stall(self.stall) != stall(other.stall) {
            return Some("stall");
        }
        if self.violation_scaling != other.violation_scaling {
            return Some("violation_scaling");
        }
        let epsilon = |e: Option<EpsilonLevel>| {
            e.map(|e| {
                (
                    e.theta.to_bits(),
                    e.exponent.to_bits(),
                    e.fraction.to_bits(),
                )
            })
        };
        if epsilon(self.epsilon) != epsilon(other.epsilon) {
            return Some("epsilon_level");
        }
        if !bits(self.equality_tolerance, other.equality_tolerance) {
            return Some("equality_tolerance");
        }
        if self.polish != other.polish {
            return Some("polish");
        }
        None
    }
}

fn stability_margin(c1: f64, c2: f64, w_min: f64) -> f64 {
    2.0 * (1.0 + w_min) - (c1 + c2)
}

#[derive(Debug, Clone)]
enum VelocitySpec {
    Fraction(f64),
    Bounds(Vec<f64>),
}

/// Builder of a [`Config`]; every setter is checked by [`ConfigBuilder::build`].
#[derive(Debug, Clone)]
#[must_use]
pub struct ConfigBuilder {
    bounds: Vec<(f64, f64)>,
    velocity: VelocitySpec,
    swarm_size: usize,
    max_generations: usize,
    individual_acceleration: f64,
    social_acceleration: f64,
    inertia: Inertia,
    boundary: Boundary,
    seed: u64,
    batch_size: usize,
    parallelism: Parallelism,
    early_abandon: bool,
    target_fitness: Option<f64>,
    stall: Option<Stall>,
    violation_scaling: bool,
    epsilon: Option<EpsilonLevel>,
    equality_tolerance: f64,
    polish: usize,
}

impl ConfigBuilder {
    /// Swarm size `m` (default 20).
    pub fn swarm_size(mut self, swarm_size: usize) -> Self {
        self.swarm_size = swarm_size;
        self
    }
    /// Maximum number of generations `G_max` (default 200), counted after generation 0: a run
    /// evaluates the initial swarm (generation 0), then updates and evaluates it in
    /// generations `1 ..= G_max`, `m·(G_max + 1)` evaluations in all
    /// ([`Config::evaluation_budget`]). `G_max` also scales the inertia schedule of Eq. (13),
    /// so `max_generations(999)` for a budget of 1000 swarm evaluations is not the same run
    /// as `max_generations(1000)` cut short.
    pub fn max_generations(mut self, max_generations: usize) -> Self {
        self.max_generations = max_generations;
        self
    }
    /// Individual acceleration coefficient `C1` of Eq. (11), `χ1 = C1·r1` (default 1.4).
    pub fn individual_acceleration(mut self, c1: f64) -> Self {
        self.individual_acceleration = c1;
        self
    }
    /// Social acceleration coefficient `C2` of Eq. (11), `χ2 = C2·r2` (default 1.4).
    pub fn social_acceleration(mut self, c2: f64) -> Self {
        self.social_acceleration = c2;
        self
    }
    /// The inertia schedule (default [`Inertia::PAPER`]).
    pub fn inertia(mut self, inertia: Inertia) -> Self {
        self.inertia = inertia;
        self
    }
    /// Velocity bounds as a fraction of each dimension's range (default 0.1).
    pub fn velocity_fraction(mut self, fraction: f64) -> Self {
        self.velocity = VelocitySpec::Fraction(fraction);
        self
    }
    /// Explicit velocity bounds `v_max`, one per dimension (|v| <= v_max).
    pub fn velocity_max(mut self, velocity_max: impl IntoIterator<Item = f64>) -> Self {
        self.velocity = VelocitySpec::Bounds(velocity_max.into_iter().collect());
        self
    }
    /// Boundary handling (default [`Boundary::Clamp`]).
    pub fn boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }
    /// Seed of the per-particle random streams (default 0).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Particles per evaluation batch (default 4). The swarm is split into consecutive batches of
    /// this size (the last may be shorter); the batches do not depend on the thread count nor
    /// on the [`Parallelism`].
    pub fn batch_size(mut self, batch_size: usize) -> Self {
        self.batch_size = batch_size;
        self
    }
    /// Whether the batches go to the rayon pool: [`Parallelism::Auto`] (the default) decides
    /// from the measured cost of each generation, [`Parallelism::Serial`] and
    /// [`Parallelism::Parallel`] force one path. Every value is valid, and the result is
    /// bit-identical whichever path runs.
    pub fn parallelism(mut self, parallelism: Parallelism) -> Self {
        self.parallelism = parallelism;
        self
    }
    /// Pass the personal best as a cutoff to monotone fitness functions (default `true`).
    /// It changes no position or best, only the work done and the swarm statistics.
    pub fn early_abandon(mut self, early_abandon: bool) -> Self {
        self.early_abandon = early_abandon;
        self
    }
    /// Stop as soon as the best fitness is `<= target`.
    pub fn target_fitness(mut self, target: f64) -> Self {
        self.target_fitness = Some(target);
        self
    }
    /// Stop after `generations` consecutive generations without a relative improvement of
    /// `tolerance` (see [`Stall`]).
    pub fn stall(mut self, generations: usize, tolerance: f64) -> Self {
        self.stall = Some(Stall {
            generations,
            tolerance,
        });
        self
    }

    /// Divide each constraint's violation by the largest violation of that constraint in the
    /// initial swarm (1 where none is violated), so that constraints in large units do not
    /// drown the others in the total violation `φ = Σ_j max(0, g_j)/s_j` (default `false`;
    /// on in [`Config::constrained`]). The scales are fixed after generation 0 and kept in
    /// the [`crate::State`].
    pub fn violation_scaling(mut self, on: bool) -> Self {
        self.violation_scaling = on;
        self
    }
    /// Rank candidates by the ε-constrained method with this level (see [`EpsilonLevel`];
    /// default: none, Deb's rules throughout; [`EpsilonLevel::CONSTRAINED`] in
    /// [`Config::constrained`]).
    pub fn epsilon_level(mut self, level: EpsilonLevel) -> Self {
        self.epsilon = Some(level);
        self
    }
    /// The tolerance `δ > 0` of equality constraints: `h(x)` counts as satisfied when
    /// `|h(x)| <= δ`, and its violation is `max(0, |h(x)| − δ)` (default
    /// [`Config::EQUALITY_TOLERANCE`]). See [`crate::Fitness::equality_count`].
    pub fn equality_tolerance(mut self, tolerance: f64) -> Self {
        self.equality_tolerance = tolerance;
        self
    }
    /// After the last generation, polish the best with COBYLA (Powell, "A direct search
    /// optimization method that models the objective and constraint functions by linear
    /// interpolation", 1994), spending at most `evaluations` fitness evaluations (0, the
    /// default: no polish). See the crate documentation's "Polish".
    pub fn polish(mut self, evaluations: usize) -> Self {
        self.polish = evaluations;
        self
    }

    /// Checks everything and returns the configuration.
    ///
    /// # Errors
    /// One [`PsoError`] per kind of problem: bounds empty, non-finite or inverted; zero swarm,
    /// generations or batch size; a swarm too large to allocate; inertia outside `(0, 1]` or inverted; coefficients negative or
    /// not finite; velocity bounds not positive; the stability condition of Eq. (15) at its worst
    /// case (`r1 = r2 = 1`, `w = w_min`): `C1 + C2 <= 2(1 + w_min)`, with a relative tolerance
    /// of 1e-12; a range `upper − lower` that overflows when Eq. (11) scales it by C1 or C2;
    /// a NaN target; an invalid stall rule; an ε level out of range; an equality tolerance that
    /// is not positive and finite.
    pub fn build(self) -> Result<Config, PsoError> {
        if self.bounds.is_empty() {
            return Err(PsoError::EmptyBounds);
        }
        for (dimension, &(lower, upper)) in self.bounds.iter().enumerate() {
            if !lower.is_finite() || !upper.is_finite() {
                return Err(PsoError::NonFiniteBound {
                    dimension,
                    lower,
                    upper,
                });
            }
            if lower >= upper {
                return Err(PsoError::InvertedBound {
                    dimension,
                    lower,
                    upper,
                });
            }
        }
        if self.swarm_size == 0 {
            return Err(PsoError::ZeroSwarm);
        }
        // Vec<f64> of m·l positions: at most isize::MAX bytes, or allocation panics.
        let positions = self.swarm_size.checked_mul(self.bounds.len());
        if positions.is_none_or(|n| n > isize::MAX as usize / std::mem::size_of::<f64>()) {
            return Err(PsoError::SwarmTooLarge {
                swarm_size: self.swarm_size,
                dimension: self.bounds.len(),
            });
        }
        if self.max_generations == 0 {
            return Err(PsoError::ZeroGenerations);
        }
        if self.batch_size == 0 {
            return Err(PsoError::ZeroBatchSize);
        }
        let (w_min, w_max) = self.inertia.range();
        let names = match self.inertia {
            Inertia::Constant(_) => ("w", "w"),
            _ => ("w_min", "w_max"),
        };
        for (name, value) in [(names.0, w_min), (names.1, w_max)] {
            if !(value > 0.0 && value <= 1.0) {
                return Err(PsoError::InertiaOutOfRange { name, value });
            }
        }
        if w_min > w_max {
            return Err(PsoError::InertiaInverted {
                min: w_min,
                max: w_max,
            });
        }
        let (c1, c2) = (self.individual_acceleration, self.social_acceleration);
        for (name, value) in [("C1", c1), ("C2", c2)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PsoError::InvalidCoefficient { name, value });
            }
        }
        // Eq. (15) at its worst case r1 = r2 = 1, w = w_min.
        let limit = 2.0 * (1.0 + w_min);
        let margin = stability_margin(c1, c2, w_min);
        if margin < -STABILITY_TOLERANCE * limit {
            return Err(PsoError::Unstable {
                sum: c1 + c2,
                limit,
                excess: -margin,
            });
        }
        // Eq. (11) multiplies differences of positions by C1·r1 and C2·r2: keep them finite.
        let largest_coefficient = c1.max(c2).max(1.0);
        for (dimension, &(lower, upper)) in self.bounds.iter().enumerate() {
            if !((upper - lower) * largest_coefficient).is_finite() {
                return Err(PsoError::RangeOverflow {
                    dimension,
                    lower,
                    upper,
                });
            }
        }
        let (lower, upper): (Vec<f64>, Vec<f64>) = self.bounds.iter().copied().unzip();
        let velocity_max: Vec<f64> = match self.velocity {
            VelocitySpec::Fraction(fraction) => {
                if !(fraction.is_finite() && fraction > 0.0) {
                    return Err(PsoError::InvalidVelocityFraction { value: fraction });
                }
                lower
                    .iter()
                    .zip(&upper)
                    .map(|(lo, hi)| fraction * (hi - lo))
                    .collect()
            }
            VelocitySpec::Bounds(bounds) => {
                if bounds.len() != lower.len() {
                    return Err(PsoError::VelocityBoundsLength {
                        expected: lower.len(),
                        found: bounds.len(),
                    });
                }
                bounds
            }
        };
        for (dimension, &value) in velocity_max.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(PsoError::InvalidVelocityBound { dimension, value });
            }
        }
        if self.target_fitness.is_some_and(f64::is_nan) {
            return Err(PsoError::InvalidTarget);
        }
        if let Some(stall) = self.stall
            && (stall.generations == 0 || !(stall.tolerance.is_finite() && stall.tolerance >= 0.0))
        {
            return Err(PsoError::InvalidStall {
                generations: stall.generations,
                tolerance: stall.tolerance,
            });
        }
        if let Some(e) = self.epsilon
            && !(e.theta > 0.0
                && e.theta <= 1.0
                && e.exponent > 0.0
                && e.exponent.is_finite()
                && e.fraction > 0.0
                && e.fraction <= 1.0)
        {
            return Err(PsoError::InvalidEpsilonLevel {
                theta: e.theta,
                exponent: e.exponent,
                fraction: e.fraction,
            });
        }
        if !(self.equality_tolerance > 0.0 && self.equality_tolerance.is_finite()) {
            return Err(PsoError::InvalidEqualityTolerance {
                value: self.equality_tolerance,
            });
        }
        Ok(Config {
            lower,
            upper,
            velocity_max,
            swarm_size: self.swarm_size,
            max_generations: self.max_generations,
            individual_acceleration: c1,
            social_acceleration: c2,
            inertia: self.inertia,
            boundary: self.boundary,
            seed: self.seed,
            batch_size: self.batch_size,
            parallelism: self.parallelism,
            early_abandon: self.early_abandon,
            target_fitness: self.target_fitness,
            stall: self.stall,
            violation_scaling: self.violation_scaling,
            epsilon: self.epsilon,
            equality_tolerance: self.equality_tolerance,
            polish: self.polish,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_schedule_follows_eq_13() {
        let w = Inertia::PAPER;
        assert_eq!(w.weight(0, 200), 0.9);
        assert!((w.weight(100, 200) - 0.65).abs() < 1e-15);
        assert!((w.weight(200, 200) - 0.4).abs() < 1e-15);
    }

    #[test]
    fn paper_defaults_match_spec() {
        let config = Config::paper([(1.0, 60.0), (0.001, 0.01)]).unwrap();
        assert_eq!(config.swarm_size(), 20);
        assert_eq!(config.max_generations(), 200);
        assert_eq!(config.individual_acceleration(), 1.4);
        assert_eq!(config.social_acceleration(), 1.4);
        assert_eq!(config.inertia().range(), (0.4, 0.9));
        assert!((config.velocity_max()[0] - 5.9).abs() < 1e-12);
        assert!((config.velocity_max()[1] - 0.0009).abs() < 1e-15);
        assert_eq!(config.boundary(), Boundary::Clamp);
        assert_eq!(config.batch_size(), 4);
        assert_eq!(config.parallelism(), Parallelism::Auto);
    }

    #[test]
    fn parallelism_is_not_a_difference() {
        let bounds = [(0.0, 1.0)];
        let auto = Config::paper(bounds).unwrap();
        for parallelism in [Parallelism::Serial, Parallelism::Parallel] {
            let other = Config::builder(bounds)
                .parallelism(parallelism)
                .build()
                .unwrap();
            assert_eq!(other.parallelism(), parallelism);
            assert_eq!(auto.first_difference(&other), None);
        }
    }
}
