//! The robustness study behind fig14: several controllers, each with several gain sets
//! (nominal-tuned, robust-tuned, the paper's), run on the nominal scenario and over one
//! evaluation [`UncertaintySet`].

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

/// Runs every case on `scenario` (nominal ISE) and over `evaluation` (Monte Carlo), in order.
/// The scenario's own controller and uncertainty set are replaced by each case's and by
/// `evaluation`.
///
/// # Errors
/// The first case whose controller or scenario does not validate.
pub fn robustness_study(
    scenario: &Scenario,
    cases: &[StudyCase],
    evaluation: &UncertaintySet,
) -> Result<Vec<StudyResult>, ScenarioError> {
    cases
        .iter()
        .map(|case| {
            let mut nominal = scenario.clone();
            nominal.uncertainty_set = None;
            nominal.controller = case.controller.clone();
            let run = nominal
                .evaluator()?
                .evaluate(&case.controller.gains, None)?;
            let nominal_ise = matches!(run.outcome, Outcome::Completed).then_some(run.metrics.ise);
            let (records, summary) = MonteCarlo::new(&nominal, evaluation)?.run_all()?;
            Ok(StudyResult {
                case: case.clone(),
                nominal_ise,
                records,
                summary,
            })
        })
        .collect()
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
    }
}
