//! A plant defined here, outside the workspace, gets the whole toolkit with no registration:
//! the library's state-feedback ISMC (any relative degree) and PID, tuning (bit-identical on
//! one and two threads), robust tuning over a user-defined set, Monte Carlo whose shards merge
//! exactly, and typed failures.

use scenarios::{
    Affine, ClosedLoop, Experiment, Held, InputAffine, MonteCarlo, MonteCarloSummary, Objective,
    Pid, ScenarioError, Setup, Shard, SimulationConfig, Spread, StateIsmc, TuneSettings, Waveform,
    record_line, tune_experiment, tune_robust_experiment,
};

/// ẋ₁ = x₂, ẋ₂ = μ(1 − x₁²)x₂ − x₁ + u + d, y = x₁.
#[derive(Debug, Clone, Copy, PartialEq)]
struct VanDerPol {
    mu: f64,
}

impl InputAffine<2> for VanDerPol {
    type State = [f64; 2];
    fn initial_state(&self) -> [f64; 2] {
        [0.5, 0.0]
    }
    fn drift(&self, x: &[f64; 2]) -> [f64; 2] {
        [x[1], self.lie_f_n_h(x)]
    }
    fn input_field(&self, _: &[f64; 2]) -> [f64; 2] {
        [0.0, 1.0]
    }
    fn output_derivatives(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }
    fn lie_f_n_h(&self, x: &[f64; 2]) -> f64 {
        self.mu * (1.0 - x[0] * x[0]) * x[1] - x[0]
    }
    fn lie_g_lie_f_n_minus_1_h(&self, _: &[f64; 2]) -> f64 {
        1.0
    }
}

/// A nonlinear chain of relative degree 3: ẋ₁ = x₂, ẋ₂ = x₃, ẋ₃ = −x₁³ − x₂ + u + d, y = x₁.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Chain;

impl InputAffine<3> for Chain {
    type State = [f64; 3];
    fn initial_state(&self) -> [f64; 3] {
        [0.0; 3]
    }
    fn drift(&self, x: &[f64; 3]) -> [f64; 3] {
        [x[1], x[2], self.lie_f_n_h(x)]
    }
    fn input_field(&self, _: &[f64; 3]) -> [f64; 3] {
        [0.0, 0.0, 1.0]
    }
    fn output_derivatives(&self, x: &[f64; 3]) -> [f64; 3] {
        *x
    }
    fn lie_f_n_h(&self, x: &[f64; 3]) -> f64 {
        -x[0] * x[0] * x[0] - x[1]
    }
    fn lie_g_lie_f_n_minus_1_h(&self, _: &[f64; 3]) -> f64 {
        1.0
    }
}

fn grid(horizon: f64) -> SimulationConfig {
    SimulationConfig {
        ts: 1e-3,
        horizon,
        substeps: 1,
    }
}

type VdpSetup = Setup<
    Waveform,
    Waveform,
    Affine<VanDerPol, 2>,
    scenarios::IsmcDesign<Affine<VanDerPol, 2>, Held, 2>,
>;

/// The Van der Pol loop tracking a unit step, the ISMC on the nominal μ = 1.
fn vdp_setup(horizon: f64) -> VdpSetup {
    let plant = Affine(VanDerPol { mu: 1.0 });
    let closed_loop = ClosedLoop::new(
        plant,
        Waveform::step(1.0, 0.0),
        Waveform::default(),
        grid(horizon),
    )
    .unwrap();
    Setup::new(closed_loop, StateIsmc::design(plant, Held))
}

fn small() -> TuneSettings {
    TuneSettings {
        particles: 10,
        generations: 4,
        ..TuneSettings::default()
    }
}

