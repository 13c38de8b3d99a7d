//! Seismic waveform files: MiniSEED 2.4 and SAC, read and written.
//!
//! [`Trace`] is one continuous segment of one channel, with its start time in
//! ns since the epoch (UTC; [`parse_utc`] and [`format_utc`] convert ISO-8601
//! text). [`write_mseed`] / [`read_mseed`] handle MiniSEED 2.4 data records
//! (writing 4096-byte big-endian records as float64, float32, int32, Steim1
//! or Steim2; reading int16, int32, float32, float64, Steim1 and Steim2 in either
//! byte order, with records that continue each other merged into one trace).
//! [`write_sac`] / [`read_sac`] handle binary SAC (header version 6).
//!
//! Errors name the file and, for MiniSEED, the record index and byte offset,
//! and say what would be valid. Writers go through `<path>.partial` and a
//! rename, so no half-written file appears under the real name.

mod mseed;
mod sac;
mod steim;
mod trace;

#[cfg(test)]
mod prop_tests;

pub use mseed::{read_mseed, write_mseed, MseedEncoding};
pub use sac::{read_sac, write_sac};
pub use trace::{format_utc, parse_utc, Trace};
