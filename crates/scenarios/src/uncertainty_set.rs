//! Seeded sets of model uncertainties: relative errors on Table 1 parameters, the output
//! uncertainty Δ of ΔN (Eq. 19) and the disturbance of SPEC §4, drawn sample by sample.
//!
//! Sample `i` of a set is a pure function of `(seed, i)`: it is drawn from
//! `ChaCha8Rng::seed_from_u64(seed)` switched to stream `i` with `set_stream(i)`, so any slice
//! of a set can be recomputed on any machine, in any order.

use std::collections::BTreeMap;

use ipmc_plant::Parameters;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::{PlantKind, Scenario, ScenarioError};

/// The distribution of one uncertain quantity (a relative parameter error or Δ).
///
/// Build it with [`Spread::fixed`], [`Spread::uniform`] or [`Spread::normal`], which validate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "distribution", rename_all = "lowercase")]
#[non_exhaustive]
pub enum Spread {
    /// Always `value`; draws nothing from the stream.
    Fixed {
        /// The value.
        value: f64,
    },
    /// Uniform on `[min, max)`: `min + (max − min)·u` with one `u ~ U[0, 1)`.
    Uniform {
        /// Lower end.
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// Normal N(mean, std_dev²) truncated to `[min, max]` by rejection: draws
    /// `mean + std_dev·z` (`z` from `rand_distr::StandardNormal`) until one lies in the
    /// interval. After [`Spread::MAX_REJECTIONS`] rejected draws the sample is `mean`.
    Normal {
        /// Mean (inside `[min, max]`).
        mean: f64,
        /// Standard deviation (> 0).
        std_dev: f64,
        /// Lower truncation bound.
        min: f64,
        /// Upper truncation bound.
        max: f64,
    },
}

impl Spread {
    /// The most draws a truncated normal makes before it falls back to its mean. With
    /// `max − min ≥ std_dev/100` and the mean inside, the acceptance probability is at least
    /// 0.2 %, so the fallback has a probability below e⁻²⁰.
    pub const MAX_REJECTIONS: usize = 10_000;

    /// A fixed value.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidUncertaintySet`] if it is not finite.
    pub fn fixed(value: f64) -> Result<Self, ScenarioError> {
        finite("value", value)?;
        Ok(Self::Fixed { value })
    }

    /// Uniform on `[min, max)`.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidUncertaintySet`] unless `min` and `max` are finite and
    /// `min <= max`.
    pub fn uniform(min: f64, max: f64) -> Result<Self, ScenarioError> {
        finite("min", min)?;
        finite("max", max)?;
        if min > max {
            return Err(invalid(
                "uniform",
                format!("min = {min} must be <= max = {max}"),
            ));
        }
        Ok(Self::Uniform { min, max })
    }

    /// Normal N(mean, std_dev²) truncated to `[min, max]`.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidUncertaintySet`] unless every number is finite,
    /// `std_dev > 0`, `min <= mean <= max` and `max − min >= std_dev/100`.
    pub fn normal(mean: f64, std_dev: f64, min: f64, max: f64) -> Result<Self, ScenarioError> {
        for (name, v) in [
            ("mean", mean),
            ("std_dev", std_dev),
            ("min", min),
            ("max", max),
        ] {
            finite(name, v)?;
        }
        if std_dev <= 0.0 {
            return Err(invalid(
                "normal",
                format!("std_dev = {std_dev} must be > 0"),
            ));
        }
        if !(min <= mean && mean <= max) {
            return Err(invalid(
                "normal",
                format!("mean = {mean} must lie in [min, max] = [{min}, {max}]"),
            ));
        }
        if max - min < std_dev / 100.0 {
            return Err(invalid(
                "normal",
                format!(
                    "the truncation interval [{min}, {max}] is narrower than std_dev/100 = {}; \
                     use a uniform or fixed spread",
                    std_dev / 100.0
                ),
            ));
        }
        Ok(Self::Normal {
            mean,
            std_dev,
            min,
            max,
        })
    }

    /// The smallest and largest value it can give.
    #[must_use]
    pub fn range(&self) -> (f64, f64) {
        match *self {
            Self::Fixed { value } => (value, value),
            Self::Uniform { min, max } | Self::Normal { min, max, .. } => (min, max),
        }
    }

