// Headless GL through EGL: a hardware device (EGL_EXT_platform_device) or Mesa surfaceless.
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gpu/context.h"

namespace raymarch::gpu {
namespace {

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t len = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += len) {
    if ((p == list || p[-1] == ' ') && (p[len] == ' ' || p[len] == '\0')) return true;
  }
  return false;
}

std::string eglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(error);
  }
}

class EglContext final : public GlContext {
 public:
  EglContext(EGLDisplay display, const std::string& platform, bool debugOutput)
      : display_(display) {
    if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API)");
    EGLConfig config = EGL_NO_CONFIG_KHR;
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint count = 0;
    if (!eglChooseConfig(display_, configAttribs, &config, 1, &count) || count == 0) {
      // Surfaceless displays may expose no configs; a config-less context still works.
      if (!hasExtension(eglQueryString(display_, EGL_EXTENSIONS), "EGL_KHR_no_config_context"))
        fail("eglChooseConfig found no OpenGL config");
      config = EGL_NO_CONFIG_KHR;
    }
    std::vector<EGLint> attribs = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                   EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
    if (debugOutput) attribs.insert(attribs.end(), {EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE});
    attribs.push_back(EGL_NONE);
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, attribs.data());
    if (context_ == EGL_NO_CONTEXT) fail("eglCreateContext(OpenGL 4.5 core)");
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      fail("eglMakeCurrent(surfaceless)");
    queryInfo(platform);
    if (debugOutput) enableDebugOutput();
  }

  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    const std::string error = eglErrorName(eglGetError());
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    eglTerminate(display_);
    throw ContextError(what + " failed (" + error + ")");
  }

  EGLDisplay display_;
  EGLContext context_ = EGL_NO_CONTEXT;
};

bool isSoftwareRenderer(const std::string& renderer) {
  return renderer.find("llvmpipe") != std::string::npos ||
         renderer.find("softpipe") != std::string::npos;
}

// Each hardware EGL device in enumeration order; software devices are skipped.
std::unique_ptr<GlContext> tryHardwareDevice(bool debugOutput, std::string& why) {
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(clientExtensions, "EGL_EXT_device_enumeration") &&
      !hasExtension(clientExtensions, "EGL_EXT_device_base")) {
    why = "EGL has no device enumeration (EGL_EXT_device_enumeration)";
    return nullptr;
  }
  if (!hasExtension(clientExtensions, "EGL_EXT_platform_device")) {
    why = "EGL has no EGL_EXT_platform_device";
    return nullptr;
  }
  EGLDeviceEXT devices[16];
  EGLint count = 0;
  if (!eglQueryDevicesEXT(16, devices, &count) || count == 0) {
    why = "EGL lists no devices";
    return nullptr;
  }
  why = "no hardware EGL device";
  for (EGLint i = 0; i < count; ++i) {
    const char* deviceExtensions = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
    if (hasExtension(deviceExtensions, "EGL_MESA_device_software")) continue;
    EGLDisplay display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (display == EGL_NO_DISPLAY) continue;
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) continue;
    try {
      auto context = std::make_unique<EglContext>(display, "EGL device", debugOutput);
      if (isSoftwareRenderer(context->info().renderer)) continue;
      return context;
    } catch (const ContextError& error) {
      why = error.what();
    }
  }
  return nullptr;
}

std::unique_ptr<GlContext> surfacelessContext(bool debugOutput) {
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless"))
    throw ContextError("EGL has no Mesa surfaceless platform (install libegl-mesa0 and "
                       "libgl1-mesa-dri for llvmpipe)");
  EGLDisplay display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY,
                                                nullptr);
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor))
    throw ContextError("cannot initialise EGL's surfaceless display (" +
                       eglErrorName(eglGetError()) + ")");
  return std::make_unique<EglContext>(display, "EGL surfaceless", debugOutput);
}

}  // namespace

std::unique_ptr<GlContext> createHeadlessContext(DevicePreference preference, bool debugOutput) {
  if (preference == DevicePreference::Cpu) {
    // NOTE: Mesa reads this when the display initialises; it forces llvmpipe over any GPU.
    setenv("LIBGL_ALWAYS_SOFTWARE", "1", 1);
    auto context = surfacelessContext(debugOutput);
    if (!isSoftwareRenderer(context->info().renderer))
      throw ContextError("--cpu asked for llvmpipe but EGL gave '" + context->info().renderer +
                         "'");
    return context;
  }
  std::string why;
  if (auto context = tryHardwareDevice(debugOutput, why)) return context;
  if (preference == DevicePreference::Gpu)
    throw ContextError("no GPU found (" + why + "); use --cpu to render on llvmpipe");
  return surfacelessContext(debugOutput);
}

}  // namespace raymarch::gpu
