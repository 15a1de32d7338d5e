// raymarch SDF library: the scene's node records and its distance, shared by
// raymarch.comp.glsl and evaluate.comp.glsl (each includes it; the C++ side pastes it in,
// see gpu::expandIncludes). No #version: it is never compiled on its own.
//
// nodes[] is the scene tree in postfix order. Primitives push (distance, material and
// record index) on a small stack; operators pop their children and push the result.
// The C++ twin of everything here is src/sdf/ (evaluate.cpp, primitives.h): keep in step.

#define MAX_STACK 16
#define MAX_DOMAINS 8

// The distance stack lives in shared memory where the including shader defines
// SDF_SHARED_STACK as its work group's invocation count (render::Renderer does, unless
// RAYMARCH_SCENE_STACK=local): entry k of invocation j at k * SDF_SHARED_STACK + j, so a
// warp's pushes fall on consecutive banks. Otherwise it is a per-invocation array indexed at
// run time, which NVIDIA puts in local memory (through the L1 and L2 caches at every push
// and pop; see docs/performance.md).
#ifdef SDF_SHARED_STACK
shared float sdfStackD[MAX_STACK * SDF_SHARED_STACK];
shared uint sdfStackM[MAX_STACK * SDF_SHARED_STACK];
#define STACK_D(k) sdfStackD[(k) * SDF_SHARED_STACK + int(gl_LocalInvocationIndex)]
#define STACK_M(k) sdfStackM[(k) * SDF_SHARED_STACK + int(gl_LocalInvocationIndex)]
#else
#define STACK_D(k) stackD[k]
#define STACK_M(k) stackM[k]
#endif
#define NO_MATERIAL 0xffffffffu
// A stack entry packs the material index (low 16 bits; flattenScene enforces the limit) with
// the node record index of the primitive that gave the distance (high 16 bits).
#define MATERIAL_MASK 0xffffu
#define OBJECT_SHIFT 16u

// Node opcodes: keep in sync with src/render/gpu_scene.h.
const uint OP_SPHERE = 0u;
const uint OP_BOX = 1u;
const uint OP_PLANE = 2u;
const uint OP_TORUS = 3u;
const uint OP_CAPSULE = 4u;
const uint OP_ROUNDED_BOX = 5u;
const uint OP_BOX_FRAME = 6u;
const uint OP_CAPPED_TORUS = 7u;
const uint OP_LINK = 8u;
const uint OP_CYLINDER = 9u;
const uint OP_CAPPED_CYLINDER = 10u;
const uint OP_ROUNDED_CYLINDER = 11u;
const uint OP_CAPPED_CONE = 12u;
const uint OP_ROUND_CONE = 13u;
const uint OP_ELLIPSOID = 14u;
const uint OP_OCTAHEDRON = 15u;
const uint OP_PYRAMID = 16u;
const uint OP_TRIANGULAR_PRISM = 17u;
const uint OP_HEXAGONAL_PRISM = 18u;
const uint OP_TRIANGLE = 19u;
const uint OP_QUAD = 20u;
const uint OP_MANDELBULB = 21u;
const uint OP_CUSTOM = 22u;  // header.z: the scene's function index (sceneCustom)
const uint OP_UNION = 100u;
const uint OP_MORPH = 101u;
const uint OP_INTERSECTION = 102u;
const uint OP_SUBTRACTION = 103u;
const uint OP_SMOOTH_UNION = 104u;
const uint OP_SMOOTH_INTERSECTION = 105u;
const uint OP_SMOOTH_SUBTRACTION = 106u;
// Unary operators from here on: they change the top of the stack in place.
const uint OP_ONION = 107u;
const uint OP_ROUND = 108u;
// Domain operators: a begin record moves the point into the node's frame and warps it, the
// end record finishes the child's distance there and restores the point.
const uint OP_DOMAIN_BEGIN = 110u;
const uint OP_DOMAIN_END = 111u;
// Chamfer and round blends: binary, p0.x the radius.
const uint OP_CHAMFER_UNION = 112u;
const uint OP_CHAMFER_INTERSECTION = 113u;
const uint OP_CHAMFER_SUBTRACTION = 114u;
const uint OP_ROUND_UNION = 115u;
const uint OP_ROUND_INTERSECTION = 116u;
const uint OP_ROUND_SUBTRACTION = 117u;
// A guard before a subtree (render::kOpGuard): p0.xyz/p1.xyz its box (p0.w < 0: disabled),
// p1.w a margin, header.z the record just past the subtree, header.w GUARD_CULLABLE where
// the subtree reaches the root through unions alone (in the world frame).
const uint OP_GUARD = 120u;
const uint GUARD_CULLABLE = 1u;

// Per-tile culling (raymarch.comp.glsl's cone pre-pass): for each tile a slot of TILE_SLOT
// words, the count, the pre-pass's scene evaluations, then the record indices, ascending, of
// the cullable guards whose boxes no camera ray of the tile can meet. While gCullCount > 0
// the walk drops those subtrees (a union without them is the same surface along those
// rays), reading the list from gCullBase with a cursor, since the walk only moves forward.
const int CULL_CAPACITY = 96;
const int TILE_SLOT = CULL_CAPACITY + 2;
const float CULLED_DISTANCE = 1.0e30;
// The compiled walk's source skip: the convex member (its first record) that the walk leaves
// out, CULLED_DISTANCE, where a reflection from it marches (render::convexMembers);
// WALK_NO_MEMBER: none.
const uint WALK_NO_MEMBER = 0xffffffffu;
uint gSkipMember = WALK_NO_MEMBER;
layout(std430, binding = 7) buffer TileCulls { uint tileCulls[]; };
int gCullCount = 0;
uint gCullBase = 0u;

// Guards skip a subtree only where the point is farther than this from its box (soft shadow
// rays raise it to res t/k, res the penumbra estimate so far: a box distance there cannot lower it).
float gGuardMinimum = 0.0;
// Whether the last sdfSceneDistance returned the members' grid's bound (SDF_GRID): a safe
// step, not a surface's distance, so no hit and no penumbra sample.
bool gGridBound = false;
// A camera, reflection or hard shadow ray's direction (gMarchAlong: the members' grid's bound
// may then be a safe step along that ray alone, farther than a safe step in every direction;
// SDF_GRID).
bool gMarchAlong = false;
vec3 gMarchDirection = vec3(0.0, 0.0, 1.0);
// The members' grid's hint (SDF_GRID_HINT, RAYMARCH_GRID_HINT=on; off by default since
// 2026-12-25): where in the list of the cell gGridHintCell (-2: outside the grid, -1: none)
// the member nearest at this invocation's last evaluation there stands. The next evaluation
// in that cell takes the list from there (and round), so that the nearest so far, against
// which the others are left out, is near from the start. NOTE: fewer primitive evaluations
// (about 10%), yet on an NVIDIA H100 the generated frames took 2% to 10% longer with it: each
// invocation then walks its cell's list from a place of its own, so that those of a SIMD group
// in one cell no longer load the same entries and evaluate the same members together.
#ifdef SDF_GRID_HINT
int gGridHint = 0;
int gGridHintCell = -1;
#endif
// Primitive distance evaluations so far (the renderer's work counter; the caller resets it).
uint gPrimitiveEvaluations = 0u;
#if defined(SDF_GRID) && defined(SDF_RESIDENCY) && defined(GL_NV_shader_thread_group)
// The members' grid's SIMD counts (RAYMARCH_RESIDENCY=on, with the residency probe; what
// render::Renderer::gridSimd reads): this invocation's grid evaluations, its list loop's
// turns, those in the BVH (soft-shadow rays); and as the first active invocation of its SIMD
// group: the group's evaluations, those where all its active invocations look up the same
// cell, their active invocations, the group's turns of the loop.
#define GRID_SIMD_COUNTS
uint gGridSimd[7] = uint[7](0u, 0u, 0u, 0u, 0u, 0u, 0u);
#endif
// header.z of domain records (render::DomainKind).
const uint DOMAIN_ELONGATE = 0u;
const uint DOMAIN_REPEAT = 1u;
const uint DOMAIN_MIRROR = 2u;
const uint DOMAIN_SYMMETRY = 3u;
const uint DOMAIN_TWIST = 4u;
const uint DOMAIN_BEND = 5u;
const uint DOMAIN_DISPLACE = 6u;

struct Node {
  uvec4 header;              // x: opcode, y: material index (or NO_MATERIAL), z: domain kind,
                             // w: displacement index
  vec4 p0;                   // shape parameters / operator parameter
  vec4 p1;
  vec4 objectFromWorld[3];   // rows of an affine 3x4 matrix
  vec4 extra;                // x: world-from-object distance scale
};

layout(std430, binding = 0) readonly buffer Nodes { Node nodes[]; };
uniform int uNodeCount;

