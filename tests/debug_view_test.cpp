// Debug views and frame statistics: each view against what it claims to show, the heat maps
// decoded back to the counts, and the counters cleared between frames. The exact accounting
// (every ray at least one step, a hit's 6 normal evaluations) is the naive path's: the
// accelerated one starts camera rays at their tile's cone distance (a tile of sky takes no
// steps) and adds the cone pre-pass's evaluations, which its Cost view shares among the
// tile's pixels (checked here too).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/gl_test.h"

namespace raymarch {
namespace {

using render::DebugView;

constexpr int kSize = 33;  // odd: the middle pixel's centre is on the optical axis

glm::vec3 colorAt(const test::Frame& frame, int x, int y) {
  const float* c = &frame.color[(static_cast<size_t>(y) * frame.width + x) * 4];
  return {c[0], c[1], c[2]};
}

float depthAt(const test::Frame& frame, int x, int y) {
  return frame.surface[(static_cast<size_t>(y) * frame.width + x) * 4 + 3];
}

// The pixel whose camera ray passes nearest `world` (the shader's camera model).
glm::ivec2 project(const scene::Camera& c, int width, int height, glm::vec3 world) {
  const glm::vec3 forward = glm::normalize(c.forward);
  const glm::vec3 right = glm::normalize(glm::cross(forward, c.up));
  const glm::vec3 up = glm::cross(right, forward);
  const glm::vec3 d = world - c.position;
  const float depth = glm::dot(d, forward);
  const float shorter = static_cast<float>(std::min(width, height));
  const float u = glm::dot(d, right) / depth * c.focalLength;
  const float v = glm::dot(d, up) / depth * c.focalLength;
  return {static_cast<int>(std::floor((u * shorter + width) / 2)),
          static_cast<int>(std::floor((v * shorter + height) / 2))};
}

// Inverts the heat-map ramp: the x in [0, 1] whose colour is nearest `c`.
float heatmapValue(glm::vec3 c) {
  const glm::vec3 stops[5] = {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  float best = 0.0f, bestError = 1e9f;
  for (int segment = 0; segment < 4; ++segment) {
    const glm::vec3 along = stops[segment + 1] - stops[segment];
    const float f = std::clamp(glm::dot(c - stops[segment], along), 0.0f, 1.0f);
    const float error = glm::length(stops[segment] + f * along - c);
    if (error < bestError) {
      bestError = error;
      best = (static_cast<float>(segment) + f) / 4.0f;
    }
  }
  return best;
}

struct Rendered {
  test::Frame frame;
  render::FrameStats stats;
};

Rendered renderView(const scene::Scene& scene, render::RenderSettings settings, DebugView view) {
  settings.view = view;
  test::Frame frame = test::renderScene(scene, kSize, kSize, 0.0, &settings);
  return {std::move(frame), test::renderer().lastStats()};
}

Rendered renderView(const scene::Scene& scene, DebugView view) {
  return renderView(scene, scene.settings, view);
}

// The naive renderer for the duration of a test (the accelerated one is the default).
struct NaiveRenderer {
  NaiveRenderer() { test::renderer().setAccelerated(false); }
  ~NaiveRenderer() { test::renderer().setAccelerated(true); }
  NaiveRenderer(const NaiveRenderer&) = delete;
  NaiveRenderer& operator=(const NaiveRenderer&) = delete;
};

int countHits(const test::Frame& frame) {
  int hits = 0;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) hits += depthAt(frame, x, y) > 0.0f ? 1 : 0;
  return hits;
}

scene::Scene sphereScene() { return scene::loadScene(test::sourcePath("scenes/sphere.json")); }

TEST(DebugView, NamesRoundTripAndUnknownNamesAreRejected) {
  for (DebugView view : render::kDebugViews)
    EXPECT_EQ(render::parseDebugView(render::debugViewName(view)), view)
        << render::debugViewName(view);
  EXPECT_STREQ(render::debugViewName(DebugView::ObjectId), "object-id");
  EXPECT_STREQ(render::debugViewName(DebugView::Shaded), "shaded");
  EXPECT_EQ(render::parseDebugView("cost"), DebugView::Cost);
  EXPECT_EQ(render::parseDebugView("objectid"), std::nullopt);
  EXPECT_EQ(render::parseDebugView("Normals"), std::nullopt);
  EXPECT_EQ(render::parseDebugView(""), std::nullopt);
  EXPECT_EQ(render::RenderSettings{}.view, DebugView::Shaded);
}

TEST(DebugView, HeatmapRampHasTheDocumentedStops) {
  EXPECT_EQ(render::heatmapColor(0.0f), glm::vec3(0, 0, 1));
  EXPECT_EQ(render::heatmapColor(0.25f), glm::vec3(0, 1, 1));
  EXPECT_EQ(render::heatmapColor(0.5f), glm::vec3(0, 1, 0));
  EXPECT_EQ(render::heatmapColor(0.75f), glm::vec3(1, 1, 0));
  EXPECT_EQ(render::heatmapColor(1.0f), glm::vec3(1, 0, 0));
  EXPECT_EQ(render::heatmapColor(0.125f), glm::vec3(0, 0.5f, 1));
  EXPECT_EQ(render::heatmapColor(-3.0f), glm::vec3(0, 0, 1));
  EXPECT_EQ(render::heatmapColor(7.0f), glm::vec3(1, 0, 0));
  EXPECT_EQ(render::heatmapColor(std::nanf("")), glm::vec3(0, 0, 1));
  for (float x = 0.0f; x <= 1.0f; x += 1.0f / 64)
    EXPECT_NEAR(heatmapValue(render::heatmapColor(x)), x, 1e-6f) << x;

  render::RenderSettings settings;
  settings.maxSteps = 100;
  EXPECT_EQ(render::heatmapFullScale(settings, DebugView::Steps), 100);
  EXPECT_EQ(render::heatmapFullScale(settings, DebugView::Cost),
            100 * render::kCostEvaluationsPerStep);
  settings.heatmapMaxSteps = 30;
  EXPECT_EQ(render::heatmapFullScale(settings, DebugView::Steps), 30);
  EXPECT_EQ(render::heatmapFullScale(settings, DebugView::Normals), 0);
}

TEST(DebugView, NormalsAreTheSurfaceNormalsUnencodedAndTheSkyIsBlack) {
  const scene::Scene scene = sphereScene();
  const Rendered r = renderView(scene, DebugView::Normals);
  const glm::vec3 centre = colorAt(r.frame, kSize / 2, kSize / 2);
  EXPECT_NEAR(centre.r, 0.5f, 0.02f);
  EXPECT_NEAR(centre.g, 0.5f, 0.02f);
  EXPECT_NEAR(centre.b, 1.0f, 0.02f);
  EXPECT_EQ(colorAt(r.frame, 0, 0), glm::vec3(0.0f));
  EXPECT_EQ(colorAt(r.frame, kSize - 1, kSize - 1), glm::vec3(0.0f));
  // Written as is: no gamma between the surface image's normal and the colour.
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      if (depthAt(r.frame, x, y) < 0.0f) continue;
      const float* s = &r.frame.surface[(static_cast<size_t>(y) * kSize + x) * 4];
      const glm::vec3 expected = glm::vec3(s[0], s[1], s[2]) * 0.5f + 0.5f;
      ASSERT_LT(glm::length(colorAt(r.frame, x, y) - expected), 1e-6f) << x << "," << y;
    }
  EXPECT_GT(countHits(r.frame), kSize * kSize / 10);
}

TEST(DebugView, DepthIsBrighterNearerOnTheDocumentedLogScale) {
  const scene::Scene scene = sphereScene();
  const Rendered r = renderView(scene, DebugView::Depth);
  const int y = kSize / 2;
  int edge = kSize / 2;
  while (edge + 1 < kSize && depthAt(r.frame, edge + 1, y) > 0.0f) ++edge;
  ASSERT_GT(edge, kSize / 2 + 2) << "the sphere should span several pixels";
  const float centre = colorAt(r.frame, kSize / 2, y).r;
  const float rim = colorAt(r.frame, edge, y).r;
  EXPECT_GT(centre, rim + 0.01f);
  const float t = depthAt(r.frame, kSize / 2, y);
  const float expected = 1.0f - std::log(1.0f + t) / std::log(1.0f + scene.settings.maxDistance);
  EXPECT_NEAR(centre, expected, 1e-5f);
  EXPECT_EQ(colorAt(r.frame, 0, 0), glm::vec3(0.0f));
}

TEST(DebugView, StepsSeparateHitsFromMissesAndDecodeToTheStatistics) {
  const NaiveRenderer naive;
  const scene::Scene scene = sphereScene();
  const Rendered r = renderView(scene, DebugView::Steps);
  EXPECT_NE(colorAt(r.frame, kSize / 2, kSize / 2), colorAt(r.frame, 0, 0));
  EXPECT_GT(r.stats.meanStepsPerPixel, 1.0);
  EXPECT_LT(r.stats.meanStepsPerPixel, scene.settings.maxSteps);
  // Without AA each pixel is one camera ray: the decoded map's mean is the counter's.
  double sum = 0.0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const float value = heatmapValue(colorAt(r.frame, x, y));
      ASSERT_LT(value, 1.0f) << "clamped at " << x << "," << y;
      sum += value * scene.settings.maxSteps;
    }
  EXPECT_NEAR(sum / (kSize * kSize), r.stats.meanStepsPerPixel, 1e-3 * r.stats.meanStepsPerPixel);

