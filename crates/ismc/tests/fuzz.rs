//! Fuzzing of the public constructors, the control laws and the Eq. (9) bound:
//! random, extreme and non-finite values never panic, and every result is either valid or the
//! typed error for the first thing wrong. Seeded, so CI is deterministic.

use ismc::{
    FirstOrderIsmc, IsmcError, IsmcGains, OddPower, ReachingGains, ReachingLaw, SlidingSurface,
    Switching, reaching_time_bound,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// Cases per property; `docs/RELIABILITY.md` counts them.
pub(crate) const CASES: u32 = 512;

fn config() -> ProptestConfig {
    seeded(CASES, 0x1550_0007)
}

/// `cases` cases from the fixed seed `seed`, no persistence file: the same cases on every run
/// (this binary's proptest modules share it).
pub(crate) fn seeded(cases: u32, seed: u64) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Any float (NaN, ±∞, subnormals), the float limits, or a moderate value.
fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::num::f64::ANY,
        prop::sample::select(vec![
            0.0,
            -0.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-300,
            1e300,
        ]),
        -100.0..100.0_f64,
    ]
}

fn non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// A gain within the PSO bounds of SPEC §5 or up to ten times beyond them (and 0).
fn pso_gains() -> impl Strategy<Value = IsmcGains> {
    (
        prop_oneof![1.0..60.0_f64, 0.0..600.0],
        prop_oneof![1.0..100.0_f64, 0.0..1000.0],
        prop_oneof![0.01..1.0_f64, 0.0..10.0],
        prop_oneof![0.1..20.0_f64, 0.01..200.0],
        prop_oneof![0.001..0.01_f64, 0.0..0.1],
    )
        .prop_map(|(k, xi, mu, c, delta)| IsmcGains::new(k, xi, mu, c, delta).unwrap())
}

