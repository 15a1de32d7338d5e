#!/usr/bin/env python3
"""A generated scene with every primitive a sphere of about its size, in its place (the same
tree, materials and transforms): how much of a frame is the primitives' variety."""
import json, re, sys
text = open(sys.argv[1]).read()
body = "\n".join(l for l in text.splitlines() if not l.lstrip().startswith("//"))
scene = json.loads(body)
def size(n):
    vals = []
    for k in ("radius", "majorRadius", "height", "size", "radiusBottom"):
        if k in n and isinstance(n[k], (int, float)): vals.append(abs(n[k]))
    for k in ("halfSize", "radii"):
        if k in n: vals += [abs(x) for x in n[k]]
    return max(vals) if vals else 0.3
def walk(n):
    if "children" in n:
        for c in n["children"]: walk(c)
        return
    if n.get("type") in ("plane",): return
    r = size(n)
    keep = {k: n[k] for k in ("translate", "rotate", "material", "name") if k in n}
    n.clear(); n.update({"type": "sphere", "radius": round(r, 3)}); n.update(keep)
walk(scene["scene"])
json.dump(scene, open(sys.argv[2], "w"))
