#version 450 core
#extension GL_ARB_shader_group_vote : enable
#ifdef SDF_RESIDENCY
#extension GL_NV_shader_thread_group : enable
#endif
// raymarch: sphere tracing of a flattened SDF scene tree, classic Phong shading.
//
// The scene arrives in storage buffers (see src/render/gpu_scene.h for the C++ side):
// nodes[] (binding 0, declared with the distance functions in sdf.lib.glsl) is the scene
// tree in postfix order. Changing a number in the scene only rewrites the buffers; the shader never needs
// recompiling for it.
//
// Debug views (uDebugView) trace exactly the rays of the shaded picture and only replace the
// colour written, linear and without gamma; src/render/settings.h documents each mapping.
// Every invocation counts its camera-ray steps and scene evaluations into the frame
// counters (binding 3) through one shared-memory sum per work group.

#ifndef LOCAL_SIZE_X
#define LOCAL_SIZE_X 8
#endif
#ifndef LOCAL_SIZE_Y
#define LOCAL_SIZE_Y 4
#endif

layout(local_size_x = LOCAL_SIZE_X, local_size_y = LOCAL_SIZE_Y) in;

layout(rgba32f, binding = 0) uniform writeonly image2D uColor;
// xyz: world normal of the first hit, w: ray distance t (-1 where the ray missed). Read by
// the refine pass.
layout(rgba32f, binding = 1) uniform image2D uSurface;
// Edge-adaptive anti-aliasing (render::Renderer, accelerated mode): the primary pass writes
// one centre ray's sample here, all that the refine list compares in one texel (packPrimary),
// the refine list reads it and the refine pass traces the 2x2 grid only where a pixel differs
// from a neighbour.
layout(rgba32ui, binding = 2) uniform uimage2D uPrimary;
// Accelerated: the cone pre-pass's safe starting distance of each tile's camera rays (pass 3
// writes it, one invocation a tile). Tiles are CONE_TILE x CONE_TILE pixels of the image (not
// of the region), so a still rendered in bands gets the same tiles as one dispatch.
layout(r32f, binding = 3) uniform image2D uConeStart;
uniform int uUseConeStart;  // 1: camera rays start at their tile's distance
uniform int uUseTileCulls;  // 1: the pre-pass lists culled subtrees, camera rays skip them
uniform int uPrePass;       // 1: the pre-pass ran for this frame
// 0: the whole image as set (the naive path), 1: primary, 2: refine (the list's samples),
// 3: cone, 4: the refine list (the pixels that get the 2x2 grid), 5: the bounce queue's rays,
// 6: the camera rays' march alone (the camera pass, before pass 0 or 1: CameraHits below),
// 7: the camera hits' normals and first light's shadow rays (the shadow pass, after pass 6:
// ShadowHits below)
uniform int uPass;
// PASS_ONLY (render::Renderer's pass programs, RAYMARCH_PASS_PROGRAMS=on): a program of that
// pass alone, the others' branches folded away, so that its registers are its own pass's.
#ifdef PASS_ONLY
#define PASS PASS_ONLY
#else
#define PASS uPass
#endif
// The camera pass's own program: the march alone (MARCH_ONLY below), whose rays all but never
// take the members' BVH (soft shadows' rays do), so its stack there is a local array, not
// shared memory (a group's 3.5 KiB of it held the generated scenes' image pass to 12 groups an
// SM, docs/performance.md).
#if defined(PASS_ONLY) && PASS_ONLY == 6 && !defined(SDF_LOCAL_BVH_STACK)
#define SDF_LOCAL_BVH_STACK
#endif
// The shadow pass's own program: the chain from the camera hit to its first light's shadow,
// the march's steps and the shading after the shadow compiled out.
// (SDF_SHADOW_PASS_LOCAL_STACK, RAYMARCH_SHADOW_PASS=local: its BVH stack a local array, a probe.)
#if defined(PASS_ONLY) && PASS_ONLY == 7
#define SHADOW_ONLY_CODE
#define MARCH_STEPS false
#if defined(SDF_SHADOW_PASS_LOCAL_STACK) && !defined(SDF_LOCAL_BVH_STACK)
#define SDF_LOCAL_BVH_STACK
#endif
#else
#define MARCH_STEPS true
#endif
const int CONE_TILE = 8;
// A tile whose cone reaches uMaxDistance without touching a surface: its rays all miss.
const float CONE_ALL_MISS = 3.0e38;

// Debug views: keep in sync with render::DebugView in src/render/settings.h.
const int VIEW_SHADED = 0;
const int VIEW_NORMALS = 1;
const int VIEW_DEPTH = 2;
const int VIEW_STEPS = 3;
const int VIEW_OBJECT_ID = 4;
const int VIEW_SHADOW = 5;
const int VIEW_COST = 6;

struct Material {
  vec4 color;     // rgb, a: reflectivity (0: matte)
  vec4 pattern;   // x: PATTERN_*, y: size, z: specular scale, w: shininess (< 0: the light's)
  vec4 colorB;    // second pattern colour, w: stripes axis (0 x, 1 y, 2 z)
};

// Keep in sync with scene::PatternType.
const float PATTERN_CHECKER = 1.0;
const float PATTERN_STRIPES = 2.0;
const float PATTERN_RINGS = 3.0;
const float PATTERN_NOISE = 4.0;

struct PointLight {
  vec4 position;      // xyz; w: 1 point, 0 directional (xyz: unit vector towards the light)
  vec4 color;         // rgb: colour times intensity, a: diffuse strength
  vec4 ambient;       // rgb
  vec4 specular;      // x: strength, y: exponent
  vec4 attenuation;   // x: constant, y: linear, z: quadratic
};

layout(std430, binding = 1) readonly buffer Materials { Material materials[]; };
layout(std430, binding = 2) readonly buffer Lights { PointLight lights[]; };
// Frame counters as 64-bit (low, high) word pairs, zeroed by the renderer before each
// dispatch: [0..1] camera-ray sphere-tracing steps, [2..3] scene evaluations, [4..5]
// primitive evaluations, [6..7] pixels whose chain was cut short (gChainCut).
layout(std430, binding = 3) buffer FrameCounters { uint frameCounters[8]; };
// Edge-adaptive AA's refine list (render::Renderer, cleared before pass 4): pass 4 appends
// each pixel that gets the 2x2 grid (x | y << 16) and raises the refine pass's work group
// count, which the renderer dispatches indirectly (refineGroups: x, y, z; uMaxGroupsX). Pass 2 then traces
// one sample an invocation, four neighbouring invocations a pixel, so that a SIMD group holds
// only pixels that refine, and those coherently.
layout(std430, binding = 12) buffer RefineList {
  uint refineCount;
  uint refineGroups[3];
  uint refinePixels[];
};
const uint GROUP_INVOCATIONS = uint(LOCAL_SIZE_X * LOCAL_SIZE_Y);
// The bounce queue (render::Acceleration::bounceQueue, cleared before pass 0 or 1): a camera
// ray of pass 0 or 1 whose first hit reflects ends there and appends its reflection, which
// pass 5 traces one an invocation (dispatched indirectly, as the refine pass: bounceGroups).
// Its SIMD group then no longer waits on the longer chains of its reflecting pixels, and the
// reflections run side by side with each other.
struct BounceRay {
  vec3 origin;  // the reflection ray's origin
  uint demod;   // the first hit's FirstHit::demod
  vec4 dir;     // xyz: its direction; w: the chain's weight (the first hit's reflectivity)
  vec3 lit;     // the first hit's colour (radiance's `color` and `previous` there)
  uint pixel;   // x | y << 16
  uint skip;    // the member the reflection leaves (the source skip: gSkipMember; none: 0xffffffff)
};
layout(std430, binding = 13) buffer BounceQueue {
  uint bounceCount;
  uint bounceGroups[3];
  BounceRay bounceRays[];
};
uniform int uDeferBounces;      // 1: camera rays of passes 0 and 1 queue their first reflection
uniform uint uBounceCapacity;   // bounceRays' length; a ray past it reflects in place
// The indirect passes' (refine, bounce) work groups in a row, at most the driver's maximum
// count in x (65 535 on llvmpipe): more fill further rows (refineGroups[1], bounceGroups[1]).
uniform uint uMaxGroupsX;
// Whether this invocation's chain queues its reflection (one camera ray a pixel, shaded).
// NOTE: constant where the renderer never queues (SDF_NO_BOUNCE_QUEUE, SDF_NO_PIXEL_QUEUE), so
// that the compiler drops the queues' code.
#ifdef SDF_NO_BOUNCE_QUEUE
const bool gDeferBounce = false;
#else
bool gDeferBounce = false;
#endif
uint gPixelWord = 0u;
// The pixel queue (render::Acceleration::pixelQueue, zeroed before pass 0 or 1 and before
// pass 2): where camera rays are one a pixel in the shaded view, an invocation takes pixels
// one after the other from the region's count (8x4 blocks in order, so that invocations
// taking theirs together get neighbours) and starts the next pixel's chain as soon as one
// ends, inside radiance's loop: a SIMD group no longer waits at each pixel for its longest
// chain. In the refine pass it takes the refine list's pixels so, each with its four samples
// one after the other (summed in the order of the shared-memory sum without the queue), and
// in pass 5 the bounce queue's reflections (zeroed before pass 5 too).
layout(std430, binding = 14) buffer PixelQueue { uint pixelNext; };
uniform int uPixelQueue;
// Pixels one invocation takes at most (0: no limit). NOTE: llvmpipe ends an invocation's
// loops after 65 535 iterations in all (gChainCut); the renderer sets 2 there.
uniform int uPixelQueueCap;
// 1: the refine pass takes the queue too. NOTE: 0 on llvmpipe (its loop limit): a refine
// pixel's four samples, two bounces each, in one invocation cut 8 to 11 pixels of the
// 100 000-primitive generated scene at 192x108 short, a different few from frame to frame,
// against none with four invocations a pixel.
uniform int uQueueRefine;
#ifdef SDF_NO_PIXEL_QUEUE
const bool gPixelQueue = false;
#else
bool gPixelQueue = false;
#endif
ivec2 gPixel = ivec2(0);     // the queue's pixel that the chain traces now
uint gQueuedSteps = 0u;      // the camera-ray steps of this invocation's queued pixels
int gQueuedPixels = 0;
int gQueueSamples = 1;       // chains a queued pixel (4 in the refine pass)
BounceRay gResume = BounceRay(vec3(0.0), 0u, vec4(0.0), vec3(0.0), 0u, 0xffffffffu);  // pass 5: the queue's reflection
int gSample = 0;             // the one traced now
vec3 gSampleSum = vec3(0.0);

uniform ivec2 uResolution;
uniform ivec2 uRegionOrigin;   // the pixels this dispatch writes: [origin, end)
uniform ivec2 uRegionEnd;
// Pass 4: the pixels whose refine decision this dispatch takes, [origin, end): the region's,
// but in a frame rendered in bands (from the bottom) the row below the band instead of its top
// row, whose neighbours above are the next band's (render::Renderer::render).
uniform ivec2 uTestOrigin;
uniform ivec2 uTestEnd;
uniform int uLightCount;
uniform vec3 uCameraPosition;
uniform vec3 uCameraRight;
uniform vec3 uCameraUp;
uniform vec3 uCameraForward;   // already scaled by the focal length
uniform vec3 uSkyColor;
uniform vec3 uSkyGradient;     // sky = uSkyColor + uSkyGradient * dir.y
uniform int uMaxSteps;
uniform float uHitEpsilon;     // relative: a hit when d < uHitEpsilon * t
// The footprint hit test (render::Acceleration::footprintHit): share * 2 / (min(width, height)
// f^3), f the focal length; 0 where off (the naive mode). See marchEpsilon.
uniform float uFootprintHit;
// Reflections' footprint hit test: a share of the smallest angle between neighbouring samples
// in the image (at its corners); 0 where off. See marchEpsilon.
uniform float uFootprintBounce;
uniform float uMaxDistance;
uniform int uReflectionMaxSteps;
uniform float uReflectionMaxDistance;
uniform int uSoftShadows;      // 1 soft, 0 hard
uniform float uShadowK;
uniform int uShadowMaxSteps;
uniform float uShadowOffset;
uniform float uUmbra;
uniform int uUmbraExit;        // 1: a soft-shadow ray ends once res <= uUmbra, and none is traced
                               // where the light adds nothing it scales (lightUnseen; accelerated)
