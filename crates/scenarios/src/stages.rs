//! The stages between the controller and the plant, as a lab has them: an actuator with
//! saturation and an optional rate limit, and a sensor with seeded Gaussian noise and an
//! optional quantization step.
//!
//! Both default to ideal (no limit, no noise), which is the paper's setting; the simulator
//! then runs a kernel without them (monomorphized away, not branched over).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::ScenarioError;

/// The actuator: the applied input is the command clipped to [lower, upper] and, with a rate
/// limit ρ, to [u_{k−1} − ρ·Ts, u_{k−1} + ρ·Ts] (u_{−1} = 0).
///
/// The controller is told the limits in force for the period
/// ([`crate::Observation::lower_limit`], [`crate::Observation::upper_limit`]) and the input
/// applied in the previous one, so it can condition its integrators (anti-windup); the plant
/// receives the applied input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// The lowest input \[V\] (−∞: none).
    #[serde(default = "neg_infinity", skip_serializing_if = "is_neg_infinite")]
    pub lower: f64,
    /// The highest input \[V\] (+∞: none).
    #[serde(default = "infinity", skip_serializing_if = "is_infinite")]
    pub upper: f64,
    /// The largest |du/dt| \[V/s\] (+∞: none).
    #[serde(default = "infinity", skip_serializing_if = "is_infinite")]
    pub rate_limit: f64,
}

fn infinity() -> f64 {
    f64::INFINITY
}

fn neg_infinity() -> f64 {
    f64::NEG_INFINITY
}

fn is_infinite(v: &f64) -> bool {
    *v == f64::INFINITY
}

fn is_neg_infinite(v: &f64) -> bool {
    *v == f64::NEG_INFINITY
}

impl Default for Actuator {
    /// No saturation, no rate limit.
    fn default() -> Self {
        Self::IDEAL
    }
}

impl Actuator {
    /// No saturation, no rate limit.
    pub const IDEAL: Self = Self {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        rate_limit: f64::INFINITY,
    };

    /// A symmetric saturation |u| ≤ `u_max`.
    ///
    /// # Errors
    /// As [`Actuator::validate`].
    pub fn symmetric(u_max: f64) -> Result<Self, ScenarioError> {
        let actuator = Self {
            lower: -u_max,
            upper: u_max,
            rate_limit: f64::INFINITY,
        };
        actuator.validate()?;
        Ok(actuator)
    }

    /// Checks lower < upper (neither NaN; ±∞ allowed for "none"), that 0 lies in
    /// [lower, upper] (the input starts at u_{−1} = 0), and a positive rate limit.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidActuator`] naming the offending value.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad =
            |what: &'static str, value: f64| Err(ScenarioError::InvalidActuator { what, value });
        if self.lower.is_nan() || self.lower > 0.0 || self.lower == f64::INFINITY {
            return bad("lower", self.lower);
        }
        if self.upper.is_nan() || self.upper < 0.0 || self.upper == f64::NEG_INFINITY {
            return bad("upper", self.upper);
        }
        if self.lower >= self.upper {
            return bad("upper", self.upper);
        }
        if self.rate_limit.is_nan() || self.rate_limit <= 0.0 {
            return bad("rate_limit", self.rate_limit);
        }
        Ok(())
    }

    /// Whether the actuator passes every command through unchanged.
    #[must_use]
    pub fn is_ideal(&self) -> bool {
        *self == Self::IDEAL
    }

    /// The limits in force for a period whose previous applied input was `previous`.
    #[inline]
    #[must_use]
    pub fn limits(&self, previous: f64, ts: f64) -> (f64, f64) {
        if self.rate_limit == f64::INFINITY {
            (self.lower, self.upper)
        } else {
            let step = self.rate_limit * ts;
            (
                self.lower.max(previous - step),
                self.upper.min(previous + step),
            )
        }
    }
}

