//! End-to-end tests of the `umbra` binary, in one test binary; the helpers they share are in
//! `common`.
//!
//! - `cli`: bad input (exit 2, file, key and line named, nothing created), real runs recomputed
//!   independently, experiments, scripts, implausible values.
//! - `flight`: `--execution flight`: track.csv, determinism, compare's continuous.csv, bad input.
//! - `formats`: `umbra formats`, and real outputs read against its declarations.
//! - `geo`: the geographic frame and the exports, read back by independent tools.
//! - `mavlink`: `--execution mavlink` with the JSBSim vehicle behind MAVLink.
//! - `outage`: the outage probability of one link against SciPy.
//! - `python`: the Python package's pytest suite against this build.
//! - `regressions`: one test per defect, each named after what it guards.
//! - `report`: figures, report.html, and the page in headless Chromium.
//! - `shard`: sharded experiments and `umbra merge`.
//! - `team`: `umbra team` and `umbra agent`, real agent processes on loopback; `team::security`
//!   has the adversaries.
//!
//! The tests that need the pinned Python environment (tools/python) print
//! `SKIPPED: <test>: <reason>` on standard error when it cannot be made, and fail instead with
//! `UMBRA_REQUIRE_PYTHON=1` (CI).

#[path = "../../../../tools/python/python_env.rs"]
mod python_env;

mod common;

mod cli;
mod flight;
mod formats;
mod geo;
mod mavlink;
mod outage;
mod python;
mod regressions;
mod report;
mod shard;
mod team;
