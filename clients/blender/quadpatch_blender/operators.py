"""Operators: mesh.quadpatch_fill (fill the selected hole or N-gon through the server),
mesh.quadpatch_remesh (the selected faces as a patch network, replaced by one welded quad mesh)
and quadpatch.check_server."""

import threading
import time

import bmesh
import bpy

from . import fill
from . import geometry as geo
from . import quadpatch_client as qpc
from . import remesh

DEFAULT_TIMEOUT = 10.0  # seconds; the preferences' default

# Variable names of the last layout, for the redo panel's search, and the corner sets the
# server offered for the last loop, for the redo panel's list (the panel cannot ask the server
# while it draws).
_last_variables = []
_last_corner_sets = []
# How many corner sets the redo panel lists.
LISTED_CORNER_SETS = 6


def score_text(score):
    """'irregular 0, min SJ 0.71' for a corner set's score."""
    if not isinstance(score, dict):
        return "no score"
    text = f"irregular {score.get('irregular', '?')}"
    if isinstance(score.get("min_scaled_jacobian"), (int, float)):
        text += f", min SJ {score['min_scaled_jacobian']:.2f}"
    if isinstance(score.get("mean_scaled_jacobian"), (int, float)):
        text += f", mean {score['mean_scaled_jacobian']:.2f}"
    return text


def _corner_set_lines(current):
    """The redo panel's lines about the corner sets of the last loop."""
    if not _last_corner_sets:
        return []
    total = len(_last_corner_sets)
    lines = [f"Corners {min(current, total)} of {total}"]
    for k, entry in enumerate(_last_corner_sets[:LISTED_CORNER_SETS], start=1):
        mark = ">" if k == current else " "
        lines.append(f"{mark} {k}: {len(entry.get('corners', []))} sides, "
                     f"{score_text(entry.get('score'))}")
    if total > LISTED_CORNER_SETS:
        lines.append(f"  ... {total - LISTED_CORNER_SETS} more")
    return lines


def _no_loop_route(error):
    """True for the answer of a server that does not take boundary.loop (it asks for sides, or
    calls the loop an unknown field)."""
    if error.code not in ("invalid_field", "missing_field", "malformed_json") and not (
            error.status in (400, 422)):
        return False
    field = error.field or ""
    unknown = "unknown" in error.message
    return (field == "sides" or (field in ("num_sides", "corners") and unknown)
            or (field.startswith("boundary") and unknown))


class DefaultPreferences:
    """The preferences' defaults, for an add-on registered by a script (`import
    quadpatch_blender; quadpatch_blender.register()`): Blender then lists no add-on entry for
    it, so there are no stored preferences. The URL is read from $QUADPATCH_URL at each call."""

    stored = False

    @property
    def server_url(self):
        return qpc.default_url()

    timeout = DEFAULT_TIMEOUT


def preferences(context):
    """The add-on's preferences, or DefaultPreferences when it was not enabled through
    Blender's add-on list."""
    addon = context.preferences.addons.get(__package__)
    prefs = getattr(addon, "preferences", None)
    return prefs if prefs is not None else DefaultPreferences()


def client_for(context):
    prefs = preferences(context)
    return qpc.Client(prefs.server_url, prefs.timeout)


def server_message(error, client):
    """What the user reads for a failed call: what happened and what to do."""
    if error.code == "unreachable":
        return (f"the quadpatch server is not reachable at {client.url}: start it "
                "(build/bin/quadpatch-server or bash scripts/run.sh) or set Server URL in the "
                "add-on preferences")
    if error.code == "timeout":
        return (f"the quadpatch server at {client.url} did not answer within "
                f"{client.timeout:g} s: raise Timeout in the add-on preferences or fill a "
                "smaller hole")
    if error.code == "invalid_url":
        return f"Server URL {client.url!r} is not an http:// URL: fix it in the add-on preferences"
    field = f" (field {error.field})" if error.field else ""
    return f"quadpatch server ({error.code}): {error.message}{field}"


def odd_message(loop, sides):
    """The message for an odd loop: which side to subdivide, and the Odd Loops option."""
    total = sum(sides)
    i = geo.longest_side(sides)
    start = sum(sides[:i])
    a = loop.verts[start].index
    b = loop.verts[(start + sides[i]) % len(loop.verts)].index
    return (f"the loop has {total} edges, an odd number, and a quad fill needs an even one: "
            f"subdivide one edge of side {i} (the longest, {sides[i]} edges, from vertex {a} to "
            f"vertex {b}), or set Odd Loops to 'One Triangle' (odd = 'TRIANGLE') to fill it "
            "with exactly one triangle")


