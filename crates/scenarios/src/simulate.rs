//! The sampled-data closed loop of SPEC §4: a digital controller with zero-order hold at Ts,
//! the plant integrated by classical RK4, the tracking metrics and early abandon.

use ipmc_plant::PlantError;
use ismc::IsmcError;
use serde::{Deserialize, Serialize};

use crate::{
    Actuator, ContinuousPlant, Controller, ScenarioError, Sensor, Signal, StateVector, TruePlant,
};

mod lockstep;
mod vector;

pub(crate) use vector::{
    BlockObservation, LaneBlock, LaneState, VectorLaw, blocks, copy_block_lane,
    integration_allowed, lockstep as vector_lockstep, lockstep_plants,
};
pub use vector::{InstructionSet, SimdPath};

/// The simulation's time grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// The control period Ts \[s\] (SPEC §4: 1 ms).
    pub ts: f64,
    /// The horizon \[s\]; the run has N = round(horizon/Ts) control periods k = 0 … N−1.
    pub horizon: f64,
    /// RK4 steps per control period (SPEC §4: 1).
    #[serde(default = "one")]
    pub substeps: u32,
}

fn one() -> u32 {
    1
}

impl Default for SimulationConfig {
    /// The paper's grid: Ts = 1 ms, 50 s, one RK4 step per period.
    fn default() -> Self {
        Self {
            ts: 1e-3,
            horizon: 50.0,
            substeps: 1,
        }
    }
}

impl SimulationConfig {
    /// A validated grid of period `ts` and `horizon` \[s\], one RK4 step per period.
    ///
    /// # Errors
    /// As [`SimulationConfig::periods`].
    pub fn new(ts: f64, horizon: f64) -> Result<Self, ScenarioError> {
        let grid = Self {
            ts,
            horizon,
            substeps: 1,
        };
        grid.periods()?;
        Ok(grid)
    }

    /// The largest number of control periods a run may have (2³²).
    pub const MAX_PERIODS: f64 = 4_294_967_296.0;

    /// The RK4 step h = Ts/substeps and h/2, as both kernels (and the vector kernel's
    /// signal table) form the stage times.
    pub(crate) fn stage_steps(&self) -> (f64, f64) {
        let h = self.ts / f64::from(self.substeps);
        (h, 0.5 * h)
    }

    /// Checks the grid and returns the number of control periods N = round(horizon/Ts).
    ///
    /// # Errors
    /// [`ScenarioError::InvalidPeriod`], [`ScenarioError::InvalidHorizon`] (also when N would
    /// be 0 or above [`SimulationConfig::MAX_PERIODS`]), [`ScenarioError::InvalidSubsteps`].
    pub fn periods(&self) -> Result<usize, ScenarioError> {
        if !(self.ts.is_finite() && self.ts > 0.0) {
            return Err(ScenarioError::InvalidPeriod(self.ts));
        }
        if self.substeps == 0 {
            return Err(ScenarioError::InvalidSubsteps(self.substeps));
        }
        let n = (self.horizon / self.ts).round();
        if !(self.horizon.is_finite()
            && self.horizon > 0.0
            && (1.0..=Self::MAX_PERIODS).contains(&n))
        {
            return Err(ScenarioError::InvalidHorizon(self.horizon));
        }
        // n is an integer in [1, 2³²] here, so the conversion is exact.
        Ok(n as usize)
    }
}

/// The integral cost an early stop watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// Σ e_k²·Ts.
    Ise,
    /// Σ |e_k|·Ts.
    Iae,
    /// Σ t_k·|e_k|·Ts.
    Itae,
    /// Σ t_k·e_k²·Ts.
    Itse,
}

/// Stop a run as soon as the partial cost of `criterion` exceeds `limit`.
///
/// All four criteria are sums of non-negative terms, so the partial cost is a lower bound on
/// the full run's: a tuner passing a particle's personal best loses nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cutoff {
    criterion: Criterion,
    limit: f64,
}

