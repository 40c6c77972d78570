"""Loop geometry for the quadpatch add-on: plane, turning angles, corners, sides.

Plain Python on tuples (no bpy), so it is testable outside Blender. A loop is a list of 3D
points in order; its orientation is the one the fill will have (the new faces run
counter-clockwise around the loop's normal), so a positive turn is a convex corner of the
region to fill and a negative one a notch.
"""

import math

# A vertex "stands out" as a corner when it turns at least this much ...
STAND_OUT_MIN_DEGREES = 25.0
# ... and at least this many times the loop's median absolute turn (a circle stands out nowhere).
STAND_OUT_OVER_MEDIAN = 2.0
# Turns within this many degrees count as equally sharp; among them corners spread out.
SHARPNESS_BUCKET_DEGREES = 5.0
MIN_SIDES = 2
MAX_SIDES = 16
SMOOTH_LOOP_SIDES = 4  # corners of a loop where nothing stands out (a circle), spread evenly


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalized(a, fallback=(0.0, 0.0, 1.0)):
    n = length(a)
    return scale(a, 1.0 / n) if n > 1e-300 else fallback


def newell(points):
    """Newell's vector of a closed polygon: twice its (projected) area along its normal."""
    n = [0.0, 0.0, 0.0]
    count = len(points)
    for i in range(count):
        a, b = points[i], points[(i + 1) % count]
        n[0] += (a[1] - b[1]) * (a[2] + b[2])
        n[1] += (a[2] - b[2]) * (a[0] + b[0])
        n[2] += (a[0] - b[0]) * (a[1] + b[1])
    return tuple(n)


def plane_normal(points):
    """Unit normal of the loop's best-fit plane (Newell's method: the area-weighted normal, so
    the loop runs counter-clockwise around it); +Z for a loop that encloses nothing."""
    return normalized(newell(points))


def plane_basis(normal):
    """Two unit vectors spanning the plane orthogonal to `normal` (right-handed with it)."""
    helper = (1.0, 0.0, 0.0) if abs(normal[0]) < 0.9 else (0.0, 1.0, 0.0)
    u = normalized(cross(helper, normal))
    return u, cross(normal, u)


def turning_angles(points, normal):
    """Signed turn (radians) at every vertex, measured in the plane orthogonal to `normal`:
    positive where the loop turns counter-clockwise (a convex corner of the enclosed region)."""
    u, v = plane_basis(normal)
    flat = [(dot(p, u), dot(p, v)) for p in points]
    count = len(flat)
    turns = []
    for i in range(count):
        p, q, r = flat[i - 1], flat[i], flat[(i + 1) % count]
        ax, ay = q[0] - p[0], q[1] - p[1]
        bx, by = r[0] - q[0], r[1] - q[1]
        turns.append(math.atan2(ax * by - ay * bx, ax * bx + ay * by))
    return turns


def _loop_distance(i, j, count):
    d = abs(i - j) % count
    return min(d, count - d)


def _spread_pick(turns, count, wanted):
    """`wanted` vertices, sharpest turns first; among equally sharp ones (same bucket) the one
    farthest (in edges along the loop) from the corners already picked, then the first."""
    bucket = math.radians(SHARPNESS_BUCKET_DEGREES)
    # Buckets counted down from the sharpest turn, so equal turns share one despite rounding.
    top = max(turns)
    level = [-math.floor((top - t) / bucket + 1e-9) for t in turns]
    if all(lv == 0 for lv in level):
        # A smooth loop (a circle): corners at even spacing in edges.
        return sorted({round(k * count / wanted) % count for k in range(wanted)})
    chosen = []
    for _ in range(wanted):
        best, best_key = None, None
        for i in range(count):
            if i in chosen:
                continue
            spread = min((_loop_distance(i, c, count) for c in chosen), default=count)
            key = (level[i], spread, -i)
            if best_key is None or key > best_key:
                best, best_key = i, key
        chosen.append(best)
    return sorted(chosen)


def stand_out(turns):
    """Indices of the vertices whose turn stands out (see the constants above)."""
    if not turns:
        return []
    magnitudes = sorted(abs(t) for t in turns)
    median = magnitudes[len(magnitudes) // 2]
    floor = max(math.radians(STAND_OUT_MIN_DEGREES), STAND_OUT_OVER_MEDIAN * median)
    return [i for i, t in enumerate(turns) if t >= floor]


class CornerError(ValueError):
    """The loop cannot give the corners asked for; the message says what to do."""


def pick_corners(points, normal, num_sides=0):
    """Corner indices (ascending, into `points`) by the sharpest convex turns.

    num_sides = 0: the vertices that stand out, clamped to 2..16 (a loop where fewer than two
    stand out, such as a circle, gets four corners spread evenly); num_sides = N: the N
    sharpest. Notches (negative turns) come last: as a corner one would get a single quad with
    an angle above 180 degrees, inside a side two quads share it.
    """
    count = len(points)
    if num_sides == 1:
        raise CornerError("fewer than two corners: Sides must be 0 (automatic) or 2..16")
    turns = turning_angles(points, normal)
    if num_sides:
        if num_sides > count:
            raise CornerError(f"{num_sides} corners need at least {num_sides} loop vertices; the "
                              f"loop has {count}: lower Sides")
        return _spread_pick(turns, count, num_sides)
    marked = stand_out(turns)
    if len(marked) < MIN_SIDES:
        return _spread_pick(turns, count, min(SMOOTH_LOOP_SIDES, count))
    if len(marked) > MAX_SIDES:
        keep = sorted(marked, key=lambda i: (-turns[i], i))[:MAX_SIDES]
        return sorted(keep)
    return marked


def outward_slope(chord, offset, normal, out):
    """The surface's rise per run outward from a loop vertex, from the offset to its ring
    point, after taking off the part the loop's own slope along `chord` (previous to next loop
    vertex) explains; None when the ring point is not outward of the loop. The server computes
    the same (core/src/geometry/continue_surface.cpp)."""
    along = cross(normal, out)
    chord_run = dot(chord, along)
    along_slope = dot(chord, normal) / chord_run if abs(chord_run) > 1e-12 * length(chord) else 0
    run = dot(offset, out)
    flat = math.hypot(run, dot(offset, along))
    if not (run > 0.25 * flat) or not (flat > 1e-9 * length(offset)):
        return None
    return (dot(offset, normal) - along_slope * dot(offset, along)) / run


def sides_from_corners(count, corners):
    """Edge counts between consecutive corners (indices ascending into a loop of `count`)."""
    k = len(corners)
    return [((corners[(i + 1) % k] - corners[i]) % count) or count for i in range(k)]


def rotate(items, offset):
    """`items` rotated so that items[offset mod len] comes first."""
    if not items:
        return list(items)
    s = offset % len(items)
    return list(items[s:]) + list(items[:s])


def longest_side(sides):
    """Index of the side with the most edges (the first of equals)."""
    return max(range(len(sides)), key=lambda i: (sides[i], -i))
