//! Serialization of a run's [`State`] and of its [`Config`] (the `serde` feature): checkpoint
//! and resume, bit-identical.
//!
//! Both go through private mirror structs whose floats are IEEE-754 bit patterns (`u64`), so
//! any serde format restores them exactly, `±∞` included. Deserialization validates: a
//! configuration through [`ConfigBuilder::build`], a state by its lengths, ranges and the
//! consistency of its bests, so that a deserialized value always satisfies the invariants the
//! solver relies on, and corruption is a typed error ([`PsoError::InvalidCheckpoint`] inside
//! the format's error), never a panic.

use std::sync::Arc;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::solver::{Ranking, StallMemory};
use crate::stream::Stream;
use crate::{
    Boundary, Config, ConfigBuilder, EpsilonLevel, Inertia, InertiaSchedule, Parallelism, PsoError,
    State, StopReason,
};

/// The version of the state format; bumped on any change of [`StateData`].
const FORMAT: u32 = 1;

/// The bit patterns of `values` (floats are stored exactly; also the MOPSO checkpoint's).
pub(crate) fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// The floats of the bit patterns `values`.
pub(crate) fn floats(values: &[u64]) -> Vec<f64> {
    values.iter().map(|&v| f64::from_bits(v)).collect()
}

/// [`PsoError::InvalidCheckpoint`] with `reason`.
pub(crate) fn invalid(reason: impl Into<String>) -> PsoError {
    PsoError::InvalidCheckpoint {
        reason: reason.into(),
    }
}

/// A schedule restored from a checkpoint: the weights a custom schedule returned at
/// `G = 0 ..= G_max`, which are the only ones a run asks for.
#[derive(Debug)]
struct Tabulated {
    range: (f64, f64),
    weights: Vec<f64>,
}

