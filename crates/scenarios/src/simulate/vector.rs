//! The closed loop's vector kernel: a batch of IPMC simulations by blocks of lanes (16 or,
//! for batches of more than 16, 32 with AVX-512; 4 to 16, as the batch needs, with AVX2; 8
//! with the portable build; [`InstructionSet::block`]), so the CPU's vector units run the
//! lanes' arithmetic side by side.
//!
//! [`lockstep`](super::lockstep) overlaps the lanes' dependency chains, but its arithmetic is
//! scalar. Here every quantity of the loop is stored by blocks of `B` lanes
//! (`Vec<[f64; B]>`), and every step — the plant's table evaluation
//! ([`ipmc_plant::Plant::shape_lanes`], [`ipmc_plant::Plant::ratio_lanes`], with its
//! coefficients gathered, times each lane's plant coefficients), the four RK4 stages (kept in registers, block by block), the
//! sensor and the actuator, the controller's law with its s^{p/q}
//! ([`ismc::OddPower::apply_lanes`]) and the metrics — is written as the same scalar operation
//! on each lane of a block, in the same order as the scalar kernel, without fused
//! multiply-adds. The kernel is compiled once per instruction set and chosen at run time with
//! `pulp` (`pulp::Arch`: x86-64-v4, x86-64-v3, or the portable baseline build); everything
//! under `pulp::WithSimd::with_simd` is inlined, so the compiler vectorizes the blocks for
//! the instruction set chosen. IEEE arithmetic lane by lane gives the same bits whatever the
//! vector width: a run's trajectory depends only on its configuration, never on the
//! instruction set, the block size or the thread count (`tests/vector.rs` holds every path to
//! the scalar kernel bit for bit).
//!
//! A lane that finishes (abandoned, diverged) leaves at once: the last live lane moves into its
//! place and the freed slot becomes a copy of lane 0, so the live lanes stay packed at the
//! front and a block of only copies is no longer computed. Finishing costs a mask test per
//! block and period. But a block costs the same however few of its lanes live, which is why
//! [`SimdPath::Auto`] sends only batches of [`InstructionSet::auto_min_lanes`] or more here.
//!
//! Which batches run here: the IPMC's [`TruePlant`] with an ISMC-RRCF (fixed or adaptive
//! boundary layer), PI-RRCF (either realization) or PID controller on every lane, all lanes
//! sharing the controller's options. Anything else (another plant, mixed kinds or options, a
//! recorded trajectory) runs on the scalar lockstep, which gives the same bits.

#![allow(
    clippy::needless_range_loop,
    reason = "lane loops index several arrays at once; the indexed form is what vectorizes"
)]

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use super::{
    Accumulator, ClosedLoop, Cutoff, Divergence, ONSET_WINDOW, Outcome, Run, collect_runs, diverged,
};
use ipmc_plant::model::LaneIntervals;

use crate::{AnyController, IsmcRrcf, PiRrcf, Pid, Signal, TruePlant};

/// Which kernel runs a batch of simulations in lockstep. Every choice gives the same bits;
/// it chooses the speed only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum SimdPath {
    /// The vector kernel where it is measured faster: for a batch of at least
    /// [`InstructionSet::auto_min_lanes`] lanes, on [`InstructionSet::preferred`]; smaller
    /// batches run on the scalar lockstep, whose cost falls with every lane that finishes,
    /// where a block's does not (`docs/PERFORMANCE.md`).
    #[default]
    Auto,
    /// The vector kernel's portable build (the baseline instruction set, as on a CPU without
    /// AVX2) for every batch with a vector form.
    Portable,
    /// The vector kernel built for this instruction set (the portable build if the CPU lacks
    /// it) for every batch with a vector form, for measuring one against another.
    Force(InstructionSet),
    /// The scalar lockstep for every batch.
    Scalar,
}

/// The instruction set a vector kernel is built for, and its lanes per block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum InstructionSet {
    /// x86-64-v4 (AVX-512): blocks of 16 lanes (two 8-wide vectors) for batches of up to
    /// 16, else of 32 (four vectors).
    Avx512,
    /// x86-64-v3 (AVX2; the kernel uses no FMA): blocks of one to four 4-wide vectors.
    Avx2,
    /// The portable build for the target's baseline (SSE2 on x86-64): blocks of 8 lanes.
    Portable,
}

impl InstructionSet {
    /// The best instruction set of this CPU that the kernel is built for.
    #[must_use]
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            match pulp::Arch::new() {
                pulp::Arch::V4(_) => return Self::Avx512,
                pulp::Arch::V3(_) => return Self::Avx2,
                _ => {}
            }
        }
        Self::Portable
    }

    /// What [`SimdPath::Auto`] uses: the best instruction set of this CPU, [`Self::detect`].
    /// On a CPU with AVX2 and without AVX-512 (a Zen 3 EPYC), the paper's tuning ran about
    /// twice as fast on the AVX2 build as on the portable one (`docs/PERFORMANCE-AVX2.md`).
    #[must_use]
    pub fn preferred() -> Self {
        Self::detect()
    }

    /// The instruction set a batch of `lanes` runs with on `path`, `None` for the scalar
    /// lockstep.
    #[must_use]
    pub fn of(path: SimdPath, lanes: usize) -> Option<Self> {
        match path {
            SimdPath::Auto => {
                let isa = Self::preferred();
                (lanes >= isa.auto_min_lanes()).then_some(isa)
            }
            SimdPath::Portable => Some(Self::Portable),
            SimdPath::Force(isa) => Some(if isa.is_supported() {
                isa
            } else {
                Self::Portable
            }),
            SimdPath::Scalar => None,
        }
    }

    /// Whether this CPU runs it.
    #[must_use]
    pub fn is_supported(self) -> bool {
        matches!(
            (self, Self::detect()),
            (Self::Portable, _)
                | (Self::Avx2 | Self::Avx512, Self::Avx512)
                | (Self::Avx2, Self::Avx2)
        )
    }

    /// Its name, as the benches print it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Avx512 => "AVX-512 (x86-64-v4)",
            Self::Avx2 => "AVX2 (x86-64-v3)",
            Self::Portable => "portable (baseline)",
        }
    }

    /// The smallest batch [`SimdPath::Auto`] runs on the vector kernel built for this
    /// instruction set; smaller batches run on the scalar lockstep, whose cost falls with
    /// every lane that finishes, where a block's does not. Each measured by a tuning's batch
    /// sizes on the two kernels (the batch tables of `docs/PERFORMANCE.md` and
    /// `docs/PERFORMANCE-AVX2.md`):
    /// - AVX-512: batches of 4 and more ran faster on the vector kernel, batches of 3 slower,
    ///   so 4 (a quarter of a block of 16);
    /// - AVX2, on a CPU without AVX-512 (its blocks of 4 for such batches): batches of 3 and
    ///   more ran faster; batches of 2 about as fast (faster in two of four runs, slower in
    ///   two), so 3;
    /// - the portable build: a batch of 5 ran about as fast as on the scalar lockstep (on the
    ///   AVX-512 machine), so a whole block of 8.
    #[must_use]
    pub fn auto_min_lanes(self) -> usize {
        match self {
            Self::Avx512 => 4,
            Self::Avx2 => 3,
            Self::Portable => 8,
        }
    }

    /// Lanes per block for a batch of `lanes`.
    ///
    /// - With AVX-512 a batch of more than 16 runs in blocks of 32: four vectors per step
    ///   give the core more independent dependency chains to overlap (`docs/PERFORMANCE.md`),
    ///   and a batch of 17 to 32 is then one block, not two computed one after the other.
    /// - With AVX2 (4-wide vectors), the fewest blocks of at most 16 lanes, each of as few
    ///   whole vectors as they need: 4, 8, 12 or 16 lanes (a batch of 10 in one block of 12,
    ///   20 in two of 12). A block's period costs about the same with one live lane as with
    ///   all, and more with every vector it has: on the Zen 3 EPYC that first wrote
    ///   `docs/PERFORMANCE-AVX2.md`, the paper's tuning (two batches of 10) ran faster in
    ///   blocks of 12 than of 8 (two blocks a batch) or 16.
    /// - The portable build: blocks of 8.
    #[must_use]
    pub fn block(self, lanes: usize) -> usize {
        match self {
            Self::Avx512 if lanes > 16 => 32,
            Self::Avx512 => 16,
            Self::Avx2 => {
                let blocks = lanes.div_ceil(16).max(1);
                4 * lanes.div_ceil(4 * blocks).max(1)
            }
            Self::Portable => 8,
        }
    }
}

