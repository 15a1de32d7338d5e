// The scene walk as the shader runs it: the opcode list that trims the record interpreter
// to a scene, and for small scenes the tree compiled into straight-line GLSL.
//
//   const render::GpuScene gpu = render::flattenScene(scene, t, {.guards = true, .hierarchy = false});
//   std::string defines = render::walkOpDefines(gpu);   // interpreter of these opcodes only
//   std::string walk = render::compiledWalkCode(gpu);   // or: the tree as code
//
// Both depend on the records' opcodes, domain kinds and subtree extents only (the structure),
// never on a number: each value is read from the node buffer where the walk needs it, so an
// edit that keeps the structure uploads buffers and compiles nothing.
#pragma once

#include <string>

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

// The largest scene (in primitives) the renderer compiles into its walk: above it the
// program would grow with the scene and its compile take too long, and the interpreter with
// the union hierarchy (which a compiled walk leaves out: it reorders records by their boxes,
// so a moved primitive would change the code) does better.
inline constexpr int kCompiledWalkMaxPrimitives = 32;

}  // namespace raymarch::render
