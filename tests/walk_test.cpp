// The scene walk as the shader runs it (src/render/walk_code.h): small scenes' trees compiled
// into straight-line GLSL give the interpreter's distances, images and work counts, the code
// depends on the structure only (a moved or resized primitive compiles nothing), the
// interpreter trimmed to a scene's opcodes gives the full one's image, and the main shader
// keeps the scene walk's copies few (each is the whole walk in the compiled program).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "gpu/embedded_shaders.h"
#include "gpu/program.h"
#include "render/gpu_scene.h"
#include "render/renderer.h"
#include "render/walk_code.h"
#include "scene/generate.h"
#include "scene/scene.h"
#include "support/gl_test.h"

namespace raymarch {
namespace {

std::string file(const char* path) {
  std::ifstream in(test::sourcePath(path));
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every kind of record: guards (nested), a domain of each kind but displace, smooth, chamfer
// and round blends, subtraction, intersection, onion and round, a morph, a wide union.
constexpr const char* kEveryRecord = R"({
  "camera": {"position": [0, 2.5, 7], "lookAt": [0, 0.3, 0]},
  "materials": {"red": {"color": [0.9, 0.2, 0.2]}, "blue": {"color": [0.2, 0.3, 0.9], "reflectivity": 0.3}},
  "scene": {"type": "union", "children": [
    {"type": "plane", "normal": [0, 1, 0], "offset": -1},
    {"type": "union", "material": "red", "translate": [-2, 0, 0], "children": [
      {"type": "subtraction", "children": [
        {"type": "roundedBox", "halfSize": [0.6, 0.6, 0.6], "radius": 0.1},
        {"type": "sphere", "radius": 0.75}]},
      {"type": "smoothUnion", "radius": 0.3, "translate": [0, 1.2, 0], "children": [
        {"type": "sphere", "radius": 0.3}, {"type": "torus", "majorRadius": 0.4, "minorRadius": 0.1}]},
      {"type": "onion", "thickness": 0.05, "translate": [0, -0.6, 1], "children": [
        {"type": "capsule", "a": [-0.3, 0, 0], "b": [0.3, 0, 0], "radius": 0.2}]}]},
    {"type": "twist", "rate": 1.5, "material": "blue", "children": [
      {"type": "box", "halfSize": [0.3, 0.9, 0.3]}]},
    {"type": "repeat", "period": [0.7, 0, 0], "limit": [1, 0, 0], "translate": [2.2, -0.6, 0], "children": [
      {"type": "chamferUnion", "radius": 0.1, "children": [
        {"type": "octahedron", "size": 0.3}, {"type": "cappedCylinder", "height": 0.2, "radius": 0.15}]}]},
    {"type": "round", "radius": 0.05, "translate": [0, -0.5, 2], "children": [
      {"type": "intersection", "children": [
        {"type": "box", "halfSize": [0.4, 0.4, 0.4]}, {"type": "sphere", "radius": 0.5}]}]},
    {"type": "morph", "factor": 0.4, "translate": [2, 1, -1], "children": [
      {"type": "box", "halfSize": [0.4, 0.4, 0.4]}, {"type": "sphere", "radius": 0.5}]},
    {"type": "roundSubtraction", "radius": 0.1, "translate": [-1, 1.5, -1], "children": [
      {"type": "box", "halfSize": [0.4, 0.4, 0.4]}, {"type": "ellipsoid", "radii": [0.2, 0.6, 0.2]}]}]}})";

struct Rendered {
  std::vector<float> color;
  std::vector<float> surface;
  render::FrameStats stats;
  bool compiled = false;
};

Rendered render(const scene::Scene& s, bool compiledWalk, int w, int h) {
  render::Renderer& r = test::renderer();
  render::Acceleration acceleration = test::exact();
  acceleration.compiledWalk = compiledWalk;
  acceleration.grid = false;  // the interpreter on the whole tree, as the compiled walk has it
  acceleration.gridLarge = false;
  // The same march for both: the tree walk's hierarchy finds no ground plane.
  acceleration.planeMarch = false;
  // The same records for every ray: the interpreter has no source skip.
  acceleration.sourceSkip = false;
  r.setAcceleration(acceleration);
  r.resize(w, h);
  r.uploadScene(s, 0.0);
  r.render({s.camera, s.sky, s.settings});
  Rendered out{r.readColor(), r.readSurface(), r.lastStats(), r.walkCompiled()};
  r.setAccelerated(true);
  return out;
}

double largestDifference(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(a[i] - b[i])));
  return worst;
}

