#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>
#include <vector>

#include "app/commands.h"
#include "render/renderer.h"
#include "scene/camera_io.h"
#include "scene/scene.h"
#include "util/image.h"

namespace raymarch::app {
namespace {

// Fails before any rendering if the PNG could not be written anyway.
void checkOutputPath(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (fs::is_directory(target)) throw std::runtime_error("cannot write '" + path + "': it is a directory");
  std::string extension = target.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
  if (extension != ".png")
    throw std::runtime_error("cannot write '" + path + "': only PNG output is supported (use a .png name)");
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(parent))
    throw std::runtime_error("cannot write '" + path + "': directory '" + parent.string() +
                             "' does not exist");
  if (::access(parent.c_str(), W_OK) != 0)
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

void parseSize(const std::string& text, int& width, int& height) {
  const size_t x = text.find_first_of("xX");
  auto parse = [&](const std::string& part) {
    if (part.empty() || part.size() > 9 || part.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("--size must be WIDTHxHEIGHT, e.g. 1920x1080, got '" + text + "'");
    return std::stoi(part);
  };
  if (x == std::string::npos)
    throw std::invalid_argument("--size must be WIDTHxHEIGHT, e.g. 1920x1080, got '" + text + "'");
  width = parse(text.substr(0, x));
  height = parse(text.substr(x + 1));
  if (width < 1 || height < 1 || width > render::kMaxImageSide || height > render::kMaxImageSide)
    throw std::invalid_argument("--size " + text + " is out of range: each side must be 1 to " +
                                std::to_string(render::kMaxImageSide));
}

int renderCommand(const RenderOptions& options) {
  scene::Scene scene = scene::loadScene(options.scenePath);
  if (!options.cameraJson.empty()) scene.camera = scene::parseCamera(options.cameraJson, scene.camera);
  checkOutputPath(options.outputPath);
  render::RenderSettings settings = scene.settings;
  if (options.aa) settings.supersample = *options.aa;
  if (options.bounces) settings.bounces = *options.bounces;
  if (options.hitFootprint) settings.hitFootprint = *options.hitFootprint;
  settings.view = options.view;
  settings.heatmapMaxSteps = options.heatmapMaxSteps;

  auto context = gpu::createHeadlessContext(options.device);
  const gpu::ContextInfo& info = context->info();
  std::printf("renderer: %s (%s, %s)\n", info.renderer.c_str(), info.vendor.c_str(),
              info.platform.c_str());

  render::Renderer renderer(info);
  renderer.setAccelerated(!options.naive);
  if (options.grid && !options.naive) renderer.setAcceleration(render::Acceleration::withGrid());
  renderer.resize(options.width, options.height);
  renderer.uploadScene(scene, options.timeSeconds);
  std::vector<double> gpuMs, frameMs;
  for (int i = 0; i < options.repeat; ++i) {
    renderer.render({scene.camera, scene.sky, settings});
    gpuMs.push_back(renderer.lastGpuMs());
    frameMs.push_back(renderer.finishMs());
  }
  const std::vector<float> pixels = renderer.readColor();
  util::writePng(options.outputPath, util::toRgba8(pixels, options.width, options.height));

  const render::FrameStats stats = renderer.lastStats();
  std::printf("frame: %dx%d, t=%g, AA %s, %d bounce%s, %s shadows, view %s\n", options.width,
              options.height, options.timeSeconds, settings.supersample ? "on" : "off",
              settings.bounces, settings.bounces == 1 ? "" : "s",
              settings.shadows == render::ShadowMode::Soft ? "soft" : "hard",
              render::debugViewName(settings.view));
  std::printf("work: %.1f steps, %.1f SDF evaluations and %.1f primitive evaluations per pixel (%s)\n",
              stats.meanStepsPerPixel, stats.meanEvaluationsPerPixel, stats.meanPrimitivesPerPixel,
              options.naive ? "naive" : "accelerated");
  if (stats.cutPixels > 0.0)
    std::fprintf(stderr,
                 "warning: %.0f of %d pixels are wrong: the driver cut their rays short (llvmpipe ends a "
                 "pixel's loops after 65 535 iterations in all); render on a GPU, or with fewer primitives a "
                 "pixel (the naive mode reaches the limit from about 1 000)\n",
                 stats.cutPixels, options.width * options.height);
  const std::string of = options.repeat > 1 ? " (median of " + std::to_string(options.repeat) + " frames)" : "";
  const bool llvmpipe = info.renderer.find("llvmpipe") != std::string::npos;
  if (gpuMs.front() < 0.0)
    std::printf("gpu time: unavailable (the driver has no timer queries)\n");
  else if (llvmpipe && median(gpuMs) < 0.001)
    std::printf("gpu time: not measured on llvmpipe (its timer queries skip compute dispatches)\n");
  else
    std::printf("gpu time: %.3f ms%s (timer query)\n", median(gpuMs), of.c_str());
  std::printf("frame time: %.3f ms%s (dispatch to glFinish)\nwrote %s\n", median(frameMs),
              of.c_str(), options.outputPath.c_str());
  return 0;
}

int infoCommand(gpu::DevicePreference device) {
  auto context = gpu::createHeadlessContext(device);
  const gpu::ContextInfo& info = context->info();
  const gpu::ComputeLimits& l = info.limits;
  std::printf("platform:       %s\n", info.platform.c_str());
  std::printf("vendor:         %s\n", info.vendor.c_str());
  std::printf("renderer:       %s\n", info.renderer.c_str());
  std::printf("version:        %s\n", info.version.c_str());
  std::printf("glsl:           %s\n", info.glslVersion.c_str());
  std::printf("timer queries:  %s\n", info.timerQueries ? "yes" : "no");
  std::printf("compute work group invocations: %d\n", l.maxWorkGroupInvocations);
  std::printf("compute work group size:        %d x %d x %d\n", l.maxWorkGroupSize[0],
              l.maxWorkGroupSize[1], l.maxWorkGroupSize[2]);
  std::printf("compute work group count:       %d x %d x %d\n", l.maxWorkGroupCount[0],
              l.maxWorkGroupCount[1], l.maxWorkGroupCount[2]);
  std::printf("compute shared memory:          %d bytes\n", l.maxSharedMemoryBytes);
  std::printf("max texture size:               %d\n", l.maxTextureSize);
  std::printf("max storage block:              %d bytes\n", l.maxStorageBlockBytes);
  return 0;
}

}  // namespace raymarch::app
