//! Figures of many runs: `compare` (E and D with CIs, plan times, disguise CDFs) and `sweep`
//! (metric curves with CI bands); `reproduce`'s are in [`super::paper`].

use plotters::coord::Shift;
use plotters::prelude::*;
use umbra::Scenario;
use umbra::experiment::{Param, PlannerSummary, RunResult, SweepPoint, pooled_disguise};
use umbra::scenario::PlannerKind;

/// A figure function's result.
type Result<T> = std::result::Result<T, crate::RenderError>;
use crate::{
    AXIS, Dash, DrawResult, Entry, Figure, Glyph, Legended, Panel, Pen, Rendered, SideLegend, TICK, TITLE_BAND, chart,
    ecdf, extent, font, headroom, legend, listed_color, log_tick, padded, plot_chart, render, tick,
};

/// Tick labels for categorical axes drawn on f64 coordinates: the name at integers.
pub(super) fn category_label(names: &[String]) -> impl Fn(&f64) -> String + '_ {
    move |v: &f64| {
        let k = v.round();
        if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < names.len() {
            names[k as usize].clone()
        } else {
            String::new()
        }
    }
}

/// The colour of a planner in comparison figures: by its position in [`PlannerKind::ALL`]
/// (ColorBrewer Dark2, so rrt, rrt-paper, random and complete are green, orange, purple and
/// pink), so that a new planner gets the next colour with no edit here; a name not in the list
/// gets a colour of its own, the same on every run ([`listed_color`]).
pub fn planner_color(name: &str) -> RGBColor {
    let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
    listed_color(&names, name)
}

/// A small deterministic jitter in [−0.5, 0.5) for run `r`.
pub(super) fn jitter(r: usize) -> f64 {
    ((r as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// One metric across planners: mean ± 95% CI, and each run as a dot.
struct MetricPanel<'a> {
    title: String,
    y_desc: &'a str,
    names: Vec<String>,
    /// Per planner: (mean, ci95, run values).
    values: Vec<(f64, f64, Vec<f64>)>,
}

impl MetricPanel<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (lo, hi) = extent(self.values.iter().flat_map(|(m, c, v)| v.iter().copied().chain([m - c, m + c])));
        let n = self.names.len();
        let mut c = chart(area, &self.title).build_cartesian_2d(-0.5..(n as f64 - 0.5), padded(lo, hi, 0.1))?;
        let fmt = category_label(&self.names);
        c.configure_mesh()
            .disable_x_mesh()
            .x_labels(4 * n + 4)
            .x_label_formatter(&fmt)
            .y_desc(self.y_desc)
            .y_label_formatter(&tick)
            .label_style(font(TICK))
            .axis_desc_style(font(AXIS))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        for (k, (name, (mean, ci, runs))) in self.names.iter().zip(&self.values).enumerate() {
            let col = planner_color(name);
            let x = k as f64;
            c.draw_series(
                runs.iter().enumerate().map(|(r, &v)| Circle::new((x + 0.5 * jitter(r), v), 2, col.mix(0.35).filled())),
            )?;
            c.draw_series(crate::error_bar(x, mean - ci, mean + ci, 0.08, BLACK.stroke_width(2)))?;
            let s = c.draw_series(std::iter::once(Circle::new((x, *mean), 6, col.filled())))?;
            if k == 0 {
                s.label("mean ± 95% CI (dots: runs)").legend(|(x, y)| Circle::new((x + 12, y), 5, BLACK.filled()));
            }
        }
        legend(&mut c, SeriesLabelPosition::UpperRight)
    }
}

/// E and D per planner, side by side.
pub struct CompareMetrics<'a> {
    scenario: &'a str,
    e: MetricPanel<'a>,
    d: MetricPanel<'a>,
}

impl Figure for CompareMetrics<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 560)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let _ = self.scenario;
        let parts = root.split_evenly((1, 2));
        self.e.draw(&parts[0])?;
        self.d.draw(&parts[1])
    }
}

/// Overlaid empirical CDFs, one per named sample, on a y-axis from exactly 0 to 1, with the
/// legend beside the plot.
pub struct Cdfs {
    title: String,
    x_desc: String,
    log_x: bool,
    /// (legend, colour, sorted values).
    curves: Vec<(String, RGBColor, Vec<f64>)>,
}

impl Panel for Cdfs {
    fn title(&self) -> String {
        self.title.clone()
    }

