// Domain operators (elongate, repeat, mirror, symmetry, twist, bend, displace): known
// values, the declared Lipschitz bounds of the inexact ones, that their corrected distances
// never step over the surface, the generated GLSL of displacements, and their scene errors.
// The GPU/C++ agreement, bounds and 1-Lipschitz checks of every operator are in sdf_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gpu/embedded_shaders.h"
#include "gpu/program.h"
#include "render/gpu_scene.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "sdf/bounds.h"
#include "sdf/evaluate.h"
#include "support/gl_test.h"
#include "support/scene_errors.h"

namespace raymarch {
namespace {

render::GpuScene flatten(const std::string& node, const std::string& extra = "") {
  return render::flattenScene(
      scene::parseScene(R"({)" + extra + R"("scene": {)" + node + "}}", "domain.json"), 0.0);
}

glm::vec3 randomIn(std::mt19937& rng, glm::vec3 lo, glm::vec3 hi) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  return lo + (hi - lo) * glm::vec3(u(rng), u(rng), u(rng));
}

TEST(Domain, KnownValues) {
  const std::string sphere = R"("children": [{"type": "sphere", "radius": 0.5}])";
  // Elongating a sphere along x gives a capsule of half-length 1.
  const auto capsule = flatten(R"("type": "elongate", "amount": [1, 0, 0], )" + sphere);
  EXPECT_NEAR(sdf::distance(capsule, {0.7f, 2, 0}), 1.5f, 1e-6f);
  EXPECT_NEAR(sdf::distance(capsule, {3, 0, 0}), 1.5f, 1e-6f);
  // Repetition with period 2 on x, two cells each side: copies at -4 .. 4 only.
  const auto row = flatten(R"("type": "repeat", "period": [2, 0, 0], "limit": [2, 0, 0], )" + sphere);
  EXPECT_NEAR(sdf::distance(row, {4, 0.5f, 0}), 0.0f, 1e-6f);
  EXPECT_NEAR(sdf::distance(row, {6, 0, 0}), 1.5f, 1e-6f);
  EXPECT_NEAR(sdf::distance(row, {-3, 0, 0}), 0.5f, 1e-6f);
  const auto line = flatten(R"("type": "repeat", "period": [2, 0, 0], )" + sphere);
  EXPECT_NEAR(sdf::distance(line, {1000, 0.5f, 0}), 0.0f, 1e-5f);
  // Symmetry in x: the sphere at x = 1 appears at x = -1 too.
  const auto pair = flatten(
      R"("type": "symmetry", "axes": "x", "children": [{"type": "sphere", "radius": 0.5, "translate": [1, 0, 0]}])");
  EXPECT_NEAR(sdf::distance(pair, {-1, 0, 0}), -0.5f, 1e-6f);
  // Mirror in the plane x = 0.25 (normal +x): the negative side shows the positive side.
  const auto mirrored = flatten(
      R"("type": "mirror", "normal": [1, 0, 0], "offset": 0.25, "children": [{"type": "sphere", "radius": 0.5, "translate": [1, 0, 0]}])");
  EXPECT_NEAR(sdf::distance(mirrored, {-0.5f, 0, 0}), -0.5f, 1e-6f);
  // A twist leaves its axis alone; a displacement moves the surface by its value.
  const auto twisted = flatten(R"("type": "twist", "rate": 2, "children": [{"type": "box", "halfSize": [0.5, 2, 0.5]}])");
  // On the axis (r = 0) the bound still grows within the distance stepped: |g| = 0.5 gives
  // D = 2 |g| / (1 + sqrt(1 + 4 k |g|)).
  EXPECT_NEAR(sdf::evaluate(twisted, {0, 0.7f, 0}, true).distance, -0.5f, 1e-6f);
  EXPECT_NEAR(sdf::distance(twisted, {0, 0.7f, 0}), -1.0f / (1.0f + std::sqrt(5.0f)), 1e-6f);
  const auto bumped = flatten(
      R"("type": "displace", "expression": "0.25 * x", "lipschitz": 0.25, "maxAmount": 0.5, )" + sphere);
  // raw: |p| - 0.5 + 0.25 x at (1, 0, 0) = 0.75; divided by 1 + 0.25.
  EXPECT_NEAR(sdf::distance(bumped, {1, 0, 0}), 0.6f, 1e-6f);
  EXPECT_NEAR(sdf::evaluate(bumped, {1, 0, 0}, /*raw=*/true).distance, 0.75f, 1e-6f);
  // A domain's own transform applies to the warp's frame and scales the distance back.
  const auto scaled = flatten(R"("type": "elongate", "amount": [1, 0, 0], "scale": 2, "translate": [5, 0, 0], )" + sphere);
  EXPECT_NEAR(sdf::distance(scaled, {5, 3, 0}), 2.0f, 1e-5f);
}

// Axis-angle rotation: 90 degrees about z takes the box's long x side to y; an animated
// angle is an expression of t like any number; the same as the Euler form about one axis.
TEST(Domain, AxisAngleRotation) {
  const std::string box = R"("type": "box", "halfSize": [2, 0.5, 0.5], )";
  const auto turned = flatten(box + R"("rotate": {"axis": [0, 0, 3], "degrees": 90})");
  EXPECT_NEAR(sdf::distance(turned, {0, 2, 0}), 0.0f, 1e-5f);
  EXPECT_NEAR(sdf::distance(turned, {2, 0, 0}), 1.5f, 1e-5f);
  const auto euler = flatten(box + R"("rotate": [0, 0, 90])");
  const auto tilted = flatten(box + R"("rotate": {"axis": [1, 1, 0], "degrees": 40})");
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    const glm::vec3 p = randomIn(rng, glm::vec3(-3), glm::vec3(3));
    ASSERT_NEAR(sdf::distance(turned, p), sdf::distance(euler, p), 1e-5f);
    // Rotating about (1, 1, 0) leaves that axis's points where they were.
    const glm::vec3 onAxis = glm::vec3(1, 1, 0) * (p.x * 0.3f);
    const auto plain = flatten(box + R"("rotate": [0, 0, 0])");
    ASSERT_NEAR(sdf::distance(tilted, onAxis), sdf::distance(plain, onAxis), 1e-5f);
  }
  const scene::Scene animated = scene::parseScene(
      R"({"scene": {"type": "box", "halfSize": [2, 0.5, 0.5], "rotate": {"axis": [0, 0, 1], "degrees": "90 * t"}}})", "a.json");
  EXPECT_TRUE(animated.isAnimated());
  EXPECT_NEAR(sdf::distance(render::flattenScene(animated, 1.0), {0, 2, 0}), 0.0f, 1e-5f);
}

