// The members' grid (render::SceneGrid): the top-level union's members as record ranges, the
// bound it promises for every member a cell does not list (checked on the CPU at random
// points against each member's own distance), which scenes get one, and rendered: the naive
// image (at most 1.5% of colour components off by more than 3/255, as the other fast paths),
// and a parameter edit that moves members (grazing rays along a thin slab with the grid:
// Acceleration.GrazingRaysDoNotTunnelThroughAThinGuardedSlab).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "render/gpu_scene.h"
#include "render/renderer.h"
#include "render/scene_grid.h"
#include "render/walk_code.h"
#include "scene/generate.h"
#include "scene/scene.h"
#include "sdf/bounds.h"
#include "sdf/evaluate.h"
#include "support/gl_test.h"

namespace raymarch {
namespace {

// Nine members: the floor, a capsule, four primitives of a plain group (a union in a union),
// a smooth cluster, a subtraction and a twisted group (a domain: one member, unions inside).
const char* kMembers = R"({
  "camera": {"position": [0, 3, 9], "lookAt": [0, 0.5, 0]},
  "lights": [{"position": [3, 8, 6], "attenuation": [1, 0, 0]}],
  "scene": {"type": "union", "children": [
    {"type": "plane", "offset": -1},
    {"type": "capsule", "a": [-1, 1.5, 0], "b": [1, 1.5, 0], "radius": 0.15},
    {"type": "union", "translate": [-2.5, 0, 0], "children": [
      {"type": "sphere", "radius": 0.4, "translate": [-0.5, 0, -0.5]}, {"type": "box", "halfSize": [0.3, 0.3, 0.3], "translate": [0.5, 0, -0.5]},
      {"type": "torus", "majorRadius": 0.3, "minorRadius": 0.1, "translate": [-0.5, 0, 0.5]}, {"type": "octahedron", "size": 0.4, "translate": [0.5, 0, 0.5]}]},
    {"type": "smoothUnion", "radius": 0.3, "children": [
      {"type": "sphere", "radius": 0.5, "translate": [-0.4, 0, 0]}, {"type": "sphere", "radius": 0.5, "translate": [0.4, 0, 0]}]},
    {"type": "subtraction", "translate": [2.5, 0, 0], "children": [
      {"type": "box", "halfSize": [0.6, 0.6, 0.6]}, {"type": "sphere", "radius": 0.75}]},
    {"type": "twist", "rate": 0.8, "translate": [0, 0, -2.5], "children": [{"type": "union", "children": [
      {"type": "box", "halfSize": [0.2, 1, 0.2], "translate": [-0.4, 0, 0]}, {"type": "box", "halfSize": [0.2, 1, 0.2], "translate": [0.4, 0, 0]}]}]}
  ]}})";

// The records [begin, end) as a scene of their own (naive records hold no jumps).
render::GpuScene memberScene(const render::GpuScene& gpu, render::RecordRange m) {
  render::GpuScene sub;
  sub.nodes.assign(gpu.nodes.begin() + m.begin, gpu.nodes.begin() + m.end);
  sub.displacements = gpu.displacements;
  sub.variables = gpu.variables;
  return sub;
}

// A scene's members' grid, with each top-level member as a scene of its own (the grid's
// promises are checked against each member's own distance).
struct MemberGrid {
  render::GpuScene gpu;
  render::SceneGrid grid;
  std::vector<render::RecordRange> members;
  std::vector<render::GpuScene> scenes;
};

MemberGrid memberGrid(const std::string& text) {
  MemberGrid out;
  out.gpu = render::flattenScene(scene::parseScene(text, "generated.json"), 0.0);
  out.grid = render::buildSceneGrid(out.gpu);
  out.members = render::topLevelMembers(out.gpu);
  for (const render::RecordRange& m : out.members) out.scenes.push_back(memberScene(out.gpu, m));
  return out;
}

TEST(Grid, MembersAreTheTopLevelUnionsMembers) {
  const scene::Scene s = scene::parseScene(kMembers, "members.json");
  for (bool guards : {false, true}) {
    SCOPED_TRACE(guards ? "guarded records" : "naive records");
    const render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = guards, .hierarchy = false});
    const std::vector<render::RecordRange> members = render::topLevelMembers(gpu);
    ASSERT_EQ(members.size(), 9u);
    // Disjoint, in order, and every record outside them joins them.
    std::vector<int> owner(gpu.nodes.size(), -1);
    for (size_t k = 0; k < members.size(); ++k) {
      ASSERT_LT(members[k].begin, members[k].end);
      if (k > 0) {
        ASSERT_GE(members[k].begin, members[k - 1].end);
      }
      for (std::uint32_t i = members[k].begin; i < members[k].end; ++i) owner[i] = static_cast<int>(k);
    }
    for (size_t i = 0; i < gpu.nodes.size(); ++i) {
      if (owner[i] < 0) {  // or a guard over a group of them (the members keep no use for it)
        EXPECT_TRUE(gpu.nodes[i].header.x == render::kOpUnion || (guards && gpu.nodes[i].header.x == render::kOpGuard))
            << "record " << i;
      }
    }
    // Primitives alone, then the smooth cluster, the subtraction and the domain whole.
    int primitives = 0;
    for (const render::RecordRange& m : members) {
      const render::GpuNode& last = gpu.nodes[m.end - 1];
      if (m.end - m.begin == 1) {
        ++primitives;
        EXPECT_LT(last.header.x, render::kOpUnion);
      }
    }
    EXPECT_EQ(primitives, 6);  // the floor, the capsule and the group's four
    EXPECT_EQ(gpu.nodes[members.back().end - 1].header.x, render::kOpDomainEnd);
    // The flattening records the same members as it goes (with guards, which give it boxes).
    ASSERT_EQ(gpu.members.size(), guards ? members.size() : 0u);
    for (size_t k = 0; k < gpu.members.size(); ++k) {
      EXPECT_EQ(gpu.members[k].begin, members[k].begin);
      EXPECT_EQ(gpu.members[k].end, members[k].end);
    }
  }
  // A root that is not a union is one member, the whole scene.
  const scene::Scene blob = scene::parseScene(R"({"scene": {"type": "smoothUnion", "radius": 0.2, "children": [
      {"type": "sphere", "radius": 1}, {"type": "sphere", "radius": 1, "translate": [1, 0, 0]}]}})", "blob.json");
  const render::GpuScene gpu = render::flattenScene(blob, 0.0);
  const std::vector<render::RecordRange> one = render::topLevelMembers(gpu);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].begin, 0u);
  EXPECT_EQ(one[0].end, gpu.nodes.size());
}

