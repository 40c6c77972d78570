// The quadpatch editor: side inputs -> server -> SVG mesh, quality, alternatives, variable and
// singularity controls, corner dragging and downloads. It talks only to the public API:
//   GET  /v1/limits          the side range and the batch limits
//   POST /v1/batch           the edited patch (with "controls"), thumbnails, suggestion checks
//   POST /v1/quadrangulate   with "alternatives": every feasible layout, best first as the
//                            server ranks them on the boundary being edited
//   POST /v1/adjust          + / - on a variable (also sub-patch variables and chord counts)
//   POST /v1/transfer        move a singularity between variables
//   POST /v1/quadrangulate?format=obj|svg   downloads
// In free-loop mode the patch is a closed polyline (boundary.loop) whose corners the server
// chooses; its answer carries the chosen corners and the other corner sets it compared, which
// the alternatives panel lists (each sent back as `corners`).
//
// The current choice is always a `layout` (the result's own, which rebuilds exactly that mesh,
// decompositions included), never the result's `pattern` echo (its id is null above six sides).

import {fetchFormat, getJson, postJson, quadrangulate, quadrangulateBatch} from './api.js';
import {PRESETS, counterClockwise, drawLoop, drawStroke, loopPoints, resampleClosed} from './loop.js';
import {bounds, drawMesh, drawThumbnail, frameAround, frameContains, placeCorner, pointerToWorld} from './mesh_svg.js';
import {poorFaceKinds} from './quality.js';
import {meetsInputRules, nearestValidSides} from './suggest.js';

const EDIT_DELAY_MS = 250;  // debounce of typed side values
const DRAG_DELAY_MS = 60;   // re-smoothing while a corner is dragged
const THUMBNAIL_FACE_LIMIT = 4000;  // larger alternatives are listed without a picture
const THUMBNAIL_BATCH = 32;         // entries per thumbnail batch at most (also within the limits)
const SUGGESTION_CHECK_TOTAL = 400; // above this, suggestions are not computed by the server
const HASH_MAX_SIDES = 64;          // the most sides a #sides= URL may name (the server's cap is less)

// The request options the page offers, with the labels it shows, and the routes that take each
// (/v1/adjust and /v1/transfer keep the layout they are given, so they take no "prefer").
const OPTIONS = {
  prefer: {default: 'paper', labels: {paper: 'paper', fewest_singularities: 'fewest singularities', quality: 'quality'}},
  geometry: {default: 'smooth', labels: {smooth: 'smooth', laplacian: 'Laplacian (paper)'}},
  odd: {default: 'error', labels: {error: 'refuse (error)', triangle: 'one triangle'}},
};
const ROUTE_FIELDS = {
  quadrangulate: new Set(['prefer', 'geometry', 'odd']),
  adjust: new Set(['geometry', 'odd']),
  transfer: new Set(['geometry', 'odd']),
};

const $ = (id) => document.getElementById(id);

const state = {
  minSides: 2,
  maxSides: 16,       // the documented default of --max-sides until GET /v1/limits answers
  limits: {max_total: 2000, max_batch: 256, batch_budget: 4},
  options: Object.fromEntries(Object.entries(OPTIONS).map(([k, o]) => [k, o.default])),
  sides: [3, 5, 2, 4],
  layout: null,       // the current layout; null = the server's choice for the sides and options
  corners: null,      // custom corner positions [[x, y, z], ...]; null = the default polygon
  result: null,       // last good result (with controls)
  marks: new Map(),   // face id -> poor | nonconvex | inverted, of the result shown
  frame: null,        // view of the mesh SVG; kept while a corner is dragged
  alternativesFor: '',
  alternatives: [],
  dragging: null,     // {index, pointerId}
  busy: false,        // an adjust/transfer is running
  mode: 'sides',      // 'sides' | 'loop'
  loop: null,         // free loop: {kind: 'polygon' | 'smooth', control: [[x, y], ...], edges}
  loopPins: new Set(),  // loop indices the user fixed as corners
  loopN: null,        // the number of corners the server may choose; null = any
  loopChoice: null,   // {corners, sides, score, alternatives} of the last loop answer
  loopPicked: null,   // the corners of the alternative picked (loop indices); null = none
  stroke: null,       // a loop being drawn: {points, freehand, down, pointer}
};

let editTimer = 0;
let editController = null;
let editSeq = 0;
let altController = null;

// ---------- requests ----------

/** The options (prefer, geometry, odd) that `route` takes, as the user chose them. */
function optionsFor(route) {
  const out = {};
  for (const [name, value] of Object.entries(state.options)) {
    if (ROUTE_FIELDS[route].has(name)) out[name] = value;
  }
  return out;
}

function baseRequest() {
  if (state.mode === 'loop') return loopRequest();
  const body = {sides: state.sides.slice(), ...optionsFor('quadrangulate')};
  if (state.layout) body.layout = state.layout;
  if (state.corners) body.boundary = {corners: state.corners};
  return body;
}

/**
 * After an edit: the answer in flight (if any) is for the state before it and would undo it
 * (e.g. bring back the old layout), so it is dropped; the new state is sent after `delay`.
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
  if (state.mode === 'loop') {
    if (!state.loop) {
      setStatus('');
      return;
    }
    writeHash();
  }
  const local = checkLocally();
  if (local) {
    setStatus('');
    showError(local, false);
    return;
  }
  editController = new AbortController();
  setStatus('computing…');
  const body = baseRequest();
  const answer = await quadrangulate({...body, controls: true}, {signal: editController.signal});
  if (answer.aborted || seq !== editSeq) return;
  setStatus('');
  if (!answer.ok) {
    showError(answer.error, state.mode === 'sides');
    if (state.mode === 'loop') drawLoopOnly();
    return;
  }
  accept(answer.body, body);
}

/** Problems the inputs have before anything can be sent (an empty or non-integer box). */
function checkLocally() {
  if (state.mode === 'loop') return null;
  for (let i = 0; i < state.sides.length; ++i) {
    if (!Number.isInteger(state.sides[i])) {
      return {code: 'invalid_field', message: `enter a whole number of edges for side ${i}`, field: 'sides'};
    }
  }
  return null;
}