    fn entries(&self) -> Vec<Entry> {
        self.curves
            .iter()
            .map(|(name, col, _)| Entry::new(name.clone(), Glyph::Line(Pen { color: *col, dash: Dash::Solid }, 3)))
            .collect()
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (lo, hi) = extent(self.curves.iter().flat_map(|c| c.2.iter().copied()).filter(|v| !self.log_x || *v > 0.0));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (1.0, 10.0) };
        macro_rules! body {
            ($c:expr) => {{
                let mut c = $c;
                c.configure_mesh()
                    .x_desc(self.x_desc.as_str())
                    .x_label_formatter(&log_tick)
                    .y_label_formatter(&tick)
                    .y_desc("CDF")
                    .label_style(font(TICK))
                    .axis_desc_style(font(AXIS))
                    .light_line_style(BLACK.mix(0.05))
                    .draw()?;
                for (_, col, v) in &self.curves {
                    let pts: Vec<(f64, f64)> = ecdf(v, 600).into_iter().filter(|p| !self.log_x || p.0 > 0.0).collect();
                    c.draw_series(LineSeries::new(pts, col.stroke_width(2)))?;
                }
                Ok(())
            }};
        }
        if self.log_x {
            let hi = if hi > lo { hi } else { lo * 10.0 };
            body!(plot_chart(area).build_cartesian_2d((lo / 1.5..hi * 1.5).log_scale(), 0.0..1.0)?)
        } else {
            body!(plot_chart(area).build_cartesian_2d(padded(lo.min(0.0), hi, 0.02), 0.0..1.0)?)
        }
    }
}

/// The figures of `compare --report`.
pub fn compare_figures(
    scenario: &Scenario,
    summaries: &[PlannerSummary],
    results: &[RunResult],
) -> Result<Vec<Rendered>> {
    let names: Vec<String> = summaries.iter().map(|s| s.planner.clone()).collect();
    let by = |name: &str| -> Vec<&RunResult> { results.iter().filter(|r| r.planner == name).collect() };
    let panel =
        |title: &str, y: &'static str, f: &dyn Fn(&PlannerSummary) -> (f64, f64), g: &dyn Fn(&RunResult) -> f64| {
            MetricPanel {
                title: title.to_string(),
                y_desc: y,
                names: names.clone(),
                values: summaries
                    .iter()
                    .map(|s| {
                        let (m, c) = f(s);
                        (m, c, by(&s.planner).iter().map(|r| g(r)).collect())
                    })
                    .collect(),
            }
        };
    let runs = summaries.first().map_or(0, |s| s.runs);
    let metrics = CompareMetrics {
        scenario: &scenario.name,
        e: panel(
            &format!("E per planner — {}", scenario.name),
            "eavesdropping ratio E",
            &|s| s.eavesdropping_ratio.mean_ci(),
            &|r| r.evaluation.eavesdropping_ratio,
        ),
        d: panel(
            &format!("D per planner — {}", scenario.name),
            "mean disguise D (7)",
            &|s| s.mean_disguise.mean_ci(),
            &|r| r.evaluation.mean_disguise,
        ),
    };
    let times = Cdfs {
        title: format!("Plan time per interval — {}", scenario.name),
        x_desc: "plan time per interval (ms, log scale)".into(),
        log_x: true,
        curves: summaries
            .iter()
            .map(|s| {
                let n = &s.planner;
                let mut v: Vec<f64> = by(n).iter().flat_map(|r| r.plan_ms()).collect();
                v.sort_by(f64::total_cmp);
                (format!("{n} (median {} ms)", three_digits(s.plan_ms.median)), planner_color(n), v)
            })
            .collect(),
    };
    let cdf = Cdfs {
        title: format!("CDF of disguise g_ij (7), all runs — {}", scenario.name),
        x_desc: "g_ij = (η·|Δα| + |Δd|)/τ (m/s; angle term weighted by η)".into(),
        log_x: false,
        curves: names.iter().map(|n| (n.clone(), planner_color(n), pooled_disguise(scenario, &by(n)))).collect(),
    };
    Ok(vec![
        render(
            "compare_metrics",
            format!(
                "E (left) and D (right) per planner: mean ± 95% confidence interval (Student's t) over {runs} runs per planner; each dot is one run."
            ),
            &metrics,
        )?,
        render(
            "plan_times",
            "Distribution (empirical CDF) of the wall-clock plan time of every interval of every run, per planner.",
            &Legended(times),
        )?,
        render(
            "disguise_cdf",
            "Empirical CDF of g_ij of (7) pooled over every UAV, node, step and run, per planner; further right is better disguise.",
            &Legended(cdf),
        )?,
    ])
}

