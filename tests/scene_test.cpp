// The scene format: the reference scene loads as described, and each bad file gives the
// expected file:line:column message.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "render/gpu_scene.h"
#include "scene/camera_io.h"
#include "scene/scene.h"
#include "support/gl_test.h"
#include "support/scene_errors.h"

namespace raymarch {
namespace {

using scene::NodeType;

TEST(Scene, ThesisSceneHasTheReferenceObjects) {
  const scene::Scene scene = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  ASSERT_EQ(scene.root.type, NodeType::Union);
  ASSERT_EQ(scene.root.children.size(), 6u);
  const auto& morph = scene.root.children[2];
  EXPECT_EQ(morph.type, NodeType::Morph);
  // factor = sin(t)/2 + 0.5
  EXPECT_NEAR(scene.evaluate(morph.params[0], 1.0), std::sin(1.0) / 2 + 0.5, 1e-6);
  EXPECT_NEAR(scene.evaluate(morph.params[0], 0.0), 0.5, 1e-6);
  EXPECT_TRUE(scene.isAnimated());
  EXPECT_EQ(scene.lights.size(), 1u);
  EXPECT_FLOAT_EQ(scene.lights[0].attenuation.y, 0.009f);
  EXPECT_FLOAT_EQ(scene.settings.shadowK, 24.0f);
  EXPECT_EQ(scene.materials[scene.root.children[5].material].pattern, scene::PatternType::Checker);
}

TEST(Scene, FlatteningComposesTransformsAndChainsUnions) {
  const scene::Scene scene = scene::loadScene(test::sourcePath("scenes/thesis.json"));
  const render::GpuScene gpu = render::flattenScene(scene, 1.0);
  // Postfix: s s U  box s M U  torus U  capsule U  plane U (7 primitives, 1 morph, 5 unions).
  ASSERT_EQ(gpu.nodes.size(), 13u);
  EXPECT_LE(gpu.maxStackDepth, 3);
  // The morph's children carry the morph's translation (-5, 0, -10) in objectFromWorld.
  const render::GpuNode& box = gpu.nodes[3];
  EXPECT_EQ(box.header.x, render::kOpBox);
  EXPECT_FLOAT_EQ(box.objectFromWorld[0].w, 5.0f);
  EXPECT_FLOAT_EQ(box.objectFromWorld[2].w, 10.0f);
  const render::GpuNode& morph = gpu.nodes[5];
  EXPECT_EQ(morph.header.x, render::kOpMorph);
  EXPECT_NEAR(morph.p0.x, std::sin(1.0) / 2 + 0.5, 1e-6);
  // The torus is rotated 90 degrees about x: object y = world z - 10 (p.xzy up to sign).
  const render::GpuNode& torus = gpu.nodes[7];
  EXPECT_EQ(torus.header.x, render::kOpTorus);
  EXPECT_NEAR(std::abs(torus.objectFromWorld[1].z), 1.0f, 1e-6f);
}

TEST(Scene, ScaleDividesThePointAndMultipliesTheDistance) {
  const scene::Scene scene = scene::parseScene(
      R"({"scene": {"type": "sphere", "radius": 1, "scale": 2, "translate": [1, 0, 0]}})", "s.json");
  const render::GpuScene gpu = render::flattenScene(scene, 0.0);
  ASSERT_EQ(gpu.nodes.size(), 1u);
  EXPECT_FLOAT_EQ(gpu.nodes[0].extra.x, 2.0f);
  EXPECT_FLOAT_EQ(gpu.nodes[0].objectFromWorld[0].x, 0.5f);
  EXPECT_FLOAT_EQ(gpu.nodes[0].objectFromWorld[0].w, -0.5f);
}

using test::BadScene;
using test::SceneErrors;

TEST_P(SceneErrors, NameFileLineColumnAndWhatWasExpected) {
  const BadScene& bad = GetParam();
  try {
    render::flattenScene(scene::parseScene(bad.text, "bad.json"), 0.0);
    FAIL() << "no error for " << bad.text;
  } catch (const scene::SceneError& error) {
    EXPECT_STREQ(error.what(), bad.message);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scene, SceneErrors,
    ::testing::Values(
        BadScene{"syntax", "{\n  \"scene\": {\"type\": \"sphere\",}\n}",
                 "bad.json:2:29: trailing comma before '}'"},
        BadScene{"unknown_primitive", "{\"scene\": {\"type\": \"sphre\", \"radius\": 1}}",
                 "bad.json:1:20: unknown primitive or operator 'sphre' (did you mean 'sphere'?); "
                 "known: sphere, box, plane, torus, capsule, roundedBox, boxFrame, cappedTorus, link, "
                 "cylinder, cappedCylinder, roundedCylinder, cappedCone, roundCone, ellipsoid, "
                 "octahedron, pyramid, triangularPrism, hexagonalPrism, triangle, quad, segment, "
                 "mandelbulb, union, morph, intersection, subtraction, smoothUnion, smoothIntersection, "
                 "smoothSubtraction, chamferUnion, chamferIntersection, chamferSubtraction, roundUnion, "
                 "roundIntersection, roundSubtraction, onion, round, elongate, repeat, mirror, symmetry, twist, "
                 "bend, displace"},
        BadScene{"missing_scene", "{\"lights\": []}",
                 "bad.json:1:1: missing key 'scene': the SDF tree to render, e.g. \"scene\": "
                 "{\"type\": \"sphere\", \"radius\": 1}"},
        BadScene{"unknown_key", "{\"scene\": {\"type\": \"sphere\", \"radus\": 1}}",
                 "bad.json:1:30: unknown key 'radus' in sphere (did you mean 'radius'?); expected "
                 "one of: type, name, material, translate, rotate, scale, radius"},
        BadScene{"missing_field", "{\"scene\": {\"type\": \"box\"}}",
                 "bad.json:1:11: box needs \"halfSize\" (3 numbers)"},
        BadScene{"wrong_type", "{\"scene\": {\"type\": \"sphere\", \"radius\": [1]}}",
                 "bad.json:1:40: sphere radius must be a number or an expression string, got array"},
        BadScene{"out_of_range", "{\"scene\": {\"type\": \"sphere\", \"radius\": -2}}",
                 "bad.json:1:40: sphere radius must be > 0, got -2"},
        BadScene{"morph_children", "{\"scene\": {\"type\": \"morph\", \"factor\": 0.5, \"children\": [\n"
                                   "  {\"type\": \"sphere\", \"radius\": 1}]}}",
                 "bad.json:1:56: morph takes exactly 2 children, got 1"},
        BadScene{"undefined_material",
                 "{\"materials\": {\"green\": {}}, \"scene\": {\"type\": \"sphere\", \"radius\": 1, "
                 "\"material\": \"gren\"}}",
                 "bad.json:1:83: undefined material 'gren' (did you mean 'green'?); defined: default, green"},
        BadScene{"bad_expression", "{\"scene\": {\"type\": \"sphere\", \"radius\": \"1 + sine(t)\"}}",
                 "bad.json:1:45: in expression for sphere radius: unknown function 'sine' (did you "
                 "mean 'sin'?)"},
        BadScene{"bad_bounces", "{\"render\": {\"bounces\": 9}, \"scene\": {\"type\": \"sphere\", \"radius\": 1}}",
                 "bad.json:1:24: bounces must be in [0, 5], got 9"},
        BadScene{"bad_shadow_mode", "{\"render\": {\"shadows\": \"fuzzy\"}, \"scene\": {\"type\": \"sphere\", \"radius\": 1}}",
                 "bad.json:1:24: shadows must be \"soft\" or \"hard\", got \"fuzzy\""},
        BadScene{"bad_color", "{\"materials\": {\"m\": {\"color\": [1, 0]}}, \"scene\": {\"type\": \"sphere\", \"radius\": 1}}",
                 "bad.json:1:31: color must be an array of 3 numbers, got an array of 2"}),
    test::badSceneName);

TEST(Scene, ParametersFeedExpressionsAndChangeWithoutReparsing) {
  scene::Scene scene = scene::parseScene(R"({
    "parameters": { "size": { "default": 2, "min": 0.5, "max": 4 } },
    "scene": { "type": "sphere", "radius": "size * 0.5 + t" }
  })", "p.json");
  ASSERT_EQ(scene.parameters.size(), 1u);
  const scene::Number& radius = scene.root.params[0];
  EXPECT_FLOAT_EQ(scene.evaluate(radius, 0.0), 1.0f);
  scene.parameters[0].value = 3.0f;
  EXPECT_FLOAT_EQ(scene.evaluate(radius, 0.5), 2.0f);
  EXPECT_EQ(render::flattenScene(scene, 0.5).nodes[0].p0.x, 2.0f);
  EXPECT_EQ(scene.findParameter("size"), 0);
  EXPECT_EQ(scene.findParameter("nope"), -1);
}

TEST(Scene, ParameterErrors) {
  auto message = [](const std::string& text) {
    try {
      scene::parseScene(text, "p.json");
    } catch (const scene::SceneError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(R"({"parameters": {"r": {"default": 5, "min": 0, "max": 2}}, "scene": {"type": "sphere", "radius": 1}})"),
            "p.json:1:34: parameter 'r' default must be in [0, 2], got 5");
  EXPECT_EQ(message(R"({"parameters": {"t": {"default": 1, "min": 0, "max": 2}}, "scene": {"type": "sphere", "radius": 1}})"),
            "p.json:1:17: 't' is reserved in expressions; choose another parameter name");
  EXPECT_EQ(message(R"({"parameters": {"r": {"default": 1}}, "scene": {"type": "sphere", "radius": 1}})"),
            "p.json:1:22: parameter 'r' needs \"default\", \"min\" and \"max\" (the slider's range)");
  EXPECT_EQ(message(R"({"parameters": {"r": {"default": 1, "min": 0, "max": 2}}, "scene": {"type": "sphere", "radius": "q + 1"}})"),
            "p.json:1:98: in expression for sphere radius: unknown variable 'q' (known: t, r)");
}

TEST(Scene, TooDeepATreeIsAnError) {
  std::string text = "{\"scene\": ";
  // Right-nested unions of two children: each level keeps one value on the stack.
  for (int i = 0; i < 20; ++i) text += "{\"type\": \"union\", \"children\": [{\"type\": \"sphere\", \"radius\": 1}, ";
  text += "{\"type\": \"sphere\", \"radius\": 1}";
  for (int i = 0; i < 20; ++i) text += "]}";
  text += "}";
  const scene::Scene scene = scene::parseScene(text, "deep.json");
  EXPECT_THROW(render::flattenScene(scene, 0.0), scene::SceneError);
}

TEST(Scene, EveryExampleSceneLoadsAndFlattens) {
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::sourcePath("scenes"))) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const scene::Scene scene = scene::loadScene(entry.path().string());
    EXPECT_FALSE(render::flattenScene(scene, 1.0).nodes.empty());
    ++scenes;
  }
  EXPECT_GE(scenes, 3);
}

