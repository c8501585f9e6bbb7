//! The closed-loop experiments of the paper's Section 5.
//!
//! This crate provides the sampled-data simulator of SPEC §4 (zero-order hold at Ts, classical
//! RK4 on the IPMC plant of Eq. 16), the references and disturbances of Figs. 9–13, the three
//! compared controllers (ISMC-RRCF of Eqs. 22–23, PI-RRCF, PID) behind one trait, model
//! uncertainty (ΔN of Eq. 19 and relative Table 1 errors), the tracking metrics, the paper's
//! scenario as a TOML file; the `scenarios` command-line tool is the `ismc-rrcf-scenarios-cli` package.
//!
//! # Brief overview
//!
//! - Your own plant, the whole toolkit, nothing registered: write it once as an
//!   [`InputAffine`] plant (ẋ = f(x) + g(x)(u + d), y = h(x), with its Lie derivatives), or as
//!   any [`ContinuousPlant`]; put it in a [`ClosedLoop`] and a [`Setup`] with a [`Design`]
//!   ([`StateIsmc::design`]: Eq. 7 for any relative degree, anti-windup on; [`Pid::design`]),
//!   and [`tune_experiment`], [`tune_robust_experiment`] over [`Setup::family`],
//!   [`MonteCarlo::over`] and [`ise_floor_of`] run on it; a [`Trajectory`] ([`SmoothSteps`],
//!   [`Sine`]) gives the loop the reference and the law its derivatives from one definition.
//!   `examples/van_der_pol.rs` and `examples/servo.rs` are complete studies.
//! - [`ClosedLoop`] runs any [`Controller`] on a [`TruePlant`] with a reference and a
//!   disturbance (any [`Signal`], usually a [`Waveform`]) over a [`SimulationConfig`] grid,
//!   and returns a [`Run`]: an [`Outcome`] (`Completed`, `Diverged { t, reason }` or
//!   `Abandoned` by an early-stop [`Cutoff`]) and [`Metrics`] (ISE, IAE, ITAE, ITSE, control
//!   total variation, peak |u|, peak error after disturbance onsets). A [`Recorder`] receives
//!   the trajectory; `()` records nothing.
//! - The controllers: [`IsmcRrcf`] (built on `ismc::FirstOrderIsmc`), [`PiRrcf`] with its two
//!   [`Realization`]s, [`Pid`]; [`AnyController`] picks one of the IPMC's at run time
//!   ([`PendulumController`] one of the pendulum's).
//! - [`Scenario`] is a whole experiment as TOML (`scenarios/paper.toml`, embedded as
//!   [`Scenario::paper`]); [`Evaluator`] is the cheap gains → [`Run`] entry point for a tuner.
//! - [`tune`] tunes a controller's gains by PSO (SPEC §5) over
//!   [`ControllerKind::search_bounds`] with [`TuneSettings`], through [`TuningFitness`], the
//!   closed-loop cost as a monotone `pso::Fitness` with exact early abandon; it returns a
//!   [`TuneResult`].
//! - Robustness: an [`UncertaintySet`] (the optional `[uncertainty_set]` TOML section) draws
//!   seeded plants ([`Spread`] per quantity, sample i a pure function of (seed, i));
//!   [`MonteCarlo`] runs a controller over it in parallel, giving [`SampleRecord`]s, a
//!   [`MonteCarloSummary`] and [`Shard`]s that merge exactly; [`RobustFitness`] and
//!   [`tune_robust`] tune gains on nominal ISE + weight · [`Objective`] over a set;
//!   [`robustness_study`] runs [`StudyCase`]s nominally and over a set (fig14).
//! - Plants: a scenario's `[plant] kind` picks a registered [`PlantModel`] ([`PlantKind`],
//!   [`PlantConfig`]): the IPMC (default, `ipmc_plant::Parameters`) or the damped [`Pendulum`]
//!   ([`PendulumParameters`], `scenarios/pendulum.toml`), which takes [`StateIsmc`] (Eq. 7 with
//!   n = 2) and [`Pid`]. [`Scenario::evaluator_of`] gives an [`Evaluator`] on any plant;
//!   [`tune`] and [`MonteCarlo`] run the scenario's own plant.
//! - Speed: [`Evaluator::evaluate_lockstep`] runs a batch in lockstep, on the scalar kernel
//!   or, for IPMC batches of ISMC-RRCF, PI-RRCF or PID, on a vector kernel built for AVX-512, AVX2 and
//!   the portable baseline and chosen at run time ([`SimdPath`], [`InstructionSet`]); every
//!   path gives the same bits. Robust tuning races each candidate's samples worst first
//!   ([`SampleOrder`]), with the same tuned gains as in the given order.
//! - Sibling crates: `ipmc-plant` (the plant), `ismc` (the sliding mode law), `pso` (the tuner).
//!
//! # Example
//!
//! ```
//! use scenarios::{Criterion, Cutoff, Scenario};
//!
//! // The paper's scenario, 2 s of it.
//! let mut scenario = Scenario::paper();
//! scenario.simulation.horizon = 2.0;
//! let evaluator = scenario.evaluator()?;
//! let run = evaluator.evaluate(&[42.02, 90.68, 0.89, 0.34, 0.0013], None)?;
//! assert!(run.outcome.is_completed());
//! assert!(run.metrics.ise > 0.0 && run.metrics.ise < 1e-3);
//! // A tuner passes its best cost so far: a worse candidate stops early.
//! let cutoff = Cutoff::new(Criterion::Ise, run.metrics.ise / 2.0)?;
//! let worse = evaluator.evaluate(&[1.0, 1.0, 0.1, 0.34, 0.0013], Some(cutoff))?;
//! assert!(!worse.outcome.is_completed());
//! Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

