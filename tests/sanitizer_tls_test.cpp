// The sanitizer build's leak check survives threads that use a dlopen'd
// library's thread-locals, and still finds leaks (issue 15, B10).
//
// Under GCC 12's runtime with __tls_get_addr intercepted, one such thread is
// enough for LeakSanitizer's tracer to fault at exit (see
// tests/sanitizer/asan_defaults.c): that is what the GLES tests' Mesa and LLVM
// threads did. tls_leak_probe plays it with a two-line library.
#include <gtest/gtest.h>

#include <string>

#include "test_support.h"

namespace stfx {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitizerBuild = true;
#else
constexpr bool kSanitizerBuild = false;
#endif

test::CommandResult probe(int threads, const char* extra = "") {
  return test::run_command(std::string(STFX_TLS_PROBE) + " " + STFX_TLS_MODULE + " " + std::to_string(threads) + " " +
                           extra + " 2>&1");
}

TEST(SanitizerTls, LeakCheckSurvivesThreadsWithDynamicTls) {
  if (!kSanitizerBuild) GTEST_SKIP() << "not a sanitizer build: scripts/run.sh sanitize runs this";
  for (const int threads : {1, 8, 64}) {
    const auto result = probe(threads);
    EXPECT_EQ(result.exit_code, 0) << threads << " threads:\n" << result.output;
    EXPECT_EQ(result.output.find("Tracer caught"), std::string::npos) << result.output;
    EXPECT_EQ(result.output.find("LeakSanitizer"), std::string::npos)
        << "a block kept in a live thread's TLS is reachable, not a leak:\n"
        << result.output;
  }
}

TEST(SanitizerTls, LeaksAreStillFoundBesideThem) {
  if (!kSanitizerBuild) GTEST_SKIP() << "not a sanitizer build: scripts/run.sh sanitize runs this";
  const auto result = probe(8, "leak");
  EXPECT_NE(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("detected memory leaks"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("77 byte(s) leaked in 1 allocation(s)"), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find("Tracer caught"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace stfx