impl Cutoff {
    /// A validated cutoff.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidCutoff`] if `limit` is NaN or negative (+∞ never stops).
    pub fn new(criterion: Criterion, limit: f64) -> Result<Self, ScenarioError> {
        if limit.is_nan() || limit < 0.0 {
            return Err(ScenarioError::InvalidCutoff(limit));
        }
        Ok(Self { criterion, limit })
    }

    /// The watched criterion.
    #[must_use]
    pub fn criterion(&self) -> Criterion {
        self.criterion
    }

    /// The limit.
    #[must_use]
    pub fn limit(&self) -> f64 {
        self.limit
    }
}

/// Why a run diverged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Divergence {
    /// The IPMC's state (after a sub-step or at an RK4 stage) left the domain x ≥ 0 or is not
    /// finite.
    #[error(transparent)]
    State(PlantError),
    /// A component of a plant's state is not finite.
    #[error("plant state component x{component} = {value} is not finite")]
    NonFiniteState {
        /// Which component, from 0.
        component: usize,
        /// Its value.
        value: f64,
    },
    /// A plant's state is finite but outside the plant's domain.
    #[error("plant state {state:?} is outside the plant's domain")]
    OutOfDomain {
        /// The state's components.
        state: Vec<f64>,
    },
    /// The controller produced a non-finite input.
    #[error("control input u = {u} is not finite")]
    Control {
        /// The offending input.
        u: f64,
    },
    /// The reference returned a non-finite value.
    #[error("reference r = {value} is not finite")]
    Reference {
        /// The offending value.
        value: f64,
    },
    /// The disturbance returned a non-finite value.
    #[error("disturbance d = {value} is not finite")]
    Disturbance {
        /// The offending value.
        value: f64,
    },
    /// The plant's output y_k = h(x_k) ([`ContinuousPlant::output`]) is not finite: the run
    /// ends at t_k, before the controller sees it or the metrics count it.
    #[error(
        "plant output y = {value} is not finite; the plant's output function h(x_k) gave it, \
         and the run stops before the controller sees it"
    )]
    NonFiniteOutput {
        /// The offending output.
        value: f64,
    },
    /// The ISMC law could not be evaluated.
    #[error(transparent)]
    Controller(IsmcError),
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Outcome {
    /// All N control periods were simulated.
    Completed,
    /// The run stopped at time `t` \[s\] because of `reason`. Nothing is clamped: the metrics
    /// cover the periods simulated before.
    Diverged {
        /// When: t_k for a reference, output or control failure, the end of the RK4 sub-step
        /// for a state or disturbance failure.
        t: f64,
        /// Why.
        reason: Divergence,
    },
    /// The early-stop [`Cutoff`] fired at control period t_k = `t`.
    Abandoned {
        /// t_k of the period whose error pushed the cost over the limit.
        t: f64,
        /// The partial cost, a lower bound on the full run's.
        lower_bound: f64,
    },
}

impl Outcome {
    /// Whether the run simulated all periods.
    #[must_use]
    pub fn is_completed(&self) -> bool {
        matches!(self, Self::Completed)
    }
}

/// The peak tracking error after one disturbance onset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DisturbancePeak {
    /// The onset time \[s\].
    pub onset: f64,
    /// max |e_k| over onset ≤ t_k ≤ onset + [`ONSET_WINDOW`].
    pub peak_error: f64,
}

/// The window after a disturbance onset over which [`DisturbancePeak`] looks, 2 s.
pub const ONSET_WINDOW: f64 = 2.0;