// The compiled walk's records (WALK_RECORD(i), i a number in its code): with SDF_WALK_RECORDS
// (render::Renderer, a compiled walk whose records fit a uniform block) the same buffer bound
// as a uniform block of that many records too, so that a compiler can read each number of a
// record straight from its constant bank at the fixed place instead of loading it from the
// storage buffer (NVIDIA: an operand of the instruction that uses it, no load, no register).
// Else the storage buffer. The interpreter and the grid index records at run time: nodes[].
#ifdef SDF_WALK_RECORDS
layout(std140, binding = 0) uniform WalkRecords { Node walkRecords[SDF_WALK_RECORDS]; };
#define WALK_RECORD(i) walkRecords[i]
#else
#define WALK_RECORD(i) nodes[i]
#endif

// ---- distance functions (exact unless noted; after Inigo Quilez's catalogue) ----
float dot2(vec2 v) { return dot(v, v); }
float dot2(vec3 v) { return dot(v, v); }

float sdSphere(vec3 p, float r) { return length(p) - r; }

float sdBox(vec3 p, vec3 halfSize) {
  vec3 q = abs(p) - halfSize;
  return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}

float sdPlane(vec3 p, vec3 n, float offset) { return dot(p, n) - offset; }

float sdTorus(vec3 p, vec2 radii) {
  vec2 q = vec2(length(p.xz) - radii.x, p.y);
  return length(q) - radii.y;
}

float sdCapsule(vec3 p, vec3 a, vec3 b, float r) {
  vec3 pa = p - a, ba = b - a;
  float h = clamp(dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
  return length(pa - ba * h) - r;
}

// halfSize is the outer box; r <= min(halfSize) rounds its edges.
float sdRoundedBox(vec3 p, vec3 halfSize, float r) {
  vec3 q = abs(p) - halfSize + r;
  return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0) - r;
}

// Bars of thickness 2e along the edges of the box halfSize.
float sdBoxFrame(vec3 p, vec3 halfSize, float e) {
  p = abs(p) - halfSize;
  vec3 q = abs(p + e) - e;
  float a = length(max(vec3(p.x, q.y, q.z), 0.0)) + min(max(p.x, max(q.y, q.z)), 0.0);
  float b = length(max(vec3(q.x, p.y, q.z), 0.0)) + min(max(q.x, max(p.y, q.z)), 0.0);
  float c = length(max(vec3(q.x, q.y, p.z), 0.0)) + min(max(q.x, max(q.y, p.z)), 0.0);
  return min(min(a, b), c);
}

// An arc of the torus in the xy plane, sc = (sin, cos) of its half-angle from +y.
float sdCappedTorus(vec3 p, vec2 sc, float ra, float rb) {
  p.x = abs(p.x);
  float k = (sc.y * p.x > sc.x * p.y) ? dot(p.xy, sc) : length(p.xy);
  return sqrt(max(dot(p, p) + ra * ra - 2.0 * ra * k, 0.0)) - rb;
}

float sdLink(vec3 p, float le, float r1, float r2) {
  vec3 q = vec3(p.x, max(abs(p.y) - le, 0.0), p.z);
  return length(vec2(length(q.xy) - r1, q.z)) - r2;
}

float sdCylinder(vec3 p, float r) { return length(p.xz) - r; }

float sdCappedCylinder(vec3 p, float h, float r) {
  vec2 d = abs(vec2(length(p.xz), p.y)) - vec2(r, h);
  return min(max(d.x, d.y), 0.0) + length(max(d, 0.0));
}

// Outer radius r and half-height h; rb <= min(r, h) rounds the rims.
float sdRoundedCylinder(vec3 p, float r, float rb, float h) {
  vec2 d = vec2(length(p.xz) - r + rb, abs(p.y) - h + rb);
  return min(max(d.x, d.y), 0.0) + length(max(d, 0.0)) - rb;
}

// Half-height h, radius r1 at y = -h and r2 at y = +h.
float sdCappedCone(vec3 p, float h, float r1, float r2) {
  vec2 q = vec2(length(p.xz), p.y);
  vec2 k1 = vec2(r2, h);
  vec2 k2 = vec2(r2 - r1, 2.0 * h);
  vec2 ca = vec2(q.x - min(q.x, (q.y < 0.0) ? r1 : r2), abs(q.y) - h);
  vec2 cb = q - k1 + k2 * clamp(dot(k1 - q, k2) / dot2(k2), 0.0, 1.0);
  float s = (cb.x < 0.0 && ca.y < 0.0) ? -1.0 : 1.0;
  return s * sqrt(min(dot2(ca), dot2(cb)));
}

// Spheres of radius r1 at the origin and r2 at (0, h, 0), and the cone tangent to both.
float sdRoundCone(vec3 p, float r1, float r2, float h) {
  // NOTE: clamped so that a sphere inside the other gives the larger sphere, not NaN.
  float b = clamp((r1 - r2) / h, -1.0, 1.0);
  float a = sqrt(1.0 - b * b);
  vec2 q = vec2(length(p.xz), p.y);
  float k = dot(q, vec2(-b, a));
  if (k < 0.0) return length(q) - r1;
  if (k > a * h) return length(q - vec2(0.0, h)) - r2;
  return dot(q, vec2(a, b)) - r1;
}

// NOTE: a bound, not exact: the larger of Quilez's k0 (k0 - 1) / k1 (close to the distance
// near the surface) and the distance to the ball of radius r_max that holds the ellipsoid
// (|p| - r_max: far from a flat ellipsoid, off its long axes, k0 (k0 - 1) / k1 falls far
// below the distance; 1.3 at (10, 1, 0) for radii (1.5, 0.1, 1), against 8.5 for the ball).
// Keep in sync with sdEllipsoid in src/sdf/primitives.h.
float sdEllipsoid(vec3 p, vec3 r) {
  float k0 = length(p / r);
  float k1 = length(p / (r * r));
  if (k1 == 0.0) return -min(r.x, min(r.y, r.z));
  return max(k0 * (k0 - 1.0) / k1, length(p) - max(r.x, max(r.y, r.z)));
}

float sdOctahedron(vec3 p, float s) {
  p = abs(p);
  float m = p.x + p.y + p.z - s;
  vec3 q;
  if (3.0 * p.x < m) q = p;
  else if (3.0 * p.y < m) q = p.yzx;
  else if (3.0 * p.z < m) q = p.zxy;
  else return m * 0.57735027;
  float k = clamp(0.5 * (q.z - q.y + s), 0.0, s);
  return length(vec3(q.x, q.y - s + k, q.z - k));
}

// Base: the unit square in y = 0 centred on the origin; apex at (0, h, 0).
// NOTE: below the base the catalogue's formula gives the distance to a face, not to the
// base; every face leans inwards, so there the nearest point is on the base square.
float sdPyramid(vec3 p, float h) {
  if (p.y < 0.0) return length(vec3(max(abs(p.x) - 0.5, 0.0), p.y, max(abs(p.z) - 0.5, 0.0)));
  float m2 = h * h + 0.25;
  p.xz = abs(p.xz);
  p.xz = (p.z > p.x) ? p.zx : p.xz;
  p.xz -= 0.5;
  vec3 q = vec3(p.z, h * p.y - 0.5 * p.x, h * p.x + 0.5 * p.y);
  float s = max(-q.x, 0.0);
  float t = clamp((q.y - 0.5 * p.z) / (m2 + 0.25), 0.0, 1.0);
  float a = m2 * (q.x + s) * (q.x + s) + q.y * q.y;
  float b = m2 * (q.x + 0.5 * t) * (q.x + 0.5 * t) + (q.y - m2 * t) * (q.y - m2 * t);
  float d2 = min(q.y, -q.x * m2 - q.y * 0.5) > 0.0 ? 0.0 : min(a, b);
  float d = sqrt((d2 + q.z * q.z) / m2) * sign(max(q.z, -p.y));
  // NOTE: inside, the catalogue's formula measures to the faces only; the base may be nearer.
  return d < 0.0 ? max(d, -p.y) : d;
}

// An equilateral triangle in the xy plane (apex up, inradius h.x / 2, centred on its
// incentre) extruded +-h.y along z.
float sdTriangularPrism(vec3 p, vec2 h) {
  const float k = 1.7320508;  // sqrt(3)
  float r = h.x * 0.8660254;  // half the side
  vec2 q = vec2(abs(p.x) - r, p.y + r / k);
  if (q.x + k * q.y > 0.0) q = vec2(q.x - k * q.y, -k * q.x - q.y) / 2.0;
  q.x -= clamp(q.x, -2.0 * r, 0.0);
  float d2 = -length(q) * sign(q.y);
  vec2 d = vec2(d2, abs(p.z) - h.y);
  return min(max(d.x, d.y), 0.0) + length(max(d, 0.0));
}

