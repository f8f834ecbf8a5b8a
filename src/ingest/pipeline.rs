//! The parallel reading pipeline: a reader thread cuts the input into blocks of
//! whole lines, worker threads parse them, and the calling thread merges the
//! results in file order.
//!
//! Blocks travel in reusable [`Slot`]s (a byte buffer and one value vector per
//! selected column). There are `2 × workers` slots: the reader waits for a free
//! slot before reading, and the merger frees a slot only once its block has been
//! appended to the result, so at most that many blocks are in memory at once.

use std::collections::BTreeMap;
use std::io::{ErrorKind, Read};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, sync_channel, Receiver, Sender, SyncSender};
use std::sync::{Arc, Mutex, PoisonError};

use memchr::memrchr;

use super::block::{parse_block, BlockLayout, BlockSummary, LocalError};
use super::error::{ColumnRef, IngestError, IngestErrorKind};
use super::header::{FirstLine, Selection};

/// First block size from which the size of the whole result is estimated.
const MIN_ESTIMATE_BYTES: usize = 64 << 10;

/// What the pipeline needs besides the input.
pub(crate) struct PipelineConfig<'a> {
    /// The file name used in errors.
    pub file: &'a str,
    /// The header and the selected columns.
    pub selection: &'a Selection,
    /// The field delimiter.
    pub delimiter: u8,
    /// Number of worker threads (at least 1).
    pub workers: usize,
    /// Size of the blocks (at least 1).
    pub block_size: usize,
    /// Longest line accepted.
    pub max_line: usize,
    /// Size of the whole input in bytes, if known, to pre-size the columns.
    pub size_hint: Option<u64>,
    /// Polled between blocks; stops the read when it returns true.
    pub cancelled: &'a (dyn Fn() -> bool + Sync),
}

/// The decoded selected columns.
#[derive(Debug)]
pub(crate) struct Decoded {
    /// One vector per selected column, in selection order.
    pub columns: Vec<Vec<f64>>,
    /// Number of data rows.
    pub rows: usize,
}

/// A reusable block buffer with the value vectors of its parse.
struct Slot {
    buf: Vec<u8>,
    columns: Vec<Vec<f64>>,
}

/// A block to parse: `slot.buf[..len]`.
struct Job {
    seq: u64,
    len: usize,
    slot: Slot,
}

/// A parsed block.
struct Done {
    seq: u64,
    len: usize,
    slot: Slot,
    summary: BlockSummary,
}

/// Why the reader stopped early.
enum ReaderStop {
    Cancelled,
    Io(String),
    LineTooLong,
}

/// How the reader ended.
struct ReaderEnd {
    /// Number of blocks sent.
    blocks: u64,
    stop: Option<ReaderStop>,
}

/// Reads the data lines after the header (`first.rest`, then `reader`) and
/// decodes the selected columns.
pub(crate) fn run<R: Read + Send>(
    reader: R,
    first: FirstLine,
    config: &PipelineConfig<'_>,
) -> Result<Decoded, IngestError> {
    let selection = config.selection;
    let layout = BlockLayout {
        slots: &selection.slots,
        field_count: selection.header.len(),
        delimiter: config.delimiter,
    };
    let workers = config.workers.max(1);
    let in_flight = 2 * workers;
    let column_count = selection.names.len();
    let abort = AtomicBool::new(false);
    let mut merger = Merger::new(config, column_count);
    if workers == 1
        && config
            .size_hint
            .is_some_and(|t| t <= config.block_size as u64)
    {
        return run_inline(reader, first, &layout, &mut merger, config);
    }

    let (reader_end, merged, worker_failed) = std::thread::scope(|scope| {
        let (pool_tx, pool_rx) = sync_channel::<Slot>(in_flight);
        for _ in 0..in_flight {
            // The channel holds exactly `in_flight` slots: this never blocks.
            let _ = pool_tx.try_send(Slot {
                buf: Vec::new(),
                columns: vec![Vec::new(); column_count],
            });
        }
        let (job_tx, job_rx) = sync_channel::<Job>(in_flight);
        let job_rx = Arc::new(Mutex::new(job_rx));
        let (done_tx, done_rx) = channel::<Done>();

        let abort = &abort;
        let cancelled = config.cancelled;
        let (block_size, max_line) = (config.block_size.max(1), config.max_line);
        let reader_thread = scope.spawn(move || {
            read_blocks(
                reader, first, block_size, max_line, &pool_rx, &job_tx, abort, cancelled,
            )
        });
        let worker_threads: Vec<_> = (0..workers)
            .map(|_| {
                let jobs = Arc::clone(&job_rx);
                let done = done_tx.clone();
                scope.spawn(move || work(&layout, &jobs, &done, abort))
            })
            .collect();
        drop(done_tx);
        drop(job_rx);

        let merged = merge_in_order(done_rx, pool_tx, &mut merger);
        if merged.is_err() {
            abort.store(true, Ordering::Relaxed);
        }
        // The merger's channel ends are dropped: blocked threads wake up and end.
        let reader_end = reader_thread.join().ok();
        let worker_failed = worker_threads
            .into_iter()
            .map(|w| w.join().is_err())
            .fold(false, |a, b| a | b);
        (reader_end, merged, worker_failed)
    });

    let error = |kind| IngestError::new(config.file, kind);
    let internal = |what: &str| error(IngestErrorKind::Io(format!("internal error: {what}")));
    let Some(reader_end) = reader_end else {
        return Err(internal("the reader thread failed"));
    };
    if let Some(ReaderStop::Cancelled) = reader_end.stop {
        return Err(error(IngestErrorKind::Cancelled));
    }
    merged?;
    if worker_failed {
        return Err(internal("a parsing thread failed"));
    }
    match reader_end.stop {
        Some(ReaderStop::Io(message)) => {
            return Err(error(IngestErrorKind::Io(message)).at_line(merger.next_line))
        }
        Some(ReaderStop::LineTooLong) => {
            return Err(error(IngestErrorKind::LineTooLong {
                limit_bytes: config.max_line,
            })
            .at_line(merger.next_line))
        }
        Some(ReaderStop::Cancelled) | None => {}
    }
    if merger.blocks != reader_end.blocks {
        return Err(internal("a block was lost"));
    }
    if merger.rows == 0 {
        return Err(error(IngestErrorKind::NoRows));
    }
    Ok(Decoded {
        columns: merger.columns,
        rows: merger.rows,
    })
}

