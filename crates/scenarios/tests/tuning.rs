//! PSO tuning of the closed loop: exact early abandon, thread-count independence and a seeded
//! regression value.

use pso::{GenerationRecord, Observer, Recorder};
use scenarios::{
    ControllerConfig, ControllerKind, Criterion, Scenario, ScenarioError, TuneResult, TuneSettings,
    tune,
};

/// The paper's scenario cut to 5 s, so that a debug-build tuning stays fast.
fn short_scenario() -> Scenario {
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = 5.0;
    scenario
}

fn short_settings(early_abandon: bool) -> TuneSettings {
    TuneSettings {
        particles: 4,
        generations: 3,
        early_abandon,
        ..TuneSettings::default()
    }
}

/// `controller` tuned on the short scenario with `settings`, `observer` watching.
fn tune_short<O: Observer + ?Sized>(
    controller: &ControllerConfig,
    settings: &TuneSettings,
    observer: &mut O,
) -> Result<TuneResult, ScenarioError> {
    tune(&short_scenario(), controller, settings, observer)
}

fn short_tuning(kind: ControllerKind, early_abandon: bool) -> (TuneResult, Vec<GenerationRecord>) {
    short_tuning_with(kind, &short_settings(early_abandon))
}

/// [`short_tuning`] with other settings.
fn short_tuning_with(
    kind: ControllerKind,
    settings: &TuneSettings,
) -> (TuneResult, Vec<GenerationRecord>) {
    let mut history = Recorder::new();
    let controller = ControllerConfig::new(kind, Vec::new());
    let result =
        tune_short(&controller, settings, &mut history).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
    (result, history.into_records())
}

/// The parts of a history that early abandon must not change.
fn trajectory(history: &[GenerationRecord]) -> Vec<(usize, f64, Vec<f64>, usize)> {
    history
        .iter()
        .map(|r| {
            (
                r.generation,
                r.best_fitness,
                r.best_position.clone(),
                r.evaluations,
            )
        })
        .collect()
}

#[test]
fn early_abandon_changes_the_work_not_the_result() {
    for kind in [
        ControllerKind::IsmcRrcf,
        ControllerKind::PiRrcf,
        ControllerKind::Pid,
    ] {
        let settings = |early_abandon| TuneSettings {
            particles: 20,
            ..short_settings(early_abandon)
        };
        let (with, with_history) = short_tuning_with(kind, &settings(true));
        let (without, without_history) = short_tuning_with(kind, &settings(false));
        assert!(with.failed < with.evaluations, "{kind:?}");
        assert_eq!(with.gains, without.gains, "{kind:?}");
        assert_eq!(
            with.fitness.to_bits(),
            without.fitness.to_bits(),
            "{kind:?}"
        );
        assert_eq!(trajectory(&with_history), trajectory(&without_history));
        assert_eq!(without.abandoned, 0);
        // Work is saved exactly when something was abandoned; ISMC-RRCF abandons here.
        assert_eq!(
            with.abandoned > 0,
            with.simulated_periods < without.simulated_periods,
            "{kind:?}: {} vs {}",
            with.simulated_periods,
            without.simulated_periods
        );
        assert!(with.simulated_periods <= without.simulated_periods);
        if kind == ControllerKind::IsmcRrcf {
            assert!(with.abandoned > 0);
        }
        assert!(without.simulated_periods <= without.full_periods);
        assert_eq!(with.full_periods, 80 * 5000);
        assert_eq!(with.evaluations, 80);
    }
}

#[test]
fn one_and_two_threads_give_the_same_tuning() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| short_tuning(ControllerKind::IsmcRrcf, true))
    };
    let (one, one_history) = run(1);
    let (two, two_history) = run(2);
    assert_eq!(one.gains, two.gains);
    assert_eq!(one.fitness.to_bits(), two.fitness.to_bits());
    assert_eq!(one.simulated_periods, two.simulated_periods);
    assert_eq!(one_history, two_history);
}

