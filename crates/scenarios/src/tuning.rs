//! PSO tuning of a controller's gains on a scenario (the paper's Section 4, SPEC §5): the
//! search boxes, the closed-loop cost as a [`pso::Fitness`], and [`tune`].

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use pso::{Batch, Evaluation, Fitness, Observer, Pso, StopReason};

use crate::checkpoint::{CheckpointHeader, Checkpoints, TuneCheckpoint};
use ipmc_plant::Parameters;

use crate::{
    ControllerConfig, ControllerKind, Criterion, Cutoff, Evaluator, Experiment, Outcome,
    PlantModel, PlantVisitor, Run, Scenario, ScenarioError,
};

/// One dimension of a search box: a gain's name and its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainBound {
    /// The gain's name (`reaching_gain`, `proportional_gain`, …).
    pub name: &'static str,
    /// The lowest value searched.
    pub lower: f64,
    /// The highest value searched.
    pub upper: f64,
}

impl GainBound {
    /// A gain's name and range.
    #[must_use]
    pub const fn new(name: &'static str, lower: f64, upper: f64) -> Self {
        Self { name, lower, upper }
    }
}

/// The tuning cost: a closed-loop run of an [`Experiment`]'s controller with the candidate
/// gains, scored by one [`Criterion`] (ISE by default, SPEC §5).
///
/// Every criterion is a sum of non-negative terms, so the fitness is
/// [`Fitness::monotone`]: [`Fitness::cost_with_cutoff`] hands the particle's personal best to
/// the simulator as a [`Cutoff`] and an [`Outcome::Abandoned`] run becomes
/// [`Evaluation::Abandoned`]. A diverged run is an error
/// ([`ScenarioError::Diverged`]), which the swarm ranks as +∞ and counts; the fitness also
/// counts its failures per reason ([`TuningFitness::failures`]).
///
/// The fitness counts the control periods it simulates ([`TuningFitness::simulated_periods`]),
/// so the work saved by early abandon can be measured.
///
/// `E` is a scenario's [`Evaluator`] (the IPMC by default), whose batches run in lockstep on
/// the plant's controller enum, monomorphized on the concrete controller
/// ([`PlantModel::lockstep`]), or a user's [`crate::Setup`].
#[derive(Debug)]
pub struct TuningFitness<E: Experiment = Evaluator<Parameters>> {
    evaluator: E,
    criterion: Criterion,
    periods: AtomicU64,
    failures: Failures,
}

impl<E: Experiment> TuningFitness<E> {
    /// The fitness of `evaluator`'s experiment under `criterion`.
    #[must_use]
    pub fn new(evaluator: E, criterion: Criterion) -> Self {
        Self {
            evaluator,
            criterion,
            periods: AtomicU64::new(0),
            failures: Failures::default(),
        }
    }

    /// The criterion minimized.
    #[must_use]
    pub fn criterion(&self) -> Criterion {
        self.criterion
    }

    /// The experiment.
    #[must_use]
    pub fn evaluator(&self) -> &E {
        &self.evaluator
    }

    /// Control periods simulated so far, over all evaluations.
    #[must_use]
    pub fn simulated_periods(&self) -> u64 {
        self.periods.load(Ordering::Relaxed)
    }

    /// The failed evaluations so far, counted per reason ([`Failures`]).
    #[must_use]
    pub fn failures(&self) -> &Failures {
        &self.failures
    }

    /// One evaluation with an optional cutoff limit (+∞ means none).
    fn evaluate(&self, gains: &[f64], limit: f64) -> Result<Evaluation, ScenarioError> {
        let run = self
            .cutoff(limit)
            .and_then(|cutoff| self.evaluator.run_one(gains, cutoff));
        match run {
            Ok(run) => self.score(run),
            Err(e) => Err(self.failures.count(e)),
        }
    }

    /// The cutoff of `limit` (none for +∞).
    fn cutoff(&self, limit: f64) -> Result<Option<Cutoff>, ScenarioError> {
        if limit.is_finite() {
            Ok(Some(Cutoff::new(self.criterion, limit)?))
        } else {
            Ok(None)
        }
    }

