//! The Python of tools/python/requirements.txt, for tests that run independent Python tools.
//! Included by test crates with `#[path = ".../tools/python/python_env.rs"] mod python_env;`.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The virtual environment's python (made or reused by tools/python/env.sh), or `None` when it
/// cannot be made: `test` (the calling test's name) is then skipped, and says so on standard
/// error with one line `SKIPPED: <test>: <reason>`, which `.ci/run` counts. The line goes
/// straight to the process's standard error, past the test harness's capture, so that a
/// passing run shows it too. With `UMBRA_REQUIRE_PYTHON=1` (CI) a missing environment is a
/// test failure instead.
#[allow(dead_code)]
pub fn python(test: &str) -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new("bash").arg(root.join("tools/python/env.sh")).output();
    let required = std::env::var("UMBRA_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
    match out {
        Ok(o) if o.status.success() => Some(PathBuf::from(String::from_utf8_lossy(&o.stdout).trim())),
        other => {
            let why = match other {
                Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
                Err(e) => e.to_string(),
            };
            assert!(!required, "UMBRA_REQUIRE_PYTHON=1 but the Python environment cannot be made: {why}");
            let reason = why.split_whitespace().collect::<Vec<_>>().join(" ");
            let line = format!("\nSKIPPED: {test}: no Python environment (tools/python/env.sh): {reason}\n");
            let _ = std::io::stderr().lock().write_all(line.as_bytes());
            None
        }
    }
}
