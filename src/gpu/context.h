// GL context layer: one small interface, two implementations chosen at run time.
//
//   auto ctx = raymarch::gpu::createHeadlessContext(raymarch::gpu::DevicePreference::Any);
//   std::printf("%s\n", ctx->info().renderer.c_str());
//   // ... GL 4.5 core calls work here (libepoxy dispatch) ...
//
// The headless context uses EGL: an NVIDIA (or other hardware) GPU through
// EGL_EXT_platform_device when one is present, otherwise Mesa's surfaceless platform,
// which gives llvmpipe on a machine with no GPU. The window context uses GLFW.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

struct GLFWwindow;

namespace raymarch::gpu {

enum class DevicePreference {
  Any,   // a hardware GPU if there is one, else llvmpipe
  Gpu,   // a hardware GPU or an error
  Cpu,   // Mesa's llvmpipe even where a GPU exists
};

struct ComputeLimits {
  int maxWorkGroupInvocations = 0;
  int maxWorkGroupSize[3] = {0, 0, 0};
  int maxWorkGroupCount[3] = {0, 0, 0};
  int maxSharedMemoryBytes = 0;
  int maxTextureSize = 0;
  int maxStorageBlockBytes = 0;
};

struct ContextInfo {
  std::string vendor;
  std::string renderer;
  std::string version;
  std::string glslVersion;
  std::string platform;  // "EGL device", "EGL surfaceless", "GLFW window"
  bool timerQueries = false;
  ComputeLimits limits;
};

class ContextError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  const ContextInfo& info() const { return info_; }

 protected:
  // Reads vendor, renderer, version and compute limits; call once the context is current.
  void queryInfo(const std::string& platform);
  ContextInfo info_;
};

// A GLFW window with a GL 4.5 core context, current on the calling thread.
class WindowContext : public GlContext {
 public:
  WindowContext(int width, int height, const std::string& title, bool debugOutput);
  ~WindowContext() override;
  WindowContext(const WindowContext&) = delete;
  WindowContext& operator=(const WindowContext&) = delete;

  GLFWwindow* window() const { return window_; }
  void framebufferSize(int& width, int& height) const;

 private:
  GLFWwindow* window_ = nullptr;
};

// Creates a headless GL 4.5 core context (EGL) and makes it current. Throws ContextError.
std::unique_ptr<GlContext> createHeadlessContext(DevicePreference preference,
                                                 bool debugOutput = false);

// Installs a GL debug-output callback that prints errors and warnings to stderr.
void enableDebugOutput();
// Number of GL_DEBUG_TYPE_ERROR messages the callback has seen (tests assert it stays 0).
int debugErrorCount();

}  // namespace raymarch::gpu
