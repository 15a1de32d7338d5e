#version 450 core
// raymarch: the scene distance at a list of points, for tests that compare the shader's
// distance functions with the C++ ones (src/sdf/). Point i is points[i].xyz; results[i] gets
// (distance, material, object, 0) of sceneDistance at that point.

layout(local_size_x = 64) in;

#include "scene.lib.glsl"
#include "sdf.lib.glsl"

layout(std430, binding = 4) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 5) writeonly buffer Results { vec4 results[]; };

uniform int uPointCount;

void main() {
  int i = int(gl_GlobalInvocationID.x);
  if (i >= uPointCount) return;
  uint material, object;
  float d = sdfSceneDistance(points[i].xyz, material, object);
  results[i] = vec4(d, float(material), float(object), 0.0);
}
