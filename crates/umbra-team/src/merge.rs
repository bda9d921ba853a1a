//! Merging the agents' logs into a run's outputs: trajectory.csv, metrics.json (with a `team`
//! section), intervals.csv, team.csv.
//!
//! The trajectory is what each UAV flew: the path it logged for every interval (the team's
//! plan or its fallback). An agent that died (its log stops) is assumed to finish the interval
//! it had fixed and then loiter its last certified circle, as an autopilot does when its
//! onboard computer is lost; those steps, and its missing team.csv rows, are marked `dead`.

use crate::counts::MessageCounts;
use crate::error::TeamError;
use serde::Deserialize;
use serde_json::json;
use std::path::Path;
use umbra::execution::{FineSample, FineTrack};
use umbra::format::schema::{Column, Content, FileFormat, Table, join, names};
use umbra::format::{Cell, cells_csv};
use umbra::mission::{IntervalRecord, MissionRecord, Trajectory};
use umbra::model::dynamics::{Choice, UavState};
use umbra::plan::{Certification, Infeasibility, PlanClaim, PlanStatus};
use umbra::scenario::Scenario;
use umbra::team::fallback_path;

/// One interval of an agent's log.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct IntervalLog {
    /// k.
    pub interval: usize,
    /// Whether every teammate's boundary state arrived in time.
    pub complete: bool,
    /// The teammates whose state was missing.
    pub missing: Vec<String>,
    /// The snapshot's hash (hex), when complete.
    pub snapshot_hash: Option<String>,
    /// Whether it flew the team's plan.
    pub adopted: bool,
    /// `adopted`, `incomplete-snapshot` or `late-plan`.
    pub reason: String,
    /// Time from the complete snapshot to the deadline, ms.
    pub deadline_ms: Option<f64>,
    /// The turn of its fallback after the interval.
    pub turn: String,
    /// Whether that circle is certified.
    pub certified: bool,
    /// What it counted over the interval (the record's count fields).
    #[serde(flatten)]
    pub counts: MessageCounts,
    /// The states flown at slots 1..=L: x, y, z, θ.
    pub path: Vec<[f64; 4]>,
    /// The joint plan's hash (hex), when adopted.
    pub plan_hash: Option<String>,
    /// Its status word.
    pub status: Option<String>,
    /// Its cause (infeasible plans).
    pub cause: Option<String>,
    /// A transit's time to arrival.
    pub eta_s: Option<f64>,
    /// A transit's arrival lower bound.
    pub lower_bound_s: Option<f64>,
    /// Planning time, ms.
    pub plan_ms: Option<f64>,
    /// The adopted plan's certification ([`certification_json`]): `null` when it is not certified.
    pub certification: Option<CertificationLog>,
}

/// A certified plan's certification as logged: `{"until_step": null}` for ever.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub struct CertificationLog {
    /// The last mission step the certificate covers; `None`: every step.
    pub until_step: Option<usize>,
}

/// The JSON an agent logs for a plan's certification: `null`, or `{"until_step": …}`.
pub fn certification_json(c: &Certification) -> serde_json::Value {
    match c {
        Certification::Loiter { until_step } => serde_json::json!({ "until_step": until_step }),
        _ => serde_json::Value::Null,
    }
}

/// An agent's log, read.
#[derive(Clone, Debug, Default)]
pub struct AgentLog {
    /// Its intervals, in order.
    pub intervals: Vec<IntervalLog>,
    /// The states it reported, by step.
    pub steps: Vec<(usize, UavState)>,
    /// Whether it reached the mission's end.
    pub ended: bool,
    /// The fine samples its own vehicle reported, by fine instant (empty without a vehicle).
    pub fine: Vec<(usize, FineSample)>,
    /// What it counted after its last interval's record (its `end` record's count fields):
    /// the mission's last states, sent and received.
    pub tail: MessageCounts,
}

