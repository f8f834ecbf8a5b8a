-- Campaigns fan out: the SQLite migration 0005 (migrations/0005_job_children.sql). Each
-- scenario is a job of its own, a child of the campaign's job; children go with their
-- parent when it is deleted.
ALTER TABLE jobs ADD COLUMN parent_id TEXT COLLATE "C" REFERENCES jobs (id) ON DELETE CASCADE;
CREATE INDEX jobs_parent ON jobs (parent_id, id) WHERE parent_id IS NOT NULL;
