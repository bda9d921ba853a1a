//! `umbra team` and `umbra agent`: real agent processes on loopback UDP, compared with
//! `umbra run`, under injected faults, with an agent killed, watched by pymavlink, and bad input;
//! `security` has the adversaries (a local process that races for a UAV's address, forges and
//! replays frames), an agent that cannot start, and liveness without loss.

use crate::common::{gone, metrics, repo_string as repo, text, umbra};
use crate::python_env;
mod security;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;
use umbra_team::signing::Key;

/// A fresh signing key in a file of `dir` (64 hex digits, mode 0600).
fn key_file(dir: &Path) -> (PathBuf, Key) {
    use std::io::Write as _;
    use std::os::unix::fs::OpenOptionsExt as _;
    let key = Key::random().unwrap();
    let path = dir.join("team.key");
    let mut f = std::fs::OpenOptions::new().write(true).create_new(true).mode(0o600).open(&path).unwrap();
    writeln!(f, "{}", key.to_hex()).unwrap();
    (path, key)
}

/// A child process killed (and reaped) when dropped, also when the test fails.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Case 5 at 50× real time: three agent processes, every plan agreed, E = 1, and the trajectory
/// byte for byte `umbra run`'s (plain acceptance: the scenario as it is; robust: the scenario
/// as the team ran it, `planner.robust = true`).
#[test]
fn a_fault_free_team_flies_exactly_what_umbra_run_flies() {
    let dir = tempfile::tempdir().unwrap();
    let case5 = repo("scenarios/paper/case5.toml");
    for acceptance in ["plain", "robust"] {
        let team = dir.path().join(format!("team-{acceptance}"));
        let o = umbra(&[
            "team",
            &case5,
            "--time-scale",
            "50",
            "--acceptance",
            acceptance,
            "--ground-station",
            "none",
            "--out",
            team.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let m = metrics(&team);
        assert_eq!(m["team"]["agents"], 3);
        assert_eq!(m["team"]["agreement_ratio"], 1.0, "{}", m["team"]);
        assert_eq!(m["team"]["same_snapshot_plan_mismatches"], 0);
        assert_eq!(m["team"]["deadline_misses"], 0);
        assert!(m["team"]["exits"].as_array().unwrap().iter().all(|e| e["code"] == 0));
        assert_eq!(m["eavesdropping_ratio"], 1.0);
        // The independent evaluator agrees.
        let scenario = team.join("scenario.toml");
        let e =
            umbra(&["evaluate", scenario.to_str().unwrap(), team.join("trajectory.csv").to_str().unwrap(), "--json"]);
        assert!(e.status.success(), "{}", text(&e));
        let ev: serde_json::Value = serde_json::from_slice(&e.stdout).unwrap();
        assert_eq!(ev["eavesdropping_ratio"], 1.0);
        assert_eq!(ev["violations"]["total"], 0);
        // The same scenario in one process.
        let run = dir.path().join(format!("run-{acceptance}"));
        let source = if acceptance == "plain" { case5.clone() } else { scenario.to_string_lossy().into_owned() };
        let o = umbra(&["run", &source, "--out", run.to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o));
        let (a, b) =
            (std::fs::read(team.join("trajectory.csv")).unwrap(), std::fs::read(run.join("trajectory.csv")).unwrap());
        assert!(a == b, "{acceptance}: trajectory.csv differs from umbra run's");
        assert_eq!(
            std::fs::read(team.join("intervals.csv")).unwrap(),
            std::fs::read(run.join("intervals.csv")).unwrap()
        );
        // team.csv: one row per agent and interval, each with the same snapshot and plan hash.
        let csv = std::fs::read_to_string(team.join("team.csv")).unwrap();
        let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), 30);
        for k in 0..10 {
            let r: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == k.to_string()).collect();
            assert!(r.iter().all(|x| x[4] == r[0][4] && x[5] == r[0][5] && x[6] == "true"), "{r:?}");
        }
        // The short form of the soak: sockets and threads do not change while the team flies.
        let res = resources(&team, 0.5);
        assert_eq!(res.len(), 3);
        for (uav, fds, threads, _) in res {
            assert!(fds.0 == fds.1 && threads.0 == threads.1, "{uav}: fds {fds:?}, threads {threads:?}");
        }
    }
    // Robust acceptance flies other plans, as safe, and costs little disguise here: on this
    // seed D is 20.727 (plain) and 20.730 (robust); the local improvement's path, not only the
    // tighter acceptance, decides which is larger.
    let d = |p: &str| metrics(&dir.path().join(p))["mean_disguise"].as_f64().unwrap();
    assert!(d("run-plain") != d("run-robust"), "the acceptance changes nothing: {}", d("run-plain"));
    assert!(
        (d("run-plain") - d("run-robust")).abs() < 0.02 * d("run-plain"),
        "{} vs {}",
        d("run-plain"),
        d("run-robust")
    );
}

