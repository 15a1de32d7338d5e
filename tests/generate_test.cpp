// Generated benchmark scenes (src/scene/generate.h): they parse, hold exactly the asked
// primitives above one floor, in view, in shallow trees of smooth and plain clusters, and the
// same seed gives the same text. The command line's side is in cli_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "render/camera.h"
#include "render/gpu_scene.h"
#include "render/renderer.h"
#include "scene/generate.h"
#include "scene/scene.h"
#include "sdf/evaluate.h"

namespace raymarch {
namespace {

using scene::NodeType;

struct Census {
  int primitives = 0;  // the floor plane not counted
  int planes = 0;
  std::set<NodeType> types;
  std::vector<const scene::Node*> clusters;  // operators whose children are all primitives
  std::vector<const scene::Node*> leaves;    // primitives other than planes
};

void count(const scene::Node& node, Census& census) {
  if (scene::isPrimitive(node.type)) {
    if (node.type == NodeType::Plane) {
      ++census.planes;
    } else {
      ++census.primitives;
      census.types.insert(node.type);
      census.leaves.push_back(&node);
    }
    return;
  }
  const bool cluster = std::all_of(node.children.begin(), node.children.end(),
                                   [](const scene::Node& c) { return scene::isPrimitive(c.type); });
  if (cluster) census.clusters.push_back(&node);
  for (const scene::Node& child : node.children) count(child, census);
}

Census censusOf(const scene::Scene& scene) {
  Census census;
  for (const scene::Node& child : scene.root.children) count(child, census);
  return census;
}

glm::vec3 translateOf(const scene::Node& node) {
  const auto& t = node.transform.translate;
  return {t[0].value, t[1].value, t[2].value};
}

TEST(Generate, SceneHasExactlyTheAskedPrimitivesOverOneFloor) {
  for (int n : {10, 16, 17, 200, 1234}) {
    SCOPED_TRACE(n);
    const scene::Scene scene = scene::parseScene(scene::generateScene(n, 1), "generated.json");
    ASSERT_EQ(scene.root.type, NodeType::Union);
    ASSERT_FALSE(scene.root.children.empty());
    const scene::Node& floor = scene.root.children[0];
    EXPECT_EQ(floor.type, NodeType::Plane);
    EXPECT_EQ(scene.materials[floor.material].pattern, scene::PatternType::Checker);
    const Census census = censusOf(scene);
    EXPECT_EQ(census.primitives, n);
    EXPECT_EQ(census.planes, 1);  // the floor only
  }
}

TEST(Generate, SameSeedGivesTheSameTextAndAnotherSeedAnother) {
  const std::string first = scene::generateScene(500, 1);
  EXPECT_EQ(first, scene::generateScene(500, 1));
  EXPECT_EQ(first, scene::generateScene(500));  // the default seed is 1
  EXPECT_NE(first, scene::generateScene(500, 2));
  EXPECT_NE(scene::generateScene(500, 2), scene::generateScene(500, 3));
}

TEST(Generate, MixesShapesMaterialsAndSmoothAndPlainClusters) {
  const scene::Scene scene = scene::parseScene(scene::generateScene(2000, 5), "generated.json");
  const Census census = censusOf(scene);
  EXPECT_EQ(census.types.size(), 12u);
  int smooth = 0, plain = 0;
  for (const scene::Node* cluster : census.clusters) {
    EXPECT_GE(cluster->children.size(), 8u);
    EXPECT_LE(cluster->children.size(), 16u);
    if (cluster->type == NodeType::SmoothUnion) {
      ++smooth;
      EXPECT_GT(cluster->params[0].value, 0.0f);
      EXPECT_LT(cluster->params[0].value, 0.5f);  // a fillet, not a melt
    } else {
      EXPECT_EQ(cluster->type, NodeType::Union);
      ++plain;
    }
  }
  const int clusters = static_cast<int>(census.clusters.size());
  EXPECT_GT(smooth, clusters / 5);
  EXPECT_GT(plain, clusters / 5);
  // [0] is the predefined default; the generator names kGeneratedMaterials.
  ASSERT_EQ(scene.materials.size(), 1u + scene::kGeneratedMaterials);
  const bool someReflective = std::any_of(scene.materials.begin(), scene.materials.end(),
                                          [](const scene::Material& m) { return m.reflective(); });
  EXPECT_TRUE(someReflective);
  std::set<int> used;
  for (const scene::Node* leaf : census.leaves) used.insert(leaf->material);
  EXPECT_EQ(used.size(), scene::kGeneratedMaterials - 1u);  // all but the floor's
  EXPECT_EQ(used.count(scene::kNoMaterial), 0u);
}

// The region grows with N^(1/3): 8 times the primitives span twice the width and height.
TEST(Generate, DensityStaysTheSameAsTheCountGrows) {
  auto extent = [](int n) {
    const Census census = censusOf(scene::parseScene(scene::generateScene(n, 1), "g.json"));
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const scene::Node* leaf : census.leaves) {
      lo = glm::min(lo, translateOf(*leaf));
      hi = glm::max(hi, translateOf(*leaf));
    }
    return hi - lo;
  };
  const glm::vec3 small = extent(1000), large = extent(8000);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_GT(large[axis] / small[axis], 1.8f) << axis;
    EXPECT_LT(large[axis] / small[axis], 2.2f) << axis;
  }
}

