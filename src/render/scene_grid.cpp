#include "render/scene_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <thread>
#include <utility>

#include "sdf/bounds.h"
#include "util/parallel.h"

namespace raymarch::render {
namespace {

// A value of the postfix walk: its records [begin, end), and for a union of members (a
// composite) the members themselves.
struct Value {
  std::uint32_t begin = 0, end = 0;
  bool composite = false;
  std::vector<RecordRange> members;
};

void appendMembers(std::vector<RecordRange>& out, Value& value) {
  if (!value.composite) {
    out.push_back({value.begin, value.end});
    return;
  }
  if (out.empty()) {
    out = std::move(value.members);
    return;
  }
  out.insert(out.end(), value.members.begin(), value.members.end());
}

// Replays the shader's stack over records [begin, end) (guard subtrees one value each).
// NOTE: inside a domain the point is not the world's, so a union there is one member.
Value parseRange(const std::vector<GpuNode>& nodes, std::uint32_t begin, std::uint32_t end) {
  std::vector<Value> stack;
  std::vector<std::pair<std::uint32_t, size_t>> domains;  // begin record, stack size there
  for (std::uint32_t i = begin; i < end; ++i) {
    const std::uint32_t op = nodes[i].header.x;
    if (op < kOpUnion) {
      stack.push_back({i, i + 1, false, {}});
    } else if (op == kOpGuard) {
      const std::uint32_t past = std::min<std::uint32_t>(nodes[i].header.z, end);
      Value inside = parseRange(nodes, i + 1, past);
      if (!inside.composite) inside.begin = i;  // the guard stays with its subtree
      stack.push_back(std::move(inside));
      i = past - 1;
    } else if (op == kOpDomainBegin) {
      domains.push_back({i, stack.size()});
    } else if (op == kOpDomainEnd) {
      if (domains.empty() || stack.empty()) return {begin, end, false, {}};
      stack.back() = {domains.back().first, i + 1, false, {}};
      domains.pop_back();
    } else if (op == kOpOnion || op == kOpRound) {
      if (stack.empty()) return {begin, end, false, {}};
      stack.back() = {stack.back().begin, i + 1, false, {}};
    } else {
      if (stack.size() < 2) return {begin, end, false, {}};
      Value b = std::move(stack.back());
      stack.pop_back();
      Value& a = stack.back();
      if (op == kOpUnion) {
        Value joined{a.begin, i + 1, true, {}};
        appendMembers(joined.members, a);
        appendMembers(joined.members, b);
        a = std::move(joined);
      } else {
        a = {a.begin, i + 1, false, {}};
      }
    }
  }
  if (stack.size() != 1) return {begin, end, false, {}};
  return std::move(stack.back());
}

struct Box {
  glm::vec3 lo, hi;
};

// The member's box, as sdf::Bounds promises it (where its distance is <= r, p lies in the box
// grown by r), with an inverted axis (an empty intersection) made ordinary: the inverted box
// grown by r lies inside the ordinary one grown by r. False where it is unbounded.
// `walker` is left empty (one walker serves every member, without allocations).
bool memberBox(const GpuScene& gpu, RecordRange range, sdf::BoundsWalker& walker, Box& box) {
  for (std::uint32_t i = range.begin; i < range.end; ++i) walker.add(gpu.nodes[i]);
  if (walker.empty()) return false;
  const sdf::Bounds b = walker.top();
  while (!walker.empty()) walker.pop();
  if (b.infinite()) return false;
  box = {glm::min(b.lo, b.hi), glm::max(b.lo, b.hi)};
  return std::isfinite(box.lo.x) && std::isfinite(box.lo.y) && std::isfinite(box.lo.z) &&
         std::isfinite(box.hi.x) && std::isfinite(box.hi.y) && std::isfinite(box.hi.z);
}

// Chessboard distance (in blocks) of every block to the nearest touched one (touched: 0), by
// the two raster passes of a 3x3x3 mask, which is exact for this metric.
std::vector<std::uint16_t> chessboardDistance(const std::vector<std::uint8_t>& touched, glm::ivec3 dims) {
  const auto cap = static_cast<std::uint16_t>(std::min(dims.x + dims.y + dims.z, 60000));
  std::vector<std::uint16_t> d(touched.size());
  for (size_t i = 0; i < touched.size(); ++i) d[i] = touched[i] ? 0 : cap;
  auto at = [&](int x, int y, int z) { return (static_cast<size_t>(z) * dims.y + y) * dims.x + x; };
  for (int pass = 0; pass < 2; ++pass) {
    const int step = pass == 0 ? 1 : -1;
    const int x0 = pass == 0 ? 0 : dims.x - 1, y0 = pass == 0 ? 0 : dims.y - 1, z0 = pass == 0 ? 0 : dims.z - 1;
    for (int z = z0; z >= 0 && z < dims.z; z += step)
      for (int y = y0; y >= 0 && y < dims.y; y += step)
        for (int x = x0; x >= 0 && x < dims.x; x += step) {
          std::uint16_t& here = d[at(x, y, z)];
          if (here == 0) continue;
          // The 13 neighbours already visited in this pass's order.
          for (int dz = -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                const int nx = x + step * dx, ny = y + step * dy, nz = z + step * dz;
                if (nx < 0 || ny < 0 || nz < 0 || nx >= dims.x || ny >= dims.y || nz >= dims.z) continue;
                here = std::min<std::uint16_t>(here, static_cast<std::uint16_t>(d[at(nx, ny, nz)] + 1));
              }
        }
  }
  return d;
}

// buildSceneGrid's lists besides the grid's own, kept from build to build (one set a thread).
struct GridScratch {
  std::vector<RecordRange> members, bounded;
  std::vector<Box> found, boxes;
  std::vector<bool> finite;
  std::vector<std::uint32_t> counts, order;
  // Per bounded member: its entry's y flags (kGridEntryHead for a chain, else 0), with
  // kGridEntryMasked and the mask of its primitives for a chain walked nearest first.
  std::vector<std::uint32_t> heads;
  std::vector<std::uint64_t> keys;
  std::vector<glm::ivec3> ranges;
  std::vector<float> entryKeys;  // per entry, the sort's key (GridOptions::sortedLists)
};
thread_local GridScratch gridScratch;

// The members' BVH over order[begin, end) (indices into boxes, in Morton order of their
// centres), depth first: each node halves its range, leaves of up to kBvhLeaf members.
constexpr size_t kBvhLeaf = 4;

// The nodes of the BVH over n members.
size_t bvhNodes(size_t n) { return n <= kBvhLeaf ? 1 : 1 + bvhNodes(n / 2) + bvhNodes(n - n / 2); }

// The BVH over order[begin, end) into nodes[index, past) (depth first), the top `split`
// levels' left halves on threads of their own (their right halves' places from bvhNodes).
// Returns the node's box.
Box buildBvh(const std::vector<Box>& boxes, const std::vector<std::uint32_t>& order, size_t begin, size_t end,
             std::vector<GpuGridBvhNode>& nodes, size_t index, int split, size_t& past) {
  Box box{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max())};
  std::uint32_t first = 0, count = 0;
  if (end - begin <= kBvhLeaf) {
    for (size_t i = begin; i < end; ++i) {
      box.lo = glm::min(box.lo, boxes[order[i]].lo);
      box.hi = glm::max(box.hi, boxes[order[i]].hi);
    }
    first = static_cast<std::uint32_t>(begin);
    count = static_cast<std::uint32_t>(end - begin);
    past = index + 1;
  } else {
    const size_t middle = begin + (end - begin) / 2;
    Box left;
    size_t right = 0;
    std::thread thread;
    if (split > 0) {
      right = index + 1 + bvhNodes(middle - begin);
      thread = std::thread([&] {
        size_t unused = 0;
        left = buildBvh(boxes, order, begin, middle, nodes, index + 1, split - 1, unused);
      });
    } else {
      left = buildBvh(boxes, order, begin, middle, nodes, index + 1, 0, right);
    }
    first = static_cast<std::uint32_t>(right);
    const Box other = buildBvh(boxes, order, middle, end, nodes, right, std::max(split - 1, 0), past);
    if (thread.joinable()) thread.join();
    box = {glm::min(left.lo, other.lo), glm::max(left.hi, other.hi)};
  }
  nodes[index].lo = glm::vec4(box.lo, glm::uintBitsToFloat(first));
  nodes[index].hi = glm::vec4(box.hi, glm::uintBitsToFloat(count));
  return box;
}

// The 10 low bits of v spread to every third bit (a Morton code's one axis).
std::uint32_t spreadBits(std::uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

}  // namespace

glm::vec4 gridBall(const GpuNode& record) {
  const glm::vec4 none(0.0f, 0.0f, 0.0f, kGridNoBall);
  const float scale = record.extra.x, radius = record.extra.z;
  if (record.header.x >= kOpUnion || record.header.x == kOpCustom || !(radius > 0.0f) || !(scale > 0.0f)) return none;
  // q = A p + b with A = R / scale (R a rotation): then A^T A = I / scale^2, the centre
  // (q = 0) is -A^-1 b = -scale^2 A^T b, and |q| = |p - centre| / scale.
  const glm::mat3 a(glm::vec3(record.objectFromWorld[0]), glm::vec3(record.objectFromWorld[1]),
                    glm::vec3(record.objectFromWorld[2]));  // columns: the rows of A, so a = A^T
  const glm::vec3 b(record.objectFromWorld[0].w, record.objectFromWorld[1].w, record.objectFromWorld[2].w);
  const glm::mat3 gram = glm::transpose(a) * a * (scale * scale);  // A A^T scale^2, I for a rotation
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (std::abs(gram[c][r] - (r == c ? 1.0f : 0.0f)) > 1e-4f) return none;
  const glm::vec3 centre = -(scale * scale) * (a * b);
  // The radius grown by a part in 10^5 (and the centre's rounding): the object-space test's
  // result where both are computed in floats.
  const float world = radius * scale * (1.0f + 1e-5f) + 1e-5f * glm::length(centre);
  return glm::vec4(centre, world + std::max(record.extra.y, 0.0f));
}

std::uint32_t chainLength(const GpuScene& gpu, RecordRange member, bool* otherOperators) {
  if (otherOperators) *otherOperators = false;
  std::uint32_t first = member.begin;
  const std::vector<GpuNode>& nodes = gpu.nodes;
  if (member.end > nodes.size() || member.end >= kGridEntryHead || member.end - member.begin < 3) return 0;
  // A guard over the whole member stays with it (its box is tested first).
  if (nodes[first].header.x == kOpGuard) {
    if (nodes[first].header.z != member.end) return 0;
    ++first;
  }
  auto primitive = [&](std::uint32_t i) { return nodes[i].header.x < kOpUnion && nodes[i].header.x != kOpCustom; };
  auto binary = [](std::uint32_t op) {
    return (op >= kOpUnion && op <= kOpSmoothSubtraction) || (op >= kOpChamferUnion && op <= kOpRoundSubtraction);
  };
  if (member.end <= first || (member.end - first) % 2 == 0 || !primitive(first)) return 0;
  // Each further primitive is the right operand of the binary operator after it: one that its
  // union or smooth union combines in one step (GpuNode::extra: w 1, y the operator's reach),
  // or any other (the operator's record then does it).
  bool others = false;
  for (std::uint32_t i = first + 1; i < member.end; i += 2) {
    const GpuNode& operand = nodes[i];
    const std::uint32_t op = nodes[i + 1].header.x;
    if (!primitive(i) || !binary(op)) return 0;
    if (operand.extra.w > 0.0f) {
      if ((op != kOpUnion && op != kOpSmoothUnion) || operand.extra.y != (op == kOpUnion ? 0.0f : nodes[i + 1].p0.x))
        return 0;
    } else {
      others = true;
    }
  }
  if (otherOperators) *otherOperators = others;
  return (member.end - first + 1) / 2;
}

std::vector<RecordRange> topLevelMembers(const GpuScene& gpu) {
  const auto count = static_cast<std::uint32_t>(gpu.nodes.size());
  if (count == 0) return {};
  Value root = parseRange(gpu.nodes, 0, count);
  std::vector<RecordRange> members;
  appendMembers(members, root);
  std::sort(members.begin(), members.end(), [](RecordRange a, RecordRange b) { return a.begin < b.begin; });
  return members;
}

SceneGrid buildSceneGrid(const GpuScene& gpu, const GridOptions& options) {
  SceneGrid grid;
  buildSceneGrid(gpu, options, grid);
  return grid;
}

void buildSceneGrid(const GpuScene& gpu, const GridOptions& options, SceneGrid& grid) {
  // NOTE: the lists keep their memory from build to build, and so do the scratch lists.
  auto keptCells = std::move(grid.cells);
  auto keptEntries = std::move(grid.entries);
  auto keptBvh = std::move(grid.bvh);
  auto keptBvhMembers = std::move(grid.bvhMembers);
  auto keptBalls = std::move(grid.balls);
  grid = SceneGrid{};
  grid.cells = std::move(keptCells);
  grid.entries = std::move(keptEntries);
  grid.bvh = std::move(keptBvh);
  grid.bvhMembers = std::move(keptBvhMembers);
  grid.balls = std::move(keptBalls);
  grid.cells.clear();
  grid.entries.clear();
  grid.bvh.clear();
  grid.bvhMembers.clear();
  grid.balls.clear();
  // NOTE: references, so that the worker threads below use these lists, not their own.
  GridScratch& scratch = gridScratch;
  std::vector<RecordRange>& bounded = scratch.bounded;
  std::vector<Box>& boxes = scratch.boxes;
  std::vector<std::uint32_t>& counts = scratch.counts;
  std::vector<glm::ivec3>& ranges = scratch.ranges;
  bounded.clear();
  boxes.clear();
  std::vector<glm::uvec2> globals;
  Box all{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max())};
  // The members and boxes the flattening found, or (records without them) found here.
  std::vector<RecordRange>& members = scratch.members;
  std::vector<Box>& found = scratch.found;
  std::vector<bool>& finite = scratch.finite;
  members.clear();
  found.clear();
  finite.clear();
  if (!gpu.members.empty()) {
    for (const GpuMember& m : gpu.members) {
      members.push_back({m.begin, m.end});
      found.push_back({glm::min(m.lo, m.hi), glm::max(m.lo, m.hi)});
      finite.push_back(m.bounded());
    }
  } else {
    members = topLevelMembers(gpu);
    sdf::BoundsWalker walker;
    for (const RecordRange& m : members) {
      Box box{glm::vec3(0.0f), glm::vec3(0.0f)};
      finite.push_back(memberBox(gpu, m, walker, box));
      found.push_back(box);
    }
  }
  for (size_t k = 0; k < members.size(); ++k) {
    const RecordRange& m = members[k];
    const Box& box = found[k];
    if (!finite[k]) {
      globals.push_back({m.begin, m.end});
      continue;
    }
    bounded.push_back(m);
    boxes.push_back(box);
    all.lo = glm::min(all.lo, box.lo);
    all.hi = glm::max(all.hi, box.hi);
  }
  if (bounded.size() < options.minMembers) return;
  // The build's passes over the members on up to 8 threads (GridOptions::threads), a run of
  // them each, from 4 096 members a thread (the cells' passes below in slabs of z).
  const int hardware = util::threadsFor(options.threads);
  const int memberThreads = static_cast<int>(std::clamp<size_t>(bounded.size() / 4096, 1, static_cast<size_t>(hardware)));
  auto run = [&](int c) {  // thread c's members
    return std::pair<size_t, size_t>(bounded.size() * static_cast<size_t>(c) / static_cast<size_t>(memberThreads),
                                     bounded.size() * static_cast<size_t>(c + 1) / static_cast<size_t>(memberThreads));
  };
  std::vector<std::uint32_t>& heads = scratch.heads;
  heads.resize(bounded.size());
  for (const glm::uvec2& g : globals) grid.walked += g.y - g.x > 1 ? 1 : 0;
  // Per thread: chains, with other operators, walked, maskable, nearest first.
  std::vector<std::array<std::size_t, 5>> tallies(static_cast<size_t>(memberThreads), std::array<std::size_t, 5>{});
  util::inParallel(memberThreads, [&](int c) {
    std::array<std::size_t, 5>& tally = tallies[static_cast<size_t>(c)];
    for (size_t m = run(c).first; m < run(c).second; ++m) {
      bool others = false;
      const std::uint32_t length = options.chains ? chainLength(gpu, bounded[m], &others) : 0;
      const bool chain = length > 0;
      heads[m] = chain ? kGridEntryHead : 0u;
      tally[0] += chain ? 1 : 0;
      tally[1] += chain && others ? 1 : 0;
      tally[2] += !chain && bounded[m].end - bounded[m].begin > 1 ? 1 : 0;
      if (!chain || others || length > kGridChainMaskBits || !options.nearestFirst) continue;
      ++tally[3];
      // One reach: the second primitive's (each further one is its operator's right operand).
      const std::uint32_t first = bounded[m].begin + (gpu.nodes[bounded[m].begin].header.x == kOpGuard ? 1u : 0u);
      const float reach = gpu.nodes[first + 1].extra.y;
      bool one = true;
      for (std::uint32_t j = 2; j < length; ++j) one = one && gpu.nodes[first + 2 * j - 1].extra.y == reach;
      if (!one) continue;
      ++tally[4];
      heads[m] = kGridEntryHead | kGridEntryMasked | ((1u << length) - 1u);
    }
  });
  for (const std::array<std::size_t, 5>& tally : tallies) {
    grid.chains += tally[0];
    grid.chainOperators += tally[1];
    grid.walked += tally[2];
    grid.maskableChains += tally[3];
    grid.nearestChains += tally[4];
  }
  if (grid.walked > 0 && !options.walkedMembers) return;