/** Shows a result from any route (`body`: the quadrangulate request it answers, if one). */
function accept(result, body = null) {
  state.result = result;
  const loopMode = state.mode === 'loop';
  if (loopMode && body && body.boundary && body.boundary.loop) state.loopChoice = readLoopChoice(result);
  state.layout = result.layout || null;
  state.marks = poorFaceKinds(result);
  clearError();
  const b = bounds(result.mesh.vertices);
  if (!state.frame || (!state.dragging && !frameContains(state.frame, b))) state.frame = frameAround(b);
  drawMesh($('mesh'), result, state.frame, state.marks, {corners: !loopMode});
  if (loopMode) drawLoopOver(false);
  $('mesh').classList.remove('stale');
  $('alternatives').classList.remove('stale');
  renderInfo(result);
  renderQuality(result);
  renderControls(result);
  $('download-obj').disabled = false;
  $('download-svg').disabled = false;
  $('reset-corners').disabled = !state.corners || loopMode;
  renderLoopInfo();
  // While a corner is dragged the thumbnails wait for the drop (they follow the corners).
  if (loopMode) {
    const key = loopAlternativesKey();
    if (key !== state.alternativesFor && !state.dragging) loadLoopAlternatives(key);
  } else {
    const key = alternativesKey(result);
    if (key !== state.alternativesFor && !state.dragging) loadAlternatives(result, key);
  }
  markCurrentAlternative();
  writeHash();
}

