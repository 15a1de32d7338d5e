#!/usr/bin/env python3
"""Proves docs/scene.schema.json says what the scene loader (src/scene/load.cpp) does.

  python3 tests/schema/validate_scenes.py SOURCE_DIR RAYMARCH_BINARY

Each check runs the schema and, where it says "both", the loader through `raymarch render`:
invalid snippets render at 8x8 and must fail; a scene that must load gets -o in a missing
folder, so the command loads it (every loader check) and stops before the slow GPU work.
  1. the comment stripper on tricky input; the schema is a valid draft 2020-12 schema;
  2. every scenes/*.json and a `raymarch generate --primitives 50` scene validate;
  3. in every place (top level, each built-in node type, a custom node, material, pattern,
     point and directional light, camera, sky, render, function, parameter) the keys the
     loader lists for an unknown key ("expected one of: ...") are the schema's properties,
     and the loader's lists of node, pattern and light types are the schema's;
  4. in every place: an instance with every key passes both, and fails both with an unknown
     key added; dropping a required key fails both; a number past a bound fails both, one at
     an inclusive bound passes both (an exclusive bound fails both);
  5. hand-written invalid snippets fail both, valid ones pass both, and the known gaps (what
     only the loader can check) pass the schema and fail the loader.
Needs the jsonschema module (Debian: python3-jsonschema, 4.10 or later). Exit status 0 when
every check holds; otherwise each mismatch is printed.
"""
import copy
import glob
import json
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

try:
    import jsonschema
except ImportError:
    sys.exit("validate_scenes.py: needs the Python module jsonschema: apt-get install python3-jsonschema")


def strip_comments(text):
    """The text with // and /* */ comments outside strings turned into spaces (newlines kept,
    so JSON errors keep their line numbers)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(text[i:j + 1])
            i = j + 1
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                raise ValueError("unterminated /* comment")
            out.append(re.sub(r"[^\n]", " ", text[i:j + 2]))
            i = j + 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def parse_scene_text(text):
    return json.loads(strip_comments(text))


class Checker:
    def __init__(self, source_dir, binary, workdir):
        with open(os.path.join(source_dir, "docs", "scene.schema.json"), encoding="utf-8") as f:
            self.schema = json.load(f)
        self.defs = self.schema["$defs"]
        self.validator = jsonschema.Draft202012Validator(self.schema)
        self.source_dir = source_dir
        self.binary = binary
        self.workdir = workdir
        self.failures = []
        self.checks = 0
        self.counter = 0
        self.pool = ThreadPoolExecutor(max_workers=min(8, os.cpu_count() or 1))
        self.pending = []  # (future, label, expected outcome)

    def fail(self, label, message):
        self.failures.append(f"{label}: {message}")

    # --- the schema side ---

    def schema_errors(self, instance):
        return list(self.validator.iter_errors(instance))

    def expect_schema(self, label, instance, valid):
        self.checks += 1
        errors = self.schema_errors(instance)
        if valid and errors:
            best = jsonschema.exceptions.best_match(errors)
            self.fail(label, f"schema rejects it: {best.message} at {list(best.absolute_path)}")
        if not valid and not errors:
            self.fail(label, "schema accepts it, expected a rejection")

    # --- the loader side ---

    def write_scene(self, scene):
        self.counter += 1
        path = os.path.join(self.workdir, f"scene{self.counter}.json")
        with open(path, "w", encoding="utf-8") as f:
            f.write(scene if isinstance(scene, str) else json.dumps(scene))
        return path

    def run_loader(self, path, render):
        """'accepted', 'rejected' (a scene error naming file:line:column) or 'other failure'.
        Without render, the output path lies in a missing folder: `raymarch render` loads the
        scene (every loader check), then stops at the output path before the GPU work (a cold
        shader compile on llvmpipe takes many seconds). main() checks that order first."""
        png = path[:-len(".json")] + ".png" if render else os.path.join(self.workdir, "missing", "x.png")
        result = subprocess.run([self.binary, "render", path, "-o", png, "--size", "8x8"],
                                capture_output=True, text=True, timeout=600)
        output = result.stdout + result.stderr
        if result.returncode != 0 and re.search(re.escape(path) + r":\d+:\d+: ", output):
            return "rejected", output
        if render and result.returncode == 0 and os.path.exists(png):
            return "accepted", output
        if not render and result.returncode != 0 and "does not exist" in output:
            return "accepted", output
        return f"other failure (exit {result.returncode})", output

    def expect_loader(self, label, scene, accepted, render=False):
        """Queued: run by finish(), several at a time."""
        path = self.write_scene(scene)
        self.pending.append((self.pool.submit(self.run_loader, path, render), label, accepted))

    def expect_both(self, label, scene, valid, render=False):
        instance = parse_scene_text(scene) if isinstance(scene, str) else scene
        self.expect_schema(label, instance, valid)
        self.expect_loader(label, scene, valid, render)

    def loader_message(self, label, scene, pattern):
        """The loader's error for a scene it must reject, matched against pattern."""
        self.checks += 1
        outcome, output = self.run_loader(self.write_scene(scene), False)
        match = re.search(pattern, output, re.M)
        if outcome != "rejected" or not match:
            self.fail(label, f"loader gave {outcome}, expected an error matching {pattern!r}:\n{output}")
            return None
        return match

    def finish(self):
        for future, label, accepted in self.pending:
            self.checks += 1
            outcome, output = future.result()
            want = "accepted" if accepted else "rejected"
            if outcome != want:
                last = output.strip().splitlines()[-1:] or [""]
                self.fail(label, f"loader: {outcome}, expected {want}: {last[0]}")
        self.pending = []
        self.pool.shutdown()

    # --- reading the schema ---

    def resolve(self, s):
        while "$ref" in s:
            s = self.defs[s["$ref"].split("/")[-1]]
        return s

    def number_schema(self, s):
        """The number branch of a property (through $ref, anyOf number-or-expression and array
        items), or None."""
        s = self.resolve(s)
        if s.get("type") == "array" and "items" in s:
            return self.number_schema(s["items"])
        for branch in s.get("anyOf", []):
            found = self.number_schema(branch)
            if found:
                return found
        return s if s.get("type") in ("number", "integer") else None

    def fill(self, s, value):
        """The property's shape (a number, or arrays of them) with value for every number."""
        s = self.resolve(s)
        if s.get("type") == "array":
            return [self.fill(s["items"], value) for _ in range(s["minItems"])]
        return value

    def sample(self, s, key):
        """A value the schema accepts for a node field."""
        s = self.resolve(s)
        if key == "children":
            return [{"type": "sphere", "radius": 1}] * s["minItems"]
        if key == "expression":
            return "0.01 * sin(10 * x)"
        if key in CORNERS:  # distinct, a planar convex quad: triangles and quads must not be degenerate
            return CORNERS[key]
        if "enum" in s:
            return s["enum"][0]
        if s.get("type") == "array":
            return [self.sample(s["items"], None)] * s["minItems"]
        number = self.number_schema(s)
        low = number.get("minimum", number.get("exclusiveMinimum"))
        return 1 if low is None else low + 1


