//! `umbra run` and `umbra demo`: plan and fly one mission, write its outputs.

use super::{ScenarioArgs, out_dir, planner_kind, with_threads};
use crate::output::Staged;
use crate::progress::Progress;
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use umbra::evaluate::continuous::{ContinuousEvaluation, TrackSource};
use umbra::format::run as files;
use umbra::scenario::ExecutionKind;
use umbra::{Scenario, mission, plan};

/// Options of `run` and `demo`.
#[derive(Args, Clone, Debug)]
pub struct RunArgs {
    #[arg(long, help = super::planner_help())]
    pub planner: Option<String>,
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output directory [default: out/<scenario name>, or out/demo].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads for the planner (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also write figures (figures/*.svg and *.png) and a self-contained report.html
    /// (always on for `demo`).
    #[arg(long)]
    pub report: bool,
    /// Also write the mission for field tools into DIR/export/: `all`, or a comma-separated
    /// list of qgc, wpl, kml, geojson (the scenario needs an [origin]; docs/field.md).
    #[arg(long, value_name = "FORMATS")]
    pub export: Option<String>,
    /// With `--execution mavlink`: the vehicles' MAVLink address, `udpin:ADDR:PORT` or
    /// `udpout:ADDR:PORT`; one for the team (UAV i is system id i + 1) or a comma-separated
    /// list, one per UAV (docs/field.md).
    #[arg(long, value_name = "URL[,URL…]")]
    pub mavlink: Option<String>,
    /// With `--execution mavlink`: `lockstep` (a simulator that flies each target's step on
    /// request, faster than real time) or `realtime` (an autopilot) [default: lockstep].
    #[arg(long, value_name = "lockstep|realtime")]
    pub mavlink_pace: Option<String>,
    /// With `--execution mavlink`: seconds to wait for a vehicle's heartbeat or state [default 10].
    #[arg(long, value_name = "S")]
    pub mavlink_timeout_s: Option<f64>,
    /// Exit with status 4 when the flown mission breaks any constraint, at slots or between
    /// them (after writing the outputs as usual).
    #[arg(long)]
    pub strict: bool,
}

impl RunArgs {
    /// The MAVLink settings, checked against the execution kind.
    fn mavlink_config(&self, scenario: &Scenario) -> Result<Option<umbra_team::MavlinkConfig>> {
        use crate::input::bad;
        if scenario.execution.kind != ExecutionKind::Mavlink {
            if self.mavlink.is_some() || self.mavlink_pace.is_some() || self.mavlink_timeout_s.is_some() {
                return Err(bad("--mavlink, --mavlink-pace and --mavlink-timeout-s need --execution mavlink"));
            }
            return Ok(None);
        }
        let urls = self.mavlink.as_deref().ok_or_else(|| {
            bad("--execution mavlink: give the vehicles' address with --mavlink, e.g. --mavlink udpin:127.0.0.1:14540")
        })?;
        let mut c = umbra_team::MavlinkConfig {
            urls: urls.split(',').map(|u| u.trim().to_string()).filter(|u| !u.is_empty()).collect(),
            ..Default::default()
        };
        if let Some(p) = &self.mavlink_pace {
            c.pace = umbra_team::Pace::from_name(p.trim())
                .ok_or_else(|| bad(format!("--mavlink-pace: `{p}`: expected lockstep or realtime")))?;
        }
        if let Some(t) = self.mavlink_timeout_s {
            if !(t.is_finite() && t > 0.0 && t < 86_400.0) {
                return Err(bad(format!("--mavlink-timeout-s: must be a positive number of seconds, got {t}")));
            }
            c.timeout = std::time::Duration::from_secs_f64(t);
        }
        Ok(Some(c))
    }
}

/// `umbra run` (with a scenario file) and `umbra demo` (with the built-in Case 6).
pub fn run(path: Option<&Path>, args: &RunArgs) -> Result<()> {
    let mut scenario = args.scenario.load(path)?;
    if let Some(name) = &args.planner {
        scenario.planner.kind = planner_kind(name, "--planner")?;
    }
    let out = out_dir(&args.out, if path.is_none() { "demo" } else { &scenario.name });
    let exports = match &args.export {
        Some(list) => {
            let formats = super::export::formats(list, "--export")?;
            let what = path.map_or("built-in demo".into(), |p| p.display().to_string());
            super::export::require_origin(&scenario, &what)?;
            formats
        }
        None => Vec::new(),
    };
    let mavlink = args.mavlink_config(&scenario)?;
    if mavlink.is_some() && scenario.origin.is_none() {
        let what = path.map_or("built-in demo".into(), |p| p.display().to_string());
        return Err(crate::input::bad(format!(
            "{what}: key `origin`: --execution mavlink flies vehicles in latitude, longitude and altitude: the scenario needs an [origin] table"
        )));
    }
    let staged = Staged::new(&out)?; // refuses an unusable --out before any work
    let (flown, threads) =
        with_threads(args.threads, "--threads", || (fly(&scenario, mavlink.as_ref()), rayon::current_num_threads()))?;
    let (record, eval) = flown?;
    let between = umbra::evaluate::continuous::evaluate_record(&scenario, &record)?;

    for (name, bytes) in files::run_files(&scenario, &record, &eval, &between, threads)? {
        staged.write(name, bytes)?;
    }
    let report = args.report || path.is_none();
    let written = if report { crate::report::write_run(&staged, &scenario, &eval, &record)? } else { Vec::new() };
    let exported = if exports.is_empty() {
        Vec::new()
    } else {
        super::export::write(&staged, "export/", &scenario, &record.trajectory, &eval, &exports)?
    };
    let out = staged.commit()?;

    print_summary(&scenario, &eval, &record);
    print_between_slots(&scenario, &between);
    let track = if record.track.is_some() { "track.csv, " } else { "" };
    outln!(
        "  wrote {}/{{trajectory.csv, {track}metrics.json, intervals.csv, timing.json, scenario.toml}}",
        out.display()
    );
    if report {
        let figures: Vec<&str> =
            written.iter().filter_map(|n| n.strip_prefix("figures/").and_then(|n| n.strip_suffix(".svg"))).collect();
        outln!("  wrote {}/report.html and figures/{{{}}}.{{svg, png}}", out.display(), figures.join(", "));
    }
    if !exported.is_empty() {
        outln!("  wrote {}/{{{}}}", out.display(), exported.join(", "));
    }
    crate::strict::check(
        args.strict,
        if path.is_none() { "umbra demo" } else { "umbra run" },
        &scenario,
        &eval,
        Some(&between),
    )
}

fn fly(
    scenario: &Scenario,
    mavlink: Option<&umbra_team::MavlinkConfig>,
) -> Result<(mission::MissionRecord, umbra::Evaluation)> {
    let mut planner = plan::build(scenario).map_err(|e| crate::input::bad(e.to_string()))?;
    let progress = std::sync::Arc::new(Progress::counting(
        format!("run {}", scenario.name),
        scenario.mission.intervals,
        "intervals",
    ));
    let within = std::sync::Arc::clone(&progress);
    planner.observe(umbra::plan::PlanProgress::to(move |nodes, budget| within.within(nodes, budget, "nodes")));
    let mut observer = &*progress;
    let record = match mavlink {
        None => {
            let mut execution = umbra::execution::build(scenario).map_err(mission::MissionError::from)?;
            mission::fly_with(scenario, planner.as_mut(), execution.as_mut(), &mut observer)?
        }
        Some(config) => {
            let mut vehicles = umbra_team::MavlinkVehicles::connect(scenario, config).map_err(|e| match e {
                umbra_team::VehicleError::Config(m) => crate::input::bad(m),
                other => anyhow::Error::new(other),
            })?;
            mission::fly_with(scenario, planner.as_mut(), &mut vehicles, &mut observer)?
        }
    };
    progress.finish();
    let eval = umbra::evaluate(scenario, &record.trajectory)?;
    Ok((record, eval))
}

/// The terminal summary of a run: what flew, the evaluator's figures, and the plan times.
fn print_summary(s: &Scenario, e: &umbra::Evaluation, r: &mission::MissionRecord) {
    let times: Vec<_> = r.intervals.iter().map(|i| i.plan_time).collect();
    let (median, p95, _) = files::plan_ms_stats(&times);
    let planner_infeasible = r.intervals.iter().filter(|i| i.status.is_infeasible()).count();
    outln!(
        "{} · {} · seed {} · {} UAVs, {} nodes, {} intervals of {} slots",
        s.name,
        r.planner,
        r.seed,
        s.uavs.len(),
        s.nodes.len(),
        s.mission.intervals,
        s.mission.slots
    );
    print_figures(s, e, Some(planner_infeasible));
    print_certification(r);
    outln!("     plan time per interval     median {median:.2} ms, p95 {p95:.2} ms");
    print_violations(s, e, r.execution.flies_continuously());
}

/// How many intervals ended certified, and the lapses after the first, for planners that
/// certify; nothing for those that never do.
fn print_certification(r: &mission::MissionRecord) {
    let certified = r.intervals.iter().filter(|i| i.certification.is_certified()).count();
    if certified == 0 {
        return;
    }
    let lapses = r.lapses();
    let lapses = if lapses.is_empty() {
        "no lapse after the first".to_string()
    } else {
        let list: Vec<String> = lapses.iter().map(|l| format!("{}+{}", l.interval, l.intervals)).collect();
        format!("lapses after the first at intervals {}", list.join(", "))
    };
    outln!("     certified intervals        {certified} of {} ({lapses})", r.intervals.len());
}

/// The evaluator's figures, as `run` and `evaluate` print them.
pub fn print_figures(s: &Scenario, e: &umbra::Evaluation, planner_infeasible: Option<usize>) {
    outln!("  E  eavesdropping ratio        {:.3}", e.eavesdropping_ratio);
    outln!("  D  mean disguise (7)          {:.4}", e.mean_disguise);
    outln!("     objective (9)              {:.4}", e.objective);
    outln!("     min SNR margin (10)        {:.3} dB", e.min_snr_margin_db);
    match e.min_separation_m {
        Some(d) => outln!("     min separation (11)        {d:.1} m (d_safe {} m)", s.safety.d_safe_m),
        None => outln!("     min separation (11)        - (one UAV)"),
    }
    outln!("     min mean-distance margin   {:.1} m (12)", e.min_mean_distance_margin_m);
    if let Some(c) = e.min_obstacle_clearance_m {
        outln!("     min obstacle clearance     {c:.1} m (at slots)");
    }
    if let Some(o) = &e.outage {
        outln!(
            "     outage criterion           ε = {}: max P(F < C) = {:.4}; decoded under fading {:.4} of slots (every node at once; {} draws each)",
            o.outage_max,
            o.max_outage_probability,
            o.decoded_fraction,
            o.fading_draws
        );
        for (n, (p, d)) in s.nodes.iter().zip(o.node_max_outage.iter().zip(&o.node_decoded_fraction)) {
            outln!("       {:<8} max P(F < C) {p:.4}, decoded {d:.4}", n.name);
        }
    }
    let by_planner = planner_infeasible.map_or(String::new(), |p| format!(" (planner reported {p})"));
    outln!("     infeasible intervals       {} of {}{by_planner}", e.infeasible_intervals, s.mission.intervals);
}

/// How many violations the terminal lists one by one, per constraint.
const SHOWN_VIOLATIONS: usize = 10;

/// Every broken constraint, counted, and the first few of each kind named by step, pair or
/// node, and margin. Under `flight`, steps that are not moves of (13) are expected.
pub fn print_violations(s: &Scenario, e: &umbra::Evaluation, flight: bool) {
    let flown_by = match s.execution.kind {
        ExecutionKind::Mavlink => "the vehicles fly",
        _ => "flight flies model (1)",
    };
    use umbra::evaluate::Violation;
    let c = &e.violation_counts;
    if c.total() == 0 {
        outln!("     violations                 none: (10)–(12) hold at every step, every step is a move of (13)");
        return;
    }
    let uav = |i: usize| s.uavs.get(i).map_or("?", |u| u.name.as_str());
    let node = |j: usize| s.nodes.get(j).map_or("?", |n| n.name.as_str());
    type Describe<'a> = &'a dyn Fn(&Violation) -> Option<String>;
    let obstacle = |k: usize| s.solid_name(k);
    let ten = match s.eavesdropping.criterion.outage_max() {
        Some(_) => "(10) eavesdropping: steps with P(F_j < C) > ε",
        None => "(10) eavesdropping: steps with F_j < C",
    };
    let kinds: [(&str, usize, Describe); 6] = [
        (ten, c.eavesdropping, &|v| match *v {
            Violation::Eavesdropping { step, node: j, margin_db, .. } => {
                Some(format!("step {step}, {}: F − C = {margin_db:.3} dB", node(j)))
            }
            Violation::Outage { step, node: j, probability, .. } => {
                Some(format!("step {step}, {}: P(F < C) = {probability:.4}", node(j)))
            }
            _ => None,
        }),
        ("obstacles: steps with a UAV inside one (or outside the operating area)", c.obstacle, &|v| match *v {
            Violation::Obstacle { step, uav: i, obstacle: k, clearance_m, .. } => {
                let side = if k == s.obstacles.len() { "outside" } else { "in" };
                Some(format!("step {step}, {} {side} {}: {:.2} m deep", uav(i), obstacle(k), -clearance_m))
            }
            _ => None,
        }),
        ("(11) safety: steps with a pair closer than d_safe", c.safety, &|v| match *v {
            Violation::Safety { step, uavs: (i, h), margin_m, .. } => {
                Some(format!("step {step}, {}–{}: δ − d_safe = {margin_m:.2} m", uav(h), uav(i)))
            }
            _ => None,
        }),
        ("(12) mean distance: (interval, UAV, node) below D_i", c.mean_distance, &|v| match *v {
            Violation::MeanDistance { interval, uav: i, node: j, margin_m } => Some(format!(
                "interval {interval} (steps {}–{}), {} from {}: mean − D = {margin_m:.2} m",
                interval * s.mission.slots + 1,
                (interval + 1) * s.mission.slots,
                uav(i),
                node(j)
            )),
            _ => None,
        }),
        ("steps that are not moves of (13)", c.dynamics, &|v| match *v {
            Violation::Dynamics { step, uav: i, position_error_m, turn_error_rad, outside_band } => Some(format!(
                "step {step}, {}: position off by {position_error_m:.3} m, turn off by {turn_error_rad:.4} rad{}",
                uav(i),
                if outside_band { ", outside the altitude band" } else { "" }
            )),
            _ => None,
        }),
        ("step 0 differs from the scenario's start", c.start, &|v| match *v {
            Violation::Start { uav: i, position_error_m, heading_error_rad } => {
                Some(format!("{}: {position_error_m:.3} m and {heading_error_rad:.4} rad from its start", uav(i)))
            }
            _ => None,
        }),
    ];
    for (what, count, describe) in kinds {
        if count == 0 {
            continue;
        }
        let expected = flight && what.contains("(13)");
        outln!(
            "     {count} {what}{}",
            if expected { format!(" (expected: {flown_by}, not (13))") } else { String::new() }
        );
        if expected {
            continue;
        }
        let listed: Vec<String> = e.violations.iter().filter_map(describe).collect();
        for line in listed.iter().take(SHOWN_VIOLATIONS) {
            outln!("       {line}");
        }
        if count > SHOWN_VIOLATIONS.min(listed.len()) {
            outln!(
                "       … (every one in `umbra evaluate … --json`, up to {})",
                umbra::evaluate::MAX_LISTED_VIOLATIONS
            );
        }
    }
}

fn print_between_slots(s: &Scenario, c: &ContinuousEvaluation) {
    let what = match c.source {
        TrackSource::Flight => "flown track",
        _ => "(13)'s segments",
    };
    outln!("  between slots ({what}, every {} s)", c.step_s);
    outln!("     eavesdropping time ratio   {:.4}", c.eavesdropping_time_ratio);
    outln!("     min SNR margin (4)         {:.3} dB", c.min_snr_margin_db);
    match c.min_separation_m {
        Some(d) => outln!("     min separation (5)         {d:.1} m (d_safe {} m)", s.safety.d_safe_m),
        None => outln!("     min separation (5)         - (one UAV)"),
    }
    if let (Some(d), Some(k)) = (c.min_obstacle_clearance_m, c.obstacle_segments) {
        outln!("     min obstacle clearance     {d:.1} m; {k} segments enter an obstacle (exact check)");
    }
    if c.source == TrackSource::Flight {
        outln!("     max tracking error         {:.2} m", c.max_tracking_error_m);
    }
    if let Some(b) = &c.bounds {
        outln!(
            "     bounds of (1)              v/V ≤ {:.3}, |u|/U ≤ {:.3}, |w|/W ≤ {:.3}, z in [{:.1}, {:.1}] m: {} violations",
            b.max_speed_ratio,
            b.max_turn_ratio,
            b.max_climb_ratio,
            b.min_z_m,
            b.max_z_m,
            b.violations
        );
    }
}
