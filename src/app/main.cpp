// raymarch: render shapes defined by signed distance functions by sphere tracing.
//
//   raymarch render scenes/thesis.json -o thesis.png --size 1080x1080 --time 1 --bounces 2
//   raymarch view scenes/thesis.json
//   raymarch generate --primitives 1000 --seed 7 -o big.json
//   raymarch info
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "app/commands.h"
#include "scene/camera_io.h"
#include "scene/generate.h"
#include "scene/scene.h"
#include "viewer/viewer.h"

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "raymarch: error: %s\n", message.c_str());
  return 1;
}

// render's and bench's --hit-footprint (RenderSettings::hitFootprint for the run); `whose`
// names the default's scene ("the scene's", "each scene's").
CLI::Option* addHitFootprintOption(CLI::App* command, float& share, const std::string& whose) {
  return command
      ->add_option("--hit-footprint", share,
                   "Accelerated: a camera ray's hit within this share of its sample's footprint, 0 to 2 (0: the "
                   "scene's hitEpsilon alone, the naive mode's test; default: " + whose + " hitFootprint, 0.25)")
      ->check(CLI::Range(0.0f, 2.0f));
}

raymarch::render::DebugView parseView(const std::string& name) {
  if (auto view = raymarch::render::parseDebugView(name)) return *view;
  throw std::invalid_argument("--view must be shaded, normals, depth, steps, object-id, shadow, cost or refine, got '" +
                              name + "'");
}

}  // namespace

