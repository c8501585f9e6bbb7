//! Gains → closed-loop runs, for any plant: the [`Experiment`] trait that the tuner
//! ([`crate::tune_experiment`]), robust tuning ([`crate::tune_robust_experiment`]) and
//! [`crate::MonteCarlo::over`] run on, and [`Setup`], the experiment of a user's own plant and
//! controller design, registered nowhere.
//!
//! A scenario's [`Evaluator`] is one experiment (the registered plants of the command line and
//! the TOML files); a [`Setup`] is another: a [`ClosedLoop`] on any [`ContinuousPlant`] and a
//! [`Design`] that builds a controller from named gains.

use crate::{
    ClosedLoop, Constraints, ContinuousPlant, Controller, Cutoff, Evaluator, GainBound, PlantModel,
    Recorder, Run, ScenarioError, Signal,
};

/// What the tuner, robust tuning and Monte Carlo need of a closed-loop experiment: a search
/// box of named gains, a controller built from a candidate's gains, and runs of a batch of
/// controllers in lockstep, each lane computing exactly what it would alone.
///
/// The solver owns the loop (argmin's split): implement this, or build a [`Setup`], and the
/// library's tuning, robust tuning and Monte Carlo run it.
pub trait Experiment: Send + Sync {
    /// The controller that one candidate's gains build.
    type Controller;

    /// The gains' names and the default search box, in gain order.
    fn gains(&self) -> &[GainBound];

    /// The controller with `gains`.
    ///
    /// # Errors
    /// Gains the controller refuses (a wrong count, a value out of its domain).
    fn controller(&self, gains: &[f64]) -> Result<Self::Controller, ScenarioError>;

    /// The runs of `controllers` in lockstep (reset first), with `cutoffs[i]` for lane i.
    fn lockstep(
        &self,
        controllers: &mut [Self::Controller],
        cutoffs: &[Option<Cutoff>],
    ) -> Vec<Run>;

    /// N, the control periods of a full run.
    fn periods(&self) -> usize;

    /// The control period Ts \[s\].
    fn ts(&self) -> f64;

    /// The bounds a constrained tuning holds the metrics to (none by default).
    fn constraints(&self) -> Constraints {
        Constraints::NONE
    }

    /// The runs of lanes that differ only in their experiment's plant (lane i on
    /// `experiments[i]`, `groups[i]` its candidate: a lane over its cutoff ends its group), if
    /// the experiment has a form that runs them side by side; `None` (the default) runs them
    /// experiment by experiment.
    fn lockstep_across(
        experiments: &[&Self],
        groups: &[usize],
        controllers: &mut [Self::Controller],
        cutoffs: &[Option<Cutoff>],
    ) -> Option<Vec<Run>>
    where
        Self: Sized,
    {
        let _ = (experiments, groups, controllers, cutoffs);
        None
    }

    /// Whether `self` and `other` differ only in their plant, so that
    /// [`Experiment::lockstep_across`] may run them side by side (false by default).
    fn same_but_plant(&self, other: &Self) -> bool
    where
        Self: Sized,
    {
        let _ = other;
        false
    }

    /// One run of `gains`: the one-lane case of [`Experiment::lockstep`].
    ///
    /// # Errors
    /// As [`Experiment::controller`].
    fn run_one(&self, gains: &[f64], cutoff: Option<Cutoff>) -> Result<Run, ScenarioError> {
        let mut controllers = [self.controller(gains)?];
        self.lockstep(&mut controllers, &[cutoff])
            .pop()
            // A lockstep returns one run per controller: this is never taken.
            .ok_or(ScenarioError::EveryEvaluationFailed {
                evaluations: 1,
                reason: "the lockstep returned no run for its one lane".into(),
            })
    }
}

impl<M: PlantModel> Experiment for Evaluator<M> {
    type Controller = M::Controller;

    fn gains(&self) -> &[GainBound] {
        self.controller_kind().search_bounds()
    }

    fn controller(&self, gains: &[f64]) -> Result<M::Controller, ScenarioError> {
        Evaluator::controller(self, gains)
    }

    fn lockstep(&self, controllers: &mut [M::Controller], cutoffs: &[Option<Cutoff>]) -> Vec<Run> {
        self.evaluate_lockstep(controllers, cutoffs)
    }

    fn periods(&self) -> usize {
        self.closed_loop().periods()
    }

