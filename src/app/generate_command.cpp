#include <charconv>
#include <cstdio>
#include <stdexcept>

#include "app/commands.h"
#include "scene/generate.h"
#include "util/file.h"

namespace raymarch::app {

std::uint64_t parseSeed(const std::string& text) {
  std::uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, seed);
  // from_chars takes no sign or spaces, and reports a value past 2^64 - 1 as out of range.
  if (text.empty() || error != std::errc() || stop != end)
    throw std::invalid_argument("--seed must be a whole number from 0 to 18446744073709551615, got '" +
                                text + "'");
  return seed;
}

int generateCommand(const GenerateOptions& options) {
  const std::string text = scene::generateScene(options.primitives, options.seed);
  util::writeFileAtomically(options.outputPath, text);
  std::printf("wrote %s: %d primitives, %d materials\n", options.outputPath.c_str(),
              options.primitives, scene::kGeneratedMaterials);
  return 0;
}

}  // namespace raymarch::app