TEST(Generate, EveryPrimitiveClearsTheFloor) {
  scene::Scene scene = scene::parseScene(scene::generateScene(300, 1), "generated.json");
  scene.root.children.erase(scene.root.children.begin());  // the floor itself
  const render::GpuScene cloud = render::flattenScene(scene, 0.0);
  const Census census = censusOf(scene);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const scene::Node* leaf : census.leaves) {
    lo = glm::min(lo, translateOf(*leaf));
    hi = glm::max(hi, translateOf(*leaf));
  }
  // Sampled every 0.2 (the smallest shape is about 0.2 across) under the whole cloud.
  float nearest = 1e30f;
  for (float x = lo.x - 1.0f; x <= hi.x + 1.0f; x += 0.2f)
    for (float z = lo.z - 1.0f; z <= hi.z + 1.0f; z += 0.2f)
      nearest = std::min(nearest, sdf::distance(cloud, glm::vec3(x, 0.0f, z)));
  EXPECT_GT(nearest, 0.0f);
}

TEST(Generate, TheCameraSeesEveryPrimitive) {
  const scene::Scene scene = scene::parseScene(scene::generateScene(1000, 1), "generated.json");
  const render::CameraBasis basis = render::cameraBasis(scene.camera);
  const Census census = censusOf(scene);
  float widest = 0.0f;
  for (const scene::Node* leaf : census.leaves) {
    const glm::vec3 d = translateOf(*leaf) - scene.camera.position;
    const float depth = glm::dot(d, basis.forward);
    ASSERT_GT(depth, 0.0f);
    // uv in [-1, 1] on the image's shorter axis is in view whatever the aspect.
    const float u = glm::dot(d, basis.right) * scene.camera.focalLength / depth;
    const float v = glm::dot(d, basis.up) * scene.camera.focalLength / depth;
    widest = std::max({widest, std::abs(u), std::abs(v)});
  }
  EXPECT_LT(widest, 1.0f);
  EXPECT_GT(widest, 0.7f);  // and the cloud fills the frame rather than a corner of it
}

// The largest scene: a stack well within the shader's 16, and the time each stage takes. The
// accelerated structure (records, bounds, BVH, guard boxes) is built in one pass over the
// tree: its rebuild costs less than 3 plain flattenings (each the best of 9, so that a busy
// machine does not decide), the members' grid's less than 4 (2.6 to 2.7 on the development
// machine alone; one clean-clone CI run there measured 3.09, 66.1 against 21.4 ms: the grid's
// build, heavier on memory and on two threads, slows more on a loaded machine; on a day when
// that machine ran slow, 3.0 to 3.6 with the best of 5, before and after the fifteenth
// session's member slacks, and 3.1 to 3.4 with the best of 9: the bound was 3.5 until then).
// A guard against a rebuild that grows out of proportion, not the 50 ms, which
// docs/performance.md states as measured.
TEST(Generate, HundredThousandPrimitivesFlattenWithinTheShaderStack) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const Clock::time_point start = Clock::now();
  const std::string text = scene::generateScene(scene::kGenerateMaxPrimitives, 1);
  const Clock::time_point generated = Clock::now();
  const scene::Scene scene = scene::parseScene(text, "generated.json");
  const Clock::time_point parsed = Clock::now();
  double plainMs = 1e30, rebuildMs = 1e30, gridMs = 1e30;
  render::GpuScene gpu, guarded;
  // The accelerated upload's rebuild with the members' grid (opt-in): records with guards and
  // the grid, into the lists of the build before (as the renderer does at an edit).
  render::PreparedScene prepared;
  for (int i = 0; i < 9; ++i) {
    const Clock::time_point a = Clock::now();
    gpu = render::flattenScene(scene, 0.0);
    const Clock::time_point b = Clock::now();
    guarded = render::flattenScene(scene, 0.0, {.guards = true});  // with the hierarchy
    const Clock::time_point c = Clock::now();
    render::prepareScene(scene, 0.0, render::Acceleration::withGrid(), prepared);
    const Clock::time_point d = Clock::now();
    plainMs = std::min(plainMs, ms(a, b));
    rebuildMs = std::min(rebuildMs, ms(b, c));
    gridMs = std::min(gridMs, ms(c, d));
  }
  std::printf("100000 primitives, %.1f MB of text: generate %.0f ms, parse %.0f ms, flatten %.1f ms, "
              "with guards and the hierarchy %.1f ms (%zu guards), with the members' grid instead "
              "%.1f ms; stack depth %d\n",
              text.size() / 1e6, ms(start, generated), ms(generated, parsed), plainMs, rebuildMs,
              guarded.nodes.size() - gpu.nodes.size(), gridMs, guarded.maxStackDepth);
  EXPECT_LT(rebuildMs, 3.0 * plainMs);
  EXPECT_TRUE(prepared.grid.usable());
  // NOTE: 5x since 2026-12-25 (4x before): the cells' lists sorted nearest first with their
  // bounds (GridOptions::sortedLists) took the grid's build on the 2-core development machine
  // from about 42 to 54-62 ms here (the flatten alone 16-17 ms).
  EXPECT_LT(gridMs, 5.0 * plainMs);
  EXPECT_LE(guarded.maxStackDepth, 10);
  EXPECT_EQ(censusOf(scene).primitives, scene::kGenerateMaxPrimitives);
  EXPECT_LE(gpu.maxStackDepth, 10);
  EXPECT_GT(gpu.nodes.size(), static_cast<size_t>(scene::kGenerateMaxPrimitives));  // one each at least
}

TEST(Generate, RejectsCountsOutOfRange) {
  EXPECT_THROW(scene::generateScene(scene::kGenerateMinPrimitives - 1), std::invalid_argument);
  EXPECT_THROW(scene::generateScene(scene::kGenerateMaxPrimitives + 1), std::invalid_argument);
  EXPECT_NO_THROW(scene::generateScene(scene::kGenerateMinPrimitives));
}

}  // namespace
}  // namespace raymarch