async function runAction(route, extra) {
  if (!state.result || state.busy) return;
  state.busy = true;
  setControlsDisabled(true);
  editController?.abort();
  const seq = ++editSeq;
  setStatus('computing…');
  const body = {...shownPatch(), controls: true, ...optionsFor(route), ...extra};
  const answer = await postJson(`/v1/${route}`, body);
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

// ---------- layouts ----------

/** JSON with object keys sorted: two layouts are the same choice when these are equal. */
function canonical(value) {
  if (Array.isArray(value)) return `[${value.map(canonical).join(',')}]`;
  if (value && typeof value === 'object') {
    return `{${Object.keys(value).sort().map((k) => `${JSON.stringify(k)}:${canonical(value[k])}`).join(',')}}`;
  }
  return JSON.stringify(value);
}

const isDecomposition = (layout) => Boolean(layout && layout.kind === 'decomposition');

/** Catalogue keys of a decomposition's parts ("6_0 + 5_0 + 5_0"), from a result or an alternative. */
function partKeys(item) {
  return (item.decomposition || []).map((part) => part.pattern && part.pattern.key).filter(Boolean);
}

// ---------- alternatives ----------

/**
 * The alternatives depend on the (even) sides the layouts are for and on what thumbnails show:
 * the options and the custom corners (a thumbnail is the layout on the boundary being edited).
 */
function alternativesKey(result) {
  const thumbOptions = optionsFor('quadrangulate');
  delete thumbOptions.prefer;  // a layout is sent with each thumbnail: prefer changes nothing
  return canonical({sides: result.sides, layoutSides: result.extended_sides || result.sides, thumbOptions, corners: state.corners});
}

/** Entries per thumbnail batch for patches of `total` edges, within the server's batch limits. */
function thumbnailBatchSize(total) {
  const share = (total / state.limits.max_total) ** 2;  // the server prices an entry so
  const byBudget = share > 0 ? Math.floor((0.9 * state.limits.batch_budget) / share) : THUMBNAIL_BATCH;
  return Math.max(1, Math.min(THUMBNAIL_BATCH, state.limits.max_batch, byBudget));
}

async function loadAlternatives(result, key) {
  altController?.abort();
  altController = new AbortController();
  const signal = altController.signal;
  state.alternativesFor = key;
  // With "odd": "triangle" the layouts are those of the extended (even) sides; they are asked
  // for and sent back with the entered sides and the odd option, as every other request is.
  const requestSides = result.sides.slice();
  const thumbOptions = optionsFor('quadrangulate');
  delete thumbOptions.prefer;
  const boundary = state.corners ? {boundary: {corners: state.corners}} : {};
  const list = $('alternatives');
  list.setAttribute('aria-busy', 'true');
  // Asked with the boundary and options being edited: the server ranks the layouts by the
  // positions they get there (a layout that folds on this boundary goes down the list).
  const answer = await postJson('/v1/quadrangulate', {sides: requestSides, ...thumbOptions, ...boundary, alternatives: true}, {signal});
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

  // Thumbnails: every alternative small enough to draw, rebuilt from its layout.
  const wanted = state.alternatives.map((alt, i) => ({alt, i})).filter(({alt}) => alt.layout && alt.faces <= THUMBNAIL_FACE_LIMIT);
  const size = thumbnailBatchSize(requestSides.reduce((a, b) => a + b, 0) + 1);
  for (let start = 0; start < wanted.length; start += size) {
    const chunk = wanted.slice(start, start + size);
    const thumbs = await quadrangulateBatch(chunk.map(({alt}) => ({sides: requestSides, layout: alt.layout, ...thumbOptions, ...boundary})), {signal});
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
  const decomposed = isDecomposition(alt.layout);
  const title = decomposed ? `decomposition · ${partKeys(alt).length} parts` :
    `${alt.key} · perm ${alt.permutation}${alt.relaxed ? ' · relaxed' : ''}`;
  const ranking = [];
  if (Number.isInteger(alt.max_valence)) ranking.push(`max valence ${alt.max_valence}`);
  ranking.push(`${alt.irregular_vertices} irregular`, `${alt.faces} faces`);
  const q = alt.quality;
  const quality = q && typeof q.min_scaled_jacobian === 'number' ?
    `min SJ ${(Math.abs(q.min_scaled_jacobian) < 5e-3 ? 0 : q.min_scaled_jacobian).toFixed(2)}${q.poor_quads ? ` · ${q.poor_quads} poor` : ''}` : '';
  const detail = decomposed ? `${partKeys(alt).join(' + ')} · ${alt.layout.chords.length} chord${alt.layout.chords.length === 1 ? '' : 's'}` :
    Object.entries(alt.variables).map(([k, v]) => `${k}=${v}`).join(' ');
  button.setAttribute('aria-label', `rank ${index + 1}: ${title}, ${ranking.join(', ')}${quality ? `, ${quality}` : ''}`);
  const svg = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
  svg.setAttribute('class', 'thumb');
  svg.setAttribute('aria-hidden', 'true');
  const text = document.createElement('span');
  text.className = 'alt-text';
  const strong = document.createElement('strong');
  const rank = document.createElement('span');
  rank.className = 'rank';
  rank.textContent = `${index + 1}`;
  strong.append(rank, document.createTextNode(title));
  const rankLine = document.createElement('span');
  rankLine.className = 'alt-ranking';
  rankLine.textContent = ranking.join(' · ');
  text.append(strong, rankLine);
  if (quality) {
    const ql = document.createElement('span');
    ql.className = 'alt-quality';
    ql.textContent = quality;
    text.append(ql);
  }
  const small = document.createElement('small');
  small.textContent = detail;
  text.append(small);
  button.append(svg, text);
  button.addEventListener('click', () => pickAlternative(alt));
  li.appendChild(button);
  return li;
}

function markCurrentAlternative() {
  if (state.mode === 'loop') {
    markCurrentLoopAlternative();
    return;
  }
  const current = state.result && state.result.layout && alternativesKey(state.result) === state.alternativesFor ?
    canonical(state.result.layout) : null;
  document.querySelectorAll('#alternatives .alternative').forEach((button) => {
    const alt = state.alternatives[Number(button.dataset.index)];
    button.setAttribute('aria-pressed', String(current !== null && alt && canonical(alt.layout) === current));
  });
}

function pickAlternative(alt) {
  if (!state.result || !alt.layout) return;
  state.layout = alt.layout;
  update();
}

// ---------- panels ----------

function renderInfo(result) {
  const p = result.pattern;
  const decomposed = isDecomposition(result.layout);
  if (decomposed) {
    const keys = partKeys(result);
    $('info-pattern').textContent = `${p.key}: ${keys.join(' + ')}`;
    $('info-permutation-label').textContent = 'Parts, chords';
    $('info-permutation').textContent = `${keys.length} parts, ${result.layout.chords.length} chords`;
  } else {
    $('info-pattern').textContent = `${p.key} (id ${p.id})`;
    $('info-permutation-label').textContent = 'Permutation';
    const n = (result.extended_sides || result.sides).length;
    $('info-permutation').textContent = `${p.permutation}${p.permutation >= n ? ' (reflected)' : ''}`;
  }
  const byValence = {};
  for (const s of result.singularities) byValence[s.valence] = (byValence[s.valence] || 0) + 1;
  const detail = Object.entries(byValence).map(([v, n]) => `${n}× valence ${v}`).join(', ');
  $('info-irregular').textContent = `${result.singularities.length}${detail ? ` (${detail})` : ''}`;
  $('info-faces').textContent = String(result.mesh.faces.length);
  $('info-vertices').textContent = String(result.mesh.vertices.length);
}

/** Three decimals, without the "-0.000" of a straight corner's rounding noise. */
const fixed3 = (v) => (Math.abs(v) < 5e-4 ? 0 : v).toFixed(3);

/** The quality block: each number as the server gives it (data-value) and rounded (text). */
function renderQuality(result) {
  const q = result.quality;
  $('quality').hidden = !q;
  if (!q) return;
  const kinds = {poor: 0, nonconvex: 0, inverted: 0};
  for (const kind of state.marks.values()) kinds[kind]++;
  const rows = [
    ['q-min', q.min_scaled_jacobian, fixed3, q.min_scaled_jacobian < 0.2],
    ['q-mean', q.mean_scaled_jacobian, fixed3, false],
    ['q-poor', q.poor_quads, String, q.poor_quads > 0],
    ['q-free-poor', q.free_poor_quads, String, q.free_poor_quads > 0],
    ['q-inverted', q.inverted_quads, String, q.inverted_quads > 0],
    ['q-nonconvex', q.forced_nonconvex_quads, String, false],
    ['q-straight', q.straight_corners, String, q.straight_corners > 0],
    ['q-max-valence', q.max_valence, String, q.max_valence > 5],
    ['q-triangles', q.triangles ?? (result.triangles || []).length, String, false],
  ];
  for (const [id, value, format, warn] of rows) {
    const dd = $(id);
    const known = typeof value === 'number';
    dd.textContent = known ? format(value) : '–';
    dd.dataset.value = known ? String(value) : '';
    dd.classList.toggle('warn', Boolean(known && warn));
  }
  $('q-marked').textContent = q.poor_quads ?
    `marked in the picture: ${kinds.poor} poor, ${kinds.nonconvex} non-convex, ${kinds.inverted} folded` : '';
}

/** Rows of the variables table: catalogue variables, or a decomposition's parts and chords. */
function variableGroups(result) {
  const controls = result.controls || {variables: {}, transfers: []};
  const layout = result.layout;
  if (isDecomposition(layout)) {
    const groups = new Map();
    const group = (key, title) => {
      if (!groups.has(key)) groups.set(key, {title, rows: []});
      return groups.get(key);
    };
    (result.decomposition || []).forEach((part, i) => {
      group(`part${i}`, `part ${i} · ${part.pattern.key} · sides ${part.sides.join(', ')}`);
    });
    for (const [name, c] of Object.entries(controls.variables)) {
      const m = /^part(\d+)\.(.+)$/.exec(name);
      const g = m ? group(`part${m[1]}`, `part ${m[1]}`) : group('chords', `chords (${layout.chords.length})`);
      g.rows.push({name, label: m ? m[2] : name, value: c.value, can: c});
    }
    return [...groups.values()].filter((g) => g.rows.length);
  }
  const variables = (layout && layout.variables) || result.pattern.variables || {};
  return [{title: null, rows: Object.entries(variables).map(([name, value]) => ({
    name, label: name, value, can: controls.variables[name] || {increase: false, decrease: false},
  }))}];
}

function renderControls(result) {
  const tbody = $('variables');
  const controls = result.controls || {variables: {}, transfers: []};
  const rows = [];
  for (const group of variableGroups(result)) {
    if (group.title) {
      const tr = document.createElement('tr');
      tr.className = 'group';
      const th = document.createElement('th');
      th.scope = 'colgroup';
      th.colSpan = 3;
      th.textContent = group.title;
      tr.appendChild(th);
      rows.push(tr);
    }
    for (const {name, label, value, can} of group.rows) {
      const tr = document.createElement('tr');
      tr.dataset.variable = name;
      const th = document.createElement('th');
      th.scope = 'row';
      th.textContent = label;
      if (label !== name) th.title = name;
      const td = document.createElement('td');
      td.className = 'value';
      td.textContent = String(value);
      const buttons = document.createElement('td');
      buttons.append(
          stepButton('−', `decrease ${name}`, !can.decrease, () => runAction('adjust', {variable: name, direction: 'decrease'})),
          stepButton('+', `increase ${name}`, !can.increase, () => runAction('adjust', {variable: name, direction: 'increase'})));
      tr.append(th, td, buttons);
      rows.push(tr);
    }
  }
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
      b.addEventListener('click', () => runAction('transfer', {from: t.from, to: t.to}));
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
      state.layout = null;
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
  state.layout = null;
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

// ---------- choices: prefer, geometry, odd ----------

function renderChoices() {
  for (const [name, option] of Object.entries(OPTIONS)) {
    const select = $(`choice-${name}`);
    select.replaceChildren(...Object.entries(option.labels).map(([value, label]) => {
      const o = document.createElement('option');
      o.value = value;
      o.textContent = label;
      return o;
    }));
    select.value = state.options[name];
  }
}

function onChoice(name) {
  state.options[name] = $(`choice-${name}`).value;
  // Geometry only moves vertices: the layout stays. The others choose the layout again.
  if (name !== 'geometry') state.layout = null;
  writeHash();
  update();
}

// ---------- corners ----------

function currentCorners() {
  if (state.corners) return state.corners.map((c) => c.slice());
  const {vertices, corners} = state.result.mesh;
  return corners.map((vi) => vertices[vi].slice());
}

// Dragged corners snap to this grid: invisible on screen, and the URL that keeps them stays short.
const CORNER_GRID = 1e-4;
const snap = (t) => Math.round(t / CORNER_GRID) * CORNER_GRID;

function moveCorner(index, world) {
  if (!state.result) return;
  const corners = currentCorners();
  corners[index] = [Number(snap(world[0]).toFixed(4)), Number(snap(world[1]).toFixed(4)), corners[index][2] || 0];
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
  // A loop point's drag (free-loop mode) has its own handlers.
  svg.addEventListener('pointermove', (event) => {
    if (state.mode !== 'sides' || !state.dragging || event.pointerId !== state.dragging.pointerId) return;
    const world = pointerToWorld(svg, event);
    if (world) moveCorner(state.dragging.index, world);
  });
  const end = (event) => {
    if (state.mode !== 'sides' || !state.dragging || event.pointerId !== state.dragging.pointerId) return;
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

// Redraws replace the corner circles (and the loop points); keep keyboard focus on the one
// being moved.
let refocusIndex = -1;
let refocusSelector = '';
function refocusCorner(index) {
  refocusIndex = index;
  refocusSelector = `#mesh .corner[data-corner="${index}"]`;
}
function refocusLoopPoint(index) {
  refocusIndex = index;
  refocusSelector = `#mesh .loop-point[data-index="${index}"]`;
  document.querySelector(refocusSelector)?.focus();
}
new MutationObserver(() => {
  if (refocusIndex < 0) return;
  const circle = document.querySelector(refocusSelector);
  if (circle && document.activeElement !== circle) circle.focus();
}).observe(document.getElementById('mesh'), {childList: true, subtree: true});
document.addEventListener('focusin', (event) => {
  if (!event.target.closest || !event.target.closest('#mesh .corner, #mesh .loop-point')) refocusIndex = -1;
});

// ---------- free loop ----------

/**
 * The request fields of the loop as it stands: boundary.loop (its points), the corners the
 * user fixed (or an alternative's: `corners`, loop indices) and the number of corners allowed.
 */
function loopRequest(corners = null, {picked = true} = {}) {
  const {points} = loopPoints(state.loop);
  const boundary = {loop: points.map((p) => [p[0], p[1], 0])};
  const body = {boundary, ...optionsFor('quadrangulate')};
  const exact = corners || (picked ? state.loopPicked : null);
  if (exact) {
    // A listed corner set: exactly these corners.
    body.corners = exact.slice();
    return body;
  }
  // Corners the user fixed: the server adds others up to an allowed N (every N it takes when
  // "any"; corners alone, without num_sides, would mean exactly those).
  const pins = pinnedLoopIndices();
  if (pins.length) {
    body.corners = pins;
    const most = Math.min(state.maxSides, points.length);
    body.num_sides = state.loopN ? state.loopN : Array.from({length: Math.max(0, most - Math.max(2, pins.length) + 1)}, (_, k) => Math.max(2, pins.length) + k);
  } else if (state.loopN) {
    body.num_sides = state.loopN;
  }
  return body;
}

/** The loop indices the user fixed as corners, in loop order. */
function pinnedLoopIndices() {
  if (!state.loop) return [];
  const {handles} = loopPoints(state.loop);
  return [...state.loopPins].filter((k) => k < handles.length).map((k) => handles[k]).sort((a, b) => a - b);
}

/**
 * What a loop answer says about its corners: {corners (loop indices), sides, score,
 * alternatives: [{corners, sides, score}]} (the other corner sets the server compared).
 */
function readLoopChoice(result) {
  const loop = result.loop || {};
  const alternatives = Array.isArray(loop.alternatives) ? loop.alternatives : [];
  return {
    corners: Array.isArray(loop.corners) ? loop.corners : [],
    sides: Array.isArray(loop.sides) ? loop.sides : result.sides,
    score: loop.score || null,
    alternatives,
  };
}

/**
 * The shown patch as a request rebuilds it: its sides (or its loop with the corners the answer
 * chose, which a layout of a loop needs), its layout and its boundary.
 */
function shownPatch() {
  if (state.mode === 'loop') {
    const {points} = loopPoints(state.loop);
    return {boundary: {loop: points.map((p) => [p[0], p[1], 0])}, corners: state.loopChoice.corners.slice(), layout: state.result.layout};
  }
  const body = {sides: state.result.sides, layout: state.result.layout};
  if (state.corners) body.boundary = {corners: state.corners};
  return body;
}

/**
 * A corner set's score as the panels show it, in the order the server compares: "3 irregular
 * (1 inside, 2 on the loop) · min SJ 0.71 · mean SJ 0.90".
 */
function scoreText(score) {
  if (!score || typeof score !== 'object') return '';
  const parts = [];
  if (typeof score.irregular === 'number') {
    const split = typeof score.interior_irregular === 'number' && typeof score.loop_irregular === 'number' ?
      ` (${score.interior_irregular} inside, ${score.loop_irregular} on the loop)` : '';
    parts.push(`${score.irregular} irregular${split}`);
  }
  const sj = (v) => (Math.abs(v) < 5e-3 ? 0 : v).toFixed(2);
  if (typeof score.min_scaled_jacobian === 'number') parts.push(`min SJ ${sj(score.min_scaled_jacobian)}`);
  if (typeof score.mean_scaled_jacobian === 'number') parts.push(`mean SJ ${sj(score.mean_scaled_jacobian)}`);
  return parts.join(' · ');
}

function renderLoopInfo() {
  const row = $('info-loop-row');
  row.hidden = state.mode !== 'loop' || !state.loopChoice;
  if (row.hidden) return;
  const c = state.loopChoice;
  const score = scoreText(c.score);
  $('info-loop').textContent = `N = ${c.corners.length} at loop points ${c.corners.join(', ')}; sides ${c.sides.join(', ')}${score ? `; ${score}` : ''}`;
  $('info-loop').dataset.corners = c.corners.join(',');
}

/** Draws the loop (handles, fixed and chosen corners) over what the SVG shows. */
function drawLoopOver(outline) {
  if (!state.loop) return;
  const {points, handles} = loopPoints(state.loop);
  const chosen = state.loopChoice && !outline ? state.loopChoice.corners : [];
  drawLoop($('mesh'), {points, handles, pins: new Set(pinnedLoopIndices()), chosen, frame: state.frame, outline});
}

/** The loop alone (no mesh yet, or the server refused it). */
function drawLoopOnly() {
  const svg = $('mesh');
  if (!state.frame) state.frame = frameAround(bounds(loopPoints(state.loop).points));
  if (!state.result) {
    svg.setAttribute('viewBox', `${state.frame.x} ${state.frame.y} ${state.frame.size} ${state.frame.size}`);
    svg.replaceChildren();
  }
  drawLoopOver(!state.result);
}

/** Starts from a new loop (a preset, a drawn one or the URL's): the server chooses again. */
function setLoop(loop, {frame = true} = {}) {
  state.loop = {...loop, control: counterClockwise(loop.control)};
  if (state.loop.kind === 'smooth') state.loop.control = resampleClosed(state.loop.control, state.loop.edges);
  state.loopPins = new Set();
  state.loopPicked = null;
  state.loopChoice = null;
  state.result = null;
  state.layout = null;
  state.alternativesFor = '';
  if (frame) state.frame = frameAround(bounds(loopPoints(state.loop).points));
  $('loop-edges').value = String(state.loop.edges);
  $('loop-close').disabled = true;
  drawLoopOnly();
  update();
}

/** Edges wanted on the loop: a polygon keeps its vertices, a smooth loop is resampled. */
function setLoopEdges(n) {
  if (!state.loop || !Number.isInteger(n) || n < 3 || n === state.loop.edges) return;
  if (state.loop.kind === 'smooth') {
    const old = state.loop.edges;
    state.loop.control = resampleClosed(state.loop.control, n);
    state.loopPins = new Set([...state.loopPins].map((i) => Math.round((i * n) / old) % n));
  } else if (n < state.loop.control.length) {
    return;
  }
  state.loop.edges = n;
  state.loopPicked = null;
  scheduleUpdate();
}

function setMode(mode) {
  if (mode === state.mode) return;
  state.mode = mode;
  showMode();
  state.result = null;
  state.layout = null;
  state.frame = null;
  state.alternativesFor = '';
  state.alternatives = [];
  $('alternatives').replaceChildren();
  $('alternatives-count').textContent = '';
  $('info-loop-row').hidden = true;
  clearError();
  cancelStroke();
  if (mode === 'loop' && !state.loop) {
    setLoop(PRESETS.octagon.make());
    return;
  }
  if (mode === 'loop') {
    state.frame = frameAround(bounds(loopPoints(state.loop).points));
    drawLoopOnly();
  }
  writeHash();
  update();
}

/** The panels of the mode: the side inputs or the loop controls. */
function showMode() {
  const mode = state.mode;
  document.body.classList.toggle('loop', mode === 'loop');
  $('mode-sides').checked = mode === 'sides';
  $('mode-loop').checked = mode === 'loop';
  $('sides-mode').hidden = mode !== 'sides';
  $('loop-mode').hidden = mode !== 'loop';
  $('alternatives-loop-hint').hidden = mode !== 'loop';
  $('alternatives-sides-hint').hidden = mode !== 'sides';
  $('mesh').setAttribute('aria-label', mode === 'loop' ?
    'quad mesh of the free loop; its points can be moved, fixed as corners, or a new loop drawn' :
    'quad mesh of the patch; its corners can be moved');
}

// The alternatives panel of a loop: the chosen corner set, then the others the server compared,
// as the answer to the loop without an alternative picked lists them.

/** The request whose answer lists the corner sets: the loop without an alternative picked. */
function loopAlternativesKey() {
  const body = loopRequest(null, {picked: false});
  delete body.prefer;
  return canonical(body);
}

async function loadLoopAlternatives(key) {
  altController?.abort();
  altController = new AbortController();
  const signal = altController.signal;
  state.alternativesFor = key;
  const list = $('alternatives');
  list.setAttribute('aria-busy', 'true');
  // The shown answer lists them unless an alternative was picked (then the corners are fixed).
  let choice = state.loopPicked === null && state.loopChoice ? state.loopChoice : null;
  if (!choice) {
    const answer = await quadrangulate(loopRequest(null, {picked: false}), {signal});
    if (answer.aborted || state.alternativesFor !== key) return;
    if (!answer.ok) {
      list.removeAttribute('aria-busy');
      list.replaceChildren(message('li', `corner choices unavailable: ${answer.error.message}`));
      state.alternativesFor = '';
      return;
    }
    choice = readLoopChoice(answer.body);
  }
  list.removeAttribute('aria-busy');
  const sets = [{corners: choice.corners, sides: choice.sides, score: choice.score}, ...choice.alternatives];
  state.alternatives = sets;
  $('alternatives-count').textContent = `(${sets.length})`;
  const items = sets.map((set, i) => loopAlternativeItem(set, i, sets.length));
  list.replaceChildren(...items);
  markCurrentAlternative();
  const size = thumbnailBatchSize(loopPoints(state.loop).points.length + 1);
  for (let start = 0; start < sets.length; start += size) {
    const chunk = sets.slice(start, start + size);
    const thumbs = await quadrangulateBatch(chunk.map((set) => loopRequest(set.corners)), {signal});
    if (thumbs.aborted || state.alternativesFor !== key || !thumbs.ok) return;
    thumbs.entries.forEach((entry, k) => {
      if (entry.ok) drawThumbnail(items[start + k].querySelector('svg'), entry.body);
    });
  }
}

function loopAlternativeItem(set, index, count) {
  const li = document.createElement('li');
  const button = document.createElement('button');
  button.type = 'button';
  button.className = 'alternative loop-alternative';
  button.dataset.index = String(index);
  button.dataset.corners = set.corners.join(',');
  const title = `corners ${index + 1} of ${count} · N = ${set.corners.length}`;
  const sides = `sides ${(set.sides || []).join(', ')}`;
  const score = scoreText(set.score);
  button.setAttribute('aria-label', `${title}, ${sides}${score ? `, ${score}` : ''}`);
  const svg = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
  svg.setAttribute('class', 'thumb');
  svg.setAttribute('aria-hidden', 'true');
  const text = document.createElement('span');
  text.className = 'alt-text';
  const strong = document.createElement('strong');
  const rank = document.createElement('span');
  rank.className = 'rank';
  rank.textContent = `${index + 1}`;
  strong.append(rank, document.createTextNode(`N = ${set.corners.length}`));
  const sidesLine = document.createElement('span');
  sidesLine.className = 'alt-ranking';
  sidesLine.textContent = sides;
  text.append(strong, sidesLine);
  if (score) {
    const q = document.createElement('span');
    q.className = 'alt-quality alt-score';
    q.textContent = score;
    text.append(q);
  }
  const small = document.createElement('small');
  small.textContent = `at loop points ${set.corners.join(', ')}`;
  text.append(small);
  button.append(svg, text);
  button.addEventListener('click', () => pickLoopAlternative(index));
  li.appendChild(button);
  return li;
}

function markCurrentLoopAlternative() {
  const current = state.loopChoice ? state.loopChoice.corners.join(',') : null;
  document.querySelectorAll('#alternatives .loop-alternative').forEach((button) => {
    button.setAttribute('aria-pressed', String(current !== null && button.dataset.corners === current));
  });
}

/** Fixes the corners of a listed set: the request carries them as `corners`. */
async function pickLoopAlternative(index) {
  const set = state.alternatives[index];
  if (!set || !state.loop) return;
  state.loopPicked = set.corners.slice();
  clearTimeout(editTimer);
  editController?.abort();
  const seq = ++editSeq;
  setStatus('computing…');
  const body = loopRequest(state.loopPicked);
  const answer = await quadrangulate({...body, controls: true});
  if (seq !== editSeq) return;
  setStatus('');
  if (!answer.ok) {
    showError(answer.error, false);
    return;
  }
  accept(answer.body, body);
}

// Drawing a loop on the canvas: clicks place vertices (a polygon; a click on the first one or
// Enter closes it), a drag draws a freehand stroke (closed when the pointer is let go).

const FREEHAND_PIXELS = 6;   // a pointer that moves this far while down draws freehand
const CLOSE_PIXELS = 12;     // a click this close to the first vertex closes the polygon

function startStroke() {
  cancelStroke();
  state.stroke = {points: [], freehand: false, down: null, pointer: null};
  if (!state.frame) state.frame = frameAround({minX: -1.4, minY: -1.4, maxX: 1.4, maxY: 1.4});
  const svg = $('mesh');
  svg.setAttribute('viewBox', `${state.frame.x} ${state.frame.y} ${state.frame.size} ${state.frame.size}`);
  svg.replaceChildren();
  svg.classList.add('drawing');
  svg.classList.remove('stale');
  clearError();
  $('loop-hint').textContent = 'Click to place points, click the first one (or press Enter) to close; or drag to draw freehand. Escape cancels.';
  $('loop-close').disabled = true;
  drawStroke(svg, {points: [], frame: state.frame});
  svg.focus();
}

function cancelStroke() {
  if (!state.stroke) return;
  state.stroke = null;
  $('mesh').classList.remove('drawing');
  $('mesh').querySelector('g.stroke')?.remove();
  $('loop-close').disabled = true;
  $('loop-hint').textContent = 'Click points on the canvas and click the first one (or press Enter) to close the loop, or drag to draw it freehand. The server chooses the corners.';
}

function redrawStroke() {
  const st = state.stroke;
  const closing = st.points.length >= 3 && st.pointer && nearFirst(st.pointer);
  drawStroke($('mesh'), {points: st.points, pointer: st.freehand ? null : st.pointer, frame: state.frame, closing});
  $('loop-close').disabled = st.points.length < 3;
}

/** Screen pixels per world unit of the mesh SVG. */
function pixelsPerUnit() {
  const box = $('mesh').getBoundingClientRect();
  return box.width / state.frame.size;
}

function nearFirst(p) {
  const first = state.stroke.points[0];
  return first && Math.hypot(p[0] - first[0], p[1] - first[1]) * pixelsPerUnit() < CLOSE_PIXELS;
}

function closeStroke() {
  const st = state.stroke;
  if (!st) return;
  let points = st.points.slice();
  const edges = Number($('loop-edges').value) || 32;
  if (st.freehand) {
    if (points.length < 8) return;
    cancelStroke();
    setLoop({kind: 'smooth', control: points, edges}, {frame: false});
    return;
  }
  if (points.length < 3) return;
  cancelStroke();
  points = points.map((p) => [Number(p[0].toFixed(4)), Number(p[1].toFixed(4))]);
  setLoop({kind: 'polygon', control: points, edges: Math.max(edges, points.length)}, {frame: false});
}

function setupLoopEditing() {
  const svg = $('mesh');
  let drag = null;  // {handle (ordinal), pointerId, start, moved}
  svg.addEventListener('pointerdown', (event) => {
    if (state.mode !== 'loop') return;
    const world = pointerToWorld(svg, event);
    if (!world) return;
    if (state.stroke) {
      event.preventDefault();
      svg.setPointerCapture(event.pointerId);
      state.stroke.down = {x: event.clientX, y: event.clientY, pointerId: event.pointerId, world, raw: [world]};
      return;
    }
    const target = event.target.closest && event.target.closest('.loop-point');
    if (!target || !state.loop) return;
    event.preventDefault();
    const index = Number(target.dataset.index);
    const handle = loopPoints(state.loop).handles.indexOf(index);
    drag = {handle, pointerId: event.pointerId, start: [event.clientX, event.clientY], moved: false};
    state.dragging = drag;
    svg.setPointerCapture(event.pointerId);
    svg.classList.add('dragging');
  });
  svg.addEventListener('pointermove', (event) => {
    if (state.mode !== 'loop') return;
    const world = pointerToWorld(svg, event);
    if (!world) return;
    const st = state.stroke;
    if (st) {
      st.pointer = world;
      const down = st.down;
      if (down && event.pointerId === down.pointerId) {
        down.raw.push(world);
        if (!st.freehand && st.points.length === 0 && Math.hypot(event.clientX - down.x, event.clientY - down.y) > FREEHAND_PIXELS) {
          st.freehand = true;
        }
        if (st.freehand) st.points = down.raw.slice();
      }
      redrawStroke();
      return;
    }
    if (!drag || event.pointerId !== drag.pointerId) return;
    if (!drag.moved && Math.hypot(event.clientX - drag.start[0], event.clientY - drag.start[1]) < 3) return;
    drag.moved = true;
    const p = [Number(world[0].toFixed(4)), Number(world[1].toFixed(4))];
    state.loop.control[drag.handle] = p;
    state.loopPicked = null;
    drawLoopOver(false);
    scheduleUpdate(DRAG_DELAY_MS);
  });
  const end = (event) => {
    if (state.mode !== 'loop') return;
    const st = state.stroke;
    if (st && st.down && event.pointerId === st.down.pointerId) {
      const world = pointerToWorld(svg, event) || st.down.world;
      st.down = null;
      if (st.freehand) {
        closeStroke();
      } else if (st.points.length >= 3 && nearFirst(world)) {
        closeStroke();
      } else {
        st.points.push([Number(world[0].toFixed(4)), Number(world[1].toFixed(4))]);
        redrawStroke();
      }
      return;
    }
    if (!drag || event.pointerId !== drag.pointerId) return;
    const {handle, moved} = drag;
    drag = null;
    state.dragging = null;
    svg.classList.remove('dragging');
    if (svg.hasPointerCapture(event.pointerId)) svg.releasePointerCapture(event.pointerId);
    if (!moved) {
      // A click on a point fixes it as a corner, or frees it.
      if (state.loopPins.has(handle)) state.loopPins.delete(handle); else state.loopPins.add(handle);
      state.loopPicked = null;
      $('loop-unpin').disabled = state.loopPins.size === 0;
      drawLoopOver(false);
    }
    update();
  };
  svg.addEventListener('pointerup', end);
  svg.addEventListener('pointercancel', (event) => {
    if (state.stroke && state.stroke.down) state.stroke.down = null;
    end(event);
  });
  // A focused loop point: the arrow keys move it (Shift: larger steps), Enter or Space fixes
  // it as a corner or frees it.
  svg.addEventListener('keydown', (event) => {
    if (state.mode !== 'loop' || state.stroke || !state.loop || !state.frame) return;
    const target = event.target.closest && event.target.closest('.loop-point');
    if (!target) return;
    const index = Number(target.dataset.index);
    const handle = loopPoints(state.loop).handles.indexOf(index);
    if (handle < 0) return;
    const step = state.frame.size * (event.shiftKey ? 0.05 : 0.01);
    const moves = {ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step]};
    if (moves[event.key]) {
      const p = state.loop.control[handle];
      state.loop.control[handle] = [Number((p[0] + moves[event.key][0]).toFixed(4)), Number((p[1] + moves[event.key][1]).toFixed(4))];
      state.loopPicked = null;
      scheduleUpdate(DRAG_DELAY_MS);
    } else if (event.key === 'Enter' || event.key === ' ') {
      if (state.loopPins.has(handle)) state.loopPins.delete(handle); else state.loopPins.add(handle);
      state.loopPicked = null;
      $('loop-unpin').disabled = state.loopPins.size === 0;
      update();
    } else {
      return;
    }
    event.preventDefault();
    drawLoopOver(false);
    refocusLoopPoint(index);
  });
  svg.addEventListener('keydown', (event) => {
    if (state.mode !== 'loop' || !state.stroke) return;
    if (event.key === 'Enter') closeStroke();
    else if (event.key === 'Escape') {
      cancelStroke();
      if (state.loop) {
        drawLoopOnly();
        update();
      }
    } else if (event.key === 'Backspace' && !state.stroke.freehand) {
      state.stroke.points.pop();
      redrawStroke();
    } else return;
    event.preventDefault();
  });
}

function setupLoopControls() {
  const preset = $('loop-preset');
  preset.replaceChildren(new Option('–', ''), ...Object.entries(PRESETS).map(([key, p]) => new Option(p.label, key)));
  preset.addEventListener('change', () => {
    const p = PRESETS[preset.value];
    if (p) setLoop(p.make());
  });
  const n = $('loop-n');
  n.replaceChildren(new Option('any (the server chooses)', ''), ...Array.from({length: 15}, (_, i) => new Option(String(i + 2), String(i + 2))));
  n.addEventListener('change', () => {
    state.loopN = n.value ? Number(n.value) : null;
    state.loopPicked = null;
    update();
  });
  $('loop-edges').addEventListener('change', () => setLoopEdges(Number($('loop-edges').value)));
  $('loop-draw').addEventListener('click', startStroke);
  $('loop-close').addEventListener('click', closeStroke);
  $('loop-unpin').addEventListener('click', () => {
    state.loopPins = new Set();
    state.loopPicked = null;
    $('loop-unpin').disabled = true;
    update();
  });
  for (const id of ['mode-sides', 'mode-loop']) $(id).addEventListener('change', (e) => setMode(e.target.value));
}

// ---------- downloads ----------

/** The OBJ or SVG of exactly what is shown: its layout, corners and options. */
async function download(format) {
  if (!state.result) return;
  const body = {...shownPatch(), ...optionsFor('quadrangulate')};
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

/**
 * #sides=8,6,4,10, the custom corners (&corners=x,y,z;x,y,z;...) and the choices that differ from
 * their defaults (&prefer=quality, ...): a reload or a shared link shows the same patch.
 */
function writeHash() {
  const params = [];
  if (state.mode === 'loop' && state.loop) {
    params.push(`loop=${state.loop.kind}`, `edges=${state.loop.edges}`, `points=${state.loop.control.map((p) => p.join(',')).join(';')}`);
    if (state.loopPins.size) params.push(`pins=${[...state.loopPins].sort((a, b) => a - b).join(',')}`);
    if (state.loopN) params.push(`n=${state.loopN}`);
  } else {
    params.push(`sides=${state.sides.join(',')}`);
  }
  if (state.mode === 'sides' && state.corners) params.push(`corners=${state.corners.map((c) => c.map((t) => String(t)).join(',')).join(';')}`);
  for (const [name, option] of Object.entries(OPTIONS)) {
    const value = state.options[name];
    if (value !== option.default) params.push(`${name}=${value}`);
  }
  const hash = `#${params.join('&')}`;
  if (location.hash !== hash) history.replaceState(null, '', hash);
}

/** The sides of the URL (null when it names none), after its choices and corners are applied. */
function readHash() {
  const params = new URLSearchParams(location.hash.replace(/^#/, ''));
  for (const [name, option] of Object.entries(OPTIONS)) {
    const value = params.get(name);
    if (value && Object.hasOwn(option.labels, value)) state.options[name] = value;
  }
  if (readLoopHash(params)) return null;
  const raw = params.get('sides');
  if (!raw || !/^[0-9,]+$/.test(raw)) return null;
  const sides = raw.split(',').filter(Boolean).map(Number);
  if (sides.length < 2 || sides.length > HASH_MAX_SIDES) return null;
  // Corners only with as many points as sides, each two or three finite numbers.
  const corners = (params.get('corners') || '').split(';').filter(Boolean).map((c) => c.split(',').map(Number));
  if (corners.length === sides.length && corners.every((c) => (c.length === 2 || c.length === 3) && c.every(Number.isFinite))) {
    state.corners = corners.map((c) => [c[0], c[1], c[2] || 0]);
  }
  return sides;
}

/** A free loop in the URL (#loop=polygon|smooth&edges=n&points=x,y;...&pins=k,...&n=N). */
function readLoopHash(params) {
  const kind = params.get('loop');
  if (kind !== 'polygon' && kind !== 'smooth') return false;
  const control = (params.get('points') || '').split(';').filter(Boolean).map((c) => c.split(',').map(Number));
  const edges = Number(params.get('edges'));
  if (control.length < 3 || control.length > 2000 || !control.every((c) => c.length === 2 && c.every(Number.isFinite))) return false;
  if (!Number.isInteger(edges) || edges < 3 || edges > 2000 || (kind === 'polygon' && edges < control.length)) return false;
  state.mode = 'loop';
  state.loop = {kind, control, edges: kind === 'smooth' ? control.length : edges};
  const handles = loopPoints(state.loop).handles.length;
  state.loopPins = new Set((params.get('pins') || '').split(',').filter(Boolean).map(Number).filter((k) => Number.isInteger(k) && k >= 0 && k < handles));
  const n = Number(params.get('n'));
  if (Number.isInteger(n) && n >= 2 && n <= 16) state.loopN = n;
  return true;
}

// ---------- start ----------

/**
 * The side counts and batch limits of this server: runtime settings (--max-sides, ...), stated
 * by GET /v1/limits. Without an answer the defaults stay; the first update shows what is wrong.
 */
async function loadSideRange() {
  const answer = await getJson('/v1/limits');
  if (!answer.ok) return;
  const body = answer.body;
  if (Number.isInteger(body.max_sides) && body.max_sides >= state.minSides) state.maxSides = body.max_sides;
  for (const name of ['max_total', 'max_batch', 'batch_budget']) {
    if (typeof body[name] === 'number' && body[name] > 0) state.limits[name] = body[name];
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
  const ranging = loadSideRange().then(() => {
    showSideRange();
    $('side-count').dataset.range = 'true';
  });
  showSideRange();
  const count = $('side-count');
  const fromHash = readHash();
  if (fromHash) state.sides = fromHash;
  renderChoices();
  renderSideInputs();
  setupLoopControls();
  setupLoopEditing();
  showMode();
  if (state.mode === 'loop') {
    $('loop-edges').value = String(state.loop.edges);
    if (state.loopN) $('loop-n').value = String(state.loopN);
    $('loop-unpin').disabled = state.loopPins.size === 0;
    state.frame = frameAround(bounds(loopPoints(state.loop).points));
    drawLoopOnly();
  }
  count.addEventListener('input', () => onSideCount(false));
  count.addEventListener('change', () => {
    onSideCount(true);
    count.value = String(state.sides.length);
  });
  for (const name of Object.keys(OPTIONS)) $(`choice-${name}`).addEventListener('change', () => onChoice(name));
  $('reset-corners').addEventListener('click', () => {
    state.corners = null;
    state.frame = null;
    update();
  });
  $('download-obj').addEventListener('click', () => download('obj'));
  $('download-svg').addEventListener('click', () => download('svg'));
  setupCornerDragging();
  await Promise.all([update(), ranging]);
}

window.addEventListener('unhandledrejection', (event) => {
  // Every API call resolves; anything reaching here is a bug worth showing, not hiding.
  showError({code: 'internal', message: `editor error: ${event.reason}`}, false);
});

start();
