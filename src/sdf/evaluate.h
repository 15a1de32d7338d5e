// The scene distance on the CPU: walks the same postfix GpuNode records as the shader
// (shaders/sdf.lib.glsl, sceneDistance) with the same distance functions (primitives.h), so
// CPU and GPU agree by construction of the data.
//
//   raymarch::render::GpuScene gpu = raymarch::render::flattenScene(scene, /*t=*/0.0);
//   float d = raymarch::sdf::distance(gpu, glm::vec3(0, 1, 0));
//   raymarch::sdf::Sample s = raymarch::sdf::evaluate(gpu, p);  // s.material: nearest's
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <stdexcept>

#include "render/gpu_scene.h"

namespace raymarch::sdf {

struct Sample {
  float distance = 0.0f;
  std::uint32_t material = 0;  // index into GpuScene::materials of the nearest surface
  std::uint32_t object = 0;    // node record index of the primitive that gave the distance
};

// A record's point in its own frame (its objectFromWorld rows applied), as the shader's nodePoint.
glm::vec3 objectPoint(const render::GpuNode& node, glm::vec3 pWorld);

// One primitive record's distance at a world-space point (scaled back to world units).
float primitiveDistance(const render::GpuNode& node, glm::vec3 pWorld);

// A scene with a custom GLSL function: only the shader can evaluate it.
class CpuUnsupported : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The whole scene at p, as the shader's sceneDistance(). An empty scene gives +infinity.
// Throws CpuUnsupported for a scene with custom GLSL functions (before evaluating anything).
// Twist, bend and displace divide their child's distance by their Lipschitz bound, as the
// shader does; `raw` skips that division (tests check the raw function against the bound).
// Guards (render::kOpGuard) skip a subtree where p is farther from its box than both the
// guard's margin and `guardMinimum` (the shader's gGuardMinimum: 0, or res t/k in soft-shadow rays).
Sample evaluate(const render::GpuScene& gpu, glm::vec3 p, bool raw = false, float guardMinimum = 0.0f);
float distance(const render::GpuScene& gpu, glm::vec3 p);


}  // namespace raymarch::sdf
