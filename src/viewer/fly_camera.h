// The reference design's fly camera: WASD moves, the mouse turns (yaw and pitch).
//
//   raymarch::viewer::FlyCamera fly(scene.camera);
//   fly.move({forwardInput, rightInput}, dtSeconds);  // inputs in {-1, 0, 1}
//   fly.turn(mouseDx, mouseDy);
//   scene::Camera camera = fly.camera();
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace raymarch::viewer {

class FlyCamera {
 public:
  explicit FlyCamera(const scene::Camera& start);

  // `input.x` forward (+W, -S), `input.y` right (+D, -A). Diagonals move no faster than
  // straight moves: the input is normalised before scaling by speed and frame time.
  void move(glm::vec2 input, float dtSeconds);
  // Mouse motion in pixels; pitch is clamped short of straight up and down.
  void turn(float dxPixels, float dyPixels);

  scene::Camera camera() const;
  // Sets the view direction directly (pitch clamped as in turn()).
  void setAngles(float yawDegrees, float pitchDegrees);
  float yawDegrees() const { return yawDegrees_; }
  float pitchDegrees() const { return pitchDegrees_; }

  float speedUnitsPerSecond = 10.0f;
  float degreesPerPixel = 0.1f;

 private:
  glm::vec3 forward() const;

  scene::Camera base_;
  float yawDegrees_ = 0.0f;    // 0 looks down -z, positive turns right
  float pitchDegrees_ = 0.0f;  // positive looks up
};

}  // namespace raymarch::viewer
