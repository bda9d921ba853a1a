//! `umbra team`: one agent process per UAV on loopback, faults on every link, the logs merged.
//!
//! The launcher writes the scenario as run into the run's directory and starts the agent
//! program its caller names ([`AgentProgram`], `umbra agent --launched` for the command line)
//! once per UAV, configuring each over its standard input
//! ([`crate::setup`]): each agent binds a free loopback port itself and reports it, so no
//! address is ever free between being chosen and being held. Once all have reported, the
//! launcher writes the team file and gives every agent the team and a common start time. It
//! shows progress, samples each agent's open file descriptors, threads and resident memory
//! (Linux `/proc`), and kills every agent it started when it stops, whether the mission
//! ended, an agent failed or hung, or the user pressed Ctrl-C. Agents watch their standard
//! input, so they also end (and remove the staging directory) when the launcher dies.

use crate::error::TeamError;
use crate::faults::FaultConfig;
use crate::merge::AgentLog;
use crate::setup::{AgentProgram, AgentSetup, Assignment, Bound};
use crate::signing::Key;
use crate::teamfile::TeamFile;
use std::io::{BufRead, BufReader, Write as _};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use umbra::Scenario;

/// How long an agent may take to start and report its address.
const START_TIMEOUT: Duration = Duration::from_secs(30);

/// How to run a team.
#[derive(Clone, Debug)]
pub struct LaunchConfig {
    /// The scenario as run.
    pub scenario: Scenario,
    /// The program that runs one agent, configured over its standard input.
    pub agent: AgentProgram,
    /// Where the team file, the scenario and the agents' logs go (`agents/NAME.jsonl`).
    pub dir: PathBuf,
    /// Mission seconds per wall-clock second.
    pub time_scale: f64,
    /// Faults on the agents' links.
    pub faults: FaultConfig,
    /// Where a ground station listens.
    pub ground_station: Option<SocketAddr>,
    /// Planner threads per agent.
    pub threads: usize,
    /// Kill (SIGKILL) this UAV's agent in the middle of this interval: (UAV index, interval).
    pub kill: Option<(usize, usize)>,
    /// How many times agents send each boundary state (`None`: every slot).
    pub repeats: Option<usize>,
    /// Print one progress line per interval on stderr.
    pub progress: bool,
    /// The mission's signing key.
    pub key: Key,
    /// Whether `dir` is a staging directory that the agents remove if the launcher dies.
    pub remove_if_orphaned: bool,
    /// Each agent's own vehicle: the program started once per UAV, before the agents.
    pub vehicles: Option<VehicleProgram>,
}

/// The program that runs one agent's vehicle behind MAVLink: it listens on a loopback port and
/// prints `listening on udpin:ADDRESS:PORT` on its standard output (the JSBSim vehicle of
/// `tools/vehicles/jsbsim_vehicle.py --uavs 1 --realtime` does), flies MAVLink system 1, and
/// exits when the launcher kills it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VehicleProgram {
    /// The executable.
    pub program: PathBuf,
    /// Its arguments.
    pub args: Vec<std::ffi::OsString>,
}

/// Starts one vehicle and waits for the address it listens on; its later output is drained.
fn start_vehicle(v: &VehicleProgram, uav: &str) -> Result<(Child, String), TeamError> {
    let failed =
        |reason: String| TeamError::AgentStart { uav: uav.to_string(), reason: format!("its vehicle: {reason}") };
    let mut child = Command::new(&v.program)
        .args(&v.args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| failed(format!("cannot start {}: {e}", v.program.display())))?;
    let (tx, rx) = mpsc::channel::<String>();
    for stream in [
        child.stdout.take().map(|o| Box::new(o) as Box<dyn std::io::Read + Send>),
        child.stderr.take().map(|o| Box::new(o) as Box<dyn std::io::Read + Send>),
    ]
    .into_iter()
    .flatten()
    {
        let tx = tx.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stream).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
    }
    let deadline = Instant::now() + START_TIMEOUT;
    let mut last = String::new();
    loop {
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(line) => {
                if let Some(addr) = line.strip_prefix("listening on udpin:") {
                    let addr = addr.split_whitespace().next().unwrap_or_default();
                    return Ok((child, format!("udpout:{addr}")));
                }
                last = line;
            }
            Err(_) => {
                if let Ok(Some(status)) = child.try_wait() {
                    return Err(failed(ended(status, &last)));
                }
                if Instant::now() >= deadline {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(failed(format!(
                        "it did not say where it listens within {} s",
                        START_TIMEOUT.as_secs()
                    )));
                }
            }
        }
    }
}