// The compiled walk against the interpreter on the same records (no union wide enough for
// the hierarchy here): the surface image (normal and ray distance of every pixel), the
// colours and the work counts match to float rounding.
TEST(Walk, CompiledWalkGivesTheInterpretersImageAndWork) {
  test::glContext();
  const scene::Scene s = scene::parseScene(kEveryRecord, "every.json");
  // The interpreter on the records the compiled walk gets: the scene is small, so compiling
  // is the default; with it off the renderer interprets, with the hierarchy (no wide union
  // here, so the records are the same).
  const Rendered compiled = render(s, true, 48, 36);
  const Rendered interpreted = render(s, false, 48, 36);
  EXPECT_TRUE(compiled.compiled);
  EXPECT_FALSE(interpreted.compiled);
  EXPECT_LE(largestDifference(compiled.surface, interpreted.surface), 1e-4);
  EXPECT_LE(largestDifference(compiled.color, interpreted.color), 1.0 / 255.0);
  // The same records, so the same work, up to the few rays whose steps the float rounding of
  // the two programs moves.
  EXPECT_NEAR(compiled.stats.meanPrimitivesPerPixel, interpreted.stats.meanPrimitivesPerPixel,
              0.02 * interpreted.stats.meanPrimitivesPerPixel);
  EXPECT_NEAR(compiled.stats.meanEvaluationsPerPixel, interpreted.stats.meanEvaluationsPerPixel,
              0.02 * interpreted.stats.meanEvaluationsPerPixel);
  int hits = 0;
  for (size_t i = 3; i < compiled.surface.size(); i += 4) hits += compiled.surface[i] > 0.0f;
  EXPECT_GT(hits, 48 * 36 / 2) << "the scene must fill the frame for the comparison to mean much";
}

// The gallery (23 primitives in one union, no hierarchy in the compiled walk) and the thesis
// scene compile their walks and keep the naive image.
TEST(Walk, CompiledWalkKeepsTheNaiveImageOfTheShippedScenes) {
  test::glContext();
  for (const char* path : {"scenes/gallery.json", "scenes/thesis.json", "scenes/csg.json"}) {
    const scene::Scene s = scene::parseScene(file(path), path);
    render::Renderer& r = test::renderer();
    r.resize(40, 30);
    r.setAccelerated(false);
    r.uploadScene(s, 1.0);
    render::RenderSettings settings = s.settings;
    settings.supersample = false;
    r.render({s.camera, s.sky, settings});
    const std::vector<float> naive = r.readColor();
    r.setAcceleration(test::exact());
    r.uploadScene(s, 1.0);
    EXPECT_TRUE(r.walkCompiled()) << path;
    r.render({s.camera, s.sky, settings});
    const std::vector<float> fast = r.readColor();
    int differ = 0;
    for (size_t i = 0; i < naive.size(); ++i) differ += std::abs(naive[i] - fast[i]) > 3.0f / 255.0f;
    EXPECT_LE(differ, static_cast<int>(naive.size() / 66)) << path;  // 1.5%, as the acceleration tests
  }
  test::renderer().setAccelerated(true);
}

// Above kCompiledWalkMaxPrimitives the renderer interprets (with the union hierarchy).
TEST(Walk, LargeScenesAreInterpreted) {
  test::glContext();
  std::string children = R"({"type": "plane", "normal": [0, 1, 0], "offset": -1})";
  for (int i = 0; i < render::kCompiledWalkMaxPrimitives; ++i)
    children += R"(, {"type": "sphere", "radius": 0.1, "translate": [)" + std::to_string(0.3 * (i % 8) - 1) +
                ", 0, " + std::to_string(-0.3 * (i / 8)) + "]}";
  const scene::Scene s = scene::parseScene(R"({"scene": {"type": "union", "children": [)" + children + "]}}", "many.json");
  render::Renderer& r = test::renderer();
  r.resize(8, 8);
  r.setAccelerated(true);
  r.uploadScene(s, 0.0);
  EXPECT_FALSE(r.walkCompiled());
}