/// A small input (one block, one worker): parsed on the calling thread, without the reader
/// and worker threads and their hand-offs, which would cost more than the parse.
fn run_inline<R: Read>(
    mut reader: R,
    first: FirstLine,
    layout: &BlockLayout<'_>,
    merger: &mut Merger<'_>,
    config: &PipelineConfig<'_>,
) -> Result<Decoded, IngestError> {
    let error = |kind| IngestError::new(config.file, kind);
    if (config.cancelled)() {
        return Err(error(IngestErrorKind::Cancelled));
    }
    let mut buf = first.rest;
    if !first.eof {
        reader
            .read_to_end(&mut buf)
            .map_err(|e| error(IngestErrorKind::Io(e.to_string())).at_line(merger.next_line))?;
    }
    let mut columns = vec![Vec::new(); merger.columns.len()];
    if !buf.is_empty() {
        let summary = parse_block(layout, &buf, &mut columns);
        merger.merge(summary, buf.len(), &mut columns)?;
    }
    if merger.rows == 0 {
        return Err(error(IngestErrorKind::NoRows));
    }
    Ok(Decoded {
        columns: std::mem::take(&mut merger.columns),
        rows: merger.rows,
    })
}

/// The reader thread: fills free slots with blocks of whole lines.
#[allow(clippy::too_many_arguments)]
fn read_blocks<R: Read>(
    mut reader: R,
    first: FirstLine,
    block_size: usize,
    max_line: usize,
    pool: &Receiver<Slot>,
    jobs: &SyncSender<Job>,
    abort: &AtomicBool,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> ReaderEnd {
    let mut carry = first.rest;
    let mut eof = first.eof;
    let mut seq = 0u64;
    let end = |blocks, stop| ReaderEnd { blocks, stop };
    loop {
        if abort.load(Ordering::Relaxed) {
            return end(seq, None);
        }
        if cancelled() {
            return end(seq, Some(ReaderStop::Cancelled));
        }
        if eof && carry.is_empty() {
            return end(seq, None);
        }
        let Ok(mut slot) = pool.recv() else {
            return end(seq, None);
        };
        let buf = &mut slot.buf;
        let mut filled = carry.len();
        // Fill up to `limit` bytes: the block size, or more for a long line.
        let mut limit = block_size.max(filled);
        if buf.len() < limit {
            buf.resize(limit, 0);
        }
        if let Some(head) = buf.get_mut(..filled) {
            head.copy_from_slice(&carry);
        }
        carry.clear();
        let cut = loop {
            while !eof && filled < limit {
                match reader.read(buf.get_mut(filled..limit).unwrap_or_default()) {
                    Ok(0) => eof = true,
                    Ok(n) => filled = (filled + n).min(limit),
                    Err(e) if e.kind() == ErrorKind::Interrupted => {}
                    Err(e) => return end(seq, Some(ReaderStop::Io(e.to_string()))),
                }
            }
            if eof {
                break filled;
            }
            match memrchr(b'\n', buf.get(..filled).unwrap_or_default()) {
                Some(i) => break i + 1,
                None if filled > max_line => return end(seq, Some(ReaderStop::LineTooLong)),
                None => {
                    limit = limit.saturating_mul(2).max(filled + 1);
                    if buf.len() < limit {
                        buf.resize(limit, 0);
                    }
                }
            }
        };
        carry.extend_from_slice(buf.get(cut..filled).unwrap_or_default());
        if cut == 0 {
            return end(seq, None);
        }
        if jobs
            .send(Job {
                seq,
                len: cut,
                slot,
            })
            .is_err()
        {
            return end(seq, None);
        }
        seq += 1;
    }
}

/// A worker thread: parses blocks until there are no more.
fn work(
    layout: &BlockLayout<'_>,
    jobs: &Mutex<Receiver<Job>>,
    done: &Sender<Done>,
    abort: &AtomicBool,
) {
    loop {
        let job = jobs.lock().unwrap_or_else(PoisonError::into_inner).recv();
        let Ok(Job { seq, len, mut slot }) = job else {
            return;
        };
        let summary = if abort.load(Ordering::Relaxed) {
            BlockSummary::default()
        } else {
            // The vector headers are written for every value: keep them in memory
            // of this thread (its allocator arena), away from cache lines that
            // other threads write.
            let mut columns: Vec<Vec<f64>> = slot.columns.drain(..).collect();
            let summary = parse_block(
                layout,
                slot.buf.get(..len).unwrap_or_default(),
                &mut columns,
            );
            slot.columns = columns;
            summary
        };
        if done
            .send(Done {
                seq,
                len,
                slot,
                summary,
            })
            .is_err()
        {
            return;
        }
    }
}

/// Merges the parsed blocks in file order, returning each slot to the pool once
/// its values are appended. Stops at the first error in file order.
fn merge_in_order(
    done: Receiver<Done>,
    pool: SyncSender<Slot>,
    merger: &mut Merger<'_>,
) -> Result<(), IngestError> {
    let mut waiting: BTreeMap<u64, Done> = BTreeMap::new();
    for block in done {
        waiting.insert(block.seq, block);
        while let Some(mut block) = waiting.remove(&merger.blocks) {
            merger.merge(block.summary, block.len, &mut block.slot.columns)?;
            for column in &mut block.slot.columns {
                column.clear();
            }
            // There are never more slots than the pool holds: this never blocks.
            let _ = pool.try_send(block.slot);
        }
    }
    Ok(())
}

/// The result being assembled from the blocks, in file order.
struct Merger<'a> {
    file: &'a str,
    header: &'a [String],
    size_hint: Option<u64>,
    columns: Vec<Vec<f64>>,
    rows: usize,
    /// Number of blocks merged.
    blocks: u64,
    /// File line number of the first line of the next block.
    next_line: u64,
    /// First line of the blank lines ending the data merged so far.
    pending_blank: Option<u64>,
}

