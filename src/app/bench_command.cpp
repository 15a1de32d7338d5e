// `raymarch bench`: each scene rendered naive and accelerated in one process, side by side.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <optional>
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
  bool failed = false;  // the driver did not finish a frame (see frameFailed)
  double medianMs = 0.0;
  bool timerQuery = false;  // false: dispatch-to-glFinish wall time (llvmpipe, no timer)
  double raysPerSecond = 0.0;
  render::FrameStats stats;
  render::PassTimes passes;  // medians by pass (timer queries only)
  std::vector<double> frameMs;  // each measured frame's time, in order (what the median is of)
  int warmUpFrames = 0;
  std::vector<double> warmUpMs;  // each warm-up frame's time, as frameMs
  double startSeconds = 0.0;     // when its warm-up began, from the process's first mode
  // RAYMARCH_RESIDENCY=on: per pass that ran, the most work groups an SM ran at once
  // (render::Renderer::residency), over the SMs: least, median, most, and the SMs.
  std::vector<std::array<int, 5>> residency;  // pass, least, median, most, SMs
  std::array<double, 7> gridSimd{};  // with it, on the members' grid (render::Renderer::gridSimd)
};

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

// One measured frame: summed GPU ms (-1 without timer queries), wall ms, work counts over the
// whole image.
struct Frame {
  double gpuMs = 0.0;
  double wallMs = 0.0;
  render::FrameStats stats;
  render::PassTimes passes;  // summed over the bands
};

// One frame, in `bands` horizontal bands of the image (one dispatch set each, whole tile rows,
// at most one a tile row) when above 1: a driver may stop a dispatch that runs for seconds (a
// naive frame of thousands of primitives). Tiles are the image's, so the bands trace the rays
// of one dispatch; only adaptive AA's edge test stops at a band's border.
Frame renderFrame(render::Renderer& renderer, const render::FrameInput& input, int bands) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  Frame out;
  out.passes = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const int w = renderer.width(), h = renderer.height();
  // Band borders on tile rows, so that the cone pre-pass runs once a tile.
  const int tileRows = (h + render::kConeTile - 1) / render::kConeTile;
  bands = std::clamp(bands, 1, tileRows);
  for (int b = 0; b < bands; ++b) {
    const int y0 = std::min(h, tileRows * b / bands * render::kConeTile);
    const int y1 = b + 1 == bands ? h : std::min(h, tileRows * (b + 1) / bands * render::kConeTile);
    if (bands == 1)
      renderer.render(input);
    else
      renderer.render(input, {0, y0, w, y1 - y0});
    const double ms = renderer.lastGpuMs();
    out.gpuMs = out.gpuMs < 0.0 || ms < 0.0 ? -1.0 : out.gpuMs + ms;
    const render::PassTimes passes = renderer.lastPassTimes();
    out.passes.conePrePass += passes.conePrePass;
    out.passes.image += passes.image;
    out.passes.refine += passes.refine;
    out.passes.refineList += passes.refineList;
    out.passes.camera += passes.camera;
    out.passes.shadow += passes.shadow;
    const render::FrameStats band = renderer.lastStats();
    const double share = static_cast<double>(y1 - y0) / h;
    out.stats.meanStepsPerPixel += band.meanStepsPerPixel * share;
    out.stats.meanEvaluationsPerPixel += band.meanEvaluationsPerPixel * share;
    out.stats.meanPrimitivesPerPixel += band.meanPrimitivesPerPixel * share;
    out.stats.cutPixels += band.cutPixels;
    out.stats.refinedPixels += band.refinedPixels;
  }
  renderer.finishMs();
  out.wallMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return out;
}

// The warm-up's seconds: --warm-up, else kGpuWarmUpSeconds on a GPU and none (one frame) on
// llvmpipe, which has no slow first frames.
double warmUpSecondsFor(const BenchOptions& options, bool llvmpipe) {
  return options.warmUpSeconds.value_or(llvmpipe ? 0.0 : kGpuWarmUpSeconds);
}

