-- A record channel without its report: the asset page's reads (a channel's history for the
-- trend and the asset status, a page of records with their channels' indicators) read only
-- this index, not each row's report (a few kilobytes of JSON, so about a page per row).
CREATE INDEX record_channels_summary ON record_channels
    (record_id, channel, position, residual_m2, residual_m4, residual_n, indicators, spectra_path);
