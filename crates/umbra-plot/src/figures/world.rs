//! What the paper's figures do not show: obstacles and node tracks in the tracks figure, and
//! the outage probability of the outage criterion beside the SNR figure.

use super::run::RunData;
use crate::{DrawResult, Entry, Glyph, Panel, Pen, draw_line, font, node_color, node_pen, plot_chart, tick};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use umbra::Scenario;
use umbra::scenario::{Obstacle, Shape};

/// The obstacles' grey.
const GREY: RGBColor = RGBColor(0x70, 0x70, 0x70);
/// A moving obstacle's path (of its shape's reference point).
const PATH_PEN: Pen = Pen { color: GREY, dash: crate::Dash::Dashed { on: 3, off: 4 } };
/// The operating area's outline.
const AREA_PEN: Pen = Pen { color: RGBColor(0x00, 0x00, 0x00), dash: crate::Dash::Dashed { on: 14, off: 6 } };
/// A moving node's track.
fn track_pen(j: usize) -> Pen {
    Pen { color: node_color(j), dash: crate::Dash::Dashed { on: 7, off: 4 } }
}

/// The outline of an obstacle's footprint at offset (dx, dy).
fn outline(o: &Obstacle, dx: f64, dy: f64) -> Vec<(f64, f64)> {
    match &o.shape {
        Shape::Prism { footprint_m } => footprint_m.iter().map(|p| (p[0] + dx, p[1] + dy)).collect(),
        Shape::Cylinder { centre_m, radius_m } => (0..90)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 90.0;
                (centre_m[0] + dx + radius_m * a.cos(), centre_m[1] + dy + radius_m * a.sin())
            })
            .collect(),
    }
}

/// Every point the world figures draw (obstacles over the mission, node tracks), for the view's
/// extent.
pub fn world_points(d: &RunData<'_>) -> Vec<[f64; 2]> {
    let t1 = d.scenario.mission.total_steps() as f64 * d.scenario.mission.slot_s;
    let mut out: Vec<[f64; 2]> = d.series.node_positions_m.iter().flatten().map(|p| [p[0], p[1]]).collect();
    out.extend(d.scenario.operating_area.iter().flat_map(|a| a.footprint_m.iter().copied()));
    for o in &d.scenario.obstacles {
        for off in [o.offset_at(0.0), o.offset_at(t1)] {
            out.extend(outline(o, off[0], off[1]).into_iter().map(|(x, y)| [x, y]));
        }
    }
    out
}

/// The legend entries of the world drawn in the tracks figure.
pub fn world_entries(s: &Scenario) -> Vec<Entry> {
    let mut e = Vec::new();
    if let Some(a) = &s.operating_area {
        e.push(Entry::new(
            format!("operating area `{}`, z {}–{} m (keep-in)", a.name, a.z_min_m, a.z_max_m),
            Glyph::Line(AREA_PEN, 2),
        ));
    }
    if s.obstacles.iter().any(|o| o.track.is_none()) {
        e.push(Entry::new("obstacle or no-fly zone (footprint)", Glyph::Area(GREY.mix(0.3))));
    }
    if s.obstacles.iter().any(|o| o.track.is_some()) {
        e.push(Entry::new(
            "moving obstacle: at the start (thin), at the end (filled), its path",
            Glyph::Line(PATH_PEN, 2),
        ));
    }
    if s.nodes.iter().any(|n| n.track.is_some()) {
        e.push(Entry::new("node track (dashed, the node's colour; triangle at t = 0)", Glyph::Line(track_pen(0), 2)));
    }
    e
}

