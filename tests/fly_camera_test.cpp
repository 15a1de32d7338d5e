// The fly camera: speed in units per second, diagonals no faster, mouse turns.
#include <gtest/gtest.h>

#include "viewer/fly_camera.h"

namespace raymarch {
namespace {

TEST(FlyCamera, MovesTenUnitsPerSecondScaledByFrameTime) {
  viewer::FlyCamera fly(scene::Camera{});
  fly.move({1, 0}, 0.5f);
  EXPECT_NEAR(fly.camera().position.z, -5.0f, 1e-5f);
  fly.move({0, 1}, 0.1f);  // D: to the right, +x when looking down -z
  EXPECT_NEAR(fly.camera().position.x, 1.0f, 1e-5f);
}

TEST(FlyCamera, DiagonalIsNoFasterThanStraight) {
  viewer::FlyCamera fly(scene::Camera{});
  fly.move({1, 1}, 1.0f);
  EXPECT_NEAR(glm::length(fly.camera().position), 10.0f, 1e-4f);
}

TEST(FlyCamera, MouseTurnsYawAndClampsPitch) {
  viewer::FlyCamera fly(scene::Camera{});
  fly.turn(900.0f, 0.0f);  // 0.1 degree per pixel: 90 degrees right
  EXPECT_NEAR(fly.camera().forward.x, 1.0f, 1e-5f);
  fly.turn(0.0f, -10000.0f);  // far up: clamped short of vertical
  EXPECT_NEAR(fly.pitchDegrees(), 89.0f, 1e-4f);
  EXPECT_LT(fly.camera().forward.y, 1.0f);
}

TEST(FlyCamera, SetAnglesPointsTheCamera) {
  viewer::FlyCamera fly(scene::Camera{});
  fly.setAngles(-90.0f, 0.0f);  // left: -x
  EXPECT_NEAR(fly.camera().forward.x, -1.0f, 1e-5f);
  fly.setAngles(0.0f, 120.0f);  // clamped
  EXPECT_FLOAT_EQ(fly.pitchDegrees(), 89.0f);
}

TEST(FlyCamera, StartsFromTheSceneCamera) {
  scene::Camera start;
  start.forward = glm::normalize(glm::vec3(1, 0, -1));
  viewer::FlyCamera fly(start);
  EXPECT_NEAR(fly.yawDegrees(), 45.0f, 1e-4f);
  EXPECT_NEAR(glm::dot(fly.camera().forward, start.forward), 1.0f, 1e-5f);
}

}  // namespace
}  // namespace raymarch