    /// Sample `index` of a user-defined set with seed `seed` ([`crate::Setup::family`]): one
    /// draw from the stream `index` of `ChaCha8Rng::seed_from_u64(seed)`, the convention of
    /// [`UncertaintySet::draw`], so a set is a pure function of (seed, index). For several
    /// quantities per sample use [`Spread::each_at`].
    #[must_use]
    pub fn at(&self, seed: u64, index: usize) -> f64 {
        self.draw(&mut Self::stream(seed, index))
    }

    /// Sample `index` of several quantities at once, drawn in order from the one stream of
    /// [`Spread::at`] (the first equals `spreads[0].at(seed, index)`).
    #[must_use]
    pub fn each_at(spreads: &[Self], seed: u64, index: usize) -> Vec<f64> {
        let mut rng = Self::stream(seed, index);
        spreads.iter().map(|s| s.draw(&mut rng)).collect()
    }

    /// The stream `index` of `ChaCha8Rng::seed_from_u64(seed)`.
    fn stream(seed: u64, index: usize) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index as u64);
        rng
    }

    /// One draw from `rng`.
    fn draw(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            Self::Fixed { value } => value,
            Self::Uniform { min, max } => min + (max - min) * rng.random::<f64>(),
            Self::Normal {
                mean,
                std_dev,
                min,
                max,
            } => {
                for _ in 0..Self::MAX_REJECTIONS {
                    let z: f64 = StandardNormal.sample(rng);
                    let v = mean + std_dev * z;
                    if (min..=max).contains(&v) {
                        return v;
                    }
                }
                mean
            }
        }
    }
}

fn finite(name: &str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(name, format!("must be finite, got {value}")))
    }
}

fn invalid(name: &str, reason: String) -> ScenarioError {
    ScenarioError::InvalidUncertaintySet {
        name: name.to_owned(),
        reason,
    }
}

/// A seeded set of `samples` uncertain plants: which quantities vary and how.
///
/// Each sample starts from the scenario it is applied to ([`UncertaintySet::apply`]) and
/// replaces the quantities the set names: the output uncertainty Δ of Eq. (19), relative errors
/// of Table 1 parameters by field name, and whether the disturbance of SPEC §4 is on. The
/// others keep the scenario's values.
///
/// In a scenario TOML file it is the optional `[uncertainty_set]` section:
///
/// ```toml
/// [uncertainty_set]
/// samples = 32
/// seed = 1
/// disturbed = false            # optional; default: the scenario's
/// output = { distribution = "uniform", min = -0.05, max = 0.05 }   # Δ of Eq. 19, optional
/// [uncertainty_set.relative]
/// youngs_modulus = { distribution = "uniform", min = -0.1, max = 0.1 }
/// thickness = { distribution = "normal", mean = 0.0, std_dev = 0.05, min = -0.1, max = 0.1 }
/// length = { distribution = "fixed", value = 0.05 }
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UncertaintySet {
    samples: usize,
    seed: u64,
    output: Option<Spread>,
    relative: BTreeMap<String, Spread>,
    disturbed: Option<bool>,
}

/// One drawn sample of an [`UncertaintySet`]: the values of the quantities the set names.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// The sample's index.
    pub index: usize,
    /// Δ of Eq. (19), if the set varies it.
    pub output: Option<f64>,
    /// Relative errors by Table 1 field name.
    pub relative: BTreeMap<String, f64>,
    /// The disturbance switch, if the set sets it.
    pub disturbed: Option<bool>,
}

impl UncertaintySet {
    /// The largest number of samples a set may have (2³² − 1).
    pub const MAX_SAMPLES: usize = u32::MAX as usize;

    /// A set of `samples` samples from `seed` that changes nothing yet; add quantities with
    /// [`UncertaintySet::with_output`], [`UncertaintySet::with_relative`] and
    /// [`UncertaintySet::with_disturbance`].
    ///
    /// # Errors
    /// [`ScenarioError::InvalidUncertaintySet`] for zero samples or more than
    /// [`UncertaintySet::MAX_SAMPLES`].
    pub fn new(samples: usize, seed: u64) -> Result<Self, ScenarioError> {
        if samples == 0 {
            return Err(invalid("samples", "must be at least 1, got 0".to_owned()));
        }
        if samples > Self::MAX_SAMPLES {
            // The records of a run are held in memory: far beyond this, allocating them fails.
            return Err(invalid(
                "samples",
                format!(
                    "must be at most {}, got {samples}; split a larger study into seeds",
                    Self::MAX_SAMPLES
                ),
            ));
        }
        Ok(Self {
            samples,
            seed,
            output: None,
            relative: BTreeMap::new(),
            disturbed: None,
        })
    }

