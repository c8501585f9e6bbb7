//! The crate's error type.

/// What can go wrong when building or evaluating the IPMC model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// A Table 1 parameter is zero, negative or not finite.
    #[error(
        "IPMC parameter `{name}` must be positive and finite, got {value}; \
         give it in SI units (Table 1 of the paper lists the defaults)"
    )]
    InvalidParameter {
        /// The parameter's field name in [`crate::Parameters`].
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A constant derived from valid parameters (a, b, S, κ, L_g h or a coefficient of K(x) or
    /// N(x)) is zero or not finite: the parameters are too extreme together for `f64`.
    #[error(
        "the IPMC constant {name} derived from the parameters is {value}, not positive and \
         finite; the parameters are valid one by one but too extreme together: check that \
         they are in SI units (Table 1 of the paper lists the defaults)"
    )]
    DerivedOutOfRange {
        /// The derived constant, with its formula (for example `"b = F²C⁻/(RT·Ke)"`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// No Table 1 parameter has this name.
    #[error(
        "unknown IPMC parameter `{name}`; the names are length, thickness, width, temperature, \
         electrode_resistance, diffusion_resistance, youngs_modulus, coupling_constant, \
         anion_concentration, faraday, gas_constant, dielectric_constant"
    )]
    UnknownParameter {
        /// The name that was asked for.
        name: String,
    },
    /// A state outside the model's domain x ≥ 0, or not finite.
    #[error(
        "IPMC state x = {value} is outside the model's domain (x must be finite and >= 0); \
         the trajectory has left the physical region, treat the run as diverged"
    )]
    OutOfDomain {
        /// The offending state.
        value: f64,
    },
}
