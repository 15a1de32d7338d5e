// Materials and lights in the classic shading: patterns against their closed forms at each
// pixel's hit point, the directional light and light intensity against the Phong formula,
// per-material specular and shininess, reflectivity weighting the reflection chain, and
// the scene errors of materials and lights.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "render/camera.h"
#include "scene/scene.h"
#include "support/gl_test.h"
#include "support/scene_errors.h"

namespace raymarch {
namespace {

constexpr int kSize = 48;

// A floor plane y = 0 seen from straight above (image +x = world +x, image +y = world -z),
// lit from above; the material is spliced in. Gamma 1, no AA, hard shadows.
scene::Scene floorScene(const std::string& material, const std::string& lights =
                                                         R"([{"position": [0, 50, 0], "attenuation": [1, 0, 0]}])",
                        const std::string& camera = "[0.3, 10, 0.2]") {
  return scene::parseScene(R"({"camera": {"position": )" + camera + R"(, "forward": [0, -1, 0], "up": [0, 0, -1]},
      "materials": {"m": )" + material + R"(},
      "lights": )" + lights + R"(,
      "render": {"gamma": 1, "aa": false, "bounces": 0, "shadows": "hard"},
      "scene": {"type": "plane", "material": "m"}})",
                           "floor.json");
}

// For each pixel: the world hit point (from the surface image) and the linear colour.
struct Hit {
  glm::vec3 p;
  glm::vec3 color;
};

// The hit points are the rays' (origin + t dir): at the scene's hitEpsilon (test::exact), where
// the shaded point is the ray's own.
std::vector<Hit> hits(const scene::Scene& s) {
  test::ExactHits exact;
  const test::Frame f = test::renderScene(s, kSize, kSize, 0.0);
  std::vector<Hit> out;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const size_t i = (static_cast<size_t>(y) * kSize + x) * 4;
      const float t = f.surface[i + 3];
      EXPECT_GT(t, 0.0f);
      const glm::vec3 dir = render::cameraRayDirection(s.camera, kSize, kSize, x + 0.5f, y + 0.5f);
      out.push_back({s.camera.position + dir * t, glm::vec3(f.color[i], f.color[i + 1], f.color[i + 2])});
    }
  return out;
}

// The share of the square [p.x - s/2, p.x + s/2] x [p.z - s/2, p.z + s/2] where `firstColour`
// holds, on a 100 x 100 grid of points (to half a percent where one cell edge crosses it).
float coverage(glm::vec3 p, float s, const std::function<bool(glm::vec3)>& firstColour) {
  constexpr int kGrid = 100;
  int inside = 0;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      inside += firstColour(p + glm::vec3(((i + 0.5f) / kGrid - 0.5f) * s, 0.0f, ((j + 0.5f) / kGrid - 0.5f) * s));
  return static_cast<float>(inside) / (kGrid * kGrid);
}

// Two-colour patterns (red the first colour, blue the second), filtered over each pixel's
// footprint: seen from straight above, one ray a pixel, the footprint is the square between
// the neighbouring pixels' hit points, so each pixel's red share r / (r + b) (the light
// scales both alike) is the share of that square that the closed form gives the first colour.
// (A grey ambient, so that the light scales red and blue alike.) Returns the largest
// difference; `mixed` gets the pixels that a cell edge crosses.
float patternFilterError(const std::string& pattern, const std::function<bool(glm::vec3)>& firstColour, int& mixed,
                         const std::string& camera = "[0.3, 10, 0.2]") {
  const scene::Scene s =
      floorScene(R"({"specular": 0, "pattern": {)" + pattern + R"(, "colors": [[1, 0, 0], [0, 0, 1]]}})",
                 R"([{"position": [0, 50, 0], "attenuation": [1, 0, 0], "ambient": [0.1, 0.1, 0.1]}])", camera);
  const std::vector<Hit> h = hits(s);
  const size_t centre = static_cast<size_t>(kSize / 2) * kSize + kSize / 2;
  const float side = h[centre + 1].p.x - h[centre].p.x;
  EXPECT_GT(side, 0.1f);
  float largest = 0.0f;
  mixed = 0;
  for (const Hit& hit : h) {
    const float share = hit.color.r / (hit.color.r + hit.color.b);
    const float expected = coverage(hit.p, side, firstColour);
    mixed += expected > 0.05f && expected < 0.95f;
    largest = std::max(largest, std::abs(share - expected));
  }
  std::printf("%s: largest difference %.4f, %d pixels crossed by an edge\n", pattern.c_str(), largest, mixed);
  return largest;
}

