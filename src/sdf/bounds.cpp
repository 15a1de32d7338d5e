#include "sdf/bounds.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_inverse.hpp>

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
    case kOpMandelbulb: box = symmetric(glm::vec3(2.0f)); return true;  // every |p| > 2 escapes
    case kOpCustom:  // the declared half-size, if any
      if (node.extra.y <= 0.0f) return false;
      box = symmetric(glm::vec3(node.extra.y, node.extra.z, node.extra.w));
      return true;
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

namespace {

// The box of `box` (in the record's object space) in the space its objectFromWorld maps from.
Bounds toWorld(const GpuNode& node, Box box) {
  for (int i = 0; i < 3; ++i)
    if (std::isinf(box.lo[i]) || std::isinf(box.hi[i])) return Bounds::everything();
  if (box.lo.x > box.hi.x || box.lo.y > box.hi.y || box.lo.z > box.hi.z) return {box.lo, box.hi};
  // worldFromObject: the inverse of the stored 3x4 objectFromWorld rows. The box's centre
  // maps to the centre, its half-size through |M| (the 8 corners' hull, Arvo 1990).
  glm::mat3 linear;
  glm::vec3 origin;
  worldFromObject(node, linear, origin);
  glm::mat3 absolute;
  for (int c = 0; c < 3; ++c) absolute[c] = glm::abs(linear[c]);
  const glm::vec3 middle = 0.5f * (box.lo + box.hi);
  const glm::vec3 centre = (linear[0] * middle.x + linear[1] * middle.y) + (linear[2] * middle.z + origin);
  const glm::vec3 half = absolute * (0.5f * (box.hi - box.lo));
  Bounds out{centre - half, centre + half};
  // NOTE: padded for the rounding of the inverse and of the box's transform.
  const float pad = 1e-5f * (glm::length(out.hi - out.lo) + glm::length(out.hi + out.lo)) + 1e-6f;
  out.lo -= pad;
  out.hi += pad;
  return out;
}

Bounds hull(Bounds a, Bounds b) { return {glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)}; }

// The box of a domain record's result in its own frame, from its child's box there: every
// point whose warped image lies in the child's box.
Box domainBox(const GpuNode& node, Bounds child, float& lipschitz) {
  const glm::vec3 a(node.p0), b(node.p1);
  lipschitz = 1.0f;
  Box box{child.lo, child.hi};
  if (child.infinite() && node.header.z != kDomainSymmetry && node.header.z != kDomainRepeat) {
    // Unbounded: the twist and bend bounds grow without limit too; displacement's is 1 + L.
    if (node.header.z == kDomainTwist || node.header.z == kDomainBend)
      lipschitz = node.p0.x == 0.0f ? 1.0f : kInfinity;
    if (node.header.z == kDomainDisplace) lipschitz = 1.0f + a.x;
    return {glm::vec3(-kInfinity), glm::vec3(kInfinity)};
  }
  switch (node.header.z) {
    case kDomainElongate: return {child.lo - a, child.hi + a};  // p = q + clamp(p, -h, h)
    case kDomainRepeat:
      for (int i = 0; i < 3; ++i) {
        if (b[i] >= kGpuUnlimited) box.lo[i] = -kInfinity, box.hi[i] = kInfinity;
        else box.lo[i] -= b[i] * a[i], box.hi[i] += b[i] * a[i];
      }
      return box;
    case kDomainMirror: {  // the child's box and its mirror image
      const glm::vec3 n = a;
      for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 q((corner & 1) ? child.hi.x : child.lo.x, (corner & 2) ? child.hi.y : child.lo.y,
                          (corner & 4) ? child.hi.z : child.lo.z);
        const glm::vec3 m = q - 2.0f * (glm::dot(q, n) - node.p0.w) * n;
        box.lo = glm::min(box.lo, m);
        box.hi = glm::max(box.hi, m);
      }
      return box;
    }
    case kDomainSymmetry:
      for (int i = 0; i < 3; ++i) {
        if (a[i] == 0.0f) continue;
        const float m = std::max(std::abs(child.lo[i]), std::abs(child.hi[i]));
        box.lo[i] = -m, box.hi[i] = m;
      }
      return box;
    case kDomainTwist:
    case kDomainBend: {  // a rotation about the axis (y for twist, z for bend) per point
      const int u = 0, v = node.header.z == kDomainTwist ? 2 : 1, w = node.header.z == kDomainTwist ? 1 : 2;
      const float ru = std::max(std::abs(child.lo[u]), std::abs(child.hi[u]));
      const float rv = std::max(std::abs(child.lo[v]), std::abs(child.hi[v]));
      const float r = std::sqrt(ru * ru + rv * rv);
      box.lo[u] = box.lo[v] = -r;
      box.hi[u] = box.hi[v] = r;
      box.lo[w] = child.lo[w];
      box.hi[w] = child.hi[w];
      lipschitz = 1.0f + std::abs(a.x) * r;
      return box;
    }
    default:  // displace: the surface moves by at most maxAmount
      lipschitz = 1.0f + a.x;
      return {child.lo - a.y, child.hi + a.y};
  }
}

}  // namespace

