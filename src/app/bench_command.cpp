// `raymarch bench`: each scene rendered naive and accelerated in one process, side by side.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.h"
#include "render/gpu_scene.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "util/file.h"

namespace raymarch::app {
namespace {

struct ModeResult {
  double medianMs = 0.0;
  bool timerQuery = false;  // false: dispatch-to-glFinish wall time (llvmpipe, no timer)
  double raysPerSecond = 0.0;
  render::FrameStats stats;
};

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

ModeResult measure(render::Renderer& renderer, const scene::Scene& scene, const BenchOptions& options,
                   const render::RenderSettings& settings, const render::Acceleration& acceleration, bool llvmpipe) {
  renderer.setAcceleration(acceleration);
  renderer.uploadScene(scene, options.timeSeconds);
  const render::FrameInput frame{scene.camera, scene.sky, settings};
  renderer.render(frame);  // warm-up: first-use costs (buffer residency, caches)
  renderer.finishMs();
  std::vector<double> gpuMs, wallMs;
  for (int i = 0; i < options.frames; ++i) {
    renderer.render(frame);
    gpuMs.push_back(renderer.lastGpuMs());
    wallMs.push_back(renderer.finishMs());
  }
  ModeResult out;
  out.timerQuery = gpuMs.front() >= 0.0 && !(llvmpipe && median(gpuMs) < 0.001);
  out.medianMs = out.timerQuery ? median(gpuMs) : median(wallMs);
  const double cameraRays = static_cast<double>(options.width) * options.height * (settings.supersample ? 4.0 : 1.0);
  out.raysPerSecond = cameraRays / (out.medianMs / 1000.0);
  out.stats = renderer.lastStats();
  renderer.setAccelerated(true);
  return out;
}

// `--parts`: the acceleration built up one part at a time, each row adding one to the last
// (the last row is the accelerated mode).
struct Part {
  const char* name;
  render::Acceleration acceleration;
};
const Part kParts[] = {
    {"+guards", {true, false, false, false}},
    {"+cone start", {true, true, false, false}},
    {"+tile culling", {true, true, true, false}},
    {"+adaptive AA", {true, true, true, true}},
};

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// JSON has no infinity or NaN (a frame too fast for the timer's resolution): null.
std::string jsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

std::string modeJson(const ModeResult& m) {
  return std::string("{\"median_ms\": ") + jsonNumber(m.medianMs) + ", \"timing\": \"" +
         (m.timerQuery ? "timer query" : "dispatch to glFinish") + "\", \"rays_per_second\": " +
         jsonNumber(m.raysPerSecond) + ", \"steps_per_pixel\": " + jsonNumber(m.stats.meanStepsPerPixel) +
         ", \"sdf_evaluations_per_pixel\": " + jsonNumber(m.stats.meanEvaluationsPerPixel) +
         ", \"primitive_evaluations_per_pixel\": " + jsonNumber(m.stats.meanPrimitivesPerPixel) + "}";
}

// A full rebuild of the accelerated structure (records, bounds, hierarchy, guard boxes): its
// CPU time, what an edit that moves a primitive costs before the upload (median of 5), and
// the scene's primitive records (the x axis of a scaling plot; guards are not primitives).
struct Rebuild {
  double ms = 0.0;
  size_t primitives = 0;
};

Rebuild measureRebuild(const scene::Scene& scene, double timeSeconds) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> ms;
  Rebuild out;
  for (int i = 0; i < 5; ++i) {
    const Clock::time_point start = Clock::now();
    const render::GpuScene gpu = render::flattenScene(scene, timeSeconds, {.guards = true});
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    out.primitives = static_cast<size_t>(std::count_if(
        gpu.nodes.begin(), gpu.nodes.end(), [](const render::GpuNode& n) { return n.header.x < render::kOpUnion; }));
  }
  out.ms = median(ms);
  return out;
}

}  // namespace