uniform float uNormalEpsilon;
uniform int uBounces;
uniform int uSupersample;      // 1: 2x2 grid per pixel
uniform float uInvGamma;
uniform int uDebugView;          // VIEW_*
// The alpha that the refine pass writes: 1, or 2 for the Refine view (render::DebugView::Refine,
// which is VIEW_SHADED here), whose pass (shaders/refine_view.comp.glsl) reads it as the mark.
uniform float uRefinedAlpha;
uniform float uStepsFullScale;   // steps the Steps heat map shows as red
uniform float uCostFullScale;    // scene evaluations the Cost heat map shows as red

// Scene evaluations (sceneDistance calls) of this invocation's pixel so far.
uint gEvaluations = 0u;
// Whether a camera ray's chain left radiance's loop without an end: only where the driver
// cut the loop short (llvmpipe ends every loop of an invocation after 65 535 iterations in
// all, LP_MAX_TGSI_LOOP_ITERATIONS); the pixel's colour is then wrong.
bool gChainCut = false;

// The group votes enabled above, for sdf.lib.glsl (which the point evaluator's kernel also
// includes, without them).
#ifdef GL_ARB_shader_group_vote
#define SDF_GROUP_VOTE
#endif
#include "scene.lib.glsl"
#include "sdf.lib.glsl"

// The scene distance (sdf.lib.glsl), counted for the Cost view.
float sceneDistance(vec3 p, out uint material, out uint object) {
  ++gEvaluations;
  return sdfSceneDistance(p, material, object);
}


float sceneDistance(vec3 p) {
  uint unusedMaterial, unusedObject;
  return sceneDistance(p, unusedMaterial, unusedObject);
}

// A march's hit tolerance, relative (a hit where d < it * t): the scene's uHitEpsilon, or for
// a camera ray (bounce 0) with the footprint hit test a share of the angle between its
// neighbouring samples (the 2x2 grid's in pass 2 and where pass 0 traces it, else a pixel's)
// where that is larger. That angle is the image plane's sample spacing times
// f / |uv R + uv U + F|^2 = dot(dir, F)^2 / f^3 (across the radial direction, the smaller
// one), F = uCameraForward, |F| = f: within it the pixel cannot tell the ray from a hit.
// A reflection's cone is at least the camera ray's angle wide where it leaves a flat or convex
// mirror (its apex behind the mirror), so a share of the image's smallest angle holds there.
float marchEpsilon(int bounce, vec3 dir) {
  if (bounce != 0) return max(uHitEpsilon, uFootprintBounce);
  float share = PASS == 2 || (PASS == 0 && uSupersample == 1) ? 0.5 : 1.0;
  float c = dot(dir, uCameraForward);
  return max(uHitEpsilon, uFootprintHit * share * c * c);
}

// Cone marching (after Fuller's cone tracing of SDF scenes): the axis of a cone from the
// camera that holds every ray of the tile (sin of the half-angle, as a chord: |dir - axis|
// <= spread) advances while no surface can come within the cone. At axis distance t the
// rays' points lie within t * spread of the axis point, so with d the distance there, every
// ray is free of surfaces up to t + (d - t * spread) / (1 + spread). Stops where the cone's
// cross-section nearly touches (d < 1.25 t spread): that t is a safe start for all of them.
// At most CONE_MAX_STEPS steps where defined (RAYMARCH_CONE_STEPS): the t reached is a safe
// start at any step, and a tile whose cone grazes a surface (the far floor, a silhouette)
// otherwise steps on to uMaxSteps, the pre-pass's slowest invocations.
float coneStart(vec3 origin, vec3 axis, float spread) {
  float t = 0.0;
#ifdef CONE_MAX_STEPS
  int steps = min(uMaxSteps, CONE_MAX_STEPS);
#else
  int steps = uMaxSteps;
#endif
  for (int i = 0; i < steps; ++i) {
    float d = sceneDistance(origin + axis * t);
    if (d < 1.25 * t * spread + uHitEpsilon * t) return t;
    t += (d - t * spread) / (1.0 + spread);
    if (t > uMaxDistance) return CONE_ALL_MISS;
  }
  return t;
}

// Hash of a lattice point to [0, 1) (integer lowbias32 of the three coordinates).
float latticeHash(vec3 cell) {
  uvec3 c = uvec3(ivec3(cell));
  uint h = c.x * 0x8da6b343u ^ c.y * 0xd8163841u ^ c.z * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return float(h >> 8) / 16777216.0;
}

// Smooth 3D value noise in [0, 1]: trilinear over hashed lattice values, quintic fade.
float valueNoise(vec3 p) {
  vec3 cell = floor(p);
  vec3 f = p - cell;
  vec3 w = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
  float x00 = mix(latticeHash(cell), latticeHash(cell + vec3(1, 0, 0)), w.x);
  float x10 = mix(latticeHash(cell + vec3(0, 1, 0)), latticeHash(cell + vec3(1, 1, 0)), w.x);
  float x01 = mix(latticeHash(cell + vec3(0, 0, 1)), latticeHash(cell + vec3(1, 0, 1)), w.x);
  float x11 = mix(latticeHash(cell + vec3(0, 1, 1)), latticeHash(cell + vec3(1, 1, 1)), w.x);
  return mix(mix(x00, x10, w.y), mix(x01, x11, w.y), w.z);
}

// The square wave of the two-colour patterns, +1 in even cells and -1 in odd ones, at u (in
// cells), box-filtered over a width w (in cells): its integral is the triangle wave
// T(u) = 1 - |mod(u, 2) - 1|, so its mean over the box is (T(u + w/2) - T(u - w/2)) / w. The
// wave itself where w is under a thousandth of a cell (a reflected ray's point sample, or a
// surface seen head-on along that axis).
// `radial`: u is a radius, the wave mirrored at 0 (its integral odd: sign(u) T(|u|)), so that
// a box reaching past the centre is the first colour's on both sides.
float squareIntegral(float u) { return 1.0 - abs(mod(u, 2.0) - 1.0); }
float filteredSquare(float u, float w, bool radial) {
  if (!(w > 1e-3)) return mod(floor(u), 2.0) < 0.5 ? 1.0 : -1.0;
  if (w > 1e6) return 0.0;
  float a = u - 0.5 * w, b = u + 0.5 * w;
  float below = radial && a < 0.0 ? -squareIntegral(-a) : squareIntegral(a);
  return (squareIntegral(b) - below) / w;
}

// A material's colour at p, its pattern box-filtered over `width` (a box along the world axes,
// cameraFootprint; 0: a point sample). Checker, stripes and rings are
// mixes of the two colours by the filtered square waves (the checker's, of three axes, a
// product: the box is the product of its axes); noise is point-sampled (its minified pixels
// get the 2x2 grid, patternMinified).
// The two-colour patterns' wave at p (checker, stripes, rings; 1 in the first colour's cells,
// -1 in the second's, between where filtered): the colour is mix(second, first, 0.5 + 0.5 s),
// linear in s, so that a mean of colours is the colour of the mean wave (surfaceAlbedo).
float patternWave(Material m, vec3 p, vec3 width) {
  float type = m.pattern.x;
  vec3 u = p / m.pattern.y, w = width / m.pattern.y;
  if (type == PATTERN_CHECKER) return filteredSquare(u.x, w.x, false) * filteredSquare(u.y, w.y, false) * filteredSquare(u.z, w.z, false);
  if (type == PATTERN_STRIPES) {
    int axis = int(m.colorB.w);
    return filteredSquare(u[axis], w[axis], false);
  }
  // Rings: the radius's width, the box's spread along the radial direction in the xz plane.
  float r = length(u.xz);
  float wr = r > 0.0 ? length(u.xz * w.xz) / r : max(w.x, w.z);
  return filteredSquare(r, wr, true);
}

vec3 waveColor(Material m, float s) { return mix(m.colorB.rgb, m.color.rgb, 0.5 + 0.5 * s); }

vec3 albedo(Material m, vec3 p, vec3 width) {
  float type = m.pattern.x;
  if (type == PATTERN_NOISE) {
    // Three octaves, weights 1/2, 1/4, 1/8 renormalised.
    vec3 q = p / m.pattern.y;
    float n = (4.0 * valueNoise(q) + 2.0 * valueNoise(2.03 * q + 17.1) + valueNoise(4.01 * q + 31.7)) / 7.0;
    return mix(m.color.rgb, m.colorB.rgb, smoothstep(0.25, 0.75, n));
  }
  if (type == PATTERN_CHECKER || type == PATTERN_STRIPES || type == PATTERN_RINGS) return waveColor(m, patternWave(m, p, width));
  return m.color.rgb;
}

// A light as seen from p: the unit vector towards it, its distance (uMaxDistance for a
// directional light) and its attenuation there.
void lightGeometry(PointLight light, vec3 p, out vec3 l, out float distance, out float attenuation) {
  bool directional = light.position.w == 0.0;
  vec3 toLight = directional ? light.position.xyz : light.position.xyz - p;
  distance = directional ? uMaxDistance : length(toLight);
  l = directional ? toLight : toLight / distance;
  attenuation = directional ? 1.0
                            : 1.0 / (light.attenuation.x + light.attenuation.y * distance +
                                     light.attenuation.z * distance * distance);
}

// Phong's two terms that the shadow factor scales, at a hit (normal n, view direction viewDir,
// the direction l to the light): the diffuse share and the specular one.
vec2 phongTerms(PointLight light, vec3 n, vec3 l, vec3 viewDir, Material m) {
  float diffuse = light.color.a * max(dot(n, l), 0.0);
  float shininess = m.pattern.w < 0.0 ? light.specular.y : m.pattern.w;
  float specular = m.pattern.z * light.specular.x * pow(max(dot(reflect(-l, n), -viewDir), 0.0), shininess);
  return vec2(diffuse, specular);
}

// Phong: one light's share of the colour at p (normal n, albedo base), its shadow factor given.
// `onAlbedo` gets the part that the albedo scales added (ambient and diffuse light).
vec3 lightShare(PointLight light, vec3 p, vec3 n, vec3 viewDir, Material m, vec3 base, float shadow, inout vec3 onAlbedo) {
  vec3 l;
  float distance, attenuation;
  lightGeometry(light, p, l, distance, attenuation);
  vec2 terms = phongTerms(light, n, l, viewDir, m);
  onAlbedo += attenuation * (light.ambient.rgb + shadow * light.color.rgb * terms.x);
  return attenuation * (light.ambient.rgb * base + shadow * light.color.rgb * (terms.x * base + terms.y));
}

// Whether light `light` adds nothing that its shadow factor scales at a hit: both Phong terms
// zero (the surface faces away from it and shows no highlight of it), so that lightShare is
// the same for any shadow factor.
bool lightUnseen(PointLight light, vec3 n, vec3 l, vec3 viewDir, Material m) {
  return phongTerms(light, n, l, viewDir, m) == vec2(0.0);
}

// The albedo at a hit. The pattern is read a thousandth of a cell inside the surface: a hit
// point on a cell boundary (a checker floor at y = 0) lands within the hit tolerance on
// either side of it, and the cell would flip from pixel to pixel with the driver's rounding.
// A camera ray's (`filtered`, its footprint's differentials dx and dy from cameraFootprint;
// `bounded` false where it has none) filtered pattern is the mean of four boxes, the
// footprint's quarters (centres p +- dx/4 +- dy/4, each of half dx and dy) as the 2x2 grid's
// rays see them: one box along the axes would blur a footprint sheared across them (the floor
// to either side of the image) more than the grid does. Noise is point-sampled.
vec3 surfaceAlbedo(Material m, vec3 p, vec3 n, bool filtered, bool bounded, vec3 dx, vec3 dy) {
  vec3 q = p - n * (1e-3 * m.pattern.y);
  if (!filtered || m.pattern.x == 0.0 || m.pattern.x == PATTERN_NOISE) return albedo(m, q, vec3(0.0));
  if (!bounded) return albedo(m, q, vec3(1e30));
  vec3 width = 0.5 * sqrt(dx * dx + dy * dy);
  // The mean of the four boxes' waves, then one colour: each tap holds a number, not a colour
  // (measured on an H100, 2026-12-25: the reference frame 1.9% faster at 3840x2160 than with
  // a colour a tap, bench/results/h100-2026-12-25-pattern-taps-2).
  float sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    vec2 o = vec2(i & 1, i >> 1) * 0.5 - 0.25;
    sum += patternWave(m, q + o.x * dx + o.y * dy, width);
  }
  return waveColor(m, 0.25 * sum);
}