def _same_choice(entry, current):
    """True when an alternatives entry is the layout of `current` (a result's pattern)."""
    if "layout" in entry and "layout" in current:
        return entry["layout"] == current["layout"]
    pattern = current.get("pattern", {})
    if isinstance(entry.get("id"), int):
        return (entry.get("id") == pattern.get("id")
                and entry.get("permutation") == pattern.get("permutation")
                and entry.get("variables") == pattern.get("variables"))
    return (pattern.get("id") is None
            and entry.get("decomposition") == current.get("decomposition"))


def _choice_fields(entry):
    """Request fields that rebuild an alternatives entry or a result, or None."""
    if isinstance(entry.get("layout"), dict):
        return {"layout": entry["layout"]}
    source = entry.get("pattern", entry)
    if isinstance(source.get("id"), int):
        return {"pattern": {k: source[k] for k in ("id", "permutation", "variables")}}
    return None


class Request:
    """The calls of one fill: default or chosen alternative, then adjust steps."""

    def __init__(self, client, sides, boundary, extra):
        self.client = client
        self.sides = sides
        self.boundary = boundary
        self.extra = extra  # odd / prefer
        self.calls = 0
        self.warning = None

    def _call(self, method, *args, **kwargs):
        self.calls += 1
        return getattr(self.client, method)(*args, **kwargs)

    def run(self, alternative, variable, steps):
        result = self._call("quadrangulate", self.sides, boundary=self.boundary, controls=True,
                            alternatives=alternative > 0, **self.extra)
        if alternative > 0:
            others = [a for a in result.get("alternatives", []) if not _same_choice(a, result)]
            if alternative > len(others):
                raise fill.FillError(f"Alternative {alternative}: the server lists "
                                     f"{len(others)} other layouts for sides {self.sides}; "
                                     f"pick 0..{len(others)}")
            fields = _choice_fields(others[alternative - 1])
            if fields is None:
                raise fill.FillError(f"Alternative {alternative} is a decomposition, which this "
                                     "server cannot rebuild from a request (it has no 'layout'); "
                                     "pick another alternative")
            odd = {k: v for k, v in self.extra.items() if k == "odd"}
            result = self._call("quadrangulate", self.sides, boundary=self.boundary,
                                controls=True, **fields, **odd)
        if steps:
            result = self._adjust(result, variable, steps)
        return result

    def _adjust(self, result, variable, steps):
        names = list((result.get("controls") or {}).get("variables", {}))
        if variable not in names:
            have = ", ".join(names) if names else "none"
            raise fill.FillError(f"Adjust: '{variable}' is not a variable of this layout "
                                 f"(it has {have}); name one or set Steps to 0")
        direction = "increase" if steps > 0 else "decrease"
        odd = {k: v for k, v in self.extra.items() if k == "odd"}
        for done in range(abs(steps)):
            fields = _choice_fields(result)
            if fields is None:
                raise fill.FillError("Adjust: this layout is a decomposition, which this server "
                                     "cannot adjust")
            pattern = fields.pop("pattern", None)
            try:
                result = self._call("adjust", self.sides, pattern, variable, direction,
                                    boundary=self.boundary, controls=True, **fields, **odd)
            except qpc.QuadpatchError as e:
                if e.code != "adjustment_infeasible":
                    raise
                if done == 0:
                    raise fill.FillError(f"Adjust: {variable} cannot {direction} here "
                                         f"({e.message})") from None
                sign = "+" if steps > 0 else "-"
                self.warning = f"{variable} stops at {sign}{done}: {e.message}"
                break
        return result


def _irregular_count(result):
    """Irregular vertices of the mesh built (its singularities; for an odd loop's fill this
    differs from the layout's count by the merged vertex)."""
    return len(result.get("singularities", []))


