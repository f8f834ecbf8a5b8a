//! The header line: reading it, parsing it as CSV and finding the selected columns.

use std::fs::File;
use std::io::{ErrorKind, Read};
use std::path::Path;

use super::error::{ColumnRef, IngestError, IngestErrorKind};
use super::options::{ReadOptions, MAX_LINE_BYTES};

/// Size of the reads of [`read_header_from`].
const HEADER_CHUNK: usize = 64 << 10;

/// The UTF-8 byte order mark.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// The header line of a file and the bytes read after it.
#[derive(Debug)]
pub(crate) struct FirstLine {
    /// The header line, without its line end.
    pub line: Vec<u8>,
    /// The bytes read past the header line (the start of the data).
    pub rest: Vec<u8>,
    /// Whether the whole input has been read.
    pub eof: bool,
}

/// The selected columns, resolved against the header.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Selection {
    /// All header names, in file order.
    pub header: Vec<String>,
    /// The selected names, in the order requested, without repeats.
    pub names: Vec<String>,
    /// 0-based field index of each selected name.
    pub fields: Vec<usize>,
    /// For each header field, the index in `names` if it is selected.
    pub slots: Vec<Option<usize>>,
}

/// Reads from `reader` up to and including the first `\n`, in reads of `chunk`
/// bytes. The header may end the input without a line end.
pub(crate) fn read_first_line<R: Read>(
    reader: &mut R,
    chunk: usize,
    max_line: usize,
) -> Result<FirstLine, IngestErrorKind> {
    let chunk = chunk.max(1);
    let mut buf: Vec<u8> = Vec::new();
    loop {
        let old = buf.len();
        buf.resize(old + chunk, 0);
        let n = loop {
            let target = buf.get_mut(old..).unwrap_or_default();
            match reader.read(target) {
                Ok(n) => break n,
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                Err(e) => return Err(IngestErrorKind::Io(e.to_string())),
            }
        };
        buf.truncate(old + n);
        let fresh = buf.get(old..).unwrap_or_default();
        if let Some(i) = memchr::memchr(b'\n', fresh) {
            let nl = old + i;
            let rest = buf.get(nl + 1..).unwrap_or_default().to_vec();
            buf.truncate(nl);
            if buf.len() > max_line {
                return Err(IngestErrorKind::LineTooLong {
                    limit_bytes: max_line,
                });
            }
            return Ok(FirstLine {
                line: buf,
                rest,
                eof: false,
            });
        }
        if n == 0 {
            return Ok(FirstLine {
                line: buf,
                rest: Vec::new(),
                eof: true,
            });
        }
        if buf.len() > max_line {
            return Err(IngestErrorKind::LineTooLong {
                limit_bytes: max_line,
            });
        }
    }
}

