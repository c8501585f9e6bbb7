//! The closed-loop experiments of the paper's Section 5.
//!
//! Skeleton: the simulator, references, disturbances, controllers and metrics are being
//! built (issue 3). Nothing here works yet.

#![deny(missing_docs)]
