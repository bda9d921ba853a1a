//! Colours and pens: an unbounded palette (Tableau 10, then colours spread apart in OKLab),
//! the UAVs', nodes' and listed names' colours, and dash patterns as a second channel.

use plotters::prelude::*;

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

/// ColorBrewer Dark2: the first eight colours of [`listed_color`].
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

/// Colour `k` of the listed names' palette: Dark2, then [`palette`]'s generated colours.
fn listed_palette(k: usize) -> RGBColor {
    match DARK2.get(k) {
        Some(&(r, g, b)) => RGBColor(r, g, b),
        None => palette(TABLEAU10.len() + k - DARK2.len()),
    }
}

/// The colour of `name` among the names `listed` (e.g. planners, in their canonical order):
/// by its position in the list (ColorBrewer Dark2, then [`palette`]'s generated colours), so
/// that a name added to the list gets the next colour. A name not in the list gets a colour
/// from a hash of the name (FNV-1a), the same on every run, and past the listed names'
/// colours while Dark2 has room.
pub fn listed_color(listed: &[&str], name: &str) -> RGBColor {
    match listed.iter().position(|&k| k == name) {
        Some(k) => listed_palette(k),
        None => {
            let hash =
                name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
            // Past the listed names' colours when the palette has room, so a stray name
            // does not take a listed name's colour.
            let spare = DARK2.len().saturating_sub(listed.len());
            let k = if spare > 0 {
                listed.len() + (hash % spare as u64) as usize
            } else {
                listed.len() + (hash % 8) as usize
            };
            listed_palette(k)
        }
    }
}

/// `#rrggbb`.
pub fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// The threshold's colour (dark red), used for C and d_safe.
pub const LIMIT: RGBColor = RGBColor(0xb0, 0x00, 0x00);

#[cfg(test)]
mod tests {
    use super::*;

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
    fn listed_colours_follow_the_list() {
        let listed = ["a", "b", "c"];
        assert_eq!(hex(listed_color(&listed, "a")), "#1b9e77");
        assert_eq!(hex(listed_color(&listed, "c")), "#7570b3");
        // Past Dark2's eight, the palette's generated colours follow (palette(10) onward).
        let long: Vec<String> = (0..10).map(|k| k.to_string()).collect();
        let long: Vec<&str> = long.iter().map(String::as_str).collect();
        assert_eq!(listed_color(&long, "7"), RGBColor(0x66, 0x66, 0x66));
        assert_eq!(listed_color(&long, "8"), palette(10));
        assert_eq!(listed_color(&long, "9"), palette(11));
        // FNV-1a of "x" is 0xaf63f54c86021707, which is 1 mod 5 (Dark2's spare colours), so
        // the unlisted name takes colour 3 + 1 = 4, past the listed names' three.
        assert_eq!(listed_color(&listed, "x"), RGBColor(0x66, 0xa6, 0x1e));
        assert_eq!(listed_color(&listed, "x"), listed_color(&listed, "x"));
    }
}