// At random points in and around the grid, every member its cell leaves out is at least
// exit(p) + clearance away (outside the grid: the distance to its box plus the margin), so
// the grid's distance never exceeds the naive one and equals it wherever that is below the
// bound.
TEST(Grid, UnlistedMembersLieBeyondTheBound) {
  const MemberGrid generated = memberGrid(scene::generateScene(300, 7));
  const render::GpuScene& gpu = generated.gpu;
  const render::SceneGrid& grid = generated.grid;
  ASSERT_TRUE(grid.usable());
  const std::vector<render::RecordRange>& members = generated.members;
  const std::vector<render::GpuScene>& scenes = generated.scenes;
  EXPECT_EQ(grid.globals, 1u);  // the floor
  EXPECT_EQ(grid.members + grid.globals, members.size());

  const glm::vec3 size = glm::vec3(grid.dims) * grid.cellSize;
  std::mt19937 random(5);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  // Uniform in the grid's box grown by 2 on every side (the draws one statement at a time).
  auto randomPoint = [&] {
    glm::vec3 f;
    f.x = unit(random);
    f.y = unit(random);
    f.z = unit(random);
    return grid.origin - 2.0f + f * (size + 4.0f);
  };
  int inside = 0, exact = 0, bounded = 0;
  for (int n = 0; n < 1500; ++n) {
    const glm::vec3 p = randomPoint();
    const glm::vec3 g = (p - grid.origin) / grid.cellSize;
    float bound;
    std::vector<glm::uvec2> listed(grid.entries.begin(), grid.entries.begin() + grid.globals);
    if (glm::any(glm::lessThan(g, glm::vec3(0.0f))) || glm::any(glm::greaterThanEqual(g, glm::vec3(grid.dims)))) {
      bound = glm::length(glm::max(glm::max(-g, g - glm::vec3(grid.dims)), 0.0f)) * grid.cellSize + grid.margin;
    } else {
      ++inside;
      const glm::ivec3 c = glm::min(glm::ivec3(g), grid.dims - 1);
      const render::GpuGridCell& cell = grid.cells[(static_cast<size_t>(c.z) * grid.dims.y + c.y) * grid.dims.x + c.x];
      const glm::vec3 q = g - glm::vec3(c), toFace = glm::min(q, 1.0f - q);
      bound = std::max(std::min({toFace.x, toFace.y, toFace.z}), 0.0f) * grid.cellSize + cell.clearance;
      EXPECT_GE(cell.clearance, grid.margin);
      listed.insert(listed.end(), grid.entries.begin() + cell.offset, grid.entries.begin() + cell.offset + cell.count);
    }
    float fromListed = sdf::kInfinity;
    for (size_t k = 0; k < members.size(); ++k) {
      const float d = sdf::distance(scenes[k], p);
      const bool isListed = std::any_of(listed.begin(), listed.end(), [&](glm::uvec2 e) { return e.x == members[k].begin; });
      if (isListed)
        fromListed = std::min(fromListed, d);
      else
        ASSERT_GE(d, bound - 1e-4f) << "member " << k << " at (" << p.x << ", " << p.y << ", " << p.z << ")";
    }
    const float naive = sdf::distance(gpu, p);
    const float fast = std::min(fromListed, bound);
    ASSERT_LE(fast, naive + 1e-5f);
    if (naive < bound) {
      ASSERT_NEAR(fast, naive, 1e-5f);
      ++exact;
    } else {
      ++bounded;
    }
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(exact, 100);
  EXPECT_GT(bounded, 100);

  // The members' BVH (the soft-shadow query, as the shader walks it): every member appears
  // once, each node's box holds its members' boxes, and the query's result is the naive
  // distance wherever that is below the threshold, never above it.
  ASSERT_FALSE(grid.bvh.empty());
  EXPECT_EQ(grid.bvhMembers.size(), grid.members);
  int exactBelow = 0;
  for (int n = 0; n < 400; ++n) {
    const glm::vec3 p = randomPoint();
    const float threshold = 0.5f + 3.0f * unit(random);
    float best = sdf::kInfinity, lower = sdf::kInfinity;
    std::vector<std::uint32_t> stack = {0u};
    while (!stack.empty()) {
      const std::uint32_t i = stack.back();
      stack.pop_back();
      const render::GpuGridBvhNode& node = grid.bvh[i];
      const glm::vec3 q = glm::max(glm::max(glm::vec3(node.lo) - p, p - glm::vec3(node.hi)), 0.0f);
      const float d = std::max({q.x, q.y, q.z});
      if (d >= best) continue;
      if (d >= threshold) {
        lower = std::min(lower, d);
        continue;
      }
      const std::uint32_t first = glm::floatBitsToUint(node.lo.w), count = glm::floatBitsToUint(node.hi.w);
      if (count == 0) {
        stack.push_back(first);
        stack.push_back(i + 1);
        continue;
      }
      for (std::uint32_t k = first; k < first + count; ++k) {
        const glm::uvec2 e = grid.bvhMembers[k];
        const auto m = std::find_if(members.begin(), members.end(), [&](render::RecordRange r) { return r.begin == e.x; });
        ASSERT_NE(m, members.end());
        best = std::min(best, sdf::distance(scenes[static_cast<size_t>(m - members.begin())], p));
      }
    }
    // The floor is a global member: the shader's query starts from the listed ones and it.
    const auto floor = std::find_if(members.begin(), members.end(),
                                    [&](render::RecordRange r) { return r.begin == grid.entries[0].x; });
    ASSERT_NE(floor, members.end());
    best = std::min(best, sdf::distance(scenes[static_cast<size_t>(floor - members.begin())], p));
    const float naive = sdf::distance(gpu, p);
    const float fast = std::min(best, lower);
    ASSERT_LE(fast, naive + 1e-5f);
    if (naive < threshold) {
      ASSERT_NEAR(fast, naive, 1e-5f);
      ++exactBelow;
    }
  }
  EXPECT_GT(exactBelow, 50);
}

// A camera or reflection ray's step along its direction v (the shader's gMarchAlong): in a
// cell, to the face it leaves by (t_face) plus the cell's clearance; outside the grid, to
// where it enters the grid's box plus the margin, or on to the far limit where it misses the
// box. Safe because every point of the way up to t_face lies in the cell (or outside the box)
// and every unlisted member is at least C (the clearance, or the margin) from the face's
// points: at every point s along the step each unlisted member is at least
// C - max(0, s - t_face) away, which this checks at random rays in and around the grid.
TEST(Grid, NoUnlistedMemberLiesOnARaysStepAlongIt) {
  const MemberGrid generated = memberGrid(scene::generateScene(300, 7));
  const render::SceneGrid& grid = generated.grid;
  ASSERT_TRUE(grid.usable());
  const std::vector<render::RecordRange>& members = generated.members;
  const std::vector<render::GpuScene>& scenes = generated.scenes;
  const glm::vec3 dims(grid.dims);
  const glm::vec3 size = dims * grid.cellSize;
  std::mt19937 random(9);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  int inCells = 0, entering = 0, missing = 0, longer = 0;
  for (int n = 0; n < 400; ++n) {
    glm::vec3 f, v;
    f.x = unit(random);
    f.y = unit(random);
    f.z = unit(random);
    v.x = unit(random) * 2.0f - 1.0f;
    v.y = unit(random) * 2.0f - 1.0f;
    v.z = unit(random) * 2.0f - 1.0f;
    if (glm::length(v) < 0.1f) continue;
    v = glm::normalize(v);
    const glm::vec3 p = grid.origin - 3.0f + f * (size + 6.0f);
    const glm::vec3 g = (p - grid.origin) / grid.cellSize;
    const glm::vec3 inv = 1.0f / glm::vec3(v.x == 0.0f ? 1e-20f : v.x, v.y == 0.0f ? 1e-20f : v.y, v.z == 0.0f ? 1e-20f : v.z);
    std::vector<glm::uvec2> listed(grid.entries.begin(), grid.entries.begin() + grid.globals);
    float face = 0.0f, clearance = grid.margin, isotropic = 0.0f;
    if (glm::any(glm::lessThan(g, glm::vec3(0.0f))) || glm::any(glm::greaterThanEqual(g, dims))) {
      const glm::vec3 a = -g * inv, b = (dims - g) * inv;
      const glm::vec3 near = glm::min(a, b), far = glm::max(a, b);
      const float enter = std::max({near.x, near.y, near.z}), leave = std::min({far.x, far.y, far.z});
      isotropic = glm::length(glm::max(glm::max(-g, g - dims), 0.0f)) * grid.cellSize + grid.margin;
      // A ray that misses the box: checked over three times the box's size.
      face = enter <= leave && leave > 0.0f ? enter * grid.cellSize : 3.0f * glm::length(size);
      (enter <= leave && leave > 0.0f ? entering : missing) += 1;
    } else {
      ++inCells;
      const glm::ivec3 c = glm::min(glm::ivec3(g), grid.dims - 1);
      const render::GpuGridCell& cell = grid.cells[(static_cast<size_t>(c.z) * grid.dims.y + c.y) * grid.dims.x + c.x];
      const glm::vec3 exit = (glm::vec3(c) + glm::step(glm::vec3(0.0f), v) - g) * inv;
      const glm::vec3 q = g - glm::vec3(c), toFace = glm::min(q, 1.0f - q);
      isotropic = std::max(std::min({toFace.x, toFace.y, toFace.z}), 0.0f) * grid.cellSize + cell.clearance;
      face = std::max(std::min({exit.x, exit.y, exit.z}), 0.0f) * grid.cellSize;
      clearance = cell.clearance;
      listed.insert(listed.end(), grid.entries.begin() + cell.offset, grid.entries.begin() + cell.offset + cell.count);
    }
    const float step = face + clearance;
    ASSERT_GE(step, isotropic - 1e-4f);
    longer += step > 1.5f * isotropic ? 1 : 0;
    for (size_t k = 0; k < members.size(); ++k) {
      if (std::any_of(listed.begin(), listed.end(), [&](glm::uvec2 e) { return e.x == members[k].begin; })) continue;
      for (int i = 0; i <= 24; ++i) {
        const float along = step * static_cast<float>(i) / 24.0f;
        const float d = sdf::distance(scenes[k], p + v * along);
        ASSERT_GE(d, clearance - std::max(0.0f, along - face) - 1e-4f * (1.0f + along))
            << "member " << k << ", " << along << " along the ray from (" << p.x << ", " << p.y << ", " << p.z << ")";
      }
    }
  }
  EXPECT_GT(inCells, 100);
  EXPECT_GT(entering, 20);
  EXPECT_GT(missing, 20);
  EXPECT_GT(longer, 100);  // the step along the ray is the longer one, often by far
}

// The grid from the members and boxes the flattening recorded is the one built from the
// records alone.
TEST(Grid, FlatteningsMembersGiveTheSameGrid) {
  const scene::Scene s = scene::parseScene(scene::generateScene(500, 4), "generated.json");
  render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false});
  ASSERT_FALSE(gpu.members.empty());
  const render::SceneGrid recorded = render::buildSceneGrid(gpu);
  gpu.members.clear();
  const render::SceneGrid found = render::buildSceneGrid(gpu);
  ASSERT_TRUE(recorded.usable());
  EXPECT_EQ(recorded.dims, found.dims);
  EXPECT_EQ(recorded.origin, found.origin);
  EXPECT_EQ(recorded.cellSize, found.cellSize);
  ASSERT_EQ(recorded.entries.size(), found.entries.size());
  EXPECT_TRUE(std::equal(recorded.entries.begin(), recorded.entries.end(), found.entries.begin()));
  ASSERT_EQ(recorded.cells.size(), found.cells.size());
  for (size_t i = 0; i < found.cells.size(); ++i) {
    ASSERT_EQ(recorded.cells[i].offset, found.cells[i].offset);
    ASSERT_EQ(recorded.cells[i].count, found.cells[i].count);
    ASSERT_EQ(recorded.cells[i].clearance, found.cells[i].clearance);
  }
}

