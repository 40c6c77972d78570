// Browser test of the network page (web/network.html): a cage opened from a file and dropped,
// drawn in 3D by the vendored three.js, sent to POST /v1/network; the counts, the mesh and the
// quality it shows compared with the server's own answer to the request the page sent; a curve
// picked in the picture and +/- on it (fixed + previous); the edge-length slider; the download.
//
// usage: node network_test.mjs SERVER_BINARY WEB_DIR SCREENSHOT_DIR
// QP_WEB_JITTER_MS=400 delays every API answer by up to that much (races between edits).

import {mkdtempSync, readFileSync, rmSync, writeFileSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';

import {cageCurves, parseObj} from '../../web/js/obj.js';
import {WAIT_MS, assert, assertEqual, check, finish, launchBrowser, record, startServer, stopServer, tally, timeGuard, watchPage} from './harness.mjs';
import {compareVendored} from './vendor_three.mjs';

const [serverBinary, webDir, outDir] = process.argv.slice(2);
if (!serverBinary || !webDir || !outDir) {
  console.error('usage: node network_test.mjs SERVER_BINARY WEB_DIR SCREENSHOT_DIR');
  process.exit(2);
}
const TOTAL_MS = 180000;
const JITTER_MS = Number(process.env.QP_WEB_JITTER_MS || 0);  // as in editor_test.mjs: answers held back at random
// The software GL driver's notes on reading pixels back are not the page's warnings.
const GL_NOTES = [/GL Driver Message/, /GPU stall due to ReadPixels/];

let base = '';
async function api(route, body) {
  const r = await fetch(`${base}${route}`, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
  const text = await r.text();
  let json = null;
  try {
    json = JSON.parse(text);
  } catch {
    json = null;
  }
  return {status: r.status, body: json, text};
}

async function shot(page, name) {
  await page.screenshot({path: path.join(outDir, name), fullPage: true});
}

// ---------- cages made here ----------

/** OBJ text of a cage {vertices, faces} (0-based faces). */
function objText({vertices, faces}, comment) {
  return [`# ${comment}`, ...vertices.map((v) => `v ${v.join(' ')}`), ...faces.map((f) => `f ${f.map((i) => i + 1).join(' ')}`), ''].join('\n');
}

/**
 * A small open cage with patches of 3, 4, 5 and 6 sides (three quads in a row, one of them
 * with a bump that makes it a pentagon, a hexagon over them, a triangle in the corner), bent
 * up along x = 2 so that the view is really 3D.
 */
function mixedCage() {
  const xy = [
    [0, 0], [1, 0], [2, 0], [3, 0],        // 0..3
    [0, 1], [1, 0.8], [2, 1], [3, 1],      // 4..7 (5 low: no straight corner in the hexagon)
    [0, 2], [1.5, 2], [3, 2],              // 8..10
    [3.3, 0.5],                            // 11
  ];
  const vertices = xy.map(([x, y]) => [x, y, Number((x > 2 ? (x - 2) * 0.8 : 0).toFixed(4))]);
  const faces = [
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 11, 7, 6],
    [4, 5, 6, 7, 10, 9],
    [4, 9, 8],
  ];
  return {vertices, faces};
}

// ---------- page helpers ----------

async function openPage(page) {
  await page.goto('about:blank');
  const response = await page.goto(`${base}/network.html`, {waitUntil: 'load'});
  assertEqual(response.status(), 200, 'status of GET /network.html');
  await page.waitForFunction(() => window.quadpatchNetwork && window.quadpatchNetwork.view, null, {timeout: WAIT_MS});
}

/** Waits for a loaded cage of `patches` patches in the info line. */
async function waitForCage(page, patches) {
  await page.waitForFunction((n) => document.getElementById('cage-info').dataset.patches === String(n), patches, {timeout: WAIT_MS});
}

const coverage = (page) => page.evaluate(() => window.quadpatchNetwork.view.coverage());

/** Runs `action` and returns the bodies of the requests to `route` the page sent meanwhile. */
async function bodiesSent(page, route, action) {
  const bodies = [];
  const onRequest = (r) => {
    if (new URL(r.url()).pathname === route && r.method() === 'POST') bodies.push(JSON.parse(r.postData()));
  };
  page.on('request', onRequest);
  try {
    await action();
  } finally {
    page.off('request', onRequest);
  }
  return bodies;
}

/** The page's key of a curve: its ends, smaller first ("a-b"), whatever order an answer gives. */
const keyOf = (ends) => [...ends].sort((a, b) => a - b).join('-');
const countMap = (answer) => new Map(answer.counts.map((c) => [keyOf(c.ends), c.count]));
const mapJson = (m) => JSON.stringify([...m].sort());
const currentAnswer = (page) => page.evaluate(() => window.quadpatchNetwork.state.answer);

async function waitForLabel(page, key, count) {
  await page.waitForFunction(([k, n]) => document.querySelector(`.curve-label[data-curve="${k}"]`)?.dataset.count === String(n) &&
      document.getElementById('status').textContent === '', [key, count], {timeout: WAIT_MS});
}

/** Picks a curve by its row in the curves table (its label may be hidden behind the surface). */
async function pickByLabel(page, key) {
  await page.click(`#curve-rows tr[data-curve="${key}"] button.curve-pick`);
  await page.waitForFunction((k) => document.querySelector(`.curve-label[data-curve="${k}"]`)?.classList.contains('selected'), key, {timeout: WAIT_MS});
}

/** What the page shows is `answer`: every label's count, the mesh drawn, the panels. */
async function checkShown(page, answer) {
  for (const c of answer.counts) await waitForLabel(page, keyOf(c.ends), c.count);
  const quads = answer.mesh.faces.filter((f) => f.length === 4).length;
  assertEqual(Number(await page.getAttribute('#view', 'data-quads')), quads, 'quads drawn');
  assertEqual(Number(await page.getAttribute('#view', 'data-vertices')), answer.mesh.vertices.length, 'vertices drawn');
  assertEqual(Number(await page.getAttribute('#deviation', 'data-value')), answer.deviation, 'deviation shown');
  assertEqual(await page.getAttribute('#optimal', 'data-value'), String(answer.optimal), 'optimal shown');
  for (const [field, value] of Object.entries(answer.quality)) {
    const shown = await page.getAttribute(`#quality-list dd[data-field="${field}"]`, 'data-value');
    assertEqual(shown, typeof value === 'object' ? JSON.stringify(value) : String(value), `quality ${field} shown`);
  }
  assertEqual(await page.locator('#patches li').count(), answer.patches.length, 'patches listed');
  const drawn = await coverage(page);
  assert(drawn > 0.05, `WebGL drew only ${(100 * drawn).toFixed(1)} % of the view`);
}

/**
 * The smallest L1 change to the other curves (one step each, at most `most` curves) that gives
 * every patch of the cage an even total once curve `fixedKey` is `fixedCount`: brute force.
 */
function fewestRepairs(cage, previous, fixedKey, fixedCount, most) {
  const keys = [...previous.keys()].filter((k) => k !== fixedKey);
  const counts = new Map(previous);
  counts.set(fixedKey, fixedCount);
  const totals = () => cage.faces.map((f) => f.reduce((s, a, i) => {
    const b = f[(i + 1) % f.length];
    return s + counts.get(a < b ? `${a}-${b}` : `${b}-${a}`);
  }, 0));
  const even = () => totals().every((t) => t % 2 === 0);
  if (even()) return 0;
  const choose = (start, left) => {
    if (left === 0) return even();
    for (let i = start; i < keys.length; ++i) {
      for (const d of [1, -1]) {
        const k = keys[i], was = counts.get(k);
        if (was + d < 1) continue;
        counts.set(k, was + d);
        const ok = choose(i + 1, left - 1);
        counts.set(k, was);
        if (ok) return true;
      }
    }
    return false;
  };
  for (let n = 1; n <= most; ++n) if (choose(0, n)) return n;
  return Infinity;
}

// ---------- the run ----------

async function run() {
  await check('web/vendor/three is the three.js package package-lock.json pins', async () => {
    const {version, differ} = compareVendored();
    assertEqual(differ, [], `files differing from three ${version} (run node vendor_three.mjs in tests/web)`);
    return `three ${version}`;
  });

  const server = await startServer(serverBinary, webDir);
  base = server.base;
  const browser = await launchBrowser();
  const work = mkdtempSync(path.join(tmpdir(), 'qp-network-'));
  try {
    const page = browser.context.pages()[0] || await browser.context.newPage();
    if (JITTER_MS > 0) {
      await page.route('**/v1/**', async (route) => {
        await new Promise((r) => setTimeout(r, Math.random() * JITTER_MS));
        await route.continue();
      });
    }
    const {consoleErrors, badResponses} = watchPage(page, {ignore: GL_NOTES});

    await check('the server serves three.js from web/vendor as JavaScript', async () => {
      for (const file of ['three.module.js', 'three.core.js', 'OrbitControls.js']) {
        const r = await fetch(`${base}/vendor/three/${file}`);
        assertEqual(r.status, 200, `status of ${file}`);
        assert((r.headers.get('content-type') || '').startsWith('text/javascript'), `${file} served as ${r.headers.get('content-type')}`);
        const body = await r.text();
        assertEqual(body, readFileSync(path.join(webDir, 'vendor', 'three', file), 'utf8'), `served ${file}`);
      }
    });

    const cage = mixedCage();
    const cagePath = path.join(work, 'mixed-cage.obj');
    writeFileSync(cagePath, objText(cage, 'a strip of quads and pentagons, bent'));
    const curves = cageCurves(cage.faces);

    await check('an OBJ opened with the file input is parsed and drawn in 3D', async () => {
      await openPage(page);
      assert(await coverage(page) < 0.001, 'the empty view is not blank');
      await page.setInputFiles('#cage-file', cagePath);
      await waitForCage(page, cage.faces.length);
      assertEqual(await page.getAttribute('#cage-info', 'data-curves'), String(curves.length), 'curves in the info line');
      assertEqual(await page.locator('.curve-label').count(), curves.length, 'one label per curve');
      const drawn = await coverage(page);
      assert(drawn > 0.05, `WebGL drew only ${(100 * drawn).toFixed(1)} % of the view`);
      await shot(page, 'network-01-cage.png');
      return `${cage.faces.length} patches, ${curves.length} curves, ${(100 * drawn).toFixed(0)} % of the view drawn`;
    });

    await check('an OBJ dropped on the page is opened', async () => {
      const prism = readFileSync(path.join(webDir, 'examples', 'pentagon-prism.obj'), 'utf8');
      const expected = parseObj(prism);
      await openPage(page);
      await page.evaluate((text) => {
        const data = new DataTransfer();
        data.items.add(new File([text], 'dropped.obj', {type: 'text/plain'}));
        document.getElementById('drop').dispatchEvent(new DragEvent('drop', {dataTransfer: data, bubbles: true, cancelable: true}));
      }, prism);
      await waitForCage(page, expected.faces.length);
      assert((await page.textContent('#cage-info')).startsWith('dropped.obj'), 'info names the dropped file');
      assertEqual(await page.getAttribute('#cage-info', 'data-curves'), String(cageCurves(expected.faces).length), 'curves');
      return `${expected.faces.length} patches`;
    });

    await check('a malformed OBJ is refused with its line', async () => {
      const bad = path.join(work, 'bad.obj');
      writeFileSync(bad, 'v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n');
      const before = consoleErrors.length;
      await page.setInputFiles('#cage-file', bad);
      await page.waitForSelector('#error:not([hidden])', {timeout: WAIT_MS});
      assertEqual(await page.textContent('#error-code'), 'invalid_obj', 'error code');
      const text = await page.textContent('#error-text');
      assert(text.includes('line 4') && text.includes('bad.obj'), `message: ${text}`);
      assertEqual(consoleErrors.length, before, 'console errors');
      return text;
    });

    // ---------- with the server's answers ----------

    let shown = null;   // {body, answer}: the request the page sent last and the API's answer to it
    await check('the page sends the cage and shows the server\'s counts, mesh and quality', async () => {
      await openPage(page);
      const bodies = await bodiesSent(page, '/v1/network', async () => {
        await page.setInputFiles('#cage-file', cagePath);
        await waitForCage(page, cage.faces.length);
        await page.waitForFunction(() => document.getElementById('view').dataset.answer && document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
      });
      assertEqual(bodies.length, 1, 'requests sent for one cage');
      const body = bodies[0];
      assertEqual(body.vertices, cage.vertices, 'vertices sent');
      assertEqual(body.patches, cage.faces, 'patches sent');
      assertEqual(body.edge_length, Number(await page.getAttribute('#edge-length-value', 'data-value')), 'edge length sent');
      const expected = await api('/v1/network', body);
      assertEqual(expected.status, 200, `API status (${expected.text.slice(0, 200)})`);
      await checkShown(page, expected.body);
      shown = {body, answer: expected.body};
      await shot(page, 'network-02-answer.png');
      const q = expected.body.quality;
      return `${expected.body.counts.length} curves, deviation ${expected.body.deviation.toFixed(3)}, ${expected.body.mesh.faces.length} quads, ` +
        `min SJ ${q.min_scaled_jacobian.toFixed(3)}, ${q.irregular_vertices} irregular`;
    });

    // A curve between two patches, picked in the picture.
    const inner = curves.find((c) => c.patches.length === 2 && keyOf(c.ends) === '5-6') || curves.find((c) => c.patches.length === 2);
    const innerKey = inner.ends.join('-');
    await check('clicking a curve in the picture picks it', async () => {
      assert(shown, 'no answer shown');
      const frame = await page.locator('#view').boundingBox();
      const at = await page.evaluate((k) => window.quadpatchNetwork.view.curvePoint(k, 0.3), innerKey);
      assert(at, `curve ${innerKey} is not in view`);
      await page.mouse.click(frame.x + at[0], frame.y + at[1]);
      await page.waitForFunction((k) => document.querySelector(`.curve-label[data-curve="${k}"]`)?.classList.contains('selected'), innerKey, {timeout: WAIT_MS});
      assertEqual(await page.textContent('#curve-ends'), `curve ${inner.ends[0]}–${inner.ends[1]}`, 'picked curve');
      const c = shown.answer.counts.find((x) => keyOf(x.ends) === innerKey);
      assertEqual(Number(await page.getAttribute('#curve-count', 'data-value')), c.count, 'count shown for the picked curve');
      return `curve ${innerKey}: ${c.count} edges, target ${c.target.toFixed(2)}`;
    });

    await check('clicking a count label picks its curve; Escape lets go', async () => {
      const visible = await page.$$eval('.curve-label:not([hidden])', (xs) => xs.map((x) => x.dataset.curve));
      const key = visible.find((k) => k !== innerKey);
      assert(key, 'no other label in view');
      await page.click(`.curve-label[data-curve="${key}"]`);
      await page.waitForFunction((k) => document.querySelector(`.curve-label[data-curve="${k}"]`).classList.contains('selected') &&
          document.querySelectorAll('.curve-label.selected').length === 1, key, {timeout: WAIT_MS});
      assertEqual(await page.textContent('#curve-ends'), `curve ${key.replace('-', '–')}`, 'picked curve');
      await page.keyboard.press('Escape');
      await page.waitForSelector('#curve-detail', {state: 'hidden', timeout: WAIT_MS});
      // Back to the curve the next check steps.
      await pickByLabel(page, innerKey);
      return `label of ${key}`;
    });

    await check('+ on the picked curve sends it fixed with the shown counts as previous; the fewest others move', async () => {
      assert(shown, 'no answer shown');
      const before = countMap(shown.answer);
      const from = before.get(innerKey);
      const bodies = await bodiesSent(page, '/v1/network', async () => {
        await page.click('#count-plus');
        await waitForLabel(page, innerKey, from + 1);
      });
      assertEqual(bodies.length, 1, 'requests sent for one +');
      const body = bodies[0];
      assertEqual(body.fixed, [{ends: inner.ends, count: from + 1}], 'fixed sent');
      assertEqual(mapJson(new Map(body.previous.map((c) => [keyOf(c.ends), c.count]))), mapJson(before), 'previous sent');
      const expected = await api('/v1/network', body);
      assertEqual(expected.status, 200, `API status (${expected.text.slice(0, 200)})`);
      await checkShown(page, expected.body);
      const after = countMap(expected.body);
      const moved = [...after].filter(([k, n]) => k !== innerKey && before.get(k) !== n);
      assertEqual(Number(await page.getAttribute('#last-change', 'data-changed')), moved.length, 'curves shown as moved');
      const marked = await page.$$eval('.curve-label.changed', (xs) => xs.map((x) => x.dataset.curve).sort());
      assertEqual(marked, moved.map(([k]) => k).sort(), 'labels marked as moved');
      if (typeof expected.body.changed === 'number') assertEqual(expected.body.changed, moved.length + 1, 'the answer\'s changed');
      // Independently: no set of one-step changes to fewer (or equally many, cheaper) other
      // curves gives every patch an even total.
      const distance = moved.reduce((s, [k, n]) => s + Math.abs(n - before.get(k)), 0);
      const best = fewestRepairs(cage, before, innerKey, from + 1, 3);
      assertEqual(distance, best, 'L1 distance of the other curves to previous vs brute force');
      shown = {body, answer: expected.body};
      await shot(page, 'network-03-plus.png');
      return `${innerKey}: ${from} -> ${from + 1}; moved ${moved.map(([k, n]) => `${k} ${before.get(k)}->${n}`).join(', ') || 'none'}`;
    });

    await check('the edge-length slider sends the new length and keeps the fixed curve', async () => {
      assert(shown, 'no answer shown');
      const bodies = await bodiesSent(page, '/v1/network', async () => {
        await page.$eval('#edge-length', (x) => {
          x.value = String(Number(x.value) - 0.5);
          x.dispatchEvent(new Event('input', {bubbles: true}));
        });
        await page.waitForFunction((n) => document.getElementById('view').dataset.answer !== n && document.getElementById('status').textContent === '',
            await page.getAttribute('#view', 'data-answer'), {timeout: WAIT_MS});
      });
      const body = bodies[bodies.length - 1];
      assertEqual(body.edge_length, Number(await page.getAttribute('#edge-length-value', 'data-value')), 'edge length sent');
      assert(body.edge_length < shown.body.edge_length, `the edge length did not shrink: ${body.edge_length}`);
      assertEqual(body.fixed, shown.body.fixed, 'fixed curves kept');
      assert(!('previous' in body), 'previous sent with a new edge length');
      const expected = await api('/v1/network', body);
      await checkShown(page, expected.body);
      assert(expected.body.mesh.faces.length > shown.answer.mesh.faces.length, 'a shorter edge did not give more quads');
      shown = {body, answer: expected.body};
      await shot(page, 'network-04-finer.png');
      return `edge length ${body.edge_length}: ${expected.body.mesh.faces.length} quads`;
    });

    await check('a regularity weight is sent and the answer\'s regularity block shown', async () => {
      assert(shown, 'no answer shown');
      const bodies = await bodiesSent(page, '/v1/network', async () => {
        await page.fill('#regularity', '2');
        await page.dispatchEvent('#regularity', 'change');
        await page.waitForFunction(() => document.getElementById('regularity-info').textContent.startsWith('weight 2,'), null, {timeout: WAIT_MS});
        await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
      });
      const body = bodies[bodies.length - 1];
      assertEqual(body.regularity, 2, 'regularity sent');
      assertEqual(body.fixed, shown.body.fixed, 'fixed curves kept');
      const expected = await api('/v1/network', body);
      assert(expected.body.regularity && expected.body.regularity.weight === 2, `answer's regularity block: ${JSON.stringify(expected.body.regularity)}`);
      await checkShown(page, expected.body);
      assert((await page.textContent('#regularity-info')).startsWith('weight 2,'), 'regularity shown');
      // 0: lengths only, no regularity block.
      await page.fill('#regularity', '0');
      await page.dispatchEvent('#regularity', 'change');
      await page.waitForSelector('#regularity-row', {state: 'hidden', timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
      // Back to the default (the server's weight, shown) for the checks below.
      await page.fill('#regularity', '');
      await page.dispatchEvent('#regularity', 'change');
      await page.waitForFunction(() => !document.getElementById('regularity-row').hidden &&
        document.getElementById('regularity-info').textContent.startsWith('weight 0.5,'), null, {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
      shown = {body: {...body, regularity: undefined}, answer: await currentAnswer(page)};
      return `optimal ${expected.body.optimal}, gap ${expected.body.regularity.gap}, irregularity ${expected.body.regularity.irregularity}`;
    });

    await check('the OBJ download is the server\'s OBJ of the shown counts', async () => {
      let body = null;
      const onRequest = (r) => {
        if (r.url().includes('/v1/network?format=obj')) body = JSON.parse(r.postData());
      };
      page.on('request', onRequest);
      const [obj] = await Promise.all([page.waitForEvent('download', {timeout: WAIT_MS}), page.click('#download-obj')]);
      page.off('request', onRequest);
      const file = path.join(outDir, obj.suggestedFilename());
      await obj.saveAs(file);
      const text = readFileSync(file, 'utf8');
      assert(body, 'no OBJ request seen');
      assertEqual(mapJson(new Map(body.fixed.map((c) => [keyOf(c.ends), c.count]))), mapJson(countMap(shown.answer)), 'counts of the download');
      const r = await fetch(`${base}/v1/network?format=obj`, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
      assertEqual(text, await r.text(), 'downloaded OBJ vs the API\'s');
      assertEqual(text.split('\n').filter((l) => l.startsWith('f ')).length, shown.answer.mesh.faces.length, 'OBJ faces');
      return `${obj.suggestedFilename()}: ${shown.answer.mesh.faces.length} faces`;
    });

    await check('fixing every curve of a patch to an odd total shows the server\'s error and keeps the mesh', async () => {
      assert(shown, 'no answer shown');
      // The triangle: fix two of its curves as they are, then step the third to an odd total.
      const triangle = cage.faces.findIndex((f) => f.length === 3);
      const own = curves.filter((c) => c.patches.includes(triangle)).map((c) => keyOf(c.ends));
      for (const key of own.slice(0, 2)) {
        const count = countMap(await currentAnswer(page)).get(key);
        await pickByLabel(page, key);
        await page.click('#count-plus');
        await waitForLabel(page, key, count + 1);
        await page.click('#count-minus');
        await waitForLabel(page, key, count);
      }
      const last = own[2];
      await pickByLabel(page, last);
      const now = countMap(await currentAnswer(page));
      const total = own.reduce((sum, k) => sum + now.get(k), 0);
      assert(total % 2 === 0, `the triangle's total is odd: ${total}`);
      const quads = await page.getAttribute('#view', 'data-quads');
      const before = {console: consoleErrors.length, responses: badResponses.length};
      const bodies = await bodiesSent(page, '/v1/network', async () => {
        await page.click('#count-plus');
        await page.waitForSelector('#error:not([hidden])', {timeout: WAIT_MS});
      });
      // The refusal is an HTTP 4xx, which the browser logs as a failed load: exactly that one.
      const logged = consoleErrors.splice(before.console);
      const failedAnswers = badResponses.splice(before.responses);
      const expected = await api('/v1/network', bodies[0]);
      assert(expected.status >= 400 && expected.status < 500, `API status ${expected.status}`);
      assertEqual(failedAnswers.map((r) => r.replace(/ http:\/\/[^/]+/, ' ')), [`${expected.status} POST /v1/network`], 'failed answers during the refusal');
      assert(logged.length === 1 && logged[0].includes(`Failed to load resource: the server responded with a status of ${expected.status}`),
          `console during the refusal: ${logged.join(' | ')}`);
      assertEqual(await page.textContent('#error-code'), expected.body.error.code, 'error code shown');
      assertEqual(await page.textContent('#error-text'), expected.body.error.message, 'error message shown');
      assertEqual(await page.getAttribute('#view', 'data-quads'), quads, 'the mesh shown');
      assertEqual(await page.$$eval('#pins li', (xs, k) => xs.map((x) => x.dataset.curve).includes(k), last), false, 'the refused fix is undone');
      await shot(page, 'network-05-refused.png');
      return `${expected.status} ${expected.body.error.code}: ${expected.body.error.message}`;
    });

    await check('readable on a narrow screen', async () => {
      await page.setViewportSize({width: 390, height: 844});
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
      assert(overflow <= 0, `the page is ${overflow}px wider than the screen`);
      const box = await page.locator('#view').boundingBox();
      assert(box.width >= 300, `the view is only ${box.width}px wide`);
      await page.waitForFunction(() => window.quadpatchNetwork.view.coverage() > 0.05, null, {timeout: WAIT_MS});
      await shot(page, 'network-06-narrow.png');
      await page.setViewportSize({width: 1280, height: 800});
    });

    await check('no console errors, page errors or failed answers', async () => {
      assert(consoleErrors.length === 0, consoleErrors.join(' | '));
      assert(badResponses.length === 0, badResponses.join(' | '));
    });
  } finally {
    await browser.close();
    rmSync(work, {recursive: true, force: true});
    const code = await stopServer(server);
    if (code !== 0) record('the server stops cleanly on SIGTERM', false, `exit ${code}`);
    if (tally.failed) console.log(`server log (last lines):\n${server.log().split('\n').slice(-25).join('\n')}`);
  }
}

const guard = timeGuard(TOTAL_MS);
try {
  await run();
} catch (e) {
  record('setup', false, e && e.stack ? e.stack : String(e));
}
clearTimeout(guard);
finish(outDir);
