// The network page: an OBJ cage -> POST /v1/network -> the welded quad mesh in 3D, the count
// of every curve, + / - on a picked curve (sent as `fixed` with the answer's counts as
// `previous`, so the server moves as few other curves as it can), the quality of the mesh.
//   POST /v1/network              the counts, the mesh, the patches, the quality
//   POST /v1/network?format=obj   the download

import {fetchFormat, postJson} from './api.js';
import {NetworkView} from './network_view.js';
import {ObjError, cageCurves, compactCage, curveKey, parseObj} from './obj.js';

const LENGTH_DELAY_MS = 200;  // debounce of the edge-length slider
const LIST_LIMIT = 500;       // rows of the curve and patch lists at most (then the notable ones)

// The quality fields shown first, with their labels; any other number the server adds follows.
const QUALITY_FIELDS = [
  ['min_scaled_jacobian', 'min scaled Jacobian', 3],
  ['mean_scaled_jacobian', 'mean scaled Jacobian', 3],
  ['poor_quads', 'poor quads'],
  ['free_poor_quads', 'free poor quads'],
  ['inverted_quads', 'folds (inverted)'],
  ['forced_nonconvex_quads', 'non-convex at reflex corners'],
  ['straight_corners', 'straight corners'],
  ['max_valence', 'max valence'],
  ['irregular_vertices', 'irregular vertices'],
  ['triangles', 'triangles'],
];

const $ = (id) => document.getElementById(id);

const state = {
  name: '',
  cage: null,          // {vertices, faces}
  curves: [],          // [{key, ends, patches, length}]
  meanLength: 1,
  pins: new Map(),     // key -> count the user fixed
  answer: null,        // the last good answer
  counts: new Map(),   // key -> {count, target} of the last good answer
  selected: null,
  changed: new Set(),  // curves the last +/- moved besides the picked one
  lastChange: '',
};

let view = null;
let seq = 0;
let controller = null;
let lengthTimer = 0;

// ---------- the cage ----------

function loadCageText(text, name) {
  let parsed, skipped;
  try {
    const raw = parseObj(text);
    skipped = Object.entries(raw.skipped).map(([k, n]) => `${n} ${k}`).join(', ');
    parsed = compactCage(raw);
  } catch (e) {
    showError({code: 'invalid_obj', message: e instanceof ObjError ? `${name}: ${e.message}` : `${name}: ${e}`});
    return false;
  }
  const curves = cageCurves(parsed.faces).map((c) => {
    const [a, b] = c.ends.map((i) => parsed.vertices[i]);
    return {...c, key: curveKey(...c.ends), length: Math.hypot(a[0] - b[0], a[1] - b[1], (a[2] || 0) - (b[2] || 0))};
  });
  state.name = name;
  state.cage = {vertices: parsed.vertices, faces: parsed.faces};
  state.curves = curves;
  state.meanLength = curves.reduce((s, c) => s + c.length, 0) / Math.max(1, curves.length) || 1;
  state.pins = new Map();
  state.answer = null;
  state.counts = new Map();
  state.selected = null;
  state.changed = new Set();
  state.lastChange = '';
  const sizes = parsed.faces.map((f) => f.length);
  $('cage-info').textContent = `${name}: ${parsed.vertices.length} vertices, ${parsed.faces.length} patches ` +
    `(${Math.min(...sizes)} to ${Math.max(...sizes)} sides), ${curves.length} curves` +
    `${parsed.dropped ? `; ${parsed.dropped} unused vertices left out` : ''}${skipped ? `; skipped ${skipped}` : ''}`;
  $('cage-info').dataset.patches = String(parsed.faces.length);
  $('cage-info').dataset.curves = String(curves.length);
  view.setCage(state.cage, curves);
  $('edge-length').disabled = false;
  $('edge-length').value = '-2';
  showLength();
  renderPins();
  renderCurve();
  clearError();
  send({});
  return true;
}