/// Draws the operating area's outline, then the obstacles (moving ones at the mission's start
/// and end, with their path).
pub fn draw_obstacles<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    d: &RunData<'_>,
) -> DrawResult<DB> {
    let s = d.scenario;
    if let Some(a) = &s.operating_area {
        let ring = a.footprint_m.iter().chain(a.footprint_m.first()).map(|p| (p[0], p[1]));
        draw_line(c, ring, AREA_PEN, 1.0, 2)?;
    }
    let t1 = s.mission.total_steps() as f64 * s.mission.slot_s;
    for o in &s.obstacles {
        let closed = |pts: Vec<(f64, f64)>| pts.iter().copied().chain(pts.first().copied()).collect::<Vec<_>>();
        match &o.track {
            None => {
                let pts = outline(o, 0.0, 0.0);
                c.draw_series(std::iter::once(Polygon::new(pts.clone(), GREY.mix(0.3).filled())))?;
                c.draw_series(std::iter::once(PathElement::new(closed(pts), GREY.stroke_width(2))))?;
            }
            Some(track) => {
                let (a, b) = (o.offset_at(0.0), o.offset_at(t1));
                c.draw_series(std::iter::once(PathElement::new(closed(outline(o, a[0], a[1])), GREY.stroke_width(1))))?;
                let end = outline(o, b[0], b[1]);
                c.draw_series(std::iter::once(Polygon::new(end.clone(), GREY.mix(0.3).filled())))?;
                c.draw_series(std::iter::once(PathElement::new(closed(end), GREY.stroke_width(2))))?;
                // The path of the footprint's first point (the centre of a cylinder).
                let (x0, y0) = outline(o, 0.0, 0.0)[0];
                let r = match &o.shape {
                    Shape::Cylinder { centre_m, .. } => (centre_m[0], centre_m[1]),
                    Shape::Prism { .. } => (x0, y0),
                };
                let path = track.polyline(0.0, t1);
                draw_line(c, path.iter().map(|p| (r.0 + p[0], r.1 + p[1])), PATH_PEN, 1.0, 2)?;
            }
        }
        let [dx, dy, _] = o.offset_at(t1);
        let b = o.footprint_box();
        c.draw_series(std::iter::once(
            EmptyElement::at((b[0] + dx, b[3] + dy)) + Text::new(o.name.clone(), (2, -16), font(13).color(&GREY)),
        ))?;
    }
    Ok(())
}

/// Draws each moving node's track and a small triangle where it ends.
pub fn draw_node_tracks<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    d: &RunData<'_>,
) -> DrawResult<DB> {
    for (j, n) in d.scenario.nodes.iter().enumerate() {
        if n.track.is_none() {
            continue;
        }
        let path = &d.series.node_positions_m[j];
        draw_line(c, path.iter().map(|p| (p[0], p[1])), track_pen(j), 1.0, 2)?;
        if let Some(&[x, y, _]) = path.last() {
            c.draw_series(std::iter::once(TriangleMarker::new((x, y), 6, node_color(j).filled())))?;
        }
    }
    Ok(())
}

/// (c′) The outage probability P(F_j < C) at each node against time (outage criterion only).
pub struct Outage<'a, 'b>(pub &'b RunData<'a>);

/// Probabilities below this are drawn at it.
const FLOOR: f64 = 1e-12;

impl Panel for Outage<'_, '_> {
    fn title(&self) -> String {
        format!("(c′) Outage probability P(F_j < C) under Rician fading — {}", self.0.scenario.name)
    }

    fn entries(&self) -> Vec<Entry> {
        let names: Vec<String> = self.0.scenario.nodes.iter().map(|q| q.name.clone()).collect();
        let mut e = crate::series_entries(&names, |j| format!("P(F < C) at {}", names[j]), node_pen);
        let eps = self.0.scenario.eavesdropping.criterion.outage_max().unwrap_or(0.0);
        e.push(Entry::new(
            format!("ε = {eps} (outage_max)"),
            Glyph::Line(Pen { color: crate::LIMIT, dash: crate::Dash::Dashed { on: 10, off: 6 } }, 2),
        ));
        e
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let t1 = *s.time_s.last().unwrap_or(&1.0);
        let eps = d.scenario.eavesdropping.criterion.outage_max().unwrap_or(0.05);
        let lg = |p: f64| p.max(FLOOR).log10();
        let empty = Vec::new();
        let outage = s.outage.as_ref().unwrap_or(&empty);
        let lo = outage.iter().flatten().map(|&p| lg(p)).fold(lg(eps), f64::min).floor() - 0.5;
        let mut c = plot_chart(area).build_cartesian_2d(0.0..t1, lo..0.2)?;
        c.configure_mesh()
            .x_desc("time t (s)")
            .y_desc("P(F_j < C), log scale")
            .x_label_formatter(&tick)
            .y_label_formatter(&|v| format!("1e{:.0}", v))
            .label_style(font(crate::TICK))
            .axis_desc_style(font(crate::AXIS))
            .light_line_style(BLACK.mix(0.05))
            .draw()?;
        for (j, p) in outage.iter().enumerate() {
            draw_line(&mut c, s.time_s.iter().copied().zip(p.iter().map(|&p| lg(p))), node_pen(j), 0.9, 2)?;
        }
        let limit = Pen { color: crate::LIMIT, dash: crate::Dash::Dashed { on: 10, off: 6 } };
        draw_line(&mut c, [(0.0, lg(eps)), (t1, lg(eps))], limit, 1.0, 2)
    }
}
