// The accelerated walk (bounding-box guards, render::kOpGuard) against the naive one: the
// same images (at most 1.5% of colour components off by more than 3/255, mean difference
// under 0.5/255) on generated and hand-made scenes with far less primitive work, guards only
// where a smaller value is safe, never above the naive distance, the shader and the C++
// evaluator agreeing on guarded scenes, a parameter edit that moves primitives refits the
// boxes, grazing rays that do not tunnel through a thin guarded slab, and the cone pre-pass's
// start distances that never pass a ray's first hit.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <utility>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/gpu_scene.h"
#include "render/point_evaluator.h"
#include "render/renderer.h"
#include "render/scene_grid.h"
#include "scene/generate.h"
#include "scene/scene.h"
#include "sdf/evaluate.h"
#include "support/gl_test.h"

namespace raymarch {
namespace {

struct Rendered {
  std::vector<float> color;
  std::vector<float> surface;
  render::FrameStats stats;
  int programs = 0;  // Renderer::passProgramsUsed
  bool cameraPass = false;  // Renderer::lastFrameCameraPass
  bool shadowPass = false;  // Renderer::lastFrameShadowPass
};

Rendered renderWith(const scene::Scene& s, const render::Acceleration& acceleration, int w, int h, double t = 0.0) {
  render::Renderer& r = test::renderer();
  r.setAcceleration(acceleration);
  r.resize(w, h);
  r.uploadScene(s, t);
  render::RenderSettings settings = s.settings;
  settings.supersample = false;
  r.render({s.camera, s.sky, settings});
  Rendered out{r.readColor(), r.readSurface(), r.lastStats()};
  r.setAccelerated(true);
  return out;
}

// Accelerated: every fast path, but not the footprint hit test (test::exact), whose images
// differ from the naive mode's within its share of a pixel (its own tests below).
Rendered renderWith(const scene::Scene& s, bool accelerated, int w, int h, double t = 0.0) {
  return renderWith(s, accelerated ? test::exact() : render::Acceleration::none(), w, h, t);
}

// Share of colour components that differ by more than 3/255.
double differingShare(const std::vector<float>& a, const std::vector<float>& b) {
  int differ = 0;
  for (size_t i = 0; i < a.size(); ++i) differ += std::abs(a[i] - b[i]) > 3.0f / 255.0f;
  return static_cast<double>(differ) / static_cast<double>(a.size());
}

// Nested groups of four, a smooth cluster, a subtraction and a domain operator: guards go on
// the groups but not below the smooth union or on the subtracted child.
const char* kNested = R"({
  "camera": {"position": [0, 3, 9], "lookAt": [0, 0.5, 0]},
  "lights": [{"position": [3, 8, 6], "attenuation": [1, 0, 0]}],
  "scene": {"type": "union", "children": [
    {"type": "plane", "offset": -1},
    {"type": "union", "translate": [-2.5, 0, 0], "children": [
      {"type": "sphere", "radius": 0.4, "translate": [-0.5, 0, -0.5]}, {"type": "box", "halfSize": [0.3, 0.3, 0.3], "translate": [0.5, 0, -0.5]},
      {"type": "torus", "majorRadius": 0.3, "minorRadius": 0.1, "translate": [-0.5, 0, 0.5]}, {"type": "octahedron", "size": 0.4, "translate": [0.5, 0, 0.5]}]},
    {"type": "smoothUnion", "radius": 0.3, "children": [
      {"type": "sphere", "radius": 0.5, "translate": [-0.4, 0, 0]}, {"type": "sphere", "radius": 0.5, "translate": [0.4, 0, 0]},
      {"type": "union", "children": [{"type": "sphere", "radius": 0.3, "translate": [0, 0.7, 0]}, {"type": "sphere", "radius": 0.2, "translate": [0, 1.1, 0]},
                                     {"type": "sphere", "radius": 0.2, "translate": [0.3, 1.0, 0]}, {"type": "sphere", "radius": 0.2, "translate": [-0.3, 1.0, 0]}]}]},
    {"type": "subtraction", "translate": [2.5, 0, 0], "children": [
      {"type": "union", "children": [{"type": "box", "halfSize": [0.6, 0.6, 0.6]}, {"type": "sphere", "radius": 0.3, "translate": [0, 0.9, 0]},
                                     {"type": "sphere", "radius": 0.3, "translate": [0.9, 0, 0]}, {"type": "sphere", "radius": 0.3, "translate": [0, 0, 0.9]}]},
      {"type": "union", "children": [{"type": "cylinder", "radius": 0.25}, {"type": "sphere", "radius": 0.2, "translate": [0.6, 0.6, 0.6]},
                                     {"type": "sphere", "radius": 0.2, "translate": [-0.6, 0.6, 0.6]}, {"type": "sphere", "radius": 0.2, "translate": [0.6, 0.6, -0.6]}]}]},
    {"type": "twist", "rate": 0.8, "translate": [0, 0, -2.5], "children": [{"type": "union", "children": [
      {"type": "box", "halfSize": [0.2, 1, 0.2], "translate": [-0.4, 0, 0]}, {"type": "box", "halfSize": [0.2, 1, 0.2], "translate": [0.4, 0, 0]},
      {"type": "box", "halfSize": [0.2, 1, 0.2], "translate": [0, 0, 0.4]}, {"type": "box", "halfSize": [0.2, 1, 0.2], "translate": [0, 0, -0.4]}]}]}
  ]}})";

int guardCount(const render::GpuScene& gpu) {
  int n = 0;
  for (const render::GpuNode& node : gpu.nodes) n += node.header.x == render::kOpGuard;
  return n;
}

TEST(Acceleration, GuardsOnlyWhereASmallerValueIsSafe) {
  const scene::Scene s = scene::parseScene(kNested, "nested.json");
  const render::GpuScene naive = render::flattenScene(s, 0.0);
  const render::GpuScene fast = render::flattenScene(s, 0.0, {.guards = true});
  EXPECT_EQ(guardCount(naive), 0);
  // The first group, the smooth cluster (not its inner union), the subtraction and its
  // first child's group (not the second's), the twist and its group; not the root.
  EXPECT_EQ(guardCount(fast), 6);
  EXPECT_EQ(fast.nodes.size(), naive.nodes.size() + 6);
  // Cullable (a member of unions up to the root, in the world frame): the first group, the
  // smooth cluster, the subtraction and the twist; not the subtraction's child nor the group
  // inside the twist. The subtree's last record tells which is which.
  std::multiset<std::pair<std::uint32_t, bool>> guards;
  for (const render::GpuNode& n : fast.nodes)
    if (n.header.x == render::kOpGuard)
      guards.insert({fast.nodes[n.header.z - 1].header.x, n.header.w == render::kGuardCullable});
  const std::multiset<std::pair<std::uint32_t, bool>> expected = {
      {render::kOpUnion, true}, {render::kOpSmoothUnion, true}, {render::kOpSubtraction, true},
      {render::kOpDomainEnd, true}, {render::kOpUnion, false}, {render::kOpUnion, false}};
  EXPECT_EQ(guards, expected);
}

// A wide union (the gallery's 22 children and a floor) becomes a hierarchy of guarded
// groups of at most 4, the floor outside it; the distance is the naive one near surfaces.
TEST(Acceleration, WideUnionBecomesAHierarchy) {
  std::ifstream in(test::sourcePath("scenes/gallery.json"));
  const scene::Scene s = scene::parseScene(std::string(std::istreambuf_iterator<char>(in), {}), "gallery.json");
  const render::GpuScene naive = render::flattenScene(s, 0.0);
  const render::GpuScene fast = render::flattenScene(s, 0.0, {.guards = true});
  EXPECT_GE(guardCount(fast), 4);
  EXPECT_EQ(fast.nodes.size(), naive.nodes.size() + static_cast<size_t>(guardCount(fast)));
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-8.0f, 8.0f);
  for (int i = 0; i < 3000; ++i) {
    const glm::vec3 p(u(rng), std::abs(u(rng)) * 0.3f, u(rng) * 0.5f);
    const float a = sdf::distance(fast, p), b = sdf::distance(naive, p);
    ASSERT_LE(a, b + 1e-5f);
    if (b < 0.05f) {
      ASSERT_NEAR(a, b, 1e-5f);
    }
  }
}

TEST(Acceleration, GuardedDistanceNeverExceedsTheNaiveOne) {
  test::glContext();
  const scene::Scene s = scene::parseScene(kNested, "nested.json");
  const render::GpuScene naive = render::flattenScene(s, 0.0);
  const render::GpuScene fast = render::flattenScene(s, 0.0, {.guards = true});
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  std::vector<glm::vec3> points(4000);
  for (glm::vec3& p : points) p = glm::vec3(u(rng), u(rng) * 0.5f + 1.0f, u(rng));
  render::PointEvaluator evaluator;
  const std::vector<render::PointResult> gpu = evaluator.evaluate(fast, points);
  int skipped = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const float a = sdf::distance(fast, points[i]), b = sdf::distance(naive, points[i]);
    ASSERT_LE(a, b + 1e-6f) << i;
    ASSERT_NEAR(gpu[i].distance, a, std::max(1e-4f * std::abs(a), 1e-5f)) << i;
    skipped += a < b - 1e-4f;
    // Near the surface the guards step aside: the same value.
    if (b < 0.05f) {
      ASSERT_NEAR(a, b, 1e-6f) << i;
    }
  }
  EXPECT_GT(skipped, 100) << "guards skip far subtrees";
}

TEST(Acceleration, SameImageAsNaiveWithLessWork) {
  auto file = [](const char* path) {
    std::ifstream in(test::sourcePath(path));
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  // The gallery is one wide union: the accelerated walk regroups it into a hierarchy.
  // NOTE: on llvmpipe a naive ray ends after 65535 loop iterations of its invocation (records
  // walked, all its rays together): through a generated scene of more than about 50
  // primitives, soft-shadow and reflected rays run into it and the naive reference shows lit
  // streaks; the comparison needs a reference that is right.
  for (const std::string& text : {std::string(kNested), scene::generateScene(48, 3), file("scenes/gallery.json"),
                                  file("scenes/csg.json")}) {
    SCOPED_TRACE(text.substr(0, 60));
    const scene::Scene s = scene::parseScene(text, "scene.json");
    const Rendered naive = renderWith(s, false, 48, 27);
    // The accelerated mode, and its interpreter (the gallery and csg scenes are small enough
    // for the compiled walk, which leaves the union hierarchy out).
    render::Acceleration interpreter = test::exact();
    interpreter.compiledWalk = false;
    interpreter.gridLarge = false;  // the tree walk (the default takes the grid for the generated scene)
    const Rendered interpreted = renderWith(s, interpreter, 48, 27);
    const Rendered compiled = renderWith(s, true, 48, 27);
    // And the opt-in members' grid (each of these scenes has enough top-level members).
    render::Acceleration grid = interpreter;
    grid.grid = true;
    const Rendered gridded = renderWith(s, grid, 48, 27);
    for (const Rendered* fast : {&interpreted, &compiled, &gridded}) {
      double sum = 0.0;
      for (size_t i = 0; i < naive.color.size(); ++i) sum += std::abs(naive.color[i] - fast->color[i]);
      // NOTE: box distances are smaller steps than the shapes' own, so near boxes a ray takes
      // more steps; a reflected ray that ran out of its 256 steps in one mode and not the
      // other changes a pixel.
      EXPECT_LE(differingShare(naive.color, fast->color), 0.015);
      EXPECT_LT(sum / static_cast<double>(naive.color.size()), 0.5 / 255.0);
      EXPECT_LE(differingShare(naive.surface, fast->surface), 0.01);
    }
    EXPECT_LT(interpreted.stats.meanPrimitivesPerPixel, 0.67 * naive.stats.meanPrimitivesPerPixel)
        << "naive " << naive.stats.meanPrimitivesPerPixel << ", accelerated " << interpreted.stats.meanPrimitivesPerPixel;
  }
}

// A checker far finer than a pixel (a floor of 0.02 cells seen from 10 units up, about 32
// cells across a pixel) in two colours closer than the neighbour test's 0.1. Filtered over
// each camera ray's footprint, one ray a pixel shows the two colours' mean everywhere, as the
// naive 2x2 grid does, and nothing refines. Point-sampled (RAYMARCH_PATTERN_FILTER=off) one
// ray a pixel aliases: the primary pass marks the pattern as minified and every floor pixel
// gets the 2x2 grid, which still mixes the colours in different shares. Noise is
// point-sampled: its minified pixels still get the grid.
TEST(Acceleration, FilteredPatternsNeedNoRefineWhereMinified) {
  auto floor = [](const char* material) {
    return scene::parseScene(std::string(R"({"camera": {"position": [0.3, 10, 0.2], "forward": [0, -1, 0], "up": [0, 0, -1]},
      "materials": {"m": {"specular": 0, )") + material + R"(}},
      "lights": [{"position": [0, 50, 0], "attenuation": [1, 0, 0]}],
      "render": {"aa": true, "bounces": 0, "shadows": "hard"},
      "scene": {"type": "plane", "material": "m"}})",
                             "fine_pattern.json");
  };
  const scene::Scene checker = floor(R"("pattern": {"type": "checker", "size": 0.02, "colors": [[0.5, 0.5, 0.5], [0.56, 0.56, 0.56]]})");
  auto frame = [&](render::Renderer& r, const scene::Scene& s, bool accelerated) {
    r.setAcceleration(accelerated ? test::exact() : render::Acceleration::none());
    r.resize(40, 40);
    r.uploadScene(s, 0.0);
    r.render({s.camera, s.sky, s.settings});
    Rendered out{r.readColor(), r.readSurface(), r.lastStats()};
    r.setAccelerated(true);
    return out;
  };
  auto largestDifference = [](const std::vector<float>& a, const std::vector<float>& b) {
    float largest = 0.0f;
    for (size_t i = 0; i < a.size(); ++i) largest = std::max(largest, std::abs(a[i] - b[i]));
    return largest;
  };
  // The closed form: the floor in the two colours' mean.
  const Rendered mean = frame(test::renderer(), floor(R"("color": [0.53, 0.53, 0.53])"), true);
  const Rendered naive = frame(test::renderer(), checker, false), fast = frame(test::renderer(), checker, true);
  EXPECT_LT(largestDifference(fast.color, mean.color), 1.0f / 255.0f) << "one ray a pixel shows the mean";
  EXPECT_LT(largestDifference(naive.color, mean.color), 1.0f / 255.0f);
  EXPECT_EQ(fast.stats.refinedPixels, 0.0);
  EXPECT_EQ(mean.stats.refinedPixels, 0.0);

  const auto pointSampled = test::rendererWith({{"RAYMARCH_PATTERN_FILTER", "off"}});
  const Rendered naivePoints = frame(*pointSampled, checker, false), fastPoints = frame(*pointSampled, checker, true);
  std::set<int> levels;
  for (size_t i = 0; i < naivePoints.color.size(); i += 4) levels.insert(static_cast<int>(naivePoints.color[i] * 255.0f));
  EXPECT_GE(levels.size(), 3u) << "the grid mixes the two colours in different shares";
  EXPECT_LT(differingShare(fastPoints.color, naivePoints.color), 0.005);
  EXPECT_EQ(fastPoints.stats.refinedPixels, 40.0 * 40.0) << "every pixel is the floor's";
  EXPECT_EQ(naivePoints.stats.refinedPixels, 0.0);

  const scene::Scene noise = floor(R"("pattern": {"type": "noise", "size": 0.02, "colors": [[0.5, 0.5, 0.5], [0.56, 0.56, 0.56]]})");
  EXPECT_EQ(frame(test::renderer(), noise, true).stats.refinedPixels, 40.0 * 40.0);

  // Cells of 1.5 in red and blue (a pixel is 0.64 across): the colour test sees the filtered
  // edges' colours demodulated, the same light on either side, and refines none of them;
  // point-sampled, every edge pixel refines.
  const scene::Scene large = floor(R"("pattern": {"type": "checker", "size": 1.5, "colors": [[1, 0, 0], [0, 0, 1]]})");
  EXPECT_EQ(frame(test::renderer(), large, true).stats.refinedPixels, 0.0);
  EXPECT_GT(frame(*pointSampled, large, true).stats.refinedPixels, 40.0 * 40.0 / 4.0);
  // Black and white under the light's highlight: the demodulated light is the white cell's
  // light on the mean albedo plus the highlight, which the albedo does not scale; on a black
  // cell too (no light on it to divide by).
  const scene::Scene highlit = scene::parseScene(R"({"camera": {"position": [0.3, 10, 0.2], "forward": [0, -1, 0], "up": [0, 0, -1]},
      "materials": {"m": {"specular": 1, "pattern": {"type": "checker", "size": 1.5, "colors": [[1, 1, 1], [0, 0, 0]]}}},
      "lights": [{"position": [0, 50, 0], "attenuation": [1, 0, 0], "specular": 1, "shininess": 8}],
      "render": {"aa": true, "bounces": 0, "shadows": "hard"},
      "scene": {"type": "plane", "material": "m"}})", "highlit.json");
  EXPECT_EQ(frame(test::renderer(), highlit, true).stats.refinedPixels, 0.0);
  EXPECT_GT(frame(*pointSampled, highlit, true).stats.refinedPixels, 40.0 * 40.0 / 4.0);
}

