//! Monte Carlo evaluation of a controller over an [`UncertaintySet`]: per-sample records, their
//! summary (completion rate, percentiles of ISE, peak |u| and control total variation, the
//! worst sample), shards of a set and the merge of their records.
//!
//! Every sample is a pure function of the set's `(seed, index)` and of the scenario, the
//! samples run in parallel over fixed chunks of consecutive indices, and the summary is
//! computed serially in index order: a run gives the same bits on any number of threads, and
//! merging the shards of a set gives exactly the summary of the unsharded run.

use std::collections::BTreeMap;
use std::ops::Range;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{Experiment, Outcome, Run, Scenario, ScenarioError, UncertaintySet};

/// The cost a diverged (or abandoned) sample contributes to a robust objective and to the
/// ranking of the worst sample: this penalty plus the ISE it accumulated before it stopped.
///
/// 100 is about eleven times the ISE of an output stuck at 0 over the paper's 50 s reference
/// (Σ rᵢ²·10 s = 9.0), so every diverged sample ranks above every completed one on the
/// paper's scenario, while the cost stays finite and the swarm can still rank bad candidates.
pub const DIVERGED_PENALTY: f64 = 100.0;

/// The fixed number of consecutive samples a parallel task evaluates.
pub(crate) const CHUNK: usize = 4;

/// How a sample's run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SampleOutcome {
    /// All control periods simulated.
    Completed,
    /// The state left the domain or a signal turned non-finite ([`Outcome::Diverged`]).
    Diverged,
    /// Stopped by an early-stop cutoff (not used by the Monte Carlo runs themselves).
    Abandoned,
}

/// One sample of a Monte Carlo run: which plant it was and how the controller did on it.
/// One line of a shard's JSONL file, with the run's [`RunInfo`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleRecord {
    /// The sample's index in the set.
    pub index: usize,
    /// Δ of Eq. (19) in this sample's plant.
    pub output: f64,
    /// The relative Table 1 errors of this sample's plant (the scenario's own included).
    pub relative: BTreeMap<String, f64>,
    /// Whether the disturbance of SPEC §4 was on.
    pub disturbed: bool,
    /// How the run ended.
    pub outcome: SampleOutcome,
    /// When it stopped \[s\], if it did not complete.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_at: Option<f64>,
    /// Why it stopped, if it diverged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// ISE over the simulated periods.
    pub ise: f64,
    /// IAE over the simulated periods.
    pub iae: f64,
    /// max |u_k| \[V\].
    pub peak_control: f64,
    /// Σ |u_k − u_{k−1}| \[V\].
    pub control_variation: f64,
    /// Control periods simulated.
    pub periods: usize,
}

impl SampleRecord {
    /// The sample's cost in a robust objective: its ISE if it completed, otherwise
    /// [`DIVERGED_PENALTY`] + the ISE it accumulated.
    #[must_use]
    pub fn cost(&self) -> f64 {
        match self.outcome {
            SampleOutcome::Completed => self.ise,
            SampleOutcome::Diverged | SampleOutcome::Abandoned => DIVERGED_PENALTY + self.ise,
        }
    }

    /// The `scenarios simulate` options that rerun this sample on the set's scenario file:
    /// `--output-uncertainty Δ --relative-error NAME=VALUE … [--disturbed]`, numbers in
    /// shortest round-trip form (exact).
    #[must_use]
    pub fn simulate_options(&self) -> String {
        let mut options = format!("--output-uncertainty {}", self.output);
        for (name, value) in &self.relative {
            options.push_str(&format!(" --relative-error {name}={value}"));
        }
        if self.disturbed {
            options.push_str(" --disturbed");
        }
        options
    }
}

/// What identifies a Monte Carlo run: the parts of different runs must not be merged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// A 64-bit FNV-1a hash (hex) of the scenario, the controller with its gains and the set.
    pub fingerprint: String,
    /// The controller's name.
    pub controller: String,
    /// Its gains.
    pub gains: Vec<f64>,
    /// The set's seed.
    pub seed: u64,
    /// The set's number of samples.
    pub samples: usize,
}