async function loadFile(file) {
  if (!file) return;
  let text;
  try {
    text = await file.text();
  } catch (e) {
    showError({code: 'invalid_obj', message: `cannot read ${file.name}: ${e}`});
    return;
  }
  loadCageText(text, file.name);
}

async function loadExample(url) {
  if (!url) return;
  let response;
  try {
    response = await fetch(url);
  } catch {
    showError({code: 'network', message: 'cannot reach the quadpatch server; is it still running?'});
    return;
  }
  if (!response.ok) {
    showError({code: `http_${response.status}`, message: `cannot load ${url}`});
    return;
  }
  loadCageText(await response.text(), url.split('/').pop());
}

function setupDrop() {
  const drop = $('drop');
  $('cage-file').addEventListener('change', (e) => loadFile(e.target.files[0]));
  for (const name of ['dragenter', 'dragover']) {
    drop.addEventListener(name, (e) => {
      e.preventDefault();
      drop.classList.add('over');
    });
  }
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    loadFile(e.dataTransfer && e.dataTransfer.files[0]);
  });
  // A file dropped anywhere else on the page is not opened by the browser in place of it.
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    if (!drop.contains(e.target)) loadFile(e.dataTransfer && e.dataTransfer.files[0]);
  });
}

// ---------- the edge length ----------

/** The slider is log2 of edge length / mean curve length: -2 is four edges on a mean curve. */
function edgeLength() {
  const l = state.meanLength * 2 ** Number($('edge-length').value);
  return Number(l.toPrecision(4));
}

function showLength() {
  const l = edgeLength();
  const perCurve = state.meanLength / l;
  $('edge-length-value').textContent = `${l} (about ${perCurve < 10 ? perCurve.toFixed(1) : Math.round(perCurve)} per mean curve)`;
  $('edge-length-value').dataset.value = String(l);
}

// ---------- requests ----------

function request(extra = {}) {
  const body = {vertices: state.cage.vertices, patches: state.cage.faces, edge_length: edgeLength()};
  const regularity = $('regularity').value.trim();
  if (regularity !== '' && Number.isFinite(Number(regularity))) body.regularity = Number(regularity);
  if (state.pins.size) body.fixed = [...state.pins].map(([key, count]) => ({ends: endsOf(key), count}));
  return {...body, ...extra};
}

const endsOf = (key) => key.split('-').map(Number);

/**
 * Sends the cage; `previous` (the counts to stay close to) after a +/-; `change` describes it.
 * On an error the pins are put back as `restorePins` says, and the last good answer stays.
 */
async function send({previous = null, change = null, restorePins = null}) {
  controller?.abort();
  controller = new AbortController();
  const mine = ++seq;
  setStatus('computing…');
  const body = request(previous ? {previous} : {});
  const answer = await postJson('/v1/network', body, {signal: controller.signal});
  if (answer.aborted || mine !== seq) return;
  setStatus('');
  if (!answer.ok) {
    if (restorePins) state.pins = restorePins;
    renderPins();
    showError(answer.error);
    return;
  }
  accept(answer.body, previous, change);
}

function accept(body, previous, change) {
  clearError();
  const before = state.counts;
  state.answer = body;
  state.counts = new Map(body.counts.map((c) => [curveKey(...c.ends), {count: c.count, target: c.target}]));
  state.changed = new Set();
  if (previous && change) {
    for (const [key, c] of state.counts) {
      if (key !== change.key && before.has(key) && before.get(key).count !== c.count) state.changed.add(key);
    }
    const others = state.changed.size;
    state.lastChange = `${change.ends.join('–')} ${change.from} → ${change.to}; ` +
      `${others === 0 ? 'no other curve changed' : `${others} other curve${others === 1 ? '' : 's'} changed`}`;
  } else {
    state.lastChange = '';
  }
  const patchFaces = (body.patches || []).map((p) => faceIds(p.faces));
  view.setMesh(body.mesh, patchFaces);
  view.setCounts(state.counts, {selected: state.selected, changed: state.changed});
  $('download-obj').disabled = false;
  renderSummary();
  renderQuality(body.quality);
  renderPatches(body.patches || []);
  renderCurveRows();
  renderCurve();
  renderPins();
  $('view').dataset.answer = String(seq);
}

