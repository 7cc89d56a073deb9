// play.js: the /play page: opens a human session (`GET /api/live/human`, WebSocket), draws each
// cycle's percept on the canvas (only what the agent perceives), sends one discrete action per
// key press, and measures key-press-to-applied latency (exposed as `window.touchlinePlay`).
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  const canvas = $('field');
  const ctx = canvas.getContext('2d');

  /** Everything the browser test and the latency benchmark read. */
  const state = {
    config: null,
    socket: null,
    sessionId: null,
    cycleMs: null,
    cycle: null,
    lastPercept: null,
    /** performance.now() when the latest percept arrived. */
    lastPerceptAt: null,
    connected: false,
    closed: null,
    /** Actions sent, by label (key presses and held-key repeats). */
    sent: {},
    /**
     * Every message sent, in order: `{action, cycle, repeat}` (`cycle`: the latest percept's
     * cycle when it was sent, so the daemon applies the last one of a cycle at `cycle + 1`).
     */
    sends: [],
    /** Key presses (not repeats) in order: `{action, cycle}`. */
    presses: [],
    /**
     * Key press to the percept that reports the action applied, drawn: `{ms, cycles, action,
     * since_percept_ms}` (`since_percept_ms`: how long after the press cycle's percept arrived).
     */
    latencies: [],
    /** What the daemon reported applied (`applied` of each percept but `none`): `{cycle, action}`. */
    applied: [],
    episodes: [],
    percepts: 0,
    /** Objects of the latest see by side, and ghosts, as drawn. */
    seen: {},
    ghosts: 0,
  };
  window.touchlinePlay = state;

  let memory = null;
  let pending = [];
  let held = null;
  let heldSince = 0;
  let lastPerceptAt = 0;
  let sentInWindow = 0;

  const COLORS = {
    ball: '#ff9f1c',
    opponent: '#e040fb',
    teammate: '#3ddc84',
    unknown: '#a0a0a0',
    self: '#4fa3ff',
  };
  const FADE_CYCLES = 100;

  // ---- keys ----------------------------------------------------------------------------------

  function actionFor(e) {
    const k = e.key.length === 1 ? e.key.toLowerCase() : e.key;
    if (k === 'ArrowLeft' || k === 'a') return 'turn10';
    if (k === 'ArrowRight' || k === 'd') return $('turn-right').checked ? 'turnminus10' : null;
    if (k === 'ArrowUp' || k === 'w') return e.shiftKey ? 'dash99' : 'dash60';
    if (k === 'e') return 'dash99';
    if (k === ' ' || k === 'k') return 'kick60';
    if (k === 'g' || k === 'Enter') return 'kick99';
    return null;
  }

  function send(action, repeat) {
    if (!state.socket || state.socket.readyState !== WebSocket.OPEN) return false;
    // The daemon closes a socket that sends more than max_messages_per_cycle in one cycle.
    if (sentInWindow >= state.config.max_messages_per_cycle - 1) return false;
    state.socket.send(JSON.stringify({ action }));
    sentInWindow++;
    state.sent[action] = (state.sent[action] || 0) + 1;
    state.sends.push({ action, cycle: state.cycle, repeat: Boolean(repeat) });
    return true;
  }

  function highlight(action, on) {
    for (const tr of document.querySelectorAll('#keys tr')) {
      if (tr.dataset.action === action) tr.classList.toggle('active', on);
    }
  }

  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === 'Escape') { stop(); return; }
    const action = actionFor(e);
    if (!action || !state.connected) return;
    e.preventDefault();
    highlight(action, true);
    if (e.repeat) return;
    // `timeStamp` is when the browser created the event, on performance.now()'s clock.
    const t = e.timeStamp > 0 ? e.timeStamp : performance.now();
    held = action;
    heldSince = t;
    if (send(action)) {
      pending.push({ action, t, cycle: state.cycle, sincePercept: t - lastPerceptAt });
      state.presses.push({ action, cycle: state.cycle });
    }
  });

  document.addEventListener('keyup', (e) => {
    const action = actionFor(e) || (e.key === 'Shift' ? held : null);
    if (action) highlight(action, false);
    if (action === held || e.key === 'Shift') held = null;
  });

  window.addEventListener('blur', () => {
    held = null;
    for (const tr of document.querySelectorAll('#keys tr')) tr.classList.remove('active');
  });

  // ---- latency ---------------------------------------------------------------------------------

  function settle(msg, now) {
    // The last press of a window wins; earlier ones in the same window are never applied.
    const i = pending.findIndex((p) => msg.cycle > p.cycle && msg.applied === p.action);
    if (i >= 0) {
      const p = pending[i];
      state.latencies.push({ ms: now - p.t, cycles: msg.cycle - p.cycle, action: p.action, since_percept_ms: p.sincePercept });
      pending = pending.slice(i + 1);
    }
    // A press not reported applied within 5 cycles and 2 s is given up (the socket closed, or
    // its action was replaced by a later press of the same window).
    pending = pending.filter((p) => msg.cycle - p.cycle <= 5 || now - p.t < 2000);
    const recent = state.latencies.slice(-50).map((l) => l.ms);
    if (recent.length) {
      const last = state.latencies[state.latencies.length - 1];
      $('latency').textContent =
        `${last.ms.toFixed(0)} ms (${last.cycles} cyc), p50 ${TL.percentile(recent, 50).toFixed(0)} ms`;
    }
  }

  // ---- drawing ---------------------------------------------------------------------------------

  let view = null;

  function setupView() {
    const [len, wid] = state.config.vision.pitch_m;
    const margin = 5;
    const sx = canvas.width / (len + 2 * margin);
    const sy = canvas.height / (wid + 2 * margin);
    const s = Math.min(sx, sy);
    view = {
      s,
      ox: canvas.width / 2,
      oy: canvas.height / 2,
      len,
      wid,
    };
  }

  // Attack frame (x towards the opponent goal, y to the left) to canvas pixels.
  const px = (x) => view.ox + x * view.s;
  const py = (y) => view.oy - y * view.s;

  function drawField() {
    const { len, wid, s } = view;
    ctx.fillStyle = '#1f5130';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = 'rgba(255,255,255,0.55)';
    ctx.lineWidth = 1.5;
    ctx.strokeRect(px(-len / 2), py(wid / 2), len * s, wid * s);
    ctx.beginPath();
    ctx.moveTo(px(0), py(wid / 2));
    ctx.lineTo(px(0), py(-wid / 2));
    ctx.stroke();
    ctx.beginPath();
    ctx.arc(px(0), py(0), 9.15 * s, 0, 2 * Math.PI);
    ctx.stroke();
    const goalW = state.config.vision.goal_width_m;
    for (const sign of [-1, 1]) {
      const x0 = sign * len / 2;
      // Penalty area 16.5 m deep, 40.32 m wide; goal area 5.5 m by 18.32 m (FIFA, as rcssserver).
      for (const [depth, width] of [[16.5, 40.32], [5.5, 18.32]]) {
        const xa = sign > 0 ? x0 - depth : x0;
        ctx.strokeRect(px(xa), py(width / 2), depth * s, width * s);
      }
      ctx.fillStyle = sign > 0 ? 'rgba(255,120,120,0.5)' : 'rgba(150,190,255,0.5)';
      const gx = sign > 0 ? x0 : x0 - 2;
      ctx.fillRect(px(gx), py(goalW / 2), 2 * s, goalW * s);
    }
    ctx.fillStyle = 'rgba(255,255,255,0.35)';
    ctx.font = '12px system-ui, sans-serif';
    ctx.fillText('your goal', px(-len / 2) + 4, py(-wid / 2) - 6);
    ctx.textAlign = 'right';
    ctx.fillText('attack →', px(len / 2) - 4, py(-wid / 2) - 6);
    ctx.textAlign = 'left';
  }

  function drawCone(pose, coneDeg) {
    const half = (coneDeg / 2) * Math.PI / 180;
    const a = pose.angle_deg * Math.PI / 180;
    const r = 140 * view.s;
    ctx.save();
    ctx.beginPath();
    ctx.moveTo(px(pose.x), py(pose.y));
    // Canvas angles grow clockwise (y down), attack-frame angles counter-clockwise.
    ctx.arc(px(pose.x), py(pose.y), r, -(a + half), -(a - half));
    ctx.closePath();
    ctx.fillStyle = 'rgba(255,240,150,0.13)';
    ctx.fill();
    ctx.strokeStyle = 'rgba(255,240,150,0.45)';
    ctx.lineWidth = 1;
    ctx.stroke();
    ctx.setLineDash([4, 4]);
    ctx.beginPath();
    ctx.arc(px(pose.x), py(pose.y), state.config.vision.visible_distance_m * view.s, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.restore();
  }

  function drawObject(o, ghost) {
    const color = COLORS[o.side];
    const x = px(o.x);
    const y = py(o.y);
    const r = Math.max(o.r * view.s, 3);
    ctx.save();
    if (ghost) {
      ctx.globalAlpha = Math.max(0.12, 1 - o.age / FADE_CYCLES) * 0.8;
      ctx.setLineDash([3, 3]);
      ctx.strokeStyle = color;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc(x, y, r, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = color;
      ctx.font = '11px system-ui, sans-serif';
      ctx.fillText(`−${o.age}`, x + r + 2, y - 2);
    } else {
      ctx.fillStyle = color;
      ctx.globalAlpha = 0.28;
      ctx.beginPath();
      ctx.arc(x, y, r, 0, 2 * Math.PI);
      ctx.fill();
      ctx.globalAlpha = 1;
      ctx.strokeStyle = color;
      ctx.lineWidth = 2;
      ctx.stroke();
      ctx.beginPath();
      ctx.arc(x, y, 2.5, 0, 2 * Math.PI);
      ctx.fill();
      if (o.unum !== null && o.unum !== undefined) {
        ctx.font = '11px system-ui, sans-serif';
        ctx.fillText(`${o.unum}${o.goalie ? 'g' : ''}`, x + r + 2, y + 4);
      }
    }
    ctx.restore();
  }

  function drawSelf(pose) {
    const x = px(pose.x);
    const y = py(pose.y);
    const a = pose.angle_deg * Math.PI / 180;
    ctx.save();
    ctx.fillStyle = COLORS.self;
    ctx.beginPath();
    ctx.arc(x, y, Math.max(state.config.vision.player_radius_m * view.s, 5), 0, 2 * Math.PI);
    ctx.fill();
    ctx.strokeStyle = '#fff';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x, y);
    ctx.lineTo(x + Math.cos(a) * 4 * view.s, y - Math.sin(a) * 4 * view.s);
    ctx.stroke();
    ctx.restore();
  }

  function draw(msg) {
    drawField();
    if (!msg || !memory || !memory.pose || !Number.isFinite(memory.pose.x)) return;
    drawCone(memory.pose, memory.coneDeg);
    const ghosts = memory.ghosts(msg.cycle);
    const current = memory.current();
    for (const g of ghosts) drawObject(g, true);
    for (const o of current) drawObject(o, false);
    state.ghosts = ghosts.length;
    state.seen = {};
    for (const o of current) state.seen[o.side] = (state.seen[o.side] || 0) + 1;
    drawSelf(memory.pose);
  }

  // ---- messages --------------------------------------------------------------------------------

  function logLine(text) {
    const box = $('log');
    box.prepend(TL.el('div', {}, text));
  }

  function onPercept(msg) {
    lastPerceptAt = performance.now();
    state.lastPerceptAt = lastPerceptAt;
    sentInWindow = 0;
    state.cycle = msg.cycle;
    state.lastPercept = msg;
    state.percepts++;
    if (msg.applied && msg.applied !== 'none') state.applied.push({ cycle: msg.cycle, action: msg.applied });
    if (memory && state.lastEpisode !== msg.episode) memory.reset();
    state.lastEpisode = msg.episode;
    memory.update(msg);
    draw(msg);
    settle(msg, performance.now());
    // A key held for a whole cycle repeats its action every cycle; a shorter tap acts once,
    // even when it spans the start of a cycle.
    if (held && performance.now() - heldSince >= state.cycleMs) send(held, true);
    $('score').textContent = `${msg.goals_for} : ${msg.goals_against}`;
    $('time').textContent = String(msg.time);
    $('cycle-no').textContent = String(msg.cycle);
    $('trial').textContent = String(msg.episode + 1);
    $('play-mode').textContent = msg.play_mode;
    $('applied').textContent = msg.applied || '–';
    const body = TLPercept.parseBody(msg.sense_body);
    if (body.stamina !== null && body.stamina !== undefined) $('stamina').textContent = body.stamina.toFixed(0);
  }

  function onMessage(ev) {
    let msg;
    try { msg = JSON.parse(ev.data); } catch (e) { TL.showError(`bad message from the daemon: ${e}`); return; }
    if (msg.type === 'percept') onPercept(msg);
    else if (msg.type === 'hello') {
      state.sessionId = msg.session_id;
      state.cycleMs = msg.cycle_ms;
      $('session').replaceChildren(TL.el('a', { href: `/sessions?id=${msg.session_id}` }, `#${msg.session_id}`));
      $('status').textContent = `playing ${msg.scenario} at ${msg.cycle_ms} ms per cycle`;
      $('overlay').textContent = '';
    } else if (msg.type === 'episode_end') {
      state.episodes.push(msg);
      logLine(`trial ${msg.episode + 1}: ${msg.result} after ${msg.cycles} cycles (${msg.goals_for}:${msg.goals_against})`);
    } else if (msg.type === 'bye') {
      state.bye = msg;
      logLine(`session #${msg.session_id} done: ${msg.cycles} cycles, ${msg.episodes} trials, ${msg.flaws} flaws`);
    }
  }

  // ---- session ---------------------------------------------------------------------------------

  function start() {
    if (state.socket) return;
    TL.clearError();
    const q = new URLSearchParams({
      scenario: $('scenario').value,
      cycle_ms: $('cycle').value,
      seed: $('seed').value || '1',
      episodes: $('episodes').value || '1',
    });
    if (state.config.auth && $('token').value) q.set('token', $('token').value);
    const proto = location.protocol === 'https:' ? 'wss' : 'ws';
    const ws = new WebSocket(`${proto}://${location.host}/api/live/human?${q}`);
    state.socket = ws;
    state.closed = null;
    state.bye = null;
    memory = new TLPercept.Memory(state.config);
    pending = [];
    state.applied = [];
    state.latencies = [];
    state.presses = [];
    state.sent = {};
    state.sends = [];
    state.episodes = [];
    state.percepts = 0;
    $('status').textContent = 'connecting…';
    $('start').disabled = true;
    $('stop').disabled = false;
    ws.onopen = () => { state.connected = true; canvas.focus(); };
    ws.onmessage = onMessage;
    ws.onerror = () => TL.showError('the WebSocket failed (is the daemon running? a bad parameter is answered with 400)');
    ws.onclose = (ev) => {
      state.connected = false;
      state.closed = { code: ev.code, reason: ev.reason };
      state.socket = null;
      $('start').disabled = false;
      $('stop').disabled = true;
      $('status').textContent = `closed (${ev.code}${ev.reason ? `: ${ev.reason}` : ''})`;
      $('overlay').textContent = 'session over: press Start to play again';
    };
  }

  function stop() {
    if (state.socket) state.socket.close(1000, 'player left');
  }

  async function init() {
    try {
      state.config = await TL.getJSON('/api/pages/play-config');
    } catch (e) {
      TL.showError(e);
      return;
    }
    const p = TL.params();
    const sel = $('scenario');
    for (const s of state.config.scenarios) {
      sel.append(TL.el('option', { value: s.name }, `${s.name} (${s.max_cycles} cycles)`));
    }
    if (p.scenario) sel.value = p.scenario;
    const cycle = $('cycle');
    const def = String(state.config.default_cycle_ms);
    if (![...cycle.options].some((o) => o.value === def)) cycle.prepend(TL.el('option', { value: def }, `${def} ms (default)`));
    cycle.value = def;
    if (p.cycle_ms) {
      if (![...cycle.options].some((o) => o.value === p.cycle_ms)) cycle.append(TL.el('option', { value: p.cycle_ms }, `${p.cycle_ms} ms`));
      cycle.value = p.cycle_ms;
    }
    if (p.seed) $('seed').value = p.seed;
    if (p.episodes) $('episodes').value = p.episodes;
    if (p.turn_right === '0') $('turn-right').checked = false;
    const markTurnRight = () => {
      document.querySelector('#keys tr[data-action="turnminus10"]').classList.toggle('disabled', !$('turn-right').checked);
    };
    $('turn-right').addEventListener('change', markTurnRight);
    markTurnRight();
    $('token-box').hidden = !state.config.auth;
    if (p.token) $('token').value = p.token;
    $('start').addEventListener('click', start);
    $('stop').addEventListener('click', stop);
    setupView();
    draw(null);
    $('overlay').textContent = 'choose a scenario and press Start';
    state.ready = true;
    if (p.autostart === '1') start();
  }

  init();
})();