impl AgentLog {
    /// Reads the log `text` of the file `path`; a last line cut short (a killed agent) is
    /// ignored.
    pub fn parse(text: &str, path: &Path) -> Result<Self, TeamError> {
        let mut log = AgentLog::default();
        let lines: Vec<&str> = text.lines().collect();
        let bad = |n: usize, e: serde_json::Error| TeamError::Log {
            path: path.to_path_buf(),
            line: n + 1,
            message: e.to_string(),
        };
        for (n, line) in lines.iter().enumerate() {
            let v: serde_json::Value = match serde_json::from_str(line) {
                Ok(v) => v,
                Err(_) if n + 1 == lines.len() => break,
                Err(e) => return Err(bad(n, e)),
            };
            match v.get("kind").and_then(|k| k.as_str()) {
                Some("interval") => log.intervals.push(serde_json::from_value(v).map_err(|e| bad(n, e))?),
                Some("step") => {
                    let f = |k: &str| v.get(k).and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN);
                    let step = v.get("step").and_then(serde_json::Value::as_u64).unwrap_or(0) as usize;
                    log.steps
                        .push((step, UavState { position_m: [f("x"), f("y"), f("z")], heading_rad: f("heading") }));
                }
                Some("fine") => {
                    let f = |k: &str| v.get(k).and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN);
                    let j = v.get("instant").and_then(serde_json::Value::as_u64).unwrap_or(0) as usize;
                    log.fine.push((
                        j,
                        FineSample {
                            position_m: [f("x"), f("y"), f("z")],
                            heading_rad: f("heading"),
                            speed_mps: f("speed"),
                            reference_m: [f("rx"), f("ry"), f("rz")],
                        },
                    ));
                }
                Some("end") => {
                    log.ended = true;
                    log.tail = serde_json::from_value(v).map_err(|e| bad(n, e))?;
                }
                _ => {}
            }
        }
        Ok(log)
    }
}

/// A run merged from its agents.
#[derive(Clone, Debug)]
pub struct Merged {
    /// The mission as flown, for the evaluator.
    pub record: MissionRecord,
    /// Per interval, per UAV: its log's entry (`None`: it was dead).
    pub rows: Vec<Vec<Option<IntervalLog>>>,
    /// Per UAV: the first step it did not fly itself (it died), if any.
    pub dead_from_step: Vec<Option<usize>>,
    /// Every agent's counts over the whole run: its intervals' and its tail's.
    pub counts: MessageCounts,
}

fn status_of(word: &str, cause: &str, eta_s: Option<f64>, s: &Scenario) -> PlanStatus {
    match word {
        "feasible" => PlanStatus::Feasible,
        "feasible-uncertified" => PlanStatus::FeasibleUncertified,
        "optimal" => PlanStatus::Optimal,
        "best-found" => PlanStatus::BestFound,
        "unchecked" => PlanStatus::Unchecked,
        "ingress" => PlanStatus::Ingress { eta_s: eta_s.unwrap_or(0.0) },
        _ => PlanStatus::Infeasible(Infeasibility::from_code(cause, s).unwrap_or(Infeasibility::EavesdroppingOrSafety)),
    }
}

fn state(p: &[f64; 4]) -> UavState {
    UavState { position_m: [p[0], p[1], p[2]], heading_rad: p[3] }
}

