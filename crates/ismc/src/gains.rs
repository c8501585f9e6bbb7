//! The five tuned gains of Eqs. (22)–(23), the reaching-law gains, and the first-order
//! (relative degree 1) law.

use crate::controller::{is_normal_and_finite, refuse_divisor, refuse_quotient};
use crate::{Ismc, IsmcError, OddPower, ReachingLaw, SlidingSurface, Switching};

/// The five tuned gains of Eqs. (22)–(23).
///
/// The order used everywhere (command line, PSO search space, [`IsmcGains::to_array`]) is
/// k, ξ, μ, c, δ. [`IsmcGains::new`] and [`IsmcGains::from_slice`] validate; the fields are public
/// for reading, and a struct literal bypasses validation (the control law still refuses c = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsmcGains {
    /// k, the linear reaching gain (Eqs. 7, 23); ≥ 0.
    pub reaching_gain: f64,
    /// ξ, the gain of the switching term sw(s) (Eqs. 7, 23); ≥ 0.
    pub switching_gain: f64,
    /// μ, the gain of the terminal term s^{p/q} (Eqs. 7, 23); ≥ 0.
    pub terminal_gain: f64,
    /// c, the surface gain of Eq. (22); > 0 because Eq. (23) divides by it.
    pub surface_gain: f64,
    /// δ, the gain of the error integral in the surface (Eqs. 2, 22); ≥ 0.
    pub integral_gain: f64,
}

impl IsmcGains {
    /// The gains the paper reports after PSO tuning: k = 42.02, ξ = 90.68, μ = 0.89, c = 0.34,
    /// δ = 0.0013.
    pub const PAPER: Self = Self {
        reaching_gain: 42.02,
        switching_gain: 90.68,
        terminal_gain: 0.89,
        surface_gain: 0.34,
        integral_gain: 0.0013,
    };

    /// The number of gains, the length of [`IsmcGains::to_array`].
    pub const COUNT: usize = 5;

    /// Validated gains in the order k, ξ, μ, c, δ.
    ///
    /// # Errors
    /// [`IsmcError::InvalidGain`] if k, ξ, μ or δ is negative or not finite;
    /// [`IsmcError::InvalidSurfaceGain`] if c is not positive and finite.
    pub fn new(
        reaching_gain: f64,
        switching_gain: f64,
        terminal_gain: f64,
        surface_gain: f64,
        integral_gain: f64,
    ) -> Result<Self, IsmcError> {
        // k, ξ, μ in the order and with the errors of the reaching law's own gains.
        ReachingGains::new(reaching_gain, switching_gain, terminal_gain)?;
        if !(surface_gain.is_finite() && surface_gain > 0.0) {
            return Err(IsmcError::InvalidSurfaceGain(surface_gain));
        }
        check_gain("integral_gain", integral_gain)?;
        Ok(Self {
            reaching_gain,
            switching_gain,
            terminal_gain,
            surface_gain,
            integral_gain,
        })
    }

    /// Validated gains from exactly five values in the order k, ξ, μ, c, δ.
    ///
    /// # Errors
    /// [`IsmcError::WrongGainCount`] if `g` does not hold five values, otherwise as
    /// [`IsmcGains::new`].
    pub fn from_slice(g: &[f64]) -> Result<Self, IsmcError> {
        match *g {
            [k, xi, mu, c, delta] => Self::new(k, xi, mu, c, delta),
            _ => Err(IsmcError::WrongGainCount {
                expected: Self::COUNT,
                got: g.len(),
            }),
        }
    }

    /// The gains again through [`IsmcGains::new`]'s checks (a struct literal bypasses them).
    pub(crate) fn validated(self) -> Result<Self, IsmcError> {
        Self::new(
            self.reaching_gain,
            self.switching_gain,
            self.terminal_gain,
            self.surface_gain,
            self.integral_gain,
        )
    }

    /// The gains in the order k, ξ, μ, c, δ.
    #[must_use]
    pub fn to_array(&self) -> [f64; 5] {
        [
            self.reaching_gain,
            self.switching_gain,
            self.terminal_gain,
            self.surface_gain,
            self.integral_gain,
        ]
    }
}

/// Checks that a gain is finite and ≥ 0.
pub(crate) fn check_gain(name: &'static str, value: f64) -> Result<(), IsmcError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(IsmcError::InvalidGain { name, value })
    }
}

