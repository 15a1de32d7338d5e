#include "viewer/orbit_camera.h"

#include <algorithm>
#include <cmath>

namespace raymarch::viewer {
namespace {

// Unit direction for yaw (0: -z, positive right) and pitch (positive up), as FlyCamera.
glm::vec3 direction(float yawDegrees, float pitchDegrees) {
  const float yaw = glm::radians(yawDegrees);
  const float pitch = glm::radians(pitchDegrees);
  return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
}

}  // namespace

OrbitCamera::OrbitCamera(const scene::Camera& start, float distance)
    : base_(start), distance_(std::max(distance, 1e-3f)) {
  const glm::vec3 f = glm::normalize(start.forward);
  yawDegrees_ = glm::degrees(std::atan2(f.x, -f.z));
  pitchDegrees_ = glm::degrees(std::asin(std::clamp(f.y, -1.0f, 1.0f)));
  target_ = start.position + f * distance_;
}

void OrbitCamera::drag(float dxPixels, float dyPixels) {
  yawDegrees_ += dxPixels * degreesPerPixel;
  pitchDegrees_ = std::clamp(pitchDegrees_ - dyPixels * degreesPerPixel, -89.0f, 89.0f);
}

void OrbitCamera::zoom(float steps) {
  distance_ = std::clamp(distance_ * std::pow(0.9f, steps), 1e-3f, 1e5f);
}

void OrbitCamera::setTarget(glm::vec3 target) { target_ = target; }

scene::Camera OrbitCamera::camera() const {
  scene::Camera c = base_;
  c.forward = direction(yawDegrees_, pitchDegrees_);
  c.position = target_ - c.forward * distance_;
  c.up = glm::vec3(0, 1, 0);
  return c;
}

}  // namespace raymarch::viewer