// The grid's build on several threads (GridOptions::threads: the members' passes from 4 096
// members a thread, the cells' in slabs) gives one thread's grid, to the byte.
TEST(Grid, TheBuildOnThreadsIsOneThreadsGrid) {
  const scene::Scene s = scene::parseScene(scene::generateScene(20000, 5), "generated.json");
  const render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false});
  ASSERT_GE(gpu.members.size(), 3u * 4096u);  // three threads' runs at least
  render::GridOptions options;
  options.threads = 1;
  const render::SceneGrid one = render::buildSceneGrid(gpu, options);
  ASSERT_TRUE(one.usable());
  EXPECT_GT(one.chains, 0u);
  auto same = [](const auto& a, const auto& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
  };
  for (const int threads : {2, 3, 8}) {
    SCOPED_TRACE(threads);
    options.threads = threads;
    render::SceneGrid many;
    render::buildSceneGrid(gpu, options, many);
    render::buildSceneGrid(gpu, options, many);  // into the last build's lists
    EXPECT_EQ(many.dims, one.dims);
    EXPECT_EQ(many.cellSize, one.cellSize);
    EXPECT_TRUE(same(many.cells, one.cells));
    EXPECT_TRUE(same(many.entries, one.entries));
    EXPECT_TRUE(same(many.bvh, one.bvh));
    EXPECT_TRUE(same(many.bvhMembers, one.bvhMembers));
    EXPECT_TRUE(same(many.balls, one.balls));
    EXPECT_EQ(many.chains, one.chains);
    EXPECT_EQ(many.chainOperators, one.chainOperators);
    EXPECT_EQ(many.walked, one.walked);
  }
}

TEST(Grid, OnlyWideTopLevelUnionsGetOne) {
  const scene::Scene wide = scene::parseScene(scene::generateScene(40, 2), "generated.json");
  EXPECT_TRUE(render::buildSceneGrid(render::flattenScene(wide, 0.0)).usable());
  // Fewer bounded members than asked for: the tree walk serves them.
  const scene::Scene few = scene::parseScene(kMembers, "members.json");
  render::GridOptions options;
  options.minMembers = 9;
  EXPECT_FALSE(render::buildSceneGrid(render::flattenScene(few, 0.0), options).usable());
  // One smooth union of everything: a single member, nothing to leave out.
  std::string blob = R"({"scene": {"type": "smoothUnion", "radius": 0.2, "children": [)";
  for (int i = 0; i < 20; ++i)
    blob += std::string(i ? ", " : "") + R"({"type": "sphere", "radius": 0.3, "translate": [)" + std::to_string(i) + ", 0, 0]}";
  blob += "]}}";
  EXPECT_FALSE(render::buildSceneGrid(render::flattenScene(scene::parseScene(blob, "blob.json"), 0.0)).usable());
}

struct Rendered {
  std::vector<float> color;
  std::vector<float> surface;
  render::FrameStats stats;
  bool grid = false;
};

Rendered renderWith(const scene::Scene& s, const render::Acceleration& acceleration, int w, int h) {
  render::Renderer& r = test::renderer();
  r.setAcceleration(acceleration);
  r.resize(w, h);
  r.uploadScene(s, 0.0);
  render::RenderSettings settings = s.settings;
  settings.supersample = false;
  r.render({s.camera, s.sky, settings});
  Rendered out{r.readColor(), r.readSurface(), r.lastStats(), r.grid().usable()};
  r.setAccelerated(true);
  return out;
}