/// The three gains of the reaching law ṡ = −k·s − ξ·sw(s) − μ·s^{p/q} (Eqs. 7–8, 23), validated
/// finite and ≥ 0.
///
/// The paper asks ξ, μ > 0 (Eq. 7): ξ > |d_u| gives robustness and μ > 0 finite-time
/// convergence (Eq. 9). Zero is accepted so that the terms can be studied one by one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachingGains {
    reaching_gain: f64,
    switching_gain: f64,
    terminal_gain: f64,
}

impl ReachingGains {
    /// Validated gains k (`reaching_gain`), ξ (`switching_gain`), μ (`terminal_gain`).
    ///
    /// # Errors
    /// [`IsmcError::InvalidGain`] naming the first of k, ξ, μ that is negative or not finite.
    pub fn new(
        reaching_gain: f64,
        switching_gain: f64,
        terminal_gain: f64,
    ) -> Result<Self, IsmcError> {
        check_gain("reaching_gain", reaching_gain)?;
        check_gain("switching_gain", switching_gain)?;
        check_gain("terminal_gain", terminal_gain)?;
        Ok(Self {
            reaching_gain,
            switching_gain,
            terminal_gain,
        })
    }

    /// Without validation, for [`FirstOrderIsmc`], whose gains may come from a struct literal.
    pub(crate) const fn unchecked(
        reaching_gain: f64,
        switching_gain: f64,
        terminal_gain: f64,
    ) -> Self {
        Self {
            reaching_gain,
            switching_gain,
            terminal_gain,
        }
    }

    /// k, the linear reaching gain.
    #[inline]
    #[must_use]
    pub fn reaching_gain(&self) -> f64 {
        self.reaching_gain
    }

    /// ξ, the switching gain.
    #[inline]
    #[must_use]
    pub fn switching_gain(&self) -> f64 {
        self.switching_gain
    }

    /// μ, the terminal gain.
    #[inline]
    #[must_use]
    pub fn terminal_gain(&self) -> f64 {
        self.terminal_gain
    }
}

/// The first-order (relative degree n = 1) integral sliding mode law of Eqs. (22)–(23), with the
/// surface gain c of Eq. (22): the n = 1 case of [`Ismc`], which it wraps.
///
/// The surface is [`SlidingSurface<1>`](crate::SlidingSurface) with c_n = c, and the law is
/// [`Ismc::control`] for n = 1 (one implementation; the methods here take the Lie derivatives as
/// numbers instead of a plant). The controller is stateless: the caller owns the error integral
/// I = ∫e₁ (SPEC §4 advances it by the rectangle rule after computing u; with actuator limits,
/// [`InputLimits::allows_integration`](crate::InputLimits::allows_integration) conditions it).
/// For the stateful controller see [`FirstOrderIsmc::to_ismc`].
///
/// `new` does not validate: gains from a struct literal are used as they are, and
/// [`FirstOrderIsmc::control`] and [`FirstOrderIsmc::denominator`] refuse c = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderIsmc {
    gains: IsmcGains,
    law: Ismc<1>,
}

impl FirstOrderIsmc {
    /// A first-order law from its gains, its switching function and the terminal power p/q.
    #[must_use]
    pub fn new(gains: IsmcGains, switching: Switching, power: OddPower) -> Self {
        let surface =
            SlidingSurface::<1>::first_order_unchecked(gains.surface_gain, gains.integral_gain);
        let reaching = ReachingLaw::new(
            ReachingGains::unchecked(
                gains.reaching_gain,
                gains.switching_gain,
                gains.terminal_gain,
            ),
            switching,
            power,
        );
        Self {
            gains,
            law: Ismc::new(surface, reaching),
        }
    }

    /// The gains.
    #[must_use]
    pub fn gains(&self) -> &IsmcGains {
        &self.gains
    }

    /// The switching function sw(·).
    #[must_use]
    pub fn switching(&self) -> Switching {
        self.law.reaching_law().switching()
    }

    /// The terminal power p/q.
    #[must_use]
    pub fn power(&self) -> OddPower {
        self.law.reaching_law().power()
    }

    /// The same law with the switching function `switching` (e.g. the current sat(s/Δ_k) of an
    /// [`AdaptiveBoundaryLayer`](crate::AdaptiveBoundaryLayer)).
    #[inline]
    #[must_use]
    pub fn with_switching(&self, switching: Switching) -> Self {
        let reaching = self.law.reaching_law();
        Self {
            gains: self.gains,
            law: Ismc::new(
                *self.law.surface(),
                ReachingLaw::new(reaching.gains(), switching, reaching.power()),
            ),
        }
    }

