//! One drawing, two files: a [`Figure`] drawn on plotters' SVG and bitmap backends, the
//! bitmap encoded as PNG.

use crate::text::register_fonts;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt;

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

/// Why a figure could not be drawn: the file (`NAME.svg` or `NAME.png`) and what failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RenderError {
    /// The file being drawn, e.g. `tracks.png`.
    pub file: String,
    /// What the backend or the PNG encoder said.
    pub message: String,
}

impl fmt::Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.file, self.message)
    }
}

impl std::error::Error for RenderError {}

/// Draws `fig` as SVG and as PNG; `name` is the files' stem.
pub fn render(name: &str, caption: impl Into<String>, fig: &impl Figure) -> Result<Rendered, RenderError> {
    register_fonts();
    let (w, h) = fig.size();
    let failed = |ext: &str| {
        let file = format!("{name}.{ext}");
        move |e: &dyn fmt::Display| RenderError { file: file.clone(), message: e.to_string() }
    };
    let mut svg = String::new();
    {
        let err = failed("svg");
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        fig.draw(&root).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    let err = failed("png");
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        fig.draw(&root).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    let png = encode_png(&rgb, w, h).map_err(|e| err(&e))?;
    Ok(Rendered { name: name.to_string(), caption: caption.into(), svg, png })
}

/// The 8-bit RGB image `rgb`, `w` × `h`, as a PNG file (best compression, Paeth filter).
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chart::chart;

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
