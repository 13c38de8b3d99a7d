//! Property tests of the readers and writers, on cases drawn by a small
//! deterministic generator (splitmix64, fixed seeds: every run draws the
//! same cases, and a failure names the case that reproduces it).
//!
//! - Round trip: random integer series (lengths 0..5000, differences of
//!   every width up to the Steim limits with their extremes, runs of equal
//!   values, i32::MIN/MAX), one to three traces a file at random rates,
//!   start times and codes, written as Steim1, Steim2, int32, float32 and
//!   float64 MiniSEED and as SAC, read back identical (float32 MiniSEED and
//!   SAC: identical to the samples rounded to f32). Empty traces are write
//!   errors.
//! - Robustness: valid files (those written here, the obspy files in
//!   testdata/, a hand-built int16 record with blockette 100) with random
//!   byte, bit and header-field mutations, truncations, insertions, deletions
//!   and spliced records, and random byte strings with and without a valid
//!   header, fed to both readers: each returns `Ok` or `Err`, never panics,
//!   finishes (a watchdog fails the test if a case hangs), allocates at most
//!   in proportion to its input (a counting allocator records the largest
//!   single allocation), and an `Ok` holds no more samples than its bytes
//!   can encode.

use crate::{mseed, sac, MseedEncoding, Trace};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

/// splitmix64 (Steele, Lea and Flood 2014).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in 0..n (n > 0; the modulo bias is irrelevant here).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// Uniform in lo..=hi.
    fn int(&mut self, lo: i64, hi: i64) -> i64 {
        let span = (hi as i128 - lo as i128 + 1) as u128;
        (lo as i128 + (self.next() as u128 % span) as i128) as i64
    }

    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }

    fn byte(&mut self) -> u8 {
        self.next() as u8
    }
}

// ---- The largest single allocation of this thread ----

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    let _ = LARGEST.try_with(|c| c.set(c.get().max(size)));
}

/// The system allocator, noting the largest request of each thread.
struct Watch;

unsafe impl GlobalAlloc for Watch {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note(l.size());
        unsafe { System.alloc(l) }
    }

    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note(l.size());
        unsafe { System.alloc_zeroed(l) }
    }

    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        note(new);
        unsafe { System.realloc(p, l, new) }
    }

    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static WATCH: Watch = Watch;

// ---- Round trip ----

/// `n` integer samples whose successive differences fit `bits` bits (33:
/// any i32 values), in segments of runs of equal values and of differences
/// of one width (4 to `bits` bits), with the width's extremes.
fn series(rng: &mut Rng, n: usize, bits: u32) -> Vec<i32> {
    let widths: Vec<u32> = [4, 5, 6, 7, 8, 10, 15, 16, 20, 24, 30, 31, 32, 33]
        .into_iter()
        .filter(|&w| w <= bits)
        .collect();
    let mut v: i64 = match rng.below(5) {
        0 => 0,
        1 => i32::MAX as i64,
        2 => i32::MIN as i64,
        _ => rng.int(i32::MIN as i64, i32::MAX as i64),
    };
    let mut x = Vec::with_capacity(n);
    while x.len() < n {
        let len = (1 + rng.below(300)).min(n - x.len());
        let w = match rng.below(8) {
            0 => 0,
            1 => bits,
            _ => rng.pick(&widths),
        };
        for _ in 0..len {
            x.push(v as i32);
            let d = if w == 0 {
                0
            } else {
                let half = 1i64 << (w - 1);
                match rng.below(6) {
                    0 => half - 1,
                    1 => -half,
                    _ => rng.int(-half, half - 1),
                }
            };
            // Clamping shortens a difference, never lengthens it.
            v = (v + d).clamp(i32::MIN as i64, i32::MAX as i64);
        }
    }
    x
}

/// Codes of 0..max letters or digits (at least `min`).
fn code(rng: &mut Rng, min: usize, max: usize) -> String {
    const ALNUM: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    let n = min + rng.below(max - min + 1);
    (0..n).map(|_| rng.pick(ALNUM) as char).collect()
}

/// Rates with an exact MiniSEED factor/multiplier and a float32 SAC DELTA
/// whose shortest reciprocal is the rate.
const RATES: [f64; 14] = [
    0.1, 0.25, 1.0, 2.5, 20.0, 40.0, 40.96, 50.0, 100.0, 200.0, 1000.0, 1e5, 2e5, 1e6,
];

