#include "util/image.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

namespace raymarch::util {
namespace {

struct PngSink {
  std::FILE* file = nullptr;
  int error = 0;  // first errno from a failed write
};

void writeToSink(void* context, void* data, int size) {
  auto* sink = static_cast<PngSink*>(context);
  if (sink->error == 0 &&
      std::fwrite(data, 1, static_cast<size_t>(size), sink->file) != static_cast<size_t>(size))
    sink->error = errno ? errno : EIO;
}

}  // namespace

Image8 toRgba8(const std::vector<float>& rgbaBottomUp, int width, int height) {
  Image8 image{width, height, std::vector<std::uint8_t>(static_cast<size_t>(width) * height * 4)};
  for (int y = 0; y < height; ++y) {
    const float* src = rgbaBottomUp.data() + static_cast<size_t>(height - 1 - y) * width * 4;
    std::uint8_t* dst = image.rgba.data() + static_cast<size_t>(y) * width * 4;
    for (int i = 0; i < width * 4; ++i) {
      const float v = std::isfinite(src[i]) ? std::clamp(src[i], 0.0f, 1.0f) : 0.0f;
      dst[i] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
    }
  }
  return image;
}

void writePng(const std::string& path, const Image8& image) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (fs::is_directory(target)) throw std::runtime_error("cannot write '" + path + "': it is a directory");
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* file = std::fopen(temp.c_str(), "wb");
  if (file == nullptr)
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  PngSink sink{file};
  const int ok = stbi_write_png_to_func(writeToSink, &sink, image.width, image.height, 4,
                                        image.rgba.data(), image.width * 4);
  if (std::fclose(file) != 0 && sink.error == 0) sink.error = errno;
  if (!ok || sink.error != 0) {
    std::remove(temp.c_str());
    throw std::runtime_error("cannot write '" + path + "': " +
                             (sink.error ? std::strerror(sink.error) : "PNG encoding failed"));
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(temp.c_str());
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(error));
  }
}

Image8 readPng(const std::string& path) {
  int width = 0, height = 0, channels = 0;
  stbi_uc* data = stbi_load(path.c_str(), &width, &height, &channels, 4);
  if (data == nullptr)
    throw std::runtime_error("cannot read image '" + path + "': " + stbi_failure_reason());
  Image8 image{width, height,
               std::vector<std::uint8_t>(data, data + static_cast<size_t>(width) * height * 4)};
  stbi_image_free(data);
  return image;
}

}  // namespace raymarch::util
