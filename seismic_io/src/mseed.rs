//! MiniSEED 2.4 data records (SEED 2.4 manual, chapter 8 and appendix B).
//!
//! A record is a 48-byte fixed data header, a chain of blockettes and the
//! data. Writing: 4096-byte big-endian records with blockette 1000 (encoding,
//! word order, record length) and blockette 1001 (timing quality 100 %, the
//! microseconds beyond the header's 100 us ticks, Steim frame count) in every
//! record, so that all records of a file look alike.
//!
//! Reading: any record length 256..65536 and either byte order (the header's
//! from a sane year and day, the data's from blockette 1000); blockettes 1000,
//! 1001 and 100 (a float sample rate, used instead of factor/multiplier when
//! present); the header's time correction is added unless activity flag bit
//! 1 says it was applied. Records without samples or with text encoding 0
//! (log messages) are skipped.

use super::steim::{self, Steim};
use super::trace::{check_code, ns_from_ordinal, ordinal_from_ns, write_atomic, Trace};
use anyhow::{anyhow, Result};
use std::path::Path;

/// Sample encoding for writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MseedEncoding {
    /// IEEE double (SEED encoding 5), exact.
    Float64,
    /// IEEE single (SEED encoding 4), rounded to f32.
    Float32,
    /// 32-bit integers (SEED encoding 3); the samples must be integers.
    Int32,
    /// Steim1 compressed 32-bit integers (SEED encoding 10); the samples must
    /// be integers whose successive differences fit 32 bits.
    Steim1,
    /// Steim2 compressed 32-bit integers (SEED encoding 11); the samples must
    /// be integers whose successive differences fit 30 bits.
    Steim2,
}

/// Record length when writing: 2^12 = 4096 bytes.
const WRITE_EXP: u8 = 12;
/// Where the data start in records we write (header, blockettes 1000, 1001).
const DATA_OFFSET: usize = 64;
const ENCODINGS: &str = "1 (int16), 3 (int32), 4 (float32), 5 (float64), 10 (Steim1), 11 (Steim2)";

/// The u16 at byte `at` of `b`, big- or little-endian.
fn u16_at(b: &[u8], at: usize, big: bool) -> u16 {
    let v = [b[at], b[at + 1]];
    if big {
        u16::from_be_bytes(v)
    } else {
        u16::from_le_bytes(v)
    }
}

/// The u32 at byte `at` of `b`, big- or little-endian.
fn u32_at(b: &[u8], at: usize, big: bool) -> u32 {
    let v = [b[at], b[at + 1], b[at + 2], b[at + 3]];
    if big {
        u32::from_be_bytes(v)
    } else {
        u32::from_le_bytes(v)
    }
}

/// Sample rate from the header's factor and multiplier (SEED 2.4, fixed
/// header field 10): positive factor = rate, negative = period; positive
/// multiplier multiplies, negative divides. 0 when either is 0.
pub(crate) fn rate_from_factor(f: i16, m: i16) -> f64 {
    let (f, m) = (f as f64, m as f64);
    match (f, m) {
        _ if f == 0.0 || m == 0.0 => 0.0,
        _ if f > 0.0 && m > 0.0 => f * m,
        _ if f > 0.0 => -f / m,
        _ if m > 0.0 => -m / f,
        _ => 1.0 / (f * m),
    }
}

/// Split `n` into two factors that fit i16, the second as small as possible.
fn split_i16(n: i64) -> Option<(i16, i16)> {
    (1..=i16::MAX as i64)
        .find(|m| n % m == 0 && n / m <= i16::MAX as i64)
        .map(|m| ((n / m) as i16, m as i16))
}

/// Factor and multiplier for `rate`: exact for integer rates that are a
/// product of two numbers up to 32767 (e.g. 2e5 = 25000 x 8) and for ratios
/// p/q of such numbers; otherwise the closest such ratio or period, if
/// within 1e-9 relative.
pub(crate) fn factor_for_rate(rate: f64) -> Result<(i16, i16), String> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(format!("sample rate {rate} is not a positive number"));
    }
    let max = i16::MAX as i64;
    if rate.fract() == 0.0 && rate <= (max * max) as f64 {
        if let Some(fm) = split_i16(rate as i64) {
            return Ok(fm);
        }
    }
    let mut best = (f64::INFINITY, 0, 0);
    for q in 1..=max {
        let p = (rate * q as f64).round();
        if p >= 1.0 && p <= max as f64 {
            let err = ((p / q as f64) - rate).abs() / rate;
            if err < best.0 {
                best = (err, p as i16, if q == 1 { 1 } else { -(q as i16) });
            }
        }
    }
    let period = (1.0 / rate).round();
    if period >= 1.0 && period <= (max * max) as f64 {
        if let Some((a, b)) = split_i16(period as i64) {
            let err = (1.0 / period - rate).abs() / rate;
            if err < best.0 {
                best = (err, -a, if b == 1 { 1 } else { -b });
            }
        }
    }
    if best.0 < 1e-9 {
        Ok((best.1, best.2))
    } else {
        Err(format!(
            "sample rate {rate} has no MiniSEED 2 factor/multiplier (i16 each) within 1e-9 relative; \
             valid are products of two integers up to 32767, their ratios, and periods that are such products"
        ))
    }
}

