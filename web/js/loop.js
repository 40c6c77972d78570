// The free loop of the editor: a closed polyline without sides, whose corners the server
// chooses. A loop is kept as the shape the user made and the number of edges wanted:
//   polygon: clicked (or preset) vertices, kept exactly; each segment gets edges in proportion
//            to its length; the vertices are the handles.
//   smooth:  a freehand stroke (or a round preset) resampled evenly by arc length; every loop
//            point is a handle.
// This module has the geometry and the drawing of the loop over the mesh; the editor sends it.

const SVG_NS = 'http://www.w3.org/2000/svg';
const fmt = (v) => (Math.round(v * 1e5) / 1e5).toString();

function el(name, attrs = {}) {
  const node = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  return node;
}

const round4 = (t) => Number(t.toFixed(4));

/** Length of the closed polyline's segment i -> i+1. */
function segment(points, i) {
  const a = points[i], b = points[(i + 1) % points.length];
  return Math.hypot(b[0] - a[0], b[1] - a[1]);
}

/** `n` points evenly spaced by arc length along a closed polyline, from its first point. */
export function resampleClosed(points, n) {
  const lengths = points.map((_, i) => segment(points, i));
  const total = lengths.reduce((a, b) => a + b, 0);
  if (!(total > 0) || n < 1) return points.map((p) => p.slice());
  const out = [];
  let seg = 0, start = 0;  // arc length at the start of segment `seg`
  for (let k = 0; k < n; ++k) {
    const s = (total * k) / n;
    while (seg < points.length - 1 && start + lengths[seg] < s) start += lengths[seg++];
    const a = points[seg], b = points[(seg + 1) % points.length];
    const t = lengths[seg] > 0 ? (s - start) / lengths[seg] : 0;
    out.push([round4(a[0] + t * (b[0] - a[0])), round4(a[1] + t * (b[1] - a[1]))]);
  }
  return out;
}

/**
 * The edges of each segment of a closed polygon for `n` edges in all: at least one each, the
 * rest in proportion to the lengths (largest remainders first).
 */
export function edgesPerSegment(vertices, n) {
  const m = vertices.length;
  const lengths = vertices.map((_, i) => segment(vertices, i));
  const total = lengths.reduce((a, b) => a + b, 0) || 1;
  const extra = Math.max(0, n - m);
  const shares = lengths.map((l) => (extra * l) / total);
  const counts = shares.map((s) => 1 + Math.floor(s));
  let left = extra - shares.reduce((a, s) => a + Math.floor(s), 0);
  const order = shares.map((s, i) => [s - Math.floor(s), i]).sort((a, b) => b[0] - a[0] || a[1] - b[1]);
  for (let k = 0; left > 0; ++k, --left) counts[order[k % m][1]]++;
  return counts;
}

/** The loop points of a polygon subdivided to `n` edges, and the loop index of each vertex. */
export function subdividePolygon(vertices, n) {
  const counts = edgesPerSegment(vertices, n);
  const points = [];
  const at = [];
  vertices.forEach((a, i) => {
    const b = vertices[(i + 1) % vertices.length];
    at.push(points.length);
    for (let k = 0; k < counts[i]; ++k) {
      const t = k / counts[i];
      points.push([round4(a[0] + t * (b[0] - a[0])), round4(a[1] + t * (b[1] - a[1]))]);
    }
  });
  return {points, at};
}

/** {points, handles}: the loop's points and the loop indices that can be dragged. */
export function loopPoints(loop) {
  if (loop.kind === 'polygon') {
    const {points, at} = subdividePolygon(loop.control, loop.edges);
    return {points, handles: at};
  }
  // A smooth loop's control is its points once resampled (setLoop and a change of edges do
  // that): a dragged point stays where it was dropped and the others do not move.
  const points = loop.control.length === loop.edges ? loop.control.map((p) => p.slice()) : resampleClosed(loop.control, loop.edges);
  return {points, handles: points.map((_, i) => i)};
}

/** Twice the signed area: > 0 for a counter-clockwise loop. */
export function signedArea2(points) {
  let s = 0;
  points.forEach((a, i) => {
    const b = points[(i + 1) % points.length];
    s += a[0] * b[1] - b[0] * a[1];
  });
  return s;
}

/** The loop counter-clockwise (the orientation the patch's sides run), the same shape. */
export function counterClockwise(points) {
  return signedArea2(points) < 0 ? [points[0], ...points.slice(1).reverse()] : points;
}

// ---------- presets: the holes of the comparison with Grid Fill, and a few more ----------

function regular(n, radius = 1, phase = Math.PI / 2) {
  return Array.from({length: n}, (_, k) => {
    const a = phase + (2 * Math.PI * k) / n;
    return [round4(radius * Math.cos(a)), round4(radius * Math.sin(a))];
  });
}

