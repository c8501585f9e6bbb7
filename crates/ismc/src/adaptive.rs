//! An adaptive boundary layer Δ(t): Slotine's time-varying boundary layer, a companion of the
//! reaching law's sat(s/Δ) of Eq. (10).

use crate::math;
use crate::{BoundaryLayer, IsmcError, Switching};

/// The boundary-layer thickness Δ(t) of sat(s/Δ) (Eq. 10) as a state that evolves online by
/// Slotine's *balance condition*, confined to [Δ_min, Δ_max].
///
/// The law is that of J.-J. E. Slotine and W. Li, *Applied Nonlinear Control* (Prentice Hall,
/// 1991), §7.2, "Continuous approximations of switching control laws" (after J.-J. E. Slotine,
/// "Sliding controller design for non-linear systems", *Int. J. Control* 40(2), 1984): the
/// thickness Φ of a time-varying boundary layer obeys
///
/// ```text
/// Φ̇ + λ·Φ = k(x_d)
/// ```
///
/// (the balance condition for a gain margin β = 1), where k(x_d) is the switching gain along
/// the desired trajectory and λ the bandwidth of s inside the layer: there sat(s/Φ) = s/Φ, and
/// the balance keeps the gain on s at k/Φ = λ once Φ has settled. Here Φ is Δ, the *drive*
/// k(x_d) is passed to [`AdaptiveBoundaryLayer::advance`] each period (ISMC-RRCF passes its
/// switching gain ξ, a constant), and λ is [`AdaptiveBoundaryLayer::bandwidth`].
///
/// **Discretization, exact.** Over one period dt with the drive held, the equation is solved
/// exactly: Δ_{k+1} = Δ* + (Δ_k − Δ*)·e^{−λ·dt} with Δ* = drive/λ, then confined to
/// [Δ_min, Δ_max]. The solution moves monotonically towards Δ*, so the confined step is the
/// exact solution of the equation projected on [Δ_min, Δ_max], with no step-size condition on
/// λ·dt. For a constant drive Δ converges to the steady state clamp(drive/λ, Δ_min, Δ_max)
/// ([`AdaptiveBoundaryLayer::steady_state`]).
///
/// **Not implemented from the book:** Slotine also lowers the switching gain to
/// k̄ = k − Φ̇ while the layer moves. That term vanishes once Δ has settled (Φ̇ = 0), and is left
/// out: the reaching law keeps its own switching gain ξ, and only the width of sat(·) adapts.
///
/// Every value is valid: 0 < Δ_min ≤ Δ(0) ≤ Δ_max < ∞ and λ positive and finite are checked by
/// [`AdaptiveBoundaryLayer::new`], and Δ_k stays in [Δ_min, Δ_max], so
/// [`AdaptiveBoundaryLayer::switching`] is always a valid sat(s/Δ_k).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveBoundaryLayer {
    initial: f64,
    min: f64,
    max: f64,
    bandwidth: f64,
    width: f64,
}

