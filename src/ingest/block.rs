//! Parsing of one block of whole data lines into the selected columns.
//!
//! A block is a run of complete lines (the last one may lack its `\n` at the end of
//! the file). Errors are located with block-local 0-based line indices; the merger
//! turns them into file line numbers.

use memchr::{memchr, memchr_iter, memrchr};

use super::cell::{
    cell_error, decode_cell, is_blank_byte, is_blank_line, parse_finite, parse_number, trim_blanks,
};
use super::error::IngestErrorKind;

/// How the fields of a line map to the selected columns.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BlockLayout<'a> {
    /// For each header field, the index of its selected column, if selected.
    pub slots: &'a [Option<usize>],
    /// Number of fields of the header.
    pub field_count: usize,
    /// The field delimiter (ASCII, not `"`, `\r`, `\n`).
    pub delimiter: u8,
}

/// An error found in a block.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LocalError {
    /// 0-based index of the line in the block.
    pub line: u64,
    /// 0-based field index, when the error concerns one cell.
    pub field: Option<usize>,
    /// What went wrong.
    pub kind: IngestErrorKind,
}

/// What parsing a block found, besides the values pushed to the columns.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct BlockSummary {
    /// Number of lines parsed (all the lines of the block when there is no error).
    pub lines: u64,
    /// Number of data rows.
    pub rows: usize,
    /// Whether the block has a non-blank line.
    pub has_data: bool,
    /// Block-local index of the first line of the blank lines ending the block.
    pub trailing_blank: Option<u64>,
    /// The first error of the block, if any; parsing stops there.
    pub error: Option<LocalError>,
}

/// Parses the lines of `bytes`, appending the selected values to `columns`
/// (one vector per selected column, in selection order).
pub(crate) fn parse_block(
    layout: &BlockLayout<'_>,
    bytes: &[u8],
    columns: &mut [Vec<f64>],
) -> BlockSummary {
    let mut parser = Parser {
        layout: *layout,
        columns,
        lines: 0,
        rows: 0,
        blank_run: None,
        cell_error: None,
    };
    let result = match std::str::from_utf8(bytes) {
        Ok(text) => parser.run(text),
        Err(e) => {
            // Parse the whole lines before the invalid byte, then report it: an
            // earlier error in the block comes first.
            let bad = e.valid_up_to();
            let line_start =
                memrchr(b'\n', bytes.get(..bad).unwrap_or_default()).map_or(0, |i| i + 1);
            match std::str::from_utf8(bytes.get(..line_start).unwrap_or_default()) {
                Ok(prefix) => match parser.run(prefix) {
                    Ok(()) => Err(parser.fail(None, IngestErrorKind::NotUtf8)),
                    Err(e) => Err(e),
                },
                Err(_) => Err(parser.fail(None, IngestErrorKind::NotUtf8)),
            }
        }
    };
    BlockSummary {
        lines: parser.lines,
        rows: parser.rows,
        has_data: parser.rows > 0 || result.is_err(),
        trailing_blank: parser.blank_run,
        error: result.err(),
    }
}

/// State of the parse of one block.
struct Parser<'a, 'c> {
    layout: BlockLayout<'a>,
    columns: &'c mut [Vec<f64>],
    /// Lines done so far: the block-local index of the current line.
    lines: u64,
    rows: usize,
    /// First line of the current run of blank lines.
    blank_run: Option<u64>,
    /// First bad selected cell of the current line (reported once the field
    /// count of the line is known to be right).
    cell_error: Option<(usize, IngestErrorKind)>,
}

impl Parser<'_, '_> {
    /// Parses every line of `text`.
    fn run(&mut self, text: &str) -> Result<(), LocalError> {
        let bytes = text.as_bytes();
        let has_quotes = memchr(b'"', bytes).is_some();
        let mut start = 0;
        for nl in memchr_iter(b'\n', bytes) {
            self.line(text, start, nl, has_quotes)?;
            start = nl + 1;
        }
        if start < bytes.len() {
            self.line(text, start, bytes.len(), has_quotes)?;
        }
        Ok(())
    }

