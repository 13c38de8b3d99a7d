//! Steim1 and Steim2 compression of 32-bit integer samples (SEED 2.4 manual,
//! appendix B).
//!
//! The data are 64-byte frames of sixteen 32-bit words. Word 0 of a frame is
//! the control word: sixteen 2-bit nibbles, the first (bits 31-30) for word 0
//! itself. Words 1 and 2 of the first frame are the forward integration
//! constant (the record's first sample) and the reverse integration constant
//! (its last sample). The other words hold first differences; the first
//! difference of a record is taken from the last sample of the previous
//! record (0 when there is none) and is not used when decoding, since the
//! first sample is given.
//!
//! Writing (big-endian frames, both variants): each word holds as many
//! differences as fit its densest packing; Steim1 needs every difference to
//! fit 32 bits, Steim2 30 bits.
//!
//! Little-endian Steim data (word order 0 in blockette 1000) are read as
//! libmseed, and so obspy, writes them: 32-bit quantities byte-swapped, but
//! the four 8-bit differences of a word in memory order and the two 16-bit
//! differences of a Steim1 word in memory order, each swapped. Big-endian
//! data, the norm and all we write, read the same either way.

/// Bytes in a frame.
pub(crate) const FRAME: usize = 64;

/// Which Steim variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Steim {
    One,
    Two,
}

fn word(b: &[u8], big_endian: bool) -> u32 {
    let w = [b[0], b[1], b[2], b[3]];
    if big_endian {
        u32::from_be_bytes(w)
    } else {
        u32::from_le_bytes(w)
    }
}

/// The four bytes at `b` as one big-endian word of 8-bit (`size` 1) or 16-bit
/// (`size` 2) values that stand in memory order, each in the data's byte
/// order.
fn memory_order(b: &[u8], size: usize, big_endian: bool) -> u32 {
    if size == 2 && !big_endian {
        u32::from_be_bytes([b[1], b[0], b[3], b[2]])
    } else {
        u32::from_be_bytes([b[0], b[1], b[2], b[3]])
    }
}

/// Push `k` signed values of `bits` bits each, packed from the most
/// significant end of the low `k * bits` bits of `w`.
fn unpack(w: u32, k: u32, bits: u32, out: &mut Vec<i32>) {
    for j in 0..k {
        let v = w >> ((k - 1 - j) * bits);
        out.push(((v << (32 - bits)) as i32) >> (32 - bits));
    }
}

/// Decode `nsamples` samples from the Steim frames in `data` (whole frames;
/// a trailing partial frame is ignored), checking the result against the
/// reverse integration constant. Errors say what was wrong, without context.
pub(crate) fn decode(
    data: &[u8],
    nsamples: usize,
    kind: Steim,
    big_endian: bool,
) -> Result<Vec<i32>, String> {
    let name = if kind == Steim::One {
        "Steim1"
    } else {
        "Steim2"
    };
    if nsamples == 0 {
        return Ok(Vec::new());
    }
    // The header's count against what the frames can hold at most (every
    // word a difference word of the densest packing; words 1 and 2 of the
    // first frame are the integration constants), before allocating.
    let nframes = data.len() / FRAME;
    let per_word = if kind == Steim::One { 4 } else { 7 };
    let most = (nframes * 15).saturating_sub(2) * per_word;
    if nsamples > most {
        return Err(format!(
            "{name} data ({nframes} frames of {FRAME} bytes) hold at most {most} samples, the header says {nsamples}"
        ));
    }
    let mut diffs = Vec::with_capacity(nsamples + 7);
    let (mut x0, mut xn) = (0i32, 0i32);
    'frames: for f in 0..nframes {
        let fr = &data[f * FRAME..(f + 1) * FRAME];
        let ctrl = word(fr, big_endian);
        for i in 1..16 {
            let w = word(&fr[4 * i..], big_endian);
            if f == 0 && i == 1 {
                x0 = w as i32;
                continue;
            }
            if f == 0 && i == 2 {
                xn = w as i32;
                continue;
            }
            let nib = (ctrl >> (30 - 2 * i)) & 3;
            let dnib = w >> 30;
            match (kind, nib, dnib) {
                (_, 0, _) => {}
                (_, 1, _) => unpack(memory_order(&fr[4 * i..], 1, big_endian), 4, 8, &mut diffs),
                (Steim::One, 2, _) => {
                    unpack(memory_order(&fr[4 * i..], 2, big_endian), 2, 16, &mut diffs)
                }
                (Steim::One, 3, _) => unpack(w, 1, 32, &mut diffs),
                (Steim::Two, 2, 1) => unpack(w, 1, 30, &mut diffs),
                (Steim::Two, 2, 2) => unpack(w, 2, 15, &mut diffs),
                (Steim::Two, 2, 3) => unpack(w, 3, 10, &mut diffs),
                (Steim::Two, 3, 0) => unpack(w, 5, 6, &mut diffs),
                (Steim::Two, 3, 1) => unpack(w, 6, 5, &mut diffs),
                (Steim::Two, 3, 2) => unpack(w, 7, 4, &mut diffs),
                _ => {
                    return Err(format!(
                        "{name} frame {f} word {i}: nibble {nib:02b} with dnib {dnib:02b} is not a valid code"
                    ))
                }
            }
            if diffs.len() >= nsamples {
                break 'frames;
            }
        }
    }
    if diffs.len() < nsamples {
        return Err(format!(
            "{name} data ({nframes} frames) hold only {} of the {nsamples} samples in the header",
            diffs.len()
        ));
    }
    let mut x = Vec::with_capacity(nsamples);
    x.push(x0);
    for d in &diffs[1..nsamples] {
        x.push(x[x.len() - 1].wrapping_add(*d));
    }
    let last = x[nsamples - 1];
    if last != xn {
        return Err(format!(
            "{name} frame integrity check failed: last sample {last} vs reverse integration constant {xn}"
        ));
    }
    Ok(x)
}

