#include "gpu/embedded_shaders.h"

#include <sstream>
#include <stdexcept>

namespace raymarch::gpu {

std::string_view embeddedShader(const std::string& name) {
  const auto& table = embeddedShaders();
  auto it = table.find(name);
  if (it == table.end()) throw std::runtime_error("no embedded shader named " + name);
  return it->second;
}

namespace {

// `source` is source string `own`; `next` is the number the next included file gets.
std::string expandInto(const std::string& source, const std::function<std::string(const std::string&)>& load,
                       int own, int& next, int level) {
  if (level > 8) throw std::runtime_error("#include nests more than 8 files deep");
  std::istringstream in(source);
  std::string out;
  int lineNumber = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNumber;
    if (line.rfind("#include", 0) != 0) {
      out += line + "\n";
      continue;
    }
    const size_t open = line.find('"');
    const size_t close = open == std::string::npos ? open : line.find('"', open + 1);
    if (close == std::string::npos)
      throw std::runtime_error("line " + std::to_string(lineNumber) +
                               ": expected #include \"file\", got: " + line);
    const std::string name = line.substr(open + 1, close - open - 1);
    const int number = next++;
    std::string text = expandInto(load(name), load, number, next, level + 1);
    if (!text.empty() && text.back() != '\n') text += '\n';
    // The marker comment keeps the file's line count and names the source string.
    out += "// begin \"" + name + "\" as source string " + std::to_string(number) + "\n";
    out += "#line 1 " + std::to_string(number) + "\n" + text;
    out += "#line " + std::to_string(lineNumber + 1) + " " + std::to_string(own) + "\n";
  }
  return out;
}

}  // namespace

std::string expandIncludes(const std::string& source,
                           const std::function<std::string(const std::string&)>& load) {
  int next = 1;
  return expandInto(source, load, 0, next, 0);
}

std::string embeddedProgramSource(const std::string& name) {
  return expandIncludes(std::string(embeddedShader(name)),
                        [](const std::string& included) { return std::string(embeddedShader(included)); });
}

}  // namespace raymarch::gpu
