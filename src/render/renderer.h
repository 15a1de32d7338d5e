// The renderer: one compute dispatch writes the frame into an RGBA32F image.
//
//   raymarch::render::Renderer renderer(context->info());
//   renderer.resize(1080, 1080);
//   renderer.uploadScene(scene, /*t=*/1.0);
//   renderer.render({scene.camera, scene.sky, scene.settings});
//   std::vector<float> rgba = renderer.readColor();  // bottom row first
//   double steps = renderer.lastStats().meanStepsPerPixel;  // what made the frame slow
//
// The same code serves the headless EGL path and the GLFW window.
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "gpu/program.h"
#include "gpu/timer.h"
#include "render/gpu_scene.h"
#include "render/scene_grid.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace raymarch::render {

struct FrameInput {
  scene::Camera camera;
  scene::Sky sky;
  RenderSettings settings;
};

// Work counted over one frame, as means over its pixels. A pixel's count is the sum over
// all its rays: with 2x2 AA its 4 camera rays (divide by 4 for a mean per camera ray).
struct FrameStats {
  double meanStepsPerPixel = 0.0;        // sphere-tracing steps of the camera rays
  double meanEvaluationsPerPixel = 0.0;  // scene-distance evaluations, all rays included
  double meanPrimitivesPerPixel = 0.0;   // primitive distance evaluations within them (what
                                         // the acceleration's guards save)
  // Pixels (a count, not a mean) whose camera ray's chain the driver cut short, their colour
  // wrong: llvmpipe ends every loop of an invocation after 65 535 loop iterations in all
  // (Mesa's LP_MAX_TGSI_LOOP_ITERATIONS), which a naive frame of about 1 000 primitives
  // reaches. GPU drivers have no such limit; 0 there.
  double cutPixels = 0.0;
  // Pixels (a count) that edge-adaptive AA gave the 2x2 grid: its refine list (0 where the
  // frame was not adaptive).
  double refinedPixels = 0.0;
};

// GPU milliseconds of the last render()'s passes, from timestamp queries (-1 without timer
// queries; 0 for a pass the frame did not run): the cone pre-pass, the image (one ray a pixel,
// or the naive 2x2 grid) and adaptive AA's refine list and refine pass.
struct PassTimes {
  double conePrePass = -1.0;
  double image = -1.0;
  double refine = -1.0;      // the refine list and the refine pass together
  double refineList = -1.0;  // of which the refine list's pass (pass 4, over the whole image)
  double camera = -1.0;      // of the image's, the camera pass's (Acceleration::cameraPass; 0 without)
  double shadow = -1.0;      // of the image's, the shadow pass's (RAYMARCH_SHADOW_PASS=on; 0 without)
};

// The accelerated renderer's cone pre-pass works on tiles of this many pixels a side (keep in
// sync with CONE_TILE in shaders/raymarch.comp.glsl).
inline constexpr int kConeTile = 8;
// The camera pass's record a pixel (CameraHit in shaders/raymarch.comp.glsl, 8 words).
inline constexpr long long kCameraHitBytes = 32;
// The shadow pass's record a pixel (ShadowHit in shaders/raymarch.comp.glsl, 4 words).
inline constexpr long long kShadowHitBytes = 16;
// Acceleration::cameraPass takes effect from this many primitives, or from this many pixels
// a frame (3840x2160), where it was measured to gain (RAYMARCH_CAMERA_PASS=on: at any size).
inline constexpr int kCameraPassMinPrimitives = 1000;
inline constexpr long long kCameraPassMinPixels = 3840LL * 2160;
// The cone pre-pass marches a tile at most this many steps: the t it reached is a safe start at
// any step, and tiles whose cone grazes a surface (the far floor, a silhouette) otherwise took up
// to the scene's maxSteps, the pass's slowest invocations. On an NVIDIA H100 (2026-12-24,
// bench/gpu_cone_steps.sh) 32 took the pass from 0.66 / 1.61 / 1.04 ms to 0.52 / 0.82 / 0.61 ms
// for the generated 100 / 1 000 / 10 000 and the frames 1% to 2% less; 16 gave the rays more steps.
inline constexpr int kConeMaxSteps = 32;
// A tile's start distance where its cone reaches the far limit untouched: its rays all miss.
inline constexpr float kConeAllMiss = 3.0e38f;
// Per tile, the most guarded subtrees the cone pre-pass culls for the tile's camera rays (keep
// in sync with CULL_CAPACITY in shaders/sdf.lib.glsl).
inline constexpr int kCullCapacity = 96;
inline constexpr int kTileSlotWords = kCullCapacity + 2;  // count, pre-pass evaluations, indices

