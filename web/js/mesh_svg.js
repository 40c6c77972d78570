// Draws a quadpatch result (mesh.vertices, mesh.faces, mesh.corners, mesh.sides,
// singularities, triangles, quality.poor_faces) as SVG. World coordinates are used directly, with y negated so that the
// patch appears as in the paper (y up); strokes do not scale with the view.

const SVG_NS = 'http://www.w3.org/2000/svg';

/** Fill colours of irregular vertices by valence: 3 blue and 5 yellow as in the paper. */
export const VALENCE_COLOURS = {2: '#1faa59', 3: '#2f6fdf', 5: '#f2c400', 6: '#e0441b'};
export const OTHER_VALENCE_COLOUR = '#9b30d9';

export function valenceColour(valence) {
  return VALENCE_COLOURS[valence] || OTHER_VALENCE_COLOUR;
}

function el(name, attrs = {}) {
  const node = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  return node;
}

const fmt = (v) => (Math.round(v * 1e5) / 1e5).toString();

/** Axis-aligned bounds of the x, y of some points. */
export function bounds(points) {
  let minX = Infinity, minY = Infinity, maxX = -Infinity, maxY = -Infinity;
  for (const p of points) {
    minX = Math.min(minX, p[0]);
    maxX = Math.max(maxX, p[0]);
    minY = Math.min(minY, p[1]);
    maxY = Math.max(maxY, p[1]);
  }
  if (!Number.isFinite(minX)) return {minX: -1, minY: -1, maxX: 1, maxY: 1};
  return {minX, minY, maxX, maxY};
}

/** A square view (in SVG units, y negated) around some bounds, with a relative margin. */
export function frameAround(b, margin = 0.12) {
  const size = Math.max(b.maxX - b.minX, b.maxY - b.minY, 1e-6);
  const cx = (b.minX + b.maxX) / 2, cy = (b.minY + b.maxY) / 2;
  const half = (size * (1 + 2 * margin)) / 2;
  return {x: cx - half, y: -cy - half, size: 2 * half};
}

/** True when the bounds lie inside the frame. */
export function frameContains(frame, b) {
  return b.minX >= frame.x && b.maxX <= frame.x + frame.size && -b.maxY >= frame.y && -b.minY <= frame.y + frame.size;
}

function facesPath(vertices, faces) {
  const parts = [];
  for (const f of faces) {
    if (!f) continue;
    // Quads, or the one triangle of an odd-loop fill.
    parts.push(f.map((i, k) => `${k ? 'L' : 'M'}${fmt(vertices[i][0])} ${fmt(-vertices[i][1])}`).join('') + 'Z');
  }
  return parts.join('');
}

function boundaryPath(vertices, sides) {
  return sides
    .map((side) => side.map((v, k) => `${k ? 'L' : 'M'}${fmt(vertices[v][0])} ${fmt(-vertices[v][1])}`).join(''))
    .join('');
}

const MARK_TITLES = {
  poor: 'poor quad: smallest corner scaled Jacobian below 0.2',
  nonconvex: 'non-convex: it alone fills a reflex boundary corner',
  inverted: 'fold: inverted quad',
};

/**
 * Replaces the content of `svg` by the mesh of `result`: one polygon per face (class "face",
 * its outline is the edges; "triangle" for the one triangle of an odd fill; marked faces get
 * "poor" and their kind from `marks`, a Map face id -> "poor" | "nonconvex" | "inverted", as
 * data-quality), the boundary, side numbers, irregular vertices coloured by valence and the
 * corners (class "corner", focusable, data-corner = index) on top.
 */
