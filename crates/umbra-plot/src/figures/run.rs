//! The figures of one run: the paper's four panels (Figs. 5–10) and the separation; the
//! between-slot panels are in [`super::between`].
//!
//! Every figure keeps its legend in a panel beside the plot ([`Panel`]), so any team size
//! leaves the data uncovered; see docs/report.md.

use crate::{
    AXIS, DrawResult, Entry, Glyph, Keep, LIMIT, LabelBox, LabelRequest, PLOT_MARGIN, PLOT_MARGIN_RIGHT, Panel, Pen,
    TICK, X_LABEL_AREA, Y_LABEL_AREA, decimate, draw_line, ecdf, extent, font, node_color, node_pen, padded,
    place_labels, plot_chart, series_entries, text_width, tick, uav_color, uav_pen,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use umbra::Scenario;
use umbra::evaluate::series::{LoneUavRegion, Series, max_threshold_db};
use umbra::mission::MissionRecord;

/// Teams larger than this get, in the tracks figure, each UAV's name at its start, in the
/// disguise CDF a pooled curve and in the tracking error the maximum over UAVs: with this many
/// colours the legend alone is hard to match.
pub const LARGE_TEAM: usize = 10;

/// Width of the latitude axis on the right of the tracks figure (with an origin), px.
const GEO_LABEL_AREA: u32 = 96;

/// Points per line of a between-slot figure ([`decimate`]): about one per pixel column.
pub(super) const FINE_BUCKETS: usize = 760;

/// Most fine samples (UAVs × instants) the between-slot figures of an ideal run compute.
pub const MAX_FIGURE_SAMPLES: usize = 2_000_000;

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
    /// The transit towards a target formation, when the planner flew one.
    pub transit: Option<Transit>,
}

/// A transit (`rrt`'s ingress): where it flew to and when.
#[derive(Clone, Debug, PartialEq)]
pub struct Transit {
    /// UAV i's target circle.
    pub targets: Vec<umbra::model::loiter::Loiter>,
    /// The steps flown in transit intervals (the slots of every `ingress` interval).
    pub steps: Vec<std::ops::RangeInclusive<usize>>,
}

impl Transit {
    /// The transit of a mission, from its interval records; `None` when it flew none.
    pub fn of(record: &MissionRecord, slots: usize) -> Option<Self> {
        let targets = record.intervals.iter().rev().find_map(|i| i.ingress.as_ref())?.targets.clone();
        let steps = record
            .intervals
            .iter()
            .enumerate()
            .filter(|(_, i)| matches!(i.status, umbra::PlanStatus::Ingress { .. }))
            .map(|(k, _)| k * slots..=(k + 1) * slots)
            .collect();
        Some(Self { targets, steps })
    }
}

impl<'a> RunData<'a> {
    /// Computes the per-step figures and the lone-UAV region.
    pub fn new(scenario: &'a Scenario, series: Series) -> Self {
        let mut region = LoneUavRegion::new(scenario, series.mean_altitude_m(), max_threshold_db(scenario));
        // Around moving nodes the region moves too: it is not drawn.
        if scenario.nodes.iter().any(|n| n.track.is_some()) {
            region.discs.iter_mut().for_each(|d| *d = None);
        }
        let region_polygon = region.boundary(180);
        Self { scenario, series, region, region_polygon, transit: None }
    }

    /// With the transit `record` flew, if any.
    pub fn with_transit(mut self, record: &MissionRecord) -> Self {
        self.transit = Transit::of(record, self.scenario.mission.slots);
        self
    }