    /// A run's evaluation, counting its periods (and its failure).
    fn score(&self, run: Run) -> Result<Evaluation, ScenarioError> {
        self.periods
            .fetch_add(run.metrics.periods as u64, Ordering::Relaxed);
        match run.outcome {
            Outcome::Completed => Ok(Evaluation::Complete(run.metrics.get(self.criterion))),
            Outcome::Abandoned { lower_bound, .. } => Ok(Evaluation::Abandoned { lower_bound }),
            Outcome::Diverged { t, reason } => {
                Err(self.failures.count(ScenarioError::Diverged { t, reason }))
            }
        }
    }
}

impl<E: Experiment> Fitness for TuningFitness<E> {
    type Error = ScenarioError;

    fn cost(&self, position: &[f64]) -> Result<f64, ScenarioError> {
        self.evaluate(position, f64::INFINITY)
            .map(Evaluation::value)
    }

    fn monotone(&self) -> bool {
        true
    }

    fn cost_with_cutoff(&self, position: &[f64], cutoff: f64) -> Result<Evaluation, ScenarioError> {
        self.evaluate(position, cutoff)
    }

    /// The whole batch in lockstep ([`Experiment::lockstep`]): the same costs as
    /// [`TuningFitness::cost_with_cutoff`], to the bit, with the simulations' dependency
    /// chains overlapped.
    fn cost_batch(&self, batch: Batch<'_>, results: &mut [Result<Evaluation, ScenarioError>]) {
        self.lockstep(batch, results, &mut []);
    }

    /// One per bound of the experiment's [`crate::Constraints`].
    fn constraint_count(&self) -> usize {
        self.evaluator.constraints().bounds().len()
    }

    /// g_j = metric_j − bound_j of a full run of `position`.
    fn constraints(&self, position: &[f64], values: &mut [f64]) -> Result<(), ScenarioError> {
        let run = self.evaluator.run_one(position, None)?;
        self.write_constraints(&run, values);
        Ok(())
    }

    /// The costs and the constraint values from the same lockstep runs. A run abandoned at its
    /// cutoff gives the constraint values of the periods it simulated (it ranks below the
    /// feasible personal best that set the cutoff, whatever they are).
    fn cost_batch_with_constraints(
        &self,
        batch: Batch<'_>,
        constraints: &mut [f64],
        results: &mut [Result<Evaluation, ScenarioError>],
    ) {
        self.lockstep(batch, results, constraints);
    }
}

impl<E: Experiment> TuningFitness<E> {
    /// g_j of `run` into `values`.
    fn write_constraints(&self, run: &Run, values: &mut [f64]) {
        self.evaluator
            .constraints()
            .write_values(&run.metrics, self.evaluator.ts(), values);
    }

    /// Runs `batch` in lockstep: `results[j]` gets particle j's evaluation and, unless
    /// `constraints` is empty, `constraints[j·k .. (j+1)·k]` its constraint values.
    fn lockstep(
        &self,
        batch: Batch<'_>,
        results: &mut [Result<Evaluation, ScenarioError>],
        constraints: &mut [f64],
    ) {
        let mut controllers = Vec::with_capacity(batch.len());
        let mut cutoffs = Vec::with_capacity(batch.len());
        let mut slots = Vec::with_capacity(batch.len());
        for (slot, (position, limit)) in batch.positions().zip(batch.cutoffs()).enumerate() {
            let built = self
                .evaluator
                .controller(position)
                .and_then(|controller| Ok((controller, self.cutoff(limit)?)));
            match built {
                Ok((controller, cutoff)) => {
                    controllers.push(controller);
                    cutoffs.push(cutoff);
                    slots.push(slot);
                }
                Err(e) => {
                    let e = self.failures.count(e);
                    if let Some(result) = results.get_mut(slot) {
                        *result = Err(e);
                    }
                }
            }
        }
        let runs = self.evaluator.lockstep(&mut controllers, &cutoffs);
        let k = self.constraint_count();
        for (slot, run) in slots.into_iter().zip(runs) {
            if k > 0
                && let Some(values) = constraints.get_mut(slot * k..(slot + 1) * k)
            {
                self.write_constraints(&run, values);
            }
            if let Some(result) = results.get_mut(slot) {
                *result = self.score(run);
            }
        }
    }
}