// The pattern filter's width of this invocation's camera rays, in pixels: each ray's share of
// its pixel (1 for one ray a pixel, 0.5 for the 2x2 grid's); 0 with RAYMARCH_PATTERN_FILTER=off
// (patterns point-sampled, SDF_NO_PATTERN_FILTER). Set in main.
float gSampleSpacing = 0.0;

// The footprint of a camera ray (direction dir) at its hit p (normal n), by ray differentials
// (Igehy 1999): the rays one sample spacing to the right and up, through the image plane
// uv.x R + uv.y U + F, meet the hit's tangent plane at p + dx and p + dy, so the ray's share
// of the pixel covers the parallelogram of dx and dy. A box along the world axes stands for a
// parallelogram with its spread along each: width sqrt(dx_i^2 + dy_i^2) (a box of width w
// and the parallelogram both have variance w^2 / 12 there; the bounding box, |dx_i| + |dy_i|,
// blurs more than the 2x2 grid does). False where a differential ray does not meet the plane
// in front of the camera (a grazing hit): the footprint is unbounded.
bool cameraFootprint(vec3 dir, vec3 p, vec3 n, out vec3 dx, out vec3 dy) {
  vec3 F = uCameraForward;
  vec3 u = dir * (dot(F, F) / dot(dir, F));  // R and U are orthogonal to F
  float spacing = 2.0 * gSampleSpacing / float(min(uResolution.x, uResolution.y));
  vec3 toHit = p - uCameraPosition;
  float h = dot(toHit, n);
  vec3 ux = u + uCameraRight * spacing, uy = u + uCameraUp * spacing;
  float sx = h / dot(ux, n), sy = h / dot(uy, n);
  dx = ux * sx - toHit;
  dy = uy * sy - toHit;
  return sx > 0.0 && sy > 0.0 && sx < 1e30 && sy < 1e30;
}

vec3 sky(vec3 dir) { return uSkyColor + uSkyGradient * dir.y; }

// What the surface image and the debug views take from a camera ray's first hit.
struct FirstHit {
  vec4 surface;   // xyz: world normal, w: t (-1 where the ray missed)
  uint object;    // node record index of the nearest primitive
  float shadow;   // the first light's shadow factor
  int steps;      // sphere-tracing steps of the camera ray, hit or miss
  float cell;     // the surface pattern's cell as the ray sees it (size * |cos|; 0: none or
                  // filtered)
  uint demod;     // a filtered pattern's demodulation (demodulation(); 0: none)
};

// Edge-adaptive AA compares each pixel's primary colour with its neighbours': on a surface
// with a filtered pattern it compares the light demodulated from the pattern instead (after
// the albedo demodulation of real-time denoisers), so that the pattern's edges, filtered
// already, do not refine and shading, shadow and reflection edges still do. One number, the
// luminance: a channel that a colour lacks (red against blue) holds no light to compare. The
// pixel's linear luminance as if its albedo were the pattern's mean (the mean of its two
// colours): the first hit's light on the albedo times (mean - albedo) added, which leaves
// the specular highlight as it is and shows the light on a black cell too; as the offset's
// float bits (0: none; an offset of +0 is stored as -0). A reflective pattern's reflection,
// which this renderer scales by the hit's light, is not demodulated.
const vec3 LUMINANCE = vec3(0.2126, 0.7152, 0.0722);  // Rec. 709's weights, of linear RGB

uint demodulation(Material m, vec3 base, vec3 onAlbedo) {
#ifdef SDF_NO_PATTERN_FILTER
  return 0u;
#else
  if (m.pattern.x == 0.0 || m.pattern.x == PATTERN_NOISE) return 0u;
  float offset = dot((0.5 * (m.color.rgb + m.colorB.rgb) - base) * onAlbedo, LUMINANCE);
  uint bits = floatBitsToUint(offset);
  return bits == 0u ? 0x80000000u : bits;
#endif
}

// The colour that the refine list compares: `shaded` (gamma-encoded), or its demodulated
// luminance (gamma-encoded, in all three channels).
vec3 demodulated(vec3 shaded, uint demod) {
  if (demod == 0u) return shaded;
  float light = dot(pow(max(shaded, vec3(0.0)), vec3(1.0 / uInvGamma)), LUMINANCE);
  return vec3(pow(max(light + uintBitsToFloat(demod), 0.0), uInvGamma));
}

// The primary sample in one texel of uPrimary, so that the refine list reads 16 bytes a tap
// (two RGBA32F images before):
// x the ray distance t's float bits (-1: a miss), y the object id + 1's float bits (0: a
// miss; negative where the surface pattern is minified), z the normal in octahedral
// coordinates (two snorm16: within 1e-4 of the surface image's, against the list's 0.95), w the
// compared colour as RGB9E5 (the shared-exponent format of EXT_texture_shared_exponent: 9 bits
// of each channel below the largest one's exponent, 1/512 of 1.0 against the list's 0.1).
vec2 octahedral(vec3 n) {
  float l1 = abs(n.x) + abs(n.y) + abs(n.z);
  if (l1 == 0.0) return vec2(0.0);  // a miss's normal
  n /= l1;
  vec2 sides = vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
  return n.z >= 0.0 ? n.xy : (1.0 - abs(n.yx)) * sides;
}

vec3 fromOctahedral(vec2 e) {
  vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
  if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(e.x >= 0.0 ? 1.0 : -1.0, e.y >= 0.0 ? 1.0 : -1.0);
  return normalize(n);
}

const float RGB9E5_MAX = 65408.0;  // 511 / 512 * 2^16

uint packRgb9e5(vec3 c) {
  c = clamp(c, vec3(0.0), vec3(RGB9E5_MAX));
  float largest = max(c.r, max(c.g, c.b));
  int exponent;
  frexp(largest, exponent);                     // largest in [2^(exponent-1), 2^exponent)
  int biased = max(-16, exponent - 1) + 16;     // the shared exponent, biased by 15
  float scale = exp2(float(24 - biased));       // 1 / 2^(biased - 15 - 9), a power of two
  if (floor(largest * scale + 0.5) >= 512.0) {  // rounds up past 9 bits
    ++biased;
    scale *= 0.5;
  }
  uvec3 q = uvec3(floor(c * scale + 0.5));
  return q.r | (q.g << 9) | (q.b << 18) | (uint(biased) << 27);
}

vec3 unpackRgb9e5(uint v) {
  return vec3(uvec3(v, v >> 9, v >> 18) & 511u) * exp2(float(int(v >> 27) - 24));
}

uvec4 packPrimary(vec3 compared, float id, vec4 surface) {
  return uvec4(floatBitsToUint(surface.w), floatBitsToUint(id), packSnorm2x16(octahedral(surface.xyz)),
               packRgb9e5(compared));
}

// The camera ray's tile list (sdf.lib.glsl's per-tile culling; 0: none), set per pixel.
int gTileCullCount = 0;
uint gTileCullBase = 0u;

// Whether an invocation of radiance's loop takes another sphere-tracing, normal or shadow
// step before the steps between them: only while every invocation of its SIMD group does (a
// vote), so that the group takes those together and the steps' loop holds nothing else.
// NOTE: llvmpipe runs both sides of every branch for all its 8 lanes; without the inner loop
// it ran the shading of a hit (the albedo's pattern) at every step: 1.4x the reference
// frame's time. Without the vote: one step a turn.
#if defined(GL_ARB_shader_group_vote) && !defined(SDF_NO_STEP_VOTE)
#define STEP_AGAIN(stepping) allInvocationsARB(stepping)
#else
#define STEP_AGAIN(stepping) false
#endif

// The ground plane (render::GroundPlane, Acceleration::planeMarch; SDF_PLANE_MARCH where the
// scene has one, so that the code is in no other scene's program): the one unbounded member
// of the scene's top-level union (infinite cylinders aside), a plane, at world distance
// dot(uPlane.xyz, p) + uPlane.w, its material and object word uPlaneWord; every other member
// inside one of the uPlaneBoxCount boxes [uPlaneBoxLo[i], uPlaneBoxHi[i]]. With every
// accelerated walk (the members' grid, the compiled walk, the tree walk).
#define PLANE_MAX_BOXES 8  // render::GroundPlane::kMaxBoxes
uniform int uPlaneOn;
uniform vec4 uPlane;
uniform uint uPlaneWord;
uniform int uPlaneBoxCount;
uniform vec3 uPlaneBoxLo[PLANE_MAX_BOXES];
uniform vec3 uPlaneBoxHi[PLANE_MAX_BOXES];
// How far below its box's distance a member's distance f may be outside it (GpuMember::slack
// and stretch: f >= (dist - slack) / stretch): the light exit grows box i by stretch g + slack.
uniform float uPlaneBoxSlack[PLANE_MAX_BOXES];
uniform float uPlaneBoxStretch[PLANE_MAX_BOXES];
uniform int uLightExit;  // render::Acceleration::lightExit (with uPlaneOn): lightInTheClear

// Whether the point p is inside one of the other members' boxes grown by `grow` in each axis.
bool planeBoxHolds(vec3 p, float grow) {
  for (int i = 0; i < uPlaneBoxCount; ++i)
    if (all(greaterThanEqual(p, uPlaneBoxLo[i] - grow)) && all(lessThanEqual(p, uPlaneBoxHi[i] + grow))) return true;
  return false;
}

// Where along the ray o + v t, t in [t0, t1], the plane's distance alone is not known to be
// the scene's: the first stretch [enter, leave] inside one of the other members' boxes grown
// in each axis by the plane's distance there, D + E t (outside it a point is at least that
// far from each of the box's members). Inside box i means a t + b >= 0 for six lines in t:
// x + D + E t >= lo and hi + D + E t >= x on each axis. enter = 3e38 where there is none.
// `slack`: box i grown by uPlaneBoxStretch[i] (D + E t) + uPlaneBoxSlack[i] instead (the light exit).
void planeZone(vec3 o, vec3 v, float D, float E, float t0, float t1, bool slack, out float enter, out float leave) {
  enter = 3.0e38;
  leave = 3.0e38;
  // a = 0 as a tiny positive a: no bound where b >= 0, an empty stretch where b < 0.
  vec3 a1 = v + E, a2 = E - v;
  a1 = mix(a1, vec3(1e-20), equal(a1, vec3(0.0)));
  a2 = mix(a2, vec3(1e-20), equal(a2, vec3(0.0)));
  vec3 inv1 = 1.0 / a1, inv2 = 1.0 / a2;
  bvec3 up1 = greaterThan(a1, vec3(0.0)), up2 = greaterThan(a2, vec3(0.0));
  // The lines' roots -b / a: (lo - o - D) / a1 and (o - hi - D) / a2.
  vec3 k1 = (o + D) * inv1, k2 = (o - D) * inv2;
  for (int i = 0; i < uPlaneBoxCount; ++i) {
    vec3 i1 = inv1, i2 = inv2, c1 = k1, c2 = k2;
    bvec3 u1 = up1, u2 = up2;
    if (slack) {  // this box's growth: m (D + E t) + s
      float m = uPlaneBoxStretch[i], Di = m * D + uPlaneBoxSlack[i];
      vec3 b1 = v + m * E, b2 = m * E - v;
      b1 = mix(b1, vec3(1e-20), equal(b1, vec3(0.0)));
      b2 = mix(b2, vec3(1e-20), equal(b2, vec3(0.0)));
      i1 = 1.0 / b1;
      i2 = 1.0 / b2;
      u1 = greaterThan(b1, vec3(0.0));
      u2 = greaterThan(b2, vec3(0.0));
      c1 = (o + Di) * i1;
      c2 = (o - Di) * i2;
    }
    vec3 r1 = uPlaneBoxLo[i] * i1 - c1, r2 = c2 - uPlaneBoxHi[i] * i2;
    vec3 lo = max(mix(vec3(-3.0e38), r1, u1), mix(vec3(-3.0e38), r2, u2));
    vec3 hi = min(mix(r1, vec3(3.0e38), u1), mix(r2, vec3(3.0e38), u2));
    float from = max(max(max(lo.x, lo.y), lo.z), t0), to = min(min(min(hi.x, hi.y), hi.z), t1);
    if (from <= to && from < enter) {
      enter = from;
      leave = to;
    }
  }
}

