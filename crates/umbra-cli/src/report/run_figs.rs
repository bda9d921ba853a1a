//! The figures of one run: the paper's four panels (Figs. 5–10) and the separation.

use super::plot::{
    AXIS, DrawResult, Figure, LIMIT, TICK, area_glyph, chart, ecdf, extent, font, headroom, legend, line_glyph,
    node_color, padded, tick, uav_color,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use umbra::Scenario;
use umbra::series::{LoneUavRegion, Series, max_threshold_db};

/// Everything the run figures need.
pub struct RunData<'a> {
    /// The scenario as run.
    pub scenario: &'a Scenario,
    /// Per-step figures.
    pub series: Series,
    /// The lone-UAV region of (10) at the team's mean altitude and the largest C.
    pub region: LoneUavRegion,
    /// Its boundary, `None` when empty.
    pub region_polygon: Option<Vec<[f64; 2]>>,
}

impl<'a> RunData<'a> {
    /// Computes the per-step figures and the lone-UAV region.
    pub fn new(scenario: &'a Scenario, series: Series) -> Self {
        let region = LoneUavRegion::new(scenario, series.mean_altitude_m(), max_threshold_db(scenario));
        let region_polygon = region.boundary(180);
        Self { scenario, series, region, region_polygon }
    }

    /// The caption's sentence about the lone-UAV region.
    pub fn region_note(&self) -> String {
        let r = &self.region;
        match &self.region_polygon {
            Some(_) => format!(
                "Shaded: where one UAV alone at the team's mean altitude ({:.0} m) meets (10) for every node at the largest threshold of the schedule, C = {} dB (within {:.0} m of every node in 3-D).",
                r.altitude_m, r.threshold_db, r.range_m
            ),
            None => format!(
                "No position lets one UAV alone at the team's mean altitude ({:.0} m) meet (10) for every node at C = {} dB (lone range {:.0} m): the nodes are too far apart, so eavesdropping needs the team. Dashed circles: each node's lone range at that altitude.",
                r.altitude_m, r.threshold_db, r.range_m
            ),
        }
    }
}

fn title(d: &RunData<'_>, what: &str) -> String {
    format!("{what} — {}", d.scenario.name)
}

/// (a) Horizontal tracks.
pub struct Tracks<'a, 'b>(pub &'b RunData<'a>);

