//! `reproduce`'s figures: Tables II and III beside the paper's numbers, and the Fig. 12 curves.

use super::stats::*;
use crate::{Rendered, render};

use umbra::experiment::PlannerSummary;
use umbra::experiment::paper::{Axis, Fig12, PaperMethod, TABLE2_PLANNERS, Table2, Table2Row, Table3};
use umbra::scenario::PlannerKind;

/// A figure function's result.
type Result<T> = std::result::Result<T, crate::RenderError>;

/// Table II as a figure: E per case, and D relative to the proposed method (Umbra's
/// rrt-paper, the paper's proposed), each beside the paper's numbers.
///
/// E's axis spans exactly [0, 1]. Its bars are the Student-t 95% confidence interval of the
/// mean of the runs' E, clipped to [0, 1]: a run's E is the share of its slots that meet
/// (10), slots that are not independent of one another, so a proportion's interval (Wilson's
/// score interval, which counts independent trials) would claim a precision the runs do not
/// have, while the mean over runs cannot leave [0, 1] and its interval is cut there. One
/// legend beside both panels hides no bar or point.
pub fn table2_figure(table: &Table2) -> Result<Rendered> {
    let mut e_curves = Vec::new();
    let mut d_curves = Vec::new();
    for (k, kind) in TABLE2_PLANNERS.iter().enumerate() {
        let pts: Vec<&Table2Row> = table.rows.iter().filter(|q| q.planner == *kind).collect();
        if pts.is_empty() {
            continue;
        }
        let p = kind.name();
        let dx = (k as f64 - 1.5) * 0.08;
        let x = |q: &Table2Row| q.case as f64 + dx;
        let col = planner_color(p);
        e_curves.push(Curve {
            name: format!("Umbra {p}"),
            color: col,
            points: pts
                .iter()
                .map(|q| (x(q), q.summary.eavesdropping_ratio.mean, q.summary.eavesdropping_ratio.mean_ci().1))
                .collect(),
            dashed: false,
        });
        d_curves.push(Curve {
            name: format!("Umbra {p}"),
            color: col,
            points: pts
                .iter()
                .filter_map(|q| q.d_over_proposed.filter(|r| r.is_finite()).map(|r| (x(q), r, q.d_ci_over_proposed)))
                .collect(),
            dashed: false,
        });
        if let Some(method) = PaperMethod::of_planner(*kind) {
            let pn = method.name();
            let pe: Vec<(f64, f64, f64)> =
                pts.iter().filter(|q| q.paper.0.is_finite()).map(|q| (x(q) + 0.035, q.paper.0, 0.0)).collect();
            if !pe.is_empty() {
                e_curves.push(Curve { name: format!("paper: {pn}"), color: col, points: pe, dashed: true });
            }
            let pd: Vec<(f64, f64, f64)> = pts
                .iter()
                .filter_map(|q| q.paper_d_over_proposed.filter(|r| r.is_finite()).map(|r| (x(q) + 0.035, r, 0.0)))
                .collect();
            if !pd.is_empty() {
                d_curves.push(Curve { name: format!("paper: {pn}"), color: col, points: pd, dashed: true });
            }
        }
    }
    let fig = Panels {
        height: 600,
        legend_beside: true,
        panels: vec![
            CurvePanel {
                title: "Table II: eavesdropping ratio E".into(),
                x_desc: "case".into(),
                y_desc: "E".into(),
                log_y: false,
                categories: None,
                bars: true,
                integer_x: true,
                clip: Some((0.0, 1.0)),
                fixed_y: true,
                curves: e_curves,
            },
            CurvePanel {
                title: "Table II: D relative to the proposed method".into(),
                x_desc: "case".into(),
                y_desc: "D ÷ D(rrt-paper / proposed)".into(),
                log_y: false,
                categories: None,
                bars: true,
                integer_x: true,
                clip: None,
                fixed_y: false,
                curves: d_curves,
            },
        ],
    };
    render(
        "table2",
        "Table II beside the paper: E per case (left) and D relative to the proposed method (right; the paper's D is on an unstated scale, so only ratios compare). Filled markers: Umbra, mean ± 95% CI over runs (for E clipped to [0, 1]); hollow markers: the paper's numbers. Points are offset sideways per planner.",
        &fig,
    )
}

