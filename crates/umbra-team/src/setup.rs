//! How the launcher configures its agents: over each agent's standard input, never on its
//! command line (which every local user can read) or in a file.
//!
//! 1. The launcher starts the agent program its caller names ([`AgentProgram`]: for the
//!    command line, `umbra agent --launched`) and writes one JSON line to its standard input:
//!    an [`AgentSetup`] (the scenario file, the UAV, the faults, the log, the key…). That line,
//!    not a command line, is the contract between the launcher and the agent: the launcher
//!    knows no agent flag.
//! 2. The agent binds a free loopback port itself and answers with one JSON line on its
//!    standard output: [`Bound`]. It holds that socket until it exits, so no other process
//!    can take its address at any moment.
//! 3. When every agent has answered, the launcher writes the team file and sends each agent
//!    one more line: an [`Assignment`] (the team file's text and the start time).
//! 4. The agent's standard input stays open: when it closes the launcher is gone, and the
//!    agent stops and removes the launcher's staging directory, if it was given one.

use crate::agent::{self, AgentConfig};
use crate::error::TeamError;
use crate::faults::FaultConfig;
use crate::signing::{self, Key};
use crate::teamfile::TeamFile;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use umbra::Scenario;

/// Where launched agents listen: a free port on loopback.
pub const BIND: &str = "127.0.0.1:0";

/// The program that runs one agent, and its arguments: it reads an [`AgentSetup`] from its
/// standard input and goes on as [`run_launched`] does. The caller that knows the program's
/// syntax says how to start it (the command line: its own executable, `agent --launched`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AgentProgram {
    /// The executable.
    pub program: PathBuf,
    /// Its arguments.
    pub args: Vec<std::ffi::OsString>,
}

/// What the launcher tells an agent first.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSetup {
    /// The version of this setup's fields ([`AgentSetup::VERSION`]); an agent refuses any other.
    pub version: u32,
    /// The scenario as run (a file the launcher wrote).
    pub scenario: PathBuf,
    /// The UAV this agent flies.
    pub uav: String,
    /// Mission seconds per wall-clock second.
    pub time_scale: f64,
    /// Faults on the links to teammates.
    pub faults: FaultConfig,
    /// The log file (JSON lines).
    pub log: PathBuf,
    /// Planner worker threads.
    pub threads: usize,
    /// How many times each boundary state is sent (`None`: every slot until the boundary).
    pub repeats: Option<usize>,
    /// The mission's signing key.
    pub key: Key,
    /// The launcher's staging directory, removed by the agent if the launcher dies.
    pub staging: Option<PathBuf>,
    /// The agent's own vehicle behind MAVLink, if it flies one (`udpout:…`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
}

impl AgentSetup {
    /// The version of the fields this build writes and reads.
    pub const VERSION: u32 = 1;
}

/// The agent's answer: the address it holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// Its socket's address.
    pub bound: SocketAddr,
}

/// What the launcher tells every agent once all are bound.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assignment {
    /// The team file (its TOML text), the same for every agent.
    pub team: String,
    /// Wall-clock time of mission time 0, ms since the Unix epoch.
    pub start_unix_ms: u64,
    /// When the launcher sent this, ms since the Unix epoch: no teammate signed anything of
    /// this mission before, so older frames are replays.
    pub not_before_unix_ms: u64,
}

/// One JSON line.
pub fn line<T: Serialize>(value: &T) -> Result<String, TeamError> {
    Ok(format!("{}\n", serde_json::to_string(value)?))
}

fn read_line<T: for<'de> Deserialize<'de>>(input: &mut impl BufRead, what: &str) -> Result<T, TeamError> {
    let mut text = String::new();
    let n = input.read_line(&mut text).map_err(|e| TeamError::io(format!("reading {what}"), e))?;
    if n == 0 {
        return Err(TeamError::Orphaned);
    }
    serde_json::from_str(&text).map_err(|e| TeamError::Handshake(format!("{what}: {e}")))
}

