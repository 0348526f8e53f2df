// The spec parser: scheme, target and parameters, each scheme's checks
// taken from the table (source_table.h).
#include "source_spec.h"

#include <optional>
#include <string_view>

#include "faulty/faulty_source.h"
#include "io/binary_file.h"
#include "source_table.h"
#include "spec_params.h"

namespace stfx {

namespace {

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

namespace {

// faulty:INNER?QUERY: the wrapper's keys come out of the query, the rest go
// back to the inner spec, which is then parsed as any spec.
Result<void> parse_faulty(SourceSpec& spec, const std::string& rest) {
  using capture::spec_error;
  const std::size_t question = rest.find('?');
  std::string inner = rest.substr(0, question);
  if (inner.empty()) return spec_error(spec, "no source after 'faulty:'");
  if (question != std::string::npos) {
    SourceSpec all;
    all.text = spec.text;
    STFX_TRY(parse_params(all, std::string_view(rest).substr(question + 1)));
    std::string inner_query;
    for (auto& [key, value] : all.params) {
      if (capture::is_fault_key(key)) {
        spec.params.emplace_back(key, value);
      } else {
        inner_query.append(inner_query.empty() ? "?" : "&").append(key).append("=").append(value);
      }
    }
    inner += inner_query;
  }
  auto parsed = parse_source_spec(inner);
  if (!parsed) {
    return spec_error(spec, "the source under faulty: does not parse: " + parsed.error().message);
  }
  if (parsed->scheme == "faulty") return spec_error(spec, "faulty: under faulty: (give all the faults to one)");
  spec.target = inner;
  auto plan = capture::fault_plan(spec);
  if (!plan) return plan.error();
  return {};
}

}  // namespace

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
  const capture::SourceEntry* entry = capture::find_source(spec.scheme);
  if (entry == nullptr) {
    return capture::spec_error(spec, "unknown scheme '" + io::printable(spec.scheme) + ":' (known: " +
                                         capture::known_schemes() + "; write a path containing ':' as file:PATH)");
  }
  const std::string rest = text.substr(*scheme_end + 1);
  if (entry->wraps_a_spec) {
    STFX_TRY(parse_faulty(spec, rest));
    return spec;
  }
  const std::size_t question = rest.find('?');
  spec.target = rest.substr(0, question);
  if (spec.target.empty()) return capture::spec_error(spec, entry->missing_target);
  if (question != std::string::npos) STFX_TRY(parse_params(spec, std::string_view(rest).substr(question + 1)));
  // Check the values now, so a bad spec fails when the config is read rather
  // than when the source is opened.
  if (entry->check != nullptr) STFX_TRY(entry->check(spec));
  return spec;
}

}  // namespace stfx
