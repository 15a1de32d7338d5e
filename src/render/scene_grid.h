// A uniform grid over the members of the scene's top-level union, for scenes too large for a
// walk of the whole tree at every step (render::Acceleration::grid).
//
//   const raymarch::render::GpuScene gpu = raymarch::render::flattenScene(scene, t);
//   const raymarch::render::SceneGrid grid = raymarch::render::buildSceneGrid(gpu);
//   if (grid.usable()) ...  // upload grid.cells and grid.entries beside gpu.nodes
//
// The root union, with the plain unions under it (in the world frame, no domain between),
// is the min of its members: the largest subtrees that reach the root through unions alone,
// each a range of the flattened records that the interpreter walks on its own. Each cell of
// the grid lists the members whose boxes (sdf::Bounds) come within `margin` of it, nearest to
// the cell first (GridOptions::sortedLists). At a point
// p of a cell the scene's distance is then the min of the listed members' distances and of
// a bound for all the others: their boxes lie farther than margin outside the cell, so they
// are at least exit(p) + margin away (exit: p's distance to the cell's nearest face), which
// never lets a step shrink below margin. Empty cells far from every box get a larger
// clearance (from the chessboard distance to the nearest block of 4^3 cells a box touches). Unbounded
// members (a floor plane) are evaluated everywhere. Outside the grid's box (the members'
// boxes grown by margin) the bound is the distance to that box plus margin. A camera,
// reflection or hard shadow ray, which needs a safe step along its own direction only (a
// soft shadow ray's penumbra reads the distance in every direction), takes the larger
// bound along it: to the cell's face it leaves by plus the cell's clearance (every point of
// the way is in the cell, and each unlisted member is that far from the face's points), or
// outside the grid to where it enters the grid's box plus margin (on to the far limit where
// it misses the box): often far longer where the point is near a face it does not cross.
//
// The result is the naive distance wherever that is below the bound, and a lower bound of it
// elsewhere: sphere tracing takes the same hits, and the shader marks a bound (no surface
// there) so that hit tests and soft shadows never read one as a surface. Soft-shadow rays,
// whose penumbra needs the distance exact up to t/k, go through a BVH of the members' boxes
// where the cell's bound falls short of that.
//
// A member that is a chain of primitives (the first primitive, then each further one followed
// by its binary operator: a smooth cluster, whose unions and smooth unions combine each one in
// one step, GpuNode::extra; or a box minus a sphere) is flagged as one (kGridEntryHead): the
// shader's list loop then takes its primitives one by one itself, as the interpreter would
// (the same operations in the same order), so that a SIMD group whose invocations sit in
// different cells runs one loop body a primitive instead of the interpreter's loop inside the
// list's.
//
// A chain of one reach (a smooth union's children: every operator a smooth union of one k, or
// every one a union) of at most kGridChainMaskBits primitives is walked nearest first
// (kGridEntryMasked): the shader reads the balls of its primitives (gridBall), evaluates the
// nearest first, and where every primitive before it lies k beyond that value by its ball, the
// fold is that value there and the walk goes on from it; else from the chain's start. Where
// even the nearest ball lies no nearer than the nearest member so far, the chain is left out.
// Both are exact: the chain's value where the walk takes it is the fold of all of it, in its
// order. The reasons, from the fold v_j = smin(v_{j-1}, d_j, k) (min for k = 0), which equals
// v_{j-1} wherever d_j >= v_{j-1} + k, and lies below the least d_i so far by less than k
// (where it is e below, a step lowers it by at most (k - e)^2 / 4k more, which stays below
// k - e), with d_i >= |p - c_i| - w_i + k (w_i the ball's radius with its reach; the chain's
// first primitive, which has none of its own, gets k added here):
// - the fold exceeds min_i (|p - c_i| - w_i), so where that reaches the nearest so far the
//   chain cannot lower it;
// - where the primitives before the nearest one n have |p - c_i| - w_i >= d_n + k, their fold
//   lies more than k above d_n, so v_n = d_n.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "render/gpu_scene.h"

