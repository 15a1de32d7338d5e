// Exact distance functions of the primitives, in C++: the same formulas, line for line, as
// shaders/sdf.lib.glsl, so that the CPU evaluator agrees with the shader.
//
//   float d = raymarch::sdf::sdBox(p, glm::vec3(1.0f));        // p in object space
//   float e = raymarch::sdf::sdCappedCone(p, 1.0f, 0.5f, 0.2f);
//
// Formulas after Inigo Quilez's catalogue of distance functions. Each takes the point in
// the primitive's object space and the parameters packed by render::flattenScene.
// NOTE: keep each function in step with its GLSL twin; tests/sdf_test.cpp compares them.
#pragma once

#include <glm/glm.hpp>

namespace raymarch::sdf {

inline float dot2(glm::vec2 v) { return glm::dot(v, v); }
inline float dot2(glm::vec3 v) { return glm::dot(v, v); }
// GLSL's sign(): -1, 0 or 1.
inline float signOf(float x) { return x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f); }

inline float sdSphere(glm::vec3 p, float r) { return glm::length(p) - r; }

inline float sdBox(glm::vec3 p, glm::vec3 halfSize) {
  glm::vec3 q = glm::abs(p) - halfSize;
  return glm::length(glm::max(q, 0.0f)) + glm::min(glm::max(q.x, glm::max(q.y, q.z)), 0.0f);
}

inline float sdPlane(glm::vec3 p, glm::vec3 n, float offset) { return glm::dot(p, n) - offset; }

inline float sdTorus(glm::vec3 p, glm::vec2 radii) {
  glm::vec2 q = glm::vec2(glm::length(glm::vec2(p.x, p.z)) - radii.x, p.y);
  return glm::length(q) - radii.y;
}

inline float sdCapsule(glm::vec3 p, glm::vec3 a, glm::vec3 b, float r) {
  glm::vec3 pa = p - a, ba = b - a;
  float h = glm::clamp(glm::dot(pa, ba) / glm::dot(ba, ba), 0.0f, 1.0f);
  return glm::length(pa - ba * h) - r;
}

// halfSize is the outer box; r <= min(halfSize) rounds its edges.
inline float sdRoundedBox(glm::vec3 p, glm::vec3 halfSize, float r) {
  glm::vec3 q = glm::abs(p) - halfSize + r;
  return glm::length(glm::max(q, 0.0f)) + glm::min(glm::max(q.x, glm::max(q.y, q.z)), 0.0f) - r;
}

// Bars of thickness 2e along the edges of the box halfSize.
inline float sdBoxFrame(glm::vec3 p, glm::vec3 halfSize, float e) {
  p = glm::abs(p) - halfSize;
  glm::vec3 q = glm::abs(p + e) - e;
  float a = glm::length(glm::max(glm::vec3(p.x, q.y, q.z), 0.0f)) +
            glm::min(glm::max(p.x, glm::max(q.y, q.z)), 0.0f);
  float b = glm::length(glm::max(glm::vec3(q.x, p.y, q.z), 0.0f)) +
            glm::min(glm::max(q.x, glm::max(p.y, q.z)), 0.0f);
  float c = glm::length(glm::max(glm::vec3(q.x, q.y, p.z), 0.0f)) +
            glm::min(glm::max(q.x, glm::max(q.y, p.z)), 0.0f);
  return glm::min(glm::min(a, b), c);
}

// An arc of the torus in the xy plane, sc = (sin, cos) of its half-angle from +y.
inline float sdCappedTorus(glm::vec3 p, glm::vec2 sc, float ra, float rb) {
  p.x = glm::abs(p.x);
  glm::vec2 pxy(p.x, p.y);
  float k = (sc.y * p.x > sc.x * p.y) ? glm::dot(pxy, sc) : glm::length(pxy);
  return glm::sqrt(glm::max(glm::dot(p, p) + ra * ra - 2.0f * ra * k, 0.0f)) - rb;
}

inline float sdLink(glm::vec3 p, float le, float r1, float r2) {
  glm::vec3 q = glm::vec3(p.x, glm::max(glm::abs(p.y) - le, 0.0f), p.z);
  return glm::length(glm::vec2(glm::length(glm::vec2(q.x, q.y)) - r1, q.z)) - r2;
}

inline float sdCylinder(glm::vec3 p, float r) { return glm::length(glm::vec2(p.x, p.z)) - r; }

inline float sdCappedCylinder(glm::vec3 p, float h, float r) {
  glm::vec2 d = glm::abs(glm::vec2(glm::length(glm::vec2(p.x, p.z)), p.y)) - glm::vec2(r, h);
  return glm::min(glm::max(d.x, d.y), 0.0f) + glm::length(glm::max(d, 0.0f));
}