proptest! {
    #![proptest_config(config())]

    /// IsmcGains::from_slice: Ok exactly for five valid values; otherwise the count, or the
    /// first invalid gain in the order k, ξ, μ, c, δ.
    #[test]
    fn gains_are_valid_or_name_the_first_fault(g in prop::collection::vec(float(), 0..7)) {
        let names = ["reaching_gain", "switching_gain", "terminal_gain", "surface_gain", "integral_gain"];
        let result = IsmcGains::from_slice(&g);
        if g.len() != 5 {
            prop_assert_eq!(result, Err(IsmcError::WrongGainCount { expected: 5, got: g.len() }));
            return Ok(());
        }
        let first_bad = g.iter().enumerate().position(|(i, &v)| {
            if i == 3 { !positive(v) } else { !non_negative(v) }
        });
        match (result, first_bad) {
            (Ok(gains), None) => prop_assert_eq!(gains.to_array().to_vec(), g),
            (Err(IsmcError::InvalidSurfaceGain(v)), Some(3)) => {
                prop_assert_eq!(v.to_bits(), g[3].to_bits());
            }
            (Err(IsmcError::InvalidGain { name, value }), Some(i)) => {
                prop_assert_eq!(name, names[i]);
                prop_assert_eq!(value.to_bits(), g[i].to_bits());
            }
            (result, bad) => prop_assert!(false, "{:?} with first bad gain {:?}", result, bad),
        }
    }

    /// Switching, OddPower and ReachingLaw constructors over any widths, exponents and gains.
    #[test]
    fn switching_power_and_reaching_law_constructors(
        width in float(),
        p in prop_oneof![0_u32..12, any::<u32>()],
        q in prop_oneof![0_u32..12, any::<u32>()],
        k in float(), xi in float(), mu in float(),
        s in float(),
    ) {
        for result in [Switching::saturation(width), Switching::tanh(width)] {
            match result {
                Ok(sw) => {
                    prop_assert!(positive(width));
                    let v = sw.apply(s);
                    prop_assert!(s.is_nan() || (-1.0..=1.0).contains(&v), "sw({}) = {}", s, v);
                }
                Err(e) => {
                    let is_layer = matches!(e, IsmcError::InvalidBoundaryLayer(v) if v.to_bits() == width.to_bits());
                    prop_assert!(!positive(width) && is_layer);
                }
            }
        }
        let valid_exponent = p > 0 && p < q && p % 2 == 1 && q % 2 == 1;
        match OddPower::new(p, q) {
            Ok(power) => {
                prop_assert!(valid_exponent);
                let v = power.apply(s);
                prop_assert!(s.is_nan() || v.is_nan() == s.is_nan());
                prop_assert!(!s.is_finite() || v.is_finite());
            }
            Err(e) => {
                prop_assert!(!valid_exponent);
                prop_assert_eq!(e, IsmcError::InvalidExponent { p, q });
            }
        }
        let law = ReachingGains::new(k, xi, mu)
            .map(|gains| ReachingLaw::new(gains, Switching::Sign, OddPower::PAPER));
        let first_bad = [("reaching_gain", k), ("switching_gain", xi), ("terminal_gain", mu)]
            .into_iter()
            .find(|(_, v)| !non_negative(*v));
        match (law, first_bad) {
            (Ok(law), None) => prop_assert_eq!((law.reaching_gain(), law.switching_gain(), law.terminal_gain()), (k, xi, mu)),
            (Err(IsmcError::InvalidGain { name, .. }), Some((bad, _))) => prop_assert_eq!(name, bad),
            (result, bad) => prop_assert!(false, "{:?} with {:?}", result, bad),
        }
    }

    /// SlidingSurface::new for n = 3: never panics, refuses non-finite values first, and
    /// accepts exactly the Hurwitz cases (unless the coefficients span too many orders of
    /// magnitude to be judged, which is its own error): for δ = 0 the polynomial λ² + c₂λ + c₁,
    /// Hurwitz iff c₁, c₂ > 0; for δ > 0 the sliding dynamics λ³ + c₂λ² + c₁λ + δ, Hurwitz iff
    /// c₁, c₂ > 0 and c₁c₂ > δ.
    #[test]
    fn surfaces_are_hurwitz_exactly_when_accepted(
        c1 in float(),
        c2 in float(),
        delta in prop_oneof![float(), Just(0.0), 0.0..10.0_f64],
    ) {
        let result = SlidingSurface::<3>::new(&[c1, c2], delta);
        let hurwitz = c1 > 0.0 && c2 > 0.0 && (delta == 0.0 || c1 * c2 > delta);
        if !c1.is_finite() || !c2.is_finite() {
            let index = if c1.is_finite() { 2 } else { 1 };
            let is_coefficient = matches!(result, Err(IsmcError::InvalidSurfaceCoefficient { index: i, .. }) if i == index);
            prop_assert!(is_coefficient, "{:?}", result);
        } else if !non_negative(delta) {
            let is_gain = matches!(result, Err(IsmcError::InvalidGain { name: "integral_gain", .. }));
            prop_assert!(is_gain, "{:?}", result);
        } else {
            match result {
                Ok(surface) => {
                    prop_assert!(hurwitz, "accepted {} {}", c1, c2);
                    prop_assert_eq!(surface.coefficients(), &[c1, c2]);
                }
                Err(IsmcError::NotHurwitz { re, .. }) => {
                    prop_assert!(!hurwitz && delta == 0.0, "refused {} {}", c1, c2);
                    prop_assert!(!re.is_nan());
                }
                Err(IsmcError::SlidingDynamicsNotHurwitz { re, .. }) => {
                    prop_assert!(!hurwitz && delta > 0.0, "refused {} {} {}", c1, c2, delta);
                    prop_assert!(!re.is_nan());
                }
                Err(IsmcError::RootsNotComputable(c)) => {
                    let expected = if delta == 0.0 { vec![c1, c2] } else { vec![delta, c1, c2] };
                    prop_assert_eq!(c, expected);
                }
                Err(other) => prop_assert!(false, "{:?}", other),
            }
        }
    }

    /// Same for n = 4, with random coefficients of any size: never panics, only typed errors.
    #[test]
    fn higher_order_surfaces_never_panic(c in prop::collection::vec(float(), 3)) {
        match SlidingSurface::<4>::new(&c, 0.0) {
            Ok(_) => prop_assert!(c.iter().all(|&v| positive(v))),
            Err(IsmcError::NotHurwitz { re, im, .. }) => prop_assert!(!re.is_nan() && !im.is_nan()),
            Err(IsmcError::InvalidSurfaceCoefficient { .. } | IsmcError::RootsNotComputable(_)) => {}
            Err(other) => prop_assert!(false, "{:?}", other),
        }
    }

    /// Eq. (9): valid inputs give a bound ≥ t₀ that is never NaN (finite, or +∞ when μ = 0 or
    /// the bound exceeds the float range); invalid inputs give the typed error.
    #[test]
    fn reaching_time_bound_is_never_nan(t0 in float(), s0 in float(), k in float(), mu in float()) {
        match reaching_time_bound(t0, s0, k, mu, OddPower::PAPER) {
            Ok(bound) => {
                prop_assert!(non_negative(k) && non_negative(mu) && t0.is_finite() && s0.is_finite());
                prop_assert!(!bound.is_nan(), "bound({}, {}, {}, {}) is NaN", t0, s0, k, mu);
                prop_assert!(bound >= t0);
            }
            Err(IsmcError::InvalidGain { .. }) => prop_assert!(!non_negative(k) || !non_negative(mu)),
            Err(IsmcError::NonFiniteBoundInput { .. }) => prop_assert!(!t0.is_finite() || !s0.is_finite()),
            Err(other) => prop_assert!(false, "{:?}", other),
        }
    }

    /// Eq. (23) with gains across and ten times beyond the PSO bounds, at states and errors of
    /// the IPMC's range: u is finite. With any inputs it never panics, u is finite whenever it
    /// is returned, and each error is the typed one for what was wrong: a zero or non-finite
    /// input gain, one below the threshold (subnormal c·L_g h, or u overflowing), a non-finite
    /// input, or a numerator that overflows from finite inputs.
    #[test]
    fn first_order_law_is_finite_on_the_pso_range(
        gains in pso_gains(),
        x in 0.0..100.0_f64,
        e1 in -5.0..5.0_f64,
        integral in -100.0..100.0_f64,
        any_lf in float(), any_lg in float(), any_e1 in float(), any_s in float(),
    ) {
        let (kappa, a) = (9.033_307_101, 40.017_054_12);
        for switching in [Switching::Sign, Switching::PAPER] {
            let law = FirstOrderIsmc::new(gains, switching, OddPower::PAPER);
            let s = law.surface(e1, integral);
            let u = law.control(-x / kappa, a / kappa, e1, s).unwrap();
            prop_assert!(u.is_finite(), "u = {} for {:?}", u, gains);
            let divisor = any_lg * gains.surface_gain;
            let inputs_finite = any_lf.is_finite() && any_e1.is_finite() && any_s.is_finite();
            match law.control(any_lf, any_lg, any_e1, any_s) {
                Ok(u) => {
                    prop_assert!(u.is_finite());
                    prop_assert!(divisor.is_finite() && divisor.abs() >= f64::MIN_POSITIVE);
                }
                Err(IsmcError::SingularInputGain(v)) => prop_assert_eq!(v.to_bits(), any_lg.to_bits()),
                Err(IsmcError::InputGainTooSmall { gain, threshold }) => {
                    prop_assert_eq!(gain.to_bits(), divisor.to_bits());
                    // Up to the rounding of |numerator|/f64::MAX.
                    prop_assert!(gain.abs() <= threshold * (1.0 + 1e-15));
                    prop_assert!(threshold >= f64::MIN_POSITIVE);
                    prop_assert!(gain.abs() < f64::MIN_POSITIVE || inputs_finite);
                }
                Err(IsmcError::NonFiniteInput { value, .. }) => {
                    prop_assert!(!value.is_finite() && !inputs_finite);
                }
                Err(IsmcError::NumeratorOverflow { .. }) => prop_assert!(inputs_finite),
                Err(other) => prop_assert!(false, "{:?}", other),
            }
        }
    }

    /// Eq. (23) through the one implementation (`FirstOrderIsmc`, a wrapper of `Ismc<1>`) equals
    /// the formula SPEC §3 writes, c·L_f h + δ·e₁ + k·s + ξ·sw(s) + μ·s^{p/q} over −c·L_g h
    /// summed in that order, bit for bit over the PSO range (the bound asserted is 1e-15).
    #[test]
    fn first_order_law_is_spec_eq_23_bit_for_bit(
        gains in pso_gains(),
        x in 0.0..100.0_f64,
        e1 in -5.0..5.0_f64,
        integral in -100.0..100.0_f64,
    ) {
        let (kappa, a) = (9.033_307_101, 40.017_054_12);
        let g = gains;
        for switching in [Switching::Sign, Switching::PAPER] {
            let law = FirstOrderIsmc::new(g, switching, OddPower::PAPER);
            let s = law.surface(e1, integral);
            let (lf, lg) = (-x / kappa, a / kappa);
            let spec = -(g.surface_gain * lf
                + g.integral_gain * e1
                + g.reaching_gain * s
                + g.switching_gain * switching.apply(s)
                + g.terminal_gain * OddPower::PAPER.apply(s))
                / (g.surface_gain * lg);
            let u = law.control(lf, lg, e1, s).unwrap();
            prop_assert!((u - spec).abs() <= 1e-15 * spec.abs());
            prop_assert_eq!(u.to_bits(), spec.to_bits());
        }
    }
}
