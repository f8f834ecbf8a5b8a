//! Decoding of one cell of a selected column into a finite `f64` of bounded magnitude.

use super::error::{truncate_cell, IngestErrorKind};

/// Largest magnitude a cell may hold. The indicators raise deviations to the eighth power
/// (M8A, eq 13) and sum them over the record: with |x| ≤ 1e30 the sum of 10⁹ eighth powers
/// is below 1e250, so every moment, spectrum and indicator stays finite in double
/// precision. No physical measurement comes near it in any unit (10¹³ for 1000 g in nm/s²);
/// a larger value is an overflow marker or a corrupted cell, and is refused with its place.
pub const MAX_ABS_VALUE: f64 = 1e30;

/// Whether `b` is blank inside a cell (space or tab).
#[inline]
pub(crate) fn is_blank_byte(b: u8) -> bool {
    b == b' ' || b == b'\t'
}

/// Whether a line (without its `\n`) holds only spaces, tabs and `\r`.
pub(crate) fn is_blank_line(line: &[u8]) -> bool {
    line.iter().all(|&b| is_blank_byte(b) || b == b'\r')
}

/// `s` without leading and trailing spaces and tabs.
#[inline]
pub(crate) fn trim_blanks(s: &str) -> &str {
    let bytes = s.as_bytes();
    let mut start = 0;
    let mut end = bytes.len();
    while start < end && bytes.get(start).is_some_and(|&b| is_blank_byte(b)) {
        start += 1;
    }
    while end > start && bytes.get(end - 1).is_some_and(|&b| is_blank_byte(b)) {
        end -= 1;
    }
    // Spaces and tabs are ASCII, so both ends are character boundaries.
    s.get(start..end).unwrap_or(s)
}

/// Parses a cell (already trimmed, quotes removed) as a finite number of magnitude at most
/// [`MAX_ABS_VALUE`]: the hot path, with no error value to build. Plain decimals of up to 19
/// digits take [`short_decimal`]'s exact fast path; anything else `str::parse::<f64>`, which
/// gives the same value for those (both are correctly rounded).
#[inline]
pub(crate) fn parse_finite(cell: &str) -> Option<f64> {
    let value = match short_decimal(cell.as_bytes()) {
        Some(v) => v,
        None => cell.parse::<f64>().ok()?,
    };
    // NaN fails the comparison too.
    (value.abs() <= MAX_ABS_VALUE).then_some(value)
}

