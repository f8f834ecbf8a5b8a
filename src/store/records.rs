//! Assets, records (one upload = one measurement of an asset), their per-channel results,
//! and the two writes of a job together with its record: idempotent submission, and the
//! completion that stores the record's channels with the job's result.

use sqlx::Row;

use super::jobs::{get_job_in, job_from_row, Completion, JobRow, NewJob};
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
    /// Indicators (JSON object).
    pub indicators: serde_json::Value,
    /// Residual variance.
    pub residual_m2: f64,
    /// Residual fourth moment.
    pub residual_m4: f64,
    /// Residual length.
    pub residual_n: i64,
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

impl Store {
    /// Assets with their record counts, by name.
    pub async fn list_assets(&self) -> Result<Vec<AssetRow>, StoreError> {
        let rows = sqlx::query(
            "SELECT a.name, a.created_at, COUNT(r.id) AS n, COALESCE(SUM(r.baseline), 0) AS nb, MAX(r.measured_at) AS last FROM assets a LEFT JOIN records r ON r.asset = a.name GROUP BY a.name ORDER BY a.name",
        )
        .fetch_all(&mut *self.read().await?)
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
            .fetch_one(&mut *self.read().await?)
            .await?;
        Ok(n > 0)
    }

    async fn channels_of(&self, record_id: &str) -> Result<Vec<ChannelRow>, StoreError> {
        let rows = sqlx::query(
            "SELECT record_id, channel, position, indicators, residual_m2, residual_m4, residual_n, report, spectra_path FROM record_channels WHERE record_id = ?1 ORDER BY position",
        )
        .bind(record_id)
        .fetch_all(&mut *self.read().await?)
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
            upload_purged_at: r.try_get("upload_purged_at")?,
            channels: Vec::new(),
        })
    }

    /// Records of an asset in measurement order (oldest first, or newest first with
    /// [`RecordOrder::Newest`]), past the cursor (measurement time and record id) in that
    /// order, at most `limit`, with their channels but not the channels' reports (a
    /// listing shows none: each is a few kilobytes of JSON to read and parse), which are
    /// `null`. One query for the page and its channels, not one per record.
    pub async fn list_records(
        &self,
        asset: &str,
        after: Option<(i64, String)>,
        limit: i64,
        order: RecordOrder,
    ) -> Result<Vec<RecordRow>, StoreError> {
        // Both directions walk the (asset, measured_at, id) index; without a cursor the
        // bound is past every stored time (ids compare after it only on equal times).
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
            .fetch_all(&mut *self.read().await?)
            .await?;
        let mut out: Vec<RecordRow> = Vec::with_capacity(rows.len());
        for r in &rows {
            let rid: &str = r.try_get("id")?;
            if out.last().is_none_or(|last| last.id != rid) {
                out.push(Self::record_from_row(r)?);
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

    /// One record with its channels.
    pub async fn get_record(&self, asset: &str, id: &str) -> Result<Option<RecordRow>, StoreError> {
        let row = sqlx::query(
            "SELECT r.id, r.asset, r.job_id, j.state, r.measured_at, r.label, r.baseline, r.upload_bytes, r.created_at, r.upload_purged_at FROM records r JOIN jobs j ON j.id = r.job_id WHERE r.asset = ?1 AND r.id = ?2",
        )
        .bind(asset)
        .bind(id)
        .fetch_optional(&mut *self.read().await?)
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
        // The record's result goes with it (the job stays, a trace that it ran).
        sqlx::query("DELETE FROM job_results WHERE job_id = ?1")
            .bind(&job_id)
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

    /// The analysed history of one channel of an asset, in measurement order: reads the
    /// records' and channels' indexes only (migration 0004), not the channels' reports.
    pub async fn history(
        &self,
        asset: &str,
        channel: &str,
    ) -> Result<Vec<HistoryPoint>, StoreError> {
        let rows = sqlx::query(
            "SELECT r.id, r.measured_at, r.label, r.baseline, c.indicators, c.residual_m2, c.residual_m4, c.residual_n FROM records r INDEXED BY records_history JOIN record_channels c INDEXED BY record_channels_summary ON c.record_id = r.id WHERE r.asset = ?1 AND c.channel = ?2 ORDER BY r.measured_at, r.id",
        )
        .bind(asset)
        .bind(channel)
        .fetch_all(&mut *self.read().await?)
        .await?;
        rows.iter().map(history_point).collect()
    }

    /// The latest analysed record of one channel of an asset (the last point of
    /// [`Store::history`]), read from the end of the history index.
    pub async fn latest_point(
        &self,
        asset: &str,
        channel: &str,
    ) -> Result<Option<HistoryPoint>, StoreError> {
        let row = sqlx::query(
            "SELECT r.id, r.measured_at, r.label, r.baseline, c.indicators, c.residual_m2, c.residual_m4, c.residual_n FROM records r INDEXED BY records_history JOIN record_channels c INDEXED BY record_channels_summary ON c.record_id = r.id WHERE r.asset = ?1 AND c.channel = ?2 ORDER BY r.measured_at DESC, r.id DESC LIMIT 1",
        )
        .bind(asset)
        .bind(channel)
        .fetch_optional(&mut *self.read().await?)
        .await?;
        row.as_ref().map(history_point).transpose()
    }

    /// Channels analysed for an asset, in first-seen order.
    pub async fn asset_channels(&self, asset: &str) -> Result<Vec<String>, StoreError> {
        Ok(sqlx::query_scalar(
            "SELECT c.channel FROM record_channels c JOIN records r ON r.id = c.record_id WHERE r.asset = ?1 GROUP BY c.channel ORDER BY MIN(r.measured_at)",
        )
        .bind(asset)
        .fetch_all(&mut *self.read().await?)
        .await?)
    }

    /// Where a record being finished stands in one channel of its asset's stored history,
    /// in one query (`EvaluatedRecord::place` does the rest): the variance prefix of the
    /// records before it, and the baseline records with their own prefixes (window sums
    /// over the records up to the last baseline). Only indexes are scanned
    /// (migration 0002), so the cost is a fraction of a microsecond per stored record
    /// instead of reading and parsing each one. The order is (measured_at, id), as in
    /// [`Store::history`]. None when the record was deleted.
    pub async fn placement(
        &self,
        asset: &str,
        record_id: &str,
        channel: &str,
    ) -> Result<Option<Placement>, StoreError> {
        let rows = sqlx::query(
            "WITH me AS (SELECT measured_at AS t, baseline AS b FROM records WHERE id = ?2),
             last AS (
               SELECT measured_at AS t, id FROM records INDEXED BY records_baselines
               WHERE asset = ?1 AND baseline = 1 AND id <> ?2
               ORDER BY measured_at DESC, id DESC LIMIT 1),
             h AS (
               SELECT r.id, r.measured_at, r.baseline,
                      COUNT(*) OVER w AS k, TOTAL(c.residual_m2) OVER w AS s
               FROM last, records r INDEXED BY records_history
               JOIN record_channels c INDEXED BY record_channels_variance
                 ON c.record_id = r.id AND c.channel = ?3
               WHERE r.asset = ?1 AND r.id <> ?2 AND (r.measured_at, r.id) <= (last.t, last.id)
               WINDOW w AS (ORDER BY r.measured_at, r.id ROWS UNBOUNDED PRECEDING))
             SELECT 0 AS part, me.t AS t, me.b AS b, NULL AS k, NULL AS s, NULL AS indicators,
                    NULL AS m2, NULL AS m4, NULL AS n, NULL AS after
               FROM me
             UNION ALL
             SELECT 1, NULL, NULL, COUNT(*), TOTAL(c.residual_m2), NULL, NULL, NULL, NULL, NULL
               FROM me, records r INDEXED BY records_history
               JOIN record_channels c INDEXED BY record_channels_variance
                 ON c.record_id = r.id AND c.channel = ?3
               WHERE r.asset = ?1 AND r.id <> ?2 AND (r.measured_at, r.id) < (me.t, ?2)
             UNION ALL
             SELECT 2, NULL, NULL, h.k, h.s, c.indicators, c.residual_m2, c.residual_m4,
                    c.residual_n, (h.measured_at, h.id) > (me.t, ?2)
               FROM me, h JOIN record_channels c ON c.record_id = h.id AND c.channel = ?3
               WHERE h.baseline = 1
             ORDER BY part",
        )
        .bind(asset)
        .bind(record_id)
        .bind(channel)
        .fetch_all(&mut *self.read().await?)
        .await?;
        let mut placement: Option<Placement> = None;
        for r in &rows {
            let part: i64 = r.try_get("part")?;
            if part == 0 {
                placement = Some(Placement {
                    measured_at: r.try_get("t")?,
                    baseline: r.try_get::<i64, _>("b")? != 0,
                    channel: ChannelPlacement::default(),
                });
                continue;
            }
            // No part 0: the record is gone (the aggregate still answers one row).
            let Some(p) = placement.as_mut() else {
                break;
            };
            let c = &mut p.channel;
            if part == 1 {
                c.before_count = r.try_get("k")?;
                c.before_sum_m2 = r.try_get("s")?;
            } else {
                c.baselines.push(BaselineRow {
                    indicators: r.try_get("indicators")?,
                    residual_m2: r.try_get("m2")?,
                    residual_m4: r.try_get("m4")?,
                    residual_n: r.try_get("n")?,
                    prefix_count: r.try_get("k")?,
                    prefix_sum_m2: r.try_get("s")?,
                    after: r.try_get::<i64, _>("after")? != 0,
                });
            }
        }
        Ok(placement)
    }
}

/// The submission inside a write transaction. After the Idempotency-Key lookup (when there
/// is a key), one round trip to the connection's thread: the job, its asset and record, the
/// key, each insert skipped when its part is absent (`WHERE ? IS NOT NULL`), and the job as
/// stored. Positional `?` parameters, because sqlx numbers the arguments of a
/// multi-statement query across its statements in order.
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
    let record_id = record.map(|r| r.id.as_str());
    let row = sqlx::query(concat!(
        "INSERT INTO jobs (id, kind, lane, state, priority, asset, input, max_attempts, run_at, created_at, updated_at) VALUES (?, ?, ?, 'queued', ?, ?, ?, ?, ?, ?, ?);\n",
        "INSERT OR IGNORE INTO assets (name, created_at) SELECT ?, ? WHERE ? IS NOT NULL;\n",
        "INSERT INTO records (id, asset, job_id, measured_at, label, baseline, upload_path, upload_bytes, encoder_path, created_at) SELECT ?, ?, ?, ?, ?, ?, ?, ?, ?, ? WHERE ? IS NOT NULL;\n",
        "INSERT INTO idempotency_keys (key, route, fingerprint, job_id, created_at) SELECT ?, ?, ?, ?, ? WHERE ? IS NOT NULL;\n",
        "SELECT ",
        job_columns!(),
        " FROM jobs WHERE id = ?"
    ))
    // The job.
    .bind(&job.id)
    .bind(&job.kind)
    .bind(job.lane)
    .bind(job.priority)
    .bind(&job.asset)
    .bind(job.input.to_string())
    .bind(job.max_attempts)
    .bind(now)
    .bind(now)
    .bind(now)
    // Its asset.
    .bind(record.map(|r| r.asset.as_str()))
    .bind(now)
    .bind(record_id)
    // Its record.
    .bind(record_id)
    .bind(record.map(|r| r.asset.as_str()))
    .bind(&job.id)
    .bind(record.map(|r| r.measured_at))
    .bind(record.and_then(|r| r.label.as_deref()))
    .bind(record.map(|r| r.baseline))
    .bind(record.map(|r| r.upload_path.as_str()))
    .bind(record.map(|r| r.upload_bytes))
    .bind(record.and_then(|r| r.encoder_path.as_deref()))
    .bind(now)
    .bind(record_id)
    // The Idempotency-Key.
    .bind(key.map(|k| k.key.as_str()))
    .bind(key.map(|k| k.route.as_str()))
    .bind(key.map(|k| k.fingerprint.as_str()))
    .bind(&job.id)
    .bind(now)
    .bind(key.map(|k| k.key.as_str()))
    // The job as stored.
    .bind(&job.id)
    .fetch_optional(&mut *conn)
    .await?
    .ok_or(StoreError::Db(sqlx::Error::RowNotFound))?;
    Ok(SubmitOutcome::Created(job_from_row(&row)?))
}

/// The completion inside a write transaction, in one round trip to the connection's thread:
/// the fenced cancellation of a job whose cancel was requested, then the fenced update to
/// `succeeded` (which no longer matches a cancelled job), then the result and the record
/// channels, each inserted only when the statement before it changed a row
/// (`changes() = 1`), so nothing is written when the fence fails, and no channel when the
/// record is gone. The changed-row total tells the outcomes apart: 0 lost, 1 cancelled, 2 or
/// more stored. Positional `?` parameters, because sqlx numbers the arguments of a
/// multi-statement query across its statements in order.
pub(crate) async fn complete_in(
    conn: &mut sqlx::SqliteConnection,
    id: &str,
    owner: &str,
    attempt: i64,
    result: &str,
    channels: &[ChannelRow],
) -> Result<Completion, StoreError> {
    const UPDATE: &str = "UPDATE jobs SET state = 'cancelled', finished_at = ?, lease_owner = NULL, lease_until = NULL, progress_message = 'cancelled; its result was discarded', updated_at = ? WHERE id = ? AND lease_owner = ? AND attempts = ? AND state = 'running' AND cancel_requested = 1;\nUPDATE jobs SET state = 'succeeded', progress = 1, progress_message = 'done', finished_at = ?, lease_owner = NULL, lease_until = NULL, error = NULL, updated_at = ? WHERE id = ? AND lease_owner = ? AND attempts = ? AND state = 'running';\nINSERT INTO job_results (job_id, result, created_at) SELECT ?, ?, ? WHERE changes() = 1;\n";
    const CHANNEL: &str = "INSERT INTO record_channels (record_id, channel, position, indicators, residual_m2, residual_m4, residual_n, report, spectra_path) SELECT ?, ?, ?, ?, ?, ?, ?, ?, ? WHERE changes() = 1 AND EXISTS (SELECT 1 FROM records WHERE id = ?);\n";
    let mut sql = String::with_capacity(UPDATE.len() + channels.len() * CHANNEL.len());
    sql.push_str(UPDATE);
    for _ in channels {
        sql.push_str(CHANNEL);
    }
    let now = now_ms();
    let mut q = sqlx::query(sqlx::AssertSqlSafe(sql))
        .bind(now)
        .bind(now)
        .bind(id)
        .bind(owner)
        .bind(attempt)
        .bind(now)
        .bind(now)
        .bind(id)
        .bind(owner)
        .bind(attempt)
        .bind(id)
        .bind(result)
        .bind(now);
    for c in channels {
        q = q
            .bind(&c.record_id)
            .bind(&c.channel)
            .bind(c.position)
            .bind(c.indicators.to_string())
            .bind(c.residual_m2)
            .bind(c.residual_m4)
            .bind(c.residual_n)
            .bind(c.report.to_string())
            .bind(&c.spectra_path)
            .bind(&c.record_id);
    }
    let done = q.execute(&mut *conn).await?;
    Ok(match done.rows_affected() {
        0 => Completion::LeaseLost,
        1 => Completion::Cancelled,
        // The update and the result row, plus the channels written.
        _ => Completion::Stored,
    })
}

/// A history point from a row of [`Store::history`]'s or [`Store::latest_point`]'s query.
fn history_point(r: &sqlx::sqlite::SqliteRow) -> Result<HistoryPoint, StoreError> {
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

/// [`Store::list_records`], oldest first: the page of records, then their channels.
const LIST_RECORDS_OLDEST: &str = "WITH page AS (
   SELECT r.id, r.asset, r.job_id, j.state, r.measured_at, r.label, r.baseline,
          r.upload_bytes, r.created_at, r.upload_purged_at
   FROM records r JOIN jobs j ON j.id = r.job_id
   WHERE r.asset = ?1 AND (r.measured_at > ?2 OR (r.measured_at = ?2 AND r.id > ?3))
   ORDER BY r.measured_at, r.id LIMIT ?4)
 SELECT page.*, c.channel, c.position, c.indicators, c.residual_m2, c.residual_m4,
        c.residual_n, c.spectra_path
 FROM page LEFT JOIN record_channels c INDEXED BY record_channels_summary
   ON c.record_id = page.id
 ORDER BY page.measured_at, page.id, c.position";

/// [`Store::list_records`], newest first.
const LIST_RECORDS_NEWEST: &str = "WITH page AS (
   SELECT r.id, r.asset, r.job_id, j.state, r.measured_at, r.label, r.baseline,
          r.upload_bytes, r.created_at, r.upload_purged_at
   FROM records r JOIN jobs j ON j.id = r.job_id
   WHERE r.asset = ?1 AND (r.measured_at < ?2 OR (r.measured_at = ?2 AND r.id < ?3))
   ORDER BY r.measured_at DESC, r.id DESC LIMIT ?4)
 SELECT page.*, c.channel, c.position, c.indicators, c.residual_m2, c.residual_m4,
        c.residual_n, c.spectra_path
 FROM page LEFT JOIN record_channels c INDEXED BY record_channels_summary
   ON c.record_id = page.id
 ORDER BY page.measured_at DESC, page.id DESC, c.position";