struct Inexact {
  const char* label;
  const char* node;
};

const std::vector<Inexact>& inexactCases() {
  static const std::vector<Inexact> all = {
      {"twist", R"("type": "twist", "rate": 3, "rotate": [10, 0, 20], "children": [
          {"type": "box", "halfSize": [0.8, 1, 0.25]}])"},
      {"bend", R"("type": "bend", "rate": 1.2, "translate": [0.2, 0, 0], "children": [
          {"type": "box", "halfSize": [1.5, 0.15, 0.3]}])"},
      {"displace", R"j("type": "displace", "expression": "0.1 * sin(12 * x) * cos(9 * y)",
          "lipschitz": 1.5, "maxAmount": 0.1, "children": [{"type": "torus", "majorRadius": 0.9, "minorRadius": 0.3}])j"},
      // The house pair of the reference images, where the raw blend overshot by 41% outside.
      {"chamferIntersection", R"("type": "chamferIntersection", "radius": 0.2, "children": [
          {"type": "box", "halfSize": [0.55, 0.55, 0.55]}, {"type": "sphere", "radius": 0.72}])"},
      {"roundIntersection", R"("type": "roundIntersection", "radius": 0.2, "children": [
          {"type": "box", "halfSize": [0.55, 0.55, 0.55]}, {"type": "sphere", "radius": 0.72}])"},
      {"roundUnion", R"("type": "roundUnion", "radius": 0.3, "children": [
          {"type": "box", "halfSize": [1, 0.2, 1]}, {"type": "box", "halfSize": [0.2, 1, 0.2]}])"},
      {"twistOfBend", R"("type": "twist", "rate": 1, "children": [{"type": "bend", "rate": 1,
          "children": [{"type": "box", "halfSize": [1, 0.2, 0.4]}]}])"},
  };
  return all;
}

class DomainInexact : public ::testing::TestWithParam<Inexact> {};

