//! Assets, records (one upload = one measurement of an asset) and their per-channel
//! results: the listings, one record, its baseline flag and its deletion, and an asset's
//! history per channel.

use sqlx::sqlite::SqliteRow;
use sqlx::Row;

use super::pools::Pools;
use crate::store::clock::now_ms;
use crate::store::error::StoreError;
use crate::store::records::{
    stored_indicators, AssetRow, ChannelRow, HistoryPoint, RecordOrder, RecordRow,
};

/// Every asset with its record counts and latest measurement.
const LIST_ASSETS: &str = "SELECT a.name, a.created_at, COUNT(r.id) AS n, COALESCE(SUM(r.baseline), 0) AS nb, MAX(r.measured_at) AS last FROM assets a LEFT JOIN records r ON r.asset = a.name GROUP BY a.name ORDER BY a.name";

/// Assets with their record counts, by name.
pub(super) async fn list_assets(db: &Pools) -> Result<Vec<AssetRow>, StoreError> {
    let rows = sqlx::query(LIST_ASSETS)
        .fetch_all(&mut *db.read().await?)
        .await?;
    rows.iter()
        .map(|r| {
            Ok(AssetRow {
                name: r.try_get("name")?,
                records: r.try_get("n")?,
                baseline_records: r.try_get("nb")?,
                last_measured_at: r.try_get("last")?,
                created_at: r.try_get("created_at")?,
            })
        })
        .collect()
}

/// Whether an asset of this name exists (0 or 1).
const ASSET_EXISTS: &str = "SELECT COUNT(*) FROM assets WHERE name = ?1";

/// Whether the asset exists.
pub(super) async fn asset_exists(db: &Pools, asset: &str) -> Result<bool, StoreError> {
    let n: i64 = sqlx::query_scalar(ASSET_EXISTS)
        .bind(asset)
        .fetch_one(&mut *db.read().await?)
        .await?;
    Ok(n > 0)
}

/// A record's channels with their reports, in position order.
const CHANNELS_OF: &str = "SELECT record_id, channel, position, indicators, residual_m2, residual_m4, residual_n, report, spectra_path FROM record_channels WHERE record_id = ?1 ORDER BY position";

/// A record's channels, with their reports.
async fn channels_of(db: &Pools, record_id: &str) -> Result<Vec<ChannelRow>, StoreError> {
    let rows = sqlx::query(CHANNELS_OF)
        .bind(record_id)
        .fetch_all(&mut *db.read().await?)
        .await?;
    rows.iter()
        .map(|r| {
            let indicators: String = r.try_get("indicators")?;
            let report: String = r.try_get("report")?;
            Ok(ChannelRow {
                record_id: r.try_get("record_id")?,
                channel: r.try_get("channel")?,
                position: r.try_get("position")?,
                indicators: serde_json::from_str(&indicators)?,
                residual_m2: r.try_get("residual_m2")?,
                residual_m4: r.try_get("residual_m4")?,
                residual_n: r.try_get("residual_n")?,
                report: serde_json::from_str(&report)?,
                spectra_path: r.try_get("spectra_path")?,
            })
        })
        .collect()
}

/// The columns of a record and its job's state (`records r JOIN jobs j`), as a literal for
/// `concat!`: [`record_from_row`] reads them.
macro_rules! record_columns {
    () => {
        "r.id, r.asset, r.job_id, j.state, r.measured_at, r.label, r.baseline, r.upload_bytes, r.created_at, r.upload_purged_at"
    };
}

/// A record (without its channels) from a row of its columns (`record_columns!`).
fn record_from_row(r: &SqliteRow) -> Result<RecordRow, StoreError> {
    Ok(RecordRow {
        id: r.try_get("id")?,
        asset: r.try_get("asset")?,
        job_id: r.try_get("job_id")?,
        job_state: r.try_get("state")?,
        measured_at: r.try_get("measured_at")?,
        label: r.try_get("label")?,
        baseline: r.try_get::<i64, _>("baseline")? != 0,
        upload_bytes: r.try_get("upload_bytes")?,
        created_at: r.try_get("created_at")?,
        upload_purged_at: r.try_get("upload_purged_at")?,
        channels: Vec::new(),
    })
}

/// [`list_records`]' statement in one direction (`>` and no suffix oldest first, `<` and
/// ` DESC` newest first): the page of records (?1 the asset, past the cursor ?2 time and ?3
/// id, at most ?4), then their channels. Both walk the (asset, measured_at, id) index.
macro_rules! list_records {
    ($past:literal, $order:literal) => {
        concat!(
            "WITH page AS (SELECT ",
            record_columns!(),
            " FROM records r JOIN jobs j ON j.id = r.job_id WHERE r.asset = ?1 AND (r.measured_at ",
            $past,
            " ?2 OR (r.measured_at = ?2 AND r.id ",
            $past,
            " ?3)) ORDER BY r.measured_at",
            $order,
            ", r.id",
            $order,
            " LIMIT ?4) SELECT page.*, c.channel, c.position, c.indicators, c.residual_m2, c.residual_m4, c.residual_n, c.spectra_path FROM page LEFT JOIN record_channels c INDEXED BY record_channels_summary ON c.record_id = page.id ORDER BY page.measured_at",
            $order,
            ", page.id",
            $order,
            ", c.position"
        )
    };
}