// The interpreter's two stack layouts (shared memory, the default; a local array with
// RAYMARCH_SCENE_STACK=local) give the same distances, so the same picture.
TEST(Acceleration, LocalAndSharedStacksGiveTheSameImage) {
  const scene::Scene s = scene::parseScene(kNested, "nested.json");
  render::Acceleration interpreter;
  interpreter.compiledWalk = false;  // the compiled walk keeps no stack
  interpreter.gridLarge = false;
  const Rendered shared = renderWith(s, interpreter, 48, 32);
  const auto local = test::rendererWith({{"RAYMARCH_SCENE_STACK", "local"}});
  local->setAcceleration(interpreter);
  local->resize(48, 32);
  local->uploadScene(s, 0.0);
  EXPECT_FALSE(local->walkCompiled());
  render::RenderSettings settings = s.settings;
  settings.supersample = false;
  local->render({s.camera, s.sky, settings});
  const std::vector<float> color = local->readColor();
  ASSERT_EQ(color.size(), shared.color.size());
  float largest = 0.0f;
  for (size_t i = 0; i < color.size(); ++i) largest = std::max(largest, std::abs(color[i] - shared.color[i]));
  EXPECT_LT(largest, 1e-5f);
  EXPECT_GT(shared.stats.meanPrimitivesPerPixel, 0.0);
  EXPECT_EQ(local->lastStats().meanPrimitivesPerPixel, shared.stats.meanPrimitivesPerPixel);
}

// radiance's loop takes a SIMD group's steps together (the vote, the default) or one a turn
// (RAYMARCH_STEP_VOTE=off): the same rays in another order, so the same picture and the same
// work, bounces, shadows and edge-adaptive AA's two passes included.
TEST(Acceleration, StepsTakenTogetherOrOneATurnGiveTheSameImage) {
  const scene::Scene s = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  render::RenderSettings settings = s.settings;
  settings.bounces = 2;
  settings.supersample = true;
  // The plane march off: its floor's steps evaluate nothing, and this frame is to be heavy.
  render::Acceleration acceleration = test::exact();
  acceleration.planeMarch = false;
  auto frame = [&](render::Renderer& r, std::vector<float>& color) {
    r.setAcceleration(acceleration);
    r.resize(48, 36);
    r.uploadScene(s, 1.0);
    r.render({s.camera, s.sky, settings});
    color = r.readColor();
    return r.lastStats();
  };
  std::vector<float> together, oneATurn;
  const render::FrameStats a = frame(test::renderer(), together);
  const auto unvoted = test::rendererWith({{"RAYMARCH_STEP_VOTE", "off"}});
  const render::FrameStats b = frame(*unvoted, oneATurn);
  test::renderer().setAccelerated(true);
  ASSERT_EQ(together.size(), oneATurn.size());
  float largest = 0.0f;
  for (size_t i = 0; i < together.size(); ++i) largest = std::max(largest, std::abs(together[i] - oneATurn[i]));
  EXPECT_LT(largest, 1e-6f);
  EXPECT_GT(a.meanEvaluationsPerPixel, 100.0);  // two bounces with shadows: far more than the camera ray's steps
  EXPECT_EQ(a.meanStepsPerPixel, b.meanStepsPerPixel);
  EXPECT_EQ(a.meanEvaluationsPerPixel, b.meanEvaluationsPerPixel);
  EXPECT_EQ(a.meanPrimitivesPerPixel, b.meanPrimitivesPerPixel);
}

// The tree walk's guard vote (a SIMD group passes over a guard's subtree only where all of it
// can; RAYMARCH_GUARD_VOTE=off: each invocation on its own) gives an invocation the subtree's
// exact distance where it could have taken the box's bound: the same surfaces, at no less
// work. The opt-in branch vote (RAYMARCH_BRANCH_VOTE=on) changes which branches a group runs,
// not their arithmetic: the same picture and the same work.
TEST(Acceleration, GuardAndBranchVotesKeepTheImage) {
  const scene::Scene s = scene::parseScene(scene::generateScene(120, 7), "generated.json");
  render::RenderSettings settings = s.settings;
  settings.supersample = false;
  auto frame = [&](const char* name, const char* value, std::vector<float>& color) {
    const auto made = name ? test::rendererWith({{name, value}}) : test::rendererWith({});
    render::Renderer& r = *made;
    render::Acceleration treeWalk = test::exact();
    treeWalk.gridLarge = false;
    r.setAcceleration(treeWalk);
    r.resize(64, 40);
    r.uploadScene(s, 0.0);
    EXPECT_FALSE(r.walkCompiled());  // the interpreter, with the tree walk's guards
    r.render({s.camera, s.sky, settings});
    color = r.readColor();
    return r.lastStats();
  };
  std::vector<float> voted, unvoted, branches;
  const render::FrameStats a = frame(nullptr, nullptr, voted);
  const render::FrameStats b = frame("RAYMARCH_GUARD_VOTE", "off", unvoted);
  const render::FrameStats c = frame("RAYMARCH_BRANCH_VOTE", "on", branches);
  ASSERT_EQ(voted.size(), unvoted.size());
  ASSERT_EQ(voted.size(), branches.size());
  EXPECT_LT(differingShare(voted, unvoted), 0.01);
  EXPECT_LE(b.meanPrimitivesPerPixel, a.meanPrimitivesPerPixel);
  EXPECT_GT(b.meanPrimitivesPerPixel, 0.0);
  float largest = 0.0f;
  for (size_t i = 0; i < voted.size(); ++i) largest = std::max(largest, std::abs(voted[i] - branches[i]));
  EXPECT_EQ(largest, 0.0f);
  EXPECT_EQ(a.meanStepsPerPixel, c.meanStepsPerPixel);
  EXPECT_EQ(a.meanPrimitivesPerPixel, c.meanPrimitivesPerPixel);
}

// Edge-adaptive AA keeps the image: against a 16-sample reference (the naive path at twice
// the size with its 2x2 grid, averaged down), the accelerated image's PSNR is within 0.5 dB
// of the naive 2x2 image's, with fewer camera-ray steps. (With filtered patterns: 37.55
// against 37.83 dB; one box for a ray's whole footprint instead of its four quarters, which
// blurs the floor's sides, 35.72 against 36.61.)
TEST(Acceleration, AdaptiveAntiAliasingKeepsTheImage) {
  const scene::Scene s = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  render::RenderSettings settings = s.settings;
  settings.supersample = true;
  settings.bounces = 2;
  auto frame = [&](bool accelerated, int size) {
    render::Renderer& r = test::renderer();
    r.setAcceleration(accelerated ? test::exact() : render::Acceleration::none());
    r.resize(size, size);
    r.uploadScene(s, 1.0);
    r.render({s.camera, s.sky, settings});
    Rendered out{r.readColor(), r.readSurface(), r.lastStats()};
    r.setAccelerated(true);
    return out;
  };
  const int n = 64;
  const Rendered big = frame(false, 2 * n);
  std::vector<float> reference(static_cast<size_t>(n) * n * 4, 0.0f);
  for (int y = 0; y < 2 * n; ++y)
    for (int x = 0; x < 2 * n; ++x)
      for (int c = 0; c < 4; ++c)
        reference[(static_cast<size_t>(y / 2) * n + x / 2) * 4 + c] +=
            0.25f * big.color[(static_cast<size_t>(y) * 2 * n + x) * 4 + c];
  auto psnr = [&](const std::vector<float>& image) {
    double se = 0.0;
    for (size_t i = 0; i < image.size(); i += 4)
      for (int c = 0; c < 3; ++c) se += std::pow(image[i + c] - reference[i + c], 2.0);
    return 10.0 * std::log10(1.0 / (se / (image.size() / 4 * 3)));
  };
  const Rendered naive = frame(false, n);
  const Rendered fast = frame(true, n);
  std::printf("PSNR against the 16-sample reference: naive 2x2 %.2f dB, adaptive %.2f dB; camera steps %.1f, %.1f\n",
              psnr(naive.color), psnr(fast.color), naive.stats.meanStepsPerPixel, fast.stats.meanStepsPerPixel);
  EXPECT_GT(psnr(fast.color), psnr(naive.color) - 0.5);
  EXPECT_LT(fast.stats.meanStepsPerPixel, naive.stats.meanStepsPerPixel);
}

// The primary sample's one texel (packPrimary) holds what the refine list compares: the ray
// distance's bits as the surface image's, the normal within 0.26 degrees of it, the object id,
// and the colour within RGB9E5's half step (1/512 of the largest channel) of the image's
// where the pixel took no 2x2 grid. The list that this CPU mirror of the shader's isEdge
// makes from the decoded samples is the refine pass's (its count and its pixels: the others
// keep the primary colour), and the surface image's exact normals change few decisions.
TEST(Acceleration, ThePrimarySampleTexelHoldsWhatTheRefineListCompares) {
  const scene::Scene s = scene::parseScene(kNested, "nested.json");
  render::RenderSettings settings = s.settings;
  settings.supersample = true;
  settings.bounces = 2;
  render::Renderer& r = test::renderer();
  r.setAcceleration(test::exact());
  const int w = 72, h = 48;
  r.resize(w, h);
  r.uploadScene(s, 0.0);
  r.render({s.camera, s.sky, settings});
  const std::vector<render::Renderer::PrimarySample> primary = r.readPrimary();
  const std::vector<float> surface = r.readSurface(), color = r.readColor();
  const double refined = r.lastStats().refinedPixels;
  ASSERT_EQ(primary.size(), static_cast<size_t>(w) * h);
  int hits = 0;
  for (size_t i = 0; i < primary.size(); ++i) {
    const render::Renderer::PrimarySample& p = primary[i];
    const glm::vec3 n(surface[i * 4], surface[i * 4 + 1], surface[i * 4 + 2]);
    ASSERT_EQ(std::bit_cast<std::uint32_t>(p.t), std::bit_cast<std::uint32_t>(surface[i * 4 + 3])) << "pixel " << i;
    if (p.t < 0.0f) {
      EXPECT_EQ(p.id, 0.0f) << "pixel " << i;
      continue;
    }
    ++hits;
    EXPECT_GE(p.id, 1.0f) << "pixel " << i;
    EXPECT_EQ(p.id, std::floor(p.id)) << "pixel " << i;
    EXPECT_GT(glm::dot(p.normal, n), 0.99999f) << "pixel " << i;
  }
  EXPECT_GT(hits, w * h / 2);
  // The shader's isEdge over the decoded samples (or, with exact = false, the surface image's
  // normals): a neighbour of another object, colour (0.1) or normal (0.95), or depth not linear.
  auto edge = [&](int x, int y, bool exact) {
    const size_t i = static_cast<size_t>(y) * w + x;
    const render::Renderer::PrimarySample& mine = primary[i];
    if (mine.id < 0.0f) return true;
    auto normal = [&](size_t j) {
      return exact ? primary[j].normal : glm::vec3(surface[j * 4], surface[j * 4 + 1], surface[j * 4 + 2]);
    };
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    float t[4];
    bool inside[4];
    for (int k = 0; k < 4; ++k) {
      const int qx = x + dx[k], qy = y + dy[k];
      inside[k] = qx >= 0 && qy >= 0 && qx < w && qy < h;
      t[k] = mine.t;
      if (!inside[k]) continue;
      const size_t j = static_cast<size_t>(qy) * w + qx;
      const render::Renderer::PrimarySample& other = primary[j];
      t[k] = other.t;
      if (other.id != mine.id) return true;
      if (glm::any(glm::greaterThan(glm::abs(other.color - mine.color), glm::vec3(0.1f)))) return true;
      if (mine.t >= 0.0f && glm::dot(normal(j), normal(i)) < 0.95f) return true;
    }
    if (mine.t < 0.0f) return false;
    return (inside[0] && inside[1] && std::abs(t[0] + t[1] - 2.0f * mine.t) > 0.01f * mine.t) ||
           (inside[2] && inside[3] && std::abs(t[2] + t[3] - 2.0f * mine.t) > 0.01f * mine.t);
  };
  int edges = 0, changed = 0, kept = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool e = edge(x, y, true);
      edges += e;
      changed += e != edge(x, y, false);
      if (e) continue;
      ++kept;
      const size_t i = static_cast<size_t>(y) * w + x;
      const glm::vec3 c(color[i * 4], color[i * 4 + 1], color[i * 4 + 2]);
      const float halfStep = std::max(c.r, std::max(c.g, c.b)) / 512.0f + 1e-6f;
      EXPECT_LE(glm::length(primary[i].color - c), 1.8f * halfStep) << "pixel " << x << ", " << y;
    }
  std::printf("%d edges of %d pixels (the refine pass: %.0f), %d decisions changed by the exact normals\n", edges,
              w * h, refined, changed);
  EXPECT_EQ(edges, refined);
  EXPECT_GT(edges, 50);
  EXPECT_GT(kept, w * h / 2);
  EXPECT_LE(changed, 2);
}

// The source skip (Acceleration::sourceSkip): reflections from the reference scene's convex
// members (its spheres, the morph, the capsule) march without them, in fewer primitive
// evaluations, and the image stays within 0.1% of its components off by more than 3/255 of
// the one without the skip (where a reflection leaving a sphere had run out of steps); with
// the bounce queue (a reflection in a pass of its own) and without it the same image to the
// bit. A scene whose reflective shape is not convex (a torus) renders the same to the bit.
TEST(Acceleration, TheSourceSkipKeepsTheImageInFewerEvaluations) {
  scene::Scene s = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  s.settings.bounces = 2;
  const int w = 96, h = 54;
  auto frame = [&](const scene::Scene& scene, bool skip, bool bounceQueue) {
    render::Acceleration a = test::exact();
    a.sourceSkip = skip;
    a.bounceQueue = bounceQueue;
    return renderWith(scene, a, w, h, 1.0);
  };
  const Rendered skipped = frame(s, true, true), whole = frame(s, false, true), inPlace = frame(s, true, false);
  EXPECT_EQ(skipped.color, inPlace.color);
  int differ = 0;
  for (size_t i = 0; i < whole.color.size(); ++i) differ += std::abs(whole.color[i] - skipped.color[i]) > 3.0f / 255.0f;
  std::printf("primitive evaluations a pixel %.2f with the skip, %.2f without; %d components differ\n",
              skipped.stats.meanPrimitivesPerPixel, whole.stats.meanPrimitivesPerPixel, differ);
  EXPECT_LE(differ, static_cast<int>(whole.color.size() / 1000));
  EXPECT_LT(skipped.stats.meanPrimitivesPerPixel, 0.95 * whole.stats.meanPrimitivesPerPixel);
  EXPECT_LT(skipped.stats.meanEvaluationsPerPixel, whole.stats.meanEvaluationsPerPixel);

  const scene::Scene torus = scene::parseScene(R"({"camera": {"position": [0, 1.5, 4], "lookAt": [0, 0, 0]},
      "materials": {"mirror": {"color": [0.8, 0.8, 0.9], "reflective": true}},
      "render": {"bounces": 2},
      "scene": {"type": "union", "children": [{"type": "plane", "offset": -1},
        {"type": "torus", "majorRadius": 1, "minorRadius": 0.35, "material": "mirror"}]}})",
                                               "torus.json");
  const Rendered torusSkipped = frame(torus, true, false), torusWhole = frame(torus, false, false);
  EXPECT_EQ(torusSkipped.color, torusWhole.color);
  EXPECT_EQ(torusSkipped.stats.meanPrimitivesPerPixel, torusWhole.stats.meanPrimitivesPerPixel);
}

