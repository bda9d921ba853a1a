//! `umbra run --execution mavlink` with the JSBSim vehicle (tools/vehicles/jsbsim_vehicle.py)
//! behind the MAVLink interface, on loopback: a short mission faster than real time, the
//! flown states read back from the vehicle, and bad input.

use crate::common::{repo, text, umbra};
use crate::python_env;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use umbra::Scenario;
use umbra::model::geodetic::EnuFrame;

/// The simulator process, killed (and reaped) when dropped.
struct Vehicle(Child);

impl Drop for Vehicle {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts the JSBSim vehicle for `uavs` aircraft on a free loopback port; returns it and
/// its port.
fn start_vehicle(python: &Path, uavs: usize, log: &Path) -> (Vehicle, u16) {
    let child = Command::new(python)
        .arg(repo("tools/vehicles/jsbsim_vehicle.py"))
        .args(["--uavs", &uavs.to_string(), "--geoid-height-m", "48", "--idle-timeout-s", "60", "--log"])
        .arg(log)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the vehicle starts");
    let mut v = Vehicle(child);
    let stdout = v.0.stdout.take().expect("piped");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if let Some(port) = line.strip_prefix("listening on udpin:127.0.0.1:") {
                let _ = tx.send(port.trim().parse::<u16>().ok());
                return;
            }
        }
    });
    let port = rx.recv_timeout(Duration::from_secs(30)).ok().flatten().expect("the vehicle prints its port");
    (v, port)
}

/// The paper's loop with JSBSim: 3 UAVs, 3 intervals of 15 s flown at 120 Hz behind MAVLink,
/// faster than real time; track.csv and trajectory.csv are what the aircraft reported, and
/// the next intervals start from it.
#[test]
fn jsbsim_flies_a_short_mission_behind_mavlink() {
    let Some(python) = python_env::python("mavlink::jsbsim_flies_a_short_mission_behind_mavlink") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("vehicle.csv");
    let (_vehicle, port) = start_vehicle(&python, 3, &log);
    let out = dir.path().join("run");
    let url = format!("udpout:127.0.0.1:{port}");
    let scenario_path = repo("scenarios/jsbsim/case5.toml");
    let t0 = Instant::now();
    let o = umbra(&[
        "run",
        scenario_path.to_str().unwrap(),
        "--execution",
        "mavlink",
        "--mavlink",
        &url,
        "--set",
        "mission.intervals=3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let wall = t0.elapsed();
    assert!(o.status.success(), "{}", text(&o));
    // 45 s of flight; lockstep lets the simulation run as fast as it can. How fast depends on
    // the machine, so it is printed, not asserted: what is asserted is what was flown.
    eprintln!("3 intervals (45 s of flight) in {:.2} s\n{}", wall.as_secs_f64(), text(&o));

    let metrics: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["execution"], "mavlink");
    let c = &metrics["continuous"];
    assert_eq!(c["source"], "flight");
    assert_eq!(c["samples"], 3 * 15 * 20);
    let e = c["eavesdropping_time_ratio"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&e), "{c}");
    let track_err = c["max_tracking_error_m"].as_f64().unwrap();
    assert!(track_err > 0.0 && track_err < 150.0, "the aircraft followed its plans: {track_err} m");

    // track.csv: every UAV at every 0.05 s, as the aircraft reported it.
    let scenario = Scenario::from_toml_str(&std::fs::read_to_string(&scenario_path).unwrap()).unwrap();
    let frame = EnuFrame::new(scenario.origin.unwrap());
    let track = std::fs::read_to_string(out.join("track.csv")).unwrap();
    let rows: Vec<Vec<&str>> = track.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3 * (3 * 15 * 20 + 1));
    let logged = std::fs::read_to_string(&log).unwrap();
    let mut reported = std::collections::BTreeMap::new();
    for l in logged.lines().skip(1) {
        let f: Vec<i64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        reported.insert((f[0], f[1]), (f[2], f[3], f[4]));
    }
    let mut checked = 0;
    for r in &rows {
        let t_ms = (r[0].parse::<f64>().unwrap() * 1000.0).round() as i64;
        let sys = scenario.uav_index(r[1]).unwrap() as i64 + 1;
        let p: Vec<f64> = r[2..5].iter().map(|x| x.parse().unwrap()).collect();
        let speed: f64 = r[6].parse().unwrap();
        assert!((15.0..35.0).contains(&speed), "{r:?}: the J3Cub flies at 18–33 m/s");
        // The position Umbra recorded is the one the aircraft sent, converted to the local frame.
        let g = frame.to_geodetic(&[p[0], p[1], p[2]]);
        let (lat, lon, alt) = reported[&(t_ms, sys)];
        assert!((g.latitude_deg * 1e7 - lat as f64).abs() < 1e-3, "{r:?}");
        assert!((g.longitude_deg * 1e7 - lon as f64).abs() < 1e-3, "{r:?}");
        assert!((g.altitude_m * 1e3 - alt as f64).abs() < 1e-3, "{r:?}");
        checked += 1;
    }
    assert_eq!(checked, rows.len());
    // trajectory.csv's slot states are the track's slot instants (after step 0, the start).
    let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    for l in traj.lines().skip(1).filter(|l| !l.starts_with("0,")) {
        let f: Vec<&str> = l.split(',').collect();
        let step: usize = f[0].parse().unwrap();
        let k = step * 20 * 3 + scenario.uav_index(f[2]).unwrap();
        assert_eq!(&rows[k][2..6], &f[3..7], "step {step}");
    }
}

