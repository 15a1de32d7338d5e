#include <epoxy/gl.h>

#include <atomic>
#include <chrono>
#include <cstdio>

#include "gpu/context.h"

namespace raymarch::gpu {
namespace {

std::atomic<int> gDebugErrors{0};
// The process's start, near enough: messages say when they came (a driver's recompile, say,
// beside the frame times around it).
const std::chrono::steady_clock::time_point gStart = std::chrono::steady_clock::now();

std::string glString(GLenum name) {
  const auto* text = reinterpret_cast<const char*>(glGetString(name));
  return text ? text : "";
}

void GLAPIENTRY debugCallback(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei,
                              const GLchar* message, const void*) {
  (void)source;
  if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
  if (type == GL_DEBUG_TYPE_ERROR) ++gDebugErrors;
  const char* kind = type == GL_DEBUG_TYPE_ERROR ? "error" : "message";
  const double at = std::chrono::duration<double>(std::chrono::steady_clock::now() - gStart).count();
  std::fprintf(stderr, "raymarch: GL %s %u (at %.3f s): %s\n", kind, id, at, message);
}

}  // namespace

void GlContext::queryInfo(const std::string& platform) {
  info_.platform = platform;
  info_.vendor = glString(GL_VENDOR);
  info_.renderer = glString(GL_RENDERER);
  info_.version = glString(GL_VERSION);
  info_.glslVersion = glString(GL_SHADING_LANGUAGE_VERSION);
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 45)
    throw ContextError("OpenGL 4.5 is required, the driver gives " + info_.version + " (" +
                       info_.renderer + ")");
  auto& l = info_.limits;
  glGetIntegerv(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS, &l.maxWorkGroupInvocations);
  for (GLuint i = 0; i < 3; ++i) {
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_SIZE, i, &l.maxWorkGroupSize[i]);
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, i, &l.maxWorkGroupCount[i]);
  }
  glGetIntegerv(GL_MAX_COMPUTE_SHARED_MEMORY_SIZE, &l.maxSharedMemoryBytes);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &l.maxTextureSize);
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &l.maxStorageBlockBytes);
  GLint timerBits = 0;
  glGetQueryiv(GL_TIME_ELAPSED, GL_QUERY_COUNTER_BITS, &timerBits);
  info_.timerQueries = timerBits > 0;
}

int debugErrorCount() { return gDebugErrors.load(); }

void enableDebugOutput() {
  glEnable(GL_DEBUG_OUTPUT);
  glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  glDebugMessageCallback(debugCallback, nullptr);
}

}  // namespace raymarch::gpu
