#include "viewer/fly_camera.h"

#include <algorithm>
#include <cmath>

namespace raymarch::viewer {

FlyCamera::FlyCamera(const scene::Camera& start) : base_(start) {
  const glm::vec3 f = glm::normalize(start.forward);
  yawDegrees_ = glm::degrees(std::atan2(f.x, -f.z));
  pitchDegrees_ = glm::degrees(std::asin(std::clamp(f.y, -1.0f, 1.0f)));
}

glm::vec3 FlyCamera::forward() const {
  const float yaw = glm::radians(yawDegrees_);
  const float pitch = glm::radians(pitchDegrees_);
  return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
}

void FlyCamera::move(glm::vec2 input, float dtSeconds) {
  if (glm::length(input) < 1e-6f) return;
  const glm::vec2 direction = glm::normalize(input);
  const glm::vec3 f = forward();
  const glm::vec3 right = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
  base_.position += (f * direction.x + right * direction.y) * speedUnitsPerSecond * dtSeconds;
}

void FlyCamera::turn(float dxPixels, float dyPixels) {
  yawDegrees_ += dxPixels * degreesPerPixel;
  pitchDegrees_ = std::clamp(pitchDegrees_ - dyPixels * degreesPerPixel, -89.0f, 89.0f);
}

void FlyCamera::setAngles(float yawDegrees, float pitchDegrees) {
  yawDegrees_ = yawDegrees;
  pitchDegrees_ = std::clamp(pitchDegrees, -89.0f, 89.0f);
}

scene::Camera FlyCamera::camera() const {
  scene::Camera c = base_;
  c.forward = forward();
  c.up = glm::vec3(0, 1, 0);
  return c;
}

}  // namespace raymarch::viewer
