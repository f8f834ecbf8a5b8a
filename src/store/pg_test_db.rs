//! A fresh PostgreSQL database per test: created on the server of
//! `MOTORGEAR_TEST_PG_ADMIN_URL` (default `postgres://postgres@127.0.0.1:5432/test`),
//! dropped when the guard is dropped, even by a failing test.

use std::str::FromStr;

use sqlx::postgres::PgConnectOptions;
use sqlx::{ConnectOptions, Connection};

use super::database_url::DatabaseUrl;

/// The server's administration URL when the environment does not give one.
const DEFAULT_ADMIN_URL: &str = "postgres://postgres@127.0.0.1:5432/test";

/// The environment variable that overrides it.
const ADMIN_URL_VAR: &str = "MOTORGEAR_TEST_PG_ADMIN_URL";

/// A database created for one test, dropped (`WITH (FORCE)`, closing the connections still
/// open to it) when this is dropped.
pub(crate) struct PgTestDb {
    admin: String,
    name: String,
}

impl PgTestDb {
    /// Creates `motorgear_t_<uuid>`.
    pub(crate) async fn create() -> PgTestDb {
        let admin = std::env::var(ADMIN_URL_VAR).unwrap_or_else(|_| DEFAULT_ADMIN_URL.into());
        let name = format!("motorgear_t_{}", uuid::Uuid::now_v7().simple());
        run_admin(&admin, &format!("CREATE DATABASE {name}")).await;
        PgTestDb { admin, name }
    }

    /// The URL of the test's database: the administration URL with its database replaced.
    pub(crate) fn url(&self) -> DatabaseUrl {
        let (head, query) = match self.admin.split_once('?') {
            Some((h, q)) => (h, format!("?{q}")),
            None => (self.admin.as_str(), String::new()),
        };
        let authority_end = head.find("://").map_or(0, |i| i + 3);
        let server = match head[authority_end..].find('/') {
            Some(i) => &head[..authority_end + i],
            None => head,
        };
        format!("{server}/{}{query}", self.name)
            .parse()
            .expect("the test database's URL parses")
    }
}

/// Runs one statement on the administration database.
async fn run_admin(admin: &str, sql: &str) {
    let options = PgConnectOptions::from_str(admin)
        .unwrap_or_else(|e| panic!("{ADMIN_URL_VAR}={admin} does not parse: {e}"));
    let mut conn = options.connect().await.unwrap_or_else(|e| {
        panic!("the test PostgreSQL ({ADMIN_URL_VAR}, default {DEFAULT_ADMIN_URL}) does not answer: {e}")
    });
    sqlx::raw_sql(sqlx::AssertSqlSafe(sql.to_string()))
        .execute(&mut conn)
        .await
        .unwrap_or_else(|e| panic!("{sql}: {e}"));
    let _ = conn.close().await;
}

impl Drop for PgTestDb {
    /// Drops the database from a thread of its own with its own runtime: a test's runtime
    /// may be shutting down (or be the current thread's), and a panicking test still
    /// cleans up.
    fn drop(&mut self) {
        let admin = self.admin.clone();
        let sql = format!("DROP DATABASE IF EXISTS {} WITH (FORCE)", self.name);
        let dropped = std::thread::spawn(move || {
            tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .expect("a runtime for the test database's drop")
                .block_on(run_admin(&admin, &sql));
        })
        .join();
        if dropped.is_err() && !std::thread::panicking() {
            panic!("the test database {} could not be dropped", self.name);
        }
    }
}