/// The IPMC batch on the vector kernel, or `None` if it has no vector form (then the caller
/// runs the scalar lockstep): every controller an ISMC-RRCF (fixed boundary layers or adaptive
/// ones), every one a PI-RRCF of one realization, or every one a PID, and at most one cutoff
/// criterion. The controllers are reset, not advanced: the runs
/// are the result.
pub(crate) fn lockstep<R: Signal, D: Signal>(
    closed_loop: &ClosedLoop<R, D, TruePlant>,
    controllers: &mut [AnyController],
    cutoffs: &[Option<Cutoff>],
) -> Option<Vec<Run>> {
    let isa = InstructionSet::of(closed_loop.simd, controllers.len())?;
    let plants = Plants {
        of: std::slice::from_ref(&closed_loop.plant),
        groups: &[],
    };
    Batch::of(controllers)?.run(isa, closed_loop, plants, cutoffs)
}

/// A batch whose lanes run on different plants: lane j runs `controllers[j]` on `plants[j]`,
/// with everything else (grid, signals, stages) of `closed_loop`, whose own plant is unused.
/// Lanes in the same group end together: when one is abandoned, the others of its group end
/// in the same period as abandoned too, each with its own partial criterion as the lower
/// bound. Each lane that is not ended by its group is bit-identical to a run on its own
/// plant. `None` if the batch has no vector form (as [`lockstep`]), if `closed_loop` says
/// [`SimdPath::Scalar`], or if the lists' lengths differ.
pub(crate) fn lockstep_plants<R: Signal, D: Signal>(
    closed_loop: &ClosedLoop<R, D, TruePlant>,
    plants: &[TruePlant],
    groups: &[usize],
    controllers: &mut [AnyController],
    cutoffs: &[Option<Cutoff>],
) -> Option<Vec<Run>> {
    let n = controllers.len();
    if plants.len() != n || groups.len() != n {
        return None;
    }
    // Lanes of one candidate over its samples end together, not one by one: the vector
    // kernel for any batch on `Auto`.
    let isa = InstructionSet::of(
        closed_loop.simd,
        n.max(InstructionSet::preferred().auto_min_lanes()),
    )?;
    let plants = Plants { of: plants, groups };
    Batch::of(controllers)?.run(isa, closed_loop, plants, cutoffs)
}

/// The plant of each lane (one for all if there is one) and each lane's group (none if empty).
#[derive(Clone, Copy)]
pub(crate) struct Plants<'a> {
    of: &'a [TruePlant],
    groups: &'a [usize],
}

impl Plants<'_> {
    fn get(&self, j: usize) -> &TruePlant {
        match self.of {
            [one] => one,
            many => &many[j.min(many.len() - 1)],
        }
    }
}

/// A batch of one controller type with a vector law.
enum Batch {
    IsmcRrcf(Vec<IsmcRrcf>),
    PiRrcf(Vec<PiRrcf>),
    Pid(Vec<Pid>),
}

impl Batch {
    fn of(controllers: &[AnyController]) -> Option<Self> {
        /// Every controller as `T`, or `None` if one is of another kind.
        fn all<T>(
            controllers: &[AnyController],
            one: impl Fn(&AnyController) -> Option<T>,
        ) -> Option<Vec<T>> {
            controllers.iter().map(one).collect()
        }
        Some(match controllers.first()? {
            AnyController::IsmcRrcf(_) | AnyController::IsmcRrcfAdaptive(_) => {
                Self::IsmcRrcf(all(controllers, |c| match c {
                    AnyController::IsmcRrcf(c) => Some(*c),
                    AnyController::IsmcRrcfAdaptive(c) => Some(*c.controller()),
                    _ => None,
                })?)
            }
            AnyController::PiRrcf(_) => Self::PiRrcf(all(controllers, |c| match c {
                AnyController::PiRrcf(c) => Some(*c),
                _ => None,
            })?),
            AnyController::Pid(_) => Self::Pid(all(controllers, |c| match c {
                AnyController::Pid(c) => Some(*c),
                _ => None,
            })?),
        })
    }

    /// Runs the batch on the kernel for `isa` ([`dispatch`] on its controllers' type).
    fn run<R: Signal, D: Signal>(
        self,
        isa: InstructionSet,
        closed_loop: &ClosedLoop<R, D, TruePlant>,
        plants: Plants<'_>,
        cutoffs: &[Option<Cutoff>],
    ) -> Option<Vec<Run>> {
        match self {
            Self::IsmcRrcf(mut c) => dispatch(isa, closed_loop, plants, &mut c, cutoffs),
            Self::PiRrcf(mut c) => dispatch(isa, closed_loop, plants, &mut c, cutoffs),
            Self::Pid(mut c) => dispatch(isa, closed_loop, plants, &mut c, cutoffs),
        }
    }

    /// Whether the batch's lanes build (shared options, one kind of boundary layer, …) once
    /// the controllers are reset for the control period `ts`, as [`dispatch`] resets them.
    fn has_lanes(self, ts: f64) -> bool {
        fn build<L: VectorLaw>(mut controllers: Vec<L>, ts: f64) -> bool {
            for controller in &mut controllers {
                controller.reset(ts);
            }
            L::lanes::<4>(&controllers).is_some()
        }
        match self {
            Self::IsmcRrcf(c) => build(c, ts),
            Self::PiRrcf(c) => build(c, ts),
            Self::Pid(c) => build(c, ts),
        }
    }
}