void BoundsWalker::push(Bounds bounds, float lipschitz, Slack slack) {
  stack_.push_back({bounds, lipschitz, slack});
}

namespace {

// The Slack rules (each from the operator's formula and the box add() gives its value):
// - an exact primitive (0, 1); an ellipsoid, in its frame, (r_max - r_min, r_max / r_min)
//   (Quilez's k0 (k0 - 1) / k1 is at least c |box distance| - r_min (1 - c), c = r_min /
//   r_max: k1 <= k0 / r_min, k0 >= |p| / r_max) or (r_max, 1) (its ball's |p| - r_max, and
//   |p| is at least the distance to the box, which holds the centre), the one that grows a
//   box less; the Mandelbulb and a custom function unknown (their values are estimates, not
//   bounds);
// - union, morph: the larger slack and stretch (f >= min(a, b), the box their hull); a
//   subtraction its first operand's (f >= a, its box);
// - a smooth union lowers the minimum by up to k / 4 (the polynomial smooth min), a chamfer
//   union by r / sqrt(2) and a round union by (sqrt(2) - 1) r (where min >= 0), onion and
//   round by their thickness or radius, a displacement by its amount A: each grows its box by
//   about as much (k / 4, r / 2, r / 2, the thickness, A), outside which the distance to the
//   operands' box is that much more, so only m c - g of it adds to the slack (grownBy;
//   nothing where m = 1);
// - an intersection (hard, smooth, chamfer, round: each at least max(a, b)) multiplies both by
//   sqrt(3): its box is the intersection of its operands' boxes, and on each axis the distance
//   to it is at most the larger of the distances to theirs, so dist <= sqrt(3) max(dist_a,
//   dist_b); once for a nest of hard and smooth intersections (Slack::nest);
// - chamfer and round blends are divided by their Lipschitz bound sqrt(2) (the walk's safe
//   step): they stretch by sqrt(2) too;
// - elongation, repetition, mirrors and symmetry keep their child's (the warped point is no
//   nearer the child's box than the point is to the domain's); twist and bend take (0, 1),
//   whatever their child (their value is at least the distance to the capped cylinder holding
//   the child, inside their box: warpedDistance); a displacement with Lipschitz bound L
//   stretches by 1 + L; a domain's end scales the slack by its scale.
// NOTE: constants padded up, so that rounding never takes a bound above the distance.
constexpr float kSqrt2 = 1.4142137f, kSqrt3 = 1.7320509f;

// A record that lowers its operands' minimum by up to c r (mc: m c) and grows their box by g r.
float grownBy(float mc, float g) { return std::max(mc * (1.0f + 1e-6f) - g * (1.0f - 1e-6f), 0.0f); }

Slack checked(Slack s) { return std::isfinite(s.slack) && std::isfinite(s.stretch) ? s : Slack::unknown(); }

Slack primitiveSlack(const GpuNode& n) {
  const std::uint32_t op = n.header.x;
  if (op == kOpMandelbulb || op == kOpCustom) return Slack::unknown();
  if (op != kOpEllipsoid) return {};
  const float rMin = std::min({n.p0.x, n.p0.y, n.p0.z}), rMax = std::max({n.p0.x, n.p0.y, n.p0.z});
  if (!(rMin > 0.0f)) return Slack::unknown();
  // Of its two bounds the one that grows a box less by g = r_max / 4: m g + s, the ball's
  // (r_max, 1) for a flat ellipsoid (r_min below about 0.39 r_max), else Quilez's.
  const float m = rMax / rMin;
  if (rMin < (m - 1.0f) * 0.25f * rMax) return {rMax * std::abs(n.extra.x) * (1.0f + 1e-5f) + 1e-6f, 1.0f};
  return {(rMax - rMin) * std::abs(n.extra.x) * (1.0f + 1e-5f) + 1e-6f, m * (1.0f + 1e-5f)};
}

Slack domainSlack(const GpuNode& n, Slack s) {
  if (n.header.z == kDomainTwist || n.header.z == kDomainBend) s = {};
  if (n.header.z == kDomainDisplace) s = {s.slack + grownBy(s.stretch, 1.0f) * n.p0.y, s.stretch * (1.0f + n.p0.x)};
  return checked({s.slack * std::abs(n.extra.x) * (1.0f + 1e-5f), s.stretch * (1.0f + 1e-6f)});
}

Slack combinedSlack(std::uint32_t op, float radius, const Slack& a, const Slack& b) {
  const float s = std::max(a.slack, b.slack), m = std::max(a.stretch, b.stretch);
  const float r = std::abs(radius);
  // The operands of a nest of intersections.
  const float ns = std::max(a.nest ? a.nestSlack : a.slack, b.nest ? b.nestSlack : b.slack);
  const float nm = std::max(a.nest ? a.nestStretch : a.stretch, b.nest ? b.nestStretch : b.stretch);
  switch (op) {
    case kOpUnion:
    case kOpMorph: return {s, m};
    case kOpSubtraction:
    case kOpSmoothSubtraction: return a;  // a nest stays one
    case kOpChamferSubtraction:
    case kOpRoundSubtraction: return {a.slack, a.stretch * kSqrt2};
    case kOpSmoothUnion: return {s + grownBy(m * 0.25f, 0.25f) * r, m};
    case kOpChamferUnion: return {s + grownBy(m * 0.70710678f, 0.5f) * r, m * kSqrt2};
    case kOpRoundUnion: return {s + grownBy(m * 0.41421356f, 0.5f) * r, m * kSqrt2};
    case kOpIntersection:
    case kOpSmoothIntersection: return {ns * kSqrt3, nm * kSqrt3, ns, nm, true};
    case kOpChamferIntersection:
    case kOpRoundIntersection: return {ns * kSqrt3, nm * kSqrt3 * kSqrt2};
    default: return Slack::unknown();
  }
}

}  // namespace

