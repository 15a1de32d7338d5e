// The C++ evaluator (src/sdf/) against the shader (shaders/sdf.lib.glsl through
// evaluate.comp.glsl) for every primitive and operator; 1-Lipschitz distances (the exact
// ones and the operators that keep it); bounds that hold the zero set; operator rules
// (materials, k = 0, known values); parameter errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "render/gpu_scene.h"
#include "render/point_evaluator.h"
#include "scene/scene.h"
#include "sdf/bounds.h"
#include "sdf/evaluate.h"
#include "sdf/primitives.h"
#include "support/gl_test.h"
#include "support/scene_errors.h"

namespace raymarch {
namespace {

struct Case {
  const char* label;
  const char* node;  // a scene node's JSON, without the transform
  bool oneLipschitz;  // exact distances (unsigned ones included) and operators that keep it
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
      // Operators: 1-Lipschitz all (max, abs and the polynomial smooth min keep it).
      {"intersection", R"("type": "intersection", "children": [
          {"type": "sphere", "radius": 1, "material": "red"},
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "blue"},
          {"type": "cylinder", "radius": 0.7, "rotate": [90, 0, 0]}])",
       true, true},
      {"subtraction", R"("type": "subtraction", "children": [
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "red"},
          {"type": "sphere", "radius": 0.9, "translate": [0.4, 0.3, 0], "material": "blue"}])",
       true, true},
      // Two touching spheres with a large radius: the blend fills the waist between them
      // (OperatorBounds checks where it bulges out of their boxes' hull).
      {"smoothUnion", R"("type": "smoothUnion", "radius": 1, "children": [
          {"type": "sphere", "radius": 0.5, "translate": [-0.5, 0, 0], "material": "red"},
          {"type": "sphere", "radius": 0.5, "translate": [0.5, 0, 0], "material": "blue"}])",
       true, true},
      {"smoothIntersection", R"("type": "smoothIntersection", "radius": 0.3, "children": [
          {"type": "sphere", "radius": 1, "material": "red"},
          {"type": "box", "halfSize": [0.75, 0.75, 0.75], "material": "blue"}])",
       true, true},
      {"smoothSubtraction", R"("type": "smoothSubtraction", "radius": 0.2, "children": [
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "red"},
          {"type": "sphere", "radius": 0.6, "translate": [0.5, 0.5, 0.5], "material": "blue"}])",
       true, true},
      {"chamferUnion", R"("type": "chamferUnion", "radius": 0.3, "children": [
          {"type": "sphere", "radius": 0.7, "translate": [0.6, 0, 0], "material": "red"},
          {"type": "box", "halfSize": [0.5, 0.6, 0.4], "translate": [-0.5, 0.2, 0], "material": "blue"}])", false, true},
      {"chamferIntersection", R"("type": "chamferIntersection", "radius": 0.2, "children": [
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "red"},
          {"type": "sphere", "radius": 1, "material": "blue"}])", false, true},
      {"chamferSubtraction", R"("type": "chamferSubtraction", "radius": 0.2, "children": [
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "red"},
          {"type": "cylinder", "radius": 0.4, "material": "blue"}])", false, true},
      {"roundUnion", R"("type": "roundUnion", "radius": 0.3, "children": [
          {"type": "sphere", "radius": 0.7, "translate": [0.6, 0, 0], "material": "red"},
          {"type": "box", "halfSize": [0.5, 0.6, 0.4], "translate": [-0.5, 0.2, 0], "material": "blue"}])", false, true},
      {"roundIntersection", R"("type": "roundIntersection", "radius": 0.2, "children": [
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "red"},
          {"type": "sphere", "radius": 1, "material": "blue"}])", false, true},
      {"roundSubtraction", R"("type": "roundSubtraction", "radius": 0.2, "children": [
          {"type": "box", "halfSize": [0.8, 0.8, 0.8], "material": "red"},
          {"type": "cylinder", "radius": 0.4, "material": "blue"}])", false, true},
      {"onion", R"("type": "onion", "thickness": 0.1, "children": [
          {"type": "box", "halfSize": [0.7, 0.5, 0.6], "material": "red"}])",
       true, true},
      {"round", R"("type": "round", "radius": 0.3, "children": [
          {"type": "box", "halfSize": [0.6, 0.4, 0.5], "material": "red"}])",
       true, true},
      {"mandelbulb", R"("type": "mandelbulb", "power": 8, "iterations": 6)", false, true},
      {"elongate", R"("type": "elongate", "amount": [0.5, 0, 0.3], "children": [
          {"type": "torus", "majorRadius": 0.6, "minorRadius": 0.2, "material": "red"}])", true, true},
      {"repeat", R"("type": "repeat", "period": [1, 0, 1.2], "limit": [2, 0, 1], "children": [
          {"type": "sphere", "radius": 0.3, "material": "red"}])", true, true},
      {"repeatInfinite", R"("type": "repeat", "period": [1.5, 0, 0], "children": [
          {"type": "box", "halfSize": [0.3, 0.4, 0.5], "material": "red"}])", true, false},
      {"mirror", R"("type": "mirror", "normal": [1, 0.5, 0], "offset": 0.1, "children": [
          {"type": "box", "halfSize": [0.3, 0.4, 0.5], "translate": [0.7, 0.2, 0], "material": "red"}])", true, true},
      {"symmetry", R"("type": "symmetry", "axes": "xz", "children": [
          {"type": "sphere", "radius": 0.4, "translate": [0.8, 0.1, 0.6], "material": "red"}])", true, true},
      {"twist", R"("type": "twist", "rate": 1.5, "children": [
          {"type": "box", "halfSize": [0.6, 1, 0.3], "material": "red"}])", false, true},
      {"bend", R"("type": "bend", "rate": 0.8, "children": [
          {"type": "box", "halfSize": [1.2, 0.2, 0.3], "material": "red"}])", false, true},
      {"displace", R"j("type": "displace", "expression": "0.05 * sin(10 * x) * sin(10 * y) * sin(10 * z)",
          "lipschitz": 0.87, "maxAmount": 0.05, "children": [
          {"type": "sphere", "radius": 0.8, "material": "red"}])j", true, true},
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
    // NOTE: the Mandelbulb iterates a chaotic map through acos, atan and pow, whose last bits
    // differ between the driver and libm: outside the set the two sides agree to 1e-3
    // relative or 1e-4 units; inside (where the orbit never escapes and the estimate means nothing) they
    // only agree on the sign (up to the same 1e-4 units).
    const bool fractal = std::string(GetParam().label) == "mandelbulb";
    if (fractal && cpu.distance < 0.0f) {
      ASSERT_LT(results[i].distance, 1e-4f) << i;
      continue;
    }
    const float tolerance = fractal ? std::max(1e-3f * std::abs(cpu.distance), 1e-4f)
                                    : std::max(1e-4f * std::abs(cpu.distance), 1e-5f);
    ASSERT_NEAR(results[i].distance, cpu.distance, tolerance)
        << "at (" << points[i].x << ", " << points[i].y << ", " << points[i].z << ")";
    if (results[i].material != cpu.material || results[i].object != cpu.object) ++materialMismatches;
  }
  // NOTE: only a near tie between two children may pick different ones.
  EXPECT_LE(materialMismatches, 5);
}

