// Render settings: step limits, epsilons, shadows, anti-aliasing, reflections.
//
//   raymarch::render::RenderSettings settings;  // the reference design's look
//   settings.bounces = 2;
//   settings.supersample = false;
//
// Defaults are the reference (thesis) design's values; a scene's "render" block and the
// command line override them.
#pragma once

namespace raymarch::render {

enum class ShadowMode { Soft, Hard };

struct RenderSettings {
  int maxSteps = 512;
  float hitEpsilon = 1e-6f;  // relative: a hit when d < hitEpsilon * t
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
};

inline constexpr int kMaxBounces = 5;

}  // namespace raymarch::render