    /// The stateful controller [`Ismc<1>`](Ismc) of this law, with its integral at 0.
    ///
    /// # Errors
    /// As [`IsmcGains::new`], for gains that came from a struct literal.
    pub fn to_ismc(&self) -> Result<Ismc<1>, IsmcError> {
        self.gains.validated()?;
        Ok(self.law)
    }

    /// The sliding surface of Eq. (22): s = c·e₁ + δ·I, with I = ∫e₁.
    #[inline]
    #[must_use]
    pub fn surface(&self, e1: f64, integral: f64) -> f64 {
        self.law.surface().evaluate(&[e1], integral)
    }

    /// The integral I = −c·e₁/δ that puts s of Eq. (22) at 0 for the error e₁ (e.g. the first
    /// error of a run, for a start without reaching phase).
    ///
    /// # Errors
    /// [`IsmcError::NoIntegralGain`] if δ = 0; [`IsmcError::InvalidIntegral`] if the result is not
    /// finite (e₁ not finite, or δ too small).
    pub fn integral_on_surface(&self, e1: f64) -> Result<f64, IsmcError> {
        self.law.integral_on_surface(&[e1])
    }

    /// The control law of Eq. (23), as SPEC §3 writes it:
    ///
    /// u = −(c·L_f h + δ·e₁ + k·s + ξ·sw(s) + μ·s^{p/q}) / (c·L_g h),
    ///
    /// which is [`Ismc::control`] for n = 1 with c_n = c and y_d' = 0: there is no ẏ_d term, the
    /// reference being piecewise constant (SPEC §3). It is −[`numerator`](Self::numerator) /
    /// [`denominator`](Self::denominator).
    ///
    /// The returned u is always finite: one comparison on u finds anything the law cannot
    /// compute, and only then are the inputs examined for the error.
    ///
    /// # Errors
    /// - as [`FirstOrderIsmc::denominator`] (c·L_g h zero, not finite or below the threshold
    ///   |c·L_g h| ≥ [`f64::MIN_POSITIVE`], or c invalid);
    /// - [`IsmcError::NonFiniteInput`] if `lie_f_h` (`"drift L_f^n h"`, order 1), `e1`
    ///   (`"error e_1"`) or `s` (`"sliding variable s"`, e.g. from a non-finite integral) is
    ///   NaN or ±∞;
    /// - [`IsmcError::NumeratorOverflow`] if the numerator overflows although its inputs are
    ///   finite;
    /// - [`IsmcError::InputGainTooSmall`] if the numerator is finite but u = −numerator/(c·L_g h)
    ///   overflows (the threshold is then |numerator|/[`f64::MAX`]).
    #[inline]
    pub fn control(&self, lie_f_h: f64, lie_g_h: f64, e1: f64, s: f64) -> Result<f64, IsmcError> {
        let denominator = self.denominator(lie_g_h)?;
        let numerator = self.numerator(lie_f_h, e1, s);
        let u = -numerator / denominator;
        if u.is_finite() {
            Ok(u)
        } else {
            Err(refuse_first_order(lie_f_h, e1, s, numerator, denominator))
        }
    }

    /// The denominator of Eq. (23), c·L_g h, validated: u = −numerator/denominator. A caller
    /// whose L_g h is constant (the IPMC's a/κ) calls this once and multiplies each period's
    /// [`numerator`](Self::numerator) by the cached −1/denominator.
    ///
    /// # Errors
    /// [`IsmcError::InvalidSurfaceGain`] if c (set through a struct literal) is zero or not
    /// finite; [`IsmcError::SingularInputGain`] if L_g h is zero or not finite (or c times it
    /// overflows); [`IsmcError::InputGainTooSmall`] if c·L_g h is non-zero but subnormal: the
    /// threshold is |c·L_g h| ≥ [`f64::MIN_POSITIVE`], the smallest normal `f64` (the variant
    /// says why).
    #[inline]
    pub fn denominator(&self, lie_g_h: f64) -> Result<f64, IsmcError> {
        let c = self.gains.surface_gain;
        let denominator = c * lie_g_h;
        if is_normal_and_finite(denominator) {
            Ok(denominator)
        } else if c.is_finite() && c != 0.0 {
            Err(refuse_divisor(lie_g_h, denominator))
        } else {
            Err(IsmcError::InvalidSurfaceGain(c))
        }
    }

    /// The numerator of Eq. (23), c·L_f h + δ·e₁ + k·s + ξ·sw(s) + μ·s^{p/q}, summed in that
    /// order: [`FirstOrderIsmc::control`] is −numerator/(c·L_g h). It is the numerator of
    /// Eq. (7) that [`Ismc`] evaluates, for n = 1.
    #[inline]
    #[must_use]
    pub fn numerator(&self, lie_f_h: f64, e1: f64, s: f64) -> f64 {
        let head = self.law.surface().surface_gain() * lie_f_h;
        self.law.numerator_from(head, e1, s)
    }
}