/// Reads the decimal digits of `s` from `i` into `mantissa` (wrapping past 19 digits, which
/// the caller refuses) and returns the index after them. Eight digits at a time when eight
/// bytes are left (the SWAR test and conversion of Lemire's fast_float), then one by one.
#[inline]
fn digit_run(s: &[u8], mut i: usize, mantissa: &mut u64) -> usize {
    while let Some(chunk) = s.get(i..i + 8) {
        let mut bytes = [0u8; 8];
        bytes.copy_from_slice(chunk);
        let v = u64::from_le_bytes(bytes);
        // Every byte is in b'0'..=b'9' exactly when neither v + 0x46.. nor v − 0x30.. sets a
        // byte's high bit.
        let all_digits = (v.wrapping_add(0x4646_4646_4646_4646)
            | v.wrapping_sub(0x3030_3030_3030_3030))
            & 0x8080_8080_8080_8080
            == 0;
        if !all_digits {
            break;
        }
        *mantissa = mantissa
            .wrapping_mul(100_000_000)
            .wrapping_add(eight_digits(v));
        i += 8;
    }
    while let Some(d) = s.get(i).map(|b| b.wrapping_sub(b'0')).filter(|d| *d < 10) {
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    i
}

/// The value of eight ASCII digits packed little-endian in `v` (first digit in the low byte):
/// pairs, then quadruples, then the whole, by multiply-and-shift.
#[inline]
fn eight_digits(v: u64) -> u64 {
    const MASK: u64 = 0x0000_00FF_0000_00FF;
    const MUL1: u64 = 0x000F_4240_0000_0064; // 100 + (1_000_000 << 32)
    const MUL2: u64 = 0x0000_2710_0000_0001; // 1 + (10_000 << 32)
    let v = v.wrapping_sub(0x3030_3030_3030_3030);
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    let v1 = (v & MASK).wrapping_mul(MUL1);
    let v2 = ((v >> 16) & MASK).wrapping_mul(MUL2);
    u64::from(v1.wrapping_add(v2).wrapping_shr(32) as u32)
}

/// Powers of ten that are exact in double precision.
const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A decimal `[+-]digits[.digits][(e|E)[+-]digits]` whose digits (at most 19, read as an
/// integer w) are at most 2⁵³ and whose decimal exponent q is within ±22, as w·10^q or
/// w/10^−q: w and 10^|q| are exact doubles, so one correctly rounded operation gives the
/// correctly rounded value (Clinger 1990, "How to read floating point numbers accurately",
/// the fast path). `None` for anything else, which the full parser then reads.
#[inline]
fn short_decimal(s: &[u8]) -> Option<f64> {
    let (negative, mut i) = match s.first() {
        Some(b'-') => (true, 1),
        Some(b'+') => (false, 1),
        _ => (false, 0),
    };
    let mut mantissa: u64 = 0;
    let mut digits = 0usize;
    let before = i;
    i = digit_run(s, i, &mut mantissa);
    digits += i - before;
    let mut exponent: i64 = 0;
    if s.get(i) == Some(&b'.') {
        i += 1;
        let start = i;
        i = digit_run(s, i, &mut mantissa);
        digits += i - start;
        exponent -= (i - start) as i64;
    }
    if digits == 0 || digits > 19 {
        return None;
    }
    if let Some(b'e' | b'E') = s.get(i) {
        i += 1;
        let negative_exponent = match s.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let (mut e, start) = (0i64, i);
        while let Some(d) = s.get(i).map(|b| b.wrapping_sub(b'0')).filter(|d| *d < 10) {
            e = e * 10 + i64::from(d);
            i += 1;
            if i - start > 4 {
                return None;
            }
        }
        if i == start {
            return None;
        }
        exponent += if negative_exponent { -e } else { e };
    }
    if i != s.len() || mantissa > 1 << 53 {
        return None;
    }
    let w = mantissa as f64;
    let power = *EXACT_POWERS_OF_TEN.get(exponent.unsigned_abs() as usize)?;
    let value = if exponent < 0 { w / power } else { w * power };
    Some(if negative { -value } else { value })
}

/// Why `cell` (already trimmed, quotes removed) is refused by [`parse_finite`].
#[cold]
#[inline(never)]
pub(crate) fn cell_error(cell: &str) -> IngestErrorKind {
    let text = truncate_cell(cell);
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => IngestErrorKind::OutOfRange { cell: text },
        Ok(_) => IngestErrorKind::NonFinite { cell: text },
        Err(_) => IngestErrorKind::NonNumeric { cell: text },
    }
}

/// Parses a cell (already trimmed, quotes removed) as a finite number.
#[inline]
pub(crate) fn parse_number(cell: &str) -> Result<f64, IngestErrorKind> {
    parse_finite(cell).ok_or_else(|| cell_error(cell))
}

/// Parses an unquoted cell: trims it, removes enclosing double quotes if any,
/// and parses it as a finite number.
#[inline]
pub(crate) fn decode_cell(raw: &str) -> Result<f64, IngestErrorKind> {
    let cell = trim_blanks(raw);
    let inner = cell
        .strip_prefix('"')
        .and_then(|c| c.strip_suffix('"'))
        .map(trim_blanks);
    parse_number(inner.unwrap_or(cell))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_parse() {
        assert_eq!(decode_cell("1.5"), Ok(1.5));
        assert_eq!(decode_cell("  -2e-3\t"), Ok(-2e-3));
        assert_eq!(decode_cell("\"0.25\""), Ok(0.25));
        assert_eq!(decode_cell(" \" 7 \" "), Ok(7.0));
        assert_eq!(decode_cell("+3"), Ok(3.0));
        assert_eq!(decode_cell(".5"), Ok(0.5));
    }

    #[test]
    fn the_fast_path_matches_the_full_parser() {
        let cells = [
            "0",
            "-0",
            "+0",
            "1",
            "-1",
            "0.1",
            "0.30000000000000004",
            "123.45678900",
            "-0.123456789",
            "9007199254740992",
            "9007199254740993",
            "1e22",
            "1e23",
            "1.5e-7",
            "2.5E+3",
            "-7.25e-22",
            "1234567890123456789",
            "12345678901234567890",
            "1.",
            ".5",
            "000.000",
            "4.9e-324",
            "1e-400",
            "3.14159265358979323846",
            "99999.99999e10",
        ];
        for cell in cells {
            let full = cell.parse::<f64>().unwrap();
            if let Some(fast) = short_decimal(cell.as_bytes()) {
                assert_eq!(fast.to_bits(), full.to_bits(), "{cell}");
            }
            let parsed = parse_finite(cell).unwrap();
            assert_eq!(parsed.to_bits(), full.to_bits(), "{cell}");
        }
        assert_eq!(eight_digits(u64::from_le_bytes(*b"12345678")), 12_345_678);
        assert_eq!(eight_digits(u64::from_le_bytes(*b"00000009")), 9);
        assert_eq!(eight_digits(u64::from_le_bytes(*b"99999999")), 99_999_999);
        // Exactly representable cases do take the fast path.
        assert_eq!(short_decimal(b"-0.123456789"), Some(-0.123456789));
        assert_eq!(short_decimal(b"1e5"), Some(1e5));
        for bad in [
            "", ".", "-", "1e", "1e+", "e5", "1.2.3", "1,5", "0x10", "1e99999", "inf",
        ] {
            assert_eq!(short_decimal(bad.as_bytes()), None, "{bad}");
        }
        // Pseudo-random decimals as the rig's loggers print them.
        let mut state: u64 = 7;
        for _ in 0..20_000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let v = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e3;
            for cell in [format!("{v:.9}"), format!("{v:.3}"), format!("{v:e}")] {
                let full = cell.parse::<f64>().unwrap();
                assert_eq!(
                    parse_finite(&cell).map(f64::to_bits),
                    Some(full.to_bits()),
                    "{cell}"
                );
            }
        }
    }

    #[test]
    fn bad_cells() {
        assert_eq!(
            decode_cell("abc"),
            Err(IngestErrorKind::NonNumeric { cell: "abc".into() })
        );
        assert_eq!(
            decode_cell("  "),
            Err(IngestErrorKind::NonNumeric { cell: "".into() })
        );
        assert_eq!(
            decode_cell("\"\""),
            Err(IngestErrorKind::NonNumeric { cell: "".into() })
        );
        for s in ["NaN", "inf", "-infinity", "1e999"] {
            assert_eq!(
                decode_cell(s),
                Err(IngestErrorKind::NonFinite { cell: s.into() }),
                "{s}"
            );
        }
    }

    #[test]
    fn magnitudes_beyond_the_bound_are_refused() {
        assert_eq!(decode_cell("1e30"), Ok(1e30));
        assert_eq!(decode_cell("-1e30"), Ok(-1e30));
        assert_eq!(decode_cell("1e-300"), Ok(1e-300));
        for s in ["1e308", "-1e308", "1.0000001e30", "1.7976931348623157e308"] {
            assert_eq!(
                decode_cell(s),
                Err(IngestErrorKind::OutOfRange { cell: s.into() }),
                "{s}"
            );
        }
    }

    #[test]
    fn blank_lines() {
        assert!(is_blank_line(b""));
        assert!(is_blank_line(b" \t\r"));
        assert!(!is_blank_line(b" ,"));
        assert_eq!(trim_blanks(" \t a b \t"), "a b");
        assert_eq!(trim_blanks("   "), "");
    }
}
