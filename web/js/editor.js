// The quadpatch editor: side inputs -> server -> SVG mesh, alternatives, variable and
// singularity controls, corner dragging and downloads. It talks only to the public API:
//   POST /v1/batch           the edited patch (with "controls"), thumbnails, suggestion checks,
//                            which side counts the server accepts
//   POST /v1/alternatives    every feasible layout for the sides
//   POST /v1/adjust          + / - on a variable
//   POST /v1/transfer        move a singularity between variables
//   POST /v1/quadrangulate?format=obj|svg   downloads

import {fetchFormat, getJson, postJson, quadrangulate, quadrangulateBatch} from './api.js';
import {bounds, drawMesh, drawThumbnail, frameAround, frameContains, placeCorner, pointerToWorld} from './mesh_svg.js';
import {meetsInputRules, nearestValidSides} from './suggest.js';

const EDIT_DELAY_MS = 250;  // debounce of typed side values
const DRAG_DELAY_MS = 60;   // re-smoothing while a corner is dragged
const THUMBNAIL_FACE_LIMIT = 1500;  // larger alternatives are listed without a picture
const THUMBNAIL_BATCH = 32;         // well under the server's batch limit
const SUGGESTION_CHECK_TOTAL = 400; // above this, suggestions are not computed by the server
const HASH_MAX_SIDES = 64;          // the most sides a #sides= URL may name (the server's cap is less)

const $ = (id) => document.getElementById(id);

const state = {
  minSides: 2,
  maxSides: 6,
  sides: [3, 5, 2, 4],
  choice: null,       // {id, permutation, variables} once the user picked one; null = default
  corners: null,      // custom corner positions [[x, y, z], ...]; null = the regular polygon
  result: null,       // last good result (with controls)
  frame: null,        // view of the mesh SVG; kept while a corner is dragged
  alternativesFor: '',
  alternatives: [],
  dragging: null,     // {index, pointerId}
  busy: false,        // an adjust/transfer/pick is running
};

let editTimer = 0;
let editController = null;
let editSeq = 0;
let altController = null;

// ---------- requests ----------

function baseRequest() {
  const body = {sides: state.sides.slice()};
  if (state.choice) body.pattern = state.choice;
  if (state.corners) body.boundary = {corners: state.corners};
  return body;
}

function choiceOf(pattern) {
  return {id: pattern.id, permutation: pattern.permutation, variables: {...pattern.variables}};
}

/**
 * After an edit: the answer in flight (if any) is for the state before it and would undo it
 * (e.g. bring back the old pattern), so it is dropped; the new state is sent after `delay`.
 */
function scheduleUpdate(delay = EDIT_DELAY_MS) {
  clearTimeout(editTimer);
  editController?.abort();
  ++editSeq;
  setStatus('computing…');
  editTimer = setTimeout(update, delay);
}

/** Sends the current patch and shows the answer; stale answers are dropped. */
async function update() {
  clearTimeout(editTimer);
  editController?.abort();
  const seq = ++editSeq;
  const local = checkLocally();
  if (local) {
    setStatus('');
    showError(local, false);
    return;
  }
  editController = new AbortController();
  setStatus('computing…');
  const answer = await quadrangulate({...baseRequest(), controls: true}, {signal: editController.signal});
  if (answer.aborted || seq !== editSeq) return;
  setStatus('');
  if (!answer.ok) {
    showError(answer.error, true);
    return;
  }
  accept(answer.body);
}

/** Problems the inputs have before anything can be sent (an empty or non-integer box). */
function checkLocally() {
  for (let i = 0; i < state.sides.length; ++i) {
    if (!Number.isInteger(state.sides[i])) {
      return {code: 'invalid_field', message: `enter a whole number of edges for side ${i}`, field: 'sides'};
    }
  }
  return null;
}

/** Shows a result from any route: mesh, info, controls, alternatives. */
function accept(result) {
  state.result = result;
  state.choice = choiceOf(result.pattern);
  clearError();
  const b = bounds(result.mesh.vertices);
  if (!state.frame || (!state.dragging && !frameContains(state.frame, b))) state.frame = frameAround(b);
  drawMesh($('mesh'), result, state.frame);
  $('mesh').classList.remove('stale');
  $('alternatives').classList.remove('stale');
  renderInfo(result);
  renderControls(result);
  markCurrentAlternative();
  $('download-obj').disabled = false;
  $('download-svg').disabled = false;
  $('reset-corners').disabled = !state.corners;
  const key = result.sides.join(',');
  if (key !== state.alternativesFor) loadAlternatives(result.sides);
  writeHash();
}