// A frame the driver did not finish: no work counted (every frame evaluates the scene at
// least once a pixel), or a timer reading far past the wall time it took.
bool frameFailed(const Frame& f) {
  return f.stats.meanEvaluationsPerPixel <= 0.0 || (f.gpuMs >= 0.0 && f.gpuMs > 2.0 * f.wallMs + 1.0);
}

ModeResult measure(render::Renderer& renderer, const scene::Scene& scene, const BenchOptions& options,
                   const render::RenderSettings& settings, const render::Acceleration& acceleration, bool llvmpipe,
                   int frames) {
  renderer.setAcceleration(acceleration);
  renderer.uploadScene(scene, options.timeSeconds);
  const render::FrameInput input{scene.camera, scene.sky, settings};
  ModeResult out;
  // Warm-up: first-use costs (the pass programs' compiles at the first frame, buffer
  // residency, caches), and on NVIDIA's driver a freshly compiled program's first frames,
  // several times slower for a while after its compile (docs/gpu.md). The first frame, then
  // frames until the warm-up's seconds have passed since it ended.
  const double warmUpMs = 1000.0 * warmUpSecondsFor(options, llvmpipe);
  using Clock = std::chrono::steady_clock;
  static const Clock::time_point firstStart = Clock::now();
  out.startSeconds = std::chrono::duration<double>(Clock::now() - firstStart).count();
  Frame frame;
  std::vector<double> warmUpGpu, warmUpWall;
  Clock::time_point warmUpStart;
  do {
    frame = renderFrame(renderer, input, options.bands);
    if (out.warmUpFrames++ == 0) warmUpStart = Clock::now();
    warmUpGpu.push_back(frame.gpuMs);
    warmUpWall.push_back(frame.wallMs);
  } while (!frameFailed(frame) && out.warmUpFrames < kMaxWarmUpFrames &&
           std::chrono::duration<double, std::milli>(Clock::now() - warmUpStart).count() < warmUpMs);
  std::vector<double> gpuMs, wallMs, coneMs, imageMs, refineMs, refineListMs, cameraMs, shadowMs;
  renderer.residency();  // counted from the measured frames on
  for (int i = 0; i < frames && !frameFailed(frame); ++i) {
    frame = renderFrame(renderer, input, options.bands);
    gpuMs.push_back(frame.gpuMs);
    wallMs.push_back(frame.wallMs);
    coneMs.push_back(frame.passes.conePrePass);
    imageMs.push_back(frame.passes.image);
    refineMs.push_back(frame.passes.refine);
    refineListMs.push_back(frame.passes.refineList);
    cameraMs.push_back(frame.passes.camera);
    shadowMs.push_back(frame.passes.shadow);
  }
  renderer.setAccelerated(true);
  if (frameFailed(frame)) {
    out.failed = true;
    out.medianMs = std::nan("");
    return out;
  }
  out.timerQuery = gpuMs.front() >= 0.0 && !(llvmpipe && median(gpuMs) < 0.001);
  out.frameMs = out.timerQuery ? gpuMs : wallMs;
  out.warmUpMs = out.timerQuery ? warmUpGpu : warmUpWall;
  out.medianMs = median(out.frameMs);
  if (out.timerQuery)
    out.passes = {median(coneMs), median(imageMs), median(refineMs), median(refineListMs), median(cameraMs), median(shadowMs)};
  const double cameraRays = static_cast<double>(options.width) * options.height * (settings.supersample ? 4.0 : 1.0);
  out.raysPerSecond = cameraRays / (out.medianMs / 1000.0);
  out.stats = frame.stats;
  std::vector<std::vector<int>> passes = renderer.residency();
  for (int pass = 0; pass < static_cast<int>(passes.size()); ++pass) {
    std::vector<int>& most = passes[static_cast<size_t>(pass)];
    if (most.empty()) continue;
    std::sort(most.begin(), most.end());
    out.residency.push_back({pass, most.front(), most[most.size() / 2], most.back(), static_cast<int>(most.size())});
  }
  out.gridSimd = renderer.gridSimd();
  return out;
}

