//! Figures and self-contained HTML reports (`--report`; docs/report.md).
//!
//! - [`write_run`]: the figures of one run, SVG and PNG ((a)–(e) at slot instants, then the
//!   between-slot panels), and report.html with the metrics, the between-slot figures and
//!   (under flight) the bounds of model (1), the scenario's parameters and an interactive 3-D
//!   view.
//! - [`stats`]: figures of `compare`, `sweep` and `reproduce`.
//!
//! Every number comes from the evaluator or from [`umbra::evaluate::series::Series`], which
//! recomputes the evaluator's per-step figures. Figures are written under `DIR/figures/`
//! through [`Staged`], so a failed run leaves nothing behind.

pub mod html;
mod stats_page;
pub use umbra_plot::figures::{run as run_figs, stats, world as world_figs};

pub use stats_page::{example_track, write_stats_page};

use crate::output::Staged;
use anyhow::Result;
use html::{Page, esc};
use run_figs::{FineData, RunData};
use umbra::evaluate::continuous::{BoundsCheck, ContinuousEvaluation, TrackSource};
use umbra::evaluate::series::Series;
use umbra::format::run as files;
use umbra::model::channel::{LinkBudget, linear_to_db};
use umbra::scenario::ExecutionKind;
use umbra::{Evaluation, Scenario, mission::MissionRecord};
use umbra_plot::{Legended, Rendered, hex, node_color, render, uav_color};

/// Writes `figures/NAME.svg` and `figures/NAME.png` for each figure.
pub fn write_figures(staged: &Staged, figures: &[Rendered]) -> Result<()> {
    for f in figures {
        staged.write(&format!("figures/{}.svg", f.name), &f.svg)?;
        staged.write(&format!("figures/{}.png", f.name), &f.png)?;
    }
    Ok(())
}

/// The command line that made this report, for its "regenerate" note.
pub fn command_line() -> String {
    let args: Vec<String> = std::env::args().skip(1).map(|a| shell_quote(&a)).collect();
    format!("umbra {}", args.join(" "))
}

fn shell_quote(a: &str) -> String {
    if !a.is_empty() && a.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=:,[]@+".contains(c)) {
        a.to_string()
    } else {
        format!("'{}'", a.replace('\'', "'\\''"))
    }
}

/// The five run figures at slot instants, (a)–(e).
pub fn run_figures(d: &RunData<'_>) -> Result<Vec<Rendered>> {
    let s = d.scenario;
    let c_note = if s.eavesdropping.schedule.is_empty() {
        format!("C = {} dB throughout.", s.eavesdropping.threshold_db)
    } else {
        let changes: Vec<String> = s
            .eavesdropping
            .schedule
            .iter()
            .map(|c| format!("{} dB from step {}", c.threshold_db, c.from_step))
            .collect();
        format!("C = {} dB, then {}.", s.eavesdropping.threshold_db, changes.join(", "))
    };
    let n = s.uavs.len();
    let pens = if n > run_figs::LARGE_TEAM {
        " Past ten UAVs the colours continue with ones picked to be as distinct as possible, and each further group of ten UAVs has its own dash pattern."
    } else {
        ""
    };
    let names = if n > run_figs::LARGE_TEAM { " Each start is labelled with its UAV's name." } else { "" };
    let pooled = if n > run_figs::LARGE_TEAM { " The thick black line pools every UAV." } else { "" };
    let mut figures = vec![
        render(
            "tracks",
            format!(
                "(a) Horizontal tracks, one colour per UAV (the same in every figure); squares mark the starts, dots the ends, triangles the nodes.{names}{pens} {}{}",
                d.region_note(),
                if s.origin.is_some() {
                    " The top and right axes give longitude and latitude (WGS84) along the lines through the middle of the view; x points east, y north."
                } else {
                    ""
                }
            ),
            &Legended(run_figs::Tracks(d)),
        )?,
        render(
            "altitude",
            format!(
                "(b) Altitude of each UAV against time, within the airspace band [{}, {}] m.",
                s.airspace.z_min_m, s.airspace.z_max_m
            ),
            &Legended(run_figs::Altitude(d)),
        )?,
        render(
            "snr",
            format!(
                "(c) Eavesdropping SNR F_j of (3) at each node against time, at slot instants; the thick line is the minimum over nodes, which (10) requires to stay above the threshold. {c_note}"
            ),
            &Legended(run_figs::Snr(d)),
        )?,
        render(
            "disguise_cdf",
            format!(
                "(d) Empirical CDF of the disguise metric g_ij of (7) per UAV, over every node and step; curves further right mean faster-changing angles and distances, i.e. better disguise.{pooled}"
            ),
            &Legended(run_figs::DisguiseCdf(d)),
        )?,
        render(
            "separation",
            format!(
                "(e) Smallest distance between any two UAVs against time, at slot instants; (11) requires it to stay above d_safe = {} m.",
                s.safety.d_safe_m
            ),
            &Legended(run_figs::Separation(d)),
        )?,
    ];
    if let Some(eps) = s.eavesdropping.criterion.outage_max() {
        figures.insert(
            3,
            render(
                "outage",
                format!(
                    "(c′) Outage probability P(F_j < C) of the MRC-combined SNR under independent Rician fading (K = {}) at each node against time, exact (characteristic-function inversion), on a log scale; the outage criterion requires it to stay at most ε = {eps}. {c_note}",
                    s.channel.rician_k
                ),
                &Legended(world_figs::Outage(d)),
            )?,
        );
    }
    Ok(figures)
}

