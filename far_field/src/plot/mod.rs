//! PNG plots: the source (force and moment time functions and their rate
//! spectra) and general line/marker panels for study figures. Self-contained
//! (own PNG encoder and bitmap font), so no plotting library is needed.

pub mod canvas;
pub mod panel;
pub mod png;
pub mod source_plot;

pub use canvas::{Canvas, Rgb};
pub use panel::{panel, Curve, Mark, COLOURS};
pub use source_plot::source_png;