// Exact distances (and the operators that keep them exact) are 1-Lipschitz; the others keep
// the bound sdf::lipschitzBounds declares for them, on their raw distance (before twist,
// bend or displace divide by theirs), inside the node's bounds where the bound is stated.
TEST_P(SdfPrimitives, DistancesKeepTheirLipschitzBound) {
  const std::string label = GetParam().label;
  if (label == "ellipsoid" || label == "mandelbulb")
    GTEST_SKIP() << label << " is a distance estimate without a Lipschitz constant";
  const render::GpuScene gpu = render::flattenScene(sceneOf(GetParam()), 0.0);
  const bool exact = GetParam().oneLipschitz;
  const float bound = exact ? 1.0f : sdf::lipschitzBounds(gpu).back();
  const sdf::Bounds box = sdf::nodeBounds(gpu).back();
  if (!exact) {
    ASSERT_GT(bound, 1.0f) << "an inexact node declares a bound above 1";
  }
  const std::vector<glm::vec3> a = randomPoints(10000, 2);
  std::vector<glm::vec3> b = randomPoints(10000, 3, 0.5f);
  int checked = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    b[i] = a[i] + b[i] * (i % 2 == 0 ? 1.0f : 0.02f);  // far and near pairs
    if (!exact && (!box.contains(a[i]) || !box.contains(b[i]))) continue;
    const float lhs = std::abs(sdf::evaluate(gpu, a[i], !exact).distance - sdf::evaluate(gpu, b[i], !exact).distance);
    const float rhs = glm::length(a[i] - b[i]) * bound * (1.0f + 1e-4f) + 2e-6f;
    ASSERT_LE(lhs, rhs) << "pair " << i;
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

// The operand bounds' promise (sdf::objectRadius): a primitive's distance is never below
// (|q| - radius) * scale, q the object-space point, near it and far from it; the ones without
// a radius (unbounded, or estimates that can fall below it: the Mandelbulb) get 0 and are
// never left out; the ellipsoid's is its largest radius.
TEST_P(SdfPrimitives, DistancesStayAboveTheirBallBound) {
  const render::GpuScene gpu = render::flattenScene(sceneOf(GetParam()), 0.0);
  std::vector<glm::vec3> points = randomPoints(20000, 4, 6.0f);
  const std::vector<glm::vec3> near = randomPoints(20000, 5, 1.5f);
  points.insert(points.end(), near.begin(), near.end());
  int checked = 0;
  for (const render::GpuNode& node : gpu.nodes) {
    if (node.header.x >= render::kOpUnion) continue;
    const float radius = sdf::objectRadius(node);
    if (node.header.x == render::kOpMandelbulb || node.header.x == render::kOpPlane ||
        node.header.x == render::kOpCylinder) {
      EXPECT_EQ(radius, 0.0f);
    }
    if (node.header.x == render::kOpEllipsoid) {
      EXPECT_NEAR(radius, std::max({node.p0.x, node.p0.y, node.p0.z}), 1e-4f);
    }
    if (!(radius > 0.0f)) continue;
    for (const glm::vec3& p : points) {
      const float bound = (glm::length(sdf::objectPoint(node, p)) - radius) * node.extra.x;
      ASSERT_GE(sdf::primitiveDistance(node, p), bound) << "at " << p.x << ", " << p.y << ", " << p.z;
      ++checked;
    }
  }
  if (const std::string label = GetParam().label; GetParam().bounded && label != "mandelbulb") {
    EXPECT_GT(checked, 0);
  }
}

// Points moved onto the surface by a few Newton steps along the gradient, and points inside,
// must lie in the scene's bound (nodeBounds' last) and, where only union and morph combine
// primitives, in the bounds of some primitive.
TEST_P(SdfPrimitives, BoundsHoldTheZeroSet) {
  const render::GpuScene gpu = render::flattenScene(sceneOf(GetParam()), 0.0);
  std::vector<sdf::Bounds> bounds;
  bool onlyUnionAndMorph = true;
  for (const render::GpuNode& node : gpu.nodes) {
    if (node.header.x < render::kOpUnion) bounds.push_back(sdf::primitiveBounds(node));
    else onlyUnionAndMorph = onlyUnionAndMorph && node.header.x <= render::kOpMorph;
  }
  const sdf::Bounds root = sdf::nodeBounds(gpu).back();
  if (!GetParam().bounded) {
    // Unbounded primitives, or a bounded one repeated without limit.
    if (onlyUnionAndMorph) {
      for (const sdf::Bounds& b : bounds) EXPECT_TRUE(b.infinite());
    }
    EXPECT_TRUE(root.infinite());
    return;
  }
  auto inAnyBounds = [&](glm::vec3 p) {
    if (!root.contains(p, 1e-3f)) return false;
    if (!onlyUnionAndMorph) return true;
    for (const sdf::Bounds& b : bounds)
      if (b.contains(p, 1e-3f)) return true;
    return false;
  };
  // An intersection may bound an infinite child (the intersection case's cylinder).
  if (onlyUnionAndMorph) {
    for (const sdf::Bounds& b : bounds) EXPECT_FALSE(b.infinite());
  }
  EXPECT_FALSE(root.infinite());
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

TEST(Sdf, EveryNodeTypeHasACase) {
  // One case per primitive and operator type (segment shares the capsule's opcode): a new
  // type needs one.
  int primitives = 0, operators = 0;
  for (const Case& c : cases()) {
    const bool primitive = scene::isPrimitive(sceneOf(c).root.type);
    primitives += primitive;
    operators += !primitive;
  }
  // Plus one: the repeat operator has a second case (infinite repetition).
  // Custom functions (GLSL only, no C++ twin) are tested in custom_function_test.cpp.
  EXPECT_EQ(primitives, static_cast<int>(scene::NodeType::Custom));
  EXPECT_EQ(operators, static_cast<int>(scene::NodeType::Displace) -
                           static_cast<int>(scene::NodeType::Custom) + 1);
}

render::GpuScene flattenNode(const std::string& node) {
  const std::string text =
      R"({"materials": {"red": {}, "blue": {}}, "scene": {)" + node + "}}";
  return render::flattenScene(scene::parseScene(text, "op.json"), 0.0);
}

// The smooth operators with radius 0 are the hard ones, to the bit.
TEST(Sdf, SmoothOperatorsWithRadiusZeroAreHard) {
  const std::string children = R"("children": [
      {"type": "box", "halfSize": [0.8, 0.6, 0.7], "material": "red"},
      {"type": "sphere", "radius": 0.7, "translate": [0.5, 0.3, 0], "material": "blue"}])";
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"union", "smoothUnion"}, {"intersection", "smoothIntersection"}, {"subtraction", "smoothSubtraction"}};
  for (const auto& [hard, smooth] : pairs) {
    const render::GpuScene h = flattenNode(R"("type": ")" + hard + R"(", )" + children);
    const render::GpuScene s = flattenNode(R"("type": ")" + smooth + R"(", "radius": 0, )" + children);
    for (glm::vec3 p : randomPoints(2000, 5)) {
      const sdf::Sample a = sdf::evaluate(h, p), b = sdf::evaluate(s, p);
      ASSERT_EQ(a.distance, b.distance) << smooth;
      ASSERT_EQ(a.material, b.material) << smooth;
    }
  }
}

