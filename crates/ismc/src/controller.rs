//! The general finite-time integral sliding mode law of Eq. (7) and its stateful controller.

use crate::gains::check_gain;
use crate::{AffinePlant, IsmcError, OddPower, Reference, SlidingSurface, Switching};

/// The reaching law of Eqs. (7)–(8): ṡ = −k·s − ξ·sw(s) − μ·s^{p/q} on the nominal plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachingLaw {
    reaching_gain: f64,
    switching_gain: f64,
    terminal_gain: f64,
    switching: Switching,
    power: OddPower,
}

impl ReachingLaw {
    /// A validated reaching law from k, ξ, μ, the switching function sw and the power p/q.
    ///
    /// The paper asks ξ, μ > 0 (Eq. 7): ξ > |d_u| gives robustness and μ > 0 finite-time
    /// convergence (Eq. 9). Zero is accepted here so that the terms can be studied one by one.
    ///
    /// # Errors
    /// [`IsmcError::InvalidGain`] if k, ξ or μ is negative or not finite.
    pub fn new(
        reaching_gain: f64,
        switching_gain: f64,
        terminal_gain: f64,
        switching: Switching,
        power: OddPower,
    ) -> Result<Self, IsmcError> {
        check_gain("reaching_gain", reaching_gain)?;
        check_gain("switching_gain", switching_gain)?;
        check_gain("terminal_gain", terminal_gain)?;
        Ok(Self {
            reaching_gain,
            switching_gain,
            terminal_gain,
            switching,
            power,
        })
    }

    /// k, the linear reaching gain.
    #[must_use]
    pub fn reaching_gain(&self) -> f64 {
        self.reaching_gain
    }

    /// ξ, the switching gain.
    #[must_use]
    pub fn switching_gain(&self) -> f64 {
        self.switching_gain
    }

    /// μ, the terminal gain.
    #[must_use]
    pub fn terminal_gain(&self) -> f64 {
        self.terminal_gain
    }

    /// The switching function sw(·).
    #[must_use]
    pub fn switching(&self) -> Switching {
        self.switching
    }

    /// The terminal power p/q.
    #[must_use]
    pub fn power(&self) -> OddPower {
        self.power
    }

    /// k·s + ξ·sw(s) + μ·s^{p/q}.
    #[inline]
    #[must_use]
    pub fn apply(&self, s: f64) -> f64 {
        self.reaching_gain * s
            + self.switching_gain * self.switching.apply(s)
            + self.terminal_gain * self.power.apply(s)
    }

    /// The finite reaching-time bound of Eq. (9) for this law from |s(t₀)| = `s0`; see
    /// [`reaching_time_bound`](crate::reaching_time_bound).
    #[must_use]
    pub fn time_bound(&self, t0: f64, s0: f64) -> f64 {
        crate::switching::time_bound(t0, s0, self.reaching_gain, self.terminal_gain, self.power)
    }
}

/// What one evaluation of the control law returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// The control input u of Eq. (7).
    pub u: f64,
    /// The sliding variable s of Eq. (2) it was computed from.
    pub s: f64,
}

/// A finite-time integral sliding mode controller (Eqs. 2, 7) for an [`AffinePlant`] of relative
/// degree `N`, with the error integral I = ∫e₁ as internal state.
///
/// [`Ismc::step`] advances I by the rectangle rule I_{k+1} = I_k + e₁·dt after computing u from
/// I_k, as SPEC §4 does. [`Ismc::control`] is the same law without state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ismc<const N: usize> {
    surface: SlidingSurface<N>,
    reaching: ReachingLaw,
    integral: f64,
}

impl<const N: usize> Ismc<N> {
    /// A controller with its integral at 0.
    #[must_use]
    pub fn new(surface: SlidingSurface<N>, reaching: ReachingLaw) -> Self {
        Self {
            surface,
            reaching,
            integral: 0.0,
        }
    }

    /// The sliding surface (Eq. 2).
    #[must_use]
    pub fn surface(&self) -> &SlidingSurface<N> {
        &self.surface
    }

    /// The reaching law.
    #[must_use]
    pub fn reaching_law(&self) -> &ReachingLaw {
        &self.reaching
    }

    /// The current error integral I = ∫e₁.
    #[must_use]
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Sets the integral back to 0.
    pub fn reset(&mut self) {
        self.integral = 0.0;
    }

    /// The sliding variable s of Eq. (2) at state x and reference r, with integral I.
    #[inline]
    pub fn sliding_variable<P: AffinePlant<N>>(
        &self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        integral: f64,
    ) -> f64 {
        self.surface
            .evaluate(&errors(plant, x, reference), integral)
    }

    /// The control law of Eq. (7) at state x, reference r and integral I:
    ///
    /// u = −(L_f^n h + Σ_{j=1}^{n−1} c_j ė_j − y_d^{(n)} + δ·e₁ + k·s + ξ·sw(s) + μ·s^{p/q})
    ///     / L_g L_f^{n−1} h.
    ///
    /// # Errors
    /// [`IsmcError::SingularInputGain`] if L_g L_f^{n−1} h(x) is zero or not finite.
    #[inline]
    pub fn control<P: AffinePlant<N>>(
        &self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        integral: f64,
    ) -> Result<ControlOutput, IsmcError> {
        self.law(plant, x, reference, integral).map(|(out, _)| out)
    }

    /// One control period of length `dt`: u from the current integral I_k (Eq. 7), then
    /// I_{k+1} = I_k + e₁·dt. On error the integral is left unchanged.
    ///
    /// # Errors
    /// [`IsmcError::InvalidTimeStep`] if `dt` is not positive and finite; otherwise as
    /// [`Ismc::control`].
    #[inline]
    pub fn step<P: AffinePlant<N>>(
        &mut self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        dt: f64,
    ) -> Result<ControlOutput, IsmcError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(IsmcError::InvalidTimeStep(dt));
        }
        let (out, e1) = self.law(plant, x, reference, self.integral)?;
        self.integral += e1 * dt;
        Ok(out)
    }

    /// Eq. (7); also returns e₁ for the integral update.
    #[inline]
    fn law<P: AffinePlant<N>>(
        &self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        integral: f64,
    ) -> Result<(ControlOutput, f64), IsmcError> {
        let input_gain = plant.lie_g_lie_f_n_minus_1_h(x);
        if !(input_gain.is_finite() && input_gain != 0.0) {
            return Err(IsmcError::SingularInputGain(input_gain));
        }
        let e = errors(plant, x, reference);
        let s = self.surface.evaluate(&e, integral);
        let e1 = e.first().copied().unwrap_or(0.0);
        let numerator = plant.lie_f_n_h(x) + self.surface.derivative_terms(&e)
            - reference.top_derivative
            + self.surface.integral_gain() * e1
            + self.reaching.apply(s);
        Ok((
            ControlOutput {
                u: -numerator / input_gain,
                s,
            },
            e1,
        ))
    }
}

/// [e₁, …, e_n] with e_i = y^{(i−1)} − y_d^{(i−1)}.
#[inline]
fn errors<const N: usize, P: AffinePlant<N>>(
    plant: &P,
    x: &P::State,
    reference: &Reference<N>,
) -> [f64; N] {
    let mut e = plant.output_derivatives(x);
    for (ei, rd) in e.iter_mut().zip(&reference.derivatives) {
        *ei -= rd;
    }
    e
}
