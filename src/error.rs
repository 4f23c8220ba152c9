//! One error type for the whole crate. Every input error keeps the file and the key it is about, so a
//! user reading `demx: case.toml: material[0].density: must be > 0, got -1` knows where to look.

use std::path::{Path, PathBuf};

/// What can go wrong in demx.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value in an input file is wrong: the file, the key (a dotted path) and what was expected.
    #[error("{}: {key}: {message}", file.display())]
    Input {
        /// The file the value came from.
        file: PathBuf,
        /// The key, as a dotted path (`wall[2].normal`).
        key: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// An input file could not be parsed at all (syntax), or not read.
    #[error("{}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// The parser's message, with the line.
        message: String,
    },
    /// A command-line option (or argument) is wrong: its name and what was expected. Kept apart
    /// from [`Error::Input`] so the message names the option once (`--jobs: must be ≥ 1`).
    #[error("{option}: {message}")]
    Usage {
        /// The option, as typed (`--threads`), or the verb and argument (`demx run CASE`).
        option: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A run started but could not finish.
    #[error("run failed: {0}")]
    Run(String),
    /// Writing an output failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
}

impl Error {
    /// The exit code the command line reports: 2 for bad input, 1 for a run that failed.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input { .. } | Error::Parse { .. } | Error::Usage { .. } => 2,
            Error::Run(_) | Error::Io { .. } => 1,
        }
    }

    /// A bad value at `key` in `file`.
    pub fn input(file: &Path, key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Input {
            file: file.to_path_buf(),
            key: key.into(),
            message: message.into(),
        }
    }

    /// A bad command-line `option`.
    pub fn usage(option: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Usage {
            option: option.into(),
            message: message.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;
