// A Wavefront OBJ cage for the network page: its vertices and its polygons (the patches).
// Read: `v x y z` (a w is ignored), `f a b c ...` with a/b/c, a//c and negative (relative)
// indices, `\` line continuations and # comments. Everything else (vt, vn, o, g, s, usemtl,
// l, ...) is skipped; what was skipped is counted so the page can say so.

/** An OBJ the page cannot read: `line` is 1-based. */
export class ObjError extends Error {
  constructor(line, message) {
    super(line ? `line ${line}: ${message}` : message);
    this.line = line;
  }
}

/** Joins `\`-continued lines; returns [text, first line number] pairs. */
function logicalLines(text) {
  const out = [];
  const raw = text.split(/\r\n|\r|\n/);
  let pending = '';
  let start = 0;
  raw.forEach((line, i) => {
    if (!pending) start = i + 1;
    if (line.endsWith('\\')) {
      pending += `${line.slice(0, -1)} `;
      return;
    }
    out.push([pending + line, start]);
    pending = '';
  });
  if (pending) out.push([pending, start]);
  return out;
}

/**
 * {vertices: [[x, y, z], ...], faces: [[i, j, k, ...], ...] (0-based), skipped: {keyword: n}}.
 * Throws ObjError on a malformed vertex or face, an index out of range, or a file without faces.
 */
export function parseObj(text) {
  const vertices = [];
  const faces = [];
  const skipped = {};
  for (const [full, lineNo] of logicalLines(text)) {
    const hash = full.indexOf('#');
    const line = (hash >= 0 ? full.slice(0, hash) : full).trim();
    if (!line) continue;
    const parts = line.split(/\s+/);
    const keyword = parts[0];
    if (keyword === 'v') {
      if (parts.length < 4) throw new ObjError(lineNo, 'a vertex needs x, y and z');
      const xyz = parts.slice(1, 4).map(Number);
      if (!xyz.every(Number.isFinite)) throw new ObjError(lineNo, `a vertex coordinate is not a finite number: ${line}`);
      vertices.push(xyz);
    } else if (keyword === 'f') {
      if (parts.length < 3) throw new ObjError(lineNo, 'a face needs at least two vertices');
      const face = parts.slice(1).map((token) => {
        const index = Number(token.split('/')[0]);
        if (!Number.isInteger(index) || index === 0) throw new ObjError(lineNo, `bad vertex index "${token}"`);
        // Negative indices count back from the last vertex read so far.
        const resolved = index > 0 ? index - 1 : vertices.length + index;
        if (resolved < 0 || resolved >= vertices.length) {
          throw new ObjError(lineNo, `vertex ${index} does not exist (${vertices.length} vertices read so far)`);
        }
        return resolved;
      });
      faces.push(face);
    } else {
      skipped[keyword] = (skipped[keyword] || 0) + 1;
    }
  }
  if (!faces.length) throw new ObjError(0, 'the file has no faces (f lines): nothing to fill');
  return {vertices, faces, skipped};
}

/**
 * Drops the vertices no face uses, keeping the others in file order (so a cage without unused
 * vertices keeps its numbering): the request carries only the cage. {vertices, faces, dropped}.
 */
export function compactCage({vertices, faces}) {
  const used = new Array(vertices.length).fill(false);
  for (const face of faces) for (const v of face) used[v] = true;
  const map = [];
  const kept = [];
  vertices.forEach((v, i) => {
    if (!used[i]) return;
    map[i] = kept.length;
    kept.push(v);
  });
  return {vertices: kept, faces: faces.map((face) => face.map((v) => map[v])), dropped: vertices.length - kept.length};
}

/** The curves of a cage: one per unordered pair of consecutive corners, with its patches. */
export function cageCurves(faces) {
  const curves = new Map();
  faces.forEach((face, p) => {
    face.forEach((a, k) => {
      const b = face[(k + 1) % face.length];
      const key = curveKey(a, b);
      if (!curves.has(key)) curves.set(key, {ends: a < b ? [a, b] : [b, a], patches: []});
      curves.get(key).patches.push(p);
    });
  });
  return [...curves.values()];
}

/** The key of the curve between corners a and b, whatever their order. */
export function curveKey(a, b) {
  return a < b ? `${a}-${b}` : `${b}-${a}`;
}
