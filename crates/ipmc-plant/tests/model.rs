//! SPEC §1 model functions: finiteness and continuity near x = 0, K(0) in closed form, and the
//! closed-form Lie derivatives against the generic formulas N′(x)·f(x) and N′(x)·g(x).
//! (The spot values of SPEC §1 are unit tests in `src/params.rs`.)

use approx::assert_relative_eq;
use ipmc_plant::{Parameters, Plant, model};

/// N′(x) by a central finite difference of `Plant::output` (one-sided at 0).
fn output_slope(plant: &Plant, x: f64) -> f64 {
    let h = 1e-6 * x.max(1.0);
    if x < h {
        (plant.output(x + h) - plant.output(x)) / h
    } else {
        (plant.output(x + h) - plant.output(x - h)) / (2.0 * h)
    }
}

#[test]
fn gain_at_zero_is_the_closed_form_limit() {
    let p = Parameters::default();
    let plant = Plant::default();
    // SPEC §1: K(0) = 2√b / (S·Ke·(Ra+Rc)·b).
    let k0 = 2.0 * plant.b().sqrt()
        / (plant.area()
            * p.dielectric_constant
            * (p.electrode_resistance + p.diffusion_resistance)
            * plant.b());
    assert_relative_eq!(plant.gain_k(0.0), k0, max_relative = 1e-12);
    assert_relative_eq!(plant.area(), 5e-4, max_relative = 1e-15);
}

#[test]
fn model_is_finite_and_continuous_near_zero() {
    let plant = Plant::default();
    for x in [0.0, 1e-300, 1e-8, 1e-3, 0.5, 700.0] {
        let values = [
            plant.gain_k(x),
            plant.output(x),
            plant.output_derivative(x),
            model::big_g(x),
            model::big_g_prime(x),
            plant.rhs(x, 0.1, 0.0),
        ];
        assert!(values.iter().all(|v| v.is_finite()), "x = {x}: {values:?}");
        assert!(plant.output(x) >= 0.0 && model::big_g(x) >= 0.0);
    }
    // Continuity at 0: K(x) = K(0)·(1 + x²/48 + …), N(x) ≈ N′(0)·x.
    let k0 = plant.gain_k(0.0);
    for x in [1e-300, 1e-150, 1e-8, 1e-3] {
        assert_relative_eq!(
            plant.gain_k(x),
            k0 * (1.0 + x * x / 48.0),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            plant.output(x),
            plant.output_derivative(0.0) * x,
            max_relative = 1e-6,
            epsilon = 1e-300
        );
    }
    assert_eq!(plant.output(0.0), 0.0);
    assert_eq!(plant.rhs(0.0, 0.0, 0.0), 0.0);
    // Continuity across the switch from series to closed form.
    let below = model::SERIES_LIMIT * (1.0 - 1e-12);
    let above = model::SERIES_LIMIT * (1.0 + 1e-12);
    assert_relative_eq!(
        plant.gain_k(below),
        plant.gain_k(above),
        max_relative = 1e-10
    );
    assert_relative_eq!(
        plant.output(below),
        plant.output(above),
        max_relative = 1e-10
    );
}

#[test]
fn lie_derivatives_match_the_generic_formulas() {
    let plant = Plant::default();
    for x in [0.0, 1e-3, 0.3, 1.0, 3.0, 10.0, 40.0, 300.0] {
        let slope = output_slope(&plant, x);
        assert_relative_eq!(plant.output_derivative(x), slope, max_relative = 1e-5);
        // L_f h = N′(x)·f(x) = −x/κ and L_g h = N′(x)·g(x) = a/κ.
        assert_relative_eq!(
            plant.lie_f_h(x),
            slope * plant.drift(x),
            max_relative = 1e-5,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            plant.lie_g_h(),
            slope * plant.input_gain(x),
            max_relative = 1e-5
        );
        // The identity behind both: K(x)·N′(x) = 1/κ.
        assert_relative_eq!(
            plant.gain_k(x) * plant.output_derivative(x),
            1.0 / plant.kappa(),
            max_relative = 1e-12
        );
    }
}