    /// The caption's sentence about the lone-UAV region.
    pub fn region_note(&self) -> String {
        let r = &self.region;
        if self.scenario.nodes.iter().any(|n| n.track.is_some()) {
            return "The nodes move (dashed tracks, triangles where they start and end), so the region where one UAV alone meets (10) moves with them and is not drawn.".into();
        }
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

    fn uav_names(&self) -> Vec<String> {
        self.scenario.uavs.iter().map(|u| u.name.clone()).collect()
    }
}

pub(super) fn title(scenario: &Scenario, what: &str) -> String {
    format!("{what} — {}", scenario.name)
}

/// The plot area's size in pixels inside the axes of [`plot_chart`] on `area`.
pub(super) fn plot_px<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> (f64, f64) {
    let (w, h) = area.dim_in_pixel();
    (
        f64::from(w.saturating_sub(Y_LABEL_AREA + PLOT_MARGIN + PLOT_MARGIN_RIGHT).max(1)),
        f64::from(h.saturating_sub(X_LABEL_AREA + 2 * PLOT_MARGIN).max(1)),
    )
}

/// The mesh with the shared look.
pub(super) fn mesh<DB: DrawingBackend>(
    c: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    x_desc: &str,
    y_desc: &str,
    y_fmt: &dyn Fn(&f64) -> String,
) -> DrawResult<DB> {
    c.configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(y_fmt)
        .label_style(font(TICK))
        .axis_desc_style(font(AXIS))
        .light_line_style(BLACK.mix(0.05))
        .draw()
}

/// The threshold C over `time_s` (following its schedule) as a step line.
pub(super) fn threshold_steps(time_s: &[f64], threshold_db: &[f64], half_step_s: f64) -> Vec<(f64, f64)> {
    let mut steps = Vec::new();
    for (k, (&t, &cdb)) in time_s.iter().zip(threshold_db).enumerate() {
        if k > 0 && cdb != threshold_db[k - 1] {
            steps.push((t - half_step_s, threshold_db[k - 1]));
            steps.push((t - half_step_s, cdb));
        }
        if k == 0 || k == time_s.len() - 1 {
            steps.push((t, cdb));
        }
    }
    steps
}

pub(super) const SOLID_BLACK: Pen = Pen { color: RGBColor(0, 0, 0), dash: crate::Dash::Solid };
pub(super) const LIMIT_PEN: Pen = Pen { color: LIMIT, dash: crate::Dash::Dashed { on: 10, off: 6 } };
/// The transit's band beneath the tracks.
pub(super) const TRANSIT_PEN: Pen = Pen { color: RGBColor(0xd9, 0xd9, 0xd9), dash: crate::Dash::Solid };

/// (a) Horizontal tracks.
pub struct Tracks<'a, 'b>(pub &'b RunData<'a>);

impl Panel for Tracks<'_, '_> {
    fn height(&self) -> u32 {
        900
    }

    fn base_width(&self) -> u32 {
        900
    }

    fn title(&self) -> String {
        title(self.0.scenario, "(a) Horizontal movement")
    }