// `--quality`: the "same or better image", as PSNR (dB, over the gamma-encoded RGB
// clamped to [0, 1], as shown) of the naive and the accelerated frame against a naive render
// at twice the size with the 2x2 grid, each 2x2 block averaged in linear light (16 camera rays
// a pixel); and against the same render with kConvergedSteps times the step limits (camera,
// reflection and shadow rays), where grazing rays that run out of steps at the scene's limits
// (a floor near the horizon) reach their surface. Each reference costs one naive frame of four
// times the pixels.
constexpr int kConvergedSteps = 8;

struct Quality {
  double naiveDb = 0.0;
  double acceleratedDb = 0.0;
  double naiveConvergedDb = 0.0;
  double acceleratedConvergedDb = 0.0;
};

std::vector<float> frameColor(render::Renderer& renderer, const scene::Scene& scene, double timeSeconds,
                              const render::RenderSettings& settings, const render::Acceleration& acceleration) {
  renderer.setAcceleration(acceleration);
  renderer.uploadScene(scene, timeSeconds);
  renderer.render({scene.camera, scene.sky, settings});
  std::vector<float> color = renderer.readColor();
  renderer.setAccelerated(true);
  return color;
}

Quality measureQuality(render::Renderer& renderer, const scene::Scene& scene, const BenchOptions& options,
                       const render::RenderSettings& settings) {
  const int w = options.width, h = options.height;
  const double gamma = settings.gamma;  // the shader's encoding of the shown image
  // The 16-ray reference of `fine`'s limits, gamma-encoded RGB.
  auto referenceOf = [&](render::RenderSettings fine) {
    fine.supersample = true;
    renderer.resize(2 * w, 2 * h);
    const std::vector<float> big = frameColor(renderer, scene, options.timeSeconds, fine, render::Acceleration::none());
    renderer.resize(w, h);
    std::vector<double> reference(static_cast<size_t>(w) * h * 3, 0.0);
    for (int y = 0; y < 2 * h; ++y)
      for (int x = 0; x < 2 * w; ++x)
        for (int c = 0; c < 3; ++c) {
          const double v = std::clamp(big[(static_cast<size_t>(y) * 2 * w + x) * 4 + c], 0.0f, 1.0f);
          reference[(static_cast<size_t>(y / 2) * w + x / 2) * 3 + c] += 0.25 * std::pow(v, gamma);
        }
    for (double& v : reference) v = std::pow(v, 1.0 / gamma);
    return reference;
  };
  auto psnr = [](const std::vector<double>& reference, const std::vector<float>& image) {
    double se = 0.0;
    for (size_t i = 0; i < reference.size(); ++i) {
      const double d = std::clamp(image[i / 3 * 4 + i % 3], 0.0f, 1.0f) - reference[i];
      se += d * d;
    }
    return 10.0 * std::log10(1.0 / std::max(se / static_cast<double>(reference.size()), 1e-20));
  };
  render::RenderSettings converged = settings;
  converged.maxSteps *= kConvergedSteps;
  converged.reflectionMaxSteps *= kConvergedSteps;
  converged.shadowMaxSteps *= kConvergedSteps;
  const std::vector<double> reference = referenceOf(settings), convergedReference = referenceOf(converged);
  const std::vector<float> naive = frameColor(renderer, scene, options.timeSeconds, settings, render::Acceleration::none());
  const std::vector<float> fast = frameColor(renderer, scene, options.timeSeconds, settings, render::Acceleration{});
  return {psnr(reference, naive), psnr(reference, fast), psnr(convergedReference, naive), psnr(convergedReference, fast)};
}