/// Tracking and effort metrics of a run, over the control periods simulated (SPEC §4).
///
/// With e_k = y_k − r(t_k): ISE = Ts·Σe_k², IAE = Ts·Σ|e_k|, ITAE = Ts·Σt_k|e_k|,
/// ITSE = Ts·Σt_k·e_k².
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Integral of the squared error.
    pub ise: f64,
    /// Integral of the absolute error.
    pub iae: f64,
    /// Integral of time times the absolute error.
    pub itae: f64,
    /// Integral of time times the squared error.
    pub itse: f64,
    /// Σ_{k≥1} |u_k − u_{k−1}|, the control's total variation (chattering index) \[V\].
    pub control_variation: f64,
    /// max_k |u_k| \[V\].
    pub peak_control: f64,
    /// The largest excursion of y past the reference in the direction of its last change:
    /// max_k (y_k − r_k)·sign(r_k − r_before), where r_before is the level the reference left
    /// at its last change (0 before the first), and 0 if y never passes r \[output unit\].
    pub overshoot: f64,
    /// The peak |e| after each disturbance onset (empty without a disturbance).
    pub disturbance_peaks: Vec<DisturbancePeak>,
    /// How many control periods were simulated.
    pub periods: usize,
}

impl Metrics {
    /// The value of one criterion.
    #[must_use]
    pub fn get(&self, criterion: Criterion) -> f64 {
        match criterion {
            Criterion::Ise => self.ise,
            Criterion::Iae => self.iae,
            Criterion::Itae => self.itae,
            Criterion::Itse => self.itse,
        }
    }
}

/// A run's outcome and its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// How it ended.
    pub outcome: Outcome,
    /// The metrics over the periods simulated.
    pub metrics: Metrics,
}

/// One control period of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<X = f64> {
    /// t_k \[s\].
    pub t: f64,
    /// r(t_k).
    pub reference: f64,
    /// The plant's true output y_k (the metrics use it).
    pub output: f64,
    /// What the controller saw: y_k through the sensor (equal to `output` with an ideal one).
    pub measured: f64,
    /// The controller's command u_k.
    pub command: f64,
    /// u_k as the actuator applied it, held over \[t_k, t_{k+1}) (equal to `command` with an
    /// ideal actuator).
    pub input: f64,
    /// e_k = y_k − r(t_k), on the true output.
    pub error: f64,
    /// s_k, for controllers that have a sliding variable.
    pub surface: Option<f64>,
    /// The plant state x_k.
    pub state: X,
}

/// Receives one [`Sample`] per control period. `()` records nothing (the metrics-only fast
/// path); `Vec<Sample>` keeps the trajectory, reserved once before the loop.
pub trait Recorder<X = f64> {
    /// Called once before the loop with the number of periods.
    fn reserve(&mut self, _periods: usize) {}
    /// Called once per control period.
    fn record(&mut self, sample: &Sample<X>);
}

impl<X> Recorder<X> for () {
    #[inline]
    fn record(&mut self, _sample: &Sample<X>) {}
}

impl<X: Copy> Recorder<X> for Vec<Sample<X>> {
    fn reserve(&mut self, periods: usize) {
        Vec::reserve(self, periods);
    }

    #[inline]
    fn record(&mut self, sample: &Sample<X>) {
        self.push(*sample);
    }
}

/// The first time |s| enters the band |s| ≤ `band` and stays there for every later sample
/// with t_k < `until` (the Fig. 13 convergence time, compared with the Eq. 9 bound).
///
/// `None` if the last sample before `until` is outside the band, or the samples carry no s.
#[must_use]
pub fn convergence_time<X>(samples: &[Sample<X>], band: f64, until: f64) -> Option<f64> {
    let window = samples.partition_point(|s| s.t < until);
    let window = samples.get(..window)?;
    let last_outside = window
        .iter()
        .rposition(|s| s.surface.is_none_or(|v| v.abs() > band || v.is_nan()));
    match last_outside {
        None => window.first().map(|s| s.t),
        Some(i) => window.get(i + 1).map(|s| s.t),
    }
}

