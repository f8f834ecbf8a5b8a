//! The neutral types of assets and records (one upload = one measurement of an asset), their
//! per-channel results, the Idempotency-Key of a submission, and what a record being
//! finished needs of its asset's history. Every backend reads and writes these.

use super::jobs::JobRow;
use crate::diagnostics::indicators::Indicators;

/// A record to insert with its analysis job.
#[derive(Debug, Clone)]
pub struct NewRecord {
    /// Id (UUIDv7 text).
    pub id: String,
    /// Asset name.
    pub asset: String,
    /// Measurement time (ms since the epoch).
    pub measured_at: i64,
    /// Free label.
    pub label: Option<String>,
    /// Healthy baseline record.
    pub baseline: bool,
    /// Stored CSV.
    pub upload_path: String,
    /// Its size.
    pub upload_bytes: i64,
    /// Stored encoder CSV, if any.
    pub encoder_path: Option<String>,
}

/// An Idempotency-Key with the fingerprint of the request it came with.
#[derive(Debug, Clone)]
pub struct IdempotencyKey {
    /// The header value.
    pub key: String,
    /// Route (method and path template) it applies to.
    pub route: String,
    /// SHA-256 of the request (options and body).
    pub fingerprint: String,
}

/// What a submission did.
#[derive(Debug, Clone, PartialEq)]
pub enum SubmitOutcome {
    /// A new job (and record).
    Created(JobRow),
    /// The same key and body were seen before: the first job.
    Replayed(JobRow),
    /// The key was used with another body.
    KeyConflict,
}

/// One channel's analysis of a record.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelRow {
    /// Record id.
    pub record_id: String,
    /// Signal column.
    pub channel: String,
    /// Position among the record's channels.
    pub position: i64,
    /// Indicators (JSON object).
    pub indicators: serde_json::Value,
    /// Residual variance (NA4).
    pub residual_m2: f64,
    /// Residual fourth central moment (NA4).
    pub residual_m4: f64,
    /// Residual length.
    pub residual_n: i64,
    /// The CLI-format record object.
    pub report: serde_json::Value,
    /// Spectra file, if stored.
    pub spectra_path: Option<String>,
}

/// A record with its channels.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordRow {
    /// Id.
    pub id: String,
    /// Asset.
    pub asset: String,
    /// Analysis job.
    pub job_id: String,
    /// Job state.
    pub job_state: String,
    /// Measurement time (ms).
    pub measured_at: i64,
    /// Label.
    pub label: Option<String>,
    /// Baseline flag.
    pub baseline: bool,
    /// Upload size (bytes).
    pub upload_bytes: i64,
    /// Created (ms).
    pub created_at: i64,
    /// When the retention rule removed the upload (ms), if it did.
    pub upload_purged_at: Option<i64>,
    /// Analysed channels (empty until the job succeeds).
    pub channels: Vec<ChannelRow>,
}

/// A point of an asset's history for one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct HistoryPoint {
    /// Record id.
    pub record_id: String,
    /// Measurement time (ms).
    pub measured_at: i64,
    /// Label.
    pub label: Option<String>,
    /// Baseline flag.
    pub baseline: bool,
    /// Indicators, decoded from the stored JSON object straight into their struct (no
    /// `serde_json::Value` tree per point: a trend reads a thousand of them per request). A
    /// stored object of another shape reads as all-undefined, as it always has.
    pub indicators: Indicators,
    /// Residual variance.
    pub residual_m2: f64,
    /// Residual fourth moment.
    pub residual_m4: f64,
    /// Residual length.
    pub residual_n: i64,
}

/// The indicators of a stored JSON object: malformed JSON is an error of the store, a
/// well-formed object of another shape reads as all-undefined.
pub fn stored_indicators(text: &str) -> Result<Indicators, serde_json::Error> {
    match serde_json::from_str::<Indicators>(text) {
        Ok(i) => Ok(i),
        Err(e) if e.is_data() => Ok(Indicators::default()),
        Err(e) => Err(e),
    }
}

/// A stored baseline record of one channel, as a record being finished sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineRow {
    /// Its indicators (JSON object text).
    pub indicators: String,
    /// Residual variance.
    pub residual_m2: f64,
    /// Residual fourth moment.
    pub residual_m4: f64,
    /// Residual length.
    pub residual_n: i64,
    /// Stored records of the channel up to and including it (chronological).
    pub prefix_count: i64,
    /// Their total residual variance.
    pub prefix_sum_m2: f64,
    /// Whether it comes after the record being finished.
    pub after: bool,
}

/// One channel's history aggregated around a record being finished.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChannelPlacement {
    /// Stored records of the channel before the record (chronological).
    pub before_count: i64,
    /// Their total residual variance.
    pub before_sum_m2: f64,
    /// The channel's stored baseline records.
    pub baselines: Vec<BaselineRow>,
}

/// A record being finished: its measurement time and flag, and one channel's place in the
/// asset's stored history.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Placement {
    /// Measurement time (ms).
    pub measured_at: i64,
    /// Baseline flag.
    pub baseline: bool,
    /// The channel's place.
    pub channel: ChannelPlacement,
}

/// One asset in the listing.
#[derive(Debug, Clone, PartialEq)]
pub struct AssetRow {
    /// Name.
    pub name: String,
    /// Records.
    pub records: i64,
    /// Baseline records.
    pub baseline_records: i64,
    /// Latest measurement (ms).
    pub last_measured_at: Option<i64>,
    /// Created (ms).
    pub created_at: i64,
}

/// The direction of a records listing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RecordOrder {
    /// Oldest first (the API's default).
    #[default]
    Oldest,
    /// Newest first (the dashboard's table).
    Newest,
}