/// Table III as a figure: plan time against L, N and M, Umbra beside the paper (log scale).
pub fn table3_figure(table: &Table3) -> Result<Rendered> {
    let panels = [Axis::L, Axis::N, Axis::M]
        .into_iter()
        .map(|axis| {
            let mut curves = Vec::new();
            for method in [PaperMethod::Proposed, PaperMethod::Complete] {
                let kind: PlannerKind = method.planner();
                let pts: Vec<_> = table.rows.iter().filter(|q| q.axis == axis && q.planner == kind).collect();
                if pts.is_empty() {
                    continue;
                }
                let p = kind.name();
                let col = planner_color(p);
                curves.push(Curve {
                    name: format!("Umbra {p}"),
                    color: col,
                    points: pts.iter().map(|q| (q.value, q.plan_ms_median, 0.0)).collect(),
                    dashed: false,
                });
                let paper: Vec<(f64, f64, f64)> = pts
                    .iter()
                    .filter(|q| q.paper_s.is_finite() && q.paper_s > 0.0)
                    .map(|q| (q.value, q.paper_s * 1e3, 0.0))
                    .collect();
                if !paper.is_empty() {
                    curves.push(Curve {
                        name: format!("paper: {}", method.name()),
                        color: col,
                        points: paper,
                        dashed: true,
                    });
                }
            }
            CurvePanel {
                title: format!("Table III: plan time against {axis}"),
                x_desc: match axis {
                    Axis::L => "L (slots per interval)".into(),
                    Axis::N => "N (UAVs)".into(),
                    _ => "M (nodes)".into(),
                },
                y_desc: "median plan time per interval (ms, log)".into(),
                log_y: true,
                categories: None,
                bars: false,
                integer_x: true,
                clip: None,
                fixed_y: false,
                curves,
            }
        })
        .collect();
    render(
        "table3",
        "Table III beside the paper: median plan time per interval against L, N and M (log scale). Solid: Umbra on this machine; dashed with hollow markers: the paper (MATLAB, i7-7500U), converted to ms.",
        &Panels { panels, height: 560, legend_beside: false },
    )
}

/// Fig. 12 as figures: D (the paper's curves) and E against C, N and M, with 95% CI bands.
pub fn fig12_figures(fig: &Fig12, runs: usize) -> Result<Vec<Rendered>> {
    let panels = |metric: &str, y_desc: &str, f: &dyn Fn(&PlannerSummary) -> (f64, f64)| -> Vec<CurvePanel> {
        let clip = (metric == "E").then_some((0.0, 1.0));
        [(Axis::C, "C (dB)"), (Axis::N, "N (UAVs)"), (Axis::M, "M (nodes)")]
            .into_iter()
            .map(|(axis, desc)| CurvePanel {
                title: format!("Fig. 12: {metric} against {axis}"),
                x_desc: desc.to_string(),
                y_desc: y_desc.to_string(),
                log_y: false,
                categories: None,
                bars: false,
                integer_x: true,
                clip,
                fixed_y: false,
                curves: vec![Curve {
                    name: "Umbra rrt-paper, mean ± 95% CI".into(),
                    color: planner_color("rrt-paper"),
                    points: fig
                        .rows
                        .iter()
                        .filter(|p| p.axis == axis)
                        .map(|p| {
                            let (m, c) = f(&p.summary);
                            (p.value, m, c)
                        })
                        .collect(),
                    dashed: false,
                }],
            })
            .collect()
    };
    Ok(vec![
        render(
            "fig12",
            format!(
                "Fig. 12: rrt-paper's mean disguise D against C, N and M around Case 5, {runs} runs per point; shaded: 95% confidence bands. The paper gives curves only (its trends are in reproduce.md)."
            ),
            &Panels {
                panels: panels("D", "mean disguise D (7)", &|s| s.mean_disguise.mean_ci()),
                height: 540,
                legend_beside: false,
            },
        )?,
        render(
            "fig12_e",
            format!(
                "The same points: eavesdropping ratio E against C, N and M, {runs} runs per point, 95% confidence bands."
            ),
            &Panels {
                panels: panels("E", "eavesdropping ratio E", &|s| s.eavesdropping_ratio.mean_ci()),
                height: 540,
                legend_beside: false,
            },
        )?,
    ])
}
