// Custom GLSL functions: a scene-defined shape renders like the built-in it reimplements,
// inline or from a file, with its parameters as buffer data (no recompile); a GLSL error
// names the scene-file line; the C++ evaluator refuses with the function's position; the
// declared Lipschitz bound and bounds are honoured; the scene errors.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "gpu/program.h"
#include "render/camera.h"
#include "render/gpu_scene.h"
#include "render/point_evaluator.h"
#include "scene/scene.h"
#include "sdf/bounds.h"
#include "sdf/evaluate.h"
#include "support/gl_test.h"
#include "support/scene_errors.h"

namespace raymarch {
namespace {

// `blob` is the sphere written as GLSL, its radius a parameter.
const std::string kBlob = R"("functions": {"blob": {
    "glsl": ["float blob(vec3 p, float radius) {",
             "  return length(p) - radius;",
             "}"],
    "parameters": {"radius": 1}, "bounds": [1.5, 1.5, 1.5]}},)";

std::vector<glm::vec3> randomPoints(int count) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<glm::vec3> points(static_cast<size_t>(count));
  for (glm::vec3& p : points) p = glm::vec3(u(rng), u(rng), u(rng));
  return points;
}

TEST(CustomFunction, ShaderEvaluatesItAtEveryPoint) {
  test::glContext();
  const scene::Scene s = scene::parseScene(
      "{" + kBlob + R"("scene": {"type": "blob", "radius": 1.25, "translate": [0.5, 0, -0.25], "scale": 1.5}})",
      "blob.json");
  const render::GpuScene gpu = render::flattenScene(s, 0.0);
  render::PointEvaluator evaluator;
  const std::vector<glm::vec3> points = randomPoints(2000);
  const std::vector<render::PointResult> results = evaluator.evaluate(gpu, points);
  for (size_t i = 0; i < points.size(); ++i) {
    const float expected = glm::length(points[i] - glm::vec3(0.5f, 0, -0.25f)) - 1.25f * 1.5f;
    ASSERT_NEAR(results[i].distance, expected, 1e-4f * std::max(1.0f, std::abs(expected)));
  }
}

// Rendered, the custom sphere's surface is the closed-form ray-sphere intersection.
TEST(CustomFunction, RendersTheClosedFormSurface) {
  test::ExactHits exact;  // the closed form at the scene's hitEpsilon (test::exact)
  const scene::Scene s = scene::parseScene("{" + kBlob + R"("camera": {"position": [0, 1, 4], "lookAt": [0, 0, 0], "fovDegrees": 25},
      "render": {"aa": false, "bounces": 0}, "scene": {"type": "blob", "radius": 0.8}})",
                                           "c.json");
  const int w = 40, h = 30;
  const test::Frame f = test::renderScene(s, w, h, 0.0);
  int hits = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec3 d = render::cameraRayDirection(s.camera, w, h, x + 0.5f, y + 0.5f);
      const glm::vec3 o = s.camera.position;
      const float b = glm::dot(o, d), c = glm::dot(o, o) - 0.64f, disc = b * b - c;
      const float t = f.surface[(static_cast<size_t>(y) * w + x) * 4 + 3];
      if (disc < 0.01f) {  // clear misses (grazing rays excluded)
        if (disc < -0.01f) {
          ASSERT_LT(t, 0.0f) << x << ", " << y;
        }
        continue;
      }
      ASSERT_NEAR(t, -b - std::sqrt(disc), 1e-3f) << x << ", " << y;
      ++hits;
    }
  EXPECT_GT(hits, 100);
}

TEST(CustomFunction, ReadsItsCodeFromAFileNextToTheScene) {
  test::glContext();
  std::ofstream(test::outputPath("ring.glsl")) << "// a torus in the xz plane\n"
                                                  "float ring(vec3 p, float major, float minor) {\n"
                                                  "  return length(vec2(length(p.xz) - major, p.y)) - minor;\n"
                                                  "}\n";
  std::ofstream(test::outputPath("ring.json"))
      << R"({"functions": {"ring": {"file": "ring.glsl", "parameters": {"major": 1, "minor": 0.25}}},
             "scene": {"type": "ring", "minor": 0.3}})";
  const scene::Scene s = scene::loadScene(test::outputPath("ring.json"));
  render::PointEvaluator evaluator;
  const std::vector<render::PointResult> r = evaluator.evaluate(render::flattenScene(s, 0.0), {{1, 0, 0}, {0, 2, 0}});
  EXPECT_NEAR(r[0].distance, -0.3f, 1e-5f);
  EXPECT_NEAR(r[1].distance, std::sqrt(5.0f) - 0.3f, 1e-5f);
}

