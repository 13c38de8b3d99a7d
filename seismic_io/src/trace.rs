//! The in-memory trace, UTC time conversion, station-code checks and the
//! write-then-rename helper shared by the MiniSEED and SAC writers.

use anyhow::{anyhow, bail, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Nanoseconds per second.
pub(crate) const NS: i64 = 1_000_000_000;
/// Nanoseconds per day.
const NS_DAY: i64 = 86_400 * NS;

/// One continuous segment of samples of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Network code, up to 2 characters in MiniSEED 2.
    pub network: String,
    /// Station code, up to 5 characters in MiniSEED 2.
    pub station: String,
    /// Location code, up to 2 characters in MiniSEED 2 (often empty).
    pub location: String,
    /// Channel code, up to 3 characters in MiniSEED 2.
    pub channel: String,
    /// Time of the first sample, ns since 1970-01-01T00:00:00 UTC.
    pub start_ns: i64,
    /// Samples per second.
    pub sample_rate: f64,
    /// The samples, in the data's own units.
    pub data: Vec<f64>,
}

impl Trace {
    /// `"NET.STA.LOC.CHA"` (an empty location gives `"NET.STA..CHA"`).
    pub fn id(&self) -> String {
        format!(
            "{}.{}.{}.{}",
            self.network, self.station, self.location, self.channel
        )
    }

    /// Time of the last sample, ns since the epoch (the start time for a
    /// trace without samples).
    pub fn end_ns(&self) -> i64 {
        self.time_of(self.data.len().saturating_sub(1))
    }

    /// Time of sample `i`, ns since the epoch, rounded to the nearest ns
    /// (saturating at the ends of i64: an absurd rate gives an absurd time,
    /// not an overflow).
    pub(crate) fn time_of(&self, i: usize) -> i64 {
        self.start_ns
            .saturating_add((i as f64 * 1e9 / self.sample_rate).round() as i64)
    }
}

