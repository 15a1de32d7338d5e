// The `raymarch` subcommands, each a function from parsed options to an exit code.
//
//   raymarch::app::RenderOptions options{"scenes/thesis.json", "thesis.png"};
//   return raymarch::app::renderCommand(options);
#pragma once

#include <optional>
#include <string>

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
  gpu::DevicePreference device = gpu::DevicePreference::Any;
  int repeat = 1;                // frames rendered; the median GPU time is reported
  std::string cameraJson;        // replaces the scene's camera when set
  render::DebugView view = render::DebugView::Shaded;
};

int renderCommand(const RenderOptions& options);
int infoCommand(gpu::DevicePreference device);

// Parses "WIDTHxHEIGHT"; throws std::invalid_argument with a message naming the flag.
void parseSize(const std::string& text, int& width, int& height);

}  // namespace raymarch::app
