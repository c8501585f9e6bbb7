//! Bad input gives a typed error that names the offending value and says how to fix it:
//! every gain by name, c = 0, the boundary layer, the exponent p/q, the surface
//! coefficients, the input gain L_g L_f^{n−1} h and the inputs of the Eq. (9) bound.
//! (Hurwitz verdicts and their roots are unit tests in `src/surface.rs`.)

use ismc::{
    FirstOrderIsmc, Ismc, IsmcError, IsmcGains, OddPower, ReachingGains, Reference, SlidingSurface,
    Switching, reaching_time_bound,
};

use crate::double_integrator::DoubleIntegrator;
use crate::reaching_law;

const NOT_NON_NEGATIVE: [f64; 5] = [-1e-300, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

#[test]
fn every_gain_is_validated_by_name() {
    let names = [
        (0, "reaching_gain"),
        (1, "switching_gain"),
        (2, "terminal_gain"),
        (4, "integral_gain"),
    ];
    for (i, name) in names {
        for bad in NOT_NON_NEGATIVE {
            let mut g = IsmcGains::PAPER.to_array();
            g[i] = bad;
            let e = IsmcGains::from_slice(&g).unwrap_err();
            assert!(
                matches!(e, IsmcError::InvalidGain { name: n, value } if n == name && same(value, bad)),
                "{name} = {bad}: {e:?}"
            );
            assert_eq!(
                e.to_string(),
                format!(
                    "gain `{name}` must be finite and >= 0, got {bad}; give a non-negative \
                     number"
                )
            );
        }
        // Zero is a valid value for these four gains.
        let mut g = IsmcGains::PAPER.to_array();
        g[i] = 0.0;
        assert!(IsmcGains::from_slice(&g).is_ok());
    }
    // The same gains through ReachingLaw::new and SlidingSurface::new.
    for bad in NOT_NON_NEGATIVE {
        let law = |k, xi, mu| ReachingGains::new(k, xi, mu);
        for (result, name) in [
            (law(bad, 1.0, 1.0), "reaching_gain"),
            (law(1.0, bad, 1.0), "switching_gain"),
            (law(1.0, 1.0, bad), "terminal_gain"),
        ] {
            assert!(matches!(result, Err(IsmcError::InvalidGain { name: n, .. }) if n == name));
        }
        assert!(matches!(
            SlidingSurface::<2>::new(&[1.0], bad),
            Err(IsmcError::InvalidGain {
                name: "integral_gain",
                ..
            })
        ));
    }
}

#[test]
fn surface_gain_zero_or_non_finite_is_refused() {
    for c in [0.0, -0.0, -0.34, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = IsmcGains::new(42.02, 90.68, 0.89, c, 0.0013).unwrap_err();
        assert!(matches!(e, IsmcError::InvalidSurfaceGain(v) if same(v, c)));
        assert_eq!(
            e.to_string(),
            format!(
                "surface gain `surface_gain` (c, Eq. 22) must be positive and finite, got {c}; \
                 the control law divides by c, so give a number > 0"
            )
        );
    }
}

#[test]
fn wrong_gain_counts_say_the_order() {
    for n in [0, 1, 4, 6, 10] {
        let e = IsmcGains::from_slice(&vec![1.0; n]).unwrap_err();
        assert_eq!(
            e,
            IsmcError::WrongGainCount {
                expected: 5,
                got: n
            }
        );
        assert!(e.to_string().contains("in the order k, ξ, μ, c, δ"));
    }
}

#[test]
fn boundary_layer_must_be_positive_and_finite() {
    for delta in [0.0, -0.0, -0.05, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for result in [Switching::saturation(delta), Switching::tanh(delta)] {
            let e = result.unwrap_err();
            assert!(matches!(e, IsmcError::InvalidBoundaryLayer(v) if same(v, delta)));
            assert_eq!(
                e.to_string(),
                format!(
                    "boundary layer thickness must be positive and finite, got {delta}; \
                     give a finite width Δ > 0 (sat(s/Δ) and tanh(s/Δ) divide s by it)"
                )
            );
        }
    }
    assert!(Switching::saturation(f64::MIN_POSITIVE).is_ok());
}

#[test]
fn exponents_must_be_odd_with_p_below_q() {
    // Not odd, p = 0, p = q, p > q, and the extremes of u32.
    for (p, q) in [
        (2, 7),
        (5, 6),
        (0, 7),
        (7, 7),
        (9, 7),
        (1, 1),
        (u32::MAX, u32::MAX),
        (1, u32::MAX - 1),
    ] {
        let e = OddPower::new(p, q).unwrap_err();
        assert_eq!(e, IsmcError::InvalidExponent { p, q });
        assert!(e.to_string().ends_with(
            "p and q must be odd positive integers with p < q, so that s^(p/q) is \
                     real and odd and the reaching time is finite"
        ));
    }
    assert!(OddPower::new(1, u32::MAX).is_ok());
}

#[test]
fn surface_coefficients_must_be_finite() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = SlidingSurface::<3>::new(&[bad, 1.0], 0.0).unwrap_err();
        assert!(
            matches!(e, IsmcError::InvalidSurfaceCoefficient { index: 1, value } if same(value, bad))
        );
        assert_eq!(
            e.to_string(),
            format!(
                "surface coefficient c_1 (Eq. 2) must be finite, got {bad}; choose finite \
                 coefficients whose polynomial is Hurwitz, e.g. those of (λ + 1)^(n-1)"
            )
        );
    }
}

