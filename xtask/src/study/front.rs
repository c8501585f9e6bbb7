//! ISMC-RRCF's ISE–chattering front at the design point from one run of the multi-objective
//! swarm (`pso::Mopso`, MOPSO-CD with the tunings' budget), beside the ε-constraint front,
//! which takes one constrained tuning per point.

use pso::{Batch, Config, Mopso, MopsoConfig, MultiFitness};
use scenarios::{
    ConstraintMetric, ControllerConfig, ControllerKind, Evaluator, Outcome, Run, Scenario,
    ScenarioError, TuneSettings,
};

use crate::Error;

/// The hypervolume's reference point: ISE / floor and the chattering index \[V/s\]. Every
/// point of either front that reaches it is inside (the paper's gains, at 1.10× the floor and
/// 1897 V/s, are not).
pub(crate) const REFERENCE: [f64; 2] = [1.2, 1000.0];

/// The archive's capacity.
const ARCHIVE: usize = 40;

/// ISE and chattering index of ISMC-RRCF's run with the candidate gains, both minimized.
struct IseChattering {
    evaluator: Evaluator,
    ts: f64,
}

impl IseChattering {
    /// The objectives of a completed run; a run that did not complete is an error.
    fn objectives(&self, run: &Run, values: &mut [f64]) -> Result<(), ScenarioError> {
        if let Outcome::Diverged { t, reason } = &run.outcome {
            return Err(ScenarioError::Diverged {
                t: *t,
                reason: reason.clone(),
            });
        }
        let chattering = ConstraintMetric::Chattering.value(&run.metrics, self.ts);
        for (value, v) in values.iter_mut().zip([run.metrics.ise, chattering]) {
            *value = v;
        }
        Ok(())
    }
}

impl MultiFitness for IseChattering {
    type Error = ScenarioError;

    fn objective_count(&self) -> usize {
        2
    }

    fn evaluate(&self, position: &[f64], objectives: &mut [f64]) -> Result<(), ScenarioError> {
        let run = self.evaluator.evaluate(position, None)?;
        self.objectives(&run, objectives)
    }

    /// The batch's runs in lockstep, as a tuning runs them.
    fn evaluate_batch(
        &self,
        batch: Batch<'_>,
        objectives: &mut [f64],
        _constraints: &mut [f64],
        results: &mut [Result<(), ScenarioError>],
    ) {
        let mut controllers = Vec::with_capacity(batch.len());
        let mut slots = Vec::with_capacity(batch.len());
        for (slot, position) in batch.positions().enumerate() {
            match self.evaluator.controller(position) {
                Ok(controller) => {
                    controllers.push(controller);
                    slots.push(slot);
                }
                Err(e) => {
                    if let Some(result) = results.get_mut(slot) {
                        *result = Err(e);
                    }
                }
            }
        }
        let cutoffs = vec![None; controllers.len()];
        let runs = self.evaluator.evaluate_lockstep(&mut controllers, &cutoffs);
        for (slot, run) in slots.into_iter().zip(runs) {
            if let (Some(result), Some(values)) = (
                results.get_mut(slot),
                objectives.get_mut(2 * slot..2 * slot + 2),
            ) {
                *result = self.objectives(&run, values);
            }
        }
    }
}

/// The multi-objective run: the archive's gains and its cost.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MopsoFront {
    /// The gains of the archive's solutions, ISE ascending.
    pub gains: Vec<Vec<f64>>,
    /// Evaluations of the run.
    pub evaluations: usize,
    /// Its wall time \[s\].
    pub wall_seconds: f64,
}

/// Runs MOPSO-CD on ISMC-RRCF's (ISE, chattering) at `at` with the swarm size, `G_max` and
/// seed of `settings`, so one run costs one tuning's evaluations.
///
/// # Errors
/// An invalid scenario, or a run in which no evaluation succeeded.
pub(crate) fn mopso_front(at: &Scenario, settings: &TuneSettings) -> Result<MopsoFront, Error> {
    let what = "the multi-objective front";
    let kind = ControllerKind::IsmcRrcf;
    let bounds = kind.search_bounds();
    let mut scenario = at.clone();
    scenario.controller = ControllerConfig::new(kind, bounds.iter().map(|b| b.upper).collect());
    scenario.constraints = Default::default();
    let evaluator = scenario.evaluator().map_err(|e| Error::run(what, e))?;
    let problem = IseChattering {
        evaluator,
        ts: scenario.simulation.ts,
    };
    let config = Config::builder(bounds.iter().map(|b| (b.lower, b.upper)))
        .swarm_size(settings.particles)
        .max_generations(settings.generations)
        .seed(settings.seed)
        .batch_size(settings.batch_size)
        .build()
        .and_then(|c| MopsoConfig::new(c, ARCHIVE))
        .map_err(|e| Error::run(what, e))?;
    let start = std::time::Instant::now();
    let result = Mopso::new(config)
        .run(&problem, &mut ())
        .map_err(|e| Error::run(what, e))?;
    if result.front.is_empty() {
        return Err(Error::Data(format!(
            "{what}: no evaluation of {} succeeded",
            result.evaluations
        )));
    }
    let mut front = result.front;
    front.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
    Ok(MopsoFront {
        gains: front.into_iter().map(|s| s.position).collect(),
        evaluations: result.evaluations,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// The hypervolume of `points` (ISE / floor, chattering) against [`REFERENCE`].
pub(crate) fn hypervolume(points: &[[f64; 2]]) -> f64 {
    let refs: Vec<&[f64]> = points.iter().map(|p| &p[..]).collect();
    pso::hypervolume(&refs, &REFERENCE).unwrap_or(f64::NAN)
}