// A parameter slides a guarded group sideways: the next upload refits its box, and the
// accelerated image follows the naive one.
TEST(Acceleration, ParameterEditThatMovesPrimitivesRefitsTheBoxes) {
  scene::Scene moved = scene::parseScene(R"({"parameters": {"shift": {"default": 0, "min": -3, "max": 3}},
      "camera": {"position": [0, 1, 4], "lookAt": [0, 0, 0], "fovDegrees": 60},
      "scene": {"type": "union", "children": [{"type": "plane", "offset": -1},
        {"type": "union", "translate": ["shift", 0, 0], "children": [
          {"type": "sphere", "radius": 0.4, "translate": [-0.5, 0, 0]}, {"type": "sphere", "radius": 0.4, "translate": [0.5, 0, 0]},
          {"type": "sphere", "radius": 0.4, "translate": [0, 0.6, 0]}, {"type": "sphere", "radius": 0.4, "translate": [0, 0, 0.6]}]}]}})",
                                         "move.json");
  // The same renderer (its buffers re-uploaded, never rebuilt) before and after the edit.
  render::Renderer& r = test::renderer();
  r.setAcceleration(test::exact());
  r.resize(40, 30);
  render::RenderSettings settings = moved.settings;
  settings.supersample = false;
  r.uploadScene(moved, 0.0);
  r.render({moved.camera, moved.sky, settings});
  const std::vector<float> before = r.readSurface();
  moved.parameters[0].value = 2.0f;
  r.uploadScene(moved, 0.0);
  r.render({moved.camera, moved.sky, settings});
  const std::vector<float> after = r.readSurface();
  const Rendered naive = renderWith(moved, false, 40, 30);
  EXPECT_LE(differingShare(after, naive.surface), 0.01);
  EXPECT_GT(differingShare(after, before), 0.02) << "the group moved";
}

// A slab 0.02 thick, part of a guarded group, seen at 3 degrees: every ray the closed form
// says hits its top face hits it, naive, accelerated and with the members' grid.
TEST(Acceleration, GrazingRaysDoNotTunnelThroughAThinGuardedSlab) {
  const scene::Scene s = scene::parseScene(R"({
      "camera": {"position": [0, 0.3, 6], "forward": [0, -0.0524, -1]},
      "render": {"maxSteps": 2000},
      "scene": {"type": "union", "children": [{"type": "sphere", "radius": 0.1, "translate": [0, 5, -40]},
        {"type": "sphere", "radius": 0.05, "translate": [3, 1, -4]}, {"type": "sphere", "radius": 0.05, "translate": [-3, 1, -4]},
        {"type": "sphere", "radius": 0.05, "translate": [3, 1, 4]},
        {"type": "union", "children": [
          {"type": "box", "halfSize": [2, 0.01, 8]}, {"type": "sphere", "radius": 0.05, "translate": [3, 0, 0]},
          {"type": "sphere", "radius": 0.05, "translate": [-3, 0, 0]}, {"type": "sphere", "radius": 0.05, "translate": [0, 0, -9]}]}]}})",
                                           "slab.json");
  const int w = 64, h = 48;
  // Naive, accelerated (the slab in a guarded group), and with the members' grid (eight
  // members, the slab one of them, in cells far larger than its thickness).
  // Each also with the footprint hit test (the default), which may end a ray short of the slab
  // by its share of the pixel's footprint: at most e t above the slab, e that share of the
  // angle between neighbouring pixels (analytic_test.cpp), which seen at 3 degrees is up to
  // e t / sin(3 degrees) along the ray.
  render::Acceleration grid = test::exact(render::Acceleration::withGrid());
  grid.compiledWalk = false;
  render::Acceleration gridFootprint = grid;
  gridFootprint.footprintHit = true;
  const std::pair<const char*, render::Acceleration> modes[] = {
      {"naive", render::Acceleration::none()}, {"accelerated", test::exact()}, {"members' grid", grid},
      {"accelerated, footprint", render::Acceleration{}}, {"members' grid, footprint", gridFootprint}};
  const glm::vec3 forward = glm::normalize(s.camera.forward);
  for (const auto& [name, acceleration] : modes) {
    const Rendered f = renderWith(s, acceleration, w, h);
    EXPECT_EQ(test::renderer().grid().usable(), acceleration.grid) << name;
    int expectedHits = 0, missed = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const glm::vec3 d = render::cameraRayDirection(s.camera, w, h, x + 0.5f, y + 0.5f);
        if (d.y >= 0.0f) continue;
        const float t = (0.01f - 0.3f) / d.y;  // the slab's top face y = 0.01
        const glm::vec3 p = s.camera.position + d * t;
        if (std::abs(p.x) > 1.9f || p.z < -7.9f || p.z > 7.9f) continue;  // clear of its edges
        ++expectedHits;
        const float got = f.surface[(static_cast<size_t>(y) * w + x) * 4 + 3];
        const float c = glm::dot(d, forward);
        const float e = acceleration.footprintHit ? render::kFootprintHitShare * (2.0f / h) * c * c / s.camera.focalLength : 0.0f;
        const float above = s.camera.position.y + d.y * got - 0.01f;  // over the slab's top, at the hit
        if (!(got <= t * (1.0f + 1e-2f) && above <= e * got + 1e-2f * t * -d.y)) ++missed;
      }
    EXPECT_GT(expectedHits, 200);
    EXPECT_EQ(missed, 0) << name;
  }
}

// Per-tile culling: every guard a tile drops is cullable and its box lies clear of every
// camera ray of the tile (pixel corners and centres, from the tile's start to the far limit;
// a slab test), tiles do drop subtrees, and the image stays the naive one.
TEST(Acceleration, TileCullingDropsOnlySubtreesTheTileCannotSee) {
  const scene::Scene s = scene::parseScene(scene::generateScene(48, 3), "generated.json");
  const int w = 61, h = 45;
  const Rendered naive = renderWith(s, false, w, h, 1.0);
  render::Acceleration culling = test::exact();  // the opt-in part on top of the default's tree walk
  culling.tileCulling = true;
  culling.gridLarge = false;
  const Rendered fast = renderWith(s, culling, w, h, 1.0);
  const std::vector<std::vector<unsigned>> culls = test::renderer().readTileCulls();
  const std::vector<float> start = test::renderer().readConeStart();
  const render::GpuScene gpu = render::flattenScene(s, 1.0, {.guards = true});
  const int tilesX = (w + render::kConeTile - 1) / render::kConeTile;
  ASSERT_EQ(culls.size(), start.size());
  size_t culled = 0;
  int rays = 0;
  for (size_t tile = 0; tile < culls.size(); ++tile) {
    const int x0 = static_cast<int>(tile) % tilesX * render::kConeTile, y0 = static_cast<int>(tile) / tilesX * render::kConeTile;
    const int x1 = std::min(x0 + render::kConeTile, w), y1 = std::min(y0 + render::kConeTile, h);
    culled += culls[tile].size();
    for (size_t k = 0; k < culls[tile].size(); ++k) {
      ASSERT_LT(culls[tile][k], gpu.nodes.size());
      const render::GpuNode& g = gpu.nodes[culls[tile][k]];
      ASSERT_EQ(g.header.x, render::kOpGuard);
      ASSERT_EQ(g.header.w, render::kGuardCullable);
      if (k > 0) {
        ASSERT_GT(culls[tile][k], culls[tile][k - 1]);  // ascending, as the walk reads them
      }
      const glm::vec3 lo(g.p0), hi(g.p1);
      for (int i = 0; i <= 2 * (x1 - x0); ++i)
        for (int j = 0; j <= 2 * (y1 - y0); ++j) {
          const glm::vec3 d = render::cameraRayDirection(s.camera, w, h, x0 + 0.5f * i, y0 + 0.5f * j);
          float near = start[tile], far = s.settings.maxDistance;
          for (int a = 0; a < 3; ++a) {
            const float t0 = (lo[a] - s.camera.position[a]) / d[a], t1 = (hi[a] - s.camera.position[a]) / d[a];
            near = std::max(near, std::min(t0, t1));
            far = std::min(far, std::max(t0, t1));
          }
          ++rays;
          ASSERT_GT(near, far) << "tile " << tile << " culls guard " << culls[tile][k] << " that a ray meets";
        }
    }
  }
  EXPECT_GT(culled, culls.size()) << "more than one dropped subtree a tile on average";
  EXPECT_GT(rays, 1000);
  EXPECT_LE(differingShare(naive.color, fast.color), 0.015);
  EXPECT_LE(differingShare(naive.surface, fast.surface), 0.01);
}

// Each part of the acceleration alone, and culling without the cone start, keeps the naive
// image, and each does its share of the work: guards and the members' grid cut primitive
// evaluations, the cone
// start cuts camera-ray steps, tile culling cuts primitive evaluations further (and steps: a
// culled member's box distance no longer shortens them).
TEST(Acceleration, EachPartAloneKeepsTheImage) {
  const scene::Scene s = scene::parseScene(scene::generateScene(48, 3), "generated.json");
  const int w = 48, h = 27;
  const Rendered naive = renderWith(s, render::Acceleration::none(), w, h);
  const Rendered guards = renderWith(s, test::exact({true, false, false, false, false, false, false, false, false, false}), w, h);
  const Rendered cone = renderWith(s, test::exact({true, true, false, false, false, false, false, false, false, false}), w, h);
  const Rendered culled = renderWith(s, test::exact({true, false, true, false, false, false, false, false, false, false}), w, h);
  const Rendered grid = renderWith(s, test::exact({false, false, false, false, false, true, false, false, false, false}), w, h);
  const Rendered all = renderWith(s, test::exact(), w, h);
  for (const Rendered* r : {&guards, &cone, &culled, &grid, &all}) {
    EXPECT_LE(differingShare(naive.color, r->color), 0.015);
    EXPECT_LE(differingShare(naive.surface, r->surface), 0.01);
  }
  EXPECT_LT(guards.stats.meanPrimitivesPerPixel, 0.67 * naive.stats.meanPrimitivesPerPixel);
  EXPECT_LT(grid.stats.meanPrimitivesPerPixel, 0.5 * naive.stats.meanPrimitivesPerPixel);
  EXPECT_LT(cone.stats.meanStepsPerPixel, guards.stats.meanStepsPerPixel);
  EXPECT_LT(culled.stats.meanPrimitivesPerPixel, guards.stats.meanPrimitivesPerPixel);
  // A culled subtree gives no box distance at all, so steps can only grow longer, not shorter.
  EXPECT_LE(culled.stats.meanStepsPerPixel, guards.stats.meanStepsPerPixel);
}

// The umbra exit (Acceleration::umbraExit) ends a soft-shadow ray once its penumbra estimate
// is at the umbra's factor, and traces none where the light adds nothing that the factor
// scales: the same image to the bit, the same camera rays, fewer scene evaluations. On the
// compiled walk (48 generated primitives), the members' grid (300), a naive frame with only
// the exit, and spheres lit from behind with a broad highlight (surfaces that face away from
// the light yet show its specular share), each with and without it; in the Shadow view too.
TEST(Acceleration, TheUmbraExitKeepsTheImageWithFewerEvaluations) {
  const scene::Scene small = scene::parseScene(scene::generateScene(48, 3), "generated.json");
  const scene::Scene large = scene::parseScene(scene::generateScene(300, 4), "generated.json");
  const scene::Scene backlit = scene::parseScene(R"({
    "camera": { "position": [0, 1.5, 6], "lookAt": [0, 0, 0], "fovDegrees": 50 },
    "lights": [ { "position": [2, 3, -6], "attenuation": [1, 0, 0], "shininess": 1 } ],
    "materials": { "white": { "color": [0.9, 0.9, 0.9] } },
    "render": { "aa": false, "bounces": 0 },
    "scene": { "type": "union", "children": [
      { "type": "plane", "offset": -1, "material": "white" },
      { "type": "sphere", "radius": 1, "material": "white" },
      { "type": "box", "halfSize": [0.6, 0.6, 0.6], "translate": [1.8, -0.4, 1], "material": "white" } ] }
  })", "backlit.json");
  render::Acceleration onlyExit = render::Acceleration::none();
  onlyExit.umbraExit = true;
  const std::pair<const scene::Scene*, render::Acceleration> cases[] = {
      {&small, render::Acceleration{}}, {&large, render::Acceleration{}}, {&small, onlyExit}, {&backlit, onlyExit}};
  for (const auto& [s, with] : cases) {
    render::Acceleration without = with;
    without.umbraExit = false;
    const Rendered a = renderWith(*s, with, 64, 36);
    const Rendered b = renderWith(*s, without, 64, 36);
    EXPECT_EQ(a.color, b.color);
    EXPECT_EQ(a.surface, b.surface);
    EXPECT_EQ(a.stats.meanStepsPerPixel, b.stats.meanStepsPerPixel);
    EXPECT_LT(a.stats.meanEvaluationsPerPixel, 0.99 * b.stats.meanEvaluationsPerPixel);
    EXPECT_EQ(a.stats.cutPixels, 0.0);
  }
  // The shadow factor itself, where the exit decides it.
  scene::Scene shadowView = large;
  shadowView.settings.view = render::DebugView::Shadow;
  render::Acceleration without;
  without.umbraExit = false;
  const Rendered a = renderWith(shadowView, render::Acceleration{}, 64, 36);
  const Rendered b = renderWith(shadowView, without, 64, 36);
  EXPECT_EQ(a.color, b.color);
  int umbra = 0;
  for (size_t i = 0; i < a.color.size(); i += 4) umbra += std::abs(a.color[i] - large.settings.umbra) < 1e-6f;
  EXPECT_GT(umbra, 50) << "pixels in the umbra, where the exit ends rays";
}

// A frame of the queue tests (64x36, t=1): which queues, in how many bands, the bounce queue's
// limit, the indirect passes' work groups in a row, the refine pass queued as on a GPU
// (Renderer::queueTheRefinePass) or not, as on llvmpipe.
struct QueuedFrame {
  bool bounces = true;
  bool pixels = true;
  int bands = 1;
  unsigned bounceLimit = ~0u;
  unsigned groupsX = ~0u;
  bool queueRefine = true;
  bool passPrograms = false;
  bool cameraPass = true;
  bool cameraPassAtAnySize = false;  // Renderer::takeTheCameraPassAtAnySize
  bool shadowPass = false;           // Renderer::useTheShadowPass
  const char* view = nullptr;  // a debug view's name (render::parseDebugView), else the scene's
};

Rendered renderQueued(const scene::Scene& s, const QueuedFrame& q) {
  render::Renderer& r = test::renderer();
  const int w = 64, h = 36;
  render::Acceleration a;
  a.bounceQueue = q.bounces;
  a.pixelQueue = q.pixels;
  a.cameraPass = q.cameraPass;
  r.setAcceleration(a);
  r.resize(w, h);
  const bool passPrograms = r.passPrograms();
  r.usePassPrograms(q.passPrograms);
  r.useTheShadowPass(q.shadowPass);
  r.uploadScene(s, 1.0);
  r.usePassPrograms(passPrograms);  // the driver's default from the next upload on
  r.limitBounceQueue(q.bounceLimit);
  r.limitGroupsX(q.groupsX);
  if (q.queueRefine) r.queueTheRefinePass();
  r.takeTheCameraPassAtAnySize(q.cameraPassAtAnySize);
  render::RenderSettings settings = s.settings;
  if (q.view) settings.view = render::parseDebugView(q.view).value();
  for (int b = 0; b < q.bands; ++b)
    r.render({s.camera, s.sky, settings}, glm::ivec4(0, h * b / q.bands, w, h * (b + 1) / q.bands - h * b / q.bands));
  Rendered out{r.readColor(), r.readSurface(), r.lastStats(), r.passProgramsUsed(), r.lastFrameCameraPass(),
               r.lastFrameShadowPass()};
  r.takeTheCameraPassAtAnySize(false);
  r.useTheShadowPass(false);
  r.resize(w + 1, h);  // the limits back to the driver's and the image's
  r.setAccelerated(true);
  return out;
}

