//! What only the PostgreSQL backend has: claimers on separate connections, the
//! notifications of new jobs, the migrations' lock, and its message when the server is
//! unreachable. (The semantics shared with SQLite are tested on both, in `store/tests.rs`.)

use std::collections::HashSet;
use std::sync::Arc;

use serde_json::json;
use sqlx::Row;
use tokio::sync::Notify;

use super::backend::PgBackend;
use super::connect::MIGRATION_LOCK_KEY;
use crate::store::pg_test_db::PgTestDb;
use crate::store::{ClaimLanes, DatabaseUrl, Durability, FailAction, NewJob, Store, StoreError};

fn job(id: &str, priority: i64) -> NewJob {
    NewJob {
        id: id.into(),
        kind: "analyze".into(),
        priority,
        asset: None,
        input: json!({ "n": id }),
        max_attempts: 3,
        lane: "short",
    }
}

/// A store of its own (its own pool) on the test's database, as another process has.
async fn connect(db: &PgTestDb) -> Store {
    Store::connect(&db.url(), Durability::Normal, 2)
        .await
        .unwrap()
}

/// The backend itself, for the tests that look at its connections.
async fn backend(db: &PgTestDb) -> Arc<PgBackend> {
    let url = db.url();
    let DatabaseUrl::Postgres(url) = &url else {
        panic!("not a PostgreSQL URL")
    };
    Arc::new(
        PgBackend::connect(url.expose(), Durability::Normal, 2)
            .await
            .unwrap(),
    )
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_claimers_on_separate_connections_take_every_job_exactly_once() {
    let db = PgTestDb::create().await;
    let (a, b) = (connect(&db).await, connect(&db).await);
    const JOBS: usize = 300;
    for i in 0..JOBS {
        a.submit(&job(&format!("j{i:04}"), 0), None, None)
            .await
            .unwrap();
    }
    let claimer = |store: Store, owner: &'static str| {
        tokio::spawn(async move {
            let mut ids = Vec::new();
            while let Some(j) = store.claim(owner, 60_000, ClaimLanes::Any).await.unwrap() {
                assert_eq!(j.lease_owner.as_deref(), Some(owner));
                ids.push(j.id);
            }
            ids
        })
    };
    let (x, y) = (claimer(a.clone(), "x"), claimer(b.clone(), "y"));
    let (x, y) = (x.await.unwrap(), y.await.unwrap());
    let all: HashSet<&String> = x.iter().chain(&y).collect();
    assert_eq!(x.len() + y.len(), JOBS, "{} + {}", x.len(), y.len());
    assert_eq!(all.len(), JOBS, "a job was claimed twice");
    // Each job counted one attempt, under the lease of the claimer that got it.
    let rows = sqlx::query("SELECT id, attempts, lease_owner FROM jobs")
        .fetch_all(backend(&db).await.pool())
        .await
        .unwrap();
    for r in rows {
        let id: String = r.get("id");
        let attempts: i64 = r.get("attempts");
        let owner: String = r.get("lease_owner");
        assert_eq!(attempts, 1, "{id}");
        let got = if owner == "x" { &x } else { &y };
        assert!(got.contains(&id), "{id} leased to {owner}");
    }
}

#[tokio::test]
async fn a_claim_skips_the_job_another_transaction_holds_instead_of_waiting() {
    let db = PgTestDb::create().await;
    let store = connect(&db).await;
    store.submit(&job("head", 9), None, None).await.unwrap();
    store.submit(&job("next", 0), None, None).await.unwrap();
    // Another claimer's transaction holds the head of the queue.
    let other = backend(&db).await;
    let mut tx = other.pool().begin().await.unwrap();
    sqlx::query("SELECT id FROM jobs WHERE id = 'head' FOR UPDATE")
        .execute(&mut *tx)
        .await
        .unwrap();
    let got = store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    assert_eq!(got.map(|j| j.id).as_deref(), Some("next"));
    tx.rollback().await.unwrap();
    let got = store.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    assert_eq!(got.map(|j| j.id).as_deref(), Some("head"));
}

/// Waits for the next wake-up of `wake` after `cause` ran (registered before it, so a
/// wake-up during `cause` is not missed).
async fn woken_by<F: std::future::Future>(wake: &Notify, cause: F) -> F::Output {
    let woken = wake.notified();
    tokio::pin!(woken);
    woken.as_mut().enable();
    let out = cause.await;
    woken.await;
    out
}

