//! One run's files: trajectory.csv, track.csv, metrics.json, intervals.csv, timing.json.

use super::schema::{Column, names};
use super::{Cell, FormatError, Result, cells_csv, num};
use crate::evaluate::Evaluation;
use crate::evaluate::continuous::ContinuousEvaluation;
use crate::execution::FineTrack;
use crate::mission::{MissionRecord, Trajectory};
use crate::model::dynamics::UavState;
use crate::scenario::Scenario;
use serde::Serialize;
use std::time::Duration;

/// The columns of trajectory.csv.
pub const TRAJECTORY_COLUMNS: [Column; 7] = [
    Column::integer("step"),
    Column::number("t_s"),
    Column::text("uav"),
    Column::number("x_m"),
    Column::number("y_m"),
    Column::number("z_m"),
    Column::number("heading_rad"),
];

/// The header of trajectory.csv, exactly.
pub const TRAJECTORY_HEADER: [&str; 7] = names(&TRAJECTORY_COLUMNS);

/// trajectory.csv: one row per UAV per step, step-major, full precision.
pub fn trajectory_csv(scenario: &Scenario, trajectory: &Trajectory) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(TRAJECTORY_HEADER)?;
    for step in 0..=trajectory.steps() {
        let t = step as f64 * scenario.mission.slot_s;
        for (uav, states) in scenario.uavs.iter().zip(&trajectory.states) {
            let s = &states[step];
            w.write_record([
                step.to_string(),
                num(t),
                uav.name.clone(),
                num(s.position_m[0]),
                num(s.position_m[1]),
                num(s.position_m[2]),
                num(s.heading_rad),
            ])?;
        }
    }
    Ok(w.into_inner()?)
}

/// The columns of track.csv.
pub const TRACK_COLUMNS: [Column; 7] = [
    Column::number("t_s"),
    Column::text("uav"),
    Column::number("x_m"),
    Column::number("y_m"),
    Column::number("z_m"),
    Column::number("heading_rad"),
    Column::number("speed_mps"),
];

/// The header of track.csv, exactly.
pub const TRACK_HEADER: [&str; 7] = names(&TRACK_COLUMNS);

/// track.csv: the fine-step track of `flight`, one row per UAV per fine instant, time-major,
/// full precision; speed_mps is the airspeed v of (1) over the step ending at that instant.
pub fn track_csv(scenario: &Scenario, track: &FineTrack) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(TRACK_HEADER)?;
    for k in 0..track.instants() {
        let t = num(track.time_s(k));
        for (uav, samples) in scenario.uavs.iter().zip(&track.samples) {
            let s = &samples[k];
            w.write_record([
                t.as_str(),
                uav.name.as_str(),
                &num(s.position_m[0]),
                &num(s.position_m[1]),
                &num(s.position_m[2]),
                &num(s.heading_rad),
                &num(s.speed_mps),
            ])?;
        }
    }
    Ok(w.into_inner()?)
}

