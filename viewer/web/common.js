// common.js: helpers shared by the Touchline pages: JSON requests that surface the API's
// error message, element building, formatting, and the navigation bar's current page.
'use strict';

const TL = (() => {
  /** The JSON body of a response; throws an Error carrying the API's `error.message` on 4xx/5xx. */
  async function answerOf(path, r) {
    let body = null;
    try { body = await r.json(); } catch (_) { body = null; }
    if (!r.ok) {
      const msg = body && body.error ? body.error.message : `${r.status} ${r.statusText}`;
      throw new Error(`${path}: ${msg}`);
    }
    return body;
  }

  /** GET a JSON endpoint; throws an Error carrying the API's `error.message` on 4xx/5xx. */
  async function getJSON(path) {
    return answerOf(path, await fetch(path, { headers: { Accept: 'application/json' } }));
  }

  /** POSTs `body` as JSON; throws like `getJSON`. A token goes in the Authorization header, never the URL. */
  async function postJSON(path, body, token) {
    const headers = { Accept: 'application/json', 'Content-Type': 'application/json' };
    if (token) headers.Authorization = `Bearer ${token}`;
    const r = await fetch(path, {
      method: 'POST',
      headers,
      body: JSON.stringify(body),
    });
    return answerOf(path, r);
  }

  /** Builds an element: `el('td', {class: 'num'}, '12')`; children may be strings or nodes. */
  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === null || v === undefined || v === false) continue;
      if (k === 'class') e.className = v;
      else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v === true ? '' : String(v));
    }
    for (const c of children.flat()) {
      if (c === null || c === undefined) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }

  /** Unix ms as `2026-12-12 09:41:07` (UTC, as the API's times are). */
  function fmtTime(ms) {
    if (ms === null || ms === undefined) return '';
    return new Date(ms).toISOString().replace('T', ' ').slice(0, 19);
  }

  function fmtBytes(n) {
    if (n === null || n === undefined) return '';
    if (n < 1024) return `${n} B`;
    if (n < 1024 * 1024) return `${(n / 1024).toFixed(1)} KiB`;
    return `${(n / 1024 / 1024).toFixed(1)} MiB`;
  }

  function fmtNum(x, digits) {
    if (x === null || x === undefined || Number.isNaN(x)) return '';
    return Number(x).toFixed(digits);
  }

  /** Shows an error in the page's `#error` line (and the console). */
  function showError(e) {
    const box = document.getElementById('error');
    const text = e instanceof Error ? e.message : String(e);
    if (box) box.textContent = text;
    console.error(text);
  }

  function clearError() {
    const box = document.getElementById('error');
    if (box) box.textContent = '';
  }

  /** Marks the nav link of the current page. */
  function markNav() {
    for (const a of document.querySelectorAll('nav a')) {
      if (a.getAttribute('href') === location.pathname) a.classList.add('here');
    }
  }

  /** The query string as an object. */
  function params() {
    return Object.fromEntries(new URLSearchParams(location.search));
  }

  /** Percentile (nearest rank) of a numeric array. */
  function percentile(values, p) {
    if (!values.length) return NaN;
    const s = [...values].sort((a, b) => a - b);
    const rank = Math.ceil((p / 100) * s.length);
    return s[Math.min(s.length, Math.max(1, rank)) - 1];
  }

  document.addEventListener('DOMContentLoaded', markNav);
  return { getJSON, postJSON, el, fmtTime, fmtBytes, fmtNum, showError, clearError, params, percentile };
})();
