// motorgear dashboard, first script: what the page's address asks for, and its first API
// requests, started while app.js (about 120 KB) is still being fetched and compiled.
//
// The server puts this file inline into index.html's <head> (src/api/dashboard.rs), so it
// runs while the document is parsed, before app.js (deferred) has even arrived; app.js takes
// these requests' answers instead of asking again (`window.motorgearBoot.started`). Without
// it the first request left the page about 40 ms after navigation, after app.js had run,
// and a record page's plots only after that. What it knows is shared with app.js through
// `window.motorgearBoot`, so the routes and paths are written once.
'use strict';

(() => {
  const TOKEN_KEY = 'motorgear-token';
  const ASSETS_KEY = 'motorgear-assets';
  // Whether this tab learnt that the server needs no token (its last /v1/auth said so).
  const OPEN_KEY = 'motorgear-open';

  // Indicator keys (openapi IndicatorKey), in the order an engineer reads them.
  const INDICATORS = [
    ['fm4', 'FM4'], ['m6a', 'M6A'], ['m8a', 'M8A'], ['kurtosis', 'Kurtosis'], ['na4', 'NA4'],
    ['fm0', 'FM0'], ['energy_ratio', 'Energy ratio'], ['crest_factor', 'Crest factor'],
    ['rms', 'RMS (ASA)'], ['rms_raw', 'RMS (raw)'],
  ];
  // Rows of a page of the records table (the address's `rows` chooses another).
  const RECORDS_PAGE = 25;
  const enc = encodeURIComponent;

  // ------------------------------------------------------------ the tab's session storage

  function getToken() {
    try { return sessionStorage.getItem(TOKEN_KEY) || ''; } catch (_) { return ''; }
  }
  function setToken(t) {
    try {
      if (t) sessionStorage.setItem(TOKEN_KEY, t); else sessionStorage.removeItem(TOKEN_KEY);
    } catch (_) { /* storage unavailable */ }
  }
  // Whether the asset was in the tab's last assets listing.
  function knownAsset(name) {
    try { return (JSON.parse(sessionStorage.getItem(ASSETS_KEY) || '[]') || []).includes(name); } catch (_) { return false; }
  }
  function rememberAssets(names) {
    try { sessionStorage.setItem(ASSETS_KEY, JSON.stringify(names)); } catch (_) { /* storage full or off */ }
  }
  function knownOpen() {
    try { return sessionStorage.getItem(OPEN_KEY) === '1'; } catch (_) { return false; }
  }
  function setKnownOpen(open) {
    try {
      if (open) sessionStorage.setItem(OPEN_KEY, '1'); else sessionStorage.removeItem(OPEN_KEY);
    } catch (_) { /* storage unavailable */ }
  }
  function authHeaders() {
    const t = getToken();
    return t ? { Authorization: `Bearer ${t}` } : {};
  }

  // ------------------------------------------------------------ the address

  function parseRoute() {
    let raw = location.hash.replace(/^#/, '');
    if (!raw.startsWith('/')) raw = `/${raw}`;
    const qi = raw.indexOf('?');
    const path = qi >= 0 ? raw.slice(0, qi) : raw;
    const query = new URLSearchParams(qi >= 0 ? raw.slice(qi + 1) : '');
    let parts;
    try { parts = path.split('/').filter(Boolean).map(decodeURIComponent); } catch (_) { return { page: 'notfound', query }; }
    if (parts.length === 0) return { page: 'assets', query };
    if (parts[0] === 'assets' && parts.length === 1) return { page: 'assets', query };
    if (parts[0] === 'assets' && parts.length === 2) return { page: 'asset', asset: parts[1], query };
    if (parts[0] === 'assets' && parts.length === 4 && parts[2] === 'records') {
      return { page: 'record', asset: parts[1], id: parts[3], query };
    }
    if (parts[0] === 'jobs' && parts.length === 1) return { page: 'jobs', query };
    if (parts[0] === 'jobs' && parts.length === 2) return { page: 'job', id: parts[1], query };
    return { page: 'notfound', query };
  }

  // What the asset page's address asks for: the indicator shown, the channel (null: the
  // asset's first), rows per page (1 to 1000, else RECORDS_PAGE).
  function assetView(query) {
    const ind = query.get('indicator');
    const rows = query.get('rows') || '';
    return {
      indicator: INDICATORS.some(([k]) => k === ind) ? ind : 'fm4',
      channel: query.get('channel') || null,
      pageRows: /^[0-9]{1,4}$/.test(rows) && +rows >= 1 && +rows <= 1000 ? +rows : RECORDS_PAGE,
    };
  }

  // ------------------------------------------------------------ API paths

  // The asset page's trend: the indicator shown, with FM4 and M6A (the status columns).
  function assetTrendPath(asset, indicator, channel, extra) {
    const q = new URLSearchParams();
    for (const k of [indicator, 'fm4', 'm6a'].filter((x, i, arr) => arr.indexOf(x) === i)) q.append('indicator', k);
    if (channel) q.set('channel', channel);
    // The page draws the points and reads no NA4 series.
    q.set('na4', 'false');
    for (const [k, v] of Object.entries(extra || {})) q.set(k, v);
    return `/v1/assets/${enc(asset)}/trend?${q}`;
  }

  // One page of the records table: newest first, continuing towards older records.
  function assetRecordsPath(asset, cursor, rows) {
    const q = new URLSearchParams({ limit: String(rows), order: 'desc' });
    if (cursor) q.set('cursor', cursor);
    return `/v1/assets/${enc(asset)}/records?${q}`;
  }

  function jobsFilter(query) {
    return { state: query.get('state') || '', kind: query.get('kind') || '', parent: query.get('parent') || '', limit: Number(query.get('limit')) || 25 };
  }

  function jobsPath(st) {
    const q = new URLSearchParams({ limit: String(st.limit) });
    if (st.state) q.set('state', st.state);
    if (st.kind) q.set('kind', st.kind);
    if (st.parent) q.set('parent', st.parent);
    return `/v1/jobs?${q}`;
  }

  // The first GETs a page makes: an asset page's trend and first records page too, when
  // the asset existed at the tab's last look at the assets (a new asset would answer them
  // 404).
  function firstRequests(r) {
    if (r.page === 'assets') return ['/v1/assets'];
    if (r.page === 'asset') {
      if (!knownAsset(r.asset)) return ['/v1/assets'];
      const v = assetView(r.query);
      return ['/v1/assets', assetTrendPath(r.asset, v.indicator, v.channel), assetRecordsPath(r.asset, null, v.pageRows)];
    }
    if (r.page === 'record') return [recordPath(r.asset, r.id)];
    if (r.page === 'jobs') return [jobsPath(jobsFilter(r.query))];
    if (r.page === 'job') return [`/v1/jobs/${enc(r.id)}`];
    return [];
  }

  function recordPath(asset, id) { return `/v1/assets/${enc(asset)}/records/${enc(id)}`; }

  // The channel a record page shows: the address's, if the record has it, else its first.
  function recordChannel(rec, query) {
    const channels = (rec.channels || []).map((c) => c.channel);
    return channels.includes(query.get('channel')) ? query.get('channel') : channels[0] || null;
  }

  // A record channel's current IRatios: the trend point of this record alone (`from` and
  // `to` at its measurement time, the server evaluating the whole history).
  function recordTrendPath(asset, rec, channel) {
    const q = new URLSearchParams({ indicator: INDICATORS.map(([k]) => k).join(','), channel, from: rec.measured_at, to: rec.measured_at });
    return `/v1/assets/${enc(asset)}/trend?${q}`;
  }

  // The record page's plots of a channel (the spectra in Hz only with a sample rate).
  function recordPlotKinds(report) {
    return ['waveforms', 'amplitude', 'order', 'psd'].filter((k) => (k !== 'amplitude' && k !== 'psd') || (report && report.fs_hz));
  }
  function recordPlotPath(asset, id, channel, kind, log) {
    const q = new URLSearchParams({ kind, channel });
    if (log && kind !== 'waveforms') q.set('log', 'true');
    return `${recordPath(asset, id)}/plot.svg?${q}`;
  }

  // What a record page asks for once it has the record, when its analysis succeeded: the
  // job, the channel's current IRatios and its plots (and the thresholds, with the assets,
  // when the page has none yet).
  function recordRequests(r, rec, withAssets) {
    if (!rec || !rec.job || rec.job.state !== 'succeeded' || !(rec.channels || []).length) return [];
    const channel = recordChannel(rec, r.query);
    const chan = rec.channels.find((c) => c.channel === channel);
    const log = r.query.get('log') === 'true';
    return [`/v1/jobs/${enc(rec.job.id)}`, withAssets ? '/v1/assets' : null, recordTrendPath(r.asset, rec, channel)]
      .concat(recordPlotKinds(chan.report).map((k) => recordPlotPath(r.asset, rec.id, channel, k, log)))
      .filter(Boolean);
  }

  // A GET as app.js makes it (the token, no cookies); the Response promise.
  function get(path) {
    const p = fetch(path, { headers: authHeaders(), credentials: 'omit' });
    p.catch(() => {});
    return p;
  }

  // The token check (/v1/auth is open: without a valid token it answers scope null) and,
  // when the page's requests cannot be refused for want of a token (the tab holds one, or
  // this server needs none), those requests too: `early` maps each path to its Response
  // promise, and `ready` settles once every request that can be started is (a record
  // page's second round goes out when the record arrives). app.js takes these answers
  // instead of asking again.
  function start() {
    const r = parseRoute();
    const early = new Map();
    let ready = Promise.resolve();
    if (getToken() || knownOpen()) {
      for (const path of firstRequests(r)) early.set(path, get(path));
      if (r.page === 'record') {
        ready = early.get(recordPath(r.asset, r.id))
          .then((resp) => (resp.ok ? resp.clone().json() : null))
          .then((rec) => { for (const path of recordRequests(r, rec, true)) early.set(path, get(path)); })
          .catch(() => {});
      }
    }
    return { hash: location.hash, auth: get('/v1/auth'), early, ready };
  }

  window.motorgearBoot = {
    INDICATORS, RECORDS_PAGE, ASSETS_KEY,
    getToken, setToken, knownAsset, rememberAssets, knownOpen, setKnownOpen, authHeaders,
    parseRoute, assetView, assetTrendPath, assetRecordsPath, jobsFilter, jobsPath,
    recordPath, recordChannel, recordTrendPath, recordPlotKinds, recordPlotPath, start,
    started: start(),
  };
})();
