//! Figures and self-contained HTML reports (`--report`; docs/report.md).
//!
//! - [`write_run`]: the five figures of one run, SVG and PNG, and report.html with the
//!   metrics, the scenario's parameters and an interactive 3-D view.
//! - [`stats`]: figures of `compare`, `sweep` and `reproduce`.
//!
//! Every number comes from the evaluator or from [`umbra::series::Series`], which
//! recomputes the evaluator's per-step figures. Figures are written under `DIR/figures/`
//! through [`Staged`], so a failed run leaves nothing behind.

pub mod html;
pub mod plot;
pub mod run_figs;
pub mod stats;
mod stats_page;

pub use stats_page::{example_track, write_stats_page};

use crate::files;
use crate::output::Staged;
use anyhow::Result;
use html::{Page, esc};
use plot::{Rendered, hex, node_color, render, uav_color};
use run_figs::RunData;
use umbra::model::channel::{LinkBudget, linear_to_db};
use umbra::series::Series;
use umbra::{Evaluation, Scenario, mission::MissionRecord};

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

/// The five run figures.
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
    Ok(vec![
        render(
            "tracks",
            format!(
                "(a) Horizontal tracks, one colour per UAV (the same in every figure); squares mark the starts, dots the ends, triangles the nodes. {}",
                d.region_note()
            ),
            &run_figs::Tracks(d),
        )?,
        render(
            "altitude",
            format!(
                "(b) Altitude of each UAV against time, within the airspace band [{}, {}] m.",
                s.airspace.z_min_m, s.airspace.z_max_m
            ),
            &run_figs::Altitude(d),
        )?,
        render(
            "snr",
            format!(
                "(c) Eavesdropping SNR F_j of (3) at each node against time; the thick line is the minimum over nodes, which (10) requires to stay above the threshold. {c_note}"
            ),
            &run_figs::Snr(d),
        )?,
        render(
            "disguise_cdf",
            "(d) Empirical CDF of the disguise metric g_ij of (7) per UAV, over every node and step; curves further right mean faster-changing angles and distances, i.e. better disguise.",
            &run_figs::DisguiseCdf(d),
        )?,
        render(
            "separation",
            format!(
                "(e) Smallest distance between any two UAVs against time; (11) requires it to stay above d_safe = {} m.",
                s.safety.d_safe_m
            ),
            &run_figs::Separation(d),
        )?,
    ])
}

/// The 3-D view's data: positions, colours, per-step link and node status.
fn view_data(scenario: &Scenario, series: &Series) -> serde_json::Value {
    let budget = LinkBudget::new(&scenario.channel);
    let steps = series.steps();
    let (n, m) = (scenario.uavs.len(), scenario.nodes.len());
    let link_ok: Vec<String> = (0..=steps)
        .map(|k| {
            let c = series.threshold_db[k];
            (0..n * m)
                .map(|ij| {
                    let snr =
                        linear_to_db(budget.snr(&series.positions_m[ij / m][k], &scenario.nodes[ij % m].position_m));
                    if snr - c >= 0.0 { '1' } else { '0' }
                })
                .collect()
        })
        .collect();
    let node_ok: Vec<String> = (0..=steps)
        .map(|k| (0..m).map(|j| if series.snr_db[j][k] - series.threshold_db[k] >= 0.0 { '1' } else { '0' }).collect())
        .collect();
    let all = series.positions_m.iter().flatten().copied().chain(scenario.nodes.iter().map(|q| q.position_m));
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in all {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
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
        "nodes": scenario.nodes.iter().enumerate().map(|(j, q)| serde_json::json!({
            "name": q.name, "color": hex(node_color(j)), "pos": q.position_m,
        })).collect::<Vec<_>>(),
        "link_ok": link_ok,
        "node_ok": node_ok,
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
        row("steps not moves of (13)", format!("{}", e.dynamics.violations), "dynamics check"),
        row("plan time per interval", format!("{median:.2}"), &format!("ms median (p95 {p95:.2} ms); wall clock")),
    ]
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
        row(
            "planner",
            format!(
                "{}; R = {}, β = {}, γ = {}; margins {} dB, {} m",
                s.planner.kind,
                s.planner.samples,
                s.planner.paths,
                s.planner.combinations,
                s.planner.margin_db,
                s.planner.margin_m
            ),
        ),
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
    let data = RunData::new(scenario, series);
    let figures = run_figures(&data)?;
    write_figures(staged, &figures)?;

    let mut page = Page::new(&format!("Umbra: {} · {} · seed {}", scenario.name, record.planner, record.seed));
    page.p(&format!(
        "{} UAVs, {} nodes, {} intervals of {} slots. Every figure is recomputed from trajectory.csv by the evaluator's model (umbra::series).",
        scenario.uavs.len(),
        scenario.nodes.len(),
        scenario.mission.intervals,
        scenario.mission.slots
    ));
    page.h2("Metrics (the evaluator)");
    page.table(&["figure", "value", "meaning"], &metrics_rows(scenario, eval, record));
    page.h2("3-D view");
    let mut legend = String::from("Drag to orbit, scroll to zoom, right-drag to pan. ");
    for (i, u) in scenario.uavs.iter().enumerate() {
        legend +=
            &format!("<span class=\"swatch\" style=\"background:{}\"></span>{} ", hex(uav_color(i)), esc(&u.name));
    }
    legend += "· cones: nodes (ring green while F_j ≥ C, red otherwise) · a line from a UAV to a node: that link alone meets C now · faint lines: the whole track.";
    page.view3d(&view_data(scenario, &data.series), &legend);
    page.h2("Figures");
    for f in &figures {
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
    let mut names: Vec<String> =
        figures.iter().flat_map(|f| [format!("figures/{}.svg", f.name), format!("figures/{}.png", f.name)]).collect();
    names.push("report.html".into());
    Ok(names)
}
