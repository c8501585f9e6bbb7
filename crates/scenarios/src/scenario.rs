//! A whole experiment as a TOML file: plant, uncertainty, grid, reference, disturbance and
//! controller. `scenarios/paper.toml` is the paper's, pinned by SPEC §4.

use std::collections::BTreeMap;
use std::path::Path;

use ipmc_plant::{Parameters, Plant};
use ismc::IsmcGains;
use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::uncertainty_set::UncertaintySetFile;
use crate::{
    Actuator, AnyController, ClosedLoop, Constraints, ControllerKind, Cutoff, PlantConfig,
    PlantKind, PlantModel, PlantVisitor, Recorder, Run, ScenarioError, Sensor, SimulationConfig,
    StateOf, Uncertainty, UncertaintySet, Waveform,
};

/// The ISMC's switching function sw(s) by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SwitchingKind {
    /// sat(s/Δ), Eq. (10); `boundary_layer` is Δ.
    Sat,
    /// sign(s), Eq. (7) (Fig. 10).
    Sign,
    /// tanh(s/ε); `boundary_layer` is ε.
    Smooth,
}

/// The `[controller]` table: which controller, its gains and its options.
///
/// Options that do not apply to the chosen controller are rejected by
/// [`ControllerConfig::build`]. Defaults: sat with Δ = 0.05 (ISMC-RRCF), realization
/// `model` and τ = 0.05 s for `measured` (PI-RRCF), τ_d = 0.01 s (PID).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// The controller.
    pub kind: ControllerKind,
    /// Its gains: ISMC-RRCF k, ξ, μ, c, δ; PI-RRCF Kp, Ki; PID Kp, Ki, Kd.
    pub gains: Vec<f64>,
    /// ISMC-RRCF: the switching function.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switching: Option<SwitchingKind>,
    /// ISMC-RRCF: Δ of Eq. (10) for `sat`, ε for `smooth`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary_layer: Option<f64>,
    /// PI-RRCF: `model` (default) or `measured`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realization: Option<RealizationKind>,
    /// PI-RRCF `measured`: the filter time constant τ \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// Every controller: conditional integration while the actuator saturates (default on;
    /// ISMC-RRCF's surface integral, PI-RRCF's and PID's integral).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anti_windup: Option<bool>,
    /// PID: the derivative filter time constant τ_d \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derivative_filter: Option<f64>,
    /// ISMC-RRCF-adaptive: the lower bound Δ_min of Δ(t) (default 0.01).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary_layer_min: Option<f64>,
    /// ISMC-RRCF-adaptive: the upper bound Δ_max of Δ(t) (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundary_layer_max: Option<f64>,
}

/// PI-RRCF's realization by name (see [`crate::Realization`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RealizationKind {
    /// ŷ = N(v).
    Model,
    /// ŷ = the measured y, filtered.
    Measured,
}

impl ControllerConfig {
    /// The default boundary layer Δ = 0.05 (Eq. 10, SPEC §3).
    pub const BOUNDARY_LAYER: f64 = 0.05;
    /// The default filter time constant of PI-RRCF `measured`, 0.05 s.
    pub const TAU: f64 = 0.05;

    /// The paper's controller: ISMC-RRCF with its gains, sat, Δ = 0.05.
    #[must_use]
    pub fn paper() -> Self {
        Self::new(
            ControllerKind::IsmcRrcf,
            IsmcGains::PAPER.to_array().to_vec(),
        )
    }

    /// A controller with its default options.
    #[must_use]
    pub fn new(kind: ControllerKind, gains: Vec<f64>) -> Self {
        Self {
            kind,
            gains,
            switching: None,
            boundary_layer: None,
            realization: None,
            tau: None,
            anti_windup: None,
            derivative_filter: None,
            boundary_layer_min: None,
            boundary_layer_max: None,
        }
    }