// The light exit (render::Acceleration::lightExit): whether no sample of a shadow ray from t on
// (origin o, direction v, the light at `limit`) can lower its penumbra estimate res or be a
// hit, so that the march would end with the factor max(res, uUmbra) it has now. The scene is
// the ground plane and members inside the uPlaneBoxCount boxes; a sample at t' lowers res only
// where a surface is nearer than res t' / k, and is a hit only nearer than uHitEpsilon
// max(t', 1): both within g(t') = uHitEpsilon + e t', e = max(res / k, uHitEpsilon) (hard
// shadows: e = uHitEpsilon, res 1). So where the ray keeps out of every box grown by g and by
// its slack (planeZone: how far below its box's distance its members' may be; huge where one
// is an estimate with no such bound, a custom function's or the Mandelbulb's) up to
// the light, and the plane's distance D + E t' is at least g at t and at the light (their
// difference is linear in t', so between them too), no sample can. `retry`: the
// next t where the test may pass (past the first stretch in a box, or where the plane's
// distance comes to g); 3e38: never.
bool lightInTheClear(vec3 o, vec3 v, float t, float limit, float res, out float retry) {
  float e = uSoftShadows == 1 ? max(res / uShadowK, uHitEpsilon) : uHitEpsilon;
  float D = dot(uPlane.xyz, o) + uPlane.w - uHitEpsilon, E = dot(uPlane.xyz, v) - e;
  retry = 3.0e38;
  if (!(D + E * limit >= 0.0)) return false;
  float from = t;
  if (!(D + E * t >= 0.0)) {
    if (!(E > 0.0)) return false;
    from = -D / E;  // where the plane's distance comes to g (E > 0: before the light)
    retry = from;
    return false;
  }
  float enter, leave;
  planeZone(o, v, uHitEpsilon, e, from, limit, true, enter, leave);
  retry = leave;
  return enter >= 3.0e38;
}

// Sphere tracing against the ground plane where nothing else is near, for a camera or
// reflection ray (`marching`) or a shadow ray: along the ray from o in direction v the
// plane's distance is linear, D + E t, so from the ray's point at t (the plane d0 = D + E t
// away) each step multiplies the distance by g = 1 + E: d_n = d0 g^n at t_n = t + d0 (g^n - 1)
// / E (E < 0 closing on the plane, E > 0 leaving it). While t_n is short of the ray's first
// stretch near another member (planeZone) step n is the plane's, so those steps are taken in
// closed form, the count of those with t_n < x being ceil(log(r) / log(g)), r = 1 + E (x -
// t) / d0 (for either sign of E):
// - a camera or reflection ray to its march's end where that comes first (the first n with
//   d_n < uHitEpsilon t_n, a hit, which only a ray closing on the plane makes; the first step
//   whose t passes `limit`, the distance limit, or the step limit: a miss), else to the
//   stretch's first step, from which the march goes on step by step;
// - a shadow ray (sample k's estimate k h_k / t_k falls with k, toward k E) to the last
//   sample J short of the stretch, whose estimate is theirs, or to its last sample (the light
//   at `limit`, the step limit), or to its end where the estimate is down to the umbra.
// The same steps in exact arithmetic, counted (`count`, `countMax` the step limit).
// Returns 0 where it takes none, 1 where it took steps and the ray goes on from t, 2 where it
// ended (`hit`; a shadow ray's factor `shadow`). `retry`: where the next test may take steps
// again (past the stretch; never where the ray runs along or below the plane).
// NOTE: one function for both rays, so that the program holds one copy of its loop and
// logarithms (llvmpipe runs all of it at every step of its 8 lanes where any lane is here).
int planeSteps(bool marching, vec3 o, vec3 v, float limit, inout float t, inout int count, int countMax, inout float res, out bool hit, out float shadow, out float retry) {
  hit = false;
  shadow = 1.0;
  retry = 3.0e38;
  float eps = uHitEpsilon;
  float D = dot(uPlane.xyz, o) + uPlane.w, E = dot(uPlane.xyz, v);
  float d0 = D + E * t;
  // Along the plane (|E| within 2 eps) the counts lose their sense; a shadow ray closing on
  // the plane meets it (its steps are the march's own), as does a ray straight down (g = 0).
  // Leaving it at E >= eps, no sample after the first can be a hit (d_n / t_n > E).
  if (!(d0 > 0.0) || !(abs(E) > max(2.0 * eps, 1e-6)) || !(E > -1.0) || (!marching && E < eps)) return 0;
  retry = t;
  // d0 x < eps t_n with x = g^n: x < eps (d0 - E t) / (d0 (eps - E)) for either sign of E
  // (both sides' signs turn), which for E > 0 (x >= 1 growing) only x = 1 can meet.
  float hitBelow = marching ? eps * (d0 - E * t) / (d0 * (eps - E)) : 0.0;
  if (marching ? hitBelow >= 1.0 : d0 < eps * max(t, 1.0)) return 0;  // a hit at this step: the march's own
  float enter, leave;
  planeZone(o, v, D, E, t, marching && E < 0.0 ? min(t - d0 / E, limit) : limit, false, enter, leave);
  retry = leave;
  if (enter <= t) return 0;
  float logG = log(1.0 + E);
  float rEnter = 1.0 + E * (enter - t) / d0, rLimit = 1.0 + E * (limit - t) / d0;
  // Steps short of the stretch; the last step before t passes the limit, or at the step limit.
  float clear = enter >= 3.0e38 || rEnter <= 0.0 ? 3.0e38 : max(ceil(log(rEnter) / logG), 1.0);
  float last = min(rLimit <= 0.0 ? 3.0e38 : max(floor(log(rLimit) / logG), 0.0), float(countMax - count - 1));
  float nHit = marching && E < 0.0 ? floor(log(hitBelow) / logG) + 1.0 : 3.0e38;
  // The step the closed form ends at: a hit's, the miss's next one, the stretch's first, or
  // a shadow ray's last one short of the stretch.
  int ends = 1;
  float n;
  if (marching) {
    bool hitFirst = nHit <= last && nHit < clear, missFirst = last < nHit && last < clear;
    hit = hitFirst;
    ends = hitFirst || missFirst ? 2 : 1;
    n = hitFirst ? nHit : (missFirst ? last + 1.0 : clear);
  } else {
    n = min(clear - 1.0, last);
  }
  float gn = pow(1.0 + E, n);
  float tn = t + d0 * (gn - 1.0) / E;
  if (marching) {
    t = tn;
    count += int(n) + (hit ? 1 : 0);
    return ends;
  }
  float h = d0 * gn;
  if (uSoftShadows == 1 && tn > 0.0) res = min(res, uShadowK * h / tn);
  if (uSoftShadows == 1 && uUmbraExit == 1 && res <= uUmbra) {
    shadow = uUmbra;
    return 2;
  }
  if (n >= last) {
    shadow = max(res, uUmbra);
    return 2;
  }
  t = tn + h;
  count += int(n) + 1;
  return 1;
}

// The phases of a camera ray's chain (radiance): sphere tracing, the normal's six samples, a
// shadow ray; the others are steps between them that evaluate nothing.
const int PHASE_MARCH_BEGIN = 0;
const int PHASE_MARCH = 1;
const int PHASE_HIT = 2;
const int PHASE_MISS = 3;
const int PHASE_NORMAL = 4;
const int PHASE_SHADE_BEGIN = 5;
const int PHASE_LIGHT_BEGIN = 6;
const int PHASE_SHADOW = 7;
const int PHASE_LIGHT_END = 8;
const int PHASE_SHADE_END = 9;
const int PHASE_CHAIN_END = 10;  // `chainColor` is the pixel's (or the queued chain's) colour

// MARCH_ONLY: each chain ends at its camera ray's hit or miss. In the camera pass (6) that
// writes the ray's record (storeCameraHit) for pass 0 or 1 to go on from; its own program
// (PASS_ONLY 6) has the rest of the chain compiled out (MARCH_ONLY_CODE), so that its loop
// holds only the march's state. RAYMARCH_MARCH_ONLY, a probe (bench/gpu_march_only.sh): every
// pass ends its chains so, each with the hit's distance as its colour; =uniform: the rest of
// the chain stays in the program behind a test the compiler cannot fold; =define: compiled out.
#if defined(SDF_MARCH_ONLY_CODE) || (defined(PASS_ONLY) && PASS_ONLY == 6)
#define MARCH_ONLY_CODE
#define MARCH_ONLY true
#elif defined(SDF_MARCH_ONLY)
#define MARCH_ONLY (uResolution.x > 0)
#else
#define MARCH_ONLY (PASS == 6)
#endif
#if defined(SDF_MARCH_ONLY_CODE) || defined(SDF_MARCH_ONLY)
#define MARCH_PROBE
#endif

// The camera pass's record of a pixel's camera ray (render::Acceleration::cameraPass): where
// its march ended (state CAMERA_HIT, CAMERA_MISS, or CAMERA_CUT where the driver cut the loop
// short), the ray distance t, the hit's gap to the surface (a footprint hit's), its material
// and object, the march's steps and scene evaluations (the Cost view's; the frame's counters
// have them from the camera pass). With uCameraHits 1, pass 0 or 1 takes its camera ray's
// march from it and goes on at the hit: the same chain, from the same values.
struct CameraHit {
  float t;
  float gap;
  uint material;
  uint object;
  int steps;
  uint state;
  uint evaluations;
  uint unused;
};
layout(std430, binding = 18) buffer CameraHits { CameraHit cameraHits[]; };
uniform int uCameraHits;
const uint CAMERA_MISS = 0u, CAMERA_HIT = 1u, CAMERA_CUT = 2u;
uint gCameraEvaluations = 0u;  // the camera pass's evaluations of this pixel (the Cost view)

// The pixel's record (gPixelWord, row by row over the image).
uint cameraHitIndex() { return (gPixelWord >> 16) * uint(uResolution.x) + (gPixelWord & 0xffffu); }

void storeCameraHit(uint state, float t, float gap, uint material, uint object, int steps) {
  cameraHits[cameraHitIndex()] = CameraHit(t, gap, material, object, steps, state, gEvaluations, 0u);
}

// The shadow pass's record of a camera hit (render::Renderer's shadow pass, RAYMARCH_SHADOW_PASS):
// the normal's gradient (its six central differences' sum, or the ground plane's normal) and
// the first light's shadow factor, or -1 where the pass's chain did not get there (the driver
// cut its loop short): then pass 0 or 1 traces them itself. With uShadowHits 1, pass 7 writes
// it and pass 0 or 1 goes on from it at the hit's shading: the same chain, from the same values.
struct ShadowHit {
  vec3 gradient;
  float shadow;
};
layout(std430, binding = 19) buffer ShadowHits { ShadowHit shadowHits[]; };
uniform int uShadowHits;
// SHADOW_PASS: this is pass 7; SHADOW_HITS: pass 7 or the image pass after it. Both false in
// the programs of a renderer that does not take the shadow pass (no SDF_SHADOW_PASS): its code
// is not in them.
#ifdef SDF_SHADOW_PASS
#define SHADOW_PASS (PASS == 7)
#define SHADOW_HITS (uShadowHits == 1)
#else
#define SHADOW_PASS false
#define SHADOW_HITS false
#endif

// The source skip (render::Acceleration::sourceSkip): 1 where reflections from a convex
// member march without it; only those whose direction leaves the surface by more than this
// cosine with its normal (the normal's central differences, at the hit or its footprint gap).
uniform int uSourceSkip;
const float SOURCE_SKIP_MIN_COSINE = 1.0e-3;

// One camera ray with its reflection chain; `first` gets what its first hit tells.
// The chain of a bounce: sphere tracing from origin along dir (a hit where d < e t, e the
// march's tolerance marchEpsilon, a miss past the distance or step limit); at the hit the
// normal by central differences, taken a little back along the incoming ray (at the hit point
// itself the differences of an unsigned distance, a triangle's, cancel out); per light a
// shadow ray with the penumbra estimate res = min(res, k h / t) (soft) or a hit test (hard);
// Phong shading; then the reflection.
// NOTE: one loop and one call of sceneDistance for all of it, a state machine over the
// phases: every call of sceneDistance is a copy of the whole scene walk in the compiled
// program (compilers inline them all; the program's size and its compile time grow with the
// count), and the invocations of a SIMD group in different phases still evaluate together.
// A chain may also resume at bounce 1 (pass 5: a queued reflection, `lit` and `weight` its
// first hit's colour and reflectivity).
// With the pixel queue (gPixelQueue) a chain's end goes on to the pixel's next sample, or
// writes its pixel and goes on with the queue's next pixel, until the queue is empty.
bool nextQueuedChain(vec3 color, FirstHit first, out vec3 dir, out float tStart);