// The parts of the accelerated renderer, each measurable on its own (`raymarch bench
// --parts`). The default is all of them; none() is the naive baseline.
struct Acceleration {
  bool guards = true;       // bounding-box guards, and a BVH over wide unions (at upload)
  bool coneStart = true;    // camera rays start at their tile's cone pre-pass distance
  // Camera rays skip the subtrees their tile's cone cannot meet. Opt-in: on an NVIDIA H100 it
  // cost 4% at 100 and 1 000 generated primitives and sparing no primitive evaluation there
  // beside the guards (2026-12-16, docs/performance.md), as in every earlier run.
  bool tileCulling = false;
  bool adaptiveAA = true;   // with AA in the shaded view, the 2x2 grid only at edges
  // Scenes of up to kCompiledWalkMaxPrimitives primitives: the tree compiled into the
  // shader's code (render::compiledWalkCode) instead of interpreted record by record, with
  // guards on the scene's own subtrees but no union hierarchy (at upload).
  bool compiledWalk = true;
  // Larger scenes whose root is a union of at least GridOptions::minMembers bounded members:
  // a uniform grid of those members (render::SceneGrid), each step walking only the members
  // near its cell; guards stay inside members, tile culling is off (nothing left to cull).
  // `grid`: above the compiled walk's limit, whatever the size (`render --grid`);
  // `gridLarge` (the default): above the compiled walk's limit where every member is a
  // primitive or a chain of primitives (SceneGrid::walked 0: the grid's kernel holds no
  // interpreter), else from kGridMinPrimitives primitives on.
  // NOTE: on an NVIDIA H200 with chains (2026-12-16, docs/performance.md) 100 generated
  // primitives took 12.1 ms with the grid against the tree walk's 30.5 ms; with members for
  // the interpreter the grid was 0.96x the tree walk's speed at 100 and 1.27x at 1 000
  // (H100), hence the larger size there.
  bool grid = false;
  bool gridLarge = true;
  // A soft-shadow ray ends once its penumbra estimate is down to the umbra's factor: every
  // later sample can only lower the estimate, and the light factor is max(estimate, umbra),
  // so the result is the same to the bit, in fewer steps. And a hit traces no shadow ray to
  // a light whose diffuse and specular shares there are both zero (the only terms the factor
  // scales), but in the Shadow view, which shows the factor.
  bool umbraExit = true;
  // Camera rays traced one a pixel (AA off, or adaptive AA's primary pass; the shaded view)
  // whose first hit reflects queue their reflection for a pass of its own, one reflection an
  // invocation: a SIMD group of camera rays no longer waits on its reflecting pixels' longer
  // chains. The same image (the same rays, in another dispatch). With the compiled walk and
  // the members' grid (the interpreter's tree walk keeps its reflections in place). It takes
  // effect where the driver's defaults allow (DriverDefaults: llvmpipe, not a GPU).
  bool bounceQueue = true;
  // Where camera rays are one a pixel in the shaded view, each invocation takes pixels from a
  // queue and starts the next pixel's chain as soon as one ends: a SIMD group no longer waits
  // at each pixel for its longest chain. The same image. With the compiled walk and the
  // members' grid, and where the driver's defaults allow, as the bounce queue.
  bool pixelQueue = true;
  // Where the scene's one unbounded member is a plane (a ground plane, render::GroundPlane;
  // with guards, any walk): a camera, reflection or shadow ray takes its sphere-tracing steps
  // in closed form, d_n = d0 (1 - s)^n, up to where it first comes near another member's box
  // (grown by the plane's distance there), or to the march's end where that comes first; a
  // hit clear of the boxes takes the plane's normal instead of six samples. The same steps
  // and hits in exact arithmetic (the image within rounding), with fewer evaluations.
  bool planeMarch = true;
  // With the plane march: a shadow ray ends, lit by the estimate it has, once no later sample
  // can lower that estimate (or be a hit): where the rest of the ray to the light keeps out of
  // the other members' boxes grown by the distance res t / k that a sample's estimate k h / t
  // needs to go below res (and by the box's GpuMember::slack), and the plane's distance stays
  // above it. The same factor to the bit (what the whole march would give), in fewer steps: a
  // shadow ray leaves a lit shape's box and ends, instead of stepping on to the light. A box
  // whose members' distances are estimates with no bound below (GpuMember::slack: a custom
  // function, the Mandelbulb) is never clear, so that their penumbrae far from them stay as
  // the march reads them.
  bool lightExit = true;
  // A camera ray's hit where the surface is within a share of its sample's footprint
  // (RenderSettings::hitFootprint, a quarter by default, of the angle between neighbouring
  // samples along its direction, times t: the 2x2 grid's samples where it traces one, the
  // pixels' where one ray a pixel; RAYMARCH_FOOTPRINT=SHARE overrides it) rather than only
  // within the scene's hitEpsilon t: a ray grazing a silhouette, or the floor far off, ends
  // where the pixel could no longer tell it from a hit, instead of stepping on for hundreds of
  // steps at sub-pixel distances. Not the same image: silhouettes grow by up to that share of
  // a sample, and a hit is shaded at the surface point nearest to it, up to that much off its
  // ray (within its own pixel). Guards give no bound below it. Reflections take a share of the image's smallest such angle (at its corners: a
  // reflection's cone leaves a flat or convex mirror at least as wide as the camera ray's);
  // shadow rays keep hitEpsilon.
  bool footprintHit = true;
  // With the compiled walk: a reflection from a convex member of the top-level union
  // (render::convexMembers) that leaves its surface outwards marches without that member,
  // which it cannot meet again: no steps spent creeping away from its own surface. Normals
  // and shadow rays see the whole scene. The same hits as the whole scene's march but where
  // that one ran out of steps leaving the surface, or met it again by rounding.
  // RAYMARCH_SOURCE_SKIP=off turns it off.
  bool sourceSkip = true;
  // Where camera rays are one a pixel (AA off, or adaptive AA's primary pass) and the pixel
  // queue is off: the camera rays' march in a pass of its own (pass 6), whose program holds
  // the march alone, then the image pass on from each ray's hit or miss (its record, in a
  // buffer of 32 bytes a pixel). The same chains from the same values: the same image. The
  // march's program holds fewer registers and no shared memory for the soft shadows' BVH, so
  // that an SM runs more of its work groups at once. It takes effect from
  // kCameraPassMinPrimitives primitives or kCameraPassMinPixels pixels (where it was measured
  // to gain); RAYMARCH_CAMERA_PASS=on takes it at any size, =off nowhere.
  bool cameraPass = true;
  static Acceleration none() {
    return {false, false, false, false, false, false, false, false, false, false, false, false, false, false, false};
  }
  static Acceleration withGrid() {
    Acceleration a;
    a.grid = true;
    return a;
  }
  bool any() const {
    return guards || coneStart || tileCulling || adaptiveAA || compiledWalk || grid || gridLarge || umbraExit ||
           bounceQueue || pixelQueue || planeMarch || lightExit || footprintHit || sourceSkip || cameraPass;
  }
};

