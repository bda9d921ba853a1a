//! Regression tests of the `umbra` binary, one per defect, each named after what it guards.

use crate::common::{check_outputs, json, ok, repo_string as repo, stderr, stdout, umbra};
use std::process::{Command, Stdio};

/// The cells of every row of the first Markdown table after `heading` in `md`.
fn table_rows(md: &str, heading: &str) -> Vec<Vec<String>> {
    let start = md.find(heading).unwrap_or_else(|| panic!("no `{heading}` in {md}"));
    md[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect()
}

#[test]
fn reproduce_table2_fills_every_column_and_takes_the_papers_cells_from_data() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t2");
    let o = umbra(&[
        "reproduce",
        "table2",
        "--runs",
        "2",
        "--complete-runs",
        "1",
        "--budget-nodes",
        "2000",
        "--certified-budget-nodes",
        "2000",
        "--out",
        out.to_str().unwrap(),
    ]);
    ok(&o);
    let md = std::fs::read_to_string(out.join("reproduce.md")).unwrap();
    let rows = table_rows(&md, "## Table II");
    let header = &rows[0];
    assert_eq!(header.len(), 11, "{header:?}");
    assert_eq!(header[8], "Umbra rrt");
    assert_eq!(&header[9..], &["Umbra random-walk", "Umbra complete-certified"]);
    for row in &rows[2..] {
        assert_eq!(row.len(), 11, "every row has a cell under every column: {row:?}");
        assert!(row.iter().skip(2).all(|c| !c.is_empty()), "no empty cell: {row:?}");
    }
    // Five rows per case: E, D, D ratio, D(rrt) ratio, infeasible intervals.
    assert_eq!(rows.len(), 2 + 6 * 5);
    let of_rrt: Vec<&Vec<String>> = rows.iter().filter(|r| r[1] == "D(rrt) ÷ D").collect();
    assert_eq!(of_rrt.len(), 6);
    assert!(of_rrt.iter().all(|r| r[8] == "1" && r[10].parse::<f64>().is_ok()), "{of_rrt:?}");
    let infeasible: Vec<&Vec<String>> = rows.iter().filter(|r| r[1] == "infeasible intervals").collect();
    assert_eq!(infeasible.len(), 6);
    // The paper's cells follow its E: Case 1 proposed E = 1 → 0; random E = 0.55 → ≥ 1;
    // complete E = 1 → 0. Case 6 has no complete figure → –.
    assert_eq!(&infeasible[0][5..8], &["0", "≥ 1", "0"]);
    assert_eq!(infeasible[5][7], "–");
    assert!(infeasible[0][8].ends_with(" of 20"), "rrt's own count: {:?}", infeasible[0]);
    let e6 = rows.iter().filter(|r| r[1] == "E").nth(5).unwrap();
    assert_eq!(e6[0], "6");
    assert_eq!(e6[7], "–", "Case 6's complete is blank in the paper, not nan");
    assert!(!md.contains("nan"), "{md}");
    let csv = std::fs::read_to_string(out.join("table2.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6 * 6);
    assert!(csv.lines().next().unwrap().ends_with(",paper_e,paper_d,rrt_d_ratio"));
    // Where the paper gives no figure (Umbra's own planners, Case 6's complete) the cell is empty.
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
    let cert = csv.lines().find(|l| l.starts_with("1,complete-certified,")).unwrap();
    assert!(cert.contains(",,,"), "{cert}");
    assert!(out.join("figures/table2.svg").is_file());
}

#[test]
fn duplicate_planners_are_refused_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let o = umbra(&[
        "compare",
        &repo("scenarios/paper/case1.toml"),
        "--planners",
        "random,random",
        "--runs",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`random` is named twice"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn a_reused_output_directory_holds_only_the_last_runs_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let c5 = repo("scenarios/paper/case5.toml");
    let short = ["--set", "mission.intervals=1", "--set", "planner.samples=300", "--out", out.to_str().unwrap()];
    let mut flight = vec!["run", &c5, "--execution", "flight", "--wind-mps", "2", "--report"];
    flight.extend(short);
    ok(&umbra(&flight));
    assert!(out.join("track.csv").is_file() && out.join("report.html").is_file() && out.join("figures").is_dir());
    let mut ideal = vec!["run", &c5];
    ideal.extend(short);
    ok(&umbra(&ideal));
    let m = json(out.join("metrics.json"));
    assert_eq!(m["execution"], "ideal");
    for stale in ["track.csv", "report.html", "figures"] {
        assert!(!out.join(stale).exists(), "{stale} of the flight run survived the ideal run");
    }
    // A directory umbra did not write is never replaced.
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    let mut into_mine = vec!["run", &c5, "--set", "mission.intervals=1", "--out", mine.to_str().unwrap()];
    into_mine.truncate(6);
    let o = umbra(&into_mine);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("was not written by umbra"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(mine.join("notes.txt")).unwrap(), "keep me");
    assert_eq!(std::fs::read_dir(&mine).unwrap().count(), 1);
    // reproduce: one experiment's files only.
    let r = dir.path().join("r");
    ok(&umbra(&["reproduce", "table4", "--out", r.to_str().unwrap()]));
    ok(&umbra(&["reproduce", "fig3", "--runs", "2", "--out", r.to_str().unwrap()]));
    assert!(r.join("fig3.csv").is_file() && !r.join("table4.csv").exists());
}

#[test]
fn one_run_has_no_confidence_interval() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    ok(&umbra(&[
        "compare",
        &repo("scenarios/paper/case5.toml"),
        "--planners",
        "rrt,random",
        "--runs",
        "1",
        "--set",
        "mission.intervals=1",
        "--set",
        "planner.samples=300",
        "--out",
        out.to_str().unwrap(),
    ]));
    let j = json(out.join("compare.json"));
    let e = &j["planners"][0]["eavesdropping_ratio"];
    assert!(e["ci95"].is_null() && e["sd"].is_null(), "{e}");
    assert_eq!(e["n"], 1);
    assert!(j["planners"][0]["mean_disguise"]["mean"].is_number());
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    assert!(md.contains(" ± –") && !md.contains("± 0.000"), "{md}");
}

#[test]
fn sweep_values_are_sorted_and_each_points_scenario_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let c2 = repo("scenarios/paper/case2.toml");
    let common = ["--planners", "random", "--runs", "2", "--set", "mission.intervals=1"];
    let mut args = vec!["sweep", &c2, "--param", "eavesdropping.threshold_db", "--values", "3,1,2.5", "--report"];
    args.extend(common);
    args.extend(["--out", out.to_str().unwrap()]);
    ok(&umbra(&args));
    let j = json(out.join("sweep.json"));
    let values: Vec<&str> = j["points"].as_array().unwrap().iter().map(|p| p["value"].as_str().unwrap()).collect();
    assert_eq!(values, ["1", "2.5", "3"]);
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let order: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(1).unwrap()).collect();
    assert_eq!(order, ["1", "1", "2.5", "2.5", "3", "3"]);
    let p = std::fs::read_to_string(out.join("points/2.5.toml")).unwrap();
    assert!(p.contains("threshold_db = 2.5"), "{p}");
    // The plotted polyline visits x in increasing order.
    assert!(out.join("figures/sweep.svg").is_file() && out.join("figures/sweep_health.svg").is_file());
    // A value given twice is an error.
    let mut twice = vec!["sweep", &c2, "--param", "eavesdropping.threshold_db", "--values", "1,2,1.0"];
    twice.extend(common);
    let o = umbra(&twice);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the same value"), "{}", stderr(&o));
}

