//! Robust tuning: a [`pso::Fitness`] that scores gains on the nominal scenario and over a fixed,
//! seeded [`UncertaintySet`], so the swarm can trade nominal accuracy for margin.
//!
//! cost = nominal criterion + weight · objective(sample costs), where a sample's cost is its
//! criterion (ISE by default) if it completed and [`DIVERGED_PENALTY`] + its partial criterion
//! if it diverged, and the objective is the worst case, a quantile or mean + k·std.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError, RwLock};

use pso::{Batch, Evaluation, Fitness, Generation, Observer, PsoResult, State};

use crate::checkpoint::{CheckpointHeader, Checkpoints};
use crate::tuning::{Failures, Work, swarm, with_upper_gains};
use crate::{
    ControllerConfig, Criterion, Cutoff, DIVERGED_PENALTY, Evaluator, Experiment, Outcome, Run,
    Scenario, ScenarioError, SimdPath, TuneResult, TuneSettings, UncertaintySet, quantile,
};

/// How the sample costs of a candidate are reduced to one robust term.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Objective {
    /// The largest sample cost.
    Worst,
    /// The q-quantile of the sample costs (linear interpolation, [`quantile`]); `q95` is 0.95.
    Quantile(f64),
    /// mean + k·std of the sample costs (population standard deviation).
    MeanStd(f64),
}

impl Objective {
    /// The 0.95-quantile.
    pub const Q95: Self = Self::Quantile(0.95);

    /// Checks the parameter: a quantile in [0, 1], k finite and >= 0.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidRobustSetting`].
    pub fn validate(self) -> Result<Self, ScenarioError> {
        match self {
            Self::Quantile(q) if !(0.0..=1.0).contains(&q) => Err(setting(
                "quantile",
                q,
                "a quantile must lie in [0, 1] (q95 is 0.95)",
            )),
            Self::MeanStd(k) if !(k.is_finite() && k >= 0.0) => Err(setting(
                "std_weight",
                k,
                "k in mean + k·std must be finite and >= 0",
            )),
            other => Ok(other),
        }
    }

    /// The robust term of `costs` (0 for none).
    #[must_use]
    pub fn of(self, costs: &[f64]) -> f64 {
        if costs.is_empty() {
            return 0.0;
        }
        match self {
            Self::Worst => costs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Self::Quantile(q) => {
                let mut sorted = costs.to_vec();
                sorted.sort_by(f64::total_cmp);
                quantile(&sorted, q).unwrap_or(f64::NAN)
            }
            Self::MeanStd(k) => {
                let n = costs.len() as f64;
                let mean = costs.iter().sum::<f64>() / n;
                let var = costs.iter().map(|c| (c - mean) * (c - mean)).sum::<f64>() / n;
                mean + k * var.sqrt()
            }
        }
    }

    /// Whether the term never decreases when one cost increases (worst case, quantiles and the
    /// plain mean), so partial costs give lower bounds and early abandon stays exact.
    #[must_use]
    pub fn monotone(self) -> bool {
        match self {
            Self::Worst | Self::Quantile(_) => true,
            Self::MeanStd(k) => k == 0.0,
        }
    }
}

fn setting(name: &'static str, value: f64, reason: &'static str) -> ScenarioError {
    ScenarioError::InvalidRobustSetting {
        name,
        value,
        reason,
    }
}

/// The order in which the samples of a candidate are simulated.
///
/// The order changes no cost and no tuned gain, only the work: a completed candidate's cost is
/// the objective over its sample costs in index order, whatever order they ran in, and a
/// candidate is abandoned only when a valid lower bound of that cost reaches its cutoff. A
/// good order reaches the cutoff sooner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SampleOrder {
    /// Index order, `0 … samples − 1`.
    Given,
    /// The samples that cost the most for the swarm's global best first: after each
    /// generation, [`RobustFitness::learn_order`] sorts the samples by the global best's
    /// sample costs, largest first (ties by index). The order is fixed during a generation and
    /// depends only on the global best, so it, and the work, do not depend on threads and are
    /// the same after a resume from a checkpoint. Index order until a best is known.
    WorstFirst,
}

/// The cost of one candidate, split into its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustCost {
    /// The criterion on the nominal scenario.
    pub nominal: f64,
    /// The objective over the sample costs.
    pub robust: f64,
    /// nominal + weight · robust.
    pub cost: f64,
    /// Each sample's cost, in index order.
    pub samples: Vec<f64>,
}

/// The robust tuning cost of a controller's gains: the nominal scenario and a fixed,
/// pre-built list of sample scenarios ([`UncertaintySet::apply`]).
///
/// A nominal run that diverges is an error ([`ScenarioError::Diverged`], ranked +∞ by the
/// swarm). A sample that diverges costs [`DIVERGED_PENALTY`] + its partial criterion. With a
/// monotone objective ([`Objective::monotone`]) the fitness is [`Fitness::monotone`]: the
/// nominal run, and under [`Objective::Worst`] every sample run, get a cutoff derived from the
/// particle's personal best, and the candidate is abandoned as soon as a lower bound of its
/// cost reaches it.
///
/// The nominal run comes first, then the samples in the current order ([`SampleOrder`]; index
/// order unless [`RobustFitness::with_sample_order`] says otherwise). Each sample's cost is kept
/// at its index and the objective is taken over the samples in index order, so a completed
/// candidate costs, to the bit, the same in any order and on any number of threads; only the
/// lower bounds of abandoned candidates depend on the order.
#[derive(Debug)]
pub struct RobustFitness<E: Experiment = Evaluator> {
    nominal: E,
    samples: Vec<E>,
    objective: Objective,
    weight: f64,
    criterion: Criterion,
    periods: AtomicU64,
    sample_order: SampleOrder,
    /// Whether the samples after the first [`ONE_AT_A_TIME`] (all of them under an objective
    /// that abandons nothing) can run side by side in one batch of the vector kernel: sample
    /// loops that differ only in their plant.
    rest_in_lanes: bool,
    /// The samples' run order, a permutation of `0 … samples − 1`; changed only by
    /// [`RobustFitness::learn_order`].
    order: RwLock<Vec<usize>>,
    learning: Mutex<Learning>,
    /// The failed evaluations (nominal runs that diverged, refused gains) per reason.
    failures: Failures,
}

