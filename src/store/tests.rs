//! The store's semantics through its interface ([`Store`], i.e. [`Backend`]): submission
//! (its conditional inserts and the Idempotency-Key), the fence of every write of an
//! attempt's outcome, completion, cancellation, the rescue of expired leases, the queue's
//! reads, the aggregated placement of a record in its history, the records listing and the
//! data directory's references. Each body takes the store and runs twice, on SQLite (a
//! file in a temporary directory) and on PostgreSQL (a fresh database, `pg_test_db`):
//! [`on_both_backends!`] makes the two tests of each.

use serde_json::json;

use super::pg_test_db::PgTestDb;
use super::*;
use crate::analysis::trend::{evaluate, EvaluatedRecord, StoredBaseline, VariancePrefix};
use crate::jobs::asset_history::{evaluate_placed, history_entry, stored_baseline};

/// What must outlive a store under test: its SQLite file's directory, or its PostgreSQL
/// database (dropped with the guard).
enum Keep {
    Dir(#[allow(dead_code)] tempfile::TempDir),
    Pg(#[allow(dead_code)] PgTestDb),
}

/// A store on a SQLite file in a temporary directory.
async fn open_sqlite() -> (Keep, Store) {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(&dir.path().join("t.db"), Durability::Normal, 2)
        .await
        .unwrap();
    (Keep::Dir(dir), store)
}

/// A store on a fresh PostgreSQL database.
async fn open_postgres() -> (Keep, Store) {
    let db = PgTestDb::create().await;
    let store = Store::connect(&db.url(), Durability::Normal, 4)
        .await
        .unwrap();
    (Keep::Pg(db), store)
}

/// For each named body (`async fn name(store: Store)`), a test `sqlite::name` and a test
/// `postgres::name` that run it on a store of that backend, then close the store.
macro_rules! on_both_backends {
    ($($name:ident),* $(,)?) => {
        mod sqlite {
            $(
                #[tokio::test]
                async fn $name() {
                    let (_keep, store) = super::open_sqlite().await;
                    super::$name(store.clone()).await;
                    store.close().await;
                }
            )*
        }
        mod postgres {
            $(
                #[tokio::test]
                async fn $name() {
                    let (_keep, store) = super::open_postgres().await;
                    super::$name(store.clone()).await;
                    store.close().await;
                }
            )*
        }
    };
}

mod family;

on_both_backends!(
    submission_writes_job_record_asset_and_key_in_one_statement_run,
    completion_is_fenced_and_skips_the_channels_of_a_deleted_record,
    every_fenced_write_needs_the_lease_owner_and_the_attempt,
    placement_aggregates_what_evaluating_the_whole_history_gives,
    a_page_of_records_carries_each_records_channels_without_reports,
    claims_take_the_best_due_job_of_the_allowed_lanes,
    failures_retry_fail_or_cancel_and_expired_leases_are_rescued,
    cancelling_a_queued_job_ends_it_and_listings_filter_and_page,
    assets_records_and_the_files_they_reference,
);

fn job(id: &str, asset: Option<&str>) -> NewJob {
    NewJob {
        id: id.into(),
        kind: "analyze".into(),
        priority: 0,
        asset: asset.map(str::to_string),
        input: json!({ "n": id }),
        max_attempts: 3,
        lane: "short",
    }
}

fn record(id: &str, asset: &str, measured_at: i64, baseline: bool) -> NewRecord {
    NewRecord {
        id: id.into(),
        asset: asset.into(),
        measured_at,
        label: Some(format!("label {id}")),
        baseline,
        upload_path: format!("/nowhere/{id}.csv"),
        upload_bytes: 10,
        encoder_path: None,
    }
}

fn channel(record: &str, fm4: f64, m2: f64, m4: f64) -> ChannelRow {
    ChannelRow {
        record_id: record.into(),
        channel: "vib".into(),
        position: 0,
        indicators: json!({ "fm4": fm4, "kurtosis": fm4 + 0.5 }),
        residual_m2: m2,
        residual_m4: m4,
        residual_n: 100,
        report: json!({ "channel": "vib" }),
        spectra_path: None,
    }
}

/// Jobs in the store, of every state.
async fn jobs(store: &Store) -> i64 {
    let counts = store.count_by_state().await.unwrap();
    counts.iter().map(|(_, n)| n).sum()
}

/// Records of the asset.
async fn records(store: &Store, asset: &str) -> usize {
    store
        .list_records(asset, None, 1000, RecordOrder::Oldest)
        .await
        .unwrap()
        .len()
}

/// Channels of the asset's records.
async fn channels(store: &Store, asset: &str) -> usize {
    store
        .list_records(asset, None, 1000, RecordOrder::Oldest)
        .await
        .unwrap()
        .iter()
        .map(|r| r.channels.len())
        .sum()
}

async fn submission_writes_job_record_asset_and_key_in_one_statement_run(store: Store) {
    let key = IdempotencyKey {
        key: "k1".into(),
        route: "POST /r".into(),
        fingerprint: "f1".into(),
    };
    let r = record("r1", "rig", 5, true);
    let SubmitOutcome::Created(j) = store
        .submit(&job("j1", Some("rig")), Some(&r), Some(&key))
        .await
        .unwrap()
    else {
        panic!("not created")
    };
    assert_eq!(
        (j.id.as_str(), j.state, j.attempts),
        ("j1", JobState::Queued, 0)
    );
    assert_eq!(j.input, r#"{"n":"j1"}"#);
    let stored = store.get_record("rig", "r1").await.unwrap().unwrap();
    assert_eq!(stored.measured_at, 5);
    assert!(stored.baseline);
    assert_eq!(stored.label.as_deref(), Some("label r1"));
    assert_eq!(store.list_assets().await.unwrap().len(), 1);
    // The same key and body replay the job; another body conflicts.
    match store
        .submit(
            &job("j2", Some("rig")),
            Some(&record("r2", "rig", 6, false)),
            Some(&key),
        )
        .await
        .unwrap()
    {
        SubmitOutcome::Replayed(j) => assert_eq!(j.id, "j1"),
        other => panic!("{other:?}"),
    }
    let other = IdempotencyKey {
        fingerprint: "f2".into(),
        ..key.clone()
    };
    assert_eq!(
        store
            .submit(&job("j3", None), None, Some(&other))
            .await
            .unwrap(),
        SubmitOutcome::KeyConflict
    );
    // A job without a record or key writes only the job; the replay and the conflict wrote
    // nothing.
    assert!(matches!(
        store.submit(&job("j4", None), None, None).await.unwrap(),
        SubmitOutcome::Created(_)
    ));
    assert_eq!(jobs(&store).await, 2);
    assert_eq!(records(&store, "rig").await, 1);
    assert_eq!(store.list_assets().await.unwrap().len(), 1);
    for id in ["j2", "j3"] {
        assert_eq!(store.get_job(id).await.unwrap(), None);
    }
    // The key was stored once, for j1: it still replays j1, and only on its route.
    match store
        .submit(&job("j5", None), None, Some(&key))
        .await
        .unwrap()
    {
        SubmitOutcome::Replayed(j) => assert_eq!(j.id, "j1"),
        other => panic!("{other:?}"),
    }
    let elsewhere = IdempotencyKey {
        route: "POST /s".into(),
        ..key.clone()
    };
    assert!(matches!(
        store
            .submit(&job("j6", None), None, Some(&elsewhere))
            .await
            .unwrap(),
        SubmitOutcome::Created(_)
    ));
}

async fn completion_is_fenced_and_skips_the_channels_of_a_deleted_record(store: Store) {
    for (j, r) in [("j1", "r1"), ("j2", "r2")] {
        store
            .submit(
                &job(j, Some("rig")),
                Some(&record(r, "rig", 1, false)),
                None,
            )
            .await
            .unwrap();
    }
    let a = store
        .claim("w", 60_000, ClaimLanes::Any)
        .await
        .unwrap()
        .unwrap();
    let b = store
        .claim("w", 60_000, ClaimLanes::Any)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((a.id.as_str(), b.id.as_str()), ("j1", "j2"));
    let result = json!({ "ok": true });
    // Wrong owner or attempt: nothing is written.
    let c1 = [channel("r1", 3.0, 1.0, 3.0)];
    assert_eq!(
        store
            .complete("j1", "other", 1, &result, &c1)
            .await
            .unwrap(),
        Completion::LeaseLost
    );
    assert_eq!(
        store.complete("j1", "w", 2, &result, &c1).await.unwrap(),
        Completion::LeaseLost
    );
    assert_eq!(store.job_result("j1").await.unwrap(), None);
    assert_eq!(channels(&store, "rig").await, 0);
    // The lease holder completes it, with the exact residual moments.
    let c = channel("r1", 3.0, 0.1 + 0.2, 1.0 / 3.0);
    assert_eq!(
        store
            .complete("j1", "w", 1, &result, std::slice::from_ref(&c))
            .await
            .unwrap(),
        Completion::Stored
    );
    let j = store.get_job("j1").await.unwrap().unwrap();
    assert_eq!(j.state, JobState::Succeeded);
    assert_eq!(
        store.job_result("j1").await.unwrap().as_deref(),
        Some(r#"{"ok":true}"#)
    );
    let h = store.history("rig", "vib").await.unwrap();
    assert_eq!(h.len(), 1);
    assert_eq!(
        (h[0].residual_m2, h[0].residual_m4),
        (c.residual_m2, c.residual_m4)
    );
    // A second completion of a finished job is refused.
    assert_eq!(
        store.complete("j1", "w", 1, &result, &[c]).await.unwrap(),
        Completion::LeaseLost
    );
    assert_eq!(channels(&store, "rig").await, 1);
    // The record of j2 is deleted while it runs: the job ends cancelled, and neither its
    // result nor a channel is written.
    store.delete_record("rig", "r2").await.unwrap().unwrap();
    // (Their spectra files would make a written channel visible.)
    let two = [1.0, 2.0].map(|fm4| ChannelRow {
        spectra_path: Some(format!("/nowhere/r2-{fm4}.json")),
        ..channel("r2", fm4, 1.0, 1.0)
    });
    assert_eq!(
        store.complete("j2", "w", 1, &result, &two).await.unwrap(),
        Completion::Cancelled
    );
    assert_eq!(
        store.get_job("j2").await.unwrap().unwrap().state,
        JobState::Cancelled
    );
    assert_eq!(channels(&store, "rig").await, 1);
    let refs = store.file_references().await.unwrap();
    assert!(refs.spectra_names.is_empty(), "{:?}", refs.spectra_names);
    assert!(!store.spectra_is_live("r2", "r2-1.json").await.unwrap());
    assert_eq!(store.job_result("j2").await.unwrap(), None);
    assert!(store.job_result("j1").await.unwrap().is_some());
}

async fn every_fenced_write_needs_the_lease_owner_and_the_attempt(store: Store) {
    store.submit(&job("j1", None), None, None).await.unwrap();
    let claimed = store
        .claim("w", 60_000, ClaimLanes::Any)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((claimed.attempts, claimed.state), (1, JobState::Running));
    let error = json!({ "title": "boom" });
    let retry = FailAction::Retry { run_at: 0 };
    // Another owner, or the right owner with another attempt: each write is refused and
    // the job stays exactly as claimed.
    for (owner, attempt) in [("other", 1), ("w", 2), ("w", 0)] {
        let beat = store
            .heartbeat("j1", owner, attempt, 60_000, Some((0.5, "half")))
            .await
            .unwrap();
        assert_eq!(beat, Heartbeat::Lost, "{owner} {attempt}");
        for action in [retry.clone(), FailAction::Fail] {
            let failed = store.fail("j1", owner, attempt, &error, action).await;
            assert!(!failed.unwrap(), "{owner} {attempt}");
        }
        let cancelled = store.mark_cancelled("j1", owner, attempt).await.unwrap();
        assert!(!cancelled, "{owner} {attempt}");
        assert!(!store.release("j1", owner, attempt).await.unwrap());
        let done = store
            .complete("j1", owner, attempt, &json!({}), &[])
            .await
            .unwrap();
        assert_eq!(done, Completion::LeaseLost, "{owner} {attempt}");
        assert_eq!(store.get_job("j1").await.unwrap().as_ref(), Some(&claimed));
    }
    assert_eq!(store.job_result("j1").await.unwrap(), None);
    // The lease holder's writes apply.
    let beat = store
        .heartbeat("j1", "w", 1, 60_000, Some((0.5, "half")))
        .await
        .unwrap();
    assert_eq!(beat, Heartbeat::Alive { cancel: false });
    assert!(store.release("j1", "w", 1).await.unwrap());
    let released = store.get_job("j1").await.unwrap().unwrap();
    assert_eq!((released.state, released.attempts), (JobState::Queued, 0));
    // Released, the old lease fences nothing more.
    assert!(!store.mark_cancelled("j1", "w", 1).await.unwrap());
}

async fn placement_aggregates_what_evaluating_the_whole_history_gives(store: Store) {
    // (record, measured_at, baseline, fm4, m2, m4); r5 is the one being finished, and r4
    // shares its measurement time (the id breaks the tie).
    let history = [
        ("r1", 10, true, 2.0, 1.0, 3.0),
        ("r2", 20, false, 5.0, 2.0, 9.0),
        ("r3", 40, true, 2.5, 1.5, 6.0),
        ("r4", 30, false, 7.0, 0.5, 1.0),
        ("r6", 50, true, 3.0, 1.2, 4.0),
    ];
    let mut n = 0;
    for (r, t, base, fm4, m2, m4) in history {
        n += 1;
        let j = format!("j{n}");
        store
            .submit(
                &job(&j, Some("rig")),
                Some(&record(r, "rig", t, base)),
                None,
            )
            .await
            .unwrap();
        let claimed = store
            .claim("w", 60_000, ClaimLanes::Any)
            .await
            .unwrap()
            .unwrap();
        let c = channel(r, fm4, m2, m4);
        assert_eq!(
            store
                .complete(&claimed.id, "w", 1, &json!({}), &[c])
                .await
                .unwrap(),
            Completion::Stored
        );
    }
    store
        .submit(
            &job("j9", Some("rig")),
            Some(&record("r5", "rig", 30, false)),
            None,
        )
        .await
        .unwrap();
    let p = store.placement("rig", "r5", "vib").await.unwrap().unwrap();
    assert_eq!((p.measured_at, p.baseline), (30, false));
    let c = &p.channel;
    let before = VariancePrefix {
        count: c.before_count as usize,
        sum_m2: c.before_sum_m2,
    };
    // r1, r2, r4 precede r5.
    assert_eq!(
        before,
        VariancePrefix {
            count: 3,
            sum_m2: 3.5
        }
    );
    let baselines: Vec<StoredBaseline> = c.baselines.iter().map(stored_baseline).collect();
    assert_eq!(baselines.len(), 3);
    let new = crate::analysis::trend::HistoryEntry {
        indicators: crate::diagnostics::indicators::Indicators {
            fm4: Some(9.0),
            ..Default::default()
        },
        residual: crate::diagnostics::indicators::Moments {
            n: 100,
            mean: 0.0,
            m2: 2.5,
            m4: 20.0,
            m6: 0.0,
            m8: 0.0,
        },
        baseline: false,
    };
    let placed = EvaluatedRecord::place(&new, before, &baselines);
    // The same through the full history with r5 in its place.
    let mut entries: Vec<_> = store
        .history("rig", "vib")
        .await
        .unwrap()
        .iter()
        .map(history_entry)
        .collect();
    entries.insert(3, new);
    let full = evaluate(&entries);
    assert_eq!(placed.indicators.na4, full.indicators[3].na4);
    assert_eq!(placed.baseline_records, full.baseline_records);
    for k in ["fm4", "kurtosis", "na4"] {
        let (a, b) = (
            placed.baseline.get(k).unwrap(),
            full.baseline.get(k).unwrap(),
        );
        assert_eq!(a.count, b.count, "{k}");
        let close = |x: Option<f64>, y: Option<f64>| (x.unwrap() - y.unwrap()).abs() < 1e-12;
        assert!(close(a.mean, b.mean), "{k}");
    }
    // A deleted record has no placement.
    store.delete_record("rig", "r5").await.unwrap().unwrap();
    // The latest stored point (r6, a baseline record) at its own place: what the whole
    // history's evaluation gives for its last entry (the assets listing and /metrics).
    let latest = store.latest_point("rig", "vib").await.unwrap().unwrap();
    assert_eq!(latest.record_id, "r6");
    let place = store.placement("rig", "r6", "vib").await.unwrap().unwrap();
    let at_end = evaluate_placed(&history_entry(&latest), &place.channel);
    let stored: Vec<_> = store
        .history("rig", "vib")
        .await
        .unwrap()
        .iter()
        .map(history_entry)
        .collect();
    let whole = evaluate(&stored);
    let last = whole.indicators.last().unwrap();
    assert!((at_end.indicators.na4.unwrap() - last.na4.unwrap()).abs() < 1e-12);
    assert_eq!(at_end.baseline_records, whole.baseline_records);
    let fm4 = |b: &crate::analysis::report::Keyed<_>| {
        let s: &crate::diagnostics::baseline::BaselineStats = b.get("fm4").unwrap();
        s.mean.unwrap()
    };
    assert!((fm4(&at_end.baseline) - fm4(&whole.baseline)).abs() < 1e-12);
    assert_eq!(store.latest_point("rig", "acc").await.unwrap(), None);
    assert_eq!(store.placement("rig", "r5", "vib").await.unwrap(), None);
    // Another channel has no stored history: nothing before, no baselines.
    let other = store.placement("rig", "r4", "acc").await.unwrap().unwrap();
    assert_eq!(other.channel, ChannelPlacement::default());
}

async fn a_page_of_records_carries_each_records_channels_without_reports(store: Store) {
    // r1 and r3 analysed (r3 with two channels), r2 still queued.
    for (j, r, t) in [("j1", "r1", 1), ("j2", "r2", 2), ("j3", "r3", 3)] {
        store
            .submit(
                &job(j, Some("rig")),
                Some(&record(r, "rig", t, false)),
                None,
            )
            .await
            .unwrap();
    }
    for _ in 0..3 {
        store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    }
    let result = json!({ "ok": true });
    let c1 = channel("r1", 3.0, 1.0, 3.0);
    store.complete("j1", "w", 1, &result, &[c1]).await.unwrap();
    let a = channel("r3", 4.0, 1.0, 3.0);
    let b = ChannelRow {
        channel: "acc".into(),
        position: 1,
        ..channel("r3", 5.0, 1.0, 3.0)
    };
    store
        .complete("j3", "w", 1, &result, &[a, b])
        .await
        .unwrap();

    let all = store
        .list_records("rig", None, 10, RecordOrder::Oldest)
        .await
        .unwrap();
    let ids: Vec<&str> = all.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids, ["r1", "r2", "r3"]);
    let chans: Vec<Vec<&str>> = all
        .iter()
        .map(|r| r.channels.iter().map(|c| c.channel.as_str()).collect())
        .collect();
    assert_eq!(chans, [vec!["vib"], vec![], vec!["vib", "acc"]]);
    assert_eq!(all[2].channels[1].indicators["fm4"], json!(5.0));
    assert_eq!(all[1].job_state, "running");
    assert!(all
        .iter()
        .flat_map(|r| &r.channels)
        .all(|c| c.report.is_null()));
    // Pages: the limit counts records, not channel rows; the cursor resumes after a record.
    let first = store
        .list_records("rig", None, 2, RecordOrder::Oldest)
        .await
        .unwrap();
    assert_eq!(first.len(), 2);
    let rest = store
        .list_records(
            "rig",
            Some((first[1].measured_at, first[1].id.clone())),
            2,
            RecordOrder::Oldest,
        )
        .await
        .unwrap();
    assert_eq!(rest.len(), 1);
    assert_eq!((rest[0].id.as_str(), rest[0].channels.len()), ("r3", 2));
    // Newest first: the same records reversed, each with its channels in position order,
    // and the cursor continues towards older ones.
    let newest = store
        .list_records("rig", None, 2, RecordOrder::Newest)
        .await
        .unwrap();
    let ids: Vec<&str> = newest.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids, ["r3", "r2"]);
    let chans: Vec<&str> = newest[0]
        .channels
        .iter()
        .map(|c| c.channel.as_str())
        .collect();
    assert_eq!(chans, ["vib", "acc"]);
    let older = store
        .list_records(
            "rig",
            Some((newest[1].measured_at, newest[1].id.clone())),
            2,
            RecordOrder::Newest,
        )
        .await
        .unwrap();
    let ids: Vec<&str> = older.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids, ["r1"]);
    // The single record keeps its reports.
    let one = store.get_record("rig", "r3").await.unwrap().unwrap();
    assert_eq!(one.channels[0].report, json!({ "channel": "vib" }));
}

async fn claims_take_the_best_due_job_of_the_allowed_lanes(store: Store) {
    let long = |id: &str, priority: i64| NewJob {
        kind: "simulate".into(),
        lane: "long",
        priority,
        ..job(id, None)
    };
    let short = |id: &str, priority: i64| NewJob {
        priority,
        ..job(id, None)
    };
    for j in [
        short("s1", 0),
        long("l1", 5),
        short("s2", 1),
        short("s3", 1),
    ] {
        store.submit(&j, None, None).await.unwrap();
    }
    // A retried job is not claimed before its due time.
    store.submit(&short("late", 9), None, None).await.unwrap();
    let late = store
        .claim("w", 60_000, ClaimLanes::Any)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(late.id, "late");
    let future = FailAction::Retry {
        run_at: now_ms() + 3_600_000,
    };
    let error = json!({ "title": "try later" });
    assert!(store.fail("late", "w", 1, &error, future).await.unwrap());
    let queued = store.get_job("late").await.unwrap().unwrap();
    assert_eq!(queued.state, JobState::Queued);
    assert_eq!(queued.error.as_deref(), Some(r#"{"title":"try later"}"#));
    // Short lane only: the best short job (priority, then age), never the long one.
    let mut order = Vec::new();
    while let Some(j) = store
        .claim("w", 60_000, ClaimLanes::ShortOnly)
        .await
        .unwrap()
    {
        order.push(j.id);
    }
    assert_eq!(order, ["s2", "s3", "s1"]);
    let l = store
        .claim("w", 60_000, ClaimLanes::Any)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((l.id.as_str(), l.lane.as_str()), ("l1", "long"));
    assert_eq!(
        store.claim("w", 60_000, ClaimLanes::Any).await.unwrap(),
        None
    );
    let depth = store.queue_depth(None, 10).await.unwrap();
    assert_eq!(
        depth,
        QueueDepth {
            queued: 1,
            queued_for_asset: 0
        }
    );
}

async fn failures_retry_fail_or_cancel_and_expired_leases_are_rescued(store: Store) {
    let one_try = |id: &str| NewJob {
        max_attempts: 1,
        ..job(id, None)
    };
    for j in [job("a", None), one_try("b"), job("c", None), job("d", None)] {
        store.submit(&j, None, None).await.unwrap();
    }
    // Leases already over: the workers "died".
    for _ in 0..3 {
        store.claim("dead", -1, ClaimLanes::Any).await.unwrap();
    }
    let d = store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    assert_eq!(d.map(|j| j.id).as_deref(), Some("d"));
    assert!(matches!(
        store.request_cancel("c").await.unwrap(),
        CancelOutcome::Requested(j) if j.cancel_requested && j.state == JobState::Running
    ));
    assert_eq!(store.requeue_expired().await.unwrap(), 3);
    let a = store.get_job("a").await.unwrap().unwrap();
    assert_eq!(
        (a.state, a.attempts, a.lease_owner),
        (JobState::Queued, 1, None)
    );
    assert_eq!(
        a.progress_message.as_deref(),
        Some("requeued after an expired lease")
    );
    let b = store.get_job("b").await.unwrap().unwrap();
    assert_eq!(b.state, JobState::Failed);
    assert_eq!(
        b.error.as_deref(),
        Some(
            r#"{"title":"lease expired","detail":"the worker stopped heartbeating on the last allowed attempt (crash or kill)","kind":"lease"}"#
        )
    );
    assert!(b.finished_at.is_some());
    let c = store.get_job("c").await.unwrap().unwrap();
    assert_eq!(c.state, JobState::Cancelled);
    // The live lease is untouched; its heartbeat sees no cancel, records progress (clamped).
    assert_eq!(store.requeue_expired().await.unwrap(), 0);
    let beat = store
        .heartbeat("d", "w", 1, 60_000, Some((1.5, "nearly")))
        .await
        .unwrap();
    assert_eq!(beat, Heartbeat::Alive { cancel: false });
    let d = store.get_job("d").await.unwrap().unwrap();
    assert_eq!(
        (d.progress, d.progress_message.as_deref()),
        (1.0, Some("nearly"))
    );
    // A cancel requested while it runs: the heartbeat says so, and a retry cancels instead.
    store.request_cancel("d").await.unwrap();
    let beat = store.heartbeat("d", "w", 1, 60_000, None).await.unwrap();
    assert_eq!(beat, Heartbeat::Alive { cancel: true });
    let retry = FailAction::Retry { run_at: 0 };
    assert!(store.fail("d", "w", 1, &json!({}), retry).await.unwrap());
    assert_eq!(
        store.job_state("d").await.unwrap(),
        Some(JobState::Cancelled)
    );
    // A final failure, and a cancel after the end.
    let a = store
        .claim("w", 60_000, ClaimLanes::Any)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((a.id.as_str(), a.attempts), ("a", 2));
    let error = json!({ "title": "bad input", "kind": "input" });
    assert!(store
        .fail("a", "w", 2, &error, FailAction::Fail)
        .await
        .unwrap());
    let a = store.get_job("a").await.unwrap().unwrap();
    assert_eq!(a.state, JobState::Failed);
    assert_eq!(a.error.as_deref(), Some(error.to_string().as_str()));
    assert!(matches!(
        store.request_cancel("a").await.unwrap(),
        CancelOutcome::AlreadyFinished(j) if j.state == JobState::Failed
    ));
    assert_eq!(
        store.request_cancel("nope").await.unwrap(),
        CancelOutcome::NotFound
    );
    assert_eq!(store.job_state("nope").await.unwrap(), None);
    let counts = store.count_by_state().await.unwrap();
    assert_eq!(
        counts,
        [
            (JobState::Queued, 0),
            (JobState::Running, 0),
            (JobState::Succeeded, 0),
            (JobState::Failed, 2),
            (JobState::Cancelled, 2),
        ]
    );
}

async fn cancelling_a_queued_job_ends_it_and_listings_filter_and_page(store: Store) {
    for (id, asset) in [("j1", Some("rig")), ("j2", None), ("j3", Some("rig"))] {
        store.submit(&job(id, asset), None, None).await.unwrap();
    }
    let CancelOutcome::Cancelled(j) = store.request_cancel("j2").await.unwrap() else {
        panic!("a queued job is cancelled at once")
    };
    assert_eq!((j.state, j.cancel_requested), (JobState::Cancelled, true));
    assert!(j.finished_at.is_some());
    let ids = |jobs: Vec<JobRow>| jobs.into_iter().map(|j| j.id).collect::<Vec<_>>();
    let all = JobFilter::default();
    assert_eq!(
        ids(store.list_jobs(&all, None, 10).await.unwrap()),
        ["j3", "j2", "j1"]
    );
    assert_eq!(
        ids(store.list_jobs(&all, Some("j3"), 1).await.unwrap()),
        ["j2"]
    );
    let queued_rig = JobFilter {
        state: Some(JobState::Queued),
        asset: Some("rig".into()),
        kind: Some("analyze".into()),
        parent: None,
    };
    assert_eq!(
        ids(store.list_jobs(&queued_rig, None, 10).await.unwrap()),
        ["j3", "j1"]
    );
    let other_kind = JobFilter {
        kind: Some("simulate".into()),
        ..JobFilter::default()
    };
    assert!(store
        .list_jobs(&other_kind, None, 10)
        .await
        .unwrap()
        .is_empty());
    // Counts stop at the cap.
    let depth = store.queue_depth(Some("rig"), 1).await.unwrap();
    assert_eq!(
        depth,
        QueueDepth {
            queued: 1,
            queued_for_asset: 1
        }
    );
    let depth = store.queue_depth(Some("rig"), 10).await.unwrap();
    assert_eq!(
        depth,
        QueueDepth {
            queued: 2,
            queued_for_asset: 2
        }
    );
}

async fn assets_records_and_the_files_they_reference(store: Store) {
    let mut r1 = record("r1", "rig", 10, false);
    r1.encoder_path = Some("/nowhere/r1-enc.csv".into());
    let r2 = record("r2", "rig", 20, true);
    let r3 = record("r3", "bench", 5, false);
    for (j, r) in [("j1", &r1), ("j2", &r2), ("j3", &r3)] {
        store
            .submit(&job(j, Some(&r.asset)), Some(r), None)
            .await
            .unwrap();
    }
    assert!(store.asset_exists("rig").await.unwrap());
    assert!(!store.asset_exists("mill").await.unwrap());
    let assets = store.list_assets().await.unwrap();
    let summary: Vec<_> = assets
        .iter()
        .map(|a| {
            (
                a.name.as_str(),
                a.records,
                a.baseline_records,
                a.last_measured_at,
            )
        })
        .collect();
    assert_eq!(summary, [("bench", 1, 0, Some(5)), ("rig", 2, 1, Some(20))]);
    assert!(store.set_baseline("rig", "r1", true).await.unwrap());
    assert!(!store.set_baseline("bench", "r1", true).await.unwrap());
    assert!(
        store
            .get_record("rig", "r1")
            .await
            .unwrap()
            .unwrap()
            .baseline
    );
    assert_eq!(store.get_record("bench", "r1").await.unwrap(), None);
    // r1 analysed with two channels (one with spectra), r2 failed, r3 cancelled.
    for _ in 0..2 {
        store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    }
    let vib = ChannelRow {
        spectra_path: Some("/data/spectra/r1-vib.json".into()),
        ..channel("r1", 3.0, 1.0, 3.0)
    };
    let acc = ChannelRow {
        channel: "acc".into(),
        position: 1,
        ..channel("r1", 4.0, 1.0, 3.0)
    };
    let done = store.complete("j1", "w", 1, &json!({}), &[vib, acc]).await;
    assert_eq!(done.unwrap(), Completion::Stored);
    assert_eq!(store.asset_channels("rig").await.unwrap(), ["acc", "vib"]);
    assert!(store
        .fail("j2", "w", 1, &json!({}), FailAction::Fail)
        .await
        .unwrap());
    store.request_cancel("j3").await.unwrap();
    // r3's job is finished and r2's: their uploads may go, oldest first, and a limit bounds.
    let refs = store.file_references().await.unwrap();
    assert_eq!(refs.spectra_names.len(), 1);
    assert!(refs.spectra_names.contains("r1-vib.json"));
    assert_eq!(refs.live_uploads.len(), 3);
    assert!(refs.records_in_flight.is_empty());
    assert!(store.spectra_is_live("r1", "r1-vib.json").await.unwrap());
    assert!(!store.spectra_is_live("r1", "r1-acc.json").await.unwrap());
    let later = now_ms() + 1_000;
    let purge = store.purgeable_uploads(later, 10).await.unwrap();
    let ids: Vec<&str> = purge.iter().map(|p| p.record_id.as_str()).collect();
    assert_eq!(ids.len(), 2);
    assert!(ids.contains(&"r2") && ids.contains(&"r3"), "{ids:?}");
    assert_eq!(store.purgeable_uploads(later, 1).await.unwrap().len(), 1);
    assert!(store.purgeable_uploads(0, 10).await.unwrap().is_empty());
    store.mark_upload_purged("r2", 42).await.unwrap();
    assert!(!store.upload_is_live("r2").await.unwrap());
    assert!(store.upload_is_live("r1").await.unwrap());
    assert_eq!(
        store
            .get_record("rig", "r2")
            .await
            .unwrap()
            .unwrap()
            .upload_purged_at,
        Some(42)
    );
    let purge = store.purgeable_uploads(later, 10).await.unwrap();
    assert_eq!(
        purge,
        [files::PurgeableUpload {
            record_id: "r3".into(),
            files: vec!["/nowhere/r3.csv".into()],
        }]
    );
    // Deleting r1 gives back all its files.
    let files = store.delete_record("rig", "r1").await.unwrap().unwrap();
    assert_eq!(files.len(), 3, "{files:?}");
    for f in [
        "/nowhere/r1.csv",
        "/nowhere/r1-enc.csv",
        "/data/spectra/r1-vib.json",
    ] {
        assert!(files.iter().any(|x| x == f), "{f} in {files:?}");
    }
    assert_eq!(store.delete_record("rig", "r1").await.unwrap(), None);
    assert!(store.history("rig", "vib").await.unwrap().is_empty());
    // Retention of jobs: only finished jobs without a record go, with their keys.
    let key = IdempotencyKey {
        key: "k".into(),
        route: "POST /jobs".into(),
        fingerprint: "f".into(),
    };
    store
        .submit(&job("free", None), None, Some(&key))
        .await
        .unwrap();
    store.request_cancel("free").await.unwrap();
    assert_eq!(store.delete_finished_jobs(later, 10).await.unwrap(), 2);
    assert_eq!(store.get_job("free").await.unwrap(), None);
    assert!(store.get_job("j2").await.unwrap().is_some());
    let again = store.submit(&job("free2", None), None, Some(&key)).await;
    assert!(matches!(again.unwrap(), SubmitOutcome::Created(_)));
}