/// Write `traces` to a MiniSEED 2.4 file of 4096-byte big-endian records,
/// via `<path>.partial` and a rename. Every trace needs samples, a start on a
/// whole microsecond and codes of at most 2/5/2/3 letters or digits; Int32,
/// Steim1 and Steim2 need integer-valued samples in i32 range.
pub fn write_mseed(path: &Path, traces: &[Trace], encoding: MseedEncoding) -> Result<()> {
    let out = encode(traces, encoding)
        .map_err(|e| anyhow!("writing MiniSEED {}: {e}", path.display()))?;
    write_atomic(path, &out)
}

/// The bytes [`write_mseed`] writes. Errors name the trace.
pub(crate) fn encode(traces: &[Trace], encoding: MseedEncoding) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut seq = 0;
    for (k, tr) in traces.iter().enumerate() {
        encode_trace(tr, encoding, &mut seq, &mut out)
            .map_err(|e| anyhow!("trace {k} ({}): {e}", tr.id()))?;
    }
    Ok(out)
}

fn encode_trace(tr: &Trace, enc: MseedEncoding, seq: &mut u32, out: &mut Vec<u8>) -> Result<()> {
    check_code("network", &tr.network, 2)?;
    check_code("station", &tr.station, 5)?;
    check_code("location", &tr.location, 2)?;
    check_code("channel", &tr.channel, 3)?;
    let (factor, mult) = factor_for_rate(tr.sample_rate).map_err(|e| anyhow!(e))?;
    if tr.data.is_empty() {
        return Err(anyhow!("no samples; MiniSEED cannot hold an empty trace"));
    }
    if tr.start_ns % 1000 != 0 {
        return Err(anyhow!(
            "start time {} is not on a whole microsecond, the finest MiniSEED 2 time (1e-4 s ticks + blockette 1001)",
            super::format_utc(tr.start_ns)
        ));
    }
    if let Some(i) = tr.data.iter().position(|v| {
        !v.is_finite() || (enc == MseedEncoding::Float32 && v.abs() > f32::MAX as f64)
    }) {
        return Err(anyhow!(
            "sample {i} is {}, not a finite {enc:?} value",
            tr.data[i]
        ));
    }
    let ints: Vec<i32> = match enc {
        MseedEncoding::Int32 | MseedEncoding::Steim1 | MseedEncoding::Steim2 => {
            let bad = |v: f64| v.fract() != 0.0 || v < i32::MIN as f64 || v > i32::MAX as f64;
            if let Some(i) = tr.data.iter().position(|&v| bad(v)) {
                return Err(anyhow!(
                    "sample {i} is {}; {enc:?} needs integer values in i32 range",
                    tr.data[i]
                ));
            }
            tr.data.iter().map(|&v| v as i32).collect()
        }
        _ => Vec::new(),
    };
    for t in [tr.start_ns, tr.end_ns()] {
        if !(1900..=2100).contains(&ordinal_from_ns(t).0) {
            return Err(anyhow!(
                "time {} is outside the years 1900..2100 that readers accept",
                super::format_utc(t)
            ));
        }
    }
    let code = match enc {
        MseedEncoding::Int32 => 3,
        MseedEncoding::Float32 => 4,
        MseedEncoding::Float64 => 5,
        MseedEncoding::Steim1 => 10,
        MseedEncoding::Steim2 => 11,
    };
    let reclen = 1usize << WRITE_EXP;
    let room = reclen - DATA_OFFSET;
    let mut pos = 0;
    while pos < tr.data.len() {
        let mut rec = vec![0u8; reclen];
        let (n, frames) = match enc {
            MseedEncoding::Steim1 | MseedEncoding::Steim2 => {
                let kind = if enc == MseedEncoding::Steim1 {
                    Steim::One
                } else {
                    Steim::Two
                };
                let (bytes, n) =
                    steim::encode(&ints, pos, room / steim::FRAME, kind).map_err(|e| anyhow!(e))?;
                rec[DATA_OFFSET..DATA_OFFSET + bytes.len()].copy_from_slice(&bytes);
                (n, bytes.len() / steim::FRAME)
            }
            _ => {
                let size = if enc == MseedEncoding::Float64 { 8 } else { 4 };
                let n = (room / size).min(tr.data.len() - pos);
                for (j, &v) in tr.data[pos..pos + n].iter().enumerate() {
                    let at = DATA_OFFSET + j * size;
                    match enc {
                        MseedEncoding::Float64 => rec[at..at + 8].copy_from_slice(&v.to_be_bytes()),
                        MseedEncoding::Float32 => {
                            rec[at..at + 4].copy_from_slice(&(v as f32).to_be_bytes())
                        }
                        _ => rec[at..at + 4].copy_from_slice(&ints[pos + j].to_be_bytes()),
                    }
                }
                (n, 0)
            }
        };
        // Record start on the nearest microsecond; beyond a quarter sample the
        // reader would not see the records as continuous.
        let exact = tr.time_of(pos);
        let t = nearest_us(exact);
        if ((t - exact) as f64 * tr.sample_rate).abs() > 0.25e9 {
            return Err(anyhow!(
                "sample rate {} is too high for MiniSEED 2's 1 us record start times (record at sample {pos})",
                tr.sample_rate
            ));
        }
        *seq = *seq % 999_999 + 1;
        header(&mut rec, *seq, tr, t, n, (factor, mult), code, frames);
        out.extend_from_slice(&rec);
        pos += n;
    }
    Ok(())
}

