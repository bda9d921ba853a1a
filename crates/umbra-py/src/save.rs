//! Writing a run's files to a directory as `umbra run` does ([`umbra_stage`]): staged beside
//! the target and moved into place whole (an earlier directory is put back if that fails),
//! replacing only a directory Umbra wrote (it holds the output marker) or an empty one.

use pyo3::exceptions::{PyFileExistsError, PyOSError};
use pyo3::prelude::*;
use std::path::Path;
use umbra::format::{OUTPUT_MARKER, output_marker};
use umbra_stage::{Marker, Stage, StageError};

/// A staging error as a Python exception: `FileExistsError` for a target that may not be
/// replaced, `OSError` for anything else.
fn py_error(dir: &Path, e: StageError) -> PyErr {
    match e {
        StageError::NotADirectory { .. } | StageError::NotOurs { .. } => PyFileExistsError::new_err(format!(
            "{}: exists and was not written by umbra (no {OUTPUT_MARKER} file); choose a new or empty directory",
            dir.display()
        )),
        e => {
            let cause = std::error::Error::source(&e).map(|c| format!(": {c}")).unwrap_or_default();
            PyOSError::new_err(format!("{e}{cause}"))
        }
    }
}

/// Writes `files` (name, bytes) and the output marker into `dir`, replacing it whole.
pub fn save(dir: &Path, files: &[(&str, Vec<u8>)]) -> PyResult<()> {
    let marker = output_marker();
    let stage = Stage::new(dir, Marker { name: OUTPUT_MARKER, contents: &marker }).map_err(|e| py_error(dir, e))?;
    for (name, bytes) in files {
        stage.write(name, bytes).map_err(|e| py_error(dir, e))?;
    }
    stage.commit().map(drop).map_err(|e| py_error(dir, e))
}