// Whether a camera, reflection or shadow ray has come to its next plane march test.
bool planeTestDue(int phase, float t, float shadowT, float planeRetry, float shadowRetry, float exitRetry) {
#ifdef SDF_PLANE_MARCH
  return uPlaneOn == 1 && ((phase == PHASE_MARCH && t >= planeRetry) ||
                           (phase == PHASE_SHADOW && (shadowT >= shadowRetry || shadowT >= exitRetry)));
#else
  return false;
#endif
}

vec3 radiance(vec3 origin, vec3 dir, float tStart, int startBounce, vec3 lit0, float weight0, uint skip0,
              out FirstHit first) {
  first.shadow = 1.0;
  first.cell = 0.0;
  first.demod = 0u;
  first.surface = vec4(0.0, 0.0, 0.0, -1.0);
  first.object = 0u;
  first.steps = 0;
  bool resumed = startBounce > 0;
  vec3 color = resumed ? lit0 : vec3(0.0);
  vec3 previous = resumed ? lit0 : vec3(1.0);
  // The reference design's chain (each bounce adds its colour times the previous one over
  // the bounce index), weighted by the product of the reflectivities so far (1 there).
  float weight = resumed ? weight0 : 1.0;
  int bounce = startBounce;
  // The source skip: the convex member that the reflection now marching leaves (outwards),
  // which it cannot meet again, so its march leaves it out (walkConvexMember; normals and
  // shadow rays see the whole scene).
  uint reflectionSkip = resumed ? skip0 : WALK_NO_MEMBER;
  int phase = PHASE_MARCH_BEGIN;
  // Sphere tracing: the ray distance, steps taken, their limits, what the last step found.
  float t = 0.0;
  int steps = 0;
  int maxSteps = 0;
  float maxDistance = 0.0;
  float planeRetry = -1.0;  // the plane march's next test at t >= planeRetry (planeSteps)
  uint matIndex = NO_MATERIAL, object = 0u;
  // The hit: its point, the normal's gradient so far (k samples taken), normal, albedo.
  vec3 p = vec3(0.0), gradient = vec3(0.0), n = vec3(0.0), base = vec3(0.0);
  int k = 0;
  // The shadow ray of light `light` (from p + n * uShadowOffset): direction, light distance,
  // penumbra, ray distance, steps; its factor once ended (lightShadow).
  int light = 0;
  vec3 lit = vec3(0.0);
  vec3 litOnAlbedo = vec3(0.0);  // the part of lit that the albedo scales (lightShare)
  vec3 shadowDir = vec3(0.0);
  float lightDistance = 0.0, res = 1.0, shadowT = 0.0, lightShadow = 1.0;
  float shadowRetry = -1.0;  // the plane march's next test at shadowT >= shadowRetry (planeSteps)
  float exitRetry = 3.0e38;  // the light exit's next test at shadowT >= exitRetry (lightInTheClear)
  int shadowSteps = 0;
  vec3 chainColor = vec3(0.0);
  // The shadow pass's record of the camera hit, where pass 0 or 1 takes it (takenShadow >= 0).
  vec3 takenGradient = vec3(0.0);
  float takenShadow = -1.0;
  // NOTE: a bound no chain reaches (each turn takes a step), so that the code after the loop
  // stays in the program: a loop without an exit would let the compiler drop it.
  for (int turn = 0; turn < 0x40000000; ++turn) {
    if (phase == PHASE_CHAIN_END) {
      if (!gPixelQueue || !nextQueuedChain(chainColor, first, dir, tStart)) return chainColor;
      // The next camera ray, from the start (pass 5: the next queued reflection, at bounce 1).
      first.shadow = 1.0;
      first.cell = 0.0;
      first.demod = 0u;
      first.surface = vec4(0.0, 0.0, 0.0, -1.0);
      first.object = 0u;
      first.steps = 0;
      bool next = PASS == 5;
      origin = next ? gResume.origin : uCameraPosition;
      color = next ? gResume.lit : vec3(0.0);
      previous = next ? gResume.lit : vec3(1.0);
      weight = next ? gResume.dir.w : 1.0;
      bounce = next ? 1 : 0;
      reflectionSkip = next ? gResume.skip : WALK_NO_MEMBER;
      phase = PHASE_MARCH_BEGIN;
    }
    // The steps that evaluate nothing, until the next evaluation or the chain's end.
    if (phase == PHASE_MARCH_BEGIN) {
      bool camera = bounce == 0;
      t = camera ? tStart : 0.0;
      maxSteps = camera ? uMaxSteps : uReflectionMaxSteps;
      maxDistance = camera ? uMaxDistance : uReflectionMaxDistance;
      steps = 0;
      planeRetry = -1.0;
      matIndex = NO_MATERIAL;
      object = 0u;
#ifdef SDF_GRID_HINT
      // Each march from no hint, so that a ray's work does not hang on what the invocation
      // traced before (the queues hand rays to other invocations).
      gGridHintCell = -1;
#endif
      phase = t > maxDistance || maxSteps <= 0 ? PHASE_MISS : PHASE_MARCH;
#ifndef MARCH_ONLY_CODE
      // The camera pass marched this ray: on from where its march ended.
      if (camera && uCameraHits == 1 && PASS != 6) {
        CameraHit hit = cameraHits[cameraHitIndex()];
        if (hit.state == CAMERA_CUT) return color;
        t = hit.t;
        steps = hit.steps;
        matIndex = hit.material;
        object = hit.object;
        shadowT = hit.gap;
        gCameraEvaluations = hit.evaluations;
        phase = hit.state == CAMERA_HIT ? PHASE_HIT : PHASE_MISS;
        if (SHADOW_PASS && phase == PHASE_HIT) shadowHits[cameraHitIndex()].shadow = -1.0;
        if (SHADOW_HITS && !SHADOW_PASS && phase == PHASE_HIT) {
          ShadowHit shadowHit = shadowHits[cameraHitIndex()];
          if (shadowHit.shadow >= 0.0) {
            takenGradient = shadowHit.gradient;
            takenShadow = shadowHit.shadow;
          }
        }
      }
#endif
    }
    if (phase == PHASE_MISS) {
      if (bounce == 0) {
        first.object = object;
        first.steps = steps;
        chainColor = sky(dir);
#ifndef MARCH_PROBE
        if (MARCH_ONLY) storeCameraHit(CAMERA_MISS, t, 0.0, matIndex, object, steps);
#endif
      } else {
        // NOTE: a miss ends the chain with the sky; the origin never moves backwards.
        chainColor = color + weight * sky(dir) * previous / float(bounce);
      }
      phase = PHASE_CHAIN_END;
      continue;
    }
    if (phase == PHASE_HIT) {
      if (bounce == 0) {
        first.object = object;
        first.steps = steps;
      }
      if (MARCH_ONLY) {
#ifdef MARCH_PROBE
        first.surface = vec4(0.0, 0.0, 1.0, t);
        chainColor = vec3(fract(0.05 * t));
#else
        storeCameraHit(CAMERA_HIT, t, shadowT, matIndex, object, steps);
#endif
        phase = PHASE_CHAIN_END;
        continue;
      }
#ifndef MARCH_ONLY_CODE
      p = origin + dir * t;
      gradient = vec3(0.0);
      k = 0;
      phase = PHASE_NORMAL;
      // The normal's samples lie within 3 uNormalEpsilon of p: where the other members' box
      // is farther than the plane from all of them, they are the plane's, whose differences
      // are along its normal (the same normal in exact arithmetic).
#ifdef SDF_PLANE_MARCH
      if (uPlaneOn == 1) {
        float reach = abs(dot(uPlane.xyz, p) + uPlane.w) + 6.0 * uNormalEpsilon * max(1.0, length(uPlane.xyz));
        if (!planeBoxHolds(p, reach)) {
          gradient = uPlane.xyz;
          k = 6;
          phase = PHASE_SHADE_BEGIN;
        }
      }
#endif
      // The shadow pass took the normal's samples.
      if (bounce == 0 && takenShadow >= 0.0) {
        gradient = takenGradient;
        k = 6;
        phase = PHASE_SHADE_BEGIN;
      }
#endif
    }
#ifndef MARCH_ONLY_CODE
    if (phase == PHASE_SHADE_BEGIN) {
      n = normalize(gradient);
      // A footprint hit (marchEpsilon) lies up to its share of the pixel off the surface: the
      // surface is shaded at the point the gap d away along the normal, the nearest one where
      // the distance is the Euclidean one (exactly on a plane or a sphere), so that patterns,
      // shadows and reflections start on it as after a hit within uHitEpsilon.
      p -= n * shadowT;
      // A camera ray's pattern filtered over its footprint, a reflected ray's point-sampled.
      {
        bool filtered = bounce == 0 && gSampleSpacing > 0.0;
        vec3 dx = vec3(0.0), dy = vec3(0.0);
        bool bounded = filtered && cameraFootprint(dir, p, n, dx, dy);
        // (The shadow pass ends before the albedo's first use.)
        if (!SHADOW_PASS) base = surfaceAlbedo(materials[matIndex], p, n, filtered, bounded, dx, dy);
      }
      lit = vec3(0.0);
      litOnAlbedo = vec3(0.0);
      light = 0;
      phase = PHASE_LIGHT_BEGIN;
    }
    // Light by light: its shadow ray (PHASE_SHADOW), then its share of the colour.
    while (phase == PHASE_LIGHT_BEGIN || phase == PHASE_LIGHT_END) {
      if (phase == PHASE_LIGHT_END) {
        // The shadow pass ends at the camera hit's first light's shadow (its only chains' end
        // after a hit), and adds its evaluations to the Cost view's.
        if (SHADOW_PASS) {
          uint index = cameraHitIndex();
          shadowHits[index] = ShadowHit(gradient, lightShadow);
          cameraHits[index].evaluations = gCameraEvaluations + gEvaluations;
          chainColor = vec3(0.0);
          phase = PHASE_CHAIN_END;
          break;
        }
        if (light == 0 && bounce == 0) first.shadow = lightShadow;
        lit += lightShare(lights[light], p, n, dir, materials[matIndex], base, lightShadow, litOnAlbedo);
        ++light;
      }
      if (light >= uLightCount) {
        phase = PHASE_SHADE_END;
        break;
      }
      float attenuation;
      lightGeometry(lights[light], p, shadowDir, lightDistance, attenuation);
      res = 1.0;
      shadowT = 0.0;
      shadowSteps = 0;
      if (light == 0 && bounce == 0 && takenShadow >= 0.0) {  // the shadow pass traced it
        lightShadow = takenShadow;
        phase = PHASE_LIGHT_END;
      } else if (uShadowMaxSteps > 0 && lightDistance > 0.0 && !(uUmbraExit == 1 && uDebugView != VIEW_SHADOW && lightUnseen(lights[light], n, shadowDir, dir, materials[matIndex]))) {
        phase = PHASE_SHADOW;
        shadowRetry = -1.0;
        exitRetry = uLightExit == 1 ? -1.0 : 3.0e38;
      } else {  // a shadow ray of no steps
        lightShadow = max(res, uUmbra);
        phase = PHASE_LIGHT_END;
      }
    }
    // (A scene of no lights has no shadow pass; its chains would end here.)
    if (SHADOW_PASS && (phase == PHASE_CHAIN_END || phase == PHASE_SHADE_END)) {
      phase = PHASE_CHAIN_END;
      continue;
    }
#ifndef SHADOW_ONLY_CODE
    if (phase == PHASE_SHADE_END) {
      Material m = materials[matIndex];
      if (bounce == 0) {
        first.surface = vec4(n, t);
        // Noise has octaves down to a quarter of its size; the other patterns are filtered
        // (point-sampled with SDF_NO_PATTERN_FILTER).
#ifdef SDF_NO_PATTERN_FILTER
        if (m.pattern.x != 0.0)
#else
        if (m.pattern.x == PATTERN_NOISE)
#endif
          first.cell = (m.pattern.x == PATTERN_NOISE ? 0.25 : 1.0) * m.pattern.y * abs(dot(n, dir));
        first.demod = demodulation(m, base, litOnAlbedo);
        color = lit;
        weight = m.color.a;
      } else {
        color += weight * lit * previous / float(bounce);
        weight *= m.color.a;
      }
      previous = lit;
      if (!(weight > 0.0) || bounce >= uBounces) {
        chainColor = color;
        phase = PHASE_CHAIN_END;
        continue;
      }
      dir = reflect(dir, n);
      origin = p + n * uShadowOffset;
      reflectionSkip = uSourceSkip == 1 && dot(dir, n) > SOURCE_SKIP_MIN_COSINE ? walkConvexMember(object) : WALK_NO_MEMBER;
      ++bounce;
      if (bounce == 1 && gDeferBounce) {
        uint entry = atomicAdd(bounceCount, 1u);
        if (entry < uBounceCapacity) {
          bounceRays[entry] = BounceRay(origin, first.demod, vec4(dir, weight), color, gPixelWord, reflectionSkip);
          uint groups = entry / GROUP_INVOCATIONS + 1u;
          atomicMax(bounceGroups[0], min(groups, uMaxGroupsX));
          if (groups > uMaxGroupsX) atomicMax(bounceGroups[1], (groups + uMaxGroupsX - 1u) / uMaxGroupsX);
          chainColor = color;  // pass 5 adds the reflection and writes the pixel
          phase = PHASE_CHAIN_END;
          continue;
        }
      }
      phase = PHASE_MARCH_BEGIN;
      continue;
    }
#endif
#endif

    // Before each step (so that where the march's end is found in closed form depends on the
    // ray alone, not on the steps its group takes together): the plane march's test, where
    // the ray has come to it (the steps below stop for it).
#ifdef SDF_PLANE_MARCH
    // The light exit's test first (exitRetry is 3e38 without it), then the plane march's.
#ifndef MARCH_ONLY_CODE
    if (phase == PHASE_SHADOW && shadowT >= exitRetry) {
      float retry;
      if (lightInTheClear(p + n * uShadowOffset, shadowDir, shadowT, lightDistance, res, retry)) {
        lightShadow = max(res, uUmbra);
        phase = PHASE_LIGHT_END;
        continue;  // to the next turn: no evaluation
      }
      exitRetry = retry;
    }
#endif
    if (planeTestDue(phase, t, shadowT, planeRetry, shadowRetry, 3.0e38)) {
      bool marching = phase == PHASE_MARCH;
      // One call for both rays (one copy of it in the program).
      bool hit;
      float shadow, retry;
      float along = marching ? t : shadowT;
      int taken = marching ? steps : shadowSteps;
      int ended = planeSteps(marching, marching ? origin : p + n * uShadowOffset, marching ? dir : shadowDir,
                             marching ? maxDistance : lightDistance, along, taken, marching ? maxSteps : uShadowMaxSteps,
                             res, hit, shadow, retry);
      if (marching) {
        t = along;
        steps = taken;
        planeRetry = retry;
      } else {
        shadowT = along;
        shadowSteps = taken;
        shadowRetry = retry;
      }
      if (ended == 2) {
        if (marching) {
          matIndex = uPlaneWord & MATERIAL_MASK;
          object = uPlaneWord >> OBJECT_SHIFT;
          phase = hit ? PHASE_HIT : PHASE_MISS;
          shadowT = 0.0;  // the hit's gap (below): none to close
        } else {
          lightShadow = shadow;
          phase = PHASE_LIGHT_END;
        }
        continue;  // to the next turn: no evaluation
      }
    }
#endif
    // The one evaluation of the loop, repeated while no invocation of the SIMD group has
    // reached a step above (STEP_AGAIN), which then all take together.
    do {
      vec3 q;
      if (MARCH_STEPS && phase == PHASE_MARCH) {
        q = origin + dir * t;
      }
#ifndef MARCH_ONLY_CODE
      else if (phase == PHASE_NORMAL) {
        vec3 axis = vec3(k / 2 == 0 ? 1.0 : 0.0, k / 2 == 1 ? 1.0 : 0.0, k / 2 == 2 ? 1.0 : 0.0);
        q = (p - dir * (2.0 * uNormalEpsilon)) + axis * ((k & 1) == 0 ? uNormalEpsilon : -uNormalEpsilon);
      } else {
        q = (p + n * uShadowOffset) + shadowDir * shadowT;
      }
#endif
      // Only the camera ray itself stays in its tile's cone: normals, shadows and reflections
      // see the whole scene. Guards (and the members' grid) may give a shadow ray a lower bound
      // instead of the distance only where k h / t >= res: there the sample cannot lower the
      // penumbra estimate.
      gCullCount = phase == PHASE_MARCH && bounce == 0 ? gTileCullCount : 0;
      gCullBase = gTileCullBase;
      // A march's footprint hit may not come from a bound: guards give their box's distance
      // only beyond e t, e the march's tolerance (marchEpsilon) where that is the footprint's.
      float tolerance = marchEpsilon(bounce, dir);
      gGuardMinimum = phase == PHASE_SHADOW && uSoftShadows == 1            ? res * shadowT / uShadowK
                      : phase == PHASE_MARCH && tolerance > uHitEpsilon ? tolerance * t
                                                                        : 0.0;
      uint sampleMaterial, sampleObject;
      // A camera, reflection or hard shadow ray's step may be the members' grid's bound along
      // it (a soft shadow ray's samples read the distance in every direction: its penumbra).
#if defined(SDF_GRID) && !defined(SDF_GRID_NO_ALONG)
      gMarchAlong = phase == PHASE_MARCH || (phase == PHASE_SHADOW && uSoftShadows == 0);
      gMarchDirection = phase == PHASE_SHADOW ? shadowDir : dir;
#endif
      gSkipMember = phase == PHASE_MARCH && bounce > 0 ? reflectionSkip : WALK_NO_MEMBER;
      float d = sceneDistance(q, sampleMaterial, sampleObject);
      gSkipMember = WALK_NO_MEMBER;
      gMarchAlong = false;
      gGuardMinimum = 0.0;
      gCullCount = 0;

      if (MARCH_STEPS && phase == PHASE_MARCH) {
        matIndex = sampleMaterial;
        object = sampleObject;
        ++steps;
        if (d < tolerance * t && !gGridBound) {
          // The gap to the surface, which shading closes (PHASE_SHADE_BEGIN); shadowT holds it
          // until the first light's shadow ray, which sets it anew.
          shadowT = tolerance > uHitEpsilon ? d : 0.0;
          phase = PHASE_HIT;
        } else {
          t += d;
          if (t > maxDistance || steps >= maxSteps) phase = PHASE_MISS;
        }
      }
#ifndef MARCH_ONLY_CODE
      else if (phase == PHASE_NORMAL) {
        vec3 axis = vec3(k / 2 == 0 ? 1.0 : 0.0, k / 2 == 1 ? 1.0 : 0.0, k / 2 == 2 ? 1.0 : 0.0);
        gradient += axis * ((k & 1) == 0 ? d : -d);
        if (++k == 6) phase = PHASE_SHADE_BEGIN;
      } else {
        bool ended = false;
        float shadow = 1.0;
        // The members' grid's bound is a safe step, not a distance the penumbra may read.
        if (!gGridBound) {
          if (d < uHitEpsilon * max(shadowT, 1.0)) {
            ended = true;
            shadow = uUmbra;
          } else if (uSoftShadows == 1 && shadowT > 0.0) {
            res = min(res, uShadowK * d / shadowT);
            // Down to the umbra: later samples only lower res, and the factor is
            // max(res, uUmbra), or uUmbra at a hit. Either way uUmbra, so the ray ends here.
            if (uUmbraExit == 1 && res <= uUmbra) {
              ended = true;
              shadow = uUmbra;
            }
          }
        }
        if (!ended) {
          shadowT += d;
          ++shadowSteps;
          if (shadowSteps >= uShadowMaxSteps || !(shadowT < lightDistance)) {
            ended = true;
            shadow = max(res, uUmbra);
          }
        }
        if (ended) {
          lightShadow = shadow;
          phase = PHASE_LIGHT_END;
        }
      }
#endif
    } while (STEP_AGAIN((phase == PHASE_MARCH || phase == PHASE_NORMAL || phase == PHASE_SHADOW) && !planeTestDue(phase, t, shadowT, planeRetry, shadowRetry, exitRetry)));
  }
  gChainCut = true;  // the loop above ends by a return, unless the driver cut it short
#ifndef MARCH_PROBE
  if (MARCH_ONLY) storeCameraHit(CAMERA_CUT, t, 0.0, matIndex, object, steps);
#endif
  return color;
}

