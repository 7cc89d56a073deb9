// browser.mjs: launches Debian's chromium through playwright-core with the flags this machine
// needs (closed network: no background connections, or Chromium stalls on them), on a fresh
// profile, and names the daemon under test (TOUCHLINE_URL, default http://127.0.0.1:7878).
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

/** The daemon's base URL, without a trailing slash. */
export const BASE_URL = (process.env.TOUCHLINE_URL || 'http://127.0.0.1:7878').replace(/\/$/, '');

const ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

/** Starts chromium on a fresh user-data-dir; `close()` stops it and removes the profile. */
export async function launch() {
  const profile = mkdtempSync(join(tmpdir(), 'touchline-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ARGS,
    viewport: { width: 1440, height: 900 },
    timeout: 60_000,
  });
  const page = context.pages()[0] || (await context.newPage());
  page.on('pageerror', (e) => console.error(`page error: ${e.message}`));
  return {
    context,
    page,
    async close() {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

/** GET a JSON endpoint of the daemon from Node. */
export async function api(path) {
  const r = await fetch(`${BASE_URL}${path}`);
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}: ${await r.text()}`);
  return r.json();
}

/** Percentile (nearest rank). */
export function percentile(values, p) {
  const s = [...values].sort((a, b) => a - b);
  if (!s.length) return NaN;
  return s[Math.min(s.length, Math.max(1, Math.ceil((p / 100) * s.length))) - 1];
}