TEST(Sdf, OperatorKnownValues) {
  auto at = [](const std::string& node, glm::vec3 p) { return sdf::distance(flattenNode(node), p); };
  const std::string twoSpheres = R"("children": [
      {"type": "sphere", "radius": 1, "translate": [-1, 0, 0]},
      {"type": "sphere", "radius": 1, "translate": [1, 0, 0]}])";
  // a = b = 0 at the origin: the quadratic smooth min is k/4 below.
  EXPECT_NEAR(at(R"("type": "smoothUnion", "radius": 0.4, )" + twoSpheres, {0, 0, 0}), -0.1f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "smoothIntersection", "radius": 0.4, )" + twoSpheres, {0, 0, 0}), 0.1f, 1e-6f);
  // |a - b| >= k: exactly the hard result.
  EXPECT_NEAR(at(R"("type": "smoothUnion", "radius": 0.4, )" + twoSpheres, {3, 0, 0}), 1.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "intersection", )" + twoSpheres, {0, 0, 0}), 0.0f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "intersection", )" + twoSpheres, {3, 0, 0}), 3.0f, 1e-6f);
  const std::string boxMinusSphere = R"("children": [
      {"type": "box", "halfSize": [1, 1, 1]}, {"type": "sphere", "radius": 0.5}])";
  EXPECT_NEAR(at(R"("type": "subtraction", )" + boxMinusSphere, {0, 0, 0}), 0.5f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "subtraction", )" + boxMinusSphere, {0.9f, 0, 0}), -0.1f, 1e-6f);
  // Smooth subtraction = smooth max(a, -b): a = -1, -b = 0.5 at the origin, |diff| > k.
  EXPECT_NEAR(at(R"("type": "smoothSubtraction", "radius": 0.2, )" + boxMinusSphere, {0, 0, 0}), 0.5f, 1e-6f);
  const std::string unitSphere = R"("children": [{"type": "sphere", "radius": 1}])";
  EXPECT_NEAR(at(R"("type": "onion", "thickness": 0.1, )" + unitSphere, {0, 0, 0}), 0.9f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "onion", "thickness": 0.1, )" + unitSphere, {1, 0, 0}), -0.1f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "round", "radius": 0.5, )" + unitSphere, {3, 0, 0}), 1.5f, 1e-6f);
  // The operator's own scale applies to its lengths too: 5 - 2 * (1 + 0.5).
  EXPECT_NEAR(at(R"("type": "round", "radius": 0.5, "scale": 2, )" + unitSphere, {5, 0, 0}), 2.0f, 1e-5f);
  EXPECT_NEAR(at(R"("type": "smoothUnion", "radius": 0.4, "scale": 2, )" + twoSpheres, {0, 0, 0}), -0.2f, 1e-5f);
}

