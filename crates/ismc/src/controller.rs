//! The general finite-time integral sliding mode law of Eq. (7) and its stateful controller.

use crate::{
    AffinePlant, InputLimits, IsmcError, IsmcGains, OddPower, ReachingGains, Reference,
    SlidingSurface, Switching,
};

/// The reaching law of Eqs. (7)–(8): ṡ = −k·s − ξ·sw(s) − μ·s^{p/q} on the nominal plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachingLaw {
    gains: ReachingGains,
    switching: Switching,
    power: OddPower,
}

impl ReachingLaw {
    /// The reaching law from its validated gains k, ξ, μ, the switching function sw and the
    /// power p/q (every part is valid by construction).
    #[must_use]
    pub const fn new(gains: ReachingGains, switching: Switching, power: OddPower) -> Self {
        Self {
            gains,
            switching,
            power,
        }
    }

    /// The gains k, ξ, μ.
    #[must_use]
    pub fn gains(&self) -> ReachingGains {
        self.gains
    }

    /// k, the linear reaching gain.
    #[must_use]
    pub fn reaching_gain(&self) -> f64 {
        self.gains.reaching_gain()
    }

    /// ξ, the switching gain.
    #[must_use]
    pub fn switching_gain(&self) -> f64 {
        self.gains.switching_gain()
    }

    /// μ, the terminal gain.
    #[must_use]
    pub fn terminal_gain(&self) -> f64 {
        self.gains.terminal_gain()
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

    /// k·s + ξ·sw(s) + μ·s^{p/q}, summed in that order. It is non-decreasing in s.
    #[inline]
    #[must_use]
    pub fn apply(&self, s: f64) -> f64 {
        let g = &self.gains;
        g.reaching_gain() * s
            + g.switching_gain() * self.switching.apply(s)
            + g.terminal_gain() * self.power.apply(s)
    }

    /// `head` + k·s + ξ·sw(s) + μ·s^{p/q}, summed left to right.
    #[inline]
    fn add_to(&self, head: f64, s: f64) -> f64 {
        let g = &self.gains;
        head + g.reaching_gain() * s
            + g.switching_gain() * self.switching.apply(s)
            + g.terminal_gain() * self.power.apply(s)
    }

    /// The finite reaching-time bound of Eq. (9) for this law from |s(t₀)| = `s0`; see
    /// [`reaching_time_bound`](crate::reaching_time_bound).
    ///
    /// # Errors
    /// [`IsmcError::NonFiniteBoundInput`] if t₀ or s₀ is not finite.
    pub fn time_bound(&self, t0: f64, s0: f64) -> Result<f64, IsmcError> {
        crate::switching::time_bound(
            t0,
            s0,
            self.reaching_gain(),
            self.terminal_gain(),
            self.power,
        )
    }
}

/// What one evaluation of the control law returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// The control input u of Eq. (7) (unsaturated: the actuator clamps it).
    pub u: f64,
    /// The sliding variable s of Eq. (2) it was computed from.
    pub s: f64,
}

/// A finite-time integral sliding mode controller (Eqs. 2, 7) for an [`AffinePlant`] of relative
/// degree `N`, with the error integral I = ∫e₁ as internal state.
///
/// [`Ismc::step`] advances I by the rectangle rule I_{k+1} = I_k + e₁·dt after computing u from
/// I_k, as SPEC §4 does; [`Ismc::step_with_anti_windup`] does the same but freezes I while the
/// actuator saturates and integrating would drive u further out. [`Ismc::control`] is the law
/// without state. For n = 1 with c_n = c this is Eq. (23), which
/// [`FirstOrderIsmc`](crate::FirstOrderIsmc) wraps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ismc<const N: usize> {
    surface: SlidingSurface<N>,
    reaching: ReachingLaw,
    /// I = ∫e₁, always finite: every write (`new`, `reset`, `set_integral`,
    /// `start_on_surface`, the steps' update) checks it. The law checks it again.
    integral: f64,
}

impl Ismc<1> {
    /// The first-order controller of Eqs. (22)–(23) from the five tuned gains: surface
    /// s = c·e₁ + δ∫e₁ and reaching gains k, ξ, μ, with its integral at 0.
    ///
    /// # Errors
    /// As [`IsmcGains::new`] (the gains are checked again, as a struct literal bypasses it).
    pub fn from_gains(
        gains: IsmcGains,
        switching: Switching,
        power: OddPower,
    ) -> Result<Self, IsmcError> {
        let g = gains.validated()?;
        let surface = SlidingSurface::with_surface_gain(&[], g.surface_gain, g.integral_gain)?;
        let reaching = ReachingGains::new(g.reaching_gain, g.switching_gain, g.terminal_gain)?;
        Ok(Self::new(
            surface,
            ReachingLaw::new(reaching, switching, power),
        ))
    }
}