impl Figure for Tracks<'_, '_> {
    fn size(&self) -> (u32, u32) {
        (1000, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let xs = s.positions_m.iter().flatten().map(|p| p[0]).chain(d.scenario.nodes.iter().map(|n| n.position_m[0]));
        let ys = s.positions_m.iter().flatten().map(|p| p[1]).chain(d.scenario.nodes.iter().map(|n| n.position_m[1]));
        // With no common region, each node's lone-range circle is drawn: keep them in view.
        let circles: Vec<[f64; 2]> = match d.region_polygon {
            Some(_) => Vec::new(),
            None => d.region.discs.iter().flatten().flat_map(|&([x, y], r)| [[x - r, y - r], [x + r, y + r]]).collect(),
        };
        let extra = || d.region_polygon.iter().flatten().chain(&circles);
        let (mut x0, mut x1) = extent(xs.chain(extra().map(|p| p[0])));
        let (mut y0, mut y1) = extent(ys.chain(extra().map(|p| p[1])));
        // Equal scales on both axes: widen the narrower range to the plot area's aspect.
        let (w, h) = self.size();
        let (pw, ph) = (f64::from(w - 78 - 40), f64::from(h - 52 - 70));
        let cx = (x0 + x1) / 2.0;
        // Room below the data for the legend (lower right): the data keep the top 1 − room.
        let entries = d.scenario.uavs.len() + 3;
        let room = ((entries as f64 * 22.0 + 30.0) / ph).min(0.5);
        let (mut sx, mut sy) = ((x1 - x0).max(100.0) * 1.08, (y1 - y0).max(100.0) * 1.08 / (1.0 - room));
        if sx / pw > sy / ph {
            sy = sx * ph / pw;
        } else {
            sx = sy * pw / ph;
        }
        // Top edge just above the data's top; the rest of the height goes below.
        let top = y1 + 0.5 * (sy * (1.0 - room) - (y1 - y0));
        (x0, x1, y0, y1) = (cx - sx / 2.0, cx + sx / 2.0, top - sy, top);

        let mut c = chart(root, &title(d, "(a) Horizontal movement")).build_cartesian_2d(x0..x1, y0..y1)?;
        c.configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(TICK))
            .axis_desc_style(font(AXIS))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        let region_style = RGBColor(0x2c, 0xa0, 0x2c).mix(0.28).filled();
        match &d.region_polygon {
            Some(poly) => {
                let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p[0], p[1])).collect();
                let outline: Vec<(f64, f64)> = pts.iter().copied().chain(pts.first().copied()).collect();
                c.draw_series(std::iter::once(PathElement::new(outline, RGBColor(0x2c, 0xa0, 0x2c).stroke_width(1))))?;
                c.draw_series(std::iter::once(Polygon::new(pts, region_style)))?
                    .label(format!(
                        "lone UAV meets (10) for all nodes (z = {:.0} m, C = {} dB)",
                        d.region.altitude_m, d.region.threshold_db
                    ))
                    .legend(area_glyph(region_style));
            }
            None => {
                for (j, disc) in d.region.discs.iter().enumerate() {
                    if let Some(([qx, qy], r)) = disc {
                        let pts: Vec<(f64, f64)> = (0..=120)
                            .map(|k| {
                                let a = std::f64::consts::TAU * k as f64 / 120.0;
                                (qx + r * a.cos(), qy + r * a.sin())
                            })
                            .collect();
                        let style = node_color(j).mix(0.6).stroke_width(1);
                        let series = c.draw_series(DashedLineSeries::new(pts, 6, 6, style))?;
                        if j == 0 {
                            series
                                .label(format!(
                                    "lone range of each node (z = {:.0} m, C = {} dB): no common region",
                                    d.region.altitude_m, d.region.threshold_db
                                ))
                                .legend(line_glyph(BLACK.mix(0.5).stroke_width(1)));
                        }
                    }
                }
            }
        }
        for (i, path) in s.positions_m.iter().enumerate() {
            let col = uav_color(i);
            c.draw_series(LineSeries::new(path.iter().map(|p| (p[0], p[1])), col.stroke_width(2)))?
                .label(d.scenario.uavs[i].name.clone())
                .legend(line_glyph(col.stroke_width(3)));
            let [sx, sy, _] = path[0];
            c.draw_series(std::iter::once(
                EmptyElement::at((sx, sy))
                    + Rectangle::new([(-6, -6), (6, 6)], BLACK.filled())
                    + Rectangle::new([(-4, -4), (4, 4)], col.filled()),
            ))?;
            if let Some(&[ex, ey, _]) = path.last() {
                c.draw_series(std::iter::once(Circle::new((ex, ey), 4, col.filled())))?;
            }
        }
        c.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("start (square), end (dot)")
            .legend(|(x, y)| Rectangle::new([(x + 6, y - 6), (x + 18, y + 6)], BLACK.filled()));
        for (j, n) in d.scenario.nodes.iter().enumerate() {
            let [qx, qy, _] = n.position_m;
            let col = node_color(j);
            let series = c.draw_series(std::iter::once(
                EmptyElement::at((qx, qy))
                    + TriangleMarker::new((0, 0), 10, col.filled())
                    + Text::new(n.name.clone(), (10, 6), font(16).color(&col)),
            ))?;
            if j == 0 {
                series
                    .label("ground node")
                    .legend(|(x, y)| TriangleMarker::new((x + 12, y), 8, BLACK.mix(0.8).filled()));
            }
        }
        legend(&mut c, SeriesLabelPosition::LowerRight)
    }
}

/// (b) Altitude against time.
pub struct Altitude<'a, 'b>(pub &'b RunData<'a>);

impl Figure for Altitude<'_, '_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let a = d.scenario.airspace;
        let t1 = *s.time_s.last().unwrap_or(&1.0);
        let pad = 0.05 * (a.z_max_m - a.z_min_m);
        let top = headroom(a.z_min_m - pad, a.z_max_m + pad, d.scenario.uavs.len() + 1, 500.0);
        let mut c = chart(root, &title(d, "(b) Altitude")).build_cartesian_2d(0.0..t1, (a.z_min_m - pad)..top)?;
        c.configure_mesh()
            .x_desc("time t (s)")
            .y_desc("altitude z (m)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(TICK))
            .axis_desc_style(font(AXIS))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        let band = BLUE.mix(0.06).filled();
        c.draw_series(std::iter::once(Rectangle::new([(0.0, a.z_min_m), (t1, a.z_max_m)], band)))?
            .label(format!("airspace band {}–{} m", a.z_min_m, a.z_max_m))
            .legend(area_glyph(band));
        for z in [a.z_min_m, a.z_max_m] {
            c.draw_series(DashedLineSeries::new([(0.0, z), (t1, z)], 8, 5, BLACK.mix(0.6).stroke_width(1)))?;
        }
        for (i, path) in s.positions_m.iter().enumerate() {
            let col = uav_color(i);
            c.draw_series(LineSeries::new(s.time_s.iter().zip(path).map(|(&t, p)| (t, p[2])), col.stroke_width(2)))?
                .label(d.scenario.uavs[i].name.clone())
                .legend(line_glyph(col.stroke_width(3)));
        }
        legend(&mut c, SeriesLabelPosition::UpperRight)
    }
}

/// (c) F_j against time.
pub struct Snr<'a, 'b>(pub &'b RunData<'a>);

