//! End-to-end tests of the `umbra` binary.
//!
//! - `bad_input`: every kind of broken input exits with code 2, names file, key and line,
//!   and creates nothing.
//! - `runs`: outputs of real runs, recomputed by the independent `tools/verify_run.py`,
//!   byte-identical across repeats and thread counts.
//! - `experiments`: compare, sweep and reproduce, `--set` overrides, and `bench`'s frontier
//!   (equal to compare's rows).
//! - `scripts`: `--strict` (exit 4 after the outputs), `evaluate --tolerance-m` on a run rounded
//!   to centimetres, `--out` below a regular file (exit 2), trajectories beyond the limits.
//! - `implausible`: unit mistakes warned with file, key and line; wind at airspeed refused.
//! - `interrupt`: Ctrl-C (SIGINT) during a run removes its staging directory and exits 130.

use crate::common::{case, check_outputs, repo, stderr, umbra, verify_run};
use std::path::Path;
use std::process::{Command, Output};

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
            verify_run(&format!("case {n}: "), &repo(&format!("scenarios/paper/case{n}.toml")), &out);
        }
    }

    /// metrics.json's `uav_snr_share`: per node one share per UAV, each in [0, 1], adding up to
    /// 1; recomputed independently by tools/verify_run.py, and read by tools/check_outputs.py.
    #[test]
    fn snr_shares_lie_in_0_1_and_add_up_to_one_per_node() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("case6");
        run_case(6, "1", "2", &out);
        let m = crate::common::metrics(&out);
        let uavs = m["uavs"].as_u64().unwrap() as usize;
        let nodes = m["per_node"].as_array().unwrap();
        assert_eq!(nodes.len(), m["nodes"].as_u64().unwrap() as usize);
        for node in nodes {
            let shares: Vec<f64> =
                node["uav_snr_share"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            assert_eq!(shares.len(), uavs, "{node}");
            assert!(shares.iter().all(|x| (0.0..=1.0).contains(x)), "{node}");
            let sum: f64 = shares.iter().sum();
            assert!((sum - 1.0).abs() < 1e-9, "shares of {} add up to {sum}", node["name"]);
        }
        verify_run("case 6: ", &repo("scenarios/paper/case6.toml"), &out);
        let o = check_outputs(&[&out]);
        assert!(o.status.success(), "{}", crate::common::text(&o));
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
    fn bench_scale_rows_are_the_runs_of_generated_teams() {
        let dir = tempfile::tempdir().unwrap();
        let json = dir.path().join("scale.json");
        let figure = dir.path().join("scale.svg");
        let args = ["bench", "--scale", "--sizes", "20,24", "--families", "wide-uniform", "--intervals", "2"];
        let paths = ["--whole-up-to", "20", "--json", json.to_str().unwrap(), "--figure", figure.to_str().unwrap()];
        let o = umbra(&[&args[..], &paths[..]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        let table: Vec<&str> = text.lines().filter(|l| l.starts_with("| wide-uniform")).collect();
        assert_eq!(table.len(), 3, "{text}");
        assert!(text.contains("growth exponent, wide-uniform with planner.local: "), "{text}");
        assert!(text.contains("wide-uniform n=20: D with planner.local ÷ D without = "), "{text}");
        let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let rows = report["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        assert!(report["reference_ms"].as_f64().unwrap() > 0.0);
        for r in rows {
            assert_eq!((r["eavesdropping_ratio"].as_f64(), r["violations"].as_u64()), (Some(1.0), Some(0)), "{r}");
            assert!(r["peak_rss_mb"].as_f64().unwrap() > 1.0, "{r}");
            assert!(r["reference_ms"].as_f64().unwrap() > 0.0, "{r}");
        }
        assert!(std::fs::read_to_string(&figure).unwrap().starts_with("<svg"));
        assert!(figure.with_extension("png").exists());
        // A row is `umbra run` of the generated team: the same D from `umbra generate` and `run`.
        let file = dir.path().join("w24.toml");
        let gen_args = ["generate", "--area-km", "3.1x3.1", "--layout", "uniform", "--uavs", "24", "--nodes", "24"];
        let o = umbra(&[&gen_args[..], &["--seed", "1", "--out", file.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let out = dir.path().join("w24");
        let run = ["run", file.to_str().unwrap(), "--set", "mission.intervals=2", "--out", out.to_str().unwrap()];
        let o = umbra(&run);
        assert!(o.status.success(), "{}", stderr(&o));
        let metrics: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
        assert_eq!(rows[2]["n"], 24);
        assert_eq!(rows[2]["mean_disguise"], metrics["mean_disguise"]);
        // Bad lists are named.
        for (flag, value) in [("--sizes", "20,x"), ("--families", "nowhere")] {
            let o = umbra(&["bench", "--scale", flag, value]);
            assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
            assert!(stderr(&o).contains(flag), "{}", stderr(&o));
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
        // Fig. 3 draws no figure: the terminal does not list an empty `figures/{}`.
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("reproduce.md, fig3.csv, report.html\n") && !stdout.contains("figures/{}"), "{stdout}");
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

    /// `scenarios/extensions/area.toml` (mix.toml's moving nodes, no-fly zone and crossing
    /// cylinder, inside an L-shaped operating area): rrt ideal and under flight with wind keeps
    /// every UAV inside it at slots and between them, and random flight leaves it; every figure
    /// recomputed by the independent tools/verify_run.py, the area included.
    #[test]
    fn the_operating_area_is_kept_by_rrt_and_counted_against_random_flight() {
        let dir = tempfile::tempdir().unwrap();
        let scenario = repo("scenarios/extensions/area.toml");
        let metrics = |out: &std::path::Path| -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
        };
        for (name, extra) in [
            ("rrt", &["--set", "mission.intervals=4"][..]),
            ("flight", &["--set", "mission.intervals=3", "--execution", "flight", "--wind-mps", "3"][..]),
            ("random", &["--planner", "random"][..]),
        ] {
            let out = dir.path().join(name);
            let mut args = vec!["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()];
            args.extend_from_slice(extra);
            let o = umbra(&args);
            assert!(o.status.success(), "{name}: {}", stderr(&o));
            verify_run(&format!("{name}: "), &out.join("scenario.toml"), &out);
            let m = metrics(&out);
            let (slots, segments) =
                (m["violations"]["obstacle"].as_u64(), m["continuous"]["obstacle_segments"].as_u64());
            if name == "random" {
                // Random flight has no idea of the area: it leaves, and says so.
                assert!(slots > Some(0) && segments > Some(0), "{name}: {m}");
                let text = String::from_utf8_lossy(&o.stdout);
                assert!(text.contains("outside box"), "{text}");
            } else {
                assert_eq!((slots, segments), (Some(0), Some(0)), "{name}: {m}");
                assert!(m["min_obstacle_clearance_m"].as_f64() >= Some(0.0), "{name}: {m}");
            }
        }
    }

    /// `check` judges the start with rrt's certificate: JSBSim's Case 5 (ρ from the airframe's
    /// envelope) starts certified when it plans from the plan's end (the certificate covers ρ),
    /// not when it plans from flown states (2ρ); then it prints the failing margins, and (12)'s
    /// is the one below 0: ρ less than when planning from the plan's end.
    #[test]
    fn check_judges_the_start_with_the_planners_deviation() {
        let dir = tempfile::tempdir().unwrap();
        let plan = repo("scenarios/jsbsim/case5.toml");
        let text = std::fs::read_to_string(&plan).unwrap();
        let flown = dir.path().join("flown.toml");
        std::fs::write(&flown, text.replace("replan_from = \"plan\"", "replan_from = \"flown\"")).unwrap();
        let margins = |line: &str| -> Vec<f64> {
            let inner = &line[line.find("margins ").unwrap() + 8..line.rfind(')').unwrap()];
            inner.split(", ").map(|t| t.split(' ').next().unwrap().parse().unwrap()).collect()
        };
        let start_line = |path: &std::path::Path| {
            let o = umbra(&["check", path.to_str().unwrap()]);
            assert!(o.status.success(), "{}", stderr(&o));
            let out = String::from_utf8_lossy(&o.stdout).to_string();
            out.lines().find(|l| l.contains("the start is")).unwrap().to_string()
        };
        let certified = start_line(&plan);
        assert!(certified.contains("the start is certified"), "{certified}");
        let not = start_line(&flown);
        assert!(not.contains("the start is not certified"), "{not}");
        let (a, b) = (margins(&certified), margins(&not));
        let rho: f64 = text.lines().find(|l| l.starts_with("deviation_m")).unwrap()[13..]
            .split('#')
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert!(a[1] >= 0.0 && b[1] < 0.0, "{certified} / {not}");
        // The same turns, 60 m farther (SNR a little less): ρ less in (12), 2ρ less in (11)
        // (printed to 0.1 m).
        assert!(a[0] > b[0] && a[0] - b[0] < 1.0, "{certified} / {not}");
        assert!((a[1] - b[1] - rho).abs() <= 0.11, "{certified} / {not}");
        assert!((a[2] - b[2] - 2.0 * rho).abs() <= 0.11, "{certified} / {not}");
    }

    /// `generate --area-km`: a clustered city of 30 nodes over 5 × 4 km with 40 UAVs starts
    /// certified (check says so) and rrt flies it with E = 1 and no violation, recomputed by
    /// tools/verify_run.py --require-feasible; the same over depots flies too; a team too small
    /// for the nodes is refused naming the N it needs, and a malformed area names the flag.
    #[test]
    fn a_generated_wide_area_is_feasible_by_construction() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("city.toml");
        let generate = |extra: &[&str], out: &std::path::Path| {
            let mut args =
                vec!["generate", "--area-km", "5x4", "--nodes", "30", "--seed", "7", "--out", out.to_str().unwrap()];
            args.extend_from_slice(extra);
            umbra(&args)
        };
        let o = generate(&["--layout", "city", "--uavs", "40"], &file);
        assert!(o.status.success(), "{}", stderr(&o));
        let check = umbra(&["check", file.to_str().unwrap()]);
        let text = String::from_utf8_lossy(&check.stdout);
        assert!(check.status.success() && text.contains("the start is certified"), "{text}");
        for (name, scenario) in [("in-place", file.clone()), ("depots", dir.path().join("depots.toml"))] {
            if name == "depots" {
                let o = generate(&["--layout", "clusters", "--uavs", "40", "--start", "depots"], &scenario);
                assert!(o.status.success(), "{}", stderr(&o));
            }
            let out = dir.path().join(format!("run-{name}"));
            let o = umbra(&[
                "run",
                scenario.to_str().unwrap(),
                "--set",
                "mission.intervals=2",
                "--out",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{name}: {}", stderr(&o));
            if name == "in-place" {
                let v = Command::new("python3")
                    .arg(repo("tools/verify_run.py"))
                    .args([out.join("scenario.toml"), out.clone()])
                    .arg("--require-feasible")
                    .output()
                    .unwrap();
                assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
            } else {
                verify_run(&format!("{name}: "), &out.join("scenario.toml"), &out);
            }
        }
        let small = generate(&["--uavs", "3"], &dir.path().join("small.toml"));
        assert_eq!(small.status.code(), Some(2));
        assert!(
            stderr(&small).contains("give --uavs") && !dir.path().join("small.toml").exists(),
            "{}",
            stderr(&small)
        );
        let bad = umbra(&["generate", "--area-km", "5by4", "--uavs", "3", "--nodes", "3"]);
        assert_eq!(bad.status.code(), Some(2));
        assert!(stderr(&bad).contains("--area-km: expected WxH"), "{}", stderr(&bad));
    }

    /// `check` proves infeasibility from the operating area: a node 2 km beyond it that even the
    /// whole team at the area's nearest point cannot hear; and a start outside the area is bad
    /// input that names the key.
    #[test]
    fn check_proves_a_node_beyond_the_operating_area_unreachable() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("far.toml");
        // Case 1's node at the origin; the area a 400 m square whose nearest point is 2 km east.
        let area = "\n[operating_area]\nfootprint_m = [[2000.0, -200.0], [2400.0, -200.0], [2400.0, 200.0], [2000.0, 200.0]]\nz_min_m = 200.0\nz_max_m = 600.0\n";
        let text = case(1).replacen("[0.0, -300.0, 400.0]", "[2100.0, 0.0, 400.0]", 1) + area;
        std::fs::write(&file, &text).unwrap();
        let o = umbra(&["check", file.to_str().unwrap()]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(3), "{out}{}", stderr(&o));
        // sqrt(2000² + 200²) = 2010.0 m from the node on the ground to the area's floor.
        assert!(out.contains("at least 2010.0 m from every point of the operating area `operating area`"), "{out}");
        let outside = case(1) + area;
        std::fs::write(&file, outside).unwrap();
        let o = umbra(&["check", file.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("uav[0].position_m") && err.contains("starts outside the operating area"), "{err}");
        // Degrees without an origin: the key and its line.
        let geo = case(1).replacen("[0.0, -300.0, 400.0]", "[2100.0, 0.0, 400.0]", 1)
            + "\n[operating_area]\nfootprint_geo = [[47.0, 8.0], [47.1, 8.0], [47.1, 8.1]]\nz_min_m = 200.0\nz_max_m = 600.0\n";
        std::fs::write(&file, geo).unwrap();
        let o = umbra(&["check", file.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("operating_area.footprint_geo") && err.contains("needs an [origin]"), "{err}");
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
        let check = check_outputs(&[&out]);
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

/// Exit codes and tolerances for scripts: `--strict` (exit 4), `evaluate --tolerance-m`, an
/// unusable `--out`, and trajectories beyond the scenario's limits.
mod scripts {
    use super::*;

    fn metrics(dir: &Path) -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join("metrics.json")).unwrap()).unwrap()
    }

    /// `umbra run` of `scenario` with `args`, into `out`.
    fn run(scenario: &str, args: &[&str], out: &Path) -> Output {
        let s = repo(scenario);
        umbra(&[&["run", s.to_str().unwrap()], args, &["--out", out.to_str().unwrap()]].concat())
    }

    /// A trajectory.csv with every x_m, y_m and z_m rounded to centimetres (2 decimals).
    fn rounded(csv: &str) -> String {
        let mut out = String::new();
        for (k, line) in csv.lines().enumerate() {
            let cells: Vec<String> =
                line.split(',')
                    .enumerate()
                    .map(|(c, v)| {
                        if k > 0 && (3..=5).contains(&c) {
                            format!("{:.2}", v.parse::<f64>().unwrap())
                        } else {
                            v.into()
                        }
                    })
                    .collect();
            out += &cells.join(",");
            out.push('\n');
        }
        out
    }

    #[test]
    fn strict_runs_exit_4_after_writing_their_outputs() {
        let dir = tempfile::tempdir().unwrap();
        // C = 30 dB cannot be met on Case 1: the UAV flies at least 200 m above node1, where the
        // mean SNR is at most 20 + 80 − 40 − 20·log10(200) = 13.98 dB. So every one of the 15
        // steps breaks (10), and every one of the 15 · 20 instants between slots (h = 0.05 s)
        // breaks (4).
        let (plain, strict) = (dir.path().join("plain"), dir.path().join("strict"));
        let args = ["--set", "mission.intervals=1", "--set", "eavesdropping.threshold_db=30"];
        let o = run("scenarios/paper/case1.toml", &args, &plain);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = run("scenarios/paper/case1.toml", &[&args[..], &["--strict"]].concat(), &strict);
        assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
        // The outputs are written as usual, and the same as without --strict.
        for f in ["trajectory.csv", "metrics.json", "intervals.csv", "scenario.toml"] {
            assert_eq!(std::fs::read(plain.join(f)).unwrap(), std::fs::read(strict.join(f)).unwrap(), "{f}");
        }
        assert!(String::from_utf8_lossy(&o.stdout).contains("wrote "), "the summary is printed");
        let m = metrics(&strict);
        assert_eq!(m["violations"]["eavesdropping"], 15, "{m}");
        assert_eq!(m["continuous"]["violations"]["eavesdropping"], 300, "{m}");
        let err = stderr(&o);
        assert!(
            err.contains(
                "umbra run --strict: constraints violated (15 steps break (10); 300 instants between slots break (4)"
            ),
            "{err}"
        );
        assert!(err.trim_end().ends_with("exit status 4"), "{err}");
        // A healthy run exits 0 with --strict: rrt on Case 1 breaks nothing, at slots or between.
        let ok = dir.path().join("ok");
        let o = run("scenarios/paper/case1.toml", &["--set", "mission.intervals=2", "--strict"], &ok);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(metrics(&ok)["violations"]["eavesdropping"], 0);
    }

    /// `umbra team --strict` shares the check: Case 1 at C = 30 dB, one agent, one interval.
    #[test]
    fn strict_team_exits_4_after_writing_its_outputs() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("team");
        let c1 = repo("scenarios/paper/case1.toml");
        let o = umbra(&[
            "team",
            c1.to_str().unwrap(),
            "--set",
            "mission.intervals=1",
            "--set",
            "eavesdropping.threshold_db=30",
            "--time-scale",
            "50",
            "--ground-station",
            "none",
            "--strict",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
        assert_eq!(metrics(&out)["violations"]["eavesdropping"], 15);
        assert!(
            stderr(&o).contains(
                "umbra team --strict: constraints violated (15 steps break (10); 300 instants between slots break (4)"
            ),
            "{}",
            stderr(&o)
        );
    }

    #[test]
    fn evaluate_tolerates_centimetre_rounding_with_tolerance_m_and_strict_exits_4() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let o =
            run("scenarios/paper/case5.toml", &["--set", "mission.intervals=2", "--set", "planner.samples=500"], &out);
        assert!(o.status.success(), "{}", stderr(&o));
        // The scenario as flown (2 intervals), as the run wrote it.
        let c5 = out.join("scenario.toml");
        let exact = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        let file = dir.path().join("rounded.csv");
        std::fs::write(&file, rounded(&exact)).unwrap();
        let evaluate = |extra: &[&str]| {
            umbra(&[&["evaluate", c5.to_str().unwrap(), file.to_str().unwrap(), "--json"], extra].concat())
        };
        let dynamics = |o: &Output| -> serde_json::Value {
            let ev: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            ev["violations"].clone()
        };
        // At the default 10⁻⁶ m, rounding breaks (13) at most of the 3 · 30 steps.
        let o = evaluate(&[]);
        assert!(o.status.success(), "{}", stderr(&o));
        let at_default = dynamics(&o)["dynamics"].as_u64().unwrap();
        assert!(at_default > 45, "{at_default}");
        let o = evaluate(&["--strict"]);
        assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!("{at_default} UAV-steps are not moves of (13)")), "{}", stderr(&o));
        assert!(!o.stdout.is_empty(), "the figures are printed before exit 4");
        // Each rounded position is within 0.005·√3 = 0.0087 m of the flown one: 0.01 m covers
        // every step (within 2 × 0.01 m) and the start.
        let o = evaluate(&["--tolerance-m", "0.01", "--strict"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let counts = dynamics(&o);
        assert_eq!((counts["dynamics"].as_u64(), counts["start"].as_u64()), (Some(0), Some(0)), "{counts}");
        // 5 cm off at step 5 of uav2 breaks the steps into and out of it, and no other:
        // 0.05 − 0.0173 > 0.02 there, 0.0173 ≤ 0.02 elsewhere.
        let row = rounded(&exact).lines().position(|l| l.starts_with("5,5,uav2,")).unwrap();
        let moved: Vec<String> = rounded(&exact)
            .lines()
            .enumerate()
            .map(|(k, l)| {
                if k != row {
                    return l.to_string();
                }
                let mut c: Vec<String> = l.split(',').map(str::to_string).collect();
                c[3] = format!("{:.2}", c[3].parse::<f64>().unwrap() + 0.05);
                c.join(",")
            })
            .collect();
        std::fs::write(&file, moved.join("\n") + "\n").unwrap();
        let o = evaluate(&["--tolerance-m", "0.01"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let ev: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(ev["violations"]["dynamics"], 2, "{}", ev["violations"]);
        let listed: Vec<(u64, &str)> = ev["violation_list"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|v| v["constraint"] == "dynamics")
            .map(|v| (v["step"].as_u64().unwrap(), v["uav"].as_str().unwrap()))
            .collect();
        assert_eq!(listed, [(5, "uav2"), (6, "uav2")]);
        // A tolerance that is not a length is bad input.
        for bad in ["-1", "nan", "inf"] {
            let o = evaluate(&["--tolerance-m", bad]);
            assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
            assert!(stderr(&o).contains("--tolerance-m"), "{}", stderr(&o));
        }
    }

    #[test]
    fn out_below_a_regular_file_exits_2_naming_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("afile");
        std::fs::write(&file, "keep").unwrap();
        for below in [file.join("sub"), file.join("sub/deeper")] {
            let o = run("scenarios/paper/case1.toml", &["--set", "mission.intervals=1"], &below);
            assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
            let want = format!("--out {}: {} exists and is not a directory", below.display(), file.display());
            assert!(stderr(&o).contains(&want), "{}", stderr(&o));
        }
        // `generate --out` writes a file: the same below a file.
        let below = file.join("sub.toml");
        let c1 = repo("scenarios/paper/case1.toml");
        let o = umbra(&["generate", "--base", c1.to_str().unwrap(), "--out", below.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!(
            "--out {}: {} exists and is not a directory",
            below.display(),
            file.display()
        )));
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "nothing else created");
    }

    #[test]
    fn evaluate_refuses_coordinates_beyond_the_limits_naming_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let o = run("scenarios/paper/case1.toml", &["--set", "mission.intervals=1"], &out);
        assert!(o.status.success(), "{}", stderr(&o));
        let c1 = out.join("scenario.toml");
        let good = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        // Line 5 holds step 3 (line 1 is the header, one UAV).
        let set = |col: usize, value: &str| -> String {
            let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
            let mut c: Vec<String> = lines[4].split(',').map(str::to_string).collect();
            assert_eq!(c[0], "3");
            c[col] = value.to_string();
            lines[4] = c.join(",");
            lines.join("\n") + "\n"
        };
        let file = dir.path().join("t.csv");
        for (col, value, name) in [(3, "1e308", "x_m"), (5, "-2e9", "z_m"), (6, "1e7", "heading_rad")] {
            std::fs::write(&file, set(col, value)).unwrap();
            let o = umbra(&["evaluate", c1.to_str().unwrap(), file.to_str().unwrap()]);
            assert_eq!(o.status.code(), Some(2), "{value}: {}", stderr(&o));
            let err = stderr(&o);
            assert!(
                err.contains("t.csv") && err.contains("line 5") && err.contains(&format!("column `{name}`")),
                "{err}"
            );
            assert!(o.stdout.is_empty(), "{value}: nothing printed");
        }
        // At the limit itself (10⁹ m) every figure is a finite number.
        std::fs::write(&file, set(3, "1e9")).unwrap();
        let o = umbra(&["evaluate", c1.to_str().unwrap(), file.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let ev: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for k in
            ["eavesdropping_ratio", "mean_disguise", "objective", "min_snr_margin_db", "min_mean_distance_margin_m"]
        {
            assert!(ev[k].as_f64().is_some_and(f64::is_finite), "{k}: {}", ev[k]);
        }
        assert_eq!(ev["violations"]["dynamics"], 2, "the jump out to 10⁹ m and back");
    }
}

/// Values that are valid but implausible warn, naming file, key, line and the likely unit
/// mistake; a wind that cannot be flown is refused.
mod implausible {
    use super::*;

    #[test]
    fn unit_mistakes_warn_with_file_key_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("units.toml");
        let text = case(1).replacen("turn_rate_rps = 1.0", "turn_rate_rps = 57.3", 1).replacen(
            "slot_s = 1.0 ",
            "slot_s = 1000.0 ",
            1,
        ) + "velocity_mps = [1000.0, 0.0]\n";
        std::fs::write(&file, text).unwrap();
        let o = umbra(&["check", file.to_str().unwrap()]);
        assert!(o.status.code() == Some(0) || o.status.code() == Some(3), "{}", stderr(&o));
        let err = stderr(&o);
        let f = file.display();
        for want in [
            format!(
                "warning: {f}: line 9: key `mission.slot_s`: 1000 s is above the plausible 0.01–60 s for a slot's length: milliseconds mistaken for seconds? (1000 ms is 1 s)"
            ),
            format!(
                "warning: {f}: line 44: key `uav[0].turn_rate_rps`: 57.3 rad/s is above the plausible 0.01–3.1416 rad/s for a UAV's turn rate: degrees mistaken for radians? (57.3 °/s is 1.0001 rad/s)"
            ),
            format!(
                "warning: {f}: line 51: key `node[0].velocity_mps`: 1000 m/s is above the plausible 0–70 m/s for a ground node's speed: km/h mistaken for m/s? (1000 km/h is 277.7778 m/s)"
            ),
        ] {
            assert!(err.contains(&want), "lacks {want}\n{err}");
        }
        assert_eq!(err.matches("warning:").count(), 3, "{err}");
        // The same warnings through --set, naming the key (no file line for a flag).
        let o = umbra(&[
            "run",
            repo("scenarios/paper/case1.toml").to_str().unwrap(),
            "--set",
            "uav[0].turn_rate_rps=57.3",
            "--set",
            "mission.intervals=1",
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("warning: key `uav[0].turn_rate_rps`: 57.3 rad/s is above"), "{}", stderr(&o));
    }

    #[test]
    fn wind_at_or_above_airspeed_under_flight_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o");
        let c5 = repo("scenarios/paper/case5.toml");
        // Case 5's slowest UAV is uav3 at 20 m/s: 20 is refused, 1000 too.
        for wind in ["1000", "20"] {
            let o = umbra(&[
                "run",
                c5.to_str().unwrap(),
                "--execution",
                "flight",
                "--wind-mps",
                wind,
                "--out",
                out.to_str().unwrap(),
            ]);
            assert_eq!(o.status.code(), Some(2), "{wind}: {}", stderr(&o));
            let want = format!(
                "key `execution.wind_mps`: a mean wind of {wind} m/s is at or above the slowest UAV's airspeed (`uav3`, uav[2].speed_mps = 20 m/s)"
            );
            assert!(stderr(&o).contains(&want), "{wind}: {}", stderr(&o));
            assert!(!out.exists());
        }
        // In the file, with its line; 12/20 = 0.6 of airspeed would only warn.
        let file = dir.path().join("windy.toml");
        let text = case(5) + "\n[execution]\nkind = \"flight\"\nwind_mps = 25.0\n";
        let line = text.lines().position(|l| l.starts_with("wind_mps")).unwrap() + 1;
        std::fs::write(&file, &text).unwrap();
        let o = umbra(&["check", file.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!("windy.toml: line {line}: key `execution.wind_mps`")), "{}", stderr(&o));
    }
}

/// `umbra keys` prints the README's key table, and the flags that override a key carry the
/// declared default in their help.
#[test]
fn keys_prints_the_readme_table_and_flags_show_declared_defaults() {
    let out = umbra(&["keys"]);
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).unwrap();
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    assert!(readme.contains(&table), "README.md does not contain `umbra keys`'s table:\n{table}");
    assert!(table.lines().any(|l| l.starts_with("| `planner.budget_nodes` |") && l.contains("`2000000`")));
    let help = String::from_utf8(umbra(&["run", "--help"]).stdout).unwrap();
    assert!(help.contains("(overrides `[planner] budget_nodes`) [default 2000000]"), "{help}");
    assert!(help.contains("(overrides `[execution] gust_tau_s`) [default 5.0]"), "{help}");
}

mod interrupt {
    use super::*;
    use std::process::Stdio;
    use std::time::{Duration, Instant};

    /// The entries of `dir` whose names mark a staging directory.
    fn staging(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .map(|d| d.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect::<Vec<_>>())
            .unwrap_or_default()
            .into_iter()
            .filter(|n| n.contains(".umbra-tmp-"))
            .collect()
    }

    #[test]
    fn ctrl_c_during_a_run_leaves_nothing_behind() {
        interrupt_leaves_nothing_behind("INT");
    }

    #[test]
    fn sigterm_during_a_run_leaves_nothing_behind() {
        interrupt_leaves_nothing_behind("TERM");
    }

    /// Sends `signal` to a run once its output is staged: the run removes the staging
    /// directory and the parent it created, and exits 130.
    fn interrupt_leaves_nothing_behind(signal: &str) {
        let dir = tempfile::tempdir().unwrap();
        // `o` does not exist yet: the run creates it, and the interrupt must remove it too.
        let parent = dir.path().join("o");
        let out = parent.join("x");
        // complete's exhaustive search over 40 intervals: many seconds, all of it after
        // the staging directory exists.
        let mut child = Command::new(env!("CARGO_BIN_EXE_umbra"))
            .args(["run", &repo("scenarios/paper/case5.toml").to_string_lossy(), "--planner", "complete"])
            .args(["--set", "mission.intervals=40", "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        while staging(&parent).is_empty() && t0.elapsed() < Duration::from_secs(30) {
            std::thread::sleep(Duration::from_millis(20));
        }
        let name = staging(&parent);
        assert_eq!(name.len(), 1, "the run staged its output: {name:?}");
        assert!(
            Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap().success()
        );
        let t0 = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t0.elapsed() > Duration::from_secs(30) {
                child.kill().ok();
                panic!("the run did not stop on SIG{signal}");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(130), "{err}");
        assert!(err.contains("interrupted: removed the unfinished output"), "{err}");
        assert!(!out.exists() && !parent.exists(), "nothing stays: {:?}", staging(dir.path()));
    }
}