/// A loop's signals on its grid, for the vector kernel: per control period k, r(t) and, for
/// each substep j, d(t₀), d(t₀ + h/2) and d(t₀ + h) (t = k·Ts, t₀ = t + j·h), the values the
/// kernel would evaluate, so that the runs of a tuning read them rather than evaluate them
/// again in every run (a [`Signal`] is a function of t). Evaluated on the loop's second
/// vector lockstep (a loop run once pays nothing), and only up to [`SIGNAL_VALUES`] values:
/// longer grids evaluate the signals in the loop.
///
/// Copies of a loop share its table, as loops of one scenario's samples can
/// ([`ClosedLoop::share_signals_with`]): their signals and grid are the same.
#[derive(Clone, Default)]
pub(crate) struct SignalTable(Arc<SignalCache>);

/// The shared state of a [`SignalTable`].
#[derive(Default)]
struct SignalCache {
    /// Whether a vector lockstep ran on a loop that shares the table.
    used: AtomicBool,
    table: OnceLock<Option<Box<[f64]>>>,
}

/// The largest signal table kept (16 MiB): the paper's 50-s grid needs 200 000 values.
const SIGNAL_VALUES: usize = 1 << 21;

/// The table follows from the loop's grid and signals, which `ClosedLoop`'s comparison covers.
impl PartialEq for SignalTable {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for SignalTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SignalTable")
    }
}

impl<R: Signal, D: Signal, P> ClosedLoop<R, D, P> {
    /// The loop's [`SignalTable`]: `1 + 3·substeps` values a period, or `None` for a grid
    /// longer than [`SIGNAL_VALUES`] values.
    fn signal_table(&self) -> Option<&[f64]> {
        if !self.signals.0.used.swap(true, Ordering::Relaxed) {
            // The first use: the kernel evaluates the signals itself.
            return None;
        }
        let (ts, substeps) = (self.config.ts, self.config.substeps);
        let stride = signals_per_period(substeps);
        self.signals
            .0
            .table
            .get_or_init(|| {
                let values = self.periods.checked_mul(stride)?;
                if values > SIGNAL_VALUES {
                    return None;
                }
                let (h, half) = self.config.stage_steps();
                let mut table = Vec::with_capacity(values);
                for k in 0..self.periods {
                    // The times exactly as the kernel forms them.
                    let t = k as f64 * ts;
                    table.push(self.reference.value(t));
                    for j in 0..substeps {
                        let t0 = t + f64::from(j) * h;
                        table.push(self.disturbance.value(t0));
                        table.push(self.disturbance.value(t0 + half));
                        table.push(self.disturbance.value(t0 + h));
                    }
                }
                Some(table.into())
            })
            .as_deref()
    }
}

impl<R: Signal + PartialEq, D: Signal + PartialEq, P: crate::ContinuousPlant> ClosedLoop<R, D, P> {
    /// Makes this loop share `other`'s signal table if the two differ only in their plants
    /// (`same_but_plant`), so that a robust tuning's samples keep one table, not one each.
    pub(crate) fn share_signals_with(&mut self, other: &Self) {
        if self.same_but_plant(other) {
            self.signals = other.signals.clone();
        }
    }
}

#[cfg(test)]
impl<R, D, P> ClosedLoop<R, D, P> {
    /// Whether the two loops share one signal table, and it was built.
    pub(crate) fn shares_built_signals_with(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.signals.0, &other.signals.0)
            && self.signals.0.table.get().is_some_and(Option::is_some)
    }
}

/// The signal table's values a period: r(t), then d at the three stage times of each
/// substep.
fn signals_per_period(substeps: u32) -> usize {
    1 + 3 * substeps as usize
}

impl<R: Signal, D: Signal> ClosedLoop<R, D, TruePlant> {
    /// The instruction set a lockstep batch of `controllers` with `cutoffs` runs with on this
    /// loop ([`ClosedLoop::with_simd`]), or `None` if it runs on the scalar lockstep (a
    /// controller without a vector law, mixed kinds or options, cutoffs on different
    /// criteria, or [`SimdPath::Scalar`]).
    #[must_use]
    pub fn vector_path(
        &self,
        controllers: &[AnyController],
        cutoffs: &[Option<Cutoff>],
    ) -> Option<InstructionSet> {
        let isa = InstructionSet::of(self.simd, controllers.len())?;
        shared_criterion(cutoffs)?;
        Batch::of(controllers)?
            .has_lanes(self.config.ts)
            .then_some(isa)
    }
}

/// Runs `controllers` on the kernel for `isa` (`None` if their law has no vector form).
pub(crate) fn dispatch<R: Signal, D: Signal, L: VectorLaw>(
    isa: InstructionSet,
    closed_loop: &ClosedLoop<R, D, TruePlant>,
    plants: Plants<'_>,
    controllers: &mut [L],
    cutoffs: &[Option<Cutoff>],
) -> Option<Vec<Run>> {
    let criterion = shared_criterion(cutoffs)?;
    let stages = !(closed_loop.actuator.is_ideal() && closed_loop.sensor.is_ideal());
    let ts = closed_loop.config.ts;
    for controller in controllers.iter_mut() {
        controller.reset(ts);
    }
    let n = controllers.len();
    if plants.of.is_empty() {
        return None;
    }
    macro_rules! kernel {
        ($b:literal) => {
            Kernel::<$b, R, D, L> {
                closed_loop,
                plants,
                lanes: L::lanes::<$b>(controllers)?,
                n,
                cutoffs,
                criterion,
                stages,
            }
        };
    }
    Some(match isa {
        #[cfg(target_arch = "x86_64")]
        InstructionSet::Avx512 => match pulp::Arch::new() {
            pulp::Arch::V4(simd) if isa.block(n) == 32 => pulp::Simd::vectorize(simd, kernel!(32)),
            pulp::Arch::V4(simd) => pulp::Simd::vectorize(simd, kernel!(16)),
            _ => kernel!(8).run(),
        },
        #[cfg(target_arch = "x86_64")]
        // The AVX2 build, also on a CPU with AVX-512 (where `V3::try_new` succeeds too).
        InstructionSet::Avx2 => match pulp::x86::V3::try_new() {
            Some(simd) => match isa.block(n) {
                4 => pulp::Simd::vectorize(simd, kernel!(4)),
                8 => pulp::Simd::vectorize(simd, kernel!(8)),
                12 => pulp::Simd::vectorize(simd, kernel!(12)),
                _ => pulp::Simd::vectorize(simd, kernel!(16)),
            },
            None => kernel!(8).run(),
        },
        _ => kernel!(8).run(),
    })
}