    fn ts(&self) -> f64 {
        self.closed_loop().config().ts
    }

    fn constraints(&self) -> Constraints {
        *Evaluator::constraints(self)
    }

    fn lockstep_across(
        experiments: &[&Self],
        groups: &[usize],
        controllers: &mut [M::Controller],
        cutoffs: &[Option<Cutoff>],
    ) -> Option<Vec<Run>> {
        let first = experiments.first()?;
        let plants: Vec<M::Plant> = experiments
            .iter()
            .map(|e| e.closed_loop().plant().clone())
            .collect();
        M::lockstep_plants(first.closed_loop(), &plants, groups, controllers, cutoffs)
    }

    fn same_but_plant(&self, other: &Self) -> bool {
        self.closed_loop().same_but_plant(other.closed_loop())
    }
}

/// A controller family with named gains, for plants whose state is `X`: what a [`Setup`]
/// builds a candidate's controller from. The library's own are
/// [`crate::StateIsmc::design`] (the state-feedback ISMC of Eq. 7 for any relative degree)
/// and [`crate::Pid::design`]; a user writes their own for any other law.
pub trait Design<X>: Send + Sync {
    /// The controller built.
    type Controller: Controller<X>;

    /// The gains' names and the default search box, in gain order.
    fn gains(&self) -> &[GainBound];

    /// The controller with `gains`, in the order of [`Design::gains`].
    ///
    /// # Errors
    /// Gains the law refuses.
    fn build(&self, gains: &[f64]) -> Result<Self::Controller, ScenarioError>;
}

/// The experiment of a user's own plant: a [`ClosedLoop`] on any [`ContinuousPlant`] (with its
/// reference, disturbance, grid, actuator and sensor) and a [`Design`], with the design's
/// search box unless [`Setup::with_bounds`] overrides it, and optional [`Constraints`].
///
/// It is an [`Experiment`], so everything that runs on the IPMC runs on it: nominal and
/// constrained tuning ([`crate::tune_experiment`]), robust tuning over a family of plants
/// ([`Setup::family`], [`crate::tune_robust_experiment`]) and Monte Carlo
/// ([`crate::MonteCarlo::over`]).
///
/// ```
/// use scenarios::{ClosedLoop, Pid, Setup, SimulationConfig, Waveform};
///
/// // ẋ = −x + u, y = x: a first-order plant of our own, tracking a unit step with PID.
/// #[derive(Debug, Clone)]
/// struct Lag;
/// impl scenarios::ContinuousPlant for Lag {
///     type State = f64;
///     type Point = ();
///     fn initial_state(&self) -> f64 { 0.0 }
///     fn point(&self, _: &f64) {}
///     fn output(&self, x: &f64, (): &()) -> f64 { *x }
///     fn rhs(&self, x: &f64, (): &(), u: f64, d: f64) -> f64 { -x + u + d }
/// }
///
/// let grid = SimulationConfig { ts: 1e-3, horizon: 5.0, substeps: 1 };
/// let closed_loop = ClosedLoop::new(Lag, Waveform::step(1.0, 0.0), Waveform::default(), grid)?;
/// let setup = Setup::new(closed_loop, Pid::design());
/// let run = setup.evaluate(&[5.0, 10.0, 0.0], None)?;
/// assert!(run.outcome.is_completed() && run.metrics.ise < 0.5);
/// # Ok::<(), scenarios::ScenarioError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Setup<R, D, P, G> {
    closed_loop: ClosedLoop<R, D, P>,
    design: G,
    bounds: Vec<GainBound>,
    constraints: Constraints,
}