TEST(Sdf, OperatorMaterials) {
  const std::string children = R"("children": [
      {"type": "sphere", "radius": 1, "material": "red"},
      {"type": "sphere", "radius": 0.5, "translate": [1, 0, 0], "material": "blue"}])";
  constexpr std::uint32_t kRed = 1, kBlue = 2;
  auto material = [&](const std::string& head, glm::vec3 p) {
    return sdf::evaluate(flattenNode(head + ", " + children), p).material;
  };
  // On the far side of the small sphere: blue is nearer, red is farther.
  const glm::vec3 p(1.6f, 0, 0);
  EXPECT_EQ(material(R"("type": "union")", p), kBlue);
  EXPECT_EQ(material(R"("type": "smoothUnion", "radius": 0.3)", p), kBlue);
  EXPECT_EQ(material(R"("type": "intersection")", p), kRed);
  EXPECT_EQ(material(R"("type": "smoothIntersection", "radius": 0.3)", p), kRed);
  // Subtraction keeps the first's material even on the carved face the second gives.
  const glm::vec3 carved(0.55f, 0, 0);
  const sdf::Sample s = sdf::evaluate(flattenNode(R"("type": "subtraction", )" + children), carved);
  EXPECT_NEAR(s.distance, 0.05f, 1e-6f);  // -b: the second child gives the distance
  EXPECT_EQ(s.material, kRed);
  EXPECT_EQ(material(R"("type": "smoothSubtraction", "radius": 0.05)", carved), kRed);
  // Unary operators keep their child's.
  EXPECT_EQ(sdf::evaluate(flattenNode(R"("type": "onion", "thickness": 0.1, "children": [
      {"type": "sphere", "radius": 1, "material": "blue"}])"), p).material, kBlue);
}