// The accelerated mode with the grid (opt-in) and its interpreter (small scenes would get a
// compiled walk).
render::Acceleration withGrid() {
  render::Acceleration a = test::exact(render::Acceleration::withGrid());
  a.compiledWalk = false;
  return a;
}

// A frame with the environment switch `variable` set to `value` ("off" by default), and one
// with it unset (its default).
struct OffAndOn {
  Rendered off, on;
};
OffAndOn renderOffAndOn(const scene::Scene& s, const render::Acceleration& acceleration, const char* variable,
                        const char* value = "off", int w = 96, int h = 54) {
  setenv(variable, value, 1);
  Rendered off = renderWith(s, acceleration, w, h);
  unsetenv(variable);
  return {std::move(off), renderWith(s, acceleration, w, h)};
}

// The members' scene (kMembers) for 0, else a generated scene of |primitives| primitives,
// with hard shadows where primitives < 0.
scene::Scene membersOrGenerated(int primitives) {
  scene::Scene s = primitives == 0 ? scene::parseScene(kMembers, "members.json")
                                   : scene::parseScene(scene::generateScene(std::abs(primitives), 3), "generated.json");
  if (primitives < 0) s.settings.shadows = render::ShadowMode::Hard;
  return s;
}

double differingShare(const std::vector<float>& a, const std::vector<float>& b) {
  int differ = 0;
  for (size_t i = 0; i < a.size(); ++i) differ += std::abs(a[i] - b[i]) > 3.0f / 255.0f;
  return static_cast<double>(differ) / static_cast<double>(a.size());
}

// The same image and surface buffer to the bit, and the same scene evaluations.
void expectSameFrame(const Rendered& a, const Rendered& b) {
  EXPECT_TRUE(a.color == b.color) << differingShare(a.color, b.color) << " of the colour components off by 3/255";
  EXPECT_TRUE(a.surface == b.surface) << differingShare(a.surface, b.surface) << " of the surface components off";
  EXPECT_EQ(a.stats.meanEvaluationsPerPixel, b.stats.meanEvaluationsPerPixel);
}

// The accelerated default takes the members' grid above the compiled walk's limit where the
// grid needs no interpreter (every member a primitive or a chain: the generated scenes), and
// from kGridMinPrimitives primitives on where it does; the tree walk below. gridLarge off keeps
// the tree walk at any size, and `grid` takes the grid below the sizes too.
TEST(Grid, TheDefaultAboveTheCompiledWalk) {
  const scene::Scene tiny = scene::parseScene(scene::generateScene(render::kCompiledWalkMaxPrimitives - 1, 1), "tiny.json");
  const scene::Scene small = scene::parseScene(scene::generateScene(render::kCompiledWalkMaxPrimitives + 8, 1), "small.json");
  const scene::Scene large = scene::parseScene(scene::generateScene(render::kGridMinPrimitives, 1), "large.json");
  const render::PreparedScene compiled = render::prepareScene(tiny, 0.0, render::Acceleration{});
  EXPECT_TRUE(compiled.compiledWalk);
  EXPECT_FALSE(compiled.grid.usable());
  for (const scene::Scene* s : {&small, &large}) {
    const render::PreparedScene byDefault = render::prepareScene(*s, 0.0, render::Acceleration{});
    EXPECT_TRUE(byDefault.grid.usable());
    EXPECT_FALSE(byDefault.compiledWalk);
    EXPECT_EQ(byDefault.grid.walked, 0u);
  }
  EXPECT_GE(render::prepareScene(large, 0.0, render::Acceleration{}).grid.members, 100u);
  render::Acceleration treeWalk;
  treeWalk.gridLarge = false;
  EXPECT_FALSE(render::prepareScene(large, 0.0, treeWalk).grid.usable());
  EXPECT_FALSE(render::prepareScene(large, 0.0, render::Acceleration::none()).grid.usable());

  // Members for the interpreter (here 40 boxes minus a union of two spheres: no chain): the
  // tree walk below kGridMinPrimitives.
  auto carved = [](int count) {
    std::string text = R"({"scene": {"type": "union", "children": [{"type": "plane", "offset": -1})";
    for (int i = 0; i < count; ++i)
      text += R"(, {"type": "subtraction", "translate": [)" + std::to_string(3 * (i % 20)) + ", 0, " +
              std::to_string(3 * (i / 20)) +
              R"(], "children": [{"type": "box", "halfSize": [1, 1, 1]}, {"type": "union", "children": [)"
              R"({"type": "sphere", "radius": 0.6, "translate": [0.5, 0, 0]}, {"type": "sphere", "radius": 0.6}]}]})";
    return scene::parseScene(text + "]}}", "carved.json");
  };
  const render::PreparedScene mixed = render::prepareScene(carved(40), 0.0, render::Acceleration{});
  EXPECT_FALSE(mixed.grid.usable());
  EXPECT_FALSE(mixed.compiledWalk);
  const render::PreparedScene many = render::prepareScene(carved(render::kGridMinPrimitives / 2), 0.0, render::Acceleration{});
  EXPECT_TRUE(many.grid.usable());
  EXPECT_EQ(many.grid.walked, static_cast<size_t>(render::kGridMinPrimitives / 2));
  EXPECT_TRUE(render::prepareScene(carved(40), 0.0, render::Acceleration::withGrid()).grid.usable());
}

// Soft shadows through a cloud of 1 000 primitives, the grid against the tree walk with
// guards (both accelerated: the naive walk of this many runs into llvmpipe's loop limit, see
// below): the penumbra estimate min(k h / t) needs h exact up to t/k, which the grid's BVH
// gives where its cells' bound does not. Without it, 6.3% of colour components were off by
// more than 3/255 in the 10 000-primitive scene at 320x180, most at the shadow's outer edge
// (harder, lighter); with it 3.1% (1.9% without reflections), inside the cloud. Here (160x90)
// 1.8% without it (the test failed), 0.9% with it.
TEST(Grid, SoftShadowsMatchTheTreeWalk) {
  const scene::Scene s = scene::parseScene(scene::generateScene(1000, 1), "generated.json");
  render::Acceleration treeWalk = test::exact();
  treeWalk.grid = false;
  treeWalk.gridLarge = false;
  const Rendered walk = renderWith(s, treeWalk, 160, 90);
  const Rendered fast = renderWith(s, withGrid(), 160, 90);
  ASSERT_TRUE(fast.grid);
  ASSERT_FALSE(walk.grid);
  EXPECT_LE(differingShare(walk.color, fast.color), 0.015);
  EXPECT_LE(differingShare(walk.surface, fast.surface), 0.01);
}