/// Reads a trajectory.csv for `scenario`: every UAV at every step 0..=K·L, once, with
/// `t_s` = step·τ and finite numbers. Errors name the line and the column.
pub fn read_trajectory_csv(bytes: &[u8], scenario: &Scenario) -> Result<Trajectory> {
    let bad = |line: usize, message: String| FormatError::Read { line: Some(line), message };
    let mut r = csv::ReaderBuilder::new().from_reader(bytes);
    // Line numbers from byte offsets: the reader's own count is off by one after CRLF line
    // ends, where it places a record at the `\n` that ends the line before.
    let (mut counted_to, mut lines_before) = (0usize, 0usize);
    let mut line_at = |byte: usize| {
        let byte = if bytes.get(byte) == Some(&b'\n') { byte + 1 } else { byte }.min(bytes.len());
        if byte >= counted_to {
            lines_before += bytes[counted_to..byte].iter().filter(|&&b| b == b'\n').count();
            counted_to = byte;
        }
        lines_before + 1
    };
    let headers = r.headers().map_err(|e| bad(1, e.to_string()))?.clone();
    if headers.iter().ne(TRAJECTORY_HEADER) {
        return Err(bad(
            1,
            format!(
                "the header must be exactly `{}`, got `{}`",
                TRAJECTORY_HEADER.join(","),
                headers.iter().collect::<Vec<_>>().join(",")
            ),
        ));
    }
    let steps = scenario.mission.total_steps();
    let n = scenario.uavs.len();
    let mut cells: Vec<Option<UavState>> = vec![None; n * (steps + 1)];
    for rec in r.records() {
        let rec = rec
            .map_err(|e| FormatError::Read { line: e.position().map(|p| p.line() as usize), message: e.to_string() })?;
        let line = rec.position().map_or(0, |p| line_at(p.byte() as usize));
        let at = |col: usize| rec.get(col).unwrap_or("");
        let field = |col: usize| -> Result<f64> {
            let text = at(col);
            text.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                bad(line, format!("column `{}`: `{text}` is not a finite number", TRAJECTORY_HEADER[col]))
            })
        };
        let step: usize =
            at(0).parse().map_err(|_| bad(line, format!("column `step`: `{}` is not a step number", at(0))))?;
        if step > steps {
            return Err(bad(line, format!("column `step`: {step} is beyond the mission's last step {steps}")));
        }
        let Some(i) = scenario.uav_index(at(2)) else {
            return Err(bad(line, format!("column `uav`: `{}` is not a UAV of the scenario", at(2))));
        };
        let t_s = field(1)?;
        let expected_t = step as f64 * scenario.mission.slot_s;
        if (t_s - expected_t).abs() > 1e-9 * expected_t.abs().max(1.0) {
            return Err(bad(
                line,
                format!("column `t_s`: {t_s} is not step × τ = {step} × {} = {expected_t}", scenario.mission.slot_s),
            ));
        }
        // Within the scenario's own limits, every distance, angle and SNR computed from the
        // states stays a finite number.
        let within = |col: usize, max: f64| -> Result<f64> {
            let v = field(col)?;
            if v.abs() <= max {
                Ok(v)
            } else {
                Err(bad(
                    line,
                    format!(
                        "column `{}`: {v:e} is beyond ±{max:e}, the range within which Umbra's distances and SNRs stay finite",
                        TRAJECTORY_HEADER[col]
                    ),
                ))
            }
        };
        let extent = crate::scenario::limits::MAX_EXTENT_M;
        let state = UavState {
            position_m: [within(3, extent)?, within(4, extent)?, within(5, extent)?],
            heading_rad: within(6, crate::scenario::limits::MAX_HEADING_RAD)?,
        };
        let cell = &mut cells[step * n + i];
        if cell.is_some() {
            return Err(bad(line, format!("`{}` at step {step} appears twice", at(2))));
        }
        *cell = Some(state);
    }
    let mut states = vec![Vec::with_capacity(steps + 1); n];
    for step in 0..=steps {
        for (i, s) in states.iter_mut().enumerate() {
            match cells[step * n + i] {
                Some(c) => s.push(c),
                None => {
                    return Err(FormatError::Read {
                        line: None,
                        message: format!("no row for `{}` at step {step}", scenario.uavs[i].name),
                    });
                }
            }
        }
    }
    Ok(Trajectory { states })
}

#[derive(Serialize)]
struct Metrics<'a> {
    scenario: &'a str,
    planner: &'a str,
    seed: u64,
    umbra_version: &'a str,
    uavs: usize,
    nodes: usize,
    intervals: usize,
    slots: usize,
    slot_s: f64,
    steps: usize,
    eavesdropping_ratio: f64,
    mean_disguise: f64,
    objective: f64,
    min_snr_margin_db: f64,
    min_separation_m: Option<f64>,
    min_mean_distance_margin_m: f64,
    infeasible_intervals: usize,
    planner_infeasible_intervals: Option<usize>,
    dynamics: Dynamics,
    per_uav: Vec<PerUav<'a>>,
    per_node: Vec<PerNode<'a>>,
    execution: &'a str,
    acquisition_step: Option<usize>,
    time_to_first_eavesdrop_s: Option<f64>,
    eavesdropping_ratio_after_acquisition: Option<f64>,
    eavesdropping_ratio_after_first_eavesdrop: Option<f64>,
    arrival_lower_bound_s: Option<f64>,
    ingress_intervals: Option<usize>,
    lapses: Option<Vec<serde_json::Value>>,
    start_matches_scenario: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_obstacle_clearance_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    criterion: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    outage_max: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_outage_probability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    decoded_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fading_draws: Option<usize>,
    violations: Counts,
    #[serde(skip_serializing_if = "Option::is_none")]
    continuous: Option<Continuous<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    violation_list: Option<Vec<serde_json::Value>>,
}

