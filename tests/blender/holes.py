"""The holes of the Blender tests: bmesh builders, each returning (bmesh, keys), the keys
being the rounded positions of the hole's loop vertices (what a test selects).

Two families:
- `ring_hole` builds a hole of any outline from its loop: the loop drawn in a 2D domain, two
  rings of quads outside it (the loop offset outward twice), all of it mapped onto a surface
  (a plane, a saddle, a cylinder, a sphere). Most of the comparison holes are made this way,
  so the surroundings are the same two rings for every kind of outline.
- whole objects with faces deleted: a UV sphere's cap, Suzanne's head, grids with polygonal
  holes, a cylinder's end, an N-gon: the holes of the fill tests and of docs/blender.md.
"""

import math

import bmesh


def key(co):
    return tuple(round(c, 5) for c in co)


# -- surfaces: (x, y) of the 2D domain -> a 3D point ---------------------------------------


def flat(x, y):
    return (x, y, 0.0)


def saddle(height):
    """z = height * (x^2 - y^2) (a hyperbolic paraboloid through the origin)."""
    return lambda x, y: (x, y, height * (x * x - y * y))


def cylinder_wall(radius):
    """The domain wrapped around the z axis: x is the arc length around, y the height."""
    return lambda x, y: (radius * math.sin(x / radius), radius * math.cos(x / radius), y)


def sphere_cap(radius):
    """The domain laid on a sphere around its north pole by the azimuthal equidistant map:
    (x, y) at distance d from the origin goes to polar angle d / radius."""
    def at(x, y):
        d = math.hypot(x, y)
        if d < 1e-12:
            return (0.0, 0.0, radius)
        t = d / radius
        s = radius * math.sin(t) / d
        return (x * s, y * s, radius * math.cos(t))
    return at


# -- outlines: closed 2D polylines, counter-clockwise --------------------------------------


def polyline(corners, edges_per_side):
    """The polygon through `corners` with `edges_per_side[i]` equal edges from corner i to
    corner i + 1 (an int: the same on every side)."""
    n = len(corners)
    counts = edges_per_side if isinstance(edges_per_side, (list, tuple)) else [edges_per_side] * n
    out = []
    for i in range(n):
        (ax, ay), (bx, by) = corners[i], corners[(i + 1) % n]
        for j in range(counts[i]):
            t = j / counts[i]
            out.append((ax + t * (bx - ax), ay + t * (by - ay)))
    return out


def regular(sides, edges_per_side, radius=1.0, phase=None):
    """A regular polygon (a flat side at the bottom unless `phase` is given)."""
    phase = -math.pi / 2 - math.pi / sides if phase is None else phase
    corners = [(radius * math.cos(phase + 2 * math.pi * k / sides),
                radius * math.sin(phase + 2 * math.pi * k / sides)) for k in range(sides)]
    return polyline(corners, edges_per_side)


def circle(edges, radius=1.0, aspect=1.0):
    """A circle (an ellipse of half axes radius * aspect and radius) of `edges` edges."""
    return [(radius * aspect * math.cos(2 * math.pi * k / edges),
             radius * math.sin(2 * math.pi * k / edges)) for k in range(edges)]