// The scene size (primitives) from which the accelerated renderer uses the members' grid by
// default (Acceleration::gridLarge) where some member needs the interpreter; a grid without
// such members is the default above the compiled walk's limit (kCompiledWalkMaxPrimitives).
inline constexpr int kGridMinPrimitives = 1000;

// The scene size (primitives) from which prepareScene flattens the tree on several threads
// (FlattenOptions::threads).
inline constexpr int kParallelFlattenPrimitives = 10000;

// What an upload with `acceleration` builds on the CPU: the records, and the members' grid
// where it is used (compiled walks and small scenes have none). Its time is what a parameter
// edit costs before the upload (`raymarch bench` reports it as the rebuild).
struct PreparedScene {
  GpuScene gpu;
  SceneGrid grid;
  bool compiledWalk = false;
  GroundPlane groundPlane;  // with guards (the tree walk's from the members' flattening)
};
PreparedScene prepareScene(const scene::Scene& scene, double timeSeconds, const Acceleration& acceleration);
// The same into `out`, reusing its lists' memory (what the renderer does at every upload).
void prepareScene(const scene::Scene& scene, double timeSeconds, const Acceleration& acceleration, PreparedScene& out);

// Largest image side the renderer accepts (further capped by GL_MAX_TEXTURE_SIZE).
inline constexpr int kMaxImageSide = 8192;