// A regular hexagon in the xy plane (apothem h.x, flat sides at y = +-h.x) extruded +-h.y
// along z.
float sdHexagonalPrism(vec3 p, vec2 h) {
  const vec3 k = vec3(-0.8660254, 0.5, 0.57735);
  p = abs(p);
  vec2 pxy = p.xy;
  pxy -= 2.0 * min(dot(k.xy, pxy), 0.0) * k.xy;
  vec2 d = vec2(length(pxy - vec2(clamp(pxy.x, -k.z * h.x, k.z * h.x), h.x)) * sign(pxy.y - h.x),
                p.z - h.y);
  return min(max(d.x, d.y), 0.0) + length(max(d, 0.0));
}

// Unsigned distance to the triangle abc (not degenerate).
float udTriangle(vec3 p, vec3 a, vec3 b, vec3 c) {
  vec3 ba = b - a, pa = p - a;
  vec3 cb = c - b, pb = p - b;
  vec3 ac = a - c, pc = p - c;
  vec3 nor = cross(ba, ac);
  bool outside = sign(dot(cross(ba, nor), pa)) + sign(dot(cross(cb, nor), pb)) +
                     sign(dot(cross(ac, nor), pc)) < 2.0;
  if (outside)
    return sqrt(min(min(dot2(ba * clamp(dot(ba, pa) / dot2(ba), 0.0, 1.0) - pa),
                        dot2(cb * clamp(dot(cb, pb) / dot2(cb), 0.0, 1.0) - pb)),
                    dot2(ac * clamp(dot(ac, pc) / dot2(ac), 0.0, 1.0) - pc)));
  return sqrt(dot(nor, pa) * dot(nor, pa) / dot2(nor));
}

// Unsigned distance to the quad abcd (exact for a planar convex quad).
float udQuad(vec3 p, vec3 a, vec3 b, vec3 c, vec3 d) {
  vec3 ba = b - a, pa = p - a;
  vec3 cb = c - b, pb = p - b;
  vec3 dc = d - c, pc = p - c;
  vec3 ad = a - d, pd = p - d;
  vec3 nor = cross(ba, ad);
  bool outside = sign(dot(cross(ba, nor), pa)) + sign(dot(cross(cb, nor), pb)) +
                     sign(dot(cross(dc, nor), pc)) + sign(dot(cross(ad, nor), pd)) < 3.0;
  if (outside)
    return sqrt(min(min(min(dot2(ba * clamp(dot(ba, pa) / dot2(ba), 0.0, 1.0) - pa),
                            dot2(cb * clamp(dot(cb, pb) / dot2(cb), 0.0, 1.0) - pb)),
                        dot2(dc * clamp(dot(dc, pc) / dot2(dc), 0.0, 1.0) - pc)),
                    dot2(ad * clamp(dot(ad, pd) / dot2(ad), 0.0, 1.0) - pd)));
  return sqrt(dot(nor, pa) * dot(nor, pa) / dot2(nor));
}

// The Mandelbulb's distance estimator (escape-time iteration z -> z^power + p, bailout 2);
// beyond radius 2.5 simply |p| - 2.
float sdMandelbulb(vec3 p, float power, float iterations) {
  float r0 = length(p);
  if (r0 > 2.5) return r0 - 2.0;
  vec3 z = p;
  float dr = 1.0;
  float r = r0;
  for (int i = 0; i < int(iterations); ++i) {
    r = length(z);
    if (r > 2.0) break;
    float theta = acos(clamp(z.z / max(r, 1e-20), -1.0, 1.0)) * power;
    float phi = atan(z.y, z.x) * power;
    float rp = pow(r, power - 1.0);
    dr = rp * power * dr + 1.0;
    float zr = rp * r;
    z = zr * vec3(sin(theta) * cos(phi), sin(phi) * sin(theta), cos(theta)) + p;
  }
  r = length(z);
  return 0.5 * log(max(r, 1e-20)) * r / dr;
}

// ---- domain operators (src/sdf/primitives.h has the C++ twins and the reasoning) ----

// Each domain kind's warp of the point q (already in the node's frame); a and b are the
// record's p0 and p1. Macros, so that the compiled walk (render::compiledWalkCode) names the
// one it needs and the interpreter's branches share the text.
#define DOMAIN_WARP_0(q, a, b) ((q) - clamp((q), -(a).xyz, (a).xyz))
#define DOMAIN_WARP_1(q, a, b) ((q) - (a).xyz * clamp(floor((q) / (a).xyz + 0.5), -(b).xyz, (b).xyz))
#define DOMAIN_WARP_2(q, a, b) ((q) - 2.0 * min(dot((q), (a).xyz) - (a).w, 0.0) * (a).xyz)
#define DOMAIN_WARP_3(q, a, b) mix((q), abs(q), (a).xyz)
#define DOMAIN_WARP_4(q, a, b) twistWarp((q), (a).x)
#define DOMAIN_WARP_5(q, a, b) bendWarp((q), (a).x)
#define DOMAIN_WARP_6(q, a, b) (q)

vec3 twistWarp(vec3 q, float rate) {
  float c = cos(rate * q.y), s = sin(rate * q.y);
  return vec3(c * q.x - s * q.z, q.y, s * q.x + c * q.z);
}

vec3 bendWarp(vec3 q, float rate) {
  float c = cos(rate * q.x), s = sin(rate * q.x);
  return vec3(c * q.x - s * q.y, s * q.x + c * q.y, q.z);
}

// The surface is at least D away where (1 + k (r + D)) D = |g| (twist and bend stretch space
// by at most 1 + k r at distance r from their axis).
float lipschitzSafeDistance(float g, float rate, float r) {
  float k = abs(rate);
  float a = 1.0 + k * r;
  float magnitude = 2.0 * abs(g) / (a + sqrt(a * a + 4.0 * k * abs(g)));
  return g < 0.0 ? -magnitude : magnitude;
}

// The larger of the corrected distance and the distance to the cylinder holding the child.
float warpedDistance(float g, float rate, float radial, float axial, vec3 extent) {
  float corrected = lipschitzSafeDistance(g, rate, radial);
  vec2 d = vec2(radial - extent.x, max(extent.y - axial, axial - extent.z));
  float outside = length(max(d, 0.0)) + min(max(d.x, d.y), 0.0);
  return max(corrected, outside);
}

// sceneDisplace(index, p): generated per scene (scene.lib.glsl, render::sceneShaderCode).

// The quadratic polynomial smooth min (Inigo Quilez, "smooth minimum"): min(a, b) lowered by
// at most k/4 where |a - b| < k; k = 0 is min itself. Its weights on a and b are >= 0 and
// sum to 1, so it keeps 1-Lipschitz children 1-Lipschitz.
float opSmoothMin(float a, float b, float k) {
  float h = max(k - abs(a - b), 0.0);
  return min(a, b) - h * h * 0.25 / max(k, 1e-30);
}

float opSmoothMax(float a, float b, float k) { return -opSmoothMin(-a, -b, k); }

// Chamfer: a 45-degree bevel of size r where the two surfaces meet; round: a quarter circle
// of radius r (exact where the surfaces meet at right angles).
float opChamferMin(float a, float b, float r) { return min(min(a, b), (a - r + b) * 0.70710678); }
float opChamferMax(float a, float b, float r) { return max(max(a, b), (a + r + b) * 0.70710678); }
float opRoundMin(float a, float b, float r) {
  return max(r, min(a, b)) - length(max(vec2(r - a, r - b), 0.0));
}
float opRoundMax(float a, float b, float r) {
  return min(-r, max(a, b)) + length(max(vec2(r + a, r + b), 0.0));
}

// Each primitive's distance at p (in its own frame) from its record's p0 (a), p1 (b) and
// header.z (fn: a custom function's index), before the record's distance scale. Macros for the same reason as
// DOMAIN_WARP_n; the number is the opcode.
#define PRIM_0(p, a, b, fn) sdSphere(p, (a).x)
#define PRIM_1(p, a, b, fn) sdBox(p, (a).xyz)
#define PRIM_2(p, a, b, fn) sdPlane(p, (a).xyz, (a).w)
#define PRIM_3(p, a, b, fn) sdTorus(p, (a).xy)
#define PRIM_4(p, a, b, fn) sdCapsule(p, (a).xyz, (b).xyz, (b).w)
#define PRIM_5(p, a, b, fn) sdRoundedBox(p, (a).xyz, (a).w)
#define PRIM_6(p, a, b, fn) sdBoxFrame(p, (a).xyz, (a).w)
#define PRIM_7(p, a, b, fn) sdCappedTorus(p, (a).xy, (a).z, (a).w)
#define PRIM_8(p, a, b, fn) sdLink(p, (a).x, (a).y, (a).z)
#define PRIM_9(p, a, b, fn) sdCylinder(p, (a).x)
#define PRIM_10(p, a, b, fn) sdCappedCylinder(p, (a).x, (a).y)
#define PRIM_11(p, a, b, fn) sdRoundedCylinder(p, (a).x, (a).y, (a).z)
#define PRIM_12(p, a, b, fn) sdCappedCone(p, (a).x, (a).y, (a).z)
#define PRIM_13(p, a, b, fn) sdRoundCone(p, (a).x, (a).y, (a).z)
#define PRIM_14(p, a, b, fn) sdEllipsoid(p, (a).xyz)
#define PRIM_15(p, a, b, fn) sdOctahedron(p, (a).x)
#define PRIM_16(p, a, b, fn) sdPyramid(p, (a).x)
#define PRIM_17(p, a, b, fn) sdTriangularPrism(p, (a).xy)
#define PRIM_18(p, a, b, fn) sdHexagonalPrism(p, (a).xy)
// Triangle and quad: a at the origin, b on +x, in the frame flattenScene built.
#define PRIM_19(p, a, b, fn) udTriangle(p, vec3(0.0), vec3((a).x, 0.0, 0.0), vec3((a).y, (a).z, 0.0))
#define PRIM_20(p, a, b, fn) udQuad(p, vec3(0.0), vec3((a).x, 0.0, 0.0), vec3((a).w, (b).x, (b).y), vec3((a).y, (a).z, 0.0))
#define PRIM_21(p, a, b, fn) sdMandelbulb(p, (a).x, (a).y)
#define PRIM_22(p, a, b, fn) sceneCustom(fn, p, a, b)

