// Generated from the scene file by render::sceneShaderCode: the scene's own GLSL (its
// displacement expressions and custom functions). This file is the code of a scene with
// none; the renderer compiles the scene's version in its place, and only when it changes
// (a change of the tree's structure, never of a number). Included before sdf.lib.glsl.
layout(std430, binding = 6) readonly buffer SceneVariables { float sceneVariables[]; };  // t, parameters
float sceneDisplace(uint index, vec3 p) {
  return 0.0;
}
float sceneCustom(uint index, vec3 p, vec4 a, vec4 b) {
  return 1e30;
}
