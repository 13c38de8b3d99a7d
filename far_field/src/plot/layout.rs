//! Layout helpers for panels: sizes that scale with the figure, text fitted
//! to a width, polylines clipped to the plot area and cut into dashes.

use super::canvas::{Canvas, Rgb};

/// A pixel position.
pub type Point = (f64, f64);

/// Text.
pub const INK: Rgb = [0, 0, 0];
/// Frame and ticks.
pub const AXIS: Rgb = [40, 40, 40];
/// Grid lines at the major ticks.
pub const GRID: Rgb = [226, 226, 226];
/// The zero line of a linear y axis.
pub const ZERO: Rgb = [175, 175, 175];
/// A shaded band.
pub const BAND: Rgb = [255, 238, 200];
/// The edges of a shaded band.
pub const BAND_EDGE: Rgb = [230, 180, 100];

/// Sizes in output pixels for a canvas of a given width.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Tick-label text.
    pub tick: f64,
    /// Axis-label text.
    pub label: f64,
    /// Panel-title text.
    pub title: f64,
    /// Legend text.
    pub legend: f64,
    /// Figure-heading text.
    pub heading: f64,
    /// Curve line width.
    pub line: f64,
    /// Frame and tick line width.
    pub frame: f64,
    /// Grid line width.
    pub grid: f64,
    /// Major tick length.
    pub major: f64,
    /// Minor tick length.
    pub minor: f64,
    /// Marker radius.
    pub marker: f64,
    /// Padding inside a panel's cell.
    pub pad: f64,
    /// Dash length.
    pub dash_on: f64,
    /// Gap between dashes.
    pub dash_off: f64,
}

impl Style {
    /// Sizes for a canvas `width` pixels wide (those below for 1600).
    pub fn for_width(width: u32) -> Style {
        let k = (width as f64 / 1600.0).clamp(0.5, 1.5);
        Style {
            tick: 24.0 * k,
            label: 26.0 * k,
            title: 26.0 * k,
            legend: 23.0 * k,
            heading: 30.0 * k,
            line: 2.4 * k,
            frame: 1.6 * k,
            grid: 1.2 * k,
            major: 9.0 * k,
            minor: 5.0 * k,
            marker: 5.0 * k,
            pad: 11.0 * k,
            dash_on: 12.0 * k,
            dash_off: 7.0 * k,
        }
    }
}

/// `s` at `size`, or smaller (down to 70 %) to fit `max_w`; cut short with
/// an ellipsis where even that is too wide.
pub fn fit(cv: &mut Canvas, s: &str, size: f64, max_w: f64) -> (String, f64) {
    let w = cv.text_width(s, size);
    if s.is_empty() || w <= max_w {
        return (s.to_string(), size);
    }
    if w * 0.7 <= max_w {
        return (s.to_string(), size * max_w / w);
    }
    let small = 0.7 * size;
    let chars: Vec<char> = s.chars().collect();
    for n in (0..chars.len()).rev() {
        let t: String = chars[..n].iter().collect::<String>() + "\u{2026}";
        if cv.text_width(&t, small) <= max_w {
            return (t, small);
        }
    }
    (String::new(), small)
}

/// `s` in at most two lines that fit `max_w`: one line at `size` (or down
/// to 85 % of it), else two lines split at the space that balances them
/// (down to 70 %), else one line as [`fit`] makes it.
pub fn fit_lines(cv: &mut Canvas, s: &str, size: f64, max_w: f64) -> (Vec<String>, f64) {
    let w = cv.text_width(s, size);
    if w <= max_w || w * 0.85 <= max_w {
        return (vec![s.to_string()], size * (max_w / w).min(1.0));
    }
    let best = s
        .char_indices()
        .filter(|(_, c)| *c == ' ')
        .map(|(i, _)| {
            let (a, b) = (s[..i].trim_end(), s[i..].trim_start());
            (cv.text_width(a, size).max(cv.text_width(b, size)), a, b)
        })
        .min_by(|p, q| p.0.total_cmp(&q.0));
    if let Some((w2, a, b)) = best {
        if w2 * 0.7 <= max_w {
            let size = size * (max_w / w2).min(1.0);
            return (vec![a.to_string(), b.to_string()], size);
        }
    }
    let (one, size) = fit(cv, s, size, max_w);
    (vec![one], size)
}

