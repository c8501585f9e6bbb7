//! PID with a first-order derivative filter (SPEC §3), the paper's baseline.

use super::{
    Action, Controller, Drives, Observation, Registered, check_gain, check_time_constant,
    integration_allowed, wrong_count,
};
use crate::simulate::{
    BlockObservation, LaneBlock, LaneState, VectorLaw, blocks, copy_block_lane,
    integration_allowed as lanes_allowed,
};
use crate::{ControllerConfig, Divergence, GainBound, PlantModel, ScenarioError};

const PID: &str = crate::ControllerKind::Pid.name();

/// Proportional, integral and derivative gains (Kp, Ki, Kd), validated finite and ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Kp.
    pub proportional_gain: f64,
    /// Ki \[1/s\].
    pub integral_gain: f64,
    /// Kd \[s\].
    pub derivative_gain: f64,
}

impl PidGains {
    /// Validated gains.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidGain`] naming the gain.
    pub fn new(
        proportional_gain: f64,
        integral_gain: f64,
        derivative_gain: f64,
    ) -> Result<Self, ScenarioError> {
        check_gain(PID, "proportional_gain", proportional_gain)?;
        check_gain(PID, "integral_gain", integral_gain)?;
        check_gain(PID, "derivative_gain", derivative_gain)?;
        Ok(Self {
            proportional_gain,
            integral_gain,
            derivative_gain,
        })
    }

    /// From exactly three values Kp, Ki, Kd.
    ///
    /// # Errors
    /// [`ScenarioError::WrongGainCount`], or as [`PidGains::new`].
    pub fn from_slice(g: &[f64]) -> Result<Self, ScenarioError> {
        match *g {
            [kp, ki, kd] => Self::new(kp, ki, kd),
            _ => Err(wrong_count(PID, 3, "Kp, Ki, Kd", g.len())),
        }
    }
}

/// PID with a first-order derivative filter (SPEC §3): e = r − y,
/// ė_f,k = (e_k − f_k)/τ_d, u_k = Kp·e_k + Ki·I_k + Kd·ė_f,k, then
/// f_{k+1} = f_k + Ts·ė_f,k and I_{k+1} = I_k + e_k·Ts, with f_0 = I_0 = 0.
///
/// **Anti-windup** (on by default, [`Pid::with_anti_windup`]): conditional integration, the
/// rule ISMC-RRCF uses ([`ismc::InputLimits::allows_integration`]). ∂u/∂I = Ki ≥ 0 and the
/// update adds e_k·Ts, so it moves u in the direction of e_k: I is not advanced in a period
/// whose u_k lies above the period's upper limit while e_k > 0, or below its lower limit while
/// e_k < 0. With an ideal actuator the limits are ±∞, neither case can hold, and the law is
/// the one above bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    gains: PidGains,
    derivative_filter: f64,
    integral: f64,
    filter: f64,
    ts: f64,
    anti_windup: bool,
}

impl Pid {
    /// The paper's derivative filter time constant τ_d = 10 ms (SPEC §3).
    pub const DERIVATIVE_FILTER: f64 = 0.01;

    /// A PID with τ_d = [`Pid::DERIVATIVE_FILTER`].
    #[must_use]
    pub fn new(gains: PidGains) -> Self {
        Self {
            gains,
            derivative_filter: Self::DERIVATIVE_FILTER,
            integral: 0.0,
            filter: 0.0,
            ts: 0.0,
            anti_windup: true,
        }
    }

    anti_windup_setter!(
        "Switches the conditional integration under saturation on (the default) or off."
    );

    /// Sets the derivative filter time constant τ_d \[s\].
    ///
    /// # Errors
    /// [`ScenarioError::InvalidTimeConstant`] if τ_d is not positive and finite.
    pub fn with_derivative_filter(mut self, tau_d: f64) -> Result<Self, ScenarioError> {
        check_time_constant("derivative_filter", tau_d)?;
        self.derivative_filter = tau_d;
        Ok(self)
    }
}

impl Pid {
    /// Sets the integral and the filter to 0 and the control period to `ts` \[s\] (what
    /// [`Controller::reset`] does, for any state type).
    pub fn reset(&mut self, ts: f64) {
        self.integral = 0.0;
        self.filter = 0.0;
        self.ts = ts;
    }
}

impl<X> Controller<X> for Pid {
    fn reset(&mut self, ts: f64) {
        Pid::reset(self, ts);
    }

    #[inline]
    fn control(&mut self, obs: &Observation<X>) -> Result<Action, Divergence> {
        let g = &self.gains;
        let e = obs.reference - obs.output;
        let e_dot = (e - self.filter) / self.derivative_filter;
        let u =
            g.proportional_gain * e + g.integral_gain * self.integral + g.derivative_gain * e_dot;
        self.filter += self.ts * (e - self.filter) / self.derivative_filter;
        if !self.anti_windup || integration_allowed(obs, u, e) {
            self.integral += e * self.ts;
        }
        Ok(Action { u, surface: None })
    }
}