// The queue and camera pass tests' scenes: the compiled walk (48 generated primitives) and the
// members' grid (300) with AA off, the reference scene with AA (adaptive AA's primary pass)
// and two bounces.
struct QueueScenes {
  scene::Scene small, large, thesis;
};

QueueScenes queueScenes() {
  QueueScenes s{scene::parseScene(scene::generateScene(48, 3), "generated.json"),
                scene::parseScene(scene::generateScene(300, 4), "generated.json"),
                scene::loadScene(test::sourcePath("scenes/thesis.json"))};
  s.small.settings.supersample = false;
  s.large.settings.supersample = false;
  s.thesis.settings.bounces = 2;
  s.thesis.settings.supersample = true;
  return s;
}

// The bounce queue (Acceleration::bounceQueue) traces the camera rays' first reflections in a
// pass of their own, and the pixel queue (Acceleration::pixelQueue) lets an invocation go on
// to the next pixel as soon as a chain ends: each alone and both give the image, surface and
// work counters of the frame without them, with AA off (the compiled walk at 48 generated
// primitives, the members' grid at 300) and with adaptive AA's primary pass (the reference
// scene, two bounces), in one dispatch and in bands (each band a queue of its own), and where
// the bounce queue is full (the rest in place). The refine pass queued as on a GPU
// (Renderer::queueTheRefinePass), and not, as on llvmpipe.
TEST(Acceleration, TheQueuesKeepTheImage) {
  const QueueScenes scenes = queueScenes();
  const scene::Scene &small = scenes.small, &large = scenes.large, &thesis = scenes.thesis;
  // Both queues off by their switches, as a GPU's defaults: their code is not in this
  // renderer's programs (SDF_NO_BOUNCE_QUEUE, SDF_NO_PIXEL_QUEUE).
  const auto without = test::rendererWith({{"RAYMARCH_BOUNCE_QUEUE", "off"}, {"RAYMARCH_PIXEL_QUEUE", "off"}});
  for (const scene::Scene* s : {&small, &large, &thesis}) {
    const Rendered inPlace = renderQueued(*s, {.bounces = false, .pixels = false});
    EXPECT_EQ(inPlace.stats.cutPixels, 0.0);
    for (const auto& [bounces, pixels] : {std::pair{true, false}, std::pair{false, true}, std::pair{true, true}}) {
      const Rendered queued = renderQueued(*s, {.bounces = bounces, .pixels = pixels});
      EXPECT_EQ(queued.color, inPlace.color) << bounces << pixels;
      EXPECT_EQ(queued.surface, inPlace.surface) << bounces << pixels;
      EXPECT_EQ(queued.stats.meanStepsPerPixel, inPlace.stats.meanStepsPerPixel);
      EXPECT_EQ(queued.stats.meanEvaluationsPerPixel, inPlace.stats.meanEvaluationsPerPixel);
      EXPECT_EQ(queued.stats.meanPrimitivesPerPixel, inPlace.stats.meanPrimitivesPerPixel);
      EXPECT_EQ(renderQueued(*s, {.bounces = bounces, .pixels = pixels, .bands = 3}).color, inPlace.color)
          << bounces << pixels;
    }
    EXPECT_EQ(renderQueued(*s, {.bounceLimit = 40}).color, inPlace.color);
    EXPECT_EQ(renderQueued(*s, {.queueRefine = false}).color, inPlace.color) << "llvmpipe's queue";
    // The frame without the queues' code is the same.
    without->resize(64, 36);
    without->uploadScene(*s, 1.0);
    without->render({s->camera, s->sky, s->settings});
    EXPECT_FALSE(without->bounceQueueAvailable());
    EXPECT_FALSE(without->pixelQueueAvailable());
    EXPECT_EQ(without->readColor(), inPlace.color) << "the queues' code left out";
    EXPECT_EQ(without->lastStats().meanEvaluationsPerPixel, inPlace.stats.meanEvaluationsPerPixel);
  }
}

// `with`, the frame `without` with part of its chain in a pass of its own (the camera pass,
// the shadow pass): on llvmpipe the same colour and surface to the bit (elsewhere within 0.1%
// of the pixels: each program its own rounding, as PassProgramsKeepTheImage), and the same
// steps, evaluations, primitives and refined pixels.
void expectTheSameFrame(const Rendered& with, const Rendered& without, const std::string& what) {
  if (test::glContext().info().renderer.find("llvmpipe") != std::string::npos) {
    EXPECT_EQ(with.color, without.color) << what;
    EXPECT_EQ(with.surface, without.surface) << what;
  } else {
    EXPECT_LE(differingShare(with.color, without.color), 0.001) << what;
  }
  EXPECT_EQ(with.stats.meanStepsPerPixel, without.stats.meanStepsPerPixel) << what;
  EXPECT_EQ(with.stats.meanEvaluationsPerPixel, without.stats.meanEvaluationsPerPixel) << what;
  EXPECT_EQ(with.stats.meanPrimitivesPerPixel, without.stats.meanPrimitivesPerPixel) << what;
  EXPECT_EQ(with.stats.refinedPixels, without.stats.refinedPixels) << what;
}

// `s` rendered as `fused` and as `split`, the same frame with part of its chain in a pass of
// its own (`ran` reads whether that pass ran): it did in `split` alone, neither cut a pixel
// short, and both give the same frame (expectTheSameFrame), `split` in 3 bands too (on
// llvmpipe, to the bit). Returns the `fused` frame.
Rendered expectTheSplitKeepsTheFrame(const scene::Scene& s, const QueuedFrame& fused, QueuedFrame split,
                                     bool (*ran)(const Rendered&), const std::string& what) {
  const Rendered without = renderQueued(s, fused);
  EXPECT_FALSE(ran(without)) << what;
  EXPECT_EQ(without.stats.cutPixels, 0.0) << what;
  const Rendered with = renderQueued(s, split);
  EXPECT_TRUE(ran(with)) << what << ": the pass ran";
  if (!ran(with)) return without;
  expectTheSameFrame(with, without, what);
  EXPECT_EQ(with.stats.cutPixels, 0.0) << what;
  split.bands = 3;
  if (test::glContext().info().renderer.find("llvmpipe") != std::string::npos) {
    EXPECT_EQ(renderQueued(s, split).color, without.color) << what << " in bands";
  }
  return without;
}

// The camera pass (Acceleration::cameraPass: the camera rays' march in a pass of its own, the
// image pass on from its records) gives the image, surface and work counters of the frame
// without it: the compiled walk (48 generated primitives) and the members' grid (300) with AA
// off, the reference scene with adaptive AA's primary pass and two bounces, the bounce queue
// on and off, in one dispatch and in bands, from one program and from pass programs (its own
// with the rest of the chain compiled out), and in the debug views that read the march (the
// steps and the cost heat maps, depth, object ids), all at any size
// (Renderer::takeTheCameraPassAtAnySize). It runs where the pixel queue is off and the camera
// rays are one a pixel: not with the pixel queue, nor with AA in a debug view (the 2x2 grid in
// the image pass); and by default from kCameraPassMinPrimitives primitives (or
// kCameraPassMinPixels pixels) only.
TEST(Acceleration, TheCameraPassKeepsTheImage) {
  const bool llvmpipe = test::glContext().info().renderer.find("llvmpipe") != std::string::npos;
  const QueueScenes scenes = queueScenes();
  const scene::Scene &small = scenes.small, &large = scenes.large, &thesis = scenes.thesis;
  for (const scene::Scene* s : {&small, &large, &thesis}) {
    for (const bool passPrograms : {false, true}) {
      for (const bool bounces : {false, true}) {
        const QueuedFrame fused{.bounces = bounces, .pixels = false, .passPrograms = passPrograms, .cameraPass = false};
        QueuedFrame split = fused;
        split.cameraPass = true;
        split.cameraPassAtAnySize = true;
        expectTheSplitKeepsTheFrame(*s, fused, split, [](const Rendered& r) { return r.cameraPass; },
                                    std::to_string(passPrograms) + std::to_string(bounces));
      }
    }
  }
  // The debug views, AA off (the small scene, one program).
  for (const char* view : {"steps", "cost", "depth", "object-id", "normals", "shadow"}) {
    const Rendered without = renderQueued(small, {.pixels = false, .cameraPass = false, .view = view});
    const Rendered with = renderQueued(small, {.pixels = false, .cameraPassAtAnySize = true, .view = view});
    ASSERT_TRUE(with.cameraPass) << view;
    if (llvmpipe) {
      EXPECT_EQ(with.color, without.color) << view;
    }
  }
  // Not with the pixel queue (where the driver has it), nor where AA's grid is the image pass's.
  if (test::renderer().pixelQueueAvailable()) {
    EXPECT_FALSE(renderQueued(small, {.cameraPassAtAnySize = true}).cameraPass);
  }
  EXPECT_FALSE(renderQueued(thesis, {.pixels = false, .cameraPassAtAnySize = true, .view = "steps"}).cameraPass);
  // By default: not at 48 or 300 primitives in a small image, from 1 000 primitives on.
  EXPECT_FALSE(renderQueued(small, {.pixels = false}).cameraPass);
  EXPECT_FALSE(renderQueued(large, {.pixels = false}).cameraPass);
  scene::Scene thousand = scene::parseScene(scene::generateScene(render::kCameraPassMinPrimitives, 5), "generated.json");
  thousand.settings.supersample = false;
  const Rendered taken = renderQueued(thousand, {.pixels = false});
  EXPECT_TRUE(taken.cameraPass);
  const Rendered fused = renderQueued(thousand, {.pixels = false, .cameraPass = false});
  if (llvmpipe) {
    EXPECT_EQ(taken.color, fused.color);
  }
  EXPECT_EQ(taken.stats.meanEvaluationsPerPixel, fused.stats.meanEvaluationsPerPixel);
}

// The shadow pass (Renderer::useTheShadowPass, after the camera pass) traces each camera hit's
// normal and first light's shadow ray, and the image pass goes on from them at the shading:
// the same image, surface and counters as the camera pass alone (compiled walk, grid and
// reference scene; one program and pass programs; bounce queue on and off; in bands; the debug
// views), and no shadow pass without the camera pass.
TEST(Acceleration, TheShadowPassKeepsTheImage) {
  const bool llvmpipe = test::glContext().info().renderer.find("llvmpipe") != std::string::npos;
  const QueueScenes scenes = queueScenes();
  const scene::Scene &small = scenes.small, &large = scenes.large, &thesis = scenes.thesis;
  for (const scene::Scene* s : {&small, &large, &thesis}) {
    for (const bool passPrograms : {false, true}) {
      for (const bool bounces : {false, true}) {
        const QueuedFrame camera{.bounces = bounces, .pixels = false, .passPrograms = passPrograms, .cameraPassAtAnySize = true};
        QueuedFrame split = camera;
        split.shadowPass = true;
        const Rendered without = expectTheSplitKeepsTheFrame(*s, camera, split, [](const Rendered& r) { return r.shadowPass; },
                                                             std::to_string(passPrograms) + std::to_string(bounces));
        EXPECT_TRUE(without.cameraPass);
      }
    }
  }
  // The debug views, AA off (the small scene, one program); the Cost view counts the shadow
  // pass's evaluations in its pixels.
  for (const char* view : {"steps", "cost", "depth", "object-id", "normals", "shadow"}) {
    const Rendered without = renderQueued(small, {.pixels = false, .cameraPassAtAnySize = true, .view = view});
    const Rendered with = renderQueued(small, {.pixels = false, .cameraPassAtAnySize = true, .shadowPass = true, .view = view});
    ASSERT_TRUE(with.shadowPass) << view;
    if (llvmpipe) {
      EXPECT_EQ(with.color, without.color) << view;
    }
  }
  // Two lights (the second's shadow rays in the image pass) and none (no shadow pass).
  scene::Scene lit = small;
  lit.lights.push_back(lit.lights.front());
  lit.lights.back().position += glm::vec3(-6.0f, 1.0f, 4.0f);
  const Rendered two = renderQueued(lit, {.pixels = false, .cameraPassAtAnySize = true, .shadowPass = true});
  ASSERT_TRUE(two.shadowPass);
  const Rendered twoWithout = renderQueued(lit, {.pixels = false, .cameraPassAtAnySize = true});
  if (llvmpipe) {
    EXPECT_EQ(two.color, twoWithout.color);
  }
  EXPECT_EQ(two.stats.meanEvaluationsPerPixel, twoWithout.stats.meanEvaluationsPerPixel);
  EXPECT_NE(two.color, renderQueued(small, {.pixels = false, .cameraPassAtAnySize = true}).color) << "the second light shows";
  scene::Scene dark = small;
  dark.lights.clear();
  EXPECT_FALSE(renderQueued(dark, {.pixels = false, .cameraPassAtAnySize = true, .shadowPass = true}).shadowPass);
  // Not without the camera pass.
  EXPECT_FALSE(renderQueued(small, {.pixels = false, .cameraPass = false, .shadowPass = true}).shadowPass);
  EXPECT_FALSE(renderQueued(small, {.pixels = false, .shadowPass = true}).shadowPass);
}

// On llvmpipe (whose loops end after 65 535 iterations an invocation) the pixel queue cuts no
// ray short where the frame without it cuts none: 100 000 generated primitives at 192x108,
// adaptive AA, two bounces (with the refine pass queued, 8 to 11 pixels were cut short).
TEST(Acceleration, ThePixelQueueKeepsLlvmpipesLoopLimit) {
  render::Renderer& r = test::renderer();
  if (test::glContext().info().renderer.find("llvmpipe") == std::string::npos) GTEST_SKIP() << "not llvmpipe";
  scene::Scene s = scene::parseScene(scene::generateScene(100000, 1), "generated.json");
  s.settings.supersample = true;
  s.settings.bounces = 2;
  r.setAcceleration(render::Acceleration{});
  r.resize(192, 108);
  r.uploadScene(s, 0.0);
  r.render({s.camera, s.sky, s.settings});
  EXPECT_EQ(r.lastStats().cutPixels, 0.0);
  EXPECT_GT(r.lastStats().refinedPixels, 500.0);
  r.setAccelerated(true);
}

// The indirectly dispatched passes (the refine list, the bounce queue) fill further rows of
// work groups where they need more than the driver's maximum count in x (on llvmpipe, past
// 524 280 refine pixels): with rows of 1 and of 3 groups the frame is the same, with and
// without the pixel queue.
TEST(Acceleration, TheIndirectPassesSpreadPastTheGroupLimit) {
  scene::Scene thesis = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  thesis.settings.bounces = 2;
  thesis.settings.supersample = true;
  for (const bool pixels : {false, true}) {
    const Rendered wide = renderQueued(thesis, {.pixels = pixels});
    for (const unsigned groups : {1u, 3u}) {
      const Rendered rows = renderQueued(thesis, {.pixels = pixels, .groupsX = groups});
      EXPECT_EQ(rows.color, wide.color) << pixels << " " << groups;
      EXPECT_EQ(rows.stats.meanStepsPerPixel, wide.stats.meanStepsPerPixel) << pixels << " " << groups;
      EXPECT_EQ(rows.stats.meanEvaluationsPerPixel, wide.stats.meanEvaluationsPerPixel) << pixels << " " << groups;
    }
  }
}

// A light low over the floor: its shadow rays leave the plane at a grazing angle, where the
// plane's own penumbra, k sigma, is below 1 (the factor darkens away from the light).
constexpr const char* kLowLight = R"({
  "camera": {"position": [0, 6, 14], "lookAt": [0, 0, 0]},
  "lights": [{"type": "point", "position": [40, 1, -5]}],
  "scene": {"type": "union", "children": [
    {"type": "plane", "normal": [0, 1, 0], "offset": 0},
    {"type": "sphere", "radius": 1, "translate": [0, 1, 0]},
    {"type": "box", "halfSize": [0.5, 0.5, 0.5], "translate": [-3, 0.5, 2]}]}})";