impl<const N: usize> Ismc<N> {
    /// A controller with its integral at 0.
    #[must_use]
    pub const fn new(surface: SlidingSurface<N>, reaching: ReachingLaw) -> Self {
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

    /// Sets the error integral I = ∫e₁ (e.g. to resume a run, or for bumpless transfer).
    ///
    /// # Errors
    /// [`IsmcError::InvalidIntegral`] if `integral` is not finite (the integral is unchanged).
    pub fn set_integral(&mut self, integral: f64) -> Result<(), IsmcError> {
        if !integral.is_finite() {
            return Err(IsmcError::InvalidIntegral(integral));
        }
        self.integral = integral;
        Ok(())
    }

    /// Sets the integral to I = −(Σ c_i e_i)/δ, so that s = 0 at state x and reference r: the run
    /// then starts on the sliding surface, without a reaching phase (the idea of integral sliding
    /// modes). Returns the integral.
    ///
    /// # Errors
    /// [`IsmcError::NoIntegralGain`] if δ = 0; [`IsmcError::NonFiniteInput`] if the state or the
    /// reference has a non-finite value; [`IsmcError::InvalidIntegral`] if I is not finite (δ
    /// too small for the error). On error the integral is unchanged.
    pub fn start_on_surface<P: AffinePlant<N>>(
        &mut self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
    ) -> Result<f64, IsmcError> {
        let e = checked_errors(plant, x, reference)?;
        let integral = self.integral_on_surface(&e)?;
        self.integral = integral;
        Ok(integral)
    }

    /// −(Σ c_i e_i)/δ, checked.
    pub(crate) fn integral_on_surface(&self, errors: &[f64; N]) -> Result<f64, IsmcError> {
        let delta = self.surface.integral_gain();
        if delta == 0.0 {
            return Err(IsmcError::NoIntegralGain);
        }
        let integral = -self.surface.proportional_part(errors) / delta;
        if integral.is_finite() {
            Ok(integral)
        } else {
            Err(IsmcError::InvalidIntegral(integral))
        }
    }

    /// The sliding variable s of Eq. (2) at state x and reference r, with integral I.
    /// Non-finite values propagate into s.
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

    /// The control law of Eq. (7), generalized to a top surface coefficient c_n (the c of
    /// Eq. 22), at state x, reference r and integral I:
    ///
    /// u = −(c_n L_f^n h + Σ_{j=1}^{n−1} c_j ė_j − c_n y_d^{(n)} + δ·e₁ + k·s + ξ·sw(s)
    ///     + μ·s^{p/q}) / (c_n · L_g L_f^{n−1} h),
    ///
    /// with the numerator summed in that order. On the nominal plant it gives
    /// ṡ = −k·s − ξ·sw(s) − μ·s^{p/q} (Eq. 8). For n = 1 it is Eq. (23) (plus −c·ẏ_d).
    ///
    /// The returned u is always finite: what the law cannot compute is an error, checked in
    /// this order, with a comparison or two on the way when nothing is wrong.
    ///
    /// # Errors
    /// - [`IsmcError::NonFiniteInput`] if an output derivative or a reference value is NaN or
    ///   ±∞;
    /// - [`IsmcError::NonFiniteIntegral`] if `integral` is NaN or ±∞;
    /// - [`IsmcError::SingularInputGain`] if L_g L_f^{n−1} h(x) is zero or not finite (or c_n
    ///   times it overflows);
    /// - [`IsmcError::InputGainTooSmall`] if the divisor c_n·L_g L_f^{n−1} h(x) is non-zero
    ///   but below the threshold: |c_n·L_g L_f^{n−1} h| must be at least
    ///   [`f64::MIN_POSITIVE`] (a normal `f64`), and large enough that u is finite (see the
    ///   variant for why);
    /// - [`IsmcError::NonFiniteInput`] if L_f^n h(x) is NaN or ±∞;
    /// - [`IsmcError::NumeratorOverflow`] if the numerator overflows although every input is
    ///   finite.
    #[inline]
    pub fn control<P: AffinePlant<N>>(
        &self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        integral: f64,
    ) -> Result<ControlOutput, IsmcError> {
        self.law(plant, x, reference, integral).map(|l| l.output)
    }

    /// One control period of length `dt`: u from the current integral I_k (Eq. 7), then
    /// I_{k+1} = I_k + e₁·dt. On error the integral is left unchanged, so it stays finite.
    ///
    /// # Errors
    /// [`IsmcError::InvalidTimeStep`] if `dt` is not positive and finite; otherwise as
    /// [`Ismc::control`] with the controller's integral; then
    /// [`IsmcError::NonFiniteIntegral`] if I_k + e₁·dt overflows (u is not returned).
    #[inline]
    pub fn step<P: AffinePlant<N>>(
        &mut self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        dt: f64,
    ) -> Result<ControlOutput, IsmcError> {
        check_time_step(dt)?;
        let law = self.law(plant, x, reference, self.integral)?;
        self.integral = advanced(self.integral, law.e1, dt)?;
        Ok(law.output)
    }

    /// One control period with anti-windup by conditional integration (Åström & Hägglund,
    /// *Advanced PID Control*, ISA 2006, on integrator windup): u from the current integral I_k
    /// exactly as [`Ismc::step`], then I_{k+1} = I_k + e₁·dt unless u lies outside `limits` and
    /// the update would push u further outside (see [`InputLimits::allows_integration`]); then
    /// I_{k+1} = I_k.
    ///
    /// Returns the unsaturated u: the actuator (or the caller) clamps it to `limits`. With
    /// [`InputLimits::UNBOUNDED`] this is [`Ismc::step`]. On error the integral is unchanged.
    ///
    /// # Errors
    /// As [`Ismc::step`] (the overflow of the update only when it is applied).
    #[inline]
    pub fn step_with_anti_windup<P: AffinePlant<N>>(
        &mut self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        dt: f64,
        limits: InputLimits,
    ) -> Result<ControlOutput, IsmcError> {
        check_time_step(dt)?;
        let law = self.law(plant, x, reference, self.integral)?;
        if limits.allows_integration(law.output.u, law.e1, law.denominator) {
            self.integral = advanced(self.integral, law.e1, dt)?;
        }
        Ok(law.output)
    }

    /// `head` + δ·e₁ + k·s + ξ·sw(s) + μ·s^{p/q}, summed left to right: the numerator of
    /// Eq. (7) after its equivalent-control part `head`.
    #[inline]
    pub(crate) fn numerator_from(&self, head: f64, e1: f64, s: f64) -> f64 {
        self.reaching
            .add_to(head + self.surface.integral_gain() * e1, s)
    }

    /// Eq. (7), with e₁ and the denominator for the integral update.
    #[inline]
    fn law<P: AffinePlant<N>>(
        &self,
        plant: &P,
        x: &P::State,
        reference: &Reference<N>,
        integral: f64,
    ) -> Result<Law, IsmcError> {
        let e = checked_errors(plant, x, reference)?;
        if !integral.is_finite() {
            return Err(IsmcError::NonFiniteIntegral { value: integral });
        }
        let input_gain = plant.lie_g_lie_f_n_minus_1_h(x);
        let denominator = self.surface.surface_gain() * input_gain;
        if !is_normal_and_finite(denominator) {
            return Err(refuse_divisor(input_gain, denominator));
        }
        let drift = plant.lie_f_n_h(x);
        if !drift.is_finite() {
            return Err(IsmcError::NonFiniteInput {
                quantity: "drift L_f^n h",
                order: N,
                value: drift,
            });
        }
        let s = self.surface.evaluate(&e, integral);
        let e1 = e.first().copied().unwrap_or(0.0);
        let head = self
            .surface
            .equivalent_part(drift, &e, reference.top_derivative);
        let numerator = self.numerator_from(head, e1, s);
        let u = -numerator / denominator;
        if !u.is_finite() {
            return Err(refuse_quotient(numerator, denominator, s));
        }
        Ok(Law {
            output: ControlOutput { u, s },
            e1,
            denominator,
        })
    }
}

/// Whether the divisor of the control law is accepted: a normal, finite `f64`
/// (f64::MIN_POSITIVE ≤ |d| ≤ f64::MAX; see [`IsmcError::InputGainTooSmall`]). False for NaN.
#[inline]
pub(crate) fn is_normal_and_finite(divisor: f64) -> bool {
    (f64::MIN_POSITIVE..=f64::MAX).contains(&divisor.abs())
}

/// The error for a divisor c_n·L_g L_f^{n−1} h that [`is_normal_and_finite`] refuses:
/// [`IsmcError::SingularInputGain`] if the input gain is zero or not finite (or c_n times it
/// overflows), [`IsmcError::InputGainTooSmall`] if the divisor is non-zero but subnormal (or
/// c_n times a normal gain underflows).
#[cold]
pub(crate) fn refuse_divisor(input_gain: f64, divisor: f64) -> IsmcError {
    if input_gain != 0.0 && input_gain.is_finite() && divisor.is_finite() {
        IsmcError::InputGainTooSmall {
            gain: divisor,
            threshold: f64::MIN_POSITIVE,
        }
    } else {
        IsmcError::SingularInputGain(input_gain)
    }
}

/// The error for a u = −numerator/divisor that is not finite although every input of the law
/// is finite and the divisor is accepted: the numerator overflowed
/// ([`IsmcError::NumeratorOverflow`]), or the divisor is too small for it
/// ([`IsmcError::InputGainTooSmall`] with the threshold |numerator|/f64::MAX).
#[cold]
pub(crate) fn refuse_quotient(numerator: f64, divisor: f64, s: f64) -> IsmcError {
    if numerator.is_finite() {
        IsmcError::InputGainTooSmall {
            gain: divisor,
            threshold: f64::MIN_POSITIVE.max(numerator.abs() / f64::MAX),
        }
    } else {
        IsmcError::NumeratorOverflow {
            numerator,
            sliding_variable: s,
        }
    }
}

/// One evaluation of Eq. (7) with what the integral update needs.
struct Law {
    output: ControlOutput,
    e1: f64,
    denominator: f64,
}

/// I + e₁·dt, the rectangle rule of SPEC §4, or [`IsmcError::NonFiniteIntegral`] if it
/// overflows (finite I, e₁ and dt can give ±∞), so the controller's integral stays finite.
#[inline]
fn advanced(integral: f64, e1: f64, dt: f64) -> Result<f64, IsmcError> {
    let next = integral + e1 * dt;
    if next.is_finite() {
        Ok(next)
    } else {
        Err(IsmcError::NonFiniteIntegral { value: next })
    }
}

fn check_time_step(dt: f64) -> Result<(), IsmcError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(IsmcError::InvalidTimeStep(dt))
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

/// [`errors`], after checking that the output derivatives and every reference value (including
/// y_d^{(n)}) are finite.
#[inline]
fn checked_errors<const N: usize, P: AffinePlant<N>>(
    plant: &P,
    x: &P::State,
    reference: &Reference<N>,
) -> Result<[f64; N], IsmcError> {
    let mut e = plant.output_derivatives(x);
    for (order, &value) in e.iter().enumerate() {
        if !value.is_finite() {
            return Err(IsmcError::NonFiniteInput {
                quantity: "output derivative y^(i)",
                order,
                value,
            });
        }
    }
    let reference_values = reference
        .derivatives
        .iter()
        .chain(core::iter::once(&reference.top_derivative));
    for (order, &value) in reference_values.enumerate() {
        if !value.is_finite() {
            return Err(IsmcError::NonFiniteInput {
                quantity: "reference derivative y_d^(i)",
                order,
                value,
            });
        }
    }
    for (ei, rd) in e.iter_mut().zip(&reference.derivatives) {
        *ei -= rd;
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FirstOrderIsmc;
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
            ReachingGains::new(k, xi, mu).unwrap(),
            Switching::saturation(0.05).unwrap(),
            OddPower::PAPER,
        )
    }

