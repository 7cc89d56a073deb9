// rulesets.js: the /rulesets page: every registered version (`GET /api/rulesets`), one version's
// evaluations, matches and rules, and the line diff of two versions
// (`GET /api/rulesets/{a}/diff/{b}`). State is kept in the URL (`?v=2&from=1&to=2`).
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  const { el } = TL;

  function setUrl(changes) {
    const q = new URLSearchParams(location.search);
    for (const [k, v] of Object.entries(changes)) {
      if (v === null || v === undefined) q.delete(k); else q.set(k, String(v));
    }
    history.replaceState(null, '', `/rulesets${q.toString() ? `?${q}` : ''}`);
  }

  function row(r, champion) {
    const opts = r.learner_options || {};
    return el('tr', { 'data-version': r.version, onclick: () => show(r.version) },
      el('td', { class: 'num' }, el('a', { href: `/rulesets?v=${r.version}`, onclick: (e) => { e.preventDefault(); show(r.version); } }, `v${r.version}`)),
      el('td', {}, (r.aliases || []).map((a) => el('span', { class: `pill ${a === 'champion' ? 'champion' : ''}` }, a)),
        r.version === champion && !(r.aliases || []).includes('champion') ? el('span', { class: 'pill champion' }, 'champion') : null),
      el('td', { class: 'num' }, r.rule_count),
      el('td', { class: 'num' }, r.instances),
      el('td', { class: 'num' }, r.cv_accuracy === null || r.cv_accuracy === undefined ? '–' : `${(100 * r.cv_accuracy).toFixed(2)}%`),
      el('td', { class: 'mono' }, `M=${opts.min_obj} C=${opts.confidence} folds=${opts.cv_folds}`),
      el('td', {}, (r.dataset_sessions || []).slice(0, 12).map((s) => el('a', { href: `/sessions?id=${s}`, style: 'margin-right:4px' }, s)),
        (r.dataset_sessions || []).length > 12 ? `… (${r.dataset_sessions.length})` : null),
      el('td', {}, TL.fmtTime(r.created_at_ms)),
      el('td', { class: 'num' }, r.job_id === null || r.job_id === undefined ? '–' : r.job_id),
      el('td', { class: 'mono', title: r.content_hash }, (r.content_hash || '').slice(0, 12)),
    );
  }

  function fmtInterval(iv) {
    if (!iv) return '–';
    return `${iv.mean.toFixed(2)} [${iv.low.toFixed(2)}, ${iv.high.toFixed(2)}]`;
  }

  async function show(v) {
    for (const tr of document.querySelectorAll('#rulesets tbody tr')) tr.classList.toggle('selected', Number(tr.dataset.version) === v);
    setUrl({ v });
    TL.clearError();
    let detail;
    let matches;
    try {
      [detail, matches] = await Promise.all([
        TL.getJSON(`/api/rulesets/${v}`),
        TL.getJSON(`/api/rulesets/${v}/matches?limit=500`),
      ]);
    } catch (e) {
      TL.showError(e);
      return;
    }
    $('detail').hidden = false;
    const r = detail.rule_set;
    $('detail-title').textContent = `v${r.version}: ${r.rule_count} rules from ${r.instances} instances`;
    $('rules-text').textContent = detail.rules_text;
    $('rules-text-link').href = `/api/rulesets/${v}/text`;
    $('evaluations').replaceChildren(
      el('tr', {}, el('th', { class: 'num' }, 'id'), el('th', {}, 'vs'), el('th', {}, 'status'), el('th', {}, 'decision'), el('th', {}, 'goal diff (95% CI)'), el('th', {}, 'flaw rate (95% CI)'), el('th', {}, 'reason')),
      ...detail.evaluations.map((e) => {
        const s = e.summary || {};
        return el('tr', {},
          el('td', { class: 'num' }, e.id),
          el('td', {}, e.baseline_version ? `v${e.baseline_version}` : '–'),
          el('td', {}, e.status),
          el('td', {}, s.decision || ''),
          el('td', { class: 'mono' }, fmtInterval(s.candidate_goal_diff)),
          el('td', { class: 'mono' }, fmtInterval(s.candidate_flaw_rate)),
          el('td', { class: 'muted' }, s.reason || ''));
      }),
    );
    const ms = matches.matches;
    const won = ms.filter((m) => m.score > 0).length;
    const gf = ms.reduce((a, m) => a + m.goals_for, 0);
    const ga = ms.reduce((a, m) => a + m.goals_against, 0);
    $('matches').replaceChildren(
      el('caption', { class: 'muted', style: 'text-align:left' }, `${ms.length} episodes, ${won} won, goals ${gf}:${ga}`),
      el('tr', {}, el('th', { class: 'num' }, 'id'), el('th', {}, 'scenario'), el('th', { class: 'num' }, 'seed'), el('th', { class: 'num' }, 'score'), el('th', {}, 'outcome'), el('th', { class: 'num' }, 'flaws'), el('th', { class: 'num' }, 'cycles'), el('th', {}, 'session')),
      ...ms.map((m) => el('tr', {},
        el('td', { class: 'num' }, m.id),
        el('td', {}, m.scenario),
        el('td', { class: 'num' }, m.seed),
        el('td', { class: 'num' }, `${m.goals_for}:${m.goals_against}`),
        el('td', {}, m.outcome),
        el('td', { class: 'num' }, m.flaws),
        el('td', { class: 'num' }, m.cycles),
        el('td', {}, m.session_id ? el('a', { href: `/sessions?id=${m.session_id}` }, `#${m.session_id}`) : '–'))),
    );
  }

  async function diff() {
    const a = $('diff-from').value;
    const b = $('diff-to').value;
    setUrl({ from: a, to: b });
    let d;
    try {
      d = await TL.getJSON(`/api/rulesets/${a}/diff/${b}`);
    } catch (e) {
      TL.showError(e);
      return;
    }
    const pre = $('diff');
    pre.hidden = false;
    pre.replaceChildren(...d.unified.split('\n').map((line) => {
      const cls = line.startsWith('+++') || line.startsWith('---') || line.startsWith('@@') ? 'hunk'
        : line.startsWith('+') ? 'add' : line.startsWith('-') ? 'del' : null;
      return el('span', { class: cls }, `${line}\n`);
    }));
    $('diff-summary').textContent = `v${d.from} → v${d.to}: ${d.added} lines added, ${d.removed} removed`;
  }

  async function init() {
    let list;
    try {
      list = await TL.getJSON('/api/rulesets?limit=500');
    } catch (e) {
      TL.showError(e);
      return;
    }
    const sets = list.rule_sets;
    $('rulesets').querySelector('tbody').replaceChildren(...(sets.length ? sets.map((r) => row(r, list.champion))
      : [el('tr', {}, el('td', { colspan: 10, class: 'muted' }, 'no rule set yet: run a retrain (touchline retrain, or POST /api/jobs)'))]));
    for (const id of ['diff-from', 'diff-to']) {
      $(id).replaceChildren(...sets.map((r) => el('option', { value: r.version }, `v${r.version}${(r.aliases || []).length ? ` (${r.aliases.join(', ')})` : ''}`)));
    }
    const p = TL.params();
    // Newest first: by default diff the previous version against the newest.
    if (sets.length > 1) { $('diff-from').value = sets[1].version; $('diff-to').value = sets[0].version; }
    if (p.from) $('diff-from').value = p.from;
    if (p.to) $('diff-to').value = p.to;
    $('diff-go').addEventListener('click', diff);
    $('diff-go').disabled = sets.length === 0;
    const tasks = [];
    if (p.v) tasks.push(show(Number(p.v)));
    else if (sets.length) tasks.push(show(list.champion || sets[0].version));
    if (p.from && p.to) tasks.push(diff());
    await Promise.all(tasks);
    document.body.dataset.ready = '1';
  }

  init();
})();