vec3 cameraRay(vec2 pixel) {
  vec2 uv = (2.0 * pixel - vec2(uResolution)) / float(min(uResolution.x, uResolution.y));
  return normalize(uv.x * uCameraRight + uv.y * uCameraUp + uCameraForward);
}

// The heat maps' ramp for x in [0, 1]: blue, cyan, green, yellow, red at equal spacing.
vec3 heatmap(float x) {
  const vec3 stops[5] = vec3[5](vec3(0.0, 0.0, 1.0), vec3(0.0, 1.0, 1.0), vec3(0.0, 1.0, 0.0),
                                vec3(1.0, 1.0, 0.0), vec3(1.0, 0.0, 0.0));
  float position = clamp(x, 0.0, 1.0) * 4.0;
  int segment = min(int(position), 3);
  return mix(stops[segment], stops[segment + 1], position - float(segment));
}

// lowbias32 (Chris Wellons), so that neighbouring records get unrelated colours; never black.
vec3 objectIdColor(uint index) {
  uint h = index;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return 0.25 + 0.75 * vec3(h & 0xffu, (h >> 8) & 0xffu, (h >> 16) & 0xffu) / 255.0;
}

vec3 debugColor(FirstHit first, float meanSteps, float evaluations) {
  if (uDebugView == VIEW_STEPS) return heatmap(meanSteps / uStepsFullScale);
  if (uDebugView == VIEW_COST) return heatmap(evaluations / uCostFullScale);
  float t = first.surface.w;
  if (t < 0.0) return vec3(0.0);
  if (uDebugView == VIEW_NORMALS) return first.surface.xyz * 0.5 + 0.5;
  // Logarithmic, so that near detail keeps contrast while maxDistance is hundreds of units.
  if (uDebugView == VIEW_DEPTH) return vec3(1.0 - log(1.0 + t) / log(1.0 + uMaxDistance));
  if (uDebugView == VIEW_OBJECT_ID) return objectIdColor(first.object);
  return vec3(first.shadow);
}

// This work group's counters, as frameCounters: summed here, added to the frame's once.
shared uint sGroupCounters[8];
// Pass 2: each invocation's sample colour and whether its chain was cut, summed per pixel.
shared vec3 sRefineColor[GROUP_INVOCATIONS];
shared bool sRefineCut[GROUP_INVOCATIONS];

// Adds to the 64-bit pair at [low], [low + 1]: the one add that wraps the low word carries.
void addToGroup(int low, uint value) {
  uint before = atomicAdd(sGroupCounters[low], value);
  if (before > 0xffffffffu - value) atomicAdd(sGroupCounters[low + 1], 1u);
}

// NOTE: nothing added where the group counted nothing (the refine list's pass counts nothing,
// and most groups cut no chain): every group's adds go to the same eight words, and at
// 3840x2160 the refine list's 260 000 groups took its pass 0.88 ms with them (NVIDIA H100,
// 2026-12-24). SDF_ADD_ZEROS (RAYMARCH_ADD_ZEROS=on): added all the same, for an A/B run.
void addGroupToFrame(int low) {
  uint value = sGroupCounters[low];
  uint high = sGroupCounters[low + 1];
#ifndef SDF_ADD_ZEROS
  if (value == 0u && high == 0u) return;
#endif
  uint before = atomicAdd(frameCounters[low], value);
  uint carry = high + (before > 0xffffffffu - value ? 1u : 0u);
  if (carry != 0u) atomicAdd(frameCounters[low + 1], carry);
}

// The tile's slot in TileCulls (sdf.lib.glsl): tiles of the image, row by row.
uint tileIndex(ivec2 tile) {
  int tilesX = (uResolution.x + CONE_TILE - 1) / CONE_TILE;
  return uint(tile.y * tilesX + tile.x) * uint(TILE_SLOT);
}

// Where this pixel's camera rays may start (the cone pre-pass's distance for its tile).
float cameraStart(ivec2 pixel) {
  return uUseConeStart == 1 ? imageLoad(uConeStart, pixel / CONE_TILE).r : 0.0;
}

// Where the cone pre-pass ran, the pixel's camera rays use its tile's culled list.
void selectTileCulls(ivec2 pixel) {
  gTileCullCount = 0;
  if (uPrePass != 1 || uUseTileCulls != 1) return;
  uint base = tileIndex(pixel / CONE_TILE);
  gTileCullCount = int(tileCulls[base]);
  gTileCullBase = base + 2u;
}

