// The scene format: the reference scene loads as described, and each bad file gives the
// expected file:line:column message.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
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
  EXPECT_FLOAT_EQ(scene.settings.hitFootprint, render::kFootprintHitShare);  // not in the file: the default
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
        BadScene{"bad_hit_footprint", "{\"render\": {\"hitFootprint\": -0.5}, \"scene\": {\"type\": \"sphere\", \"radius\": 1}}",
                 "bad.json:1:29: hitFootprint must be in [0, 2], got -0.5"},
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

// A wide chain of unions (nested, each with its own transform and some with a material)
// over the parts the flattening meets: primitives, smooth unions (members with guards and
// blend data), a subtraction, a repeat domain, a number that depends on t and a parameter, a
// smooth union with a floor. `bad`: two zero-length plane normals, the first at member `bad`.
std::string wideChainScene(int groups, int bad = -1) {
  std::string text = R"({"parameters": {"r": {"default": 0.3, "min": 0.1, "max": 1}},
    "materials": {"red": {"color": [1, 0, 0]}, "blue": {"color": [0, 0, 1]}},
    "scene": {"type": "union", "children": [{"type": "plane", "normal": [0, 1, 0], "offset": 0})";
  int member = 0;
  for (int g = 0; g < groups; ++g) {
    text += ", {\"type\": \"union\", \"translate\": [" + std::to_string(g * 3) + ", 0, 1], \"rotate\": [0, " +
            std::to_string(g * 7) + ", 0], \"scale\": " + (g % 3 == 0 ? "1.5" : "1") +
            (g % 2 ? ", \"material\": \"red\"" : "") + ", \"children\": [";
    for (int k = 0; k < 6; ++k) {
      if (k) text += ", ";
      text += "{\"type\": \"union\", \"translate\": [0, " + std::to_string(k) + ", 0], \"children\": [";
      for (int j = 0; j < 5; ++j, ++member) {
        if (j) text += ", ";
        const std::string at = "\"translate\": [" + std::to_string(j) + ", 1, 0]";
        if (bad >= 0 && (member == bad || member == bad + 7))
          text += "{\"type\": \"plane\", \"normal\": [0, 0, 0], \"offset\": 0}";
        else if (j == 0)
          text += "{\"type\": \"smoothUnion\", \"radius\": 0.2, " + at + ", \"children\": [{\"type\": \"sphere\", "
                  "\"radius\": \"r + 0.1 * sin(t)\"}, {\"type\": \"box\", \"halfSize\": [0.3, 0.2, 0.4], \"translate\": "
                  "[0.3, 0, 0]}, {\"type\": \"sphere\", \"radius\": 0.2}, {\"type\": \"torus\", \"majorRadius\": 0.4, \"minorRadius\": 0.1}]}";
        else if (j == 1)
          text += "{\"type\": \"subtraction\", " + at + ", \"material\": \"blue\", \"children\": [{\"type\": \"box\", "
                  "\"halfSize\": [0.4, 0.4, 0.4]}, {\"type\": \"sphere\", \"radius\": 0.5}]}";
        else if (j == 2)
          text += "{\"type\": \"repeat\", \"period\": [2, 0, 0], \"limit\": [2, 0, 0], " + at +
                  ", \"children\": [{\"type\": \"sphere\", \"radius\": 0.3}]}";
        else
          text += "{\"type\": \"capsule\", \"a\": [0, 0, 0], \"b\": [0, 1, 0], \"radius\": 0.2, " + at + "}";
      }
      text += "]}";
    }
    text += "]}";
  }
  // The floor that shapes melt into: a smooth union member with one plane.
  text += R"(, {"type": "smoothUnion", "radius": 0.5, "children": [{"type": "plane", "normal": [0, 1, 0], "offset": -2},
    {"type": "sphere", "radius": 1, "translate": [0, -1, 0]}]}]}})";
  return text;
}

// The flattening on several threads (FlattenOptions::threads) gives one thread's records, to
// the byte, and its members, for the members' grid's options and the naive walk's.
TEST(Scene, FlatteningOnThreadsGivesOneThreadsRecords) {
  const scene::Scene scene = scene::parseScene(wideChainScene(40), "wide.json");
  for (const bool guards : {true, false}) {
    SCOPED_TRACE(guards ? "guards" : "naive");
    render::FlattenOptions options;
    options.guards = guards;
    options.hierarchy = false;
    const render::GpuScene one = render::flattenScene(scene, 0.7, options);
    EXPECT_GT(one.nodes.size(), 2000u);
    for (const int threads : {2, 3, 8}) {
      SCOPED_TRACE(threads);
      options.threads = threads;
      render::GpuScene many;
      render::flattenScene(scene, 0.7, options, many);
      render::flattenScene(scene, 0.7, options, many);  // into the last build's lists
      ASSERT_EQ(many.nodes.size(), one.nodes.size());
      EXPECT_EQ(std::memcmp(many.nodes.data(), one.nodes.data(), one.nodes.size() * sizeof(render::GpuNode)), 0);
      EXPECT_EQ(many.maxStackDepth, one.maxStackDepth);
      ASSERT_EQ(many.members.size(), one.members.size());
      EXPECT_EQ(one.members.size(), guards ? 40u * 6u * 5u + 2u : 0u);
      int blends = 0;
      for (size_t i = 0; i < one.members.size(); ++i) {
        const render::GpuMember &a = one.members[i], &b = many.members[i];
        EXPECT_EQ(a.begin, b.begin);
        EXPECT_EQ(a.end, b.end);
        EXPECT_EQ(a.lo, b.lo);
        EXPECT_EQ(a.hi, b.hi);
        EXPECT_EQ(a.slack, b.slack);
        EXPECT_EQ(a.stretch, b.stretch);
        EXPECT_EQ(a.blend.found, b.blend.found);
        EXPECT_EQ(a.blend.plane, b.blend.plane);
        blends += a.blend.found;
      }
      EXPECT_EQ(blends, guards ? 1 : 0);
    }
  }
  // Bad input: the first bad number's error, as one thread gives it.
  const scene::Scene bad = scene::parseScene(wideChainScene(40, 601), "bad.json");
  std::string expected;
  try {
    render::flattenScene(bad, 0.0, render::FlattenOptions{.guards = true, .hierarchy = false});
  } catch (const scene::SceneError& error) {
    expected = error.what();
  }
  EXPECT_NE(expected.find("plane normal has zero length"), std::string::npos) << expected;
  for (const int threads : {2, 4}) {
    try {
      render::flattenScene(bad, 0.0, render::FlattenOptions{.guards = true, .hierarchy = false, .threads = threads});
      ADD_FAILURE() << "no error on " << threads << " threads";
    } catch (const scene::SceneError& error) {
      EXPECT_EQ(error.what(), expected);
    }
  }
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
