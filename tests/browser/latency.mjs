// latency.mjs: benchmark of key-press-to-applied latency end to end through the browser: plays
// /play in chromium, presses a key at a random moment of a cycle, and measures from the key
// event's timestamp to the moment the percept reporting that action applied has been drawn.
// Prints the distribution next to its baseline: with the rule "pressed during cycle t, applied
// at cycle t+1", a press at a uniformly random moment waits for the rest of its cycle, so an
// ideal server gives latencies uniform on (0, cycle]: p50 = cycle/2, p90 = 0.9 cycle.
//
//   node latency.mjs [--presses N] [--cycle-ms MS ...]    (TOUCHLINE_URL names the daemon)
import { launch, BASE_URL, percentile } from './browser.mjs';

function args() {
  const out = { presses: 200, cycles: [] };
  const a = process.argv.slice(2);
  for (let i = 0; i < a.length; i++) {
    if (a[i] === '--presses') out.presses = Number(a[++i]);
    else if (a[i] === '--cycle-ms') out.cycles.push(Number(a[++i]));
    else throw new Error(`unknown argument ${a[i]}: expected --presses N or --cycle-ms MS`);
  }
  if (!out.cycles.length) out.cycles = [100, 20];
  if (!(out.presses > 0) || out.cycles.some((c) => !(c > 0))) throw new Error('--presses and --cycle-ms take positive numbers');
  return out;
}

// Seeded so that runs press at the same phases (xorshift32).
function rng(seed) {
  let x = seed >>> 0 || 1;
  return () => {
    x ^= x << 13; x >>>= 0;
    x ^= x >>> 17;
    x ^= x << 5; x >>>= 0;
    return x / 2 ** 32;
  };
}

async function run(page, cycleMs, presses) {
  await page.goto(`${BASE_URL}/play?scenario=find-ball&cycle_ms=${cycleMs}&seed=1&episodes=1000&autostart=1`);
  await page.waitForFunction(() => window.touchlinePlay && window.touchlinePlay.percepts >= 3, null, { timeout: 30_000 });
  const random = rng(cycleMs);
  const keys = ['ArrowLeft', 'ArrowRight'];
  const nodeMs = [];
  let lost = 0;
  for (let i = 0; i < presses; i++) {
    // Wait for a fresh cycle, then a random part of it, so presses fall at every phase.
    const cycle = await page.evaluate(() => window.touchlinePlay.cycle);
    await page.waitForFunction((c) => window.touchlinePlay.cycle > c, cycle, { timeout: 10_000, polling: 1 });
    await page.waitForTimeout(random() * cycleMs);
    const before = await page.evaluate(() => window.touchlinePlay.latencies.length);
    const t0 = performance.now();
    await page.keyboard.press(keys[i % 2]);
    try {
      await page.waitForFunction((n) => window.touchlinePlay.latencies.length > n, before, { timeout: 5_000, polling: 'raf' });
    } catch (e) {
      // Counted and reported rather than ending the run: the page never saw it applied.
      lost++;
      continue;
    }
    nodeMs.push(performance.now() - t0);
  }
  const result = await page.evaluate(() => {
    const s = window.touchlinePlay;
    s.socket && s.socket.close(1000, 'benchmark done');
    return s.latencies;
  });
  return { lat: result, nodeMs, lost };
}

function row(label, values, digits = 1) {
  const f = (x) => x.toFixed(digits).padStart(8);
  const mean = values.reduce((a, b) => a + b, 0) / values.length;
  return `${label.padEnd(44)}${f(percentile(values, 50))}${f(percentile(values, 90))}${f(percentile(values, 99))}${f(Math.min(...values))}${f(Math.max(...values))}${f(mean)}`;
}

const { presses, cycles } = args();
const browser = await launch();
try {
  console.log(`key press → applied and drawn, ${presses} presses per cycle length, chromium ${browser.context.browser()?.version() ?? ''}`);
  for (const cycleMs of cycles) {
    const { lat, nodeMs, lost } = await run(browser.page, cycleMs, presses);
    const ms = lat.map((l) => l.ms);
    // What the rule itself costs: the rest of the press's cycle (cycles x cycle - time since
    // the press cycle's percept arrived); the remainder is the daemon, the socket and drawing.
    const wait = lat.map((l) => l.cycles * cycleMs - l.since_percept_ms);
    const overhead = lat.map((l, i) => l.ms - wait[i]);
    const byCycles = {};
    for (const l of lat) byCycles[l.cycles] = (byCycles[l.cycles] || 0) + 1;
    const ideal = Array.from({ length: 1000 }, (_, i) => ((i + 0.5) / 1000) * cycleMs);
    console.log(`\ncycle ${cycleMs} ms (baseline: the cycle length; an ideal server gives uniform (0, ${cycleMs}])`);
    console.log(`${''.padEnd(44)}     p50     p90     p99     min     max    mean   (ms)`);
    console.log(row('baseline: ideal uniform (0, cycle]', ideal));
    console.log(row('measured: key event → applied, drawn', ms));
    console.log(row('  of which the rest of the cycle (the rule)', wait));
    console.log(row('  of which daemon + socket + drawing', overhead));
    console.log(row('node: keyboard.press() call → seen by node', nodeMs));
    if (lost) console.log(`not seen applied within 5 s: ${lost} of ${presses} presses`);
    console.log(`applied after: ${Object.entries(byCycles).map(([c, n]) => `${c} cycle${c === '1' ? '' : 's'}: ${n}`).join(', ')}`);
    console.log(`ratio p50 measured / p50 ideal: ${(percentile(ms, 50) / percentile(ideal, 50)).toFixed(2)}; p50 / cycle: ${(percentile(ms, 50) / cycleMs).toFixed(2)}`);
  }
} finally {
  await browser.close();
}