def rounded_polygon(corners, straight, arc, fillet):
    """The polygon through `corners` (convex, counter-clockwise) with each corner rounded by
    a circular arc of radius `fillet` drawn with `arc` edges and `straight` edges on each
    straight part."""
    n = len(corners)
    out = []
    for i in range(n):
        p, q, r = corners[i - 1], corners[i], corners[(i + 1) % n]
        a = math.atan2(p[1] - q[1], p[0] - q[0])
        b = math.atan2(r[1] - q[1], r[0] - q[0])
        half = ((a - b) % (2 * math.pi)) / 2  # half the interior angle
        back = fillet / math.tan(half)  # distance from the corner to the arc's ends
        d_in = (math.cos(a), math.sin(a))
        d_out = (math.cos(b), math.sin(b))
        start = (q[0] + back * d_in[0], q[1] + back * d_in[1])
        bis = (d_in[0] + d_out[0], d_in[1] + d_out[1])
        bl = math.hypot(*bis)
        dist = fillet / math.sin(half)
        centre = (q[0] + dist * bis[0] / bl, q[1] + dist * bis[1] / bl)
        a0 = math.atan2(start[1] - centre[1], start[0] - centre[0])
        sweep = math.pi - 2 * half
        for j in range(arc):
            t = a0 + sweep * j / arc
            out.append((centre[0] + fillet * math.cos(t), centre[1] + fillet * math.sin(t)))
        end = (q[0] + back * d_out[0], q[1] + back * d_out[1])
        nxt = corners[(i + 1) % n]
        # the straight part runs from this arc's end to the next arc's start
        p2, q2, r2 = q, nxt, corners[(i + 2) % n]
        a2 = math.atan2(p2[1] - q2[1], p2[0] - q2[0])
        b2 = math.atan2(r2[1] - q2[1], r2[0] - q2[0])
        back2 = fillet / math.tan(((a2 - b2) % (2 * math.pi)) / 2)
        stop = (q2[0] + back2 * math.cos(a2), q2[1] + back2 * math.sin(a2))
        for j in range(straight):
            t = j / straight
            out.append((end[0] + t * (stop[0] - end[0]), end[1] + t * (stop[1] - end[1])))
    return out


def stadium(length, radius, straight, arc):
    """Two half circles of `arc` edges joined by straight parts of `straight` edges."""
    out = []
    h = length / 2
    for j in range(straight):
        out.append((-h + length * j / straight, -radius))
    for j in range(arc):
        t = -math.pi / 2 + math.pi * j / arc
        out.append((h + radius * math.cos(t), radius * math.sin(t)))
    for j in range(straight):
        out.append((h - length * j / straight, radius))
    for j in range(arc):
        t = math.pi / 2 + math.pi * j / arc
        out.append((-h + radius * math.cos(t), radius * math.sin(t)))
    return out


def star(points, edges_per_side, outer=1.0, inner=0.55):
    corners = []
    for k in range(2 * points):
        r = outer if k % 2 == 0 else inner
        t = math.pi / 2 + math.pi * k / points
        corners.append((r * math.cos(t), r * math.sin(t)))
    return polyline(corners, edges_per_side)


def kidney(edges):
    """A smooth bean: a circle pushed in on one side (one long notch, no corner)."""
    out = []
    for k in range(edges):
        t = 2 * math.pi * k / edges
        r = 1.0 - 0.35 * math.exp(-((t - math.pi / 2) / 0.6) ** 2)
        out.append((1.3 * r * math.cos(t), r * math.sin(t)))
    return out


# -- a hole with two rings around it -------------------------------------------------------


def _outward(points, i):
    """The unit offset direction at vertex i of a counter-clockwise polyline (outward of the
    region it encloses) and its miter factor (how far to go for a unit offset of both edges;
    clamped at 2)."""
    n = len(points)
    p, q, r = points[i - 1], points[i], points[(i + 1) % n]

    def normal(a, b):
        dx, dy = b[0] - a[0], b[1] - a[1]
        length = math.hypot(dx, dy)
        return (dy / length, -dx / length)

    n1, n2 = normal(p, q), normal(q, r)
    bx, by = n1[0] + n2[0], n1[1] + n2[1]
    bl = math.hypot(bx, by)
    if bl < 1e-9:  # a spike back on itself
        return n1, 1.0
    b = (bx / bl, by / bl)
    return b, min(2.0, 1.0 / max(1e-9, b[0] * n1[0] + b[1] * n1[1]))


