// The scene as the compute shader reads it: plain records for std430 storage buffers.
//
//   raymarch::render::GpuScene gpu = raymarch::render::flattenScene(scene, /*t=*/1.0);
//   // gpu.nodes: the SDF tree in postfix order; the shader walks it with a small stack
//   glNamedBufferData(nodeBuffer, gpu.nodes.size() * sizeof(GpuNode), gpu.nodes.data(), ...);
//
// The layout never depends on the numbers in the scene, only on its structure, so a new
// time or parameter value re-uploads the buffers and never recompiles the shader.
#pragma once

#include <glm/glm.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace raymarch::render {

// Opcodes: keep in sync with shaders/sdf.lib.glsl (and the C++ twin, src/sdf/evaluate.cpp).
enum GpuOp : std::uint32_t {
  kOpSphere = 0,
  kOpBox = 1,
  kOpPlane = 2,
  kOpTorus = 3,
  kOpCapsule = 4,  // also the segment: radius 0
  kOpRoundedBox = 5,
  kOpBoxFrame = 6,
  kOpCappedTorus = 7,
  kOpLink = 8,
  kOpCylinder = 9,
  kOpCappedCylinder = 10,
  kOpRoundedCylinder = 11,
  kOpCappedCone = 12,
  kOpRoundCone = 13,
  kOpEllipsoid = 14,
  kOpOctahedron = 15,
  kOpPyramid = 16,
  kOpTriangularPrism = 17,
  kOpHexagonalPrism = 18,
  // Triangle and quad: objectFromWorld includes a frame with a at the origin, b on +x and
  // the plane of a, b and the next vertex as z = 0, so that their vertices fit p0 and p1.
  kOpTriangle = 19,  // p0 = (b.x, c.x, c.y, -)
  kOpQuad = 20,      // frame of a, b, d: p0 = (b.x, d.x, d.y, c.x), p1 = (c.y, c.z, -, -)
  kOpMandelbulb = 21,  // p0 = (power, iterations): a distance estimator
  kOpCustom = 22,      // header.z: function index (sceneCustom), header.w: bits of its
                       // declared Lipschitz bound; p0, p1: its parameters;
                       // extra.yzw: declared bounds half-size (< 0: unbounded)
  // Binary operators pop two values and push one; p0.x holds a parameter in world units.
  kOpUnion = 100,
  kOpMorph = 101,         // p0.x: factor in [0, 1]
  kOpIntersection = 102,
  kOpSubtraction = 103,   // first minus second
  kOpSmoothUnion = 104,   // p0.x: radius k (quadratic polynomial smooth min)
  kOpSmoothIntersection = 105,
  kOpSmoothSubtraction = 106,
  // Unary operators change the top of the stack in place.
  kOpOnion = 107,  // p0.x: thickness
  kOpRound = 108,  // p0.x: radius
  // Domain operators: a begin record before the child's records saves the point and moves
  // it into the node's frame (objectFromWorld, relative to the enclosing domain's frame, or
  // the world) and warps it there; the end record after them finishes the child's distance
  // (header.z: DomainKind), scales it back by extra.x and restores the point. Records inside
  // a domain have their transforms relative to the domain's frame.
  kOpDomainBegin = 110,
  kOpDomainEnd = 111,
  // Chamfer and round blends (after hg_sdf, the Mercury demogroup's SDF library): binary,
  // p0.x the radius in world units. Subtraction is the intersection with the negated second.
  kOpChamferUnion = 112,
  kOpChamferIntersection = 113,
  kOpChamferSubtraction = 114,
  kOpRoundUnion = 115,
  kOpRoundIntersection = 116,
  kOpRoundSubtraction = 117,
  // Acceleration (FlattenOptions::guards): a guard record before a subtree holds the
  // subtree's bounding box (p0.xyz lo, p1.xyz hi, in the point's current frame; p0.w < 0:
  // disabled) and header.z the index just past the subtree. Where the point is farther than
  // max(p1.w, the caller's minimum) from the box, the walk pushes that box distance, a lower
  // bound of the subtree's distance, and jumps over the subtree. Guards sit only where a
  // smaller value can only make the scene's distance smaller (no smooth blend, onion or
  // subtracted child above them), so every step stays safe.
  // header.w = kGuardCullable: the subtree's value reaches the root through unions alone, in
  // the world frame, so where a tile's camera rays cannot meet its box the renderer's cone
  // pre-pass may drop it for those rays (a union without one member is the same surface
  // along rays that never meet that member).
  kOpGuard = 120,
};
inline constexpr std::uint32_t kGuardCullable = 1u;

