//! End-to-end tests of `--execution flight`: track.csv, metrics.json `continuous`,
//! determinism, compare's continuous.csv, and bad input.

use crate::common::{repo, stderr, umbra, verify_run};
use std::path::Path;
use std::process::Output;

/// The documented flight example (docs/flight.md), on a shorter mission (3 intervals, R = 1000).
fn done_when(out: &Path, threads: &str) -> Output {
    let c5 = repo("scenarios/paper/case5.toml");
    umbra(&[
        "run",
        c5.to_str().unwrap(),
        "--planner",
        "rrt",
        "--execution",
        "flight",
        "--wind-mps",
        "3",
        "--margin-db",
        "1",
        "--seed",
        "2",
        "--set",
        "mission.intervals=3",
        "--set",
        "planner.samples=1000",
        "--threads",
        threads,
        "--out",
        out.to_str().unwrap(),
    ])
}

fn wrap(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI { w + 2.0 * std::f64::consts::PI } else { w }
}

/// track.csv has exactly the documented header, one row per UAV per fine instant, and every
/// fine step respects (1)'s bounds for Case 5's UAVs (V = 30, 25, 20 m/s; U = 1 rad/s;
/// W = 10 m/s; z in [200, 600] m), recomputed from the file alone.
#[test]
fn done_when_command_writes_a_track_within_the_bounds_of_model_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("flight");
    let o = done_when(&out, "2");
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("track.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "t_s,uav,x_m,y_m,z_m,heading_rad,speed_mps");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3 * (3 * 15 * 20 + 1));
    let limits = [("uav1", 30.0), ("uav2", 25.0), ("uav3", 20.0)];
    let h = 0.05;
    for (name, v_max) in limits {
        let mine: Vec<[f64; 6]> = rows
            .iter()
            .filter(|r| r[1] == name)
            .map(|r| {
                let f = |k: usize| r[k].parse::<f64>().unwrap();
                [f(0), f(2), f(3), f(4), f(5), f(6)]
            })
            .collect();
        assert_eq!(mine.len(), 3 * 15 * 20 + 1);
        for w in mine.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert!((b[0] - a[0] - h).abs() < 1e-9, "fine step {h} s");
            assert!(b[5] >= 0.0 && b[5] <= v_max, "{name}: airspeed {} at t = {}", b[5], b[0]);
            assert!(wrap(b[4] - a[4]).abs() / h <= 1.0 + 1e-9, "{name}: turn rate at t = {}", b[0]);
            assert!((b[3] - a[3]).abs() / h <= 10.0 + 1e-9, "{name}: climb rate at t = {}", b[0]);
            assert!((200.0..=600.0).contains(&b[3]), "{name}: altitude {} at t = {}", b[3], b[0]);
            // Ground speed is airspeed plus a 3 m/s wind, at most.
            let ground = (b[1] - a[1]).hypot(b[2] - a[2]) / h;
            assert!(ground <= v_max + 3.0 + 1e-6, "{name}: ground speed {ground}");
        }
    }
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["execution"], "flight");
    let c = &m["continuous"];
    assert_eq!(c["source"], "flight");
    assert_eq!(c["samples"], 3 * 15 * 20);
    for k in ["eavesdropping_time_ratio", "min_snr_margin_db", "min_separation_m", "max_tracking_error_m"] {
        assert!(c[k].is_number(), "continuous.{k}: {c}");
    }
    let e = c["eavesdropping_time_ratio"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&e));
    assert_eq!(c["bounds"]["violations"], 0);
    assert!(c["max_tracking_error_m"].as_f64().unwrap() > 0.0);
    // The slot states are the track's samples at slot instants; they are not moves of (13).
    let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(traj.lines().count(), 1 + 3 * 46);
    assert!(m["dynamics"]["violations"].as_u64().unwrap() > 0);
    // The independent recomputation agrees with metrics.json on the slot figures.
    verify_run("", &out.join("scenario.toml"), &out);
}