/// Merges the logs of UAVs 0..N (`initial_turns`: the fallback of interval 0, for an agent
/// that died before flying anything).
pub fn merge(s: &Scenario, logs: &[AgentLog], initial_turns: &[Choice]) -> Result<Merged, TeamError> {
    let (n, k_total, l) = (s.uavs.len(), s.mission.intervals, s.mission.slots);
    let mut trajectory = Trajectory::starting_at(&s.start_states());
    let mut rows = vec![vec![None; n]; k_total];
    let mut dead_from_step = vec![None; n];
    for (i, log) in logs.iter().enumerate() {
        let mut turn = initial_turns.get(i).copied().unwrap_or(Choice::Minus);
        for (k, row) in rows.iter_mut().enumerate() {
            let start = *trajectory.states[i].last().unwrap_or(&s.uavs[i].start);
            match log.intervals.get(k).filter(|r| r.interval == k && r.path.len() == l) {
                Some(r) => {
                    if r.path.iter().flatten().any(|x| !x.is_finite()) {
                        return Err(TeamError::NonFinite { uav: s.uavs[i].name.clone(), interval: k });
                    }
                    trajectory.states[i].extend(r.path.iter().map(state));
                    turn = if r.turn == "plus" { Choice::Plus } else { Choice::Minus };
                    row[i] = Some(r.clone());
                    if !log.ended && k + 1 == log.intervals.len() {
                        let flown = log.steps.iter().map(|(st, _)| *st).max().unwrap_or(0);
                        if flown < (k + 1) * l {
                            dead_from_step[i] = Some(flown + 1);
                        }
                    }
                }
                None => {
                    dead_from_step[i].get_or_insert(k * l + 1);
                    trajectory.states[i].extend(fallback_path(s, i, &start, turn)?.0);
                }
            }
        }
    }
    // An interval that no agent planned is flown loitering: the last certificate then still holds
    // as far as it reaches, if every circle is certified.
    let mut last_until: Option<Option<usize>> = None;
    let intervals = (0..k_total)
        .map(|k| {
            let flown: Vec<&IntervalLog> = rows[k].iter().flatten().filter(|r| r.adopted).collect();
            let all_certified = rows[k].iter().all(|r| r.as_ref().is_some_and(|r| r.certified));
            let status = match flown.first() {
                Some(r) => status_of(r.status.as_deref().unwrap_or(""), r.cause.as_deref().unwrap_or(""), r.eta_s, s),
                None if all_certified => PlanStatus::Feasible,
                None => PlanStatus::FeasibleUncertified,
            };
            let certification = match flown.first() {
                // A plan that only some UAVs flew certifies the team's ends only when every UAV
                // ends on a certified circle: robust acceptance then proved the mix together.
                Some(r) if flown.len() == n || all_certified => {
                    last_until = r.certification.map(|c| c.until_step);
                    r.certification.map_or(Certification::None, |c| Certification::Loiter { until_step: c.until_step })
                }
                Some(_) => {
                    last_until = None;
                    Certification::None
                }
                None => match last_until {
                    Some(until_step) if all_certified && until_step.is_none_or(|u| u >= (k + 1) * l) => {
                        Certification::Loiter { until_step }
                    }
                    _ => Certification::None,
                },
            };
            let ingress = flown.first().and_then(|r| {
                r.lower_bound_s.map(|lb| umbra::plan::IngressReport {
                    targets: Vec::new(),
                    lower_bound_s: lb,
                    eta_s: r.eta_s.unwrap_or(0.0),
                })
            });
            let ms = flown.iter().filter_map(|r| r.plan_ms).fold(0.0, f64::max);
            IntervalRecord {
                status,
                claim: PlanClaim::default(),
                search: None,
                ingress,
                certification,
                plan_time: std::time::Duration::from_secs_f64(ms / 1e3),
            }
        })
        .collect();
    let track = vehicle_track(s, logs, &mut trajectory)?;
    let record = MissionRecord {
        planner: s.planner.kind.name().to_string(),
        seed: s.mission.seed,
        trajectory,
        intervals,
        execution: s.execution.kind,
        track,
    };
    let counts = rows.iter().flatten().flatten().map(|r| r.counts).chain(logs.iter().map(|l| l.tail)).sum();
    Ok(Merged { record, rows, dead_from_step, counts })
}

/// With their own vehicles, what the vehicles reported: each UAV's slot states replace the
/// planned ones in `trajectory`, and the fine samples make the track. `None` without vehicles,
/// or when some UAV's samples do not cover the mission (an agent or its vehicle stopped):
/// the continuous figures are then taken along the slot states' segments.
fn vehicle_track(s: &Scenario, logs: &[AgentLog], trajectory: &mut Trajectory) -> Result<Option<FineTrack>, TeamError> {
    if logs.iter().all(|l| l.fine.is_empty()) {
        return Ok(None);
    }
    let per_slot = s.execution.samples_per_slot(s.mission.slot_s);
    let instants = s.mission.total_steps() * per_slot + 1;
    let mut samples = Vec::with_capacity(logs.len());
    for (i, log) in logs.iter().enumerate() {
        for &(step, st) in &log.steps {
            if let Some(slot) = trajectory.states[i].get_mut(step) {
                if !st.position_m.iter().all(|x| x.is_finite()) || !st.heading_rad.is_finite() {
                    return Err(TeamError::NonFinite { uav: s.uavs[i].name.clone(), interval: step / s.mission.slots });
                }
                *slot = st;
            }
        }
        let mut row: Vec<Option<FineSample>> = vec![None; instants];
        for &(j, f) in &log.fine {
            if let Some(x) = row.get_mut(j) {
                *x = Some(f);
            }
        }
        samples.push(row);
    }
    // The vehicle's first report is the start; a sample that never arrived takes the last one
    // before it (as a slot state does), but a UAV whose samples stop early has no track.
    let mut track = Vec::with_capacity(samples.len());
    for row in samples {
        let Some(last) = row.iter().rposition(Option::is_some) else { return Ok(None) };
        if last + per_slot < instants - 1 {
            return Ok(None);
        }
        let mut filled = Vec::with_capacity(instants);
        let mut prev = None;
        for x in row {
            prev = x.or(prev);
            match prev {
                Some(p) => filled.push(p),
                None => return Ok(None),
            }
        }
        track.push(filled);
    }
    Ok(Some(FineTrack { step_s: s.mission.slot_s / per_slot as f64, per_slot, samples: track }))
}

