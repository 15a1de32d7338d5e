#include "scene/generate.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace raymarch::scene {
namespace {

// NOTE: std::uniform_real_distribution's output is implementation-defined; this mapping (the
// engine's top 53 bits as a fraction) is the same with every standard library. Draws are
// always made one statement at a time: the order of a call's arguments is unspecified.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double range(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // [0, n); the modulo bias is below n / 2^64.
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(engine_() % n); }

 private:
  std::mt19937_64 engine_;
};

// One primitive per grid cell at most, anywhere inside it: neighbours sometimes touch or
// overlap, most do not, and the density is the same for every N.
constexpr double kCellSize = 2.0;
// Above the largest bounding radius a shape below can have (1.0625, a round cone), so every
// primitive clears the floor.
constexpr double kCloudBottomY = 1.1;
// Splitting stops at 16 or fewer, so a cluster holds 8 to 16 primitives (fewer only if N is).
constexpr std::size_t kClusterMaxPrimitives = 16;
// Three binary splits per group: a union of up to 8 subgroups or clusters, so 100000
// primitives sit under 6 nested unions (the root, 4 levels of groups, their cluster), which
// take 7 of the shader's 16 stack entries.
constexpr int kSplitsPerGroup = 3;
constexpr double kSmoothClusterShare = 0.4;
constexpr double kFovDegrees = 40.0;
// The primitives fill at most this much of [-1, 1] on both image axes (uv is measured on
// the shorter one), so they are all in view in an image of any aspect.
constexpr double kFrameFill = 0.92;

struct MaterialSpec {
  const char* name;
  std::array<double, 3> color;
  bool reflective;
};

constexpr std::array<MaterialSpec, kGeneratedMaterials - 1> kMaterials = {{
    {"coral", {0.85, 0.32, 0.25}, false},
    {"amber", {0.9, 0.62, 0.18}, false},
    {"leaf", {0.3, 0.66, 0.3}, false},
    {"ocean", {0.18, 0.38, 0.82}, false},
    {"chrome", {0.78, 0.8, 0.84}, true},
    {"gold", {0.9, 0.7, 0.3}, true},
}};

