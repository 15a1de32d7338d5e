// The C++ evaluator (src/sdf/) against the shader (shaders/sdf.lib.glsl through
// evaluate.comp.glsl) for every primitive and operator; exactness (1-Lipschitz) of the exact
// distance functions; bounds that hold the zero set; parameter errors of the new primitives.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "render/gpu_scene.h"
#include "render/point_evaluator.h"
#include "scene/scene.h"
#include "sdf/bounds.h"
#include "sdf/evaluate.h"
#include "support/gl_test.h"

namespace raymarch {
namespace {

struct Case {
  const char* label;
  const char* node;  // a scene node's JSON, without the transform
  bool exact;        // a true Euclidean distance (unsigned ones included)
  bool bounded;      // finite bounds
};

// Every case gets this transform, so that rotation, translation and scale are exercised.
constexpr const char* kTransform =
    R"("translate": [0.3, -0.2, 0.1], "rotate": [20, 35, -10], "scale": 1.3)";

const std::vector<Case>& cases() {
  static const std::vector<Case> all = {
      {"sphere", R"("type": "sphere", "radius": 1)", true, true},
      {"box", R"("type": "box", "halfSize": [1, 0.5, 0.75])", true, true},
      {"plane", R"("type": "plane", "normal": [0.2, 1, 0.1], "offset": 0.3)", true, false},
      {"torus", R"("type": "torus", "majorRadius": 1, "minorRadius": 0.3)", true, true},
      {"capsule", R"("type": "capsule", "a": [-0.5, 0, 0], "b": [0.5, 0.5, 0], "radius": 0.3)", true, true},
      {"roundedBox", R"("type": "roundedBox", "halfSize": [1, 0.6, 0.8], "radius": 0.2)", true, true},
      {"boxFrame", R"("type": "boxFrame", "halfSize": [1, 0.7, 0.8], "thickness": 0.1)", true, true},
      {"cappedTorus", R"("type": "cappedTorus", "angleDegrees": 120, "majorRadius": 1, "minorRadius": 0.2)", true, true},
      {"link", R"("type": "link", "length": 0.5, "majorRadius": 0.6, "minorRadius": 0.15)", true, true},
      {"cylinder", R"("type": "cylinder", "radius": 0.5)", true, false},
      {"cappedCylinder", R"("type": "cappedCylinder", "height": 0.8, "radius": 0.5)", true, true},
      {"roundedCylinder", R"("type": "roundedCylinder", "radius": 0.6, "rounding": 0.15, "height": 0.7)", true, true},
      {"cappedCone", R"("type": "cappedCone", "height": 0.8, "radiusBottom": 0.7, "radiusTop": 0.3)", true, true},
      {"roundCone", R"("type": "roundCone", "radiusBottom": 0.6, "radiusTop": 0.3, "height": 1.0)", true, true},
      {"ellipsoid", R"("type": "ellipsoid", "radii": [1, 0.5, 0.7])", false, true},
      {"octahedron", R"("type": "octahedron", "size": 1)", true, true},
      {"pyramid", R"("type": "pyramid", "height": 1.2)", true, true},
      {"triangularPrism", R"("type": "triangularPrism", "halfSize": [1, 0.5])", true, true},
      {"hexagonalPrism", R"("type": "hexagonalPrism", "halfSize": [0.6, 0.4])", true, true},
      {"triangle", R"("type": "triangle", "a": [-0.8, -0.5, 0.2], "b": [0.9, -0.3, -0.1], "c": [0.1, 0.8, 0.4])", true, true},
      {"quad", R"("type": "quad", "a": [-0.7, -0.5, 0.1], "b": [0.8, -0.4, 0.1], "c": [0.6, 0.7, 0.1], "d": [-0.5, 0.6, 0.1])", true, true},
      {"segment", R"("type": "segment", "a": [-1, 0, 0], "b": [0.5, 0.7, 0.2])", true, true},
      {"union", R"("type": "union", "children": [
          {"type": "sphere", "radius": 0.7, "translate": [0.6, 0, 0], "material": "red"},
          {"type": "box", "halfSize": [0.5, 0.6, 0.4], "translate": [-0.5, 0.2, 0], "material": "blue"}])",
       true, true},
      {"morph", R"("type": "morph", "factor": 0.3, "children": [
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "red"},
          {"type": "sphere", "radius": 1, "material": "blue"}])",
       true, true},
  };
  return all;
}

scene::Scene sceneOf(const Case& c) {
  const std::string text = std::string(R"({"materials": {"red": {}, "blue": {}}, "scene": {)") +
                           c.node + ", " + kTransform + "}}";
  return scene::parseScene(text, std::string(c.label) + ".json");
}

std::vector<glm::vec3> randomPoints(int count, unsigned seed, float extent = 2.5f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<glm::vec3> points(static_cast<size_t>(count));
  for (glm::vec3& p : points) p = glm::vec3(u(rng), u(rng), u(rng));
  return points;
}

