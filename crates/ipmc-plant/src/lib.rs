//! The ionic polymer metal composite (IPMC) actuator of the paper's Section 5.
//!
//! This crate provides the plant model of Eq. (16) with the parameters of Table 1, the
//! stable evaluation of its model functions down to x = 0 exactly, and the operators of its
//! robust right coprime factorization, Eqs. (17)–(21), as `operator::Operator<f64>`s.
//!
//! # Brief overview
//!
//! - [`Parameters`] is Table 1; its `Default` is the paper's.
//! - [`Plant`] validates the parameters and caches the derived constants a, b, S and κ.
//!   It evaluates K(x), N(x), the affine form f(x), g(x), h(x) of Eq. (1) and the closed-form
//!   Lie derivatives L_f h = −x/κ and L_g h = a/κ used by the `ismc` crate.
//!   [`Plant::output_and_gain`] gives N(x) and K(x) together for a simulator's hot loop, from
//!   an interpolation table on 0 ≤ x < [`model::TABLE_END`] (2e-13 of the closed forms at most,
//!   about 1e-15 typically; no `exp` or `ln`).
//! - [`model`] holds the dimensionless functions φ, G and G′.
//! - The RRCF operators (sibling crate `operator`): [`Numerator`] N (Eq. 17),
//!   [`Denominator`] D (Eq. 18), [`NumeratorUncertainty`] ΔN (Eq. 19), [`OutputController`]
//!   A (Eq. 20) and [`InputController`] B (Eq. 21). N and ΔN propagate exact derivatives by
//!   the chain rule, so `operator::check_bezout` sees A∘N + B∘D = I to rounding error.
//!
//! The sign of Eq. (16) follows SPEC §1: `ẋ = K(x)·(a·u − x) + d`. The paper prints
//! `(x − a·u)`, with which the open-loop plant is unstable and the Bezout identity
//! A∘N + B∘D = I of Eqs. (18), (20), (21) fails; `docs/MODEL.md` shows the evidence.
//!
//! # Example
//!
//! ```
//! use ipmc_plant::{Parameters, Plant};
//!
//! let plant = Plant::new(Parameters::default())?;
//! // The curvature output at x = 1 (SPEC §1 spot value).
//! assert!((plant.output(1.0) - 0.139_642_492_554).abs() < 1e-10);
//! // x = 0 is in the domain and evaluates to the continuous extension.
//! assert!((plant.gain_k(0.0) - 0.787_345).abs() < 1e-6);
//! // Open loop with u = 0 the state relaxes towards 0.
//! assert!(plant.rhs(1.0, 0.0, 0.0) < 0.0);
//!
//! // The Bezout identity A∘N + B∘D = I (SPEC §2) on a quasi-state with its exact derivative.
//! use ipmc_plant::{Denominator, InputController, Numerator, OutputController};
//! use operator::{Identity, Signal, check_bezout};
//! let w = Signal::sample_with_derivative(101, 0.01, |t: f64| 2.0 + t.sin(), f64::cos)?;
//! let check = check_bezout(
//!     &OutputController::new(plant),
//!     &Numerator::new(plant),
//!     &InputController::new(plant),
//!     &Denominator::new(plant),
//!     &Identity,
//!     &[w],
//! )?;
//! assert!(check.relative < 1e-12);
//! Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod error;
pub mod model;
mod operators;
mod params;

pub use crate::error::PlantError;
pub use crate::operators::{
    Denominator, InputController, Numerator, NumeratorUncertainty, OutputController,
};
pub use crate::params::{OutputAndGain, Parameters, Plant};