// The example scene of the docs loads and uses the operators it shows.
TEST(Sdf, CsgExampleScene) {
  const render::GpuScene gpu =
      render::flattenScene(scene::loadScene(test::sourcePath("scenes/csg.json")), 0.0);
  std::vector<std::uint32_t> ops;
  for (const render::GpuNode& node : gpu.nodes) ops.push_back(node.header.x);
  for (std::uint32_t op : {render::kOpIntersection, render::kOpSubtraction, render::kOpSmoothUnion,
                           render::kOpOnion, render::kOpRound})
    EXPECT_NE(std::find(ops.begin(), ops.end(), op), ops.end()) << op;
  // Inside the onion's sphere but not its shell: empty.
  EXPECT_NEAR(sdf::distance(gpu, {2.8f, 0, 0}), 0.95f - 0.08f, 1e-5f);
}

TEST(Sdf, OperatorBounds) {
  auto root = [](const std::string& node) { return sdf::nodeBounds(flattenNode(node)).back(); };
  const std::string twoBoxes = R"("children": [
      {"type": "box", "halfSize": [1, 1, 1]}, {"type": "box", "halfSize": [1, 1, 1], "translate": [1.5, 0, 0]}])";
  const float pad = 1e-3f;
  sdf::Bounds b = root(R"("type": "union", )" + twoBoxes);
  EXPECT_NEAR(b.lo.x, -1.0f, pad);
  EXPECT_NEAR(b.hi.x, 2.5f, pad);
  b = root(R"("type": "intersection", )" + twoBoxes);
  EXPECT_NEAR(b.lo.x, 0.5f, pad);
  EXPECT_NEAR(b.hi.x, 1.0f, pad);
  b = root(R"("type": "subtraction", )" + twoBoxes);
  EXPECT_NEAR(b.lo.x, -1.0f, pad);
  EXPECT_NEAR(b.hi.x, 1.0f, pad);
  b = root(R"("type": "smoothUnion", "radius": 0.4, )" + twoBoxes);
  EXPECT_NEAR(b.lo.x, -1.1f, pad);
  EXPECT_NEAR(b.hi.y, 1.1f, pad);
  // Touching spheres at x = +-0.5, radius 0.5, k = 1: at x = 0 the blend's surface is where
  // a = b = k/4, y = sqrt(0.75^2 - 0.5^2) = 0.559, above both spheres' boxes (y <= 0.5).
  const std::string blend = R"("type": "smoothUnion", "radius": 1, "children": [
      {"type": "sphere", "radius": 0.5, "translate": [-0.5, 0, 0]},
      {"type": "sphere", "radius": 0.5, "translate": [0.5, 0, 0]}])";
  const glm::vec3 bulge(0.0f, std::sqrt(0.75f * 0.75f - 0.25f), 0.0f);
  EXPECT_NEAR(sdf::distance(flattenNode(blend), bulge), 0.0f, 1e-5f);
  EXPECT_TRUE(root(blend).contains(bulge));
  EXPECT_NEAR(root(blend).hi.y, 0.75f, pad);
  b = root(R"("type": "round", "radius": 0.25, "children": [{"type": "box", "halfSize": [1, 1, 1]}])");
  EXPECT_NEAR(b.hi.z, 1.25f, pad);
  b = root(R"("type": "onion", "thickness": 0.1, "children": [{"type": "sphere", "radius": 1}])");
  EXPECT_NEAR(b.lo.y, -1.1f, pad);
  // Disjoint boxes intersect to nothing; rounding by more than half the gap brings back the
  // intersection of the grown boxes.
  const std::string apart = R"("type": "intersection", "children": [
      {"type": "box", "halfSize": [1, 1, 1]}, {"type": "box", "halfSize": [1, 1, 1], "translate": [2.4, 0, 0]}])";
  EXPECT_FALSE(root(apart).contains({1.2f, 0, 0}));
  const std::string roundedApart = R"("type": "round", "radius": 0.5, "children": [{)" + apart + "}]";
  b = root(roundedApart);
  EXPECT_TRUE(b.contains({1.2f, 0, 0}));
  EXPECT_NEAR(b.lo.x, 0.9f, pad);
  EXPECT_NEAR(b.hi.x, 1.5f, pad);
  EXPECT_LT(sdf::distance(flattenNode(roundedApart), {1.2f, 0, 0}), 0.0f);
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
  // Off a flat ellipsoid's axes, far out: its ball's bound (Quilez's alone gives 1.3 there).
  EXPECT_NEAR(at(R"("type": "ellipsoid", "radii": [1.5, 0.1, 1])", {10, 1, 0}), std::sqrt(101.0f) - 1.5f, 1e-5f);
  EXPECT_NEAR(at(R"("type": "link", "length": 1, "majorRadius": 1, "minorRadius": 0.25)", {0, 0, 0}), 0.75f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "boxFrame", "halfSize": [1, 1, 1], "thickness": 0.1)", {0, 0, 0}), std::sqrt(0.9f * 0.9f * 2), 1e-5f);
  EXPECT_NEAR(at(R"("type": "cappedTorus", "angleDegrees": 90, "majorRadius": 1, "minorRadius": 0.25)", {0, 1, 0}), -0.25f, 1e-6f);
  EXPECT_NEAR(at(R"("type": "roundedCylinder", "radius": 1, "rounding": 0.2, "height": 1)", {0, 3, 0}), 2.0f, 1e-6f);
}

