//! Drawing figures with plotters: one drawing, two backends (SVG and PNG), shared styles.
//!
//! Text is rendered with the embedded DejaVu Sans (plotters' `ab_glyph` feature), so no
//! system font library is needed; the SVG names the family `sans-serif`.

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;
use umbra::scenario::PlannerKind;

/// The result of drawing one figure.
pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A figure that can be drawn on any plotters backend.
pub trait Figure {
    /// Width and height in pixels (the SVG's size and the PNG's).
    fn size(&self) -> (u32, u32) {
        (1000, 620)
    }
    /// Draws the figure on `root`, already filled white.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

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

/// One figure as files: its stem (e.g. `tracks`), SVG text and PNG bytes.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// File stem under `figures/`.
    pub name: String,
    /// A caption for the HTML page.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
    /// The PNG file.
    pub png: Vec<u8>,
}

static FONTS: Once = Once::new();

/// Registers DejaVu Sans as plotters' `sans-serif` (once per process).
pub fn register_fonts() {
    FONTS.call_once(|| {
        // The embedded fonts are valid TrueType files; a failure would only lose text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Draws `fig` as SVG and as PNG.
pub fn render(name: &str, caption: impl Into<String>, fig: &impl Figure) -> Result<Rendered> {
    register_fonts();
    let (w, h) = fig.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{name}.svg: {e}"))?;
        fig.draw(&root).map_err(|e| anyhow!("{name}.svg: {e}"))?;
        root.present().map_err(|e| anyhow!("{name}.svg: {e}"))?;
    }
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{name}.png: {e}"))?;
        fig.draw(&root).map_err(|e| anyhow!("{name}.png: {e}"))?;
        root.present().map_err(|e| anyhow!("{name}.png: {e}"))?;
    }
    Ok(Rendered { name: name.to_string(), caption: caption.into(), svg, png: encode_png(&rgb, w, h)? })
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_filter(png::FilterType::Paeth);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(out)
}

/// Tableau 10: the first ten colours of [`palette`].
const TABLEAU10: [(u8, u8, u8); 10] = [
    (0x1f, 0x77, 0xb4),
    (0xff, 0x7f, 0x0e),
    (0x2c, 0xa0, 0x2c),
    (0xd6, 0x27, 0x28),
    (0x94, 0x67, 0xbd),
    (0x8c, 0x56, 0x4b),
    (0xe3, 0x77, 0xc2),
    (0x7f, 0x7f, 0x7f),
    (0xbc, 0xbd, 0x22),
    (0x17, 0xbe, 0xcf),
];

/// Colour `k` of an unbounded palette: Tableau 10, then colours picked one at a time, each
/// as far (in OKLab, a perceptually uniform space) from every colour before it, from black and
/// from white as the candidates allow (the greedy max–min construction of Glasbey et al.), so
/// that the first few dozen stay distinct; past those, a golden-angle sequence of hues.
pub fn palette(k: usize) -> RGBColor {
    if let Some(&(r, g, b)) = TABLEAU10.get(k) {
        return RGBColor(r, g, b);
    }
    let picked = greedy_palette();
    match picked.get(k - TABLEAU10.len()) {
        Some(&c) => c,
        None => {
            let n = k - TABLEAU10.len() - picked.len();
            const LIGHTNESS: [f64; 4] = [0.6, 0.47, 0.72, 0.53];
            oklch(LIGHTNESS[n % 4], 0.14, 20.0 + 137.507_764 * n as f64)
        }
    }
}

/// How many colours the greedy part of [`palette`] holds after Tableau 10.
const GREEDY_COLORS: usize = 90;

fn greedy_palette() -> &'static [RGBColor] {
    static PICKED: std::sync::OnceLock<Vec<RGBColor>> = std::sync::OnceLock::new();
    PICKED.get_or_init(|| {
        // Candidates: four lightness levels that read on white, two chromas, every 10° of hue.
        let mut candidates: Vec<(RGBColor, [f64; 3])> = Vec::new();
        for l in [0.45, 0.55, 0.65, 0.74] {
            for c in [0.09, 0.16] {
                for h in (0..36).map(|k| f64::from(k) * 10.0 + 5.0) {
                    let rgb = oklch(l, c, h);
                    candidates.push((rgb, oklab(rgb)));
                }
            }
        }
        let mut taken: Vec<[f64; 3]> = TABLEAU10.iter().map(|&(r, g, b)| oklab(RGBColor(r, g, b))).collect();
        taken.push(oklab(BLACK));
        taken.push(oklab(WHITE));
        let dist =
            |a: &[f64; 3], b: &[f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        let mut nearest: Vec<f64> =
            candidates.iter().map(|(_, p)| taken.iter().map(|t| dist(p, t)).fold(f64::INFINITY, f64::min)).collect();
        let mut out = Vec::with_capacity(GREEDY_COLORS);
        for _ in 0..GREEDY_COLORS {
            // The first of the farthest, so the choice is the same on every machine.
            let best = (0..candidates.len()).fold(0, |b, i| if nearest[i] > nearest[b] { i } else { b });
            let (rgb, p) = candidates[best];
            out.push(rgb);
            for (i, (_, q)) in candidates.iter().enumerate() {
                nearest[i] = nearest[i].min(dist(q, &p));
            }
        }
        out
    })
}

/// An sRGB colour in OKLab: [lightness, a, b].
pub fn oklab(c: RGBColor) -> [f64; 3] {
    let lin = |v: u8| {
        let v = f64::from(v) / 255.0;
        if v <= 0.040_45 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
    };
    let (r, g, b) = (lin(c.0), lin(c.1), lin(c.2));
    let l = (0.412_221_470_8 * r + 0.536_332_536_3 * g + 0.051_445_992_9 * b).cbrt();
    let m = (0.211_903_498_2 * r + 0.680_699_545_1 * g + 0.107_396_956_6 * b).cbrt();
    let s = (0.088_302_461_9 * r + 0.281_718_837_6 * g + 0.629_978_700_5 * b).cbrt();
    [
        0.210_454_255_3 * l + 0.793_617_785_0 * m - 0.004_072_046_8 * s,
        1.977_998_495_1 * l - 2.428_592_205_0 * m + 0.450_593_709_9 * s,
        0.025_904_037_1 * l + 0.782_771_766_2 * m - 0.808_675_766_0 * s,
    ]
}

/// An OKLCH colour (lightness 0–1, chroma, hue in degrees) in sRGB, its chroma reduced until
/// it fits the sRGB gamut.
pub fn oklch(l: f64, chroma: f64, hue_deg: f64) -> RGBColor {
    let (sin, cos) = hue_deg.to_radians().sin_cos();
    let mut c = chroma;
    loop {
        let (a, b) = (c * cos, c * sin);
        let l_ = (l + 0.396_337_777_4 * a + 0.215_803_757_3 * b).powi(3);
        let m_ = (l - 0.105_561_345_8 * a - 0.063_854_172_8 * b).powi(3);
        let s_ = (l - 0.089_484_177_5 * a - 1.291_485_548_0 * b).powi(3);
        let rgb = [
            4.076_741_662_1 * l_ - 3.307_711_591_3 * m_ + 0.230_969_929_2 * s_,
            -1.268_438_004_6 * l_ + 2.609_757_401_1 * m_ - 0.341_319_396_5 * s_,
            -0.004_196_086_3 * l_ - 0.703_418_614_7 * m_ + 1.707_614_701_0 * s_,
        ];
        if rgb.iter().all(|v| (-1e-9..=1.0 + 1e-9).contains(v)) || c <= 0.0 {
            let [r, g, b] = rgb.map(|v| {
                let v = v.clamp(0.0, 1.0);
                let s = if v <= 0.003_130_8 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
                (s * 255.0).round() as u8
            });
            return RGBColor(r, g, b);
        }
        c -= 0.005;
    }
}

/// A line's dash pattern: solid, or dashes of `on` pixels with gaps of `off` pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed {
        /// Dash length, px.
        on: u32,
        /// Gap length, px.
        off: u32,
    },
}

