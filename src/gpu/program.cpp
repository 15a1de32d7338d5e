#include "gpu/program.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <utility>
#include <regex>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace raymarch::gpu {
namespace {

std::atomic<std::uint64_t> gCompileCount{0};

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

GLuint compileStage(GLenum stage, const std::string& name, const std::string& source,
                    const std::string& compiled) {
  ++gCompileCount;
  GLuint shader = glCreateShader(stage);
  const char* text = compiled.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok == GL_TRUE) return shader;
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetShaderInfoLog(shader, length, nullptr, log.data());
  glDeleteShader(shader);
  log.resize(std::strlen(log.c_str()));
  throw ShaderError(formatCompileError(name, source, log));
}

// RAYMARCH_PROGRAM_BINARY_DIR=DIR writes each linked program's driver binary there as
// NAME.N.bin (glGetProgramBinary): NVIDIA's holds its compiled assembly as text, which is
// how the operation count of the main kernel in docs/performance.md was read. Off by default.
void dumpBinary(const std::string& name, GLuint program) {
  const char* dir = std::getenv("RAYMARCH_PROGRAM_BINARY_DIR");
  if (!dir || !*dir) return;
  GLint length = 0;
  glGetProgramiv(program, GL_PROGRAM_BINARY_LENGTH, &length);
  if (length <= 0) return;
  std::vector<char> binary(static_cast<size_t>(length));
  GLenum format = 0;
  glGetProgramBinary(program, length, nullptr, &format, binary.data());
  static int serial = 0;
  std::string file;
  for (char c : name) file += std::isalnum(static_cast<unsigned char>(c)) || c == '.' ? c : '_';
  std::ofstream(std::string(dir) + "/" + file + "." + std::to_string(serial++) + ".bin", std::ios::binary)
      .write(binary.data(), static_cast<std::streamsize>(binary.size()));
}

GLuint link(const std::string& name, std::initializer_list<GLuint> shaders) {
  GLuint program = glCreateProgram();
  for (GLuint shader : shaders) glAttachShader(program, shader);
  if (std::getenv("RAYMARCH_PROGRAM_BINARY_DIR")) glProgramParameteri(program, GL_PROGRAM_BINARY_RETRIEVABLE_HINT, GL_TRUE);
  glLinkProgram(program);
  for (GLuint shader : shaders) glDeleteShader(shader);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok == GL_TRUE) {
    dumpBinary(name, program);
    return program;
  }
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
  glGetProgramInfoLog(program, length, nullptr, log.data());
  glDeleteProgram(program);
  throw ShaderError(name + ": link failed:\n" + log);
}

}  // namespace

std::string injectDefines(const std::string& source, const std::string& defines) {
  if (defines.empty()) return source;
  const size_t versionLine = source.find("#version");
  if (versionLine == std::string::npos) return defines + "#line 1\n" + source;
  const size_t end = source.find('\n', versionLine);
  if (end == std::string::npos) return source + "\n" + defines;
  const int nextLine =
      1 + static_cast<int>(std::count(source.begin(), source.begin() + end + 1, '\n'));
  return source.substr(0, end + 1) + defines + "#line " + std::to_string(nextLine) + "\n" +
         source.substr(end + 1);
}