// The pre-pass's scene evaluations for this pixel's tile, shared among the tile's pixels in
// the region: the Cost view then sums to the frame's counters.
float tileEvaluationShare(ivec2 pixel) {
  if (uPrePass != 1) return 0.0;
  ivec2 lo = max(pixel / CONE_TILE * CONE_TILE, uRegionOrigin);
  ivec2 hi = min(pixel / CONE_TILE * CONE_TILE + CONE_TILE, uRegionEnd);
  return float(tileCulls[tileIndex(pixel / CONE_TILE) + 1u]) / float((hi.x - lo.x) * (hi.y - lo.y));
}

// `samples` camera rays of the pixel (linear colour): 4, the 2x2 grid at quarter-pixel
// offsets, or 1 through its centre; the first sample gives the surface data; `steps` gets
// the camera rays' steps. NOTE: one call of radiance for both (see sceneNormal).
// The 2x2 grid's sample offsets within a pixel.
const vec2 GRID_OFFSETS[4] = vec2[4](vec2(0.25, 0.25), vec2(0.75, 0.25), vec2(0.25, 0.75), vec2(0.75, 0.75));

// The pixel's colour from `samples` camera rays: the 2x2 grid (4), or one ray at the grid's
// sample `gridSample` (0 to 3), or at the centre (gridSample < 0).
// NOTE: the kernel's one call of radiance (each call is a copy of the scene walk).
// Pass 5: the queued reflection `resume` instead of a camera ray.
vec3 pixelColor(ivec2 pixel, int samples, int gridSample, BounceRay resume, out FirstHit first, out uint steps) {
  vec3 color = vec3(0.0);
  steps = 0u;
  float tStart = PASS == 5 ? 0.0 : cameraStart(pixel);
  for (int s = 0; s < samples; ++s) {
    FirstHit sampleHit;
    vec2 offset = samples == 4 ? GRID_OFFSETS[s] : gridSample >= 0 ? GRID_OFFSETS[gridSample] : vec2(0.5);
    bool resumed = PASS == 5;
    vec3 origin = resumed ? resume.origin : uCameraPosition;
    vec3 dir = resumed ? resume.dir.xyz : cameraRay(vec2(pixel) + offset);
    color += radiance(origin, dir, tStart, resumed ? 1 : 0, resume.lit, resume.dir.w, resume.skip, sampleHit);
    steps += uint(sampleHit.steps);
    if (s == 0) first = sampleHit;
  }
  return samples == 4 ? color * 0.25 : color;
}

// Whether no ray of the cone (apex o, unit axis, spread as in coneStart) meets the sphere
// (c, r) for ray distances in [t0, t1]. A ray's point at t lies within t * spread of the axis
// point, so it is at least f(t) = |o + axis t - c| - spread t from c; f is convex, so its
// least value on [t0, t1] is at the clamped stationary point.
bool coneMissesSphere(vec3 o, vec3 axis, float spread, float t0, float t1, vec3 c, float r) {
  if (spread >= 0.99) return false;
  vec3 v = c - o;
  float tc = dot(v, axis);
  float h = length(v - axis * tc);
  float t = clamp(tc + spread * h / sqrt(1.0 - spread * spread), t0, t1);
  return length(vec2(t - tc, h)) - spread * t > r;
}

// Per-tile culling: the cullable guards whose boxes (by their bounding spheres, with a margin
// above the hit tolerance) no camera ray of the tile meets beyond its start, outermost first,
// up to CULL_CAPACITY. Guards that meet the cone are entered; other subtrees skipped whole.
void cullTile(uint base, vec3 axis, float spread, float start) {
  int count = 0;
  if (uUseTileCulls == 1 && start < CONE_ALL_MISS) {
    float margin = 1e-3 + 2.0 * uHitEpsilon * uMaxDistance;
    for (int i = 0; i < uNodeCount && count < CULL_CAPACITY; ++i) {
      uvec4 header = nodes[i].header;
      if (header.x != OP_GUARD) continue;
      if (header.w == GUARD_CULLABLE) {
        vec3 lo = nodes[i].p0.xyz, hi = nodes[i].p1.xyz;
        if (!coneMissesSphere(uCameraPosition, axis, spread, start, uMaxDistance, 0.5 * (lo + hi),
                              0.5 * length(hi - lo) + margin))
          continue;  // in the cone: look inside
        tileCulls[base + 2u + uint(count)] = uint(i);
        ++count;
      }
      i = int(header.z) - 1;  // culled, or not cullable (then nothing inside is)
    }
  }
  tileCulls[base] = uint(count);
}

// Pass 3: the tile's cone. It holds every camera ray of the tile's pixels (any offset within
// a pixel): the spread is the largest chord between the axis and a corner's direction.
void coneTile(ivec2 tile) {
  ivec2 lo = tile * CONE_TILE;
  if (lo.x >= uRegionEnd.x || lo.y >= uRegionEnd.y) return;
  vec2 a = vec2(lo), b = vec2(min(lo + CONE_TILE, uResolution));
  vec3 axis = cameraRay(0.5 * (a + b));
  float spread = max(max(length(cameraRay(a) - axis), length(cameraRay(vec2(b.x, a.y)) - axis)),
                     max(length(cameraRay(vec2(a.x, b.y)) - axis), length(cameraRay(b) - axis)));
  float start = coneStart(uCameraPosition, axis, spread);
  imageStore(uConeStart, tile, vec4(start));
  uint base = tileIndex(tile);
  cullTile(base, axis, spread, start);
  tileCulls[base + 1u] = gEvaluations;  // the pre-pass's work for this tile
}

// Whether a surface pattern is minified at the primary hit: fewer than two pixels across a
// cell (the pixel's footprint t * angle against the cell as seen, size * |cos|), where one
// ray a pixel aliases (the far checker floor). The primary pass marks such pixels.
bool patternMinified(ivec2 pixel, FirstHit first) {
  if (first.cell <= 0.0 || first.surface.w < 0.0) return false;
  float angle = length(cameraRay(vec2(pixel) + vec2(1.5, 0.5)) - cameraRay(vec2(pixel) + 0.5));
  return first.cell < 2.0 * first.surface.w * angle;
}

// Pass 0 or 1: the pixel's colour (as shown: gamma-encoded, or a debug view's), its surface
// and, in pass 1, the primary sample that the refine list compares.
void storePixel(ivec2 pixel, vec3 color, FirstHit first) {
  imageStore(uColor, pixel, vec4(color, 1.0));
  imageStore(uSurface, pixel, first.surface);
  if (PASS == 1) {
    float id = first.surface.w < 0.0 ? 0.0 : float(first.object + 1u);
    vec3 compared = uDebugView == VIEW_SHADED ? demodulated(color, first.demod) : color;
    imageStore(uPrimary, pixel, packPrimary(compared, patternMinified(pixel, first) ? -id : id, first.surface));
  }
}

// The queue's next pixel (gPixel, its first camera ray and start): of the region in passes 0
// and 1, of the refine list in pass 2; in pass 5 the bounce queue's next reflection (gResume,
// its direction; no tile's culls: those are the camera rays'). False once the queue is empty.
bool nextQueuedPixel(out vec3 dir, out float tStart) {
  ivec2 block = ivec2(LOCAL_SIZE_X, LOCAL_SIZE_Y);
  ivec2 blocks = (uRegionEnd - uRegionOrigin + block - 1) / block;
  uint total = PASS == 2   ? refineCount
               : PASS == 5 ? min(bounceCount, uBounceCapacity)
                            : uint(blocks.x * blocks.y) * GROUP_INVOCATIONS;
  dir = vec3(0.0);
  tStart = 0.0;
  for (;;) {
    uint index = atomicAdd(pixelNext, 1u);
    if (index >= total) return false;
    ivec2 pixel;
    if (PASS == 5) {
      gResume = bounceRays[index];
      gPixel = ivec2(gResume.pixel & 0xffffu, gResume.pixel >> 16);
      gPixelWord = gResume.pixel;
      gSample = 0;
      gSampleSum = vec3(0.0);
      dir = gResume.dir.xyz;
      return true;
    }
    if (PASS == 2) {
      uint word = refinePixels[index];
      pixel = ivec2(word & 0xffffu, word >> 16);
    } else {
      int b = int(index / GROUP_INVOCATIONS), within = int(index % GROUP_INVOCATIONS);
      pixel = uRegionOrigin + ivec2(b % blocks.x, b / blocks.x) * block + ivec2(within % LOCAL_SIZE_X, within / LOCAL_SIZE_X);
      if (pixel.x >= uRegionEnd.x || pixel.y >= uRegionEnd.y) continue;
    }
    gPixel = pixel;
    gPixelWord = uint(pixel.x) | (uint(pixel.y) << 16);
    gSample = 0;
    gSampleSum = vec3(0.0);
    selectTileCulls(pixel);
    dir = cameraRay(vec2(pixel) + (gQueueSamples == 4 ? GRID_OFFSETS[0] : vec2(0.5)));
    tStart = cameraStart(pixel);
    return true;
  }
}

bool nextQueuedChain(vec3 color, FirstHit first, out vec3 dir, out float tStart) {
  // NOTE: written on every path, so that no reflection's state stays live across radiance's
  // loop (pass 5 reads it right after this call).
  uint resumeDemod = gResume.demod;
  gResume = BounceRay(vec3(0.0), 0u, vec4(0.0), vec3(0.0), 0u, 0xffffffffu);
  gQueuedSteps += uint(first.steps);
  gSampleSum += color;
  if (++gSample < gQueueSamples) {  // the pixel's next sample
    dir = cameraRay(vec2(gPixel) + GRID_OFFSETS[gSample]);
    tStart = cameraStart(gPixel);
    return true;
  }
  vec3 shaded = pow(max(gQueueSamples == 4 ? gSampleSum * 0.25 : gSampleSum, vec3(0.0)), vec3(uInvGamma));
  if (PASS == 2) {
    imageStore(uColor, gPixel, vec4(shaded, uRefinedAlpha));
  } else if (PASS == 5) {  // as pass 5 without the queue
    imageStore(uColor, gPixel, vec4(shaded, 1.0));
    uvec4 primary = imageLoad(uPrimary, gPixel);
    primary.w = packRgb9e5(demodulated(shaded, resumeDemod));
    imageStore(uPrimary, gPixel, primary);
  } else {
    storePixel(gPixel, shaded, first);
  }
  // NOTE: llvmpipe's loop limit: at most uPixelQueueCap chains an invocation.
  gQueuedPixels += gQueueSamples;
  if (uPixelQueueCap > 0 && gQueuedPixels + gQueueSamples > uPixelQueueCap) return false;
  return nextQueuedPixel(dir, tStart);
}

// The refine list's work group's primary samples and the ring of their neighbours, loaded
// and decoded once into shared memory: (LOCAL_SIZE_X + 2) x (LOCAL_SIZE_Y + 2) texels, 1.9
// loads a pixel with 8x4 groups against 5 each pixel of its own. On an H100 (2026-12-25,
// bench/gpu_primary_texel.sh) the pass at 3840x2160 took 0.226 ms with two RGBA32F images,
// 0.184 with the one texel, 0.175 to 0.178 with this tile; several pixels an invocation, or
// one atomicAdd a group, were slower or the same (docs/performance.md).
// NOTE: only in the programs that run pass 4 (not the other passes' own, PASS_ONLY).
#if !defined(PASS_ONLY) || PASS_ONLY == 4
const int LIST_TILE_X = LOCAL_SIZE_X + 2, LIST_TILE_Y = LOCAL_SIZE_Y + 2;
shared vec4 sListColor[LIST_TILE_X * LIST_TILE_Y];    // rgb: the colour compared, a: the id
shared vec4 sListSurface[LIST_TILE_X * LIST_TILE_Y];  // xyz: the normal, w: t
ivec2 gListTileOrigin;  // the tile's first texel: the group's first pixel - (1, 1)

void loadListTile() {
  gListTileOrigin = uTestOrigin + ivec2(gl_WorkGroupID.xy) * ivec2(LOCAL_SIZE_X, LOCAL_SIZE_Y) - 1;
  for (uint k = gl_LocalInvocationIndex; k < uint(LIST_TILE_X * LIST_TILE_Y); k += GROUP_INVOCATIONS) {
    uvec4 texel = imageLoad(uPrimary, gListTileOrigin + ivec2(int(k) % LIST_TILE_X, int(k) / LIST_TILE_X));
    sListColor[k] = vec4(unpackRgb9e5(texel.w), uintBitsToFloat(texel.y));
    sListSurface[k] = vec4(fromOctahedral(unpackSnorm2x16(texel.z)), uintBitsToFloat(texel.x));
  }
}

