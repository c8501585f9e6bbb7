//! References r(t) and disturbances d(t): sums of piecewise-constant tables, pulses,
//! sinusoids and piecewise-linear tables (SPEC §4).

use serde::{Deserialize, Serialize};

use crate::ScenarioError;

/// A scalar function of time, evaluated by the simulator once per control period (the
/// reference) or at every RK4 stage (the disturbance).
///
/// The simulator is generic over it, so an implementation is inlined into the loop. A value
/// that is not finite ends the run as diverged. `value` must be a function of `t` alone: the
/// vector kernel evaluates a [`crate::ClosedLoop`]'s signals once on its grid and reuses them
/// in every later run of that loop.
pub trait Signal {
    /// The value at time `t` \[s\].
    fn value(&self, t: f64) -> f64;

    /// The times at which the signal switches on, for the "peak error after a disturbance
    /// onset" metric. Called once per run, outside the loop; the default has none.
    fn onsets(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Checks the signal before a loop runs it: [`crate::ClosedLoop::new`] calls it. The
    /// default accepts every signal; [`Waveform`] checks its tables and windows.
    ///
    /// # Errors
    /// The signal's own error, for example [`ScenarioError::InvalidWaveform`].
    fn validate(&self) -> Result<(), ScenarioError> {
        Ok(())
    }
}

/// A pulse: `value` for `start ≤ t < end` (or for every `t ≥ start` without an `end`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pulse {
    /// The height.
    pub value: f64,
    /// The switch-on time \[s\] (inclusive).
    pub start: f64,
    /// The switch-off time \[s\] (exclusive); `None` keeps the pulse on for ever.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
}

/// A windowed sinusoid `amplitude·sin(angular_frequency·t + phase)` for `start ≤ t < end`
/// (`t ≤ end` with `include_end`; every `t ≥ start` without an `end`).
///
/// The sine's argument is absolute time, as the paper's `0.02·sin t` on `[25, 50]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// The amplitude.
    pub amplitude: f64,
    /// ω \[rad/s\].
    pub angular_frequency: f64,
    /// The phase \[rad\] at t = 0.
    #[serde(default)]
    pub phase: f64,
    /// The switch-on time \[s\] (inclusive).
    #[serde(default)]
    pub start: f64,
    /// The switch-off time \[s\]; `None` keeps the sinusoid on for ever.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
    /// Whether `t = end` still belongs to the window (the paper's `25 ≤ t ≤ 50` does).
    #[serde(default)]
    pub include_end: bool,
}

/// A sum of simple components, used both for references and for disturbances.
///
/// Each list may be empty; the default is the zero signal. Evaluation walks the lists (no
/// allocation, no dynamic dispatch). Build one from its parts, from a TOML table (see
/// `scenarios/paper.toml`), or take [`Waveform::paper_reference`] /
/// [`Waveform::paper_disturbance`]; [`Waveform::validate`] checks it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waveform {
    /// A constant offset.
    #[serde(default)]
    pub offset: f64,
    /// A piecewise-constant table of `[time, value]` rows with increasing times: `value_i`
    /// on `[time_i, time_{i+1})`, the last value for ever after, 0 before the first time.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub steps: Vec<[f64; 2]>,
    /// A piecewise-linear table of `[time, value]` rows with increasing times, interpolated
    /// linearly and held constant outside the table.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub table: Vec<[f64; 2]>,
    /// Pulses.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pulses: Vec<Pulse>,
    /// Windowed sinusoids.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sinusoids: Vec<Sinusoid>,
}

impl Waveform {
    /// The paper's reference (SPEC §4), curvature in 1/m: 0.2 on [0,10), 0.5 on [10,20),
    /// 0.3 on [20,30), 0.6 on [30,40) and 0.4 from 40 s on.
    #[must_use]
    pub fn paper_reference() -> Self {
        Self {
            steps: vec![
                [0.0, 0.2],
                [10.0, 0.5],
                [20.0, 0.3],
                [30.0, 0.6],
                [40.0, 0.4],
            ],
            ..Self::default()
        }
    }

