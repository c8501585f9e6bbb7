//! The one error type of the xtask commands.

use std::fmt;
use std::path::PathBuf;

/// What can go wrong in an xtask command. The binary prints it on one line and exits with code 2.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// A file or directory could not be created, written or renamed.
    Io {
        /// The path that was being written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A CSV or JSON file could not be encoded.
    Encode {
        /// The path that was being written.
        path: PathBuf,
        /// What the encoder said.
        message: String,
    },
    /// A picture could not be drawn.
    Plot {
        /// The figure that was being drawn.
        figure: String,
        /// What plotters said.
        message: String,
    },
    /// A simulation, tuning run or configuration of the workspace crates failed.
    Run {
        /// What was being run.
        what: String,
        /// What the crate said.
        message: String,
    },
    /// The data handed to a figure is not drawable (for example an empty series).
    Data(String),
}

impl Error {
    /// An I/O error at `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// A failed run of a workspace crate.
    pub(crate) fn run(what: impl Into<String>, err: impl fmt::Display) -> Self {
        Self::Run {
            what: what.into(),
            message: err.to_string(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, source } => write!(
                f,
                "cannot write `{}`: {source}; check that the directory is writable",
                path.display()
            ),
            Self::Encode { path, message } => {
                write!(f, "cannot encode `{}`: {message}", path.display())
            }
            Self::Plot { figure, message } => write!(f, "cannot draw {figure}: {message}"),
            Self::Run { what, message } => write!(f, "{what} failed: {message}"),
            Self::Data(message) => write!(f, "bad figure data: {message}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}
