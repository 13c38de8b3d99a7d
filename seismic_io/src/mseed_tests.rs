//! Unit tests of `mseed.rs` (a separate file only to keep each file to a few
//! hundred lines).

use super::*;
use crate::{parse_utc, read_sac, write_sac};
use std::path::PathBuf;

fn trace(data: Vec<f64>, rate: f64, start: &str) -> Trace {
    Trace {
        network: "XX".into(),
        station: "S001".into(),
        location: "00".into(),
        channel: "HHZ".into(),
        start_ns: parse_utc(start).unwrap(),
        sample_rate: rate,
        data,
    }
}

/// Deterministic random-ish integers whose magnitude changes every 1000
/// samples, so that Steim2 uses every packing.
fn wiggle(n: usize) -> Vec<f64> {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    (0..n)
        .map(|i| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let amp = 10f64.powi(1 + (i / 1000 % 8) as i32);
            (amp * (i as f64 / 10.0).sin()).round() + (s % 7) as f64 - 3.0
        })
        .collect()
}

fn round_trip(tr: &Trace, enc: MseedEncoding) -> (Vec<Trace>, usize) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.mseed");
    write_mseed(&p, std::slice::from_ref(tr), enc).unwrap();
    let len = std::fs::metadata(&p).unwrap().len() as usize;
    assert_eq!(len % 4096, 0);
    assert!(!dir.path().join("t.mseed.partial").exists());
    (read_mseed(&p).unwrap(), len / 4096)
}

#[test]
fn round_trip_float64_multi_record() {
    let data: Vec<f64> = (0..10_000)
        .map(|i| (i as f64 * 0.37).sin() * 1e-9 + i as f64 * 1e-15)
        .collect();
    let tr = trace(data, 100.0, "2026-12-13T10:00:00.123456Z");
    let (back, records) = round_trip(&tr, MseedEncoding::Float64);
    assert_eq!(records, 20); // 504 samples per record
    assert_eq!(back, vec![tr]);
}

#[test]
fn round_trip_float32() {
    let tr = trace(
        (0..3000).map(|i| (i as f64 * 0.1).cos() * 3.3e5).collect(),
        2e5,
        "2024-02-29T23:59:59.999999Z",
    );
    let (back, records) = round_trip(&tr, MseedEncoding::Float32);
    assert_eq!(records, 3);
    assert_eq!(
        (back.len(), back[0].sample_rate, back[0].start_ns),
        (1, 2e5, tr.start_ns)
    );
    for (a, b) in back[0].data.iter().zip(&tr.data) {
        assert!((a - b).abs() <= b.abs() * 6e-8, "{a} vs {b}");
    }
}

#[test]
fn round_trip_int32() {
    let mut data = wiggle(2500);
    data.extend([i32::MIN as f64, i32::MAX as f64, 0.0]);
    let tr = trace(data, 1e6, "1999-12-31T23:59:59.000001Z");
    let (back, records) = round_trip(&tr, MseedEncoding::Int32);
    assert_eq!(records, 3);
    assert_eq!(back, vec![tr]);
}

#[test]
fn round_trip_steim2_multi_record() {
    let tr = trace(wiggle(10_000), 40.0, "2026-12-13T10:00:00Z");
    let (back, records) = round_trip(&tr, MseedEncoding::Steim2);
    assert!(records >= 4, "{records} records");
    assert_eq!(back, vec![tr]);
}

/// Found by the property test (prop_tests.rs): record start times were
/// rounded to the microsecond through f64, which after 2041 (2^51 us) holds
/// only half microseconds, so a start on a whole microsecond could come out
/// one microsecond late (here .364896 read back as .364897).
#[test]
fn start_times_after_2041_keep_their_microsecond() {
    for start in [
        "2075-10-22T04:01:32.364896Z",
        "2099-12-31T23:59:59.999999Z",
        "2041-06-01T00:00:00.000001Z",
    ] {
        let tr = trace(wiggle(1200), 0.25, start);
        let (back, records) = round_trip(&tr, MseedEncoding::Float64);
        assert_eq!(records, 3);
        assert_eq!(back, vec![tr], "{start}");
    }
    assert_eq!(
        nearest_us(3_338_942_492_364_896_000),
        3_338_942_492_364_896_000
    );
    assert_eq!(
        nearest_us(3_338_942_492_364_896_499),
        3_338_942_492_364_896_000
    );
    assert_eq!(
        nearest_us(3_338_942_492_364_896_500),
        3_338_942_492_364_897_000
    );
    assert_eq!(
        [
            nearest_us(-1500),
            nearest_us(-1499),
            nearest_us(1499),
            nearest_us(1500)
        ],
        [-2000, -1000, 1000, 2000]
    );
}

