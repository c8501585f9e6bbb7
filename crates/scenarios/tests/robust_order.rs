//! Robust tuning with the samples run worst first ([`SampleOrder::WorstFirst`]) tunes, bit for
//! bit, the gains and fitness of the index order on one and two threads, and, under the worst
//! case, simulates fewer periods.

use std::num::NonZeroUsize;

use scenarios::{
    Checkpoints, Objective, RobustSettings, RobustTuneResult, SampleOrder, Scenario, SimdPath,
    TuneCheckpoint, TuneSettings, UncertaintySet, tune_robust, tune_robust_with_checkpoints,
    tune_robust_with_order,
};

/// The shipped set file.
const ROBUST_TOML: &str = include_str!("../scenarios/robust.toml");

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// `scenarios/robust.toml` cut to a short horizon (fast in debug mode), its set cut to
/// `samples`.
fn short(samples: usize) -> (Scenario, UncertaintySet) {
    let mut scenario = Scenario::from_toml_str(ROBUST_TOML, "robust.toml").unwrap();
    scenario.simulation.horizon = 0.5;
    let set = scenario
        .uncertainty_set
        .clone()
        .unwrap()
        .with_samples(samples)
        .unwrap();
    (scenario, set)
}

fn tune(
    scenario: &Scenario,
    robust: &RobustSettings,
    order: SampleOrder,
    threads: usize,
) -> RobustTuneResult {
    tune_on(scenario, robust, order, SimdPath::Auto, threads)
}

fn tune_on(
    scenario: &Scenario,
    robust: &RobustSettings,
    order: SampleOrder,
    simd: SimdPath,
    threads: usize,
) -> RobustTuneResult {
    let settings = TuneSettings {
        particles: 6,
        generations: 8,
        batch_size: 3,
        ..TuneSettings::default()
    };
    pool(threads)
        .install(|| {
            tune_robust_with_order(
                scenario,
                &scenario.controller,
                robust,
                &settings,
                order,
                simd,
                &mut (),
            )
        })
        .unwrap()
}

/// Under every objective the batches run the samples after the first two (all of them under
/// an objective that abandons nothing, `MeanStd(k > 0)`) side by side on the vector kernel
/// (`SimdPath::Auto`, and the portable build), or one sample at a time on the scalar lockstep
/// (`SimdPath::Scalar`): the same gains, fitness and robust cost, on one and two threads, with
/// other work.
#[test]
fn samples_side_by_side_tune_the_same_gains_as_one_at_a_time() {
    let (scenario, set) = short(6);
    for objective in [Objective::Worst, Objective::Q95, Objective::MeanStd(1.0)] {
        samples_side_by_side_under(&scenario, &set, objective);
    }
}

fn samples_side_by_side_under(scenario: &Scenario, set: &UncertaintySet, objective: Objective) {
    let robust = RobustSettings {
        set: set.clone(),
        objective,
        weight: 1.0,
    };
    let scalar = tune_on(
        scenario,
        &robust,
        SampleOrder::WorstFirst,
        SimdPath::Scalar,
        1,
    );
    for (simd, threads) in [
        (SimdPath::Auto, 1),
        (SimdPath::Auto, 2),
        (SimdPath::Portable, 2),
    ] {
        let lanes = tune_on(scenario, &robust, SampleOrder::WorstFirst, simd, threads);
        assert_eq!(
            lanes.tuning.gains, scalar.tuning.gains,
            "{objective:?} {simd:?} {threads}"
        );
        assert_eq!(
            lanes.tuning.fitness.to_bits(),
            scalar.tuning.fitness.to_bits(),
            "{objective:?}"
        );
        assert_eq!(lanes.cost, scalar.cost);
        assert_eq!(lanes.tuning.failed, scalar.tuning.failed);
        assert_eq!(lanes.tuning.evaluations, scalar.tuning.evaluations);
        // Where candidates are abandoned, the lanes ran: a candidate's samples end together,
        // not one by one. Where none is, every sample runs to its end on either path.
        assert_eq!(
            lanes.tuning.simulated_periods == scalar.tuning.simulated_periods,
            !objective.monotone(),
            "{objective:?} {simd:?} {threads}"
        );
    }
}

