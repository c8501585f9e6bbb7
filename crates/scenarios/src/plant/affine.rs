//! A plant written once: the control-affine form ẋ = f(x) + g(x)·(u + d), y = h(x), with the
//! Lie derivatives of its output, is both the simulated plant ([`ContinuousPlant`]) and the
//! sliding-mode law's model (`ismc::AffinePlant`), through [`Affine`].

use ismc::AffinePlant;

use super::{ContinuousPlant, StateVector};

/// A SISO plant in control-affine form with a matched disturbance,
/// ẋ = f(x) + g(x)·(u + d), y = h(x), of relative degree `N`: the one definition a user writes
/// for the simulator and the sliding-mode law both ([`Affine`]).
///
/// y = h(x) is the first of [`InputAffine::output_derivatives`]. The methods are called in
/// the inner loop: keep them allocation-free.
pub trait InputAffine<const N: usize>: Send + Sync {
    /// The state, e.g. `[f64; 2]`.
    type State: StateVector;

    /// x(0).
    fn initial_state(&self) -> Self::State;

    /// The drift f(x).
    fn drift(&self, x: &Self::State) -> Self::State;

    /// The input field g(x).
    fn input_field(&self, x: &Self::State) -> Self::State;

    /// [y, ẏ, …, y⁽ᴺ⁻¹⁾] = [h(x), L_f h(x), …, L_fᴺ⁻¹ h(x)].
    fn output_derivatives(&self, x: &Self::State) -> [f64; N];

    /// L_fᴺ h(x), the drift part of y⁽ᴺ⁾.
    fn lie_f_n_h(&self, x: &Self::State) -> f64;

    /// L_g L_fᴺ⁻¹ h(x), the input gain of y⁽ᴺ⁾.
    fn lie_g_lie_f_n_minus_1_h(&self, x: &Self::State) -> f64;
}

/// An [`InputAffine`] plant as the simulator's [`ContinuousPlant`] (ẋ = f(x) + g(x)·(u + d),
/// y = h(x)) and as the law's `ismc::AffinePlant<N>`: the same equations serve the loop and,
/// with the nominal parameters, the controller's model ([`crate::StateIsmc::design`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine<P, const N: usize>(pub P);

impl<P: InputAffine<N>, const N: usize> ContinuousPlant for Affine<P, N> {
    type State = P::State;
    type Point = ();

    fn initial_state(&self) -> P::State {
        self.0.initial_state()
    }

    #[inline]
    fn point(&self, _x: &P::State) {}

    #[inline]
    fn output(&self, x: &P::State, (): &()) -> f64 {
        self.0
            .output_derivatives(x)
            .first()
            .copied()
            .unwrap_or(f64::NAN)
    }

    #[inline]
    fn rhs(&self, x: &P::State, (): &(), u: f64, d: f64) -> P::State {
        self.0.drift(x).axpy(u + d, self.0.input_field(x))
    }
}

impl<P: InputAffine<N>, const N: usize> AffinePlant<N> for Affine<P, N> {
    type State = P::State;

    #[inline]
    fn output_derivatives(&self, x: &P::State) -> [f64; N] {
        self.0.output_derivatives(x)
    }

    #[inline]
    fn lie_f_n_h(&self, x: &P::State) -> f64 {
        self.0.lie_f_n_h(x)
    }

    #[inline]
    fn lie_g_lie_f_n_minus_1_h(&self, x: &P::State) -> f64 {
        self.0.lie_g_lie_f_n_minus_1_h(x)
    }
}
