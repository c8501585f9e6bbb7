//! What a plant must supply to the general law of Eq. (7), and the reference it tracks.

/// An affine SISO plant ẋ = f(x) + g(x)·u, y = h(x), of relative degree `N` (Eqs. 1, 6).
///
/// This is the problem side of the problem/solver split: the user implements it for their plant,
/// and [`Ismc`](crate::Ismc) owns the control law. The controller never integrates the plant; it
/// only needs, at the current state, the quantities of Eq. (7).
///
/// The methods are infallible and are called once per control step, so keep them plain (no
/// allocation). The controller checks what they return: a NaN or ±∞ value, or an input gain
/// too small to divide by, is a typed [`IsmcError`](crate::IsmcError), never a non-finite u.
pub trait AffinePlant<const N: usize> {
    /// The plant state x (e.g. `f64` or `[f64; 2]`).
    type State;

    /// The output and its first n − 1 time derivatives at x: [y, ẏ, …, y^{(n−1)}]
    /// = \[h(x), L_f h(x), …, L_f^{n−1} h(x)\] (u does not appear below y^{(n)}).
    fn output_derivatives(&self, x: &Self::State) -> [f64; N];

    /// L_f^n h(x), the drift part of y^{(n)} (Eq. 6).
    fn lie_f_n_h(&self, x: &Self::State) -> f64;

    /// L_g L_f^{n−1} h(x), the input gain of y^{(n)} (Eq. 6); must be non-zero: the law
    /// divides by c_n times it, which must be a normal `f64`
    /// ([`IsmcError::InputGainTooSmall`](crate::IsmcError::InputGainTooSmall)).
    fn lie_g_lie_f_n_minus_1_h(&self, x: &Self::State) -> f64;
}

/// The reference y_d at one instant with the derivatives Eq. (7) needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<const N: usize> {
    /// [y_d, ẏ_d, …, y_d^{(n−1)}].
    pub derivatives: [f64; N],
    /// y_d^{(n)}, the feed-forward term of Eq. (7).
    pub top_derivative: f64,
}

impl<const N: usize> Reference<N> {
    /// A reference sample from [y_d, …, y_d^{(n−1)}] and y_d^{(n)}.
    #[must_use]
    pub const fn new(derivatives: [f64; N], top_derivative: f64) -> Self {
        Self {
            derivatives,
            top_derivative,
        }
    }

    /// A constant (or piecewise-constant, between its steps) reference y_d = `value`: every
    /// derivative is zero.
    #[must_use]
    pub fn constant(value: f64) -> Self {
        let mut derivatives = [0.0; N];
        if let Some(first) = derivatives.first_mut() {
            *first = value;
        }
        Self {
            derivatives,
            top_derivative: 0.0,
        }
    }
}