/// The between-slot figures: under `flight` (f) the tracking error, then the SNR and the
/// separation at every fine instant; for an ideal run the last two, along (13)'s segments.
pub fn between_figures(f: &FineData<'_>, c: &ContinuousEvaluation) -> Result<Vec<Rendered>> {
    let s = f.scenario;
    let mut letters = ["(f)", "(g)", "(h)"].into_iter();
    let mut out = Vec::new();
    if let Some(errors) = &f.tracking_error_m {
        let worst = errors.iter().flatten().copied().fold(0.0, f64::max);
        let summary =
            if errors.len() > run_figs::LARGE_TEAM { " The thick black line is the maximum over UAVs." } else { "" };
        out.push(render(
            "tracking_error",
            format!(
                "(f) Tracking error: the distance ‖p_i(t) − r_i(t)‖ between where each UAV flew and where its plan put it at the same instant, at every fine instant (h = {} s) of the flown track, each line through the highest value of every pixel-wide run of instants; the largest is {worst:.2} m.{summary} The planners plan at slot instants with (13); flight flies model (1) under the controller and the disturbances, and the next interval starts from where the UAVs actually are.",
                f.step_s
            ),
            &Legended(run_figs::TrackingError(f, letters.next().unwrap_or(""))),
        )?);
    }
    let l = letters.next().unwrap_or("");
    out.push(render(
        "snr_between",
        format!(
            "{l} Eavesdropping SNR F_j at every fine instant between slots, along {}: what the paper's (4) asks for all t, where (10) checks only slot instants. Share of instants with F_j ≥ C at every node: {:.4}; smallest margin {:.3} dB. Each line is drawn through the lowest value of every pixel-wide run of instants, so no dip is lost.",
            f.source_note(),
            c.eavesdropping_time_ratio,
            c.min_snr_margin_db
        ),
        &Legended(run_figs::SnrBetween(f, l)),
    )?);
    let l = letters.next().unwrap_or("");
    out.push(render(
        "separation_between",
        format!(
            "{l} Smallest distance between any two UAVs at every fine instant, along {}: (5) over time, with d_safe = {} m. Smallest: {}.",
            f.source_note(),
            s.safety.d_safe_m,
            c.min_separation_m.map_or("– (one UAV)".to_string(), |d| format!("{d:.1} m"))
        ),
        &Legended(run_figs::SeparationBetween(f, l)),
    )?);
    Ok(out)
}

