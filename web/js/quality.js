// What the editor marks in the picture from a result's quality block. The server lists the
// poor quads (`quality.poor_faces`: smallest corner scaled Jacobian below 0.2) but not which of
// them are folds and which are only non-convex at a reflex boundary corner, so the page sorts
// the listed faces itself with the server's own rules (core/src/quality.cpp): corner scaled
// Jacobians against the quad's Newell normal oriented with the patch normal; a negative corner
// at a boundary vertex that the quad alone holds is forced by the boundary (its angle there is
// the boundary's), any other negative corner or a non-positive area is a fold.

/** Corner values within this of zero count as straight, not negative (rounding only). */
const STRAIGHT_TOLERANCE = 1e-12;

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], (a[2] || 0) - (b[2] || 0)];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const norm = (a) => Math.sqrt(dot(a, a));

// Newell's vector of a closed polygon: twice its area times its unit normal.
function newell(points) {
  const n = [0, 0, 0];
  for (let i = 0; i < points.length; ++i) {
    const a = points[i], b = points[(i + 1) % points.length];
    const az = a[2] || 0, bz = b[2] || 0;
    n[0] += (a[1] - b[1]) * (az + bz);
    n[1] += (az - bz) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return n;
}

function unitOr(v, fallback) {
  const l = norm(v);
  return l > 1e-300 ? v.map((c) => c / l) : fallback;
}

function boundaryLoop(mesh) {
  const loop = [];
  for (const side of mesh.sides) for (let k = 0; k + 1 < side.length; ++k) loop.push(side[k]);
  return loop;
}

/** The unit normal the patch is oriented by (the boundary loop's, else the faces' sum). */
export function patchNormal(mesh) {
  const points = (ids) => ids.map((i) => mesh.vertices[i]);
  let n = newell(points(boundaryLoop(mesh)));
  const faces = [0, 0, 0];
  let faceArea = 0;
  for (const f of mesh.faces) {
    const v = newell(points(f));
    for (let d = 0; d < 3; ++d) faces[d] += v[d];
    faceArea += norm(v);
  }
  if (!(norm(n) > 1e-3 * faceArea)) n = faces;
  return unitOr(n, [0, 0, 1]);
}

function cornerValue(at, next, prev, n) {
  const e1 = sub(next, at), e2 = sub(prev, at);
  const l = norm(e1) * norm(e2);
  if (!(l > 0)) return -1;
  return dot(cross(e1, e2), n) / l;
}

/**
 * The marks of a result: a Map from face id to "inverted" (a fold), "nonconvex" (non-convex only
 * at a reflex boundary corner it alone fills) or "poor" (any other poor quad), for exactly the
 * faces the server lists in quality.poor_faces; empty when the result has no quality block.
 */
export function poorFaceKinds(result) {
  const marks = new Map();
  const listed = result.quality && Array.isArray(result.quality.poor_faces) ? result.quality.poor_faces : [];
  if (!listed.length) return marks;
  const mesh = result.mesh;
  const normal = patchNormal(mesh);
  const facesAt = new Array(mesh.vertices.length).fill(0);
  for (const f of mesh.faces) for (const v of f) ++facesAt[v];
  const onBoundary = new Set(boundaryLoop(mesh));
  for (const id of listed) {
    const q = mesh.faces[id];
    if (!q || q.length !== 4) continue;
    const p = q.map((i) => mesh.vertices[i]);
    const raw = newell(p);
    const signedArea = 0.5 * dot(raw, normal);
    let n = unitOr(raw, normal);
    if (dot(n, normal) < 0) n = n.map((c) => -c);
    let forced = false, unforced = false;
    for (let i = 0; i < 4; ++i) {
      const v = cornerValue(p[i], p[(i + 1) % 4], p[(i + 3) % 4], n);
      if (v < -STRAIGHT_TOLERANCE) {
        if (onBoundary.has(q[i]) && facesAt[q[i]] === 1) forced = true; else unforced = true;
      }
    }
    marks.set(id, !(signedArea > 0) || unforced ? 'inverted' : forced ? 'nonconvex' : 'poor');
  }
  return marks;
}
