// Renderer mechanics: every pixel written, work groups within the driver's limits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "render/camera.h"
#include "support/gl_test.h"

namespace raymarch {
namespace {

TEST(Renderer, WritesEveryPixelOfAnOddSizedImage) {
  scene::Scene scene = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  // Sizes that are not multiples of any work-group side, square and not.
  for (auto [w, h] : {std::pair{37, 23}, std::pair{23, 41}, std::pair{1, 1}}) {
    render::RenderSettings settings = scene.settings;
    settings.supersample = false;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const test::Frame frame = test::renderScene(scene, w, h, 1.0, &settings, nan, true);
    int unwritten = 0;
    for (size_t i = 0; i < frame.color.size(); ++i) {
      unwritten += std::isnan(frame.color[i]) ? 1 : 0;
      unwritten += std::isnan(frame.surface[i]) ? 1 : 0;
    }
    EXPECT_EQ(unwritten, 0) << w << "x" << h;
    for (size_t i = 3; i < frame.color.size(); i += 4) ASSERT_EQ(frame.color[i], 1.0f);
  }
}

TEST(Renderer, ReportsNoGlErrorsThroughDebugOutput) {
  // The count is the process's: a test before this one in the same process may have made
  // errors on purpose (a scene's GLSL that does not compile).
  const int before = gpu::debugErrorCount();
  scene::Scene scene = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  test::renderScene(scene, 16, 16, 0.5);
  EXPECT_EQ(gpu::debugErrorCount(), before);
}

TEST(Renderer, BandsRenderTheSamePixelsAsOneDispatch) {
  scene::Scene scene = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  render::RenderSettings settings = scene.settings;
  settings.supersample = false;
  const test::Frame whole = test::renderScene(scene, 30, 21, 1.0, &settings);
  render::Renderer& r = test::renderer();
  r.fillOutputs(std::numeric_limits<float>::quiet_NaN());
  // One band only: the rest of the image stays poisoned.
  r.render({scene.camera, scene.sky, settings}, {0, 7, 30, 7});
  const std::vector<float> partial = r.readColor();
  EXPECT_TRUE(std::isnan(partial[0]));                        // row 0: not in the band
  EXPECT_EQ(partial[(8 * 30 + 3) * 4], whole.color[(8 * 30 + 3) * 4]);  // row 8: in it
  r.render({scene.camera, scene.sky, settings}, {0, 0, 30, 7});
  r.render({scene.camera, scene.sky, settings}, {0, 14, 30, 7});
  EXPECT_EQ(r.readColor(), whole.color);
}

TEST(Renderer, NormalsOfAZeroThicknessSurfaceFaceTheCamera) {
  test::ExactHits exact;  // the closed form at the scene's hitEpsilon (test::exact)
  // A triangle's distance is unsigned: central differences at the hit itself cancel out,
  // which gave noise normals (and speckled self-shadowing) before.
  const scene::Scene scene = scene::parseScene(R"({
    "camera": { "position": [0.2, 0.3, 3], "lookAt": [0, 0, 0], "fovDegrees": 40 },
    "render": { "aa": false, "bounces": 0 },
    "scene": { "type": "triangle", "a": [-1, -0.8, 0], "b": [1, -0.6, -0.3], "c": [0, 0.9, 0.2] }
  })", "triangle.json");
  const test::Frame frame = test::renderScene(scene, 48, 48, 0.0);
  int hits = 0, facing = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      const float* s = &frame.surface[(static_cast<size_t>(y) * 48 + x) * 4];
      if (s[3] <= 0.0f) continue;
      ++hits;
      const glm::vec3 dir = render::cameraRayDirection(scene.camera, 48, 48, x + 0.5f, y + 0.5f);
      facing += glm::dot(glm::vec3(s[0], s[1], s[2]), -dir) > 0.5f ? 1 : 0;
    }
  ASSERT_GT(hits, 200);
  EXPECT_EQ(facing, hits);
}

TEST(Renderer, PoisonIsVisibleWithoutARender) {
  // Guards the test above: the poison must survive when nothing overwrites it.
  render::Renderer& r = test::renderer();
  r.resize(9, 7);
  r.fillOutputs(std::numeric_limits<float>::quiet_NaN());
  for (float v : r.readColor()) ASSERT_TRUE(std::isnan(v));
}