    #[test]
    fn reaching_law_validates_each_gain() {
        let p = OddPower::PAPER;
        for (gains, name) in [
            ([-1.0, 1.0, 1.0], "reaching_gain"),
            ([1.0, f64::NAN, 1.0], "switching_gain"),
            ([1.0, 1.0, f64::NEG_INFINITY], "terminal_gain"),
        ] {
            match ReachingGains::new(gains[0], gains[1], gains[2]) {
                Err(IsmcError::InvalidGain { name: n, .. }) => assert_eq!(n, name),
                other => panic!("expected InvalidGain for {name}, got {other:?}"),
            }
        }
        let r = law(2.0, 3.0, 0.5);
        assert_eq!(
            (r.reaching_gain(), r.switching_gain(), r.terminal_gain()),
            (2.0, 3.0, 0.5)
        );
        assert_eq!((r.switching(), r.power()), (Switching::PAPER, p));
        assert_eq!(r.gains(), ReachingGains::new(2.0, 3.0, 0.5).unwrap());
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
            ReachingGains::new(
                g.reaching_gain,
                g.switching_gain / c,
                g.terminal_gain * c.powf(5.0 / 7.0 - 1.0),
            )
            .unwrap(),
            Switching::saturation(0.05 / c).unwrap(),
            OddPower::PAPER,
        );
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
             seconds (the time between two calls of the controller)"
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