impl<R, D, P, G> Setup<R, D, P, G>
where
    R: Signal + Clone + Send + Sync,
    D: Signal + Clone + Send + Sync,
    P: ContinuousPlant + Clone,
    G: Design<P::State>,
{
    /// The experiment of `design` on `closed_loop`, over the design's search box.
    #[must_use]
    pub fn new(closed_loop: ClosedLoop<R, D, P>, design: G) -> Self {
        let bounds = design.gains().to_vec();
        Self {
            closed_loop,
            design,
            bounds,
            constraints: Constraints::NONE,
        }
    }

    /// The experiment searched over `bounds` instead of the design's box (the names must be
    /// the design's, in its order).
    ///
    /// # Errors
    /// [`ScenarioError::InvalidBounds`] for a count or a name other than the design's, or a
    /// range that is not finite with lower < upper.
    pub fn with_bounds(mut self, bounds: &[(f64, f64)]) -> Result<Self, ScenarioError> {
        let names = self.design.gains();
        if bounds.len() != names.len() {
            return Err(ScenarioError::InvalidBounds(format!(
                "{} ranges given for {} gains ({}); give one (lower, upper) per gain",
                bounds.len(),
                names.len(),
                names.iter().map(|b| b.name).collect::<Vec<_>>().join(", ")
            )));
        }
        let mut checked = Vec::with_capacity(bounds.len());
        for (gain, &(lower, upper)) in names.iter().zip(bounds) {
            if !(lower.is_finite() && upper.is_finite() && lower < upper) {
                return Err(ScenarioError::InvalidBounds(format!(
                    "{}: [{lower}, {upper}] is not a finite range with lower < upper",
                    gain.name
                )));
            }
            checked.push(GainBound::new(gain.name, lower, upper));
        }
        self.bounds = checked;
        Ok(self)
    }

    /// The experiment with tuning constraints (chattering, peak |u|, overshoot), which
    /// [`crate::tune_experiment`] holds by Deb's rules.
    #[must_use]
    pub fn with_constraints(mut self, constraints: Constraints) -> Self {
        self.constraints = constraints;
        self
    }

    /// The same experiment on another plant (a sample of an uncertainty set).
    #[must_use]
    pub fn with_plant(&self, plant: P) -> Self
    where
        G: Clone,
    {
        Self {
            closed_loop: self.closed_loop.with_plant(plant),
            design: self.design.clone(),
            bounds: self.bounds.clone(),
            constraints: self.constraints,
        }
    }

    /// A user-defined uncertainty set: `samples` experiments, sample i on the plant
    /// `draw(seed, i)`, a pure function of (seed, i) so that the set, and every result over it,
    /// is reproducible and independent of threads.
    ///
    /// # Errors
    /// The first error of `draw`, in index order.
    pub fn family(
        &self,
        samples: usize,
        seed: u64,
        draw: impl Fn(u64, usize) -> Result<P, ScenarioError>,
    ) -> Result<Vec<Self>, ScenarioError>
    where
        G: Clone,
    {
        (0..samples)
            .map(|i| Ok(self.with_plant(draw(seed, i)?)))
            .collect()
    }

    /// Runs `gains` (no cutoff), handing every period's sample to `recorder`.
    ///
    /// # Errors
    /// As [`Design::build`].
    pub fn run<Rec: Recorder<P::State>>(
        &self,
        gains: &[f64],
        recorder: &mut Rec,
    ) -> Result<Run, ScenarioError> {
        let mut controller = self.design.build(gains)?;
        Ok(self.closed_loop.run(&mut controller, None, recorder))
    }

    /// Runs `gains` for its metrics, stopping early at `cutoff`.
    ///
    /// # Errors
    /// As [`Design::build`].
    pub fn evaluate(&self, gains: &[f64], cutoff: Option<Cutoff>) -> Result<Run, ScenarioError> {
        self.run_one(gains, cutoff)
    }

    /// The closed loop.
    #[must_use]
    pub fn closed_loop(&self) -> &ClosedLoop<R, D, P> {
        &self.closed_loop
    }

    /// The design.
    #[must_use]
    pub fn design(&self) -> &G {
        &self.design
    }
}

impl<R, D, P, G> Experiment for Setup<R, D, P, G>
where
    R: Signal + Clone + Send + Sync,
    D: Signal + Clone + Send + Sync,
    P: ContinuousPlant + Clone,
    G: Design<P::State>,
{
    type Controller = G::Controller;

    fn gains(&self) -> &[GainBound] {
        &self.bounds
    }

    fn controller(&self, gains: &[f64]) -> Result<G::Controller, ScenarioError> {
        self.design.build(gains)
    }

    fn lockstep(&self, controllers: &mut [G::Controller], cutoffs: &[Option<Cutoff>]) -> Vec<Run> {
        self.closed_loop
            .run_lockstep(controllers, cutoffs, |_, _| {})
    }

    fn periods(&self) -> usize {
        self.closed_loop.periods()
    }

    fn ts(&self) -> f64 {
        self.closed_loop.config().ts
    }

    fn constraints(&self) -> Constraints {
        self.constraints
    }
}