#[test]
fn seeded_short_tuning_regression() {
    // Pinned from this implementation (seed 1, 4 particles × 3 generations, 5 s, ISE): a
    // change in the swarm's streams, the simulator (the lockstep path) or the plant shows up
    // here.
    let (result, _) = short_tuning(ControllerKind::IsmcRrcf, true);
    assert_eq!(result.fitness, 0.000_157_904_783_198_262_64, "{result:?}");
    assert_eq!(result.gains[0], 45.105_879_662_909_75);
    assert_eq!(result.simulated_periods, 75_010);
}

#[test]
fn settings_that_do_not_build_are_errors() {
    let settings = TuneSettings {
        particles: 0,
        ..TuneSettings::default()
    };
    let err = tune_short(&ControllerConfig::paper(), &settings, &mut ()).unwrap_err();
    assert_eq!(err, scenarios::ScenarioError::Pso(pso::PsoError::ZeroSwarm));
    let criteria = [Criterion::Iae, Criterion::Itae, Criterion::Itse];
    for criterion in criteria {
        let settings = TuneSettings {
            criterion,
            ..short_settings(true)
        };
        let result = tune_short(&ControllerConfig::paper(), &settings, &mut ()).unwrap();
        assert_eq!(result.criterion, criterion);
        // The paper's gains are a reference point, not a bound, for any criterion.
        let evaluator = short_scenario().evaluator().unwrap();
        let tuned = evaluator.evaluate(&result.gains, None).unwrap();
        // The tuner runs the lockstep path; the plain path agrees to rounding.
        approx::assert_relative_eq!(
            tuned.metrics.get(criterion),
            result.fitness,
            max_relative = 1e-9
        );
    }
}

#[test]
fn batch_size_changes_the_lockstep_not_the_result() {
    let run = |batch_size: usize| {
        let mut history = Recorder::new();
        let settings = TuneSettings {
            batch_size,
            ..short_settings(true)
        };
        let result = tune_short(&ControllerConfig::paper(), &settings, &mut history).unwrap();
        (
            result.gains,
            result.fitness.to_bits(),
            history.into_records(),
        )
    };
    // One particle per batch runs every simulation alone: each lane of a lockstep computes
    // exactly what it would alone.
    let alone = run(1);
    assert_eq!(run(3), alone);
    assert_eq!(run(4), alone);
}

/// A fitness whose every run diverges: no evaluation succeeds.
struct Diverging;

impl pso::Fitness for Diverging {
    type Error = ScenarioError;

    fn cost(&self, _: &[f64]) -> Result<f64, ScenarioError> {
        Err(ScenarioError::Diverged {
            t: 0.25,
            reason: scenarios::Divergence::NonFiniteState {
                component: 1,
                value: f64::NAN,
            },
        })
    }
}

#[test]
fn a_tuning_in_which_every_evaluation_fails_is_an_error_with_the_reason() {
    let settings = short_settings(true);
    let error = scenarios::run_swarm(
        ControllerKind::IsmcRrcf,
        &Diverging,
        &settings,
        &mut (),
        0,
        || 0,
    )
    .unwrap_err();
    assert_eq!(
        error,
        ScenarioError::EveryEvaluationFailed {
            evaluations: 4 * (3 + 1),
            reason: "the closed loop diverged at t = 0.25 s: plant state component x1 = NaN is \
                     not finite"
                .to_owned(),
        }
    );
    assert!(error.to_string().contains("one bound per gain"), "{error}");
}

#[test]
fn a_tuning_with_some_failed_evaluations_still_returns_its_gains() {
    // Fails on the left half of the first gain's range only.
    struct HalfBroken;
    impl pso::Fitness for HalfBroken {
        type Error = ScenarioError;
        fn cost(&self, x: &[f64]) -> Result<f64, ScenarioError> {
            let (lower, upper) = (
                ControllerKind::IsmcRrcf.search_bounds()[0].lower,
                ControllerKind::IsmcRrcf.search_bounds()[0].upper,
            );
            if x[0] < 0.5 * (lower + upper) {
                Diverging.cost(x)
            } else {
                Ok(x.iter().map(|v| v * v).sum())
            }
        }
    }
    let result = scenarios::run_swarm(
        ControllerKind::IsmcRrcf,
        &HalfBroken,
        &short_settings(true),
        &mut (),
        0,
        || 0,
    )
    .unwrap();
    assert!(result.failed > 0 && result.failed < result.evaluations);
    assert!(result.fitness.is_finite());
}
