//! Sharded experiments: `compare|sweep --shard K/N` and `umbra merge`.
//!
//! - 4 shards merged are the unsharded compare.csv and continuous.csv byte for byte (and a
//!   sweep's sweep.csv), whatever order the shards are named in and however many workers
//!   each used;
//! - `--shard auto` reads the Slurm job-array variables;
//! - merge refuses shards of different scenarios, planners or versions, and names missing and
//!   duplicated slices; bad `--shard` values exit 2 and write nothing.

use crate::common::{repo, umbra_env as umbra};
use std::path::{Path, PathBuf};
use std::process::Output;

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A quick experiment: Case 1 with 2 intervals and 300 samples.
const QUICK: [&str; 4] = ["--set", "mission.intervals=2", "--set", "planner.samples=300"];
/// The planners, unless a test names others.
const PLANNERS: [&str; 2] = ["--planners", "rrt,random,rrt-paper"];

fn compare(out: &Path, extra: &[&str]) -> Output {
    let case1 = repo("scenarios/paper/case1.toml");
    let mut args = vec!["compare", case1.to_str().unwrap(), "--runs", "7", "--out", out.to_str().unwrap()];
    args.extend(QUICK);
    if !extra.contains(&"--planners") {
        args.extend(PLANNERS);
    }
    args.extend(extra);
    umbra(&args, &[])
}

