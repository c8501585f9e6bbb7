//! Uniformly sampled signals with an optional exact derivative channel.

use num_traits::Float;

use crate::OperatorError;

/// Converts a float of any type to `f64` for an error message.
pub(crate) fn as_f64<F: Float>(value: F) -> f64 {
    value.to_f64().unwrap_or(f64::NAN)
}

/// A signal w(t) sampled at t_i = i·step, i = 0 … len − 1, optionally with its exact derivative ẇ(t_i).
///
/// Every constructor validates: at least one sample, a positive finite step, finite samples and a
/// derivative channel of the same length. A signal therefore never holds NaN or ∞.
///
/// The exact derivative channel lets identities such as the Bezout identity A∘N + B∘D = I be
/// checked without finite-difference error: operators that know their derivative (for example
/// [`crate::DifferentiablePointwise`], by the chain rule) propagate it, the others drop it.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal<F> {
    values: Vec<F>,
    step: F,
    derivative: Option<Vec<F>>,
}

fn check_finite<F: Float>(samples: &[F], channel: &'static str) -> Result<(), OperatorError> {
    match samples.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(OperatorError::NonFinite {
            channel,
            index,
            value: samples.get(index).map_or(f64::NAN, |&v| as_f64(v)),
        }),
        None => Ok(()),
    }
}

impl<F: Float> Signal<F> {
    /// A signal from its samples, with its exact derivative if `derivative` is `Some`.
    ///
    /// # Errors
    /// [`OperatorError::EmptySignal`], [`OperatorError::InvalidStep`],
    /// [`OperatorError::NonFinite`] or [`OperatorError::LengthMismatch`] (derivative channel).
    pub fn from_parts(
        values: Vec<F>,
        derivative: Option<Vec<F>>,
        step: F,
    ) -> Result<Self, OperatorError> {
        if values.is_empty() {
            return Err(OperatorError::EmptySignal);
        }
        if !(step.is_finite() && step > F::zero()) {
            return Err(OperatorError::InvalidStep { step: as_f64(step) });
        }
        check_finite(&values, "value")?;
        if let Some(d) = &derivative {
            if d.len() != values.len() {
                return Err(OperatorError::LengthMismatch {
                    expected: values.len(),
                    found: d.len(),
                });
            }
            check_finite(d, "derivative")?;
        }
        Ok(Self {
            values,
            step,
            derivative,
        })
    }

    /// A signal from its samples, without a derivative channel.
    ///
    /// # Errors
    /// As [`Signal::from_parts`].
    pub fn new(values: Vec<F>, step: F) -> Result<Self, OperatorError> {
        Self::from_parts(values, None, step)
    }

    /// A signal from its samples and the exact derivative at the same instants.
    ///
    /// # Errors
    /// As [`Signal::from_parts`].
    pub fn with_derivative(
        values: Vec<F>,
        derivative: Vec<F>,
        step: F,
    ) -> Result<Self, OperatorError> {
        Self::from_parts(values, Some(derivative), step)
    }

    /// Samples `w(t)` at t_i = i·step for i = 0 … len − 1, without a derivative channel.
    ///
    /// # Errors
    /// As [`Signal::from_parts`].
    pub fn sample(len: usize, step: F, w: impl Fn(F) -> F) -> Result<Self, OperatorError> {
        let values = times(len, step).map(w).collect();
        Self::new(values, step)
    }

    /// Samples `w(t)` and its exact derivative `dw(t)` at t_i = i·step.
    ///
    /// # Errors
    /// As [`Signal::from_parts`].
    pub fn sample_with_derivative(
        len: usize,
        step: F,
        w: impl Fn(F) -> F,
        dw: impl Fn(F) -> F,
    ) -> Result<Self, OperatorError> {
        let values = times(len, step).map(w).collect();
        let derivative = times(len, step).map(dw).collect();
        Self::with_derivative(values, derivative, step)
    }

    /// The samples w(t_i).
    #[must_use]
    pub fn values(&self) -> &[F] {
        &self.values
    }