/// Loss, delay and jitter with a single announcement of each boundary state, so that agents
/// miss snapshots and fly their fallbacks: (10)–(12) hold at every slot and between slots
/// whichever agents adopted, and every fallback is in team.csv and intervals.csv.
#[test]
fn lost_snapshots_leave_the_team_safe_and_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c6");
    let o = umbra(&[
        "team",
        &repo("scenarios/paper/case6.toml"),
        "--set",
        "mission.intervals=6",
        "--time-scale",
        "50",
        "--loss",
        "0.3",
        "--delay-ms",
        "5",
        "--jitter-ms",
        "5",
        "--repeats",
        "1",
        "--fault-seed",
        "3",
        "--ground-station",
        "none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let m = metrics(&out);
    assert_eq!(m["violations"]["total"], 0, "{}", m["violations"]);
    assert_eq!(m["continuous"]["violations"]["total"], 0, "{}", m["continuous"]["violations"]);
    let t = &m["team"];
    let fallbacks = t["fallbacks"].as_u64().unwrap();
    assert!(fallbacks > 0 && t["agreement_ratio"].as_f64().unwrap() < 1.0, "{t}");
    assert!(t["messages"]["dropped_by_faults"].as_u64().unwrap() > 0);
    let csv = std::fs::read_to_string(out.join("team.csv")).unwrap();
    let not_adopted = csv.lines().skip(1).filter(|l| l.split(',').nth(6) == Some("false")).count();
    assert_eq!(not_adopted as u64, fallbacks);
    let intervals = std::fs::read_to_string(out.join("intervals.csv")).unwrap();
    assert_eq!(intervals.matches("fallback:").count() as u64, fallbacks);
    // Mixed intervals happen: some agents flew the plan while others loitered.
    let mixed = (0..6).any(|k| {
        let col: Vec<&str> = csv
            .lines()
            .skip(1)
            .filter(|l| l.starts_with(&format!("{k},")))
            .filter_map(|l| l.split(',').nth(6))
            .collect();
        col.contains(&"true") && col.contains(&"false")
    });
    assert!(mixed, "{csv}");
}

/// One agent of Case 6 killed (SIGKILL) during interval 3: the survivors loiter (their snapshots
/// stay incomplete), the dead UAV is assumed to finish its interval and loiter its circle, the
/// flown trajectory is feasible, and the outputs say who stopped when.
#[test]
fn killing_an_agent_leaves_the_survivors_safe() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("kill");
    let o = umbra(&[
        "team",
        &repo("scenarios/paper/case6.toml"),
        "--set",
        "mission.intervals=6",
        "--time-scale",
        "50",
        "--kill",
        "uav3@3",
        "--ground-station",
        "none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("uav3") && text(&o).contains("stopped at step"), "{}", text(&o));
    let m = metrics(&out);
    assert_eq!(m["violations"]["total"], 0, "{}", m["violations"]);
    assert_eq!(m["continuous"]["violations"]["total"], 0);
    let dead = m["team"]["dead"].as_array().unwrap();
    assert_eq!(dead.len(), 1);
    assert_eq!(dead[0]["uav"], "uav3");
    let from = dead[0]["from_step"].as_u64().unwrap();
    // Killed in the middle of interval 3 (steps 46–60), after it had announced its state for
    // boundary 4: the survivors still plan interval 4 (checked against uav3 loitering), then
    // miss its state for boundary 5 and loiter from there on.
    assert!((46..=60).contains(&from), "{from}");
    let csv = std::fs::read_to_string(out.join("team.csv")).unwrap();
    let row = |k: usize, uav: &str| csv.lines().find(|l| l.starts_with(&format!("{k},{uav},"))).unwrap().to_string();
    assert!(row(4, "uav3").contains(",dead,"), "{csv}");
    assert!(row(4, "uav1").contains(",adopted,"), "{csv}");
    for uav in ["uav1", "uav2", "uav4", "uav5"] {
        let r = row(5, uav);
        assert!(r.contains(",false,uav3,") && r.contains("incomplete-snapshot"), "{r}");
    }
}

/// pymavlink as an independent ground station holding the mission's key: every frame it takes
/// has a good signature by pymavlink's own check; every UAV's heartbeat, and every position and
/// yaw of every step equal to trajectory.csv's in NED, rounded to float32. Three forgeries sent
/// to it after the mission (unsigned, signed with another key, and a correctly signed frame
/// with an old timestamp), each a position of step 0 that would change the comparison, are all
/// rejected.
#[test]
fn pymavlink_sees_every_uav_and_the_merged_trajectory() {
    let Some(python) = python_env::python("team::pymavlink_sees_every_uav_and_the_merged_trajectory") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gcs");
    let (key_path, key) = key_file(dir.path());
    let port = std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let mut child = Command::new(&python)
        .arg(repo("tools/team/ground_station.py"))
        .args(["--port", &port.to_string(), "--run", out.to_str().unwrap(), "--uavs", "3", "--slot-s", "1"])
        .args(["--idle-s", "2", "--timeout-s", "90", "--key-file", key_path.to_str().unwrap()])
        .env("MAVLINK20", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let gcs = Guard(child);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    assert_eq!(rx.recv_timeout(Duration::from_secs(30)).as_deref(), Ok("listening"));
    let o = umbra(&[
        "team",
        &repo("scenarios/paper/case5.toml"),
        "--set",
        "mission.intervals=3",
        "--time-scale",
        "20",
        "--ground-station",
        &format!("127.0.0.1:{port}"),
        "--key",
        key_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let sender = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    for forged in security::forged_positions(&key) {
        sender.send_to(&forged, ("127.0.0.1", port)).unwrap();
    }
    let verdict = rx.recv_timeout(Duration::from_secs(60)).expect("the ground station reports");
    let mut gcs = gcs;
    let status = gcs.0.wait().unwrap();
    let v: serde_json::Value = serde_json::from_str(&verdict).unwrap();
    assert!(status.success(), "{v}");
    assert_eq!(v["every_uav_heartbeat"], true);
    assert_eq!(v["positions_compared"], 3 * 46);
    assert_eq!(v["max_difference"], 0.0);
    eprintln!("ground station: {v}");
    assert_eq!(v["every_accepted_frame_signed"], true, "{v}");
    assert!(v["accepted"].as_u64().unwrap() >= 3 * 46 * 2, "{v}");
    let rejected: u64 = v["rejected"].as_object().unwrap().values().map(|c| c.as_u64().unwrap()).sum();
    assert_eq!(rejected, 3, "{v}");
}

/// Bad input: exit 2, the option or file and key named, nothing written.
#[test]
fn bad_team_input_is_refused_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let case5 = repo("scenarios/paper/case5.toml");
    let out = dir.path().join("never");
    for (args, needle) in [
        (vec!["--loss", "1.5"], "--loss"),
        (vec!["--delay-ms", "-3"], "--delay-ms"),
        (vec!["--time-scale", "0"], "--time-scale"),
        (vec!["--kill", "uav9@2"], "--kill"),
        (vec!["--kill", "uav1@99"], "--kill"),
        (vec!["--acceptance", "maybe"], "--acceptance"),
        (vec!["--ground-station", "nowhere"], "--ground-station"),
        (vec!["--execution", "mavlink"], "mavlink"),
        (vec!["--repeats", "0"], "--repeats"),
    ] {
        let mut a = vec!["team", case5.as_str(), "--out", out.to_str().unwrap()];
        a.extend(args.iter().copied());
        let o = umbra(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{args:?}: {}", text(&o));
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // A planner that refuses the scenario (complete-certified with moving nodes) stops the
    // team before any agent starts.
    let convoy = repo("scenarios/extensions/convoy.toml");
    let o = umbra(&["team", &convoy, "--set", "planner.kind=\"complete-certified\"", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("complete-certified") && text(&o).contains("node[0].track"), "{}", text(&o));
    assert!(!out.exists());
    // Key files: missing, not private, not a key.
    let (key, _) = key_file(dir.path());
    let open = dir.path().join("open.key");
    std::fs::write(&open, Key::random().unwrap().to_hex()).unwrap();
    let short = dir.path().join("short.key");
    std::fs::write(&short, "abcd").unwrap();
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o644)).unwrap();
        std::fs::set_permissions(&short, std::fs::Permissions::from_mode(0o600)).unwrap();
    }
    let missing = dir.path().join("missing.key");
    for (file, needle) in [(&missing, "cannot read"), (&open, "chmod 600"), (&short, "64 hex digits")] {
        let o = umbra(&["team", case5.as_str(), "--key", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains(file.to_str().unwrap()) && text(&o).contains(needle), "{}", text(&o));
        assert!(!out.exists());
    }
    let team = dir.path().join("team.toml");
    std::fs::write(&team, "[[agent]]\nuav = \"uav1\"\naddress = \"127.0.0.1:1\"\n").unwrap();
    let agent = |uav: &str, key: &Path| {
        umbra(&[
            "agent",
            &case5,
            "--uav",
            uav,
            "--team",
            team.to_str().unwrap(),
            "--start-unix-ms",
            "0",
            "--key",
            key.to_str().unwrap(),
        ])
    };
    let o = agent("uav1", &key);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("team.toml") && text(&o).contains("uav2"), "{}", text(&o));
    let o = agent("uav7", &key);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("--uav"), "{}", text(&o));
    let o = agent("uav1", &open);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("chmod 600"), "{}", text(&o));
    // A hand-started agent without a key is refused.
    let o = umbra(&["agent", &case5, "--uav", "uav1", "--team", team.to_str().unwrap(), "--start-unix-ms", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("--key"), "{}", text(&o));
}

/// The agents' pids, from their logs in the launcher's staging directory beside `out`.
fn agent_pids(out: &Path, n: usize) -> Vec<u32> {
    let t0 = std::time::Instant::now();
    while t0.elapsed() < Duration::from_secs(20) {
        if let Some(dir) = staging_dir(out) {
            let pids: Vec<u32> = std::fs::read_dir(dir.join("agents"))
                .into_iter()
                .flatten()
                .flatten()
                .filter_map(|e| std::fs::read_to_string(e.path()).ok())
                .filter_map(|t| serde_json::from_str::<serde_json::Value>(t.lines().next()?).ok())
                .filter_map(|v| v["pid"].as_u64().map(|p| p as u32))
                .collect();
            if pids.len() == n {
                return pids;
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    panic!("the agents did not start");
}

fn wait_gone(pids: &[u32]) -> bool {
    let t0 = std::time::Instant::now();
    while t0.elapsed() < Duration::from_secs(10) {
        if pids.iter().all(|&p| gone(p)) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

/// The launcher's staging directory beside `out`, if any.
fn staging_dir(out: &Path) -> Option<PathBuf> {
    std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.file_name().is_some_and(|f| f.to_string_lossy().contains("umbra-tmp")))
}

/// Ctrl-C (SIGINT to the launcher) stops every agent and writes nothing; a launcher killed
/// outright (SIGKILL) leaves no agent behind either (they watch their standard input), and
/// no staging directory: the agents remove it when their standard input closes.
#[test]
fn the_launcher_leaves_no_agent_behind() {
    for signal in ["-INT", "-KILL"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("never");
        let launcher = Command::new(env!("CARGO_BIN_EXE_umbra"))
            .args(["team", &repo("scenarios/paper/case5.toml"), "--time-scale", "1", "--ground-station", "none"])
            .args(["--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut launcher = Guard(launcher);
        let pids = agent_pids(&out, 3);
        let ok = Command::new("kill").args([signal, &launcher.0.id().to_string()]).status().unwrap();
        assert!(ok.success());
        let status = launcher.0.wait().unwrap();
        assert!(!status.success(), "{signal}: {status:?}");
        assert!(wait_gone(&pids), "{signal}: agents {pids:?} still running");
        assert!(!out.exists(), "{signal}: wrote {}", out.display());
        let t0 = std::time::Instant::now();
        while staging_dir(&out).is_some() && t0.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(50));
        }
        assert_eq!(staging_dir(&out), None, "{signal}: the staging directory outlived the launcher");
    }
}

/// A launcher SIGKILLed together with its agents (agents stopped first, so none can clean up)
/// leaves its staging directory behind; the next `umbra team` into the same output removes it,
/// and only it: a staging directory of a process still running, and one without Umbra's
/// output marker, are left alone.
#[test]
fn the_next_run_removes_a_staging_directory_left_by_a_killed_team() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("team");
    let launcher = Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(["team", &repo("scenarios/paper/case5.toml"), "--time-scale", "1", "--ground-station", "none"])
        .args(["--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut launcher = Guard(launcher);
    let pids = agent_pids(&out, 3);
    let left = staging_dir(&out).unwrap();
    let signal = |sig: &str, pids: &[u32]| {
        let ids: Vec<String> = pids.iter().map(u32::to_string).collect();
        assert!(Command::new("kill").arg(sig).args(&ids).status().unwrap().success());
    };
    signal("-STOP", &pids);
    signal("-KILL", &[launcher.0.id()]);
    launcher.0.wait().unwrap();
    signal("-KILL", &pids);
    assert!(wait_gone(&pids), "agents {pids:?} still running");
    assert!(left.join(".umbra-output").is_file(), "{} is gone already", left.display());
    // Decoys: a live process's staging directory (this test's), and an unmarked one of a dead pid.
    let live = dir.path().join(format!(".team.umbra-tmp-{}", std::process::id()));
    std::fs::create_dir(&live).unwrap();
    std::fs::write(live.join(".umbra-output"), "written by umbra\n").unwrap();
    let mut dead = Command::new("true").spawn().unwrap();
    let dead_pid = dead.id();
    dead.wait().unwrap();
    let unmarked = dir.path().join(format!(".team.umbra-tmp-{dead_pid}"));
    std::fs::create_dir(&unmarked).unwrap();
    let o = umbra(&[
        "team",
        &repo("scenarios/paper/case5.toml"),
        "--set",
        "mission.intervals=2",
        "--time-scale",
        "50",
        "--ground-station",
        "none",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!left.exists(), "{} outlived the next run", left.display());
    assert!(live.is_dir() && unmarked.is_dir(), "a directory that was not stale was removed");
    assert!(out.join("trajectory.csv").is_file());
}

/// Per agent, from resources.csv: (fds min, max), (threads min, max), RSS median of the first
/// and of the last tenth of the samples at or after `from_s`, kB.
/// (UAV, (fds min, max), (threads min, max), (RSS first tenth, last tenth)).
type Usage = (String, (u64, u64), (u64, u64), (u64, u64));

fn resources(out: &Path, from_s: f64) -> Vec<Usage> {
    let csv = std::fs::read_to_string(out.join("resources.csv")).unwrap();
    let mut by: std::collections::BTreeMap<String, Vec<[u64; 3]>> = Default::default();
    for l in csv.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        if f[0].parse::<f64>().unwrap() >= from_s {
            by.entry(f[1].to_string()).or_default().push([f[2], f[3], f[4]].map(|x| x.parse().unwrap()));
        }
    }
    let median = |v: &[u64]| {
        let mut v = v.to_vec();
        v.sort_unstable();
        v[v.len() / 2]
    };
    by.into_iter()
        .map(|(uav, s)| {
            let col = |c: usize| s.iter().map(|x| x[c]).collect::<Vec<_>>();
            let (fds, threads, rss) = (col(0), col(1), col(2));
            let tenth = (rss.len() / 10).max(1);
            (
                uav,
                (*fds.iter().min().unwrap(), *fds.iter().max().unwrap()),
                (*threads.iter().min().unwrap(), *threads.iter().max().unwrap()),
                (median(&rss[..tenth]), median(&rss[rss.len() - tenth..])),
            )
        })
        .collect()
}

/// A 2-hour mission (480 intervals of Case 5) at 100× real time: every agent keeps the same
/// open sockets and files and the same threads throughout, and its memory flat (the last
/// tenth's median within 10 % + 1 MB of the first tenth's), E = 1, every plan agreed.
///
///     cargo test --release -p umbra-cli --test suite team:: -- --ignored --nocapture
#[test]
#[ignore = "long: 2 hours of mission time at 100× (about 75 s); run with --ignored"]
fn a_two_hour_team_mission_keeps_sockets_threads_and_memory_flat() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("soak");
    let t = std::time::Instant::now();
    let o = umbra(&[
        "team",
        &repo("scenarios/paper/case5.toml"),
        "--set",
        "mission.intervals=480",
        "--time-scale",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let m = metrics(&out);
    println!(
        "{} s of mission in {:.1} s: E {}, agreement {}, deadline misses {}, plan_ms {}",
        480 * 15,
        t.elapsed().as_secs_f64(),
        m["eavesdropping_ratio"],
        m["team"]["agreement_ratio"],
        m["team"]["deadline_misses"],
        m["team"]["plan_ms"]
    );
    assert_eq!(m["eavesdropping_ratio"], 1.0);
    assert_eq!(m["violations"]["total"], 0);
    assert_eq!(m["team"]["agreement_ratio"], 1.0);
    for (uav, fds, threads, rss) in resources(&out, 2.0) {
        println!("{uav}: open fds {fds:?}, threads {threads:?}, RSS first/last tenth {rss:?} kB");
        assert_eq!(fds.0, fds.1, "{uav}: open file descriptors changed");
        assert_eq!(threads.0, threads.1, "{uav}: threads changed");
        assert!(rss.1 as f64 <= rss.0 as f64 * 1.1 + 1024.0, "{uav}: memory grew {rss:?}");
    }
}

/// Under `flight` (model (1) with wind and gusts, flown in each agent's process from its own
/// random streams) the team's trajectory is still `umbra run`'s, byte for byte.
#[test]
fn a_team_in_flight_flies_what_umbra_run_flies() {
    let dir = tempfile::tempdir().unwrap();
    let team = dir.path().join("team");
    let o = umbra(&[
        "team",
        &repo("scenarios/paper/case5.toml"),
        "--set",
        "mission.intervals=3",
        "--execution",
        "flight",
        "--wind-mps",
        "3",
        "--gust-mps",
        "1",
        "--time-scale",
        "50",
        "--ground-station",
        "none",
        "--out",
        team.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let run = dir.path().join("run");
    let o = umbra(&["run", team.join("scenario.toml").to_str().unwrap(), "--out", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(metrics(&run)["execution"], "flight");
    assert!(std::fs::read(team.join("trajectory.csv")).unwrap() == std::fs::read(run.join("trajectory.csv")).unwrap());
}

/// `scenarios/extensions/area.toml` as a team (an operating area with moving nodes, a no-fly
/// zone and a crossing cylinder): no UAV leaves the area or enters an obstacle, at slots or
/// between them, and the trajectory is `umbra run`'s of the scenario as the team ran it, byte
/// for byte; tools/verify_run.py recomputes every figure, the area included.
#[test]
fn a_team_keeps_the_operating_area_and_flies_what_umbra_run_flies() {
    let dir = tempfile::tempdir().unwrap();
    let team = dir.path().join("team");
    let o = umbra(&[
        "team",
        &repo("scenarios/extensions/area.toml"),
        "--set",
        "mission.intervals=3",
        "--time-scale",
        "50",
        "--ground-station",
        "none",
        "--out",
        team.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let m = metrics(&team);
    assert_eq!(
        (m["violations"]["obstacle"].as_u64(), m["continuous"]["obstacle_segments"].as_u64()),
        (Some(0), Some(0)),
        "{m}"
    );
    crate::common::verify_run("team in an area: ", &team.join("scenario.toml"), &team);
    assert_eq!(m["team"]["deadline_misses"], 0, "{}", m["team"]);
    let run = dir.path().join("run");
    let o = umbra(&["run", team.join("scenario.toml").to_str().unwrap(), "--out", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::read(team.join("trajectory.csv")).unwrap() == std::fs::read(run.join("trajectory.csv")).unwrap());
}

/// Three `umbra agent` processes started by hand from a team file and one key file, with a
/// hostile ground station that sends them garbage, cut frames, frames altered after signing,
/// replays of their own datagrams from its address, and false boundary states claiming to be
/// uav2's, unsigned and signed with another key: every datagram is ignored and counted by
/// kind, none enters a snapshot, no loss is counted, every plan is agreed, and each agent flies
/// exactly its row of `umbra run`'s trajectory.
#[test]
fn agents_ignore_garbage_forged_unsigned_and_replayed_datagrams() {
    use std::net::UdpSocket;
    let dir = tempfile::tempdir().unwrap();
    let case5 = repo("scenarios/paper/case5.toml");
    let (key, _) = key_file(dir.path());
    let sockets: Vec<UdpSocket> = (0..4).map(|_| UdpSocket::bind("127.0.0.1:0").unwrap()).collect();
    let addrs: Vec<String> = sockets.iter().map(|s| s.local_addr().unwrap().to_string()).collect();
    drop(sockets);
    let hostile = UdpSocket::bind("127.0.0.1:0").unwrap();
    let team = dir.path().join("team.toml");
    let mut file = format!("ground_station = \"{}\"\n", hostile.local_addr().unwrap());
    for (i, a) in addrs.iter().take(3).enumerate() {
        file += &format!("[[agent]]\nuav = \"uav{}\"\naddress = \"{a}\"\n", i + 1);
    }
    std::fs::write(&team, file).unwrap();
    let start = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_millis() + 2000;
    let agents: Vec<Guard> = (1..=3)
        .map(|i| {
            let log = dir.path().join(format!("uav{i}.jsonl"));
            Guard(
                Command::new(env!("CARGO_BIN_EXE_umbra"))
                    .args(["agent", &case5, "--uav", &format!("uav{i}"), "--team", team.to_str().unwrap()])
                    .args(["--start-unix-ms", &start.to_string(), "--time-scale", "20", "--set", "mission.intervals=3"])
                    .args(["--key", key.to_str().unwrap(), "--log", log.to_str().unwrap()])
                    .stdin(Stdio::null())
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .spawn()
                    .unwrap(),
            )
        })
        .collect();
    // The hostile station: replays what it hears, alters, cuts, adds garbage and false states.
    hostile.set_read_timeout(Some(Duration::from_millis(5))).unwrap();
    let t0 = std::time::Instant::now();
    let mut buf = [0u8; 512];
    let (mut replayed, mut k) = (0, 0usize);
    let mut agents = agents;
    while t0.elapsed() < Duration::from_secs(30) {
        if let Ok((n, _)) = hostile.recv_from(&mut buf) {
            let _ = hostile.send_to(&buf[..n], &addrs[k % 3]);
            replayed += 1;
            let mut forged = buf[..n].to_vec();
            forged[5] = 2; // now claims to be uav2: the signature no longer matches
            let _ = hostile.send_to(&forged, &addrs[(k + 1) % 3]);
            let _ = hostile.send_to(&buf[..n / 2], &addrs[(k + 2) % 3]);
            let _ = hostile.send_to(b"\xfd\x01\x00garbage", &addrs[k % 3]);
            if k % 20 == 0 {
                for frame in security::false_states(1, 1..=3) {
                    let _ = hostile.send_to(&frame, &addrs[k % 3]);
                }
            }
            k += 1;
        }
        if agents.iter_mut().all(|a| a.0.try_wait().ok().flatten().is_some()) {
            break;
        }
    }
    for a in &mut agents {
        assert!(a.0.wait().unwrap().success());
    }
    assert!(replayed > 100, "{replayed}");
    let run = dir.path().join("run");
    let o = umbra(
        &["run", &case5, "--set", "mission.intervals=3", "--set", "planner.robust=true", "--out"]
            .into_iter()
            .chain([run.to_str().unwrap()])
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let expected = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    for i in 1..=3 {
        let log = std::fs::read_to_string(dir.path().join(format!("uav{i}.jsonl"))).unwrap();
        let lines: Vec<serde_json::Value> = log.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        let intervals: Vec<&serde_json::Value> = lines.iter().filter(|v| v["kind"] == "interval").collect();
        assert_eq!(intervals.len(), 3);
        assert!(intervals.iter().all(|v| v["adopted"] == true), "uav{i}");
        let sum = |key: &str| intervals.iter().map(|v| v[key].as_u64().unwrap()).sum::<u64>();
        for kind in ["garbage", "bad_signature", "unsigned", "replay"] {
            assert!(sum(kind) > 0, "uav{i}: no {kind} counted");
        }
        assert_eq!((sum("conflicting"), sum("lost")), (0, 0), "uav{i}");
        for v in lines.iter().filter(|v| v["kind"] == "step") {
            let row = expected
                .lines()
                .find(|l| l.starts_with(&format!("{},", v["step"])) && l.split(',').nth(2) == Some(&format!("uav{i}")))
                .unwrap();
            let f: Vec<f64> = row.split(',').skip(3).map(|x| x.parse().unwrap()).collect();
            let got = [&v["x"], &v["y"], &v["z"], &v["heading"]].map(|x| x.as_f64().unwrap());
            assert_eq!(got.to_vec(), f, "uav{i} step {}", v["step"]);
        }
    }
}

/// Under the outage criterion a team writes outage.csv as `umbra run` does: the same bytes for
/// the same trajectory (fault-free, so the team flies `umbra run`'s robust plans).
#[test]
fn a_team_under_the_outage_criterion_writes_outage_csv() {
    let dir = tempfile::tempdir().unwrap();
    let (team, run) = (dir.path().join("team"), dir.path().join("run"));
    let scenario = repo("scenarios/extensions/case5-outage.toml");
    let common = ["--set", "mission.intervals=2", "--set", "planner.robust=true"];
    // Robust planning under the outage criterion takes a few hundred milliseconds on a busy
    // machine: at 10× an interval leaves 1.5 s for it, so no plan is late and falls back.
    let mut a = vec!["team", scenario.as_str(), "--time-scale", "10", "--ground-station", "none"];
    a.extend(common);
    a.extend(["--out", team.to_str().unwrap()]);
    let o = umbra(&a);
    assert!(o.status.success(), "{}", text(&o));
    let mut b = vec!["run", scenario.as_str()];
    b.extend(common);
    b.extend(["--out", run.to_str().unwrap()]);
    let o = umbra(&b);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(std::fs::read(team.join("trajectory.csv")).unwrap(), std::fs::read(run.join("trajectory.csv")).unwrap());
    let outage = std::fs::read_to_string(team.join("outage.csv")).unwrap();
    assert!(outage.starts_with("step,t_s,node,outage_probability\n1,1,node1,"), "{outage}");
    assert_eq!(outage.lines().count(), 1 + 2 * 15 * 3);
    assert_eq!(outage, std::fs::read_to_string(run.join("outage.csv")).unwrap());
}