  // The cell side for about cellsPerMember cells a member over the members' box, then made
  // larger until the grid (grown by the margin) fits the limits.
  const glm::vec3 extent = glm::max(all.hi - all.lo, glm::vec3(1e-3f * std::max({all.hi.x - all.lo.x,
                                                                               all.hi.y - all.lo.y,
                                                                               all.hi.z - all.lo.z, 1e-3f})));
  float cell = std::cbrt(extent.x * extent.y * extent.z /
                         (options.cellsPerMember * static_cast<float>(bounded.size())));
  glm::ivec3 dims;
  float margin;
  for (;;) {
    margin = options.marginShare * cell;
    const glm::vec3 size = extent + 2.0f * margin;
    const glm::vec3 cells = glm::ceil(size / cell);
    const float most = std::max({cells.x, cells.y, cells.z});
    if (most > static_cast<float>(options.maxCellsPerAxis)) {
      cell *= most / static_cast<float>(options.maxCellsPerAxis) * 1.001f;
      continue;
    }
    const double total = static_cast<double>(cells.x) * cells.y * cells.z;
    if (total > static_cast<double>(options.maxCells)) {
      cell *= static_cast<float>(std::cbrt(total / static_cast<double>(options.maxCells))) * 1.001f;
      continue;
    }
    dims = glm::max(glm::ivec3(cells), glm::ivec3(1));
    break;
  }
  grid.origin = all.lo - margin;
  grid.cellSize = cell;
  grid.dims = dims;
  grid.margin = margin;
  grid.members = bounded.size();
  grid.globals = static_cast<std::uint32_t>(globals.size());