/** The mesh faces of a patch: the answer gives them as [first face, face count]. */
function faceIds(range) {
  if (!Array.isArray(range) || range.length !== 2) return [];
  return Array.from({length: Math.max(0, range[1])}, (_, k) => range[0] + k);
}

// ---------- picking and +/- ----------

function pick(key) {
  state.selected = key;
  view.select(key);
  renderCurve();
  renderCurveRows();
}

function step(delta) {
  const key = state.selected;
  const current = state.counts.get(key);
  if (!key || !current) return;
  const to = current.count + delta;
  if (to < 1) return;
  const restorePins = new Map(state.pins);
  state.pins.set(key, to);
  const previous = [...state.counts].map(([k, c]) => ({ends: endsOf(k), count: c.count}));
  send({previous, change: {key, ends: endsOf(key), from: current.count, to}, restorePins});
}

// ---------- panels ----------

function renderCurve() {
  const key = state.selected;
  const curve = state.curves.find((c) => c.key === key);
  $('curve-none').hidden = Boolean(curve);
  $('curve-detail').hidden = !curve;
  if (!curve) return;
  const n = state.counts.get(key);
  $('curve-ends').textContent = `curve ${curve.ends[0]}–${curve.ends[1]}`;
  $('curve-patches').textContent = curve.patches.length === 1 ? `(boundary of patch ${curve.patches[0]})` :
    `(between patches ${curve.patches.join(' and ')})`;
  $('curve-count').textContent = n ? String(n.count) : '–';
  $('curve-count').dataset.value = n ? String(n.count) : '';
  $('curve-target').textContent = n ? n.target.toFixed(2) : '–';
  $('count-minus').disabled = !n || n.count <= 1;
  $('count-plus').disabled = !n;
  $('curve-pinned').textContent = state.pins.has(key) ? `fixed at ${state.pins.get(key)}` : 'free: the server chooses its count';
}

function renderPins() {
  const list = $('pins');
  list.replaceChildren(...[...state.pins].map(([key, count]) => {
    const li = document.createElement('li');
    li.dataset.curve = key;
    const label = document.createElement('button');
    label.type = 'button';
    label.className = 'pin-label';
    label.textContent = `${endsOf(key).join('–')} = ${count}`;
    label.addEventListener('click', () => pick(key));
    const remove = document.createElement('button');
    remove.type = 'button';
    remove.className = 'unpin';
    remove.textContent = '×';
    remove.setAttribute('aria-label', `unfix curve ${endsOf(key).join('–')}`);
    remove.addEventListener('click', () => {
      state.pins.delete(key);
      renderPins();
      send({});
    });
    li.append(label, remove);
    return li;
  }));
  $('pins-empty').hidden = state.pins.size > 0;
  $('unpin-all').disabled = state.pins.size === 0;
}

function renderSummary() {
  const a = state.answer;
  $('n-curves').textContent = String(a.counts.length);
  $('n-patches').textContent = String(state.cage.faces.length);
  $('deviation').textContent = a.deviation.toFixed(3);
  $('deviation').dataset.value = String(a.deviation);
  $('optimal').textContent = a.optimal ? 'yes (proven)' : 'no';
  $('optimal').dataset.value = String(a.optimal);
  const reg = a.regularity;
  $('regularity-row').hidden = !reg;
  if (reg) {
    $('regularity-info').textContent = `weight ${reg.weight}, irregularity ${fmt(reg.irregularity, 3)}` +
      `${typeof reg.gap === 'number' ? `, gap ${fmt(reg.gap, 3)}` : ''}${reg.time_limit_ms ? ` (within ${reg.time_limit_ms} ms)` : ''}`;
  }
  $('last-change').textContent = state.lastChange || '–';
  $('last-change').dataset.changed = String(state.changed.size);
  $('n-quads').textContent = String(a.mesh.faces.length);
  $('n-vertices').textContent = String(a.mesh.vertices.length);
}