/// The failed evaluations of a tuning, counted per reason: the reason is the error's message
/// with its numbers left out (`"the closed loop diverged at t = # s: control input u = # is
/// not finite"`), so failures of one kind count together whatever their values. The counts
/// are sums, so they do not depend on threads; a checkpoint saves them, so a resumed run
/// reports those of the uninterrupted one.
#[derive(Debug, Default)]
pub struct Failures(Mutex<BTreeMap<String, usize>>);

impl Failures {
    /// Counts `error` under its reason.
    pub fn record(&self, error: &ScenarioError) {
        let reason = reason_of(&error.to_string());
        *self
            .0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .entry(reason)
            .or_insert(0) += 1;
    }

    /// Counts `error` under its reason and hands it back.
    pub fn count(&self, error: ScenarioError) -> ScenarioError {
        self.record(&error);
        error
    }

    /// The counts so far, by reason.
    #[must_use]
    pub fn counts(&self) -> BTreeMap<String, usize> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }
}

/// `message` with every number replaced by `#`.
fn reason_of(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut chars = message.chars().peekable();
    let mut in_number = false;
    while let Some(c) = chars.next() {
        let starts = c.is_ascii_digit()
            || (matches!(c, '-' | '+' | '.') && chars.peek().is_some_and(char::is_ascii_digit));
        let continues = in_number
            && (c.is_ascii_digit()
                || matches!(c, '.' | 'e' | 'E')
                || (matches!(c, '-' | '+') && out.ends_with('#')));
        if starts || continues {
            if !in_number {
                out.push('#');
                in_number = true;
            }
        } else {
            in_number = false;
            out.push(c);
        }
    }
    for word in ["NaN", "inf"] {
        out = out.replace(&format!("-{word}"), "#").replace(word, "#");
    }
    out
}

/// The knobs of a tuning run. [`TuneSettings::default`] is SPEC §5 with seed 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneSettings {
    /// Seed of the swarm's random streams.
    pub seed: u64,
    /// Swarm size m (SPEC §5: 20).
    pub particles: usize,
    /// G_max (SPEC §5: 200).
    pub generations: usize,
    /// The cost (SPEC §5: ISE).
    pub criterion: Criterion,
    /// Pass each particle's personal best as an exact early-stop cutoff (changes no result,
    /// only the work).
    pub early_abandon: bool,
    /// Particles per evaluation batch, simulated together in lockstep (fixed batches: the
    /// result does not depend on the thread count, nor on the batch size, since each lane of
    /// the lockstep computes exactly what it would alone).
    pub batch_size: usize,
}

impl Default for TuneSettings {
    /// SPEC §5: 20 particles, 200 generations, ISE, early abandon on, seed 1, batches of 10:
    /// the swarm's two batches split evenly over two threads, ten simulations per lockstep,
    /// enough for [`crate::SimdPath::Auto`] to run them on the vector kernel (on two cores
    /// this measured faster than four batches of 5 on the scalar lockstep,
    /// `docs/PERFORMANCE.md`).
    fn default() -> Self {
        Self {
            seed: 1,
            particles: 20,
            generations: 200,
            criterion: Criterion::Ise,
            early_abandon: true,
            batch_size: 10,
        }
    }
}