// The top-level union's convex members (render::convexMembers, the source skip): of the scene
// with every kind of record, the rounded intersection of a box and a sphere and the morph of
// the two, nothing else (not the plane, the subtraction, the smooth union, the onion, the
// twisted box or the repeated blend); each with its primitives' records, and in the compiled
// code a skip of each and the lookup of each primitive's member.
TEST(Walk, ConvexMembersAreTheTopLevelUnionsConvexShapes) {
  const scene::Scene s = scene::parseScene(kEveryRecord, "every.json");
  render::FlattenOptions options;
  options.guards = true;
  options.hierarchy = false;
  const render::GpuScene gpu = render::flattenScene(s, 0.0, options);
  const std::vector<render::ConvexMember> members = render::convexMembers(gpu);
  ASSERT_EQ(members.size(), 2u);
  std::vector<std::uint32_t> lastOps;
  for (const render::ConvexMember& m : members) {
    EXPECT_LE(m.first, m.last);
    ASSERT_EQ(m.primitives.size(), 2u);
    std::vector<std::uint32_t> ops;
    for (std::size_t i : m.primitives) {
      EXPECT_GE(i, m.first);
      EXPECT_LE(i, m.last);
      ops.push_back(gpu.nodes[i].header.x);
    }
    EXPECT_EQ(ops, (std::vector<std::uint32_t>{render::kOpBox, render::kOpSphere}));
    lastOps.push_back(gpu.nodes[m.last].header.x);
  }
  EXPECT_EQ(lastOps, (std::vector<std::uint32_t>{render::kOpRound, render::kOpMorph}));
  const std::string code = render::compiledWalkCode(gpu);
  for (const render::ConvexMember& m : members) {
    const std::string first = std::to_string(m.first) + "u";
    EXPECT_NE(code.find("gSkipMember == " + first), std::string::npos) << code;
    for (std::size_t i : m.primitives)
      EXPECT_NE(code.find("case " + std::to_string(i) + "u:"), std::string::npos) << code;
    EXPECT_NE(code.find(" return " + first + ";"), std::string::npos) << code;
  }
  // A union of a torus and a smooth union of spheres: nothing convex, nothing skipped.
  const scene::Scene none = scene::parseScene(R"({"scene": {"type": "union", "children": [
      {"type": "torus", "majorRadius": 0.5, "minorRadius": 0.1},
      {"type": "smoothUnion", "radius": 0.2, "children": [{"type": "sphere", "radius": 0.3},
        {"type": "sphere", "radius": 0.3, "translate": [0.4, 0, 0]}]}]}})", "none.json");
  const render::GpuScene noneGpu = render::flattenScene(none, 0.0, options);
  EXPECT_TRUE(render::convexMembers(noneGpu).empty());
  EXPECT_EQ(render::compiledWalkCode(noneGpu).find("gSkipMember"), std::string::npos);
  // Not into a guarded group: the generated scene of 10 (a plane and one guarded cluster of
  // convex and other primitives) has no member to skip; the reference scene has its four
  // convex shapes (the two spheres, the morph, the capsule; not its torus or its plane).
  const render::GpuScene generated = render::flattenScene(scene::parseScene(scene::generateScene(10), "g10.json"), 0.0, options);
  ASSERT_TRUE(std::any_of(generated.nodes.begin(), generated.nodes.end(),
                          [](const render::GpuNode& node) { return node.header.x == render::kOpGuard; }));
  EXPECT_TRUE(render::convexMembers(generated).empty());
  EXPECT_EQ(render::compiledWalkCode(generated).find("gSkipMember"), std::string::npos);
  const render::GpuScene thesis = render::flattenScene(scene::parseScene(file("scenes/thesis.json"), "thesis.json"), 1.0, options);
  std::vector<std::uint32_t> ops;
  for (const render::ConvexMember& m : render::convexMembers(thesis)) ops.push_back(thesis.nodes[m.last].header.x);
  EXPECT_EQ(ops, (std::vector<std::uint32_t>{render::kOpSphere, render::kOpSphere, render::kOpMorph, render::kOpCapsule}));
}