SPHERE = {"type": "sphere", "radius": 1}
BLOB_GLSL = ["float blob(vec3 p, float radius) {", "  return length(p) - radius;", "}"]
BLOB = {"glsl": BLOB_GLSL, "parameters": {"radius": 1}}
CORNERS = {"a": [0, 0, 0], "b": [1, 0, 0], "c": [1, 1, 0], "d": [0, 1, 0]}
UNKNOWN = "zzqxUnknownKey"
# Keys a full instance may not hold together: setting one drops the other.
EXCLUSIVE = {"reflective": "reflectivity", "reflectivity": "reflective", "lookAt": "forward",
             "forward": "lookAt", "focalLength": "fovDegrees", "fovDegrees": "focalLength"}


def places(c):
    """(label, schema definition, an instance with every key, a function making a scene of an
    instance) for each place in a scene file that takes a fixed set of keys."""
    out = []
    for name in c.defs["builtinType"]["enum"]:
        d = c.defs[name]
        full = {"type": name}
        for key, prop in d["properties"].items():
            if key not in ("type", "name", "material", "translate", "rotate", "scale"):
                full[key] = c.sample(prop, key)
        out.append((f"node {name}", d, full, lambda x: {"scene": x}))
    out += [
        ("top level", c.schema,
         {"$schema": "scene.schema.json", "scene": SPHERE, "parameters": {"p": {"default": 1, "min": 0, "max": 2}},
          "functions": {"blob": BLOB}, "materials": {"m": {"color": [1, 0, 0]}}, "lights": [{"position": [0, 3, 3]}],
          "camera": {"position": [0, 0, 5]}, "sky": {"color": [0, 0, 0]}, "render": {"bounces": 0}},
         lambda x: x),
        ("custom node", c.defs["customNode"],
         {"type": "blob", "name": "b", "material": "default", "translate": [0, "t", 0], "rotate": [0, 45, 0],
          "scale": 2, "radius": "0.5 + 0.1 * sin(t)"},
         lambda x: {"functions": {"blob": BLOB}, "scene": x}),
        ("rotate as axis and angle", c.defs["node_rotate"]["anyOf"][1], {"axis": [1, 1, 0], "degrees": "t * 10"},
         lambda x: sphere_scene(rotate=x)),
        ("material", c.defs["material"],
         {"color": [0.5, 0.5, 0.5], "reflectivity": 0.5, "specular": 2, "shininess": 16,
          "pattern": {"type": "checker"}},
         lambda x: {"materials": {"m": x}, "scene": {**SPHERE, "material": "m"}}),
        ("pattern", c.defs["pattern"],
         {"type": "stripes", "size": 0.5, "colors": [[1, 1, 1], [0, 0, 0]], "axis": "y"},
         lambda x: {"materials": {"m": {"pattern": x}}, "scene": {**SPHERE, "material": "m"}}),
        ("point light", c.defs["pointLight"],
         {"type": "point", "position": [1, 2, 3], "color": [1, 1, 1], "intensity": 2, "diffuse": 0.8,
          "ambient": [0.1, 0.1, 0.1], "specular": 0.5, "shininess": 32, "attenuation": [1, 0.1, 0.01]},
         lambda x: {"lights": [x], "scene": SPHERE}),
        ("directional light", c.defs["directionalLight"],
         {"type": "directional", "direction": [1, 2, 3], "color": [1, 1, 1], "intensity": 2, "diffuse": 0.8,
          "ambient": [0.1, 0.1, 0.1], "specular": 0.5, "shininess": 32},
         lambda x: {"lights": [x], "scene": SPHERE}),
        ("camera", c.defs["camera"],
         {"position": [0, 0, 5], "lookAt": [0, 0, 0], "up": [0, 1, 0], "fovDegrees": 40},
         lambda x: {"camera": x, "scene": SPHERE}),
        ("sky", c.defs["sky"], {"color": [0.3, 0.4, 0.6], "gradient": [-0.2, -0.2, -0.2]},
         lambda x: {"sky": x, "scene": SPHERE}),
        ("render", c.defs["render"],
         {"maxSteps": 512, "hitEpsilon": 1e-6, "hitFootprint": 0.25, "maxDistance": 400, "reflectionMaxSteps": 256,
          "reflectionMaxDistance": 200, "shadows": "hard", "shadowK": 24, "shadowMaxSteps": 64,
          "shadowOffset": 0.02, "umbra": 0.05, "normalEpsilon": 0.001, "aa": False, "bounces": 2, "gamma": 2.2},
         lambda x: {"render": x, "scene": SPHERE}),
        ("function", c.defs["function"],
         {"glsl": BLOB_GLSL, "parameters": {"radius": 1}, "lipschitz": 1.5, "bounds": [1, 1, 1]},
         lambda x: {"functions": {"blob": x}, "scene": {"type": "blob"}}),
        ("parameter", c.defs["parameter"], {"default": 0.5, "min": 0, "max": 1},
         lambda x: {"parameters": {"p": x}, "scene": {**SPHERE, "radius": "p"}}),
    ]
    return out


