// Checked access to the nodes of a parsed TOML document (see toml_reader.h).
#include "core/toml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <vector>

#include "core/text_file.h"

namespace stfx::toml_reading {

namespace {

bool in_range(double value, const Range& range) {
  if (range.lo_open ? !(value > range.lo) : !(value >= range.lo)) return false;
  return value <= range.hi;
}

}  // namespace

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return {buffer, result.ptr};
}

std::string describe(const Range& range) {
  const bool has_lo = std::isfinite(range.lo);
  const bool has_hi = std::isfinite(range.hi);
  if (has_lo && has_hi) return format_number(range.lo) + ".." + format_number(range.hi);
  if (has_lo) return (range.lo_open ? "> " : "at least ") + format_number(range.lo);
  if (has_hi) return "at most " + format_number(range.hi);
  return "any number";
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string in_quotes(std::string_view text) {
  // Spelled as a TOML basic string: a "\n" in the user's string must not
  // become a line break in the one-line error (found by fuzz/config_fuzz).
  std::string out = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (byte < 0x20 || byte == 0x7f) {
      constexpr char kHex[] = "0123456789ABCDEF";
      out += "\\u00";
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string one_of(std::initializer_list<std::string_view> names) {
  return or_list(names);
}

Error error_at(const Context& ctx, const toml::source_region& where, const std::string& path,
               const std::string& problem) {
  std::string message =
      ctx.file + ":" + std::to_string(where.begin.line) + ":" + std::to_string(where.begin.column) + ": ";
  if (!path.empty()) message += path + ": ";
  message += problem;
  return bad_input(std::move(message));
}

Result<toml::table> parse_document(const Context& ctx, std::string_view text) {
  try {
    return toml::parse(text, std::string_view{ctx.file});
  } catch (const toml::parse_error& e) {
    return error_at(ctx, e.source(), "", syntax_problem(e.description()));
  }
}

Result<double> number_value(const Context& ctx, const toml::node& node, const std::string& path, const Range& range) {
  double value = 0.0;
  if (const auto* i = node.as_integer()) {
    value = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    value = f->get();
  } else {
    return error_at(ctx, node.source(), path,
                    "got " + type_name(node) + " (expected a number " + describe(range) + ")");
  }
  if (!std::isfinite(value))
    return error_at(ctx, node.source(), path,
                    format_number(value) + " is not a finite number (expected " + describe(range) + ")");
  if (!in_range(value, range))
    return error_at(ctx, node.source(), path,
                    format_number(value) + " is out of range (expected " + describe(range) + ")");
  return value;
}

Result<long long> integer_value(const Context& ctx, const toml::node& node, const std::string& path, long long lo,
                                long long hi) {
  const std::string expected = "(expected an integer " + std::to_string(lo) + ".." + std::to_string(hi) + ")";
  long long value = 0;
  if (const auto* i = node.as_integer()) {
    value = i->get();
  } else if (const auto* f = node.as_floating_point()) {
    const double d = f->get();
    if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e15)
      return error_at(ctx, node.source(), path, format_number(d) + " is not a whole number " + expected);
    value = static_cast<long long>(d);
  } else {
    return error_at(ctx, node.source(), path, "got " + type_name(node) + " " + expected);
  }
  if (value < lo || value > hi)
    return error_at(
        ctx, node.source(), path,
        std::to_string(value) + " is out of range (expected " + std::to_string(lo) + ".." + std::to_string(hi) + ")");
  return value;
}

Result<std::string> string_value(const Context& ctx, const toml::node& node, const std::string& path) {
  if (const auto* s = node.as_string()) return s->get();
  return error_at(ctx, node.source(), path, "got " + type_name(node) + " (expected a string)");
}

namespace {

// "1h", "2m", "30s", "500ms", "1.5s", "1m30s": the seconds, or a negative value.
double parse_duration(std::string_view text) {
  if (text.empty()) return -1.0;
  double total = 0.0;
  std::size_t k = 0;
  while (k < text.size()) {
    const std::size_t start = k;
    while (k < text.size() && ((text[k] >= '0' && text[k] <= '9') || text[k] == '.')) ++k;
    if (k == start) return -1.0;
    double number = 0.0;
    const auto parsed = std::from_chars(text.data() + start, text.data() + k, number);
    if (parsed.ec != std::errc{} || parsed.ptr != text.data() + k) return -1.0;
    double unit = 0.0;
    if (text.substr(k, 2) == "ms") {
      unit = 0.001;
      k += 2;
    } else if (k < text.size() && text[k] == 's') {
      unit = 1.0;
      ++k;
    } else if (k < text.size() && text[k] == 'm') {
      unit = 60.0;
      ++k;
    } else if (k < text.size() && text[k] == 'h') {
      unit = 3600.0;
      ++k;
    } else {
      return -1.0;
    }
    total += number * unit;
  }
  return total;
}

}  // namespace

Result<double> duration_value(const Context& ctx, const toml::node& node, const std::string& path, const Range& range) {
  const auto* s = node.as_string();
  if (s == nullptr) {
    if (node.is_number()) return number_value(ctx, node, path, range);
    return error_at(ctx, node.source(), path,
                    "got " + type_name(node) + R"( (expected seconds, or a string like "30s", "2m", "1h", "500ms"))");
  }
  const double seconds = parse_duration(s->get());
  if (seconds < 0.0 || !std::isfinite(seconds))
    return error_at(
        ctx, node.source(), path,
        in_quotes(s->get()) + R"( is not a duration (expected seconds, or a string like "30s", "2m", "1h", "500ms"))");
  if (!in_range(seconds, range))
    return error_at(ctx, node.source(), path,
                    in_quotes(s->get()) + " is out of range (expected " + describe(range) + " seconds)");
  return seconds;
}

Result<const toml::array*> array_value(const Context& ctx, const toml::node& node, const std::string& path) {
  if (const auto* a = node.as_array()) return a;
  return error_at(ctx, node.source(), path, "got " + type_name(node) + " (expected an array)");
}

std::string resolve_path(const Context& ctx, const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) return path;
  fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  std::error_code ec;
  const fs::path joined = ctx.dir.empty() ? p : fs::path(ctx.dir) / p;
  fs::path absolute = fs::absolute(joined, ec);
  if (ec) return joined.lexically_normal().string();
  return absolute.lexically_normal().string();
}

// ---- TableReader -----------------------------------------------------------

std::string TableReader::sub(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  return path_ + "." + std::string(key);
}

Error TableReader::error(const std::string& path, const std::string& problem) const {
  return error_at(ctx_, table_.source(), path, problem);
}

Error TableReader::error_at_key(std::string_view key, const std::string& problem) const {
  const toml::node* n = table_.get(key);
  return error_at(ctx_, n != nullptr ? n->source() : table_.source(), sub(key), problem);
}

Result<void> TableReader::allow_only(std::initializer_list<std::string_view> keys) const {
  const toml::key* first = nullptr;
  for (const auto& [key, value] : table_) {
    if (std::find(keys.begin(), keys.end(), key.str()) != keys.end()) continue;
    const auto& a = key.source().begin;
    if (first == nullptr || a.line < first->source().begin.line ||
        (a.line == first->source().begin.line && a.column < first->source().begin.column))
      first = &key;
  }
  if (first == nullptr) return {};
  const std::string expected = keys.size() == 0 ? "no keys here" : "one of " + one_of(keys);
  // The user's key can be any string ("a\nb" = 1): quoted as TOML would
  // unless it is a bare key, so the message stays one line.
  const std::string_view name = first->str();
  const bool bare = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
  return error_at(ctx_, first->source(), sub(bare ? std::string(name) : in_quotes(name)),
                  "unknown key (expected " + expected + ")");
}

Result<void> TableReader::get(std::string_view key, int& out, long long lo, long long hi) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return {};
  auto value = integer_value(ctx_, *n, sub(key), lo, hi);
  if (!value) return value.error();
  out = static_cast<int>(*value);
  return {};
}

