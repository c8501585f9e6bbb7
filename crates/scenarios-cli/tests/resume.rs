//! Checkpoint and resume: a tuning saved after any generation and resumed ends with the
//! uninterrupted result (in the library and through the `scenarios` binary killed with SIGKILL
//! at seeded moments), a killed Monte Carlo shard ends with the same file byte for byte, and a
//! corrupted, truncated or foreign checkpoint is one line on stderr with exit code 2.

use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use scenarios::{
    Checkpoints, ControllerConfig, ControllerKind, Objective, RobustSettings, Scenario,
    ScenarioError, TuneCheckpoint, TuneResult, TuneSettings, tune, tune_robust,
    tune_robust_with_checkpoints, tune_with_checkpoints,
};

use crate::cli::assert_success;
use crate::{ROBUST_TOML, scratch, scratch_file};

fn without_wall_time(mut result: TuneResult) -> TuneResult {
    result.wall_seconds = 0.0;
    result
}

fn short_scenario(horizon: f64) -> Scenario {
    let mut scenario = Scenario::paper();
    scenario.simulation.horizon = horizon;
    scenario
}

#[test]
fn library_tuning_resumed_after_any_generation_equals_the_uninterrupted_run() {
    let scenario = short_scenario(1.0);
    let controller = ControllerConfig::new(ControllerKind::IsmcRrcf, Vec::new());
    let settings = TuneSettings {
        particles: 6,
        generations: 7,
        seed: 5,
        ..TuneSettings::default()
    };
    let full = without_wall_time(tune(&scenario, &controller, &settings, &mut ()).unwrap());
    let run = |scenario: &Scenario, settings: &TuneSettings, checkpoints: Checkpoints<'_>| {
        tune_with_checkpoints(scenario, &controller, settings, &mut (), checkpoints)
    };
    // Every generation's checkpoint, as the text a file would hold.
    let mut saved: Vec<String> = Vec::new();
    let mut keep = |c: &TuneCheckpoint| {
        saved.push(c.to_json()?);
        Ok(())
    };
    let checkpointed = run(
        &scenario,
        &settings,
        Checkpoints::new(NonZeroUsize::MIN, &mut keep),
    )
    .unwrap();
    assert_eq!(without_wall_time(checkpointed), full);
    assert_eq!(saved.len(), settings.generations + 1);
    for k in [0, 1, 3, 6, 7] {
        let checkpoint = TuneCheckpoint::from_json(&saved[k]).unwrap();
        assert_eq!(checkpoint.generation(), k);
        assert_eq!(checkpoint.finished(), k == settings.generations);
        let mut later = Vec::new();
        let mut count = |c: &TuneCheckpoint| {
            later.push(c.generation());
            Ok(())
        };
        let every = NonZeroUsize::new(2).unwrap();
        let resumed = run(
            &scenario,
            &settings,
            Checkpoints::new(every, &mut count).resume_from(checkpoint),
        )
        .unwrap();
        assert_eq!(
            without_wall_time(resumed),
            full,
            "resumed after generation {k}"
        );
        // Every second generation and the last one.
        let expected: Vec<usize> = (k + 1..=settings.generations)
            .filter(|g| g % 2 == 0 || *g == settings.generations)
            .collect();
        assert_eq!(later, expected);
    }
    // A checkpoint of another seed or another scenario is refused, naming what differs.
    let checkpoint = TuneCheckpoint::from_json(&saved[3]).unwrap();
    let other_seed = TuneSettings {
        seed: 6,
        ..settings
    };
    let mut ignore = |_: &TuneCheckpoint| Ok(());
    let refused = run(
        &scenario,
        &other_seed,
        Checkpoints::new(NonZeroUsize::MIN, &mut ignore).resume_from(checkpoint.clone()),
    );
    assert!(
        matches!(
            refused,
            Err(ScenarioError::CheckpointMismatch { field: "seed", .. })
        ),
        "{refused:?}"
    );
    let mut ignore = |_: &TuneCheckpoint| Ok(());
    let refused = run(
        &short_scenario(1.5),
        &settings,
        Checkpoints::new(NonZeroUsize::MIN, &mut ignore).resume_from(checkpoint),
    );
    assert!(
        matches!(
            refused,
            Err(ScenarioError::CheckpointMismatch {
                field: "scenario",
                ..
            })
        ),
        "{refused:?}"
    );
    // A failing hook stops the run with its error.
    let mut fail = |_: &TuneCheckpoint| {
        Err(ScenarioError::Io {
            path: "ck.json".to_owned(),
            message: "disk full".to_owned(),
        })
    };
    let failed = run(
        &scenario,
        &settings,
        Checkpoints::new(NonZeroUsize::MIN, &mut fail),
    );
    assert!(
        matches!(failed, Err(ScenarioError::Io { .. })),
        "{failed:?}"
    );
}