#[test]
fn several_traces_sorted_by_id_and_time() {
    let a1 = trace(vec![1.0; 10], 10.0, "2026-01-01T00:00:00Z");
    let a2 = trace(vec![2.0; 10], 10.0, "2026-01-01T00:01:00Z");
    let mut b = a1.clone();
    b.channel = "HHE".into();
    b.location = String::new();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.mseed");
    write_mseed(
        &p,
        &[a2.clone(), a1.clone(), b.clone()],
        MseedEncoding::Steim2,
    )
    .unwrap();
    let back = read_mseed(&p).unwrap();
    assert_eq!(back, vec![b, a1, a2]);
    assert_eq!(back[0].id(), "XX.S001..HHE");
}

#[test]
fn sample_rate_factor_and_multiplier() {
    for rate in [
        1.0,
        100.0,
        32767.0,
        40000.0,
        2e5,
        1e6,
        1e9,
        0.1,
        0.25,
        1.0 / 3.0,
        2.5,
        1e-5,
        32767.0 / 3.0,
    ] {
        let (f, m) = factor_for_rate(rate).unwrap();
        assert_eq!(rate_from_factor(f, m), rate, "{rate}: {f} {m}");
    }
    assert_eq!(factor_for_rate(100.0).unwrap(), (100, 1));
    assert_eq!(factor_for_rate(0.1).unwrap(), (1, -10));
    // The examples of the SEED manual, all four sign cases.
    assert_eq!(rate_from_factor(33, 10), 330.0);
    assert_eq!(rate_from_factor(330, -10), 33.0);
    assert_eq!(rate_from_factor(-330, 10), 10.0 / 330.0);
    assert_eq!(rate_from_factor(-60, -10), 1.0 / 600.0);
    assert!(factor_for_rate(123_456.7)
        .unwrap_err()
        .contains("no MiniSEED 2 factor"));
    assert!(factor_for_rate(0.0).is_err() && factor_for_rate(f64::NAN).is_err());
}

#[test]
fn gaps_and_overlaps_give_separate_traces() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.mseed");
    let a = trace(
        (0..10).map(f64::from).collect(),
        10.0,
        "2026-01-01T00:00:00Z",
    );
    let at = |s: &str, v: f64| trace(vec![v; 5], 10.0, s);
    // Continues a (within half a sample): merged.
    let cont = at("2026-01-01T00:00:01.04Z", 10.0);
    write_mseed(&p, &[a.clone(), cont], MseedEncoding::Int32).unwrap();
    let back = read_mseed(&p).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!(back[0].data.len(), 15);
    // One missing sample, and an overlap: separate traces.
    for start in ["2026-01-01T00:00:01.1Z", "2026-01-01T00:00:00.9Z"] {
        write_mseed(&p, &[a.clone(), at(start, 10.0)], MseedEncoding::Int32).unwrap();
        let back = read_mseed(&p).unwrap();
        assert_eq!(back.len(), 2, "{start}");
        assert_eq!(back[0], a);
        assert_eq!(back[1].start_ns.min(back[0].start_ns), a.start_ns);
    }
}

/// Fixed header + blockettes of a hand-built record in either byte order.
fn hand_header(big: bool, nsamples: u16, encoding: u8, exp: u8, usec: i8) -> Vec<u8> {
    let w16 = |v: u16| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    let mut r = vec![0u8; 1 << exp];
    r[..20].copy_from_slice(b"000001D STA01  BHZNN");
    r[20..22].copy_from_slice(&w16(2024));
    r[22..24].copy_from_slice(&w16(60)); // Feb 29
    r[24..27].copy_from_slice(&[1, 2, 3]);
    r[28..30].copy_from_slice(&w16(4567));
    r[30..32].copy_from_slice(&w16(nsamples));
    r[32..34].copy_from_slice(&w16(-2i16 as u16)); // period 2 s
    r[34..36].copy_from_slice(&w16(1));
    r[39] = 2;
    r[44..46].copy_from_slice(&w16(64));
    r[46..48].copy_from_slice(&w16(48));
    r[48..50].copy_from_slice(&w16(1001));
    r[50..52].copy_from_slice(&w16(56));
    r[53] = usec as u8;
    r[56..58].copy_from_slice(&w16(1000));
    r[60..63].copy_from_slice(&[encoding, big as u8, exp]);
    r
}

