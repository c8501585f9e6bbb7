//! Switching functions (Eq. 7 and the boundary layer of Eq. 10), the terminal power s^{p/q}
//! and the finite reaching-time bound of Eq. (9).

use crate::IsmcError;
use crate::gains::check_gain;
use crate::math;
use crate::power::Power;

/// A validated width of a smoothed switching function: the boundary-layer thickness Δ of
/// Eq. (10), or the width ε of tanh(s/ε). Positive and finite by construction.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct BoundaryLayer(f64);

impl BoundaryLayer {
    /// The paper's boundary layer Δ = 0.05 (Eq. 10, SPEC §3).
    pub const PAPER: Self = Self(0.05);

    /// A validated width.
    ///
    /// # Errors
    /// [`IsmcError::InvalidBoundaryLayer`] if the width is not positive and finite.
    pub fn new(width: f64) -> Result<Self, IsmcError> {
        if width.is_finite() && width > 0.0 {
            Ok(Self(width))
        } else {
            Err(IsmcError::InvalidBoundaryLayer(width))
        }
    }

    /// A width already known to be positive and finite (an adaptive layer's Δ_k, confined to
    /// its validated [Δ_min, Δ_max]).
    #[inline]
    pub(crate) const fn within_bounds(width: f64) -> Self {
        Self(width)
    }

    /// The width (Δ or ε).
    #[inline]
    #[must_use]
    pub const fn get(self) -> f64 {
        self.0
    }
}

/// The discontinuous (or smoothed) switching term sw(s) of the control law (Eqs. 7, 10, 23).
///
/// Every value is valid: the widths are [`BoundaryLayer`]s, which can only be built validated,
/// so sat(s/Δ) and tanh(s/ε) are never evaluated with Δ = 0 (which would give NaN at s = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Switching {
    /// sign(s), the discontinuous switching of Eq. (7); sign(0) = 0.
    Sign,
    /// sat(s/Δ): s/Δ inside the boundary layer |s| ≤ Δ, ±1 outside (Eq. 10).
    Saturation {
        /// Δ, the boundary-layer thickness.
        boundary_layer: BoundaryLayer,
    },
    /// tanh(s/ε), a smooth alternative for comparison.
    Tanh {
        /// ε, the width of the transition.
        width: BoundaryLayer,
    },
}

impl Switching {
    /// The paper's switching function: sat(·) with Δ = 0.05 (Eq. 10, SPEC §3).
    pub const PAPER: Self = Self::Saturation {
        boundary_layer: BoundaryLayer::PAPER,
    };

    /// sign(·) (Eq. 7), the same as [`Switching::Sign`].
    #[must_use]
    pub const fn sign() -> Self {
        Self::Sign
    }

    /// sat(·) with boundary layer Δ (Eq. 10), validated.
    ///
    /// # Errors
    /// [`IsmcError::InvalidBoundaryLayer`] if Δ is not positive and finite.
    pub fn saturation(boundary_layer: f64) -> Result<Self, IsmcError> {
        Ok(Self::Saturation {
            boundary_layer: BoundaryLayer::new(boundary_layer)?,
        })
    }

    /// tanh(s/ε), validated.
    ///
    /// # Errors
    /// [`IsmcError::InvalidBoundaryLayer`] if ε is not positive and finite.
    pub fn tanh(width: f64) -> Result<Self, IsmcError> {
        Ok(Self::Tanh {
            width: BoundaryLayer::new(width)?,
        })
    }

    /// The width of the smoothed functions (Δ of sat, ε of tanh); `None` for sign.
    #[must_use]
    pub const fn width(self) -> Option<f64> {
        match self {
            Self::Sign => None,
            Self::Saturation { boundary_layer: w } | Self::Tanh { width: w } => Some(w.get()),
        }
    }