impl Figure for Snr<'_, '_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let t1 = *s.time_s.last().unwrap_or(&1.0);
        let (lo, hi) = extent(s.snr_db.iter().flatten().copied().chain(s.threshold_db.iter().copied()));
        let y = padded(lo, hi, 0.05);
        let top = headroom(y.start, y.end, d.scenario.nodes.len() + 2, 500.0);
        let mut c =
            chart(root, &title(d, "(c) Eavesdropping SNR F_j (3)")).build_cartesian_2d(0.0..t1, y.start..top)?;
        c.configure_mesh()
            .x_desc("time t (s)")
            .y_desc("F_j (dB)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(TICK))
            .axis_desc_style(font(AXIS))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        for (j, snr) in s.snr_db.iter().enumerate() {
            let col = node_color(j);
            c.draw_series(LineSeries::new(
                s.time_s.iter().copied().zip(snr.iter().copied()),
                col.mix(0.8).stroke_width(2),
            ))?
            .label(format!("F at {}", d.scenario.nodes[j].name))
            .legend(line_glyph(col.stroke_width(2)));
        }
        let min = s.min_snr_db();
        c.draw_series(LineSeries::new(s.time_s.iter().copied().zip(min), BLACK.stroke_width(3)))?
            .label("min over nodes")
            .legend(line_glyph(BLACK.stroke_width(3)));
        // C follows its schedule: a step line.
        let mut steps = Vec::new();
        for (k, (&t, &cdb)) in s.time_s.iter().zip(&s.threshold_db).enumerate() {
            if k > 0 && cdb != s.threshold_db[k - 1] {
                steps.push((t - d.scenario.mission.slot_s / 2.0, s.threshold_db[k - 1]));
                steps.push((t - d.scenario.mission.slot_s / 2.0, cdb));
            }
            if k == 0 || k == s.time_s.len() - 1 {
                steps.push((t, cdb));
            }
        }
        c.draw_series(DashedLineSeries::new(steps, 10, 6, LIMIT.stroke_width(2)))?
            .label("threshold C (10)")
            .legend(line_glyph(LIMIT.stroke_width(2)));
        legend(&mut c, SeriesLabelPosition::UpperRight)
    }
}

/// (d) CDF of the disguise metric (7) per UAV.
pub struct DisguiseCdf<'a, 'b>(pub &'b RunData<'a>);

impl Figure for DisguiseCdf<'_, '_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let sorted: Vec<Vec<f64>> = (0..d.scenario.uavs.len()).map(|i| d.series.disguise_sorted(i)).collect();
        let (lo, hi) = extent(sorted.iter().flatten().copied());
        let top = headroom(0.0, 1.02, sorted.len(), 480.0);
        let y_fmt = |v: &f64| if *v > 1.0 + 1e-9 { String::new() } else { tick(v) };
        let mut c = chart(root, &title(d, "(d) CDF of disguise g_ij (7)"))
            .build_cartesian_2d(padded(lo.min(0.0), hi, 0.02), 0.0..top)?;
        c.configure_mesh()
            .x_desc("g_ij = (η·|Δα| + |Δd|)/τ (m/s; angle term weighted by η)")
            .y_desc("CDF (share of steps × nodes)")
            .x_label_formatter(&tick)
            .y_label_formatter(&y_fmt)
            .label_style(font(TICK))
            .axis_desc_style(font(AXIS))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        for (i, v) in sorted.iter().enumerate() {
            let col = uav_color(i);
            let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
            c.draw_series(LineSeries::new(ecdf(v, 600), col.stroke_width(2)))?
                .label(format!("{} (mean {mean:.2})", d.scenario.uavs[i].name))
                .legend(line_glyph(col.stroke_width(3)));
        }
        legend(&mut c, SeriesLabelPosition::UpperLeft)
    }
}

/// (e) Minimum separation against time.
pub struct Separation<'a, 'b>(pub &'b RunData<'a>);

impl Figure for Separation<'_, '_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let t1 = *s.time_s.last().unwrap_or(&1.0);
        let sep = s.min_separation_m.as_deref().unwrap_or(&[]);
        let (_, hi) = extent(sep.iter().copied().chain([s.d_safe_m]));
        let top = headroom(0.0, hi * 1.05, 2, 500.0);
        let mut c = chart(root, &title(d, "(e) Minimum separation (11)")).build_cartesian_2d(0.0..t1, 0.0..top)?;
        c.configure_mesh()
            .x_desc("time t (s)")
            .y_desc("min over pairs δ_ih (m)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(TICK))
            .axis_desc_style(font(AXIS))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        if sep.is_empty() {
            c.draw_series(std::iter::once(Text::new(
                "one UAV: no pairs to separate",
                (0.3 * t1, 0.6 * hi),
                font(20).color(&BLACK.mix(0.7)),
            )))?;
        } else {
            c.draw_series(LineSeries::new(s.time_s.iter().copied().zip(sep.iter().copied()), BLACK.stroke_width(2)))?
                .label("min δ_ih over UAV pairs")
                .legend(line_glyph(BLACK.stroke_width(2)));
        }
        c.draw_series(DashedLineSeries::new([(0.0, s.d_safe_m), (t1, s.d_safe_m)], 10, 6, LIMIT.stroke_width(2)))?
            .label(format!("d_safe = {} m", s.d_safe_m))
            .legend(line_glyph(LIMIT.stroke_width(2)));
        legend(&mut c, SeriesLabelPosition::UpperRight)
    }
}
