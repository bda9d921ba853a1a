//! Umbra's file formats as values: the bytes of every file a run or an experiment writes, and
//! the reader of trajectory.csv. The library writes no file; the binary (and the Python
//! package) put these bytes on disk. The exact columns and keys are documented in the README;
//! other tools depend on them, so they change only by adding.
//!
//! - [`run`]: trajectory.csv, track.csv, metrics.json, intervals.csv, timing.json.
//! - [`experiment`]: compare.csv (and sweep.csv), continuous.csv, timing.csv, compare.md and
//!   sweep.md ([`experiment::markdown`]), and `umbra reproduce`'s table2.csv, table3.csv,
//!   table4.csv, fig3.csv, fig12.csv and reproduce.md ([`experiment::paper`]).
//! - [`shard`]: shard.json, which a sharded experiment writes, and merging shards' tables.
//! - [`export`]: the mission files field tools read: QGroundControl plans, MAVLink waypoint
//!   files, KML, GeoJSON.
//! - [`names`]: the one rule by which a UAV's name becomes a file name.
//! - [`schema`]: every output file declared: CSV columns with their kinds, the JSON keys that
//!   may be `null` (`umbra formats`); the writers take their headers from it.
//!
//! Table rows are also given as typed [`Cell`]s (e.g. [`experiment::run_cells`]), for callers
//! that want the numbers rather than the text, such as the Python package.
//!
//! Numbers are written in the shortest form that parses back to the same `f64`.

pub mod experiment;
pub mod export;
pub mod names;
pub mod run;
pub mod schema;
pub mod shard;

/// The file that marks a directory as one Umbra wrote (and may replace whole).
pub const OUTPUT_MARKER: &str = ".umbra-output";

/// The contents of [`OUTPUT_MARKER`].
pub fn output_marker() -> String {
    format!("written by umbra {}\n", env!("CARGO_PKG_VERSION"))
}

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

/// One cell of a table file, typed: what a CSV row holds before it is text.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A name or word.
    Text(String),
    /// A count, index or seed.
    Int(u64),
    /// A number, written in the shortest form that parses back to it.
    Num(f64),
    /// `true` or `false`.
    Bool(bool),
    /// No value (an empty field), e.g. the separation of a lone UAV.
    Empty,
}

impl Cell {
    /// The cell as it is written in a CSV file.
    pub fn text(&self) -> String {
        match self {
            Cell::Text(t) => t.clone(),
            Cell::Int(i) => i.to_string(),
            Cell::Num(x) => num(*x),
            Cell::Bool(b) => b.to_string(),
            Cell::Empty => String::new(),
        }
    }

    /// [`Cell::Num`], or [`Cell::Empty`] for `None`.
    pub fn opt(x: Option<f64>) -> Cell {
        x.map_or(Cell::Empty, Cell::Num)
    }
}

/// Writes `header` then each row of cells as CSV.
pub fn cells_csv<'a>(header: impl IntoIterator<Item = &'a str>, rows: &[Vec<Cell>]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for row in rows {
        w.write_record(row.iter().map(Cell::text))?;
    }
    Ok(w.into_inner()?)
}

/// Shortest text that parses back to the same f64.
pub(crate) fn num(x: f64) -> String {
    format!("{x}")
}