// The parts whose default depends on the driver, each measured on both (a GPU, llvmpipe):
// the pass programs on a GPU, the bounce and pixel queues (Acceleration::bounceQueue and
// pixelQueue take effect) on llvmpipe. RAYMARCH_PASS_PROGRAMS, RAYMARCH_BOUNCE_QUEUE and
// RAYMARCH_PIXEL_QUEUE (on or off) override each default.
struct DriverDefaults {
  bool passPrograms = false;
  bool bounceQueue = true;
  bool pixelQueue = true;
  // The plane march's light exit also where the compiled walk reads its records from the
  // uniform block (Acceleration::lightExit stays the switch of all the others).
  bool lightExitWithBlock = true;
};
DriverDefaults driverDefaults(bool llvmpipe);

class Renderer {
 public:
  explicit Renderer(const gpu::ContextInfo& info);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // (Re)allocates the output images. Throws std::invalid_argument for a size out of range.
  void resize(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }

  // Accelerated (the default): bounding-box guards skip subtrees far from the point
  // (render::kOpGuard); a cone pre-pass gives the camera rays of each kConeTile-pixel tile a
  // safe distance to start at and drops, for those rays, the subtrees under unions whose boxes
  // they cannot meet (per-tile culling); and with AA in the shaded view the 2x2 grid is traced only
  // where a pixel's centre ray differs from a neighbour's (object, depth, normal or colour).
  // Naive: every record at every step, every ray from the camera and the grid at every
  // pixel, the baseline. Guards take effect at the next uploadScene.
  void setAccelerated(bool accelerated) { acceleration_ = accelerated ? Acceleration{} : Acceleration::none(); }
  bool accelerated() const { return acceleration_.any(); }
  // Parts of it alone (tile culling needs guards: without them there is nothing to cull).
  void setAcceleration(const Acceleration& acceleration) { acceleration_ = acceleration; }
  const Acceleration& acceleration() const { return acceleration_; }
  // Whether the last uploadScene compiled the scene's tree into its walk (compiledWalk on and
  // the scene small enough).
  bool walkCompiled() const { return compiledWalk_; }
  // Whether the compiled walk reads its records from a uniform block (SDF_WALK_RECORDS).
  bool walkRecordsUniform() const { return walkRecordBytes_ > 0; }
  // Whether this scene's frames take the plane march's light exit (where it has a ground plane
  // and Acceleration::lightExit): not with the walk's records in the uniform block where the
  // driver's default has it so (DriverDefaults::lightExitWithBlock).
  bool lightExitTaken() const { return acceleration_.lightExit && !lightExitOff_ && (walkRecordBytes_ == 0 || lightExitWithBlock_); }
  // The members' grid of the last uploadScene (not usable() where none was built).
  const SceneGrid& grid() const { return prepared_.grid; }
  // The ground plane of the last uploadScene (not found where it has none the plane march
  // can take, or the upload had no guards).
  const GroundPlane& groundPlane() const { return prepared_.groundPlane; }
  // At most `rays` reflections in the bounce queue (Acceleration::bounceQueue) from the next
  // render on, the others traced in place, as when a frame fills the queue (its capacity is
  // the image's pixels, within the driver's storage block size). For tests of that path;
  // resize() resets it.
  void limitBounceQueue(unsigned rays) { bounceLimit_ = std::min(rays, bounceCapacity_); }
  // The indirectly dispatched passes (the refine list, the bounce queue) in rows of at most
  // `groups` work groups from the next render on, as when they need more than the driver's
  // maximum count in x (65 535 on llvmpipe: 524 280 refine pixels). For tests of that path;
  // resize() resets it.
  void limitGroupsX(unsigned groups) { groupsXLimit_ = std::clamp(groups, 1u, groupsXLimit_); }
  // The refine pass takes the pixel queue from the next render on, on llvmpipe too, as on a
  // GPU (on llvmpipe it does not: a refine pixel's four samples in one invocation come near
  // its loop limit). For tests of the GPU's path at sizes where the limit is not reached;
  // resize() resets it.
  void queueTheRefinePass() { queueRefine_ = true; }
  // Each pass of the frame (the cone pre-pass, the image, the bounce queue's, the refine list's
  // and the refine pass) from a program of its own, the shader with the others' branches
  // folded away (PASS_ONLY), from the next uploadScene on, so that each pass's register count is
  // its own and not the largest; up to seven compiles a scene instead of one (the camera
  // pass's too; eight with the shadow pass's). The same image.
  // On by default on a GPU, off on llvmpipe (RAYMARCH_PASS_PROGRAMS=on or off overrides).
  void usePassPrograms(bool on) { passProgramsOn_ = on; }
  bool passPrograms() const { return passProgramsOn_; }
  // Whether Acceleration::bounceQueue and pixelQueue take effect on this driver: by default on
  // llvmpipe only, where they gain (RAYMARCH_BOUNCE_QUEUE and RAYMARCH_PIXEL_QUEUE override).
  bool bounceQueueAvailable() const { return !bounceQueueOff_; }
  bool pixelQueueAvailable() const { return !pixelQueueOff_; }
  bool lightExitWithBlock() const { return lightExitWithBlock_; }  // DriverDefaults::lightExitWithBlock
  // The camera pass (Acceleration::cameraPass) at any scene and image size, not only from
  // kCameraPassMinPrimitives or kCameraPassMinPixels (as RAYMARCH_CAMERA_PASS=on; for tests).
  void takeTheCameraPassAtAnySize(bool on) { cameraPassAlways_ = on || cameraPassAlwaysByEnv_; }
  // Whether the last render() marched its camera rays in the camera pass
  // (Acceleration::cameraPass, where it applies).
  bool lastFrameCameraPass() const { return lastCameraPass_; }
  // The shadow pass (a probe, off by default; RAYMARCH_SHADOW_PASS=on): where the camera pass
  // runs in a scene with lights, a pass after it traces each camera hit's normal and first
  // light's shadow ray (pass 7), and the image pass goes on from them. The same image. From
  // the next uploadScene on (its code is in the programs of that renderer alone).
  void useTheShadowPass(bool on) { shadowPassOn_ = on || shadowPassByEnv_; }
  bool lastFrameShadowPass() const { return lastShadowPass_; }
  // The pass programs the last uploadScene's frames have used so far (0 without them).
  int passProgramsUsed() const {
    return static_cast<int>(std::count_if(std::begin(passPrograms_), std::end(passPrograms_), [](auto* p) { return p != nullptr; }));
  }

