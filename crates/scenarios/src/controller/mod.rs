//! The controllers behind one trait: the three of the paper's comparison (Figs. 9–14),
//! ISMC-RRCF (Eqs. 22–23), PI-RRCF and PID in the discrete forms of SPEC §3, and the
//! pendulum's state-feedback ISMC (Eq. 7 with n = 2), one module each, and the registry that
//! names them.
//!
//! A controller is one unit of change: its module implements [`Controller`], [`Registered`]
//! (its gains' names and search box, the `[controller]` options it takes) and [`Drives`] for
//! each plant it drives (how it is built on that plant's nominal model), and one line of the
//! `registry!` invocation below gives it its [`ControllerKind`] variant and name (command line
//! and TOML). Each plant lists the controllers it takes in its `plant_controllers!` invocation
//! (`crates/scenarios/src/plant/ipmc.rs`, `crates/scenarios/src/plant/pendulum.rs`), which
//! generates that plant's controller enum ([`AnyController`] for the IPMC) and its
//! monomorphized lockstep fast path. Forgetting a piece is a compile error: the `match`es are
//! generated from the lists and have no fallback arm.

/// The builder `with_anti_windup` of a controller whose field `anti_windup: bool` switches
/// its conditional integration, with the method's doc line.
macro_rules! anti_windup_setter {
    ($doc:literal) => {
        #[doc = $doc]
        #[must_use]
        pub fn with_anti_windup(mut self, on: bool) -> Self {
            self.anti_windup = on;
            self
        }
    };
}

mod ismc;
mod ismc_rrcf;
mod ismc_rrcf_adaptive;
mod pi_rrcf;
mod pid;

pub use self::ismc::{FeedForward, Held, IsmcDesign, StateIsmc};
pub use self::ismc_rrcf::IsmcRrcf;
pub use self::ismc_rrcf_adaptive::AdaptiveIsmcRrcf;
pub use self::pi_rrcf::{PiGains, PiRrcf, Realization};
pub use self::pid::{Pid, PidDesign, PidGains};

use serde::{Deserialize, Serialize};

use crate::{
    AnyController, ClosedLoop, ControllerConfig, Cutoff, Divergence, GainBound, PlantModel, Run,
    ScenarioError, Signal, StateOf, TruePlant,
};
use ipmc_plant::Parameters;

/// What a controller sees at the start of control period k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation<X = f64> {
    /// t_k = k·Ts \[s\].
    pub t: f64,
    /// The reference r(t_k) \[1/m\].
    pub reference: f64,
    /// The measured output y_k \[1/m\]: the plant's output (with the output uncertainty ΔN of
    /// Eq. 19 if any) through the sensor (noise, quantization).
    pub output: f64,
    /// The measured plant state x_k, for state-feedback laws (the ISMC's L_f h(x) = −x/κ): the
    /// true state plus the sensor's state noise σ_x·z_k,i on each component i
    /// ([`crate::Sensor::state_noise`]; without it, the true state). The output's noise and
    /// quantization do not apply to it.
    pub state: X,
    /// u_{k−1} as the actuator applied it (0 at k = 0).
    pub applied: f64,
    /// The lowest input the actuator will apply in this period (−∞: none).
    pub lower_limit: f64,
    /// The highest input the actuator will apply in this period (+∞: none).
    pub upper_limit: f64,
}

impl<X> Observation<X> {
    /// An observation with an ideal actuator (no limits, u_{k−1} = 0).
    #[must_use]
    pub fn unlimited(t: f64, reference: f64, output: f64, state: X) -> Self {
        Self {
            t,
            reference,
            output,
            state,
            applied: 0.0,
            lower_limit: f64::NEG_INFINITY,
            upper_limit: f64::INFINITY,
        }
    }
}

/// A controller's decision for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// The input u_k \[V\], held over the period (zero-order hold).
    pub u: f64,
    /// The sliding variable s_k, for controllers that have one.
    pub surface: Option<f64>,
}

