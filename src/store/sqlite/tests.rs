//! What only the SQLite backend has: its connections' settings.

use super::backend::SqliteBackend;
use super::planner_stability;
use crate::store::durability::Durability;

#[tokio::test]
async fn every_connection_plans_without_looking_at_bound_values() {
    let dir = tempfile::tempdir().unwrap();
    let backend = SqliteBackend::open(&dir.path().join("t.db"), Durability::Normal, 2)
        .await
        .unwrap();
    let mut read = backend.pools().read().await.unwrap();
    assert!(planner_stability::is_enabled(&mut read).await);
    drop(read);
    let mut write = backend.pools().writer().acquire().await.unwrap();
    assert!(planner_stability::is_enabled(&mut write).await);
}
