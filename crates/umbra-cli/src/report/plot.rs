//! Drawing figures with plotters: one drawing, two backends (SVG and PNG), shared styles.
//!
//! Text is rendered with the embedded DejaVu Sans (plotters' `ab_glyph` feature), so no
//! system font library is needed; the SVG names the family `sans-serif`.

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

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

/// The colour of UAV `i`, the same in every figure and in the 3-D view (Tableau 10).
pub fn uav_color(i: usize) -> RGBColor {
    const P: [(u8, u8, u8); 10] = [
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
    let (r, g, b) = P[i % P.len()];
    RGBColor(r, g, b)
}

/// The colour of node `j` (dark, muted tones, distinct from the UAVs').
pub fn node_color(j: usize) -> RGBColor {
    const P: [(u8, u8, u8); 6] = [
        (0x3b, 0x3b, 0x3b),
        (0x00, 0x7a, 0x7a),
        (0xa0, 0x66, 0x00),
        (0x7b, 0x1f, 0x7b),
        (0x4f, 0x6b, 0x2a),
        (0x00, 0x3f, 0x8a),
    ];
    let (r, g, b) = P[j % P.len()];
    RGBColor(r, g, b)
}

/// The colour of a planner in comparison figures (ColorBrewer Dark2).
pub fn planner_color(name: &str) -> RGBColor {
    match name {
        "rrt" => RGBColor(0x1b, 0x9e, 0x77),
        "rrt-paper" => RGBColor(0xd9, 0x5f, 0x02),
        "random" => RGBColor(0x75, 0x70, 0xb3),
        "complete" => RGBColor(0xe7, 0x29, 0x8a),
        _ => RGBColor(0x66, 0x66, 0x66),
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

/// The legend glyph of a line of `style`.
pub fn line_glyph(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style)
}

/// The legend glyph of a filled area of `style`.
pub fn area_glyph(style: ShapeStyle) -> impl Fn((i32, i32)) -> Rectangle<(i32, i32)> {
    move |(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], style)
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
