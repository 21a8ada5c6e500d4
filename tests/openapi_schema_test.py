#!/usr/bin/env python3
"""The OpenAPI document (api/openapi.json) tested against the parser (ctest openapi_schema).

1. The document parses, is OpenAPI 3.1-shaped (every endpoint of API.md, its bodies and answers),
   every $ref resolves and every schema is a valid JSON Schema 2020-12 schema.
2. Every scene of examples/*.json and tests/openapi/valid-scenes.json is valid by the schema and
   accepted by the parser; /v1/validate's answer for it matches the ValidateAnswer schema, and its
   canonical scene, sent again, is accepted and dumps to the same bytes. Their /v1/vertex-colors
   answers (every encoding, and some vertex_output.fields) match VertexColorsAnswer, and every
   error answer below matches Error.
3. Schema and parser agree. The schema is walked together with those scenes: at every place a
   schema property occurs, values are derived from the schema (its enum values, const, default,
   examples, each bound and the nearest value just outside it, a wrong type, a non-integer for an
   integer, an array one too short or too long, an unknown key, a required key left out, the keys
   of another primitive type) and put into the scene in place of the one there. For each, the
   schema's verdict must be the parser's (valid <=> 200), a rejection must be a 422 whose path is
   the field's JSON Pointer (or, when only the context rules the value out, a field of the same
   object), and every property and every enum value the schema lists must be accepted somewhere.
   "Just outside" a bound is the next 32-bit float beyond it, the precision the parser stores
   (below that the two round differently; see the report in docs/API.md's validate section).
4. Hand-written cases for the cross-field rules (the schema states them; both reject with the
   path the parser gives) and for the rules JSON Schema cannot state (the schema accepts; the
   parser answers 422 at the field, as the schema's descriptions say).

The parser runs through tests/validate_lines.cpp (api::validate_request), one scene per line.
"""

import argparse
import copy
import glob
import json
import math
import os
import re
import struct
import subprocess
import sys

import jsonschema
from jsonschema import Draft202012Validator

failures = []


def fail(message):
    failures.append(message)


# ---------------------------------------------------------------------------------------------
# Schema access


class Schemas:
    def __init__(self, doc):
        self.doc = doc
        self.components = doc["components"]
        self.validators = {}
        self.wrappers = {}
        self.names = {}  # id(schema) -> name, for messages
        for name, s in self.components["schemas"].items():
            self.names[id(s)] = name

    def resolve(self, ref):
        assert ref.startswith("#/"), ref
        node = self.doc
        for token in ref[2:].split("/"):
            node = node[token.replace("~1", "/").replace("~0", "~")]
        return node

    def validator(self, schema):
        key = id(schema)
        if key not in self.validators:
            if isinstance(schema, bool):
                v = Draft202012Validator(schema)
            else:
                # The refs point into the document's components: give the schema the same root.
                v = Draft202012Validator(dict(schema, components=self.components))
            self.validators[key] = (schema, v)  # keeps `schema` alive, so its id stays its own
        return self.validators[key][1]

    def all_of(self, schemas):
        """{"allOf": schemas}, one object per list of schemas (so that validators are reused)."""
        if len(schemas) == 1:
            return schemas[0]
        key = tuple(id(x) for x in schemas)
        if key not in self.wrappers:
            self.wrappers[key] = {"allOf": list(schemas)}
        return self.wrappers[key]

    def valid(self, schema, value):
        return self.validator(schema).is_valid(value)

    def named(self, name):
        return self.components["schemas"][name]

    def applying(self, schema, value, via_dependent=False):
        """[(subschema, via_dependent)]: the schema and every subschema that applies to `value`
        at the same place; via_dependent marks those a sibling key brought in (dependentSchemas),
        which constrain a field because of another one."""
        if isinstance(schema, bool):
            return []
        out = [(schema, via_dependent)]
        if "$ref" in schema:
            out += self.applying(self.resolve(schema["$ref"]), value, via_dependent)
        for s in schema.get("allOf", []):
            out += self.applying(s, value, via_dependent)
        for key in ("oneOf", "anyOf"):
            for s in schema.get(key, []):
                if self.valid(s, value):
                    out += self.applying(s, value, via_dependent)
        if "if" in schema:
            branch = "then" if self.valid(schema["if"], value) else "else"
            if branch in schema:
                out += self.applying(schema[branch], value, via_dependent)
        if isinstance(value, dict):
            for key, s in schema.get("dependentSchemas", {}).items():
                if key in value:
                    out += self.applying(s, value, True)
        return out

    def reachable(self, schema, seen=None):
        """Every subschema reachable from `schema` (for the coverage universe)."""
        seen = {} if seen is None else seen
        if isinstance(schema, bool) or id(schema) in seen:
            return seen
        seen[id(schema)] = schema
        if "$ref" in schema:
            self.reachable(self.resolve(schema["$ref"]), seen)
        for key in ("allOf", "oneOf", "anyOf", "prefixItems"):
            for s in schema.get(key, []):
                self.reachable(s, seen)
        for key in ("then", "else", "items"):
            if key in schema:
                self.reachable(schema[key], seen)
        for key in ("properties", "dependentSchemas"):
            for s in schema.get(key, {}).values():
                self.reachable(s, seen)
        if isinstance(schema.get("additionalProperties"), dict):
            self.reachable(schema["additionalProperties"], seen)
        return seen


