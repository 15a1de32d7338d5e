// The one-sphere scene against the closed-form ray-sphere intersection: hit mask, depth
// and normals, pixel by pixel.
#include <gtest/gtest.h>

#include <cmath>

#include "support/gl_test.h"

namespace raymarch {
namespace {

struct Ray {
  glm::vec3 origin;
  glm::vec3 dir;
};

// The same camera model as the shader, in double precision.
glm::dvec3 rayDirection(const scene::Camera& c, int width, int height, double px, double py) {
  const glm::dvec3 forward = glm::normalize(glm::dvec3(c.forward));
  const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(c.up)));
  const glm::dvec3 up = glm::cross(right, forward);
  const double shorter = std::min(width, height);
  const double u = (2.0 * px - width) / shorter;
  const double v = (2.0 * py - height) / shorter;
  return glm::normalize(u * right + v * up + forward * double(c.focalLength));
}

// Distance to the unit sphere at the origin, or -1 for a miss.
double intersectUnitSphere(glm::dvec3 o, glm::dvec3 d, double radius) {
  const double b = glm::dot(o, d);
  const double c = glm::dot(o, o) - radius * radius;
  const double disc = b * b - c;
  if (disc < 0.0) return -1.0;
  const double t = -b - std::sqrt(disc);
  return t > 0.0 ? t : -1.0;
}

// The scene's hit tolerance alone (the footprint hit test off: its own test is below).
TEST(Analytic, SphereHitMaskDepthAndNormalsMatchClosedForm) {
  scene::Scene scene = scene::loadScene(test::sourcePath("scenes/sphere.json"));
  constexpr int kSize = 64;
  render::Acceleration exact;
  exact.footprintHit = false;
  test::renderer().setAcceleration(exact);
  const test::Frame frame = test::renderScene(scene, kSize, kSize, 0.0);
  test::renderer().setAcceleration(render::Acceleration{});
  const double radius = scene.root.params[0].value;
  const glm::dvec3 origin(scene.camera.position);

  int compared = 0, hits = 0, silhouette = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      // A silhouette pixel is one whose corners disagree about hitting the sphere.
      int cornerHits = 0;
      for (int cy = 0; cy <= 1; ++cy)
        for (int cx = 0; cx <= 1; ++cx)
          cornerHits += intersectUnitSphere(origin, rayDirection(scene.camera, kSize, kSize, x + cx, y + cy),
                                            radius) > 0.0;
      if (cornerHits != 0 && cornerHits != 4) {
        ++silhouette;
        continue;
      }
      const glm::dvec3 dir = rayDirection(scene.camera, kSize, kSize, x + 0.5, y + 0.5);
      const double expected = intersectUnitSphere(origin, dir, radius);
      const float* s = &frame.surface[(static_cast<size_t>(y) * kSize + x) * 4];
      ++compared;
      if (expected < 0.0) {
        EXPECT_LT(s[3], 0.0f) << "pixel " << x << "," << y << " should miss";
        continue;
      }
      ++hits;
      ASSERT_GT(s[3], 0.0f) << "pixel " << x << "," << y << " should hit";
      EXPECT_NEAR(s[3], expected, 1e-3 * expected) << "depth at " << x << "," << y;
      const glm::dvec3 expectedNormal = glm::normalize(origin + dir * expected);
      const glm::dvec3 normal = glm::normalize(glm::dvec3(s[0], s[1], s[2]));
      const double angle = glm::degrees(std::acos(std::clamp(glm::dot(normal, expectedNormal), -1.0, 1.0)));
      EXPECT_LT(angle, 1.0) << "normal at " << x << "," << y;
    }
  }
  // The sphere must cover a real share of the image, and silhouettes stay a thin ring.
  EXPECT_GT(hits, kSize * kSize / 8);
  EXPECT_LT(silhouette, kSize * 4);
  EXPECT_EQ(compared + silhouette, kSize * kSize);
}