  // The BVH: members sorted by the Morton code of their box centres (10 bits an axis over
  // the members' box; ties by index), then halved range by range.
  // (Each thread sorts its run's keys, then the runs are merged: the keys are distinct, so
  // the order is one thread's.)
  std::vector<std::uint64_t>& keys = scratch.keys;
  keys.resize(bounded.size());
  const glm::vec3 toCode = 1023.0f / extent;
  util::inParallel(memberThreads, [&](int c) {
    for (size_t i = run(c).first; i < run(c).second; ++i) {
      const glm::uvec3 q(glm::clamp((0.5f * (boxes[i].lo + boxes[i].hi) - all.lo) * toCode, 0.0f, 1023.0f));
      const std::uint32_t code = spreadBits(q.x) | (spreadBits(q.y) << 1) | (spreadBits(q.z) << 2);
      keys[i] = (static_cast<std::uint64_t>(code) << 32) | i;
    }
    std::sort(keys.begin() + static_cast<long>(run(c).first), keys.begin() + static_cast<long>(run(c).second));
  });
  for (int c = 1; c < memberThreads; ++c)
    std::inplace_merge(keys.begin(), keys.begin() + static_cast<long>(run(c).first),
                       keys.begin() + static_cast<long>(run(c).second));
  std::vector<std::uint32_t>& order = scratch.order;
  order.resize(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) order[i] = static_cast<std::uint32_t>(keys[i]);
  grid.bvh.resize(bvhNodes(order.size()));
  int split = 0;  // levels of halves on threads of their own
  while ((2 << split) <= memberThreads) ++split;
  size_t past = 0;
  buildBvh(boxes, order, 0, order.size(), grid.bvh, 0, split, past);
  grid.bvhMembers.resize(order.size());
  for (size_t i = 0; i < order.size(); ++i)
    grid.bvhMembers[i] = {bounded[order[i]].begin, (heads[order[i]] & kGridEntryMasked) != 0u ? heads[order[i]]
                                                                                                : bounded[order[i]].end | heads[order[i]]};

