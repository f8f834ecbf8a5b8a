//! Where a record being finished stands in its asset's stored history, aggregated by
//! PostgreSQL in one query.

use sqlx::postgres::PgPool;
use sqlx::Row;

use crate::store::error::StoreError;
use crate::store::records::{BaselineRow, ChannelPlacement, Placement};

/// [`placement`]: $1 the asset, $2 the record, $3 the channel. Part 0 is the record itself,
/// part 1 the variance prefix before it, parts 2 the baseline records with their prefixes,
/// in (measured_at, id) order. The NULLs are typed: PostgreSQL resolves a `UNION`'s column
/// types branch by branch.
const PLACEMENT: &str =
    "WITH me AS (SELECT measured_at AS t, baseline AS b FROM records WHERE id = $2),
 last AS (
   SELECT measured_at AS t, id FROM records
   WHERE asset = $1 AND baseline AND id <> $2
   ORDER BY measured_at DESC, id DESC LIMIT 1),
 h AS (
   SELECT r.id, r.measured_at, r.baseline,
          COUNT(*) OVER w AS k, SUM(c.residual_m2) OVER w AS s
   FROM last, records r
   JOIN record_channels c ON c.record_id = r.id AND c.channel = $3
   WHERE r.asset = $1 AND r.id <> $2 AND (r.measured_at, r.id) <= (last.t, last.id)
   WINDOW w AS (ORDER BY r.measured_at, r.id ROWS UNBOUNDED PRECEDING))
 SELECT 0::bigint AS part, me.t AS t, me.b AS b, NULL::bigint AS k,
        NULL::double precision AS s, NULL::text AS indicators, NULL::double precision AS m2,
        NULL::double precision AS m4, NULL::bigint AS n, NULL::boolean AS after,
        NULL::bigint AS ot, NULL::text AS oid
   FROM me
 UNION ALL
 SELECT 1, NULL, NULL, COUNT(*), COALESCE(SUM(c.residual_m2), 0), NULL, NULL, NULL, NULL,
        NULL, NULL, NULL
   FROM me, records r
   JOIN record_channels c ON c.record_id = r.id AND c.channel = $3
   WHERE r.asset = $1 AND r.id <> $2 AND (r.measured_at, r.id) < (me.t, $2)
 UNION ALL
 SELECT 2, NULL, NULL, h.k, h.s, c.indicators, c.residual_m2, c.residual_m4,
        c.residual_n, (h.measured_at, h.id) > (me.t, $2), h.measured_at, h.id
   FROM me, h JOIN record_channels c ON c.record_id = h.id AND c.channel = $3
   WHERE h.baseline
 ORDER BY part, ot, oid";

/// Where a record being finished stands in one channel of its asset's stored history, in
/// one query (`EvaluatedRecord::place` does the rest): the variance prefix of the records
/// before it, and the baseline records with their own prefixes (window sums over the
/// records up to the last baseline). The order is (measured_at, id), as in
/// [`super::records::history`]. None when the record was deleted.
pub(super) async fn placement(
    pool: &PgPool,
    asset: &str,
    record_id: &str,
    channel: &str,
) -> Result<Option<Placement>, StoreError> {
    let rows = sqlx::query(PLACEMENT)
        .bind(asset)
        .bind(record_id)
        .bind(channel)
        .fetch_all(pool)
        .await?;
    let mut placement: Option<Placement> = None;
    for r in &rows {
        let part: i64 = r.try_get("part")?;
        if part == 0 {
            placement = Some(Placement {
                measured_at: r.try_get("t")?,
                baseline: r.try_get("b")?,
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
                after: r.try_get("after")?,
            });
        }
    }
    Ok(placement)
}