// The plane march (Acceleration::planeMarch): above a ground plane, the steps of a ray that
// fall short of its first stretch near another member's box (grown by the plane's distance
// there) are taken in closed form, to the march's end where that comes first, and hits clear
// of the boxes take the plane's normal. The image is the one of the step-by-step march
// within rounding, with the same camera-ray steps (as counted; with the members' grid up to 1%
// fewer) and a third fewer scene evaluations with the members' grid (fewer where the limits
// end the far floor's rays: the distance limit, whose edge crosses the floor, and the step
// limit), under 0.4 with the compiled walk of the reference scene (two bounces), whose
// shadow rays take their samples near the plane in closed form: the Shadow view's factor and
// hard shadows the same too. Between members far apart, each one's own box leaves most rays
// clear: a tenth of the evaluations (with the box of them all, 0.3). The tree walk, whose
// hierarchy lists no members, gets its plane from the members' flattening, with the plane's
// object id in its own records. The plane found is the
// floor's: away from the box the scene's distance is the plane's, and every other primitive
// is in the box and in one of its bins.
TEST(Acceleration, ThePlaneMarchKeepsTheImageWithFewerEvaluations) {
  const scene::Scene generated = scene::parseScene(scene::generateScene(300, 4), "generated.json");
  const render::GpuScene gpu = render::flattenScene(generated, 0.0, {.guards = true, .hierarchy = false});
  const render::GroundPlane ground = render::findGroundPlane(gpu);
  ASSERT_TRUE(ground.found);
  for (const glm::vec3 p : {glm::vec3(ground.hi.x + 40.0f, 0.5f, ground.lo.z - 30.0f), glm::vec3(ground.lo.x - 50.0f, 7.0f, ground.hi.z + 5.0f),
                            glm::vec3(0.5f * (ground.lo.x + ground.hi.x), ground.lo.y - 60.0f, -300.0f)})
    EXPECT_NEAR(glm::dot(glm::vec3(ground.plane), p) + ground.plane.w, sdf::evaluate(gpu, p).distance, 1e-4f * (1.0f + std::abs(p.y)));
  // Every primitive record but the plane's inside the box, and inside one of its bins.
  int inside = 0, inBoxes = 0;
  for (const render::GpuNode& n : gpu.nodes) {
    if (n.header.x >= render::kOpUnion || n.header.x == render::kOpPlane) continue;
    // The object's origin: objectFromWorld (rows) maps it to 0.
    const glm::mat3 rows = glm::transpose(glm::mat3(glm::vec3(n.objectFromWorld[0]), glm::vec3(n.objectFromWorld[1]), glm::vec3(n.objectFromWorld[2])));
    const glm::vec3 centre = -glm::inverse(rows) * glm::vec3(n.objectFromWorld[0].w, n.objectFromWorld[1].w, n.objectFromWorld[2].w);
    inside += glm::all(glm::greaterThanEqual(centre, ground.lo)) && glm::all(glm::lessThanEqual(centre, ground.hi));
    bool binned = false;
    for (int b = 0; b < ground.boxCount; ++b)
      binned |= glm::all(glm::greaterThanEqual(centre, ground.boxLo[b])) && glm::all(glm::lessThanEqual(centre, ground.boxHi[b]));
    inBoxes += binned;
  }
  EXPECT_EQ(inside, 300);
  EXPECT_EQ(inBoxes, 300);
  // 300 members in 8 bins, each smaller than the whole box.
  ASSERT_EQ(ground.boxCount, render::GroundPlane::kMaxBoxes);
  for (int b = 0; b < ground.boxCount; ++b) {
    const glm::vec3 whole = ground.hi - ground.lo, bin = ground.boxHi[b] - ground.boxLo[b];
    EXPECT_LT(bin.x * bin.y * bin.z, 0.5f * whole.x * whole.y * whole.z) << b;
  }
  struct Case {
    const char* name;
    const scene::Scene* scene;
    int maxSteps;
    float maxDistance;
    double evaluations;  // at most this share of the step-by-step march's
    render::DebugView view = render::DebugView::Shaded;
    render::ShadowMode shadows = render::ShadowMode::Soft;
    // The Steps view's full scale: a step is 4 / heatmapMaxSteps of a channel, which shows
    // each pixel's count. Rounding moves a hit or a miss by a step either way at a few pixels
    // (0.4% of components), the steps counted the same on the whole.
    int heatmapMaxSteps = 0;
    bool treeWalk = false;  // neither the compiled walk nor the members' grid
  };
  scene::Scene thesis = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  thesis.settings.bounces = 2;
  const scene::Scene grazing = scene::parseScene(kLowLight, "grazing.json");
  // bench/scenes: members far apart over the floor (the rays between them clear of each
  // member's box, not of the box of them all); a floor that two shapes melt into (a smooth
  // union member) beside a torus; a room (floor, ceiling, three walls along the world axes).
  const scene::Scene sparse = scene::loadScene(test::sourcePath("bench/scenes/sparse_floor.json"));
  const scene::Scene blended = scene::loadScene(test::sourcePath("bench/scenes/smooth_floor.json"));
  const scene::Scene room = scene::loadScene(test::sourcePath("bench/scenes/room.json"));
  ASSERT_TRUE(render::findGroundPlane(render::flattenScene(thesis, 1.0, {.guards = true, .hierarchy = false})).found);
  // The gallery: 24 bounded members and an infinite cylinder (a box of its own, unbounded in
  // y only), the bounded ones in the 4 bins left.
  const scene::Scene gallery = scene::loadScene(test::sourcePath("scenes/gallery.json"));
  {
    const render::GroundPlane g = render::findGroundPlane(render::flattenScene(gallery, 0.0, {.guards = true, .hierarchy = false}));
    ASSERT_TRUE(g.found);
    EXPECT_EQ(g.boxCount, 5);
    EXPECT_EQ(g.boxLo[0].y, -render::GroundPlane::kFar);
    EXPECT_EQ(g.boxHi[0].y, render::GroundPlane::kFar);
    EXPECT_NEAR(g.boxLo[0].x, -6.6f - 0.35f, 1e-3f);  // "cylinder": radius 0.35 at x = -6.6, z = -2.2
    EXPECT_NEAR(g.boxHi[0].z, -2.2f + 0.35f, 1e-3f);
  }
  for (const Case c : {Case{"limits as set", &generated, 0, 0.0f, 0.7}, Case{"distance limit", &generated, 0, 50.0f, 0.9},
                       Case{"step limit", &generated, 9, 0.0f, 0.9}, Case{"compiled walk", &thesis, 0, 0.0f, 0.4},
                       Case{"shadow view", &thesis, 0, 0.0f, 0.4, render::DebugView::Shadow},
                       Case{"hard shadows", &thesis, 0, 0.0f, 0.4, render::DebugView::Shaded, render::ShadowMode::Hard},
                       Case{"grazing light", &grazing, 0, 0.0f, 0.6, render::DebugView::Shadow},
                       Case{"sparse members", &sparse, 0, 0.0f, 0.1},
                       Case{"infinite cylinder", &gallery, 0, 0.0f, 0.5},
                       Case{"smooth union with the floor", &blended, 0, 0.0f, 0.15},
                       Case{"a room", &room, 0, 0.0f, 0.75},
                       Case{"tree walk, smooth union with the floor", &blended, 0, 0.0f, 0.15, render::DebugView::Shaded, render::ShadowMode::Soft, 0, true},
                       Case{"tree walk", &thesis, 0, 0.0f, 0.4, render::DebugView::Shaded, render::ShadowMode::Soft, 0, true},
                       // The hierarchy's records ahead of the plane's: its object id found again.
                       Case{"tree walk, object ids", &generated, 0, 0.0f, 0.7, render::DebugView::ObjectId, render::ShadowMode::Soft, 0, true},
                       Case{"steps, sparse members", &sparse, 0, 0.0f, 0.1, render::DebugView::Steps, render::ShadowMode::Soft, 128},
                       Case{"steps, compiled walk", &thesis, 0, 0.0f, 0.4, render::DebugView::Steps, render::ShadowMode::Soft, 256}}) {
    SCOPED_TRACE(c.name);
    scene::Scene s = *c.scene;
    s.settings.view = c.view;
    s.settings.shadows = c.shadows;
    s.settings.heatmapMaxSteps = c.heatmapMaxSteps;
    if (c.maxSteps > 0) s.settings.maxSteps = c.maxSteps;
    if (c.maxDistance > 0.0f) s.settings.maxDistance = c.maxDistance;
    render::Acceleration on = test::exact();
    if (c.treeWalk) on.compiledWalk = on.grid = on.gridLarge = false;
    render::Acceleration off = on;
    off.planeMarch = false;
    const double t = c.scene == &thesis ? 1.0 : 0.0;
    if (c.scene == &grazing) {  // the plane's own penumbra is in the factor
      const Rendered lit = renderWith(s, off, 96, 54, t);
      int penumbra = 0;
      for (size_t i = 0; i < lit.color.size(); i += 4) penumbra += lit.color[i] > 0.1f && lit.color[i] < 0.9f;
      EXPECT_GT(penumbra, 96 * 54 / 4);
    }
    const Rendered stepped = renderWith(s, off, 96, 54, t);
    const Rendered closed = renderWith(s, on, 96, 54, t);
    EXPECT_TRUE(test::renderer().groundPlane().found);
    EXPECT_EQ(test::renderer().walkCompiled(), !c.treeWalk && c.scene != &generated);
    EXPECT_EQ(test::renderer().grid().usable(), !c.treeWalk && c.scene == &generated);
    EXPECT_LT(differingShare(closed.color, stepped.color), c.heatmapMaxSteps > 0 ? 0.01 : 0.002);
    EXPECT_LT(differingShare(closed.surface, stepped.surface), 0.002);
    // On the whole within 0.15/255 (0.08/255 at most as built: rounding at a few pixels); a
    // shadow estimate taken one sample early or late darkens the low light's penumbra by 0.6/255.
    double sum = 0.0;
    for (size_t i = 0; i < closed.color.size(); ++i) sum += std::abs(closed.color[i] - stepped.color[i]);
    EXPECT_LT(255.0 * sum / static_cast<double>(closed.color.size()), 0.15);
    if (c.scene == &generated) {
      // The members' grid's step-by-step march takes shorter steps than the plane's in places
      // (a cell's bound) that the closed form takes as the plane's: a few fewer steps.
      EXPECT_LE(closed.stats.meanStepsPerPixel, 1.002 * stepped.stats.meanStepsPerPixel);
      EXPECT_GE(closed.stats.meanStepsPerPixel, 0.99 * stepped.stats.meanStepsPerPixel);
    } else {
      EXPECT_NEAR(closed.stats.meanStepsPerPixel, stepped.stats.meanStepsPerPixel, 0.002 * stepped.stats.meanStepsPerPixel);
    }
    EXPECT_LT(closed.stats.meanEvaluationsPerPixel, c.evaluations * stepped.stats.meanEvaluationsPerPixel);
    int misses = 0;
    for (size_t i = 3; i < stepped.surface.size(); i += 4) misses += stepped.surface[i] < 0.0f;
    if (c.maxSteps > 0 || c.maxDistance > 0.0f) {
      EXPECT_GT(misses, 96 * 54 / 20);  // the limit ends rays
    }
  }
}

// The light exit: a shadow ray ends, with the factor it has, once no later sample can lower its
// estimate. The frame is the same to the bit as with every shadow ray marched to its end (the
// light, the step limit or the umbra): soft and hard shadows, a point and a directional light,
// the plane's own penumbra under a low light, reflections, every walk, blends and ellipsoids
// (their boxes grown by GpuMember::slack and stretch: the gallery, the generated scenes); and
// it takes fewer evaluations. Where some member's distance is a bound that may be far below
// the true one (a displacement divided by its Lipschitz factor and a twist: the showcase's; a
// custom gyroid), its box is never clear: without that, the exit would drop the false penumbra
// that the march reads far from such a member (3.4% of the showcase's colour components off
// by more than 3/255, the far floor lit where the march darkens it).
TEST(Acceleration, TheLightExitKeepsTheShadowsWithFewerEvaluations) {
  scene::Scene thesis = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  thesis.settings.bounces = 2;
  const scene::Scene gallery = scene::loadScene(test::sourcePath("scenes/gallery.json"));
  const scene::Scene room = scene::loadScene(test::sourcePath("bench/scenes/room.json"));
  const scene::Scene blended = scene::loadScene(test::sourcePath("bench/scenes/smooth_floor.json"));
  const scene::Scene generated = scene::parseScene(scene::generateScene(300, 4), "generated.json");
  const scene::Scene showcase = scene::loadScene(test::sourcePath("scenes/showcase.json"));
  const scene::Scene custom = scene::loadScene(test::sourcePath("scenes/custom.json"));
  // A low point light (kLowLight) and a sun.
  const scene::Scene grazing = scene::parseScene(kLowLight, "grazing.json");
  const scene::Scene sun = scene::parseScene(R"({
    "camera": {"position": [0, 4, 12], "lookAt": [0, 0.5, 0]},
    "lights": [{"type": "directional", "direction": [-0.4, 1, 0.3]}],
    "scene": {"type": "union", "children": [
      {"type": "plane", "normal": [0, 1, 0], "offset": 0},
      {"type": "torus", "majorRadius": 1, "minorRadius": 0.3, "translate": [-1.5, 0.3, 0]},
      {"type": "capsule", "a": [0, 0, 0], "b": [0, 2, 0], "radius": 0.4, "translate": [1.5, 0.4, -1]}]}})", "sun.json");
  const scene::Scene csg = scene::loadScene(test::sourcePath("scenes/csg.json"));
  struct Case {
    const char* name;
    const scene::Scene* scene;
    double evaluations;  // at most this share of the frame's without the exit
    render::DebugView view = render::DebugView::Shaded;
    render::ShadowMode shadows = render::ShadowMode::Soft;
    bool treeWalk = false;
  };
  for (const Case c : {Case{"compiled walk, two bounces", &thesis, 0.96}, Case{"shadow view", &thesis, 0.96, render::DebugView::Shadow},
                       Case{"hard shadows", &thesis, 0.96, render::DebugView::Shaded, render::ShadowMode::Hard},
                       Case{"tree walk", &thesis, 0.96, render::DebugView::Shaded, render::ShadowMode::Soft, true},
                       Case{"gallery", &gallery, 0.8}, Case{"a room", &room, 0.7},
                       Case{"smooth union with the floor", &blended, 0.8}, Case{"members' grid", &generated, 0.9},
                       Case{"low light (the plane march's already)", &grazing, 1.0, render::DebugView::Shadow},
                       Case{"sun", &sun, 0.2}, Case{"displaced and twisted", &showcase, 0.8}, Case{"custom gyroid", &custom, 1.0},
                       Case{"intersections (csg)", &csg, 0.9},
                       Case{"displaced and twisted, hard shadows", &showcase, 0.9, render::DebugView::Shaded, render::ShadowMode::Hard},
                       Case{"gallery, hard shadows", &gallery, 0.9, render::DebugView::Shaded, render::ShadowMode::Hard}}) {
    SCOPED_TRACE(c.name);
    scene::Scene s = *c.scene;
    s.settings.view = c.view;
    s.settings.shadows = c.shadows;
    render::Acceleration on;
    if (c.treeWalk) on.compiledWalk = on.grid = on.gridLarge = false;
    render::Acceleration off = on;
    off.lightExit = false;
    const double t = c.scene == &thesis || c.scene == &custom || c.scene == &showcase ? 1.0 : 0.0;
    const Rendered marched = renderWith(s, off, 96, 54, t);
    const Rendered exited = renderWith(s, on, 96, 54, t);
    ASSERT_TRUE(test::renderer().groundPlane().found);
    EXPECT_EQ(exited.color, marched.color);
    EXPECT_EQ(exited.surface, marched.surface);
    EXPECT_EQ(exited.stats.meanStepsPerPixel, marched.stats.meanStepsPerPixel);
    if (c.evaluations < 1.0) {
      EXPECT_LT(exited.stats.meanEvaluationsPerPixel, c.evaluations * marched.stats.meanEvaluationsPerPixel);
    } else {
      EXPECT_LE(exited.stats.meanEvaluationsPerPixel, marched.stats.meanEvaluationsPerPixel);
    }
    std::printf("%s: %.2f -> %.2f evaluations a pixel\n", c.name, marched.stats.meanEvaluationsPerPixel,
                exited.stats.meanEvaluationsPerPixel);
  }
}

