// FNV-1a 64 over bytes: the hash of output frames that the replay tests'
// golden files, `stfx run --hash` and the benches' bit-identity checks use.
#pragma once

#include <cstdint>
#include <span>

namespace stfx {

inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ULL;

// `bytes` folded into `hash` (kFnvOffset to start): a frame's planes one
// after another hash as if they were one run of bytes.
inline std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes, std::uint64_t hash = kFnvOffset) {
  for (const std::uint8_t byte : bytes) {
    hash ^= byte;
    hash *= 1099511628211ULL;
  }
  return hash;
}

}  // namespace stfx
