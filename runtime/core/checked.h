// Overflow-safe size arithmetic for sizes that come from headers and arguments.
#pragma once

#include <cstdint>
#include <optional>

namespace stfx {

inline std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t out = 0;
  if (__builtin_mul_overflow(a, b, &out)) return std::nullopt;
  return out;
}

inline std::optional<std::uint64_t> checked_add(std::uint64_t a, std::uint64_t b) {
  std::uint64_t out = 0;
  if (__builtin_add_overflow(a, b, &out)) return std::nullopt;
  return out;
}

// Product of all factors, nullopt on overflow.
template <class... Ts>
std::optional<std::uint64_t> checked_product(std::uint64_t first, Ts... rest) {
  std::optional<std::uint64_t> acc = first;
  ((acc = acc ? checked_mul(*acc, static_cast<std::uint64_t>(rest)) : std::nullopt), ...);
  return acc;
}

}  // namespace stfx