/// A record line of a shard file: the run and one sample.
#[derive(Serialize, Deserialize)]
struct RecordLine {
    #[serde(flatten)]
    run: RunInfo,
    #[serde(flatten)]
    sample: SampleRecord,
}

/// Percentiles and extremes of one metric over the completed samples.
///
/// Percentiles interpolate linearly between order statistics ([`quantile`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// The largest value.
    pub worst: f64,
    /// The mean (summed in index order).
    pub mean: f64,
}

impl Stats {
    /// The statistics of `values`, `None` if empty.
    #[must_use]
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        Some(Self {
            p5: quantile(&sorted, 0.05)?,
            p50: quantile(&sorted, 0.5)?,
            p95: quantile(&sorted, 0.95)?,
            worst: *sorted.last()?,
            mean: values.iter().sum::<f64>() / values.len() as f64,
        })
    }
}

/// The `q`-quantile of ascending `sorted` values, interpolating linearly between the order
/// statistics at h = (n − 1)·q (the "type 7" definition, numpy's default): `None` if the slice
/// is empty or `q` is not in [0, 1].
#[must_use]
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if !(0.0..=1.0).contains(&q) {
        return None;
    }
    let last = sorted.len().checked_sub(1)?;
    let h = last as f64 * q;
    // 0 <= h <= last, so the floor is a valid index.
    let lo = h.floor() as usize;
    let x_lo = *sorted.get(lo)?;
    let x_hi = sorted.get(lo + 1).copied().unwrap_or(x_lo);
    let frac = h - lo as f64;
    Some(if frac == 0.0 {
        x_lo
    } else {
        x_lo + frac * (x_hi - x_lo)
    })
}

/// The summary of a whole Monte Carlo run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloSummary {
    /// The run.
    #[serde(flatten)]
    pub run: RunInfo,
    /// How many samples completed.
    pub completed: usize,
    /// completed / samples.
    pub completion_rate: f64,
    /// ISE over the completed samples (`None` if none completed).
    pub ise: Option<Stats>,
    /// Peak |u| over the completed samples \[V\].
    pub peak_control: Option<Stats>,
    /// Control total variation over the completed samples \[V\].
    pub control_variation: Option<Stats>,
    /// The sample with the highest [`SampleRecord::cost`] (lowest index on ties).
    pub worst: SampleRecord,
    /// `scenarios simulate` options that rerun the worst sample
    /// ([`SampleRecord::simulate_options`]).
    pub worst_rerun: String,
}

