//! The service end to end on PostgreSQL: every test body of `service.rs`, each data
//! directory's servers on a fresh database of their own (`common/server.rs` picks the
//! backend by this binary's name), so both stores keep the same promises.

#[path = "service.rs"]
mod service;