// Fixed decimals, trailing zeros dropped, never "-0": the same text for the same double.
std::string number(double value, int decimals = 3) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  std::string text = buffer;
  if (text.find('.') != std::string::npos) {
    text.erase(text.find_last_not_of('0') + 1);
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

// NOTE: appended piece by piece: g++ 12 warns (-Wrestrict, wrongly) on "[" + std::string.
std::string vec3(const glm::dvec3& v, int decimals = 3) {
  std::string text = "[";
  text += number(v.x, decimals);
  text += ", ";
  text += number(v.y, decimals);
  text += ", ";
  text += number(v.z, decimals);
  text += "]";
  return text;
}

struct Shape {
  std::string json;    // "\"type\": \"...\", parameters..."
  double boundRadius;  // a sphere around the primitive's origin holding all of it
  bool rotates;        // false for the sphere, which a rotation leaves as it is
};

constexpr int kShapeTypes = 12;

// Sizes scale with s, each shape's bounding radius at most 1.0625 (s <= 0.85).
Shape randomShape(Random& random) {
  const std::size_t type = random.below(kShapeTypes);
  const double s = random.range(0.35, 0.85);
  auto scaled = [&](double lo, double hi) { return s * random.range(lo, hi); };
  auto typed = [](const char* name) { return std::string("\"type\": \"") + name + "\""; };
  switch (type) {
    case 0:
      return {typed("sphere") + ", \"radius\": " + number(s), s, false};
    case 1:
    case 2: {
      glm::dvec3 half;
      half.x = scaled(0.35, 0.7);
      half.y = scaled(0.35, 0.7);
      half.z = scaled(0.35, 0.7);
      if (type == 1) return {typed("box") + ", \"halfSize\": " + vec3(half), glm::length(half), true};
      const double radius = random.range(0.1, 0.3) * std::min({half.x, half.y, half.z});
      return {typed("roundedBox") + ", \"halfSize\": " + vec3(half) + ", \"radius\": " + number(radius),
              glm::length(half), true};
    }
    case 3: {
      const double major = scaled(0.55, 0.75);
      const double minor = scaled(0.15, 0.3);
      return {typed("torus") + ", \"majorRadius\": " + number(major) + ", \"minorRadius\": " + number(minor),
              major + minor, true};
    }
    case 4: {
      const double half = scaled(0.3, 0.6);
      const double radius = scaled(0.2, 0.4);
      return {typed("capsule") + ", \"a\": " + vec3({0, -half, 0}) + ", \"b\": " + vec3({0, half, 0}) +
                  ", \"radius\": " + number(radius),
              half + radius, true};
    }
    case 5: {
      const double height = scaled(0.35, 0.7);
      const double radius = scaled(0.3, 0.6);
      return {typed("cappedCylinder") + ", \"height\": " + number(height) + ", \"radius\": " + number(radius),
              std::hypot(height, radius), true};
    }
    case 6: {
      const double radius = scaled(0.35, 0.6);
      const double height = scaled(0.3, 0.6);
      const double rounding = random.range(0.1, 0.3) * std::min(radius, height);
      return {typed("roundedCylinder") + ", \"radius\": " + number(radius) + ", \"rounding\": " +
                  number(rounding) + ", \"height\": " + number(height),
              std::hypot(height, radius), true};
    }
    case 7: {
      const double height = scaled(0.35, 0.7);
      const double bottom = scaled(0.35, 0.65);
      const double top = bottom * random.range(0.0, 0.6);
      return {typed("cappedCone") + ", \"height\": " + number(height) + ", \"radiusBottom\": " +
                  number(bottom) + ", \"radiusTop\": " + number(top),
              std::hypot(height, bottom), true};
    }
    case 8: {
      const double bottom = scaled(0.3, 0.5);
      const double top = bottom * random.range(0.3, 0.7);
      const double height = scaled(0.5, 0.9);
      return {typed("roundCone") + ", \"radiusBottom\": " + number(bottom) + ", \"radiusTop\": " +
                  number(top) + ", \"height\": " + number(height),
              std::max(bottom, height + top), true};
    }
    case 9: {
      const double size = scaled(0.8, 1.1);
      return {typed("octahedron") + ", \"size\": " + number(size), size, true};
    }
    case 10: {
      glm::dvec3 radii;
      radii.x = scaled(0.4, 1.0);
      radii.y = scaled(0.4, 1.0);
      radii.z = scaled(0.4, 1.0);
      return {typed("ellipsoid") + ", \"radii\": " + vec3(radii), std::max({radii.x, radii.y, radii.z}),
              true};
    }
    default: {
      const double apothem = scaled(0.35, 0.6);
      const double depth = scaled(0.25, 0.6);
      return {typed("hexagonalPrism") + ", \"halfSize\": [" + number(apothem) + ", " + number(depth) + "]",
              std::hypot(apothem * 2.0 / std::sqrt(3.0), depth), true};
    }
  }
}

struct Primitive {
  Shape shape;
  glm::dvec3 center;
  glm::dvec3 rotateDegrees{0.0};
  std::size_t material = 0;
};

// Writes the SDF tree: primitives split at the median of their longest axis, three splits
// to a group (a union), down to clusters of at most 16 (a smooth or a plain union).
class TreeWriter {
 public:
  TreeWriter(const std::vector<Primitive>& primitives, Random& random, std::string& out)
      : primitives_(primitives), random_(random), out_(out), order_(primitives.size()) {
    std::iota(order_.begin(), order_.end(), std::size_t{0});
  }

  // The root union's children after the floor, at indentation `depth`.
  void writeTopLevel(int depth) {
    if (order_.size() <= kClusterMaxPrimitives) return writeCluster(0, order_.size(), depth, 2, true);
    std::vector<Span> parts;
    split(0, order_.size(), kSplitsPerGroup, parts);
    for (std::size_t i = 0; i < parts.size(); ++i)
      writeNode(parts[i].begin, parts[i].end, depth, 2, i + 1 == parts.size());
  }

  int clusters = 0;
  int smoothClusters = 0;
  int groups = 0;
  int maxNesting = 0;  // operators on the way from the root to a primitive, the root included

 private:
  struct Span {
    std::size_t begin, end;
  };

  void split(std::size_t begin, std::size_t end, int splits, std::vector<Span>& parts) {
    if (end - begin <= kClusterMaxPrimitives || splits == 0) {
      parts.push_back({begin, end});
      return;
    }
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (std::size_t i = begin; i < end; ++i) {
      lo = glm::min(lo, primitives_[order_[i]].center);
      hi = glm::max(hi, primitives_[order_[i]].center);
    }
    const glm::dvec3 extent = hi - lo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    // A total order (ties broken by index), so the halves never depend on the sort algorithm.
    std::sort(order_.begin() + begin, order_.begin() + end, [&](std::size_t a, std::size_t b) {
      const double ca = primitives_[a].center[axis], cb = primitives_[b].center[axis];
      return ca < cb || (ca == cb && a < b);
    });
    const std::size_t middle = begin + (end - begin) / 2;
    split(begin, middle, splits - 1, parts);
    split(middle, end, splits - 1, parts);
  }

  void line(int depth, const std::string& text) {
    out_.append(static_cast<std::size_t>(depth) * 2, ' ');
    out_ += text;
    out_ += '\n';
  }

  void writeNode(std::size_t begin, std::size_t end, int depth, int nesting, bool last) {
    if (end - begin <= kClusterMaxPrimitives) return writeCluster(begin, end, depth, nesting, last);
    std::vector<Span> parts;
    split(begin, end, kSplitsPerGroup, parts);
    line(depth, "{ \"type\": \"union\", \"name\": \"group " + std::to_string(groups++) +
                    "\", \"children\": [");
    for (std::size_t i = 0; i < parts.size(); ++i)
      writeNode(parts[i].begin, parts[i].end, depth + 1, nesting + 1, i + 1 == parts.size());
    line(depth, last ? "] }" : "] },");
  }

  void writeCluster(std::size_t begin, std::size_t end, int depth, int nesting, bool last) {
    maxNesting = std::max(maxNesting, nesting);
    const bool smooth = random_.uniform() < kSmoothClusterShare;
    std::string head = "{ \"type\": \"" + std::string(smooth ? "smoothUnion" : "union") +
                       "\", \"name\": \"cluster " + std::to_string(clusters++) + "\"";
    if (smooth) {
      // Small next to the shapes (0.35 to 0.85 across): a fillet where two touch.
      head += ", \"radius\": " + number(random_.range(0.15, 0.35));
      ++smoothClusters;
    }
    line(depth, head + ", \"children\": [");
    for (std::size_t i = begin; i < end; ++i) {
      const Primitive& p = primitives_[order_[i]];
      std::string text = "{ " + p.shape.json + ", \"translate\": " + vec3(p.center);
      if (p.shape.rotates) text += ", \"rotate\": " + vec3(p.rotateDegrees, 1);
      text += ", \"material\": \"" + std::string(kMaterials[p.material].name) + "\" }";
      line(depth + 1, i + 1 == end ? text : text + ",");
    }
    line(depth, last ? "] }" : "] },");
  }

  const std::vector<Primitive>& primitives_;
  Random& random_;
  std::string& out_;
  std::vector<std::size_t> order_;
};

// The distance from `target` along `toCamera` at which every primitive's bounding sphere
// projects inside kFrameFill of the image's [-1, 1] on both axes, found by bisection.
double framingDistance(const std::vector<Primitive>& primitives, const glm::dvec3& target,
                       const glm::dvec3& toCamera, double focalLength) {
  const glm::dvec3 forward = -toCamera;
  const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(0, 1, 0)));
  const glm::dvec3 up = glm::cross(right, forward);
  auto fits = [&](double distance) {
    const glm::dvec3 position = target + toCamera * distance;
    for (const Primitive& p : primitives) {
      const glm::dvec3 d = p.center - position;
      const double r = p.shape.boundRadius;
      // Conservative: the sphere's nearest depth against its widest offset.
      const double depth = glm::dot(d, forward) - r;
      if (depth <= 0.0) return false;
      if ((std::abs(glm::dot(d, right)) + r) * focalLength > kFrameFill * depth) return false;
      if ((std::abs(glm::dot(d, up)) + r) * focalLength > kFrameFill * depth) return false;
    }
    return true;
  };
  double near = 0.0, far = 1.0;
  while (!fits(far)) far *= 2.0;
  for (int i = 0; i < 40; ++i) {
    const double middle = 0.5 * (near + far);
    (fits(middle) ? far : near) = middle;
  }
  return far;
}

}  // namespace