/// What [`SampleOrder::WorstFirst`] learns from.
#[derive(Debug, Default)]
struct Learning {
    /// The bits of the position the current order was learned from.
    from: Option<Vec<u64>>,
    /// The sample costs of the candidates completed since the last
    /// [`RobustFitness::learn_order`], by the bits of their position.
    completed: HashMap<Vec<u64>, Vec<f64>>,
}

fn bits(position: &[f64]) -> Vec<u64> {
    position.iter().map(|x| x.to_bits()).collect()
}

impl RobustFitness {
    /// The fitness of `scenario`'s controller kind and options over `set` (samples
    /// `0 … set.samples() − 1`). The controller's gains must validate but are otherwise unused.
    ///
    /// # Errors
    /// The scenario's or a sample's validation error; [`ScenarioError::InvalidRobustSetting`]
    /// for a weight that is not finite and >= 0 or an invalid objective;
    /// [`ScenarioError::NotForPlant`] for a plant other than the IPMC.
    pub fn new(
        scenario: &Scenario,
        set: &UncertaintySet,
        objective: Objective,
        weight: f64,
        criterion: Criterion,
    ) -> Result<Self, ScenarioError> {
        if scenario.plant.kind() != crate::PlantKind::Ipmc {
            return Err(ScenarioError::NotForPlant {
                what: "robust tuning",
                plant: scenario.plant.kind().name(),
                hint: "tune it nominally (without --robust) and evaluate the gains over the \
                       set with `scenarios montecarlo`",
            });
        }
        let mut samples: Vec<Evaluator> = (0..set.samples())
            .map(|i| set.apply(i, scenario).evaluator())
            .collect::<Result<_, _>>()?;
        // One signal table for all of them (they differ in their plants only).
        if let Some((first, rest)) = samples.split_first_mut() {
            for sample in rest {
                sample.share_signals_with(first);
            }
        }
        Self::over(scenario.evaluator()?, samples, objective, weight, criterion)
    }

    /// The fitness with every batch run by `path` ([`crate::ClosedLoop::with_simd`]; the
    /// default is [`SimdPath::Auto`]). A batch's samples after the first two (all of them
    /// under an objective that is not monotone, which abandons nothing) run side by side on
    /// the vector kernel, a lane per candidate and sample, except on [`SimdPath::Scalar`],
    /// where they run one sample at a time for all candidates on the scalar lockstep. Costs and
    /// tuned gains are the same on every path.
    #[must_use]
    pub fn with_simd(mut self, path: SimdPath) -> Self {
        self.nominal = self.nominal.with_simd(path);
        self.samples = self
            .samples
            .into_iter()
            .map(|s| s.with_simd(path))
            .collect();
        self
    }
}