impl MonteCarloSummary {
    /// Summarizes the records of all samples `0 … run.samples − 1`, given in any order.
    ///
    /// # Errors
    /// [`ScenarioError::Records`] if an index is missing, repeated or out of range.
    pub fn new(run: RunInfo, records: &[SampleRecord]) -> Result<Self, ScenarioError> {
        let mut ordered: Vec<Option<&SampleRecord>> = vec![None; run.samples];
        let mut repeated = Vec::new();
        for r in records {
            let slot = ordered.get_mut(r.index).ok_or_else(|| {
                records_error(format!(
                    "sample index {} is out of range (the set has {} samples)",
                    r.index, run.samples
                ))
            })?;
            if slot.replace(r).is_some() {
                repeated.push(r.index);
            }
        }
        if !repeated.is_empty() {
            repeated.sort_unstable();
            repeated.dedup();
            return Err(records_error(format!(
                "sample{} {} appear{} twice or more; are shards overlapping? merge each shard once",
                if repeated.len() == 1 { "" } else { "s" },
                index_list(&repeated),
                if repeated.len() == 1 { "s" } else { "" },
            )));
        }
        let missing: Vec<usize> = ordered
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.is_none().then_some(i))
            .collect();
        if !missing.is_empty() {
            return Err(records_error(format!(
                "sample{} {} {} missing ({} of {} present); merge all shards, or finish an \
                 interrupted shard by rerunning its montecarlo command",
                if missing.len() == 1 { "" } else { "s" },
                index_list(&missing),
                if missing.len() == 1 { "is" } else { "are" },
                records.len(),
                run.samples
            )));
        }
        let ordered: Vec<&SampleRecord> = ordered.into_iter().flatten().collect();
        let completed: Vec<&SampleRecord> = ordered
            .iter()
            .copied()
            .filter(|r| r.outcome == SampleOutcome::Completed)
            .collect();
        let stats = |f: fn(&SampleRecord) -> f64| {
            Stats::of(&completed.iter().map(|r| f(r)).collect::<Vec<_>>())
        };
        let mut worst = ordered
            .first()
            .copied()
            .ok_or_else(|| records_error("no samples".to_owned()))?;
        for r in &ordered {
            if r.cost() > worst.cost() {
                worst = r;
            }
        }
        Ok(Self {
            completed: completed.len(),
            completion_rate: completed.len() as f64 / run.samples as f64,
            ise: stats(|r| r.ise),
            peak_control: stats(|r| r.peak_control),
            control_variation: stats(|r| r.control_variation),
            worst_rerun: worst.simulate_options(),
            worst: worst.clone(),
            run,
        })
    }

    /// Merges the record lines of shard files (JSONL, one [`SampleRecord`] with its
    /// [`RunInfo`] per line; blank lines are skipped) into the summary of the whole run.
    /// `parts` gives each file's name and text.
    ///
    /// # Errors
    /// [`ScenarioError::Records`] for a line that does not parse, lines of different runs, or
    /// samples missing or repeated.
    pub fn merge<'a>(
        parts: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<Self, ScenarioError> {
        let mut run: Option<(RunInfo, String)> = None;
        let mut records = Vec::new();
        for (name, text) in parts {
            for (n, line) in text.lines().enumerate() {
                if line.trim().is_empty() {
                    continue;
                }
                let at = format!("{name}:{}", n + 1);
                let parsed: RecordLine = serde_json::from_str(line)
                    .map_err(|e| records_error(format!("{at}: not a sample record: {e}")))?;
                match &run {
                    None => run = Some((parsed.run, at)),
                    Some((first, first_at)) if *first != parsed.run => {
                        return Err(records_error(format!(
                            "{at} belongs to another run than {first_at} (fingerprint {} vs \
                             {}); merge only the shards of one montecarlo command",
                            parsed.run.fingerprint, first.fingerprint
                        )));
                    }
                    Some(_) => {}
                }
                records.push(parsed.sample);
            }
        }
        let (run, _) = run.ok_or_else(|| records_error("no sample records to merge".into()))?;
        Self::new(run, &records)
    }
}

/// Sorted indices as ranges, `3, 5-9, 12`, at most eight of them.
fn index_list(sorted: &[usize]) -> String {
    let mut ranges: Vec<(usize, usize)> = Vec::new();
    for &i in sorted {
        match ranges.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => ranges.push((i, i)),
        }
    }
    let mut parts: Vec<String> = ranges
        .iter()
        .take(8)
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    if ranges.len() > 8 {
        parts.push(format!("… ({} in all)", sorted.len()));
    }
    parts.join(", ")
}

/// The records of `run` already in a record file's `text` (named `name` in errors), to resume
/// an interrupted run: every complete line (ended by a newline) must be a record of `run`; an
/// unterminated last line (the write a kill interrupted) is discarded. Returns the records and
/// the length in bytes of the complete lines, where appending resumes.
///
/// # Errors
/// [`ScenarioError::Records`] for a complete line that does not parse, a record of another run,
/// or a sample that appears twice.
pub fn parse_records(
    run: &RunInfo,
    name: &str,
    text: &str,
) -> Result<(Vec<SampleRecord>, usize), ScenarioError> {
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut records: Vec<SampleRecord> = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for (n, line) in text[..complete].lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let at = format!("{name}:{}", n + 1);
        let parsed: RecordLine = serde_json::from_str(line).map_err(|e| {
            records_error(format!(
                "{at}: not a sample record ({e}); delete the file to start over"
            ))
        })?;
        if parsed.run != *run {
            return Err(records_error(format!(
                "{at} is a record of another run (fingerprint {}, this run {}); use another \
                 --out or delete the file",
                parsed.run.fingerprint, run.fingerprint
            )));
        }
        if !seen.insert(parsed.sample.index) {
            return Err(records_error(format!(
                "{at}: sample {} appears twice; delete the file to start over",
                parsed.sample.index
            )));
        }
        records.push(parsed.sample);
    }
    Ok((records, complete))
}

