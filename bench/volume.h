// The benchmark volume: the same formula as scripts/reference/vtk_reslice.py
// --synthetic, so both sides sample identical data.
#pragma once

#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/memory_budget.h"
#include "stv/volume.h"

namespace stfx::bench {

// The SIMD extensions /proc/cpuinfo lists (x86 "flags", arm "Features"), of
// those the kernels care about: "sse4_1 avx2 fma avx512f avx512bw" or "asimd sve".
inline std::string cpu_simd_flags() {
  static const std::set<std::string> wanted = {"sse4_1",   "sse4_2",   "avx",      "avx2",  "fma", "avx512f",
                                               "avx512bw", "avx512vl", "avx512dq", "asimd", "sve", "sve2"};
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  std::set<std::string> found;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("flags", 0) != 0 && line.rfind("Features", 0) != 0) continue;
    std::istringstream words(line.substr(line.find(':') + 1));
    std::string word;
    while (words >> word) {
      if (wanted.count(word) != 0) found.insert(word);
    }
    break;
  }
  std::string text;
  for (const std::string& flag : found) text += (text.empty() ? "" : " ") + flag;
  return text.empty() ? "none" : text;
}

inline Volume synthetic_volume(int w, int h, int n, int c, VoxelOrder order = VoxelOrder::Rows) {
  MemoryBudget budget = MemoryBudget::from_physical_ram(0.9);
  Volume volume = std::move(Volume::create({w, h, c}, static_cast<std::size_t>(n), budget, "bench", order).value());
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(w) * h * c);
  for (int t = 0; t < n; ++t) {
    std::size_t k = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        for (int ch = 0; ch < c; ++ch) {
          const unsigned ux = static_cast<unsigned>(x);
          const unsigned uy = static_cast<unsigned>(y);
          frame[k++] = static_cast<std::uint8_t>(
              (ux * 3 + uy * 5 + static_cast<unsigned>(t) * 7 + static_cast<unsigned>(ch) * 85 + ((ux ^ uy) & 31)) &
              255);
        }
      }
    }
    volume.push(frame.data());
  }
  return volume;
}

}  // namespace stfx::bench
