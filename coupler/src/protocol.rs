//! Wire format: the protocol version, the frame header and the JSON control
//! messages (handshake envelope, consumer replies).
//!
//! # Frames
//! A frame is one iceoryx2 sample of the `frames` service: a [`FrameHeader`]
//! (iceoryx2 user header) and a flat `[f64]` payload. A data frame carries
//! exactly [`crate::FrameLayout::total_values`] values; end and abort frames
//! carry none. The payload layout is documented on [`crate::FrameLayout`].
//!
//! # Control messages
//! The handshake travels producer -> consumer as JSON on the `control`
//! service inside an [`Envelope`]; the consumer answers on `reply` with a
//! [`Reply`]. The envelope head (`protocol`, `version`) is read before the
//! body, so a consumer of another version can still refuse with a clear reason.

use iceoryx2::prelude::*;
use serde::{Deserialize, Serialize};

use crate::handshake::Handshake;

/// The version of this protocol. Bump it whenever [`FrameHeader`], the payload
/// layout or the handshake's fields change.
pub const PROTOCOL_VERSION: u32 = 1;

/// The `protocol` field of every envelope and reply.
pub const PROTOCOL_NAME: &str = "cosim-coupler";

/// What a frame is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    /// Boundary data of one coupling step.
    Data,
    /// End of stream: no frame follows. Its time is the last data frame's time.
    End,
    /// The producer gave up; the reason was sent on the control service just before.
    Abort,
}

impl FrameKind {
    /// The wire code of this kind.
    pub fn code(self) -> u32 {
        match self {
            FrameKind::Data => 1,
            FrameKind::End => 2,
            FrameKind::Abort => 3,
        }
    }

    /// The kind for a wire code, `None` for an unknown code.
    pub fn from_code(code: u32) -> Option<Self> {
        match code {
            1 => Some(FrameKind::Data),
            2 => Some(FrameKind::End),
            3 => Some(FrameKind::Abort),
            _ => None,
        }
    }
}

/// The iceoryx2 user header of every frame sample (`repr(C)`, 32 bytes).
/// (`Default`, required by iceoryx2 for loans, is an invalid kind 0 header;
/// the producer always overwrites it.)
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("cosim_coupler_FrameHeader_v1")]
pub struct FrameHeader {
    /// Sequence number: 0 for the first frame, +1 for every frame (end/abort included).
    pub seq: u64,
    /// Simulated time of the sampled boundary data, s (the last data time for end/abort).
    pub time: f64,
    /// Number of `f64` values in the payload (the layout's total for data, 0 otherwise).
    pub n_values: u64,
    /// [`FrameKind::code`].
    pub kind: u32,
    /// Always [`PROTOCOL_VERSION`]; checked on every frame.
    pub version: u32,
}

impl FrameHeader {
    /// A header of this protocol version.
    pub fn new(seq: u64, time: f64, kind: FrameKind, n_values: usize) -> Self {
        Self {
            seq,
            time,
            n_values: n_values as u64,
            kind: kind.code(),
            version: PROTOCOL_VERSION,
        }
    }
}

/// The first fields of an [`Envelope`]: read alone so that any version parses.
#[derive(Debug, Clone, Deserialize)]
pub struct EnvelopeHead {
    /// Must be [`PROTOCOL_NAME`].
    pub protocol: String,
    /// The producer's [`PROTOCOL_VERSION`].
    pub version: u32,
}

/// Producer -> consumer on the control service.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Envelope {
    /// [`PROTOCOL_NAME`].
    pub protocol: String,
    /// The producer's [`PROTOCOL_VERSION`].
    pub version: u32,
    /// What the envelope carries.
    pub body: ControlBody,
}

/// The content of an [`Envelope`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControlBody {
    /// The handshake, sent once at initialize.
    Handshake {
        /// The producer's iceoryx2 node id (decimal), used by the consumer for liveness checks.
        producer_node: String,
        /// Run metadata and geometry (boxed: it is large).
        handshake: Box<Handshake>,
    },
    /// Why the producer aborts; an abort frame follows.
    Abort {
        /// Human-readable reason.
        reason: String,
    },
}

/// Consumer -> producer on the reply service.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Reply {
    /// The handshake matches; frames may flow.
    Accepted {
        /// [`PROTOCOL_VERSION`] of the consumer.
        version: u32,
        /// The consumer's iceoryx2 node id (decimal), used by the producer for liveness checks.
        consumer_node: String,
        /// The consumer's frame queue depth: the producer never has more frames in flight.
        buffer_frames: usize,
    },
    /// The handshake does not match; both sides stop.
    Refused {
        /// [`PROTOCOL_VERSION`] of the consumer.
        version: u32,
        /// Every mismatch, "what was expected, what came".
        reason: String,
    },
    /// The consumer gives up mid-stream (e.g. the far field found a surface it
    /// cannot use, or its accumulator failed).
    Abort {
        /// Human-readable reason.
        reason: String,
    },
}

impl Envelope {
    /// An envelope of this protocol version.
    pub fn new(body: ControlBody) -> Self {
        Self {
            protocol: PROTOCOL_NAME.to_string(),
            version: PROTOCOL_VERSION,
            body,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kind_codes_round_trip() {
        for k in [FrameKind::Data, FrameKind::End, FrameKind::Abort] {
            assert_eq!(FrameKind::from_code(k.code()), Some(k));
        }
        assert_eq!(FrameKind::from_code(0), None);
    }

    #[test]
    fn header_is_32_bytes() {
        assert_eq!(std::mem::size_of::<FrameHeader>(), 32);
    }

    #[test]
    fn reply_json_is_tagged() {
        let r = Reply::Refused {
            version: 1,
            reason: "x".into(),
        };
        let s = serde_json::to_string(&r).unwrap();
        assert!(s.contains("\"kind\":\"refused\""), "{s}");
        assert_eq!(serde_json::from_str::<Reply>(&s).unwrap(), r);
    }
}