/// A packing of differences into a word: (differences per word, bits each,
/// nibble, dnib).
type Packing = (usize, u32, u32, Option<u32>);

/// Steim1 packings, tried in order.
const STEIM1_PACKINGS: [Packing; 3] = [(4, 8, 1, None), (2, 16, 2, None), (1, 32, 3, None)];

/// Steim2 packings, tried in order.
const STEIM2_PACKINGS: [Packing; 7] = [
    (7, 4, 3, Some(2)),
    (6, 5, 3, Some(1)),
    (5, 6, 3, Some(0)),
    (4, 8, 1, None),
    (3, 10, 2, Some(3)),
    (2, 15, 2, Some(2)),
    (1, 30, 2, Some(1)),
];

fn fits(d: i64, bits: u32) -> bool {
    let half = 1i64 << (bits - 1);
    (-half..half).contains(&d)
}

/// Steim-encode samples `x[start..]` into at most `max_frames` big-endian
/// frames, as many as fit. The first difference is `x[start] - x[start-1]`
/// (0 when `start` is 0). Returns the frames used (a multiple of 64 bytes)
/// and the number of samples they hold. Errors when a difference does not
/// fit the variant's 32 (Steim1) or 30 (Steim2) bits.
pub(crate) fn encode(
    x: &[i32],
    start: usize,
    max_frames: usize,
    kind: Steim,
) -> Result<(Vec<u8>, usize), String> {
    let (name, limit, packings): (&str, u32, &[Packing]) = match kind {
        Steim::One => ("Steim1", 32, &STEIM1_PACKINGS),
        Steim::Two => ("Steim2", 30, &STEIM2_PACKINGS),
    };
    let diff = |i: usize| -> Result<i64, String> {
        let d = if i == 0 {
            0
        } else {
            x[i] as i64 - x[i - 1] as i64
        };
        if fits(d, limit) {
            Ok(d)
        } else {
            Err(format!(
                "the difference {d} between samples {} ({}) and {i} ({}) does not fit {name}'s {limit} bits; use Int32",
                i - 1,
                x[i - 1],
                x[i]
            ))
        }
    };
    let mut words = vec![0u32; max_frames * 16];
    let mut i = start;
    let mut used_frames = 0;
    'frames: for f in 0..max_frames {
        for w in 1..16 {
            if f == 0 && w < 3 {
                continue;
            }
            if i == x.len() {
                break 'frames;
            }
            used_frames = f + 1;
            let (k, nib, v) = pack_word(packings, x.len() - i, |j| diff(i + j))?;
            words[f * 16 + w] = v;
            words[f * 16] |= nib << (30 - 2 * w);
            i += k;
        }
    }
    let n = i - start;
    if n > 0 {
        words[1] = x[start] as u32;
        words[2] = x[i - 1] as u32;
    }
    let bytes = words[..used_frames * 16]
        .iter()
        .flat_map(|w| w.to_be_bytes())
        .collect();
    Ok((bytes, n))
}