/// One curve with a CI band: (x, mean, ci95) points.
pub struct Curve {
    /// Legend.
    pub name: String,
    /// Colour.
    pub color: RGBColor,
    /// (x, mean, ci95).
    pub points: Vec<(f64, f64, f64)>,
    /// Dashed (for the paper's numbers) or solid.
    pub dashed: bool,
}

/// A panel of curves with CI bands.
pub struct CurvePanel {
    /// Title.
    pub title: String,
    /// x-axis description.
    pub x_desc: String,
    /// y-axis description.
    pub y_desc: String,
    /// Log-scale y.
    pub log_y: bool,
    /// Tick labels for categorical x (index → name), if any.
    pub categories: Option<Vec<String>>,
    /// Error bars and markers only (no connecting line), for categorical x such as cases.
    pub bars: bool,
    /// Label integer x ticks only.
    pub integer_x: bool,
    /// Clip the y range (and the bands) to this interval, e.g. E in [0, 1].
    pub clip: Option<(f64, f64)>,
    /// With `clip`, the y axis spans the whole interval (E from 0 to 1), not only the data's
    /// range.
    pub fixed_y: bool,
    /// The curves.
    pub curves: Vec<Curve>,
}

impl CurvePanel {
    /// The legend's entries: a line through a filled circle for Umbra's curves, a dashed line
    /// through a hollow one for the paper's, as the panel draws them.
    fn entries(&self) -> Vec<Entry> {
        self.curves
            .iter()
            .map(|cv| {
                let dash = if cv.dashed && !self.bars { Dash::Dashed { on: 8, off: 5 } } else { Dash::Solid };
                Entry::new(cv.name.clone(), Glyph::Marker(Pen { color: cv.color, dash }, !cv.dashed))
            })
            .collect()
    }