/// metrics.json's `violations` (and `continuous.violations`): how many times each constraint
/// broke.
#[derive(Serialize)]
struct Counts {
    eavesdropping: usize,
    safety: usize,
    mean_distance: usize,
    dynamics: usize,
    start: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    obstacle: Option<usize>,
    total: usize,
}

impl Counts {
    /// The counts; `obstacle` only for a scenario with obstacles.
    fn of(c: &crate::evaluate::ViolationCounts, obstacles: bool) -> Self {
        Self {
            eavesdropping: c.eavesdropping,
            safety: c.safety,
            mean_distance: c.mean_distance,
            dynamics: c.dynamics,
            start: c.start,
            obstacle: obstacles.then_some(c.obstacle),
            total: c.total(),
        }
    }
}

/// One violation as JSON, naming UAVs and nodes by name.
fn violation_json(s: &Scenario, v: &crate::evaluate::Violation) -> serde_json::Value {
    use crate::evaluate::Violation;
    let uav = |i: usize| s.uavs.get(i).map_or("?", |u| u.name.as_str());
    let node = |j: usize| s.nodes.get(j).map_or("?", |n| n.name.as_str());
    match *v {
        Violation::Eavesdropping { step, node: j, margin_db, .. } => {
            serde_json::json!({ "constraint": "eavesdropping", "step": step, "node": node(j), "margin_db": margin_db })
        }
        Violation::Safety { step, uavs: (i, h), margin_m, .. } => {
            serde_json::json!({ "constraint": "safety", "step": step, "uavs": [uav(h), uav(i)], "margin_m": margin_m })
        }
        Violation::MeanDistance { interval, uav: i, node: j, margin_m } => serde_json::json!({
            "constraint": "mean_distance", "interval": interval, "uav": uav(i), "node": node(j), "margin_m": margin_m
        }),
        Violation::Dynamics { step, uav: i, position_error_m, turn_error_rad, outside_band } => serde_json::json!({
            "constraint": "dynamics", "step": step, "uav": uav(i), "position_error_m": position_error_m,
            "turn_error_rad": turn_error_rad, "outside_band": outside_band
        }),
        Violation::Start { uav: i, position_error_m, heading_error_rad } => serde_json::json!({
            "constraint": "start", "uav": uav(i), "position_error_m": position_error_m, "heading_error_rad": heading_error_rad
        }),
        Violation::Outage { step, node: j, probability, .. } => serde_json::json!({
            "constraint": "outage", "step": step, "node": node(j), "outage_probability": probability
        }),
        Violation::Obstacle { step, uav: i, obstacle, clearance_m, .. } => serde_json::json!({
            "constraint": "obstacle", "step": step, "uav": uav(i),
            "obstacle": s.solid_name(obstacle), "clearance_m": clearance_m
        }),
    }
}

/// metrics.json's `continuous` object (umbra::evaluate::continuous).
#[derive(Serialize)]
pub struct Continuous<'a> {
    source: &'a str,
    step_s: f64,
    samples: usize,
    eavesdropping_time_ratio: f64,
    acquisition_s: Option<f64>,
    min_snr_margin_db: f64,
    min_separation_m: Option<f64>,
    max_tracking_error_m: f64,
    min_mean_distance_margin_m: f64,
    mean_disguise: f64,
    bounds: Option<Bounds>,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_obstacle_clearance_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    obstacle_segments: Option<usize>,
    violations: Counts,
}

#[derive(Serialize)]
struct Bounds {
    max_speed_ratio: f64,
    max_turn_ratio: f64,
    max_climb_ratio: f64,
    min_z_m: f64,
    max_z_m: f64,
    violations: usize,
}

