// `raymarch view`: the window a person keeps open while designing a scene: fly and orbit
// cameras, an ImGui panel with live settings and parameter sliders, hot reload of the
// scene file, screenshots.
//
//   raymarch::viewer::ViewerOptions options;
//   raymarch::viewer::Viewer viewer("scenes/thesis.json", options);
//   return viewer.run();  // until ESC, the window closes, or options.frames
#pragma once

#include <glm/glm.hpp>

#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "render/settings.h"
#include "scene/scene.h"

namespace raymarch::viewer {

struct ViewerOptions {
  int width = 1280;  // window size in screen coordinates
  int height = 720;
  int frames = 0;    // quit after this many frames; 0 runs until closed
  bool vsync = true;
  bool debugOutput = false;         // GL debug-output callback
  bool showPanel = true;            // the ImGui panel (hidden: the image fills the window alone)
  float resolutionScale = 1.0f;     // compute image = framebuffer size * scale
  std::string screenshotPath;       // written from the last frame on exit, if set
  std::optional<scene::Camera> camera;  // replaces the scene's camera at start
  std::optional<double> timeSeconds;    // start at this scene time, paused (scripted use)
  render::DebugView view = render::DebugView::Shaded;
  int heatmapMaxSteps = 0;  // the steps and cost heat maps' red (RenderSettings); 0: maxSteps
};

enum class CameraMode { Fly, Orbit };

class Viewer {
 public:
  // Opens the window and loads the scene; throws (scene or context errors) if either fails.
  Viewer(std::string scenePath, ViewerOptions options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // Runs frames until the window closes or options.frames are done; returns an exit code.
  int run();
  // One frame: events, reload check, render, panel, present. False once the window should close.
  bool frame();

  // Reloads now if the scene file changed; frame() does this every 250 ms.
  void checkReload();
  // Writes the last rendered frame (the compute image, no panel) as a PNG.
  void screenshot(const std::string& path);

  // Starts a still of the given size through the headless-path renderer, rendered a band
  // per frame; written to `path` (or raymarch-still-<time>.png) when complete.
  void renderStill(int width, int height, bool supersample, const std::string& path = "");
  // Progress of the still in [0, 1), or -1 when none is rendering.
  float stillProgress() const;
  void setDebugView(render::DebugView view);
  // The view and heat-map scale shown (the panel's, kept across reloads of the scene file).
  render::DebugView debugView() const;
  int heatmapMaxSteps() const;
  // What a double-click does: the surface under the window point (screen coordinates from
  // the top left) becomes the orbit target, and the camera switches to orbit. False on sky.
  bool pickOrbitTarget(double windowX, double windowY);
  glm::vec3 orbitTarget() const;
  CameraMode cameraMode() const;
  // What a slider does: sets a scene parameter (clamped to its range) for the next frame.
  bool setParameter(const std::string& name, float value);

  // Writes the current camera into the scene file's "camera" (the rest of the text stays);
  // false, with the reason in the panel's status line, if it could not.
  bool writeCameraToSceneFile();

  // The error of the last failed reload ("" once a reload succeeds).
  const std::string& lastError() const;
  int reloadCount() const;
  int frameCount() const;
  // Size of the compute image: the framebuffer size times the resolution scale.
  glm::ivec2 imageSize() const;
  const scene::Scene& scene() const;
  scene::Camera camera() const;

 // Opaque; defined in viewer_state.h for the viewer's own files (loop, panel, callbacks).
  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace raymarch::viewer