TEST(Renderer, WorkGroupFitsTheDriverLimits) {
  const gpu::ComputeLimits& limits = test::glContext().info().limits;
  const glm::ivec2 group = test::renderer().workGroupSize();
  EXPECT_LE(group.x * group.y, limits.maxWorkGroupInvocations);
  EXPECT_LE(group.x, limits.maxWorkGroupSize[0]);
  EXPECT_LE(group.y, limits.maxWorkGroupSize[1]);
}

TEST(Renderer, WorkGroupShrinksForSmallLimits) {
  gpu::ComputeLimits limits;
  limits.maxWorkGroupInvocations = 1024;
  limits.maxWorkGroupSize[0] = limits.maxWorkGroupSize[1] = 1024;
  EXPECT_EQ(render::chooseWorkGroupSize(limits), glm::ivec2(8, 4));
  limits.maxWorkGroupInvocations = 16;
  EXPECT_EQ(render::chooseWorkGroupSize(limits), glm::ivec2(4, 4));
  limits.maxWorkGroupInvocations = 1024;
  limits.maxWorkGroupSize[1] = 2;
  EXPECT_EQ(render::chooseWorkGroupSize(limits), glm::ivec2(2, 2));
  // RAYMARCH_WORK_GROUP (measurements) where it fits and holds a multiple of 4 invocations.
  limits.maxWorkGroupSize[1] = 1024;
  setenv("RAYMARCH_WORK_GROUP", "16x2", 1);
  EXPECT_EQ(render::chooseWorkGroupSize(limits), glm::ivec2(16, 2));
  setenv("RAYMARCH_WORK_GROUP", "7x3", 1);
  EXPECT_EQ(render::chooseWorkGroupSize(limits), glm::ivec2(8, 4));
  setenv("RAYMARCH_WORK_GROUP", "64x64", 1);
  EXPECT_EQ(render::chooseWorkGroupSize(limits), glm::ivec2(8, 4));
  unsetenv("RAYMARCH_WORK_GROUP");
}

// llvmpipe's groups are whole rows of its 8 lanes: a requested width that is not a multiple
// gives way to the default. With a 4x8 request the renderer's naive frame of the reference scene
// (AA, 2 bounces) is the default renderer's, to the bit; before the rule llvmpipe's came out
// with a black sky (the step vote; RAYMARCH_STEP_VOTE=off gave the right image).
TEST(Renderer, NarrowWorkGroupsKeepTheImage) {
  gpu::ComputeLimits limits;
  limits.maxWorkGroupInvocations = 1024;
  limits.maxWorkGroupSize[0] = limits.maxWorkGroupSize[1] = 1024;
  setenv("RAYMARCH_WORK_GROUP", "4x8", 1);
  EXPECT_EQ(render::chooseWorkGroupSize(limits, render::kLlvmpipeRowLanes), glm::ivec2(8, 4));
  EXPECT_EQ(render::chooseWorkGroupSize(limits), glm::ivec2(4, 8));
  setenv("RAYMARCH_WORK_GROUP", "16x2", 1);
  EXPECT_EQ(render::chooseWorkGroupSize(limits, render::kLlvmpipeRowLanes), glm::ivec2(16, 2));
  unsetenv("RAYMARCH_WORK_GROUP");

  const scene::Scene s = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  render::RenderSettings settings = s.settings;
  settings.supersample = true;
  settings.bounces = 2;
  auto frame = [&](render::Renderer& r) {
    r.setAccelerated(false);
    r.resize(48, 40);
    r.uploadScene(s, 1.0);
    r.render({s.camera, s.sky, settings});
    return r.readColor();
  };
  const auto narrow = test::rendererWith({{"RAYMARCH_WORK_GROUP", "4x8"}});
  const bool llvmpipe = test::glContext().info().renderer.find("llvmpipe") != std::string::npos;
  EXPECT_EQ(narrow->workGroupSize(), llvmpipe ? glm::ivec2(8, 4) : glm::ivec2(4, 8));
  render::Renderer standard(test::glContext().info());
  EXPECT_EQ(frame(*narrow), frame(standard));
}

TEST(Renderer, RejectsSizesOutOfRange) {
  render::Renderer& r = test::renderer();
  EXPECT_THROW(r.resize(0, 0), std::invalid_argument);
  EXPECT_THROW(r.resize(100000, 100000), std::invalid_argument);
  EXPECT_THROW(r.resize(-3, 10), std::invalid_argument);
}

