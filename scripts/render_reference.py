#!/usr/bin/env python3
"""Render one reference image per primitive and per operator of docs/scene-format.md.

Usage:
    python3 scripts/render_reference.py [--binary build/release/raymarch]
                                        [--out docs/images/reference] [--size 160x120]
                                        [--aa on|off] [NAME ...]

For each primitive and operator (or only the NAMEs given) it writes a small temporary
scene (the shape centred on the origin, a checker floor, one point light, a camera looking
at it; operators applied to two or three simple children, domain operators to one) and
renders it with raymarch at bounces 0 to OUT/<name>.png. The images are used by
docs/reference.md.

    python3 scripts/render_reference.py --list        # the names, one a line
    python3 scripts/render_reference.py --examples    # each node's JSON, as in docs/reference.md

Python 3 standard library only. Exits non-zero if any render fails.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

MATERIALS = {
    "red": {"color": [0.8, 0.15, 0.1]},
    "blue": {"color": [0.15, 0.3, 0.8]},
    "green": {"color": [0.2, 0.65, 0.25]},
    "gold": {"color": [0.85, 0.65, 0.2]},
    "floor": {"pattern": {"type": "checker", "size": 1,
                          "colors": [[0.8, 0.8, 0.8], [0.3, 0.3, 0.3]]}},
}

CAMERA = {"position": [0, 1.4, 3.6], "lookAt": [0, 0, 0], "fovDegrees": 40}
FLOOR = {"type": "plane", "offset": -1, "material": "floor"}

# name -> (the node shown in docs/reference.md, its material)
PRIMITIVES = {
    "sphere": {"type": "sphere", "radius": 0.8},
    "box": {"type": "box", "halfSize": [0.6, 0.5, 0.4], "rotate": [0, 30, 0]},
    "plane": {"type": "plane", "normal": [0.3, 1, 0.2], "offset": -0.4},
    "torus": {"type": "torus", "majorRadius": 0.65, "minorRadius": 0.22, "rotate": [40, 0, 0]},
    "capsule": {"type": "capsule", "a": [-0.6, -0.3, 0], "b": [0.6, 0.3, 0], "radius": 0.3},
    "segment": {"type": "round", "radius": 0.04, "children": [
        {"type": "segment", "a": [-0.7, -0.5, 0.3], "b": [0.7, 0.5, -0.3]}]},
    "roundedBox": {"type": "roundedBox", "halfSize": [0.6, 0.5, 0.4], "radius": 0.15,
                   "rotate": [0, 30, 0]},
    "boxFrame": {"type": "boxFrame", "halfSize": [0.6, 0.6, 0.6], "thickness": 0.07,
                 "rotate": [0, 30, 0]},
    "cappedTorus": {"type": "cappedTorus", "angleDegrees": 120, "majorRadius": 0.6,
                    "minorRadius": 0.15},
    "link": {"type": "link", "length": 0.3, "majorRadius": 0.35, "minorRadius": 0.12,
             "rotate": [0, 30, 0]},
    "cylinder": {"type": "cylinder", "radius": 0.4},
    "cappedCylinder": {"type": "cappedCylinder", "height": 0.6, "radius": 0.5},
    "roundedCylinder": {"type": "roundedCylinder", "radius": 0.6, "rounding": 0.2, "height": 0.5},
    "cappedCone": {"type": "cappedCone", "height": 0.7, "radiusBottom": 0.6, "radiusTop": 0.2},
    "roundCone": {"type": "roundCone", "radiusBottom": 0.45, "radiusTop": 0.2, "height": 0.9,
                  "translate": [0, -0.4, 0]},
    "ellipsoid": {"type": "ellipsoid", "radii": [0.9, 0.45, 0.55]},
    "octahedron": {"type": "octahedron", "size": 0.8, "rotate": [0, 30, 0]},
    "pyramid": {"type": "pyramid", "height": 1, "scale": 1.4, "rotate": [0, 30, 0],
                "translate": [0, -0.6, 0]},
    "triangularPrism": {"type": "triangularPrism", "halfSize": [0.7, 0.4], "rotate": [0, 25, 0]},
    "hexagonalPrism": {"type": "hexagonalPrism", "halfSize": [0.55, 0.35], "rotate": [0, 25, 0]},
    "triangle": {"type": "triangle", "a": [-0.7, -0.5, 0.2], "b": [0.7, -0.5, 0.2],
                 "c": [0, 0.7, -0.3]},
    "quad": {"type": "quad", "a": [-0.6, -0.5, 0.3], "b": [0.6, -0.5, 0.3],
             "c": [0.6, 0.6, -0.3], "d": [-0.6, 0.6, -0.3]},
    # Stood up along y (its pole axis is local z); scaled by 0.8, its surface (radius about
    # 1.1 at power 8) fits the picture.
    "mandelbulb": {"type": "mandelbulb", "power": 8, "iterations": 10, "rotate": [-90, 0, 0],
                   "scale": 0.8},
}

BOX = {"type": "box", "halfSize": [0.55, 0.55, 0.55], "material": "red"}
SPHERE = {"type": "sphere", "radius": 0.72, "material": "blue"}
# Children of the chamfer and round blends: faces meeting at right angles, where the round
# blend's fillet is an exact quarter circle. A post on a base (union), a bar cut by a slab
# (intersection), a plate drilled through (subtraction).
BASE = {"type": "box", "halfSize": [0.8, 0.15, 0.55], "translate": [0, -0.45, 0],
        "material": "red"}
POST = {"type": "box", "halfSize": [0.25, 0.5, 0.25], "translate": [0, 0.2, 0], "material": "blue"}
BAR = {"type": "box", "halfSize": [0.6, 2, 0.45], "material": "red"}
SLAB = {"type": "box", "halfSize": [2, 0.45, 2], "material": "blue"}
PLATE = {"type": "box", "halfSize": [0.7, 0.5, 0.3], "material": "red"}
HOLE = {"type": "cylinder", "radius": 0.3, "rotate": [90, 0, 0], "material": "blue"}
OPERATORS = {
    "union": {"type": "union", "children": [
        dict(SPHERE, radius=0.55, translate=[-0.45, 0, 0]),
        dict(BOX, halfSize=[0.4, 0.4, 0.4], translate=[0.45, 0, 0])]},
    "morph": {"type": "morph", "factor": 0.5, "rotate": [0, 30, 0], "children": [BOX, SPHERE]},
    "intersection": {"type": "intersection", "rotate": [0, 30, 0], "children": [BOX, SPHERE]},
    "subtraction": {"type": "subtraction", "rotate": [0, 30, 0], "children": [BOX, SPHERE]},
    "smoothUnion": {"type": "smoothUnion", "radius": 0.5, "children": [
        {"type": "sphere", "radius": 0.5, "translate": [-0.45, -0.1, 0], "material": "blue"},
        {"type": "sphere", "radius": 0.4, "translate": [0.45, -0.1, 0], "material": "gold"},
        {"type": "sphere", "radius": 0.3, "translate": [0, 0.55, 0], "material": "red"}]},
    "smoothIntersection": {"type": "smoothIntersection", "radius": 0.3, "rotate": [0, 30, 0],
                           "children": [BOX, SPHERE]},
    "smoothSubtraction": {"type": "smoothSubtraction", "radius": 0.3, "rotate": [0, 30, 0],
                          "children": [BOX, dict(SPHERE, radius=0.6,
                                                 translate=[-0.1, 0.5, 0.55])]},
    "chamferUnion": {"type": "chamferUnion", "radius": 0.25, "rotate": [0, 30, 0],
                     "children": [BASE, POST]},
    "chamferIntersection": {"type": "chamferIntersection", "radius": 0.2, "rotate": [0, 30, 0],
                            "children": [BAR, SLAB]},
    "chamferSubtraction": {"type": "chamferSubtraction", "radius": 0.15, "rotate": [0, 30, 0],
                           "children": [PLATE, HOLE]},
    "roundUnion": {"type": "roundUnion", "radius": 0.25, "rotate": [0, 30, 0],
                   "children": [BASE, POST]},
    "roundIntersection": {"type": "roundIntersection", "radius": 0.2, "rotate": [0, 30, 0],
                          "children": [BAR, SLAB]},
    "roundSubtraction": {"type": "roundSubtraction", "radius": 0.15, "rotate": [0, 30, 0],
                         "children": [PLATE, HOLE]},
    "onion": {"type": "subtraction", "children": [
        {"type": "onion", "thickness": 0.08, "children": [
            {"type": "sphere", "radius": 0.8, "material": "gold"}]},
        {"type": "box", "halfSize": [1, 0.5, 1], "translate": [0, 0.7, 0.7]}]},
    "round": {"type": "round", "radius": 0.15, "rotate": [0, 30, 0], "children": [
        {"type": "box", "halfSize": [0.5, 0.4, 0.3], "material": "green"}]},
}

# Domain operators: each warps the space its one child is evaluated in.
DOMAIN_OPERATORS = {
    "elongate": {"type": "elongate", "amount": [0.4, 0, 0], "rotate": [40, 0, 0], "children": [
        {"type": "torus", "majorRadius": 0.45, "minorRadius": 0.16, "material": "blue"}]},
    "repeat": {"type": "repeat", "period": [0.5, 0.5, 0], "limit": [2, 1, 0], "children": [
        {"type": "sphere", "radius": 0.18, "material": "gold"}]},
    "mirror": {"type": "mirror", "normal": [1, 0, 0], "offset": 0, "children": [
        {"type": "capsule", "a": [-0.4, -0.5, 0], "b": [0.8, 0.45, 0], "radius": 0.18,
         "material": "red"}]},
    "symmetry": {"type": "symmetry", "axes": "xz", "rotate": [0, 20, 0], "children": [
        {"type": "box", "halfSize": [0.22, 0.35, 0.12], "translate": [0.5, 0, 0.4],
         "rotate": [0, 30, 0], "material": "green"}]},
    "twist": {"type": "twist", "rate": 1.5, "children": [
        {"type": "box", "halfSize": [0.35, 0.8, 0.35], "material": "gold"}]},
    "bend": {"type": "bend", "rate": 0.8, "children": [
        {"type": "box", "halfSize": [0.9, 0.12, 0.3], "material": "blue"}]},
    # |gradient| <= sqrt(3) * 0.08 * 10 < 1.4; |value| <= 0.08.
    "displace": {"type": "displace", "expression": "0.08 * sin(10*x) * sin(10*y) * sin(10*z)",
                 "lipschitz": 1.4, "maxAmount": 0.08, "children": [
        {"type": "sphere", "radius": 0.75, "material": "gold"}]},
}

# Render settings some examples need beyond the common ones (name -> "render" keys).
RENDER_OVERRIDES = {
    # A distance estimator with detail at every scale: a coarser relative hit threshold than
    # the default 1e-6 (which would spend many more steps on its detail), finer normals; as
    # in scenes/mandelbulb.json.
    "mandelbulb": {"maxSteps": 400, "hitEpsilon": 2e-4, "normalEpsilon": 5e-4},
}

PRIMITIVE_MATERIAL = "gold"


def scene_for(name):
    if name in PRIMITIVES:
        node = dict(PRIMITIVES[name], material=PRIMITIVE_MATERIAL)
        if name == "plane":
            node["material"] = "floor"
            children = [node]
        else:
            children = [FLOOR, node]
    else:
        children = [FLOOR, OPERATORS.get(name) or DOMAIN_OPERATORS[name]]
    return {
        "camera": CAMERA,
        "lights": [{"position": [3, 5, 4], "attenuation": [1, 0, 0]}],
        "materials": MATERIALS,
        "render": dict({"aa": True, "bounces": 0}, **RENDER_OVERRIDES.get(name, {})),
        "scene": {"type": "union", "children": children},
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--binary", default=os.path.join(ROOT, "build/release/raymarch"))
    parser.add_argument("--out", default=os.path.join(ROOT, "docs/images/reference"))
    parser.add_argument("--size", default="160x120")
    parser.add_argument("--aa", default="on", choices=["on", "off"])
    parser.add_argument("--list", action="store_true", help="print the names and exit")
    parser.add_argument("--examples", action="store_true",
                        help="print each node's JSON and exit")
    parser.add_argument("names", nargs="*")
    args = parser.parse_args()

    everything = list(PRIMITIVES) + list(OPERATORS) + list(DOMAIN_OPERATORS)
    names = args.names or everything
    unknown = [n for n in names if n not in everything]
    if unknown:
        print("render_reference.py: unknown name(s): " + ", ".join(unknown), file=sys.stderr)
        return 2
    if args.list:
        print("\n".join(names))
        return 0
    if args.examples:
        for n in names:
            node = PRIMITIVES.get(n) or OPERATORS.get(n) or DOMAIN_OPERATORS[n]
            line = "%s: %s" % (n, json.dumps(node))
            if n in RENDER_OVERRIDES:
                line += "  render: " + json.dumps(RENDER_OVERRIDES[n])
            print(line)
        return 0
    if not os.access(args.binary, os.X_OK):
        print("render_reference.py: %s is not an executable (build it first: "
              "cmake --build --preset release)" % args.binary, file=sys.stderr)
        return 1
    os.makedirs(args.out, exist_ok=True)
    failed = []
    with tempfile.TemporaryDirectory(prefix="raymarch-reference-") as tmp:
        for n in names:
            scene_path = os.path.join(tmp, n + ".json")
            with open(scene_path, "w") as f:
                json.dump(scene_for(n), f, indent=1)
            out = os.path.join(args.out, n + ".png")
            cmd = [args.binary, "render", scene_path, "-o", out, "--size", args.size,
                   "--aa", args.aa, "--bounces", "0", "--time", "0"]
            result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                    universal_newlines=True)
            if result.returncode != 0:
                print("FAILED %s (exit %d):\n%s" % (n, result.returncode, result.stderr),
                      file=sys.stderr)
                failed.append(n)
            else:
                print("wrote " + os.path.relpath(out, ROOT))
    if failed:
        print("render_reference.py: %d render(s) failed: %s" % (len(failed), ", ".join(failed)),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