/// A start time in 1901..2099 on a whole microsecond, often just before a
/// year's end (Dec 31 of a leap year is day 366).
fn start_ns(rng: &mut Rng) -> i64 {
    let year_end = |y: i64| crate::trace::ns_from_ordinal(y + 1, 1, 0, 0, 0, 0);
    let t = if rng.below(4) == 0 {
        year_end(rng.int(1901, 2098)) - rng.int(0, 10_000_000_000)
    } else {
        rng.int(year_end(1900), year_end(2098))
    };
    t.div_euclid(1000) * 1000
}

/// Length 0..5000, often short (a record or less), sometimes empty.
fn length(rng: &mut Rng) -> usize {
    match rng.below(10) {
        0 => rng.below(3),
        1 | 2 => rng.below(600),
        _ => rng.below(5001),
    }
}

const ENCODINGS: [(MseedEncoding, u32); 5] = [
    (MseedEncoding::Steim1, 32),
    (MseedEncoding::Steim2, 30),
    (MseedEncoding::Int32, 33),
    (MseedEncoding::Float32, 33),
    (MseedEncoding::Float64, 33),
];

/// What a writer stores for sample `v`.
fn stored(v: i32, enc: Option<MseedEncoding>) -> f64 {
    match enc {
        Some(MseedEncoding::Float32) | None => v as f32 as f64,
        _ => v as f64,
    }
}

/// Round trip of `cases` random files per encoding; returns a corpus of
/// valid MiniSEED files for the robustness test.
fn round_trips(seed: u64, cases: usize, corpus: &mut Vec<Vec<u8>>) {
    let mut rng = Rng(seed);
    let tmp = tempfile::tempdir().unwrap();
    for case in 0..cases {
        let (enc, bits) = ENCODINGS[case % ENCODINGS.len()];
        let ntraces = 1 + rng.below(3);
        let (network, station) = (code(&mut rng, 0, 2), code(&mut rng, 0, 5));
        let mut traces: Vec<(Trace, Vec<i32>)> = (0..ntraces)
            .map(|k| {
                let n = length(&mut rng);
                let ints = series(&mut rng, n, bits);
                let tr = Trace {
                    network: network.clone(),
                    station: station.clone(),
                    location: code(&mut rng, 0, 2),
                    channel: format!("{}{k}", code(&mut rng, 2, 2)),
                    start_ns: start_ns(&mut rng),
                    sample_rate: rng.pick(&RATES),
                    data: ints.iter().map(|&v| v as f64).collect(),
                };
                (tr, ints)
            })
            .collect();
        let desc = format!(
            "round-trip case {case} (seed {seed:#x}), {enc:?}, {:?}",
            traces
                .iter()
                .map(|(t, _)| (
                    t.id(),
                    t.sample_rate,
                    crate::format_utc(t.start_ns),
                    t.data.len()
                ))
                .collect::<Vec<_>>()
        );
        let what = || desc.clone();
        let all: Vec<Trace> = traces.iter().map(|(t, _)| t.clone()).collect();
        let written = mseed::encode(&all, enc);
        if let Some(k) = traces.iter().position(|(t, _)| t.data.is_empty()) {
            let e = written.expect_err(&what()).to_string();
            assert!(
                e.starts_with(&format!("trace {k} ")) && e.contains("no samples"),
                "{}: {e}",
                what()
            );
        } else {
            let bytes = written.unwrap_or_else(|e| panic!("{}: {e}", what()));
            assert_eq!(bytes.len() % 4096, 0, "{}", what());
            let back = mseed::decode(&bytes).unwrap_or_else(|e| panic!("{}: {e}", what()));
            let mut want: Vec<Trace> = traces
                .iter()
                .map(|(t, ints)| Trace {
                    data: ints.iter().map(|&v| stored(v, Some(enc))).collect(),
                    ..t.clone()
                })
                .collect();
            want.sort_by_key(|t| t.id());
            if back != want {
                let brief = |t: &[Trace]| {
                    t.iter()
                        .map(|t| {
                            (
                                t.id(),
                                t.sample_rate,
                                crate::format_utc(t.start_ns),
                                t.data.len(),
                            )
                        })
                        .collect::<Vec<_>>()
                };
                let first = back.iter().zip(&want).find_map(|(b, w)| {
                    b.data
                        .iter()
                        .zip(&w.data)
                        .position(|(x, y)| x != y)
                        .map(|i| (b.id(), i, b.data[i], w.data[i]))
                });
                panic!(
                    "{}: read back differs: {:?}; first differing sample (id, index, read, written): {first:?}",
                    what(),
                    brief(&back)
                );
            }
            if case % 50 == 0 {
                // Through the files too, now and then.
                let p = tmp.path().join("t.mseed");
                crate::write_mseed(&p, &all, enc).unwrap();
                assert_eq!(std::fs::read(&p).unwrap(), bytes, "{}", what());
                assert!(crate::read_mseed(&p).unwrap() == want, "{}", what());
            }
            if case % 10 < 5 && corpus.len() < 200 {
                // Up to three records of it for the robustness test.
                corpus.push(bytes[..bytes.len().min(3 * 4096)].to_vec());
            }
        }
        // Each trace as SAC (codes of up to 8 characters there).
        for (tr, ints) in traces.iter_mut() {
            tr.station = format!("{}{}", tr.station, code(&mut rng, 0, 3));
            tr.start_ns += rng.int(0, 999); // SAC keeps ns
            let written = sac::encode(tr);
            if ints.is_empty() {
                let e = written.expect_err(&what()).to_string();
                assert_eq!(e, "no samples", "{}", what());
                continue;
            }
            let bytes = written.unwrap_or_else(|e| panic!("{}: {e}", what()));
            let back = sac::decode(&bytes).unwrap_or_else(|e| panic!("{}: SAC: {e}", what()));
            let want = Trace {
                data: ints.iter().map(|&v| stored(v, None)).collect(),
                ..tr.clone()
            };
            assert!(
                back == want,
                "{}: SAC {} read back differs",
                what(),
                tr.id()
            );
        }
    }
}

