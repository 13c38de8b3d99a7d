//! SAC binary files (header version 6): a 632-byte header of 70 floats, 40
//! integers and 192 bytes of strings, then NPTS float32 samples. Undefined
//! header values are -12345 (strings `"-12345"`). Writing: little-endian,
//! evenly spaced time series (IFTYPE = ITIME, LEVEN = true) whose reference
//! time is the start time truncated to the millisecond (IZTYPE = IB) and B
//! the sub-millisecond rest. Reading: either byte order, told apart by
//! NVHDR = 6.

use super::trace::{check_code, checked_ns_from_ordinal, ordinal_from_ns, write_atomic, Trace, NS};
use anyhow::{anyhow, Result};
use std::path::Path;

const HEADER: usize = 632;
const UNDEF: f32 = -12345.0;
const IUNDEF: i32 = -12345;

// Float header words.
const DELTA: usize = 0;
const DEPMIN: usize = 1;
const DEPMAX: usize = 2;
const SCALE: usize = 3;
const B: usize = 5;
const E: usize = 6;
const DEPMEN: usize = 56;
// Integer header words (index among the 40 integers).
const NZYEAR: usize = 0; // then NZJDAY, NZHOUR, NZMIN, NZSEC, NZMSEC
const NVHDR: usize = 6;
const NPTS: usize = 9;
const IFTYPE: usize = 15;
const IDEP: usize = 16;
const IZTYPE: usize = 17;
const LEVEN: usize = 35;
const LPSPOL: usize = 36;
const LOVROK: usize = 37;
const LCALDA: usize = 38;
// String byte offsets (8 bytes each, KEVNM 16).
const KSTNM: usize = 440;
const KHOLE: usize = 464;
const KCMPNM: usize = 600;
const KNETWK: usize = 608;
const ITIME: i32 = 1;
const IUNKN: i32 = 5;
const IB: i32 = 9;

/// Write `trace` as a little-endian SAC file (via `<path>.partial` and a
/// rename). Codes may have up to 8 letters or digits; samples are stored as
/// float32 and must be finite in that range.
pub fn write_sac(path: &Path, trace: &Trace) -> Result<()> {
    let bytes = encode(trace)
        .map_err(|e| anyhow!("writing SAC {} ({}): {e}", path.display(), trace.id()))?;
    write_atomic(path, &bytes)
}