// Record R's objectFromWorld applied to p (the point in the record's frame).
#define RECORD_POINT(R, p) \
  vec3(dot((R).objectFromWorld[0], vec4(p, 1.0)), dot((R).objectFromWorld[1], vec4(p, 1.0)), \
       dot((R).objectFromWorld[2], vec4(p, 1.0)))
vec3 nodePoint(int i, vec3 p) { return RECORD_POINT(nodes[i], p); }
vec3 walkPoint(int i, vec3 p) { return RECORD_POINT(WALK_RECORD(i), p); }

// Which records the interpreter handles: every opcode and domain kind, unless the program
// defines WALK_OPS_LISTED and a WALK_OP_<opcode> / WALK_DOMAIN_<kind> for each the scene
// holds (render::walkOpDefines). NVIDIA's compiler turns the interpreter's short branches into
// predicated code that runs every branch at every record, so the ones a scene never reaches
// are left out of its program.
#ifndef WALK_OPS_LISTED
#define WALK_OP_0
#define WALK_OP_1
#define WALK_OP_2
#define WALK_OP_3
#define WALK_OP_4
#define WALK_OP_5
#define WALK_OP_6
#define WALK_OP_7
#define WALK_OP_8
#define WALK_OP_9
#define WALK_OP_10
#define WALK_OP_11
#define WALK_OP_12
#define WALK_OP_13
#define WALK_OP_14
#define WALK_OP_15
#define WALK_OP_16
#define WALK_OP_17
#define WALK_OP_18
#define WALK_OP_19
#define WALK_OP_20
#define WALK_OP_21
#define WALK_OP_22
#define WALK_OP_100
#define WALK_OP_101
#define WALK_OP_102
#define WALK_OP_103
#define WALK_OP_104
#define WALK_OP_105
#define WALK_OP_106
#define WALK_OP_107
#define WALK_OP_108
#define WALK_OP_110
#define WALK_OP_111
#define WALK_OP_112
#define WALK_OP_113
#define WALK_OP_114
#define WALK_OP_115
#define WALK_OP_116
#define WALK_OP_117
#define WALK_DOMAIN_0
#define WALK_DOMAIN_1
#define WALK_DOMAIN_2
#define WALK_DOMAIN_3
#define WALK_DOMAIN_4
#define WALK_DOMAIN_5
#define WALK_DOMAIN_6
#endif

// The primitive record i (opcode op) at the world (or enclosing domain's) point.
// A branch of the interpreter. With SDF_BRANCH_VOTE (RAYMARCH_BRANCH_VOTE=on, opt-in): taken
// by the SIMD group where any of its invocations needs it, then each invocation tests its own
// condition. NOTE: NVIDIA's compiler turns the interpreter's short branches into predicated
// code that runs every branch at every record (all the scene's shapes at each primitive
// record); a vote's result is the same across the group, so that branch could stay a branch,
// and a group whose invocations are at the same record (the tree walk's guard vote) would run
// that record's branch alone. Measured on an NVIDIA H200 (2026-12-16, docs/performance.md):
// the reference frame 4.746 against 4.959 ms, the tree walk at 100 generated primitives 38.16
// against 30.45 ms, hence off; on llvmpipe, which runs every branch for all its lanes anyway,
// the votes cost 1.2x to 1.6x (the same image).
// WALK_ELSE joins a chain of cases where the vote is off (an else-if chain, as before), and
// leaves them independent ifs where it is on (WALK_CASE is then two ifs, which an else
// cannot follow); WALK_LAST_CASE is the chain's plain else where it is off.
#if defined(SDF_GROUP_VOTE) && defined(SDF_BRANCH_VOTE)
#define WALK_CASE(condition) if (anyInvocationARB(condition)) if (condition)
#define WALK_ELSE
#define WALK_LAST_CASE(condition) WALK_CASE(condition)
#else
#define WALK_CASE(condition) if (condition)
#define WALK_ELSE else
#define WALK_LAST_CASE(condition)
#endif

// Primitive record i's distance (opcode op, p0 = a, p1 = b, header.z = z) at p, its object
// space point, unscaled (the caller multiplies by extra.x).
float primitiveShape(uint op, vec3 p, vec4 a, vec4 b, uint z) {
  float d = 1e30;
#ifdef WALK_OP_0
  WALK_CASE(op == 0u) d = PRIM_0(p, a, b, z);
#endif
#ifdef WALK_OP_1
  WALK_CASE(op == 1u) d = PRIM_1(p, a, b, z);
#endif
#ifdef WALK_OP_2
  WALK_CASE(op == 2u) d = PRIM_2(p, a, b, z);
#endif
#ifdef WALK_OP_3
  WALK_CASE(op == 3u) d = PRIM_3(p, a, b, z);
#endif
#ifdef WALK_OP_4
  WALK_CASE(op == 4u) d = PRIM_4(p, a, b, z);
#endif
#ifdef WALK_OP_5
  WALK_CASE(op == 5u) d = PRIM_5(p, a, b, z);
#endif
#ifdef WALK_OP_6
  WALK_CASE(op == 6u) d = PRIM_6(p, a, b, z);
#endif
#ifdef WALK_OP_7
  WALK_CASE(op == 7u) d = PRIM_7(p, a, b, z);
#endif
#ifdef WALK_OP_8
  WALK_CASE(op == 8u) d = PRIM_8(p, a, b, z);
#endif
#ifdef WALK_OP_9
  WALK_CASE(op == 9u) d = PRIM_9(p, a, b, z);
#endif
#ifdef WALK_OP_10
  WALK_CASE(op == 10u) d = PRIM_10(p, a, b, z);
#endif
#ifdef WALK_OP_11
  WALK_CASE(op == 11u) d = PRIM_11(p, a, b, z);
#endif
#ifdef WALK_OP_12
  WALK_CASE(op == 12u) d = PRIM_12(p, a, b, z);
#endif
#ifdef WALK_OP_13
  WALK_CASE(op == 13u) d = PRIM_13(p, a, b, z);
#endif
#ifdef WALK_OP_14
  WALK_CASE(op == 14u) d = PRIM_14(p, a, b, z);
#endif
#ifdef WALK_OP_15
  WALK_CASE(op == 15u) d = PRIM_15(p, a, b, z);
#endif
#ifdef WALK_OP_16
  WALK_CASE(op == 16u) d = PRIM_16(p, a, b, z);
#endif
#ifdef WALK_OP_17
  WALK_CASE(op == 17u) d = PRIM_17(p, a, b, z);
#endif
#ifdef WALK_OP_18
  WALK_CASE(op == 18u) d = PRIM_18(p, a, b, z);
#endif
#ifdef WALK_OP_19
  WALK_CASE(op == 19u) d = PRIM_19(p, a, b, z);
#endif
#ifdef WALK_OP_20
  WALK_CASE(op == 20u) d = PRIM_20(p, a, b, z);
#endif
#ifdef WALK_OP_21
  WALK_CASE(op == 21u) d = PRIM_21(p, a, b, z);
#endif
#ifdef WALK_OP_22
  WALK_CASE(op == 22u) d = PRIM_22(p, a, b, z);
#endif
  return d;
}

// The operand bound of a primitive record (render::GpuNode::extra, FlattenOptions::
// operandBounds): whether its distance at q (object space) is at least `ceiling`, so that a
// min with anything below the ceiling cannot take it. Never for a custom primitive (its
// extra holds its declared box) or one without a radius.
bool primitiveBeyond(uint op, vec4 extra, vec3 q, float ceiling) {
  return op != OP_CUSTOM && extra.z > 0.0 && (length(q) - extra.z) * extra.x >= ceiling;
}