Result<void> TableReader::get(std::string_view key, std::uint32_t& out) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return {};
  auto value = integer_value(ctx_, *n, sub(key), 0, 4294967295LL);
  if (!value) return value.error();
  out = static_cast<std::uint32_t>(*value);
  return {};
}

Result<void> TableReader::get(std::string_view key, double& out, const Range& range) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return {};
  auto value = number_value(ctx_, *n, sub(key), range);
  if (!value) return value.error();
  out = *value;
  return {};
}

Result<void> TableReader::get(std::string_view key, bool& out) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return {};
  if (const auto* b = n->as_boolean()) {
    out = b->get();
    return {};
  }
  return error_at(ctx_, n->source(), sub(key), "got " + type_name(*n) + " (expected true or false)");
}

Result<void> TableReader::get(std::string_view key, std::string& out) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return {};
  auto value = string_value(ctx_, *n, sub(key));
  if (!value) return value.error();
  out = std::move(*value);
  return {};
}

Result<void> TableReader::get_duration(std::string_view key, double& out, const Range& range) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return {};
  auto value = duration_value(ctx_, *n, sub(key), range);
  if (!value) return value.error();
  out = *value;
  return {};
}

Result<void> TableReader::get_choice(std::string_view key, std::string& out, const std::string& expected,
                                     const std::function<bool(const std::string&)>& known) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return {};
  auto value = string_value(ctx_, *n, sub(key));
  if (!value) return value.error();
  if (!known(*value)) {
    return error_at(ctx_, n->source(), sub(key), in_quotes(*value) + " is not a choice (expected " + expected + ")");
  }
  out = std::move(*value);
  return {};
}