// The code is the structure's: two scenes with other numbers everywhere (sizes, positions,
// blend radii, materials' colours) give the same text, a changed structure another.
TEST(Walk, CompiledCodeDependsOnTheStructureOnly) {
  auto code = [](const std::string& text) {
    render::FlattenOptions options;
    options.guards = true;
    options.hierarchy = false;
    return render::compiledWalkCode(render::flattenScene(scene::parseScene(text, "s.json"), 0.0, options));
  };
  const std::string a = code(kEveryRecord);
  std::string moved = kEveryRecord;
  moved = std::regex_replace(moved, std::regex(R"("radius": 0\.3)"), R"("radius": 0.45)");
  moved = std::regex_replace(moved, std::regex(R"("translate": \[-2, 0, 0\])"), R"("translate": [-2.5, 0.2, 0.1])");
  moved = std::regex_replace(moved, std::regex(R"("rate": 1\.5)"), R"("rate": 0.5)");
  ASSERT_NE(moved, kEveryRecord);
  EXPECT_EQ(code(moved), a);
  const std::string other = std::regex_replace(std::string(kEveryRecord), std::regex(R"("type": "octahedron", "size": 0\.3)"),
                                               R"("type": "pyramid", "height": 0.5)");
  EXPECT_NE(code(other), a);
  // What the walk is made of: direct calls of the scene's distance functions, unions as
  // comparisons, guards as branches; no interpreter loop.
  EXPECT_NE(a.find("PRIM_15(q, a, b"), std::string::npos) << a;  // the octahedron
  EXPECT_NE(a.find("walkGuardSkip("), std::string::npos);
  EXPECT_NE(a.find("DOMAIN_WARP_4("), std::string::npos);  // twist
  EXPECT_NE(a.find("DOMAIN_FINISH(4u"), std::string::npos);
  EXPECT_EQ(a.find("uNodeCount"), std::string::npos);
  // Each record read at its fixed place through WALK_RECORD (a uniform block where the
  // renderer defines SDF_WALK_RECORDS), never from the storage buffer by name.
  EXPECT_NE(a.find("WALK_RECORD(0)"), std::string::npos);
  EXPECT_EQ(a.find("nodes["), std::string::npos);
}

// A moved primitive renders differently, and neither compiles a program nor leaves the
// compiled walk.
TEST(Walk, ParameterEditOfACompiledWalkDoesNotRecompile) {
  test::glContext();
  scene::Scene s = scene::parseScene(kEveryRecord, "every.json");
  render::Renderer& r = test::renderer();
  r.setAccelerated(true);
  r.resize(24, 18);
  r.uploadScene(s, 0.0);
  r.render({s.camera, s.sky, s.settings});
  const std::vector<float> before = r.readSurface();
  const std::uint64_t compiles = gpu::Program::compileCount();
  s.root.children[1].transform.translate[0] = scene::Number{-1.5f, -1};
  r.uploadScene(s, 0.0);
  r.render({s.camera, s.sky, s.settings});
  EXPECT_EQ(gpu::Program::compileCount(), compiles);
  EXPECT_TRUE(r.walkCompiled());
  EXPECT_NE(r.readSurface(), before);
}

// The interpreter trimmed to the scene's opcodes (the default) against the full one
// (RAYMARCH_WALK_OPS=all): the same arithmetic, so the same image to the bit.
TEST(Walk, TrimmedInterpreterGivesTheFullOnesImage) {
  test::glContext();
  const scene::Scene s = scene::parseScene(kEveryRecord, "every.json");
  const render::GpuScene gpu = render::flattenScene(s, 0.0);
  const std::string defines = render::walkOpDefines(gpu);
  EXPECT_NE(defines.find("#define WALK_OP_15\n"), std::string::npos) << defines;   // octahedron
  EXPECT_NE(defines.find("#define WALK_OP_104\n"), std::string::npos) << defines;  // smooth union
  EXPECT_NE(defines.find("#define WALK_DOMAIN_4\n"), std::string::npos) << defines;  // twist
  EXPECT_EQ(defines.find("#define WALK_OP_21\n"), std::string::npos) << defines;  // no Mandelbulb
  EXPECT_EQ(defines.find("#define WALK_DOMAIN_6\n"), std::string::npos) << defines;  // no displace
  const Rendered trimmed = render(s, false, 24, 18);
  setenv("RAYMARCH_WALK_OPS", "all", 1);
  const Rendered full = render(s, false, 24, 18);
  unsetenv("RAYMARCH_WALK_OPS");
  EXPECT_EQ(trimmed.surface, full.surface);
  EXPECT_EQ(trimmed.color, full.color);
}