def check_stripper(c):
    cases = [
        ('{"a": "http://x" // note\n}', {"a": "http://x"}),
        ('{"a": "/* kept */", /* gone */ "b": 1}', {"a": "/* kept */", "b": 1}),
        ('{"a": "q\\"//kept"}', {"a": 'q"//kept'}),
        ('{"a": "\\\\"// gone\n}', {"a": "\\"}),
        ('/* one\ntwo */ {"a": [1, /**/ 2]} // end', {"a": [1, 2]}),
    ]
    for text, want in cases:
        c.checks += 1
        got = parse_scene_text(text)
        if got != want:
            c.fail("comment stripper", f"{text!r} gave {got!r}, expected {want!r}")
    c.checks += 1
    if strip_comments("[1, /* a\nb */ 2]").count("\n") != 1:
        c.fail("comment stripper", "a block comment's newline was lost")


def check_examples(c):
    files = sorted(glob.glob(os.path.join(c.source_dir, "scenes", "*.json")))
    if not files:
        c.fail("scenes", "no scenes/*.json found")
    for path in files:
        with open(path, encoding="utf-8") as f:
            c.expect_schema(os.path.relpath(path, c.source_dir), parse_scene_text(f.read()), True)
    generated = os.path.join(c.workdir, "generated.json")
    result = subprocess.run([c.binary, "generate", "--primitives", "50", "-o", generated],
                            capture_output=True, text=True, timeout=300)
    if result.returncode != 0:
        c.fail("generate", result.stdout + result.stderr)
    else:
        with open(generated, encoding="utf-8") as f:
            c.expect_schema("raymarch generate --primitives 50", parse_scene_text(f.read()), True)


