#version 450 core
// raymarch: sphere tracing of a flattened SDF scene tree, classic Phong shading.
//
// The scene arrives in storage buffers (see src/render/gpu_scene.h for the C++ side):
// nodes[] is the scene tree in postfix order. Primitives push (distance, material) on a
// small stack; operators pop their children and push the result. Changing a number in the
// scene only rewrites the buffers; the shader never needs recompiling for it.

#ifndef LOCAL_SIZE_X
#define LOCAL_SIZE_X 8
#endif
#ifndef LOCAL_SIZE_Y
#define LOCAL_SIZE_Y 8
#endif
#define MAX_STACK 16
#define NO_MATERIAL 0xffffffffu

layout(local_size_x = LOCAL_SIZE_X, local_size_y = LOCAL_SIZE_Y) in;

layout(rgba32f, binding = 0) uniform writeonly image2D uColor;
// xyz: world normal of the first hit, w: ray distance t (-1 where the ray missed).
layout(rgba32f, binding = 1) uniform writeonly image2D uSurface;

// Node opcodes: keep in sync with src/render/gpu_scene.h.
const uint OP_SPHERE = 0u;
const uint OP_BOX = 1u;
const uint OP_PLANE = 2u;
const uint OP_TORUS = 3u;
const uint OP_CAPSULE = 4u;
const uint OP_UNION = 100u;
const uint OP_MORPH = 101u;

struct Node {
  uvec4 header;              // x: opcode, y: material index (or NO_MATERIAL)
  vec4 p0;                   // shape parameters / operator parameter
  vec4 p1;
  vec4 objectFromWorld[3];   // rows of an affine 3x4 matrix
  vec4 extra;                // x: world-from-object distance scale
};

struct Material {
  vec4 color;     // rgb, a: 1 if reflective
  vec4 pattern;   // x: 0 none, 1 checker; y: cell size
  vec4 colorB;    // second pattern colour
};

struct PointLight {
  vec4 position;      // xyz
  vec4 color;         // rgb, a: diffuse strength
  vec4 ambient;       // rgb
  vec4 specular;      // x: strength, y: exponent
  vec4 attenuation;   // x: constant, y: linear, z: quadratic
};

layout(std430, binding = 0) readonly buffer Nodes { Node nodes[]; };
layout(std430, binding = 1) readonly buffer Materials { Material materials[]; };
layout(std430, binding = 2) readonly buffer Lights { PointLight lights[]; };

uniform ivec2 uResolution;
uniform int uNodeCount;
uniform int uLightCount;
uniform vec3 uCameraPosition;
uniform vec3 uCameraRight;
uniform vec3 uCameraUp;
uniform vec3 uCameraForward;   // already scaled by the focal length
uniform vec3 uSkyColor;
uniform vec3 uSkyGradient;     // sky = uSkyColor + uSkyGradient * dir.y
uniform int uMaxSteps;
uniform float uHitEpsilon;     // relative: a hit when d < uHitEpsilon * t
uniform float uMaxDistance;
uniform int uReflectionMaxSteps;
uniform float uReflectionMaxDistance;
uniform int uSoftShadows;      // 1 soft, 0 hard
uniform float uShadowK;
uniform int uShadowMaxSteps;
uniform float uShadowOffset;
uniform float uUmbra;
uniform float uNormalEpsilon;
uniform int uBounces;
uniform int uSupersample;      // 1: 2x2 grid per pixel
uniform float uInvGamma;

// ---- distance functions (exact; see docs/reference-design.md) ----
float sdSphere(vec3 p, float r) { return length(p) - r; }

float sdBox(vec3 p, vec3 halfSize) {
  vec3 q = abs(p) - halfSize;
  return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}

float sdPlane(vec3 p, vec3 n, float offset) { return dot(p, n) - offset; }

float sdTorus(vec3 p, vec2 radii) {
  vec2 q = vec2(length(p.xz) - radii.x, p.y);
  return length(q) - radii.y;
}