/// The bytes [`write_sac`] writes.
pub(crate) fn encode(tr: &Trace) -> Result<Vec<u8>> {
    for (what, code) in [
        ("network", &tr.network),
        ("station", &tr.station),
        ("location", &tr.location),
        ("channel", &tr.channel),
    ] {
        check_code(what, code, 8)?;
    }
    if !(tr.sample_rate.is_finite() && tr.sample_rate > 0.0) {
        return Err(anyhow!(
            "sample rate {} is not a positive number",
            tr.sample_rate
        ));
    }
    if tr.data.is_empty() {
        return Err(anyhow!("no samples"));
    }
    if let Some(i) = tr
        .data
        .iter()
        .position(|v| !v.is_finite() || v.abs() > f32::MAX as f64)
    {
        return Err(anyhow!(
            "sample {i} is {}, not a finite float32 value",
            tr.data[i]
        ));
    }
    let mut f = [UNDEF; 70];
    let mut n = [IUNDEF; 40];
    let reference = tr.start_ns.div_euclid(1_000_000) * 1_000_000;
    let (year, doy, h, m, s, frac) = ordinal_from_ns(reference);
    if !(0..=9999).contains(&year) {
        return Err(anyhow!("start year {year} does not fit SAC's NZYEAR"));
    }
    let delta = (1.0 / tr.sample_rate) as f32;
    let b = (tr.start_ns - reference) as f64 / 1e9;
    f[DELTA] = delta;
    f[B] = b as f32;
    f[E] = (b + (tr.data.len() - 1) as f64 / tr.sample_rate) as f32;
    f[SCALE] = 1.0;
    f[DEPMIN] = tr.data.iter().fold(f64::INFINITY, |a, &v| a.min(v)) as f32;
    f[DEPMAX] = tr.data.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v)) as f32;
    f[DEPMEN] = (tr.data.iter().sum::<f64>() / tr.data.len() as f64) as f32;
    for (k, v) in [year, doy, h, m, s, frac / 1_000_000]
        .into_iter()
        .enumerate()
    {
        n[NZYEAR + k] = v as i32;
    }
    n[NVHDR] = 6;
    n[NPTS] = i32::try_from(tr.data.len())
        .map_err(|_| anyhow!("{} samples exceed SAC's NPTS", tr.data.len()))?;
    n[IFTYPE] = ITIME;
    n[IDEP] = IUNKN;
    n[IZTYPE] = IB;
    n[LEVEN] = 1;
    n[LPSPOL] = 1;
    n[LOVROK] = 1;
    n[LCALDA] = 0; // no coordinates to compute distances from
    let mut out = Vec::with_capacity(HEADER + 4 * tr.data.len());
    out.extend(f.iter().flat_map(|v| v.to_le_bytes()));
    out.extend(n.iter().flat_map(|v| v.to_le_bytes()));
    // Every string undefined, KEVNM (16 bytes) as two undefined halves, as
    // obspy writes it.
    let mut k = b"-12345  ".repeat(24);
    for (at, code) in [
        (KSTNM, &tr.station),
        (KHOLE, &tr.location),
        (KCMPNM, &tr.channel),
        (KNETWK, &tr.network),
    ] {
        if !code.is_empty() {
            k[at - 440..at - 432].copy_from_slice(format!("{code:<8}").as_bytes());
        }
    }
    out.extend(k);
    out.extend(tr.data.iter().flat_map(|&v| (v as f32).to_le_bytes()));
    Ok(out)
}

