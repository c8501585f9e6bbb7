//! The state-feedback ISMC of Eq. (7) for any plant with an `ismc::AffinePlant` view, of any
//! relative degree n, with anti-windup on by default; registered for the pendulum (n = 2) and
//! a [`crate::Design`] for a user's plant ([`StateIsmc::design`]).

use ismc::{
    AffinePlant, InputLimits, Ismc, OddPower, ReachingGains, ReachingLaw, Reference,
    SlidingSurface, Switching,
};

use super::{Action, Controller, Drives, Observation, Registered, wrong_count};
use crate::{
    ControllerConfig, ControllerKind, Divergence, GainBound, Pendulum, PendulumParameters,
    ScenarioError,
};

const NAME: &str = ControllerKind::Ismc.name();

/// Where the law's reference and its derivatives r, ṙ, …, r⁽ⁿ⁾ come from at t_k.
pub trait FeedForward<const N: usize> {
    /// The reference at t_k, given the loop's sampled r(t_k).
    fn reference(&self, t: f64, sampled: f64) -> Reference<N>;
}

/// The reference held constant between samples: r(t_k) with every derivative 0 (exact for
/// the steps of a step reference between its jumps; a law on a smooth reference should be
/// given the reference itself, a [`crate::Trajectory`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Held;

/// A trajectory gives the law its own derivatives, from the one definition the loop samples.
impl<S: crate::Trajectory, const N: usize> FeedForward<N> for S {
    #[inline]
    fn reference(&self, t: f64, _sampled: f64) -> Reference<N> {
        crate::Trajectory::reference(self, t)
    }
}

impl<const N: usize> FeedForward<N> for Held {
    #[inline]
    fn reference(&self, _t: f64, sampled: f64) -> Reference<N> {
        Reference::constant(sampled)
    }
}

/// The finite-time integral sliding mode law of Eq. (7) (`ismc::Ismc<N>`) on the controller's
/// nominal model `P` (any `ismc::AffinePlant<N>`): full-state feedback from the measured state
/// (the sensor's state noise applies), with L_fⁿ h and L_g L_fⁿ⁻¹ h of the *model*.
///
/// e = (y − r, ẏ − ṙ, …), s = c₁·e₁ + … + c_{n−1}·e_{n−1} + eₙ + δ·∫e₁, u from Eq. (7) with
/// the reference and its derivatives from `T` ([`Held`] by default: ṙ = … = 0), then
/// I_{k+1} = I_k + e₁·Ts. The gains, in order: reaching gain k, switching gain ξ, terminal
/// gain μ, surface gains c₁ … c_{n−1}, integral gain δ; the terminal power is p/q = 5/7.
///
/// **Anti-windup** (on by default): the integral is not advanced in a period whose command
/// lies outside the actuator's limits when the update would push it further out
/// ([`Ismc::step_with_anti_windup`]); with an ideal actuator the law is exactly Eq. (7).
///
/// The registered `ismc` controller of the pendulum is `StateIsmc` with its defaults
/// (`P` = [`Pendulum`], n = 2, [`Held`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateIsmc<P = Pendulum, T = Held, const N: usize = 2> {
    law: Ismc<N>,
    model: P,
    feed_forward: T,
    ts: f64,
    anti_windup: bool,
}

impl<P, const N: usize> StateIsmc<P, Held, N> {
    /// The controller from its law and the nominal model whose Lie derivatives it uses, with
    /// the reference held between samples.
    #[must_use]
    pub fn new(law: Ismc<N>, model: P) -> Self {
        Self::with_feed_forward(law, model, Held)
    }
}

impl<P, T, const N: usize> StateIsmc<P, T, N> {
    /// The controller with the reference and its derivatives from `feed_forward`.
    #[must_use]
    pub fn with_feed_forward(law: Ismc<N>, model: P, feed_forward: T) -> Self {
        Self {
            law,
            model,
            feed_forward,
            ts: 0.0,
            anti_windup: true,
        }
    }

    /// The law for a user's plant, to tune in a [`crate::Setup`]: the nominal `model`, the
    /// reference's derivatives from `feed_forward` ([`Held`], or the loop's own
    /// [`crate::Trajectory`]), sat(s/Δ) with Δ = 0.05, p/q = 5/7, anti-windup on, over
    /// [`IsmcDesign::BOX`].
    #[must_use]
    pub fn design(model: P, feed_forward: T) -> IsmcDesign<P, T, N> {
        IsmcDesign {
            model,
            feed_forward,
            switching: Switching::PAPER,
            anti_windup: true,
            bounds: IsmcDesign::<P, T, N>::default_box(),
        }
    }