/// The 3-D view's data: positions, colours, per-step link and node status.
fn view_data(scenario: &Scenario, series: &Series, transit: Option<&run_figs::Transit>) -> serde_json::Value {
    let budget = LinkBudget::new(&scenario.channel);
    let steps = series.steps();
    let (n, m) = (scenario.uavs.len(), scenario.nodes.len());
    let link_ok: Vec<String> = (0..=steps)
        .map(|k| {
            let c = series.threshold_db[k];
            (0..n * m)
                .map(|ij| {
                    let snr =
                        linear_to_db(budget.snr(&series.positions_m[ij / m][k], &series.node_positions_m[ij % m][k]));
                    if snr - c >= 0.0 { '1' } else { '0' }
                })
                .collect()
        })
        .collect();
    let eps = scenario.eavesdropping.criterion.outage_max();
    let node_ok: Vec<String> =
        (0..=steps).map(|k| (0..m).map(|j| if series.node_ok(j, k, eps) { '1' } else { '0' }).collect()).collect();
    // The view frames the nodes (wherever they move) and the ring around them in which the UAVs
    // eavesdrop, D_i beyond them, not the farthest track: one UAV flying away must not shrink
    // the rest into a corner; and the operating area, where every track stays. Altitudes are
    // every position's.
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in series.positions_m.iter().flatten().chain(series.node_positions_m.iter().flatten()) {
        lo[2] = lo[2].min(p[2]);
        hi[2] = hi[2].max(p[2]);
    }
    let reach = scenario.uavs.iter().map(|u| u.mean_distance_min_m).fold(100.0, f64::max);
    for p in series.node_positions_m.iter().flatten() {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a] - reach);
            hi[a] = hi[a].max(p[a] + reach);
        }
    }
    if let Some(b) = scenario.operating_area.as_ref().map(|a| a.footprint_box()) {
        for a in 0..2 {
            lo[a] = lo[a].min(b[a]);
            hi[a] = hi[a].max(b[a + 2]);
        }
    }
    let round = |p: &[f64; 3]| p.map(|v| (v * 100.0).round() / 100.0);
    serde_json::json!({
        "background": "#f4f6f8",
        "steps": steps,
        "slot_s": scenario.mission.slot_s,
        "altitude": series.mean_altitude_m(),
        "bounds": { "min": lo, "max": hi },
        "threshold_db": series.threshold_db,
        "uavs": scenario.uavs.iter().enumerate().map(|(i, u)| serde_json::json!({
            "name": u.name,
            "color": hex(uav_color(i)),
            "pos": series.positions_m[i].iter().map(round).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "nodes": scenario.nodes.iter().enumerate().map(|(j, q)| {
            let mut v = serde_json::json!({ "name": q.name, "color": hex(node_color(j)), "pos": q.position_m });
            if q.track.is_some() {
                v["track"] = series.node_positions_m[j].iter().map(round).collect::<Vec<_>>().into();
            }
            v
        }).collect::<Vec<_>>(),
        "obstacles": obstacles_view(scenario),
        "area": scenario.operating_area.as_ref().map(|a| serde_json::json!({
            "name": a.name, "footprint": a.footprint_m, "z": [a.z_min_m, a.z_max_m],
        })),
        "criterion": eps.map_or("F_j \u{2265} C".to_string(), |e| format!("P(F_j < C) \u{2264} {e}")),
        "link_ok": link_ok,
        "node_ok": node_ok,
        "targets": transit.map_or(Vec::new(), |t| t.targets.iter().enumerate().map(|(i, c)| serde_json::json!({
            "centre": [c.centre[0], c.centre[1], c.z_m], "radius": c.radius_m, "color": hex(uav_color(i)),
        })).collect::<Vec<_>>()),
        "ingress_steps": transit.map_or(Vec::new(), |t| t.steps.iter().map(|r| [*r.start(), *r.end()]).collect::<Vec<_>>()),
        "geo": geo_view(scenario, series),
    })
}

/// The obstacles for the 3-D view: each footprint (a cylinder's as 48 points), its altitude
/// range and, when it moves, its offset at every step.
fn obstacles_view(scenario: &Scenario) -> serde_json::Value {
    let steps = scenario.mission.total_steps();
    scenario
        .obstacles
        .iter()
        .map(|o| {
            let footprint: Vec<[f64; 2]> = match &o.shape {
                umbra::scenario::Shape::Prism { footprint_m } => footprint_m.clone(),
                umbra::scenario::Shape::Cylinder { centre_m, radius_m } => (0..48)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 48.0;
                        [centre_m[0] + radius_m * a.cos(), centre_m[1] + radius_m * a.sin()]
                    })
                    .collect(),
            };
            let mut v = serde_json::json!({
                "name": o.name, "footprint": footprint, "z": [o.z_min_m, o.z_max_m],
            });
            if o.track.is_some() {
                v["offsets"] = (0..=steps)
                    .map(|k| o.offset_at(k as f64 * scenario.mission.slot_s).map(|x| (x * 100.0).round() / 100.0))
                    .collect::<Vec<_>>()
                    .into();
            }
            v
        })
        .collect::<Vec<_>>()
        .into()
}