impl<E: Experiment> RobustFitness<E> {
    /// The robust fitness of any [`Experiment`]: `nominal` and its `samples` (a user's
    /// [`crate::Setup::family`], say), the same controller design on each.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidRobustSetting`] for a weight that is not finite and >= 0 or an
    /// invalid objective.
    pub fn over(
        nominal: E,
        samples: Vec<E>,
        objective: Objective,
        weight: f64,
        criterion: Criterion,
    ) -> Result<Self, ScenarioError> {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(setting(
                "weight",
                weight,
                "the robust weight must be finite and >= 0",
            ));
        }
        let order = (0..samples.len()).collect();
        let objective = objective.validate()?;
        let rest_in_lanes = samples.windows(2).all(|w| w[0].same_but_plant(&w[1]));
        Ok(Self {
            nominal,
            samples,
            objective,
            weight,
            criterion,
            periods: AtomicU64::new(0),
            sample_order: SampleOrder::Given,
            rest_in_lanes,
            order: RwLock::new(order),
            learning: Mutex::new(Learning::default()),
            failures: Failures::default(),
        })
    }

    /// The fitness with the samples run in `order` (the default of [`RobustFitness::new`] is
    /// [`SampleOrder::Given`]). Under [`SampleOrder::WorstFirst`] the fitness records the sample
    /// costs of its completed candidates, and whoever runs the swarm calls
    /// [`RobustFitness::learn_order`] between generations ([`tune_robust`] does).
    #[must_use]
    pub fn with_sample_order(mut self, order: SampleOrder) -> Self {
        self.sample_order = order;
        self
    }

    /// The order the samples run in now: sample indices, first run first.
    #[must_use]
    pub fn sample_order(&self) -> Vec<usize> {
        self.order
            .read()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Under [`SampleOrder::WorstFirst`], sets the order of the next evaluations from `best`,
    /// the swarm's global best position: its samples by decreasing cost (ties by index). The
    /// costs are those recorded when `best` completed since the last call; if there are none
    /// (a run resumed from a checkpoint) they are simulated here, without counting in
    /// [`RobustFitness::simulated_periods`]. Nothing changes if `best` is the position the
    /// order was learned from, or if its samples cannot be simulated (invalid gains). Under
    /// [`SampleOrder::Given`], does nothing.
    ///
    /// Call it between generations, with no evaluation running, so every candidate of a
    /// generation runs its samples in the same order: the order, and the work, then depend
    /// only on the swarm's history, never on threads. Costs and tuned gains never depend on
    /// the order.
    pub fn learn_order(&self, best: &[f64]) {
        if self.sample_order == SampleOrder::Given {
            return;
        }
        let key = bits(best);
        let mut learning = self.learning.lock().unwrap_or_else(PoisonError::into_inner);
        let completed = std::mem::take(&mut learning.completed);
        if learning.from.as_ref() == Some(&key) {
            return;
        }
        let costs = match completed.get(&key) {
            Some(costs) => costs.clone(),
            None => match self.unrecorded_sample_costs(best) {
                Ok(costs) => costs,
                Err(_) => return,
            },
        };
        let mut order: Vec<usize> = (0..self.samples.len()).collect();
        let cost = |i: usize| costs.get(i).copied().unwrap_or(f64::NEG_INFINITY);
        order.sort_by(|&a, &b| cost(b).total_cmp(&cost(a)).then(a.cmp(&b)));
        *self.order.write().unwrap_or_else(PoisonError::into_inner) = order;
        learning.from = Some(key);
    }

    /// Each sample's cost of `gains`, in index order, not counted in the simulated periods.
    fn unrecorded_sample_costs(&self, gains: &[f64]) -> Result<Vec<f64>, ScenarioError> {
        self.samples
            .iter()
            .map(|s| {
                Ok(self
                    .sample_evaluation(&self.uncounted_run(s, gains, None)?)
                    .value())
            })
            .collect()
    }

    /// Control periods simulated so far, over all evaluations.
    #[must_use]
    pub fn simulated_periods(&self) -> u64 {
        self.periods.load(Ordering::Relaxed)
    }

    /// Control periods of one full evaluation: (1 + samples) × N.
    #[must_use]
    pub fn periods_per_evaluation(&self) -> u64 {
        let runs = 1 + self.samples.len() as u64;
        runs.saturating_mul(self.nominal.periods() as u64)
    }

    /// The full cost of `gains`, with its parts.
    ///
    /// # Errors
    /// Invalid gains; [`ScenarioError::Diverged`] if the nominal run diverges.
    pub fn breakdown(&self, gains: &[f64]) -> Result<RobustCost, ScenarioError> {
        let nominal = self.nominal_cost(gains, None)?.value();
        let samples = self
            .samples
            .iter()
            .map(|s| self.sample_cost(s, gains, None).map(Evaluation::value))
            .collect::<Result<Vec<_>, _>>()?;
        let robust = self.objective.of(&samples);
        Ok(RobustCost {
            nominal,
            robust,
            cost: nominal + self.weight * robust,
            samples,
        })
    }

    /// The cutoff of a run under `limit` (none for +∞).
    fn cutoff(&self, limit: Option<f64>) -> Result<Option<Cutoff>, ScenarioError> {
        match limit {
            Some(l) if l.is_finite() => Ok(Some(Cutoff::new(self.criterion, l.max(0.0))?)),
            _ => Ok(None),
        }
    }

    fn run(&self, evaluator: &E, gains: &[f64], limit: Option<f64>) -> Result<Run, ScenarioError> {
        Ok(self.counted(self.uncounted_run(evaluator, gains, limit)?))
    }

    fn uncounted_run(
        &self,
        evaluator: &E,
        gains: &[f64],
        limit: Option<f64>,
    ) -> Result<Run, ScenarioError> {
        evaluator.run_one(gains, self.cutoff(limit)?)
    }

    /// `run`, its periods counted.
    fn counted(&self, run: Run) -> Run {
        self.periods
            .fetch_add(run.metrics.periods as u64, Ordering::Relaxed);
        run
    }

    fn nominal_cost(&self, gains: &[f64], limit: Option<f64>) -> Result<Evaluation, ScenarioError> {
        Self::nominal_evaluation(self.run(&self.nominal, gains, limit)?, self.criterion)
    }

    /// The nominal run's evaluation; divergence is an error.
    fn nominal_evaluation(run: Run, criterion: Criterion) -> Result<Evaluation, ScenarioError> {
        let value = run.metrics.get(criterion);
        match run.outcome {
            Outcome::Completed => Ok(Evaluation::Complete(value)),
            Outcome::Abandoned { lower_bound, .. } => Ok(Evaluation::Abandoned { lower_bound }),
            Outcome::Diverged { t, reason } => Err(ScenarioError::Diverged { t, reason }),
        }
    }

    fn sample_cost(
        &self,
        sample: &E,
        gains: &[f64],
        limit: Option<f64>,
    ) -> Result<Evaluation, ScenarioError> {
        Ok(self.sample_evaluation(&self.run(sample, gains, limit)?))
    }

    /// A sample run's evaluation; divergence costs [`DIVERGED_PENALTY`] + the partial criterion.
    fn sample_evaluation(&self, run: &Run) -> Evaluation {
        let value = run.metrics.get(self.criterion);
        match run.outcome {
            Outcome::Completed => Evaluation::Complete(value),
            Outcome::Abandoned { lower_bound, .. } => Evaluation::Abandoned { lower_bound },
            Outcome::Diverged { .. } => Evaluation::Complete(DIVERGED_PENALTY + value),
        }
    }

    /// After the nominal run: the candidate's state, or its final evaluation if the nominal
    /// run was abandoned.
    fn start(&self, nominal: Evaluation, cutoff: f64) -> Result<Candidate, Evaluation> {
        let bounded = cutoff.is_finite() && self.objective.monotone();
        let nominal = match nominal {
            Evaluation::Complete(v) => v,
            abandoned @ Evaluation::Abandoned { .. } => return Err(abandoned),
        };
        // Under the worst case, a sample whose partial cost exceeds this cannot beat the
        // cutoff: its lower bound alone gives nominal + weight·partial > cutoff.
        let sample_limit = (bounded && self.objective == Objective::Worst && self.weight > 0.0)
            .then(|| (cutoff - nominal) / self.weight);
        Ok(Candidate {
            nominal,
            cutoff,
            bounded,
            sample_limit,
            costs: vec![0.0; self.samples.len()],
            done: 0,
        })
    }

    /// Adds the evaluation of sample `index` to `candidate`; the final evaluation if the
    /// candidate is abandoned (or `None` to go on).
    fn step(
        &self,
        candidate: &mut Candidate,
        index: usize,
        sample: Evaluation,
    ) -> Option<Evaluation> {
        match sample {
            Evaluation::Complete(c) => {
                if let Some(cost) = candidate.costs.get_mut(index) {
                    *cost = c;
                }
                candidate.done += 1;
            }
            // Sample `index` costs at least `lower_bound` (under the worst case, the only
            // objective with sample limits, the robust term is at least that, in any order).
            Evaluation::Abandoned { lower_bound } => {
                return Some(Evaluation::Abandoned {
                    lower_bound: candidate.nominal + self.weight * lower_bound,
                });
            }
        }
        if candidate.bounded && candidate.done < self.samples.len() {
            // The samples not run yet hold 0 at their index, and cost at least 0: with a
            // monotone objective (and rounding, which is monotone too) this is a lower bound
            // of the final cost over the same indices, whatever the order they ran in.
            let lower_bound = candidate.nominal + self.weight * self.objective.of(&candidate.costs);
            if lower_bound >= candidate.cutoff {
                return Some(Evaluation::Abandoned { lower_bound });
            }
        }
        None
    }

    /// The cost of a candidate at `position` that ran every sample: the objective over the
    /// sample costs in index order (so in any run order, the same bits). Recorded for
    /// [`RobustFitness::learn_order`] under [`SampleOrder::WorstFirst`].
    fn finish(&self, candidate: Candidate, position: &[f64]) -> Evaluation {
        let cost = candidate.nominal + self.weight * self.objective.of(&candidate.costs);
        if self.sample_order == SampleOrder::WorstFirst {
            self.learning
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .completed
                .insert(bits(position), candidate.costs);
        }
        Evaluation::Complete(cost)
    }
}