    /// Draws the panel; with `inline_legend` its legend sits in the upper right corner, the y
    /// range raised so that it covers no data, else the caller draws the legend beside it.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, inline_legend: bool) -> DrawResult<DB> {
        let (x0, x1) = extent(self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
        let ys = self.curves.iter().flat_map(|c| c.points.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2]));
        let (y0, y1) = extent(ys.filter(|v| !self.log_y || *v > 0.0));
        let (y0, y1) = match self.clip {
            Some((a, b)) => (y0.max(a), y1.min(b)),
            None => (y0, y1),
        };
        let clip = |y: f64| self.clip.map_or(y, |(a, b)| y.clamp(a, b));
        let entries = self.curves.len();
        let xr = padded(x0, x1, if self.bars { 0.1 } else { 0.05 });
        let int_fmt = |v: &f64| if (v - v.round()).abs() < 1e-9 { format!("{:.0}", v) } else { String::new() };
        let empty: Vec<String> = Vec::new();
        let cats = self.categories.as_ref().unwrap_or(&empty);
        let fmt = category_label(cats);
        macro_rules! body {
            ($c:expr) => {{
                let mut c = $c;
                let mut mesh = c.configure_mesh();
                mesh.x_desc(self.x_desc.as_str())
                    .y_desc(self.y_desc.as_str())
                    .label_style(font(TICK))
                    .axis_desc_style(font(AXIS))
                    .light_line_style(BLACK.mix(0.05));
                if self.categories.is_some() {
                    mesh.x_labels(4 * cats.len() + 4).x_label_formatter(&fmt);
                } else if self.integer_x {
                    mesh.x_label_formatter(&int_fmt);
                } else {
                    mesh.x_label_formatter(&tick);
                }
                if self.log_y {
                    mesh.y_label_formatter(&log_tick);
                } else {
                    mesh.y_label_formatter(&tick);
                }
                mesh.draw()?;
                for cv in &self.curves {
                    let xs: Vec<f64> = cv.points.iter().map(|p| p.0).collect();
                    let lo: Vec<f64> = cv.points.iter().map(|p| p.1 - p.2).collect();
                    let hi: Vec<f64> = cv.points.iter().map(|p| p.1 + p.2).collect();
                    if self.bars {
                        for p in &cv.points {
                            if p.2 > 0.0 {
                                c.draw_series(crate::error_bar(
                                    p.0,
                                    clip(p.1 - p.2),
                                    clip(p.1 + p.2),
                                    0.04,
                                    cv.color.stroke_width(2),
                                ))?;
                            }
                        }
                    } else if cv.points.iter().any(|p| p.2 > 0.0) {
                        let poly: Vec<(f64, f64)> = crate::band(&xs, &lo, &hi)
                            .into_iter()
                            .map(|(x, y)| (x, if self.log_y { y.max(y0 * 0.5) } else { clip(y) }))
                            .collect();
                        c.draw_series(std::iter::once(Polygon::new(poly, cv.color.mix(0.18).filled())))?;
                    }
                    let pts: Vec<(f64, f64)> = cv.points.iter().map(|p| (p.0, p.1)).collect();
                    let style = cv.color.stroke_width(2);
                    if cv.dashed {
                        if !self.bars {
                            c.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))?;
                        }
                        c.draw_series(pts.iter().map(|&p| Circle::new(p, 5, cv.color.stroke_width(2))))?
                            .label(cv.name.clone())
                            .legend(move |(x, y)| {
                                EmptyElement::at((x, y))
                                    + PathElement::new(vec![(0, 0), (24, 0)], style)
                                    + Circle::new((12, 0), 4, style)
                            });
                    } else {
                        if !self.bars {
                            c.draw_series(LineSeries::new(pts.clone(), style))?;
                        }
                        c.draw_series(pts.iter().map(|&p| Circle::new(p, 4, cv.color.filled())))?
                            .label(cv.name.clone())
                            .legend(move |(x, y)| {
                                EmptyElement::at((x, y))
                                    + PathElement::new(vec![(0, 0), (24, 0)], style)
                                    + Circle::new((12, 0), 4, style.filled())
                            });
                    }
                }
                if inline_legend { legend(&mut c, SeriesLabelPosition::UpperRight) } else { Ok(()) }
            }};
        }
        let plot_px = f64::from(area.dim_in_pixel().1).max(200.0) - 130.0;
        let top = |lo: f64, hi: f64| if inline_legend { headroom(lo, hi, entries, plot_px) } else { hi };
        if self.log_y {
            let (y0, y1) = if y0.is_finite() && y1 > y0 { (y0 / 2.0, y1 * 2.0) } else { (0.1, 10.0) };
            let top = 10f64.powf(top(y0.log10(), y1.log10()));
            body!(chart(area, &self.title).build_cartesian_2d(xr, (y0..top).log_scale())?)
        } else {
            let mut y = padded(y0, y1, 0.06);
            // A clipped quantity (a share, E) never shows values it cannot take.
            if let Some((a, b)) = self.clip {
                y = y.start.max(a)..y.end.min(b);
                if self.fixed_y || y.end - y.start < 1e-9 * (b - a) {
                    y = if self.fixed_y { a..b } else { a..a + 0.1 * (b - a) };
                }
            }
            body!(chart(area, &self.title).build_cartesian_2d(xr, y.start..top(y.start, y.end))?)
        }
    }
}

/// Panels side by side.
pub struct Panels {
    /// The panels, left to right.
    pub panels: Vec<CurvePanel>,
    /// Height in pixels.
    pub height: u32,
    /// One legend for all panels, beside them on the right (its entries each label once, in
    /// the panels' order), instead of one inside each panel.
    pub legend_beside: bool,
}

impl Panels {
    /// The shared legend of [`legend_beside`](Self::legend_beside), if any.
    fn side_legend(&self) -> Option<SideLegend> {
        if !self.legend_beside {
            return None;
        }
        let mut entries: Vec<Entry> = Vec::new();
        for e in self.panels.iter().flat_map(CurvePanel::entries) {
            if !entries.iter().any(|k| k.label == e.label) {
                entries.push(e);
            }
        }
        Some(SideLegend::new(&entries, self.height))
    }
}

impl Figure for Panels {
    fn size(&self) -> (u32, u32) {
        let plots = if self.panels.len() > 2 { 1500 } else { 1200 };
        (plots + self.side_legend().map_or(0, |l| l.width()), self.height)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let legend = self.side_legend();
        let (plots, side) = match &legend {
            Some(l) => {
                let (w, _) = root.dim_in_pixel();
                let (plots, side) = root.split_horizontally(w.saturating_sub(l.width()));
                (plots, Some(side))
            }
            None => (root.clone(), None),
        };
        let parts = plots.split_evenly((1, self.panels.len().max(1)));
        for (p, a) in self.panels.iter().zip(&parts) {
            p.draw(a, legend.is_none())?;
        }
        if let (Some(l), Some(side)) = (legend, side) {
            // Below the panels' titles, level with the plots' tops.
            l.draw(&side.margin(TITLE_BAND, 0, 0, 0))?;
        }
        Ok(())
    }
}