def record(context, loop, corners, sides, result, request, seconds, ring, flat, choice=None):
    """Keeps what the sidebar shows about the last fill."""
    global _last_variables, _last_corner_sets
    last = context.window_manager.quadpatch_last
    pattern = result.get("pattern", {})
    key = pattern.get("key", "")
    if pattern.get("id") is not None:
        key += f" · permutation {pattern.get('permutation')}"
    variables = pattern.get("variables") or {}
    quality = result.get("quality") or {}
    last.valid = True
    last.layout = key
    last.variables = ", ".join(f"{k}={v}" for k, v in variables.items())
    last.sides = ", ".join(str(s) for s in sides)
    last.corners = ",".join(str(loop.verts[c].index) for c in corners)
    last.loop = ",".join(str(v.index) for v in loop.verts)
    last.faces = len(result["mesh"]["faces"])
    last.irregular = _irregular_count(result)
    last.layout_irregular = int(pattern.get("irregular_vertices", last.irregular))
    last.triangles = len(result.get("triangles", []))
    last.min_scaled_jacobian = float(quality.get("min_scaled_jacobian", 0.0) or 0.0)
    last.mean_scaled_jacobian = float(quality.get("mean_scaled_jacobian", 0.0) or 0.0)
    last.poor_quads = int(quality.get("poor_quads", 0) or 0)
    last.inverted_quads = int(quality.get("inverted_quads", 0) or 0)
    last.has_quality = bool(quality)
    last.ring = ("not sent" if ring is None else
                 f"sent ({flat} of {len(loop.verts)} flat)" if flat else "sent")
    last.milliseconds = seconds * 1000.0
    last.calls = request.calls
    sets = choice["sets"] if choice else []
    _last_corner_sets = sets
    last.corner_source = ("vertex group" if choice is None else
                          "server" if sets else "add-on (the server does not choose)")
    last.corner_sets = len(sets)
    last.corner_set = choice["index"] if choice else 0
    last.corner_score = score_text(sets[choice["index"] - 1].get("score")) if sets else ""
    controls = (result.get("controls") or {}).get("variables", {})
    _last_variables = list(controls)
    last.controls = ", ".join(
        name + ":" + ("+" if c.get("increase") else "") + ("-" if c.get("decrease") else "")
        for name, c in controls.items())


def _search_variables(self, context, edit_text):
    return [v for v in _last_variables if edit_text.lower() in v.lower()] or _last_variables