bool BoundsWalker::add(const GpuNode& node) {
  auto grown = [](Bounds b, float amount) {
    b.lo -= amount;
    b.hi += amount;
    return b;
  };
  const std::uint32_t op = node.header.x;
  if (op < kOpUnion) {
    Box box;
    // A custom function's declared bound travels in header.w (the shader divides by it).
    push(objectBox(node, box) ? toWorld(node, box) : Bounds::everything(),
         op == kOpCustom ? glm::uintBitsToFloat(node.header.w) : 1.0f, primitiveSlack(node));
    return true;
  }
  if (op == kOpDomainBegin || op == kOpGuard) return false;  // the subtree's not known yet
  if (op == kOpDomainEnd) {
    if (stack_.empty()) return false;
    float own = 1.0f;
    Entry& e = stack_.back();
    const Box box = domainBox(node, e.bounds, own);
    e.bounds = toWorld(node, box);
    e.lipschitz *= own;
    e.slack = domainSlack(node, e.slack);
    return true;
  }
  if (op == kOpOnion || op == kOpRound) {
    if (stack_.empty()) return false;
    Entry& e = stack_.back();
    e.bounds = grown(e.bounds, node.p0.x);  // onion, round: d <= r + thickness
    e.slack = checked({e.slack.slack + grownBy(e.slack.stretch, 1.0f) * std::abs(node.p0.x), e.slack.stretch});
    return true;
  }
  if (stack_.size() < 2) return false;
  const Entry second = stack_.back();
  const Bounds& b = second.bounds;
  stack_.pop_back();
  Entry& first = stack_.back();
  first.slack = checked(combinedSlack(op, node.p0.x, first.slack, second.slack));
  Bounds& a = first.bounds;
  first.lipschitz = std::max(first.lipschitz, second.lipschitz);
  // Chamfer and round blends: |grad| <= sqrt(2) where both children's gradients align.
  if (op >= kOpChamferUnion) first.lipschitz *= 1.41421356f;
  switch (op) {
    case kOpIntersection:
    case kOpSmoothIntersection:  // smooth max >= max
    case kOpChamferIntersection:  // chamfer and round max >= max too
    case kOpRoundIntersection:
      a = {glm::max(a.lo, b.lo), glm::min(a.hi, b.hi)};
      break;
    case kOpSubtraction:
    case kOpSmoothSubtraction:  // max(a, -b) >= a, smoothly too
    case kOpChamferSubtraction:
    case kOpRoundSubtraction: break;
    case kOpSmoothUnion:  // where smin <= r, some child is <= r + k/4
      a = grown(hull(a, b), 0.25f * node.p0.x);
      break;
    // Where raw (a + b - r) / sqrt(2) <= 0, or r - |u| <= 0, min(a, b) <= r / 2.
    // NOTE: the node's value is raw / sqrt(2), so a parent that grows this box by s (round,
    // onion) should grow it by sqrt(2) s: such a box is an estimate, as the ellipsoid's.
    case kOpChamferUnion:
    case kOpRoundUnion:
      a = grown(hull(a, b), 0.5f * node.p0.x);
      break;
    default: a = hull(a, b); break;  // union, morph
  }
  return true;
}