    /// The controller with these gains on `model` (the nominal plant).
    ///
    /// # Errors
    /// Invalid gains or options ([`ScenarioError::InvalidGain`],
    /// [`ScenarioError::WrongGainCount`], [`ScenarioError::Ismc`],
    /// [`ScenarioError::InvalidTimeConstant`]), or an option that does not apply
    /// ([`ScenarioError::NotApplicable`]).
    pub fn build(&self, model: Plant) -> Result<AnyController, ScenarioError> {
        self.build_with_gains(&self.gains, model)
    }

    /// As [`ControllerConfig::build`], with `gains` instead of the configured ones.
    ///
    /// # Errors
    /// As [`ControllerConfig::build`].
    pub fn build_with_gains(
        &self,
        gains: &[f64],
        model: Plant,
    ) -> Result<AnyController, ScenarioError> {
        AnyController::build(self.kind, self, gains, model)
    }

    /// The switching function of an ISMC controller from `switching` and `boundary_layer`
    /// (default sat with Δ = [`ControllerConfig::BOUNDARY_LAYER`]); `controller` names it in
    /// errors.
    pub(crate) fn switching(
        &self,
        controller: &'static str,
    ) -> Result<ismc::Switching, ScenarioError> {
        let width = self.boundary_layer.unwrap_or(Self::BOUNDARY_LAYER);
        Ok(match self.switching.unwrap_or(SwitchingKind::Sat) {
            SwitchingKind::Sat => ismc::Switching::saturation(width)?,
            SwitchingKind::Smooth => ismc::Switching::tanh(width)?,
            SwitchingKind::Sign => {
                if self.boundary_layer.is_some() {
                    return Err(ScenarioError::NotApplicable {
                        option: "boundary_layer",
                        controller,
                    });
                }
                ismc::Switching::sign()
            }
        })
    }

    /// Refuses every option given that `kind` does not take ([`ControllerKind::options`]).
    pub(crate) fn refuse_options_except(&self, kind: ControllerKind) -> Result<(), ScenarioError> {
        let given = [
            ("switching", self.switching.is_some()),
            ("boundary_layer", self.boundary_layer.is_some()),
            ("realization", self.realization.is_some()),
            ("tau", self.tau.is_some()),
            ("anti_windup", self.anti_windup.is_some()),
            ("derivative_filter", self.derivative_filter.is_some()),
            ("boundary_layer_min", self.boundary_layer_min.is_some()),
            ("boundary_layer_max", self.boundary_layer_max.is_some()),
        ];
        match given
            .iter()
            .find(|(option, is_given)| *is_given && !kind.options().contains(option))
        {
            Some(&(option, _)) => Err(ScenarioError::NotApplicable {
                option,
                controller: kind.name(),
            }),
            None => Ok(()),
        }
    }
}

/// A whole experiment: the controller's nominal model, the true plant's deviation from it,
/// the time grid, the reference, the disturbance and the controller.
///
/// Load one with [`Scenario::load`] or [`Scenario::from_toml_str`]; [`Scenario::paper`] is
/// `scenarios/paper.toml`, embedded. The fields are public for editing after loading.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The plant (`[plant] kind`, default the IPMC) with its parameters as the controller's
    /// model knows them (nominal): Table 1 for the IPMC.
    pub plant: PlantConfig,
    /// How the simulated plant differs from the model.
    pub uncertainty: Uncertainty,
    /// The time grid.
    pub simulation: SimulationConfig,
    /// r(t).
    pub reference: Waveform,
    /// d(t), used only when [`Scenario::disturbed`] is set.
    pub disturbance: Waveform,
    /// Whether the run applies [`Scenario::disturbance`] (Figs. 12–13) or d = 0 (nominal).
    pub disturbed: bool,
    /// The controller.
    pub controller: ControllerConfig,
    /// The optional `[actuator]` section: saturation and rate limit (default: ideal).
    pub actuator: Actuator,
    /// The optional `[sensor]` section: measurement noise and quantization (default: ideal).
    pub sensor: Sensor,
    /// The optional `[constraints]` section: upper bounds on metrics that a tuning must
    /// respect (default: none).
    pub constraints: Constraints,
    /// The optional `[uncertainty_set]` section: a seeded set of uncertain plants for Monte
    /// Carlo runs and robust tuning ([`UncertaintySet`]).
    pub uncertainty_set: Option<UncertaintySet>,
}

