//! ISMC-RRCF (Eqs. 22–23): the paper's controller.

use ipmc_plant::{Parameters, Plant};
use ismc::{AdaptiveBoundaryLayer, FirstOrderIsmc, InputLimits, IsmcGains, OddPower, Switching};

use super::{Action, Controller, Drives, Observation, Registered};
use crate::simulate::{BlockObservation, LaneBlock, LaneState, VectorLaw, blocks, copy_block_lane};
use crate::{ControllerConfig, Divergence, GainBound, ScenarioError, SwitchingKind};

/// ISMC-RRCF: the first-order integral sliding mode law of Eqs. (22)–(23) on the RRCF-
/// stabilized plant, with L_f h = −x/κ and L_g h = a/κ of the controller's *model*.
///
/// e₁ = y − r, s_k = c·e₁ + δ·I_k, u_k = −(c·L_f h + δ·e₁ + k·s + ξ·sw(s) + μ·s^{p/q})/(c·L_g h),
/// then I_{k+1} = I_k + e₁·Ts.
///
/// **Anti-windup** (on by default, [`IsmcRrcf::with_anti_windup`]): while the actuator
/// saturates, the surface integral δ∫e₁ is conditioned: I is not advanced in a period whose
/// command lies outside the actuator's limits when the update would push it further out
/// (conditional integration, [`ismc::InputLimits::allows_integration`]). With an ideal
/// actuator the limits are ±∞ and the law is exactly Eq. (23).
///
/// **Adaptive boundary layer** (off by default, [`IsmcRrcf::with_adaptive_boundary_layer`]):
/// sw(s) is sat(s/Δ_k) with Δ_k the state of an [`ismc::AdaptiveBoundaryLayer`] driven by the
/// switching gain ξ (Slotine's balance condition Δ̇ + λΔ = ξ, so Δ → clamp(ξ/λ, Δ_min, Δ_max)).
/// Δ sits beside the integral: `reset` restores Δ(0), and Δ advances after u exactly when the
/// integral does, so it is held in the periods the anti-windup freezes the integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsmcRrcf {
    law: FirstOrderIsmc,
    model: Plant,
    /// −1/κ, so that L_f h = −x/κ is one multiplication.
    neg_inv_kappa: f64,
    /// L_g h = a/κ of the model, constant (computed once, not per period).
    lie_g_h: f64,
    /// −1/(c·L_g h), so that u is the numerator of Eq. (23) times this (not finite if c·L_g h
    /// is 0: then the law's own error is returned).
    scale: f64,
    integral: f64,
    ts: f64,
    anti_windup: bool,
    adaptive: Option<AdaptiveBoundaryLayer>,
}

impl IsmcRrcf {
    /// The controller from validated gains, a switching function, the terminal power p/q and
    /// the model plant whose Lie derivatives it uses.
    #[must_use]
    pub fn new(gains: IsmcGains, switching: Switching, power: OddPower, model: Plant) -> Self {
        Self {
            law: FirstOrderIsmc::new(gains, switching, power),
            model,
            neg_inv_kappa: -1.0 / model.kappa(),
            lie_g_h: model.lie_g_h(),
            scale: -1.0 / (gains.surface_gain * model.lie_g_h()),
            integral: 0.0,
            ts: 0.0,
            anti_windup: true,
            adaptive: None,
        }
    }

    /// Replaces the fixed switching function by sat(s/Δ_k) with Δ_k evolving as `layer`
    /// (driven by ξ), reset with the integral.
    #[must_use]
    pub fn with_adaptive_boundary_layer(mut self, layer: AdaptiveBoundaryLayer) -> Self {
        self.adaptive = Some(layer);
        self
    }

    /// The adaptive boundary layer and its current Δ_k, if one is used.
    #[must_use]
    pub fn adaptive_boundary_layer(&self) -> Option<&AdaptiveBoundaryLayer> {
        self.adaptive.as_ref()
    }

    anti_windup_setter!(
        "Switches the conditioning of the integral under saturation on (the default) or off."
    );

    /// The paper's controller: [`IsmcGains::PAPER`], sat with Δ = 0.05, p/q = 5/7, on `model`.
    #[must_use]
    pub fn paper(model: Plant) -> Self {
        Self::new(IsmcGains::PAPER, Switching::PAPER, OddPower::PAPER, model)
    }

    /// The control law.
    #[must_use]
    pub fn law(&self) -> &FirstOrderIsmc {
        &self.law
    }
}

impl Controller for IsmcRrcf {
    fn reset(&mut self, ts: f64) {
        self.integral = 0.0;
        self.ts = ts;
        if let Some(layer) = &mut self.adaptive {
            layer.reset();
        }
    }