/// With an origin: every UAV's latitude, longitude and altitude at each step, for the 3-D
/// view's label (`null` without one).
fn geo_view(scenario: &Scenario, series: &Series) -> serde_json::Value {
    let Some(origin) = scenario.origin else { return serde_json::Value::Null };
    let frame = umbra::model::geodetic::EnuFrame::new(origin);
    let point = |p: &[f64; 3]| {
        let g = frame.to_geodetic(p);
        [
            (g.latitude_deg * 1e7).round() / 1e7,
            (g.longitude_deg * 1e7).round() / 1e7,
            (g.altitude_m * 100.0).round() / 100.0,
        ]
    };
    serde_json::json!({
        "origin": [origin.latitude_deg, origin.longitude_deg, origin.altitude_m],
        "datum": umbra::model::geodetic::ALTITUDE_DATUM,
        "uavs": series.positions_m.iter().map(|path| path.iter().map(point).collect::<Vec<_>>()).collect::<Vec<_>>(),
    })
}

fn metrics_rows(s: &Scenario, e: &Evaluation, r: &MissionRecord) -> Vec<Vec<String>> {
    let times: Vec<_> = r.intervals.iter().map(|i| i.plan_time).collect();
    let (median, p95, _) = files::plan_ms_stats(&times);
    let planner_infeasible = r.intervals.iter().filter(|i| i.status.is_infeasible()).count();
    let row = |a: &str, b: String, c: &str| vec![a.to_string(), b, c.to_string()];
    vec![
        row(
            "E, eavesdropping ratio",
            format!("{:.4}", e.eavesdropping_ratio),
            "share of steps with F_j ≥ C at every node (10)",
        ),
        row("D, mean disguise", format!("{:.4}", e.mean_disguise), "mean of g_ij (7) over steps, UAVs and nodes"),
        row("objective (9)", format!("{:.4}", e.objective), "summed over intervals"),
        row("min SNR margin (10)", format!("{:.3}", e.min_snr_margin_db), "dB, min over steps and nodes of F_j − C"),
        row(
            "min separation (11)",
            e.min_separation_m.map_or("–".into(), |d| format!("{d:.1}")),
            &format!("m, d_safe = {} m", s.safety.d_safe_m),
        ),
        row(
            "min mean-distance margin (12)",
            format!("{:.1}", e.min_mean_distance_margin_m),
            "m, min of interval mean d_ij − D_i",
        ),
        row(
            "infeasible intervals",
            format!("{}", e.infeasible_intervals),
            &format!("of {} (planner reported {planner_infeasible})", s.mission.intervals),
        ),
        match r.execution {
            k if k.flies_continuously() => row(
                "steps not moves of (13)",
                format!("{}", e.dynamics.violations),
                "dynamics check of (13); expected under flight, which flies model (1), not (13) (see below)",
            ),
            _ => row("steps not moves of (13)", format!("{}", e.dynamics.violations), "dynamics check"),
        },
        row("plan time per interval", format!("{median:.2}"), &format!("ms median (p95 {p95:.2} ms); wall clock")),
    ]
    .into_iter()
    .chain(e.min_obstacle_clearance_m.map(|c| {
        row(
            "min obstacle clearance",
            format!("{c:.1}"),
            &format!("m, at slots; {} steps with a UAV inside an obstacle", e.violation_counts.obstacle),
        )
    }))
    .chain(e.outage.iter().flat_map(|o| {
        [
            row(
                "max outage probability",
                format!("{:.4}", o.max_outage_probability),
                &format!("max over steps and nodes of P(F_j < C), exact; the criterion allows ε = {}", o.outage_max),
            ),
            row(
                "decoded fraction",
                format!("{:.4}", o.decoded_fraction),
                &format!(
                    "share of (step, draw) pairs at which every node decodes under seeded Rician fading ({} draws per step and node); per node {}",
                    o.fading_draws,
                    o.node_decoded_fraction.iter().map(|d| format!("{d:.4}")).collect::<Vec<_>>().join(", ")
                ),
            ),
        ]
    }))
    .collect()
}