/// The figure of `sweep --report`: E, D, infeasible intervals, the smallest SNR margin and the
/// plan time against the swept value, per planner.
pub fn sweep_figures(param: &Param, scenario: &str, points: &[SweepPoint]) -> Result<Vec<Rendered>> {
    let rows: Vec<(String, &PlannerSummary)> =
        points.iter().flat_map(|p| p.comparison.summaries.iter().map(move |s| (p.value.clone(), s))).collect();
    let rows = &rows[..];
    let mut values: Vec<String> = Vec::new();
    for (v, _) in rows {
        if !values.contains(v) {
            values.push(v.clone());
        }
    }
    let numeric: Option<Vec<f64>> = values.iter().map(|v| v.parse::<f64>().ok()).collect();
    let x_of = |v: &str| -> f64 {
        match &numeric {
            Some(_) => v.parse().unwrap_or(f64::NAN),
            None => values.iter().position(|w| w == v).map_or(f64::NAN, |k| k as f64),
        }
    };
    let mut planners: Vec<String> = Vec::new();
    for (_, s) in rows {
        if !planners.contains(&s.planner) {
            planners.push(s.planner.clone());
        }
    }
    let curves = |f: &dyn Fn(&PlannerSummary) -> (f64, f64)| -> Vec<Curve> {
        planners
            .iter()
            .map(|p| {
                let mut points: Vec<(f64, f64, f64)> = rows
                    .iter()
                    .filter(|(_, s)| &s.planner == p)
                    .map(|(v, s)| {
                        let (m, c) = f(s);
                        (x_of(v), m, c)
                    })
                    .collect();
                // Lines join neighbours along x, whatever order the values came in.
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Curve { name: p.clone(), color: planner_color(p), points, dashed: false }
            })
            .collect()
    };
    let cats = numeric.is_none().then(|| values.clone());
    let label = param.label();
    let panel = |title: &str,
                 y_desc: &str,
                 log_y: bool,
                 clip: Option<(f64, f64)>,
                 f: &dyn Fn(&PlannerSummary) -> (f64, f64)| CurvePanel {
        title: format!("{title} — {scenario}"),
        x_desc: label.clone(),
        y_desc: y_desc.into(),
        log_y,
        categories: cats.clone(),
        bars: false,
        integer_x: false,
        clip,
        fixed_y: false,
        curves: curves(f),
    };
    let main = Panels {
        height: 560,
        legend_beside: false,
        panels: vec![
            panel("E", "eavesdropping ratio E", false, Some((0.0, 1.0)), &|s| s.eavesdropping_ratio.mean_ci()),
            panel("D", "mean disguise D (7)", false, None, &|s| s.mean_disguise.mean_ci()),
        ],
    };
    let health = Panels {
        height: 560,
        legend_beside: false,
        panels: vec![
            panel("Infeasible intervals", "share of intervals breaking (10)–(12)", false, Some((0.0, 1.0)), &|s| {
                (s.infeasible_intervals as f64 / s.intervals.max(1) as f64, 0.0)
            }),
            panel("Smallest SNR margin", "min over steps of F_j − C (dB), mean of runs", false, None, &|s| {
                s.min_snr_margin_db.mean_ci()
            }),
            panel("Plan time", "median plan time per interval (ms, log)", true, None, &|s| (s.plan_ms.median, 0.0)),
        ],
    };
    let runs = rows.first().map_or(0, |r| r.1.runs);
    Ok(vec![
        render(
            "sweep",
            format!(
                "E (left) and D (right) against {label}, per planner: means over {runs} runs per point, shaded bands the 95% confidence intervals."
            ),
            &main,
        )?,
        render(
            "sweep_health",
            format!(
                "Against {label}, per planner: the share of intervals in which the evaluator found (10), (11) or (12) broken (left), the mean over runs of each run's smallest SNR margin at slots with its 95% CI (middle; below 0 means (10) broke), and the median wall-clock plan time per interval on this machine (right, log scale)."
            ),
            &health,
        )?,
    ])
}

pub use super::paper::{fig12_figures, table2_figure, table3_figure};