    fn entries(&self) -> Vec<Entry> {
        let d = self.0;
        let mut e = Vec::new();
        match &d.region_polygon {
            Some(_) => e.push(Entry::new(
                format!(
                    "lone UAV meets (10) for all nodes (z\u{a0}=\u{a0}{:.0}\u{a0}m, C\u{a0}=\u{a0}{}\u{a0}dB)",
                    d.region.altitude_m, d.region.threshold_db
                ),
                Glyph::Area(RGBColor(0x2c, 0xa0, 0x2c).mix(0.28)),
            )),
            None if d.region.discs.iter().any(Option::is_some) => e.push(Entry::new(
                format!(
                    "lone range of each node, dashed in its colour (z\u{a0}=\u{a0}{:.0}\u{a0}m, C\u{a0}=\u{a0}{}\u{a0}dB): no common region",
                    d.region.altitude_m, d.region.threshold_db
                ),
                Glyph::Line(
                    Pen { color: RGBColor(0x60, 0x60, 0x60), dash: crate::Dash::Dashed { on: 6, off: 6 } },
                    1,
                ),
            )),
            None => {}
        }
        let names = d.uav_names();
        e.extend(series_entries(&names, |i| names[i].clone(), uav_pen));
        e.push(Entry::new("start (square), end (dot)", Glyph::StartEnd));
        if d.transit.is_some() {
            e.push(Entry::new("transit to the target formation (ingress)", Glyph::Line(TRANSIT_PEN, 8)));
            e.push(Entry::new("target circle (dashed, the UAV's colour)", Glyph::Line(LIMIT_PEN, 2)));
        }
        if !d.scenario.nodes.is_empty() {
            e.push(Entry::new("ground node", Glyph::Triangle));
        }
        e.extend(super::world::world_entries(d.scenario));
        e
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let xs = s.positions_m.iter().flatten().map(|p| p[0]).chain(d.scenario.nodes.iter().map(|n| n.position_m[0]));
        let ys = s.positions_m.iter().flatten().map(|p| p[1]).chain(d.scenario.nodes.iter().map(|n| n.position_m[1]));
        // With no common region, each node's lone-range circle is drawn: keep them in view.
        let circles: Vec<[f64; 2]> = match d.region_polygon {
            Some(_) => Vec::new(),
            None => d.region.discs.iter().flatten().flat_map(|&([x, y], r)| [[x - r, y - r], [x + r, y + r]]).collect(),
        };
        let targets: Vec<[f64; 2]> = d
            .transit
            .iter()
            .flat_map(|t| &t.targets)
            .flat_map(|c| {
                [
                    [c.centre[0] - c.radius_m, c.centre[1] - c.radius_m],
                    [c.centre[0] + c.radius_m, c.centre[1] + c.radius_m],
                ]
            })
            .collect();
        let world = super::world::world_points(d);
        let extra = || d.region_polygon.iter().flatten().chain(&circles).chain(&targets).chain(&world);
        let (x0, x1) = extent(xs.chain(extra().map(|p| p[0])));
        let (y0, y1) = extent(ys.chain(extra().map(|p| p[1])));
        // With an [origin], the top and right axes give longitude and latitude.
        let frame = d.scenario.origin.map(umbra::model::geodetic::EnuFrame::new);
        let (geo_w, geo_h) = if frame.is_some() { (GEO_LABEL_AREA, X_LABEL_AREA) } else { (0, 0) };
        // Equal scales on both axes: widen the narrower range to the plot area's aspect.
        let (pw, ph) = plot_px(area);
        let (pw, ph) = ((pw - f64::from(geo_w)).max(1.0), (ph - f64::from(geo_h)).max(1.0));
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (mut sx, mut sy) = ((x1 - x0).max(100.0) * 1.08, (y1 - y0).max(100.0) * 1.08);
        if sx / pw > sy / ph {
            sy = sx * ph / pw;
        } else {
            sx = sy * pw / ph;
        }
        let mut builder = plot_chart(area);
        if frame.is_some() {
            builder.top_x_label_area_size(geo_h).right_y_label_area_size(geo_w);
        }
        let (xr, yr) = ((cx - sx / 2.0)..(cx + sx / 2.0), (cy - sy / 2.0)..(cy + sy / 2.0));
        // Longitude along the line y = centre, latitude along x = centre: over a mission area
        // both are linear in x and y to far better than a tick label shows. (The secondary
        // coordinates take the top and right label areas; without an origin there are none.)
        let (lon_r, lat_r) = match frame {
            Some(f) => {
                let lon = |x: f64| f.to_geodetic(&[x, cy, 0.0]).longitude_deg;
                let lat = |y: f64| f.to_geodetic(&[cx, y, 0.0]).latitude_deg;
                (lon(xr.start)..lon(xr.end), lat(yr.start)..lat(yr.end))
            }
            None => (xr.clone(), yr.clone()),
        };
        let mut c = builder.build_cartesian_2d(xr, yr)?.set_secondary_coord(lon_r, lat_r);
        let (x_desc, y_desc) = if frame.is_some() { ("x east (m)", "y north (m)") } else { ("x (m)", "y (m)") };
        mesh(&mut c, x_desc, y_desc, &tick)?;
        let green = RGBColor(0x2c, 0xa0, 0x2c);
        match &d.region_polygon {
            Some(poly) => {
                let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p[0], p[1])).collect();
                let outline: Vec<(f64, f64)> = pts.iter().copied().chain(pts.first().copied()).collect();
                c.draw_series(std::iter::once(PathElement::new(outline, green.stroke_width(1))))?;
                c.draw_series(std::iter::once(Polygon::new(pts, green.mix(0.28).filled())))?;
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
                        c.draw_series(DashedLineSeries::new(pts, 6, 6, node_color(j).mix(0.6).stroke_width(1)))?;
                    }
                }
            }
        }
        super::world::draw_obstacles(&mut c, d)?;
        super::world::draw_node_tracks(&mut c, d)?;
        if let Some(tr) = &d.transit {
            // The transit's part of every track, as a wide pale band beneath it.
            for path in &s.positions_m {
                for r in &tr.steps {
                    let part = path[*r.start()..=(*r.end()).min(path.len() - 1)].iter().map(|p| (p[0], p[1]));
                    draw_line(&mut c, part, TRANSIT_PEN, 1.0, 8)?;
                }
            }
            for (i, t) in tr.targets.iter().enumerate() {
                let pts: Vec<(f64, f64)> = (0..=90)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / 90.0;
                        (t.centre[0] + t.radius_m * a.cos(), t.centre[1] + t.radius_m * a.sin())
                    })
                    .collect();
                c.draw_series(DashedLineSeries::new(pts, 5, 4, uav_color(i).stroke_width(2)))?;
            }
        }
        for (i, path) in s.positions_m.iter().enumerate() {
            draw_line(&mut c, path.iter().map(|p| (p[0], p[1])), uav_pen(i), 1.0, 2)?;
        }
        // Markers above every track, so no track hides another's start.
        let large = d.scenario.uavs.len() > LARGE_TEAM;
        for (i, path) in s.positions_m.iter().enumerate() {
            let col = uav_color(i);
            let [sx, sy, _] = path[0];
            let (outer, inner) = if large { (5, 3) } else { (6, 4) };
            c.draw_series(std::iter::once(
                EmptyElement::at((sx, sy))
                    + Rectangle::new([(-outer, -outer), (outer, outer)], BLACK.filled())
                    + Rectangle::new([(-inner, -inner), (inner, inner)], col.filled()),
            ))?;
            if let Some(&[ex, ey, _]) = path.last() {
                c.draw_series(std::iter::once(Circle::new((ex, ey), if large { 3 } else { 4 }, col.filled())))?;
            }
        }
        for (j, n) in d.scenario.nodes.iter().enumerate() {
            let [qx, qy, _] = n.position_m;
            c.draw_series(std::iter::once(TriangleMarker::new((qx, qy), 10, node_color(j).filled())))?;
        }
        // The names: every node's, and in a large team each UAV's beside its start (colours
        // alone cannot tell fifty UAVs apart), placed so that no name covers another.
        let nodes: Vec<Name> = d
            .scenario
            .nodes
            .iter()
            .enumerate()
            .map(|(j, n)| Name::new(&n.name, (n.position_m[0], n.position_m[1]), node_color(j).to_rgba()))
            .collect();
        let uavs: Vec<Name> = if large {
            s.positions_m
                .iter()
                .zip(&d.scenario.uavs)
                .enumerate()
                .map(|(i, (path, u))| Name::new(&u.name, (path[0][0], path[0][1]), uav_color(i).mix(0.95)))
                .collect()
        } else {
            Vec::new()
        };
        fn anchors(names: &[Name], px: impl Fn(&(f64, f64)) -> (i32, i32)) -> Vec<(&str, (i32, i32))> {
            names.iter().map(|n| (n.text.as_str(), px(&n.at))).collect()
        }
        let (px_x, px_y) = c.plotting_area().get_pixel_range();
        let bounds = LabelBox { x: px_x.start, y: px_y.start, w: px_x.end - px_x.start, h: px_y.end - px_y.start };
        let (node_px, uav_px) = (anchors(&nodes, |p| c.backend_coord(p)), anchors(&uavs, |p| c.backend_coord(p)));
        let boxes = place_names(&node_px, &uav_px, bounds);
        let all = nodes.iter().map(|n| (n, NODE_NAME_PX)).chain(uavs.iter().map(|u| (u, UAV_NAME_PX)));
        let anchored = node_px.iter().chain(&uav_px).map(|a| a.1);
        for (((name, px), (ax, ay)), b) in all.zip(anchored).zip(&boxes) {
            c.draw_series(std::iter::once(
                EmptyElement::at(name.at)
                    + Text::new(name.text.clone(), (b.x - ax, b.y - ay), font(px).color(&name.color)),
            ))?;
        }
        if frame.is_some() {
            c.configure_secondary_axes()
                .x_desc("longitude (° E, WGS84)")
                .y_desc("latitude (° N, WGS84)")
                .x_label_formatter(&|v| format!("{v:.4}"))
                .y_label_formatter(&|v| format!("{v:.4}"))
                .label_style(font(TICK))
                .axis_desc_style(font(AXIS))
                .draw()?;
        }
        Ok(())
    }
}