  // Every ray makes at least one step, so a full scale of 1 is red everywhere.
  render::RenderSettings settings = scene.settings;
  settings.heatmapMaxSteps = 1;
  const Rendered saturated = renderView(scene, settings, DebugView::Steps);
  EXPECT_EQ(colorAt(saturated.frame, 0, 0), glm::vec3(1, 0, 0));
  EXPECT_EQ(colorAt(saturated.frame, kSize / 2, kSize / 2), glm::vec3(1, 0, 0));
}

TEST(DebugView, CostDecodesToTheStatisticsAndCountsEveryRay) {
  const NaiveRenderer naive;
  const scene::Scene scene = sphereScene();
  const Rendered r = renderView(scene, DebugView::Cost);
  EXPECT_NE(colorAt(r.frame, kSize / 2, kSize / 2), colorAt(r.frame, 0, 0));
  EXPECT_GE(r.stats.meanEvaluationsPerPixel, r.stats.meanStepsPerPixel);
  double sum = 0.0;
  const int fullScale = render::heatmapFullScale(scene.settings, DebugView::Cost);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const float value = heatmapValue(colorAt(r.frame, x, y));
      ASSERT_LT(value, 1.0f) << "clamped at " << x << "," << y;
      sum += value * fullScale;
    }
  const double pixels = kSize * kSize;
  EXPECT_NEAR(sum / pixels, r.stats.meanEvaluationsPerPixel,
              1e-3 * r.stats.meanEvaluationsPerPixel);

  // Without lights a hit adds exactly its normal's 6 evaluations; a light adds shadow rays.
  scene::Scene dark = scene;
  dark.lights.clear();
  const Rendered unlit = renderView(dark, DebugView::Cost);
  const double hitShare = countHits(unlit.frame) / pixels;
  ASSERT_GT(hitShare, 0.1);
  EXPECT_NEAR(unlit.stats.meanEvaluationsPerPixel - unlit.stats.meanStepsPerPixel,
              6.0 * hitShare, 1e-9);
  EXPECT_EQ(unlit.stats.meanStepsPerPixel, r.stats.meanStepsPerPixel);
  EXPECT_GE(r.stats.meanEvaluationsPerPixel - r.stats.meanStepsPerPixel, 7.0 * hitShare - 1e-9);

  // A reflective sphere's bounce adds reflected rays, not camera-ray steps.
  scene::Scene mirror = scene;
  for (scene::Material& m : mirror.materials) m.reflectivity = 1.0f;
  render::RenderSettings settings = mirror.settings;
  settings.bounces = 1;
  const Rendered reflected = renderView(mirror, settings, DebugView::Cost);
  EXPECT_EQ(reflected.stats.meanStepsPerPixel, r.stats.meanStepsPerPixel);
  EXPECT_GT(reflected.stats.meanEvaluationsPerPixel, r.stats.meanEvaluationsPerPixel + hitShare);

  // Looking away from the sphere every ray misses: no normals, no shadows, only steps.
  scene::Scene away = scene;
  away.camera.forward = -away.camera.forward;
  const Rendered sky = renderView(away, DebugView::Cost);
  EXPECT_EQ(countHits(sky.frame), 0);
  EXPECT_GT(sky.stats.meanStepsPerPixel, 1.0);
  EXPECT_EQ(sky.stats.meanEvaluationsPerPixel, sky.stats.meanStepsPerPixel);
}

