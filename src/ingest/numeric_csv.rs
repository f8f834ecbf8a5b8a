//! Reading the selected columns of a numeric CSV file into a [`ColumnTable`].

use std::fs::File;
use std::io::Read;
use std::path::Path;

use super::error::{IngestError, IngestErrorKind};
use super::header::read_selection;
use super::options::{ReadOptions, MAX_LINE_BYTES};
use super::pipeline::{self, PipelineConfig};

/// One selected column of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The column name, as in the header.
    pub name: String,
    /// 1-based position of the column in the header.
    pub index: usize,
    /// The values, one per data row.
    pub values: Vec<f64>,
}

/// The selected columns of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnTable {
    /// The name used in error messages (as given by the caller).
    pub file: String,
    /// All header names, in file order.
    pub header: Vec<String>,
    /// The selected columns, in the order requested (a name requested twice
    /// appears once).
    pub columns: Vec<Column>,
    /// Number of data rows.
    pub rows: usize,
}

impl ColumnTable {
    /// A table of columns already in memory, as [`read_columns`] returns the same columns
    /// read from a file whose header lists exactly them in this order. `file` names the
    /// record in error messages. `None` when the columns differ in length.
    pub fn from_columns(file: &str, columns: Vec<(String, Vec<f64>)>) -> Option<ColumnTable> {
        let rows = columns.first().map_or(0, |(_, v)| v.len());
        if columns.iter().any(|(_, v)| v.len() != rows) {
            return None;
        }
        Some(ColumnTable {
            file: file.to_string(),
            header: columns.iter().map(|(name, _)| name.clone()).collect(),
            columns: columns
                .into_iter()
                .enumerate()
                .map(|(i, (name, values))| Column {
                    name,
                    index: i + 1,
                    values,
                })
                .collect(),
            rows,
        })
    }

    /// The selected column called `name`, if any.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// Removes the selected column called `name` from the table and returns it,
    /// moving its values out.
    pub fn take(&mut self, name: &str) -> Option<Column> {
        let position = self.columns.iter().position(|c| c.name == name)?;
        Some(self.columns.remove(position))
    }

    /// 1-based line number in the file of data row `row` (0-based): `row + 2`,
    /// the header being line 1 (blank lines may only follow the data).
    pub fn line_of_row(&self, row: usize) -> u64 {
        (row as u64).saturating_add(2)
    }
}