/// A candidate being scored: its nominal cost, cutoffs and the sample costs so far.
#[derive(Debug)]
struct Candidate {
    nominal: f64,
    cutoff: f64,
    bounded: bool,
    sample_limit: Option<f64>,
    /// Each sample's cost at its index; 0 for the samples not run yet.
    costs: Vec<f64>,
    /// How many samples ran.
    done: usize,
}

impl<E: Experiment> Fitness for RobustFitness<E> {
    type Error = ScenarioError;

    fn cost(&self, position: &[f64]) -> Result<f64, ScenarioError> {
        self.cost_with_cutoff(position, f64::INFINITY)
            .map(Evaluation::value)
    }

    fn monotone(&self) -> bool {
        self.objective.monotone()
    }

    fn cost_with_cutoff(&self, position: &[f64], cutoff: f64) -> Result<Evaluation, ScenarioError> {
        self.race(position, cutoff)
            .map_err(|e| self.failures.count(e))
    }

    /// The batch in lockstep ([`crate::ClosedLoop::evaluate_lockstep`]): the nominal runs of
    /// all particles together, then, sample by sample in the current order, the runs of the
    /// particles still in the race. Each lane computes what it would alone, so the costs are
    /// bit-identical to [`RobustFitness::cost_with_cutoff`].
    fn cost_batch(&self, batch: Batch<'_>, results: &mut [Result<Evaluation, ScenarioError>]) {
        self.race_batch(batch, results);
        for result in results.iter() {
            if let Err(e) = result {
                self.failures.record(e);
            }
        }
    }
}

impl<E: Experiment> RobustFitness<E> {
    /// One candidate's race: the nominal run, then the samples in the current order until the
    /// candidate completes or a lower bound of its cost reaches `cutoff`.
    fn race(&self, position: &[f64], cutoff: f64) -> Result<Evaluation, ScenarioError> {
        let bounded = cutoff.is_finite() && self.objective.monotone();
        let nominal = self.nominal_cost(position, bounded.then_some(cutoff))?;
        let mut candidate = match self.start(nominal, cutoff) {
            Ok(candidate) => candidate,
            Err(done) => return Ok(done),
        };
        for index in self.sample_order() {
            let Some(sample) = self.samples.get(index) else {
                continue;
            };
            let evaluation = self.sample_cost(sample, position, candidate.sample_limit)?;
            if let Some(done) = self.step(&mut candidate, index, evaluation) {
                return Ok(done);
            }
        }
        Ok(self.finish(candidate, position))
    }

    /// [`Fitness::cost_batch`] before its failures are counted.
    fn race_batch(&self, batch: Batch<'_>, results: &mut [Result<Evaluation, ScenarioError>]) {
        let positions: Vec<&[f64]> = batch.positions().collect();
        let cutoffs: Vec<f64> = batch.cutoffs().collect();
        // The nominal runs: every particle.
        let nominal: Vec<(usize, Option<f64>)> = cutoffs
            .iter()
            .enumerate()
            .map(|(slot, &cutoff)| {
                let bounded = cutoff.is_finite() && self.objective.monotone();
                (slot, bounded.then_some(cutoff))
            })
            .collect();
        let mut alive: Vec<(usize, Candidate)> = Vec::with_capacity(positions.len());
        for (slot, run) in self.lockstep(&self.nominal, &positions, &nominal, results) {
            let started = Self::nominal_evaluation(run, self.criterion).map(|nominal| {
                self.start(nominal, cutoffs.get(slot).copied().unwrap_or(f64::INFINITY))
            });
            match started {
                Ok(Ok(candidate)) => alive.push((slot, candidate)),
                Ok(Err(done)) => set(results, slot, Ok(done)),
                Err(e) => set(results, slot, Err(e)),
            }
        }
        let order = self.sample_order();
        let mut lanes_next = self.rest_in_lanes;
        for (run, &index) in order.iter().enumerate() {
            if alive.is_empty() {
                return;
            }
            if (run >= ONE_AT_A_TIME || !self.objective.monotone()) && lanes_next {
                match self.rest_in_lanes(order.get(run..).unwrap_or_default(), &positions, alive) {
                    Ok(done) => {
                        for (slot, result) in done {
                            set(results, slot, result);
                        }
                        return;
                    }
                    // No vector form: on, sample by sample.
                    Err(back) => {
                        alive = back;
                        lanes_next = false;
                    }
                }
            }
            let Some(sample) = self.samples.get(index) else {
                continue;
            };
            let lanes: Vec<(usize, Option<f64>)> = alive
                .iter()
                .map(|(slot, c)| (*slot, c.sample_limit))
                .collect();
            let runs = self.lockstep(sample, &positions, &lanes, results);
            let mut candidates = std::mem::take(&mut alive).into_iter();
            for (slot, run) in runs {
                // Runs come back in lane order; lanes that failed to build are skipped.
                let Some((_, mut candidate)) = candidates.by_ref().find(|(s, _)| *s == slot) else {
                    continue;
                };
                match self.step(&mut candidate, index, self.sample_evaluation(&run)) {
                    Some(done) => set(results, slot, Ok(done)),
                    None => alive.push((slot, candidate)),
                }
            }
        }
        for (slot, candidate) in alive {
            let position = positions.get(slot).copied().unwrap_or_default();
            set(results, slot, Ok(self.finish(candidate, position)));
        }
    }
}

