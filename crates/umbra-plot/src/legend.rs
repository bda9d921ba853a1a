//! Legends: the side panel beside a plot ([`SideLegend`], drawn through [`Panel`] and
//! [`Legended`]) and the legend box inside a chart ([`legend`]).

use crate::chart::PLOT_MARGIN;
use crate::colour::{Dash, Pen};
use crate::render::{DrawResult, Figure};
use crate::text::{LEGEND, font, text_width, title_font, wrap};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A figure whose legend sits in a panel to the right of the plot ([`SideLegend`]), so that no
/// legend covers data or forces headroom: draw it through [`Legended`].
pub trait Panel {
    /// Height, px.
    fn height(&self) -> u32 {
        620
    }
    /// Width without the legend's panel, px.
    fn base_width(&self) -> u32 {
        880
    }
    /// The title, across the top of the figure.
    fn title(&self) -> String;
    /// The legend's entries, in order.
    fn entries(&self) -> Vec<Entry>;
    /// Draws the plot (axes and data) on its area.
    fn plot<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// A [`Panel`] as a [`Figure`]: as wide as its plot plus its legend's panel.
pub struct Legended<P>(pub P);

impl<P: Panel> Legended<P> {
    fn legend(&self) -> SideLegend {
        SideLegend::new(&self.0.entries(), self.0.height())
    }
}

impl<P: Panel> Figure for Legended<P> {
    fn size(&self) -> (u32, u32) {
        (self.0.base_width() + self.legend().width(), self.0.height())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let legend = self.legend();
        let (plot, side) = split_legend(root, &self.0.title(), &legend)?;
        self.0.plot(&plot)?;
        legend.draw(&side)
    }
}

/// The legend box's look.
pub fn legend<'a, DB: DrawingBackend + 'a, X: Ranged + 'a, Y: Ranged + 'a>(
    c: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pos: SeriesLabelPosition,
) -> DrawResult<DB> {
    c.configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.88))
        .border_style(BLACK.mix(0.5))
        .label_font(font(LEGEND))
        .margin(10)
        .draw()
}

/// Height of the title band of [`split_legend`], px (the title's line and its padding).
pub const TITLE_BAND: u32 = 42;

/// Draws `title` across the top of `root` and splits what is left into the plot area and the
/// legend's panel on the right, as wide as `legend` needs.
#[allow(clippy::type_complexity)]
pub fn split_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &SideLegend,
) -> Result<(DrawingArea<DB, Shift>, DrawingArea<DB, Shift>), DrawingAreaErrorKind<DB::ErrorType>> {
    let body = root.margin(8, 0, 0, 0).titled(title, title_font())?;
    let (w, _) = body.dim_in_pixel();
    Ok(body.split_horizontally(w.saturating_sub(legend.width())))
}

/// A legend entry's symbol.
#[derive(Clone, Debug, PartialEq)]
pub enum Glyph {
    /// A line of a pen, `width` px wide.
    Line(Pen, u32),
    /// A filled area.
    Area(RGBAColor),
    /// The start square and the end dot of a track.
    StartEnd,
    /// A ground node's triangle.
    Triangle,
    /// A strip of colours: a group of series, one colour each, listed as one entry.
    Ramp(Vec<RGBColor>),
    /// A line of a pen, 2 px wide, through a circle of its colour: filled (a measured series)
    /// or hollow (reference values).
    Marker(Pen, bool),
}

/// One legend entry: a symbol and its label (wrapped to the panel when long).
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The text.
    pub label: String,
    /// The symbol.
    pub glyph: Glyph,
}

impl Entry {
    /// An entry.
    pub fn new(label: impl Into<String>, glyph: Glyph) -> Self {
        Self { label: label.into(), glyph }
    }
}

/// Teams larger than this are listed in a legend as one entry (a colour strip), not one
/// entry per UAV.
pub const MAX_LISTED: usize = 60;

/// One entry per series, or, for more than [`MAX_LISTED`], a single "first–last" entry with
/// a strip of their colours.
pub fn series_entries(names: &[String], label: impl Fn(usize) -> String, pen: impl Fn(usize) -> Pen) -> Vec<Entry> {
    if names.len() <= MAX_LISTED {
        return (0..names.len()).map(|i| Entry::new(label(i), Glyph::Line(pen(i), 3))).collect();
    }
    let first = names.first().map_or("", String::as_str);
    let last = names.last().map_or("", String::as_str);
    vec![Entry::new(
        format!("{first}–{last}: one colour each, in team order (names in the 3-D view)"),
        Glyph::Ramp((0..names.len()).map(|i| pen(i).color).collect()),
    )]
}