/// One batch for the kernel with blocks of `B` lanes, run under the instruction set that
/// `pulp` enables around [`pulp::WithSimd::with_simd`] (everything below it is inlined, so
/// it is compiled for that instruction set).
struct Kernel<'a, const B: usize, R, D, L: VectorLaw> {
    closed_loop: &'a ClosedLoop<R, D, TruePlant>,
    plants: Plants<'a>,
    lanes: L::Lanes<B>,
    n: usize,
    cutoffs: &'a [Option<Cutoff>],
    criterion: crate::Criterion,
    stages: bool,
}

impl<const B: usize, R: Signal, D: Signal, L: VectorLaw> Kernel<'_, B, R, D, L> {
    #[inline(always)]
    fn run(self) -> Vec<Run> {
        let Self {
            closed_loop,
            plants,
            lanes,
            n,
            cutoffs,
            criterion,
            stages,
        } = self;
        if stages {
            kernel::<B, true, R, D, L>(closed_loop, plants, lanes, n, cutoffs, criterion)
        } else {
            kernel::<B, false, R, D, L>(closed_loop, plants, lanes, n, cutoffs, criterion)
        }
    }
}

impl<const B: usize, R: Signal, D: Signal, L: VectorLaw> pulp::WithSimd for Kernel<'_, B, R, D, L> {
    type Output = Vec<Run>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Vec<Run> {
        self.run()
    }
}

/// The one criterion of the batch's cutoffs (ISE if there are none); `None` if they differ.
fn shared_criterion(cutoffs: &[Option<Cutoff>]) -> Option<crate::Criterion> {
    let mut criteria = cutoffs.iter().flatten().map(Cutoff::criterion);
    let first = criteria.next().unwrap_or(crate::Criterion::Ise);
    criteria.all(|c| c == first).then_some(first)
}

/// One block's view of a control period: what each lane's controller observes.
pub(crate) struct BlockObservation<const B: usize> {
    /// r(t_k), the same for every lane.
    pub(crate) reference: f64,
    /// y_m,k per lane.
    pub(crate) output: [f64; B],
    /// x_k per lane.
    pub(crate) state: [f64; B],
    /// The actuator's limits per lane.
    pub(crate) lower: [f64; B],
    pub(crate) upper: [f64; B],
}

/// A controller whose law runs on blocks of lanes, each lane bit-identical to
/// [`crate::Controller::control`] of its controller.
pub(crate) trait VectorLaw: crate::Controller<f64> + Copy {
    /// The parameters and state of every lane, by blocks.
    type Lanes<const B: usize>: LaneState<B>;

    /// The lanes of `controllers` (reset), padded with copies of the first to whole blocks;
    /// `None` if one of them has no vector form or they do not share their options.
    fn lanes<const B: usize>(controllers: &[Self]) -> Option<Self::Lanes<B>>;
}

/// The per-lane state of a [`VectorLaw`].
pub(crate) trait LaneState<const B: usize> {
    /// u_k of every lane of block `block`, advancing the lanes' state.
    fn control(&mut self, block: usize, obs: &BlockObservation<B>) -> [f64; B];

    /// Lane `from`'s parameters and state copied to lane `to`.
    fn copy_lane(&mut self, from: usize, to: usize);
}

/// Per-lane values by blocks of `B`.
pub(crate) type Blocks<const B: usize> = Vec<[f64; B]>;

/// `values` of every lane padded to whole blocks with copies of the first.
pub(crate) fn blocks<const B: usize>(values: impl ExactSizeIterator<Item = f64>) -> Blocks<B> {
    let n = values.len();
    let mut out = vec![[0.0; B]; n.div_ceil(B).max(1)];
    let mut first = 0.0;
    for (j, v) in values.enumerate() {
        if j == 0 {
            first = v;
        }
        out[j / B][j % B] = v;
    }
    for j in n..out.len() * B {
        out[j / B][j % B] = first;
    }
    out
}

/// Copies lane `from` of `v` to lane `to`.
#[inline]
pub(crate) fn copy<const B: usize>(v: &mut [[f64; B]], from: usize, to: usize) {
    v[to / B][to % B] = v[from / B][from % B];
}

/// A block's per-lane values kept together, so that a kernel reaches all of them through one
/// bounds check and one base address (values in separate vectors each reloaded their vector's
/// address and length after every store).
pub(crate) trait LaneBlock<const B: usize>: Copy {
    /// Every per-lane value of the block.
    fn rows_mut(&mut self) -> impl IntoIterator<Item = &mut [f64; B]>;
}

/// Copies lane `from` of `blocks` to lane `to`, every row.
pub(crate) fn copy_block_lane<const B: usize, T: LaneBlock<B>>(
    blocks: &mut [T],
    from: usize,
    to: usize,
) {
    let mut source = blocks[from / B];
    let target = &mut blocks[to / B];
    for (source, target) in source.rows_mut().into_iter().zip(target.rows_mut()) {
        target[to % B] = source[from % B];
    }
}

/// Whether integration may go on for each lane: conditional integration
/// ([`ismc::InputLimits::allows_integration`]) with the push of the update, always where the
/// limits are not a valid range.
#[inline(always)]
pub(crate) fn integration_allowed<const B: usize>(
    obs: &BlockObservation<B>,
    u: &[f64; B],
    push: &[f64; B],
) -> [bool; B] {
    let mut allowed = [true; B];
    for i in 0..B {
        let (lower, upper) = (obs.lower[i], obs.upper[i]);
        // `InputLimits::new` accepts exactly lower < upper (neither NaN).
        let valid = lower < upper;
        allowed[i] =
            !valid || !((u[i] > upper && push[i] > 0.0) || (u[i] < lower && push[i] < 0.0));
    }
    allowed
}

/// The loop's lanes: plant state, metrics and bookkeeping.
struct Loop<const B: usize> {
    /// The caller's index of each live lane.
    slots: Vec<usize>,
    /// The group of each live lane (`usize::MAX`: none).
    groups: Vec<usize>,
    /// Live lanes (the first `live` lanes; the rest of the last block are copies of lane 0).
    live: usize,
    /// The lanes by blocks of `B`, every value of a block in one place (one bounds check and
    /// one base address for all of them, where separate vectors each reloaded theirs after
    /// every store).
    blocks: Vec<LoopBlock<B>>,
    /// Per disturbance onset, the peak |e| of each lane.
    peaks: Vec<Blocks<B>>,
}

/// One block of the loop's lanes.
#[derive(Clone, Copy)]
struct LoopBlock<const B: usize> {
    x: [f64; B],
    /// u_{k−1} as applied (0 before the first period).
    u: [f64; B],
    /// y_k, the true output.
    y: [f64; B],
    /// The command of this period.
    command: [f64; B],
    /// K(x_k), shared by the output and the first stage.
    gain: [f64; B],
    /// The cutoff of each lane (+∞: none).
    limit: [f64; B],
    /// Each lane's plant: N(x) = n·√G, K(x) = k·√G/G′, a, and the output uncertainty Δ.
    n_coeff: [f64; B],
    k_coeff: [f64; B],
    a: [f64; B],
    delta: [f64; B],
    e2: [f64; B],
    abs_e: [f64; B],
    t_abs_e: [f64; B],
    t_e2: [f64; B],
    variation: [f64; B],
    peak_u: [f64; B],
    overshoot: [f64; B],
    /// The table intervals its lanes were last evaluated in.
    intervals: LaneIntervals<B>,
}

