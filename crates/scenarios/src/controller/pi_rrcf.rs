//! PI-RRCF: a PI law through the RRCF operators A and B (Eqs. 20–21), with the two
//! realizations of SPEC §3.

use ipmc_plant::model::LaneIntervals;
use ipmc_plant::{Parameters, Plant};

use super::{
    Action, Controller, Drives, Observation, Registered, check_gain, check_time_constant,
    integration_allowed, wrong_count,
};
use crate::simulate::{
    BlockObservation, LaneBlock, LaneState, VectorLaw, blocks, copy_block_lane,
    integration_allowed as lanes_allowed,
};
use crate::{ControllerConfig, Divergence, GainBound, RealizationKind, ScenarioError};

const PI_RRCF: &str = crate::ControllerKind::PiRrcf.name();

/// Proportional and integral gains (Kp, Ki), validated finite and ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiGains {
    /// Kp.
    pub proportional_gain: f64,
    /// Ki \[1/s\].
    pub integral_gain: f64,
}

impl PiGains {
    /// Validated gains.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidGain`] naming the gain.
    pub fn new(proportional_gain: f64, integral_gain: f64) -> Result<Self, ScenarioError> {
        check_gain(PI_RRCF, "proportional_gain", proportional_gain)?;
        check_gain(PI_RRCF, "integral_gain", integral_gain)?;
        Ok(Self {
            proportional_gain,
            integral_gain,
        })
    }

    /// From exactly two values Kp, Ki.
    ///
    /// # Errors
    /// [`ScenarioError::WrongGainCount`], or as [`PiGains::new`].
    pub fn from_slice(g: &[f64]) -> Result<Self, ScenarioError> {
        match *g {
            [kp, ki] => Self::new(kp, ki),
            _ => Err(wrong_count(PI_RRCF, 2, "Kp, Ki", g.len())),
        }
    }
}

/// How PI-RRCF obtains the ẏ that its operator A(y) = −κ·ẏ (Eq. 20) needs (SPEC §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Realization {
    /// ŷ = N(v): by the Bezout identity u = D(v) = (v + v̇/K(v))/a, v̇ the backward difference
    /// of the controller's own signal v, which is held at v ≥ 0 (the domain of N).
    Model,
    /// ŷ = the measured y, ẏ from a first-order filter with time constant τ \[s\].
    Measured {
        /// τ \[s\], positive.
        tau: f64,
    },
}

impl Realization {
    /// `Measured { tau }`, validated.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidTimeConstant`] if τ is not positive and finite.
    pub fn measured(tau: f64) -> Result<Self, ScenarioError> {
        check_time_constant("tau", tau)?;
        Ok(Self::Measured { tau })
    }
}