#[test]
fn timing_json_records_the_threads_used() {
    let dir = tempfile::tempdir().unwrap();
    for threads in ["1", "2"] {
        let out = dir.path().join(threads);
        ok(&umbra(&[
            "run",
            &repo("scenarios/paper/case1.toml"),
            "--threads",
            threads,
            "--set",
            "mission.intervals=1",
            "--out",
            out.to_str().unwrap(),
        ]));
        assert_eq!(json(out.join("timing.json"))["threads"].to_string(), threads);
    }
}

#[test]
fn flight_options_without_flight_are_refused_and_warned() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let c5 = repo("scenarios/paper/case5.toml");
    for flag in ["--wind-mps", "--wind-dir-deg", "--gust-mps", "--gust-tau-s", "--noise-m"] {
        let o = umbra(&["run", &c5, flag, "6", "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("{flag}: has no effect with execution `ideal`")), "{}", stderr(&o));
        assert!(!out.exists());
    }
    // The same keys in a file: valid, but a warning names the key and the line.
    let f = dir.path().join("windy.toml");
    let text = std::fs::read_to_string(&c5).unwrap() + "\n[execution]\nkind = \"ideal\"\nwind_mps = 6.0\n";
    std::fs::write(&f, &text).unwrap();
    let o = umbra(&["check", f.to_str().unwrap()]);
    ok(&o);
    let line = text.lines().position(|l| l.starts_with("wind_mps")).unwrap() + 1;
    assert!(
        stderr(&o).contains(&format!("line {line}: key `execution.wind_mps`: 6 has no effect with kind = \"ideal\"")),
        "{}",
        stderr(&o)
    );
    // Every kind but flight, not only ideal: under mavlink a flag is refused whatever its value
    // (here the default), and a disturbance in the file is warned of, key and line named.
    let o = umbra(&["run", &c5, "--execution", "mavlink", "--noise-m", "0", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--noise-m: has no effect with execution `mavlink`"), "{}", stderr(&o));
    assert!(!out.exists());
    let f = dir.path().join("gusty.toml");
    let text = std::fs::read_to_string(&c5).unwrap() + "\n[execution]\nkind = \"mavlink\"\ngust_mps = 2.5\n";
    std::fs::write(&f, &text).unwrap();
    let o = umbra(&["check", f.to_str().unwrap()]);
    ok(&o);
    let line = text.lines().position(|l| l.starts_with("gust_mps")).unwrap() + 1;
    assert!(
        stderr(&o)
            .contains(&format!("line {line}: key `execution.gust_mps`: 2.5 has no effect with kind = \"mavlink\"")),
        "{}",
        stderr(&o)
    );
    // Under flight the same file flies the gusts: no warning.
    std::fs::write(&f, text.replace("kind = \"mavlink\"", "kind = \"flight\"")).unwrap();
    let o = umbra(&["check", f.to_str().unwrap()]);
    ok(&o);
    assert!(!stderr(&o).contains("has no effect"), "{}", stderr(&o));
}

#[test]
fn generate_and_sweep_keep_the_base_team() {
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("base.toml");
    let c2 = std::fs::read_to_string(repo("scenarios/paper/case2.toml")).unwrap();
    std::fs::write(&base, c2.replace("name = \"uav2\"", "name = \"hawk\"")).unwrap();
    let generated = dir.path().join("n4.toml");
    ok(&umbra(&["generate", "--base", base.to_str().unwrap(), "--uavs", "4", "--out", generated.to_str().unwrap()]));
    let text = std::fs::read_to_string(&generated).unwrap();
    let s = umbra::Scenario::from_toml_str(&text).unwrap();
    let b = umbra::Scenario::from_toml_str(&std::fs::read_to_string(&base).unwrap()).unwrap();
    assert_eq!(s.uavs.len(), 4);
    assert_eq!(s.uavs[..2], b.uavs[..], "the base's UAVs come first, unchanged");
    assert_eq!(s.uavs[1].name, "hawk");
    // sweep records the team it flew at each point.
    let out = dir.path().join("sweep");
    ok(&umbra(&[
        "sweep",
        base.to_str().unwrap(),
        "--param",
        "uavs",
        "--values",
        "3,1",
        "--planners",
        "random",
        "--runs",
        "1",
        "--set",
        "mission.intervals=1",
        "--out",
        out.to_str().unwrap(),
    ]));
    let p3 = umbra::Scenario::from_toml_str(&std::fs::read_to_string(out.join("points/3.toml")).unwrap()).unwrap();
    assert_eq!(p3.uavs[..2], b.uavs[..]);
    let p1 = umbra::Scenario::from_toml_str(&std::fs::read_to_string(out.join("points/1.toml")).unwrap()).unwrap();
    assert_eq!(p1.uavs[..], b.uavs[..1]);
}

#[test]
fn generate_warns_beyond_the_measured_sizes() {
    let measured = umbra(&["generate", "--uavs", "200", "--nodes", "50"]);
    ok(&measured);
    assert!(!stderr(&measured).contains("warning"), "{}", stderr(&measured));
    for args in [["--uavs", "201", "--nodes", "20"], ["--uavs", "5", "--nodes", "51"]] {
        let mut all = vec!["generate"];
        all.extend(args);
        let o = umbra(&all);
        ok(&o);
        let e = stderr(&o);
        assert!(
            e.contains("warning: ") && e.contains("beyond the sizes Umbra is measured at (200 UAVs, 50 nodes)"),
            "{e}"
        );
        assert!(e.contains("--set mission.intervals=1"), "{e}");
        // The scenario is still written, and valid.
        umbra::Scenario::from_toml_str(&stdout(&o)).unwrap();
    }
}

#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    // 2000 UAVs make hundreds of kB of TOML, far more than a pipe holds, so the writer meets
    // the closed pipe whatever the timing.
    let mut child = Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(["generate", "--uavs", "2000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    std::io::Read::read_exact(child.stdout.as_mut().unwrap(), &mut first).unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    // `check | head -1` as a shell runs it.
    let sh = format!(
        "set -o pipefail; '{}' check '{}' | head -n 1",
        env!("CARGO_BIN_EXE_umbra"),
        repo("scenarios/scale/n20-m20.toml")
    );
    let o = Command::new("bash").args(["-c", &sh]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().count(), 1);
}

#[test]
fn absurd_run_counts_exit_2() {
    let c1 = repo("scenarios/paper/case1.toml");
    for args in [
        vec!["compare", &c1, "--runs", "9223372036854775807"],
        vec!["compare", &c1, "--runs", "0"],
        vec!["sweep", &c1, "--param", "mission.seed", "--values", "1", "--runs", "9223372036854775807"],
        vec!["reproduce", "fig3", "--runs", "9223372036854775807"],
        vec!["generate", "--uavs", "9223372036854775807"],
    ] {
        let o = umbra(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn check_exits_3_when_it_proves_infeasibility() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("loud.toml");
    let text = std::fs::read_to_string(repo("scenarios/paper/case1.toml")).unwrap();
    std::fs::write(&f, text.replace("threshold_db = 3.0", "threshold_db = 30.0")).unwrap();
    let o = umbra(&["check", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stdout(&o).contains("INFEASIBLE"));
    ok(&umbra(&["check", &repo("scenarios/paper/case1.toml")]));
}

#[test]
fn evaluate_checks_the_start_time_and_numbers_and_names_violations() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    ok(&umbra(&[
        "run",
        &repo("scenarios/paper/case2.toml"),
        "--set",
        "mission.intervals=2",
        "--planner",
        "random",
        "--out",
        out.to_str().unwrap(),
    ]));
    let scenario = out.join("scenario.toml");
    let good = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let rows: Vec<Vec<String>> = good.lines().map(|l| l.split(',').map(String::from).collect()).collect();
    let write = |name: &str, rows: &[Vec<String>]| {
        let f = dir.path().join(name);
        std::fs::write(&f, rows.iter().map(|r| r.join(",")).collect::<Vec<_>>().join("\n") + "\n").unwrap();
        f
    };
    // Shifted 5 km east: every step is a move of (13), but step 0 is not the start.
    let shifted: Vec<Vec<String>> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let mut r = r.clone();
            if k > 0 {
                r[3] = (r[3].parse::<f64>().unwrap() + 5000.0).to_string();
            }
            r
        })
        .collect();
    let f = write("shifted.csv", &shifted);
    let o = umbra(&["evaluate", scenario.to_str().unwrap(), f.to_str().unwrap()]);
    ok(&o);
    let text = stdout(&o);
    assert!(text.contains("2 step 0 differs from the scenario's start"), "{text}");
    assert!(text.contains("uav1: 5000.000 m"), "{text}");
    assert!(text.contains("(10) eavesdropping") && text.contains("step 1, node1: F − C = "), "{text}");
    let o = umbra(&["evaluate", scenario.to_str().unwrap(), f.to_str().unwrap(), "--json"]);
    ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["start_matches_scenario"], false);
    assert_eq!(j["violations"]["start"], 2);
    let list = j["violation_list"].as_array().unwrap();
    assert!(list.iter().any(|v| v["constraint"] == "start" && v["uav"] == "uav2"));
    assert!(
        list.iter()
            .any(|v| v["constraint"] == "eavesdropping" && v["step"] == 1 && v["margin_db"].as_f64().unwrap() < 0.0)
    );
    // The unshifted run reports its own violations with their margins, and a matching start.
    let o = umbra(&["evaluate", scenario.to_str().unwrap(), out.join("trajectory.csv").to_str().unwrap(), "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["start_matches_scenario"], true);
    assert_eq!(j["violations"], json(out.join("metrics.json"))["violations"]);
    // t_s must be a number equal to step·τ; states must be finite.
    let mut bad_t = rows.clone();
    bad_t[3][1] = "garbage".into();
    let mut wrong_t = rows.clone();
    wrong_t[3][1] = "7".into();
    let mut nan = rows.clone();
    nan[4][4] = "NaN".into();
    for (name, rows, want) in [
        ("t.csv", bad_t, "line 4: column `t_s`: `garbage` is not a finite number"),
        ("w.csv", wrong_t, "line 4: column `t_s`: 7 is not step × τ"),
        ("n.csv", nan, "line 5: column `y_m`: `NaN` is not a finite number"),
    ] {
        let f = write(name, &rows);
        let o = umbra(&["evaluate", scenario.to_str().unwrap(), f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{name}: {}", stderr(&o));
    }
}

#[test]
fn headings_in_degrees_are_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("deg.toml");
    let text = std::fs::read_to_string(repo("scenarios/paper/case2.toml")).unwrap();
    let text = text.replacen("heading_rad = 3.141592653589793", "heading_rad = 180.0", 1);
    assert!(text.contains("heading_rad = 180.0"));
    std::fs::write(&f, &text).unwrap();
    let o = umbra(&["check", f.to_str().unwrap()]);
    ok(&o);
    let line = text.lines().position(|l| l.starts_with("heading_rad = 180.0")).unwrap() + 1;
    assert!(
        stderr(&o).contains(&format!("line {line}: key `uav[1].heading_rad`: 180 is more than 2π")),
        "{}",
        stderr(&o)
    );
    let o = umbra(&["check", &repo("scenarios/paper/case2.toml")]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn every_output_file_reads_strictly_in_python() {
    let dir = tempfile::tempdir().unwrap();
    let c5 = repo("scenarios/paper/case5.toml");
    let short = ["--set", "mission.intervals=2", "--set", "planner.samples=300", "--budget-nodes", "2000"];
    let mut outs = Vec::new();
    for planner in umbra::scenario::PlannerKind::ALL {
        let out = dir.path().join(planner.name());
        let mut args = vec!["run", &c5, "--planner", planner.name(), "--out", out.to_str().unwrap()];
        args.extend(short);
        ok(&umbra(&args));
        outs.push(out);
    }
    let flight = dir.path().join("flight");
    let mut args = vec!["run", &c5, "--execution", "flight", "--wind-mps", "4", "--out", flight.to_str().unwrap()];
    args.extend(short);
    ok(&umbra(&args));
    let cmp = dir.path().join("compare");
    let mut args =
        vec!["compare", &c5, "--planners", "rrt,random,complete", "--runs", "1", "--out", cmp.to_str().unwrap()];
    args.extend(short);
    ok(&umbra(&args));
    // A proven-infeasible complete run: search bounds of ±∞ must not leak into the files.
    let loud = dir.path().join("loud");
    let mut args = vec!["run", &c5, "--planner", "complete", "--set", "eavesdropping.threshold_db=40", "--out"];
    args.push(loud.to_str().unwrap());
    args.extend(short);
    ok(&umbra(&args));
    let e = dir.path().join("evaluate");
    let o = umbra(&[
        "evaluate",
        loud.join("scenario.toml").to_str().unwrap(),
        loud.join("trajectory.csv").to_str().unwrap(),
        "--json",
    ]);
    ok(&o);
    std::fs::create_dir(&e).unwrap();
    std::fs::write(e.join("metrics.json"), &o.stdout).unwrap();
    outs.extend([flight, cmp, loud, e]);
    let o = check_outputs(&outs);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert!(stderr(&o).contains(" 0 problems"), "{}", stderr(&o));
}

#[test]
fn absurd_values_are_refused_naming_the_key() {
    let c5 = repo("scenarios/paper/case5.toml");
    for (set, key) in [
        ("uav[0].speed_mps=1e308", "uav[0].speed_mps"),
        ("mission.slot_s=1e300", "mission.slot_s"),
        ("channel.tx_power_dbm=1e5", "channel.tx_power_dbm"),
        ("channel.path_loss_exponent=50", "channel.path_loss_exponent"),
        ("node[0].position_m=[0.0, 0.0, 300.0]", "node[0].position_m"),
        ("uav[1].position_m=[2e9, 0.0, 400.0]", "uav[1].position_m (x)"),
        ("execution.wind_mps=1e300", "execution.wind_mps"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        let o = umbra(&["run", &c5, "--set", set, "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(key), "{set}: {}", stderr(&o));
        assert!(!out.exists(), "{set}: wrote output");
    }
}
