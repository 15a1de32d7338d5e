#include "render/walk_code.h"

#include <algorithm>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace raymarch::render {
namespace {

bool isPrimitiveOp(std::uint32_t op) { return op < kOpUnion; }
bool isUnaryOp(std::uint32_t op) { return op == kOpOnion || op == kOpRound; }

std::string n(std::size_t value) { return std::to_string(value); }

// The stack entry's material word: the record's material and its index (OBJECT_SHIFT).
std::string objectWord(std::size_t i) {
  return "WALK_RECORD(" + n(i) + ").header.y | " + n((static_cast<std::uint32_t>(i) & 0xffffu) << 16) + "u";
}

bool isConvexPrimitive(std::uint32_t op) {
  switch (op) {
    case kOpSphere: case kOpBox: case kOpCapsule: case kOpRoundedBox: case kOpCylinder: case kOpCappedCylinder:
    case kOpRoundedCylinder: case kOpCappedCone: case kOpRoundCone: case kOpEllipsoid: case kOpOctahedron:
    case kOpPyramid: case kOpTriangularPrism: case kOpHexagonalPrism: case kOpTriangle: case kOpQuad:
      return true;
    default:
      return false;  // the plane (the plane march's), the tori, frames, links, fractals, custom
  }
}

}  // namespace

std::vector<ConvexMember> convexMembers(const GpuScene& gpu) {
  struct Node {
    std::size_t first, last;
    bool convex, unionNode;
    std::vector<int> children;  // a union's operands (indices into nodes)
    std::vector<std::size_t> primitives;
    bool guarded = false;
  };
  std::vector<Node> nodes;
  std::vector<int> stack;
  std::vector<std::pair<std::size_t, std::size_t>> guards;  // (guard record, end)
  std::vector<std::size_t> domains;
  auto top = [&]() -> Node& {
    if (stack.empty()) throw std::logic_error("convexMembers: the records pop an empty stack");
    return nodes[stack.back()];
  };
  auto pop = [&]() {
    top();
    const int index = stack.back();
    stack.pop_back();
    return index;
  };
  for (std::size_t i = 0; i <= gpu.nodes.size(); ++i) {
    while (!guards.empty() && guards.back().second == i) {
      top().first = guards.back().first;
      top().guarded = true;
      guards.pop_back();
    }
    if (i == gpu.nodes.size()) break;
    const std::uint32_t op = gpu.nodes[i].header.x;
    if (isPrimitiveOp(op)) {
      nodes.push_back({i, i, isConvexPrimitive(op), false, {}, {i}});
      stack.push_back(static_cast<int>(nodes.size()) - 1);
    } else if (op == kOpGuard) {
      guards.push_back({i, gpu.nodes[i].header.z});
    } else if (op == kOpDomainBegin) {
      domains.push_back(i);
    } else if (op == kOpDomainEnd) {
      if (domains.empty()) throw std::logic_error("convexMembers: a domain end without its begin");
      Node& warped = top();
      warped.first = domains.back();
      warped.last = i;
      warped.convex = false;
      warped.unionNode = false;
      domains.pop_back();
    } else if (isUnaryOp(op)) {
      Node& operand = top();
      operand.last = i;
      operand.convex = operand.convex && op == kOpRound;
      operand.unionNode = false;
    } else {
      const int b = pop(), a = pop();
      Node node{nodes[a].first, i, false, op == kOpUnion, {}, nodes[a].primitives};
      node.primitives.insert(node.primitives.end(), nodes[b].primitives.begin(), nodes[b].primitives.end());
      node.convex = (op == kOpIntersection || op == kOpMorph) && nodes[a].convex && nodes[b].convex;
      if (node.unionNode) node.children = {a, b};
      nodes.push_back(std::move(node));
      stack.push_back(static_cast<int>(nodes.size()) - 1);
    }
  }
  std::vector<ConvexMember> members;
  if (stack.size() != 1) return members;
  // Through the root's chain of unions, not into a guarded union (a group of the scene's own:
  // the members are the root union's, as the plane march's and the members' grid's).
  std::vector<int> open = {stack.back()};
  while (!open.empty()) {
    const Node& node = nodes[open.back()];
    const bool root = open.back() == stack.back();
    open.pop_back();
    if (node.unionNode && (root || !node.guarded)) {
      open.insert(open.end(), node.children.rbegin(), node.children.rend());
    } else if (node.convex) {
      members.push_back({node.first, node.last, node.primitives});
    }
  }
  std::sort(members.begin(), members.end(), [](const ConvexMember& x, const ConvexMember& y) { return x.first < y.first; });
  return members;
}