fn merge(out: &Path, dirs: &[&Path]) -> Output {
    let mut args = vec!["merge".to_string()];
    args.extend(dirs.iter().map(|d| d.display().to_string()));
    args.extend(["--out".into(), out.display().to_string()]);
    umbra(&args.iter().map(String::as_str).collect::<Vec<_>>(), &[])
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn four_shards_merged_are_the_unsharded_tables() {
    let t = tempfile::tempdir().unwrap();
    let whole = t.path().join("whole");
    ok(compare(&whole, &[]));
    let shards: Vec<PathBuf> = (1..=4).map(|k| t.path().join(format!("s{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let jobs = if k % 2 == 0 { "1" } else { "2" };
        ok(compare(dir, &["--shard", &format!("{}/4", k + 1), "--jobs", jobs]));
    }
    // 7 runs in 4 shards: runs 0..1, 1..3, 3..5, 5..7; three planners each.
    let rows = |d: &Path| String::from_utf8(read(&d.join("compare.csv"))).unwrap().lines().count() - 1;
    assert_eq!(shards.iter().map(|d| rows(d)).collect::<Vec<_>>(), vec![3, 6, 6, 6]);
    let merged = t.path().join("merged");
    let order = [&shards[2], &shards[0], &shards[3], &shards[1]].map(|p| p.as_path());
    let o = ok(merge(&merged, &order));
    assert!(String::from_utf8_lossy(&o.stdout).contains("merged 4 shards of case1"));
    for f in ["compare.csv", "continuous.csv", "scenario.toml"] {
        assert_eq!(read(&merged.join(f)), read(&whole.join(f)), "{f}");
    }
    // timing.csv: the same (planner, run, interval) rows; the times are each shard's own.
    let keys = |d: &Path| -> Vec<String> {
        String::from_utf8(read(&d.join("timing.csv")))
            .unwrap()
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect()
    };
    assert_eq!(keys(&merged), keys(&whole));
    assert!(merged.join("merged.json").is_file() && merged.join(".umbra-output").is_file());
    let manifest: serde_json::Value = serde_json::from_slice(&read(&shards[1].join("shard.json"))).unwrap();
    assert_eq!(
        (manifest["index"].as_u64(), manifest["first_run"].as_u64(), manifest["end_run"].as_u64()),
        (Some(2), Some(1), Some(3))
    );
}

#[test]
fn sweep_shards_merge_to_the_unsharded_sweep() {
    let t = tempfile::tempdir().unwrap();
    let case1 = repo("scenarios/paper/case1.toml");
    let sweep = |out: &Path, extra: &[&str]| {
        let mut args =
            vec!["sweep", case1.to_str().unwrap(), "--param", "eavesdropping.threshold_db", "--values", "3,2"];
        args.extend(["--runs", "3", "--out", out.to_str().unwrap()]);
        args.extend(QUICK);
        args.extend(PLANNERS);
        args.extend(extra);
        ok(umbra(&args, &[]))
    };
    let whole = t.path().join("whole");
    sweep(&whole, &[]);
    let shards: Vec<PathBuf> = (1..=3).map(|k| t.path().join(format!("s{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        sweep(d, &["--shard", &format!("{}/3", k + 1)]);
    }
    let merged = t.path().join("merged");
    ok(merge(&merged, &shards.iter().map(PathBuf::as_path).collect::<Vec<_>>()));
    for f in ["sweep.csv", "continuous.csv", "scenario.toml", "points/2.toml", "points/3.toml"] {
        assert_eq!(read(&merged.join(f)), read(&whole.join(f)), "{f}");
    }
}

#[test]
fn shard_auto_reads_the_slurm_array() {
    let t = tempfile::tempdir().unwrap();
    let case1 = repo("scenarios/paper/case1.toml");
    let out = t.path().join("auto");
    let mut args =
        vec!["compare", case1.to_str().unwrap(), "--runs", "4", "--shard", "auto", "--out", out.to_str().unwrap()];
    args.extend(QUICK);
    args.extend(PLANNERS);
    // --array=1-2: task 2 of 2.
    let env = [("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_COUNT", "2"), ("SLURM_ARRAY_TASK_MIN", "1")];
    ok(umbra(&args, &env));
    let m: serde_json::Value = serde_json::from_slice(&read(&out.join("shard.json"))).unwrap();
    assert_eq!((m["index"].as_u64(), m["count"].as_u64(), m["first_run"].as_u64()), (Some(2), Some(2), Some(2)));
    let o = umbra(&args, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_ID is not set"));
}

#[test]
fn bad_shards_exit_2_and_write_nothing() {
    let t = tempfile::tempdir().unwrap();
    for (shard, says) in [
        ("5/4", "1 ≤ K ≤ N"),
        ("0/4", "1 ≤ K ≤ N"),
        ("two/4", "is not K/N"),
        ("8/8", "8 shards of 7 runs would leave some empty"),
    ] {
        let out = t.path().join("x").join("out");
        let o = compare(&out, &["--shard", shard]);
        assert_eq!(o.status.code(), Some(2), "{shard}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{shard}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(!t.path().join("x").exists(), "{shard} wrote something");
    }
}

#[test]
fn merge_refuses_foreign_missing_and_duplicated_shards() {
    let t = tempfile::tempdir().unwrap();
    let s: Vec<PathBuf> = (1..=3).map(|k| t.path().join(format!("s{k}"))).collect();
    for (k, d) in s.iter().enumerate() {
        ok(compare(d, &["--shard", &format!("{}/3", k + 1)]));
    }
    let other_scenario = t.path().join("o1");
    ok(compare(&other_scenario, &["--shard", "3/3", "--set", "safety.d_safe_m=25"]));
    let other_planners = t.path().join("o2");
    ok(compare(&other_planners, &["--shard", "3/3", "--planners", "rrt,random"]));
    let other_version = t.path().join("o3");
    ok(compare(&other_version, &["--shard", "3/3"]));
    let m = String::from_utf8(read(&other_version.join("shard.json"))).unwrap();
    std::fs::write(other_version.join("shard.json"), m.replace(env!("CARGO_PKG_VERSION"), "0.0.0-other")).unwrap();
    let cases: [(&[&Path], &str); 5] = [
        (&[&s[0], &s[2]], "missing slices: shard 2/3 (runs 2..4)"),
        (&[&s[0], &s[1], &s[1], &s[2]], "duplicated slice: shard 2/3"),
        (&[&s[0], &s[1], &other_scenario], "shards of different scenarios: scenario.toml differs"),
        (&[&s[0], &s[1], &other_planners], "shards of different planners"),
        (&[&s[0], &s[1], &other_version], "shards of different Umbra versions"),
    ];
    for (dirs, says) in cases {
        let out = t.path().join("merged");
        let o = merge(&out, dirs);
        assert_eq!(o.status.code(), Some(2), "{says}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{says}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.exists(), "{says}: wrote {}", out.display());
    }
    let o = merge(&t.path().join("m"), &[t.path()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard.json"));
}
