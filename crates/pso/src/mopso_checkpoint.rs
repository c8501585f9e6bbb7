//! Serialization of a multi-objective run's [`MopsoState`] and of its [`MopsoConfig`] (the
//! `serde` feature): checkpoint and resume, bit-identical.
//!
//! As for the single-objective state (`checkpoint.rs`), floats are stored as IEEE-754 bit
//! patterns and random streams as word positions, and deserialization validates lengths,
//! bounds, the consistency of violations with constraint values and the archive's mutual
//! non-domination: corruption is a typed error ([`PsoError::InvalidCheckpoint`] inside the
//! format's error), never a panic.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::archive::{Archive, dominates};
use crate::checkpoint::{bits, floats, invalid};
use crate::mopso::SOLVER_STREAM;
use crate::solver::violation;
use crate::stream::Stream;
use crate::{Config, MopsoConfig, MopsoState, PsoError};

/// The version of the state format; bumped on any change of [`StateData`].
const FORMAT: u32 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigData {
    config: Config,
    archive_size: usize,
}

impl Serialize for MopsoConfig {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        ConfigData {
            config: self.config.clone(),
            archive_size: self.archive_size,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for MopsoConfig {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<MopsoConfig, D::Error> {
        let data = ConfigData::deserialize(deserializer)?;
        MopsoConfig::new(data.config, data.archive_size).map_err(D::Error::custom)
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateData {
    format: u32,
    config: MopsoConfig,
    objective_count: usize,
    constraint_count: usize,
    generation: usize,
    positions: Vec<u64>,
    velocities: Vec<u64>,
    /// Each particle's offset in its stream, in 32-bit words.
    stream_positions: Vec<u128>,
    /// The solver stream's offset.
    solver_stream_position: u128,
    best_positions: Vec<u64>,
    best_objectives: Vec<u64>,
    best_constraints: Vec<u64>,
    best_violation: Vec<u64>,
    archive_positions: Vec<u64>,
    archive_objectives: Vec<u64>,
    archive_constraints: Vec<u64>,
    archive_violations: Vec<u64>,
    evaluations: usize,
    failed: usize,
}

impl From<&MopsoState> for StateData {
    fn from(s: &MopsoState) -> Self {
        StateData {
            format: FORMAT,
            config: s.config.clone(),
            objective_count: s.objective_count,
            constraint_count: s.constraint_count,
            generation: s.generation,
            positions: bits(&s.positions),
            velocities: bits(&s.velocities),
            stream_positions: s.rngs.iter().map(Stream::word_pos).collect(),
            solver_stream_position: s.solver_rng.word_pos(),
            best_positions: bits(&s.best_positions),
            best_objectives: bits(&s.best_objectives),
            best_constraints: bits(&s.best_constraints),
            best_violation: bits(&s.best_violation),
            archive_positions: bits(&s.archive.positions),
            archive_objectives: bits(&s.archive.objectives),
            archive_constraints: bits(&s.archive.constraints),
            archive_violations: bits(&s.archive.violations),
            evaluations: s.evaluations,
            failed: s.failed,
        }
    }
}

/// `n · width`, or an error if it overflows the memory a buffer of floats can have.
fn size(n: usize, width: usize, what: &str) -> Result<usize, PsoError> {
    n.checked_mul(width)
        .filter(|&n| n <= isize::MAX as usize / std::mem::size_of::<f64>())
        .ok_or_else(|| invalid(format!("{width} {what} per solution")))
}

/// Checks the lengths of every buffer.
fn check_lengths(d: &StateData) -> Result<(), PsoError> {
    let c = &d.config.config;
    let (m, l, mo, k) = (
        c.swarm_size,
        c.dimension(),
        d.objective_count,
        d.constraint_count,
    );
    if mo == 0 {
        return Err(invalid("0 objectives"));
    }
    let n = d.archive_violations.len();
    if n > d.config.archive_size {
        return Err(invalid(format!(
            "{n} archive members for an archive of {}",
            d.config.archive_size
        )));
    }
    let lengths = [
        ("positions", d.positions.len(), size(m, l, "coordinates")?),
        ("velocities", d.velocities.len(), size(m, l, "coordinates")?),
        ("stream positions", d.stream_positions.len(), m),
        ("personal best positions", d.best_positions.len(), m * l),
        (
            "personal best objectives",
            d.best_objectives.len(),
            size(m, mo, "objectives")?,
        ),
        (
            "personal best constraints",
            d.best_constraints.len(),
            size(m, k, "constraints")?,
        ),
        ("personal best violations", d.best_violation.len(), m),
        (
            "archive positions",
            d.archive_positions.len(),
            size(n, l, "coordinates")?,
        ),
        (
            "archive objectives",
            d.archive_objectives.len(),
            size(n, mo, "objectives")?,
        ),
        (
            "archive constraints",
            d.archive_constraints.len(),
            size(n, k, "constraints")?,
        ),
    ];
    for (name, found, expected) in lengths {
        if found != expected {
            return Err(invalid(format!("{found} {name} ({expected} expected)")));
        }
    }
    Ok(())
}

/// Whether `violation` is the one of the constraint values `g` (any value when a personal best
/// is still empty: violation `+∞`, objectives `+∞`, constraints NaN).
fn consistent(g: &[f64], v: f64, f: &[f64], k: usize, empty_allowed: bool) -> bool {
    let empty =
        v == f64::INFINITY && f.iter().all(|f| *f == f64::INFINITY) && g.iter().all(|g| g.is_nan());
    if empty_allowed && empty {
        return true;
    }
    if f.iter().chain(g).any(|x| x.is_nan()) {
        return false;
    }
    if k == 0 {
        v == 0.0
    } else {
        violation(g).to_bits() == v.to_bits()
    }
}

/// Checks the bounds, the velocities, the violations and the archive's non-domination.
fn check_values(d: &StateData, archive: &Archive, state: &Parts) -> Result<(), PsoError> {
    let c = &d.config.config;
    let (l, mo, k) = (c.dimension(), d.objective_count, d.constraint_count);
    let in_bounds = |x: &[f64]| {
        x.chunks_exact(l.max(1)).all(|x| {
            x.iter()
                .zip(c.lower.iter().zip(&c.upper))
                .all(|(x, (lo, hi))| lo <= x && x <= hi)
        })
    };
    if !in_bounds(&state.positions)
        || !in_bounds(&state.best_positions)
        || !in_bounds(&archive.positions)
    {
        return Err(invalid("a position lies outside the bounds or is NaN"));
    }
    let within = state.velocities.chunks_exact(l.max(1)).all(|v| {
        v.iter()
            .zip(&c.velocity_max)
            .all(|(v, v_max)| v.abs() <= *v_max)
    });
    if !within {
        return Err(invalid("a velocity exceeds v_max or is NaN"));
    }
    for (i, &v) in state.best_violation.iter().enumerate() {
        let f = state
            .best_objectives
            .get(i * mo..(i + 1) * mo)
            .unwrap_or_default();
        let g = state
            .best_constraints
            .get(i * k..(i + 1) * k)
            .unwrap_or_default();
        if !consistent(g, v, f, k, true) {
            return Err(invalid(format!(
                "personal best {i} has a NaN or a violation that does not match its constraints"
            )));
        }
    }
    for i in 0..archive.len() {
        let (f, v) = (archive.objectives_of(i), archive.violations[i]);
        if !consistent(archive.constraints_of(i), v, f, k, false) {
            return Err(invalid(format!(
                "archive member {i} has a NaN or a violation that does not match its constraints"
            )));
        }
        for j in 0..archive.len() {
            let (other, w) = (archive.objectives_of(j), archive.violations[j]);
            if j != i && (dominates(other, w, f, v) || (j < i && other == f && w == v)) {
                return Err(invalid(format!(
                    "archive member {i} is dominated by or equal to member {j}"
                )));
            }
        }
    }
    Ok(())
}

/// The swarm's floats, decoded.
struct Parts {
    positions: Vec<f64>,
    velocities: Vec<f64>,
    best_positions: Vec<f64>,
    best_objectives: Vec<f64>,
    best_constraints: Vec<f64>,
    best_violation: Vec<f64>,
}

impl TryFrom<StateData> for MopsoState {
    type Error = PsoError;

    fn try_from(d: StateData) -> Result<MopsoState, PsoError> {
        if d.format != FORMAT {
            return Err(invalid(format!(
                "format {} (this version of pso reads format {FORMAT})",
                d.format
            )));
        }
        check_lengths(&d)?;
        let c = &d.config.config;
        let (m, l) = (c.swarm_size, c.dimension());
        let mut archive = Archive::new(
            d.config.archive_size,
            l,
            d.objective_count,
            d.constraint_count,
        );
        archive.positions = floats(&d.archive_positions);
        archive.objectives = floats(&d.archive_objectives);
        archive.constraints = floats(&d.archive_constraints);
        archive.violations = floats(&d.archive_violations);
        let parts = Parts {
            positions: floats(&d.positions),
            velocities: floats(&d.velocities),
            best_positions: floats(&d.best_positions),
            best_objectives: floats(&d.best_objectives),
            best_constraints: floats(&d.best_constraints),
            best_violation: floats(&d.best_violation),
        };
        check_values(&d, &archive, &parts)?;
        if d.generation > c.max_generations {
            return Err(invalid(format!(
                "generation {} with G_max = {}",
                d.generation, c.max_generations
            )));
        }
        let evaluations = d.generation.checked_add(1).and_then(|g| g.checked_mul(m));
        if evaluations != Some(d.evaluations) || d.failed > d.evaluations {
            return Err(invalid(format!(
                "{} evaluations ({} failed) after generation {} of {m} particles",
                d.evaluations, d.failed, d.generation
            )));
        }
        let seed = c.seed;
        let rngs = d
            .stream_positions
            .iter()
            .enumerate()
            .map(|(i, &word)| Stream::new(seed, i as u64, word))
            .collect();
        Ok(MopsoState {
            objective_count: d.objective_count,
            constraint_count: d.constraint_count,
            generation: d.generation,
            positions: parts.positions,
            velocities: parts.velocities,
            rngs,
            solver_rng: Stream::new(seed, SOLVER_STREAM, d.solver_stream_position),
            best_positions: parts.best_positions,
            best_objectives: parts.best_objectives,
            best_constraints: parts.best_constraints,
            best_violation: parts.best_violation,
            archive,
            evaluations: d.evaluations,
            failed: d.failed,
            work: None,
            config: d.config,
        })
    }
}

impl Serialize for MopsoState {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        StateData::from(self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for MopsoState {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<MopsoState, D::Error> {
        MopsoState::try_from(StateData::deserialize(deserializer)?).map_err(D::Error::custom)
    }
}