// The footprint hit test (render::Acceleration::footprintHit, the default) against the closed
// form: a ray through a pixel's centre hits where the surface comes within e t of it, e the
// share RenderSettings::hitFootprint (render::kFootprintHitShare by default) of the angle between neighbouring pixels along its
// direction, (2 / size) cos^2(theta) / f. So every ray that meets the sphere hits, at a point
// no farther than e t from it and no deeper than the surface; every ray that keeps more than
// e t (and a little) away from it at every t misses; between them is a ring a pixel wide at most.
// And the silhouette's grazing rays end sooner: fewer steps than with the test off.
TEST(Analytic, TheFootprintHitEndsRaysWithinItsShareOfThePixel) {
  scene::Scene scene = scene::loadScene(test::sourcePath("scenes/sphere.json"));
  constexpr int kSize = 64;
  render::Acceleration exact;
  exact.footprintHit = false;
  render::Renderer& r = test::renderer();
  r.setAcceleration(exact);
  test::renderScene(scene, kSize, kSize, 0.0);
  const double exactSteps = r.lastStats().meanStepsPerPixel;
  r.setAcceleration(render::Acceleration{});
  const test::Frame frame = test::renderScene(scene, kSize, kSize, 0.0);
  const double footprintSteps = r.lastStats().meanStepsPerPixel;
  EXPECT_LT(footprintSteps, 0.9 * exactSteps);

  const double radius = scene.root.params[0].value;
  const glm::dvec3 origin(scene.camera.position);
  const glm::dvec3 forward = glm::normalize(glm::dvec3(scene.camera.forward));
  const double focal = scene.camera.focalLength;
  int hits = 0, misses = 0, ring = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      SCOPED_TRACE(testing::Message() << "pixel " << x << "," << y);
      const glm::dvec3 dir = rayDirection(scene.camera, kSize, kSize, x + 0.5, y + 0.5);
      const double c = glm::dot(dir, forward);
      const double e = render::kFootprintHitShare * (2.0 / kSize) * c * c / focal;
      const float* s = &frame.surface[(static_cast<size_t>(y) * kSize + x) * 4];
      const double expected = intersectUnitSphere(origin, dir, radius);
      if (expected > 0.0) {
        ++hits;
        ASSERT_GT(s[3], 0.0f) << "a ray that meets the sphere hits";
        const double t = s[3];
        const double away = glm::length(origin + dir * t) - radius;
        EXPECT_LE(t, expected * (1.0 + 1e-5));
        EXPECT_LE(away, e * t + 1e-5);
        EXPECT_GE(away, -1e-4);
        continue;
      }
      // The least of |o + dir t| - r - e t over t (a fine sweep past the sphere's far side).
      double least = 1e30;
      for (int i = 0; i <= 20000; ++i) {
        const double t = 10.0 * i / 20000.0;
        least = std::min(least, glm::length(origin + dir * t) - radius - e * t);
      }
      if (least > 1e-4) {
        ++misses;
        EXPECT_LT(s[3], 0.0f) << "a ray that keeps clear of e t misses";
      } else {
        ++ring;
      }
    }
  }
  EXPECT_GT(hits, kSize * kSize / 8);
  EXPECT_GT(misses, kSize * kSize / 2);
  EXPECT_LT(ring, kSize * 2);  // the sphere's outline is about 2 pi 20 pixels long

  // The scene's hitFootprint sets the share: 0 is the test off (the exact image), and a larger
  // share ends the silhouette's rays sooner still.
  render::RenderSettings settings = scene.settings;
  settings.hitFootprint = 0.0f;
  const test::Frame none = test::renderScene(scene, kSize, kSize, 0.0, &settings);
  r.setAcceleration(exact);
  const test::Frame exactFrame = test::renderScene(scene, kSize, kSize, 0.0);
  r.setAcceleration(render::Acceleration{});
  EXPECT_EQ(none.surface, exactFrame.surface);
  EXPECT_EQ(none.color, exactFrame.color);
  settings.hitFootprint = 2.0f * render::kFootprintHitShare;
  test::renderScene(scene, kSize, kSize, 0.0, &settings);
  EXPECT_LT(r.lastStats().meanStepsPerPixel, footprintSteps);
}

}  // namespace
}  // namespace raymarch