    /// Eq. (23) as `FirstOrderIsmc` computed it before it became a wrapper of `Ismc<1>`.
    fn old_eq_23(g: &IsmcGains, sw: Switching, lf: f64, lg: f64, e1: f64, s: f64) -> f64 {
        let numerator = g.surface_gain * lf
            + g.integral_gain * e1
            + g.reaching_gain * s
            + g.switching_gain * sw.apply(s)
            + g.terminal_gain * OddPower::PAPER.apply(s);
        -numerator / (g.surface_gain * lg)
    }

    /// The one implementation gives Eq. (23) as SPEC §3 writes it, through `FirstOrderIsmc` and
    /// through `Ismc<1>` with c_n = c, bit for bit (the test bound is 1e-15 relative).
    #[test]
    fn eq_23_is_the_n_1_case_of_eq_7_bit_for_bit() {
        let (kappa, a) = (9.033_307_101, 40.017_054_12);
        let plant = FirstOrder { kappa, a };
        let gains = [
            IsmcGains::PAPER,
            IsmcGains::new(1.0, 1.0, 0.01, 0.1, 0.001).unwrap(),
            IsmcGains::new(60.0, 100.0, 1.0, 20.0, 0.01).unwrap(),
            IsmcGains::new(17.3, 3.1, 0.27, 4.9, 0.0071).unwrap(),
        ];
        for g in gains {
            for sw in [
                Switching::PAPER,
                Switching::Sign,
                Switching::tanh(0.02).unwrap(),
            ] {
                let first = FirstOrderIsmc::new(g, sw, OddPower::PAPER);
                let general = Ismc::from_gains(g, sw, OddPower::PAPER).unwrap();
                assert_eq!(first.to_ismc().unwrap(), general);
                for (x, r, i) in [
                    (0.0, 0.2, 0.0),
                    (0.3, 0.2, -0.7),
                    (0.19, 0.2, 1.5),
                    (3.0, 0.6, 10.0),
                    (0.2, 0.2, 0.0),
                ] {
                    let e1 = x - r;
                    let s = first.surface(e1, i);
                    assert_eq!(
                        s.to_bits(),
                        (g.surface_gain * e1 + g.integral_gain * i).to_bits()
                    );
                    let old = old_eq_23(&g, sw, -x / kappa, a / kappa, e1, s);
                    let new = first.control(-x / kappa, a / kappa, e1, s).unwrap();
                    assert_relative_eq!(new, old, max_relative = 1e-15);
                    assert_eq!(new.to_bits(), old.to_bits(), "{g:?} {sw:?} x = {x}");
                    // The fast path: numerator times the cached −1/denominator.
                    let scale = -1.0 / first.denominator(a / kappa).unwrap();
                    assert_relative_eq!(
                        first.numerator(-x / kappa, e1, s) * scale,
                        old,
                        max_relative = 1e-15
                    );
                    let out = general
                        .control(&plant, &x, &Reference::constant(r), i)
                        .unwrap();
                    assert_eq!(out.s.to_bits(), s.to_bits());
                    assert_eq!(out.u.to_bits(), old.to_bits());
                }
            }
        }
    }