    #[inline]
    fn control(&mut self, obs: &Observation) -> Result<Action, Divergence> {
        let adapted;
        let law = match &self.adaptive {
            None => &self.law,
            Some(layer) => {
                adapted = self.law.with_switching(layer.switching());
                &adapted
            }
        };
        let e1 = obs.output - obs.reference;
        let s = law.surface(e1, self.integral);
        let lie_f_h = obs.state * self.neg_inv_kappa;
        // The law's `control` divides by c·L_g h; with L_g h constant, one multiplication by the
        // cached reciprocal gives the same u to an ulp (the hot loop of a tuning).
        let u = if self.scale.is_finite() {
            law.numerator(lie_f_h, e1, s) * self.scale
        } else {
            law.control(lie_f_h, self.lie_g_h, e1, s)
                .map_err(Divergence::Controller)?
        };
        let integrate = !self.anti_windup
            || InputLimits::new(obs.lower_limit, obs.upper_limit).map_or(true, |limits| {
                limits.allows_integration(u, e1, self.lie_g_h)
            });
        if integrate {
            self.integral += e1 * self.ts;
            if let Some(layer) = &mut self.adaptive {
                layer
                    .advance(self.law.gains().switching_gain, self.ts)
                    .map_err(Divergence::Controller)?;
            }
        }
        Ok(Action {
            u,
            surface: Some(s),
        })
    }
}

/// ISMC-RRCF on blocks of lanes: [`IsmcRrcf::control`]'s steps lane by lane, in its order
/// (the surface δ·I + c·e₁, the numerator of Eq. 23 summed left to right as
/// [`FirstOrderIsmc::numerator`], times the cached −1/(c·L_g h)). Lanes need a finite
/// −1/(c·L_g h) and options and power shared by all; a fixed boundary layer's switching
/// function shared by all, or an adaptive boundary layer on every lane (each its own Δ_k,
/// stepped with the constants of [`AdaptiveBoundaryLayer::step_constants`]).
impl VectorLaw for IsmcRrcf {
    type Lanes<const B: usize> = IsmcRrcfLanes<B>;

    fn lanes<const B: usize>(controllers: &[Self]) -> Option<IsmcRrcfLanes<B>> {
        let first = controllers.first()?;
        let adaptive = first.adaptive.is_some();
        let shared = |c: &Self| {
            c.adaptive.is_some() == adaptive
                && c.scale.is_finite()
                && c.ts == first.ts
                && c.anti_windup == first.anti_windup
                && (adaptive || c.law.switching() == first.law.switching())
                && c.law.power() == first.law.power()
        };
        if !controllers.iter().all(shared) {
            return None;
        }
        let of = |f: fn(&Self) -> f64| blocks::<B>(controllers.iter().map(f));
        let adaptive = if adaptive {
            Some(AdaptiveLanes::of(controllers)?)
        } else {
            None
        };
        let [k, xi, mu, c, delta] = [
            of(|c| c.law.gains().reaching_gain),
            of(|c| c.law.gains().switching_gain),
            of(|c| c.law.gains().terminal_gain),
            of(|c| c.law.gains().surface_gain),
            of(|c| c.law.gains().integral_gain),
        ];
        let [neg_inv_kappa, lie_g_h, scale, integral] = [
            of(|c| c.neg_inv_kappa),
            of(|c| c.lie_g_h),
            of(|c| c.scale),
            of(|c| c.integral),
        ];
        Some(IsmcRrcfLanes {
            blocks: (0..k.len())
                .map(|b| IsmcRrcfBlock {
                    k: k[b],
                    xi: xi[b],
                    mu: mu[b],
                    c: c[b],
                    delta: delta[b],
                    neg_inv_kappa: neg_inv_kappa[b],
                    lie_g_h: lie_g_h[b],
                    scale: scale[b],
                    integral: integral[b],
                })
                .collect(),
            adaptive,
            switching: first.law.switching(),
            power: first.law.power(),
            ts: first.ts,
            anti_windup: first.anti_windup,
        })
    }
}

/// The lanes of [`IsmcRrcf`]s.
pub(crate) struct IsmcRrcfLanes<const B: usize> {
    blocks: Vec<IsmcRrcfBlock<B>>,
    /// The lanes' adaptive boundary layers (then `switching` is unused).
    adaptive: Option<AdaptiveLanes<B>>,
    switching: Switching,
    power: OddPower,
    ts: f64,
    anti_windup: bool,
}

