//! Numerical faults are reported, never hidden, so a failed run cannot pass for a good one: a
//! closed-loop run whose state leaves the plant's domain, or whose reference, disturbance,
//! plant output or control turns non-finite, ends as `Diverged { t, reason }` with the metrics
//! of the periods before; random ISMC gains across and far beyond the PSO box never panic and
//! never give a NaN metric; a diverged candidate costs +∞ and the swarm keeps going. Seeded,
//! so CI is deterministic.

use ipmc_plant::Plant;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use pso::{Fitness, Recorder};
use scenarios::{
    Action, ClosedLoop, ContinuousPlant, Controller, Criterion, Divergence, IsmcRrcf, Metrics,
    Observation, Outcome, Sample, Scenario, ScenarioError, Signal, SimulationConfig, TruePlant,
    TuningFitness,
};

/// Cases of the gain fuzz; `docs/RELIABILITY.md` counts them.
pub(crate) const CASES: u32 = 256;

/// The PSO box of SPEC §5, in the order k, ξ, μ, c, δ.
const BOX: [(f64, f64); 5] = [
    (1.0, 60.0),
    (1.0, 100.0),
    (0.01, 1.0),
    (0.1, 20.0),
    (0.001, 0.01),
];

/// The scalar metrics of a run: ISE, IAE, ITAE, ITSE, control variation, peak control.
pub(crate) fn scalar_metrics(m: &Metrics) -> [f64; 6] {
    [
        m.ise,
        m.iae,
        m.itae,
        m.itse,
        m.control_variation,
        m.peak_control,
    ]
}

fn finite_metrics(m: &Metrics) -> bool {
    scalar_metrics(m).iter().all(|v| v.is_finite() && *v >= 0.0)
}

fn no_nan_metric(m: &Metrics) -> bool {
    scalar_metrics(m)
        .iter()
        .chain(m.disturbance_peaks.iter().map(|p| &p.peak_error))
        .all(|v| !v.is_nan())
}

/// One gain: inside its PSO range, up to ten times beyond either end, or log-uniform over
/// 10⁻⁶ … 10⁶ (all positive, so the gains are valid and the run happens).
fn gain(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => lo..hi,
        2 => (lo / 10.0)..(hi * 10.0),
        1 => (-6.0..6.0_f64).prop_map(|e| 10_f64.powf(e)),
    ]
}

fn gains() -> impl Strategy<Value = [f64; 5]> {
    (
        gain(BOX[0].0, BOX[0].1),
        gain(BOX[1].0, BOX[1].1),
        gain(BOX[2].0, BOX[2].1),
        gain(BOX[3].0, BOX[3].1),
        gain(BOX[4].0, BOX[4].1),
    )
        .prop_map(|(k, xi, mu, c, delta)| [k, xi, mu, c, delta])
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: CASES,
        rng_seed: RngSeed::Fixed(0x1550_0007),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// 2 s of the paper's scenario (nominal or disturbed, sat or sign switching): never a
    /// panic, never a NaN metric; completed with finite metrics, or diverged with a reason at
    /// a time inside the horizon and the metrics of the periods simulated before.
    #[test]
    fn random_ismc_gains_complete_or_diverge_with_a_reason(
        g in gains(),
        disturbed in any::<bool>(),
        sign in any::<bool>(),
    ) {
        let mut scenario = Scenario::paper();
        scenario.simulation.horizon = 2.0;
        scenario.disturbed = disturbed;
        if sign {
            scenario.controller.switching = Some(scenarios::SwitchingKind::Sign);
            scenario.controller.boundary_layer = None;
        }
        let run = scenario.evaluator().unwrap().evaluate(&g, None).unwrap();
        prop_assert!(no_nan_metric(&run.metrics), "{:?}: {:?}", g, run.metrics);
        match &run.outcome {
            Outcome::Completed => {
                prop_assert_eq!(run.metrics.periods, 2000);
                prop_assert!(finite_metrics(&run.metrics), "{:?}: {:?}", g, run.metrics);
            }
            Outcome::Diverged { t, reason } => {
                prop_assert!((0.0..=2.0).contains(t), "t = {}", t);
                prop_assert!(run.metrics.periods < 2000);
                prop_assert!(!reason.to_string().is_empty());
                let known = matches!(
                    reason,
                    Divergence::State(_) | Divergence::Control { .. } | Divergence::Controller(_)
                );
                prop_assert!(known, "{:?}", reason);
            }
            other => prop_assert!(false, "{:?}", other),
        }
    }
}