    /// Varies Δ of Eq. (19) (the measured y = N(x) + Δ·√G(x)).
    #[must_use]
    pub fn with_output(mut self, spread: Spread) -> Self {
        self.output = Some(spread);
        self
    }

    /// Varies the relative error of the Table 1 parameter `name` ([`Parameters::named`]).
    ///
    /// # Errors
    /// [`ScenarioError::Plant`] for an unknown name; [`ScenarioError::InvalidUncertaintySet`]
    /// if the spread can reach −1 or below (a parameter must stay positive).
    pub fn with_relative(self, name: &str, spread: Spread) -> Result<Self, ScenarioError> {
        Parameters::default().field_mut(name)?;
        self.insert_relative(name, spread)
    }

    /// Varies the relative error of parameter `name` of `plant` ([`PlantKind::parameters`]):
    /// [`UncertaintySet::with_relative`] for any plant.
    ///
    /// # Errors
    /// [`ScenarioError::UnknownPlantParameter`] for a name the plant does not have;
    /// [`ScenarioError::InvalidUncertaintySet`] if the spread can reach −1 or below.
    pub fn with_relative_of(
        self,
        plant: PlantKind,
        name: &str,
        spread: Spread,
    ) -> Result<Self, ScenarioError> {
        if !plant.parameters().contains(&name) {
            return Err(ScenarioError::UnknownPlantParameter {
                plant: plant.name(),
                name: name.to_owned(),
                names: plant.parameters().join(", "),
            });
        }
        self.insert_relative(name, spread)
    }

    /// Varies the relative error of `name`, a parameter name already checked.
    fn insert_relative(mut self, name: &str, spread: Spread) -> Result<Self, ScenarioError> {
        let (min, _) = spread.range();
        if min <= -1.0 {
            return Err(invalid(
                name,
                format!("a relative error must stay > -1, but the spread reaches {min}"),
            ));
        }
        self.relative.insert(name.to_owned(), spread);
        Ok(self)
    }

    /// Sets the disturbance of SPEC §4 on or off in every sample.
    #[must_use]
    pub fn with_disturbance(mut self, disturbed: bool) -> Self {
        self.disturbed = Some(disturbed);
        self
    }

    /// The same set with another number of samples (the first ones do not change).
    ///
    /// # Errors
    /// As [`UncertaintySet::new`].
    pub fn with_samples(mut self, samples: usize) -> Result<Self, ScenarioError> {
        self.samples = Self::new(samples, self.seed)?.samples;
        Ok(self)
    }

    /// The same set with another seed.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The number of samples.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The seed.
    #[must_use]
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The spread of Δ, if varied.
    #[must_use]
    pub fn output(&self) -> Option<Spread> {
        self.output
    }

    /// The relative-error spreads by parameter name.
    #[must_use]
    pub fn relative(&self) -> &BTreeMap<String, Spread> {
        &self.relative
    }

    /// The disturbance switch, if set.
    #[must_use]
    pub fn disturbed(&self) -> Option<bool> {
        self.disturbed
    }

    /// Sample `index`, a pure function of `(seed, index)`: the stream `index` of
    /// `ChaCha8Rng::seed_from_u64(seed)` draws Δ first (if varied), then the relative errors in
    /// the order of their names. A [`Spread::Fixed`] draws nothing. `index` may exceed
    /// [`UncertaintySet::samples`].
    #[must_use]
    pub fn draw(&self, index: usize) -> Draw {
        let mut rng = Spread::stream(self.seed, index);
        let output = self.output.map(|s| s.draw(&mut rng));
        let relative = self
            .relative
            .iter()
            .map(|(name, s)| (name.clone(), s.draw(&mut rng)))
            .collect();
        Draw {
            index,
            output,
            relative,
            disturbed: self.disturbed,
        }
    }

    /// `scenario` with sample `index` applied: its uncertainty and disturbance switch replaced
    /// where the set names them. The result has no uncertainty set.
    #[must_use]
    pub fn apply(&self, index: usize, scenario: &Scenario) -> Scenario {
        let draw = self.draw(index);
        let mut sample = scenario.clone();
        sample.uncertainty_set = None;
        if let Some(delta) = draw.output {
            sample.uncertainty.output = delta;
        }
        sample.uncertainty.relative.extend(draw.relative);
        if let Some(disturbed) = draw.disturbed {
            sample.disturbed = disturbed;
        }
        sample
    }
}

