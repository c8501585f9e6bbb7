//! The operators of the IPMC's robust right coprime factorization, Eqs. (17)–(21).
//!
//! The plant P + ΔP = (N + ΔN)·D⁻¹ maps the input u to the output y through the quasi-state w,
//! which is the state x itself: u = D(w), y = N(w). With the sign of SPEC §1,
//! ẋ = K(x)·(a·u − x), so u = (x + ẋ/K(x))/a, which is exactly Eq. (18); with the printed sign
//! `(x − a·u)` the inverse of the dynamics would be (x − ẋ/K(x))/a and Eq. (18) would not
//! factorize the plant (the integration test `printed_sign_breaks_bezout_and_stability` shows
//! the residual).
//!
//! Since κ·N′(x) = 1/K(x) (see [`Plant::output_derivative`]),
//! A(N(w)) = −κ·N′(w)·ẇ = −ẇ/K(w) and B(D(w)) = w + ẇ/K(w), so A∘N + B∘D = I exactly.
//!
//! All operators take their input on the domain w ≥ 0 and fail with
//! [`OperatorError::OutOfDomain`] otherwise.

use operator::{Operator, OperatorError, Signal};

use crate::{Plant, model};

const DOMAIN: &str = "the IPMC quasi-state must be >= 0";

/// Rejects samples below 0 (signals are always finite).
fn check_domain(w: &Signal<f64>) -> Result<(), OperatorError> {
    match w.values().iter().position(|&x| x < 0.0) {
        Some(index) => Err(OperatorError::OutOfDomain {
            index,
            value: w.values().get(index).copied().unwrap_or(f64::NAN),
            domain: DOMAIN,
        }),
        None => Ok(()),
    }
}

/// Maps w(t) pointwise by `map`, and the exact derivative channel by the chain rule with `slope`.
fn pointwise_with_chain_rule(
    w: &Signal<f64>,
    map: impl Fn(f64) -> f64,
    slope: impl Fn(f64) -> f64,
) -> Result<Signal<f64>, OperatorError> {
    check_domain(w)?;
    let values = w.values().iter().map(|&x| map(x)).collect();
    let derivative = w.exact_derivative().map(|dw| {
        w.values()
            .iter()
            .zip(dw)
            .map(|(&x, &dx)| slope(x) * dx)
            .collect()
    });
    Signal::from_parts(values, derivative, w.step())
}

/// N (Eq. 17): N(w)(t) = (3α0·Ke/(a·Ye·H²))·√(2b·G(w(t))), the curvature output.
///
/// Propagates the exact derivative: d/dt N(w) = N′(w)·ẇ with [`Plant::output_derivative`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Numerator {
    plant: Plant,
}

impl Numerator {
    /// N for `plant`.
    #[must_use]
    pub fn new(plant: Plant) -> Self {
        Self { plant }
    }
}

impl Operator<f64> for Numerator {
    fn apply(&self, w: &Signal<f64>) -> Result<Signal<f64>, OperatorError> {
        let p = self.plant;
        pointwise_with_chain_rule(w, |x| p.output(x), |x| p.output_derivative(x))
    }
}

/// D (Eq. 18): D(w)(t) = (w(t) + ẇ(t)/K(w(t)))/a, the input that makes the state follow w.
///
/// ẇ is the input's exact derivative channel if it has one, else its finite difference
/// ([`Signal::derivative`]). The output has no exact derivative channel (it would need ẅ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Denominator {
    plant: Plant,
}

impl Denominator {
    /// D for `plant`.
    #[must_use]
    pub fn new(plant: Plant) -> Self {
        Self { plant }
    }
}

impl Operator<f64> for Denominator {
    fn apply(&self, w: &Signal<f64>) -> Result<Signal<f64>, OperatorError> {
        check_domain(w)?;
        let p = self.plant;
        let u = w
            .values()
            .iter()
            .zip(w.derivative())
            .map(|(&x, dx)| (x + dx / p.gain_k(x)) / p.a())
            .collect();
        Signal::new(u, w.step())
    }
}

/// ΔN (Eq. 19): ΔN(w)(t) = Δ·√G(w(t)), the bounded uncertainty of N.
///
/// Eq. (19) has no 2b factor and no output coefficient under the root; it is implemented as
/// printed. Propagates the exact derivative: d/dt √G(w) = G′(w)/(2√G(w))·ẇ, finite at w = 0
/// (where √G/G′ → √2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumeratorUncertainty {
    magnitude: f64,
}