  const size_t cellCount = static_cast<size_t>(dims.x) * dims.y * dims.z;
  auto cellRange = [&](const Box& box, float grow, glm::ivec3& lo, glm::ivec3& hi) {
    lo = glm::clamp(glm::ivec3(glm::floor((box.lo - grow - grid.origin) / cell)), glm::ivec3(0), dims - 1);
    hi = glm::clamp(glm::ivec3(glm::floor((box.hi + grow - grid.origin) / cell)), glm::ivec3(0), dims - 1);
  };
  auto index = [&](int x, int y, int z) { return (static_cast<size_t>(z) * dims.y + y) * dims.x + x; };

  // Lists: counted, then filled (each cell's members in record order, then nearest first:
  // GridOptions::sortedLists), each pass in slabs of z on a few threads (a slab's cells are
  // its own). Blocks of kBlock^3 cells a box touches (ungrown) give the empty cells' clearance.
  constexpr int kBlock = 4;
  const glm::ivec3 blockDims = (dims + kBlock - 1) / kBlock;
  std::vector<std::uint8_t> touched(static_cast<size_t>(blockDims.x) * blockDims.y * blockDims.z, 0);
  // (In slabs of blocks' z, a slab each thread.)
  const int blockThreads = std::min(memberThreads, blockDims.z);
  util::inParallel(blockThreads, [&](int c) {
    const int z0 = blockDims.z * c / blockThreads, z1 = blockDims.z * (c + 1) / blockThreads;
    for (const Box& box : boxes) {
      glm::ivec3 lo, hi;
      cellRange(box, 0.0f, lo, hi);
      lo /= kBlock;
      hi /= kBlock;
      for (int z = std::max(lo.z, z0); z <= std::min(hi.z, z1 - 1); ++z)
        for (int y = lo.y; y <= hi.y; ++y)
          for (int x = lo.x; x <= hi.x; ++x) touched[(static_cast<size_t>(z) * blockDims.y + y) * blockDims.x + x] = 1;
    }
  });
  const std::vector<std::uint16_t> kb = chessboardDistance(touched, blockDims);