    /// Evaluates the switching function at s. It is odd, bounded by 1 in magnitude and
    /// non-decreasing in s.
    #[inline]
    #[must_use]
    pub fn apply(self, s: f64) -> f64 {
        match self {
            Self::Sign => {
                if s > 0.0 {
                    1.0
                } else if s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Self::Saturation { boundary_layer } => (s / boundary_layer.0).clamp(-1.0, 1.0),
            Self::Tanh { width } => math::tanh(s / width.0),
        }
    }

    /// [`Switching::apply`] on `B` lanes, each bit-identical to the one-lane call (sign and
    /// saturation lane-wise, so a vector build runs them side by side; tanh lane by lane).
    #[inline(always)]
    #[must_use]
    pub fn apply_lanes<const B: usize>(self, s: [f64; B]) -> [f64; B] {
        match self {
            Self::Sign => s.map(|s| Self::Sign.apply(s)),
            Self::Saturation { boundary_layer } => {
                s.map(|s| (s / boundary_layer.0).clamp(-1.0, 1.0))
            }
            Self::Tanh { width } => s.map(|s| math::tanh(s / width.0)),
        }
    }
}

/// The real odd power s^{p/q} = sign(s)·|s|^{p/q} of Eqs. (7) and (23), p and q odd, 0 < p < q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OddPower {
    p: u32,
    q: u32,
    power: Power,
}

impl OddPower {
    /// The paper's exponent 5/7.
    pub const PAPER: Self = Self {
        p: 5,
        q: 7,
        power: Power::new(5, 7),
    };

    /// Validates p and q: both odd, 0 < p < q.
    ///
    /// # Errors
    /// [`IsmcError::InvalidExponent`] otherwise.
    pub fn new(p: u32, q: u32) -> Result<Self, IsmcError> {
        if p == 0 || p >= q || p.is_multiple_of(2) || q.is_multiple_of(2) {
            return Err(IsmcError::InvalidExponent { p, q });
        }
        Ok(Self {
            p,
            q,
            power: Power::new(p, q),
        })
    }

    /// p.
    #[must_use]
    pub fn p(self) -> u32 {
        self.p
    }

    /// q.
    #[must_use]
    pub fn q(self) -> u32 {
        self.q
    }

    /// sign(s)·|s|^{p/q}, computed without libm's `pow` at about half its cost (a table-driven
    /// 2^{ρ·(e + log₂ c)}·(1 + r)^ρ, see the `power` module).
    ///
    /// Accuracy: for every normal s the result is within 1.2e-16 (relative) of |s|^ρ, where
    /// ρ = `p as f64 / q as f64` is the exponent `powf` would get; so it is within 1e-15 of
    /// `s.abs().powf(ρ).copysign(s)` over all normal magnitudes 2⁻¹⁰²² … 2¹⁰²⁴ (it differs from
    /// glibc's `powf` by at most one ulp). It is odd, apply(−s) = −apply(s) exactly, and
    /// monotone non-decreasing in s (proven for p/q ≥ 0.07, which covers the paper's 5/7, and
    /// tested). ±0, subnormals, ±∞ and NaN go to `powf`: apply(±0) = ±0, apply(±∞) = ±∞, and
    /// NaN gives NaN.
    #[inline]
    #[must_use]
    pub fn apply(self, s: f64) -> f64 {
        self.power.apply(s)
    }

    /// [`OddPower::apply`] on `B` lanes, each bit-identical to the one-lane call: the table
    /// method's steps run on every lane together (a vector build vectorizes them), the table
    /// reads lane by lane.
    #[inline(always)]
    #[must_use]
    pub fn apply_lanes<const B: usize>(self, s: [f64; B]) -> [f64; B] {
        self.power.apply_lanes(s)
    }
}

/// The finite reaching-time bound of Eq. (9):
/// `t_s < t₀ + q/(k(q−p)) · ln(k·s₀^{(q−p)/q}/μ + 1)`, with s₀ = |s(t₀)|.
///
/// It follows from Lemma 1 (Eqs. 3–4) with V = s²/2, ϱ = 2k, Γ = 2^{(p+q)/2q}·μ and
/// θ = (p+q)/2q, i.e. from ṡ = −k·s − μ·s^{p/q} (Eq. 8 with the ξ term dropped); it is exact for
/// that equation. With the paper's gains (k = 42.02, μ = 0.89, p/q = 5/7) and s₀ = 0.068 it is
/// 0.2608 s (SPEC §6; the paper's 0.2603 corresponds to s₀ ≈ 0.0667).
///
/// k = 0 gives the limit t₀ + q·s₀^{(q−p)/q}/((q−p)·μ) (pure terminal reaching); μ = 0 gives +∞
/// (exponential convergence only: no finite-time guarantee). For extreme gains, where
/// k·s₀^{(q−p)/q}/μ or q/(k(q−p)) leaves the float range, the bound is computed in a form that
/// does not overflow, so it is never NaN and not +∞ unless it really exceeds the float range.
///
/// # Errors
/// [`IsmcError::InvalidGain`] if k or μ is negative or not finite;
/// [`IsmcError::NonFiniteBoundInput`] if t₀ or s₀ is not finite.
pub fn reaching_time_bound(
    t0: f64,
    s0: f64,
    reaching_gain: f64,
    terminal_gain: f64,
    power: OddPower,
) -> Result<f64, IsmcError> {
    check_gain("reaching_gain", reaching_gain)?;
    check_gain("terminal_gain", terminal_gain)?;
    time_bound(t0, s0, reaching_gain, terminal_gain, power)
}