const fmt = (v, digits) => (typeof v !== 'number' ? String(v) : digits ? (Math.abs(v) < 5e-4 ? 0 : v).toFixed(digits) : String(v));

function renderQuality(q) {
  $('quality').hidden = !q;
  if (!q) return;
  const known = new Set(QUALITY_FIELDS.map(([f]) => f));
  const rows = QUALITY_FIELDS.filter(([f]) => typeof q[f] === 'number');
  for (const [f, v] of Object.entries(q)) if (!known.has(f) && typeof v === 'number') rows.push([f, f.replaceAll('_', ' ')]);
  $('quality-list').replaceChildren(...rows.map(([field, label, digits]) => {
    const div = document.createElement('div');
    const dt = document.createElement('dt');
    dt.textContent = label;
    const dd = document.createElement('dd');
    dd.dataset.field = field;
    dd.dataset.value = String(q[field]);
    dd.textContent = fmt(q[field], digits);
    const bad = (field === 'min_scaled_jacobian' && q[field] < 0.2) || (field === 'max_valence' && q[field] > 5) ||
      (['poor_quads', 'inverted_quads', 'free_poor_quads'].includes(field) && q[field] > 0);
    dd.classList.toggle('warn', bad);
    div.append(dt, dd);
    return div;
  }));
  // valences[k]: the vertices (other than the cage's) with k edges, a border one counted + 1.
  if (Array.isArray(q.valences)) {
    const div = document.createElement('div');
    div.className = 'wide';
    const dt = document.createElement('dt');
    dt.textContent = 'valences (vertices of valence k)';
    const dd = document.createElement('dd');
    dd.dataset.field = 'valences';
    dd.dataset.value = JSON.stringify(q.valences);
    dd.textContent = q.valences.map((n, k) => [k, n]).filter(([, n]) => n > 0).map(([k, n]) => `${k}: ${n}`).join(' · ') || '–';
    div.append(dt, dd);
    $('quality-list').appendChild(div);
  }
}

/** "pattern 3 (permutation 1)" or "decomposition, 3 parts": what a patch's layout is. */
function layoutName(layout) {
  if (!layout) return '';
  if (layout.kind === 'decomposition') {
    const parts = Array.isArray(layout.parts) ? `, ${layout.parts.length} parts` : '';
    return `decomposition${parts}`;
  }
  if (layout.kind === 'pattern' && Number.isInteger(layout.id)) return `pattern ${layout.id} (permutation ${layout.permutation})`;
  return layout.kind || '';
}

function renderPatches(patches) {
  const shown = patches.slice(0, LIST_LIMIT);
  const more = patches.length - shown.length;
  $('patches').replaceChildren(...shown.map((p, i) => {
    const li = document.createElement('li');
    li.dataset.patch = String(i);
    li.tabIndex = 0;
    const sides = Array.isArray(p.sides) ? p.sides : [];
    const q = p.quality || {};
    const parts = [`${sides.length} sides: ${sides.join(', ')}`];
    const name = layoutName(p.layout);
    if (name) parts.push(name);
    if (typeof q.min_scaled_jacobian === 'number') parts.push(`min SJ ${fmt(q.min_scaled_jacobian, 2)}`);
    li.textContent = `patch ${i} · ${parts.join(' · ')}`;
    const on = () => view.showPatch(i);
    const off = () => view.showPatch(-1);
    li.addEventListener('pointerenter', on);
    li.addEventListener('pointerleave', off);
    li.addEventListener('focus', on);
    li.addEventListener('blur', off);
    return li;
  }), ...(more > 0 ? [Object.assign(document.createElement('li'), {className: 'hint', textContent: `and ${more} more`})] : []));
}