// The ellipsoid's value is a bound: never above the distance to its surface (here the
// nearest of 640 000 surface points, which lies at most about 0.005 farther than the true
// distance) at random points near it and far from it, for flat, long and round radii; and
// within 1% of it along the axes and near the surface, where the march ends.
TEST(Sdf, TheEllipsoidsValueIsNeverAboveItsDistance) {
  const glm::vec3 radii[] = {{1.5f, 0.1f, 1.0f}, {0.2f, 2.0f, 0.3f}, {1.0f, 0.8f, 0.9f}};
  std::mt19937 random(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (const glm::vec3& r : radii) {
    SCOPED_TRACE(r.x + r.y + r.z);
    std::vector<glm::vec3> surface;
    constexpr int kRings = 800, kAround = 800;
    surface.reserve(kRings * kAround);
    for (int i = 0; i < kRings; ++i)
      for (int j = 0; j < kAround; ++j) {
        const float theta = 3.14159265f * (static_cast<float>(i) + 0.5f) / kRings;
        const float phi = 6.2831853f * static_cast<float>(j) / kAround;
        surface.emplace_back(r * glm::vec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)));
      }
    const float rMax = std::max({r.x, r.y, r.z});
    int tight = 0;
    for (int k = 0; k < 300; ++k) {
      // Half near the surface, half up to 8 r_max away.
      const float reach = k % 2 == 0 ? 1.3f : 8.0f;
      glm::vec3 p = glm::vec3(u(random), u(random), u(random)) * rMax * reach;
      if (k % 2 == 0) p = p * 0.3f + r * glm::normalize(glm::vec3(u(random), u(random), u(random))) * 1.02f;
      float nearest = 1e30f;
      for (const glm::vec3& q : surface) nearest = std::min(nearest, glm::length(p - q));
      const float f = sdf::sdEllipsoid(p, r);
      if (f <= 0.0f) continue;  // inside: the sign is what counts
      ASSERT_LE(f, nearest + 1e-4f) << p.x << ", " << p.y << ", " << p.z;
      tight += f >= 0.99f * nearest - 6e-3f ? 1 : 0;
    }
    EXPECT_GT(tight, 30);
    // On each axis, outside: the distance to the tip exactly.
    for (int axis = 0; axis < 3; ++axis) {
      glm::vec3 p(0.0f);
      p[axis] = r[axis] + 0.5f;
      EXPECT_NEAR(sdf::sdEllipsoid(p, r), 0.5f, 0.5f * 0.01f) << axis;
    }
  }
}