/// Read an evenly spaced SAC time series (header version 6, either byte
/// order). The start time is the reference time (NZYEAR..NZMSEC; all
/// undefined means 1970-01-01) plus B; the rate is 1/DELTA, taken as the
/// shortest decimal whose float32 reciprocal is DELTA (so 100 Hz stays 100).
pub fn read_sac(path: &Path) -> Result<Trace> {
    let bytes = std::fs::read(path).map_err(|e| anyhow!("reading SAC {}: {e}", path.display()))?;
    decode(&bytes).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// The trace in the SAC bytes `b`, as [`read_sac`] reads it.
pub(crate) fn decode(b: &[u8]) -> Result<Trace, String> {
    if b.len() < HEADER {
        return Err(format!(
            "{} bytes are too short for a SAC header ({HEADER} bytes)",
            b.len()
        ));
    }
    let word = |i: usize, big: bool| {
        let w = [b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]];
        if big {
            u32::from_be_bytes(w)
        } else {
            u32::from_le_bytes(w)
        }
    };
    let version = |big| word(70 + NVHDR, big) as i32;
    let big = match (version(false), version(true)) {
        (6, _) => false,
        (_, 6) => true,
        (v, w) if v == 7 || w == 7 => {
            return Err("header version NVHDR = 7 (SAC 102 with a double-precision footer) is not supported; expected 6".into())
        }
        (v, w) => {
            return Err(format!("not a SAC file: header version NVHDR at byte 304 is {v} (little-endian) / {w} (big-endian), expected 6"))
        }
    };
    let fl = |i: usize| f32::from_bits(word(i, big));
    let int = |i: usize| word(70 + i, big) as i32;
    let npts = int(NPTS);
    if npts < 0 || b.len() != HEADER + 4 * npts as usize {
        return Err(format!(
            "NPTS = {npts} means {} bytes ({HEADER}-byte header + 4 per sample), the file has {}",
            HEADER as i64 + 4 * npts as i64,
            b.len()
        ));
    }
    if ![ITIME, IUNDEF].contains(&int(IFTYPE)) || int(LEVEN) == 0 {
        return Err(format!(
            "only evenly spaced time series are supported (IFTYPE = 1, LEVEN = 1); this file has IFTYPE = {}, LEVEN = {}",
            int(IFTYPE),
            int(LEVEN)
        ));
    }
    let delta = fl(DELTA);
    if !(delta.is_finite() && delta > 0.0) {
        return Err(format!("DELTA = {delta} is not a positive sample interval"));
    }
    let begin = fl(B);
    if begin == UNDEF || !begin.is_finite() {
        return Err(format!("B (begin time) = {begin} is undefined"));
    }
    let t: Vec<i32> = (0..6).map(|k| int(NZYEAR + k)).collect();
    let reference = if t.iter().all(|&v| v == IUNDEF) {
        Some(0)
    } else {
        let ok = (0..=9999).contains(&t[0])
            && (1..=366).contains(&t[1])
            && (0..24).contains(&t[2])
            && (0..60).contains(&t[3])
            && (0..=60).contains(&t[4])
            && (0..1000).contains(&t[5]);
        if !ok {
            return Err(format!(
                "reference time NZYEAR..NZMSEC = {t:?} is not a valid year, day 1..366, hour, minute, second and millisecond"
            ));
        }
        checked_ns_from_ordinal(
            t[0] as i64,
            t[1] as i64,
            t[2] as i64,
            t[3] as i64,
            t[4] as i64,
            t[5] as i64 * 1_000_000,
        )
    };
    // Reference plus B, refused (not overflowed) outside what i64 ns hold.
    let offset = (begin as f64 * NS as f64).round();
    let start_ns = reference
        .filter(|_| offset.abs() < i64::MAX as f64)
        .and_then(|r| r.checked_add(offset as i64))
        .ok_or_else(|| {
            format!(
                "start time: reference time NZYEAR..NZMSEC = {t:?} plus B = {begin} s is outside \
                 the years 1678..2262 that i64 ns can hold"
            )
        })?;
    let text = |at: usize| {
        let s = String::from_utf8_lossy(&b[at..at + 8])
            .trim_matches([' ', '\0'])
            .to_string();
        if s == "-12345" {
            String::new()
        } else {
            s
        }
    };
    let data = (0..npts as usize)
        .map(|i| fl(HEADER / 4 + i) as f64)
        .collect();
    Ok(Trace {
        network: text(KNETWK),
        station: text(KSTNM),
        location: text(KHOLE),
        channel: text(KCMPNM),
        start_ns,
        sample_rate: rate_from_delta(delta),
        data,
    })
}