async function runAction(path, extra) {
  if (!state.result || state.busy) return;
  state.busy = true;
  setControlsDisabled(true);
  editController?.abort();
  const seq = ++editSeq;
  setStatus('computing…');
  const body = {sides: state.result.sides, pattern: choiceOf(state.result.pattern), controls: true, ...extra};
  if (state.corners) body.boundary = {corners: state.corners};
  const answer = await postJson(path, body);
  state.busy = false;
  if (seq !== editSeq) return;  // the user edited the sides meanwhile
  setStatus('');
  if (answer.ok) {
    accept(answer.body);
  } else {
    renderControls(state.result);
    showError(answer.error, false);
  }
}

// ---------- alternatives ----------

async function loadAlternatives(sides) {
  altController?.abort();
  altController = new AbortController();
  const signal = altController.signal;
  const key = sides.join(',');
  state.alternativesFor = key;
  const list = $('alternatives');
  list.setAttribute('aria-busy', 'true');
  const answer = await postJson('/v1/alternatives', {sides}, {signal});
  if (answer.aborted || state.alternativesFor !== key) return;
  list.removeAttribute('aria-busy');
  if (!answer.ok) {
    state.alternatives = [];
    list.replaceChildren(message('li', `alternatives unavailable: ${answer.error.message}`));
    $('alternatives-count').textContent = '';
    state.alternativesFor = '';
    return;
  }
  state.alternatives = answer.body.alternatives;
  $('alternatives-count').textContent = `(${state.alternatives.length})`;
  const items = state.alternatives.map((alt, i) => alternativeItem(alt, i));
  list.replaceChildren(...items);
  markCurrentAlternative();

  // Thumbnails: batches of THUMBNAIL_BATCH for every alternative small enough to draw.
  const wanted = state.alternatives.map((alt, i) => ({alt, i})).filter(({alt}) => alt.faces <= THUMBNAIL_FACE_LIMIT);
  for (let start = 0; start < wanted.length; start += THUMBNAIL_BATCH) {
    const chunk = wanted.slice(start, start + THUMBNAIL_BATCH);
    const thumbs = await quadrangulateBatch(chunk.map(({alt}) => ({sides, pattern: choiceOf(alt)})), {signal});
    if (thumbs.aborted || state.alternativesFor !== key || !thumbs.ok) return;
    thumbs.entries.forEach((entry, k) => {
      const svg = items[chunk[k].i].querySelector('svg');
      if (entry.ok) drawThumbnail(svg, entry.body);
    });
  }
}

function alternativeItem(alt, index) {
  const li = document.createElement('li');
  const button = document.createElement('button');
  button.type = 'button';
  button.className = 'alternative';
  button.dataset.index = String(index);
  const vars = Object.entries(alt.variables).map(([k, v]) => `${k}=${v}`).join(' ');
  button.setAttribute('aria-label',
      `pattern ${alt.key}, permutation ${alt.permutation}, ${alt.irregular_vertices} irregular vertices, ${alt.faces} faces`);
  const svg = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
  svg.setAttribute('class', 'thumb');
  svg.setAttribute('aria-hidden', 'true');
  const text = document.createElement('span');
  text.className = 'alt-text';
  text.innerHTML = '<strong></strong><span></span><small></small>';
  text.children[0].textContent = `${alt.key} · perm ${alt.permutation}${alt.relaxed ? ' · relaxed' : ''}`;
  text.children[1].textContent = `${alt.irregular_vertices} irregular · ${alt.faces} faces`;
  text.children[2].textContent = vars;
  button.append(svg, text);
  button.addEventListener('click', () => pickAlternative(alt));
  li.appendChild(button);
  return li;
}

function sameChoice(a, b) {
  if (!a || !b || a.id !== b.id || a.permutation !== b.permutation) return false;
  const ka = Object.keys(a.variables), kb = Object.keys(b.variables);
  return ka.length === kb.length && ka.every((k) => a.variables[k] === b.variables[k]);
}

