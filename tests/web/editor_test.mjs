// Browser test of the editor: starts a freshly built quadpatch-server on a free loopback port,
// drives Debian's headless Chromium with playwright-core through the page, and compares what
// the page draws and shows with what the API answers for the same input.
//
// usage: node editor_test.mjs SERVER_BINARY WEB_DIR SCREENSHOT_DIR
// QP_WEB_JITTER_MS=400 delays every API answer by up to that much (races between edits).
// Prints one line per check and a final "N passed, N failed"; exits 1 on any failure.

import {readFileSync} from 'node:fs';
import path from 'node:path';

import {subdividePolygon} from '../../web/js/loop.js';
import {meetsInputRules, nearestValidSides} from '../../web/js/suggest.js';
import {WAIT_MS, assert, assertEqual, check, finish, launchBrowser, record, startServer, stopServer, tally, timeGuard, watchPage} from './harness.mjs';

const [serverBinary, webDir, outDir] = process.argv.slice(2);
if (!serverBinary || !webDir || !outDir) {
  console.error('usage: node editor_test.mjs SERVER_BINARY WEB_DIR SCREENSHOT_DIR');
  process.exit(2);
}
const TOTAL_MS = 240000;  // the whole run stops by itself after this
const JITTER_MS = Number(process.env.QP_WEB_JITTER_MS || 0);  // see the stress mode below

// ---------- the API, asked directly for the expected answers ----------

