//! Writing a run's files to a directory as `umbra run` does: staged beside the target and moved
//! into place whole, replacing only a directory Umbra wrote (it holds the output marker) or an
//! empty one.

use pyo3::exceptions::{PyFileExistsError, PyOSError};
use pyo3::prelude::*;
use std::fs;
use std::path::Path;
use umbra::format::{OUTPUT_MARKER, output_marker};

fn os(what: &str, path: &Path, e: std::io::Error) -> PyErr {
    PyOSError::new_err(format!("cannot {what} {}: {e}", path.display()))
}

/// Writes `files` (name, bytes) and the output marker into `dir`, replacing it whole.
pub fn save(dir: &Path, files: &[(&str, Vec<u8>)]) -> PyResult<()> {
    if dir.exists() {
        let ours = dir.join(OUTPUT_MARKER).is_file();
        let empty = || fs::read_dir(dir).map(|mut d| d.next().is_none()).unwrap_or(false);
        if !dir.is_dir() || !(ours || empty()) {
            return Err(PyFileExistsError::new_err(format!(
                "{}: exists and was not written by umbra (no {OUTPUT_MARKER} file); choose a new or empty directory",
                dir.display()
            )));
        }
    }
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(|e| os("create", parent, e))?;
    let name = dir.file_name().map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let staging = parent.join(format!(".{name}.umbra-tmp-{}", std::process::id()));
    let _ = fs::remove_dir_all(&staging);
    let written = (|| -> std::io::Result<()> {
        fs::create_dir(&staging)?;
        fs::write(staging.join(OUTPUT_MARKER), output_marker())?;
        for (name, bytes) in files {
            fs::write(staging.join(name), bytes)?;
        }
        if dir.exists() {
            let old = staging.with_extension("umbra-old");
            fs::rename(dir, &old)?;
            fs::rename(&staging, dir)?;
            fs::remove_dir_all(&old)
        } else {
            fs::rename(&staging, dir)
        }
    })();
    written.map_err(|e| {
        let _ = fs::remove_dir_all(&staging);
        os("write", dir, e)
    })
}