/// The associated items `ALL`, `name` and `from_name` of a registry enum (the controllers',
/// the plants'), from its `Variant = "name"` list and the noun of its docs.
macro_rules! named_variants {
    ($noun:literal, $order:literal, $used:literal; $($variant:ident = $name:literal),*) => {
        #[doc = concat!("Every registered ", $noun, ", in registry order", $order, ".")]
        pub const ALL: &'static [Self] = &[$(Self::$variant),*];

        #[doc = concat!("The name used ", $used, ".")]
        #[must_use]
        pub const fn name(self) -> &'static str {
            match self {
                $(Self::$variant => $name,)*
            }
        }

        #[doc = concat!("The ", $noun, " called `name`, if one is registered.")]
        #[must_use]
        pub fn from_name(name: &str) -> Option<Self> {
            Self::ALL.iter().copied().find(|k| k.name() == name)
        }
    };
}

mod checkpoint;
mod constraint;
mod controller;
mod error;
mod experiment;
mod floor;
mod montecarlo;
mod plant;
mod robust;
mod scenario;
mod signal;
mod simulate;
mod stages;
mod study;
mod tuning;
mod uncertainty;
mod uncertainty_set;

pub use crate::checkpoint::{
    CHECKPOINT_FORMAT, CheckpointHeader, CheckpointHook, Checkpoints, TuneCheckpoint,
};
pub use crate::constraint::{Bound, ConstraintMetric, Constraints};
pub use crate::controller::{
    Action, AdaptiveIsmcRrcf, Controller, ControllerKind, Drives, FeedForward, Held, IsmcDesign,
    IsmcRrcf, Observation, PiGains, PiRrcf, Pid, PidDesign, PidGains, Realization, Registered,
    StateIsmc,
};
pub use crate::error::ScenarioError;
pub use crate::experiment::{Design, Experiment, Setup};
pub use crate::floor::{Floor, ise_floor, ise_floor_of};
pub use crate::montecarlo::{
    DIVERGED_PENALTY, Family, MonteCarlo, MonteCarloSummary, RunInfo, SampleOutcome, SampleRecord,
    SampleSource, ScenarioSamples, Shard, Stats, parse_records, quantile, record_line,
};
pub use crate::plant::{
    Affine, AnyController, ContinuousPlant, InputAffine, Pendulum, PendulumController,
    PendulumParameters, PlantConfig, PlantKind, PlantModel, PlantVisitor, StateOf, StateVector,
};
pub use crate::robust::{
    Objective, RobustCost, RobustFitness, RobustSettings, RobustTuneResult, SampleOrder,
    tune_robust, tune_robust_experiment, tune_robust_with_checkpoints, tune_robust_with_order,
};
pub use crate::scenario::{ControllerConfig, Evaluator, RealizationKind, Scenario, SwitchingKind};
pub use crate::signal::{Pulse, Signal, Sine, Sinusoid, SmoothSteps, Trajectory, Waveform};
pub use crate::simulate::{
    ClosedLoop, Criterion, Cutoff, DisturbancePeak, Divergence, InstructionSet, Metrics,
    ONSET_WINDOW, Outcome, Recorder, Run, Sample, SimdPath, SimulationConfig, convergence_time,
};
pub use crate::stages::{Actuator, Sensor};
pub use crate::study::{StudyCase, StudyResult, robustness_study};
pub use crate::tuning::{
    Failures, GainBound, TuneResult, TuneSettings, TuningFitness, run_swarm, tune, tune_experiment,
    tune_with_checkpoints,
};
pub use crate::uncertainty::{TruePlant, Uncertainty};
pub use crate::uncertainty_set::{Draw, Spread, UncertaintySet};
