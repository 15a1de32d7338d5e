// GL_CHECK(call): runs a GL call and throws naming the call if it raised a GL error.
//
//   GL_CHECK(glBindImageTexture(0, texture, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F));
#pragma once

#include <epoxy/gl.h>

#include <stdexcept>
#include <string>

namespace raymarch::gpu {

inline void checkGlError(const char* call, const char* file, int line) {
  const GLenum error = glGetError();
  if (error == GL_NO_ERROR) return;
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", error);
  throw std::runtime_error(std::string(file) + ":" + std::to_string(line) + ": " + call +
                           " raised GL error " + code);
}

}  // namespace raymarch::gpu

#define GL_CHECK(call)                                        \
  do {                                                        \
    call;                                                     \
    ::raymarch::gpu::checkGlError(#call, __FILE__, __LINE__); \
  } while (0)
