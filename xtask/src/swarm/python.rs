//! The Python that the reference comparisons run in: a virtual environment under
//! `target/swarm-venv` that xtask creates itself (`python3 -m venv`) and fills with pinned
//! releases of numpy, scipy and pymoo from PyPI, only when it lacks them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::Error;

/// The packages of the environment, pinned: `(name, version)`.
pub(crate) const PACKAGES: [(&str, &str); 3] =
    [("numpy", "2.2.6"), ("scipy", "1.15.3"), ("pymoo", "0.6.2")];

/// The environment's directory under the project root.
pub(crate) fn venv_dir(root: &Path) -> PathBuf {
    root.join("target").join("swarm-venv")
}

/// The environment's interpreter.
fn interpreter(venv: &Path) -> PathBuf {
    if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    }
}

/// The interpreter of the project's Python environment (`target/swarm-venv` under `root`),
/// created with `python3 -m venv` if missing and given [`PACKAGES`] with pip if any is missing
/// or at another version. Later calls find everything in place and only check the versions.
///
/// # Errors
/// [`Error::Run`] with one line: no `python3`, `venv` failed, or pip failed (its last line).
pub(crate) fn python(root: &Path) -> Result<PathBuf, Error> {
    let venv = venv_dir(root);
    let python = interpreter(&venv);
    if !python.exists() {
        let output = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .output()
            .map_err(|e| {
                Error::run(
                    "python3 -m venv",
                    format!("cannot start python3 ({e}); install Python 3 with its venv module"),
                )
            })?;
        check("python3 -m venv", &output)?;
    }
    if installed(&python)? {
        return Ok(python);
    }
    let pins: Vec<String> = PACKAGES
        .iter()
        .map(|(name, version)| format!("{name}=={version}"))
        .collect();
    let output = Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "--quiet",
        ])
        .args(&pins)
        .output()
        .map_err(|e| Error::run("pip install", e))?;
    check(&format!("pip install {}", pins.join(" ")), &output)?;
    if installed(&python)? {
        Ok(python)
    } else {
        Err(Error::run(
            "pip install",
            format!("{} still lacks {}", venv.display(), pins.join(" ")),
        ))
    }
}

/// Whether `python` imports every package of [`PACKAGES`] at its pinned version.
fn installed(python: &Path) -> Result<bool, Error> {
    let names: Vec<&str> = PACKAGES.iter().map(|(name, _)| *name).collect();
    let script = format!(
        "import {0}\nprint(' '.join(m.__version__ for m in ({0},)))",
        names.join(", ")
    );
    let output = Command::new(python)
        .args(["-c", &script])
        .output()
        .map_err(|e| Error::run(format!("{}", python.display()), e))?;
    let expected: Vec<&str> = PACKAGES.iter().map(|(_, version)| *version).collect();
    Ok(output.status.success()
        && String::from_utf8_lossy(&output.stdout)
            .split_whitespace()
            .eq(expected))
}

/// The versions of the packages `python` imports, as `name version` pairs, for the report.
///
/// # Errors
/// [`Error::Run`] when the interpreter cannot run.
pub(crate) fn versions(python: &Path) -> Result<Vec<(String, String)>, Error> {
    let script = "import platform, numpy, scipy, pymoo\n\
                  print('python', platform.python_version())\n\
                  for m in (numpy, scipy, pymoo): print(m.__name__, m.__version__)";
    let output = Command::new(python)
        .args(["-c", script])
        .output()
        .map_err(|e| Error::run(format!("{}", python.display()), e))?;
    check("python: package versions", &output)?;
    Ok(String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter_map(|line| line.split_once(' '))
        .map(|(name, version)| (name.to_owned(), version.to_owned()))
        .collect())
}

/// `Ok` for a successful process, else [`Error::Run`] with the last line it wrote on stderr.
pub(crate) fn check(what: &str, output: &Output) -> Result<(), Error> {
    if output.status.success() {
        return Ok(());
    }
    let stderr = String::from_utf8_lossy(&output.stderr);
    let line = stderr
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("no message on stderr");
    Err(Error::run(what, format!("{line} ({})", output.status)))
}
