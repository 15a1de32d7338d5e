#include "viewer/viewer.h"

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cstdio>
#include <ctime>

#include "render/camera.h"
#include "render/gpu_scene.h"
#include "util/image.h"
#include "viewer/viewer_state.h"

namespace raymarch::viewer {
namespace {

constexpr double kReloadPollSeconds = 0.25;
constexpr double kDoubleClickSeconds = 0.35;

Viewer::State& stateOf(GLFWwindow* window) {
  return *static_cast<Viewer::State*>(glfwGetWindowUserPointer(window));
}

bool uiWantsKeyboard() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard; }
bool uiWantsMouse() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse; }

// "<prefix>-YYYYmmdd-HHMMSS.png" in the working directory.
std::string timestampedName(const char* prefix) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return std::string(prefix) + "-" + stamp + ".png";
}

void onKey(GLFWwindow* window, int key, int, int action, int) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  if (uiWantsKeyboard()) return;
  Viewer::State& s = stateOf(window);
  switch (key) {
    case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(window, GLFW_TRUE); break;
    case GLFW_KEY_UP: s.settings.bounces = std::min(s.settings.bounces + 1, render::kMaxBounces); break;
    case GLFW_KEY_DOWN: s.settings.bounces = std::max(s.settings.bounces - 1, 0); break;
    case GLFW_KEY_F1:
      if (action == GLFW_PRESS) s.settings.supersample = !s.settings.supersample;
      break;
    case GLFW_KEY_H:
      if (action == GLFW_PRESS) s.showHelp = !s.showHelp;
      break;
    case GLFW_KEY_TAB:
      if (action == GLFW_PRESS) s.options.showPanel = !s.options.showPanel;
      break;
    case GLFW_KEY_O:
      if (action == GLFW_PRESS) {
        const scene::Camera c = s.camera();
        s.mode = s.mode == CameraMode::Fly ? CameraMode::Orbit : CameraMode::Fly;
        s.setCamera(c);
      }
      break;
    case GLFW_KEY_SPACE:
      if (action == GLFW_PRESS) s.paused = !s.paused;
      break;
    case GLFW_KEY_F12:
      if (action == GLFW_PRESS) s.takeScreenshot();
      break;
    default: break;
  }
}

void onMouseButton(GLFWwindow* window, int button, int action, int) {
  Viewer::State& s = stateOf(window);
  if (action == GLFW_RELEASE) {
    if (button == GLFW_MOUSE_BUTTON_RIGHT && s.flying) {
      s.flying = false;
      glfwSetInputMode(window, GLFW_CURSOR, GLFW_CURSOR_NORMAL);
    }
    if (button == GLFW_MOUSE_BUTTON_LEFT) s.orbiting = false;
    return;
  }
  if (uiWantsMouse()) return;
  glfwGetCursorPos(window, &s.cursorX, &s.cursorY);
  if (button == GLFW_MOUSE_BUTTON_RIGHT && s.mode == CameraMode::Fly) {
    // NOTE: the cursor is captured only while flying, so the panel stays usable.
    s.flying = true;
    glfwSetInputMode(window, GLFW_CURSOR, GLFW_CURSOR_DISABLED);
    if (glfwRawMouseMotionSupported()) glfwSetInputMode(window, GLFW_RAW_MOUSE_MOTION, GLFW_TRUE);
  }
  if (button == GLFW_MOUSE_BUTTON_LEFT) {
    const double now = glfwGetTime();
    if (now - s.lastClickTime < kDoubleClickSeconds) {
      s.pickOrbitTarget(s.cursorX, s.cursorY);
      s.lastClickTime = -1.0;
    } else {
      s.lastClickTime = now;
      s.orbiting = s.mode == CameraMode::Orbit;
    }
  }
}

void onScroll(GLFWwindow* window, double, double dy) {
  if (uiWantsMouse()) return;
  Viewer::State& s = stateOf(window);
  if (s.mode == CameraMode::Orbit) s.orbit.zoom(static_cast<float>(dy));
}

glm::vec2 movementInput(GLFWwindow* window) {
  auto down = [&](int key) { return glfwGetKey(window, key) == GLFW_PRESS ? 1.0f : 0.0f; };
  return {down(GLFW_KEY_W) - down(GLFW_KEY_S), down(GLFW_KEY_D) - down(GLFW_KEY_A)};
}