/// How one series is drawn: its colour and dash pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pen {
    /// The colour.
    pub color: RGBColor,
    /// The dash pattern.
    pub dash: Dash,
}

/// The dash patterns of successive groups of ten UAVs (the second channel beside colour).
const DASHES: [Dash; 5] = [
    Dash::Solid,
    Dash::Dashed { on: 12, off: 5 },
    Dash::Dashed { on: 4, off: 4 },
    Dash::Dashed { on: 20, off: 4 },
    Dash::Dashed { on: 2, off: 5 },
];

/// The colour of UAV `i`, the same in every figure and in the 3-D view: [`palette`]
/// (Tableau 10 for the first ten).
pub fn uav_color(i: usize) -> RGBColor {
    palette(i)
}

/// The pen of UAV `i` in line figures: its colour, solid for the first ten UAVs, then one
/// dash pattern per group of ten (uav11–uav20 dashed, uav21–uav30 finer, …).
pub fn uav_pen(i: usize) -> Pen {
    Pen { color: uav_color(i), dash: DASHES[(i / 10) % DASHES.len()] }
}

/// The node palette: dark, muted tones, distinct from the UAVs'.
const NODE_COLORS: [(u8, u8, u8); 6] = [
    (0x3b, 0x3b, 0x3b),
    (0x00, 0x7a, 0x7a),
    (0xa0, 0x66, 0x00),
    (0x7b, 0x1f, 0x7b),
    (0x4f, 0x6b, 0x2a),
    (0x00, 0x3f, 0x8a),
];