  // Flattens the scene at time t into the storage buffers. Compiles the shader only when
  // the scene's generated GLSL (its displacement expressions, the opcodes its records use,
  // a compiled walk) is one the renderer has not compiled yet (it keeps the last few
  // programs, so that naive and accelerated frames alternate without compiles).
  void uploadScene(const scene::Scene& scene, double timeSeconds);

  // Renders one frame, in frame.settings.view; the GPU time is measured with a timer query.
  void render(const FrameInput& frame);
  // Renders only the pixels of `region` (x, y from the bottom left, width, height) of the
  // image: a still renders in bands, with progress between them.
  void render(const FrameInput& frame, glm::ivec4 region);
  // The counts of the last render() (zeros before the first); waits for the GPU. They do
  // not depend on the view (every view traces the rays of the shaded picture), except that
  // with AA in accelerated mode the shaded view is edge-adaptive and the debug views trace
  // the full 2x2 grid.
  FrameStats lastStats() const;
  // GPU milliseconds of the last render() from the timer query (-1 without timer queries);
  // waits for the GPU. NOTE: llvmpipe runs compute inside glDispatchCompute and its
  // timer query reads about 0 for it; use finishMs() there.
  double lastGpuMs() const;
  // The last render()'s time by pass (see PassTimes); waits for the GPU.
  PassTimes lastPassTimes() const;
  // Waits for the GPU (glFinish) and returns wall milliseconds since the last render()
  // began: the frame time as the CPU sees it, valid on every driver.
  double finishMs() const;
  // With RAYMARCH_RESIDENCY=on (a probe; NVIDIA's GL_NV_shader_thread_group): per pass (0
  // image, 1 primary, 2 refine, 3 cone pre-pass, 4 refine list, 5 bounce queue, 6 camera), per SM that
  // ran some of its work groups, the most that ran on it at once, since the last call, which
  // starts the count again. Empty lists without the probe or the extension.
  std::vector<std::vector<int>> residency();
  // With the probe, on the members' grid (GRID_SIMD_COUNTS in sdf.lib.glsl), what the last
  // residency() call read beside the residency, summed over the frames it counted: the grid's
  // evaluations (each invocation's), the SIMD groups' evaluations whose active invocations all
  // looked up one cell, the list loop's turns (each invocation's), those in the members' BVH;
  // the SIMD groups' evaluations, their active invocations (lanes / groups: the mean active),
  // the groups' turns of the loop. All 0 without.
  const std::array<double, 7>& gridSimd() const { return gridSimd_; }

