// Conservative world-space axis-aligned boxes of primitives, for culling.
//
//   raymarch::sdf::Bounds b = raymarch::sdf::primitiveBounds(gpu.nodes[i]);
//   if (!b.infinite() && !b.contains(p)) ...  // p is off this primitive's surface
//
// Computed from a flattened record (its packed parameters and objectFromWorld), so they
// describe exactly what the shader evaluates. Planes and infinite cylinders are infinite.
#pragma once

#include <glm/glm.hpp>

#include <limits>

#include "render/gpu_scene.h"

namespace raymarch::sdf {

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

struct Bounds {
  glm::vec3 lo{-kInfinity};
  glm::vec3 hi{kInfinity};

  static Bounds everything() { return {}; }
  bool infinite() const;
  bool contains(glm::vec3 p, float slack = 0.0f) const;
};

// The box holding the primitive's surface and inside (operators: everything).
Bounds primitiveBounds(const render::GpuNode& node);

}  // namespace raymarch::sdf