def is_definition(schema):
    """An object schema that lists the keys it allows (as opposed to a constraint on them)."""
    return isinstance(schema, dict) and schema.get("additionalProperties") is False and "properties" in schema


# ---------------------------------------------------------------------------------------------
# JSON Pointer helpers


def escape(key):
    return key.replace("~", "~0").replace("/", "~1")


def tokens(pointer):
    return [t.replace("~1", "/").replace("~0", "~") for t in pointer.split("/")[1:]] if pointer else []


def set_at(doc, pointer, value):
    if not pointer:
        return value
    out = copy.deepcopy(doc)
    node = out
    parts = tokens(pointer)
    for t in parts[:-1]:
        node = node[int(t)] if isinstance(node, list) else node[t]
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return out


# ---------------------------------------------------------------------------------------------
# The parser


class Raw(str):
    """A body sent as it is (for what a JSON value cannot say, like a duplicate key)."""


class Parser:
    def __init__(self, binary):
        self.binary = binary

    def run(self, scenes, *options):
        """[(status, answer)] for each scene: a JSON value, or Raw text."""
        lines = [s if isinstance(s, Raw) else json.dumps(s) for s in scenes]
        assert all("\n" not in line for line in lines)
        out = subprocess.run([self.binary, *options], input="\n".join(lines) + "\n", capture_output=True, text=True, check=True).stdout
        results = []
        for line in out.splitlines():
            status, body = line.split("\t", 1)
            results.append((int(status), json.loads(body)))
        assert len(results) == len(scenes), (len(results), len(scenes))
        return results


def error_path(answer):
    return answer.get("error", {}).get("path", "")


# ---------------------------------------------------------------------------------------------
# 1. The document's shape

ENDPOINTS = {
    "/v1/render": "post",
    "/v1/vertex-colors": "post",
    "/v1/validate": "post",
    "/v1/health": "get",
    "/v1/ready": "get",
    "/v1/info": "get",
    "/metrics": "get",
    "/openapi.json": "get",
    "/v1/meshes": "post",
    "/v1/meshes/{id}": "get",
    "/": "get",
    "/playground/{file}": "get",
}


def check_shape(schemas, compiled_text):
    doc = schemas.doc
    if compiled_text is not None and json.loads(compiled_text) != doc:
        fail("the compiled-in document (api::openapi_json()) differs from the generated openapi.json")
    if not str(doc.get("openapi", "")).startswith("3.1."):
        fail("openapi must be 3.1.x, got %r" % doc.get("openapi"))
    info = doc.get("info", {})
    if not info.get("title") or not info.get("version") or "@" in info["version"]:
        fail("info.title and info.version (filled in by the build) are required, got %r" % info)
    for path, method in ENDPOINTS.items():
        op = doc.get("paths", {}).get(path, {}).get(method)
        if not op:
            fail("no %s %s in paths" % (method.upper(), path))
            continue
        if not op.get("responses") or "200" not in op["responses"]:
            fail("%s %s has no 200 response" % (method.upper(), path))
        for status, response in op.get("responses", {}).items():
            response = schemas.resolve(response["$ref"]) if "$ref" in response else response
            if "description" not in response:
                fail("%s %s response %s has no description" % (method.upper(), path, status))
    # The bodies and answers API.md promises.
    for path in ("/v1/render", "/v1/vertex-colors", "/v1/validate"):
        op = doc["paths"][path]["post"]
        body = op["requestBody"]
        body = schemas.resolve(body["$ref"]) if "$ref" in body else body
        content = body.get("content", {})
        if content.get("application/json", {}).get("schema") != {"$ref": "#/components/schemas/Scene"}:
            fail(path + ": application/json body is not the Scene schema")
        multipart = content.get("multipart/form-data", {}).get("schema", {})
        if multipart.get("properties", {}).get("scene") != {"$ref": "#/components/schemas/Scene"} or "scene" not in multipart.get("required", []):
            fail(path + ": multipart/form-data needs a required scene part")
        for status in ("400", "413", "415", "422", "503"):
            if status not in op["responses"]:
                fail("%s has no %s response" % (path, status))
        overloaded = op["responses"]["503"]
        overloaded = schemas.resolve(overloaded["$ref"]) if "$ref" in overloaded else overloaded
        if "Retry-After" not in overloaded.get("headers", {}):
            fail(path + ": 503 without Retry-After")
    render = doc["paths"]["/v1/render"]["post"]
    if set(render["responses"]["200"]["content"]) != {"image/png", "image/jpeg", "image/tiff",
                                                       "image/x-exr", "image/webp",
                                                       "multipart/mixed", "image/apng"}:
        fail("/v1/render 200 must offer image/png, image/jpeg, image/tiff, image/x-exr, image/webp, "
             "multipart/mixed (views), image/apng (views, output.animated)")
    if "406" not in render["responses"]:
        fail("/v1/render must describe 406 (Accept allows no format the request can be made in)")
    if not any(schemas.resolve(p["$ref"]).get("name") == "Accept" if "$ref" in p else
               p.get("name") == "Accept" for p in render.get("parameters", [])):
        fail("/v1/render must describe the Accept header")
    if "304" not in render["responses"] or not any(p.get("$ref", "").endswith("IfNoneMatch") for p in render.get("parameters", [])):
        fail("/v1/render needs If-None-Match and a 304 answer")
    if "503" not in doc["paths"]["/v1/ready"]["get"]["responses"]:
        fail("/v1/ready needs a 503 answer")
    # Every $ref resolves; every schema is a 2020-12 schema.
    def walk(node, where):
        if isinstance(node, dict):
            if "$ref" in node:
                try:
                    schemas.resolve(node["$ref"])
                except (KeyError, AssertionError, IndexError):
                    fail("unresolved $ref %s at %s" % (node["$ref"], where))
            for k, v in node.items():
                walk(v, where + "/" + escape(k))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, "%s/%d" % (where, i))
    walk(doc, "")
    for name, s in doc["components"]["schemas"].items():
        try:
            Draft202012Validator.check_schema(s)
        except jsonschema.exceptions.SchemaError as e:
            fail("components/schemas/%s is not a valid JSON Schema 2020-12 schema: %s" % (name, e.message))


