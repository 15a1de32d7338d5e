import json, sys, copy
src, outdir, n = sys.argv[1], sys.argv[2], sys.argv[3]
text = "\n".join(l for l in open(src).read().splitlines() if not l.lstrip().startswith("//"))
base = json.loads(text)
def write(name, s): json.dump(s, open(f"{outdir}/g{n}_{name}.json", "w"))
write("default", base)
s = copy.deepcopy(base); s["render"]["shadowMaxSteps"] = 0; write("noshadow", s)
s = copy.deepcopy(base); s["render"]["shadows"] = "hard"; write("hard", s)
s = copy.deepcopy(base); s["render"]["bounces"] = 0; write("nobounce", s)
def plain(node):
    if node.get("type") == "smoothUnion":
        node["type"] = "union"; node.pop("radius", None)
    for c in node.get("children", []): plain(c)
s = copy.deepcopy(base); plain(s["scene"]); write("plain", s)
def spheres(node):
    t = node.get("type")
    if t in ("union", "smoothUnion"):
        node["children"] = [spheres(c) for c in node["children"]]; return node
    if t == "plane": return node
    return {"type": "sphere", "radius": 0.35, "translate": node.get("translate", [0,0,0]), "material": node.get("material")}
s = copy.deepcopy(base); s["scene"] = spheres(s["scene"]); plain(s["scene"]); write("spheres", s)
