//! The hardening tests on PostgreSQL: every test body of `hardening.rs`, each data directory's
//! servers on a fresh database of their own (`common/server.rs` picks the backend by this
//! binary's name).

#[path = "hardening.rs"]
mod hardening;
