#include "spec_params.h"

#include <array>
#include <cstdio>

#include "io/binary_file.h"

namespace stfx::capture {

namespace {

// The value text of `key`, or nullptr when absent.
const std::string* find(const SourceSpec& spec, const std::string& key) {
  return spec.param(key);
}

// 0.1 -> "0.1", 1000 -> "1000" (std::to_string would give "0.100000").
std::string number_text(double value) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%g", value);
  return text.data();
}

std::string quoted_value(const std::string& key, const std::string& value) {
  return key + "=" + io::printable(value);
}

}  // namespace

std::string rate_text(double fps) {
  return number_text(fps);
}

Error spec_error(const SourceSpec& spec, const std::string& problem) {
  return bad_input("source \"" + io::printable(spec.text, 200) + "\": " + problem);
}

Result<void> check_known_params(const SourceSpec& spec, std::initializer_list<std::string_view> known) {
  for (const auto& [key, value] : spec.params) {
    bool found = false;
    for (const std::string_view name : known) found = found || key == name;
    if (found) continue;
    std::string list;
    for (const std::string_view name : known) {
      if (!list.empty()) list += ", ";
      list += name;
    }
    return spec_error(
        spec, "unknown parameter '" + io::printable(key) + "' for " + spec.scheme + ": (it takes " + list + ")");
  }
  return {};
}

Result<std::optional<bool>> flag_param(const SourceSpec& spec, const std::string& key) {
  const std::string* value = find(spec, key);
  if (value == nullptr) return std::optional<bool>{};
  if (*value == "0") return std::optional<bool>{false};
  if (*value == "1") return std::optional<bool>{true};
  return spec_error(spec, key + " must be 0 or 1, not '" + io::printable(*value) + "'");
}

Result<std::optional<double>> number_param(const SourceSpec& spec, const std::string& key, double low, double high) {
  const std::string* value = find(spec, key);
  if (value == nullptr) return std::optional<double>{};
  const auto number = io::parse_number(*value);
  if (!number) return spec_error(spec, quoted_value(key, *value) + " is not a number");
  if (*number < low || *number > high) {
    return spec_error(spec, quoted_value(key, *value) + " is outside " + number_text(low) + ".." + number_text(high));
  }
  return std::optional<double>{*number};
}

Result<std::optional<std::uint64_t>> count_param(const SourceSpec& spec, const std::string& key) {
  const std::string* value = find(spec, key);
  if (value == nullptr) return std::optional<std::uint64_t>{};
  const auto count = io::parse_count(*value);
  if (!count) return spec_error(spec, quoted_value(key, *value) + " is not a whole number (digits only)");
  return std::optional<std::uint64_t>{static_cast<std::uint64_t>(*count)};
}

Result<std::optional<Size2>> size_param(const SourceSpec& spec, const std::string& key, const SizeLimits& limits) {
  const std::string* value = find(spec, key);
  if (value == nullptr) return std::optional<Size2>{};
  const std::size_t x = value->find('x');
  const auto width = x == std::string::npos ? std::nullopt : io::parse_count(std::string_view(*value).substr(0, x));
  const auto height = x == std::string::npos ? std::nullopt : io::parse_count(std::string_view(*value).substr(x + 1));
  if (!width || !height) {
    return spec_error(spec, quoted_value(key, *value) + " is not a size (expected WxH, e.g. 640x360)");
  }
  if (*width < limits.min_width || *width > limits.max_width || *height < limits.min_height ||
      *height > limits.max_height) {
    return spec_error(spec, quoted_value(key, *value) + " is outside " + std::to_string(limits.min_width) + ".." +
                                std::to_string(limits.max_width) + " x " + std::to_string(limits.min_height) + ".." +
                                std::to_string(limits.max_height));
  }
  return std::optional<Size2>{Size2{static_cast<int>(*width), static_cast<int>(*height)}};
}

}  // namespace stfx::capture