/// The embedded `scenarios/paper.toml`.
const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");

impl Scenario {
    /// The paper's scenario (SPEC §4): Table 1, no uncertainty, Ts = 1 ms, 50 s, one RK4
    /// step per period, the step reference, the disturbance of Figs. 12–13 switched off,
    /// ISMC-RRCF with the paper's gains, sat, Δ = 0.05.
    #[must_use]
    pub fn paper() -> Self {
        // A unit test checks that the embedded file parses to the pinned values.
        Self::from_toml_str(PAPER_TOML, "<paper.toml>").expect("the embedded paper.toml is valid")
    }

    /// The text of the embedded `scenarios/paper.toml`.
    #[must_use]
    pub fn paper_toml() -> &'static str {
        PAPER_TOML
    }

    /// Reads a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] if it cannot be read, otherwise as [`Scenario::from_toml_str`].
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: name.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &name)
    }

    /// Parses a scenario. Unknown keys, wrong types and missing fields are errors that name
    /// the key, its line and its column.
    ///
    /// # Errors
    /// [`ScenarioError::Toml`] for a file that does not match the schema; the validation
    /// errors of the parts (waveforms, grid, uncertainty).
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Toml {
            source_name: source_name.to_owned(),
            message: located(text, e.span().map(|s| s.start), e.message()),
        })?;
        let located_at = |at: usize, message: &str| ScenarioError::Toml {
            source_name: source_name.to_owned(),
            message: located(text, Some(at), message),
        };
        let kind = match file.plant.get("kind") {
            None => PlantKind::Ipmc,
            Some(value) => {
                let names: Vec<&str> = PlantKind::ALL.iter().map(|k| k.name()).collect();
                value
                    .get_ref()
                    .as_str()
                    .and_then(PlantKind::from_name)
                    .ok_or_else(|| {
                        located_at(
                            value.span().start,
                            &format!(
                                "unknown plant kind {}; the plants are: {}",
                                value.get_ref(),
                                names.join(", ")
                            ),
                        )
                    })?
            }
        };
        let unknown = |span: std::ops::Range<usize>, name: &str, what: &str| {
            located_at(
                span.start,
                &format!(
                    "unknown {what} `{name}`; the {} plant's parameters are: {}",
                    kind.name(),
                    kind.parameters().join(", ")
                ),
            )
        };
        let mut plant = kind.default_config();
        for (name, value) in file.plant.iter().filter(|(name, _)| *name != "kind") {
            let number = match value.get_ref() {
                toml::Value::Float(v) => *v,
                // A parameter written as an integer (`inertia = 1`), as f64 fields accept.
                toml::Value::Integer(v) => *v as f64,
                other => {
                    return Err(located_at(
                        value.span().start,
                        &format!(
                            "invalid type: {}, expected a number for plant parameter `{name}`",
                            other.type_str()
                        ),
                    ));
                }
            };
            let field = plant
                .parameter_mut(name)
                .ok_or_else(|| unknown(value.span(), name, "plant parameter"))?;
            *field = number;
        }
        let mut relative = BTreeMap::new();
        for (name, value) in file.uncertainty.relative {
            if !kind.parameters().contains(&name.as_str()) {
                return Err(unknown(value.span(), &name, "uncertain parameter"));
            }
            relative.insert(name, value.into_inner());
        }
        let scenario = Self {
            plant,
            uncertainty: Uncertainty {
                output: file.uncertainty.output,
                relative,
            },
            simulation: file.simulation,
            reference: file.reference,
            disturbance: file.disturbance,
            disturbed: file.disturbed,
            controller: file.controller,
            actuator: file.actuator,
            sensor: file.sensor,
            constraints: file.constraints,
            uncertainty_set: file
                .uncertainty_set
                .map(|set| set.into_set(kind, located_at))
                .transpose()?,
        };
        scenario.validate()?;
        Ok(scenario)
    }

    /// Checks every part: the model's parameters, the uncertainty, the grid, the waveforms
    /// and the controller (which must be one the plant takes).
    ///
    /// # Errors
    /// The first invalid part's error.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        struct Validate<'a>(&'a Scenario);
        impl PlantVisitor for Validate<'_> {
            type Output = Result<(), ScenarioError>;
            fn visit<M: PlantModel>(self, model: &M) -> Self::Output {
                let sc = self.0;
                let nominal = model.nominal()?;
                model.true_plant(&sc.uncertainty)?;
                sc.simulation.periods()?;
                sc.reference.validate()?;
                sc.disturbance.validate()?;
                sc.actuator.validate()?;
                sc.sensor.validate()?;
                sc.constraints.validate()?;
                M::controller(
                    sc.controller.kind,
                    &sc.controller,
                    &sc.controller.gains,
                    nominal,
                )?;
                Ok(())
            }
        }
        self.plant.visit(Validate(self))
    }

    /// The plant's parameters as `M`.
    ///
    /// # Errors
    /// [`ScenarioError::NotForPlant`] if the scenario's plant is not `M`.
    pub fn plant_as<M: PlantModel>(&self) -> Result<&M, ScenarioError> {
        self.plant.get::<M>().ok_or(ScenarioError::NotForPlant {
            what: match M::KIND {
                PlantKind::Ipmc => "this IPMC-only operation (its model, closed loop or evaluator)",
                _ => "this plant-specific operation",
            },
            plant: self.plant.kind().name(),
            hint: "use the generic `Scenario::evaluator_of`, `Scenario::evaluate` or \
                   `Scenario::visit` with the scenario's own plant",
        })
    }

    /// The IPMC controller's nominal model.
    ///
    /// # Errors
    /// [`ScenarioError::Plant`] if a parameter is not positive and finite;
    /// [`ScenarioError::NotForPlant`] if the scenario's plant is not the IPMC.
    pub fn model(&self) -> Result<Plant, ScenarioError> {
        self.plant_as::<Parameters>()?.nominal()
    }

    /// The IPMC's closed loop: the true plant, r(t), d(t) (zero unless `disturbed`), the grid
    /// and the actuator and sensor stages ([`Scenario::closed_loop_of`] for any plant).
    ///
    /// # Errors
    /// As [`Scenario::validate`] for the parts it uses; [`ScenarioError::NotForPlant`] if the
    /// scenario's plant is not the IPMC.
    pub fn closed_loop(&self) -> Result<ClosedLoop<Waveform, Waveform>, ScenarioError> {
        self.closed_loop_of::<Parameters>()
    }

    /// The closed loop of plant `M`: its true plant, r(t), d(t) (zero unless `disturbed`), the
    /// grid and the actuator and sensor stages.
    ///
    /// # Errors
    /// As [`Scenario::validate`] for the parts it uses; [`ScenarioError::NotForPlant`] if the
    /// scenario's plant is not `M`.
    pub fn closed_loop_of<M: PlantModel>(
        &self,
    ) -> Result<ClosedLoop<Waveform, Waveform, M::Plant>, ScenarioError> {
        let plant = self.plant_as::<M>()?.true_plant(&self.uncertainty)?;
        self.reference.validate()?;
        let disturbance = if self.disturbed {
            self.disturbance.validate()?;
            self.disturbance.clone()
        } else {
            Waveform::default()
        };
        ClosedLoop::new(plant, self.reference.clone(), disturbance, self.simulation)?
            .with_actuator(self.actuator)?
            .with_sensor(self.sensor)
    }

    /// The IPMC scenario's closed loop and controller, ready to evaluate gains cheaply
    /// ([`Scenario::evaluator_of`] for any plant).
    ///
    /// # Errors
    /// As [`Scenario::validate`]; [`ScenarioError::NotForPlant`] if the scenario's plant is
    /// not the IPMC.
    pub fn evaluator(&self) -> Result<Evaluator, ScenarioError> {
        self.evaluator_of::<Parameters>()
    }

    /// The scenario's closed loop and controller on plant `M`, ready to evaluate gains cheaply.
    ///
    /// # Errors
    /// As [`Scenario::validate`]; [`ScenarioError::NotForPlant`] if the scenario's plant is
    /// not `M`.
    pub fn evaluator_of<M: PlantModel>(&self) -> Result<Evaluator<M>, ScenarioError> {
        let model = self.plant_as::<M>()?;
        self.validate()?;
        Ok(Evaluator {
            closed_loop: self.closed_loop_of::<M>()?,
            controller: self.controller.clone(),
            model: model.nominal()?,
            constraints: self.constraints,
        })
    }

    /// Runs `visitor` with the scenario's plant parameters, monomorphized on its plant type
    /// ([`PlantConfig::visit`]).
    pub fn visit<V: PlantVisitor>(&self, visitor: V) -> V::Output {
        self.plant.visit(visitor)
    }

    /// Runs the scenario's controller with `gains` on whatever plant the scenario has (what a
    /// Monte Carlo sample does): [`Evaluator::evaluate`] of [`Scenario::evaluator_of`].
    ///
    /// # Errors
    /// As [`Scenario::validate`], and invalid gains.
    pub fn evaluate(&self, gains: &[f64], cutoff: Option<Cutoff>) -> Result<Run, ScenarioError> {
        struct Evaluate<'a>(&'a Scenario, &'a [f64], Option<Cutoff>);
        impl PlantVisitor for Evaluate<'_> {
            type Output = Result<Run, ScenarioError>;
            fn visit<M: PlantModel>(self, _model: &M) -> Self::Output {
                self.0.evaluator_of::<M>()?.evaluate(self.1, self.2)
            }
        }
        self.visit(Evaluate(self, gains, cutoff))
    }
}

