// stats.js: the /stats page: `GET /api/flaws/stats?by=version|scenario|kind|rule` drawn as SVG
// bar charts (flaws per 1,000 cycles and the share of trials with a flaw) with their tables.
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  const { el } = TL;
  const SVG = 'http://www.w3.org/2000/svg';
  const GROUPS = [
    { by: 'version', title: 'By rule-set version', label: (k) => (k === null ? 'none' : `v${k}`) },
    { by: 'scenario', title: 'By scenario', label: (k) => String(k) },
    { by: 'kind', title: 'By flaw kind', label: (k) => String(k) },
  ];

  function svg(tag, attrs, ...children) {
    const e = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
    for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    return e;
  }

  /**
   * A grouped horizontal bar chart: one row per key, a blue bar for flaws per 1,000 cycles
   * (scaled to the largest) and an orange one for the share of trials with a flaw (0..100%).
   */
  function chart(rows, label) {
    const rowH = 34;
    const left = 120;
    const width = 420;
    const barW = width - left - 70;
    const height = 24 + rows.length * rowH;
    const maxRate = Math.max(1e-9, ...rows.map((r) => r.flaws_per_1000_cycles));
    const g = svg('svg', { class: 'chart', width, height, viewBox: `0 0 ${width} ${height}`, role: 'img' });
    g.append(svg('text', { x: left, y: 12 }, `0`));
    g.append(svg('text', { x: left + barW, y: 12, 'text-anchor': 'end' }, `${maxRate.toFixed(2)} / 1000 · 100%`));
    g.append(svg('line', { class: 'axis', x1: left, y1: 18, x2: left, y2: height }));
    rows.forEach((r, i) => {
      const y = 22 + i * rowH;
      const name = label(r.key);
      g.append(svg('text', { x: left - 6, y: y + 18, 'text-anchor': 'end' }, name.length > 18 ? `${name.slice(0, 17)}…` : name));
      const w1 = (r.flaws_per_1000_cycles / maxRate) * barW;
      const w2 = r.share_of_trials_with_flaw * barW;
      g.append(svg('rect', { class: 'bar', x: left, y, width: Math.max(w1, 0.5), height: 12 },
        svg('title', {}, `${name}: ${r.flaws_per_1000_cycles.toFixed(2)} flaws per 1000 cycles`)));
      g.append(svg('rect', { class: 'bar second', x: left, y: y + 14, width: Math.max(w2, 0.5), height: 12 },
        svg('title', {}, `${name}: ${(100 * r.share_of_trials_with_flaw).toFixed(1)}% of trials with a flaw`)));
      g.append(svg('text', { x: left + w1 + 4, y: y + 10 }, r.flaws_per_1000_cycles.toFixed(2)));
      g.append(svg('text', { x: left + w2 + 4, y: y + 24 }, `${(100 * r.share_of_trials_with_flaw).toFixed(0)}%`));
    });
    return g;
  }

  function table(rows, label) {
    return el('table', {},
      el('tr', {}, el('th', {}, 'key'), el('th', { class: 'num' }, 'flaws'), el('th', { class: 'num' }, 'cycles'), el('th', { class: 'num' }, 'per 1000'), el('th', { class: 'num' }, 'trials'), el('th', { class: 'num' }, 'with flaw')),
      rows.map((r) => el('tr', {},
        el('td', {}, label(r.key)),
        el('td', { class: 'num' }, r.flaws),
        el('td', { class: 'num' }, r.cycles),
        el('td', { class: 'num' }, r.flaws_per_1000_cycles.toFixed(2)),
        el('td', { class: 'num' }, r.trials),
        el('td', { class: 'num' }, `${r.trials_with_flaw} (${(100 * r.share_of_trials_with_flaw).toFixed(1)}%)`))));
  }

  async function load() {
    TL.clearError();
    const kind = $('session-kind').value;
    const q = (by) => `/api/flaws/stats?by=${by}${kind ? `&session_kind=${kind}` : ''}`;
    history.replaceState(null, '', `/stats${kind ? `?session_kind=${kind}` : ''}`);
    let results;
    try {
      results = await Promise.all([...GROUPS.map((g) => TL.getJSON(q(g.by))), TL.getJSON(q('rule'))]);
    } catch (e) {
      TL.showError(e);
      return;
    }
    $('charts').replaceChildren(...GROUPS.map((g, i) => {
      const rows = results[i].stats;
      return el('div', { class: 'panel', 'data-by': g.by },
        el('h2', {}, g.title),
        rows.length ? chart(rows, g.label) : el('p', { class: 'muted' }, 'no flawed or judged sessions yet'),
        rows.length ? table(rows, g.label) : null);
    }));
    const rules = [...results[GROUPS.length].stats].sort((a, b) => b.flaws - a.flaws).slice(0, 30);
    $('by-rule').replaceChildren(
      el('tr', {}, el('th', {}, 'rule (0-based index)'), el('th', { class: 'num' }, 'flaws'), el('th', { class: 'num' }, 'trials with flaw'), el('th', { class: 'num' }, 'per 1000 cycles')),
      ...rules.map((r) => el('tr', {},
        el('td', {}, el('a', { href: `/rulesets?v=${r.key.rule_set_version}` }, `v${r.key.rule_set_version}`), ` rule ${r.key.rule_index}`),
        el('td', { class: 'num' }, r.flaws),
        el('td', { class: 'num' }, r.trials_with_flaw),
        el('td', { class: 'num' }, r.flaws_per_1000_cycles.toFixed(2)))),
    );
    document.body.dataset.ready = '1';
  }

  const p = TL.params();
  if (p.session_kind) $('session-kind').value = p.session_kind;
  $('session-kind').addEventListener('change', load);
  load();
})();