/// Width of a legend symbol and the gap after it, px.
const GLYPH_W: i32 = 26;
const GLYPH_GAP: i32 = 8;
/// Gap between legend columns, px.
const COLUMN_GAP: i32 = 18;
/// Padding of the legend panel: left, right, top (the plot's top margin), bottom, px.
const PANEL_LEFT: i32 = 4;
const PANEL_RIGHT: u32 = 16;
const PANEL_TOP: i32 = PLOT_MARGIN as i32;
const PANEL_BOTTOM: u32 = 16;
/// Labels longer than this wrap, px.
const WRAP_PX: u32 = 240;

/// A legend laid out in a panel beside the plot: one column while the entries fit the
/// figure's height at the legend size, else several columns at a smaller size.
#[derive(Clone, Debug, PartialEq)]
pub struct SideLegend {
    /// (x, y of the first line, lines of the label, symbol), px within the panel.
    items: Vec<(i32, i32, Vec<String>, Glyph)>,
    font_px: u32,
    row_px: i32,
    columns: usize,
    width: u32,
}

impl SideLegend {
    /// Lays out `entries` for a figure `height_px` high.
    pub fn new(entries: &[Entry], height_px: u32) -> Self {
        let avail = height_px.saturating_sub(TITLE_BAND + PANEL_TOP as u32 + PANEL_BOTTOM) as i32;
        // (font px, row px, most columns accepted at that size)
        let sizes = [(LEGEND, 21, 1), (13, 17, 3), (11, 14, usize::MAX)];
        let mut best = None;
        for (font_px, row_px, max_columns) in sizes {
            let l = Self::lay_out(entries, font_px, row_px, avail);
            let done = l.columns <= max_columns;
            best = Some(l);
            if done {
                break;
            }
        }
        best.unwrap_or_else(|| Self::lay_out(entries, LEGEND, 21, avail))
    }

    /// The entries in as few columns as `avail` px of height allow, balanced: each column
    /// about as tall as the others.
    fn lay_out(entries: &[Entry], font_px: u32, row_px: i32, avail: i32) -> Self {
        let first = Self::place(entries, font_px, row_px, avail);
        if first.columns <= 1 {
            return first;
        }
        let rows: i32 = first.items.iter().map(|it| it.2.len() as i32).sum();
        let mut height = (rows as usize).div_ceil(first.columns) as i32 * row_px;
        loop {
            let l = Self::place(entries, font_px, row_px, height);
            if l.columns <= first.columns || height >= avail {
                return l;
            }
            height += row_px;
        }
    }

    fn place(entries: &[Entry], font_px: u32, row_px: i32, avail: i32) -> Self {
        let mut items = Vec::with_capacity(entries.len());
        let (mut x, mut y, mut column_w, mut columns) = (PANEL_LEFT, PANEL_TOP, 0i32, 0usize);
        for e in entries {
            let lines = wrap(&e.label, font_px, WRAP_PX);
            let h = row_px * lines.len() as i32;
            if columns == 0 {
                columns = 1;
            } else if y + h > PANEL_TOP + avail && y > PANEL_TOP {
                x += column_w + COLUMN_GAP;
                (y, column_w) = (PANEL_TOP, 0);
                columns += 1;
            }
            let text_w = lines.iter().map(|l| text_width(l, font_px)).max().unwrap_or(0) as i32;
            column_w = column_w.max(GLYPH_W + GLYPH_GAP + text_w);
            items.push((x, y, lines, e.glyph.clone()));
            y += h;
        }
        let width = if items.is_empty() { 0 } else { (x + column_w) as u32 + PANEL_RIGHT };
        Self { items, font_px, row_px, columns, width }
    }