    anti_windup_setter!(
        "Switches the conditioning of the integral under saturation on (the default) or off."
    );

    /// The control law with its current integral.
    #[must_use]
    pub fn law(&self) -> &Ismc<N> {
        &self.law
    }
}

impl<P, T, const N: usize> Controller<P::State> for StateIsmc<P, T, N>
where
    P: AffinePlant<N>,
    T: FeedForward<N>,
{
    fn reset(&mut self, ts: f64) {
        self.law.reset();
        self.ts = ts;
    }

    #[inline]
    fn control(&mut self, obs: &Observation<P::State>) -> Result<Action, Divergence> {
        let reference = self.feed_forward.reference(obs.t, obs.reference);
        let limits = if self.anti_windup {
            InputLimits::new(obs.lower_limit, obs.upper_limit).unwrap_or(InputLimits::UNBOUNDED)
        } else {
            InputLimits::UNBOUNDED
        };
        let out = self
            .law
            .step_with_anti_windup(&self.model, &obs.state, &reference, self.ts, limits)
            .map_err(Divergence::Controller)?;
        Ok(Action {
            u: out.u,
            surface: Some(out.s),
        })
    }
}

/// The state-feedback ISMC of [`StateIsmc`] as a [`crate::Design`] for a user's plant:
/// the gains k, ξ, μ, c₁ … c_{n−1}, δ over [`IsmcDesign::BOX`] (or a box of the user's,
/// [`crate::Setup::with_bounds`]).
#[derive(Debug, Clone, PartialEq)]
pub struct IsmcDesign<P, T, const N: usize> {
    model: P,
    feed_forward: T,
    switching: Switching,
    anti_windup: bool,
    bounds: Vec<GainBound>,
}

/// The names of the surface gains c₁ … c₇ (a relative degree up to 8).
const SURFACE_GAINS: [&str; 7] = [
    "surface_gain_1",
    "surface_gain_2",
    "surface_gain_3",
    "surface_gain_4",
    "surface_gain_5",
    "surface_gain_6",
    "surface_gain_7",
];

impl<P, T, const N: usize> IsmcDesign<P, T, N> {
    /// The default box: reaching gain k ∈ [1, 50] 1/s, switching gain ξ ∈ [0.1, 20] (in the
    /// input's units: above the size of the matched disturbance the law must reject), terminal
    /// gain μ ∈ [0.01, 5], each surface gain c_i ∈ [1, 30] and integral gain δ ∈ [0.1, 100]:
    /// closed-loop rates well below the Nyquist rate of Ts = 1 ms. The pendulum's box
    /// ([`Registered::BOUNDS`] of [`StateIsmc`]) for n = 2; for n ≥ 3 not every point gives
    /// Hurwitz sliding dynamics, and the swarm ranks those that diverge last.
    pub const BOX: [(f64, f64); 5] = [
        (1.0, 50.0),
        (0.1, 20.0),
        (0.01, 5.0),
        (1.0, 30.0),
        (0.1, 100.0),
    ];

    fn default_box() -> Vec<GainBound> {
        let [k, xi, mu, c, delta] = Self::BOX;
        let mut bounds = vec![
            GainBound::new("reaching_gain", k.0, k.1),
            GainBound::new("switching_gain", xi.0, xi.1),
            GainBound::new("terminal_gain", mu.0, mu.1),
        ];
        if N == 2 {
            bounds.push(GainBound::new("surface_gain", c.0, c.1));
        } else {
            for name in SURFACE_GAINS.iter().take(N.saturating_sub(1)) {
                bounds.push(GainBound::new(name, c.0, c.1));
            }
        }
        bounds.push(GainBound::new("integral_gain", delta.0, delta.1));
        bounds
    }

    /// The design with another switching function (sat with another Δ, or sign).
    #[must_use]
    pub fn with_switching(mut self, switching: Switching) -> Self {
        self.switching = switching;
        self
    }

    /// The design with anti-windup on (the default) or off.
    #[must_use]
    pub fn with_anti_windup(mut self, on: bool) -> Self {
        self.anti_windup = on;
        self
    }