/// Eq. (9) for validated k, μ ≥ 0; checks t₀ and s₀.
pub(crate) fn time_bound(
    t0: f64,
    s0: f64,
    k: f64,
    mu: f64,
    power: OddPower,
) -> Result<f64, IsmcError> {
    for (name, value) in [("t0", t0), ("s0", s0)] {
        if !value.is_finite() {
            return Err(IsmcError::NonFiniteBoundInput { name, value });
        }
    }
    let (p, q) = (f64::from(power.p), f64::from(power.q));
    if s0 == 0.0 {
        return Ok(t0);
    }
    if mu == 0.0 {
        // Also for μ = −0.0, which would otherwise give −∞ or NaN.
        return Ok(f64::INFINITY);
    }
    let lifted = math::powf(s0.abs(), (q - p) / q);
    let scaled = lifted / mu;
    if k == 0.0 {
        return Ok(t0 + q / (q - p) * scaled);
    }
    let argument = k * scaled;
    let rate = q / (k * (q - p));
    let tail = rate * math::ln_1p(argument);
    if tail.is_finite() && argument > 0.0 {
        return Ok(t0 + tail);
    }
    // Extreme gains: k·σ/μ overflowed or underflowed, or q/(k(q−p)) overflowed.
    let tail = if argument.is_finite() {
        // q/(q−p)·σ·ln(1 + z)/z with z = k·σ, where ln(1 + z)/z → 1 as z → 0.
        let ratio = if argument == 0.0 {
            1.0
        } else {
            math::ln_1p(argument) / argument
        };
        q / (q - p) * scaled * ratio
    } else {
        // ln(1 + k·σ/μ) = ln k + ln σ − ln μ, to rounding, once k·σ/μ exceeds the float range.
        rate * (math::ln(k) + math::ln(lifted) - math::ln(mu))
    };
    Ok(t0 + tail)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn sign_and_widths() {
        assert_eq!(Switching::Sign.apply(-3.0), -1.0);
        assert_eq!(Switching::Sign.apply(0.0), 0.0);
        assert_eq!(Switching::Sign.apply(1e-300), 1.0);
        let sat = Switching::saturation(0.05).unwrap();
        assert_eq!(sat, Switching::PAPER);
        assert_eq!(sat.width(), Some(0.05));
        assert_eq!(Switching::sign(), Switching::Sign);
        assert_eq!(Switching::Sign.width(), None);
        assert_eq!(Switching::tanh(0.5).unwrap().width(), Some(0.5));
        assert_eq!(BoundaryLayer::new(0.05), Ok(BoundaryLayer::PAPER));
        assert!(BoundaryLayer::new(0.0).is_err());
        assert_relative_eq!(sat.apply(0.01), 0.2);
        assert_relative_eq!(Switching::tanh(0.5).unwrap().apply(0.5), 1f64.tanh());
        for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Switching::saturation(w),
                Err(IsmcError::InvalidBoundaryLayer(v)) if v.is_nan() || v == w
            ));
            assert!(Switching::tanh(w).is_err());
        }
        assert_eq!(
            IsmcError::InvalidBoundaryLayer(0.0).to_string(),
            "boundary layer thickness must be positive and finite, got 0; give a finite width \
             Δ > 0 (sat(s/Δ) and tanh(s/Δ) divide s by it)"
        );
    }

    #[test]
    fn exponent_validation() {
        assert_eq!(OddPower::new(5, 7), Ok(OddPower::PAPER));
        assert_eq!((OddPower::PAPER.p(), OddPower::PAPER.q()), (5, 7));
        for (p, q) in [(0, 7), (7, 7), (9, 7), (4, 7), (5, 8)] {
            assert_eq!(
                OddPower::new(p, q),
                Err(IsmcError::InvalidExponent { p, q })
            );
        }
        assert_eq!(
            IsmcError::InvalidExponent { p: 4, q: 7 }.to_string(),
            "terminal exponent p/q = 4/7 is invalid: p and q must be odd positive integers \
             with p < q, so that s^(p/q) is real and odd and the reaching time is finite"
        );
        assert_relative_eq!(OddPower::PAPER.apply(-2.0), -(2f64.powf(5.0 / 7.0)));
    }

    #[test]
    fn bound_matches_spec_section_6() {
        let (k, mu) = (42.02, 0.89);
        let bound = reaching_time_bound(0.0, 0.068, k, mu, OddPower::PAPER).unwrap();
        assert_relative_eq!(bound, 0.2608, epsilon = 5e-5);
        // The paper's 0.2603: SPEC §6 ties it to s₀ ≈ 0.0667 (which gives 0.26037); the exact
        // preimage is s₀ = 0.06648.
        let spec = reaching_time_bound(0.0, 0.0667, k, mu, OddPower::PAPER).unwrap();
        assert_relative_eq!(spec, 0.2603, epsilon = 1e-4);
        let paper = reaching_time_bound(0.0, 0.06648, k, mu, OddPower::PAPER).unwrap();
        assert_relative_eq!(paper, 0.2603, epsilon = 5e-6);
        // |s₀| is used, and t₀ shifts the bound.
        assert_eq!(
            reaching_time_bound(1.0, -0.068, k, mu, OddPower::PAPER).unwrap(),
            1.0 + bound
        );
    }

    #[test]
    fn bound_edge_cases() {
        let p = OddPower::PAPER;
        assert_eq!(reaching_time_bound(2.0, 0.0, 1.0, 0.0, p), Ok(2.0));
        assert_eq!(
            reaching_time_bound(0.0, 0.5, 1.0, 0.0, p),
            Ok(f64::INFINITY)
        );
        // k → 0 is continuous.
        let limit = reaching_time_bound(0.0, 0.5, 0.0, 0.8, p).unwrap();
        assert_relative_eq!(limit, 3.5 * 0.5f64.powf(2.0 / 7.0) / 0.8);
        let small = reaching_time_bound(0.0, 0.5, 1e-9, 0.8, p).unwrap();
        assert_relative_eq!(small, limit, max_relative = 1e-8);
        assert_eq!(
            reaching_time_bound(0.0, 0.5, -1.0, 0.8, p),
            Err(IsmcError::InvalidGain {
                name: "reaching_gain",
                value: -1.0
            })
        );
        assert_eq!(
            reaching_time_bound(0.0, 0.5, 1.0, f64::INFINITY, p),
            Err(IsmcError::InvalidGain {
                name: "terminal_gain",
                value: f64::INFINITY
            })
        );
    }

    /// Integrates ṡ = −k·s − μ·s^{p/q}, for which Eq. (9) is exact, and checks where s vanishes.
    #[test]
    fn bound_is_exact_for_its_own_ode() {
        let (k, mu, s0) = (3.0, 0.7, 1.2);
        let p = OddPower::PAPER;
        let bound = reaching_time_bound(0.0, s0, k, mu, p).unwrap();
        let dt = 1e-5;
        let (mut s, mut t) = (s0, 0.0);
        while s > 1e-12 {
            s -= dt * (k * s + mu * p.apply(s));
            t += dt;
        }
        assert_relative_eq!(t, bound, max_relative = 1e-3);
    }

    proptest! {
        #![proptest_config(crate::test_support::seeded())]

        #[test]
        fn odd_power_is_odd_and_monotone(a in -1e3f64..1e3, b in -1e3f64..1e3, pq in 0usize..4) {
            let (p, q) = [(1, 3), (5, 7), (3, 5), (7, 9)][pq];
            let pow = OddPower::new(p, q).unwrap();
            prop_assert_eq!(pow.apply(-a), -pow.apply(a));
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            prop_assert!(pow.apply(lo) <= pow.apply(hi));
        }

        #[test]
        fn saturation_is_bounded_and_linear_inside(s in -10f64..10.0, width in 1e-3f64..5.0) {
            let sat = Switching::saturation(width).unwrap();
            let v = sat.apply(s);
            prop_assert!((-1.0..=1.0).contains(&v));
            if s.abs() <= width {
                prop_assert!((v - s / width).abs() <= 1e-15);
            } else {
                prop_assert_eq!(v, s.signum());
            }
            let t = Switching::tanh(width).unwrap().apply(s);
            prop_assert!((-1.0..=1.0).contains(&t) && t * s >= 0.0);
        }
    }
}
