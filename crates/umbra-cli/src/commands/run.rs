//! `umbra run` and `umbra demo`: plan and fly one mission, write its outputs.

use super::{ScenarioArgs, out_dir, planner_kind, with_threads};
use crate::files;
use crate::output::Staged;
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use umbra::continuous::{ContinuousEvaluation, TrackSource};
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
}

/// `umbra run` (with a scenario file) and `umbra demo` (with the built-in Case 6).
pub fn run(path: Option<&Path>, args: &RunArgs) -> Result<()> {
    let mut scenario = args.scenario.load(path)?;
    if let Some(name) = &args.planner {
        scenario.planner.kind = planner_kind(name, "--planner")?;
    }
    let out = out_dir(&args.out, if path.is_none() { "demo" } else { &scenario.name });
    let (flown, threads) = with_threads(args.threads, "--threads", || (fly(&scenario), rayon::current_num_threads()))?;
    let (record, eval) = flown?;
    let between = umbra::continuous::evaluate_record(&scenario, &record)?;

    let staged = Staged::new(&out)?;
    staged.write("trajectory.csv", files::trajectory_csv(&scenario, &record.trajectory)?)?;
    if let Some(track) = &record.track {
        staged.write("track.csv", files::track_csv(&scenario, track)?)?;
    }
    staged.write("metrics.json", files::metrics_json(&scenario, &eval, Some(&record), Some(&between))?)?;
    staged.write("intervals.csv", files::intervals_csv(&scenario, &eval, &record)?)?;
    staged.write("timing.json", files::timing_json(&record, threads)?)?;
    staged.write("scenario.toml", scenario.to_toml_string())?;
    let report = args.report || path.is_none();
    if report {
        crate::report::write_run(&staged, &scenario, &eval, &record)?;
    }
    let out = staged.commit()?;

    print_summary(&scenario, &eval, &record);
    print_between_slots(&scenario, &between);
    let track = if record.track.is_some() { "track.csv, " } else { "" };
    outln!(
        "  wrote {}/{{trajectory.csv, {track}metrics.json, intervals.csv, timing.json, scenario.toml}}",
        out.display()
    );
    if report {
        outln!(
            "  wrote {}/report.html and figures/{{tracks, altitude, snr, disguise_cdf, separation}}.{{svg, png}}",
            out.display()
        );
    }
    Ok(())
}

fn fly(scenario: &Scenario) -> Result<(mission::MissionRecord, umbra::Evaluation)> {
    let mut planner = plan::build(scenario).map_err(|e| crate::input::bad(e.to_string()))?;
    let record = mission::fly(scenario, planner.as_mut())?;
    let eval = umbra::evaluate(scenario, &record.trajectory)?;
    Ok((record, eval))
}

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
    outln!("  E  eavesdropping ratio        {:.3}", e.eavesdropping_ratio);
    outln!("  D  mean disguise (7)          {:.4}", e.mean_disguise);
    outln!("     objective (9)              {:.4}", e.objective);
    outln!("     min SNR margin (10)        {:.3} dB", e.min_snr_margin_db);
    match e.min_separation_m {
        Some(d) => outln!("     min separation (11)        {d:.1} m (d_safe {} m)", s.safety.d_safe_m),
        None => outln!("     min separation (11)        - (one UAV)"),
    }
    outln!("     min mean-distance margin   {:.1} m (12)", e.min_mean_distance_margin_m);
    outln!(
        "     infeasible intervals       {} of {} (planner reported {})",
        e.infeasible_intervals,
        s.mission.intervals,
        planner_infeasible
    );
    outln!("     plan time per interval     median {median:.2} ms, p95 {p95:.2} ms");
    if e.dynamics.violations > 0 {
        match r.execution {
            ExecutionKind::Flight => {
                outln!("     {} steps are not moves of (13) (expected: flight flies (1))", e.dynamics.violations)
            }
            _ => outln!("     WARNING: {} steps are not moves of (13)", e.dynamics.violations),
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