// The raw distance (before the node divides by its bound) is L-Lipschitz inside the box
// that lipschitzBounds reports L for.
TEST_P(DomainInexact, RawDistanceKeepsTheDeclaredBound) {
  const render::GpuScene gpu = flatten(GetParam().node);
  const float bound = sdf::lipschitzBounds(gpu).back();
  const sdf::Bounds box = sdf::nodeBounds(gpu).back();
  ASSERT_FALSE(box.infinite());
  EXPECT_GT(bound, 1.0f);
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, 1.0f);
  float steepest = 0.0f;
  for (int i = 0; i < 20000; ++i) {
    const glm::vec3 a = randomIn(rng, box.lo, box.hi);
    const glm::vec3 b = a + glm::vec3(n(rng), n(rng), n(rng)) * (i % 2 ? 1e-2f : 1e-3f);
    if (!box.contains(b)) continue;
    const float da = sdf::evaluate(gpu, a, true).distance, db = sdf::evaluate(gpu, b, true).distance;
    const float slope = std::abs(da - db) / glm::length(a - b);
    steepest = std::max(steepest, slope);
    ASSERT_LE(slope, bound * 1.001f + 1e-3f) << "pair " << i;
  }
  // The bound is not absurdly loose either: the steepest slope seen is within 4x of it.
  EXPECT_GT(steepest * 4.0f, bound) << "steepest " << steepest << ", bound " << bound;
}

// Where the corrected distance says d, no point within d has the other sign: a ray that
// steps by it cannot cross the surface.
TEST_P(DomainInexact, CorrectedDistanceNeverStepsOverTheSurface) {
  const render::GpuScene gpu = flatten(GetParam().node);
  const sdf::Bounds box = sdf::nodeBounds(gpu).back();
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0.0f, 1.0f);
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const glm::vec3 p = randomIn(rng, box.lo - 1.0f, box.hi + 1.0f);
    const float d = sdf::distance(gpu, p);
    if (std::abs(d) < 1e-4f) continue;
    for (int k = 0; k < 40; ++k) {
      glm::vec3 dir(n(rng), n(rng), n(rng));
      dir = glm::normalize(dir);
      const glm::vec3 q = p + dir * (std::abs(d) * (k % 2 ? 0.999f : 0.5f));
      const float raw = sdf::evaluate(gpu, q, true).distance;
      ASSERT_GE(raw * (d > 0 ? 1.0f : -1.0f), -1e-5f)
          << "from (" << p.x << ", " << p.y << ", " << p.z << ") d = " << d;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50000);
}

INSTANTIATE_TEST_SUITE_P(Domain, DomainInexact, ::testing::ValuesIn(inexactCases()),
                         [](const auto& param) { return std::string(param.param.label); });

TEST(Domain, LipschitzBoundsOfExactScenesAreOne) {
  const auto gpu = flatten(R"("type": "smoothUnion", "radius": 0.2, "children": [
      {"type": "repeat", "period": [1, 1, 0], "limit": [1, 1, 0], "children": [{"type": "sphere", "radius": 0.3}]},
      {"type": "mirror", "children": [{"type": "box", "halfSize": [0.2, 0.2, 0.2], "translate": [1, 0, 0]}]}])");
  for (float l : sdf::lipschitzBounds(gpu)) EXPECT_EQ(l, 1.0f);
  const auto twisted = flatten(R"("type": "twist", "rate": 2, "children": [{"type": "box", "halfSize": [0.3, 1, 0.4]}])");
  // r = |(0.3, 0.4)|, padded a little by the bounds
  EXPECT_NEAR(sdf::lipschitzBounds(twisted).back(), 1.0f + 2.0f * 0.5f, 1e-3f);
}

// A scene without displacements compiles exactly the shipped shaders/scene.lib.glsl.
TEST(Domain, SceneCodeOfAPlainSceneIsTheShippedDefault) {
  const scene::Scene s = scene::parseScene(R"({"scene": {"type": "sphere", "radius": 1}})", "plain.json");
  EXPECT_EQ(render::sceneShaderCode(s), std::string(gpu::embeddedShader("scene.lib.glsl")));
}

TEST(Domain, DisplacementGlslUsesParametersAndWholePowers) {
  const scene::Scene s = scene::parseScene(R"({"parameters": {"amp": {"default": 0.1, "min": 0, "max": 1}},
      "scene": {"type": "displace", "expression": "amp * x^2 - t", "lipschitz": 1, "maxAmount": 1,
                "children": [{"type": "sphere", "radius": 1}]}})",
                                           "d.json");
  const std::string code = render::sceneShaderCode(s);
  EXPECT_NE(code.find("if (index == 0u) return ((sceneVariables[1] * (p.x * p.x)) - sceneVariables[0]);"),
            std::string::npos)
      << code;
}