float sdCapsule(vec3 p, vec3 a, vec3 b, float r) {
  vec3 pa = p - a, ba = b - a;
  float h = clamp(dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
  return length(pa - ba * h) - r;
}

float primitiveDistance(Node node, vec3 pWorld) {
  vec4 pw = vec4(pWorld, 1.0);
  vec3 p = vec3(dot(node.objectFromWorld[0], pw), dot(node.objectFromWorld[1], pw),
                dot(node.objectFromWorld[2], pw));
  float d;
  uint op = node.header.x;
  if (op == OP_SPHERE) d = sdSphere(p, node.p0.x);
  else if (op == OP_BOX) d = sdBox(p, node.p0.xyz);
  else if (op == OP_PLANE) d = sdPlane(p, node.p0.xyz, node.p0.w);
  else if (op == OP_TORUS) d = sdTorus(p, node.p0.xy);
  else d = sdCapsule(p, node.p0.xyz, node.p1.xyz, node.p1.w);
  return d * node.extra.x;
}

// Scene distance at p; `material` receives the nearest surface's material index.
float sceneDistance(vec3 p, out uint material) {
  float stackD[MAX_STACK];
  uint stackM[MAX_STACK];
  int top = 0;
  for (int i = 0; i < uNodeCount; ++i) {
    Node node = nodes[i];
    uint op = node.header.x;
    if (op < OP_UNION) {
      stackD[top] = primitiveDistance(node, p);
      stackM[top] = node.header.y;
      ++top;
    } else {
      float b = stackD[top - 1];
      uint mb = stackM[top - 1];
      float a = stackD[top - 2];
      uint ma = stackM[top - 2];
      --top;
      if (op == OP_UNION) {
        bool takeA = a <= b;
        stackD[top - 1] = takeA ? a : b;
        stackM[top - 1] = takeA ? ma : mb;
      } else {  // OP_MORPH
        float f = node.p0.x;
        stackD[top - 1] = mix(a, b, f);
        stackM[top - 1] = node.header.y != NO_MATERIAL ? node.header.y : (f < 0.5 ? ma : mb);
      }
    }
  }
  material = stackM[0];
  return stackD[0];
}

float sceneDistance(vec3 p) {
  uint unused;
  return sceneDistance(p, unused);
}

vec3 sceneNormal(vec3 p) {
  vec2 e = vec2(uNormalEpsilon, 0.0);
  return normalize(vec3(sceneDistance(p + e.xyy) - sceneDistance(p - e.xyy),
                        sceneDistance(p + e.yxy) - sceneDistance(p - e.yxy),
                        sceneDistance(p + e.yyx) - sceneDistance(p - e.yyx)));
}

// Sphere tracing. Returns the distance t of the hit, or -1 when the ray misses.
float march(vec3 origin, vec3 dir, int maxSteps, float maxDistance, out uint material) {
  float t = 0.0;
  material = NO_MATERIAL;
  for (int i = 0; i < maxSteps; ++i) {
    float d = sceneDistance(origin + dir * t, material);
    if (d < uHitEpsilon * t) return t;
    t += d;
    if (t > maxDistance) break;
  }
  return -1.0;
}

// Penumbra estimate res = min(res, k*h/t) along the normalised direction to the light.
float shadowFactor(vec3 origin, vec3 toLight, float lightDistance) {
  float res = 1.0;
  float t = 0.0;
  for (int i = 0; i < uShadowMaxSteps && t < lightDistance; ++i) {
    float h = sceneDistance(origin + toLight * t);
    if (h < uHitEpsilon * max(t, 1.0)) return uUmbra;
    if (uSoftShadows == 1 && t > 0.0) res = min(res, uShadowK * h / t);
    t += h;
  }
  return max(res, uUmbra);
}

vec3 albedo(Material m, vec3 p) {
  if (m.pattern.x == 1.0) {
    vec3 cell = floor(p / m.pattern.y);
    float parity = mod(cell.x + cell.y + cell.z, 2.0);
    return parity < 0.5 ? m.color.rgb : m.colorB.rgb;
  }
  return m.color.rgb;
}

vec3 shade(vec3 p, vec3 n, vec3 viewDir, Material m) {
  vec3 base = albedo(m, p);
  vec3 color = vec3(0.0);
  for (int i = 0; i < uLightCount; ++i) {
    PointLight light = lights[i];
    vec3 toLight = light.position.xyz - p;
    float d = length(toLight);
    vec3 l = toLight / d;
    float attenuation =
        1.0 / (light.attenuation.x + light.attenuation.y * d + light.attenuation.z * d * d);
    float shadow = shadowFactor(p + n * uShadowOffset, l, d);
    float diffuse = light.color.a * max(dot(n, l), 0.0);
    float specular =
        light.specular.x * pow(max(dot(reflect(-l, n), -viewDir), 0.0), light.specular.y);
    color += attenuation * (light.ambient.rgb * base +
                            shadow * light.color.rgb * (diffuse * base + specular));
  }
  return color;
}

vec3 sky(vec3 dir) { return uSkyColor + uSkyGradient * dir.y; }

// One camera ray with its reflection chain; `surface` gets the first hit's normal and t.
vec3 radiance(vec3 origin, vec3 dir, out vec4 surface) {
  uint matIndex;
  float t = march(origin, dir, uMaxSteps, uMaxDistance, matIndex);
  if (t < 0.0) {
    surface = vec4(0.0, 0.0, 0.0, -1.0);
    return sky(dir);
  }
  vec3 p = origin + dir * t;
  vec3 n = sceneNormal(p);
  surface = vec4(n, t);
  Material m = materials[matIndex];
  vec3 color = shade(p, n, dir, m);
  vec3 previous = color;
  bool reflective = m.color.a > 0.5;
  for (int bounce = 1; bounce <= uBounces && reflective; ++bounce) {
    dir = reflect(dir, n);
    origin = p + n * uShadowOffset;
    float tb = march(origin, dir, uReflectionMaxSteps, uReflectionMaxDistance, matIndex);
    // NOTE: a miss ends the chain with the sky; the origin never moves backwards.
    if (tb < 0.0) {
      color += sky(dir) * previous / float(bounce);
      break;
    }
    p = origin + dir * tb;
    n = sceneNormal(p);
    m = materials[matIndex];
    vec3 hit = shade(p, n, dir, m);
    color += hit * previous / float(bounce);
    previous = hit;
    reflective = m.color.a > 0.5;
  }
  return color;
}

vec3 cameraRay(vec2 pixel) {
  vec2 uv = (2.0 * pixel - vec2(uResolution)) / float(min(uResolution.x, uResolution.y));
  return normalize(uv.x * uCameraRight + uv.y * uCameraUp + uCameraForward);
}

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (pixel.x >= uResolution.x || pixel.y >= uResolution.y) return;
  vec3 color = vec3(0.0);
  vec4 surface;
  if (uSupersample == 1) {
    // A fixed 2x2 grid at quarter-pixel offsets; the first sample gives the surface data.
    const vec2 offsets[4] = vec2[4](vec2(0.25, 0.25), vec2(0.75, 0.25), vec2(0.25, 0.75),
                                    vec2(0.75, 0.75));
    for (int s = 0; s < 4; ++s) {
      vec4 sampleSurface;
      color += radiance(uCameraPosition, cameraRay(vec2(pixel) + offsets[s]), sampleSurface);
      if (s == 0) surface = sampleSurface;
    }
    color *= 0.25;
  } else {
    color = radiance(uCameraPosition, cameraRay(vec2(pixel) + 0.5), surface);
  }
  color = pow(max(color, vec3(0.0)), vec3(uInvGamma));
  imageStore(uColor, pixel, vec4(color, 1.0));
  imageStore(uSurface, pixel, surface);
}
