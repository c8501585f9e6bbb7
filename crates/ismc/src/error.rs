//! The crate's error type.

/// What can go wrong when configuring or evaluating a sliding mode controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IsmcError {
    /// The boundary layer Δ of Eq. (10) is not positive and finite.
    #[error(
        "boundary layer thickness must be positive and finite, got {0}; give a finite width \
         Δ > 0 (sat(s/Δ) and tanh(s/Δ) divide s by it)"
    )]
    InvalidBoundaryLayer(f64),
    /// The exponent p/q of the terminal term is not a ratio of odd integers with 0 < p < q.
    #[error(
        "terminal exponent p/q = {p}/{q} is invalid: p and q must be odd positive integers \
         with p < q, so that s^(p/q) is real and odd and the reaching time is finite"
    )]
    InvalidExponent {
        /// Numerator p.
        p: u32,
        /// Denominator q.
        q: u32,
    },
    /// A parameter of an adaptive boundary layer is out of range.
    #[error(
        "adaptive boundary layer: `{name}` = {value} is invalid; it needs \
         0 < boundary_layer_min <= boundary_layer <= boundary_layer_max < inf and a \
         positive finite boundary_bandwidth lambda [1/s] (a constant drive k settles the \
         width at k/lambda, so lambda = k/boundary_layer holds it at boundary_layer)"
    )]
    InvalidAdaptiveBoundaryLayer {
        /// Which parameter: `boundary_layer` (Δ(0)), `boundary_layer_min`,
        /// `boundary_layer_max` or `boundary_bandwidth` (λ).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A gain is negative or not finite.
    #[error("gain `{name}` must be finite and >= 0, got {value}; give a non-negative number")]
    InvalidGain {
        /// Which gain (in words, e.g. `switching_gain` for ξ).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The surface gain c of Eq. (22) is not positive and finite (the control law divides by it).
    #[error(
        "surface gain `surface_gain` (c, Eq. 22) must be positive and finite, got {0}; the \
         control law divides by c, so give a number > 0"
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
    /// The input gain c_n·L_g L_f^{n−1} h(x) of Eq. (7) (c·L_g h of Eq. (23) for
    /// [`FirstOrderIsmc`](crate::FirstOrderIsmc); L_g L_f^{n−1} h itself when c_n = 1, the
    /// default of [`SlidingSurface::new`](crate::SlidingSurface::new)) is non-zero and finite
    /// but too small to solve the law for u.
    ///
    /// The threshold: |gain| must be at least [`f64::MIN_POSITIVE`] = 2.2250738585072014e-308,
    /// the smallest normal `f64`, and large enough that u = −numerator/gain is finite
    /// (|gain| ≥ |numerator|/[`f64::MAX`], up to rounding). Below `f64::MIN_POSITIVE` a float is
    /// subnormal: it carries fewer than 53 significant bits (1e-310 keeps 45), so the gain is
    /// no longer known to the precision of the rest of the law, and below 1/`f64::MAX` ≈
    /// 5.6e-309 even 1/gain overflows. From `f64::MIN_POSITIVE` on the division is correctly
    /// rounded, and whether u is finite depends on the numerator alone, which the second
    /// condition checks. The threshold is the limit of the number format, not a guess at the
    /// plant's scale, so no plant is refused for the units it is written in.
    #[error(
        "input gain c_n·L_g L_f^(n-1) h = {gain:e} is too small to solve the control law for \
         u: its magnitude must be at least {threshold:e} (a normal float, >= f64::MIN_POSITIVE, \
         and large enough that u = -numerator/gain is finite); the plant is close to losing \
         its relative degree at this state: end the run, or scale the plant's input so that \
         its gain is larger"
    )]
    InputGainTooSmall {
        /// The divisor c_n·L_g L_f^{n−1} h (c·L_g h for `FirstOrderIsmc`).
        gain: f64,
        /// The smallest |gain| this evaluation accepts: [`f64::MIN_POSITIVE`], or
        /// |numerator|/[`f64::MAX`] if that is larger.
        threshold: f64,
    },
    /// Every input of the control law is finite and its input gain is accepted, but the
    /// numerator c_n L_f^n h + Σ c_j ė_j − c_n y_d^{(n)} + δ·e₁ + k·s + ξ·sw(s) + μ·s^{p/q} of
    /// Eq. (7) / (23) overflows `f64`: the gains times the errors exceed the float range.
    #[error(
        "the numerator of the control law overflows to {numerator} (sliding variable \
         s = {sliding_variable}) although every input is finite: the gains times the errors \
         exceed the float range; use smaller gains, or measure the output in larger units"
    )]
    NumeratorOverflow {
        /// The numerator as computed (±∞ or NaN).
        numerator: f64,
        /// The sliding variable s it was computed from.
        sliding_variable: f64,
    },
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
    /// With δ = 0: the polynomial c₁ + c₂λ + … + c_{n−1}λ^{n−2} + c_nλ^{n−1} of Eq. (2) has a
    /// root that is not in the open left half-plane, so the error does not converge on the
    /// sliding surface. (With the `std` feature; without it, `RouthHurwitzRefused`.)
    #[cfg(feature = "std")]
    #[error(
        "surface coefficients {coefficients:?} are not Hurwitz: the polynomial \
         c_1 + c_2 λ + ... + c_n λ^(n-1) of Eq. (2) has the root {re} {im:+}i, whose real part \
         is not negative; choose coefficients whose roots all lie in the open left half-plane, \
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
    /// With δ > 0: on s = 0 the error obeys c_nλⁿ + c_{n−1}λ^{n−1} + … + c₁λ + δ = 0 (Eq. 2
    /// differentiated), and that polynomial has a root that is not in the open left half-plane.
    /// (With the `std` feature; without it, `RouthHurwitzRefused`.)
    #[cfg(feature = "std")]
    #[error(
        "the sliding dynamics are not Hurwitz: with c_1..c_(n-1) = {coefficients:?}, \
         c_n = {surface_gain} and integral gain δ = {integral_gain}, the error on s = 0 obeys \
         c_n λ^n + c_(n-1) λ^(n-1) + ... + c_1 λ + δ = 0 (Eq. 2 differentiated), which has the \
         root {re} {im:+}i, whose real part is not negative; lower δ or raise the coefficients \
         (for n = 3 the condition is c_1·c_2 > δ·c_3), e.g. those of c_n·(λ + a)^n with \
         δ = c_n·a^n"
    )]
    SlidingDynamicsNotHurwitz {
        /// The coefficients c₁ … c_{n−1} as given.
        coefficients: Vec<f64>,
        /// c_n, the top coefficient (surface gain).
        surface_gain: f64,
        /// δ, the integral gain.
        integral_gain: f64,
        /// Real part of the root with the largest real part.
        re: f64,
        /// Imaginary part of that root.
        im: f64,
    },
    /// The coefficients of Eq. (2) span too many orders of magnitude for double precision (or the
    /// eigenvalue iteration that locates an unstable root did not converge). (With the `std`
    /// feature; without it, `RouthHurwitzNotComputable`.)
    #[cfg(feature = "std")]
    #[error(
        "cannot check the surface polynomial with coefficients {0:?}: they span too many orders \
         of magnitude for double precision (or the root iteration did not converge); \
         rescale time or use coefficients of moderate size"
    )]
    RootsNotComputable(Vec<f64>),
    /// Without the `std` feature: the Routh–Hurwitz test refused the sliding dynamics (the
    /// polynomial of `NotHurwitz` for δ = 0, of `SlidingDynamicsNotHurwitz` for δ > 0), which
    /// then has a root that is not in the open left half-plane. Locating that root needs the
    /// eigenvalue solver and the coefficient list of `std` builds, which return those two
    /// variants instead and never this one.
    #[error(
        "the sliding dynamics of the surface of relative degree {relative_degree} with \
         c_n = {surface_gain} and integral gain δ = {integral_gain} are not Hurwitz \
         (Routh–Hurwitz test): c_n λ^n + c_(n-1) λ^(n-1) + ... + c_1 λ + δ (δ > 0), or \
         c_n λ^(n-1) + ... + c_1 (δ = 0), of Eq. (2) has a root whose real part is not negative \
         (built without `std`, the root is not located); choose coefficients whose roots all lie \
         in the open left half-plane, e.g. those of c_n·(λ + a)^n with δ = c_n·a^n"
    )]
    RouthHurwitzRefused {
        /// The relative degree n.
        relative_degree: usize,
        /// c_n, the top coefficient (surface gain).
        surface_gain: f64,
        /// δ, the integral gain.
        integral_gain: f64,
    },
    /// Without the `std` feature: the coefficients of Eq. (2) span too many orders of magnitude
    /// for the Routh–Hurwitz test in double precision (`std` builds return
    /// `RootsNotComputable` instead, with the coefficients, and never this one).
    #[error(
        "cannot check the surface polynomial of relative degree {relative_degree} with \
         c_n = {surface_gain} and integral gain δ = {integral_gain}: its coefficients span too \
         many orders of magnitude for double precision; rescale time or use coefficients of \
         moderate size"
    )]
    RouthHurwitzNotComputable {
        /// The relative degree n.
        relative_degree: usize,
        /// c_n, the top coefficient (surface gain).
        surface_gain: f64,
        /// δ, the integral gain.
        integral_gain: f64,
    },
    /// A value the control law of Eq. (7) reads from the plant or the reference is NaN or ±∞
    /// (the integral is then left unchanged).
    #[error(
        "{quantity} of order {order} is {value}, not finite: the control law (Eq. 7) cannot be \
         evaluated; the plant state has diverged, or the plant's `AffinePlant` methods or the \
         reference returned a non-finite value: end the run, or fix the state or the reference"
    )]
    NonFiniteInput {
        /// What it is: `"output derivative y^(i)"` (from `output_derivatives`),
        /// `"drift L_f^n h"` (from `lie_f_n_h`, or the `lie_f_h` of
        /// [`FirstOrderIsmc::control`](crate::FirstOrderIsmc::control)) or
        /// `"reference derivative y_d^(i)"`; for `FirstOrderIsmc::control`, which takes them as
        /// numbers, also `"error e_1"` and `"sliding variable s"` (order 0).
        quantity: &'static str,
        /// The derivative order i (n for L_f^n h and y_d^(n)).
        order: usize,
        /// The offending value.
        value: f64,
    },
    /// An error integral I = ∫e₁ to set is not finite.
    #[error(
        "the error integral must be finite, got {0}; pass a finite value (placing s at 0 gives \
         ±∞ when δ is too small for the error at hand)"
    )]
    InvalidIntegral(f64),
    /// The error integral I = ∫e₁ that the control law reads is NaN or ±∞: the `integral`
    /// argument of [`Ismc::control`](crate::Ismc::control), or, in
    /// [`Ismc::step`](crate::Ismc::step) and
    /// [`Ismc::step_with_anti_windup`](crate::Ismc::step_with_anti_windup), the update
    /// I + e₁·dt, which overflowed (the controller's integral is then left as it was, so it is
    /// always finite).
    #[error(
        "the error integral I = {value} is not finite, so the sliding variable s = ... + δ·I \
         (Eq. 2) cannot be evaluated: pass a finite integral; if a step's update I + e1·dt \
         overflowed (e1 or dt too large), the controller kept its previous integral: end the \
         run, or reset it, or set a finite integral"
    )]
    NonFiniteIntegral {
        /// The offending integral.
        value: f64,
    },
    /// The integral cannot place s at 0 because it does not enter s (δ = 0).
    #[error(
        "the integral gain δ is 0, so no error integral puts s on the surface s = 0: use δ > 0, \
         or start from the integral 0"
    )]
    NoIntegralGain,
    /// Input limits with lower ≥ upper or a NaN bound.
    #[error(
        "input limits need lower < upper (each may be infinite, neither NaN), got \
         [{lower}, {upper}]; give the actuator's range, e.g. [-2, 2], or InputLimits::UNBOUNDED"
    )]
    InvalidInputLimits {
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// The sample period is not positive and finite.
    #[error(
        "time step must be positive and finite, got {0}; pass the control period in seconds \
         (the time between two calls of the controller)"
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

#[cfg(test)]
mod tests {
    use super::IsmcError;

    /// The messages of the configuration errors state each rule in terms of the user's own
    /// values, without the settings of the paper this crate implements.
    #[test]
    fn messages_quote_no_paper_settings() {
        let errors = [
            IsmcError::InvalidBoundaryLayer(0.0),
            IsmcError::InvalidExponent { p: 4, q: 7 },
            IsmcError::InvalidAdaptiveBoundaryLayer {
                name: "boundary_bandwidth",
                value: 0.0,
            },
            IsmcError::InvalidGain {
                name: "reaching_gain",
                value: -1.0,
            },
            IsmcError::InvalidSurfaceGain(0.0),
            IsmcError::InvalidTimeStep(0.0),
        ];
        for error in errors {
            let message = error.to_string();
            for setting in [
                "paper", "SPEC", "42.02", "90.68", "0.89", "0.0013", "0.34", "0.05", "5/7",
                "1813.6", "0.001",
            ] {
                assert!(!message.contains(setting), "{message:?} quotes {setting:?}");
            }
        }
    }
}
