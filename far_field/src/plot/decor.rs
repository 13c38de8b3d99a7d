//! The text and legend around a plot area: tick labels (powers of ten with
//! raised exponents, thinned where they would touch), the legend laid out
//! in rows under the axes, and a figure's heading.

use super::axis::TickLabel;
use super::canvas::{Align, Canvas, Rgb};
use super::layout::{dashes, fit, Style, BAND, BAND_EDGE, INK};

/// Width of a tick label set at `size`.
pub fn label_width(cv: &mut Canvas, l: &TickLabel, size: f64) -> f64 {
    match l.exponent {
        None => cv.text_width(&l.mantissa, size),
        Some(e) => {
            cv.text_width(&format!("{}10", l.mantissa), size)
                + cv.text_width(&exponent(e), 0.7 * size)
                + 0.08 * size
        }
    }
}

fn exponent(e: i32) -> String {
    e.to_string().replace('-', "\u{2212}")
}

/// Draw a tick label with its baseline at `y`.
pub fn draw_label(cv: &mut Canvas, x: f64, y: f64, l: &TickLabel, size: f64, align: Align) {
    let w = label_width(cv, l, size);
    let left = match align {
        Align::Left => x,
        Align::Centre => x - w / 2.0,
        Align::Right => x - w,
    };
    match l.exponent {
        None => cv.text(left, y, &l.mantissa, size, INK, Align::Left),
        Some(e) => {
            let base = format!("{}10", l.mantissa);
            cv.text(left, y, &base, size, INK, Align::Left);
            let at = left + cv.text_width(&base, size) + 0.08 * size;
            let raised = y - 0.42 * size;
            cv.text(at, raised, &exponent(e), 0.7 * size, INK, Align::Left);
        }
    }
}

/// The label `×10^e` of an axis labelled in units of 10^e.
pub fn unit_label(e: i32) -> TickLabel {
    TickLabel {
        mantissa: "\u{00d7}".into(),
        exponent: Some(e),
    }
}

/// The smallest k such that keeping every k-th of `n` labels leaves
/// neighbours `i`, `j` that `fits`.
pub fn every(n: usize, fits: impl Fn(usize, usize) -> bool) -> usize {
    (1..n.max(2))
        .find(|&k| (k..n).step_by(k).all(|i| fits(i - k, i)))
        .unwrap_or(n.max(1))
}

/// What a legend entry shows before its text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Swatch {
    /// A short solid line.
    Line(Rgb),
    /// A short dashed line.
    Dashed(Rgb),
    /// A marker.
    Points(Rgb),
    /// A patch of shading.
    Band,
}

/// Legend entries laid out in rows, left to right.
#[derive(Clone, Debug)]
pub struct Legend<'a> {
    entries: Vec<(Swatch, &'a str)>,
    /// Per row: (entry, left edge, width).
    rows: Vec<Vec<(usize, f64, f64)>>,
    st: Style,
}