std::string walkOpDefines(const GpuScene& gpu) {
  std::set<std::uint32_t> ops, domains;
  for (const GpuNode& record : gpu.nodes) {
    ops.insert(record.header.x);
    if (record.header.x == kOpDomainBegin || record.header.x == kOpDomainEnd) domains.insert(record.header.z);
  }
  std::string out = "#define WALK_OPS_LISTED\n";
  for (std::uint32_t op : ops) out += "#define WALK_OP_" + n(op) + "\n";
  for (std::uint32_t kind : domains) out += "#define WALK_DOMAIN_" + n(kind) + "\n";
  return out;
}

std::string compiledWalkCode(const GpuScene& gpu) {
  std::string body;
  std::string indent = "  ";
  struct Open {
    std::size_t end;  // the record past the guard's subtree
    int depth;        // the stack entry its value takes
  };
  std::vector<Open> guards;
  int depth = 0, deepest = 1, domains = 0;
  // NOTE: pieces appended one by one (GCC 12's -Wrestrict misfires on long + chains).
  auto line = [&](std::initializer_list<std::string> pieces) {
    body += indent;
    for (const std::string& piece : pieces) body += piece;
    body += '\n';
  };
  // The source skip (convexMembers): a convex member's guard, or else each of its primitives,
  // gives CULLED_DISTANCE while the ray marching is a reflection from it (gSkipMember).
  std::vector<long> skipGuard(gpu.nodes.size(), -1), skipPrimitive(gpu.nodes.size(), -1);
  const std::vector<ConvexMember> convex = convexMembers(gpu);
  for (const ConvexMember& member : convex) {
    if (gpu.nodes[member.first].header.x == kOpGuard)
      skipGuard[member.first] = static_cast<long>(member.first);
    else
      for (std::size_t i : member.primitives) skipPrimitive[i] = static_cast<long>(member.first);
  }
  auto d = [](int k) { return std::to_string(k).insert(0, 1, 'd'); };
  auto m = [](int k) { return std::to_string(k).insert(0, 1, 'm'); };
  auto need = [&](int entries) {
    if (depth < entries) throw std::logic_error("compiledWalkCode: the records pop an empty stack");
  };
  for (std::size_t i = 0; i <= gpu.nodes.size(); ++i) {
    while (!guards.empty() && guards.back().end == i) {
      if (depth != guards.back().depth + 1)
        throw std::logic_error("compiledWalkCode: a guarded subtree must leave one value");
      indent.resize(indent.size() - 4);
      line({"}}"});
      guards.pop_back();
    }
    if (i == gpu.nodes.size()) break;
    const GpuNode& record = gpu.nodes[i];
    const std::uint32_t op = record.header.x;
    const std::string at = "WALK_RECORD(" + n(i) + ")";
    if (isPrimitiveOp(op)) {
      line({"{  // record ", n(i), ": primitive ", n(op)});
      line({"  vec3 q = walkPoint(", n(i), ", p);"});
      line({"  vec4 a = ", at, ".p0, b = ", at, ".p1;"});
      line({"  ++gPrimitiveEvaluations;"});
      line({"  ", d(depth), " = PRIM_", n(op), "(q, a, b, ", at, ".header.z) * ", at, ".extra.x;"});
      // NOTE: a select, not a branch around the primitive: on an NVIDIA H100 (2026-12-25) the
      // branches took the gallery's primary pass from 16 to 12 work groups an SM, 33% slower.
      if (skipPrimitive[i] >= 0)
        line({"  ", d(depth), " = gSkipMember == ", n(static_cast<std::size_t>(skipPrimitive[i])), "u ? CULLED_DISTANCE : ",
              d(depth), ";  // a reflection from its member"});
      line({"  ", m(depth), " = ", objectWord(i), ";"});
      line({"}"});
      deepest = std::max(deepest, ++depth);
    } else if (op == kOpGuard) {
      if (record.header.z <= i || record.header.z > gpu.nodes.size())
        throw std::logic_error("compiledWalkCode: a guard must jump forwards");
      line({"// record ", n(i), ": guard of records ", n(i + 1), " to ", n(record.header.z - 1)});
      if (skipGuard[i] >= 0)
        line({"if (walkCulled(", n(i), ", ", at, ".header.w, cullCursor) || gSkipMember == ", n(i), "u) {"});
      else
        line({"if (walkCulled(", n(i), ", ", at, ".header.w, cullCursor)) {"});
      line({"  ", d(depth), " = CULLED_DISTANCE;"});
      line({"  ", m(depth), " = ", objectWord(i), ";"});
      line({"} else { float skip = walkGuardSkip(", n(i), ", p); if (skip >= 0.0) {"});
      line({"  ", d(depth), " = skip;"});
      line({"  ", m(depth), " = ", objectWord(i), ";"});
      line({"} else {"});
      guards.push_back({record.header.z, depth});
      indent += "    ";
    } else if (op == kOpDomainBegin) {
      line({"{  // record ", n(i), ": domain ", n(record.header.z)});
      line({"  vec3 saved", std::to_string(domains), " = p;"});
      line({"  vec3 q = walkPoint(", n(i), ", p);"});
      line({"  vec4 a = ", at, ".p0, b = ", at, ".p1;"});
      line({"  p = DOMAIN_WARP_", n(record.header.z), "(q, a, b);"});
      ++domains;
      indent += "  ";
    } else if (op == kOpDomainEnd) {
      need(1);
      if (domains == 0) throw std::logic_error("compiledWalkCode: a domain end without its begin");
      --domains;
      line({d(depth - 1), " = DOMAIN_FINISH(", n(record.header.z), "u, ", at, ", ", d(depth - 1), ", p);"});
      line({"p = saved", std::to_string(domains), ";"});
      indent.resize(indent.size() - 2);
      line({"}"});
    } else if (isUnaryOp(op)) {
      need(1);
      const std::string v = d(depth - 1);
      line({v, " = ", op == kOpOnion ? "abs(" + v + ")" : v, " - ", at, ".p0.x;  // record ", n(i)});
    } else {
      need(2);
      const std::string a = d(depth - 2), b = d(depth - 1), ma = m(depth - 2), mb = m(depth - 1);
      if (op == kOpUnion)
        line({"if (", b, " < ", a, ") { ", a, " = ", b, "; ", ma, " = ", mb, "; }  // record ", n(i)});
      else
        line({"walkCombine(", n(op), "u, ", at, ".p0.x, ", at, ".header.y, ", a, ", ", ma, ", ", b, ", ", mb,
              ");  // record ", n(i)});
      --depth;
    }
  }
  if (depth != 1 || domains != 0 || !guards.empty())
    throw std::logic_error("compiledWalkCode: the records must leave exactly one value");

  std::string code =
      "// Generated by render::compiledWalkCode: the scene's records as straight-line code (each\n"
      "// stack entry a variable, each guard an if around its subtree). Numbers are read from\n"
      "// the node records (WALK_RECORD), so only a change of the tree's structure changes this text.\n"
      "#define WALK_COMPILED\n"
      "float sdfSceneDistance(vec3 pWorld, out uint material, out uint object) {\n"
      "  vec3 p = pWorld;\n"
      "  int cullCursor = 0;\n";
  for (int k = 0; k < deepest; ++k) code += "  float " + d(k) + " = 0.0;\n  uint " + m(k) + " = 0u;\n";
  code += body;
  code += "  material = m0 & MATERIAL_MASK;\n  object = m0 >> OBJECT_SHIFT;\n  return d0;\n}\n";
  code +=
      "// The convex member (its first record) that a hit on `object` (a primitive's record) lies\n"
      "// on, for the source skip; WALK_NO_MEMBER where it lies on none.\n"
      "uint walkConvexMember(uint object) {\n";
  if (!convex.empty()) {
    code += "  switch (object) {\n";
    for (const ConvexMember& member : convex) {
      code += "   ";
      for (std::size_t i : member.primitives) code += " case " + n(i) + "u:";
      code += " return " + n(member.first) + "u;\n";
    }
    code += "  }\n";
  }
  code += "  return WALK_NO_MEMBER;\n}\n";
  return code;
}

}  // namespace raymarch::render
