//! The frame payload layout and read-only views of frames.
//!
//! # Payload layout
//! One flat `[f64]` of `9 * n_faces_total` values. Surfaces follow in
//! handshake order; within a surface come three blocks of `3 * n_faces`
//! values each, in the order traction (Pa), velocity (m/s), displacement (m);
//! within a block, face after face, each as x, y, z. So every
//! (surface, field) block is one contiguous `(n_faces, 3)` row-major array,
//! the shape of `/coupling/<surface>/<field>` at one time in the run file.

use std::ops::Range;

use crate::handshake::Handshake;
use crate::protocol::FrameHeader;

/// One of the three sampled fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// Traction on the face, Pa.
    Traction,
    /// Velocity at the face, m/s.
    Velocity,
    /// Displacement of the face, m.
    Displacement,
}

impl Field {
    /// The three fields in payload order.
    pub const ALL: [Field; 3] = [Field::Traction, Field::Velocity, Field::Displacement];

    /// Index in payload order (0, 1, 2).
    pub fn index(self) -> usize {
        match self {
            Field::Traction => 0,
            Field::Velocity => 1,
            Field::Displacement => 2,
        }
    }

    /// Lower-case name, as in the run file.
    pub fn name(self) -> &'static str {
        match self {
            Field::Traction => "traction",
            Field::Velocity => "velocity",
            Field::Displacement => "displacement",
        }
    }
}

/// Where each (surface, field) block lies in the payload.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameLayout {
    names: Vec<String>,
    n_faces: Vec<usize>,
    starts: Vec<usize>,
    total: usize,
}

impl FrameLayout {
    /// The layout for the surfaces of `h`.
    pub fn from_handshake(h: &Handshake) -> Self {
        let names = h.surfaces.iter().map(|s| s.name.clone()).collect();
        let n_faces: Vec<usize> = h.surfaces.iter().map(|s| s.n_faces()).collect();
        let mut starts = Vec::with_capacity(n_faces.len());
        let mut total = 0;
        for n in &n_faces {
            starts.push(total);
            total += 9 * n;
        }
        Self {
            names,
            n_faces,
            starts,
            total,
        }
    }

    /// Number of surfaces.
    pub fn n_surfaces(&self) -> usize {
        self.n_faces.len()
    }

    /// Number of faces of surface `s`. Panics if `s >= n_surfaces()`.
    pub fn n_faces(&self, s: usize) -> usize {
        self.n_faces[s]
    }

    /// Name of surface `s`. Panics if `s >= n_surfaces()`.
    pub fn name(&self, s: usize) -> &str {
        &self.names[s]
    }

    /// Index of the surface called `name`.
    pub fn surface_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Values in one data frame (`9 * n_faces_total`).
    pub fn total_values(&self) -> usize {
        self.total
    }

    /// Bytes of one data frame's payload.
    pub fn payload_bytes(&self) -> usize {
        self.total * std::mem::size_of::<f64>()
    }

    /// The payload range of (surface `s`, `field`): `3 * n_faces(s)` values.
    /// Panics if `s >= n_surfaces()`.
    pub fn range(&self, s: usize, field: Field) -> Range<usize> {
        let len = 3 * self.n_faces[s];
        let start = self.starts[s] + field.index() * len;
        start..start + len
    }
}

/// A read-only view of one data frame: header, layout and payload.
#[derive(Debug, Clone, Copy)]
pub struct FrameView<'a> {
    /// The frame header.
    pub header: FrameHeader,
    /// The layout of `data`.
    pub layout: &'a FrameLayout,
    /// The whole payload (`layout.total_values()` values).
    pub data: &'a [f64],
}

impl<'a> FrameView<'a> {
    /// Sequence number.
    pub fn seq(&self) -> u64 {
        self.header.seq
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.header.time
    }

    /// The `(n_faces, 3)` row-major block of `field` on surface `s`.
    /// Panics if `s >= layout.n_surfaces()`.
    pub fn block(&self, s: usize, field: Field) -> &'a [f64] {
        &self.data[self.layout.range(s, field)]
    }

    /// The value triple of `field` at `face` of surface `s`.
    pub fn face(&self, s: usize, field: Field, face: usize) -> [f64; 3] {
        let b = self.block(s, field);
        [b[3 * face], b[3 * face + 1], b[3 * face + 2]]
    }

    /// A copy of this frame.
    pub fn to_owned(&self) -> OwnedFrame {
        OwnedFrame {
            header: self.header,
            data: self.data.to_vec(),
        }
    }
}

/// A frame copied out of shared memory (for collecting or replaying).
#[derive(Debug, Clone, PartialEq)]
pub struct OwnedFrame {
    /// The frame header.
    pub header: FrameHeader,
    /// The payload, laid out as in [`FrameLayout`].
    pub data: Vec<f64>,
}

impl OwnedFrame {
    /// A view of this frame with `layout` (which must be the one it was sent with).
    pub fn view<'a>(&'a self, layout: &'a FrameLayout) -> FrameView<'a> {
        FrameView {
            header: self.header,
            layout,
            data: &self.data,
        }
    }
}

/// Receives every frame the producer sends, before it is sent (a recording
/// hook; the root crate's live stream passes none: it records `/coupling`
/// from the near field's observer instead).
///
/// Calls: `begin` once at initialize (after the consumer accepted),
/// `record` once per data frame in sequence order, `end` once at finalize.
/// An error stops the stream: the frame is not sent.
pub trait FrameSink {
    /// The run's handshake, before the first frame.
    fn begin(&mut self, handshake: &Handshake) -> Result<(), String>;
    /// One data frame, read zero-copy from the loaned sample.
    fn record(&mut self, frame: &FrameView<'_>) -> Result<(), String>;
    /// After the last frame; `frames` data frames were recorded.
    fn end(&mut self, frames: u64) -> Result<(), String>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fake::analytic_handshake;

    #[test]
    fn blocks_tile_the_payload() {
        let l = FrameLayout::from_handshake(&analytic_handshake("t", &[2, 3]));
        assert_eq!(l.total_values(), 45);
        let mut next = 0;
        for s in 0..2 {
            for f in Field::ALL {
                let r = l.range(s, f);
                assert_eq!(r.start, next);
                assert_eq!(r.len(), 3 * l.n_faces(s));
                next = r.end;
            }
        }
        assert_eq!(next, 45);
    }
}