namespace {

struct Walk {
  std::vector<Bounds> bounds;
  std::vector<float> lipschitz;
};

// One pass over the records for both nodeBounds and lipschitzBounds.
Walk walk(const GpuScene& gpu) {
  Walk out;
  out.bounds.reserve(gpu.nodes.size());
  out.lipschitz.reserve(gpu.nodes.size());
  BoundsWalker walker;
  for (const GpuNode& node : gpu.nodes) {
    const bool known = walker.add(node);
    if (!known && node.header.x != kOpDomainBegin && node.header.x != kOpGuard) break;  // malformed
    out.bounds.push_back(known ? walker.top() : Bounds::everything());
    out.lipschitz.push_back(known ? walker.topLipschitz() : 1.0f);
  }
  return out;
}

}  // namespace

Bounds primitiveBounds(const GpuNode& node) {
  Box box;
  if (!objectBox(node, box)) return Bounds::everything();
  return toWorld(node, box);
}

void worldFromObject(const GpuNode& node, glm::mat3& linear, glm::vec3& origin) {
  // (glm::affineInverse's arithmetic on the 3x3 part alone.)
  glm::mat3 objectFromWorld;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) objectFromWorld[c][r] = node.objectFromWorld[r][c];
  const glm::vec3 translation(node.objectFromWorld[0].w, node.objectFromWorld[1].w, node.objectFromWorld[2].w);
  linear = glm::inverse(objectFromWorld);
  origin = -(linear * translation);
}

float objectRadius(const GpuNode& node) {
  if (node.header.x == kOpMandelbulb || node.header.x == kOpCustom) return 0.0f;
  if (node.header.x == kOpEllipsoid) {  // its value is at least its ball's, |q| - r_max
    const float rMax = std::max({node.p0.x, node.p0.y, node.p0.z});
    return std::isfinite(rMax) && rMax > 0.0f ? rMax * (1.0f + 1e-5f) + 1e-6f : 0.0f;
  }
  Box box;
  if (!objectBox(node, box)) return 0.0f;
  const glm::vec3 corner = glm::max(glm::abs(box.lo), glm::abs(box.hi));
  const float radius = glm::length(corner);
  if (!std::isfinite(radius)) return 0.0f;
  // NOTE: padded like toWorld's boxes, so that a point's bound never rounds above its distance.
  return radius * (1.0f + 1e-5f) + 1e-6f;
}

std::vector<Bounds> nodeBounds(const GpuScene& gpu) { return walk(gpu).bounds; }

std::vector<float> lipschitzBounds(const GpuScene& gpu) { return walk(gpu).lipschitz; }

}  // namespace raymarch::sdf
