// sessions.js: the /sessions page: lists `GET /api/sessions` with its filters (kept in the URL),
// and for a chosen session shows its trials, its recorded action counts
// (`/api/pages/sessions/{id}/actions`), the MCAP and .rrd downloads, "open in viewer" (the
// daemon streams the session to a running rerun viewer, following it while it records) and the
// viewer commands.
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  const { el } = TL;
  const PAGE = 50;
  const FIELDS = ['kind', 'scenario', 'status', 'tag', 'since', 'until'];
  let offset = 0;
  let dataDir = null;
  const VIEWER_URL = 'rerun+http://127.0.0.1:9876/proxy';

  /** Asks the daemon to stream session `id` to the viewer, then shows the stream's progress. */
  async function openInViewer(id) {
    const status = $('viewer-status');
    const token = TL.params().token;
    let stream;
    try {
      stream = await TL.postJSON(`/api/sessions/${id}/view`, { url: $('viewer-url').value.trim() }, token);
    } catch (e) {
      status.textContent = e.message;
      status.className = 'error';
      return;
    }
    status.className = 'muted';
    for (;;) {
      status.dataset.state = stream.state;
      status.textContent = `stream ${stream.stream_id}: ${stream.state}, ${stream.sent.cycles} cycles in ${stream.sent.parts} part(s)${stream.error ? ` — ${stream.error}` : ''}`;
      if (stream.state !== 'streaming') return;
      await new Promise((r) => setTimeout(r, 500));
      try {
        stream = await TL.getJSON(`/api/viewer/streams/${stream.stream_id}`);
      } catch (e) {
        status.textContent = e.message;
        return;
      }
    }
  }

  function filterFromUrl() {
    const p = TL.params();
    for (const f of FIELDS) if (p[f] !== undefined) $(`f-${f}`).value = p[f];
    offset = Number(p.offset || 0);
    return p;
  }

  function query() {
    const q = new URLSearchParams();
    for (const f of FIELDS) {
      const v = $(`f-${f}`).value.trim();
      if (v) q.set(f, v);
    }
    return q;
  }

  function pushUrl(extra) {
    const q = query();
    if (offset) q.set('offset', String(offset));
    for (const [k, v] of Object.entries(extra || {})) if (v !== null && v !== undefined) q.set(k, String(v));
    history.replaceState(null, '', `/sessions${q.toString() ? `?${q}` : ''}`);
  }

  async function load() {
    TL.clearError();
    const q = query();
    q.set('limit', String(PAGE));
    q.set('offset', String(offset));
    let body;
    try {
      body = await TL.getJSON(`/api/sessions?${q}`);
    } catch (e) {
      TL.showError(e);
      return;
    }
    const tbody = $('sessions').querySelector('tbody');
    tbody.replaceChildren(...body.sessions.map(row));
    $('count').textContent = `${body.sessions.length} shown`;
    $('page').textContent = `offset ${offset}`;
    $('prev').disabled = offset === 0;
    $('next').disabled = body.sessions.length < PAGE;
    const id = TL.params().id;
    if (id) show(Number(id));
  }

  function row(s) {
    const score = `${s.goals_for}:${s.goals_against}`;
    return el('tr', { 'data-id': s.id, onclick: () => show(s.id) },
      el('td', { class: 'num' }, el('a', { href: `/sessions?id=${s.id}`, onclick: (e) => { e.preventDefault(); show(s.id); } }, s.id)),
      el('td', {}, el('span', { class: `pill ${s.kind}` }, s.kind)),
      el('td', {}, s.scenario),
      el('td', { class: 'num' }, s.seed),
      el('td', { class: 'mono' }, s.policy || ''),
      el('td', {}, TL.fmtTime(s.started_at_ms)),
      el('td', { class: 'num' }, s.cycles),
      el('td', {}, s.result || ''),
      el('td', { class: 'num' }, score),
      el('td', {}, s.status),
      el('td', { class: 'num' }, s.purged ? 'purged' : el('a', { href: `/api/sessions/${s.id}/mcap`, download: `session-${String(s.id).padStart(6, '0')}.mcap`, onclick: (e) => e.stopPropagation() }, TL.fmtBytes(s.mcap_size_bytes))),
      el('td', {}, (s.tags || []).map((t) => el('span', { class: 'pill' }, t))),
    );
  }

  async function show(id) {
    for (const tr of document.querySelectorAll('#sessions tbody tr')) tr.classList.toggle('selected', Number(tr.dataset.id) === id);
    pushUrl({ id });
    const box = $('detail');
    box.hidden = false;
    box.replaceChildren(el('p', { class: 'muted' }, `loading session ${id}…`));
    let detail;
    try {
      detail = await TL.getJSON(`/api/sessions/${id}`);
    } catch (e) {
      box.replaceChildren(el('p', { class: 'error' }, e.message));
      return;
    }
    const s = detail.session;
    const dir = dataDir ? ` --data-dir ${dataDir}` : '';
    const parts = [
      el('h2', {}, `Session #${s.id} `, el('span', { class: `pill ${s.kind}` }, s.kind), detail.live ? el('span', { class: 'pill' }, 'live') : null),
      el('table', {},
        el('tr', {}, el('th', {}, 'scenario'), el('td', {}, `${s.scenario} (seed ${s.seed})`)),
        el('tr', {}, el('th', {}, 'policy'), el('td', { class: 'mono' }, s.policy || '–')),
        el('tr', {}, el('th', {}, 'rule set'), el('td', {}, s.rule_set_version ? el('a', { href: `/rulesets?v=${s.rule_set_version}` }, `v${s.rule_set_version}`) : '–')),
        el('tr', {}, el('th', {}, 'server'), el('td', {}, `${s.server.mode}, protocol ${s.server.protocol_version}`)),
        el('tr', {}, el('th', {}, 'player'), el('td', {}, `${s.controlled.side} ${s.controlled.unum}`)),
        el('tr', {}, el('th', {}, 'time'), el('td', {}, `${TL.fmtTime(s.started_at_ms)} → ${TL.fmtTime(s.ended_at_ms) || 'still recording'}`)),
        el('tr', {}, el('th', {}, 'status'), el('td', {}, s.status)),
        el('tr', {}, el('th', {}, 'file'), el('td', { class: 'mono' }, s.mcap_path)),
      ),
      el('h2', {}, 'Open it'),
      s.purged ? el('p', { class: 'muted' }, 'the MCAP file was purged') :
        el('div', {},
          el('p', {}, el('a', { href: `/api/sessions/${s.id}/mcap`, id: 'download-mcap' }, 'Download MCAP'), ' · ',
            el('a', { href: `/api/sessions/${s.id}/rrd`, id: 'download-rrd' }, 'Download .rrd'),
            el('span', { class: 'muted' }, ' (open it with `rerun FILE.rrd`)')),
          el('form', { id: 'open-viewer', onsubmit: (e) => { e.preventDefault(); openInViewer(s.id); } },
            el('label', {}, 'rerun viewer ', el('input', { id: 'viewer-url', size: 40, value: VIEWER_URL })), ' ',
            el('button', { type: 'submit' }, detail.live ? 'Follow live in viewer' : 'Open in viewer'), ' ',
            el('span', { id: 'viewer-status', class: 'muted' }, 'start one with `rerun`; the daemon streams the session to it'))),
      el('pre', { id: 'viewer-command' }, `touchline view ${s.id}${dir}\ntouchline export-rrd ${s.id}${dir} -o session-${String(s.id).padStart(6, '0')}.rrd`),
      el('h2', {}, `Trials (${detail.episodes.length})`),
      el('table', {},
        el('tr', {}, el('th', { class: 'num' }, '#'), el('th', { class: 'num' }, 'cycles'), el('th', {}, 'outcome'), el('th', { class: 'num' }, 'score')),
        detail.episodes.slice(0, 200).map((e) => el('tr', {},
          el('td', { class: 'num' }, e.index + 1),
          el('td', { class: 'num' }, `${e.first_cycle}–${e.last_cycle}`),
          el('td', {}, e.outcome),
          el('td', { class: 'num' }, `${e.goals_for}:${e.goals_against}`)))),
      el('h2', {}, 'Recorded actions'),
      el('div', { id: 'actions' }, el('span', { class: 'muted' }, 'reading the MCAP file…')),
    ];
    box.replaceChildren(...parts);
    try {
      const a = await TL.getJSON(`/api/pages/sessions/${id}/actions`);
      const order = ['turn10', 'turnminus10', 'dash60', 'dash99', 'kick60', 'kick99', 'none'];
      const max = Math.max(1, ...Object.values(a.counts));
      $('actions').replaceChildren(
        el('p', { class: 'muted' }, `${a.cycles} recorded cycles`),
        el('table', { id: 'action-counts' }, order.filter((k) => a.counts[k] !== undefined).map((k) => el('tr', { 'data-action': k },
          el('td', { class: 'mono' }, k),
          el('td', { class: 'num' }, a.counts[k]),
          el('td', {}, el('div', { style: `background:var(--accent);height:8px;width:${Math.round(160 * a.counts[k] / max)}px` }))))),
      );
    } catch (e) {
      $('actions').replaceChildren(el('p', { class: 'error' }, e.message));
    }
  }

  async function init() {
    filterFromUrl();
    try {
      dataDir = (await TL.getJSON('/health')).store.data_dir;
    } catch (_) { dataDir = null; }
    $('filter').addEventListener('submit', (e) => { e.preventDefault(); offset = 0; pushUrl(); load(); });
    $('prev').addEventListener('click', () => { offset = Math.max(0, offset - PAGE); pushUrl(); load(); });
    $('next').addEventListener('click', () => { offset += PAGE; pushUrl(); load(); });
    await load();
    document.body.dataset.ready = '1';
  }

  init();
})();