// Accelerated, the Cost view still sums to the frame's evaluations: each pixel carries its
// share of its tile's pre-pass work; the Steps view shows the camera rays' fewer steps.
TEST(DebugView, AcceleratedCostViewIncludesThePrePass) {
  const scene::Scene scene = sphereScene();
  const Rendered r = renderView(scene, DebugView::Cost);
  const Rendered steps = renderView(scene, DebugView::Steps);
  Rendered naive;
  {
    const NaiveRenderer scope;
    naive = renderView(scene, DebugView::Steps);
  }
  double sum = 0.0;
  const int fullScale = render::heatmapFullScale(scene.settings, DebugView::Cost);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) sum += heatmapValue(colorAt(r.frame, x, y)) * fullScale;
  EXPECT_NEAR(sum / (kSize * kSize), r.stats.meanEvaluationsPerPixel, 2e-3 * r.stats.meanEvaluationsPerPixel);
  EXPECT_LT(steps.stats.meanStepsPerPixel, naive.stats.meanStepsPerPixel);
  EXPECT_GT(r.stats.meanEvaluationsPerPixel, r.stats.meanStepsPerPixel);
}

TEST(DebugView, ObjectIdGivesEachPrimitiveItsOwnColour) {
  const scene::Scene scene = scene::parseScene(R"({
    "camera": { "position": [0, 0, 6], "lookAt": [0, 0, 0], "fovDegrees": 60 },
    "render": { "aa": false, "bounces": 0 },
    "scene": { "type": "union", "children": [
      { "type": "sphere", "radius": 1, "translate": [-1.5, 0, 0] },
      { "type": "sphere", "radius": 1, "translate": [1.5, 0, 0] } ] }
  })", "two_spheres.json");
  const Rendered r = renderView(scene, DebugView::ObjectId);
  const glm::ivec2 left = project(scene.camera, kSize, kSize, {-1.5f, 0, 0});
  const glm::ivec2 right = project(scene.camera, kSize, kSize, {1.5f, 0, 0});
  ASSERT_GT(depthAt(r.frame, left.x, left.y), 0.0f);
  ASSERT_GT(depthAt(r.frame, right.x, right.y), 0.0f);
  const glm::vec3 a = colorAt(r.frame, left.x, left.y);
  const glm::vec3 b = colorAt(r.frame, right.x, right.y);
  EXPECT_GT(glm::length(a - b), 0.1f);
  // Postfix records: the spheres are records 0 and 1, the union record 2.
  EXPECT_LT(glm::length(a - render::objectIdColor(0)), 1e-5f);
  EXPECT_LT(glm::length(b - render::objectIdColor(1)), 1e-5f);
  EXPECT_EQ(colorAt(r.frame, kSize / 2, kSize - 1), glm::vec3(0.0f));
}