/// Sizes of the names on the tracks figure, px.
const NODE_NAME_PX: u32 = 16;
/// See [`NODE_NAME_PX`].
const UAV_NAME_PX: u32 = 11;

/// A name to write beside a point of the tracks figure.
struct Name {
    text: String,
    /// The point, m.
    at: (f64, f64),
    color: RGBAColor,
}

impl Name {
    fn new(text: &str, at: (f64, f64), color: RGBAColor) -> Self {
        Self { text: text.to_string(), at, color }
    }
}

/// The boxes of the nodes' names, then of the UAVs', each given as (name, point in px), placed
/// by [`place_labels`] within `bounds` (the plot area, px): the nodes' first, no name over
/// another, and off the node triangles and start squares where there is room.
fn place_names(nodes: &[(&str, (i32, i32))], uavs: &[(&str, (i32, i32))], bounds: LabelBox) -> Vec<LabelBox> {
    let height = |px: u32| (f64::from(px) * 1.2).ceil() as i32;
    let request = |&(name, anchor): &(&str, (i32, i32)), px: u32| LabelRequest {
        anchor,
        size: (text_width(name, px) as i32, height(px)),
    };
    let requests: Vec<LabelRequest> =
        nodes.iter().map(|n| request(n, NODE_NAME_PX)).chain(uavs.iter().map(|u| request(u, UAV_NAME_PX))).collect();
    // A node's triangle (10 px from its centre to a corner) and a start's square.
    let markers: Vec<LabelBox> = nodes
        .iter()
        .map(|&(_, (x, y))| LabelBox::around(x, y, 20, 20))
        .chain(uavs.iter().map(|&(_, (x, y))| LabelBox::around(x, y, 12, 12)))
        .collect();
    place_labels(&requests, &markers, Some(bounds), 6)
}

