//! A stabilizing particle swarm optimizer (paper Section 4, Algorithm 1, Eqs. 11–15): generic
//! over the cost it minimizes, parallel with rayon, and bit-reproducible for any number of
//! threads.
//!
//! The crate knows nothing about plants or controllers. The user supplies a [`Fitness`] (a
//! position `&[f64]` in, a cost out, fallible); [`Pso`] owns the loop; an [`Observer`] watches it.
//!
//! # Brief overview
//!
//! - [`Config`] / [`ConfigBuilder`]: bounds, swarm size `m`, `G_max`, `C1`, `C2`, the
//!   [`Inertia`] schedule (Eq. 13 by default, constant, or an [`InertiaSchedule`]), velocity
//!   bounds, [`Boundary`] handling, seed, batch size, [`Parallelism`], stopping rules
//!   ([`Stall`], target).
//!   [`ConfigBuilder::build`] validates everything, including the stability condition of
//!   Eq. (15), and returns a typed [`PsoError`]. [`Config::paper`] gives SPEC §5's setting.
//! - [`Fitness`], [`Evaluation`], [`Batch`]: the problem. Closures `Fn(&[f64]) -> f64` are
//!   fitness functions. A fitness may also declare inequality constraints `g_j(x) <= 0` and
//!   equality constraints `h(x) = 0` ([`Fitness::constraint_count`],
//!   [`Fitness::equality_count`], [`Fitness::constraints`],
//!   [`Fitness::cost_batch_with_constraints`]), or be built of closures with [`Problem`]; see
//!   [Constraints](#constraints). [`Config::constrained`] is the preset for constrained
//!   problems ([`EpsilonLevel`], violation scaling, the polish).
//! - [`Pso`]: the solver, returning a [`PsoResult`] with its [`StopReason`].
//! - [`Observer`], [`Generation`], [`Recorder`], [`GenerationRecord`]: the history (Figure 8).
//! - [`State`]: the whole state of a run after a generation, for step-wise runs
//!   ([`Pso::start`], [`Pso::step`]) and checkpoints ([`Observer::observe_state`],
//!   [`Pso::resume`]); serializable with the `serde` feature. See
//!   [Checkpoint and resume](#checkpoint-and-resume).
//!
//! - [`MultiFitness`], [`Objectives`], [`Mopso`], [`MopsoConfig`], [`MopsoResult`],
//!   [`Solution`], [`MopsoObserver`], [`MopsoGeneration`], [`MopsoState`]: the
//!   multi-objective mode (MOPSO-CD), and [`hypervolume()`] to measure its fronts; see
//!   [Multiple objectives](#multiple-objectives).
//!
//! Cargo feature `serde` (off by default): `Serialize`/`Deserialize` for [`State`], [`Config`],
//! [`StopReason`] and [`Boundary`], and for [`MopsoState`] and [`MopsoConfig`].
//!
//! The sibling crate `scenarios` wraps its closed-loop simulation (`ismc`, `ipmc-plant`) as a
//! batched, monotone [`Fitness`].
//!
//! # Algorithm
//!
//! Generation 0 draws every position uniformly in its bounds and every velocity uniformly in
//! `[−v_max, v_max]`, evaluates all particles, and sets `p_i^0 = x_i^0` and the global best
//! `p_g^0`. Then, for `G = 1 ..= G_max`, synchronously (so a run that no stopping rule ends
//! makes `m·(G_max + 1)` evaluations, [`Config::evaluation_budget`]; `max_generations(999)`
//! is a budget of 1000 swarm evaluations):
//!
//! 1. `w^G` from the schedule, by default Eq. (13): `w^G = w_max − (w_max − w_min)·G/G_max`;
//! 2. per particle and dimension, Eq. (11):
//!    `v ← w^G·v + C1·r1·(p_i − x) + C2·r2·(p_g − x)` with `r1, r2 ~ U[0, 1)` drawn per
//!    dimension (`χ = C·r`), then `|v| <= v_max`;
//! 3. Eq. (12): `x ← x + v`, then the position bounds ([`Boundary`]);
//! 4. all particles are evaluated in fixed batches of [`ConfigBuilder::batch_size`]
//!    consecutive particles, serially or in parallel (see [Parallelism](#parallelism));
//! 5. a personal best is replaced only by a *strictly* lower cost (Algorithm 1, step 6) —
//!    under constraints, by a strictly better candidate in Deb's order (below);
//! 6. the global best is the lowest personal best, lowest particle index on ties (step 8).
//!
//! The global best used in step 2 is the previous generation's: every particle sees the same
//! `p_g` (SPEC §5). A run stops at `G_max`, at the target fitness, or by the stall rule, and
//! [`PsoResult::stop_reason`] says which.
//!
//! [`ConfigBuilder::build`] checks Eq. (15), `0 <= χ1 + χ2 <= 2(1 + w^G)`, at its worst case
//! `r1 = r2 = 1`, `w = w_min`: `C1 + C2 <= 2(1 + w_min)`, with a relative tolerance of 1e-12.
//! The paper's `1.4 + 1.4 = 2(1 + 0.4)` lies on the boundary and passes.
//!
//! # Reproducibility
//!
//! Particle `i` owns a random stream: the words of [`rand_chacha::ChaCha8Rng`] seeded with
//! `ChaCha8Rng::seed_from_u64(seed)` and switched to stream `i` with `set_stream(i)`. From it
//! the particle draws, in order: its `l` initial positions `lower + (upper − lower)·u`, its `l`
//! initial velocities `v_max·(2u − 1)`, then per generation and per dimension `r1` and `r2`
//! (each `u` is what `rng.random::<f64>()` gives, uniform in `[0, 1)`: the top 53 bits of two
//! consecutive words, the first one low, times 2^-53). The crate computes these words itself,
//! with a ChaCha8 block function over 16 blocks at once, and its tests compare them word for
//! word with `rand_chacha`'s. No stream is shared, batches are fixed, and the bests are updated
//! serially in particle order, so a run is bit-identical on any number of threads, any rayon
//! pool and any [`Parallelism`]. The update of Eqs. (11)–(12) and the block function are
//! compiled for the instruction set of the CPU, chosen at run time with `pulp` (x86-64-v4,
//! x86-64-v3 or the portable build); they use no fused multiply-add, so every instruction set
//! gives the same bits. A seeded regression test pins exact values.
//!
//! # Parallelism
//!
//! Each generation's batches (the update of steps 2–3 and the evaluation of step 4, batch by
//! batch) run either one after another on the calling thread or on the current rayon pool.
//! [`ConfigBuilder::parallelism`] chooses: [`Parallelism::Serial`], [`Parallelism::Parallel`],
//! or, by default, [`Parallelism::Auto`], which times the generations and runs the next one
//! serially, without any rayon call, while a generation costs less than a threshold on one
//! thread or the pool has a single thread, and in parallel above it: 12 µs
//! ([`Parallelism::AUTO_THRESHOLD_IN_POOL`]) when the solver runs on a worker of the pool,
//! 50 µs ([`Parallelism::AUTO_THRESHOLD`]) from any other thread. A generation far below them,
//! or one in the pool, is re-timed every eighth generation only, as reading the clock costs a
//! few per cent of it. On the calling thread
//! the update runs for the whole swarm in one call, the evaluation still batch by batch. Handing a generation to the pool costs about a microsecond from a
//! worker of the pool and tens of microseconds from a thread outside it (the workers must be
//! woken); for a cheap fitness (a 30-dimensional sphere, say) that can exceed the generation
//! itself, and `Auto` saves it. A costly fitness (a closed-loop simulation per particle) takes
//! the parallel path from generation 0 on.
//!
//! **The result does not depend on the choice.** Every path evaluates the configured batches
//! (a [`Fitness::cost_batch`] sees the same batches, positions and cutoffs), each particle
//! consumes its own random stream in the same order, and the bests are updated serially in
//! particle order after the batches; positions, velocities, bests, fitness values, evaluation
//! counts, the history and the result are bit-identical for every [`Parallelism`] and every
//! number of threads. [`Generation::parallel`] reports which path a generation took. The
//! setting is not part of a checkpoint's identity: [`Pso::resume`] and [`Pso::step`] apply the
//! solver's.
//!
//! # Fitness hygiene
//!
//! A NaN cost or an `Err` ranks as `+∞`: it never becomes a best and never enters a comparison.
//! Such evaluations are counted per generation ([`Generation::failed`]) and in total
//! ([`PsoResult::failed_evaluations`]).
//!
//! # Constraints
//!
//! A fitness with `k = `[`Fitness::constraint_count`]` > 0` reports, with each cost, the values
//! `g_j(x)`, `j = 0 .. k`; `x` is feasible when every `g_j(x) <= 0`, and its total violation is
//! `φ(x) = Σ_j max(0, g_j(x))` (summed in `j` order). Candidates — a new position against its
//! personal best in step 5, personal bests against each other in step 6 — are ranked by Deb's
//! feasibility rules (Deb 2000, "An efficient constraint handling method for genetic
//! algorithms"), which are one strict lexicographic order on `(φ, cost)`:
//!
//! - a feasible candidate beats an infeasible one;
//! - two feasible candidates compare by cost;
//! - two infeasible candidates compare by violation, and equal violations by cost;
//! - a full tie keeps the incumbent (the personal best; the lowest index for the global best).
//!
//! A personal best with no successful evaluation yet ranks as `(+∞, +∞)`, below any success.
//! A NaN constraint value or an `Err` from [`Fitness::constraints`] fails the evaluation like a
//! NaN cost. An unconstrained fitness has `φ = 0` everywhere and the order is the plain cost
//! order, bit for bit as without constraints. The target fitness counts only for a feasible
//! best; the stall rule counts, while the best is infeasible, becoming feasible or a relative
//! decrease of its violation by the stall tolerance as an improvement.
//!
//! [`PsoResult::best_feasible`], [`PsoResult::best_violation`] and
//! [`PsoResult::best_constraints`] report on the best; [`Generation::feasible`] counts the
//! feasible completed evaluations of each generation and [`Generation::best_violation`] follows
//! the best.
//!
//! **Equality constraints.** The last [`Fitness::equality_count`] values are equalities
//! `h(x) = 0`; each counts as satisfied when `|h(x)| <= δ`
//! ([`ConfigBuilder::equality_tolerance`], default 1e-4, the CEC 2006 rule) and adds
//! `max(0, |h(x)| − δ)` to the violation. [`Problem`] builds a fitness of closures:
//! `Problem::new(cost).inequality(g).equality(h)`.
//!
//! **Violation scaling** ([`ConfigBuilder::violation_scaling`]). With it, each constraint's
//! violation is divided by the largest violation of that constraint in the initial swarm (1
//! where none is violated), `φ(x) = Σ_j max(0, g_j(x))/s_j`, so that a constraint in large
//! units (a volume of 10⁶ in the pressure vessel, a stress of 10⁴ in the welded beam) does not
//! drown the others. The scales are fixed after generation 0 and kept in the [`State`];
//! [`PsoResult::best_violation`] is then in these units.
//!
//! **The ε-constrained method** ([`ConfigBuilder::epsilon_level`], [`EpsilonLevel`];
//! Takahama & Sakai 2005, 2006). Candidates whose violations are both `<= ε(G)` compare by
//! cost, others by violation; `ε(G)` falls from the violation of the `⌈θ·m⌉`-th particle of the
//! initial swarm to 0 at generation `T_c`, after which the order is Deb's. Early abandon stays
//! exact: the cutoff is the personal-best cost while that best's violation is `<= ε(G)`.
//!
//! **The polish** ([`ConfigBuilder::polish`]). After the last generation the global best is
//! polished by COBYLA (Powell 1994; the `cobyla` crate, NLopt 2.7.1's version) on the
//! constraints as the solver ranks them (scaled, equalities as `|h| <= δ`), aiming 1e-12
//! inside each; if its end point is still infeasible while the start was feasible, a bisection
//! towards the start restores feasibility. The best point it evaluated replaces the global
//! best only if it is better by Deb's order. Its evaluations are counted in
//! [`PsoResult::evaluations`] and [`PsoResult::polish_evaluations`]; it is serial and
//! deterministic, so runs stay bit-identical on any number of threads, and a checkpoint holds
//! its result.
//!
//! **The preset.** [`Config::constrained`] turns on all three (ε level
//! [`EpsilonLevel::CONSTRAINED`], a polish of [`Config::CONSTRAINED_POLISH`] evaluations),
//! and widens the velocity limit to [`Config::CONSTRAINED_VELOCITY_FRACTION`] of each range
//! with [`Boundary::Reflect`] at the bounds, so the swarm does not gather at infeasible
//! corners.
//! The crate README's "Constraints" section has its results on the CEC 2006 suite against
//! scipy's differential evolution (`cargo xtask swarm`). [`Config::builder`]'s defaults
//! (Deb's rules, no scaling, no polish) stay the paper's Algorithm 1, bit for bit.
//!
//! # Exact early abandon
//!
//! A fitness that is a sum of non-negative terms (an integral square error, say) can declare
//! [`Fitness::monotone`]. With [`ConfigBuilder::early_abandon`] on (the default), from
//! generation 1 on it receives each particle's personal-best cost as a cutoff and may stop as
//! soon as its partial cost reaches it, returning [`Evaluation::Abandoned`]. Such a particle
//! could not have replaced its personal best (that needs a strictly lower cost), and the global
//! best is the lowest personal best, so positions, velocities and bests are bit-identical to
//! the run without abandon; only work is saved. Generation 0 has no personal best: its cutoff is
//! `+∞`.
//!
//! Under constraints the cutoff is the personal-best cost only while that personal best is
//! feasible, and `+∞` while it is infeasible. Proof of exactness: an abandoned candidate has a
//! cost `>= cutoff`, so it can only win by a lower violation than its personal best; against a
//! feasible personal best (violation 0) that is impossible whatever the candidate's
//! constraints, while against an infeasible one it is possible, so no finite cutoff is passed
//! there. The constraint values of an abandoned evaluation are ignored, and it is not counted
//! in [`Generation::feasible`] (its feasibility is unknown), so that count, like the statistics
//! below, can differ with abandon on; positions, velocities, bests and the result cannot.
//!
//! In the history, abandoned particles enter [`Generation::mean_fitness`] and
//! [`Generation::fitness_spread`] with their lower bound, so those statistics are then lower
//! bounds too; [`Generation::abandoned`] counts them.
//!
//! # Checkpoint and resume
//!
//! The algorithm owns the loop; [`Observer::observe_state`] receives the [`State`] after every
//! generation (after [`Observer::observe_generation`]), and [`Pso::resume`] runs a state to its
//! end. The state holds everything later generations depend on: the generation, positions,
//! velocities, personal bests with their costs, violations and constraint values, the global
//! best's index, each particle's position in its random stream (a ChaCha8 word position), the
//! evaluation counters, the stall rule's memory, a pending stop reason, and the [`Config`]. A
//! run resumed from the state after any generation `G` reports generations `G+1 ..` and a result
//! bit-identical to the uninterrupted run, on any number of threads. [`Pso::resume`] refuses a
//! state of another configuration ([`PsoError::CheckpointMismatch`], naming the first setting
//! that differs) or of a fitness with another constraint count
//! ([`PsoError::CheckpointConstraints`]); deserialization refuses an inconsistent state
//! ([`PsoError::InvalidCheckpoint`]). Resuming does not call [`Observer::observe_init`].
//!
//! # Multiple objectives
//!
//! [`Mopso`] minimizes several objectives at once: a [`MultiFitness`] writes `M` objective
//! values per position (and, optionally, `k` constraint values `g_j(x) <= 0`), and the solver
//! returns the non-dominated set it found, the archive ([`MopsoResult::front`]). The algorithm
//! is MOPSO-CD (Raquel and Naval 2005, "An effective use of crowding distance in
//! multiobjective particle swarm optimization", GECCO), on the same [`Config`] as [`Pso`]
//! (bounds, `m`, `G_max`, the inertia schedule, `C1`, `C2`, `v_max`, [`Boundary`], seed, batch
//! size, [`Parallelism`]) plus the archive's capacity ([`MopsoConfig::new`]):
//!
//! 1. generation 0 as for [`Pso`]: positions and velocities drawn uniformly, every particle
//!    evaluated, its personal best set, and every successful evaluation offered to the
//!    archive;
//! 2. for `G = 1 ..= G_max`, each particle takes as its global leader an archive member drawn
//!    uniformly from the archive's least crowded tenth (`⌈n/10⌉` members, by decreasing
//!    crowding distance, Deb et al. 2002; its own personal best while the archive is empty),
//!    and moves by Eqs. (11)–(12) with the velocity and position bounds;
//! 3. during the first `p_m·G_max` generations (`p_m = `[`MopsoConfig::MUTATION_RATE`]` = 0.5`)
//!    the mutation of Coello, Pulido and Lechuga (2004, "Handling multiple objectives with
//!    particle swarm optimization", IEEE TEC 8(3)): with probability
//!    `t = (1 − G/(p_m·G_max))^1.5`, one dimension drawn uniformly is redrawn uniformly in
//!    `[x − t·(upper − lower), x + t·(upper − lower)]` within the bounds;
//! 4. every particle is evaluated, in the configured batches
//!    ([`MultiFitness::evaluate_batch`]);
//! 5. serially in particle order, a personal best is replaced when the new position dominates
//!    it, kept when it dominates the new position, and otherwise replaced with probability 1/2;
//!    and each successful evaluation is offered to the archive: refused if a member dominates
//!    it (or has the same objectives and violation), else it joins and the members it
//!    dominates leave; an archive over its capacity then drops one member drawn uniformly from
//!    its most crowded tenth (possibly the newcomer).
//!
//! Domination is Deb's constrained domination (Deb et al. 2002): a lower total violation
//! `φ = Σ_j max(0, g_j)` dominates (so feasible dominates infeasible, and of two infeasible
//! solutions the less violating one), and at equal violation Pareto dominance decides. Once
//! any feasible solution is found, the archive holds only feasible ones. An evaluation that
//! returns `Err` or a NaN objective or constraint fails: it is counted
//! ([`MopsoResult::failed_evaluations`], [`MopsoGeneration::failed`]), replaces no personal
//! best and never enters the archive. There is no early abandon, target or stall rule: a run
//! is `G_max` generations.
//!
//! **Random draws.** Particle `i` draws from its stream (the same stream as in [`Pso`]), in
//! order: its `l` initial positions and `l` velocities; then per generation its leader, `r1`
//! and `r2` per dimension, during the mutation's generations the three draws of the mutation
//! (whether, which dimension, the new value), and the draw of its personal-best choice, all
//! before its evaluation. The archive's truncation draws from the solver's stream, stream
//! `2^64 − 1` of the seed, in particle order. The moves and the evaluations run in the fixed
//! batches, serially or on the rayon pool ([`Parallelism::Auto`] goes to the pool once a
//! generation's batches cost more than its threshold), and everything order-dependent runs
//! serially afterwards, so a run is bit-identical on any number of threads and for any
//! [`Parallelism`]. The update uses no fused multiply-add.
//!
//! **Checkpoints.** [`MopsoObserver::observe_state`] sees the [`MopsoState`] after every
//! generation; with the `serde` feature it serializes (floats as bit patterns), deserializing
//! validates it ([`PsoError::InvalidCheckpoint`]), and [`Mopso::resume`] from the state after
//! generation `G` ends bit-identical to the uninterrupted run.
//!
//! [`hypervolume()`] measures a front: the exact volume dominated by a set of points below a
//! reference point (a sweep in two objectives, HSO slicing in three and more).
//!
//! ```
//! use pso::{Config, Mopso, MopsoConfig};
//!
//! // ZDT1 in 10 variables: the front is f2 = 1 − √f1, of hypervolume 2/3 against (1, 1).
//! let zdt1 = |x: &[f64]| {
//!     let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / 9.0;
//!     [x[0], g * (1.0 - (x[0] / g).sqrt())]
//! };
//! let config = Config::builder(vec![(0.0, 1.0); 10])
//!     .swarm_size(50)
//!     .max_generations(100)
//!     .velocity_fraction(0.5)
//!     .seed(1)
//!     .build()?;
//! let result = Mopso::new(MopsoConfig::new(config, 50)?).run(&zdt1, &mut ())?;
//! assert_eq!(result.evaluations, 50 * 101);
//! assert!(result.hypervolume(&[1.0, 1.0])? > 0.6);
//! Ok::<(), pso::PsoError>(())
//! ```
//!
//! # Examples
//!
//! Minimize a 2-D sphere with a closure:
//!
//! ```
//! use pso::{Config, Pso, Recorder, StopReason};
//!
//! let config = Config::builder([(-5.0, 5.0), (-5.0, 5.0)])
//!     .swarm_size(20)
//!     .max_generations(100)
//!     .seed(7)
//!     .build()?;
//! let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
//! let mut history = Recorder::new();
//! let result = Pso::new(config).run(&sphere, &mut history)?;
//!
//! assert!(result.best_fitness < 1e-6);
//! assert_eq!(result.stop_reason, StopReason::MaxGenerations);
//! assert_eq!(result.evaluations, 20 + 100 * 20);
//! assert_eq!(history.records().len(), 101);
//! Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A constrained problem, CEC 2006 g06 (`f* = −6961.81387558015`), checkpointed after
//! generation 100 and resumed (with the `serde` feature the state could go through any serde
//! format in between):
//!
//! ```
//! use std::convert::Infallible;
//! use pso::{Config, Fitness, Observer, Pso, State};
//!
//! struct G06;
//! impl Fitness for G06 {
//!     type Error = Infallible;
//!     fn cost(&self, x: &[f64]) -> Result<f64, Infallible> {
//!         Ok((x[0] - 10.0).powi(3) + (x[1] - 20.0).powi(3))
//!     }
//!     fn constraint_count(&self) -> usize {
//!         2
//!     }
//!     fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), Infallible> {
//!         g[0] = 100.0 - (x[0] - 5.0).powi(2) - (x[1] - 5.0).powi(2);
//!         g[1] = (x[0] - 6.0).powi(2) + (x[1] - 5.0).powi(2) - 82.81;
//!         Ok(())
//!     }
//! }
//!
//! /// Keeps the state after generation 100.
//! #[derive(Default)]
//! struct Checkpoint(Option<State>);
//! impl Observer for Checkpoint {
//!     fn observe_state(&mut self, state: &State) {
//!         if state.generation() == 100 {
//!             self.0 = Some(state.clone());
//!         }
//!     }
//! }
//!
//! let config = Config::builder([(13.0, 100.0), (0.0, 100.0)])
//!     .swarm_size(40)
//!     .max_generations(400)
//!     .build()?;
//! let pso = Pso::new(config);
//! let mut checkpoint = Checkpoint::default();
//! let full = pso.run(&G06, &mut checkpoint)?;
//! assert!(full.best_feasible && (full.best_fitness + 6961.81387558015).abs() < 1.0);
//!
//! let state = checkpoint.0.ok_or("no checkpoint")?;
//! let resumed = pso.resume(state, &G06, &mut ())?;
//! assert_eq!(resumed, full);
//! Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod archive;
#[cfg(feature = "serde")]
mod checkpoint;
mod config;
mod error;
mod fitness;
mod hypervolume;
mod mopso;
#[cfg(feature = "serde")]
mod mopso_checkpoint;
mod multi;
mod observer;
mod polish;
mod solver;
mod stream;

pub use crate::config::{
    Boundary, Config, ConfigBuilder, EpsilonLevel, Inertia, InertiaSchedule, Parallelism, Stall,
};
pub use crate::error::PsoError;
pub use crate::fitness::{Batch, Evaluation, Fitness, Problem};
pub use crate::hypervolume::hypervolume;
pub use crate::mopso::{
    Mopso, MopsoConfig, MopsoGeneration, MopsoObserver, MopsoResult, MopsoState, Solution,
};
pub use crate::multi::{MultiFitness, ObjectiveCountMismatch, Objectives};
pub use crate::observer::{Generation, GenerationRecord, Observer, Recorder};
pub use crate::solver::{Pso, PsoResult, State, StopReason};
#[doc(hidden)]
pub use crate::stream::bench_draws;