float parity(float x, float size) { return std::fmod(std::fmod(std::floor(x / size), 2.0f) + 2.0f, 2.0f); }

// The floor is y = 0, a checker cell boundary: the shader reads the pattern a thousandth of
// a cell below the surface (y = -0.0015, cell -1), whichever side of 0 the hit rounded to.
// Checker and stripes are box-filtered exactly (the footprint's four quarters are squares
// along the axes); rings by their radius alone, over each quarter's spread along it (a 1D
// box, not the square's own spread of radii; at the centre the box is mirrored at r = 0).
TEST(Material, PatternsAreTheirClosedFormsFilteredOverEachPixel) {
  test::ExactHits exact;  // the closed form at the scene's hitEpsilon (test::exact)
  int mixed = 0;
  EXPECT_LT(patternFilterError(R"("type": "checker", "size": 1.5)",
                               [](glm::vec3 p) { return parity(std::floor(p.x / 1.5f) - 1.0f + std::floor(p.z / 1.5f), 1.0f) == 0.0f; },
                               mixed),
            0.01f);
  EXPECT_GT(mixed, kSize * kSize / 4) << "cell edges cross a quarter of the pixels";
  EXPECT_LT(patternFilterError(R"("type": "stripes", "size": 0.7, "axis": "z")",
                               [](glm::vec3 p) { return parity(p.z, 0.7f) == 0.0f; }, mixed),
            0.01f);
  EXPECT_GT(mixed, kSize * kSize / 4);
  auto rings = [](glm::vec3 p) { return parity(std::hypot(p.x, p.z), 0.9f) == 0.0f; };
  EXPECT_LT(patternFilterError(R"("type": "rings", "size": 0.9)", rings, mixed), 0.045f);
  EXPECT_GT(mixed, kSize * kSize / 4);
  // The rings' centre on the centre of a footprint's quarter: the image's centre is a pixel
  // corner, a quarter's centre a quarter of a pixel (25.48 / 48 / 4 = 0.1327 units) from it.
  // There the radial box reaches below r = 0, mirrored back (without the mirror: 0.125 off).
  EXPECT_LT(patternFilterError(R"("type": "rings", "size": 0.9)", rings, mixed, "[0.1327, 10, -0.1327]"), 0.045f);
}

TEST(Material, NoiseBlendsTheTwoColoursSmoothly) {
  const scene::Scene s =
      floorScene(R"({"specular": 0, "pattern": {"type": "noise", "size": 8, "colors": [[1, 0, 0], [0, 0, 1]]}})");
  const std::vector<Hit> h = hits(s);
  float lo = 1e9f, hi = -1e9f, biggestJump = 0.0f;
  for (size_t i = 0; i < h.size(); ++i) {
    const float mixValue = h[i].color.b / (h[i].color.r + h[i].color.b);  // the blend factor
    lo = std::min(lo, mixValue);
    hi = std::max(hi, mixValue);
    if (i % kSize != 0) biggestJump = std::max(biggestJump, std::abs(mixValue - h[i - 1].color.b / (h[i - 1].color.r + h[i - 1].color.b)));
    EXPECT_NEAR(h[i].color.g, 0.0f, 1e-4f);
  }
  EXPECT_LT(lo, 0.1f) << "some pixels take the first colour";
  EXPECT_GT(hi, 0.9f) << "some take the second";
  // Its finest octave has features of size / 4 = 2 units, five pixels.
  EXPECT_LT(biggestJump, 0.35f) << "neighbouring pixels (0.4 units apart) blend, no hard edges";
}