/// (b) Altitude against time.
pub struct Altitude<'a, 'b>(pub &'b RunData<'a>);

impl Panel for Altitude<'_, '_> {
    fn title(&self) -> String {
        title(self.0.scenario, "(b) Altitude")
    }

    fn entries(&self) -> Vec<Entry> {
        let a = self.0.scenario.airspace;
        let mut e =
            vec![Entry::new(format!("airspace band {}–{} m", a.z_min_m, a.z_max_m), Glyph::Area(BLUE.mix(0.12)))];
        let names = self.0.uav_names();
        e.extend(series_entries(&names, |i| names[i].clone(), uav_pen));
        e
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let a = d.scenario.airspace;
        let t1 = *s.time_s.last().unwrap_or(&1.0);
        let pad = 0.05 * (a.z_max_m - a.z_min_m);
        let mut c = plot_chart(area).build_cartesian_2d(0.0..t1, (a.z_min_m - pad)..(a.z_max_m + pad))?;
        mesh(&mut c, "time t (s)", "altitude z (m)", &tick)?;
        c.draw_series(std::iter::once(Rectangle::new([(0.0, a.z_min_m), (t1, a.z_max_m)], BLUE.mix(0.06).filled())))?;
        for z in [a.z_min_m, a.z_max_m] {
            c.draw_series(DashedLineSeries::new([(0.0, z), (t1, z)], 8, 5, BLACK.mix(0.6).stroke_width(1)))?;
        }
        for (i, path) in s.positions_m.iter().enumerate() {
            draw_line(&mut c, s.time_s.iter().zip(path).map(|(&t, p)| (t, p[2])), uav_pen(i), 1.0, 2)?;
        }
        Ok(())
    }
}

