// pages.test.mjs: the pages in a real browser against a running daemon (TOUCHLINE_URL): plays a
// short human session on /play with key presses, checks through the HTTP API that it was
// recorded as `human` with exactly the actions the daemon reported applied, then loads
// /sessions, /rulesets and /stats and checks what they show against the API.
// TOUCHLINE_SCREENSHOT=FILE saves a screenshot of /play mid-game.
import test from 'node:test';
import assert from 'node:assert/strict';
import { launch, api, BASE_URL } from './browser.mjs';

let browser;
let page;
let sessionId;
/** The page's `window.touchlinePlay` after the session closed. */
let played;

test.before(async () => {
  browser = await launch();
  page = browser.page;
});

test.after(async () => {
  if (browser) await browser.close();
});

const waitFor = (fn, arg, timeout = 30_000) => page.waitForFunction(fn, arg, { timeout, polling: 20 });

/**
 * Waits until the latest percept arrived less than a third of a cycle ago, so that what is
 * pressed next reaches the daemon inside that cycle's window.
 */
async function earlyInCycle() {
  await page.waitForFunction(() => {
    const s = window.touchlinePlay;
    return s.connected && s.lastPerceptAt !== null && performance.now() - s.lastPerceptAt < s.cycleMs / 3;
  }, null, { timeout: 10_000, polling: 2 });
}

/** Presses `key` early in a cycle and waits until the daemon reports the press applied. */
async function pressApplied(key) {
  await earlyInCycle();
  const before = await page.evaluate(() => window.touchlinePlay.latencies.length);
  await page.keyboard.press(key);
  await waitFor((n) => window.touchlinePlay.latencies.length > n, before, 10_000);
}