/// Gains → [`Run`] on a fixed scenario of plant `M` (the IPMC by default): the tuning fitness.
/// Build it once with [`Scenario::evaluator`] or [`Scenario::evaluator_of`];
/// [`Evaluator::evaluate`] takes `&self` (share it across threads), records nothing and
/// allocates nothing unless the scenario has disturbance onsets.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluator<M: PlantModel = Parameters> {
    closed_loop: ClosedLoop<Waveform, Waveform, M::Plant>,
    controller: ControllerConfig,
    model: M::Nominal,
    constraints: Constraints,
}

impl<M: PlantModel> Evaluator<M> {
    /// Runs the scenario's controller kind and options with `gains`, stopping early if the
    /// cutoff's criterion exceeds its limit.
    ///
    /// # Errors
    /// Invalid gains (as [`ControllerConfig::build`]).
    pub fn evaluate(&self, gains: &[f64], cutoff: Option<Cutoff>) -> Result<Run, ScenarioError> {
        let mut controller = self.controller(gains)?;
        Ok(self.closed_loop.evaluate(&mut controller, cutoff))
    }

    /// As [`Evaluator::evaluate`] without a cutoff, handing every period's [`crate::Sample`] to
    /// `recorder` (a `Vec<Sample<_>>` keeps the trajectory).
    ///
    /// # Errors
    /// Invalid gains.
    pub fn run<Rec: Recorder<StateOf<M>>>(
        &self,
        gains: &[f64],
        recorder: &mut Rec,
    ) -> Result<Run, ScenarioError> {
        let mut controller = self.controller(gains)?;
        Ok(self.closed_loop.run(&mut controller, None, recorder))
    }

