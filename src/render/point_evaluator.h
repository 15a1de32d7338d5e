// The shader's scene distance at a list of points (shaders/evaluate.comp.glsl): what the
// GPU computes, for tests against the C++ evaluator (src/sdf/evaluate.h).
//
//   raymarch::render::PointEvaluator evaluator;  // needs a current GL context
//   std::vector<raymarch::render::PointResult> r = evaluator.evaluate(gpu, points);
#pragma once

#include <glm/glm.hpp>

#include <string>
#include <vector>

#include "gpu/program.h"
#include "render/gpu_scene.h"

namespace raymarch::render {

struct PointResult {
  float distance = 0.0f;
  unsigned material = 0;
  unsigned object = 0;
};

class PointEvaluator {
 public:
  PointEvaluator();
  ~PointEvaluator();
  PointEvaluator(const PointEvaluator&) = delete;
  PointEvaluator& operator=(const PointEvaluator&) = delete;

  std::vector<PointResult> evaluate(const GpuScene& gpu, const std::vector<glm::vec3>& points);

 private:
  gpu::Program program_;
  std::string sceneCode_;  // the scene.lib.glsl the program was compiled with
  unsigned buffers_[4] = {0, 0, 0, 0};  // nodes, points, results, variables
};

}  // namespace raymarch::render
