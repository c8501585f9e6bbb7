//! Checkpoints of a tuning run ([`crate::tune_with_checkpoints`],
//! [`crate::tune_robust_with_checkpoints`]): the swarm's [`pso::State`] after a generation, the
//! work counters the swarm does not keep, and a header that says which run it belongs to.
//!
//! The library writes no file: it hands each checkpoint to the caller's hook
//! ([`Checkpoints`]), and offers [`TuneCheckpoint::to_json`] / [`TuneCheckpoint::from_json`].
//! A resumed run is bit-identical to the uninterrupted one (except its wall time), because the
//! swarm's state restores exactly ([`pso::Pso::resume`]) and every other number of the result
//! (evaluations, abandoned, failed, simulated periods) is carried in the checkpoint.

use std::collections::BTreeMap;
use std::num::NonZeroUsize;

use serde::{Deserialize, Serialize};

use crate::montecarlo::fnv1a;
use crate::{ControllerConfig, RobustSettings, Scenario, ScenarioError, TuneSettings};

/// The checkpoint format written by this version; a checkpoint of another format is refused.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// Which tuning run a checkpoint belongs to. Every field must match on resume; the first that
/// differs is named in [`ScenarioError::CheckpointMismatch`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CheckpointHeader {
    /// [`CHECKPOINT_FORMAT`] of the writer.
    pub format: u32,
    /// The `ismc-rrcf-scenarios` version of the writer (a new version may simulate other
    /// bits).
    pub version: String,
    /// The controller's name.
    pub controller: String,
    /// 64-bit FNV-1a (hex) of the controller's options as parsed (its gains excluded: the
    /// swarm supplies them).
    pub controller_options: String,
    /// 64-bit FNV-1a (hex) of the scenario as parsed (its controller and uncertainty set
    /// excluded: they have their own fields).
    pub scenario: String,
    /// The swarm's seed.
    pub seed: u64,
    /// Swarm size m.
    pub particles: usize,
    /// G_max.
    pub generations: usize,
    /// The criterion minimized.
    pub criterion: String,
    /// Whether early abandon is on (it changes the work counters, not the gains).
    pub early_abandon: bool,
    /// Particles per evaluation batch.
    pub batch_size: usize,
    /// `none`, or 64-bit FNV-1a (hex) of the robust settings (set, objective, weight).
    pub robust: String,
}

impl CheckpointHeader {
    /// The header of a tuning of `controller` on `scenario` with `settings` (and `robust`).
    #[must_use]
    pub fn new(
        scenario: &Scenario,
        controller: &ControllerConfig,
        settings: &TuneSettings,
        robust: Option<&RobustSettings>,
    ) -> Self {
        let mut bare = scenario.clone();
        bare.controller = ControllerConfig::new(controller.kind, Vec::new());
        bare.uncertainty_set = None;
        let options = ControllerConfig {
            gains: Vec::new(),
            ..controller.clone()
        };
        Self {
            format: CHECKPOINT_FORMAT,
            version: env!("CARGO_PKG_VERSION").to_owned(),
            controller: controller.kind.name().to_owned(),
            controller_options: format!("{:016x}", fnv1a(&format!("{options:?}"))),
            scenario: format!("{:016x}", fnv1a(&format!("{bare:?}"))),
            seed: settings.seed,
            particles: settings.particles,
            generations: settings.generations,
            criterion: format!("{:?}", settings.criterion),
            early_abandon: settings.early_abandon,
            batch_size: settings.batch_size,
            robust: robust.map_or_else(
                || "none".to_owned(),
                |r| format!("{:016x}", fnv1a(&format!("{r:?}"))),
            ),
        }
    }

    /// The first field that differs between `self` (the checkpoint's) and `current` (this
    /// run's), as `(name, saved, current)`.
    #[must_use]
    pub fn first_difference(&self, current: &Self) -> Option<(&'static str, String, String)> {
        let fields: [(&'static str, String, String); 12] = [
            (
                "format",
                self.format.to_string(),
                current.format.to_string(),
            ),
            ("version", self.version.clone(), current.version.clone()),
            (
                "controller",
                self.controller.clone(),
                current.controller.clone(),
            ),
            (
                "controller options",
                self.controller_options.clone(),
                current.controller_options.clone(),
            ),
            ("scenario", self.scenario.clone(), current.scenario.clone()),
            ("seed", self.seed.to_string(), current.seed.to_string()),
            (
                "particles",
                self.particles.to_string(),
                current.particles.to_string(),
            ),
            (
                "generations",
                self.generations.to_string(),
                current.generations.to_string(),
            ),
            (
                "criterion",
                self.criterion.clone(),
                current.criterion.clone(),
            ),
            (
                "early abandon",
                self.early_abandon.to_string(),
                current.early_abandon.to_string(),
            ),
            (
                "batch size",
                self.batch_size.to_string(),
                current.batch_size.to_string(),
            ),
            (
                "robust settings",
                self.robust.clone(),
                current.robust.clone(),
            ),
        ];
        fields.into_iter().find(|(_, saved, now)| saved != now)
    }
}

/// A tuning run after a generation: its header, the swarm's state and the work counters.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TuneCheckpoint {
    header: CheckpointHeader,
    /// Control periods simulated up to this generation (the fitness counts them; the swarm
    /// does not).
    simulated_periods: u64,
    /// Wall-clock time of the run so far \[s\] (reported, never compared).
    wall_seconds: f64,
    /// The failed evaluations so far, per reason (absent in checkpoints written before they
    /// were counted, and when none failed).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    failures: BTreeMap<String, usize>,
    state: pso::State,
}

