#include "render/camera.h"

#include <algorithm>

namespace raymarch::render {

CameraBasis cameraBasis(const scene::Camera& camera) {
  const glm::vec3 forward = glm::normalize(camera.forward);
  const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
  return {right, glm::cross(right, forward), forward};
}

glm::vec3 cameraRayDirection(const scene::Camera& camera, int width, int height, float px, float py) {
  const CameraBasis basis = cameraBasis(camera);
  const float shorter = static_cast<float>(std::min(width, height));
  const float u = (2.0f * px - static_cast<float>(width)) / shorter;
  const float v = (2.0f * py - static_cast<float>(height)) / shorter;
  return glm::normalize(u * basis.right + v * basis.up + basis.forward * camera.focalLength);
}

}  // namespace raymarch::render