fn on_threads<T: Send>(threads: usize, job: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(job)
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn a_user_plant_is_tuned_bit_identically_on_one_and_two_threads() {
    let setup = vdp_setup(2.0);
    let one = on_threads(1, || tune_experiment(&setup, &small(), &mut ()).unwrap());
    let two = on_threads(2, || tune_experiment(&setup, &small(), &mut ()).unwrap());
    assert_eq!(bits(&one.gains), bits(&two.gains));
    assert_eq!(one.fitness.to_bits(), two.fitness.to_bits());
    assert_eq!(one.evaluations, 50);
    assert_eq!(one.controller, None);
    assert_eq!(one.controller_name(), "custom");
    let names: Vec<&str> = one.bounds.iter().map(|b| b.name).collect();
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
    // The tuned gains reproduce their fitness, and the swarm improved on its box's centre.
    let run = setup.evaluate(&one.gains, None).unwrap();
    assert_eq!(run.metrics.ise.to_bits(), one.fitness.to_bits());
    let centre: Vec<f64> = one
        .bounds
        .iter()
        .map(|b| 0.5 * (b.lower + b.upper))
        .collect();
    assert!(one.fitness <= setup.evaluate(&centre, None).unwrap().metrics.ise);
}

#[test]
fn a_user_plant_is_tuned_robustly_over_its_own_set_the_same_on_one_and_two_threads() {
    let setup = vdp_setup(1.0);
    let mu = Spread::uniform(0.8, 1.2).unwrap();
    let family = setup
        .family(4, 9, |seed, i| Ok(Affine(VanDerPol { mu: mu.at(seed, i) })))
        .unwrap();
    let tuned = |threads| {
        on_threads(threads, || {
            tune_robust_experiment(
                setup.clone(),
                family.clone(),
                (Objective::Worst, 1.0),
                &small(),
                &mut (),
            )
            .unwrap()
        })
    };
    let (one, two) = (tuned(1), tuned(2));
    assert_eq!(bits(&one.tuning.gains), bits(&two.tuning.gains));
    let cost = one.cost.unwrap();
    assert_eq!(cost, two.cost.unwrap());
    assert_eq!(cost.samples.len(), 4);
    // The robust term is the worst sample, each sample a run of its own plant.
    let worst = cost
        .samples
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(cost.robust, worst);
    let first = family[0].evaluate(&one.tuning.gains, None).unwrap();
    assert_eq!(cost.samples[0].to_bits(), first.metrics.ise.to_bits());
    // The set is a pure function of (seed, index): drawing it again gives the same plants.
    assert_eq!(
        family[3].closed_loop().plant(),
        &Affine(VanDerPol { mu: mu.at(9, 3) })
    );
}

#[test]
fn monte_carlo_over_a_user_family_merges_its_shards_exactly() {
    let setup = vdp_setup(1.0);
    let mu = Spread::uniform(0.8, 1.2).unwrap();
    let draw = |seed, i| Ok(Affine(VanDerPol { mu: mu.at(seed, i) }));
    let gains = [20.0, 2.0, 1.0, 5.0, 5.0];
    let mc = MonteCarlo::over(setup.family(10, 3, draw).unwrap(), &gains, 3, "ismc").unwrap();
    let (records, summary) = on_threads(2, || mc.run_all().unwrap());
    assert_eq!(records.len(), 10);
    assert_eq!(summary.completion_rate, 1.0);
    assert_eq!(summary.run.controller, "ismc");
    let shards: Vec<String> = (0..2)
        .map(|i| {
            let range = Shard::new(i, 2).unwrap().range(10);
            mc.run(range)
                .unwrap()
                .iter()
                .map(|r| record_line(mc.run_info(), r).unwrap() + "\n")
                .collect()
        })
        .collect();
    let merged =
        MonteCarloSummary::merge([("a", shards[0].as_str()), ("b", shards[1].as_str())]).unwrap();
    assert_eq!(merged, summary);
    // Another family (another seed) has another fingerprint, so its shards never merge.
    let other = MonteCarlo::over(setup.family(10, 4, draw).unwrap(), &gains, 4, "ismc").unwrap();
    assert_ne!(other.run_info().fingerprint, mc.run_info().fingerprint);
}

#[test]
fn the_state_ismc_tracks_a_relative_degree_three_chain_with_its_integral() {
    let closed_loop = ClosedLoop::new(
        Affine(Chain),
        Waveform::step(0.5, 0.0),
        Waveform::default(),
        grid(20.0),
    )
    .unwrap();
    let setup = Setup::new(closed_loop, StateIsmc::design(Affine(Chain), Held));
    assert_eq!(setup.gains().len(), 6);
    assert_eq!(setup.gains()[3].name, "surface_gain_1");
    // k, ξ, μ, then c₁ = 11, c₂ = 6, δ = 6: on s = 0, e⃛ + 6ë + 11ė + 6e = 0 after
    // differentiation, poles −1, −2, −3.
    let mut samples = Vec::new();
    let run = setup
        .run(&[20.0, 1.0, 1.0, 11.0, 6.0, 6.0], &mut samples)
        .unwrap();
    assert!(run.outcome.is_completed(), "{:?}", run.outcome);
    let last = samples.last().unwrap();
    assert!(last.error.abs() < 1e-4, "e(20 s) = {}", last.error);
    // Five gains for a law of six is refused with the count, not run.
    assert!(matches!(
        setup.evaluate(&[1.0; 5], None),
        Err(ScenarioError::WrongGainCount {
            expected: 6,
            got: 5,
            ..
        })
    ));
}

#[test]
fn a_box_that_does_not_fit_the_design_is_refused_with_the_gain_names() {
    let setup = vdp_setup(1.0);
    let err = setup.clone().with_bounds(&[(0.0, 1.0); 4]).unwrap_err();
    assert!(matches!(err, ScenarioError::InvalidBounds(_)));
    assert!(
        err.to_string().contains("4 ranges given for 5 gains"),
        "{err}"
    );
    assert!(err.to_string().contains("integral_gain"), "{err}");
    let err = setup
        .clone()
        .with_bounds(&[(1.0, 2.0), (1.0, 2.0), (1.0, 2.0), (3.0, 2.0), (1.0, 2.0)])
        .unwrap_err();
    assert!(err.to_string().contains("surface_gain: [3, 2]"), "{err}");
    let narrowed = setup
        .with_bounds(&[(1.0, 2.0), (0.5, 1.0), (0.1, 0.2), (3.0, 4.0), (1.0, 2.0)])
        .unwrap();
    assert_eq!(narrowed.gains()[3].lower, 3.0);
    assert_eq!(narrowed.gains()[3].name, "surface_gain");
}

/// ẋ = a·x + b + u + d, y = x.
#[derive(Debug, Clone, Copy)]
struct Linear {
    a: f64,
    b: f64,
}

impl scenarios::ContinuousPlant for Linear {
    type State = f64;
    type Point = ();
    fn initial_state(&self) -> f64 {
        0.0
    }
    fn point(&self, _: &f64) {}
    fn output(&self, x: &f64, (): &()) -> f64 {
        *x
    }
    fn rhs(&self, x: &f64, (): &(), u: f64, d: f64) -> f64 {
        self.a * x + self.b + u + d
    }
}

/// ẋ = 10⁶·x + 1 + u: every run leaves the floats within a few periods.
const EXPLOSIVE: Linear = Linear { a: 1e6, b: 1.0 };

/// ẋ = −x + u.
const LAG: Linear = Linear { a: -1.0, b: 0.0 };

#[test]
fn a_user_tuning_in_which_every_evaluation_fails_is_an_error_counting_its_reasons() {
    let closed_loop = ClosedLoop::new(
        EXPLOSIVE,
        Waveform::step(1.0, 0.0),
        Waveform::default(),
        grid(1.0),
    )
    .unwrap();
    let setup = Setup::new(closed_loop, Pid::design());
    let err = tune_experiment(&setup, &small(), &mut ()).unwrap_err();
    let ScenarioError::EveryEvaluationFailed {
        evaluations,
        reason,
    } = &err
    else {
        panic!("expected EveryEvaluationFailed, got {err}");
    };
    assert_eq!(*evaluations, 50);
    assert!(
        reason.contains("the failures by reason: 50 × the closed loop diverged"),
        "{reason}"
    );
    assert!(reason.contains("is not finite"), "{reason}");
}

#[test]
fn the_ise_floor_of_a_first_order_user_plant_bounds_its_tuned_pid() {
    let loop_of = |limit: f64| {
        ClosedLoop::new(
            LAG,
            Waveform::step(0.5, 0.0),
            Waveform::default(),
            grid(3.0),
        )
        .unwrap()
        .with_actuator(scenarios::Actuator::symmetric(limit).unwrap())
        .unwrap()
    };
    // Unbounded enough: the greedy input lands on r one period after the step, so the floor
    // is Ts·r(0)² = 1e-3 · 0.25.
    let free = scenarios::ise_floor_of(&loop_of(1e9)).unwrap();
    assert!((free.ise - 2.5e-4).abs() < 1e-12, "{free:?}");
    assert_eq!(free.saturated_periods, 0);
    // |u| ≤ 1 cannot lift y to 0.5 in one period: the floor rises and saturates.
    let limited = scenarios::ise_floor_of(&loop_of(1.0)).unwrap();
    assert!(
        limited.ise > 10.0 * free.ise && limited.saturated_periods > 0,
        "{limited:?}"
    );
    let setup = Setup::new(loop_of(1.0), Pid::design());
    let tuned = tune_experiment(&setup, &small(), &mut ()).unwrap();
    assert!(
        tuned.fitness >= limited.ise,
        "{} < {limited:?}",
        tuned.fitness
    );
}

#[test]
fn a_constrained_user_tuning_holds_its_bound() {
    let closed_loop = ClosedLoop::new(
        LAG,
        Waveform::step(0.5, 0.0),
        Waveform::default(),
        grid(3.0),
    )
    .unwrap();
    let free = Setup::new(closed_loop, Pid::design());
    let unconstrained = tune_experiment(&free, &small(), &mut ()).unwrap();
    let peak = free
        .evaluate(&unconstrained.gains, None)
        .unwrap()
        .metrics
        .peak_control;
    // Half the peak the free tuning needs: the constrained tuning must find gains within it.
    let bound = 0.5 * peak;
    let constraints = scenarios::Constraints {
        peak_u: Some(bound),
        ..scenarios::Constraints::NONE
    };
    let setup = free.with_constraints(constraints);
    let tuned = tune_experiment(&setup, &small(), &mut ()).unwrap();
    assert!(tuned.feasible, "{tuned:?}");
    assert_eq!(tuned.constraint_values.len(), 1);
    let run = setup.evaluate(&tuned.gains, None).unwrap();
    assert!(
        run.metrics.peak_control <= bound,
        "{} > {bound}",
        run.metrics.peak_control
    );
    assert!(tuned.fitness >= unconstrained.fitness);
}

#[test]
fn the_library_ismc_on_a_limited_user_plant_does_not_wind_up_and_uses_the_sines_derivatives() {
    let plant = Affine(VanDerPol { mu: 1.0 });
    let sine = scenarios::Sine::new(0.0, 1.0, 1.0, 0.0).unwrap();
    // A matched disturbance of −3 on [5, 8) s holds the input on its +2 limit.
    let pulse = Waveform {
        pulses: vec![scenarios::Pulse {
            value: -3.0,
            start: 5.0,
            end: Some(8.0),
        }],
        ..Waveform::default()
    };
    let closed_loop = ClosedLoop::new(plant, sine, pulse, grid(30.0))
        .unwrap()
        .with_actuator(scenarios::Actuator::symmetric(2.0).unwrap())
        .unwrap();
    let design = StateIsmc::design(plant, sine);
    let on = max_error_last_10s(&Setup::new(closed_loop.clone(), design.clone()));
    let off = max_error_last_10s(&Setup::new(
        closed_loop.clone(),
        design.with_anti_windup(false),
    ));
    // The reference held between samples: the law misses the sine's derivatives.
    let held = max_error_last_10s(&Setup::new(closed_loop, StateIsmc::design(plant, Held)));
    // After the pulse the conditioned law settles back onto the sine; without anti-windup
    // the integral wound up on the limit and the loop never recovers (max |e| ≈ 2.7 over the
    // last 10 s); with the reference held, the law misses the sine's derivatives.
    assert!(on.1 < 1e-3, "anti-windup on: {on:?}");
    assert!(
        off.0 > on.0 && off.1 > 1000.0 * on.1,
        "anti-windup off: {off:?} against {on:?}"
    );
    assert!(
        held.1 > 1000.0 * on.1,
        "held reference: {held:?} against {on:?}"
    );
}

/// (max |e| over [8, 12) s, max |e| over the last 10 s) of a 30 s run of the tuned gains of
/// the example (k, ξ, μ, c, δ).
fn max_error_last_10s<G: scenarios::Design<[f64; 2]>>(
    setup: &Setup<scenarios::Sine, Waveform, Affine<VanDerPol, 2>, G>,
) -> (f64, f64) {
    let mut samples: Vec<scenarios::Sample<[f64; 2]>> = Vec::new();
    let run = setup
        .run(&[16.4, 20.0, 2.9, 2.4, 2.8], &mut samples)
        .unwrap();
    assert!(run.outcome.is_completed(), "{:?}", run.outcome);
    assert!(run.metrics.peak_control <= 2.0);
    let peak = |from: f64, to: f64| {
        samples
            .iter()
            .filter(|s| s.t >= from && s.t < to)
            .map(|s| s.error.abs())
            .fold(0.0, f64::max)
    };
    (peak(8.0, 12.0), peak(20.0, 30.0))
}