/// The `[uncertainty_set]` section as written in TOML; converted by
/// [`UncertaintySetFile::into_set`].
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct UncertaintySetFile {
    samples: Spanned<i64>,
    #[serde(default)]
    seed: Option<Spanned<i64>>,
    #[serde(default)]
    disturbed: Option<bool>,
    #[serde(default)]
    output: Option<Spanned<SpreadFile>>,
    #[serde(default)]
    relative: BTreeMap<String, Spanned<SpreadFile>>,
}

/// One spread as written in TOML: `{ distribution = "uniform", min = …, max = … }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpreadFile {
    distribution: SpreadKind,
    #[serde(default)]
    value: Option<f64>,
    #[serde(default)]
    min: Option<f64>,
    #[serde(default)]
    max: Option<f64>,
    #[serde(default)]
    mean: Option<f64>,
    #[serde(default)]
    std_dev: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum SpreadKind {
    Fixed,
    Uniform,
    Normal,
}

impl SpreadFile {
    fn into_spread(self) -> Result<Spread, String> {
        let given = [
            ("value", self.value),
            ("min", self.min),
            ("max", self.max),
            ("mean", self.mean),
            ("std_dev", self.std_dev),
        ];
        let (name, keys): (&str, &[&str]) = match self.distribution {
            SpreadKind::Fixed => ("fixed", &["value"]),
            SpreadKind::Uniform => ("uniform", &["min", "max"]),
            SpreadKind::Normal => ("normal", &["mean", "std_dev", "min", "max"]),
        };
        for (key, value) in given {
            match (keys.contains(&key), value) {
                (true, None) => {
                    return Err(format!(
                        "a {name} spread needs {}; `{key}` is missing",
                        keys.join(", ")
                    ));
                }
                (false, Some(_)) => {
                    return Err(format!(
                        "`{key}` does not apply to a {name} spread (it takes {})",
                        keys.join(", ")
                    ));
                }
                _ => {}
            }
        }
        let get = |v: Option<f64>| v.unwrap_or(f64::NAN);
        let spread = match self.distribution {
            SpreadKind::Fixed => Spread::fixed(get(self.value)),
            SpreadKind::Uniform => Spread::uniform(get(self.min), get(self.max)),
            SpreadKind::Normal => Spread::normal(
                get(self.mean),
                get(self.std_dev),
                get(self.min),
                get(self.max),
            ),
        };
        spread.map_err(|e| e.to_string())
    }
}