    /// The evaluator with its loop's batches run by `path` ([`crate::ClosedLoop::with_simd`]):
    /// the same bits, another speed.
    #[must_use]
    pub fn with_simd(mut self, path: crate::SimdPath) -> Self {
        self.closed_loop = self.closed_loop.with_simd(path);
        self
    }

    /// The runs of `controllers` in lockstep, monomorphized on their concrete type when they
    /// share one kind ([`PlantModel::lockstep`]); each is bit-identical to
    /// [`Evaluator::evaluate`] of its gains.
    pub fn evaluate_lockstep(
        &self,
        controllers: &mut [M::Controller],
        cutoffs: &[Option<Cutoff>],
    ) -> Vec<Run> {
        M::lockstep(&self.closed_loop, controllers, cutoffs)
    }

    /// The scenario's controller kind and options with `gains`, on the nominal model (what
    /// [`Evaluator::evaluate`] runs).
    ///
    /// # Errors
    /// Invalid gains (as [`ControllerConfig::build`]).
    pub fn controller(&self, gains: &[f64]) -> Result<M::Controller, ScenarioError> {
        M::controller(self.controller.kind, &self.controller, gains, self.model)
    }

    /// The controller kind it builds.
    #[must_use]
    pub fn controller_kind(&self) -> crate::ControllerKind {
        self.controller.kind
    }