class MESH_OT_quadpatch_fill(bpy.types.Operator):
    """Fill the selected hole (a closed loop of border edges) or the selected face with quads
    from a quadpatch server"""

    bl_idname = "mesh.quadpatch_fill"
    bl_label = "quadpatch Fill"
    bl_options = {'REGISTER', 'UNDO'}

    num_sides: bpy.props.IntProperty(
        name="Sides", default=0, min=0, max=geo.MAX_SIDES,
        description="Corners of the patch: 0 = the server chooses them and their number, "
        "N = the server chooses N of the loop's vertices. The vertex group "
        "'quadpatch_corners', when the object has it, gives the corners instead")
    corner_set: bpy.props.IntProperty(
        name="Corners", default=1, min=1,
        description="Which corner set: 1 = the server's choice, k = the k-th set it offers, "
        "best first (their scores are listed below)")
    corner_offset: bpy.props.IntProperty(
        name="Corner Offset", default=0,
        description="Rotates which corner is corner 0")
    alternative: bpy.props.IntProperty(
        name="Alternative", default=0, min=0,
        description="0 = the server's default layout; k = the k-th other layout the server "
        "lists for these sides, best first")
    prefer: bpy.props.EnumProperty(
        name="Prefer", default='SERVER',
        items=[('SERVER', "Server Default", "Send no preference"),
               ('PAPER', "Paper", "The paper's default layout"),
               ('FEWEST_SINGULARITIES', "Fewest Singularities",
                "The best-ranked layout among patterns and decompositions"),
               ('QUALITY', "Quality", "Among the fewest irregular vertices, singularities off "
                "the boundary and the best quad shapes")],
        description="Which default layout the server picks (servers that have 'prefer')")
    odd: bpy.props.EnumProperty(
        name="Odd Loops", default='ERROR',
        items=[('ERROR', "Refuse", "An odd loop is an error (a quad fill needs an even loop)"),
               ('TRIANGLE', "One Triangle",
                "Fill an odd loop with quads and exactly one triangle, on its longest side")],
        description="What to do with a loop of an odd number of edges")
    adjust_variable: bpy.props.StringProperty(
        name="Adjust", default="", search=_search_variables,
        description="A variable of the layout (p0, x, ...) to step up or down")
    adjust_steps: bpy.props.IntProperty(
        name="Steps", default=0, min=-50, max=50,
        description="How many times to increase (+) or decrease (-) the variable")
    use_ring: bpy.props.BoolProperty(
        name="Continue Surface", default=True,
        description="Send the ring of vertices around the hole so the fill continues the "
        "surrounding surface with matching tangents (off: a membrane through the loop)")
    crease_angle: bpy.props.FloatProperty(
        name="Crease Angle", default=fill.DEFAULT_CREASE_DEGREES, min=0.0, max=90.0,
        description="Where the surface around the loop rises more steeply than this from the "
        "loop's plane (a cylinder's wall), the fill starts flat instead of continuing it")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and context.mode == 'EDIT_MESH'

    def _server_corners(self, client, loop, ring, extra):
        """Asks the server to choose the loop's corners (boundary.loop; Sides = N restricts N).
        Returns (choice, answer): choice["corners"] the loop indices of the corner set picked
        by Corners (1 = the server's choice), choice["sets"] all the sets offered; answer the
        server's fill of its own choice (None for another set, which is filled again)."""
        boundary = {"loop": [list(p) for p in loop.points]}
        if ring is not None:
            boundary["ring"] = [list(p) for p in ring]
        fields = dict(extra)
        if self.num_sides:
            fields["num_sides"] = self.num_sides
        try:
            answer = client.quadrangulate(None, boundary=boundary, controls=True, **fields)
        except qpc.QuadpatchError as e:
            if not _no_loop_route(e):
                raise
            corners = geo.pick_corners(loop.points, loop.normal, self.num_sides)
            return {"corners": corners, "calls": 1, "sets": [], "index": 0,
                    "warning": "this quadpatch server does not choose corners (boundary.loop): "
                    "the add-on picked them by the loop's turns"}, None
        info = answer.get("loop")
        if not isinstance(info, dict) or not isinstance(info.get("corners"), list):
            raise fill.FillError("the server's answer to boundary.loop has no loop.corners")
        sets = [info] + [a for a in info.get("alternatives", []) if isinstance(a, dict)]
        k = self.corner_set
        if k > len(sets):
            raise fill.FillError(f"Corners {k}: the server offers {len(sets)} corner sets for "
                                 f"this loop; pick 1..{len(sets)}")
        chosen = sets[k - 1]
        choice = {"corners": [int(c) for c in chosen["corners"]], "calls": 1, "sets": sets,
                  "index": k}
        return choice, (answer if k == 1 else None)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "num_sides")
        layout.prop(self, "corner_set")
        for line in _corner_set_lines(self.corner_set):
            layout.label(text=line)
        for name in ("corner_offset", "alternative", "prefer", "odd"):
            layout.prop(self, name)
        row = layout.row(align=True)
        row.prop(self, "adjust_variable")
        row.prop(self, "adjust_steps", text="")
        controls = context.window_manager.quadpatch_last.controls
        if controls:
            layout.label(text="Can step: " + controls)
        layout.prop(self, "use_ring")
        if self.use_ring:
            layout.prop(self, "crease_angle")

    def execute(self, context):
        started = time.perf_counter()
        obj = context.edit_object
        bm = bmesh.from_edit_mesh(obj.data)
        client = client_for(context)
        sides = None
        try:
            loop = fill.find_loop(bm)
            group = fill.corner_group_indices(obj, bm, loop)
            extra = {}
            if self.prefer != 'SERVER':
                extra["prefer"] = self.prefer.lower()
            if self.odd == 'TRIANGLE':
                extra["odd"] = "triangle"
            ring, flat = (fill.ring_points(loop, self.crease_angle) if self.use_ring
                          else (None, 0))
            choice = None
            first = None
            if group is None:
                if len(loop.verts) % 2 and self.odd == 'ERROR':
                    corners = geo.pick_corners(loop.points, loop.normal, self.num_sides)
                    raise fill.FillError(odd_message(
                        loop.rotated(corners[0]), geo.sides_from_corners(
                            len(loop.verts), [c - corners[0] for c in corners])))
                choice, first = self._server_corners(client, loop, ring, extra)
                corners = choice["corners"]
            else:
                if len(group) < 2:
                    raise geo.CornerError(
                        f"fewer than two corners: the vertex group '{fill.CORNER_GROUP}' holds "
                        f"{len(group)} of the loop's vertices; add at least two, or remove the "
                        "group to let the server choose the corners")
                corners = group
            corners = geo.rotate(corners, self.corner_offset)
            start = corners[0]
            loop = loop.rotated(start)
            if ring is not None:
                ring = geo.rotate(ring, start)
            corners = [(c - start) % len(loop.verts) for c in corners]
            sides = geo.sides_from_corners(len(loop.verts), corners)
            if sum(sides) % 2 and self.odd == 'ERROR':
                raise fill.FillError(odd_message(loop, sides))
            boundary = {"points": [list(p) for p in loop.points]}
            if ring is not None:
                boundary["ring"] = [list(p) for p in ring]
            request = Request(client, sides, boundary, extra)
            if first is not None and self.corner_offset % len(corners) == 0 and not (
                    self.alternative or self.adjust_steps):
                result = first  # the search's own fill of the chosen corners
                request.calls = choice["calls"]
            else:
                try:
                    result = request.run(self.alternative, self.adjust_variable.strip(),
                                         self.adjust_steps)
                except qpc.QuadpatchError as e:
                    if ring is None or e.field != "boundary.ring" or "unknown" not in e.message:
                        raise
                    # A server from before boundary.ring: fill without it, and say so.
                    del boundary["ring"]
                    ring, flat = None, 0
                    request = Request(client, sides, boundary, extra)
                    result = request.run(self.alternative, self.adjust_variable.strip(),
                                         self.adjust_steps)
                    request.warning = request.warning or (
                        "this quadpatch server does not take boundary.ring: filled without "
                        "continuing the surface")
                if choice is not None:
                    request.calls += choice["calls"]
            if choice is not None and choice.get("warning"):
                request.warning = request.warning or choice["warning"]
            fill.apply(bm, loop, result)
        except (fill.FillError, geo.CornerError) as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        except qpc.QuadpatchError as e:
            if e.code == "odd_total" and sides is not None:
                self.report({'ERROR'}, odd_message(loop, sides))
            else:
                self.report({'ERROR'}, server_message(e, client))
            return {'CANCELLED'}
        bmesh.update_edit_mesh(obj.data, loop_triangles=True, destructive=True)
        seconds = time.perf_counter() - started
        record(context, loop, corners, sides, result, request, seconds, ring, flat, choice)
        if request.warning:
            self.report({'WARNING'}, request.warning)
        else:
            self.report({'INFO'}, f"quadpatch: {len(result['mesh']['faces'])} faces, "
                        f"{_irregular_count(result)} irregular vertices, "
                        f"{seconds * 1000:.0f} ms")
        return {'FINISHED'}