/// [`list_records`], oldest first.
const LIST_RECORDS_OLDEST: &str = list_records!(">", "");

/// [`list_records`], newest first.
const LIST_RECORDS_NEWEST: &str = list_records!("<", " DESC");

/// Records of an asset in measurement order (oldest first, or newest first with
/// [`RecordOrder::Newest`]), past the cursor (measurement time and record id) in that
/// order, at most `limit`, with their channels but not the channels' reports (a
/// listing shows none: each is a few kilobytes of JSON to read and parse), which are
/// `null`. One query for the page and its channels, not one per record.
pub(super) async fn list_records(
    db: &Pools,
    asset: &str,
    after: Option<(i64, String)>,
    limit: i64,
    order: RecordOrder,
) -> Result<Vec<RecordRow>, StoreError> {
    // Without a cursor the bound is past every stored time (ids compare after it only on equal times).
    let (sql, start) = match order {
        RecordOrder::Oldest => (LIST_RECORDS_OLDEST, (i64::MIN, String::new())),
        RecordOrder::Newest => (LIST_RECORDS_NEWEST, (i64::MAX, "\u{10FFFF}".to_string())),
    };
    let (t, id) = after.unwrap_or(start);
    let rows = sqlx::query(sql)
        .bind(asset)
        .bind(t)
        .bind(id)
        .bind(limit)
        .fetch_all(&mut *db.read().await?)
        .await?;
    let mut out: Vec<RecordRow> = Vec::with_capacity(rows.len());
    for r in &rows {
        let rid: &str = r.try_get("id")?;
        if out.last().is_none_or(|last| last.id != rid) {
            out.push(record_from_row(r)?);
        }
        let Some(channel) = r.try_get::<Option<String>, _>("channel")? else {
            continue;
        };
        let indicators: &str = r.try_get("indicators")?;
        let rec = out.last_mut().expect("pushed above");
        rec.channels.push(ChannelRow {
            record_id: rec.id.clone(),
            channel,
            position: r.try_get("position")?,
            indicators: serde_json::from_str(indicators)?,
            residual_m2: r.try_get("residual_m2")?,
            residual_m4: r.try_get("residual_m4")?,
            residual_n: r.try_get("residual_n")?,
            report: serde_json::Value::Null,
            spectra_path: r.try_get("spectra_path")?,
        });
    }
    Ok(out)
}

/// [`get_record`]: ?1 the asset, ?2 the record.
const GET_RECORD: &str = concat!(
    "SELECT ",
    record_columns!(),
    " FROM records r JOIN jobs j ON j.id = r.job_id WHERE r.asset = ?1 AND r.id = ?2"
);

/// One record with its channels.
pub(super) async fn get_record(
    db: &Pools,
    asset: &str,
    id: &str,
) -> Result<Option<RecordRow>, StoreError> {
    let row = sqlx::query(GET_RECORD)
        .bind(asset)
        .bind(id)
        .fetch_optional(&mut *db.read().await?)
        .await?;
    match row {
        None => Ok(None),
        Some(r) => {
            let mut rec = record_from_row(&r)?;
            rec.channels = channels_of(db, &rec.id).await?;
            Ok(Some(rec))
        }
    }
}

/// [`set_baseline`]: ?1 the flag, ?2 the asset, ?3 the record.
const SET_BASELINE: &str = "UPDATE records SET baseline = ?1 WHERE asset = ?2 AND id = ?3";

/// Sets the baseline flag; false when there is no such record.
pub(super) async fn set_baseline(
    db: &Pools,
    asset: &str,
    id: &str,
    baseline: bool,
) -> Result<bool, StoreError> {
    let done = sqlx::query(SET_BASELINE)
        .bind(baseline)
        .bind(asset)
        .bind(id)
        .execute(db.writer())
        .await?;
    Ok(done.rows_affected() == 1)
}

/// [`delete_record`], first: the record's job and files (?1 the asset, ?2 the record).
const RECORD_FILES: &str =
    "SELECT job_id, upload_path, encoder_path FROM records WHERE asset = ?1 AND id = ?2";

/// The spectra files of a record's channels (?1 the record): the files
/// [`delete_record`] removes, and the references `files::spectra_is_live` checks.
pub(super) const SPECTRA_OF_RECORD: &str =
    "SELECT spectra_path FROM record_channels WHERE record_id = ?1";

/// [`delete_record`]: the record (its channels go by cascade).
const DELETE_RECORD: &str = "DELETE FROM records WHERE id = ?1";

/// [`delete_record`]: its job's result.
const DELETE_RESULT: &str = "DELETE FROM job_results WHERE job_id = ?1";