/// The columns of team.csv: one row per interval and agent. A dead agent's row holds only
/// `interval`, `uav`, `adopted` (`false`) and `reason` (`dead`); `missing` lists the
/// teammates whose state did not arrive (empty: none), the hashes are empty where there was no
/// complete snapshot or no plan, `status` where none was adopted, `plan_ms` and `deadline_ms`
/// where nothing was planned.
pub const TEAM_COLUMNS: [Column; 17] = [
    Column::integer("interval"),
    Column::text("uav"),
    Column::boolean("snapshot_complete").or_empty(),
    Column::text("missing").or_empty(),
    Column::text("snapshot_hash").or_empty(),
    Column::text("plan_hash").or_empty(),
    Column::boolean("adopted"),
    Column::words("reason", &["adopted", "incomplete-snapshot", "late-plan", "dead"]),
    Column::words("status", umbra::format::run::STATUS_WORDS).or_empty(),
    Column::integer("sent").or_empty(),
    Column::integer("received").or_empty(),
    Column::integer("late").or_empty(),
    Column::integer("lost").or_empty(),
    Column::integer("ignored").or_empty(),
    Column::integer("dropped").or_empty(),
    Column::number("plan_ms").or_empty(),
    Column::number("deadline_ms").or_empty(),
];

/// The header of team.csv, exactly.
pub const TEAM_HEADER: [&str; 17] = names(&TEAM_COLUMNS);

/// The columns of resources.csv: each agent's open file descriptors, threads and resident
/// memory (kB), sampled at `t_s` wall-clock seconds into the mission.
pub const RESOURCES_COLUMNS: [Column; 5] = [
    Column::number("t_s"),
    Column::text("uav"),
    Column::integer("fds"),
    Column::integer("threads"),
    Column::integer("rss_kb"),
];

/// The keys of a team's metrics.json that may be `null`: the evaluator's, the `team` section's
/// plan times (no agent planned) and an exit `code` (an agent killed by a signal).
pub const METRICS_NULLABLE: [&str; 15] =
    join(umbra::format::schema::METRICS_NULLABLE, ["median", "p95", "max", "code"]);

/// The keys of an agent's log ([`IntervalLog`]) that may be `null`: no complete snapshot, no
/// plan adopted (its hash, status, certification), no transit (`eta_s`, `lower_bound_s`), or a
/// certificate for every step (`until_step`).
pub const LOG_NULLABLE: [&str; 9] = [
    "snapshot_hash",
    "snapshot",
    "deadline_ms",
    "plan_hash",
    "status",
    "certification",
    "until_step",
    "eta_s",
    "lower_bound_s",
];

/// The files `umbra team` (and `umbra agent`) write beyond a run's (declared in
/// [`umbra::format::schema::FILES`]), and its metrics.json with the `team` section.
pub const FILES: &[FileFormat] = &[
    FileFormat::new("metrics.json", &["team"], Content::Json { nullable: &METRICS_NULLABLE }).beside("team.csv"),
    FileFormat::new("team.csv", &["team"], Content::Csv(Table::of(&TEAM_COLUMNS))),
    FileFormat::new("resources.csv", &["team"], Content::Csv(Table::of(&RESOURCES_COLUMNS))),
    FileFormat::new("team.toml", &["team"], Content::Other("toml")),
    FileFormat::new("agents/*.jsonl", &["team"], Content::JsonLines { nullable: &LOG_NULLABLE }),
    FileFormat::new("agent-*.jsonl", &["agent"], Content::JsonLines { nullable: &LOG_NULLABLE }),
];