    /// The error to report for the current line: a pending blank line comes first.
    fn fail(&self, field: Option<usize>, kind: IngestErrorKind) -> LocalError {
        match self.blank_run {
            Some(line) => LocalError {
                line,
                field: None,
                kind: IngestErrorKind::BlankLine,
            },
            None => LocalError {
                line: self.lines,
                field,
                kind,
            },
        }
    }

    /// Parses the line `text[start..end]` (without its `\n`).
    #[inline]
    fn line(
        &mut self,
        text: &str,
        start: usize,
        mut end: usize,
        has_quotes: bool,
    ) -> Result<(), LocalError> {
        let bytes = text.as_bytes();
        if end > start && bytes.get(end - 1) == Some(&b'\r') {
            end -= 1;
        }
        let line = bytes.get(start..end).unwrap_or_default();
        if has_quotes && memchr(b'"', line).is_some() {
            self.quoted_line(text, start, end)
        } else {
            self.plain_line(text, start, end, line)
        }
    }

    /// A line without double quotes: fields are split at every delimiter.
    #[inline]
    fn plain_line(
        &mut self,
        text: &str,
        start: usize,
        end: usize,
        line: &[u8],
    ) -> Result<(), LocalError> {
        let delimiter = self.layout.delimiter;
        let mut field = 0;
        let mut cell_start = start;
        // Lines are short: a plain loop is as fast as a vectorised search here.
        for (d, _) in line.iter().enumerate().filter(|&(_, &b)| b == delimiter) {
            let cell_end = start + d;
            self.plain_cell(text, field, cell_start, cell_end);
            field += 1;
            cell_start = cell_end + 1;
        }
        if field == 0 && is_blank_line(line) {
            if self.blank_run.is_none() {
                self.blank_run = Some(self.lines);
            }
            self.lines += 1;
            return Ok(());
        }
        self.plain_cell(text, field, cell_start, end);
        self.end_line(field + 1)
    }

    /// Parses the cell `text[start..end]` of `field` if the field is selected.
    #[inline]
    fn plain_cell(&mut self, text: &str, field: usize, start: usize, end: usize) {
        let Some(&Some(slot)) = self.layout.slots.get(field) else {
            return;
        };
        // The delimiter is ASCII, so cell bounds are character boundaries.
        let raw = text.get(start..end).unwrap_or_default();
        let cell = trim_blanks(raw);
        match parse_finite(cell) {
            Some(v) => {
                if let Some(column) = self.columns.get_mut(slot) {
                    column.push(v);
                }
            }
            None => self.bad_cell(field, cell_error(cell)),
        }
    }

    /// Remembers the first bad cell of the line.
    #[cold]
    fn bad_cell(&mut self, field: usize, kind: IngestErrorKind) {
        if self.cell_error.is_none() {
            self.cell_error = Some((field, kind));
        }
    }

    /// Stores a decoded value, or remembers the first bad cell of the line.
    #[inline]
    fn push(&mut self, field: usize, slot: usize, value: Result<f64, IngestErrorKind>) {
        match value {
            Ok(v) => {
                if let Some(column) = self.columns.get_mut(slot) {
                    column.push(v);
                }
            }
            Err(kind) => self.bad_cell(field, kind),
        }
    }