/// A UAV whose largest mean share of F_j over the nodes is below this hears next to nothing.
const QUIET_SHARE: f64 = 0.05;

/// report.html's "SNR share by UAV": the header (node, then each UAV, marked † when its largest
/// share over the nodes is below [`QUIET_SHARE`]), one row per node with each UAV's mean share
/// of F_j of (3) in percent, and the sentence under the table naming the marked UAVs.
fn share_table(s: &Scenario, e: &Evaluation) -> (Vec<String>, Vec<Vec<String>>, String) {
    let largest = |i: usize| e.nodes.iter().filter_map(|n| n.uav_snr_share.get(i).copied()).fold(0.0, f64::max);
    let quiet: Vec<usize> = (0..s.uavs.len()).filter(|&i| largest(i) < QUIET_SHARE).collect();
    let head = std::iter::once("node".to_string())
        .chain(
            s.uavs
                .iter()
                .enumerate()
                .map(|(i, u)| if quiet.contains(&i) { format!("{} † %", u.name) } else { format!("{} %", u.name) }),
        )
        .collect();
    let rows = s
        .nodes
        .iter()
        .zip(&e.nodes)
        .map(|(q, n)| {
            std::iter::once(q.name.clone()).chain(n.uav_snr_share.iter().map(|x| format!("{:.1}", 100.0 * x))).collect()
        })
        .collect();
    let limit = 100.0 * QUIET_SHARE;
    let note = if quiet.is_empty() {
        format!(
            "Each cell is the UAV's link SNR divided by the node's combined F_j of (3), averaged over the {} steps; a row adds up to 100 %. Every UAV has a share of at least {limit} % at some node.",
            e.steps
        )
    } else {
        let names: Vec<&str> = quiet.iter().map(|&i| s.uavs[i].name.as_str()).collect();
        format!(
            "Each cell is the UAV's link SNR divided by the node's combined F_j of (3), averaged over the {} steps; a row adds up to 100 %. † marks the UAVs whose largest share at any node is below {limit} %, which contribute next to nothing to eavesdropping: {}.",
            e.steps,
            names.join(", ")
        )
    };
    (head, rows, note)
}

