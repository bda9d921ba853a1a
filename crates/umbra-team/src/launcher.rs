//! `umbra team`: one agent process per UAV on loopback, faults on every link, the logs merged.
//!
//! The launcher picks a free loopback port per agent, writes the team file and the scenario
//! as run into the run's directory, starts `umbra agent` once per UAV with a common start
//! time, shows progress, samples each agent's open file descriptors, threads and resident
//! memory (Linux `/proc`), and kills every agent it started when it stops, whether the
//! mission ended, an agent hung, or the user pressed Ctrl-C. Agents watch their standard input,
//! so they also end when the launcher dies.

use crate::faults::FaultConfig;
use crate::merge::AgentLog;
use crate::teamfile::TeamFile;
use std::io::{BufRead, BufReader, Write as _};
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use umbra::Scenario;

/// How to run a team.
#[derive(Clone, Debug)]
pub struct LaunchConfig {
    /// The scenario as run.
    pub scenario: Scenario,
    /// The `umbra` executable that runs `umbra agent`.
    pub exe: PathBuf,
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

/// Kills and reaps every child when dropped.
struct Children(Vec<Option<Child>>);

impl Drop for Children {
    fn drop(&mut self) {
        for c in self.0.iter_mut().flatten() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn free_ports(n: usize) -> Result<Vec<SocketAddr>, String> {
    let sockets: Vec<UdpSocket> =
        (0..n).map(|_| UdpSocket::bind("127.0.0.1:0")).collect::<Result<_, _>>().map_err(|e| e.to_string())?;
    sockets.iter().map(|s| s.local_addr().map_err(|e| e.to_string())).collect()
}

fn proc_sample(pid: u32) -> Option<(usize, usize, u64)> {
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd")).ok()?.count();
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| {
        status.lines().find_map(|l| l.strip_prefix(name)).and_then(|v| v.split_whitespace().next()?.parse::<u64>().ok())
    };
    Some((fds, field("Threads:")? as usize, field("VmRSS:")?))
}

/// Runs the team; `interrupted` (Ctrl-C) stops it, killing every agent.
pub fn launch(cfg: &LaunchConfig, interrupted: &AtomicBool) -> Result<Launched, String> {
    let s = &cfg.scenario;
    let n = s.uavs.len();
    let team = TeamFile { ground_station: cfg.ground_station, addresses: free_ports(n)? };
    let logs_dir = cfg.dir.join("agents");
    std::fs::create_dir_all(&logs_dir).map_err(|e| format!("{}: {e}", logs_dir.display()))?;
    let team_path = cfg.dir.join("team.toml");
    std::fs::write(&team_path, team.to_toml(s)).map_err(|e| format!("{}: {e}", team_path.display()))?;
    let scenario_path = cfg.dir.join("scenario.toml");
    std::fs::write(&scenario_path, s.to_toml_string()).map_err(|e| format!("{}: {e}", scenario_path.display()))?;
    // Interval 0 is planned before the start: leave time for every agent to start and plan it.
    let lead_ms = 1500 + 250 * n as u64;
    let now_ms = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
    let start_unix_ms = now_ms + lead_ms;
    let epoch = Instant::now() + Duration::from_millis(lead_ms);
    let mission_wall_s = s.mission.total_steps() as f64 * s.mission.slot_s / cfg.time_scale;

    let (tx, rx) = mpsc::channel::<(usize, String)>();
    let mut children = Children(Vec::with_capacity(n));
    let log_path = |i: usize| logs_dir.join(format!("{}.jsonl", crate::file_name(&s.uavs[i].name)));
    for i in 0..n {
        let f = &cfg.faults;
        let mut child = Command::new(&cfg.exe)
            .arg("agent")
            .arg(&scenario_path)
            .args(["--uav", &s.uavs[i].name, "--team"])
            .arg(&team_path)
            .args(["--start-unix-ms", &start_unix_ms.to_string(), "--time-scale", &cfg.time_scale.to_string()])
            .args(["--loss", &f.loss.to_string(), "--delay-ms", &f.delay_ms.to_string()])
            .args(["--jitter-ms", &f.jitter_ms.to_string(), "--fault-seed", &f.seed.to_string()])
            .args(["--threads", &cfg.threads.to_string(), "--watch-stdin", "--log"])
            .arg(log_path(i))
            .args(cfg.repeats.map(|r| format!("--repeats={r}")))
            .args(["--acceptance", if s.planner.robust { "robust" } else { "plain" }])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start {} agent: {e}", cfg.exe.display()))?;
        for (stream, is_err) in [
            (child.stdout.take().map(|o| Box::new(o) as Box<dyn std::io::Read + Send>), false),
            (child.stderr.take().map(|o| Box::new(o) as Box<dyn std::io::Read + Send>), true),
        ] {
            let (tx, name) = (tx.clone(), s.uavs[i].name.clone());
            if let Some(stream) = stream {
                std::thread::spawn(move || {
                    for line in BufReader::new(stream).lines().map_while(Result::ok) {
                        if is_err {
                            eprintln!("{name}: {line}");
                        } else if tx.send((i, line)).is_err() {
                            return;
                        }
                    }
                });
            }
        }
        children.0.push(Some(child));
    }
    drop(tx);

    let mut exits: Vec<Option<Option<i32>>> = vec![None; n];
    let mut resources = Vec::new();
    let mut next_sample = Instant::now();
    let mut reported = vec![0usize; s.mission.intervals];
    let mut adopted = vec![0usize; s.mission.intervals];
    let deadline = epoch + Duration::from_secs_f64(mission_wall_s * 1.5 + 20.0);
    let kill_at = cfg.kill.map(|(i, k)| {
        let slots = k as f64 * s.mission.slots as f64 + 0.5 * s.mission.slots as f64;
        (i, epoch + Duration::from_secs_f64(slots * s.mission.slot_s / cfg.time_scale))
    });
    let mut killed = false;
    loop {
        if interrupted.load(Ordering::Relaxed) {
            return Err("interrupted: stopped every agent; nothing written".into());
        }
        let now = Instant::now();
        if let Some((i, at)) = kill_at
            && !killed
            && now >= at
        {
            if let Some(c) = children.0[i].as_mut() {
                let _ = c.kill(); // SIGKILL
            }
            killed = true;
            if cfg.progress {
                eprintln!("killed the agent of {} (SIGKILL)", s.uavs[i].name);
            }
        }
        while let Ok((i, line)) = rx.try_recv() {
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
            let _ = i;
        }
        if now >= next_sample {
            let t_s = now.saturating_duration_since(epoch).as_secs_f64();
            for (i, c) in children.0.iter().enumerate() {
                if let Some((fds, threads, rss_kb)) = c.as_ref().and_then(|c| proc_sample(c.id())) {
                    resources.push(Resources { t_s, uav: i, fds, threads, rss_kb });
                }
            }
            next_sample = now + Duration::from_millis(500);
        }
        for (i, c) in children.0.iter_mut().enumerate() {
            if exits[i].is_none()
                && let Some(child) = c
                && let Ok(Some(status)) = child.try_wait()
            {
                exits[i] = Some(status.code());
                *c = None;
            }
        }
        if exits.iter().all(Option::is_some) {
            break;
        }
        if now >= deadline {
            let late: Vec<&str> = (0..n).filter(|&i| exits[i].is_none()).map(|i| s.uavs[i].name.as_str()).collect();
            return Err(format!(
                "agents {} did not finish within {:.0} s; stopped them",
                late.join(", "),
                mission_wall_s * 1.5 + 20.0
            ));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let wall_s = Instant::now().saturating_duration_since(epoch).as_secs_f64();
    let exits: Vec<Option<i32>> = exits.into_iter().map(Option::flatten).collect();
    for (i, e) in exits.iter().enumerate() {
        let expected_kill = cfg.kill.is_some_and(|(k, _)| k == i);
        if *e != Some(0) && !expected_kill {
            eprintln!("warning: the agent of {} ended with {e:?}; its log is merged as far as it goes", s.uavs[i].name);
        }
    }
    let logs = (0..n)
        .map(|i| {
            let p = log_path(i);
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            AgentLog::parse(&text).map_err(|e| format!("{}: {e}", p.display()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Launched { logs, exits, resources, wall_s })
}

/// resources.csv: `t_s,uav,fds,threads,rss_kb`.
pub fn resources_csv(s: &Scenario, r: &[Resources]) -> Vec<u8> {
    let mut out = b"t_s,uav,fds,threads,rss_kb\n".to_vec();
    for x in r {
        let _ = writeln!(out, "{},{},{},{},{}", x.t_s, s.uavs[x.uav].name, x.fds, x.threads, x.rss_kb);
    }
    out
}

/// Reads a file for a bad-input message.
pub fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))
}
