// The spec parser and the factory: which folder opens which scheme.
#include "sources.h"

#include <array>
#include <optional>
#include <string_view>

#include "fallback_source.h"
#include "file/file_source.h"
#include "io/binary_file.h"
#include "spec_params.h"
#include "virtual/virtual_source.h"

namespace stfx {

namespace {

constexpr std::array<std::string_view, 2> kSchemes{"file", "virtual"};

// Length of the "scheme" in "scheme:rest" when the text starts with one (a
// lowercase word then ':'); nullopt for a plain path such as "clips/a.mp4".
std::optional<std::size_t> scheme_length(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  if (text[0] < 'a' || text[0] > 'z') return std::nullopt;
  for (std::size_t i = 0; i < colon; ++i) {
    const char c = text[i];
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) return std::nullopt;
  }
  return colon;
}

Result<void> parse_params(SourceSpec& spec, std::string_view query) {
  using capture::spec_error;
  if (query.empty()) return spec_error(spec, "nothing after '?' (expected key=value&key=value)");
  for (;;) {
    const std::size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    const std::size_t equals = item.find('=');
    if (item.empty()) return spec_error(spec, "empty parameter (a stray '&')");
    if (equals == std::string_view::npos) {
      return spec_error(spec, "parameter '" + io::printable(item) + "' has no value (expected key=value)");
    }
    std::string key(item.substr(0, equals));
    std::string value(item.substr(equals + 1));
    if (key.empty())
      return spec_error(spec, "parameter '" + io::printable(item) + "' has no name (expected key=value)");
    if (value.empty()) return spec_error(spec, "parameter '" + io::printable(key) + "' has an empty value");
    if (spec.param(key) != nullptr) return spec_error(spec, "parameter '" + io::printable(key) + "' is given twice");
    spec.params.emplace_back(std::move(key), std::move(value));
    if (amp == std::string_view::npos) return {};
    query = query.substr(amp + 1);
  }
}

}  // namespace

const std::string* SourceSpec::param(const std::string& key) const {
  for (const auto& [name, value] : params) {
    if (name == key) return &value;
  }
  return nullptr;
}

Result<SourceSpec> parse_source_spec(const std::string& text) {
  SourceSpec spec;
  spec.text = text;
  if (text.empty()) return capture::spec_error(spec, "empty source (expected file:PATH or virtual:NAME)");
  const auto scheme_end = scheme_length(text);
  if (!scheme_end) {
    // A plain path is taken whole, '?' included: parameters need file:.
    spec.scheme = "file";
    spec.target = text;
    return spec;
  }
  spec.scheme = text.substr(0, *scheme_end);
  bool known = false;
  for (const std::string_view scheme : kSchemes) known = known || spec.scheme == scheme;
  if (!known) {
    return capture::spec_error(spec, "unknown scheme '" + io::printable(spec.scheme) +
                                         ":' (known: file:, virtual:; write a path containing ':' as file:PATH)");
  }
  const std::string rest = text.substr(*scheme_end + 1);
  const std::size_t question = rest.find('?');
  spec.target = rest.substr(0, question);
  if (spec.target.empty()) {
    return capture::spec_error(spec, spec.scheme == "file" ? "no path after 'file:'" : "no scene after 'virtual:'");
  }
  if (question != std::string::npos) STFX_TRY(parse_params(spec, std::string_view(rest).substr(question + 1)));
  // Check the values now, so a bad spec fails when the config is read rather
  // than when the source is opened.
  if (spec.scheme == "file") {
    STFX_TRY(capture::file_source_options(spec));
  } else {
    STFX_TRY(capture::virtual_source_options(spec));
  }
  return spec;
}

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec_text, const SourceOpenOptions& options) {
  auto spec = parse_source_spec(spec_text);
  if (!spec) return spec.error();
  if (options.size && (options.size->first < 1 || options.size->second < 1)) {
    return capture::spec_error(*spec, "asked for frames of " + std::to_string(options.size->first) + "x" +
                                          std::to_string(options.size->second));
  }
  if (spec->scheme == "file") return capture::open_file_source(*spec, options);
  return capture::open_virtual_source(*spec, options);
}

std::unique_ptr<FrameSource> make_fallback_source(std::unique_ptr<FrameSource> primary,
                                                  std::unique_ptr<FrameSource> fallback) {
  return capture::make_fallback(std::move(primary), std::move(fallback));
}

}  // namespace stfx
