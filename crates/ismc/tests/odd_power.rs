//! [`OddPower::apply`] through the public API, against libm's `powf`: the accuracy contract over
//! every normal magnitude, exact odd symmetry, and monotonicity between neighbouring doubles.
//! Seeded, so CI is deterministic.

use ismc::OddPower;
use proptest::prelude::*;

fn config() -> ProptestConfig {
    crate::fuzz::seeded(4096, 57)
}

/// The paper's 5/7 and other odd pairs, from p/q ≈ 0.01 to p/q ≈ 0.98.
fn power() -> impl Strategy<Value = OddPower> {
    prop::sample::select(vec![(5, 7), (1, 3), (3, 5), (7, 9), (1, 99), (99, 101)])
        .prop_map(|(p, q)| OddPower::new(p, q).unwrap())
}

/// A normal f64 of either sign, uniform over its bit patterns (2⁻¹⁰²² … 2¹⁰²⁴).
fn normal() -> impl Strategy<Value = f64> {
    (
        f64::MIN_POSITIVE.to_bits()..=f64::MAX.to_bits(),
        any::<bool>(),
    )
        .prop_map(|(bits, negative)| {
            let s = f64::from_bits(bits);
            if negative { -s } else { s }
        })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn within_1e_15_of_powf(power in power(), s in normal()) {
        let exponent = f64::from(power.p()) / f64::from(power.q());
        let reference = s.abs().powf(exponent).copysign(s);
        let error = ((power.apply(s) - reference) / reference).abs();
        prop_assert!(error <= 1e-15, "{s:e}: relative error {error:e}");
    }

    #[test]
    fn odd_and_monotone(power in power(), s in normal()) {
        prop_assert_eq!(power.apply(-s).to_bits(), (-power.apply(s)).to_bits());
        prop_assert!(power.apply(s) <= power.apply(s.next_up()));
    }
}