/// The part of the segment `p`-`q` inside `rect` = (left, top, right,
/// bottom) (Liang-Barsky).
fn clip_segment(p: Point, q: Point, rect: (f64, f64, f64, f64)) -> Option<(Point, Point)> {
    let (l, t, r, b) = rect;
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (den, num) in [(-dx, p.0 - l), (dx, r - p.0), (-dy, p.1 - t), (dy, b - p.1)] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let s = num / den;
            if den < 0.0 {
                t0 = t0.max(s);
            } else {
                t1 = t1.min(s);
            }
        }
    }
    (t0 <= t1).then_some((
        (p.0 + t0 * dx, p.1 + t0 * dy),
        (p.0 + t1 * dx, p.1 + t1 * dy),
    ))
}

/// The pieces of a polyline inside `rect`; a single point inside is a
/// piece of one point.
pub fn clip(points: &[Point], rect: (f64, f64, f64, f64)) -> Vec<Vec<Point>> {
    let (l, t, r, b) = rect;
    let mut out: Vec<Vec<Point>> = Vec::new();
    if let [p] = points {
        if p.0 >= l && p.0 <= r && p.1 >= t && p.1 <= b {
            out.push(vec![*p]);
        }
        return out;
    }
    let mut open = false;
    for s in points.windows(2) {
        match clip_segment(s[0], s[1], rect) {
            Some((a, z)) => {
                if !(open && a == s[0]) {
                    out.push(vec![a]);
                }
                out.last_mut().expect("a piece").push(z);
                // The next segment continues this piece where its end was
                // not cut.
                open = z == s[1];
            }
            None => open = false,
        }
    }
    out
}

/// A polyline cut into dashes `on` long with gaps `off` long, the pattern
/// running on along the whole line.
pub fn dashes(points: &[Point], on: f64, off: f64) -> Vec<Vec<Point>> {
    let mut out = Vec::new();
    let (mut drawing, mut left) = (true, on);
    let mut cur: Vec<Point> = points.first().copied().into_iter().collect();
    for s in points.windows(2) {
        let (mut p, q) = (s[0], s[1]);
        loop {
            let d = (q.0 - p.0).hypot(q.1 - p.1);
            if d <= left {
                left -= d;
                if drawing {
                    cur.push(q);
                }
                break;
            }
            let f = left / d;
            p = (p.0 + f * (q.0 - p.0), p.1 + f * (q.1 - p.1));
            if drawing {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![p];
            }
            drawing = !drawing;
            left = if drawing { on } else { off };
        }
    }
    if drawing && cur.len() > 1 {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polylines_are_clipped_to_the_rectangle() {
        let rect = (0.0, 0.0, 10.0, 10.0);
        // In, out over the top, back in: two pieces, cut at y = 0.
        let p = clip(&[(2.0, 5.0), (4.0, -5.0), (6.0, 5.0), (8.0, 6.0)], rect);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!(p[0], vec![(2.0, 5.0), (3.0, 0.0)]);
        assert_eq!(p[1], vec![(5.0, 0.0), (6.0, 5.0), (8.0, 6.0)]);
        assert!(clip(&[(-5.0, -5.0), (-1.0, 20.0)], rect).is_empty());
        assert_eq!(clip(&[(1.0, 1.0)], rect).len(), 1);
    }

    #[test]
    fn dashes_alternate_along_the_whole_line() {
        let d = dashes(&[(0.0, 0.0), (5.0, 0.0), (30.0, 0.0)], 8.0, 4.0);
        // 0-8, 12-20, 24-30.
        assert_eq!(d.len(), 3, "{d:?}");
        assert_eq!(d[0], vec![(0.0, 0.0), (5.0, 0.0), (8.0, 0.0)]);
        assert_eq!(d[1], vec![(12.0, 0.0), (20.0, 0.0)]);
        assert_eq!(d[2], vec![(24.0, 0.0), (30.0, 0.0)]);
    }
}
