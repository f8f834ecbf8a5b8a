//! The openapi_responses tests on PostgreSQL: every test body of `openapi_responses.rs`, each data directory's
//! servers on a fresh database of their own (`common/server.rs` picks the backend by this
//! binary's name).

#[path = "openapi_responses.rs"]
mod openapi_responses;
