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
/// [`MAX_ABS_VALUE`]: the hot path, with no error value to build.
#[inline]
pub(crate) fn parse_finite(cell: &str) -> Option<f64> {
    match cell.parse::<f64>() {
        // NaN fails the comparison too.
        Ok(v) if v.abs() <= MAX_ABS_VALUE => Some(v),
        _ => None,
    }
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
