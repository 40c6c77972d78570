"""A small client for the quadpatch HTTP service (standard library only).

One function per route; each takes the base URL (``url``, default: the ``QUADPATCH_URL``
environment variable, else ``http://127.0.0.1:8080``) and a ``timeout`` in seconds, and
returns the decoded JSON answer (``format="obj"`` / ``"svg"`` return the text). Every failure
raises :class:`QuadpatchError`, which carries the server's ``code``, ``message``, ``field``
and the HTTP ``status``; failures that never reached an answer have codes of their own:

- ``unreachable``: no connection (nothing listening, unknown host, refused); status None
- ``timeout``: no answer within ``timeout`` seconds; status None
- ``invalid_url``: the base URL is not an http(s) URL; status None
- ``bad_response``: an answer that is not the JSON the route promises (e.g. an HTML error
  page from a proxy); status is the HTTP status

Usage::

    import quadpatch_client as qp
    result = qp.quadrangulate([8, 6, 4, 10])
    result["mesh"]["faces"]
    filled = qp.loop(points)            # a closed loop: the server chooses the corners
    filled["loop"]["corners"], filled["loop"]["alternatives"]
    try:
        qp.quadrangulate([3, 5, 2, 3])
    except qp.QuadpatchError as e:
        print(e.code, e.field, e.status, e.message)   # odd_total sides 422 ...

:class:`Client` keeps the URL and timeout for repeated calls (the functions are thin
wrappers around one). Fields a route may gain later (``odd``, ``prefer``, ``layout``,
``deadline_ms``, ...) pass through as keyword arguments.
"""

import json
import os
import socket
import urllib.error
import urllib.parse
import urllib.request

__all__ = [
    "DEFAULT_URL",
    "DEFAULT_TIMEOUT",
    "QuadpatchError",
    "Client",
    "default_url",
    "quadrangulate",
    "loop",
    "alternatives",
    "adjust",
    "transfer",
    "batch",
    "network",
    "patterns",
    "limits",
    "health",
]

DEFAULT_URL = "http://127.0.0.1:8080"
DEFAULT_TIMEOUT = 10.0


def default_url():
    """The base URL used when none is given: $QUADPATCH_URL, else DEFAULT_URL."""
    return os.environ.get("QUADPATCH_URL") or DEFAULT_URL


def _add_choice(body, pattern, boundary, alternatives, controls):
    """The fields the result routes share, each only when given."""
    if pattern is not None:
        body["pattern"] = pattern
    if boundary is not None:
        body["boundary"] = boundary
    if alternatives:
        body["alternatives"] = True
    if controls:
        body["controls"] = True


class QuadpatchError(Exception):
    """A failed call: the server's typed error, or a transport failure.

    Attributes: ``code`` (the server's stable code, or ``unreachable`` / ``timeout`` /
    ``invalid_url`` / ``bad_response``), ``message``, ``field`` (the request field to blame,
    or None), ``status`` (HTTP status, None when no answer came), ``url`` (what was called)
    and ``request_id`` (the server's X-Request-Id, when it answered).
    """

    def __init__(self, code, message, field=None, status=None, url=None, request_id=None):
        super().__init__(message)
        self.code = code
        self.message = message
        self.field = field
        self.status = status
        self.url = url
        self.request_id = request_id

    def __str__(self):
        where = f" (field {self.field})" if self.field else ""
        status = f" [HTTP {self.status}]" if self.status is not None else ""
        return f"{self.code}{status}: {self.message}{where}"

    @staticmethod
    def from_entry(entry):
        """The error of one /v1/batch entry as a QuadpatchError (status None), or None when
        the entry is a result."""
        err = entry.get("error") if isinstance(entry, dict) else None
        if not isinstance(err, dict):
            return None
        return QuadpatchError(str(err.get("code", "")), str(err.get("message", "")),
                              err.get("field"))

    def __repr__(self):
        return (f"QuadpatchError(code={self.code!r}, message={self.message!r}, "
                f"field={self.field!r}, status={self.status!r})")


def _error_from_body(body, status, url, request_id):
    """QuadpatchError from an error answer, or None when the body is not {"error": {...}}."""
    try:
        data = json.loads(body.decode("utf-8", "replace"))
    except ValueError:
        return None
    err = data.get("error") if isinstance(data, dict) else None
    if not isinstance(err, dict) or not isinstance(err.get("code"), str):
        return None
    return QuadpatchError(err["code"], str(err.get("message", "")), err.get("field"), status,
                          url, request_id)


def _is_timeout(exc):
    return isinstance(exc, (socket.timeout, TimeoutError))


