//! Text: the embedded DejaVu Sans, the shared font sizes, and text widths.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

static FONTS: Once = Once::new();

/// Registers DejaVu Sans as plotters' `sans-serif` (once per process).
pub fn register_fonts() {
    FONTS.call_once(|| {
        // The embedded fonts are valid TrueType files; a failure would only lose text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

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

/// The width of `text` in DejaVu Sans at `px` pixels (an estimate if the font is missing).
pub fn text_width(text: &str, px: u32) -> u32 {
    register_fonts();
    match ("sans-serif", f64::from(px)).into_font().box_size(text) {
        Ok((w, _)) if w > 0 || text.is_empty() => w,
        _ => (text.chars().count() as f64 * f64::from(px) * 0.6).ceil() as u32,
    }
}

/// `text` broken at spaces into lines of at most `max_px` (a word longer than that stays whole).
pub(crate) fn wrap(text: &str, px: u32, max_px: u32) -> Vec<String> {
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
