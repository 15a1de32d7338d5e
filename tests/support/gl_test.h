// Shared helpers for the tests: one headless GL context for the whole test binary, scene
// rendering in one call, paths into the source tree and the test output folder.
//
//   raymarch::test::Frame frame = raymarch::test::renderScene(scene, 64, 64, /*t=*/0.0);
//   EXPECT_GT(frame.surface[3], 0.0f);  // first pixel's ray distance
#pragma once

#include <string>
#include <vector>

#include "gpu/context.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace raymarch::test {

// Created on first use (EGL: the GPU if any, else llvmpipe) and kept for the process.
gpu::GlContext& glContext();
render::Renderer& renderer();

struct Frame {
  int width = 0;
  int height = 0;
  std::vector<float> color;    // RGBA, bottom row first
  std::vector<float> surface;  // normal.xyz, t
};

// Renders with the scene's own camera and settings unless `settings` is given.
Frame renderScene(const scene::Scene& scene, int width, int height, double timeSeconds,
                  const render::RenderSettings* settings = nullptr, float poison = 0.0f,
                  bool usePoison = false);

std::string sourcePath(const std::string& relative);  // inside the source tree
std::string outputPath(const std::string& name);      // inside build/.../tests/output

}  // namespace raymarch::test
