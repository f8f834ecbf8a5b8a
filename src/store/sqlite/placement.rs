//! Where a record being finished stands in its asset's stored history, aggregated by SQLite
//! from indexes only.

use sqlx::Row;

use super::pools::Pools;
use crate::store::error::StoreError;
use crate::store::records::{BaselineRow, ChannelPlacement, Placement};

/// [`placement`]: ?1 the asset, ?2 the record, ?3 the channel. Part 0 is the record itself,
/// part 1 the variance prefix before it, parts 2 the baseline records with their prefixes.
const PLACEMENT: &str =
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
 ORDER BY part";

/// Where a record being finished stands in one channel of its asset's stored history,
/// in one query (`EvaluatedRecord::place` does the rest): the variance prefix of the
/// records before it, and the baseline records with their own prefixes (window sums
/// over the records up to the last baseline). Only indexes are scanned
/// (migration 0002), so the cost is a fraction of a microsecond per stored record
/// instead of reading and parsing each one. The order is (measured_at, id), as in
/// [`super::records::history`]. None when the record was deleted.
pub(super) async fn placement(
    db: &Pools,
    asset: &str,
    record_id: &str,
    channel: &str,
) -> Result<Option<Placement>, StoreError> {
    let rows = sqlx::query(PLACEMENT)
        .bind(asset)
        .bind(record_id)
        .bind(channel)
        .fetch_all(&mut *db.read().await?)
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