// NOTE: generated scenes stay small: on llvmpipe a naive ray ends after 65535 loop
// iterations (see Acceleration.SameImageAsNaiveWithLessWork), which would spoil the reference.
TEST(Grid, SameImageAsNaive) {
  for (const std::string& text : {std::string(kMembers), scene::generateScene(48, 11), "hard " + scene::generateScene(48, 11)}) {
    SCOPED_TRACE(text.substr(0, 60));
    // "hard ": the scene with hard shadows (whose rays step along the ray in the grid).
    const bool hard = text.rfind("hard ", 0) == 0;
    scene::Scene s = scene::parseScene(hard ? text.substr(5) : text, "scene.json");
    if (hard) s.settings.shadows = render::ShadowMode::Hard;
    const Rendered naive = renderWith(s, render::Acceleration::none(), 64, 36);
    const Rendered fast = renderWith(s, withGrid(), 64, 36);
    ASSERT_TRUE(fast.grid);
    double sum = 0.0;
    for (size_t i = 0; i < naive.color.size(); ++i) sum += std::abs(naive.color[i] - fast.color[i]);
    EXPECT_LE(differingShare(naive.color, fast.color), 0.015);
    EXPECT_LT(sum / static_cast<double>(naive.color.size()), 0.5 / 255.0);
    EXPECT_LE(differingShare(naive.surface, fast.surface), 0.01);
    EXPECT_LT(fast.stats.meanPrimitivesPerPixel, 0.5 * naive.stats.meanPrimitivesPerPixel);
  }
}

// Camera, reflection and hard shadow rays step by the grid's bound along them
// (NoUnlistedMemberLiesOnARaysStepAlongIt) instead of in every direction
// (RAYMARCH_GRID_ALONG=off): the same image within the march's rounding, with fewer
// evaluations.
TEST(Grid, StepsAlongTheRayKeepTheImageWithFewerEvaluations) {
  for (const int primitives : {300, 1000, -1000}) {  // -: hard shadows
    SCOPED_TRACE(primitives);
    const auto [isotropic, along] =
        renderOffAndOn(membersOrGenerated(primitives), test::exact(), "RAYMARCH_GRID_ALONG");
    ASSERT_TRUE(along.grid);
    EXPECT_LE(differingShare(isotropic.color, along.color), 0.002);
    EXPECT_LE(differingShare(isotropic.surface, along.surface), 0.002);
    EXPECT_LT(along.stats.meanEvaluationsPerPixel, 0.95 * isotropic.stats.meanEvaluationsPerPixel);
    std::printf("%d primitives: %.2f -> %.2f evaluations a pixel, %.3f%% of components off\n", primitives,
                isotropic.stats.meanEvaluationsPerPixel, along.stats.meanEvaluationsPerPixel,
                100.0 * differingShare(isotropic.color, along.color));
  }
}

// The hint (gGridHint in shaders/sdf.lib.glsl, RAYMARCH_GRID_HINT=on; off by default since
// 2026-12-25, when the GPU took longer with it): each evaluation takes its cell's list from
// the place of the member that was nearest at the invocation's last evaluation in that cell,
// so that the others are left out against a near value from the start. The same members
// are evaluated or passed over by their bound, so the distance, and the image, are the same
// to the bit (the default against RAYMARCH_GRID_HINT=on), with fewer primitive evaluations.
// The members' scene holds a chain with a subtraction and a member for the interpreter.
// (Both with the lists in record order, RAYMARCH_GRID_SORT=off: the hint's gain is over that
// order; the lists nearest first leave it about 4%.)
TEST(Grid, TheHintKeepsTheImageWithFewerPrimitiveEvaluations) {
  setenv("RAYMARCH_GRID_SORT", "off", 1);
  for (const int primitives : {0, 300, 1000, -1000}) {  // 0: the members' scene; -: hard shadows
    SCOPED_TRACE(primitives);
    const auto [hinted, listOrder] = renderOffAndOn(membersOrGenerated(primitives), withGrid(), "RAYMARCH_GRID_HINT", "on");
    ASSERT_TRUE(hinted.grid);
    expectSameFrame(listOrder, hinted);
    if (primitives != 0) {
      EXPECT_LT(hinted.stats.meanPrimitivesPerPixel, 0.95 * listOrder.stats.meanPrimitivesPerPixel);
    }
    std::printf("%d primitives: %.2f -> %.2f primitive evaluations a pixel\n", primitives,
                listOrder.stats.meanPrimitivesPerPixel, hinted.stats.meanPrimitivesPerPixel);
  }
  unsetenv("RAYMARCH_GRID_SORT");
}

// Smooth clusters of one reach walked nearest first (SceneGrid's comment; opt-in,
// RAYMARCH_GRID_NEAREST_FIRST=on): the same frame to the bit as in their order, soft and hard
// shadows, in a fifth fewer primitive evaluations at least (about a third fewer at 1 000).
TEST(Grid, SmoothClustersNearestFirstKeepTheImageInFewerEvaluations) {
  for (const int primitives : {300, 1000, -1000}) {
    SCOPED_TRACE(primitives);
    const scene::Scene s = membersOrGenerated(primitives);
    EXPECT_EQ(render::prepareScene(s, 0.0, withGrid()).grid.maskableChains, 0u);  // the default
    setenv("RAYMARCH_GRID_NEAREST_FIRST", "on", 1);
    const render::PreparedScene prepared = render::prepareScene(s, 0.0, withGrid());
    unsetenv("RAYMARCH_GRID_NEAREST_FIRST");
    ASSERT_TRUE(prepared.grid.usable());
    EXPECT_GT(prepared.grid.nearestChains, 0u);
    EXPECT_EQ(prepared.grid.nearestChains, prepared.grid.maskableChains);  // one radius a cluster
    const auto [nearest, inOrder] = renderOffAndOn(s, withGrid(), "RAYMARCH_GRID_NEAREST_FIRST", "on");
    expectSameFrame(inOrder, nearest);
    EXPECT_LT(nearest.stats.meanPrimitivesPerPixel, 0.8 * inOrder.stats.meanPrimitivesPerPixel);
    std::printf("%d primitives: %.2f -> %.2f primitive evaluations a pixel\n", primitives,
                inOrder.stats.meanPrimitivesPerPixel, nearest.stats.meanPrimitivesPerPixel);
  }
}

