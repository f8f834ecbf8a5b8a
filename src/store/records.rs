//! Assets, records (one upload = one measurement of an asset), their per-channel results,
//! and idempotent submission of a job with its record.

use sqlx::Row;

use super::jobs::{get_job_in, insert_job_tx, JobRow, NewJob};
use super::{now_ms, Store, StoreError};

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
    /// Indicators (JSON object).
    pub indicators: serde_json::Value,
    /// Residual variance.
    pub residual_m2: f64,
    /// Residual fourth moment.
    pub residual_m4: f64,
    /// Residual length.
    pub residual_n: i64,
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

impl Store {
    /// Submits a job, optionally with its record, under an optional Idempotency-Key, in one
    /// transaction (group-committed with other writes, see [`super::batch`]).
    pub async fn submit(
        &self,
        job: &NewJob,
        record: Option<&NewRecord>,
        key: Option<&IdempotencyKey>,
    ) -> Result<SubmitOutcome, StoreError> {
        self.batch(|reply| super::batch::Op::Submit {
            job: Box::new(job.clone()),
            record: record.cloned().map(Box::new),
            key: key.cloned(),
            reply,
        })
        .await
    }

    /// Assets with their record counts, by name.
    pub async fn list_assets(&self) -> Result<Vec<AssetRow>, StoreError> {
        let rows = sqlx::query(
            "SELECT a.name, a.created_at, COUNT(r.id) AS n, COALESCE(SUM(r.baseline), 0) AS nb, MAX(r.measured_at) AS last FROM assets a LEFT JOIN records r ON r.asset = a.name GROUP BY a.name ORDER BY a.name",
        )
        .fetch_all(self.reader())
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

    /// Whether the asset exists.
    pub async fn asset_exists(&self, asset: &str) -> Result<bool, StoreError> {
        let n: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM assets WHERE name = ?1")
            .bind(asset)
            .fetch_one(self.reader())
            .await?;
        Ok(n > 0)
    }

    async fn channels_of(&self, record_id: &str) -> Result<Vec<ChannelRow>, StoreError> {
        let rows = sqlx::query(
            "SELECT record_id, channel, position, indicators, residual_m2, residual_m4, residual_n, report, spectra_path FROM record_channels WHERE record_id = ?1 ORDER BY position",
        )
        .bind(record_id)
        .fetch_all(self.reader())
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

    fn record_from_row(r: &sqlx::sqlite::SqliteRow) -> Result<RecordRow, StoreError> {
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
            channels: Vec::new(),
        })
    }

    /// Records of an asset in measurement order, after the cursor (record id), at most
    /// `limit`, with their channels.
    pub async fn list_records(
        &self,
        asset: &str,
        after: Option<(i64, String)>,
        limit: i64,
    ) -> Result<Vec<RecordRow>, StoreError> {
        let (t, id) = after.unwrap_or((i64::MIN, String::new()));
        let rows = sqlx::query(
            "SELECT r.id, r.asset, r.job_id, j.state, r.measured_at, r.label, r.baseline, r.upload_bytes, r.created_at FROM records r JOIN jobs j ON j.id = r.job_id WHERE r.asset = ?1 AND (r.measured_at > ?2 OR (r.measured_at = ?2 AND r.id > ?3)) ORDER BY r.measured_at, r.id LIMIT ?4",
        )
        .bind(asset)
        .bind(t)
        .bind(id)
        .bind(limit)
        .fetch_all(self.reader())
        .await?;
        let mut out = Vec::with_capacity(rows.len());
        for r in &rows {
            let mut rec = Self::record_from_row(r)?;
            rec.channels = self.channels_of(&rec.id).await?;
            out.push(rec);
        }
        Ok(out)
    }

    /// One record with its channels.
    pub async fn get_record(&self, asset: &str, id: &str) -> Result<Option<RecordRow>, StoreError> {
        let row = sqlx::query(
            "SELECT r.id, r.asset, r.job_id, j.state, r.measured_at, r.label, r.baseline, r.upload_bytes, r.created_at FROM records r JOIN jobs j ON j.id = r.job_id WHERE r.asset = ?1 AND r.id = ?2",
        )
        .bind(asset)
        .bind(id)
        .fetch_optional(self.reader())
        .await?;
        match row {
            None => Ok(None),
            Some(r) => {
                let mut rec = Self::record_from_row(&r)?;
                rec.channels = self.channels_of(&rec.id).await?;
                Ok(Some(rec))
            }
        }
    }

    /// Sets the baseline flag; false when there is no such record.
    pub async fn set_baseline(
        &self,
        asset: &str,
        id: &str,
        baseline: bool,
    ) -> Result<bool, StoreError> {
        let done = sqlx::query("UPDATE records SET baseline = ?1 WHERE asset = ?2 AND id = ?3")
            .bind(baseline)
            .bind(asset)
            .bind(id)
            .execute(self.writer())
            .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Deletes a record (and its channels) and cancels its job if it has not finished.
    /// Returns the files to remove, or None when there is no such record.
    pub async fn delete_record(
        &self,
        asset: &str,
        id: &str,
    ) -> Result<Option<Vec<String>>, StoreError> {
        let now = now_ms();
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        let row = sqlx::query(
            "SELECT job_id, upload_path, encoder_path FROM records WHERE asset = ?1 AND id = ?2",
        )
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
        let spectra: Vec<Option<String>> =
            sqlx::query_scalar("SELECT spectra_path FROM record_channels WHERE record_id = ?1")
                .bind(id)
                .fetch_all(&mut *tx)
                .await?;
        files.extend(spectra.into_iter().flatten());
        sqlx::query("DELETE FROM records WHERE id = ?1")
            .bind(id)
            .execute(&mut *tx)
            .await?;
        sqlx::query("UPDATE jobs SET state = CASE WHEN state = 'queued' THEN 'cancelled' ELSE state END, cancel_requested = 1, finished_at = CASE WHEN state = 'queued' THEN ?1 ELSE finished_at END, updated_at = ?1 WHERE id = ?2 AND state IN ('queued', 'running')")
            .bind(now)
            .bind(&job_id)
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Some(files))
    }