impl<E: Experiment> RobustFitness<E> {
    /// The samples `rest` of every candidate in `alive` as one batch on the vector kernel, a
    /// lane per candidate and sample, each candidate's lanes one group: a sample over its
    /// cutoff ends its candidate's other samples in the same period, as the race would not
    /// have run them. Each candidate's evaluation: if every lane completed, the race's steps
    /// over the samples in `rest`'s order (so the same evaluation, to the bit, as one sample
    /// at a time); otherwise abandoned, with the lower bound nominal + weight · the largest
    /// of its sample costs and partial costs (the worst case, the only objective that gives a
    /// lane a cutoff). `Err(alive)` if the batch has no vector form.
    #[allow(
        clippy::type_complexity,
        reason = "the candidates go back unchanged when the lanes do not run"
    )]
    fn rest_in_lanes(
        &self,
        rest: &[usize],
        positions: &[&[f64]],
        alive: Vec<(usize, Candidate)>,
    ) -> Result<Vec<(usize, Result<Evaluation, ScenarioError>)>, Vec<(usize, Candidate)>> {
        let mut done = Vec::new();
        let mut controllers = Vec::new();
        let mut experiments = Vec::new();
        let mut groups = Vec::new();
        let mut cutoffs = Vec::new();
        let mut racing = Vec::new();
        for (group, (slot, candidate)) in alive.iter().enumerate() {
            let position = positions.get(*slot).copied().unwrap_or_default();
            let built = self.cutoff(candidate.sample_limit).and_then(|cutoff| {
                rest.iter()
                    .filter_map(|&index| self.samples.get(index))
                    .map(|sample| Ok((sample.controller(position)?, sample, cutoff)))
                    .collect::<Result<Vec<_>, ScenarioError>>()
            });
            match built {
                Ok(lanes) => {
                    for (controller, sample, cutoff) in lanes {
                        controllers.push(controller);
                        experiments.push(sample);
                        groups.push(group);
                        cutoffs.push(cutoff);
                    }
                    racing.push(group);
                }
                Err(e) => done.push((*slot, Err(e))),
            }
        }
        if experiments.is_empty() {
            return Err(alive);
        }
        let Some(runs) = E::lockstep_across(&experiments, &groups, &mut controllers, &cutoffs)
        else {
            return Err(alive);
        };
        let mut runs = runs.into_iter().map(|run| self.counted(run));
        let mut alive: Vec<Option<(usize, Candidate)>> = alive.into_iter().map(Some).collect();
        for group in racing {
            let Some((slot, mut candidate)) = alive.get_mut(group).and_then(Option::take) else {
                continue;
            };
            let evaluations: Vec<(usize, Evaluation)> = rest
                .iter()
                .filter(|&&index| index < self.samples.len())
                .zip(runs.by_ref())
                .map(|(&index, run)| (index, self.sample_evaluation(&run)))
                .collect();
            let evaluation = if evaluations
                .iter()
                .any(|(_, e)| matches!(e, Evaluation::Abandoned { .. }))
            {
                let worst = evaluations
                    .iter()
                    .map(|(_, e)| e.value())
                    .chain(candidate.costs.iter().copied())
                    .fold(f64::NEG_INFINITY, f64::max);
                Evaluation::Abandoned {
                    lower_bound: candidate.nominal + self.weight * worst,
                }
            } else {
                let mut stepped = None;
                for (index, evaluation) in evaluations {
                    stepped = self.step(&mut candidate, index, evaluation);
                    if stepped.is_some() {
                        break;
                    }
                }
                let position = positions.get(slot).copied().unwrap_or_default();
                stepped.unwrap_or_else(|| self.finish(candidate, position))
            };
            done.push((slot, Ok(evaluation)));
        }
        Ok(done)
    }

    /// The runs of `lanes` (slot, limit) on `evaluator` in lockstep, as (slot, run), counted.
    /// A lane whose controller or cutoff fails to build gets its error in `results` and no run.
    fn lockstep(
        &self,
        evaluator: &E,
        positions: &[&[f64]],
        lanes: &[(usize, Option<f64>)],
        results: &mut [Result<Evaluation, ScenarioError>],
    ) -> Vec<(usize, Run)> {
        let mut controllers = Vec::with_capacity(lanes.len());
        let mut cutoffs = Vec::with_capacity(lanes.len());
        let mut slots = Vec::with_capacity(lanes.len());
        for &(slot, limit) in lanes {
            let built = self.cutoff(limit).and_then(|cutoff| {
                let position = positions.get(slot).copied().unwrap_or_default();
                Ok((evaluator.controller(position)?, cutoff))
            });
            match built {
                Ok((controller, cutoff)) => {
                    controllers.push(controller);
                    cutoffs.push(cutoff);
                    slots.push(slot);
                }
                Err(e) => set(results, slot, Err(e)),
            }
        }
        let runs = evaluator.lockstep(&mut controllers, &cutoffs);
        slots
            .into_iter()
            .zip(runs)
            .map(|(slot, run)| (slot, self.counted(run)))
            .collect()
    }
}

/// How many samples, in the current order, a batch runs one at a time (for all its candidates
/// still in the race) before it runs the rest side by side. The first samples abandon most
/// candidates, which side by side would run every sample until then; on the paper budget over
/// 16 samples, 2 measured faster than 1 and 3 (`docs/PERFORMANCE.md`, "Robust tuning"). Under
/// an objective that is not monotone nothing is abandoned, and every sample runs side by side.
const ONE_AT_A_TIME: usize = 2;

fn set(
    results: &mut [Result<Evaluation, ScenarioError>],
    slot: usize,
    value: Result<Evaluation, ScenarioError>,
) {
    if let Some(result) = results.get_mut(slot) {
        *result = value;
    }
}

/// The robust part of a tuning: the set, the objective and the weight of the robust term.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustSettings {
    /// The fixed, seeded set the candidates are scored over.
    pub set: UncertaintySet,
    /// How the sample costs are reduced.
    pub objective: Objective,
    /// The weight of the robust term against the nominal criterion.
    pub weight: f64,
}