#[test]
fn a_zero_or_non_finite_input_gain_is_reported_and_the_state_is_kept() {
    let law = reaching_law(1.0, 1.0, 1.0, Switching::Sign);
    let mut ismc = Ismc::new(SlidingSurface::new(&[2.0], 0.5).unwrap(), law);
    ismc.step(
        &DoubleIntegrator { input_gain: 1.0 },
        &[1.0, 0.0],
        &Reference::constant(0.0),
        0.01,
    )
    .unwrap();
    let integral = ismc.integral();
    for g in [0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let plant = DoubleIntegrator { input_gain: g };
        let e = ismc
            .step(&plant, &[1.0, 0.0], &Reference::constant(0.0), 0.01)
            .unwrap_err();
        assert!(matches!(e, IsmcError::SingularInputGain(v) if same(v, g)));
        assert_eq!(
            e.to_string(),
            format!(
                "input gain L_g L_f^(n-1) h = {g} is zero or not finite: the control law cannot \
                 be solved for u at this state (the plant is not of the declared relative \
                 degree here)"
            )
        );
        assert_eq!(ismc.integral(), integral);
    }
    // The first-order law of Eq. (23) checks c·L_g h the same way.
    let first = FirstOrderIsmc::new(IsmcGains::PAPER, Switching::Sign, OddPower::PAPER);
    assert!(matches!(
        first.control(0.0, f64::NEG_INFINITY, 0.1, 0.1),
        Err(IsmcError::SingularInputGain(v)) if v == f64::NEG_INFINITY
    ));
}

#[test]
fn bound_inputs_are_validated() {
    let p = OddPower::PAPER;
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (t0, s0, name) in [(bad, 0.068, "t0"), (0.0, bad, "s0")] {
            let e = reaching_time_bound(t0, s0, 42.02, 0.89, p).unwrap_err();
            assert!(
                matches!(e, IsmcError::NonFiniteBoundInput { name: n, value } if n == name && same(value, bad)),
                "{e:?}"
            );
            assert_eq!(
                e.to_string(),
                format!(
                    "the reaching-time bound of Eq. (9) needs a finite {name}, got {bad}; pass \
                     the initial time t0 and the sliding variable s0 = s(t0) of a run that has \
                     not diverged"
                )
            );
        }
        for (k, mu, name) in [(bad, 0.89, "reaching_gain"), (42.02, bad, "terminal_gain")] {
            assert!(matches!(
                reaching_time_bound(0.0, 0.068, k, mu, p),
                Err(IsmcError::InvalidGain { name: n, .. }) if n == name
            ));
        }
    }
    // The stateful law's bound validates the same inputs.
    let law = reaching_law(42.02, 90.68, 0.89, Switching::Sign);
    assert!(matches!(
        law.time_bound(0.0, f64::NAN),
        Err(IsmcError::NonFiniteBoundInput { name: "s0", .. })
    ));
}

#[test]
fn bound_stays_finite_when_its_logarithm_argument_overflows() {
    // k·s₀^{2/7}/μ = 10³⁰⁰·1/10⁻¹⁰ overflows; the bound is 3.5·ln(10³¹⁰)/10³⁰⁰, not +∞.
    let bound = reaching_time_bound(0.0, 1.0, 1e300, 1e-10, OddPower::PAPER).unwrap();
    approx::assert_relative_eq!(
        bound,
        3.5 * (310.0 * 10_f64.ln()) / 1e300,
        max_relative = 1e-12
    );
    // A subnormal k overflows q/(k(q−p)); the bound is the k → 0 limit q·s₀^{2/7}/((q−p)·μ) = 3.5
    // (it used to be ∞·0 = NaN when k·σ underflowed too).
    for k in [1e-320, 5e-324] {
        let bound = reaching_time_bound(0.0, 1.0, k, 1.0, OddPower::PAPER).unwrap();
        approx::assert_relative_eq!(bound, 3.5, max_relative = 1e-12);
    }
    let tiny = reaching_time_bound(0.0, 2.3e277, 8.2e-309, f64::MAX, OddPower::PAPER).unwrap();
    assert!(tiny.is_finite() && tiny > 0.0, "{tiny}");
    // μ = 0: no finite-time guarantee, +∞ by design (Eq. 9's limit), for −0.0 too (which
    // the gain check accepts; it used to give −∞ with k = 0 and NaN with k > 0).
    for mu in [0.0, -0.0] {
        for k in [0.0, 1.0, 1e300] {
            assert_eq!(
                reaching_time_bound(0.0, 1.0, k, mu, OddPower::PAPER),
                Ok(f64::INFINITY)
            );
        }
    }
}
