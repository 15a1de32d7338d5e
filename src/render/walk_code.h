// The scene walk as the shader runs it: the opcode list that trims the record interpreter
// to a scene, and for small scenes the tree compiled into straight-line GLSL.
//
//   const render::GpuScene gpu = render::flattenScene(scene, t, {.guards = true, .hierarchy = false});
//   std::string defines = render::walkOpDefines(gpu);   // interpreter of these opcodes only
//   std::string walk = render::compiledWalkCode(gpu);   // or: the tree as code
//
// Both depend on the records' opcodes, domain kinds and subtree extents only (the structure),
// never on a number: each value is read from the node records where the walk needs it
// (WALK_RECORD: the storage buffer, or the same buffer as a uniform block), so an edit that
// keeps the structure uploads buffers and compiles nothing.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "render/gpu_scene.h"

namespace raymarch::render {

// "#define WALK_OPS_LISTED" and a WALK_OP_<opcode> / WALK_DOMAIN_<kind> line for each one the
// records hold (shaders/sdf.lib.glsl leaves the others out of the interpreter).
std::string walkOpDefines(const GpuScene& gpu);

// The records as one GLSL function sdfSceneDistance (shaders/scene_walk.lib.glsl's
// replacement, with WALK_COMPILED defined): every stack entry a variable, every guard an
// if/else around its subtree, every primitive a direct call of its distance function. The
// same distances, materials, objects and work counts as the interpreter.
std::string compiledWalkCode(const GpuScene& gpu);

// The members of the scene's top-level union whose shape is convex (the source skip): through
// the root's chain of union records but not into a guarded group (the members are the root
// union's, as the plane march's and the members' grid's); convex: a convex primitive (not the
// plane: the plane march's), or an intersection, morph or rounding of convex ones (no domain,
// onion, smooth or subtracting operation). A ray that leaves such a member's surface outwards
// never meets it again, so a reflection from it marches without it (gSkipMember in the
// shaders). Each: its records [first, last] (first its guard's where it has one) and its
// primitives' records, the objects that a hit on it reports.
// NOTE: not into groups: on an NVIDIA H100 (2026-12-25) the skip's selects in the 10 generated
// primitives (a guarded group) took that frame from 0.80 to 1.02 ms without a reflection that
// left one of them.
struct ConvexMember {
  std::size_t first = 0, last = 0;
  std::vector<std::size_t> primitives;
};
std::vector<ConvexMember> convexMembers(const GpuScene& gpu);

// The largest scene (in primitives) the renderer compiles into its walk: above it the
// program would grow with the scene and its compile take too long, and the interpreter with
// the union hierarchy (which a compiled walk leaves out: it reorders records by their boxes,
// so a moved primitive would change the code) does better.
inline constexpr int kCompiledWalkMaxPrimitives = 32;

// The most bytes of records (GpuNode) a compiled walk reads from a uniform block
// (SDF_WALK_RECORDS) rather than the storage buffer. Measured on an NVIDIA H100 (2026-12-25,
// bench/gpu_walk_records_sizes.sh): 1 456 bytes (the reference scene) 18% faster, 2 464 8%,
// 2 688 4% slower, 2 912 27% slower (most likely the SM's constant cache): 2 KiB stays short
// of that edge.
inline constexpr long kWalkRecordsMaxBytes = 2048;

}  // namespace raymarch::render