impl NumeratorUncertainty {
    /// ΔN with magnitude Δ (SPEC §2: 0.05).
    ///
    /// # Errors
    /// [`OperatorError::InvalidParameter`] unless Δ is finite with |Δ| < 1 (the paper's ‖Δ‖ < 1).
    pub fn new(magnitude: f64) -> Result<Self, OperatorError> {
        if !(magnitude.is_finite() && magnitude.abs() < 1.0) {
            return Err(OperatorError::InvalidParameter {
                name: "magnitude",
                value: magnitude,
                expected: "a finite uncertainty magnitude with |Δ| < 1 (SPEC §2 uses 0.05)",
            });
        }
        Ok(Self { magnitude })
    }

    /// Δ.
    #[must_use]
    pub fn magnitude(&self) -> f64 {
        self.magnitude
    }
}

impl Operator<f64> for NumeratorUncertainty {
    fn apply(&self, w: &Signal<f64>) -> Result<Signal<f64>, OperatorError> {
        let delta = self.magnitude;
        pointwise_with_chain_rule(
            w,
            |x| delta * model::sqrt_big_g(x),
            |x| delta / (2.0 * model::sqrt_g_over_g_prime(x)),
        )
    }
}

/// A (Eq. 20): A(y)(t) = −κ·ẏ(t), κ = a·S·Ye·H²·(Ra+Rc)/(3α0) ([`Plant::kappa`]).
///
/// ẏ is the exact channel if present, else the finite difference. A differentiates its input,
/// so it is unbounded in the sup norm (SPEC §2). The output has no exact derivative channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputController {
    kappa: f64,
}

impl OutputController {
    /// A for `plant`.
    #[must_use]
    pub fn new(plant: Plant) -> Self {
        Self {
            kappa: plant.kappa(),
        }
    }
}

impl Operator<f64> for OutputController {
    fn apply(&self, y: &Signal<f64>) -> Result<Signal<f64>, OperatorError> {
        let values = y.derivative().iter().map(|dy| -self.kappa * dy).collect();
        Signal::new(values, y.step())
    }
}

/// B (Eq. 21): B(u)(t) = a·u(t), with a = F/(RT). Keeps (scales) the exact derivative channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputController {
    a: f64,
}

impl InputController {
    /// B for `plant`.
    #[must_use]
    pub fn new(plant: Plant) -> Self {
        Self { a: plant.a() }
    }
}

impl Operator<f64> for InputController {
    fn apply(&self, u: &Signal<f64>) -> Result<Signal<f64>, OperatorError> {
        let scale = |v: &[f64]| v.iter().map(|x| self.a * x).collect::<Vec<_>>();
        Signal::from_parts(scale(u.values()), u.exact_derivative().map(scale), u.step())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn operators_reject_negative_states() {
        let w = Signal::new(vec![0.5, -1e-12, 1.0], 0.01).unwrap();
        let plant = Plant::default();
        let expected = Err(OperatorError::OutOfDomain {
            index: 1,
            value: -1e-12,
            domain: DOMAIN,
        });
        assert_eq!(Numerator::new(plant).apply(&w), expected);
        assert_eq!(Denominator::new(plant).apply(&w), expected);
        assert_eq!(NumeratorUncertainty::new(0.05).unwrap().apply(&w), expected);
    }

    #[test]
    fn uncertainty_magnitude_is_validated() {
        assert!(NumeratorUncertainty::new(f64::NAN).is_err());
        assert!(NumeratorUncertainty::new(1.0).is_err());
        assert_eq!(NumeratorUncertainty::new(-0.05).unwrap().magnitude(), -0.05);
    }

    #[test]
    fn values_match_the_plant_functions() {
        let plant = Plant::default();
        let w = Signal::with_derivative(vec![0.0, 1.0, 10.0], vec![2.0, 3.0, -1.0], 0.1).unwrap();
        let y = Numerator::new(plant).apply(&w).unwrap();
        assert_relative_eq!(y.values()[1], 0.139_642_492_554, max_relative = 1e-9);
        assert_relative_eq!(
            y.exact_derivative().unwrap()[2],
            -plant.output_derivative(10.0)
        );
        let u = Denominator::new(plant).apply(&w).unwrap();
        assert_relative_eq!(u.values()[0], 2.0 / plant.gain_k(0.0) / plant.a());
        let dn = NumeratorUncertainty::new(0.05).unwrap().apply(&w).unwrap();
        assert_relative_eq!(dn.values()[2], 0.05 * model::big_g(10.0).sqrt());
        // At w = 0: d/dt √G(w) = ẇ/(2√2).
        assert_relative_eq!(
            dn.exact_derivative().unwrap()[0],
            0.05 * 2.0 / (2.0 * std::f64::consts::SQRT_2)
        );
        let a = OutputController::new(plant).apply(&w).unwrap();
        assert_relative_eq!(a.values()[1], -plant.kappa() * 3.0);
        let b = InputController::new(plant).apply(&w).unwrap();
        assert_relative_eq!(b.exact_derivative().unwrap()[1], plant.a() * 3.0);
    }
}