    /// The sampling step.
    #[must_use]
    pub fn step(&self) -> F {
        self.step
    }

    /// The number of samples (at least 1).
    #[must_use]
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always `false`: constructors reject empty signals.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The exact derivative channel, if the signal carries one.
    #[must_use]
    pub fn exact_derivative(&self) -> Option<&[F]> {
        self.derivative.as_deref()
    }

    /// The same samples without the exact derivative channel.
    #[must_use]
    pub fn without_derivative(mut self) -> Self {
        self.derivative = None;
        self
    }

    /// ẇ(t_i): the exact channel if present, else [`Signal::finite_difference`].
    #[must_use]
    pub fn derivative(&self) -> Vec<F> {
        match &self.derivative {
            Some(d) => d.clone(),
            None => self.finite_difference(),
        }
    }

    /// The finite-difference derivative, ignoring any exact channel.
    ///
    /// Second order everywhere when len ≥ 3: the central difference (w_{i+1} − w_{i−1})/(2h)
    /// inside, the one-sided (∓3w_0 ± 4w_1 ∓ w_2)/(2h) at the two ends, so the error is O(h²)
    /// for a smooth signal. With 2 samples it is the first-order difference, with 1 it is 0.
    ///
    /// The samples are scaled by a power of two before they are combined, so no intermediate
    /// sum overflows (the result is the same, bit for bit, as the formulas above whenever those
    /// do not overflow). A difference quotient that exceeds the float range is ±∞, never NaN.
    #[must_use]
    pub fn finite_difference(&self) -> Vec<F> {
        let w = &self.values;
        let h = self.step;
        let two = F::one() + F::one();
        let half = F::one() / two;
        let three = two + F::one();
        let four = two + two;
        let eighth = half * half * half;
        // (−3a + 4b − c)/(2h) = ((−3a + 4b − c)/8)/h·4, with |(−3a + 4b − c)/8| ≤ max|w|.
        let one_sided = |a: F, b: F, c: F| {
            (-three * (a * eighth) + four * (b * eighth) - c * eighth) / h * four
        };
        // (b − a)/(2h) = (b/2 − a/2)/h.
        let central = |a: F, b: F| (b * half - a * half) / h;
        match w.as_slice() {
            [] | [_] => vec![F::zero(); w.len()],
            [a, b] => vec![central(*a, *b) * two; 2],
            [first, second, third, ..] => {
                let n = w.len();
                let mut d = Vec::with_capacity(n);
                d.push(one_sided(*first, *second, *third));
                d.extend(w.windows(3).map(|s| match s {
                    [prev, _, next] => central(*prev, *next),
                    _ => F::zero(),
                }));
                if let [.., before2, before, last] = w.as_slice() {
                    d.push(-one_sided(*last, *before, *before2));
                }
                d
            }
        }
    }

    /// Checks that `other` is sampled on the same grid (same length and step).
    ///
    /// # Errors
    /// [`OperatorError::LengthMismatch`] or [`OperatorError::StepMismatch`].
    pub fn check_same_grid(&self, other: &Self) -> Result<(), OperatorError> {
        if self.len() != other.len() {
            return Err(OperatorError::LengthMismatch {
                expected: self.len(),
                found: other.len(),
            });
        }
        if self.step != other.step {
            return Err(OperatorError::StepMismatch {
                expected: as_f64(self.step),
                found: as_f64(other.step),
            });
        }
        Ok(())
    }

    /// α·self + β·other, sample by sample; the derivative channel is kept if both have one.
    ///
    /// # Errors
    /// A grid mismatch, or [`OperatorError::NonFinite`] on overflow.
    pub fn linear_combination(
        &self,
        alpha: F,
        other: &Self,
        beta: F,
    ) -> Result<Self, OperatorError> {
        self.check_same_grid(other)?;
        let combine = |x: &[F], y: &[F]| -> Vec<F> {
            x.iter()
                .zip(y)
                .map(|(&x, &y)| alpha * x + beta * y)
                .collect()
        };
        let derivative = match (&self.derivative, &other.derivative) {
            (Some(dx), Some(dy)) => Some(combine(dx, dy)),
            _ => None,
        };
        Self::from_parts(combine(&self.values, &other.values), derivative, self.step)
    }