def names_in(match):
    return {name.strip() for name in match.group(1).split(",")}


def check_type_lists(c):
    match = c.loader_message("node types", {"scene": {"type": "zzqx"}}, r"; known: (.*)$")
    if match and names_in(match) != set(c.defs["builtinType"]["enum"]):
        c.fail("node types", f"loader knows {sorted(names_in(match))}, schema {c.defs['builtinType']['enum']}")
    match = c.loader_message("pattern types", {"materials": {"m": {"pattern": {"type": "zzqx"}}}, "scene": SPHERE},
                             r"unknown pattern .*; expected one of: (.*)$")
    if match and names_in(match) != set(c.defs["pattern"]["properties"]["type"]["enum"]):
        c.fail("pattern types", f"loader knows {sorted(names_in(match))}")
    match = c.loader_message("light types", {"lights": [{"type": "zzqx"}], "scene": SPHERE},
                             r"unknown light type .*; expected one of: (.*)$")
    schema_lights = {c.defs[d]["properties"]["type"]["const"] for d in ("pointLight", "directionalLight")}
    if match and names_in(match) != schema_lights:
        c.fail("light types", f"loader knows {sorted(names_in(match))}, schema {sorted(schema_lights)}")


def check_place(c, label, d, full, wrap):
    c.expect_both(f"{label}: every key", wrap(full), True)
    if label != "custom node":  # the schema takes any extra key there: it cannot see the function's parameters
        c.expect_schema(f"{label}: an unknown key", wrap({**full, UNKNOWN: 1}), False)
    match = c.loader_message(f"{label}: keys", wrap({**full, UNKNOWN: 1}),
                             rf"unknown key '{UNKNOWN}' in .*?; expected one of: (.*)$")
    if match:
        loader_keys = names_in(match)
        schema_keys = set(d["properties"])
        if label == "custom node":
            schema_keys |= set(BLOB["parameters"])  # declared by the function, beyond the schema's view
        if loader_keys != schema_keys:
            c.fail(f"{label}: keys", f"only the loader takes {sorted(loader_keys - schema_keys)}, "
                                     f"only the schema {sorted(schema_keys - loader_keys)}")
    for key in d.get("required", []):
        if key in full and not (label.startswith("node") and key == "type"):
            reduced = {k: v for k, v in full.items() if k != key}
            c.expect_both(f"{label}: without {key}", wrap(reduced), False)
    minimal = {k: v for k, v in full.items() if k in d.get("required", [])}
    if minimal != full and label != "function":
        c.expect_both(f"{label}: required keys only", wrap(minimal), True)
    for key, prop in d["properties"].items():
        number = c.number_schema(prop)
        if number is None:
            continue

        def at(value, key=key, prop=prop):
            instance = copy.deepcopy(full)
            instance.pop(EXCLUSIVE.get(key), None)
            instance[key] = c.fill(prop, value)
            return wrap(instance)

        if "minimum" in number:
            low = number["minimum"]
            c.expect_both(f"{label}: {key} below {low}", at(low - max(1, abs(low))), False)
            c.expect_both(f"{label}: {key} at {low}", at(low), True)
        if "exclusiveMinimum" in number:
            low = number["exclusiveMinimum"]
            c.expect_both(f"{label}: {key} at {low} (exclusive)", at(low), False)
        if "maximum" in number:
            high = number["maximum"]
            c.expect_both(f"{label}: {key} above {high}", at(high + max(1, abs(high))), False)
            c.expect_both(f"{label}: {key} at {high}", at(high), True)
        if number.get("type") == "integer":
            c.expect_both(f"{label}: {key} a fraction", at(number.get("minimum", 0) + 1.5), False)


def sphere_scene(**node):
    return {"scene": {**SPHERE, **node}}


