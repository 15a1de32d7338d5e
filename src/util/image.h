// 8-bit images: conversion from the renderer's float output and PNG files written safely.
//
//   auto image = raymarch::util::toRgba8(renderer.readColor(), width, height);  // top row first
//   raymarch::util::writePng("out.png", image);  // temp file + rename: never half-written
//   auto back = raymarch::util::readPng("out.png");
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace raymarch::util {

struct Image8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // top row first
};

// Float RGBA rows bottom to top (GL order), values in [0,1] -> 8-bit, rows top to bottom.
Image8 toRgba8(const std::vector<float>& rgbaBottomUp, int width, int height);

// Writes to a temporary file beside `path` and renames it into place. Throws
// std::runtime_error (with the reason) if the file cannot be written; no file is left then.
void writePng(const std::string& path, const Image8& image);

// Throws std::runtime_error if the file cannot be read as an image.
Image8 readPng(const std::string& path);

}  // namespace raymarch::util