// The programs the renderer builds for a scene pass glslangValidator (the reference compiler,
// stricter than Mesa's; NVIDIA's is stricter too): the compiled walk of every kind of record
// and of the shipped scenes, and the interpreter trimmed to each scene's opcodes.
TEST(Walk, GeneratedProgramsPassGlslangValidator) {
  std::vector<std::pair<std::string, scene::Scene>> scenes;
  scenes.emplace_back("every", scene::parseScene(kEveryRecord, "every.json"));
  for (const char* name : {"thesis", "showcase", "custom", "mandelbulb"})
    scenes.emplace_back(name, scene::loadScene(test::sourcePath(std::string("scenes/") + name + ".json")));
  for (const auto& [name, s] : scenes) {
    for (bool compiled : {true, false}) {
      render::FlattenOptions options;
      options.guards = true;
      options.hierarchy = !compiled;
      const render::GpuScene gpu = render::flattenScene(s, 0.0, options);
      const std::string source = gpu::injectDefines(
          render::programSourceWithSceneCode("raymarch.comp.glsl", gpu.shaderCode,
                                             compiled ? render::compiledWalkCode(gpu) : ""),
          "#define LOCAL_SIZE_X 8\n#define LOCAL_SIZE_Y 8\n" +
              (compiled ? "#define SDF_WALK_RECORDS " + std::to_string(gpu.nodes.size()) + "\n" : render::walkOpDefines(gpu)));
      const std::string path = test::outputPath("walk_" + name + (compiled ? "_compiled" : "_trimmed") + ".comp.glsl");
      std::ofstream(path) << source;
      const std::string log = test::outputPath("walk_glslang.txt");
      EXPECT_EQ(std::system(("glslangValidator -S comp " + path + " >" + log + " 2>&1").c_str()), 0)
          << path << ": see " << log;
    }
  }
  // The members' grid's program of a generated scene, with and without the nearest-first
  // walk of its smooth clusters (SDF_GRID_NO_MASKED: a scene with none), and as the pass
  // programs of the camera pass (PASS_ONLY 6: the march alone, the BVH's stack a local array)
  // and of the image pass after it, and of the shadow pass (PASS_ONLY 7: the chain to the
  // camera hit's first shadow ray).
  const scene::Scene generated = scene::parseScene(scene::generateScene(300, 3), "generated.json");
  const render::GpuScene gpu = render::flattenScene(generated, 0.0, {.guards = true, .hierarchy = false});
  const std::pair<const char*, const char*> variants[] = {
      {"", ""},
      {"_unmasked", "#define SDF_GRID_NO_MASKED\n"},
      {"_camera_pass", "#define PASS_ONLY 6\n#define SDF_SHARED_STACK 32\n"},
      {"_image_pass", "#define PASS_ONLY 0\n#define SDF_SHARED_STACK 32\n"},
      {"_shadow_pass", "#define PASS_ONLY 7\n#define SDF_SHADOW_PASS\n#define SDF_SHARED_STACK 32\n"},
      {"_image_pass_after_shadows", "#define PASS_ONLY 0\n#define SDF_SHADOW_PASS\n#define SDF_SHARED_STACK 32\n"},
  };
  for (const auto& [suffix, defines] : variants) {
    const std::string source = gpu::injectDefines(
        render::programSourceWithSceneCode("raymarch.comp.glsl", gpu.shaderCode, ""),
        std::string("#define LOCAL_SIZE_X 8\n#define LOCAL_SIZE_Y 4\n#define SDF_GRID\n#define SDF_GRID_NO_WALK\n") + defines +
            render::walkOpDefines(gpu));
    const std::string path = test::outputPath(std::string("walk_grid") + suffix + ".comp.glsl");
    std::ofstream(path) << source;
    const std::string log = test::outputPath("walk_glslang.txt");
    EXPECT_EQ(std::system(("glslangValidator -S comp " + path + " >" + log + " 2>&1").c_str()), 0)
        << path << ": see " << log;
  }
}

// Each call of sceneDistance in the main shader is a whole copy of the scene walk in the
// program (Mesa inlines every one): the shader keeps them to the camera march, the normal,
// the shadow ray and the cone pre-pass. Forty-nine copies made llvmpipe's compile a minute.
TEST(Walk, MainShaderCallsTheSceneWalkFromFewPlaces) {
  const std::string source(gpu::embeddedShader("raymarch.comp.glsl"));
  const std::regex call(R"([^\w]sceneDistance\()");
  int calls = 0;
  for (auto it = std::sregex_iterator(source.begin(), source.end(), call); it != std::sregex_iterator(); ++it) ++calls;
  // Two definitions (with and without the material), one forwarding call, four uses.
  EXPECT_LE(calls, 7) << "every further call site is another copy of the scene walk";
}

}  // namespace
}  // namespace raymarch