TEST(Renderer, ShadowOnTheFloorHasTheTrueWidth) {
  // The morphing shape (nearly a sphere of radius 3 at t=1) hangs under the light at
  // (-5,5,-10). The cone of rays from the light touching it has tan(a) = 3/4 (sin a = 3/5),
  // so on the floor 10.5 units under the light the umbra edge is 7.9 units from the centre.
  // The reference design's 16 unnormalised steps gave a far smaller shadow.
  scene::Scene scene = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  const float height = 30.0f;
  scene.camera.position = glm::vec3(-5, height, -10);
  scene.camera.forward = glm::vec3(0, -1, 0);
  scene.camera.up = glm::vec3(0, 0, -1);  // image +x is world +x
  render::RenderSettings settings = scene.settings;
  settings.supersample = false;
  settings.bounces = 0;
  constexpr int kSize = 128;
  const float floorDistance = height + 5.5f;
  const float pixelWidth = 2.0f / kSize / scene.camera.focalLength * floorDistance;

  render::RenderSettings unshadowed = settings;
  unshadowed.umbra = 1.0f;  // light factor never below 1: the same picture without shadows
  const test::Frame lit = test::renderScene(scene, kSize, kSize, 1.0, &unshadowed);

  // Outward along the centre row from under the shape, the first floor pixel that gets half
  // the light or more marks the shadow's edge; returns its distance from the centre. Further
  // out the green sphere at x=15 casts a shadow of its own, ~42 units from this one's centre.
  auto edgeRadius = [&](render::ShadowMode mode) {
    settings.shadows = mode;
    const test::Frame frame = test::renderScene(scene, kSize, kSize, 1.0, &settings);
    const int y = kSize / 2;
    for (int x = kSize / 2; x < kSize; ++x) {
      const size_t i = (static_cast<size_t>(y) * kSize + x) * 4;
      if (frame.surface[i + 3] < floorDistance - 0.5f) continue;  // the shape, not the floor
      const float ratio = std::pow(frame.color[i] / std::max(lit.color[i], 1e-6f), 2.2f);
      const float u = (2.0f * (x + 0.5f) - kSize) / kSize;
      if (ratio >= 0.5f) return u / scene.camera.focalLength * floorDistance;
    }
    return 0.0f;
  };
  const float hard = edgeRadius(render::ShadowMode::Hard);
  EXPECT_NEAR(hard, 7.9f, 1.5f * pixelWidth);
  // The soft shadow's half-light line lies in the penumbra, outside the umbra's edge.
  const float soft = edgeRadius(render::ShadowMode::Soft);
  EXPECT_GE(soft, hard);
  EXPECT_LT(soft, hard + 3.0f);
}

// Where the driver has timer queries, a frame's pass times are read for every pass (none
// negative; llvmpipe's read about 0, its compute runs inside glDispatchCompute), and none
// without a frame.
TEST(Renderer, PassTimesAreReadForEveryPass) {
  render::Renderer fresh(test::glContext().info());
  const render::PassTimes before = fresh.lastPassTimes();
  EXPECT_EQ(before.image, -1.0);
  const scene::Scene s = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  fresh.resize(32, 24);
  fresh.uploadScene(s, 1.0);
  fresh.render({s.camera, s.sky, s.settings});
  const render::PassTimes passes = fresh.lastPassTimes();
  if (!test::glContext().info().timerQueries) GTEST_SKIP() << "no timer queries";
  for (double ms : {passes.conePrePass, passes.image, passes.refine, passes.refineList}) {
    EXPECT_TRUE(std::isfinite(ms));
    EXPECT_GE(ms, 0.0);
  }
  EXPECT_LE(passes.refineList, passes.refine) << "the refine list is a part of the refine time";
}

// Frames of the thesis scene, the sphere and the thesis again, each with AA and without, from a
// renderer made with the environment variable `name` set to `value`; each frame's stats.
std::vector<render::FrameStats> statsOfFrames(const char* name, const char* value) {
  const scene::Scene thesis = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  const scene::Scene sphere = scene::loadScene(test::sourcePath("scenes/sphere.json"));
  const auto made = test::rendererWith({{name, value}});
  render::Renderer& r = *made;
  r.resize(40, 30);
  std::vector<render::FrameStats> out;
  for (const scene::Scene* s : {&thesis, &sphere, &thesis}) {
    for (const bool aa : {true, false}) {
      r.uploadScene(*s, 1.0);
      render::RenderSettings settings = s->settings;
      settings.supersample = aa;
      r.render({s->camera, s->sky, settings});
      out.push_back(r.lastStats());
    }
  }
  return out;
}

