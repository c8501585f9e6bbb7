//! References r(t) and disturbances d(t): sums of piecewise-constant tables, pulses,
//! sinusoids and piecewise-linear tables (SPEC §4), and references defined once with their
//! derivatives ([`Trajectory`]: [`SmoothSteps`], [`Sine`], and [`Waveform`] held).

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

/// A reference whose derivatives of every order come from the same definition as its values,
/// for a law that feeds forward y_d, ẏ_d, …, y_d^{(N)}, such as [`ismc::Ismc<N>`] (Eq. 7).
///
/// Implement [`Trajectory::derivative`]; [`Trajectory::reference`] then builds the law's
/// [`ismc::Reference<N>`] from it, so the values and the derivatives the law sees cannot
/// disagree. Built in: [`SmoothSteps`] (a step table whose jumps are smoothed so that the
/// derivatives exist), [`Sine`], and [`Waveform`] with held derivatives (0 for its steps).
pub trait Trajectory: Signal {
    /// The time derivative of order `order` at time `t` \[s\]: order 0 is
    /// [`Signal::value`], order 1 the rate \[1/s\], and so on.
    fn derivative(&self, t: f64, order: usize) -> f64;

    /// The law's reference at time `t`: [y_d, ẏ_d, …, y_d^{(N−1)}] and y_d^{(N)} (the shape of
    /// [`ismc::Reference::new`]), each from [`Trajectory::derivative`].
    #[must_use]
    fn reference<const N: usize>(&self, t: f64) -> ismc::Reference<N>
    where
        Self: Sized,
    {
        let mut derivatives = [0.0; N];
        for (order, derivative) in derivatives.iter_mut().enumerate() {
            *derivative = self.derivative(t, order);
        }
        ismc::Reference::new(derivatives, self.derivative(t, N))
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
            if s.contains(t) {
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

/// The held derivatives the simulator already assumes for a waveform: the derivatives of its
/// steps, pulses and offset are 0 (between their jumps they are constant; at a jump a raw step
/// has no derivative, its rate being an impulse that no number can carry), the piecewise-linear
/// table has its slope as first derivative (at a breakpoint the slope of the segment that
/// starts there, on which [`Signal::value`] interpolates) and 0 above, and each sinusoid its
/// analytic derivatives inside its window (0 outside). Order 0 is [`Signal::value`].
///
/// So a step reference reaches the law as [`ismc::Reference::constant`] between its steps,
/// with no warning of a jump: a law that needs the reference's derivatives (an
/// [`ismc::Ismc<N>`] with N ≥ 2, or any law fed ẏ_d) should track [`SmoothSteps`] instead,
/// whose derivatives exist everywhere.
impl Trajectory for Waveform {
    fn derivative(&self, t: f64, order: usize) -> f64 {
        if order == 0 {
            return self.value(t);
        }
        let mut v = 0.0;
        if order == 1 && !self.table.is_empty() {
            v += slope(&self.table, t);
        }
        for s in &self.sinusoids {
            if s.contains(t) {
                v += sine_derivative(s.amplitude, s.angular_frequency, s.phase, t, order);
            }
        }
        v
    }
}

impl Sinusoid {
    /// Whether `t` lies in the window: `start ≤ t < end`, `t ≤ end` with `include_end`.
    fn contains(&self, t: f64) -> bool {
        t >= self.start
            && self
                .end
                .is_none_or(|end| t < end || (self.include_end && t == end))
    }
}

/// The derivative of order `order` of amplitude·sin(ω·t + φ): amplitude·ω^order·sin(ω·t + φ +
/// order·π/2), the quarter turns taken exactly (sin, cos, −sin, −cos). Order 0 is
/// amplitude·sin(ω·t + φ), the bits [`Signal::value`] adds. A zero amplitude or sine gives 0,
/// not 0·∞, when ω^order overflows.
fn sine_derivative(amplitude: f64, omega: f64, phase: f64, t: f64, order: usize) -> f64 {
    let angle = omega * t + phase;
    let turn = match order % 4 {
        0 => angle.sin(),
        1 => angle.cos(),
        2 => -angle.sin(),
        _ => -angle.cos(),
    };
    if order == 0 {
        return amplitude * turn;
    }
    if amplitude == 0.0 || turn == 0.0 {
        return 0.0;
    }
    // |ω|^order with the sign of ω^order (powi takes an i32; beyond it |ω|^order is already
    // 0, 1 or ∞).
    let magnitude = omega.abs().powi(i32::try_from(order).unwrap_or(i32::MAX));
    let power = if omega < 0.0 && order % 2 == 1 {
        -magnitude
    } else {
        magnitude
    };
    amplitude * power * turn
}

/// A step table `[time, value]` (increasing times) whose jumps are smoothed so that the
/// reference has derivatives of every order: a [`Trajectory`] for a law that feeds forward
/// ẏ_d, …, y_d^{(N)}.
///
/// Each jump from the previous level (0 before the first row, as for [`Waveform::steps`]) to
/// `value_i` **starts at `time_i` and ends at `time_i + rise`**: a step listed at t arrives at
/// t + rise, and nothing moves before t, so the smoothed reference never anticipates a step.
/// During the transition the value is previous + (value_i − previous)·S_m((t − time_i)/rise),
/// where S_m is the generalized smoothstep of degree 2m + 1, m = `smoothness`:
///
/// S_m(x) = Σ_{k=m+1}^{2m+1} C(2m+1, k)·x^k·(1 − x)^{2m+1−k},
///
/// the polynomial with S_m(0) = 0, S_m(1) = 1 and derivatives 1 … m equal to 0 at both ends, so
/// the reference is C^m: derivatives 1 … m are continuous and 0 at both ends of every
/// transition, and derivative m + 1 jumps there. For an [`ismc::Ismc<N>`], whose reference
/// includes y_d^{(N)}, choose `smoothness ≥ N`. Before its first row and after its transitions
/// the reference is exactly its levels, with every derivative exactly 0.
///
/// The derivatives are exact up to rounding, from coefficients computed once: the Bernstein
/// coefficients of S_m^{(d)} for every order d ≤ 2m + 1 (the finite differences of S_m's
/// control points 0, …, 0, 1, …, 1 times (2m+1)!/(2m+1−d)!/rise^d), evaluated by de Casteljau's
/// algorithm. The Bernstein basis is non-negative and sums to 1, so the rounding stays within
/// a few ulps of the largest coefficient, where the monomial coefficients of S_m alternate in
/// sign and grow about sixfold with each m (S_5 has 3465·x⁸, S_10 about 6·10⁷·x¹⁶), so that
/// the sum cancels. Orders above 2m + 1 are 0.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothSteps {
    steps: Vec<[f64; 2]>,
    rise: f64,
    smoothness: usize,
    /// For each order d = 0 ..= 2m + 1, the Bernstein coefficients (degree 2m + 1 − d) of
    /// d^d/dt^d S_m((t − time_i)/rise) per unit jump.
    coefficients: Vec<Vec<f64>>,
}

/// The highest degree 2m + 1 of a [`SmoothSteps`] polynomial.
const MAX_DEGREE: usize = 2 * SmoothSteps::MAX_SMOOTHNESS + 1;

impl SmoothSteps {
    /// The largest `smoothness` m accepted. A controller of relative degree N needs m ≥ N,
    /// and no law here has N near it; beyond it the (2m+1)!/(2m+1−d)! of the top derivatives
    /// nears the float range (65! ≈ 5·10⁹⁰ before the 1/rise^d) and the coefficient tables,
    /// which grow as m², only cost memory.
    pub const MAX_SMOOTHNESS: usize = 32;

    /// The step table `steps` (`[time, value]` rows, times strictly increasing, as
    /// [`Waveform::steps`]) with each jump smoothed over `rise` seconds by the smoothstep of
    /// C^`smoothness` continuity; the transition of row i occupies [time_i, time_i + rise].
    ///
    /// # Errors
    /// [`ScenarioError::InvalidWaveform`] naming the setting: `smooth_steps.smoothness` if it
    /// is not between 1 and [`SmoothSteps::MAX_SMOOTHNESS`]; `smooth_steps.rise` if it is not
    /// positive and finite; `smooth_steps.steps` with the row's index if a time or value is
    /// not finite, the times do not increase strictly, a row comes no more than `rise` after
    /// the previous one (its transition would not end before the next starts), or the jump
    /// to its value overflows.
    pub fn new(
        steps: impl Into<Vec<[f64; 2]>>,
        rise: f64,
        smoothness: usize,
    ) -> Result<Self, ScenarioError> {
        let steps = steps.into();
        check_smooth_steps(&steps, rise, smoothness)?;
        Ok(Self {
            coefficients: smoothstep_coefficients(smoothness, rise),
            steps,
            rise,
            smoothness,
        })
    }

    /// The step table, `[time, value]` rows.
    #[must_use]
    pub fn steps(&self) -> &[[f64; 2]] {
        &self.steps
    }

    /// The duration of each transition \[s\].
    #[must_use]
    pub fn rise(&self) -> f64 {
        self.rise
    }

    /// m: derivatives 1 … m vanish at both ends of every transition (degree 2m + 1).
    #[must_use]
    pub fn smoothness(&self) -> usize {
        self.smoothness
    }

    /// The derivative of order `order` at `t` (order 0: the value); NaN for a NaN `t`.
    fn evaluate(&self, t: f64, order: usize) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        // The last row whose time is ≤ t.
        let n = self.steps.partition_point(|row| row[0] <= t);
        let Some(&[start, level]) = n.checked_sub(1).and_then(|i| self.steps.get(i)) else {
            // Before the first row: 0, and so are its derivatives.
            return 0.0;
        };
        let x = (t - start) / self.rise;
        if x >= 1.0 {
            return if order == 0 { level } else { 0.0 };
        }
        let previous = n
            .checked_sub(2)
            .and_then(|i| self.steps.get(i))
            .map_or(0.0, |row| row[1]);
        let jump = level - previous;
        let shape = self
            .coefficients
            .get(order)
            .map_or(0.0, |c| bernstein(c, x));
        if order == 0 {
            previous + jump * shape
        } else {
            jump * shape
        }
    }
}

impl Signal for SmoothSteps {
    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.evaluate(t, 0)
    }