// Phong with the light straight above a floor: n.l = 1, so linear colour =
// (ambient + intensity * diffuse) * albedo, plus the specular term where the reflected ray
// meets the eye (excluded: specular 0 here).
TEST(Material, DirectionalLightAndIntensityFollowPhong) {
  const std::string matte = R"({"color": [0.5, 0.25, 1], "specular": 0})";
  const scene::Scene sun = floorScene(matte, R"([{"type": "directional", "direction": [0, 1, 0], "intensity": 1.5,
      "diffuse": 0.8, "ambient": [0.1, 0.1, 0.1]}])");
  for (const Hit& h : hits(sun)) ASSERT_NEAR(h.color.r, (0.1f + 1.5f * 0.8f) * 0.5f, 1e-4f);
  // A tilted sun: n.l = cos(60 degrees).
  const scene::Scene low = floorScene(matte, R"([{"type": "directional", "direction": [0.8660254, 0.5, 0],
      "diffuse": 1, "ambient": [0, 0, 0]}])");
  for (const Hit& h : hits(low)) ASSERT_NEAR(h.color.b, 0.5f, 1e-4f);
  // A point light's intensity scales its diffuse term only (not its ambient).
  const std::string point = R"([{"position": [0, 4, 0], "attenuation": [1, 0, 0], "diffuse": 1, "ambient": [0.2, 0.2, 0.2], "intensity": 3}])";
  for (const Hit& h : hits(floorScene(matte, point))) {
    const glm::vec3 l = glm::normalize(glm::vec3(0, 4, 0) - h.p);
    ASSERT_NEAR(h.color.g, (0.2f + 3.0f * l.y) * 0.25f, 1e-4f);
  }
}

TEST(Material, SpecularAndShininessArePerMaterial) {
  const std::string light = R"([{"position": [0.3, 10, 0.2], "attenuation": [1, 0, 0], "specular": 0.5, "shininess": 32}])";
  auto red = [&](const std::string& material) {
    std::vector<float> out;
    for (const Hit& h : hits(floorScene(material, light))) out.push_back(h.color.r);
    return out;
  };
  const std::vector<float> plain = red(R"({"color": [0.5, 0.5, 0.5]})");
  const std::vector<float> none = red(R"({"color": [0.5, 0.5, 0.5], "specular": 0})");
  const std::vector<float> doubled = red(R"({"color": [0.5, 0.5, 0.5], "specular": 2})");
  const std::vector<float> same = red(R"({"color": [0.5, 0.5, 0.5], "shininess": 32})");
  const std::vector<float> broad = red(R"({"color": [0.5, 0.5, 0.5], "shininess": 4})");
  EXPECT_EQ(plain, same) << "shininess 32 is the light's own";
  float highlight = 0.0f;
  for (size_t i = 0; i < plain.size(); ++i) {
    // specular 2 doubles exactly what specular 1 adds over specular 0
    ASSERT_NEAR(doubled[i] - none[i], 2.0f * (plain[i] - none[i]), 1e-4f);
    highlight = std::max(highlight, plain[i] - none[i]);
  }
  EXPECT_GT(highlight, 0.4f) << "the eye sits at the mirror direction of the light: a highlight of ~0.5";
  // A broader highlight lights more of the floor.
  float plainTotal = 0.0f, broadTotal = 0.0f;
  for (size_t i = 0; i < plain.size(); ++i) {
    plainTotal += plain[i] - none[i];
    broadTotal += broad[i] - none[i];
  }
  EXPECT_GT(broadTotal, 1.5f * plainTotal);
}

