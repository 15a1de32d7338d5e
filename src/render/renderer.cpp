#include "render/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <utility>
#include <stdexcept>
#include <string>

#include "gpu/embedded_shaders.h"
#include "gpu/gl_check.h"
#include "render/camera.h"
#include "render/gpu_scene.h"
#include "render/walk_code.h"

namespace raymarch::render {
namespace {

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr const char* kShaderName = "raymarch.comp.glsl";
constexpr GLuint kBufferCount = 5;
constexpr GLuint kCountersBuffer = 3;
constexpr GLuint kVariablesBuffer = 4;  // bound at 6, as in scene.lib.glsl
// RefineList (raymarch.comp.glsl): the count and the refine pass's three group counts.
constexpr GLsizeiptr kRefineHeaderWords = 4;
constexpr long long kBounceRayBytes = 64;  // BounceRay (std430: 52 bytes, aligned to 16)
// Four 64-bit (low, high) pairs: camera-ray steps, scene evaluations, primitive evaluations,
// pixels cut short.
constexpr int kCounterWords = 8;
constexpr int kPassMarks = 7;  // Renderer::passMarks_

// Whether the environment variable `name` (a measurement switch, RAYMARCH_...) is `value`.
bool envIs(const char* name, const char* value) {
  const char* text = std::getenv(name);
  return text && std::string(text) == value;
}

template <typename T, typename Allocator>
void uploadBuffer(unsigned buffer, const std::vector<T, Allocator>& records) {
  // NOTE: a zero-sized storage buffer cannot be bound, so an empty list uploads one record.
  const std::vector<T, Allocator> one(1);
  const std::vector<T, Allocator>& data = records.empty() ? one : records;
  GL_CHECK(glNamedBufferData(buffer, static_cast<GLsizeiptr>(data.size() * sizeof(T)), data.data(),
                             GL_DYNAMIC_DRAW));
}

}  // namespace

// 8x4 (one NVIDIA warp), or RAYMARCH_WORK_GROUP=WxH (for measurements) where the device
// takes it, it holds a multiple of 4 invocations (the refine pass's four a pixel) and its rows
// a multiple of rowLanes (kLlvmpipeRowLanes on llvmpipe).
// NOTE: measured on an NVIDIA H100 (2026-12-16, docs/performance.md): against 8x8, 8x4 took
// the 10 000-primitive frame from 257.0 to 185.0 ms, 1 000 from 145.9 to 141.3 ms and the
// reference frame from 5.36 to 4.97 ms; 4x8 about the same as 8x4, 16x8, 16x16 and 32x2
// slower. llvmpipe shows no difference beyond its noise.
glm::ivec2 chooseWorkGroupSize(const gpu::ComputeLimits& limits, int rowLanes) {
  auto fits = [&](int w, int h) {
    return w >= 1 && h >= 1 && w * h % 4 == 0 && w % rowLanes == 0 && w * h <= limits.maxWorkGroupInvocations &&
           w <= limits.maxWorkGroupSize[0] && h <= limits.maxWorkGroupSize[1];
  };
  if (const char* text = std::getenv("RAYMARCH_WORK_GROUP")) {
    int w = 0, h = 0;
    if (std::sscanf(text, "%dx%d", &w, &h) == 2 && fits(w, h)) return {w, h};
  }
  for (const glm::ivec2 size : {glm::ivec2(8, 4), glm::ivec2(4, 4), glm::ivec2(2, 2)})
    if (fits(size.x, size.y)) return size;
  return {2, 2};
}

DriverDefaults driverDefaults(bool llvmpipe) {
  // A default that holds on one driver and its switch either way (on or off).
  auto part = [](const char* name, bool byDefault) {
    return byDefault ? !envIs(name, "off") : envIs(name, "on");
  };
  DriverDefaults d;
  // Pass programs where the driver allocates a program's registers for its largest pass: on a
  // GPU the reference scene's frame took 5.4 ms with them and 8.5 ms without, the generated
  // scenes' 2.2x to 2.5x less (H200, 2026-12-24). Off on llvmpipe, where each compile takes
  // seconds: the README's still took 4.5 s with them and 1.2 s without, though the frames after
  // the first are about a fifth faster with them (RAYMARCH_PASS_PROGRAMS=on, for the viewer on
  // a CPU).
  d.passPrograms = part("RAYMARCH_PASS_PROGRAMS", !llvmpipe);
  // The queues on llvmpipe only, where they were measured to gain (the pixel queue 156 -> 119
  // ms at 10 000 primitives). On a GPU each cost time (H200, 2026-12-24, with the pass
  // programs): the reference scene's frame took 3.6 ms with the pixel queue off and 5.4 ms with
  // it, the generated scenes' a fifth less; the bounce queue off alone 4% to 8% less.
  d.bounceQueue = part("RAYMARCH_BOUNCE_QUEUE", llvmpipe);
  d.pixelQueue = part("RAYMARCH_PIXEL_QUEUE", llvmpipe);
  // The light exit trades scene evaluations for tests of the plane's boxes along each shadow
  // ray (each retry ending the SIMD group's run of steps). Where the walk's records come from
  // the uniform block an evaluation is cheap, and on a GPU the exit cost more than it saved:
  // on an H100 (2026-12-25, bench/gpu_light_exit_block.sh) the reference frame took 0.99 ms
  // without it and 1.10 with it (3840x2160: 2.60 against 2.86), 11% more evaluations for 11%
  // less time. Kept on llvmpipe, where it was measured to gain, and wherever the records are in
  // the storage buffer; RAYMARCH_LIGHT_EXIT=on takes it everywhere (=off: nowhere).
  d.lightExitWithBlock = part("RAYMARCH_LIGHT_EXIT", llvmpipe);
  return d;
}

Renderer::Renderer(const gpu::ContextInfo& info) : info_(info) {
  workGroup_ = chooseWorkGroupSize(info.limits, info.renderer.find("llvmpipe") != std::string::npos ? kLlvmpipeRowLanes : 1);
  std::string defines = "#define LOCAL_SIZE_X " + std::to_string(workGroup_.x) +
                        "\n#define LOCAL_SIZE_Y " + std::to_string(workGroup_.y) + "\n";
  // The interpreter's stack (sdf.lib.glsl) in shared memory (8 bytes an entry and
  // invocation, 4 KiB for an 8x4 group), or with RAYMARCH_SCENE_STACK=local a local array per
  // invocation. NOTE: measured on an H200 (2026-12-16, bench/gpu_ab.sh): NVIDIA puts the local
  // array in local memory, 174 vec4 an invocation for the four copies of the walk, and the
  // naive reference frame took 579 ms with it against 104 ms in shared memory.
  const bool local = envIs("RAYMARCH_SCENE_STACK", "local");
  if (!local)
    defines += "#define SDF_SHARED_STACK " + std::to_string(workGroup_.x * workGroup_.y) + "\n";
  // RAYMARCH_ADD_ZEROS=on: each work group adds its counters to the frame's even where they are
  // zero (an A/B measurement of addGroupToFrame's skip; the same counts).
  if (envIs("RAYMARCH_ADD_ZEROS", "on")) defines += "#define SDF_ADD_ZEROS\n";
  // RAYMARCH_STEP_VOTE=off: radiance's steps one a turn, without the vote (an A/B measurement).
  if (envIs("RAYMARCH_STEP_VOTE", "off")) defines += "#define SDF_NO_STEP_VOTE\n";
  // RAYMARCH_GUARD_VOTE=off: each invocation skips a guard's subtree on its own (an A/B
  // measurement; sdf.lib.glsl's GUARD_SKIPS).
  if (envIs("RAYMARCH_GUARD_VOTE", "off")) defines += "#define SDF_NO_GUARD_VOTE\n";
  // RAYMARCH_BRANCH_VOTE=on: the interpreter's branches behind a vote of the SIMD group
  // (sdf.lib.glsl's WALK_CASE). Opt-in until measured on a GPU: the same image, 1.2x to 1.6x
  // slower on llvmpipe (docs/performance.md).
  if (envIs("RAYMARCH_BRANCH_VOTE", "on")) defines += "#define SDF_BRANCH_VOTE\n";
  // RAYMARCH_PATTERN_FILTER=off: surface patterns point-sampled, and edge-adaptive AA refines
  // their edges and minified pixels as before they were filtered (an A/B measurement).
  if (envIs("RAYMARCH_PATTERN_FILTER", "off")) defines += "#define SDF_NO_PATTERN_FILTER\n";
  // RAYMARCH_NV_OPTION=TEXT: "#pragma optionNV(TEXT)" in the program (NVIDIA's compiler
  // options, such as "unroll none" or "inline none"; other drivers ignore the pragma). A probe.
  if (const char* text = std::getenv("RAYMARCH_NV_OPTION"); text && *text)
    defines += std::string("#pragma optionNV(") + text + ")\n";
  // RAYMARCH_GRID_BVH_STACK=N: the soft-shadow BVH's stack N entries deep (a probe of the
  // shared memory a group; a ray that would go deeper takes the box's bound, safe).
  if (const char* text = std::getenv("RAYMARCH_GRID_BVH_STACK"); text && std::atoi(text) >= 4 && std::atoi(text) <= 64)
    defines += "#define GRID_BVH_STACK " + std::to_string(std::atoi(text)) + "\n";
  // RAYMARCH_GRID_BVH_LOCAL=on: the members' BVH stack a local array in every pass's program,
  // not shared memory (as the camera pass's own; a probe of the image pass's groups an SM).
  if (envIs("RAYMARCH_GRID_BVH_LOCAL", "on")) defines += "#define SDF_LOCAL_BVH_STACK\n";
  if (envIs("RAYMARCH_SHADOW_PASS", "local")) defines += "#define SDF_SHADOW_PASS_LOCAL_STACK\n";
  // RAYMARCH_RESIDENCY=on: each work group counts itself on its SM while it runs (where the
  // driver has GL_NV_shader_thread_group), so that residency() reads how many ran at once.
  residencyOn_ = envIs("RAYMARCH_RESIDENCY", "on");
  if (residencyOn_) defines += "#define SDF_RESIDENCY\n";
  // RAYMARCH_MARCH_ONLY=uniform|define: a probe (raymarch.comp.glsl's MARCH_ONLY), every chain
  // ends at its camera ray's hit, the rest of the chain left in the program (uniform) or
  // compiled out (define): what the loop's registers cost the same march.
  if (envIs("RAYMARCH_MARCH_ONLY", "uniform")) defines += "#define SDF_MARCH_ONLY\n";
  if (envIs("RAYMARCH_MARCH_ONLY", "define")) defines += "#define SDF_MARCH_ONLY_CODE\n";
  // RAYMARCH_SHARED_PAD=BYTES: an occupancy probe, that much more shared memory a work group
  // (fewer groups an SM); the frame's time against the pad tells how many fit without it.
  if (const char* text = std::getenv("RAYMARCH_SHARED_PAD"); text && std::atoi(text) >= 4)
    defines += "#define SDF_SHARED_PAD " + std::to_string(std::atoi(text) / 4) + "\n";
  // RAYMARCH_UMBRA_EXIT=off, RAYMARCH_PLANE_MARCH=off, RAYMARCH_LIGHT_EXIT=off: the
  // accelerated frames without that part (A/B measurements of the grid's frames, which bench
  // --parts does not split; the same image).
  umbraExitOff_ = envIs("RAYMARCH_UMBRA_EXIT", "off");
  planeMarchOff_ = envIs("RAYMARCH_PLANE_MARCH", "off");
  lightExitOff_ = envIs("RAYMARCH_LIGHT_EXIT", "off");
  // RAYMARCH_FOOTPRINT=SHARE: the footprint hit test's share of a sample in place of the
  // scene's hitFootprint (0: the scene's hitEpsilon alone, as the naive mode), for measurements.
  if (const char* text = std::getenv("RAYMARCH_FOOTPRINT")) {
    char* end = nullptr;
    const float parsed = std::strtof(text, &end);
    if (end != text && parsed >= 0.0f && parsed <= 4.0f) footprintShare_ = parsed;
  }
  footprintBounces_ = !envIs("RAYMARCH_FOOTPRINT_BOUNCES", "off");
  // RAYMARCH_SOURCE_SKIP=off: reflections march through the whole scene (an A/B measurement).
  sourceSkipOff_ = envIs("RAYMARCH_SOURCE_SKIP", "off");
  // RAYMARCH_CAMERA_PASS=off: the camera rays' march in the image pass; =on: the camera pass
  // at any scene and image size (A/B measurements).
  cameraPassOff_ = envIs("RAYMARCH_CAMERA_PASS", "off");
  cameraPassAlwaysByEnv_ = envIs("RAYMARCH_CAMERA_PASS", "on");
  cameraPassAlways_ = cameraPassAlwaysByEnv_;
  // RAYMARCH_SHADOW_PASS=on: the shadow pass after the camera pass (a probe); =local: with its
  // program's BVH stack a local array (as the camera pass's).
  shadowPassByEnv_ = envIs("RAYMARCH_SHADOW_PASS", "on") || envIs("RAYMARCH_SHADOW_PASS", "local");
  shadowPassOn_ = shadowPassByEnv_;
  // The most bytes of a compiled walk's records read from a uniform block: kWalkRecordsMaxBytes
  // or RAYMARCH_WALK_RECORDS_MAX=BYTES (for measurements), within the driver's largest block;
  // RAYMARCH_WALK_RECORDS=storage: none, the storage buffer's (an A/B measurement).
  GLint blockBytes = 0;
  glGetIntegerv(GL_MAX_UNIFORM_BLOCK_SIZE, &blockBytes);
  walkRecordsMax_ = kWalkRecordsMaxBytes;
  if (const char* text = std::getenv("RAYMARCH_WALK_RECORDS_MAX")) walkRecordsMax_ = std::max(0L, std::atol(text));
  walkRecordsMax_ = std::min<long>(walkRecordsMax_, blockBytes);
  if (envIs("RAYMARCH_WALK_RECORDS", "storage")) walkRecordsMax_ = 0;
  llvmpipe_ = info.renderer.find("llvmpipe") != std::string::npos;
  const DriverDefaults driver = driverDefaults(llvmpipe_);
  passProgramsOn_ = driver.passPrograms;
  bounceQueueOff_ = !driver.bounceQueue;
  lightExitWithBlock_ = driver.lightExitWithBlock;
  pixelQueueOff_ = !driver.pixelQueue;
  // A queue that this renderer never takes is not in its programs either: its code in the
  // loop, though never run, held registers. Measured on an H100 (2026-12-25,
  // bench/gpu_queue_code.sh): the primary pass ran 16 work groups an SM instead of 10, the
  // reference frame took 1.37 ms against 1.74 (3840x2160: 3.65 against 4.91), the generated
  // 10 000 33.4 against 34.4 ms. RAYMARCH_QUEUE_CODE=keep keeps the code (an A/B measurement).
  if (!envIs("RAYMARCH_QUEUE_CODE", "keep")) {
    if (bounceQueueOff_) defines += "#define SDF_NO_BOUNCE_QUEUE\n";
    if (pixelQueueOff_) defines += "#define SDF_NO_PIXEL_QUEUE\n";
  }
  defines_ = defines;
  // NOTE: the program is compiled by the first uploadScene (or render), with the scene's
  // code: a compile of this size takes seconds on llvmpipe, so never compile one twice.
  glCreateBuffers(kBufferCount, buffers_);
  glCreateBuffers(1, &pixelQueueBuffer_);
  glNamedBufferData(pixelQueueBuffer_, sizeof(GLuint), nullptr, GL_DYNAMIC_COPY);
  glCreateBuffers(5, gridBuffers_);
  // (Bound in every frame, sized for the image where the camera pass runs.)
  glCreateBuffers(1, &cameraHitBuffer_);
  glNamedBufferData(cameraHitBuffer_, kCameraHitBytes, nullptr, GL_DYNAMIC_COPY);
  cameraHitBytes_ = kCameraHitBytes;
  glCreateBuffers(1, &shadowHitBuffer_);
  glNamedBufferData(shadowHitBuffer_, kShadowHitBytes, nullptr, GL_DYNAMIC_COPY);
  shadowHitBytes_ = kShadowHitBytes;
  glNamedBufferData(buffers_[kCountersBuffer], kCounterWords * sizeof(GLuint), nullptr,
                    GL_DYNAMIC_COPY);
  // The frame's counters and refine count are copied here for lastStats(), which reads this
  // buffer alone. NOTE: read from the counters and the refine list themselves, NVIDIA's driver
  // moved both from video to host memory at every frame ("Buffer performance warning", bench
  // --gl-debug, H100, 2026-12-24): the refine list is a word a pixel.
  // RAYMARCH_STATS_COPY=off: read from them directly (an A/B measurement).
  statsDirect_ = envIs("RAYMARCH_STATS_COPY", "off");
  glCreateBuffers(1, &statsBuffer_);
  glNamedBufferData(statsBuffer_, (kCounterWords + 1) * sizeof(GLuint), nullptr, GL_DYNAMIC_READ);
  if (info.timerQueries) {
    timer_ = std::make_unique<gpu::GpuTimer>();
    passMarks_ = std::make_unique<gpu::GpuTimestamps>(kPassMarks);
  }
}

Renderer::~Renderer() {
  glDeleteBuffers(kBufferCount, buffers_);
  glDeleteBuffers(5, gridBuffers_);
  if (colorTexture_) glDeleteTextures(1, &colorTexture_);
  if (surfaceTexture_) glDeleteTextures(1, &surfaceTexture_);
  if (primaryTexture_) glDeleteTextures(1, &primaryTexture_);
  if (coneTexture_) glDeleteTextures(1, &coneTexture_);
  if (cullBuffer_) glDeleteBuffers(1, &cullBuffer_);
  if (refineBuffer_) glDeleteBuffers(1, &refineBuffer_);
  if (bounceBuffer_) glDeleteBuffers(1, &bounceBuffer_);
  if (pixelQueueBuffer_) glDeleteBuffers(1, &pixelQueueBuffer_);
  if (statsBuffer_) glDeleteBuffers(1, &statsBuffer_);
  if (residencyBuffer_) glDeleteBuffers(1, &residencyBuffer_);
  if (residencyReadBuffer_) glDeleteBuffers(1, &residencyReadBuffer_);
  if (cameraHitBuffer_) glDeleteBuffers(1, &cameraHitBuffer_);
  if (shadowHitBuffer_) glDeleteBuffers(1, &shadowHitBuffer_);
}

void Renderer::resize(int width, int height) {
  const int limit = std::min(kMaxImageSide, info_.limits.maxTextureSize);
  if (width < 1 || height < 1 || width > limit || height > limit)
    throw std::invalid_argument("image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is out of range: each side must be 1 to " +
                                std::to_string(limit));
  if (width == width_ && height == height_) return;
  if (colorTexture_) glDeleteTextures(1, &colorTexture_);
  if (surfaceTexture_) glDeleteTextures(1, &surfaceTexture_);
  if (primaryTexture_) glDeleteTextures(1, &primaryTexture_);
  if (coneTexture_) glDeleteTextures(1, &coneTexture_);
  colorTexture_ = surfaceTexture_ = primaryTexture_ = coneTexture_ = 0;
  width_ = height_ = 0;
  // The primary sample: shaders/raymarch.comp.glsl's packPrimary, 16 bytes a pixel.
  for (unsigned* texture : {&colorTexture_, &surfaceTexture_, &primaryTexture_}) {
    glCreateTextures(GL_TEXTURE_2D, 1, texture);
    glTextureStorage2D(*texture, 1, texture == &primaryTexture_ ? GL_RGBA32UI : GL_RGBA32F, width, height);
    glTextureParameteri(*texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(*texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  const int tilesX = (width + kConeTile - 1) / kConeTile, tilesY = (height + kConeTile - 1) / kConeTile;
  glCreateTextures(GL_TEXTURE_2D, 1, &coneTexture_);
  glTextureStorage2D(coneTexture_, 1, GL_R32F, tilesX, tilesY);
  if (cullBuffer_) glDeleteBuffers(1, &cullBuffer_);
  glCreateBuffers(1, &cullBuffer_);
  glNamedBufferData(cullBuffer_, static_cast<GLsizeiptr>(tilesX) * tilesY * kTileSlotWords * sizeof(GLuint),
                    nullptr, GL_DYNAMIC_COPY);
  // The refine list: its count, the refine pass's indirect group counts, a word a pixel.
  if (refineBuffer_) glDeleteBuffers(1, &refineBuffer_);
  glCreateBuffers(1, &refineBuffer_);
  glNamedBufferData(refineBuffer_, (kRefineHeaderWords + static_cast<GLsizeiptr>(width) * height) * sizeof(GLuint),
                    nullptr, GL_DYNAMIC_COPY);
  // The bounce queue: its count, pass 5's indirect group counts, 64 bytes a ray (BounceRay),
  // as many rays as pixels, up to the largest storage block.
  if (bounceBuffer_) glDeleteBuffers(1, &bounceBuffer_);
  glCreateBuffers(1, &bounceBuffer_);
  const long long blockLimit = std::max((static_cast<long long>(info_.limits.maxStorageBlockBytes) - 16) / kBounceRayBytes, 0LL);
  bounceCapacity_ = static_cast<unsigned>(std::min(static_cast<long long>(width) * height, blockLimit));
  glNamedBufferData(bounceBuffer_, kRefineHeaderWords * sizeof(GLuint) + static_cast<GLsizeiptr>(bounceCapacity_) * kBounceRayBytes,
                    nullptr, GL_DYNAMIC_COPY);
  bounceLimit_ = bounceCapacity_;
  groupsXLimit_ = static_cast<unsigned>(std::max(info_.limits.maxWorkGroupCount[0], 1));
  queueRefine_ = false;
  if (glGetError() == GL_OUT_OF_MEMORY)
    throw std::runtime_error("not enough GPU memory for a " + std::to_string(width) + "x" +
                             std::to_string(height) + " image");
  width_ = width;
  height_ = height;
}

gpu::Program& Renderer::programFor(const std::string& defines, const std::string& sceneCode,
                                   const std::string& walkCode) {
  // NOTE: a handful: naive and accelerated of the scene, and of the one before it. Keyed by
  // the parts, so that an upload per frame (an animated scene) never expands the source.
  // With pass programs (usePassPrograms) each of those is up to six: the cache keeps both
  // scenes' sets.
  constexpr size_t kCachedPrograms = 14;
  const std::string key = defines + '\0' + sceneCode + '\0' + walkCode;
  for (size_t i = 0; i < programs_.size(); ++i)
    if (programs_[i].key == key) {
      std::rotate(programs_.begin() + static_cast<long>(i), programs_.begin() + static_cast<long>(i) + 1, programs_.end());
      return *programs_.back().program;
    }
  auto program = std::make_unique<gpu::Program>(gpu::Program::compute(
      kShaderName, programSourceWithSceneCode(kShaderName, sceneCode, walkCode), defines));
  if (programs_.size() >= kCachedPrograms) programs_.erase(programs_.begin());
  programs_.push_back({key, std::move(program)});
  return *programs_.back().program;
}

namespace {

// The define of pass `pass`'s own program (shaders/raymarch.comp.glsl's PASS_ONLY).
std::string passDefine(int pass) { return "#define PASS_ONLY " + std::to_string(pass) + "\n"; }

}  // namespace

gpu::Program& Renderer::passProgram(int pass) {
  if (!scenePassPrograms_) return *program_;
  gpu::Program*& program = passPrograms_[pass];
  if (!program)
    program = &programFor(programDefines_ + passDefine(pass), programScene_, programWalk_);
  return *program;
}

namespace {

// RAYMARCH_GRID_CELLS, RAYMARCH_GRID_MARGIN, RAYMARCH_GRID_CHAINS and
// RAYMARCH_GRID_NEAREST_FIRST (GridOptions), for measurements.
GridOptions gridOptions() {
  GridOptions options;
  auto read = [](const char* name, float& value) {
    const char* text = std::getenv(name);
    if (!text) return;
    char* end = nullptr;
    const float parsed = std::strtof(text, &end);
    if (end != text && parsed > 0.0f) value = parsed;
  };
  read("RAYMARCH_GRID_CELLS", options.cellsPerMember);
  read("RAYMARCH_GRID_MARGIN", options.marginShare);
  options.chains = !envIs("RAYMARCH_GRID_CHAINS", "off");
  options.nearestFirst = envIs("RAYMARCH_GRID_NEAREST_FIRST", "on");
  options.sortedLists = !envIs("RAYMARCH_GRID_SORT", "off");
  return options;
}

// kCompiledWalkMaxPrimitives, or RAYMARCH_COMPILED_WALK_MAX (for measurements).
int compiledWalkLimit() {
  const char* text = std::getenv("RAYMARCH_COMPILED_WALK_MAX");
  if (!text) return kCompiledWalkMaxPrimitives;
  char* end = nullptr;
  const long parsed = std::strtol(text, &end, 10);
  return end != text && parsed >= 0 && parsed < 10000000 ? static_cast<int>(parsed) : kCompiledWalkMaxPrimitives;
}

}  // namespace

PreparedScene prepareScene(const scene::Scene& scene, double timeSeconds, const Acceleration& acceleration) {
  PreparedScene out;
  prepareScene(scene, timeSeconds, acceleration, out);
  return out;
}

void prepareScene(const scene::Scene& scene, double timeSeconds, const Acceleration& acceleration, PreparedScene& out) {
  FlattenOptions options;
  options.guards = acceleration.guards;
  // RAYMARCH_OPERAND_BOUNDS=off: every primitive evaluated (an A/B of the operand bounds'
  // gain; the image is the same).
  options.operandBounds = !envIs("RAYMARCH_OPERAND_BOUNDS", "off");
  // NOTE: counted up to the largest threshold compared below (a full count of 100 000
  // primitives read the whole tree again: 2.8 ms of a 46 ms rebuild on the development machine).
  const int primitives = scene::primitiveCount(
      scene.root, std::max({kParallelFlattenPrimitives, kGridMinPrimitives, kCompiledWalkMaxPrimitives, compiledWalkLimit()}) + 1);
  // The flattening on the machine's threads from kParallelFlattenPrimitives on
  // (RAYMARCH_PARALLEL_FLATTEN=off: one thread, for an A/B measurement; the same records).
  options.threads = primitives >= kParallelFlattenPrimitives && !envIs("RAYMARCH_PARALLEL_FLATTEN", "off") ? 0 : 1;
  out.compiledWalk = acceleration.compiledWalk && primitives <= compiledWalkLimit();
  // Acceleration::gridLarge: from kGridMinPrimitives on, or above the compiled walk's own
  // limit where the grid needs no interpreter (known once it is built).
  const bool large = acceleration.gridLarge && primitives >= kGridMinPrimitives;
  const bool grid = acceleration.grid || large || (acceleration.gridLarge && primitives > kCompiledWalkMaxPrimitives);
  // The grid's members keep their own guards, but no union hierarchy: the grid takes its place.
  options.hierarchy = false;
  out.grid.cellSize = 0.0f;  // not usable() unless built below
  if (!out.compiledWalk && grid) {
    flattenScene(scene, timeSeconds, options, out.gpu);
    GridOptions gridSettings = gridOptions();
    gridSettings.walkedMembers = acceleration.grid || large;
    buildSceneGrid(out.gpu, gridSettings, out.grid);
    if (out.grid.usable()) {
      out.groundPlane = findGroundPlane(out.gpu);
      return;
    }
  }
  // The tree walk's hierarchy leaves no members: its ground plane is the members' flattening's
  // (out.gpu already, where the grid was tried), its record found again in the hierarchy's.
  GroundPlane ground;
  GpuNode planeRecord{};
  if (!out.compiledWalk && options.guards) {
    if (!grid) flattenScene(scene, timeSeconds, options, out.gpu);
    ground = findGroundPlane(out.gpu);
    if (ground.found) planeRecord = out.gpu.nodes[ground.record];
  }
  // NOTE: a scene the grid does not take is flattened a second time, with the hierarchy.
  options.hierarchy = !out.compiledWalk;
  flattenScene(scene, timeSeconds, options, out.gpu);
  if (out.compiledWalk) {
    out.groundPlane = findGroundPlane(out.gpu);
    return;
  }
  out.groundPlane = {};
  if (!ground.found) return;
  int matches = 0;
  for (std::uint32_t i = 0; i < out.gpu.nodes.size(); ++i) {
    const GpuNode& n = out.gpu.nodes[i];
    if (n.header.x != kOpPlane || n.header.y != planeRecord.header.y || n.p0 != planeRecord.p0 ||
        n.objectFromWorld[0] != planeRecord.objectFromWorld[0] || n.objectFromWorld[1] != planeRecord.objectFromWorld[1] ||
        n.objectFromWorld[2] != planeRecord.objectFromWorld[2])
      continue;
    ++matches;
    ground.record = i;
    ground.word = (ground.word & 0xffffu) | ((i & 0xffffu) << 16);
  }
  if (matches == 1) out.groundPlane = ground;
}

void Renderer::uploadScene(const scene::Scene& scene, double timeSeconds) {
  // NOTE: prepared_ keeps its lists' memory from upload to upload (an edit per frame).
  prepareScene(scene, timeSeconds, acceleration_, prepared_);
  const GpuScene& gpu = prepared_.gpu;
  const bool compiled = prepared_.compiledWalk;
  const bool grid = prepared_.grid.usable();
  // RAYMARCH_WALK_OPS=all: the interpreter of every opcode, as before it was trimmed to the
  // scene's (for an A/B measurement; the image is the same).
  const bool allOps = envIs("RAYMARCH_WALK_OPS", "all");
  // RAYMARCH_GRID_SHADOW_BVH=off: soft shadows read the grid's cells alone (a harder outer
  // penumbra; for an A/B measurement of the BVH's cost).
  const bool noShadowBvh = envIs("RAYMARCH_GRID_SHADOW_BVH", "off");
  // RAYMARCH_GRID_ALONG=off: camera, reflection and hard shadow rays step by the grid's bound
  // in every direction, not along the ray (an A/B measurement; the image within rounding).
  const bool noAlong = envIs("RAYMARCH_GRID_ALONG", "off");
  // RAYMARCH_GRID_PREFETCH=on: the cell list's next entry loaded one member ahead (an A/B
  // measurement on a GPU; the same image).
  const bool gridPrefetch = envIs("RAYMARCH_GRID_PREFETCH", "on");
  // RAYMARCH_GRID_HINT=on: each evaluation takes the cell's list from the member nearest at
  // the invocation's last evaluation in that cell, not in its order (an A/B measurement; the
  // same image). Off by default since 2026-12-25: on an NVIDIA H100 it made the generated
  // frames 2% to 10% slower (docs/performance.md).
  const bool hint = envIs("RAYMARCH_GRID_HINT", "on");
  // RAYMARCH_GRID_BALLS=off: a primitive's operand ball tested in its own frame, from its
  // record, not from its world ball (SceneGrid::balls; an A/B measurement, the same image).
  const bool noBalls = envIs("RAYMARCH_GRID_BALLS", "off");
  // RAYMARCH_GRID_PROBE=off: with RAYMARCH_GRID_NEAREST_FIRST=on, a chain of one reach
  // (SceneGrid's comment) walked by its mask in its order, without its balls read first: the
  // mask's code alone. A/B measurements, the same image.
  const bool noProbe = envIs("RAYMARCH_GRID_PROBE", "off");
  // The cone pre-pass's march at most kConeMaxSteps steps a tile, or RAYMARCH_CONE_STEPS=N
  // (0: up to the scene's maxSteps; the starts it gives are safe at any N).
  int coneSteps = kConeMaxSteps;
  if (const char* text = std::getenv("RAYMARCH_CONE_STEPS")) coneSteps = std::max(0, std::atoi(text));
  std::string defines = defines_ + (coneSteps > 0 ? "#define CONE_MAX_STEPS " + std::to_string(coneSteps) + "\n" : "") +
                        (grid ? "#define SDF_GRID\n" : "") +
                        (grid && hint ? "#define SDF_GRID_HINT\n" : "") +
                        (grid && noBalls ? "#define SDF_GRID_NO_BALLS\n" : "") +
                        (grid && noShadowBvh ? "#define SDF_GRID_NO_SHADOW_BVH\n" : "") +
                        (grid && noAlong ? "#define SDF_GRID_NO_ALONG\n" : "") +
                        (grid && gridPrefetch ? "#define SDF_GRID_PREFETCH\n" : "") +
                        (grid && prepared_.grid.walked == 0 ? "#define SDF_GRID_NO_WALK\n" : "") +
                        (grid && prepared_.grid.chainOperators > 0 ? "#define SDF_GRID_CHAIN_OPERATORS\n" : "") +
                        (grid && prepared_.grid.maskableChains == 0 ? "#define SDF_GRID_NO_MASKED\n" : "") +
                        (grid && noProbe ? "#define SDF_GRID_NO_PROBE\n" : "") +
                        (grid && envIs("RAYMARCH_GRID_LIST_PROBE", "on") ? "#define SDF_GRID_LIST_PROBE\n" : "") +
                        (prepared_.groundPlane.found ? "#define SDF_PLANE_MARCH\n" : "") +
                        (shadowPassOn_ ? "#define SDF_SHADOW_PASS\n" : "") +
                        (compiled || allOps ? "" : walkOpDefines(gpu));
  // The compiled walk reads its records from a uniform block (SDF_WALK_RECORDS, the same
  // buffer bound as one in render) where they take at most walkRecordsMax_ bytes.
  const long recordBytes = static_cast<long>(gpu.nodes.size() * sizeof(GpuNode));
  walkRecordBytes_ = compiled && !gpu.nodes.empty() && recordBytes <= walkRecordsMax_ ? recordBytes : 0;
  if (walkRecordBytes_ > 0) defines += "#define SDF_WALK_RECORDS " + std::to_string(gpu.nodes.size()) + "\n";
  std::string walk = compiled ? compiledWalkCode(gpu) : "";
  gpu::Program* program = nullptr;
  try {
    // With pass programs, the image pass's (of every frame) compiled now, so that a scene's
    // error shows here; the others at their first frame (passProgram).
    program = &programFor(passProgramsOn_ ? defines + passDefine(0) : defines, gpu.shaderCode, walk);
  } catch (const gpu::ShaderError& error) {
    // program_ and the pass programs stay the last scene's.
    throw gpu::ShaderError(sceneCompileError(scene, error.what()));
  }
  program_ = program;
  programDefines_ = defines;
  programScene_ = gpu.shaderCode;
  programWalk_ = std::move(walk);
  std::fill(std::begin(passPrograms_), std::end(passPrograms_), nullptr);
  scenePassPrograms_ = passProgramsOn_;
  sceneShadowPass_ = shadowPassOn_;
  if (scenePassPrograms_) passPrograms_[0] = program_;
  compiledWalk_ = compiled;
  if (grid) {
    uploadBuffer(gridBuffers_[0], prepared_.grid.cells);
    uploadBuffer(gridBuffers_[1], prepared_.grid.entries);
    uploadBuffer(gridBuffers_[2], prepared_.grid.bvh);
    uploadBuffer(gridBuffers_[3], prepared_.grid.bvhMembers);
    uploadBuffer(gridBuffers_[4], prepared_.grid.balls);
    if (glGetError() == GL_OUT_OF_MEMORY) throw std::runtime_error("not enough GPU memory for the scene's grid");
  }
  const std::vector<float> variables(gpu.variables.begin(), gpu.variables.end());
  uploadBuffer(buffers_[kVariablesBuffer], variables);
  uploadBuffer(buffers_[0], gpu.nodes);
  uploadBuffer(buffers_[1], gpu.materials);
  uploadBuffer(buffers_[2], gpu.lights);
  nodeCount_ = static_cast<int>(gpu.nodes.size());
  primitiveCount_ = static_cast<int>(primitiveRecords(gpu));
  lightCount_ = static_cast<int>(gpu.lights.size());
}

void Renderer::render(const FrameInput& frame) { render(frame, {0, 0, width_, height_}); }

void Renderer::render(const FrameInput& frame, glm::ivec4 region) {
  if (width_ == 0) throw std::logic_error("Renderer::render before resize");
  const glm::ivec2 origin = glm::clamp(glm::ivec2(region.x, region.y), glm::ivec2(0),
                                       glm::ivec2(width_, height_));
  const glm::ivec2 end = glm::clamp(origin + glm::ivec2(region.z, region.w), origin,
                                    glm::ivec2(width_, height_));
  const RenderSettings& s = frame.settings;
  const scene::Camera& camera = frame.camera;
  const CameraBasis basis = cameraBasis(camera);
  const glm::vec3& right = basis.right;
  const glm::vec3& up = basis.up;
  const glm::vec3& forward = basis.forward;

  if (!program_)  // rendering before any scene: the default scene code
    program_ = &programFor(defines_, std::string(gpu::embeddedShader("scene.lib.glsl")), "");
  // The frame's uniforms are set in the program of each pass before its dispatch (usePass):
  // one program for all, or with pass programs each pass its own.
  const bool grid = prepared_.grid.usable();
  // The Refine view is the shaded frame, with the refine pass's pixels marked (uRefinedAlpha).
  const bool refineView = s.view == DebugView::Refine;
  const bool shadedFrame = s.view == DebugView::Shaded || refineView;
  const bool adaptive = acceleration_.adaptiveAA && s.supersample && shadedFrame;
  const bool prePass = acceleration_.coneStart || acceleration_.tileCulling;
  // The bounce queue where the camera rays are one a pixel (adaptive AA's primary pass, or AA
  // off) in the shaded view; its pass counts in the image's time.
  // NOTE: not with the interpreter's tree walk: its guard vote makes a distance depend (in
  // rounding) on which invocations share its SIMD group, and the queue's order, that of the
  // appends, changes from frame to frame; the frame would not repeat exactly.
  const bool queueable = shadedFrame && (adaptive || !s.supersample) && (compiledWalk_ || grid);
  const bool bounceQueue = acceleration_.bounceQueue && !bounceQueueOff_ && s.bounces > 0 && queueable;
  // The pixel queue, on the same conditions. NOTE: llvmpipe ends an invocation's loops after
  // 65 535 iterations in all, and 2 pixels an invocation stay below that: at 8, 3 pixels of
  // 5 184 of the 100 000-primitive generated scene at 96x54 were cut short; at 4, once the
  // smooth clusters were walked nearest first (the balls' loop, 2026-12-25), 0 to 13 of it with
  // hard shadows and exact hits, a different few from run to run; at 3, 0 to 3 of the 1 000.
  // Its refine pass takes no queue (uQueueRefine in the shader).
  const bool pixelQueue = acceleration_.pixelQueue && !pixelQueueOff_ && queueable;
  // The camera pass where the camera rays are one a pixel and each invocation's pixel is its
  // own (not the pixel queue's), with a buffer the driver allows for the image's records.
  const long long cameraHitBytes = static_cast<long long>(width_) * height_ * kCameraHitBytes;
  // NOTE: by default only where it was measured to gain (NVIDIA H100, 2026-12-25,
  // bench/gpu_camera_pass.sh): generated 1 000, 10 000 and 100 000 primitives 6.3%, 6.3% and
  // 3.0% faster, the reference scene at 3840x2160 2.4%; but the generated 100 2% slower and the
  // reference scene at 1920x1080 2.5% (its extra pass costs more than its march's registers).
  const bool cameraPassWanted = cameraPassAlways_ || primitiveCount_ >= kCameraPassMinPrimitives ||
                                static_cast<long long>(width_) * height_ >= kCameraPassMinPixels;
  const bool cameraPass = acceleration_.cameraPass && !cameraPassOff_ && cameraPassWanted && !pixelQueue &&
                          (adaptive || !s.supersample) && cameraHitBytes <= info_.limits.maxStorageBlockBytes;
  lastCameraPass_ = cameraPass;
  const long long shadowHitBytes = static_cast<long long>(width_) * height_ * kShadowHitBytes;
  const bool shadowPass = cameraPass && sceneShadowPass_ && shadowPassOn_ && lightCount_ > 0 && shadowHitBytes <= info_.limits.maxStorageBlockBytes;
  lastShadowPass_ = shadowPass;
  // The refine list's decisions (pass 4) compare a pixel with its neighbours, so in a frame
  // rendered in bands (in order from the bottom) a band's top row waits for the next band,
  // and each band decides the row below it: the decisions, and the image, are those of one
  // dispatch.
  const glm::ivec2 testOrigin(origin.x, origin.y > 0 ? origin.y - 1 : 0);
  const glm::ivec2 testEnd(end.x, end.y < height_ ? end.y - 1 : end.y);
  auto usePass = [&](int pass) {
    gpu::Program& program = passProgram(pass);
    glUseProgram(program.id());
    auto u = [&](const char* name) { return program.uniform(name); };
    glUniform1i(u("uPass"), pass);
    glUniform1i(u("uCameraHits"), cameraPass && (pass == 0 || pass == 1 || pass == 7) ? 1 : 0);
    glUniform1i(u("uShadowHits"), shadowPass && (pass == 0 || pass == 1 || pass == 7) ? 1 : 0);
    glUniform1i(u("uUseConeStart"), pass != 3 && prePass && acceleration_.coneStart ? 1 : 0);
    // NOTE: not with the grid: its members are never cullable guards, and the pre-pass would
    // scan every record of the scene for them at every tile.
    glUniform1i(u("uUseTileCulls"), acceleration_.tileCulling && acceleration_.guards && !grid ? 1 : 0);
    glUniform1i(u("uPrePass"), pass != 3 && prePass ? 1 : 0);
    glUniform1i(u("uDeferBounces"), bounceQueue ? 1 : 0);
    glUniform1ui(u("uBounceCapacity"), bounceLimit_);
    glUniform1ui(u("uMaxGroupsX"), groupsXLimit_);
    glUniform1i(u("uPixelQueue"), pixelQueue ? 1 : 0);
    glUniform1i(u("uPixelQueueCap"), llvmpipe_ ? 2 : 0);
    // (With the compiled walk a scene evaluation is one turn of radiance's loop: far from it.)
    glUniform1i(u("uQueueRefine"), !llvmpipe_ || compiledWalk_ || queueRefine_ ? 1 : 0);
    glUniform1i(u("uSourceSkip"), acceleration_.sourceSkip && !sourceSkipOff_ ? 1 : 0);
    glUniform2i(u("uResolution"), width_, height_);
    glUniform2i(u("uRegionOrigin"), origin.x, origin.y);
    glUniform2i(u("uRegionEnd"), end.x, end.y);
    glUniform2i(u("uTestOrigin"), testOrigin.x, testOrigin.y);
    glUniform2i(u("uTestEnd"), testEnd.x, testEnd.y);
    glUniform1i(u("uNodeCount"), nodeCount_);
    glUniform1i(u("uLightCount"), lightCount_);
    glUniform3fv(u("uCameraPosition"), 1, &camera.position.x);
    glUniform3fv(u("uCameraRight"), 1, &right.x);
    glUniform3fv(u("uCameraUp"), 1, &up.x);
    const glm::vec3 scaledForward = forward * camera.focalLength;
    glUniform3fv(u("uCameraForward"), 1, &scaledForward.x);
    glUniform3fv(u("uSkyColor"), 1, &frame.sky.color.x);
    glUniform3fv(u("uSkyGradient"), 1, &frame.sky.gradient.x);
    glUniform1i(u("uMaxSteps"), s.maxSteps);
    glUniform1f(u("uHitEpsilon"), s.hitEpsilon);
    // A camera ray's sample spacing along direction dir is 2 / min(width, height) (a pixel, in
    // the image plane's units) times f / |uv R + uv U + F|^2 = dot(dir, F)^2 / f^3 (radians,
    // across the radial direction: the smaller one); the shader scales it by the sample's share.
    const float focal = camera.focalLength;
    const float footprint = !acceleration_.footprintHit ? 0.0f : footprintShare_ >= 0.0f ? footprintShare_ : s.hitFootprint;
    const float shorter = static_cast<float>(std::min(width_, height_));
    glUniform1f(u("uFootprintHit"), footprint * 2.0f / (shorter * focal * focal * focal));
    // Reflections (but with RAYMARCH_FOOTPRINT_BOUNCES=off, for measurements): the 2x2 grid's
    // spacing at the image's corner, uv^2 = (width^2 + height^2) / shorter^2 away from the centre.
    const float corner = (static_cast<float>(width_) * width_ + static_cast<float>(height_) * height_) / (shorter * shorter);
    glUniform1f(u("uFootprintBounce"),
                footprintBounces_ ? footprint * 0.5f * 2.0f / shorter * focal / (focal * focal + corner) : 0.0f);
    glUniform1f(u("uMaxDistance"), s.maxDistance);
    glUniform1i(u("uReflectionMaxSteps"), s.reflectionMaxSteps);
    glUniform1f(u("uReflectionMaxDistance"), s.reflectionMaxDistance);
    glUniform1i(u("uSoftShadows"), s.shadows == ShadowMode::Soft ? 1 : 0);
    glUniform1f(u("uShadowK"), s.shadowK);
    glUniform1i(u("uShadowMaxSteps"), s.shadowMaxSteps);
    glUniform1f(u("uShadowOffset"), s.shadowOffset);
    glUniform1f(u("uUmbra"), s.umbra);
    glUniform1i(u("uUmbraExit"), acceleration_.umbraExit && !umbraExitOff_ ? 1 : 0);
    glUniform1f(u("uNormalEpsilon"), s.normalEpsilon);
    glUniform1i(u("uBounces"), std::clamp(s.bounces, 0, kMaxBounces));
    glUniform1i(u("uSupersample"), s.supersample ? 1 : 0);
    glUniform1f(u("uInvGamma"), 1.0f / s.gamma);
    glUniform1i(u("uDebugView"), static_cast<int>(shadedFrame ? DebugView::Shaded : s.view));
    glUniform1f(u("uRefinedAlpha"), refineView ? 2.0f : 1.0f);
    glUniform1f(u("uStepsFullScale"), static_cast<float>(heatmapFullScale(s, DebugView::Steps)));
    glUniform1f(u("uCostFullScale"), static_cast<float>(heatmapFullScale(s, DebugView::Cost)));
    if (grid) {
      glUniform3fv(u("uGridOrigin"), 1, &prepared_.grid.origin.x);
      glUniform1f(u("uGridCell"), prepared_.grid.cellSize);
      glUniform3i(u("uGridDims"), prepared_.grid.dims.x, prepared_.grid.dims.y, prepared_.grid.dims.z);
      glUniform1f(u("uGridMargin"), prepared_.grid.margin);
      glUniform1i(u("uGridGlobals"), static_cast<GLint>(prepared_.grid.globals));
    }
    const GroundPlane& ground = prepared_.groundPlane;
    const bool planeOn = acceleration_.planeMarch && !planeMarchOff_ && ground.found;
    glUniform1i(u("uPlaneOn"), planeOn ? 1 : 0);
    glUniform1i(u("uLightExit"), planeOn && lightExitTaken() ? 1 : 0);
    glUniform4fv(u("uPlane"), 1, &ground.plane.x);
    glUniform1ui(u("uPlaneWord"), ground.word);
    glUniform1i(u("uPlaneBoxCount"), ground.boxCount);
    glUniform3fv(u("uPlaneBoxLo"), GroundPlane::kMaxBoxes, &ground.boxLo[0].x);
    glUniform3fv(u("uPlaneBoxHi"), GroundPlane::kMaxBoxes, &ground.boxHi[0].x);
    glUniform1fv(u("uPlaneBoxSlack"), GroundPlane::kMaxBoxes, ground.boxSlack.data());
    glUniform1fv(u("uPlaneBoxStretch"), GroundPlane::kMaxBoxes, ground.boxStretch.data());
  };

  const GLuint zero = 0;
  glClearNamedBufferData(buffers_[kCountersBuffer], GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT,
                         &zero);
  statsPixels_ = (end.x - origin.x) * (end.y - origin.y);
  for (GLuint i = 0; i < kCountersBuffer + 1; ++i)
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, buffers_[i]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, buffers_[kVariablesBuffer]);
  if (walkRecordBytes_ > 0) glBindBufferRange(GL_UNIFORM_BUFFER, 0, buffers_[0], 0, walkRecordBytes_);
  glBindImageTexture(0, colorTexture_, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glBindImageTexture(1, surfaceTexture_, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
  glBindImageTexture(2, primaryTexture_, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32UI);
  glBindImageTexture(3, coneTexture_, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32F);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, cullBuffer_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, refineBuffer_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 13, bounceBuffer_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 14, pixelQueueBuffer_);
  if (cameraPass && cameraHitBytes_ < cameraHitBytes) {
    glNamedBufferData(cameraHitBuffer_, static_cast<GLsizeiptr>(cameraHitBytes), nullptr, GL_DYNAMIC_COPY);
    cameraHitBytes_ = cameraHitBytes;
  }
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, cameraHitBuffer_);
  if (shadowPass && shadowHitBytes_ < shadowHitBytes) {
    glNamedBufferData(shadowHitBuffer_, static_cast<GLsizeiptr>(shadowHitBytes), nullptr, GL_DYNAMIC_COPY);
    shadowHitBytes_ = shadowHitBytes;
  }
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, shadowHitBuffer_);
  if (residencyOn_) {
    if (!residencyBuffer_) {
      glCreateBuffers(1, &residencyBuffer_);
      glNamedBufferData(residencyBuffer_, kResidencyWords * sizeof(GLuint), nullptr, GL_DYNAMIC_COPY);
      glClearNamedBufferData(residencyBuffer_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, residencyBuffer_);
  }
  if (grid) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, gridBuffers_[0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, gridBuffers_[1]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, gridBuffers_[2]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, gridBuffers_[3]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, gridBuffers_[4]);
  }

  // Accelerated with AA in the shaded view: edge-adaptive (one ray per pixel, then the 2x2
  // grid where a pixel differs from a neighbour). The naive path traces the grid everywhere.
  // One invocation a pixel of [lo, hi).
  auto dispatchPixels = [&](glm::ivec2 lo, glm::ivec2 hi) {
    glDispatchCompute(static_cast<GLuint>((hi.x - lo.x + workGroup_.x - 1) / workGroup_.x),
                      static_cast<GLuint>((hi.y - lo.y + workGroup_.y - 1) / workGroup_.y), 1);
  };
  // A list that a pass fills and the next dispatches indirectly (the refine list, the bounce
  // queue) made empty: no entry, and a dispatch of (0, 1, 1) work groups.
  auto emptyList = [](unsigned buffer) {
    const GLuint header[kRefineHeaderWords] = {0, 0, 1, 1};
    glNamedBufferSubData(buffer, 0, sizeof header, header);
  };
  if (adaptive) emptyList(refineBuffer_);
  statsAdaptive_ = adaptive;
  renderStartSeconds_ = nowSeconds();
  if (timer_) timer_->begin();
  if (passMarks_) passMarks_->mark(0);
  // Accelerated: the cone pre-pass first, one invocation a tile, for the camera rays' start
  // and their tile's culled subtrees.
  if (prePass) {
    // The image's tiles that hold pixels of the region (tiles are the image's, not the region's).
    const int tilesX = (end.x - 1) / kConeTile - origin.x / kConeTile + 1;
    const int tilesY = (end.y - 1) / kConeTile - origin.y / kConeTile + 1;
    usePass(3);
    glDispatchCompute(static_cast<GLuint>((tilesX + workGroup_.x - 1) / workGroup_.x),
                      static_cast<GLuint>((tilesY + workGroup_.y - 1) / workGroup_.y), 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
  }
  if (passMarks_) passMarks_->mark(1);
  if (bounceQueue) emptyList(bounceBuffer_);
  if (pixelQueue) glClearNamedBufferData(pixelQueueBuffer_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  if (cameraPass) {
    usePass(6);
    dispatchPixels(origin, end);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }
  if (passMarks_) passMarks_->mark(2);
  if (shadowPass) {
    usePass(7);
    dispatchPixels(origin, end);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }
  if (passMarks_) passMarks_->mark(3);
  usePass(adaptive ? 1 : 0);
  dispatchPixels(origin, end);
  if (bounceQueue) {
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_BUFFER_UPDATE_BARRIER_BIT);
    // The pixel queue again, over the queued reflections.
    if (pixelQueue) glClearNamedBufferData(pixelQueueBuffer_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    usePass(5);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, bounceBuffer_);
    glDispatchComputeIndirect(sizeof(GLuint));
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
  }
  if (passMarks_) passMarks_->mark(4);
  if (adaptive) {
    // The pixels that differ from a neighbour into the refine list (pass 4), then their 2x2
    // grids, four invocations a pixel (pass 2), as many work groups as the list filled.
    // NOTE: measured against one dispatch over the whole image that skipped the flat pixels:
    // see docs/performance.md.
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    usePass(4);
    dispatchPixels(testOrigin, testEnd);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    if (passMarks_) passMarks_->mark(5);
    // The pixel queue again, over the refine list's pixels, each with its four samples.
    if (pixelQueue) glClearNamedBufferData(pixelQueueBuffer_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    usePass(2);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, refineBuffer_);
    glDispatchComputeIndirect(sizeof(GLuint));
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
  }
  if (passMarks_) {
    if (!adaptive) passMarks_->mark(5);
    passMarks_->mark(6);
  }
  if (timer_) timer_->end();
  timed_ = timer_ != nullptr;
  if (refineView) {
    // After the frame's time: the rows this region's refine list decided, each row once.
    if (!refineViewProgram_)
      refineViewProgram_ = std::make_unique<gpu::Program>(gpu::Program::compute(
          "refine_view.comp.glsl", std::string(gpu::embeddedShader("refine_view.comp.glsl"))));
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glUseProgram(refineViewProgram_->id());
    glUniform2i(refineViewProgram_->uniform("uRowsOrigin"), testOrigin.x, testOrigin.y);
    glUniform2i(refineViewProgram_->uniform("uRowsEnd"), testEnd.x, testEnd.y);
    glBindImageTexture(0, colorTexture_, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
    if (testEnd.x > testOrigin.x && testEnd.y > testOrigin.y)
      glDispatchCompute(static_cast<GLuint>((testEnd.x - testOrigin.x + 7) / 8),
                        static_cast<GLuint>((testEnd.y - testOrigin.y + 7) / 8), 1);
  }
  // Make the image visible to readback and to the present pass's sampler, the counters to
  // the copy for lastStats().
  glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                  GL_BUFFER_UPDATE_BARRIER_BIT);
  if (!statsDirect_) {
    glCopyNamedBufferSubData(buffers_[kCountersBuffer], statsBuffer_, 0, 0, kCounterWords * sizeof(GLuint));
    if (adaptive) glCopyNamedBufferSubData(refineBuffer_, statsBuffer_, 0, kCounterWords * sizeof(GLuint), sizeof(GLuint));
  }
  gpu::checkGlError("raymarch dispatch", __FILE__, __LINE__);
}

FrameStats Renderer::lastStats() const {
  if (statsPixels_ == 0) return {};
  GLuint words[kCounterWords + 1] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  if (statsDirect_) {  // RAYMARCH_STATS_COPY=off: as before the copy
    glGetNamedBufferSubData(buffers_[kCountersBuffer], 0, kCounterWords * sizeof(GLuint), words);
    if (statsAdaptive_) glGetNamedBufferSubData(refineBuffer_, 0, sizeof(GLuint), &words[kCounterWords]);
  } else {
    glGetNamedBufferSubData(statsBuffer_, 0, sizeof(words), words);
  }
  gpu::checkGlError("glGetNamedBufferSubData", __FILE__, __LINE__);
  auto wide = [&](int low) { return words[low] + words[low + 1] * 4294967296.0; };
  const GLuint refined = statsAdaptive_ ? words[kCounterWords] : 0;
  return {wide(0) / statsPixels_, wide(2) / statsPixels_, wide(4) / statsPixels_, wide(6), static_cast<double>(refined)};
}

std::vector<std::vector<int>> Renderer::residency() {
  std::vector<std::vector<int>> most(kResidencyPasses);
  if (!residencyBuffer_) return most;
  // Through a copy, as the frame counters (lastStats): a buffer that the CPU reads is one the
  // driver moves to host memory, where the next frames' atomics would then go.
  std::vector<GLuint> words(kResidencyWords);
  const GLsizeiptr bytes = static_cast<GLsizeiptr>(words.size() * sizeof(GLuint));
  if (!residencyReadBuffer_) {
    glCreateBuffers(1, &residencyReadBuffer_);
    glNamedBufferData(residencyReadBuffer_, bytes, nullptr, GL_STREAM_READ);
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glCopyNamedBufferSubData(residencyBuffer_, residencyReadBuffer_, 0, 0, bytes);
  glGetNamedBufferSubData(residencyReadBuffer_, 0, bytes, words.data());
  for (int pass = 0; pass < kResidencyPasses; ++pass)
    for (int sm = 0; sm < kResidencySms; ++sm)
      if (const GLuint w = words[static_cast<size_t>((pass * 2 + 1) * kResidencySms + sm)]; w > 0)
        most[static_cast<size_t>(pass)].push_back(static_cast<int>(w));
  const size_t simd = static_cast<size_t>(kResidencyWords - kResidencySimdWords);
  for (size_t i = 0; i < gridSimd_.size(); ++i)
    gridSimd_[i] = words[simd + 2 * i] + words[simd + 2 * i + 1] * 4294967296.0;
  const GLuint zero = 0;
  glClearNamedBufferData(residencyBuffer_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
  return most;
}

double Renderer::lastGpuMs() const { return timed_ ? timer_->resultMs() : -1.0; }

PassTimes Renderer::lastPassTimes() const {
  if (!timed_) return {};
  const std::vector<double> ms = passMarks_->intervalsMs();
  // Marks: start, cone pre-pass, camera pass, shadow pass, image pass, refine list, refine pass.
  return {ms[0], ms[1] + ms[2] + ms[3], ms[4] + ms[5], ms[4], ms[1], ms[2]};
}

double Renderer::finishMs() const {
  glFinish();
  return (nowSeconds() - renderStartSeconds_) * 1000.0;
}

std::vector<float> Renderer::readTexture(unsigned texture) const {
  std::vector<float> pixels(static_cast<size_t>(width_) * height_ * 4);
  glGetTextureImage(texture, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(pixels.size() * sizeof(float)),
                    pixels.data());
  gpu::checkGlError("glGetTextureImage", __FILE__, __LINE__);
  return pixels;
}

std::vector<float> Renderer::readConeStart() const {
  const int w = (width_ + kConeTile - 1) / kConeTile, h = (height_ + kConeTile - 1) / kConeTile;
  std::vector<float> tiles(static_cast<size_t>(w) * h);
  glGetTextureImage(coneTexture_, 0, GL_RED, GL_FLOAT, static_cast<GLsizei>(tiles.size() * sizeof(float)),
                    tiles.data());
  gpu::checkGlError("glGetTextureImage", __FILE__, __LINE__);
  return tiles;
}

std::vector<std::vector<unsigned>> Renderer::readTileCulls() const {
  const size_t tiles =
      static_cast<size_t>((width_ + kConeTile - 1) / kConeTile) * ((height_ + kConeTile - 1) / kConeTile);
  std::vector<GLuint> words(tiles * kTileSlotWords);
  glGetNamedBufferSubData(cullBuffer_, 0, static_cast<GLsizeiptr>(words.size() * sizeof(GLuint)), words.data());
  gpu::checkGlError("glGetNamedBufferSubData", __FILE__, __LINE__);
  std::vector<std::vector<unsigned>> lists(tiles);
  for (size_t i = 0; i < tiles; ++i) {
    const GLuint* slot = &words[i * kTileSlotWords];  // count, pre-pass evaluations, indices
    lists[i].assign(slot + 2, slot + 2 + std::min<GLuint>(slot[0], kCullCapacity));
  }
  return lists;
}

std::vector<float> Renderer::readColor() const { return readTexture(colorTexture_); }
std::vector<float> Renderer::readSurface() const { return readTexture(surfaceTexture_); }

glm::vec4 Renderer::surfaceAt(int x, int y) const {
  glm::vec4 value(0.0f, 0.0f, 0.0f, -1.0f);
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return value;
  glGetTextureSubImage(surfaceTexture_, 0, x, y, 0, 1, 1, 1, GL_RGBA, GL_FLOAT, sizeof value, &value.x);
  return value;
}

std::vector<Renderer::PrimarySample> Renderer::readPrimary() const {
  std::vector<std::uint32_t> texels(static_cast<size_t>(width_) * height_ * 4);
  glGetTextureImage(primaryTexture_, 0, GL_RGBA_INTEGER, GL_UNSIGNED_INT,
                    static_cast<GLsizei>(texels.size() * sizeof(std::uint32_t)), texels.data());
  gpu::checkGlError("glGetTextureImage", __FILE__, __LINE__);
  auto snorm = [](std::uint32_t bits) { return std::clamp(static_cast<std::int16_t>(bits) / 32767.0f, -1.0f, 1.0f); };
  auto sides = [](float x, float y) { return glm::vec2(x >= 0.0f ? 1.0f : -1.0f, y >= 0.0f ? 1.0f : -1.0f); };
  std::vector<PrimarySample> samples(texels.size() / 4);
  for (size_t i = 0; i < samples.size(); ++i) {
    const std::uint32_t* texel = &texels[i * 4];
    PrimarySample& s = samples[i];
    s.t = std::bit_cast<float>(texel[0]);
    s.id = std::bit_cast<float>(texel[1]);
    const glm::vec2 e(snorm(texel[2] & 0xffffu), snorm(texel[2] >> 16));
    glm::vec3 n(e, 1.0f - std::abs(e.x) - std::abs(e.y));
    if (n.z < 0.0f) n = glm::vec3((1.0f - glm::abs(glm::vec2(n.y, n.x))) * sides(e.x, e.y), n.z);
    s.normal = glm::normalize(n);
    const float unit = std::ldexp(1.0f, static_cast<int>(texel[3] >> 27) - 24);
    s.color = glm::vec3(texel[3] & 511u, (texel[3] >> 9) & 511u, (texel[3] >> 18) & 511u) * unit;
  }
  return samples;
}

void Renderer::fillOutputs(float value) {
  const float rgba[4] = {value, value, value, value};
  glClearTexImage(colorTexture_, 0, GL_RGBA, GL_FLOAT, rgba);
  glClearTexImage(surfaceTexture_, 0, GL_RGBA, GL_FLOAT, rgba);
}

}  // namespace raymarch::render