/// The sensor: the controller sees y_m,k = q·round((y_k + n_k)/q), with n_k ~ N(0, σ²) white
/// at the sampling rate from a seeded stream, and q the quantization step (0: none); and,
/// with state noise σ_x > 0, a state-feedback law sees the state
/// ([`crate::Observation::state`]) as x_m,k,i = x_k,i + σ_x·z_k,i for each component i, with
/// z_k,i ~ N(0, 1) white from a second stream of the same seed (not quantized).
///
/// Each noise sequence is a pure function of (`seed`, its σ) and the same for every run of one
/// closed loop, so a tuning stays deterministic and every candidate sees the same noise; the
/// two streams are independent, so adding state noise leaves the output's noise unchanged, bit
/// for bit. The metrics (and a recorded [`crate::Sample`]'s `state`) use the true output and
/// state.
#[derive(Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// σ, the output noise's standard deviation (in the output's unit; 0: none).
    #[serde(default)]
    pub noise: f64,
    /// σ_x, the standard deviation of the noise on each component of the state the controller
    /// sees, in the state's own units (one σ_x for every component: the pendulum's θ in rad and
    /// θ̇ in rad/s); 0 (the default): the controller sees the true state. TOML key
    /// `state_noise` of `[sensor]`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub state_noise: f64,
    /// The quantization step q (0: none).
    #[serde(default)]
    pub quantization: f64,
    /// The noise stream's seed.
    #[serde(default)]
    pub seed: u64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The derived form without `state_noise` when it is 0: run and checkpoint fingerprints hash
/// a scenario's `Debug` text, so a scenario without state noise prints (and fingerprints) as
/// it did before the field existed, and old checkpoints and records still resume.
impl std::fmt::Debug for Sensor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = f.debug_struct("Sensor");
        s.field("noise", &self.noise)
            .field("quantization", &self.quantization)
            .field("seed", &self.seed);
        if self.state_noise != 0.0 {
            s.field("state_noise", &self.state_noise);
        }
        s.finish()
    }
}

impl Default for Sensor {
    /// No noise, no quantization.
    fn default() -> Self {
        Self::IDEAL
    }
}

impl Sensor {
    /// No noise, no quantization.
    pub const IDEAL: Self = Self {
        noise: 0.0,
        state_noise: 0.0,
        quantization: 0.0,
        seed: 0,
    };

    /// The ChaCha8 stream of the state noise (the output noise has stream 0 of the same seed).
    const STATE_STREAM: u64 = 1;