impl TuneCheckpoint {
    pub(crate) fn new(
        header: CheckpointHeader,
        state: pso::State,
        simulated_periods: u64,
        wall_seconds: f64,
        failures: BTreeMap<String, usize>,
    ) -> Self {
        Self {
            header,
            simulated_periods,
            wall_seconds,
            failures,
            state,
        }
    }

    /// The failed evaluations up to [`TuneCheckpoint::generation`], per reason.
    #[must_use]
    pub fn failures(&self) -> &BTreeMap<String, usize> {
        &self.failures
    }

    /// Which run it belongs to.
    #[must_use]
    pub fn header(&self) -> &CheckpointHeader {
        &self.header
    }

    /// The last generation run, `G`.
    #[must_use]
    pub fn generation(&self) -> usize {
        self.state.generation()
    }

    /// Whether the run had finished (a stopping rule fired at [`TuneCheckpoint::generation`]).
    #[must_use]
    pub fn finished(&self) -> bool {
        self.state.stop_reason().is_some()
    }

    /// Control periods simulated up to [`TuneCheckpoint::generation`].
    #[must_use]
    pub fn simulated_periods(&self) -> u64 {
        self.simulated_periods
    }

    /// Wall-clock time of the run up to [`TuneCheckpoint::generation`] \[s\].
    #[must_use]
    pub fn wall_seconds(&self) -> f64 {
        self.wall_seconds
    }

    /// The swarm's state.
    #[must_use]
    pub fn state(&self) -> &pso::State {
        &self.state
    }

    pub(crate) fn into_parts(
        self,
    ) -> (
        CheckpointHeader,
        pso::State,
        u64,
        f64,
        BTreeMap<String, usize>,
    ) {
        (
            self.header,
            self.state,
            self.simulated_periods,
            self.wall_seconds,
            self.failures,
        )
    }

    /// The checkpoint as one line of JSON (floats of the state as bit patterns: exact).
    ///
    /// # Errors
    /// [`ScenarioError::InvalidCheckpoint`] if it does not serialize (a non-finite wall time).
    pub fn to_json(&self) -> Result<String, ScenarioError> {
        serde_json::to_string(self).map_err(|e| ScenarioError::InvalidCheckpoint {
            reason: e.to_string(),
        })
    }

    /// Parses [`TuneCheckpoint::to_json`]'s text, checking the swarm state's consistency.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidCheckpoint`] for text that is not a complete, consistent
    /// checkpoint (truncated, edited, or of another program).
    pub fn from_json(text: &str) -> Result<Self, ScenarioError> {
        serde_json::from_str(text).map_err(|e| ScenarioError::InvalidCheckpoint {
            reason: e.to_string(),
        })
    }

    /// Checks that the checkpoint belongs to the run of `current`.
    ///
    /// # Errors
    /// [`ScenarioError::CheckpointMismatch`] naming the first field that differs.
    pub fn check(&self, current: &CheckpointHeader) -> Result<(), ScenarioError> {
        match self.header.first_difference(current) {
            Some((field, saved, current)) => Err(ScenarioError::CheckpointMismatch {
                field,
                saved,
                current,
            }),
            None => Ok(()),
        }
    }
}

/// The hook a checkpointed tuning hands its checkpoints to.
pub type CheckpointHook<'a> = dyn FnMut(&TuneCheckpoint) -> Result<(), ScenarioError> + 'a;

/// How a tuning run checkpoints: where it starts from, how often it saves, and the hook that
/// saves (a file write in the `scenarios` command; the library does no I/O).
pub struct Checkpoints<'a> {
    every: usize,
    resume: Option<TuneCheckpoint>,
    save: &'a mut CheckpointHook<'a>,
}

impl std::fmt::Debug for Checkpoints<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Checkpoints")
            .field("every", &self.every)
            .field(
                "resume",
                &self.resume.as_ref().map(TuneCheckpoint::generation),
            )
            .finish_non_exhaustive()
    }
}

impl<'a> Checkpoints<'a> {
    /// Hands a checkpoint to `save` after generation 0, every `every`-th generation and the
    /// last one. An error of `save` stops the run and is returned.
    #[must_use]
    pub fn new(every: NonZeroUsize, save: &'a mut CheckpointHook<'a>) -> Self {
        Self {
            every: every.get(),
            resume: None,
            save,
        }
    }

    /// Continues the run of `checkpoint` instead of starting a new one (checked against the
    /// run's header when the tuning starts).
    #[must_use]
    pub fn resume_from(mut self, checkpoint: TuneCheckpoint) -> Self {
        self.resume = Some(checkpoint);
        self
    }

    /// The swarm's state to resume from, if there is one and it matches `header`.
    pub(crate) fn resume_state(&self, header: &CheckpointHeader) -> Option<&pso::State> {
        self.resume
            .as_ref()
            .filter(|checkpoint| checkpoint.check(header).is_ok())
            .map(|checkpoint| &checkpoint.state)
    }

    pub(crate) fn into_parts(self) -> (usize, Option<TuneCheckpoint>, &'a mut CheckpointHook<'a>) {
        (self.every, self.resume, self.save)
    }
}
