//! [`SharedFiles`] in PostgreSQL: a file is a row of `shared_files` and its content rows of
//! at most [`CHUNK`] bytes in `shared_file_chunks` (`migrations/postgres/0100_shared_files.sql`),
//! written in one transaction (a reader sees the whole file or none) and read chunk by chunk
//! from one snapshot, so memory stays at one chunk whatever the file's size.
//!
//! Why in the database rather than an object store: the deployment already runs and backs
//! up PostgreSQL, the file and the rows that reference it then share one backup and one
//! access control, and the sizes here (records up to the 1 GiB body limit, spectra of a few
//! MB) are well within what chunked `bytea` rows carry.

use std::path::Path;

use sqlx::postgres::PgPool;
use sqlx::Row;
use tokio::io::{AsyncReadExt, AsyncWriteExt};

use super::backend::StoreFuture;
use super::clock::now_ms;
use super::error::StoreError;
use super::shared_files::SharedFiles;

/// The largest content row (bytes).
pub const CHUNK: usize = 4 << 20;

/// Shared files in a PostgreSQL database.
#[derive(Debug, Clone)]
pub struct PgSharedFiles {
    pool: PgPool,
}

impl PgSharedFiles {
    /// Over the store's pool (the schema is migrated with the store's).
    pub fn new(pool: PgPool) -> PgSharedFiles {
        PgSharedFiles { pool }
    }
}

fn file_error(path: &Path, e: std::io::Error) -> StoreError {
    StoreError::File(format!("{}: {e}", path.display()))
}

/// Reads up to `buf.len()` bytes, fewer only at the end of the file.
async fn fill(file: &mut tokio::fs::File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        let m = file.read(&mut buf[n..]).await?;
        if m == 0 {
            break;
        }
        n += m;
    }
    Ok(n)
}

async fn publish(pool: &PgPool, key: &str, path: &Path) -> Result<(), StoreError> {
    let mut file = tokio::fs::File::open(path)
        .await
        .map_err(|e| file_error(path, e))?;
    let mut tx = pool.begin().await?;
    sqlx::query("DELETE FROM shared_files WHERE key = $1")
        .bind(key)
        .execute(&mut *tx)
        .await?;
    sqlx::query("INSERT INTO shared_files (key, bytes, chunks, created_ms) VALUES ($1, 0, 0, $2)")
        .bind(key)
        .bind(now_ms())
        .execute(&mut *tx)
        .await?;
    let mut buf = vec![0u8; CHUNK];
    let (mut seq, mut bytes) = (0i32, 0i64);
    loop {
        let n = fill(&mut file, &mut buf)
            .await
            .map_err(|e| file_error(path, e))?;
        if n == 0 {
            break;
        }
        sqlx::query("INSERT INTO shared_file_chunks (key, seq, data) VALUES ($1, $2, $3)")
            .bind(key)
            .bind(seq)
            .bind(&buf[..n])
            .execute(&mut *tx)
            .await?;
        seq += 1;
        bytes += n as i64;
    }
    sqlx::query("UPDATE shared_files SET bytes = $2, chunks = $3 WHERE key = $1")
        .bind(key)
        .bind(bytes)
        .bind(seq)
        .execute(&mut *tx)
        .await?;
    tx.commit().await?;
    Ok(())
}

async fn fetch(pool: &PgPool, key: &str, to: &Path) -> Result<bool, StoreError> {
    let mut tx = pool.begin().await?;
    sqlx::query("SET TRANSACTION ISOLATION LEVEL REPEATABLE READ READ ONLY")
        .execute(&mut *tx)
        .await?;
    let Some(row) = sqlx::query("SELECT chunks FROM shared_files WHERE key = $1")
        .bind(key)
        .fetch_optional(&mut *tx)
        .await?
    else {
        return Ok(false);
    };
    let chunks: i32 = row.try_get(0)?;
    let part = to.with_extension("fetching");
    let mut file = tokio::fs::File::create(&part)
        .await
        .map_err(|e| file_error(&part, e))?;
    for seq in 0..chunks {
        let row = sqlx::query("SELECT data FROM shared_file_chunks WHERE key = $1 AND seq = $2")
            .bind(key)
            .bind(seq)
            .fetch_one(&mut *tx)
            .await?;
        let data: Vec<u8> = row.try_get(0)?;
        file.write_all(&data)
            .await
            .map_err(|e| file_error(&part, e))?;
    }
    file.flush().await.map_err(|e| file_error(&part, e))?;
    drop(file);
    tx.commit().await?;
    tokio::fs::rename(&part, to)
        .await
        .map_err(|e| file_error(to, e))?;
    Ok(true)
}

impl SharedFiles for PgSharedFiles {
    fn is_local(&self) -> bool {
        false
    }

    fn publish<'a>(&'a self, key: &'a str, path: &'a Path) -> StoreFuture<'a, ()> {
        Box::pin(publish(&self.pool, key, path))
    }

    fn fetch<'a>(&'a self, key: &'a str, to: &'a Path) -> StoreFuture<'a, bool> {
        Box::pin(fetch(&self.pool, key, to))
    }

    fn remove<'a>(&'a self, keys: &'a [String]) -> StoreFuture<'a, ()> {
        Box::pin(async move {
            if keys.is_empty() {
                return Ok(());
            }
            sqlx::query("DELETE FROM shared_files WHERE key = ANY($1)")
                .bind(keys.to_vec())
                .execute(&self.pool)
                .await?;
            Ok(())
        })
    }

    fn keys_before(&self, before_ms: i64) -> StoreFuture<'_, Vec<String>> {
        Box::pin(async move {
            let rows =
                sqlx::query("SELECT key FROM shared_files WHERE created_ms < $1 ORDER BY key")
                    .bind(before_ms)
                    .fetch_all(&self.pool)
                    .await?;
            rows.iter()
                .map(|r| r.try_get::<String, _>(0).map_err(StoreError::from))
                .collect()
        })
    }
}