def ring_hole(points, surface=flat, rings=2, width=None):
    """The loop `points` (2D, counter-clockwise, in the domain of `surface`) with `rings`
    rings of quads outside it, each `width` wide (default: the loop's mean edge length),
    mapped through `surface`. The hole itself has no face."""
    n = len(points)
    if width is None:
        width = sum(math.dist(points[i], points[(i + 1) % n]) for i in range(n)) / n
    offsets = [_outward(points, i) for i in range(n)]
    layers = []
    for k in range(rings + 1):
        layers.append([(p[0] + k * width * m * d[0], p[1] + k * width * m * d[1])
                       for p, (d, m) in zip(points, offsets)])
    bm = bmesh.new()
    verts = [[bm.verts.new(surface(*p)) for p in layer] for layer in layers]
    for k in range(rings):
        for i in range(n):
            j = (i + 1) % n
            # counter-clockwise seen from the surface's side the loop is drawn on
            bm.faces.new([verts[k][j], verts[k][i], verts[k + 1][i], verts[k + 1][j]])
    bm.normal_update()
    return bm, {key(v.co) for v in verts[0]}


# -- whole objects with faces deleted ------------------------------------------------------


def with_hole(bm, faces):
    """Deletes `faces` as Delete > Faces does (with the edges and vertices only they use) and
    returns (bm, keys of the hole's loop vertices): the border of the deleted region."""
    region = set(faces)
    keys = {key(v.co) for f in region for e in f.edges
            if sum(g in region for g in e.link_faces) == 1 for v in e.verts}
    bmesh.ops.delete(bm, geom=list(region), context='FACES')
    return bm, keys


def uv_sphere(segments=32, rings=16, cap_rings=2):
    """A unit UV sphere with the top `cap_rings` rings of faces deleted."""
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, radius=1.0)
    limit = math.cos(math.pi * cap_rings / rings) - 1e-6
    return with_hole(bm, [f for f in bm.faces if all(v.co.z >= limit for v in f.verts)])


def suzanne():
    """Suzanne with the 13 faces within two rings of face 313 deleted (top of the head, left):
    a non-planar (height range a third of its width), non-convex (8 notches) loop of 20
    edges that projects to a simple polygon on its best-fit plane."""
    bm = bmesh.new()
    bmesh.ops.create_monkey(bm)
    bm.faces.ensure_lookup_table()
    region = {bm.faces[313]}
    front = set(region)
    for _ in range(2):
        front = {g for f in front for e in f.edges for g in e.link_faces} - region
        region |= front
    return with_hole(bm, region)


def polygon_hole(corners, cells=6, grid=16, sides=None):
    """A planar grid with a hole whose border is a regular polygon with `corners` corners: a
    block of cells x cells faces is deleted, its border vertices are moved onto the polygon
    (`sides` edges per side, in order), and the grid around is relaxed so no face folds."""
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=grid, y_segments=grid, size=grid / 2)
    half = cells / 2
    bm, _ = with_hole(bm, [f for f in bm.faces if all(
        abs(v.co.x) <= half + 1e-6 and abs(v.co.y) <= half + 1e-6 for v in f.verts)])
    loop = [v for v in bm.verts if max(abs(v.co.x), abs(v.co.y)) <= half + 1e-6]
    loop.sort(key=lambda v: math.atan2(v.co.y, v.co.x) % (2 * math.pi))
    n = len(loop)
    sides = sides or [n // corners] * corners
    assert sum(sides) == n, (sides, n)
    radius = half * 1.12
    at = 0
    for k, count in enumerate(sides):
        a = 2 * math.pi * k / corners
        b = 2 * math.pi * (k + 1) / corners
        pa = (radius * math.cos(a), radius * math.sin(a))
        pb = (radius * math.cos(b), radius * math.sin(b))
        for j in range(count):
            t = j / count
            loop[at].co.x = pa[0] + t * (pb[0] - pa[0])
            loop[at].co.y = pa[1] + t * (pb[1] - pa[1])
            at += 1
    fixed = set(loop) | {v for v in bm.verts if v.is_boundary}
    free = [v for v in bm.verts if v not in fixed]
    for _ in range(30):
        bmesh.ops.smooth_vert(bm, verts=free, factor=0.5, use_axis_x=True, use_axis_y=True)
    return bm, {key(v.co) for v in loop}


def grid_hole(cells_x, cells_y, grid=24):
    """A planar grid with a cells_x x cells_y block of faces deleted in its middle."""
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=grid, y_segments=grid, size=grid / 2)
    return with_hole(bm, [f for f in bm.faces if all(
        abs(v.co.x) <= cells_x / 2 + 1e-6 and abs(v.co.y) <= cells_y / 2 + 1e-6
        for v in f.verts)])


