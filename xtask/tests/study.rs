//! `cargo xtask study realistic --quick` end to end: every file, the voltage limit in the
//! trajectories, the sweep's rows against the floor, and the page's claims table.

use std::collections::BTreeSet;
use std::path::PathBuf;

use xtask::{Study, StudyArgs};

use super::{num, read_csv};

#[test]
fn quick_realistic_study_writes_consistent_files() {
    let out: PathBuf = std::env::temp_dir().join(format!("xtask-study-it-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let args = StudyArgs {
        study: Study::Realistic,
        out: Some(out.clone()),
        quick: true,
        seed: 1,
    };
    assert_eq!(
        args.command(),
        format!(
            "cargo xtask study realistic --quick --out {}",
            out.display()
        )
    );
    let mut lines = Vec::new();
    let report = xtask::study(&args, &mut |l| lines.push(l.to_string())).unwrap();
    assert!(!report.docs_written, "--out must leave docs/ alone");
    assert_eq!(report.verdicts.len(), 12);

    let mut expected: BTreeSet<String> = [
        "realistic_sweep.csv",
        "realistic_noise.csv",
        "realistic_uncertainty.csv",
        "realistic_tracking.csv",
        "realistic_pareto.csv",
        "REALISTIC.md",
    ]
    .map(String::from)
    .into();
    for stem in [
        "realistic_tracking",
        "realistic_umax",
        "realistic_sigma",
        "realistic_pareto",
    ] {
        expected.insert(format!("{stem}.svg"));
        expected.insert(format!("{stem}.png"));
    }
    let present: BTreeSet<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(present, expected, "no temporary files may be left");

    // The actuator's 2 V hold in every recorded run: u is the applied input.
    let (header, rows) = read_csv(&out.join("realistic_tracking.csv"));
    assert_eq!(header, "series,t,r,y,u,e,s");
    assert!(!rows.is_empty());
    let peak = rows.iter().map(|r| num(&r[4]).abs()).fold(0.0, f64::max);
    assert!(peak <= 2.0, "|u| = {peak} > 2 V");
    assert!(
        peak > 1.999,
        "the tuned controllers saturate at the steps: {peak}"
    );

    // The sweep: the design gains at every grid point, tuned gains on the slices; the floor
    // falls as U_max grows, and the design point's tuned ISE is its tuning's.
    let (header, rows) = read_csv(&out.join("realistic_sweep.csv"));
    assert_eq!(
        header,
        "u_max,sigma,controller,gains_from,gains,completed,ise,floor,ise_over_floor,iae,\
         chattering,peak_control"
    );
    let design: Vec<_> = rows.iter().filter(|r| &r[3] == "design point").collect();
    let tuned: Vec<_> = rows.iter().filter(|r| &r[3] == "this point").collect();
    assert_eq!(design.len(), 2 * 2 * 3, "2 U_max × 2 σ × 3 controllers");
    assert_eq!(
        tuned.len(),
        3 * 3,
        "3 points of the two slices × 3 controllers"
    );
    for r in &rows {
        let (ise, floor, ratio) = (num(&r[6]), num(&r[7]), num(&r[8]));
        assert!((ratio - ise / floor).abs() <= 1e-12 * ratio, "{r:?}");
        if &r[0] == "2" {
            assert!(num(&r[11]) <= 2.0, "{r:?}");
        }
    }
    let floor_at = |u: &str| {
        rows.iter()
            .find(|r| &r[0] == u)
            .map(|r| num(&r[7]))
            .unwrap()
    };
    assert!(floor_at("inf") < floor_at("2"));
    let design_point = |r: &csv::StringRecord| &r[0] == "2" && &r[1] == "0.001";
    for r in tuned.iter().filter(|r| design_point(r)) {
        let same = design
            .iter()
            .find(|d| design_point(d) && d[2] == r[2])
            .unwrap();
        assert_eq!(
            r[4], same[4],
            "the design gains are the design point's tuned gains"
        );
        assert_eq!(r[6], same[6]);
    }

    let (header, rows) = read_csv(&out.join("realistic_noise.csv"));
    assert!(header.starts_with("series,controller,noise_seed,"));
    assert_eq!(rows.len(), 5 * 4, "5 gain sets × 4 quick noise seeds");
    let seeds: BTreeSet<String> = rows.iter().map(|r| r[2].to_string()).collect();
    assert_eq!(seeds.len(), 4);
    assert!(!seeds.contains("1"), "fresh seeds, not the tuning's");

    // The front: one constrained tuning per bound, each feasible one within its bound.
    let (header, rows) = read_csv(&out.join("realistic_pareto.csv"));
    assert_eq!(
        header,
        "series,chattering_bound,feasible,gains,ise,ise_over_floor,chattering,peak_control"
    );
    let front: Vec<_> = rows.iter().filter(|r| &r[0] == "front").collect();
    assert_eq!(front.len(), 2, "the two quick bounds");
    for r in &front {
        let within = num(&r[6]) <= num(&r[1]);
        assert_eq!(&r[2] == "true", within, "{r:?}");
    }
    // One MOPSO-CD run's archive: mutually non-dominated in (ISE, chattering).
    let mopso: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| &r[0] == "mopso")
        .map(|r| (num(&r[4]), num(&r[6])))
        .collect();
    assert!(!mopso.is_empty());
    for a in &mopso {
        assert!(
            !mopso
                .iter()
                .any(|b| b.0 <= a.0 && b.1 <= a.1 && (b.0 < a.0 || b.1 < a.1)),
            "{a:?} is dominated in {mopso:?}"
        );
    }
    assert_eq!(
        rows.len() - mopso.len(),
        4,
        "plus the unconstrained optimum and the paper's gains"
    );

    let page = std::fs::read_to_string(out.join("REALISTIC.md")).unwrap();
    assert!(page.contains(&format!("<!-- Generated by `{}`.", args.command())));
    assert!(page.contains("**Quick run.**"));
    let claim_rows = page
        .lines()
        .filter(|l| l.ends_with("** |") && l.starts_with("| "))
        .count();
    assert_eq!(claim_rows, 12);
    assert!(page.contains("![tracking](realistic_tracking.png)"));
    std::fs::remove_dir_all(&out).unwrap();
}
