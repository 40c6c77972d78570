"""clients/python/quadpatch_client.py against a started server (QUADPATCH_URL).

Run by tests/blender/run.sh with the system python3: python3 client_test.py
"""

import http.server
import os
import socket
import sys
import threading
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "clients", "python"))
import quadpatch_client as qp  # noqa: E402

URL = os.environ["QUADPATCH_URL"]
DEAD_URL = os.environ["QUADPATCH_DEAD_URL"]  # nothing listens there
EXAMPLE = {"id": 1, "permutation": 3, "variables": {"p0": 1, "p1": 2, "p2": 2, "p3": 3, "x": 3}}


class Routes(unittest.TestCase):
    def test_health(self):
        self.assertEqual(qp.health()["status"], "ok")  # URL from the environment

    def test_default_url_follows_the_environment(self):
        self.assertEqual(qp.Client().url, URL)
        saved = os.environ.pop("QUADPATCH_URL")
        try:
            self.assertEqual(qp.Client().url, "http://127.0.0.1:8080")
            self.assertEqual(qp.Client("http://example.invalid:1/").url,
                             "http://example.invalid:1")
        finally:
            os.environ["QUADPATCH_URL"] = saved

    def test_quadrangulate(self):
        r = qp.quadrangulate([8, 6, 4, 10], url=URL, timeout=5)
        self.assertEqual(r["sides"], [8, 6, 4, 10])
        self.assertEqual([len(s) - 1 for s in r["mesh"]["sides"]], [8, 6, 4, 10])
        self.assertTrue(all(len(f) == 4 for f in r["mesh"]["faces"]))
        self.assertIn("min_scaled_jacobian", r["quality"])

    def test_quadrangulate_with_points_and_extras(self):
        points = [[i, 0, 0] for i in range(3)] + [[3, i, 0] for i in range(3)] + \
                 [[3 - i, 3, 0] for i in range(3)] + [[0, 3 - i, 0] for i in range(3)]
        r = qp.quadrangulate([3, 3, 3, 3], boundary={"points": points}, alternatives=True,
                             controls=True)
        self.assertEqual(r["mesh"]["vertices"][r["mesh"]["corners"][2]], [3, 3, 0])
        self.assertIn("alternatives", r)
        self.assertIn("controls", r)

    def test_loop_chooses_the_corners(self):
        # A regular octagon, two edges a side: four of its eight corners, a plain grid.
        import math
        points = []
        for k in range(8):
            a, b = 2 * math.pi * k / 8, 2 * math.pi * (k + 1) / 8
            for j in range(2):
                t = j / 2
                points.append([math.cos(a) + (math.cos(b) - math.cos(a)) * t,
                               math.sin(a) + (math.sin(b) - math.sin(a)) * t])
        r = qp.loop(points)
        self.assertEqual(len(r["loop"]["corners"]), 4)
        self.assertEqual(r["sides"], [4, 4, 4, 4])
        self.assertEqual(r["singularities"], [])
        self.assertEqual(len(r["loop"]["vertices"]), 16)
        alt = r["loop"]["alternatives"][0]
        back = qp.loop(points, corners=alt["corners"])
        self.assertEqual(back["loop"]["corners"], alt["corners"])
        self.assertEqual(len(qp.loop(points, num_sides=3)["loop"]["corners"]), 3)
        self.assertEqual(len(qp.loop(points, num_sides=[5, 6], corners=[2])["loop"]["corners"]) in
                         (5, 6), True)
        self.assertIn("<svg", qp.loop(points, format="svg"))
        with self.assertRaises(qp.QuadpatchError) as e:
            qp.loop(points[:-1])
        self.assertEqual((e.exception.code, e.exception.field), ("odd_total", "boundary.loop"))

    def test_obj_and_svg(self):
        obj = qp.quadrangulate([3, 5, 2, 4], format="obj")
        self.assertTrue(obj.startswith("# quadpatch"))
        self.assertEqual(sum(line.startswith("f ") for line in obj.splitlines()),
                         len(qp.quadrangulate([3, 5, 2, 4])["mesh"]["faces"]))
        self.assertIn("<svg", qp.quadrangulate([3, 5, 2, 4], format="svg"))
        with self.assertRaises(ValueError):
            qp.quadrangulate([3, 5, 2, 4], format="png")

    def test_alternatives(self):
        r = qp.alternatives([4, 4, 4, 4, 4, 4])
        self.assertEqual(r["sides"], [4, 4, 4, 4, 4, 4])
        self.assertGreater(len(r["alternatives"]), 1)
        self.assertTrue(all(a["faces"] > 0 and a["irregular_vertices"] >= 0
                            for a in r["alternatives"]))

    def test_adjust_and_transfer(self):
        up = qp.adjust([8, 6, 4, 10], EXAMPLE, "p0", "increase", controls=True)
        self.assertEqual(up["pattern"]["variables"]["p0"], 2)
        self.assertIn("controls", up)
        moved = qp.transfer([8, 6, 4, 10], EXAMPLE, "p0", "p2")
        self.assertEqual(moved["pattern"]["variables"]["p0"], 0)
        self.assertEqual(moved["pattern"]["variables"]["p2"], 3)

    def test_batch(self):
        results = qp.batch([{"sides": [8, 6, 4, 10]}, {"sides": [3, 5, 2, 3]}])
        self.assertEqual(len(results), 2)
        self.assertIn("mesh", results[0])
        self.assertIsNone(qp.QuadpatchError.from_entry(results[0]))
        err = qp.QuadpatchError.from_entry(results[1])
        self.assertEqual((err.code, err.field), ("odd_total", "sides"))

    def test_network(self):
        # two unit squares side by side: 6 vertices, 7 curves, the middle one shared
        vertices = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0]]
        patches = [[0, 1, 4, 3], [1, 2, 5, 4]]
        r = qp.network(vertices, patches, 0.25)
        self.assertEqual(len(r["counts"]), 7)
        self.assertTrue(all(c["count"] == 4 for c in r["counts"]))
        self.assertEqual(len(r["mesh"]["faces"]), 32)
        self.assertEqual(r["mesh"]["vertices"][:6], vertices)  # network vertices first
        fixed = qp.network(vertices, patches, 0.25, fixed=[{"ends": [1, 4], "count": 2}])
        middle = [c for c in fixed["counts"] if sorted(c["ends"]) == [1, 4]]
        self.assertEqual(middle[0]["count"], 2)
        obj = qp.Client().network(vertices, patches, 0.5, format="obj")
        self.assertIn("\nf ", obj)
        with self.assertRaises(qp.QuadpatchError) as e:
            qp.network(vertices, [[0, 1, 4, 3], [1, 2, 5, 99]], 0.25)
        self.assertEqual((e.exception.code, e.exception.status), ("invalid_field", 400))
        self.assertTrue(e.exception.field.startswith("patches[1]"), e.exception.field)

    def test_patterns(self):
        keys = {p["key"] for p in qp.patterns()["patterns"]}
        self.assertIn("4_1", keys)
        self.assertEqual(len(keys), 20)

    def test_limits_where_the_server_has_them(self):
        try:
            limits = qp.limits()
        except qp.QuadpatchError as e:  # a server from before GET /v1/limits
            self.assertEqual((e.code, e.status), ("not_found", 404))
        else:
            self.assertGreaterEqual(limits["max_sides"], 16)


