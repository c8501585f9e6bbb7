//! Finite-time integral sliding mode control (paper Section 3, Eqs. 2–10, 22–23).
//!
//! WIP front door.

#![deny(missing_docs)]

mod controller;
mod error;
mod gains;
mod plant;
mod surface;
mod switching;

pub use crate::controller::{ControlOutput, Ismc, ReachingLaw};
pub use crate::error::IsmcError;
pub use crate::gains::{FirstOrderIsmc, IsmcGains};
pub use crate::plant::{AffinePlant, Reference};
pub use crate::surface::SlidingSurface;
pub use crate::switching::{OddPower, Switching, reaching_time_bound};
