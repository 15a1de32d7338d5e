#include "support/gl_test.h"

#include <cstdlib>
#include <filesystem>
#include <memory>

namespace raymarch::test {

gpu::GlContext& glContext() {
  static std::unique_ptr<gpu::GlContext> context =
      gpu::createHeadlessContext(gpu::DevicePreference::Any, /*debugOutput=*/true);
  return *context;
}

render::Renderer& renderer() {
  static render::Renderer instance(glContext().info());
  return instance;
}

std::unique_ptr<render::Renderer> rendererWith(
    std::initializer_list<std::pair<const char*, const char*>> environment) {
  for (const auto& [name, value] : environment) setenv(name, value, 1);
  auto made = std::make_unique<render::Renderer>(glContext().info());
  for (const auto& [name, value] : environment) unsetenv(name);
  return made;
}

render::Acceleration exact(render::Acceleration a) {
  a.footprintHit = false;
  return a;
}

Frame renderScene(const scene::Scene& scene, int width, int height, double timeSeconds,
                  const render::RenderSettings* settings, float poison, bool usePoison) {
  render::Renderer& r = renderer();
  r.resize(width, height);
  r.uploadScene(scene, timeSeconds);
  if (usePoison) r.fillOutputs(poison);
  r.render({scene.camera, scene.sky, settings ? *settings : scene.settings});
  return {width, height, r.readColor(), r.readSurface()};
}

namespace {

// The build's paths, unless the environment moves them (tests run on another machine).
std::string pathFromEnv(const char* variable, const char* fallback) {
  const char* value = std::getenv(variable);
  return value && *value ? value : fallback;
}

}  // namespace

std::string sourcePath(const std::string& relative) {
  return pathFromEnv("RAYMARCH_SOURCE_DIR", RAYMARCH_SOURCE_DIR) + "/" + relative;
}

std::string outputPath(const std::string& name) {
  const std::string dir = pathFromEnv("RAYMARCH_TEST_OUTPUT_DIR", RAYMARCH_TEST_OUTPUT_DIR);
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

}  // namespace raymarch::test