fn write_tmp(dir: &tempfile::TempDir, bytes: &[u8]) -> PathBuf {
    let p = dir.path().join("hand.mseed");
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn little_endian_records_detected() {
    let mut r = hand_header(false, 3, 3, 8, -7);
    for (i, v) in [7i32, -8, 1 << 20].iter().enumerate() {
        r[64 + 4 * i..68 + 4 * i].copy_from_slice(&v.to_le_bytes());
    }
    let mut r2 = hand_header(false, 2, 1, 9, -7);
    r2[26] = 3 + 6; // 6 s = 3 samples later
    r2[64..68].copy_from_slice(&[0xff, 0x7f, 0x00, 0x80]); // int16 32767, -32768
    r.extend(r2);
    let dir = tempfile::tempdir().unwrap();
    let back = read_mseed(&write_tmp(&dir, &r)).unwrap();
    let start = parse_utc("2024-02-29T01:02:03.456693Z").unwrap(); // .4567 s - 7 us
    assert_eq!(back.len(), 1);
    assert_eq!(
        (back[0].id(), back[0].start_ns, back[0].sample_rate),
        ("NN.STA01..BHZ".into(), start, 0.5)
    );
    assert_eq!(back[0].data, [7.0, -8.0, 1048576.0, 32767.0, -32768.0]);
}

#[test]
fn steim1_hand_built_record() {
    let (frame, want) = steim::tests::steim1_frame();
    let mut r = hand_header(true, 7, 10, 8, 0);
    r[64..128].copy_from_slice(&frame);
    let dir = tempfile::tempdir().unwrap();
    let back = read_mseed(&write_tmp(&dir, &r)).unwrap();
    assert_eq!(
        back[0].data,
        want.iter().map(|&v| v as f64).collect::<Vec<_>>()
    );
    r[30..32].copy_from_slice(&4u16.to_be_bytes());
    let e = read_mseed(&write_tmp(&dir, &r)).unwrap_err().to_string();
    assert!(e.contains("hand.mseed: MiniSEED record 0 at byte 0: Steim1 frame integrity check failed: last sample 102 vs reverse integration constant 100002"), "{e}");
}

#[test]
fn bad_files_name_file_record_and_problem() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cut.mseed");
    write_mseed(
        &p,
        &[trace(wiggle(1000), 100.0, "2026-01-01T00:00:00Z")],
        MseedEncoding::Float64,
    )
    .unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let read_err = |b: &[u8]| {
        std::fs::write(&p, b).unwrap();
        read_mseed(&p).unwrap_err().to_string()
    };
    let e = read_err(&bytes[..5000]);
    assert!(e.contains("cut.mseed: MiniSEED record 1 at byte 4096: truncated record: blockette 1000 gives 4096 bytes, only 904"), "{e}");
    let e = read_err(&bytes[..4096 + 20]);
    assert!(
        e.contains("cut.mseed") && e.contains("truncated record: 20 bytes left"),
        "{e}"
    );
    let mut bad = bytes.clone();
    bad[4096 + 52] = 19;
    let e = read_err(&bad);
    assert!(
        e.contains("record 1 at byte 4096: unknown encoding 19") && e.contains("11 (Steim2)"),
        "{e}"
    );
    let e = read_err(b"<?xml version=\"1.0\"?> this is not MiniSEED at all, is it?");
    assert!(
        e.contains("cut.mseed: MiniSEED record 0 at byte 0: bad header"),
        "{e}"
    );
    let e = read_mseed(&dir.path().join("missing.mseed"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.mseed"), "{e}");
}

#[test]
fn bad_traces_are_write_errors_and_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("w.mseed");
    let ok = trace(vec![1.0, 2.0], 100.0, "2026-01-01T00:00:00Z");
    let mut cases = Vec::new();
    let mut t = ok.clone();
    t.start_ns += 500;
    cases.push((t, MseedEncoding::Float64, "not on a whole microsecond"));
    let mut t = ok.clone();
    t.data[1] = 2.5;
    cases.push((
        t,
        MseedEncoding::Int32,
        "sample 1 is 2.5; Int32 needs integer values",
    ));
    let mut t = ok.clone();
    t.data[0] = 3e9;
    cases.push((t, MseedEncoding::Steim2, "sample 0 is 3000000000; Steim2"));
    let mut t = ok.clone();
    t.station = "TOOLONG".into();
    cases.push((
        t,
        MseedEncoding::Float32,
        "station code \"TOOLONG\" must be at most 5",
    ));
    let mut t = ok.clone();
    t.sample_rate = 123_456.7;
    cases.push((t, MseedEncoding::Float32, "sample rate 123456.7"));
    for (t, enc, want) in cases {
        let e = write_mseed(&p, &[ok.clone(), t], enc)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("w.mseed: trace 1 (XX.") && e.contains(want),
            "{e}"
        );
        assert!(!p.exists() && !dir.path().join("w.mseed.partial").exists());
    }
}