/// What [`tune`] found and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneResult {
    /// The registered controller tuned (`None` for a user's [`Experiment`]).
    pub controller: Option<ControllerKind>,
    /// The search box, in gain order.
    pub bounds: Vec<GainBound>,
    /// The best gains p_g, in the order of [`ControllerConfig::gains`].
    pub gains: Vec<f64>,
    /// Their cost.
    pub fitness: f64,
    /// The criterion minimized.
    pub criterion: Criterion,
    /// Fitness evaluations, m·(generations + 1).
    pub evaluations: usize,
    /// Evaluations abandoned at their cutoff.
    pub abandoned: usize,
    /// Evaluations that failed (diverged runs, gains the controller refused; ranked +∞).
    pub failed: usize,
    /// The failed evaluations counted per reason (the reason's message with its numbers left
    /// out, [`Failures`]); the counts add up to `failed` (unless the run was resumed from a
    /// checkpoint written before failures were counted).
    pub failures: BTreeMap<String, usize>,
    /// The last generation run.
    pub generations: usize,
    /// Why the swarm stopped.
    pub stop_reason: StopReason,
    /// The seed.
    pub seed: u64,
    /// Wall-clock time of the swarm's run \[s\].
    pub wall_seconds: f64,
    /// Control periods simulated over all evaluations.
    pub simulated_periods: u64,
    /// Control periods a run without early abandon or divergence would simulate:
    /// evaluations × N.
    pub full_periods: u64,
    /// Whether the best gains satisfy every bound of the scenario's
    /// [`crate::Constraints`] (always `true` without constraints).
    pub feasible: bool,
    /// The best gains' constraint values g_j = metric_j − bound_j, in
    /// [`crate::Constraints::bounds`] order (empty without constraints).
    pub constraint_values: Vec<f64>,
}

impl TuneResult {
    /// The registered controller's name, or `"custom"` for a user's [`Experiment`].
    #[must_use]
    pub fn controller_name(&self) -> &'static str {
        self.controller.map_or("custom", ControllerKind::name)
    }
}

/// Tunes `controller`'s gains by PSO (Algorithm 1, Eqs. 11–15) on `scenario`: SPEC §5's
/// swarm (C1 = C2 = 1.4, Eq. 13 inertia over W = [0.4, 0.9], |v| ≤ 10 % of each range) over
/// [`ControllerKind::search_bounds`], with `settings`' seed, swarm size, generations,
/// criterion, early abandon and batch size.
///
/// `controller` gives the kind and options (switching, boundary layer, realization, filters);
/// its `gains` are ignored. The scenario's own controller is replaced by it. Runs on the
/// current rayon pool; the result is bit-identical for any number of threads and with or
/// without early abandon (only [`TuneResult::simulated_periods`] and the wall time change).
///
/// # Errors
/// The scenario's or the controller's validation errors, [`ScenarioError::Pso`] for swarm
/// settings that do not build (zero particles, generations or batch size),
/// [`ScenarioError::EveryEvaluationFailed`] with the reason if no closed-loop run succeeded.
pub fn tune<O: Observer + ?Sized>(
    scenario: &Scenario,
    controller: &ControllerConfig,
    settings: &TuneSettings,
    observer: &mut O,
) -> Result<TuneResult, ScenarioError> {
    tune_inner(scenario, controller, settings, observer, None)
}

/// [`tune`] with checkpoints: hands a [`TuneCheckpoint`] to the hook of `checkpoints` after
/// every few generations, or continues the run of the checkpoint given to
/// [`Checkpoints::resume_from`]. The result equals [`tune`]'s bit for bit (its
/// [`TuneResult::wall_seconds`] is the sum over the interrupted parts), whatever generation the
/// run was resumed from and how often.
///
/// # Errors
/// As [`tune`]; [`ScenarioError::CheckpointMismatch`] for a checkpoint of another run (naming
/// the first setting that differs: format, version, controller, its options, the scenario, a
/// tuning setting); the hook's error, which stops the run.
pub fn tune_with_checkpoints<O: Observer + ?Sized>(
    scenario: &Scenario,
    controller: &ControllerConfig,
    settings: &TuneSettings,
    observer: &mut O,
    checkpoints: Checkpoints<'_>,
) -> Result<TuneResult, ScenarioError> {
    let header = CheckpointHeader::new(scenario, controller, settings, None);
    tune_inner(
        scenario,
        controller,
        settings,
        observer,
        Some((checkpoints, header)),
    )
}