/// Reads the selected columns of the CSV file at `path`. `file_label` names the
/// file in errors. `cancelled` is polled between blocks (from the reading
/// thread); when it returns true the read stops with [`IngestErrorKind::Cancelled`].
///
/// Memory: the decoded columns (8 bytes per value) plus at most `2 × threads`
/// blocks of [`ReadOptions::block_size`] bytes and their decoded values.
pub fn read_columns(
    path: &Path,
    file_label: &str,
    select: &[&str],
    options: &ReadOptions,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<ColumnTable, IngestError> {
    let io = |e: std::io::Error| IngestError::new(file_label, IngestErrorKind::Io(e.to_string()));
    let file = File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    read_with_limit(
        file,
        Some(size),
        file_label,
        select,
        options,
        cancelled,
        MAX_LINE_BYTES,
    )
}

/// Reads the selected columns of the CSV text of `reader`, like [`read_columns`]
/// (used for tests and for in-memory bodies).
pub fn read_columns_from<R: Read + Send>(
    reader: R,
    file_label: &str,
    select: &[&str],
    options: &ReadOptions,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<ColumnTable, IngestError> {
    read_with_limit(
        reader,
        None,
        file_label,
        select,
        options,
        cancelled,
        MAX_LINE_BYTES,
    )
}

/// [`read_columns_from`] with a size hint and a line length limit.
fn read_with_limit<R: Read + Send>(
    mut reader: R,
    size_hint: Option<u64>,
    file_label: &str,
    select: &[&str],
    options: &ReadOptions,
    cancelled: &(dyn Fn() -> bool + Sync),
    max_line: usize,
) -> Result<ColumnTable, IngestError> {
    options
        .validate()
        .map_err(|kind| IngestError::new(file_label, kind))?;
    let mut block_size = options.effective_block_size();
    let mut workers = options.worker_count();
    if let Some(total) = size_hint {
        // A small file needs neither full-size block buffers (zeroing them would cost more
        // than parsing) nor several threads.
        let needed = usize::try_from(total)
            .unwrap_or(usize::MAX)
            .saturating_add(1)
            .max(4096);
        if needed < block_size {
            block_size = needed;
            workers = 1;
        }
    }
    let (selection, first) = read_selection(
        &mut reader,
        file_label,
        select,
        options.delimiter,
        block_size,
        max_line,
    )?;
    let config = PipelineConfig {
        file: file_label,
        selection: &selection,
        delimiter: options.delimiter,
        workers,
        block_size,
        max_line,
        size_hint,
        cancelled,
    };
    let decoded = pipeline::run(reader, first, &config)?;
    let columns = selection
        .names
        .iter()
        .zip(&selection.fields)
        .zip(decoded.columns)
        .map(|((name, &field), values)| Column {
            name: name.clone(),
            index: field + 1,
            values,
        })
        .collect();
    Ok(ColumnTable {
        file: file_label.to_string(),
        header: selection.header,
        columns,
        rows: decoded.rows,
    })
}

#[cfg(test)]
mod tests {
    use std::io::Write;
    use std::sync::atomic::{AtomicUsize, Ordering};

    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    use super::*;
    use crate::ingest::ColumnRef;

    fn never() -> bool {
        false
    }

    fn options(block_size: usize, threads: usize) -> ReadOptions {
        ReadOptions {
            block_size,
            threads,
            ..ReadOptions::default()
        }
    }

    fn read(text: &[u8], select: &[&str]) -> Result<ColumnTable, IngestError> {
        read_columns_from(text, "t.csv", select, &ReadOptions::default(), &never)
    }

    fn read_with(
        text: &[u8],
        select: &[&str],
        block_size: usize,
        threads: usize,
    ) -> Result<ColumnTable, IngestError> {
        read_columns_from(text, "t.csv", select, &options(block_size, threads), &never)
    }

    fn values(table: &ColumnTable, name: &str) -> Vec<f64> {
        table.column(name).expect("column").values.clone()
    }

    /// The block sizes and thread counts every multi-block test is run with.
    const SPLITS: [(usize, usize); 7] =
        [(1, 1), (7, 1), (7, 2), (64, 3), (100, 2), (3, 3), (13, 2)];

    /// Checks that `text` fails the same way for every block size and thread count.
    fn assert_error_everywhere(
        text: &[u8],
        select: &[&str],
        line: u64,
        column: Option<(usize, &str)>,
        kind: &IngestErrorKind,
    ) {
        let mut settings = vec![(1 << 20, 1)];
        settings.extend(SPLITS);
        for (block_size, threads) in settings {
            let e = read_with(text, select, block_size, threads).unwrap_err();
            let expected_column = column.map(|(index, name)| ColumnRef {
                index,
                name: name.to_string(),
            });
            assert_eq!(
                (e.line, e.column.clone(), &e.kind),
                (Some(line), expected_column, kind),
                "block size {block_size}, {threads} threads: {e}"
            );
        }
    }

    #[test]
    fn small_round_trip() {
        let t = read(
            b"time,vib,enc\n0.0,1.5,3\n0.5,-2.25e1,4\n",
            &["vib", "time", "vib"],
        )
        .unwrap();
        assert_eq!(t.file, "t.csv");
        assert_eq!(t.header, ["time", "vib", "enc"]);
        assert_eq!(t.rows, 2);
        assert_eq!(t.columns.len(), 2);
        assert_eq!(t.columns[0].name, "vib");
        assert_eq!(t.columns[0].index, 2);
        assert_eq!(t.columns[0].values, [1.5, -22.5]);
        assert_eq!(t.columns[1].name, "time");
        assert_eq!(t.columns[1].index, 1);
        assert_eq!(t.columns[1].values, [0.0, 0.5]);
        assert_eq!(t.line_of_row(0), 2);
        assert!(t.column("enc").is_none());
    }

    #[test]
    fn take_moves_the_column_out() {
        let mut t = read(b"a,b\n1,2\n3,4", &["a", "b"]).unwrap();
        let a = t.take("a").unwrap();
        assert_eq!(a.values, [1.0, 3.0]);
        assert!(t.column("a").is_none());
        assert!(t.take("a").is_none());
        assert_eq!(values(&t, "b"), [2.0, 4.0]);
    }

    #[test]
    fn no_selected_column_still_checks_the_file() {
        let t = read(b"a,b\n1,x\n3,4\n", &[]).unwrap();
        assert_eq!(t.rows, 2);
        assert!(t.columns.is_empty());
    }

    #[test]
    fn quoted_cells() {
        let t = read(
            b"a,b,c\n\"1.5\", \"2\" ,\"x, y\"\n3,\"4e0\",\"\"\"q\"\"\"\n",
            &["a", "b"],
        )
        .unwrap();
        assert_eq!(values(&t, "a"), [1.5, 3.0]);
        assert_eq!(values(&t, "b"), [2.0, 4.0]);
    }

    #[test]
    fn crlf_bom_and_quoted_header() {
        let text = b"\xEF\xBB\xBF\"time, s\",\"vib\"\r\n0,1\r\n1,2\r\n\r\n";
        let t = read(text, &["time, s", "vib"]).unwrap();
        assert_eq!(t.header, ["time, s", "vib"]);
        assert_eq!(values(&t, "time, s"), [0.0, 1.0]);
        assert_eq!(values(&t, "vib"), [1.0, 2.0]);
        assert_eq!(t.rows, 2);
    }

    #[test]
    fn semicolon_and_tab_delimiters() {
        let o = ReadOptions {
            delimiter: b';',
            ..ReadOptions::default()
        };
        let t = read_columns_from(&b"a;b\n1;2,5\n"[..], "t.csv", &["a"], &o, &never).unwrap();
        assert_eq!(values(&t, "a"), [1.0]);
        let o = ReadOptions {
            delimiter: b'\t',
            ..ReadOptions::default()
        };
        let t =
            read_columns_from(&b"a\tb\n 1 \t2\n"[..], "t.csv", &["a", "b"], &o, &never).unwrap();
        assert_eq!(values(&t, "a"), [1.0]);
        assert_eq!(values(&t, "b"), [2.0]);
    }

    #[test]
    fn invalid_delimiter() {
        let o = ReadOptions {
            delimiter: b'"',
            ..ReadOptions::default()
        };
        let e = read_columns_from(&b"a\n1\n"[..], "t.csv", &["a"], &o, &never).unwrap_err();
        assert!(matches!(e.kind, IngestErrorKind::InvalidOptions(_)));
    }

    /// A file with varied lines: quotes, CRLF, spaces, an unselected text column.
    fn varied_file(rows: usize, seed: u64) -> (Vec<u8>, Vec<f64>, Vec<f64>) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut text = b"\"t\",note,\"v, mm/s\"\n".to_vec();
        let (mut t, mut v) = (Vec::new(), Vec::new());
        for i in 0..rows {
            let ti = i as f64 * 0.125;
            let vi: f64 = rng.gen_range(-1e3..1e3);
            t.push(ti);
            v.push(vi);
            let note = ["", "x", "\"a,b\"", "  é  ", "NaN"][rng.gen_range(0..5)];
            let line = match rng.gen_range(0..4) {
                0 => format!("{ti},{note},{vi}\n"),
                1 => format!(" {ti} ,{note},\"{vi}\"\r\n"),
                2 => format!("\"{ti}\",{note}, {vi:e}\t\n"),
                _ => format!("{ti:.3},{note},{vi:?}\r\n"),
            };
            text.extend_from_slice(line.as_bytes());
        }
        (text, t, v)
    }

    #[test]
    fn block_boundaries_anywhere_give_the_same_columns() {
        let (full, t, v) = varied_file(300, 7);
        let mut with_blanks = full.clone();
        with_blanks.extend_from_slice(b"\r\n\n  \n\t\r\n");
        // Without the final `\n` (the last line may end in a lone `\r`).
        let mut text = full.clone();
        text.pop();
        let reference = read_with(&text, &["v, mm/s", "t"], 1 << 20, 1).unwrap();
        assert_eq!(values(&reference, "t"), t);
        assert_eq!(values(&reference, "v, mm/s"), v);
        assert_eq!(reference.rows, 300);
        for (block_size, threads) in SPLITS {
            for body in [&text, &full, &with_blanks] {
                let table = read_with(body, &["v, mm/s", "t"], block_size, threads).unwrap();
                assert_eq!(
                    table, reference,
                    "block size {block_size}, {threads} threads"
                );
            }
        }
        for block_size in 1..=40 {
            let table = read_with(&text, &["t", "v, mm/s"], block_size, 2).unwrap();
            assert_eq!(values(&table, "t"), t, "block size {block_size}");
            assert_eq!(values(&table, "v, mm/s"), v, "block size {block_size}");
        }
    }

    /// `rows` lines `i,i*0.5,i*2` after a header `a,b,c`, with `line` (a data
    /// line number, ≥ 2) replaced by `replacement`.
    fn numbered_file(rows: usize, line: u64, replacement: &str) -> Vec<u8> {
        let mut text = String::from("a,b,c\n");
        for i in 0..rows {
            if i as u64 + 2 == line {
                text.push_str(replacement);
            } else {
                text.push_str(&format!("{i},{},{}", i as f64 * 0.5, i * 2));
            }
            text.push('\n');
        }
        text.into_bytes()
    }

    #[test]
    fn non_numeric_cell_is_located_in_any_block() {
        for line in [2, 5, 37, 120] {
            let text = numbered_file(120, line, "7,abc,9");
            assert_error_everywhere(
                &text,
                &["a", "b"],
                line,
                Some((2, "b")),
                &IngestErrorKind::NonNumeric { cell: "abc".into() },
            );
        }
    }

    #[test]
    fn empty_and_non_finite_cells() {
        let text = numbered_file(50, 30, "7,,9");
        assert_error_everywhere(
            &text,
            &["b"],
            30,
            Some((2, "b")),
            &IngestErrorKind::NonNumeric { cell: "".into() },
        );
        let text = numbered_file(50, 31, "7,1,-inf");
        assert_error_everywhere(
            &text,
            &["c", "b"],
            31,
            Some((3, "c")),
            &IngestErrorKind::NonFinite {
                cell: "-inf".into(),
            },
        );
        let long = "x".repeat(100);
        let text = numbered_file(5, 4, &format!("1,{long},3"));
        let e = read(&text, &["b"]).unwrap_err();
        assert_eq!(
            e.kind,
            IngestErrorKind::NonNumeric {
                cell: format!("{}…", "x".repeat(40))
            }
        );
    }

    #[test]
    fn unselected_bad_cell_is_ignored_but_field_count_is_not() {
        let text = numbered_file(60, 40, "7,abc,NaN");
        let t = read_with(&text, &["a"], 16, 2).unwrap();
        assert_eq!(t.rows, 60);
        let text = numbered_file(60, 41, "7,8");
        assert_error_everywhere(
            &text,
            &["a"],
            41,
            None,
            &IngestErrorKind::FieldCount {
                expected: 3,
                found: 2,
            },
        );
        let text = numbered_file(60, 42, "7,8,9,");
        assert_error_everywhere(
            &text,
            &["a"],
            42,
            None,
            &IngestErrorKind::FieldCount {
                expected: 3,
                found: 4,
            },
        );
    }

    #[test]
    fn unterminated_quote() {
        let text = numbered_file(60, 33, "7,\"8,9");
        assert_error_everywhere(
            &text,
            &["a"],
            33,
            Some((2, "b")),
            &IngestErrorKind::UnterminatedQuote,
        );
    }

    #[test]
    fn blank_line_inside_data() {
        let text = numbered_file(60, 20, "");
        assert_error_everywhere(&text, &["a"], 20, None, &IngestErrorKind::BlankLine);
        // The first line of a blank run is reported, before a later error.
        let text = String::from_utf8(numbered_file(60, 0, "")).unwrap();
        let text = text
            .replace("\n18,9,36\n", "\n\n \t\r\n\n")
            .replace("50,25,100", "50,x,100");
        assert_error_everywhere(
            text.as_bytes(),
            &["b"],
            20,
            None,
            &IngestErrorKind::BlankLine,
        );
    }

    #[test]
    fn blank_lines_at_the_end_are_fine() {
        let mut text = numbered_file(30, 0, "");
        text.extend_from_slice(b"\n\r\n   \n\n\t");
        let reference = read_with(&text, &["a"], 1 << 20, 1).unwrap();
        assert_eq!(reference.rows, 30);
        for (block_size, threads) in SPLITS {
            assert_eq!(
                read_with(&text, &["a"], block_size, threads).unwrap(),
                reference
            );
        }
    }

    #[test]
    fn invalid_utf8_is_located() {
        let mut text = numbered_file(80, 0, "");
        let at = text.len() - 40;
        text.insert(at, 0xFF);
        let line = 2 + text[..at].iter().filter(|&&b| b == b'\n').count() as u64 - 1;
        assert_error_everywhere(&text, &["a"], line, None, &IngestErrorKind::NotUtf8);
        // Truncated multi-byte character at the very end of the file.
        let mut text = numbered_file(10, 0, "");
        text.extend_from_slice(b"1,2,\xC3");
        assert_error_everywhere(&text, &["a"], 12, None, &IngestErrorKind::NotUtf8);
    }

    #[test]
    fn first_error_in_file_order_wins() {
        let text = numbered_file(200, 150, "1,x,3");
        let text = String::from_utf8(text)
            .unwrap()
            .replace("\n100,50,200\n", "\n100,50\n");
        assert_error_everywhere(
            text.as_bytes(),
            &["b"],
            102,
            None,
            &IngestErrorKind::FieldCount {
                expected: 3,
                found: 2,
            },
        );
    }

    #[test]
    fn header_only_and_empty_files() {
        for text in [&b"a,b\n"[..], b"a,b", b"a,b\n\n\r\n"] {
            for (block_size, threads) in [(1 << 20, 1), (1, 2)] {
                let e = read_with(text, &["a"], block_size, threads).unwrap_err();
                assert_eq!(e.kind, IngestErrorKind::NoRows, "{text:?}");
            }
        }
        let e = read(b"", &["a"]).unwrap_err();
        assert_eq!(e.kind, IngestErrorKind::NoHeader);
        let e = read(b"a,b\n1,2\n", &["c"]).unwrap_err();
        assert!(matches!(e.kind, IngestErrorKind::MissingColumn { .. }));
        assert_eq!(e.line, Some(1));
        let e = read(b"a,b,a\n1,2,3\n", &["a"]).unwrap_err();
        assert!(matches!(e.kind, IngestErrorKind::DuplicateColumn { .. }));
    }

    #[test]
    fn long_lines_are_refused() {
        let text = numbered_file(100, 50, &"9".repeat(500));
        let run = |block_size| {
            read_with_limit(
                &text[..],
                None,
                "t.csv",
                &["a"],
                &options(block_size, 2),
                &never,
                200,
            )
        };
        for block_size in [16, 64, 300] {
            let e = run(block_size).unwrap_err();
            assert_eq!(e.kind, IngestErrorKind::LineTooLong { limit_bytes: 200 });
            assert_eq!(e.line, Some(50));
        }
        let e = read_with_limit(
            &b"a,b\n1,2\n"[..],
            None,
            "t.csv",
            &["a"],
            &ReadOptions::default(),
            &never,
            2,
        )
        .unwrap_err();
        assert_eq!(e.line, Some(1));
    }

    #[test]
    fn cancellation() {
        let text = numbered_file(500, 0, "");
        let e =
            read_columns_from(&text[..], "t.csv", &["a"], &options(64, 2), &|| true).unwrap_err();
        assert_eq!(e.kind, IngestErrorKind::Cancelled);
        let calls = AtomicUsize::new(0);
        let cancel_later = || calls.fetch_add(1, Ordering::Relaxed) >= 5;
        let e = read_columns_from(&text[..], "t.csv", &["a"], &options(64, 2), &cancel_later)
            .unwrap_err();
        assert_eq!(e.kind, IngestErrorKind::Cancelled);
        assert_eq!(e.to_string(), "t.csv: reading was cancelled");
        assert_eq!(calls.load(Ordering::Relaxed), 6);
    }

    /// A reader that fails after `ok` bytes.
    struct Failing<'a> {
        data: &'a [u8],
        ok: usize,
    }

    impl Read for Failing<'_> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            if self.ok == 0 {
                return Err(std::io::Error::other("disk on fire"));
            }
            let n = buf.len().min(self.ok).min(self.data.len());
            buf[..n].copy_from_slice(&self.data[..n]);
            self.data = &self.data[n..];
            self.ok -= n;
            Ok(n)
        }
    }

    #[test]
    fn io_errors() {
        let text = numbered_file(100, 0, "");
        let reader = Failing {
            data: &text,
            ok: 300,
        };
        let e = read_columns_from(reader, "t.csv", &["a"], &options(64, 2), &never).unwrap_err();
        assert_eq!(e.kind, IngestErrorKind::Io("disk on fire".into()));
        assert!(e.line.is_some());
        let reader = Failing { data: &text, ok: 0 };
        let e = read_columns_from(reader, "t.csv", &["a"], &options(64, 2), &never).unwrap_err();
        assert_eq!(e.kind, IngestErrorKind::Io("disk on fire".into()));
        let e = read_columns(
            Path::new("/nonexistent/t.csv"),
            "t.csv",
            &["a"],
            &ReadOptions::default(),
            &never,
        )
        .unwrap_err();
        assert!(matches!(e.kind, IngestErrorKind::Io(_)));
    }

    #[test]
    fn ten_megabyte_file_from_disk() {
        let mut rng = StdRng::seed_from_u64(1);
        let mut file = tempfile::NamedTempFile::new().unwrap();
        let mut text = String::from("time,vibration,encoder\n");
        let rows = 400_000;
        let mut vib = Vec::with_capacity(rows);
        for i in 0..rows {
            let v: f64 = rng.gen_range(-1.0..1.0);
            let v = (v * 1e7).round() / 1e7;
            vib.push(v);
            text.push_str(&format!("{:.7},{v:.7},{}\n", i as f64 * 5e-5, i % 4096));
        }
        assert!(text.len() > 10_000_000);
        file.write_all(text.as_bytes()).unwrap();
        file.flush().unwrap();
        for o in [
            ReadOptions::default(),
            options(1 << 16, 2),
            options(1 << 20, 3),
        ] {
            let t = read_columns(
                file.path(),
                "rig.csv",
                &["encoder", "vibration", "time"],
                &o,
                &never,
            )
            .unwrap();
            assert_eq!(t.rows, rows);
            assert_eq!(values(&t, "vibration"), vib);
            let enc = &t.column("encoder").unwrap().values;
            assert!(enc.iter().enumerate().all(|(i, &e)| e == (i % 4096) as f64));
            let time = &t.column("time").unwrap().values;
            assert_eq!(time.len(), rows);
            assert!((time[rows - 1] - (rows - 1) as f64 * 5e-5).abs() < 1e-9);
        }
    }

    /// Small files are parsed on the calling thread; the result and the error positions must
    /// be those of the threaded pipeline.
    #[test]
    fn small_file_inline_path_matches_the_pipeline() {
        let dir = tempfile::tempdir().unwrap();
        let good = "t,v\n0,1.5\n1,2.5\n2,-3\n";
        let bad = "t,v\n0,1.5\n1,x\n2,-3\n";
        for (name, text) in [
            ("good.csv", good),
            ("bad.csv", bad),
            ("blank.csv", "t,v\n0,1\n\n2,3\n"),
            ("norows.csv", "t,v\n"),
        ] {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            let inline = read_columns(&path, name, &["v", "t"], &ReadOptions::default(), &never);
            let threaded = read_columns_from(
                text.as_bytes(),
                name,
                &["v", "t"],
                &ReadOptions {
                    block_size: 5,
                    threads: 2,
                    ..ReadOptions::default()
                },
                &never,
            );
            assert_eq!(inline, threaded, "{name}");
        }
        let table = read_columns(
            &dir.path().join("good.csv"),
            "good.csv",
            &["v"],
            &ReadOptions::default(),
            &never,
        )
        .unwrap();
        assert_eq!(table.column("v").unwrap().values, vec![1.5, 2.5, -3.0]);
        let e = read_columns(
            &dir.path().join("bad.csv"),
            "bad.csv",
            &["v"],
            &ReadOptions::default(),
            &never,
        )
        .unwrap_err();
        assert_eq!((e.line, e.column.map(|c| c.index)), (Some(3), Some(2)));
    }
}