void pushHistory(std::deque<float>& history, float value) {
  history.push_back(value);
  while (history.size() > kHistoryFrames) history.pop_front();
}

}  // namespace

Viewer::State::State(std::string path, ViewerOptions opts, scene::Scene loaded)
    : scenePath(std::move(path)),
      options(std::move(opts)),
      scene(std::move(loaded)),
      settings(scene.settings),
      fly(scene.camera),
      orbit(scene.camera, 10.0f) {}

void Viewer::State::takeScreenshot() {
  const std::string path = timestampedName("raymarch");
  try {
    util::writePng(path, util::toRgba8(renderer->readColor(), renderer->width(), renderer->height()));
    statusLine = "wrote " + path;
  } catch (const std::exception& e) {
    statusLine = e.what();
  }
  std::fprintf(stderr, "raymarch: %s\n", statusLine.c_str());
}

void Viewer::State::startStill(const std::string& path) {
  auto job = std::make_unique<StillJob>();
  job->path = path;
  job->width = std::clamp(stillSize[0], 1, render::kMaxImageSide);
  job->height = std::clamp(stillSize[1], 1, render::kMaxImageSide);
  try {
    job->renderer = std::make_unique<render::Renderer>(context->info());
    job->renderer->resize(job->width, job->height);
    job->renderer->uploadScene(scene, timeSeconds);
  } catch (const std::exception& e) {
    statusLine = std::string("still not started: ") + e.what();
    return;
  }
  job->input = {camera(), scene.sky, settings};
  job->input.settings.supersample = stillSupersample;
  // About 64k pixels a band keeps each frame short even on llvmpipe.
  job->bandRows = std::max(1, 65536 / job->width);
  still = std::move(job);
  statusLine = "rendering a " + std::to_string(still->width) + "x" + std::to_string(still->height) + " still";
}

void Viewer::State::continueStill() {
  StillJob& job = *still;
  const int rows = std::min(job.bandRows, job.height - job.nextRow);
  job.renderer->render(job.input, {0, job.nextRow, job.width, rows});
  job.renderer->finishMs();
  job.nextRow += rows;
  if (job.nextRow < job.height) return;
  const std::string name = job.path.empty() ? timestampedName("raymarch-still") : job.path;
  try {
    util::writePng(name, util::toRgba8(job.renderer->readColor(), job.width, job.height));
    statusLine = "wrote " + name;
  } catch (const std::exception& e) {
    statusLine = e.what();
  }
  std::fprintf(stderr, "raymarch: %s\n", statusLine.c_str());
  still.reset();
}

bool Viewer::State::pickOrbitTarget(double windowX, double windowY) {
  int windowW = 0, windowH = 0;
  glfwGetWindowSize(context->window(), &windowW, &windowH);
  // Window coordinates run top-down; the image's rows bottom-up.
  const float px = static_cast<float>(windowX / std::max(windowW, 1)) * renderer->width();
  const float py = (1.0f - static_cast<float>(windowY / std::max(windowH, 1))) * renderer->height();
  const glm::vec4 surface =
      renderer->surfaceAt(std::clamp(static_cast<int>(px), 0, renderer->width() - 1),
                          std::clamp(static_cast<int>(py), 0, renderer->height() - 1));
  if (surface.w <= 0.0f) return false;  // the sky
  const scene::Camera c = camera();
  const glm::vec3 hit = c.position +
                        render::cameraRayDirection(c, renderer->width(), renderer->height(), px, py) * surface.w;
  mode = CameraMode::Orbit;
  orbit = OrbitCamera(c, glm::length(hit - c.position));
  orbit.setTarget(hit);
  statusLine = "orbit target set";
  return true;
}

void Viewer::State::setCamera(const scene::Camera& c) {
  fly = FlyCamera(c);
  orbit = OrbitCamera(c, orbit.distance());
}

