#include "scene/camera_io.h"

#include <cstdio>

namespace raymarch::scene {
namespace {

std::string vec3Json(glm::vec3 v) {
  char text[96];
  std::snprintf(text, sizeof text, "[%.6g, %.6g, %.6g]", v.x, v.y, v.z);
  return text;
}

// Byte offset of a 1-based line:column position.
size_t offsetOf(const std::string& text, json::SourcePos pos) {
  size_t offset = 0;
  for (int line = 1; line < pos.line; ++line) offset = text.find('\n', offset) + 1;
  // A leading UTF-8 byte-order mark takes no column.
  if (pos.line == 1 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) offset += 3;
  return offset + static_cast<size_t>(pos.column - 1);
}

// Offset one past the JSON value starting at `start`, skipping strings and comments.
size_t endOfValue(const std::string& text, size_t start) {
  int depth = 0;
  for (size_t i = start; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      for (++i; i < text.size() && text[i] != '"'; ++i)
        if (text[i] == '\\') ++i;
      if (depth == 0) return i + 1;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      i = text.find('\n', i);
      if (i == std::string::npos) return text.size();
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      i = text.find("*/", i + 2) + 1;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      if (--depth == 0) return i + 1;
    } else if (depth == 0 && (c == ',' || c == '\n' || c == ' ')) {
      return i;  // a bare number or literal
    }
  }
  return text.size();
}

}  // namespace

std::string cameraToJson(const Camera& camera) {
  char focal[32];
  std::snprintf(focal, sizeof focal, "%.6g", camera.focalLength);
  return "{\"position\": " + vec3Json(camera.position) + ", \"forward\": " +
         vec3Json(camera.forward) + ", \"up\": " + vec3Json(camera.up) +
         ", \"focalLength\": " + focal + "}";
}

std::string replaceCamera(const std::string& sceneText, const std::string& fileName,
                          const Camera& camera) {
  json::Value top;
  try {
    top = json::parse(sceneText);
  } catch (const json::ParseError& error) {
    throw SceneError(fileName, error.pos, error.message);
  }
  if (!top.isObject()) throw SceneError(fileName, top.pos, "the scene file must be an object");
  const std::string json = cameraToJson(camera);
  if (const json::Value* existing = top.find("camera")) {
    const size_t start = offsetOf(sceneText, existing->pos);
    const size_t end = endOfValue(sceneText, start);
    return sceneText.substr(0, start) + json + sceneText.substr(end);
  }
  const size_t open = offsetOf(sceneText, top.pos) + 1;
  const std::string separator = top.members.empty() ? "\n" : ",";
  return sceneText.substr(0, open) + "\n  \"camera\": " + json + separator + sceneText.substr(open);
}

}  // namespace raymarch::scene