impl<const B: usize> LaneBlock<B> for LoopBlock<B> {
    fn rows_mut(&mut self) -> impl IntoIterator<Item = &mut [f64; B]> {
        [
            &mut self.x,
            &mut self.u,
            &mut self.y,
            &mut self.command,
            &mut self.gain,
            &mut self.limit,
            &mut self.n_coeff,
            &mut self.k_coeff,
            &mut self.a,
            &mut self.delta,
            &mut self.e2,
            &mut self.abs_e,
            &mut self.t_abs_e,
            &mut self.t_e2,
            &mut self.variation,
            &mut self.peak_u,
            &mut self.overshoot,
        ]
    }
}

impl<const B: usize> Loop<B> {
    fn blocks(&self) -> usize {
        self.live.div_ceil(B)
    }

    /// Moves lane `from` to `to` (the plant's and the metrics' part).
    fn copy_lane(&mut self, from: usize, to: usize) {
        copy_block_lane(&mut self.blocks, from, to);
        self.blocks[to / B].intervals.forget(to % B);
        for v in &mut self.peaks {
            copy(v, from, to);
        }
    }

    /// Lane `j`'s metrics after `periods` periods.
    fn accumulator(&self, j: usize, periods: usize, onsets: &[f64]) -> Accumulator {
        let (block, i) = (&self.blocks[j / B], j % B);
        let mut acc = Accumulator::new(onsets);
        acc.e2 = block.e2[i];
        acc.abs_e = block.abs_e[i];
        acc.t_abs_e = block.t_abs_e[i];
        acc.t_e2 = block.t_e2[i];
        acc.variation = block.variation[i];
        acc.peak_u = block.peak_u[i];
        acc.overshoot = block.overshoot[i];
        for (peak, v) in acc.peaks.iter_mut().zip(&self.peaks) {
            peak.peak_error = v[j / B][j % B];
        }
        acc.periods = periods;
        acc
    }
}

