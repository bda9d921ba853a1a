//! The `umbra` Python package (crates/umbra-py): builds its wheel with maturin, installs it
//! into a temporary directory, and runs its pytest suite (crates/umbra-py/tests) with the
//! pinned Python environment of tools/python, against this build of the `umbra` binary.
//!
//! Building the wheel takes about two minutes, so `cargo test --release` leaves this test out
//! (`#[ignore]`); CI runs it as a step of its own
//! (`cargo test --release -p umbra-cli --test suite -- --ignored python::python_package_tests`).
//! Skipped with a warning where no Python environment can be made; CI sets
//! UMBRA_REQUIRE_PYTHON=1, where it must run.

use crate::python_env;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// Runs `cmd` to completion within `limit`, killing it past that; panics on failure with its
/// output.
fn run(what: &str, cmd: &mut Command, limit: Duration) -> String {
    let out_file = tempfile::NamedTempFile::new().unwrap();
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(out_file.reopen().unwrap())
        .stderr(out_file.reopen().unwrap())
        .spawn()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    let t0 = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "{what}: still running after {limit:?}: {}",
                std::fs::read_to_string(out_file.path()).unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let output = std::fs::read_to_string(out_file.path()).unwrap_or_default();
    assert!(status.success(), "{what} failed ({status}):\n{output}");
    output
}

#[test]
#[ignore = "builds the Python wheel (about 2 min); CI runs it: cargo test --release -p umbra-cli --test suite -- --ignored python::python_package_tests"]
fn python_package_tests() {
    let Some(python) = python_env::python("python::python_package_tests") else { return };
    let root = repo();
    let tmp = tempfile::tempdir().unwrap();
    // A target directory of its own: the one this test runs from is locked by cargo.
    let target = root.join("target/umbra-py");
    let t0 = Instant::now();
    run(
        "maturin build",
        Command::new(&python)
            .args(["-m", "maturin", "build", "--release", "--quiet", "-m"])
            .arg(root.join("crates/umbra-py/Cargo.toml"))
            .arg("--target-dir")
            .arg(&target)
            .arg("-o")
            .arg(tmp.path().join("wheel"))
            .arg("-i")
            .arg(&python)
            .env_remove("CARGO_TARGET_DIR"),
        Duration::from_secs(1200),
    );
    let wheel = std::fs::read_dir(tmp.path().join("wheel"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "whl"))
        .expect("maturin wrote a wheel");
    eprintln!(
        "built {} ({} bytes) in {:.1} s",
        wheel.display(),
        std::fs::metadata(&wheel).unwrap().len(),
        t0.elapsed().as_secs_f64()
    );
    let site = tmp.path().join("site");
    run(
        "pip install",
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "--no-deps",
                "--no-index",
                "--target",
            ])
            .arg(&site)
            .arg(&wheel),
        Duration::from_secs(120),
    );
    let out = run(
        "pytest crates/umbra-py/tests",
        Command::new(&python)
            .args(["-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", "crates/umbra-py/tests"])
            .current_dir(&root)
            .env("PYTHONPATH", &site)
            .env("UMBRA_BIN", env!("CARGO_BIN_EXE_umbra")),
        Duration::from_secs(600),
    );
    eprintln!("{out}");
    assert!(out.contains(" passed"), "{out}");
}