Viewer::Viewer(std::string scenePath, ViewerOptions options) {
  scene::Scene scene = scene::loadScene(scenePath);
  render::flattenScene(scene, 0.0);  // fail now on a tree the shader cannot take
  if (options.camera) scene.camera = *options.camera;
  state_ = std::make_unique<State>(std::move(scenePath), std::move(options), std::move(scene));
  State& s = *state_;
  s.context = std::make_unique<gpu::WindowContext>(s.options.width, s.options.height, "raymarch",
                                                   s.options.debugOutput);
  GLFWwindow* window = s.context->window();
  glfwSwapInterval(s.options.vsync ? 1 : 0);
  s.vsyncApplied = s.options.vsync;
  std::fprintf(stderr, "raymarch: renderer %s (%s)\n", s.context->info().renderer.c_str(),
               s.context->info().platform.c_str());
  s.renderer = std::make_unique<render::Renderer>(s.context->info());
  s.present = std::make_unique<PresentPass>();
  s.watcher.watch({s.scenePath});

  glfwSetWindowUserPointer(window, &s);
  // Our callbacks first: ImGui's backend chains to them.
  glfwSetKeyCallback(window, onKey);
  glfwSetMouseButtonCallback(window, onMouseButton);
  glfwSetScrollCallback(window, onScroll);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini littering the working directory
  float scaleX = 1.0f, scaleY = 1.0f;
  glfwGetWindowContentScale(window, &scaleX, &scaleY);
  ImGui::GetStyle().ScaleAllSizes(scaleX);
  ImGui::GetIO().FontGlobalScale = scaleX;
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 450 core");

  s.settings.view = s.options.view;
  s.settings.heatmapMaxSteps = s.options.heatmapMaxSteps;
  if (s.options.timeSeconds) {
    s.timeSeconds = *s.options.timeSeconds;
    s.paused = true;
  }
  s.startSeconds = s.previousSeconds = glfwGetTime();
  glfwGetCursorPos(window, &s.cursorX, &s.cursorY);
}

Viewer::~Viewer() {
  if (!state_ || !ImGui::GetCurrentContext()) return;
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

void Viewer::checkReload() {
  State& s = *state_;
  if (!s.watcher.poll()) return;
  try {
    scene::Scene next = scene::loadScene(s.scenePath);
    // Keep slider values for parameters that still exist.
    for (scene::Parameter& p : next.parameters)
      if (const int old = s.scene.findParameter(p.name); old >= 0)
        p.value = std::clamp(s.scene.parameters[static_cast<size_t>(old)].value, p.minimum, p.maximum);
    // Uploading finds the errors that only flattening or the shader compile see (custom
    // GLSL); on failure the renderer keeps the last good scene's program and buffers.
    s.renderer->uploadScene(next, s.timeSeconds);
    s.scene = std::move(next);
    // The file's render settings, with the viewer's own choices kept: the view and its scale.
    const render::DebugView view = s.settings.view;
    const int heatmapMaxSteps = s.settings.heatmapMaxSteps;
    s.settings = s.scene.settings;
    s.settings.view = view;
    s.settings.heatmapMaxSteps = heatmapMaxSteps;
    if (!s.error.empty()) std::fprintf(stderr, "raymarch: %s reloaded, error cleared\n", s.scenePath.c_str());
    else std::fprintf(stderr, "raymarch: %s reloaded\n", s.scenePath.c_str());
    s.error.clear();
    ++s.reloads;
  } catch (const std::exception& e) {
    // NOTE: the last good scene keeps rendering.
    s.error = e.what();
    std::fprintf(stderr, "raymarch: error: %s (still showing the last good scene)\n", e.what());
  }
}

bool Viewer::frame() {
  State& s = *state_;
  GLFWwindow* window = s.context->window();
  if (glfwWindowShouldClose(window)) return false;
  glfwPollEvents();
  const double now = glfwGetTime();
  const float dt = static_cast<float>(now - s.previousSeconds);
  s.previousSeconds = now;
  if (!s.paused) s.timeSeconds += dt;
  if (now - s.lastReloadCheck >= kReloadPollSeconds) {
    s.lastReloadCheck = now;
    checkReload();
  }

  double x = 0.0, y = 0.0;
  glfwGetCursorPos(window, &x, &y);
  const float dx = static_cast<float>(x - s.cursorX), dy = static_cast<float>(y - s.cursorY);
  s.cursorX = x;
  s.cursorY = y;
  if (s.mode == CameraMode::Fly) {
    if (s.flying) s.fly.turn(dx, dy);
    if (!uiWantsKeyboard()) s.fly.move(movementInput(window), dt);
  } else if (s.orbiting && glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
    s.orbit.drag(dx, dy);
  }

  int fbWidth = 0, fbHeight = 0;
  s.context->framebufferSize(fbWidth, fbHeight);
  if (fbWidth <= 0 || fbHeight <= 0) {  // minimised
    glfwWaitEventsTimeout(0.1);
    return true;
  }
  const float scale = std::clamp(s.options.resolutionScale, 0.1f, 2.0f);
  const int imageW = std::clamp(static_cast<int>(fbWidth * scale), 1, render::kMaxImageSide);
  const int imageH = std::clamp(static_cast<int>(fbHeight * scale), 1, render::kMaxImageSide);
  s.renderer->resize(imageW, imageH);
  if (s.uploadNeeded || s.scene.isAnimated()) {
    s.renderer->uploadScene(s.scene, s.timeSeconds);
    s.uploadNeeded = false;
  }
  s.renderer->render({s.camera(), s.scene.sky, s.settings});
  pushHistory(s.gpuMs, static_cast<float>(s.renderer->lastGpuMs()));
  s.stats = s.renderer->lastStats();
  s.passes = s.renderer->lastPassTimes();
  if (s.still) s.continueStill();
  pushHistory(s.cpuMs, dt * 1000.0f);

  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, fbWidth, fbHeight);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  s.present->draw(s.renderer->colorTexture(), fbWidth, fbHeight);

  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (s.options.showPanel) s.drawPanel();
  if (s.showHelp) s.drawHelp();
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  glfwSwapBuffers(window);
  if (s.options.vsync != s.vsyncApplied) {
    glfwSwapInterval(s.options.vsync ? 1 : 0);
    s.vsyncApplied = s.options.vsync;
  }

  ++s.frames;
  if (s.frames % 30 == 0 || s.frames == 1) {
    char title[256];
    const float cpu = s.cpuMs.empty() ? 0.0f : s.cpuMs.back();
    std::snprintf(title, sizeof title, "raymarch - %s - %.1f FPS, %.2f ms - %dx%d%s",
                  s.scenePath.c_str(), cpu > 0 ? 1000.0f / cpu : 0.0f, cpu, imageW, imageH,
                  s.error.empty() ? "" : " - ERROR");
    glfwSetWindowTitle(window, title);
  }
  return !glfwWindowShouldClose(window);
}