/// PID on blocks of lanes: [`Pid::control`]'s steps lane by lane, in its order.
impl VectorLaw for Pid {
    type Lanes<const B: usize> = PidLanes<B>;

    fn lanes<const B: usize>(controllers: &[Self]) -> Option<PidLanes<B>> {
        let first = controllers.first()?;
        if controllers
            .iter()
            .any(|c| c.ts != first.ts || c.anti_windup != first.anti_windup)
        {
            return None;
        }
        let of = |f: fn(&Self) -> f64| blocks::<B>(controllers.iter().map(f));
        let [kp, ki, kd, tau, integral, filter] = [
            of(|c| c.gains.proportional_gain),
            of(|c| c.gains.integral_gain),
            of(|c| c.gains.derivative_gain),
            of(|c| c.derivative_filter),
            of(|c| c.integral),
            of(|c| c.filter),
        ];
        Some(PidLanes {
            blocks: (0..kp.len())
                .map(|b| PidBlock {
                    kp: kp[b],
                    ki: ki[b],
                    kd: kd[b],
                    tau: tau[b],
                    integral: integral[b],
                    filter: filter[b],
                })
                .collect(),
            ts: first.ts,
            anti_windup: first.anti_windup,
        })
    }
}

/// The lanes of [`Pid`]s.
pub(crate) struct PidLanes<const B: usize> {
    blocks: Vec<PidBlock<B>>,
    ts: f64,
    anti_windup: bool,
}

/// One block of [`PidLanes`]: each lane's gains, filter constant and state.
#[derive(Clone, Copy)]
struct PidBlock<const B: usize> {
    kp: [f64; B],
    ki: [f64; B],
    kd: [f64; B],
    tau: [f64; B],
    integral: [f64; B],
    filter: [f64; B],
}

impl<const B: usize> LaneBlock<B> for PidBlock<B> {
    fn rows_mut(&mut self) -> impl IntoIterator<Item = &mut [f64; B]> {
        [
            &mut self.kp,
            &mut self.ki,
            &mut self.kd,
            &mut self.tau,
            &mut self.integral,
            &mut self.filter,
        ]
    }
}

impl<const B: usize> LaneState<B> for PidLanes<B> {
    #[inline(always)]
    fn control(&mut self, b: usize, obs: &BlockObservation<B>) -> [f64; B] {
        let block = &mut self.blocks[b];
        let (kp, ki, kd, tau) = (block.kp, block.ki, block.kd, block.tau);
        let (integral, filter) = (block.integral, block.filter);
        let ts = self.ts;
        // Plain loops, not `core::array::from_fn` (see the ISMC-RRCF lanes).
        let mut e = [0.0; B];
        let mut u = [0.0; B];
        let mut next_filter = [0.0; B];
        for i in 0..B {
            e[i] = obs.reference - obs.output[i];
            let e_dot = (e[i] - filter[i]) / tau[i];
            u[i] = kp[i] * e[i] + ki[i] * integral[i] + kd[i] * e_dot;
            next_filter[i] = filter[i] + ts * (e[i] - filter[i]) / tau[i];
        }
        block.filter = next_filter;
        let allowed = if self.anti_windup {
            lanes_allowed(obs, &u, &e)
        } else {
            [true; B]
        };
        let mut next = integral;
        for i in 0..B {
            if allowed[i] {
                next[i] = integral[i] + e[i] * ts;
            }
        }
        block.integral = next;
        u
    }

    fn copy_lane(&mut self, from: usize, to: usize) {
        copy_block_lane(&mut self.blocks, from, to);
    }
}

impl Registered for Pid {
    /// The paper gives no box; this project uses Kp ∈ [0, 500], Ki ∈ [0, 10 000] 1/s,
    /// Kd ∈ [0, 5] s. The gains that diverge start around Kp ≈ 400 (Ki = 2000, Kd = 0.5),
    /// inside the box, and a 20 × 60 swarm (seed 1) finds (226, 209, 0.000 27), Kd near its
    /// natural lower bound 0. `docs/CONTROLLERS.md` records the exploration.
    const BOUNDS: &'static [GainBound] = &[
        GainBound::new("proportional_gain", 0.0, 500.0),
        GainBound::new("integral_gain", 0.0, 10_000.0),
        GainBound::new("derivative_gain", 0.0, 5.0),
    ];
    const OPTIONS: &'static [&'static str] = &["derivative_filter", "anti_windup"];
}

