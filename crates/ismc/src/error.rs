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
    #[error(
        "gain `{name}` must be finite and >= 0, got {value}; give a non-negative number \
         (the paper tunes k = 42.02, ξ = 90.68, μ = 0.89, δ = 0.0013)"
    )]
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
    /// The number of sliding-surface coefficients c₁ … c_{n−1} does not match the relative degree.
    #[error(
        "a plant of relative degree {relative_degree} needs {expected} surface coefficients \
         c_1..c_(n-1) (Eq. 2), got {got}"
    )]
    WrongSurfaceCoefficientCount {
        /// The relative degree n.
        relative_degree: usize,
        /// n − 1.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A sliding-surface coefficient is not finite.
    #[error(
        "surface coefficient c_{index} (Eq. 2) must be finite, got {value}; choose finite \
         coefficients whose polynomial is Hurwitz, e.g. those of (λ + 1)^(n-1)"
    )]
    InvalidSurfaceCoefficient {
        /// Its index i in c_i, counted from 1 as in the paper.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The polynomial c₁ + c₂λ + … + c_{n−1}λ^{n−2} + λ^{n−1} of Eq. (2) has a root that is not
    /// in the open left half-plane, so the error does not converge on the sliding surface.
    #[error(
        "surface coefficients {coefficients:?} are not Hurwitz: the polynomial \
         c_1 + c_2 λ + ... + λ^(n-1) of Eq. (2) has the root {re} {im:+}i, whose real part is \
         not negative; choose coefficients whose roots all lie in the open left half-plane, \
         e.g. those of (λ + 1)^(n-1)"
    )]
    NotHurwitz {
        /// The coefficients c₁ … c_{n−1} as given.
        coefficients: Vec<f64>,
        /// Real part of the root with the largest real part.
        re: f64,
        /// Imaginary part of that root.
        im: f64,
    },
    /// The coefficients of Eq. (2) span too many orders of magnitude for double precision (or the
    /// eigenvalue iteration that locates an unstable root did not converge).
    #[error(
        "cannot check the surface polynomial with coefficients {0:?}: they span too many orders \
         of magnitude for double precision (or the root iteration did not converge); \
         rescale time or use coefficients of moderate size"
    )]
    RootsNotComputable(Vec<f64>),
    /// The sample period is not positive and finite.
    #[error(
        "time step must be positive and finite, got {0}; pass the control period in seconds \
         (SPEC §4 uses 0.001)"
    )]
    InvalidTimeStep(f64),
    /// An input of the reaching-time bound of Eq. (9), t₀ or s₀, is not finite.
    #[error(
        "the reaching-time bound of Eq. (9) needs a finite {name}, got {value}; pass the initial \
         time t0 and the sliding variable s0 = s(t0) of a run that has not diverged"
    )]
    NonFiniteBoundInput {
        /// `"t0"` or `"s0"`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
}