/// The vector kernel; `STAGES` is false only for an ideal actuator and sensor.
#[inline(always)]
fn kernel<const B: usize, const STAGES: bool, R: Signal, D: Signal, L: VectorLaw>(
    cl: &ClosedLoop<R, D, TruePlant>,
    plants: Plants<'_>,
    mut law: L::Lanes<B>,
    n: usize,
    cutoffs: &[Option<Cutoff>],
    criterion: crate::Criterion,
) -> Vec<Run> {
    let ts = cl.config.ts;
    let substeps = cl.config.substeps;
    let (h, half) = cl.config.stage_steps();
    let sixth = h / 6.0;
    let signals = cl.signal_table();
    let stride = signals_per_period(substeps);
    // The table is the same for every plant; each lane's coefficients are its own.
    let table = plants.get(0).plant();
    let onsets = &cl.onsets;
    let zeros = || blocks::<B>((0..n).map(|_| 0.0));
    let per_lane = |f: fn(&TruePlant) -> f64| blocks::<B>((0..n).map(|j| f(plants.get(j))));
    let n_coeff = per_lane(|p| p.plant().output_coefficient());
    let k_coeff = per_lane(|p| p.plant().gain_coefficient());
    let a = per_lane(|p| p.plant().a());
    let delta = per_lane(TruePlant::output_uncertainty);
    let limit = blocks::<B>((0..n).map(|j| {
        cutoffs
            .get(j)
            .copied()
            .flatten()
            .map_or(f64::INFINITY, |c| c.limit())
    }));
    let zero = [0.0; B];
    let mut lp = Loop::<B> {
        slots: (0..n).collect(),
        groups: (0..n)
            .map(|j| plants.groups.get(j).copied().unwrap_or(usize::MAX))
            .collect(),
        live: n,
        blocks: (0..n_coeff.len())
            .map(|b| LoopBlock {
                x: zero,
                u: zero,
                y: zero,
                command: zero,
                gain: zero,
                limit: limit[b],
                n_coeff: n_coeff[b],
                k_coeff: k_coeff[b],
                a: a[b],
                delta: delta[b],
                e2: zero,
                abs_e: zero,
                t_abs_e: zero,
                t_e2: zero,
                variation: zero,
                peak_u: zero,
                overshoot: zero,
                intervals: LaneIntervals::new(),
            })
            .collect(),
        peaks: onsets.iter().map(|_| zeros()).collect(),
    };
    let mut runs: Vec<Option<Run>> = (0..n).map(|_| None).collect();
    // The reference's level and the sign of its last change: shared by all lanes.
    let (mut level, mut direction) = (0.0f64, 0.0f64);

    // Ends lane j (moving the last live lane into its place) with `outcome` after `periods`.
    let mut finish =
        |lp: &mut Loop<B>, law: &mut L::Lanes<B>, j: usize, outcome: Outcome, periods: usize| {
            let metrics = lp.accumulator(j, periods, onsets).finish(ts);
            if let Some(run) = runs.get_mut(lp.slots[j]) {
                *run = Some(Run { outcome, metrics });
            }
            let last = lp.live - 1;
            if j != last {
                lp.copy_lane(last, j);
                law.copy_lane(last, j);
                lp.slots[j] = lp.slots[last];
                lp.groups[j] = lp.groups[last];
            }
            lp.slots.pop();
            lp.groups.pop();
            lp.live = last;
        };
    // After lanes left: the slots past the live lanes become copies of lane 0 again.
    let repad = |lp: &mut Loop<B>, law: &mut L::Lanes<B>| {
        if lp.live > 0 {
            for j in lp.live..lp.blocks() * B {
                lp.copy_lane(0, j);
                law.copy_lane(0, j);
            }
        }
    };

    'periods: for k in 0..cl.periods {
        if lp.live == 0 {
            break;
        }
        // k < 2³² is exact in f64.
        let t = k as f64 * ts;
        let row = signals.and_then(|table| table.get(k * stride..(k + 1) * stride));
        let r = match row {
            Some(&[r, ..]) => r,
            _ => cl.reference.value(t),
        };
        if !r.is_finite() {
            while lp.live > 0 {
                finish(
                    &mut lp,
                    &mut law,
                    0,
                    diverged(t, Divergence::Reference { value: r }),
                    k,
                );
            }
            break;
        }
        if r != level {
            direction = if r > level { 1.0 } else { -1.0 };
            level = r;
        }
        let noise = if STAGES {
            cl.noise.get(k).copied().unwrap_or(0.0)
        } else {
            0.0
        };
        // The state noise of this period (the IPMC's one component; 0 without it).
        let state_noise = if STAGES {
            cl.state_noise.get(k).copied().unwrap_or(0.0)
        } else {
            0.0
        };
        // Outputs and the control law, block by block. A lane whose output is not finite is
        // ended below, before this period counts, as the scalar kernel ends it before its
        // controller runs: its law's lane state is discarded with it, so calling the law on it
        // here changes no other lane.
        let mut bad_lane = false;
        for b in 0..lp.blocks() {
            let block = &mut lp.blocks[b];
            let x = block.x;
            let [sqrt_g, ratio] = table.shape_lanes(&x, &mut block.intervals);
            let (n_coeff, k_coeff, delta) = (block.n_coeff, block.k_coeff, block.delta);
            let mut y = [0.0; B];
            let mut gain = [0.0; B];
            for i in 0..B {
                let output = n_coeff[i] * sqrt_g[i];
                gain[i] = k_coeff[i] * ratio[i];
                // y = N(x) + Δ·√G(x), and exactly N(x) without uncertainty.
                y[i] = if delta[i] == 0.0 {
                    output
                } else {
                    output + delta[i] * sqrt_g[i]
                };
            }
            block.gain = gain;
            block.y = y;
            let (measured, lower, upper) = if STAGES {
                let (lower, upper) = limits(cl, &block.u, ts);
                let mut measured = [0.0; B];
                for i in 0..B {
                    measured[i] = cl.sensor.measure(y[i], noise);
                }
                (measured, lower, upper)
            } else {
                (y, [f64::NEG_INFINITY; B], [f64::INFINITY; B])
            };
            // x + n per lane, as `StateVector::perturbed` of the scalar kernel; without state
            // noise n = 0, and x + 0 is x to the bit: x ≥ 0 is finite and never −0 (x(0) = +0,
            // and a sum is −0 only if both terms are). Measured: no more instructions than
            // passing x (callgrind, the portable build), where a branch on the noise cost 1 %.
            let state = if STAGES {
                let mut state = x;
                for i in 0..B {
                    state[i] += state_noise;
                }
                state
            } else {
                x
            };
            let obs = BlockObservation {
                reference: r,
                output: measured,
                state,
                lower,
                upper,
            };
            let command = law.control(b, &obs);
            // y = N(x) + Δ·√G(x) is finite for every x in the domain unless a product
            // overflows (a Δ or an output coefficient near f64::MAX), so it is tested with the
            // command, by one addition: the sum is not finite if either is not (or, rarely,
            // if it overflows; the search below then finds no lane to end).
            bad_lane |= any_lane::<B>(|i| !(command[i] + y[i]).is_finite());
            block.command = command;
        }
        if bad_lane {
            // Rare: a lane whose output or command is not finite ends before this period
            // counts, the output tested first (as the scalar kernel does).
            let mut j = 0;
            while j < lp.live {
                let block = &lp.blocks[j / B];
                let (y, command) = (block.y[j % B], block.command[j % B]);
                if !y.is_finite() {
                    let outcome = diverged(t, Divergence::NonFiniteOutput { value: y });
                    finish(&mut lp, &mut law, j, outcome, k);
                } else if !command.is_finite() {
                    let outcome = diverged(t, Divergence::Control { u: command });
                    finish(&mut lp, &mut law, j, outcome, k);
                } else {
                    j += 1;
                }
            }
            repad(&mut lp, &mut law);
            if lp.live == 0 {
                break;
            }
        }
        // The applied inputs and the period's metrics.
        for b in 0..lp.blocks() {
            let block = &mut lp.blocks[b];
            let (y, command, previous) = (block.y, block.command, block.u);
            // lower ≤ upper by the actuator's validation (and u_{k−1} within them).
            let u: [f64; B] = if STAGES {
                let (lower, upper) = limits(cl, &previous, ts);
                let mut u = [0.0; B];
                for i in 0..B {
                    u[i] = command[i].max(lower[i]).min(upper[i]);
                }
                u
            } else {
                command
            };
            let (mut overshoot, mut e2s, mut abs_es) = (block.overshoot, block.e2, block.abs_e);
            let (mut t_abs_es, mut t_e2s) = (block.t_abs_e, block.t_e2);
            let (mut variation, mut peak_u) = (block.variation, block.peak_u);
            let mut abs_e_k = [0.0; B];
            for i in 0..B {
                let e = y[i] - r;
                overshoot[i] = overshoot[i].max(e * direction);
                let (e2, abs_e) = (e * e, e.abs());
                abs_e_k[i] = abs_e;
                e2s[i] += e2;
                abs_es[i] += abs_e;
                t_abs_es[i] += t * abs_e;
                t_e2s[i] += t * e2;
                peak_u[i] = peak_u[i].max(u[i].abs());
            }
            if k > 0 {
                for i in 0..B {
                    variation[i] += (u[i] - previous[i]).abs();
                }
            }
            (block.overshoot, block.e2, block.abs_e) = (overshoot, e2s, abs_es);
            (block.t_abs_e, block.t_e2) = (t_abs_es, t_e2s);
            (block.variation, block.peak_u) = (variation, peak_u);
            block.u = u;
            for (peaks, &onset) in lp.peaks.iter_mut().zip(onsets) {
                if t >= onset && t <= onset + ONSET_WINDOW {
                    let mut peak = peaks[b];
                    for i in 0..B {
                        peak[i] = peak[i].max(abs_e_k[i]);
                    }
                    peaks[b] = peak;
                }
            }
        }
        // Early abandon: the partial criterion over the cutoff.
        let mut over = false;
        for b in 0..lp.blocks() {
            let block = &lp.blocks[b];
            let partial = partial_of(block, criterion);
            over |= any_lane::<B>(|i| partial[i] * ts > block.limit[i]);
        }
        if over {
            let mut ended = Vec::new();
            let mut j = 0;
            while j < lp.live {
                let block = &lp.blocks[j / B];
                let partial = partial_of(block, criterion)[j % B] * ts;
                if partial > block.limit[j % B] {
                    if lp.groups[j] != usize::MAX {
                        ended.push(lp.groups[j]);
                    }
                    let outcome = Outcome::Abandoned {
                        t,
                        lower_bound: partial,
                    };
                    finish(&mut lp, &mut law, j, outcome, k + 1);
                } else {
                    j += 1;
                }
            }
            // The rest of an abandoned lane's group ends with it.
            let mut j = 0;
            while !ended.is_empty() && j < lp.live {
                if ended.contains(&lp.groups[j]) {
                    let partial = partial_of(&lp.blocks[j / B], criterion)[j % B] * ts;
                    let outcome = Outcome::Abandoned {
                        t,
                        lower_bound: partial,
                    };
                    finish(&mut lp, &mut law, j, outcome, k + 1);
                } else {
                    j += 1;
                }
            }
            repad(&mut lp, &mut law);
            if lp.live == 0 {
                break;
            }
        }
        // The plant: `substeps` RK4 steps with u held, each stage for every block before the
        // next stage, every stage state checked against the domain.
        for j in 0..substeps {
            let t0 = t + f64::from(j) * h;
            let stage = 1 + 3 * j as usize;
            let (d1, d2, d4) = match row.and_then(|row| row.get(stage..stage + 3)) {
                Some(&[d1, d2, d4]) => (d1, d2, d4),
                _ => (
                    cl.disturbance.value(t0),
                    cl.disturbance.value(t0 + half),
                    cl.disturbance.value(t0 + h),
                ),
            };
            if let Some(value) = [d1, d2, d4].into_iter().find(|d| !d.is_finite()) {
                while lp.live > 0 {
                    let outcome = diverged(t0 + h, Divergence::Disturbance { value });
                    finish(&mut lp, &mut law, 0, outcome, k + 1);
                }
                break 'periods;
            }
            let t_end = t0 + h;
            // Block by block, the four stages in registers; a lane whose stage state leaves
            // the domain keeps that state (the first such stage's) and is ended after the
            // sweep, as the scalar kernel ends it at that stage.
            let mut outside = false;
            for b in 0..lp.blocks() {
                let block = &mut lp.blocks[b];
                let (x, u) = (block.x, block.u);
                let (k_coeff, a) = (block.k_coeff, block.a);
                let kept = &block.intervals;
                let gain = |s: &[f64; B]| gain_lanes(table, s, kept, &k_coeff);
                let g1 = if j > 0 { gain(&x) } else { block.gain };
                let mut k1 = [0.0; B];
                let mut s1 = [0.0; B];
                for i in 0..B {
                    k1[i] = g1[i] * (a[i] * u[i] - x[i]) + d1;
                    s1[i] = x[i] + half * k1[i];
                }
                let g2 = gain(&s1);
                let mut k2 = [0.0; B];
                let mut s2 = [0.0; B];
                for i in 0..B {
                    k2[i] = g2[i] * (a[i] * u[i] - s1[i]) + d2;
                    s2[i] = x[i] + half * k2[i];
                }
                let g3 = gain(&s2);
                let mut k3 = [0.0; B];
                let mut s3 = [0.0; B];
                for i in 0..B {
                    k3[i] = g3[i] * (a[i] * u[i] - s2[i]) + d2;
                    s3[i] = x[i] + h * k3[i];
                }
                let g4 = gain(&s3);
                let mut next = [0.0; B];
                for i in 0..B {
                    let k4 = g4[i] * (a[i] * u[i] - s3[i]) + d4;
                    next[i] = x[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4);
                }
                // Any stage state outside the domain, counted without branches.
                let mut out = 0u64;
                for i in 0..B {
                    out += u64::from(!inside(s1[i]))
                        + u64::from(!inside(s2[i]))
                        + u64::from(!inside(s3[i]))
                        + u64::from(!inside(next[i]));
                }
                let any = out > 0;
                if any {
                    // Rare: the lane keeps the first stage state outside the domain.
                    first_outside(&mut next, &s1, &s2, &s3);
                }
                outside |= any;
                block.x = next;
            }
            if outside {
                retire_outside::<B, L>(
                    plants,
                    &mut lp,
                    &mut law,
                    &mut finish,
                    &repad,
                    t_end,
                    k + 1,
                );
            }
            if lp.live == 0 {
                break 'periods;
            }
        }
    }
    let periods = cl.periods;
    while lp.live > 0 {
        // Every lane still live completed all periods.
        let j = lp.live - 1;
        let metrics = lp.accumulator(j, periods, onsets).finish(ts);
        if let Some(run) = runs.get_mut(lp.slots[j]) {
            *run = Some(Run {
                outcome: Outcome::Completed,
                metrics,
            });
        }
        lp.live -= 1;
    }
    collect_runs(runs, ts)
}