impl InertiaSchedule for Tabulated {
    fn weight(&self, generation: usize, _max_generations: usize) -> f64 {
        self.weights.get(generation).copied().unwrap_or(f64::NAN)
    }
    fn range(&self) -> (f64, f64) {
        self.range
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
enum InertiaData {
    Linear {
        max: u64,
        min: u64,
    },
    Constant(u64),
    /// A custom schedule, by its range and its weights at `G = 0 ..= G_max`.
    Table {
        min: u64,
        max: u64,
        weights: Vec<u64>,
    },
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StallData {
    generations: usize,
    tolerance: u64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EpsilonData {
    theta: u64,
    exponent: u64,
    fraction: u64,
}

/// The constraint settings, each written only when it is not the default, so a configuration
/// without them serializes as before they existed and older data still loads.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigData {
    lower: Vec<u64>,
    upper: Vec<u64>,
    velocity_max: Vec<u64>,
    swarm_size: usize,
    max_generations: usize,
    individual_acceleration: u64,
    social_acceleration: u64,
    inertia: InertiaData,
    boundary: Boundary,
    seed: u64,
    batch_size: usize,
    /// Written only when not [`Parallelism::Auto`], and `Auto` when absent: the configuration of
    /// an `Auto` run serializes as before the setting existed, and older data still loads. It
    /// does not change the run, so it is no part of the checkpoint's identity.
    #[serde(default, skip_serializing_if = "is_auto")]
    parallelism: Parallelism,
    early_abandon: bool,
    target_fitness: Option<u64>,
    stall: Option<StallData>,
    #[serde(default, skip_serializing_if = "is_false")]
    violation_scaling: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    epsilon_level: Option<EpsilonData>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    equality_tolerance: Option<u64>,
    #[serde(default, skip_serializing_if = "is_zero")]
    polish: usize,
}

fn is_false(value: &bool) -> bool {
    !*value
}

fn is_zero(value: &usize) -> bool {
    *value == 0
}

/// Whether `parallelism` is the default, left out of the serialized configuration.
fn is_auto(parallelism: &Parallelism) -> bool {
    *parallelism == Parallelism::Auto
}

impl From<&Config> for ConfigData {
    fn from(c: &Config) -> Self {
        let inertia = match &c.inertia {
            Inertia::Linear { max, min } => InertiaData::Linear {
                max: max.to_bits(),
                min: min.to_bits(),
            },
            Inertia::Constant(w) => InertiaData::Constant(w.to_bits()),
            Inertia::Custom(schedule) => {
                let (min, max) = schedule.range();
                InertiaData::Table {
                    min: min.to_bits(),
                    max: max.to_bits(),
                    weights: (0..=c.max_generations)
                        .map(|g| schedule.weight(g, c.max_generations).to_bits())
                        .collect(),
                }
            }
        };
        ConfigData {
            lower: bits(&c.lower),
            upper: bits(&c.upper),
            velocity_max: bits(&c.velocity_max),
            swarm_size: c.swarm_size,
            max_generations: c.max_generations,
            individual_acceleration: c.individual_acceleration.to_bits(),
            social_acceleration: c.social_acceleration.to_bits(),
            inertia,
            boundary: c.boundary,
            seed: c.seed,
            batch_size: c.batch_size,
            parallelism: c.parallelism,
            early_abandon: c.early_abandon,
            target_fitness: c.target_fitness.map(f64::to_bits),
            stall: c.stall.map(|s| StallData {
                generations: s.generations,
                tolerance: s.tolerance.to_bits(),
            }),
            violation_scaling: c.violation_scaling,
            epsilon_level: c.epsilon.map(|e| EpsilonData {
                theta: e.theta.to_bits(),
                exponent: e.exponent.to_bits(),
                fraction: e.fraction.to_bits(),
            }),
            equality_tolerance: (c.equality_tolerance.to_bits()
                != Config::EQUALITY_TOLERANCE.to_bits())
            .then_some(c.equality_tolerance.to_bits()),
            polish: c.polish,
        }
    }
}

impl TryFrom<ConfigData> for Config {
    type Error = PsoError;

    fn try_from(d: ConfigData) -> Result<Config, PsoError> {
        if d.lower.len() != d.upper.len() {
            return Err(invalid(format!(
                "{} lower bounds but {} upper bounds",
                d.lower.len(),
                d.upper.len()
            )));
        }
        let inertia = match d.inertia {
            InertiaData::Linear { max, min } => Inertia::Linear {
                max: f64::from_bits(max),
                min: f64::from_bits(min),
            },
            InertiaData::Constant(w) => Inertia::Constant(f64::from_bits(w)),
            InertiaData::Table { min, max, weights } => {
                if Some(weights.len()) != d.max_generations.checked_add(1) {
                    return Err(invalid(format!(
                        "the inertia table has {} weights for G_max = {}",
                        weights.len(),
                        d.max_generations
                    )));
                }
                Inertia::Custom(Arc::new(Tabulated {
                    range: (f64::from_bits(min), f64::from_bits(max)),
                    weights: floats(&weights),
                }))
            }
        };
        let mut builder: ConfigBuilder =
            Config::builder(floats(&d.lower).into_iter().zip(floats(&d.upper)))
                .velocity_max(floats(&d.velocity_max))
                .swarm_size(d.swarm_size)
                .max_generations(d.max_generations)
                .individual_acceleration(f64::from_bits(d.individual_acceleration))
                .social_acceleration(f64::from_bits(d.social_acceleration))
                .inertia(inertia)
                .boundary(d.boundary)
                .seed(d.seed)
                .batch_size(d.batch_size)
                .parallelism(d.parallelism)
                .early_abandon(d.early_abandon);
        if let Some(target) = d.target_fitness {
            builder = builder.target_fitness(f64::from_bits(target));
        }
        if let Some(stall) = d.stall {
            builder = builder.stall(stall.generations, f64::from_bits(stall.tolerance));
        }
        if let Some(e) = d.epsilon_level {
            builder = builder.epsilon_level(EpsilonLevel {
                theta: f64::from_bits(e.theta),
                exponent: f64::from_bits(e.exponent),
                fraction: f64::from_bits(e.fraction),
            });
        }
        if let Some(tolerance) = d.equality_tolerance {
            builder = builder.equality_tolerance(f64::from_bits(tolerance));
        }
        builder
            .violation_scaling(d.violation_scaling)
            .polish(d.polish)
            .build()
    }
}

impl Serialize for Config {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        ConfigData::from(self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Config {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Config, D::Error> {
        Config::try_from(ConfigData::deserialize(deserializer)?).map_err(D::Error::custom)
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateData {
    format: u32,
    config: Config,
    constraint_count: usize,
    generation: usize,
    positions: Vec<u64>,
    velocities: Vec<u64>,
    /// Each particle's offset in its stream, in 32-bit words (`ChaCha8Rng::get_word_pos`).
    stream_positions: Vec<u128>,
    best_positions: Vec<u64>,
    best_fitness: Vec<u64>,
    best_violation: Vec<u64>,
    best_constraints: Vec<u64>,
    global_index: usize,
    evaluations: usize,
    failed: usize,
    abandoned: usize,
    stall_reference_violation: u64,
    stall_reference_fitness: u64,
    stall_count: usize,
    stop: Option<StopReason>,
    /// The violation scales (absent: none), the equality count, `ε(0)` and the polish's
    /// evaluations, each absent when it has its default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    violation_scales: Vec<u64>,
    #[serde(default, skip_serializing_if = "is_zero")]
    equality_count: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    epsilon0: Option<u64>,
    #[serde(default, skip_serializing_if = "is_zero")]
    polish_evaluations: usize,
}

impl From<&State> for StateData {
    fn from(s: &State) -> Self {
        StateData {
            format: FORMAT,
            config: s.config.clone(),
            constraint_count: s.constraint_count,
            generation: s.generation,
            positions: bits(&s.positions),
            velocities: bits(&s.velocities),
            stream_positions: s.rngs.iter().map(Stream::word_pos).collect(),
            best_positions: bits(&s.best_positions),
            best_fitness: bits(&s.best_fitness),
            best_violation: bits(&s.best_violation),
            best_constraints: bits(&s.best_constraints),
            global_index: s.global_index,
            evaluations: s.evaluations,
            failed: s.failed,
            abandoned: s.abandoned,
            stall_reference_violation: s.stall.reference_violation.to_bits(),
            stall_reference_fitness: s.stall.reference_fitness.to_bits(),
            stall_count: s.stall.count,
            stop: s.stop,
            violation_scales: bits(&s.ranking.scales),
            equality_count: s.ranking.equalities,
            epsilon0: (s.epsilon0 != 0.0).then_some(s.epsilon0.to_bits()),
            polish_evaluations: s.polish_evaluations,
        }
    }
}

impl TryFrom<StateData> for State {
    type Error = PsoError;

    fn try_from(d: StateData) -> Result<State, PsoError> {
        if d.format != FORMAT {
            return Err(invalid(format!(
                "format {} (this version of pso reads format {FORMAT})",
                d.format
            )));
        }
        let config = d.config;
        let (m, l, k) = (config.swarm_size, config.dimension(), d.constraint_count);
        let values = m.checked_mul(k.max(1));
        if values.is_none_or(|n| n > isize::MAX as usize / std::mem::size_of::<f64>()) {
            return Err(invalid(format!("{k} constraints per particle")));
        }
        let lengths = [
            ("positions", d.positions.len(), m * l),
            ("velocities", d.velocities.len(), m * l),
            ("stream positions", d.stream_positions.len(), m),
            ("personal best positions", d.best_positions.len(), m * l),
            ("personal best costs", d.best_fitness.len(), m),
            ("personal best violations", d.best_violation.len(), m),
            ("personal best constraints", d.best_constraints.len(), m * k),
        ];
        for (name, found, expected) in lengths {
            if found != expected {
                return Err(invalid(format!(
                    "{found} {name} for {m} particles ({expected} expected)"
                )));
            }
        }
        let positions = floats(&d.positions);
        let velocities = floats(&d.velocities);
        let best_positions = floats(&d.best_positions);
        let in_bounds = |x: &[f64]| {
            x.chunks_exact(l.max(1)).all(|x| {
                x.iter()
                    .zip(config.lower.iter().zip(&config.upper))
                    .all(|(x, (lo, hi))| lo <= x && x <= hi)
            })
        };
        if !in_bounds(&positions) || !in_bounds(&best_positions) {
            return Err(invalid("a position lies outside the bounds or is NaN"));
        }
        let within_velocity_bounds = velocities.chunks_exact(l.max(1)).all(|v| {
            v.iter()
                .zip(&config.velocity_max)
                .all(|(v, v_max)| v.abs() <= *v_max)
        });
        if !within_velocity_bounds {
            return Err(invalid("a velocity exceeds v_max or is NaN"));
        }
        let best_fitness = floats(&d.best_fitness);
        let best_violation = floats(&d.best_violation);
        if best_fitness.iter().any(|f| f.is_nan())
            || best_violation.iter().any(|v| v.is_nan() || *v < 0.0)
            || (k == 0 && best_violation.iter().any(|v| *v != 0.0))
        {
            return Err(invalid(
                "a personal best has a NaN cost or an invalid violation",
            ));
        }
        let scales = floats(&d.violation_scales);
        if !(scales.is_empty() || scales.len() == k)
            || scales.iter().any(|s| !(s.is_finite() && *s > 0.0))
            || d.equality_count > k
            || (!scales.is_empty() && !config.violation_scaling)
        {
            return Err(invalid(format!(
                "{} violation scales and {} equalities for {k} constraints",
                scales.len(),
                d.equality_count
            )));
        }
        let ranking = Ranking {
            scales,
            equalities: d.equality_count,
            tolerance: config.equality_tolerance,
        };
        let epsilon0 = d.epsilon0.map_or(0.0, f64::from_bits);
        if !(epsilon0.is_finite() && epsilon0 >= 0.0)
            || (epsilon0 != 0.0 && config.epsilon.is_none())
        {
            return Err(invalid(format!("ε(0) = {epsilon0}")));
        }
        let best_constraints = floats(&d.best_constraints);
        if k > 0 {
            for ((g, v), f) in best_constraints
                .chunks_exact(k)
                .zip(&best_violation)
                .zip(&best_fitness)
            {
                let empty = v.is_infinite() && f.is_infinite() && g.iter().all(|g| g.is_nan());
                if !empty && ranking.violation(g).to_bits() != v.to_bits() {
                    return Err(invalid(
                        "a personal best's violation does not match its constraint values",
                    ));
                }
            }
        }
        let epsilon = config.epsilon.map_or(0.0, |level| {
            level.level(epsilon0, d.generation, config.max_generations)
        });
        let global_index = State::global_best(&best_fitness, &best_violation, epsilon);
        if d.global_index != global_index {
            return Err(invalid(format!(
                "the global best is particle {} but the personal bests make it particle \
                 {global_index}",
                d.global_index
            )));
        }
        if d.generation > config.max_generations
            || (d.stop.is_none() && d.generation == config.max_generations)
        {
            return Err(invalid(format!(
                "generation {} with G_max = {} and stop {:?}",
                d.generation, config.max_generations, d.stop
            )));
        }
        if d.polish_evaluations > config.polish || (d.polish_evaluations > 0 && d.stop.is_none()) {
            return Err(invalid(format!(
                "{} polish evaluations with a polish budget of {} and stop {:?}",
                d.polish_evaluations, config.polish, d.stop
            )));
        }
        let evaluations = d
            .generation
            .checked_add(1)
            .and_then(|g| g.checked_mul(m))
            .and_then(|n| n.checked_add(d.polish_evaluations));
        if evaluations != Some(d.evaluations)
            || d.failed
                .checked_add(d.abandoned)
                .is_none_or(|n| n > d.evaluations)
        {
            return Err(invalid(format!(
                "{} evaluations ({} failed, {} abandoned) after generation {} of {m} particles",
                d.evaluations, d.failed, d.abandoned, d.generation
            )));
        }
        if config.stall.is_some_and(|s| d.stall_count >= s.generations) && d.stop.is_none() {
            return Err(invalid(
                "the stall count has reached its limit but the run goes on",
            ));
        }
        let rngs = d
            .stream_positions
            .iter()
            .enumerate()
            .map(|(i, &word)| Stream::new(config.seed, i as u64, word))
            .collect();
        Ok(State {
            constraint_count: k,
            generation: d.generation,
            positions,
            velocities,
            rngs,
            best_positions,
            best_fitness,
            best_violation,
            best_constraints,
            ranking,
            epsilon0,
            polish_evaluations: d.polish_evaluations,
            global_index,
            evaluations: d.evaluations,
            failed: d.failed,
            abandoned: d.abandoned,
            stall: StallMemory {
                reference_violation: f64::from_bits(d.stall_reference_violation),
                reference_fitness: f64::from_bits(d.stall_reference_fitness),
                count: d.stall_count,
            },
            stop: d.stop,
            config,
            work: None,
        })
    }
}

impl Serialize for State {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        StateData::from(self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for State {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<State, D::Error> {
        State::try_from(StateData::deserialize(deserializer)?).map_err(D::Error::custom)
    }
}
