// What the editor marks in the picture from a result's quality block: the server lists the poor
// quads (`quality.poor_faces`: smallest corner scaled Jacobian below 0.2), and among them the
// folds (`inverted_faces`) and the quads non-convex only at a reflex boundary corner they alone
// fill (`forced_nonconvex_faces`), so the page marks exactly what the server counts.

/**
 * The marks of a result: a Map from face id to "inverted" (a fold), "nonconvex" (non-convex only
 * at a reflex boundary corner it alone fills) or "poor" (any other poor quad), for exactly the
 * faces the server lists in quality.poor_faces; empty when the result has no quality block.
 */
export function poorFaceKinds(result) {
  const marks = new Map();
  const q = result.quality;
  if (!q) return marks;
  const list = (name) => (Array.isArray(q[name]) ? q[name] : []);
  for (const id of list('poor_faces')) marks.set(id, 'poor');
  for (const id of list('forced_nonconvex_faces')) if (marks.has(id)) marks.set(id, 'nonconvex');
  for (const id of list('inverted_faces')) marks.set(id, 'inverted');
  return marks;
}
