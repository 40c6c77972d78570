// Nearest valid inputs for a rejected list of sides. Candidates are the side lists one edit
// away (one edge added to or removed from one side), then two edits away, that meet the
// documented input rules (every side >= 1, an even total of at least 4). The editor then asks
// the server which of them it really accepts.

/** True when `sides` meets the input rules the server documents (not the size limits). */
export function meetsInputRules(sides) {
  const total = sides.reduce((a, b) => a + b, 0);
  return sides.every((s) => Number.isInteger(s) && s >= 1) && total % 2 === 0 && total >= 4;
}

function describe(steps) {
  const bySide = new Map();
  for (const [side, delta] of steps) bySide.set(side, (bySide.get(side) || 0) + delta);
  return [...bySide].sort((a, b) => a[0] - b[0])
    .map(([side, delta]) => {
      const count = Math.abs(delta) === 1 ? 'one edge' : `${Math.abs(delta)} edges`;
      return delta > 0 ? `add ${count} to side ${side}` : `remove ${count} from side ${side}`;
    })
    .join(' and ');
}

function stepsKey(steps) {
  return steps.map(([s, d]) => `${s}:${d}`).sort().join(',');
}

/**
 * Up to `limit` candidates {sides, description}, nearest first; at each distance additions
 * come before removals and lower side numbers first. Returns [] when `sides` has no integer
 * entries to start from.
 */
export function nearestValidSides(sides, limit = 4) {
  if (!sides.length || !sides.every(Number.isInteger)) return [];
  const found = [];
  const seen = new Set();
  let frontier = [{sides: sides.slice(), steps: []}];
  for (let distance = 1; distance <= 2 && found.length < limit; ++distance) {
    const next = [];
    for (const deltaFirst of [+1, -1]) {
      for (const item of frontier) {
        for (let i = 0; i < sides.length; ++i) {
          const candidate = item.sides.slice();
          candidate[i] += deltaFirst;
          if (candidate[i] < 0) continue;
          const steps = [...item.steps, [i, deltaFirst]];
          // Adding and removing on the same side cancels out; not a move.
          if (steps.length === 2 && steps[0][0] === steps[1][0] && steps[0][1] !== steps[1][1]) continue;
          const key = stepsKey(steps);
          if (seen.has(key)) continue;
          seen.add(key);
          next.push({sides: candidate, steps});
        }
      }
    }
    for (const item of next) {
      if (found.length >= limit) break;
      if (meetsInputRules(item.sides)) found.push({sides: item.sides, description: describe(item.steps)});
    }
    frontier = next;
  }
  return found;
}