/// team.csv: one row per interval and agent.
pub fn team_csv(s: &Scenario, m: &Merged) -> Result<Vec<u8>, TeamError> {
    let mut out = Vec::new();
    for (k, row) in m.rows.iter().enumerate() {
        for (i, r) in row.iter().enumerate() {
            let name = Cell::Text(s.uavs[i].name.clone());
            out.push(match r {
                Some(r) => vec![
                    Cell::Int(k as u64),
                    name,
                    Cell::Bool(r.complete),
                    Cell::Text(r.missing.join(" ")),
                    r.snapshot_hash.clone().map_or(Cell::Empty, Cell::Text),
                    r.plan_hash.clone().map_or(Cell::Empty, Cell::Text),
                    Cell::Bool(r.adopted),
                    Cell::Text(r.reason.clone()),
                    r.status.clone().map_or(Cell::Empty, Cell::Text),
                    Cell::Int(r.counts.sent),
                    Cell::Int(r.counts.received),
                    Cell::Int(r.counts.late),
                    Cell::Int(r.counts.lost),
                    Cell::Int(r.counts.ignored()),
                    Cell::Int(r.counts.dropped),
                    Cell::opt(r.plan_ms),
                    Cell::opt(r.deadline_ms),
                ],
                None => {
                    let mut v = vec![Cell::Int(k as u64), name];
                    v.extend((0..4).map(|_| Cell::Empty));
                    v.push(Cell::Bool(false));
                    v.push(Cell::Text("dead".into()));
                    v.extend((0..9).map(|_| Cell::Empty));
                    v
                }
            });
        }
    }
    Ok(cells_csv(TEAM_HEADER, &out)?)
}

/// intervals.csv as `umbra run` writes it, with every fallback named in `cause`
/// (`fallback:NAME …`, `dead:NAME` for a UAV that was no longer running).
pub fn intervals_csv(s: &Scenario, eval: &umbra::Evaluation, m: &Merged) -> Result<Vec<u8>, TeamError> {
    let mut cells = umbra::format::run::interval_cells(s, eval, &m.record);
    for (k, row) in cells.iter_mut().enumerate() {
        let mut notes: Vec<String> = Vec::new();
        for (i, r) in m.rows[k].iter().enumerate() {
            match r {
                Some(r) if !r.adopted => notes.push(format!("fallback:{}", s.uavs[i].name)),
                None => notes.push(format!("dead:{}", s.uavs[i].name)),
                _ => {}
            }
        }
        if !notes.is_empty() {
            let old = match &row[4] {
                Cell::Text(t) => format!("{t} "),
                _ => String::new(),
            };
            row[4] = Cell::Text(format!("{old}{}", notes.join(" ")));
        }
    }
    Ok(cells_csv(umbra::format::run::INTERVALS_HEADER, &cells)?)
}

