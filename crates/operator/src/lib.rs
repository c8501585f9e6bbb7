//! Operators on signals for operator-based robust right coprime factorization (RRCF).
//!
//! Skeleton: the `Signal` type, the `Operator` trait, norms, the Lipschitz estimator and the
//! Bezout and robust-condition checkers are being built (issue 2). Nothing here works yet.

#![deny(missing_docs)]