TEST(Scene, CameraJsonRoundTripsAndReplacesOnlyTheCamera) {
  scene::Camera camera;
  camera.position = glm::vec3(1.5f, -2, 3);
  camera.forward = glm::normalize(glm::vec3(0.2f, -0.1f, -1));
  camera.focalLength = 1.25f;
  const scene::Camera back = scene::parseCamera(scene::cameraToJson(camera), scene::Camera{});
  EXPECT_NEAR(glm::length(back.position - camera.position), 0.0f, 1e-5f);
  EXPECT_NEAR(glm::dot(back.forward, camera.forward), 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(back.focalLength, 1.25f);

  const std::string text = "// keep me\n{\n  \"camera\": { \"position\": [0, 0, 0] }, // and me\n"
                           "  \"scene\": {\"type\": \"sphere\", \"radius\": 1}\n}\n";
  const std::string edited = scene::replaceCamera(text, "c.json", camera);
  EXPECT_NE(edited.find("// keep me"), std::string::npos);
  EXPECT_NE(edited.find("// and me"), std::string::npos);
  EXPECT_NEAR(scene::parseScene(edited, "c.json").camera.position.x, 1.5f, 1e-5f);
  // A file with no camera gets one.
  const std::string inserted = scene::replaceCamera("{\"scene\": {\"type\": \"sphere\", \"radius\": 1}}", "c.json", camera);
  EXPECT_NEAR(scene::parseScene(inserted, "c.json").camera.position.z, 3.0f, 1e-5f);
  // A bad --camera names where.
  try {
    scene::parseCamera("{\"position\": [1, 2]}", scene::Camera{});
    FAIL();
  } catch (const scene::SceneError& error) {
    EXPECT_STREQ(error.what(), "--camera:1:14: position must be an array of 3 numbers, got an array of 2");
  }
}

TEST(Scene, MissingFileNamesThePath) {
  try {
    scene::loadScene("/nonexistent/x.json");
    FAIL();
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("cannot open scene file '/nonexistent/x.json'"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace raymarch
