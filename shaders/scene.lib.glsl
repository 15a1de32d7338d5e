// Generated from the scene file by render::sceneShaderCode: the scene's own GLSL (the
// displacement expressions as functions). This file is the code of a scene without any; the
// renderer compiles the scene's version in its place, and only when it changes (a change of
// the tree's structure, never of a number). Included before sdf.lib.glsl.
layout(std430, binding = 6) readonly buffer SceneVariables { float sceneVariables[]; };  // t, parameters
float sceneDisplace(uint index, vec3 p) {
  return 0.0;
}
