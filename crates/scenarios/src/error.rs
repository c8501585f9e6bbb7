//! The crate's error type.

use ipmc_plant::PlantError;
use ismc::IsmcError;
use pso::PsoError;

use crate::Divergence;

/// What can go wrong when building a scenario, a controller or a simulation.
///
/// A run that goes wrong (a state leaving the domain, a non-finite control) is not an error:
/// it is an [`crate::Outcome::Diverged`] with its time and [`crate::Divergence`] reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The control period Ts is not positive and finite.
    #[error(
        "control period ts must be positive and finite (seconds), got {0}; give the sampling \
         period of your controller"
    )]
    InvalidPeriod(f64),
    /// The horizon is not positive and finite, shorter than half a control period, or longer
    /// than 2³² control periods.
    #[error(
        "simulation horizon must be positive, finite and at least one control period \
         (seconds), got {0}, and horizon/ts at most 2^32 periods"
    )]
    InvalidHorizon(f64),
    /// Zero RK4 sub-steps per control period.
    #[error(
        "substeps (RK4 steps per control period) must be at least 1, got {0}; use more for a \
         plant faster than the control period"
    )]
    InvalidSubsteps(u32),
    /// A plant parameter is not valid.
    #[error("{plant} parameter `{name}` must be finite, got {value}")]
    InvalidPlantParameter {
        /// The plant.
        plant: &'static str,
        /// The parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An actuator setting is not valid.
    #[error(
        "actuator `{what}` = {value} is invalid: the limits need lower <= 0 <= upper with \
         lower < upper (use -inf/inf for none), the rate limit must be positive (inf for none)"
    )]
    InvalidActuator {
        /// `lower`, `upper` or `rate_limit`.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A sensor setting is not valid.
    #[error("sensor `{what}` must be finite and >= 0, got {value}; 0 switches it off")]
    InvalidSensor {
        /// `noise`, `state_noise` or `quantization`.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A controller gain is negative or not finite.
    #[error(
        "{controller} gain `{name}` must be finite and >= 0, got {value}; give a non-negative \
         number"
    )]
    InvalidGain {
        /// The controller (`pi-rrcf`, `pid`).
        controller: &'static str,
        /// The gain's name (`proportional_gain`, …).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A gain list of the wrong length.
    #[error("{controller} takes {expected} gains ({order}), got {got}")]
    WrongGainCount {
        /// The controller.
        controller: &'static str,
        /// How many gains it takes.
        expected: usize,
        /// Their order.
        order: &'static str,
        /// How many were given.
        got: usize,
    },
    /// A filter time constant (τ of PI-RRCF `measured`, τ_d of PID) is not positive and finite.
    #[error(
        "filter time constant `{name}` must be positive and finite (seconds), got {value}; \
         the defaults are tau = 0.05 and derivative_filter = 0.01"
    )]
    InvalidTimeConstant {
        /// `tau` or `derivative_filter`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An option that the chosen controller does not use.
    #[error("option `{option}` does not apply to controller `{controller}`; remove it")]
    NotApplicable {
        /// The option.
        option: &'static str,
        /// The controller.
        controller: &'static str,
    },
    /// A controller that the scenario's plant does not take (ISMC-RRCF and PI-RRCF are built
    /// on the IPMC's model).
    #[error(
        "controller `{controller}` does not drive the `{plant}` plant; that plant takes: \
         {takes}"
    )]
    WrongController {
        /// The controller asked for.
        controller: &'static str,
        /// The scenario's plant.
        plant: &'static str,
        /// The controllers the plant takes, comma separated.
        takes: String,
    },
    /// A setting or an operation that the scenario's plant does not have (the output
    /// uncertainty ΔN of the IPMC on the pendulum, robust tuning on a plant other than the
    /// IPMC).
    #[error("{what} is not available for the `{plant}` plant; {hint}")]
    NotForPlant {
        /// What was asked for.
        what: &'static str,
        /// The scenario's plant.
        plant: &'static str,
        /// What to do instead.
        hint: &'static str,
    },
    /// A parameter name that the scenario's plant does not have.
    #[error("the `{plant}` plant has no parameter `{name}`; its parameters are: {names}")]
    UnknownPlantParameter {
        /// The plant.
        plant: &'static str,
        /// The unknown name.
        name: String,
        /// Its parameters, comma separated.
        names: String,
    },
    /// An ISMC setting (gains, boundary layer) is invalid.
    #[error(transparent)]
    Ismc(#[from] IsmcError),
    /// A plant parameter is invalid or unknown.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// A relative parameter error or the output uncertainty Δ is not usable.
    #[error(
        "uncertainty `{name}` = {value} is invalid: relative errors must be finite and > -1, \
         the output uncertainty Δ (Eq. 19) finite"
    )]
    InvalidUncertainty {
        /// The parameter name, or `output` for Δ.
        name: String,
        /// The offending value.
        value: f64,
    },
    /// A reference or disturbance component is invalid.
    #[error("waveform `{field}` entry {index}: {reason}, got {value}")]
    InvalidWaveform {
        /// The component list (`steps`, `pulses`, …).
        field: &'static str,
        /// The entry's index in its list.
        index: usize,
        /// The offending value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// An early-stop cutoff that is NaN or negative.
    #[error("early-stop cutoff must be >= 0 and not NaN (use +inf for none), got {0}")]
    InvalidCutoff(f64),
    /// A scenario file that does not parse or does not match the schema. The message
    /// names the key and gives its line and column.
    #[error("scenario {source_name}: {message}")]
    Toml {
        /// The file (or `<paper>` for the embedded scenario).
        source_name: String,
        /// The parser's message, with line, column and the offending key.
        message: String,
    },
    /// An uncertainty set's setting is invalid (a spread, the sample count, a relative error
    /// that can reach −1).
    #[error("uncertainty set `{name}`: {reason}")]
    InvalidUncertaintySet {
        /// The setting (`samples`, `uniform`, a parameter name, …).
        name: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// Monte Carlo records that do not parse, belong to different runs, or miss or repeat a
    /// sample.
    #[error("Monte Carlo records: {message}")]
    Records {
        /// What is wrong, with the file and line.
        message: String,
    },
    /// A robust tuning setting (the weight of the robust term, a quantile, k of mean + k·std)
    /// is out of range.
    #[error("robust setting `{name}` = {value} is invalid: {reason}")]
    InvalidRobustSetting {
        /// The setting.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// A shard `I/N` with N = 0 or I >= N.
    #[error("shard {index}/{count} is invalid: use I/N with 0 <= I < N (0-based)")]
    InvalidShard {
        /// I.
        index: usize,
        /// N.
        count: usize,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// Every evaluation of a tuning failed, so the swarm learned nothing and has no gains to
    /// return: `reason` is the failure at the swarm's last best position (evaluated once more).
    #[error(
        "every one of the tuning's {evaluations} evaluations failed, so it has no gains; at the \
         swarm's best position: {reason}. Try another seed or more particles, and check that the \
         search box has one bound per gain of the controller and that the scenario's loop can \
         run at all (simulate one gain set first)"
    )]
    EveryEvaluationFailed {
        /// The evaluations made.
        evaluations: usize,
        /// Why the evaluation at the best position failed.
        reason: String,
    },
    /// A search box that does not fit the controller design ([`crate::Setup::with_bounds`]).
    #[error("search box: {0}")]
    InvalidBounds(String),
    /// A tuning candidate's closed-loop run diverged (the swarm ranks it +∞ and counts it).
    #[error("the closed loop diverged at t = {t} s: {reason}")]
    Diverged {
        /// When.
        t: f64,
        /// Why.
        reason: Divergence,
    },
    /// A tuning checkpoint was made by another run: another format, version, controller,
    /// scenario or tuning setting. Resuming it would not give the run's result.
    #[error(
        "the checkpoint belongs to another tuning run: its {field} is {saved}, this run's is \
         {current}; resume with the options it was made with, or delete it to start over"
    )]
    CheckpointMismatch {
        /// The first setting that differs (`seed`, `scenario`, `version`, …).
        field: &'static str,
        /// The checkpoint's value (a fingerprint for the scenario and options).
        saved: String,
        /// This run's value.
        current: String,
    },
    /// A tuning checkpoint that does not parse or is inconsistent (truncated, edited, or not a
    /// checkpoint).
    #[error("invalid checkpoint: {reason}; delete it to start over")]
    InvalidCheckpoint {
        /// What is wrong.
        reason: String,
    },
    /// A tuning constraint cannot be read or is out of range.
    #[error("constraint `{spec}`: {reason}")]
    InvalidConstraint {
        /// The constraint as given.
        spec: String,
        /// What is wrong and how to write it.
        reason: String,
    },
    /// The PSO settings of a tuning run are invalid.
    #[error("PSO settings: {0}")]
    Pso(#[from] PsoError),
}
