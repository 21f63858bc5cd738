// Browser-test harness: starts the real `fieldtune serve` on a free port with a temporary database and the
// dashboard's files, reads the admin token it prints, and launches Debian's Chromium through playwright-core
// (never a downloaded browser) with a fresh profile. Paths come from CMake through the environment.
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { after, afterEach, before } from 'node:test';
import { chromium } from 'playwright-core';

export const kChromium = process.env.FIELDTUNE_CHROMIUM || '/usr/bin/chromium';
const kStartTimeoutMs = 20000;

export function requiredEnv(name) {
  const value = process.env[name];
  if (!value) throw new Error(`${name} is not set (the test is run by ctest, which passes it)`);
  return value;
}

function freePort() {
  return new Promise((resolve, reject) => {
    const server = net.createServer();
    server.unref();
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => resolve(port));
    });
  });
}

// Starts fieldtune serve; resolves to {url, token, stop(), kill(), restart(), dir}. `args`: more serve flags
// (e.g. ['--demo', csv]). kill() stops the process and keeps its database; restart() starts it again on the same
// port and database (the dashboard's "server down" banner, tested against a real outage).
export async function startServer({ binary, web, args = [] }) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'fieldtune-browser-'));
  const port = await freePort();
  const url = `http://127.0.0.1:${port}`;
  let child = null;
  let output = '';
  let token = '';
  async function spawnServer(extra) {
    child = spawn(binary, ['serve', '--db', path.join(dir, 'test.db'), '--port', String(port), '--web', web, ...extra], {
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    const collect = (chunk) => {
      output += chunk;
    };
    child.stdout.on('data', collect);
    child.stderr.on('data', collect);
    const deadline = Date.now() + kStartTimeoutMs;
    for (;;) {
      if (child.exitCode !== null) throw new Error(`fieldtune serve exited with ${child.exitCode}:\n${output}`);
      const match = /admin token[^:]*:\s*(\S+)/.exec(output);
      if (match) token = match[1];
      if (token) {
        try {
          const health = await fetch(`${url}/api/v1/health`);
          if (health.ok) break;
        } catch {
          // not listening yet
        }
      }
      if (Date.now() > deadline) throw new Error(`fieldtune serve did not start in ${kStartTimeoutMs} ms:\n${output}`);
      await new Promise((r) => setTimeout(r, 100));
    }
  }
  async function kill() {
    if (!child || child.exitCode !== null) return;
    const exited = new Promise((resolve) => child.on('exit', resolve));
    child.kill('SIGTERM');
    const timer = setTimeout(() => child.kill('SIGKILL'), 5000);
    await exited;
    clearTimeout(timer);
  }
  await spawnServer(args);
  async function stop() {
    await kill();
    fs.rmSync(dir, { recursive: true, force: true });
  }
  // The demo flag loads the seed study once; a restart opens the same database without it.
  const restart = () => spawnServer(args.filter((a, i) => a !== '--demo' && args[i - 1] !== '--demo'));
  return { url, get token() { return token; }, stop, kill, restart, output: () => output };
}

// A fresh Chromium profile; returns the persistent context (one per test file).
const kChromiumArgs = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

export async function launchBrowser() {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'fieldtune-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: kChromium,
    headless: true,
    viewport: { width: 1280, height: 900 },
    args: kChromiumArgs,
  });
  const close = async () => {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return { context, close };
}

// A Chromium without a profile, for a context with its own options (e.g. service workers blocked); close() it.
export function launchPlainBrowser() {
  return chromium.launch({ executablePath: kChromium, headless: true, args: kChromiumArgs });
}

// The server, an API client, a browser and one page signed in with the admin token: what every browser test starts
// from. `watch(page)` attaches listeners before the first page load. Artifacts (screenshots) go to `artifacts`.
export async function startDashboard({ binary, web, artifacts, timeoutMs, watch = () => {}, args = [] }) {
  fs.mkdirSync(artifacts, { recursive: true });
  const server = await startServer({ binary, web, args });
  const api = apiClient(server.url, server.token);
  const browser = await launchBrowser();
  const page = await browser.context.newPage();
  page.setDefaultTimeout(timeoutMs);
  watch(page);
  await page.goto(`${server.url}/`);
  await page.fill('#token', server.token);
  await page.click('#login-button');
  return { server, api, browser, page };
}

