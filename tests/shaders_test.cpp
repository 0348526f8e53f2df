// Every shader in shaders/ compiles as GLSL ES with the reference front end
// (glslangValidator, stage from the .vert/.frag extension), independently of
// any GPU driver: a driver-specific leniency cannot hide a portability error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.h"

namespace stfx {
namespace {

std::vector<std::filesystem::path> shader_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(STFX_SOURCE_DIR "/shaders")) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".vert" || ext == ".frag" || ext == ".comp") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Shaders, EveryShaderCompilesWithGlslang) {
  const test::CommandResult found = test::run_command("command -v glslangValidator");
  if (found.exit_code != 0) GTEST_SKIP() << "glslangValidator not found (apt-get install glslang-tools)";
  const auto files = shader_files();
  ASSERT_FALSE(files.empty()) << "no shaders in " STFX_SOURCE_DIR "/shaders";
  for (const auto& file : files) {
    SCOPED_TRACE(file.filename().string());
    const std::string text = test::read_file(file.string());
    EXPECT_EQ(text.rfind("#version 300 es", 0), 0U) << "GLSL ES 3.00 shaders start with #version 300 es";
    const test::CommandResult result = test::run_command("glslangValidator '" + file.string() + "' 2>&1");
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(result.output.find("ERROR"), std::string::npos) << result.output;
  }
}

// The programs the GLES backend links: each present here (so the glslang
// check above covers it) and embedded by backends/CMakeLists.txt.
TEST(Shaders, EveryProgramsShaderIsPresentAndEmbedded) {
  const std::string cmake = test::read_file(STFX_SOURCE_DIR "/backends/CMakeLists.txt");
  const auto files = shader_files();
  for (const char* name : {"resample.vert", "resample.frag", "delay.frag", "view.frag", "import.frag"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const auto& f) { return f.filename() == name; }));
    EXPECT_NE(cmake.find(std::string("${PROJECT_SOURCE_DIR}/shaders/") + name), std::string::npos)
        << "not in STFX_SHADERS (backends/CMakeLists.txt)";
  }
  for (const auto& file : files) {
    EXPECT_NE(cmake.find("/shaders/" + file.filename().string()), std::string::npos)
        << file.filename().string() << " is not embedded (STFX_SHADERS in backends/CMakeLists.txt)";
  }
}

}  // namespace
}  // namespace stfx