// header.z of domain records; p0 and p1 as noted (the same in both records).
enum DomainKind : std::uint32_t {
  kDomainElongate = 0,  // p0.xyz: half-lengths h; q = p - clamp(p, -h, h)
  kDomainRepeat = 1,    // p0.xyz: period (1 where unrepeated), p1.xyz: cells each side (0 there)
  kDomainMirror = 2,    // p0: unit normal, offset; the negative side shows the positive one
  kDomainSymmetry = 3,  // p0.xyz: 1 on the axes mirrored (p = abs(p))
  kDomainTwist = 4,     // p0.x: radians per unit along y; end record p1: the child's extent,
                        // a cylinder about y (radius, y min, y max)
  kDomainBend = 5,      // p0.x: radians per unit along x (bends in the xy plane); end record
                        // p1: the child's extent, a cylinder about z (radius, z min, z max)
  kDomainDisplace = 6,  // p0.x: Lipschitz bound L of the displacement, p0.y: its max |value|;
                        // header.w: displacement index (the generated function sceneDisplace_N)
};


inline constexpr std::uint32_t kGpuNoMaterial = 0xffffffffu;
// Must match MAX_STACK and MAX_DOMAINS in the shader.
inline constexpr int kGpuMaxStack = 16;
inline constexpr int kGpuMaxDomains = 8;
// Repetition limit packed for "infinite" (round(p / period) never gets near it).
inline constexpr float kGpuUnlimited = 1e9f;
// The shader packs a material index into 16 bits beside the primitive's record index.
inline constexpr std::size_t kGpuMaxMaterials = 65536;

struct GpuNode {
  glm::uvec4 header{0u};       // x: opcode, y: material, z/w: domain records (see DomainKind)
  glm::vec4 p0{0.0f};
  glm::vec4 p1{0.0f};
  glm::vec4 objectFromWorld[3] = {glm::vec4(1, 0, 0, 0), glm::vec4(0, 1, 0, 0),
                                  glm::vec4(0, 0, 1, 0)};
  // x: distance scale. Primitives but custom ones (FlattenOptions::operandBounds): z the
  // object-space radius of a ball holding the shape (sdf::objectRadius; 0: none); w 1 where
  // the record is the right operand of the union or smooth union record after it, y then
  // that operator's reach (0, or the smooth union's radius k). The walk combines such a
  // primitive into the top of its stack itself, and leaves it out wherever
  // (|q| - z) * x >= a + y, a the left operand: there it cannot change the result
  // (min(a, b) = a; the quadratic smooth min equals min once |a - b| >= k).
  glm::vec4 extra{1.0f, 0.0f, 0.0f, 0.0f};
};
static_assert(sizeof(GpuNode) == 112);

struct GpuMaterial {
  glm::vec4 color{0.0f};    // a: reflectivity (0: matte)
  glm::vec4 pattern{0.0f};  // x: pattern type (scene::PatternType), y: size, z: specular scale,
                            // w: shininess (< 0: the light's)
  glm::vec4 colorB{0.0f};   // the pattern's second colour; w: stripes axis
};
static_assert(sizeof(GpuMaterial) == 48);

struct GpuPointLight {
  glm::vec4 position{0.0f};  // w: 1 point light; 0 directional, xyz the unit vector towards it
  glm::vec4 color{0.0f};  // rgb: colour times intensity, a: diffuse strength
  glm::vec4 ambient{0.0f};
  glm::vec4 specular{0.0f};
  glm::vec4 attenuation{0.0f};
};
static_assert(sizeof(GpuPointLight) == 80);