  unsigned colorTexture() const { return colorTexture_; }
  // RGBA32F, gamma-encoded, rows bottom to top.
  std::vector<float> readColor() const;
  // Per pixel: xyz the world normal of the first hit, w its ray distance (-1 for a miss).
  std::vector<float> readSurface() const;
  // One pixel of the surface image (x from the left, y from the bottom): picking.
  glm::vec4 surfaceAt(int x, int y) const;
  // Edge-adaptive AA's primary sample of each pixel, as the refine list compares it, decoded
  // from its texel (shaders/raymarch.comp.glsl's packPrimary): the last accelerated render
  // with AA's; rows bottom to top.
  struct PrimarySample {
    float t = -1.0f;     // the ray distance (-1: a miss), as the surface image's
    float id = 0.0f;     // the object id + 1 (0: a miss), negative where the pattern is minified
    glm::vec3 normal{};  // octahedral, two snorm16
    glm::vec3 color{};   // the colour compared (gamma-encoded or demodulated), RGB9E5
  };
  std::vector<PrimarySample> readPrimary() const;
  // The last accelerated render's cone start distances: one per kConeTile-pixel tile of the
  // image, rows bottom to top, ceil(width / kConeTile) a row (kConeAllMiss: every ray
  // misses); tiles outside the last render's region keep older values.
  std::vector<float> readConeStart() const;
  // The last accelerated render's culled lists: per tile (as readConeStart), the record
  // indices of the guards (kGuardCullable) whose subtrees its camera rays skipped.
  std::vector<std::vector<unsigned>> readTileCulls() const;
  // Fills both output images with `value` (tests poison them to prove every pixel is written).
  void fillOutputs(float value);