    /// The panel's width, px (0 with no entries).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Draws the legend on its panel.
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let style = font(self.font_px);
        for (x, y, lines, glyph) in &self.items {
            let (x, mid) = (*x, *y + self.row_px / 2);
            match glyph {
                Glyph::Line(pen, width) => {
                    let s = pen.color.stroke_width(*width);
                    let pts = vec![(x, mid), (x + GLYPH_W, mid)];
                    match pen.dash {
                        Dash::Solid => area.draw(&PathElement::new(pts, s))?,
                        Dash::Dashed { on, off } => {
                            area.draw(&plotters::element::DashedPathElement::new(pts, on, off, s))?
                        }
                    }
                }
                Glyph::Area(c) => area.draw(&Rectangle::new([(x, mid - 6), (x + GLYPH_W, mid + 6)], c.filled()))?,
                Glyph::StartEnd => {
                    area.draw(&Rectangle::new([(x + 1, mid - 5), (x + 11, mid + 5)], BLACK.filled()))?;
                    area.draw(&Circle::new((x + 20, mid), 4, BLACK.filled()))?;
                }
                Glyph::Triangle => area.draw(&TriangleMarker::new((x + 12, mid), 8, BLACK.mix(0.8).filled()))?,
                Glyph::Marker(pen, filled) => {
                    let s = pen.color.stroke_width(2);
                    let pts = vec![(x, mid), (x + GLYPH_W, mid)];
                    match pen.dash {
                        Dash::Solid => area.draw(&PathElement::new(pts, s))?,
                        Dash::Dashed { on, off } => {
                            area.draw(&plotters::element::DashedPathElement::new(pts, on, off, s))?
                        }
                    }
                    let dot = if *filled { pen.color.filled() } else { WHITE.filled() };
                    area.draw(&Circle::new((x + GLYPH_W / 2, mid), 4, dot))?;
                    area.draw(&Circle::new((x + GLYPH_W / 2, mid), 4, s))?;
                }
                Glyph::Ramp(colors) => {
                    let n = colors.len().max(1) as f64;
                    for (k, c) in colors.iter().enumerate() {
                        let x0 = x + (f64::from(GLYPH_W) * k as f64 / n).round() as i32;
                        let x1 = x + (f64::from(GLYPH_W) * (k + 1) as f64 / n).round() as i32;
                        area.draw(&Rectangle::new([(x0, mid - 6), (x1.max(x0 + 1), mid + 6)], c.filled()))?;
                    }
                }
            }
            for (k, line) in lines.iter().enumerate() {
                let ty = *y + k as i32 * self.row_px + (self.row_px - self.font_px as i32) / 2 - 1;
                area.draw(&Text::new(line.clone(), (x + GLYPH_W + GLYPH_GAP, ty), style.clone()))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colour::palette;

    #[test]
    fn side_legend_wraps_and_takes_columns_as_needed() {
        let pen = Pen { color: BLACK, dash: Dash::Solid };
        let few: Vec<Entry> = (1..=5).map(|i| Entry::new(format!("uav{i}"), Glyph::Line(pen, 3))).collect();
        let l = SideLegend::new(&few, 620);
        assert_eq!(l.columns, 1);
        assert!(l.width() > 40 && l.width() < 120, "{}", l.width());
        let many: Vec<Entry> = (1..=50).map(|i| Entry::new(format!("uav{i}"), Glyph::Line(pen, 3))).collect();
        let l = SideLegend::new(&many, 620);
        assert!((2..=3).contains(&l.columns), "{} columns", l.columns);
        assert!(l.font_px < LEGEND);
        // Balanced: no column holds more than one entry over another's.
        let mut per: std::collections::BTreeMap<i32, usize> = Default::default();
        for it in &l.items {
            *per.entry(it.0).or_default() += 1;
        }
        let (lo, hi) = (per.values().min().unwrap(), per.values().max().unwrap());
        assert!(hi - lo <= 1, "{per:?}");
        let long = [Entry::new("a long label ".repeat(10), Glyph::Triangle)];
        let l = SideLegend::new(&long, 620);
        assert!(l.items[0].2.len() >= 3 && l.items[0].2.iter().all(|line| text_width(line, LEGEND) <= WRAP_PX));
        assert_eq!(SideLegend::new(&[], 620).width(), 0);
        let one = series_entries(&["a".into(), "b".into()], |i| i.to_string(), |_| pen);
        assert_eq!(one.len(), 2);
        let names: Vec<String> = (1..=MAX_LISTED + 1).map(|i| format!("u{i}")).collect();
        let grouped = series_entries(&names, |i| names[i].clone(), |i| Pen { color: palette(i), dash: Dash::Solid });
        assert_eq!(grouped.len(), 1);
        assert!(grouped[0].label.starts_with(&format!("u1–u{}", MAX_LISTED + 1)));
    }
}