/// PID drives every plant: it is output feedback and never reads the model. It takes the
/// τ_d of `config` (default [`Pid::DERIVATIVE_FILTER`]) and its `anti_windup` (default on).
impl<M: PlantModel> Drives<M> for Pid {
    fn build(
        config: &ControllerConfig,
        gains: &[f64],
        _model: M::Nominal,
    ) -> Result<Self, ScenarioError> {
        let tau_d = config.derivative_filter.unwrap_or(Self::DERIVATIVE_FILTER);
        Ok(Self::new(PidGains::from_slice(gains)?)
            .with_derivative_filter(tau_d)?
            .with_anti_windup(config.anti_windup.unwrap_or(true)))
    }
}

/// PID as a [`crate::Design`] for any plant ([`Pid::design`]): gains Kp, Ki, Kd over the
/// box of [`Registered::BOUNDS`] unless [`crate::Setup::with_bounds`] overrides it, the
/// derivative filter τ_d ([`Pid::DERIVATIVE_FILTER`] by default) and anti-windup (on by
/// default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidDesign {
    derivative_filter: f64,
    anti_windup: bool,
}

impl Pid {
    /// PID for any plant, to tune in a [`crate::Setup`]: τ_d = [`Pid::DERIVATIVE_FILTER`],
    /// anti-windup on.
    #[must_use]
    pub fn design() -> PidDesign {
        PidDesign {
            derivative_filter: Self::DERIVATIVE_FILTER,
            anti_windup: true,
        }
    }
}

impl PidDesign {
    /// The design with derivative filter τ_d \[s\].
    ///
    /// # Errors
    /// [`ScenarioError::InvalidTimeConstant`] unless τ_d is finite and > 0.
    pub fn with_derivative_filter(mut self, tau_d: f64) -> Result<Self, ScenarioError> {
        check_time_constant("derivative_filter", tau_d)?;
        self.derivative_filter = tau_d;
        Ok(self)
    }

    /// The design with anti-windup on (the default) or off.
    #[must_use]
    pub fn with_anti_windup(mut self, on: bool) -> Self {
        self.anti_windup = on;
        self
    }
}

impl<X> crate::Design<X> for PidDesign {
    type Controller = Pid;

    fn gains(&self) -> &[GainBound] {
        Pid::BOUNDS
    }

    fn build(&self, gains: &[f64]) -> Result<Pid, ScenarioError> {
        Ok(Pid::new(PidGains::from_slice(gains)?)
            .with_derivative_filter(self.derivative_filter)?
            .with_anti_windup(self.anti_windup))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    use super::super::test_support::{TS, limited};

    #[test]
    fn the_integral_is_frozen_only_while_it_pushes_u_further_out() {
        let gains = PidGains::new(2.0, 3.0, 0.5).unwrap();
        let mut on = Pid::new(gains);
        let mut off = Pid::new(gains).with_anti_windup(false);
        on.reset(TS);
        off.reset(TS);
        // k = 0: e = 0.2, u = 10.4 > 1 and e > 0: frozen (off: I_1 = 2e-4).
        let u0 = on.control(&limited(0.0, 0.2, 0.0)).unwrap().u;
        assert_eq!(u0, off.control(&limited(0.0, 0.2, 0.0)).unwrap().u);
        assert!(u0 > 1.0);
        assert_eq!(on.integral, 0.0);
        assert_relative_eq!(off.integral, 2e-4);
        // k = 1: e = 0.15, ė = 13: u = 0.3 + Ki·I_1 + 6.5.
        let u1 = on.control(&limited(TS, 0.2, 0.05)).unwrap().u;
        assert_relative_eq!(u1, 0.3 + 6.5, max_relative = 1e-13);
        let u1_off = off.control(&limited(TS, 0.2, 0.05)).unwrap().u;
        assert_relative_eq!(u1_off, 0.3 + 3.0 * 2e-4 + 6.5, max_relative = 1e-13);
        // Above the limit with e < 0 the update pulls u back in: it integrates.
        let mut pid = Pid::new(PidGains::new(0.0, 1e4, 0.0).unwrap());
        pid.reset(TS);
        pid.integral = 1.0; // u = 1e4 > 1
        pid.control(&limited(0.0, 0.2, 0.3)).unwrap();
        assert_relative_eq!(pid.integral, 1.0 - 0.1 * TS, max_relative = 1e-15);
        // Below the lower limit with e < 0: frozen.
        pid.integral = -1.0;
        pid.control(&limited(0.0, 0.2, 0.3)).unwrap();
        assert_eq!(pid.integral, -1.0);
        // An ideal actuator never freezes it.
        pid.control(&Observation::unlimited(0.0, 0.2, 0.3, 0.0))
            .unwrap();
        assert_relative_eq!(pid.integral, -1.0 - 0.1 * TS, max_relative = 1e-15);
    }
}
