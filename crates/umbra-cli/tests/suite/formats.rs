//! `umbra formats`: the declarations of every output file, and real outputs read against them
//! by tools/check_outputs.py.

use crate::common::{check_outputs, ok, repo_string, stdout, text, umbra};

/// The declarations as `umbra formats --json` prints them.
fn formats() -> serde_json::Value {
    let o = umbra(&["formats", "--json"]);
    ok(&o);
    serde_json::from_str(&stdout(&o)).expect("umbra formats --json prints JSON")
}

/// The declaration of `path` (the first, as check_outputs.py takes it, among those with no
/// `beside` file or with `beside` in `siblings`).
fn declaration<'a>(doc: &'a serde_json::Value, path: &str, siblings: &[&str]) -> &'a serde_json::Value {
    doc["files"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["beside"].as_str().is_none_or(|b| siblings.contains(&b)))
        .find(|f| f["path"] == path)
        .unwrap_or_else(|| panic!("{path}: no declaration"))
}

fn header(decl: &serde_json::Value) -> Vec<&str> {
    decl["columns"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect()
}

#[test]
fn formats_json_lists_every_file_with_typed_columns() {
    let doc = formats();
    assert_eq!(doc["umbra_version"], env!("CARGO_PKG_VERSION"));
    for (path, form) in [
        ("trajectory.csv", "csv"),
        ("track.csv", "csv"),
        ("metrics.json", "json"),
        ("intervals.csv", "csv"),
        ("outage.csv", "csv"),
        ("timing.json", "json"),
        ("compare.csv", "csv"),
        ("sweep.csv", "csv"),
        ("continuous.csv", "csv"),
        ("timing.csv", "csv"),
        ("compare.json", "json"),
        ("sweep.json", "json"),
        ("shard.json", "json"),
        ("merged.json", "json"),
        ("table2.csv", "csv"),
        ("table3.csv", "csv"),
        ("table4.csv", "csv"),
        ("fig3.csv", "csv"),
        ("fig12.csv", "csv"),
        ("team.csv", "csv"),
        ("resources.csv", "csv"),
        ("agents/*.jsonl", "jsonl"),
        ("qgc/*.plan", "json"),
        ("mission.geojson", "json"),
        ("scenario.toml", "toml"),
    ] {
        assert_eq!(declaration(&doc, path, &[])["format"], form, "{path}");
    }
    let kinds = ["number", "integer", "word", "boolean"];
    for f in doc["files"].as_array().unwrap().iter().filter(|f| f["format"] == "csv") {
        for c in f["columns"].as_array().unwrap() {
            assert!(kinds.contains(&c["kind"].as_str().unwrap()), "{f}");
            assert!(c["empty"].is_boolean(), "{f}");
        }
    }
    let trajectory = declaration(&doc, "trajectory.csv", &[]);
    assert_eq!(header(trajectory), ["step", "t_s", "uav", "x_m", "y_m", "z_m", "heading_rad"]);
    assert_eq!(trajectory["columns"][0]["kind"], "integer");
    let status = &declaration(&doc, "intervals.csv", &[])["columns"][3];
    assert_eq!(status["name"], "status");
    assert!(status["words"].as_array().unwrap().contains(&"best-found".into()), "{status}");
    // A sweep's continuous.csv leads with its parameter and value; compare's does not.
    assert_eq!(header(declaration(&doc, "continuous.csv", &["sweep.csv"]))[..3], ["param", "value", "planner"]);
    assert_eq!(header(declaration(&doc, "continuous.csv", &[]))[0], "planner");
    // A team's metrics.json also allows the null of a killed agent's exit code.
    let nullable = |siblings: &[&str]| declaration(&doc, "metrics.json", siblings)["nullable"].clone();
    assert!(nullable(&["team.csv"]).as_array().unwrap().contains(&"code".into()));
    assert!(!nullable(&[]).as_array().unwrap().contains(&"code".into()));

    let o = umbra(&["formats"]);
    ok(&o);
    let table = stdout(&o);
    assert!(table.contains("trajectory.csv: csv (written by run, demo, team)\n"), "{table}");
    assert!(table.contains("  min_separation_m                 number, or empty\n"), "{table}");
}

/// A run's and a comparison's files have the declared headers, and check_outputs.py reads them
/// without a problem; a non-finite cell and an undeclared CSV file are problems it names.
#[test]
fn real_outputs_match_their_declarations() {
    let doc = formats();
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let case5 = repo_string("scenarios/paper/case5.toml");
    let short = ["--set", "mission.intervals=2", "--planner", "random"];
    ok(&umbra(&[&["run", case5.as_str()][..], &short, &["--out", run.to_str().unwrap()]].concat()));
    let compare = dir.path().join("compare");
    ok(&umbra(&[
        "compare",
        &case5,
        "--planners",
        "random,rrt-paper",
        "--runs",
        "1",
        "--set",
        "mission.intervals=2",
        "--out",
        compare.to_str().unwrap(),
    ]));
    for (d, names) in [
        (&run, &["trajectory.csv", "intervals.csv"][..]),
        (&compare, &["compare.csv", "continuous.csv", "timing.csv"][..]),
    ] {
        for name in names {
            let text = std::fs::read_to_string(d.join(name)).unwrap();
            let first = text.lines().next().unwrap();
            assert_eq!(first, header(declaration(&doc, name, &[])).join(","), "{name}");
        }
    }
    let o = check_outputs(&[&run]);
    assert!(o.status.success(), "{}", text(&o));
    let o = check_outputs(&[&compare]);
    assert!(o.status.success(), "{}", text(&o));

    let trajectory = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let mut lines: Vec<String> = trajectory.lines().map(String::from).collect();
    let mut cells: Vec<&str> = lines[2].split(',').collect();
    cells[5] = "NaN";
    lines[2] = cells.join(",");
    std::fs::write(run.join("trajectory.csv"), lines.join("\n") + "\n").unwrap();
    std::fs::write(run.join("extra.csv"), "a\n1\n").unwrap();
    let o = check_outputs(&[&run]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let out = stdout(&o);
    assert!(out.contains("trajectory.csv: line 3: column `z_m`: 'NaN' is not finite"), "{out}");
    assert!(out.contains("extra.csv: no declaration"), "{out}");
}