INVALID = {
    "a misspelt node key": sphere_scene(radus=1),
    "an unknown top-level key": {"scene": SPHERE, "camara": {}},
    "no scene": {"materials": {}},
    "a node without a type": {"scene": {"radius": 1}},
    "a scene that is an array": {"scene": [SPHERE]},
    "a type that is not an identifier": {"scene": {"type": "round box"}},
    "a gl_ type": {"scene": {"type": "gl_blob"}},
    "subtraction with 1 child": {"scene": {"type": "subtraction", "children": [SPHERE]}},
    "subtraction with 3 children": {"scene": {"type": "subtraction", "children": [SPHERE] * 3}},
    "union with no children": {"scene": {"type": "union", "children": []}},
    "onion with 2 children": {"scene": {"type": "onion", "thickness": 0.1, "children": [SPHERE] * 2}},
    "union without children": {"scene": {"type": "union"}},
    "children on a primitive": sphere_scene(children=[SPHERE]),
    "a string for a boolean (aa)": {"render": {"aa": "yes"}, "scene": SPHERE},
    "a string for a boolean (reflective)": {"materials": {"m": {"reflective": "true"}}, "scene": SPHERE},
    "a negative radius": sphere_scene(radius=-1),
    "an empty expression": sphere_scene(radius=""),
    "bounces 7": {"render": {"bounces": 7}, "scene": SPHERE},
    "bounces 2.5": {"render": {"bounces": 2.5}, "scene": SPHERE},
    "shadows none": {"render": {"shadows": "none"}, "scene": SPHERE},
    "pattern type strips": {"materials": {"m": {"pattern": {"type": "strips"}}}, "scene": SPHERE},
    "an axis on a checker": {"materials": {"m": {"pattern": {"type": "checker", "axis": "y"}}}, "scene": SPHERE},
    "pattern axis w": {"materials": {"m": {"pattern": {"type": "stripes", "axis": "w"}}}, "scene": SPHERE},
    "one pattern colour": {"materials": {"m": {"pattern": {"type": "rings", "colors": [[1, 1, 1]]}}},
                           "scene": SPHERE},
    "a pattern without a type": {"materials": {"m": {"pattern": {"size": 1}}}, "scene": SPHERE},
    "reflective and reflectivity": {"materials": {"m": {"reflective": True, "reflectivity": 0.5}}, "scene": SPHERE},
    "a two-element colour": {"materials": {"m": {"color": [1, 1]}}, "scene": SPHERE},
    "a negative colour": {"materials": {"m": {"color": [1, -0.1, 1]}}, "scene": SPHERE},
    "an expression for a colour": {"materials": {"m": {"color": [1, "t", 1]}}, "scene": SPHERE},
    "a two-element translate": sphere_scene(translate=[1, 2]),
    "a four-element rotate": sphere_scene(rotate=[0, 0, 0, 0]),
    "a translate that is a number": sphere_scene(translate=1),
    "a rotate axis of zero": sphere_scene(rotate={"axis": [0, 0, 0], "degrees": 30}),
    "a rotate axis with an expression": sphere_scene(rotate={"axis": [0, "t", 0], "degrees": 30}),
    "a rotate axis of 2 numbers": sphere_scene(rotate={"axis": [0, 1], "degrees": 30}),
    "a rotate angle that is a boolean": sphere_scene(rotate={"axis": [0, 1, 0], "degrees": True}),
    "scale 0": sphere_scene(scale=0),
    "a name that is a number": sphere_scene(name=1),
    "symmetry axes xx": {"scene": {"type": "symmetry", "axes": "xx", "children": [SPHERE]}},
    "symmetry axes w": {"scene": {"type": "symmetry", "axes": "w", "children": [SPHERE]}},
    "symmetry axes empty": {"scene": {"type": "symmetry", "axes": "", "children": [SPHERE]}},
    "displace with an expression lipschitz": {
        "scene": {"type": "displace", "expression": "0", "lipschitz": "1", "maxAmount": 0, "children": [SPHERE]}},
    "lights that are an object": {"lights": {"position": [0, 1, 0]}, "scene": SPHERE},
    "light type spot": {"lights": [{"type": "spot"}], "scene": SPHERE},
    "two directional lights": {"lights": [{"type": "directional", "direction": [0, 1, 0]}] * 2, "scene": SPHERE},
    "a directional light with a position": {
        "lights": [{"type": "directional", "direction": [0, 1, 0], "position": [0, 1, 0]}], "scene": SPHERE},
    "a point light with a direction": {"lights": [{"direction": [0, 1, 0]}], "scene": SPHERE},
    "a zero light direction": {"lights": [{"type": "directional", "direction": [0, 0, 0]}], "scene": SPHERE},
    "attenuation constant 0": {"lights": [{"attenuation": [0, 1, 1]}], "scene": SPHERE},
    "attenuation linear -1": {"lights": [{"attenuation": [1, -1, 0]}], "scene": SPHERE},
    "lookAt and forward": {"camera": {"lookAt": [0, 0, -1], "forward": [0, 0, -1]}, "scene": SPHERE},
    "focalLength and fovDegrees": {"camera": {"focalLength": 1, "fovDegrees": 40}, "scene": SPHERE},
    "a zero forward": {"camera": {"forward": [0, 0, 0]}, "scene": SPHERE},
    "parameter x": {"parameters": {"x": {"default": 0, "min": 0, "max": 1}}, "scene": SPHERE},
    "parameter t": {"parameters": {"t": {"default": 0, "min": 0, "max": 1}}, "scene": SPHERE},
    "parameter 2a": {"parameters": {"2a": {"default": 0, "min": 0, "max": 1}}, "scene": SPHERE},
    "a parameter without max": {"parameters": {"p": {"default": 0, "min": 0}}, "scene": SPHERE},
    "a function named sphere": {"functions": {"sphere": {"glsl": "float sphere(vec3 p) { return 0.0; }"}},
                                "scene": SPHERE},
    "a function named gl_blob": {"functions": {"gl_blob": {"glsl": "float gl_blob(vec3 p) { return 0.0; }"}},
                                 "scene": SPHERE},
    "a function with glsl and file": {"functions": {"blob": {**BLOB, "file": "blob.glsl"}}, "scene": SPHERE},
    "a function without code": {"functions": {"blob": {"parameters": {}}}, "scene": SPHERE},
    "a function with 9 parameters": {
        "functions": {"blob": {"glsl": "float blob(vec3 p) { return 0.0; }",
                               "parameters": {f"p{i}": 0 for i in range(9)}}}, "scene": SPHERE},
    "an expression parameter default": {"functions": {"blob": {**BLOB, "parameters": {"radius": "1"}}},
                                        "scene": SPHERE},
    "function bounds with a 0": {"functions": {"blob": {**BLOB, "bounds": [1, 0, 1]}}, "scene": SPHERE},
    "function lipschitz 0": {"functions": {"blob": {**BLOB, "lipschitz": 0}}, "scene": SPHERE},
    "children on a custom node": {"functions": {"blob": BLOB}, "scene": {"type": "blob", "children": [SPHERE]}},
    "a boolean custom parameter": {"functions": {"blob": BLOB}, "scene": {"type": "blob", "radius": True}},
    "a $schema that is a number": {"$schema": 5, "scene": SPHERE},
    "a scene file that is an array": [SPHERE],
}