/// One block of [`IsmcRrcfLanes`]: each lane's gains, cached constants and integral.
#[derive(Clone, Copy)]
struct IsmcRrcfBlock<const B: usize> {
    k: [f64; B],
    xi: [f64; B],
    mu: [f64; B],
    c: [f64; B],
    delta: [f64; B],
    neg_inv_kappa: [f64; B],
    lie_g_h: [f64; B],
    scale: [f64; B],
    integral: [f64; B],
}

impl<const B: usize> LaneBlock<B> for IsmcRrcfBlock<B> {
    fn rows_mut(&mut self) -> impl IntoIterator<Item = &mut [f64; B]> {
        [
            &mut self.k,
            &mut self.xi,
            &mut self.mu,
            &mut self.c,
            &mut self.delta,
            &mut self.neg_inv_kappa,
            &mut self.lie_g_h,
            &mut self.scale,
            &mut self.integral,
        ]
    }
}

impl<const B: usize> LaneState<B> for IsmcRrcfLanes<B> {
    #[inline(always)]
    fn control(&mut self, b: usize, obs: &BlockObservation<B>) -> [f64; B] {
        let block = &mut self.blocks[b];
        let (k, xi, mu, c, delta) = (block.k, block.xi, block.mu, block.c, block.delta);
        let integral = block.integral;
        // Plain loops, not `core::array::from_fn`: the compiler left some of those calls
        // out of line, compiled for the baseline instruction set, on the loop's critical path.
        let mut e1 = [0.0; B];
        let mut s = [0.0; B];
        for i in 0..B {
            e1[i] = obs.output[i] - obs.reference;
            s[i] = delta[i] * integral[i] + c[i] * e1[i];
        }
        let sw = match &self.adaptive {
            None => self.switching.apply_lanes(s),
            Some(layers) => layers.saturation(b, &s),
        };
        let power = self.power.apply_lanes(s);
        let (neg_inv_kappa, scale) = (block.neg_inv_kappa, block.scale);
        let mut u = [0.0; B];
        for i in 0..B {
            let head = c[i] * (obs.state[i] * neg_inv_kappa[i]);
            u[i] = (head + delta[i] * e1[i] + k[i] * s[i] + xi[i] * sw[i] + mu[i] * power[i])
                * scale[i];
        }
        let allowed = if self.anti_windup {
            let lie_g_h = block.lie_g_h;
            let mut push = [0.0; B];
            for i in 0..B {
                push[i] = if lie_g_h[i] < 0.0 { e1[i] } else { -e1[i] };
            }
            crate::simulate::integration_allowed(obs, &u, &push)
        } else {
            [true; B]
        };
        let ts = self.ts;
        // A select on every lane (a conditional store per lane was split into odd pieces that
        // the next period's load could not take from the store buffer).
        let mut next = [0.0; B];
        for i in 0..B {
            let advanced = integral[i] + e1[i] * ts;
            next[i] = if allowed[i] { advanced } else { integral[i] };
        }
        block.integral = next;
        if let Some(layers) = &mut self.adaptive {
            layers.advance(b, &allowed);
        }
        u
    }

    fn copy_lane(&mut self, from: usize, to: usize) {
        if let Some(layers) = &mut self.adaptive {
            layers.copy_lane(from, to);
        }
        copy_block_lane(&mut self.blocks, from, to);
    }
}

/// The adaptive boundary layers of [`IsmcRrcfLanes`]: each lane's Δ_k, its bounds, and the
/// target ξ/λ and decay e^{−λ·Ts} of its steps (fixed for a run: the drive is ξ and the period
/// Ts).
pub(crate) struct AdaptiveLanes<const B: usize> {
    blocks: Vec<AdaptiveBlock<B>>,
}

/// One block of [`AdaptiveLanes`].
#[derive(Clone, Copy)]
struct AdaptiveBlock<const B: usize> {
    width: [f64; B],
    min: [f64; B],
    max: [f64; B],
    target: [f64; B],
    decay: [f64; B],
}

impl<const B: usize> LaneBlock<B> for AdaptiveBlock<B> {
    fn rows_mut(&mut self) -> impl IntoIterator<Item = &mut [f64; B]> {
        [
            &mut self.width,
            &mut self.min,
            &mut self.max,
            &mut self.target,
            &mut self.decay,
        ]
    }
}

