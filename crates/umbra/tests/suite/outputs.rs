//! Every file Umbra writes is as its declaration says (umbra::format::schema, `umbra formats`):
//! every number finite, a `null` (JSON) or an empty cell (CSV) only where declared, every CSV
//! header the declared one and every cell of its column's kind: for every planner and both
//! executions, on scenarios drawn at the edges of what validation accepts.

use crate::fixtures::Random;
use proptest::prelude::*;
use umbra::evaluate::continuous;
use umbra::format::experiment::{continuous_csv, runs_csv, timing_csv};
use umbra::format::run::{intervals_csv, metrics_json, outage_csv, timing_json, track_csv, trajectory_csv};
use umbra::format::schema;
use umbra::scenario::{Criterion, ExecutionKind, Obstacle, PlannerKind, Shape, Track};
use umbra::{Scenario, evaluate, experiment, mission, plan};

/// The declaration of the file `name` (umbra::format::schema), as `umbra formats` lists it.
fn declared(name: &str) -> &'static schema::FileFormat {
    schema::find(schema::FILES, name, |_| false).unwrap_or_else(|| panic!("{name}: no declaration"))
}

fn check_json(v: &serde_json::Value, key: &str, path: &str, nullable: &[&str]) -> Result<(), TestCaseError> {
    match v {
        serde_json::Value::Null => prop_assert!(nullable.contains(&key), "undeclared null at {path}"),
        serde_json::Value::Number(n) => prop_assert!(n.as_f64().is_some_and(f64::is_finite), "{path} = {n}"),
        serde_json::Value::Array(a) => {
            for (k, x) in a.iter().enumerate() {
                check_json(x, key, &format!("{path}[{k}]"), nullable)?;
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                check_json(x, k, &format!("{path}.{k}"), nullable)?;
            }
        }
        _ => {}
    }
    Ok(())
}

/// `text` parses as JSON (serde_json refuses NaN and Infinity literals) with `null` only under
/// the keys the declaration of `name` lists.
fn check_text_json(text: &str, name: &str) -> Result<(), TestCaseError> {
    let schema::Content::Json { nullable } = declared(name).content else { panic!("{name} is not declared JSON") };
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
    check_json(&v, "", name, nullable)
}

/// The header is the declaration's, and every cell is of its column's kind (finite numbers,
/// declared words, empty only where declared).
fn check_csv(bytes: &[u8], name: &str) -> Result<(), TestCaseError> {
    let table = declared(name).table().unwrap_or_else(|| panic!("{name} is not declared CSV"));
    let columns: Vec<&schema::Column> = table.all().collect();
    let mut r = csv::Reader::from_reader(bytes);
    let headers = r.headers().unwrap().clone();
    prop_assert!(headers.iter().eq(table.header()), "{name}: header {headers:?}");
    for rec in r.records() {
        let rec = rec.unwrap();
        prop_assert_eq!(rec.len(), columns.len(), "{}: {:?}", name, rec);
        for (c, cell) in columns.iter().zip(rec.iter()) {
            if let Err(e) = c.check(cell) {
                prop_assert!(
                    false,
                    "{name}: line {}: column `{}`: {e}",
                    rec.position().map_or(0, |p| p.line()),
                    c.name
                );
            }
        }
    }
    Ok(())
}