class SdfPrimitives : public ::testing::TestWithParam<Case> {};

TEST_P(SdfPrimitives, GpuAndCppAgreeAtRandomPoints) {
  test::glContext();
  static render::PointEvaluator evaluator;
  const render::GpuScene gpu = render::flattenScene(sceneOf(GetParam()), 0.0);
  const std::vector<glm::vec3> points = randomPoints(10000, 1);
  const std::vector<render::PointResult> results = evaluator.evaluate(gpu, points);
  ASSERT_EQ(results.size(), points.size());
  int materialMismatches = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const sdf::Sample cpu = sdf::evaluate(gpu, points[i]);
    ASSERT_TRUE(std::isfinite(cpu.distance)) << i;
    const float tolerance = std::max(1e-4f * std::abs(cpu.distance), 1e-5f);
    ASSERT_NEAR(results[i].distance, cpu.distance, tolerance)
        << "at (" << points[i].x << ", " << points[i].y << ", " << points[i].z << ")";
    if (results[i].material != cpu.material || results[i].object != cpu.object) ++materialMismatches;
  }
  // NOTE: only a near tie between two children may pick different ones.
  EXPECT_LE(materialMismatches, 5);
}

TEST_P(SdfPrimitives, ExactDistancesAreOneLipschitz) {
  if (!GetParam().exact) GTEST_SKIP() << GetParam().label << " is a bound, not exact";
  const render::GpuScene gpu = render::flattenScene(sceneOf(GetParam()), 0.0);
  const std::vector<glm::vec3> a = randomPoints(10000, 2);
  std::vector<glm::vec3> b = randomPoints(10000, 3, 0.5f);
  for (size_t i = 0; i < a.size(); ++i) {
    b[i] = a[i] + b[i] * (i % 2 == 0 ? 1.0f : 0.02f);  // far and near pairs
    const float lhs = std::abs(sdf::distance(gpu, a[i]) - sdf::distance(gpu, b[i]));
    const float rhs = glm::length(a[i] - b[i]) * (1.0f + 1e-4f) + 2e-6f;
    ASSERT_LE(lhs, rhs) << "pair " << i;
  }
}

// Points moved onto the surface by a few Newton steps along the gradient, and points inside,
// must lie in the bounds of the primitive that gave the distance.
TEST_P(SdfPrimitives, BoundsHoldTheZeroSet) {
  const render::GpuScene gpu = render::flattenScene(sceneOf(GetParam()), 0.0);
  std::vector<sdf::Bounds> bounds;
  for (const render::GpuNode& node : gpu.nodes)
    if (node.header.x < render::kOpUnion) bounds.push_back(sdf::primitiveBounds(node));
  if (!GetParam().bounded) {
    for (const sdf::Bounds& b : bounds) EXPECT_TRUE(b.infinite());
    return;
  }
  auto inAnyBounds = [&](glm::vec3 p) {
    for (const sdf::Bounds& b : bounds)
      if (b.contains(p, 1e-3f)) return true;
    return false;
  };
  for (const sdf::Bounds& b : bounds) EXPECT_FALSE(b.infinite());
  int onSurface = 0, inside = 0;
  for (glm::vec3 p : randomPoints(3000, 4)) {
    if (sdf::distance(gpu, p) < 0.0f) {
      ++inside;
      EXPECT_TRUE(inAnyBounds(p)) << "inside point (" << p.x << ", " << p.y << ", " << p.z << ")";
    }
    for (int step = 0; step < 10; ++step) {
      const float e = 1e-3f;
      const glm::vec3 g(sdf::distance(gpu, p + glm::vec3(e, 0, 0)) - sdf::distance(gpu, p - glm::vec3(e, 0, 0)),
                        sdf::distance(gpu, p + glm::vec3(0, e, 0)) - sdf::distance(gpu, p - glm::vec3(0, e, 0)),
                        sdf::distance(gpu, p + glm::vec3(0, 0, e)) - sdf::distance(gpu, p - glm::vec3(0, 0, e)));
      if (glm::length(g) == 0.0f) break;
      p -= sdf::distance(gpu, p) * glm::normalize(g);
    }
    if (std::abs(sdf::distance(gpu, p)) >= 1e-3f) continue;
    ++onSurface;
    EXPECT_TRUE(inAnyBounds(p)) << "surface point (" << p.x << ", " << p.y << ", " << p.z << ")";
  }
  EXPECT_GE(onSurface, 300);
  (void)inside;
}

INSTANTIATE_TEST_SUITE_P(Sdf, SdfPrimitives, ::testing::ValuesIn(cases()),
                         [](const auto& param) { return std::string(param.param.label); });