/// The colour of node `j` (dark, muted tones, distinct from the UAVs'; they repeat after six).
pub fn node_color(j: usize) -> RGBColor {
    let (r, g, b) = NODE_COLORS[j % NODE_COLORS.len()];
    RGBColor(r, g, b)
}

/// The pen of node `j` in line figures: its colour, and a dash pattern per group of six
/// nodes, so that nodes whose colours repeat still differ.
pub fn node_pen(j: usize) -> Pen {
    Pen { color: node_color(j), dash: DASHES[(j / NODE_COLORS.len()) % DASHES.len()] }
}

/// ColorBrewer Dark2: the planners' colours, in the order of [`PlannerKind::ALL`].
const DARK2: [(u8, u8, u8); 8] = [
    (0x1b, 0x9e, 0x77),
    (0xd9, 0x5f, 0x02),
    (0x75, 0x70, 0xb3),
    (0xe7, 0x29, 0x8a),
    (0x66, 0xa6, 0x1e),
    (0xe6, 0xab, 0x02),
    (0xa6, 0x76, 0x1d),
    (0x66, 0x66, 0x66),
];

/// Colour `k` of the planners' palette: Dark2, then [`palette`]'s generated colours.
fn planner_palette(k: usize) -> RGBColor {
    match DARK2.get(k) {
        Some(&(r, g, b)) => RGBColor(r, g, b),
        None => palette(TABLEAU10.len() + k - DARK2.len()),
    }
}

/// The colour of a planner in comparison figures: by its position in [`PlannerKind::ALL`]
/// (ColorBrewer Dark2, so rrt, rrt-paper, random and complete are green, orange, purple and
/// pink), so that a new planner gets the next colour with no edit here. A name not in the
/// list gets a colour from a hash of the name (FNV-1a), the same on every run.
pub fn planner_color(name: &str) -> RGBColor {
    let all = PlannerKind::ALL;
    match all.iter().position(|k| k.name() == name) {
        Some(k) => planner_palette(k),
        None => {
            let hash =
                name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
            // Past the listed planners' colours when the palette has room, so a stray name
            // does not take a listed planner's colour.
            let spare = DARK2.len().saturating_sub(all.len());
            let k =
                if spare > 0 { all.len() + (hash % spare as u64) as usize } else { all.len() + (hash % 8) as usize };
            planner_palette(k)
        }
    }
}

/// `#rrggbb`.
pub fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// The threshold's colour (dark red), used for C and d_safe.
pub const LIMIT: RGBColor = RGBColor(0xb0, 0x00, 0x00);

/// Font sizes: title, axis descriptions, tick labels, legends.
pub const TITLE: u32 = 24;
/// Axis description size.
pub const AXIS: u32 = 18;
/// Tick label size.
pub const TICK: u32 = 15;
/// Legend size.
pub const LEGEND: u32 = 15;

/// The title font.
pub fn title_font() -> TextStyle<'static> {
    ("sans-serif", TITLE).into_font().style(FontStyle::Bold).into()
}

/// A font of `size` pixels.
pub fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into()
}