/// A digital controller driven once per control period by the simulator.
///
/// The simulator calls [`Controller::reset`] with the control period before every run, then
/// [`Controller::control`] once per period. A controller computes u_k from its states at k
/// and then advances them to k + 1 (integrals by the rectangle rule
/// I_{k+1} = I_k + e_k·Ts, SPEC §3).
///
/// `X` is the plant's state type (`f64` for the IPMC); output-feedback controllers implement
/// the trait for every `X`.
pub trait Controller<X = f64> {
    /// Sets every internal state to 0 and the control period to `ts` \[s\].
    fn reset(&mut self, ts: f64);

    /// u_k from the observation, advancing the internal states.
    ///
    /// # Errors
    /// A [`Divergence`] if the law cannot be evaluated (the run then ends as diverged).
    fn control(&mut self, obs: &Observation<X>) -> Result<Action, Divergence>;
}

/// What the registry needs of every controller: its gains and their search box and the
/// `[controller]` options it takes. How it is built on a plant is [`Drives`].
pub trait Registered: Copy + Send + Sync + Sized + 'static {
    /// The gains' names and the PSO search box, in gain order (the order of
    /// [`ControllerConfig::gains`]).
    const BOUNDS: &'static [GainBound];
    /// The [`ControllerConfig`] options that apply (the others are refused with
    /// [`ScenarioError::NotApplicable`]).
    const OPTIONS: &'static [&'static str];
}

/// A controller that drives plant `M`: it controls `M`'s state type and is built on `M`'s
/// nominal model. A plant lists the controllers it takes in its `plant_controllers!`
/// invocation; the compiler rejects a listed controller that lacks this implementation.
pub trait Drives<M: PlantModel>: Registered + Controller<StateOf<M>> {
    /// The controller with `gains` and the options of `config` on the nominal `model`; the
    /// options not in [`Registered::OPTIONS`] have been refused already.
    ///
    /// # Errors
    /// Invalid gains or options.
    fn build(
        config: &ControllerConfig,
        gains: &[f64],
        model: M::Nominal,
    ) -> Result<Self, ScenarioError>;
}