// Each cell's list nearest first (GridOptions::sortedLists, the default): the same members a
// cell as in record order, the nearer to the cell before the farther (seen through the
// one-record members' world balls), and the same frames as the lists in record order in fewer
// primitive evaluations.
TEST(Grid, ListsNearestFirstKeepTheImageInFewerEvaluations) {
  const scene::Scene s = scene::parseScene(scene::generateScene(3000, 4), "generated.json");
  const render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false});
  render::GridOptions options;
  options.sortedLists = false;
  const render::SceneGrid inOrder = render::buildSceneGrid(gpu, options);
  options.sortedLists = true;
  const render::SceneGrid sorted = render::buildSceneGrid(gpu, options);
  ASSERT_TRUE(sorted.usable());
  ASSERT_EQ(sorted.cells.size(), inOrder.cells.size());
  auto key = [](glm::uvec2 e) { return (static_cast<std::uint64_t>(e.x) << 32) | e.y; };
  size_t reordered = 0, listed = 0;
  double ballFalls = 0.0;
  for (size_t i = 0; i < sorted.cells.size(); ++i) {
    const render::GpuGridCell& a = inOrder.cells[i];
    const render::GpuGridCell& b = sorted.cells[i];
    ASSERT_EQ(a.offset, b.offset);
    ASSERT_EQ(a.count, b.count);
    std::vector<std::uint64_t> x, y;
    for (std::uint32_t j = 0; j < a.count; ++j) {
      x.push_back(key(inOrder.entries[a.offset + j]));
      y.push_back(key(sorted.entries[b.offset + j]));
    }
    listed += a.count;
    if (x != y) ++reordered;
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    ASSERT_EQ(x, y) << "cell " << i;
    // Along the sorted list the one-record members' balls lie farther and farther from the
    // cell's centre (less their radius), but for what a box's shape takes back (the balls are
    // not the boxes): here by at most 1.44 cells, against 2.11 in record order.
    const glm::ivec3 c(static_cast<int>(i % sorted.dims.x), static_cast<int>(i / sorted.dims.x % sorted.dims.y),
                       static_cast<int>(i / sorted.dims.x / sorted.dims.y));
    const glm::vec3 centre = sorted.origin + (glm::vec3(c) + 0.5f) * sorted.cellSize;
    float previous = -3.0e38f;
    for (std::uint32_t j = 0; j < b.count; ++j) {
      const glm::uvec2 e = sorted.entries[b.offset + j];
      if ((e.y & render::kGridEntryHead) != 0u || e.y != e.x + 1u) continue;
      const glm::vec4 ball = sorted.balls[e.x];
      if (ball.w >= render::kGridNoBall) continue;
      const float near = std::max(glm::length(centre - glm::vec3(ball)) - ball.w, 0.0f);
      ballFalls = std::max(ballFalls, static_cast<double>(previous - near));
      previous = std::max(previous, near);
    }
  }
  EXPECT_GT(reordered, sorted.cells.size() / 10) << listed << " entries";
  EXPECT_LT(ballFalls, 1.75 * sorted.cellSize);
  std::printf("the balls fall back by at most %.2f cells\n", ballFalls / sorted.cellSize);
  for (const int primitives : {1000, -1000}) {
    SCOPED_TRACE(primitives);
    const scene::Scene generated = membersOrGenerated(primitives);
    const auto [recordOrder, nearestFirst] = renderOffAndOn(generated, withGrid(), "RAYMARCH_GRID_SORT");
    expectSameFrame(recordOrder, nearestFirst);
    EXPECT_LT(nearestFirst.stats.meanPrimitivesPerPixel, 0.97 * recordOrder.stats.meanPrimitivesPerPixel);
    std::printf("%d primitives: %.2f -> %.2f primitive evaluations a pixel\n", primitives,
                recordOrder.stats.meanPrimitivesPerPixel, nearestFirst.stats.meanPrimitivesPerPixel);
  }
}

// The opt-in list probe (RAYMARCH_GRID_LIST_PROBE=on): each cell's ball-nearest one-record
// member evaluated before the rest of its list. The same frames (the minimum does not depend on
// the order; only an exact tie could take the other member's material), fewer evaluations
// than the lists in record order (RAYMARCH_GRID_SORT=off; nearest first they leave it 1%).
TEST(Grid, TheListProbeKeepsTheImageInFewerEvaluations) {
  setenv("RAYMARCH_GRID_SORT", "off", 1);
  for (const int primitives : {300, 1000, -1000}) {
    SCOPED_TRACE(primitives);
    const auto [probed, inOrder] = renderOffAndOn(membersOrGenerated(primitives), withGrid(), "RAYMARCH_GRID_LIST_PROBE", "on");
    expectSameFrame(inOrder, probed);
    EXPECT_LT(probed.stats.meanPrimitivesPerPixel, 0.95 * inOrder.stats.meanPrimitivesPerPixel);
    std::printf("%d primitives: %.2f -> %.2f primitive evaluations a pixel\n", primitives,
                inOrder.stats.meanPrimitivesPerPixel, probed.stats.meanPrimitivesPerPixel);
  }
  unsetenv("RAYMARCH_GRID_SORT");
}

// Clusters whose primitives blend into each other far more than the generated ones (radius 0.9
// at spacings of 0.6: the primitives before the nearest often reach the fold, and the walk goes
// back to the chain's start; 11.32 -> 11.37 primitive evaluations a pixel), one of mixed radii (a smooth union of a smooth union: walked in
// its order, and counted by the program's choice all the same), beside single primitives: the
// same frame to the bit either way, in the grid's lists and through the soft shadows' BVH.
TEST(Grid, TheNearestFirstWalkKeepsBlendedClustersExact) {
  std::string spheres, boxes;
  for (int i = 0; i < 7; ++i) {
    spheres += std::string(i ? ", " : "") + R"({"type": "sphere", "radius": 0.35, "translate": [)" +
               std::to_string(-1.8 + 0.6 * i) + ", " + std::to_string(0.2 * (i % 3)) + R"(, 0]})";
    boxes += std::string(i ? ", " : "") + R"({"type": "roundedBox", "halfSize": [0.25, 0.3, 0.2], "radius": 0.05, "rotate": [0, )" +
             std::to_string(25 * i) + R"(, 10], "translate": [)" + std::to_string(0.3 * (i % 4)) + ", " +
             std::to_string(0.5 * i) + R"(, -1.5]})";
  }
  const scene::Scene s = scene::parseScene(std::string(R"({
    "camera": {"position": [0.5, 3, 7], "lookAt": [0, 0.8, -0.5]},
    "lights": [{"position": [2, 7, 4], "attenuation": [1, 0, 0]}],
    "scene": {"type": "union", "children": [
      {"type": "plane", "offset": -1},
      {"type": "smoothUnion", "radius": 0.9, "children": [)") + spheres + R"(]},
      {"type": "smoothUnion", "radius": 0.6, "translate": [0.3, -0.6, 0], "children": [)" + boxes + R"(]},
      {"type": "smoothUnion", "radius": 0.5, "translate": [2.2, 0, 1], "children": [
        {"type": "smoothUnion", "radius": 0.2, "children": [
          {"type": "sphere", "radius": 0.4}, {"type": "box", "halfSize": [0.3, 0.3, 0.3], "translate": [0.5, 0.2, 0]}]},
        {"type": "torus", "majorRadius": 0.4, "minorRadius": 0.1, "translate": [0, 0.6, 0]},
        {"type": "capsule", "a": [0, 0, 0], "b": [0.6, 0.6, 0], "radius": 0.12, "translate": [-0.6, 0, 0.3]}]},
      {"type": "sphere", "radius": 0.3, "translate": [-2.5, 0, 1]}, {"type": "box", "halfSize": [0.2, 0.4, 0.2], "translate": [-2.5, 0, -1]},
      {"type": "torus", "majorRadius": 0.3, "minorRadius": 0.08, "translate": [2.5, -0.5, -1.5]},
      {"type": "octahedron", "size": 0.35, "translate": [-1, -0.5, 1.5]}, {"type": "sphere", "radius": 0.2, "translate": [1, -0.7, 1.8]},
      {"type": "capsule", "a": [0, 0, 0], "b": [0, 1, 0], "radius": 0.1, "translate": [0, -0.9, 2]}
    ]}})",
                                           "blends.json");
  setenv("RAYMARCH_GRID_NEAREST_FIRST", "on", 1);
  const render::PreparedScene prepared = render::prepareScene(s, 0.0, withGrid());
  unsetenv("RAYMARCH_GRID_NEAREST_FIRST");
  ASSERT_TRUE(prepared.grid.usable());
  EXPECT_EQ(prepared.grid.maskableChains, 3u);
  EXPECT_EQ(prepared.grid.nearestChains, 2u);
  const auto [nearest, inOrder] = renderOffAndOn(s, withGrid(), "RAYMARCH_GRID_NEAREST_FIRST", "on", 128, 72);
  expectSameFrame(inOrder, nearest);
  // Here the walk goes back to the start often, the probe then evaluated twice: a few more.
  EXPECT_LT(nearest.stats.meanPrimitivesPerPixel, 1.1 * inOrder.stats.meanPrimitivesPerPixel);
  std::printf("blends: %.2f -> %.2f primitive evaluations a pixel\n", inOrder.stats.meanPrimitivesPerPixel,
              nearest.stats.meanPrimitivesPerPixel);
  // The naive walk within SameImageAsNaive's tolerance (the grid's bounds step differently).
  const Rendered naive = renderWith(s, render::Acceleration::none(), 128, 72);
  EXPECT_LE(differingShare(naive.color, nearest.color), 0.015);
}

