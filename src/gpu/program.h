// GL program objects built from GLSL source, with errors a person can act on.
//
//   auto program = raymarch::gpu::Program::compute("raymarch.comp.glsl", source,
//                                                  "#define LOCAL_SIZE_X 8\n");
//   glUseProgram(program.id());
//   glUniform1f(program.uniform("uTime"), 1.0f);
//
// A compile error throws ShaderError whose message holds the driver's log and the
// numbered source lines around each line the log names.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace raymarch::gpu {

class ShaderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Program {
 public:
  // `defines` is inserted after the #version line, followed by a #line directive so that
  // the driver's line numbers still match the file.
  static Program compute(const std::string& name, const std::string& source,
                         const std::string& defines = "");
  static Program graphics(const std::string& vertexName, const std::string& vertexSource,
                          const std::string& fragmentName, const std::string& fragmentSource);

  Program() = default;
  ~Program();
  Program(Program&& other) noexcept;
  Program& operator=(Program&& other) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  unsigned id() const { return id_; }
  // Location of a uniform, -1 if the program does not use it (cached).
  int uniform(const char* name) const;

  // Number of shader compilations since start: lets tests prove a change did not recompile.
  static std::uint64_t compileCount();

 private:
  explicit Program(unsigned id) : id_(id) {}
  unsigned id_ = 0;
  mutable std::unordered_map<std::string, int> uniforms_;
};

// Builds the message for a failed compile: name, the driver's log, and each line the log
// names with `context` numbered lines around it (">" marks the line).
std::string formatCompileError(const std::string& name, const std::string& source,
                               const std::string& log, int context = 3);

std::string injectDefines(const std::string& source, const std::string& defines);

}  // namespace raymarch::gpu
