#include "viewer/present.h"

#include <epoxy/gl.h>

#include <string>

#include "gpu/embedded_shaders.h"

namespace raymarch::viewer {

PresentPass::PresentPass() {
  program_ = gpu::Program::graphics(
      "present.vert.glsl", std::string(gpu::embeddedShader("present.vert.glsl")),
      "present.frag.glsl", std::string(gpu::embeddedShader("present.frag.glsl")));
  // Core profile needs a bound vertex array even with no attributes.
  glCreateVertexArrays(1, &vertexArray_);
}

PresentPass::~PresentPass() { glDeleteVertexArrays(1, &vertexArray_); }

void PresentPass::draw(unsigned texture, int framebufferWidth, int framebufferHeight) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, framebufferWidth, framebufferHeight);
  glUseProgram(program_.id());
  glBindTextureUnit(0, texture);
  glBindVertexArray(vertexArray_);
  glDrawArrays(GL_TRIANGLES, 0, 6);
}

}  // namespace raymarch::viewer
