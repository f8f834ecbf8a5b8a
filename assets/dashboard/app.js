// motorgear dashboard: plain ES2020, no dependencies. Every string that comes from the API
// or the user is put into the page as text (textContent / text nodes), never as HTML.
'use strict';

(() => {
  // Shared with boot.js, which runs first (the routes, the API paths, the tab's storage).
  const {
    INDICATORS, RECORDS_PAGE, getToken, setToken, knownAsset, rememberAssets, knownOpen,
    setKnownOpen, authHeaders, parseRoute, assetView, assetTrendPath, assetRecordsPath,
    jobsFilter, jobsPath, recordPath, recordChannel, recordTrendPath, recordPlotKinds,
    recordPlotPath, start,
  } = window.motorgearBoot;
  const SVGNS = 'http://www.w3.org/2000/svg';

  const IND_NAME = Object.fromEntries(INDICATORS);
  const IND_HELP = {
    fm4: 'm4/m2² of the difference signal',
    m6a: 'm6/m2³ of the difference signal',
    m8a: 'm8/m2⁴ of the difference signal',
    kurtosis: 'm4/m2² of the synchronous average',
    na4: 'residual m4 over the mean residual variance of the history',
    fm0: 'peak-to-peak(ASA) / Σ mesh-harmonic amplitudes',
    energy_ratio: 'RMS(difference) / RMS(regular)',
    crest_factor: 'max|ASA| / RMS(ASA)',
    rms: 'RMS of the ASA (signal units)',
    rms_raw: 'RMS of the raw channel (signal units)',
  };
  const PRESETS = [
    ['g0', 'decoupled', 'healthy gear'],
    ['g25', 'decoupled', 'root crack 25 %'],
    ['g50', 'decoupled', 'root crack 50 %'],
    ['g75', 'decoupled', 'root crack 75 %'],
    ['b0g0', 'coupled', 'healthy cage, healthy gear'],
    ['b1g0', 'coupled', '1 broken bar, healthy gear'],
    ['b1g25', 'coupled', '1 broken bar, crack 25 %'],
    ['b1g75', 'coupled', '1 broken bar, crack 75 %'],
    ['b0g25', 'coupled', 'healthy cage, crack 25 %'],
    ['b0g75', 'coupled', 'healthy cage, crack 75 %'],
  ];
  const JOB_STATES = ['queued', 'running', 'succeeded', 'failed', 'cancelled'];
  // The public job kinds (a server run for its own tests has others: the address's `kind`
  // may name one, and the filter then offers it too).
  const JOB_KINDS = ['analyze', 'simulate', 'campaign', 'campaign-scenario'];
  const FINAL = new Set(['succeeded', 'failed', 'cancelled']);
  const ASSET_RE = /^[A-Za-z0-9_-][A-Za-z0-9._-]{0,127}$/;
  const PAGE_SIZES = [25, 50, 100, 200];
  // Trend points drawn as circles (each focusable) up to this many; as paths beyond.
  const DENSE_POINTS = 300;

  // early: the page's first requests (boot.js `start`), path → Response promise, each
  // taken once by api(); earlyReady: settles once all of them have been started.
  const app = { auth: null, thresholds: null, ctx: null, early: new Map(), earlyReady: Promise.resolve() };

  // ---------------------------------------------------------------- DOM helpers

  // Appends children (nested arrays flattened; null, undefined and false skipped; anything
  // that is not a node as a text node).
  function appendKid(el, k) {
    if (k === null || k === undefined || k === false) return;
    if (Array.isArray(k)) { for (const x of k) appendKid(el, x); return; }
    el.appendChild(k instanceof Node ? k : document.createTextNode(String(k)));
  }

  function append(el, kids) {
    for (const k of kids) appendKid(el, k);
    return el;
  }

  // h('tag', {props}, ...children). Props are set as DOM properties (text, className, ...)
  // or attributes; `on<event>` adds a listener. Children that are not nodes become text.
  function h(tag, props, ...kids) {
    const el = document.createElement(tag);
    if (props) {
      for (const k in props) {
        const v = props[k];
        if (v === undefined || v === null || v === false) continue;
        if (k === 'class') el.className = Array.isArray(v) ? v.filter(Boolean).join(' ') : v;
        else if (k === 'text') el.textContent = String(v);
        else if (k === 'dataset') Object.assign(el.dataset, v);
        else if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
        else if (k === 'style') throw new Error('no inline styles');
        else if (k in el && typeof el[k] !== 'function' && k !== 'list' && k !== 'form') el[k] = v;
        else el.setAttribute(k, v === true ? '' : String(v));
      }
    }
    return append(el, kids);
  }

  function s(tag, attrs, ...kids) {
    const el = document.createElementNS(SVGNS, tag);
    if (attrs) {
      for (const k in attrs) {
        const v = attrs[k];
        if (v === undefined || v === null || v === false) continue;
        el.setAttribute(k, String(v));
      }
    }
    return append(el, kids);
  }

  function clear(el) { while (el.firstChild) el.removeChild(el.firstChild); return el; }
  const $ = (sel, root = document) => root.querySelector(sel);
  const enc = encodeURIComponent;

  // ---------------------------------------------------------------- formatting

  function fmtNum(v, digits = 3) {
    if (v === null || v === undefined || typeof v !== 'number' || !Number.isFinite(v)) return '—';
    if (v === 0) return '0';
    const a = Math.abs(v);
    if (a >= 1e6 || a < 1e-3) return v.toExponential(digits - 1).replace('e+', 'e');
    if (a >= 10 ** digits) return String(Math.round(v));
    return v.toPrecision(digits);
  }

  function fmtPct(v) {
    if (v === null || v === undefined || !Number.isFinite(v)) return '—';
    const a = Math.abs(v);
    let t = a < 10 ? a.toFixed(1) : a < 1e9 ? String(Math.round(a)) : a.toExponential(2).replace('e+', 'e');
    if (Number(t) === 0) return '0 %';
    return (v > 0 ? '+' : '-') + t + ' %';
  }

  function pad2(n) { return String(n).padStart(2, '0'); }

  // ISO/RFC 3339 → "YYYY-MM-DD HH:MM:SS" in UTC.
  function fmtTime(iso) {
    if (!iso) return '—';
    const d = new Date(iso);
    if (Number.isNaN(d.getTime())) return String(iso);
    return `${d.getUTCFullYear()}-${pad2(d.getUTCMonth() + 1)}-${pad2(d.getUTCDate())} ` +
      `${pad2(d.getUTCHours())}:${pad2(d.getUTCMinutes())}:${pad2(d.getUTCSeconds())}`;
  }

  function fmtAgo(iso) {
    if (!iso) return '';
    const s = (Date.now() - Date.parse(iso)) / 1000;
    if (!Number.isFinite(s)) return '';
    if (s < 0) return 'in the future';
    if (s < 60) return `${Math.round(s)} s ago`;
    if (s < 3600) return `${Math.round(s / 60)} min ago`;
    if (s < 86400) return `${Math.round(s / 3600)} h ago`;
    return `${Math.round(s / 86400)} d ago`;
  }

  function fmtDuration(sec) {
    if (sec === null || sec === undefined || !Number.isFinite(sec)) return '—';
    if (sec < 1) return `${Math.round(sec * 1000)} ms`;
    if (sec < 60) return `${sec.toFixed(sec < 10 ? 1 : 0)} s`;
    if (sec < 3600) return `${Math.floor(sec / 60)} min ${Math.round(sec % 60)} s`;
    return `${Math.floor(sec / 3600)} h ${Math.round((sec % 3600) / 60)} min`;
  }

  function fmtBytes(n) {
    if (!Number.isFinite(n)) return '—';
    if (n < 1024) return `${n} B`;
    if (n < 1024 ** 2) return `${(n / 1024).toFixed(1)} KiB`;
    if (n < 1024 ** 3) return `${(n / 1024 ** 2).toFixed(1)} MiB`;
    return `${(n / 1024 ** 3).toFixed(2)} GiB`;
  }

  function shortId(id) { return id ? `…${String(id).slice(-8)}` : '—'; }

  // The IRatio level of a value against the server's thresholds.
  function iratioLevel(p) {
    const t = app.thresholds;
    if (p === null || p === undefined || !Number.isFinite(p) || !t) return '';
    if (p >= t.iratio_alarm_percent) return 'lvl-alarm';
    if (p >= t.iratio_warning_percent) return 'lvl-warning';
    return '';
  }

  function statusBadge(status) {
    const st = ['ok', 'warning', 'alarm', 'unknown'].includes(status) ? status : 'unknown';
    return h('span', { class: `status status-${st}` }, h('span', { class: 'dot', 'aria-hidden': 'true' }), st);
  }

  function stateBadge(state) {
    return h('span', { class: `state state-${state}` }, state);
  }

  // ---------------------------------------------------------------- token and API

  class ApiError extends Error {
    constructor(status, problem) {
      super((problem && problem.detail) || `HTTP ${status}`);
      this.status = status;
      this.title = (problem && problem.title) || `HTTP ${status}`;
      this.detail = (problem && problem.detail) || '';
      this.field = (problem && problem.field) || null;
    }
  }

  async function readProblem(resp) {
    const ct = resp.headers.get('content-type') || '';
    try {
      if (ct.includes('json')) return await resp.json();
      const text = await resp.text();
      return { title: `HTTP ${resp.status}`, detail: text.slice(0, 500) || resp.statusText };
    } catch (_) {
      return { title: `HTTP ${resp.status}`, detail: resp.statusText };
    }
  }

  function problemFromXhr(xhr) {
    try {
      const p = JSON.parse(xhr.responseText);
      if (p && typeof p === 'object') return p;
    } catch (_) { /* not JSON */ }
    return { title: `HTTP ${xhr.status}`, detail: (xhr.responseText || xhr.statusText || '').slice(0, 500) };
  }

  // fetch with the token; throws ApiError for non-2xx (a 401 also drops the token and
  // brings back the prompt). opts: method, json, body, signal, raw (return the Response).
  async function api(path, opts = {}) {
    // A request of the page's first ones (route): its answer, once. A 401 there (a token
    // that has just become invalid) asks again, to be handled as any other.
    const early = app.early.get(path);
    if (early && !opts.method && opts.json === undefined && opts.body === undefined) {
      app.early.delete(path);
      return answer(early, Object.assign({}, opts, { noAuthRedirect: true }))
        .catch((e) => { if (e && e.status === 401) return api(path, opts); throw e; });
    }
    const headers = Object.assign({}, authHeaders(), opts.headers || {});
    let body = opts.body;
    if (opts.json !== undefined) {
      headers['Content-Type'] = 'application/json';
      body = JSON.stringify(opts.json);
    }
    return answer(fetch(path, { method: opts.method || 'GET', headers, body, signal: opts.signal, credentials: 'omit' }), opts);
  }

  // A fetch's answer as api() gives it: the JSON (or the Response with opts.raw), an
  // ApiError for a non-2xx or no answer.
  async function answer(request, opts) {
    let resp;
    try {
      resp = await request;
    } catch (e) {
      if (e && e.name === 'AbortError') throw e;
      throw new ApiError(0, { title: 'Network error', detail: `the server did not answer (${e && e.message})` });
    }
    if (!resp.ok) {
      const p = await readProblem(resp);
      if (resp.status === 401 && !opts.noAuthRedirect) unauthorized(p);
      throw new ApiError(resp.status, p);
    }
    if (opts.raw) return resp;
    if (resp.status === 204) return null;
    return resp.json();
  }

  function unauthorized(problem) {
    const had = !!getToken();
    setToken('');
    app.auth = null;
    app.authMessage = had ? 'The token was refused (or has expired). Enter a valid token.' :
      ((problem && problem.detail) || 'This server needs an API token.');
    // Re-route on the next tick so the caller's rejection is handled first.
    setTimeout(route, 0);
  }

  const canWrite = () => !!(app.auth && app.auth.scope === 'write');

  // ---------------------------------------------------------------- page context

  // Each rendered page owns a context: an abort signal for its requests, its timers, its
  // blob URLs. Navigating disposes it.
  function newContext() {
    const ac = new AbortController();
    const ctx = {
      alive: true,
      signal: ac.signal,
      timers: new Set(),
      blobs: new Set(),
      cleanups: [],
      later(fn, ms) {
        const id = setTimeout(() => { ctx.timers.delete(id); if (ctx.alive) fn(); }, ms);
        ctx.timers.add(id);
        return id;
      },
      blobUrl(blob) {
        const u = URL.createObjectURL(blob);
        ctx.blobs.add(u);
        return u;
      },
      revoke(u) {
        if (u && ctx.blobs.has(u)) { URL.revokeObjectURL(u); ctx.blobs.delete(u); }
      },
      dispose() {
        ctx.alive = false;
        ac.abort();
        for (const id of ctx.timers) clearTimeout(id);
        ctx.timers.clear();
        for (const u of ctx.blobs) URL.revokeObjectURL(u);
        ctx.blobs.clear();
        for (const f of ctx.cleanups) { try { f(); } catch (_) { /* ignore */ } }
      },
    };
    return ctx;
  }

  // Runs an async handler, reporting failures (never an unhandled rejection).
  function guard(ctx, fn, where) {
    return (...args) => {
      Promise.resolve().then(() => fn(...args)).catch((e) => report(ctx, e, where));
    };
  }

  function report(ctx, e, where) {
    if (e && e.name === 'AbortError') return;
    if (ctx && !ctx.alive) return;
    if (e && e.status === 401) return; // the prompt is coming
    if (!(e instanceof ApiError)) console.warn(e); // eslint-disable-line no-console
    notify(e, where);
  }

  function errorBox(e, where) {
    const title = e instanceof ApiError ? `${e.title}${e.status ? ` (${e.status})` : ''}` : 'Error';
    const detail = e instanceof ApiError ? e.detail : String((e && e.message) || e);
    return h('div', { class: 'error-box', role: 'alert' },
      h('div', { class: 'error-title' }, where ? `${where}: ${title}` : title),
      detail ? h('div', { class: 'error-detail' }, detail) : null,
      e instanceof ApiError && e.field ? h('div', { class: 'error-field' }, 'field: ', h('code', null, e.field)) : null);
  }

  function notify(e, where) {
    const box = errorBox(e, where);
    const close = h('button', { type: 'button', class: 'close', 'aria-label': 'Dismiss', text: '×' });
    close.addEventListener('click', () => box.remove());
    box.prepend(close);
    $('#notices').append(box);
    setTimeout(() => box.remove(), 15000);
  }

  // A file download through fetch (the token cannot go in a URL).
  async function download(ctx, path, filename) {
    const resp = await api(path, { raw: true, signal: ctx.signal });
    const blob = await resp.blob();
    const url = URL.createObjectURL(blob);
    const a = h('a', { href: url, download: filename, class: 'hidden' });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 30000);
  }

  function downloadLink(ctx, label, path, filename, id) {
    const a = h('a', { href: '#', class: 'btn btn-small', id, role: 'button' }, '⤓ ', label);
    a.addEventListener('click', (ev) => {
      ev.preventDefault();
      guard(ctx, () => download(ctx, path, filename), `Download ${label}`)();
    });
    return a;
  }

  // ---------------------------------------------------------------- chrome

  function renderAuthArea() {
    const box = clear($('#auth'));
    if (!app.auth) return;
    const scope = app.auth.scope;
    box.append(h('span', { class: `scope scope-${scope}`, title: app.auth.tokens_required ? 'scope of your token' : 'no tokens configured on this server' },
      scope === 'write' ? 'read · write' : 'read only'));
    if (app.auth.tokens_required) {
      const b = h('button', { type: 'button', class: 'btn btn-ghost btn-small', id: 'sign-out', text: 'Sign out' });
      b.addEventListener('click', () => { setToken(''); app.auth = null; app.authMessage = 'Signed out.'; route(); });
      box.append(b);
    }
  }

  function setNav(page) {
    for (const a of document.querySelectorAll('#nav a')) {
      const on = (a.dataset.nav === 'assets' && ['assets', 'asset', 'record'].includes(page)) ||
        (a.dataset.nav === 'jobs' && ['jobs', 'job'].includes(page));
      a.classList.toggle('active', on);
    }
  }

  function breadcrumb(...items) {
    const nav = h('nav', { class: 'breadcrumb', 'aria-label': 'Breadcrumb' });
    items.forEach((it, i) => {
      if (i) nav.append(h('span', { class: 'sep', 'aria-hidden': 'true' }, '›'));
      nav.append(it.href ? h('a', { href: it.href }, it.text) : h('span', { class: 'current' }, it.text));
    });
    return nav;
  }

  function panel(title, ...kids) {
    return h('section', { class: 'panel' },
      title ? h('div', { class: 'panel-head' }, ...(Array.isArray(title) ? title : [h('h2', null, title)])) : null,
      h('div', { class: 'panel-body' }, ...kids));
  }

  function assetHref(a) { return `#/assets/${enc(a)}`; }
  function recordHref(a, id) { return `#/assets/${enc(a)}/records/${enc(id)}`; }
  function jobHref(id) { return `#/jobs/${enc(id)}`; }

  // ---------------------------------------------------------------- router

  // Replaces the hash's query without a re-render (no hashchange for replaceState).
  function setQuery(params) {
    const r = location.hash.replace(/^#/, '');
    const base = r.split('?')[0] || '/';
    const q = new URLSearchParams();
    for (const [k, v] of Object.entries(params)) if (v !== null && v !== undefined && v !== '') q.set(k, v);
    const qs = q.toString();
    history.replaceState(null, '', `#${base}${qs ? `?${qs}` : ''}`);
  }

  let routeSeq = 0;
  async function route() {
    const seq = ++routeSeq;
    if (app.ctx) app.ctx.dispose();
    const ctx = newContext();
    app.ctx = ctx;
    hideTooltip();
    const main = $('#main');
    const r = parseRoute();
    setNav(r.page);
    app.early = new Map();
    app.earlyReady = Promise.resolve();
    // boot.js's requests, when this is the address it started them for.
    const boot = window.motorgearBoot.started;
    window.motorgearBoot.started = null;
    if (!app.auth) {
      // The token check, and beside it (instead of after it) the page's first requests,
      // when they cannot be refused for want of a token: the tab holds one (only a token
      // that has just become invalid then gets a 401), or this server needs none.
      const started = boot && boot.hash === location.hash ? boot : start();
      app.early = started.early;
      app.earlyReady = started.ready;
      try {
        // /v1/auth is open: without a valid token it answers scope null (no 401 to log).
        const who = await answer(started.auth, { noAuthRedirect: true });
        if (seq !== routeSeq) return;
        setKnownOpen(who.tokens_required === false);
        if (!who.scope) {
          if (getToken()) { setToken(''); app.authMessage = 'The stored token is no longer valid; sign in again.'; }
          renderAuthArea(); renderTokenPrompt(ctx, main); return;
        }
        app.auth = who;
        app.authMessage = '';
      } catch (e) {
        if (seq !== routeSeq) return;
        if (e && e.status === 401) { renderAuthArea(); renderTokenPrompt(ctx, main); return; }
        if (e && e.name === 'AbortError') return;
        clear(main).append(h('h1', null, 'motorgear'), errorBox(e, 'Cannot reach the API'));
        return;
      }
      if (seq !== routeSeq) return;
    }
    renderAuthArea();
    clear(main);
    main.append(h('p', { class: 'muted loading' }, 'Loading…'));
    const pages = { assets: pageAssets, asset: pageAsset, record: pageRecord, jobs: pageJobs, job: pageJob };
    const fn = pages[r.page];
    if (!fn) {
      clear(main).append(h('h1', null, 'Not found'), h('p', null, 'No such page. ', h('a', { href: '#/' }, 'Back to the assets.')));
      return;
    }
    document.title = 'motorgear';
    try {
      await fn(ctx, main, r);
    } catch (e) {
      if (!ctx.alive || (e && (e.name === 'AbortError' || e.status === 401))) return;
      if (!(e instanceof ApiError)) console.warn(e); // eslint-disable-line no-console
      clear(main).append(errorBox(e, 'Could not load the page'));
    }
  }

  // ---------------------------------------------------------------- token prompt

  function renderTokenPrompt(ctx, main) {
    clear(main);
    document.title = 'Sign in · motorgear';
    const input = h('input', { id: 'token', name: 'token', type: 'password', autocomplete: 'current-password', required: true, spellcheck: false, placeholder: 'paste your token' });
    const msg = h('div', { class: 'form-msg' });
    const form = h('form', { id: 'token-form', class: 'token-form', autocomplete: 'off' },
      h('label', { for: 'token' }, 'API token'),
      h('div', { class: 'row' }, input, h('button', { type: 'submit', class: 'btn btn-primary' }, 'Sign in')),
      msg);
    if (app.authMessage) msg.append(h('div', { class: 'error-box', role: 'alert' }, h('div', { class: 'error-detail' }, app.authMessage)));
    form.addEventListener('submit', guard(ctx, async (ev) => {
      ev.preventDefault();
      const t = input.value.trim();
      if (!t) return;
      setToken(t);
      try {
        const who = await api('/v1/auth', { noAuthRedirect: true, signal: ctx.signal });
        if (!who.scope) { const err = new Error('refused'); err.status = 401; throw err; }
        app.auth = who;
        app.authMessage = '';
        route();
      } catch (e) {
        setToken('');
        if (e && e.status === 401) {
          clear(msg).append(h('div', { class: 'error-box', role: 'alert' }, h('div', { class: 'error-detail' }, 'This token was refused. Check it and try again.')));
          input.select();
          return;
        }
        throw e;
      }
    }, 'Sign in'));
    main.append(h('div', { class: 'signin' },
      h('h1', null, 'Sign in'),
      h('p', { class: 'muted' }, 'This motorgear server requires a bearer token. A read token shows assets, trends, records and jobs; a write token can also upload records, change baselines and run simulations.'),
      form,
      h('p', { class: 'small muted' }, 'The token is kept in this tab’s session storage only and sent as an Authorization header.')));
    input.focus();
  }

  // ---------------------------------------------------------------- assets page

  async function fetchAssets(ctx) {
    const data = await api('/v1/assets', { signal: ctx.signal });
    app.thresholds = data.thresholds;
    rememberAssets((data.assets || []).map((a) => a.name));
    return data;
  }

  function thresholdsText(t) {
    if (!t) return '';
    return `warning ≥ ${fmtNum(t.iratio_warning_percent)} % IRatio, alarm ≥ ${fmtNum(t.iratio_alarm_percent)} %`;
  }

  async function pageAssets(ctx, main) {
    document.title = 'Assets · motorgear';
    const data = await fetchAssets(ctx);
    if (!ctx.alive) return;
    clear(main);
    const assets = data.assets || [];
    const counts = { ok: 0, warning: 0, alarm: 0, unknown: 0 };
    for (const a of assets) counts[(a.latest && a.latest.status) || 'unknown'] = (counts[(a.latest && a.latest.status) || 'unknown'] || 0) + 1;

    main.append(h('div', { class: 'page-head' },
      h('div', null, h('h1', null, 'Assets'),
        h('p', { class: 'subtitle', id: 'thresholds' }, 'Status of the latest analysed record (first channel), FM4 or M6A against the baseline mean: ', h('strong', null, thresholdsText(data.thresholds)), '.')),
      canWrite() ? newAssetForm() : null));

    if (assets.length === 0) {
      main.append(panel(null, h('div', { class: 'empty' },
        h('h2', null, 'No assets yet'),
        h('p', null, 'An asset is created by its first record. ' + (canWrite()
          ? 'Enter an asset name above to open its page and upload a CSV there, or upload from the command line:'
          : 'Ask someone with a write token to upload one, e.g.:')),
        h('pre', { class: 'code' },
          `curl -X POST -H 'Authorization: Bearer $TOKEN' -H 'Content-Type: text/csv' \\\n` +
          `  --data-binary @healthy.csv \\\n` +
          `  '${location.origin}/v1/assets/gearbox-7/records?signal=a1&fs=64500&period_samples=2151&baseline=true'`))));
      return;
    }

    main.append(h('div', { class: 'tiles' },
      tile('Assets', assets.length, ''),
      tile('Alarm', counts.alarm, 'tile-alarm'),
      tile('Warning', counts.warning, 'tile-warning'),
      tile('OK', counts.ok, 'tile-ok'),
      tile('No baseline / not analysed', counts.unknown, 'tile-unknown')));

    const tbody = h('tbody');
    const frag = document.createDocumentFragment();
    const order = { alarm: 0, warning: 1, ok: 2, unknown: 3 };
    const sorted = assets.slice().sort((a, b) => {
      const sa = order[(a.latest && a.latest.status) || 'unknown'];
      const sb = order[(b.latest && b.latest.status) || 'unknown'];
      return sa - sb || a.name.localeCompare(b.name);
    });
    for (const a of sorted) {
      const l = a.latest;
      const st = (l && l.status) || 'unknown';
      frag.append(h('tr', { dataset: { asset: a.name }, class: `row-${st}` },
        h('td', { class: 'col-name' }, h('a', { href: assetHref(a.name) }, a.name)),
        h('td', { class: 'num' }, String(a.records)),
        h('td', { class: 'num' }, String(a.baseline_records)),
        h('td', { class: 'time', title: fmtAgo(a.last_measured_at) }, fmtTime(a.last_measured_at)),
        h('td', null, l ? l.channel : '—'),
        h('td', { class: 'num col-fm4' }, l ? fmtNum(l.fm4.value) : '—'),
        h('td', { class: ['num iratio col-fm4-iratio', l && iratioLevel(l.fm4.iratio_percent)] }, l ? fmtPct(l.fm4.iratio_percent) : '—'),
        h('td', { class: 'num col-m6a' }, l ? fmtNum(l.m6a.value) : '—'),
        h('td', { class: ['num iratio col-m6a-iratio', l && iratioLevel(l.m6a.iratio_percent)] }, l ? fmtPct(l.m6a.iratio_percent) : '—'),
        h('td', { class: `col-status status-${st}` }, statusBadge(st)),
        h('td', { class: 'time muted' }, l ? h('a', { href: recordHref(a.name, l.record_id) }, fmtTime(l.measured_at)) : 'not analysed')));
    }
    tbody.append(frag);
    main.append(panel(null, h('div', { class: 'table-wrap' }, h('table', { id: 'assets', class: 'data' },
      h('thead', null,
        h('tr', null,
          h('th', { rowSpan: 2 }, 'Asset'), h('th', { rowSpan: 2, class: 'num' }, 'Records'), h('th', { rowSpan: 2, class: 'num' }, 'Baseline'),
          h('th', { rowSpan: 2 }, 'Last measurement (UTC)'), h('th', { rowSpan: 2 }, 'Channel'),
          h('th', { colSpan: 2, class: 'group' }, 'FM4'), h('th', { colSpan: 2, class: 'group' }, 'M6A'),
          h('th', { rowSpan: 2 }, 'Status'), h('th', { rowSpan: 2 }, 'Latest analysed (UTC)')),
        h('tr', null,
          h('th', { class: 'num sub' }, 'value'), h('th', { class: 'num sub' }, 'IRatio'),
          h('th', { class: 'num sub' }, 'value'), h('th', { class: 'num sub' }, 'IRatio'))),
      tbody))));
  }

  function tile(label, value, cls) {
    return h('div', { class: ['tile', cls] }, h('div', { class: 'tile-value' }, String(value)), h('div', { class: 'tile-label' }, label));
  }

  function newAssetForm() {
    const input = h('input', { id: 'new-asset-name', name: 'asset', type: 'text', placeholder: 'new asset name, e.g. gearbox-7', required: true, maxLength: 128, pattern: '[A-Za-z0-9_\\-][A-Za-z0-9._\\-]{0,127}', title: 'letters, digits, . _ - (not starting with .), up to 128', spellcheck: false });
    const form = h('form', { id: 'new-asset', class: 'inline-form' }, input, h('button', { type: 'submit', class: 'btn btn-primary' }, 'New asset'));
    form.addEventListener('submit', (ev) => {
      ev.preventDefault();
      const v = input.value.trim();
      if (!ASSET_RE.test(v)) { input.setCustomValidity('1 to 128 letters, digits, . _ -, not starting with .'); input.reportValidity(); return; }
      input.setCustomValidity('');
      location.hash = assetHref(v);
    });
    input.addEventListener('input', () => input.setCustomValidity(''));
    return form;
  }

  // ---------------------------------------------------------------- asset page

  async function pageAsset(ctx, main, r) {
    const asset = r.asset;
    document.title = `${asset} · motorgear`;
    const view = assetView(r.query);
    const st = {
      indicator: view.indicator,
      channel: view.channel,
      pageRows: view.pageRows,
      // The table's pages: the cursor of each page seen so far (the first is null), the
      // page shown, its records and the cursor of the next (older) one.
      cursors: [null],
      pageIndex: 0,
      rows: [],
      next: null,
      channels: [],
      trend: null,
      assetInfo: null,
    };

    if (!ASSET_RE.test(asset)) {
      clear(main).append(breadcrumb({ text: 'Assets', href: '#/' }, { text: asset }),
        errorBox(new ApiError(400, { title: 'Bad asset name', detail: 'asset names are 1 to 128 letters, digits, ".", "_" or "-", not starting with "."' })));
      return;
    }

    const head = h('div', { class: 'page-head' });
    const trendPanelBody = h('div', { class: 'trend-area' });
    const trendControls = h('div', { class: 'controls' });
    const trendStats = h('div', { class: 'trend-stats' });
    const serverPlot = h('div', { class: 'server-plot' });
    const recordsBody = h('div');
    const recordsCount = h('span', { class: 'muted' });
    const missing = () => !st.assetInfo;

    function renderHead() {
      clear(head);
      const a = st.assetInfo;
      const status = a && a.latest ? a.latest.status : 'unknown';
      const n = a ? a.records : 0;
      head.append(h('div', null,
        h('h1', null, asset, ' ', statusBadge(status)),
        h('p', { class: 'subtitle' }, !n
          ? 'New asset: it has no records yet.'
          : `${n} record${n === 1 ? '' : 's'} · ${a.baseline_records} baseline · last measurement ${fmtTime(a.last_measured_at)} UTC · ${thresholdsText(app.thresholds)}`)));
    }

    // One indicator's trend query (the CSV and the server's plot).
    function trendQuery(extra) {
      const q = new URLSearchParams({ indicator: st.indicator });
      if (st.channel) q.set('channel', st.channel);
      for (const [k, v] of Object.entries(extra || {})) q.set(k, v);
      return q;
    }

    // The trend of st.channel (the asset's first analysed channel when null, or when the
    // address names a channel the asset does not have).
    async function fetchTrend() {
      try {
        return await api(assetTrendPath(asset, st.indicator, st.channel), { signal: ctx.signal });
      } catch (e) {
        if (e.status !== 404 || e.field !== 'channel' || !st.channel) throw e;
        st.channel = null;
        return api(assetTrendPath(asset, st.indicator, st.channel), { signal: ctx.signal });
      }
    }

    function takeTrend(trend) {
      st.trend = trend && trend.channel ? trend : null;
      st.channels = st.trend ? st.trend.channels || [st.trend.channel] : [];
      st.channel = st.trend ? st.trend.channel : null;
    }

    function renderControls() {
      clear(trendControls);
      const ind = h('select', { id: 'indicator', name: 'indicator', 'aria-label': 'Indicator' },
        INDICATORS.map(([k, n]) => h('option', { value: k, selected: k === st.indicator }, n)));
      const ch = h('select', { id: 'channel', name: 'channel', 'aria-label': 'Channel', disabled: st.channels.length === 0 },
        st.channels.length ? st.channels.map((c) => h('option', { value: c, selected: c === st.channel }, c)) : h('option', { value: '' }, 'no analysed channel'));
      ind.addEventListener('change', guard(ctx, async () => { st.indicator = ind.value; await refreshTrend(); }, 'Trend'));
      ch.addEventListener('change', guard(ctx, async () => { st.channel = ch.value; await refreshTrend(); renderRecords(); }, 'Trend'));
      const csv = downloadLink(ctx, 'Trend CSV', `/v1/assets/${enc(asset)}/trend?${trendQuery({ format: 'csv' })}`, `${asset}-${st.channel || 'trend'}-${st.indicator}.csv`, 'trend-csv');
      const svgBtn = h('a', { href: '#', id: 'trend-svg', class: 'btn btn-small', role: 'button' }, 'Server plot (trend.svg)');
      svgBtn.addEventListener('click', (ev) => { ev.preventDefault(); guard(ctx, showServerPlot, 'trend.svg')(); });
      append(trendControls, [
        h('label', { class: 'ctl' }, h('span', null, 'Indicator'), ind),
        h('label', { class: 'ctl' }, h('span', null, 'Channel'), ch),
        h('span', { class: 'spacer' }),
        st.channel ? csv : null, st.channel ? svgBtn : null]);
    }

    let serverPlotUrl = null;
    async function showServerPlot() {
      const resp = await api(`/v1/assets/${enc(asset)}/trend.svg?${trendQuery()}`, { raw: true, signal: ctx.signal });
      const blob = await resp.blob();
      ctx.revoke(serverPlotUrl);
      serverPlotUrl = ctx.blobUrl(blob);
      const close = h('button', { type: 'button', class: 'btn btn-small btn-ghost' }, 'Close');
      close.addEventListener('click', () => { clear(serverPlot); ctx.revoke(serverPlotUrl); serverPlotUrl = null; });
      clear(serverPlot).append(h('div', { class: 'server-plot-head' },
        h('span', null, `Server-rendered trend.svg · ${IND_NAME[st.indicator]} · ${st.channel}`),
        h('span', { class: 'spacer' }),
        h('a', { href: serverPlotUrl, target: '_blank', rel: 'noopener', class: 'btn btn-small' }, 'Open ↗'),
        h('a', { href: serverPlotUrl, download: `${asset}-${st.channel}-${st.indicator}-trend.svg`, class: 'btn btn-small' }, '⤓ SVG'),
        close),
      h('img', { class: 'plot server-trend', src: serverPlotUrl, alt: `server-rendered ${IND_NAME[st.indicator]} trend` }));
    }

    function renderTrend() {
      clear(trendPanelBody);
      clear(trendStats);
      if (!st.trend) {
        trendPanelBody.append(h('div', { class: 'empty' }, st.assetInfo && st.assetInfo.records
          ? 'No record of this asset has been analysed yet; the trend appears once an analysis succeeds.'
          : 'No records yet.'));
        return;
      }
      drawTrend(ctx, trendPanelBody, st.trend, {
        asset,
        indicator: st.indicator,
        onOpen: (id) => { location.hash = recordHref(asset, id); },
      });
      const b = st.trend.baseline;
      const pts = st.trend.points;
      const undef = pts.filter((p) => p.value === null).length;
      const last = pts.filter((p) => p.value !== null).slice(-1)[0];
      trendStats.append(
        stat('Baseline X₀', b.mean !== null ? fmtNum(b.mean) : 'none', b.records ? `${b.count} of ${b.records} baseline record${b.records === 1 ? '' : 's'}` : 'mark a healthy record as baseline'),
        stat('σ (baseline)', b.std !== null ? fmtNum(b.std) : '—', b.std !== null ? `±3σ band ${fmtNum(b.mean - 3 * b.std)} … ${fmtNum(b.mean + 3 * b.std)}` : 'needs two baseline values'),
        stat(`Latest ${IND_NAME[st.indicator]}`, last ? fmtNum(last.value) : '—', last ? fmtTime(last.measured_at) : ''),
        stat('Latest IRatio', last ? fmtPct(last.iratio_percent) : '—', last && last.iratio_percent === null && last.iratio_undefined ? last.iratio_undefined : (app.thresholds ? `warning ≥ ${fmtNum(app.thresholds.iratio_warning_percent)} %, alarm ≥ ${fmtNum(app.thresholds.iratio_alarm_percent)} %` : ''), last ? iratioLevel(last.iratio_percent) : ''),
        stat('Points', String(pts.length - undef), undef ? `${undef} undefined` : `channel ${st.trend.channel}`));
    }

    async function refreshTrend() {
      const trend = missing() ? null : await fetchTrend();
      if (!ctx.alive) return;
      takeTrend(trend);
      saveQuery();
      renderControls();
      renderTrend();
      clear(serverPlot);
    }

    function saveQuery() {
      setQuery({
        indicator: st.indicator !== 'fm4' ? st.indicator : null,
        channel: st.channel && st.channel !== st.channels[0] ? st.channel : null,
        rows: st.pageRows !== RECORDS_PAGE ? st.pageRows : null,
      });
    }

    // The shown page's records and their cursors (a page past the end, after deletes,
    // falls back to the one before it).
    async function loadPage(i) {
      for (let k = i; k >= 0; k--) {
        const page = await api(assetRecordsPath(asset, st.cursors[k], st.pageRows), { signal: ctx.signal });
        if (!ctx.alive) return;
        if (page.records.length || k === 0) {
          st.pageIndex = k;
          st.rows = page.records;
          st.next = page.next_cursor;
          st.cursors.length = k + 1;
          if (st.next) st.cursors.push(st.next);
          return;
        }
      }
    }

    function recordRow(rec, trendById, write) {
      const chans = rec.channels || [];
      const chan = chans.find((c) => c.channel === st.channel) || chans[0];
      const ind = chan ? chan.indicators : rec.indicators;
      const tp = trendById.get(rec.id);
      const ir = (k) => (tp && tp.iratios_percent ? tp.iratios_percent[k] : null);
      const href = recordHref(asset, rec.id);
      const iratioCell = (cls, v) => h('td', { class: ['num iratio', cls, iratioLevel(v)] }, fmtPct(v));
      const names = chans.map((c) => c.channel).join(', ');
      return h('tr', { class: rec.baseline ? 'is-baseline' : '', 'data-record': rec.id },
        h('td', { class: 'time col-measured' }, h('a', { href }, fmtTime(rec.measured_at))),
        h('td', { class: 'col-label' }, h('a', { class: 'label-link', href }, rec.label === null || rec.label === undefined ? h('span', { class: 'muted' }, '(no label)') : rec.label)),
        h('td', { class: 'col-channels', title: names }, channelList(chans)),
        h('td', { class: 'num col-fm4' }, fmtNum(ind ? ind.fm4 : null)),
        iratioCell('col-fm4-iratio', ir('fm4')),
        h('td', { class: 'num col-m6a' }, fmtNum(ind ? ind.m6a : null)),
        iratioCell('col-m6a-iratio', ir('m6a')),
        h('td', { class: 'num col-kurtosis' }, fmtNum(ind ? ind.kurtosis : null)),
        h('td', { class: 'col-baseline' }, rec.baseline ? h('span', { class: 'badge badge-baseline' }, 'baseline') : h('span', { class: 'muted' }, '—')),
        h('td', { class: 'col-job' }, rec.job ? h('a', { class: 'plain', href: jobHref(rec.job.id) }, stateBadge(rec.job.state)) : '—'),
        write ? h('td', { class: 'col-actions' },
          h('button', { type: 'button', class: 'btn btn-small baseline-toggle', dataset: { baseline: String(!!rec.baseline) } }, rec.baseline ? 'Unset baseline' : 'Set baseline'),
          h('button', { type: 'button', class: 'btn btn-small btn-danger delete', title: 'Delete this record' }, 'Delete')) : null);
    }

    function pager() {
      const total = st.assetInfo ? st.assetInfo.records : st.rows.length;
      const from = st.pageIndex * st.pageRows + 1;
      const to = st.pageIndex * st.pageRows + st.rows.length;
      const go = (i) => guard(ctx, async () => { await loadPage(i); renderRecords(); }, 'Records');
      const btn = (text, id, enabled, onClick) => {
        const b = h('button', { type: 'button', class: 'btn btn-small', id, disabled: !enabled }, text);
        b.addEventListener('click', onClick);
        return b;
      };
      const sizes = PAGE_SIZES.includes(st.pageRows) ? PAGE_SIZES : [...PAGE_SIZES, st.pageRows].sort((x, y) => x - y);
      const size = h('select', { id: 'records-rows', 'aria-label': 'Rows per page' },
        sizes.map((n) => h('option', { value: n, selected: n === st.pageRows }, `${n} per page`)));
      size.addEventListener('change', guard(ctx, async () => {
        st.pageRows = +size.value;
        st.cursors = [null];
        saveQuery();
        await loadPage(0);
        renderRecords();
      }, 'Records'));
      return h('div', { class: 'pager' },
        size,
        btn('« Newest', 'records-newest', st.pageIndex > 0, go(0)),
        btn('‹ Newer', 'records-newer', st.pageIndex > 0, go(st.pageIndex - 1)),
        h('span', { class: 'pager-pos', id: 'records-position' }, `${from}–${to} of ${total}`),
        btn('Older ›', 'records-older', !!st.next, go(st.pageIndex + 1)));
    }

    function renderRecords() {
      clear(recordsBody);
      const n = st.rows.length;
      const total = st.assetInfo ? st.assetInfo.records : n;
      recordsCount.textContent = `${total} record${total === 1 ? '' : 's'}, newest first${st.channel ? ` · values of channel ${st.channel}` : ''}`;
      if (!n) {
        recordsBody.append(h('div', { class: 'empty' }, canWrite() ? 'No records yet: upload the first one with the form below.' : 'No records yet.'));
        return;
      }
      const trendById = new Map();
      if (st.trend) for (const p of st.trend.points) trendById.set(p.record_id, p);
      const write = canWrite();
      const table = h('table', { id: 'records', class: ['data', write ? 'with-actions' : ''] },
        h('thead', null, h('tr', null,
          h('th', null, 'Measured at (UTC)'), h('th', null, 'Label'), h('th', null, 'Channels'),
          h('th', { class: 'num' }, 'FM4'), h('th', { class: 'num' }, 'IRatio FM4'),
          h('th', { class: 'num' }, 'M6A'), h('th', { class: 'num' }, 'IRatio M6A'),
          h('th', { class: 'num' }, 'Kurtosis'), h('th', null, 'Baseline'), h('th', null, 'Analysis'),
          write ? h('th', null, 'Actions') : null)),
        h('tbody', null, st.rows.map((rec) => recordRow(rec, trendById, write))));
      if (write) table.addEventListener('click', onRecordAction);
      recordsBody.append(h('div', { class: 'table-wrap' }, table));
      if (total > Math.min(st.pageRows, PAGE_SIZES[0]) || st.pageIndex > 0) recordsBody.append(pager());
    }

    const onRecordAction = guard(ctx, async (ev) => {
      const btn = ev.target.closest('button');
      if (!btn) return;
      const tr = btn.closest('tr[data-record]');
      if (!tr) return;
      const id = tr.dataset.record;
      const rec = st.rows.find((x) => x.id === id);
      if (!rec) return;
      if (btn.classList.contains('baseline-toggle')) {
        btn.disabled = true;
        try {
          await api(`/v1/assets/${enc(asset)}/records/${enc(id)}`, { method: 'PATCH', json: { baseline: !rec.baseline }, signal: ctx.signal });
        } finally { btn.disabled = false; }
        await reload(st.pageIndex);
      } else if (btn.classList.contains('delete')) {
        const what = rec.label ? `“${rec.label}”` : 'this record';
        // eslint-disable-next-line no-alert
        if (!window.confirm(`Delete ${what} measured ${fmtTime(rec.measured_at)} UTC?\nIts upload, spectra and analysis are removed.`)) return;
        btn.disabled = true;
        try {
          await api(`/v1/assets/${enc(asset)}/records/${enc(id)}`, { method: 'DELETE', signal: ctx.signal });
        } finally { btn.disabled = false; }
        await reload(st.pageIndex);
      }
    }, 'Record');

    // After a change: the asset's counts, the trend and the table's page `i` again.
    async function reload(i = 0) {
      const assets2 = await fetchAssets(ctx);
      if (!ctx.alive) return;
      st.assetInfo = (assets2.assets || []).find((a) => a.name === asset) || null;
      if (missing()) { st.rows = []; st.next = null; st.cursors = [null]; st.pageIndex = 0; } else await loadPage(Math.min(i, st.cursors.length - 1));
      if (!ctx.alive) return;
      renderHead();
      await refreshTrend();
      renderRecords();
    }

    // The trend and the newest page of records, beside the asset list when the asset
    // existed at the tab's last look (else after it: a new asset would answer them 404).
    const settle = (p) => p.then((value) => ({ value }), (error) => ({ error }));
    const early = knownAsset(asset) ? [settle(fetchTrend()), settle(loadPage(0))] : null;
    const assets = await fetchAssets(ctx);
    if (!ctx.alive) return;
    st.assetInfo = (assets.assets || []).find((a) => a.name === asset) || null;
    let trend = null;
    if (!missing()) {
      const got = await Promise.all(early || [settle(fetchTrend()), settle(loadPage(0))]);
      if (!ctx.alive) return;
      for (const g of got) if (g.error) throw g.error;
      trend = got[0].value;
    } else if (early) {
      await Promise.all(early);
      st.rows = [];
      st.next = null;
    }
    takeTrend(trend);

    clear(main);
    main.append(breadcrumb({ text: 'Assets', href: '#/' }, { text: asset }), head);
    main.append(panel([h('h2', null, 'Fault trend'), trendControls], trendPanelBody, trendStats, serverPlot));
    main.append(panel([h('h2', null, 'Records'), recordsCount], recordsBody));
    renderHead();
    renderControls();
    renderTrend();
    renderRecords();
    // The upload form (below the table, some forty fields) is built once the trend and the
    // table have been drawn, in the next idle moment: not part of the page's first layout.
    if (canWrite()) {
      const addForm = () => { if (ctx.alive && !main.querySelector('form#upload')) main.append(uploadPanel(ctx, asset, () => reload(0))); };
      if (missing() || !window.requestIdleCallback) addForm();
      else {
        const id = requestIdleCallback(addForm, { timeout: 250 });
        ctx.cleanups.push(() => cancelIdleCallback(id));
      }
    } else if (missing()) main.append(errorBox(new ApiError(404, { title: 'Not found', detail: `no asset "${asset}"` })));

    watchTrendWidth(ctx, trendPanelBody, renderTrend);
  }

  // The trend plot's width in CSS px. drawTrend is given it instead of reading the
  // container's clientWidth: that read, in the middle of building the page, forced a
  // layout of the half-built document (25 ms of a 330 ms load on a slow machine,
  // docs/bench-dashboard.md). The width is the one measured last in this tab for this
  // window width (sessionStorage, which boot.js reads anyway), else an estimate from the
  // window's width and the page's CSS (main: max-width 1480 px, 20 px padding; panel: 1 px
  // border, 14 px padding; no scrollbar). watchTrendWidth measures the real width once
  // layout has happened and redraws when the estimate was off.
  const WIDTH_KEY = 'motorgear.trendWidth';
  // Narrower containers get this width, scaled down by the SVG's viewBox.
  const TREND_MIN_WIDTH = 520;
  function trendWidth() {
    const vw = window.innerWidth || 1200;
    if (app.trendWidth && app.trendWidth.vw === vw) return app.trendWidth.w;
    try {
      const m = JSON.parse(sessionStorage.getItem(WIDTH_KEY) || 'null');
      if (m && m.vw === vw && m.w > 0) { app.trendWidth = m; return m.w; }
    } catch (_) { /* storage off: estimate */ }
    return Math.min(vw, 1480) - 2 * 20 - 2 * (1 + 14);
  }

  // Redraws the trend (`redraw`) when its container's width changes. At the first
  // observation (the width the plot was drawn for was a guess): at once when it is off by
  // more than 3 % (in the same frame, before it is painted), else in the next idle moment
  // (the SVG scales with its viewBox meanwhile: a 1 % change is not visible). Later
  // changes (the window resized) redraw once the resizing has paused for 150 ms.
  function watchTrendWidth(ctx, container, redraw) {
    if (!window.ResizeObserver) return;
    let timer = null;
    let idle = null;
    let first = true;
    const ro = new ResizeObserver((entries) => {
      const w = Math.floor(entries[entries.length - 1].contentRect.width);
      if (w <= 0) return;
      const vw = window.innerWidth;
      app.trendWidth = { vw, w };
      try { sessionStorage.setItem(WIDTH_KEY, JSON.stringify(app.trendWidth)); } catch (_) { /* storage full or off */ }
      const svg = container.querySelector('svg#trend');
      const want = Math.max(TREND_MIN_WIDTH, w);
      const drawn = svg ? +svg.getAttribute('width') : want;
      const wasFirst = first;
      first = false;
      if (drawn === want) return;
      clearTimeout(timer);
      if (!wasFirst) timer = setTimeout(() => { if (ctx.alive) redraw(); }, 150);
      else if (Math.abs(drawn - w) > 0.03 * w || !window.requestIdleCallback) redraw();
      else idle = requestIdleCallback(() => { if (ctx.alive) redraw(); }, { timeout: 1000 });
    });
    ro.observe(container);
    ctx.cleanups.push(() => { ro.disconnect(); clearTimeout(timer); if (idle !== null) cancelIdleCallback(idle); });
  }

  function channelList(chs) {
    if (!chs.length) return '—';
    const names = chs.map((c) => c.channel);
    return names.length <= 3 ? names.join(', ') : `${names.slice(0, 2).join(', ')} +${names.length - 2}`;
  }

  function stat(label, value, note, cls) {
    return h('div', { class: 'stat' }, h('div', { class: 'stat-label' }, label), h('div', { class: ['stat-value', cls] }, value), note ? h('div', { class: 'stat-note', title: note }, note) : null);
  }

  // ---------------------------------------------------------------- trend chart (SVG)

  let tooltipEl = null;
  function tooltip() {
    if (!tooltipEl) {
      tooltipEl = h('div', { id: 'trend-tooltip', class: 'tooltip', role: 'tooltip' });
      tooltipEl.hidden = true;
      document.body.append(tooltipEl);
    }
    return tooltipEl;
  }
  function hideTooltip() { if (tooltipEl) tooltipEl.hidden = true; }

  function niceStep(raw) {
    if (!(raw > 0) || !Number.isFinite(raw)) return 1;
    const p = 10 ** Math.floor(Math.log10(raw));
    const f = raw / p;
    return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10) * p;
  }
  function linTicks(lo, hi, n) {
    const step = niceStep((hi - lo) / Math.max(1, n));
    const i0 = Math.ceil(lo / step - 1e-9);
    const i1 = Math.floor(hi / step + 1e-9);
    const ticks = [];
    for (let i = i0; i <= i1 && ticks.length < 50; i++) ticks.push(i * step);
    return { ticks, step };
  }
  function tickLabel(v, step) {
    if (Math.abs(v) < step * 1e-6) return '0';
    const a = Math.abs(v);
    if (a >= 1e6 || (a < 1e-3)) return v.toExponential(1).replace('e+', 'e');
    const dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9) + (String(step / 10 ** Math.floor(Math.log10(step))).includes('.') ? 1 : 0));
    return v.toFixed(Math.min(dec, 8));
  }

  const MONTHS = ['Jan', 'Feb', 'Mar', 'Apr', 'May', 'Jun', 'Jul', 'Aug', 'Sep', 'Oct', 'Nov', 'Dec'];
  function timeTicks(t0, t1, maxTicks) {
    const span = t1 - t0;
    const fixed = [1e3, 2e3, 5e3, 10e3, 15e3, 30e3, 60e3, 120e3, 300e3, 600e3, 900e3, 1800e3, 3600e3, 7200e3,
      10800e3, 21600e3, 43200e3, 86400e3, 172800e3, 604800e3, 1209600e3];
    for (const step of fixed) {
      if (span / step <= maxTicks) {
        const ticks = [];
        for (let t = Math.ceil(t0 / step) * step; t <= t1; t += step) ticks.push(t);
        return { ticks, step };
      }
    }
    for (const m of [1, 2, 3, 6, 12, 24, 60, 120, 240]) {
      if (span / (m * 30.44 * 86400e3) <= maxTicks) {
        const d = new Date(t0);
        let idx = d.getUTCFullYear() * 12 + d.getUTCMonth();
        if (Date.UTC(Math.floor(idx / 12), idx % 12, 1) < t0) idx++;
        idx = Math.ceil(idx / m) * m;
        const ticks = [];
        for (; ; idx += m) {
          const t = Date.UTC(Math.floor(idx / 12), idx % 12, 1);
          if (t > t1 || ticks.length > 60) break;
          ticks.push(t);
        }
        return { ticks, step: m * 30.44 * 86400e3, months: m };
      }
    }
    return { ticks: [t0, t1], step: span };
  }
  function timeLabels(ticks, step, months) {
    let prevDate = '';
    let prevYear = '';
    return ticks.map((t) => {
      const d = new Date(t);
      const date = `${d.getUTCFullYear()}-${pad2(d.getUTCMonth() + 1)}-${pad2(d.getUTCDate())}`;
      const year = String(d.getUTCFullYear());
      let l1;
      let l2 = '';
      if (months) {
        l1 = months >= 12 ? year : MONTHS[d.getUTCMonth()];
        if (months < 12 && year !== prevYear) l2 = year;
      } else if (step >= 86400e3) {
        l1 = `${MONTHS[d.getUTCMonth()]} ${d.getUTCDate()}`;
        if (year !== prevYear) l2 = year;
      } else {
        l1 = step < 60e3 ? `${pad2(d.getUTCHours())}:${pad2(d.getUTCMinutes())}:${pad2(d.getUTCSeconds())}` : `${pad2(d.getUTCHours())}:${pad2(d.getUTCMinutes())}`;
        if (date !== prevDate) l2 = date;
      }
      prevDate = date;
      prevYear = year;
      return [l1, l2];
    });
  }

  function drawTrend(ctx, container, trend, opts) {
    const W = Math.max(TREND_MIN_WIDTH, Math.floor(trendWidth()));
    const H = 340;
    const M = { l: 70, r: 72, t: 18, b: 56 };
    const pw = W - M.l - M.r;
    const ph = H - M.t - M.b;
    const name = IND_NAME[opts.indicator] || opts.indicator;
    const base = trend.baseline || {};
    const mean = base.mean;
    const std = base.std;
    // The points with a value: { p: the API's point, t: its time (ms), value }. Plain
    // objects (not ones inheriting from the point: their property reads were about a
    // tenth of the asset page's script time for 1000 points, in one profiled load).
    const valued = [];
    for (const p of trend.points) {
      const t = Date.parse(p.measured_at);
      if (Number.isFinite(t) && p.value !== null && Number.isFinite(p.value)) valued.push({ p, t, value: p.value });
    }

    const wrap = h('div', { class: 'chart' });
    container.append(wrap);
    if (!valued.length) {
      wrap.append(h('div', { class: 'empty' }, `${name} is undefined for every analysed record of channel ${trend.channel}.`));
      return;
    }

    // x domain
    let t0 = Math.min(...valued.map((p) => p.t));
    let t1 = Math.max(...valued.map((p) => p.t));
    if (t1 - t0 < 60e3) { t0 -= 3600e3; t1 += 3600e3; } else { const padT = (t1 - t0) * 0.04; t0 -= padT; t1 += padT; }
    // y domain: the values, the band, the mean
    const ys = valued.map((p) => p.value);
    if (mean !== null && mean !== undefined) ys.push(mean);
    if (mean !== null && std !== null && std !== undefined) ys.push(mean - 3 * std, mean + 3 * std);
    let y0 = Math.min(...ys);
    let y1 = Math.max(...ys);
    if (y1 - y0 < 1e-12 * Math.max(1, Math.abs(y1))) { const d = Math.abs(y1) * 0.1 || 1; y0 -= d; y1 += d; }
    const padY = (y1 - y0) * 0.08;
    y0 -= padY; y1 += padY;
    if (Math.min(...valued.map((p) => p.value)) >= 0 && y0 < 0 && y0 > -(y1 - y0) * 0.2) y0 = 0;
    const yt = linTicks(y0, y1, 6);
    y0 = Math.min(y0, yt.ticks[0] !== undefined ? yt.ticks[0] : y0);
    y1 = Math.max(y1, yt.ticks.length ? yt.ticks[yt.ticks.length - 1] : y1);

    const X = (t) => M.l + ((t - t0) / (t1 - t0)) * pw;
    const Y = (v) => M.t + ph - ((v - y0) / (y1 - y0)) * ph;
    const clampY = (v) => Math.max(M.t, Math.min(M.t + ph, Y(v)));

    const svg = s('svg', { id: 'trend', class: valued.length > 150 ? 'dense' : null, 'data-points': valued.length, tabindex: valued.length > DENSE_POINTS ? 0 : null, width: W, height: H, viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': `${name} trend of ${opts.asset}, channel ${trend.channel}` });
    svg.append(s('title', null, `${name} trend · ${opts.asset} · channel ${trend.channel}`));
    const clipId = 'trend-clip';
    svg.append(s('defs', null, s('clipPath', { id: clipId }, s('rect', { x: M.l, y: M.t, width: pw, height: ph }))));
    svg.append(s('rect', { class: 'plot-bg', x: M.l, y: M.t, width: pw, height: ph }));

    // grid and y axis
    const gGrid = s('g', { class: 'grid' });
    const gAxis = s('g', { class: 'axis axis-y' });
    for (const v of yt.ticks) {
      if (v < y0 - 1e-12 || v > y1 + 1e-12) continue;
      const y = Y(v);
      gGrid.append(s('line', { x1: M.l, x2: M.l + pw, y1: y, y2: y }));
      gAxis.append(s('line', { class: 'tick', x1: M.l - 5, x2: M.l, y1: y, y2: y }));
      gAxis.append(s('text', { x: M.l - 8, y: y + 4, 'text-anchor': 'end' }, tickLabel(v, yt.step)));
    }
    // x axis
    const xt = timeTicks(t0, t1, Math.max(2, Math.floor(pw / 95)));
    const labels = timeLabels(xt.ticks, xt.step, xt.months);
    const gX = s('g', { class: 'axis axis-x' });
    xt.ticks.forEach((t, i) => {
      const x = X(t);
      if (x < M.l - 0.5 || x > M.l + pw + 0.5) return;
      gGrid.append(s('line', { x1: x, x2: x, y1: M.t, y2: M.t + ph }));
      gX.append(s('line', { class: 'tick', x1: x, x2: x, y1: M.t + ph, y2: M.t + ph + 5 }));
      gX.append(s('text', { x, y: M.t + ph + 18, 'text-anchor': 'middle' }, labels[i][0]));
      if (labels[i][1]) gX.append(s('text', { x, y: M.t + ph + 31, 'text-anchor': 'middle', class: 'sub' }, labels[i][1]));
    });
    svg.append(gGrid);

    // band and mean
    const gData = s('g', { 'clip-path': `url(#${clipId})` });
    if (mean !== null && mean !== undefined && std !== null && std !== undefined) {
      const top = clampY(mean + 3 * std);
      const bot = clampY(mean - 3 * std);
      gData.append(s('rect', { class: 'band', x: M.l, y: top, width: pw, height: Math.max(0.5, bot - top) },
        s('title', null, `baseline ±3σ: ${fmtNum(mean - 3 * std)} … ${fmtNum(mean + 3 * std)}`)));
    }
    if (mean !== null && mean !== undefined) {
      gData.append(s('line', { class: 'baseline-mean', x1: M.l, x2: M.l + pw, y1: Y(mean), y2: Y(mean) }));
    }
    // threshold lines (IRatio warning / alarm) when visible
    const thr = app.thresholds;
    const thrLines = [];
    if (thr && mean !== null && mean !== undefined && mean !== 0) {
      for (const [cls, pct] of [['threshold-warning', thr.iratio_warning_percent], ['threshold-alarm', thr.iratio_alarm_percent]]) {
        const v = mean * (1 + pct / 100);
        if (v >= y0 && v <= y1) {
          gData.append(s('line', { class: `threshold ${cls}`, x1: M.l, x2: M.l + pw, y1: Y(v), y2: Y(v) }));
          thrLines.push([cls, pct, Y(v)]);
        }
      }
    }
    // Points: one focusable circle each up to DENSE_POINTS; beyond, one path per kind of
    // point (a thousand elements to style, lay out and hit-test made most of the asset
    // page's time), with the hover and the keyboard working on the coordinates instead.
    const band = mean !== null && mean !== undefined && std !== null && std !== undefined ? [mean - 3 * std, mean + 3 * std] : null;
    const rPt = valued.length > 300 ? 2.5 : valued.length > 100 ? 3 : 4;
    const round1 = (v) => Math.round(v * 10) / 10;
    const marks = valued.map((v) => {
      const out = band && (v.value < band[0] || v.value > band[1]);
      const base = v.p.baseline;
      return {
        p: v.p,
        x: round1(X(v.t)),
        y: round1(Y(v.value)),
        r: base ? rPt + 1.5 : rPt,
        cls: base ? (out ? 'point baseline outside' : 'point baseline') : (out ? 'point outside' : 'point'),
      };
    });
    // connecting line
    gData.append(s('polyline', { class: 'trend-line', points: marks.map((m) => `${m.x},${m.y}`).join(' ') }));
    const dense = marks.length > DENSE_POINTS;
    const gPts = s('g', { class: 'points' });
    if (dense) {
      const byClass = new Map();
      for (const m of marks) {
        const d = `M${m.x - m.r},${m.y}a${m.r},${m.r} 0 1,0 ${2 * m.r},0a${m.r},${m.r} 0 1,0 ${-2 * m.r},0`;
        if (!byClass.has(m.cls)) byClass.set(m.cls, []);
        byClass.get(m.cls).push(d);
      }
      // Ordinary points first, the baseline ones on top (as the circles' order would).
      const order = ['point', 'point outside', 'point baseline', 'point baseline outside'];
      for (const cls of order) if (byClass.has(cls)) gPts.append(s('path', { class: `${cls} points-path`, d: byClass.get(cls).join('') }));
    } else {
      for (const m of marks) {
        const c = s('circle', { tabindex: 0, class: m.cls, cx: m.x, cy: m.y, r: m.r, 'data-record': m.p.record_id });
        c.__m = m;
        gPts.append(c);
      }
    }
    gData.append(gPts);
    svg.append(gData);
    for (const [cls, pct, y] of thrLines) {
      svg.append(s('text', { class: `threshold-label ${cls}`, x: M.l + pw - 6, y: y - 4, 'text-anchor': 'end' }, `${cls === 'threshold-alarm' ? 'alarm' : 'warning'} ${fmtPct(pct)}`));
    }
    svg.append(s('rect', { class: 'frame', x: M.l, y: M.t, width: pw, height: ph }));
    svg.append(gAxis, gX);

    // right-hand IRatio axis
    if (mean !== null && mean !== undefined && mean !== 0) {
      const pa = (y0 / mean - 1) * 100;
      const pb = (y1 / mean - 1) * 100;
      const plo = Math.min(pa, pb);
      const phi = Math.max(pa, pb);
      const pt = linTicks(plo, phi, 6);
      const gR = s('g', { class: 'axis axis-r' });
      for (const p of pt.ticks) {
        const y = Y(mean * (1 + p / 100));
        if (y < M.t - 0.5 || y > M.t + ph + 0.5) continue;
        gR.append(s('line', { class: 'tick', x1: M.l + pw, x2: M.l + pw + 5, y1: y, y2: y }));
        gR.append(s('text', { x: M.l + pw + 8, y: y + 4, 'text-anchor': 'start' }, `${p > 0 ? '+' : ''}${tickLabel(p, pt.step)} %`));
      }
      svg.append(gR);
      svg.append(s('text', { class: 'axis-title', transform: `translate(${W - 14},${M.t + ph / 2}) rotate(90)`, 'text-anchor': 'middle' }, 'IRatio vs baseline X₀ (%)'));
    }
    svg.append(s('text', { class: 'axis-title', transform: `translate(16,${M.t + ph / 2}) rotate(-90)`, 'text-anchor': 'middle' },
      `${name}${opts.indicator === 'rms' || opts.indicator === 'rms_raw' ? ' (signal units)' : ' (dimensionless)'}`));
    svg.append(s('text', { class: 'axis-title', x: M.l + pw / 2, y: H - 6, 'text-anchor': 'middle' }, 'measured at (UTC)'));

    // hover: nearest point within 18 px; keyboard: Tab to a circle, or (dense) to the plot
    // and the arrow keys from point to point; Enter opens the record.
    const hl = s('circle', { class: 'hover-ring', r: 9, cx: -100, cy: -100 });
    svg.append(hl);
    let current = null;
    const tip = tooltip();
    function show(m) {
      current = m;
      const p = m.p;
      hl.setAttribute('cx', m.x);
      hl.setAttribute('cy', m.y);
      clear(tip);
      append(tip, [
        h('div', { class: 'tt-title' }, p.label === null || p.label === undefined ? `record ${shortId(p.record_id)}` : p.label),
        h('div', { class: 'tt-row' }, h('span', null, 'measured'), h('span', null, `${fmtTime(p.measured_at)} UTC`)),
        h('div', { class: 'tt-row' }, h('span', null, name), h('strong', null, fmtNum(p.value, 4))),
        h('div', { class: 'tt-row' }, h('span', null, 'IRatio'), h('strong', { class: iratioLevel(p.iratio_percent) }, p.iratio_percent === null ? (p.iratio_undefined || '—') : fmtPct(p.iratio_percent))),
        p.baseline ? h('div', { class: 'tt-row' }, h('span', null, 'baseline'), h('span', null, 'yes')) : null,
        h('div', { class: 'tt-id' }, p.record_id),
        h('div', { class: 'tt-hint' }, 'click to open the record')]);
      tip.hidden = false;
      const box = svg.getBoundingClientRect();
      const k = box.width > 0 ? box.width / W : 1; // scaled by its viewBox while resizing
      const cx = box.left + window.scrollX + m.x * k;
      const cy = box.top + window.scrollY + m.y * k;
      const tw = tip.offsetWidth;
      const th = tip.offsetHeight;
      let left = cx + 14;
      if (left + tw > window.scrollX + document.documentElement.clientWidth - 8) left = cx - 14 - tw;
      let top = cy - th - 10;
      if (top < window.scrollY + 4) top = cy + 14;
      tip.style.left = `${Math.round(left)}px`;
      tip.style.top = `${Math.round(top)}px`;
    }
    function hide() { current = null; hl.setAttribute('cx', -100); hl.setAttribute('cy', -100); tip.hidden = true; }
    function nearest(ev) {
      if (ev.target.__m) return ev.target.__m;
      const box = svg.getBoundingClientRect();
      const k = box.width > 0 ? W / box.width : 1;
      const mx = (ev.clientX - box.left) * k;
      const my = (ev.clientY - box.top) * k;
      let best = null;
      let bd = 18 * 18;
      for (const m of marks) {
        const dx = m.x - mx;
        const dy = m.y - my;
        const d = dx * dx + dy * dy;
        if (d <= bd) { bd = d; best = m; }
      }
      return best;
    }
    svg.addEventListener('mousemove', (ev) => {
      const m = nearest(ev);
      if (m) { if (m !== current) show(m); svg.classList.add('pointing'); } else { if (current) hide(); svg.classList.remove('pointing'); }
    });
    svg.addEventListener('mouseleave', hide);
    svg.addEventListener('click', (ev) => {
      const m = nearest(ev);
      if (m) { hide(); opts.onOpen(m.p.record_id); }
    });
    svg.addEventListener('focusin', (ev) => {
      if (ev.target.__m) show(ev.target.__m);
      else if (ev.target === svg && dense && marks.length) show(marks[marks.length - 1]);
    });
    svg.addEventListener('focusout', hide);
    svg.addEventListener('keydown', (ev) => {
      const m = ev.target.__m || (ev.target === svg ? current : null);
      if (!m) return;
      if (ev.key === 'Enter' || ev.key === ' ') { ev.preventDefault(); hide(); opts.onOpen(m.p.record_id); return; }
      if (dense && (ev.key === 'ArrowLeft' || ev.key === 'ArrowRight' || ev.key === 'Home' || ev.key === 'End')) {
        ev.preventDefault();
        const i = marks.indexOf(m);
        const j = ev.key === 'Home' ? 0 : ev.key === 'End' ? marks.length - 1 : Math.max(0, Math.min(marks.length - 1, i + (ev.key === 'ArrowLeft' ? -1 : 1)));
        show(marks[j]);
      }
    });
    ctx.cleanups.push(hide);

    wrap.append(svg);
    // legend
    const legend = h('div', { class: 'legend' },
      legendItem('lg-point', 'record'),
      legendItem('lg-baseline', 'baseline record'),
      band ? legendItem('lg-outside', 'outside ±3σ') : null,
      mean !== null && mean !== undefined ? legendItem('lg-mean', `baseline mean X₀ = ${fmtNum(mean)}`) : legendItem('lg-none', 'no baseline: mark a healthy record as baseline to get IRatio'),
      band ? legendItem('lg-band', `±3σ (σ = ${fmtNum(std)})`) : null,
      thrLines.some((x) => x[0] === 'threshold-warning') ? legendItem('lg-warning', `warning ${fmtPct(thr.iratio_warning_percent)}`) : null,
      thrLines.some((x) => x[0] === 'threshold-alarm') ? legendItem('lg-alarm', `alarm ${fmtPct(thr.iratio_alarm_percent)}`) : null);
    wrap.append(legend);
  }

  function legendItem(cls, text) {
    return h('span', { class: 'lg' }, h('span', { class: `lg-mark ${cls}`, 'aria-hidden': 'true' }), text);
  }

  // ---------------------------------------------------------------- upload form

  const OPT = {
    signal: { label: 'Signal column(s)', kind: 'list', placeholder: 'a1', required: true, help: 'comma-separated; one analysis each' },
    fs: { label: 'Sample rate fs (Hz)', kind: 'number', placeholder: 'e.g. 64500', help: 'or a time column' },
    time: { label: 'Time column', kind: 'text', placeholder: 'e.g. time', help: 'seconds; excludes fs' },
    encoder: { label: 'Encoder column', kind: 'text', placeholder: 'e.g. enc' },
    encoder_kind: { label: 'Encoder kind', kind: 'select', options: ['pulses', 'pulse-times', 'angle', 'speed'], def: 'pulses' },
    ppr: { label: 'Pulses / rev (ppr)', kind: 'int', placeholder: '1' },
    encoder_time: { label: 'Encoder file time column', kind: 'text', placeholder: 'time' },
    shaft_hz: { label: 'Nominal speed (Hz)', kind: 'number', placeholder: 'e.g. 30', help: 'no encoder' },
    period_samples: { label: 'Nominal period (samples)', kind: 'number', placeholder: 'e.g. 2151', help: 'no encoder; excludes speed' },
    period_method: { label: 'Period method', kind: 'select', options: ['auto', 'autocorrelation', 'mesh'], def: 'auto' },
    period_tolerance: { label: 'Period tolerance', kind: 'number', placeholder: '0.05', help: 'fraction' },
    gearbox: { label: 'Gearbox preset', kind: 'select', options: ['paper'], def: 'none', help: 'paper: 13/24/62, 4 planets; counts given override it' },
    zs: { label: 'Sun teeth Zs', kind: 'int', placeholder: 'e.g. 13', help: 'all four, or a preset' },
    zp: { label: 'Planet teeth Zp', kind: 'int', placeholder: 'e.g. 24' },
    zr: { label: 'Ring teeth Zr', kind: 'int', placeholder: 'e.g. 62' },
    planets: { label: 'Planets', kind: 'int', placeholder: 'e.g. 4' },
    encoder_shaft: { label: 'Encoder shaft', kind: 'select', options: ['sun', 'carrier'], def: 'sun' },
    target: { label: 'Target shaft (averaged)', kind: 'select', options: ['encoder', 'sun', 'carrier', 'planet'], def: 'encoder' },
    mesh_order: { label: 'Mesh order', kind: 'number', placeholder: 'from kinematics', help: 'alone: the encoder shaft\'s mesh, no stage' },
    samples_per_rev: { label: 'Samples / rev', kind: 'select', options: [8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768, 65536, 131072, 262144, 524288, 1048576, 2097152, 4194304].map(String), def: 'auto', int: true },
    harmonics: { label: 'Mesh harmonics removed', kind: 'int', placeholder: 'all' },
    sidebands: { label: 'Sidebands removed', kind: 'int', placeholder: '0' },
    remove_shaft_orders: { label: 'Shaft orders removed', kind: 'int', placeholder: '0' },
    spectrum_segment: { label: 'Spectrum segment', kind: 'int', placeholder: 'min(record, 262144)' },
    welch_segment: { label: 'Welch segment', kind: 'int', placeholder: 'min(record, 4096)' },
    max_frequency_hz: { label: 'Max frequency (Hz)', kind: 'number', placeholder: 'Nyquist' },
    peaks: { label: 'Peaks per spectrum', kind: 'int', placeholder: '10' },
    supply_hz: { label: 'Motor supply (Hz)', kind: 'number', placeholder: 'e.g. 30' },
    poles: { label: 'Motor poles', kind: 'int', placeholder: '4' },
    rotor_bars: { label: 'Rotor bars', kind: 'int', placeholder: '40' },
    delimiter: { label: 'CSV delimiter', kind: 'text', placeholder: ',', maxLength: 1 },
  };

  function optField(name) {
    const o = OPT[name];
    let input;
    if (o.kind === 'select') {
      input = h('select', { name, id: `opt-${name}` }, h('option', { value: '' }, `default (${o.def})`), o.options.map((v) => h('option', { value: v }, v)));
    } else {
      input = h('input', {
        name, id: `opt-${name}`, type: o.kind === 'number' || o.kind === 'int' ? 'text' : 'text',
        inputMode: o.kind === 'int' ? 'numeric' : o.kind === 'number' ? 'decimal' : undefined,
        placeholder: o.placeholder || '', required: !!o.required, maxLength: o.maxLength, spellcheck: false, autocomplete: 'off',
      });
    }
    input.dataset.opt = name;
    return h('label', { class: 'field', for: `opt-${name}` }, h('span', { class: 'field-label' }, o.label, o.required ? h('span', { class: 'req' }, ' *') : null), input, o.help ? h('span', { class: 'field-help' }, o.help) : null);
  }

  // The AnalysisOptions object from the form; empty fields are left out.
  function collectOptions(form) {
    const out = {};
    for (const el of form.querySelectorAll('[data-opt]')) {
      const name = el.dataset.opt;
      const o = OPT[name];
      const raw = el.value.trim();
      if (raw === '') continue;
      if (o.kind === 'list') {
        const list = raw.split(',').map((x) => x.trim()).filter(Boolean);
        if (list.length) out[name] = list;
      } else if (o.kind === 'number') {
        const n = Number(raw);
        if (!Number.isFinite(n)) throw fieldError(name, `${name} must be a number, got "${raw}"`);
        out[name] = n;
      } else if (o.kind === 'int' || o.int) {
        const n = Number(raw);
        if (!Number.isInteger(n)) throw fieldError(name, `${name} must be an integer, got "${raw}"`);
        out[name] = n;
      } else {
        out[name] = o.kind === 'text' && name === 'delimiter' ? el.value : raw;
      }
    }
    return out;
  }

  function fieldError(field, detail) { return new ApiError(400, { title: 'Check the form', detail, field }); }

  // datetime-local (read as UTC) → RFC 3339.
  function localInputToUtc(v) {
    if (!v) return null;
    const m = /^(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2})(?::(\d{2}))?/.exec(v);
    if (!m) return null;
    const d = new Date(Date.UTC(+m[1], +m[2] - 1, +m[3], +m[4], +m[5], +(m[6] || 0)));
    return d.toISOString().replace('.000Z', 'Z');
  }

  function uploadPanel(ctx, asset, onDone) {
    const fileInput = h('input', { type: 'file', name: 'file', id: 'upload-file', accept: '.csv,text/csv', required: true });
    const encInput = h('input', { type: 'file', name: 'encoder', id: 'upload-encoder', accept: '.csv,text/csv' });
    const measured = h('input', { type: 'datetime-local', name: 'measured_at', id: 'upload-measured-at', step: 1 });
    const baseline = h('input', { type: 'checkbox', name: 'baseline', id: 'upload-baseline', value: 'true' });
    const label = h('input', { type: 'text', name: 'label', id: 'upload-label', maxLength: 256, placeholder: 'e.g. after maintenance', autocomplete: 'off' });
    const priority = h('input', { type: 'text', name: 'priority', id: 'upload-priority', inputMode: 'numeric', placeholder: '0', autocomplete: 'off' });
    const progress = h('progress', { id: 'upload-progress', max: 100, value: 0 });
    const status = h('div', { id: 'upload-status', class: 'upload-status', 'aria-live': 'polite' });
    const errors = h('div', { class: 'form-errors' });
    const submit = h('button', { type: 'submit', class: 'btn btn-primary' }, 'Upload and analyse');

    const field = (lbl, input, help, req) => h('label', { class: 'field', for: input.id }, h('span', { class: 'field-label' }, lbl, req ? h('span', { class: 'req' }, ' *') : null), input, help ? h('span', { class: 'field-help' }, help) : null);

    const form = h('form', { id: 'upload', class: 'upload-form', autocomplete: 'off', noValidate: true },
      h('fieldset', null, h('legend', null, 'Record'),
        h('div', { class: 'grid' },
          field('CSV file', fileInput, 'header row, then data rows', true),
          field('Label', label, 'free text, ≤ 256 characters'),
          field('Measured at (UTC)', measured, 'default: time of upload'),
          h('label', { class: 'field check', for: 'upload-baseline' }, baseline, h('span', null, 'Healthy baseline record'), h('span', { class: 'field-help' }, 'its values form X₀ of the IRatio')))),
      h('fieldset', null, h('legend', null, 'Signal and sampling'),
        h('div', { class: 'grid' }, optField('signal'), optField('fs'), optField('time'), optField('delimiter'))),
      h('fieldset', null, h('legend', null, 'Shaft reference'), h('p', { class: 'field-help' }, 'Give one: an encoder, a nominal speed, or a nominal period.'),
        h('div', { class: 'grid' }, optField('encoder'), optField('encoder_kind'), optField('ppr'),
          field('Separate encoder file', encInput, 'optional CSV; column = encoder'), optField('encoder_time'),
          optField('shaft_hz'), optField('period_samples'), optField('period_method'), optField('period_tolerance'))),
      h('fieldset', null, h('legend', null, 'Gear stage'), h('p', { class: 'field-help' }, 'Leave it empty for an unknown gearbox: its regular signal is then found in the data.'),
        h('div', { class: 'grid' }, optField('gearbox'), optField('zs'), optField('zp'), optField('zr'), optField('planets'), optField('encoder_shaft'), optField('target'))),
      h('details', { class: 'advanced' }, h('summary', null, 'Advanced: averaging, spectra, motor lines, priority'),
        h('div', { class: 'grid' }, optField('mesh_order'), optField('samples_per_rev'), optField('harmonics'), optField('sidebands'),
          optField('remove_shaft_orders'), optField('spectrum_segment'), optField('welch_segment'), optField('max_frequency_hz'),
          optField('peaks'), optField('supply_hz'), optField('poles'), optField('rotor_bars'), field('Job priority', priority, '-100 … 100, higher first'))),
      errors,
      h('div', { class: 'form-actions' }, submit, progress, status));

    function markField(name) {
      for (const el of form.querySelectorAll('.invalid')) el.classList.remove('invalid');
      if (!name) return;
      const key = String(name).replace(/^options\./, '').replace(/\[\d+\]$/, '');
      const el = form.querySelector(`[name="${CSS.escape(key)}"]`);
      if (el) { el.classList.add('invalid'); el.focus(); }
    }

    form.addEventListener('input', (ev) => ev.target.classList && ev.target.classList.remove('invalid'));

    form.addEventListener('submit', guard(ctx, async (ev) => {
      ev.preventDefault();
      clear(errors);
      markField(null);
      const showErr = (e) => { clear(errors).append(errorBox(e, 'Upload')); markField(e.field); };
      let options;
      try {
        if (!fileInput.files || !fileInput.files.length) throw fieldError('file', 'choose the CSV file of the record');
        options = collectOptions(form);
        if (!options.signal) throw fieldError('signal', 'give the signal column to analyse (its header name, e.g. a1)');
        if (priority.value.trim() !== '' && !Number.isInteger(Number(priority.value.trim()))) throw fieldError('priority', 'priority must be an integer');
      } catch (e) { showErr(e); return; }
      const fd = new FormData();
      fd.append('file', fileInput.files[0], fileInput.files[0].name);
      if (encInput.files && encInput.files.length) fd.append('encoder', encInput.files[0], encInput.files[0].name);
      fd.append('options', new Blob([JSON.stringify(options)], { type: 'application/json' }), 'options.json');
      const m = localInputToUtc(measured.value);
      if (m) fd.append('measured_at', m);
      fd.append('baseline', baseline.checked ? 'true' : 'false');
      if (label.value !== '') fd.append('label', label.value);
      if (priority.value.trim() !== '') fd.append('priority', priority.value.trim());

      submit.disabled = true;
      progress.value = 0;
      progress.max = fileInput.files[0].size || 1;
      status.textContent = 'uploading…';
      status.className = 'upload-status';
      let job;
      try {
        job = await xhrUpload(`/v1/assets/${enc(asset)}/records`, fd, (loaded, total) => {
          progress.max = total || 1;
          progress.value = loaded;
          status.textContent = `uploading ${fmtBytes(loaded)} of ${fmtBytes(total)}…`;
        });
      } catch (e) {
        submit.disabled = false;
        status.textContent = 'upload failed';
        status.classList.add('is-failed');
        if (e && e.status === 401) { unauthorized(); return; }
        showErr(e);
        return;
      }
      progress.value = progress.max;
      submit.disabled = false;
      await pollJob(ctx, job.id, status, async (final) => {
        if (final.state === 'succeeded') { form.reset(); progress.value = 0; }
        await onDone();
      }, job.record_id ? h('a', { href: recordHref(asset, job.record_id) }, 'open the record') : null);
    }, 'Upload'));

    return h('section', { class: 'panel' },
      h('div', { class: 'panel-head' }, h('h2', null, 'Upload a record'), h('span', { class: 'muted' }, 'CSV, analysed on the server queue; options as in ', h('code', null, 'motorgear analyze'))),
      h('div', { class: 'panel-body' }, form));
  }

  function xhrUpload(url, formData, onProgress) {
    return new Promise((resolve, reject) => {
      const xhr = new XMLHttpRequest();
      xhr.open('POST', url);
      const t = getToken();
      if (t) xhr.setRequestHeader('Authorization', `Bearer ${t}`);
      xhr.setRequestHeader('Accept', 'application/json');
      xhr.upload.addEventListener('progress', (e) => { if (e.lengthComputable) onProgress(e.loaded, e.total); });
      xhr.addEventListener('load', () => {
        if (xhr.status >= 200 && xhr.status < 300) {
          try { resolve(JSON.parse(xhr.responseText)); } catch (e) { reject(new ApiError(xhr.status, { title: 'Bad response', detail: 'the server answered with something that is not JSON' })); }
        } else {
          reject(new ApiError(xhr.status, problemFromXhr(xhr)));
        }
      });
      xhr.addEventListener('error', () => reject(new ApiError(0, { title: 'Network error', detail: 'the upload did not reach the server' })));
      xhr.addEventListener('abort', () => reject(new ApiError(0, { title: 'Aborted', detail: 'the upload was aborted' })));
      xhr.send(formData);
    });
  }

  // Polls a job every 500 ms, writing "job <id> <state> …" into el; the text ends with the
  // final state word (or "failed: <error>").
  async function pollJob(ctx, id, el, onFinal, extra) {
    for (;;) {
      if (!ctx.alive) return;
      let job;
      try {
        job = await api(`/v1/jobs/${enc(id)}`, { signal: ctx.signal });
      } catch (e) {
        if (!ctx.alive || (e && e.name === 'AbortError')) return;
        throw e;
      }
      if (!ctx.alive) return;
      const pct = Math.round((job.progress ? job.progress.fraction : 0) * 100);
      clear(el);
      el.className = `upload-status is-${job.state}`;
      const jobLink = h('a', { href: jobHref(job.id), class: 'mono' }, shortId(job.id));
      if (!FINAL.has(job.state)) {
        const bits = [job.state === 'running' ? `${pct} %` : null, job.progress && job.progress.message ? job.progress.message : null,
          job.error ? `retrying after: ${job.error.detail}` : null].filter(Boolean);
        el.append('job ', jobLink, ` ${job.state}`, bits.length ? ` (${bits.join(', ')})` : '');
        await new Promise((res) => ctx.later(res, 500));
        continue;
      }
      if (job.state === 'failed') {
        const err = job.error ? `${job.error.title}: ${job.error.detail}` : 'no error given';
        el.append('job ', jobLink, ` failed: ${err}`);
      } else {
        if (extra && job.state === 'succeeded') el.append(extra, ' · ');
        el.append('job ', jobLink, ` ${job.state}`);
      }
      if (onFinal) await onFinal(job);
      return;
    }
  }

  // ---------------------------------------------------------------- record page

  async function pageRecord(ctx, main, r) {
    const { asset, id } = r;
    const base = recordPath(asset, id);
    const rec = await api(base, { signal: ctx.signal });
    // On a first load boot.js asks for the rest as soon as the record arrives.
    await app.earlyReady;
    if (!ctx.alive) return;
    const channels = (rec.channels || []).map((c) => c.channel);
    const st = { channel: recordChannel(rec, r.query), log: r.query.get('log') === 'true' };
    const analysed = rec.job.state === 'succeeded' && channels.length > 0;
    // Everything else the page needs is asked for at once: the job, the thresholds, and
    // (once analysed) the channel's current IRatios and its plots.
    const early = analysed ? prefetchChannel(rec.channels.find((c) => c.channel === st.channel) || rec.channels[0]) : null;
    const [job] = await Promise.all([
      api(`/v1/jobs/${enc(rec.job.id)}`, { signal: ctx.signal }).catch((e) => { if (e.status === 404) return null; throw e; }),
      app.thresholds ? null : fetchAssets(ctx).catch(() => null),
    ]);
    if (!ctx.alive) return;
    const title = rec.label === null || rec.label === undefined || rec.label === '' ? `Record ${shortId(rec.id)}` : rec.label;
    document.title = `${title} · ${asset} · motorgear`;

    clear(main);
    main.append(breadcrumb({ text: 'Assets', href: '#/' }, { text: asset, href: assetHref(asset) }, { text: title }));

    const headActions = h('div', { class: 'head-actions' });
    if (canWrite()) {
      const tb = h('button', { type: 'button', class: 'btn baseline-toggle' }, rec.baseline ? 'Unset baseline' : 'Mark as baseline');
      tb.addEventListener('click', guard(ctx, async () => {
        tb.disabled = true;
        try { await api(base, { method: 'PATCH', json: { baseline: !rec.baseline }, signal: ctx.signal }); } finally { tb.disabled = false; }
        route();
      }, 'Baseline'));
      const del = h('button', { type: 'button', class: 'btn btn-danger delete' }, 'Delete record');
      del.addEventListener('click', guard(ctx, async () => {
        // eslint-disable-next-line no-alert
        if (!window.confirm(`Delete ${rec.label ? `“${rec.label}”` : 'this record'} measured ${fmtTime(rec.measured_at)} UTC?\nIts upload, spectra and analysis are removed.`)) return;
        await api(base, { method: 'DELETE', signal: ctx.signal });
        location.hash = assetHref(asset);
      }, 'Delete'));
      headActions.append(tb, del);
    }
    main.append(h('div', { class: 'page-head' },
      h('div', null,
        h('h1', { class: 'record-title' }, title, ' ', rec.baseline ? h('span', { class: 'badge badge-baseline' }, 'baseline') : null, ' ', stateBadge(rec.job.state)),
        h('p', { class: 'subtitle' }, `measured ${fmtTime(rec.measured_at)} UTC · record `, h('span', { class: 'mono' }, rec.id))),
      headActions));

    if (job && job.state === 'failed') {
      main.append(h('div', { id: 'job-error', class: 'error-box', role: 'alert' },
        h('div', { class: 'error-title' }, `Analysis failed: ${job.error ? job.error.title : 'unknown error'}${job.error ? ` (${job.error.kind})` : ''}`),
        job.error ? h('div', { class: 'error-detail' }, job.error.detail) : null));
    }
    if (!FINAL.has(rec.job.state)) {
      const status = h('div', { class: 'upload-status', id: 'record-job-status' });
      main.append(panel('Analysis in progress', status));
      await pollJob(ctx, rec.job.id, status, async () => { route(); });
      return;
    }
    if (rec.job.state !== 'succeeded' || !channels.length) {
      main.append(panel('Record', metaTable(rec, null, job)));
      if (rec.job.state === 'cancelled') main.append(h('p', { class: 'muted' }, 'The analysis was cancelled.'));
      return;
    }

    // Current IRatios (against today's baseline) from the trend of every indicator.
    const body = h('div');

    // A plot's SVG as a blob (the token cannot go in an image's URL).
    function plotBlob(channel, kind, log) {
      return api(recordPlotPath(asset, id, channel, kind, log), { raw: true, signal: ctx.signal }).then((resp) => resp.blob());
    }

    // A channel's current IRatios and its plots, asked for together (boot.js
    // `recordRequests` asks for the same on a first load). Failures are handled where the
    // results are used.
    function prefetchChannel(chan) {
      const trend = api(recordTrendPath(asset, rec, chan.channel), { signal: ctx.signal });
      trend.catch(() => {});
      const plots = {};
      for (const kind of recordPlotKinds(chan.report)) {
        plots[kind] = plotBlob(chan.channel, kind, st.log);
        plots[kind].catch(() => {});
      }
      return { channel: chan.channel, log: st.log, trend, plots };
    }
    main.append(body);

    async function render(pre) {
      clear(body);
      const chan = rec.channels.find((c) => c.channel === st.channel) || rec.channels[0];
      const rep = chan.report || {};
      const fetched = pre && pre.channel === chan.channel && pre.log === st.log ? pre : prefetchChannel(chan);
      let now = null;
      try {
        const t = await fetched.trend;
        now = t.points.find((p) => p.record_id === rec.id) || null;
      } catch (e) {
        if (e.name === 'AbortError' || !ctx.alive) return;
      }
      if (!ctx.alive) return;

      const controls = h('div', { class: 'controls' });
      if (channels.length > 1) {
        const sel = h('select', { id: 'channel', name: 'channel', 'aria-label': 'Channel' }, channels.map((c) => h('option', { value: c, selected: c === chan.channel }, c)));
        sel.addEventListener('change', guard(ctx, async () => { st.channel = sel.value; setQuery({ channel: st.channel, log: st.log ? 'true' : null }); await render(); }, 'Channel'));
        controls.append(h('label', { class: 'ctl' }, h('span', null, 'Channel'), sel), h('span', { class: 'muted small' }, `${channels.length} analysed channels: ${channels.join(', ')}`));
      } else {
        controls.append(h('span', { class: 'ctl-static' }, 'Channel ', h('strong', null, chan.channel)));
      }

      // indicators
      const rows = INDICATORS.map(([k, n]) => {
        const v = rep.indicators ? rep.indicators[k] : chan.indicators[k];
        const irNow = now && now.iratios_percent ? now.iratios_percent[k] : null;
        const irThen = rep.iratio_percent ? rep.iratio_percent[k] : null;
        const why = rep.iratio_undefined ? rep.iratio_undefined[k] : null;
        return h('tr', { dataset: { indicator: k } },
          h('th', { scope: 'row', class: 'ind-name' }, n, h('div', { class: 'ind-help' }, IND_HELP[k] || '')),
          h('td', { class: 'num value' }, fmtNum(v, 4)),
          h('td', { class: ['num iratio', iratioLevel(irNow)] }, now ? fmtPct(irNow) : '—'),
          h('td', { class: ['num iratio-then muted'] }, irThen === null || irThen === undefined ? (why ? h('span', { class: 'why', title: why }, '—') : '—') : fmtPct(irThen)),
          h('td', { class: 'note muted' }, irThen === null && why ? why : ''));
      });
      const indTable = h('table', { id: 'indicators', class: 'data compact' },
        h('thead', null, h('tr', null, h('th', null, 'Indicator'), h('th', { class: 'num' }, 'Value'), h('th', { class: 'num' }, 'IRatio'), h('th', { class: 'num' }, 'IRatio at analysis'), h('th', null, 'Note'))),
        h('tbody', null, rows));

      const warnings = rep.warnings || [];
      const warnList = h('ul', { id: 'warnings', class: 'warnings' }, warnings.map((w) => h('li', null, w)));

      body.append(controls);
      body.append(h('div', { class: 'cols' },
        panel([h('h2', null, 'Condition indicators'), h('span', { class: 'muted' }, 'IRatio against the current baseline mean X₀')], indTable),
        h('div', { class: 'col-side' },
          panel('Analysis', metaTable(rec, rep, job)),
          panel([h('h2', null, 'Warnings'), h('span', { class: ['count', warnings.length ? 'count-warn' : ''] }, String(warnings.length))], warnList, warnings.length ? null : h('p', { class: 'muted small' }, 'No warnings.')))));

      // plots
      const logBox = h('input', { type: 'checkbox', id: 'log', checked: st.log });
      const plotGrid = h('div', { class: 'plots' });
      const plotPanel = panel([h('h2', null, 'Waveforms and spectra'), h('label', { class: 'ctl check', for: 'log' }, logBox, h('span', null, 'dB scale (spectra)'))], plotGrid);
      body.append(plotPanel);
      const urls = [];
      const kinds = [['waveforms', 'Synchronous average and difference signal'], ['amplitude', 'Amplitude spectrum (raw signal)'], ['order', 'Order spectrum of the average'], ['psd', 'Power spectral density (Welch)']];
      // The speed that order tracking found, when the angle came from the vibration itself.
      if (rep.asa && rep.asa.source === 'order-tracked' && rep.fs_hz) kinds.push(['speed', 'Speed tracked from the vibration']);
      function loadPlots(blobs) {
        for (const u of urls.splice(0)) ctx.revoke(u);
        clear(plotGrid);
        for (const [kind, cap] of kinds) {
          // Spectra in Hz need the sample rate: say so instead of asking for a plot that
          // does not exist (the request would only log an error).
          if ((kind === 'amplitude' || kind === 'psd') && !rep.fs_hz) {
            plotGrid.append(h('figure', { class: 'plot-fig', dataset: { kind } }, h('figcaption', null, h('span', null, cap)),
              h('div', { class: 'img-box' }, h('div', { class: 'plot-missing' }, 'No sample rate was given (fs or a time column), so there is no spectrum in Hz; the order spectrum needs none.'))));
            continue;
          }
          const img = h('img', { class: 'plot', alt: `${cap}, channel ${chan.channel}`, dataset: { kind }, width: 900, height: 500 });
          const links = h('span', { class: 'fig-links' });
          const fig = h('figure', { class: 'plot-fig', dataset: { kind } }, h('figcaption', null, h('span', null, cap), links), h('div', { class: 'img-box loading-box' }, img));
          plotGrid.append(fig);
          (blobs && blobs[kind] ? blobs[kind] : plotBlob(chan.channel, kind, st.log))
            .then((blob) => {
              if (!ctx.alive) return;
              const u = ctx.blobUrl(blob);
              urls.push(u);
              img.src = u;
              img.parentNode.classList.remove('loading-box');
              links.append(h('a', { href: u, target: '_blank', rel: 'noopener' }, 'open ↗'), h('a', { href: u, download: `${asset}-${chan.channel}-${kind}${st.log && kind !== 'waveforms' && kind !== 'speed' ? '-db' : ''}.svg` }, 'SVG'));
            })
            .catch((e) => {
              if (!ctx.alive || (e && e.name === 'AbortError')) return;
              const box = img.parentNode;
              box.classList.remove('loading-box');
              clear(box).append(h('div', { class: 'plot-missing' }, e instanceof ApiError ? e.detail : String(e)));
              img.remove();
            });
        }
      }
      logBox.addEventListener('change', () => { st.log = logBox.checked; setQuery({ channel: channels.length > 1 ? st.channel : null, log: st.log ? 'true' : null }); loadPlots(); });
      loadPlots(fetched.plots);

      // peaks
      const peaks = (rep.peaks || []).slice().sort((a, b) => (a.spectrum === b.spectrum ? b.amplitude - a.amplitude : a.spectrum === 'amplitude' ? -1 : 1));
      const peakRows = peaks.map((p) => h('tr', { class: `peak-${p.spectrum}` },
        h('td', null, p.spectrum === 'amplitude' ? 'amplitude (Hz)' : 'order (ASA)'),
        h('td', { class: 'num' }, fmtNum(p.frequency_hz, 4)),
        h('td', { class: 'num' }, fmtNum(p.order, 4)),
        h('td', { class: 'num' }, fmtNum(p.amplitude)),
        h('td', { class: 'mono' }, p.label === null || p.label === undefined ? h('span', { class: 'muted' }, 'unlabelled') : p.label),
        h('td', { class: 'num muted' }, p.label_offset === null || p.label_offset === undefined ? '—' : `${p.label_offset > 0 ? '+' : ''}${fmtNum(p.label_offset)} ${p.spectrum === 'amplitude' ? 'Hz' : 'ord'}`)));
      const peaksTable = h('table', { id: 'peaks', class: 'data compact' },
        h('thead', null, h('tr', null, h('th', null, 'Spectrum'), h('th', { class: 'num' }, 'Frequency (Hz)'), h('th', { class: 'num' }, 'Order'), h('th', { class: 'num' }, 'Amplitude'), h('th', null, 'Label'), h('th', { class: 'num' }, 'Offset'))),
        h('tbody', null, peakRows.length ? peakRows : h('tr', null, h('td', { colSpan: 6, class: 'muted' }, 'No peaks reported.'))));

      const ch = enc(chan.channel);
      const dl = h('div', { class: 'downloads', id: 'downloads' },
        downloadLink(ctx, 'Result JSON', `/v1/jobs/${enc(rec.job.id)}/result`, `${asset}-${rec.id}-result.json`, 'download-result'),
        downloadLink(ctx, 'Record JSON', base, `${asset}-${rec.id}.json`, 'download-record'),
        downloadLink(ctx, 'Spectra JSON', `${base}/spectra?channel=${ch}`, `${asset}-${rec.id}-${chan.channel}-spectra.json`, 'download-spectra'),
        downloadLink(ctx, 'Amplitude CSV', `${base}/spectra?channel=${ch}&format=csv&spectrum=amplitude`, `${asset}-${rec.id}-${chan.channel}-amplitude.csv`, 'download-amplitude-csv'),
        downloadLink(ctx, 'PSD CSV', `${base}/spectra?channel=${ch}&format=csv&spectrum=psd`, `${asset}-${rec.id}-${chan.channel}-psd.csv`, 'download-psd-csv'),
        downloadLink(ctx, 'Order CSV', `${base}/spectra?channel=${ch}&format=csv&spectrum=order`, `${asset}-${rec.id}-${chan.channel}-order.csv`, 'download-order-csv'));

      body.append(h('div', { class: 'cols' },
        panel([h('h2', null, 'Spectral peaks'), h('span', { class: 'muted' }, 'labelled against the stage’s characteristic frequencies')], peaksTable),
        h('div', { class: 'col-side' }, panel('Downloads', dl))));
    }
    await render(early);
  }

  function metaTable(rec, rep, job) {
    const asa = rep && rep.asa ? rep.asa : null;
    const rows = [
      ['Measured at', `${fmtTime(rec.measured_at)} UTC`],
      ['Uploaded', `${fmtTime(rec.created_at)} UTC`],
      ['Baseline', rec.baseline ? 'yes' : 'no'],
      ['Upload size', rec.upload_bytes ? fmtBytes(rec.upload_bytes) : (rec.upload_bytes === 0 ? 'simulated' : '—')],
      rec.upload_purged_at ? ['Upload purged', `${fmtTime(rec.upload_purged_at)} UTC`] : null,
      ['Analysis job', h('a', { href: jobHref(rec.job.id) }, stateBadge(rec.job.state), ' ', h('span', { class: 'mono' }, shortId(rec.job.id)))],
      job && job.finished_at && job.started_at ? ['Run time', fmtDuration((Date.parse(job.finished_at) - Date.parse(job.started_at)) / 1000)] : null,
      rep ? ['Samples', `${rep.samples}${rep.fs_hz ? ` at ${fmtNum(rep.fs_hz, 5)} Hz` : ''}${rep.duration_s ? ` (${fmtNum(rep.duration_s)} s)` : ''}`] : null,
      asa ? ['Averaged shaft', `${asa.target} (encoder shaft ${asa.encoder_shaft}), source ${asa.source}`] : null,
      asa ? ['Revolutions', `${asa.revolutions} × ${asa.samples_per_rev} points/rev`] : null,
      asa && asa.mean_speed_hz !== null ? ['Target speed', `${fmtNum(asa.mean_speed_hz, 4)} Hz (${fmtNum(asa.min_speed_hz, 4)} … ${fmtNum(asa.max_speed_hz, 4)})`] : null,
      asa && asa.period_samples !== undefined ? ['Period', `${fmtNum(asa.period_samples, 5)} samples (nominal ${fmtNum(asa.period_nominal_samples, 5)}, ${asa.period_method || '—'}, r = ${fmtNum(asa.period_correlation)})`] : null,
      asa && asa.kinematics ? ['Gearbox', asa.kinematics === 'unknown' ? 'unknown: regular signal found in the data' : asa.kinematics] : null,
      asa && asa.mesh_order !== null && asa.mesh_order !== undefined ? ['Mesh order', `${fmtNum(asa.mesh_order, 5)} /rev${asa.mesh_order_is_integer ? '' : ' (not synchronous)'}`] : null,
      asa && asa.dominant_orders ? ['Regular orders', asa.dominant_orders.orders.length ? asa.dominant_orders.orders.map((o) => o.order).join(', ') : 'none stood out'] : null,
    ].filter(Boolean);
    return h('table', { class: 'kv', id: 'record-meta' }, h('tbody', null, rows.map(([k, v]) => h('tr', null, h('th', { scope: 'row' }, k), h('td', null, v)))));
  }

  // ---------------------------------------------------------------- jobs page

  async function pageJobs(ctx, main, r) {
    document.title = 'Jobs · motorgear';
    const st = jobsFilter(r.query);
    clear(main);
    const updated = h('span', { class: 'muted small', id: 'jobs-updated' });
    const stateSel = h('select', { id: 'job-state-filter', 'aria-label': 'State' }, h('option', { value: '' }, 'all states'), JOB_STATES.map((x) => h('option', { value: x, selected: x === st.state }, x)));
    const kindSel = h('select', { id: 'job-kind-filter', 'aria-label': 'Kind' }, h('option', { value: '' }, 'all kinds'), JOB_KINDS.concat(st.kind && !JOB_KINDS.includes(st.kind) ? [st.kind] : []).map((x) => h('option', { value: x, selected: x === st.kind }, x)));
    const limitSel = h('select', { id: 'job-limit', 'aria-label': 'Rows' }, [25, 50, 100, 200, 500].map((n) => h('option', { value: String(n), selected: n === st.limit }, `${n} rows`)));
    const tableBox = h('div', { class: 'table-wrap' });
    const more = h('div', { class: 'muted small' });
    main.append(h('div', { class: 'page-head' }, h('div', null, h('h1', null, 'Jobs'), h('p', { class: 'subtitle' }, st.parent ? ['The scenario jobs of campaign ', h('a', { id: 'jobs-parent', href: jobHref(st.parent), class: 'mono' }, shortId(st.parent)), ', newest first. ', h('a', { href: '#/jobs' }, 'All jobs'), '. Refreshes every 2 s.'] : 'The analysis and simulation queue, newest first. Refreshes every 2 s.'))));
    const formsBox = h('div');
    main.append(formsBox);
    main.append(panel([h('h2', null, 'Queue'), h('div', { class: 'controls inline' },
      h('label', { class: 'ctl' }, h('span', null, 'State'), stateSel),
      h('label', { class: 'ctl' }, h('span', null, 'Kind'), kindSel),
      h('label', { class: 'ctl' }, limitSel), updated)], tableBox, more));

    const write = canWrite();
    const tbody = h('tbody');
    const table = h('table', { id: 'jobs', class: 'data' },
      h('thead', null, h('tr', null,
        h('th', null, 'State'), h('th', null, 'Kind'), h('th', null, 'Asset'), h('th', null, 'Job'), h('th', { class: 'progress-col' }, 'Progress'),
        h('th', { class: 'num' }, 'Attempts'), h('th', null, 'Created (UTC)'), h('th', null, 'Finished (UTC)'), h('th', { class: 'num' }, 'Run time'),
        h('th', null, 'Error'), h('th', null, write ? 'Actions' : ''))),
      tbody);
    tableBox.append(table);

    table.addEventListener('click', guard(ctx, async (ev) => {
      const btn = ev.target.closest('button.cancel');
      if (!btn) return;
      const id = btn.closest('tr').dataset.job;
      btn.disabled = true;
      try { await api(`/v1/jobs/${enc(id)}/cancel`, { method: 'POST', signal: ctx.signal }); } finally { btn.disabled = false; }
      await refresh();
    }, 'Cancel'));

    function row(j) {
      const pct = Math.round((j.progress ? j.progress.fraction : 0) * 100);
      const runtime = j.started_at ? ((j.finished_at ? Date.parse(j.finished_at) : Date.now()) - Date.parse(j.started_at)) / 1000 : null;
      const canCancel = write && (j.state === 'queued' || j.state === 'running');
      const prog = h('progress', { max: 100, value: pct, class: `bar bar-${j.state}` });
      return h('tr', { dataset: { job: j.id, state: j.state }, class: `job-${j.state}` },
        h('td', null, stateBadge(j.state), j.cancel_requested && !FINAL.has(j.state) ? h('span', { class: 'muted small' }, ' cancelling') : null),
        h('td', null, j.kind),
        h('td', null, j.asset ? h('a', { href: assetHref(j.asset) }, j.asset) : h('span', { class: 'muted' }, '—')),
        h('td', { class: 'mono small' }, h('a', { href: jobHref(j.id), title: j.id }, shortId(j.id))),
        h('td', { class: 'progress-col' }, h('div', { class: 'progress-cell' }, prog, h('span', { class: 'num pct' }, `${pct} %`)),
          j.progress && j.progress.message && !FINAL.has(j.state) ? h('div', { class: 'small muted msg' }, j.progress.message) : null),
        h('td', { class: 'num' }, `${j.attempts}/${j.max_attempts}`),
        h('td', { class: 'time', title: `${fmtTime(j.created_at)} UTC (${fmtAgo(j.created_at)})` }, fmtTime(j.created_at).slice(5)),
        h('td', { class: 'time', title: j.finished_at ? `${fmtTime(j.finished_at)} UTC` : '' }, j.finished_at ? fmtTime(j.finished_at).slice(5) : h('span', { class: 'muted' }, '—')),
        h('td', { class: 'num' }, fmtDuration(runtime)),
        h('td', { class: 'col-error' }, j.error ? h('div', { class: ['err-text', j.state === 'failed' ? 'err' : 'warn-text'], title: `${j.error.title}: ${j.error.detail}` }, h('strong', null, j.error.title), ': ', j.error.detail) : ''),
        h('td', { class: 'col-actions' },
          h('a', { href: jobHref(j.id), class: ['btn btn-small view', j.kind === 'campaign' && j.state === 'succeeded' ? 'btn-accent' : ''] }, 'view'),
          canCancel ? h('button', { type: 'button', class: 'btn btn-small btn-danger cancel' }, 'Cancel') : null));
    }

    async function refresh() {
      const data = await api(jobsPath(st), { signal: ctx.signal });
      if (!ctx.alive) return;
      const frag = document.createDocumentFragment();
      for (const j of data.jobs) frag.append(row(j));
      if (!data.jobs.length) frag.append(h('tr', null, h('td', { colSpan: 11, class: 'empty' }, st.state || st.kind || st.parent ? 'No job matches the filters.' : 'No jobs yet.')));
      clear(tbody).append(frag);
      updated.textContent = `updated ${fmtTime(new Date().toISOString()).slice(11)} UTC`;
      more.textContent = data.next_cursor ? `Showing the newest ${data.jobs.length}; more exist (raise the row limit or filter).` : '';
    }

    let failures = 0;
    async function loop() {
      try { await refresh(); failures = 0; } catch (e) {
        if (!ctx.alive || (e && (e.name === 'AbortError' || e.status === 401))) return;
        failures++;
        if (failures === 1) report(ctx, e, 'Jobs');
      }
      ctx.later(loop, 2000);
    }
    const onFilter = () => {
      st.state = stateSel.value; st.kind = kindSel.value; st.limit = Number(limitSel.value);
      setQuery({ state: st.state, kind: st.kind, parent: st.parent || null, limit: st.limit !== 25 ? st.limit : null });
      guard(ctx, refresh, 'Jobs')();
    };
    stateSel.addEventListener('change', onFilter);
    kindSel.addEventListener('change', onFilter);
    limitSel.addEventListener('change', onFilter);

    await refresh();
    ctx.later(loop, 2000);

    if (write) formsBox.append(h('div', { class: 'cols cols-even' }, simulateForm(ctx, refresh), campaignForm(ctx, refresh)));
  }

  function presetOptions(selected) {
    return [
      h('optgroup', { label: 'Decoupled, sun driven at 14.911 Hz (table 5)' }, PRESETS.filter((p) => p[1] === 'decoupled').map(([k, , d]) => h('option', { value: k, selected: k === selected }, `${k} — ${d}`))),
      h('optgroup', { label: 'Coupled with the induction motor, 30 Hz (tables 3-4)' }, PRESETS.filter((p) => p[1] === 'coupled').map(([k, , d]) => h('option', { value: k, selected: k === selected }, `${k} — ${d}`))),
    ];
  }

  function simulateForm(ctx, onQueued) {
    const preset = h('select', { id: 'preset', name: 'preset' }, presetOptions('g75'));
    const duration = h('input', { type: 'text', id: 'sim-duration', name: 'duration_s', inputMode: 'decimal', placeholder: 'preset default (3 s)', autocomplete: 'off' });
    const asset = h('input', { type: 'text', id: 'sim-asset', name: 'asset', placeholder: 'optional, e.g. sim-rig', autocomplete: 'off', spellcheck: false });
    const baseline = h('input', { type: 'checkbox', id: 'sim-baseline', name: 'baseline' });
    const label = h('input', { type: 'text', id: 'sim-label', name: 'label', maxLength: 256, placeholder: 'default: simulation <preset>', autocomplete: 'off' });
    const measured = h('input', { type: 'datetime-local', id: 'sim-measured-at', name: 'measured_at', step: 1 });
    const status = h('div', { id: 'simulate-status', class: 'upload-status', 'aria-live': 'polite' });
    const errors = h('div', { class: 'form-errors' });
    const btn = h('button', { type: 'submit', class: 'btn btn-primary' }, 'Run simulation');
    const f = (lbl, input, help) => h('label', { class: 'field', for: input.id }, h('span', { class: 'field-label' }, lbl), input, help ? h('span', { class: 'field-help' }, help) : null);
    const form = h('form', { id: 'simulate', class: 'upload-form', autocomplete: 'off', noValidate: true },
      h('div', { class: 'grid grid-2' },
        f('Scenario preset', preset, 'the paper’s cases, 35 % load'),
        f('Duration (s)', duration, 'override duration_s, ≤ 60'),
        f('Attach to asset', asset, 'joins the asset’s records and trend'),
        f('Label', label),
        f('Measured at (UTC)', measured, 'with an asset; default now'),
        h('label', { class: 'field check', for: 'sim-baseline' }, baseline, h('span', null, 'Baseline record'), h('span', { class: 'field-help' }, 'with an asset'))),
      errors, h('div', { class: 'form-actions' }, btn, status));
    form.addEventListener('submit', guard(ctx, async (ev) => {
      ev.preventDefault();
      clear(errors);
      const body = { preset: preset.value };
      try {
        const d = duration.value.trim();
        if (d) {
          const n = Number(d);
          if (!(n > 0)) throw fieldError('duration_s', 'duration must be a positive number of seconds');
          body.set = { duration_s: n };
        }
        const a = asset.value.trim();
        if (a) {
          if (!ASSET_RE.test(a)) throw fieldError('asset', 'asset names are 1 to 128 letters, digits, ".", "_" or "-", not starting with "."');
          body.asset = a;
          if (baseline.checked) body.baseline = true;
          const m = localInputToUtc(measured.value);
          if (m) body.measured_at = m;
        }
        if (label.value) body.label = label.value;
      } catch (e) { errors.append(errorBox(e, 'Simulation')); return; }
      btn.disabled = true;
      let job;
      try {
        job = await api('/v1/simulations', { method: 'POST', json: body, signal: ctx.signal });
      } catch (e) {
        if (e.name === 'AbortError') return;
        errors.append(errorBox(e, 'Simulation'));
        return;
      } finally { btn.disabled = false; }
      onQueued().catch(() => {});
      await pollJob(ctx, job.id, status, () => onQueued(),
        job.record_id && body.asset ? h('a', { href: recordHref(body.asset, job.record_id) }, 'open the record') : h('a', { href: jobHref(job.id) }, 'view the result'));
    }, 'Simulation'));
    return h('section', { class: 'panel' }, h('div', { class: 'panel-head' }, h('h2', null, 'Run a simulation'), h('span', { class: 'muted' }, 'lateral-torsional stage model, analysed like an upload')), h('div', { class: 'panel-body' }, form));
  }

  function campaignForm(ctx, onQueued) {
    const paper = h('input', { type: 'radio', name: 'which', id: 'campaign-paper', value: 'paper', checked: true });
    const sel = h('input', { type: 'radio', name: 'which', id: 'campaign-presets', value: 'presets' });
    const boxes = PRESETS.map(([k, , d]) => h('label', { class: 'chip', title: d }, h('input', { type: 'checkbox', name: 'presets', value: k, checked: ['b0g0', 'b1g0', 'b0g25'].includes(k) }), h('span', null, k)));
    const duration = h('input', { type: 'text', id: 'campaign-duration', name: 'duration_s', inputMode: 'decimal', placeholder: '8 (default)', autocomplete: 'off' });
    const status = h('div', { id: 'campaign-status', class: 'upload-status', 'aria-live': 'polite' });
    const errors = h('div', { class: 'form-errors' });
    const btn = h('button', { type: 'submit', class: 'btn btn-primary' }, 'Run campaign');
    const chips = h('div', { class: 'chips' }, boxes);
    const syncChips = () => chips.classList.toggle('disabled', paper.checked);
    paper.addEventListener('change', syncChips);
    sel.addEventListener('change', syncChips);
    syncChips();
    const f = (lbl, input, help) => h('label', { class: 'field', for: input.id }, h('span', { class: 'field-label' }, lbl), input, help ? h('span', { class: 'field-help' }, help) : null);
    const form = h('form', { id: 'campaign', class: 'upload-form', autocomplete: 'off', noValidate: true },
      h('div', { class: 'radios' },
        h('label', { class: 'check', for: 'campaign-paper' }, paper, h('span', null, 'The paper’s nine scenarios (tables 3-5)')),
        h('label', { class: 'check', for: 'campaign-presets' }, sel, h('span', null, 'Selected presets:'))),
      chips,
      h('div', { class: 'grid grid-2' }, f('Duration per scenario (s)', duration, '≤ 60; 8 s resolves the (1 ± 2s)f₁ sidebands'), h('p', { class: 'field-help' }, 'Each scenario runs as a job of its own, on any worker; the campaign joins them.')),
      errors, h('div', { class: 'form-actions' }, btn, status));
    form.addEventListener('submit', guard(ctx, async (ev) => {
      ev.preventDefault();
      clear(errors);
      const body = {};
      try {
        if (paper.checked) body.paper = true;
        else {
          body.presets = boxes.map((b) => b.querySelector('input')).filter((i) => i.checked).map((i) => i.value);
          if (!body.presets.length) throw fieldError('presets', 'select at least one preset');
        }
        const d = duration.value.trim();
        if (d) { const n = Number(d); if (!(n > 0)) throw fieldError('duration_s', 'duration must be a positive number of seconds'); body.duration_s = n; }
      } catch (e) { errors.append(errorBox(e, 'Campaign')); return; }
      btn.disabled = true;
      let job;
      try {
        job = await api('/v1/campaigns', { method: 'POST', json: body, signal: ctx.signal });
      } catch (e) {
        if (e.name === 'AbortError') return;
        errors.append(errorBox(e, 'Campaign'));
        return;
      } finally { btn.disabled = false; }
      onQueued().catch(() => {});
      await pollJob(ctx, job.id, status, () => onQueued(), h('a', { href: jobHref(job.id) }, 'view the tables'));
    }, 'Campaign'));
    return h('section', { class: 'panel' }, h('div', { class: 'panel-head' }, h('h2', null, 'Run a fault campaign'), h('span', { class: 'muted' }, 'FM4, M6A, Kurtosis beside the paper’s values')), h('div', { class: 'panel-body' }, form));
  }

  // ---------------------------------------------------------------- job page

  async function pageJob(ctx, main, r) {
    const id = r.id;
    document.title = `Job ${shortId(id)} · motorgear`;
    const job = await api(`/v1/jobs/${enc(id)}`, { signal: ctx.signal });
    if (!ctx.alive) return;
    clear(main);
    main.append(breadcrumb({ text: 'Jobs', href: '#/jobs' }, { text: `${job.kind} ${shortId(job.id)}` }));
    const actions = h('div', { class: 'head-actions' });
    if (canWrite() && !FINAL.has(job.state)) {
      const b = h('button', { type: 'button', class: 'btn btn-danger cancel' }, 'Cancel job');
      b.addEventListener('click', guard(ctx, async () => { b.disabled = true; await api(`/v1/jobs/${enc(id)}/cancel`, { method: 'POST', signal: ctx.signal }); route(); }, 'Cancel'));
      actions.append(b);
    }
    main.append(h('div', { class: 'page-head' }, h('div', null,
      h('h1', null, `${job.kind} job `, stateBadge(job.state)),
      h('p', { class: 'subtitle mono' }, job.id)), actions));
    const pct = Math.round((job.progress ? job.progress.fraction : 0) * 100);
    const runtime = job.started_at ? ((job.finished_at ? Date.parse(job.finished_at) : Date.now()) - Date.parse(job.started_at)) / 1000 : null;
    const kv = [
      ['State', stateBadge(job.state)],
      ['Kind / lane', `${job.kind} / ${job.lane}`],
      ['Asset', job.asset ? h('a', { href: assetHref(job.asset) }, job.asset) : '—'],
      job.parent_id ? ['Campaign', h('a', { id: 'job-parent', href: jobHref(job.parent_id), class: 'mono' }, shortId(job.parent_id))] : null,
      job.kind === 'campaign' ? ['Scenario jobs', h('a', { id: 'job-children', href: `#/jobs?parent=${enc(job.id)}` }, 'list')] : null,
      ['Progress', `${pct} %${job.progress && job.progress.message ? ` · ${job.progress.message}` : ''}`],
      ['Attempts', `${job.attempts} of ${job.max_attempts}`],
      ['Priority', String(job.priority)],
      ['Created (UTC)', fmtTime(job.created_at)],
      ['Started (UTC)', job.started_at ? fmtTime(job.started_at) : '—'],
      ['Finished (UTC)', job.finished_at ? fmtTime(job.finished_at) : '—'],
      ['Run time', fmtDuration(runtime)],
      job.cancel_requested ? ['Cancel requested', 'yes'] : null,
    ].filter(Boolean);
    if (job.state === 'succeeded') {
      append(actions, [downloadLink(ctx, 'Result JSON', `/v1/jobs/${enc(id)}/result`, `job-${id}-result.json`, 'download-result'),
        job.kind === 'simulate' ? downloadLink(ctx, 'Series CSV', `/v1/simulations/${enc(id)}/series`, `simulation-${id}.csv`, 'download-series') : null]);
    }
    main.append(h('div', { class: 'meta-strip', id: 'job-meta' }, kv.map(([k, v]) => h('div', { class: 'meta-item' }, h('div', { class: 'meta-label' }, k), h('div', { class: 'meta-value' }, v)))));
    const resultBox = h('div');
    main.append(resultBox);
    if (job.error) {
      resultBox.append(h('div', { id: 'job-error', class: 'error-box', role: 'alert' },
        h('div', { class: 'error-title' }, `${job.state === 'failed' ? 'Failed' : 'Last error (retrying)'}: ${job.error.title} (${job.error.kind})`),
        h('div', { class: 'error-detail' }, job.error.detail)));
    }
    if (!FINAL.has(job.state)) {
      const status = h('div', { class: 'upload-status' });
      resultBox.append(panel('Progress', status));
      await pollJob(ctx, id, status, () => { route(); });
      return;
    }
    if (job.state !== 'succeeded') {
      if (!job.error) resultBox.append(panel(null, h('p', { class: 'muted' }, `The job was ${job.state}; it has no result.`)));
      return;
    }
    let res;
    try {
      res = await api(`/v1/jobs/${enc(id)}/result`, { signal: ctx.signal });
    } catch (e) {
      if (!ctx.alive || e.name === 'AbortError') return;
      resultBox.append(errorBox(e, 'Result'));
      return;
    }
    if (!ctx.alive) return;
    if (job.kind === 'campaign') resultBox.append(campaignView(res));
    else if (job.kind === 'analyze' || (job.kind === 'simulate' && res.record_id)) {
      resultBox.append(panel('Result', h('p', null, 'Analysis of record ', h('a', { href: recordHref(res.asset, res.record_id) }, h('span', { class: 'mono' }, res.record_id)), ` of asset ${res.asset}: ${(res.records || []).length} channel(s).`),
        analysisSummary(res.records || [])));
      if (res.simulation) resultBox.append(simulationView(ctx, id, res.simulation));
    } else if (job.kind === 'simulate') {
      resultBox.append(simulationView(ctx, id, res.simulation));
      resultBox.append(panel('Analysed channels', analysisSummary(res.records || [])));
    } else {
      resultBox.append(panel('Result', h('pre', { class: 'code' }, JSON.stringify(res, null, 2).slice(0, 20000))));
    }
  }

  function analysisSummary(records) {
    return h('div', { class: 'table-wrap' }, h('table', { class: 'data compact' },
      h('thead', null, h('tr', null, h('th', null, 'Channel'), h('th', { class: 'num' }, 'FM4'), h('th', { class: 'num' }, 'M6A'), h('th', { class: 'num' }, 'Kurtosis'), h('th', { class: 'num' }, 'NA4'), h('th', { class: 'num' }, 'RMS'), h('th', { class: 'num' }, 'Revs'), h('th', { class: 'num' }, 'Warnings'))),
      h('tbody', null, records.map((r) => h('tr', null, h('td', null, r.channel),
        h('td', { class: 'num' }, fmtNum(r.indicators.fm4)), h('td', { class: 'num' }, fmtNum(r.indicators.m6a)), h('td', { class: 'num' }, fmtNum(r.indicators.kurtosis)),
        h('td', { class: 'num' }, fmtNum(r.indicators.na4)), h('td', { class: 'num' }, fmtNum(r.indicators.rms)),
        h('td', { class: 'num' }, r.asa ? String(r.asa.revolutions) : '—'), h('td', { class: 'num' }, String((r.warnings || []).length)))))));
  }

  function simulationView(ctx, id, sim) {
    const sm = sim.summary || {};
    const fr = sm.frequencies || {};
    const img = h('img', { class: 'plot', alt: 'simulated sun-planet mesh force f_sp1', dataset: { kind: 'simulation' } });
    api(`/v1/simulations/${enc(id)}/plot.svg`, { raw: true, signal: ctx.signal }).then((r) => r.blob()).then((b) => { if (ctx.alive) img.src = ctx.blobUrl(b); })
      .catch((e) => { if (ctx.alive && e.name !== 'AbortError') img.replaceWith(h('div', { class: 'plot-missing' }, e.detail || String(e))); });
    return panel(`Simulation: ${sm.scenario || ''}`,
      h('table', { class: 'kv' }, h('tbody', null,
        [['Samples', String(sm.samples)], ['Sun speed', `${fmtNum(fr.sun_hz, 4)} Hz`], ['Carrier speed', `${fmtNum(fr.carrier_hz, 4)} Hz`], ['Mesh frequency', `${fmtNum(fr.mesh_hz, 4)} Hz`],
          ['Integration wall time', fmtDuration(sm.integration_wall_s)], sm.motor && sm.motor.operating_point ? ['Motor slip', fmtNum(sm.motor.operating_point.slip)] : null]
          .filter(Boolean).map(([k, v]) => h('tr', null, h('th', { scope: 'row' }, k), h('td', null, v))))),
      h('div', { class: 'img-box' }, img));
  }

  function campaignView(res) {
    const wrap = h('div', { id: 'campaign-result' });
    const groups = [['coupled', 'Coupled with the induction motor (tables 3-4)', res.coupled || []], ['decoupled', 'Decoupled, sun driven directly (table 5)', res.decoupled || []]];
    for (const [key, title, rows] of groups) {
      if (!rows.length) continue;
      const byName = new Map(rows.map((r) => [r.scenario, r]));
      const paperIr = (row, k) => {
        const ref = row.iratio_reference ? byName.get(row.iratio_reference) : null;
        if (!row.paper || !ref || !ref.paper || !ref.paper[k]) return null;
        return (row.paper[k] - ref.paper[k]) / ref.paper[k] * 100;
      };
      const body = rows.map((r) => h('tr', { dataset: { scenario: r.scenario } },
        h('th', { scope: 'row' }, r.scenario, r.scenario === r.iratio_reference ? h('span', { class: 'badge badge-baseline small' }, 'X₀') : null),
        h('td', { class: 'num muted' }, r.paper ? String(r.paper.table) : '—'),
        ...['fm4', 'm6a', 'kurtosis'].flatMap((k) => [
          h('td', { class: 'num ours' }, fmtNum(r[k])),
          h('td', { class: 'num paper' }, r.paper ? fmtNum(r.paper[k]) : '—'),
        ]),
        ...['fm4', 'm6a', 'kurtosis'].flatMap((k) => [
          h('td', { class: ['num ours iratio', iratioLevel(r.iratio_percent ? r.iratio_percent[k] : null)] }, fmtPct(r.iratio_percent ? r.iratio_percent[k] : null)),
          h('td', { class: 'num paper' }, fmtPct(paperIr(r, k))),
        ]),
        h('td', { class: 'num' }, String(r.revolutions)),
        h('td', { class: 'num' }, fmtNum(r.sun_speed_hz, 4))));
      const table = h('table', { id: `campaign-${key}`, class: 'data compact campaign-table' },
        h('thead', null,
          h('tr', null, h('th', { rowSpan: 2 }, 'Scenario'), h('th', { rowSpan: 2, class: 'num' }, 'Table'),
            h('th', { colSpan: 2, class: 'group' }, 'FM4'), h('th', { colSpan: 2, class: 'group' }, 'M6A'), h('th', { colSpan: 2, class: 'group' }, 'Kurtosis'),
            h('th', { colSpan: 2, class: 'group' }, 'IRatio FM4'), h('th', { colSpan: 2, class: 'group' }, 'IRatio M6A'), h('th', { colSpan: 2, class: 'group' }, 'IRatio Kurtosis'),
            h('th', { rowSpan: 2, class: 'num' }, 'Revs'), h('th', { rowSpan: 2, class: 'num' }, 'Sun (Hz)')),
          h('tr', null, ...Array.from({ length: 6 }, () => [h('th', { class: 'num sub' }, 'ours'), h('th', { class: 'num sub paper' }, 'paper')]).flat())),
        h('tbody', null, body));
      wrap.append(panel([h('h2', null, title), h('span', { class: 'muted' }, `IRatio against ${rows[0].iratio_reference || 'the group’s healthy case'}`)], h('div', { class: 'table-wrap' }, table)));

      if (key === 'coupled' && rows.some((r) => r.motor)) {
        const mrows = rows.filter((r) => r.motor).map((r) => {
          const m = r.motor;
          const sb = m.sideband_hz || [];
          const sd = m.sideband_db || [];
          return h('tr', null, h('th', { scope: 'row' }, r.scenario),
            h('td', { class: 'num' }, fmtNum(m.rotor_speed_hz, 4)),
            h('td', { class: 'num' }, m.slip !== undefined ? `${fmtNum(m.slip * 100)} %` : '—'),
            h('td', { class: 'num' }, fmtNum(m.fundamental_a)),
            h('td', { class: 'num' }, fmtNum(sb[0], 4)), h('td', { class: 'num' }, sd[0] === null || sd[0] === undefined ? '—' : `${fmtNum(sd[0])} dB`),
            h('td', { class: 'num' }, fmtNum(sb[1], 4)), h('td', { class: 'num' }, sd[1] === null || sd[1] === undefined ? '—' : `${fmtNum(sd[1])} dB`),
            h('td', { class: 'num' }, fmtNum(m.principal_slot_harmonic_hz, 4)), h('td', { class: 'num' }, m.principal_slot_harmonic_db === undefined ? '—' : `${fmtNum(m.principal_slot_harmonic_db)} dB`));
        });
        wrap.append(panel('Motor current signature (line current i_a)', h('div', { class: 'table-wrap' }, h('table', { id: 'campaign-motor', class: 'data compact' },
          h('thead', null, h('tr', null, h('th', null, 'Scenario'), h('th', { class: 'num' }, 'Rotor (Hz)'), h('th', { class: 'num' }, 'Slip'), h('th', { class: 'num' }, 'i_a at f₁ (A)'),
            h('th', { class: 'num' }, '(1−2s)f₁ (Hz)'), h('th', { class: 'num' }, 'level'), h('th', { class: 'num' }, '(1+2s)f₁ (Hz)'), h('th', { class: 'num' }, 'level'),
            h('th', { class: 'num' }, 'PSH Rf_r−f₁ (Hz)'), h('th', { class: 'num' }, 'level'))),
          h('tbody', null, mrows)))));
      }
    }
    wrap.append(h('p', { class: 'small muted' }, `${res.threads} scenario jobs, ${fmtDuration(res.wall_s)} from submission to result. The paper’s IRatios are computed here from its tabulated values against the same reference scenario.`));
    return wrap;
  }

  // ---------------------------------------------------------------- start

  window.addEventListener('hashchange', () => { route(); });
  window.addEventListener('unhandledrejection', (ev) => {
    const e = ev.reason;
    if (e && (e.name === 'AbortError' || e.status === 401)) { ev.preventDefault(); }
  });
  route();
})();
