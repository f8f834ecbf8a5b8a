-- motorgear service store on PostgreSQL: the schema of the SQLite migrations 0001-0004
-- (migrations/*.sql) in one step, with PostgreSQL's types.
--
-- - Times are Unix epoch milliseconds (UTC) as BIGINT; ids are UUIDv7 text.
-- - Every integer the store reads is BIGINT (the program reads them as i64), every real
--   DOUBLE PRECISION, every flag BOOLEAN.
-- - JSON documents (job inputs, results, errors, indicators, reports) are TEXT, not JSONB:
--   JSONB normalises a document (key order, spacing, number spelling), and the store returns
--   exactly the text it was given, as the SQLite backend does.
-- - Text keys are compared and sorted with the "C" collation (bytewise, as SQLite does), so
--   cursors and orders by id, asset and channel are the same whatever the database's locale.
-- - The store runs this under a session advisory lock (src/store/postgres/connect.rs), so
--   processes starting together migrate one after another.

CREATE TABLE jobs (
    id               TEXT COLLATE "C" PRIMARY KEY,
    kind             TEXT COLLATE "C" NOT NULL,
    lane             TEXT COLLATE "C" NOT NULL DEFAULT 'short' CHECK (lane IN ('short', 'long')),
    state            TEXT COLLATE "C" NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    priority         BIGINT NOT NULL DEFAULT 0,
    asset            TEXT COLLATE "C",
    input            TEXT NOT NULL,
    attempts         BIGINT NOT NULL DEFAULT 0,
    max_attempts     BIGINT NOT NULL DEFAULT 3,
    run_at           BIGINT NOT NULL,
    lease_owner      TEXT COLLATE "C",
    lease_until      BIGINT,
    cancel_requested BOOLEAN NOT NULL DEFAULT FALSE,
    progress         DOUBLE PRECISION NOT NULL DEFAULT 0,
    progress_message TEXT,
    error            TEXT,
    created_at       BIGINT NOT NULL,
    started_at       BIGINT,
    finished_at      BIGINT,
    updated_at       BIGINT NOT NULL
);
-- The claim takes the head of the queued jobs by priority (high first), then due time, then
-- age: of either lane, or of the short lane only.
CREATE INDEX jobs_claim ON jobs (priority DESC, run_at, id) WHERE state = 'queued';
CREATE INDEX jobs_claim_lane ON jobs (lane, priority DESC, run_at, id) WHERE state = 'queued';
-- Running jobs by lease end, for the rescue of expired leases.
CREATE INDEX jobs_lease ON jobs (lease_until) WHERE state = 'running';
CREATE INDEX jobs_state ON jobs (state, id);
CREATE INDEX jobs_asset ON jobs (asset, id);
CREATE INDEX jobs_kind ON jobs (kind, id);
-- Queued jobs of an asset, counted against the per-asset queue limit.
CREATE INDEX jobs_queued_asset ON jobs (asset) WHERE state = 'queued';
-- Finished jobs in time order, for the retention rules.
CREATE INDEX jobs_finished ON jobs (finished_at) WHERE finished_at IS NOT NULL;

-- One result per job, written in the same transaction that marks the job succeeded.
CREATE TABLE job_results (
    job_id     TEXT COLLATE "C" PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
    result     TEXT NOT NULL,
    created_at BIGINT NOT NULL
);

-- Idempotency-Key of a POST: same key and route with the same body fingerprint returns the
-- first job; another body is refused.
CREATE TABLE idempotency_keys (
    key         TEXT COLLATE "C" NOT NULL,
    route       TEXT COLLATE "C" NOT NULL,
    fingerprint TEXT NOT NULL,
    job_id      TEXT COLLATE "C" NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    created_at  BIGINT NOT NULL,
    PRIMARY KEY (key, route)
);
CREATE INDEX idempotency_keys_job ON idempotency_keys (job_id);

CREATE TABLE assets (
    name       TEXT COLLATE "C" PRIMARY KEY,
    created_at BIGINT NOT NULL
);

-- A record is one measurement (an upload) of an asset; its analysis job fills record_channels.
CREATE TABLE records (
    id               TEXT COLLATE "C" PRIMARY KEY,
    asset            TEXT COLLATE "C" NOT NULL REFERENCES assets (name),
    job_id           TEXT COLLATE "C" NOT NULL REFERENCES jobs (id),
    measured_at      BIGINT NOT NULL,
    label            TEXT,
    baseline         BOOLEAN NOT NULL DEFAULT FALSE,
    upload_path      TEXT NOT NULL,
    upload_bytes     BIGINT NOT NULL,
    encoder_path     TEXT,
    created_at       BIGINT NOT NULL,
    -- When the retention rule removed the upload of a failed or cancelled record (ms), or NULL.
    upload_purged_at BIGINT
);
-- Chronological scan of an asset's records, covering the baseline flag.
CREATE INDEX records_history ON records (asset, measured_at, id) INCLUDE (baseline);
-- The baseline records of an asset (a few rows per asset).
CREATE INDEX records_baselines ON records (asset, measured_at, id) WHERE baseline;
CREATE INDEX records_job ON records (job_id);

-- Per signal channel of a record: the indicators and the CLI-format record object. (No
-- covering index of the indicators as SQLite has: a B-tree entry is limited to about a third
-- of a page, and PostgreSQL keeps a long report out of line (TOAST), so reading a row
-- without its report does not read the report.)
CREATE TABLE record_channels (
    record_id    TEXT COLLATE "C" NOT NULL REFERENCES records (id) ON DELETE CASCADE,
    channel      TEXT COLLATE "C" NOT NULL,
    position     BIGINT NOT NULL,
    indicators   TEXT NOT NULL,
    residual_m2  DOUBLE PRECISION NOT NULL,
    residual_m4  DOUBLE PRECISION NOT NULL,
    residual_n   BIGINT NOT NULL,
    report       TEXT NOT NULL,
    spectra_path TEXT,
    PRIMARY KEY (record_id, channel)
);
-- A record channel's residual variance without reading its row.
CREATE INDEX record_channels_variance ON record_channels (record_id, channel) INCLUDE (residual_m2);

-- Wakes the workers of every process (LISTEN motorgear_jobs) when a job becomes claimable:
-- inserted queued (a submission), or back to queued (a retry, a release at shutdown, the
-- rescue of an expired lease). A trigger, so no statement that queues a job can forget it;
-- the notification is sent at commit, and PostgreSQL folds the duplicates of a transaction
-- into one.
CREATE FUNCTION motorgear_notify_jobs() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    PERFORM pg_notify('motorgear_jobs', '');
    RETURN NULL;
END
$$;
CREATE TRIGGER jobs_queued_insert AFTER INSERT ON jobs
    FOR EACH ROW WHEN (NEW.state = 'queued') EXECUTE FUNCTION motorgear_notify_jobs();
CREATE TRIGGER jobs_queued_update AFTER UPDATE OF state ON jobs
    FOR EACH ROW WHEN (NEW.state = 'queued' AND OLD.state <> 'queued')
    EXECUTE FUNCTION motorgear_notify_jobs();