/// `scenario` running `controller` with the upper corner of its search box as its gains: any
/// gains inside the box validate the options; the swarm supplies its own.
pub(crate) fn with_upper_gains(scenario: &Scenario, controller: &ControllerConfig) -> Scenario {
    let bounds = controller.kind.search_bounds();
    let mut scenario = scenario.clone();
    scenario.controller = ControllerConfig {
        gains: bounds.iter().map(|b| b.upper).collect(),
        ..controller.clone()
    };
    scenario
}

fn tune_inner<O: Observer + ?Sized>(
    scenario: &Scenario,
    controller: &ControllerConfig,
    settings: &TuneSettings,
    observer: &mut O,
    checkpoints: Option<(Checkpoints<'_>, CheckpointHeader)>,
) -> Result<TuneResult, ScenarioError> {
    let scenario = with_upper_gains(scenario, controller);
    /// The swarm on the scenario's plant, monomorphized on it.
    struct OnPlant<'a, 'c, O: ?Sized> {
        scenario: &'a Scenario,
        kind: ControllerKind,
        settings: &'a TuneSettings,
        observer: &'a mut O,
        checkpoints: Option<(Checkpoints<'c>, CheckpointHeader)>,
    }
    impl<O: Observer + ?Sized> PlantVisitor for OnPlant<'_, '_, O> {
        type Output = Result<TuneResult, ScenarioError>;
        fn visit<M: PlantModel>(self, _model: &M) -> Self::Output {
            let fitness =
                TuningFitness::new(self.scenario.evaluator_of::<M>()?, self.settings.criterion);
            let simulated = || fitness.simulated_periods();
            swarm(
                Some(self.kind),
                &fitness,
                self.settings,
                self.observer,
                Work::of(&fitness, &simulated),
                self.checkpoints,
            )
        }
    }
    scenario.visit(OnPlant {
        scenario: &scenario,
        kind: controller.kind,
        settings,
        observer,
        checkpoints,
    })
}

/// The swarm of [`tune`] on any fitness (also [`crate::tune_robust`]'s, or a wrapper of
/// [`TuningFitness`] that watches the work): `settings` over `kind`'s search box, with the
/// SPEC §5 swarm of [`tune`]. `periods_per_evaluation` and `simulated_periods` fill the work
/// counters of the result.
///
/// # Errors
/// [`ScenarioError::Pso`] for swarm settings that do not build;
/// [`ScenarioError::EveryEvaluationFailed`] if no evaluation succeeded.
pub fn run_swarm<F, O>(
    kind: ControllerKind,
    fitness: &F,
    settings: &TuneSettings,
    observer: &mut O,
    periods_per_evaluation: u64,
    simulated_periods: impl Fn() -> u64,
) -> Result<TuneResult, ScenarioError>
where
    F: Fitness<Error = ScenarioError>,
    O: Observer + ?Sized,
{
    swarm(
        Some(kind),
        fitness,
        settings,
        observer,
        Work {
            bounds: kind.search_bounds(),
            periods_per_evaluation,
            simulated_periods: &simulated_periods,
            failures: None,
        },
        None,
    )
}

/// Tunes the gains of any [`Experiment`] (a user's [`crate::Setup`], say) by the swarm of
/// [`tune`] over the experiment's search box ([`Experiment::gains`]), holding its
/// [`Experiment::constraints`] by Deb's rules: the same settings, the same reproducibility
/// (bit-identical on any number of threads and with or without early abandon).
///
/// # Errors
/// [`ScenarioError::Pso`] for swarm settings that do not build;
/// [`ScenarioError::EveryEvaluationFailed`] if no evaluation succeeded, with the failure at
/// the swarm's best position and the failures counted per reason.
pub fn tune_experiment<E: Experiment, O: Observer + ?Sized>(
    experiment: &E,
    settings: &TuneSettings,
    observer: &mut O,
) -> Result<TuneResult, ScenarioError> {
    let fitness = TuningFitness::new(Borrowed(experiment), settings.criterion);
    let simulated = || fitness.simulated_periods();
    swarm(
        None,
        &fitness,
        settings,
        observer,
        Work::of(&fitness, &simulated),
        None,
    )
}

/// An experiment by reference (the fitness owns its experiment).
#[derive(Debug)]
struct Borrowed<'a, E>(&'a E);

impl<E: Experiment> Experiment for Borrowed<'_, E> {
    type Controller = E::Controller;
    fn gains(&self) -> &[GainBound] {
        self.0.gains()
    }
    fn controller(&self, gains: &[f64]) -> Result<E::Controller, ScenarioError> {
        self.0.controller(gains)
    }
    fn lockstep(&self, controllers: &mut [E::Controller], cutoffs: &[Option<Cutoff>]) -> Vec<Run> {
        self.0.lockstep(controllers, cutoffs)
    }
    fn periods(&self) -> usize {
        self.0.periods()
    }
    fn ts(&self) -> f64 {
        self.0.ts()
    }
    fn constraints(&self) -> crate::Constraints {
        self.0.constraints()
    }
}

