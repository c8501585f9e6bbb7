//! The `scenarios` binary under bad invocations and failed writes: every mistake is
//! one line on stderr that names the problem, exit code 2, no panic and no backtrace (even with
//! `RUST_BACKTRACE=1`); outputs are written to a temporary file and renamed into place, so a
//! failed run leaves no partial file under the final name and an earlier file untouched.

use std::path::Path;
use std::process::{Command, Output};

use crate::cli::assert_success;
use crate::scratch;

fn scenarios(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_scenarios"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap()
}

/// Exit code 2, nothing on stdout, one line on stderr containing every `expected` part.
fn assert_one_line_error(args: &[&str], expected: &[&str]) {
    let out = scenarios(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace"),
        "{args:?}: {stderr}"
    );
    for part in expected {
        assert!(
            stderr.contains(part),
            "{args:?}: {stderr:?} does not name {part:?}"
        );
    }
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn every_bad_invocation_names_the_problem_in_one_line() {
    let dir = scratch("invocation");
    let not_a_dir = dir.join("plain-file");
    std::fs::write(&not_a_dir, "x").unwrap();
    let unwritable = not_a_dir.join("run.csv");
    let unwritable = unwritable.to_str().unwrap();
    assert_one_line_error(
        &["simulate", "--controller", "lqr", "--gains", "1"],
        &["invalid value 'lqr'", "--controller"],
    );
    assert_one_line_error(
        &["simulate", "--gains", "1,2,3"],
        &["expected 5 gains in the order k, ξ, μ, c, δ", "got 3"],
    );
    assert_one_line_error(
        &["simulate", "--controller", "pid", "--gains", "1,2"],
        &["pid takes 3 gains (Kp, Ki, Kd), got 2"],
    );
    assert_one_line_error(
        &["simulate", "--gains", "42.02,9O.68,0.89,0.34,0.0013"],
        &["invalid value '9O.68'", "--gains"],
    );
    assert_one_line_error(
        &["simulate", "--ts", "fast"],
        &["invalid value 'fast'", "--ts"],
    );
    assert_one_line_error(
        &["simulate", "--ts", "1e-300"],
        &["horizon/ts at most 2^32 periods"],
    );
    assert_one_line_error(
        &["simulate", "--scenario", "/nonexistent/scenario.toml"],
        &["/nonexistent/scenario.toml", "No such file"],
    );
    assert_one_line_error(
        &["simulate", "--horizon", "0.01", "--out", unwritable],
        &[unwritable],
    );
    assert_one_line_error(
        &[
            "tune",
            "--controller",
            "pid",
            "--generations",
            "1",
            "--out",
            unwritable,
        ],
        &[unwritable],
    );
    assert_one_line_error(
        &[
            "tune",
            "--controller",
            "ismc-rrcf",
            "--out",
            "x.json",
            "--particles",
            "many",
        ],
        &["invalid value 'many'", "--particles"],
    );
    assert_one_line_error(
        &["tune", "--controller", "pid"],
        &["required arguments were not provided", "--out <FILE>"],
    );
    // Nothing was written anywhere.
    assert_eq!(listing(&dir), ["plain-file"]);
}

#[test]
fn a_rename_that_fails_leaves_no_partial_file_and_the_target_untouched() {
    let dir = scratch("rename-fails");
    // The final name is a non-empty directory: the temporary file is written in full, and
    // the rename onto the directory fails.
    let target = dir.join("run.csv");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep.txt"), "earlier").unwrap();
    let earlier = dir.join("earlier.csv");
    std::fs::write(&earlier, "t,r,y,u,e,s\n0,0.2,0,1,-0.2,\n").unwrap();
    assert_one_line_error(
        &[
            "simulate",
            "--horizon",
            "0.1",
            "--out",
            target.to_str().unwrap(),
        ],
        &[target.to_str().unwrap()],
    );
    assert_eq!(
        listing(&dir),
        ["earlier.csv", "run.csv"],
        "a temporary file was left"
    );
    assert_eq!(listing(&target), ["keep.txt"]);
    assert_eq!(
        std::fs::read_to_string(target.join("keep.txt")).unwrap(),
        "earlier"
    );
    assert_eq!(
        std::fs::read_to_string(&earlier).unwrap(),
        "t,r,y,u,e,s\n0,0.2,0,1,-0.2,\n"
    );
}

#[test]
fn a_run_that_fails_after_it_started_keeps_the_earlier_complete_file() {
    let dir = scratch("failed-run");
    let out = dir.join("best.json");
    let out = out.to_str().unwrap();
    let tune = |extra: &[&str]| {
        let mut args = vec!["tune", "--generations", "1", "--threads", "1", "--out", out];
        args.extend_from_slice(extra);
        scenarios(&args)
    };
    // A complete result first (a 0.2 s scenario keeps it fast).
    let short = dir.join("short.toml");
    std::fs::write(
        &short,
        scenarios::Scenario::paper_toml().replacen("horizon = 50.0", "horizon = 0.2", 1),
    )
    .unwrap();
    let short = short.to_str().unwrap();
    let ok = tune(&[
        "--controller",
        "ismc-rrcf",
        "--particles",
        "2",
        "--scenario",
        short,
    ]);
    assert_success(&ok);
    let complete = std::fs::read(out).unwrap();
    serde_json::from_slice::<serde_json::Value>(&complete).unwrap();
    // Then runs that fail: a swarm that cannot be built (the scenario was loaded and
    // checked first), and a tuning of PID whose every candidate diverges (the swarm ran, then
    // there was nothing to report). The earlier result is untouched, no temporary file is left.
    for (args, problem) in [
        (
            ["--controller", "ismc-rrcf", "--particles", "0"],
            "swarm size m is 0",
        ),
        (
            ["--particles", "2", "--controller", "pid"],
            "evaluations failed, so it has no gains",
        ),
    ] {
        let failed = tune(&[&args[..], &["--scenario", short]].concat());
        assert_eq!(failed.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&failed.stderr);
        assert!(stderr.contains(problem), "{stderr}");
        assert_eq!(std::fs::read(out).unwrap(), complete);
    }
    assert_eq!(listing(&dir), ["best.json", "short.toml"]);
}

#[test]
fn monte_carlo_merge_and_robust_tuning_name_their_problems_in_one_line() {
    let dir = scratch("montecarlo-invocation");
    let set = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/scenarios/robust.toml"
    );
    let paper = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/scenarios/paper.toml"
    );
    let out = dir.join("records.jsonl");
    let out = out.to_str().unwrap();
    assert_one_line_error(&["montecarlo"], &["--set <FILE>"]);
    assert_one_line_error(
        &["montecarlo", "--set", paper],
        &["no [uncertainty_set] section"],
    );
    assert_one_line_error(
        &["montecarlo", "--set", set, "--shard", "3/2", "--out", out],
        &["shard 3/2 is invalid"],
    );
    assert_one_line_error(
        &["montecarlo", "--set", set, "--shard", "0/2"],
        &["--shard needs --out"],
    );
    assert_one_line_error(
        &["montecarlo", "--set", set, "--samples", "0"],
        &["must be at least 1, got 0"],
    );
    // A sample count whose records cannot be held used to panic ("capacity overflow").
    assert_one_line_error(
        &[
            "montecarlo",
            "--set",
            set,
            "--samples",
            "18446744073709551615",
            "--out",
            out,
        ],
        &["must be at most 4294967295"],
    );
    // A robust-tuning option that does not apply to the objective is refused, not ignored.
    assert_one_line_error(
        &[
            "tune",
            "--controller",
            "ismc-rrcf",
            "--out",
            out,
            "--robust",
            set,
            "--objective",
            "worst",
            "--std-weight",
            "NaN",
        ],
        &["--std-weight NaN applies to --objective mean only"],
    );
    let bad = dir.join("bad.jsonl");
    std::fs::write(&bad, "not json\n").unwrap();
    assert_one_line_error(
        &["merge", bad.to_str().unwrap()],
        &["bad.jsonl:1: not a sample record"],
    );
    assert_one_line_error(
        &["merge", "/nonexistent/records.jsonl"],
        &["/nonexistent/records.jsonl"],
    );
    assert_eq!(listing(&dir), ["bad.jsonl"]);
}
