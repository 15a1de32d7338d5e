// The reference scene against a golden image rendered on llvmpipe.
//
// Tolerance: a pixel differs when any channel is off by more than kChannelTolerance/255;
// at most kDifferingShare of the pixels may differ. On failure the rendered image and an
// amplified diff image are written to build/<preset>/tests/output/.
// Regenerate with RAYMARCH_UPDATE_GOLDEN=1 (then look at the picture before committing).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "support/gl_test.h"
#include "util/image.h"

namespace raymarch {
namespace {

constexpr int kChannelTolerance = 3;
constexpr double kDifferingShare = 0.005;

struct Comparison {
  int differing = 0;
  int maxDifference = 0;
};

Comparison compare(const util::Image8& a, const util::Image8& b, util::Image8& diff) {
  Comparison result;
  diff = {a.width, a.height, std::vector<std::uint8_t>(a.rgba.size(), 255)};
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int pixelMax = 0;
    for (size_t c = 0; c < 3; ++c) {
      const int d = std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c]));
      pixelMax = std::max(pixelMax, d);
      diff.rgba[i + c] = static_cast<std::uint8_t>(std::min(255, d * 16));
    }
    result.maxDifference = std::max(result.maxDifference, pixelMax);
    if (pixelMax > kChannelTolerance) ++result.differing;
  }
  return result;
}

void checkGolden(const std::string& sceneFile, const std::string& goldenName, int width, int height,
                 double t, int bounces, bool aa) {
  scene::Scene scene = scene::loadScene(test::sourcePath(sceneFile));
  render::RenderSettings settings = scene.settings;
  settings.bounces = bounces;
  settings.supersample = aa;
  // The goldens hold the naive path (the full 2x2 grid at every pixel): the accelerated one
  // is checked against it in acceleration_test.cpp.
  test::renderer().setAccelerated(false);
  const test::Frame frame = test::renderScene(scene, width, height, t, &settings);
  test::renderer().setAccelerated(true);
  const util::Image8 image = util::toRgba8(frame.color, width, height);
  const std::string goldenPath = test::sourcePath("tests/golden/" + goldenName);
  if (std::getenv("RAYMARCH_UPDATE_GOLDEN")) {
    util::writePng(goldenPath, image);
    GTEST_SKIP() << "wrote " << goldenPath;
  }
  ASSERT_TRUE(std::filesystem::exists(goldenPath)) << goldenPath << " is missing";
  const util::Image8 golden = util::readPng(goldenPath);
  ASSERT_EQ(golden.width, width);
  ASSERT_EQ(golden.height, height);
  util::Image8 diff;
  const Comparison result = compare(image, golden, diff);
  const int allowed = static_cast<int>(kDifferingShare * width * height);
  if (result.differing > allowed) {
    util::writePng(test::outputPath("actual_" + goldenName), image);
    util::writePng(test::outputPath("diff_" + goldenName), diff);
  }
  EXPECT_LE(result.differing, allowed)
      << result.differing << " pixels differ by more than " << kChannelTolerance
      << "/255 (largest difference " << result.maxDifference << "); see "
      << test::outputPath("diff_" + goldenName);
}

TEST(Golden, ThesisSceneAt96x96) { checkGolden("scenes/thesis.json", "thesis_96.png", 96, 96, 1.0, 2, true); }

TEST(Golden, ThesisSceneNonSquareNoAaNoBounces) {
  checkGolden("scenes/thesis.json", "thesis_120x72_flat.png", 120, 72, 0.0, 0, false);
}

TEST(Golden, GallerySceneEveryPrimitive) {
  checkGolden("scenes/gallery.json", "gallery_96x54.png", 96, 54, 1.0, 0, false);
}

TEST(Golden, CsgSceneOperators) { checkGolden("scenes/csg.json", "csg_80x60.png", 80, 60, 1.0, 0, false); }

TEST(Golden, ShowcaseSceneDomainOperators) {
  checkGolden("scenes/showcase.json", "showcase_96x54.png", 96, 54, 0.0, 1, false);
}

TEST(Golden, CustomFunctionScene) { checkGolden("scenes/custom.json", "custom_64x48.png", 64, 48, 1.0, 1, false); }

TEST(Golden, ParametersScene) { checkGolden("scenes/parameters.json", "parameters_64x48.png", 64, 48, 0.0, 0, false); }

TEST(Golden, MandelbulbScene) { checkGolden("scenes/mandelbulb.json", "mandelbulb_64.png", 64, 64, 0.0, 0, false); }

}  // namespace
}  // namespace raymarch
