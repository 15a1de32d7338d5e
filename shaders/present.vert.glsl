#version 450 core
// Two triangles covering the screen, generated from gl_VertexID (no vertex buffer).
layout(location = 0) out vec2 vUv;

void main() {
  const vec2 corners[6] = vec2[6](vec2(0, 0), vec2(1, 0), vec2(1, 1), vec2(0, 0), vec2(1, 1),
                                  vec2(0, 1));
  vUv = corners[gl_VertexID];
  gl_Position = vec4(vUv * 2.0 - 1.0, 0.0, 1.0);
}