TEST(Sdf, EveryPrimitiveTypeHasACase) {
  // One case per primitive type (segment shares the capsule's opcode): a new type needs one.
  int primitives = 0;
  for (const Case& c : cases()) primitives += std::string(c.label) != "union" && std::string(c.label) != "morph";
  EXPECT_EQ(primitives, static_cast<int>(scene::NodeType::Segment) + 1);
}

TEST(Sdf, KnownValues) {
  auto at = [](const char* node, glm::vec3 p) {
    const scene::Scene s = scene::parseScene(std::string(R"({"scene": {)") + node + "}}", "k.json");
    return sdf::distance(render::flattenScene(s, 0.0), p);
  };
  EXPECT_NEAR(at(R"("type": "roundedBox", "halfSize": [1, 1, 1], "radius": 0.25)", {2, 0, 0}), 1.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "cylinder", "radius": 0.5)", {2, 100, 0}), 1.5f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "cappedCylinder", "height": 1, "radius": 0.5)", {0, 3, 0}), 2.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "octahedron", "size": 1)", {2, 0, 0}), 1.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "pyramid", "height": 1)", {0, 3, 0}), 2.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "hexagonalPrism", "halfSize": [1, 0.5])", {0, 3, 0}), 2.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "triangularPrism", "halfSize": [1, 0.5])", {0, -2, 0}), 1.5f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "triangle", "a": [0, 0, 0], "b": [1, 0, 0], "c": [0, 1, 0])", {0.2f, 0.2f, 3}), 3.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "quad", "a": [0, 0, 0], "b": [1, 0, 0], "c": [1, 1, 0], "d": [0, 1, 0])", {2, 0.5f, 0}), 1.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "segment", "a": [0, 0, 0], "b": [0, 1, 0])", {1, 0.5f, 0}), 1.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "cappedCone", "height": 1, "radiusBottom": 1, "radiusTop": 0.5)", {0, 2, 0}), 1.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "roundCone", "radiusBottom": 1, "radiusTop": 0.5, "height": 2)", {0, 3, 0}), 0.5f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "ellipsoid", "radii": [1, 2, 3])", {0, 0, 3}), 0.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "link", "length": 1, "majorRadius": 1, "minorRadius": 0.25)", {0, 0, 0}), 0.75f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "boxFrame", "halfSize": [1, 1, 1], "thickness": 0.1)", {0, 0, 0}), std::sqrt(0.9f * 0.9f * 2), 1e-5f);
  EXPECT_NEAR(at(R"("type": "cappedTorus", "angleDegrees": 90, "majorRadius": 1, "minorRadius": 0.25)", {0, 1, 0}), -0.25f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "roundedCylinder", "radius": 1, "rounding": 0.2, "height": 1)", {0, 3, 0}), 2.0f, 1e-6f);
}

struct BadPrimitive {
  const char* label;
  const char* text;
  const char* message;  // the whole what(), file name "bad.json"
};

class SdfParameterErrors : public ::testing::TestWithParam<BadPrimitive> {};

TEST_P(SdfParameterErrors, NameFileLineColumn) {
  const BadPrimitive& bad = GetParam();
  try {
    render::flattenScene(scene::parseScene(bad.text, "bad.json"), 0.0);
    FAIL() << "no error for " << bad.text;
  } catch (const scene::SceneError& error) {
    EXPECT_STREQ(error.what(), bad.message);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Sdf, SdfParameterErrors,
    ::testing::Values(
        BadPrimitive{"missing_radius", R"({"scene": {"type": "roundedBox", "halfSize": [1, 1, 1]}})",
                     R"(bad.json:1:11: roundedBox needs "radius" (a number))"},
        BadPrimitive{"negative_radius",
                     R"({"scene": {"type": "cappedCone", "height": 1, "radiusBottom": 1, "radiusTop": -1}})",
                     "bad.json:1:79: cappedCone radiusTop must be >= 0, got -1"},
        BadPrimitive{"zero_radius", R"({"scene": {"type": "cylinder", "radius": 0}})",
                     "bad.json:1:42: cylinder radius must be > 0, got 0"},
        BadPrimitive{"short_half_size", R"({"scene": {"type": "hexagonalPrism", "halfSize": [1]}})",
                     "bad.json:1:50: hexagonalPrism halfSize must be an array of 2 numbers"},
        BadPrimitive{"bad_key", R"({"scene": {"type": "octahedron", "sise": 1}})",
                     "bad.json:1:34: unknown key 'sise' in octahedron (did you mean 'size'?); "
                     "expected one of: type, name, material, translate, rotate, scale, size"},
        BadPrimitive{"collinear_triangle",
                     "{\"scene\":\n  {\"type\": \"triangle\", \"a\": [0, 0, 0], \"b\": [1, 1, 1], \"c\": [2, 2, 2]}}",
                     "bad.json:2:3: triangle vertices a, b, c must not be collinear or coincide"}),
    [](const auto& param) { return std::string(param.param.label); });

}  // namespace
}  // namespace raymarch