namespace raymarch::render {

// The flag of an entry's y (SceneGrid::entries, bvhMembers; GRID_ENTRY_HEAD in
// shaders/sdf.lib.glsl): the member [x, y & ~kGridEntryHead) is a chain (see above).
constexpr std::uint32_t kGridEntryHead = 1u << 31;
// With kGridEntryHead, the flag of a chain walked nearest first (see above; GRID_ENTRY_MASKED):
// x its first record (its guard, if it has one), y's low kGridChainMaskBits bits the mask of
// its primitives to walk, bit m the chain's m-th primitive (the first, or 2m - 1 records
// after it: each further one follows its operator), all of them in the lists built here.
constexpr std::uint32_t kGridEntryMasked = 1u << 30;
constexpr std::uint32_t kGridChainMaskBits = 30;

// One record range [begin, end) of GpuScene::nodes: a member the interpreter walks alone.
struct RecordRange {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
};

// The members of the top-level union (see above), in record order. A root that is not a
// union gives one member, the whole scene.
std::vector<RecordRange> topLevelMembers(const GpuScene& gpu);

// std430 record of one cell (keep in sync with GridCell in shaders/sdf.lib.glsl).
struct GpuGridCell {
  std::uint32_t offset = 0;  // first entry in SceneGrid::entries
  std::uint32_t count = 0;   // listed members
  float clearance = 0.0f;    // every unlisted member is at least exit(p) + clearance away
  std::uint32_t unused = 0;
};
static_assert(sizeof(GpuGridCell) == 16);

// std430 node of the members' BVH (keep in sync with GridBvhNode in shaders/sdf.lib.glsl):
// the box of its members; lo.w holds the bits of the first member (a leaf) or of the right
// child (an inner node, whose left child follows it), hi.w the bits of the leaf's member count
// (0: inner).
struct GpuGridBvhNode {
  glm::vec4 lo{0.0f};
  glm::vec4 hi{0.0f};
};
static_assert(sizeof(GpuGridBvhNode) == 32);

struct GridOptions {
  // Target cells per bounded member, and the margin as a share of a cell's side; both
  // measured on an NVIDIA H200 (docs/performance.md). RAYMARCH_GRID_CELLS and
  // RAYMARCH_GRID_MARGIN override them in the renderer, for such measurements.
  float cellsPerMember = 8.0f;
  float marginShare = 0.5f;
  // Fewer bounded members than this: no grid (the tree walk with guards serves better).
  std::size_t minMembers = 8;
  int maxCellsPerAxis = 512;
  std::size_t maxCells = std::size_t{1} << 22;
  // Chains of primitives flagged (see above); false: every member of more than one
  // record is the interpreter's (RAYMARCH_GRID_CHAINS=off, for A/B measurements).
  bool chains = true;
  // The chains of one reach walked nearest first (see above; RAYMARCH_GRID_NEAREST_FIRST=on).
  // NOTE: off by default: on an NVIDIA H100 (2026-12-25) the generated 100, 10 000 and 100 000
  // primitives took 10% to 12% longer with it, in 35% fewer primitive evaluations.
  bool nearestFirst = false;
  // Each cell's list in the order of its members' box distances from the cell, nearest first
  // (ties in record order), so that the nearest value so far falls sooner and more members
  // after it are left out by their balls and guards, the list's order the same for every
  // invocation of a SIMD group in the cell (RAYMARCH_GRID_SORT=off: in record order). The same
  // values: a member is left out only where it cannot lower the nearest so far.
  // NOTE: on an NVIDIA H100 (2026-12-25) the generated 100, 1 000, 10 000 and 100 000
  // primitives took 5.8%, 4.5%, 4.5% and 4.3% less time (8% fewer primitive evaluations); the
  // 100 000-primitive rebuild 27-28 -> 32-34 ms on that machine's 16 threads.
  // NOTE: tried and taken out (2026-12-25, docs/performance.md): each sorted entry's bound,
  // ending the list where it reached the nearest value so far, and a chain's exit, a ball
  // around its primitives still to come; both the same image in fewer turns of the loop, and
  // on an NVIDIA H200 0.6% to 1.8% and 7% to 11% slower at 1 000 to 100 000 primitives.
  bool sortedLists = true;
  // False: no grid (not usable()) where some member needs the interpreter (SceneGrid::walked),
  // found before the cells are built.
  bool walkedMembers = true;
  // Threads for the build's passes (0: the machine's, at most 8; each pass takes fewer where
  // it has little work): the same grid on any count.
  int threads = 0;
};

// Where the member's records are a chain (see above): the number of its primitives (>= 2),
// the first just after the member's guard (if it has one), each further one two records after
// the last (its operator between). Else 0. `otherOperators`: whether some operator of the chain
// is not a union or smooth union that combines its operand in one step.
std::uint32_t chainLength(const GpuScene& gpu, RecordRange member, bool* otherOperators = nullptr);

// An allocator that leaves new elements uninitialised (resize() of a list that is written
// in full right after: at 100 000 members it saves zeroing 20 MB of a 50 ms rebuild).
template <typename T>
struct UninitialisedAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

struct SceneGrid {
  glm::vec3 origin{0.0f};  // the grid box's low corner
  float cellSize = 0.0f;
  glm::ivec3 dims{0};
  float margin = 0.0f;
  std::size_t members = 0;  // bounded members in the grid
  std::size_t chains = 0;   // of them, listed as chains (GridOptions::chains)
  // Of those, chains with other operators than one-step unions: with none, the shader leaves
  // their code out (SDF_GRID_CHAIN_OPERATORS).
  std::size_t chainOperators = 0;
  // Of those, chains of unions and smooth unions alone, of at most kGridChainMaskBits
  // primitives (GridOptions::nearestFirst): with none, the shader leaves the nearest-first
  // walk out (SDF_GRID_NO_MASKED). A count from the tree's structure alone, whatever the
  // reaches, so that no parameter edit changes the program. `nearestChains` of them have one
  // reach, and are walked nearest first.
  std::size_t maskableChains = 0;
  std::size_t nearestChains = 0;
  // Members the interpreter walks (ranges of more than one record that are not chains,
  // unbounded ones too): with none, the shader leaves the interpreter out (SDF_GRID_NO_WALK).
  std::size_t walked = 0;
  // Record ranges: the unbounded members first (globals of them), then each cell's list
  // (a chain's flagged: kGridEntryHead).
  std::vector<glm::uvec2, UninitialisedAllocator<glm::uvec2>> entries;
  std::uint32_t globals = 0;
  std::vector<GpuGridCell> cells;  // x fastest, then y, then z
  // A BVH over the bounded members (in Morton order of their centres, each node halving its
  // range, leaves of up to 4), for soft-shadow rays:
  // the penumbra estimate min(k h / t) needs h exact up to t/k, farther than the cell's bound
  // reaches, so there the shader finds every member within t/k of the point through it.
  std::vector<GpuGridBvhNode> bvh;
  std::vector<glm::uvec2> bvhMembers;  // record ranges as in a cell's list, in leaf order
  // Per record of the scene (GpuScene::nodes): a primitive's ball in world space (gridBall),
  // which the shader tests before it reads the record.
  std::vector<glm::vec4, UninitialisedAllocator<glm::vec4>> balls;
  bool usable() const { return cellSize > 0.0f; }  // cells may be dropped after upload
};

// Where a primitive record of the grid lies in world space, for the shader's test of whether
// it can lower the nearest value so far before it reads the record: xyz the centre of its
// operand ball (GpuNode::extra: z the radius in object space, x the distance scale), w that
// ball's world radius z x plus the record's reach y. The record's distance at p is then at
// least |p - xyz| - w + y, so that the shader leaves it out where |p - xyz| - w reaches its
// ceiling (the nearest so far, or a chain's value: the object-space test in world terms). w
// is kGridNoBall (never left out) for a record without a ball (a custom primitive, an
// operator), or whose frame is not a rotation with the scale x (the test would not hold).
inline constexpr float kGridNoBall = 3.0e38f;
glm::vec4 gridBall(const GpuNode& record);

// The grid of gpu's top-level members; not usable() where the scene has fewer than
// options.minMembers bounded members (then the tree walk with guards serves better).
SceneGrid buildSceneGrid(const GpuScene& gpu, const GridOptions& options = {});
// The same into `out`, whose lists keep their memory (as flattenScene's second form).
void buildSceneGrid(const GpuScene& gpu, const GridOptions& options, SceneGrid& out);

}  // namespace raymarch::render