    /// Eq. (7) with c_n ≠ 1 on a nonlinear relative-degree-2 plant: ṡ equals the reaching law.
    #[test]
    fn second_order_law_with_a_top_coefficient_reaches_like_eq_8() {
        let (c1, c2, delta) = (5.0, 0.5, 3.0);
        let ismc = Ismc::new(
            SlidingSurface::<2>::with_surface_gain(&[c1], c2, delta).unwrap(),
            law(3.0, 1.0, 2.0),
        );
        let x = [0.4, -0.3];
        let r = Reference::new([0.1, 0.2], -0.5);
        let out = ismc.control(&SecondOrder, &x, &r, 0.05).unwrap();
        let (e1, e2) = (0.4 - 0.1, -0.3 - 0.2);
        assert_relative_eq!(
            out.s,
            c1 * e1 + c2 * e2 + delta * 0.05,
            max_relative = 1e-15
        );
        let lf2 = -2.0 * -0.3 - 0.4f64.sin();
        let y_ddot = lf2 + (1.0 + 0.16) * out.u;
        let s_dot = c1 * e2 + c2 * (y_ddot - -0.5) + delta * e1;
        assert_relative_eq!(
            s_dot,
            -ismc.reaching_law().apply(out.s),
            max_relative = 1e-12
        );
    }

