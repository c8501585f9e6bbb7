//! The sign of Eq. (16): the paper prints `(x − a·u)`, SPEC §1 uses `(a·u − x)`.

use ipmc_plant::{Denominator, InputController, Numerator, OutputController, Plant};
use operator::{Identity, Norm, Operator, Signal, WholeSignal, check_bezout};

use crate::quasi_state;

/// The right factorization's D for the dynamics `rhs`: the input u that makes ẋ = ẇ at x = w,
/// solved from `rhs` itself (it is affine in u).
fn inverse_of(rhs: impl Fn(f64, f64) -> f64) -> impl Operator<f64> {
    WholeSignal::new(move |w: &Signal<f64>| {
        let u = w.values().iter().zip(w.derivative()).map(|(&x, dx)| {
            let (at_0, at_1) = (rhs(x, 0.0), rhs(x, 1.0));
            (dx - at_0) / (at_1 - at_0)
        });
        Signal::new(u.collect(), w.step())
    })
}

/// Classical RK4 with u = 0 for `seconds`, step 1 ms.
fn open_loop(rhs: impl Fn(f64, f64) -> f64, x0: f64, seconds: f64) -> f64 {
    let h = 1e-3;
    let f = |x: f64| rhs(x, 0.0);
    let mut x = x0;
    for _ in 0..(seconds / h).round() as usize {
        let k1 = f(x);
        let k2 = f(x + 0.5 * h * k1);
        let k3 = f(x + 0.5 * h * k2);
        let k4 = f(x + h * k3);
        x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    x
}

#[test]
fn printed_sign_breaks_bezout_and_stability() {
    let plant = Plant::default();
    // Eq. (16) exactly as printed: ẋ = K(x)·(x − a·u).
    let printed = |x: f64, u: f64| plant.gain_k(x) * (x - plant.a() * u);
    // SPEC §1: ẋ = K(x)·(a·u − x).
    let spec = |x: f64, u: f64| plant.rhs(x, u, 0.0);

    let w = quasi_state(3.5, &[(3.0, 1.0, 0.0), (0.5, 3.0, 1.0)], 1001, 0.01, true).unwrap();
    let dw = w.exact_derivative().unwrap();
    let sup_dw = Norm::Sup.of(&Signal::new(dw.to_vec(), w.step()).unwrap());

    // 1. Eq. (18)'s D inverts SPEC's dynamics, not the printed ones (there ẋ = −ẇ).
    let u = Denominator::new(plant).apply(&w).unwrap();
    let mismatch = |rhs: &dyn Fn(f64, f64) -> f64| {
        w.values()
            .iter()
            .zip(u.values())
            .zip(dw)
            .map(|((&x, &u), &dx)| (rhs(x, u) - dx).abs())
            .fold(0.0, f64::max)
            / sup_dw
    };
    let (spec_mismatch, printed_mismatch) = (mismatch(&spec), mismatch(&printed));
    println!(
        "sup|xdot(w, D(w)) - wdot| / sup|wdot|: SPEC sign {spec_mismatch:.3e}, printed sign {printed_mismatch:.3}"
    );
    assert!(spec_mismatch < 1e-12);
    assert!((printed_mismatch - 2.0).abs() < 1e-9);

    // 2. With A (20) and B (21), the identity A∘N + B∘D = I holds for the D that inverts
    //    SPEC's dynamics and fails for the D that inverts the printed ones.
    let (a, n, b) = (
        OutputController::new(plant),
        Numerator::new(plant),
        InputController::new(plant),
    );
    let signals = [w.clone()];
    let holds = check_bezout(&a, &n, &b, &inverse_of(spec), &Identity, &signals).unwrap();
    let fails = check_bezout(&a, &n, &b, &inverse_of(printed), &Identity, &signals).unwrap();
    println!(
        "Bezout residual (relative, sup): SPEC sign {:.3e}, printed sign {:.3}",
        holds.relative, fails.relative
    );
    assert!(holds.relative < 1e-9);
    assert!(fails.relative > 0.5, "{fails:?}");

    // 3. Open loop, u = 0, from x = 0.1: the printed plant runs away, SPEC's relaxes to 0.
    assert!(printed(0.1, 0.0) > 0.0 && spec(0.1, 0.0) < 0.0);
    let (away, back) = (open_loop(printed, 0.1, 2.0), open_loop(spec, 0.1, 2.0));
    println!("x(2 s) from x(0) = 0.1, u = 0: printed sign {away:.4}, SPEC sign {back:.4}");
    assert!(away > 0.4, "{away}");
    assert!(back < 0.03, "{back}");
    // Around the equilibrium x* = a·u of a constant input, ∂ẋ/∂x = ±K(x*): unstable when printed.
    let u_eq = 2.0 / plant.a();
    assert!(printed(2.01, u_eq) > 0.0 && spec(2.01, u_eq) < 0.0);
}
