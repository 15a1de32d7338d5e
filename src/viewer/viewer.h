// `raymarch view`: a window with the reference design's fly camera.
//
//   raymarch::viewer::ViewerOptions options;
//   options.frames = 0;  // run until ESC or the window closes
//   return raymarch::viewer::runViewer(scene, options);
#pragma once

#include <string>

#include "render/settings.h"
#include "scene/scene.h"

namespace raymarch::viewer {

struct ViewerOptions {
  int width = 1280;   // window size in screen coordinates
  int height = 720;
  int frames = 0;     // quit after this many frames; 0 runs until closed
  bool vsync = true;
  bool debugOutput = false;  // GL debug-output callback
};

// Runs the window loop; returns the process exit code. Throws gpu::ContextError if no
// window can be opened.
int runViewer(scene::Scene scene, const ViewerOptions& options);

}  // namespace raymarch::viewer
