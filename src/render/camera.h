// The camera model shared by the shader, the viewer and the tests: the ray through a point
// of the image, and the camera's orthonormal basis.
//
//   glm::vec3 dir = raymarch::render::cameraRayDirection(camera, 640, 480, 320.5f, 240.5f);
//   glm::vec3 hit = camera.position + dir * t;
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace raymarch::render {

struct CameraBasis {
  glm::vec3 right;
  glm::vec3 up;
  glm::vec3 forward;  // unit
};

CameraBasis cameraBasis(const scene::Camera& camera);

// Ray direction through image point (px, py) in pixels, origin at the bottom-left corner:
// normalize(uv.x*right + uv.y*up + forward*focalLength), uv in [-1,1] on the shorter axis.
glm::vec3 cameraRayDirection(const scene::Camera& camera, int width, int height, float px, float py);

}  // namespace raymarch::render