    /// The step times, where the transitions start.
    fn onsets(&self) -> Vec<f64> {
        self.steps.iter().map(|row| row[0]).collect()
    }

    /// The checks of [`SmoothSteps::new`] again.
    fn validate(&self) -> Result<(), ScenarioError> {
        check_smooth_steps(&self.steps, self.rise, self.smoothness)
    }
}

impl Trajectory for SmoothSteps {
    /// Exact up to rounding for every order; 0 above 2m + 1, and outside the transitions.
    #[inline]
    fn derivative(&self, t: f64, order: usize) -> f64 {
        self.evaluate(t, order)
    }
}

/// The checks of [`SmoothSteps::new`].
fn check_smooth_steps(
    steps: &[[f64; 2]],
    rise: f64,
    smoothness: usize,
) -> Result<(), ScenarioError> {
    let invalid = |field, index, value, reason| {
        Err(ScenarioError::InvalidWaveform {
            field,
            index,
            value,
            reason,
        })
    };
    if !(1..=SmoothSteps::MAX_SMOOTHNESS).contains(&smoothness) {
        return invalid(
            "smooth_steps.smoothness",
            0,
            smoothness as f64,
            "must be at least 1 (choose the order of the highest reference derivative the law \
             needs: N for an ismc::Ismc<N>) and at most 32 (SmoothSteps::MAX_SMOOTHNESS)",
        );
    }
    if !(rise.is_finite() && rise > 0.0) {
        return invalid(
            "smooth_steps.rise",
            0,
            rise,
            "the duration of each transition must be positive and finite (seconds)",
        );
    }
    check_table("smooth_steps.steps", steps)?;
    let mut previous: Option<[f64; 2]> = None;
    for (i, &[time, level]) in steps.iter().enumerate() {
        let (previous_level, gap) = previous.map_or((0.0, f64::INFINITY), |[t, v]| (v, time - t));
        if gap <= rise {
            return invalid(
                "smooth_steps.steps",
                i,
                time,
                "the time must come more than `rise` after the previous row's, so that each \
                 transition ends before the next starts; shorten `rise` or space the steps",
            );
        }
        if !(level - previous_level).is_finite() {
            return invalid(
                "smooth_steps.steps",
                i,
                level,
                "the jump from the previous level overflows f64; use levels of moderate size",
            );
        }
        previous = Some([time, level]);
    }
    Ok(())
}

