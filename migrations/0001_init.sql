-- motorgear service store: durable job queue, results, idempotency keys, assets and records.
-- Times are Unix epoch milliseconds (UTC); ids are UUIDv7 text (time-ordered, used as cursors).

CREATE TABLE jobs (
    id               TEXT PRIMARY KEY,
    kind             TEXT NOT NULL,
    state            TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    priority         INTEGER NOT NULL DEFAULT 0,
    asset            TEXT,
    input            TEXT NOT NULL,
    attempts         INTEGER NOT NULL DEFAULT 0,
    max_attempts     INTEGER NOT NULL DEFAULT 3,
    run_at           INTEGER NOT NULL,
    lease_owner      TEXT,
    lease_until      INTEGER,
    cancel_requested INTEGER NOT NULL DEFAULT 0,
    progress         REAL NOT NULL DEFAULT 0,
    progress_message TEXT,
    error            TEXT,
    created_at       INTEGER NOT NULL,
    started_at       INTEGER,
    finished_at      INTEGER,
    updated_at       INTEGER NOT NULL
);
-- The claim scans queued jobs by priority (high first), then due time, then age.
CREATE INDEX jobs_claim ON jobs (state, priority DESC, run_at, id);
CREATE INDEX jobs_lease ON jobs (state, lease_until);
CREATE INDEX jobs_asset ON jobs (asset, id);
CREATE INDEX jobs_kind ON jobs (kind, id);

-- One result per job, written in the same transaction that marks the job succeeded.
CREATE TABLE job_results (
    job_id     TEXT PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    result     TEXT NOT NULL,
    created_at INTEGER NOT NULL
);

-- Idempotency-Key of a POST: same key and route with the same body fingerprint returns the
-- first job; another body is refused.
CREATE TABLE idempotency_keys (
    key         TEXT NOT NULL,
    route       TEXT NOT NULL,
    fingerprint TEXT NOT NULL,
    job_id      TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    created_at  INTEGER NOT NULL,
    PRIMARY KEY (key, route)
);

CREATE TABLE assets (
    name       TEXT PRIMARY KEY,
    created_at INTEGER NOT NULL
);

-- A record is one measurement (an upload) of an asset; its analysis job fills record_channels.
CREATE TABLE records (
    id          TEXT PRIMARY KEY,
    asset       TEXT NOT NULL REFERENCES assets (name),
    job_id      TEXT NOT NULL REFERENCES jobs (id),
    measured_at INTEGER NOT NULL,
    label       TEXT,
    baseline    INTEGER NOT NULL DEFAULT 0,
    upload_path TEXT NOT NULL,
    upload_bytes INTEGER NOT NULL,
    encoder_path TEXT,
    created_at  INTEGER NOT NULL
);
CREATE INDEX records_asset_time ON records (asset, measured_at, id);
CREATE INDEX records_job ON records (job_id);

-- Per signal channel of a record: the indicators and the CLI-format record object.
CREATE TABLE record_channels (
    record_id    TEXT NOT NULL REFERENCES records (id) ON DELETE CASCADE,
    channel      TEXT NOT NULL,
    position     INTEGER NOT NULL,
    indicators   TEXT NOT NULL,
    residual_m2  REAL NOT NULL,
    residual_m4  REAL NOT NULL,
    residual_n   INTEGER NOT NULL,
    report       TEXT NOT NULL,
    spectra_path TEXT,
    PRIMARY KEY (record_id, channel)
);
