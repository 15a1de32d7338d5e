// A table-driven test of scene-file errors, shared by the test files that add rows to it:
// each row is a scene text and the whole expected message (file name "bad.json"). The
// scene is parsed and flattened, since some errors only flattening can find.
//
//   INSTANTIATE_TEST_SUITE_P(Mine, SceneErrors, ::testing::Values(
//       BadScene{"label", R"({"scene": ...})", "bad.json:1:11: ..."}), badSceneName);
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace raymarch::test {

struct BadScene {
  const char* label;
  const char* text;
  const char* message;  // the whole what(), file name "bad.json"
};

class SceneErrors : public ::testing::TestWithParam<BadScene> {};

inline std::string badSceneName(const ::testing::TestParamInfo<BadScene>& info) {
  return info.param.label;
}

}  // namespace raymarch::test
