#include "sdf/evaluate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sdf/primitives.h"

namespace raymarch::sdf {
namespace {

using namespace render;

// Keep in sync with shaders/sdf.lib.glsl.
constexpr std::uint32_t kMaterialMask = 0xffffu;
constexpr std::uint32_t kObjectShift = 16u;

// As opSmoothMin in the shader: the quadratic polynomial smooth min.
float smoothMin(float a, float b, float k) {
  const float h = std::max(k - std::abs(a - b), 0.0f);
  return std::min(a, b) - h * h * 0.25f / std::max(k, 1e-30f);
}

float smoothMax(float a, float b, float k) { return -smoothMin(-a, -b, k); }

// As opChamferMin/Max and opRoundMin/Max in the shader.
float chamferMin(float a, float b, float r) { return std::min(std::min(a, b), (a - r + b) * 0.70710678f); }
float chamferMax(float a, float b, float r) { return std::max(std::max(a, b), (a + r + b) * 0.70710678f); }
float roundMin(float a, float b, float r) {
  return std::max(r, std::min(a, b)) - glm::length(glm::max(glm::vec2(r - a, r - b), 0.0f));
}
float roundMax(float a, float b, float r) {
  return std::min(-r, std::max(a, b)) + glm::length(glm::max(glm::vec2(r + a, r + b), 0.0f));
}

// The point a domain record's child sees, from the point q in the record's frame.
glm::vec3 warp(const GpuNode& node, glm::vec3 q) {
  const glm::vec3 a(node.p0), b(node.p1);
  switch (node.header.z) {
    case kDomainElongate: return warpElongate(q, a);
    case kDomainRepeat: return warpRepeat(q, a, b);
    case kDomainMirror: return warpMirror(q, a, node.p0.w);
    case kDomainSymmetry: return warpSymmetry(q, a);
    case kDomainTwist: return warpTwist(q, node.p0.x);
    case kDomainBend: return warpBend(q, node.p0.x);
    default: return q;  // displace
  }
}

// The shader's CULLED_DISTANCE: what a left-out operand pushes.
constexpr float kSkippedOperand = 1.0e30f;

}  // namespace

glm::vec3 objectPoint(const GpuNode& node, glm::vec3 pWorld) {
  const glm::vec4 pw(pWorld, 1.0f);
  return {glm::dot(node.objectFromWorld[0], pw), glm::dot(node.objectFromWorld[1], pw),
          glm::dot(node.objectFromWorld[2], pw)};
}

float primitiveDistance(const GpuNode& node, glm::vec3 pWorld) {
  const glm::vec3 p = objectPoint(node, pWorld);
  const glm::vec4& a = node.p0;
  const glm::vec4& b = node.p1;
  float d = 0.0f;
  switch (node.header.x) {
    case kOpSphere: d = sdSphere(p, a.x); break;
    case kOpBox: d = sdBox(p, glm::vec3(a)); break;
    case kOpPlane: d = sdPlane(p, glm::vec3(a), a.w); break;
    case kOpTorus: d = sdTorus(p, glm::vec2(a)); break;
    case kOpRoundedBox: d = sdRoundedBox(p, glm::vec3(a), a.w); break;
    case kOpBoxFrame: d = sdBoxFrame(p, glm::vec3(a), a.w); break;
    case kOpCappedTorus: d = sdCappedTorus(p, glm::vec2(a), a.z, a.w); break;
    case kOpLink: d = sdLink(p, a.x, a.y, a.z); break;
    case kOpCylinder: d = sdCylinder(p, a.x); break;
    case kOpCappedCylinder: d = sdCappedCylinder(p, a.x, a.y); break;
    case kOpRoundedCylinder: d = sdRoundedCylinder(p, a.x, a.y, a.z); break;
    case kOpCappedCone: d = sdCappedCone(p, a.x, a.y, a.z); break;
    case kOpRoundCone: d = sdRoundCone(p, a.x, a.y, a.z); break;
    case kOpEllipsoid: d = sdEllipsoid(p, glm::vec3(a)); break;
    case kOpOctahedron: d = sdOctahedron(p, a.x); break;
    case kOpPyramid: d = sdPyramid(p, a.x); break;
    case kOpTriangularPrism: d = sdTriangularPrism(p, glm::vec2(a)); break;
    case kOpHexagonalPrism: d = sdHexagonalPrism(p, glm::vec2(a)); break;
    case kOpTriangle:
      d = udTriangle(p, glm::vec3(0.0f), glm::vec3(a.x, 0.0f, 0.0f), glm::vec3(a.y, a.z, 0.0f));
      break;
    case kOpMandelbulb: d = sdMandelbulb(p, a.x, a.y); break;
    case kOpQuad:
      d = udQuad(p, glm::vec3(0.0f), glm::vec3(a.x, 0.0f, 0.0f), glm::vec3(a.w, b.x, b.y),
                 glm::vec3(a.y, a.z, 0.0f));
      break;
    default: d = sdCapsule(p, glm::vec3(a), glm::vec3(b), b.w); break;
  }
  return d * node.extra.x;
}

Sample evaluate(const GpuScene& gpu, glm::vec3 pWorld, bool raw, float guardMinimum) {
  if (!gpu.customFunctions.empty())
    throw CpuUnsupported(gpu.customFunctions.front() +
                         " is GLSL: it runs only in the shader, and the C++ evaluator cannot evaluate it");
  float stackD[kGpuMaxStack];
  std::uint32_t stackM[kGpuMaxStack];  // material | object << kObjectShift
  glm::vec3 saved[kGpuMaxDomains];
  int top = 0, domains = 0;
  glm::vec3 p = pWorld;
  std::vector<double> variables;  // t, parameters, x, y, z: for displacements only
  if (!gpu.displacements.empty()) {
    variables = gpu.variables;
    variables.resize(gpu.variables.size() + 3);
  }
  for (std::size_t i = 0; i < gpu.nodes.size(); ++i) {
    const GpuNode& node = gpu.nodes[i];
    const std::uint32_t op = node.header.x;
    if (op < kOpUnion) {
      // NOTE: flattenScene rejects trees deeper than the stack; the shader relies on it too.
      if (top >= kGpuMaxStack) break;
      // The operand bound (GpuNode::extra), as the shader's walk: a right operand that cannot
      // change its union is pushed as a distance the operator passes over.
      if (top > 0 && node.extra.w > 0.0f && op != kOpCustom && node.extra.z > 0.0f) {
        const float a = stackD[top - 1];
        if ((glm::length(objectPoint(node, p)) - node.extra.z) * node.extra.x >= a + node.extra.y + 1e-5f * std::abs(a)) {
          stackD[top] = kSkippedOperand;
          stackM[top] = node.header.y | (static_cast<std::uint32_t>(i) << kObjectShift);
          ++top;
          continue;
        }
      }
      stackD[top] = primitiveDistance(node, p);
      stackM[top] = node.header.y | (static_cast<std::uint32_t>(i) << kObjectShift);
      ++top;
      continue;
    }
    if (op == kOpGuard) {
      if (node.p0.w < 0.0f) continue;  // disabled: an unbounded subtree
      const glm::vec3 lo(node.p0), hi(node.p1);
      const glm::vec3 q = glm::abs(p - (lo + hi) * 0.5f) - (hi - lo) * 0.5f;
      const float box = glm::length(glm::max(q, 0.0f)) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0f);
      if (box <= std::max(node.p1.w, guardMinimum) || top >= kGpuMaxStack) continue;
      stackD[top] = box;
      stackM[top] = node.header.y | (static_cast<std::uint32_t>(i) << kObjectShift);
      ++top;
      i = node.header.z - 1;  // past the subtree (the loop adds one)
      continue;
    }
    if (op == kOpDomainBegin) {
      if (domains >= kGpuMaxDomains) break;
      saved[domains++] = p;
      p = warp(node, objectPoint(node, p));
      continue;
    }
    if (op == kOpDomainEnd) {
      if (top < 1 || domains < 1) break;
      float d = stackD[top - 1];
      switch (node.header.z) {
        case kDomainTwist:
          if (!raw) d = warpedDistance(d, node.p0.x, glm::length(glm::vec2(p.x, p.z)), p.y, glm::vec3(node.p1));
          break;
        case kDomainBend:
          if (!raw) d = warpedDistance(d, node.p0.x, glm::length(glm::vec2(p.x, p.y)), p.z, glm::vec3(node.p1));
          break;
        case kDomainDisplace: {
          const std::size_t n = gpu.variables.size();
          variables[n] = p.x, variables[n + 1] = p.y, variables[n + 2] = p.z;
          d += static_cast<float>(gpu.displacements[node.header.w].eval(variables));
          if (!raw) d /= 1.0f + node.p0.x;
          break;
        }
        default: break;
      }
      stackD[top - 1] = d * node.extra.x;
      p = saved[--domains];
      continue;
    }
    if (op == kOpOnion || op == kOpRound) {
      if (top < 1) break;
      const float d = stackD[top - 1];
      stackD[top - 1] = op == kOpOnion ? std::abs(d) - node.p0.x : d - node.p0.x;
      continue;
    }
    if (top < 2) break;
    const float db = stackD[top - 1];
    const std::uint32_t mb = stackM[top - 1];
    const float da = stackD[top - 2];
    const std::uint32_t ma = stackM[top - 2];
    --top;
    if (op == kOpUnion) {
      const bool takeA = da <= db;
      stackD[top - 1] = takeA ? da : db;
      stackM[top - 1] = takeA ? ma : mb;
    } else if (op == kOpMorph) {
      const float f = node.p0.x;
      stackD[top - 1] = da * (1.0f - f) + db * f;  // GLSL mix()
      const std::uint32_t taken = f < 0.5f ? ma : mb;
      stackM[top - 1] =
          node.header.y != kGpuNoMaterial ? (taken & ~kMaterialMask) | node.header.y : taken;
    } else if (op == kOpIntersection || op == kOpSmoothIntersection) {
      const bool takeA = da >= db;
      stackD[top - 1] = op == kOpIntersection ? (takeA ? da : db) : smoothMax(da, db, node.p0.x);
      stackM[top - 1] = takeA ? ma : mb;
    } else if (op == kOpSubtraction || op == kOpSmoothSubtraction) {
      const bool takeA = da >= -db;
      stackD[top - 1] = op == kOpSubtraction ? (takeA ? da : -db) : smoothMax(da, -db, node.p0.x);
      stackM[top - 1] = ((takeA ? ma : mb) & ~kMaterialMask) | (ma & kMaterialMask);
    } else if (op == kOpSmoothUnion) {
      const bool takeA = da <= db;
      stackD[top - 1] = smoothMin(da, db, node.p0.x);
      stackM[top - 1] = takeA ? ma : mb;
    } else if (op == kOpChamferUnion || op == kOpRoundUnion) {
      const bool takeA = da <= db;
      const float r = node.p0.x;
      // Divided by the blend's Lipschitz bound sqrt(2), as the shader does (unless raw).
      stackD[top - 1] = (op == kOpChamferUnion ? chamferMin(da, db, r) : roundMin(da, db, r)) *
                        (raw ? 1.0f : 0.70710678f);
      stackM[top - 1] = takeA ? ma : mb;
    } else {  // chamfer and round intersection and subtraction
      const bool subtract = op == kOpChamferSubtraction || op == kOpRoundSubtraction;
      const float c = subtract ? -db : db;
      const bool takeA = da >= c;
      const float r = node.p0.x;
      stackD[top - 1] = ((op == kOpChamferIntersection || op == kOpChamferSubtraction) ? chamferMax(da, c, r)
                                                                                      : roundMax(da, c, r)) *
                        (raw ? 1.0f : 0.70710678f);
      stackM[top - 1] = subtract ? ((takeA ? ma : mb) & ~kMaterialMask) | (ma & kMaterialMask)
                                 : (takeA ? ma : mb);
    }
  }
  if (top == 0) return {std::numeric_limits<float>::infinity(), 0, 0};
  return {stackD[0], stackM[0] & kMaterialMask, stackM[0] >> kObjectShift};
}

float distance(const GpuScene& gpu, glm::vec3 p) { return evaluate(gpu, p, false).distance; }

}  // namespace raymarch::sdf