    /// A line with double quotes: a field may be `"..."` (with `""` for a quote
    /// inside), and delimiters inside quotes do not split fields.
    fn quoted_line(&mut self, text: &str, start: usize, end: usize) -> Result<(), LocalError> {
        let bytes = text.as_bytes();
        let delimiter = self.layout.delimiter;
        let in_line = |from: usize| bytes.get(from..end).unwrap_or_default();
        let mut field = 0;
        let mut pos = start;
        loop {
            let mut p = pos;
            while p < end
                && bytes
                    .get(p)
                    .is_some_and(|&b| is_blank_byte(b) && b != delimiter)
            {
                p += 1;
            }
            let next_delimiter = if p < end && bytes.get(p) == Some(&b'"') {
                // Find the closing quote, skipping doubled quotes.
                let mut q = p + 1;
                let close = loop {
                    match memchr(b'"', in_line(q)) {
                        None => {
                            return Err(self.fail(Some(field), IngestErrorKind::UnterminatedQuote))
                        }
                        Some(i) if q + i + 1 < end && bytes.get(q + i + 1) == Some(&b'"') => {
                            q += i + 2;
                        }
                        Some(i) => break q + i,
                    }
                };
                let after = close + 1;
                let next = memchr(delimiter, in_line(after)).map(|i| after + i);
                let field_end = next.unwrap_or(end);
                if let Some(&Some(slot)) = self.layout.slots.get(field) {
                    let tail = bytes.get(after..field_end).unwrap_or_default();
                    let value = if tail.iter().all(|&b| is_blank_byte(b)) {
                        parse_number(trim_blanks(text.get(p + 1..close).unwrap_or_default()))
                    } else {
                        decode_cell(text.get(pos..field_end).unwrap_or_default())
                    };
                    self.push(field, slot, value);
                }
                next
            } else {
                let next = memchr(delimiter, in_line(pos)).map(|i| pos + i);
                self.plain_cell(text, field, pos, next.unwrap_or(end));
                next
            };
            field += 1;
            match next_delimiter {
                Some(d) => pos = d + 1,
                None => break,
            }
        }
        self.end_line(field)
    }

