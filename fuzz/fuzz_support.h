// Shared by the libFuzzer harnesses: a scratch folder for parsers that take a
// path, and the checks every parser's answer must pass whatever the input.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/result.h"

namespace stfx::fuzz {

// One folder per fuzzing process, created on first use and removed at exit.
// It lives on tmpfs (/dev/shm) where there is one: the readers take paths,
// and each input is written there, so a disk would be the bottleneck.
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    std::error_code ec;
    const char* base = std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm" : std::getenv("TMPDIR");
    std::string pattern = std::string(base != nullptr ? base : "/tmp") + "/stfx-fuzz-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {
      std::perror("stfx fuzz: mkdtemp");
      std::abort();
    }
    static const std::string removed_at_exit = pattern;
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(removed_at_exit, ignored);
    });
    return pattern;
  }();
  return dir;
}

inline std::string scratch_file(const std::string& name) {
  return scratch_dir() + "/" + name;
}

// Replaces `path` with exactly `bytes` (a harness bug aborts: it is not the
// parser's fault).
inline void write_bytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size != 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(("stfx fuzz: " + path).c_str());
    std::abort();
  }
}

inline void remove_file(const std::string& path) {
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
}

// A property that must hold for every input; a failure is a finding.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "stfx fuzz: property violated: %s\n", what.c_str());
  std::abort();
}

// The error model: a bad input is a BadInput error of ONE line that starts
// with the name of the file it is about.
inline void check_bad_input(const Error& error, std::string_view name) {
  if (error.kind != ErrorKind::BadInput) fail("not a BadInput error: " + error.message);
  if (error.message.find_first_of("\r\n") != std::string::npos)
    fail("error message of more than one line: " + error.message);
  if (error.message.rfind(name, 0) != 0) {
    fail("error message does not start with '" + std::string(name) + "': " + error.message);
  }
}

}  // namespace stfx::fuzz