/// What a swarm's result reports of its fitness: the search box and the work counters.
pub(crate) struct Work<'a> {
    /// The search box, in gain order.
    pub(crate) bounds: &'a [GainBound],
    /// Control periods of one full evaluation.
    pub(crate) periods_per_evaluation: u64,
    /// Control periods simulated so far.
    pub(crate) simulated_periods: &'a dyn Fn() -> u64,
    /// The failures counted per reason, if the fitness counts them.
    pub(crate) failures: Option<&'a Failures>,
}

impl<'a> Work<'a> {
    /// The counters of a [`TuningFitness`], with `simulated` reading its periods.
    fn of<E: Experiment>(fitness: &'a TuningFitness<E>, simulated: &'a dyn Fn() -> u64) -> Self {
        Self {
            bounds: fitness.evaluator.gains(),
            periods_per_evaluation: fitness.evaluator.periods() as u64,
            simulated_periods: simulated,
            failures: Some(&fitness.failures),
        }
    }
}

/// [`run_swarm`], optionally checkpointed: one code path for every tuning.
pub(crate) fn swarm<F, O>(
    kind: Option<ControllerKind>,
    fitness: &F,
    settings: &TuneSettings,
    observer: &mut O,
    work: Work<'_>,
    checkpoints: Option<(Checkpoints<'_>, CheckpointHeader)>,
) -> Result<TuneResult, ScenarioError>
where
    F: Fitness<Error = ScenarioError>,
    O: Observer + ?Sized,
{
    let Work {
        bounds,
        periods_per_evaluation,
        simulated_periods,
        failures,
    } = work;
    let config = pso::Config::builder(bounds.iter().map(|b| (b.lower, b.upper)))
        .swarm_size(settings.particles)
        .max_generations(settings.generations)
        .seed(settings.seed)
        .early_abandon(settings.early_abandon)
        .batch_size(settings.batch_size)
        .build()?;
    let pso = Pso::new(config);
    let start = Instant::now();
    let counted = || failures.map(Failures::counts).unwrap_or_default();
    let (result, simulated, wall_seconds, failures) = match checkpoints {
        None => {
            let result = pso.run(fitness, observer)?;
            let wall = start.elapsed().as_secs_f64();
            (result, simulated_periods(), wall, counted())
        }
        Some((checkpoints, header)) => {
            let (every, resume, save) = checkpoints.into_parts();
            // The fitness counts from its creation; a resumed run adds the saved count.
            let at_start = simulated_periods();
            let (resumed, saved_periods, saved_wall, saved_failures) = match resume {
                Some(checkpoint) => {
                    checkpoint.check(&header)?;
                    let (_, state, periods, wall, failed) = checkpoint.into_parts();
                    (Some(state), periods, wall, failed)
                }
                None => (None, 0, 0.0, BTreeMap::new()),
            };
            let periods_now = || saved_periods + simulated_periods().saturating_sub(at_start);
            let wall_now = || saved_wall + start.elapsed().as_secs_f64();
            // The fitness counts from its creation; a resumed run adds the saved counts.
            let failures_now = || {
                let mut all = saved_failures.clone();
                for (reason, n) in counted() {
                    *all.entry(reason).or_insert(0) += n;
                }
                all
            };
            let mut checkpoint = |state: &pso::State| {
                save(&TuneCheckpoint::new(
                    header.clone(),
                    state.clone(),
                    periods_now(),
                    wall_now(),
                    failures_now(),
                ))
            };
            let mut state = match resumed {
                Some(state) => state,
                None => {
                    let state = pso.start(fitness, observer)?;
                    checkpoint(&state)?;
                    state
                }
            };
            let result = loop {
                if let Some(result) = state.result() {
                    observer.observe_final(&result);
                    break result;
                }
                pso.step(&mut state, fitness, observer)?;
                if state.generation() % every == 0 || state.stop_reason().is_some() {
                    checkpoint(&state)?;
                }
            };
            (result, periods_now(), wall_now(), failures_now())
        }
    };
    if result.evaluations > 0 && result.failed_evaluations == result.evaluations {
        let mut reason = match fitness.cost(&result.best_position) {
            Err(e) => e.to_string(),
            Ok(cost) => format!("the criterion is {cost}"),
        };
        if !failures.is_empty() {
            let counted: Vec<String> = failures
                .iter()
                .map(|(why, n)| format!("{n} × {why}"))
                .collect();
            reason.push_str(&format!(
                " (the failures by reason: {})",
                counted.join("; ")
            ));
        }
        return Err(ScenarioError::EveryEvaluationFailed {
            evaluations: result.evaluations,
            reason,
        });
    }
    Ok(TuneResult {
        controller: kind,
        bounds: bounds.to_vec(),
        gains: result.best_position,
        fitness: result.best_fitness,
        criterion: settings.criterion,
        evaluations: result.evaluations,
        abandoned: result.abandoned_evaluations,
        failed: result.failed_evaluations,
        failures,
        generations: result.generations,
        stop_reason: result.stop_reason,
        seed: settings.seed,
        wall_seconds,
        simulated_periods: simulated,
        full_periods: periods_per_evaluation.saturating_mul(result.evaluations as u64),
        feasible: result.best_feasible,
        constraint_values: result.best_constraints,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_valid_and_named_in_gain_order() {
        for kind in [
            ControllerKind::IsmcRrcf,
            ControllerKind::PiRrcf,
            ControllerKind::Pid,
        ] {
            let bounds = kind.search_bounds();
            assert!(bounds.iter().all(|b| b.lower < b.upper && b.lower >= 0.0));
            let lower: Vec<f64> = bounds.iter().map(|b| b.lower).collect();
            let upper: Vec<f64> = bounds.iter().map(|b| b.upper).collect();
            let model = ipmc_plant::Plant::default();
            for gains in [lower, upper] {
                assert!(
                    ControllerConfig::new(kind, gains).build(model).is_ok(),
                    "{kind:?}"
                );
            }
        }
        let names: Vec<&str> = ControllerKind::IsmcRrcf
            .search_bounds()
            .iter()
            .map(|b| b.name)
            .collect();
        assert_eq!(
            names,
            [
                "reaching_gain",
                "switching_gain",
                "terminal_gain",
                "surface_gain",
                "integral_gain"
            ]
        );
    }

    #[test]
    fn fitness_maps_outcomes() {
        let mut scenario = Scenario::paper();
        scenario.simulation.horizon = 1.0;
        let fitness = TuningFitness::new(scenario.evaluator().unwrap(), Criterion::Ise);
        let paper = [42.02, 90.68, 0.89, 0.34, 0.0013];
        let full = fitness.cost(&paper).unwrap();
        assert_eq!(fitness.simulated_periods(), 1000);
        assert_eq!(
            fitness.cost_with_cutoff(&paper, f64::INFINITY).unwrap(),
            Evaluation::Complete(full)
        );
        match fitness.cost_with_cutoff(&paper, full / 2.0).unwrap() {
            Evaluation::Abandoned { lower_bound } => assert!(lower_bound > full / 2.0),
            other => panic!("expected Abandoned, got {other:?}"),
        }
        assert!(fitness.simulated_periods() < 3000);
        assert!(matches!(
            fitness.cost(&[1.0; 4]),
            Err(ScenarioError::Ismc(_))
        ));
    }
}