impl<'a> Continuous<'a> {
    /// The JSON form of a between-slot evaluation.
    pub fn of(c: &'a ContinuousEvaluation) -> Self {
        Self {
            source: c.source.word(),
            step_s: c.step_s,
            samples: c.samples,
            eavesdropping_time_ratio: c.eavesdropping_time_ratio,
            acquisition_s: c.acquisition_s,
            min_snr_margin_db: c.min_snr_margin_db,
            min_separation_m: c.min_separation_m,
            max_tracking_error_m: c.max_tracking_error_m,
            min_mean_distance_margin_m: c.min_mean_distance_margin_m,
            mean_disguise: c.mean_disguise,
            bounds: c.bounds.map(|b| Bounds {
                max_speed_ratio: b.max_speed_ratio,
                max_turn_ratio: b.max_turn_ratio,
                max_climb_ratio: b.max_climb_ratio,
                min_z_m: b.min_z_m,
                max_z_m: b.max_z_m,
                violations: b.violations,
            }),
            min_obstacle_clearance_m: c.min_obstacle_clearance_m,
            obstacle_segments: c.obstacle_segments,
            violations: Counts::of(&c.violations, c.obstacle_segments.is_some()),
        }
    }
}

#[derive(Serialize)]
struct Dynamics {
    max_position_error_m: f64,
    max_turn_error_rad: f64,
    violations: usize,
}

#[derive(Serialize)]
struct PerUav<'a> {
    name: &'a str,
    mean_disguise: f64,
    min_mean_distance_margin_m: f64,
}

#[derive(Serialize)]
struct PerNode<'a> {
    name: &'a str,
    eavesdropping_ratio: f64,
    min_snr_margin_db: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_outage_probability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    decoded_fraction: Option<f64>,
    /// Each UAV's mean share of F_j of (3), in the scenario's UAV order.
    uav_snr_share: &'a [f64],
}

/// metrics.json: every figure from the evaluator, plus what produced it, and the
/// between-slot figures `continuous` when given.
///
/// `record` is `None` when evaluating a trajectory Umbra did not plan; the JSON then also
/// lists the violations one by one (`violation_list`).
pub fn metrics_json(
    scenario: &Scenario,
    eval: &Evaluation,
    record: Option<&MissionRecord>,
    continuous: Option<&ContinuousEvaluation>,
) -> Result<String> {
    let m = Metrics {
        scenario: &scenario.name,
        planner: record.map_or("external", |r| r.planner.as_str()),
        seed: record.map_or(scenario.mission.seed, |r| r.seed),
        umbra_version: env!("CARGO_PKG_VERSION"),
        uavs: scenario.uavs.len(),
        nodes: scenario.nodes.len(),
        intervals: scenario.mission.intervals,
        slots: scenario.mission.slots,
        slot_s: scenario.mission.slot_s,
        steps: eval.steps,
        eavesdropping_ratio: eval.eavesdropping_ratio,
        mean_disguise: eval.mean_disguise,
        objective: eval.objective,
        min_snr_margin_db: eval.min_snr_margin_db,
        min_separation_m: eval.min_separation_m,
        min_mean_distance_margin_m: eval.min_mean_distance_margin_m,
        infeasible_intervals: eval.infeasible_intervals,
        planner_infeasible_intervals: record.map(|r| r.intervals.iter().filter(|i| i.status.is_infeasible()).count()),
        dynamics: Dynamics {
            max_position_error_m: eval.dynamics.max_position_error_m,
            max_turn_error_rad: eval.dynamics.max_turn_error_rad,
            violations: eval.dynamics.violations,
        },
        per_uav: scenario
            .uavs
            .iter()
            .zip(&eval.uavs)
            .map(|(u, e)| PerUav {
                name: &u.name,
                mean_disguise: e.mean_disguise,
                min_mean_distance_margin_m: e.min_mean_distance_margin_m,
            })
            .collect(),
        per_node: scenario
            .nodes
            .iter()
            .zip(&eval.nodes)
            .enumerate()
            .map(|(j, (n, e))| PerNode {
                name: &n.name,
                eavesdropping_ratio: e.eavesdropping_ratio,
                min_snr_margin_db: e.min_snr_margin_db,
                max_outage_probability: eval.outage.as_ref().map(|o| o.node_max_outage[j]),
                decoded_fraction: eval.outage.as_ref().map(|o| o.node_decoded_fraction[j]),
                uav_snr_share: &e.uav_snr_share,
            })
            .collect(),
        execution: record.map_or("external", |r| r.execution.name()),
        acquisition_step: eval.acquisition.acquisition_step,
        time_to_first_eavesdrop_s: eval.acquisition.first_eavesdropping_step.map(|k| k as f64 * scenario.mission.slot_s),
        eavesdropping_ratio_after_acquisition: eval.acquisition.acquisition_step.map(|_| 1.0),
        eavesdropping_ratio_after_first_eavesdrop: eval.acquisition.eavesdropping_ratio_after_first,
        arrival_lower_bound_s: record.and_then(MissionRecord::arrival_lower_bound_s),
        ingress_intervals: record.map(MissionRecord::ingress_intervals),
        lapses: record.map(|r| {
            r.lapses()
                .iter()
                .map(|l| serde_json::json!({ "interval": l.interval, "intervals": l.intervals, "recovered": l.recovered }))
                .collect()
        }),
        start_matches_scenario: eval.start_matches,
        min_obstacle_clearance_m: eval.min_obstacle_clearance_m,
        criterion: eval.outage.as_ref().map(|_| scenario.eavesdropping.criterion.name()),
        outage_max: eval.outage.as_ref().map(|o| o.outage_max),
        max_outage_probability: eval.outage.as_ref().map(|o| o.max_outage_probability),
        decoded_fraction: eval.outage.as_ref().map(|o| o.decoded_fraction),
        fading_draws: eval.outage.as_ref().map(|o| o.fading_draws),
        violations: Counts::of(&eval.violation_counts, scenario.has_obstacles()),
        continuous: continuous.map(Continuous::of),
        violation_list: record.is_none().then(|| eval.violations.iter().map(|v| violation_json(scenario, v)).collect()),
    };
    Ok(serde_json::to_string_pretty(&m)? + "\n")
}