// The fact the nearest-first walk rests on: a fold of the quadratic smooth min of one radius k
// lies below the least of its operands by less than k (and by at most k / 4 a step), however
// many there are and in whatever order; 0 where they lie k apart.
TEST(Grid, ASmoothFoldLiesLessThanItsRadiusBelowItsLeastOperand) {
  auto smin = [](float a, float b, float k) {
    const float h = std::max(k - std::abs(a - b), 0.0f);
    return std::min(a, b) - h * h * 0.25f / std::max(k, 1e-30f);
  };
  std::mt19937 random(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  float deepest = 0.0f;
  for (int trial = 0; trial < 20000; ++trial) {
    const float k = 0.05f + unit(random);
    const int n = 2 + static_cast<int>(unit(random) * 30.0f);
    const float spread = trial % 2 == 0 ? 0.2f * k : 3.0f * k;  // many within reach, or few
    float fold = 0.0f, least = 0.0f;
    for (int i = 0; i < n; ++i) {
      const float d = spread * unit(random) - 0.5f * k;
      fold = i == 0 ? d : smin(fold, d, k);
      least = i == 0 ? d : std::min(least, d);
    }
    ASSERT_LT(least - fold, k);
    ASSERT_LE(least - fold, 0.25f * k * static_cast<float>(n - 1) + 1e-6f);
    deepest = std::max(deepest, (least - fold) / k);
  }
  // Equal operands: the worst case, which approaches k.
  float fold = 0.0f;
  for (int i = 1; i < 1000; ++i) fold = smin(fold, 0.0f, 1.0f);
  EXPECT_LT(-fold, 1.0f);
  EXPECT_GT(-fold, 0.9f);
  EXPECT_GT(deepest, 0.5f);
  // An operand k or more above the fold so far leaves it as it is, to the bit.
  EXPECT_EQ(smin(0.25f, 1.25f, 1.0f), 0.25f);
}

// A primitive's world ball (render::gridBall): its operand ball's centre and world radius,
// plus its reach, so that |p - centre| - w + reach never exceeds the object-space bound
// (|q| - z) x the shader tested before, and is within rounding of it. None for a custom
// primitive, an operator, or a frame that is not a rotation with the record's scale.
TEST(Grid, TheWorldBallIsTheOperandBallInWorldTerms) {
  const scene::Scene s = scene::parseScene(R"({"scene": {"type": "union", "children": [
      {"type": "box", "halfSize": [0.5, 0.2, 0.3], "translate": [3, -1, 2], "rotate": [30, 70, 10], "scale": 2.5},
      {"type": "smoothUnion", "radius": 0.4, "children": [
        {"type": "torus", "majorRadius": 1, "minorRadius": 0.25, "translate": [-2, 0.5, 1], "rotate": [80, 0, 45]},
        {"type": "capsule", "a": [0, 0, 0], "b": [1, 1, 0], "radius": 0.2, "translate": [-1, 0, 1], "scale": 0.5}]}]}})",
                                           "balls.json");
  const render::GpuScene gpu = render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false});
  std::mt19937 random(7);
  std::uniform_real_distribution<float> coordinate(-8.0f, 8.0f);
  int primitives = 0, reached = 0;
  for (const render::GpuNode& record : gpu.nodes) {
    const glm::vec4 ball = render::gridBall(record);
    if (record.header.x >= render::kOpUnion) {
      EXPECT_EQ(ball.w, render::kGridNoBall);
      continue;
    }
    ASSERT_LT(ball.w, render::kGridNoBall);
    ++primitives;
    for (int k = 0; k < 2000; ++k) {
      const glm::vec3 p(coordinate(random), coordinate(random), coordinate(random));
      const float object = (glm::length(sdf::objectPoint(record, p)) - record.extra.z) * record.extra.x;
      const float world = glm::length(p - glm::vec3(ball)) - ball.w + record.extra.y;
      EXPECT_LE(world, object + 1e-5f * (1.0f + std::abs(object)));
      EXPECT_GE(world, object - 1e-3f * (1.0f + std::abs(object)));
      reached += std::abs(world - object) < 1e-3f * (1.0f + std::abs(object)) ? 1 : 0;
    }
  }
  EXPECT_EQ(primitives, 3);
  EXPECT_EQ(reached, 3 * 2000);
  // The smooth union's right operand carries its reach.
  bool reach = false;
  for (const render::GpuNode& record : gpu.nodes) reach = reach || (record.header.x < render::kOpUnion && record.extra.y > 0.3f);
  EXPECT_TRUE(reach);
  // A frame that is not a rotation with the record's scale, and a custom primitive: no ball.
  render::GpuNode stretched = gpu.nodes[0].header.x < render::kOpUnion ? gpu.nodes[0] : gpu.nodes[1];
  stretched.objectFromWorld[0] *= 1.5f;
  EXPECT_EQ(render::gridBall(stretched).w, render::kGridNoBall);
  render::GpuNode custom = stretched;
  custom.header.x = render::kOpCustom;
  EXPECT_EQ(render::gridBall(custom).w, render::kGridNoBall);
}

// The shader tests a primitive's world ball before it reads its record (SceneGrid::balls):
// the same image as the record's own test in its frame (RAYMARCH_GRID_BALLS=off), and within
// rounding the same primitive evaluations. The members' scene holds a chain with a
// subtraction (SDF_GRID_CHAIN_OPERATORS) and a member for the interpreter.
TEST(Grid, WorldBallsKeepTheImage) {
  for (const int primitives : {0, 1000}) {  // 0: the members' scene
    SCOPED_TRACE(primitives);
    const auto [records, balls] = renderOffAndOn(membersOrGenerated(primitives), withGrid(), "RAYMARCH_GRID_BALLS");
    ASSERT_TRUE(balls.grid);
    expectSameFrame(records, balls);
    EXPECT_NEAR(balls.stats.meanPrimitivesPerPixel, records.stats.meanPrimitivesPerPixel,
                0.002 * records.stats.meanPrimitivesPerPixel);
  }
}