pub(crate) fn parameter_rows(s: &Scenario) -> Vec<Vec<String>> {
    let c = &s.channel;
    let row = |a: &str, b: String| vec![a.to_string(), b];
    let mut schedule = format!("{} dB", s.eavesdropping.threshold_db);
    for ch in &s.eavesdropping.schedule {
        schedule += &format!(", {} dB from step {}", ch.threshold_db, ch.from_step);
    }
    vec![
        row(
            "mission",
            format!(
                "K = {} intervals of L = {} slots of τ = {} s ({} s); seed {}",
                s.mission.intervals,
                s.mission.slots,
                s.mission.slot_s,
                s.mission.total_steps() as f64 * s.mission.slot_s,
                s.mission.seed
            ),
        ),
        row("airspace", format!("Z_min = {} m, Z_max = {} m", s.airspace.z_min_m, s.airspace.z_max_m)),
        row(
            "channel (3)",
            format!(
                "P = {} dBm, σ0² = {} dBm, G0 = {} dB, a = {}, K = {}, Ω = {}; lone range at C: {:.0} m",
                c.tx_power_dbm,
                c.noise_dbm,
                c.reference_gain_db,
                c.path_loss_exponent,
                c.rician_k,
                c.omega,
                LinkBudget::new(c).range_m(s.eavesdropping.threshold_db)
            ),
        ),
        row("threshold C (10)", schedule),
        row("disguise (7)", format!("η = {}", s.disguise.eta)),
        row("safety (11)", format!("d_safe = {} m", s.safety.d_safe_m)),
        row("execution", execution_note(s)),
        row(
            "planner",
            format!(
                "{}; R = {}, β = {}, γ = {}; margins {} dB, {} m",
                s.planner.kind,
                s.planner.tree.samples,
                s.planner.tree.paths,
                s.planner.tree.combinations,
                s.planner.margin_db,
                s.planner.margin_m
            ),
        ),
    ]
}

/// The `[execution]` table in words.
fn execution_note(s: &Scenario) -> String {
    let x = &s.execution;
    match x.kind {
        ExecutionKind::Flight => format!(
            "flight: model (1) integrated every h = {} s under a tracking controller; wind {} m/s towards {}°, gusts σ = {} m/s (correlation {} s), position noise σ = {} m",
            s.mission.slot_s / x.samples_per_slot(s.mission.slot_s) as f64,
            x.wind_mps,
            x.wind_dir_deg,
            x.gust_mps,
            x.gust_tau_s,
            x.noise_m
        ),
        ExecutionKind::Mavlink => format!(
            "mavlink: external vehicles over MAVLink, a position target with velocity feed-forward every h = {} s and their state read back (docs/field.md)",
            s.mission.slot_s / x.samples_per_slot(s.mission.slot_s) as f64
        ),
        _ => format!("{}: the plans are flown exactly as (13) predicts", x.kind),
    }
}

/// Why a flight's dynamics check of (13) counts every step, for report.html.
fn flight_note(e: &Evaluation, steps: usize) -> String {
    format!(
        "This run flew its plans with model (1) (execution flight): a tracking controller follows each interval's planned path at a fine step, under the disturbances of the scenario, and each interval is planned from where the UAVs actually are. The figures above and (a)–(e) below are the evaluator's, from the flown states at slot instants. Its dynamics check of (13) counts {} of {steps} steps as \"dynamics violations\": under flight every step counts, and this is expected, because flight flies model (1), not (13): a flown step is almost never exactly a move of (13) (its heading at a slot instant is part-way round a turn, and the position is off the plan by the tracking error). What applies to a flight are the bounds of model (1) and the between-slot figures, in the section \"Between slots\".",
        e.dynamics.violations
    )
}

