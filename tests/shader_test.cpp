// Every shader under shaders/ passes glslangValidator, and a compile error names the line.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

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

// The words GLSL 4.50 reserves for future use (its section 3.6): a shader that names a variable
// or function by one does not compile on NVIDIA's driver, though glslangValidator and Mesa take
// it (a local `active` in the grid's probe code, 2026-12-25), so only a device run would find it.
const std::set<std::string>& reservedWords() {
  static const std::set<std::string> words = {
      "common", "partition", "active", "asm", "class", "union", "enum", "typedef", "template", "this",
      "resource", "goto", "inline", "noinline", "public", "static", "extern", "external", "interface",
      "long", "short", "half", "fixed", "unsigned", "superp", "input", "output", "hvec2", "hvec3", "hvec4",
      "fvec2", "fvec3", "fvec4", "sampler3DRect", "filter", "sizeof", "cast", "namespace", "using"};
  return words;
}

// "line N: WORD" for each reserved word used as a token of `source`, comments left out.
std::vector<std::string> reservedWordsIn(const std::string& source) {
  std::vector<std::string> found;
  int line = 1;
  for (size_t i = 0; i < source.size();) {
    const char c = source[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (source.compare(i, 2, "//") == 0) {
      i = source.find('\n', i);
      if (i == std::string::npos) break;
    } else if (source.compare(i, 2, "/*") == 0) {
      const size_t end = source.find("*/", i + 2);
      for (size_t j = i; j < std::min(end, source.size()); ++j) line += source[j] == '\n' ? 1 : 0;
      i = end == std::string::npos ? source.size() : end + 2;
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t j = i;
      while (j < source.size() && (std::isalnum(static_cast<unsigned char>(source[j])) || source[j] == '_')) ++j;
      const std::string word = source.substr(i, j - i);
      if (reservedWords().count(word)) found.push_back("line " + std::to_string(line) + ": " + word);
      i = j;
    } else if (std::isdigit(static_cast<unsigned char>(c))) {
      while (i < source.size() && (std::isalnum(static_cast<unsigned char>(source[i])) || source[i] == '.')) ++i;
    } else {
      ++i;
    }
  }
  return found;
}

TEST(Shaders, ReservedWordsAreFoundOutsideComments) {
  const std::string source = "// the active lanes\nuint active = 0u; /* a union\nof */ float filter_ = 1.0;\nint union;";
  EXPECT_EQ(reservedWordsIn(source), (std::vector<std::string>{"line 2: active", "line 4: union"}));
}

TEST(Shaders, NoShaderNamesAnythingByAReservedWord) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(test::sourcePath("shaders"))) {
    if (entry.path().extension() != ".glsl") continue;
    std::ostringstream found;
    for (const std::string& where : reservedWordsIn(readFile(entry.path()))) found << "\n  " << where;
    EXPECT_TRUE(found.str().empty()) << entry.path() << " uses GLSL's reserved words:" << found.str();
    ++checked;
  }
  EXPECT_GE(checked, 5);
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