/// A valid scenario near the edges: fast or slow UAVs, strong or faint links, a steep or
/// shallow path loss, long or short slots.
fn edge_scenario(base: Scenario, speed: f64, slot_s: f64, power_dbm: f64, exponent: f64) -> Option<Scenario> {
    let mut s = base;
    for u in &mut s.uavs {
        u.speed_mps = speed;
    }
    s.mission.slot_s = slot_s;
    s.channel.tx_power_dbm = power_dbm;
    s.channel.path_loss_exponent = exponent;
    s.planner.search.budget_nodes = 300;
    s.validate().ok().map(|()| s)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn every_number_written_is_finite_or_a_documented_null(
        uavs in 1usize..4, nodes in 1usize..3, slots in 1usize..4,
        layout in proptest::collection::vec(0.0..1.0f64, 12),
        speed in prop_oneof![Just(0.001), Just(25.0), Just(5e4)],
        slot_s in prop_oneof![Just(1e-3), Just(1.0), Just(50.0)],
        power in prop_oneof![Just(-500.0), Just(20.0), Just(500.0)],
        exponent in prop_oneof![Just(0.5), Just(2.0), Just(9.0)],
        flight in any::<bool>(),
        world in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let base = Random { uavs, nodes, slots, intervals: 2, samples: 40, paths: 3, combinations: 5, layout }.build();
        let Some(mut s) = edge_scenario(base, speed, slot_s, power, exponent) else { return Ok(()) };
        s.mission.seed = seed;
        if world {
            // An obstacle over the first node, a moving node, and the outage criterion.
            let [x, y, _] = s.nodes[0].position_m;
            s.obstacles.push(Obstacle {
                name: "o".into(),
                shape: Shape::Cylinder { centre_m: [x, y], radius_m: 60.0 },
                z_min_m: 0.0,
                z_max_m: 450.0,
                track: Some(Track::Velocity { start_m: [0.0; 3], velocity_mps: [3.0, 0.0, 0.0] }),
            });
            let q = s.nodes[nodes - 1].position_m;
            s.nodes[nodes - 1].track = Some(Track::Velocity { start_m: q, velocity_mps: [0.0, 4.0, 0.0] });
            s.eavesdropping.criterion = Criterion::Outage { max: 0.05 };
            s.eavesdropping.fading_draws = 20;
            if s.validate().is_err() {
                return Ok(());
            }
        }
        if flight {
            s.execution.kind = ExecutionKind::Flight;
            s.execution.fine_step_s = s.mission.slot_s / 4.0;
            // Below the slowest airspeed, which a flight mission requires.
            let slowest = s.uavs.iter().map(|u| u.speed_mps).fold(f64::INFINITY, f64::min);
            s.execution.wind_mps = 3.0_f64.min(0.5 * slowest);
            s.execution.gust_mps = 1.0;
            s.execution.noise_m = 0.5;
        }
        for &kind in PlannerKind::ALL {
            let mut p = match plan::build_as(kind, &s) {
                Ok(p) => p,
                // `complete` refuses moving nodes (its bounds assume them stationary).
                Err(_) if world && matches!(kind, PlannerKind::Complete | PlannerKind::CompleteCertified) => continue,
                Err(e) => panic!("{kind:?}: {e}"),
            };
            let r = mission::fly(&s, p.as_mut()).unwrap();
            let e = evaluate(&s, &r.trajectory).unwrap();
            let c = continuous::evaluate_record(&s, &r).unwrap();
            check_csv(&trajectory_csv(&s, &r.trajectory).unwrap(), "trajectory.csv")?;
            if let Some(t) = &r.track {
                check_csv(&track_csv(&s, t).unwrap(), "track.csv")?;
            }
            check_csv(&intervals_csv(&s, &e, &r).unwrap(), "intervals.csv")?;
            if let Some(bytes) = outage_csv(&s, &e).unwrap() {
                check_csv(&bytes, "outage.csv")?;
            }
            check_text_json(&metrics_json(&s, &e, Some(&r), Some(&c)).unwrap(), "metrics.json")?;
            check_text_json(&metrics_json(&s, &e, None, Some(&c)).unwrap(), "metrics.json")?;
            check_text_json(&timing_json(&r, 1).unwrap(), "timing.json")?;
        }
        let factories: Vec<experiment::PlannerFactory> =
            [PlannerKind::Rrt, PlannerKind::Random].into_iter().map(Into::into).collect();
        let results = experiment::compare(&s, &factories, 2, &()).unwrap();
        let groups = [(vec![], results.as_slice())];
        check_csv(&runs_csv(&[], &groups).unwrap(), "compare.csv")?;
        check_csv(&continuous_csv(&[], &groups).unwrap(), "continuous.csv")?;
        check_csv(&timing_csv(&[], &groups).unwrap(), "timing.csv")?;
    }
}

/// `complete` proves an interval infeasible with bound −∞ (the maximum over an empty set) and
/// gap 0; a search that finds no plan has gap +∞. intervals.csv used to write `-inf` and `inf`;
/// it writes empty cells, and compare's `max_gap` ranges over intervals with a plan.
#[test]
fn infinite_search_bounds_are_written_as_empty_cells() {
    let mut s = crate::fixtures::case(umbra::scenarios::CASE1, 1, 200);
    s.eavesdropping.threshold_db = 30.0; // no placement can reach it: proven infeasible
    s.planner.search.budget_nodes = 5000;
    let mut p = plan::build_as(PlannerKind::Complete, &s).unwrap();
    let r = mission::fly(&s, p.as_mut()).unwrap();
    let report = r.intervals[0].search.unwrap();
    assert_eq!((report.bound, report.gap), (f64::NEG_INFINITY, 0.0), "proven infeasible");
    let e = evaluate(&s, &r.trajectory).unwrap();
    let text = String::from_utf8(intervals_csv(&s, &e, &r).unwrap()).unwrap();
    let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(&row[10..], ["", "0", &report.nodes.to_string(), "", "false", ""], "{text}");
    let results = experiment::compare(&s, &[PlannerKind::Complete.into()], 1, &()).unwrap();
    let csv = String::from_utf8(runs_csv(&[], &[(vec![], results.as_slice())]).unwrap()).unwrap();
    let cells: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(cells[12], "0", "max_gap of the proven interval: {csv}");
    assert!(cells.iter().all(|c| !c.contains("inf")), "{csv}");
}
