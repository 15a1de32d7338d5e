// Text files written whole or not at all: the text goes to a temporary name beside the
// target, which is then renamed into place, so a failure never leaves a half-written file.
//
//   raymarch::util::writeFileAtomically("scenes/big.json", text);
//   // throws std::runtime_error("cannot write 'scenes/big.json': <reason>"); no file is left
#pragma once

#include <string>
#include <string_view>

namespace raymarch::util {

void writeFileAtomically(const std::string& path, std::string_view contents);

}  // namespace raymarch::util