// The reflection chain is weighted by the reflectivity: half the reflectivity adds half the
// reflected light of a full mirror, at every pixel (linear colour).
TEST(Material, ReflectivityWeightsTheReflection) {
  auto render = [](const std::string& reflect) {
    const scene::Scene s = scene::parseScene(R"({"camera": {"position": [0, 1, 5], "lookAt": [0, 0.5, 0]},
        "materials": {"mirror": {"color": [0.3, 0.3, 0.3], )" + reflect + R"(},
                      "floor": {"pattern": {"type": "checker", "size": 1, "colors": [[1, 1, 1], [0.1, 0.1, 0.1]]}}},
        "lights": [{"position": [2, 6, 4], "attenuation": [1, 0, 0]}],
        "render": {"gamma": 1, "aa": false, "bounces": 3},
        "scene": {"type": "union", "children": [{"type": "plane", "material": "floor"},
                  {"type": "sphere", "radius": 1, "translate": [0, 1, 0], "material": "mirror"}]}})",
                                             "mirror.json");
    return test::renderScene(s, 40, 40, 0.0).color;
  };
  const std::vector<float> matte = render(R"("reflectivity": 0)");
  const std::vector<float> half = render(R"("reflectivity": 0.5)");
  const std::vector<float> full = render(R"("reflective": true)");
  float largest = 0.0f;
  for (size_t i = 0; i < matte.size(); ++i) {
    // One bounce off the sphere lands on the matte floor or the sky: exactly linear in r.
    ASSERT_NEAR(half[i] - matte[i], 0.5f * (full[i] - matte[i]), 1e-4f) << "component " << i;
    largest = std::max(largest, full[i] - matte[i]);
  }
  EXPECT_GT(largest, 0.1f) << "the mirror reflects something";
}

using test::SceneErrors;

INSTANTIATE_TEST_SUITE_P(
    Material, SceneErrors,
    ::testing::Values(
        test::BadScene{"unknown_pattern",
                       R"({"materials": {"m": {"pattern": {"type": "strips"}}}, "scene": {"type": "sphere", "radius": 1}})",
                       "bad.json:1:42: unknown pattern 'strips' (did you mean 'stripes'?); expected one of: "
                       "checker, stripes, rings, noise"},
        test::BadScene{"axis_on_checker",
                       R"({"materials": {"m": {"pattern": {"type": "checker", "axis": "x"}}}, "scene": {"type": "sphere", "radius": 1}})",
                       "bad.json:1:53: only stripes take an 'axis'"},
        test::BadScene{"reflective_and_reflectivity",
                       R"({"materials": {"m": {"reflective": true, "reflectivity": 0.5}}, "scene": {"type": "sphere", "radius": 1}})",
                       "bad.json:1:58: give either 'reflective' (true: reflectivity 1) or 'reflectivity', not both"},
        test::BadScene{"reflectivity_out_of_range",
                       R"({"materials": {"m": {"reflectivity": 1.5}}, "scene": {"type": "sphere", "radius": 1}})",
                       "bad.json:1:38: reflectivity must be in [0, 1], got 1.5"},
        test::BadScene{"two_suns",
                       R"({"lights": [{"type": "directional", "direction": [0, 1, 0]}, )"
                       R"({"type": "directional", "direction": [1, 1, 0]}], "scene": {"type": "sphere", "radius": 1}})",
                       "bad.json:1:62: a scene has at most one directional light"},
        test::BadScene{"sun_without_direction",
                       R"({"lights": [{"type": "directional"}], "scene": {"type": "sphere", "radius": 1}})",
                       R"(bad.json:1:13: a directional light needs "direction": the direction towards the light)"},
        test::BadScene{"sun_with_position",
                       R"({"lights": [{"type": "directional", "direction": [0, 1, 0], "position": [1, 2, 3]}], )"
                       R"("scene": {"type": "sphere", "radius": 1}})",
                       "bad.json:1:61: unknown key 'position' in a directional light; expected one of: type, "
                       "direction, color, intensity, diffuse, ambient, specular, shininess"},
        test::BadScene{"unknown_light_type",
                       R"({"lights": [{"type": "spot"}], "scene": {"type": "sphere", "radius": 1}})",
                       "bad.json:1:22: unknown light type 'spot'; expected one of: point, directional"}),
    test::badSceneName);

}  // namespace
}  // namespace raymarch
