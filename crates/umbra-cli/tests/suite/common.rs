//! Helpers every module of the suite shares.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs this build's `umbra` with `args` and waits for it.
pub fn umbra(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_umbra")).args(args).output().expect("umbra runs")
}

/// [`umbra`] with the Slurm job-array variables removed from its environment and `env` set.
pub fn umbra_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_umbra"));
    c.args(args);
    for k in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_STEP"] {
        c.env_remove(k);
    }
    c.envs(env.iter().copied()).output().expect("umbra runs")
}

/// A path in the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// [`repo`] as a string, for argument lists.
pub fn repo_string(rel: &str) -> String {
    repo(rel).to_string_lossy().into_owned()
}

/// The paper's Case `n` as text.
pub fn case(n: u32) -> String {
    std::fs::read_to_string(repo(&format!("scenarios/paper/case{n}.toml"))).unwrap()
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard output and standard error as text.
pub fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Asserts a successful exit, showing the exit code and the output otherwise.
pub fn ok(o: &Output) {
    assert!(o.status.success(), "exit {:?}: {}", o.status.code(), text(o));
}

/// `python3 tools/verify_run.py SCENARIO OUT`: the independent recomputation of a run's
/// figures, asserted to agree (its report in the failure message, prefixed by `what`).
pub fn verify_run(what: &str, scenario: &Path, out: &Path) {
    let v = Command::new("python3")
        .arg(repo("tools/verify_run.py"))
        .arg(scenario)
        .arg(out)
        .output()
        .expect("python3 is installed (see README)");
    assert!(v.status.success(), "{what}{}", text(&v));
}

/// `python3 tools/check_outputs.py --umbra BIN DIR…`: the files under `dirs` read against this
/// binary's `umbra formats --json`.
pub fn check_outputs<P: AsRef<Path>>(dirs: &[P]) -> Output {
    Command::new("python3")
        .arg(repo("tools/check_outputs.py"))
        .args(["--umbra", env!("CARGO_BIN_EXE_umbra")])
        .args(dirs.iter().map(AsRef::as_ref))
        .output()
        .expect("python3 is installed (see README)")
}

/// A JSON file.
pub fn json(path: PathBuf) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// `dir`/metrics.json.
pub fn metrics(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap()
}

/// Whether process `pid` is gone (or a zombie nobody reaped yet).
pub fn gone(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).map_or(true, |s| s.split(' ').nth(2) == Some("Z"))
}

/// Says on standard error that `test` was skipped, and why: one line `SKIPPED: <test>:
/// <reason>`, which `.ci/run` counts. It goes straight to the process's standard error, past
/// the test harness's capture, so that a passing run shows it too.
pub fn skipped(test: &str, reason: &str) {
    use std::io::Write as _;
    let _ = std::io::stderr().lock().write_all(format!("\nSKIPPED: {test}: {reason}\n").as_bytes());
}