/// For each order d = 0 ..= 2m + 1, the Bernstein coefficients of d^d/dt^d S_m((t − t₀)/rise):
/// the d-th forward differences of S_m's control points (0 for k ≤ m, 1 for k > m) times
/// (2m+1)!/(2m+1−d)!/rise^d.
fn smoothstep_coefficients(smoothness: usize, rise: f64) -> Vec<Vec<f64>> {
    let degree = 2 * smoothness + 1;
    let mut differences: Vec<f64> = (0..=degree)
        .map(|k| if k > smoothness { 1.0 } else { 0.0 })
        .collect();
    let mut orders = Vec::with_capacity(degree + 1);
    orders.push(differences.clone());
    let mut scale = 1.0;
    for order in 1..=degree {
        differences = differences.windows(2).map(|w| w[1] - w[0]).collect();
        scale *= (degree + 1 - order) as f64 / rise;
        orders.push(differences.iter().map(|c| c * scale).collect());
    }
    orders
}

/// Σ_k c_k·C(n, k)·x^k·(1 − x)^{n−k} (n = len − 1) by de Casteljau's algorithm, for
/// 0 ≤ x ≤ 1: exact at x = 0 (c_0) and x = 1 (c_n). At most `MAX_DEGREE + 1` coefficients.
fn bernstein(coefficients: &[f64], x: f64) -> f64 {
    let mut buffer = [0.0; MAX_DEGREE + 1];
    let len = coefficients.len().min(buffer.len());
    let (work, _) = buffer.split_at_mut(len);
    work.copy_from_slice(coefficients.get(..len).unwrap_or_default());
    let y = 1.0 - x;
    for level in (1..len).rev() {
        for k in 0..level {
            work[k] = y * work[k] + x * work[k + 1];
        }
    }
    work.first().copied().unwrap_or(0.0)
}

