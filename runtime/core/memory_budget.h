// A budget for the big allocations (volumes): every size derived from a file
// header or an argument is checked against it before anything is allocated.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/result.h"

namespace stfx {

class MemoryBudget {
 public:
  explicit MemoryBudget(std::uint64_t limit_bytes) : limit_(limit_bytes) {}

  // 75 % of physical RAM, the default of --memory-budget.
  static MemoryBudget from_physical_ram(double fraction = 0.75);

  // Parses "512M", "8G", "1.5GiB", "123456" (bytes) or "50%" (of physical RAM).
  static Result<MemoryBudget> parse(std::string_view text);

  // Claims `bytes` for `what` or fails with a BadInput error naming both sizes.
  Result<void> reserve(std::uint64_t bytes, std::string_view what);
  void release(std::uint64_t bytes) { used_ = bytes > used_ ? 0 : used_ - bytes; }

  [[nodiscard]] std::uint64_t limit() const { return limit_; }
  [[nodiscard]] std::uint64_t used() const { return used_; }

 private:
  std::uint64_t limit_;
  std::uint64_t used_ = 0;
};

// "1.2 GiB", "640 KiB", for messages and `stfx info`.
std::string human_bytes(std::uint64_t bytes);

std::uint64_t physical_ram_bytes();

}  // namespace stfx
