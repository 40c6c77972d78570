#!/usr/bin/env python3
"""Validates recorded HTTP answers against the server's own OpenAPI document.

Usage: openapi_check.py OPENAPI_JSON ANSWERS_DIR [--ignore-codes CODE,...]

ANSWERS_DIR holds one record per exchange, as tests/integration/run.sh writes them:
  N.meta     "METHOD PATH STATUS" on one line (PATH as sent, query included)
  N.headers  the answer's header block (curl -D)
  N.body     the answer's body
  N.request  the request body, when one was sent

Checks, each failure one line on stdout (exit status 1 if any):
  - the document is OpenAPI 3.0 and every schema in it is a valid JSON Schema (draft 7, after
    the OpenAPI dialect is translated: nullable, $ref);
  - every answer of a documented operation has a documented status and content type, and its
    JSON body validates against the schema of that status (a 503 also carries a positive
    integer Retry-After);
  - an answer of a path without that method is 405 (path documented) or 404, and static
    files are 200 or 404; every error body validates against the Error schema of its status;
  - the request body of every 2xx answer validates against the operation's request schema
    (so the document takes every request the server takes);
  - every error code the document lists was seen at least once, but those in --ignore-codes
    (codes no test input can produce).
Uses the python3-jsonschema package (Debian 12), nothing else.
"""
import copy
import json
import os
import re
import sys

import jsonschema

failures = []


def fail(message):
    failures.append(message)
    print("FAIL: " + message)


def translate(schema, components, seen=()):
    """The OpenAPI 3.0 schema object as a self-contained draft 7 JSON Schema."""
    if isinstance(schema, list):
        return [translate(s, components, seen) for s in schema]
    if not isinstance(schema, dict):
        return schema
    if "$ref" in schema:
        ref = schema["$ref"]
        prefix = "#/components/schemas/"
        if not ref.startswith(prefix) or ref[len(prefix):] not in components:
            fail("unresolvable $ref " + ref)
            return {}
        name = ref[len(prefix):]
        if name in seen:
            fail("recursive schema " + name + " (not supported by this check)")
            return {}
        return translate(components[name], components, seen + (name,))
    out = {}
    for key, value in schema.items():
        if key in ("example", "nullable", "description"):
            continue
        if key == "properties":
            out[key] = {k: translate(v, components, seen) for k, v in value.items()}
        elif key in ("items", "additionalProperties", "not"):
            out[key] = translate(value, components, seen)
        elif key in ("oneOf", "anyOf", "allOf"):
            out[key] = [translate(v, components, seen) for v in value]
        else:
            out[key] = copy.deepcopy(value)
    if schema.get("nullable"):
        if "type" in out:
            out["type"] = [out["type"], "null"]
            if "enum" in out:
                out["enum"] = list(out["enum"]) + [None]
        else:
            out = {"anyOf": [out, {"type": "null"}]}
    return out


def validate(instance, schema, what):
    errors = sorted(jsonschema.Draft7Validator(schema).iter_errors(instance), key=lambda e: list(e.path))
    for e in errors[:5]:
        where = "/".join(str(p) for p in e.absolute_path) or "(root)"
        fail("%s: %s at %s" % (what, e.message[:300], where))
    return not errors


def media_type(header_block):
    m = re.search(r"^content-type:\s*([^;\r\n]*)", header_block, re.I | re.M)
    return m.group(1).strip().lower() if m else ""


