//! Umbra's figures on [plotters]: one drawing rendered as SVG and as PNG, and the shared look.
//!
//! A figure implements [`Figure`] (or [`Panel`], whose legend sits beside the plot, drawn
//! through [`Legended`]); [`render`] draws it on both backends and gives a [`Rendered`]. The
//! rest is the shared look: fonts and text widths ([`font`], [`text_width`]), the palette and
//! pens ([`palette`], [`uav_pen`], [`node_pen`], [`listed_color`]), charts ([`plot_chart`],
//! [`draw_line`]), legends ([`SideLegend`], [`series_entries`]), names placed beside points
//! without overlap ([`place_labels`]) and data prepared for drawing ([`decimate`], [`ecdf`],
//! [`tick`]). [`figures`] holds Umbra's own figures, drawn from the library's types.
//!
//! Text is rendered with the embedded DejaVu Sans (plotters' `ab_glyph` feature), so no
//! system font library is needed; the SVG names the family `sans-serif`. Drawing is
//! deterministic: the same figure gives the same bytes.
//!
//! ```
//! use plotters::coord::Shift;
//! use plotters::prelude::*;
//! use umbra_plot::{DrawResult, Figure, chart, render};
//!
//! struct Line;
//! impl Figure for Line {
//!     fn size(&self) -> (u32, u32) {
//!         (320, 200)
//!     }
//!     fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
//!         let mut c = chart(root, "a line").build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
//!         c.configure_mesh().draw()?;
//!         c.draw_series(LineSeries::new([(0.0, 0.0), (1.0, 1.0)], BLACK))?;
//!         Ok(())
//!     }
//! }
//!
//! let r = render("line", "y = x", &Line).unwrap();
//! assert!(r.svg.starts_with("<svg"));
//! assert_eq!(&r.png[1..4], b"PNG");
//! ```

#![deny(missing_docs)]

mod chart;
mod colour;
mod data;
pub mod figures;
mod labels;
mod legend;
mod render;
mod text;

pub use chart::{PLOT_MARGIN, PLOT_MARGIN_RIGHT, X_LABEL_AREA, Y_LABEL_AREA, chart, draw_line, error_bar, plot_chart};
pub use colour::{
    Dash, LIMIT, Pen, hex, listed_color, node_color, node_pen, oklab, oklch, palette, uav_color, uav_pen,
};
pub use data::{Keep, band, decimate, ecdf, extent, headroom, log_tick, padded, tick};
pub use labels::{LabelBox, LabelRequest, place_labels};
pub use legend::{
    Entry, Glyph, Legended, MAX_LISTED, Panel, SideLegend, TITLE_BAND, legend, series_entries, split_legend,
};
pub use render::{DrawResult, Figure, RenderError, Rendered, render};
pub use text::{AXIS, LEGEND, TICK, TITLE, font, register_fonts, text_width, title_font};