def l_hole(grid=16):
    """A planar grid with an L-shaped hole (6 turns, one of them a notch)."""
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=grid, y_segments=grid, size=grid / 2)

    def inside(c):
        return -3 < c.x < 3 and -3 < c.y < 3 and not (c.x > 0 and c.y > 0)

    return with_hole(bm, [f for f in bm.faces if inside(f.calc_center_median())])


def cylinder(segments=32):
    """A closed cylinder (N-gon caps) with its top cap removed."""
    bm = bmesh.new()
    bmesh.ops.create_cone(bm, cap_ends=True, cap_tris=False, segments=segments, radius1=1.0,
                          radius2=1.0, depth=2.0)
    return with_hole(bm, [f for f in bm.faces if len(f.verts) > 4 and
                          f.calc_center_median().z > 0])


def ngon_grid():
    """A planar grid with a 4 x 3 block of faces dissolved into one 14-sided N-gon."""
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=10, y_segments=10, size=5)
    block = [f for f in bm.faces if all(-2 - 1e-6 <= v.co.x <= 2 + 1e-6 and
                                        -1 - 1e-6 <= v.co.y <= 2 + 1e-6 for v in f.verts)]
    bmesh.ops.dissolve_faces(bm, faces=block)
    bmesh.ops.dissolve_verts(bm, verts=[v for v in bm.verts if not v.is_boundary and
                                        len(v.link_edges) == 2])
    return bm


# -- the comparison set --------------------------------------------------------------------


def _l16():
    """A 4 x 4 square without its 2 x 2 top-right quarter: 16 unit edges, one notch."""
    return polyline([(0, 0), (4, 0), (4, 2), (2, 2), (2, 4), (0, 4)], [4, 2, 2, 2, 2, 4])


def _u_shape():
    return polyline([(0, 0), (5, 0), (5, 4), (3.5, 4), (3.5, 1.5), (1.5, 1.5), (1.5, 4),
                     (0, 4)], [10, 8, 3, 5, 4, 5, 3, 8])


def _plus():
    c = [(1, 0), (2, 0), (2, 1), (3, 1), (3, 2), (2, 2), (2, 3), (1, 3), (1, 2), (0, 2),
         (0, 1), (1, 1)]
    return polyline(c, 2)


def rounded_rectangle():
    """A 4 x 2 rectangle with corners of radius 0.5 (3 edges each), 8 and 2 straight edges
    on its long and short sides."""
    out = []
    r = 0.5
    parts = [((-2, -1), (2, -1), 6), ((2, -1), (2, 1), 2), ((2, 1), (-2, 1), 6),
             ((-2, 1), (-2, -1), 2)]
    centres = [(2 - r, -1 + r), (2 - r, 1 - r), (-2 + r, 1 - r), (-2 + r, -1 + r)]
    for k, ((ax, ay), (bx, by), count) in enumerate(parts):
        dx, dy = (bx - ax), (by - ay)
        length = math.hypot(dx, dy)
        ux, uy = dx / length, dy / length
        sx, sy = ax + r * ux, ay + r * uy
        ex, ey = bx - r * ux, by - r * uy
        for j in range(count):
            t = j / count
            out.append((sx + t * (ex - sx), sy + t * (ey - sy)))
        cx, cy = centres[k]
        a0 = math.atan2(ey - cy, ex - cx)
        for j in range(3):
            t = a0 + (math.pi / 2) * j / 3
            out.append((cx + r * math.cos(t), cy + r * math.sin(t)))
    return out


