//! `cargo xtask study realistic`: the IPMC as it is driven in a lab. The three controllers are
//! PSO-tuned on `crates/scenarios/scenarios/realistic.toml` (|u| ≤ 2 V, sensor noise
//! σ = 1e-3 1/m, the disturbance of SPEC §4), then evaluated on fresh noise seeds, over the
//! model-uncertainty set of Fig. 14, with sign(·) against sat(·) and over a sweep of U_max and
//! σ; each ISE is read against the physical floor of `scenarios::ise_floor`. It writes tidy CSV
//! files, pictures and `REALISTIC.md` with a claims table that re-tests the paper's Section 5.
//!
//! [`compute`] is the only module that runs the workspace crates; [`report`] and [`plot`] work
//! on its plain [`compute::Realistic`].

mod compute;
mod front;
mod plot;
mod report;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{MultiProgress, ProgressDrawTarget};

use crate::figures::plot::{Picture, TrackingPlot};
use crate::figures::write_trajectories;
use crate::{Error, output, project_root};
use compute::Realistic;

/// The studies `cargo xtask study` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Study {
    /// The paper's scenario with a 2 V actuator limit and sensor noise
    /// (`crates/scenarios/scenarios/realistic.toml`): writes docs/REALISTIC.md.
    Realistic,
}

/// The options of `cargo xtask study`.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct StudyArgs {
    /// The study.
    #[arg(value_enum)]
    pub study: Study,
    /// Output directory [default: target/study/realistic under the project root]. With a
    /// directory other than the default, `docs/` is left alone.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Cut the PSO, the horizon and the sample counts (for CI); never rewrites `docs/`.
    #[arg(long)]
    pub quick: bool,
    /// Seed of the PSO random streams.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl StudyArgs {
    /// The command line that reproduces this run.
    #[must_use]
    pub fn command(&self) -> String {
        let mut cmd = String::from("cargo xtask study realistic");
        if self.quick {
            cmd.push_str(" --quick");
        }
        if let Some(out) = &self.out {
            cmd.push_str(&format!(" --out {}", out.display()));
        }
        if self.seed != 1 {
            cmd.push_str(&format!(" --seed {}", self.seed));
        }
        cmd
    }
}

/// What a study run wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyReport {
    /// The output directory.
    pub out: PathBuf,
    /// Every file written, in order.
    pub files: Vec<PathBuf>,
    /// Whether `docs/REALISTIC.md` and its pictures were rewritten.
    pub docs_written: bool,
    /// The claims: (source and claim, verdict text).
    pub verdicts: Vec<(String, String)>,
    /// Wall time of the whole run.
    pub wall_time: Duration,
}

/// Runs a study: tunes, evaluates, writes everything. `progress` receives one line per stage.
///
/// # Errors
/// Any failure of a simulation or tuning, or of writing a file, as one [`Error`].
pub fn run(args: &StudyArgs, progress: &mut dyn FnMut(&str)) -> Result<StudyReport, Error> {
    let start = Instant::now();
    let Study::Realistic = args.study;
    let out = args.out.clone().unwrap_or_else(|| {
        project_root()
            .join("target")
            .join("study")
            .join("realistic")
    });
    output::create_dir(&out)?;
    let bars = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
    let mut stage = |line: &str| bars.suspend(|| progress(line));
    let data = compute::compute(args.seed, args.quick, &bars, &mut stage)?;
    let docs = (!args.quick && args.out.is_none()).then(|| project_root().join("docs"));
    stage(&format!("writing {}", out.display()));
    let (files, claims) = write_all(&data, &out, docs.as_deref(), &args.command())?;
    Ok(StudyReport {
        out,
        files,
        docs_written: docs.is_some(),
        verdicts: claims
            .iter()
            .map(|c| (format!("{}: {}", c.source, c.paper), c.verdict.text()))
            .collect(),
        wall_time: start.elapsed(),
    })
}

/// The pictures, by file stem.
const PICTURES: [&str; 4] = [
    "realistic_tracking",
    "realistic_umax",
    "realistic_sigma",
    "realistic_pareto",
];

/// Writes the CSV files, pictures and page of `data` into `out` (and, with `docs`, the page
/// and PNGs there). Returns the files written and the claims.
fn write_all(
    data: &Realistic,
    out: &Path,
    docs: Option<&Path>,
    command: &str,
) -> Result<(Vec<PathBuf>, Vec<crate::figures::claims::Claim>), Error> {
    let mut files = report::write_csv(out, data)?;
    let tracking_csv = out.join("realistic_tracking.csv");
    write_trajectories(
        &tracking_csv,
        data.tracking
            .iter()
            .chain(&data.switching)
            .chain(&data.layers),
        f64::INFINITY,
    )?;
    files.push(tracking_csv);
    let title = format!(
        "PID, PI-RRCF and ISMC-RRCF tuned with |u| ≤ {} V and sensor noise σ = {} 1/m",
        data.design.u_max, data.design.sigma
    );
    let tuned = data.tracking.get(..3).unwrap_or(&data.tracking);
    Picture::Tracking(TrackingPlot {
        title: &title,
        runs: tuned,
        disturbed: true,
        zoom: (9.98, 10.3),
    })
    .save(out, PICTURES[0])?;
    plot::save(&plot::Sweep::UMax, out, PICTURES[1], data)?;
    plot::save(&plot::Sweep::Sigma, out, PICTURES[2], data)?;
    plot::save(&plot::Pareto, out, PICTURES[3], data)?;
    for stem in PICTURES {
        files.push(out.join(format!("{stem}.svg")));
        files.push(out.join(format!("{stem}.png")));
    }
    let claims = report::claims(data);
    let page = out.join("REALISTIC.md");
    output::write_bytes(&page, report::page(data, &claims, command, "").as_bytes())?;
    files.push(page);
    if let Some(docs) = docs {
        let images = docs.join("figures");
        output::create_dir(&images)?;
        for stem in PICTURES {
            let name = format!("{stem}.png");
            let from = out.join(&name);
            let bytes = std::fs::read(&from).map_err(|e| Error::io(&from, e))?;
            let to = images.join(&name);
            output::write_bytes(&to, &bytes)?;
            files.push(to);
        }
        let to = docs.join("REALISTIC.md");
        let page = report::page(data, &claims, command, "figures/");
        output::write_bytes(&to, page.as_bytes())?;
        files.push(to);
    }
    Ok((files, claims))
}