class Client:
    """The routes of one quadpatch server.

    ``url``: base URL (None: :func:`default_url`); ``timeout``: seconds for connecting and for
    each read; ``headers``: extra request headers (e.g. ``{"X-Request-Id": "..."}``).
    """

    def __init__(self, url=None, timeout=DEFAULT_TIMEOUT, headers=None):
        self.url = (url or default_url()).rstrip("/")
        self.timeout = timeout
        self.headers = dict(headers or {})

    # -- transport ---------------------------------------------------------------------

    def _call(self, method, path, body=None, query=None, expect_json=True):
        url = self.url + path
        if query:
            url += "?" + urllib.parse.urlencode(query)
        parsed = urllib.parse.urlsplit(url)
        if parsed.scheme not in ("http", "https") or not parsed.netloc:
            raise QuadpatchError("invalid_url", f"{self.url!r} is not an http:// or https:// URL",
                                 url=url)
        data = None
        headers = {"Accept": "application/json", **self.headers}
        if body is not None:
            data = json.dumps(body, separators=(",", ":")).encode("utf-8")
            headers["Content-Type"] = "application/json"
        request = urllib.request.Request(url, data=data, headers=headers, method=method)
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                status = response.status
                request_id = response.headers.get("X-Request-Id")
                raw = response.read()
        except urllib.error.HTTPError as e:
            request_id = e.headers.get("X-Request-Id") if e.headers else None
            try:
                raw = e.read()
            except Exception:  # the body may be cut off; the status still says what happened
                raw = b""
            err = _error_from_body(raw, e.code, url, request_id)
            if err is None:
                err = QuadpatchError("bad_response",
                                     f"HTTP {e.code} {e.reason} without a quadpatch error body",
                                     status=e.code, url=url, request_id=request_id)
            raise err from None
        except urllib.error.URLError as e:
            if _is_timeout(e.reason):
                raise QuadpatchError("timeout", f"no answer from {self.url} within "
                                     f"{self.timeout:g} s", url=url) from None
            raise QuadpatchError("unreachable", f"cannot reach {self.url}: {e.reason}",
                                 url=url) from None
        except OSError as e:  # timeouts while reading, resets, refused on some platforms
            if _is_timeout(e):
                raise QuadpatchError("timeout", f"no answer from {self.url} within "
                                     f"{self.timeout:g} s", url=url) from None
            raise QuadpatchError("unreachable", f"cannot reach {self.url}: {e}", url=url) from None
        if not expect_json:
            return raw.decode("utf-8", "replace")
        try:
            return json.loads(raw.decode("utf-8"))
        except ValueError:
            raise QuadpatchError("bad_response", f"the answer of {path} is not JSON",
                                 status=status, url=url, request_id=request_id) from None

    def _result(self, path, body, format):
        if format in (None, "json"):
            return self._call("POST", path, body)
        if format not in ("obj", "svg"):
            raise ValueError("format must be 'json', 'obj' or 'svg'")
        return self._call("POST", path, body, query={"format": format}, expect_json=False)

    # -- routes ------------------------------------------------------------------------

    def quadrangulate(self, sides, pattern=None, boundary=None, alternatives=False,
                      controls=False, format="json", **fields):
        """POST /v1/quadrangulate: the result for ``sides`` (list of edge counts).

        ``pattern``: an explicit ``{"id", "permutation", "variables"}``; ``boundary``:
        ``{"corners": [...]}`` or ``{"points": [...]}`` (plus ``"ring"`` where the server has
        it), or with ``sides`` None ``{"loop": [...]}``: the server chooses the corners (then
        ``corners=`` pins loop indices and ``num_sides=`` restricts N; the answer's ``loop``
        holds the chosen corners, sides, score and the other corner sets); ``alternatives`` /
        ``controls``: add those lists; ``format``: "json" (a dict), "obj" or "svg" (text).
        Other keyword arguments are sent as request fields.
        """
        body = {**({} if sides is None else {"sides": list(sides)}), **fields}
        _add_choice(body, pattern, boundary, alternatives, controls)
        return self._result("/v1/quadrangulate", body, format)

    def loop(self, points, corners=None, num_sides=None, ring=None, alternatives=False,
             controls=False, format="json", **fields):
        """POST /v1/quadrangulate with ``boundary.loop``: fills the closed loop ``points``
        (``[x, y]`` or ``[x, y, z]`` each, in order) with the corners the server chooses.

        ``corners``: loop indices that must be corners (alone: exactly these; an answer's
        ``loop["corners"]`` or an alternative's sent back gives that fill); ``num_sides``: an
        int or a list of the allowed numbers of sides; ``ring``: one point per loop point, the
        surface just outside. The answer's ``loop`` holds the chosen ``corners``, ``sides``,
        ``score``, the mesh vertex of every loop point (``vertices``) and the other corner
        sets (``alternatives``, best first). Other keyword arguments (``odd``, ``prefer``,
        ``layout``, ...) are sent as request fields.
        """
        boundary = {"loop": [list(p) for p in points]}
        if ring is not None:
            boundary["ring"] = [list(p) for p in ring]
        body = {"boundary": boundary, **fields}
        if corners is not None:
            body["corners"] = list(corners)
        if num_sides is not None:
            body["num_sides"] = num_sides if isinstance(num_sides, int) else list(num_sides)
        _add_choice(body, None, None, alternatives, controls)
        return self._result("/v1/quadrangulate", body, format)

    def alternatives(self, sides, **fields):
        """POST /v1/alternatives: ``{"sides", "alternatives": [...]}``, best first."""
        return self._call("POST", "/v1/alternatives", {"sides": list(sides), **fields})

    def adjust(self, sides, pattern, variable, direction, boundary=None, alternatives=False,
               controls=False, format="json", **fields):
        """POST /v1/adjust: one step of ``variable`` (``"increase"`` or ``"decrease"``).
        ``pattern`` None leaves it out (for servers that take ``layout=`` instead)."""
        body = {"sides": list(sides), "variable": variable, "direction": direction, **fields}
        _add_choice(body, pattern, boundary, alternatives, controls)
        return self._result("/v1/adjust", body, format)

    def transfer(self, sides, pattern, source, target, boundary=None, alternatives=False,
                 controls=False, format="json", **fields):
        """POST /v1/transfer: moves one unit from variable ``source`` to ``target``
        (``pattern`` None: left out, as in :meth:`adjust`)."""
        body = {"sides": list(sides), "from": source, "to": target, **fields}
        _add_choice(body, pattern, boundary, alternatives, controls)
        return self._result("/v1/transfer", body, format)

    def batch(self, requests):
        """POST /v1/batch: a list with one entry per request body, in order; an entry that
        failed is ``{"error": {...}}`` (see :meth:`QuadpatchError.from_entry`)."""
        return self._call("POST", "/v1/batch", {"requests": list(requests)})["results"]

    def network(self, vertices, patches, edge_length, format="json", **fields):
        """POST /v1/network: one welded quad mesh for a patch network. ``vertices``:
        ``[[x, y, z], ...]``; ``patches``: per patch its corners (vertex indices) in order;
        ``edge_length``: the target length of one mesh edge. Other keyword arguments
        (``fixed``, ``previous``, ``regularity``, ``curves``, ...) are sent as request fields;
        ``format="obj"`` returns the mesh as OBJ text."""
        body = {"vertices": [list(v) for v in vertices], "patches": [list(p) for p in patches],
                "edge_length": edge_length, **fields}
        if format in (None, "json"):
            return self._call("POST", "/v1/network", body)
        if format != "obj":
            raise ValueError("format must be 'json' or 'obj'")
        return self._call("POST", "/v1/network", body, query={"format": format},
                          expect_json=False)

    def patterns(self):
        """GET /v1/patterns: the catalogue, ``{"patterns": [...]}``."""
        return self._call("GET", "/v1/patterns")

    def limits(self):
        """GET /v1/limits: the server's stated limits (servers that have the route)."""
        return self._call("GET", "/v1/limits")

    def health(self):
        """GET /healthz: ``{"status": "ok", ...}``."""
        return self._call("GET", "/healthz")