/// `x` to three significant digits in fixed notation (0.00421, 4.21, 421): a plan time of a few
/// microseconds must not read "0.00 ms".
fn three_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).clamp(0, 9) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod planner_colour_tests {
    use super::planner_color;
    use crate::hex;
    use umbra::scenario::PlannerKind;

    #[test]
    fn planner_colours_follow_the_planner_list() {
        let dark2 = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a"];
        for (k, kind) in PlannerKind::ALL.iter().enumerate() {
            let c = hex(planner_color(kind.name()));
            if let Some(&today) = dark2.get(k) {
                assert_eq!(c, today, "{}", kind.name());
            }
        }
        let listed: Vec<String> = PlannerKind::ALL.iter().map(|k| hex(planner_color(k.name()))).collect();
        let all: std::collections::BTreeSet<&String> = listed.iter().collect();
        assert_eq!(all.len(), listed.len(), "two planners share a colour");
        // Unknown names: the same colour every time, not a listed planner's.
        for name in ["paper", "my-planner", "x"] {
            let c = hex(planner_color(name));
            assert_eq!(c, hex(planner_color(name)));
            assert!(!listed.contains(&c), "{name} takes a listed planner's colour");
        }
        assert_ne!(hex(planner_color("paper")), hex(planner_color("my-planner")));
    }
}

#[cfg(test)]
mod three_digit_tests {
    use super::three_digits;

    #[test]
    fn small_plan_times_keep_their_digits() {
        assert_eq!(three_digits(0.004213), "0.00421");
        assert_eq!(three_digits(0.05), "0.0500");
        assert_eq!(three_digits(4.2137), "4.21");
        assert_eq!(three_digits(42.137), "42.1");
        assert_eq!(three_digits(421.37), "421");
        assert_eq!(three_digits(12345.6), "12346");
        assert_eq!(three_digits(0.0), "0");
    }
}

#[cfg(test)]
mod panel_tests {
    use super::*;

    fn panel(title: &str, clip: Option<(f64, f64)>, fixed_y: bool) -> CurvePanel {
        let curve = |name: &str, dashed: bool, y: f64| Curve {
            name: name.into(),
            color: planner_color("rrt-paper"),
            points: vec![(1.0, y, 0.3), (2.0, 0.5 * y, 0.1)],
            dashed,
        };
        CurvePanel {
            title: title.into(),
            x_desc: "case".into(),
            y_desc: "E".into(),
            log_y: false,
            categories: None,
            bars: true,
            integer_x: true,
            clip,
            fixed_y,
            curves: vec![curve("Umbra a", false, 0.9), curve("paper: a", true, 0.7)],
        }
    }

    /// The texts of an SVG's `<text>` elements.
    fn texts(svg: &str) -> Vec<&str> {
        svg.split("<text").skip(1).filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim())).collect()
    }

    #[test]
    fn a_fixed_share_axis_spans_zero_to_one_and_one_legend_sits_beside_the_panels() {
        let fig = Panels {
            panels: vec![panel("E", Some((0.0, 1.0)), true), panel("D", None, false)],
            height: 600,
            legend_beside: true,
        };
        let legend = fig.side_legend().unwrap();
        assert_eq!(fig.size(), (1200 + legend.width(), 600));
        let svg = render("t", "", &fig).unwrap().svg;
        let t = texts(&svg);
        // Each label once: one legend for both panels.
        assert_eq!(t.iter().filter(|s| **s == "Umbra a").count(), 1, "{t:?}");
        assert_eq!(t.iter().filter(|s| **s == "paper: a").count(), 1, "{t:?}");
        // E's ticks (the texts before D's title) run from 0 to 1 (0.9 + 0.3 is clipped) and stop
        // there; D's range is the data's.
        let d = t.iter().position(|s| *s == "D").unwrap();
        let (e, d) = t.split_at(d);
        assert!(e.contains(&"0") && e.contains(&"1") && e.contains(&"0.5"), "{e:?}");
        assert!(!e.contains(&"1.1") && !e.contains(&"1.2"), "{e:?}");
        assert!(!d.contains(&"0") && d.contains(&"1.2"), "{d:?}");
        // Without `legend_beside`, each panel keeps its own legend inside.
        let inline = Panels { legend_beside: false, ..fig };
        assert!(inline.side_legend().is_none());
        let t2 = render("t", "", &inline).unwrap().svg;
        assert_eq!(texts(&t2).iter().filter(|s| **s == "Umbra a").count(), 2);
    }
}