function renderCurveRows() {
  // A large cage lists the picked, fixed and moved curves only.
  const many = state.curves.length > LIST_LIMIT;
  const listed = many ? state.curves.filter((c) => c.key === state.selected || state.pins.has(c.key) || state.changed.has(c.key)) : state.curves;
  const rows = listed.map((c) => {
    const n = state.counts.get(c.key);
    const tr = document.createElement('tr');
    tr.dataset.curve = c.key;
    tr.classList.toggle('selected', c.key === state.selected);
    tr.classList.toggle('changed', state.changed.has(c.key));
    const th = document.createElement('th');
    th.scope = 'row';
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'curve-pick';
    b.textContent = `${c.ends[0]}–${c.ends[1]}${state.pins.has(c.key) ? ' (fixed)' : ''}`;
    b.addEventListener('click', () => pick(c.key));
    th.appendChild(b);
    const count = document.createElement('td');
    count.className = 'value';
    count.textContent = n ? String(n.count) : '–';
    const target = document.createElement('td');
    target.textContent = n ? n.target.toFixed(2) : '–';
    tr.append(th, count, target);
    return tr;
  });
  if (many) {
    const tr = document.createElement('tr');
    const td = document.createElement('td');
    td.colSpan = 3;
    td.className = 'hint';
    td.textContent = `${state.curves.length} curves: the picked, fixed and moved ones are listed`;
    tr.appendChild(td);
    rows.push(tr);
  }
  $('curve-rows').replaceChildren(...rows);
}

function setStatus(text) {
  $('status').textContent = text;
}

function showError(error) {
  $('error').hidden = false;
  $('error-code').textContent = error.code;
  $('error-text').textContent = error.message;
}

function clearError() {
  $('error').hidden = true;
}

// ---------- the download ----------

async function download() {
  if (!state.answer) return;
  const previous = [...state.counts].map(([k, c]) => ({ends: endsOf(k), count: c.count}));
  // The shown counts, all fixed: the OBJ is exactly the mesh on the screen.
  const answer = await fetchFormat('/v1/network', {...request(), fixed: previous}, 'obj');
  if (!answer.ok) {
    showError(answer.error);
    return;
  }
  const url = URL.createObjectURL(new Blob([answer.text], {type: answer.type}));
  const a = document.createElement('a');
  a.href = url;
  a.download = `${state.name.replace(/\.obj$/i, '') || 'cage'}-quads.obj`;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

// ---------- start ----------

function start() {
  view = new NetworkView($('view'), {onPick: pick});
  setupDrop();
  $('example').addEventListener('change', (e) => loadExample(e.target.value));
  $('edge-length').addEventListener('input', () => {
    showLength();
    clearTimeout(lengthTimer);
    setStatus('computing…');
    lengthTimer = setTimeout(() => send({}), LENGTH_DELAY_MS);
  });
  $('regularity').addEventListener('change', () => {
    if (state.cage) send({});
  });
  $('count-plus').addEventListener('click', () => step(+1));
  $('count-minus').addEventListener('click', () => step(-1));
  $('unpin-all').addEventListener('click', () => {
    state.pins = new Map();
    renderPins();
    send({});
  });
  $('download-obj').addEventListener('click', download);
  document.addEventListener('keydown', (e) => {
    if (!state.selected || e.target.closest('input, select, textarea')) return;
    if (e.key === '+' || e.key === '=') step(+1);
    if (e.key === '-') step(-1);
    if (e.key === 'Escape') pick(null);
  });
  // The hook the browser test uses to find where a curve is drawn.
  window.quadpatchNetwork = {view, state};
  const fromHash = new URLSearchParams(location.hash.replace(/^#/, '')).get('example');
  if (fromHash && /^[a-z0-9-]+$/.test(fromHash)) {
    $('example').value = `examples/${fromHash}.obj`;
    loadExample(`examples/${fromHash}.obj`);
  }
}

window.addEventListener('unhandledrejection', (event) => {
  showError({code: 'internal', message: `page error: ${event.reason}`});
});

start();