/// A sinusoidal reference offset + amplitude·sin(angular_frequency·t + phase) for every t,
/// with all its derivatives analytic: a [`Trajectory`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    offset: f64,
    amplitude: f64,
    angular_frequency: f64,
    phase: f64,
}

impl Sine {
    /// offset + amplitude·sin(angular_frequency·t + phase), ω = `angular_frequency` in
    /// rad/s and `phase` in rad.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidWaveform`] naming the first of `sine.offset`,
    /// `sine.amplitude`, `sine.angular_frequency`, `sine.phase` that is not finite.
    pub fn new(
        offset: f64,
        amplitude: f64,
        angular_frequency: f64,
        phase: f64,
    ) -> Result<Self, ScenarioError> {
        let sine = Self {
            offset,
            amplitude,
            angular_frequency,
            phase,
        };
        sine.check()?;
        Ok(sine)
    }

    /// The offset.
    #[must_use]
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// The amplitude.
    #[must_use]
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// ω \[rad/s\].
    #[must_use]
    pub fn angular_frequency(&self) -> f64 {
        self.angular_frequency
    }

    /// The phase \[rad\] at t = 0.
    #[must_use]
    pub fn phase(&self) -> f64 {
        self.phase
    }

    fn check(&self) -> Result<(), ScenarioError> {
        finite("sine.offset", 0, self.offset)?;
        finite("sine.amplitude", 0, self.amplitude)?;
        finite("sine.angular_frequency", 0, self.angular_frequency)?;
        finite("sine.phase", 0, self.phase)
    }
}

impl Signal for Sine {
    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.derivative(t, 0)
    }

    /// The checks of [`Sine::new`] again.
    fn validate(&self) -> Result<(), ScenarioError> {
        self.check()
    }
}