TEST(CustomFunction, ParameterChangeDoesNotRecompile) {
  test::ExactHits exact;  // the closed form at the scene's hitEpsilon (test::exact)
  test::glContext();
  scene::Scene s = scene::parseScene("{" + kBlob + R"("parameters": {"r": {"default": 0.5, "min": 0.1, "max": 1}},
      "camera": {"position": [0, 0, 4], "lookAt": [0, 0, 0]}, "render": {"aa": false},
      "scene": {"type": "blob", "radius": "r"}})",
                                     "p.json");
  render::Renderer& renderer = test::renderer();
  renderer.resize(24, 24);
  renderer.uploadScene(s, 0.0);
  renderer.render({s.camera, s.sky, s.settings});
  // Counted after the first frame: with pass programs (a GPU's default) each pass's program
  // compiles at its first frame.
  const std::uint64_t compiles = gpu::Program::compileCount();
  const float before = renderer.surfaceAt(12, 12).w;
  s.parameters[0].value = 1.0f;
  renderer.uploadScene(s, 0.0);
  renderer.render({s.camera, s.sky, s.settings});
  EXPECT_EQ(gpu::Program::compileCount(), compiles);
  // Along the pixel's ray, at distance h = 4 sin(angle) from the sphere's centre, the hit
  // moves from t = 4 cos - sqrt(0.25 - h^2) to 4 cos - sqrt(1 - h^2).
  const glm::vec3 d = render::cameraRayDirection(s.camera, 24, 24, 12.5f, 12.5f);
  const float h2 = 16.0f * (1.0f - d.z * d.z);
  EXPECT_NEAR(before - renderer.surfaceAt(12, 12).w, std::sqrt(1.0f - h2) - std::sqrt(0.25f - h2), 2e-3f)
      << "the sphere grew by 0.5";
}

// The third line of the function (line 4 of the file) calls an undefined function: the
// error names bad.json:4 and the function.
TEST(CustomFunction, GlslErrorNamesTheSceneFileLine) {
  test::glContext();
  const scene::Scene s = scene::parseScene(R"({"functions": {"wobble": {"glsl": [
      "float wobble(vec3 p) {",
      "  float r = length(p);",
      "  return r - 1.0 + noSuchFunction(p);",
      "}"]}},
    "scene": {"type": "wobble"}})",
                                           "bad.json");
  render::Renderer& renderer = test::renderer();
  const scene::Scene good =
      scene::parseScene("{" + kBlob + R"("scene": {"type": "blob", "translate": [0, 0, -4]}})", "good.json");
  renderer.resize(8, 8);
  renderer.uploadScene(good, 0.0);
  renderer.render({good.camera, good.sky, good.settings});  // every pass's program (pass programs: at its first frame)
  try {
    renderer.uploadScene(s, 0.0);
    FAIL() << "expected a compile error";
  } catch (const gpu::ShaderError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("bad.json:4: in GLSL function 'wobble': ", 0), 0u) << message;
    EXPECT_NE(message.find("noSuchFunction"), std::string::npos) << message;
  }
  // The renderer keeps its last good program: the good scene needs no compile.
  const std::uint64_t compiles = gpu::Program::compileCount();
  renderer.uploadScene(good, 0.0);
  renderer.render({good.camera, good.sky, good.settings});
  EXPECT_EQ(gpu::Program::compileCount(), compiles);
  EXPECT_GT(renderer.surfaceAt(4, 4).w, 0.0f);
}

TEST(CustomFunction, CppEvaluatorRefusesWithThePosition) {
  const scene::Scene s = scene::parseScene("{\n" + kBlob + R"("scene": {"type": "blob"}})", "blob.json");
  try {
    sdf::distance(render::flattenScene(s, 0.0), glm::vec3(0));
    FAIL() << "expected CpuUnsupported";
  } catch (const sdf::CpuUnsupported& e) {
    EXPECT_STREQ(e.what(),
                 "blob.json:2:15: function 'blob' is GLSL: it runs only in the shader, and the C++ "
                 "evaluator cannot evaluate it");
  }
}

