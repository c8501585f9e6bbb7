//! The [`Operator`] trait, its combinators and closure-backed implementations.

use std::fmt;

use num_traits::Float;

use crate::{OperatorError, Signal};

/// A (possibly nonlinear) operator mapping a signal to a signal, as in the paper's Section 2.
///
/// Applying it may fail, for example when an input sample lies outside the operator's domain.
/// Implementations should propagate the exact derivative channel when they can (the chain rule
/// for pointwise maps), so that composed operators such as A∘N can be checked exactly.
///
/// The provided methods build the composition `self∘inner` ([`Operator::after`]), the sum and
/// the difference; they take operators by value, and `&T` is an operator too, so
/// `(&a).after(&n)` borrows.
pub trait Operator<F: Float> {
    /// Applies the operator to `w`.
    ///
    /// # Errors
    /// Whatever the operator rejects; see the implementation.
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError>;

    /// The composition `self∘inner`: first `inner`, then `self`.
    fn after<I: Operator<F>>(self, inner: I) -> Compose<Self, I>
    where
        Self: Sized,
    {
        Compose { outer: self, inner }
    }

    /// The sum `self + other`, applied to the same input.
    fn plus<O: Operator<F>>(self, other: O) -> Sum<Self, O>
    where
        Self: Sized,
    {
        Sum {
            left: self,
            right: other,
        }
    }

    /// The difference `self − other`, applied to the same input.
    fn minus<O: Operator<F>>(self, other: O) -> Difference<Self, O>
    where
        Self: Sized,
    {
        Difference {
            left: self,
            right: other,
        }
    }
}

impl<F: Float, T: Operator<F> + ?Sized> Operator<F> for &T {
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        (**self).apply(w)
    }
}

/// The identity operator I (keeps the derivative channel).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Identity;

impl<F: Float> Operator<F> for Identity {
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        Ok(w.clone())
    }
}

/// `outer∘inner`, built by [`Operator::after`].
#[derive(Debug, Clone, Copy)]
pub struct Compose<O, I> {
    outer: O,
    inner: I,
}

impl<F: Float, O: Operator<F>, I: Operator<F>> Operator<F> for Compose<O, I> {
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        self.outer.apply(&self.inner.apply(w)?)
    }
}

/// `left + right`, built by [`Operator::plus`].
#[derive(Debug, Clone, Copy)]
pub struct Sum<L, R> {
    left: L,
    right: R,
}

impl<F: Float, L: Operator<F>, R: Operator<F>> Operator<F> for Sum<L, R> {
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        self.left.apply(w)?.sum(&self.right.apply(w)?)
    }
}

/// `left − right`, built by [`Operator::minus`].
#[derive(Debug, Clone, Copy)]
pub struct Difference<L, R> {
    left: L,
    right: R,
}

impl<F: Float, L: Operator<F>, R: Operator<F>> Operator<F> for Difference<L, R> {
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        self.left.apply(w)?.difference(&self.right.apply(w)?)
    }
}

/// A memoryless operator `(Pw)(t) = p(w(t))` from a closure, with no known derivative.
///
/// Its output carries no exact derivative channel; use [`DifferentiablePointwise`] when p′ is known.
#[derive(Clone, Copy)]
pub struct Pointwise<P> {
    map: P,
}

impl<P> Pointwise<P> {
    /// Wraps `map`.
    pub fn new(map: P) -> Self {
        Self { map }
    }
}

impl<P> fmt::Debug for Pointwise<P> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Pointwise").finish_non_exhaustive()
    }
}

impl<F: Float, P: Fn(F) -> F> Operator<F> for Pointwise<P> {
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        Signal::new(
            w.values().iter().map(|&x| (self.map)(x)).collect(),
            w.step(),
        )
    }
}

/// A memoryless operator `(Pw)(t) = p(w(t))` with its derivative p′.
///
/// When the input has an exact derivative channel, the output gets one by the chain rule,
/// d/dt p(w) = p′(w)·ẇ.
#[derive(Clone, Copy)]
pub struct DifferentiablePointwise<P, D> {
    map: P,
    derivative: D,
}