fn records_error(message: String) -> ScenarioError {
    ScenarioError::Records { message }
}

/// The JSONL line of one record of `run` (no trailing newline).
///
/// # Errors
/// [`ScenarioError::Records`] if the record does not serialize (a non-finite number).
pub fn record_line(run: &RunInfo, record: &SampleRecord) -> Result<String, ScenarioError> {
    let line = RecordLine {
        run: run.clone(),
        sample: record.clone(),
    };
    serde_json::to_string(&line).map_err(|e| records_error(e.to_string()))
}

/// Shard `index` of `count` (0-based): the contiguous slice
/// `index·n/count … (index + 1)·n/count` of a set of `n` samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// A validated shard.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidShard`] unless `count >= 1` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, ScenarioError> {
        if count == 0 || index >= count {
            return Err(ScenarioError::InvalidShard { index, count });
        }
        Ok(Self { index, count })
    }

    /// The sample indices of this shard of `samples` samples. The shards of one count
    /// partition `0 … samples − 1`.
    #[must_use]
    pub fn range(&self, samples: usize) -> Range<usize> {
        // u128: no overflow for any usize.
        let at = |i: usize| (i as u128 * samples as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `I/N`, 0-based: `0/3`, `1/3`, `2/3`.
    fn from_str(s: &str) -> Result<Self, String> {
        let parse = |v: &str| v.trim().parse::<usize>().ok();
        let (i, n) = s
            .split_once('/')
            .and_then(|(i, n)| Some((parse(i)?, parse(n)?)))
            .ok_or_else(|| format!("expected I/N with 0 <= I < N (e.g. 0/4), got `{s}`"))?;
        Self::new(i, n).map_err(|e| e.to_string())
    }
}

/// Where a Monte Carlo run's samples come from: sample `index` run and recorded, a pure
/// function of the index (so the run gives the same bits on any number of threads and its
/// shards merge exactly).
pub trait SampleSource: Send + Sync {
    /// How many samples the set has.
    fn count(&self) -> usize;

    /// Runs sample `index` and records it.
    ///
    /// # Errors
    /// A sample that cannot be built or run.
    fn sample(&self, index: usize) -> Result<SampleRecord, ScenarioError>;
}

/// A scenario's controller and gains over an [`UncertaintySet`]: the samples of
/// [`MonteCarlo::new`].
#[derive(Debug, Clone)]
pub struct ScenarioSamples {
    scenario: Scenario,
    set: UncertaintySet,
}

impl ScenarioSamples {
    /// The scenario of sample `index`: the set's draw applied to this run's scenario.
    pub(crate) fn sample_scenario(&self, index: usize) -> Scenario {
        self.set.apply(index, &self.scenario)
    }
}

impl SampleSource for ScenarioSamples {
    fn count(&self) -> usize {
        self.set.samples()
    }

    fn sample(&self, index: usize) -> Result<SampleRecord, ScenarioError> {
        let scenario = self.sample_scenario(index);
        let run = scenario.evaluate(&scenario.controller.gains, None)?;
        Ok(MonteCarlo::record(index, scenario, run))
    }
}

/// Fixed gains over a family of [`Experiment`]s (a user's [`crate::Setup::family`]): the
/// samples of [`MonteCarlo::over`]. A record carries the sample's index and run; its IPMC
/// fields (`output`, `relative`, `disturbed`) are 0, empty and false.
#[derive(Debug, Clone)]
pub struct Family<E> {
    samples: Vec<E>,
    gains: Vec<f64>,
}

impl<E: Experiment> SampleSource for Family<E> {
    fn count(&self) -> usize {
        self.samples.len()
    }

    fn sample(&self, index: usize) -> Result<SampleRecord, ScenarioError> {
        let experiment = self.samples.get(index).ok_or_else(|| {
            records_error(format!(
                "sample {index} is outside the family of {} samples",
                self.samples.len()
            ))
        })?;
        let run = experiment.run_one(&self.gains, None)?;
        Ok(record_of(index, 0.0, BTreeMap::new(), false, run))
    }
}

/// A controller with fixed gains over a set of sample plants: the scenario's over an
/// [`UncertaintySet`] ([`MonteCarlo::new`]) or any experiment's over a family
/// ([`MonteCarlo::over`]).
#[derive(Debug, Clone)]
pub struct MonteCarlo<S = ScenarioSamples> {
    source: S,
    run: RunInfo,
}

impl MonteCarlo {
    /// Evaluates `scenario`'s controller and gains over `set` (the scenario's own
    /// `uncertainty_set` is ignored).
    ///
    /// # Errors
    /// As [`Scenario::validate`].
    pub fn new(scenario: &Scenario, set: &UncertaintySet) -> Result<Self, ScenarioError> {
        let mut scenario = scenario.clone();
        scenario.uncertainty_set = None;
        scenario.validate()?;
        if set.output().is_some() {
            // A plant without the output uncertainty ΔN (the pendulum) refuses the set here,
            // not at its first sample.
            let mut probe = scenario.clone();
            probe.uncertainty.output = f64::MIN_POSITIVE;
            probe.validate()?;
        }
        let run = RunInfo {
            fingerprint: format!("{:016x}", fnv1a(&format!("{scenario:?}|{set:?}"))),
            controller: scenario.controller.kind.name().to_owned(),
            gains: scenario.controller.gains.clone(),
            seed: set.seed(),
            samples: set.samples(),
        };
        Ok(Self {
            source: ScenarioSamples {
                scenario,
                set: set.clone(),
            },
            run,
        })
    }

    /// The set.
    #[must_use]
    pub fn set(&self) -> &UncertaintySet {
        &self.source.set
    }

    /// The scenario of sample `index`: the set's draw applied to this run's scenario.
    pub(crate) fn sample_scenario(&self, index: usize) -> Scenario {
        self.source.sample_scenario(index)
    }

    /// The record of sample `index`, whose scenario is `scenario`, from its run.
    pub(crate) fn record(index: usize, scenario: Scenario, run: Run) -> SampleRecord {
        record_of(
            index,
            scenario.uncertainty.output,
            scenario.uncertainty.relative,
            scenario.disturbed,
            run,
        )
    }
}

impl<E: Experiment + std::fmt::Debug> MonteCarlo<Family<E>> {
    /// Evaluates `gains` over `samples`, a family of experiments drawn from `(seed, index)`
    /// ([`crate::Setup::family`]); `controller` names the controller in the run's
    /// [`RunInfo`]. The fingerprint hashes the samples' `Debug` text and the gains, so shards
    /// of two different families are never merged.
    ///
    /// # Errors
    /// [`ScenarioError::Records`] for an empty family.
    pub fn over(
        samples: Vec<E>,
        gains: &[f64],
        seed: u64,
        controller: &str,
    ) -> Result<Self, ScenarioError> {
        if samples.is_empty() {
            return Err(records_error(
                "a Monte Carlo family needs at least one sample".into(),
            ));
        }
        let run = RunInfo {
            fingerprint: format!("{:016x}", fnv1a(&format!("{samples:?}|{gains:?}"))),
            controller: controller.to_owned(),
            gains: gains.to_vec(),
            seed,
            samples: samples.len(),
        };
        Ok(Self {
            source: Family {
                samples,
                gains: gains.to_vec(),
            },
            run,
        })
    }
}

impl<S: SampleSource> MonteCarlo<S> {
    /// The run's identity.
    #[must_use]
    pub fn run_info(&self) -> &RunInfo {
        &self.run
    }

    /// Runs sample `index`.
    ///
    /// # Errors
    /// A sample plant that does not build (e.g. derived constants out of range).
    pub fn sample(&self, index: usize) -> Result<SampleRecord, ScenarioError> {
        self.source.sample(index)
    }

    /// Runs the samples `indices` in parallel (fixed chunks of consecutive indices on the
    /// current rayon pool) and returns their records in index order.
    ///
    /// # Errors
    /// The first failing sample's error (in index order).
    pub fn run(&self, indices: Range<usize>) -> Result<Vec<SampleRecord>, ScenarioError> {
        let indices: Vec<usize> = indices.collect();
        let chunks: Vec<Result<Vec<SampleRecord>, ScenarioError>> = indices
            .par_chunks(CHUNK)
            .map(|chunk| chunk.iter().map(|&i| self.sample(i)).collect())
            .collect();
        let mut records = Vec::with_capacity(indices.len());
        for chunk in chunks {
            records.extend(chunk?);
        }
        Ok(records)
    }

    /// Runs the samples `indices` in parallel (fixed chunks of consecutive entries on the
    /// current rayon pool), handing each record to `sink` as soon as it is computed, in no fixed
    /// order (a caller that needs index order sorts; the records themselves are those of
    /// [`MonteCarlo::run`]). A failing chunk stops at its first error; the other chunks go on.
    /// With [`record_line`] and [`parse_records`] this is a checkpoint: append each line to a
    /// file, and on a restart run only the indices it lacks.
    ///
    /// # Errors
    /// The first error (a sample's or `sink`'s) in the order of `indices`' chunks.
    pub fn run_each<F>(&self, indices: &[usize], sink: F) -> Result<(), ScenarioError>
    where
        F: Fn(&SampleRecord) -> Result<(), ScenarioError> + Sync,
    {
        let chunks: Vec<Result<(), ScenarioError>> = indices
            .par_chunks(CHUNK)
            .map(|chunk| {
                chunk
                    .iter()
                    .try_for_each(|&i| self.sample(i).and_then(|record| sink(&record)))
            })
            .collect();
        chunks.into_iter().collect()
    }

    /// Runs every sample and summarizes them.
    ///
    /// # Errors
    /// As [`MonteCarlo::run`].
    pub fn run_all(&self) -> Result<(Vec<SampleRecord>, MonteCarloSummary), ScenarioError> {
        let records = self.run(0..self.source.count())?;
        let summary = MonteCarloSummary::new(self.run.clone(), &records)?;
        Ok((records, summary))
    }
}

/// The record of sample `index` with its draw (Δ, relative errors, disturbance) and its run.
fn record_of(
    index: usize,
    output: f64,
    relative: BTreeMap<String, f64>,
    disturbed: bool,
    run: Run,
) -> SampleRecord {
    let (outcome, stopped_at, reason) = match run.outcome {
        Outcome::Completed => (SampleOutcome::Completed, None, None),
        Outcome::Diverged { t, reason } => {
            (SampleOutcome::Diverged, Some(t), Some(reason.to_string()))
        }
        Outcome::Abandoned { t, .. } => (SampleOutcome::Abandoned, Some(t), None),
    };
    let m = run.metrics;
    SampleRecord {
        index,
        output,
        relative,
        disturbed,
        outcome,
        stopped_at,
        reason,
        ise: m.ise,
        iae: m.iae,
        peak_control: m.peak_control,
        control_variation: m.control_variation,
        periods: m.periods,
    }
}

/// 64-bit FNV-1a.
pub(crate) fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_samples() {
        for samples in [0, 1, 7, 32] {
            for count in 1..=5 {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard::new(index, count).unwrap().range(samples);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, samples);
            }
        }
        assert_eq!(
            "1/3".parse::<Shard>(),
            Shard::new(1, 3).map_err(|_| String::new())
        );
        for bad in ["3/3", "0/0", "1", "a/2", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert!(Shard::new(2, 2).is_err());
    }

    #[test]
    fn quantile_edges() {
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[1.0], 0.95), Some(1.0));
        assert_eq!(quantile(&[1.0, 2.0], 1.5), None);
        assert_eq!(quantile(&[1.0, 3.0], 0.25), Some(1.5));
        assert_eq!(quantile(&[1.0, 3.0], 1.0), Some(3.0));
        assert_eq!(Stats::of(&[]), None);
    }

    #[test]
    fn fnv1a_reference_values() {
        assert_eq!(fnv1a(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a("a"), 0xaf63_dc4c_8601_ec8c);
    }
}