TEST(CustomFunction, DeclaredBoundsAndLipschitz) {
  const scene::Scene s = scene::parseScene(R"({"functions": {"steep": {
      "glsl": "float steep(vec3 p) { return 3.0 * (length(p) - 1.0); }", "lipschitz": 3, "bounds": [1, 2, 1]}},
    "scene": {"type": "steep", "translate": [5, 0, 0]}})",
                                           "s.json");
  const render::GpuScene gpu = render::flattenScene(s, 0.0);
  const sdf::Bounds b = sdf::nodeBounds(gpu).back();
  EXPECT_NEAR(b.lo.x, 4.0f, 1e-3f);
  EXPECT_NEAR(b.hi.y, 2.0f, 1e-3f);
  EXPECT_EQ(sdf::lipschitzBounds(gpu).back(), 3.0f);
  // The shader divides by the bound: the steep sphere reads as an exact one.
  test::glContext();
  render::PointEvaluator evaluator;
  EXPECT_NEAR(evaluator.evaluate(gpu, {{8, 0, 0}})[0].distance, 2.0f, 1e-5f);
  const scene::Scene unbounded =
      scene::parseScene(R"({"functions": {"f": {"glsl": "float f(vec3 p) { return p.y; }"}}, "scene": {"type": "f"}})", "u.json");
  EXPECT_TRUE(sdf::nodeBounds(render::flattenScene(unbounded, 0.0)).back().infinite());
}

using test::SceneErrors;

INSTANTIATE_TEST_SUITE_P(
    CustomFunction, SceneErrors,
    ::testing::Values(
        test::BadScene{"no_code", R"({"functions": {"f": {"parameters": {}}}, "scene": {"type": "sphere", "radius": 1}})",
                       R"(bad.json:1:21: function 'f' needs either "glsl" (the code: a string or an array of lines) )"
                       R"(or "file" (a .glsl file next to the scene))"},
        test::BadScene{"code_without_the_function",
                       R"({"functions": {"f": {"glsl": "float g(vec3 p) { return 0.0; }"}}, "scene": {"type": "f"}})",
                       "bad.json:1:30: function 'f' must define float f(vec3 p, ...) in its code"},
        test::BadScene{"builtin_name",
                       R"({"functions": {"sphere": {"glsl": "float sphere(vec3 p) { return 0.0; }"}}, "scene": {"type": "sphere"}})",
                       "bad.json:1:16: function 'sphere' has the name of a built-in node type"},
        test::BadScene{"bad_bounds",
                       R"({"functions": {"f": {"glsl": "float f(vec3 p) { return 0.0; }", "bounds": [1, 0, 1]}}, "scene": {"type": "f"}})",
                       "bad.json:1:75: function 'f' bounds (the half-size of a box about the origin) must be > 0"},
        test::BadScene{"missing_file",
                       R"({"functions": {"f": {"file": "no_such.glsl"}}, "scene": {"type": "f"}})",
                       "bad.json:1:30: cannot open 'no_such.glsl': No such file or directory"},
        test::BadScene{"unknown_parameter",
                       R"({"functions": {"f": {"glsl": "float f(vec3 p, float size) { return 0.0; }", "parameters": {"size": 1}}}, )"
                       R"("scene": {"type": "f", "sise": 2}})",
                       "bad.json:1:129: unknown key 'sise' in f (did you mean 'size'?); expected one of: type, "
                       "name, material, translate, rotate, scale, size"},
        test::BadScene{"unknown_type_lists_functions",
                       R"({"functions": {"blobby": {"glsl": "float blobby(vec3 p) { return 0.0; }"}}, "scene": {"type": "blobb"}})",
                       "bad.json:1:95: unknown primitive or operator 'blobb' (did you mean 'blobby'?); known: sphere, "
                       "box, plane, torus, capsule, roundedBox, boxFrame, cappedTorus, link, cylinder, cappedCylinder, "
                       "roundedCylinder, cappedCone, roundCone, ellipsoid, octahedron, pyramid, triangularPrism, "
                       "hexagonalPrism, triangle, quad, segment, mandelbulb, union, morph, intersection, subtraction, "
                       "smoothUnion, smoothIntersection, smoothSubtraction, chamferUnion, chamferIntersection, "
                       "chamferSubtraction, roundUnion, roundIntersection, roundSubtraction, onion, round, elongate, "
                       "repeat, mirror, symmetry, twist, bend, displace, blobby"}),
    test::badSceneName);

}  // namespace
}  // namespace raymarch