/** A dense outline of a polygon whose corners are rounded with arcs of radius r. */
function rounded(vertices, r, arcPoints = 10) {
  const out = [];
  vertices.forEach((v, i) => {
    const prev = vertices[(i + vertices.length - 1) % vertices.length];
    const next = vertices[(i + 1) % vertices.length];
    const u = [prev[0] - v[0], prev[1] - v[1]], w = [next[0] - v[0], next[1] - v[1]];
    const lu = Math.hypot(...u), lw = Math.hypot(...w);
    const nu = [u[0] / lu, u[1] / lu], nw = [w[0] / lw, w[1] / lw];
    const half = Math.acos(Math.max(-1, Math.min(1, nu[0] * nw[0] + nu[1] * nw[1]))) / 2;
    const d = r / Math.tan(half);  // from the vertex to the tangent points
    const bis = [nu[0] + nw[0], nu[1] + nw[1]];
    const lb = Math.hypot(...bis);
    const centre = [v[0] + (bis[0] / lb) * (r / Math.sin(half)), v[1] + (bis[1] / lb) * (r / Math.sin(half))];
    const p0 = [v[0] + nu[0] * d, v[1] + nu[1] * d], p1 = [v[0] + nw[0] * d, v[1] + nw[1] * d];
    let a0 = Math.atan2(p0[1] - centre[1], p0[0] - centre[0]);
    let a1 = Math.atan2(p1[1] - centre[1], p1[0] - centre[0]);
    while (a1 - a0 > Math.PI) a1 -= 2 * Math.PI;
    while (a0 - a1 > Math.PI) a1 += 2 * Math.PI;
    for (let k = 0; k <= arcPoints; ++k) {
      const a = a0 + ((a1 - a0) * k) / arcPoints;
      out.push([round4(centre[0] + r * Math.cos(a)), round4(centre[1] + r * Math.sin(a))]);
    }
  });
  return out;
}

export const PRESETS = {
  circle: {label: 'circle', make: () => ({kind: 'smooth', control: regular(96), edges: 32})},
  octagon: {label: 'octagon, 4 edges a side', make: () => ({kind: 'polygon', control: regular(8, 1, Math.PI / 8), edges: 32})},
  decagon: {label: 'decagon, 4 edges a side', make: () => ({kind: 'polygon', control: regular(10, 1, Math.PI / 10), edges: 40})},
  'rounded-triangle': {label: 'rounded triangle', make: () => ({kind: 'smooth', control: rounded(regular(3, 1.2, Math.PI / 2), 0.3), edges: 24})},
  'l-shape': {label: 'L, 16 edges', make: () => ({kind: 'polygon', control: [[-1, -1], [1, -1], [1, 0], [0, 0], [0, 1], [-1, 1]], edges: 16})},
  'rounded-rectangle': {label: 'rounded rectangle, elongated', make: () => ({kind: 'smooth', control: rounded([[-1.4, -0.6], [1.4, -0.6], [1.4, 0.6], [-1.4, 0.6]], 0.35), edges: 36})},
};

// ---------- drawing over the mesh ----------

/**
 * Draws the loop over the SVG the mesh is in: its outline (`outline`: while there is no mesh),
 * the handles (class "loop-point", data-index = loop index; "pinned" for corners the user
 * fixed), and the corners the server chose (class "loop-corner", data-index).
 */
export function drawLoop(svg, {points, handles, pins, chosen, frame, outline}) {
  svg.querySelector('g.loop')?.remove();
  const unit = frame.size / 100;
  const g = el('g', {class: 'loop'});
  if (outline && points.length > 1) {
    g.appendChild(el('polygon', {class: 'loop-line', points: points.map((p) => `${fmt(p[0])},${fmt(-p[1])}`).join(' ')}));
  }
  const chosenGroup = el('g', {class: 'loop-corners'});
  for (const i of chosen || []) {
    const p = points[i];
    if (!p) continue;
    chosenGroup.appendChild(el('circle', {class: 'loop-corner', cx: fmt(p[0]), cy: fmt(-p[1]), r: fmt(unit * 2.6), 'data-index': i}));
  }
  g.appendChild(chosenGroup);
  const small = handles.length > 24;
  const handleGroup = el('g', {class: 'loop-points'});
  for (const i of handles) {
    const p = points[i];
    const pinned = pins.has(i);
    const c = el('circle', {
      class: `loop-point${pinned ? ' pinned' : ''}`,
      cx: fmt(p[0]), cy: fmt(-p[1]), r: fmt(unit * (small ? 1.2 : 1.8)),
      tabindex: small ? -1 : 0,
      role: 'button',
      'data-index': i,
      'aria-label': `loop point ${i}${pinned ? ', a corner you fixed' : ''}: drag to move, click to ${pinned ? 'free' : 'fix as a corner'}`,
    });
    handleGroup.appendChild(c);
  }
  g.appendChild(handleGroup);
  svg.appendChild(g);
}

/** The stroke being drawn: the points so far and, for clicked vertices, a line to the pointer. */
export function drawStroke(svg, {points, pointer, frame, closing}) {
  svg.querySelector('g.stroke')?.remove();
  const unit = frame.size / 100;
  const g = el('g', {class: 'stroke'});
  const all = pointer ? [...points, pointer] : points;
  if (all.length > 1) g.appendChild(el('polyline', {class: 'stroke-line', points: all.map((p) => `${fmt(p[0])},${fmt(-p[1])}`).join(' ')}));
  points.forEach((p, i) => {
    g.appendChild(el('circle', {class: `stroke-point${i === 0 && closing ? ' closing' : ''}`, cx: fmt(p[0]), cy: fmt(-p[1]), r: fmt(unit * (i === 0 ? 2.2 : 1.4))}));
  });
  svg.appendChild(g);
}