/// Parses the header line (without its `\n`) into trimmed names.
pub(crate) fn parse_header(line: &[u8], delimiter: u8) -> Result<Vec<String>, IngestErrorKind> {
    let line = line.strip_prefix(BOM).unwrap_or(line);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    let text = std::str::from_utf8(line).map_err(|_| IngestErrorKind::NotUtf8)?;
    if text.trim().is_empty() {
        return Err(IngestErrorKind::NoHeader);
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .from_reader(text.as_bytes());
    let mut record = csv::StringRecord::new();
    match reader.read_record(&mut record) {
        Ok(true) => Ok(record.iter().map(|n| n.trim().to_string()).collect()),
        Ok(false) => Err(IngestErrorKind::NoHeader),
        Err(e) => Err(IngestErrorKind::Io(format!("cannot parse the header: {e}"))),
    }
}

/// Finds each name of `select` in `header`: it must be there exactly once.
pub(crate) fn resolve(
    file: &str,
    header: Vec<String>,
    select: &[&str],
) -> Result<Selection, IngestError> {
    let mut names: Vec<String> = Vec::with_capacity(select.len());
    let mut fields = Vec::with_capacity(select.len());
    let mut slots = vec![None; header.len()];
    for &name in select {
        if names.iter().any(|n| n == name) {
            continue;
        }
        let mut positions = header
            .iter()
            .enumerate()
            .filter(|(_, h)| h.as_str() == name)
            .map(|(i, _)| i);
        let Some(first) = positions.next() else {
            return Err(IngestError::new(
                file,
                IngestErrorKind::MissingColumn {
                    name: name.to_string(),
                    available: header,
                },
            )
            .at_line(1));
        };
        if let Some(second) = positions.next() {
            return Err(IngestError::new(
                file,
                IngestErrorKind::DuplicateColumn {
                    name: name.to_string(),
                    first: first + 1,
                    second: second + 1,
                },
            )
            .at_line(1)
            .in_column(ColumnRef {
                index: second + 1,
                name: name.to_string(),
            }));
        }
        if let Some(slot) = slots.get_mut(first) {
            *slot = Some(names.len());
        }
        names.push(name.to_string());
        fields.push(first);
    }
    Ok(Selection {
        header,
        names,
        fields,
        slots,
    })
}

/// Reads and resolves the header of `reader`; returns it with the first line read.
pub(crate) fn read_selection<R: Read>(
    reader: &mut R,
    file: &str,
    select: &[&str],
    delimiter: u8,
    chunk: usize,
    max_line: usize,
) -> Result<(Selection, FirstLine), IngestError> {
    let at_header = |kind| IngestError::new(file, kind).at_line(1);
    let first = read_first_line(reader, chunk, max_line).map_err(|kind| match kind {
        IngestErrorKind::Io(_) => IngestError::new(file, kind),
        other => at_header(other),
    })?;
    if first.eof
        && first
            .line
            .strip_prefix(BOM)
            .unwrap_or(&first.line)
            .is_empty()
    {
        return Err(IngestError::new(file, IngestErrorKind::NoHeader));
    }
    let header = parse_header(&first.line, delimiter).map_err(at_header)?;
    let selection = resolve(file, header, select)?;
    Ok((selection, first))
}

/// Reads only the header line of `reader` and checks that every name in `select`
/// exists exactly once; returns all header names in file order. `file_label`
/// names the file in errors. Used to validate an upload before accepting it.
pub fn read_header_from<R: Read>(
    mut reader: R,
    file_label: &str,
    select: &[&str],
    options: &ReadOptions,
) -> Result<Vec<String>, IngestError> {
    options
        .validate()
        .map_err(|kind| IngestError::new(file_label, kind))?;
    let (selection, _) = read_selection(
        &mut reader,
        file_label,
        select,
        options.delimiter,
        HEADER_CHUNK,
        MAX_LINE_BYTES,
    )?;
    Ok(selection.header)
}

/// Reads only the header line of the file at `path`, like [`read_header_from`].
pub fn read_header(
    path: &Path,
    file_label: &str,
    select: &[&str],
    options: &ReadOptions,
) -> Result<Vec<String>, IngestError> {
    let file = File::open(path)
        .map_err(|e| IngestError::new(file_label, IngestErrorKind::Io(e.to_string())))?;
    read_header_from(file, file_label, select, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header_of(text: &[u8], select: &[&str]) -> Result<Vec<String>, IngestError> {
        read_header_from(text, "h.csv", select, &ReadOptions::default())
    }

    #[test]
    fn plain_header() {
        let h = header_of(b"time, vib ,enc\n1,2,3\n", &["vib"]).unwrap();
        assert_eq!(h, ["time", "vib", "enc"]);
    }

    #[test]
    fn header_without_line_end_bom_and_crlf() {
        assert_eq!(header_of(b"a,b", &["b"]).unwrap(), ["a", "b"]);
        assert_eq!(
            header_of(b"\xEF\xBB\xBFa,b\r\n1,2\r\n", &["a"]).unwrap(),
            ["a", "b"]
        );
    }

    #[test]
    fn quoted_names() {
        let h = header_of(b"\"t, s\",\"say \"\"hi\"\"\",x\n", &["t, s", "x"]).unwrap();
        assert_eq!(h, ["t, s", "say \"hi\"", "x"]);
    }

    #[test]
    fn other_delimiter() {
        let o = ReadOptions {
            delimiter: b';',
            ..ReadOptions::default()
        };
        let h = read_header_from(&b"a;b,c\n"[..], "h.csv", &["b,c"], &o).unwrap();
        assert_eq!(h, ["a", "b,c"]);
    }

    #[test]
    fn empty_and_blank_headers() {
        for text in [&b""[..], b"\xEF\xBB\xBF"] {
            let e = header_of(text, &[]).unwrap_err();
            assert_eq!(e.kind, IngestErrorKind::NoHeader);
            assert_eq!(e.line, None);
        }
        let e = header_of(b" \r\n1,2\n", &[]).unwrap_err();
        assert_eq!(e.kind, IngestErrorKind::NoHeader);
        assert_eq!(e.line, Some(1));
    }

    #[test]
    fn missing_column() {
        let e = header_of(b"time,vib\n", &["time", "enc"]).unwrap_err();
        assert_eq!(
            e.kind,
            IngestErrorKind::MissingColumn {
                name: "enc".into(),
                available: vec!["time".into(), "vib".into()],
            }
        );
        assert_eq!(e.line, Some(1));
        assert_eq!(
            e.to_string(),
            r#"h.csv, line 1: column "enc" not found; the header has: "time", "vib""#
        );
    }

    #[test]
    fn duplicate_columns() {
        let e = header_of(b"a,b,c,b\n", &["a", "b"]).unwrap_err();
        assert_eq!(
            e.kind,
            IngestErrorKind::DuplicateColumn {
                name: "b".into(),
                first: 2,
                second: 4,
            }
        );
        assert_eq!(e.column.map(|c| c.index), Some(4));
        // Unselected duplicates are fine.
        assert!(header_of(b"a,b,c,b\n", &["a", "c"]).is_ok());
    }

    #[test]
    fn not_utf8_header() {
        let e = header_of(b"a,\xFF\n", &[]).unwrap_err();
        assert_eq!(e.kind, IngestErrorKind::NotUtf8);
        assert_eq!(e.line, Some(1));
    }

    #[test]
    fn resolve_dedups_and_orders() {
        let s = resolve(
            "f",
            vec!["a".into(), "b".into(), "c".into()],
            &["c", "a", "c"],
        )
        .unwrap();
        assert_eq!(s.names, ["c", "a"]);
        assert_eq!(s.fields, [2, 0]);
        assert_eq!(s.slots, [Some(1), None, Some(0)]);
    }

    #[test]
    fn long_header_is_refused() {
        let mut r: &[u8] = b"abcdefghij\n";
        assert_eq!(
            read_first_line(&mut r, 3, 5).unwrap_err(),
            IngestErrorKind::LineTooLong { limit_bytes: 5 }
        );
        let mut r: &[u8] = b"abc\ndef";
        let f = read_first_line(&mut r, 3, 5).unwrap();
        assert_eq!(f.line, b"abc");
        assert!(!f.eof);
        assert_eq!(f.rest, b"de");
    }

    #[test]
    fn header_from_file() {
        use std::io::Write;
        let mut file = tempfile::NamedTempFile::new().unwrap();
        file.write_all(b"time,vib\n0,1\n").unwrap();
        let o = ReadOptions::default();
        assert_eq!(
            read_header(file.path(), "u.csv", &["vib"], &o).unwrap(),
            ["time", "vib"]
        );
        let e = read_header(file.path(), "u.csv", &["enc"], &o).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("u.csv, line 1: column \"enc\" not found"));
    }

    #[test]
    fn header_from_missing_file() {
        let e = read_header(
            Path::new("/nonexistent/x.csv"),
            "x.csv",
            &[],
            &ReadOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e.kind, IngestErrorKind::Io(_)));
    }
}