/// The sampled-data closed loop of SPEC §4 for any [`ContinuousPlant`] (the IPMC's
/// [`TruePlant`] by default): the plant, a reference, a disturbance, a time grid and the
/// actuator and sensor stages, ready to run any [`Controller`] any number of times (`&self`:
/// share it across threads).
///
/// Per control period k, with t_k = k·Ts and x_0 = [`ContinuousPlant::initial_state`]:
/// y_k = the plant's output (a non-finite y_k ends the run, [`Divergence::NonFiniteOutput`]),
/// the controller sees y_k and x_k through the [`Sensor`] and gives the command u_k (and s_k),
/// the [`Actuator`] applies it, and the applied input is held over the period while the plant
/// takes `substeps` RK4 steps of h = Ts/substeps with d evaluated at t, t + h/2, t + h/2,
/// t + h.
///
/// There is one kernel: [`ClosedLoop::run`] is the one-lane case of
/// [`ClosedLoop::run_lockstep`], and the two give bit-identical trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop<R, D, P = TruePlant> {
    plant: P,
    reference: R,
    disturbance: D,
    config: SimulationConfig,
    periods: usize,
    onsets: Vec<f64>,
    actuator: Actuator,
    sensor: Sensor,
    /// n_k of the sensor, one per period (empty without noise).
    noise: Vec<f64>,
    /// The sensor's state noise, `state_components` values per period (empty without it).
    state_noise: Vec<f64>,
    /// The number of components of the plant's state.
    state_components: usize,
    /// Which kernel runs lockstep batches that have a vector form.
    simd: SimdPath,
    /// The signals on the grid, evaluated once for the vector kernel.
    signals: vector::SignalTable,
}

impl<R: Signal, D: Signal, P: ContinuousPlant> ClosedLoop<R, D, P> {
    /// Validates the grid and the signals ([`Signal::validate`]) and assembles the loop, with
    /// an ideal actuator and sensor.
    ///
    /// # Errors
    /// As [`SimulationConfig::periods`], then the reference's and the disturbance's
    /// [`Signal::validate`] (a [`crate::Waveform`] whose step times do not increase, say).
    pub fn new(
        plant: P,
        reference: R,
        disturbance: D,
        config: SimulationConfig,
    ) -> Result<Self, ScenarioError> {
        let periods = config.periods()?;
        reference.validate()?;
        disturbance.validate()?;
        let onsets = disturbance.onsets();
        let state_components = plant.initial_state().components().count();
        Ok(Self {
            plant,
            reference,
            disturbance,
            config,
            periods,
            onsets,
            actuator: Actuator::IDEAL,
            sensor: Sensor::IDEAL,
            noise: Vec::new(),
            state_noise: Vec::new(),
            state_components,
            simd: SimdPath::Auto,
            signals: vector::SignalTable::default(),
        })
    }

    /// The loop with batches run by `path` ([`SimdPath::Auto`] by default). Every path gives
    /// the same bits; this chooses only the speed (and lets a test force the portable build).
    #[must_use]
    pub fn with_simd(mut self, path: SimdPath) -> Self {
        self.simd = path;
        self
    }

    /// Which kernel runs its lockstep batches.
    #[must_use]
    pub fn simd(&self) -> SimdPath {
        self.simd
    }

    /// The loop with this actuator.
    ///
    /// # Errors
    /// As [`Actuator::validate`].
    pub fn with_actuator(mut self, actuator: Actuator) -> Result<Self, ScenarioError> {
        actuator.validate()?;
        self.actuator = actuator;
        Ok(self)
    }

    /// The loop with this sensor; its noise sequences (output and state) are drawn here, once.
    ///
    /// # Errors
    /// As [`Sensor::validate`].
    pub fn with_sensor(mut self, sensor: Sensor) -> Result<Self, ScenarioError> {
        sensor.validate()?;
        self.noise = sensor.noise_sequence(self.periods);
        self.state_noise = sensor.state_noise_sequence(self.periods, self.state_components);
        self.sensor = sensor;
        Ok(self)
    }

    /// The time grid.
    #[must_use]
    pub fn config(&self) -> &SimulationConfig {
        &self.config
    }