// Outer radius r and half-height h; rb <= min(r, h) rounds the rims.
inline float sdRoundedCylinder(glm::vec3 p, float r, float rb, float h) {
  glm::vec2 d = glm::vec2(glm::length(glm::vec2(p.x, p.z)) - r + rb, glm::abs(p.y) - h + rb);
  return glm::min(glm::max(d.x, d.y), 0.0f) + glm::length(glm::max(d, 0.0f)) - rb;
}

// Half-height h, radius r1 at y = -h and r2 at y = +h.
inline float sdCappedCone(glm::vec3 p, float h, float r1, float r2) {
  glm::vec2 q = glm::vec2(glm::length(glm::vec2(p.x, p.z)), p.y);
  glm::vec2 k1 = glm::vec2(r2, h);
  glm::vec2 k2 = glm::vec2(r2 - r1, 2.0f * h);
  glm::vec2 ca = glm::vec2(q.x - glm::min(q.x, (q.y < 0.0f) ? r1 : r2), glm::abs(q.y) - h);
  glm::vec2 cb = q - k1 + k2 * glm::clamp(glm::dot(k1 - q, k2) / dot2(k2), 0.0f, 1.0f);
  float s = (cb.x < 0.0f && ca.y < 0.0f) ? -1.0f : 1.0f;
  return s * glm::sqrt(glm::min(dot2(ca), dot2(cb)));
}

// Spheres of radius r1 at the origin and r2 at (0, h, 0), and the cone tangent to both.
inline float sdRoundCone(glm::vec3 p, float r1, float r2, float h) {
  // NOTE: clamped so that a sphere inside the other gives the larger sphere, not NaN.
  float b = glm::clamp((r1 - r2) / h, -1.0f, 1.0f);
  float a = glm::sqrt(1.0f - b * b);
  glm::vec2 q = glm::vec2(glm::length(glm::vec2(p.x, p.z)), p.y);
  float k = glm::dot(q, glm::vec2(-b, a));
  if (k < 0.0f) return glm::length(q) - r1;
  if (k > a * h) return glm::length(q - glm::vec2(0.0f, h)) - r2;
  return glm::dot(q, glm::vec2(a, b)) - r1;
}

// NOTE: a bound, not exact: the larger of Quilez's k0 (k0 - 1) / k1, close to the distance
// near the surface but far below it away from a flat ellipsoid's axes, and the distance to
// the ball of radius r_max that holds the ellipsoid (shaders/sdf.lib.glsl's, the same
// operations).
inline float sdEllipsoid(glm::vec3 p, glm::vec3 r) {
  float k0 = glm::length(p / r);
  float k1 = glm::length(p / (r * r));
  if (k1 == 0.0f) return -glm::min(r.x, glm::min(r.y, r.z));
  return glm::max(k0 * (k0 - 1.0f) / k1, glm::length(p) - glm::max(r.x, glm::max(r.y, r.z)));
}

inline float sdOctahedron(glm::vec3 p, float s) {
  p = glm::abs(p);
  float m = p.x + p.y + p.z - s;
  glm::vec3 q;
  if (3.0f * p.x < m) q = p;
  else if (3.0f * p.y < m) q = glm::vec3(p.y, p.z, p.x);
  else if (3.0f * p.z < m) q = glm::vec3(p.z, p.x, p.y);
  else return m * 0.57735027f;
  float k = glm::clamp(0.5f * (q.z - q.y + s), 0.0f, s);
  return glm::length(glm::vec3(q.x, q.y - s + k, q.z - k));
}

// Base: the unit square in y = 0 centred on the origin; apex at (0, h, 0).
// NOTE: below the base the catalogue's formula gives the distance to a face, not to the
// base; every face leans inwards, so there the nearest point is on the base square.
inline float sdPyramid(glm::vec3 p, float h) {
  if (p.y < 0.0f)
    return glm::length(glm::vec3(glm::max(glm::abs(p.x) - 0.5f, 0.0f), p.y,
                                 glm::max(glm::abs(p.z) - 0.5f, 0.0f)));
  float m2 = h * h + 0.25f;
  p.x = glm::abs(p.x);
  p.z = glm::abs(p.z);
  if (p.z > p.x) {
    float swap = p.x;
    p.x = p.z;
    p.z = swap;
  }
  p.x -= 0.5f;
  p.z -= 0.5f;
  glm::vec3 q = glm::vec3(p.z, h * p.y - 0.5f * p.x, h * p.x + 0.5f * p.y);
  float s = glm::max(-q.x, 0.0f);
  float t = glm::clamp((q.y - 0.5f * p.z) / (m2 + 0.25f), 0.0f, 1.0f);
  float a = m2 * (q.x + s) * (q.x + s) + q.y * q.y;
  float b = m2 * (q.x + 0.5f * t) * (q.x + 0.5f * t) + (q.y - m2 * t) * (q.y - m2 * t);
  float d2 = glm::min(q.y, -q.x * m2 - q.y * 0.5f) > 0.0f ? 0.0f : glm::min(a, b);
  const float d = glm::sqrt((d2 + q.z * q.z) / m2) * signOf(glm::max(q.z, -p.y));
  // NOTE: inside, the catalogue's formula measures to the faces only; the base may be nearer.
  return d < 0.0f ? glm::max(d, -p.y) : d;
}

