// Orbit camera: turns around a target point at a distance; drag to orbit, scroll to zoom.
//
//   raymarch::viewer::OrbitCamera orbit(scene.camera, /*distance=*/10.0f);
//   orbit.drag(dxPixels, dyPixels);
//   orbit.zoom(scrollSteps);
//   scene::Camera camera = orbit.camera();
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace raymarch::viewer {

class OrbitCamera {
 public:
  // Starts looking where `start` looks, with the target `distance` ahead of it.
  OrbitCamera(const scene::Camera& start, float distance);

  void drag(float dxPixels, float dyPixels);
  // Positive steps move closer; each step scales the distance by 0.9.
  void zoom(float steps);
  // Keeps the viewing direction and moves so that `target` is at the centre.
  void setTarget(glm::vec3 target);

  glm::vec3 target() const { return target_; }
  float distance() const { return distance_; }
  scene::Camera camera() const;

  float degreesPerPixel = 0.3f;

 private:
  scene::Camera base_;
  glm::vec3 target_{0.0f};
  float distance_ = 10.0f;
  float yawDegrees_ = 0.0f;
  float pitchDegrees_ = 0.0f;
};

}  // namespace raymarch::viewer
