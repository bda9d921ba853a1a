//! Fuzzing the inputs Umbra reads, with proptest: arbitrary bytes, and structure-aware
//! mutations of real files (deleted keys and lines, values of the wrong type, extreme numbers,
//! huge arrays, duplicated tables). The property is that nothing panics: every input is
//! either accepted (and then planned, flown and evaluated without a panic) or refused with an
//! error.
//!
//! The default suite runs a short form of each target. The long form, ≥ 10⁵ executions each:
//!
//! ```sh
//! cargo test --release -p umbra --test suite fuzz -- --ignored
//! ```
//!
//! (`UMBRA_FUZZ_CASES=N` sets the count of the long form.)

use proptest::prelude::*;
use umbra::evaluate::continuous;
use umbra::format::run::{read_trajectory_csv, trajectory_csv};
use umbra::scenario::PlannerKind;
use umbra::{Scenario, evaluate, mission, plan};

fn long_cases() -> u32 {
    std::env::var("UMBRA_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(100_000)
}

/// Values a mutation may put in place of a key's value.
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "3.5",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "\"text\"",
    "\"\"",
    "true",
    "[]",
    "[1.0]",
    "[0.0, 0.0]",
    "[1e300, -1e300, 0.0]",
    "[nan, 0.0, 400.0]",
    "{}",
    "{ a = 1 }",
    "[[1.0]]",
    "2024-01-01",
    "\"rrt\"",
    "\"complete\"",
    "\"flight\"",
    "0.0000001",
];

/// Applies `ops` to the lines of a scenario: each op is (kind, line, value index).
fn mutate(text: &str, ops: &[(u8, usize, usize)]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for &(kind, at, v) in ops {
        if lines.is_empty() {
            break;
        }
        let k = at % lines.len();
        match kind % 6 {
            0 => {
                lines.remove(k);
            }
            1 => {
                if let Some((key, _)) = lines[k].split_once('=') {
                    lines[k] = format!("{key}= {}", VALUES[v % VALUES.len()]);
                }
            }
            2 => {
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            3 => {
                // A huge array in place of a value.
                if let Some((key, _)) = lines[k].split_once('=') {
                    let n = 1 + v % 20_000;
                    lines[k] = format!("{key}= [{}]", vec!["1.0"; n].join(", "));
                }
            }
            4 => {
                // Many copies of a table, e.g. thousands of [[uav]].
                let block: Vec<String> = lines[k..].iter().take(9).cloned().collect();
                for _ in 0..(v % 64) {
                    lines.extend(block.iter().cloned());
                }
            }
            _ => {
                lines[k] = lines[k].chars().rev().collect();
            }
        }
    }
    lines.join("\n") + "\n"
}

/// Parses `text`; if valid and small enough to fly quickly, flies one short interval with
/// every planner and evaluates it. Must never panic.
fn exercise_scenario(text: &str) {
    let Ok(s) = Scenario::from_toml_str(text) else { return };
    let _ = s.warnings();
    let _ = s.to_toml_string();
    if s.uavs.len() * s.nodes.len() > 64 || s.mission.slots > 20 {
        return;
    }
    let Ok(mut s) = s.with_overrides([
        ("mission.intervals", "1"),
        ("planner.samples", "20"),
        ("planner.budget_nodes", "200"),
        ("planner.search_nodes", "200"),
        ("execution.fine_step_s", "0.5"),
    ]) else {
        return;
    };
    s.planner.tree.paths = s.planner.tree.paths.min(5);
    s.planner.tree.combinations = s.planner.tree.combinations.min(10);
    for &kind in PlannerKind::ALL {
        let Ok(mut p) = plan::build_as(kind, &s) else { continue };
        let Ok(r) = mission::fly(&s, p.as_mut()) else { continue };
        let _ = evaluate(&s, &r.trajectory);
        let _ = continuous::evaluate_record(&s, &r);
    }
}

fn shipped() -> Vec<&'static str> {
    umbra::scenarios::PAPER_CASES.iter().map(|(_, t)| *t).collect()
}