impl<'a> Merger<'a> {
    fn new(config: &PipelineConfig<'a>, column_count: usize) -> Self {
        Merger {
            file: config.file,
            header: &config.selection.header,
            size_hint: config.size_hint,
            columns: vec![Vec::new(); column_count],
            rows: 0,
            blocks: 0,
            next_line: 2,
            pending_blank: None,
        }
    }

    /// Appends the next block (of `len` bytes) in file order, or returns its error.
    fn merge(
        &mut self,
        summary: BlockSummary,
        len: usize,
        columns: &mut [Vec<f64>],
    ) -> Result<(), IngestError> {
        if let (Some(line), true) = (self.pending_blank, summary.has_data) {
            return Err(IngestError::new(self.file, IngestErrorKind::BlankLine).at_line(line));
        }
        if let Some(error) = summary.error {
            return Err(self.locate(error));
        }
        if self.blocks == 0 {
            self.reserve_estimate(&summary, len);
        }
        for (all, block) in self.columns.iter_mut().zip(columns.iter()) {
            all.extend_from_slice(block);
        }
        self.rows += summary.rows;
        let trailing = summary.trailing_blank.map(|l| self.next_line + l);
        if summary.has_data || self.pending_blank.is_none() {
            self.pending_blank = trailing;
        }
        self.next_line += summary.lines;
        self.blocks += 1;
        Ok(())
    }

    /// Turns a block-local error into a file error.
    fn locate(&self, error: LocalError) -> IngestError {
        let mut e = IngestError::new(self.file, error.kind).at_line(self.next_line + error.line);
        if let Some(field) = error.field {
            e.column = Some(ColumnRef {
                index: field + 1,
                name: self.header.get(field).cloned().unwrap_or_default(),
            });
        }
        e
    }

    /// Reserves the columns for the whole input, estimated from the first block.
    fn reserve_estimate(&mut self, first: &BlockSummary, len: usize) {
        let Some(total) = self.size_hint else {
            return;
        };
        if len < MIN_ESTIMATE_BYTES || first.rows == 0 {
            return;
        }
        let estimate = total as f64 / len as f64 * first.rows as f64 * 1.02 + 1024.0;
        // A row takes at least 2 bytes ("1\n").
        let max_rows = total / 2 + 1;
        let rows = estimate.min(max_rows as f64) as usize;
        for column in &mut self.columns {
            let _ = column.try_reserve_exact(rows.saturating_sub(column.len()));
        }
    }
}
