// Shared helpers for the tests: one headless GL context for the whole test binary, scene
// rendering in one call, paths into the source tree and the test output folder.
//
//   raymarch::test::Frame frame = raymarch::test::renderScene(scene, 64, 64, /*t=*/0.0);
//   EXPECT_GT(frame.surface[3], 0.0f);  // first pixel's ray distance
#pragma once

#include <memory>
#include <string>
#include <utility>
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

// The acceleration `a` (the default) without its one approximation, the footprint hit test
// (render::Acceleration::footprintHit): then every fast path keeps the naive mode's hit points
// (the scene's hitEpsilon), and their images compare within rounding. The footprint test's
// own tests take the default.
render::Acceleration exact(render::Acceleration a = {});

// For a test's scope: the shared renderer with exact() (then the default again).
struct ExactHits {
  ExactHits() { renderer().setAcceleration(exact()); }
  ~ExactHits() { renderer().setAccelerated(true); }
  ExactHits(const ExactHits&) = delete;
  ExactHits& operator=(const ExactHits&) = delete;
};

// A renderer of its own, made with these environment variables set (the switches that a
// renderer reads at its construction, such as {"RAYMARCH_STEP_VOTE", "off"}), unset again after.
std::unique_ptr<render::Renderer> rendererWith(
    std::initializer_list<std::pair<const char*, const char*>> environment);

std::string sourcePath(const std::string& relative);  // inside the source tree
std::string outputPath(const std::string& name);      // inside build/.../tests/output

}  // namespace raymarch::test
