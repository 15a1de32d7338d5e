#include "gpu/embedded_shaders.h"

#include <stdexcept>

namespace raymarch::gpu {

std::string_view embeddedShader(const std::string& name) {
  const auto& table = embeddedShaders();
  auto it = table.find(name);
  if (it == table.end()) throw std::runtime_error("no embedded shader named " + name);
  return it->second;
}

}  // namespace raymarch::gpu