int listSlot(ivec2 pixel) {
  ivec2 q = pixel - gListTileOrigin;
  return q.y * LIST_TILE_X + q.x;
}

// Refine list: does this pixel's primary sample differ from a neighbour's (in the region's
// columns, below its end: the bands so far)
// in object, normal or colour (by more than 0.1, 26/255), or is the depth not linear across
// it (a step, not the steady growth of a tilted plane), or is its pattern minified (object id
// stored negative)? Then it gets the 2x2 grid. From the group's tile (loadListTile).
bool isEdge(ivec2 pixel) {
  vec4 mine = sListColor[listSlot(pixel)], surface = sListSurface[listSlot(pixel)];
  if (mine.a < 0.0) return true;
  const ivec2 around[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
  float t[4];
  bool inside[4];
  for (int k = 0; k < 4; ++k) {
    ivec2 q = pixel + around[k];
    inside[k] = q.x >= uRegionOrigin.x && q.y >= 0 && all(lessThan(q, uRegionEnd));
    t[k] = surface.w;
    if (!inside[k]) continue;
    vec4 other = sListColor[listSlot(q)], s = sListSurface[listSlot(q)];
    t[k] = s.w;
    if (other.a != mine.a) return true;
    if (any(greaterThan(abs(other.rgb - mine.rgb), vec3(0.1)))) return true;
    if (surface.w >= 0.0 && dot(s.xyz, surface.xyz) < 0.95) return true;
  }
  if (surface.w < 0.0) return false;
  // Second differences of depth across the pixel, horizontal and vertical (where both
  // neighbours are there: at the image's border one side would make it a first difference,
  // which a tilted plane's steady growth passes).
  return (inside[0] && inside[1] && abs(t[0] + t[1] - 2.0 * surface.w) > 0.01 * surface.w) ||
         (inside[2] && inside[3] && abs(t[2] + t[3] - 2.0 * surface.w) > 0.01 * surface.w);
}
#endif

#ifdef SDF_RESIDENCY
// RAYMARCH_RESIDENCY=on (a probe, where the driver has GL_NV_shader_thread_group): per pass
// and SM (gl_SMIDNV) the work groups running on it now (residency[pass * 2048 + sm]) and the
// most at once (residency[pass * 2048 + 1024 + sm]), which render::Renderer::residency reads;
// after them (RESIDENCY_SIMD) the grid's SIMD counts (gGridSimd) as 64-bit pairs, which
// render::Renderer::gridSimd reads.
layout(std430, binding = 16) buffer Residency { uint residency[]; };
const uint RESIDENCY_SIMD = 8u * 2048u;
#ifdef GRID_SIMD_COUNTS
shared uint sGridSimd[14];
#endif
#endif

#ifdef SDF_SHARED_PAD
// RAYMARCH_SHARED_PAD=BYTES (an occupancy probe, bench/gpu_occupancy.sh): that much more shared
// memory a work group, so that fewer groups fit an SM; read only where no frame goes
// (uResolution.x < 0), so that the compiler keeps it.
shared uint sPad[SDF_SHARED_PAD];
#endif

void main() {
  // The refine list's pass counts nothing: none of the group's counters, nor their barriers.
  if (PASS != 4) {
    if (gl_LocalInvocationIndex == 0u)
      for (int i = 0; i < 8; ++i) sGroupCounters[i] = 0u;
#ifdef GRID_SIMD_COUNTS
    if (gl_LocalInvocationIndex == 0u)
      for (int i = 0; i < 14; ++i) sGridSimd[i] = 0u;
#endif
#ifdef SDF_SHARED_PAD
    if (uResolution.x < 0) sGroupCounters[7] = sPad[gl_LocalInvocationIndex % uint(SDF_SHARED_PAD)];
#endif
    memoryBarrierShared();
    barrier();
  }
#if defined(SDF_RESIDENCY) && defined(GL_NV_shader_thread_group)
  uint residencySlot = uint(PASS) * 2048u + min(gl_SMIDNV, 1023u);
  if (gl_LocalInvocationIndex == 0u) atomicMax(residency[residencySlot + 1024u], atomicAdd(residency[residencySlot], 1u) + 1u);
#endif

  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + uRegionOrigin;
  // NOTE: no early return: every invocation of the group must reach the barriers.
  if (PASS == 4) {
    // The refine list: the pixels whose primary sample differs from a neighbour's.
#if !defined(PASS_ONLY) || PASS_ONLY == 4
    loadListTile();
    memoryBarrierShared();
    barrier();
    pixel = ivec2(gl_GlobalInvocationID.xy) + uTestOrigin;
    if (pixel.x < uTestEnd.x && pixel.y < uTestEnd.y && isEdge(pixel)) {
      uint entry = atomicAdd(refineCount, 1u);
      refinePixels[entry] = uint(pixel.x) | (uint(pixel.y) << 16);
      uint groups = (entry * 4u) / GROUP_INVOCATIONS + 1u;
      atomicMax(refineGroups[0], min(groups, uMaxGroupsX));
      if (groups > uMaxGroupsX) atomicMax(refineGroups[1], (groups + uMaxGroupsX - 1u) / uMaxGroupsX);
    }
#endif
  } else if (PASS == 3) {
    // One invocation a tile of the image, from the one holding the region's first pixel.
    gEvaluations = 0u;
    gPrimitiveEvaluations = 0u;
    coneTile(ivec2(gl_GlobalInvocationID.xy) + uRegionOrigin / CONE_TILE);
    addToGroup(2, gEvaluations);
    addToGroup(4, gPrimitiveEvaluations);
  } else {
    // Pass 2: one sample of a listed pixel an invocation, four in a row a pixel (the work
    // groups in a row, from the list). Else a pixel of the region an invocation: the naive
    // path traces the fixed grid with AA, the primary pass one ray.
    // Pass 5: one queued reflection an invocation. With the pixel queue (passes 0, 1, 2, 5)
    // an invocation takes its pixels from the queue instead (nextQueuedPixel).
    // (The indirect passes' groups fill rows of at most uMaxGroupsX.)
    uint index = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * GROUP_INVOCATIONS + gl_LocalInvocationIndex;
    int gridSample = -1;
    bool traced = pixel.x < uRegionEnd.x && pixel.y < uRegionEnd.y;
    BounceRay resume = BounceRay(vec3(0.0), 0u, vec4(0.0), vec3(0.0), 0u, 0xffffffffu);
    if (PASS == 2) {
      traced = index / 4u < refineCount;
      gridSample = int(index & 3u);
      uint word = traced ? refinePixels[index / 4u] : 0u;
      pixel = ivec2(word & 0xffffu, word >> 16);
    } else if (PASS == 5) {
      traced = index < min(bounceCount, uBounceCapacity);
      if (traced) resume = bounceRays[index];
      pixel = ivec2(resume.pixel & 0xffffu, resume.pixel >> 16);
    }
    gEvaluations = 0u;
    gPrimitiveEvaluations = 0u;
    vec3 color = vec3(0.0);
    FirstHit first;
    uint cameraSteps = 0u;
    int samples = uSupersample == 1 && PASS == 0 ? 4 : 1;
#ifndef SDF_NO_PATTERN_FILTER
    gSampleSpacing = samples == 4 || PASS == 2 ? 0.5 : 1.0;
#endif
    bool single = samples == 1 && (PASS == 0 || PASS == 1) && uDebugView == VIEW_SHADED;
#ifndef SDF_NO_BOUNCE_QUEUE
    gDeferBounce = uDeferBounces == 1 && single;
#endif
#ifndef SDF_NO_PIXEL_QUEUE
    gPixelQueue = uPixelQueue == 1 && (single || (PASS == 2 && uQueueRefine == 1) || PASS == 5);
#endif
    gPixelWord = uint(pixel.x) | (uint(pixel.y) << 16);
    if (gPixelQueue) {
      gQueueSamples = PASS == 2 ? 4 : 1;
      vec3 unusedDir;
      float unusedStart;
      traced = nextQueuedPixel(unusedDir, unusedStart);
      pixel = gPixel;
      resume = gResume;
      gridSample = PASS == 2 ? 0 : -1;
    }
    if (traced) {
      if (PASS != 5) selectTileCulls(pixel);
      color = pixelColor(pixel, samples, gridSample, resume, first, cameraSteps);
    }
    bool cut = gChainCut;
    if (gPixelQueue) {
      cameraSteps = gQueuedSteps;  // its pixels written as their chains ended
    } else if (PASS == 2) {
      sRefineColor[gl_LocalInvocationIndex] = color;
      sRefineCut[gl_LocalInvocationIndex] = gChainCut;
      memoryBarrierShared();
      barrier();
      cut = false;
      if (traced && gridSample == 0) {
        uint k = gl_LocalInvocationIndex;
        vec3 sum = sRefineColor[k] + sRefineColor[k + 1u] + sRefineColor[k + 2u] + sRefineColor[k + 3u];
        cut = sRefineCut[k] || sRefineCut[k + 1u] || sRefineCut[k + 2u] || sRefineCut[k + 3u];
        imageStore(uColor, pixel, vec4(pow(max(sum * 0.25, vec3(0.0)), vec3(uInvGamma)), uRefinedAlpha));
      }
    } else if (PASS == 5) {
      // The pixel's whole chain now: its colour, and the primary colour that the refine list
      // compares (its object id as pass 1 left it).
      if (traced) {
        vec3 shaded = pow(max(color, vec3(0.0)), vec3(uInvGamma));
        imageStore(uColor, pixel, vec4(shaded, 1.0));
        uvec4 primary = imageLoad(uPrimary, pixel);
        primary.w = packRgb9e5(demodulated(shaded, resume.demod));
        imageStore(uPrimary, pixel, primary);
      }
    } else if (traced && PASS != 6 && !SHADOW_PASS) {  // (the camera and shadow passes write their records alone)
      if (uDebugView == VIEW_SHADED)
        color = pow(max(color, vec3(0.0)), vec3(uInvGamma));
      else
        color = debugColor(first, float(cameraSteps) / float(samples),
                           float(gEvaluations + gCameraEvaluations) + tileEvaluationShare(pixel));
      storePixel(pixel, color, first);
    }
    // (Where the camera pass marched, its counters have the camera rays' steps.)
    if (uCameraHits == 0 || PASS == 6) addToGroup(0, cameraSteps);
    addToGroup(2, gEvaluations);
    addToGroup(4, gPrimitiveEvaluations);
    // (Pass 0 or 1 traces again what the shadow pass's cut chains left.)
    addToGroup(6, cut && !SHADOW_PASS ? 1u : 0u);
#ifdef GRID_SIMD_COUNTS
    for (int i = 0; i < 7; ++i) {
      uint before = atomicAdd(sGridSimd[2 * i], gGridSimd[i]);
      if (before > 0xffffffffu - gGridSimd[i]) atomicAdd(sGridSimd[2 * i + 1], 1u);
    }
#endif
  }

  if (PASS == 4) {
#if defined(SDF_RESIDENCY) && defined(GL_NV_shader_thread_group)
    barrier();
    if (gl_LocalInvocationIndex == 0u) atomicAdd(residency[residencySlot], 0xffffffffu);
#endif
    return;
  }
  memoryBarrierShared();
  barrier();
  if (gl_LocalInvocationIndex == 0u) {
    addGroupToFrame(0);
    addGroupToFrame(2);
    addGroupToFrame(4);
    addGroupToFrame(6);
#if defined(SDF_RESIDENCY) && defined(GL_NV_shader_thread_group)
    atomicAdd(residency[residencySlot], 0xffffffffu);  // this group ends (the barrier above)
#endif
#ifdef GRID_SIMD_COUNTS
    for (uint i = 0u; i < 7u; ++i) {
      uint value = sGridSimd[2u * i];
      uint before = atomicAdd(residency[RESIDENCY_SIMD + 2u * i], value);
      uint carry = sGridSimd[2u * i + 1u] + (before > 0xffffffffu - value ? 1u : 0u);
      if (carry != 0u) atomicAdd(residency[RESIDENCY_SIMD + 2u * i + 1u], carry);
    }
#endif
  }
}
