// The camera as JSON: for `--camera`, "copy camera" in the viewer, and writing the
// current camera back into a scene file without touching the rest of its text.
//
//   std::string json = raymarch::scene::cameraToJson(camera);
//   scene::Camera c = raymarch::scene::parseCamera(json, scene.camera);  // SceneError if bad
//   std::string edited = raymarch::scene::replaceCamera(fileText, "s.json", camera);
#pragma once

#include <string>

#include "scene/scene.h"

namespace raymarch::scene {

// {"position": [...], "forward": [...], "up": [...], "focalLength": f}, one line.
std::string cameraToJson(const Camera& camera);

// Reads a camera object as in a scene file's "camera"; keys it lacks keep `base`'s values.
// Errors name `sourceName:line:column`.
Camera parseCamera(const std::string& json, const Camera& base,
                   const std::string& sourceName = "--camera");

// Returns the scene text with its top-level "camera" value replaced by `camera` (or a
// "camera" member inserted first if there was none). Comments and formatting elsewhere
// stay as they were. Throws SceneError if the text does not parse.
std::string replaceCamera(const std::string& sceneText, const std::string& fileName,
                          const Camera& camera);

}  // namespace raymarch::scene
