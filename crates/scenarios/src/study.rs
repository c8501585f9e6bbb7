//! The robustness study behind fig14: several controllers, each with several gain sets
//! (nominal-tuned, robust-tuned, the paper's), run on the nominal scenario and over one
//! evaluation [`UncertaintySet`].

use rayon::prelude::*;

use crate::controller::lockstep;
use crate::montecarlo::CHUNK;
use crate::{
    ControllerConfig, MonteCarlo, MonteCarloSummary, Outcome, SampleRecord, Scenario,
    ScenarioError, UncertaintySet,
};

/// One controller with one gain set, to be studied.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyCase {
    /// How the gains were obtained (`nominal-tuned`, `robust-tuned`, `paper`, …).
    pub tuning: String,
    /// The controller, its options and the gains.
    pub controller: ControllerConfig,
}

/// A studied case: its nominal ISE and its Monte Carlo records and summary.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyResult {
    /// The case.
    pub case: StudyCase,
    /// ISE on the nominal scenario (no uncertainty set); `None` if that run did not complete.
    pub nominal_ise: Option<f64>,
    /// One record per sample of the evaluation set, in index order.
    pub records: Vec<SampleRecord>,
    /// Their summary.
    pub summary: MonteCarloSummary,
}

/// Runs every case on `scenario` (nominal ISE) and over `evaluation` (Monte Carlo). The
/// scenario's own controller and uncertainty set are replaced by each case's and by
/// `evaluation`.
///
/// The cases share each sample's plant, so sample by sample all cases run in lockstep
/// ([`crate::ClosedLoop::evaluate_lockstep`]; the samples in parallel, in the fixed chunks of
/// [`MonteCarlo::run`]). A record equals [`MonteCarlo::sample`]'s bit for bit (one kernel) and
/// does not depend on the thread count.
///
/// # Errors
/// The first case whose controller or scenario does not validate, or the first sample plant
/// that does not build.
pub fn robustness_study(
    scenario: &Scenario,
    cases: &[StudyCase],
    evaluation: &UncertaintySet,
) -> Result<Vec<StudyResult>, ScenarioError> {
    let mut studies = Vec::with_capacity(cases.len());
    for case in cases {
        let mut nominal = scenario.clone();
        nominal.uncertainty_set = None;
        nominal.controller = case.controller.clone();
        let run = nominal
            .evaluator()?
            .evaluate(&case.controller.gains, None)?;
        let nominal_ise = matches!(run.outcome, Outcome::Completed).then_some(run.metrics.ise);
        studies.push((MonteCarlo::new(&nominal, evaluation)?, nominal_ise));
    }
    let monte_carlos: Vec<&MonteCarlo> = studies.iter().map(|(m, _)| m).collect();
    let indices: Vec<usize> = (0..evaluation.samples()).collect();
    let chunks: Vec<Result<Vec<Vec<SampleRecord>>, ScenarioError>> = indices
        .par_chunks(CHUNK)
        .map(|chunk| {
            chunk
                .iter()
                .map(|&i| every_case(&monte_carlos, i))
                .collect()
        })
        .collect();
    let mut records: Vec<Vec<SampleRecord>> = cases
        .iter()
        .map(|_| Vec::with_capacity(indices.len()))
        .collect();
    for chunk in chunks {
        for sample in chunk? {
            for (case, record) in records.iter_mut().zip(sample) {
                case.push(record);
            }
        }
    }
    cases
        .iter()
        .zip(studies)
        .zip(records)
        .map(|((case, (monte_carlo, nominal_ise)), records)| {
            let summary = MonteCarloSummary::new(monte_carlo.run_info().clone(), &records)?;
            Ok(StudyResult {
                case: case.clone(),
                nominal_ise,
                records,
                summary,
            })
        })
        .collect()
}

/// Sample `index` of every case, the cases in lockstep on the sample's plant (one record per
/// case, in order).
fn every_case(
    monte_carlos: &[&MonteCarlo],
    index: usize,
) -> Result<Vec<SampleRecord>, ScenarioError> {
    let scenarios: Vec<Scenario> = monte_carlos
        .iter()
        .map(|m| m.sample_scenario(index))
        .collect();
    let evaluators = scenarios
        .iter()
        .map(Scenario::evaluator)
        .collect::<Result<Vec<_>, _>>()?;
    let mut controllers = evaluators
        .iter()
        .zip(&scenarios)
        .map(|(e, s)| e.controller(&s.controller.gains))
        .collect::<Result<Vec<_>, _>>()?;
    // The cases differ only in their controllers: one closed loop serves them all.
    let Some(first) = evaluators.first() else {
        return Ok(Vec::new());
    };
    let runs = lockstep(first.closed_loop(), &mut controllers, &[]);
    Ok(scenarios
        .into_iter()
        .zip(runs)
        .map(|(s, run)| MonteCarlo::record(index, s, run))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ControllerKind, Spread};

    #[test]
    fn cases_keep_their_order_and_gains() {
        let mut scenario = Scenario::paper();
        scenario.simulation.horizon = 0.5;
        let set = UncertaintySet::new(3, 2)
            .unwrap()
            .with_output(Spread::uniform(-0.05, 0.05).unwrap());
        let cases = [
            StudyCase {
                tuning: "paper".into(),
                controller: ControllerConfig::paper(),
            },
            StudyCase {
                tuning: "by hand".into(),
                controller: ControllerConfig::new(ControllerKind::Pid, vec![1.0, 10.0, 0.0]),
            },
        ];
        let results = robustness_study(&scenario, &cases, &set).unwrap();
        assert_eq!(results.len(), 2);
        assert_eq!(results[1].case, cases[1]);
        assert_eq!(results[1].summary.run.controller, "pid");
        assert_eq!(results[1].summary.run.gains, vec![1.0, 10.0, 0.0]);
        assert_eq!(results[0].records.len(), 3);
        let paper_ise = scenario
            .evaluator()
            .unwrap()
            .evaluate(&cases[0].controller.gains, None);
        assert_eq!(results[0].nominal_ise, Some(paper_ise.unwrap().metrics.ise));
        // The lockstep records are MonteCarlo's, bit for bit.
        for (case, result) in cases.iter().zip(&results) {
            let mut alone = scenario.clone();
            alone.controller = case.controller.clone();
            let (records, _) = MonteCarlo::new(&alone, &set).unwrap().run_all().unwrap();
            assert_eq!(records, result.records);
        }
    }
}