#[test]
fn worst_first_tunes_the_same_gains_with_fewer_periods_on_any_thread_count() {
    let (scenario, set) = short(6);
    for objective in [Objective::Worst, Objective::MeanStd(0.0)] {
        let robust = RobustSettings {
            set: set.clone(),
            objective,
            weight: 1.0,
        };
        let given = tune(&scenario, &robust, SampleOrder::Given, 1);
        for threads in [1, 2] {
            let ordered = tune(&scenario, &robust, SampleOrder::WorstFirst, threads);
            assert_eq!(ordered.tuning.gains, given.tuning.gains, "{objective:?}");
            assert_eq!(
                ordered.tuning.fitness.to_bits(),
                given.tuning.fitness.to_bits(),
                "{objective:?}"
            );
            assert_eq!(ordered.cost, given.cost);
            assert_eq!(ordered.tuning.failed, given.tuning.failed);
            assert_eq!(ordered.tuning.evaluations, given.tuning.evaluations);
            // Under the worst case each sample run stops at (cutoff − nominal)/weight, so
            // the sample that costs the most first stops a hopeless candidate soonest. (Under
            // the mean, bounds are checked between samples only, and this short run gains
            // nothing.)
            assert!(
                objective != Objective::Worst
                    || ordered.tuning.simulated_periods < given.tuning.simulated_periods,
                "{objective:?}: ordered {} periods, given {}",
                ordered.tuning.simulated_periods,
                given.tuning.simulated_periods
            );
            // The order is fixed per generation and learned from the global best only, so
            // even the work does not depend on threads.
            let again = tune(&scenario, &robust, SampleOrder::WorstFirst, 3 - threads);
            assert_eq!(
                again.tuning.simulated_periods,
                ordered.tuning.simulated_periods
            );
            assert_eq!(again.tuning.abandoned, ordered.tuning.abandoned);
        }
        let given_two = tune(&scenario, &robust, SampleOrder::Given, 2);
        assert_eq!(given_two.tuning.gains, given.tuning.gains);
        assert_eq!(
            given_two.tuning.simulated_periods,
            given.tuning.simulated_periods
        );
    }
}

#[test]
fn tune_robust_runs_worst_first() {
    let (scenario, set) = short(4);
    let robust = RobustSettings {
        set,
        objective: Objective::Worst,
        weight: 1.0,
    };
    let settings = TuneSettings {
        particles: 6,
        generations: 8,
        batch_size: 3,
        ..TuneSettings::default()
    };
    let default =
        tune_robust(&scenario, &scenario.controller, &robust, &settings, &mut ()).unwrap();
    let ordered = tune(&scenario, &robust, SampleOrder::WorstFirst, 1);
    assert_eq!(default.cost, ordered.cost);
    assert_eq!(
        default.tuning.simulated_periods,
        ordered.tuning.simulated_periods
    );
}

#[test]
fn a_resumed_worst_first_tuning_does_the_work_of_the_uninterrupted_one() {
    let (scenario, set) = short(6);
    let robust = RobustSettings {
        set,
        objective: Objective::Worst,
        weight: 1.0,
    };
    let settings = TuneSettings {
        particles: 6,
        generations: 8,
        batch_size: 3,
        ..TuneSettings::default()
    };
    let controller = &scenario.controller;
    let full = tune_robust(&scenario, controller, &robust, &settings, &mut ()).unwrap();
    let mut saved = Vec::new();
    let mut keep = |c: &TuneCheckpoint| {
        saved.push(c.clone());
        Ok(())
    };
    tune_robust_with_checkpoints(
        &scenario,
        controller,
        &robust,
        &settings,
        &mut (),
        Checkpoints::new(NonZeroUsize::MIN, &mut keep),
    )
    .unwrap();
    assert_eq!(saved.len(), settings.generations + 1);
    for checkpoint in &saved {
        let mut ignore = |_: &TuneCheckpoint| Ok(());
        let resumed = tune_robust_with_checkpoints(
            &scenario,
            controller,
            &robust,
            &settings,
            &mut (),
            Checkpoints::new(NonZeroUsize::MIN, &mut ignore).resume_from(checkpoint.clone()),
        )
        .unwrap();
        let generation = checkpoint.generation();
        assert_eq!(resumed.tuning.gains, full.tuning.gains, "{generation}");
        assert_eq!(resumed.cost, full.cost, "{generation}");
        // The order after the checkpoint is learned from its global best: the same work.
        assert_eq!(
            resumed.tuning.simulated_periods, full.tuning.simulated_periods,
            "resumed after generation {generation}"
        );
        assert_eq!(
            resumed.tuning.abandoned, full.tuning.abandoned,
            "{generation}"
        );
    }
}
