// The viewer in a real window (the test binary runs under Xvfb): hot reload keeps the last
// good scene on an error and picks up the fix, the screenshot equals the headless render,
// and GL debug output reports no errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <GLFW/glfw3.h>

#include "gpu/context.h"
#include "gpu/program.h"
#include "support/gl_test.h"
#include "util/image.h"
#include "viewer/viewer.h"

namespace raymarch {
namespace {

namespace fs = std::filesystem;

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Writes a file and moves its modification time forward, so that even a file system with
// coarse timestamps shows the change.
void writeScene(const std::string& path, const std::string& text) {
  static int bump = 0;
  std::ofstream(path, std::ios::trunc) << text;
  fs::last_write_time(path, fs::file_time_type::clock::now() + std::chrono::seconds(10 + bump++));
}

viewer::ViewerOptions smallWindow() {
  viewer::ViewerOptions options;
  options.width = 64;
  options.height = 48;
  options.vsync = false;
  options.timeSeconds = 1.0;
  return options;
}

// Largest channel difference, and the count of pixels differing by more than `tolerance`.
std::pair<int, int> difference(const util::Image8& a, const util::Image8& b, int tolerance) {
  int largest = 0, differing = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int pixel = 0;
    for (size_t c = 0; c < 3; ++c) pixel = std::max(pixel, std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])));
    largest = std::max(largest, pixel);
    differing += pixel > tolerance;
  }
  return {largest, differing};
}

TEST(Viewer, HotReloadKeepsTheLastGoodSceneAndPicksUpTheFix) {
  const std::string path = test::outputPath("hot_reload.json");
  const std::string good = readText(test::sourcePath("scenes/sphere.json"));
  writeScene(path, good);
  viewer::Viewer viewer(path, smallWindow());
  ASSERT_TRUE(viewer.frame());
  const std::string before = test::outputPath("hot_before.png");
  viewer.screenshot(before);

  // A broken file: the error names file:line:column, rendering goes on with the old scene.
  writeScene(path, "{\n  \"scene\": { \"type\": \"sphre\", \"radius\": 1 }\n}\n");
  viewer.checkReload();
  EXPECT_NE(viewer.lastError().find(path + ":2:22: unknown primitive or operator 'sphre'"), std::string::npos)
      << viewer.lastError();
  EXPECT_EQ(viewer.reloadCount(), 0);
  const int frames = viewer.frameCount();
  ASSERT_TRUE(viewer.frame());
  EXPECT_EQ(viewer.frameCount(), frames + 1);
  const std::string during = test::outputPath("hot_during.png");
  viewer.screenshot(during);
  EXPECT_EQ(difference(util::readPng(before), util::readPng(during), 0).first, 0);

  // The fix: a bigger, red sphere. The error clears and the picture changes.
  std::string fixed = good;
  fixed.replace(fixed.find("\"radius\": 1"), 11, "\"radius\": 1.5");
  fixed.replace(fixed.find("[0.9, 0.9, 0.9]"), 15, "[0.9, 0.1, 0.1]");
  writeScene(path, fixed);
  viewer.checkReload();
  EXPECT_EQ(viewer.lastError(), "");
  EXPECT_EQ(viewer.reloadCount(), 1);
  EXPECT_FLOAT_EQ(viewer.scene().root.params[0].value, 1.5f);
  ASSERT_TRUE(viewer.frame());
  const std::string after = test::outputPath("hot_after.png");
  viewer.screenshot(after);
  const auto [largest, differing] = difference(util::readPng(before), util::readPng(after), 16);
  EXPECT_GT(differing, 64 * 48 / 10) << "largest difference " << largest;
}

