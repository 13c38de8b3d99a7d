//! The raster every figure is drawn on.
//!
//! Drawing is done by `plotters`' bitmap backend into an RGB buffer
//! [`SUPERSAMPLE`] times finer than the output in each direction; the PNG
//! is the box-filtered average of each `SUPERSAMPLE x SUPERSAMPLE` block.
//! That antialiases everything alike (thick lines, joins, markers, filled
//! bands, text) and lets lines have fractional widths; plotters alone
//! antialiases only 1-pixel lines.
//!
//! Text is set in DejaVu Sans, embedded in the binary (`assets/`, licence
//! beside it) and registered with plotters' `ab_glyph` font backend: no
//! system font is looked up at run time, so a figure renders the same on
//! every machine (a headless cluster node included) and the PNG bytes are
//! a function of the data only.
//!
//! Coordinates given to [`Canvas`] are output pixels (`f64`), x to the
//! right and y down from the top-left corner.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontFamily, FontStyle, FontTransform};
use std::sync::Once;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Drawing resolution over output resolution, per direction.
pub const SUPERSAMPLE: u32 = 3;

/// DejaVu Sans 2.37 (Bitstream Vera licence, `assets/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The name the embedded font is registered under.
const FAMILY: &str = "DejaVu Sans";

/// Register the embedded font with plotters, once per process.
fn register_embedded_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if register_font(FAMILY, FontStyle::Normal, FONT).is_err() {
            panic!("the embedded DejaVu Sans font does not parse");
        }
    });
}

/// Horizontal alignment of a line of text on its anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// The anchor is the text's left end.
    Left,
    /// The anchor is the text's middle.
    Centre,
    /// The anchor is the text's right end.
    Right,
}

/// A white RGB canvas of `width` x `height` output pixels.
#[derive(Debug, Clone)]
pub struct Canvas {
    width: u32,
    height: u32,
    /// Row-major RGB at `SUPERSAMPLE` times the output resolution.
    fine: Vec<u8>,
}

fn colour(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Output pixels to drawing pixels.
fn px(v: f64) -> i32 {
    (v * SUPERSAMPLE as f64).round() as i32
}

fn font(size: f64) -> FontDesc<'static> {
    FontDesc::new(
        FontFamily::Name(FAMILY),
        size * SUPERSAMPLE as f64,
        FontStyle::Normal,
    )
}

impl Canvas {
    /// A white canvas.
    pub fn new(width: u32, height: u32) -> Self {
        register_embedded_font();
        let (w, h) = (width.max(1), height.max(1));
        Self {
            width: w,
            height: h,
            fine: vec![255; (w * h * 3 * SUPERSAMPLE * SUPERSAMPLE) as usize],
        }
    }