/// PI-RRCF: e = r − y, v = Kp·e + Ki·∫e, u = B⁻¹(v − A(ŷ)) with A, B of Eqs. (20)–(21) of the
/// controller's model. Discrete forms (SPEC §3):
///
/// - [`Realization::Model`]: v_k = max(0, Kp·e_k + Ki·I_k),
///   u_k = (v_k + (v_k − v_{k−1})/(Ts·K(v_k)))/a, v_{−1} = 0; I is not advanced when v_k was
///   held at 0 and e_k < 0.
/// - [`Realization::Measured`]: v_k = Kp·e_k + Ki·I_k (not held: ŷ is the measurement, N is
///   never evaluated at v), ẏ_k = (y_k − g_k)/τ, g_{k+1} = g_k + Ts·(y_k − g_k)/τ, g_0 = 0,
///   u_k = (v_k + κ·ẏ_k)/a.
///
/// **Anti-windup** (on by default, [`PiRrcf::with_anti_windup`]), in addition to the `Model`
/// rule above (which keeps v in N's domain and knows nothing of the actuator): conditional
/// integration against the actuator's limits, the rule of ISMC-RRCF and PID
/// ([`ismc::InputLimits::allows_integration`]). The integral enters u only through v, and
/// ∂v/∂I = Ki ≥ 0; u increases with v (`Measured`: ∂u/∂v = 1/a > 0; `Model`: u = D(v), whose
/// static part v/a and dominant difference term v/(a·Ts·K(v)) both increase with v, and x
/// follows v). The update adds e_k·Ts, so it moves u in the direction of e_k: I is not advanced
/// in a period whose u_k lies above the upper limit while e_k > 0, or below the lower limit
/// while e_k < 0. `Model` also conditions its memory (the conditioning technique of Hanus,
/// Kinnaert & Henrotte, *Automatica* 23(6), 1987: the controller's state is set to what the
/// realized input implies): D assumes that x follows v, which a clamped u breaks, so in a
/// period whose u_k lies outside the limits the memory becomes the v̂ that the applied
/// u_sat = clamp(u_k) realizes, D(v̂) = u_sat with K(v_k):
/// v̂ = (a·u_sat·Ts·K(v_k) + v_{k−1})/(Ts·K(v_k) + 1), instead of v_k. Without it, freezing
/// the integral alone lets v fall by Kp·Δy in the second period of a saturated step, the
/// difference term turns u negative and x leaves its domain (measured: at t = 2 ms with
/// |u| ≤ 0.5 V and the tuned gains 8.6, 8669). With an ideal actuator (±∞) none of this
/// happens and the law is the one above bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiRrcf {
    gains: PiGains,
    realization: Realization,
    model: Plant,
    integral: f64,
    /// `Model`: v_{k−1}; `Measured`: the filter state g_k.
    memory: f64,
    ts: f64,
    anti_windup: bool,
}

impl PiRrcf {
    /// The controller on `model`.
    #[must_use]
    pub fn new(gains: PiGains, realization: Realization, model: Plant) -> Self {
        Self {
            gains,
            realization,
            model,
            integral: 0.0,
            memory: 0.0,
            ts: 0.0,
            anti_windup: true,
        }
    }

    anti_windup_setter!(
        "Switches the conditional integration under saturation on (the default) or off."
    );
}

impl PiRrcf {
    /// Sets the integral and the memory to 0 and the control period to `ts` \[s\] (what
    /// [`Controller::reset`] does, for any state type).
    pub fn reset(&mut self, ts: f64) {
        self.integral = 0.0;
        self.memory = 0.0;
        self.ts = ts;
    }
}

impl<X> Controller<X> for PiRrcf {
    fn reset(&mut self, ts: f64) {
        PiRrcf::reset(self, ts);
    }

    #[inline]
    fn control(&mut self, obs: &Observation<X>) -> Result<Action, Divergence> {
        let e = obs.reference - obs.output;
        let raw = self.gains.proportional_gain * e + self.gains.integral_gain * self.integral;
        let a = self.model.a();
        let (u, advance_integral) = match self.realization {
            Realization::Model => {
                let held = raw < 0.0;
                let v = if held { 0.0 } else { raw };
                // K(v) in the fused form the simulator uses (`Plant::output_and_gain`, ~1e-15 of
                // `gain_k`).
                let gain = self.model.output_and_gain(v).gain;
                let step = self.ts * gain;
                let u = (v + (v - self.memory) / step) / a;
                self.memory = if self.anti_windup && (u > obs.upper_limit || u < obs.lower_limit) {
                    // The v that the clamped input realizes: D(v̂) = u_applied with K(v).
                    let applied = u.clamp(obs.lower_limit, obs.upper_limit);
                    (a * applied * step + self.memory) / (step + 1.0)
                } else {
                    v
                };
                (u, !(held && e < 0.0))
            }
            Realization::Measured { tau } => {
                let y_dot = (obs.output - self.memory) / tau;
                self.memory += self.ts * (obs.output - self.memory) / tau;
                ((raw + self.model.kappa() * y_dot) / a, true)
            }
        };
        if advance_integral && (!self.anti_windup || integration_allowed(obs, u, e)) {
            self.integral += e * self.ts;
        }
        Ok(Action { u, surface: None })
    }
}