// A reload takes the file's render settings but keeps the viewer's view and heat-map scale.
TEST(Viewer, HotReloadKeepsTheDebugViewAndItsScale) {
  const std::string path = test::outputPath("hot_reload_view.json");
  const std::string good = readText(test::sourcePath("scenes/sphere.json"));
  writeScene(path, good);
  viewer::ViewerOptions options = smallWindow();
  options.view = render::DebugView::Cost;
  options.heatmapMaxSteps = 7;
  viewer::Viewer viewer(path, options);
  ASSERT_TRUE(viewer.frame());
  std::string edited = good;
  edited.replace(edited.find("\"radius\": 1"), 11, "\"radius\": 1.5");
  writeScene(path, edited);
  viewer.checkReload();
  ASSERT_EQ(viewer.reloadCount(), 1);
  EXPECT_EQ(viewer.debugView(), render::DebugView::Cost);
  EXPECT_EQ(viewer.heatmapMaxSteps(), 7);
  ASSERT_TRUE(viewer.frame());
}

TEST(Viewer, ScreenshotEqualsTheHeadlessRender) {
  // Tolerance: at most 0.5% of pixels may differ by more than 2/255 (both paths run the
  // same compute shader; only the GL platform differs).
  const std::string camera = "'{\"position\": [2, 1, 6], \"lookAt\": [-3, -1, -10]}'";
  const std::string scene = test::sourcePath("scenes/thesis.json");
  const std::string shot = test::outputPath("viewer_shot.png");
  const std::string headless = test::outputPath("headless_shot.png");
  fs::remove(shot);
  const std::string bin = RAYMARCH_BINARY;
  const std::string view = bin + " view " + scene + " --size 96x64 --frames 2 --no-panel --no-vsync --time 1 --camera " +
                           camera + " --screenshot " + shot + " 2>" + test::outputPath("view_stderr.txt");
  ASSERT_EQ(std::system(view.c_str()), 0) << readText(test::outputPath("view_stderr.txt"));
  const std::string render = bin + " render " + scene + " --size 96x64 --time 1 --camera " + camera + " -o " +
                             headless + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(render.c_str()), 0);
  const util::Image8 a = util::readPng(shot), b = util::readPng(headless);
  ASSERT_EQ(a.width, 96);
  ASSERT_EQ(a.height, 64);
  ASSERT_EQ(b.width, 96);
  const auto [largest, differing] = difference(a, b, 2);
  EXPECT_LE(differing, 96 * 64 / 200) << "largest difference " << largest;
}

TEST(Viewer, StillRendersInBandsWithProgressAndIsWritten) {
  viewer::Viewer viewer(test::sourcePath("scenes/sphere.json"), smallWindow());
  const std::string path = test::outputPath("still.png");
  fs::remove(path);
  EXPECT_EQ(viewer.stillProgress(), -1.0f);
  viewer.renderStill(400, 300, false, path);  // 163 rows a band: two frames
  std::vector<float> progress;
  for (int i = 0; i < 10 && viewer.stillProgress() >= 0.0f; ++i) {
    progress.push_back(viewer.stillProgress());
    ASSERT_TRUE(viewer.frame());
  }
  ASSERT_GE(progress.size(), 2u);
  EXPECT_EQ(progress[0], 0.0f);
  EXPECT_GT(progress[1], 0.0f);
  EXPECT_LT(progress[1], 1.0f);
  EXPECT_EQ(viewer.stillProgress(), -1.0f);
  const util::Image8 still = util::readPng(path);
  EXPECT_EQ(still.width, 400);
  EXPECT_EQ(still.height, 300);
}

TEST(Viewer, NormalsViewShowsTheSphereFacingTheCamera) {
  viewer::ViewerOptions options = smallWindow();
  options.view = render::DebugView::Normals;
  viewer::Viewer viewer(test::sourcePath("scenes/sphere.json"), options);
  ASSERT_TRUE(viewer.frame());
  const std::string path = test::outputPath("viewer_normals.png");
  viewer.screenshot(path);
  const util::Image8 image = util::readPng(path);
  const std::uint8_t* centre = &image.rgba[(static_cast<size_t>(24) * 64 + 32) * 4];
  EXPECT_NEAR(centre[0], 128, 6);
  EXPECT_NEAR(centre[1], 128, 6);
  EXPECT_GE(centre[2], 250);
  EXPECT_EQ(image.rgba[0], 0);  // a sky corner is black
}

