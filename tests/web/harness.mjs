// What the browser tests share: the check tally, a freshly built quadpatch-server on a free
// loopback port, Debian's headless Chromium, the page's console and failed answers, a time
// guard. Each test file prints one line per check and a final "N passed, N failed".

import {spawn} from 'node:child_process';
import {mkdtempSync, rmSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {chromium} from 'playwright-core';

export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
export const WAIT_MS = 20000;

export const tally = {passed: 0, failed: 0};

export function record(name, ok, detail = '') {
  if (ok) tally.passed++; else tally.failed++;
  console.log(`${ok ? 'PASS' : 'FAIL'} ${name}${detail ? `: ${detail}` : ''}`);
}

/** Runs one check: it passes when `fn` resolves (its string result is printed), fails when it throws. */
export async function check(name, fn) {
  try {
    const detail = await fn();
    record(name, true, typeof detail === 'string' ? detail : '');
  } catch (e) {
    record(name, false, e && e.message ? e.message.split('\n')[0] : String(e));
  }
}

export function assert(cond, message) {
  if (!cond) throw new Error(message);
}

export function assertEqual(actual, expected, what) {
  const a = JSON.stringify(actual), b = JSON.stringify(expected);
  if (a !== b) throw new Error(`${what}: got ${a}, expected ${b}`);
}

let liveServer = null;  // stopped by the time guard too

/** quadpatch-server on a free loopback port serving `webDir`: {child, port, base, log()}. */
export function startServer(serverBinary, webDir) {
  return new Promise((resolve, reject) => {
    const child = spawn(serverBinary, ['--host', '127.0.0.1', '--port', '0', '--static-dir', webDir, '--log-level', 'info'],
        {stdio: ['ignore', 'pipe', 'pipe']});
    let log = '';
    const timer = setTimeout(() => {
      child.kill('SIGTERM');
      reject(new Error(`the server did not report its port within 20 s; log:\n${log}`));
    }, 20000);
    const onData = (chunk) => {
      log += chunk.toString();
      const m = /listening on http:\/\/127\.0\.0\.1:(\d+)/.exec(log);
      if (m && !liveServer) {
        clearTimeout(timer);
        liveServer = {child, port: Number(m[1]), base: `http://127.0.0.1:${m[1]}`, log: () => log};
        resolve(liveServer);
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', onData);
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`the server exited with ${code} before listening; log:\n${log}`));
    });
  });
}

/** SIGTERM, then SIGKILL after 5 s; resolves to the exit code. */
export function stopServer(server) {
  return new Promise((resolve) => {
    if (server.child.exitCode !== null) return resolve(server.child.exitCode);
    const timer = setTimeout(() => server.child.kill('SIGKILL'), 5000);
    server.child.once('exit', (code) => {
      clearTimeout(timer);
      resolve(code);
    });
    server.child.kill('SIGTERM');
  });
}

/** Headless Chromium with a fresh profile: {context, close()}. WebGL runs on SwiftShader. */
export async function launchBrowser() {
  const profile = mkdtempSync(path.join(tmpdir(), 'qp-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-background-networking',
      '--disable-quic', '--no-first-run', '--disable-component-update', '--disable-sync'],
    viewport: {width: 1280, height: 800},
    acceptDownloads: true,
  });
  return {
    context,
    close: async () => {
      await context.close();
      rmSync(profile, {recursive: true, force: true});
    },
  };
}

/**
 * Collects what a page logs as errors or warnings and the answers of 400 and above; `ignore`
 * drops messages that are not the page's (e.g. the software GL driver's performance notes).
 */
export function watchPage(page, {ignore = []} = {}) {
  const consoleErrors = [];
  const badResponses = [];
  page.on('console', (m) => {
    if (m.type() !== 'error' && m.type() !== 'warning') return;
    if (ignore.some((re) => re.test(m.text()))) return;
    consoleErrors.push(`${m.type()}: ${m.text()}`);
  });
  page.on('pageerror', (e) => consoleErrors.push(`pageerror: ${e.message}`));
  page.on('response', (r) => {
    if (r.status() >= 400) badResponses.push(`${r.status()} ${r.request().method()} ${r.url()}`);
  });
  return {consoleErrors, badResponses};
}

/** Ends the run with a failure after `ms` whatever is still waiting. */
export function timeGuard(ms) {
  return setTimeout(() => {
    console.log('FAIL the run took over the time limit');
    if (liveServer && liveServer.child.exitCode === null) liveServer.child.kill('SIGKILL');
    console.log(`${tally.passed} passed, ${tally.failed + 1} failed`);
    process.exit(1);
  }, ms);
}

/** The closing line and the exit code. */
export function finish(outDir) {
  console.log(`screenshots in ${outDir}`);
  console.log(`${tally.passed} passed, ${tally.failed} failed`);
  process.exit(tally.failed === 0 && tally.passed > 0 ? 0 : 1);
}