impl UncertaintySetFile {
    /// The validated set; errors name the key and its line (`located` gives the position).
    pub(crate) fn into_set(
        self,
        plant: PlantKind,
        located: impl Fn(usize, &str) -> ScenarioError,
    ) -> Result<UncertaintySet, ScenarioError> {
        let samples = usize::try_from(*self.samples.get_ref())
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| {
                located(
                    self.samples.span().start,
                    &format!(
                        "uncertainty_set.samples must be at least 1, got {}",
                        self.samples.get_ref()
                    ),
                )
            })?;
        let seed = match &self.seed {
            None => 0,
            Some(seed) => u64::try_from(*seed.get_ref()).map_err(|_| {
                located(
                    seed.span().start,
                    &format!("uncertainty_set.seed must be >= 0, got {}", seed.get_ref()),
                )
            })?,
        };
        let mut set = UncertaintySet::new(samples, seed)?;
        if let Some(output) = self.output {
            let start = output.span().start;
            let spread = output
                .into_inner()
                .into_spread()
                .map_err(|m| located(start, &format!("uncertainty_set.output: {m}")))?;
            set = set.with_output(spread);
        }
        for (name, spread) in self.relative {
            let start = spread.span().start;
            let at = |m: &str| located(start, &format!("uncertainty_set.relative.{name}: {m}"));
            let spread = spread.into_inner().into_spread().map_err(|m| at(&m))?;
            set = set
                .with_relative_of(plant, &name, spread)
                .map_err(|e| match e {
                    ScenarioError::UnknownPlantParameter { names, .. } => at(&format!(
                        "unknown parameter `{name}`; the {} plant's parameters are: {names}",
                        plant.name()
                    )),
                    other => at(&other.to_string()),
                })?;
        }
        if let Some(disturbed) = self.disturbed {
            set = set.with_disturbance(disturbed);
        }
        Ok(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> UncertaintySet {
        UncertaintySet::new(8, 3)
            .unwrap()
            .with_output(Spread::uniform(-0.05, 0.05).unwrap())
            .with_relative("youngs_modulus", Spread::uniform(-0.1, 0.1).unwrap())
            .unwrap()
            .with_relative("thickness", Spread::normal(0.0, 0.05, -0.1, 0.1).unwrap())
            .unwrap()
            .with_relative("length", Spread::fixed(0.02).unwrap())
            .unwrap()
    }

    #[test]
    fn draws_are_pure_functions_of_seed_and_index_within_their_ranges() {
        let s = set();
        let forward: Vec<Draw> = (0..8).map(|i| s.draw(i)).collect();
        let backward: Vec<Draw> = (0..8).rev().map(|i| s.draw(i)).collect();
        assert!(forward.iter().eq(backward.iter().rev()));
        assert_ne!(forward[0], forward[1]);
        for d in &forward {
            let out = d.output.unwrap();
            assert!((-0.05..0.05).contains(&out));
            assert!((-0.1..0.1).contains(&d.relative["youngs_modulus"]));
            assert!((-0.1..=0.1).contains(&d.relative["thickness"]));
            assert_eq!(d.relative["length"], 0.02);
        }
        // Another seed, another stream; more samples leave the first ones alone.
        assert_ne!(s.clone().with_seed(4).draw(0), forward[0]);
        assert_eq!(s.clone().with_samples(100).unwrap().draw(7), forward[7]);
    }

    #[test]
    fn apply_replaces_only_named_quantities() {
        let mut base = Scenario::paper();
        base.uncertainty.relative.insert("width".to_owned(), 0.05);
        base.uncertainty.relative.insert("length".to_owned(), -0.5);
        base.uncertainty.output = 0.01;
        let s = set().with_disturbance(true);
        let sample = s.apply(2, &base);
        let d = s.draw(2);
        assert_eq!(sample.uncertainty.output, d.output.unwrap());
        assert_eq!(sample.uncertainty.relative["width"], 0.05);
        assert_eq!(sample.uncertainty.relative["length"], 0.02);
        assert!(sample.disturbed && sample.uncertainty_set.is_none());
        let no_output = UncertaintySet::new(1, 0).unwrap();
        assert_eq!(no_output.apply(0, &base).uncertainty, base.uncertainty);
    }

    #[test]
    fn spreads_validate() {
        assert!(Spread::fixed(f64::NAN).is_err());
        assert!(Spread::uniform(0.1, -0.1).is_err());
        assert!(Spread::uniform(0.0, f64::INFINITY).is_err());
        assert!(Spread::normal(0.0, 0.0, -1.0, 1.0).is_err());
        assert!(Spread::normal(0.5, 0.1, -0.1, 0.1).is_err());
        assert!(Spread::normal(0.0, 1.0, 0.0, 0.001).is_err());
        assert!(Spread::normal(0.0, 1.0, 0.0, 0.01).is_ok());
        assert!(UncertaintySet::new(0, 1).is_err());
        let u = Spread::uniform(-1.0, 0.1).unwrap();
        assert!(matches!(
            UncertaintySet::new(1, 1).unwrap().with_relative("width", u),
            Err(ScenarioError::InvalidUncertaintySet { .. })
        ));
        assert!(matches!(
            UncertaintySet::new(1, 1).unwrap().with_relative("widht", u),
            Err(ScenarioError::Plant(_))
        ));
        assert_eq!(
            Spread::normal(0.0, 1.0, -2.0, 3.0).unwrap().range(),
            (-2.0, 3.0)
        );
    }

    #[test]
    fn narrow_truncated_normal_stays_inside() {
        // Mean at the edge, interval 1/100 of σ: acceptance ≈ 0.2 %; still always inside.
        let s = UncertaintySet::new(50, 9)
            .unwrap()
            .with_output(Spread::normal(0.0, 1.0, 0.0, 0.01).unwrap());
        for i in 0..50 {
            let v = s.draw(i).output.unwrap();
            assert!((0.0..=0.01).contains(&v), "{v}");
        }
    }
}