int main(int argc, char** argv) {
  using raymarch::gpu::DevicePreference;
  CLI::App app{"raymarch: sphere-traced signed distance function scenes on OpenGL 4.5 compute"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "raymarch 0.1.0");

  raymarch::app::RenderOptions render;
  std::string size = "1080x1080";
  std::string aa;
  int bounces = -1;
  bool bouncesSet = false;
  bool gpu = false, cpu = false;
  CLI::App* renderCmd = app.add_subcommand("render", "Render a scene headless to a PNG");
  renderCmd->add_option("scene", render.scenePath, "Scene file (.json)")->required();
  renderCmd->add_option("-o,--output", render.outputPath, "Output PNG")->required();
  renderCmd->add_option("--size", size, "Image size WIDTHxHEIGHT")->capture_default_str();
  renderCmd->add_option("--time", render.timeSeconds, "Scene time t in seconds");
  renderCmd->add_option("--aa", aa, "2x2 supersampling: on or off (default: the scene's)");
  renderCmd->add_option("--bounces", bounces, "Reflection bounces, 0 to 5 (default: the scene's)")
      ->each([&](const std::string&) { bouncesSet = true; });
  float renderFootprint = 0.0f;
  CLI::Option* renderFootprintOption = addHitFootprintOption(renderCmd, renderFootprint, "the scene's");
  renderCmd->add_option("--repeat", render.repeat, "Render N frames, report the median GPU time")
      ->check(CLI::Range(1, 10000));
  renderCmd->add_option("--camera", render.cameraJson, "Camera as JSON, e.g. '{\"position\": [0, 2, 8], \"lookAt\": [0, 0, 0]}'");
  std::string renderView = "shaded";
  renderCmd->add_option("--view", renderView, "shaded, normals, depth, steps, object-id, shadow, cost or refine");
  renderCmd->add_option("--heatmap-max", render.heatmapMaxSteps,
                        "Steps that the steps view shows red, the cost view 8x as many evaluations (default: "
                        "the scene's maxSteps)")
      ->check(CLI::Range(1, 1000000));
  renderCmd->add_flag("--naive", render.naive, "Plain sphere tracing of the whole tree at every step (the baseline)");
  renderCmd->add_flag("--grid", render.grid,
                      "Accelerated with a uniform grid of the top-level union's members from 33 primitives on (the "
                      "default takes it there too where every member is a primitive or a chain of them, else from "
                      "1 000)")->excludes("--naive");
  auto* gpuFlag = renderCmd->add_flag("--gpu", gpu, "Require a hardware GPU");
  renderCmd->add_flag("--cpu", cpu, "Force Mesa's llvmpipe even where a GPU exists")->excludes(gpuFlag);

  raymarch::viewer::ViewerOptions view;
#ifndef NDEBUG
  view.debugOutput = true;  // debug builds report GL errors through the debug-output callback
#endif
  std::string scenePath;
  std::string viewSize = "1280x720";
  CLI::App* viewCmd = app.add_subcommand("view", "Open a window with a fly camera");
  viewCmd->add_option("scene", scenePath, "Scene file (.json)")->required();
  viewCmd->add_option("--size", viewSize, "Window size WIDTHxHEIGHT")->capture_default_str();
  viewCmd->add_option("--frames", view.frames, "Quit after N frames (0: run until closed)")
      ->check(CLI::NonNegativeNumber);
  viewCmd->add_flag("!--no-vsync", view.vsync, "Render as fast as possible");
  viewCmd->add_flag("--gl-debug", view.debugOutput, "Print GL debug output");
  viewCmd->add_flag("!--no-panel", view.showPanel, "Start with the panel hidden (Tab shows it)");
  viewCmd->add_option("--scale", view.resolutionScale, "Compute image size / framebuffer size")
      ->check(CLI::Range(0.1f, 2.0f));
  viewCmd->add_option("--screenshot", view.screenshotPath, "Write the last frame to this PNG on exit");
  std::string viewCamera;
  std::string viewView = "shaded";
  viewCmd->add_option("--view", viewView, "Start in this view: shaded, normals, depth, steps, object-id, shadow, cost or refine");
  viewCmd->add_option("--heatmap-max", view.heatmapMaxSteps,
                      "Steps that the steps view shows red, the cost view 8x as many evaluations (default: the "
                      "scene's maxSteps; the panel has a slider)")
      ->check(CLI::Range(1, 1000000));
  double viewTime = 0.0;
  auto* viewTimeOption = viewCmd->add_option("--time", viewTime, "Start at scene time T, paused (Space resumes)");
  viewCmd->add_option("--camera", viewCamera, "Start camera as JSON, e.g. '{\"position\": [0, 2, 8]}'");

  raymarch::app::GenerateOptions generate;
  // Wider than int, so that the range error quotes a large count as typed.
  long long generatePrimitives = 0;
  CLI::App* generateCmd =
      app.add_subcommand("generate", "Write a random scene of N primitives (for benchmarks)");
  generateCmd->add_option("--primitives", generatePrimitives, "Primitives, 10 to 100000 (the floor not counted)")
      ->required();
  // A string, checked by parseSeed: CLI11 would take "-1" for an unsigned 2^64 - 1.
  std::string generateSeed = "1";
  generateCmd->add_option("--seed", generateSeed, "Random seed: the same N and seed give the same file")
      ->capture_default_str();
  generateCmd->add_option("-o,--output", generate.outputPath, "Output scene file (.json)")->required();

  bool infoGpu = false, infoCpu = false;
  raymarch::app::BenchOptions bench;
  std::string benchSize = "1920x1080";
  std::string benchAa;
  int benchBounces = -1;
  int benchNaiveFrames = -1;
  bool benchGpu = false, benchCpu = false;
  CLI::App* benchCmd =
      app.add_subcommand("bench", "Render each scene naive and accelerated side by side and report the times");
  benchCmd->add_option("scenes", bench.scenePaths, "Scene files (.json)")->required();
  benchCmd->add_option("--size", benchSize, "Image size WIDTHxHEIGHT")->capture_default_str();
  benchCmd->add_option("--frames", bench.frames, "Frames per mode after the warm-up; the median is reported")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  auto* benchNaiveFramesOption =
      benchCmd->add_option("--naive-frames", benchNaiveFrames,
                           "Frames of the naive mode (default: --frames); 0 leaves it out, for sizes where it takes minutes")
          ->check(CLI::Range(0, 10000));
  benchCmd->add_option("--bands", bench.bands,
                       "Render each frame in N horizontal bands, one dispatch each (for frames a driver stops)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  benchCmd->add_flag("--quality", bench.quality,
                     "Also the PSNR of both images against a 16-sample naive render (twice the size, 2x2 grid), "
                     "and against it with 8x the step limits (converged)");
  benchCmd->add_option("--time", bench.timeSeconds, "Scene time t in seconds");
  benchCmd->add_option("--aa", benchAa, "2x2 supersampling: on or off (default: each scene's)");
  auto* benchBouncesOption = benchCmd->add_option("--bounces", benchBounces, "Reflection bounces, 0 to 5 (default: each scene's)");
  float benchFootprint = 0.0f;
  CLI::Option* benchFootprintOption = addHitFootprintOption(benchCmd, benchFootprint, "each scene's");
  benchCmd->add_option("--warm-up", bench.warmUpSeconds,
                       "Seconds of warm-up frames before each mode's measured ones, at least one frame (default: 1 on "
                       "a GPU, one frame on llvmpipe)")
      ->check(CLI::Range(0.0, 600.0));
  benchCmd->add_flag("--gl-debug", bench.debugOutput, "Print GL debug output, with the time it came");
  benchCmd->add_option("--json", bench.jsonPath, "Also write the results to this JSON file");
  benchCmd->add_flag("--parts", bench.parts,
                     "Also measure the acceleration built up one part at a time (guards, cone start, adaptive AA, "
                     "compiled walk), and beside it the members' grid at any size and the opt-in tile culling");
  auto* benchGpuFlag = benchCmd->add_flag("--gpu", benchGpu, "Require a hardware GPU");
  benchCmd->add_flag("--cpu", benchCpu, "Force Mesa's llvmpipe")->excludes(benchGpuFlag);

  CLI::App* infoCmd = app.add_subcommand("info", "Print the GL vendor, renderer, version and compute limits");
  auto* infoGpuFlag = infoCmd->add_flag("--gpu", infoGpu, "Require a hardware GPU");
  infoCmd->add_flag("--cpu", infoCpu, "Use Mesa's llvmpipe")->excludes(infoGpuFlag);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(std::string(e.what()) + " (see raymarch --help)");
  }

  try {
    if (*renderCmd) {
      raymarch::app::parseSize(size, render.width, render.height);
      if (!aa.empty()) {
        if (aa != "on" && aa != "off") return fail("--aa must be 'on' or 'off', got '" + aa + "'");
        render.aa = aa == "on";
      }
      if (bouncesSet) {
        if (bounces < 0 || bounces > 5)
          return fail("--bounces must be 0 to 5, got " + std::to_string(bounces));
        render.bounces = bounces;
      }
      if (*renderFootprintOption) render.hitFootprint = renderFootprint;
      render.view = parseView(renderView);
      render.device = gpu ? DevicePreference::Gpu : cpu ? DevicePreference::Cpu : DevicePreference::Any;
      return raymarch::app::renderCommand(render);
    }
    if (*viewCmd) {
      raymarch::app::parseSize(viewSize, view.width, view.height);
      if (!viewCamera.empty())
        view.camera = raymarch::scene::parseCamera(viewCamera, raymarch::scene::loadScene(scenePath).camera);
      if (*viewTimeOption) view.timeSeconds = viewTime;
      view.view = parseView(viewView);
      raymarch::viewer::Viewer viewer(scenePath, view);
      return viewer.run();
    }
    if (*generateCmd) {
      using raymarch::scene::kGenerateMaxPrimitives, raymarch::scene::kGenerateMinPrimitives;
      if (generatePrimitives < kGenerateMinPrimitives || generatePrimitives > kGenerateMaxPrimitives)
        return fail("--primitives must be " + std::to_string(kGenerateMinPrimitives) + " to " +
                    std::to_string(kGenerateMaxPrimitives) + ", got " + std::to_string(generatePrimitives));
      generate.primitives = static_cast<int>(generatePrimitives);
      generate.seed = raymarch::app::parseSeed(generateSeed);
      return raymarch::app::generateCommand(generate);
    }
    if (*benchCmd) {
      raymarch::app::parseSize(benchSize, bench.width, bench.height);
      if (!benchAa.empty()) {
        if (benchAa != "on" && benchAa != "off") return fail("--aa must be 'on' or 'off', got '" + benchAa + "'");
        bench.aa = benchAa == "on";
      }
      if (*benchBouncesOption) {
        if (benchBounces < 0 || benchBounces > 5)
          return fail("--bounces must be 0 to 5, got " + std::to_string(benchBounces));
        bench.bounces = benchBounces;
      }
      if (*benchFootprintOption) bench.hitFootprint = benchFootprint;
      if (*benchNaiveFramesOption) bench.naiveFrames = benchNaiveFrames;
      if (bench.quality && bench.naiveFrames == 0) return fail("--quality needs the naive mode (--naive-frames 0 leaves it out)");
      bench.device = benchGpu ? DevicePreference::Gpu : benchCpu ? DevicePreference::Cpu : DevicePreference::Any;
      return raymarch::app::benchCommand(bench);
    }
    return raymarch::app::infoCommand(infoGpu   ? DevicePreference::Gpu
                                      : infoCpu ? DevicePreference::Cpu
                                                : DevicePreference::Any);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
