//! A stabilizing particle swarm optimizer (paper Section 4, Algorithm 1, Eqs. 11–15).
//!
//! Skeleton: being built (issue 4). Nothing here works yet.

#![deny(missing_docs)]