    /// self + other.
    ///
    /// # Errors
    /// As [`Signal::linear_combination`].
    pub fn sum(&self, other: &Self) -> Result<Self, OperatorError> {
        self.linear_combination(F::one(), other, F::one())
    }

    /// self − other.
    ///
    /// # Errors
    /// As [`Signal::linear_combination`].
    pub fn difference(&self, other: &Self) -> Result<Self, OperatorError> {
        self.linear_combination(F::one(), other, -F::one())
    }
}

/// t_i = i·step for i = 0 … len − 1.
fn times<F: Float>(len: usize, step: F) -> impl Iterator<Item = F> {
    (0..len).map(move |i| F::from(i).map_or_else(F::nan, |i| i * step))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn constructors_validate() {
        assert_eq!(
            Signal::<f64>::new(vec![], 0.1),
            Err(OperatorError::EmptySignal)
        );
        assert_eq!(
            Signal::new(vec![1.0], 0.0),
            Err(OperatorError::InvalidStep { step: 0.0 })
        );
        assert!(matches!(
            Signal::new(vec![1.0], f64::NAN),
            Err(OperatorError::InvalidStep { .. })
        ));
        assert!(matches!(
            Signal::new(vec![1.0, f64::INFINITY], 0.1),
            Err(OperatorError::NonFinite {
                channel: "value",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            Signal::with_derivative(vec![1.0, 2.0], vec![0.0, f64::NAN], 0.1),
            Err(OperatorError::NonFinite {
                channel: "derivative",
                index: 1,
                ..
            })
        ));
        assert_eq!(
            Signal::with_derivative(vec![1.0, 2.0], vec![0.0], 0.1),
            Err(OperatorError::LengthMismatch {
                expected: 2,
                found: 1
            })
        );
    }

    #[test]
    fn grid_mismatches_are_errors() {
        let a = Signal::new(vec![1.0, 2.0], 0.1).unwrap();
        let b = Signal::new(vec![1.0, 2.0, 3.0], 0.1).unwrap();
        let c = Signal::new(vec![1.0, 2.0], 0.2).unwrap();
        assert!(matches!(
            a.sum(&b),
            Err(OperatorError::LengthMismatch { .. })
        ));
        assert_eq!(
            a.difference(&c),
            Err(OperatorError::StepMismatch {
                expected: 0.1,
                found: 0.2
            })
        );
    }

    #[test]
    fn finite_difference_is_exact_on_quadratics() {
        // Second-order formulas differentiate t² exactly, ends included.
        let s = Signal::sample(7, 0.5, |t: f64| t * t - 3.0 * t).unwrap();
        for (i, d) in s.finite_difference().iter().enumerate() {
            assert_relative_eq!(*d, 2.0 * 0.5 * i as f64 - 3.0, epsilon = 1e-12);
        }
        let two = Signal::new(vec![1.0, 2.0], 0.5).unwrap();
        assert_eq!(two.finite_difference(), vec![2.0, 2.0]);
        let one = Signal::new(vec![1.0], 0.5).unwrap();
        assert_eq!(one.derivative(), vec![0.0]);
    }

    #[test]
    fn exact_channel_wins_and_combines() {
        let a = Signal::sample_with_derivative(5, 0.1, |t: f64| t.sin(), f64::cos).unwrap();
        assert_eq!(a.derivative(), a.exact_derivative().unwrap());
        let b = Signal::sample(5, 0.1, |t: f64| t).unwrap();
        assert!(a.sum(&b).unwrap().exact_derivative().is_none());
        let c = a.linear_combination(2.0, &a, -1.0).unwrap();
        assert_relative_eq!(c.exact_derivative().unwrap()[3], 0.3_f64.cos());
        assert!(a.without_derivative().exact_derivative().is_none());
    }
}