TEST(DebugView, ShadowIsTheUmbraUnderTheSphereAndOneFarAway) {
  const scene::Scene scene = scene::parseScene(R"({
    "camera": { "position": [0, 4, 10], "lookAt": [0, 0, 0], "fovDegrees": 60 },
    "lights": [ { "position": [0, 6, 0] } ],
    "render": { "aa": false, "bounces": 0, "umbra": 0.2 },
    "scene": { "type": "union", "children": [
      { "type": "plane", "normal": [0, 1, 0], "offset": 0 },
      { "type": "sphere", "radius": 1, "translate": [0, 2, 0] } ] }
  })", "sphere_over_plane.json");
  const Rendered r = renderView(scene, DebugView::Shadow);
  // The umbra on the floor reaches 6 * tan(asin(1/4)) = 1.55 from under the sphere.
  const glm::ivec2 under = project(scene.camera, kSize, kSize, {0, 0, 0});
  const glm::ivec2 far = project(scene.camera, kSize, kSize, {4, 0, 0});
  ASSERT_GT(depthAt(r.frame, under.x, under.y), 0.0f);
  ASSERT_GT(depthAt(r.frame, far.x, far.y), 0.0f);
  EXPECT_NEAR(colorAt(r.frame, under.x, under.y).r, 0.2f, 1e-6f);
  EXPECT_NEAR(colorAt(r.frame, far.x, far.y).r, 1.0f, 1e-6f);
  const glm::vec3 c = colorAt(r.frame, far.x, far.y);
  EXPECT_EQ(c.r, c.g);
  EXPECT_EQ(c.r, c.b);
}

