//! Finite-time integral sliding mode control (paper Section 3, Eqs. 2–10, 22–23).
//!
//! Skeleton: switching functions, the odd power and the Eq. (9) bound exist; the plant
//! trait, sliding surface and generic control law are being built (issue 3).

#![deny(missing_docs)]

mod error;
mod switching;

pub use crate::error::IsmcError;
pub use crate::switching::{OddPower, Switching, reaching_time_bound};
