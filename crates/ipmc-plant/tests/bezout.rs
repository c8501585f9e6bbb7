//! A∘N + B∘D = I (SPEC §2) on random smooth positive quasi-states.

use ipmc_plant::{Denominator, InputController, Numerator, OutputController, Plant};
use operator::{BezoutCheck, Identity, check_bezout};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

use crate::quasi_state;

fn bezout(w: &operator::Signal<f64>) -> BezoutCheck<f64> {
    let plant = Plant::default();
    check_bezout(
        &OutputController::new(plant),
        &Numerator::new(plant),
        &InputController::new(plant),
        &Denominator::new(plant),
        &Identity,
        std::slice::from_ref(w),
    )
    .unwrap()
}

/// Offset ≥ the sum of the amplitudes (plus a margin ≥ 0), so w ≥ 0 everywhere.
fn modes_and_offset() -> impl Strategy<Value = (f64, Vec<(f64, f64, f64)>)> {
    (
        0.0_f64..10.0,
        prop::collection::vec((0.0_f64..2.0, 0.2_f64..4.0, 0.0_f64..6.3), 1..4),
    )
        .prop_map(|(margin, modes)| {
            let offset = margin + modes.iter().map(|m| m.0).sum::<f64>();
            (offset, modes)
        })
}

proptest! {
    // Seeded, so a failure reproduces on every run and needs no persistence file.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(20_230_816),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn bezout_holds_exactly_with_exact_derivatives((offset, modes) in modes_and_offset()) {
        let w = quasi_state(offset, &modes, 201, 0.01, true).unwrap();
        let check = bezout(&w);
        prop_assert!(check.relative <= 1e-9, "{:?}", check);
    }

    #[test]
    fn bezout_error_with_finite_differences_is_second_order(
        (offset, modes) in modes_and_offset()
    ) {
        // The same 2 s span at steps h and h/2.
        let coarse = bezout(&quasi_state(offset, &modes, 101, 0.02, false).unwrap());
        let fine = bezout(&quasi_state(offset, &modes, 201, 0.01, false).unwrap());
        let ratio = coarse.absolute / fine.absolute;
        prop_assert!((3.5..4.5).contains(&ratio), "ratio {} ({:?}, {:?})", ratio, coarse, fine);
    }
}

/// The residuals quoted in docs/MODEL.md, on one fixed quasi-state through 0.
#[test]
fn bezout_residuals_on_a_reference_quasi_state() {
    // w = 3.5 + 3·sin(t) + 0.5·sin(3t + 1) comes close to 0.
    let modes = [(3.0, 1.0, 0.0), (0.5, 3.0, 1.0)];
    let exact = bezout(&quasi_state(3.5, &modes, 1001, 0.01, true).unwrap());
    let fd_h = bezout(&quasi_state(3.5, &modes, 1001, 0.01, false).unwrap());
    let fd_h2 = bezout(&quasi_state(3.5, &modes, 2001, 0.005, false).unwrap());
    println!(
        "Bezout residual sup|A(N(w)) + B(D(w)) - w| / sup|w|: exact derivatives {:.3e}, \
         finite differences h = 0.01: {:.3e}, h = 0.005: {:.3e} (ratio {:.3})",
        exact.relative,
        fd_h.relative,
        fd_h2.relative,
        fd_h.absolute / fd_h2.absolute
    );
    assert!(exact.relative < 1e-12);
    assert!(fd_h.relative > 1e-7 && fd_h.relative < 1e-3);
    let ratio = fd_h.absolute / fd_h2.absolute;
    assert!((3.8..4.2).contains(&ratio), "{ratio}");
}