function markCurrentAlternative() {
  const current = state.result && state.result.sides.join(',') === state.alternativesFor ? state.result.pattern : null;
  document.querySelectorAll('#alternatives .alternative').forEach((button) => {
    const alt = state.alternatives[Number(button.dataset.index)];
    button.setAttribute('aria-pressed', String(sameChoice(alt, current)));
  });
}

function pickAlternative(alt) {
  if (!state.result) return;
  state.choice = choiceOf(alt);
  update();
}

// ---------- panels ----------

function renderInfo(result) {
  const p = result.pattern;
  $('info-pattern').textContent = `${p.key} (id ${p.id})`;
  $('info-permutation').textContent = `${p.permutation}${p.permutation >= result.sides.length ? ' (reflected)' : ''}`;
  const byValence = {};
  for (const s of result.singularities) byValence[s.valence] = (byValence[s.valence] || 0) + 1;
  const detail = Object.entries(byValence).map(([v, n]) => `${n}× valence ${v}`).join(', ');
  $('info-irregular').textContent = `${result.singularities.length}${detail ? ` (${detail})` : ''}`;
  $('info-faces').textContent = String(result.mesh.faces.length);
  $('info-vertices').textContent = String(result.mesh.vertices.length);
}

function renderControls(result) {
  const tbody = $('variables');
  const controls = result.controls || {variables: {}, transfers: []};
  const rows = Object.entries(result.pattern.variables).map(([name, value]) => {
    const tr = document.createElement('tr');
    tr.dataset.variable = name;
    const th = document.createElement('th');
    th.scope = 'row';
    th.textContent = name;
    const td = document.createElement('td');
    td.className = 'value';
    td.textContent = String(value);
    const buttons = document.createElement('td');
    const can = controls.variables[name] || {increase: false, decrease: false};
    buttons.append(
        stepButton('−', `decrease ${name}`, !can.decrease, () => runAction('/v1/adjust', {variable: name, direction: 'decrease'})),
        stepButton('+', `increase ${name}`, !can.increase, () => runAction('/v1/adjust', {variable: name, direction: 'increase'})));
    tr.append(th, td, buttons);
    return tr;
  });
  tbody.replaceChildren(...rows);

  const transfers = $('transfers');
  if (!controls.transfers.length) {
    transfers.replaceChildren(message('p', 'no transfer is possible for this layout', 'hint'));
  } else {
    transfers.replaceChildren(...controls.transfers.map((t) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.className = 'transfer';
      b.textContent = `${t.from} → ${t.to}`;
      b.title = `move one unit from ${t.from} to ${t.to}, which moves the singularities`;
      b.addEventListener('click', () => runAction('/v1/transfer', {from: t.from, to: t.to}));
      return b;
    }));
  }
}

function stepButton(label, aria, disabled, onClick) {
  const b = document.createElement('button');
  b.type = 'button';
  b.className = 'step';
  b.textContent = label;
  b.setAttribute('aria-label', aria);
  b.dataset.action = label === '+' ? 'increase' : 'decrease';
  b.disabled = disabled;
  if (disabled) b.title = `${aria} is infeasible for these sides`;
  b.addEventListener('click', onClick);
  return b;
}

function setControlsDisabled(disabled) {
  document.querySelectorAll('#variables button, #transfers button').forEach((b) => { b.disabled = disabled || b.disabled; });
}

function message(tag, text, className) {
  const node = document.createElement(tag);
  node.textContent = text;
  if (className) node.className = className;
  return node;
}

function setStatus(text) {
  $('status').textContent = text;
}

// ---------- errors ----------

let suggestionSeq = 0;

function showError(error, fromServer) {
  $('error').hidden = false;
  $('error-code').textContent = error.code;
  $('error-text').textContent = error.message;
  $('mesh').classList.add('stale');
  $('alternatives').classList.add('stale');
  $('download-obj').disabled = true;
  $('download-svg').disabled = true;
  document.querySelectorAll('#variables button, #transfers button').forEach((b) => { b.disabled = true; });
  const sidesError = fromServer && error.field === 'sides' && error.code !== 'too_large' && error.code !== 'unsupported_sides';
  if (sidesError) {
    suggest(state.sides.slice());
  } else {
    $('suggestions').hidden = true;
  }
  for (const input of document.querySelectorAll('#side-inputs input')) {
    input.setAttribute('aria-invalid', String(error.field === 'sides' || !Number.isInteger(Number(input.value))));
  }
}