/// The shortest decimal rate (up to 6 decimals) whose float32 reciprocal is
/// `delta`, else 1/delta.
fn rate_from_delta(delta: f32) -> f64 {
    let r = 1.0 / delta as f64;
    (0..=6)
        .map(|k| {
            let s = 10f64.powi(k);
            (r * s).round() / s
        })
        .find(|&c| c > 0.0 && (1.0 / c) as f32 == delta)
        .unwrap_or(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{format_utc, parse_utc};

    fn sample_trace() -> Trace {
        Trace {
            network: "XX".into(),
            station: "LONGSTA8".into(),
            location: String::new(),
            channel: "HHZ".into(),
            start_ns: parse_utc("2024-02-29T23:59:59.987654321Z").unwrap(),
            sample_rate: 1e5,
            data: (0..500)
                .map(|i| ((i as f64 / 9.0).sin() * 1e3) as f32 as f64)
                .collect(),
        }
    }

    #[test]
    fn sac_round_trip_little_endian() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.sac");
        let tr = sample_trace();
        write_sac(&p, &tr).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(bytes.len(), 632 + 4 * 500);
        assert_eq!(bytes[304..308], 6i32.to_le_bytes());
        assert_eq!(&bytes[472..480], b"-12345  "); // KO undefined
        assert_eq!(&bytes[448..464], b"-12345  -12345  "); // KEVNM, 16 bytes
        assert!(!dir.path().join("t.sac.partial").exists());
        assert_eq!(read_sac(&p).unwrap(), tr);
    }

    #[test]
    fn sac_big_endian_is_detected() {
        let mut b = encode(&sample_trace()).unwrap();
        let (head, data) = b.split_at_mut(632);
        for w in head[..440].chunks_mut(4).chain(data.chunks_mut(4)) {
            w.reverse();
        }
        assert_eq!(decode(&b).unwrap(), sample_trace());
    }

    #[test]
    fn reads_obspy_big_endian_sac() {
        // Formula and provenance: testdata/README.md.
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata/obspy_be.sac");
        let tr = read_sac(&p).unwrap();
        assert_eq!((tr.id(), tr.sample_rate), ("XX.OBSPY.10.BHZ".into(), 100.0));
        assert_eq!(
            tr.start_ns,
            parse_utc("2024-12-31T23:59:59.990123Z").unwrap()
        );
        let want: Vec<f64> = (0..200)
            .map(|i| (0.5 * (i as f64 / 5.0).cos()) as f32 as f64)
            .collect();
        assert_eq!(tr.data, want);
    }

    #[test]
    fn bad_sac_files_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.sac");
        let mut b = encode(&sample_trace()).unwrap();
        b.truncate(b.len() - 4);
        std::fs::write(&p, &b).unwrap();
        let e = read_sac(&p).unwrap_err().to_string();
        assert!(
            e.contains("bad.sac: NPTS = 500 means 2632 bytes") && e.contains("the file has 2628"),
            "{e}"
        );
        std::fs::write(&p, vec![0u8; 700]).unwrap();
        let e = read_sac(&p).unwrap_err().to_string();
        assert!(
            e.contains("bad.sac: not a SAC file: header version NVHDR at byte 304 is 0"),
            "{e}"
        );
        let mut t = sample_trace();
        t.data[3] = f64::NAN;
        let e = write_sac(&p, &t).unwrap_err().to_string();
        assert!(
            e.contains("bad.sac (XX.LONGSTA8..HHZ): sample 3 is NaN"),
            "{e}"
        );
    }

    /// Found by the property test (prop_tests.rs): a damaged B (begin time)
    /// or NZYEAR made the start time overflow i64 ns (a panic in debug
    /// builds, a wrapped time in release); now an error naming the fields.
    #[test]
    fn start_times_beyond_i64_ns_are_errors() {
        let good = encode(&sample_trace()).unwrap();
        let with = |word: usize, v: [u8; 4]| {
            let mut b = good.clone();
            b[4 * word..4 * word + 4].copy_from_slice(&v);
            decode(&b)
        };
        let nzyear = 70 + NZYEAR;
        for (word, v) in [
            (B, 1e30f32.to_le_bytes()),
            (B, (-1e30f32).to_le_bytes()),
            (B, 1e10f32.to_le_bytes()), // 317 years after 2024
            (nzyear, 9999i32.to_le_bytes()),
            (nzyear, 0i32.to_le_bytes()),
            (nzyear, 1677i32.to_le_bytes()),
        ] {
            let e = with(word, v).unwrap_err();
            assert!(
                e.starts_with("start time: reference time NZYEAR..NZMSEC = [")
                    && e.contains("is outside the years 1678..2262 that i64 ns can hold"),
                "{e}"
            );
        }
        // Within the range: read (day 60 of 2200, not a leap year, is March 1).
        let tr = with(nzyear, 2200i32.to_le_bytes()).unwrap();
        assert_eq!(format_utc(tr.start_ns), "2200-03-01T23:59:59.987654321Z");
        assert!(with(B, (-1e9f32).to_le_bytes()).is_ok()); // 32 years before 2024
    }

    #[test]
    fn rates_from_float32_intervals() {
        for rate in [1.0, 3.0, 20.0, 100.0, 1e5, 2e5, 1e6, 0.1, 2.5, 40.96] {
            assert_eq!(rate_from_delta((1.0 / rate) as f32), rate);
        }
    }
}