    /// N, the number of control periods.
    #[must_use]
    pub fn periods(&self) -> usize {
        self.periods
    }

    /// The plant.
    #[must_use]
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The reference r(t).
    #[must_use]
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// This loop with another plant: the same grid, signals (sharing their table), stages and
    /// noise (a sample of an uncertainty set).
    #[must_use]
    pub fn with_plant(&self, plant: P) -> Self
    where
        Self: Clone,
    {
        let mut sample = self.clone();
        sample.plant = plant;
        sample
    }

    /// Whether `other` is this loop with another plant: the same grid, signals, stages, noise
    /// and kernel choice, so that runs of the two can share a lockstep.
    pub(crate) fn same_but_plant(&self, other: &Self) -> bool
    where
        R: PartialEq,
        D: PartialEq,
    {
        self.reference == other.reference
            && self.disturbance == other.disturbance
            && self.config == other.config
            && self.periods == other.periods
            && self.onsets == other.onsets
            && self.actuator == other.actuator
            && self.sensor == other.sensor
            && self.noise == other.noise
            && self.state_noise == other.state_noise
            && self.state_components == other.state_components
            && self.simd == other.simd
    }

    /// The actuator.
    #[must_use]
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The sensor.
    #[must_use]
    pub fn sensor(&self) -> &Sensor {
        &self.sensor
    }

    /// Runs `controller` (reset first) and returns its metrics only: the fitness path.
    pub fn evaluate<C: Controller<P::State>>(
        &self,
        controller: &mut C,
        cutoff: Option<Cutoff>,
    ) -> Run {
        self.run(controller, cutoff, &mut ())
    }

    /// Runs `controller` (reset first), handing every period's [`Sample`] to `recorder`: the
    /// one-lane case of [`ClosedLoop::run_lockstep`].
    pub fn run<C: Controller<P::State>, Rec: Recorder<P::State>>(
        &self,
        controller: &mut C,
        cutoff: Option<Cutoff>,
        recorder: &mut Rec,
    ) -> Run {
        recorder.reserve(self.periods);
        let mut runs = self.run_lockstep(std::slice::from_mut(controller), &[cutoff], |_, s| {
            recorder.record(s);
        });
        runs.pop().unwrap_or_else(|| Run {
            outcome: Outcome::Completed,
            metrics: Accumulator::new(&[]).finish(self.config.ts),
        })
    }
}

/// The runs of a lockstep by caller slot; a slot that never ran (not possible, but typed so)
/// gets an empty completed run.
fn collect_runs(runs: Vec<Option<Run>>, ts: f64) -> Vec<Run> {
    runs.into_iter()
        .map(|run| {
            run.unwrap_or_else(|| Run {
                outcome: Outcome::Completed,
                metrics: Accumulator::new(&[]).finish(ts),
            })
        })
        .collect()
}

fn diverged(t: f64, reason: Divergence) -> Outcome {
    Outcome::Diverged { t, reason }
}

/// Running sums of the metrics (multiplied by Ts once, at the end).
struct Accumulator {
    e2: f64,
    abs_e: f64,
    t_abs_e: f64,
    t_e2: f64,
    variation: f64,
    peak_u: f64,
    previous_u: Option<f64>,
    overshoot: f64,
    /// The reference's current level and the sign of its last change.
    level: f64,
    direction: f64,
    peaks: Vec<DisturbancePeak>,
    periods: usize,
}

impl Accumulator {
    fn new(onsets: &[f64]) -> Self {
        Self {
            e2: 0.0,
            abs_e: 0.0,
            t_abs_e: 0.0,
            t_e2: 0.0,
            variation: 0.0,
            peak_u: 0.0,
            previous_u: None,
            overshoot: 0.0,
            level: 0.0,
            direction: 0.0,
            peaks: onsets
                .iter()
                .map(|&onset| DisturbancePeak {
                    onset,
                    peak_error: 0.0,
                })
                .collect(),
            periods: 0,
        }
    }