// One member of the scene's top-level union (see render::topLevelMembers): its records
// [begin, end), a guard before them included, and its box as sdf::Bounds gives it (an
// infinite coordinate where it is unbounded).
struct GpuMember {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
  glm::vec3 lo{0.0f};
  glm::vec3 hi{0.0f};
  // A smooth union member with one plane among its children (a floor that shapes melt into):
  // the plane's record, the blend radius (world units) and the other children's box. Farther
  // than the radius beyond the plane's distance from that box, the member's distance is the
  // plane's (the polynomial smooth minimum is the minimum where its operands differ by the
  // radius or more): render::findGroundPlane's ground plane.
  struct Blend {
    bool found = false;
    std::uint32_t plane = 0;
    float radius = 0.0f;
    glm::vec3 lo{0.0f}, hi{0.0f};
    // The others' slack and stretch, for their box grown by the radius (sdf::Slack).
    float slack = 0.0f;
    float stretch = 1.0f;
  };
  Blend blend;
  // How far below the distance dist to its box (lo, hi) the member's distance f may be
  // (sdf::Slack, from sdf::BoundsWalker): f >= (dist - slack) / stretch wherever dist >=
  // slack. slack 0 and stretch 1 where every record's distance is exact or no nearer than its
  // box (exact primitives, unions, morphs, subtractions, elongation, repetition, mirrors,
  // twist and bend); blends, rounding and onions add to the slack, an ellipsoid, an
  // intersection and a displacement stretch it (src/sdf/bounds.cpp has the rules);
  // GroundPlane::kFar where some value is an estimate that may be far below the true distance
  // (the Mandelbulb, a custom function).
  float slack = 0.0f;
  float stretch = 1.0f;
  // Whether its box is finite (a plane's is not).
  bool bounded() const {
    return std::isfinite(lo.x) && std::isfinite(lo.y) && std::isfinite(lo.z) && std::isfinite(hi.x) &&
           std::isfinite(hi.y) && std::isfinite(hi.z);
  }
};

struct GpuScene {
  std::vector<GpuNode> nodes;
  // Filled with guards and no hierarchy (FlattenOptions), which is what the members' grid
  // (render::buildSceneGrid) takes: the boxes come from the flattening's own bounds.
  std::vector<GpuMember> members;
  std::vector<GpuMaterial> materials;
  std::vector<GpuPointLight> lights;
  int maxStackDepth = 0;
  // Displacement expressions (index: header.w of displace records; the shader runs their
  // generated GLSL) and the values of t and the parameters at flattening, for the C++
  // evaluator: variables t, parameters..., then x, y, z.
  std::vector<expr::Expression> displacements;
  std::vector<double> variables;
  // The scene's GLSL (shaders/scene.lib.glsl's replacement): depends on the structure only.
  std::string shaderCode;
  // Per custom function: "file:line:column: function 'name'", for the C++ evaluator's error.
  std::vector<std::string> customFunctions;
};

// Flattens the scene tree at time t: transforms are composed down the tree into each
// primitive's objectFromWorld, materials are inherited, n-ary operators become binary chains
// (stack depth stays at tree depth + 1), unary ones follow their child. Throws
// scene::SceneError if the tree is too deep
// or the scene has more than kGpuMaxMaterials materials.
struct FlattenOptions {
  bool guards = false;     // the accelerated walk: bounding-box guards on subtrees
  int minPrimitives = 4;   // the smallest subtree a guard is worth its box test for
  // With guards: wide unions regrouped into a hierarchy of guarded groups by their boxes.
  // Off for a compiled walk (render::compiledWalkCode), whose code must not depend on where
  // the primitives are.
  bool hierarchy = true;
  // With guards: each primitive record gets its bounding radius, and where it is a union's or
  // smooth union's right operand that operator's reach (GpuNode::extra), so that the walk
  // combines it in one step and skips it where it cannot change the result: exact, the same
  // distance and material. NOTE: measured 1.32x to 1.51x faster on an NVIDIA H100 at 100 to
  // 100 000 generated primitives (2026-12-16, call 5 in docs/performance.md).
  bool operandBounds = true;
  // Threads for the top-level union's chain of unions (without a hierarchy): each flattens
  // parts of it, the same records as one thread's. 1: the caller's alone; 0: the machine's, at
  // most 8 (render::prepareScene's for large scenes).
  int threads = 1;
};