using test::SceneErrors;

INSTANTIATE_TEST_SUITE_P(
    Sdf, SceneErrors,
    ::testing::Values(
        test::BadScene{"missing_radius", R"({"scene": {"type": "roundedBox", "halfSize": [1, 1, 1]}})",
                     R"(bad.json:1:11: roundedBox needs "radius" (a number))"},
        test::BadScene{"negative_radius",
                     R"({"scene": {"type": "cappedCone", "height": 1, "radiusBottom": 1, "radiusTop": -1}})",
                     "bad.json:1:79: cappedCone radiusTop must be >= 0, got -1"},
        test::BadScene{"zero_radius", R"({"scene": {"type": "cylinder", "radius": 0}})",
                     "bad.json:1:42: cylinder radius must be > 0, got 0"},
        test::BadScene{"short_half_size", R"({"scene": {"type": "hexagonalPrism", "halfSize": [1]}})",
                     "bad.json:1:50: hexagonalPrism halfSize must be an array of 2 numbers"},
        test::BadScene{"bad_key", R"({"scene": {"type": "octahedron", "sise": 1}})",
                     "bad.json:1:34: unknown key 'sise' in octahedron (did you mean 'size'?); "
                     "expected one of: type, name, material, translate, rotate, scale, size"},
        test::BadScene{"collinear_triangle",
                     "{\"scene\":\n  {\"type\": \"triangle\", \"a\": [0, 0, 0], \"b\": [1, 1, 1], \"c\": [2, 2, 2]}}",
                     "bad.json:2:3: triangle vertices a, b, c must not be collinear or coincide"},
        test::BadScene{"subtraction_of_three",
                     R"({"scene": {"type": "subtraction", "children": [{"type": "sphere", "radius": 1}, )"
                     R"({"type": "sphere", "radius": 1}, {"type": "sphere", "radius": 1}]}})",
                     "bad.json:1:47: subtraction takes exactly 2 children, got 3"},
        test::BadScene{"negative_smooth_radius",
                     R"({"scene": {"type": "smoothUnion", "radius": -0.5, "children": [{"type": "sphere", "radius": 1}]}})",
                     "bad.json:1:45: smoothUnion radius must be >= 0, got -0.5"},
        test::BadScene{"zero_onion_thickness",
                     R"({"scene": {"type": "onion", "thickness": 0, "children": [{"type": "sphere", "radius": 1}]}})",
                     "bad.json:1:42: onion thickness must be > 0, got 0"},
        test::BadScene{"round_of_two",
                     "{\"scene\": {\"type\": \"round\", \"radius\": 0.1,\n  \"children\": [{\"type\": \"sphere\", \"radius\": 1}, "
                     "{\"type\": \"box\", \"halfSize\": [1, 1, 1]}]}}",
                     "bad.json:2:15: round takes exactly 1 child, got 2"}),
    test::badSceneName);

}  // namespace
}  // namespace raymarch
