// Private to the viewer: the state shared by the window loop (viewer.cpp) and the ImGui
// panel (panel.cpp).
#pragma once

#include <deque>
#include <memory>
#include <string>

#include "gpu/context.h"
#include "render/renderer.h"
#include "viewer/file_watcher.h"
#include "viewer/fly_camera.h"
#include "viewer/orbit_camera.h"
#include "viewer/present.h"
#include "viewer/viewer.h"

namespace raymarch::viewer {

inline constexpr size_t kHistoryFrames = 240;

// A still at a chosen size rendered through a second, headless-path Renderer in bands, one
// band a frame, so the window stays responsive and shows progress.
struct StillJob {
  std::unique_ptr<render::Renderer> renderer;
  render::FrameInput input;
  int width = 0;
  int height = 0;
  int nextRow = 0;
  int bandRows = 1;
  std::string path;  // "" for raymarch-still-YYYYmmdd-HHMMSS.png
  float progress() const { return height > 0 ? static_cast<float>(nextRow) / height : 0.0f; }
};

struct Viewer::State {
  State(std::string path, ViewerOptions opts, scene::Scene loaded);

  std::string scenePath;
  ViewerOptions options;
  scene::Scene scene;  // the last scene that loaded and flattened
  render::RenderSettings settings;

  std::unique_ptr<gpu::WindowContext> context;
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<PresentPass> present;

  FileWatcher watcher;
  std::string error;      // last failed reload, "" when the scene is good
  std::string statusLine;  // last action (screenshot written, camera copied)
  int reloads = 0;
  int frames = 0;

  CameraMode mode = CameraMode::Fly;
  FlyCamera fly;
  OrbitCamera orbit;
  bool flying = false;  // right button held in fly mode: the cursor is captured
  bool orbiting = false;
  double cursorX = 0.0, cursorY = 0.0;
  double lastClickTime = -1.0;

  bool uploadNeeded = true;  // parameters, lights or the scene changed
  bool showHelp = false;
  bool vsyncApplied = true;  // the swap interval last set; the panel's checkbox may differ
  bool paused = false;
  double timeSeconds = 0.0;
  double startSeconds = 0.0;
  double previousSeconds = 0.0;
  double lastReloadCheck = 0.0;

  std::deque<float> gpuMs;  // frame-time graph
  std::deque<float> cpuMs;
  render::FrameStats stats;
  render::PassTimes passes;  // the last frame's passes (-1: no timer queries)

  int stillSize[2] = {1920, 1080};
  bool stillSupersample = true;
  std::unique_ptr<StillJob> still;

  scene::Camera camera() const { return mode == CameraMode::Fly ? fly.camera() : orbit.camera(); }
  void setCamera(const scene::Camera& c);
  void drawPanel();
  void drawHelp();
  bool writeCameraToScene();
  // Writes the current frame to raymarch-YYYYmmdd-HHMMSS.png; the outcome goes to statusLine.
  void takeScreenshot();
  void startStill(const std::string& path = "");
  // Double-click: the surface under the window point becomes the orbit target.
  bool pickOrbitTarget(double windowX, double windowY);
  // Renders the next band of the still, and writes it once complete.
  void continueStill();
};

}  // namespace raymarch::viewer