#[test]
fn library_robust_tuning_resumes_to_the_uninterrupted_run() {
    let scenario = Scenario::from_toml_str(
        &ROBUST_TOML.replace("horizon = 50.0", "horizon = 0.5"),
        "set",
    )
    .unwrap();
    let set = scenario
        .uncertainty_set
        .clone()
        .unwrap()
        .with_samples(2)
        .unwrap();
    let robust = RobustSettings {
        set,
        objective: Objective::Worst,
        weight: 1.0,
    };
    let controller = ControllerConfig::new(ControllerKind::PiRrcf, Vec::new());
    // 20 particles: with 4, no PI-RRCF candidate of this short run completes.
    let settings = TuneSettings {
        particles: 20,
        generations: 4,
        ..TuneSettings::default()
    };
    let full = tune_robust(&scenario, &controller, &robust, &settings, &mut ()).unwrap();
    let mut saved = Vec::new();
    let mut keep = |c: &TuneCheckpoint| {
        saved.push(c.clone());
        Ok(())
    };
    tune_robust_with_checkpoints(
        &scenario,
        &controller,
        &robust,
        &settings,
        &mut (),
        Checkpoints::new(NonZeroUsize::MIN, &mut keep),
    )
    .unwrap();
    let mut ignore = |_: &TuneCheckpoint| Ok(());
    let resumed = tune_robust_with_checkpoints(
        &scenario,
        &controller,
        &robust,
        &settings,
        &mut (),
        Checkpoints::new(NonZeroUsize::MIN, &mut ignore).resume_from(saved[2].clone()),
    )
    .unwrap();
    assert_eq!(resumed.cost, full.cost);
    assert_eq!(
        without_wall_time(resumed.tuning),
        without_wall_time(full.tuning)
    );
    // The nominal tuning's checkpoint is not the robust one's.
    let mut ignore = |_: &TuneCheckpoint| Ok(());
    let refused = tune_with_checkpoints(
        &scenario,
        &controller,
        &settings,
        &mut (),
        Checkpoints::new(NonZeroUsize::MIN, &mut ignore).resume_from(saved[2].clone()),
    );
    assert!(
        matches!(
            refused,
            Err(ScenarioError::CheckpointMismatch {
                field: "robust settings",
                ..
            })
        ),
        "{refused:?}"
    );
}

/// The text of a JSON report without its `wall_seconds` line.
fn without_wall_seconds(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.contains("\"wall_seconds\""))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Runs `command` until it exits by itself, killing it (SIGKILL) after each of `delays`, then
/// lets it finish; `command(true)` resumes. Returns how many starts found `resumable()`.
fn kill_and_restart(
    mut command: impl FnMut(bool) -> Command,
    delays: &[Duration],
    resumable: impl Fn() -> bool,
) -> usize {
    let mut resumed = 0;
    for delay in delays {
        let resume = resumable();
        resumed += usize::from(resume);
        let mut child = command(resume).spawn().unwrap();
        std::thread::sleep(*delay);
        if child.try_wait().unwrap().is_none() {
            // SIGKILL on Unix: no destructor, no flush, no signal handler runs.
            child.kill().unwrap();
        }
        if child.wait().unwrap().success() {
            return resumed;
        }
    }
    let resume = resumable();
    resumed += usize::from(resume);
    let out = command(resume).output().unwrap();
    assert_success(&out);
    resumed
}