function clearError() {
  $('error').hidden = true;
  $('suggestions').hidden = true;
  suggestionSeq++;
  for (const input of document.querySelectorAll('#side-inputs input')) input.removeAttribute('aria-invalid');
}

/** Lists the nearest side lists that the server accepts, as buttons that apply them. */
async function suggest(sides) {
  const seq = ++suggestionSeq;
  let candidates = nearestValidSides(sides, sides.length + 2);
  const total = sides.reduce((a, b) => a + b, 0);
  if (candidates.length && total <= SUGGESTION_CHECK_TOTAL) {
    const checked = await quadrangulateBatch(candidates.map((c) => ({sides: c.sides})));
    if (seq !== suggestionSeq) return;
    if (checked.ok) candidates = candidates.filter((_, i) => checked.entries[i].ok);
  }
  candidates = candidates.filter((c) => meetsInputRules(c.sides));
  const list = $('suggestion-list');
  list.replaceChildren(...candidates.map((c) => {
    const li = document.createElement('li');
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'suggestion';
    b.innerHTML = '<strong></strong> <span></span>';
    b.children[0].textContent = c.sides.join(', ');
    b.children[1].textContent = `(${c.description})`;
    b.addEventListener('click', () => {
      setSides(c.sides);
      update();
    });
    li.appendChild(b);
    return li;
  }));
  $('suggestions').hidden = candidates.length === 0;
}

// ---------- side inputs ----------

function renderSideInputs() {
  const box = $('side-inputs');
  const inputs = state.sides.map((value, i) => {
    const label = document.createElement('label');
    label.className = 'side';
    const span = document.createElement('span');
    span.textContent = `side ${i}`;
    const input = document.createElement('input');
    input.type = 'number';
    input.min = '1';
    input.step = '1';
    input.inputMode = 'numeric';
    input.value = String(value);
    input.dataset.side = String(i);
    input.setAttribute('aria-label', `edges on side ${i}`);
    input.addEventListener('input', () => {
      const v = input.value.trim() === '' ? NaN : Number(input.value);
      state.sides[i] = v;
      state.choice = null;
      scheduleUpdate();
    });
    label.append(span, input);
    return label;
  });
  box.replaceChildren(...inputs);
  $('side-count').value = String(state.sides.length);
}

function setSides(sides) {
  const countChanged = sides.length !== state.sides.length;
  state.sides = sides.slice();
  state.choice = null;
  if (countChanged) {
    state.corners = null;
    state.frame = null;
  }
  renderSideInputs();
}

/** While typing (`clamp` false) only counts in range apply, so typing "12" does not pass
 * through 1 side; on change (blur, Enter) an out-of-range count is clamped. */
function onSideCount(clamp) {
  const raw = Number($('side-count').value);
  if (!Number.isInteger(raw)) return;
  if (!clamp && (raw < state.minSides || raw > state.maxSides)) return;
  const n = Math.min(state.maxSides, Math.max(state.minSides, raw));
  if (n === state.sides.length) return;
  const sides = state.sides.slice(0, n);
  while (sides.length < n) sides.push(2);  // an even addition keeps the parity of the total
  setSides(sides);
  scheduleUpdate(EDIT_DELAY_MS);
}

// ---------- corners ----------

function currentCorners() {
  if (state.corners) return state.corners.map((c) => c.slice());
  const {vertices, corners} = state.result.mesh;
  return corners.map((vi) => vertices[vi].slice());
}

function moveCorner(index, world) {
  if (!state.result) return;
  const corners = currentCorners();
  corners[index] = [world[0], world[1], corners[index][2] || 0];
  state.corners = corners;
  const circle = document.querySelector(`#mesh .corner[data-corner="${index}"]`);
  if (circle) placeCorner(circle, world);
  scheduleUpdate(DRAG_DELAY_MS);
}

