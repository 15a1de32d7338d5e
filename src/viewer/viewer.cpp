#include "viewer/viewer.h"

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>

#include <cstdio>

#include "gpu/context.h"
#include "render/renderer.h"
#include "viewer/fly_camera.h"
#include "viewer/present.h"

namespace raymarch::viewer {
namespace {

struct InputState {
  render::RenderSettings* settings = nullptr;
  bool settingsChanged = true;
};

void onKey(GLFWwindow* window, int key, int, int action, int) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  auto* state = static_cast<InputState*>(glfwGetWindowUserPointer(window));
  render::RenderSettings& s = *state->settings;
  switch (key) {
    case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(window, GLFW_TRUE); break;
    case GLFW_KEY_UP: s.bounces = std::min(s.bounces + 1, render::kMaxBounces); break;
    case GLFW_KEY_DOWN: s.bounces = std::max(s.bounces - 1, 0); break;
    case GLFW_KEY_F1:
      if (action == GLFW_PRESS) s.supersample = !s.supersample;
      break;
    default: return;
  }
  state->settingsChanged = true;
}

glm::vec2 movementInput(GLFWwindow* window) {
  auto down = [&](int key) { return glfwGetKey(window, key) == GLFW_PRESS ? 1.0f : 0.0f; };
  return {down(GLFW_KEY_W) - down(GLFW_KEY_S), down(GLFW_KEY_D) - down(GLFW_KEY_A)};
}

}  // namespace

int runViewer(scene::Scene scene, const ViewerOptions& options) {
  gpu::WindowContext context(options.width, options.height, "raymarch", options.debugOutput);
  GLFWwindow* window = context.window();
  glfwSwapInterval(options.vsync ? 1 : 0);
  std::fprintf(stderr, "raymarch: renderer %s (%s)\n", context.info().renderer.c_str(),
               context.info().platform.c_str());

  render::Renderer renderer(context.info());
  PresentPass present;
  FlyCamera fly(scene.camera);
  render::RenderSettings settings = scene.settings;
  InputState input{&settings};
  glfwSetWindowUserPointer(window, &input);
  glfwSetKeyCallback(window, onKey);
  glfwSetInputMode(window, GLFW_CURSOR, GLFW_CURSOR_DISABLED);
  if (glfwRawMouseMotionSupported()) glfwSetInputMode(window, GLFW_RAW_MOUSE_MOTION, GLFW_TRUE);

  double cursorX = 0.0, cursorY = 0.0;
  glfwGetCursorPos(window, &cursorX, &cursorY);
  const double start = glfwGetTime();
  double previous = start;
  double titleTime = start;
  int titleFrames = 0;
  double gpuMsSum = 0.0;
  bool uploaded = false;

  for (int frame = 0; !glfwWindowShouldClose(window); ++frame) {
    if (options.frames > 0 && frame >= options.frames) break;
    glfwPollEvents();
    const double now = glfwGetTime();
    const float dt = static_cast<float>(now - previous);
    previous = now;

    double x = 0.0, y = 0.0;
    glfwGetCursorPos(window, &x, &y);
    fly.turn(static_cast<float>(x - cursorX), static_cast<float>(y - cursorY));
    cursorX = x;
    cursorY = y;
    fly.move(movementInput(window), dt);

    int fbWidth = 0, fbHeight = 0;
    context.framebufferSize(fbWidth, fbHeight);
    if (fbWidth <= 0 || fbHeight <= 0) {  // minimised
      glfwWaitEvents();
      continue;
    }
    renderer.resize(std::min(fbWidth, render::kMaxImageSide), std::min(fbHeight, render::kMaxImageSide));
    if (!uploaded || scene.isAnimated()) {
      renderer.uploadScene(scene, now - start);
      uploaded = true;
    }
    renderer.render({fly.camera(), scene.sky, settings});
    present.draw(renderer.colorTexture(), fbWidth, fbHeight);
    glfwSwapBuffers(window);
    gpuMsSum += renderer.lastGpuMs();
    ++titleFrames;

    if (now - titleTime >= 0.5 || input.settingsChanged) {
      const double elapsed = std::max(now - titleTime, 1e-9);
      char title[256];
      std::snprintf(title, sizeof title,
                    "raymarch - %s - %.1f FPS, %.2f ms (GPU %.2f ms) - %dx%d, bounces %d, AA %s",
                    scene.file.c_str(), titleFrames / elapsed, 1000.0 * elapsed / titleFrames,
                    gpuMsSum / titleFrames, fbWidth, fbHeight, settings.bounces,
                    settings.supersample ? "on" : "off");
      glfwSetWindowTitle(window, title);
      titleTime = now;
      titleFrames = 0;
      gpuMsSum = 0.0;
      input.settingsChanged = false;
    }
  }
  return 0;
}

}  // namespace raymarch::viewer