/// `umbra ARGS --out OUT` exits 2 with `needle` in its output and writes nothing.
fn refused(args: &[&str], needle: &str, out: &Path) {
    let mut a = args.to_vec();
    a.extend(["--out", out.to_str().unwrap()]);
    let o = umbra(&a);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
    assert!(text(&o).contains(needle), "{args:?}: {}", text(&o));
    assert!(!out.exists());
}

/// Bad input: exit 2 and nothing written; a vehicle that never answers: exit 1 naming the UAV,
/// its system id and the address, and nothing written.
#[test]
fn mavlink_bad_input_and_a_silent_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let jsb = repo("scenarios/jsbsim/case5.toml");
    let paper = repo("scenarios/paper/case5.toml");
    for (args, needle) in [
        (vec!["run", jsb.to_str().unwrap(), "--execution", "mavlink"], "--mavlink"),
        (vec!["run", jsb.to_str().unwrap(), "--mavlink", "udpout:127.0.0.1:9"], "--execution mavlink"),
        (vec!["run", paper.to_str().unwrap(), "--execution", "mavlink", "--mavlink", "udpout:127.0.0.1:9"], "origin"),
        (vec!["run", jsb.to_str().unwrap(), "--execution", "mavlink", "--mavlink", "tcp:127.0.0.1:9"], "udpin"),
        (
            vec![
                "run",
                jsb.to_str().unwrap(),
                "--execution",
                "mavlink",
                "--mavlink",
                "udpout:127.0.0.1:9,udpout:127.0.0.1:10",
            ],
            "one per UAV",
        ),
        (
            vec![
                "run",
                jsb.to_str().unwrap(),
                "--execution",
                "mavlink",
                "--mavlink",
                "udpout:127.0.0.1:9",
                "--mavlink-pace",
                "fast",
            ],
            "lockstep",
        ),
    ] {
        refused(&args, needle, &out);
    }
    // compare and sweep fly in-process: no vehicles.
    let o = umbra(&[
        "compare",
        jsb.to_str().unwrap(),
        "--planners",
        "rrt",
        "--runs",
        "1",
        "--execution",
        "mavlink",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("only `umbra run`"), "{}", text(&o));
    assert!(!out.exists());
    // Nothing listens on this port: no heartbeat comes back.
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = socket.local_addr().unwrap().port();
    let url = format!("udpout:127.0.0.1:{port}");
    let o = umbra(&[
        "run",
        jsb.to_str().unwrap(),
        "--execution",
        "mavlink",
        "--mavlink",
        &url,
        "--mavlink-timeout-s",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let msg = text(&o);
    assert!(
        msg.contains("HEARTBEAT") && msg.contains("`uav1`") && msg.contains("system 1") && msg.contains(&url),
        "{msg}"
    );
    assert!(!out.exists());
}

/// Processes whose command line contains every one of `words`.
fn processes_with(words: &[&str]) -> usize {
    let Ok(dir) = std::fs::read_dir("/proc") else { return 0 };
    dir.flatten()
        .filter_map(|e| std::fs::read(e.path().join("cmdline")).ok())
        .map(|c| String::from_utf8_lossy(&c).replace('\0', " "))
        .filter(|c| words.iter().all(|w| c.contains(w)))
        .count()
}

/// `umbra team --vehicles jsbsim`: every agent flies its own JSBSim aircraft, a separate
/// process paced by the wall clock (here 5 times real time), and plans from its plans' end
/// states. The merged run's track is what the aircraft reported: recomputed here from the
/// agents' logs, its largest tracking error is the metrics' one, it stays within the scenario's
/// ρ (the airframe's measured envelope), and so continuous E = 1 and the separation holds.
/// Every vehicle process is gone afterwards.
#[test]
fn a_team_flies_one_jsbsim_vehicle_per_agent_on_the_wall_clock() {
    let test = "mavlink::a_team_flies_one_jsbsim_vehicle_per_agent_on_the_wall_clock";
    let Some(python) = python_env::python(test) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("team");
    let jsb = repo("scenarios/jsbsim/case5.toml");
    let script = repo("tools/vehicles/jsbsim_vehicle.py");
    let env = [("UMBRA_PYTHON", python.to_str().unwrap()), ("UMBRA_JSBSIM_VEHICLE", script.to_str().unwrap())];
    let args = [
        "team",
        jsb.to_str().unwrap(),
        "--vehicles",
        "jsbsim",
        "--time-scale",
        "5",
        "--set",
        "mission.intervals=2",
        "--ground-station",
        "none",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = crate::common::umbra_env(&args, &env);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(processes_with(&["jsbsim_vehicle.py", "--realtime"]), 0, "a vehicle outlived its team");

    let scenario = Scenario::from_toml_str(&std::fs::read_to_string(&jsb).unwrap()).unwrap();
    let rho = scenario.planner.rrt.deviation_m;
    let metrics: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["execution"], "mavlink");
    let c = &metrics["continuous"];
    assert_eq!(c["source"], "flight", "{c}");
    assert_eq!(c["samples"], 2 * 15 * 20);
    // The tracking error, recomputed from what each agent logged of its vehicle.
    let mut worst = 0.0f64;
    let stems = umbra::format::names::uav_file_stems(&scenario);
    for stem in &stems {
        let log = std::fs::read_to_string(out.join("agents").join(format!("{stem}.jsonl"))).unwrap();
        let fine: Vec<serde_json::Value> = log
            .lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .filter(|v| v["kind"] == "fine")
            .collect();
        assert!(fine.len() >= 2 * 15 * 20, "{stem}: {} fine samples", fine.len());
        for f in &fine {
            let g = |k: &str| f[k].as_f64().unwrap();
            if f["instant"].as_u64().unwrap() > 0 {
                worst = worst
                    .max(((g("x") - g("rx")).powi(2) + (g("y") - g("ry")).powi(2) + (g("z") - g("rz")).powi(2)).sqrt());
            }
        }
    }
    let reported = c["max_tracking_error_m"].as_f64().unwrap();
    assert!((reported - worst).abs() < 1e-6, "metrics {reported} m, recomputed {worst} m");
    assert!(worst > 1.0 && worst <= rho, "the tracking error {worst} m within ρ = {rho} m");
    assert_eq!(c["eavesdropping_time_ratio"], 1.0, "{c}");
    assert!(c["min_separation_m"].as_f64().unwrap() >= scenario.safety.d_safe_m, "{c}");
    let track = std::fs::read_to_string(out.join("track.csv")).unwrap();
    assert_eq!(track.lines().count(), 1 + 3 * (2 * 15 * 20 + 1));
    // trajectory.csv's slot states are the vehicles' reports at slot instants, not the plan.
    let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let rows: Vec<Vec<&str>> = track.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for l in traj.lines().skip(1).filter(|l| !l.starts_with("0,")) {
        let f: Vec<&str> = l.split(',').collect();
        let step: usize = f[0].parse().unwrap();
        let k = step * 20 * 3 + scenario.uav_index(f[2]).unwrap();
        assert_eq!(&rows[k][2..5], &f[3..6], "step {step}");
    }
    assert_eq!(metrics["team"]["fallbacks"], 0, "{}", metrics["team"]);
}

/// `--vehicles` needs a scenario that plans from its plans' end states and has an origin, and
/// names a known vehicle: exit 2, nothing written, no process started.
#[test]
fn team_vehicles_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let jsb = repo("scenarios/jsbsim/case5.toml");
    let paper = repo("scenarios/paper/case5.toml");
    for (args, needle) in [
        (vec!["team", jsb.to_str().unwrap(), "--vehicles", "px4"], "expected jsbsim"),
        (vec!["team", paper.to_str().unwrap(), "--vehicles", "jsbsim"], "origin"),
        (
            vec!["team", jsb.to_str().unwrap(), "--vehicles", "jsbsim", "--set", "execution.replan_from=\"flown\""],
            "execution.replan_from",
        ),
        (vec!["team", jsb.to_str().unwrap(), "--execution", "mavlink"], "--vehicles jsbsim"),
    ] {
        refused(&args, needle, &out);
    }
}