/// K(s) per lane of a block: the table's ratio times each lane's coefficient. A function,
/// not a closure: a closure this size was left out of line, off the instruction set.
#[inline(always)]
fn gain_lanes<const B: usize>(
    table: &ipmc_plant::Plant,
    s: &[f64; B],
    kept: &LaneIntervals<B>,
    k_coeff: &[f64; B],
) -> [f64; B] {
    let mut g = table.ratio_lanes(s, kept);
    for i in 0..B {
        g[i] *= k_coeff[i];
    }
    g
}

/// The actuator's limits for each lane of a block, given u_{k−1}.
#[inline(always)]
fn limits<const B: usize, R, D>(
    cl: &ClosedLoop<R, D, TruePlant>,
    previous: &[f64; B],
    ts: f64,
) -> ([f64; B], [f64; B]) {
    let mut lower = [0.0; B];
    let mut upper = [0.0; B];
    for i in 0..B {
        (lower[i], upper[i]) = cl.actuator.limits(previous[i], ts);
    }
    (lower, upper)
}

/// Each lane of `next` replaced by the first of its stage states `s1`, `s2`, `s3` outside the
/// domain, if any (the state the scalar kernel ends the lane with).
#[inline(never)]
#[cold]
fn first_outside<const B: usize>(next: &mut [f64; B], s1: &[f64; B], s2: &[f64; B], s3: &[f64; B]) {
    for i in 0..B {
        if !inside(s1[i]) {
            next[i] = s1[i];
        } else if !inside(s2[i]) {
            next[i] = s2[i];
        } else if !inside(s3[i]) {
            next[i] = s3[i];
        }
    }
}

/// Whether `test` holds for any lane `i < B`, four lanes (one AVX2 vector) at a time: each
/// four is one vector test and a branch. A fold over all the lanes packed the flags to bytes
/// before testing them (a block of 12 is no whole number of 8- or 16-lane vectors), and
/// `Iterator::any` tested and branched lane by lane.
#[inline(always)]
fn any_lane<const B: usize>(test: impl Fn(usize) -> bool) -> bool {
    let mut i = 0;
    while i < B {
        let mut any = false;
        for j in i..B.min(i + 4) {
            any |= test(j);
        }
        if any {
            return true;
        }
        i += 4;
    }
    false
}

/// Whether x lies in the IPMC's domain: finite and x ≥ 0 ([`TruePlant`]'s `in_domain`).
#[inline(always)]
fn inside(x: f64) -> bool {
    (0.0..=f64::MAX).contains(&x)
}

/// The partial sums of `criterion` of a block.
#[inline(always)]
fn partial_of<const B: usize>(block: &LoopBlock<B>, criterion: crate::Criterion) -> [f64; B] {
    match criterion {
        crate::Criterion::Ise => block.e2,
        crate::Criterion::Iae => block.abs_e,
        crate::Criterion::Itae => block.t_abs_e,
        crate::Criterion::Itse => block.t_e2,
    }
}