/// (c) F_j against time.
pub struct Snr<'a, 'b>(pub &'b RunData<'a>);

pub(super) fn snr_entries(scenario: &Scenario) -> Vec<Entry> {
    let names: Vec<String> = scenario.nodes.iter().map(|q| q.name.clone()).collect();
    let mut e = series_entries(&names, |j| format!("F at {}", names[j]), node_pen);
    e.push(Entry::new("min over nodes", Glyph::Line(SOLID_BLACK, 3)));
    e.push(Entry::new("threshold C (10)", Glyph::Line(LIMIT_PEN, 2)));
    e
}

impl Panel for Snr<'_, '_> {
    fn title(&self) -> String {
        title(self.0.scenario, "(c) Eavesdropping SNR F_j (3)")
    }

    fn entries(&self) -> Vec<Entry> {
        snr_entries(self.0.scenario)
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let d = self.0;
        let s = &d.series;
        let t1 = *s.time_s.last().unwrap_or(&1.0);
        let (lo, hi) = extent(s.snr_db.iter().flatten().copied().chain(s.threshold_db.iter().copied()));
        let mut c = plot_chart(area).build_cartesian_2d(0.0..t1, padded(lo, hi, 0.05))?;
        mesh(&mut c, "time t (s)", "F_j (dB)", &tick)?;
        for (j, snr) in s.snr_db.iter().enumerate() {
            draw_line(&mut c, s.time_s.iter().copied().zip(snr.iter().copied()), node_pen(j), 0.8, 2)?;
        }
        draw_line(&mut c, s.time_s.iter().copied().zip(s.min_snr_db()), SOLID_BLACK, 1.0, 3)?;
        let steps = threshold_steps(&s.time_s, &s.threshold_db, d.scenario.mission.slot_s / 2.0);
        draw_line(&mut c, steps, LIMIT_PEN, 1.0, 2)
    }
}

/// (d) CDF of the disguise metric (7) per UAV.
pub struct DisguiseCdf<'a, 'b>(pub &'b RunData<'a>);

impl DisguiseCdf<'_, '_> {
    fn sorted(&self) -> Vec<Vec<f64>> {
        (0..self.0.scenario.uavs.len()).map(|i| self.0.series.disguise_sorted(i)).collect()
    }
}

pub(super) fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

pub(super) fn pooled(sorted: &[Vec<f64>]) -> Vec<f64> {
    let mut all: Vec<f64> = sorted.iter().flatten().copied().collect();
    all.sort_by(f64::total_cmp);
    all
}

impl Panel for DisguiseCdf<'_, '_> {
    fn title(&self) -> String {
        title(self.0.scenario, "(d) CDF of disguise g_ij (7)")
    }