#[test]
fn gains_in_the_pso_box_can_diverge_and_say_where() {
    // The corner k = 60, ξ = 100, μ = 1 with the smallest c = 0.1 and δ = 0.001: u overshoots
    // so far in the first period that the state leaves x ≥ 0 in the second.
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = 2.0;
    let run = scenario
        .evaluator()
        .unwrap()
        .evaluate(&[60.0, 100.0, 1.0, 0.1, 0.001], None)
        .unwrap();
    let Outcome::Diverged { t, reason } = &run.outcome else {
        panic!("expected a divergence, got {:?}", run.outcome)
    };
    approx::assert_relative_eq!(*t, 0.002, max_relative = 1e-12);
    assert!(matches!(reason, Divergence::State(_)), "{reason:?}");
    assert!(
        reason
            .to_string()
            .contains("is outside the model's domain (x must be finite and >= 0)"),
        "{reason}"
    );
    // The metrics cover the two periods simulated before, and are finite.
    assert_eq!(run.metrics.periods, 2);
    assert!(finite_metrics(&run.metrics));
}

/// r(t) = 0.2 until `at`, then `value`.
struct BreaksAt {
    at: f64,
    value: f64,
}

impl Signal for BreaksAt {
    fn value(&self, t: f64) -> f64 {
        if t < self.at { 0.2 } else { self.value }
    }
}

struct Zero;

impl Signal for Zero {
    fn value(&self, _t: f64) -> f64 {
        0.0
    }
}

fn grid() -> SimulationConfig {
    SimulationConfig {
        ts: 1e-3,
        horizon: 0.05,
        substeps: 1,
    }
}