// Tile culling (see TileCulls): whether the guard record i is on the tile's culled list,
// moving the cursor along the ascending list.
// `flag`: the record's header.w.
bool walkCulled(int i, uint flag, inout int cursor) {
  if (cursor >= gCullCount || flag != GUARD_CULLABLE) return false;
  while (cursor < gCullCount && tileCulls[gCullBase + uint(cursor)] < uint(i)) ++cursor;
  return cursor < gCullCount && tileCulls[gCullBase + uint(cursor)] == uint(i);
}

// Whether the walk passes over a guard's subtree: only where every invocation of the SIMD
// group can (a vote), so that a group walks one sequence of records together: each record
// read once for the group, each opcode's branch taken by all of it, not one after the other.
// An invocation that could have skipped evaluates the subtree instead: its exact distance,
// never below the box's bound (sdf::Bounds' promise), so the walk's result is as safe.
// Not in the members' grid, whose invocations walk the records of different members (their
// own cells'): there a vote makes each enter subtrees of its own member that it could skip.
// SDF_NO_GUARD_VOTE (RAYMARCH_GUARD_VOTE=off): each invocation on its own (an A/B measurement).
#if defined(SDF_GROUP_VOTE) && !defined(SDF_NO_GUARD_VOTE) && !defined(SDF_GRID)
#define GUARD_SKIPS(skipping) allInvocationsARB(skipping)
#else
#define GUARD_SKIPS(skipping) (skipping)
#endif

// The guard record i's box distance where the walk may skip its subtree there, else -1.
// A guard's box (lo p0.xyz, hi p1.xyz): its signed distance from p, a lower bound of the
// subtree's distance (sdf::Bounds' promise).
float guardBoxDistance(vec4 p0, vec4 p1, vec3 p) {
  vec3 q = abs(p - (p0.xyz + p1.xyz) * 0.5) - (p1.xyz - p0.xyz) * 0.5;
  return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}
float guardSkipDistance(vec4 p0, vec4 p1, vec3 p) {
  if (p0.w < 0.0) return -1.0;
  float box = guardBoxDistance(p0, p1, p);
  return box > max(p1.w, gGuardMinimum) ? box : -1.0;
}

// The same for the guard record i.
float walkGuardSkip(int i, vec3 p) { return guardSkipDistance(WALK_RECORD(i).p0, WALK_RECORD(i).p1, p); }

// The end of a domain (kind) at the warped point p: the child's distance d finished (the
// domain's end record's p0, p1, header.w and extra.x).
float domainFinish(uint kind, vec4 p0, vec4 p1, uint displacement, float scale, float d, vec3 p) {
#ifdef WALK_DOMAIN_4
  if (kind == DOMAIN_TWIST) d = warpedDistance(d, p0.x, length(p.xz), p.y, p1.xyz);
#endif
#ifdef WALK_DOMAIN_5
  if (kind == DOMAIN_BEND) d = warpedDistance(d, p0.x, length(p.xy), p.z, p1.xyz);
#endif
#ifdef WALK_DOMAIN_6
  if (kind == DOMAIN_DISPLACE) d = (d + sceneDisplace(displacement, p)) / (1.0 + p0.x);
#endif
  return d * scale;
}
#define DOMAIN_FINISH(kind, R, d, p) domainFinish(kind, (R).p0, (R).p1, (R).header.w, (R).extra.x, d, p)

// Operator record i (opcode op) combines a (with its material and object word ma) and b
// into a; r is the record's p0.x, own its material (NO_MATERIAL: none).
void walkCombine(uint op, float r, uint own, inout float a, inout uint ma, float b, uint mb) {
#ifdef WALK_OP_100
  WALK_CASE(op == OP_UNION) {
    bool takeA = a <= b;
    a = takeA ? a : b;
    ma = takeA ? ma : mb;
    return;
  }
#endif
#ifdef WALK_OP_101
  WALK_CASE(op == OP_MORPH) {
    // The blend counts as the child whose material it takes without one of its own.
    uint taken = r < 0.5 ? ma : mb;
    a = mix(a, b, r);
    ma = own != NO_MATERIAL ? (taken & ~MATERIAL_MASK) | own : taken;
    return;
  }
#endif
#if defined(WALK_OP_102) || defined(WALK_OP_105)
  WALK_CASE(op == OP_INTERSECTION || op == OP_SMOOTH_INTERSECTION) {
    // The farther child gives the surface (the smooth blend's weight on it is >= 0.5).
    bool takeA = a >= b;
    a = op == OP_INTERSECTION ? (takeA ? a : b) : opSmoothMax(a, b, r);
    ma = takeA ? ma : mb;
    return;
  }
#endif
#if defined(WALK_OP_103) || defined(WALK_OP_106)
  WALK_CASE(op == OP_SUBTRACTION || op == OP_SMOOTH_SUBTRACTION) {
    // The first child's material; the object is the child that gives the surface.
    bool takeA = a >= -b;
    a = op == OP_SUBTRACTION ? (takeA ? a : -b) : opSmoothMax(a, -b, r);
    ma = ((takeA ? ma : mb) & ~MATERIAL_MASK) | (ma & MATERIAL_MASK);
    return;
  }
#endif
#ifdef WALK_OP_104
  WALK_CASE(op == OP_SMOOTH_UNION) {
    bool takeA = a <= b;
    a = opSmoothMin(a, b, r);
    ma = takeA ? ma : mb;
    return;
  }
#endif
#if defined(WALK_OP_112) || defined(WALK_OP_115)
  WALK_CASE(op == OP_CHAMFER_UNION || op == OP_ROUND_UNION) {
    bool takeA = a <= b;
    // Divided by the blend's Lipschitz bound sqrt(2): the same surface, a safe step.
    a = (op == OP_CHAMFER_UNION ? opChamferMin(a, b, r) : opRoundMin(a, b, r)) * 0.70710678;
    ma = takeA ? ma : mb;
    return;
  }
#endif
#if defined(WALK_OP_113) || defined(WALK_OP_114) || defined(WALK_OP_116) || defined(WALK_OP_117)
  {  // chamfer and round intersection and subtraction
    bool subtract = op == OP_CHAMFER_SUBTRACTION || op == OP_ROUND_SUBTRACTION;
    float c = subtract ? -b : b;
    bool takeA = a >= c;
    a = ((op == OP_CHAMFER_INTERSECTION || op == OP_CHAMFER_SUBTRACTION) ? opChamferMax(a, c, r)
                                                                         : opRoundMax(a, c, r)) * 0.70710678;
    ma = subtract ? ((takeA ? ma : mb) & ~MATERIAL_MASK) | (ma & MATERIAL_MASK) : (takeA ? ma : mb);
  }
#endif
}

// The scene walk: the shipped interpreter of the records, or where the program defines
// WALK_COMPILED, the scene's own straight-line walk (render::compiledWalkCode), included here.
#include "scene_walk.lib.glsl"
#ifndef WALK_COMPILED
// No source skip in the interpreter: no member is convex for it.
uint walkConvexMember(uint object) { return WALK_NO_MEMBER; }
#endif

