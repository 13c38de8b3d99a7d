//! PNG figures: the source plot (force and moment time functions and their
//! rate spectra, [`source_png`]) and general line/marker panels for the
//! study and diagnosis figures ([`panel()`], and [`Figure`], a grid of them).
//!
//! Drawn with the `plotters` crate's bitmap backend and the DejaVu Sans
//! font embedded in the binary ([`canvas`]): real text with mixed case and
//! units, antialiased lines, major and minor ticks, log axes, legends. The
//! font is compiled in rather than looked up on the system so that figures
//! need no installed fonts (headless cluster nodes, containers) and the
//! same data give the same PNG bytes on every machine.

pub mod axis;
pub mod canvas;
mod decor;
pub mod figure;
mod layout;
pub mod panel;
pub mod source_plot;

pub use canvas::{Align, Canvas, Rgb};
pub use decor::{heading, heading_height};
pub use figure::{Figure, FIGURE_WIDTH};
pub use panel::{panel, panel_axes, Axes, Curve, Mark, COLOURS};
pub use source_plot::{source_png, source_png_with_band};