#[test]
fn random_series_round_trip_in_every_encoding() {
    let mut corpus = Vec::new();
    round_trips(0x5e15_31c0_0000_0001, 1000, &mut corpus);
}

// ---- Robustness ----

/// Outcome of one reader on one input, checked.
fn check_reader(name: &str, bytes: &[u8], what: &dyn Fn() -> String) {
    LARGEST.with(|c| c.set(0));
    let got = catch_unwind(AssertUnwindSafe(|| match name {
        "MiniSEED" => mseed::decode(bytes).map(|t| t.iter().map(|t| t.data.len()).sum()),
        _ => sac::decode(bytes).map(|t| t.data.len()),
    }));
    let largest = LARGEST.with(|c| c.get());
    let samples: Result<usize, String> = match got {
        Ok(r) => r,
        Err(_) => {
            let p = std::env::temp_dir().join("seismic_io_robustness_case.bin");
            let _ = std::fs::write(&p, bytes);
            panic!(
                "{}: the {name} reader panicked (input saved to {})",
                what(),
                p.display()
            )
        }
    };
    // Output samples take 8 bytes each, their Vecs at most twice that while
    // growing; the input encodes at most 7 samples per 4 bytes (Steim2).
    let bound = 32 * bytes.len() + (64 << 10);
    assert!(
        largest <= bound,
        "{}: the {name} reader allocated {largest} bytes at once for {} bytes of input",
        what(),
        bytes.len()
    );
    if let Ok(n) = samples {
        assert!(
            n <= 2 * bytes.len(),
            "{}: {name}: {n} samples from {} bytes",
            what(),
            bytes.len()
        );
    }
}

/// MiniSEED header fields (offset, width) worth aiming at: year, day, time,
/// sample count, rate factor and multiplier, flags, blockette count,
/// correction, data offset, first blockette, and the blockettes behind it
/// (types, next offsets, encoding, word order, record length, usec).
const MSEED_FIELDS: [(usize, usize); 24] = [
    (6, 1),
    (20, 2),
    (22, 2),
    (24, 1),
    (25, 1),
    (26, 1),
    (28, 2),
    (30, 2),
    (32, 2),
    (34, 2),
    (36, 1),
    (39, 1),
    (40, 4),
    (44, 2),
    (46, 2),
    (48, 2),
    (50, 2),
    (52, 1),
    (53, 1),
    (54, 1),
    (56, 2),
    (58, 2),
    (60, 1),
    (61, 1),
];

