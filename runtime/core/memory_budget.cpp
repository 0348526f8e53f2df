#include "core/memory_budget.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>

namespace stfx {

std::uint64_t physical_ram_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return std::uint64_t{4} << 30;  // unknown: assume 4 GiB
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size);
}

MemoryBudget MemoryBudget::from_physical_ram(double fraction) {
  return MemoryBudget(static_cast<std::uint64_t>(static_cast<double>(physical_ram_bytes()) * fraction));
}

Result<MemoryBudget> MemoryBudget::parse(std::string_view text) {
  const auto fail = [&] {
    return bad_input("--memory-budget: '" + std::string(text) +
                     "' is not a size (expected e.g. 512M, 8G, 1.5GiB, 50%)");
  };
  double number = 0;
  const auto* begin = text.data();
  const auto* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(begin, end, number);
  if (ec != std::errc() || !std::isfinite(number) || number <= 0) return fail();
  std::string_view unit(ptr, static_cast<std::size_t>(end - ptr));
  if (unit == "%") {
    if (number > 100) return fail();
    return MemoryBudget::from_physical_ram(number / 100.0);
  }
  double scale = 1;
  if (unit.empty() || unit == "B") {
    scale = 1;
  } else if (unit == "K" || unit == "KiB" || unit == "k") {
    scale = 1024.0;
  } else if (unit == "M" || unit == "MiB") {
    scale = 1024.0 * 1024.0;
  } else if (unit == "G" || unit == "GiB") {
    scale = 1024.0 * 1024.0 * 1024.0;
  } else if (unit == "T" || unit == "TiB") {
    scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  } else {
    return fail();
  }
  const double bytes = number * scale;
  if (bytes >= 1.8e19) return fail();
  return MemoryBudget(static_cast<std::uint64_t>(bytes));
}

Result<void> MemoryBudget::reserve(std::uint64_t bytes, std::string_view what) {
  if (bytes > limit_ || used_ > limit_ - bytes) {
    return bad_input(std::string(what) + " needs " + human_bytes(bytes) + " but the memory budget is " +
                     human_bytes(limit_) + " (" + human_bytes(used_) +
                     " already in use); raise --memory-budget or use --frames/--size");
  }
  used_ += bytes;
  return {};
}

std::string human_bytes(std::uint64_t bytes) {
  static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 6) {
    value /= 1024.0;
    ++unit;
  }
  char buf[32];
  if (unit == 0) {
    std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
  } else {
    std::snprintf(buf, sizeof buf, "%.1f %s", value, kUnits[unit]);
  }
  return buf;
}

}  // namespace stfx