#ifndef WALK_COMPILED
// The interpreter: records [begin, end) from an empty stack at the world point; returns the
// distance and sets `word` to its material | object << OBJECT_SHIFT.
float walkRecords(int begin, int end, vec3 pWorld, out uint word) {
#ifndef SDF_SHARED_STACK
  float stackD[MAX_STACK];
  uint stackM[MAX_STACK];  // material | object << OBJECT_SHIFT
#endif
  // The top entry lives in registers (topD, topM), entries 0 to top - 2 in the stack: a push
  // spills the old top, an operator reads one entry and combines it into the top, so a union
  // chain costs one store and one load per member instead of six.
  float topD = CULLED_DISTANCE;
  uint topM = NO_MATERIAL;
  vec3 saved[MAX_DOMAINS];
  int top = 0;
  int domains = 0;
  vec3 p = pWorld;
  int cullCursor = 0;
  for (int i = begin; i < end; ++i) {
    // The header, p0 and p1 in one round trip (a guard reads its box there, a primitive its
    // shape, an operator its radius); the rest where the opcode needs it. NOTE: measured
    // 2026-12-16 against the header alone first: 4% to 11% faster on NVIDIA H100 and H200
    // at 100 to 100 000 generated primitives, 6% to 10% on llvmpipe at 10 000.
    uvec4 header = nodes[i].header;
    uint op = header.x;
    vec4 r0 = nodes[i].p0, r1 = nodes[i].p1;
    bool push = false;
    float pushD = 0.0;
    // One case a record (WALK_CASE, WALK_ELSE; `binary` is read only with the vote on).
    bool binary = op >= OP_UNION && op != OP_GUARD && op != OP_DOMAIN_BEGIN && op != OP_DOMAIN_END &&
                  op != OP_ONION && op != OP_ROUND;
    WALK_CASE(op < OP_UNION) {
      vec4 extra = nodes[i].extra;
      vec3 q = nodePoint(i, p);
      if (extra.w > 0.0 && op != OP_CUSTOM) {
        // The right operand of the union or smooth union at i + 1 (a custom primitive's extra
        // holds its box instead): combined into the top here, as that record would, which is
        // then passed over; left out where it cannot change the result (the operand bound:
        // min keeps the top, and the smooth min's blend term is 0 for |a - b| >= k). The
        // margin keeps rounding from flipping a tie.
        if (!primitiveBeyond(op, extra, q, topD + extra.y + 1e-5 * abs(topD))) {
          ++gPrimitiveEvaluations;
          float d = primitiveShape(op, q, r0, r1, header.z) * extra.x;
          topM = topD <= d ? topM : header.y | (uint(i) << OBJECT_SHIFT);
          topD = extra.y > 0.0 ? opSmoothMin(topD, d, extra.y) : min(topD, d);
        }
        ++i;
        continue;
      }
      ++gPrimitiveEvaluations;
      pushD = primitiveShape(op, q, r0, r1, header.z) * extra.x;
      push = true;
    } WALK_ELSE WALK_CASE(op == OP_GUARD) {
      float skip = walkCulled(i, header.w, cullCursor) ? CULLED_DISTANCE : guardSkipDistance(r0, r1, p);
      if (GUARD_SKIPS(skip >= 0.0)) {
        pushD = skip;
        push = true;
        i = int(header.z) - 1;  // past the subtree (the loop adds one)
      }
    } WALK_ELSE WALK_CASE(op == OP_DOMAIN_BEGIN) {
      saved[domains++] = p;
      vec3 q = nodePoint(i, p);
      vec4 a = r0, b = r1;
      uint kind = header.z;
#ifdef WALK_DOMAIN_0
      if (kind == DOMAIN_ELONGATE) q = DOMAIN_WARP_0(q, a, b);
#endif
#ifdef WALK_DOMAIN_1
      if (kind == DOMAIN_REPEAT) q = DOMAIN_WARP_1(q, a, b);
#endif
#ifdef WALK_DOMAIN_2
      if (kind == DOMAIN_MIRROR) q = DOMAIN_WARP_2(q, a, b);
#endif
#ifdef WALK_DOMAIN_3
      if (kind == DOMAIN_SYMMETRY) q = DOMAIN_WARP_3(q, a, b);
#endif
#ifdef WALK_DOMAIN_4
      if (kind == DOMAIN_TWIST) q = DOMAIN_WARP_4(q, a, b);
#endif
#ifdef WALK_DOMAIN_5
      if (kind == DOMAIN_BEND) q = DOMAIN_WARP_5(q, a, b);
#endif
      p = q;
    } WALK_ELSE WALK_CASE(op == OP_DOMAIN_END) {
      topD = DOMAIN_FINISH(header.z, nodes[i], topD, p);
      p = saved[--domains];
    } WALK_ELSE WALK_CASE(op == OP_ONION || op == OP_ROUND) {
      float r = r0.x;
      topD = op == OP_ONION ? abs(topD) - r : topD - r;
    } WALK_ELSE WALK_LAST_CASE(binary) {
      float a = STACK_D(top - 2);
      uint ma = STACK_M(top - 2);
      walkCombine(op, r0.x, header.y, a, ma, topD, topM);
      --top;
      topD = a;
      topM = ma;
    }
    if (push) {
      // NOTE: at top == 0 this stores the initial values into entry 0, which nothing reads.
      STACK_D(max(top - 1, 0)) = topD;
      STACK_M(max(top - 1, 0)) = topM;
      topD = pushD;
      topM = header.y | (uint(i) << OBJECT_SHIFT);
      ++top;
    }
  }
  word = topM;
  return topD;
}

#ifdef SDF_GRID
// The members' grid (render::SceneGrid, src/render/scene_grid.h): per cell the record ranges
// of the top-level union's members near it; entries [0, uGridGlobals) are the unbounded
// members, evaluated everywhere.
struct GridCell {
  uint offset;
  uint count;
  float clearance;  // every unlisted member is at least exit(p) + clearance away
  uint unused;
};
layout(std430, binding = 8) readonly buffer GridCells { GridCell gridCells[]; };
layout(std430, binding = 9) readonly buffer GridEntries { uvec2 gridEntries[]; };
// The members' BVH (soft-shadow rays): lo.w the first member (leaf) or the right child
// (inner; the left child follows its parent), hi.w the leaf's member count (0: inner), as bits.
struct GridBvhNode {
  vec4 lo;
  vec4 hi;
};
layout(std430, binding = 10) readonly buffer GridBvh { GridBvhNode gridBvh[]; };
layout(std430, binding = 11) readonly buffer GridBvhMembers { uvec2 gridBvhMembers[]; };
// Per record: a primitive's ball in world space, xyz its centre, w its radius plus its reach
// (render::gridBall; w 3e38 where none).
layout(std430, binding = 15) readonly buffer GridBalls { vec4 gridBalls[]; };
uniform vec3 uGridOrigin;
uniform float uGridCell;
uniform ivec3 uGridDims;
uniform float uGridMargin;
uniform int uGridGlobals;

// The flag of an entry's y (render::kGridEntryHead): the member [x, y & ~GRID_ENTRY_HEAD) is
// a chain of primitives and binary operators, which the list loop takes itself.
const uint GRID_ENTRY_HEAD = 0x80000000u;
// With it, a chain of one reach walked nearest first (render::kGridEntryMasked; why that is
// exact: the top of src/render/scene_grid.h): x its first record, y's low 30 bits the mask of
// its primitives to walk, bit m its m-th primitive (the first, or 2m - 1 records after it).
// SDF_GRID_NO_MASKED: the scene has no such chain, and the program no code for them.
const uint GRID_ENTRY_MASKED = 0x40000000u;
const uint GRID_CHAIN_MASK = 0x3fffffffu;
// The nearest-first walk reads the world balls (RAYMARCH_GRID_PROBE=off, or
// RAYMARCH_GRID_BALLS=off: the masked chain in its order).
#if defined(SDF_GRID_NO_BALLS) && !defined(SDF_GRID_NO_PROBE)
#define SDF_GRID_NO_PROBE
#endif

#ifndef SDF_GRID_NO_WALK
// A member of more than one record that is not a chain: left out (CULLED_DISTANCE) where its
// guard's box lies no nearer than `ceiling` (the nearest so far), else the interpreter's.
// SDF_GRID_NO_WALK (render::SceneGrid::walked 0): the scene has none, and the kernel no
// interpreter.
float memberDistance(uvec2 range, vec3 pWorld, float ceiling, out uint word) {
  int i = int(range.x);
  word = NO_MATERIAL;
  if (nodes[i].header.x == OP_GUARD && nodes[i].p0.w >= 0.0 && guardBoxDistance(nodes[i].p0, nodes[i].p1, pWorld) >= ceiling)
    return CULLED_DISTANCE;
  return walkRecords(int(range.x), int(range.y), pWorld, word);
}
#endif

