//! The crate's error type.

/// What can go wrong when building signals, applying operators or running a check.
///
/// Float values are carried as `f64` whatever the signal's float type, so the error type
/// does not depend on it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OperatorError {
    /// A signal needs at least one sample.
    #[error("a signal needs at least one sample, got none; sample it over a non-empty time span")]
    EmptySignal,
    /// The sampling step is zero, negative or not finite.
    #[error(
        "the sampling step must be positive and finite, got {step}; \
         pass the time between two samples (for example 0.001)"
    )]
    InvalidStep {
        /// The offending step.
        step: f64,
    },
    /// A sample (of the values or of the derivative channel) is NaN or infinite.
    #[error(
        "{channel} sample {index} is not finite ({value}); signals hold finite numbers only: \
         check the samples given, or the operator that produced them (it overflowed or its \
         input left the region where it is defined)"
    )]
    NonFinite {
        /// `"value"` or `"derivative"`.
        channel: &'static str,
        /// Index of the sample.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Two sample sequences that must have the same length do not.
    #[error(
        "length mismatch: expected {expected} samples, got {found}; \
         signals combined pointwise must be sampled on the same grid"
    )]
    LengthMismatch {
        /// The length of the first signal (or of the values).
        expected: usize,
        /// The other length.
        found: usize,
    },
    /// Two signals combined pointwise have different sampling steps.
    #[error(
        "step mismatch: expected {expected}, got {found}; \
         signals combined pointwise must be sampled on the same grid"
    )]
    StepMismatch {
        /// The step of the first signal.
        expected: f64,
        /// The other step.
        found: f64,
    },
    /// A sample lies outside the domain of the operator applied to it.
    #[error(
        "sample {index} = {value} is outside the operator's domain ({domain}); \
         keep the input signal inside it"
    )]
    OutOfDomain {
        /// Index of the sample.
        index: usize,
        /// The offending value.
        value: f64,
        /// The domain, in words (for example `"x >= 0"`).
        domain: &'static str,
    },
    /// A check was given no signals to evaluate.
    #[error("{check} needs at least one signal, got none; pass a non-empty slice of signals")]
    NoSignals {
        /// Which check.
        check: &'static str,
    },
    /// A setting or parameter is out of its range.
    #[error("`{name}` = {value} is invalid: {expected}")]
    InvalidParameter {
        /// The setting's name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What it should be.
        expected: &'static str,
    },
    /// A norm of two signals' difference exceeds the float range (a huge finite-difference
    /// derivative, for example), so their Lipschitz ratio cannot be formed.
    #[error(
        "the {norm} norm of the difference of two signals exceeds the float range; \
         scale the signals down or sample them more coarsely"
    )]
    NormOverflow {
        /// The norm that overflowed.
        norm: crate::Norm,
    },
    /// The Lipschitz estimator found no pair of distinct signals.
    #[error(
        "the Lipschitz estimator found no pair of distinct signals among {pairs} pairs; \
         the generator must produce different signals for different indices"
    )]
    NoDistinctPairs {
        /// How many pairs were tried.
        pairs: usize,
    },
}