# (name, title, kind, builder). Every loop has an even number of edges (Grid Fill needs it).
COMPARISON = [
    ("octagon4", "regular octagon, 4 edges a side", "near-regular",
     lambda: ring_hole(regular(8, 4))),
    ("decagon4", "regular decagon, 4 edges a side", "near-regular",
     lambda: ring_hole(regular(10, 4))),
    ("hexagon3", "regular hexagon, 3 edges a side", "near-regular",
     lambda: ring_hole(regular(6, 3))),
    ("rounded-triangle", "rounded triangle", "rounded",
     lambda: ring_hole(rounded_polygon(regular(3, 1, radius=2.0), 6, 4, 0.45))),
    ("rounded-square", "rounded square", "rounded",
     lambda: ring_hole(rounded_polygon([(-1, -1), (1, -1), (1, 1), (-1, 1)], 4, 4, 0.45))),
    ("rounded-rectangle", "rounded rectangle 2:1", "rounded",
     lambda: ring_hole(rounded_rectangle())),
    ("circle24", "circle", "round", lambda: ring_hole(circle(24))),
    ("circle32", "circle", "round", lambda: ring_hole(circle(32))),
    ("circle12", "small circle", "round", lambda: ring_hole(circle(12))),
    ("ellipse", "ellipse 3:1", "elongated", lambda: ring_hole(circle(32, aspect=3.0))),
    ("slot", "rectangle 6:1", "elongated",
     lambda: ring_hole(polyline([(0, 0), (6, 0), (6, 1), (0, 1)], [12, 2, 12, 2]))),
    ("stadium", "stadium (capsule)", "elongated", lambda: ring_hole(stadium(4, 0.8, 6, 8))),
    ("l16", "L, 16 edges", "non-convex", lambda: ring_hole(_l16())),
    ("u-shape", "U shape", "non-convex", lambda: ring_hole(_u_shape())),
    ("plus", "plus sign, 12 corners", "non-convex", lambda: ring_hole(_plus())),
    ("star", "five-pointed star", "non-convex", lambda: ring_hole(star(5, 2))),
    ("kidney", "kidney, smooth notch", "non-convex", lambda: ring_hole(kidney(32))),
    ("lifted-pentagon", "pentagon on a saddle, 20 edges", "curved",
     lambda: ring_hole(regular(5, 4), saddle(0.35))),
    ("saddle-square", "square on a saddle", "curved",
     lambda: ring_hole(regular(4, 6, phase=math.pi / 4), saddle(0.4))),
    ("cylinder-window", "rectangle in a cylinder wall", "curved",
     lambda: ring_hole(polyline([(-1, -0.75), (1, -0.75), (1, 0.75), (-1, 0.75)],
                                [7, 5, 7, 5]), cylinder_wall(1.2))),
    ("sphere-circle", "circle on a sphere", "curved",
     lambda: ring_hole(circle(24, radius=0.6), sphere_cap(1.0))),
    ("dodecagon", "12-gon, 2 edges a side", "many-sided", lambda: ring_hole(regular(12, 2))),
    ("hexadecagon", "16-gon, 2 edges a side", "many-sided",
     lambda: ring_hole(regular(16, 2))),
    ("irregular-heptagon", "irregular heptagon", "many-sided",
     lambda: ring_hole(polyline([(0, 0), (3, -0.4), (4.2, 1.0), (3.8, 2.8), (2.0, 3.6),
                                 (0.3, 3.0), (-0.6, 1.4)], [6, 3, 4, 4, 3, 3, 3]))),
]