// The compiled walk reads its records from a uniform block (SDF_WALK_RECORDS) where they take
// at most render::kWalkRecordsMaxBytes, else from the storage buffer: the same frame, surface
// and work to the last count either way, with the scene's own AA and bounces, tile culling on
// (each guard's flag read by walkCulled) and off, and after a parameter edit that moves the
// shapes (the block is the records' buffer: no stale copy). The reference scene (13 records),
// the showcase (25, its twist, bend and displacement through DOMAIN_FINISH) and the csg (24).
TEST(Acceleration, TheWalksRecordsFromAUniformBlockKeepTheFrame) {
  scene::Scene thesis = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  thesis.settings.bounces = 2;
  const scene::Scene showcase = scene::loadScene(test::sourcePath("scenes/showcase.json"));
  const scene::Scene csg = scene::loadScene(test::sourcePath("scenes/csg.json"));
  const auto uniform = test::rendererWith({{"RAYMARCH_WALK_RECORDS_MAX", "65536"}});
  const auto storage = test::rendererWith({{"RAYMARCH_WALK_RECORDS", "storage"}});
  render::Renderer& plain = test::renderer();
  plain.setAcceleration(render::Acceleration{});
  render::Acceleration culled;
  culled.tileCulling = true;
  for (const scene::Scene* s : std::initializer_list<const scene::Scene*>{&thesis, &showcase, &csg}) {
    // The default's choice: the block only for records of at most kWalkRecordsMaxBytes.
    plain.resize(8, 8);
    plain.uploadScene(*s, 1.0);
    ASSERT_TRUE(plain.walkCompiled());
    EXPECT_EQ(plain.walkRecordsUniform(), s == &thesis);
    // llvmpipe's default takes the light exit with the block too (a GPU's does not:
    // DriverDefaults::lightExitWithBlock, Acceleration.DriverDefaultsAndTheirSwitches).
    EXPECT_TRUE(plain.lightExitTaken());
    for (const render::Acceleration& acceleration : {render::Acceleration{}, culled}) {
      for (double time : {1.0, 0.35}) {
        Rendered frames[2];
        for (int k = 0; k < 2; ++k) {
          render::Renderer& r = k == 0 ? *storage : *uniform;
          r.setAcceleration(acceleration);
          r.resize(96, 54);
          r.uploadScene(*s, time);
          r.render({s->camera, s->sky, s->settings});
          ASSERT_EQ(r.walkRecordsUniform(), k == 1);
          frames[k] = {r.readColor(), r.readSurface(), r.lastStats()};
        }
        SCOPED_TRACE(std::string(s == &thesis ? "thesis" : s == &showcase ? "showcase" : "csg") + " t=" +
                     std::to_string(time) + (acceleration.tileCulling ? " culled" : ""));
        EXPECT_EQ(frames[1].color, frames[0].color);
        EXPECT_EQ(frames[1].surface, frames[0].surface);
        EXPECT_EQ(frames[1].stats.meanStepsPerPixel, frames[0].stats.meanStepsPerPixel);
        EXPECT_EQ(frames[1].stats.meanEvaluationsPerPixel, frames[0].stats.meanEvaluationsPerPixel);
        EXPECT_EQ(frames[1].stats.meanPrimitivesPerPixel, frames[0].stats.meanPrimitivesPerPixel);
        EXPECT_EQ(frames[1].stats.refinedPixels, frames[0].stats.refinedPixels);
      }
    }
  }
  plain.resize(97, 54);  // the next test's size anew
}

// GpuMember::slack and stretch in closed form: exact distances 0 and 1, a blend its radius
// (world units), an ellipsoid r_max / r_min and r_max - r_min (padded) or, flat, 1 and r_max
// (its ball's bound, which then grows a box less), a bound that may be far
// below the true distance slack GroundPlane::kFar; a bin of the ground plane's boxes takes its
// members' largest.
TEST(Acceleration, AMembersSlackIsHowFarBelowItsBoxItsDistanceMayBe) {
  const scene::Scene s = scene::parseScene(R"({
    "scene": {"type": "union", "children": [
      {"type": "plane", "normal": [0, 1, 0], "offset": 0},
      {"type": "sphere", "radius": 1, "translate": [0, 1, 0]},
      {"type": "union", "children": [{"type": "box", "halfSize": [1, 1, 1]}, {"type": "torus", "majorRadius": 1, "minorRadius": 0.2}],
       "translate": [4, 1, 0]},
      {"type": "smoothUnion", "radius": 0.3, "scale": 2, "translate": [8, 1, 0], "children": [
        {"type": "sphere", "radius": 1}, {"type": "sphere", "radius": 1, "translate": [1, 0, 0]}]},
      {"type": "subtraction", "translate": [12, 1, 0], "children": [
        {"type": "box", "halfSize": [1, 1, 1]}, {"type": "sphere", "radius": 1.2}]},
      {"type": "ellipsoid", "radii": [1, 0.3, 0.5], "translate": [16, 1, 0]},
      {"type": "twist", "rate": 1, "translate": [20, 1, 0], "children": [{"type": "box", "halfSize": [0.5, 1, 0.5]}]},
      {"type": "intersection", "translate": [24, 1, 0], "children": [
        {"type": "box", "halfSize": [1, 1, 1]}, {"type": "sphere", "radius": 1.3}]}]}})", "slack.json");
  const render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false});
  // The plain union's box and torus are members of their own (the top-level union's).
  ASSERT_EQ(gpu.members.size(), 9u);
  const float far = render::GroundPlane::kFar;
  // The smooth union none (it lowers the minimum by up to k / 4 and its box is grown by
  // k / 4); the twist none (its value is at least the distance to the cylinder holding its
  // child); the intersection sqrt(3).
  // The ellipsoid (1, 0.3, 0.5) is flat: its ball's bound (r_max, 1).
  const float expected[9] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f};
  const float stretched[9] = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f, std::sqrt(3.0f)};
  for (size_t i = 0; i < 9; ++i) {
    EXPECT_NEAR(gpu.members[i].slack, expected[i], 1e-4f * (1.0f + expected[i])) << i;
    EXPECT_NEAR(gpu.members[i].stretch, stretched[i], 1e-4f) << i;
  }
  const render::GroundPlane ground = render::findGroundPlane(gpu);
  ASSERT_TRUE(ground.found);
  ASSERT_EQ(ground.boxCount, 8);  // one box a bounded member: they fit the slots
  for (int b = 0; b < ground.boxCount; ++b) {
    EXPECT_NEAR(ground.boxSlack[b], expected[b + 1], 1e-4f * (1.0f + expected[b + 1])) << b;
    EXPECT_NEAR(ground.boxStretch[b], stretched[b + 1], 1e-4f) << b;
  }
  // The padding: never below the closed form.
  EXPECT_GE(gpu.members[6].stretch, 1.0f);
  EXPECT_GE(gpu.members[6].slack, 1.0f);
  // Nested: an ellipsoid in a smooth union (its slack, then (m - 1) k / 4), in a domain scaled
  // by 2 (the slack scaled); a displacement (A = 0.1, L = 0.5) of a chamfer union (r / sqrt(2)
  // less the box's r / 2, and sqrt(2)); an intersection of an intersection (sqrt(3) once); a
  // custom function kFar, and an onion of a twist of it none (the cylinder's distance, then
  // m = 1).
  const scene::Scene nested = scene::parseScene(R"json({
    "functions": {"blob": {"glsl": ["float blob(vec3 p) { return length(p) - 1.0; }"], "lipschitz": 1, "bounds": [1, 1, 1]}},
    "scene": {"type": "union", "children": [
      {"type": "plane", "normal": [0, 1, 0], "offset": 0},
      {"type": "elongate", "amount": [0.5, 0, 0], "scale": 2, "translate": [0, 1, 0], "children": [
        {"type": "smoothUnion", "radius": 0.4, "children": [
          {"type": "ellipsoid", "radii": [1, 0.5, 0.5]}, {"type": "sphere", "radius": 0.5, "translate": [1, 0, 0]}]}]},
      {"type": "displace", "expression": "0.1 * sin(4 * x)", "lipschitz": 0.5, "maxAmount": 0.1, "translate": [6, 1, 0], "children": [
        {"type": "chamferUnion", "radius": 0.2, "children": [{"type": "box", "halfSize": [1, 1, 1]}, {"type": "sphere", "radius": 1, "translate": [1, 0, 0]}]}]},
      {"type": "intersection", "translate": [12, 1, 0], "children": [
        {"type": "intersection", "children": [{"type": "box", "halfSize": [1, 1, 1]}, {"type": "sphere", "radius": 1.3}]},
        {"type": "sphere", "radius": 1.2, "translate": [0.3, 0, 0]}]},
      {"type": "blob", "translate": [18, 1, 0]},
      {"type": "onion", "thickness": 0.05, "translate": [24, 1, 0], "children": [
        {"type": "twist", "rate": 1, "children": [{"type": "blob"}]}]}]}})json", "nested.json");
  const render::GpuScene deep = render::flattenScene(nested, 0.0, {.guards = true, .hierarchy = false});
  ASSERT_EQ(deep.members.size(), 6u);
  const float nestedSlack[6] = {0.0f, 2.0f * (0.5f + (2.0f - 1.0f) * 0.25f * 0.4f),
                                (0.70710678f - 0.5f) * 0.2f + (1.41421356f - 1.0f) * 0.1f, 0.0f, far, 0.0f};
  const float nestedStretch[6] = {1.0f, 2.0f, 1.41421356f * 1.5f, std::sqrt(3.0f), 1.0f, 1.0f};
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(deep.members[i].slack, nestedSlack[i], 1e-4f * (1.0f + nestedSlack[i])) << i;
    EXPECT_NEAR(deep.members[i].stretch, nestedStretch[i], 1e-4f) << i;
  }
  // 300 generated members in 8 bins: each bin holds an ellipsoid and smooth clusters.
  const render::GpuScene many = render::flattenScene(scene::parseScene(scene::generateScene(300, 4), "generated.json"), 0.0,
                                                     {.guards = true, .hierarchy = false});
  const render::GroundPlane binned = render::findGroundPlane(many);
  ASSERT_EQ(binned.boxCount, render::GroundPlane::kMaxBoxes);
  for (int b = 0; b < binned.boxCount; ++b) {
    EXPECT_GT(binned.boxStretch[b], 1.0f) << b;
    EXPECT_LT(binned.boxSlack[b], 10.0f) << b;
  }
}

// The bound that GpuMember::slack and stretch state, f >= (dist - slack) / stretch wherever
// dist >= slack (dist: the distance to the member's box), checked on the CPU evaluator at
// random points around each member: crossed bars (their intersection a cube, whose diagonals
// read the bars' distances, down to 1 / sqrt(3) of the cube's box distance; and nested, less
// a sphere: sqrt(3) once for the nest), a flat ellipsoid
// and one in a scaled domain, blends, rounding, an onion, a displaced sphere (the showcase's),
// twisted and bent bars, repetition and a mirror. The member is the scene's only one but a
// plane 1000 units below.
TEST(Acceleration, AMembersDistanceIsNoNearerThanItsSlackAllows) {
  const std::vector<std::string> members = {
      R"m({"type": "intersection", "translate": [0, 1.2, 0], "children": [{"type": "box", "halfSize": [3, 0.8, 0.8]},
          {"type": "box", "halfSize": [0.8, 3, 0.8]}, {"type": "box", "halfSize": [0.8, 0.8, 3]}]})m",
      R"m({"type": "subtraction", "children": [{"type": "intersection", "children": [
          {"type": "intersection", "children": [{"type": "box", "halfSize": [3, 0.5, 0.5]}, {"type": "box", "halfSize": [0.5, 3, 0.5]}]},
          {"type": "box", "halfSize": [0.5, 0.5, 3]}]}, {"type": "sphere", "radius": 0.6}]})m",
      R"m({"type": "ellipsoid", "radii": [1.5, 0.1, 1], "rotate": [0, 30, 0]})m",
      R"m({"type": "elongate", "amount": [0.5, 0, 0], "scale": 2, "children": [{"type": "repeat", "period": [0, 0, 0], "children": [{"type": "ellipsoid", "radii": [1.5, 0.1, 1]}]}]})m",
      R"m({"type": "elongate", "amount": [0.5, 0, 0], "scale": 2, "children": [{"type": "smoothUnion", "radius": 0.4, "children": [
          {"type": "ellipsoid", "radii": [1, 0.2, 0.5]}, {"type": "sphere", "radius": 0.5, "translate": [1, 0, 0]}]}]})m",
      R"m({"type": "smoothUnion", "radius": 0.8, "children": [{"type": "sphere", "radius": 0.5, "translate": [-0.5, 0, 0]},
          {"type": "sphere", "radius": 0.5, "translate": [0.5, 0, 0]}]})m",
      R"m({"type": "chamferUnion", "radius": 0.5, "children": [{"type": "box", "halfSize": [1, 0.3, 0.3]}, {"type": "box", "halfSize": [0.3, 1, 0.3]}]})m",
      R"m({"type": "roundUnion", "radius": 0.5, "children": [{"type": "box", "halfSize": [1, 0.3, 0.3]}, {"type": "box", "halfSize": [0.3, 1, 0.3]}]})m",
      R"m({"type": "onion", "thickness": 0.1, "children": [{"type": "round", "radius": 0.2, "children": [{"type": "box", "halfSize": [0.5, 0.5, 0.5]}]}]})m",
      R"m({"type": "displace", "expression": "0.15 * sin(9 * x) * sin(9 * y) * sin(9 * z)", "lipschitz": 2.4, "maxAmount": 0.15,
          "children": [{"type": "sphere", "radius": 0.7}]})m",
      R"m({"type": "twist", "rate": 1.2, "children": [{"type": "roundedBox", "halfSize": [0.45, 1.5, 0.45], "radius": 0.06}]})m",
      R"m({"type": "bend", "rate": 0.45, "children": [{"type": "box", "halfSize": [2, 0.12, 0.25]}]})m",
      R"m({"type": "repeat", "period": [1, 0, 1], "limit": [2, 0, 1], "children": [{"type": "ellipsoid", "radii": [0.3, 0.1, 0.2]}]})m",
      R"m({"type": "mirror", "normal": [1, 0, 0], "offset": 0.2, "children": [{"type": "torus", "majorRadius": 0.6, "minorRadius": 0.1,
          "translate": [1, 0, 0]}]})m",
      R"m({"type": "subtraction", "children": [{"type": "ellipsoid", "radii": [1, 0.4, 0.6]}, {"type": "sphere", "radius": 0.5}]})m"};
  std::mt19937 random(7);
  for (const std::string& member : members) {
    SCOPED_TRACE(member.substr(0, 60));
    const scene::Scene s = scene::parseScene(R"({"scene": {"type": "union", "children": [{"type": "plane", "normal": [0, 1, 0], "offset": -1000}, )" +
                                                 member + "]}}",
                                             "member.json");
    const render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false});
    ASSERT_EQ(gpu.members.size(), 2u);
    const render::GpuMember& m = gpu.members[1];
    ASSERT_TRUE(m.bounded());
    ASSERT_LT(m.slack, 10.0f);
    const glm::vec3 lo = m.lo - 4.0f, hi = m.hi + 4.0f;
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    int checked = 0, tight = 0;
    float needed = 0.0f;  // the least slack that this stretch needs at the points checked
    for (int k = 0; k < 20000; ++k) {
      const glm::vec3 p = lo + (hi - lo) * glm::vec3(u(random), u(random), u(random));
      const float dist = glm::length(glm::max(glm::max(m.lo - p, p - m.hi), 0.0f));
      if (dist < m.slack || dist == 0.0f) continue;
      // Guards never skipping (a guard's value, its box's distance, is no nearer than the box).
      const float f = sdf::evaluate(gpu, p, false, 1e30f).distance;
      const float bound = (dist - m.slack) / m.stretch;
      ++checked;
      tight += f < dist;  // below the box distance: where the slack or stretch is needed
      needed = std::max(needed, dist - m.stretch * f);
      ASSERT_GE(f, bound - 1e-5f * (1.0f + dist)) << "at " << p.x << ", " << p.y << ", " << p.z << ": box distance " << dist;
    }
    EXPECT_GT(checked, 5000);
    // Where the member stretches, the points reach where its distance is below its box's
    // (a round ellipsoid's, 13% of them: its ball's bound holds it up far out).
    if (m.stretch > 1.01f) {
      EXPECT_GT(tight, checked / 20);
    }
    std::printf("slack %.3f (%.3f needed) stretch %.3f: %d points, %d below the box distance\n", m.slack, needed, m.stretch, checked, tight);
  }
}