impl Trajectory for Sine {
    /// amplitude·ω^order·sin(ω·t + φ + order·π/2), plus the offset for order 0.
    #[inline]
    fn derivative(&self, t: f64, order: usize) -> f64 {
        let wave = sine_derivative(self.amplitude, self.angular_frequency, self.phase, t, order);
        if order == 0 { self.offset + wave } else { wave }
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

/// The slope of [`interpolate`]'s segment at `t` (the segment [t_i, t_{i+1}) that contains
/// it), 0 outside the table.
fn slope(table: &[[f64; 2]], t: f64) -> f64 {
    let n = table.partition_point(|row| row[0] <= t);
    match (n.checked_sub(1).and_then(|i| table.get(i)), table.get(n)) {
        (Some(lo), Some(hi)) => (hi[1] - lo[1]) / (hi[0] - lo[0]),
        _ => 0.0,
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
    use approx::{abs_diff_eq, assert_relative_eq};
    use proptest::prelude::*;

    /// Seeded, so a failure reproduces on every run and needs no persistence file.
    fn seeded() -> ProptestConfig {
        ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(20_230_816),
            failure_persistence: None,
            ..ProptestConfig::default()
        }
    }

    /// The central difference (f(t + h) − f(t − h))/(t + h − (t − h)) of `f` at `t`, with the
    /// step actually taken (t ± h rounded).
    fn central_difference(f: impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
        let (hi, lo) = (t + h, t - h);
        (f(hi) - f(lo)) / (hi - lo)
    }

    fn paper_smooth(rise: f64, smoothness: usize) -> SmoothSteps {
        SmoothSteps::new(Waveform::paper_reference().steps, rise, smoothness).unwrap()
    }

    proptest! {
        #![proptest_config(seeded())]

        /// Inside a transition, every derivative of a `SmoothSteps` (orders 1 … 2m + 2) is the
        /// central difference of the order below. The tolerance scales with
        /// |jump|·(2(2m+1)/rise)^d, a bound of the d-th derivative: the difference's
        /// truncation error is (h·2(2m+1)/rise)²/6 of it (under 10⁻⁶ with h = 10⁻⁴·rise),
        /// its rounding far less.
        #[test]
        fn smooth_step_derivatives_are_the_differences_of_the_order_below(
            smoothness in 1..=6_usize,
            rise in 0.05..2.0_f64,
            from in -10.0..10.0_f64,
            to in -10.0..10.0_f64,
            x in 0.01..0.99_f64,
        ) {
            let steps = SmoothSteps::new([[0.0, from], [10.0, to]], rise, smoothness).unwrap();
            let degree = 2 * smoothness + 1;
            let t = 10.0 + x * rise;
            let h = 1e-4 * rise;
            for order in 1..=degree + 1 {
                let exact = steps.derivative(t, order);
                let difference = central_difference(|t| steps.derivative(t, order - 1), t, h);
                let scale = (to - from).abs() * (2.0 * degree as f64 / rise).powi(order as i32);
                prop_assert!(
                    abs_diff_eq!(difference, exact, epsilon = 1e-5 * scale + 1e-12),
                    "order {}: difference {} vs exact {}", order, difference, exact
                );
            }
            prop_assert_eq!(steps.derivative(t, degree + 1), 0.0);
            prop_assert_eq!(steps.derivative(t, 0).to_bits(), steps.value(t).to_bits());
        }

        /// The derivatives of a `Sine` are the central differences of the order below, with a
        /// tolerance of (|A| + |offset| + 1)·max(|ω|, 1)^d·10⁻⁶ (h = 10⁻⁴/max(|ω|, 1)).
        #[test]
        fn sine_derivatives_are_the_differences_of_the_order_below(
            offset in -10.0..10.0_f64,
            amplitude in -10.0..10.0_f64,
            omega in -20.0..20.0_f64,
            phase in -4.0..4.0_f64,
            t in -10.0..10.0_f64,
        ) {
            let sine = Sine::new(offset, amplitude, omega, phase).unwrap();
            let rate = omega.abs().max(1.0);
            let h = 1e-4 / rate;
            for order in 1..=6 {
                let exact = sine.derivative(t, order);
                let difference = central_difference(|t| sine.derivative(t, order - 1), t, h);
                let scale = (amplitude.abs() + offset.abs() + 1.0) * rate.powi(order as i32);
                prop_assert!(
                    abs_diff_eq!(difference, exact, epsilon = 1e-6 * scale),
                    "order {}: difference {} vs exact {}", order, difference, exact
                );
            }
        }

        /// A waveform's held derivatives: the sinusoid's inside its window and the table's
        /// slope are the central differences of the order below, away from breakpoints and
        /// window edges; the steps and pulses add nothing.
        #[test]
        fn waveform_derivatives_are_the_differences_of_the_order_below(
            amplitude in -1.0..1.0_f64,
            omega in 0.1..5.0_f64,
            t in 0.1..9.9_f64,
        ) {
            let waveform = Waveform {
                offset: 0.3,
                steps: vec![[-5.0, 1.0], [20.0, 2.0]],
                table: vec![[0.0, 0.0], [10.0, 4.0]],
                pulses: vec![Pulse { value: 0.5, start: -1.0, end: None }],
                sinusoids: vec![Sinusoid {
                    amplitude,
                    angular_frequency: omega,
                    phase: 0.2,
                    start: 0.0,
                    end: Some(10.0),
                    include_end: false,
                }],
            };
            let h = 1e-5;
            for order in 1..=4 {
                let exact = waveform.derivative(t, order);
                let difference = central_difference(|t| waveform.derivative(t, order - 1), t, h);
                let scale = (amplitude.abs() + 5.0) * omega.max(1.0).powi(order as i32);
                prop_assert!(
                    abs_diff_eq!(difference, exact, epsilon = 1e-6 * scale),
                    "order {}: difference {} vs exact {}", order, difference, exact
                );
            }
        }
    }

    #[test]
    fn smooth_steps_reach_each_level_after_its_rise_and_hold_it_exactly() {
        let levels = Waveform::paper_reference().steps;
        for smoothness in [1, 2, 3, 7] {
            let smooth = paper_smooth(0.5, smoothness);
            assert_eq!(smooth.value(-1.0), 0.0);
            assert_eq!(smooth.value(f64::NEG_INFINITY), 0.0);
            assert!(smooth.value(f64::NAN).is_nan());
            let mut previous = 0.0;
            for (i, &[time, level]) in levels.iter().enumerate() {
                // Nothing moves before the step time, the transition starts there ...
                assert_eq!(smooth.value(time), previous, "row {i}");
                let middle = smooth.value(time + 0.25);
                assert!(middle > previous.min(level) && middle < previous.max(level));
                // ... by symmetry S_m(1/2) = 1/2 ...
                assert_relative_eq!(middle, 0.5 * (previous + level), max_relative = 1e-14);
                // ... and the level is exact from time + rise until the next step.
                let next = levels.get(i + 1).map_or(time + 10.0, |row| row[0]);
                for t in [
                    time + 0.5,
                    time + 0.500_001,
                    0.5 * (time + 0.5 + next),
                    next - 1e-9,
                ] {
                    assert_eq!(smooth.value(t), level, "r({t})");
                    for order in 1..=2 * smoothness + 2 {
                        assert_eq!(smooth.derivative(t, order), 0.0, "order {order} at {t}");
                    }
                }
                previous = level;
            }
            assert_eq!(smooth.value(f64::INFINITY), 0.4);
            assert_eq!(smooth.onsets(), vec![0.0, 10.0, 20.0, 30.0, 40.0]);
            assert_eq!(Signal::validate(&smooth), Ok(()));
            assert_eq!(
                (smooth.steps(), smooth.rise(), smooth.smoothness()),
                (&levels[..], 0.5, smoothness)
            );
        }
    }

    /// Derivatives 1 … m are exactly 0 at both ends of a transition (C^m), and m + 1 is not;
    /// the polynomial is exactly 0 and 1 there, and its orders above 2m + 1 are 0.
    #[test]
    fn smooth_step_derivatives_1_to_m_vanish_at_both_transition_ends() {
        for smoothness in 1..=SmoothSteps::MAX_SMOOTHNESS {
            let smooth = paper_smooth(0.5, smoothness);
            let degree = 2 * smoothness + 1;
            assert_eq!(smooth.coefficients.len(), degree + 1);
            // The polynomial itself, per unit jump, at x = 0 and x = 1.
            let shape = |x: f64, order: usize| bernstein(&smooth.coefficients[order], x);
            assert_eq!((shape(0.0, 0), shape(1.0, 0)), (0.0, 1.0));
            for order in 1..=smoothness {
                assert_eq!(shape(0.0, order), 0.0, "m = {smoothness}, order {order}");
                assert_eq!(shape(1.0, order), 0.0, "m = {smoothness}, order {order}");
                // The same through the signal: at the step time (x = 0) and after the rise.
                assert_eq!(smooth.derivative(10.0, order), 0.0);
                assert_eq!(smooth.derivative(10.5, order), 0.0);
            }
            assert!(shape(0.0, smoothness + 1) != 0.0);
            assert!(shape(1.0, smoothness + 1) != 0.0);
            assert_eq!(smooth.derivative(10.2, degree + 1), 0.0);
        }
        // S_1(x) = 3x² − 2x³ (the classic smoothstep) with rise 0.5 on the jump 0.2 → 0.5.
        let s1 = paper_smooth(0.5, 1);
        for x in [0.1, 0.3, 0.5, 0.8] {
            let t = 10.0 + 0.5 * x;
            let jump = 0.5 - 0.2;
            assert_relative_eq!(
                s1.value(t),
                0.2 + jump * (3.0 * x * x - 2.0 * x * x * x),
                max_relative = 1e-14
            );
            assert_relative_eq!(
                s1.derivative(t, 1),
                jump * (6.0 * x - 6.0 * x * x) / 0.5,
                max_relative = 1e-12
            );
            assert_relative_eq!(
                s1.derivative(t, 2),
                jump * (6.0 - 12.0 * x) / 0.25,
                max_relative = 1e-12,
                epsilon = 1e-12
            );
            assert_relative_eq!(
                s1.derivative(t, 3),
                jump * -12.0 / 0.125,
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn references_are_built_from_the_derivatives() {
        let smooth = paper_smooth(0.5, 3);
        let t = 10.2;
        let r = smooth.reference::<3>(t);
        assert_eq!(
            r,
            ismc::Reference::new(
                [
                    smooth.value(t),
                    smooth.derivative(t, 1),
                    smooth.derivative(t, 2)
                ],
                smooth.derivative(t, 3)
            )
        );
        // A raw step table is held: the law sees `Reference::constant` between and at steps.
        let steps = Waveform::paper_reference();
        for t in [0.0, 5.0, 10.0, 45.0] {
            assert_eq!(
                steps.reference::<2>(t),
                ismc::Reference::constant(steps.value(t))
            );
        }
        let sine = Sine::new(0.1, 2.0, 3.0, 0.5).unwrap();
        assert_eq!(sine.reference::<1>(0.7).derivatives, [sine.value(0.7)]);
        assert_eq!(
            sine.reference::<1>(0.7).top_derivative,
            sine.derivative(0.7, 1)
        );
    }

    #[test]
    fn sine_derivatives_are_the_closed_forms() {
        let (offset, a, w, phi) = (0.3, 1.7, 2.5, 0.4);
        let sine = Sine::new(offset, a, w, phi).unwrap();
        assert_eq!(
            (
                sine.offset(),
                sine.amplitude(),
                sine.angular_frequency(),
                sine.phase()
            ),
            (offset, a, w, phi)
        );
        for t in [-3.0, 0.0, 0.25, 7.5] {
            let theta = w * t + phi;
            assert_eq!(sine.value(t), offset + a * theta.sin());
            assert_relative_eq!(
                sine.derivative(t, 1),
                a * w * theta.cos(),
                max_relative = 1e-14
            );
            assert_relative_eq!(
                sine.derivative(t, 2),
                -a * w * w * theta.sin(),
                max_relative = 1e-14
            );
            assert_relative_eq!(
                sine.derivative(t, 3),
                -a * w.powi(3) * theta.cos(),
                max_relative = 1e-14
            );
            assert_relative_eq!(
                sine.derivative(t, 4),
                a * w.powi(4) * theta.sin(),
                max_relative = 1e-14
            );
            assert_relative_eq!(
                sine.derivative(t, 9),
                a * w.powi(9) * theta.cos(),
                max_relative = 1e-13
            );
        }
        // A negative ω: odd orders change sign. A zero amplitude, or ω^order overflowing
        // against a zero sine, gives 0, not NaN.
        let negative = Sine::new(0.0, 1.0, -2.0, 0.0).unwrap();
        assert_relative_eq!(negative.derivative(1.0, 1), -2.0 * (-2.0_f64).cos());
        assert_relative_eq!(negative.derivative(1.0, 2), -4.0 * (-2.0_f64).sin());
        assert_eq!(
            Sine::new(0.0, 0.0, 1e10, 0.0).unwrap().derivative(1.0, 40),
            0.0
        );
        assert_eq!(
            Sine::new(0.0, 1.0, 1e10, 0.0).unwrap().derivative(0.0, 40),
            0.0
        );
        assert_eq!(
            Sine::new(0.0, 1.0, 0.0, 0.5).unwrap().derivative(3.0, 1),
            0.0
        );
        assert_eq!(Signal::validate(&sine), Ok(()));
        assert!(sine.onsets().is_empty());
    }

    #[test]
    fn waveform_derivatives_are_held() {
        // Steps and pulses: derivatives 0 everywhere, at their jumps too.
        let r = Waveform::paper_reference().plus(Waveform::step(0.1, 5.0));
        for t in [-1.0, 0.0, 5.0, 10.0, 12.5, 40.0] {
            assert_eq!(r.derivative(t, 0).to_bits(), r.value(t).to_bits());
            for order in 1..=4 {
                assert_eq!(r.derivative(t, order), 0.0);
            }
        }
        // The disturbance's sinusoid inside its window, 0 outside; its pulse adds nothing.
        let d = Waveform::paper_disturbance();
        assert_relative_eq!(d.derivative(30.0, 1), 0.02 * 30.0_f64.cos());
        assert_relative_eq!(d.derivative(50.0, 2), -0.02 * 50.0_f64.sin());
        assert_eq!(d.derivative(12.5, 1), 0.0);
        assert_eq!(d.derivative(50.5, 1), 0.0);
        // The table's slope, on the segment that starts at a breakpoint; 0 above order 1.
        let lin = Waveform {
            table: vec![[1.0, 0.0], [3.0, 1.0], [4.0, -1.0]],
            ..Waveform::default()
        };
        for (t, slope) in [
            (0.0, 0.0),
            (1.0, 0.5),
            (2.0, 0.5),
            (3.0, -2.0),
            (3.5, -2.0),
            (4.0, 0.0),
        ] {
            assert_eq!(lin.derivative(t, 1), slope, "t = {t}");
            assert_eq!(lin.derivative(t, 2), 0.0);
        }
    }

    #[test]
    fn invalid_trajectories_are_refused() {
        let steps = Waveform::paper_reference().steps;
        let refused =
            |result: Result<SmoothSteps, ScenarioError>, field: &str, index: usize| match result {
                Err(ScenarioError::InvalidWaveform {
                    field: f, index: i, ..
                }) => {
                    assert_eq!((f, i), (field, index));
                }
                other => panic!("expected {field}[{index}] to be refused, got {other:?}"),
            };
        for smoothness in [0, SmoothSteps::MAX_SMOOTHNESS + 1, usize::MAX] {
            refused(
                SmoothSteps::new(steps.clone(), 0.5, smoothness),
                "smooth_steps.smoothness",
                0,
            );
        }
        for rise in [0.0, -0.5, f64::NAN, f64::INFINITY] {
            refused(
                SmoothSteps::new(steps.clone(), rise, 2),
                "smooth_steps.rise",
                0,
            );
        }
        // A rise as long as a gap, or longer: the transitions would overlap.
        refused(
            SmoothSteps::new(steps.clone(), 10.0, 2),
            "smooth_steps.steps",
            1,
        );
        refused(
            SmoothSteps::new([[0.0, 0.2], [10.0, 0.5], [10.5, 0.3]], 0.5, 2),
            "smooth_steps.steps",
            2,
        );
        assert!(SmoothSteps::new([[0.0, 0.2], [10.0, 0.5], [10.5, 0.3]], 0.499, 2).is_ok());
        // Times that do not increase, non-finite rows, and a jump that overflows.
        refused(
            SmoothSteps::new([[0.0, 0.2], [-1.0, 0.5]], 0.5, 2),
            "smooth_steps.steps",
            1,
        );
        refused(
            SmoothSteps::new([[0.0, 0.2], [1.0, f64::NAN]], 0.5, 2),
            "smooth_steps.steps",
            1,
        );
        refused(
            SmoothSteps::new([[f64::INFINITY, 0.2]], 0.5, 2),
            "smooth_steps.steps",
            0,
        );
        refused(
            SmoothSteps::new([[0.0, -1e308], [1.0, 1e308]], 0.5, 2),
            "smooth_steps.steps",
            1,
        );
        // The message of the smoothness bound quotes the constant.
        let message = SmoothSteps::new(steps.clone(), 0.5, 0)
            .unwrap_err()
            .to_string();
        assert!(
            message.contains(&SmoothSteps::MAX_SMOOTHNESS.to_string()),
            "{message}"
        );
        // An empty table is the zero signal.
        let empty = SmoothSteps::new(Vec::new(), 0.5, 2).unwrap();
        assert_eq!((empty.value(3.0), empty.derivative(3.0, 1)), (0.0, 0.0));
        // Sine: each parameter finite.
        for (args, field) in [
            ([f64::NAN, 1.0, 1.0, 0.0], "sine.offset"),
            ([0.0, f64::INFINITY, 1.0, 0.0], "sine.amplitude"),
            ([0.0, 1.0, f64::NEG_INFINITY, 0.0], "sine.angular_frequency"),
            ([0.0, 1.0, 1.0, f64::NAN], "sine.phase"),
        ] {
            match Sine::new(args[0], args[1], args[2], args[3]) {
                Err(ScenarioError::InvalidWaveform { field: f, .. }) => assert_eq!(f, field),
                other => panic!("expected {field} to be refused, got {other:?}"),
            }
        }
    }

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