// A red sphere and a blue box on a grey floor, AA on: silhouettes and shadow edges to refine.
constexpr const char* kRefineScene = R"({
  "camera": { "position": [0, 1.5, 6], "lookAt": [0, 0.5, 0], "fovDegrees": 40 },
  "lights": [ { "position": [3, 6, 4], "attenuation": [1, 0, 0] } ],
  "materials": { "red": { "color": [0.9, 0.15, 0.1] }, "blue": { "color": [0.1, 0.3, 0.9] },
                 "floor": { "color": [0.6, 0.6, 0.6] } },
  "render": { "aa": true, "bounces": 0 },
  "scene": { "type": "union", "children": [
    { "type": "sphere", "radius": 0.8, "translate": [-0.9, 0.8, 0], "material": "red" },
    { "type": "box", "halfSize": [0.5, 0.5, 0.5], "translate": [1.0, 0.5, -0.3], "material": "blue" },
    { "type": "plane", "normal": [0, 1, 0], "offset": 0, "material": "floor" } ] }
})";

// The Refine view against the shaded frame: a pixel is either its shaded colour (refined) or
// render::refineViewGrey of it; the coloured ones are as many as the refine list held, they
// include every pixel whose hit or object differs from a neighbour's (the object test of
// isEdge: the silhouettes), and the same holds when the frame is rendered in bands. With AA
// off or in the naive mode nothing is refined: the whole frame is grey.
TEST(DebugView, RefineShowsTheRefinedPixelsInColourAndTheOthersGrey) {
  const scene::Scene scene = scene::parseScene(kRefineScene, "refine.json");
  constexpr int kWidth = 48, kHeight = 32;
  render::Renderer& r = test::renderer();
  r.resize(kWidth, kHeight);
  r.uploadScene(scene, 0.0);
  auto frame = [&](render::RenderSettings settings, DebugView view, int bands, double* refined = nullptr) {
    settings.view = view;
    for (int b = 0; b < bands; ++b)
      r.render({scene.camera, scene.sky, settings},
               glm::ivec4(0, kHeight * b / bands, kWidth, kHeight * (b + 1) / bands - kHeight * b / bands));
    if (refined) *refined = r.lastStats().refinedPixels;
    return r.readColor();
  };
  const render::RenderSettings settings = scene.settings;
  // The object of each pixel's ray through its centre (the object-id view's colour, AA off),
  // which is adaptive AA's primary ray, for the silhouettes.
  render::RenderSettings off = settings;
  off.supersample = false;
  const std::vector<float> ids = frame(off, DebugView::ObjectId, 1);
  const std::vector<float> shaded = frame(settings, DebugView::Shaded, 1);
  auto at = [&](const std::vector<float>& image, int x, int y) {
    const float* c = &image[(static_cast<size_t>(y) * kWidth + x) * 4];
    return glm::vec3(c[0], c[1], c[2]);
  };
  for (const int bands : {1, 3}) {
    double refined = 0.0;
    const std::vector<float> view = frame(settings, DebugView::Refine, bands, &refined);
    int coloured = 0, grey = 0, edges = 0, edgesColoured = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const glm::vec3 v = at(view, x, y), c = at(shaded, x, y);
        const bool isColour = glm::length(v - c) < 1e-5f;
        const bool isGrey = glm::length(v - render::refineViewGrey(c)) < 1e-5f;
        ASSERT_TRUE(isColour != isGrey) << x << ", " << y << " bands " << bands;
        EXPECT_EQ(view[(static_cast<size_t>(y) * kWidth + x) * 4 + 3], 1.0f);
        coloured += isColour ? 1 : 0;
        grey += isGrey ? 1 : 0;
        bool edge = false;
        const glm::ivec2 around[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (const glm::ivec2 d : around) {
          const int qx = x + d.x, qy = y + d.y;
          if (qx >= 0 && qy >= 0 && qx < kWidth && qy < kHeight && at(ids, qx, qy) != at(ids, x, y)) edge = true;
        }
        edges += edge ? 1 : 0;
        edgesColoured += edge && isColour ? 1 : 0;
      }
    if (bands == 1) {
      EXPECT_EQ(coloured, static_cast<int>(refined));
    }
    EXPECT_GT(edges, 100) << bands;
    EXPECT_EQ(edgesColoured, edges) << bands;
    EXPECT_LT(coloured, kWidth * kHeight / 2) << bands;
    EXPECT_GT(grey, kWidth * kHeight / 2) << bands;
  }
  // The shaded frame is the same after the Refine view (the view only marks it).
  EXPECT_EQ(frame(settings, DebugView::Shaded, 1), shaded);

  auto allGrey = [&](const std::vector<float>& view, const std::vector<float>& reference) {
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x)
        if (glm::length(at(view, x, y) - render::refineViewGrey(at(reference, x, y))) > 1e-5f) return false;
    return true;
  };
  EXPECT_TRUE(allGrey(frame(off, DebugView::Refine, 1), frame(off, DebugView::Shaded, 1)));
  {
    const NaiveRenderer naive;
    EXPECT_TRUE(allGrey(frame(settings, DebugView::Refine, 1), frame(settings, DebugView::Shaded, 1)));
  }
}