// The ground plane of a top-level union of `members` (JSON, comma-separated) and a sphere of
// radius 0.5 at (0, 4, -9).
render::GroundPlane groundPlaneBeside(const std::string& members) {
  const scene::Scene s = scene::parseScene(R"({"scene": {"type": "union", "children": [)" + members +
                                               R"(, {"type": "sphere", "radius": 0.5, "translate": [0, 4, -9]}]}})",
                                           "ground.json");
  return render::findGroundPlane(render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false}));
}

// Of a room's planes the ground is the one facing up; the others, along the world axes, are
// walls, each a box of the half-space behind it (unbounded along the other axes). A plane at
// a slant has no such box: then there is no ground plane.
TEST(Acceleration, ARoomsFloorIsTheGroundPlaneAndItsWallsBoxes) {
  const render::GroundPlane g = groundPlaneBeside(R"({"type": "plane", "normal": [1, 0, 0], "offset": -5},
      {"type": "plane", "normal": [0, -1, 0], "offset": -4}, {"type": "plane", "normal": [0, 1, 0], "offset": 0.5},
      {"type": "plane", "normal": [0, 0, 2], "offset": -8, "rotate": [0, 90, 0]})");
  ASSERT_TRUE(g.found);
  EXPECT_EQ(g.plane, glm::vec4(0, 1, 0, -0.5f));  // the floor y = 0.5, not the ceiling
  ASSERT_EQ(g.boxCount, 4);                       // three walls, then the sphere
  const float far = render::GroundPlane::kFar;
  // x + 5 <= 0; -y + 4 <= 0; the last turned to face +x: x + 8 <= 0 (its normal unit length).
  const glm::vec3 lo[3] = {{-far, -far, -far}, {-far, 4, -far}, {-far, -far, -far}};
  const glm::vec3 hi[3] = {{-5, far, far}, {far, far, far}, {-8, far, far}};
  for (int b = 0; b < 3; ++b)
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(g.boxLo[b][i], lo[b][i], 1e-3f * std::max(1.0f, std::abs(lo[b][i]))) << b << " " << i;
      EXPECT_NEAR(g.boxHi[b][i], hi[b][i], 1e-3f * std::max(1.0f, std::abs(hi[b][i]))) << b << " " << i;
    }
  EXPECT_NEAR(g.boxLo[3].x, -0.5f, 1e-3f);
  EXPECT_FALSE(groundPlaneBeside(R"({"type": "plane", "normal": [0, 1, 0], "offset": 0},
      {"type": "plane", "normal": [1, 0.2, 0], "offset": -5})").found);
}

// A smooth union member with one plane among its children is the ground plane, the other
// children's box grown by the blend radius (in world units: a scaled member's too); with a
// second plane, or a second unbounded child, there is none.
TEST(Acceleration, ASmoothUnionsPlaneIsTheGroundPlaneBeyondItsBlend) {
  const render::GroundPlane g = groundPlaneBeside(R"({"type": "smoothUnion", "radius": 0.6, "children": [
      {"type": "sphere", "radius": 1, "translate": [-2, 0.8, 0]},
      {"type": "plane", "normal": [0, 1, 0], "offset": -1},
      {"type": "box", "halfSize": [0.6, 0.6, 0.6], "translate": [2, 0.4, -1]}]})");
  ASSERT_TRUE(g.found);
  EXPECT_EQ(g.plane, glm::vec4(0, 1, 0, 1));  // y + 1: the plane at y = -1
  EXPECT_EQ(g.record, 1u);                    // after the sphere (a member of three primitives has no guard)
  ASSERT_EQ(g.boxCount, 2);
  // The sphere's and the box's hull, grown by 0.6, then the other member's box.
  const glm::vec3 lo(-3.0f - 0.6f, -0.2f - 0.6f, -1.6f - 0.6f), hi(2.6f + 0.6f, 1.8f + 0.6f, 1.0f + 0.6f);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(g.boxLo[1][i], lo[i], 1e-3f) << i;
    EXPECT_NEAR(g.boxHi[1][i], hi[i], 1e-3f) << i;
  }
  EXPECT_NEAR(g.boxLo[0].y, 3.5f, 1e-3f);
  // Scaled by 2: the radius 0.3 blends 0.6 in the world.
  const render::GroundPlane scaled = groundPlaneBeside(R"({"type": "smoothUnion", "radius": 0.3, "scale": 2, "children": [
      {"type": "plane", "normal": [0, 1, 0], "offset": 0},
      {"type": "sphere", "radius": 0.5, "translate": [0, 0.4, 0]}]})");
  ASSERT_TRUE(scaled.found);
  ASSERT_EQ(scaled.boxCount, 2);
  EXPECT_NEAR(scaled.boxHi[1].x, 1.0f + 0.6f, 1e-3f);
  EXPECT_NEAR(scaled.boxLo[1].y, -0.2f - 0.6f, 1e-3f);
  EXPECT_FALSE(groundPlaneBeside(R"({"type": "smoothUnion", "radius": 0.6, "children": [
      {"type": "plane", "normal": [0, 1, 0], "offset": 0}, {"type": "plane", "normal": [1, 0, 0], "offset": 0},
      {"type": "sphere", "radius": 1}]})").found);
  EXPECT_FALSE(groundPlaneBeside(R"({"type": "smoothUnion", "radius": 0.6, "children": [
      {"type": "plane", "normal": [0, 1, 0], "offset": 0}, {"type": "cylinder", "radius": 0.5}]})").found);
  // A plane inside another operator (an intersection) is not the floor.
  EXPECT_FALSE(groundPlaneBeside(R"({"type": "intersection", "children": [
      {"type": "plane", "normal": [0, 1, 0], "offset": 0}, {"type": "sphere", "radius": 1}]})").found);
}

// The plane march's box of an infinite cylinder holds the cylinder: finite on the world axes its
// axis has no part along, kFar on the others, whatever its turn.
TEST(Acceleration, ThePlaneMarchsBoxOfAnInfiniteCylinderHoldsIt) {
  struct Case {
    glm::vec3 rotate;  // degrees, as the scene's "rotate"
    glm::bvec3 finite;
  };
  for (const Case c : {Case{{0, 0, 0}, {true, false, true}}, Case{{90, 0, 0}, {true, true, false}},
                       Case{{0, 0, 30}, {false, false, true}}, Case{{20, 35, 0}, {false, false, false}}}) {
    SCOPED_TRACE(c.rotate.x + 1000 * c.rotate.y + 1e6 * c.rotate.z);
    // NOTE: appended piece by piece: g++ 12 warns (-Wrestrict, wrongly) on "[" + std::string.
    std::string rotate = "[";
    rotate += std::to_string(c.rotate.x);
    rotate += ", ";
    rotate += std::to_string(c.rotate.y);
    rotate += ", ";
    rotate += std::to_string(c.rotate.z);
    rotate += "]";
    const scene::Scene s = scene::parseScene(R"({"scene": {"type": "union", "children": [
        {"type": "plane", "normal": [0, 1, 0], "offset": 0},
        {"type": "sphere", "radius": 1, "translate": [0, 1, 0]},
        {"type": "cylinder", "radius": 0.5, "rotate": )" + rotate + R"(, "translate": [2, 1, -3]}]}})", "cylinder.json");
    const render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false});
    const render::GroundPlane g = render::findGroundPlane(gpu);
    ASSERT_TRUE(g.found);
    ASSERT_EQ(g.boxCount, 2);
    const glm::vec3 lo = g.boxLo[0], hi = g.boxHi[0];  // the cylinder's, ahead of the bins
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(hi[i] < render::GroundPlane::kFar, c.finite[i]) << i;
      if (c.finite[i]) {
        EXPECT_NEAR(hi[i] - lo[i], 1.0f, 1e-3f) << i;  // the diameter across its axis
      }
    }
    // Points on its surface, along 200 units of it, in the box; the scene's distance there 0.
    // As the scene applies "rotate": about x first, then y, then z.
    glm::mat4 turn = glm::rotate(glm::mat4(1.0f), glm::radians(c.rotate.z), glm::vec3(0, 0, 1));
    turn = glm::rotate(turn, glm::radians(c.rotate.y), glm::vec3(0, 1, 0));
    turn = glm::rotate(turn, glm::radians(c.rotate.x), glm::vec3(1, 0, 0));
    const glm::vec3 axis = glm::vec3(turn * glm::vec4(0, 1, 0, 0)), u = glm::vec3(turn * glm::vec4(1, 0, 0, 0)), w = glm::vec3(turn * glm::vec4(0, 0, 1, 0));
    int outside = 0;
    for (int k = 0; k < 400; ++k) {
      const float along = -100.0f + 0.5f * static_cast<float>(k), angle = 0.7f * static_cast<float>(k);
      const glm::vec3 p = glm::vec3(2, 1, -3) + along * axis + 0.5f * (std::cos(angle) * u + std::sin(angle) * w);
      outside += !(glm::all(glm::greaterThanEqual(p, lo)) && glm::all(glm::lessThanEqual(p, hi)));
      if (p.y > 0.5f && glm::length(p - glm::vec3(0, 1, 0)) > 1.5f) {
        EXPECT_NEAR(sdf::evaluate(gpu, p).distance, 0.0f, 1e-3f * (1.0f + std::abs(along)));
      }
    }
    EXPECT_EQ(outside, 0);
  }
}

// Each pass from a program of its own (Renderer::usePassPrograms, the shader's PASS_ONLY) gives
// the frame of the one program for all: the compiled walk with AA off, the members' grid with
// adaptive AA (the cone pre-pass, the image, the refine list and the refine pass), the
// reference scene with AA and two bounces (the bounce queue's pass too), whole and in bands.
// On llvmpipe to the bit; on a GPU, whose compiler rounds each program its own way, within
// 3/255 but at 0.1% of colour components and 0.1% of the work (and no bounce queue's pass: off
// there by default).
TEST(Acceleration, PassProgramsKeepTheImage) {
  const bool llvmpipe = test::glContext().info().renderer.find("llvmpipe") != std::string::npos;
  scene::Scene small = scene::parseScene(scene::generateScene(48, 3), "generated.json");
  small.settings.supersample = false;
  scene::Scene large = scene::parseScene(scene::generateScene(300, 4), "generated.json");
  large.settings.supersample = true;
  scene::Scene thesis = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  thesis.settings.bounces = 2;
  thesis.settings.supersample = true;
  for (const scene::Scene* s : {&small, &large, &thesis}) {
    const Rendered one = renderQueued(*s, {});
    for (const int bands : {1, 3}) {
      const Rendered passes = renderQueued(*s, {.bands = bands, .passPrograms = true});
      // Pass 0's at the upload; then the cone pre-pass, the image (pass 1 with AA) and the
      // bounce queue's pass, with AA the refine list's and the refine pass.
      const int bouncePass = test::renderer().bounceQueueAvailable() ? 1 : 0;
      EXPECT_EQ(passes.programs, (s == &small ? 2 : 5) + bouncePass + (passes.cameraPass ? 1 : 0)) << bands;
      EXPECT_EQ(one.programs, 0);
      if (llvmpipe) {
        EXPECT_EQ(passes.color, one.color) << bands;
        EXPECT_EQ(passes.surface, one.surface) << bands;
      } else {
        EXPECT_LE(differingShare(passes.color, one.color), 0.001) << bands;
        EXPECT_LE(differingShare(passes.surface, one.surface), 0.001) << bands;
      }
      if (bands > 1) continue;  // the counters are the last band's
      const double work = llvmpipe ? 0.0 : 1e-3;
      EXPECT_NEAR(passes.stats.meanStepsPerPixel, one.stats.meanStepsPerPixel, work * one.stats.meanStepsPerPixel);
      EXPECT_NEAR(passes.stats.meanEvaluationsPerPixel, one.stats.meanEvaluationsPerPixel,
                  work * one.stats.meanEvaluationsPerPixel);
      EXPECT_NEAR(passes.stats.refinedPixels, one.stats.refinedPixels, work * one.stats.refinedPixels);
    }
  }
}

// The parts whose default depends on the driver: on a GPU the pass programs on, both queues
// off and the light exit off where the walk's records are in the uniform block, on llvmpipe the
// other way round; RAYMARCH_PASS_PROGRAMS, RAYMARCH_BOUNCE_QUEUE, RAYMARCH_PIXEL_QUEUE and
// RAYMARCH_LIGHT_EXIT set each either way on either driver, and anything but "on" or "off"
// leaves the default. A renderer takes them at its construction: with RAYMARCH_PASS_PROGRAMS=on
// on llvmpipe its frames use the pass programs, and RAYMARCH_PIXEL_QUEUE=off takes the queue away.
TEST(Acceleration, DriverDefaultsAndTheirSwitches) {
  auto with = [](const char* name, const char* value, bool llvmpipe) {
    if (name) setenv(name, value, 1);
    const render::DriverDefaults d = render::driverDefaults(llvmpipe);
    if (name) unsetenv(name);
    return std::vector<bool>{d.passPrograms, d.bounceQueue, d.pixelQueue, d.lightExitWithBlock};
  };
  using V = std::vector<bool>;
  EXPECT_EQ(with(nullptr, nullptr, false), (V{true, false, false, false})) << "a GPU";
  EXPECT_EQ(with(nullptr, nullptr, true), (V{false, true, true, true})) << "llvmpipe";
  EXPECT_EQ(with("RAYMARCH_PASS_PROGRAMS", "off", false), (V{false, false, false, false}));
  EXPECT_EQ(with("RAYMARCH_PASS_PROGRAMS", "on", true), (V{true, true, true, true}));
  EXPECT_EQ(with("RAYMARCH_BOUNCE_QUEUE", "on", false), (V{true, true, false, false}));
  EXPECT_EQ(with("RAYMARCH_BOUNCE_QUEUE", "off", true), (V{false, false, true, true}));
  EXPECT_EQ(with("RAYMARCH_PIXEL_QUEUE", "on", false), (V{true, false, true, false}));
  EXPECT_EQ(with("RAYMARCH_PIXEL_QUEUE", "off", true), (V{false, true, false, true}));
  EXPECT_EQ(with("RAYMARCH_LIGHT_EXIT", "on", false), (V{true, false, false, true}));
  EXPECT_EQ(with("RAYMARCH_LIGHT_EXIT", "off", true), (V{false, true, true, false}));
  EXPECT_EQ(with("RAYMARCH_PASS_PROGRAMS", "yes", false), (V{true, false, false, false}));
  EXPECT_EQ(with("RAYMARCH_PIXEL_QUEUE", "1", true), (V{false, true, true, true}));

  const gpu::ContextInfo& info = test::glContext().info();
  if (info.renderer.find("llvmpipe") == std::string::npos) GTEST_SKIP() << "the renderer's part runs on llvmpipe";
  scene::Scene s = scene::parseScene(scene::generateScene(48, 3), "generated.json");
  s.settings.supersample = false;
  auto made = [&](const char* name, const char* value) {
    const auto renderer = name ? test::rendererWith({{name, value}}) : test::rendererWith({});
    render::Renderer& r = *renderer;
    r.resize(32, 18);
    r.uploadScene(s, 1.0);
    r.render({s.camera, s.sky, s.settings});
    return std::vector<int>{r.passPrograms(), r.bounceQueueAvailable(), r.pixelQueueAvailable(), r.passProgramsUsed()};
  };
  EXPECT_EQ(made(nullptr, nullptr), (std::vector<int>{0, 1, 1, 0}));
  // The compiled walk with AA off: the image pass's, the cone pre-pass's and the bounce queue's.
  EXPECT_EQ(made("RAYMARCH_PASS_PROGRAMS", "on"), (std::vector<int>{1, 1, 1, 3}));
  EXPECT_EQ(made("RAYMARCH_PIXEL_QUEUE", "off"), (std::vector<int>{0, 1, 0, 0}));
}