// Sliding a parameter that a displacement reads re-renders without a compile; editing the
// expression's text (the structure) compiles once.
TEST(Domain, DisplacementParameterChangeDoesNotRecompile) {
  test::glContext();
  scene::Scene s = scene::parseScene(R"j({"parameters": {"amp": {"default": 0.1, "min": 0, "max": 0.3}},
      "camera": {"position": [0, 0, 4], "lookAt": [0, 0, 0]},
      "scene": {"type": "displace", "expression": "amp * sin(8 * x) * sin(8 * y)", "lipschitz": 2.4,
                "maxAmount": 0.3, "children": [{"type": "sphere", "radius": 1}]}})j",
                                     "d.json");
  render::Renderer& renderer = test::renderer();
  renderer.resize(32, 32);
  renderer.uploadScene(s, 0.0);
  render::FrameInput frame{s.camera, s.sky, s.settings};
  renderer.render(frame);
  const std::vector<float> before = renderer.readSurface();
  const std::uint64_t compiles = gpu::Program::compileCount();
  s.parameters[0].value = 0.3f;
  renderer.uploadScene(s, 0.0);
  renderer.render(frame);
  EXPECT_EQ(gpu::Program::compileCount(), compiles);
  EXPECT_NE(renderer.readSurface(), before) << "the new amplitude must move the surface";
}

using test::SceneErrors;

INSTANTIATE_TEST_SUITE_P(
    Domain, SceneErrors,
    ::testing::Values(
        test::BadScene{"symmetry_bad_axis",
                       R"({"scene": {"type": "symmetry", "axes": "xw", "children": [{"type": "sphere", "radius": 1}]}})",
                       R"(bad.json:1:42: symmetry axes must be distinct letters of x, y, z, got "xw")"},
        test::BadScene{"symmetry_no_axes",
                       R"({"scene": {"type": "symmetry", "children": [{"type": "sphere", "radius": 1}]}})",
                       R"(bad.json:1:11: symmetry needs "axes": the axes to mirror, e.g. "x" or "xz")"},
        test::BadScene{"displace_without_bounds",
                       R"({"scene": {"type": "displace", "expression": "x", "children": [{"type": "sphere", "radius": 1}]}})",
                       R"(bad.json:1:11: displace needs "expression" (of x, y, z, t and parameters), "lipschitz" )"
                       R"((a bound of its gradient's length) and "maxAmount" (a bound of its absolute value))"},
        test::BadScene{"displace_unknown_variable",
                       R"({"scene": {"type": "displace", "expression": "0.1 * w", "lipschitz": 1, "maxAmount": 1, )"
                       R"("children": [{"type": "sphere", "radius": 1}]}})",
                       "bad.json:1:53: in displace expression: unknown variable 'w' (known: t, x, y, z)"},
        test::BadScene{"repeat_negative_period",
                       R"({"scene": {"type": "repeat", "period": [1, -1, 0], "children": [{"type": "sphere", "radius": 1}]}})",
                       "bad.json:1:44: repeat period must be >= 0, got -1"},
        test::BadScene{"mirror_zero_normal",
                       R"({"scene": {"type": "mirror", "normal": [0, 0, 0], "children": [{"type": "sphere", "radius": 1}]}})",
                       "bad.json:1:11: mirror normal has zero length"},
        test::BadScene{"twist_two_children",
                       R"({"scene": {"type": "twist", "rate": 1, "children": [{"type": "sphere", "radius": 1}, )"
                       R"({"type": "sphere", "radius": 1}]}})",
                       "bad.json:1:52: twist takes exactly 1 child, got 2"},
        test::BadScene{"rotate_zero_axis",
                       R"({"scene": {"type": "sphere", "radius": 1, "rotate": {"axis": [0, 0, 0], "degrees": 30}}})",
                       "bad.json:1:62: the rotation axis has zero length"},
        test::BadScene{"rotate_without_degrees",
                       R"({"scene": {"type": "sphere", "radius": 1, "rotate": {"axis": [0, 0, 1]}}})",
                       R"(bad.json:1:53: rotate as an object needs "axis" ([x, y, z]) and "degrees")"},
        test::BadScene{"twist_without_rate",
                       R"({"scene": {"type": "twist", "children": [{"type": "sphere", "radius": 1}]}})",
                       R"(bad.json:1:11: twist needs "rate" (a number))"}),
    test::badSceneName);

}  // namespace
}  // namespace raymarch