fn testdata(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("testdata")
        .join(name)
}

#[test]
fn reads_obspy_steim1_and_little_endian_float32() {
    // Formulas and provenance: testdata/README.md.
    let st = read_mseed(&testdata("obspy_steim1.mseed")).unwrap();
    assert_eq!(st.len(), 1);
    assert_eq!(
        (st[0].id(), st[0].sample_rate),
        ("XX.OBSPY.00.LHZ".into(), 0.25)
    );
    assert_eq!(
        st[0].start_ns,
        parse_utc("2024-02-29T12:34:56.789012Z").unwrap()
    );
    let want: Vec<f64> = (0..500)
        .map(|i| (10f64.powi(2 + 3 * (i / 200)) * (i as f64 / 7.0).sin()).round())
        .collect();
    assert_eq!(st[0].data, want);
    let st = read_mseed(&testdata("obspy_float32_le.mseed")).unwrap();
    assert_eq!(
        (st.len(), st[0].id(), st[0].sample_rate),
        (1, "XX.OBSPY.01.HHN".into(), 100.0)
    );
    assert_eq!(st[0].start_ns, parse_utc("2023-12-31T23:59:58.5Z").unwrap());
    assert_eq!(st[0].data.len(), 300);
    for (i, v) in st[0].data.iter().enumerate() {
        let x = i as f64;
        assert_eq!(
            *v,
            ((x / 10.0).sin() * (-x / 100.0).exp()) as f32 as f64,
            "sample {i}"
        );
    }
}

#[test]
fn reads_obspy_little_endian_steim1_and_steim2() {
    // libmseed's little-endian Steim: 8- and 16-bit differences in memory order.
    let st = read_mseed(&testdata("obspy_steim_le.mseed")).unwrap();
    let want: Vec<f64> = (0..400)
        .map(|i| (10f64.powi(1 + i / 100) * (i as f64 / 3.0).sin()).round())
        .collect();
    let ids: Vec<String> = st.iter().map(Trace::id).collect();
    assert_eq!(ids, ["XX.OBSPY..HH1", "XX.OBSPY..HH2"]);
    for tr in &st {
        assert_eq!(
            (tr.sample_rate, tr.start_ns),
            (50.0, parse_utc("2025-01-01").unwrap())
        );
        assert_eq!(tr.data, want, "{}", tr.id());
    }
}

/// The three files python/tests/test_rust_seismic_io.py reads with obspy
/// (committed under python/tests/data), written into `dir`; the formulas
/// there, and in [`python_test_data_is_what_the_writers_write`], must match
/// these.
fn write_python_files(dir: &Path) -> [PathBuf; 3] {
    let steim: Vec<f64> = (0..6000)
        .map(|i| (10f64.powi(1 + i / 1000) * (i as f64 / 10.0).sin()).round())
        .collect();
    let mut tr = trace(steim, 1e6, "2026-12-13T10:00:00.000000Z");
    tr.station = "RUST".into();
    tr.channel = "GHZ".into();
    let p_steim = dir.join("rust_steim2.mseed");
    write_mseed(&p_steim, std::slice::from_ref(&tr), MseedEncoding::Steim2).unwrap();
    let f64s = (0..1500)
        .map(|i| (i as f64 / 10.0).sin() * (-(i as f64) / 500.0).exp() * 1e-9)
        .collect();
    let mut tr = trace(f64s, 2e5, "2026-12-13T10:00:00.123456Z");
    tr.station = "RUST".into();
    tr.channel = "FHZ".into();
    let p_f64 = dir.join("rust_float64.mseed");
    write_mseed(&p_f64, std::slice::from_ref(&tr), MseedEncoding::Float64).unwrap();
    let sac = (0..1000)
        .map(|i| (i as f64 / 10.0).sin() * i as f64)
        .collect();
    let mut tr = trace(sac, 100.0, "2024-02-29T23:59:59.987654Z");
    tr.station = "RUST".into();
    tr.location = "10".into();
    tr.channel = "BHN".into();
    let p_sac = dir.join("rust_trace.sac");
    write_sac(&p_sac, &tr).unwrap();
    [p_steim, p_f64, p_sac]
}

