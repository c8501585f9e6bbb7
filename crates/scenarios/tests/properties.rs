//! Invariants over random inputs: early abandon is exact, and waveform sums are pointwise.

use approx::assert_relative_eq;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use scenarios::{Criterion, Cutoff, Outcome, Pulse, Scenario, Signal, Sinusoid, Waveform};

fn criterion() -> impl Strategy<Value = Criterion> {
    prop_oneof![
        Just(Criterion::Ise),
        Just(Criterion::Iae),
        Just(Criterion::Itae),
        Just(Criterion::Itse),
    ]
}

proptest! {
    // Seeded, so a failure reproduces on every run and needs no persistence file.
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: RngSeed::Fixed(3379),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// A cutoff stops a run exactly when its full cost would exceed the limit, and the
    /// reported lower bound lies between the limit and the full cost.
    #[test]
    fn cutoff_is_exact(
        criterion in criterion(),
        fraction in 0.0..1.5_f64,
        k in 1.0..60.0_f64,
        c in 0.1..2.0_f64,
    ) {
        let mut scenario = Scenario::paper();
        scenario.simulation.horizon = 0.5;
        let evaluator = scenario.evaluator().unwrap();
        let gains = [k, 90.68, 0.89, c, 0.0013];
        let full = evaluator.evaluate(&gains, None).unwrap();
        prop_assume!(full.outcome.is_completed());
        let cost = full.metrics.get(criterion);
        let limit = fraction * cost;
        let cut = evaluator.evaluate(&gains, Some(Cutoff::new(criterion, limit).unwrap())).unwrap();
        match cut.outcome {
            Outcome::Abandoned { t, lower_bound } => {
                prop_assert!(cost > limit);
                prop_assert!(lower_bound > limit && lower_bound <= cost);
                prop_assert!((0.0..0.5).contains(&t));
                prop_assert_eq!(cut.metrics.get(criterion), lower_bound);
            }
            Outcome::Completed => {
                prop_assert!(cost <= limit);
                prop_assert_eq!(&cut.metrics, &full.metrics);
            }
            other => prop_assert!(false, "unexpected {:?}", other),
        }
    }

    /// `a.plus(b)` is a + b at every time, whatever components each holds.
    #[test]
    fn waveform_sum_is_pointwise(
        offset in -1.0..1.0_f64,
        steps in prop::collection::vec((0.0..10.0_f64, -1.0..1.0_f64), 0..4),
        table in prop::collection::vec((0.0..10.0_f64, -1.0..1.0_f64), 0..4),
        pulse in (-1.0..1.0_f64, 0.0..5.0_f64, 0.0..5.0_f64),
        amplitude in -1.0..1.0_f64,
        t in -1.0..12.0_f64,
    ) {
        let sorted = |rows: Vec<(f64, f64)>| {
            let mut rows: Vec<[f64; 2]> = rows.into_iter().map(|(t, v)| [t, v]).collect();
            rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
            rows.dedup_by(|a, b| a[0] == b[0]);
            rows
        };
        let a = Waveform {
            offset,
            steps: sorted(steps.clone()),
            table: sorted(table.clone()),
            pulses: vec![Pulse { value: pulse.0, start: pulse.1, end: Some(pulse.1 + pulse.2) }],
            sinusoids: vec![],
        };
        let b = Waveform {
            offset: -offset / 2.0,
            steps: sorted(table),
            table: sorted(steps),
            pulses: vec![],
            sinusoids: vec![Sinusoid {
                amplitude,
                angular_frequency: 2.0,
                phase: 0.5,
                start: 1.0,
                end: None,
                include_end: false,
            }],
        };
        prop_assert!(a.validate().is_ok() && b.validate().is_ok());
        let sum = a.clone().plus(b.clone());
        prop_assert!(sum.validate().is_ok());
        assert_relative_eq!(sum.value(t), a.value(t) + b.value(t), epsilon = 1e-12);
    }
}