    /// The paper's disturbance of Figs. 12–13 (SPEC §4), added to ẋ: 0.2 for 12 ≤ t < 13,
    /// plus 0.02·sin t for 25 ≤ t ≤ 50.
    #[must_use]
    pub fn paper_disturbance() -> Self {
        Self {
            pulses: vec![Pulse {
                value: 0.2,
                start: 12.0,
                end: Some(13.0),
            }],
            sinusoids: vec![Sinusoid {
                amplitude: 0.02,
                angular_frequency: 1.0,
                phase: 0.0,
                start: 25.0,
                end: Some(50.0),
                include_end: true,
            }],
            ..Self::default()
        }
    }

    /// A single step of height `value` from `start` on.
    #[must_use]
    pub fn step(value: f64, start: f64) -> Self {
        Self {
            pulses: vec![Pulse {
                value,
                start,
                end: None,
            }],
            ..Self::default()
        }
    }

    /// The sum of two waveforms (their component lists concatenated).
    #[must_use]
    pub fn plus(mut self, other: Self) -> Self {
        self.offset += other.offset;
        // Two step tables do not merge into one table; keep the second as a table of its own
        // by turning it into pulses.
        for (i, row) in other.steps.iter().enumerate() {
            let end = other.steps.get(i + 1).map(|next| next[0]);
            self.pulses.push(Pulse {
                value: row[1],
                start: row[0],
                end,
            });
        }
        if self.table.is_empty() {
            self.table = other.table;
        } else if !other.table.is_empty() {
            // Piecewise-linear tables add pointwise; resample on the union of breakpoints.
            let (a, b) = (std::mem::take(&mut self.table), other.table);
            let mut times: Vec<f64> = a.iter().chain(&b).map(|r| r[0]).collect();
            times.sort_by(f64::total_cmp);
            times.dedup();
            self.table = times
                .into_iter()
                .map(|t| [t, interpolate(&a, t) + interpolate(&b, t)])
                .collect();
        }
        self.pulses.extend(other.pulses);
        self.sinusoids.extend(other.sinusoids);
        self
    }

    /// Checks that every number is finite, table times increase strictly and windows do
    /// not end before they start.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidWaveform`] naming the component and the offending value.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        finite("offset", 0, self.offset)?;
        check_table("steps", &self.steps)?;
        check_table("table", &self.table)?;
        for (i, p) in self.pulses.iter().enumerate() {
            finite("pulses.value", i, p.value)?;
            check_window("pulses", i, p.start, p.end)?;
        }
        for (i, s) in self.sinusoids.iter().enumerate() {
            finite("sinusoids.amplitude", i, s.amplitude)?;
            finite("sinusoids.angular_frequency", i, s.angular_frequency)?;
            finite("sinusoids.phase", i, s.phase)?;
            check_window("sinusoids", i, s.start, s.end)?;
        }
        Ok(())
    }
}

impl Signal for Waveform {
    /// [`Waveform::validate`].
    fn validate(&self) -> Result<(), ScenarioError> {
        Waveform::validate(self)
    }

    #[inline]
    fn value(&self, t: f64) -> f64 {
        let mut v = self.offset;
        if !self.steps.is_empty() {
            // The last row whose time is ≤ t.
            let n = self.steps.partition_point(|row| row[0] <= t);
            if let Some(row) = n.checked_sub(1).and_then(|i| self.steps.get(i)) {
                v += row[1];
            }
        }
        if !self.table.is_empty() {
            v += interpolate(&self.table, t);
        }
        for p in &self.pulses {
            if t >= p.start && p.end.is_none_or(|end| t < end) {
                v += p.value;
            }
        }
        for s in &self.sinusoids {
            let inside = t >= s.start
                && s.end
                    .is_none_or(|end| t < end || (s.include_end && t == end));
            if inside {
                v += s.amplitude * (s.angular_frequency * t + s.phase).sin();
            }
        }
        v
    }

    fn onsets(&self) -> Vec<f64> {
        let mut onsets: Vec<f64> = self
            .steps
            .iter()
            .map(|row| row[0])
            .chain(self.pulses.iter().map(|p| p.start))
            .chain(self.sinusoids.iter().map(|s| s.start))
            .collect();
        onsets.sort_by(f64::total_cmp);
        onsets.dedup();
        onsets
    }
}