/// Kill delays at `fractions` of `whole`, the uninterrupted run's wall time, so the kills land
/// inside a run on a fast or a loaded machine (the tests' fractions, in [0.2, 0.8), were drawn
/// once from a seeded stream).
fn delays(fractions: [f64; 3], whole: Duration) -> Vec<Duration> {
    fractions.iter().map(|&f| whole.mul_f64(f)).collect()
}

fn tune_command(dir: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_scenarios"));
    command
        .args(["tune", "--controller", "ismc-rrcf", "--particles", "20"])
        .args(["--generations", "60", "--threads", "2", "--scenario"])
        .arg(dir.join("short.toml"))
        .arg("--out")
        .arg(out)
        .args(extra);
    command
}

fn write_short_scenario(dir: &Path, horizon: &str) -> PathBuf {
    let path = dir.join("short.toml");
    let text =
        Scenario::paper_toml().replacen("horizon = 50.0", &format!("horizon = {horizon}"), 1);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn killed_tuning_resumes_to_the_uninterrupted_json() {
    let dir = scratch("resume-tune");
    write_short_scenario(&dir, "5.0");
    let whole = dir.join("whole.json");
    let started = Instant::now();
    let out = tune_command(&dir, &whole, &[]).output().unwrap();
    let elapsed = started.elapsed();
    assert_success(&out);
    let checkpoint = dir.join("ck.json");
    let resumed_out = dir.join("resumed.json");
    let ck = checkpoint.to_str().unwrap().to_owned();
    let resumes = kill_and_restart(
        |resume| {
            let mut args = vec!["--checkpoint", ck.as_str()];
            if resume {
                args.extend(["--resume", ck.as_str()]);
            }
            tune_command(&dir, &resumed_out, &args)
        },
        &delays([0.39, 0.36, 0.58], elapsed),
        || checkpoint.exists(),
    );
    assert!(resumes >= 1, "no restart found a checkpoint");
    assert_eq!(
        without_wall_seconds(&resumed_out),
        without_wall_seconds(&whole)
    );
    // The finished checkpoint resumes to the same result at once.
    let again = dir.join("again.json");
    let out = tune_command(&dir, &again, &["--resume", &ck])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(without_wall_seconds(&again), without_wall_seconds(&whole));
}

fn montecarlo_command(set: &Path, out: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_scenarios"));
    command
        .args(["montecarlo", "--set"])
        .arg(set)
        .args(["--samples", "2000", "--horizon", "2", "--shard", "1/2"])
        .args(["--threads", "2", "--out"])
        .arg(out);
    command
}

#[test]
fn killed_montecarlo_shard_resumes_to_the_same_file() {
    let (dir, set) = scratch_file("resume-montecarlo", "set.toml", ROBUST_TOML);
    let whole = dir.join("whole.jsonl");
    let started = Instant::now();
    assert!(
        montecarlo_command(&set, &whole)
            .output()
            .unwrap()
            .status
            .success()
    );
    let elapsed = started.elapsed();
    let resumed = dir.join("resumed.jsonl");
    let resumes = kill_and_restart(
        |resume| {
            let mut command = montecarlo_command(&set, &resumed);
            if resume {
                command.arg("--resume");
            }
            command
        },
        &delays([0.55, 0.76, 0.34], elapsed),
        || resumed.exists(),
    );
    assert!(resumes >= 1, "no restart found records");
    assert_eq!(
        std::fs::read(&resumed).unwrap(),
        std::fs::read(&whole).unwrap()
    );
    // A torn last line (a kill in the middle of a write) is dropped and recomputed.
    let text = std::fs::read_to_string(&whole).unwrap();
    let cut = text.len() - text.lines().last().unwrap().len() / 2 - 1;
    let torn = dir.join("torn.jsonl");
    std::fs::write(&torn, &text[..cut]).unwrap();
    let out = montecarlo_command(&set, &torn).output().unwrap();
    assert_success(&out);
    assert_eq!(
        std::fs::read(&torn).unwrap(),
        std::fs::read(&whole).unwrap()
    );
}

fn assert_one_line_error(out: &Output, expected: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for part in expected {
        assert!(stderr.contains(part), "{part:?} not in {stderr}");
    }
}

#[test]
fn corrupted_truncated_or_foreign_checkpoints_are_one_line_errors() {
    let dir = scratch("resume-errors");
    write_short_scenario(&dir, "1.0");
    let fast = |out: &Path, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_scenarios"))
            .args(["tune", "--controller", "ismc-rrcf", "--particles", "3"])
            .args(["--generations", "3", "--threads", "1", "--scenario"])
            .arg(dir.join("short.toml"))
            .arg("--out")
            .arg(out)
            .args(extra)
            .output()
            .unwrap()
    };
    let out = dir.join("best.json");
    let ck = dir.join("ck.json");
    let ck_arg = ck.to_str().unwrap();
    let made = fast(&out, &["--checkpoint", ck_arg, "--checkpoint-every", "2"]);
    assert!(made.status.success());
    let text = std::fs::read_to_string(&ck).unwrap();
    let edited = text.replacen("\"generation\":3", "\"generation\":99", 1);
    assert_ne!(edited, text);
    let cases: [(&str, String); 5] = [
        ("truncated", text[..text.len() / 2].to_owned()),
        ("empty", String::new()),
        ("garbage", "not a checkpoint\n".to_owned()),
        ("edited", edited),
        ("other json", "{\"header\":{}}".to_owned()),
    ];
    for (name, contents) in cases {
        let bad = dir.join(format!("{}.json", name.replace(' ', "-")));
        std::fs::write(&bad, contents).unwrap();
        let failed = fast(
            &dir.join("never.json"),
            &["--resume", bad.to_str().unwrap()],
        );
        assert_one_line_error(&failed, &["invalid checkpoint", bad.to_str().unwrap()]);
        assert!(!dir.join("never.json").exists(), "{name}");
    }
    let missing = dir.join("missing.json");
    assert_one_line_error(
        &fast(&out, &["--resume", missing.to_str().unwrap()]),
        &["missing.json"],
    );
    // Another seed, particle count or controller, or another scenario file.
    assert_one_line_error(
        &fast(&out, &["--resume", ck_arg, "--seed", "2"]),
        &["seed is 1, this run's is 2"],
    );
    assert_one_line_error(
        &fast(&out, &["--resume", ck_arg, "--no-early-abandon"]),
        &["early abandon"],
    );
    write_short_scenario(&dir, "1.5");
    assert_one_line_error(&fast(&out, &["--resume", ck_arg]), &["its scenario is"]);
    assert_one_line_error(
        &fast(&out, &["--checkpoint-every", "2"]),
        &["--checkpoint-every needs --checkpoint"],
    );
    assert_one_line_error(
        &fast(&out, &["--checkpoint", ck_arg, "--checkpoint-every", "0"]),
        &["--checkpoint-every must be at least 1"],
    );
    // A --resume of montecarlo needs its records file.
    let set = dir.join("set.toml");
    std::fs::write(&set, ROBUST_TOML).unwrap();
    let records = dir.join("records.jsonl");
    let out = Command::new(env!("CARGO_BIN_EXE_scenarios"))
        .args([
            "montecarlo",
            "--set",
            set.to_str().unwrap(),
            "--resume",
            "--out",
        ])
        .arg(&records)
        .output()
        .unwrap();
    assert_one_line_error(&out, &["does not exist"]);
}
