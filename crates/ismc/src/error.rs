//! The crate's error type.

/// What can go wrong when configuring or evaluating a sliding mode controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IsmcError {
    /// The boundary layer Δ of Eq. (10) is not positive and finite.
    #[error("boundary layer thickness must be positive and finite, got {0}; the paper uses 0.05")]
    InvalidBoundaryLayer(f64),
    /// The exponent p/q of the terminal term is not a ratio of odd integers with 0 < p < q.
    #[error(
        "terminal exponent p/q = {p}/{q} is invalid: p and q must be odd positive integers \
         with p < q (the paper uses 5/7)"
    )]
    InvalidExponent {
        /// Numerator p.
        p: u32,
        /// Denominator q.
        q: u32,
    },
    /// A gain is negative or not finite.
    #[error("gain `{name}` must be finite and >= 0, got {value}")]
    InvalidGain {
        /// Which gain (in words, e.g. `switching_gain` for ξ).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The surface gain c of Eq. (22) is not positive and finite (the control law divides by it).
    #[error(
        "surface gain `surface_gain` (c, Eq. 22) must be positive and finite, got {0}; the paper uses 0.34"
    )]
    InvalidSurfaceGain(f64),
    /// A gain vector does not have the expected number of entries.
    #[error(
        "expected {expected} gains in the order k, ξ, μ, c, δ \
         (reaching, switching, terminal, surface, integral), got {got}"
    )]
    WrongGainCount {
        /// How many values were expected.
        expected: usize,
        /// How many values were given.
        got: usize,
    },
    /// The input gain L_g L_f^{n−1} h(x) is zero or not finite, so the control law of
    /// Eq. (7) / (23) cannot be solved for u.
    #[error(
        "input gain L_g L_f^(n-1) h = {0} is zero or not finite: the control law cannot be solved \
         for u at this state (the plant is not of the declared relative degree here)"
    )]
    SingularInputGain(f64),
}