int Viewer::run() {
  State& s = *state_;
  while (frame()) {
    if (s.options.frames > 0 && s.frames >= s.options.frames) break;
  }
  if (!s.options.screenshotPath.empty()) screenshot(s.options.screenshotPath);
  return 0;
}

void Viewer::screenshot(const std::string& path) {
  const render::Renderer& r = *state_->renderer;
  util::writePng(path, util::toRgba8(r.readColor(), r.width(), r.height()));
}

void Viewer::renderStill(int width, int height, bool supersample, const std::string& path) {
  state_->stillSize[0] = width;
  state_->stillSize[1] = height;
  state_->stillSupersample = supersample;
  state_->startStill(path);
}

float Viewer::stillProgress() const { return state_->still ? state_->still->progress() : -1.0f; }

void Viewer::setDebugView(render::DebugView view) { state_->settings.view = view; }
render::DebugView Viewer::debugView() const { return state_->settings.view; }
int Viewer::heatmapMaxSteps() const { return state_->settings.heatmapMaxSteps; }

bool Viewer::pickOrbitTarget(double windowX, double windowY) {
  return state_->pickOrbitTarget(windowX, windowY);
}

glm::vec3 Viewer::orbitTarget() const { return state_->orbit.target(); }

CameraMode Viewer::cameraMode() const { return state_->mode; }

bool Viewer::setParameter(const std::string& name, float value) {
  scene::Scene& scene = state_->scene;
  const int index = scene.findParameter(name);
  if (index < 0) return false;
  scene::Parameter& p = scene.parameters[static_cast<size_t>(index)];
  p.value = std::clamp(value, p.minimum, p.maximum);
  state_->uploadNeeded = true;
  return true;
}

bool Viewer::writeCameraToSceneFile() { return state_->writeCameraToScene(); }

const std::string& Viewer::lastError() const { return state_->error; }
int Viewer::reloadCount() const { return state_->reloads; }
int Viewer::frameCount() const { return state_->frames; }
glm::ivec2 Viewer::imageSize() const { return {state_->renderer->width(), state_->renderer->height()}; }
const scene::Scene& Viewer::scene() const { return state_->scene; }
scene::Camera Viewer::camera() const { return state_->camera(); }

}  // namespace raymarch::viewer
