//! The robust condition ‖A∘(N+ΔN) − A∘N‖ < 1 (SPEC §2) and its norm dependence.

use ipmc_plant::{Numerator, NumeratorUncertainty, OutputController, Plant};
use operator::{
    Identity, LipschitzEstimator, Norm, OperatorError, RobustCheck, Signal, check_robust,
};

use crate::{quasi_state, spread};

/// Quasi-states offset + three sinusoids (amplitude ≤ 1, ω ≤ 5 rad/s) over 2 s, shifted so
/// that their minimum is a margin in [0, 2): many of them come close to w = 0, where the local
/// Lipschitz constant of A∘ΔN is largest.
fn slow_class(i: usize) -> Result<Signal<f64>, OperatorError> {
    let u = |k: usize| spread(7 * i + k);
    let modes: Vec<_> = (0..3)
        .map(|k| (u(3 * k), 5.0 * u(3 * k + 1), 6.3 * u(3 * k + 2)))
        .collect();
    let unshifted = quasi_state(0.0, &modes, 201, 0.01, true)?;
    let minimum = unshifted
        .values()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    quasi_state(2.0 * u(9) * u(9) - minimum, &modes, 201, 0.01, true)
}

/// Quasi-states offset + ε·sin(ωt) with ω = 200 rad/s, over 0.2 s.
fn fast_class(i: usize) -> Result<Signal<f64>, OperatorError> {
    let epsilon = 0.01 * (1.0 + spread(i));
    quasi_state(
        epsilon + 5.0 * spread(i + 1),
        &[(epsilon, 200.0, 6.3 * spread(i + 2))],
        201,
        1e-3,
        true,
    )
}

fn robust(
    input: Norm,
    class: impl FnMut(usize) -> Result<Signal<f64>, OperatorError>,
) -> RobustCheck<f64> {
    let plant = Plant::default();
    check_robust(
        &OutputController::new(plant),
        &Numerator::new(plant),
        &NumeratorUncertainty::new(0.05).unwrap(),
        &Identity,
        &LipschitzEstimator::new(input, Norm::Sup),
        class,
    )
    .unwrap()
}

/// SPEC §2: about 0.18 with sup|w| + sup|ẇ| on the input. Quoted in docs/MODEL.md.
#[test]
fn robust_condition_holds_in_the_sobolev_norm() {
    let check = robust(Norm::SupWithDerivative, slow_class);
    let est = &check.lipschitz;
    println!(
        "robust condition, input norm {}, output norm {}: estimate {:.4} over {} pairs \
         ({} evaluations), worst pair from generator indices {:?}",
        est.input_norm,
        est.output_norm,
        est.estimate,
        est.pairs,
        est.evaluations,
        est.worst.generator_indices
    );
    assert!(check.below_one);
    // Linearizing, the constant over this class is at most
    // (κΔ/2)·max(sup 1/r(w), sup |ẇ|·r′(w)/r(w)²) with r = √G/G′ (docs/MODEL.md): about
    // κΔ/(2√2) ≈ 0.160 near w = 0, and below 0.19 for |ẇ| ≤ 15. The estimate is a lower bound.
    let near_zero = Plant::default().kappa() * 0.05 / (2.0 * std::f64::consts::SQRT_2);
    println!("local constant at w -> 0: kappa*Delta/(2*sqrt 2) = {near_zero:.4}");
    assert!(
        est.estimate > 0.12 && est.estimate < 0.19,
        "{}",
        est.estimate
    );
    // The second term's coefficient (κΔ/2)·r′/r², at its worst over w ∈ [0, 20].
    let r = ipmc_plant::model::sqrt_g_over_g_prime;
    let (worst_w, coefficient) = (1..2000)
        .map(|i| {
            let w = 0.01 * f64::from(i);
            let slope = (r(w + 1e-5) - r(w - 1e-5)) / 2e-5;
            (
                w,
                Plant::default().kappa() * 0.05 / 2.0 * slope / (r(w) * r(w)),
            )
        })
        .fold((0.0, 0.0), |best, c| if c.1 > best.1 { c } else { best });
    println!(
        "(kappa*Delta/2)*r'/r^2 is at most {coefficient:.4} (at w = {worst_w:.2}); it exceeds \
         kappa*Delta/(2*sqrt 2) for |wdot| > {:.1}",
        near_zero / coefficient
    );
    assert!(coefficient > 0.011 && coefficient < 0.013, "{coefficient}");
    // The worst pair is a real pair of distinct class members.
    assert!(est.worst.input_distance > 0.0);
}

/// SPEC §2: A∘ΔN differentiates, so in the sup norm high frequencies push the ratio past 1.
#[test]
fn robust_condition_fails_in_the_sup_norm_at_high_frequency() {
    let check = robust(Norm::Sup, fast_class);
    let est = &check.lipschitz;
    println!(
        "robust condition, input norm {}, output norm {}, omega = 200 rad/s: estimate {:.4} \
         over {} pairs",
        est.input_norm, est.output_norm, est.estimate, est.pairs
    );
    assert!(!check.below_one);
    assert!(est.estimate > 1.0);
}
