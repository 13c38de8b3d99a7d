//! Study figures: a grid of panels in one PNG, titled, written whole.

use far_field::plot::{panel, Canvas, Curve};
use std::path::Path;

/// A grid of panels.
pub struct Figure {
    cv: Canvas,
    cell_w: i64,
    cell_h: i64,
}

/// Title band height, pixels.
const TITLE_H: i64 = 30;

impl Figure {
    /// A figure of `cols` x `rows` panels of `cell_w` x `cell_h` pixels.
    pub fn new(title: &str, cols: usize, rows: usize, cell_w: i64, cell_h: i64) -> Figure {
        let mut cv = Canvas::new(
            (cols as i64 * cell_w) as u32,
            (rows as i64 * cell_h + TITLE_H) as u32,
        );
        cv.text(10, 8, title, 2, [0, 0, 0]);
        Figure { cv, cell_w, cell_h }
    }

    /// Draw a panel in cell (`col`, `row`).
    pub fn panel(
        &mut self,
        col: usize,
        row: usize,
        title: &str,
        curves: &[Curve],
        logx: bool,
        logy: bool,
    ) {
        panel(
            &mut self.cv,
            col as i64 * self.cell_w,
            TITLE_H + row as i64 * self.cell_h,
            self.cell_w,
            self.cell_h,
            title,
            curves,
            logx,
            logy,
        );
    }

    /// Write the PNG whole.
    pub fn save(&self, path: &Path) -> anyhow::Result<()> {
        super::report::write_whole(path, &self.cv.png())
    }
}