/// One sample of an agent's resources.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resources {
    /// Wall-clock seconds since the start of the mission.
    pub t_s: f64,
    /// The UAV.
    pub uav: usize,
    /// Open file descriptors.
    pub fds: usize,
    /// Threads.
    pub threads: usize,
    /// Resident memory, kB.
    pub rss_kb: u64,
}

/// What a team run produced.
#[derive(Clone, Debug)]
pub struct Launched {
    /// Each agent's log.
    pub logs: Vec<AgentLog>,
    /// Each agent's exit: `Some(code)`, or `None` when it was killed.
    pub exits: Vec<Option<i32>>,
    /// Resource samples.
    pub resources: Vec<Resources>,
    /// Wall-clock seconds of the mission (start to the last agent's exit).
    pub wall_s: f64,
}

/// Kills and reaps every child when dropped, then closes their standard inputs (so that no
/// agent takes the closing for its launcher's death while the launcher still runs).
struct Children {
    procs: Vec<Option<Child>>,
    inputs: Vec<Option<ChildStdin>>,
}

impl Drop for Children {
    fn drop(&mut self) {
        for c in self.procs.iter_mut().flatten() {
            let _ = c.kill();
            let _ = c.wait();
        }
        self.inputs.clear();
    }
}

/// A line an agent wrote, and on which stream.
enum Output {
    Out(String),
    Err(String),
}

fn proc_sample(pid: u32) -> Option<(usize, usize, u64)> {
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd")).ok()?.count();
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| {
        status.lines().find_map(|l| l.strip_prefix(name)).and_then(|v| v.split_whitespace().next()?.parse::<u64>().ok())
    };
    Some((fds, field("Threads:")? as usize, field("VmRSS:")?))
}

fn unix_ms() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64)
}

/// How an agent ended, in words, with its last line of error output.
fn ended(status: std::process::ExitStatus, last_err: &str) -> String {
    let how = match status.code() {
        Some(c) => format!("exited with status {c}"),
        None => "was killed by a signal".to_string(),
    };
    if last_err.is_empty() { how } else { format!("{how}: {last_err}") }
}

