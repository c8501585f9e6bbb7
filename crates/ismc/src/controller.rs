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
    ///
    /// # Errors
    /// [`IsmcError::NonFiniteBoundInput`] if t₀ or s₀ is not finite.
    pub fn time_bound(&self, t0: f64, s0: f64) -> Result<f64, IsmcError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FirstOrderIsmc, IsmcGains};
    use approx::assert_relative_eq;

    /// ẋ = −x/κ + (a/κ)·u, y = x: the IPMC's Lie derivatives (SPEC §2) on a linear state.
    struct FirstOrder {
        kappa: f64,
        a: f64,
    }

    impl AffinePlant<1> for FirstOrder {
        type State = f64;
        fn output_derivatives(&self, x: &f64) -> [f64; 1] {
            [*x]
        }
        fn lie_f_n_h(&self, x: &f64) -> f64 {
            -x / self.kappa
        }
        fn lie_g_lie_f_n_minus_1_h(&self, _: &f64) -> f64 {
            self.a / self.kappa
        }
    }

    /// ẍ = −2ẋ − sin x + (1 + x²)·u, y = x.
    struct SecondOrder;

    impl AffinePlant<2> for SecondOrder {
        type State = [f64; 2];
        fn output_derivatives(&self, x: &[f64; 2]) -> [f64; 2] {
            *x
        }
        fn lie_f_n_h(&self, x: &[f64; 2]) -> f64 {
            -2.0 * x[1] - x[0].sin()
        }
        fn lie_g_lie_f_n_minus_1_h(&self, x: &[f64; 2]) -> f64 {
            1.0 + x[0] * x[0]
        }
    }

    fn law(k: f64, xi: f64, mu: f64) -> ReachingLaw {
        ReachingLaw::new(
            k,
            xi,
            mu,
            Switching::saturation(0.05).unwrap(),
            OddPower::PAPER,
        )
        .unwrap()
    }

    #[test]
    fn reaching_law_validates_each_gain() {
        let sw = Switching::Sign;
        let p = OddPower::PAPER;
        for (gains, name) in [
            ([-1.0, 1.0, 1.0], "reaching_gain"),
            ([1.0, f64::NAN, 1.0], "switching_gain"),
            ([1.0, 1.0, f64::NEG_INFINITY], "terminal_gain"),
        ] {
            match ReachingLaw::new(gains[0], gains[1], gains[2], sw, p) {
                Err(IsmcError::InvalidGain { name: n, .. }) => assert_eq!(n, name),
                other => panic!("expected InvalidGain for {name}, got {other:?}"),
            }
        }
        let r = law(2.0, 3.0, 0.5);
        assert_eq!(
            (r.reaching_gain(), r.switching_gain(), r.terminal_gain()),
            (2.0, 3.0, 0.5)
        );
        assert_eq!(
            (r.switching(), r.power()),
            (
                Switching::Saturation {
                    boundary_layer: 0.05
                },
                p
            )
        );
        assert_relative_eq!(
            r.apply(0.01),
            2.0 * 0.01 + 3.0 * 0.2 + 0.5 * 0.01f64.powf(5.0 / 7.0)
        );
        assert_eq!(
            r.time_bound(0.5, 0.3).unwrap(),
            crate::reaching_time_bound(0.5, 0.3, 2.0, 0.5, p).unwrap()
        );
    }

    #[test]
    fn relative_degree_one_reduces_to_eq_23_with_unit_surface_gain() {
        let plant = FirstOrder {
            kappa: 9.03,
            a: 40.0,
        };
        let (k, xi, mu, delta) = (42.02, 90.68, 0.89, 0.0013);
        let general = Ismc::new(
            SlidingSurface::<1>::new(&[], delta).unwrap(),
            law(k, xi, mu),
        );
        let first = FirstOrderIsmc::new(
            IsmcGains::new(k, xi, mu, 1.0, delta).unwrap(),
            Switching::saturation(0.05).unwrap(),
            OddPower::PAPER,
        );
        for (x, r, i) in [(0.0, 0.2, 0.0), (0.3, 0.2, -0.7), (0.19, 0.2, 1.5)] {
            let out = general
                .control(&plant, &x, &Reference::constant(r), i)
                .unwrap();
            let e1 = x - r;
            let s = first.surface(e1, i);
            assert_relative_eq!(out.s, s, max_relative = 1e-15);
            let u = first.control(-x / 9.03, 40.0 / 9.03, e1, s).unwrap();
            assert_relative_eq!(out.u, u, max_relative = 1e-12);
        }
    }

    /// Eq. (22) divided by c is an Eq. (2) surface s' = s/c = e₁ + (δ/c)·I, and Eq. (23) is
    /// Eq. (7) on it with k' = k, ξ' = ξ/c, Δ' = Δ/c and μ' = μ·c^{p/q−1} (docs/ISMC.md).
    #[test]
    fn eq_23_is_eq_7_on_the_rescaled_surface() {
        let plant = FirstOrder {
            kappa: 9.033_307_101,
            a: 40.017_054_12,
        };
        let g = IsmcGains::PAPER;
        let c = g.surface_gain;
        let first = FirstOrderIsmc::new(g, Switching::saturation(0.05).unwrap(), OddPower::PAPER);
        let reaching = ReachingLaw::new(
            g.reaching_gain,
            g.switching_gain / c,
            g.terminal_gain * c.powf(5.0 / 7.0 - 1.0),
            Switching::saturation(0.05 / c).unwrap(),
            OddPower::PAPER,
        )
        .unwrap();
        let general = Ismc::new(
            SlidingSurface::<1>::new(&[], g.integral_gain / c).unwrap(),
            reaching,
        );
        for (x, r, i) in [
            (0.0, 0.2, 0.0),
            (0.5, 0.2, -0.4),
            (0.19, 0.2, 2.0),
            (3.0, 0.6, 10.0),
        ] {
            let out = general
                .control(&plant, &x, &Reference::constant(r), i)
                .unwrap();
            let s = first.surface(x - r, i);
            assert_relative_eq!(out.s * c, s, max_relative = 1e-14);
            let u = first
                .control(-x / plant.kappa, plant.a / plant.kappa, x - r, s)
                .unwrap();
            assert_relative_eq!(out.u, u, max_relative = 1e-12);
        }
    }

    #[test]
    fn second_order_law_is_eq_7_by_hand() {
        let (c1, delta) = (5.0, 6.0);
        let ismc = Ismc::new(
            SlidingSurface::<2>::new(&[c1], delta).unwrap(),
            law(3.0, 1.0, 2.0),
        );
        let x = [0.4, -0.3];
        let r = Reference::new([0.1, 0.2], -0.5);
        let integral = 0.05;
        let out = ismc.control(&SecondOrder, &x, &r, integral).unwrap();
        let (e1, e2) = (0.4 - 0.1, -0.3 - 0.2);
        let s = c1 * e1 + e2 + delta * integral;
        assert_relative_eq!(out.s, s, max_relative = 1e-15);
        assert_relative_eq!(
            ismc.sliding_variable(&SecondOrder, &x, &r, integral),
            s,
            max_relative = 1e-15
        );
        let lf2 = -2.0 * -0.3 - 0.4f64.sin();
        let sat = (s / 0.05).clamp(-1.0, 1.0);
        let expected =
            -(lf2 + c1 * e2 - -0.5 + delta * e1 + 3.0 * s + sat + 2.0 * OddPower::PAPER.apply(s))
                / (1.0 + 0.16);
        assert_relative_eq!(out.u, expected, max_relative = 1e-14);
        // Closing the loop: s' = c₁ė₁ + ė₂ + δe₁ equals the reaching law's −(k·s + ξ·sat + μ·s^{p/q}).
        let y_ddot = lf2 + (1.0 + 0.16) * out.u;
        let s_dot = c1 * e2 + (y_ddot - -0.5) + delta * e1;
        assert_relative_eq!(s_dot, -ismc.reaching_law().apply(s), max_relative = 1e-12);
    }

    #[test]
    fn step_uses_the_integral_before_its_update() {
        let plant = FirstOrder { kappa: 1.0, a: 1.0 };
        let mut ismc = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        let r = Reference::constant(0.2);
        let first = ismc.step(&plant, &0.0, &r, 0.01).unwrap();
        assert_relative_eq!(first.s, -0.2); // I₀ = 0
        assert_relative_eq!(ismc.integral(), -0.2 * 0.01);
        let second = ismc.step(&plant, &0.1, &r, 0.01).unwrap();
        assert_relative_eq!(second.s, -0.1 + 0.5 * -0.002);
        assert_relative_eq!(ismc.integral(), -0.002 - 0.001);
        assert_eq!(second, ismc.control(&plant, &0.1, &r, -0.002).unwrap());
        ismc.reset();
        assert_eq!(ismc.integral(), 0.0);
        assert_eq!(ismc.surface().integral_gain(), 0.5);
    }

    #[test]
    fn step_rejects_bad_time_steps_and_keeps_its_state() {
        let plant = FirstOrder { kappa: 1.0, a: 1.0 };
        let mut ismc = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        let r = Reference::constant(0.2);
        for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            match ismc.step(&plant, &0.0, &r, dt) {
                Err(IsmcError::InvalidTimeStep(v)) => assert!(v.is_nan() || v == dt),
                other => panic!("expected InvalidTimeStep, got {other:?}"),
            }
        }
        assert_eq!(ismc.integral(), 0.0);
        assert_eq!(
            IsmcError::InvalidTimeStep(-0.001).to_string(),
            "time step must be positive and finite, got -0.001; pass the control period in \
             seconds (SPEC §4 uses 0.001)"
        );
    }

    #[test]
    fn singular_input_gain_is_an_error() {
        let plant = FirstOrder { kappa: 1.0, a: 0.0 };
        let mut ismc = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        assert_eq!(
            ismc.step(&plant, &0.0, &Reference::constant(0.2), 1e-3),
            Err(IsmcError::SingularInputGain(0.0))
        );
        assert_eq!(ismc.integral(), 0.0);
    }

    #[test]
    fn constant_reference_has_zero_derivatives() {
        assert_eq!(
            Reference::<3>::constant(0.4),
            Reference::new([0.4, 0.0, 0.0], 0.0)
        );
    }
}