def _client(url, timeout):
    return Client(url, DEFAULT_TIMEOUT if timeout is None else timeout)


def quadrangulate(sides, pattern=None, boundary=None, alternatives=False, controls=False,
                  format="json", url=None, timeout=None, **fields):
    """POST /v1/quadrangulate (see :meth:`Client.quadrangulate`)."""
    return _client(url, timeout).quadrangulate(sides, pattern, boundary, alternatives, controls,
                                               format, **fields)


def loop(points, corners=None, num_sides=None, ring=None, alternatives=False, controls=False,
         format="json", url=None, timeout=None, **fields):
    """POST /v1/quadrangulate with boundary.loop (see :meth:`Client.loop`)."""
    return _client(url, timeout).loop(points, corners, num_sides, ring, alternatives, controls,
                                      format, **fields)


def alternatives(sides, url=None, timeout=None, **fields):
    """POST /v1/alternatives (see :meth:`Client.alternatives`)."""
    return _client(url, timeout).alternatives(sides, **fields)


def adjust(sides, pattern, variable, direction, boundary=None, alternatives=False,
           controls=False, format="json", url=None, timeout=None, **fields):
    """POST /v1/adjust (see :meth:`Client.adjust`)."""
    return _client(url, timeout).adjust(sides, pattern, variable, direction, boundary,
                                        alternatives, controls, format, **fields)


def transfer(sides, pattern, source, target, boundary=None, alternatives=False, controls=False,
             format="json", url=None, timeout=None, **fields):
    """POST /v1/transfer (see :meth:`Client.transfer`)."""
    return _client(url, timeout).transfer(sides, pattern, source, target, boundary, alternatives,
                                          controls, format, **fields)


def batch(requests, url=None, timeout=None):
    """POST /v1/batch (see :meth:`Client.batch`)."""
    return _client(url, timeout).batch(requests)


def network(vertices, patches, edge_length, format="json", url=None, timeout=None, **fields):
    """POST /v1/network (see :meth:`Client.network`)."""
    return _client(url, timeout).network(vertices, patches, edge_length, format, **fields)


def patterns(url=None, timeout=None):
    """GET /v1/patterns."""
    return _client(url, timeout).patterns()


def limits(url=None, timeout=None):
    """GET /v1/limits (servers that have the route; others answer not_found)."""
    return _client(url, timeout).limits()


def health(url=None, timeout=None):
    """GET /healthz."""
    return _client(url, timeout).health()
