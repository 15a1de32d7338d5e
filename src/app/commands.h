// The `raymarch` subcommands, each a function from parsed options to an exit code.
//
//   raymarch::app::RenderOptions options{"scenes/thesis.json", "thesis.png"};
//   return raymarch::app::renderCommand(options);
//   return raymarch::app::generateCommand({/*primitives=*/1000, /*seed=*/1, "big.json"});
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "render/settings.h"

namespace raymarch::app {

struct RenderOptions {
  std::string scenePath;
  std::string outputPath;
  int width = 1080;
  int height = 1080;
  double timeSeconds = 0.0;
  std::optional<bool> aa;        // overrides the scene's setting when set
  std::optional<int> bounces;
  std::optional<float> hitFootprint;  // RenderSettings::hitFootprint
  gpu::DevicePreference device = gpu::DevicePreference::Any;
  int repeat = 1;                // frames rendered; the median GPU time is reported
  std::string cameraJson;        // replaces the scene's camera when set
  render::DebugView view = render::DebugView::Shaded;
  int heatmapMaxSteps = 0;       // the steps and cost heat maps' red (RenderSettings); 0: maxSteps
  bool naive = false;            // plain sphere tracing of the whole tree, the baseline
  bool grid = false;             // accelerated with the members' grid (render::Acceleration::grid)
};

int renderCommand(const RenderOptions& options);

struct BenchOptions {
  std::vector<std::string> scenePaths;
  int width = 1920;
  int height = 1080;
  int frames = 20;
  double timeSeconds = 0.0;
  std::optional<bool> aa;
  std::optional<int> bounces;
  std::optional<float> hitFootprint;  // RenderSettings::hitFootprint
  gpu::DevicePreference device = gpu::DevicePreference::Any;
  std::string jsonPath;  // also write the results as JSON when set
  bool parts = false;    // also each part of the acceleration, added one at a time
  // Frames of the naive mode (unset: `frames`); 0 leaves the naive mode out, for scene sizes
  // whose naive frame costs minutes.
  std::optional<int> naiveFrames;
  // Also the PSNR of the naive and the accelerated image against a high-sample naive render
  // (twice the size with the 2x2 grid, averaged down: 16 camera rays a pixel).
  bool quality = false;
  int bands = 1;  // each frame in this many horizontal bands, one dispatch set each
  // Warm-up frames before each mode's measured ones, for this many seconds of wall time (at
  // least one frame, at most kMaxWarmUpFrames). Unset: kGpuWarmUpSeconds on a GPU, one frame
  // on llvmpipe. NVIDIA's driver runs a program's first frames after its compile several times
  // slower for about 0.2 s (docs/gpu.md).
  std::optional<double> warmUpSeconds;
  bool debugOutput = false;  // print GL debug output (with the time it came)
};
inline constexpr double kGpuWarmUpSeconds = 1.0;
inline constexpr int kMaxWarmUpFrames = 1000;

// Renders each scene naive, then accelerated (with `parts`, also guards alone, then adding the
// cone start, tile culling), after a warm-up each (BenchOptions::warmUpSeconds), and prints (and writes as JSON) the
// median time, camera rays per second, steps, SDF and primitive evaluations per pixel, and
// the ratio naive / accelerated.
int benchCommand(const BenchOptions& options);
int infoCommand(gpu::DevicePreference device);

struct GenerateOptions {
  int primitives = 1000;  // the floor not counted; scene::generateScene's range
  std::uint64_t seed = 1;
  std::string outputPath;
};

// Writes a random benchmark scene (scene/generate.h) atomically and prints one line.
int generateCommand(const GenerateOptions& options);

// Parses "WIDTHxHEIGHT"; throws std::invalid_argument with a message naming the flag.
void parseSize(const std::string& text, int& width, int& height);
// Parses --seed, a whole number 0 to 2^64 - 1; throws std::invalid_argument otherwise.
std::uint64_t parseSeed(const std::string& text);

}  // namespace raymarch::app