/// Same seed: the same bytes of track.csv (and every output but timing.json), whatever the
/// thread count; the written scenario.toml reruns the same flight.
#[test]
fn flight_outputs_are_byte_identical_across_threads_and_reruns() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    assert!(done_when(&a, "1").status.success());
    assert!(done_when(&b, "2").status.success());
    for f in ["track.csv", "trajectory.csv", "metrics.json", "intervals.csv", "scenario.toml"] {
        assert!(std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
    let scenario = std::fs::read_to_string(a.join("scenario.toml")).unwrap();
    assert!(scenario.contains("[execution]") && scenario.contains("kind = \"flight\""), "{scenario}");
    let c = dir.path().join("c");
    let o = umbra(&["run", a.join("scenario.toml").to_str().unwrap(), "--out", c.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(a.join("track.csv")).unwrap() == std::fs::read(c.join("track.csv")).unwrap());
}

/// An ideal run writes no track.csv, and its metrics.json `continuous` samples (13)'s segments.
#[test]
fn ideal_runs_check_between_slots_on_the_segments() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ideal");
    let c5 = repo("scenarios/paper/case5.toml");
    let o = umbra(&[
        "run",
        c5.to_str().unwrap(),
        "--set",
        "mission.intervals=2",
        "--set",
        "planner.samples=500",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("track.csv").exists());
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["execution"], "ideal");
    assert_eq!(m["continuous"]["source"], "segments");
    assert_eq!(m["continuous"]["max_tracking_error_m"], 0.0);
    assert!(m["continuous"]["bounds"].is_null());
    assert!(
        m["continuous"]["min_snr_margin_db"].as_f64().unwrap() <= m["min_snr_margin_db"].as_f64().unwrap(),
        "slot instants are among the samples"
    );
    // `evaluate` does the same for any trajectory.csv.
    let o = umbra(&["evaluate", c5.to_str().unwrap(), out.join("trajectory.csv").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "the shortened run does not fit the 10-interval scenario");
    let o = umbra(&[
        "evaluate",
        out.join("scenario.toml").to_str().unwrap(),
        out.join("trajectory.csv").to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ev: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(ev["continuous"], m["continuous"]);
    assert_eq!(ev["execution"], "external");
}

/// compare flies with the disturbance flags; compare.csv keeps its columns and continuous.csv
/// holds the between-slot figures, byte-identical for --jobs 1 and 2.
#[test]
fn compare_accepts_flight_and_writes_continuous_csv() {
    let dir = tempfile::tempdir().unwrap();
    let c5 = repo("scenarios/paper/case5.toml");
    let run = |out: &Path, jobs: &str| {
        umbra(&[
            "compare",
            c5.to_str().unwrap(),
            "--planners",
            "rrt,random",
            "--runs",
            "2",
            "--jobs",
            jobs,
            "--execution",
            "flight",
            "--wind-mps",
            "3",
            "--wind-dir-deg",
            "-45",
            "--gust-mps",
            "0.5",
            "--noise-m",
            "0.5",
            "--set",
            "mission.intervals=2",
            "--set",
            "planner.samples=400",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let o = run(&a, "1");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(run(&b, "2").status.success());
    let text = std::fs::read_to_string(a.join("continuous.csv")).unwrap();
    assert_eq!(text, std::fs::read_to_string(b.join("continuous.csv")).unwrap());
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "planner,run,seed,source,step_s,eavesdropping_time_ratio,min_snr_margin_db,min_separation_m,max_tracking_error_m,min_mean_distance_margin_m,mean_disguise,bounds_violations"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 4);
    assert!(rows[0].starts_with("rrt,0,1,flight,0.05,") && rows[0].ends_with(",0"), "{rows:?}");
    let csv = std::fs::read_to_string(a.join("compare.csv")).unwrap();
    assert!(csv.starts_with(
        "planner,run,seed,eavesdropping_ratio,mean_disguise,objective,min_snr_margin_db,min_separation_m,min_mean_distance_margin_m,infeasible_intervals,planner_infeasible_intervals,optimal_intervals,max_gap,dynamics_violations,uncertified_intervals\n"
    ));
    let md = std::fs::read_to_string(a.join("compare.md")).unwrap();
    assert!(md.contains("Between slots (the flown track") && md.contains("max tracking error"), "{md}");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("compare.json")).unwrap()).unwrap();
    assert_eq!(json["execution"], "flight");
    assert!(json["planners"][0]["continuous"]["eavesdropping_time_ratio"]["mean"].is_number());
}

/// Bad execution options exit with code 2, name the option or key, and write nothing.
#[test]
fn bad_execution_options_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let c5 = repo("scenarios/paper/case5.toml");
    for (args, want) in [
        (vec!["--execution", "warp"], "unknown execution `warp`"),
        (vec!["--execution", "flight", "--wind-mps", "-1"], "execution.wind_mps"),
        (vec!["--execution", "flight", "--fine-step-s", "0"], "execution.fine_step_s"),
        (vec!["--execution", "flight", "--gust-tau-s", "0"], "execution.gust_tau_s"),
        (vec!["--gust-tau-s", "2"], "--gust-tau-s: has no effect with execution `ideal`"),
        (vec!["--set", "execution.gust=1"], "unknown field `gust`"),
        (vec!["--execution", "flight", "--fine-step-s", "0.000001"], "fine-track samples"),
    ] {
        let mut all = vec!["run", c5.to_str().unwrap(), "--out", out.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = umbra(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
        assert!(!out.exists());
    }
    // `--set` reaches the optional table even when the scenario has none.
    let o = umbra(&[
        "run",
        c5.to_str().unwrap(),
        "--set",
        "execution.kind=flight",
        "--set",
        "execution.wind_mps=2",
        "--set",
        "mission.intervals=1",
        "--set",
        "planner.samples=200",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("track.csv").is_file());
    let bad = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(&c5).unwrap() + "\n[execution]\nkind = \"flight\"\nwindy = true\n";
    std::fs::write(&bad, text).unwrap();
    let o = umbra(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown field `windy`") && stderr(&o).contains("line"), "{}", stderr(&o));
}