# Scene text with comments, both ways of writing code, parameters in expressions: all accepted.
VALID = {
    "comments everywhere": """// a line comment
        { /* a block
             comment */ "scene": {"type": "sphere", "radius": 1 /* inline */, "name": "a // b /* c */"} }""",
    "$schema": {"$schema": "../docs/scene.schema.json", "scene": SPHERE},
    "a point and a directional light": {
        "lights": [{"position": [0, 4, 4]}, {"type": "directional", "direction": [1, 1, 1], "intensity": 0.5}],
        "scene": SPHERE},
    "a function from a file": {"functions": {"blob": {"file": "blob.glsl", "parameters": {"radius": 1}}},
                               "scene": {"type": "blob"}},
    "a function from one glsl string": {
        "functions": {"ring": {"glsl": "float ring(vec3 p) { return length(vec2(length(p.xz) - 1.0, p.y)) - 0.2; }",
                               "lipschitz": 1, "bounds": [1.2, 0.2, 1.2]}},
        "scene": {"type": "union", "children": [{"type": "ring", "material": "default"}, SPHERE]}},
    "parameters in expressions": {
        "parameters": {"size": {"default": 1, "min": 0.5, "max": 2}},
        "scene": {"type": "morph", "factor": "sin(t)/2 + 0.5", "children": [
            {"type": "sphere", "radius": "size", "translate": [0, "abs(sin(t * 2)) * size", 0]},
            {"type": "box", "halfSize": ["size", 1, "size / 2"], "rotate": ["t * 10", 0, 0], "scale": "1 + size"}]}},
    "symmetry zyx and a displace of parameters": {
        "parameters": {"bumps": {"default": 0.05, "min": 0, "max": 0.1}},
        "scene": {"type": "symmetry", "axes": "zyx", "children": [
            {"type": "displace", "expression": "bumps * sin(9 * x) * sin(9 * y)", "lipschitz": 1,
             "maxAmount": 0.1, "children": [{"type": "sphere", "radius": 0.5, "translate": [1, 1, 1]}]}]}},
    "stripes, rings and noise": {
        "materials": {"s": {"pattern": {"type": "stripes", "axis": "z"}},
                      "r": {"pattern": {"type": "rings", "size": 0.2}, "reflective": True},
                      "n": {"pattern": {"type": "noise", "colors": [[1, 0, 0], [0, 0, 1]]}, "shininess": 0}},
        "scene": {"type": "union", "children": [{**SPHERE, "material": m} for m in ("s", "r", "n")]}},
    "a forward camera with a focal length": {"camera": {"forward": [0, 0, -1], "focalLength": 1}, "scene": SPHERE},
    "a wide union and a one-child intersection": {
        "scene": {"type": "union", "children": [SPHERE] * 5 + [{"type": "intersection", "children": [SPHERE]}]}},
    "a default material, redefined": {"materials": {"default": {"color": [1, 0, 0]}}, "scene": SPHERE},
}