    /// The analysed history of one channel of an asset, in measurement order.
    pub async fn history(
        &self,
        asset: &str,
        channel: &str,
    ) -> Result<Vec<HistoryPoint>, StoreError> {
        let rows = sqlx::query(
            "SELECT r.id, r.measured_at, r.label, r.baseline, c.indicators, c.residual_m2, c.residual_m4, c.residual_n FROM records r JOIN record_channels c ON c.record_id = r.id WHERE r.asset = ?1 AND c.channel = ?2 ORDER BY r.measured_at, r.id",
        )
        .bind(asset)
        .bind(channel)
        .fetch_all(self.reader())
        .await?;
        rows.iter()
            .map(|r| {
                let ind: String = r.try_get("indicators")?;
                Ok(HistoryPoint {
                    record_id: r.try_get("id")?,
                    measured_at: r.try_get("measured_at")?,
                    label: r.try_get("label")?,
                    baseline: r.try_get::<i64, _>("baseline")? != 0,
                    indicators: serde_json::from_str(&ind)?,
                    residual_m2: r.try_get("residual_m2")?,
                    residual_m4: r.try_get("residual_m4")?,
                    residual_n: r.try_get("residual_n")?,
                })
            })
            .collect()
    }

    /// Channels analysed for an asset, in first-seen order.
    pub async fn asset_channels(&self, asset: &str) -> Result<Vec<String>, StoreError> {
        Ok(sqlx::query_scalar(
            "SELECT c.channel FROM record_channels c JOIN records r ON r.id = c.record_id WHERE r.asset = ?1 GROUP BY c.channel ORDER BY MIN(r.measured_at)",
        )
        .bind(asset)
        .fetch_all(self.reader())
        .await?)
    }

    /// Measurement time and baseline flag of a record (for finishing its analysis).
    pub async fn record_of_job_by_record(
        &self,
        record_id: &str,
    ) -> Result<Option<(i64, bool)>, StoreError> {
        let row = sqlx::query("SELECT measured_at, baseline FROM records WHERE id = ?1")
            .bind(record_id)
            .fetch_optional(self.reader())
            .await?;
        Ok(match row {
            Some(r) => Some((
                r.try_get("measured_at")?,
                r.try_get::<i64, _>("baseline")? != 0,
            )),
            None => None,
        })
    }
}

/// The submission inside a write transaction.
pub(crate) async fn submit_in(
    conn: &mut sqlx::SqliteConnection,
    job: &NewJob,
    record: Option<&NewRecord>,
    key: Option<&IdempotencyKey>,
) -> Result<SubmitOutcome, StoreError> {
    let now = now_ms();
    if let Some(k) = key {
        let seen = sqlx::query(
            "SELECT fingerprint, job_id FROM idempotency_keys WHERE key = ?1 AND route = ?2",
        )
        .bind(&k.key)
        .bind(&k.route)
        .fetch_optional(&mut *conn)
        .await?;
        if let Some(seen) = seen {
            let fingerprint: String = seen.try_get("fingerprint")?;
            let job_id: String = seen.try_get("job_id")?;
            if fingerprint != k.fingerprint {
                return Ok(SubmitOutcome::KeyConflict);
            }
            let job = get_job_in(&mut *conn, &job_id)
                .await?
                .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
            return Ok(SubmitOutcome::Replayed(job));
        }
    }
    insert_job_tx(&mut *conn, job, now).await?;
    if let Some(r) = record {
        sqlx::query("INSERT OR IGNORE INTO assets (name, created_at) VALUES (?1, ?2)")
            .bind(&r.asset)
            .bind(now)
            .execute(&mut *conn)
            .await?;
        sqlx::query(
            "INSERT INTO records (id, asset, job_id, measured_at, label, baseline, upload_path, upload_bytes, encoder_path, created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
        )
        .bind(&r.id)
        .bind(&r.asset)
        .bind(&job.id)
        .bind(r.measured_at)
        .bind(&r.label)
        .bind(r.baseline)
        .bind(&r.upload_path)
        .bind(r.upload_bytes)
        .bind(&r.encoder_path)
        .bind(now)
        .execute(&mut *conn)
        .await?;
    }
    if let Some(k) = key {
        sqlx::query("INSERT INTO idempotency_keys (key, route, fingerprint, job_id, created_at) VALUES (?1, ?2, ?3, ?4, ?5)")
            .bind(&k.key)
            .bind(&k.route)
            .bind(&k.fingerprint)
            .bind(&job.id)
            .bind(now)
            .execute(&mut *conn)
            .await?;
    }
    let row = get_job_in(&mut *conn, &job.id)
        .await?
        .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    Ok(SubmitOutcome::Created(row))
}
