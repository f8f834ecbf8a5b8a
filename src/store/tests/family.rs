//! Parents and children ([`Backend::submit_family`]) on both backends: the waiting parent,
//! its progress, the join, and failure and cancellation passed up and down.

use serde_json::json;

use super::super::*;
use super::{job, open_postgres, open_sqlite};

on_both_backends!(
    a_parent_waits_for_its_children_and_is_queued_when_the_last_succeeds,
    a_child_that_fails_for_good_fails_its_parent_and_cancels_its_siblings,
    cancelling_the_parent_or_a_child_ends_the_family,
    a_child_whose_last_lease_expired_fails_its_parent,
    a_family_is_deleted_together_and_never_a_child_alone,
);

fn family(parent: &str, children: &[&str]) -> (NewJob, Vec<NewJob>) {
    let p = NewJob {
        kind: "campaign".into(),
        ..job(parent, None)
    };
    let c = children
        .iter()
        .map(|id| NewJob {
            kind: "campaign-scenario".into(),
            lane: "long",
            ..job(id, None)
        })
        .collect();
    (p, c)
}

async fn state(store: &Store, id: &str) -> JobState {
    store.job_state(id).await.unwrap().unwrap()
}

async fn a_parent_waits_for_its_children_and_is_queued_when_the_last_succeeds(store: Store) {
    let (p, c) = family("p", &["c1", "c2"]);
    let key = IdempotencyKey {
        key: "k".into(),
        route: "POST /v1/campaigns".into(),
        fingerprint: "f".into(),
    };
    let SubmitOutcome::Created(parent) = store.submit_family(&p, &c, Some(&key)).await.unwrap()
    else {
        panic!("not created")
    };
    assert!(parent.waits_for_children());
    assert_eq!(
        parent.progress_message.as_deref(),
        Some("waiting for its 2 child jobs")
    );
    // The key replays the parent, and nothing more is written.
    let (p2, c2) = family("p2", &["c3"]);
    assert!(matches!(
        store.submit_family(&p2, &c2, Some(&key)).await.unwrap(),
        SubmitOutcome::Replayed(j) if j.id == "p"
    ));
    let children = JobFilter {
        parent: Some("p".into()),
        ..JobFilter::default()
    };
    let listed = store.list_jobs(&children, None, 10).await.unwrap();
    assert_eq!(
        listed.iter().map(|j| j.id.as_str()).collect::<Vec<_>>(),
        ["c2", "c1"]
    );
    assert!(listed.iter().all(|j| j.parent_id.as_deref() == Some("p")));
    assert_eq!(
        store
            .count_by_state()
            .await
            .unwrap()
            .iter()
            .map(|(_, n)| n)
            .sum::<i64>(),
        3
    );
    // Claims take the children, never the waiting parent; a rescue leaves it alone.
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
    assert_eq!((a.id.as_str(), b.id.as_str()), ("c1", "c2"));
    assert_eq!(
        store.claim("w", 60_000, ClaimLanes::Any).await.unwrap(),
        None
    );
    assert_eq!(store.requeue_expired().await.unwrap(), 0);
    // The parent's progress is the children's mean, its message the latest child's.
    store
        .heartbeat("c1", "w", 1, 60_000, Some((0.5, "c1: integrating")))
        .await
        .unwrap();
    let parent = store.get_job("p").await.unwrap().unwrap();
    assert_eq!(parent.progress, 0.25);
    assert_eq!(parent.progress_message.as_deref(), Some("c1: integrating"));
    let result = json!({"index": 0});
    assert_eq!(
        store.complete("c1", "w", 1, &result, &[]).await.unwrap(),
        Completion::Stored
    );
    let parent = store.get_job("p").await.unwrap().unwrap();
    assert_eq!((parent.state, parent.progress), (JobState::Running, 0.5));
    // A late completion (lost lease) moves nothing.
    assert_eq!(
        store.complete("c2", "late", 1, &result, &[]).await.unwrap(),
        Completion::LeaseLost
    );
    assert_eq!(state(&store, "p").await, JobState::Running);
    store
        .complete("c2", "w", 1, &json!({"index": 1}), &[])
        .await
        .unwrap();
    let parent = store.get_job("p").await.unwrap().unwrap();
    assert_eq!(parent.state, JobState::Queued);
    assert_eq!(parent.progress, 1.0);
    // Queued to join, it is claimed like any job and reads its children's results.
    let joined = store
        .claim("w", 60_000, ClaimLanes::ShortOnly)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(joined.id, "p");
    let results = store.children_results("p").await.unwrap();
    assert_eq!(results.len(), 2);
    assert_eq!(results[0].1.as_deref(), Some(r#"{"index":0}"#));
    assert_eq!(results[1].1.as_deref(), Some(r#"{"index":1}"#));
    assert!(results[0].0.contains("c1"));
}

async fn a_child_that_fails_for_good_fails_its_parent_and_cancels_its_siblings(store: Store) {
    let (p, c) = family("p", &["c1", "c2", "c3"]);
    store.submit_family(&p, &c, None).await.unwrap();
    store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    // A retry is not the end: the parent waits on.
    let error = json!({"title": "job failed", "detail": "scenarios[0] (b1g25): diverged", "kind": "failed"});
    let retry = FailAction::Retry { run_at: 0 };
    assert!(store.fail("c1", "w", 1, &error, retry).await.unwrap());
    assert_eq!(state(&store, "p").await, JobState::Running);
    store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    assert!(store
        .fail("c1", "w", 2, &error, FailAction::Fail)
        .await
        .unwrap());
    let parent = store.get_job("p").await.unwrap().unwrap();
    assert_eq!(parent.state, JobState::Failed);
    assert!(parent.finished_at.is_some());
    let e: serde_json::Value = serde_json::from_str(parent.error.as_deref().unwrap()).unwrap();
    assert_eq!(e["detail"], "scenarios[0] (b1g25): diverged");
    assert_eq!(e["job_id"], "c1");
    // The running sibling is asked to stop (its heartbeat says so), the queued one ended.
    assert_eq!(
        store.heartbeat("c2", "w", 1, 60_000, None).await.unwrap(),
        Heartbeat::Alive { cancel: true }
    );
    assert_eq!(state(&store, "c3").await, JobState::Cancelled);
    assert!(store.mark_cancelled("c2", "w", 1).await.unwrap());
    // The parent stays failed.
    assert_eq!(state(&store, "p").await, JobState::Failed);
    assert_eq!(
        store.claim("w", 60_000, ClaimLanes::Any).await.unwrap(),
        None
    );
}

async fn cancelling_the_parent_or_a_child_ends_the_family(store: Store) {
    let (p, c) = family("p", &["c1", "c2"]);
    store.submit_family(&p, &c, None).await.unwrap();
    store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    let CancelOutcome::Cancelled(parent) = store.request_cancel("p").await.unwrap() else {
        panic!("the waiting parent is cancelled at once")
    };
    assert_eq!(parent.state, JobState::Cancelled);
    assert!(parent.cancel_requested);
    assert_eq!(state(&store, "c2").await, JobState::Cancelled);
    let c1 = store.get_job("c1").await.unwrap().unwrap();
    assert_eq!((c1.state, c1.cancel_requested), (JobState::Running, true));
    // The running child's worker stops it; a completion meanwhile is a cancellation.
    assert_eq!(
        store.complete("c1", "w", 1, &json!({}), &[]).await.unwrap(),
        Completion::Cancelled
    );
    assert_eq!(state(&store, "p").await, JobState::Cancelled);
    assert!(matches!(
        store.request_cancel("p").await.unwrap(),
        CancelOutcome::AlreadyFinished(_)
    ));
    // Cancelling a queued child cancels its parent and the other children.
    let (p, c) = family("q", &["d1", "d2"]);
    store.submit_family(&p, &c, None).await.unwrap();
    assert!(matches!(
        store.request_cancel("d2").await.unwrap(),
        CancelOutcome::Cancelled(_)
    ));
    let parent = store.get_job("q").await.unwrap().unwrap();
    assert_eq!(parent.state, JobState::Cancelled);
    assert_eq!(
        parent.progress_message.as_deref(),
        Some("cancelled: its child job d2 was cancelled")
    );
    assert_eq!(state(&store, "d1").await, JobState::Cancelled);
}

async fn a_child_whose_last_lease_expired_fails_its_parent(store: Store) {
    let (p, mut c) = family("p", &["c1", "c2"]);
    c[0].max_attempts = 1;
    store.submit_family(&p, &c, None).await.unwrap();
    // c1's worker "died" on its only attempt; c2's lived.
    store.claim("dead", -1, ClaimLanes::Any).await.unwrap();
    store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    assert_eq!(store.requeue_expired().await.unwrap(), 1);
    let parent = store.get_job("p").await.unwrap().unwrap();
    assert_eq!(parent.state, JobState::Failed);
    let e: serde_json::Value = serde_json::from_str(parent.error.as_deref().unwrap()).unwrap();
    assert_eq!(
        (e["kind"].as_str(), e["job_id"].as_str()),
        (Some("lease"), Some("c1"))
    );
    assert_eq!(
        store.heartbeat("c2", "w", 1, 60_000, None).await.unwrap(),
        Heartbeat::Alive { cancel: true }
    );
}

async fn a_family_is_deleted_together_and_never_a_child_alone(store: Store) {
    let (p, c) = family("p", &["c1", "c2"]);
    store.submit_family(&p, &c, None).await.unwrap();
    store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    store.complete("c1", "w", 1, &json!({}), &[]).await.unwrap();
    // c1 finished, but it goes only with its parent.
    let later = now_ms() + 1_000;
    assert_eq!(store.delete_finished_jobs(later, 100).await.unwrap(), 0);
    store.request_cancel("p").await.unwrap();
    assert_eq!(store.delete_finished_jobs(later, 100).await.unwrap(), 1);
    for id in ["p", "c1", "c2"] {
        assert_eq!(store.get_job(id).await.unwrap(), None, "{id}");
    }
    assert_eq!(store.job_result("c1").await.unwrap(), None);
}