/// python/tests/data of the repository (this crate is one folder below the
/// repository root).
fn python_data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../python/tests/data")
}

/// The files python/tests/test_rust_seismic_io.py reads with obspy are what
/// the writers write now, and hold what that test says they hold:
/// - written afresh into a temporary folder, each is byte-identical to the
///   committed file under python/tests/data (so the obspy test never reads
///   a stale file; regenerate with [`generate_python_test_data`] after a
///   deliberate change of a writer);
/// - read back with this module's own readers, the committed files hold the
///   formulas' values, computed here (the same formulas as the Python
///   test): the Steim2 integers and the float64 samples exactly (both
///   encodings are lossless), the SAC samples to f32 rounding (SAC stores
///   f32: a relative 2^-24, 6e-8), with the ids, sample rates, start times
///   and record counts (4096-byte records: 3 each) the obspy test checks.
#[test]
fn python_test_data_is_what_the_writers_write() {
    let tmp = tempfile::tempdir().unwrap();
    let committed = python_data_dir();
    for p in write_python_files(tmp.path()) {
        let name = p.file_name().unwrap();
        let fresh = std::fs::read(&p).unwrap();
        let old = std::fs::read(committed.join(name))
            .unwrap_or_else(|e| panic!("python/tests/data/{}: {e}", name.to_string_lossy()));
        assert!(
            fresh == old,
            "python/tests/data/{} is not what the writer writes now ({} bytes against {}); \
             regenerate it: cargo test -p seismic_io generate_python_test_data -- --ignored",
            name.to_string_lossy(),
            fresh.len(),
            old.len()
        );
    }
    let st = read_mseed(&committed.join("rust_steim2.mseed")).unwrap();
    assert_eq!(st.len(), 1);
    assert_eq!(
        (st[0].id(), st[0].sample_rate, st[0].start_ns),
        (
            "XX.RUST.00.GHZ".to_string(),
            1e6,
            parse_utc("2026-12-13T10:00:00.000000Z").unwrap()
        )
    );
    let want: Vec<f64> = (0..6000)
        .map(|i| (10f64.powi(1 + i / 1000) * (i as f64 / 10.0).sin()).round())
        .collect();
    assert_eq!(st[0].data, want);
    assert_eq!(
        std::fs::metadata(committed.join("rust_steim2.mseed"))
            .unwrap()
            .len(),
        3 * 4096
    );
    let st = read_mseed(&committed.join("rust_float64.mseed")).unwrap();
    assert_eq!(st.len(), 1);
    assert_eq!(
        (st[0].id(), st[0].sample_rate, st[0].start_ns),
        (
            "XX.RUST.00.FHZ".to_string(),
            2e5,
            parse_utc("2026-12-13T10:00:00.123456Z").unwrap()
        )
    );
    let want: Vec<f64> = (0..1500)
        .map(|i| (i as f64 / 10.0).sin() * (-(i as f64) / 500.0).exp() * 1e-9)
        .collect();
    assert_eq!(st[0].data, want);
    assert_eq!(
        std::fs::metadata(committed.join("rust_float64.mseed"))
            .unwrap()
            .len(),
        3 * 4096
    );
    let tr = read_sac(&committed.join("rust_trace.sac")).unwrap();
    assert_eq!(tr.id(), "XX.RUST.10.BHN");
    assert!(
        (tr.sample_rate / 100.0 - 1.0).abs() < 1e-7,
        "{}",
        tr.sample_rate
    );
    let t0 = parse_utc("2024-02-29T23:59:59.987654Z").unwrap();
    assert!(
        (tr.start_ns - t0).abs() <= 1000,
        "start {} ns off",
        tr.start_ns - t0
    );
    assert_eq!(tr.data.len(), 1000);
    for (i, v) in tr.data.iter().enumerate() {
        let w = (i as f64 / 10.0).sin() * i as f64;
        assert!(
            (v - w).abs() <= 6e-8 * w.abs(),
            "SAC sample {i}: {v} against {w}"
        );
    }
}

/// Generator, not a check: rewrites the files under python/tests/data that
/// python/tests/test_rust_seismic_io.py reads, after a deliberate change of
/// a writer (`cargo test -p seismic_io generate_python_test_data --
/// --ignored`); [`python_test_data_is_what_the_writers_write`] then passes
/// again. Review the Python test's formulas against [`write_python_files`].
#[test]
#[ignore = "generator: rewrites python/tests/data"]
fn generate_python_test_data() {
    let dir = python_data_dir();
    for p in write_python_files(&dir) {
        assert!(p.exists(), "{}", p.display());
    }
}