// `--parts`: the acceleration built up one part at a time, each row adding one to the last
// (the last row is the accelerated mode).
struct Part {
  const char* name;
  render::Acceleration acceleration;
};
// Each lists every part (render::Acceleration's members in order; the light exit comes with
// the plane march, which it needs), so that none is on by its default.
const Part kParts[] = {
    {"+guards", {true, false, false, false, false, false, false, false, false, false, false, false, false, false, false}},
    {"+cone start", {true, true, false, false, false, false, false, false, false, false, false, false, false, false, false}},
    {"+adaptive AA", {true, true, false, true, false, false, false, false, false, false, false, false, false, false, false}},
    {"+compiled walk", {true, true, false, true, true, false, false, false, false, false, false, false, false, false, false}},
    {"+umbra exit", {true, true, false, true, true, false, false, true, false, false, false, false, false, false, false}},
    {"+bounce queue", {true, true, false, true, true, false, false, true, true, false, false, false, false, false, false}},
    {"+pixel queue", {true, true, false, true, true, false, false, true, true, true, false, false, false, false, false}},
    {"+grid, large", {true, true, false, true, true, false, true, true, true, true, false, false, false, false, false}},
    {"+plane march", {true, true, false, true, true, false, true, true, true, true, true, true, false, false, false}},
    {"+source skip", {true, true, false, true, true, false, true, true, true, true, true, true, false, true, false}},
    {"+camera pass", {true, true, false, true, true, false, true, true, true, true, true, true, false, true, true}},
    {"+footprint hit", render::Acceleration{}},  // the rest: the accelerated mode itself
};
// Measured beside the parts: the accelerated mode with the members' grid at any size
// (render::Acceleration::grid), and with the opt-in tile culling.
const Part kBesideParts[] = {
    {"members' grid", render::Acceleration::withGrid()},
    {"+tile culling", {true, true, true, true, true, false, true, true, true, true, true}},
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
  if (m.failed) return "{\"median_ms\": null, \"error\": \"frame not finished\"}";
  return std::string("{\"median_ms\": ") + jsonNumber(m.medianMs) + ", \"timing\": \"" +
         (m.timerQuery ? "timer query" : "dispatch to glFinish") + "\", \"rays_per_second\": " +
         jsonNumber(m.raysPerSecond) + ", \"steps_per_pixel\": " + jsonNumber(m.stats.meanStepsPerPixel) +
         ", \"sdf_evaluations_per_pixel\": " + jsonNumber(m.stats.meanEvaluationsPerPixel) +
         ", \"primitive_evaluations_per_pixel\": " + jsonNumber(m.stats.meanPrimitivesPerPixel) +
         ", \"cut_pixels\": " + jsonNumber(m.stats.cutPixels) +
         ", \"refined_pixels\": " + jsonNumber(m.stats.refinedPixels) +
         ", \"warm_up_frames\": " + std::to_string(m.warmUpFrames) + ", \"start_s\": " + jsonNumber(m.startSeconds) +
         ", \"warm_up_ms\": [" + [&] {
           std::string list;
           for (double ms : m.warmUpMs) list += (list.empty() ? "" : ", ") + jsonNumber(ms);
           return list;
         }() + "]" +
         (m.timerQuery ? ", \"pass_ms\": {\"cone_pre_pass\": " + jsonNumber(m.passes.conePrePass) +
                             ", \"image\": " + jsonNumber(m.passes.image) +
                             ", \"refine\": " + jsonNumber(m.passes.refine) +
                             ", \"refine_list\": " + jsonNumber(m.passes.refineList) +
                             ", \"camera_pass\": " + jsonNumber(m.passes.camera) +
                             ", \"shadow_pass\": " + jsonNumber(m.passes.shadow) + "}"
                       : "") +
         (m.residency.empty() ? "" : ", \"residency\": [" + [&] {
           std::string list;
           for (const auto& [pass, least, middle, most, sms] : m.residency)
             list += std::string(list.empty() ? "" : ", ") + "{\"pass\": " + std::to_string(pass) +
                     ", \"groups_least\": " + std::to_string(least) + ", \"groups_median\": " +
                     std::to_string(middle) + ", \"groups_most\": " + std::to_string(most) +
                     ", \"sms\": " + std::to_string(sms) + "}";
           return list;
         }() + "]") +
         (m.gridSimd[0] > 0.0 ? ", \"grid_simd\": {\"evaluations\": " + jsonNumber(m.gridSimd[0]) +
                                    ", \"group_one_cell\": " + jsonNumber(m.gridSimd[1]) + ", \"turns\": " +
                                    jsonNumber(m.gridSimd[2]) + ", \"bvh_turns\": " + jsonNumber(m.gridSimd[3]) +
                                    ", \"group_evaluations\": " + jsonNumber(m.gridSimd[4]) +
                                    ", \"group_lanes\": " + jsonNumber(m.gridSimd[5]) +
                                    ", \"group_turns\": " + jsonNumber(m.gridSimd[6]) + "}"
                              : "") +
         ", \"frame_ms\": [" + [&] {
           std::string list;
           for (double ms : m.frameMs) list += (list.empty() ? "" : ", ") + jsonNumber(ms);
           return list;
         }() + "]}";
}