    /// The closed loop.
    #[must_use]
    pub fn closed_loop(&self) -> &ClosedLoop<Waveform, Waveform, M::Plant> {
        &self.closed_loop
    }

    /// Makes this evaluator's loop share `other`'s signal table where the loops differ only
    /// in their plants.
    pub(crate) fn share_signals_with(&mut self, other: &Self) {
        self.closed_loop.share_signals_with(&other.closed_loop);
    }

    /// The scenario's tuning constraints.
    #[must_use]
    pub fn constraints(&self) -> &Constraints {
        &self.constraints
    }
}

/// `line L, column C: message` from a byte offset into the text.
fn located(text: &str, offset: Option<usize>, message: &str) -> String {
    let Some(offset) = offset.filter(|&o| o <= text.len()) else {
        return message.to_owned();
    };
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    let source_line = text
        .get(line_start..)
        .and_then(|rest| rest.lines().next())
        .unwrap_or("")
        .trim();
    format!("line {line}, column {column} (`{source_line}`): {message}")
}

/// The file's shape; converted into a [`Scenario`] after parsing.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    #[serde(default)]
    disturbed: bool,
    #[serde(default)]
    plant: BTreeMap<String, Spanned<toml::Value>>,
    #[serde(default)]
    uncertainty: UncertaintyFile,
    simulation: SimulationConfig,
    reference: Waveform,
    #[serde(default)]
    disturbance: Waveform,
    controller: ControllerConfig,
    #[serde(default)]
    actuator: Actuator,
    #[serde(default)]
    sensor: Sensor,
    #[serde(default)]
    constraints: Constraints,
    #[serde(default)]
    uncertainty_set: Option<UncertaintySetFile>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct UncertaintyFile {
    #[serde(default)]
    output: f64,
    #[serde(default)]
    relative: BTreeMap<String, Spanned<f64>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(find: &str, replace: &str) -> String {
        let text = Scenario::paper_toml();
        assert!(text.contains(find), "paper.toml has no `{find}`");
        text.replacen(find, replace, 1)
    }

    fn toml_error(text: &str) -> String {
        match Scenario::from_toml_str(text, "test.toml") {
            Err(ScenarioError::Toml {
                source_name,
                message,
            }) => {
                assert_eq!(source_name, "test.toml");
                assert!(!message.contains('\n'), "one line: {message}");
                message
            }
            other => panic!("expected a TOML error, got {other:?}"),
        }
    }

    fn line_of(text: &str, needle: &str) -> usize {
        text.lines().position(|l| l.contains(needle)).unwrap() + 1
    }

    #[test]
    fn paper_toml_is_the_pinned_scenario() {
        let sc = Scenario::paper();
        assert_eq!(sc.plant, PlantConfig::Ipmc(Parameters::default()));
        assert_eq!(sc.uncertainty, Uncertainty::default());
        assert_eq!(sc.simulation, SimulationConfig::default());
        assert_eq!(sc.reference, Waveform::paper_reference());
        assert_eq!(sc.disturbance, Waveform::paper_disturbance());
        assert!(!sc.disturbed);
        let mut expected = ControllerConfig::paper();
        expected.switching = Some(SwitchingKind::Sat);
        expected.boundary_layer = Some(0.05);
        assert_eq!(sc.controller, expected);
    }

    #[test]
    fn unknown_key_names_key_and_line() {
        let text = with("substeps = 1 ", "substep = 1 ");
        let msg = toml_error(&text);
        let line = line_of(&text, "substep = 1");
        assert!(msg.starts_with(&format!("line {line}, column 1 ")), "{msg}");
        assert!(msg.contains("unknown field `substep`"), "{msg}");
    }

    #[test]
    fn wrong_type_names_key_and_line() {
        let text = with("ts = 0.001", "ts = \"fast\"");
        let msg = toml_error(&text);
        let line = line_of(&text, "ts = \"fast\"");
        assert!(msg.starts_with(&format!("line {line}, ")), "{msg}");
        assert!(msg.contains("`ts = \"fast\""), "{msg}");
        assert!(msg.contains("invalid type"), "{msg}");
    }

    #[test]
    fn missing_field_is_named() {
        let text = with("kind = \"ismc-rrcf\"", "");
        let msg = toml_error(&text);
        assert!(msg.contains("missing field `kind`"), "{msg}");
        assert!(
            msg.starts_with(&format!("line {}, ", line_of(&text, "[controller]"))),
            "{msg}"
        );
    }

    #[test]
    fn unknown_plant_or_uncertain_parameter_names_key_and_line() {
        let text = with("width = 0.01", "widht = 0.01");
        let msg = toml_error(&text);
        assert!(
            msg.starts_with(&format!("line {}, ", line_of(&text, "widht"))),
            "{msg}"
        );
        assert!(msg.contains("unknown plant parameter `widht`"), "{msg}");
        let text = with(
            "[uncertainty.relative]",
            "[uncertainty.relative]\nyoung = 0.1",
        );
        let msg = toml_error(&text);
        assert!(
            msg.starts_with(&format!("line {}, ", line_of(&text, "young = 0.1"))),
            "{msg}"
        );
        assert!(msg.contains("`young`"), "{msg}");
    }

    #[test]
    fn syntax_error_has_a_line() {
        let msg = toml_error("disturbed = \n");
        assert!(msg.starts_with("line 1, "), "{msg}");
    }

    #[test]
    fn semantic_errors_after_parsing() {
        let text = with("ts = 0.001", "ts = -0.001");
        assert_eq!(
            Scenario::from_toml_str(&text, "t"),
            Err(ScenarioError::InvalidPeriod(-0.001))
        );
        let text = with("switching = \"sat\"", "switching = \"sign\"");
        assert_eq!(
            Scenario::from_toml_str(&text, "t"),
            Err(ScenarioError::NotApplicable {
                option: "boundary_layer",
                controller: "ismc-rrcf"
            })
        );
        let text = with(
            "[uncertainty.relative]",
            "[uncertainty.relative]\nwidth = -2.0",
        );
        assert!(matches!(
            Scenario::from_toml_str(&text, "t"),
            Err(ScenarioError::InvalidUncertainty { .. })
        ));
        assert!(matches!(
            Scenario::load(Path::new("/nonexistent/scenario.toml")),
            Err(ScenarioError::Io { .. })
        ));
    }

    #[test]
    fn controller_options_are_checked() {
        let model = Plant::default();
        let mut pid = ControllerConfig::new(ControllerKind::Pid, vec![1.0, 2.0, 3.0]);
        assert!(matches!(pid.build(model), Ok(AnyController::Pid(_))));
        pid.tau = Some(0.1);
        assert_eq!(
            pid.build(model),
            Err(ScenarioError::NotApplicable {
                option: "tau",
                controller: "pid"
            })
        );
        let mut pi = ControllerConfig::new(ControllerKind::PiRrcf, vec![1.0, 2.0]);
        pi.tau = Some(0.1);
        assert!(
            pi.build(model).is_err(),
            "tau needs the measured realization"
        );
        pi.realization = Some(RealizationKind::Measured);
        assert!(matches!(pi.build(model), Ok(AnyController::PiRrcf(_))));
        let mut ismc = ControllerConfig::paper();
        ismc.boundary_layer = Some(0.0);
        assert!(matches!(ismc.build(model), Err(ScenarioError::Ismc(_))));
        assert!(matches!(
            ControllerConfig::paper().build_with_gains(&[1.0; 4], model),
            Err(ScenarioError::Ismc(ismc::IsmcError::WrongGainCount { .. }))
        ));
    }
}