/// PI-RRCF on blocks of lanes: [`PiRrcf::control`]'s steps lane by lane, in its order. K(v) of
/// the `Model` realization comes from the model's table for all lanes of a block at once
/// ([`Plant::shape_lanes`], the same bits as [`Plant::output_and_gain`]), times each lane's
/// model coefficient. Lanes share the realization (each its own τ), the control period and
/// the anti-windup switch.
impl VectorLaw for PiRrcf {
    type Lanes<const B: usize> = PiRrcfLanes<B>;

    fn lanes<const B: usize>(controllers: &[Self]) -> Option<PiRrcfLanes<B>> {
        let first = controllers.first()?;
        let model_realization = matches!(first.realization, Realization::Model);
        if controllers.iter().any(|c| {
            matches!(c.realization, Realization::Model) != model_realization
                || c.ts != first.ts
                || c.anti_windup != first.anti_windup
        }) {
            return None;
        }
        let of = |f: fn(&Self) -> f64| blocks::<B>(controllers.iter().map(f));
        let [kp, ki, a, k_coeff] = [
            of(|c| c.gains.proportional_gain),
            of(|c| c.gains.integral_gain),
            of(|c| c.model.a()),
            of(|c| c.model.gain_coefficient()),
        ];
        let [kappa, tau, integral, memory] = [
            of(|c| c.model.kappa()),
            of(|c| match c.realization {
                Realization::Model => 1.0,
                Realization::Measured { tau } => tau,
            }),
            of(|c| c.integral),
            of(|c| c.memory),
        ];
        Some(PiRrcfLanes {
            blocks: (0..kp.len())
                .map(|b| PiRrcfBlock {
                    kp: kp[b],
                    ki: ki[b],
                    a: a[b],
                    k_coeff: k_coeff[b],
                    kappa: kappa[b],
                    tau: tau[b],
                    integral: integral[b],
                    memory: memory[b],
                    intervals: LaneIntervals::new(),
                })
                .collect(),
            table: first.model,
            model_realization,
            ts: first.ts,
            anti_windup: first.anti_windup,
        })
    }
}

/// The lanes of [`PiRrcf`]s.
pub(crate) struct PiRrcfLanes<const B: usize> {
    blocks: Vec<PiRrcfBlock<B>>,
    /// The table K(v) is read from (the same for every plant).
    table: Plant,
    /// Whether the lanes realize ŷ = N(v) (`Model`) or filter the measurement (`Measured`).
    model_realization: bool,
    ts: f64,
    anti_windup: bool,
}

/// One block of [`PiRrcfLanes`].
#[derive(Clone, Copy)]
struct PiRrcfBlock<const B: usize> {
    kp: [f64; B],
    ki: [f64; B],
    /// Each lane's model: a, K's coefficient and κ.
    a: [f64; B],
    k_coeff: [f64; B],
    kappa: [f64; B],
    /// τ of `Measured` (unused by `Model`).
    tau: [f64; B],
    integral: [f64; B],
    /// `Model`: v_{k−1}; `Measured`: the filter state g_k.
    memory: [f64; B],
    /// The table intervals of the lanes' last v (`Model`).
    intervals: LaneIntervals<B>,
}

impl<const B: usize> LaneBlock<B> for PiRrcfBlock<B> {
    fn rows_mut(&mut self) -> impl IntoIterator<Item = &mut [f64; B]> {
        [
            &mut self.kp,
            &mut self.ki,
            &mut self.a,
            &mut self.k_coeff,
            &mut self.kappa,
            &mut self.tau,
            &mut self.integral,
            &mut self.memory,
        ]
    }
}

