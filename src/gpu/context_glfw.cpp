// Windowed GL through GLFW.
#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <string>

#include "gpu/context.h"

namespace raymarch::gpu {
namespace {

std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

// GLFW (and its display connection) is initialised once per process and ended at exit:
// reconnecting to the X server for every window was seen to fail now and then under Xvfb.
void initGlfwOnce() {
  static bool initialised = false;
  if (initialised) return;
  if (!glfwInit()) throw ContextError("cannot initialise GLFW: " + lastGlfwError());
  std::atexit(glfwTerminate);
  initialised = true;
}

}  // namespace

WindowContext::WindowContext(int width, int height, const std::string& title, bool debugOutput) {
  initGlfwOnce();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, debugOutput ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (window_ == nullptr)
    throw ContextError("cannot open a window with OpenGL 4.5 core: " + lastGlfwError());
  glfwMakeContextCurrent(window_);
  try {
    queryInfo("GLFW window");
  } catch (...) {
    glfwDestroyWindow(window_);
    throw;
  }
  if (debugOutput) enableDebugOutput();
}

WindowContext::~WindowContext() { glfwDestroyWindow(window_); }

void WindowContext::framebufferSize(int& width, int& height) const {
  glfwGetFramebufferSize(window_, &width, &height);
}

}  // namespace raymarch::gpu