std::string generateScene(int primitives, std::uint64_t seed) {
  if (primitives < kGenerateMinPrimitives || primitives > kGenerateMaxPrimitives)
    throw std::invalid_argument("the primitive count must be " + std::to_string(kGenerateMinPrimitives) +
                                " to " + std::to_string(kGenerateMaxPrimitives) + ", got " +
                                std::to_string(primitives));
  Random random(seed);
  const std::size_t count = static_cast<std::size_t>(primitives);

  // A grid twice as wide and deep as it is high, of at least `count` cells; counted in
  // integers so that the layout never depends on the maths library.
  std::size_t side = 1;
  while (side * side * side < 2 * count) ++side;
  const std::size_t layers = (side + 1) / 2;
  std::vector<std::size_t> cells(side * side * layers);
  std::iota(cells.begin(), cells.end(), std::size_t{0});
  // The first `count` of a partial Fisher-Yates shuffle: distinct random cells.
  for (std::size_t i = 0; i < count; ++i)
    std::swap(cells[i], cells[i + random.below(cells.size() - i)]);

  std::vector<Primitive> prims(count);
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  const double halfWidth = 0.5 * static_cast<double>(side) * kCellSize;
  for (std::size_t i = 0; i < count; ++i) {
    Primitive& p = prims[i];
    p.shape = randomShape(random);
    if (p.shape.rotates) {
      p.rotateDegrees.x = random.range(0.0, 360.0);
      p.rotateDegrees.y = random.range(0.0, 360.0);
      p.rotateDegrees.z = random.range(0.0, 360.0);
    }
    p.material = random.below(kMaterials.size());
    const std::size_t cell = cells[i];
    glm::dvec3 inCell;
    inCell.x = random.uniform();
    inCell.y = random.uniform();
    inCell.z = random.uniform();
    p.center.x = (static_cast<double>(cell % side) + inCell.x) * kCellSize - halfWidth;
    p.center.y = kCloudBottomY + (static_cast<double>(cell / (side * side)) + inCell.y) * kCellSize;
    p.center.z = (static_cast<double>(cell / side % side) + inCell.z) * kCellSize - halfWidth;
    lo = glm::min(lo, p.center - p.shape.boundRadius);
    hi = glm::max(hi, p.center + p.shape.boundRadius);
  }

  std::string tree;
  tree.reserve(count * 190);
  TreeWriter writer(prims, random, tree);
  writer.writeTopLevel(2);

  // From the front right, 35 degrees up: the slab (twice as wide as high) then looks about
  // as tall as wide, and the floor behind it is near enough not to shimmer.
  const glm::dvec3 target = 0.5 * (lo + hi);
  const glm::dvec3 toCamera = glm::normalize(glm::dvec3(0.41, 0.57, 0.71));
  const double focalLength = 1.0 / std::tan(0.5 * kFovDegrees * 3.14159265358979323846 / 180.0);
  const double distance = framingDistance(prims, target, toCamera, focalLength);
  const glm::dvec3 camera = target + toCamera * distance;
  const double radius = 0.5 * glm::length(hi - lo);
  const glm::dvec3 size = hi - lo;
  const glm::dvec3 light(target.x - 0.25 * size.x, hi.y + 0.75 * std::max(size.x, size.z),
                         target.z + 0.3 * size.z);
  // About 8 cells across the cloud whatever its size: finer ones only shimmer far away.
  const double checkerSize = std::max(1.0, std::round(size.x / 8.0));

  std::string out;
  out.reserve(tree.size() + 2048);
  out += "// Generated by `raymarch generate --primitives " + std::to_string(primitives) +
         " --seed " + std::to_string(seed) + "`: regenerate rather than edit.\n// " +
         std::to_string(primitives) + " primitives of " + std::to_string(kShapeTypes) + " types in " +
         std::to_string(writer.clusters) + " clusters (" + std::to_string(writer.smoothClusters) +
         " smooth unions, " + std::to_string(writer.clusters - writer.smoothClusters) +
         " plain unions),\n// unions nested " + std::to_string(writer.maxNesting) +
         " deep, above a checker floor (a plane, not counted).\n";
  out += "{\n";
  out += "  \"camera\": { \"position\": " + vec3(camera) + ", \"lookAt\": " + vec3(target) +
         ", \"fovDegrees\": " + number(kFovDegrees) + " },\n";
  out += "  \"lights\": [ { \"position\": " + vec3(light) + ", \"attenuation\": [1, 0, 0] } ],\n";
  out += "  \"materials\": {\n";
  for (const MaterialSpec& m : kMaterials) {
    out += "    \"" + std::string(m.name) + "\": { \"color\": " +
           vec3({m.color[0], m.color[1], m.color[2]}) + (m.reflective ? ", \"reflective\": true" : "") +
           " },\n";
  }
  out += "    \"floor\": { \"pattern\": { \"type\": \"checker\", \"size\": " + number(checkerSize) +
         ", \"colors\": [[0.8, 0.8, 0.8], [0.35, 0.35, 0.35]] } }\n";
  out += "  },\n";
  // A benchmark's settings: one sample a pixel, one bounce, soft shadows with enough steps
  // to cross the cloud; rays reach past the far side of the cloud.
  out += "  \"render\": { \"aa\": false, \"bounces\": 1, \"shadows\": \"soft\", \"shadowK\": 16, "
         "\"shadowMaxSteps\": 128, \"maxDistance\": " +
         number(std::max(400.0, std::ceil(distance + 3.0 * radius))) +
         ", \"reflectionMaxDistance\": " + number(std::max(200.0, std::ceil(2.0 * radius))) + " },\n";
  out += "  \"scene\": { \"type\": \"union\", \"name\": \"generated\", \"children\": [\n";
  out += "    { \"type\": \"plane\", \"name\": \"floor\", \"normal\": [0, 1, 0], \"offset\": 0, "
         "\"material\": \"floor\" },\n";
  out += tree;
  out += "  ] }\n}\n";
  return out;
}

}  // namespace raymarch::scene