    /// Adds period k: t_k, r_k, e_k = y_k − r_k and the applied u_k.
    #[inline]
    fn add(&mut self, t: f64, r: f64, e: f64, u: f64) {
        if r != self.level {
            self.direction = if r > self.level { 1.0 } else { -1.0 };
            self.level = r;
        }
        self.overshoot = self.overshoot.max(e * self.direction);
        let (e2, abs_e) = (e * e, e.abs());
        self.e2 += e2;
        self.abs_e += abs_e;
        self.t_abs_e += t * abs_e;
        self.t_e2 += t * e2;
        if let Some(previous) = self.previous_u {
            self.variation += (u - previous).abs();
        }
        self.previous_u = Some(u);
        self.peak_u = self.peak_u.max(u.abs());
        for peak in &mut self.peaks {
            if t >= peak.onset && t <= peak.onset + ONSET_WINDOW {
                peak.peak_error = peak.peak_error.max(abs_e);
            }
        }
        self.periods += 1;
    }

    #[inline]
    fn partial(&self, criterion: Criterion) -> f64 {
        match criterion {
            Criterion::Ise => self.e2,
            Criterion::Iae => self.abs_e,
            Criterion::Itae => self.t_abs_e,
            Criterion::Itse => self.t_e2,
        }
    }