/// `ns` rounded to the nearest whole microsecond (halves away from zero), in
/// integers: through f64 (53 bits) a time after 2041 (more than 2^51 us
/// since 1970) could come out a microsecond off.
fn nearest_us(ns: i64) -> i64 {
    let (q, r) = (ns / 1000, ns % 1000);
    1000 * match r {
        500.. => q + 1,
        ..=-500 => q - 1,
        _ => q,
    }
}

/// Fill the fixed header and blockettes 1000 and 1001 of a record we write.
fn header(
    rec: &mut [u8],
    seq: u32,
    tr: &Trace,
    t: i64,
    n: usize,
    fm: (i16, i16),
    code: u8,
    frames: usize,
) {
    let pad = |s: &str, len: usize| format!("{s:<len$}").into_bytes();
    rec[0..6].copy_from_slice(format!("{seq:06}").as_bytes());
    rec[6] = b'D';
    rec[7] = b' ';
    rec[8..13].copy_from_slice(&pad(&tr.station, 5));
    rec[13..15].copy_from_slice(&pad(&tr.location, 2));
    rec[15..18].copy_from_slice(&pad(&tr.channel, 3));
    rec[18..20].copy_from_slice(&pad(&tr.network, 2));
    let (year, doy, h, m, s, frac) = ordinal_from_ns(t);
    rec[20..22].copy_from_slice(&(year as u16).to_be_bytes());
    rec[22..24].copy_from_slice(&(doy as u16).to_be_bytes());
    rec[24] = h as u8;
    rec[25] = m as u8;
    rec[26] = s as u8;
    rec[28..30].copy_from_slice(&((frac / 100_000) as u16).to_be_bytes());
    rec[30..32].copy_from_slice(&(n as u16).to_be_bytes());
    rec[32..34].copy_from_slice(&fm.0.to_be_bytes());
    rec[34..36].copy_from_slice(&fm.1.to_be_bytes());
    rec[39] = 2; // blockettes 1000 and 1001
    rec[44..46].copy_from_slice(&(DATA_OFFSET as u16).to_be_bytes());
    rec[46..48].copy_from_slice(&48u16.to_be_bytes());
    rec[48..50].copy_from_slice(&1000u16.to_be_bytes());
    rec[50..52].copy_from_slice(&56u16.to_be_bytes());
    rec[52] = code;
    rec[53] = 1; // big-endian
    rec[54] = WRITE_EXP;
    rec[56..58].copy_from_slice(&1001u16.to_be_bytes());
    rec[60] = 100; // timing quality, %
    rec[61] = (frac / 1000 % 100) as u8; // microseconds beyond the ticks
    rec[63] = frames as u8;
}

/// One decoded data record.
struct Record {
    codes: [String; 4], // network, station, location, channel
    start_ns: i64,
    rate: f64,
    data: Vec<f64>,
}