/// A chart with the shared look: title, margins, label areas.
pub fn chart<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>, title: &str) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.caption(title, title_font()).margin(14).margin_right(26).x_label_area_size(52).y_label_area_size(78);
    b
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

/// A chart on a plot area split off by [`split_legend`]: the shared margins and label areas,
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

/// The width of `text` in DejaVu Sans at `px` pixels (an estimate if the font is missing).
pub fn text_width(text: &str, px: u32) -> u32 {
    register_fonts();
    match ("sans-serif", f64::from(px)).into_font().box_size(text) {
        Ok((w, _)) if w > 0 || text.is_empty() => w,
        _ => (text.chars().count() as f64 * f64::from(px) * 0.6).ceil() as u32,
    }
}

/// `text` broken at spaces into lines of at most `max_px` (a word longer than that stays whole).
fn wrap(text: &str, px: u32, max_px: u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let candidate = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
        if !line.is_empty() && text_width(&candidate, px) > max_px {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        } else {
            line = candidate;
        }
    }
    lines.push(line);
    lines
}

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

/// Which point of each bucket [`decimate`] keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keep {
    /// The lowest (for figures whose dips matter: SNR, separation).
    Lowest,
    /// The highest (for figures whose peaks matter: tracking error).
    Highest,
}

/// A series decimated for drawing to at most `buckets` + 2 points: the first and the last
/// point and, per bucket of consecutive points, the lowest or the highest, so that no dip
/// (or peak) is lost. Series no longer than `buckets` are returned whole.
pub fn decimate(xs: &[f64], ys: &[f64], buckets: usize, keep: Keep) -> Vec<(f64, f64)> {
    let n = xs.len().min(ys.len());
    let buckets = buckets.max(1);
    if n <= buckets {
        return xs.iter().copied().zip(ys.iter().copied()).take(n).collect();
    }
    let per = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(buckets + 2);
    out.push((xs[0], ys[0]));
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let pick = (start..end).reduce(|a, b| {
            let better = match keep {
                Keep::Lowest => ys[b] < ys[a],
                Keep::Highest => ys[b] > ys[a],
            };
            if better { b } else { a }
        });
        if let Some(k) = pick {
            out.push((xs[k], ys[k]));
        }
    }
    out.push((xs[n - 1], ys[n - 1]));
    out
}

/// `lo..hi` padded by `frac` of its width on each side (and widened when empty).
pub fn padded(lo: f64, hi: f64, frac: f64) -> std::ops::Range<f64> {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let w = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    (lo - frac * w)..(hi + frac * w)
}