test('/play: a short session with key presses is recorded as human with those actions', async () => {
  await page.goto(`${BASE_URL}/play?scenario=dribble-static&cycle_ms=100&seed=3&episodes=3&autostart=1`);
  // Warm up (the first cycles can queue behind the page's first drawing on a loaded machine).
  await waitFor(() => window.touchlinePlay && window.touchlinePlay.percepts >= 20);
  const keys = [
    ['ArrowLeft', 'turn10'], ['ArrowLeft', 'turn10'], ['a', 'turn10'],
    ['ArrowRight', 'turnminus10'],
    ['ArrowUp', 'dash60'], ['w', 'dash60'], ['ArrowUp', 'dash60'],
    ['Shift+ArrowUp', 'dash99'], ['e', 'dash99'],
    [' ', 'kick60'], ['k', 'kick60'],
    ['g', 'kick99'], ['Enter', 'kick99'],
    ['ArrowLeft', 'turn10'], ['ArrowLeft', 'turn10'], ['ArrowLeft', 'turn10'],
  ];
  for (const [key] of keys) await pressApplied(key);
  // Holding a key for 650 ms (six cycles) repeats its action every cycle after the first.
  const appliedBefore = await page.evaluate(() => window.touchlinePlay.applied.length);
  await earlyInCycle();
  await page.keyboard.down('ArrowLeft');
  await page.waitForTimeout(650);
  await page.keyboard.up('ArrowLeft');
  await waitFor((n) => window.touchlinePlay.applied.length >= n + 4, appliedBefore, 5_000);
  await page.waitForTimeout(300);
  // Turn right until opponents are in view and something seen before is a ghost (the picture
  // for the README); at most a full circle.
  let rightTurns = 0;
  while (rightTurns < 36 && !(await page.evaluate(() => (window.touchlinePlay.seen.opponent || 0) >= 4 && window.touchlinePlay.ghosts >= 1))) {
    await pressApplied('ArrowRight');
    rightTurns++;
  }
  await page.waitForTimeout(300);
  if (process.env.TOUCHLINE_SCREENSHOT) {
    await page.screenshot({ path: process.env.TOUCHLINE_SCREENSHOT, type: 'png' });
  }
  const hud = await page.evaluate(() => ({
    score: document.getElementById('score').textContent,
    time: Number(document.getElementById('time').textContent),
    keys: [...document.querySelectorAll('#keys tr')].map((tr) => tr.textContent),
  }));
  assert.match(hud.score, /^\d+ : \d+$/);
  assert.ok(hud.time > 0, `time ${hud.time}`);
  assert.ok(hud.keys.some((t) => t.includes('kick to goal')), 'the key map is on screen');

  await page.keyboard.press('Escape');
  await waitFor(() => window.touchlinePlay.closed !== null);
  played = await page.evaluate(() => JSON.parse(JSON.stringify(window.touchlinePlay)));
  sessionId = played.sessionId;
  assert.ok(sessionId > 0, 'the hello message named the session');

  // Every key press was applied one cycle after the cycle it was pressed in. The cycle is the
  // page's (the latest percept drawn at the key event); a message that reaches the daemon after
  // that cycle's window closed (the page lagging on a loaded machine) is applied one cycle later
  // still: allowed for at most one press in ten, never more than one cycle late.
  const pressed = [...keys.map(([, a]) => a), 'turn10', ...Array(rightTurns).fill('turnminus10')];
  assert.equal(played.latencies.length, pressed.length);
  assert.deepEqual(played.latencies.map((l) => l.action), pressed);
  const cycles = played.latencies.map((l) => l.cycles);
  const onTime = cycles.filter((c) => c === 1).length;
  assert.ok(cycles.every((c) => c === 1 || c === 2), `cycles from press to applied: ${cycles}`);
  assert.ok(onTime >= Math.ceil(0.9 * cycles.length), `cycles from press to applied: ${cycles}`);
  // At most one message per cycle here (taps wait for the previous one to be applied, a held
  // key repeats once per cycle): the daemon applied each, in order, at the next cycle (or, late,
  // the one after).
  assert.equal(new Set(played.sends.map((m) => m.cycle)).size, played.sends.length, 'one message per cycle');
  assert.deepEqual(played.applied.map((a) => a.action), played.sends.map((m) => m.action));
  const delays = played.applied.map((a, i) => a.cycle - played.sends[i].cycle);
  assert.ok(delays.every((d) => d === 1 || d === 2), `cycles from send to applied: ${delays}`);
  assert.ok(delays.filter((d) => d === 1).length >= Math.ceil(0.9 * delays.length), `cycles from send to applied: ${delays}`);
  const expected = played.applied.map((a) => [a.cycle, a.action]);

  // The catalogue has it as a finished human session.
  const { session, episodes } = await api(`/api/sessions/${sessionId}`);
  assert.equal(session.kind, 'human');
  assert.equal(session.policy, 'human');
  assert.equal(session.scenario, 'dribble-static');
  assert.equal(session.status, 'complete');
  assert.ok(episodes.length >= 1);

  // The recorded actions are exactly those sent, at the cycles the daemon reported applying them.
  const recorded = await api(`/api/pages/sessions/${sessionId}/actions`);
  assert.equal(recorded.truncated, false);
  assert.deepEqual(recorded.actions.map((a) => [a.cycle, a.label]), expected);
  const want = {};
  for (const [, a] of keys) want[a] = (want[a] || 0) + 1;
  want.turnminus10 += rightTurns;
  const held = recorded.counts.turn10 - want.turn10;
  assert.ok(held >= 4 && held <= 8, `holding ArrowLeft for 650 ms turned ${held} times`);
  assert.equal(played.sent.turn10, recorded.counts.turn10);
  delete want.turn10;
  for (const [action, n] of Object.entries(want)) {
    // Taps shorter than a cycle act once each.
    assert.equal(recorded.counts[action], n, `${action}: recorded ${recorded.counts[action]}, pressed ${n}`);
    assert.equal(played.sent[action], n, `${action}: sent ${played.sent[action]}, pressed ${n}`);
  }
  assert.ok(recorded.counts.none > 0, 'cycles without a key press are recorded as none');
  assert.equal(recorded.cycles, session.cycles);

  // The MCAP download is an MCAP file.
  const r = await fetch(`${BASE_URL}/api/sessions/${sessionId}/mcap`);
  assert.equal(r.status, 200);
  const head = Buffer.from(await r.arrayBuffer()).subarray(0, 8);
  assert.deepEqual([...head], [0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]);
});