// Chains (GridOptions::chains): a member that is a chain of primitives and binary operators
// (a smooth cluster, a subtraction) is flagged, and the shader's list loop takes its
// primitives itself instead of the interpreter, with the same operations in the same order:
// the same image and the same work as the grid without them (RAYMARCH_GRID_CHAINS=off), and
// the kernel without the interpreter where every member is a primitive or a chain (the
// generated scenes).
TEST(Grid, ChainsGiveTheInterpretersImage) {
  const scene::Scene members = scene::parseScene(kMembers, "members.json");
  const render::GpuScene gpu = render::flattenScene(members, 0.0, {.guards = true, .hierarchy = false});
  const std::vector<render::RecordRange> ranges = render::topLevelMembers(gpu);
  ASSERT_EQ(ranges.size(), 9u);
  // The floor, the capsule, the group's four; the smooth cluster of two spheres and the
  // subtraction (a box minus a sphere) are chains, the twisted group is the interpreter's.
  std::vector<std::uint32_t> lengths;
  std::vector<bool> others;
  for (const render::RecordRange& m : ranges) {
    bool other = false;
    lengths.push_back(render::chainLength(gpu, m, &other));
    others.push_back(other);
  }
  EXPECT_EQ(lengths, (std::vector<std::uint32_t>{0, 0, 0, 0, 0, 0, 2, 2, 0}));
  EXPECT_EQ(others, (std::vector<bool>{false, false, false, false, false, false, false, true, false}));
  render::GridOptions options;
  options.minMembers = 4;
  options.nearestFirst = true;  // (opt-in) the smooth cluster's entry checked below
  const render::SceneGrid grid = render::buildSceneGrid(gpu, options);
  ASSERT_TRUE(grid.usable());
  EXPECT_EQ(grid.chains, 2u);
  EXPECT_EQ(grid.chainOperators, 1u);
  EXPECT_EQ(grid.walked, 1u);
  // The smooth cluster (one radius) walked nearest first: flagged with the mask of its two
  // primitives; the subtraction with its end.
  EXPECT_EQ(grid.maskableChains, 1u);
  EXPECT_EQ(grid.nearestChains, 1u);
  std::vector<size_t> flagged;
  for (const glm::uvec2& e : grid.bvhMembers) {
    if (!(e.y & render::kGridEntryHead)) continue;
    if (e.x == ranges[6].begin && e.y == (render::kGridEntryHead | render::kGridEntryMasked | 0x3u)) flagged.push_back(6);
    if (e.x == ranges[7].begin && (e.y & ~render::kGridEntryHead) == ranges[7].end) flagged.push_back(7);
  }
  std::sort(flagged.begin(), flagged.end());  // the BVH's order
  EXPECT_EQ(flagged, (std::vector<size_t>{6, 7}));
  options.walkedMembers = false;  // members for the interpreter: no grid, as the default asks below 1 000
  EXPECT_FALSE(render::buildSceneGrid(gpu, options).usable());
  options.walkedMembers = true;
  options.chains = false;
  EXPECT_EQ(render::buildSceneGrid(gpu, options).walked, 3u);  // the cluster, the subtraction, the twist

  // A generated scene: its smooth clusters are chains, so the interpreter is left out.
  const scene::Scene s = scene::parseScene(scene::generateScene(300, 3), "generated.json");
  const render::SceneGrid generated =
      render::buildSceneGrid(render::flattenScene(s, 0.0, {.guards = true, .hierarchy = false}));
  ASSERT_TRUE(generated.usable());
  EXPECT_GE(generated.chains, 5u);
  EXPECT_EQ(generated.walked, 0u);
  EXPECT_EQ(generated.chainOperators, 0u);  // unions and smooth unions alone: no operator code
  for (const std::string& text : {std::string(kMembers), scene::generateScene(300, 3)}) {
    SCOPED_TRACE(text.substr(0, 60));
    const scene::Scene scene = scene::parseScene(text, "scene.json");
    // NOTE: the chains' primitives tested as the interpreter tests them, in their own frames:
    // their world balls (Grid.WorldBallsKeepTheImage) are a part in 10^5 larger, which moves
    // the count of primitive evaluations by as much.
    setenv("RAYMARCH_GRID_BALLS", "off", 1);
    const Rendered chains = renderWith(scene, withGrid(), 64, 36);
    setenv("RAYMARCH_GRID_CHAINS", "off", 1);
    const Rendered interpreted = renderWith(scene, withGrid(), 64, 36);
    unsetenv("RAYMARCH_GRID_CHAINS");
    unsetenv("RAYMARCH_GRID_BALLS");
    ASSERT_TRUE(chains.grid);
    EXPECT_EQ(differingShare(chains.color, interpreted.color), 0.0);
    EXPECT_EQ(differingShare(chains.surface, interpreted.surface), 0.0);
    EXPECT_EQ(chains.stats.meanStepsPerPixel, interpreted.stats.meanStepsPerPixel);
    EXPECT_EQ(chains.stats.meanEvaluationsPerPixel, interpreted.stats.meanEvaluationsPerPixel);
    EXPECT_EQ(chains.stats.meanPrimitivesPerPixel, interpreted.stats.meanPrimitivesPerPixel);
  }
}

// A parameter slides a row of twelve spheres (twelve members) sideways: the next upload
// rebuilds the grid, and the image follows the naive one; with the camera pass too (its
// records are the frame's own: nothing of the last frame's march is kept).
TEST(Grid, ParameterEditThatMovesMembersRebuildsTheGrid) {
  std::string text = R"({"parameters": {"shift": {"default": 0, "min": -3, "max": 3}},
      "camera": {"position": [0, 1.5, 6], "lookAt": [0, 0, 0], "fovDegrees": 60},
      "scene": {"type": "union", "children": [{"type": "plane", "offset": -1},
        {"type": "union", "translate": ["shift", 0, 0], "children": [)";
  for (int i = 0; i < 12; ++i)
    text += std::string(i ? ", " : "") + R"({"type": "sphere", "radius": 0.3, "translate": [)" +
            std::to_string(-2.75 + 0.5 * i) + ", 0, " + std::to_string(i % 2 ? 0.4 : -0.4) + "]}";
  text += "]}]}}";
  for (const bool cameraPass : {false, true}) {
    SCOPED_TRACE(cameraPass ? "camera pass" : "camera rays in the image pass");
    scene::Scene moved = scene::parseScene(text, "move.json");
    render::Renderer& r = test::renderer();
    render::Acceleration a = withGrid();
    a.pixelQueue = !cameraPass;
    a.cameraPass = cameraPass;
    r.setAcceleration(a);
    r.takeTheCameraPassAtAnySize(cameraPass);
    r.resize(48, 32);
    render::RenderSettings settings = moved.settings;
    settings.supersample = false;
    r.uploadScene(moved, 0.0);
    ASSERT_TRUE(r.grid().usable());
    const glm::vec3 originBefore = r.grid().origin;
    r.render({moved.camera, moved.sky, settings});
    EXPECT_EQ(r.lastFrameCameraPass(), cameraPass);
    const std::vector<float> before = r.readSurface();
    moved.parameters[0].value = 1.5f;
    r.uploadScene(moved, 0.0);
    EXPECT_NEAR(r.grid().origin.x, originBefore.x + 1.5f, 1e-3f) << "the grid moved with its members";
    r.render({moved.camera, moved.sky, settings});
    const std::vector<float> after = r.readSurface();
    r.takeTheCameraPassAtAnySize(false);
    r.setAccelerated(true);
    const Rendered naive = renderWith(moved, render::Acceleration::none(), 48, 32);
    EXPECT_LE(differingShare(after, naive.surface), 0.01);
    EXPECT_GT(differingShare(after, before), 0.02) << "the row moved";
  }
}

}  // namespace
}  // namespace raymarch