    /// Checks that σ, σ_x and q are finite and ≥ 0.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidSensor`] naming the offending value.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        for (what, value) in [
            ("noise", self.noise),
            ("state_noise", self.state_noise),
            ("quantization", self.quantization),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ScenarioError::InvalidSensor { what, value });
            }
        }
        Ok(())
    }

    /// Whether the sensor passes the output and the state through unchanged.
    #[must_use]
    pub fn is_ideal(&self) -> bool {
        self.noise == 0.0 && self.quantization == 0.0 && self.state_noise == 0.0
    }

    /// n_0 … n_{periods−1}: σ times standard normal draws of a ChaCha8 stream seeded with
    /// `seed` (empty without noise).
    #[must_use]
    pub fn noise_sequence(&self, periods: usize) -> Vec<f64> {
        if self.noise == 0.0 {
            return Vec::new();
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        (0..periods)
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                self.noise * z
            })
            .collect()
    }

    /// The state noise of periods 0 … periods−1 for a state of `components` components,
    /// period by period: σ_x·z_k,i at index k·components + i, the standard normal draws z of
    /// the ChaCha8 stream 1 of `seed` (the output noise's [`Sensor::noise_sequence`] is stream
    /// 0, so the two are independent). Empty without state noise.
    #[must_use]
    pub fn state_noise_sequence(&self, periods: usize, components: usize) -> Vec<f64> {
        if self.state_noise == 0.0 {
            return Vec::new();
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(Self::STATE_STREAM);
        (0..periods.saturating_mul(components))
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                self.state_noise * z
            })
            .collect()
    }

    /// The measurement of `y` given the period's noise draw.
    #[inline]
    #[must_use]
    pub fn measure(&self, y: f64, noise: f64) -> f64 {
        let noisy = y + noise;
        if self.quantization > 0.0 {
            self.quantization * (noisy / self.quantization).round()
        } else {
            noisy
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actuator_limits_and_validation() {
        let a = Actuator::symmetric(2.0).unwrap();
        assert_eq!(a.limits(0.0, 1e-3), (-2.0, 2.0));
        let rated = Actuator {
            rate_limit: 100.0,
            ..a
        };
        // 100 V/s over 1 ms: ±0.1 around the previous input, inside the saturation.
        let (lo, hi) = rated.limits(1.95, 1e-3);
        assert!((lo - 1.85).abs() < 1e-12 && hi == 2.0);
        assert!(Actuator::IDEAL.is_ideal() && !a.is_ideal());
        for bad in [
            Actuator { lower: 1.0, ..a },
            Actuator { upper: -1.0, ..a },
            Actuator {
                lower: f64::NAN,
                ..a
            },
            Actuator {
                lower: 0.0,
                upper: 0.0,
                ..a
            },
            Actuator {
                rate_limit: 0.0,
                ..a
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
        // Asymmetric bounds are fine.
        assert!(
            Actuator {
                lower: -0.5,
                upper: 3.0,
                rate_limit: f64::INFINITY
            }
            .validate()
            .is_ok()
        );
    }

    #[test]
    fn sensor_noise_is_seeded_and_scaled() {
        let s = Sensor {
            noise: 1e-3,
            seed: 7,
            ..Sensor::IDEAL
        };
        let a = s.noise_sequence(20_000);
        assert_eq!(a, s.noise_sequence(20_000));
        assert_ne!(a, Sensor { seed: 8, ..s }.noise_sequence(20_000));
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        let sd = (a.iter().map(|n| (n - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
        assert!(mean.abs() < 5e-5, "{mean}");
        assert!((sd / 1e-3 - 1.0).abs() < 0.03, "{sd}");
        assert!(Sensor::IDEAL.noise_sequence(10).is_empty());
        let q = Sensor {
            quantization: 0.01,
            ..Sensor::IDEAL
        };
        assert!((q.measure(0.123, 0.0) - 0.12).abs() < 1e-15);
        assert!(
            Sensor {
                noise: -1.0,
                ..Sensor::IDEAL
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn state_noise_is_its_own_seeded_stream_and_leaves_the_output_noise_alone() {
        let s = Sensor {
            noise: 1e-3,
            state_noise: 2e-3,
            seed: 7,
            ..Sensor::IDEAL
        };
        // The output noise is the same with or without state noise.
        let output_only = Sensor {
            state_noise: 0.0,
            ..s
        };
        assert_eq!(s.noise_sequence(1000), output_only.noise_sequence(1000));
        assert!(output_only.state_noise_sequence(1000, 2).is_empty());
        // Period-major, 2 components a period, seeded, scaled by σ_x.
        let a = s.state_noise_sequence(10_000, 2);
        assert_eq!(a.len(), 20_000);
        assert_eq!(a, s.state_noise_sequence(10_000, 2));
        assert_eq!(a[..200], s.state_noise_sequence(100, 2)[..]);
        assert_ne!(a, Sensor { seed: 8, ..s }.state_noise_sequence(10_000, 2));
        // Not the output stream rescaled.
        let n = s.noise_sequence(20_000);
        assert!(a.iter().zip(&n).all(|(x, y)| (x / 2e-3) != (y / 1e-3)));
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        let sd = (a.iter().map(|n| (n - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
        assert!(mean.abs() < 1e-4, "{mean}");
        assert!((sd / 2e-3 - 1.0).abs() < 0.03, "{sd}");
        assert!(!s.is_ideal() && !Sensor { noise: 0.0, ..s }.is_ideal());
        for bad in [-1e-3, f64::NAN, f64::INFINITY] {
            let e = Sensor {
                state_noise: bad,
                ..s
            }
            .validate()
            .unwrap_err();
            let ScenarioError::InvalidSensor { what, value } = e else {
                panic!("{e:?}")
            };
            assert_eq!((what, value.to_bits()), ("state_noise", bad.to_bits()));
        }
    }

    #[test]
    fn the_debug_text_omits_a_zero_state_noise() {
        // The derived form's text, which run and checkpoint fingerprints hash.
        let s = Sensor {
            noise: 1e-3,
            quantization: 1e-4,
            seed: 5,
            ..Sensor::IDEAL
        };
        assert_eq!(
            format!("{s:?}"),
            "Sensor { noise: 0.001, quantization: 0.0001, seed: 5 }"
        );
        assert_eq!(
            format!("{:?}", Sensor::IDEAL),
            "Sensor { noise: 0.0, quantization: 0.0, seed: 0 }"
        );
        assert_eq!(
            format!("{:#?}", Sensor::IDEAL),
            "Sensor {\n    noise: 0.0,\n    quantization: 0.0,\n    seed: 0,\n}"
        );
        assert_eq!(
            format!(
                "{:?}",
                Sensor {
                    state_noise: 0.5,
                    ..s
                }
            ),
            "Sensor { noise: 0.001, quantization: 0.0001, seed: 5, state_noise: 0.5 }"
        );
    }
}
