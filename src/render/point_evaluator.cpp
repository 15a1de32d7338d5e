#include "render/point_evaluator.h"

#include <epoxy/gl.h>

#include <string>

#include "gpu/embedded_shaders.h"
#include "gpu/gl_check.h"

namespace raymarch::render {
namespace {

constexpr const char* kShaderName = "evaluate.comp.glsl";
constexpr GLuint kLocalSize = 64;  // as in the shader

}  // namespace

PointEvaluator::PointEvaluator() {
  program_ = gpu::Program::compute(kShaderName, gpu::embeddedProgramSource(kShaderName));
  sceneCode_ = std::string(gpu::embeddedShader("scene.lib.glsl"));
  glCreateBuffers(4, buffers_);
}

PointEvaluator::~PointEvaluator() { glDeleteBuffers(4, buffers_); }

std::vector<PointResult> PointEvaluator::evaluate(const GpuScene& gpu,
                                                  const std::vector<glm::vec3>& points) {
  if (points.empty()) return {};
  if (gpu.shaderCode != sceneCode_ && !gpu.shaderCode.empty()) {
    program_ = gpu::Program::compute(kShaderName, programSourceWithSceneCode(kShaderName, gpu.shaderCode));
    sceneCode_ = gpu.shaderCode;
  }
  std::vector<float> variables(gpu.variables.begin(), gpu.variables.end());
  if (variables.empty()) variables.push_back(0.0f);
  GL_CHECK(glNamedBufferData(buffers_[3], static_cast<GLsizeiptr>(variables.size() * sizeof(float)),
                             variables.data(), GL_STATIC_DRAW));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, buffers_[3]);
  // NOTE: a zero-sized storage buffer cannot be bound, so an empty scene uploads one record.
  const std::vector<GpuNode> one(1);
  const std::vector<GpuNode>& nodes = gpu.nodes.empty() ? one : gpu.nodes;
  std::vector<glm::vec4> padded;
  padded.reserve(points.size());
  for (const glm::vec3& p : points) padded.emplace_back(p, 1.0f);
  const auto bytes = static_cast<GLsizeiptr>(padded.size() * sizeof(glm::vec4));
  GL_CHECK(glNamedBufferData(buffers_[0], static_cast<GLsizeiptr>(nodes.size() * sizeof(GpuNode)),
                             nodes.data(), GL_STATIC_DRAW));
  GL_CHECK(glNamedBufferData(buffers_[1], bytes, padded.data(), GL_STATIC_DRAW));
  GL_CHECK(glNamedBufferData(buffers_[2], bytes, nullptr, GL_STATIC_READ));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffers_[0]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, buffers_[1]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, buffers_[2]);
  glUseProgram(program_.id());
  glUniform1i(program_.uniform("uNodeCount"), static_cast<GLint>(gpu.nodes.size()));
  glUniform1i(program_.uniform("uPointCount"), static_cast<GLint>(points.size()));
  GL_CHECK(glDispatchCompute((static_cast<GLuint>(points.size()) + kLocalSize - 1) / kLocalSize, 1, 1));
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<glm::vec4> raw(points.size());
  GL_CHECK(glGetNamedBufferSubData(buffers_[2], 0, bytes, raw.data()));
  std::vector<PointResult> out;
  out.reserve(raw.size());
  for (const glm::vec4& r : raw)
    out.push_back({r.x, static_cast<unsigned>(r.y), static_cast<unsigned>(r.z)});
  return out;
}

}  // namespace raymarch::render