pub(crate) fn is_leap(y: i64) -> bool {
    (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
}

/// Days from 1970-01-01 to January 1 of year `y` (negative before 1970).
pub(crate) fn days_before_year(y: i64) -> i64 {
    // Leap years among 1..=n of the proleptic Gregorian calendar.
    let leaps = |n: i64| n.div_euclid(4) - n.div_euclid(100) + n.div_euclid(400);
    365 * (y - 1970) + leaps(y - 1) - leaps(1969)
}

/// ns since the epoch from year, day of year (1-based) and time of day. The
/// fields are not range-checked here; callers check them.
pub(crate) fn ns_from_ordinal(year: i64, doy: i64, h: i64, m: i64, s: i64, frac_ns: i64) -> i64 {
    let days = days_before_year(year) + doy - 1;
    days * NS_DAY + ((h * 60 + m) * 60 + s) * NS + frac_ns
}

/// [`ns_from_ordinal`] without overflow: `None` when the time is outside
/// the 1677-09-21..2262-04-11 that i64 ns can hold.
pub(crate) fn checked_ns_from_ordinal(
    year: i64,
    doy: i64,
    h: i64,
    m: i64,
    s: i64,
    frac_ns: i64,
) -> Option<i64> {
    let days = days_before_year(year) as i128 + doy as i128 - 1;
    let ns = days * NS_DAY as i128
        + ((h as i128 * 60 + m as i128) * 60 + s as i128) * NS as i128
        + frac_ns as i128;
    i64::try_from(ns).ok()
}

/// Broken-down UTC time: year, day of year (1-based), hour, minute, second,
/// nanoseconds.
pub(crate) fn ordinal_from_ns(ns: i64) -> (i64, i64, i64, i64, i64, i64) {
    let days = ns.div_euclid(NS_DAY);
    let mut rem = ns.rem_euclid(NS_DAY);
    let mut year = 1970 + days.div_euclid(365);
    while days_before_year(year) > days {
        year -= 1;
    }
    while days_before_year(year + 1) <= days {
        year += 1;
    }
    let doy = days - days_before_year(year) + 1;
    let frac = rem % NS;
    rem /= NS;
    (year, doy, rem / 3600, rem / 60 % 60, rem % 60, frac)
}

/// Days in each month of year `y`.
fn month_days(y: i64) -> [i64; 12] {
    let feb = if is_leap(y) { 29 } else { 28 };
    [31, feb, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]
}

const UTC_FORMAT: &str = "expected e.g. 2026-12-13T10:00:00.000000Z (also 2026-347T10:00:00Z \
     with a day of year, a date alone, up to 9 fractional digits, Z optional)";

/// Parse an ISO-8601 UTC time such as `"2026-12-13T10:00:00.000000Z"` to ns
/// since the epoch. Also accepted: a day of year (`"2026-347T10:00:00Z"`), a
/// date alone (midnight), minutes without seconds, 0 to 9 fractional digits,
/// with or without the trailing `Z`. Other time zones are an error.
pub fn parse_utc(s: &str) -> Result<i64> {
    parse_utc_inner(s.trim()).map_err(|why| anyhow!("invalid UTC time {s:?}: {why}; {UTC_FORMAT}"))
}

fn parse_utc_inner(s: &str) -> Result<i64, String> {
    let s = s.strip_suffix(['Z', 'z']).unwrap_or(s);
    let (date, time) = match s.split_once(['T', 't', ' ']) {
        Some((d, t)) => (d, Some(t)),
        None => (s, None),
    };
    let num = |part: &str, what: &str, digits: usize| -> Result<i64, String> {
        if part.len() != digits || !part.bytes().all(|b| b.is_ascii_digit()) {
            return Err(format!("{what} {part:?} is not {digits} digits"));
        }
        Ok(part.parse::<i64>().unwrap())
    };
    let fields: Vec<&str> = date.split('-').collect();
    let (year, doy) = match fields[..] {
        [y, m, d] => {
            let year = num(y, "year", 4)?;
            let month = num(m, "month", 2)?;
            let day = num(d, "day", 2)?;
            let md = month_days(year);
            if !(1..=12).contains(&month) {
                return Err(format!("month {month} is not 01..12"));
            }
            if day < 1 || day > md[month as usize - 1] {
                return Err(format!("day {day} is not in month {month} of {year}"));
            }
            let before: i64 = md[..month as usize - 1].iter().sum();
            (year, before + day)
        }
        [y, d] => {
            let year = num(y, "year", 4)?;
            let doy = num(d, "day of year", 3)?;
            let len = if is_leap(year) { 366 } else { 365 };
            if doy < 1 || doy > len {
                return Err(format!("day of year {doy} is not 001..{len} in {year}"));
            }
            (year, doy)
        }
        _ => return Err(format!("date {date:?} is neither YYYY-MM-DD nor YYYY-DDD")),
    };
    let (mut h, mut m, mut sec, mut frac) = (0, 0, 0, 0);
    if let Some(t) = time {
        if t.contains(['+', '-']) {
            return Err("only UTC is accepted (no time-zone offsets)".into());
        }
        let (hms, f) = match t.split_once('.') {
            Some((a, b)) => (a, Some(b)),
            None => (t, None),
        };
        let parts: Vec<&str> = hms.split(':').collect();
        if !(2..=3).contains(&parts.len()) {
            return Err(format!("time {t:?} is not HH:MM[:SS[.fff]]"));
        }
        h = num(parts[0], "hour", 2)?;
        m = num(parts[1], "minute", 2)?;
        if let Some(p) = parts.get(2) {
            sec = num(p, "second", 2)?;
        }
        if h > 23 || m > 59 || sec > 59 {
            return Err(format!("time {hms} is out of range (00:00:00..23:59:59)"));
        }
        if let Some(f) = f {
            if parts.len() != 3 || f.is_empty() || f.len() > 9 {
                return Err(format!("fraction {f:?} needs seconds and 1 to 9 digits"));
            }
            frac = num(f, "fraction", f.len())? * 10i64.pow(9 - f.len() as u32);
        }
    }
    // i64 ns covers 1677-09-21 to 2262-04-11; check in i128 to give an error
    // instead of wrapping.
    let days = days_before_year(year) as i128 + doy as i128 - 1;
    let ns = days * NS_DAY as i128 + (((h * 60 + m) * 60 + sec) * NS + frac) as i128;
    i64::try_from(ns).map_err(|_| "outside the years 1678..2262 that i64 ns can hold".into())
}

/// Format ns since the epoch as `"2026-12-13T10:00:00.000000Z"`: six
/// fractional digits, or nine when the time is not on a microsecond, so that
/// [`parse_utc`] gives back the same value.
pub fn format_utc(ns: i64) -> String {
    let (year, doy, h, m, s, frac) = ordinal_from_ns(ns);
    let md = month_days(year);
    let (mut month, mut day) = (0, doy);
    while day > md[month] {
        day -= md[month];
        month += 1;
    }
    let frac = if frac % 1000 == 0 {
        format!("{:06}", frac / 1000)
    } else {
        format!("{frac:09}")
    };
    format!(
        "{year:04}-{:02}-{day:02}T{h:02}:{m:02}:{s:02}.{frac}Z",
        month + 1
    )
}

/// Check a station/network/location/channel code for a header field of `max`
/// characters: ASCII letters and digits only.
pub(crate) fn check_code(what: &str, code: &str, max: usize) -> Result<()> {
    if code.len() > max || !code.bytes().all(|b| b.is_ascii_alphanumeric()) {
        bail!("{what} code {code:?} must be at most {max} ASCII letters or digits");
    }
    Ok(())
}

/// Write `bytes` to `<path>.partial`, flush it to disk and rename it to
/// `path`, so that no half-written file ever appears under the real name. The
/// partial file is removed on failure.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut name = path
        .file_name()
        .ok_or_else(|| anyhow!("{}: not a file name to write to", path.display()))?
        .to_os_string();
    name.push(".partial");
    let tmp: PathBuf = path.with_file_name(name);
    let written = fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    if let Err(e) = written.and_then(|()| fs::rename(&tmp, path)) {
        let _ = fs::remove_file(&tmp);
        bail!("writing {} (via {}): {e}", path.display(), tmp.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_and_end_time() {
        let tr = Trace {
            network: "XX".into(),
            station: "S1".into(),
            location: String::new(),
            channel: "HHZ".into(),
            start_ns: 1_000,
            sample_rate: 200.0,
            data: vec![0.0; 11],
        };
        assert_eq!(tr.id(), "XX.S1..HHZ");
        assert_eq!(tr.end_ns(), 1_000 + 50_000_000);
    }

    #[test]
    fn utc_round_trip() {
        let t = parse_utc("2026-12-13T10:00:00.000000Z").unwrap();
        assert_eq!(t, 1_797_156_000 * NS);
        assert_eq!(format_utc(t), "2026-12-13T10:00:00.000000Z");
        for ns in [
            0,
            -1,
            1,
            951_782_400 * NS + 123_456_789,
            -2_208_988_800 * NS,
            i64::MAX / 2,
        ] {
            assert_eq!(
                parse_utc(&format_utc(ns)).unwrap(),
                ns,
                "{}",
                format_utc(ns)
            );
        }
        assert_eq!(format_utc(-1), "1969-12-31T23:59:59.999999999Z");
        assert_eq!(parse_utc("1970-01-01").unwrap(), 0);
        assert_eq!(parse_utc(" 1970-01-01T00:01 ").unwrap(), 60 * NS);
        assert_eq!(parse_utc("1970-01-01T00:00:00.5").unwrap(), NS / 2);
    }

    #[test]
    fn utc_leap_year_day_of_year() {
        let leap_day = parse_utc("2024-02-29T12:00:00Z").unwrap();
        assert_eq!(ordinal_from_ns(leap_day).1, 60);
        assert_eq!(parse_utc("2024-060T12:00:00Z").unwrap(), leap_day);
        let last = parse_utc("2024-12-31T23:59:59.999999Z").unwrap();
        assert_eq!(ordinal_from_ns(last).1, 366);
        assert_eq!(
            format_utc(parse_utc("2024-366").unwrap()),
            "2024-12-31T00:00:00.000000Z"
        );
        assert_eq!(
            format_utc(parse_utc("2023-060").unwrap()),
            "2023-03-01T00:00:00.000000Z"
        );
        assert_eq!(
            format_utc(parse_utc("2000-060").unwrap()),
            "2000-02-29T00:00:00.000000Z"
        );
        assert!(parse_utc("2023-02-29").is_err());
        assert!(parse_utc("1900-02-29").is_err());
        assert!(parse_utc("2023-366").is_err());
        assert_eq!(
            parse_utc("2001-01-01").unwrap() - parse_utc("2000-01-01").unwrap(),
            366 * NS_DAY
        );
    }

    #[test]
    fn utc_errors_say_what_is_valid() {
        for bad in [
            "2026-13-01",
            "2026-12-13T24:00:00",
            "2026-12-13T10:00:00+01:00",
            "yesterday",
            "2026-12-13T10:00:00.1234567890",
        ] {
            let e = parse_utc(bad).unwrap_err().to_string();
            assert!(
                e.contains(bad) && e.contains("2026-12-13T10:00:00.000000Z"),
                "{e}"
            );
        }
        assert!(parse_utc("2300-01-01")
            .unwrap_err()
            .to_string()
            .contains("1678..2262"));
    }

    #[test]
    fn atomic_write_leaves_no_partial() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.bin");
        write_atomic(&p, b"abc").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"abc");
        assert!(!dir.path().join("a.bin.partial").exists());
        let bad = dir.path().join("no_such_dir").join("b.bin");
        assert!(write_atomic(&bad, b"x")
            .unwrap_err()
            .to_string()
            .contains("b.bin"));
    }
}