std::string formatCompileError(const std::string& name, const std::string& source,
                               const std::string& log, int context) {
  // Mesa writes "0:12(5): error: ...", NVIDIA "0(12) : error C1008: ...": source string
  // number, then line.
  static const std::regex mesaLine(R"(^\s*(\d+):(\d+)\(\d+\))");
  static const std::regex nvidiaLine(R"(^\s*(\d+)\((\d+)\))");
  static const std::regex glslangLine(R"(ERROR:\s*(\d+):(\d+):)");
  std::set<std::pair<int, int>> errorLines;  // (source string, line)
  for (const std::string& line : splitLines(log)) {
    std::smatch match;
    if (std::regex_search(line, match, mesaLine) || std::regex_search(line, match, nvidiaLine) ||
        std::regex_search(line, match, glslangLine))
      errorLines.insert({std::stoi(match[1]), std::stoi(match[2])});
  }
  // Where each (source string, line) is in `source`: #line directives (expandIncludes)
  // renumber what follows them.
  static const std::regex lineDirective(R"(^\s*#line\s+(\d+)(?:\s+(\d+))?)");
  static const std::regex beginMarker(R"re(^// begin "([^"]+)" as source string (\d+)$)re");
  const std::vector<std::string> lines = splitLines(source);
  std::map<std::pair<int, int>, int> indexOf;  // -> 1-based index into lines
  std::map<int, std::string> stringNames;
  int currentString = 0, currentLine = 1;
  for (size_t i = 0; i < lines.size(); ++i) {
    std::smatch match;
    if (std::regex_search(lines[i], match, lineDirective)) {
      currentLine = std::stoi(match[1]);
      if (match[2].matched) currentString = std::stoi(match[2]);
      continue;
    }
    if (std::regex_search(lines[i], match, beginMarker)) stringNames[std::stoi(match[2])] = match[1];
    indexOf[{currentString, currentLine}] = static_cast<int>(i) + 1;
    ++currentLine;
  }
  std::ostringstream out;
  out << "shader " << name << " failed to compile:\n" << log;
  if (!log.empty() && log.back() != '\n') out << '\n';
  int lastString = 0;
  for (const auto& [stringNumber, errorLine] : errorLines) {
    if (stringNumber != lastString && stringNames.count(stringNumber))
      out << "in " << stringNames[stringNumber] << " (source string " << stringNumber << "):\n";
    lastString = stringNumber;
    const int last = errorLine + context;
    bool printedAny = false;
    for (int n = std::max(1, errorLine - context); n <= last; ++n) {
      auto it = indexOf.find({stringNumber, n});
      if (it == indexOf.end()) continue;
      char prefix[24];
      std::snprintf(prefix, sizeof prefix, "%c%5d | ", n == errorLine ? '>' : ' ', n);
      out << prefix << lines[static_cast<size_t>(it->second - 1)] << '\n';
      printedAny = true;
    }
    if (printedAny) out << "   ...\n";
  }
  return out.str();
}

Program Program::compute(const std::string& name, const std::string& source,
                         const std::string& defines) {
  GLuint shader = compileStage(GL_COMPUTE_SHADER, name, source, injectDefines(source, defines));
  return Program(link(name, {shader}));
}

Program Program::graphics(const std::string& vertexName, const std::string& vertexSource,
                          const std::string& fragmentName, const std::string& fragmentSource) {
  GLuint vs = compileStage(GL_VERTEX_SHADER, vertexName, vertexSource, vertexSource);
  GLuint fs = 0;
  try {
    fs = compileStage(GL_FRAGMENT_SHADER, fragmentName, fragmentSource, fragmentSource);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  return Program(link(vertexName + " + " + fragmentName, {vs, fs}));
}

Program::~Program() {
  if (id_ != 0) glDeleteProgram(id_);
}

Program::Program(Program&& other) noexcept
    : id_(std::exchange(other.id_, 0)), uniforms_(std::move(other.uniforms_)) {}

Program& Program::operator=(Program&& other) noexcept {
  if (this != &other) {
    if (id_ != 0) glDeleteProgram(id_);
    id_ = std::exchange(other.id_, 0);
    uniforms_ = std::move(other.uniforms_);
  }
  return *this;
}

int Program::uniform(const char* name) const {
  auto it = uniforms_.find(name);
  if (it != uniforms_.end()) return it->second;
  const int location = glGetUniformLocation(id_, name);
  uniforms_.emplace(name, location);
  return location;
}

std::uint64_t Program::compileCount() { return gCompileCount.load(); }

}  // namespace raymarch::gpu