GpuScene flattenScene(const scene::Scene& scene, double timeSeconds, const FlattenOptions& options = {});

// The primitive records among the flattened ones (guards and operators are not primitives):
// a scene's size, as `bench` reports it and Acceleration::cameraPass's threshold reads it.
std::size_t primitiveRecords(const GpuScene& gpu);

// A ground plane (Acceleration::planeMarch): the one unbounded member of the top-level union
// (GpuScene::members: a flattening with guards and no hierarchy) other than infinite
// cylinders, a plane record, where the scene's distance is the minimum of its members' (every
// record outside them a union or a union's guard). Its
// world distance dot(plane.xyz, p) + plane.w, its material and object word as the shader
// packs them (material | record << 16), the box of every other member, and those members in
// up to kMaxBoxes boxes: one each where there are that many or fewer, else binned by their
// boxes' centres (the whole box cut into kMaxBoxes cells, each axis in 1, 2, 4 or 8, the
// longest first), each bin's box that of its members. A ray clear of them all is clear of
// every member; between sparse members (the reference scene's) they leave most of the whole
// box's space out. Infinite cylinders may be members too: each its own box, kFar on the axes
// it runs along (the bounded members then binned in the slots left).
struct GroundPlane {
  static constexpr int kMaxBoxes = 8;
  // "Unbounded" in a box: finite, so that the shader's slab arithmetic stays finite.
  static constexpr float kFar = 1e15f;
  bool found = false;
  glm::vec4 plane{0.0f};
  std::uint32_t word = 0;
  std::uint32_t record = 0;  // the plane's record
  glm::vec3 lo{0.0f}, hi{0.0f};
  int boxCount = 0;
  std::array<glm::vec3, kMaxBoxes> boxLo{}, boxHi{};
  // Per box the largest GpuMember::slack and stretch of its members (walls and cylinders: 0, 1).
  std::array<float, kMaxBoxes> boxSlack{};
  std::array<float, kMaxBoxes> boxStretch{1, 1, 1, 1, 1, 1, 1, 1};
};
GroundPlane findGroundPlane(const GpuScene& gpu);
// The same into `out`, whose record lists keep their memory: a rebuild per edit then touches
// no fresh pages (at 100 000 primitives, tens of milliseconds of page faults on a VM).
void flattenScene(const scene::Scene& scene, double timeSeconds, const FlattenOptions& options, GpuScene& out);

// The scene's generated GLSL, in place of shaders/scene.lib.glsl: the variables buffer,
// sceneDisplace(index, p) with one branch per displacement expression, and the scene's
// custom functions with sceneCustom(index, p, a, b) calling them. Each function's lines
// keep their scene-file (or .glsl file) line numbers through #line, as source string
// kCustomSourceString + index, so that a compile error names the line a user wrote.
inline constexpr int kCustomSourceString = 100;
inline constexpr int kGeneratedSourceString = 99;
std::string sceneShaderCode(const scene::Scene& scene);

// A shader compile error of the scene's code as a user reads it: "file:line: in GLSL
// function 'name': <the driver's message>" for the first error inside a custom function,
// followed by `details` (the driver's whole log and source excerpt).
std::string sceneCompileError(const scene::Scene& scene, const std::string& details);

// The program source `name` (an embedded shader) with `sceneCode` as its scene.lib.glsl and,
// unless empty, `walkCode` as its scene_walk.lib.glsl (render::compiledWalkCode).
std::string programSourceWithSceneCode(const std::string& name, const std::string& sceneCode,
                                       const std::string& walkCode = "");

// worldFromObject of one node's own transform at time t (translate * rotate * scale).
glm::mat4 nodeTransform(const scene::Scene& scene, const scene::Transform& transform,
                        double timeSeconds, float& scaleOut);

}  // namespace raymarch::render