let base = '';
async function api(route, body) {
  const r = await fetch(`${base}${route}`, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
  return {status: r.status, body: await r.json()};
}

// ---------- page helpers ----------

const faceCount = (page) => page.locator('#mesh polygon.face').count();

async function waitForFaces(page, n) {
  await page.waitForFunction((k) => document.querySelectorAll('#mesh polygon.face').length === k &&
      !document.getElementById('mesh').classList.contains('stale'), n, {timeout: WAIT_MS});
}

async function readVariables(page) {
  return page.$$eval('#variables tr[data-variable]', (rows) => Object.fromEntries(rows.map((r) => [r.dataset.variable, Number(r.querySelector('td.value').textContent)])));
}

async function setSides(page, sides) {
  await page.fill('#side-count', String(sides.length));
  await page.waitForFunction((n) => document.querySelectorAll('#side-inputs input').length === n, sides.length, {timeout: WAIT_MS});
  for (let i = 0; i < sides.length; ++i) await page.fill(`#side-inputs input[data-side="${i}"]`, String(sides[i]));
}

async function shot(page, name) {
  await page.screenshot({path: path.join(outDir, name), fullPage: true});
}

// Objects compared independently of key order.
const sortedKeys = (o) => Object.fromEntries(Object.keys(o).sort().map((k) => [k, o[k]]));
const controlValues = (controls) => sortedKeys(Object.fromEntries(Object.entries(controls.variables).map(([k, c]) => [k, c.value])));

/** Waits until the variables table shows exactly `want` (name -> value). */
async function waitForVariables(page, want) {
  await page.waitForFunction((w) => {
    const rows = [...document.querySelectorAll('#variables tr[data-variable]')];
    const got = Object.fromEntries(rows.map((r) => [r.dataset.variable, Number(r.querySelector('td.value').textContent)]).sort());
    return JSON.stringify(Object.fromEntries(Object.keys(got).sort().map((k) => [k, got[k]]))) === w &&
        document.getElementById('status').textContent === '';
  }, JSON.stringify(sortedKeys(want)), {timeout: WAIT_MS});
}

/** Every + / - button enabled exactly when the server's controls say the step is feasible. */
async function checkButtons(page, controls) {
  const states = await page.$$eval('#variables button.step', (xs) => xs.map((b) => [b.closest('tr').dataset.variable, b.dataset.action, !b.disabled]));
  assertEqual(states.length, 2 * Object.keys(controls.variables).length, 'number of +/- buttons');
  for (const [v, action, enabled] of states) assertEqual(enabled, controls.variables[v][action], `${action} ${v} enabled`);
  const transfers = await page.$$eval('#transfers button.transfer', (xs) => xs.map((b) => b.textContent));
  assertEqual(transfers, controls.transfers.map((t) => `${t.from} → ${t.to}`), 'transfer buttons');
}

/** The quality panel shows the server's numbers (data-value holds each exactly). */
async function checkQualityPanel(page, q) {
  const fields = {
    'q-min': 'min_scaled_jacobian', 'q-mean': 'mean_scaled_jacobian', 'q-poor': 'poor_quads', 'q-free-poor': 'free_poor_quads',
    'q-inverted': 'inverted_quads', 'q-nonconvex': 'forced_nonconvex_quads', 'q-straight': 'straight_corners',
    'q-max-valence': 'max_valence', 'q-triangles': 'triangles',
  };
  assert(await page.locator('#quality').isVisible(), 'the quality panel is hidden');
  for (const [id, field] of Object.entries(fields)) {
    assertEqual(Number(await page.getAttribute(`#${id}`, 'data-value')), q[field], `shown ${field}`);
    const text = await page.textContent(`#${id}`);
    assert(Math.abs(Number(text) - q[field]) < 1e-3, `${field} reads ${text}, the server says ${q[field]}`);
  }
}

/** face id -> mark kind of the drawn mesh. */
const readMarks = (page) => page.$$eval('#mesh polygon.face[data-quality]', (xs) => Object.fromEntries(xs.map((x) => [x.dataset.face, x.dataset.quality])));
function countKinds(marks) {
  const kinds = {poor: 0, nonconvex: 0, inverted: 0};
  for (const k of Object.values(marks)) kinds[k]++;
  return kinds;
}

/** The drawn points of face `i` of `result` (y negated, as the page draws). */
const facePoints = (result, i) => result.mesh.faces[i].map((v) => [result.mesh.vertices[v][0], -result.mesh.vertices[v][1]]);
async function waitForFacePoints(page, i, points) {
  await page.waitForFunction(([k, want]) => {
    const p = document.querySelector(`#mesh polygon.face[data-face="${k}"]`);
    if (!p || document.getElementById('status').textContent !== '') return false;
    const got = p.getAttribute('points').split(' ').map((xy) => xy.split(',').map(Number));
    return got.length === want.length && got.every((g, j) => Math.hypot(g[0] - want[j][0], g[1] - want[j][1]) < 1e-4);
  }, [i, points], {timeout: WAIT_MS});
}

/** Runs `action` and returns the bodies of the requests to `route` the page sent meanwhile. */
async function bodiesSent(page, route, action) {
  const bodies = [];
  const onRequest = (r) => {
    if (new URL(r.url()).pathname === route) bodies.push(JSON.parse(r.postData()));
  };
  page.on('request', onRequest);
  try {
    await action();
  } finally {
    page.off('request', onRequest);
  }
  return bodies;
}

/** The page asks for exactly `layout` (the result's own), never by the result's pattern echo. */
function assertSentLayout(bodies, layout, what) {
  assertEqual(bodies.length, 1, `${what} requests`);
  assertEqual(bodies[0].layout, layout, `layout sent by ${what}`);
  assert(!('pattern' in bodies[0]), `${what} sent a pattern`);
}

/** Loads the page afresh at #hash; waits for `faces` drawn faces (null: only for the load). */
async function openHash(page, hash, faces) {
  await page.goto('about:blank');
  await page.goto(`${base}/#${hash}`, {waitUntil: 'load'});
  await page.waitForSelector('#side-inputs input', {state: 'attached', timeout: WAIT_MS});
  if (faces !== null) await waitForFaces(page, faces);
}

/**
 * A patch above six sides (a decomposition): the default layout, quality and controls; the
 * alternatives with thumbnails and ranking; +/- on a sub-patch variable and a chord count;
 * picking a decomposition alternative and a transfer on it; a corner drag; the OBJ download.
 * Every expectation is the API's own answer to the request the page should have sent.
 */
async function decomposedPatchChecks(page, sides) {
  const n = sides.length;
  let current = null;
  const label = `${n} sides (${sides.join(',')})`;

  await check(`${label}: the default decomposition, its quality and its controls`, async () => {
    await setSides(page, sides);
    current = (await api('/v1/quadrangulate', {sides, controls: true})).body;
    assert(current.mesh && current.layout && current.layout.kind === 'decomposition', `not a decomposition: ${JSON.stringify(current).slice(0, 200)}`);
    await waitForFaces(page, current.mesh.faces.length);
    await waitForVariables(page, controlValues(current.controls));
    await checkButtons(page, current.controls);
    assert((await page.textContent('#info-pattern')).startsWith('decomposition'), 'shown pattern');
    assertEqual(await page.textContent('#info-faces'), String(current.mesh.faces.length), 'shown face count');
    const groups = await page.$$eval('#variables tr.group th', (xs) => xs.map((x) => x.textContent));
    assertEqual(groups.filter((g) => g.startsWith('part ')).length, current.decomposition.length, 'one group per sub-patch');
    await checkQualityPanel(page, current.quality);
    return `${current.decomposition.map((p) => p.pattern.key).join(' + ')}, ${current.layout.chords.length} chords, ${current.mesh.faces.length} faces`;
  });
  if (!current || !current.controls) return;

  await check(`${label}: every alternative has a thumbnail and its ranking`, async () => {
    const alts = (await api('/v1/alternatives', {sides})).body.alternatives;
    await page.waitForFunction((k) => document.querySelectorAll('#alternatives .alternative').length === k, alts.length, {timeout: WAIT_MS});
    // Each thumbnail is the alternative's own mesh: one sub-path per face.
    await page.waitForFunction((counts) => counts.every((c, i) => {
      const path = document.querySelector(`#alternatives .alternative[data-index="${i}"] svg.thumb path.thumb-faces`);
      return path && (path.getAttribute('d').match(/M/g) || []).length === c;
    }), alts.map((a) => a.faces), {timeout: WAIT_MS});
    for (let i = 0; i < alts.length; ++i) {
      const text = await page.textContent(`#alternatives .alternative[data-index="${i}"] .alt-ranking`);
      const want = `max valence ${alts[i].max_valence} · ${alts[i].irregular_vertices} irregular · ${alts[i].faces} faces`;
      assertEqual(text, want, `ranking line of alternative ${i}`);
    }
    const pressed = await page.$$eval('#alternatives .alternative[aria-pressed="true"]', (xs) => xs.map((x) => Number(x.dataset.index)));
    assertEqual(pressed, [0], 'the default is the best-ranked alternative, and is marked');
    return `${alts.length} alternatives, ${alts.filter((a) => a.layout.kind === 'decomposition').length} decompositions`;
  });

  const step = async (kind, pattern) => {
    const entry = Object.entries(current.controls.variables).find(([name, c]) => pattern.test(name) && (c.increase || c.decrease));
    assert(entry, `no ${kind} can move on this layout`);
    const [name, c] = entry;
    const direction = c.increase ? 'increase' : 'decrease';
    const expected = (await api('/v1/adjust', {sides, layout: current.layout, variable: name, direction, controls: true})).body;
    assert(expected.controls, `the API refused the step: ${JSON.stringify(expected)}`);
    const bodies = await bodiesSent(page, '/v1/adjust', async () => {
      await page.click(`#variables tr[data-variable="${name}"] button[data-action="${direction}"]`);
      await waitForVariables(page, controlValues(expected.controls));
      await waitForFaces(page, expected.mesh.faces.length);
    });
    assertSentLayout(bodies, current.layout, '+/-');
    assert(expected.controls.variables[name].value !== c.value, `${name} did not change`);
    await checkButtons(page, expected.controls);
    await checkQualityPanel(page, expected.quality);
    const from = c.value;
    current = expected;
    return `${name}: ${from} -> ${expected.controls.variables[name].value}`;
  };
  await check(`${label}: +/- on a sub-patch variable goes through /v1/adjust with the layout`, () => step('sub-patch variable', /^part\d+\./));
  await check(`${label}: +/- on a chord count goes through /v1/adjust with the layout`, () => step('chord count', /^chord\d+$/));

  await check(`${label}: picking a decomposition alternative, then a transfer on it`, async () => {
    const alts = (await api('/v1/alternatives', {sides})).body.alternatives;
    const pressed = await page.$$eval('#alternatives .alternative', (xs) => xs.map((x) => x.getAttribute('aria-pressed') === 'true'));
    let index = -1, picked = null;
    for (let i = 0; i < alts.length && index < 0; ++i) {
      if (pressed[i] || alts[i].layout.kind !== 'decomposition') continue;
      const r = (await api('/v1/quadrangulate', {sides, layout: alts[i].layout, controls: true})).body;
      if (r.controls && r.controls.transfers.length) [index, picked] = [i, r];
    }
    assert(index >= 0, 'no decomposition alternative with a transfer: pick other sides');
    const picks = await bodiesSent(page, '/v1/batch', async () => {
      await page.click(`#alternatives .alternative[data-index="${index}"]`);
      await page.waitForSelector(`#alternatives .alternative[data-index="${index}"][aria-pressed="true"]`, {timeout: WAIT_MS});
      await waitForFaces(page, picked.mesh.faces.length);
    });
    assertSentLayout(picks.map((b) => b.requests[0]).filter((r) => r.controls), alts[index].layout, 'the pick');
    await waitForVariables(page, controlValues(picked.controls));
    await checkButtons(page, picked.controls);
    const t = picked.controls.transfers[0];
    const expected = (await api('/v1/transfer', {sides, layout: picked.layout, from: t.from, to: t.to, controls: true})).body;
    assert(expected.controls, `the API refused the transfer: ${JSON.stringify(expected)}`);
    const bodies = await bodiesSent(page, '/v1/transfer', async () => {
      await page.click(`#transfers button.transfer >> nth=0`);
      await waitForVariables(page, controlValues(expected.controls));
      await waitForFaces(page, expected.mesh.faces.length);
    });
    assertSentLayout(bodies, picked.layout, 'the transfer');
    await waitForFacePoints(page, 0, facePoints(expected, 0));
    current = expected;
    await shot(page, `1${n % 10}-${n}-sided-transfer.png`);
    return `alternative #${index}, ${t.from} -> ${t.to}`;
  });

  await check(`${label}: dragging a corner keeps the layout and shows the server's mesh`, async () => {
    const corner = page.locator('#mesh .corner[data-corner="1"]');
    const box = await corner.boundingBox();
    const svgBox = await page.locator('#mesh').boundingBox();
    assert(box && svgBox, 'corner 1 is not visible');
    const x = box.x + box.width / 2, y = box.y + box.height / 2;
    // Outwards, away from the middle of the picture, so the boundary stays simple.
    const dx = x - (svgBox.x + svgBox.width / 2), dy = y - (svgBox.y + svgBox.height / 2);
    const d = Math.hypot(dx, dy) || 1;
    const sent = [], thumbs = [];
    const onRequest = (r) => {
      const requests = r.url().endsWith('/v1/batch') ? JSON.parse(r.postData()).requests : [];
      if (requests.length && requests[0].boundary) (requests[0].controls ? sent : thumbs).push(...requests);
    };
    page.on('request', onRequest);
    await page.mouse.move(x, y);
    await page.mouse.down();
    await page.mouse.move(x + 25 * dx / d, y + 25 * dy / d, {steps: 5});
    await page.mouse.up();
    await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    assert(sent.length > 0, 'no request carried the moved corners');
    const last = sent[sent.length - 1];
    assertEqual(last.layout, current.layout, 'layout sent with the drag');
    const expected = (await api('/v1/quadrangulate', {...last, controls: true})).body;
    assert(expected.mesh, `the API refused the dragged corners: ${JSON.stringify(expected)}`);
    assertEqual(expected.mesh.faces.length, current.mesh.faces.length, 'face count after the drag');
    await waitForFaces(page, expected.mesh.faces.length);
    const middle = Math.floor(expected.mesh.faces.length / 2);
    await waitForFacePoints(page, middle, facePoints(expected, middle));
    await checkQualityPanel(page, expected.quality);
    const hash = await page.evaluate(() => location.hash);
    assert(hash.includes('corners='), `the corners are not in the URL: ${hash}`);
    // The thumbnails follow: redrawn on the dragged boundary once it is dropped.
    await page.waitForFunction(() => !document.getElementById('alternatives').hasAttribute('aria-busy'), null, {timeout: WAIT_MS});
    await page.waitForFunction(() => [...document.querySelectorAll('#alternatives svg.thumb')].every((t) => t.querySelector('path')), null, {timeout: WAIT_MS});
    page.off('request', onRequest);
    assert(thumbs.length > 0 && thumbs.every((t) => JSON.stringify(t.boundary) === JSON.stringify(last.boundary)), 'thumbnails not drawn on the dragged corners');
    current = expected;
    return `corner 1 -> ${last.boundary.corners[1].join(', ')}`;
  });

  await check(`${label}: the OBJ download is the server's OBJ for the shown layout and corners`, async () => {
    let body = null;
    const onRequest = (r) => {
      if (r.url().includes('/v1/quadrangulate?format=obj')) body = JSON.parse(r.postData());
    };
    page.on('request', onRequest);
    const [obj] = await Promise.all([page.waitForEvent('download', {timeout: WAIT_MS}), page.click('#download-obj')]);
    page.off('request', onRequest);
    const objPath = path.join(outDir, obj.suggestedFilename());
    await obj.saveAs(objPath);
    const text = readFileSync(objPath, 'utf8');
    assert(body, 'no OBJ request seen');
    assertEqual(body.layout, current.layout, 'layout of the download');
    assert(body.boundary && body.boundary.corners, 'the download lost the dragged corners');
    const r = await fetch(`${base}/v1/quadrangulate?format=obj`, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
    assertEqual(text, await r.text(), 'downloaded OBJ vs the API\'s');
    assertEqual(text.split('\n').filter((l) => l.startsWith('f ')).length, current.mesh.faces.length, 'OBJ faces');
    await page.click('#reset-corners');
    await page.waitForFunction(() => !location.hash.includes('corners='), null, {timeout: WAIT_MS});
    return `${obj.suggestedFilename()}, ${current.mesh.faces.length} faces`;
  });
}

/** The loop request inside a page batch (the edited patch: the one with controls). */
const loopEntries = (bodies) => bodies.flatMap((b) => b.requests || []).filter((r) => r.boundary && r.boundary.loop && r.controls);

/** Waits until the page shows the chosen corners `corners` and `faces` faces, nothing pending. */
async function waitForLoopAnswer(page, corners, faces) {
  await page.waitForFunction(([c, n]) => document.getElementById('status').textContent === '' &&
      document.getElementById('info-loop').dataset.corners === c &&
      document.querySelectorAll('#mesh polygon.face').length === n &&
      [...document.querySelectorAll('#mesh .loop-corner')].map((x) => x.dataset.index).join(',') === c, [corners.join(','), faces], {timeout: WAIT_MS});
}

/** World x, y of a page position on the mesh SVG (the page's own mapping, y up). */
const worldAt = (page, x, y) => page.evaluate(([px, py]) => {
  const svg = document.getElementById('mesh');
  const p = new DOMPoint(px, py).matrixTransform(svg.getScreenCTM().inverse());
  return [p.x, -p.y];
}, [x, y]);

/** Page position of a world point on the mesh SVG. */
const pageAt = (page, world) => page.evaluate(([wx, wy]) => {
  const svg = document.getElementById('mesh');
  const p = new DOMPoint(wx, -wy).matrixTransform(svg.getScreenCTM());
  return [p.x, p.y];
}, world);

/**
 * The free loop: a preset, the corners the server chose and its alternatives, a pick, a loop
 * drawn by clicks and one freehand, a dragged and a fixed point, +/- and a reload. Every
 * expectation is the API's answer to the request the page sent.
 */
async function loopChecks(page) {
  // The server under test is this tree's: it takes boundary.loop.
  const probe = await api('/v1/quadrangulate', {boundary: {loop: [[0, 0], [1, 0], [1, 1], [0, 1]]}});
  assertEqual(probe.status, 200, `boundary.loop answered (${JSON.stringify(probe.body).slice(0, 200)})`);
  let current = null;  // {body, answer}
  const expect = async (body) => {
    const {controls, ...plain} = body;
    const r = await api('/v1/quadrangulate', {...plain, controls: true});
    assertEqual(r.status, 200, `API status for the loop (${JSON.stringify(r.body).slice(0, 200)})`);
    assert(r.body.loop && Array.isArray(r.body.loop.corners), 'the answer has no loop block');
    return r.body;
  };

  await check('free loop: the octagon is sent as boundary.loop and the server\'s corners are shown', async () => {
    await openHash(page, 'sides=3,5,2,4', null);
    const bodies = await bodiesSent(page, '/v1/batch', async () => {
      await page.click('#mode-loop');
      await page.waitForSelector('#info-loop-row:not([hidden])', {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const sent = loopEntries(bodies);
    assert(sent.length >= 1, 'no loop request');
    const body = sent[sent.length - 1];
    assert(!('sides' in body), 'a loop request sent sides');
    assertEqual(body.boundary.loop.length, 32, 'loop points sent');
    const answer = await expect(body);
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    assertEqual(await page.locator('#mesh .loop-point').count(), 8, 'handles of the octagon');
    await checkQualityPanel(page, answer.quality);
    assertEqual(await page.locator('#mesh .corner').count(), 0, 'draggable side corners in loop mode');
    current = {body, answer};
    await shot(page, '30-loop-octagon.png');
    return `N = ${answer.loop.corners.length} at ${answer.loop.corners.join(',')}, sides ${answer.loop.sides.join(',')}, ` +
      `${answer.singularities.length} singularities, ${answer.loop.alternatives.length} alternatives`;
  });
  if (!current) return;

  await check('free loop: the corner alternatives are listed as the server ranks them; picking one sends its corners', async () => {
    const sets = [current.answer.loop, ...current.answer.loop.alternatives];
    await page.waitForFunction((n) => document.querySelectorAll('#alternatives .loop-alternative').length === n &&
        [...document.querySelectorAll('#alternatives svg.thumb')].every((t) => t.querySelector('path')), sets.length, {timeout: WAIT_MS});
    const listed = await page.$$eval('#alternatives .loop-alternative', (xs) => xs.map((x) => [x.dataset.corners, x.querySelector('.alt-ranking').textContent]));
    assertEqual(listed, sets.map((s) => [s.corners.join(','), `sides ${s.sides.join(', ')}`]), 'corner sets listed');
    const pressed = await page.$$eval('#alternatives .loop-alternative[aria-pressed="true"]', (xs) => xs.map((x) => Number(x.dataset.index)));
    assertEqual(pressed, [0], 'the chosen set is first and marked');
    assert(sets.length > 1, 'the server listed no alternative corner set for the octagon');
    const index = 1;
    const picks = await bodiesSent(page, '/v1/batch', async () => {
      await page.click(`#alternatives .loop-alternative[data-index="${index}"]`);
      await page.waitForSelector(`#alternatives .loop-alternative[data-index="${index}"][aria-pressed="true"]`, {timeout: WAIT_MS});
    });
    const body = loopEntries(picks).pop();
    assertEqual(body.corners, sets[index].corners, 'corners sent for the pick');
    const answer = await expect(body);
    assertEqual(answer.loop.corners, sets[index].corners, 'the server kept the picked corners');
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    await checkQualityPanel(page, answer.quality);
    assertEqual(await page.locator('#alternatives .loop-alternative').count(), sets.length, 'the list stays');
    current = {body, answer};
    await shot(page, '31-loop-alternative.png');
    return `picked N = ${sets[index].corners.length} at ${sets[index].corners.join(',')}`;
  });


  await check('free loop: a loop drawn by clicks is sent with its vertices kept', async () => {
    await page.click('#loop-draw');
    const box = await page.locator('#mesh').boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2, r = box.width * 0.3;
    // An irregular pentagon, clicked counter-clockwise on the screen.
    const clicks = [[1, 0.1], [0.3, 0.9], [-0.8, 0.6], [-0.7, -0.7], [0.4, -0.8]].map(([x, y]) => [cx + r * x, cy - r * y]);
    const world = [];
    for (const [x, y] of clicks) {
      world.push(await worldAt(page, x, y));
      await page.mouse.click(x, y);
    }
    const bodies = await bodiesSent(page, '/v1/batch', async () => {
      await page.mouse.click(clicks[0][0] + 2, clicks[0][1] + 1);  // on the first vertex: closes
      await page.waitForSelector('#mesh:not(.drawing)', {timeout: WAIT_MS});
      await page.waitForSelector('#info-loop-row:not([hidden])', {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const body = loopEntries(bodies).pop();
    assert(body, 'no loop request after closing');
    const loop = body.boundary.loop;
    assertEqual(loop.length, Number(await page.inputValue('#loop-edges')), 'loop points vs the edges asked for');
    // Every clicked vertex is a loop point, in one turning order.
    const at = world.map((w) => loop.findIndex((p) => Math.hypot(p[0] - w[0], p[1] - w[1]) < 2e-3));
    assert(at.every((i) => i >= 0), `clicked vertices missing from the loop: ${JSON.stringify(at)}`);
    const turning = at.map((i, k) => (at[(k + 1) % at.length] - i + loop.length) % loop.length);
    assertEqual(turning.reduce((a, b) => a + b, 0), loop.length, 'the clicked vertices in loop order');
    const answer = await expect(body);
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    await checkQualityPanel(page, answer.quality);
    current = {body, answer};
    await shot(page, '32-loop-clicked.png');
    return `${loop.length} points; N = ${answer.loop.corners.length} at ${answer.loop.corners.join(',')} (clicked at ${at.join(',')})`;
  });

  await check('free loop: a focused loop point moves with the arrow keys; Enter fixes it as a corner', async () => {
    const handle = page.locator('#mesh .loop-point').nth(1);
    const index = Number(await handle.getAttribute('data-index'));
    const before = current.body.boundary.loop[index];
    await handle.focus();
    const moved = loopEntries(await bodiesSent(page, '/v1/batch', async () => {
      await page.keyboard.press('ArrowRight');
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    })).pop();
    const after = moved.boundary.loop[index];
    assert(after[0] > before[0] && after[1] === before[1], `point ${index}: ${before} -> ${after}`);
    assert(await page.evaluate((i) => document.activeElement && document.activeElement.dataset.index === String(i), index), 'focus lost');
    const fixed = loopEntries(await bodiesSent(page, '/v1/batch', async () => {
      await page.keyboard.press('Enter');
      await page.waitForSelector(`#mesh .loop-point.pinned[data-index="${index}"]`, {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    })).pop();
    assertEqual(fixed.corners, [index], 'corners sent');
    const answer = await expect(fixed);
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    // Enter again frees it.
    await page.keyboard.press('Enter');
    await page.waitForSelector(`#mesh .loop-point.pinned`, {state: 'detached', timeout: WAIT_MS});
    await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    return `point ${index}: x ${before[0]} -> ${after[0]}; fixed: N = ${answer.loop.corners.length} at ${answer.loop.corners.join(',')}`;
  });

  await check('free loop: +/- on a variable sends the loop with its chosen corners and layout', async () => {
    // A trapezoid of 16 edges from the URL with its four vertices fixed as corners (N = 4):
    // sides 6, 3, 4, 3, a pattern with free variables.
    const bodies0 = await bodiesSent(page, '/v1/batch', async () => {
      await openHash(page, 'loop=polygon&edges=16&points=0,0;4,0;3,2;0,2&pins=0,1,2,3&n=4', null);
      await page.waitForSelector('#info-loop-row:not([hidden])', {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const body0 = loopEntries(bodies0).pop();
    const {at} = subdividePolygon([[0, 0], [4, 0], [3, 2], [0, 2]], 16);
    assertEqual([body0.corners, body0.num_sides], [at, 4], 'fixed corners and N from the URL');
    current = {body: body0, answer: await expect(body0)};
    await waitForLoopAnswer(page, current.answer.loop.corners, current.answer.mesh.faces.length);
    const controls = current.answer.controls;
    const entry = Object.entries(controls.variables).find(([, c]) => c.increase || c.decrease);
    assert(entry, 'no variable can move on this layout');
    const [name, c] = entry;
    const direction = c.increase ? 'increase' : 'decrease';
    const bodies = await bodiesSent(page, '/v1/adjust', async () => {
      await page.click(`#variables tr[data-variable="${name}"] button[data-action="${direction}"]`);
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    assertEqual(bodies.length, 1, 'adjust requests');
    const body = bodies[0];
    assertEqual(body.boundary.loop, current.body.boundary.loop, 'loop sent with the step');
    assertEqual(body.corners, current.answer.loop.corners, 'corners sent with the step');
    assertEqual(body.layout, current.answer.layout, 'layout sent with the step');
    assert(!('sides' in body), 'sides sent with a loop');
    const expected = await api('/v1/adjust', body);
    assertEqual(expected.status, 200, `API status (${JSON.stringify(expected.body).slice(0, 200)})`);
    // A pattern's values are its layout's (its controls say only what can move).
    await waitForVariables(page, sortedKeys(expected.body.layout.variables));
    await waitForFaces(page, expected.body.mesh.faces.length);
    await checkQualityPanel(page, expected.body.quality);
    // Back to any N for the loops below.
    await page.selectOption('#loop-n', '');
    await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    // The corner sets listed follow: the new choice first, and marked.
    await page.waitForFunction(() => {
      const first = document.querySelector('#alternatives .loop-alternative[data-index="0"]');
      return first && first.dataset.corners === document.getElementById('info-loop').dataset.corners && first.getAttribute('aria-pressed') === 'true';
    }, null, {timeout: WAIT_MS});
    return `N = ${current.answer.loop.corners.length}, sides ${current.answer.loop.sides.join(',')}: ${name} ${current.answer.layout.variables[name]} -> ${expected.body.layout.variables[name]}`;
  });

  await check('free loop: the OBJ download sends the loop with the shown corners and layout', async () => {
    let body = null;
    const onRequest = (r) => {
      if (r.url().includes('/v1/quadrangulate?format=obj')) body = JSON.parse(r.postData());
    };
    page.on('request', onRequest);
    const [obj] = await Promise.all([page.waitForEvent('download', {timeout: WAIT_MS}), page.click('#download-obj')]);
    page.off('request', onRequest);
    const file = path.join(outDir, `loop-${obj.suggestedFilename()}`);
    await obj.saveAs(file);
    assert(body && body.boundary && body.boundary.loop, 'the download did not send the loop');
    const shown = (await page.getAttribute('#info-loop', 'data-corners')).split(',').map(Number);
    assertEqual(body.corners, shown, 'corners of the download vs the corners shown');
    assert(body.layout && !('sides' in body), `layout ${JSON.stringify(body.layout)}, sides ${body.sides}`);
    const r = await fetch(`${base}/v1/quadrangulate?format=obj`, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
    const text = readFileSync(file, 'utf8');
    assertEqual(text, await r.text(), 'downloaded OBJ vs the API\'s');
    const faces = await page.locator('#mesh polygon.face').count();
    assertEqual(text.split('\n').filter((l) => l.startsWith('f ')).length, faces, 'OBJ faces vs the faces shown');
    await shot(page, '35-loop-trapezoid-pins.png');
    return `${faces} faces, layout ${body.layout.kind} ${body.layout.id ?? ''}`;
  });

  await check('free loop: dragging a loop point sends it moved and shows the server\'s new choice', async () => {
    const handle = page.locator('#mesh .loop-point').nth(2);
    const b = await handle.boundingBox();
    const x = b.x + b.width / 2, y = b.y + b.height / 2;
    const index = Number(await handle.getAttribute('data-index'));
    const bodies = await bodiesSent(page, '/v1/batch', async () => {
      await page.mouse.move(x, y);
      await page.mouse.down();
      await page.mouse.move(x - 30, y - 20, {steps: 4});
      await page.mouse.up();
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const body = loopEntries(bodies).pop();
    const moved = await worldAt(page, x - 30, y - 20);
    const p = body.boundary.loop[index];
    assert(Math.hypot(p[0] - moved[0], p[1] - moved[1]) < 2e-3, `point ${index} sent at ${p}, dropped at ${moved}`);
    const answer = await expect(body);
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    current = {body, answer};
    return `point ${index} -> ${p.slice(0, 2).join(', ')}; N = ${answer.loop.corners.length}`;
  });


  await check('free loop: a freehand stroke is closed and resampled evenly', async () => {
    await page.click('#loop-draw');
    const box = await page.locator('#mesh').boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2, r = box.width * 0.28;
    const bodies = await bodiesSent(page, '/v1/batch', async () => {
      await page.mouse.move(cx + r * 1.18, cy);
      await page.mouse.down();
      // A rounded triangle, roughly, as a hand draws it (from where the outline starts).
      for (let k = 1; k <= 60; ++k) {
        const a = (2 * Math.PI * k) / 60;
        const rr = r * (1 + 0.18 * Math.cos(3 * a));
        await page.mouse.move(cx + rr * Math.cos(a), cy - rr * Math.sin(a));
      }
      await page.mouse.up();
      await page.waitForSelector('#info-loop-row:not([hidden])', {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const body = loopEntries(bodies).pop();
    const loop = body.boundary.loop;
    assertEqual(loop.length, Number(await page.inputValue('#loop-edges')), 'loop points');
    const lengths = loop.map((p, i) => Math.hypot(loop[(i + 1) % loop.length][0] - p[0], loop[(i + 1) % loop.length][1] - p[1]));
    const ratio = Math.max(...lengths) / Math.min(...lengths);
    assert(ratio < 1.6, `uneven spacing: longest / shortest edge ${ratio.toFixed(2)}`);
    const answer = await expect(body);
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    await checkQualityPanel(page, answer.quality);
    current = {body, answer};
    await shot(page, '34-loop-freehand.png');
    return `${loop.length} points (edge ratio ${ratio.toFixed(2)}); N = ${answer.loop.corners.length}, sides ${answer.loop.sides.join(',')}`;
  });

  await check('free loop: dragging a point of a freehand loop moves that point alone', async () => {
    const handle = page.locator('#mesh .loop-point').nth(3);
    const index = Number(await handle.getAttribute('data-index'));
    const b = await handle.boundingBox();
    const x = b.x + b.width / 2, y = b.y + b.height / 2;
    const bodies = await bodiesSent(page, '/v1/batch', async () => {
      await page.mouse.move(x, y);
      await page.mouse.down();
      await page.mouse.move(x + 12, y + 9, {steps: 3});
      await page.mouse.up();
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const body = loopEntries(bodies).pop();
    const before = current.body.boundary.loop, after = body.boundary.loop;
    assertEqual(after.length, before.length, 'loop points');
    const moved = after.map((p, i) => i).filter((i) => JSON.stringify(after[i]) !== JSON.stringify(before[i]));
    assertEqual(moved, [index], 'points that moved');
    const answer = await expect(body);
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    current = {body, answer};
    return `point ${index} -> ${after[index].slice(0, 2).join(', ')}; N = ${answer.loop.corners.length}`;
  });

  await check('free loop: clicking a point fixes it as a corner, sent as corners', async () => {
    // A point the server did not choose.
    const handles = await page.$$eval('#mesh .loop-point', (xs) => xs.map((x) => Number(x.dataset.index)));
    const free = handles.find((i) => !current.answer.loop.corners.includes(i));
    assert(free !== undefined, 'every handle is a corner already');
    const bodies = await bodiesSent(page, '/v1/batch', async () => {
      await page.click(`#mesh .loop-point[data-index="${free}"]`);
      await page.waitForSelector(`#mesh .loop-point.pinned[data-index="${free}"]`, {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const body = loopEntries(bodies).pop();
    assertEqual(body.corners, [free], 'corners sent');
    const loopLength = body.boundary.loop.length;
    assertEqual(body.num_sides, Array.from({length: Math.min(16, loopLength) - 1}, (_, k) => k + 2), 'num_sides sent with one fixed corner (any N)');
    assertEqual(body.boundary.loop, current.body.boundary.loop, 'the loop did not move');
    const answer = await expect(body);
    assert(answer.loop.corners.includes(free), `the server's corners ${answer.loop.corners} leave out the fixed ${free}`);
    await waitForLoopAnswer(page, answer.loop.corners, answer.mesh.faces.length);
    current = {body, answer};
    await shot(page, '33-loop-fixed-corner.png');
    return `fixed ${free}: N = ${answer.loop.corners.length} at ${answer.loop.corners.join(',')}`;
  });

  await check('free loop: the loop is kept in the URL and comes back on a reload', async () => {
    const hash = await page.evaluate(() => location.hash);
    assert(hash.includes('loop=smooth'), `hash ${hash.slice(0, 80)}`);
    const bodies = await bodiesSent(page, '/v1/batch', async () => {
      await page.reload({waitUntil: 'load'});
      await page.waitForSelector('#info-loop-row:not([hidden])', {timeout: WAIT_MS});
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
    });
    const body = loopEntries(bodies).pop();
    assertEqual(body.boundary.loop, current.body.boundary.loop, 'loop after the reload');
    await waitForLoopAnswer(page, current.answer.loop.corners, current.answer.mesh.faces.length);
    assert(await page.isChecked('#mode-loop'), 'loop mode after the reload');
  });

  await check('free loop: back to sides mode draws the side inputs\' patch', async () => {
    await page.click('#mode-sides');
    const sides = await page.$$eval('#side-inputs input', (xs) => xs.map((x) => Number(x.value)));
    const expected = (await api('/v1/quadrangulate', {sides})).body;
    await waitForFaces(page, expected.mesh.faces.length);
    assertEqual(await page.locator('#mesh .loop-point').count(), 0, 'loop handles in sides mode');
    assertEqual(await page.locator('#mesh .corner').count(), sides.length, 'draggable corners');
  });
}

// ---------- the run ----------

// The page's suggestion module on its own (no browser needed).
function suggestionChecks() {
  const distance = (a, b) => a.reduce((d, v, i) => d + Math.abs(v - b[i]), 0);
  const cases = [
    {sides: [3, 5, 2, 5], distance: 1},
    {sides: [1, 1], distance: 2, includes: [2, 2]},
    {sides: [0, 4], distance: 2, includes: [2, 4]},
    {sides: [2, 2, 2, 2, 2, 1], distance: 1},
  ];
  for (const c of cases) {
    const found = nearestValidSides(c.sides, c.sides.length + 2);
    const name = `suggestions for ${c.sides.join(',')} are valid and ${c.distance} edit(s) away`;
    try {
      assert(found.length > 0, 'none found');
      for (const f of found) {
        assert(meetsInputRules(f.sides), `${f.sides} breaks the input rules`);
        assertEqual(distance(f.sides, c.sides), c.distance, `distance of ${f.sides}`);
        assert(f.description.length > 0, 'no description');
      }
      if (c.includes) assert(found.some((f) => JSON.stringify(f.sides) === JSON.stringify(c.includes)), `${c.includes} missing`);
      record(name, true, found.map((f) => f.sides.join(',')).join(' | '));
    } catch (e) {
      record(name, false, e.message);
    }
  }
  record('already valid sides meet the input rules', meetsInputRules([3, 5, 2, 4]) && !meetsInputRules([3, 5, 2, 5]) &&
      !meetsInputRules([1, 1]) && !meetsInputRules([0, 4]) && !meetsInputRules([2.5, 1.5]));
}

async function run() {
  const server = await startServer(serverBinary, webDir);
  base = server.base;
  const browser = await launchBrowser();
  const context = browser.context;
  try {
    const page = context.pages()[0] || await context.newPage();
    if (JITTER_MS > 0) {
      // Stress mode: every API answer is held back by a random delay, so answers overtake
      // each other and edits land while requests are in flight.
      await page.route('**/v1/**', async (route) => {
        await new Promise((r) => setTimeout(r, Math.random() * JITTER_MS));
        await route.continue();
      });
    }
    const {consoleErrors, badResponses} = watchPage(page);

    await check('page loads at / and draws the default patch', async () => {
      const response = await page.goto(`${base}/`, {waitUntil: 'load'});
      assertEqual(response.status(), 200, 'status of GET /');
      assertEqual(await page.title(), 'quadpatch editor', 'title');
      await page.waitForSelector('#side-inputs input', {timeout: WAIT_MS});
      const sides = await page.$$eval('#side-inputs input', (xs) => xs.map((x) => Number(x.value)));
      const expected = await api('/v1/quadrangulate', {sides});
      await waitForFaces(page, expected.body.mesh.faces.length);
      await shot(page, '01-loaded.png');
      return `sides ${sides.join(',')}, ${expected.body.mesh.faces.length} faces`;
    });

    await check('the side-count range is the one the server accepts', async () => {
      await page.waitForSelector('#side-count[data-range]', {state: 'attached', timeout: WAIT_MS});
      const max = Number(await page.getAttribute('#side-count', 'max'));
      const min = Number(await page.getAttribute('#side-count', 'min'));
      assertEqual(min, 2, 'min sides');
      assertEqual((await api('/v1/quadrangulate', {sides: new Array(max).fill(2)})).status, 200, `API status for ${max} sides`);
      const over = await api('/v1/quadrangulate', {sides: new Array(max + 1).fill(2)});
      assertEqual(over.body.error && over.body.error.code, 'unsupported_sides', `API code for ${max + 1} sides`);
      await page.fill('#side-count', String(max + 1));
      await page.dispatchEvent('#side-count', 'change');
      assertEqual(await page.inputValue('#side-count'), String(max), 'side count clamped');
      assertEqual(await page.locator('#side-inputs input').count(), max, 'side inputs after clamping');
      return `${min} to ${max}`;
    });

    const sides = [8, 6, 4, 10, 2];
    let current = null;
    await check('entering sides draws the mesh the API answers', async () => {
      await setSides(page, sides);
      current = (await api('/v1/quadrangulate', {sides})).body;
      assert(current.mesh, 'the API gave no mesh');
      await waitForFaces(page, current.mesh.faces.length);
      assertEqual(await faceCount(page), current.mesh.faces.length, 'drawn faces');
      assertEqual(await page.locator('#mesh .corner').count(), sides.length, 'drawn corners');
      assertEqual(await page.locator('#mesh .singularity').count(), current.singularities.length, 'drawn irregular vertices');
      const fills = await page.$$eval('#mesh .singularity', (xs) => xs.map((x) => [Number(x.dataset.valence), x.getAttribute('fill')]));
      for (const [valence, fill] of fills) {
        if (valence === 3) assertEqual(fill, '#2f6fdf', 'valence 3 colour');
        if (valence === 5) assertEqual(fill, '#f2c400', 'valence 5 colour');
      }
      assertEqual(await page.textContent('#info-faces'), String(current.mesh.faces.length), 'shown face count');
      assert((await page.textContent('#info-pattern')).startsWith(current.pattern.key), 'shown pattern key');
      assertEqual(await page.textContent('#info-permutation').then((t) => parseInt(t, 10)), current.pattern.permutation, 'shown permutation');
      assertEqual(await readVariables(page), current.pattern.variables, 'shown variables');
      assert((await page.textContent('#info-irregular')).startsWith(String(current.singularities.length)), 'shown irregular count');
      await shot(page, '02-sides-8-6-4-10-2.png');
      return `${current.pattern.key} perm ${current.pattern.permutation}, ${current.mesh.faces.length} faces`;
    });

    await check('the alternatives list matches /v1/alternatives and picking one switches to it', async () => {
      const alts = (await api('/v1/alternatives', {sides})).body.alternatives;
      await page.waitForFunction((n) => document.querySelectorAll('#alternatives .alternative').length === n, alts.length, {timeout: WAIT_MS});
      await page.waitForFunction(() => [...document.querySelectorAll('#alternatives svg.thumb')].some((s) => s.querySelector('path')), null, {timeout: WAIT_MS});
      const pressed = await page.$$eval('#alternatives .alternative', (xs) => xs.map((x) => x.getAttribute('aria-pressed')));
      const index = pressed.findIndex((p) => p !== 'true');
      assert(index >= 0, `no other alternative to pick among ${alts.length}`);
      const alt = alts[index];
      await page.click(`#alternatives .alternative[data-index="${index}"]`);
      await page.waitForSelector(`#alternatives .alternative[data-index="${index}"][aria-pressed="true"]`, {timeout: WAIT_MS});
      const expected = (await api('/v1/quadrangulate', {sides, layout: alt.layout})).body;
      await waitForFaces(page, expected.mesh.faces.length);
      assertEqual(alt.faces, expected.mesh.faces.length, 'alternative face count vs its mesh');
      assertEqual(await readVariables(page), alt.variables, 'shown variables');
      assert((await page.textContent('#info-pattern')).startsWith(alt.key), 'shown pattern key');
      current = expected;
      await shot(page, '03-alternative.png');
      return `picked #${index}: ${alt.key} perm ${alt.permutation}`;
    });

    await check('+ on a variable calls /v1/adjust and shows the new variables', async () => {
      const buttons = await page.$$('#variables button[data-action="increase"]:not([disabled])');
      assert(buttons.length > 0, 'no enabled + button');
      const name = await buttons[0].evaluate((b) => b.closest('tr').dataset.variable);
      const before = await readVariables(page);
      const expected = (await api('/v1/adjust', {sides, layout: current.layout, variable: name, direction: 'increase'})).body;
      assert(expected.pattern, `the API refused the adjustment: ${JSON.stringify(expected)}`);
      await buttons[0].click();
      await page.waitForFunction((want) => {
        const rows = [...document.querySelectorAll('#variables tr')];
        const got = Object.fromEntries(rows.map((r) => [r.dataset.variable, Number(r.querySelector('td.value').textContent)]));
        return JSON.stringify(got) === want;
      }, JSON.stringify(expected.pattern.variables), {timeout: WAIT_MS});
      await waitForFaces(page, expected.mesh.faces.length);
      assert(JSON.stringify(before) !== JSON.stringify(expected.pattern.variables), 'the variables did not change');
      // Controls follow the server: every disabled button is one the server says is infeasible.
      const controls = (await api('/v1/quadrangulate', {sides, layout: expected.layout, controls: true})).body.controls;
      const states = await page.$$eval('#variables button', (xs) => xs.map((b) => [b.closest('tr').dataset.variable, b.dataset.action, !b.disabled]));
      for (const [v, action, enabled] of states) assertEqual(enabled, controls.variables[v][action], `${action} ${v} enabled`);
      current = expected;
      await shot(page, '04-adjusted.png');
      return `${name}: ${before[name]} -> ${expected.pattern.variables[name]}`;
    });

    await check('a transfer button moves singularities through /v1/transfer', async () => {
      const buttons = await page.$$('#transfers button.transfer');
      if (!buttons.length) {
        const controls = (await api('/v1/quadrangulate', {sides, layout: current.layout, controls: true})).body.controls;
        assertEqual(controls.transfers.length, 0, 'transfers the API offers but the page does not');
        return 'this layout has no transfers (the API agrees)';
      }
      const [from, to] = (await buttons[0].textContent()).split(' → ');
      const expected = (await api('/v1/transfer', {sides, layout: current.layout, from, to})).body;
      assert(expected.pattern, `the API refused the transfer: ${JSON.stringify(expected)}`);
      await buttons[0].click();
      await page.waitForFunction((want) => {
        const rows = [...document.querySelectorAll('#variables tr')];
        return JSON.stringify(Object.fromEntries(rows.map((r) => [r.dataset.variable, Number(r.querySelector('td.value').textContent)]))) === want;
      }, JSON.stringify(expected.pattern.variables), {timeout: WAIT_MS});
      current = expected;
      return `${from} -> ${to}`;
    });

    await check('dragging a corner moves it and the server re-smooths the mesh', async () => {
      const corner = page.locator('#mesh .corner[data-corner="0"]');
      const box = await corner.boundingBox();
      assert(box, 'corner 0 is not visible');
      const x = box.x + box.width / 2, y = box.y + box.height / 2;
      const before = await corner.evaluate((c) => [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))]);
      const faces = await faceCount(page);
      // Every re-smoothing request of the drag; the last one is what the page finally shows.
      const sentBodies = [];
      const onRequest = (r) => {
        const entry = r.url().endsWith('/v1/batch') ? JSON.parse(r.postData()).requests[0] : null;
        if (entry && entry.boundary && entry.controls) sentBodies.push(entry);  // the edit, not a thumbnail
      };
      page.on('request', onRequest);
      await page.mouse.move(x, y);
      await page.mouse.down();
      await page.mouse.move(x + 30, y - 20, {steps: 6});
      await page.mouse.move(x + 60, y - 40, {steps: 6});
      await page.mouse.up();
      await page.waitForFunction(() => document.getElementById('status').textContent === '', null, {timeout: WAIT_MS});
      page.off('request', onRequest);
      assert(sentBodies.length > 0, 'no request carried the moved corners');
      const sent = sentBodies[sentBodies.length - 1];
      const after = await page.locator('#mesh .corner[data-corner="0"]').evaluate((c) => [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))]);
      assert(Math.hypot(after[0] - before[0], after[1] - before[1]) > 1e-3, `corner 0 did not move (${before} -> ${after})`);
      assertEqual(await faceCount(page), faces, 'face count after the drag');
      // The redrawn mesh is the server's answer for the sent corners.
      assert(sent.layout, 'the drag did not send the layout');
      const expected = (await api('/v1/quadrangulate', {...sent, controls: false})).body;
      const c0 = expected.mesh.vertices[expected.mesh.corners[0]];
      assert(Math.abs(c0[0] - after[0]) < 1e-3 && Math.abs(-c0[1] - after[1]) < 1e-3, `drawn corner ${after} vs API ${c0}`);
      const middle = Math.floor(expected.mesh.faces.length / 2);
      const interior = await page.getAttribute(`#mesh polygon.face[data-face="${middle}"]`, 'points');
      const f = expected.mesh.faces[middle];
      const v = expected.mesh.vertices[f[0]];
      const drawn = interior.split(' ')[0].split(',').map(Number);
      assert(Math.abs(drawn[0] - v[0]) < 1e-3 && Math.abs(drawn[1] + v[1]) < 1e-3, 'an interior face is not where the API puts it');
      assert(!(await page.isDisabled('#reset-corners')), 'reset corners stays disabled');
      await shot(page, '05-corner-dragged.png');
      return `corner 0 moved to ${c0.map((t) => t.toFixed(3)).join(', ')}`;
    });

    await check('the keyboard edits sides and moves corners', async () => {
      await page.click('#reset-corners');
      await page.focus('#side-inputs input[data-side="4"]');
      await page.keyboard.press('ArrowUp');
      await page.keyboard.press('ArrowUp');
      const next = [8, 6, 4, 10, 4];
      const expected = (await api('/v1/quadrangulate', {sides: next})).body;
      await waitForFaces(page, expected.mesh.faces.length);
      assertEqual(await page.textContent('#info-faces'), String(expected.mesh.faces.length), 'faces after ArrowUp twice');
      const corner = page.locator('#mesh .corner[data-corner="1"]');
      const before = Number(await corner.getAttribute('cx'));
      await corner.focus();
      await page.keyboard.press('ArrowRight');
      await page.waitForFunction((b) => {
        const c = document.querySelector('#mesh .corner[data-corner="1"]');
        return c && Math.abs(Number(c.getAttribute('cx')) - b) > 1e-6 && document.getElementById('status').textContent === '';
      }, before, {timeout: WAIT_MS});
      const focused = await page.evaluate(() => document.activeElement && document.activeElement.dataset.corner);
      assertEqual(focused, '1', 'focus stays on the moved corner');
      await page.click('#reset-corners');
      await waitForFaces(page, expected.mesh.faces.length);
    });

    await check('downloads give the OBJ and SVG of the current mesh', async () => {
      const faces = await faceCount(page);
      const [obj] = await Promise.all([page.waitForEvent('download', {timeout: WAIT_MS}), page.click('#download-obj')]);
      const objPath = path.join(outDir, obj.suggestedFilename());
      await obj.saveAs(objPath);
      const objText = readFileSync(objPath, 'utf8');
      assertEqual(objText.split('\n').filter((l) => l.startsWith('f ')).length, faces, 'OBJ faces');
      const [svg] = await Promise.all([page.waitForEvent('download', {timeout: WAIT_MS}), page.click('#download-svg')]);
      const svgPath = path.join(outDir, svg.suggestedFilename());
      await svg.saveAs(svgPath);
      const svgText = readFileSync(svgPath, 'utf8');
      assert(svgText.startsWith('<svg'), 'the SVG file is not SVG');
      assertEqual((svgText.match(/<polygon/g) || []).length, faces, 'SVG faces');
      return `${obj.suggestedFilename()}, ${svg.suggestedFilename()}`;
    });

    // ---------- decomposed patches (N > 6), quality marks, options in the URL ----------

    await decomposedPatchChecks(page, [6, 2, 4, 4, 2, 6, 4, 2]);
    await decomposedPatchChecks(page, [3, 5, 2, 4, 3, 3, 2, 4, 5, 3, 2]);
    await loopChecks(page);

    await check('a non-convex 8-sided boundary from the URL: alternatives ranked on it, quality and fold marks as the server says', async () => {
      const sides = [4, 2, 3, 1, 3, 2, 4, 1];
      const corners = [[0, 0, 0], [3, 0, 0], [3, 1, 0], [1, 1, 0], [1, 2, 0], [3, 2, 0], [3, 3, 0], [0, 3, 0]];
      const smooth = (await api('/v1/quadrangulate', {sides, boundary: {corners}, alternatives: true})).body;
      const plain = (await api('/v1/alternatives', {sides})).body.alternatives;
      const ranking = (alts) => alts.map((a) => `max valence ${a.max_valence} · ${a.irregular_vertices} irregular · ${a.faces} faces`);
      // Ranked on the C: the first alternatives carry quality measured on it (the plain list,
      // without a boundary, has the same valence ranking here).
      assertEqual(ranking(smooth.alternatives).length, ranking(plain).length, 'alternatives on the C and without a boundary');
      assert(smooth.alternatives[0].quality && smooth.alternatives[0].quality.min_scaled_jacobian === smooth.quality.min_scaled_jacobian,
          `the first alternative is not the shown layout measured on the C (${JSON.stringify(smooth.alternatives[0].quality)})`);
      await openHash(page, `sides=${sides.join(',')}&corners=${corners.map((c) => c.join(',')).join(';')}`, smooth.mesh.faces.length);
      await checkQualityPanel(page, smooth.quality);
      await page.waitForFunction((want) => JSON.stringify([...document.querySelectorAll('#alternatives .alt-ranking')].map((x) => x.textContent)) === want,
          JSON.stringify(ranking(smooth.alternatives)), {timeout: WAIT_MS});
      const pressed = await page.$$eval('#alternatives .alternative[aria-pressed="true"]', (xs) => xs.map((x) => Number(x.dataset.index)));
      assertEqual(pressed, [0], 'the shown layout is the first of the list ranked on this boundary');
      // The paper's positions fold here: folds, non-convex and other poor quads marked apart.
      // (A geometry change keeps the layout shown.)
      const laplacian = (await api('/v1/quadrangulate', {sides, boundary: {corners}, geometry: 'laplacian', layout: smooth.layout})).body;
      const q = laplacian.quality;
      assert(q.inverted_quads > 0, `the C does not fold with the Laplacian (${JSON.stringify(q)}): pick another boundary`);
      await page.selectOption('#choice-geometry', 'laplacian');
      await page.waitForFunction((k) => document.querySelectorAll('#mesh polygon.face[data-quality="inverted"]').length === k, q.inverted_quads, {timeout: WAIT_MS});
      await waitForFacePoints(page, 0, facePoints(laplacian, 0));
      await checkQualityPanel(page, q);
      const marks = await readMarks(page);
      assertEqual(Object.keys(marks).map(Number).sort((a, b) => a - b), q.poor_faces.slice().sort((a, b) => a - b), 'marked faces vs quality.poor_faces');
      const kinds = countKinds(marks);
      assertEqual(kinds.inverted, q.inverted_quads, 'faces marked as folds vs quality.inverted_quads');
      assertEqual(kinds.nonconvex, q.forced_nonconvex_quads, 'faces marked non-convex vs quality.forced_nonconvex_quads');
      for (const swatch of ['poor', 'inverted', 'nonconvex']) {
        assert(await page.locator(`.legend .swatch.${swatch}`).isVisible(), `no ${swatch} entry in the legend`);
      }
      // The marks are told apart in the picture, not only in the DOM.
      const fills = await page.$$eval('#mesh polygon.face[data-quality]', (xs) => [...new Set(xs.map((x) => `${x.dataset.quality}:${getComputedStyle(x).fill}`))]);
      const byKind = Object.fromEntries(fills.map((f) => f.split(':')));
      assert(new Set(Object.values(byKind)).size === Object.keys(byKind).length, `marks share a fill: ${fills}`);
      await shot(page, '20-c-shape-laplacian-marks.png');
      return `smooth: min SJ ${smooth.quality.min_scaled_jacobian.toFixed(3)}, ${smooth.quality.inverted_quads} folds; ` +
        `Laplacian: ${q.poor_quads} poor (${kinds.poor} poor, ${kinds.nonconvex} non-convex, ${kinds.inverted} folds)`;
    });

    await check('the arrow: a non-convex quad at its reflex corner (smooth) and folds (Laplacian) are marked apart', async () => {
      const sides = [4, 4, 4, 4, 4];
      const corners = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [1, 0.6, 0], [0, 2, 0]];
      const smooth = (await api('/v1/quadrangulate', {sides, boundary: {corners}})).body;
      const laplacian = (await api('/v1/quadrangulate', {sides, boundary: {corners}, geometry: 'laplacian', layout: smooth.layout})).body;
      assert(smooth.quality.forced_nonconvex_quads > 0 && laplacian.quality.inverted_quads > 0, 'the arrow no longer shows both kinds');
      await openHash(page, `sides=${sides.join(',')}&corners=${corners.map((c) => c.join(',')).join(';')}`, smooth.mesh.faces.length);
      await checkQualityPanel(page, smooth.quality);
      let kinds = countKinds(await readMarks(page));
      assertEqual(kinds.nonconvex, smooth.quality.forced_nonconvex_quads, 'non-convex marks (smooth)');
      assertEqual(kinds.inverted, smooth.quality.inverted_quads, 'fold marks (smooth)');
      await page.selectOption('#choice-geometry', 'laplacian');
      await page.waitForFunction((n) => document.querySelectorAll('#mesh polygon.face[data-quality="inverted"]').length === n,
          laplacian.quality.inverted_quads, {timeout: WAIT_MS});
      await checkQualityPanel(page, laplacian.quality);
      kinds = countKinds(await readMarks(page));
      assertEqual(kinds.inverted, laplacian.quality.inverted_quads, 'fold marks (Laplacian)');
      assert((await page.evaluate(() => location.hash)).includes('geometry=laplacian'), 'geometry not in the URL');
      await shot(page, '21-arrow-laplacian-folds.png');
      return `smooth: ${smooth.quality.forced_nonconvex_quads} non-convex; Laplacian: ${laplacian.quality.inverted_quads} folds`;
    });

    await check('prefer and geometry are sent, kept in the URL and survive a reload', async () => {
      const sides = [2, 4, 10, 2, 4];
      const paper = (await api('/v1/quadrangulate', {sides})).body;
      const chosen = (await api('/v1/quadrangulate', {sides, prefer: 'fewest_singularities', geometry: 'laplacian'})).body;
      const smooth = (await api('/v1/quadrangulate', {sides, prefer: 'fewest_singularities'})).body;
      assert(paper.pattern.key !== chosen.pattern.key, `prefer changes nothing for ${sides} (${paper.pattern.key})`);
      await openHash(page, `sides=${sides.join(',')}`, paper.mesh.faces.length);
      assert((await page.textContent('#info-pattern')).startsWith(paper.pattern.key), 'default pattern');
      await page.selectOption('#choice-prefer', 'fewest_singularities');
      await page.selectOption('#choice-geometry', 'laplacian');
      const drawnIs = async (result) => {
        await waitForFaces(page, result.mesh.faces.length);
        await waitForFacePoints(page, 0, facePoints(result, 0));
      };
      const moved = facePoints(chosen, 0).some((p, j) => Math.hypot(p[0] - facePoints(smooth, 0)[j][0], p[1] - facePoints(smooth, 0)[j][1]) > 1e-3);
      assert(moved, 'the geometries place face 0 alike');
      await drawnIs(chosen);
      const hash = await page.evaluate(() => location.hash);
      assert(hash.includes('prefer=fewest_singularities') && hash.includes('geometry=laplacian'), `hash ${hash}`);
      await page.reload({waitUntil: 'load'});
      await drawnIs(chosen);
      assertEqual(await page.inputValue('#choice-prefer'), 'fewest_singularities', 'prefer after the reload');
      assertEqual(await page.inputValue('#choice-geometry'), 'laplacian', 'geometry after the reload');
      assert((await page.textContent('#info-pattern')).startsWith(chosen.pattern.key), 'pattern after the reload');
      return `${hash}: ${chosen.pattern.key}, ${chosen.mesh.faces.length} faces`;
    });

    await check('an odd total with odd = triangle draws the server\'s triangle', async () => {
      const sides = [8, 6, 4, 10, 3];
      const expected = (await api('/v1/quadrangulate', {sides, odd: 'triangle'})).body;
      assert(expected.triangles && expected.triangles.length === 1, `the API gave no triangle: ${JSON.stringify(expected).slice(0, 200)}`);
      await openHash(page, `sides=${sides.join(',')}`, null);
      await page.waitForSelector('#error:not([hidden])', {timeout: WAIT_MS});
      assertEqual(await page.textContent('#error-code'), 'odd_total', 'error before choosing triangle');
      await page.selectOption('#choice-odd', 'triangle');
      await waitForFaces(page, expected.mesh.faces.length);
      const drawn = await page.$$eval('#mesh polygon.face.triangle', (xs) => xs.map((x) => [Number(x.dataset.face), x.getAttribute('points').split(' ').length]));
      assertEqual(drawn, expected.triangles.map((t) => [t, 3]), 'drawn triangles (face id, corners)');
      assertEqual(await page.getAttribute('#q-triangles', 'data-value'), String(expected.quality.triangles), 'shown triangle count');
      await checkQualityPanel(page, expected.quality);
      assert((await page.evaluate(() => location.hash)).includes('odd=triangle'), 'odd not in the URL');
      await shot(page, '22-odd-triangle.png');
      return `face ${expected.triangles[0]} of ${expected.mesh.faces.length}`;
    });

    // Back to the defaults for the checks below (no options in the URL).
    await openHash(page, 'sides=8,6,4,10,4', (await api('/v1/quadrangulate', {sides: [8, 6, 4, 10, 4]})).body.mesh.faces.length);

    await check('an odd total shows the server message inline with valid suggestions', async () => {
      const odd = [8, 6, 4, 10, 3];
      const expected = await api('/v1/quadrangulate', {sides: odd});
      assertEqual(expected.status, 422, 'API status for an odd total');
      await page.fill('#side-inputs input[data-side="4"]', '3');
      await page.waitForSelector('#error:not([hidden])', {timeout: WAIT_MS});
      assertEqual(await page.textContent('#error-code'), 'odd_total', 'shown error code');
      assertEqual(await page.textContent('#error-text'), expected.body.error.message, 'shown message');
      await page.waitForSelector('#suggestions:not([hidden]) .suggestion', {timeout: WAIT_MS});
      const suggested = await page.$$eval('.suggestion strong', (xs) => xs.map((x) => x.textContent.split(', ').map(Number)));
      assert(suggested.length > 0, 'no suggestion');
      for (const s of suggested) {
        assertEqual(s.reduce((a, b) => a + b, 0) % 2, 0, `parity of suggestion ${s}`);
        assertEqual(s.reduce((d, v, i) => d + Math.abs(v - odd[i]), 0), 1, `distance of suggestion ${s}`);
        assertEqual((await api('/v1/quadrangulate', {sides: s})).status, 200, `API status of suggestion ${s}`);
      }
      assert(await page.locator('#mesh').evaluate((m) => m.classList.contains('stale')), 'the old mesh is not marked stale');
      assert(await page.isDisabled('#download-obj'), 'downloads stay enabled on an error');
      await shot(page, '06-odd-total-error.png');
      await page.click('.suggestion');
      await page.waitForSelector('#error[hidden]', {state: 'attached', timeout: WAIT_MS});
      const fixed = (await api('/v1/quadrangulate', {sides: suggested[0]})).body;
      await waitForFaces(page, fixed.mesh.faces.length);
      return `suggested ${suggested.map((s) => s.join(',')).join(' | ')}`;
    });

    await check('too few edges shows the server message and suggests valid patches', async () => {
      await setSides(page, [1, 1]);
      const expected = await api('/v1/quadrangulate', {sides: [1, 1]});
      await page.waitForFunction((m) => document.getElementById('error-text').textContent === m && !document.getElementById('error').hidden,
          expected.body.error.message, {timeout: WAIT_MS});
      assertEqual(await page.textContent('#error-code'), expected.body.error.code, 'shown code');
      await page.waitForSelector('#suggestions:not([hidden]) .suggestion', {timeout: WAIT_MS});
      const suggested = await page.$$eval('.suggestion strong', (xs) => xs.map((x) => x.textContent));
      assert(suggested.includes('2, 2'), `suggestions ${suggested} lack 2, 2`);
      await page.fill('#side-inputs input[data-side="0"]', '');
      await page.waitForFunction(() => document.getElementById('error-text').textContent.includes('whole number'), null, {timeout: WAIT_MS});
      await setSides(page, [2, 2]);
      await page.waitForSelector('#error[hidden]', {state: 'attached', timeout: WAIT_MS});
      return `${expected.body.error.code}; suggested ${suggested.join(' | ')}`;
    });

    await check('a patch over the server limits shows its too_large message', async () => {
      const huge = [5000, 4];
      const expected = await api('/v1/quadrangulate', {sides: huge});
      assertEqual(expected.status, 413, 'API status');
      const before = {console: consoleErrors.length, responses: badResponses.length};
      await setSides(page, huge);
      await page.waitForFunction((m) => document.getElementById('error-text').textContent === m && !document.getElementById('error').hidden,
          expected.body.error.message, {timeout: WAIT_MS});
      assertEqual(await page.textContent('#error-code'), 'too_large', 'shown code');
      assert(await page.locator('#suggestions').isHidden(), 'suggestions shown for a size limit');
      // A one-entry batch is within any budget: the error arrives as the entry's, with no 4xx.
      assertEqual(badResponses.length, before.responses, 'failed answers');
      assertEqual(consoleErrors.length, before.console, 'console errors');
    });

    await check('readable on a narrow screen', async () => {
      await setSides(page, [3, 5, 2, 4]);
      const expected = (await api('/v1/quadrangulate', {sides: [3, 5, 2, 4]})).body;
      await waitForFaces(page, expected.mesh.faces.length);
      await page.setViewportSize({width: 390, height: 844});
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
      assert(overflow <= 0, `the page is ${overflow}px wider than the screen`);
      const svgBox = await page.locator('#mesh').boundingBox();
      assert(svgBox.width >= 300, `the mesh is only ${svgBox.width}px wide`);
      await shot(page, '07-narrow.png');
      await page.setViewportSize({width: 1280, height: 800});
    });

    await check('no console errors, page errors or failed API calls', async () => {
      assert(consoleErrors.length === 0, consoleErrors.join(' | '));
      assert(badResponses.length === 0, badResponses.join(' | '));
      return '0 console errors';
    });
  } finally {
    await browser.close();
    const code = await stopServer(server);
    if (code !== 0) record('the server stops cleanly on SIGTERM', false, `exit ${code}`);
    if (tally.failed) console.log(`server log (last lines):\n${server.log().split('\n').slice(-25).join('\n')}`);
  }
}

const guard = timeGuard(TOTAL_MS);
suggestionChecks();
try {
  await run();
} catch (e) {
  record('setup', false, e && e.stack ? e.stack : String(e));
}
clearTimeout(guard);
finish(outDir);