/// Read all data records of a MiniSEED 2 file. Consecutive records of one
/// channel whose start is the previous end plus one sample (within half a
/// sample) and whose rates agree form one [`Trace`]; gaps and overlaps start
/// new traces. Sorted by id, then start time.
pub fn read_mseed(path: &Path) -> Result<Vec<Trace>> {
    let bytes =
        std::fs::read(path).map_err(|e| anyhow!("reading MiniSEED {}: {e}", path.display()))?;
    decode(&bytes).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The traces in the MiniSEED bytes `bytes`, as [`read_mseed`] reads them.
/// Errors name the record and its byte offset.
pub(crate) fn decode(bytes: &[u8]) -> Result<Vec<Trace>, String> {
    if bytes.is_empty() {
        return Err("empty file, not MiniSEED".into());
    }
    let mut traces: Vec<Trace> = Vec::new();
    let (mut off, mut index) = (0, 0);
    while off < bytes.len() {
        let (reclen, rec) = parse_record(&bytes[off..])
            .map_err(|e| format!("MiniSEED record {index} at byte {off}: {e}"))?;
        if let Some(r) = rec {
            merge(&mut traces, r);
        }
        off += reclen;
        index += 1;
    }
    traces.sort_by(|a, b| a.id().cmp(&b.id()).then(a.start_ns.cmp(&b.start_ns)));
    Ok(traces)
}

/// Append `r` to a trace it continues, or start a new trace.
fn merge(traces: &mut Vec<Trace>, r: Record) {
    let [network, station, location, channel] = r.codes;
    let cont = traces.iter_mut().rev().find(|t| {
        t.network == network
            && t.station == station
            && t.location == location
            && t.channel == channel
            && (t.sample_rate - r.rate).abs() <= 1e-6 * r.rate
            // In i128: an absurd rate of a damaged record cannot overflow.
            && ((t.time_of(t.data.len()) as i128 - r.start_ns as i128) as f64 * r.rate).abs()
                <= 0.5e9
    });
    match cont {
        Some(t) => t.data.extend(r.data),
        None => traces.push(Trace {
            network,
            station,
            location,
            channel,
            start_ns: r.start_ns,
            sample_rate: r.rate,
            data: r.data,
        }),
    }
}

/// Parse the record at the start of `b`: its length and, for a data record
/// with samples, the record. Errors say what was wrong.
fn parse_record(b: &[u8]) -> Result<(usize, Option<Record>), String> {
    if b.len() < 48 {
        return Err(format!(
            "truncated record: {} bytes left, the fixed header alone needs 48",
            b.len()
        ));
    }
    if b.starts_with(b"MS\x03") {
        return Err("this is a MiniSEED 3 record; only MiniSEED 2 is supported".into());
    }
    if !b"DRQM".contains(&b[6]) {
        return Err(format!(
            "bad header: data quality indicator {:?} at byte 6 is not D, R, Q or M (not a MiniSEED 2 data record)",
            b[6] as char
        ));
    }
    let sane = |big| {
        (1900..=2100).contains(&u16_at(b, 20, big)) && (1..=366).contains(&u16_at(b, 22, big))
    };
    let big = match (sane(true), sane(false)) {
        (true, _) => true,
        (false, true) => false,
        _ => {
            return Err(format!(
                "bad header: year/day {}/{} (big-endian) or {}/{} (little-endian) at bytes 20-23 are not 1900..2100/1..366",
                u16_at(b, 20, true), u16_at(b, 22, true), u16_at(b, 20, false), u16_at(b, 22, false)
            ))
        }
    };
    let text = |r: std::ops::Range<usize>| {
        String::from_utf8_lossy(&b[r])
            .trim_matches([' ', '\0'])
            .to_string()
    };
    let codes = [text(18..20), text(8..13), text(13..15), text(15..18)];
    let (h, m, s, ticks) = (b[24], b[25], b[26], u16_at(b, 28, big));
    if h > 23 || m > 59 || s > 60 || ticks > 9999 {
        return Err(format!(
            "bad header: start time {h:02}:{m:02}:{s:02} + {ticks} x 100 us is out of range"
        ));
    }
    let nsamples = u16_at(b, 30, big) as usize;
    let (factor, mult) = (u16_at(b, 32, big) as i16, u16_at(b, 34, big) as i16);
    let (activity, correction) = (b[36], u32_at(b, 40, big) as i32);
    let data_offset = u16_at(b, 44, big) as usize;
    // Blockettes.
    let (mut b1000, mut usec, mut rate100) = (None, 0i64, None);
    let mut at = u16_at(b, 46, big) as usize;
    let limit = b.len().min(1 << 16);
    for _ in 0..64 {
        if at == 0 {
            break;
        }
        if at < 48 || at + 4 > limit {
            return Err(format!(
                "bad header: blockette offset {at} is outside the record (48..{limit})"
            ));
        }
        let (kind, next) = (u16_at(b, at, big), u16_at(b, at + 2, big) as usize);
        let need = match kind {
            1000 | 1001 => 8,
            100 => 12,
            _ => 4,
        };
        if at + need > limit {
            return Err(format!(
                "truncated record: blockette {kind} at byte {at} runs past the end of the file"
            ));
        }
        match kind {
            1000 => b1000 = Some((b[at + 4], b[at + 5], b[at + 6])),
            1001 => usec = b[at + 5] as i8 as i64,
            100 => rate100 = Some(f32::from_bits(u32_at(b, at + 4, big)) as f64),
            _ => {}
        }
        if next != 0 && next <= at {
            return Err(format!(
                "bad header: blockette chain goes back from byte {at} to {next}"
            ));
        }
        at = next;
    }
    let (encoding, order, exp) = b1000
        .ok_or("bad header: no blockette 1000 (needed for the encoding and the record length)")?;
    if !(8..=16).contains(&exp) {
        return Err(format!(
            "bad blockette 1000: record length 2^{exp} is not 2^8..2^16 (256..65536 bytes)"
        ));
    }
    let reclen = 1usize << exp;
    if reclen > b.len() {
        return Err(format!(
            "truncated record: blockette 1000 gives {reclen} bytes, only {} are left in the file",
            b.len()
        ));
    }
    let data_big = match order {
        0 => false,
        1 => true,
        o => {
            return Err(format!(
            "bad blockette 1000: word order {o} is neither 0 (little-endian) nor 1 (big-endian)"
        ))
        }
    };
    let mut start_ns = ns_from_ordinal(
        u16_at(b, 20, big) as i64,
        u16_at(b, 22, big) as i64,
        h as i64,
        m as i64,
        s as i64,
        0,
    ) + ticks as i64 * 100_000
        + usec * 1000;
    if activity & 0x02 == 0 {
        start_ns += correction as i64 * 100_000; // not yet applied
    }
    if nsamples == 0 || encoding == 0 {
        return Ok((reclen, None));
    }
    let rate = rate100.unwrap_or_else(|| rate_from_factor(factor, mult));
    if !(rate.is_finite() && rate > 0.0) {
        return Err(format!(
            "bad header: sample rate factor {factor} and multiplier {mult} give no positive rate"
        ));
    }
    if data_offset < 48 || data_offset >= reclen {
        return Err(format!(
            "bad header: beginning of data {data_offset} is outside the record (48..{reclen})"
        ));
    }
    let d = &b[data_offset..reclen];
    let fixed = |size: usize| -> Result<(), String> {
        if nsamples * size > d.len() {
            return Err(format!(
                "{nsamples} samples of {size} bytes need {} bytes, the record has {} after the data offset",
                nsamples * size,
                d.len()
            ));
        }
        Ok(())
    };
    let data: Vec<f64> = match encoding {
        1 => {
            fixed(2)?;
            (0..nsamples)
                .map(|i| u16_at(d, 2 * i, data_big) as i16 as f64)
                .collect()
        }
        3 => {
            fixed(4)?;
            (0..nsamples)
                .map(|i| u32_at(d, 4 * i, data_big) as i32 as f64)
                .collect()
        }
        4 => {
            fixed(4)?;
            (0..nsamples)
                .map(|i| f32::from_bits(u32_at(d, 4 * i, data_big)) as f64)
                .collect()
        }
        5 => {
            fixed(8)?;
            (0..nsamples)
                .map(|i| {
                    let w: [u8; 8] = d[8 * i..8 * i + 8].try_into().unwrap();
                    if data_big {
                        f64::from_be_bytes(w)
                    } else {
                        f64::from_le_bytes(w)
                    }
                })
                .collect()
        }
        10 | 11 => {
            let kind = if encoding == 10 {
                Steim::One
            } else {
                Steim::Two
            };
            steim::decode(d, nsamples, kind, data_big)?
                .into_iter()
                .map(f64::from)
                .collect()
        }
        e => {
            return Err(format!(
                "unknown encoding {e} in blockette 1000; supported: {ENCODINGS}"
            ))
        }
    };
    Ok((
        reclen,
        Some(Record {
            codes,
            start_ns,
            rate,
            data,
        }),
    ))
}

#[cfg(test)]
#[path = "mseed_tests.rs"]
mod tests;