def call_with_progress(context, call, share=0.6):
    """Runs `call()` on a thread while Blender's progress indicator (the cursor's counter in
    the UI) ticks towards `share` of the whole; returns its result or raises its exception."""
    out = {}

    def work():
        try:
            out["result"] = call()
        except BaseException as e:  # handed to the caller's thread
            out["error"] = e

    wm = context.window_manager
    thread = threading.Thread(target=work, daemon=True)
    thread.start()
    waited = 0.0
    while thread.is_alive():
        thread.join(0.05)
        waited += 0.05
        # approaches `share` without reaching it: half of it after one second
        wm.progress_update(100.0 * share * waited / (waited + 1.0))
    if "error" in out:
        raise out["error"]
    return out["result"]


def record_remesh(context, net, answer, new_faces, edge_length, seconds):
    last = context.window_manager.quadpatch_last_remesh
    quality = answer.get("quality") or {}
    last.valid = True
    last.patches = len(net.faces)
    last.faces = len(new_faces)
    last.curves = len(answer.get("counts", []))
    last.border = len(net.border)
    last.edge_length = edge_length
    last.deviation = float(answer.get("deviation", 0.0) or 0.0)
    last.optimal = bool(answer.get("optimal", False))
    last.irregular = int(quality.get("irregular_vertices", 0) or 0)
    last.max_valence = int(quality.get("max_valence", 0) or 0)
    last.min_scaled_jacobian = float(quality.get("min_scaled_jacobian", 0.0) or 0.0)
    last.mean_scaled_jacobian = float(quality.get("mean_scaled_jacobian", 0.0) or 0.0)
    last.inverted_quads = int(quality.get("inverted_quads", 0) or 0)
    last.milliseconds = seconds * 1000.0


