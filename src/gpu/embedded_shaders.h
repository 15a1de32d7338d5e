// Embedded GLSL sources: shaders/*.glsl compiled into the binary at build time.
//
//   const auto& shaders = raymarch::gpu::embeddedShaders();
//   std::string_view src = shaders.at("raymarch.comp.glsl");
//   auto program = raymarch::gpu::Program::compute("raymarch.comp.glsl", std::string(src));
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>

namespace raymarch::gpu {

// File name (e.g. "raymarch.comp.glsl") -> source text.
const std::map<std::string, std::string_view>& embeddedShaders();

// The source of one embedded shader; throws std::runtime_error naming the file if absent.
std::string_view embeddedShader(const std::string& name);

// `source` with each line `#include "name"` replaced by load(name), between #line directives
// that give the included text its own source-string number (1, 2, ...) and restore the
// including file's line numbers after it, so that a compile error names the right line of
// the right file (formatCompileError reads them back). Included files may include (numbered
// in the order met, 8 levels at most). Throws std::runtime_error for a malformed #include.
std::string expandIncludes(const std::string& source,
                           const std::function<std::string(const std::string&)>& load);

// An embedded shader with its includes expanded from the embedded table.
std::string embeddedProgramSource(const std::string& name);

}  // namespace raymarch::gpu