    fn entries(&self) -> Vec<Entry> {
        let sorted = self.sorted();
        let names = self.0.uav_names();
        let mut e = series_entries(&names, |i| format!("{} (mean {:.2})", names[i], mean(&sorted[i])), uav_pen);
        if names.len() > LARGE_TEAM {
            e.push(Entry::new(format!("all UAVs (mean {:.2})", mean(&pooled(&sorted))), Glyph::Line(SOLID_BLACK, 3)));
        }
        e
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let sorted = self.sorted();
        let (lo, hi) = extent(sorted.iter().flatten().copied());
        // A CDF runs from 0 to 1: the axis shows exactly that.
        let mut c = plot_chart(area).build_cartesian_2d(padded(lo.min(0.0), hi, 0.02), 0.0..1.0)?;
        mesh(
            &mut c,
            "g_ij = (η·|Δα| + |Δd|)/τ (m/s; angle term weighted by η)",
            "CDF (share of steps × nodes)",
            &tick,
        )?;
        for (i, v) in sorted.iter().enumerate() {
            draw_line(&mut c, ecdf(v, 600), uav_pen(i), 1.0, 2)?;
        }
        if sorted.len() > LARGE_TEAM {
            draw_line(&mut c, ecdf(&pooled(&sorted), 600), SOLID_BLACK, 1.0, 3)?;
        }
        Ok(())
    }
}

/// (e) Minimum separation against time.
pub struct Separation<'a, 'b>(pub &'b RunData<'a>);

pub(super) fn separation_entries(d_safe_m: f64, lone: bool, what: &str) -> Vec<Entry> {
    let mut e = Vec::new();
    if !lone {
        e.push(Entry::new(what, Glyph::Line(SOLID_BLACK, 2)));
    }
    e.push(Entry::new(format!("d_safe = {d_safe_m} m"), Glyph::Line(LIMIT_PEN, 2)));
    e
}

/// A separation plot: `sep` against `time_s` (empty for a lone UAV) with d_safe.
pub(super) fn plot_separation<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    time_s: &[f64],
    sep: &[f64],
    d_safe_m: f64,
    y_desc: &str,
) -> DrawResult<DB> {
    let t1 = *time_s.last().unwrap_or(&1.0);
    let (_, hi) = extent(sep.iter().copied().chain([d_safe_m]));
    let mut c = plot_chart(area).build_cartesian_2d(0.0..t1, 0.0..hi * 1.05)?;
    mesh(&mut c, "time t (s)", y_desc, &tick)?;
    if sep.is_empty() {
        c.draw_series(std::iter::once(Text::new(
            "one UAV: no pairs to separate",
            (0.3 * t1, 0.6 * hi),
            font(20).color(&BLACK.mix(0.7)),
        )))?;
    } else {
        draw_line(&mut c, decimate(time_s, sep, FINE_BUCKETS, Keep::Lowest), SOLID_BLACK, 1.0, 2)?;
    }
    draw_line(&mut c, [(0.0, d_safe_m), (t1, d_safe_m)], LIMIT_PEN, 1.0, 2)
}

impl Panel for Separation<'_, '_> {
    fn title(&self) -> String {
        title(self.0.scenario, "(e) Minimum separation (11)")
    }

    fn entries(&self) -> Vec<Entry> {
        let s = &self.0.series;
        separation_entries(s.d_safe_m, s.min_separation_m.is_none(), "min δ_ih over UAV pairs")
    }

    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let s = &self.0.series;
        let sep = s.min_separation_m.as_deref().unwrap_or(&[]);
        plot_separation(area, &s.time_s, sep, s.d_safe_m, "min over pairs δ_ih (m)")
    }
}
pub use super::between::{FineData, SeparationBetween, SnrBetween, TrackingError};

#[cfg(test)]
mod tests {
    use super::*;