TEST(FrameStats, AreClearedEachFrameAndFollowTheWork) {
  const scene::Scene scene = sphereScene();
  const Rendered first = renderView(scene, DebugView::Shaded);
  const Rendered second = renderView(scene, DebugView::Shaded);
  EXPECT_GT(first.stats.meanStepsPerPixel, 1.0);
  EXPECT_EQ(first.stats.meanStepsPerPixel, second.stats.meanStepsPerPixel);
  EXPECT_EQ(first.stats.meanEvaluationsPerPixel, second.stats.meanEvaluationsPerPixel);

  // The views trace the same rays as the picture.
  const Rendered steps = renderView(scene, DebugView::Steps);
  EXPECT_EQ(steps.stats.meanStepsPerPixel, first.stats.meanStepsPerPixel);
  EXPECT_EQ(steps.stats.meanEvaluationsPerPixel, first.stats.meanEvaluationsPerPixel);

  render::RenderSettings settings = scene.settings;
  settings.maxSteps = 4;
  const Rendered capped = renderView(scene, settings, DebugView::Shaded);
  EXPECT_LE(capped.stats.meanStepsPerPixel, 4.0);
  EXPECT_LT(capped.stats.meanStepsPerPixel, first.stats.meanStepsPerPixel);

  // With 2x2 AA a pixel counts its 4 camera rays (the naive path: the accelerated one traces
  // the grid only at edges, acceleration_test.cpp, and starts rays at the cone's distance).
  const NaiveRenderer naive;
  const Rendered one = renderView(scene, DebugView::Shaded);
  settings = scene.settings;
  settings.supersample = true;
  const Rendered aa = renderView(scene, settings, DebugView::Shaded);
  EXPECT_NEAR(aa.stats.meanStepsPerPixel, 4.0 * one.stats.meanStepsPerPixel, 0.1 * 4.0 * one.stats.meanStepsPerPixel);
}

}  // namespace
}  // namespace raymarch