impl<const B: usize> AdaptiveLanes<B> {
    /// The layers of `controllers`, all adaptive; `None` if one of them could not step (its
    /// drive or period invalid: the scalar law would end its run with an error).
    fn of(controllers: &[IsmcRrcf]) -> Option<Self> {
        let layers: Vec<(AdaptiveBoundaryLayer, [f64; 2])> = controllers
            .iter()
            .map(|c| {
                let layer = c.adaptive?;
                let constants = layer
                    .step_constants(c.law.gains().switching_gain, c.ts)
                    .ok()?;
                Some((layer, constants))
            })
            .collect::<Option<_>>()?;
        let of =
            |f: fn(&(AdaptiveBoundaryLayer, [f64; 2])) -> f64| blocks::<B>(layers.iter().map(f));
        let [width, min, max, target, decay] = [
            of(|(layer, _)| layer.width()),
            of(|(layer, _)| layer.min()),
            of(|(layer, _)| layer.max()),
            of(|(_, [target, _])| *target),
            of(|(_, [_, decay])| *decay),
        ];
        Some(Self {
            blocks: (0..width.len())
                .map(|b| AdaptiveBlock {
                    width: width[b],
                    min: min[b],
                    max: max[b],
                    target: target[b],
                    decay: decay[b],
                })
                .collect(),
        })
    }

    /// sat(s/Δ_k) on every lane of block `b`, as [`Switching::apply`].
    #[inline(always)]
    fn saturation(&self, b: usize, s: &[f64; B]) -> [f64; B] {
        let width = self.blocks[b].width;
        let mut sw = [0.0; B];
        for i in 0..B {
            sw[i] = (s[i] / width[i]).clamp(-1.0, 1.0);
        }
        sw
    }

    /// Steps Δ of the lanes of block `b` that integrate, as
    /// [`AdaptiveBoundaryLayer::advance`].
    #[inline(always)]
    fn advance(&mut self, b: usize, allowed: &[bool; B]) {
        let block = &mut self.blocks[b];
        let (width, min, max) = (block.width, block.min, block.max);
        let (target, decay) = (block.target, block.decay);
        let mut next = [0.0; B];
        for i in 0..B {
            let stepped = target[i] + (width[i] - target[i]) * decay[i];
            // `stepped.clamp(min, max)`, min ≤ max by the layer's validation.
            let confined = if stepped < min[i] {
                min[i]
            } else if stepped > max[i] {
                max[i]
            } else {
                stepped
            };
            next[i] = if allowed[i] { confined } else { width[i] };
        }
        block.width = next;
    }

    fn copy_lane(&mut self, from: usize, to: usize) {
        copy_block_lane(&mut self.blocks, from, to);
    }
}

impl IsmcRrcf {
    /// SPEC §5's box of k, ξ, μ, c, δ ([`Registered::BOUNDS`]), which the adaptive variant
    /// extends.
    pub(super) const SPEC_BOUNDS: [GainBound; 5] = [
        GainBound::new("reaching_gain", 1.0, 60.0),
        GainBound::new("switching_gain", 1.0, 100.0),
        GainBound::new("terminal_gain", 0.01, 1.0),
        GainBound::new("surface_gain", 0.1, 20.0),
        GainBound::new("integral_gain", 0.001, 0.01),
    ];
}

impl Registered for IsmcRrcf {
    /// SPEC §5, the paper's box: reaching gain k ∈ [1, 60], switching gain ξ ∈ [1, 100],
    /// terminal gain μ ∈ [0.01, 1], surface gain c ∈ [0.1, 20], integral gain
    /// δ ∈ [0.001, 0.01] (Eqs. 22–23).
    const BOUNDS: &'static [GainBound] = &IsmcRrcf::SPEC_BOUNDS;
    const OPTIONS: &'static [&'static str] = &["switching", "boundary_layer", "anti_windup"];
}

impl Drives<Parameters> for IsmcRrcf {
    fn build(
        config: &ControllerConfig,
        gains: &[f64],
        model: Plant,
    ) -> Result<Self, ScenarioError> {
        let width = config
            .boundary_layer
            .unwrap_or(ControllerConfig::BOUNDARY_LAYER);
        let switching = match config.switching.unwrap_or(SwitchingKind::Sat) {
            SwitchingKind::Sat => Switching::saturation(width)?,
            SwitchingKind::Smooth => Switching::tanh(width)?,
            SwitchingKind::Sign => {
                if config.boundary_layer.is_some() {
                    return Err(ScenarioError::NotApplicable {
                        option: "boundary_layer",
                        controller: crate::ControllerKind::IsmcRrcf.name(),
                    });
                }
                Switching::sign()
            }
        };
        Ok(Self::new(
            IsmcGains::from_slice(gains)?,
            switching,
            OddPower::PAPER,
            model,
        )
        .with_anti_windup(config.anti_windup.unwrap_or(true)))
    }
}