/// [`delete_record`], last: its job, if unfinished, is cancelled (a queued one at once, a
/// running one by request). ?1 now, ?2 the job.
const CANCEL_RECORD_JOB: &str = "UPDATE jobs SET state = CASE WHEN state = 'queued' THEN 'cancelled' ELSE state END, cancel_requested = 1, finished_at = CASE WHEN state = 'queued' THEN ?1 ELSE finished_at END, updated_at = ?1 WHERE id = ?2 AND state IN ('queued', 'running')";

/// Deletes a record (and its channels) and cancels its job if it has not finished.
/// Returns the files to remove, or None when there is no such record.
pub(super) async fn delete_record(
    db: &Pools,
    asset: &str,
    id: &str,
) -> Result<Option<Vec<String>>, StoreError> {
    let now = now_ms();
    let mut tx = db.writer().begin_with("BEGIN IMMEDIATE").await?;
    let row = sqlx::query(RECORD_FILES)
        .bind(asset)
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?;
    let Some(row) = row else {
        tx.rollback().await?;
        return Ok(None);
    };
    let job_id: String = row.try_get("job_id")?;
    let mut files: Vec<String> = vec![row.try_get("upload_path")?];
    if let Some(e) = row.try_get::<Option<String>, _>("encoder_path")? {
        files.push(e);
    }
    let spectra: Vec<Option<String>> = sqlx::query_scalar(SPECTRA_OF_RECORD)
        .bind(id)
        .fetch_all(&mut *tx)
        .await?;
    files.extend(spectra.into_iter().flatten());
    sqlx::query(DELETE_RECORD)
        .bind(id)
        .execute(&mut *tx)
        .await?;
    // The record's result goes with it (the job stays, a trace that it ran).
    sqlx::query(DELETE_RESULT)
        .bind(&job_id)
        .execute(&mut *tx)
        .await?;
    sqlx::query(CANCEL_RECORD_JOB)
        .bind(now)
        .bind(&job_id)
        .execute(&mut *tx)
        .await?;
    tx.commit().await?;
    Ok(Some(files))
}

/// The points of one channel of an asset (?1 the asset, ?2 the channel), from the records'
/// and channels' indexes, as a literal for `concat!`: [`history_point`] reads them.
macro_rules! history_points {
    () => {
        "SELECT r.id, r.measured_at, r.label, r.baseline, c.indicators, c.residual_m2, c.residual_m4, c.residual_n FROM records r INDEXED BY records_history JOIN record_channels c INDEXED BY record_channels_summary ON c.record_id = r.id WHERE r.asset = ?1 AND c.channel = ?2"
    };
}

/// [`history`]: every point, in measurement order.
const HISTORY: &str = concat!(history_points!(), " ORDER BY r.measured_at, r.id");

/// The analysed history of one channel of an asset, in measurement order: reads the
/// records' and channels' indexes only (migration 0004), not the channels' reports.
pub(super) async fn history(
    db: &Pools,
    asset: &str,
    channel: &str,
) -> Result<Vec<HistoryPoint>, StoreError> {
    let rows = sqlx::query(HISTORY)
        .bind(asset)
        .bind(channel)
        .fetch_all(&mut *db.read().await?)
        .await?;
    rows.iter().map(history_point).collect()
}

/// [`latest_point`]: the last point, from the end of the index.
const LATEST_POINT: &str = concat!(
    history_points!(),
    " ORDER BY r.measured_at DESC, r.id DESC LIMIT 1"
);

/// The latest analysed record of one channel of an asset (the last point of
/// [`history`]), read from the end of the history index.
pub(super) async fn latest_point(
    db: &Pools,
    asset: &str,
    channel: &str,
) -> Result<Option<HistoryPoint>, StoreError> {
    let row = sqlx::query(LATEST_POINT)
        .bind(asset)
        .bind(channel)
        .fetch_optional(&mut *db.read().await?)
        .await?;
    row.as_ref().map(history_point).transpose()
}

/// The channels of an asset's records, by their first measurement.
const ASSET_CHANNELS: &str = "SELECT c.channel FROM record_channels c JOIN records r ON r.id = c.record_id WHERE r.asset = ?1 GROUP BY c.channel ORDER BY MIN(r.measured_at)";

/// Channels analysed for an asset, in first-seen order.
pub(super) async fn asset_channels(db: &Pools, asset: &str) -> Result<Vec<String>, StoreError> {
    Ok(sqlx::query_scalar(ASSET_CHANNELS)
        .bind(asset)
        .fetch_all(&mut *db.read().await?)
        .await?)
}

/// A history point from a row of [`history`]'s or [`latest_point`]'s query.
fn history_point(r: &SqliteRow) -> Result<HistoryPoint, StoreError> {
    let ind: String = r.try_get("indicators")?;
    Ok(HistoryPoint {
        record_id: r.try_get("id")?,
        measured_at: r.try_get("measured_at")?,
        label: r.try_get("label")?,
        baseline: r.try_get::<i64, _>("baseline")? != 0,
        indicators: stored_indicators(&ind)?,
        residual_m2: r.try_get("residual_m2")?,
        residual_m4: r.try_get("residual_m4")?,
        residual_n: r.try_get("residual_n")?,
    })
}