    fn finish(self, ts: f64) -> Metrics {
        Metrics {
            ise: self.e2 * ts,
            iae: self.abs_e * ts,
            itae: self.t_abs_e * ts,
            itse: self.t_e2 * ts,
            control_variation: self.variation,
            peak_control: self.peak_u,
            overshoot: self.overshoot,
            disturbance_peaks: self.peaks,
            periods: self.periods,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Action, Observation, Waveform};
    use approx::assert_relative_eq;
    use ipmc_plant::Plant;

    /// A controller that plays back a fixed input (0 after the list).
    struct Playback(Vec<f64>, usize);

    impl Controller for Playback {
        fn reset(&mut self, _ts: f64) {
            self.1 = 0;
        }
        fn control(&mut self, _obs: &Observation) -> Result<Action, Divergence> {
            let u = self.0.get(self.1).copied().unwrap_or(0.0);
            self.1 += 1;
            Ok(Action { u, surface: None })
        }
    }

    struct Constant(f64);

    impl Signal for Constant {
        fn value(&self, _t: f64) -> f64 {
            self.0
        }
    }

    fn grid(ts: f64, horizon: f64) -> SimulationConfig {
        SimulationConfig {
            ts,
            horizon,
            substeps: 1,
        }
    }

    fn plant() -> TruePlant {
        TruePlant::exact(Plant::default())
    }

    #[test]
    fn config_validation() {
        assert_eq!(SimulationConfig::default().periods(), Ok(50_000));
        assert_eq!(grid(1e-3, 0.0105).periods(), Ok(11));
        for ts in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                grid(ts, 1.0).periods(),
                Err(ScenarioError::InvalidPeriod(_))
            ));
        }
        for horizon in [0.0, -1.0, f64::NAN, f64::INFINITY, 4e-4, 1e9] {
            assert!(matches!(
                grid(1e-3, horizon).periods(),
                Err(ScenarioError::InvalidHorizon(_))
            ));
        }
        let zero = SimulationConfig {
            substeps: 0,
            ..SimulationConfig::default()
        };
        assert_eq!(zero.periods(), Err(ScenarioError::InvalidSubsteps(0)));
        assert!(ClosedLoop::new(plant(), Constant(0.0), Constant(0.0), zero).is_err());
        assert!(Cutoff::new(Criterion::Ise, f64::NAN).is_err());
        assert!(Cutoff::new(Criterion::Ise, -1.0).is_err());
    }

    #[test]
    fn metrics_of_a_short_run_by_hand() {
        // u = 0 from x = 0 keeps x = 0 exactly, so y = 0 and e_k = −r = −0.2 for
        // t_k = 0, 0.1, 0.2.
        let cl = ClosedLoop::new(plant(), Constant(0.2), Constant(0.0), grid(0.1, 0.3)).unwrap();
        let mut rec = Vec::new();
        let run = cl.run(&mut Playback(vec![], 0), None, &mut rec);
        assert_eq!(run.outcome, Outcome::Completed);
        let m = &run.metrics;
        assert_eq!(m.periods, 3);
        assert_relative_eq!(m.ise, 3.0 * 0.04 * 0.1, max_relative = 1e-14);
        assert_relative_eq!(m.iae, 3.0 * 0.2 * 0.1, max_relative = 1e-14);
        assert_relative_eq!(m.itae, 0.1 * 0.2 * (0.1 + 0.2), max_relative = 1e-14);
        assert_relative_eq!(m.itse, 0.1 * 0.04 * (0.1 + 0.2), max_relative = 1e-14);
        assert_eq!(m.control_variation, 0.0);
        assert_eq!(rec.len(), 3);
        assert!(rec.iter().all(|s| s.state == 0.0 && s.error == -0.2));
        assert!(m.disturbance_peaks.is_empty());
    }

    #[test]
    fn accumulator_by_hand() {
        let mut acc = Accumulator::new(&[1.0]);
        for (t, e, u) in [
            (0.0, 0.5, 1.0),
            (1.0, -0.25, -2.0),
            (2.0, 0.1, 0.5),
            (3.5, 1.0, 0.5),
        ] {
            acc.add(t, 1.0, e, u);
        }
        let m = acc.finish(0.5);
        // y passes r = 1 (reached upwards from 0) by 1.0 at t = 3.5.
        assert_eq!(m.overshoot, 1.0);
        // Overshoot follows the direction of the last step: up to 0.5 (y 0.1 above), then
        // down to 0.2 (y 0.3 below: an overshoot of 0.3).
        let mut steps = Accumulator::new(&[]);
        for (r, e) in [(0.5, 0.1), (0.5, -0.05), (0.2, -0.3), (0.2, 0.02)] {
            steps.add(0.0, r, e, 0.0);
        }
        assert_eq!(steps.finish(1.0).overshoot, 0.3);
        let mut below = Accumulator::new(&[]);
        below.add(0.0, 0.5, -0.2, 0.0);
        assert_eq!(below.finish(1.0).overshoot, 0.0, "never past r: 0");
        assert_relative_eq!(m.ise, 0.5 * (0.25 + 0.0625 + 0.01 + 1.0));
        assert_relative_eq!(m.iae, 0.5 * (0.5 + 0.25 + 0.1 + 1.0));
        assert_relative_eq!(m.itae, 0.5 * (0.25 + 0.2 + 3.5));
        assert_relative_eq!(m.itse, 0.5 * (0.0625 + 0.02 + 3.5));
        // |−2 − 1| + |0.5 + 2| + 0.
        assert_relative_eq!(m.control_variation, 5.5);
        assert_eq!(m.peak_control, 2.0);
        // Onset 1 s: t = 1 and t = 2 are inside [1, 3], t = 3.5 is not.
        assert_eq!(
            m.disturbance_peaks,
            vec![DisturbancePeak {
                onset: 1.0,
                peak_error: 0.25
            }]
        );
        assert_eq!(m.periods, 4);
    }

    #[test]
    fn non_finite_signals_and_inputs_diverge_with_a_reason() {
        let g = grid(1e-3, 0.01);
        let run = ClosedLoop::new(plant(), Constant(f64::NAN), Constant(0.0), g)
            .unwrap()
            .evaluate(&mut Playback(vec![], 0), None);
        assert!(matches!(
            run.outcome,
            Outcome::Diverged {
                t: 0.0,
                reason: Divergence::Reference { .. }
            }
        ));
        let run = ClosedLoop::new(plant(), Constant(0.2), Constant(f64::INFINITY), g)
            .unwrap()
            .evaluate(&mut Playback(vec![], 0), None);
        assert!(matches!(
            run.outcome,
            Outcome::Diverged {
                reason: Divergence::Disturbance { .. },
                ..
            }
        ));
        let cl = ClosedLoop::new(plant(), Constant(0.2), Constant(0.0), g).unwrap();
        let run = cl.evaluate(&mut Playback(vec![1.0, f64::NAN], 0), None);
        assert_eq!(run.metrics.periods, 1);
        match run.outcome {
            Outcome::Diverged {
                t,
                reason: Divergence::Control { u },
            } => {
                assert_eq!(t, 1e-3);
                assert!(u.is_nan());
            }
            other => panic!("expected a control divergence, got {other:?}"),
        }
        // A large negative input drives x below 0 within the first period: reported, not
        // clamped.
        let run = cl.evaluate(&mut Playback(vec![1.0, -1e3], 0), None);
        match run.outcome {
            Outcome::Diverged {
                t,
                reason: Divergence::State(e),
            } => {
                assert_relative_eq!(t, 2e-3);
                assert!(e.to_string().contains("outside the model's domain"));
            }
            other => panic!("expected a state divergence, got {other:?}"),
        }
    }

    #[test]
    fn cutoff_abandons_with_a_lower_bound() {
        let cl = ClosedLoop::new(plant(), Constant(0.2), Constant(0.0), grid(0.1, 1.0)).unwrap();
        let full = cl.evaluate(&mut Playback(vec![], 0), None);
        // e² = 0.04 per period: ISE after k + 1 periods is 0.004·(k + 1); over 0.01 at k = 2.
        let cutoff = Cutoff::new(Criterion::Ise, 0.01).unwrap();
        let run = cl.evaluate(&mut Playback(vec![], 0), Some(cutoff));
        match run.outcome {
            Outcome::Abandoned { t, lower_bound } => {
                assert_relative_eq!(t, 0.2);
                assert_relative_eq!(lower_bound, 0.012, max_relative = 1e-12);
                assert!(lower_bound <= full.metrics.ise);
            }
            other => panic!("expected Abandoned, got {other:?}"),
        }
        assert_eq!(run.metrics.periods, 3);
        let never = Cutoff::new(Criterion::Itae, f64::INFINITY).unwrap();
        assert_eq!(cl.evaluate(&mut Playback(vec![], 0), Some(never)), full);
    }

    #[test]
    fn convergence_time_is_the_last_entry_into_the_band() {
        let sample = |t: f64, s: f64| Sample {
            t,
            reference: 0.0,
            output: 0.0,
            measured: 0.0,
            command: 0.0,
            input: 0.0,
            error: 0.0,
            surface: Some(s),
            state: 0.0,
        };
        let samples: Vec<Sample> = [
            (0.0, 1.0),
            (1.0, 0.05),
            (2.0, 0.2),
            (3.0, 0.05),
            (4.0, 0.0),
            (5.0, 3.0),
        ]
        .map(|(t, s)| sample(t, s))
        .to_vec();
        assert_eq!(convergence_time(&samples, 0.1, 5.0), Some(3.0));
        assert_eq!(convergence_time(&samples, 0.1, 6.0), None);
        assert_eq!(convergence_time(&samples, 10.0, 6.0), Some(0.0));
        assert_eq!(convergence_time::<f64>(&[], 0.1, 1.0), None);
    }

    #[test]
    fn waveform_disturbance_onsets_reach_the_metrics() {
        let cl = ClosedLoop::new(
            plant(),
            Waveform::paper_reference(),
            Waveform::step(0.1, 0.005),
            grid(1e-3, 0.01),
        )
        .unwrap();
        let run = cl.evaluate(&mut Playback(vec![], 0), None);
        assert_eq!(run.metrics.disturbance_peaks.len(), 1);
        assert_eq!(run.metrics.disturbance_peaks[0].onset, 0.005);
    }
}