// An equilateral triangle in the xy plane (apex up, inradius h.x / 2, centred on its
// incentre) extruded +-h.y along z: the exact 2D triangle distance, extruded exactly.
inline float sdTriangularPrism(glm::vec3 p, glm::vec2 h) {
  const float k = 1.7320508f;  // sqrt(3)
  const float r = h.x * 0.8660254f;  // half the side
  glm::vec2 q = glm::vec2(glm::abs(p.x) - r, p.y + r / k);
  if (q.x + k * q.y > 0.0f) q = glm::vec2(q.x - k * q.y, -k * q.x - q.y) / 2.0f;
  q.x -= glm::clamp(q.x, -2.0f * r, 0.0f);
  float d2 = -glm::length(q) * signOf(q.y);
  glm::vec2 d = glm::vec2(d2, glm::abs(p.z) - h.y);
  return glm::min(glm::max(d.x, d.y), 0.0f) + glm::length(glm::max(d, 0.0f));
}

// A regular hexagon in the xy plane (apothem h.x, flat sides at y = +-h.x) extruded +-h.y
// along z.
inline float sdHexagonalPrism(glm::vec3 p, glm::vec2 h) {
  const glm::vec3 k = glm::vec3(-0.8660254f, 0.5f, 0.57735f);
  p = glm::abs(p);
  glm::vec2 pxy = glm::vec2(p.x, p.y);
  pxy -= 2.0f * glm::min(glm::dot(glm::vec2(k.x, k.y), pxy), 0.0f) * glm::vec2(k.x, k.y);
  glm::vec2 d = glm::vec2(
      glm::length(pxy - glm::vec2(glm::clamp(pxy.x, -k.z * h.x, k.z * h.x), h.x)) *
          signOf(pxy.y - h.x),
      p.z - h.y);
  return glm::min(glm::max(d.x, d.y), 0.0f) + glm::length(glm::max(d, 0.0f));
}

// Unsigned distance to the triangle abc (not degenerate).
inline float udTriangle(glm::vec3 p, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  glm::vec3 ba = b - a, pa = p - a;
  glm::vec3 cb = c - b, pb = p - b;
  glm::vec3 ac = a - c, pc = p - c;
  glm::vec3 nor = glm::cross(ba, ac);
  bool outside = signOf(glm::dot(glm::cross(ba, nor), pa)) +
                     signOf(glm::dot(glm::cross(cb, nor), pb)) +
                     signOf(glm::dot(glm::cross(ac, nor), pc)) <
                 2.0f;
  if (outside)
    return glm::sqrt(glm::min(
        glm::min(dot2(ba * glm::clamp(glm::dot(ba, pa) / dot2(ba), 0.0f, 1.0f) - pa),
                 dot2(cb * glm::clamp(glm::dot(cb, pb) / dot2(cb), 0.0f, 1.0f) - pb)),
        dot2(ac * glm::clamp(glm::dot(ac, pc) / dot2(ac), 0.0f, 1.0f) - pc)));
  return glm::sqrt(glm::dot(nor, pa) * glm::dot(nor, pa) / dot2(nor));
}

// Unsigned distance to the quad abcd (exact for a planar convex quad).
inline float udQuad(glm::vec3 p, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
  glm::vec3 ba = b - a, pa = p - a;
  glm::vec3 cb = c - b, pb = p - b;
  glm::vec3 dc = d - c, pc = p - c;
  glm::vec3 ad = a - d, pd = p - d;
  glm::vec3 nor = glm::cross(ba, ad);
  bool outside = signOf(glm::dot(glm::cross(ba, nor), pa)) +
                     signOf(glm::dot(glm::cross(cb, nor), pb)) +
                     signOf(glm::dot(glm::cross(dc, nor), pc)) +
                     signOf(glm::dot(glm::cross(ad, nor), pd)) <
                 3.0f;
  if (outside)
    return glm::sqrt(glm::min(
        glm::min(glm::min(dot2(ba * glm::clamp(glm::dot(ba, pa) / dot2(ba), 0.0f, 1.0f) - pa),
                          dot2(cb * glm::clamp(glm::dot(cb, pb) / dot2(cb), 0.0f, 1.0f) - pb)),
                 dot2(dc * glm::clamp(glm::dot(dc, pc) / dot2(dc), 0.0f, 1.0f) - pc)),
        dot2(ad * glm::clamp(glm::dot(ad, pd) / dot2(ad), 0.0f, 1.0f) - pd)));
  return glm::sqrt(glm::dot(nor, pa) * glm::dot(nor, pa) / dot2(nor));
}