fn mutation() -> impl Strategy<Value = (usize, Vec<(u8, usize, usize)>)> {
    (0usize..6, proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 1..4))
}

/// A real trajectory.csv (Case 2, two intervals of random flight) and its scenario.
fn trajectory_fixture() -> &'static (Scenario, String) {
    static FIXTURE: std::sync::OnceLock<(Scenario, String)> = std::sync::OnceLock::new();
    FIXTURE.get_or_init(|| {
        let mut s = Scenario::from_toml_str(umbra::scenarios::CASE2).unwrap();
        s.mission.intervals = 2;
        let mut p = plan::build_as(PlannerKind::Random, &s).unwrap();
        let r = mission::fly(&s, p.as_mut()).unwrap();
        let text = String::from_utf8(trajectory_csv(&s, &r.trajectory).unwrap()).unwrap();
        (s, text)
    })
}

/// Cells a CSV mutation may write.
const CELLS: &[&str] =
    &["", "nan", "inf", "-0", "1e400", "uav1", "uav2", "uav9", "0", "1", "30", "-5", "x", "\"", ",,"];

fn mutate_csv(text: &str, ops: &[(u8, usize, usize)]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for &(kind, at, v) in ops {
        if lines.is_empty() {
            break;
        }
        let k = at % lines.len();
        match kind % 5 {
            0 => {
                lines.remove(k);
            }
            1 => {
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            2 => {
                let mut cells: Vec<String> = lines[k].split(',').map(String::from).collect();
                let c = v % cells.len().max(1);
                if let Some(cell) = cells.get_mut(c) {
                    *cell = CELLS[(v / 7) % CELLS.len()].to_string();
                }
                lines[k] = cells.join(",");
            }
            3 => {
                let mut cells: Vec<String> = lines[k].split(',').map(String::from).collect();
                cells.truncate(v % 9);
                lines[k] = cells.join(",");
            }
            _ => lines[k].push_str(",extra"),
        }
    }
    lines.join(if at_crlf(ops) { "\r\n" } else { "\n" }) + "\n"
}

fn at_crlf(ops: &[(u8, usize, usize)]) -> bool {
    ops.first().is_some_and(|o| o.0 & 0x80 != 0)
}

fn exercise_trajectory(s: &Scenario, bytes: &[u8]) {
    if let Ok(t) = read_trajectory_csv(bytes, s) {
        let _ = evaluate(s, &t);
        let _ = continuous::evaluate_segments(s, &t, 4);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn fuzz_scenario_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        exercise_scenario(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn fuzz_scenario_mutations((base, ops) in mutation()) {
        exercise_scenario(&mutate(shipped()[base], &ops));
    }

    #[test]
    fn fuzz_trajectory_csv(ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 1..5),
                           bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
        let (s, text) = trajectory_fixture();
        exercise_trajectory(s, mutate_csv(text, &ops).as_bytes());
        exercise_trajectory(s, &bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: long_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    #[ignore = "long fuzzing run (≥ 10⁵ executions): cargo test --release -p umbra --test suite fuzz -- --ignored"]
    fn fuzz_scenario_bytes_long(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
        exercise_scenario(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    #[ignore = "long fuzzing run (≥ 10⁵ executions): cargo test --release -p umbra --test suite fuzz -- --ignored"]
    fn fuzz_scenario_mutations_long((base, ops) in mutation()) {
        exercise_scenario(&mutate(shipped()[base], &ops));
    }

    #[test]
    #[ignore = "long fuzzing run (≥ 10⁵ executions): cargo test --release -p umbra --test suite fuzz -- --ignored"]
    fn fuzz_trajectory_csv_long(ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 1..5),
                                bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let (s, text) = trajectory_fixture();
        exercise_trajectory(s, mutate_csv(text, &ops).as_bytes());
        exercise_trajectory(s, &bytes);
    }
}