// A full rebuild of the accelerated structure (records, bounds, guard boxes, the members' grid
// or the hierarchy, as render::prepareScene builds them): its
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
  // As the renderer rebuilds at an edit: into the lists of the last build (a first, untimed
  // build gives them their memory).
  render::PreparedScene prepared;
  render::prepareScene(scene, timeSeconds, render::Acceleration{}, prepared);
  for (int i = 0; i < 5; ++i) {
    const Clock::time_point start = Clock::now();
    render::prepareScene(scene, timeSeconds, render::Acceleration{}, prepared);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    out.primitives = render::primitiveRecords(prepared.gpu);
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
  auto context = gpu::createHeadlessContext(options.device, options.debugOutput);
  const gpu::ContextInfo& info = context->info();
  const bool llvmpipe = info.renderer.find("llvmpipe") != std::string::npos;
  std::printf("renderer: %s (%s)\n", info.renderer.c_str(), info.vendor.c_str());
  const double warmUpSeconds = warmUpSecondsFor(options, llvmpipe);
  char warmUp[64];
  if (warmUpSeconds > 0.0)
    std::snprintf(warmUp, sizeof warmUp, "a warm-up of %.3g s", warmUpSeconds);
  else
    std::snprintf(warmUp, sizeof warmUp, "one warm-up frame");
  std::printf("%dx%d, median of %d frames (naive: %d) after %s each, naive then accelerated%s\n",
              options.width, options.height, options.frames, options.naiveFrames.value_or(options.frames), warmUp,
              options.bands > 1 ? (", in " + std::to_string(options.bands) + " bands").c_str() : "");
  render::Renderer renderer(info);
  renderer.resize(options.width, options.height);
  // The driver's defaults (render::driverDefaults), so that a log says what it measured.
  std::printf("programs: %s; bounce queue %s, pixel queue %s; light exit %s with the walk's records in a uniform block"
              " (this driver's defaults)\n",
              renderer.passPrograms() ? "one a pass" : "one for all passes", renderer.bounceQueueAvailable() ? "on" : "off",
              renderer.pixelQueueAvailable() ? "on" : "off", renderer.lightExitWithBlock() ? "on" : "off");
  std::printf("%-28s %-13s %11s %12s %8s %10s %12s\n", "scene", "mode", "ms", "rays/s", "steps", "SDF evals",
              "primitives");
  std::string json = "{\"renderer\": " + jsonString(info.renderer) +
                     ", \"pass_programs\": " + (renderer.passPrograms() ? "true" : "false") +
                     ", \"bounce_queue\": " + (renderer.bounceQueueAvailable() ? "true" : "false") +
                     ", \"pixel_queue\": " + (renderer.pixelQueueAvailable() ? "true" : "false") +
                     ", \"light_exit_with_block\": " + (renderer.lightExitWithBlock() ? "true" : "false") +
                     ", \"width\": " + std::to_string(options.width) +
                     ", \"height\": " + std::to_string(options.height) + ", \"frames\": " + std::to_string(options.frames) +
                     ", \"naive_frames\": " + std::to_string(options.naiveFrames.value_or(options.frames)) +
                     ", \"bands\": " + std::to_string(options.bands) +
                     ", \"warm_up_seconds\": " + jsonNumber(warmUpSeconds) +
                     ", \"scenes\": [";
  bool anyFailed = false;
  for (size_t i = 0; i < scenes.size(); ++i) {
    render::RenderSettings settings = scenes[i].settings;
    if (options.aa) settings.supersample = *options.aa;
    if (options.bounces) settings.bounces = *options.bounces;
    if (options.hitFootprint) settings.hitFootprint = *options.hitFootprint;
    auto row = [&](const char* name, const ModeResult& m) {
      if (m.failed) {
        anyFailed = true;
        std::printf("%-28s %-13s frame not finished: the driver stopped it or lost the context (try --bands)\n",
                    options.scenePaths[i].c_str(), name);
        std::fflush(stdout);
        return;
      }
      std::printf("%-28s %-13s %11.3f %12.4g %8.1f %10.1f %12.1f\n", options.scenePaths[i].c_str(), name, m.medianMs,
                  m.raysPerSecond, m.stats.meanStepsPerPixel, m.stats.meanEvaluationsPerPixel,
                  m.stats.meanPrimitivesPerPixel);
      if (m.timerQuery)
        std::printf("%-28s %-13s passes: cone pre-pass %.3f ms, image %.3f ms (its camera pass %.3f ms, shadow pass "
                    "%.3f ms), refine %.3f ms (its list %.3f ms)\n",
                    "", "", m.passes.conePrePass, m.passes.image, m.passes.camera, m.passes.shadow, m.passes.refine,
                    m.passes.refineList);
      for (const auto& [pass, least, middle, most, sms] : m.residency)
        std::printf("%-28s %-13s pass %d: at most %d to %d work groups at once an SM (median %d, %d SMs)\n", "", "",
                    pass, least, most, middle, sms);
      if (const std::array<double, 7>& g = m.gridSimd; g[0] > 0.0 && g[4] > 0.0 && g[6] > 0.0)
        std::printf("%-28s %-13s grid: SIMD groups %.1f active at an evaluation, all in one cell at %.1f%% of them; "
                    "%.1f turns an evaluation (%.1f%% in the BVH), %.1f active a turn\n",
                    "", "", g[5] / g[4], 100.0 * g[1] / g[4], g[2] / g[0], 100.0 * g[3] / g[2], g[2] / g[6]);
      if (m.stats.refinedPixels > 0.0)
        std::printf("%-28s %-13s edge-adaptive AA refined %.0f pixels (%.1f%%)\n", "", "", m.stats.refinedPixels,
                    100.0 * m.stats.refinedPixels / (static_cast<double>(options.width) * options.height));
      if (m.stats.cutPixels > 0.0)
        std::printf("%-28s %-13s warning: %.0f pixels cut short by the driver (llvmpipe's loop limit): its "
                    "figures are not the scene's\n",
                    "", name, m.stats.cutPixels);
      std::fflush(stdout);  // a long run cut short keeps the rows it measured
    };
    const int naiveFrames = options.naiveFrames.value_or(options.frames);
    std::optional<ModeResult> naive;
    if (naiveFrames > 0) {
      naive = measure(renderer, scenes[i], options, settings, render::Acceleration::none(), llvmpipe, naiveFrames);
      row("naive", *naive);
    }
    std::string partsJson;
    for (const Part& part : kParts) {
      if (!options.parts || &part == &kParts[std::size(kParts) - 1]) continue;  // the last is the accelerated row
      const ModeResult m = measure(renderer, scenes[i], options, settings, part.acceleration, llvmpipe, options.frames);
      row(part.name, m);
      partsJson += std::string(partsJson.empty() ? "" : ", ") + "{\"name\": " + jsonString(part.name) +
                   ", \"result\": " + modeJson(m) + "}";
    }
    for (const Part& part : kBesideParts) {
      if (!options.parts) break;
      const ModeResult m = measure(renderer, scenes[i], options, settings, part.acceleration, llvmpipe, options.frames);
      row(part.name, m);
      partsJson += std::string(partsJson.empty() ? "" : ", ") + "{\"name\": " + jsonString(part.name) +
                   ", \"result\": " + modeJson(m) + "}";
    }
    const ModeResult fast =
        measure(renderer, scenes[i], options, settings, render::Acceleration{}, llvmpipe, options.frames);
    row("accelerated", fast);
    const double speedup = naive ? naive->medianMs / fast.medianMs : std::nan("");
    const Rebuild rebuild = measureRebuild(scenes[i], options.timeSeconds);
    if (naive && (naive->failed || fast.failed))
      std::printf("%-28s naive/accelerated: no ratio, a mode did not finish", "");
    else if (naive)
      std::printf("%-28s naive/accelerated: %.2fx time, %.1fx primitive evaluations%s", "", speedup,
                  naive->stats.meanPrimitivesPerPixel / std::max(fast.stats.meanPrimitivesPerPixel, 1e-9),
                  naive->timerQuery ? "" : " (times: dispatch to glFinish)");
    else
      std::printf("%-28s naive mode left out (--naive-frames 0)", "");
    std::printf("; structure rebuild %.3g ms (CPU)\n", rebuild.ms);
    std::string qualityJson;
    if (options.quality) {
      const Quality q = measureQuality(renderer, scenes[i], options, settings);
      std::printf("%-28s PSNR against the 16-sample naive render: naive %.2f dB, accelerated %.2f dB\n", "", q.naiveDb,
                  q.acceleratedDb);
      std::printf("%-28s the same with %dx the step limits (converged): naive %.2f dB, accelerated %.2f dB\n", "",
                  kConvergedSteps, q.naiveConvergedDb, q.acceleratedConvergedDb);
      qualityJson = ", \"psnr_db\": {\"reference\": \"naive, twice the size, 2x2 grid (16 rays a pixel)\", \"naive\": " +
                    jsonNumber(q.naiveDb) + ", \"accelerated\": " + jsonNumber(q.acceleratedDb) +
                    ", \"converged\": {\"step_limits\": " + std::to_string(kConvergedSteps) +
                    ", \"naive\": " + jsonNumber(q.naiveConvergedDb) +
                    ", \"accelerated\": " + jsonNumber(q.acceleratedConvergedDb) + "}}";
    }
    std::fflush(stdout);
    json += std::string(i ? ", " : "") + "{\"scene\": " + jsonString(options.scenePaths[i]) +
            ", \"primitives\": " + std::to_string(rebuild.primitives) +
            ", \"naive\": " + (naive ? modeJson(*naive) : "null") + ", \"accelerated\": " + modeJson(fast) +
            ", \"speedup\": " + jsonNumber(speedup) + ", \"rebuild_ms\": " + jsonNumber(rebuild.ms) +
            (options.parts ? ", \"parts\": [" + partsJson + "]" : "") + qualityJson + "}";
  }
  json += "]}\n";
  if (!options.jsonPath.empty()) {
    util::writeFileAtomically(options.jsonPath, json);
    std::printf("wrote %s\n", options.jsonPath.c_str());
  }
  if (anyFailed) std::fprintf(stderr, "raymarch: error: some frames were not finished (see above)\n");
  return anyFailed ? 1 : 0;
}

}  // namespace raymarch::app