/// Overwrite `width` bytes at `at` with an extreme or random value.
fn set_field(rng: &mut Rng, b: &mut [u8], at: usize, width: usize) {
    let v: u32 = match rng.below(6) {
        0 => 0,
        1 => u32::MAX,
        2 => 1 << (8 * width - 1), // the sign bit
        3 => (1 << (8 * width - 1)) - 1,
        4 => rng.below(4096) as u32,
        _ => rng.next() as u32,
    };
    let bytes = if rng.below(2) == 0 {
        v.to_be_bytes()
    } else {
        v.to_le_bytes()
    };
    let end = (at + width).min(b.len());
    if at < end {
        b[at..end].copy_from_slice(&bytes[..end - at]);
    }
}

/// One to four mutations of `b`; returns what they were.
fn mutate(rng: &mut Rng, b: &mut Vec<u8>, reclen: usize, sac: bool) -> Vec<String> {
    let mut done = Vec::new();
    for _ in 0..1 + rng.below(4) {
        if b.is_empty() {
            break;
        }
        let len = b.len();
        match rng.below(9) {
            0 => {
                let (at, v) = (rng.below(len), rng.byte());
                b[at] = v;
                done.push(format!("byte {at} = {v:#04x}"));
            }
            1 => {
                let (at, bit) = (rng.below(len), rng.below(8));
                b[at] ^= 1 << bit;
                done.push(format!("bit {bit} of byte {at} flipped"));
            }
            2 | 3 => {
                // A header field: MiniSEED of a random record, SAC a header word.
                let (at, width) = if sac {
                    (4 * rng.below(158), 4)
                } else {
                    let (off, w) = rng.pick(&MSEED_FIELDS);
                    (reclen * rng.below(len.div_ceil(reclen)) + off, w)
                };
                set_field(rng, b, at, width);
                done.push(format!("field at {at} ({width} bytes) set"));
            }
            4 => {
                let at = rng.below(len);
                b.truncate(at);
                done.push(format!("truncated to {at}"));
            }
            5 => {
                let (at, n) = (rng.below(len + 1), 1 + rng.below(300));
                let ins: Vec<u8> = (0..n).map(|_| rng.byte()).collect();
                b.splice(at..at, ins);
                done.push(format!("{n} random bytes inserted at {at}"));
            }
            6 => {
                let at = rng.below(len);
                let n = 1 + rng.below((len - at).min(600));
                b.drain(at..at + n);
                done.push(format!("{n} bytes deleted at {at}"));
            }
            7 => {
                // A record (or any chunk) copied over another place.
                let n = reclen.min(len);
                let (from, to) = (rng.below(len - n + 1), rng.below(len - n + 1));
                let chunk = b[from..from + n].to_vec();
                b[to..to + n].copy_from_slice(&chunk);
                done.push(format!("{n} bytes from {from} copied to {to}"));
            }
            _ => {
                // The data region: random words.
                for _ in 0..1 + rng.below(16) {
                    let (at, width) = (rng.below(len), 1 + rng.below(4));
                    set_field(rng, b, at, width);
                }
                done.push("random words set".into());
            }
        }
    }
    done
}

/// A hand-built 256-byte little-endian int16 record with blockette 100 (a
/// float rate) before blockette 1000.
fn int16_record_with_blockette_100() -> Vec<u8> {
    let mut r = vec![0u8; 256];
    r[..20].copy_from_slice(b"000001D STA01  BHZNN");
    r[20..22].copy_from_slice(&2024u16.to_le_bytes());
    r[22..24].copy_from_slice(&366u16.to_le_bytes());
    r[24..27].copy_from_slice(&[23, 59, 59]);
    r[28..30].copy_from_slice(&9999u16.to_le_bytes());
    r[30..32].copy_from_slice(&90u16.to_le_bytes());
    r[39] = 2;
    r[44..46].copy_from_slice(&64u16.to_le_bytes());
    r[46..48].copy_from_slice(&48u16.to_le_bytes());
    r[48..50].copy_from_slice(&100u16.to_le_bytes());
    r[50..52].copy_from_slice(&56u16.to_le_bytes());
    r[52..56].copy_from_slice(&12.5f32.to_le_bytes());
    r[56..58].copy_from_slice(&1000u16.to_le_bytes());
    r[60..63].copy_from_slice(&[1, 0, 8]);
    for i in 0..90 {
        r[64 + 2 * i..66 + 2 * i].copy_from_slice(&((i as i16 - 45) * 700).to_le_bytes());
    }
    r
}