export function drawMesh(svg, result, frame, marks = new Map(), {corners: drawCorners = true} = {}) {
  const {vertices, faces, corners, sides} = result.mesh;
  svg.setAttribute('viewBox', `${fmt(frame.x)} ${fmt(frame.y)} ${fmt(frame.size)} ${fmt(frame.size)}`);
  svg.replaceChildren();
  const unit = frame.size / 100;

  const faceGroup = el('g', {class: 'faces'});
  const marked = [];
  for (let i = 0; i < faces.length; ++i) {
    const pts = faces[i].map((v) => `${fmt(vertices[v][0])},${fmt(-vertices[v][1])}`).join(' ');
    const kind = marks.get(i);
    const attrs = {class: 'face', points: pts, 'data-face': i};
    if (faces[i].length === 3) attrs.class += ' triangle';
    if (kind) {
      attrs.class += ` poor ${kind}`;
      attrs['data-quality'] = kind;
    }
    const polygon = el('polygon', attrs);
    if (kind) {
      const title = el('title');
      title.textContent = `face ${i}: ${MARK_TITLES[kind]}`;
      polygon.appendChild(title);
      marked.push(polygon);
    } else {
      faceGroup.appendChild(polygon);
    }
  }
  // Marked faces last, so that their outlines are not covered by their neighbours' edges.
  for (const polygon of marked) faceGroup.appendChild(polygon);
  svg.appendChild(faceGroup);
  svg.appendChild(el('path', {class: 'boundary', d: boundaryPath(vertices, sides)}));

  // Side numbers just outside the middle of each side, so the inputs can be matched to sides.
  const centre = vertices.reduce((acc, v) => [acc[0] + v[0], acc[1] + v[1]], [0, 0]).map((c) => c / vertices.length);
  const labels = el('g', {class: 'side-labels', 'aria-hidden': 'true'});
  sides.forEach((side, i) => {
    const mid = vertices[side[Math.floor(side.length / 2)]];
    const a = side.length % 2 ? mid : midpoint(vertices[side[side.length / 2 - 1]], mid);
    const dx = a[0] - centre[0], dy = a[1] - centre[1];
    const len = Math.hypot(dx, dy) || 1;
    const text = el('text', {
      x: fmt(a[0] + (dx / len) * unit * 5),
      y: fmt(-(a[1] + (dy / len) * unit * 5)),
      'font-size': fmt(unit * 4),
      'text-anchor': 'middle',
      'dominant-baseline': 'middle',
    });
    text.textContent = String(i);
    labels.appendChild(text);
  });
  svg.appendChild(labels);

  const singular = el('g', {class: 'singularities'});
  for (const s of result.singularities) {
    const v = vertices[s.vertex];
    const dot = el('circle', {
      class: 'singularity',
      cx: fmt(v[0]),
      cy: fmt(-v[1]),
      r: fmt(unit * 1.6),
      fill: valenceColour(s.valence),
      'data-valence': s.valence,
    });
    const title = el('title');
    title.textContent = `vertex ${s.vertex}: valence ${s.valence}`;
    dot.appendChild(title);
    singular.appendChild(dot);
  }
  svg.appendChild(singular);

  if (!drawCorners) return;
  const cornerGroup = el('g', {class: 'corners'});
  corners.forEach((vi, i) => {
    const v = vertices[vi];
    const c = el('circle', {
      class: 'corner',
      cx: fmt(v[0]),
      cy: fmt(-v[1]),
      r: fmt(unit * 2.2),
      tabindex: 0,
      role: 'button',
      'aria-label': `corner ${i} at ${v[0].toFixed(2)}, ${v[1].toFixed(2)}: drag or use the arrow keys to move it`,
      'data-corner': i,
    });
    cornerGroup.appendChild(c);
  });
  svg.appendChild(cornerGroup);
}

function midpoint(a, b) {
  return [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
}

/**
 * A small picture of a result for the alternatives list: faces as one path, the poor quads
 * (quality.poor_faces) and triangles filled apart, the boundary, singularities.
 */
export function drawThumbnail(svg, result) {
  const {vertices, faces, sides} = result.mesh;
  const frame = frameAround(bounds(vertices), 0.06);
  svg.setAttribute('viewBox', `${fmt(frame.x)} ${fmt(frame.y)} ${fmt(frame.size)} ${fmt(frame.size)}`);
  const poor = (result.quality && result.quality.poor_faces) || [];
  const triangles = result.triangles || [];
  svg.replaceChildren(
    el('path', {class: 'thumb-faces', d: facesPath(vertices, faces)}),
    el('path', {class: 'thumb-triangles', d: facesPath(vertices, triangles.map((i) => faces[i]))}),
    el('path', {class: 'thumb-poor', d: facesPath(vertices, poor.map((i) => faces[i]))}),
    el('path', {class: 'boundary', d: boundaryPath(vertices, sides)}),
  );
  for (const s of result.singularities) {
    const v = vertices[s.vertex];
    svg.appendChild(el('circle', {cx: fmt(v[0]), cy: fmt(-v[1]), r: fmt(frame.size / 28), fill: valenceColour(s.valence), class: 'singularity'}));
  }
}

/** Converts a pointer event position to world x, y (y up) of an SVG drawn by drawMesh. */
export function pointerToWorld(svg, event) {
  const m = svg.getScreenCTM();
  if (!m) return null;
  const p = new DOMPoint(event.clientX, event.clientY).matrixTransform(m.inverse());
  return [p.x, -p.y];
}

/** Moves a drawn corner circle (during a drag, before the server answers). */
export function placeCorner(circle, world) {
  circle.setAttribute('cx', fmt(world[0]));
  circle.setAttribute('cy', fmt(-world[1]));
}