// Operand bounds (FlattenOptions::operandBounds) leave a union's or smooth union's right
// operand out only where it cannot change the result: at points in and around a generated
// scene's smooth and plain clusters the C++ evaluator and the shader give the same distance,
// material and object with and without them (the tree walk and the grid's flat members), and
// the shaded frame is the same with fewer primitive evaluations.
TEST(Acceleration, OperandBoundsLeaveOutOnlyWhatCannotChangeTheResult) {
  test::glContext();
  const scene::Scene s = scene::parseScene(scene::generateScene(200, 5), "generated.json");
  // Points in the top-level members' boxes grown by a unit: inside shapes, on them, between.
  const std::vector<render::GpuMember> members = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false}).members;
  ASSERT_GT(members.size(), 50u);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<glm::vec3> points(6000);
  for (glm::vec3& p : points) {
    const render::GpuMember& m = members[rng() % members.size()];
    const glm::vec3 lo = glm::max(m.lo, glm::vec3(-50.0f)) - 1.0f, hi = glm::min(m.hi, glm::vec3(50.0f)) + 1.0f;
    p = lo + (hi - lo) * glm::vec3(u(rng), u(rng), u(rng));
  }
  render::PointEvaluator evaluator;
  for (const bool hierarchy : {true, false}) {
    SCOPED_TRACE(hierarchy ? "union hierarchy" : "flat members");
    const render::GpuScene with = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = hierarchy});
    const render::GpuScene without =
        render::flattenScene(s, 0.0, {.guards = true, .hierarchy = hierarchy, .operandBounds = false});
    int smooth = 0, plain = 0;
    for (size_t i = 0; i + 1 < with.nodes.size(); ++i) {
      if (with.nodes[i].extra.w == 0.0f) continue;
      (with.nodes[i + 1].header.x == render::kOpSmoothUnion ? smooth : plain) += 1;
      ASSERT_EQ(without.nodes[i].extra.w, 0.0f);
    }
    EXPECT_GT(smooth, 40);
    EXPECT_GT(plain, 40);
    const std::vector<render::PointResult> gpuWith = evaluator.evaluate(with, points);
    const std::vector<render::PointResult> gpuWithout = evaluator.evaluate(without, points);
    for (size_t i = 0; i < points.size(); ++i) {
      const sdf::Sample a = sdf::evaluate(with, points[i]), b = sdf::evaluate(without, points[i]);
      ASSERT_EQ(a.distance, b.distance) << i;
      ASSERT_EQ(a.material, b.material) << i;
      ASSERT_EQ(a.object, b.object) << i;
      ASSERT_EQ(gpuWith[i].distance, gpuWithout[i].distance) << i;
      ASSERT_EQ(gpuWith[i].material, gpuWithout[i].material) << i;
      ASSERT_EQ(gpuWith[i].object, gpuWithout[i].object) << i;
    }
  }
  // The frame: the tree walk, and the grid, whose cell lists leave out the members that
  // cannot come below the nearest so far.
  render::Acceleration tree;
  tree.compiledWalk = false;
  tree.gridLarge = false;
  for (const render::Acceleration& acceleration : {tree, render::Acceleration::withGrid()}) {
    const Rendered bounded = renderWith(s, acceleration, 48, 27);
    setenv("RAYMARCH_OPERAND_BOUNDS", "off", 1);
    const Rendered all = renderWith(s, acceleration, 48, 27);
    unsetenv("RAYMARCH_OPERAND_BOUNDS");
    ASSERT_EQ(bounded.color.size(), all.color.size());
    float largest = 0.0f;
    for (size_t i = 0; i < all.color.size(); ++i) largest = std::max(largest, std::abs(bounded.color[i] - all.color[i]));
    EXPECT_EQ(largest, 0.0f);
    EXPECT_EQ(bounded.stats.meanStepsPerPixel, all.stats.meanStepsPerPixel);
    EXPECT_LT(bounded.stats.meanPrimitivesPerPixel, 0.75 * all.stats.meanPrimitivesPerPixel)
        << "with operand bounds " << bounded.stats.meanPrimitivesPerPixel << ", without " << all.stats.meanPrimitivesPerPixel;
  }
}

// The cone pre-pass: every tile's start distance lies before the first hit of each of its
// pixels' rays (the naive depth), tiles of sky alone are marked as all-miss, and on a scene
// whose objects are far from the camera the start covers most of the way. Odd sizes, so that
// the last row and column of tiles are partial.
TEST(Acceleration, ConeStartNeverPassesTheFirstHit) {
  auto file = [](const char* path) {
    std::ifstream in(test::sourcePath(path));
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  struct Case {
    std::string text;
    double coveredShare;  // the least share of the hit depth the start must cover
    bool unguarded;       // no guards: the cone alone changes the work, so fewer steps
  };
  // NOTE: the generated scene is small: on llvmpipe a naive soft-shadow ray through a few
  // hundred primitives runs into the driver's 65535 loop iterations and ends lit (streaks),
  // which would make the reference wrong, not the accelerated image.
  for (const Case& c : {Case{file("scenes/sphere.json"), 0.7, true}, Case{file("scenes/thesis.json"), 0.3, true},
                        Case{scene::generateScene(60, 5), 0.3, false}, Case{std::string(kNested), 0.3, false}}) {
    SCOPED_TRACE(c.text.substr(0, 60));
    const scene::Scene s = scene::parseScene(c.text, "scene.json");
    const int w = 61, h = 45;
    const Rendered naive = renderWith(s, false, w, h, 1.0);
    const Rendered fast = renderWith(s, true, w, h, 1.0);
    const std::vector<float> start = test::renderer().readConeStart();
    const int tilesX = (w + render::kConeTile - 1) / render::kConeTile;
    ASSERT_EQ(start.size(), static_cast<size_t>(tilesX * ((h + render::kConeTile - 1) / render::kConeTile)));
    std::vector<float> nearest(start.size(), render::kConeAllMiss);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float t = naive.surface[(static_cast<size_t>(y) * w + x) * 4 + 3];
        float& n = nearest[static_cast<size_t>(y / render::kConeTile * tilesX + x / render::kConeTile)];
        if (t >= 0.0f) n = std::min(n, t);
      }
    double startSum = 0.0, hitSum = 0.0;
    int skyTiles = 0;
    for (size_t i = 0; i < start.size(); ++i) {
      if (nearest[i] == render::kConeAllMiss) {
        skyTiles += start[i] == render::kConeAllMiss;
        continue;
      }
      EXPECT_LE(start[i], nearest[i] * (1.0f + 1e-4f)) << "tile " << i;
      startSum += start[i];
      hitSum += nearest[i];
    }
    EXPECT_GE(startSum, c.coveredShare * hitSum) << "start " << startSum << " of " << hitSum;
    if (c.text.find("plane") == std::string::npos) {
      EXPECT_GT(skyTiles, 0);  // no floor: the corners are sky
    }
    EXPECT_LE(differingShare(naive.color, fast.color), 0.015);
    if (c.unguarded) {
      EXPECT_LT(fast.stats.meanStepsPerPixel, 0.95 * naive.stats.meanStepsPerPixel);
    }
  }
}

// The cone march's cap (render::kConeMaxSteps, RAYMARCH_CONE_STEPS): a march stopped early
// gives a start no farther than the whole march's, tile by tile, so the rays start earlier
// there and take a few more steps to the same image. A cap of 4 bites on most tiles; the default
// on some (the far floor). 0 lifts it.
TEST(Acceleration, TheConeMarchsCapGivesEarlierStartsAndTheSameImage) {
  for (const std::string& text : {scene::generateScene(60, 5), std::string(R"({
      "camera": {"position": [0, 1.5, 6], "lookAt": [0, 0.5, 0]},
      "scene": {"type": "union", "children": [
        {"type": "plane", "normal": [0, 1, 0], "offset": 0},
        {"type": "sphere", "radius": 0.8, "translate": [0, 0.8, 0]}]}})")}) {
    SCOPED_TRACE(text.substr(0, 60));
    const scene::Scene s = scene::parseScene(text, "scene.json");
    const int w = 61, h = 45;
    auto render = [&](const char* cap) {
      setenv("RAYMARCH_CONE_STEPS", cap, 1);
      const Rendered r = renderWith(s, true, w, h, 1.0);
      unsetenv("RAYMARCH_CONE_STEPS");
      return std::pair{r, test::renderer().readConeStart()};
    };
    const auto [whole, wholeStart] = render("0");
    for (const char* cap : {"32", "4"}) {
      SCOPED_TRACE(cap);
      const auto [capped, cappedStart] = render(cap);
      ASSERT_EQ(cappedStart.size(), wholeStart.size());
      int earlier = 0;
      for (size_t i = 0; i < wholeStart.size(); ++i) {
        if (wholeStart[i] == render::kConeAllMiss) continue;
        EXPECT_LE(cappedStart[i], wholeStart[i] * (1.0f + 1e-5f)) << "tile " << i;
        earlier += cappedStart[i] < 0.999f * wholeStart[i] ? 1 : 0;
      }
      if (std::string(cap) == "4") {
        EXPECT_GT(earlier, static_cast<int>(wholeStart.size()) / 4);
        EXPECT_GT(capped.stats.meanStepsPerPixel, whole.stats.meanStepsPerPixel);
      }
      EXPECT_LE(differingShare(whole.color, capped.color), 0.002);
    }
  }
}

// Every shipped scene (scenes/ and bench/scenes/, found by listing the folders, so that a new
// scene is in it) renders in the accelerated mode as in the naive one, each at its own
// settings (one sample a pixel): at most 0.3% of colour components off by more than 3/255
// and a mean difference under 0.25/255. What differs there is the horizon: a ray that runs
// along the floor ends at the step limit, and the accelerated march (a later start, the
// plane's steps) comes to the floor within the limit where the naive one ran out of steps
// short of it, or the other way. With a step limit that no ray reaches the two are closer
// still: 0.2% of components and 0.05/255 (as built: at most 0.16% and 0.016/255, the
// showcase's twisted column: the plane march reads its members as no nearer than their boxes).
// The Mandelbulb's surface is detail below the pixel that a hit point moved within the hit
// threshold shades differently (its normal, its self-shadowing): there the test is that the
// same pixels hit, at the same distance.
TEST(Acceleration, EveryShippedSceneLooksAsInTheNaiveMode) {
  std::vector<std::string> files;
  for (const char* dir : {"scenes", "bench/scenes"})
    for (const auto& entry : std::filesystem::directory_iterator(test::sourcePath(dir)))
      if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 11u);
  for (const std::string& file : files) {
    for (const bool unlimited : {false, true}) {
      SCOPED_TRACE(file + (unlimited ? ", no step limit" : ", the scene's step limit"));
      scene::Scene s = scene::loadScene(file);
      if (unlimited) s.settings.maxSteps = 4096;
      const Rendered naive = renderWith(s, false, 80, 45, 1.0);
      const Rendered fast = renderWith(s, true, 80, 45, 1.0);
      EXPECT_LT(fast.stats.meanEvaluationsPerPixel, naive.stats.meanEvaluationsPerPixel);
      if (file.find("mandelbulb") != std::string::npos) {
        int hits = 0, agree = 0, near = 0;
        for (size_t i = 3; i < naive.surface.size(); i += 4) {
          const bool a = naive.surface[i] >= 0.0f, b = fast.surface[i] >= 0.0f;
          agree += a == b;
          hits += a;
          near += a && b && std::abs(naive.surface[i] - fast.surface[i]) < 0.01f * naive.surface[i];
        }
        EXPECT_GT(hits, 80 * 45 / 5);
        EXPECT_GE(agree, 80 * 45 - 80 * 45 / 200);
        EXPECT_GE(near, hits - hits / 100);
        continue;
      }
      double sum = 0.0;
      for (size_t i = 0; i < naive.color.size(); ++i) sum += std::abs(naive.color[i] - fast.color[i]);
      EXPECT_LE(differingShare(naive.color, fast.color), unlimited ? 0.002 : 0.003);
      EXPECT_LT(255.0 * sum / static_cast<double>(naive.color.size()), unlimited ? 0.05 : 0.25);
      EXPECT_LE(differingShare(naive.surface, fast.surface), unlimited ? 0.001 : 0.002);
    }
  }
}

// A footprint hit never comes from a bound: a guard's box distance, or the members' grid's,
// may stand below e t (e the footprint's tolerance, analytic_test.cpp) and would then end a ray
// at a box that holds no surface near it. At 64x36 with the largest share (2, a tolerance
// about 0.14 t here), far larger than the guards' margins, every camera ray's hit lies within
// e t of the scene's surface (its naive distance there, on the CPU), in the tree walk and in
// the members' grid. And the share ends rays sooner than the scene's tolerance alone.
TEST(Acceleration, AFootprintHitIsNeverABoxsBound) {
  scene::Scene s = scene::parseScene(scene::generateScene(300, 4), "generated.json");
  s.settings.hitFootprint = 2.0f;
  const render::GpuScene naive = render::flattenScene(s, 0.0);
  const int w = 64, h = 36;
  const glm::vec3 forward = glm::normalize(s.camera.forward);
  render::Acceleration treeWalk;
  treeWalk.gridLarge = false;
  for (const auto& [name, acceleration] : {std::pair{"tree walk", treeWalk}, std::pair{"members' grid", render::Acceleration{}}}) {
    SCOPED_TRACE(name);
    const Rendered exactFrame = renderWith(s, test::exact(acceleration), w, h);
    const Rendered f = renderWith(s, acceleration, w, h);
    EXPECT_LT(f.stats.meanStepsPerPixel, exactFrame.stats.meanStepsPerPixel);
    int hits = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float t = f.surface[(static_cast<size_t>(y) * w + x) * 4 + 3];
        if (t <= 0.0f) continue;
        ++hits;
        const glm::vec3 d = render::cameraRayDirection(s.camera, w, h, x + 0.5f, y + 0.5f);
        const float c = glm::dot(d, forward);
        const float e = s.settings.hitFootprint * (2.0f / h) * c * c / s.camera.focalLength;
        const float away = sdf::distance(naive, s.camera.position + d * t);
        EXPECT_LE(away, 1.01f * e * t + 1e-4f * t) << "pixel " << x << "," << y;
      }
    EXPECT_GT(hits, w * h / 2);
  }
}

// The default acceleration with its footprint hit test against the naive mode, every shipped
// scene at 80x45, one ray a pixel: there a quarter of a pixel is large (the test's share), and
// the images differ where that moves what a pixel shows: silhouettes grown by up to a quarter
// of a pixel, and detail below the pixel (the Mandelbulb's, the custom blob's) seen at the
// pixel's scale. As built, 20.4 dB (the Mandelbulb) to 33.5 dB, a mean difference of at most
// 8.8/255. The closed form of what it does is analytic_test.cpp's
// TheFootprintHitEndsRaysWithinItsShareOfThePixel; here the bound is the scenes' own, and the
// work is no more than the exact parts' (test::exact), the same scenes at the same size.
TEST(Acceleration, TheFootprintHitKeepsEveryShippedSceneCloseToTheNaiveOne) {
  std::vector<std::string> files;
  for (const char* dir : {"scenes", "bench/scenes"})
    for (const auto& entry : std::filesystem::directory_iterator(test::sourcePath(dir)))
      if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  double fewer = 0.0;
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const scene::Scene s = scene::loadScene(file);
    const Rendered naive = renderWith(s, false, 80, 45, 1.0);
    const Rendered exactParts = renderWith(s, true, 80, 45, 1.0);
    const Rendered fast = renderWith(s, render::Acceleration{}, 80, 45, 1.0);
    double squares = 0.0, sum = 0.0;
    for (size_t i = 0; i < naive.color.size(); i += 4)
      for (size_t c = i; c < i + 3; ++c) {
        const double e = 255.0 * (naive.color[c] - fast.color[c]);
        squares += e * e;
        sum += std::abs(e);
      }
    const double components = 3.0 * static_cast<double>(naive.color.size() / 4);
    const double psnr = 10.0 * std::log10(255.0 * 255.0 / std::max(squares / components, 1e-12));
    EXPECT_GT(psnr, 19.0);
    EXPECT_LT(sum / components, 10.0);
    EXPECT_LE(fast.stats.meanEvaluationsPerPixel, 1.01 * exactParts.stats.meanEvaluationsPerPixel);
    fewer += exactParts.stats.meanEvaluationsPerPixel - fast.stats.meanEvaluationsPerPixel;
  }
  EXPECT_GT(fewer, 0.0) << "the footprint hit ends some rays sooner";
}

}  // namespace
}  // namespace raymarch