test('/sessions: the human session is listed, with its actions and the viewer command', async () => {
  assert.ok(sessionId, 'the play test recorded a session');
  await page.goto(`${BASE_URL}/sessions?kind=human`);
  await waitFor(() => document.body.dataset.ready === '1');
  const rows = await page.$$eval('#sessions tbody tr', (trs) => trs.map((tr) => [...tr.cells].map((c) => c.textContent)));
  const listed = await api('/api/sessions?kind=human');
  assert.equal(rows.length, listed.sessions.length);
  const mine = rows.find((cells) => cells[0] === String(sessionId));
  assert.ok(mine, `session ${sessionId} is listed`);
  assert.equal(mine[1], 'human');
  assert.equal(mine[2], 'dribble-static');

  await page.click(`#sessions tbody tr[data-id="${sessionId}"]`);
  await page.waitForSelector('#action-counts', { timeout: 10_000 });
  const counts = await page.$$eval('#action-counts tr', (trs) => Object.fromEntries(trs.map((tr) => [tr.dataset.action, Number(tr.cells[1].textContent)])));
  const recorded = await api(`/api/pages/sessions/${sessionId}/actions`);
  assert.deepEqual(counts, recorded.counts);
  const command = await page.textContent('#viewer-command');
  assert.match(command, new RegExp(`^touchline view ${sessionId} --data-dir `));
  assert.match(command, new RegExp(`touchline export-rrd ${sessionId} .*-o session-0*${sessionId}\\.rrd`));
  assert.equal(await page.getAttribute('#download-mcap', 'href'), `/api/sessions/${sessionId}/mcap`);
  assert.equal(await page.getAttribute('#download-rrd', 'href'), `/api/sessions/${sessionId}/rrd`);
  const rrd = await fetch(`${BASE_URL}/api/sessions/${sessionId}/rrd`);
  assert.equal(rrd.status, 200);
  assert.equal(Buffer.from(await rrd.arrayBuffer()).subarray(0, 4).toString('latin1'), 'RRF2');

  // "Open in viewer": the daemon streams the session to the rerun gRPC sink .ci/browser runs.
  const { session } = await api(`/api/sessions/${sessionId}`);
  const viewerUrl = process.env.TOUCHLINE_VIEWER_URL;
  assert.ok(viewerUrl, 'TOUCHLINE_VIEWER_URL names a running rerun (see .ci/browser)');
  await page.fill('#viewer-url', viewerUrl);
  await page.click('#open-viewer button[type=submit]');
  await waitFor(() => ['done', 'failed'].includes(document.getElementById('viewer-status').dataset.state));
  const streamText = await page.textContent('#viewer-status');
  assert.match(streamText, new RegExp(`: done, ${session.cycles} cycles in 1 part`), streamText);
  const streams = (await api('/api/viewer/streams')).streams.filter((s) => s.session_id === sessionId);
  assert.equal(streams.length, 1);
  assert.equal(streams[0].url, viewerUrl);
  assert.equal(streams[0].sent.cycles, session.cycles);

  // The filter is applied by the API: agent sessions do not include the human one.
  await page.selectOption('#f-kind', 'synthetic');
  await page.click('#filter button[type=submit]');
  await waitFor((id) => ![...document.querySelectorAll('#sessions tbody tr')].some((tr) => tr.dataset.id === String(id)), sessionId);
  const synthetic = await api('/api/sessions?kind=synthetic');
  assert.equal(await page.$$eval('#sessions tbody tr', (t) => t.length), synthetic.sessions.length);
});

test('/rulesets: every version, the champion, its matches and a diff of two versions', async () => {
  const list = await api('/api/rulesets');
  assert.ok(list.rule_sets.length >= 1, 'the data directory has a rule set (see .ci/browser)');
  await page.goto(`${BASE_URL}/rulesets`);
  await waitFor(() => document.body.dataset.ready === '1');
  const versions = await page.$$eval('#rulesets tbody tr', (trs) => trs.map((tr) => tr.cells[0].textContent));
  assert.deepEqual(versions, list.rule_sets.map((r) => `v${r.version}`));
  const champion = await page.$eval('#rulesets tbody tr.selected', (tr) => tr.textContent);
  assert.ok(champion.includes('champion'), champion);
  const detail = await api(`/api/rulesets/${list.champion}`);
  assert.equal(await page.textContent('#rules-text'), detail.rules_text);
  const matches = await api(`/api/rulesets/${list.champion}/matches?limit=500`);
  assert.equal(await page.$$eval('#matches tr', (t) => t.length - 1), matches.matches.length);

  const from = list.rule_sets[list.rule_sets.length > 1 ? 1 : 0].version;
  const to = list.rule_sets[0].version;
  await page.click('#diff-go');
  await page.waitForSelector('#diff:not([hidden])', { timeout: 10_000 });
  const d = await api(`/api/rulesets/${from}/diff/${to}`);
  assert.equal(await page.textContent('#diff'), `${d.unified.split('\n').join('\n')}\n`);
  assert.equal(await page.textContent('#diff-summary'), `v${from} → v${to}: ${d.added} lines added, ${d.removed} removed`);
  if (from !== to) assert.ok(d.added + d.removed > 0);
});

test('/stats: a chart and a table per version, scenario and flaw kind', async () => {
  await page.goto(`${BASE_URL}/stats`);
  await waitFor(() => document.body.dataset.ready === '1');
  for (const by of ['version', 'scenario', 'kind']) {
    const stats = (await api(`/api/flaws/stats?by=${by}`)).stats;
    assert.ok(stats.length > 0, `stats by ${by}`);
    const panel = `#charts [data-by="${by}"]`;
    assert.equal(await page.$$eval(`${panel} svg rect`, (r) => r.length), 2 * stats.length);
    assert.equal(await page.$$eval(`${panel} table tr`, (r) => r.length - 1), stats.length);
    const flaws = await page.$$eval(`${panel} table tr`, (trs) => trs.slice(1).map((tr) => Number(tr.cells[1].textContent)));
    assert.deepEqual(flaws, stats.map((s) => s.flaws));
  }
  const kinds = await page.$$eval('#charts [data-by="kind"] table tr', (trs) => trs.slice(1).map((tr) => tr.cells[0].textContent));
  assert.ok(kinds.includes('kick-forever'), kinds.join(','));
});