function setupCornerDragging() {
  const svg = $('mesh');
  svg.addEventListener('pointerdown', (event) => {
    const target = event.target.closest('.corner');
    if (!target || !state.result) return;
    event.preventDefault();
    state.dragging = {index: Number(target.dataset.corner), pointerId: event.pointerId};
    svg.setPointerCapture(event.pointerId);
    svg.classList.add('dragging');
  });
  svg.addEventListener('pointermove', (event) => {
    if (!state.dragging || event.pointerId !== state.dragging.pointerId) return;
    const world = pointerToWorld(svg, event);
    if (world) moveCorner(state.dragging.index, world);
  });
  const end = (event) => {
    if (!state.dragging || event.pointerId !== state.dragging.pointerId) return;
    state.dragging = null;
    svg.classList.remove('dragging');
    if (svg.hasPointerCapture(event.pointerId)) svg.releasePointerCapture(event.pointerId);
    update();
  };
  svg.addEventListener('pointerup', end);
  svg.addEventListener('pointercancel', end);
  svg.addEventListener('keydown', (event) => {
    const target = event.target.closest && event.target.closest('.corner');
    if (!target || !state.result || !state.frame) return;
    const step = state.frame.size * (event.shiftKey ? 0.1 : 0.02);
    const moves = {ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step]};
    const d = moves[event.key];
    if (!d) return;
    event.preventDefault();
    const index = Number(target.dataset.corner);
    const c = currentCorners()[index];
    moveCorner(index, [c[0] + d[0], c[1] + d[1]]);
    refocusCorner(index);
  });
}

// Redraws replace the corner circles; keep keyboard focus on the one being moved.
let refocusIndex = -1;
function refocusCorner(index) {
  refocusIndex = index;
}
new MutationObserver(() => {
  if (refocusIndex < 0) return;
  const circle = document.querySelector(`#mesh .corner[data-corner="${refocusIndex}"]`);
  if (circle && document.activeElement !== circle) circle.focus();
}).observe(document.getElementById('mesh'), {childList: true});
document.addEventListener('focusin', (event) => {
  if (!event.target.closest || !event.target.closest('#mesh .corner')) refocusIndex = -1;
});

// ---------- downloads ----------

async function download(format) {
  if (!state.result) return;
  const body = {sides: state.result.sides, pattern: choiceOf(state.result.pattern)};
  if (state.corners) body.boundary = {corners: state.corners};
  const answer = await fetchFormat('/v1/quadrangulate', body, format);
  if (!answer.ok) {
    showError(answer.error, false);
    return;
  }
  const blob = new Blob([answer.text], {type: answer.type});
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = `quadpatch-${state.result.sides.join('-')}-${state.result.pattern.key}.${format}`;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

// ---------- shareable state in the URL ----------

function writeHash() {
  const hash = `#sides=${state.sides.join(',')}`;
  if (location.hash !== hash) history.replaceState(null, '', hash);
}

function readHash() {
  const m = /sides=([0-9,]+)/.exec(location.hash);
  if (!m) return null;
  const sides = m[1].split(',').filter(Boolean).map(Number);
  return sides.length >= 2 && sides.length <= HASH_MAX_SIDES ? sides : null;
}

// ---------- start ----------

/**
 * The side counts the server accepts: its limit is a runtime setting (--max-sides), stated by
 * GET /v1/limits. Without an answer the defaults stay; the first update shows what is wrong.
 */
async function loadSideRange() {
  const answer = await getJson('/v1/limits');
  if (answer.ok && Number.isInteger(answer.body.max_sides) && answer.body.max_sides >= state.minSides) {
    state.maxSides = answer.body.max_sides;
  }
}

function showSideRange() {
  const count = $('side-count');
  count.min = String(state.minSides);
  count.max = String(state.maxSides);
  $('side-count-hint').textContent = `${state.minSides} to ${state.maxSides}`;
}

async function start() {
  // The first patch is drawn while the side range is asked for; a count the server does not
  // take from the URL is answered with its unsupported_sides message.
  const probing = loadSideRange().then(() => {
    showSideRange();
    $('side-count').dataset.probed = 'true';
  });
  showSideRange();
  const count = $('side-count');
  const fromHash = readHash();
  if (fromHash) state.sides = fromHash;
  renderSideInputs();
  count.addEventListener('input', () => onSideCount(false));
  count.addEventListener('change', () => {
    onSideCount(true);
    count.value = String(state.sides.length);
  });
  $('reset-corners').addEventListener('click', () => {
    state.corners = null;
    state.frame = null;
    update();
  });
  $('download-obj').addEventListener('click', () => download('obj'));
  $('download-svg').addEventListener('click', () => download('svg'));
  setupCornerDragging();
  await Promise.all([update(), probing]);
}

window.addEventListener('unhandledrejection', (event) => {
  // Every API call resolves; anything reaching here is a bug worth showing, not hiding.
  showError({code: 'internal', message: `editor error: ${event.reason}`}, false);
});

start();
