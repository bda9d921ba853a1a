//! One function per subcommand.

use crate::files;
use crate::input::{bad, load_scenario};
use crate::output::Staged;
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use umbra::model::channel::LinkBudget;
use umbra::scenario::PlannerKind;
use umbra::{Scenario, mission, plan};

/// Options shared by `run` and `demo`.
#[derive(Args, Clone, Debug)]
pub struct RunArgs {
    /// Planner to fly (overrides `[planner] kind`): rrt-paper, random, complete.
    #[arg(long)]
    pub planner: Option<String>,
    /// Seed (overrides `[mission] seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory [default: out/<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads for the planner (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Applies `--planner` and `--seed` to a scenario.
fn apply_overrides(scenario: &mut Scenario, args: &RunArgs) -> Result<()> {
    if let Some(name) = &args.planner {
        scenario.planner.kind = PlannerKind::from_name(name).ok_or_else(|| {
            bad(format!("--planner: unknown planner `{name}`; expected one of: {}", PlannerKind::names()))
        })?;
    }
    if let Some(seed) = args.seed {
        scenario.mission.seed = seed;
    }
    Ok(())
}

/// Sets the size of rayon's global pool, once.
pub fn set_threads(threads: Option<usize>) -> Result<()> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(bad("--threads: must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().ok();
    }
    Ok(())
}

/// `umbra run` (with a scenario file) and `umbra demo` (with the built-in Case 6).
pub fn run(path: Option<&Path>, args: &RunArgs) -> Result<()> {
    let mut scenario = match path {
        Some(p) => load_scenario(p)?,
        None => Scenario::from_toml_str(umbra::scenarios::CASE6).map_err(|e| anyhow::anyhow!("built-in demo: {e}"))?,
    };
    apply_overrides(&mut scenario, args)?;
    set_threads(args.threads)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("out").join(if path.is_none() { "demo".to_string() } else { scenario.name.clone() })
    });

    let mut planner = plan::build(scenario.planner.kind, &scenario);
    let record = mission::fly(&scenario, planner.as_mut(), scenario.mission.seed, &mut |_, _| {});
    let eval = umbra::evaluate(&scenario, &record.trajectory)?;

    let staged = Staged::new(&out)?;
    staged.write("trajectory.csv", files::trajectory_csv(&scenario, &record.trajectory)?)?;
    staged.write("metrics.json", files::metrics_json(&scenario, &eval, Some(&record))?)?;
    staged.write("intervals.csv", files::intervals_csv(&scenario, &eval, &record)?)?;
    staged.write("timing.json", files::timing_json(&record)?)?;
    staged.write("scenario.toml", scenario.to_toml_string())?;
    let out = staged.commit()?;

    print_summary(&scenario, &eval, &record);
    println!("  wrote {}/{{trajectory.csv, metrics.json, intervals.csv, timing.json, scenario.toml}}", out.display());
    Ok(())
}

fn print_summary(s: &Scenario, e: &umbra::Evaluation, r: &mission::MissionRecord) {
    let times: Vec<_> = r.intervals.iter().map(|i| i.plan_time).collect();
    let (median, p95, _) = files::plan_ms_stats(&times);
    let planner_infeasible = r.intervals.iter().filter(|i| i.status.is_infeasible()).count();
    println!(
        "{} · {} · seed {} · {} UAVs, {} nodes, {} intervals of {} slots",
        s.name,
        r.planner,
        r.seed,
        s.uavs.len(),
        s.nodes.len(),
        s.mission.intervals,
        s.mission.slots
    );
    println!("  E  eavesdropping ratio        {:.3}", e.eavesdropping_ratio);
    println!("  D  mean disguise (7)          {:.4}", e.mean_disguise);
    println!("     objective (9)              {:.4}", e.objective);
    println!("     min SNR margin (10)        {:.3} dB", e.min_snr_margin_db);
    match e.min_separation_m {
        Some(d) => println!("     min separation (11)        {d:.1} m (d_safe {} m)", s.safety.d_safe_m),
        None => println!("     min separation (11)        - (one UAV)"),
    }
    println!("     min mean-distance margin   {:.1} m (12)", e.min_mean_distance_margin_m);
    println!(
        "     infeasible intervals       {} of {} (planner reported {})",
        e.infeasible_intervals, s.mission.intervals, planner_infeasible
    );
    println!("     plan time per interval     median {median:.2} ms, p95 {p95:.2} ms");
    if e.dynamics.violations > 0 {
        println!("     WARNING: {} steps are not moves of (13)", e.dynamics.violations);
    }
}

/// `umbra check`: validate and describe.
pub fn check(path: &Path) -> Result<()> {
    let s = load_scenario(path)?;
    let m = &s.mission;
    let budget = LinkBudget::new(&s.channel);
    println!("{}: valid scenario `{}`", path.display(), s.name);
    println!(
        "  mission    {} intervals × {} slots × {} s = {} s (T = {} s per interval), seed {}",
        m.intervals,
        m.slots,
        m.slot_s,
        m.total_steps() as f64 * m.slot_s,
        m.slots as f64 * m.slot_s,
        m.seed
    );
    println!("  airspace   z in [{}, {}] m", s.airspace.z_min_m, s.airspace.z_max_m);
    let c = &s.channel;
    println!(
        "  channel    P {} dBm, σ0² {} dBm, G0 {} dB, a {}, K {}, Ω {}: mean SNR {:.1} dB at 1 m",
        c.tx_power_dbm,
        c.noise_dbm,
        c.reference_gain_db,
        c.path_loss_exponent,
        c.rician_k,
        c.omega,
        umbra::model::channel::linear_to_db(budget.gain_at_1m)
    );
    let c_db = s.eavesdropping.threshold_db;
    println!("  threshold  C = {c_db} dB: one UAV alone hears a node within {:.1} m", budget.range_m(c_db));
    for ch in &s.eavesdropping.schedule {
        println!(
            "             C = {} dB from step {} ({:.1} m alone)",
            ch.threshold_db,
            ch.from_step,
            budget.range_m(ch.threshold_db)
        );
    }
    println!("  disguise   η = {}; safety d_safe = {} m", s.disguise.eta, s.safety.d_safe_m);
    println!(
        "  planner    {} (R = {}, β = {}, γ = {})",
        s.planner.kind, s.planner.samples, s.planner.paths, s.planner.combinations
    );
    println!("  UAVs ({})", s.uavs.len());
    for u in &s.uavs {
        let [x, y, z] = u.start.position_m;
        println!(
            "    {:<8} start ({x}, {y}, {z}) m, heading {} rad; V {} m/s, U {} rad/s, W {} m/s, D {} m",
            u.name, u.start.heading_rad, u.speed_mps, u.turn_rate_rps, u.climb_rate_mps, u.mean_distance_min_m
        );
    }
    println!("  nodes ({})", s.nodes.len());
    for n in &s.nodes {
        let [x, y, z] = n.position_m;
        println!("    {:<8} ({x}, {y}, {z}) m", n.name);
    }
    Ok(())
}

/// `umbra evaluate`: metrics.json of an existing trajectory, on stdout.
pub fn evaluate(scenario_path: &Path, trajectory_path: &Path) -> Result<()> {
    let scenario = load_scenario(scenario_path)?;
    let trajectory = files::read_trajectory_csv(trajectory_path, &scenario)?;
    let eval =
        umbra::evaluate(&scenario, &trajectory).map_err(|e| bad(format!("{}: {e}", trajectory_path.display())))?;
    print!("{}", files::metrics_json(&scenario, &eval, None)?);
    Ok(())
}
