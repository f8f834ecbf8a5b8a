-- The files several processes share (store/postgres_files.rs): uploads, spectra and
-- simulated series, each under its key (`uploads/{record}.csv`), in chunks of at most
-- 4 MiB so that neither side ever holds a whole file in memory.
CREATE TABLE shared_files (
    key TEXT PRIMARY KEY,
    bytes BIGINT NOT NULL,
    chunks INTEGER NOT NULL,
    created_ms BIGINT NOT NULL
);

CREATE TABLE shared_file_chunks (
    key TEXT NOT NULL REFERENCES shared_files (key) ON DELETE CASCADE,
    seq INTEGER NOT NULL,
    data BYTEA NOT NULL,
    PRIMARY KEY (key, seq)
);

-- Stored as they come: CSV and JSON would compress, but pglz costs more CPU per byte than
-- the upload path has (a 1 GiB record), and the retention rule bounds the space.
ALTER TABLE shared_file_chunks ALTER COLUMN data SET STORAGE EXTERNAL;