/// The error of [`FirstOrderIsmc::control`] when u is not finite: the first non-finite input,
/// else the overflow of the numerator or of the quotient.
#[cold]
fn refuse_first_order(lie_f_h: f64, e1: f64, s: f64, numerator: f64, divisor: f64) -> IsmcError {
    let inputs = [
        ("drift L_f^n h", 1, lie_f_h),
        ("error e_1", 0, e1),
        ("sliding variable s", 0, s),
    ];
    match inputs.into_iter().find(|(_, _, value)| !value.is_finite()) {
        Some((quantity, order, value)) => IsmcError::NonFiniteInput {
            quantity,
            order,
            value,
        },
        None => refuse_quotient(numerator, divisor, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_gains_round_trip() {
        let g = IsmcGains::PAPER;
        assert_eq!(g.to_array(), [42.02, 90.68, 0.89, 0.34, 0.0013]);
        assert_eq!(IsmcGains::from_slice(&g.to_array()), Ok(g));
        assert_eq!(IsmcGains::new(42.02, 90.68, 0.89, 0.34, 0.0013), Ok(g));
    }

    #[test]
    fn gain_validation_names_the_offender() {
        let e = IsmcGains::new(-1.0, 1.0, 1.0, 1.0, 1.0).unwrap_err();
        assert_eq!(
            e,
            IsmcError::InvalidGain {
                name: "reaching_gain",
                value: -1.0
            }
        );
        assert_eq!(
            e.to_string(),
            "gain `reaching_gain` must be finite and >= 0, got -1; give a non-negative number"
        );
        for (i, name) in [
            (1, "switching_gain"),
            (2, "terminal_gain"),
            (4, "integral_gain"),
        ] {
            let mut v = [1.0; 5];
            v[i] = f64::NAN;
            match IsmcGains::from_slice(&v) {
                Err(IsmcError::InvalidGain { name: n, value }) => {
                    assert_eq!(n, name);
                    assert!(value.is_nan());
                }
                other => panic!("expected InvalidGain for {name}, got {other:?}"),
            }
        }
    }

    #[test]
    fn surface_gain_must_be_positive() {
        for c in [0.0, -0.5, f64::INFINITY] {
            let e = IsmcGains::new(1.0, 1.0, 1.0, c, 1.0).unwrap_err();
            assert_eq!(e, IsmcError::InvalidSurfaceGain(c));
        }
        assert_eq!(
            IsmcError::InvalidSurfaceGain(0.0).to_string(),
            "surface gain `surface_gain` (c, Eq. 22) must be positive and finite, got 0; \
             the control law divides by c, so give a number > 0"
        );
    }

    #[test]
    fn from_slice_needs_five_values() {
        let e = IsmcGains::from_slice(&[1.0; 4]).unwrap_err();
        assert_eq!(
            e,
            IsmcError::WrongGainCount {
                expected: 5,
                got: 4
            }
        );
        assert_eq!(
            e.to_string(),
            "expected 5 gains in the order k, ξ, μ, c, δ (reaching, switching, terminal, \
             surface, integral), got 4"
        );
        assert!(IsmcGains::from_slice(&[1.0; 6]).is_err());
    }

    fn paper_law() -> FirstOrderIsmc {
        FirstOrderIsmc::new(
            IsmcGains::PAPER,
            Switching::saturation(0.05).unwrap(),
            OddPower::PAPER,
        )
    }

    #[test]
    fn surface_is_eq_22() {
        let law = paper_law();
        assert_relative_eq!(law.surface(-0.2, 3.0), 0.34 * -0.2 + 0.0013 * 3.0);
    }

    #[test]
    fn control_matches_eq_23_by_hand() {
        let law = paper_law();
        let (lf, lg, e1) = (-0.5, 4.43, -0.1);
        let s = law.surface(e1, 0.7);
        let sw = (s / 0.05).clamp(-1.0, 1.0);
        let pow = s.abs().powf(5.0 / 7.0).copysign(s);
        let expected =
            -(0.34 * lf + 0.0013 * e1 + 42.02 * s + 90.68 * sw + 0.89 * pow) / (0.34 * lg);
        assert_relative_eq!(
            law.control(lf, lg, e1, s).unwrap(),
            expected,
            max_relative = 1e-15
        );
        // At the first step from rest (x = 0, r = 0.2) the law pushes u upward.
        let u0 = law
            .control(0.0, 4.43, -0.2, law.surface(-0.2, 0.0))
            .unwrap();
        assert!(u0 > 0.0);
    }

    #[test]
    fn control_refuses_a_singular_input_gain() {
        let law = paper_law();
        for lg in [0.0, -0.0, f64::NAN, f64::INFINITY] {
            match law.control(0.0, lg, 0.1, 0.1) {
                Err(IsmcError::SingularInputGain(v)) => assert!(v.is_nan() || v == lg),
                other => panic!("expected SingularInputGain, got {other:?}"),
            }
        }
        assert_eq!(
            IsmcError::SingularInputGain(0.0).to_string(),
            "input gain L_g L_f^(n-1) h = 0 is zero or not finite: the control law cannot be \
             solved for u at this state (the plant is not of the declared relative degree here)"
        );
        let mut gains = IsmcGains::PAPER;
        gains.surface_gain = 0.0;
        let bad = FirstOrderIsmc::new(gains, Switching::Sign, OddPower::PAPER);
        assert_eq!(
            bad.denominator(4.43),
            Err(IsmcError::InvalidSurfaceGain(0.0))
        );
        assert!(bad.to_ismc().is_err());
        assert_eq!(
            bad.control(0.0, 4.43, 0.1, 0.1),
            Err(IsmcError::InvalidSurfaceGain(0.0))
        );
    }

    /// c·L_g h of Eq. (23) must be a normal float: 0.34·1e-310 is refused by `denominator`
    /// (the fast path's divisor) and by `control`; c·L_g h = f64::MIN_POSITIVE is accepted.
    #[test]
    fn an_input_gain_below_the_threshold_is_refused() {
        let law = paper_law();
        for lg in [1e-310, -1e-310, f64::MIN_POSITIVE] {
            let expected = Err(IsmcError::InputGainTooSmall {
                gain: 0.34 * lg,
                threshold: f64::MIN_POSITIVE,
            });
            assert_eq!(law.denominator(lg), expected);
            assert_eq!(law.control(0.0, lg, -0.2, law.surface(-0.2, 0.0)), expected);
        }
        let unit = FirstOrderIsmc::new(
            IsmcGains::new(1.0, 0.0, 0.0, 1.0, 0.5).unwrap(),
            Switching::Sign,
            OddPower::PAPER,
        );
        assert_eq!(unit.denominator(f64::MIN_POSITIVE), Ok(f64::MIN_POSITIVE));
        // u = −(0.5·(−0.2) + 1·(−0.2))/f64::MIN_POSITIVE is finite.
        let u = unit.control(0.0, f64::MIN_POSITIVE, -0.2, -0.2).unwrap();
        assert_eq!(u, -(0.5 * -0.2 + -0.2) / f64::MIN_POSITIVE);
        // A normal c·L_g h too small for the numerator: u = −(0.5·20 + 20)/1e-307 overflows.
        match unit.control(0.0, 1e-307, 20.0, 20.0) {
            Err(IsmcError::InputGainTooSmall { gain, threshold }) => {
                assert_eq!(gain, 1e-307);
                assert_eq!(threshold, 30.0 / f64::MAX);
            }
            other => panic!("expected InputGainTooSmall, got {other:?}"),
        }
    }

    /// Non-finite L_f h, e₁ or s, and a numerator that overflows from finite values, are
    /// typed errors of `control`, not a NaN or infinite u.
    #[test]
    fn control_refuses_non_finite_inputs_and_an_overflowing_numerator() {
        let law = paper_law();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (args, quantity, order) in [
                ([bad, -0.2, -0.068], "drift L_f^n h", 1),
                ([0.0, bad, -0.068], "error e_1", 0),
                ([0.0, -0.2, bad], "sliding variable s", 0),
            ] {
                match law.control(args[0], 4.43, args[1], args[2]) {
                    Err(IsmcError::NonFiniteInput {
                        quantity: q,
                        order: o,
                        value,
                    }) => {
                        assert_eq!((q, o), (quantity, order));
                        assert_eq!(value.to_bits(), bad.to_bits());
                    }
                    other => panic!("{quantity} = {bad}: {other:?}"),
                }
            }
        }
        // k·s = 42.02·1e307 overflows.
        assert_eq!(
            law.control(0.0, 4.43, 0.0, 1e307),
            Err(IsmcError::NumeratorOverflow {
                numerator: f64::INFINITY,
                sliding_variable: 1e307
            })
        );
    }
}
