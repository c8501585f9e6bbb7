//! Named signal norms.

use std::fmt;

use num_traits::Float;

use crate::Signal;

/// A norm on signals. Lipschitz constants and robust conditions depend on it, so every check
/// reports the one it used (its `Display` names it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Norm {
    /// sup_t |w(t)| over the samples.
    Sup,
    /// (∫ w(t)² dt)^½ by the trapezoidal rule over the sampled span (0 for a single sample).
    L2,
    /// The Sobolev-type sup|w| + sup|ẇ|, with ẇ from [`Signal::derivative`] (exact channel if present).
    SupWithDerivative,
}

impl Norm {
    /// ‖w‖ in this norm.
    ///
    /// Never NaN (signals hold finite samples): the value is finite, or +∞ if the norm really
    /// exceeds the float range (a huge derivative, for example).
    #[must_use]
    pub fn of<F: Float>(self, w: &Signal<F>) -> F {
        let sup = |v: &[F]| v.iter().fold(F::zero(), |m, x| m.max(x.abs()));
        match self {
            Self::Sup => sup(w.values()),
            Self::L2 => {
                let l2 = trapezoid_l2(w.values(), F::one(), w.step());
                if l2.is_finite() {
                    l2
                } else {
                    // The squares overflowed: redo it on w / sup|w| (finite, ≤ 1) and scale back,
                    // so the norm is +∞ only if it really exceeds the float range.
                    let scale = sup(w.values());
                    trapezoid_l2(w.values(), scale, w.step()) * scale
                }
            }
            Self::SupWithDerivative => sup(w.values()) + sup(&w.derivative()),
        }
    }
}

/// (∫ (w/scale)² dt)^½ by the trapezoidal rule (0 for a single sample); +∞ if the sum of
/// squares overflows (rather than the NaN of ∞ − ∞).
fn trapezoid_l2<F: Float>(v: &[F], scale: F, step: F) -> F {
    let square = |x: F| (x / scale) * (x / scale);
    let total = v.iter().fold(F::zero(), |s, &x| s + square(x));
    if !total.is_finite() {
        return F::infinity();
    }
    let ends = match (v.first(), v.last()) {
        (Some(&a), Some(&b)) => (square(a) + square(b)) / (F::one() + F::one()),
        _ => F::zero(),
    };
    ((total - ends).max(F::zero()) * step).sqrt()
}

impl fmt::Display for Norm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Sup => "sup|w|",
            Self::L2 => "L2 (∫w² dt)^½",
            Self::SupWithDerivative => "sup|w| + sup|ẇ|",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn norms_of_a_sine() {
        // sin t on [0, 2π]: sup 1, L2 √π, sup|ẇ| = 1.
        let n = 2001;
        let h = std::f64::consts::TAU / (n - 1) as f64;
        let exact = Signal::sample_with_derivative(n, h, f64::sin, f64::cos).unwrap();
        assert_relative_eq!(Norm::Sup.of(&exact), 1.0, max_relative = 1e-6);
        assert_relative_eq!(
            Norm::L2.of(&exact),
            std::f64::consts::PI.sqrt(),
            max_relative = 1e-9
        );
        assert_relative_eq!(Norm::SupWithDerivative.of(&exact), 2.0, max_relative = 1e-6);
        // Without the exact channel the finite difference is used.
        let sampled = exact.without_derivative();
        assert_relative_eq!(
            Norm::SupWithDerivative.of(&sampled),
            2.0,
            max_relative = 1e-5
        );
    }

    #[test]
    fn l2_of_a_constant_and_a_single_sample() {
        let c = Signal::new(vec![-2.0_f64; 11], 0.1).unwrap();
        assert_relative_eq!(Norm::L2.of(&c), 2.0, max_relative = 1e-12);
        let one = Signal::new(vec![5.0_f64], 0.1).unwrap();
        assert_eq!(Norm::L2.of(&one), 0.0);
        assert_eq!(Norm::Sup.of(&one), 5.0);
    }

    #[test]
    fn display_names_the_norm() {
        assert_eq!(Norm::Sup.to_string(), "sup|w|");
        assert_eq!(Norm::SupWithDerivative.to_string(), "sup|w| + sup|ẇ|");
        assert!(Norm::L2.to_string().starts_with("L2"));
    }
}