Result<void> TableReader::get_path(std::string_view key, std::string& out) const {
  std::string value;
  STFX_TRY(get(key, value));
  if (has(key)) out = resolve_path(ctx_, value);
  return {};
}

Result<void> TableReader::get_path_with_place(std::string_view key, std::string& out, std::string& place) const {
  STFX_TRY(get_path(key, out));
  if (const toml::node* n = table_.get(key)) {
    place = ctx_.file + ":" + std::to_string(n->source().begin.line) + ":" + std::to_string(n->source().begin.column) +
            ": " + sub(key);
  }
  return {};
}

Result<void> check_input_file(const std::string& path, const std::string& place) {
  if (path.empty()) return {};
  const std::string problem = file_problem(path);
  if (problem.empty()) return {};
  return bad_input((place.empty() ? path : place) + ": " + problem + ": " + path);
}

Result<const toml::table*> TableReader::table(std::string_view key) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return static_cast<const toml::table*>(nullptr);
  if (const auto* t = n->as_table()) return t;
  return error_at(ctx_, n->source(), sub(key), "got " + type_name(*n) + " (expected a table)");
}

Result<const toml::array*> TableReader::array(std::string_view key) const {
  const toml::node* n = table_.get(key);
  if (n == nullptr) return static_cast<const toml::array*>(nullptr);
  return array_value(ctx_, *n, sub(key));
}

// toml++'s description of a syntax error as one line:
// "Error while parsing key-value pair: expected '='" -> "expected '=' (while parsing key-value pair)"
std::string syntax_problem(std::string_view description) {
  // toml++ quotes what it saw as is: a stray '\r' (found by fuzz/config_fuzz)
  // or another control character must not break the one-line error.
  std::string text;
  for (const char c : description) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      text += ' ';
    } else if (c == '\r') {
      text += "\\r";
    } else if ((byte < 0x20 && c != '\t') || byte == 0x7f) {
      constexpr char kHex[] = "0123456789ABCDEF";
      text += "\\u00";
      text += kHex[byte >> 4];
      text += kHex[byte & 15];
    } else {
      text += c;
    }
  }
  const std::string lead = "Error while parsing ";
  const std::size_t colon = text.find(": ");
  if (text.rfind(lead, 0) == 0 && colon != std::string::npos)
    return "TOML syntax error: " + text.substr(colon + 2) + " (while parsing " +
           text.substr(lead.size(), colon - lead.size()) + ")";
  return "TOML syntax error: " + text;
}

}  // namespace stfx::toml_reading
