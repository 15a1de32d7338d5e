// Render settings: step limits, epsilons, shadows, anti-aliasing, reflections, debug views.
//
//   raymarch::render::RenderSettings settings;  // the reference design's look
//   settings.bounces = 2;
//   settings.view = raymarch::render::parseDebugView("steps").value();  // a heat map
//
// Defaults are the reference (thesis) design's values; a scene's "render" block and the
// command line override them.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <string_view>

namespace raymarch::render {

enum class ShadowMode { Soft, Hard };

// What the colour image shows. Shaded is the picture; the others explain it and are written
// linear, without the gamma encoding. Every view traces the same rays (so the frame
// statistics never depend on the view); a miss is black except in Steps and Cost.
//   Normals:  normal * 0.5 + 0.5 of the first camera ray's hit.
//   Depth:    grey 1 - log(1 + t) / log(1 + maxDistance) of the first camera ray's hit.
//   Steps:    heatmapColor(steps / heatmapFullScale), steps the sphere-tracing steps of the
//             camera rays (mean over the pixel's rays; with 2x2 AA, 4 of them).
//   ObjectId: objectIdColor(index of the nearest primitive's node record) at the first
//             camera ray's hit.
//   Shadow:   grey = the first light's shadow factor at the first camera ray's hit (1 lit,
//             `umbra` in the umbra; 1 where the scene has no light).
//   Cost:     heatmapColor(evaluations / heatmapFullScale), evaluations the scene-distance
//             calls of the whole pixel (all its rays: camera, normals, shadows, reflections).
//   Refine:   the shaded frame, in colour where edge-adaptive AA gave the pixel the 2x2 grid
//             (its refine list), elsewhere grey (refineViewGrey of the shaded colour). Nothing
//             is refined where adaptive AA is not in the frame (AA off, the naive mode).
// "The first camera ray" is the pixel's only ray without AA, its (0.25, 0.25) sample with AA.
enum class DebugView { Shaded, Normals, Depth, Steps, ObjectId, Shadow, Cost, Refine };

inline constexpr DebugView kDebugViews[] = {DebugView::Shaded,   DebugView::Normals, DebugView::Depth,
                                            DebugView::Steps,    DebugView::ObjectId, DebugView::Shadow,
                                            DebugView::Cost,     DebugView::Refine};

// The Refine view's grey for a pixel that took one ray: its shaded (gamma-encoded) colour's
// luminance (Rec. 709 weights) times this (keep in sync with shaders/refine_view.comp.glsl).
inline constexpr float kRefineViewGrey = 0.4f;
glm::vec3 refineViewGrey(glm::vec3 shaded);

// The Cost heat map's full scale is this many scene evaluations per step of the Steps one.
inline constexpr int kCostEvaluationsPerStep = 8;

// The default of RenderSettings::hitFootprint.
inline constexpr float kFootprintHitShare = 0.25f;

struct RenderSettings {
  int maxSteps = 512;
  float hitEpsilon = 1e-6f;  // relative: a hit when d < hitEpsilon * t
  // The accelerated mode's camera rays (Acceleration::footprintHit) also hit where d is below
  // this share of the angle between neighbouring samples times t; 0: hitEpsilon alone.
  float hitFootprint = kFootprintHitShare;
  float maxDistance = 400.0f;
  int reflectionMaxSteps = 256;
  float reflectionMaxDistance = 200.0f;
  ShadowMode shadows = ShadowMode::Soft;
  float shadowK = 24.0f;
  int shadowMaxSteps = 64;
  float shadowOffset = 0.02f;  // along the normal, also the reflection ray's offset
  float umbra = 0.05f;         // light factor inside the umbra
  float normalEpsilon = 0.001f;
  bool supersample = true;     // 2x2 grid per pixel
  int bounces = 1;             // reflections, 0 to kMaxBounces
  float gamma = 2.2f;
  DebugView view = DebugView::Shaded;
  // Steps that the Steps heat map shows as red (Cost: kCostEvaluationsPerStep times as many
  // evaluations); 0 means maxSteps. Lower it to see contrast where rays need few steps.
  int heatmapMaxSteps = 0;
};

inline constexpr int kMaxBounces = 5;

// "shaded", "normals", "depth", "steps", "object-id", "shadow", "cost", "refine".
const char* debugViewName(DebugView view);
// The view of one of the names above (exact, lower case), or nullopt.
std::optional<DebugView> parseDebugView(std::string_view name);

// The count the view's heat map shows as red: steps for Steps, scene evaluations for Cost;
// 0 for the views without a heat map.
int heatmapFullScale(const RenderSettings& settings, DebugView view);

// The heat maps' colour (linear RGB, written as is) for x in [0, 1], clamped: piecewise
// linear through blue (0,0,1) at 0, cyan (0,1,1) at 0.25, green (0,1,0) at 0.5,
// yellow (1,1,0) at 0.75 and red (1,0,0) at 1. The same ramp as the shader's heatmap().
glm::vec3 heatmapColor(float x);

// The ObjectId view's colour of a node record: each channel 0.25 + 0.75 * one byte of a
// 32-bit integer hash of the index (never black, which is the sky). The shader's too.
glm::vec3 objectIdColor(std::uint32_t nodeIndex);

}  // namespace raymarch::render