# ---------------------------------------------------------------------------------------------
# 3. Agreement: candidates derived from the schema at every place of the example scenes

FLT_MAX = 3.4028234663852886e38
EXTRA_KEY = "zz_not_a_field"


def next_float32(x, toward):
    """The 32-bit float next to x (itself a float32) in the direction of `toward`; the next
    double when that would be infinite."""
    if struct.unpack("<f", struct.pack("<f", x))[0] != x:
        return math.nextafter(x, toward)
    if x == 0:
        return math.copysign(1.401298464324817e-45, toward - x)
    if abs(x) >= FLT_MAX:
        return math.nextafter(x, toward)
    bits = struct.unpack("<I", struct.pack("<f", x))[0]
    bits += 1 if (toward > x) == (x > 0) else -1
    return struct.unpack("<f", struct.pack("<I", bits))[0]


# Rules JSON Schema cannot state, which a value the schema declares (a default, a bound) can
# break in the context of an example scene: (a regex for the parser's whole path, a piece of its
# message). A schema-valid value the parser refuses is a failure unless one of these refused it.
CONTEXT_RULES = [
    (r"/camera/up", "parallel to the view direction"),  # the default position [0,0,5], up +z
    (r"/objects/\d+/mesh/indices/\d+", "is out of range: the mesh has"),  # index 4294967295
    (r"/image/region", "must satisfy 0 <= x0 < x1 <= width"),  # width 1 with a region
    (r"/objects/\d+/ref", "no stored geometry has the id"),  # a well-formed id nobody stored
    (r"/camera/(fit|target)", "camera.fit: "),  # bounds near the float range's ends, with fit
]


class Candidate:
    def __init__(self, scene, pointer, value, why, exact_path, allowed_paths=None):
        self.scene = scene
        self.pointer = pointer
        self.value = value
        self.why = why
        self.exact_path = exact_path  # a rejection must be at exactly `pointer` (or allowed_paths)
        self.allowed_paths = allowed_paths or [pointer]


