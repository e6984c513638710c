//! Time stamps written as dates: ISO 8601 / RFC 3339 date-times, as loggers and data frames
//! export them (`2024-03-01 12:00:00.005`, `2024-03-01T12:00:00.005+01:00`).
//!
//! A date-time is read as seconds since 1970-01-01 00:00:00 UTC (proleptic Gregorian
//! calendar, no leap seconds), so intervals between rows are exact to the f64's resolution
//! there: 2.4e-7 s in this century. Without a zone designator the time is taken as UTC, which
//! changes no interval.
//!
//! ```
//! use zupt_core::timestamp::parse_datetime;
//! assert_eq!(parse_datetime(b"1970-01-02 00:00:01.5"), Some(86_401.5));
//! assert_eq!(parse_datetime(b"1970-01-01T01:00:00+01:00"), Some(0.0));
//! assert_eq!(parse_datetime(b"2024-02-30 00:00:00"), None); // no such day
//! ```

/// Days from 1970-01-01 to `y`-`m`-`d` (proleptic Gregorian), for a valid date.
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    // Howard Hinnant's algorithm: years start in March, so the leap day ends a year.
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

fn days_in_month(y: i64, m: i64) -> i64 {
    match m {
        2 if (y % 4 == 0 && y % 100 != 0) || y % 400 == 0 => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// A cursor over the bytes of a date-time.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    /// Exactly `n` decimal digits as a number.
    fn digits(&mut self, n: usize) -> Option<i64> {
        let s = self.b.get(self.at..self.at + n)?;
        if !s.iter().all(u8::is_ascii_digit) {
            return None;
        }
        self.at += n;
        Some(s.iter().fold(0, |v, &c| v * 10 + i64::from(c - b'0')))
    }

    /// The byte `c` next, consumed.
    fn eat(&mut self, c: u8) -> Option<()> {
        (self.b.get(self.at) == Some(&c)).then(|| self.at += 1)
    }

    fn peek(&self) -> Option<u8> {
        self.b.get(self.at).copied()
    }
}

/// `bytes` as a date-time `YYYY-MM-DD[T| ]hh:mm:ss[(.|,)fraction][Z|±hh:mm|±hhmm]`, in seconds
/// since 1970-01-01 UTC; `None` if it is not one (or names a day or time that does not exist).
pub fn parse_datetime(bytes: &[u8]) -> Option<f64> {
    let mut c = Cursor { b: bytes, at: 0 };
    let y = c.digits(4)?;
    c.eat(b'-')?;
    let mo = c.digits(2)?;
    c.eat(b'-')?;
    let d = c.digits(2)?;
    if !(1..=12).contains(&mo) || d < 1 || d > days_in_month(y, mo) {
        return None;
    }
    if c.eat(b'T').is_none() {
        c.eat(b' ')?;
    }
    let h = c.digits(2)?;
    c.eat(b':')?;
    let mi = c.digits(2)?;
    c.eat(b':')?;
    let s = c.digits(2)?;
    if h > 23 || mi > 59 || s > 59 {
        return None;
    }
    let mut frac = 0.0;
    if matches!(c.peek(), Some(b'.' | b',')) {
        c.at += 1;
        let start = c.at;
        while c.peek().is_some_and(|x| x.is_ascii_digit()) {
            c.at += 1;
        }
        let digits = &bytes[start..c.at];
        if digits.is_empty() || digits.len() > 18 {
            return None;
        }
        let v = digits
            .iter()
            .fold(0u64, |v, &x| v * 10 + u64::from(x - b'0'));
        frac = v as f64 / 10f64.powi(digits.len() as i32);
    }
    let offset_s = match c.peek() {
        None => 0,
        Some(b'Z') => {
            c.at += 1;
            0
        }
        Some(sign @ (b'+' | b'-')) => {
            c.at += 1;
            let oh = c.digits(2)?;
            c.eat(b':');
            let om = c.digits(2)?;
            if oh > 23 || om > 59 {
                return None;
            }
            let o = oh * 3600 + om * 60;
            if sign == b'+' {
                o
            } else {
                -o
            }
        }
        Some(_) => return None,
    };
    if c.at != bytes.len() {
        return None;
    }
    let whole = days_from_civil(y, mo, d) * 86_400 + h * 3600 + mi * 60 + s - offset_s;
    Some(whole as f64 + frac)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known instants: the Unix epoch, a leap day, the end of a century that is not leap and
    /// one that is, and an offset that crosses midnight.
    #[test]
    fn known_instants() {
        assert_eq!(parse_datetime(b"1970-01-01 00:00:00"), Some(0.0));
        assert_eq!(parse_datetime(b"1970-01-01T00:00:00Z"), Some(0.0));
        // 2024-02-29 is day 19,782 after the epoch.
        assert_eq!(
            parse_datetime(b"2024-02-29 00:00:00"),
            Some(19_782.0 * 86_400.0)
        );
        assert_eq!(parse_datetime(b"1900-02-29 00:00:00"), None);
        assert!(parse_datetime(b"2000-02-29 00:00:00").is_some());
        assert_eq!(
            parse_datetime(b"2024-03-01T00:30:00+01:00"),
            parse_datetime(b"2024-02-29 23:30:00")
        );
        assert_eq!(
            parse_datetime(b"2024-03-01T00:30:00-0130"),
            parse_datetime(b"2024-03-01 02:00:00")
        );
    }

    /// Fractions of a second keep the interval between samples: 5 ms apart, with a point or a
    /// comma, with three to nine digits.
    #[test]
    fn fractions_keep_the_interval() {
        let a = parse_datetime(b"2024-03-01 12:00:00.000").unwrap();
        for b in [
            &b"2024-03-01 12:00:00.005"[..],
            b"2024-03-01 12:00:00,005",
            b"2024-03-01 12:00:00.005000",
            b"2024-03-01 12:00:00.005000000",
        ] {
            let dt = parse_datetime(b).unwrap() - a;
            assert!((dt - 0.005).abs() < 5e-7, "{dt}");
        }
    }

    /// Anything else is not a date-time.
    #[test]
    fn malformed_is_none() {
        for s in [
            &b""[..],
            b"12.5",
            b"2024-13-01 00:00:00",
            b"2024-04-31 00:00:00",
            b"2024-03-01 24:00:00",
            b"2024-03-01 12:60:00",
            b"2024-03-01 12:00:60",
            b"2024-03-01 12:00",
            b"2024-03-01 12:00:00.",
            b"2024-03-01 12:00:00 ",
            b"2024-03-01 12:00:00+1",
            b"2024-3-01 12:00:00",
            b"2024/03/01 12:00:00",
        ] {
            assert_eq!(parse_datetime(s), None, "{}", String::from_utf8_lossy(s));
        }
    }
}
