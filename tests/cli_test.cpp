// The command line: bad input exits non-zero with a one-line error and leaves no output
// file; a good render writes a PNG of the asked size; a generated scene renders.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "scene/generate.h"
#include "scene/json.h"
#include "support/gl_test.h"
#include "util/image.h"

namespace raymarch {
namespace {

namespace fs = std::filesystem;

struct RunResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

RunResult runRaymarch(const std::string& args) {
  // Per process: ctest -j runs the cases of this file side by side.
  const std::string pid = std::to_string(::getpid());
  const std::string out = test::outputPath("cli_stdout_" + pid + ".txt");
  const std::string err = test::outputPath("cli_stderr_" + pid + ".txt");
  const std::string command =
      std::string(RAYMARCH_BINARY) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readFile(out), readFile(err)};
}

// NOTE: every process of the test binary writes these at start (the parameter lists are
// built then), so under `ctest -j` one process could read a file another was rewriting:
// written aside and renamed over, it is always whole.
std::string writeScene(const std::string& name, const std::string& text) {
  const std::string path = test::outputPath(name);
  const std::string aside = path + "." + std::to_string(::getpid()) + ".tmp";
  std::ofstream(aside) << text;
  fs::rename(aside, path);
  return path;
}

int lineCount(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

struct BadInput {
  std::string label;
  std::string args;      // OUT stands for the output path
  std::string message;   // must appear in the one-line error
};

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, ExitsNonZeroWithOneLineAndNoOutputFile) {
  const BadInput& input = GetParam();
  const std::string extension = input.args.rfind("generate", 0) == 0 ? ".json" : ".png";
  const std::string output = input.args.find("OUT") != std::string::npos
                                 ? test::outputPath("bad_" + input.label + extension)
                                 : "";
  if (!output.empty()) fs::remove(output);
  std::string args = input.args;
  if (const size_t at = args.find("OUT"); at != std::string::npos) args.replace(at, 3, output);
  const RunResult result = runRaymarch(args);
  EXPECT_NE(result.exitCode, 0) << result.err;
  EXPECT_EQ(lineCount(result.err), 1) << result.err;
  EXPECT_NE(result.err.find("raymarch: error: "), std::string::npos) << result.err;
  EXPECT_NE(result.err.find(input.message), std::string::npos)
      << "expected '" << input.message << "' in: " << result.err;
  if (!output.empty()) {
    EXPECT_FALSE(fs::exists(output)) << output;
    for (const auto& entry : fs::directory_iterator(fs::path(output).parent_path()))
      EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

std::vector<BadInput> badInputs() {
  const std::string sphere = test::sourcePath("scenes/sphere.json");
  const std::string badJson = writeScene("bad_json.json", "{\n  \"scene\": {\n    \"type\": \"sphere\" \"radius\": 1\n  }\n}\n");
  const std::string unknown = writeScene("unknown_primitive.json",
                                         "{\n  \"scene\": { \"type\": \"sphre\", \"radius\": 1 }\n}\n");
  return {
      {"missing_file", "render /nonexistent/scene.json -o OUT", "cannot open scene file '/nonexistent/scene.json'"},
      {"bad_json", "render " + badJson + " -o OUT", badJson + ":3:22: expected ','"},
      {"unknown_primitive", "render " + unknown + " -o OUT",
       unknown + ":2:22: unknown primitive or operator 'sphre' (did you mean 'sphere'?)"},
      {"size_zero", "render " + sphere + " -o OUT --size 0x0", "--size 0x0 is out of range"},
      {"size_huge", "render " + sphere + " -o OUT --size 100000x100000", "--size 100000x100000 is out of range"},
      {"size_garbage", "render " + sphere + " -o OUT --size big", "--size must be WIDTHxHEIGHT"},
      {"no_such_directory", "render " + sphere + " -o /nonexistent/dir/out.png", "directory '/nonexistent/dir' does not exist"},
      {"output_is_directory", "render " + sphere + " -o " + test::outputPath(""), "it is a directory"},
      {"not_png", "render " + sphere + " -o " + test::outputPath("x.jpg"), "only PNG output"},
      {"unwritable", "render " + sphere + " --size 8x8 -o /proc/raymarch_test.png", "cannot write '/proc/raymarch_test.png'"},
      {"negative_bounces", "render " + sphere + " -o OUT --bounces -1", "--bounces must be 0 to 5, got -1"},
      {"too_many_bounces", "render " + sphere + " -o OUT --bounces=6", "--bounces must be 0 to 5, got 6"},
      {"bad_aa", "render " + sphere + " -o OUT --aa maybe", "--aa must be 'on' or 'off'"},
      {"bad_view", "render " + sphere + " -o OUT --view heat", "--view must be shaded, normals"},
      {"gpu_and_cpu", "render " + sphere + " -o OUT --gpu --cpu", "excludes"},
      {"heatmap_max_zero", "render " + sphere + " -o OUT --heatmap-max 0", "--heatmap-max: Value 0 not in range"},
      {"no_subcommand", "", "subcommand"},
      {"generate_too_few", "generate --primitives 5 -o OUT", "--primitives must be 10 to 100000, got 5"},
      {"generate_too_many", "generate --primitives 200000 -o OUT", "--primitives must be 10 to 100000, got 200000"},
      {"generate_no_count", "generate -o OUT", "--primitives is required"},
      {"generate_negative_seed", "generate --primitives 10 --seed -1 -o OUT",
       "--seed must be a whole number from 0 to 18446744073709551615, got '-1'"},
      {"generate_unwritable", "generate --primitives 10 -o /proc/raymarch_test.json", "cannot write '/proc/raymarch_test.json'"},
      {"generate_no_such_directory", "generate --primitives 10 -o /nonexistent/dir/scene.json",
       "cannot write '/nonexistent/dir/scene.json': directory '/nonexistent/dir' does not exist"},
      {"generate_output_is_directory", "generate --primitives 10 -o " + test::outputPath(""), "it is a directory"},
      {"bench_no_scene", "bench --size 8x8", "scenes is required"},
      {"bench_missing_scene", "bench /nonexistent/scene.json --size 8x8", "cannot open scene file '/nonexistent/scene.json'"},
      {"bench_zero_frames", "bench " + sphere + " --frames 0", "--frames"},
      {"bench_bad_size", "bench " + sphere + " --size 0x8", "--size 0x8 is out of range"},
      {"bench_unwritable_json", "bench " + sphere + " --size 8x8 --json /proc/raymarch_bench.json",
       "cannot write '/proc/raymarch_bench.json'"},
      {"bench_negative_naive_frames", "bench " + sphere + " --size 8x8 --naive-frames -1", "--naive-frames"},
      {"bench_zero_bands", "bench " + sphere + " --size 8x8 --bands 0", "--bands"},
      {"bench_negative_warm_up", "bench " + sphere + " --size 8x8 --warm-up -1", "--warm-up: Value -1 not in range"},
      {"bench_negative_hit_footprint", "bench " + sphere + " --size 8x8 --hit-footprint -1", "--hit-footprint: Value -1 not in range"},
      {"render_large_hit_footprint", "render " + sphere + " -o x.png --size 8x8 --hit-footprint 3", "--hit-footprint: Value 3 not in range"},
      {"bench_quality_without_naive", "bench " + sphere + " --size 8x8 --naive-frames 0 --quality",
       "--quality needs the naive mode (--naive-frames 0 leaves it out)"},
  };
}

INSTANTIATE_TEST_SUITE_P(Cli, CliBadInput, ::testing::ValuesIn(badInputs()),
                         [](const auto& param) { return param.param.label; });

TEST(Cli, RenderWritesAPngOfTheAskedSize) {
  const std::string output = test::outputPath("cli_sphere.png");
  fs::remove(output);
  const RunResult result = runRaymarch("render " + test::sourcePath("scenes/sphere.json") +
                                       " -o " + output + " --size 40x24 --aa off --bounces 1");
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_NE(result.out.find("renderer: "), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("gpu time: "), std::string::npos) << result.out;
  const util::Image8 image = util::readPng(output);
  EXPECT_EQ(image.width, 40);
  EXPECT_EQ(image.height, 24);
  // Centre pixel is the lit sphere, a corner the sky: they must differ.
  const auto at = [&](int x, int y) { return image.rgba[(static_cast<size_t>(y) * 40 + x) * 4]; };
  EXPECT_NE(at(20, 12), at(0, 0));
}

// The generated scene is the library's text for seed 1, and it renders: the object-id view
// (sky black, one colour per primitive) shows the floor and several primitives.
// bench renders each scene in both modes and writes one JSON record per scene with the
// median time, rays per second and the work counts of each mode.
TEST(Cli, BenchReportsBothModesAsJson) {
  const std::string scenePath = test::outputPath("bench_generated_20.json");
  ASSERT_EQ(runRaymarch("generate --primitives 20 -o " + scenePath).exitCode, 0);
  const std::string jsonPath = test::outputPath("bench.json");
  fs::remove(jsonPath);
  const RunResult r = runRaymarch("bench " + test::sourcePath("scenes/sphere.json") + " " + scenePath +
                                  " --size 24x16 --frames 2 --aa off --parts --json " + jsonPath);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("naive/accelerated:"), std::string::npos) << r.out;
  const json::Value top = json::parse(readFile(jsonPath));
  ASSERT_EQ(top.find("scenes")->items.size(), 2u);
  EXPECT_EQ(top.find("width")->number, 24);
  // The driver's defaults it ran with (render::driverDefaults): llvmpipe's here.
  for (const char* key : {"pass_programs", "bounce_queue", "pixel_queue", "light_exit_with_block"})
    ASSERT_TRUE(top.find(key) && top.find(key)->isBool()) << key;
  EXPECT_TRUE(top.find("light_exit_with_block")->boolean);
  EXPECT_FALSE(top.find("pass_programs")->boolean);
  EXPECT_EQ(top.find("warm_up_seconds")->number, 0.0);
  EXPECT_NE(r.out.find("after one warm-up frame each"), std::string::npos) << r.out;
  EXPECT_TRUE(top.find("bounce_queue")->boolean);
  EXPECT_TRUE(top.find("pixel_queue")->boolean);
  EXPECT_NE(r.out.find("programs: one for all passes; bounce queue on, pixel queue on; light exit on with the walk's records"),
            std::string::npos)
      << r.out;
  for (const json::Value& s : top.find("scenes")->items) {
    for (const char* mode : {"naive", "accelerated"}) {
      const json::Value* m = s.find(mode);
      ASSERT_NE(m, nullptr) << mode;
      EXPECT_GT(m->find("median_ms")->number, 0.0);
      EXPECT_GT(m->find("rays_per_second")->number, 0.0);
      EXPECT_GT(m->find("steps_per_pixel")->number, 0.0);
      EXPECT_GE(m->find("primitive_evaluations_per_pixel")->number, m->find("sdf_evaluations_per_pixel")->number);
      // Each measured frame's time, in order; the median is the middle one of them.
      const json::Value* frames = m->find("frame_ms");
      ASSERT_NE(frames, nullptr) << mode;
      ASSERT_EQ(frames->items.size(), 2u) << mode;
      std::vector<double> sorted{frames->items[0].number, frames->items[1].number};
      std::sort(sorted.begin(), sorted.end());
      EXPECT_EQ(m->find("median_ms")->number, sorted[1]) << mode;
      // llvmpipe's default warm-up: one frame.
      EXPECT_EQ(m->find("warm_up_frames")->number, 1) << mode;
    }
    EXPECT_GT(s.find("speedup")->number, 0.0);
    EXPECT_GE(s.find("rebuild_ms")->number, 0.0);
  }
  // --parts: guards alone, then the cone start, adaptive AA (off here: the same as the row
  // before), the compiled walk, the soft shadows' umbra exit, the bounce queue, the pixel
  // queue, the grid of large scenes, the plane march (with the light exit), the source skip,
  // the camera pass, each with its own results; the footprint hit's row is the accelerated one; then beside it
  // the members' grid at any size and the opt-in tile culling.
  for (const json::Value& s : top.find("scenes")->items) {
    const json::Value* parts = s.find("parts");
    ASSERT_NE(parts, nullptr);
    ASSERT_EQ(parts->items.size(), 13u);
    EXPECT_EQ(parts->items[0].find("name")->string, "+guards");
    EXPECT_EQ(parts->items[1].find("name")->string, "+cone start");
    EXPECT_EQ(parts->items[2].find("name")->string, "+adaptive AA");
    EXPECT_EQ(parts->items[3].find("name")->string, "+compiled walk");
    EXPECT_EQ(parts->items[4].find("name")->string, "+umbra exit");
    EXPECT_EQ(parts->items[5].find("name")->string, "+bounce queue");
    EXPECT_EQ(parts->items[6].find("name")->string, "+pixel queue");
    EXPECT_EQ(parts->items[7].find("name")->string, "+grid, large");
    EXPECT_EQ(parts->items[8].find("name")->string, "+plane march");
    EXPECT_EQ(parts->items[9].find("name")->string, "+source skip");
    EXPECT_EQ(parts->items[10].find("name")->string, "+camera pass");
    EXPECT_EQ(parts->items[11].find("name")->string, "members' grid");
    EXPECT_EQ(parts->items[12].find("name")->string, "+tile culling");
    for (const json::Value& part : parts->items) EXPECT_GT(part.find("result")->find("median_ms")->number, 0.0);
  }
  EXPECT_NE(r.out.find("+cone start"), std::string::npos) << r.out;
  // The primitive count (the x axis of bench/plot.py): the sphere; 20 and the floor.
  EXPECT_EQ(top.find("scenes")->items[0].find("primitives")->number, 1);
  EXPECT_EQ(top.find("scenes")->items[1].find("primitives")->number, 21);
  // The generated scene's groups are guarded: fewer primitive evaluations accelerated.
  const json::Value& generated = top.find("scenes")->items[1];
  EXPECT_LT(generated.find("accelerated")->find("primitive_evaluations_per_pixel")->number,
            0.5 * generated.find("naive")->find("primitive_evaluations_per_pixel")->number);
}

// --naive-frames 0 leaves the naive mode out (null in the JSON, no ratio); --bands splits
// each frame into dispatches of horizontal bands with the same work; --quality gives
// each mode's PSNR against a 16-sample naive render, which the 2x2 grid comes closer to than
// one ray a pixel.
TEST(Cli, BenchLeavesTheNaiveModeOutBandsAndMeasuresTheImage) {
  const std::string sphere = test::sourcePath("scenes/sphere.json");
  const std::string jsonPath = test::outputPath("bench_no_naive.json");
  fs::remove(jsonPath);
  RunResult r = runRaymarch("bench " + sphere + " --size 16x16 --frames 1 --naive-frames 0 --json " + jsonPath);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("naive mode left out"), std::string::npos) << r.out;
  json::Value top = json::parse(readFile(jsonPath));
  EXPECT_EQ(top.find("naive_frames")->number, 0);
  const json::Value& alone = top.find("scenes")->items.at(0);
  EXPECT_TRUE(alone.find("naive")->isNull());
  EXPECT_TRUE(alone.find("speedup")->isNull());
  EXPECT_GT(alone.find("accelerated")->find("median_ms")->number, 0.0);

  // --warm-up: frames until its seconds have passed (a 16x16 sphere frame takes milliseconds),
  // each frame at most the whole warm-up plus one frame: the process takes at least that long.
  {
    fs::remove(jsonPath);
    const auto start = std::chrono::steady_clock::now();
    const RunResult w = runRaymarch("bench " + sphere + " --size 16x16 --frames 1 --naive-frames 0 --warm-up 0.3 --json " +
                                    jsonPath);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(w.exitCode, 0) << w.err;
    EXPECT_NE(w.out.find("after a warm-up of 0.3 s each"), std::string::npos) << w.out;
    const json::Value warm = json::parse(readFile(jsonPath));
    EXPECT_EQ(warm.find("warm_up_seconds")->number, 0.3);
    const double frames = warm.find("scenes")->items.at(0).find("accelerated")->find("warm_up_frames")->number;
    EXPECT_GE(frames, 2) << "0.3 s of 16x16 frames";
    EXPECT_GE(seconds, 0.3);
  }

  // --hit-footprint: the scene's share replaced; 0 is the scene's hitEpsilon alone, whose
  // silhouette rays (the sphere's) take more steps than the default's quarter of a pixel.
  auto accelerated = [&](const std::string& option) {
    fs::remove(jsonPath);
    const RunResult b = runRaymarch("bench " + sphere + " --size 32x32 --frames 1 --aa off --naive-frames 0 " + option +
                                    " --json " + jsonPath);
    EXPECT_EQ(b.exitCode, 0) << b.err;
    return json::parse(readFile(jsonPath)).find("scenes")->items.at(0).find("accelerated")->find("steps_per_pixel")->number;
  };
  EXPECT_GT(accelerated("--hit-footprint 0"), accelerated(""));
  EXPECT_GT(accelerated(""), accelerated("--hit-footprint 2"));

  // --bands: the same rays in several dispatches, so the same work counts.
  auto counts = [&](int bands) {
    fs::remove(jsonPath);
    const RunResult b = runRaymarch("bench " + sphere + " --size 16x16 --frames 1 --aa off --bands " +
                                    std::to_string(bands) + " --json " + jsonPath);
    EXPECT_EQ(b.exitCode, 0) << b.err;
    const json::Value scene = json::parse(readFile(jsonPath)).find("scenes")->items.at(0);
    std::vector<double> out;
    for (const char* mode : {"naive", "accelerated"})
      for (const char* key : {"steps_per_pixel", "sdf_evaluations_per_pixel", "primitive_evaluations_per_pixel"})
        out.push_back(scene.find(mode)->find(key)->number);
    return out;
  };
  const std::vector<double> whole = counts(1), banded = counts(5);
  for (size_t k = 0; k < whole.size(); ++k) EXPECT_NEAR(banded[k], whole[k], 1e-6 * whole[k]) << k;

  auto psnr = [&](const char* aa) {
    fs::remove(jsonPath);
    const RunResult q = runRaymarch("bench " + sphere + " --size 24x24 --frames 1 --quality --aa " + aa +
                                    " --json " + jsonPath);
    EXPECT_EQ(q.exitCode, 0) << q.err;
    EXPECT_NE(q.out.find("PSNR against the 16-sample naive render"), std::string::npos) << q.out;
    const json::Value document = json::parse(readFile(jsonPath));  // db points into it
    const json::Value* db = document.find("scenes")->items.at(0).find("psnr_db");
    EXPECT_NE(db, nullptr);
    // The sphere has no grazing rays that run out of steps: the converged reference is the
    // same image, so the same PSNR within rounding.
    EXPECT_NE(q.out.find("8x the step limits (converged)"), std::string::npos) << q.out;
    const json::Value* converged = db->find("converged");
    EXPECT_NE(converged, nullptr);
    EXPECT_EQ(converged->find("step_limits")->number, 8.0);
    EXPECT_NEAR(converged->find("naive")->number, db->find("naive")->number, 0.5);
    EXPECT_NEAR(converged->find("accelerated")->number, db->find("accelerated")->number, 0.5);
    return std::pair{db->find("naive")->number, db->find("accelerated")->number};
  };
  const auto [gridNaive, gridFast] = psnr("on");
  const auto [oneNaive, oneFast] = psnr("off");
  for (double db : {gridNaive, gridFast, oneNaive, oneFast}) {
    EXPECT_GT(db, 15.0) << "the same sphere";
    EXPECT_LT(db, 60.0) << "not the reference itself: its silhouette has 16 rays a pixel";
  }
  EXPECT_GT(gridNaive, oneNaive + 1.0);
  EXPECT_GT(gridFast, oneFast + 1.0);
}

// llvmpipe ends a pixel's loops after 65 535 iterations in all: the naive frame of 1 000
// primitives (about 1 000 records a scene evaluation) runs into it at every pixel, and
// `render` says how many pixels are wrong instead of writing them silently. The accelerated
// frame stays below it, and a GPU has no such limit.
TEST(Cli, RenderWarnsOfPixelsTheDriverCutShort) {
  const std::string scenePath = test::outputPath("cli_generated_1000.json");
  ASSERT_EQ(runRaymarch("generate --primitives 1000 -o " + scenePath).exitCode, 0);
  const std::string imagePath = test::outputPath("cli_generated_1000.png");
  const RunResult naive = runRaymarch("render " + scenePath + " -o " + imagePath + " --size 16x9 --aa off --naive");
  ASSERT_EQ(naive.exitCode, 0) << naive.err;
  const RunResult fast = runRaymarch("render " + scenePath + " -o " + imagePath + " --size 16x9 --aa off");
  ASSERT_EQ(fast.exitCode, 0) << fast.err;
  EXPECT_EQ(fast.err.find("warning"), std::string::npos) << fast.err;
  if (naive.out.find("llvmpipe") == std::string::npos) {
    EXPECT_EQ(naive.err.find("warning"), std::string::npos) << naive.err;
    return;
  }
  EXPECT_NE(naive.err.find("warning: 144 of 144 pixels are wrong: the driver cut their rays short"), std::string::npos)
      << naive.err;
}

TEST(Cli, GenerateWritesASceneThatRenders) {
  const std::string scenePath = test::outputPath("cli_generated_20.json");
  fs::remove(scenePath);
  const RunResult generated = runRaymarch("generate --primitives 20 -o " + scenePath);
  ASSERT_EQ(generated.exitCode, 0) << generated.err;
  EXPECT_EQ(generated.out, "wrote " + scenePath + ": 20 primitives, 7 materials\n");
  EXPECT_EQ(readFile(scenePath), scene::generateScene(20, 1));

  const std::string shadedPath = test::outputPath("cli_generated_20.png");
  const RunResult shaded = runRaymarch("render " + scenePath + " -o " + shadedPath + " --size 64x48");
  ASSERT_EQ(shaded.exitCode, 0) << shaded.err;
  const util::Image8 image = util::readPng(shadedPath);
  ASSERT_EQ(image.width, 64);
  ASSERT_EQ(image.height, 48);
  std::set<std::uint32_t> colours;
  for (size_t i = 0; i < image.rgba.size(); i += 4)
    colours.insert(image.rgba[i] << 16 | image.rgba[i + 1] << 8 | image.rgba[i + 2]);
  EXPECT_GT(colours.size(), 50u) << "more than a sky gradient";

  const std::string idsPath = test::outputPath("cli_generated_20_ids.png");
  const RunResult ids = runRaymarch("render " + scenePath + " -o " + idsPath + " --size 64x48 --view object-id");
  ASSERT_EQ(ids.exitCode, 0) << ids.err;
  const util::Image8 idImage = util::readPng(idsPath);
  std::set<std::uint32_t> objects;
  for (size_t i = 0; i < idImage.rgba.size(); i += 4) {
    const std::uint32_t rgb = idImage.rgba[i] << 16 | idImage.rgba[i + 1] << 8 | idImage.rgba[i + 2];
    if (rgb != 0) objects.insert(rgb);  // black is the sky
  }
  EXPECT_GE(objects.size(), 6u) << "the floor and at least five primitives in view";
}

// --heatmap-max sets the steps view's red: the sphere's middle pixel takes a few steps, a dark
// blue of 512 (the scene's maxSteps) and the ramp's red at 1.
TEST(Cli, HeatmapMaxSetsTheStepsViewsRed) {
  const std::string sphere = test::sourcePath("scenes/sphere.json");
  auto middle = [&](const std::string& flags) {
    const std::string path = test::outputPath("cli_heatmap.png");
    const RunResult result = runRaymarch("render " + sphere + " -o " + path + " --size 33x33 --view steps " + flags);
    EXPECT_EQ(result.exitCode, 0) << result.err;
    const util::Image8 image = util::readPng(path);
    const std::uint8_t* c = &image.rgba[(static_cast<size_t>(16) * 33 + 16) * 4];
    return glm::ivec3(c[0], c[1], c[2]);
  };
  const glm::ivec3 scene = middle(""), red = middle("--heatmap-max 1");
  EXPECT_EQ(scene.r, 0);
  EXPECT_LT(scene.g, 40);  // under 5 of 512 steps' worth of the ramp's first quarter
  EXPECT_EQ(scene.b, 255);
  EXPECT_EQ(red, glm::ivec3(255, 0, 0));
}

TEST(Cli, RenderCpuForcesLlvmpipe) {
  const std::string output = test::outputPath("cli_cpu.png");
  const RunResult result =
      runRaymarch("render " + test::sourcePath("scenes/sphere.json") + " -o " + output + " --size 8x8 --cpu");
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_NE(result.out.find("llvmpipe"), std::string::npos) << result.out;
}

TEST(Cli, InfoPrintsRendererAndComputeLimits) {
  const RunResult result = runRaymarch("info");
  ASSERT_EQ(result.exitCode, 0) << result.err;
  for (const char* key : {"vendor:", "renderer:", "version:", "compute work group invocations:"})
    EXPECT_NE(result.out.find(key), std::string::npos) << key << " in " << result.out;
}

}  // namespace
}  // namespace raymarch
