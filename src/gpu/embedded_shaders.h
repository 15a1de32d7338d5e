// Embedded GLSL sources: shaders/*.glsl compiled into the binary at build time.
//
//   const auto& shaders = raymarch::gpu::embeddedShaders();
//   std::string_view src = shaders.at("raymarch.comp.glsl");
//   auto program = raymarch::gpu::Program::compute("raymarch.comp.glsl", std::string(src));
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace raymarch::gpu {

// File name (e.g. "raymarch.comp.glsl") -> source text.
const std::map<std::string, std::string_view>& embeddedShaders();

// The source of one embedded shader; throws std::runtime_error naming the file if absent.
std::string_view embeddedShader(const std::string& name);

}  // namespace raymarch::gpu