/// metrics.json's `team` section.
pub fn team_summary(s: &Scenario, m: &Merged, extra: serde_json::Value) -> serde_json::Value {
    let (n, k_total) = (s.uavs.len(), s.mission.intervals);
    let all: Vec<&IntervalLog> = m.rows.iter().flatten().flatten().collect();
    let agreed = m
        .rows
        .iter()
        .filter(|row| {
            row.iter().all(|r| r.as_ref().is_some_and(|r| r.adopted))
                && row.iter().flatten().all(|r| r.plan_hash == row[0].as_ref().and_then(|r| r.plan_hash.clone()))
        })
        .count();
    // Determinism: agents that planned from the same snapshot computed the same plan.
    let (mut pairs, mut mismatches) = (0u64, 0u64);
    for row in &m.rows {
        let done: Vec<&IntervalLog> = row.iter().flatten().filter(|r| r.plan_hash.is_some()).collect();
        for a in 0..done.len() {
            for b in 0..a {
                if done[a].snapshot_hash.is_some() && done[a].snapshot_hash == done[b].snapshot_hash {
                    pairs += 1;
                    mismatches += u64::from(done[a].plan_hash != done[b].plan_hash);
                }
            }
        }
    }
    let fallbacks = all.iter().filter(|r| !r.adopted).count();
    let fallback_intervals =
        m.rows.iter().filter(|row| row.iter().any(|r| r.as_ref().is_none_or(|r| !r.adopted))).count();
    let misses = all.iter().filter(|r| r.reason == "late-plan").count();
    let incomplete = all.iter().filter(|r| r.reason == "incomplete-snapshot").count();
    let slots = (k_total * s.mission.slots).max(1) as f64;
    let c = &m.counts;
    let mut plan_ms: Vec<f64> = all.iter().filter_map(|r| r.plan_ms).collect();
    plan_ms.sort_by(f64::total_cmp);
    let pct = |p: f64| plan_ms.get(((plan_ms.len() as f64 * p).ceil() as usize).saturating_sub(1)).copied();
    let dead: Vec<serde_json::Value> = m
        .dead_from_step
        .iter()
        .enumerate()
        .filter_map(|(i, d)| d.map(|step| json!({"uav": s.uavs[i].name, "from_step": step, "assumed": "loiters its last certified circle"})))
        .collect();
    let mut v = json!({
        "agents": n,
        "agreement_ratio": agreed as f64 / k_total.max(1) as f64,
        "agreed_intervals": agreed,
        "fallback_intervals": fallback_intervals,
        "fallbacks": fallbacks,
        "incomplete_snapshots": incomplete,
        "deadline_misses": misses,
        "same_snapshot_pairs": pairs,
        "same_snapshot_plan_mismatches": mismatches,
        "bytes_per_uav_per_slot": c.bytes_team as f64 / (n as f64 * slots),
        "bytes_per_uav_per_slot_with_ground_station": (c.bytes_team + c.bytes_gcs) as f64 / (n as f64 * slots),
        "messages": {
            "sent": c.sent, "received": c.received, "late": c.late,
            "lost": c.lost, "dropped_by_faults": c.dropped, "duplicate": c.duplicate,
            "conflicting": c.conflicting, "stale": c.stale, "garbage": c.garbage,
            "unsigned": c.unsigned, "bad_signature": c.bad_signature, "replay": c.replay,
            "foreign": c.foreign,
        },
        "plan_ms": {"median": pct(0.5), "p95": pct(0.95), "max": plan_ms.last()},
        "dead": dead,
    });
    if let (Some(o), Some(e)) = (v.as_object_mut(), extra.as_object()) {
        for (k, x) in e {
            o.insert(k.clone(), x.clone());
        }
    }
    v
}

/// Every output file of a team run, as (name, bytes): trajectory.csv, metrics.json (the
/// evaluator's, with `team`), intervals.csv, outage.csv (outage criterion only), team.csv and
/// scenario.toml.
pub fn files(s: &Scenario, m: &Merged, extra: serde_json::Value) -> Result<Vec<(&'static str, Vec<u8>)>, TeamError> {
    let eval = umbra::evaluate(s, &m.record.trajectory)?;
    let between = umbra::evaluate::continuous::evaluate_record(s, &m.record)?;
    let metrics = umbra::format::run::metrics_json(s, &eval, Some(&m.record), Some(&between))?;
    // The evaluator's object as `umbra run` writes it, key order kept, with `team` last.
    let team = serde_json::to_string_pretty(&team_summary(s, m, extra))?;
    let body = metrics.trim_end().strip_suffix('}').unwrap_or(&metrics).trim_end();
    let metrics = format!("{body},\n  \"team\": {}\n}}\n", team.replace('\n', "\n  "));
    let mut files = vec![
        ("trajectory.csv", umbra::format::run::trajectory_csv(s, &m.record.trajectory)?),
        ("metrics.json", metrics.into_bytes()),
        ("intervals.csv", intervals_csv(s, &eval, m)?),
    ];
    if let Some(bytes) = umbra::format::run::outage_csv(s, &eval)? {
        files.push(("outage.csv", bytes));
    }
    if let Some(track) = &m.record.track {
        files.push(("track.csv", umbra::format::run::track_csv(s, track)?));
    }
    files.push(("team.csv", team_csv(s, m)?));
    files.push(("scenario.toml", s.to_toml_string().into_bytes()));
    Ok(files)
}