/// The one list of controllers: `Variant(Type) = "name"` with its doc line.
macro_rules! registry {
    ($($(#[doc = $doc:literal])* $variant:ident($ty:ty) = $name:literal,)*) => {
        /// Which controller a scenario runs, by the name the command line and TOML use.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum ControllerKind {
            $($(#[doc = $doc])* #[serde(rename = $name)] $variant,)*
        }

        impl ControllerKind {
            named_variants!(
                "controller", "", "on the command line and in TOML";
                $($variant = $name),*
            );

            /// The PSO search box of this controller's gains, in the order of
            /// [`ControllerConfig::gains`] ([`Registered::BOUNDS`]).
            #[must_use]
            pub fn search_bounds(self) -> &'static [GainBound] {
                match self {
                    $(Self::$variant => <$ty as Registered>::BOUNDS,)*
                }
            }

            /// The `[controller]` options this controller takes ([`Registered::OPTIONS`]).
            #[must_use]
            pub fn options(self) -> &'static [&'static str] {
                match self {
                    $(Self::$variant => <$ty as Registered>::OPTIONS,)*
                }
            }
        }
    };
}

/// A plant's controller enum from the list of the registered controllers it takes,
/// `Variant(Type)` (the variant of [`ControllerKind`], the type implementing [`Drives`] for the
/// plant): the enum with its `kind`, its `Controller` implementation, its builder (refusing
/// the other controllers with [`ScenarioError::WrongController`]) and its lockstep fast path,
/// monomorphized on each concrete controller type.
macro_rules! plant_controllers {
    (
        $(#[doc = $edoc:literal])*
        $vis:vis enum $enum:ident for $model:ty {
            $($(#[doc = $doc:literal])* $variant:ident($ty:ty),)*
        }
    ) => {
        $(#[doc = $edoc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[non_exhaustive]
        $vis enum $enum {
            $($(#[doc = $doc])* $variant($ty),)*
        }

        impl $enum {
            /// The controllers this plant takes, in this list's order.
            pub const KINDS: &'static [$crate::ControllerKind] =
                &[$($crate::ControllerKind::$variant),*];

            /// Which controller this is.
            #[must_use]
            pub fn kind(&self) -> $crate::ControllerKind {
                match self {
                    $(Self::$variant(_) => $crate::ControllerKind::$variant,)*
                }
            }

            /// Builds `kind` from `config`'s options with `gains` on `model`.
            pub(crate) fn build(
                kind: $crate::ControllerKind,
                config: &$crate::ControllerConfig,
                gains: &[f64],
                model: <$model as $crate::PlantModel>::Nominal,
            ) -> Result<Self, $crate::ScenarioError> {
                let refused = || $crate::ScenarioError::WrongController {
                    controller: kind.name(),
                    plant: <$model as $crate::PlantModel>::KIND.name(),
                    takes: Self::KINDS
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", "),
                };
                if !Self::KINDS.contains(&kind) {
                    return Err(refused());
                }
                config.refuse_options_except(kind)?;
                #[allow(unreachable_patterns, reason = "a plant that takes every controller")]
                match kind {
                    $($crate::ControllerKind::$variant => {
                        <$ty as $crate::Drives<$model>>::build(config, gains, model)
                            .map(Self::$variant)
                    })*
                    _ => Err(refused()),
                }
            }

            /// The runs of `controllers` in lockstep, monomorphized on their concrete type
            /// when they all share one kind (they do in a tuning: one scenario, one kind), so
            /// the control law inlines into the loop; a batch that mixes kinds runs the enum.
            pub(crate) fn lockstep<R, D, P>(
                closed_loop: &$crate::ClosedLoop<R, D, P>,
                controllers: &mut [Self],
                cutoffs: &[Option<$crate::Cutoff>],
            ) -> Vec<$crate::Run>
            where
                R: $crate::Signal,
                D: $crate::Signal,
                P: $crate::ContinuousPlant<State = $crate::StateOf<$model>>,
            {
                match controllers.first().map(Self::kind) {
                    $(Some($crate::ControllerKind::$variant) => {
                        let concrete: Option<Vec<$ty>> = controllers
                            .iter()
                            .map(|c| match c {
                                Self::$variant(c) => Some(*c),
                                #[allow(unreachable_patterns, reason = "one-controller plants")]
                                _ => None,
                            })
                            .collect();
                        if let Some(mut concrete) = concrete {
                            return closed_loop.evaluate_lockstep(&mut concrete, cutoffs);
                        }
                    })*
                    #[allow(unreachable_patterns, reason = "a plant that takes every controller")]
                    Some(_) => {}
                    None => return Vec::new(),
                }
                closed_loop.evaluate_lockstep(controllers, cutoffs)
            }
        }

        impl $crate::Controller<$crate::StateOf<$model>> for $enum {
            fn reset(&mut self, ts: f64) {
                match self {
                    $(Self::$variant(c) => {
                        $crate::Controller::<$crate::StateOf<$model>>::reset(c, ts)
                    })*
                }
            }

            #[inline]
            fn control(
                &mut self,
                obs: &$crate::Observation<$crate::StateOf<$model>>,
            ) -> Result<$crate::Action, $crate::Divergence> {
                match self {
                    $(Self::$variant(c) => c.control(obs),)*
                }
            }
        }
    };
}

pub(crate) use plant_controllers;

registry! {
    /// ISMC-RRCF, gains k, ξ, μ, c, δ (Eqs. 22–23); the IPMC only.
    IsmcRrcf(IsmcRrcf) = "ismc-rrcf",
    /// PI-RRCF, gains Kp, Ki; the IPMC only.
    PiRrcf(PiRrcf) = "pi-rrcf",
    /// PID, gains Kp, Ki, Kd; every plant.
    Pid(Pid) = "pid",
    /// ISMC-RRCF with an adaptive boundary layer, gains k, ξ, μ, c, δ, λ.
    IsmcRrcfAdaptive(AdaptiveIsmcRrcf) = "ismc-rrcf-adaptive",
    /// State-feedback ISMC of relative degree 2 (Eq. 7), gains k, ξ, μ, c₁, δ; the pendulum.
    Ismc(StateIsmc) = "ismc",
}

/// The IPMC's controllers in lockstep: the vector kernel where the batch has a vector form,
/// else [`AnyController`]'s monomorphized lockstep ([`PlantModel::lockstep`]).
pub(crate) fn lockstep<R: Signal, D: Signal>(
    closed_loop: &ClosedLoop<R, D, TruePlant>,
    controllers: &mut [AnyController],
    cutoffs: &[Option<Cutoff>],
) -> Vec<Run> {
    <Parameters as PlantModel>::lockstep(closed_loop, controllers, cutoffs)
}

/// Conditional integration for an integrator that moves the command u in the direction of
/// `push` (only its sign counts): whether it may advance after u was computed against the
/// period's actuator limits. The rule is [`::ismc::InputLimits::allows_integration`] (a positive
/// input gain moves u as −e₁, so e₁ = −`push`): frozen when u > upper and push > 0, or
/// u < lower and push < 0. Always true with ±∞ limits, and when the limits are not a valid
/// range.
#[inline]
pub(crate) fn integration_allowed<X>(obs: &Observation<X>, u: f64, push: f64) -> bool {
    ::ismc::InputLimits::new(obs.lower_limit, obs.upper_limit)
        .map_or(true, |limits| limits.allows_integration(u, -push, 1.0))
}

pub(crate) fn check_gain(
    controller: &'static str,
    name: &'static str,
    value: f64,
) -> Result<(), ScenarioError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::InvalidGain {
            controller,
            name,
            value,
        })
    }
}

pub(crate) fn check_time_constant(name: &'static str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::InvalidTimeConstant { name, value })
    }
}

pub(crate) fn wrong_count(
    controller: &'static str,
    expected: usize,
    order: &'static str,
    got: usize,
) -> ScenarioError {
    ScenarioError::WrongGainCount {
        controller,
        expected,
        order,
        got,
    }
}

/// What the controllers' unit tests share.
#[cfg(test)]
mod test_support {
    use super::Observation;

    /// The control period of the unit tests \[s\].
    pub(super) const TS: f64 = 1e-3;

    /// An observation with the actuator limited to |u| ≤ 1 V.
    pub(super) fn limited(t: f64, reference: f64, output: f64) -> Observation {
        Observation {
            lower_limit: -1.0,
            upper_limit: 1.0,
            ..Observation::unlimited(t, reference, output, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::TS;
    use super::*;
    use approx::assert_relative_eq;
    use ipmc_plant::Plant;

    fn obs(t: f64, reference: f64, output: f64) -> Observation {
        Observation::unlimited(t, reference, output, 0.0)
    }

    #[test]
    fn pid_first_steps_by_hand() {
        let mut pid = Pid::new(PidGains::new(2.0, 3.0, 0.5).unwrap());
        pid.reset(TS);
        // k = 0: e = 0.2, f = 0, I = 0: ė = 0.2/0.01 = 20, u = 0.4 + 0 + 10.
        let u0 = pid.control(&obs(0.0, 0.2, 0.0)).unwrap().u;
        assert_relative_eq!(u0, 2.0 * 0.2 + 0.5 * 20.0, max_relative = 1e-15);
        // f_1 = 0 + 1e-3·20 = 0.02, I_1 = 2e-4. k = 1: e = 0.15, ė = (0.15 − 0.02)/0.01 = 13.
        let u1 = pid.control(&obs(TS, 0.2, 0.05)).unwrap().u;
        assert_relative_eq!(
            u1,
            2.0 * 0.15 + 3.0 * 2e-4 + 0.5 * 13.0,
            max_relative = 1e-13
        );
        // reset clears the states.
        pid.reset(TS);
        assert_relative_eq!(pid.control(&obs(0.0, 0.2, 0.0)).unwrap().u, u0);
    }

    #[test]
    fn pi_rrcf_model_first_steps_by_hand() {
        let plant = Plant::default();
        let (a, k) = (plant.a(), |v: f64| plant.gain_k(v));
        let mut pi = PiRrcf::new(PiGains::new(2.0, 5.0).unwrap(), Realization::Model, plant);
        pi.reset(TS);
        // k = 0: e = 0.2, v_0 = 0.4, v_{-1} = 0.
        let v0 = 0.4;
        let u0 = pi.control(&obs(0.0, 0.2, 0.0)).unwrap().u;
        // The controller's K(v) is the plant's table, `gain_k` the 6-term series (1e-14 apart
        // at v = 0.4).
        assert_relative_eq!(u0, (v0 + v0 / (TS * k(v0))) / a, max_relative = 1e-13);
        // I_1 = 2e-4. k = 1: e = 0.1, v_1 = 0.2 + 5·2e-4 = 0.201.
        let v1 = 2.0 * 0.1 + 5.0 * 2e-4;
        let u1 = pi.control(&obs(TS, 0.2, 0.1)).unwrap().u;
        assert_relative_eq!(
            u1,
            (v1 + (v1 - v0) / (TS * k(v1))) / a,
            max_relative = 1e-12
        );
        // k = 2: overshoot, e = −0.3: v held at 0, integral frozen (I_3 = I_2 = 3e-4).
        let u2 = pi.control(&obs(2.0 * TS, 0.2, 0.5)).unwrap().u;
        assert_relative_eq!(u2, (0.0 - v1 / (TS * k(0.0))) / a, max_relative = 1e-12);
        // k = 3: e = 0 → v = Ki·I_3 = 5·3e-4 (the frozen integral).
        let v3 = 5.0 * 3e-4;
        let u3 = pi.control(&obs(3.0 * TS, 0.2, 0.2)).unwrap().u;
        assert_relative_eq!(u3, (v3 + v3 / (TS * k(v3))) / a, max_relative = 1e-9);
    }

    #[test]
    fn pi_rrcf_measured_first_steps_by_hand() {
        let plant = Plant::default();
        let (a, kappa) = (plant.a(), plant.kappa());
        let tau = 0.05;
        let mut pi = PiRrcf::new(
            PiGains::new(2.0, 5.0).unwrap(),
            Realization::measured(tau).unwrap(),
            plant,
        );
        pi.reset(TS);
        // k = 0: y = 0.01, g_0 = 0: ẏ = 0.2, v = 2·0.19.
        let u0 = pi.control(&obs(0.0, 0.2, 0.01)).unwrap().u;
        assert_relative_eq!(u0, (0.38 + kappa * 0.2) / a, max_relative = 1e-14);
        // g_1 = 1e-3·0.2 = 2e-4, I_1 = 1.9e-4. k = 1: y = 0.5 (e = −0.3): v is not held.
        let y_dot = (0.5 - 2e-4) / tau;
        let v1 = 2.0 * -0.3 + 5.0 * 1.9e-4;
        let u1 = pi.control(&obs(TS, 0.2, 0.5)).unwrap().u;
        assert_relative_eq!(u1, (v1 + kappa * y_dot) / a, max_relative = 1e-12);
    }

    #[test]
    fn ismc_rrcf_uses_the_model_lie_derivatives() {
        let plant = Plant::default();
        let mut c = IsmcRrcf::paper(plant);
        c.reset(TS);
        let o = Observation::unlimited(0.0, 0.2, 0.1, 0.7);
        let act = c.control(&o).unwrap();
        let s = 0.34 * -0.1;
        assert_eq!(act.surface, Some(s));
        let expected = c
            .law()
            .control(-0.7 / plant.kappa(), plant.a() / plant.kappa(), -0.1, s)
            .unwrap();
        assert_eq!(act.u, expected);
        // The integral advanced after u: s_1 = c·e₁ + δ·(−0.1·Ts).
        let act1 = c.control(&o).unwrap();
        assert_relative_eq!(act1.surface.unwrap(), s + 0.0013 * -0.1 * TS);
    }

    #[test]
    fn gains_are_validated() {
        assert_eq!(
            PiGains::new(-1.0, 0.0),
            Err(ScenarioError::InvalidGain {
                controller: "pi-rrcf",
                name: "proportional_gain",
                value: -1.0
            })
        );
        assert!(matches!(
            PidGains::from_slice(&[1.0, f64::INFINITY, 0.0]),
            Err(ScenarioError::InvalidGain {
                name: "integral_gain",
                ..
            })
        ));
        assert!(matches!(
            PidGains::from_slice(&[1.0, 2.0]),
            Err(ScenarioError::WrongGainCount {
                expected: 3,
                got: 2,
                ..
            })
        ));
        assert!(Realization::measured(0.0).is_err());
        let pid = Pid::new(PidGains::new(1.0, 1.0, 1.0).unwrap());
        assert!(matches!(
            pid.with_derivative_filter(f64::NAN),
            Err(ScenarioError::InvalidTimeConstant {
                name: "derivative_filter",
                ..
            })
        ));
    }
}
