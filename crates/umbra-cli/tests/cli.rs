//! End-to-end tests of the `umbra` binary.
//!
//! - `bad_input`: every kind of broken input exits with code 2, names file, key and line,
//!   and creates nothing.
//! - `runs`: outputs of real runs, recomputed by the independent `tools/verify_run.py`,
//!   byte-identical across repeats and thread counts.
//! - `experiments`: compare, sweep and reproduce, `--set` overrides, and `bench`'s frontier
//!   (equal to compare's rows).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn umbra(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_umbra")).args(args).output().expect("umbra runs")
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn case(n: u32) -> String {
    std::fs::read_to_string(repo(&format!("scenarios/paper/case{n}.toml"))).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

mod bad_input {
    use super::*;

    /// Replaces the first occurrence of `from` (which must exist) in `text`.
    fn edit(text: &str, from: &str, to: &str) -> String {
        assert!(text.contains(from), "fixture lacks {from:?}");
        text.replacen(from, to, 1)
    }

    /// (what, scenario text, fragments stderr must contain)
    fn cases() -> Vec<(&'static str, String, Vec<&'static str>)> {
        let c5 = case(5);
        // Top-level keys must precede the tables, so the empty arrays go after `name`.
        let no_uavs = {
            let head = &c5[..c5.find("[[uav]]").unwrap()];
            let nodes = &c5[c5.find("[[node]]").unwrap()..];
            edit(&format!("{head}{nodes}"), "name = \"case5\"\n", "name = \"case5\"\nuav = []\n")
        };
        let no_nodes = edit(&c5[..c5.find("[[node]]").unwrap()], "name = \"case5\"\n", "name = \"case5\"\nnode = []\n");
        vec![
            (
                "unknown key",
                edit(&c5, "seed = 1\n", "seed = 1\nsed = 2\n"),
                vec!["unknown field `sed`", "line 11", "mission.sed"],
            ),
            ("unknown table", format!("{c5}\n[extra]\nx = 1\n"), vec!["unknown field `extra`"]),
            ("wrong type", edit(&c5, "slots = 15", "slots = \"15\""), vec!["invalid type", "mission.slots", "line 8"]),
            ("missing key", edit(&c5, "seed = 1\n", ""), vec!["missing field `seed`", "mission", "line 6"]),
            ("syntax error", edit(&c5, "[airspace]", "[airspace"), vec!["line 12"]),
            ("not finite", edit(&c5, "slot_s = 1.0", "slot_s = nan"), vec!["mission.slot_s", "finite", "line 9"]),
            ("infinite", edit(&c5, "z_max_m = 600.0", "z_max_m = inf"), vec!["airspace.z_max_m", "finite"]),
            (
                "negative speed",
                edit(&c5, "speed_mps = 25.0", "speed_mps = -25.0"),
                vec!["uav[1].speed_mps", "positive", "line 52"],
            ),
            (
                "zero turn rate",
                edit(&c5, "turn_rate_rps = 1.0", "turn_rate_rps = 0.0"),
                vec!["uav[0].turn_rate_rps", "positive"],
            ),
            (
                "zero climb rate",
                edit(&c5, "climb_rate_mps = 10.0", "climb_rate_mps = 0.0"),
                vec!["uav[0].climb_rate_mps", "positive"],
            ),
            ("zero slot", edit(&c5, "slot_s = 1.0", "slot_s = 0.0"), vec!["mission.slot_s", "positive"]),
            ("zero slots", edit(&c5, "slots = 15", "slots = 0"), vec!["mission.slots", "at least 1"]),
            ("zero intervals", edit(&c5, "intervals = 10", "intervals = 0"), vec!["mission.intervals", "at least 1"]),
            ("negative intervals", edit(&c5, "intervals = 10", "intervals = -3"), vec!["mission.intervals", "line 7"]),
            ("zero samples", edit(&c5, "samples = 5000", "samples = 0"), vec!["planner.samples", "at least 1"]),
            ("zero paths", edit(&c5, "paths = 20", "paths = 0"), vec!["planner.paths", "at least 1"]),
            ("zero combinations", edit(&c5, "combinations = 100", "combinations = 0"), vec!["planner.combinations"]),
            (
                "unknown planner",
                edit(&c5, "kind = \"rrt\"", "kind = \"astar\""),
                vec!["planner.kind", "unknown planner `astar`", "rrt-paper"],
            ),
            ("inverted band", edit(&c5, "z_min_m = 200.0", "z_min_m = 600.0"), vec!["airspace.z_max_m", "must exceed"]),
            (
                "start above band",
                edit(&c5, "[500.0, 300.0, 400.0]", "[500.0, 300.0, 700.0]"),
                vec!["uav[1].position_m", "outside the airspace"],
            ),
            (
                "short position",
                edit(&c5, "[500.0, 300.0, 400.0]", "[500.0, 300.0]"),
                vec!["uav[1].position_m", "[x, y, z]"],
            ),
            (
                "too close",
                edit(&c5, "[500.0, 300.0, 400.0]", "[-490.0, -300.0, 400.0]"),
                vec!["uav[1].position_m", "closer than safety.d_safe_m"],
            ),
            (
                "duplicate uav",
                edit(&c5, "name = \"uav2\"", "name = \"uav1\""),
                vec!["uav[1].name", "duplicate name `uav1`"],
            ),
            (
                "duplicate across kinds",
                edit(&c5, "name = \"node3\"", "name = \"uav3\""),
                vec!["node[2].name", "duplicate"],
            ),
            ("zero UAVs", no_uavs, vec!["key `uav`", "at least 1"]),
            ("zero nodes", no_nodes, vec!["key `node`", "at least 1"]),
            (
                "bad schedule",
                edit(
                    &c5,
                    "threshold_db = 3.0  # C\n",
                    "threshold_db = 3.0\n[[eavesdropping.schedule]]\nfrom_step = 0\nthreshold_db = 4.0\n",
                ),
                vec!["eavesdropping.schedule[0].from_step"],
            ),
            (
                "bow-tie no-fly zone",
                format!(
                    "{c5}\n[[obstacle]]\nname = \"z\"\nkind = \"prism\"\nfootprint_m = [[0.0, 0.0], [100.0, 100.0], [100.0, 0.0], [0.0, 100.0]]\nz_min_m = 0.0\nz_max_m = 1000.0\n"
                ),
                vec!["obstacle[0].footprint_m", "not simple", "line 81"],
            ),
            (
                "start inside an obstacle",
                format!(
                    "{c5}\n[[obstacle]]\nname = \"z\"\nkind = \"cylinder\"\ncentre_m = [0.0, 250.0]\nradius_m = 30.0\nz_min_m = 0.0\nz_max_m = 1000.0\n"
                ),
                vec!["uav[2].position_m", "starts inside obstacle `z`", "line 59"],
            ),
            (
                "track times",
                edit(
                    &c5,
                    "[[node]]\nname = \"node3\"\nposition_m = [0.0, 650.0, 0.0]\n",
                    "[[node]]\nname = \"node3\"\n[[node.track]]\nt_s = 10.0\nposition_m = [0.0, 650.0]\n[[node.track]]\nt_s = 5.0\nposition_m = [0.0, 700.0]\n",
                ),
                vec!["node[2].track[1].t_s", "times must increase", "line 80"],
            ),
            (
                "outage without its bound",
                edit(&c5, "threshold_db = 3.0  # C\n", "threshold_db = 3.0\ncriterion = \"outage\"\n"),
                vec!["eavesdropping.outage_max", "missing"],
            ),
            (
                "outage bound of 1",
                edit(
                    &c5,
                    "threshold_db = 3.0  # C\n",
                    "threshold_db = 3.0\ncriterion = \"outage\"\noutage_max = 1.0\n",
                ),
                vec!["eavesdropping.outage_max", "strictly between 0 and 1", "line 27"],
            ),
            (
                "unknown obstacle kind",
                format!("{c5}\n[[obstacle]]\nname = \"z\"\nkind = \"sphere\"\nz_min_m = 0.0\nz_max_m = 1.0\n"),
                vec!["obstacle[0].kind", "sphere"],
            ),
        ]
    }

    #[test]
    fn every_bad_scenario_exits_2_naming_file_key_and_line_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        for (what, text, wants) in cases() {
            let file = dir.path().join("bad.toml");
            std::fs::write(&file, &text).unwrap();
            let out = dir.path().join("nested/out");
            let o = umbra(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{what}: exit code; stderr: {err}");
            assert!(err.contains("bad.toml"), "{what}: names the file: {err}");
            for w in wants {
                assert!(err.contains(w), "{what}: stderr lacks {w:?}: {err}");
            }
            assert!(!err.contains("panicked"), "{what}: {err}");
            assert!(!dir.path().join("nested").exists(), "{what}: created output");
            // `check` agrees.
            let c = umbra(&["check", file.to_str().unwrap()]);
            assert_eq!(c.status.code(), Some(2), "{what}: check exit code");
        }
    }

    #[test]
    fn missing_file_and_bad_flags_exit_2() {
        let o = umbra(&["run", "no/such/file.toml"]);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("no/such/file.toml"), "{}", stderr(&o));
        let c5 = repo("scenarios/paper/case5.toml");
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        let o = umbra(&["run", c5.to_str().unwrap(), "--planner", "dijkstra", "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("unknown planner `dijkstra`"), "{}", stderr(&o));
        assert!(!out.exists());
        let o = umbra(&["run", c5.to_str().unwrap(), "--seed", "minus-one"]);
        assert_eq!(o.status.code(), Some(2));
        let o = umbra(&["run", c5.to_str().unwrap(), "--threads", "0", "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        assert!(!out.exists());
    }

    #[test]
    fn bad_trajectory_files_exit_2_with_line() {
        let dir = tempfile::tempdir().unwrap();
        let c1 = repo("scenarios/paper/case1.toml");
        let out = dir.path().join("run");
        assert!(umbra(&["run", c1.to_str().unwrap(), "--out", out.to_str().unwrap()]).status.success());
        let good = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        let bad_cases = [
            ("header", good.replacen("heading_rad", "heading", 1), "line 1"),
            ("number", good.replacen("0,0,uav1,0,-300,400,0", "0,0,uav1,zero,-300,400,0", 1), "line 2"),
            ("uav", good.replacen("0,0,uav1,", "0,0,uav9,", 1), "`uav9`"),
            (
                "missing row",
                good.lines().take(50).collect::<Vec<_>>().join("\n") + "\n",
                "no row for `uav1` at step 49",
            ),
        ];
        for (what, text, want) in bad_cases {
            let f = dir.path().join("t.csv");
            std::fs::write(&f, text).unwrap();
            let o = umbra(&["evaluate", c1.to_str().unwrap(), f.to_str().unwrap()]);
            assert_eq!(o.status.code(), Some(2), "{what}: {}", stderr(&o));
            assert!(stderr(&o).contains(want), "{what}: {}", stderr(&o));
        }
    }
}

mod runs {
    use super::*;

    fn run_case(n: u32, seed: &str, threads: &str, out: &Path) {
        let scenario = repo(&format!("scenarios/paper/case{n}.toml"));
        let o = umbra(&[
            "run",
            scenario.to_str().unwrap(),
            "--planner",
            "rrt-paper",
            "--seed",
            seed,
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }

    /// The independent Python recomputation reproduces every figure of Case 1 and Case 5.
    #[test]
    fn independent_recomputation_reproduces_cases_1_and_5() {
        let dir = tempfile::tempdir().unwrap();
        for n in [1, 5] {
            let out = dir.path().join(format!("case{n}"));
            run_case(n, "1", "2", &out);
            let v = Command::new("python3")
                .arg(repo("tools/verify_run.py"))
                .arg(repo(&format!("scenarios/paper/case{n}.toml")))
                .arg(&out)
                .output()
                .expect("python3 is installed (see README)");
            assert!(v.status.success(), "case {n}: {}{}", String::from_utf8_lossy(&v.stdout), stderr(&v));
        }
    }

    /// Same scenario and seed: the same bytes, except timing.json, whatever the thread count.
    #[test]
    fn outputs_are_byte_identical_across_repeats_and_threads() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        run_case(5, "7", "1", &a);
        run_case(5, "7", "2", &b);
        for f in ["trajectory.csv", "metrics.json", "intervals.csv", "scenario.toml"] {
            let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
            assert!(x == y, "{f} differs between --threads 1 and 2");
        }
        let header = std::fs::read_to_string(a.join("trajectory.csv")).unwrap();
        assert!(header.starts_with("step,t_s,uav,x_m,y_m,z_m,heading_rad\n"));
        assert_eq!(header.lines().count(), 1 + 3 * 151);
        let iv = std::fs::read_to_string(a.join("intervals.csv")).unwrap();
        assert!(iv.starts_with(
            "interval,first_step,last_step,status,cause,objective,min_snr_margin_db,min_separation_m,min_mean_distance_margin_m,feasible,bound,gap,nodes,eta_s,certified,certified_until_step\n"
        ));
        let timing: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("timing.json")).unwrap()).unwrap();
        for k in ["median", "p95", "max"] {
            assert!(timing["plan_ms"][k].as_f64().unwrap() > 0.0);
        }
    }

    /// The written scenario.toml reruns to the same trajectory; evaluate agrees with metrics.json.
    #[test]
    fn scenario_copy_reruns_and_evaluate_agrees() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        run_case(2, "5", "2", &a);
        let copy = a.join("scenario.toml");
        let b = dir.path().join("b");
        let o = umbra(&["run", copy.to_str().unwrap(), "--out", b.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(std::fs::read(a.join("trajectory.csv")).unwrap(), std::fs::read(b.join("trajectory.csv")).unwrap());

        let o = umbra(&["evaluate", copy.to_str().unwrap(), a.join("trajectory.csv").to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let ev: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let m: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("metrics.json")).unwrap()).unwrap();
        for k in [
            "eavesdropping_ratio",
            "mean_disguise",
            "objective",
            "min_snr_margin_db",
            "min_separation_m",
            "min_mean_distance_margin_m",
            "infeasible_intervals",
            "per_uav",
            "per_node",
            "dynamics",
            "violations",
            "start_matches_scenario",
        ] {
            assert_eq!(ev[k], m[k], "{k}");
        }
        assert_eq!(ev["planner"], "external");
    }

    #[test]
    fn demo_writes_the_outputs_and_check_describes() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("demo");
        let o = umbra(&["demo", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        for f in ["trajectory.csv", "metrics.json", "intervals.csv", "timing.json", "scenario.toml"] {
            assert!(out.join(f).is_file(), "{f}");
        }
        let m: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
        assert_eq!(m["scenario"], "case6");
        assert_eq!(m["uavs"], 5);
        // Rerunning into the same directory replaces the files.
        let o = umbra(&["demo", "--out", out.to_str().unwrap(), "--seed", "2"]);
        assert!(o.status.success());
        let m: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
        assert_eq!(m["seed"], 2);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no staging directory left behind");

        let o = umbra(&["check", repo("scenarios/paper/case6.toml").to_str().unwrap()]);
        assert!(o.status.success());
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("valid scenario `case6`") && text.contains("707.9 m"), "{text}");
    }
}

mod experiments {
    use super::*;

    fn compare_into(out: &Path, jobs: &str) -> Output {
        let c5 = repo("scenarios/paper/case5.toml");
        umbra(&[
            "compare",
            c5.to_str().unwrap(),
            "--planners",
            "rrt-paper,random",
            "--runs",
            "4",
            "--jobs",
            jobs,
            "--set",
            "planner.samples=400",
            "--set",
            "mission.intervals=3",
            "--out",
            out.to_str().unwrap(),
        ])
    }

    /// compare.csv holds no wall-clock column, so it is byte-identical whatever --jobs is.
    #[test]
    fn compare_csv_is_identical_for_jobs_1_and_2() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        let o = compare_into(&a, "1");
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(compare_into(&b, "2").status.success());
        let csv_a = std::fs::read(a.join("compare.csv")).unwrap();
        assert_eq!(csv_a, std::fs::read(b.join("compare.csv")).unwrap());
        let text = String::from_utf8(csv_a).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "planner,run,seed,eavesdropping_ratio,mean_disguise,objective,min_snr_margin_db,min_separation_m,min_mean_distance_margin_m,infeasible_intervals,planner_infeasible_intervals,optimal_intervals,max_gap,dynamics_violations,uncertified_intervals"
        );
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 8);
        assert!(rows[0].starts_with("rrt-paper,0,1,") && rows[7].starts_with("random,3,4,"), "{rows:?}");
        // Run 2 of rrt-paper is `umbra run --seed 3` of the same scenario: same E and D.
        let single = dir.path().join("single");
        let c5 = repo("scenarios/paper/case5.toml");
        let o = umbra(&[
            "run",
            c5.to_str().unwrap(),
            "--planner",
            "rrt-paper",
            "--seed",
            "3",
            "--set",
            "planner.samples=400",
            "--set",
            "mission.intervals=3",
            "--out",
            single.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(single.join("metrics.json")).unwrap()).unwrap();
        let fields: Vec<&str> = rows[2].split(',').collect();
        assert_eq!(fields[3].parse::<f64>().unwrap(), m["eavesdropping_ratio"].as_f64().unwrap());
        assert_eq!(fields[4].parse::<f64>().unwrap(), m["mean_disguise"].as_f64().unwrap());
        for f in ["timing.csv", "compare.json", "compare.md", "scenario.toml"] {
            assert!(a.join(f).is_file(), "{f}");
        }
        let json: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("compare.json")).unwrap()).unwrap();
        assert_eq!(json["planners"][0]["runs"], 4);
        assert!(json["planners"][0]["eavesdropping_ratio"]["ci95"].as_f64().unwrap() >= 0.0);
    }

    /// The cells of the Markdown table row of `text` that starts with `| first | second |`.
    fn row(text: &str, first: &str, second: &str) -> Vec<String> {
        let head = format!("| {first} | {second} |");
        let line = text.lines().find(|l| l.starts_with(&head)).unwrap_or_else(|| panic!("no row {head} in\n{text}"));
        line.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect()
    }

    /// `umbra bench`'s frontier rows are `umbra compare`'s rows at the same R and runs.
    #[test]
    fn bench_frontier_rows_are_compare_rows() {
        let dir = tempfile::tempdir().unwrap();
        let json = dir.path().join("bench.json");
        let o = umbra(&[
            "bench",
            "--quick",
            "--frontier-samples",
            "250,500",
            "--runs",
            "2",
            "--json",
            json.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(text.contains("frontier: 2 run(s) per row, seeds 1..=2"), "{text}");
        let table: Vec<&str> =
            text.lines().skip_while(|l| !l.starts_with("Frontier,")).filter(|l| l.starts_with('|')).collect();
        assert_eq!(table.len(), 5, "{table:?}");
        assert!(table[0].starts_with("| planner | R | D (mean ± 95% CI) | E (mean ± 95% CI) |"), "{}", table[0]);
        for (line, head) in table[2..].iter().zip(["| rrt | 250 |", "| rrt | 500 |", "| rrt-paper | 5000 |"]) {
            assert!(line.starts_with(head), "{line}");
            assert_eq!(line.matches('|').count(), 8, "{line}");
        }
        assert!(table[4].ends_with("| the paper's R |"), "{}", table[4]);
        let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        for key in ["machine", "threads", "quick", "rows", "floor_ms", "tree_growth_ms", "tree_to_floor"] {
            assert!(report.get(key).is_some(), "{key}");
        }
        let frontier = report["frontier"].as_array().unwrap();
        assert_eq!(frontier.len(), 3);
        assert_eq!((report["frontier_runs"].as_u64(), report["frontier_first_seed"].as_u64()), (Some(2), Some(1)));
        let c5 = repo("scenarios/paper/case5.toml");
        for (k, r) in [250, 500].into_iter().enumerate() {
            let out = dir.path().join(format!("compare-{r}"));
            let set = format!("planner.rrt_samples={r}");
            let args =
                ["compare", c5.to_str().unwrap(), "--planners", "rrt", "--runs", "2", "--set", &set, "--jobs", "1"];
            let o = umbra(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
            assert!(o.status.success(), "{}", stderr(&o));
            let compared = row(&String::from_utf8(o.stdout).unwrap(), "rrt", "2");
            let benched = row(&text, "rrt", &r.to_string());
            // compare: planner, runs, E, D; bench: planner, R, D, E.
            assert_eq!((&benched[2], &benched[3]), (&compared[3], &compared[2]), "R = {r}");
            let d = frontier[k]["mean_disguise"]["mean"].as_f64().unwrap();
            assert_eq!(format!("{d:.3}"), compared[3].split(' ').next().unwrap());
            assert_eq!(frontier[k]["samples"], r);
        }
    }

    #[test]
    fn sweep_writes_one_group_per_value() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("s");
        let c5 = repo("scenarios/paper/case5.toml");
        let o = umbra(&[
            "sweep",
            c5.to_str().unwrap(),
            "--param",
            "uavs",
            "--values",
            "1,2",
            "--planners",
            "random",
            "--runs",
            "2",
            "--set",
            "mission.intervals=2",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with("param,value,planner,run,seed,"));
        assert_eq!(lines.len(), 1 + 2 * 2);
        assert!(lines[1].starts_with("uavs,1,random,0,1,") && lines[4].starts_with("uavs,2,random,1,2,"), "{lines:?}");
        let o = umbra(&["sweep", c5.to_str().unwrap(), "--param", "uavs", "--values", "0", "--runs", "1"]);
        assert_eq!(o.status.code(), Some(2));
    }

    #[test]
    fn set_overrides_are_validated() {
        let c5 = repo("scenarios/paper/case5.toml");
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        for (set, want) in [
            ("planner.sample=3", "unknown field `sample`"),
            ("mission.slots=-1", "mission.slots"),
            ("uav[7].speed_mps=3", "index 7 is out of range"),
            ("uav[0].speed_mps=0", "uav[0].speed_mps"),
            ("nonsense", "KEY=VALUE"),
        ] {
            let o = umbra(&["run", c5.to_str().unwrap(), "--set", set, "--out", out.to_str().unwrap()]);
            assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
            assert!(stderr(&o).contains(want), "{set}: {}", stderr(&o));
            assert!(!out.exists());
        }
        // An integer where the schema has a float is accepted.
        let o = umbra(&["check", c5.to_str().unwrap()]);
        assert!(o.status.success());
        let o = umbra(&[
            "run",
            c5.to_str().unwrap(),
            "--set",
            "mission.slot_s=2",
            "--set",
            "mission.intervals=1",
            "--set",
            "planner.samples=50",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        assert!(traj.lines().nth(4).unwrap().starts_with("1,2,uav1,"), "t_s = step·τ with τ = 2");
    }

    #[test]
    fn reproduce_writes_report_and_tables() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("r");
        let o = umbra(&["reproduce", "table4", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let md = std::fs::read_to_string(out.join("reproduce.md")).unwrap();
        assert!(md.contains("## Table IV") && md.contains("| 3 | 4 | 710 |"), "{md}");
        assert!(md.contains("Differences from the paper's setting"));
        let o = umbra(&["reproduce", "fig3", "--runs", "3", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = std::fs::read_to_string(out.join("fig3.csv")).unwrap();
        assert!(csv.starts_with("pattern,mean_disguise,ci95,runs,paper\nstraight line,"), "{csv}");
        assert!(!out.join("table4.csv").exists(), "the directory holds one run's files: table4.csv went with its run");
        assert!(out.join(".umbra-output").is_file());
        let o = umbra(&["reproduce", "table9"]);
        assert_eq!(o.status.code(), Some(2));
    }
}

/// Obstacles, moving nodes and the outage criterion through the binary.
mod world {
    use super::*;

    #[test]
    fn check_proves_a_node_under_a_no_fly_zone_unreachable() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("shadow.toml");
        // Case 1's node under a no-fly disc of 800 m: one UAV gets within 824.6 m at best (1.67 dB).
        let text = case(1).replacen("[0.0, -300.0, 400.0]", "[0.0, -900.0, 400.0]", 1)
            + "\n[[obstacle]]\nname = \"dome\"\nkind = \"cylinder\"\ncentre_m = [0.0, 0.0]\nradius_m = 800.0\nz_min_m = 0.0\nz_max_m = 1000.0\n";
        std::fs::write(&file, text).unwrap();
        let o = umbra(&["check", file.to_str().unwrap()]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(3), "{out}{}", stderr(&o));
        assert!(out.contains("lies under no-fly zones") && out.contains("824.6 m"), "{out}");
        assert!(out.contains("dome     cylinder at (0, 0), radius 800"), "{out}");
    }

    #[test]
    fn the_outage_criterion_writes_outage_csv_and_its_figures() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        let o = umbra(&[
            "run",
            repo("scenarios/extensions/case5-outage.toml").to_str().unwrap(),
            "--set",
            "mission.intervals=2",
            "--set",
            "planner.samples=500",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = std::fs::read_to_string(out.join("outage.csv")).unwrap();
        assert!(csv.starts_with("step,t_s,node,outage_probability\n1,1,node1,"), "{csv}");
        assert_eq!(csv.lines().count(), 1 + 2 * 15 * 3);
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
        assert_eq!(m["criterion"], "outage");
        assert!(m["max_outage_probability"].as_f64().unwrap() <= 0.05);
        assert!(m["per_node"][2]["decoded_fraction"].as_f64().unwrap() >= 0.95);
        let check = Command::new("python3").arg(repo("tools/check_outputs.py")).arg(&out).output().unwrap();
        assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stdout));
        // The paper's cases write none of it.
        let plain = dir.path().join("p");
        let o = umbra(&[
            "run",
            repo("scenarios/paper/case1.toml").to_str().unwrap(),
            "--set",
            "mission.intervals=1",
            "--out",
            plain.to_str().unwrap(),
        ]);
        assert!(o.status.success());
        assert!(!plain.join("outage.csv").exists());
        let text = std::fs::read_to_string(plain.join("metrics.json")).unwrap();
        assert!(!text.contains("outage") && !text.contains("obstacle"), "{text}");
    }
}