# What only the loader can check (it needs other parts of the file, or evaluates expressions):
# the schema accepts these, the loader rejects them.
KNOWN_GAPS = {
    "a constant expression below a minimum": sphere_scene(radius="-1"),
    "an undefined material": sphere_scene(material="gold"),
    "a custom type with no function": {"scene": {"type": "blob"}},
    "a parameter the function does not declare": {"functions": {"blob": BLOB},
                                                  "scene": {"type": "blob", "size": 1}},
    "a parameter default outside its range": {"parameters": {"p": {"default": 5, "min": 0, "max": 1}},
                                              "scene": SPHERE},
    "an expression naming an unknown variable": sphere_scene(radius="size"),
    "glsl that does not define the function": {"functions": {"blob": {"glsl": "float other(vec3 p) { return 0.0; }"}},
                                               "scene": SPHERE},
    "an up parallel to forward": {"camera": {"forward": [0, 1, 0]}, "scene": SPHERE},
}


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    source_dir, binary = sys.argv[1], os.path.abspath(sys.argv[2])
    with tempfile.TemporaryDirectory(prefix="raymarch-schema-") as workdir:
        with open(os.path.join(workdir, "blob.glsl"), "w", encoding="utf-8") as f:
            f.write("\n".join(BLOB_GLSL) + "\n")
        c = Checker(source_dir, binary, workdir)
        check_stripper(c)
        c.checks += 1
        try:
            jsonschema.Draft202012Validator.check_schema(c.schema)
        except jsonschema.exceptions.SchemaError as error:
            sys.exit(f"docs/scene.schema.json is not a valid draft 2020-12 schema: {error.message}")
        # The load-only runs rely on `raymarch render` loading the scene before it looks at -o.
        for label, scene, want in (("load-only: a valid scene", {"scene": SPHERE}, "accepted"),
                                   ("load-only: an invalid scene", sphere_scene(radius=-1), "rejected")):
            outcome, output = c.run_loader(c.write_scene(scene), False)
            if outcome != want:
                sys.exit(f"{label}: {outcome}, expected {want}; does `raymarch render` still load the scene "
                         f"before checking the output path?\n{output}")
        check_examples(c)
        check_type_lists(c)
        for label, d, full, wrap in places(c):
            check_place(c, label, d, full, wrap)
        for label, scene in INVALID.items():
            c.expect_both(label, scene, False, render=True)
        for label, scene in VALID.items():
            c.expect_both(label, scene, True)
        for label, scene in KNOWN_GAPS.items():
            c.expect_schema(f"known gap: {label}", scene, True)
            c.expect_loader(f"known gap: {label}", scene, False, render=True)
        c.finish()
    for failure in c.failures:
        print("MISMATCH", failure)
    print(f"{c.checks} checks, {len(c.failures)} mismatches between docs/scene.schema.json and the loader")
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main())