TEST(Viewer, ImageFollowsTheFramebufferTimesTheScale) {
  viewer::ViewerOptions options = smallWindow();
  options.resolutionScale = 0.5f;
  viewer::Viewer viewer(test::sourcePath("scenes/sphere.json"), options);
  ASSERT_TRUE(viewer.frame());
  int fbWidth = 0, fbHeight = 0;
  GLFWwindow* window = glfwGetCurrentContext();
  glfwGetFramebufferSize(window, &fbWidth, &fbHeight);
  EXPECT_EQ(viewer.imageSize(), glm::ivec2(fbWidth / 2, fbHeight / 2));
  // A resize reaches the compute image within a few frames (the X server answers async).
  glfwSetWindowSize(window, 100, 80);
  for (int i = 0; i < 50 && viewer.imageSize() != glm::ivec2(50, 40); ++i) ASSERT_TRUE(viewer.frame());
  EXPECT_EQ(viewer.imageSize(), glm::ivec2(50, 40));
}

TEST(Viewer, ParameterSliderChangesThePictureWithoutACompile) {
  viewer::Viewer viewer(test::sourcePath("scenes/parameters.json"), smallWindow());
  ASSERT_TRUE(viewer.frame());
  const std::string before = test::outputPath("param_before.png"), after = test::outputPath("param_after.png");
  viewer.screenshot(before);
  const std::uint64_t compiles = gpu::Program::compileCount();
  ASSERT_TRUE(viewer.setParameter("radius", 2.0f));
  EXPECT_FALSE(viewer.setParameter("nope", 1.0f));
  ASSERT_TRUE(viewer.frame());
  viewer.screenshot(after);
  EXPECT_EQ(gpu::Program::compileCount(), compiles);
  EXPECT_GT(difference(util::readPng(before), util::readPng(after), 16).second, 64 * 48 / 20);
}

TEST(Viewer, DoubleClickOnASurfaceMakesItTheOrbitTarget) {
  // sphere.json: the camera at (0,0,5) looks at a unit sphere at the origin.
  viewer::ViewerOptions options = smallWindow();
  options.width = options.height = 64;
  viewer::Viewer viewer(test::sourcePath("scenes/sphere.json"), options);
  ASSERT_TRUE(viewer.frame());
  EXPECT_FALSE(viewer.pickOrbitTarget(1, 1));  // a corner: the sky
  EXPECT_EQ(viewer.cameraMode(), viewer::CameraMode::Fly);
  ASSERT_TRUE(viewer.pickOrbitTarget(32, 32));
  EXPECT_EQ(viewer.cameraMode(), viewer::CameraMode::Orbit);
  EXPECT_NEAR(glm::length(viewer.orbitTarget()), 1.0f, 0.01f);  // on the sphere
  EXPECT_GT(viewer.orbitTarget().z, 0.95f);                      // its front
  EXPECT_NEAR(glm::length(viewer.camera().position - glm::vec3(0, 0, 5)), 0.0f, 0.05f);
}

TEST(Viewer, DebugOutputReportsNoGlErrors) {
  viewer::ViewerOptions options = smallWindow();
  options.debugOutput = true;
  viewer::Viewer viewer(test::sourcePath("scenes/thesis.json"), options);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(viewer.frame());
  EXPECT_EQ(gpu::debugErrorCount(), 0);
}

TEST(Viewer, CameraWrittenIntoTheSceneFileLoadsBack) {
  const std::string path = test::outputPath("camera_write.json");
  writeScene(path, readText(test::sourcePath("scenes/thesis.json")));
  viewer::Viewer viewer(path, smallWindow());
  ASSERT_TRUE(viewer.frame());
  EXPECT_TRUE(viewer.writeCameraToSceneFile());
  const scene::Scene reloaded = scene::loadScene(path);
  EXPECT_NEAR(glm::length(reloaded.camera.position - viewer.camera().position), 0.0f, 1e-4f);
  // The rest of the file, comments included, is untouched.
  EXPECT_NE(readText(path).find("// Lying on its side"), std::string::npos);
}

}  // namespace
}  // namespace raymarch