void expectSameStats(const std::vector<render::FrameStats>& a, const std::vector<render::FrameStats>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a[i].meanStepsPerPixel, b[i].meanStepsPerPixel);
    EXPECT_EQ(a[i].meanEvaluationsPerPixel, b[i].meanEvaluationsPerPixel);
    EXPECT_EQ(a[i].meanPrimitivesPerPixel, b[i].meanPrimitivesPerPixel);
    EXPECT_EQ(a[i].cutPixels, b[i].cutPixels);
    EXPECT_EQ(a[i].refinedPixels, b[i].refinedPixels);
    EXPECT_GT(a[i].meanEvaluationsPerPixel, 0.0);
  }
}

// lastStats() reads a copy of the frame's counters and refine count made at the frame's end
// (RAYMARCH_STATS_COPY=off reads the buffers themselves, as before): the same figures, with
// edge-adaptive AA (the refine count) and without, and the next frame's, not the last one's.
TEST(Renderer, StatsReadThroughTheCopyAreTheBuffersOwn) {
  const std::vector<render::FrameStats> copied = statsOfFrames("RAYMARCH_STATS_COPY", "on"),
                                        direct = statsOfFrames("RAYMARCH_STATS_COPY", "off");
  expectSameStats(copied, direct);
  EXPECT_GT(copied[0].refinedPixels, 0.0) << "the thesis scene with AA refines its edges";
  EXPECT_EQ(copied[1].refinedPixels, 0.0) << "no AA, no refine list";
  EXPECT_NE(copied[0].meanEvaluationsPerPixel, copied[2].meanEvaluationsPerPixel) << "each frame its own";
}

// Work groups add their counters to the frame's only where nonzero (addGroupToFrame;
// RAYMARCH_ADD_ZEROS=on adds every group's): the same counts.
TEST(Renderer, GroupsThatCountedNothingAddNothingToTheSameCounts) {
  expectSameStats(statsOfFrames("RAYMARCH_ADD_ZEROS", "off"), statsOfFrames("RAYMARCH_ADD_ZEROS", "on"));
}

// The occupancy probes (RAYMARCH_SHARED_PAD: more shared memory a work group;
// RAYMARCH_RESIDENCY: each group counted on its SM while it runs) measure the frame without
// changing it: the same counts with either. The residency is counted only where the driver has
// GL_NV_shader_thread_group (llvmpipe has not: no counts); where it has, every pass of the
// frame reports, for each SM that ran some of its groups, between 1 and 32 at once.
TEST(Renderer, TheOccupancyProbesKeepTheFrame) {
  const std::vector<render::FrameStats> plain = statsOfFrames("RAYMARCH_RESIDENCY", "off");
  expectSameStats(plain, statsOfFrames("RAYMARCH_SHARED_PAD", "4096"));
  expectSameStats(plain, statsOfFrames("RAYMARCH_RESIDENCY", "on"));

  const scene::Scene thesis = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  const auto probed = test::rendererWith({{"RAYMARCH_RESIDENCY", "on"}});
  render::Renderer& r = *probed;
  r.resize(40, 30);
  r.uploadScene(thesis, 1.0);
  r.render({thesis.camera, thesis.sky, thesis.settings});
  const std::vector<std::vector<int>> passes = r.residency();
  ASSERT_EQ(passes.size(), 8u);  // passes 0 to 7 (the camera pass, the shadow pass)
  size_t counted = 0;
  for (const std::vector<int>& most : passes) {
    counted += most.size();
    for (const int groups : most) {
      EXPECT_GE(groups, 1);
      EXPECT_LE(groups, 32);
    }
  }
  if (counted > 0) {
    EXPECT_FALSE(passes[1].empty()) << "the thesis scene with AA runs the primary pass";
    EXPECT_FALSE(passes[2].empty()) << "and the refine pass";
    for (const std::vector<int>& most : r.residency()) EXPECT_TRUE(most.empty()) << "each call starts the count again";
  }
  std::printf("residency counted on %zu SMs and passes (0: the driver has no GL_NV_shader_thread_group)\n", counted);
}

}  // namespace
}  // namespace raymarch