  glm::ivec2 workGroupSize() const { return workGroup_; }

 private:
  std::vector<float> readTexture(unsigned texture) const;

  // The program for `defines`, the scene's code and walk (empty: the shipped one), from the
  // cache or compiled.
  gpu::Program& programFor(const std::string& defines, const std::string& sceneCode, const std::string& walkCode);
  // The program that runs pass `pass` (uPass in the shader): program_, or with pass programs
  // that pass's, compiled at its first use.
  gpu::Program& passProgram(int pass);

  gpu::ContextInfo info_;
  struct CachedProgram {
    std::string key;  // defines, scene code and walk code
    std::unique_ptr<gpu::Program> program;
  };
  std::vector<CachedProgram> programs_;  // most recently used last
  gpu::Program* program_ = nullptr;  // in programs_
  std::unique_ptr<gpu::Program> refineViewProgram_;  // DebugView::Refine's pass, made at its first frame
  // The last uploadScene's program parts, and its pass programs where it took them.
  std::string programDefines_, programScene_, programWalk_;
  gpu::Program* passPrograms_[8] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
  bool scenePassPrograms_ = false;
  bool passProgramsOn_ = false;  // on a GPU, RAYMARCH_PASS_PROGRAMS, usePassPrograms
  bool compiledWalk_ = false;
  // The compiled walk's records bound as a uniform block too (SDF_WALK_RECORDS): their bytes,
  // 0 where the program reads them from the storage buffer.
  long walkRecordBytes_ = 0;
  long walkRecordsMax_ = 0;  // the most bytes that may (the constructor's switches)
  PreparedScene prepared_;  // the last upload's records and grid, kept for their memory
  unsigned gridBuffers_[5] = {0, 0, 0, 0, 0};  // cells, entries, BVH nodes, BVH members, balls
  glm::ivec2 workGroup_{8, 4};
  int width_ = 0;
  int height_ = 0;
  unsigned colorTexture_ = 0;
  unsigned surfaceTexture_ = 0;
  unsigned primaryTexture_ = 0;  // adaptive AA: the primary sample (RGBA32UI, readPrimary)
  unsigned coneTexture_ = 0;     // the cone pre-pass's start distance per tile (R32F)
  unsigned cullBuffer_ = 0;      // per tile: culled guards, pre-pass evaluations (kTileSlotWords)
  unsigned refineBuffer_ = 0;    // edge-adaptive AA's refine list (RefineList in the shader)
  unsigned bounceBuffer_ = 0;    // the bounce queue (BounceQueue in the shader)
  unsigned bounceCapacity_ = 0;  // its rays
  unsigned bounceLimit_ = 0;     // the rays a frame may queue (limitBounceQueue)
  unsigned groupsXLimit_ = 1;    // the indirect passes' work groups in a row (limitGroupsX)
  bool queueRefine_ = false;     // queueTheRefinePass
  unsigned pixelQueueBuffer_ = 0;  // the pixel queue's count (PixelQueue in the shader)
  unsigned statsBuffer_ = 0;       // the last frame's counters and refine count, for lastStats()
  bool statsDirect_ = false;       // RAYMARCH_STATS_COPY=off: lastStats() reads the buffers themselves
  bool umbraExitOff_ = false;    // RAYMARCH_UMBRA_EXIT=off, read at construction
  bool bounceQueueOff_ = false;  // on a GPU, RAYMARCH_BOUNCE_QUEUE
  bool pixelQueueOff_ = false;   // on a GPU, RAYMARCH_PIXEL_QUEUE
  bool planeMarchOff_ = false;   // RAYMARCH_PLANE_MARCH=off
  bool lightExitOff_ = false;    // RAYMARCH_LIGHT_EXIT=off
  bool lightExitWithBlock_ = true;  // DriverDefaults::lightExitWithBlock
  float footprintShare_ = -1.0f;   // RAYMARCH_FOOTPRINT=SHARE (-1: the settings' hitFootprint)
  bool footprintBounces_ = true;   // reflections' too; RAYMARCH_FOOTPRINT_BOUNCES=off: not
  bool sourceSkipOff_ = false;     // RAYMARCH_SOURCE_SKIP=off
  bool cameraPassOff_ = false;     // RAYMARCH_CAMERA_PASS=off
  bool cameraPassAlways_ = false;  // RAYMARCH_CAMERA_PASS=on, or takeTheCameraPassAtAnySize
  bool cameraPassAlwaysByEnv_ = false;  // RAYMARCH_CAMERA_PASS=on
  int primitiveCount_ = 0;         // the last upload's primitive records
  bool lastCameraPass_ = false;    // lastFrameCameraPass
  bool shadowPassOn_ = false;      // useTheShadowPass, RAYMARCH_SHADOW_PASS=on
  bool shadowPassByEnv_ = false;   // RAYMARCH_SHADOW_PASS=on
  bool sceneShadowPass_ = false;   // shadowPassOn_ at the last uploadScene (SDF_SHADOW_PASS)
  bool lastShadowPass_ = false;    // lastFrameShadowPass
  unsigned shadowHitBuffer_ = 0;   // the shadow pass's records (ShadowHits in the shader)
  long long shadowHitBytes_ = 0;   // their buffer's size
  unsigned cameraHitBuffer_ = 0;   // the camera pass's records (CameraHits in the shader)
  long long cameraHitBytes_ = 0;   // their buffer's size
  bool residencyOn_ = false;     // RAYMARCH_RESIDENCY=on
  unsigned residencyBuffer_ = 0;  // the probe's counts (Residency in the shader)
  unsigned residencyReadBuffer_ = 0;  // their copy, which residency() reads
  static constexpr int kResidencyPasses = 8, kResidencySms = 1024;
  static constexpr int kResidencySimdWords = 14;  // gridSimd_'s 7 counts as 64-bit pairs
  static constexpr int kResidencyWords = kResidencyPasses * 2 * kResidencySms + kResidencySimdWords;
  std::array<double, 7> gridSimd_{};
  bool llvmpipe_ = false;        // the pixel queue's cap (its loop limit)
  unsigned buffers_[5] = {0, 0, 0, 0, 0};  // nodes, materials, lights, frame counters, variables
  std::string defines_;
  Acceleration acceleration_;
  int statsPixels_ = 0;                  // pixels of the frame the counters belong to
  bool statsAdaptive_ = false;           // whether that frame filled the refine list
  int nodeCount_ = 0;
  int lightCount_ = 0;
  std::unique_ptr<gpu::GpuTimer> timer_;
  std::unique_ptr<gpu::GpuTimestamps> passMarks_;  // kPassMarks: begin, cone, image, refine
  bool timed_ = false;
  double renderStartSeconds_ = 0.0;
};

// Picks the compute work-group size from the driver's limits: 8x4 (one NVIDIA warp; the
// fastest measured), else 4x4 or 2x2, whichever first fits GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS
// and _SIZE and whose width is a multiple of `rowLanes`; RAYMARCH_WORK_GROUP=WxH overrides it
// for measurements where it fits the same. `rowLanes` is kLlvmpipeRowLanes on llvmpipe.
glm::ivec2 chooseWorkGroupSize(const gpu::ComputeLimits& limits, int rowLanes = 1);

// llvmpipe's groups must be this many invocations wide (its SIMD width of 32-bit lanes with
// AVX2): with narrower rows (4x8, 4x4, 6x4, 12x4) the naive reference scene came out wrong on
// Mesa's llvmpipe (LLVM 15; the sky black but for streaks), with the step vote on
// (RAYMARCH_STEP_VOTE=off gave the right image), and the adaptive AA test's images too.
inline constexpr int kLlvmpipeRowLanes = 8;

}  // namespace raymarch::render