/// Pack the next differences (`left` of them remain, `diff(j)` gives the
/// j-th) into one word with the first of `packings` that holds them. Returns
/// the count packed, the nibble and the word.
fn pack_word(
    packings: &[Packing],
    left: usize,
    diff: impl Fn(usize) -> Result<i64, String>,
) -> Result<(usize, u32, u32), String> {
    let mut ds = [0i64; 7];
    let avail = left.min(packings[0].0);
    for (j, d) in ds[..avail].iter_mut().enumerate() {
        *d = diff(j)?;
    }
    for &(k, bits, nib, dnib) in packings {
        if k > avail || !ds[..k].iter().all(|&d| fits(d, bits)) {
            continue;
        }
        let mask = (1u64 << bits) - 1;
        let mut v = dnib.map_or(0, |n| n << 30);
        for (j, d) in ds[..k].iter().enumerate() {
            v |= ((*d as u64 & mask) as u32) << ((k - 1 - j) as u32 * bits);
        }
        return Ok((k, nib, v));
    }
    unreachable!("a difference checked to fit the variant's widest packing always packs")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn steim2_round_trip_every_width() {
        // Runs of differences sized for each packing, with the extremes of each
        // width and of the 30-bit range, and wrap-free large jumps.
        let mut x = vec![5i32];
        let widths = [4u32, 5, 6, 8, 10, 15, 30];
        for (r, bits) in widths.iter().enumerate() {
            let half = 1i64 << (bits - 1);
            for j in 0..40i64 {
                let d = match j % 4 {
                    0 => half - 1,
                    1 => -half,
                    2 => (j * 7919 + r as i64) % half,
                    _ => -((j * 104729) % half),
                };
                x.push((x[x.len() - 1] as i64 + d) as i32);
            }
        }
        for start in [0, 1, 100] {
            let (bytes, n) = encode(&x, start, 63, Steim::Two).unwrap();
            assert_eq!(n, x.len() - start);
            assert_eq!(bytes.len() % FRAME, 0);
            let back = decode(&bytes, n, Steim::Two, true).unwrap();
            assert_eq!(back, x[start..]);
        }
        // A frame limit splits the data; the pieces decode to the whole.
        let (mut pos, mut all) = (0, Vec::new());
        while pos < x.len() {
            let (bytes, n) = encode(&x, pos, 2, Steim::Two).unwrap();
            assert!(bytes.len() <= 2 * FRAME && n > 0);
            all.extend(decode(&bytes, n, Steim::Two, true).unwrap());
            pos += n;
        }
        assert_eq!(all, x);
    }

    #[test]
    fn steim1_round_trip_every_width() {
        // Differences at the extremes of 8, 16 and 32 bits (i32::MIN to
        // i32::MAX and back is 2^32 - 1: too wide, so the 32-bit extremes
        // are reached from 0), runs of equal values, and frame limits.
        let mut x = vec![-7i32, -7, -7];
        for bits in [8u32, 16] {
            let half = 1i64 << (bits - 1);
            for j in 0..40i64 {
                let d =
                    [half - 1, -half, (j * 7919) % half, -((j * 104729) % half)][j as usize % 4];
                x.push((x[x.len() - 1] as i64 + d) as i32);
            }
        }
        x.extend([0, i32::MAX, 0, i32::MIN + 1, 0, i32::MIN, -1, i32::MAX - 1]);
        x.extend([5; 30]);
        for start in [0, 1, 50] {
            let (bytes, n) = encode(&x, start, 63, Steim::One).unwrap();
            assert_eq!(n, x.len() - start);
            assert_eq!(decode(&bytes, n, Steim::One, true).unwrap(), x[start..]);
        }
        let (mut pos, mut all) = (0, Vec::new());
        while pos < x.len() {
            let (bytes, n) = encode(&x, pos, 1, Steim::One).unwrap();
            assert!(bytes.len() == FRAME && n > 0);
            all.extend(decode(&bytes, n, Steim::One, true).unwrap());
            pos += n;
        }
        assert_eq!(all, x);
        let e = encode(&[i32::MIN, i32::MAX], 0, 63, Steim::One).unwrap_err();
        assert!(e.contains("does not fit Steim1's 32 bits"), "{e}");
    }

    #[test]
    fn more_samples_than_the_frames_can_hold_is_an_error() {
        // One frame: 13 difference words, 52 Steim1 or 91 Steim2 samples at
        // most; the count is refused before anything is decoded.
        let (b, _) = steim1_frame();
        let e = decode(&b, 53, Steim::One, true).unwrap_err();
        assert_eq!(
            e,
            "Steim1 data (1 frames of 64 bytes) hold at most 52 samples, the header says 53"
        );
        let e = decode(&b, 92, Steim::Two, true).unwrap_err();
        assert!(
            e.contains("hold at most 91 samples, the header says 92"),
            "{e}"
        );
        let e = decode(&b[..63], 1, Steim::Two, true).unwrap_err();
        assert!(
            e.contains("(0 frames of 64 bytes) hold at most 0 samples"),
            "{e}"
        );
    }

    #[test]
    fn steim2_too_large_difference_is_an_error() {
        let x = [0, 1 << 29, -5];
        let e = encode(&x, 0, 63, Steim::Two).unwrap_err();
        assert!(
            e.contains("between samples 0 (0) and 1") && e.contains("30 bits"),
            "{e}"
        );
    }

    /// One Steim1 frame built by hand: X0 = 100, then differences
    /// (ignored d0 = 9) 1, -2, 3 in bytes; 300, -400 in 16-bit halves;
    /// 100000 in a full word; so x = 100, 101, 99, 102, 402, 2, 100002.
    pub(crate) fn steim1_frame() -> (Vec<u8>, Vec<i32>) {
        let words: [u32; 6] = [
            0b00_00_00_01_10_11 << 20, // nibbles: ctrl, X0, Xn, 01, 10, 11
            100,
            100_002,
            u32::from_be_bytes([9, 1, (-2i8) as u8, 3]),
            (300u32 << 16) | ((-400i16) as u16 as u32),
            100_000,
        ];
        let mut b = vec![0u8; FRAME];
        for (i, w) in words.iter().enumerate() {
            b[4 * i..4 * i + 4].copy_from_slice(&w.to_be_bytes());
        }
        (b, vec![100, 101, 99, 102, 402, 2, 100_002])
    }

    #[test]
    fn steim1_hand_built_frame() {
        let (b, want) = steim1_frame();
        assert_eq!(decode(&b, 7, Steim::One, true).unwrap(), want);
        assert_eq!(decode(&b, 4, Steim::One, true).unwrap_err(),
            "Steim1 frame integrity check failed: last sample 102 vs reverse integration constant 100002");
        let e = decode(&b, 8, Steim::One, true).unwrap_err();
        assert!(e.contains("only 7 of the 8 samples"), "{e}");
        // The same frame little-endian as libmseed writes it: 32-bit words
        // swapped, the bytes of word 3 as they are, the halves of word 4 each
        // swapped.
        let mut le: Vec<u8> = b.chunks(4).flat_map(|w| [w[3], w[2], w[1], w[0]]).collect();
        le[12..16].copy_from_slice(&b[12..16]);
        le[16..20].copy_from_slice(&[b[17], b[16], b[19], b[18]]);
        assert_eq!(decode(&le, 7, Steim::One, false).unwrap(), want);
    }

    #[test]
    fn steim2_reserved_code_is_an_error() {
        let mut b = vec![0u8; FRAME];
        b[..4].copy_from_slice(&(0b11u32 << 24).to_be_bytes()); // word 3: nibble 11
        b[12..16].copy_from_slice(&(0b11u32 << 30).to_be_bytes()); // dnib 11
        let e = decode(&b, 2, Steim::Two, true).unwrap_err();
        assert!(e.contains("frame 0 word 3: nibble 11 with dnib 11"), "{e}");
    }
}