fn between_rows(s: &Scenario, e: &Evaluation, c: &ContinuousEvaluation) -> Vec<Vec<String>> {
    let row = |a: &str, b: String, m: &str| vec![a.to_string(), b, m.to_string()];
    let mut rows = vec![
        row(
            "eavesdropping time ratio (4)",
            format!("{:.4}", c.eavesdropping_time_ratio),
            &format!(
                "share of fine instants with F_j ≥ C at every node (E at slot instants: {:.4})",
                e.eavesdropping_ratio
            ),
        ),
        row(
            "min SNR margin (4)",
            format!("{:.3}", c.min_snr_margin_db),
            "dB, min over fine instants and nodes of F_j − C",
        ),
        row(
            "min separation (5)",
            c.min_separation_m.map_or("–".into(), |d| format!("{d:.1}")),
            &format!("m, min over fine instants and pairs; d_safe = {} m", s.safety.d_safe_m),
        ),
        row(
            "min mean-distance margin (6)",
            format!("{:.1}", c.min_mean_distance_margin_m),
            "m, interval mean of d_ij over fine instants − D_i",
        ),
        row(
            "mean disguise at the fine step",
            format!("{:.4}", c.mean_disguise),
            &format!(
                "(7) as a rate over the fine step, (η·|Δα| + |Δd|)/h with h = {} s (D, over slots: {:.4})",
                c.step_s, e.mean_disguise
            ),
        ),
    ];
    if c.source == TrackSource::Flight {
        rows.insert(
            3,
            row(
                "max tracking error",
                format!("{:.2}", c.max_tracking_error_m),
                "m, max over fine instants and UAVs of the distance from the planned position",
            ),
        );
    }
    rows
}

fn bounds_rows(s: &Scenario, b: &BoundsCheck) -> Vec<Vec<String>> {
    let row = |a: &str, v: String, m: &str| vec![a.to_string(), v, m.to_string()];
    let a = &s.airspace;
    vec![
        row("speed v / V_i", format!("{:.3}", b.max_speed_ratio), "max over fine steps and UAVs (airspeed; ≤ 1)"),
        row("turn rate |u| / U_i", format!("{:.3}", b.max_turn_ratio), "max over fine steps and UAVs (≤ 1)"),
        row("climb rate |w| / W_i", format!("{:.3}", b.max_climb_ratio), "max over fine steps and UAVs (≤ 1)"),
        row(
            "altitude flown",
            format!("{:.1} – {:.1}", b.min_z_m, b.max_z_m),
            &format!("m, within [Z_min, Z_max] = [{}, {}] m", a.z_min_m, a.z_max_m),
        ),
        row("violations", format!("{}", b.violations), "fine samples, of any UAV, breaking a bound"),
    ]
}