#[test]
fn a_reference_that_turns_non_finite_ends_the_run_at_that_period() {
    let plant = Plant::default();
    for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let reference = BreaksAt { at: 0.0105, value };
        let cl = ClosedLoop::new(TruePlant::exact(plant), reference, Zero, grid()).unwrap();
        let run = cl.evaluate(&mut IsmcRrcf::paper(plant), None);
        match &run.outcome {
            Outcome::Diverged {
                t,
                reason: reason @ Divergence::Reference { value: v },
            } => {
                approx::assert_relative_eq!(*t, 0.011, max_relative = 1e-12);
                assert_eq!(v.to_bits(), value.to_bits());
                assert_eq!(
                    reason.to_string(),
                    format!("reference r = {value} is not finite")
                );
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(run.metrics.periods, 11);
        assert!(finite_metrics(&run.metrics));
    }
}

#[test]
fn a_disturbance_that_turns_non_finite_ends_the_run_in_that_step() {
    let plant = Plant::default();
    // d is evaluated at t, t + h/2 and t + h: it breaks inside the period that starts at 0.02.
    let disturbance = BreaksAt {
        at: 0.0205,
        value: f64::NAN,
    };
    let reference = BreaksAt {
        at: f64::INFINITY,
        value: 0.0,
    };
    let cl = ClosedLoop::new(TruePlant::exact(plant), reference, disturbance, grid()).unwrap();
    let run = cl.evaluate(&mut IsmcRrcf::paper(plant), None);
    match &run.outcome {
        Outcome::Diverged {
            t,
            reason: reason @ Divergence::Disturbance { value },
        } => {
            approx::assert_relative_eq!(*t, 0.021, max_relative = 1e-12);
            assert!(value.is_nan());
            assert_eq!(reason.to_string(), "disturbance d = NaN is not finite");
        }
        other => panic!("{other:?}"),
    }
    // Periods 0 … 20 were controlled; the state of period 20 could not be advanced.
    assert_eq!(run.metrics.periods, 21);
    assert!(finite_metrics(&run.metrics));
}

#[test]
fn a_diverged_candidate_costs_infinity_and_the_swarm_keeps_going() {
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = 0.5;
    // The fitness reports the divergence as a typed error, which the swarm ranks as +∞.
    let fitness = TuningFitness::new(scenario.evaluator().unwrap(), Criterion::Ise);
    let e = fitness.cost(&[60.0, 100.0, 1.0, 0.1, 0.001]).unwrap_err();
    assert!(matches!(e, ScenarioError::Diverged { t, .. } if (t - 0.002).abs() < 1e-12));
    assert!(
        e.to_string()
            .starts_with("the closed loop diverged at t = 0.002 s: IPMC state x = "),
        "{e}"
    );
    // A swarm over the PSO box widened tenfold and with c ≤ 1, where many candidates diverge:
    // every generation still runs, each failure is counted, and the best is the finite cost of
    // a run that completed.
    let wide = [
        (1.0, 600.0),
        (1.0, 1000.0),
        (0.01, 10.0),
        (0.01, 1.0),
        (0.001, 0.1),
    ];
    let config = pso::Config::builder(wide)
        .swarm_size(8)
        .max_generations(4)
        .seed(7)
        .build()
        .unwrap();
    let mut history = Recorder::new();
    let result = pso::Pso::new(config).run(&fitness, &mut history).unwrap();
    assert!(
        result.failed_evaluations > 0,
        "no candidate diverged: {result:?}"
    );
    assert!(result.failed_evaluations < result.evaluations);
    assert_eq!(result.generations, 4);
    assert_eq!(result.evaluations, 8 * 5);
    let per_generation: usize = history.records().iter().map(|r| r.failed).sum();
    assert_eq!(per_generation, result.failed_evaluations);
    assert!(result.best_fitness.is_finite());
    let best = scenario
        .evaluator()
        .unwrap()
        .evaluate(&result.best_position, None)
        .unwrap();
    assert!(best.outcome.is_completed());
    assert_eq!(best.metrics.ise, result.best_fitness);
}

/// A user's plant, ẋ₀ = u − x₀ with a clock ẋ₁ = 1, whose output y = x₀ turns NaN once the
/// clock reaches `breaks_at`, while its state stays finite.
struct OutputBreaksAt {
    breaks_at: f64,
}

impl ContinuousPlant for OutputBreaksAt {
    type State = [f64; 2];
    type Point = ();

    fn initial_state(&self) -> [f64; 2] {
        [0.0, 0.0]
    }

    fn point(&self, _x: &[f64; 2]) {}

    fn output(&self, x: &[f64; 2], (): &()) -> f64 {
        if x[1] < self.breaks_at {
            x[0]
        } else {
            f64::NAN
        }
    }

    fn rhs(&self, x: &[f64; 2], (): &(), u: f64, _d: f64) -> [f64; 2] {
        [u - x[0], 1.0]
    }
}

/// u = 2·(r − y), counting its calls; it fails the test if it ever sees a non-finite output.
struct Proportional {
    calls: usize,
}

impl Controller<[f64; 2]> for Proportional {
    fn reset(&mut self, _ts: f64) {
        self.calls = 0;
    }

    fn control(&mut self, obs: &Observation<[f64; 2]>) -> Result<Action, Divergence> {
        assert!(
            obs.output.is_finite(),
            "the controller saw y = {}",
            obs.output
        );
        self.calls += 1;
        Ok(Action {
            u: 2.0 * (obs.reference - obs.output),
            surface: None,
        })
    }
}

#[test]
fn a_plant_output_that_turns_non_finite_ends_the_run_before_the_controller_sees_it() {
    // The clock passes 0.0105 between t = 0.010 and t = 0.011: y_11 is NaN.
    let plant = OutputBreaksAt { breaks_at: 0.0105 };
    let reference = BreaksAt {
        at: f64::INFINITY,
        value: 0.0,
    };
    let cl = ClosedLoop::new(plant, reference, Zero, grid()).unwrap();
    let mut controller = Proportional { calls: 0 };
    let mut samples: Vec<Sample<[f64; 2]>> = Vec::new();
    let run = cl.run(&mut controller, None, &mut samples);
    match &run.outcome {
        Outcome::Diverged {
            t,
            reason: reason @ Divergence::NonFiniteOutput { value },
        } => {
            approx::assert_relative_eq!(*t, 0.011, max_relative = 1e-12);
            assert!(value.is_nan());
            assert!(
                reason
                    .to_string()
                    .starts_with("plant output y = NaN is not finite; "),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Periods 0 … 10 were controlled and counted, and only they.
    assert_eq!(controller.calls, 11);
    assert_eq!(samples.len(), 11);
    assert_eq!(run.metrics.periods, 11);
    assert!(finite_metrics(&run.metrics));
    assert!(run.metrics.ise > 0.0);
    // The metrics are those of the same loop whose output never breaks, cut at period 11.
    let whole = ClosedLoop::new(
        OutputBreaksAt {
            breaks_at: f64::INFINITY,
        },
        BreaksAt {
            at: f64::INFINITY,
            value: 0.0,
        },
        Zero,
        SimulationConfig {
            horizon: 0.011,
            ..grid()
        },
    )
    .unwrap()
    .evaluate(&mut Proportional { calls: 0 }, None);
    assert_eq!(whole.outcome, Outcome::Completed);
    assert_eq!(
        scalar_metrics(&whole.metrics).map(f64::to_bits),
        scalar_metrics(&run.metrics).map(f64::to_bits)
    );
}