/// What [`tune_robust`] found: the swarm's result and the best gains' cost split into parts.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustTuneResult {
    /// The swarm's result; `fitness` is the robust cost.
    pub tuning: TuneResult,
    /// The best gains' nominal criterion, robust term and sample costs; `None` if no
    /// candidate's nominal run completed (the swarm's best fitness is then +∞).
    pub cost: Option<RobustCost>,
}

/// Tunes `controller`'s gains on `scenario` by the same swarm as [`crate::tune`] (same search
/// box, settings, reproducibility), with the [`RobustFitness`] of `robust` as the cost, its
/// samples run worst first ([`SampleOrder::WorstFirst`]).
///
/// # Errors
/// As [`crate::tune`] and [`RobustFitness::new`].
pub fn tune_robust<O: Observer + ?Sized>(
    scenario: &Scenario,
    controller: &ControllerConfig,
    robust: &RobustSettings,
    settings: &TuneSettings,
    observer: &mut O,
) -> Result<RobustTuneResult, ScenarioError> {
    tune_robust_with_order(
        scenario,
        controller,
        robust,
        settings,
        SampleOrder::WorstFirst,
        SimdPath::Auto,
        observer,
    )
}

/// [`tune_robust`] with the samples run in `order` and the batches by `simd`
/// ([`RobustFitness::with_simd`]). The gains, the fitness, the robust cost
/// and the failed evaluations are bit for bit the same in every order; the simulated periods,
/// the wall time and the abandoned evaluations (a candidate may complete in one order and be
/// abandoned in another, both at a cost at least its cutoff) are not.
///
/// # Errors
/// As [`tune_robust`].
pub fn tune_robust_with_order<O: Observer + ?Sized>(
    scenario: &Scenario,
    controller: &ControllerConfig,
    robust: &RobustSettings,
    settings: &TuneSettings,
    order: SampleOrder,
    simd: SimdPath,
    observer: &mut O,
) -> Result<RobustTuneResult, ScenarioError> {
    tune_robust_inner(
        scenario,
        controller,
        robust,
        settings,
        (order, simd),
        observer,
        None,
    )
}

/// [`tune_robust`] with checkpoints, as [`crate::tune_with_checkpoints`]: the header of each
/// checkpoint also fingerprints `robust` (set, objective, weight). A resumed run learns its
/// sample order from the checkpoint's global best, so it simulates what the uninterrupted run
/// does.
///
/// # Errors
/// As [`tune_robust`] and [`crate::tune_with_checkpoints`].
pub fn tune_robust_with_checkpoints<O: Observer + ?Sized>(
    scenario: &Scenario,
    controller: &ControllerConfig,
    robust: &RobustSettings,
    settings: &TuneSettings,
    observer: &mut O,
    checkpoints: Checkpoints<'_>,
) -> Result<RobustTuneResult, ScenarioError> {
    let header = CheckpointHeader::new(scenario, controller, settings, Some(robust));
    tune_robust_inner(
        scenario,
        controller,
        robust,
        settings,
        (SampleOrder::WorstFirst, SimdPath::Auto),
        observer,
        Some((checkpoints, header)),
    )
}