/// Writes the run figures (`figures/*.svg`, `figures/*.png`) and `report.html`; returns the
/// names written.
pub fn write_run(
    staged: &Staged,
    scenario: &Scenario,
    eval: &Evaluation,
    record: &MissionRecord,
) -> Result<Vec<String>> {
    let series = Series::new(scenario, &record.trajectory)?;
    let data = RunData::new(scenario, series).with_transit(record);
    let figures = run_figures(&data)?;
    write_figures(staged, &figures)?;
    let continuous = umbra::evaluate::continuous::evaluate_record(scenario, record)?;
    let fine = FineData::new(scenario, record);
    let between = between_figures(&fine, &continuous)?;
    write_figures(staged, &between)?;
    let flight = record.execution.flies_continuously();

    let mut page = Page::new(&format!("Umbra: {} · {} · seed {}", scenario.name, record.planner, record.seed));
    page.p(&format!(
        "{} UAVs, {} nodes, {} intervals of {} slots. Every figure is recomputed from trajectory.csv by the evaluator's model (umbra::evaluate::series).",
        scenario.uavs.len(),
        scenario.nodes.len(),
        scenario.mission.intervals,
        scenario.mission.slots
    ));
    page.h2("Metrics (the evaluator)");
    page.table(&["figure", "value", "meaning"], &metrics_rows(scenario, eval, record));
    page.h2("SNR share by UAV");
    let (head, rows, note) = share_table(scenario, eval);
    page.table(&head.iter().map(String::as_str).collect::<Vec<_>>(), &rows);
    page.raw(&format!("<p id=\"share-note\">{}</p>", esc(&note)));
    if flight {
        page.raw(&format!(
            "<p id=\"flight-note\">{}</p>",
            esc(&flight_note(eval, scenario.uavs.len() * scenario.mission.total_steps()))
        ));
    }
    page.h2("3-D view");
    let mut legend = String::from("Drag to orbit, scroll to zoom, right-drag to pan. ");
    for (i, u) in scenario.uavs.iter().enumerate() {
        legend +=
            &format!("<span class=\"swatch\" style=\"background:{}\"></span>{} ", hex(uav_color(i)), esc(&u.name));
    }
    legend += "· cones: nodes (ring green while F_j ≥ C, red otherwise) · a line from a UAV to a node: that link alone meets C now · faint lines: the whole track.";
    page.view3d(&view_data(scenario, &data.series, data.transit.as_ref()), &legend);
    page.h2("Figures");
    for f in &figures {
        page.figure(f);
    }
    page.h2("Between slots");
    page.p(&match continuous.source {
        TrackSource::Flight => format!(
            "The planners check (10)–(12) at slot instants; the paper's (4) and (5) hold for all t. These figures are computed at every fine instant (h = {} s) of the flown track, the true positions of model (1), and compared with the plan at the same instant (umbra::evaluate::continuous over record.track).",
            continuous.step_s
        ),
        _ => format!(
            "The planners check (10)–(12) at slot instants; the paper's (4) and (5) hold for all t. An ideal run flies (13)'s straight segments between slot states: these figures sample them every h = {} s (umbra::evaluate::continuous::segments), which is what a slot-only check misses.",
            continuous.step_s
        ),
    });
    page.table(&["figure", "value", "meaning"], &between_rows(scenario, eval, &continuous));
    match &continuous.bounds {
        Some(b) => {
            page.raw("<h3>Bounds of model (1)</h3>");
            page.p("Every fine step of the flown track against the bounds of (1): airspeed at most V_i, turn rate at most U_i, climb rate at most W_i, altitude within the airspace band. Ratios at most 1 mean the controller kept every command within the UAV's limits.");
            page.table(&["bound", "value", "meaning"], &bounds_rows(scenario, b));
        }
        None => {
            page.p("The bounds of model (1) are not checked for an ideal run: (13)'s segments are not flights of (1) (their heading jumps at slot instants); the evaluator's dynamics check of (13) above applies instead.");
        }
    }
    for f in &between {
        page.figure(f);
    }
    page.h2("Scenario");
    page.table(&["parameter", "value"], &parameter_rows(scenario));
    let uav_rows: Vec<Vec<String>> = scenario
        .uavs
        .iter()
        .map(|u| {
            let [x, y, z] = u.start.position_m;
            vec![
                u.name.clone(),
                format!("({x}, {y}, {z})"),
                format!("{}", u.start.heading_rad),
                format!("{}", u.speed_mps),
                format!("{}", u.turn_rate_rps),
                format!("{}", u.climb_rate_mps),
                format!("{}", u.mean_distance_min_m),
            ]
        })
        .collect();
    page.table(&["UAV", "start (x, y, z) m", "heading rad", "V m/s", "U rad/s", "W m/s", "D_i m"], &uav_rows);
    let node_rows: Vec<Vec<String>> = scenario
        .nodes
        .iter()
        .map(|q| vec![q.name.clone(), format!("({}, {}, {})", q.position_m[0], q.position_m[1], q.position_m[2])])
        .collect();
    page.table(&["node", "position (x, y, z) m"], &node_rows);
    page.raw(&format!(
        "<details><summary>scenario.toml</summary><pre>{}</pre></details>",
        esc(&scenario.to_toml_string())
    ));
    page.h2("Regenerate");
    page.raw(&format!(
        "<pre>{}</pre><p class=\"muted\">Or <code>umbra run DIR/scenario.toml --report</code> from the scenario as run. three.js {} (MIT) is inlined for the 3-D view.</p>",
        esc(&command_line()),
        esc(include_str!("../../assets/three/VERSION").trim())
    ));
    staged.write("report.html", page.finish())?;
    let mut names: Vec<String> = figures
        .iter()
        .chain(&between)
        .flat_map(|f| [format!("figures/{}.svg", f.name), format!("figures/{}.png", f.name)])
        .collect();
    names.push("report.html".into());
    Ok(names)
}
