//! A figure: a grid of panels under a heading, 1600 pixels wide.
//!
//! The panels are kept (their data copied) and drawn when the figure is
//! rendered, so that the layout can see all of them: where every panel has
//! the same legend (the same labels, colours and marks, as when each panel
//! shows one sensor of the same set of runs), it is drawn once, centred
//! under the grid, and the panels give its room to their plots.

use super::canvas::{Canvas, Rgb};
use super::decor::{heading, heading_height, Legend, Swatch};
use super::layout::Style;
use super::panel::{legend_entries, panel_axes, Axes, Curve, Mark};

/// Width of a figure, pixels.
pub const FIGURE_WIDTH: u32 = 1600;

/// A curve with its data.
#[derive(Clone, Debug)]
struct OwnedCurve {
    x: Vec<f64>,
    y: Vec<f64>,
    colour: Rgb,
    label: String,
    mark: Mark,
}

/// A panel to draw.
#[derive(Clone, Debug)]
struct Stored {
    col: usize,
    row: usize,
    title: String,
    x_label: String,
    y_label: String,
    log_x: bool,
    log_y: bool,
    band: Option<(f64, f64)>,
    curves: Vec<OwnedCurve>,
}

impl Stored {
    fn curves(&self) -> Vec<Curve<'_>> {
        self.curves
            .iter()
            .map(|c| Curve {
                x: &c.x,
                y: c.y.clone(),
                colour: c.colour,
                label: &c.label,
                mark: c.mark,
            })
            .collect()
    }
}

/// A grid of `cols` x `rows` panels under a heading.
#[derive(Clone, Debug)]
pub struct Figure {
    title: String,
    cols: usize,
    rows: usize,
    /// Cell height over cell width.
    aspect: f64,
    panels: Vec<Stored>,
}

impl Figure {
    /// A figure of `cols` x `rows` cells shaped `cell_w` x `cell_h` (scaled
    /// to make the figure [`FIGURE_WIDTH`] wide).
    pub fn new(title: &str, cols: usize, rows: usize, cell_w: f64, cell_h: f64) -> Figure {
        Figure {
            title: title.to_string(),
            cols: cols.max(1),
            rows: rows.max(1),
            aspect: (cell_h / cell_w.max(1.0)).max(0.05),
            panels: Vec::new(),
        }
    }

    /// Add a panel in cell (`col`, `row`).
    pub fn panel(&mut self, col: usize, row: usize, ax: &Axes, curves: &[Curve]) {
        self.panels.push(Stored {
            col,
            row,
            title: ax.title.to_string(),
            x_label: ax.x_label.to_string(),
            y_label: ax.y_label.to_string(),
            log_x: ax.log_x,
            log_y: ax.log_y,
            band: ax.band,
            curves: curves
                .iter()
                .map(|c| OwnedCurve {
                    x: c.x.to_vec(),
                    y: c.y.clone(),
                    colour: c.colour,
                    label: c.label.to_string(),
                    mark: c.mark,
                })
                .collect(),
        });
    }

    /// The legend all panels share, if there are two or more panels and
    /// their legends are all the same and not empty.
    fn shared_legend(&self) -> Option<Vec<(Swatch, String)>> {
        let entries = |p: &Stored| -> Vec<(Swatch, String)> {
            legend_entries(&p.curves())
                .into_iter()
                .map(|(s, t)| (s, t.to_string()))
                .collect()
        };
        let first = entries(self.panels.first()?);
        let same = self.panels.iter().all(|p| entries(p) == first);
        (self.panels.len() >= 2 && same && !first.is_empty()).then_some(first)
    }

    /// The figure drawn.
    pub fn render(&self) -> Canvas {
        let w = FIGURE_WIDTH;
        let st = Style::for_width(w);
        let cell_w = w as f64 / self.cols as f64;
        let cell_h = cell_w * self.aspect;
        let top = heading_height(w) as f64;
        let shared = self.shared_legend();
        let entries: Vec<(Swatch, &str)> = shared
            .iter()
            .flatten()
            .map(|(s, t)| (*s, t.as_str()))
            .collect();
        let (l, r) = (st.pad, w as f64 - st.pad);
        let mut scratch = Canvas::new(1, 1);
        let legend_h = Legend::new(&mut scratch, entries.clone(), l, r, st).height();
        let grid_h = (self.rows as f64 * cell_h).round();
        let pad = if shared.is_some() { st.pad } else { 0.0 };
        let height = (top + grid_h + legend_h + pad).round() as u32;
        let mut cv = Canvas::new(w, height);
        heading(&mut cv, &self.title);
        for p in &self.panels {
            let x0 = (p.col as f64 * cell_w).round() as i64;
            let x1 = ((p.col + 1) as f64 * cell_w).round() as i64;
            let y0 = (top + p.row as f64 * cell_h).round() as i64;
            let y1 = (top + (p.row + 1) as f64 * cell_h).round() as i64;
            let ax = Axes {
                title: &p.title,
                x_label: &p.x_label,
                y_label: &p.y_label,
                log_x: p.log_x,
                log_y: p.log_y,
                band: p.band,
                shared_legend: shared.is_some(),
            };
            panel_axes(&mut cv, x0, y0, x1 - x0, y1 - y0, &ax, &p.curves());
        }
        if shared.is_some() {
            let legend = Legend::new(&mut cv, entries, l, r, st).centred(l, r);
            legend.draw(&mut cv, top + grid_h);
        }
        cv
    }

    /// The figure as PNG bytes.
    pub fn png(&self) -> Vec<u8> {
        self.render().png()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::COLOURS;

    fn figure(labels: [&str; 2]) -> Figure {
        let x = [0.0, 1.0, 2.0];
        let mut f = Figure::new("TITLE", 2, 1, 600.0, 400.0);
        for (col, label) in labels.iter().enumerate() {
            let curves = [
                Curve::line(&x, vec![0.0, 1.0, 0.5], COLOURS[0], label),
                Curve::dashed(&x, vec![0.2, 0.8, 0.4], COLOURS[2], ""),
            ];
            f.panel(
                col,
                0,
                &Axes::from_title("Y (M) VS X (S)", false, false),
                &curves,
            );
        }
        f
    }

    #[test]
    fn the_same_legend_in_every_panel_is_drawn_once() {
        let shared = figure(["run a", "run a"]);
        assert_eq!(shared.shared_legend().map(|e| e.len()), Some(1));
        let own = figure(["run a", "run b"]);
        assert!(own.shared_legend().is_none());
        // 1600 wide, cells 800 x 533 under the heading; a shared legend
        // adds a row under the grid.
        let (a, b) = (shared.render(), own.render());
        assert_eq!((a.width(), b.width()), (FIGURE_WIDTH, FIGURE_WIDTH));
        let grid = heading_height(FIGURE_WIDTH) + 533;
        assert!(
            (b.height() as i64 - grid as i64).abs() <= 1,
            "{}",
            b.height()
        );
        assert!(
            a.height() > b.height() + 20,
            "{} {}",
            a.height(),
            b.height()
        );
        assert_eq!(&a.png()[..8], b"\x89PNG\r\n\x1a\n");
    }
}