impl<const B: usize> PiRrcfLanes<B> {
    /// `Model`: u_k and the new memory of every lane of block `b`, and whether v_k was held
    /// at 0.
    #[inline(always)]
    fn model(
        &mut self,
        b: usize,
        obs: &BlockObservation<B>,
        raw: &[f64; B],
    ) -> ([f64; B], [bool; B]) {
        let block = &mut self.blocks[b];
        let (a, k_coeff, memory) = (block.a, block.k_coeff, block.memory);
        let mut held = [false; B];
        let mut v = [0.0; B];
        for i in 0..B {
            held[i] = raw[i] < 0.0;
            v[i] = if held[i] { 0.0 } else { raw[i] };
        }
        let [_, ratio] = self.table.shape_lanes(&v, &mut block.intervals);
        let ts = self.ts;
        let mut u = [0.0; B];
        let mut next = [0.0; B];
        for i in 0..B {
            let step = ts * (k_coeff[i] * ratio[i]);
            u[i] = (v[i] + (v[i] - memory[i]) / step) / a[i];
            let (lower, upper) = (obs.lower[i], obs.upper[i]);
            next[i] = if self.anti_windup && (u[i] > upper || u[i] < lower) {
                // `u.clamp(lower, upper)` where u lies outside them.
                let applied = if u[i] > upper { upper } else { lower };
                (a[i] * applied * step + memory[i]) / (step + 1.0)
            } else {
                v[i]
            };
        }
        block.memory = next;
        (u, held)
    }

    /// `Measured`: u_k of every lane of block `b`, advancing the filter.
    #[inline(always)]
    fn measured(&mut self, b: usize, obs: &BlockObservation<B>, raw: &[f64; B]) -> [f64; B] {
        let block = &mut self.blocks[b];
        let (a, kappa, tau, memory) = (block.a, block.kappa, block.tau, block.memory);
        let ts = self.ts;
        let mut u = [0.0; B];
        let mut next = [0.0; B];
        for i in 0..B {
            let y = obs.output[i];
            let y_dot = (y - memory[i]) / tau[i];
            next[i] = memory[i] + ts * (y - memory[i]) / tau[i];
            u[i] = (raw[i] + kappa[i] * y_dot) / a[i];
        }
        block.memory = next;
        u
    }
}

impl<const B: usize> LaneState<B> for PiRrcfLanes<B> {
    #[inline(always)]
    fn control(&mut self, b: usize, obs: &BlockObservation<B>) -> [f64; B] {
        let block = &self.blocks[b];
        let (kp, ki, integral) = (block.kp, block.ki, block.integral);
        let mut e = [0.0; B];
        let mut raw = [0.0; B];
        for i in 0..B {
            e[i] = obs.reference - obs.output[i];
            raw[i] = kp[i] * e[i] + ki[i] * integral[i];
        }
        let (u, held) = if self.model_realization {
            self.model(b, obs, &raw)
        } else {
            (self.measured(b, obs, &raw), [false; B])
        };
        let allowed = if self.anti_windup {
            lanes_allowed(obs, &u, &e)
        } else {
            [true; B]
        };
        let ts = self.ts;
        let mut next = [0.0; B];
        for i in 0..B {
            let advance = !(held[i] && e[i] < 0.0) && allowed[i];
            next[i] = if advance {
                integral[i] + e[i] * ts
            } else {
                integral[i]
            };
        }
        self.blocks[b].integral = next;
        u
    }

    fn copy_lane(&mut self, from: usize, to: usize) {
        copy_block_lane(&mut self.blocks, from, to);
        self.blocks[to / B].intervals.forget(to % B);
    }
}

