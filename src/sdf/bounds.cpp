#include "sdf/bounds.h"

#include <algorithm>
#include <cmath>

namespace raymarch::sdf {
namespace {

using namespace render;

struct Box {
  glm::vec3 lo, hi;
};

Box symmetric(glm::vec3 half) { return {-half, half}; }

// The object-space box of a primitive record; false where it is unbounded.
bool objectBox(const GpuNode& node, Box& box) {
  const glm::vec4& a = node.p0;
  const glm::vec4& b = node.p1;
  switch (node.header.x) {
    case kOpSphere:
    case kOpOctahedron: box = symmetric(glm::vec3(a.x)); return true;
    case kOpBox:
    case kOpRoundedBox:
    case kOpBoxFrame:
    case kOpEllipsoid: box = symmetric(glm::vec3(a)); return true;
    case kOpTorus: box = symmetric(glm::vec3(a.x + a.y, a.y, a.x + a.y)); return true;
    case kOpCapsule:
      box = {glm::min(glm::vec3(a), glm::vec3(b)) - b.w, glm::max(glm::vec3(a), glm::vec3(b)) + b.w};
      return true;
    case kOpCappedTorus: box = symmetric(glm::vec3(a.z + a.w, a.z + a.w, a.w)); return true;
    case kOpLink: box = symmetric(glm::vec3(a.y + a.z, a.x + a.y + a.z, a.z)); return true;
    case kOpCappedCylinder: box = symmetric(glm::vec3(a.y, a.x, a.y)); return true;
    case kOpRoundedCylinder: box = symmetric(glm::vec3(a.x, a.z, a.x)); return true;
    case kOpCappedCone: {
      const float r = std::max(a.y, a.z);
      box = symmetric(glm::vec3(r, a.x, r));
      return true;
    }
    case kOpRoundCone: {
      const float r = std::max(a.x, a.y);
      box = {glm::vec3(-r, -a.x, -r), glm::vec3(r, a.z + a.y, r)};
      return true;
    }
    case kOpPyramid: box = {glm::vec3(-0.5f, 0.0f, -0.5f), glm::vec3(0.5f, a.x, 0.5f)}; return true;
    case kOpTriangularPrism:  // circumradius = 2 * inradius = h.x
      box = symmetric(glm::vec3(a.x, a.x, a.y));
      return true;
    case kOpHexagonalPrism: {  // circumradius = apothem * 2 / sqrt(3)
      const float r = a.x * 1.1547006f;
      box = symmetric(glm::vec3(r, r, a.y));
      return true;
    }
    case kOpTriangle:
    case kOpQuad: {
      const bool quad = node.header.x == kOpQuad;
      const glm::vec3 points[4] = {glm::vec3(0.0f), glm::vec3(a.x, 0, 0),
                                   quad ? glm::vec3(a.w, b.x, b.y) : glm::vec3(0.0f),
                                   glm::vec3(a.y, a.z, 0)};
      box = {points[0], points[0]};
      for (const glm::vec3& q : points) {
        box.lo = glm::min(box.lo, q);
        box.hi = glm::max(box.hi, q);
      }
      return true;
    }
    default: return false;  // plane, infinite cylinder, operators
  }
}

}  // namespace

bool Bounds::infinite() const {
  for (int i = 0; i < 3; ++i)
    if (std::isinf(lo[i]) || std::isinf(hi[i])) return true;
  return false;
}

bool Bounds::contains(glm::vec3 p, float slack) const {
  return glm::all(glm::greaterThanEqual(p, lo - slack)) && glm::all(glm::lessThanEqual(p, hi + slack));
}

Bounds primitiveBounds(const GpuNode& node) {
  Box box;
  if (!objectBox(node, box)) return Bounds::everything();
  // worldFromObject: the inverse of the stored 3x4 objectFromWorld rows.
  glm::mat4 objectFromWorld(1.0f);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) objectFromWorld[c][r] = node.objectFromWorld[r][c];
  const glm::mat4 worldFromObject = glm::inverse(objectFromWorld);
  Bounds out{glm::vec3(kInfinity), glm::vec3(-kInfinity)};
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec3 q((corner & 1) ? box.hi.x : box.lo.x, (corner & 2) ? box.hi.y : box.lo.y,
                      (corner & 4) ? box.hi.z : box.lo.z);
    const glm::vec3 w = glm::vec3(worldFromObject * glm::vec4(q, 1.0f));
    out.lo = glm::min(out.lo, w);
    out.hi = glm::max(out.hi, w);
  }
  // NOTE: padded for the rounding of the inverse and of the corners' transform.
  const float pad = 1e-5f * (glm::length(out.hi - out.lo) + glm::length(out.hi + out.lo)) + 1e-6f;
  out.lo -= pad;
  out.hi += pad;
  return out;
}

std::vector<Bounds> nodeBounds(const GpuScene& gpu) {
  std::vector<Bounds> out;
  out.reserve(gpu.nodes.size());
  std::vector<Bounds> stack;
  auto grown = [](Bounds b, float amount) {
    b.lo -= amount;
    b.hi += amount;
    return b;
  };
  for (const GpuNode& node : gpu.nodes) {
    const std::uint32_t op = node.header.x;
    if (op < kOpUnion) {
      stack.push_back(primitiveBounds(node));
    } else if (op >= kOpFirstUnary) {
      if (stack.empty()) break;
      stack.back() = grown(stack.back(), node.p0.x);  // onion, round: d <= r + thickness
    } else {
      if (stack.size() < 2) break;
      const Bounds b = stack.back();
      stack.pop_back();
      Bounds& a = stack.back();
      switch (op) {
        case kOpIntersection:
        case kOpSmoothIntersection:  // smooth max >= max
          a = {glm::max(a.lo, b.lo), glm::min(a.hi, b.hi)};
          break;
        case kOpSubtraction:
        case kOpSmoothSubtraction: break;  // max(a, -b) >= a, smoothly too
        case kOpSmoothUnion:  // where smin <= r, some child is <= r + k/4
          a = grown({glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)}, 0.25f * node.p0.x);
          break;
        default: a = {glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)}; break;  // union, morph
      }
    }
    out.push_back(stack.back());
  }
  return out;
}

}  // namespace raymarch::sdf