/// Runs the team; `interrupted` (Ctrl-C) stops it, killing every agent.
pub fn launch(cfg: &LaunchConfig, interrupted: &AtomicBool) -> Result<Launched, TeamError> {
    let s = &cfg.scenario;
    let n = s.uavs.len();
    let name = |i: usize| s.uavs[i].name.clone();
    let logs_dir = cfg.dir.join("agents");
    std::fs::create_dir_all(&logs_dir).map_err(|e| TeamError::file(&logs_dir, "create", e))?;
    let scenario_path = cfg.dir.join("scenario.toml");
    std::fs::write(&scenario_path, s.to_toml_string()).map_err(|e| TeamError::file(&scenario_path, "write", e))?;
    let mission_wall_s = s.mission.total_steps() as f64 * s.mission.slot_s / cfg.time_scale;
    let stems = umbra::format::names::uav_file_stems(s);
    let log_path = |i: usize| logs_dir.join(format!("{}.jsonl", stems[i]));

    // Start every agent's vehicle, if they fly their own, then every agent with its setup.
    let mut vehicles = Children { procs: Vec::new(), inputs: Vec::new() };
    let mut vehicle_urls: Vec<Option<String>> = vec![None; n];
    if let Some(v) = &cfg.vehicles {
        for (i, url) in vehicle_urls.iter_mut().enumerate() {
            let (child, at) = start_vehicle(v, &name(i))?;
            vehicles.procs.push(Some(child));
            *url = Some(at);
        }
    }
    let (tx, rx) = mpsc::channel::<(usize, Output)>();
    let mut children = Children { procs: Vec::with_capacity(n), inputs: Vec::with_capacity(n) };
    for i in 0..n {
        let mut child = Command::new(&cfg.agent.program)
            .args(&cfg.agent.args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| TeamError::io(format!("cannot start {} agent", cfg.agent.program.display()), e))?;
        for (stream, is_err) in [
            (child.stdout.take().map(|o| Box::new(o) as Box<dyn std::io::Read + Send>), false),
            (child.stderr.take().map(|o| Box::new(o) as Box<dyn std::io::Read + Send>), true),
        ] {
            let (tx, name) = (tx.clone(), name(i));
            if let Some(stream) = stream {
                std::thread::spawn(move || {
                    for line in BufReader::new(stream).lines().map_while(Result::ok) {
                        if is_err {
                            eprintln!("{name}: {line}");
                        }
                        if tx.send((i, if is_err { Output::Err(line) } else { Output::Out(line) })).is_err() {
                            return;
                        }
                    }
                });
            }
        }
        let setup = AgentSetup {
            version: AgentSetup::VERSION,
            scenario: scenario_path.clone(),
            uav: name(i),
            time_scale: cfg.time_scale,
            faults: cfg.faults,
            log: log_path(i),
            threads: cfg.threads,
            repeats: cfg.repeats,
            key: cfg.key.clone(),
            staging: cfg.remove_if_orphaned.then(|| cfg.dir.clone()),
            vehicle: vehicle_urls.get(i).cloned().flatten(),
        };
        let mut input = child.stdin.take();
        // An agent that died at once closes its pipe: that shows below as its exit.
        if let Some(pipe) = input.as_mut() {
            let _ = pipe.write_all(crate::setup::line(&setup)?.as_bytes()).and_then(|()| pipe.flush());
        }
        children.procs.push(Some(child));
        children.inputs.push(input);
    }
    drop(tx);

    // Every agent reports the address it holds.
    let mut last_err = vec![String::new(); n];
    let mut progress_lines: Vec<(usize, String)> = Vec::new();
    let mut bound: Vec<Option<SocketAddr>> = vec![None; n];
    let start_deadline = Instant::now() + START_TIMEOUT;
    while bound.iter().any(Option::is_none) {
        if interrupted.load(Ordering::Relaxed) {
            return Err(TeamError::Interrupted);
        }
        match rx.recv_timeout(Duration::from_millis(10)) {
            Ok((i, Output::Err(line))) => last_err[i] = line,
            Ok((i, Output::Out(line))) if bound[i].is_none() => match serde_json::from_str::<Bound>(&line) {
                Ok(b) => bound[i] = Some(b.bound),
                Err(_) => {
                    return Err(TeamError::AgentStart {
                        uav: name(i),
                        reason: format!("it answered `{line}` instead of its address"),
                    });
                }
            },
            Ok((i, Output::Out(line))) => progress_lines.push((i, line)),
            Err(_) => {}
        }
        for i in 0..n {
            if bound[i].is_none()
                && let Some(child) = children.procs[i].as_mut()
                && let Ok(Some(status)) = child.try_wait()
            {
                // Its last words may still be in the pipe.
                let until = Instant::now() + Duration::from_millis(500);
                while let Ok((j, out)) = rx.recv_timeout(until.saturating_duration_since(Instant::now())) {
                    if let (true, Output::Err(line)) = (j == i, out) {
                        last_err[i] = line;
                    }
                }
                return Err(TeamError::AgentStart { uav: name(i), reason: ended(status, &last_err[i]) });
            }
        }
        if Instant::now() >= start_deadline {
            let late = (0..n).find(|&i| bound[i].is_none()).map_or_else(String::new, name);
            return Err(TeamError::AgentStart {
                uav: late,
                reason: format!("it did not report its address within {} s", START_TIMEOUT.as_secs()),
            });
        }
    }
    let addresses: Vec<SocketAddr> = bound.into_iter().flatten().collect();
    if let Some(g) = cfg.ground_station.filter(|g| addresses.contains(g)) {
        return Err(TeamError::Input(format!("--ground-station {g}: an agent holds that address; choose another")));
    }
    let team = TeamFile { ground_station: cfg.ground_station, addresses };
    let team_text = team.to_toml(s);
    let team_path = cfg.dir.join("team.toml");
    std::fs::write(&team_path, &team_text).map_err(|e| TeamError::file(&team_path, "write", e))?;

    // Interval 0 is planned before the start: leave time for every agent to plan it.
    let lead_ms = 1500 + 250 * n as u64;
    let not_before_unix_ms = unix_ms();
    let start_unix_ms = not_before_unix_ms + lead_ms;
    let epoch = Instant::now() + Duration::from_millis(lead_ms);
    let assignment = crate::setup::line(&Assignment { team: team_text, start_unix_ms, not_before_unix_ms })?;
    for i in 0..n {
        let sent = children.inputs[i]
            .as_mut()
            .is_some_and(|p| p.write_all(assignment.as_bytes()).and_then(|()| p.flush()).is_ok());
        if !sent {
            return Err(TeamError::AgentStart { uav: name(i), reason: "its standard input closed".into() });
        }
    }

    let mut exits: Vec<Option<Option<i32>>> = vec![None; n];
    let mut resources = Vec::new();
    let mut next_sample = Instant::now();
    let mut reported = vec![0usize; s.mission.intervals];
    let mut adopted = vec![0usize; s.mission.intervals];
    let limit_s = mission_wall_s * 1.5 + 20.0;
    let deadline = epoch + Duration::from_secs_f64(limit_s);
    let kill_at = cfg.kill.map(|(i, k)| {
        let slots = k as f64 * s.mission.slots as f64 + 0.5 * s.mission.slots as f64;
        (i, epoch + Duration::from_secs_f64(slots * s.mission.slot_s / cfg.time_scale))
    });
    let mut killed = false;
    loop {
        if interrupted.load(Ordering::Relaxed) {
            return Err(TeamError::Interrupted);
        }
        let now = Instant::now();
        if let Some((i, at)) = kill_at
            && !killed
            && now >= at
        {
            if let Some(c) = children.procs[i].as_mut() {
                let _ = c.kill(); // SIGKILL
            }
            killed = true;
            if cfg.progress {
                eprintln!("killed the agent of {} (SIGKILL)", s.uavs[i].name);
            }
        }
        while let Ok((i, out)) = rx.try_recv() {
            match out {
                Output::Err(line) => last_err[i] = line,
                Output::Out(line) => progress_lines.push((i, line)),
            }
        }
        for (_, line) in progress_lines.drain(..) {
            let mut w = line.split_whitespace().skip(1);
            if let (Some("interval"), Some(k), Some(why)) =
                (w.next(), w.next().and_then(|k| k.parse::<usize>().ok()), w.next())
                && k < reported.len()
            {
                reported[k] += 1;
                adopted[k] += usize::from(why == "adopted");
                let alive = exits.iter().filter(|e| e.is_none()).count().max(1);
                if cfg.progress && reported[k] == alive {
                    eprintln!(
                        "interval {}/{}: {} of {n} agents flew the team's plan",
                        k + 1,
                        reported.len(),
                        adopted[k]
                    );
                }
            }
        }
        if now >= next_sample {
            let t_s = now.saturating_duration_since(epoch).as_secs_f64();
            for (i, c) in children.procs.iter().enumerate() {
                if let Some((fds, threads, rss_kb)) = c.as_ref().and_then(|c| proc_sample(c.id())) {
                    resources.push(Resources { t_s, uav: i, fds, threads, rss_kb });
                }
            }
            next_sample = now + Duration::from_millis(500);
        }
        for i in 0..n {
            if exits[i].is_none()
                && let Some(child) = children.procs[i].as_mut()
                && let Ok(Some(status)) = child.try_wait()
            {
                let by_launcher = killed && cfg.kill.is_some_and(|(k, _)| k == i);
                // An agent that stops with an error, or dies before the mission starts, is a
                // failed run; one killed mid-mission is a UAV the team flies without.
                if !by_launcher && status.code().is_some_and(|c| c != 0) {
                    return Err(TeamError::AgentFailed { uav: name(i), reason: ended(status, &last_err[i]) });
                }
                if !by_launcher && status.code().is_none() && now < epoch {
                    return Err(TeamError::AgentStart { uav: name(i), reason: ended(status, &last_err[i]) });
                }
                exits[i] = Some(status.code());
                children.procs[i] = None;
            }
        }
        if exits.iter().all(Option::is_some) {
            break;
        }
        if now >= deadline {
            let uavs = (0..n).filter(|&i| exits[i].is_none()).map(name).collect();
            return Err(TeamError::Hung { uavs, limit_s });
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let wall_s = Instant::now().saturating_duration_since(epoch).as_secs_f64();
    let exits: Vec<Option<i32>> = exits.into_iter().map(Option::flatten).collect();
    for (i, e) in exits.iter().enumerate() {
        let expected_kill = cfg.kill.is_some_and(|(k, _)| k == i);
        if e.is_none() && !expected_kill {
            eprintln!("warning: the agent of {} was killed by a signal; its log is merged as far as it goes", name(i));
        }
    }
    let logs = (0..n)
        .map(|i| {
            let p = log_path(i);
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            AgentLog::parse(&text, &p)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Launched { logs, exits, resources, wall_s })
}

/// resources.csv: `t_s,uav,fds,threads,rss_kb` ([`crate::merge::RESOURCES_COLUMNS`]).
pub fn resources_csv(s: &Scenario, r: &[Resources]) -> Vec<u8> {
    let header: Vec<&str> = crate::merge::RESOURCES_COLUMNS.iter().map(|c| c.name).collect();
    let mut out = format!("{}\n", header.join(",")).into_bytes();
    for x in r {
        let _ = writeln!(out, "{},{},{},{},{}", x.t_s, s.uavs[x.uav].name, x.fds, x.threads, x.rss_kb);
    }
    out
}

/// Reads a file given on the command line (a bad-input error names it).
pub fn read(path: &Path) -> Result<String, TeamError> {
    std::fs::read_to_string(path).map_err(|e| TeamError::Input(format!("{}: cannot read: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The launcher starts exactly the program and arguments it is given, configures it with
    /// one typed line on its standard input, and gives each UAV a log of its own, even where
    /// two names map to one file name. Each stand-in agent (a shell script) records its
    /// arguments and its setup line (whole, by a rename), waits (up to 10 s) until all three
    /// have, then refuses to start, which fails the launch naming its UAV.
    #[test]
    fn agents_are_the_callers_program_configured_by_a_typed_setup_and_log_apart() {
        let dir = tempfile::tempdir().unwrap();
        let record = dir.path().join("record");
        std::fs::create_dir(&record).unwrap();
        let script = "d=$0\nIFS= read -r setup\nprintf '%s %s\\n%s\\n' \"$#\" \"$1\" \"$setup\" > \"$d/$$.tmp\"\n\
                      mv \"$d/$$.tmp\" \"$d/$$.txt\"\ni=0\n\
                      while [ \"$(ls \"$d\" | grep -c txt)\" -lt 3 ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i+1)); done\n\
                      echo stand-in >&2\nexit 3\n";
        let mut scenario = Scenario::from_toml_str(umbra::scenarios::CASE5).unwrap();
        scenario.uavs[0].name = "uav 1".into();
        scenario.uavs[1].name = "uav_1".into();
        let run = dir.path().join("run");
        std::fs::create_dir(&run).unwrap();
        let cfg = LaunchConfig {
            scenario: scenario.clone(),
            agent: AgentProgram {
                program: "/bin/sh".into(),
                args: vec!["-c".into(), script.into(), record.clone().into(), "given-argument".into()],
            },
            dir: run.clone(),
            time_scale: 50.0,
            faults: FaultConfig::default(),
            ground_station: None,
            threads: 1,
            kill: None,
            repeats: Some(2),
            progress: false,
            key: Key::random().unwrap(),
            remove_if_orphaned: false,
            vehicles: None,
        };
        match launch(&cfg, &AtomicBool::new(false)) {
            Err(TeamError::AgentStart { uav, reason }) => {
                assert!(scenario.uav_index(&uav).is_some(), "{uav}");
                assert!(reason.contains("exited with status 3"), "{reason}");
            }
            other => panic!("expected the stand-in agent to fail the start, got {:?}", other.map(|l| l.exits)),
        }
        let records: Vec<String> =
            std::fs::read_dir(&record).unwrap().map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap()).collect();
        assert_eq!(records.len(), 3, "{records:?}");
        // By hand: `uav 1` → `uav_1`; `uav_1` is then taken, so the second is `uav_1-2`.
        let stems = ["uav_1", "uav_1-2", "uav3"];
        let mut seen = Vec::new();
        for r in &records {
            let (args, line) = r.split_once('\n').unwrap();
            assert_eq!(args, "1 given-argument");
            let setup: AgentSetup = serde_json::from_str(line.trim_end()).unwrap();
            assert_eq!(setup.version, AgentSetup::VERSION);
            assert_eq!(setup.scenario, run.join("scenario.toml"));
            assert_eq!((setup.threads, setup.repeats, setup.time_scale, setup.staging), (1, Some(2), 50.0, None));
            let i = scenario.uav_index(&setup.uav).unwrap();
            assert_eq!(setup.log, run.join("agents").join(format!("{}.jsonl", stems[i])));
            seen.push(i);
        }
        seen.sort();
        assert_eq!(seen, [0, 1, 2]);
    }
}