impl Registered for PiRrcf {
    /// The paper gives no box; this project uses Kp ∈ [0, 50], Ki ∈ [0, 20 000] 1/s. There is
    /// no input limit in the paper's setting, so the ISE keeps falling with the gains until
    /// the sampled loop loses stability or drives x out of its domain: the box contains that
    /// edge (the gains that diverge start around Ki ≈ 16 000 at Kp = 5.8), and a 20 × 60
    /// swarm (seed 1) finds (8.6, 8 669), inside it. `docs/CONTROLLERS.md` records the
    /// exploration.
    const BOUNDS: &'static [GainBound] = &[
        GainBound::new("proportional_gain", 0.0, 50.0),
        GainBound::new("integral_gain", 0.0, 20_000.0),
    ];
    const OPTIONS: &'static [&'static str] = &["realization", "tau", "anti_windup"];
}

impl Drives<Parameters> for PiRrcf {
    fn build(
        config: &ControllerConfig,
        gains: &[f64],
        model: Plant,
    ) -> Result<Self, ScenarioError> {
        let realization = match config.realization.unwrap_or(RealizationKind::Model) {
            RealizationKind::Model => {
                if config.tau.is_some() {
                    return Err(ScenarioError::NotApplicable {
                        option: "tau",
                        controller: PI_RRCF,
                    });
                }
                Realization::Model
            }
            RealizationKind::Measured => {
                Realization::measured(config.tau.unwrap_or(ControllerConfig::TAU))?
            }
        };
        Ok(Self::new(PiGains::from_slice(gains)?, realization, model)
            .with_anti_windup(config.anti_windup.unwrap_or(true)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    use super::super::test_support::{TS, limited};

    #[test]
    fn model_realization_conditions_its_integral_and_its_memory() {
        let plant = Plant::default();
        let a = plant.a();
        let gain = |v: f64| plant.output_and_gain(v).gain;
        let gains = PiGains::new(2.0, 5.0).unwrap();
        let mut pi = PiRrcf::new(gains, Realization::Model, plant);
        pi.reset(TS);
        // k = 0: e = 0.2, v_0 = 0.4: u_0 = D(v_0) is far above 1 V.
        let u0 = Controller::<f64>::control(&mut pi, &limited(0.0, 0.2, 0.0))
            .unwrap()
            .u;
        let step = TS * gain(0.4);
        assert_relative_eq!(u0, (0.4 + 0.4 / step) / a, max_relative = 1e-13);
        assert!(u0 > 1.0);
        // The integral is frozen (u > 1, e > 0), and the memory is the v̂ that 1 V realizes,
        // D(v̂) = 1 with K(v_0): v̂ = a·Ts·K/(Ts·K + 1).
        assert_eq!(pi.integral, 0.0);
        assert_relative_eq!(pi.memory, a * step / (step + 1.0), max_relative = 1e-15);
        assert!(pi.memory < 0.4);
        // Off: the plain law of the unit tests in the module above.
        let mut off = PiRrcf::new(gains, Realization::Model, plant).with_anti_windup(false);
        off.reset(TS);
        Controller::<f64>::control(&mut off, &limited(0.0, 0.2, 0.0)).unwrap();
        assert_eq!((off.integral, off.memory), (0.2 * TS, 0.4));
        // Measured: u = (v + κ·ẏ)/a with ∂u/∂v = 1/a, the same freeze rule.
        let mut measured = PiRrcf::new(gains, Realization::measured(0.05).unwrap(), plant);
        measured.reset(TS);
        let u = Controller::<f64>::control(&mut measured, &limited(0.0, 0.2, 0.5))
            .unwrap()
            .u;
        // y = 0.5: ẏ = 10, u = (−0.6 + κ·10)/a > 1, but e < 0 pulls u back in: integrates.
        assert!(u > 1.0);
        assert_relative_eq!(measured.integral, -0.3 * TS, max_relative = 1e-15);
        // v = −0.6 − 50, ẏ = 0: u = v/a below −1 with e < 0: frozen.
        measured.integral = -10.0;
        measured.memory = 0.5;
        let u = Controller::<f64>::control(&mut measured, &limited(0.0, 0.2, 0.5))
            .unwrap()
            .u;
        assert!(u < -1.0);
        assert_eq!(measured.integral, -10.0);
    }
}
