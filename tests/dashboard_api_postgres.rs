//! The dashboard_api tests on PostgreSQL: every test body of `dashboard_api.rs`, each data directory's
//! servers on a fresh database of their own (`common/server.rs` picks the backend by this
//! binary's name).

#[path = "dashboard_api.rs"]
mod dashboard_api;