/// A tick label: integers without decimals, others with at most three significant decimals.
pub fn tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        format!("{:.0}", v.round())
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).clamp(1, 6) as usize;
        let s = format!("{v:.digits$}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A tick label for log axes: powers of ten as `1e4` beyond 10⁴ or below 10⁻², else [`tick`].
pub fn log_tick(v: &f64) -> String {
    if *v >= 1e4 || (*v > 0.0 && *v < 1e-2) { format!("{v:.0e}") } else { tick(v) }
}

/// The top of a y range `lo..hi` raised so that a legend of `entries` lines in the upper
/// corner of a plot `plot_px` pixels high covers no data.
pub fn headroom(lo: f64, hi: f64, entries: usize, plot_px: f64) -> f64 {
    let f = ((entries as f64 * 22.0 + 26.0) / plot_px).min(0.6);
    hi + f / (1.0 - f) * (hi - lo)
}

/// The min and max of finite values (`(inf, −inf)` when there are none).
pub fn extent(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
}

/// An empirical CDF of sorted values as a step line of at most about `max_points` points:
/// (x, share of values ≤ x).
pub fn ecdf(sorted: &[f64], max_points: usize) -> Vec<(f64, f64)> {
    let n = sorted.len();
    if n == 0 {
        return Vec::new();
    }
    let stride = n.div_ceil(max_points.max(2) / 2).max(1);
    let mut pts = vec![(sorted[0], 0.0)];
    let mut k = 0;
    while k < n {
        let x = sorted[k];
        let prev = pts.last().map_or(0.0, |p| p.1);
        pts.push((x, prev));
        let next = (k + stride).min(n);
        pts.push((x, next as f64 / n as f64));
        k = next;
    }
    pts.push((sorted[n - 1], 1.0));
    pts
}

/// The closed polygon of a band between `lo` and `hi` over `xs`.
pub fn band(xs: &[f64], lo: &[f64], hi: &[f64]) -> Vec<(f64, f64)> {
    xs.iter().zip(lo).map(|(&x, &y)| (x, y)).chain(xs.iter().zip(hi).rev().map(|(&x, &y)| (x, y))).collect()
}

/// A vertical error bar with caps at x: from lo to hi.
pub fn error_bar(x: f64, lo: f64, hi: f64, cap: f64, style: ShapeStyle) -> Vec<PathElement<(f64, f64)>> {
    vec![
        PathElement::new(vec![(x, lo), (x, hi)], style),
        PathElement::new(vec![(x - cap, lo), (x + cap, lo)], style),
        PathElement::new(vec![(x - cap, hi), (x + cap, hi)], style),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecdf_steps_reach_one() {
        let v: Vec<f64> = (0..1000).map(|k| k as f64).collect();
        let p = ecdf(&v, 100);
        assert!(p.len() <= 110, "{}", p.len());
        assert_eq!(p.last().unwrap().1, 1.0);
        assert!(p.windows(2).all(|w| w[1].1 >= w[0].1 && w[1].0 >= w[0].0));
        assert_eq!(ecdf(&[2.0], 10), vec![(2.0, 0.0), (2.0, 0.0), (2.0, 1.0), (2.0, 1.0)]);
        assert!(ecdf(&[], 10).is_empty());
    }

    #[test]
    fn palette_keeps_tableau_then_stays_distinct() {
        assert_eq!(hex(uav_color(0)), "#1f77b4");
        assert_eq!(hex(uav_color(9)), "#17becf");
        let colours: Vec<RGBColor> = (0..200).map(palette).collect();
        let distinct: std::collections::BTreeSet<String> = colours.iter().map(|&c| hex(c)).collect();
        assert_eq!(distinct.len(), 200);
        // Every colour reads on white, and none of the first fifty is a near-copy of another
        // (OKLab distance; Tableau 10's own closest pair, brown and grey, is 0.11 apart).
        assert!(colours.iter().all(|&c| oklab(c)[0] < 0.8), "a colour too light for white");
        let d = |a: RGBColor, b: RGBColor| {
            let (p, q) = (oklab(a), oklab(b));
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        };
        for i in 0..50 {
            for j in 0..i {
                assert!(d(colours[i], colours[j]) > 0.05, "uav{} and uav{} look alike", i + 1, j + 1);
            }
        }
        // The dash pattern changes with each group of ten: the second channel.
        assert_eq!(uav_pen(3).dash, Dash::Solid);
        assert_ne!(uav_pen(13).dash, uav_pen(3).dash);
        assert_ne!(uav_pen(23).dash, uav_pen(13).dash);
        assert_ne!(node_pen(7).dash, node_pen(1).dash);
    }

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

    #[test]
    fn decimate_keeps_every_dip_and_peak() {
        let xs: Vec<f64> = (0..10_000).map(f64::from).collect();
        let mut ys: Vec<f64> = xs.iter().map(|x| (x / 500.0).sin()).collect();
        ys[4321] = -5.0;
        ys[777] = 5.0;
        let low = decimate(&xs, &ys, 100, Keep::Lowest);
        assert!(low.len() <= 102);
        assert!(low.contains(&(4321.0, -5.0)));
        assert_eq!((low[0], *low.last().unwrap()), ((0.0, ys[0]), (9999.0, ys[9999])));
        assert!(low.windows(2).all(|w| w[1].0 >= w[0].0));
        assert!(decimate(&xs, &ys, 100, Keep::Highest).contains(&(777.0, 5.0)));
        assert_eq!(decimate(&xs[..50], &ys[..50], 100, Keep::Lowest).len(), 50);
    }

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

    #[test]
    fn render_gives_svg_and_png() {
        struct Empty;
        impl Figure for Empty {
            fn size(&self) -> (u32, u32) {
                (120, 80)
            }
            fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
                let mut c = chart(root, "t").build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
                c.configure_mesh().x_desc("x").draw()
            }
        }
        let r = render("empty", "", &Empty).unwrap();
        assert!(r.svg.starts_with("<svg"));
        assert_eq!(&r.png[1..4], b"PNG");
    }
}