    /// Width, output pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height, output pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    fn area(&mut self) -> DrawingArea<BitMapBackend<'_>, Shift> {
        let size = (self.width * SUPERSAMPLE, self.height * SUPERSAMPLE);
        BitMapBackend::with_buffer(&mut self.fine, size).into_drawing_area()
    }

    /// A filled axis-parallel rectangle between two corners.
    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb) {
        let (a, b) = (px(x0.min(x1)), px(y0.min(y1)));
        let (e, f) = (px(x0.max(x1)) - 1, px(y0.max(y1)) - 1);
        if e < a || f < b {
            return;
        }
        let style = colour(c).filled();
        let r = self.area().draw(&Rectangle::new([(a, b), (e, f)], style));
        debug_assert!(r.is_ok(), "{r:?}");
    }

    /// A horizontal line `width` thick centred on `y`.
    pub fn hline(&mut self, x0: f64, x1: f64, y: f64, width: f64, c: Rgb) {
        self.rect(x0, y - width / 2.0, x1, y + width / 2.0, c);
    }

    /// A vertical line `width` thick centred on `x`.
    pub fn vline(&mut self, x: f64, y0: f64, y1: f64, width: f64, c: Rgb) {
        self.rect(x - width / 2.0, y0, x + width / 2.0, y1, c);
    }

    /// A filled disk.
    pub fn disk(&mut self, x: f64, y: f64, radius: f64, c: Rgb) {
        let r = px(radius).max(1);
        let res = self
            .area()
            .draw(&Circle::new((px(x), px(y)), r, colour(c).filled()));
        debug_assert!(res.is_ok(), "{res:?}");
    }

    /// A line `width` thick with round joins and ends through `points`.
    pub fn polyline(&mut self, points: &[(f64, f64)], width: f64, c: Rgb) {
        let half = width * SUPERSAMPLE as f64 / 2.0;
        let r = (half.round() as i32).max(1);
        let style = colour(c).filled();
        let area = self.area();
        let fine: Vec<(f64, f64)> = points
            .iter()
            .map(|p| (p.0 * SUPERSAMPLE as f64, p.1 * SUPERSAMPLE as f64))
            .collect();
        for (k, p) in fine.iter().enumerate() {
            // Round joins and ends: a disk at every vertex.
            let res = area.draw(&Circle::new(
                (p.0.round() as i32, p.1.round() as i32),
                r,
                style,
            ));
            debug_assert!(res.is_ok(), "{res:?}");
            let Some(q) = fine.get(k + 1) else { break };
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let len = dx.hypot(dy);
            if len < 1e-9 {
                continue;
            }
            let (nx, ny) = (-dy / len * half, dx / len * half);
            let quad: Vec<(i32, i32)> = [
                (p.0 + nx, p.1 + ny),
                (q.0 + nx, q.1 + ny),
                (q.0 - nx, q.1 - ny),
                (p.0 - nx, p.1 - ny),
            ]
            .iter()
            .map(|v| (v.0.round() as i32, v.1.round() as i32))
            .collect();
            let res = area.draw(&Polygon::new(quad, style));
            debug_assert!(res.is_ok(), "{res:?}");
        }
    }

    /// A straight line `width` thick.
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, width: f64, c: Rgb) {
        self.polyline(&[(x0, y0), (x1, y1)], width, c);
    }

    /// Width of `s` set at `size` pixels, output pixels.
    pub fn text_width(&mut self, s: &str, size: f64) -> f64 {
        if s.is_empty() {
            return 0.0;
        }
        let style = TextStyle::from(font(size));
        match self.area().estimate_text_size(s, &style) {
            Ok((w, _)) => w as f64 / SUPERSAMPLE as f64,
            Err(_) => 0.0,
        }
    }

    /// A line of text `size` pixels high (the font's em box over 1.16) with
    /// its baseline at `y`, aligned on `x`.
    pub fn text(&mut self, x: f64, y: f64, s: &str, size: f64, c: Rgb, align: Align) {
        if s.is_empty() {
            return;
        }
        let h = match align {
            Align::Left => HPos::Left,
            Align::Centre => HPos::Center,
            Align::Right => HPos::Right,
        };
        // plotters' ab_glyph backend puts the baseline half the size below
        // the top of the layout box.
        let style = font(size).color(&colour(c)).pos(Pos::new(h, VPos::Top));
        let top = px(y) - (size * SUPERSAMPLE as f64 / 2.0).round() as i32;
        let r = self.area().draw_text(s, &style, (px(x), top));
        debug_assert!(r.is_ok(), "{r:?}");
    }

    /// A line of text read bottom to top (a y-axis label): its baseline at
    /// `x`, centred on `y`.
    pub fn text_up(&mut self, x: f64, y: f64, s: &str, size: f64, c: Rgb) {
        if s.is_empty() {
            return;
        }
        let style = font(size)
            .transform(FontTransform::Rotate270)
            .color(&colour(c))
            .pos(Pos::new(HPos::Center, VPos::Top));
        let left = px(x) - (size * SUPERSAMPLE as f64 / 2.0).round() as i32;
        let r = self.area().draw_text(s, &style, (left, px(y)));
        debug_assert!(r.is_ok(), "{r:?}");
    }

    /// The output pixels, row-major RGB: each the mean of its
    /// `SUPERSAMPLE x SUPERSAMPLE` block.
    pub fn pixels(&self) -> Vec<u8> {
        let s = SUPERSAMPLE as usize;
        let (w, h) = (self.width as usize, self.height as usize);
        let row = w * s * 3;
        let mut out = vec![0u8; w * h * 3];
        let n = (s * s) as u32;
        for y in 0..h {
            for x in 0..w {
                for ch in 0..3 {
                    let mut sum = 0u32;
                    for dy in 0..s {
                        let base = (y * s + dy) * row + x * s * 3 + ch;
                        for dx in 0..s {
                            sum += self.fine[base + dx * 3] as u32;
                        }
                    }
                    out[(y * w + x) * 3 + ch] = ((sum + n / 2) / n) as u8;
                }
            }
        }
        out
    }

    /// PNG bytes of the canvas (8-bit RGB).
    pub fn png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Balanced);
        // Writing to a Vec fails only on a size mismatch, which the
        // buffer's construction rules out.
        let mut w = enc.write_header().expect("PNG header to memory");
        w.write_image_data(&self.pixels())
            .expect("PNG data to memory");
        w.finish().expect("PNG end to memory");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ink(cv: &Canvas) -> usize {
        cv.pixels()
            .chunks(3)
            .filter(|p| p != &[255, 255, 255])
            .count()
    }

    #[test]
    fn text_is_drawn_in_the_embedded_font() {
        let mut cv = Canvas::new(200, 60);
        let w = cv.text_width("Time (ms)", 20.0);
        assert!(w > 60.0 && w < 120.0, "{w}");
        assert_eq!(ink(&cv), 0);
        cv.text(10.0, 30.0, "Time (ms)", 20.0, [0, 0, 0], Align::Left);
        let n = ink(&cv);
        assert!(n > 150, "{n}");
        // The ink sits on the baseline: caps above it, nothing far below.
        let px = cv.pixels();
        let dark_rows: Vec<usize> = (0..60)
            .filter(|y| (0..200).any(|x| px[(y * 200 + x) * 3] < 128))
            .collect();
        let (top, bottom) = (dark_rows[0], *dark_rows.last().unwrap());
        assert!((13..=18).contains(&top), "{top}");
        assert!((30..=36).contains(&bottom), "{bottom}");
    }

    #[test]
    fn thick_lines_cover_their_width() {
        let mut cv = Canvas::new(100, 100);
        cv.line(10.0, 50.0, 90.0, 50.0, 4.0, [0, 0, 0]);
        let px = cv.pixels();
        let at = |x: usize, y: usize| px[(y * 100 + x) * 3];
        assert!(at(50, 49) < 20 && at(50, 50) < 20);
        assert_eq!(at(50, 45), 255);
        // Antialiased ends: partial coverage somewhere along the diagonal.
        let mut cv = Canvas::new(100, 100);
        cv.line(10.0, 10.0, 90.0, 60.0, 2.0, [0, 0, 0]);
        let grey = cv
            .pixels()
            .chunks(3)
            .filter(|p| p[0] > 30 && p[0] < 225)
            .count();
        assert!(grey > 50, "{grey}");
    }
}
