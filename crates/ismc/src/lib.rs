//! Finite-time integral sliding mode control (paper Section 3, Eqs. 2–10, 22–23).
//!
//! Skeleton: switching functions, the odd power, the Eq. (9) bound and the first-order law of
//! Eqs. (22)–(23) exist; the plant trait, sliding surface and generic control law are being built
//! (issue 3).

#![deny(missing_docs)]

mod error;
mod gains;
mod switching;

pub use crate::error::IsmcError;
pub use crate::gains::{FirstOrderIsmc, IsmcGains};
pub use crate::switching::{OddPower, Switching, reaching_time_bound};
