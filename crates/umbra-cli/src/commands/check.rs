//! `umbra check` and `umbra evaluate`: describe a scenario; measure a recorded trajectory.

use crate::input::{bad, load_scenario};
use anyhow::Result;
use std::path::Path;
use umbra::format::run as files;
use umbra::model::channel::LinkBudget;

/// `umbra check` proved that no plan can meet (10)–(12) throughout: exit status 3.
#[derive(Debug)]
pub struct ProvenInfeasible(pub usize);

impl std::fmt::Display for ProvenInfeasible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "umbra check: the scenario is provably infeasible ({} proof(s) above); exit status 3", self.0)
    }
}

impl std::error::Error for ProvenInfeasible {}

/// `umbra check`: validate and describe; [`ProvenInfeasible`] when a proof of infeasibility
/// is found.
pub fn check(path: &Path) -> Result<()> {
    let s = load_scenario(path)?;
    let m = &s.mission;
    let budget = LinkBudget::new(&s.channel);
    outln!("{}: valid scenario `{}`", path.display(), s.name);
    outln!(
        "  mission    {} intervals × {} slots × {} s = {} s (T = {} s per interval), seed {}",
        m.intervals,
        m.slots,
        m.slot_s,
        m.total_steps() as f64 * m.slot_s,
        m.slots as f64 * m.slot_s,
        m.seed
    );
    outln!("  airspace   z in [{}, {}] m", s.airspace.z_min_m, s.airspace.z_max_m);
    if s.origin.is_some() {
        outln!(
            "  origin     {} (x east, y north, z up; geoid height {} m)",
            super::export::origin_text(&s),
            s.origin.map_or(0.0, |o| o.geoid_height_m)
        );
    }
    let c = &s.channel;
    outln!(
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
    outln!("  threshold  C = {c_db} dB: one UAV alone hears a node within {:.1} m", budget.range_m(c_db));
    for ch in &s.eavesdropping.schedule {
        outln!(
            "             C = {} dB from step {} ({:.1} m alone)",
            ch.threshold_db,
            ch.from_step,
            budget.range_m(ch.threshold_db)
        );
    }
    outln!("  disguise   η = {}; safety d_safe = {} m", s.disguise.eta, s.safety.d_safe_m);
    outln!(
        "  planner    {} (R = {}, β = {}, γ = {}; margins {} dB, {} m)",
        s.planner.kind,
        s.planner.tree.samples,
        s.planner.tree.paths,
        s.planner.tree.combinations,
        s.planner.margin_db,
        s.planner.margin_m
    );
    if s.planner.rrt.deviation_m > 0.0 {
        let mut deviating = umbra::model::Model::new(&s);
        deviating.set_deviation(&s);
        outln!(
            "  deviation  ρ = {} m; replan_from = {}, so certificates cover {} m",
            deviating.deviation_m,
            s.execution.replan_from.name(),
            deviating.cert_deviation_m
        );
    }
    let x = &s.execution;
    match x.kind {
        umbra::scenario::ExecutionKind::Flight => outln!(
            "  execution  flight, model (1) every {} s: wind {} m/s towards {}°, gusts σ {} m/s (T {} s), noise σ {} m",
            m.slot_s / x.samples_per_slot(m.slot_s) as f64,
            x.wind_mps,
            x.wind_dir_deg,
            x.gust_mps,
            x.gust_tau_s,
            x.noise_m
        ),
        umbra::scenario::ExecutionKind::Mavlink => outln!(
            "  execution  mavlink: external vehicles, position targets and state reads every {} s",
            m.slot_s / x.samples_per_slot(m.slot_s) as f64
        ),
        _ => outln!("  execution  {} ((13) exactly)", x.kind),
    }
    outln!("  UAVs ({})", s.uavs.len());
    for u in &s.uavs {
        let [x, y, z] = u.start.position_m;
        outln!(
            "    {:<8} start ({x}, {y}, {z}) m, heading {} rad; V {} m/s, U {} rad/s, W {} m/s, D {} m",
            u.name,
            u.start.heading_rad,
            u.speed_mps,
            u.turn_rate_rps,
            u.climb_rate_mps,
            u.mean_distance_min_m
        );
    }
    outln!("  nodes ({})", s.nodes.len());
    let duration = m.total_steps() as f64 * m.slot_s;
    for n in &s.nodes {
        let [x, y, z] = n.position_m;
        outln!(
            "    {:<8} ({x}, {y}, {z}) m{}",
            n.name,
            n.track.as_ref().map_or(String::new(), |t| track_text(t, duration))
        );
    }
    if s.nodes.iter().any(|n| n.track.is_some()) {
        outln!(
            "  node tracks {}",
            match s.planner.node_tracks {
                umbra::scenario::NodeTracks::Unknown =>
                    "unknown beyond the present: planners predict each node at constant velocity; rrt certifies nothing",
                _ => "known in advance: rrt certifies its circles against the nodes' positions over the next interval",
            }
        );
    }
    if !s.obstacles.is_empty() {
        outln!("  obstacles ({})", s.obstacles.len());
        for o in &s.obstacles {
            let shape = match &o.shape {
                umbra::scenario::Shape::Prism { footprint_m } => {
                    let b = o.footprint_box();
                    format!("prism of {} vertices in x [{}, {}], y [{}, {}]", footprint_m.len(), b[0], b[2], b[1], b[3])
                }
                umbra::scenario::Shape::Cylinder { centre_m, radius_m } => {
                    format!("cylinder at ({}, {}), radius {radius_m}", centre_m[0], centre_m[1])
                }
            };
            outln!(
                "    {:<8} {shape} m, z in [{}, {}] m{}",
                o.name,
                o.z_min_m,
                o.z_max_m,
                o.track.as_ref().map_or(", stationary".to_string(), |t| track_text(t, duration))
            );
        }
    }
    if let Some(a) = &s.operating_area {
        let b = a.footprint_box();
        outln!(
            "  operating area `{}`: keep-in prism of {} vertices in x [{:.1}, {:.1}], y [{:.1}, {:.1}] m, z in [{}, {}] m",
            a.name,
            a.footprint_m.len(),
            b[0],
            b[2],
            b[1],
            b[3],
            a.z_min_m,
            a.z_max_m
        );
    }
    if let Some(eps) = s.eavesdropping.criterion.outage_max() {
        let r = umbra::model::outage::single_link_factor(s.channel.rician_k, eps);
        outln!(
            "  criterion  outage: P(F_j < C) ≤ {eps} at every slot and node under Rician fading (K = {}); rrt plans with its Chernoff bound; mean SNRs summing to {:.2} dB above C meet it in any team",
            s.channel.rician_k,
            umbra::model::channel::linear_to_db(r)
        );
    }
    let proofs = print_diagnosis(&s);
    if proofs > 0 {
        return Err(anyhow::Error::new(ProvenInfeasible(proofs)));
    }
    Ok(())
}

/// A track in a few words: its waypoints and speeds, or its velocity.
fn track_text(t: &umbra::scenario::Track, duration_s: f64) -> String {
    match t {
        umbra::scenario::Track::Velocity { velocity_mps: v, .. } => {
            format!(
                "; moving at ({}, {}, {}) m/s ({:.1} m/s)",
                v[0],
                v[1],
                v[2],
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
            )
        }
        umbra::scenario::Track::Waypoints(w) => {
            let speeds: Vec<f64> = w
                .windows(2)
                .map(|p| umbra::model::distance(&p[0].position_m, &p[1].position_m) / (p[1].t_s - p[0].t_s))
                .collect();
            let (lo, hi) = speeds.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            format!(
                "; track of {} waypoints, t {}–{} s{} (mission {duration_s} s)",
                w.len(),
                w[0].t_s,
                w[w.len() - 1].t_s,
                if speeds.is_empty() { String::new() } else { format!(", {lo:.1}–{hi:.1} m/s") }
            )
        }
    }
}

/// Prints the feasibility diagnosis; returns the number of proofs of infeasibility.
fn print_diagnosis(s: &umbra::Scenario) -> usize {
    let bar = std::sync::OnceLock::new();
    let d = umbra::analysis::diagnose_observed(s, &|done, total| {
        let bar = bar.get_or_init(|| {
            crate::progress::Progress::counting(format!("check {}: formation search", s.name), total as usize, "trials")
        });
        bar.tick(done as usize);
    });
    if let Some(bar) = bar.get() {
        bar.finish();
    }
    outln!("feasibility (at the largest threshold, C = {} dB)", d.max_threshold_db);
    if d.proofs.is_empty() {
        outln!("  no proof of infeasibility found");
    }
    for o in &d.proofs {
        outln!("  INFEASIBLE: {}", o.describe(s));
    }
    let describe = |p: &umbra::plan::formation::Formation| {
        format!(
            "worst-case margins {:.2} dB (10), {:.1} m (12){}",
            p.snr_margin_db,
            p.distance_margin_m,
            p.separation_margin_m.map_or(String::new(), |m| format!(", {m:.1} m (11)"))
        )
    };
    let horizon = if s.nodes.iter().any(|n| n.track.is_some()) || s.obstacles.iter().any(|o| o.track.is_some()) {
        "over the next interval"
    } else {
        "for ever"
    };
    match d.start_certified() {
        Some(p) => outln!("  the start is certified: the team can loiter from it {horizon} ({})", describe(p)),
        None => match &d.start {
            Some(p) => outln!(
                "  the start is not certified: loitering from it would break (10), (11) or (12) ({}{})",
                describe(p),
                if p.obstacles_clear { "" } else { "; an obstacle in the way" }
            ),
            None => outln!("  the start is not certified: some UAV has no loiter circle"),
        },
    }
    match &d.formation {
        Some(f) => {
            if f.is_certified() {
                outln!("  target formation, certified ({}):", describe(f));
            } else {
                outln!("  no certified formation found by search (not a proof); the best found ({}):", describe(f));
            }
            let bounds = d.arrival_lower_bound_s.clone().unwrap_or_default();
            for ((u, c), lb) in s.uavs.iter().zip(&f.circles).zip(bounds.iter().chain(std::iter::repeat(&f64::NAN))) {
                outln!(
                    "    {:<8} circle centre ({:.0}, {:.0}) m, radius {:.1} m, altitude {:.0} m; {}",
                    u.name,
                    c.centre[0],
                    c.centre[1],
                    c.radius_m,
                    c.z_m,
                    if lb.is_infinite() {
                        "unreachable".to_string()
                    } else {
                        format!("reachable in {lb:.1} s at the earliest")
                    }
                );
            }
            let team = bounds.iter().copied().fold(0.0, f64::max);
            for (u, lb) in s.uavs.iter().zip(&bounds) {
                if lb.is_infinite() {
                    outln!(
                        "  warning: no route around the obstacles leads {} to its circle at any altitude of its band: a transit there cannot be flown (not a proof: another formation may be reachable)",
                        u.name
                    );
                }
            }
            if f.is_certified() && team.is_finite() {
                outln!(
                    "  arrival lower bound {team:.1} s (the shortest route around the obstacles that span the altitude band to each circle, less its radius, at V_i); planner rrt flies there when it starts out of reach, and keeps E = 1 from then on"
                );
            } else {
                outln!("  consider a lower C or smaller D_i");
            }
        }
        None => {
            outln!("  no formation: a UAV turns a whole number of revolutions per slot, so it has no loiter circle")
        }
    }
    d.proofs.len()
}

/// Options of `umbra evaluate`.
pub struct EvaluateArgs {
    /// Print metrics.json instead of the summary.
    pub json: bool,
    /// Exit 4 when a constraint is broken.
    pub strict: bool,
    /// How far each recorded position may be from the one flown, m.
    pub tolerance_m: f64,
}

/// `umbra evaluate`: the figures of an existing trajectory and every broken constraint, as a
/// summary or (`--json`) as metrics.json with the listed violations, on stdout; with
/// `--strict`, [`crate::strict::ConstraintsViolated`] when any constraint is broken.
pub fn evaluate(scenario_path: &Path, trajectory_path: &Path, args: &EvaluateArgs) -> Result<()> {
    let tolerance_m = args.tolerance_m;
    if !(tolerance_m.is_finite() && (0.0..=umbra::scenario::limits::MAX_EXTENT_M).contains(&tolerance_m)) {
        return Err(bad(format!(
            "--tolerance-m: must be a number of metres from 0 to {:e}, got {tolerance_m}",
            umbra::scenario::limits::MAX_EXTENT_M
        )));
    }
    let scenario = load_scenario(scenario_path)?;
    let bytes =
        std::fs::read(trajectory_path).map_err(|e| bad(format!("{}: cannot read: {e}", trajectory_path.display())))?;
    let trajectory = files::read_trajectory_csv(&bytes, &scenario)
        .map_err(|e| bad(format!("{}: {e}", trajectory_path.display())))?;
    let eval = umbra::evaluate::evaluate_with_tolerance(&scenario, &trajectory, tolerance_m)
        .map_err(|e| bad(format!("{}: {e}", trajectory_path.display())))?;
    let per_slot = umbra::evaluate::continuous::segment_samples_per_slot(&scenario);
    let between = umbra::evaluate::continuous::evaluate_segments(&scenario, &trajectory, per_slot)
        .map_err(|e| bad(format!("{}: {e}", trajectory_path.display())))?;
    let json = args.json;
    if json {
        out!("{}", files::metrics_json(&scenario, &eval, None, Some(&between))?);
        return crate::strict::check(args.strict, "umbra evaluate", &scenario, &eval, Some(&between));
    }
    outln!(
        "{} · {} against {} · {} UAVs, {} nodes, {} intervals of {} slots",
        scenario.name,
        trajectory_path.display(),
        scenario_path.display(),
        scenario.uavs.len(),
        scenario.nodes.len(),
        scenario.mission.intervals,
        scenario.mission.slots
    );
    super::run::print_figures(&scenario, &eval, None);
    super::run::print_violations(&scenario, &eval, false);
    outln!(
        "  between slots ((13)'s segments, every {} s): eavesdropping time ratio {:.4}, min separation {}",
        between.step_s,
        between.eavesdropping_time_ratio,
        between.min_separation_m.map_or("-".into(), |d| format!("{d:.1} m"))
    );
    crate::strict::check(args.strict, "umbra evaluate", &scenario, &eval, Some(&between))
}