#[tokio::test]
async fn every_way_a_job_becomes_claimable_wakes_the_listeners_of_other_stores() {
    let db = PgTestDb::create().await;
    let (listening, writer) = (connect(&db).await, connect(&db).await);
    let wake = Arc::new(Notify::new());
    listening.wake_on_new_jobs(wake.clone()).await.unwrap();
    // A submission.
    woken_by(&wake, writer.submit(&job("j", 0), None, None))
        .await
        .unwrap();
    // A retry.
    writer.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    let retry = FailAction::Retry { run_at: 0 };
    let error = json!({ "title": "again" });
    assert!(woken_by(&wake, writer.fail("j", "w", 1, &error, retry))
        .await
        .unwrap());
    // A release at shutdown.
    writer.claim("w", 60_000, ClaimLanes::Any).await.unwrap();
    assert!(woken_by(&wake, writer.release("j", "w", 2)).await.unwrap());
    // The rescue of an expired lease.
    writer.claim("dead", -1, ClaimLanes::Any).await.unwrap();
    let rescued = woken_by(&wake, writer.requeue_expired()).await.unwrap();
    assert_eq!(rescued, 1);
    listening.close().await;
}

#[tokio::test]
async fn the_listener_reconnects_after_losing_its_connection_and_wakes_everyone() {
    let db = PgTestDb::create().await;
    let store = connect(&db).await;
    let wake = Arc::new(Notify::new());
    store.wake_on_new_jobs(wake.clone()).await.unwrap();
    // The server ends the listener's session (as a restart or a network cut would).
    let admin = backend(&db).await;
    let kill = async {
        let killed: Vec<bool> = sqlx::query_scalar(
            "SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = current_database() AND query LIKE 'LISTEN%'",
        )
        .fetch_all(admin.pool())
        .await
        .unwrap();
        assert_eq!(killed, [true]);
    };
    // Everyone is woken once it listens again (notifications may have been missed)...
    woken_by(&wake, kill).await;
    // ...and it hears the next ones.
    woken_by(&wake, store.submit(&job("j", 0), None, None))
        .await
        .unwrap();
    store.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn processes_starting_together_migrate_once_under_the_lock() {
    let db = PgTestDb::create().await;
    // Two connects at once both succeed, and the migrations ran once.
    let (a, b) = tokio::join!(connect(&db), connect(&db));
    let applied: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM _sqlx_migrations")
        .fetch_one(backend(&db).await.pool())
        .await
        .unwrap();
    let files = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/migrations/postgres"))
        .unwrap()
        .count();
    assert_eq!(applied as usize, files);
    a.submit(&job("a", 0), None, None).await.unwrap();
    assert!(b.get_job("a").await.unwrap().is_some());
    // A connect waits for the migrations' lock: it queues behind a session holding it.
    let holder = backend(&db).await;
    let mut held = holder.pool().acquire().await.unwrap();
    sqlx::query("SELECT pg_advisory_lock($1)")
        .bind(MIGRATION_LOCK_KEY)
        .execute(&mut *held)
        .await
        .unwrap();
    let url = db.url();
    let starting = tokio::spawn(async move { Store::connect(&url, Durability::Normal, 1).await });
    let waiting = "SELECT COUNT(*) FROM pg_locks WHERE locktype = 'advisory' AND NOT granted AND database = (SELECT oid FROM pg_database WHERE datname = current_database()) AND (classid::bigint << 32) + objid::bigint = $1";
    loop {
        let n: i64 = sqlx::query_scalar(waiting)
            .bind(MIGRATION_LOCK_KEY)
            .fetch_one(&mut *held)
            .await
            .unwrap();
        if n == 1 {
            break;
        }
        assert!(
            !starting.is_finished(),
            "the connect did not wait for the lock"
        );
        tokio::task::yield_now().await;
    }
    sqlx::query("SELECT pg_advisory_unlock($1)")
        .bind(MIGRATION_LOCK_KEY)
        .execute(&mut *held)
        .await
        .unwrap();
    starting.await.unwrap().unwrap();
}

#[tokio::test]
async fn an_unreachable_server_fails_at_connect_naming_its_address_and_the_cause() {
    // Port 1 on loopback: nothing listens there, the connection is refused at once.
    let url: DatabaseUrl = "postgres://motor:s3cret@127.0.0.1:1/gear".parse().unwrap();
    let Err(e) = Store::connect(&url, Durability::Full, 2).await else {
        panic!("connected to nothing")
    };
    assert!(matches!(e, StoreError::Connect(_)), "{e:?}");
    let text = e.to_string();
    assert!(
        text.starts_with("cannot connect to PostgreSQL at 127.0.0.1:1/gear: "),
        "{text}"
    );
    assert!(text.len() > "cannot connect to PostgreSQL at 127.0.0.1:1/gear: ".len());
    assert!(!text.contains("s3cret"), "{text}");
}