class MESH_OT_quadpatch_remesh(bpy.types.Operator):
    """Replace the selected faces by one welded quad mesh from a quadpatch server: every face is
    a patch, its vertices the corners, its edges the curves whose edge counts the server
    chooses"""

    bl_idname = "mesh.quadpatch_remesh"
    bl_label = "quadpatch Remesh Faces"
    bl_options = {'REGISTER', 'UNDO'}

    edge_length: bpy.props.FloatProperty(
        name="Edge Length", default=0.0, min=0.0, soft_max=10.0, unit='LENGTH',
        description="Target length of one new edge (each edge of the selection gets about "
        "its length / this many edges); 0 = automatic: with Border Keep and faces around the "
        "selection, the border edges' mean length; else the selected faces' mean edge length "
        f"/ {remesh.AUTO_DIVISIONS}")
    use_regularity: bpy.props.BoolProperty(
        name="Set Regularity", default=False,
        description="Send the Regularity weight (off: the server's default)")
    regularity: bpy.props.FloatProperty(
        name="Regularity", default=1.0, min=0.0, max=1000.0, soft_max=10.0,
        description="Weight of regular patches (opposite sides of a quad patch equal, so it "
        "has no singularity) against one edge of deviation from the edge length")
    border: bpy.props.EnumProperty(
        name="Border", default='KEEP',
        items=[('KEEP', "Keep", "Edges between a selected and an unselected face stay one "
                "edge each: the faces outside are not changed"),
               ('SUBDIVIDE', "Subdivide", "Edges between a selected and an unselected face "
                "follow the edge length too; the faces outside gain the new vertices on them "
                "(a quad there may become an N-gon)")],
        description="What the border of a partial selection does")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and context.mode == 'EDIT_MESH'

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "edge_length")
        row = layout.row(heading="Regularity")
        row.prop(self, "use_regularity", text="")
        sub = row.row()
        sub.active = self.use_regularity
        sub.prop(self, "regularity", text="")
        layout.prop(self, "border")
        last = context.window_manager.quadpatch_last_remesh
        if last.valid:
            layout.label(text=f"{last.faces} quads from {last.patches} faces, "
                         f"{last.irregular} irregular")

    def execute(self, context):
        started = time.perf_counter()
        obj = context.edit_object
        bm = bmesh.from_edit_mesh(obj.data)
        client = client_for(context)
        wm = context.window_manager
        net = None
        wm.progress_begin(0.0, 100.0)
        try:
            net = remesh.Network(bm)
            edge_length = self.edge_length or net.automatic_edge_length(self.border)
            body = net.request(edge_length, self.border)
            if self.use_regularity:
                body["regularity"] = self.regularity
            answer = call_with_progress(context, lambda: client.network(**body))
            wm.progress_update(60.0)
            new_faces = remesh.apply(bm, net, answer, self.border,
                                     lambda f: wm.progress_update(60.0 + 40.0 * f))
        except fill.FillError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        except qpc.QuadpatchError as e:
            where = net.face_name(e.field) if net is not None else None
            message = server_message(e, client)
            if where:
                message += f" ({where} of the selection)"
            self.report({'ERROR'}, message)
            return {'CANCELLED'}
        finally:
            wm.progress_end()
        bmesh.update_edit_mesh(obj.data, loop_triangles=True, destructive=True)
        seconds = time.perf_counter() - started
        record_remesh(context, net, answer, new_faces, edge_length, seconds)
        last = wm.quadpatch_last_remesh
        self.report({'INFO'}, f"quadpatch Remesh: {len(new_faces)} quads from {len(net.faces)} "
                    f"faces, {last.irregular} irregular vertices, {seconds * 1000:.0f} ms")
        return {'FINISHED'}


class QUADPATCH_OT_check_server(bpy.types.Operator):
    """Ask the quadpatch server whether it is up"""

    bl_idname = "quadpatch.check_server"
    bl_label = "Check Server"

    def execute(self, context):
        client = client_for(context)
        try:
            client.health()
        except qpc.QuadpatchError as e:
            self.report({'ERROR'}, server_message(e, client))
            return {'CANCELLED'}
        self.report({'INFO'}, f"quadpatch server at {client.url} is up")
        return {'FINISHED'}


classes = (MESH_OT_quadpatch_fill, MESH_OT_quadpatch_remesh, QUADPATCH_OT_check_server)