    /// The tracks figure's names for `umbra generate --uavs 30 --nodes 20` (Case 5 extended):
    /// the nodes and the UAVs' starts drawn at equal scales on an 800 px square plot, as the
    /// figure draws them.
    #[test]
    fn names_of_thirty_uavs_and_twenty_nodes_do_not_overlap() {
        let case5 = Scenario::from_toml_str(umbra::scenarios::CASE5).unwrap();
        let s = umbra::experiment::generate::variant(&case5, Some(30), Some(20)).unwrap();
        let points: Vec<(f64, f64)> = s
            .nodes
            .iter()
            .map(|n| (n.position_m[0], n.position_m[1]))
            .chain(s.uavs.iter().map(|u| (u.start.position_m[0], u.start.position_m[1])))
            .collect();
        let (x0, x1) = extent(points.iter().map(|p| p.0));
        let (y0, y1) = extent(points.iter().map(|p| p.1));
        let (plot_px, span) = (800.0, (x1 - x0).max(y1 - y0) * 1.08);
        let px = |p: &(f64, f64)| -> (i32, i32) {
            let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
            let x = (p.0 - cx) / span * plot_px + plot_px / 2.0;
            let y = plot_px / 2.0 - (p.1 - cy) / span * plot_px;
            (x.round() as i32, y.round() as i32)
        };
        let nodes: Vec<(&str, (i32, i32))> =
            s.nodes.iter().zip(&points).map(|(n, p)| (n.name.as_str(), px(p))).collect();
        let uavs: Vec<(&str, (i32, i32))> =
            s.uavs.iter().zip(&points[s.nodes.len()..]).map(|(u, p)| (u.name.as_str(), px(p))).collect();
        assert_eq!((nodes.len(), uavs.len()), (20, 30));
        let bounds = LabelBox { x: 0, y: 0, w: plot_px as i32, h: plot_px as i32 };
        let boxes = place_names(&nodes, &uavs, bounds);
        // The names at fixed offsets (a node's 10 px right and 6 px down, a UAV's 6 px right
        // and 14 px up) would overlap here.
        let fixed: Vec<LabelBox> = nodes
            .iter()
            .map(|&(n, (x, y))| LabelBox { x: x + 10, y: y + 6, w: text_width(n, NODE_NAME_PX) as i32, h: 19 })
            .chain(uavs.iter().map(|&(n, (x, y))| LabelBox {
                x: x + 6,
                y: y - 14,
                w: text_width(n, UAV_NAME_PX) as i32,
                h: 14,
            }))
            .collect();
        assert!(fixed.iter().enumerate().any(|(i, a)| fixed[i + 1..].iter().any(|b| a.intersects(b))));
        assert_eq!(boxes.len(), 50);
        for (i, a) in boxes.iter().enumerate() {
            for (j, b) in boxes.iter().enumerate().skip(i + 1) {
                assert!(!a.intersects(b), "the names {i} {a:?} and {j} {b:?} overlap");
            }
        }
        assert_eq!(boxes, place_names(&nodes, &uavs, bounds));
    }

    /// The tracks figure's legend names the shaded lone-UAV region when it is drawn, and the
    /// dashed lone-range circles when there is no common region.
    #[test]
    fn the_lone_uav_region_and_lone_ranges_have_legend_entries() {
        let tracks = |s: &Scenario| -> (Vec<Entry>, String) {
            // Every UAV held at its start for the whole mission.
            let steps = s.mission.intervals * s.mission.slots + 1;
            let states = s.uavs.iter().map(|u| vec![u.start; steps]).collect();
            let series = Series::new(s, &umbra::mission::Trajectory { states }).unwrap();
            let d = RunData::new(s, series);
            let svg = crate::render("tracks", "", &crate::Legended(Tracks(&d))).unwrap().svg;
            (Tracks(&d).entries(), svg)
        };
        let case5 = Scenario::from_toml_str(umbra::scenarios::CASE5).unwrap();
        let (e, svg) = tracks(&case5);
        assert!(matches!(e[0].glyph, Glyph::Area(_)) && e[0].label.starts_with("lone UAV meets (10)"), "{e:?}");
        assert!(svg.contains("lone UAV meets (10)"));
        let far = umbra::experiment::generate::variant(&case5, Some(30), Some(20)).unwrap();
        let (e, svg) = tracks(&far);
        assert!(matches!(e[0].glyph, Glyph::Line(..)) && e[0].label.starts_with("lone range of each node"), "{e:?}");
        assert!(svg.contains("lone range of each node"));
    }
}