impl<'a> Legend<'a> {
    /// Lay `entries` out in rows from `left`, wrapping before `right`.
    pub fn new(
        cv: &mut Canvas,
        entries: Vec<(Swatch, &'a str)>,
        left: f64,
        right: f64,
        st: Style,
    ) -> Self {
        let mut rows: Vec<Vec<(usize, f64, f64)>> = Vec::new();
        let mut at = left;
        for (k, (_, text)) in entries.iter().enumerate() {
            let width = 2.4 * st.legend + cv.text_width(text, st.legend);
            if rows.is_empty() || (at + width > right && at > left) {
                rows.push(Vec::new());
                at = left;
            }
            rows.last_mut().expect("a row").push((k, at, width));
            at += width + 1.2 * st.legend;
        }
        Legend { entries, rows, st }
    }

    /// The same rows, each centred between `left` and `right`.
    pub fn centred(mut self, left: f64, right: f64) -> Self {
        for row in &mut self.rows {
            let (first, last) = (row[0], row[row.len() - 1]);
            let shift = ((right - left) - (last.1 + last.2 - first.1)) / 2.0 + left - first.1;
            for e in row.iter_mut() {
                e.1 += shift.max(0.0);
            }
        }
        self
    }

    /// Height of the rows.
    pub fn height(&self) -> f64 {
        self.rows.len() as f64 * 1.45 * self.st.legend
    }

    /// Draw the rows from `top` down.
    pub fn draw(&self, cv: &mut Canvas, top: f64) {
        let st = &self.st;
        let sample = 2.0 * st.legend;
        for (n, row) in self.rows.iter().enumerate() {
            let y = top + (n as f64 + 0.5) * 1.45 * st.legend;
            for &(k, a, _) in row {
                let (swatch, text) = self.entries[k];
                let z = a + sample;
                match swatch {
                    Swatch::Line(c) => cv.line(a, y, z, y, st.line, c),
                    Swatch::Dashed(c) => {
                        for d in dashes(&[(a, y), (z, y)], 0.42 * sample, 0.16 * sample) {
                            cv.polyline(&d, st.line, c);
                        }
                    }
                    Swatch::Points(c) => cv.disk((a + z) / 2.0, y, st.marker, c),
                    Swatch::Band => {
                        let hh = 0.38 * st.legend;
                        cv.rect(a, y - hh, z, y + hh, BAND);
                        cv.vline(a, y - hh, y + hh, st.grid * 1.5, BAND_EDGE);
                        cv.vline(z, y - hh, y + hh, st.grid * 1.5, BAND_EDGE);
                    }
                }
                let (tx, ty) = (z + 0.4 * st.legend, y + 0.315 * st.legend);
                cv.text(tx, ty, text, st.legend, INK, Align::Left);
            }
        }
    }
}

/// Height of a figure's heading band on a canvas `width` wide.
pub fn heading_height(width: u32) -> u32 {
    let st = Style::for_width(width);
    (1.9 * st.heading).round() as u32
}

/// A figure's heading, centred at the top of the canvas.
pub fn heading(cv: &mut Canvas, title: &str) {
    let st = Style::for_width(cv.width());
    let w = cv.width() as f64;
    let (s, size) = fit(cv, title, st.heading, w - 2.0 * st.pad);
    cv.text(w / 2.0, 1.15 * st.heading, &s, size, INK, Align::Centre);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_thinned_until_they_fit() {
        assert_eq!(every(6, |_, _| true), 1);
        assert_eq!(every(6, |i, j| j - i >= 2), 2);
        assert_eq!(every(1, |_, _| false), 1);
    }

    #[test]
    fn legend_entries_wrap_into_rows() {
        let mut cv = Canvas::new(1600, 200);
        let st = Style::for_width(1600);
        let entries = vec![(Swatch::Line([0, 0, 0]), "a label of some length"); 6];
        let one = Legend::new(&mut cv, entries.clone(), 0.0, 1600.0, st);
        let narrow = Legend::new(&mut cv, entries, 0.0, 500.0, st);
        assert!(one.rows.len() < narrow.rows.len(), "{:?}", one.rows);
        for legend in [&one, &narrow] {
            let order: Vec<usize> = legend.rows.iter().flatten().map(|e| e.0).collect();
            assert_eq!(order, [0, 1, 2, 3, 4, 5]);
        }
        // A row holds what fits in it, and starts at the left edge.
        for row in &narrow.rows {
            assert_eq!(row[0].1, 0.0);
            let end = row.last().unwrap();
            assert!(row.len() == 1 || end.1 + end.2 <= 500.0, "{row:?}");
        }
        // Centred: the same margin on both sides.
        let c = narrow.clone().centred(0.0, 1000.0);
        for row in &c.rows {
            let end = row.last().unwrap();
            assert!(
                (row[0].1 - (1000.0 - end.1 - end.2)).abs() < 1e-9,
                "{row:?}"
            );
        }
        assert!(narrow.height() > one.height());
    }
}