// A small API client for checks from the test itself (not through the page).
export function apiClient(url, token) {
  return async function call(method, route, body) {
    const response = await fetch(`${url}/api/v1${route}`, {
      method,
      headers: { Authorization: `Bearer ${token}`, ...(body ? { 'Content-Type': 'application/json' } : {}) },
      body: body ? JSON.stringify(body) : undefined,
    });
    const text = await response.text();
    const data = text && (response.headers.get('content-type') || '').includes('json') ? JSON.parse(text) : text;
    if (!response.ok) throw new Error(`${method} ${route}: ${response.status} ${text}`);
    return data;
  };
}

// Rows of a CSV fixture (comment lines start with '#'), numbers parsed.
export function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.trim() && !l.startsWith('#'));
  const header = lines[0].split(',');
  return lines.slice(1).map((l) => Object.fromEntries(l.split(',').map((v, i) => [header[i], Number(v)])));
}

// Collects a page's uncaught errors and console errors into `sink`. Chromium logs every failed request (a 4xx, a
// refused connection) as "Failed to load resource" without its URL: those are checked by the tests themselves.
export function collectPageErrors(sink) {
  return (p) => {
    p.on('pageerror', (error) => sink.push(`pageerror: ${error.message}`));
    p.on('console', (m) => {
      if (m.type() === 'error' && !/^Failed to load resource/.test(m.text())) sink.push(`console.error: ${m.text()}`);
    });
  };
}

// Switches the dashboard's language as the header's select does ('en' or 'zh').
export async function setLang(p, lang) {
  await p.evaluate((l) => {
    const select = document.getElementById('lang');
    if (select.value === l) return;
    select.value = l;
    select.dispatchEvent(new Event('change'));
  }, lang);
}

// This test file's dashboard: set by useDashboard's `before` hook and read by the tests as ES module live bindings
// (`import { page } from './harness.mjs'` sees what is assigned here). One dashboard per test file: node --test runs
// each file in a process of its own.
export let server;
export let api;
export let browser;
export let page;
// The page's uncaught errors and console errors since the last test; useDashboard's afterEach requires none.
export const pageErrors = [];

// Registers a dashboard test file's hooks: before all, the server (with `args`) and a signed-in page
// (startDashboard) whose errors go to pageErrors (collectPageErrors), and to `watch(page, pageErrors)` for what else a
// file checks, then the file's own `setup()` (in the same hook: node 20 does not wait for one top-level `before` hook
// before starting the next); after each test, no page errors; after all, the browser and the server stopped.
export function useDashboard({ binary, web, artifacts, timeoutMs, args = [], watch = () => {}, setup = async () => {} }) {
  before(async () => {
    const watchAll = (p) => {
      collectPageErrors(pageErrors)(p);
      watch(p, pageErrors);
    };
    ({ server, api, browser, page } = await startDashboard({ binary, web, artifacts, timeoutMs, args, watch: watchAll }));
    await setup();
  });
  afterEach(() => {
    assert.deepEqual(pageErrors.splice(0), [], 'no uncaught errors and no console errors in the page');
  });
  after(async () => {
    if (browser) await browser.close();
    if (server) await server.stop();
  });
}

// The page's document width and viewport width (px): wider than the viewport is sideways scroll.
export const pageWidths = (p) => p.evaluate(() => ({ scroll: document.documentElement.scrollWidth, inner: window.innerWidth }));

// axe-core's source (the npm package @axe-core/playwright injects on every call), read once.
const kAxeSource = fs.readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

// axe-core's critical and serious violations on the page as it is now, one line each. axe is evaluated into the page
// once per document (a move by the hash keeps it; through the debugger, so the page's CSP does not apply), not on
// every call as AxeBuilder.analyze() does: the rules and their results are the same.
export async function axeProblems(p) {
  if (!(await p.evaluate(() => typeof window.axe === 'object'))) await p.evaluate(kAxeSource);
  const result = await p.evaluate(() => window.axe.run(document, { resultTypes: ['violations'] }));
  return result.violations
    .filter((v) => v.impact === 'critical' || v.impact === 'serious')
    .map((v) => `${v.id} (${v.impact}) x${v.nodes.length}: ${v.nodes[0].target.join(' ')}`);
}