/// The columns of outage.csv.
pub const OUTAGE_COLUMNS: [Column; 4] =
    [Column::integer("step"), Column::number("t_s"), Column::text("node"), Column::number("outage_probability")];

/// The header of outage.csv, exactly.
pub const OUTAGE_HEADER: [&str; 4] = names(&OUTAGE_COLUMNS);

/// outage.csv (outage criterion only): P(F_j < C) at every step 1..=K·L and node, step-major.
pub fn outage_csv(scenario: &Scenario, eval: &Evaluation) -> Result<Option<Vec<u8>>> {
    let Some(o) = &eval.outage else { return Ok(None) };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(OUTAGE_HEADER)?;
    let m = scenario.nodes.len();
    for (k, p) in o.per_step.iter().enumerate() {
        let step = k / m + 1;
        w.write_record([
            step.to_string(),
            num(step as f64 * scenario.mission.slot_s),
            scenario.nodes[k % m].name.clone(),
            num(*p),
        ])?;
    }
    Ok(Some(w.into_inner()?))
}

/// The words of intervals.csv's `status` ([`crate::plan::PlanStatus::word`]).
pub const STATUS_WORDS: &[&str] =
    &["feasible", "feasible-uncertified", "optimal", "best-found", "unchecked", "infeasible", "ingress"];

/// The columns of intervals.csv. `cause` is a code of [`crate::plan::Infeasibility::code`]
/// (and, from `umbra team`, the UAVs that flew a fallback); `bound`, `gap` and `nodes` are
/// empty without an exhaustive search (and where infinite), `eta_s` without a transit,
/// `certified_until_step` when not certified or certified for every step.
pub const INTERVALS_COLUMNS: [Column; 16] = [
    Column::integer("interval"),
    Column::integer("first_step"),
    Column::integer("last_step"),
    Column::words("status", STATUS_WORDS),
    Column::text("cause").or_empty(),
    Column::number("objective"),
    Column::number("min_snr_margin_db"),
    Column::number("min_separation_m").or_empty(),
    Column::number("min_mean_distance_margin_m"),
    Column::boolean("feasible"),
    Column::number("bound").or_empty(),
    Column::number("gap").or_empty(),
    Column::integer("nodes").or_empty(),
    Column::number("eta_s").or_empty(),
    Column::boolean("certified"),
    Column::integer("certified_until_step").or_empty(),
];

/// The header of intervals.csv, exactly.
pub const INTERVALS_HEADER: [&str; 16] = names(&INTERVALS_COLUMNS);

/// intervals.csv: the planner's status and cause beside the evaluator's figures.
pub fn intervals_csv(scenario: &Scenario, eval: &Evaluation, record: &MissionRecord) -> Result<Vec<u8>> {
    cells_csv(INTERVALS_HEADER, &interval_cells(scenario, eval, record))
}