/// The robustness cases; `done` counts them for the watchdog.
fn robustness(seed: u64, done: &AtomicUsize) {
    let mut rng = Rng(seed);
    let mut mseeds: Vec<(Vec<u8>, usize)> = Vec::new();
    let mut corpus = Vec::new();
    round_trips(seed ^ 0xc0ffee, 60, &mut corpus);
    mseeds.extend(corpus.into_iter().map(|b| (b, 4096)));
    let testdata = Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata");
    for f in [
        "obspy_steim1.mseed",
        "obspy_float32_le.mseed",
        "obspy_steim_le.mseed",
    ] {
        mseeds.push((std::fs::read(testdata.join(f)).unwrap(), 512));
    }
    let hand = int16_record_with_blockette_100();
    assert_eq!(mseed::decode(&hand).unwrap()[0].sample_rate, 12.5);
    mseeds.push((hand, 256));
    for (b, _) in &mseeds {
        mseed::decode(b).expect("the corpus is valid");
    }
    let mut sacs = vec![std::fs::read(testdata.join("obspy_be.sac")).unwrap()];
    for n in [1, 2, 50, 700] {
        let tr = Trace {
            network: "XX".into(),
            station: "S".into(),
            location: String::new(),
            channel: "HHZ".into(),
            start_ns: start_ns(&mut rng),
            sample_rate: 100.0,
            data: series(&mut rng, n, 33).into_iter().map(f64::from).collect(),
        };
        sacs.push(sac::encode(&tr).unwrap());
    }
    let mut case = 0;
    let mut run = |bytes: &[u8], what: &dyn Fn() -> String| {
        check_reader("MiniSEED", bytes, what);
        check_reader("SAC", bytes, what);
        case += 1;
        done.store(case, Ordering::Relaxed);
    };
    for k in 0..6000 {
        let (src, reclen) = &mseeds[rng.below(mseeds.len())];
        let mut b = src.clone();
        let how = mutate(&mut rng, &mut b, *reclen, false);
        run(&b, &|| {
            format!("robustness case {k} (seed {seed:#x}): MiniSEED {how:?}")
        });
    }
    for k in 0..3000 {
        let src = &sacs[rng.below(sacs.len())];
        let mut b = src.clone();
        let how = mutate(&mut rng, &mut b, 632, true);
        run(&b, &|| {
            format!("robustness case {k} (seed {seed:#x}): SAC {how:?}")
        });
    }
    for k in 0..2000 {
        // Random bytes; half of them behind a valid MiniSEED fixed header
        // and blockettes, or with a SAC header version and a matching NPTS.
        let n = rng.below(if k % 4 == 0 { 64 } else { 10_000 });
        let mut b: Vec<u8> = (0..n).map(|_| rng.byte()).collect();
        let kind = match k % 3 {
            0 if n >= 64 => {
                let (src, _) = &mseeds[rng.below(mseeds.len())];
                b[..64].copy_from_slice(&src[..64]);
                "behind a MiniSEED header"
            }
            1 if n >= 632 => {
                let big = rng.below(2) == 0;
                let w = |v: i32| {
                    if big {
                        v.to_be_bytes()
                    } else {
                        v.to_le_bytes()
                    }
                };
                b[304..308].copy_from_slice(&w(6));
                b[316..320].copy_from_slice(&w(((n - 632) / 4) as i32));
                b.truncate(632 + (n - 632) / 4 * 4);
                "with a SAC header version and NPTS"
            }
            _ => "",
        };
        run(&b, &|| {
            format!("random case {k} (seed {seed:#x}): {} bytes {kind}", b.len())
        });
    }
}

#[test]
fn damaged_and_random_bytes_are_errors_not_panics() {
    // A panic of a reader is caught and reported with its case; a hang is
    // reported by the watchdog below.
    let done = Arc::new(AtomicUsize::new(0));
    let (tx, rx) = mpsc::channel();
    let d = Arc::clone(&done);
    let worker = std::thread::spawn(move || {
        let r = catch_unwind(AssertUnwindSafe(|| robustness(0x0bad_5eed_0000_0002, &d)));
        let _ = tx.send(());
        r
    });
    let limit = Duration::from_secs(120);
    if rx.recv_timeout(limit).is_err() {
        panic!(
            "a reader did not finish: {} robustness cases done in {limit:?}, the next one hangs",
            done.load(Ordering::Relaxed)
        );
    }
    if let Err(e) = worker.join().unwrap() {
        std::panic::resume_unwind(e);
    }
    assert_eq!(done.load(Ordering::Relaxed), 11_000);
}
