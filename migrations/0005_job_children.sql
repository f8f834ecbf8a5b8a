-- Campaigns fan out (docs/service.md, "Campaigns"): each scenario is a job of its own, a
-- child of the campaign's job. The parent waits `running` without a lease while its children
-- run, is queued again to join their results when the last one succeeds, and ends failed or
-- cancelled with the first child that does. Children go with their parent when it is deleted.
ALTER TABLE jobs ADD COLUMN parent_id TEXT REFERENCES jobs (id) ON DELETE CASCADE;
CREATE INDEX jobs_parent ON jobs (parent_id, id) WHERE parent_id IS NOT NULL;