def header(header_block, name):
    m = re.search(r"^" + re.escape(name) + r":\s*([^\r\n]*)", header_block, re.I | re.M)
    return m.group(1).strip() if m else None


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    ignore = set()
    if "--ignore-codes" in argv:
        ignore = set(argv[argv.index("--ignore-codes") + 1].split(","))
    with open(argv[1]) as f:
        doc = json.load(f)
    if not str(doc.get("openapi", "")).startswith("3.0"):
        fail("not an OpenAPI 3.0 document: openapi = %r" % doc.get("openapi"))
    components = doc.get("components", {}).get("schemas", {})
    schemas = {name: translate(s, components) for name, s in components.items()}
    for name, s in schemas.items():
        try:
            jsonschema.Draft7Validator.check_schema(s)
        except jsonschema.SchemaError as e:
            fail("schema %s is no valid JSON Schema: %s" % (name, e.message))
    documented_codes = set(schemas.get("Error", {}).get("properties", {}).get("error", {})
                           .get("properties", {}).get("code", {}).get("enum", []))
    if not documented_codes:
        fail("the Error schema lists no codes")

    seen_codes = set()
    answers = json_bodies = requests = 0
    records = sorted({f.split(".")[0] for f in os.listdir(argv[2])}, key=lambda s: int(s))
    for n in records:
        base = os.path.join(argv[2], n)
        with open(base + ".meta") as f:
            method, target, status = f.read().split()
        with open(base + ".headers", errors="replace") as f:
            headers = f.read()
        with open(base + ".body", "rb") as f:
            raw = f.read()
        answers += 1
        path = target.split("?", 1)[0]
        what = "%s %s -> %s" % (method, target[:80], status)
        if method in ("HEAD", "OPTIONS"):
            continue
        ctype = media_type(headers)
        body = None
        if ctype == "application/json":
            try:
                body = json.loads(raw.decode("utf-8"))
                json_bodies += 1
            except (ValueError, UnicodeDecodeError) as e:
                fail("%s: the JSON body does not parse (%s)" % (what, e))
                continue
        if isinstance(body, dict) and isinstance(body.get("error"), dict):
            seen_codes.add(body["error"].get("code"))
        if isinstance(body, dict) and isinstance(body.get("results"), list):
            for r in body["results"]:
                if isinstance(r, dict) and isinstance(r.get("error"), dict):
                    seen_codes.add(r["error"].get("code"))
        op = doc.get("paths", {}).get(path, {}).get(method.lower())
        if op is None:
            if path in doc.get("paths", {}):
                want = {"405"}
            elif method == "GET":
                want = {"200", "404"}  # a static file, or none
            else:
                want = {"404", "405"}
            if status not in want:
                fail("%s: an undocumented operation may answer %s only" % (what, "/".join(sorted(want))))
            if status != "200" or ctype == "application/json":
                if body is None:
                    fail("%s: an error without a JSON body" % what)
                elif status in ("404", "405"):
                    validate(body, schemas.get("Error" + status, {}), what)
            continue
        responses = op.get("responses", {})
        if status not in responses:
            fail("%s: status %s is not documented for this operation" % (what, status))
            continue
        content = responses[status].get("content", {})
        if ctype not in content:
            fail("%s: content type %r is not documented (documented: %s)" % (what, ctype, ", ".join(content)))
            continue
        if body is not None:
            validate(body, translate(content[ctype].get("schema", {}), components), what)
        if status == "503":
            retry = header(headers, "Retry-After")
            if retry is None or not retry.isdigit() or int(retry) < 1:
                fail("%s: 503 without a positive integer Retry-After (got %r)" % (what, retry))
        request_schema = op.get("requestBody", {}).get("content", {}).get("application/json", {}).get("schema")
        if status.startswith("2") and request_schema and os.path.exists(base + ".request"):
            with open(base + ".request", "rb") as f:
                try:
                    sent = json.loads(f.read().decode("utf-8"))
                except ValueError:
                    fail("%s: the server took a request body that is not JSON" % what)
                    continue
            requests += 1
            validate(sent, translate(request_schema, components), what + " (its request body)")

    missing = sorted(documented_codes - seen_codes - ignore)
    if missing:
        fail("documented error codes no answer produced: " + ", ".join(missing))
    unknown = sorted(c for c in seen_codes - documented_codes if c)
    if unknown:
        fail("error codes answered but not documented: " + ", ".join(unknown))
    print("openapi_check: %d answers (%d JSON bodies, %d request bodies) against %d schemas; "
          "%d error codes seen; %d failures" % (answers, json_bodies, requests, len(schemas),
                                                len(seen_codes), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