int benchCommand(const BenchOptions& options) {
  if (!options.jsonPath.empty()) {  // fail before the long part, leaving nothing behind
    const std::string probe = options.jsonPath + ".probe";
    try {
      util::writeFileAtomically(probe, "");
    } catch (const std::exception& e) {  // the message names the path the user gave
      std::string message = e.what();
      for (size_t at; (at = message.find(probe)) != std::string::npos;) message.replace(at, probe.size(), options.jsonPath);
      throw std::runtime_error(message);
    }
    std::filesystem::remove(probe);
  }
  std::vector<scene::Scene> scenes;
  for (const std::string& path : options.scenePaths) scenes.push_back(scene::loadScene(path));
  auto context = gpu::createHeadlessContext(options.device);
  const gpu::ContextInfo& info = context->info();
  const bool llvmpipe = info.renderer.find("llvmpipe") != std::string::npos;
  std::printf("renderer: %s (%s)\n", info.renderer.c_str(), info.vendor.c_str());
  std::printf("%dx%d, median of %d frames after one warm-up frame, naive then accelerated\n", options.width,
              options.height, options.frames);
  std::printf("%-28s %-13s %11s %12s %8s %10s %12s\n", "scene", "mode", "ms", "rays/s", "steps", "SDF evals",
              "primitives");
  render::Renderer renderer(info);
  renderer.resize(options.width, options.height);
  std::string json = "{\"renderer\": " + jsonString(info.renderer) + ", \"width\": " + std::to_string(options.width) +
                     ", \"height\": " + std::to_string(options.height) + ", \"frames\": " + std::to_string(options.frames) +
                     ", \"scenes\": [";
  for (size_t i = 0; i < scenes.size(); ++i) {
    render::RenderSettings settings = scenes[i].settings;
    if (options.aa) settings.supersample = *options.aa;
    if (options.bounces) settings.bounces = *options.bounces;
    auto row = [&](const char* name, const ModeResult& m) {
      std::printf("%-28s %-13s %11.3f %12.4g %8.1f %10.1f %12.1f\n", options.scenePaths[i].c_str(), name, m.medianMs,
                  m.raysPerSecond, m.stats.meanStepsPerPixel, m.stats.meanEvaluationsPerPixel,
                  m.stats.meanPrimitivesPerPixel);
    };
    const ModeResult naive = measure(renderer, scenes[i], options, settings, render::Acceleration::none(), llvmpipe);
    row("naive", naive);
    std::string partsJson;
    for (const Part& part : kParts) {
      if (!options.parts || part.acceleration.adaptiveAA) continue;  // the last is the accelerated row
      const ModeResult m = measure(renderer, scenes[i], options, settings, part.acceleration, llvmpipe);
      row(part.name, m);
      partsJson += std::string(partsJson.empty() ? "" : ", ") + "{\"name\": " + jsonString(part.name) +
                   ", \"result\": " + modeJson(m) + "}";
    }
    const ModeResult fast = measure(renderer, scenes[i], options, settings, render::Acceleration{}, llvmpipe);
    row("accelerated", fast);
    const double speedup = naive.medianMs / fast.medianMs;
    const Rebuild rebuild = measureRebuild(scenes[i], options.timeSeconds);
    std::printf("%-28s naive/accelerated: %.2fx time, %.1fx primitive evaluations%s; structure rebuild %.3g ms (CPU)\n",
                "", speedup, naive.stats.meanPrimitivesPerPixel / std::max(fast.stats.meanPrimitivesPerPixel, 1e-9),
                naive.timerQuery ? "" : " (times: dispatch to glFinish)", rebuild.ms);
    json += std::string(i ? ", " : "") + "{\"scene\": " + jsonString(options.scenePaths[i]) +
            ", \"primitives\": " + std::to_string(rebuild.primitives) +
            ", \"naive\": " + modeJson(naive) + ", \"accelerated\": " + modeJson(fast) +
            ", \"speedup\": " + jsonNumber(speedup) + ", \"rebuild_ms\": " + jsonNumber(rebuild.ms) +
            (options.parts ? ", \"parts\": [" + partsJson + "]" : "") + "}";
  }
  json += "]}\n";
  if (!options.jsonPath.empty()) {
    util::writeFileAtomically(options.jsonPath, json);
    std::printf("wrote %s\n", options.jsonPath.c_str());
  }
  return 0;
}

}  // namespace raymarch::app