class Walk:
    def __init__(self, schemas):
        self.s = schemas
        self.scene_schema = schemas.named("Scene")
        self.candidates = []
        self.covered = set()  # (id(definition schema), key)
        self.enum_sites = []  # (enum schema, candidate indices)

    def visit(self, schema, value, pointer, scene, parent, own=None):
        """`schema`: all that applies at `pointer`; `own`: the field's own definition, without
        the constraints its siblings put on it (a rejection by `own` must name this field)."""
        applied = self.s.applying(schema, value)
        parts = [p for p, _ in applied]
        self.own = own if own is not None else schema
        self.add_candidates(schema, parts, value, pointer, scene, parent)
        if isinstance(value, dict):
            for key, child in value.items():
                child_schemas, own = [], []
                for p, via_dependent in applied:
                    props = p.get("properties")
                    if isinstance(props, dict) and key in props:
                        child_schemas.append(props[key])
                        # Not its own: what a sibling key demands of it, and the const by which a
                        # family member (Sphere) is picked ({"type": "torus"} is a primitive).
                        if not via_dependent and not (isinstance(props[key], dict) and set(props[key]) == {"const"}):
                            own.append(props[key])
                        if is_definition(p):
                            self.covered.add((id(p), key))
                if not child_schemas:
                    child_schemas = [p["additionalProperties"] for p in parts if isinstance(p.get("additionalProperties"), dict)]
                    own = child_schemas
                if child_schemas:
                    self.visit(self.s.all_of(child_schemas), child, pointer + "/" + escape(key), scene, pointer,
                               self.s.all_of(own) if own else True)
        elif isinstance(value, list) and value:
            items = [p["items"] for p in parts if "items" in p]
            # Every element of arrays of objects (lights, objects), the first of arrays of numbers.
            indices = range(len(value)) if isinstance(value[0], dict) else [0]
            if items:
                for i in indices:
                    self.visit(self.s.all_of(items), value[i], "%s/%d" % (pointer, i), scene, pointer)
            for p in parts:
                for i, s in enumerate(p.get("prefixItems", [])):
                    if i < len(value) and s is not True:
                        self.visit(s, value[i], "%s/%d" % (pointer, i), scene, pointer)

    def add(self, scene, pointer, value, why, schema, parent, allowed_paths=None):
        exact = not self.s.valid(self.own, value)  # the field's own schema refuses it
        paths = allowed_paths or ([pointer] if exact else None)
        c = Candidate(set_at(scene, pointer, value), pointer, value, why, exact, paths)
        c.parent = parent
        self.candidates.append(c)
        return len(self.candidates) - 1

    def add_invalid(self, scene, pointer, value, why, schema, parent):
        # Only values the field's own schema refuses; one it accepts in a context that refuses
        # it (a name that is no material's) is not a value the schema derives.
        if not self.s.valid(self.own, value):
            self.add(scene, pointer, value, why, schema, parent)

    def add_candidates(self, schema, parts, value, pointer, scene, parent):
        types = set()
        for p in parts:
            t = p.get("type")
            if t:
                types.update([t] if isinstance(t, str) else t)
        integer = "integer" in types and "number" not in types
        for p in parts:
            if "enum" in p:
                idx = [self.add(scene, pointer, e, "enum value %r" % (e,), schema, parent) for e in p["enum"]]
                self.enum_sites.append((p, pointer, idx))
                self.add_invalid(scene, pointer, "no-such-value", "a string not in the enum", schema, parent)
                numbers = [e for e in p["enum"] if isinstance(e, (int, float)) and not isinstance(e, bool)]
                if numbers:
                    self.add_invalid(scene, pointer, min(numbers) - 1, "a number not in the enum", schema, parent)
            if "const" in p:
                self.add(scene, pointer, p["const"], "const", schema, parent)
                if isinstance(p["const"], str):
                    self.add_invalid(scene, pointer, p["const"] + "-x", "not the const", schema, parent)
            if "default" in p:
                self.add(scene, pointer, p["default"], "default", schema, parent)
            for e in p.get("examples", []):
                self.add(scene, pointer, e, "example %r" % (e,), schema, parent)
            for key, toward, inclusive in (("minimum", -math.inf, True), ("maximum", math.inf, True),
                                           ("exclusiveMinimum", -math.inf, False), ("exclusiveMaximum", math.inf, False)):
                if key not in p:
                    continue
                bound = p[key]
                if inclusive:
                    outside = bound + (1 if toward > 0 else -1) if integer else next_float32(bound, toward)
                    inside = bound
                else:
                    outside = bound
                    inside = bound - (1 if toward > 0 else -1) if integer else next_float32(bound, -toward)
                self.add_invalid(scene, pointer, outside, "just outside %s %r" % (key, bound), schema, parent)
                # The bound itself (or the nearest value inside an exclusive one), so that a bound
                # looser or tighter than the parser's shows; not the float range's +-3.4e38.
                if abs(bound) < 1e30:
                    self.add(scene, pointer, inside, "at %s %r" % (key, bound), schema, parent)
            if isinstance(value, list):
                if p.get("minItems", 0) > 0 and len(value) >= p["minItems"]:
                    self.add_invalid(scene, pointer, value[: p["minItems"] - 1], "one element short of minItems", schema, parent)
                if "maxItems" in p and value and len(value) <= p["maxItems"]:
                    longer = value + [value[0]] * (p["maxItems"] + 1 - len(value))
                    self.add_invalid(scene, pointer, longer, "one element over maxItems", schema, parent)
            if "pattern" in p:
                self.add_invalid(scene, pointer, "!", "does not match the pattern", schema, parent)
            if p.get("minLength", 0) > 0:
                self.add_invalid(scene, pointer, "", "shorter than minLength", schema, parent)
            if isinstance(value, dict):
                if is_definition(p):
                    self.add(scene, pointer, dict(value, **{EXTRA_KEY: 1}), "an unknown key", schema, parent,
                             allowed_paths=[pointer + "/" + EXTRA_KEY])
                for key in p.get("required", []):
                    if key in value:
                        without = {k: v for k, v in value.items() if k != key}
                        # Where the parser notices depends on what else is there (a light without
                        # its type has a direction that does not apply): a field of the object.
                        c = self.add(scene, pointer, without, "required %r left out" % key, schema, parent)
                        self.candidates[c].exact_path = False
                        self.candidates[c].parent = parent if parent is not None else pointer
                for branch in p.get("allOf", []):
                    then = branch.get("then", {})
                    if "$ref" in then and "if" in branch and not self.s.valid(branch["if"], value):
                        other = self.s.resolve(then["$ref"])
                        for key, s in other.get("properties", {}).items():
                            if key not in value and key != "type" and "default" in s:
                                mine = [q for q in parts if is_definition(q)]
                                if mine and all(key not in q["properties"] for q in mine):
                                    # Keys another type of the family allows (a sphere's caps).
                                    self.add(scene, pointer, dict(value, **{key: s["default"]}),
                                             "%r of %s" % (key, self.s.names.get(id(other), "?")), schema, parent,
                                             allowed_paths=[pointer + "/" + escape(key)])
        # A wrong type, and a non-integer or integral float for an integer.
        wrong = 12345 if isinstance(value, str) else "wrong-type"
        self.add_invalid(scene, pointer, wrong, "a wrong type", schema, parent)
        if integer and isinstance(value, int) and not isinstance(value, bool):
            self.add_invalid(scene, pointer, value + 0.5, "not an integer", schema, parent)
            self.add(scene, pointer, float(value), "an integral float", schema, parent)


