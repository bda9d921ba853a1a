//! Charts with the shared look, and drawing helpers on them.

use crate::colour::{Dash, Pen};
use crate::render::DrawResult;
use crate::text::title_font;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A chart with the shared look: title, margins, label areas.
pub fn chart<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>, title: &str) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.caption(title, title_font()).margin(14).margin_right(26).x_label_area_size(52).y_label_area_size(78);
    b
}

/// A chart on a plot area split off by [`split_legend`](crate::split_legend): the shared margins and label areas,
/// no caption (the title spans the whole figure).
pub fn plot_chart<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(PLOT_MARGIN)
        .margin_right(PLOT_MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    b
}

/// Margins and label areas of [`plot_chart`], px.
pub const PLOT_MARGIN: u32 = 14;
/// Right margin of [`plot_chart`] (the legend panel has its own padding), px.
pub const PLOT_MARGIN_RIGHT: u32 = 18;
/// Height of the x-axis label area, px.
pub const X_LABEL_AREA: u32 = 52;
/// Width of the y-axis label area, px.
pub const Y_LABEL_AREA: u32 = 78;

/// Draws a line of `pen`, `width` px wide, at opacity `alpha`, through `points`.
pub fn draw_line<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: impl IntoIterator<Item = (f64, f64)>,
    pen: Pen,
    alpha: f64,
    width: u32,
) -> DrawResult<DB> {
    let style = pen.color.mix(alpha).stroke_width(width);
    // Consecutive points on the same pixel are dropped: the bitmap backend's wide lines give
    // a zero-length segment no direction and draw it as a spike.
    let mut last = None;
    let mut points: Vec<(f64, f64)> = points
        .into_iter()
        .filter(|p| {
            let px = c.backend_coord(p);
            let keep = last != Some(px);
            last = Some(px);
            keep
        })
        .collect();
    if points.len() == 1 {
        points.push(points[0]);
    }
    match pen.dash {
        Dash::Solid => c.draw_series(LineSeries::new(points, style))?,
        Dash::Dashed { on, off } => c.draw_series(DashedLineSeries::new(points, on, off, style))?,
    };
    Ok(())
}

/// A vertical error bar with caps at x: from lo to hi.
pub fn error_bar(x: f64, lo: f64, hi: f64, cap: f64, style: ShapeStyle) -> Vec<PathElement<(f64, f64)>> {
    vec![
        PathElement::new(vec![(x, lo), (x, hi)], style),
        PathElement::new(vec![(x - cap, lo), (x + cap, lo)], style),
        PathElement::new(vec![(x - cap, hi), (x + cap, hi)], style),
    ]
}