class Errors(unittest.TestCase):
    def test_typed_domain_error(self):
        with self.assertRaises(qp.QuadpatchError) as caught:
            qp.quadrangulate([3, 5, 2, 3])
        e = caught.exception
        self.assertEqual((e.code, e.field, e.status), ("odd_total", "sides", 422))
        self.assertIn("13", e.message)
        self.assertTrue(e.request_id)
        self.assertIn("odd_total", str(e))

    def test_invalid_field_and_pass_through_fields(self):
        with self.assertRaises(qp.QuadpatchError) as caught:
            qp.quadrangulate([2, 2], bogus=1)
        e = caught.exception
        self.assertEqual((e.code, e.field, e.status), ("invalid_field", "bogus", 400))

    def test_not_found(self):
        with self.assertRaises(qp.QuadpatchError) as caught:
            qp.Client(URL)._call("GET", "/v1/nothing")
        self.assertEqual((caught.exception.code, caught.exception.status), ("not_found", 404))

    def test_unreachable(self):
        with self.assertRaises(qp.QuadpatchError) as caught:
            qp.health(url=DEAD_URL, timeout=2)
        e = caught.exception
        self.assertEqual((e.code, e.status), ("unreachable", None))
        self.assertIn(DEAD_URL, e.message)

    def test_invalid_url(self):
        for url in ("ftp://127.0.0.1:1", "127.0.0.1:8080"):
            with self.assertRaises(qp.QuadpatchError) as caught:
                qp.health(url=url)
            self.assertEqual(caught.exception.code, "invalid_url")

    def test_timeout(self):
        # Accepts connections and never answers.
        silent = socket.socket()
        silent.bind(("127.0.0.1", 0))
        silent.listen(4)
        try:
            url = f"http://127.0.0.1:{silent.getsockname()[1]}"
            start = time.monotonic()
            with self.assertRaises(qp.QuadpatchError) as caught:
                qp.quadrangulate([2, 2], url=url, timeout=0.3)
            self.assertLess(time.monotonic() - start, 3.0)
            self.assertEqual((caught.exception.code, caught.exception.status), ("timeout", None))
            self.assertIn(url, caught.exception.message)
        finally:
            silent.close()

    def test_not_a_quadpatch_answer(self):
        class Proxy(http.server.BaseHTTPRequestHandler):
            def do_GET(self):
                body = b"<html>bad gateway</html>"
                self.send_response(502)
                self.send_header("Content-Type", "text/html")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *args):
                pass

        server = http.server.HTTPServer(("127.0.0.1", 0), Proxy)
        thread = threading.Thread(target=server.serve_forever, daemon=True)
        thread.start()
        try:
            with self.assertRaises(qp.QuadpatchError) as caught:
                qp.health(url=f"http://127.0.0.1:{server.server_port}")
            self.assertEqual((caught.exception.code, caught.exception.status),
                             ("bad_response", 502))
        finally:
            server.shutdown()
            server.server_close()


if __name__ == "__main__":
    result = unittest.main(exit=False, verbosity=1).result
    bad = len(result.failures) + len(result.errors)
    print(f"{result.testsRun - bad} passed, {bad} failed")
    sys.exit(1 if bad else 0)