// NOTE: 28 entries (the BVH of 100 000 members is about 15 deep, and past the stack a box gives
// its bound: safe). Measured on an NVIDIA H100 (2026-12-25, bench/gpu_shared_sweep.sh): 32, 28,
// 24 and 20 entries took the generated 10 000 35.0, 34.3, 49.3, 49.2 ms and 100 000 57.5,
// 56.2, 83.7, 83.7 ms, the same work. Each entry is 128 bytes of a work group's shared memory,
// and the frame depends on that size by steps of the driver's (it chooses how much of the
// SM's 256 KiB is shared memory, the rest L1): a pad of 2 KiB made the 10 000 58% slower.
#ifndef GRID_BVH_STACK  // RAYMARCH_GRID_BVH_STACK=N sets it (a probe)
#define GRID_BVH_STACK 28
#endif
// The BVH's node stack: in shared memory beside the scene walk's (SDF_SHARED_STACK, the same
// layout), else a per-invocation array; that too with SDF_LOCAL_BVH_STACK (the camera pass's
// program, whose rays all but never take the BVH: no shared memory that limits its groups).
#if defined(SDF_SHARED_STACK) && !defined(SDF_LOCAL_BVH_STACK)
shared uint gridBvhStack[GRID_BVH_STACK * SDF_SHARED_STACK];
#define BVH_STACK(k) gridBvhStack[(k) * SDF_SHARED_STACK + int(gl_LocalInvocationIndex)]
#else
#define BVH_STACK(k) bvhStack[k]
#endif
// The scene's distance from the grid: the cell's list (the unbounded members, then the
// members near the cell), then, for a soft-shadow ray whose penumbra needs more than the
// cell's bound (res t/k), every member whose box comes within that of p, through the members'
// BVH. The distance is exact where it is below the bound (or res t/k), a lower bound above
// it: the cell's, or the nearest unopened box's (by the boxes' promise, in the chessboard
// metric); then gGridBound is set. For a camera, reflection or hard shadow ray (gMarchAlong) the bound is
// the larger one along its direction (render::SceneGrid's comment).
// RAYMARCH_GRID_ALONG=off (SDF_GRID_NO_ALONG): the bound in every direction alone.
// NOTE: one loop and one call of memberDistance for both (the BVH only finds the next leaf
// member): with the BVH's members evaluated in a loop of their own, a second copy of the
// member's walk, the kernel took 1.5x as long on an NVIDIA H100 (2026-12-16).
float sdfSceneDistance(vec3 pWorld, out uint material, out uint object) {
  vec3 g = (pWorld - uGridOrigin) / uGridCell;
  vec3 dims = vec3(uGridDims);
  float bound;
  uint offset = 0u;
  int count = 0;
  int cellIndex = -2;
  // Along a marching ray (gMarchAlong), per axis the grid units from g to the planes x = 0 and
  // x = dims (or a cell's faces) are (plane - g) / v.
  if (any(lessThan(g, vec3(0.0))) || any(greaterThanEqual(g, dims))) {
    // Outside the grid: every bounded member lies margin inside its box. Along the ray: no
    // member before it enters the box, and none within margin of where it does.
    bound = length(max(max(-g, g - dims), 0.0)) * uGridCell + uGridMargin;
    if (gMarchAlong) {
      vec3 inv = 1.0 / mix(gMarchDirection, vec3(1e-20), equal(gMarchDirection, vec3(0.0)));
      vec3 a = -g * inv, b = (dims - g) * inv;
      vec3 near = min(a, b), far = max(a, b);
      float enter = max(max(near.x, near.y), near.z), leave = min(min(far.x, far.y), far.z);
      bound = max(bound, enter <= leave && leave > 0.0 ? enter * uGridCell + uGridMargin : 3.0e38);
    }
  } else {
    ivec3 c = min(ivec3(g), uGridDims - 1);
    cellIndex = (c.z * uGridDims.y + c.y) * uGridDims.x + c.x;
    GridCell cell = gridCells[cellIndex];
    vec3 f = g - vec3(c);
    vec3 toFace = min(f, 1.0 - f);
    bound = max(min(toFace.x, min(toFace.y, toFace.z)), 0.0) * uGridCell + cell.clearance;
    // Along the ray: the cell's face it leaves by, at whose every point each unlisted member
    // is at least clearance away.
    if (gMarchAlong) {
      vec3 v = mix(gMarchDirection, vec3(1e-20), equal(gMarchDirection, vec3(0.0)));
      vec3 exit = (vec3(c) + step(0.0, v) - g) / v;
      bound = max(bound, max(min(exit.x, min(exit.y, exit.z)), 0.0) * uGridCell + cell.clearance);
    }
    offset = cell.offset;
    count = int(cell.count);
  }
  float best = CULLED_DISTANCE;
  uint bestWord = NO_MATERIAL;
  int listed = uGridGlobals + count;
  int k = 0;
  // The list from the hint's place (and round), the same members as in its order, so the same
  // distance: a member is left out only where it lies no nearer than the nearest so far. The
  // place of the listed member that gave `best` is the next hint. NOTE: a hint only in its own
  // cell: another cell's member, evaluated first, may lie nearer than this cell's bound by its
  // box alone, which would then be the result (a shorter step). And no extra turn of the loop
  // for it: on llvmpipe, the hint evaluated first and passed over in the list took longer than
  // the list alone.
#if defined(SDF_GRID_HINT) && !defined(SDF_GRID_PREFETCH)
  int start = gGridHintCell == cellIndex ? gGridHint : 0;
#else
  const int start = 0;
#endif
  int place = -1, memberPlace = -1, bestPlace = -1;
#if defined(SDF_GRID_LIST_PROBE) && !defined(SDF_GRID_NO_BALLS) && !defined(SDF_GRID_HINT) && !defined(SDF_GRID_PREFETCH)
  // RAYMARCH_GRID_LIST_PROBE=on (a probe): the cell's ball-nearest one-record member taken
  // first, so that the nearest so far is near from the start; then the list in its order
  // without it. The same minimum (an exact tie may take the other member's material).
  int listProbe = -1, pre = -1;
  {
    float nearestA = 3.0e38;
    for (int j = 0; j < count; ++j) {
      uvec2 e = gridEntries[offset + uint(j)];
      if ((e.y & GRID_ENTRY_HEAD) != 0u || e.y != e.x + 1u) continue;
      vec4 ball = gridBalls[e.x];
      float a = length(pWorld - ball.xyz) - ball.w;
      if (a < nearestA) {
        nearestA = a;
        listProbe = uGridGlobals + j;
      }
    }
    pre = listProbe;
  }
#define GRID_LIST_PROBE
#endif
#ifdef GRID_SIMD_COUNTS
  {
    // The same cell for all: the low 8 bits of its index alike (the group votes compare
    // booleans alone; cells that differ only above them are rare among neighbours).
    bool sameCell = true;
    for (int b = 0; b < 8; ++b) {
      bool same = allInvocationsEqualARB(((cellIndex >> b) & 1) != 0);
      sameCell = sameCell && same;
    }
    uint lanes = activeThreadsNV();
    ++gGridSimd[0];
    if (gl_ThreadInWarpNV == uint(findLSB(lanes))) {
      ++gGridSimd[4];
      gGridSimd[5] += uint(bitCount(lanes));
      if (sameCell) ++gGridSimd[1];
    }
  }
#endif
  bool bvh = false;
  int top = 0;
  uint leaf = 0u, leafEnd = 0u;
  float lower = CULLED_DISTANCE;
#if !defined(SDF_SHARED_STACK) || defined(SDF_LOCAL_BVH_STACK)
  uint bvhStack[GRID_BVH_STACK];
#endif
  // The running value of the member being evaluated, taken into `best` when the next member
  // begins. A chain's records (GRID_ENTRY_HEAD) follow in the loop one by one (its primitives,
  // chainNext up to chainEnd), each combined into it.
  float value = CULLED_DISTANCE;
  uint valueWord = NO_MATERIAL;
  int chainStart = 0, chainNext = 0, chainEnd = 0;
  uint chainMask = 0u;  // a masked chain's primitives still to walk (GRID_ENTRY_MASKED)
#if !defined(SDF_GRID_NO_MASKED) && !defined(SDF_GRID_NO_PROBE)
  // The nearest-first walk: the ball-nearest primitive chainProbe evaluated first, then
  // chainRest (the chain's mask) decides: the primitives after the probe, or all of them.
  uint chainRest = 0u;
  int chainProbe = 0;
  float chainPrefix = 0.0;  // the least ball bound (|p - c| - w) of the primitives before it
#endif
#ifdef SDF_GRID_PREFETCH
  // RAYMARCH_GRID_PREFETCH=on: the list's next entry loaded as the one before it is taken, so
  // that its load overlaps that member's evaluation instead of coming before its record's.
  uvec2 nextEntry = listed > 0 ? gridEntries[uGridGlobals > 0 ? 0u : offset] : uvec2(0u);
#endif
  for (;;) {
    uvec2 range;
#ifdef GRID_SIMD_COUNTS
    {
      uint lanes = activeThreadsNV();
      ++gGridSimd[2];
      if (gl_ThreadInWarpNV == uint(findLSB(lanes))) ++gGridSimd[6];
      if (bvh) ++gGridSimd[3];
    }
#endif
#if !defined(SDF_GRID_NO_MASKED) && !defined(SDF_GRID_NO_PROBE)
    if (chainMask == 0u && chainRest != 0u) {
      // The probe's value d is in. Each primitive i before it has d_i >= A_i + k (A_i its ball
      // bound |p - c| - w, k the chain's one reach; the first's ball holds it too), and their
      // fold lies less than k below their least d_i (scene_grid.h): where A_i >= d + k for all
      // of them, the fold meets the probe more than k above d, so that it is d there, and the
      // walk goes on after the probe. Else from the chain's start (the probe again in turn).
      // NOTE: the slack covers the floats' rounding of the balls and of the fold.
      float k = nodes[chainStart + 2 * chainProbe - 1].extra.y;
      bool prefixOut = chainPrefix >= value + k + 1e-5 * (abs(value) + k + abs(chainPrefix)) + 1e-6;
      chainMask = prefixOut ? chainRest & ~((2u << uint(chainProbe)) - 1u) : chainRest;
      if (!prefixOut) {
        value = CULLED_DISTANCE;
        valueWord = NO_MATERIAL;
      }
      chainRest = 0u;
    }
#endif
    bool link = chainMask != 0u || chainNext < chainEnd;
    if (link) {
      // After the chain's first primitive the next; after any other, its operator between.
      // A masked chain's m-th primitive: its first, or 2m - 1 records after it. (With
      // SDF_GRID_NO_MASKED chainMask stays 0, and the compiler folds it away.)
      int m = findLSB(chainMask);
      range = uvec2(chainMask != 0u ? chainStart + max(2 * m - 1, 0) : chainNext);
      chainNext += chainMask != 0u ? 0 : (chainNext == chainStart ? 1 : 2);
      chainMask &= chainMask - 1u;
    }
#ifdef GRID_LIST_PROBE
    else if (pre >= 0 || k < listed) {
      if (pre < 0 && k == listProbe) ++k;  // taken first
      place = pre >= 0 ? pre : k;
      if (pre >= 0) pre = -1; else ++k;
      if (place >= listed) continue;  // the probe was the list's last: on to its end
      range = gridEntries[place < uGridGlobals ? uint(place) : offset + uint(place - uGridGlobals)];
    }
#endif
    else if (k < listed) {
#ifdef SDF_GRID_PREFETCH
      range = nextEntry;
      ++k;
      if (k < listed) nextEntry = gridEntries[k < uGridGlobals ? uint(k) : offset + uint(k - uGridGlobals)];
#else
      place = k + start < listed ? k + start : k + start - listed;
      range = gridEntries[place < uGridGlobals ? uint(place) : offset + uint(place - uGridGlobals)];
      ++k;
#endif
    } else {
      if (!bvh) {
        // NOTE: the list's last value folded here, before the BVH's test reads `best` (a
        // value is otherwise taken when the next member begins).
        if (value < best) {
          best = value;
          bestWord = valueWord;
          bestPlace = memberPlace;
        }
        value = CULLED_DISTANCE;
#ifdef SDF_GRID_NO_SHADOW_BVH
        break;  // RAYMARCH_GRID_SHADOW_BVH=off: the cell's bound alone (an A/B of the BVH's cost)
#endif
        if (!(bound < best && bound < gGuardMinimum)) break;
        bvh = true;
        BVH_STACK(top++) = 0u;
      }
      // Down the BVH to the next leaf within reach: boxes no nearer than the best so far
      // are passed over, those beyond res t/k (or past the stack's depth) give the bound.
      while (leaf == leafEnd && top > 0) {
        uint n = BVH_STACK(--top);
        vec4 lo = gridBvh[n].lo, hi = gridBvh[n].hi;
        vec3 q = max(max(lo.xyz - pWorld, pWorld - hi.xyz), 0.0);
        float d = max(q.x, max(q.y, q.z));
        if (d >= best) continue;
        uint members = floatBitsToUint(hi.w);
        if (d >= gGuardMinimum || (members == 0u && top + 2 > GRID_BVH_STACK)) {
          lower = min(lower, d);
          continue;
        }
        uint first = floatBitsToUint(lo.w);
        if (members == 0u) {
          BVH_STACK(top++) = first;
          BVH_STACK(top++) = n + 1u;
          continue;
        }
        leaf = first;
        leafEnd = first + members;
      }
      if (leaf == leafEnd) break;
      range = gridBvhMembers[leaf++];
      place = -1;
    }
    if (!link) {  // a member begins: the last one's value is final
      if (value < best) {
        best = value;
        bestWord = valueWord;
        bestPlace = memberPlace;
      }
      value = CULLED_DISTANCE;
      memberPlace = place;
    }
    int i = int(range.x);
    if ((range.y & GRID_ENTRY_HEAD) != 0u) {
      // A chain. Its guard first, as the interpreter's: the chain is left out where its box
      // lies no nearer than the nearest so far, and its value is the box's distance where
      // that is beyond the guard's margin (and gGuardMinimum). Else its primitives follow.
      bool walk = true;
      chainStart = i;
      if (nodes[i].header.x == OP_GUARD) {
        chainStart = i + 1;
        vec4 lo = nodes[i].p0, hi = nodes[i].p1;
        if (lo.w >= 0.0) {
          float box = guardBoxDistance(lo, hi, pWorld);
          walk = box < best && box <= max(hi.w, gGuardMinimum);
          if (!walk && box < best) {
            value = box;
            valueWord = nodes[i].header.y | (uint(i) << OBJECT_SHIFT);
          }
        }
      }
      chainNext = chainStart;
#ifndef SDF_GRID_NO_MASKED
      bool masked = (range.y & GRID_ENTRY_MASKED) != 0u;
      chainMask = walk && masked ? range.y & GRID_CHAIN_MASK : 0u;
      chainEnd = walk && !masked ? int(range.y & ~GRID_ENTRY_HEAD) : chainStart;
#ifndef SDF_GRID_NO_PROBE
      // The balls of the primitives it walks: the nearest, A = |p - c| - w least, is its probe
      // (chainRest above) where it is not the first walked anyway.
      float nearest = 3.0e38, before = 3.0e38;
      int probe = 0;
      for (uint bits = chainMask; bits != 0u; bits &= bits - 1u) {
        int m = findLSB(bits);
        vec4 ball = gridBalls[chainStart + max(2 * m - 1, 0)];
        float a = length(pWorld - ball.xyz) - ball.w;
        if (a < nearest) {
          before = nearest;  // the least A of those before it
          nearest = a;
          probe = m;
        }
      }
      // The fold lies above the least A (each d_i >= A_i + k, the fold less than k below the
      // least d_i): where that reaches the nearest so far, the chain cannot lower it.
      if (nearest >= best) chainMask = 0u;
      if (chainMask != 0u && probe != findLSB(chainMask)) {
        chainRest = chainMask;
        chainProbe = probe;
        chainPrefix = before;
        chainMask = 1u << uint(probe);
      }
#endif
#else
      chainEnd = walk ? int(range.y & ~GRID_ENTRY_HEAD) : chainStart;
#endif
    } else if (link || range.y == range.x + 1u) {
      // A primitive: a one-record member (left out where its operand bound reaches no nearer
      // than the nearest so far), or a chain's (combined into the chain's value as the
      // interpreter combines a right operand into the top of its stack, walkRecords).
      // Its ball tested first (SceneGrid::balls: the operand bound in world terms, reach
      // included), so that a record left out is never read; two thirds of the primitives a
      // generated frame comes to are (llvmpipe, 2026-12-17). RAYMARCH_GRID_BALLS=off
      // (SDF_GRID_NO_BALLS): the record read and the ball tested in its own frame.
      float ceiling;
      bool near;
#ifdef SDF_GRID_NO_BALLS
      uvec4 header = nodes[i].header;
      vec4 extra = nodes[i].extra;
      vec3 q = nodePoint(i, pWorld);
      ceiling = link ? value + extra.y + 1e-5 * abs(value) : best;
#else
      vec4 ball = gridBalls[i];
      ceiling = link ? value + 1e-5 * abs(value) : best;
#endif
#ifdef SDF_GRID_CHAIN_OPERATORS
      // A chain's primitive that its operator (the next record) combines: never left out.
      bool combined = link && i != chainStart && nodes[i].extra.w <= 0.0;
      if (combined) ceiling = 3.0e38;
#endif
#ifdef SDF_GRID_NO_BALLS
      near = !primitiveBeyond(header.x, extra, q, ceiling);
#else
      near = length(pWorld - ball.xyz) - ball.w < ceiling;
#endif
      if (near) {
#ifndef SDF_GRID_NO_BALLS
        uvec4 header = nodes[i].header;
        vec4 extra = nodes[i].extra;
        vec3 q = nodePoint(i, pWorld);
#endif
        ++gPrimitiveEvaluations;
        float d = primitiveShape(header.x, q, nodes[i].p0, nodes[i].p1, header.z) * extra.x;
        uint word = header.y | (uint(i) << OBJECT_SHIFT);
#ifdef SDF_GRID_CHAIN_OPERATORS
        if (combined) {
          uvec4 combiner = nodes[i + 1].header;
          walkCombine(combiner.x, nodes[i + 1].p0.x, combiner.y, value, valueWord, d, word);
        } else
#endif
        {
          valueWord = value <= d ? valueWord : word;
          value = extra.y > 0.0 && link ? opSmoothMin(value, d, extra.y) : min(value, d);
        }
      }
    }
#ifndef SDF_GRID_NO_WALK
    else {
      value = memberDistance(range, pWorld, best, valueWord);
    }
#endif
  }
  if (value < best) {
    best = value;
    bestWord = valueWord;
    bestPlace = memberPlace;
  }
#ifdef SDF_GRID_HINT
  // A member the BVH found (place -1) need not be in this cell's list: no hint from it.
  gGridHint = bestPlace;
  gGridHintCell = bestPlace >= 0 ? cellIndex : -1;
#endif
  if (bvh) {
    gGridBound = lower < best;
    best = min(best, lower);
  } else {
    gGridBound = bound < best;
    best = gGridBound ? bound : best;
  }
  if (gGridBound) bestWord = NO_MATERIAL;
  material = bestWord & MATERIAL_MASK;
  object = bestWord >> OBJECT_SHIFT;
  return best;
}
#else
// Scene distance at p; `material` receives the nearest surface's material index and
// `object` the node record index (modulo 65536) of the primitive that gave the distance.
float sdfSceneDistance(vec3 pWorld, out uint material, out uint object) {
  uint word;
  float d = walkRecords(0, uNodeCount, pWorld, word);
  material = word & MATERIAL_MASK;
  object = word >> OBJECT_SHIFT;
  return d;
}
#endif
#endif