/// Removes a launcher's staging directory, only if it is one (it holds Umbra's output marker).
fn remove_staging(dir: &Path) {
    if dir.join(umbra::format::OUTPUT_MARKER).is_file() {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// Runs an agent that `umbra team` started: reads its setup from `input`, binds, reports on
/// `output`, reads its assignment, flies, and stops when `input` closes.
pub fn run_launched(mut input: impl BufRead + Send + 'static, output: &mut impl Write) -> Result<(), TeamError> {
    let setup: AgentSetup = read_line(&mut input, "the agent's setup")?;
    if setup.version != AgentSetup::VERSION {
        return Err(TeamError::Handshake(format!(
            "the agent's setup has version {}; this agent reads version {}",
            setup.version,
            AgentSetup::VERSION
        )));
    }
    let result = fly_launched(&setup, input, output);
    if let (Err(TeamError::Orphaned), Some(dir)) = (&result, &setup.staging) {
        remove_staging(dir);
    }
    result
}

fn fly_launched(
    setup: &AgentSetup,
    mut input: impl BufRead + Send + 'static,
    output: &mut impl Write,
) -> Result<(), TeamError> {
    setup.faults.validate()?;
    let text = std::fs::read_to_string(&setup.scenario).map_err(|e| TeamError::file(&setup.scenario, "read", e))?;
    let scenario = Scenario::from_toml_str(&text)?;
    let uav = scenario
        .uav_index(&setup.uav)
        .ok_or_else(|| TeamError::Input(format!("`{}` is not a UAV of {}", setup.uav, setup.scenario.display())))?;
    let socket = UdpSocket::bind(BIND).map_err(|e| TeamError::io(format!("cannot listen on {BIND}"), e))?;
    let bound = socket.local_addr().map_err(|e| TeamError::io("the agent's socket", e))?;
    output
        .write_all(line(&Bound { bound })?.as_bytes())
        .and_then(|()| output.flush())
        .map_err(|e| TeamError::io("reporting the agent's address", e))?;
    let assignment: Assignment = read_line(&mut input, "the agent's assignment")?;
    let team = TeamFile::parse(&assignment.team, &scenario)?;
    if team.addresses[uav] != bound {
        return Err(TeamError::Handshake(format!(
            "the team file gives `{}` the address {}, but the agent holds {bound}",
            setup.uav, team.addresses[uav]
        )));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    std::thread::spawn(move || {
        let mut sink = Vec::new();
        let _ = input.read_to_end(&mut sink);
        flag.store(true, Ordering::Relaxed);
    });
    let cfg = AgentConfig {
        scenario,
        uav,
        team,
        start_unix_ms: assignment.start_unix_ms,
        time_scale: setup.time_scale,
        faults: setup.faults,
        log: setup.log.clone(),
        threads: setup.threads.max(1),
        repeats: setup.repeats.unwrap_or(usize::MAX),
        key: setup.key.clone(),
        not_before: signing::timestamp_of_unix_ms(assignment.not_before_unix_ms),
        vehicle: setup.vehicle.clone(),
    };
    agent::run(&cfg, &socket, &stop)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An agent reads only the setup version it was built for: another version is refused
    /// before it binds or flies, naming both versions, and a setup without one is refused too.
    #[test]
    fn an_agent_refuses_a_setup_of_another_version() {
        let dir = tempfile::tempdir().unwrap();
        let setup = AgentSetup {
            version: AgentSetup::VERSION + 1,
            scenario: dir.path().join("scenario.toml"),
            uav: "uav1".into(),
            time_scale: 1.0,
            faults: FaultConfig::default(),
            log: dir.path().join("uav1.jsonl"),
            threads: 1,
            repeats: None,
            key: Key::random().unwrap(),
            staging: None,
            vehicle: None,
        };
        let text = line(&setup).unwrap();
        let mut out = Vec::new();
        match run_launched(std::io::Cursor::new(text.clone().into_bytes()), &mut out) {
            Err(TeamError::Handshake(m)) => {
                assert_eq!(m, "the agent's setup has version 2; this agent reads version 1");
            }
            other => panic!("expected a refused version, got {other:?}"),
        }
        assert!(out.is_empty(), "it answered before refusing");
        assert!(!setup.log.exists());
        let unversioned = text.replacen("\"version\":2,", "", 1);
        assert_ne!(unversioned, text);
        match run_launched(std::io::Cursor::new(unversioned.into_bytes()), &mut out) {
            Err(TeamError::Handshake(m)) => assert!(m.contains("version"), "{m}"),
            other => panic!("expected a refused setup, got {other:?}"),
        }
    }
}