    /// The controller with gains k, ξ, μ, c₁ … c_{n−1}, δ.
    ///
    /// # Errors
    /// [`ScenarioError::WrongGainCount`] unless there are n + 3 gains (or n is 0 or above 8);
    /// otherwise the law's own validation (`ismc::IsmcError`).
    pub fn controller(&self, gains: &[f64]) -> Result<StateIsmc<P, T, N>, ScenarioError>
    where
        P: Clone,
        T: Clone,
    {
        let expected = N + 3;
        let split = gains
            .split_first_chunk::<3>()
            .and_then(|(&[k, xi, mu], rest)| Some((k, xi, mu, rest.split_last()?)));
        let Some((k, xi, mu, (&delta, coefficients))) =
            split.filter(|_| gains.len() == expected && N > 0 && N <= SURFACE_GAINS.len() + 1)
        else {
            return Err(wrong_count(
                NAME,
                expected,
                "k, ξ, μ, c₁ … c_{n−1}, δ",
                gains.len(),
            ));
        };
        let surface = SlidingSurface::<N>::new(coefficients, delta)?;
        let reaching = ReachingLaw::new(
            ReachingGains::new(k, xi, mu)?,
            self.switching,
            OddPower::PAPER,
        );
        Ok(StateIsmc::with_feed_forward(
            Ismc::new(surface, reaching),
            self.model.clone(),
            self.feed_forward.clone(),
        )
        .with_anti_windup(self.anti_windup))
    }
}

impl<P, T, const N: usize> crate::Design<P::State> for IsmcDesign<P, T, N>
where
    P: AffinePlant<N> + Clone + Send + Sync,
    T: FeedForward<N> + Clone + Send + Sync,
{
    type Controller = StateIsmc<P, T, N>;

    fn gains(&self) -> &[GainBound] {
        &self.bounds
    }

    fn build(&self, gains: &[f64]) -> Result<StateIsmc<P, T, N>, ScenarioError> {
        self.controller(gains)
    }
}

impl Registered for StateIsmc {
    /// This project's box for the pendulum (g/l = 9.81 1/s², m·l² = 1): reaching gain
    /// k ∈ [1, 50] 1/s, switching gain ξ ∈ [0.1, 20], terminal gain μ ∈ [0.01, 5], surface
    /// gain c₁ ∈ [1, 30] 1/s (the sliding dynamics ë + c₁ė + δe = 0 are Hurwitz for every
    /// c₁, δ > 0), integral gain δ ∈ [0.1, 100] 1/s². The box keeps the closed loop's poles
    /// well below the Nyquist rate of Ts = 1 ms (c₁, k ≤ 50 1/s against 3141 rad/s) and the
    /// switching gain above the size of the disturbance of `scenarios/pendulum.toml`.
    const BOUNDS: &'static [GainBound] = &[
        GainBound::new("reaching_gain", 1.0, 50.0),
        GainBound::new("switching_gain", 0.1, 20.0),
        GainBound::new("terminal_gain", 0.01, 5.0),
        GainBound::new("surface_gain", 1.0, 30.0),
        GainBound::new("integral_gain", 0.1, 100.0),
    ];
    const OPTIONS: &'static [&'static str] = &["switching", "boundary_layer", "anti_windup"];
}

impl Drives<PendulumParameters> for StateIsmc {
    fn build(
        config: &ControllerConfig,
        gains: &[f64],
        model: Pendulum,
    ) -> Result<Self, ScenarioError> {
        let &[k, xi, mu, c1, delta] = gains else {
            return Err(wrong_count(NAME, 5, "k, ξ, μ, c₁, δ", gains.len()));
        };
        for (i, &g) in gains.iter().enumerate() {
            let bound = Self::BOUNDS.get(i).map_or("gain", |b| b.name);
            super::check_gain(NAME, bound, g)?;
        }
        let switching = config.switching(NAME)?;
        let surface = SlidingSurface::<2>::new(&[c1], delta)?;
        let reaching = ReachingLaw::new(ReachingGains::new(k, xi, mu)?, switching, OddPower::PAPER);
        Ok(Self::new(Ismc::new(surface, reaching), model)
            .with_anti_windup(config.anti_windup.unwrap_or(true)))
    }
}
