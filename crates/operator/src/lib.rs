//! Operators on signals for operator-based robust right coprime factorization (RRCF).
//!
//! This crate provides the pieces of the paper's Section 2 that do not depend on a plant: uniformly
//! sampled signals with an optional exact derivative channel, the [`Operator`] trait (signal in,
//! signal out, fallible) with composition, sums and differences, named norms, a sampling
//! estimator of Lipschitz constants (the operator norm ‖P‖ of Section 2), and checks of the
//! Bezout identity A∘N + B∘D = M and of the robust condition ‖(A∘(N+ΔN) − A∘N)∘M⁻¹‖ < 1.
//! It is generic over the float type (`num_traits::Float`).
//!
//! # Brief overview
//!
//! - [`Signal`] holds samples w(t_i), their step and optionally the exact ẇ(t_i);
//!   [`Signal::derivative`] falls back to a second-order finite difference.
//! - [`Operator`] is the trait; [`Identity`], [`Pointwise`], [`DifferentiablePointwise`] (chain
//!   rule on the derivative channel) and [`WholeSignal`] implement it from closures, and
//!   [`Operator::after`], [`Operator::plus`], [`Operator::minus`] build [`Compose`], [`Sum`] and
//!   [`Difference`].
//! - [`Norm`] names sup|w|, L2 and the Sobolev-type sup|w| + sup|ẇ|.
//! - [`LipschitzEstimator`] returns a [`LipschitzEstimate`]: a lower bound on the Lipschitz
//!   constant, with its norms and the [`WorstPair`] it found.
//! - [`check_bezout`] returns a [`BezoutCheck`]; [`check_robust`] returns a [`RobustCheck`].
//! - Everything fails with one error type, [`OperatorError`].
//!
//! The `ipmc-plant` crate implements the IPMC's operators N, D, ΔN, A and B (Eqs. 17–21) on
//! top of this trait.
//!
//! # Example
//!
//! ```
//! use operator::{
//!     DifferentiablePointwise, Identity, LipschitzEstimator, Norm, Operator, Signal,
//!     WholeSignal, check_bezout,
//! };
//!
//! // A toy factorization: N(w) = 2w, D(w) = w + ẇ, A(y) = −ẏ/2, B(u) = u, so A∘N + B∘D = I.
//! let n = DifferentiablePointwise::new(|w: f64| 2.0 * w, |_| 2.0);
//! let a = WholeSignal::new(|y: &Signal<f64>| {
//!     Signal::new(y.derivative().iter().map(|d| -0.5 * d).collect(), y.step())
//! });
//! let d = WholeSignal::new(|w: &Signal<f64>| {
//!     Signal::new(w.values().iter().zip(w.derivative()).map(|(x, dx)| x + dx).collect(), w.step())
//! });
//! let b = Identity;
//! let w = Signal::sample_with_derivative(101, 0.01, |t: f64| 1.0 + t.sin(), f64::cos)?;
//! let bezout = check_bezout(&a, &n, &b, &d, &Identity, &[w])?;
//! assert!(bezout.relative < 1e-12);
//!
//! // sin is 1-Lipschitz in the sup norm; the estimate is a lower bound close to 1.
//! let sine = DifferentiablePointwise::new(f64::sin, f64::cos);
//! let estimate = LipschitzEstimator::new(Norm::Sup, Norm::Sup)
//!     .estimate(&sine, |i| Signal::new(vec![0.1 * i as f64; 3], 0.1))?;
//! assert!(estimate.estimate <= 1.0 && estimate.estimate > 0.99);
//! Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod check;
mod error;
mod lipschitz;
mod norm;
mod ops;
mod signal;

pub use crate::check::{BezoutCheck, RobustCheck, check_bezout, check_robust};
pub use crate::error::OperatorError;
pub use crate::lipschitz::{LipschitzEstimate, LipschitzEstimator, WorstPair};
pub use crate::norm::Norm;
pub use crate::ops::{
    Compose, Difference, DifferentiablePointwise, Identity, Operator, Pointwise, Sum, WholeSignal,
};
pub use crate::signal::Signal;