def universe(schemas):
    """(id(definition), key, name) for every property of every object schema the scene uses."""
    out = []
    for s in schemas.reachable(schemas.named("Scene")).values():
        if is_definition(s):
            for key in s["properties"]:
                out.append((id(s), key, "%s.%s" % (schemas.names.get(id(s), "(inline)"), key)))
    return out


# ---------------------------------------------------------------------------------------------
# 4. Hand-written cases: (scene, schema accepts, status, path)

TRI = {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0]}


def obj(**members):
    o = {"mesh": TRI}
    o.update(members)
    return {"objects": [o]}


def light(**members):
    return {"lights": [members], "objects": []}


CROSS_FIELD = [  # the schema states these; both must reject, the parser with this path
    ({"camera": {"view_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "position": [0, 0, 5]}, "objects": []}, "/camera/view_matrix"),
    ({"camera": {"projection_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "projection": "perspective"}, "objects": []}, "/camera/projection_matrix"),
    ({"camera": {"projection_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "fov_y": 30}, "objects": []}, "/camera/fov_y"),
    ({"camera": {"projection_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "far": 30}, "objects": []}, "/camera/far"),
    ({"camera": {"projection": "orthographic", "fov_y": 30}, "objects": []}, "/camera/fov_y"),
    ({"camera": {"height": 3}, "objects": []}, "/camera/height"),
    ({"camera": {"projection": "perspective", "height": 3}, "objects": []}, "/camera/height"),
    ({"camera": {"near": 0}, "objects": []}, "/camera/near"),
    ({"camera": {"near": -1}, "objects": []}, "/camera/near"),
    ({"camera": {"up": [0, 0, 0]}, "objects": []}, "/camera/up"),
    ({"camera": {"fit": {}, "position": [0, 0, 5]}, "objects": []}, "/camera/position"),
    ({"camera": {"fit": {}, "view_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}, "objects": []}, "/camera/view_matrix"),
    ({"camera": {"fit": {}, "near": 1}, "objects": []}, "/camera/near"),
    ({"camera": {"fit": {}, "projection": "orthographic", "height": 3}, "objects": []}, "/camera/height"),
    (light(type="point", direction=[0, 0, -1]), "/lights/0/direction"),
    (light(direction=[0, 0, -1]), "/lights/0/direction"),
    (light(type="spot", spot_cutoff=20, direction=[0, 0, -1]), "/lights/0/direction"),
    (light(type="directional", position=[0, 0, 1, 0]), "/lights/0/position"),
    (light(type="directional", spot_cutoff=30), "/lights/0/spot_cutoff"),
    (light(type="directional", spot_direction=[0, 0, 1]), "/lights/0/spot_direction"),
    (light(type="point", spot_exponent=2), "/lights/0/spot_exponent"),
    (light(type="spot"), "/lights/0/spot_cutoff"),
    (light(type="spot", spot_cutoff=180), "/lights/0/spot_cutoff"),
    (light(type="point", position=[1, 2, 3, 0]), "/lights/0/position"),
    (light(type="spot", spot_cutoff=10, position=[1, 2, 3, 0]), "/lights/0/position"),
    (light(spot_cutoff=45, spot_direction=[0, 0, 0]), "/lights/0/spot_direction"),
    (light(type="spot", spot_cutoff=45, spot_direction=[0, 0, 0]), "/lights/0/spot_direction"),
    (light(type="directional", direction=[0, 0, 0]), "/lights/0/direction"),
    (light(attenuation={"constant": 0}), "/lights/0/attenuation"),
    (light(attenuation={"constant": 0, "linear": 0, "quadratic": 0}), "/lights/0/attenuation"),
    ({"output": {"format": "jpeg", "bit_depth": 16}, "objects": []}, "/output/bit_depth"),
    ({"output": {"format": "exr", "bit_depth": 8}, "objects": []}, "/output/bit_depth"),
    ({"output": {"bit_depth": 32}, "objects": []}, "/output/bit_depth"),
    ({"output": {"format": "tiff", "bit_depth": 32}, "objects": []}, "/output/bit_depth"),
    ({"objects": [{"mesh": TRI, "primitive": {"type": "box"}}]}, "/objects/0"),
    ({"objects": [{"name": "nothing"}]}, "/objects/0"),
    ({"objects": [{"mesh": dict(TRI, positions_b64="AAAAAAAAAAAAAAAA")}]}, "/objects/0/mesh/positions_b64"),
    ({"objects": [{"mesh": dict(TRI, indices=[0, 1, 2], indices_b64="AAAAAAAAAAAAAAAA")}]}, "/objects/0/mesh/indices_b64"),
    ({"objects": [{"mesh": {}}]}, "/objects/0/mesh"),
    (obj(normals={"mode": "given"}), "/objects/0/normals/mode"),
    (obj(normals={"mode": "analytic"}), "/objects/0/normals/mode"),
    ({"objects": [{"file": {"format": "obj", "data": "v 0 0 0"}, "normals": {"mode": "analytic"}}]}, "/objects/0/normals/mode"),
    ({"objects": [{"file": {"format": "obj", "data": "", "part": "a"}}]}, "/objects/0/file/part"),
    ({"objects": [{"file": {"format": "obj"}}]}, "/objects/0/file"),
    ({"objects": [{"file": {"data": "v 0 0 0"}}]}, "/objects/0/file/format"),
    ({"objects": [{"primitive": {"radius": 1}}]}, "/objects/0/primitive/type"),
    ({"objects": [{"primitive": {"type": "sphere", "caps": True}}]}, "/objects/0/primitive/caps"),
    ({"objects": [{"primitive": {"type": "box", "radius": 1}}]}, "/objects/0/primitive/radius"),
    (obj(transform={"rotate": [30, 0, 0, 0]}), "/objects/0/transform/rotate"),
    (obj(transform={"translate": [1, 2, 3], "matrix": [1]}), "/objects/0/transform/matrix"),
    ({"objects": [{"mesh": {"positions_b64": "AAAA"}}]}, "/objects/0/mesh/positions_b64"),  # 3 bytes
    ({"objects": [{"mesh": {"positions_b64": "AAAAAAAAAA!="}}]}, "/objects/0/mesh/positions_b64"),
    ({"objects": [{"mesh": {"positions_b64": "AAAAAAA"}}]}, "/objects/0/mesh/positions_b64"),
    ({"image": {"region": [0, 0, 10]}, "objects": []}, "/image/region"),
    ({"image": {"region": [0, -1, 10, 10]}, "objects": []}, "/image/region/1"),
    ({"image": {"width": 0}, "objects": []}, "/image/width"),
    ({"objects": [], "lights": {}}, "/lights"),
    ({"materials": {"m": {"shininess": 129}}, "objects": []}, "/materials/m/shininess"),
    ({"materials": {"a/b": {"colour": [1, 1, 1]}}, "objects": []}, "/materials/a~1b/colour"),
    ({"vertex_output": {"fields": ["colors", "normals", "colors"]}, "objects": []}, "/vertex_output/fields/2"),
    ({"vertex_output": {"fields": None}, "objects": []}, "/vertex_output/fields"),
    ({"vertex_output": {"fields": ["colours"]}, "objects": []}, "/vertex_output/fields/0"),
]

CROSS_FIELD_VALID = [  # the near misses of the above: both accept
    {"camera": {"projection": "orthographic", "near": -1, "far": 1, "height": 2}, "objects": []},
    {"camera": {"projection_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "position": [0, 0, 3]}, "objects": []},
    {"camera": {"view_matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -5, 1], "fov_y": 60}, "objects": []},
    light(spot_cutoff=180, spot_direction=[0, 0, 0]),
    light(position=[1, 2, 3, 0], spot_cutoff=90, spot_exponent=128),
    light(type="spot", spot_cutoff=0, position=[0, 0, 1]),
    light(type="point"),
    light(type="directional"),
    light(attenuation={"constant": 0, "quadratic": 0.5}),
    {"output": {"format": "exr"}, "objects": []},
    {"output": {"format": "exr", "bit_depth": 16.0}, "objects": []},
    {"output": {"format": "tiff", "bit_depth": 16}, "objects": []},
    {"image": {"width": 640.0, "height": 4.8e2, "region": [0, 0, 640, 480]}, "objects": []},
    obj(normals={"mode": "given"}, mesh=dict(TRI, normals=[0, 0, 1] * 3)),
    {"objects": [{"mesh": {"positions": []}, "normals": {"mode": "given"}}]},
    {"objects": [{"mesh": {"positions_b64": ""}, "normals": {"mode": "given"}}]},
    {"objects": [{"file": {"format": "obj", "data": ""}, "normals": {"mode": "given"}}]},
    {"objects": [{"primitive": {"type": "cylinder"}}, {"primitive": {"type": "cone", "caps": False}}]},
    obj(transform={"scale": [0, 0, 0]}),
    obj(material={}, back_material={}),
    {"materials": {"": {}}, "objects": [{"mesh": TRI, "material": ""}]},
    {"vertex_output": {"fields": []}, "objects": []},
    {"vertex_output": {"encoding": "base64-unorm8", "fields": ["source_vertex", "indices", "normals", "positions", "back_colors", "colors"]}, "objects": []},
]

PARSER_ONLY = [  # rules JSON Schema cannot state: the schema accepts, the parser refuses at the field
    ({"camera": {"position": [1, 2, 3], "target": [1, 2, 3]}, "objects": []}, 422, "/camera/target"),
    ({"camera": {"position": [0, 0, 5], "up": [0, 0, 1]}, "objects": []}, 422, "/camera/up"),
    ({"camera": {"near": 10, "far": 5}, "objects": []}, 422, "/camera/far"),
    ({"camera": {"projection": "orthographic", "near": 1, "far": 1}, "objects": []}, 422, "/camera/far"),
    ({"camera": {"view_matrix": [0] * 16}, "objects": []}, 422, "/camera/view_matrix"),
    ({"camera": {"projection_matrix": [0] * 16}, "objects": []}, 422, "/camera/projection_matrix"),
    ({"camera": {"fit": {}}, "objects": []}, 422, "/camera/fit"),
    ({"camera": {"fit": {}, "target": [0, 0, -100]}, "objects": [{"primitive": {"type": "sphere"}}]}, 422, "/camera/target"),
    ({"image": {"width": 10, "height": 10, "region": [0, 0, 11, 10]}, "objects": []}, 422, "/image/region"),
    ({"image": {"region": [5, 0, 5, 10]}, "objects": []}, 422, "/image/region"),
    (obj(material="nope"), 422, "/objects/0/material"),
    (obj(back_material="nope"), 422, "/objects/0/back_material"),
    ({"objects": [{"mesh": {"positions": [0, 0, 0, 1]}}]}, 422, "/objects/0/mesh/positions"),
    ({"objects": [{"mesh": {"positions": [0] * 12}}]}, 422, "/objects/0/mesh/positions"),
    ({"objects": [{"mesh": dict(TRI, indices=[0, 1, 3])}]}, 422, "/objects/0/mesh/indices/2"),
    ({"objects": [{"mesh": dict(TRI, indices=[0, 1])}]}, 422, "/objects/0/mesh/indices"),
    ({"objects": [{"mesh": dict(TRI, normals=[0, 0, 1])}]}, 422, "/objects/0/mesh/normals"),
    ({"objects": [{"mesh": dict(TRI, colors=[1, 1, 1, 1, 1])}]}, 422, "/objects/0/mesh/colors"),
    ({"objects": [{"mesh": {"positions_b64": "AAAAAAAAAAAAAAAAAADAfw=="}}]}, 422, "/objects/0/mesh/positions_b64"),  # NaN
    ({"objects": [{"primitive": {"type": "function", "z": "sin("}}]}, 422, "/objects/0/primitive/z"),
    ({"objects": [{"primitive": {"type": "function", "x": [3, -3]}}]}, 422, "/objects/0/primitive/x"),
    ({"objects": [{"primitive": {"type": "plane", "resolution": [2, 2]}, "normals": {"smoothing_groups": [1]}}]}, 422, "/objects/0/normals/smoothing_groups"),
    (Raw('{"objects":[],"objects":[]}'), 422, "/objects"),
    ({"image": {"width": 16385}, "objects": []}, 413, "/image/width"),
    ({"image": {"samples": 65}, "objects": []}, 413, "/image/samples"),
    ({"lights": [{}] * 65, "objects": []}, 413, "/lights"),
    ({"objects": [{"primitive": {"type": "sphere", "segments": 100000, "rings": 100000}}]}, 413, "/objects/0/primitive"),
]


# ---------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--document", required=True)
    ap.add_argument("--validate-lines", required=True)
    ap.add_argument("--examples", required=True)
    ap.add_argument("--scenes", required=True)
    ap.add_argument("--mutated", action="store_true", help="the document is an edited copy (to see the test fail): skip comparing it with the compiled-in one")
    args = ap.parse_args()

    with open(args.document) as f:
        doc = json.load(f)
    schemas = Schemas(doc)
    parser = Parser(args.validate_lines)
    compiled = subprocess.run([args.validate_lines, "--openapi"], capture_output=True, text=True, check=True).stdout
    check_shape(schemas, None if args.mutated else compiled)
    if failures:  # the rest needs a sound document
        return report()

    scene_v = schemas.validator(schemas.named("Scene"))
    answer_v = schemas.validator(schemas.named("ValidateAnswer"))
    error_v = schemas.validator(schemas.named("Error"))

    # 2. The example scenes.
    named_scenes = []
    for path in sorted(glob.glob(os.path.join(args.examples, "*.json"))):
        with open(path) as f:
            named_scenes.append((os.path.basename(path), json.load(f)))
    with open(args.scenes) as f:
        for i, s in enumerate(json.load(f)):
            named_scenes.append(("valid-scenes[%d]" % i, s))
    if len(named_scenes) < 10:
        fail("expected the examples and valid-scenes, found %d scenes" % len(named_scenes))
    results = parser.run([s for _, s in named_scenes])
    dumps = []
    for (name, scene), (status, answer) in zip(named_scenes, results):
        for e in sorted(scene_v.iter_errors(scene), key=str)[:3]:
            fail("%s: not valid by the schema at /%s: %s" % (name, "/".join(map(str, e.absolute_path)), e.message))
        if status != 200:
            fail("%s: parser answered %d %s" % (name, status, answer))
            continue
        dumps.append((name, answer))
    # The per-vertex answer of the same scenes, in both encodings, is a VertexColorsAnswer
    # (not of those with file geometry, which core cannot load yet, nor of those with several
    # views, which only /v1/render answers).
    colors_v = schemas.validator(schemas.named("VertexColorsAnswer"))
    variants = []
    for _, scene in named_scenes:
        if any("file" in o for o in scene.get("objects", [])) or "views" in scene or "turntable" in scene:
            continue
        for encoding in ("json", "base64-f32", "base64-unorm8"):
            variants.append(dict(scene, vertex_output={"encoding": encoding}))
        for fields in ([], ["colors"], ["back_colors", "source_vertex", "positions"]):
            variants.append(dict(scene, vertex_output={"encoding": "base64-unorm8", "fields": fields}))
    for scene, (status, answer) in zip(variants, parser.run(variants, "--vertex-colors")):
        if status != 200:
            fail("vertex-colors of %s: %d %s" % (json.dumps(scene)[:80], status, answer))
        for e in sorted(colors_v.iter_errors(answer), key=str)[:3]:
            fail("vertex-colors answer: not a VertexColorsAnswer at /%s: %s" % ("/".join(map(str, e.absolute_path)), e.message))

    # 3. The walk.
    walk = Walk(schemas)
    for name, scene in named_scenes:
        walk.visit(schemas.named("Scene"), scene, "", scene, None)
    for key_id, key, label in universe(schemas):
        if (key_id, key) not in walk.covered:
            fail("schema property %s occurs in no example scene: add one to tests/openapi/valid-scenes.json" % label)
    results = parser.run([c.scene for c in walk.candidates])
    accepted = [False] * len(walk.candidates)
    checked = {"accepted": 0, "rejected": 0, "context": 0}
    for i, (c, (status, answer)) in enumerate(zip(walk.candidates, results)):
        schema_ok = scene_v.is_valid(c.scene)
        what = "at %s, %s (%s)" % (c.pointer or "/", json.dumps(c.value)[:80], c.why)
        if schema_ok and status == 422 and any(re.fullmatch(p, error_path(answer)) and m in answer["error"]["message"] for p, m in CONTEXT_RULES):
            checked["context"] += 1
            continue
        if schema_ok != (status == 200):
            fail("%s: the schema says %s, the parser answered %d %s" % (what, "valid" if schema_ok else "invalid", status, json.dumps(answer)[:200]))
            continue
        if status == 200:
            accepted[i] = True
            checked["accepted"] += 1
            dumps.append((what, answer))
            continue
        checked["rejected"] += 1
        if not error_v.is_valid(answer):
            fail("%s: the error answer is not an Error: %s" % (what, answer))
        path = error_path(answer)
        if status != 422:
            fail("%s: expected 422, got %d %s" % (what, status, answer))
        elif c.exact_path or c.allowed_paths != [c.pointer]:
            if path not in c.allowed_paths:
                fail("%s: expected the error at %s, got %r (%s)" % (what, " or ".join(c.allowed_paths), path, answer["error"]["message"]))
        elif not (path == c.parent or (path + "/").startswith((c.parent or "") + "/")):
            fail("%s: refused in context; expected the error within %s, got %r" % (what, c.parent or "/", path))
    enum_accepted = {}
    for enum_schema, pointer, idx in walk.enum_sites:
        seen = enum_accepted.setdefault(id(enum_schema), (enum_schema, set()))[1]
        for i in idx:
            if accepted[i]:
                seen.add(json.dumps(walk.candidates[i].value))
    for enum_schema, seen in enum_accepted.values():
        for e in enum_schema["enum"]:
            if json.dumps(e) not in seen:
                fail("enum value %s of %s is accepted in no example context" % (json.dumps(e), json.dumps(enum_schema["enum"])))

    # 4. Hand-written cases.
    cases = [(s, False, 422, p) for s, p in CROSS_FIELD] + [(s, True, 200, None) for s in CROSS_FIELD_VALID] + [(s, True, st, p) for s, st, p in PARSER_ONLY]
    results = parser.run([c[0] for c in cases])
    for (scene, schema_expected, status_expected, path_expected), (status, answer) in zip(cases, results):
        text = scene if isinstance(scene, Raw) else json.dumps(scene)
        schema_ok = scene_v.is_valid(json.loads(text))
        if schema_ok != schema_expected:
            fail("%s: expected the schema to say %s" % (text[:120], "valid" if schema_expected else "invalid"))
        if status != status_expected or (path_expected is not None and error_path(answer) != path_expected):
            fail("%s: expected %d at %r, got %d %s" % (text[:120], status_expected, path_expected, status, json.dumps(answer)[:200]))
        if status == 200:
            dumps.append((text[:60], answer))

    # 2 (cont.). Every answer matches ValidateAnswer; its canonical scene is accepted and is a
    # fixed point of the dump.
    for what, answer in dumps:
        for e in sorted(answer_v.iter_errors(answer), key=str)[:3]:
            fail("validate answer for %s: not a ValidateAnswer at /%s: %s" % (what, "/".join(map(str, e.absolute_path)), e.message))
    again = parser.run([a["scene"] for _, a in dumps])
    for (what, answer), (status, second) in zip(dumps, again):
        if status != 200:
            fail("the canonical scene of %s is refused: %d %s" % (what, status, second))
        elif second != answer:
            fail("the canonical scene of %s does not dump to itself" % what)

    print("openapi_schema: %d example scenes, %d schema properties covered, %d candidates (%d accepted, %d refused by both, %d refused by a rule the schema cannot state), %d hand cases, %d dumps re-parsed"
          % (len(named_scenes), len(walk.covered), len(walk.candidates), checked["accepted"], checked["rejected"], checked["context"], len(cases), len(dumps)))
    return report()


def report():
    for f in failures[:200]:
        print("FAIL:", f)
    if len(failures) > 200:
        print("... and %d more" % (len(failures) - 200))
    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