/// Ends, as diverged at `t`, every live lane whose state (the stage state that left the
/// domain) is outside it.
#[inline(never)]
#[cold]
fn retire_outside<const B: usize, L: VectorLaw>(
    plants: Plants<'_>,
    lp: &mut Loop<B>,
    law: &mut L::Lanes<B>,
    finish: &mut impl FnMut(&mut Loop<B>, &mut L::Lanes<B>, usize, Outcome, usize),
    repad: &impl Fn(&mut Loop<B>, &mut L::Lanes<B>),
    t: f64,
    periods: usize,
) {
    let mut j = 0;
    while j < lp.live {
        let x = lp.blocks[j / B].x[j % B];
        if inside(x) {
            j += 1;
        } else {
            let reason = crate::ContinuousPlant::domain_error(plants.get(lp.slots[j]), &x);
            finish(lp, law, j, diverged(t, reason), periods);
        }
    }
    repad(lp, law);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControllerConfig, ControllerKind, Criterion, Evaluator, Scenario};

    #[test]
    fn the_signal_table_holds_the_signals_at_the_stage_times_from_the_second_use() {
        use crate::{SimulationConfig, Waveform};
        let grid = |horizon: f64| SimulationConfig {
            ts: 1e-3,
            horizon,
            substeps: 2,
        };
        let (reference, disturbance) = (Waveform::paper_reference(), Waveform::paper_disturbance());
        let cl = ClosedLoop::new(
            TruePlant::exact(ipmc_plant::Plant::default()),
            reference.clone(),
            disturbance.clone(),
            grid(30.0),
        )
        .unwrap();
        assert!(
            cl.signal_table().is_none(),
            "the first use evaluates in the loop"
        );
        let table = cl.signal_table().expect("built on the second use");
        assert_eq!(table.len(), 30_000 * 7);
        for k in [0, 9_999, 10_000, 12_000, 12_999, 13_000, 25_000, 29_999] {
            let t = k as f64 * 1e-3;
            let mut expected = vec![reference.value(t)];
            for j in 0..2 {
                let t0 = t + f64::from(j) * 5e-4;
                for stage in [t0, t0 + 2.5e-4, t0 + 5e-4] {
                    expected.push(disturbance.value(stage));
                }
            }
            let row: Vec<u64> = table[k * 7..(k + 1) * 7]
                .iter()
                .map(|v| v.to_bits())
                .collect();
            let expected: Vec<u64> = expected.iter().map(|v| v.to_bits()).collect();
            assert_eq!(row, expected, "period {k}");
        }
        // 2²¹ values at most: 150 000 periods of 7 are more, and stay in the loop.
        let long = ClosedLoop::new(
            TruePlant::exact(ipmc_plant::Plant::default()),
            reference,
            disturbance,
            grid(300.0),
        )
        .unwrap();
        assert!(long.signal_table().is_none());
        assert!(long.signal_table().is_none());
    }

    /// The robust scenario's first `n` samples, 8 s long, each on `path`.
    fn samples(n: usize, path: SimdPath) -> Vec<Evaluator> {
        let mut scenario =
            Scenario::from_toml_str(include_str!("../../scenarios/robust.toml"), "robust.toml")
                .unwrap();
        scenario.simulation.horizon = 8.0;
        scenario.controller = ControllerConfig::new(
            ControllerKind::IsmcRrcf,
            vec![42.02, 90.68, 0.89, 0.34, 0.0013],
        );
        let set = scenario.uncertainty_set.clone().unwrap();
        (0..n)
            .map(|i| set.apply(i, &scenario).evaluator().unwrap().with_simd(path))
            .collect()
    }

    const GAINS: [[f64; 5]; 3] = [
        [42.02, 90.68, 0.89, 0.34, 0.0013],
        [22.76, 48.87, 0.074, 0.1, 0.001],
        [7.44, 45.02, 0.60, 0.1, 0.001],
    ];

    /// Lane (g, s) runs gains g on sample s; group g. Returns the runs of the batch.
    fn batch(evaluators: &[Evaluator], limits: &[f64]) -> Option<Vec<Run>> {
        let mut controllers = Vec::new();
        let (mut plants, mut groups, mut cutoffs) = (Vec::new(), Vec::new(), Vec::new());
        for (g, gains) in GAINS.iter().enumerate() {
            for e in evaluators {
                controllers.push(e.controller(gains).unwrap());
                plants.push(*e.closed_loop().plant());
                groups.push(g);
                cutoffs.push(Some(Cutoff::new(Criterion::Ise, limits[g]).unwrap()));
            }
        }
        lockstep_plants(
            evaluators[0].closed_loop(),
            &plants,
            &groups,
            &mut controllers,
            &cutoffs,
        )
    }

    /// Each lane alone on the scalar lockstep, with its cutoff.
    fn alone(evaluators: &[Evaluator], limits: &[f64]) -> Vec<Run> {
        let mut runs = Vec::new();
        for (g, gains) in GAINS.iter().enumerate() {
            for e in evaluators {
                let e = e.clone().with_simd(SimdPath::Scalar);
                let mut c = [e.controller(gains).unwrap()];
                let cutoff = Some(Cutoff::new(Criterion::Ise, limits[g]).unwrap());
                runs.extend(e.evaluate_lockstep(&mut c, &[cutoff]));
            }
        }
        runs
    }

    #[test]
    fn lanes_on_their_own_plants_match_runs_alone_and_groups_end_together() {
        let n = 6;
        let scalar = samples(n, SimdPath::Scalar);
        // Limits: none reached, one that ends a lane of group 1 part-way, none.
        let full = alone(&scalar, &[f64::INFINITY; 3]);
        let ise = |j: usize| full[j].metrics.ise;
        let limits = [1.0, 0.5 * (n..2 * n).map(ise).fold(0.0, f64::max), 1.0];
        let expected = alone(&scalar, &limits);
        assert!(
            expected[n..2 * n]
                .iter()
                .any(|r| matches!(r.outcome, Outcome::Abandoned { .. })),
            "the limit ends a lane of group 1"
        );
        for path in [
            SimdPath::Portable,
            SimdPath::Force(InstructionSet::Avx512),
            SimdPath::Auto,
        ] {
            let runs = batch(&samples(n, path), &limits).unwrap();
            assert_eq!(runs.len(), 3 * n);
            // Groups 0 and 2: every lane as alone, bit for bit.
            for j in (0..n).chain(2 * n..3 * n) {
                assert_eq!(
                    format!("{:?}", runs[j]),
                    format!("{:?}", expected[j]),
                    "{path:?}, lane {j}"
                );
            }
            // Group 1 ends in the period its first lane is abandoned.
            let first = expected[n..2 * n]
                .iter()
                .filter_map(|r| match r.outcome {
                    Outcome::Abandoned { t, .. } => Some(t),
                    _ => None,
                })
                .fold(f64::INFINITY, f64::min);
            for j in n..2 * n {
                match runs[j].outcome {
                    Outcome::Abandoned { t, lower_bound } => {
                        assert_eq!(t, first, "{path:?}, lane {j}");
                        assert!(lower_bound <= full[j].metrics.ise, "{path:?}, lane {j}");
                        assert!(lower_bound > 0.0);
                    }
                    ref other => panic!("{path:?}, lane {j}: {other:?}"),
                }
            }
        }
        // The scalar path has no vector batch.
        assert!(batch(&scalar, &limits).is_none());
    }
}
