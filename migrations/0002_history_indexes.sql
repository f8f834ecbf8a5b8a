-- Indexes for finishing an analysis against an asset's history without reading every
-- record (Store::placement): the chronological scan reads only these indexes.
DROP INDEX records_asset_time;
-- Chronological scan of an asset's records, covering the baseline flag.
CREATE INDEX records_history ON records (asset, measured_at, id, baseline);
-- The baseline records of an asset (a few rows per asset).
CREATE INDEX records_baselines ON records (asset, measured_at, id) WHERE baseline = 1;
-- A record channel's residual variance without reading its report.
CREATE INDEX record_channels_variance ON record_channels (record_id, channel, residual_m2);