// The Mandelbulb of the given power: the distance estimator 0.5 log(r) r / |dz| of the
// escape-time iteration z -> z^power + p in spherical coordinates (bailout 2). Not exact:
// a bound near the set. Beyond radius 2.5 it gives |p| - 2, which is exact enough there
// (for power >= 2 every point with |p| > 2 escapes).
inline float sdMandelbulb(glm::vec3 p, float power, float iterations) {
  const float r0 = glm::length(p);
  if (r0 > 2.5f) return r0 - 2.0f;
  glm::vec3 z = p;
  float dr = 1.0f;
  float r = r0;
  for (int i = 0; i < static_cast<int>(iterations); ++i) {
    r = glm::length(z);
    if (r > 2.0f) break;
    const float theta = std::acos(glm::clamp(z.z / std::max(r, 1e-20f), -1.0f, 1.0f)) * power;
    const float phi = std::atan2(z.y, z.x) * power;
    const float rp = std::pow(r, power - 1.0f);
    dr = rp * power * dr + 1.0f;
    const float zr = rp * r;
    z = zr * glm::vec3(std::sin(theta) * std::cos(phi), std::sin(phi) * std::sin(theta),
                       std::cos(theta)) + p;
  }
  r = glm::length(z);
  return 0.5f * std::log(std::max(r, 1e-20f)) * r / dr;
}

// ---- domain operators: the point a child is evaluated at (see render::DomainKind) ----

inline glm::vec3 warpElongate(glm::vec3 p, glm::vec3 h) { return p - glm::clamp(p, -h, h); }

// GLSL round() may round halves either way; both the shader and this use floor(x + 0.5).
inline glm::vec3 warpRepeat(glm::vec3 p, glm::vec3 period, glm::vec3 limit) {
  return p - period * glm::clamp(glm::floor(p / period + 0.5f), -limit, limit);
}

inline glm::vec3 warpMirror(glm::vec3 p, glm::vec3 n, float offset) {
  return p - 2.0f * std::min(glm::dot(p, n) - offset, 0.0f) * n;
}

inline glm::vec3 warpSymmetry(glm::vec3 p, glm::vec3 mask) {
  return glm::mix(p, glm::abs(p), mask);
}

// Rotates the xz plane by rate * y.
inline glm::vec3 warpTwist(glm::vec3 p, float rate) {
  const float c = std::cos(rate * p.y), s = std::sin(rate * p.y);
  return {c * p.x - s * p.z, p.y, s * p.x + c * p.z};
}

// Rotates the xy plane by rate * x.
inline glm::vec3 warpBend(glm::vec3 p, float rate) {
  const float c = std::cos(rate * p.x), s = std::sin(rate * p.x);
  return {c * p.x - s * p.y, s * p.x + c * p.y, p.z};
}

// Twist and bend stretch space by at most 1 + |rate| * r at distance r from their axis
// (the norm of the warp's Jacobian). With g the child's distance at the warped point and r
// the point's distance from the axis, every point within D of p has a Jacobian bound of
// 1 + k (r + D), so the surface is at least D away where (1 + k (r + D)) D = |g|: the
// positive root, in a form that stays accurate for k -> 0.
inline float lipschitzSafeDistance(float g, float rate, float r) {
  const float k = std::abs(rate);
  const float a = 1.0f + k * r;
  const float magnitude = 2.0f * std::abs(g) / (a + std::sqrt(a * a + 4.0f * k * std::abs(g)));
  return g < 0.0f ? -magnitude : magnitude;
}

// Twist and bend: the larger of two safe steps, the Lipschitz-corrected distance and the
// distance to the cylinder that holds the child (radius, axial range; axis coordinates:
// `radial` the point's distance from the axis, `axial` its position along it).
inline float warpedDistance(float g, float rate, float radial, float axial, glm::vec3 extent) {
  const float corrected = lipschitzSafeDistance(g, rate, radial);
  const glm::vec2 d(radial - extent.x, std::max(extent.y - axial, axial - extent.z));
  const float outside = glm::length(glm::max(d, 0.0f)) + std::min(std::max(d.x, d.y), 0.0f);
  return std::max(corrected, outside);
}

}  // namespace raymarch::sdf