impl<P, D> DifferentiablePointwise<P, D> {
    /// Wraps `map` and its derivative `derivative`.
    pub fn new(map: P, derivative: D) -> Self {
        Self { map, derivative }
    }
}

impl<P, D> fmt::Debug for DifferentiablePointwise<P, D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DifferentiablePointwise")
            .finish_non_exhaustive()
    }
}

impl<F: Float, P: Fn(F) -> F, D: Fn(F) -> F> Operator<F> for DifferentiablePointwise<P, D> {
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        let values = w.values().iter().map(|&x| (self.map)(x)).collect();
        let derivative = w.exact_derivative().map(|dw| {
            w.values()
                .iter()
                .zip(dw)
                .map(|(&x, &dx)| (self.derivative)(x) * dx)
                .collect()
        });
        Signal::from_parts(values, derivative, w.step())
    }
}

/// An operator from a closure on whole signals (for operators with memory, such as d/dt).
#[derive(Clone, Copy)]
pub struct WholeSignal<C> {
    map: C,
}

impl<C> WholeSignal<C> {
    /// Wraps `map`.
    pub fn new(map: C) -> Self {
        Self { map }
    }
}

impl<C> fmt::Debug for WholeSignal<C> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("WholeSignal").finish_non_exhaustive()
    }
}

impl<F, C> Operator<F> for WholeSignal<C>
where
    F: Float,
    C: Fn(&Signal<F>) -> Result<Signal<F>, OperatorError>,
{
    fn apply(&self, w: &Signal<F>) -> Result<Signal<F>, OperatorError> {
        (self.map)(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn ramp() -> Signal<f64> {
        Signal::sample_with_derivative(11, 0.1, |t| 1.0 + t, |_| 1.0).unwrap()
    }

    #[test]
    fn composition_applies_inner_first_and_chains_derivatives() {
        let square = DifferentiablePointwise::new(|x: f64| x * x, |x: f64| 2.0 * x);
        let shift = DifferentiablePointwise::new(|x: f64| x - 1.0, |_| 1.0);
        let w = ramp();
        // (x − 1)² after w = 1 + t is t², derivative 2t.
        let y = (&square).after(&shift).apply(&w).unwrap();
        assert_relative_eq!(y.values()[10], 1.0, epsilon = 1e-12);
        assert_relative_eq!(y.exact_derivative().unwrap()[5], 1.0, epsilon = 1e-12);
        // The other order: (1 + t)² − 1.
        let z = shift.after(square).apply(&w).unwrap();
        assert_relative_eq!(z.values()[10], 3.0, epsilon = 1e-12);
    }

    #[test]
    fn sum_difference_identity() {
        let double = Pointwise::new(|x: f64| 2.0 * x);
        let w = ramp();
        let s = (&double).plus(Identity).apply(&w).unwrap();
        let d = (&double).minus(Identity).apply(&w).unwrap();
        for i in 0..w.len() {
            assert_relative_eq!(s.values()[i], 3.0 * w.values()[i]);
            assert_relative_eq!(d.values()[i], w.values()[i]);
        }
        // A Pointwise without p′ drops the channel, so the sum has none.
        assert!(s.exact_derivative().is_none());
        assert_eq!(Identity.apply(&w).unwrap(), w);
    }

    #[test]
    fn non_finite_outputs_are_errors() {
        let log = Pointwise::new(f64::ln);
        let w = Signal::new(vec![1.0, 0.0], 0.1).unwrap();
        assert!(matches!(
            log.apply(&w),
            Err(OperatorError::NonFinite { index: 1, .. })
        ));
    }

    #[test]
    fn whole_signal_closures_see_the_signal() {
        let derivative = WholeSignal::new(|w: &Signal<f64>| Signal::new(w.derivative(), w.step()));
        let y = derivative.apply(&ramp()).unwrap();
        assert!(y.values().iter().all(|&v| (v - 1.0).abs() < 1e-12));
    }
}
