// Every shader under shaders/ passes glslangValidator, and a compile error names the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gpu/embedded_shaders.h"
#include "gpu/program.h"
#include "support/gl_test.h"

namespace raymarch {
namespace {

namespace fs = std::filesystem;

// "name.comp.glsl" -> "comp"
std::string stageOf(const fs::path& file) { return fs::path(file.stem()).extension().string().substr(1); }

int validate(const fs::path& file) {
  const std::string command = "glslangValidator -S " + stageOf(file) + " " + file.string() + " >" +
                              test::outputPath("glslang.txt") + " 2>&1";
  return std::system(command.c_str());
}

std::string readFile(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// "x.lib.glsl": a library of functions that programs include; it has no stage of its own.
bool isLibrary(const fs::path& file) { return fs::path(file.stem()).extension() == ".lib"; }

// The file with its includes expanded from shaders/, as the driver gets it, written to the
// test output folder under the same name (glslangValidator takes the stage from it).
fs::path expanded(const fs::path& file) {
  const std::string text = gpu::expandIncludes(readFile(file), [](const std::string& name) {
    return readFile(test::sourcePath("shaders/" + name));
  });
  const fs::path out = test::outputPath("expanded_" + file.filename().string());
  std::ofstream(out) << text;
  return out;
}

// Libraries are validated inside every program that includes them.
TEST(Shaders, EveryShaderPassesGlslangValidator) {
  int checked = 0;
  int libraries = 0;
  for (const auto& entry : fs::directory_iterator(test::sourcePath("shaders"))) {
    if (entry.path().extension() != ".glsl") continue;
    if (isLibrary(entry.path())) {
      ++libraries;
      continue;
    }
    EXPECT_EQ(validate(expanded(entry.path())), 0)
        << entry.path() << ": see " << test::outputPath("glslang.txt");
    ++checked;
  }
  EXPECT_GE(checked, 4);
  EXPECT_GE(libraries, 1);
}

TEST(Shaders, TheSdfLibraryIsIncludedByBothComputePrograms) {
  for (const char* name : {"raymarch.comp.glsl", "evaluate.comp.glsl"}) {
    const std::string source = gpu::embeddedProgramSource(name);
    EXPECT_NE(source.find("float sdfSceneDistance("), std::string::npos) << name;
    EXPECT_EQ(source.find("#include"), std::string::npos) << name;
  }
}

TEST(Shaders, CompileErrorInAnIncludedFileNamesItsOwnLine) {
  test::glContext();
  const std::string library = "float helper() {\n  return 1.0;\n}\nfloat broken() {\n  return missing_name;\n}\n";
  const std::string main = "#version 450 core\nlayout(local_size_x = 1) in;\n#include \"lib.lib.glsl\"\n"
                           "void main() { float x = helper(); }\n";
  const std::string source =
      gpu::expandIncludes(main, [&](const std::string&) { return library; });
  try {
    gpu::Program::compute("main.comp.glsl", source, "#define EXTRA 1\n");
    FAIL() << "a broken shader compiled";
  } catch (const gpu::ShaderError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("in lib.lib.glsl (source string 1):"), std::string::npos) << message;
    EXPECT_NE(message.find(">    5 |   return missing_name;"), std::string::npos) << message;
    EXPECT_NE(message.find("     4 | float broken() {"), std::string::npos) << message;
  }
}

TEST(Shaders, GlslangValidatorRejectsABrokenShader) {
  const fs::path broken = test::outputPath("broken.comp.glsl");
  std::ofstream(broken) << "#version 450 core\nlayout(local_size_x = 1) in;\nvoid main() { undefined_call(); }\n";
  EXPECT_NE(validate(broken), 0);
}

TEST(Shaders, EmbeddedShadersMatchTheFiles) {
  for (const auto& [name, source] : gpu::embeddedShaders()) {
    std::ifstream in(test::sourcePath("shaders/" + name));
    const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(file, source) << name;
  }
  EXPECT_TRUE(gpu::embeddedShaders().count("raymarch.comp.glsl"));
}

TEST(Shaders, CompileErrorShowsTheDriverLogAndNumberedLines) {
  test::glContext();
  const std::string source =
      "#version 450 core\nlayout(local_size_x = 1) in;\nvoid main() {\n  float x = 1.0;\n"
      "  x = not_defined_anywhere;\n}\n";
  try {
    gpu::Program::compute("broken.comp.glsl", source, "#define EXTRA 1\n");
    FAIL() << "a broken shader compiled";
  } catch (const gpu::ShaderError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("broken.comp.glsl"), std::string::npos) << message;
    EXPECT_NE(message.find("not_defined_anywhere"), std::string::npos) << message;
    // The injected #define must not shift line numbers: the error is on line 5.
    EXPECT_NE(message.find(">    5 |   x = not_defined_anywhere;"), std::string::npos) << message;
    EXPECT_NE(message.find("     4 |   float x = 1.0;"), std::string::npos) << message;
  }
}

TEST(Shaders, FormatsNvidiaStyleLogs) {
  const std::string message = gpu::formatCompileError(
      "x.glsl", "a\nb\nc\nd\n", "0(3) : error C1008: undefined variable \"c\"\n", 1);
  EXPECT_NE(message.find(">    3 | c"), std::string::npos) << message;
  EXPECT_NE(message.find("     2 | b"), std::string::npos) << message;
}

}  // namespace
}  // namespace raymarch
