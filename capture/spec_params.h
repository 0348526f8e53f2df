// Reading the key=value parameters of a SourceSpec, shared by every source so
// that the same key means the same syntax everywhere and every error has the
// same shape: source "TEXT": problem.
//
// Each reader returns nullopt when the key is absent; the spec parser has
// already refused duplicates, so the first match is the only one.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "core/result.h"
#include "io/format.h"
#include "source_spec.h"

namespace stfx::capture {

// BadInput "source \"TEXT\": PROBLEM" (the text quoted safely).
Error spec_error(const SourceSpec& spec, const std::string& problem);

// Refuses any parameter not in `known`, naming the ones the scheme takes.
Result<void> check_known_params(const SourceSpec& spec, std::initializer_list<std::string_view> known);

// "0" or "1".
Result<std::optional<bool>> flag_param(const SourceSpec& spec, const std::string& key);
// A decimal number within [low, high].
Result<std::optional<double>> number_param(const SourceSpec& spec, const std::string& key, double low, double high);
// A non-negative integer (digits only).
Result<std::optional<std::uint64_t>> count_param(const SourceSpec& spec, const std::string& key);

struct SizeLimits {
  int min_width = 16;
  int max_width = 7680;
  int min_height = 16;
  int max_height = 4320;
};
// "WxH" within the limits.
Result<std::optional<Size2>> size_param(const SourceSpec& spec, const std::string& key, const SizeLimits& limits = {});

// A rate for descriptions: 30 -> "30", 29.97 -> "29.97".
std::string rate_text(double fps);

// The rate a spec's fps= may force, shared by file and virtual sources.
inline constexpr double kMinFps = 0.1;
inline constexpr double kMaxFps = 1000.0;

}  // namespace stfx::capture
