//! Umbra's file formats as values: the bytes of every file a run or an experiment writes, and
//! the reader of trajectory.csv. The library writes no file; the binary (and the Python
//! package) put these bytes on disk. The exact columns and keys are documented in the README;
//! other tools depend on them, so they change only by adding.
//!
//! - [`run`]: trajectory.csv, track.csv, metrics.json, intervals.csv, timing.json.
//! - [`experiment`]: compare.csv (and sweep.csv), continuous.csv, timing.csv.
//!
//! Numbers are written in the shortest form that parses back to the same `f64`.

pub mod experiment;
pub mod run;

/// Why a file could not be read or written.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FormatError {
    /// A file that does not have the documented form, at a 1-based line where known.
    #[error("{}{message}", line.map_or(String::new(), |l| format!("line {l}: ")))]
    Read {
        /// The line, when known.
        line: Option<usize>,
        /// What is wrong, naming the column.
        message: String,
    },
    /// A serialiser failed (it writes to memory, so this does not happen in practice).
    #[error("cannot write: {0}")]
    Write(String),
}

impl From<csv::Error> for FormatError {
    fn from(e: csv::Error) -> Self {
        FormatError::Write(e.to_string())
    }
}

impl From<serde_json::Error> for FormatError {
    fn from(e: serde_json::Error) -> Self {
        FormatError::Write(e.to_string())
    }
}

impl<W> From<csv::IntoInnerError<W>> for FormatError {
    fn from(e: csv::IntoInnerError<W>) -> Self {
        FormatError::Write(e.to_string())
    }
}

/// The result of a serialiser or reader.
pub type Result<T> = std::result::Result<T, FormatError>;

/// Shortest text that parses back to the same f64.
pub(crate) fn num(x: f64) -> String {
    format!("{x}")
}
