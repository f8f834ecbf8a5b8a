//! The store's semantics through its interface ([`Store`], i.e. [`Backend`]): submission
//! (its conditional inserts and the Idempotency-Key), the fence of every write of an
//! attempt's outcome, completion, the aggregated placement of a record in its history and
//! the records listing. Only [`open`] knows the backend (a SQLite file), so another backend
//! runs the same bodies.

use serde_json::json;

use super::*;
use crate::analysis::trend::{evaluate, EvaluatedRecord, StoredBaseline, VariancePrefix};
use crate::jobs::asset_history::{evaluate_placed, history_entry, stored_baseline};

async fn open() -> (tempfile::TempDir, Store) {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(&dir.path().join("t.db"), Durability::Normal, 2)
        .await
        .unwrap();
    (dir, store)
}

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

#[tokio::test]
async fn submission_writes_job_record_asset_and_key_in_one_statement_run() {
    let (_dir, store) = open().await;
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

#[tokio::test]
async fn completion_is_fenced_and_skips_the_channels_of_a_deleted_record() {
    let (_dir, store) = open().await;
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

#[tokio::test]
async fn every_fenced_write_needs_the_lease_owner_and_the_attempt() {
    let (_dir, store) = open().await;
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

#[tokio::test]
async fn placement_aggregates_what_evaluating_the_whole_history_gives() {
    let (_dir, store) = open().await;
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

#[tokio::test]
async fn a_page_of_records_carries_each_records_channels_without_reports() {
    let (_dir, store) = open().await;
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