  const int threads = std::min(hardware, dims.z);
  auto inSlabs = [&](const auto& work) {  // work(z0, z1) for slabs covering [0, dims.z)
    util::inParallel(threads, [&](int t) { work(dims.z * t / threads, dims.z * (t + 1) / threads); });
  };
  counts.assign(cellCount, 0);
  ranges.resize(boxes.size() * 2);
  util::inParallel(memberThreads, [&](int c) {
    for (size_t m = run(c).first; m < run(c).second; ++m) cellRange(boxes[m], margin, ranges[2 * m], ranges[2 * m + 1]);
  });
  // The records' balls beside the counts, a share of the records each slab (3 ms of a 100 000-
  // primitive rebuild on one thread).
  const size_t records = gpu.nodes.size();
  grid.balls.resize(records);
  inSlabs([&](int z0, int z1) {
    for (size_t m = 0; m < boxes.size(); ++m) {
      const glm::ivec3 lo = ranges[2 * m], hi = ranges[2 * m + 1];
      for (int z = std::max(lo.z, z0); z <= std::min(hi.z, z1 - 1); ++z)
        for (int y = lo.y; y <= hi.y; ++y)
          for (int x = lo.x; x <= hi.x; ++x) ++counts[index(x, y, z)];
    }
    const size_t r1 = records * static_cast<size_t>(z1) / static_cast<size_t>(dims.z);
    for (size_t r = records * static_cast<size_t>(z0) / static_cast<size_t>(dims.z); r < r1; ++r)
      grid.balls[r] = gridBall(gpu.nodes[r]);
  });
  // The first primitive's ball of a chain walked nearest first grows by the chain's reach
  // (see the top of scene_grid.h); its own ball test, where the walk starts from it, only
  // errs to the safe side.
  if (grid.nearestChains > 0) {
    for (size_t m = 0; m < bounded.size(); ++m) {
      if ((heads[m] & kGridEntryMasked) == 0u) continue;
      const std::uint32_t first = bounded[m].begin + (gpu.nodes[bounded[m].begin].header.x == kOpGuard ? 1u : 0u);
      glm::vec4& ball = grid.balls[first];
      if (ball.w < kGridNoBall) ball.w += std::max(gpu.nodes[first + 1].extra.y, 0.0f);
    }
  }
  grid.cells.resize(cellCount);
  std::uint32_t offset = grid.globals;
  for (size_t i = 0; i < cellCount; ++i) {
    grid.cells[i] = {offset, 0, margin, 0};
    offset += counts[i];
  }
  grid.entries.resize(offset);
  std::copy(globals.begin(), globals.end(), grid.entries.begin());
  std::vector<float>& entryKeys = scratch.entryKeys;  // (the cells' entries' alone are read)
  if (options.sortedLists) entryKeys.resize(offset);
  inSlabs([&](int z0, int z1) {
    for (size_t m = 0; m < boxes.size(); ++m) {
      const glm::ivec3 lo = ranges[2 * m], hi = ranges[2 * m + 1];
      const glm::uvec2 entry(bounded[m].begin, (heads[m] & kGridEntryMasked) != 0u ? heads[m] : bounded[m].end | heads[m]);
      const Box& box = boxes[m];
      for (int z = std::max(lo.z, z0); z <= std::min(hi.z, z1 - 1); ++z) {
        // The box's gap from the cell's box on each axis (0 where they overlap on it).
        const float cz = grid.origin.z + static_cast<float>(z) * cell;
        const float gz = std::max(std::max(box.lo.z - (cz + cell), cz - box.hi.z), 0.0f);
        for (int y = lo.y; y <= hi.y; ++y) {
          const float cy = grid.origin.y + static_cast<float>(y) * cell;
          const float gy = std::max(std::max(box.lo.y - (cy + cell), cy - box.hi.y), 0.0f);
          for (int x = lo.x; x <= hi.x; ++x) {
            GpuGridCell& c = grid.cells[index(x, y, z)];
            if (options.sortedLists) {
              const float cx = grid.origin.x + static_cast<float>(x) * cell;
              const float gx = std::max(std::max(box.lo.x - (cx + cell), cx - box.hi.x), 0.0f);
              entryKeys[c.offset + c.count] = gx * gx + gy * gy + gz * gz;
            }
            grid.entries[c.offset + c.count++] = entry;
          }
        }
      }
    }
    // Each list nearest first (GridOptions::sortedLists): by its members' squared box gap
    // from the cell, ties in record order (a stable insertion sort: the lists are short).
    if (options.sortedLists) {
      const size_t end = index(0, 0, z1), begin = index(0, 0, z0);
      for (size_t ci = begin; ci < end; ++ci) {
        const GpuGridCell& c = grid.cells[ci];
        if (c.count == 0) continue;
        float* key = entryKeys.data() + c.offset;
        glm::uvec2* list = grid.entries.data() + c.offset;
        for (std::uint32_t j = 1; j < c.count; ++j) {
          const float k = key[j];
          if (!(key[j - 1] > k)) continue;
          const glm::uvec2 e = list[j];
          std::uint32_t i = j;
          for (; i > 0 && key[i - 1] > k; --i) {
            key[i] = key[i - 1];
            list[i] = list[i - 1];
          }
          key[i] = k;
          list[i] = e;
        }
      }
    }
    // Clearances: margin where members are listed; in an empty cell of a block kb blocks (on
    // some axis) from the nearest touched one, every box is also at least exit(p) +
    // (kb - 1) kBlock cells away.
    for (int z = z0; z < z1; ++z)
      for (int y = 0; y < dims.y; ++y)
        for (int x = 0; x < dims.x; ++x) {
          GpuGridCell& c = grid.cells[index(x, y, z)];
          const std::uint16_t k = kb[(static_cast<size_t>(z / kBlock) * blockDims.y + y / kBlock) * blockDims.x + x / kBlock];
          if (c.count == 0 && k > 1) c.clearance = std::max(margin, static_cast<float>((k - 1) * kBlock) * cell);
        }
  });
}

}  // namespace raymarch::render