    #[test]
    fn the_integral_can_be_set_and_placed_on_the_surface() {
        let plant = FirstOrder { kappa: 1.0, a: 1.0 };
        let mut ismc = Ismc::new(
            SlidingSurface::<1>::with_surface_gain(&[], 0.34, 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        ismc.set_integral(2.5).unwrap();
        assert_eq!(ismc.integral(), 2.5);
        assert_eq!(
            IsmcError::InvalidIntegral(f64::INFINITY).to_string(),
            "the error integral must be finite, got inf; pass a finite value (placing s at 0 \
             gives ±∞ when δ is too small for the error at hand)"
        );
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(matches!(
                ismc.set_integral(bad),
                Err(IsmcError::InvalidIntegral(v)) if v.is_nan() || v == bad
            ));
            assert_eq!(ismc.integral(), 2.5);
        }
        let r = Reference::constant(0.2);
        let i = ismc.start_on_surface(&plant, &0.0, &r).unwrap();
        assert_relative_eq!(i, 0.34 * 0.2 / 0.5, max_relative = 1e-15);
        assert_eq!(ismc.integral(), i);
        assert!(ismc.sliding_variable(&plant, &0.0, &r, i).abs() < 1e-16);
        // The same through the first-order wrapper.
        let g = IsmcGains::new(1.0, 0.0, 0.0, 0.34, 0.5).unwrap();
        let first = FirstOrderIsmc::new(g, Switching::Sign, OddPower::PAPER);
        assert_eq!(first.integral_on_surface(-0.2), Ok(i));
        // Second order: s = c₁e₁ + e₂ + δI = 0.
        let mut second = Ismc::new(
            SlidingSurface::<2>::new(&[5.0], 6.0).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        let i2 = second
            .start_on_surface(&SecondOrder, &[1.0, 0.5], &Reference::constant(0.0))
            .unwrap();
        assert_relative_eq!(i2, -(5.0 + 0.5) / 6.0, max_relative = 1e-15);
        // δ = 0: the integral is not in s.
        let mut no_delta = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.0).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        assert_eq!(
            no_delta.start_on_surface(&plant, &0.0, &r),
            Err(IsmcError::NoIntegralGain)
        );
        assert_eq!(no_delta.integral(), 0.0);
        assert_eq!(
            IsmcError::NoIntegralGain.to_string(),
            "the integral gain δ is 0, so no error integral puts s on the surface s = 0: use \
             δ > 0, or start from the integral 0"
        );
        // δ so small that −e/δ overflows.
        let mut tiny = Ismc::new(
            SlidingSurface::<1>::new(&[], 1e-320).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        assert!(matches!(
            tiny.start_on_surface(&plant, &1e10, &r),
            Err(IsmcError::InvalidIntegral(v)) if v.is_infinite()
        ));
        assert_eq!(tiny.integral(), 0.0);
    }

    /// Item 4 of the issue: a NaN or infinite state or reference is a typed error, and the
    /// integral is left untouched, in `control`, `step` and `step_with_anti_windup`.
    #[test]
    fn a_non_finite_state_or_reference_is_refused_and_the_integral_kept() {
        let mut ismc = Ismc::new(
            SlidingSurface::<2>::new(&[5.0], 6.0).unwrap(),
            law(3.0, 1.0, 2.0),
        );
        let r = Reference::new([0.1, 0.2], -0.5);
        ismc.step(&SecondOrder, &[0.4, -0.3], &r, 1e-3).unwrap();
        let before = ismc.integral();
        assert!(before != 0.0);
        let limits = InputLimits::symmetric(2.0).unwrap();
        for (x, reference, quantity, order) in [
            ([f64::NAN, 0.0], r, "output derivative y^(i)", 0),
            ([0.0, f64::INFINITY], r, "output derivative y^(i)", 1),
            (
                [0.4, -0.3],
                Reference::new([f64::NAN, 0.0], 0.0),
                "reference derivative y_d^(i)",
                0,
            ),
            (
                [0.4, -0.3],
                Reference::new([0.0, 0.0], f64::NEG_INFINITY),
                "reference derivative y_d^(i)",
                2,
            ),
        ] {
            let expected = |e: &IsmcError| {
                matches!(e, IsmcError::NonFiniteInput { quantity: q, order: o, value }
                    if *q == quantity && *o == order && !value.is_finite())
            };
            let e = ismc.step(&SecondOrder, &x, &reference, 1e-3).unwrap_err();
            assert!(expected(&e), "{e:?}");
            let e = ismc
                .step_with_anti_windup(&SecondOrder, &x, &reference, 1e-3, limits)
                .unwrap_err();
            assert!(expected(&e), "{e:?}");
            let e = ismc
                .control(&SecondOrder, &x, &reference, before)
                .unwrap_err();
            assert!(expected(&e), "{e:?}");
            assert_eq!(ismc.integral().to_bits(), before.to_bits());
        }
        // A drift L_f^n h that is not finite at a finite state.
        struct BadDrift;
        impl AffinePlant<1> for BadDrift {
            type State = f64;
            fn output_derivatives(&self, x: &f64) -> [f64; 1] {
                [*x]
            }
            fn lie_f_n_h(&self, _: &f64) -> f64 {
                f64::NAN
            }
            fn lie_g_lie_f_n_minus_1_h(&self, _: &f64) -> f64 {
                1.0
            }
        }
        let mut first = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        assert!(matches!(
            first.step(&BadDrift, &0.0, &Reference::constant(0.2), 1e-3),
            Err(IsmcError::NonFiniteInput { quantity: "drift L_f^n h", order: 1, value }) if value.is_nan()
        ));
        assert_eq!(first.integral(), 0.0);
        assert_eq!(
            IsmcError::NonFiniteInput {
                quantity: "output derivative y^(i)",
                order: 0,
                value: f64::NAN
            }
            .to_string(),
            "output derivative y^(i) of order 0 is NaN, not finite: the control law (Eq. 7) \
             cannot be evaluated; the plant state has diverged, or the plant's `AffinePlant` \
             methods or the reference returned a non-finite value: end the run, or fix the state \
             or the reference"
        );
    }

    #[test]
    fn conditioned_step_computes_u_like_step_and_freezes_only_when_saturated() {
        let plant = FirstOrder { kappa: 1.0, a: 1.0 };
        let surface = SlidingSurface::<1>::new(&[], 0.5).unwrap();
        let mut plain = Ismc::new(surface, law(1.0, 0.0, 0.0));
        let mut conditioned = plain;
        let r = Reference::constant(0.2);
        let limits = InputLimits::new(-1.0, 0.25).unwrap();
        // x = 0: e₁ = −0.2, u = 0 + 0.1 + 0.2 = 0.3 > 0.25 and integrating would raise u.
        let a = plain.step(&plant, &0.0, &r, 0.01).unwrap();
        let b = conditioned
            .step_with_anti_windup(&plant, &0.0, &r, 0.01, limits)
            .unwrap();
        assert_eq!(a, b);
        assert!(b.u > limits.upper());
        assert_relative_eq!(plain.integral(), -0.002);
        assert_eq!(conditioned.integral(), 0.0);
        // Inside the limits it integrates as `step`.
        let b = conditioned
            .step_with_anti_windup(&plant, &0.15, &r, 0.01, limits)
            .unwrap();
        assert!(limits.contains(b.u));
        assert_relative_eq!(conditioned.integral(), -0.05 * 0.01);
        // Unbounded limits are `step`.
        let mut again = Ismc::new(surface, law(1.0, 0.0, 0.0));
        again
            .step_with_anti_windup(&plant, &0.0, &r, 0.01, InputLimits::UNBOUNDED)
            .unwrap();
        assert_eq!(again.integral(), plain.integral());
        // A bad dt is refused first.
        assert_eq!(
            again.step_with_anti_windup(&plant, &0.0, &r, 0.0, limits),
            Err(IsmcError::InvalidTimeStep(0.0))
        );
    }

    /// A plant ẋ = g·u, y = x, of a chosen input gain g.
    struct Gain(f64);

    impl AffinePlant<1> for Gain {
        type State = f64;
        fn output_derivatives(&self, x: &f64) -> [f64; 1] {
            [*x]
        }
        fn lie_f_n_h(&self, _: &f64) -> f64 {
            0.0
        }
        fn lie_g_lie_f_n_minus_1_h(&self, _: &f64) -> f64 {
            self.0
        }
    }

    #[test]
    fn a_non_finite_integral_is_refused() {
        let plant = FirstOrder { kappa: 1.0, a: 1.0 };
        let mut ismc = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        let r = Reference::constant(0.2);
        // The integral given to `control`, with δ > 0 and with δ = 0 (where it is not in u).
        let no_delta = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.0).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for law in [&ismc, &no_delta] {
                match law.control(&plant, &0.0, &r, bad) {
                    Err(IsmcError::NonFiniteIntegral { value }) => {
                        assert_eq!(value.to_bits(), bad.to_bits());
                    }
                    other => panic!("expected NonFiniteIntegral, got {other:?}"),
                }
            }
        }
        // The controller's own integral: an update I + e₁·dt that overflows is refused, in
        // both steps, and the integral is kept (so the next step still works).
        let limits = InputLimits::UNBOUNDED;
        let huge = 1e300;
        assert_eq!(
            ismc.step(&plant, &huge, &r, 1e10),
            Err(IsmcError::NonFiniteIntegral {
                value: f64::INFINITY
            })
        );
        assert_eq!(
            ismc.step_with_anti_windup(&plant, &huge, &r, 1e10, limits),
            Err(IsmcError::NonFiniteIntegral {
                value: f64::INFINITY
            })
        );
        assert_eq!(ismc.integral(), 0.0);
        let out = ismc.step(&plant, &0.0, &r, 1e-3).unwrap();
        assert!(out.u.is_finite());
        assert_eq!(
            IsmcError::NonFiniteIntegral { value: f64::NAN }.to_string(),
            "the error integral I = NaN is not finite, so the sliding variable s = ... + δ·I \
             (Eq. 2) cannot be evaluated: pass a finite integral; if a step's update I + e1·dt \
             overflowed (e1 or dt too large), the controller kept its previous integral: end \
             the run, or reset it, or set a finite integral"
        );
    }