/// Linear interpolation in a table with increasing times, constant outside it.
fn interpolate(table: &[[f64; 2]], t: f64) -> f64 {
    let n = table.partition_point(|row| row[0] <= t);
    match (n.checked_sub(1).and_then(|i| table.get(i)), table.get(n)) {
        (Some(lo), Some(hi)) => lo[1] + (hi[1] - lo[1]) * (t - lo[0]) / (hi[0] - lo[0]),
        (Some(last), None) => last[1],
        (None, Some(first)) => first[1],
        (None, None) => 0.0,
    }
}

fn finite(field: &'static str, index: usize, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::InvalidWaveform {
            field,
            index,
            value,
            reason: "must be finite",
        })
    }
}

fn check_table(field: &'static str, rows: &[[f64; 2]]) -> Result<(), ScenarioError> {
    let mut previous = f64::NEG_INFINITY;
    for (i, &[t, v]) in rows.iter().enumerate() {
        finite(field, i, t)?;
        finite(field, i, v)?;
        if t <= previous {
            return Err(ScenarioError::InvalidWaveform {
                field,
                index: i,
                value: t,
                reason: "times must increase strictly from row to row",
            });
        }
        previous = t;
    }
    Ok(())
}

fn check_window(
    field: &'static str,
    index: usize,
    start: f64,
    end: Option<f64>,
) -> Result<(), ScenarioError> {
    finite(field, index, start)?;
    if let Some(end) = end {
        finite(field, index, end)?;
        if end < start {
            return Err(ScenarioError::InvalidWaveform {
                field,
                index,
                value: end,
                reason: "the window ends before it starts",
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_reference_values() {
        let r = Waveform::paper_reference();
        for (t, v) in [
            (0.0, 0.2),
            (9.999, 0.2),
            (10.0, 0.5),
            (25.0, 0.3),
            (39.9, 0.6),
            (40.0, 0.4),
            (50.0, 0.4),
        ] {
            assert_eq!(r.value(t), v, "r({t})");
        }
        assert_eq!(r.value(-1.0), 0.0);
    }

    #[test]
    fn paper_disturbance_windows() {
        let d = Waveform::paper_disturbance();
        assert_eq!(d.value(11.999), 0.0);
        assert_eq!(d.value(12.0), 0.2);
        assert_eq!(d.value(12.9995), 0.2);
        assert_eq!(d.value(13.0), 0.0);
        assert_eq!(d.value(24.999), 0.0);
        assert_relative_eq!(d.value(25.0), 0.02 * 25.0_f64.sin());
        assert_relative_eq!(d.value(50.0), 0.02 * 50.0_f64.sin());
        assert_eq!(d.value(50.001), 0.0);
        assert_eq!(d.onsets(), vec![12.0, 25.0]);
    }

    #[test]
    fn tables_and_sums() {
        let lin = Waveform {
            table: vec![[1.0, 0.0], [3.0, 1.0]],
            ..Waveform::default()
        };
        assert_eq!(lin.value(0.0), 0.0);
        assert_relative_eq!(lin.value(2.0), 0.5);
        assert_eq!(lin.value(10.0), 1.0);
        let sum = Waveform::paper_reference()
            .plus(Waveform::step(0.1, 5.0))
            .plus(lin);
        assert_relative_eq!(sum.value(2.0), 0.2 + 0.5);
        assert_relative_eq!(sum.value(6.0), 0.2 + 0.1 + 1.0);
        let two_tables = Waveform::paper_reference().plus(Waveform::paper_reference());
        assert_relative_eq!(two_tables.value(15.0), 1.0);
        assert_relative_eq!(two_tables.value(45.0), 0.8);
    }

    #[test]
    fn validation_names_the_component() {
        let bad = Waveform {
            steps: vec![[0.0, 0.2], [0.0, 0.3]],
            ..Waveform::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(ScenarioError::InvalidWaveform {
                field: "steps",
                index: 1,
                ..
            })
        ));
        let nan = Waveform {
            sinusoids: vec![Sinusoid {
                amplitude: f64::NAN,
                angular_frequency: 1.0,
                phase: 0.0,
                start: 0.0,
                end: None,
                include_end: false,
            }],
            ..Waveform::default()
        };
        assert!(nan.validate().is_err());
        assert!(Waveform::paper_disturbance().validate().is_ok());
    }
}