fn tune_robust_inner<O: Observer + ?Sized>(
    scenario: &Scenario,
    controller: &ControllerConfig,
    robust: &RobustSettings,
    settings: &TuneSettings,
    (order, simd): (SampleOrder, SimdPath),
    observer: &mut O,
    checkpoints: Option<(Checkpoints<'_>, CheckpointHeader)>,
) -> Result<RobustTuneResult, ScenarioError> {
    if let Some(&(metric, limit)) = scenario.constraints.bounds().first() {
        return Err(ScenarioError::InvalidConstraint {
            spec: format!("{metric}<={limit}"),
            reason: "a robust tuning takes no constraints; remove them or tune nominally".into(),
        });
    }
    let scenario = with_upper_gains(scenario, controller);
    let fitness = RobustFitness::new(
        &scenario,
        &robust.set,
        robust.objective,
        robust.weight,
        settings.criterion,
    )?
    .with_sample_order(order)
    .with_simd(simd);
    // A resumed run starts from the order the uninterrupted run had after the checkpoint.
    if let Some(state) = checkpoints
        .as_ref()
        .and_then(|(checkpoints, header)| checkpoints.resume_state(header))
        && state.best_fitness().is_finite()
    {
        fitness.learn_order(state.best_position());
    }
    robust_swarm(
        Some(controller.kind),
        &fitness,
        settings,
        observer,
        checkpoints,
    )
}

/// Tunes the gains of any [`Experiment`] robustly: the swarm of [`crate::tune_experiment`] on
/// the [`RobustFitness::over`] `nominal` and `samples` (a user-defined uncertainty set, such
/// as [`crate::Setup::family`]), the samples run worst first. The result is bit-identical on
/// any number of threads.
///
/// # Errors
/// As [`RobustFitness::over`] and [`crate::tune_experiment`].
pub fn tune_robust_experiment<E: Experiment, O: Observer + ?Sized>(
    nominal: E,
    samples: Vec<E>,
    robust: (Objective, f64),
    settings: &TuneSettings,
    observer: &mut O,
) -> Result<RobustTuneResult, ScenarioError> {
    let (objective, weight) = robust;
    let fitness = RobustFitness::over(nominal, samples, objective, weight, settings.criterion)?
        .with_sample_order(SampleOrder::WorstFirst);
    robust_swarm(None, &fitness, settings, observer, None)
}

/// The swarm of a robust tuning, learning the sample order between generations, and the best
/// gains' cost split into parts.
fn robust_swarm<E: Experiment, O: Observer + ?Sized>(
    kind: Option<crate::ControllerKind>,
    fitness: &RobustFitness<E>,
    settings: &TuneSettings,
    observer: &mut O,
    checkpoints: Option<(Checkpoints<'_>, CheckpointHeader)>,
) -> Result<RobustTuneResult, ScenarioError> {
    let simulated = || fitness.simulated_periods();
    let tuning = swarm(
        kind,
        fitness,
        settings,
        &mut Learner {
            fitness,
            inner: observer,
        },
        Work {
            bounds: fitness.nominal.gains(),
            periods_per_evaluation: fitness.periods_per_evaluation(),
            simulated_periods: &simulated,
            failures: Some(&fitness.failures),
        },
        checkpoints,
    )?;
    let cost = if tuning.fitness.is_finite() {
        Some(fitness.breakdown(&tuning.gains)?)
    } else {
        None
    };
    Ok(RobustTuneResult { tuning, cost })
}

/// Forwards to `inner`, and after each generation lets the fitness learn its sample order
/// from the global best (once a candidate has completed).
struct Learner<'a, E: Experiment, O: ?Sized> {
    fitness: &'a RobustFitness<E>,
    inner: &'a mut O,
}

impl<E: Experiment, O: Observer + ?Sized> Observer for Learner<'_, E, O> {
    fn observe_init(&mut self, config: &pso::Config) {
        self.inner.observe_init(config);
    }
    fn observe_generation(&mut self, generation: &Generation<'_>) {
        if generation.best_fitness.is_finite() {
            self.fitness.learn_order(generation.best_position);
        }
        self.inner.observe_generation(generation);
    }
    fn observe_state(&mut self, state: &State) {
        self.inner.observe_state(state);
    }
    fn observe_final(&mut self, result: &PsoResult) {
        self.inner.observe_final(result);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Spread, run_swarm};

    #[test]
    fn objectives_by_hand() {
        let c = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(Objective::Worst.of(&c), 4.0);
        // Sorted 1, 2, 3, 4: h = 3·0.5 = 1.5 → 2.5.
        assert_eq!(Objective::Quantile(0.5).of(&c), 2.5);
        // mean 2.5, population variance 1.25.
        assert_eq!(Objective::MeanStd(2.0).of(&c), 2.5 + 2.0 * 1.25f64.sqrt());
        assert_eq!(Objective::Worst.of(&[]), 0.0);
        assert!(Objective::Quantile(1.5).validate().is_err());
        assert!(Objective::MeanStd(-1.0).validate().is_err());
        assert!(Objective::MeanStd(0.0).monotone() && !Objective::MeanStd(1.0).monotone());
    }

    fn fitness(objective: Objective) -> RobustFitness {
        let mut scenario = Scenario::paper();
        scenario.simulation.horizon = 1.0;
        let set = UncertaintySet::new(3, 5)
            .unwrap()
            .with_output(Spread::uniform(-0.05, 0.05).unwrap());
        RobustFitness::new(&scenario, &set, objective, 1.0, Criterion::Ise).unwrap()
    }

    #[test]
    fn early_abandon_is_a_lower_bound_and_full_cost_matches_breakdown() {
        let paper = [42.02, 90.68, 0.89, 0.34, 0.0013];
        for objective in [Objective::Worst, Objective::Q95, Objective::MeanStd(1.0)] {
            let f = fitness(objective);
            let parts = f.breakdown(&paper).unwrap();
            assert_eq!(parts.samples.len(), 3);
            assert_eq!(f.cost(&paper).unwrap(), parts.cost);
            assert_eq!(parts.cost, parts.nominal + parts.robust);
            let half = parts.cost / 2.0;
            // A monotone objective may stop early with a valid lower bound (the worst case
            // does here); otherwise the evaluation is the full cost.
            match f.cost_with_cutoff(&paper, half).unwrap() {
                Evaluation::Abandoned { lower_bound } if objective.monotone() => {
                    assert!(lower_bound >= half && lower_bound <= parts.cost);
                }
                Evaluation::Complete(c) if objective != Objective::Worst => {
                    assert_eq!(c, parts.cost);
                }
                other => panic!("{objective:?}: {other:?}"),
            }
        }
        let bad = UncertaintySet::new(1, 0).unwrap();
        assert!(matches!(
            RobustFitness::new(
                &Scenario::paper(),
                &bad,
                Objective::Worst,
                -1.0,
                Criterion::Ise
            ),
            Err(ScenarioError::InvalidRobustSetting { .. })
        ));
    }

    /// The default, particle-by-particle [`Fitness::cost_batch`] of a [`RobustFitness`].
    struct PerParticle<'a>(&'a RobustFitness);

    impl Fitness for PerParticle<'_> {
        type Error = ScenarioError;
        fn cost(&self, position: &[f64]) -> Result<f64, ScenarioError> {
            self.0.cost(position)
        }
        fn monotone(&self) -> bool {
            self.0.monotone()
        }
        fn cost_with_cutoff(&self, p: &[f64], cutoff: f64) -> Result<Evaluation, ScenarioError> {
            self.0.cost_with_cutoff(p, cutoff)
        }
    }

    #[test]
    fn lockstep_batch_is_bit_identical_to_particle_by_particle() {
        let paper = [42.02, 90.68, 0.89, 0.34, 0.0013];
        let soft = [10.0, 20.0, 0.5, 2.0, 0.005];
        let objectives = [Objective::Worst, Objective::Q95, Objective::MeanStd(1.0)];
        // Each objective in index order, then with the samples run last first.
        for (objective, reversed) in objectives.iter().flat_map(|&o| [(o, false), (o, true)]) {
            let f = fitness(objective);
            if reversed {
                *f.order.write().unwrap() = vec![2, 1, 0];
            }
            let full = f.breakdown(&paper).unwrap();
            // Unbounded, abandoned on the nominal run, between samples, inside a sample, a
            // sample limit of 0, and an invalid candidate (a negative gain).
            let candidates: [(&[f64], f64); 7] = [
                (&paper, f64::INFINITY),
                (&paper, full.nominal / 2.0),
                (&paper, full.cost / 2.0),
                (&paper, full.nominal + 0.9 * full.robust),
                (&soft, f64::INFINITY),
                (&soft, 1e-12),
                (&[-1.0, 2.0, 0.5, 2.0, 0.005], f64::INFINITY),
            ];
            let positions: Vec<f64> = candidates.iter().flat_map(|(p, _)| p.to_vec()).collect();
            let cutoffs: Vec<f64> = candidates.iter().map(|(_, c)| *c).collect();
            let batch = Batch::new(&positions, 5, Some(&cutoffs));
            let mut results: Vec<Result<Evaluation, ScenarioError>> = (0..candidates.len())
                .map(|_| Ok(Evaluation::Complete(f64::NAN)))
                .collect();
            let before = f.simulated_periods();
            f.cost_batch(batch, &mut results);
            let batch_periods = f.simulated_periods() - before;
            let before = f.simulated_periods();
            for ((position, cutoff), batched) in candidates.iter().zip(&results) {
                let alone = f.cost_with_cutoff(position, *cutoff);
                match (batched, &alone) {
                    (Ok(b), Ok(a)) => {
                        assert_eq!(b, a, "{objective:?} {reversed} {position:?} {cutoff}");
                    }
                    (Err(b), Err(a)) => assert_eq!(b.to_string(), a.to_string()),
                    other => panic!("{objective:?}: {other:?}"),
                }
            }
            // The batch runs the samples after the first two (all of them, under an objective
            // that abandons nothing) side by side, under every objective: the same results,
            // not the same work.
            assert!(f.rest_in_lanes, "{objective:?}");
            assert!(batch_periods > 0 && f.simulated_periods() > before);
            assert!(results.iter().any(Result::is_err));
            if objective.monotone() {
                assert!(
                    results
                        .iter()
                        .any(|r| matches!(r, Ok(Evaluation::Abandoned { .. })))
                );
            }
        }
    }

    #[test]
    fn completed_costs_do_not_depend_on_the_order_and_the_order_is_learned() {
        let paper = [42.02, 90.68, 0.89, 0.34, 0.0013];
        for objective in [Objective::Worst, Objective::Q95, Objective::MeanStd(0.0)] {
            let given = fitness(objective);
            let full = given.breakdown(&paper).unwrap();
            let learning = fitness(objective).with_sample_order(SampleOrder::WorstFirst);
            assert_eq!(learning.sample_order(), [0, 1, 2]);
            // Unrecorded: learned from simulated costs, which are not counted.
            learning.learn_order(&paper);
            assert_eq!(learning.simulated_periods(), 0);
            let mut expected = vec![0, 1, 2];
            expected.sort_by(|&a, &b| full.samples[b].total_cmp(&full.samples[a]));
            assert_eq!(learning.sample_order(), expected);
            assert_ne!(expected, [0, 1, 2], "the worst sample is not sample 0 here");
            // A completed candidate costs the same bits in either order.
            for cutoff in [f64::INFINITY, full.cost * 1.5] {
                assert_eq!(
                    learning.cost_with_cutoff(&paper, cutoff).unwrap(),
                    Evaluation::Complete(full.cost)
                );
            }
            // Below the cost: abandoned with a valid lower bound, or completed at the cost.
            let cutoff = full.nominal + 0.5 * full.robust;
            for f in [&given, &learning] {
                match f.cost_with_cutoff(&paper, cutoff).unwrap() {
                    Evaluation::Abandoned { lower_bound } => {
                        assert!(lower_bound >= cutoff && lower_bound <= full.cost);
                    }
                    Evaluation::Complete(c) => assert_eq!(c, full.cost, "{objective:?}"),
                }
            }
            // The worst sample first: under the worst case its sample limit stops it.
            if objective == Objective::Worst {
                assert!(matches!(
                    learning.cost_with_cutoff(&paper, cutoff).unwrap(),
                    Evaluation::Abandoned { .. }
                ));
            }
        }
        // Given never learns.
        let given = fitness(Objective::Worst);
        given.learn_order(&paper);
        assert_eq!(given.sample_order(), [0, 1, 2]);
    }

    /// The paper's loop, 0.5 s long.
    fn half_second() -> Scenario {
        let mut s = Scenario::paper();
        s.simulation.horizon = 0.5;
        s
    }

    /// 6 particles × 4 generations in batches of 3.
    fn small_swarm() -> TuneSettings {
        TuneSettings {
            particles: 6,
            generations: 4,
            batch_size: 3,
            ..TuneSettings::default()
        }
    }

    #[test]
    fn the_samples_share_one_signal_table() {
        let controller = ControllerConfig::paper();
        let scenario = with_upper_gains(&half_second(), &controller);
        let set = UncertaintySet::new(6, 5)
            .unwrap()
            .with_output(Spread::uniform(-0.05, 0.05).unwrap());
        let settings = small_swarm();
        let f = RobustFitness::new(&scenario, &set, Objective::Worst, 1.0, settings.criterion)
            .unwrap()
            .with_sample_order(SampleOrder::WorstFirst);
        run_swarm(controller.kind, &f, &settings, &mut (), 0, || 0).unwrap();
        let first = f.samples[0].closed_loop();
        for (i, sample) in f.samples.iter().enumerate() {
            assert!(
                sample.closed_loop().shares_built_signals_with(first),
                "sample {i}"
            );
        }
    }

    #[test]
    fn robust_tuning_is_the_same_with_lockstep_batches() {
        let scenario = half_second();
        let robust = RobustSettings {
            set: UncertaintySet::new(3, 5)
                .unwrap()
                .with_output(Spread::uniform(-0.05, 0.05).unwrap()),
            objective: Objective::Worst,
            weight: 1.0,
        };
        let settings = small_swarm();
        let controller = ControllerConfig::paper();
        let upper = with_upper_gains(&scenario, &controller);
        for order in [SampleOrder::Given, SampleOrder::WorstFirst] {
            let batched = tune_robust_with_order(
                &scenario,
                &controller,
                &robust,
                &settings,
                order,
                SimdPath::Auto,
                &mut (),
            )
            .unwrap();
            let f = RobustFitness::new(
                &upper,
                &robust.set,
                robust.objective,
                robust.weight,
                settings.criterion,
            )
            .unwrap()
            .with_sample_order(order);
            let mut learner = Learner {
                fitness: &f,
                inner: &mut (),
            };
            let alone = run_swarm(
                controller.kind,
                &PerParticle(&f),
                &settings,
                &mut learner,
                f.periods_per_evaluation(),
                || f.simulated_periods(),
            )
            .unwrap();
            assert!(batched.tuning.abandoned > 0);
            assert_eq!(batched.tuning.gains, alone.gains);
            assert_eq!(batched.tuning.fitness, alone.fitness);
            assert_eq!(batched.tuning.abandoned, alone.abandoned);
            assert_eq!(batched.tuning.failed, alone.failed);
            // The work differs: under the worst case the batches run the samples after the
            // first side by side.
            assert!(f.rest_in_lanes);
        }
    }
}
