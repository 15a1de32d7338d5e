// Puts the compute shader's image on screen with two triangles.
//
//   raymarch::viewer::PresentPass present;
//   present.draw(renderer.colorTexture(), framebufferWidth, framebufferHeight);
#pragma once

#include "gpu/program.h"

namespace raymarch::viewer {

class PresentPass {
 public:
  PresentPass();
  ~PresentPass();
  PresentPass(const PresentPass&) = delete;
  PresentPass& operator=(const PresentPass&) = delete;

  void draw(unsigned texture, int framebufferWidth, int framebufferHeight);

 private:
  gpu::Program program_;
  unsigned vertexArray_ = 0;
};

}  // namespace raymarch::viewer