    #[test]
    fn an_input_gain_below_the_threshold_is_refused() {
        let mut ismc = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        let r = Reference::constant(0.2);
        let below = f64::from_bits(f64::MIN_POSITIVE.to_bits() - 1);
        // Subnormal gains: u would be ±∞ (1e-310) or lose precision (just below the threshold).
        for g in [1e-310, -1e-310, below, f64::from_bits(1)] {
            assert_eq!(
                ismc.step(&Gain(g), &0.0, &r, 1e-3),
                Err(IsmcError::InputGainTooSmall {
                    gain: g,
                    threshold: f64::MIN_POSITIVE
                })
            );
            assert_eq!(ismc.integral(), 0.0);
        }
        // The threshold itself is accepted, with either sign, and u is finite: the numerator
        // is δ·e₁ + k·s = 0.5·(−0.2) − 0.2 = −0.3.
        for g in [f64::MIN_POSITIVE, -f64::MIN_POSITIVE] {
            let out = ismc.control(&Gain(g), &0.0, &r, 0.0).unwrap();
            assert_eq!(out.u, -(0.5 * -0.2 + -0.2) / g);
            assert!(out.u.is_finite());
        }
        // A normal gain too small for the numerator at hand: u = −30.5/3e-308 overflows, and
        // the threshold is |numerator|/f64::MAX (e₁ = 20, I = 1, s = 20.5).
        let far = Reference::constant(-20.0);
        let numerator = 0.5 * 20.0 + (20.0 + 0.5 * 1.0);
        match ismc.control(&Gain(3e-308), &0.0, &far, 1.0) {
            Err(IsmcError::InputGainTooSmall { gain, threshold }) => {
                assert_eq!(gain, 3e-308);
                assert_eq!(threshold, numerator / f64::MAX);
                assert!(threshold > gain);
            }
            other => panic!("expected InputGainTooSmall, got {other:?}"),
        }
        // c_n times the gain is what is checked: c_n = 0.5 halves 3e-308 below the threshold.
        let scaled = Ismc::new(
            SlidingSurface::<1>::with_surface_gain(&[], 0.5, 0.5).unwrap(),
            law(1.0, 0.0, 0.0),
        );
        assert_eq!(
            scaled.control(&Gain(3e-308), &0.0, &r, 0.0),
            Err(IsmcError::InputGainTooSmall {
                gain: 0.5 * 3e-308,
                threshold: f64::MIN_POSITIVE
            })
        );
        // Zero and non-finite gains stay `SingularInputGain`.
        assert_eq!(
            ismc.control(&Gain(0.0), &0.0, &r, 0.0),
            Err(IsmcError::SingularInputGain(0.0))
        );
        assert_eq!(
            IsmcError::InputGainTooSmall {
                gain: 1e-310,
                threshold: f64::MIN_POSITIVE
            }
            .to_string(),
            "input gain c_n·L_g L_f^(n-1) h = 1e-310 is too small to solve the control law \
             for u: its magnitude must be at least 2.2250738585072014e-308 (a normal float, \
             >= f64::MIN_POSITIVE, and large enough that u = -numerator/gain is finite); the \
             plant is close to losing its relative degree at this state: end the run, or scale \
             the plant's input so that its gain is larger"
        );
    }

    #[test]
    fn a_numerator_that_overflows_from_finite_inputs_is_refused() {
        let plant = FirstOrder { kappa: 1.0, a: 1.0 };
        let ismc = Ismc::new(
            SlidingSurface::<1>::new(&[], 0.5).unwrap(),
            law(1e300, 0.0, 0.0),
        );
        // k·s = 1e300·1e10 overflows.
        assert_eq!(
            ismc.control(&plant, &1e10, &Reference::constant(0.0), 0.0),
            Err(IsmcError::NumeratorOverflow {
                numerator: f64::INFINITY,
                sliding_variable: 1e10
            })
        );
        assert_eq!(
            IsmcError::NumeratorOverflow {
                numerator: f64::INFINITY,
                sliding_variable: 1e10
            }
            .to_string(),
            "the numerator of the control law overflows to inf (sliding variable \
             s = 10000000000) although every input is finite: the gains times the errors \
             exceed the float range; use smaller gains, or measure the output in larger units"
        );
    }

    #[test]
    fn constant_reference_has_zero_derivatives() {
        assert_eq!(
            Reference::<3>::constant(0.4),
            Reference::new([0.4, 0.0, 0.0], 0.0)
        );
    }
}