    /// Ends a non-blank line of `found` fields.
    #[inline]
    fn end_line(&mut self, found: usize) -> Result<(), LocalError> {
        if self.blank_run.is_some() {
            return Err(self.fail(None, IngestErrorKind::BlankLine));
        }
        if found != self.layout.field_count {
            return Err(self.fail(
                None,
                IngestErrorKind::FieldCount {
                    expected: self.layout.field_count,
                    found,
                },
            ));
        }
        if let Some((field, kind)) = self.cell_error.take() {
            return Err(self.fail(Some(field), kind));
        }
        self.rows += 1;
        self.lines += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parses `text` with a header of `fields` fields, selecting `selected` (0-based).
    fn parse(text: &[u8], fields: usize, selected: &[usize]) -> (BlockSummary, Vec<Vec<f64>>) {
        let mut slots = vec![None; fields];
        for (k, &f) in selected.iter().enumerate() {
            slots[f] = Some(k);
        }
        let layout = BlockLayout {
            slots: &slots,
            field_count: fields,
            delimiter: b',',
        };
        let mut columns = vec![Vec::new(); selected.len()];
        let summary = parse_block(&layout, text, &mut columns);
        (summary, columns)
    }

    fn error_of(text: &[u8], fields: usize, selected: &[usize]) -> LocalError {
        parse(text, fields, selected)
            .0
            .error
            .expect("an error was expected")
    }

    #[test]
    fn plain_lines() {
        let (s, c) = parse(b"1,2,3\n4, 5 ,6\r\n7,8,9", 3, &[2, 0]);
        assert_eq!(s.error, None);
        assert_eq!((s.lines, s.rows), (3, 3));
        assert!(s.has_data);
        assert_eq!(s.trailing_blank, None);
        assert_eq!(c, vec![vec![3.0, 6.0, 9.0], vec![1.0, 4.0, 7.0]]);
    }

    #[test]
    fn quoted_lines() {
        let (s, c) = parse(
            b"\"1\",\" 2 \",\"a,b\"\n 4 ,\"5\"  ,\"x\"\"y\"\n",
            3,
            &[0, 1],
        );
        assert_eq!(s.error, None);
        assert_eq!(c, vec![vec![1.0, 4.0], vec![2.0, 5.0]]);
    }

    #[test]
    fn quoted_cell_with_trailing_junk() {
        let e = error_of(b"1,\"2\"x,3\n", 3, &[1]);
        assert_eq!(e.line, 0);
        assert_eq!(e.field, Some(1));
        assert_eq!(
            e.kind,
            IngestErrorKind::NonNumeric {
                cell: "\"2\"x".into()
            }
        );
    }

    #[test]
    fn unterminated_quote() {
        let e = error_of(b"1,2\n3,\"4\n5,6\n", 2, &[]);
        assert_eq!((e.line, e.field), (1, Some(1)));
        assert_eq!(e.kind, IngestErrorKind::UnterminatedQuote);
        let e = error_of(b"\"1\"\"\n", 1, &[]);
        assert_eq!(e.kind, IngestErrorKind::UnterminatedQuote);
    }

    #[test]
    fn blank_lines_at_end_are_counted() {
        let (s, c) = parse(b"1\n2\n\n \r\n\t", 1, &[0]);
        assert_eq!(s.error, None);
        assert_eq!((s.lines, s.rows), (5, 2));
        assert_eq!(s.trailing_blank, Some(2));
        assert_eq!(c, vec![vec![1.0, 2.0]]);
        let (s, _) = parse(b"\n\n", 1, &[0]);
        assert_eq!((s.lines, s.rows, s.has_data), (2, 0, false));
        assert_eq!(s.trailing_blank, Some(0));
    }

    #[test]
    fn blank_line_before_data() {
        let e = error_of(b"1,2\n\n\n3,x\n", 2, &[1]);
        assert_eq!((e.line, e.field), (1, None));
        assert_eq!(e.kind, IngestErrorKind::BlankLine);
        let e = error_of(b"1,2\n \n\"3\n", 2, &[1]);
        assert_eq!(e.kind, IngestErrorKind::BlankLine);
        assert_eq!(e.line, 1);
    }

    #[test]
    fn field_count_comes_before_bad_cells() {
        let e = error_of(b"1,2,3\nx,2\n", 3, &[0]);
        assert_eq!(e.line, 1);
        assert_eq!(
            e.kind,
            IngestErrorKind::FieldCount {
                expected: 3,
                found: 2
            }
        );
        let e = error_of(b"1,2,3\n1,2,3,4\n", 3, &[0]);
        assert_eq!(
            e.kind,
            IngestErrorKind::FieldCount {
                expected: 3,
                found: 4
            }
        );
    }

    #[test]
    fn bad_cells() {
        let e = error_of(b"1,2\n3,abc\n", 2, &[0, 1]);
        assert_eq!((e.line, e.field), (1, Some(1)));
        assert_eq!(e.kind, IngestErrorKind::NonNumeric { cell: "abc".into() });
        let e = error_of(b"1,2\n3, \n", 2, &[1]);
        assert_eq!(e.kind, IngestErrorKind::NonNumeric { cell: "".into() });
        let e = error_of(b"1,NaN\n", 2, &[1]);
        assert_eq!(e.kind, IngestErrorKind::NonFinite { cell: "NaN".into() });
        // Unselected cells are not looked at.
        let (s, _) = parse(b"1,abc\n2,\n", 2, &[0]);
        assert_eq!(s.error, None);
    }

    #[test]
    fn invalid_utf8_line() {
        let e = error_of(b"1,2\n3,4\n5,\xE9\n7,8\n", 2, &[]);
        assert_eq!((e.line, e.kind), (2, IngestErrorKind::NotUtf8));
        // An earlier error in the block is reported first.
        let e = error_of(b"1,2\nx,4\n5,\xE9\n", 2, &[0]);
        assert_eq!(e.line, 1);
        assert_eq!(e.kind, IngestErrorKind::NonNumeric { cell: "x".into() });
        let e = error_of(b"\xFF", 2, &[]);
        assert_eq!((e.line, e.kind), (0, IngestErrorKind::NotUtf8));
    }

    #[test]
    fn tab_delimiter_with_quotes() {
        let slots = [Some(0), Some(1)];
        let layout = BlockLayout {
            slots: &slots,
            field_count: 2,
            delimiter: b'\t',
        };
        let mut columns = vec![Vec::new(), Vec::new()];
        let s = parse_block(&layout, b"1\t\"2\"\n\t\"3\"\n", &mut columns);
        let e = s.error.expect("empty first cell");
        assert_eq!((e.line, e.field), (1, Some(0)));
        assert_eq!(columns[1], vec![2.0, 3.0]);
    }
}