/// The rows of intervals.csv, in [`INTERVALS_HEADER`] order.
pub fn interval_cells(scenario: &Scenario, eval: &Evaluation, record: &MissionRecord) -> Vec<Vec<Cell>> {
    let slots = scenario.mission.slots;
    let int = |i: usize| Cell::Int(i as u64);
    eval.intervals
        .iter()
        .zip(&record.intervals)
        .enumerate()
        .map(|(k, (iv, rec))| {
            let cause = match rec.status {
                crate::plan::PlanStatus::Infeasible(c) => Cell::Text(c.code(scenario)),
                crate::plan::PlanStatus::Ingress { .. } => Cell::Text("no-certified-plan-in-reach".to_string()),
                _ => Cell::Empty,
            };
            vec![
                int(k),
                int(k * slots + 1),
                int((k + 1) * slots),
                Cell::Text(rec.status.word().to_string()),
                cause,
                Cell::Num(iv.objective),
                Cell::Num(iv.min_snr_margin_db),
                Cell::opt(iv.min_separation_m),
                Cell::Num(iv.min_mean_distance_margin_m),
                Cell::Bool(iv.feasible),
                // −∞ (infeasibility proven) and +∞ (no plan, not proven) are written as empty cells.
                Cell::opt(rec.search.map(|s| s.bound).filter(|b| b.is_finite())),
                Cell::opt(rec.search.map(|s| s.gap).filter(|g| g.is_finite())),
                rec.search.map_or(Cell::Empty, |s| Cell::Int(s.nodes)),
                Cell::opt(rec.ingress.as_ref().map(|g| g.eta_s)),
                Cell::Bool(rec.certification.is_certified()),
                match rec.certification {
                    crate::plan::Certification::Loiter { until_step: Some(u) } => int(u),
                    _ => Cell::Empty,
                },
            ]
        })
        .collect()
}

/// Median, 95th percentile and maximum of plan times, in ms (nearest-rank percentiles).
pub fn plan_ms_stats(times: &[Duration]) -> (f64, f64, f64) {
    let ms: Vec<f64> = times.iter().map(|d| d.as_secs_f64() * 1e3).collect();
    let p = crate::experiment::PlanMs::of(&ms);
    (p.median, p.p95, p.max)
}

/// timing.json: the only output that holds wall-clock figures. `threads` is the number of
/// worker threads the planner ran on.
pub fn timing_json(record: &MissionRecord, threads: usize) -> Result<String> {
    let times: Vec<Duration> = record.intervals.iter().map(|i| i.plan_time).collect();
    let (median, p95, max) = plan_ms_stats(&times);
    let v = serde_json::json!({
        "plan_ms": { "median": median, "p95": p95, "max": max },
        "per_interval_ms": times.iter().map(|d| d.as_secs_f64() * 1e3).collect::<Vec<_>>(),
        "threads": threads,
    });
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

/// Every file `umbra run` writes for a flown mission, as (name, bytes), in the order listed in
/// the README: trajectory.csv, track.csv (`flight` only), metrics.json, intervals.csv,
/// outage.csv (outage criterion only),
/// timing.json (`threads`: the planner's worker threads) and scenario.toml. Figures, the report
/// and the [`super::OUTPUT_MARKER`] are the writer's.
pub fn run_files(
    scenario: &Scenario,
    record: &MissionRecord,
    eval: &Evaluation,
    continuous: &ContinuousEvaluation,
    threads: usize,
) -> Result<Vec<(&'static str, Vec<u8>)>> {
    let mut files = vec![("trajectory.csv", trajectory_csv(scenario, &record.trajectory)?)];
    if let Some(track) = &record.track {
        files.push(("track.csv", track_csv(scenario, track)?));
    }
    files.push(("metrics.json", metrics_json(scenario, eval, Some(record), Some(continuous))?.into_bytes()));
    files.push(("intervals.csv", intervals_csv(scenario, eval, record)?));
    if let Some(bytes) = outage_csv(scenario, eval)? {
        files.push(("outage.csv", bytes));
    }
    files.push(("timing.json", timing_json(record, threads)?.into_bytes()));
    files.push(("scenario.toml", scenario.to_toml_string().into_bytes()));
    Ok(files)
}