impl AdaptiveBoundaryLayer {
    /// The layer with Δ(0) = `initial`, confined to [`min`, `max`], with bandwidth λ
    /// (`bandwidth`, 1/s).
    ///
    /// # Errors
    /// [`IsmcError::InvalidAdaptiveBoundaryLayer`] naming the parameter, unless
    /// 0 < min ≤ initial ≤ max < ∞ and 0 < λ < ∞.
    pub fn new(initial: f64, min: f64, max: f64, bandwidth: f64) -> Result<Self, IsmcError> {
        let bad = |name: &'static str, value: f64| {
            Err(IsmcError::InvalidAdaptiveBoundaryLayer { name, value })
        };
        if !(min.is_finite() && min > 0.0) {
            return bad("boundary_layer_min", min);
        }
        if !(max.is_finite() && max >= min) {
            return bad("boundary_layer_max", max);
        }
        if !(min <= initial && initial <= max) {
            return bad("boundary_layer", initial);
        }
        if !(bandwidth.is_finite() && bandwidth > 0.0) {
            return bad("boundary_bandwidth", bandwidth);
        }
        Ok(Self {
            initial,
            min,
            max,
            bandwidth,
            width: initial,
        })
    }

    /// The current thickness Δ_k.
    #[inline]
    #[must_use]
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Δ(0), restored by [`AdaptiveBoundaryLayer::reset`].
    #[must_use]
    pub fn initial(&self) -> f64 {
        self.initial
    }

    /// Δ_min.
    #[must_use]
    pub fn min(&self) -> f64 {
        self.min
    }

    /// Δ_max.
    #[must_use]
    pub fn max(&self) -> f64 {
        self.max
    }

    /// λ \[1/s\].
    #[must_use]
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// Restores Δ = Δ(0) (with the error integral, at the start of a run).
    pub fn reset(&mut self) {
        self.width = self.initial;
    }

    /// sat(s/Δ_k), the switching function of Eq. (10) at the current thickness.
    #[inline]
    #[must_use]
    pub fn switching(&self) -> Switching {
        Switching::Saturation {
            boundary_layer: BoundaryLayer::within_bounds(self.width),
        }
    }

    /// The steady state of a constant `drive`: clamp(drive/λ, Δ_min, Δ_max).
    #[must_use]
    pub fn steady_state(&self, drive: f64) -> f64 {
        (drive / self.bandwidth).clamp(self.min, self.max)
    }

    /// One period of the balance condition Δ̇ + λΔ = `drive` with the drive held over `dt`,
    /// solved exactly and confined to [Δ_min, Δ_max]; returns Δ_{k+1}.
    ///
    /// # Errors
    /// [`IsmcError::InvalidGain`] (`boundary_drive`) if the drive is negative or not finite,
    /// [`IsmcError::InvalidTimeStep`] if `dt` is not positive and finite; Δ is then unchanged.
    #[inline]
    pub fn advance(&mut self, drive: f64, dt: f64) -> Result<f64, IsmcError> {
        let [target, decay] = self.step_constants(drive, dt)?;
        let next = target + (self.width - target) * decay;
        // `next` is finite (drive, λ, dt and Δ_k are), so the clamp cannot give NaN.
        self.width = next.clamp(self.min, self.max);
        Ok(self.width)
    }

    /// The constants of [`AdaptiveBoundaryLayer::advance`] for a drive held over a period
    /// `dt`: the target Δ* = drive/λ and the decay e^{−λ·dt}. `advance` sets
    /// Δ_{k+1} = clamp(Δ* + (Δ_k − Δ*)·decay, Δ_min, Δ_max) from them, so a caller that steps
    /// many layers with the same drive and period (a simulator's lanes) computes them once and
    /// gets the same bits.
    ///
    /// # Errors
    /// As [`AdaptiveBoundaryLayer::advance`].
    pub fn step_constants(&self, drive: f64, dt: f64) -> Result<[f64; 2], IsmcError> {
        if !(drive.is_finite() && drive >= 0.0) {
            return Err(IsmcError::InvalidGain {
                name: "boundary_drive",
                value: drive,
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(IsmcError::InvalidTimeStep(dt));
        }
        Ok([drive / self.bandwidth, math::exp(-self.bandwidth * dt)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn parameters_are_validated_and_named() {
        assert!(AdaptiveBoundaryLayer::new(0.05, 0.01, 1.0, 100.0).is_ok());
        assert!(AdaptiveBoundaryLayer::new(0.05, 0.05, 0.05, 1.0).is_ok());
        for (args, name) in [
            ((0.05, 0.0, 1.0, 100.0), "boundary_layer_min"),
            ((0.05, -0.01, 1.0, 100.0), "boundary_layer_min"),
            ((0.05, f64::NAN, 1.0, 100.0), "boundary_layer_min"),
            ((0.05, 0.01, f64::INFINITY, 100.0), "boundary_layer_max"),
            ((0.05, 0.1, 0.05, 100.0), "boundary_layer_max"),
            ((0.005, 0.01, 1.0, 100.0), "boundary_layer"),
            ((2.0, 0.01, 1.0, 100.0), "boundary_layer"),
            ((f64::NAN, 0.01, 1.0, 100.0), "boundary_layer"),
            ((0.05, 0.01, 1.0, 0.0), "boundary_bandwidth"),
            ((0.05, 0.01, 1.0, f64::INFINITY), "boundary_bandwidth"),
        ] {
            let (initial, min, max, bandwidth) = args;
            match AdaptiveBoundaryLayer::new(initial, min, max, bandwidth) {
                Err(IsmcError::InvalidAdaptiveBoundaryLayer { name: got, .. }) => {
                    assert_eq!(got, name, "{args:?}");
                }
                other => panic!("{args:?}: {other:?}"),
            }
        }
        assert_eq!(
            IsmcError::InvalidAdaptiveBoundaryLayer {
                name: "boundary_bandwidth",
                value: 0.0
            }
            .to_string(),
            "adaptive boundary layer: `boundary_bandwidth` = 0 is invalid; it needs \
             0 < boundary_layer_min <= boundary_layer <= boundary_layer_max < inf and a \
             positive finite boundary_bandwidth lambda [1/s] (a constant drive k settles the \
             width at k/lambda, so lambda = k/boundary_layer holds it at boundary_layer)"
        );
    }

    #[test]
    fn step_constants_are_the_target_and_the_exact_decay() {
        let layer = AdaptiveBoundaryLayer::new(0.05, 0.01, 1.0, 1813.6).unwrap();
        let [target, decay] = layer.step_constants(90.68, 1e-3).unwrap();
        assert_eq!(target, 90.68 / 1813.6);
        assert_relative_eq!(decay, (-1.8136f64).exp(), max_relative = 1e-15);
        assert!(matches!(
            layer.step_constants(-1.0, 1e-3),
            Err(IsmcError::InvalidGain {
                name: "boundary_drive",
                ..
            })
        ));
        assert!(matches!(
            layer.step_constants(90.68, 0.0),
            Err(IsmcError::InvalidTimeStep(_))
        ));
    }

    #[test]
    fn converges_to_drive_over_bandwidth_for_a_constant_drive() {
        // Δ* = k_d/λ = 2/20 = 0.1, from Δ(0) = 0.5: the error decays as e^{−λt}.
        let mut layer = AdaptiveBoundaryLayer::new(0.5, 0.01, 1.0, 20.0).unwrap();
        let dt = 1e-3;
        for k in 1..=1000 {
            layer.advance(2.0, dt).unwrap();
            if k == 50 {
                // Exact: 0.1 + 0.4·e^{−20·0.05} = 0.247 15…
                assert_relative_eq!(
                    layer.width(),
                    0.1 + 0.4 * (-1.0f64).exp(),
                    max_relative = 1e-12
                );
            }
        }
        assert_relative_eq!(layer.width(), 0.1, max_relative = 1e-8);
        assert_eq!(layer.steady_state(2.0), 0.1);
        // A steady state outside the bounds is the bound.
        for _ in 0..1000 {
            layer.advance(100.0, dt).unwrap();
        }
        assert_eq!(layer.width(), 1.0);
        assert_eq!(layer.steady_state(100.0), 1.0);
        for _ in 0..1000 {
            layer.advance(0.0, dt).unwrap();
        }
        assert_eq!(layer.width(), 0.01);
        // reset restores Δ(0), and switching is sat at the current width.
        layer.reset();
        assert_eq!(layer.width(), 0.5);
        assert_eq!(layer.switching(), Switching::saturation(0.5).unwrap());
    }

    #[test]
    fn bad_drive_or_step_leaves_the_width() {
        let mut layer = AdaptiveBoundaryLayer::new(0.05, 0.01, 1.0, 100.0).unwrap();
        assert!(matches!(
            layer.advance(-1.0, 1e-3),
            Err(IsmcError::InvalidGain {
                name: "boundary_drive",
                ..
            })
        ));
        assert!(layer.advance(f64::NAN, 1e-3).is_err());
        assert_eq!(
            layer.advance(1.0, 0.0),
            Err(IsmcError::InvalidTimeStep(0.0))
        );
        assert_eq!(layer.width(), 0.05);
    }

    proptest! {
        #![proptest_config(crate::test_support::seeded())]

        /// Δ_k never leaves [Δ_min, Δ_max], whatever the drives and steps, and moves towards
        /// the steady state of the drive it is given.
        #[test]
        fn width_stays_within_its_bounds(
            min in 1e-4f64..0.1,
            span in 0.0f64..2.0,
            at in 0.0f64..=1.0,
            bandwidth in 1e-3f64..1e5,
            steps in proptest::collection::vec((0.0f64..1e4, 1e-6f64..1.0), 1..50),
        ) {
            let max = min + span;
            let initial = min + at * span;
            let mut layer = AdaptiveBoundaryLayer::new(initial.min(max), min, max, bandwidth).unwrap();
            for (drive, dt) in steps {
                let before = layer.width();
                let target = layer.steady_state(drive);
                let after = layer.advance(drive, dt).unwrap();
                prop_assert!(min <= after && after <= max);
                prop_assert!((after - target).abs() <= (before - target).abs() * (1.0 + 1e-12) + 1e-15);
            }
        }
    }
}
