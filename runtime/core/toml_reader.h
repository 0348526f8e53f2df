// Checked access to the nodes of a parsed TOML document, for the readers of
// the config (control/config_parse) and of surface files
// (geometry/surface_file). Every problem becomes one BadInput line
// "FILE:LINE:COLUMN: KEY.PATH: problem (expected ...)" at the node's position
// (a missing key: at its table's position).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include <toml++/toml.h>

#include "core/enum_names.h"
#include "core/result.h"

namespace stfx::toml_reading {

// Where the document came from: the name used in messages and the folder
// relative paths are resolved against.
struct Context {
  std::string file;
  std::string dir;
};

// A closed interval of allowed numbers; lo_open excludes lo itself (> lo).
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

std::string format_number(double value);
std::string describe(const Range& range);  // "0..1", "> 0", "at least 0", "any number"
std::string type_name(const toml::node& node);
std::string in_quotes(std::string_view text);
// "a, b or c"
std::string one_of(std::initializer_list<std::string_view> names);

// toml++'s description of a syntax error (toml::parse_error) as one line:
// newlines and control characters escaped.
std::string syntax_problem(std::string_view description);

Error error_at(const Context& ctx, const toml::source_region& where, const std::string& path,
               const std::string& problem);

// The parsed document, or its syntax error as one line at its place
// ("FILE:LINE:COLUMN: problem"). Other exceptions (bad_alloc) pass.
Result<toml::table> parse_document(const Context& ctx, std::string_view text);

// Element checks, for values inside arrays as well as under keys.
Result<double> number_value(const Context& ctx, const toml::node& node, const std::string& path, const Range& range);
Result<long long> integer_value(const Context& ctx, const toml::node& node, const std::string& path, long long lo,
                                long long hi);
Result<std::string> string_value(const Context& ctx, const toml::node& node, const std::string& path);
// Seconds as a number, or a string "500ms", "30s", "2m", "1h" (also "1m30s").
Result<double> duration_value(const Context& ctx, const toml::node& node, const std::string& path, const Range& range);
// An array (of any length and element types).
Result<const toml::array*> array_value(const Context& ctx, const toml::node& node, const std::string& path);

// Resolves a relative file path against ctx.dir (absolute, normalised).
std::string resolve_path(const Context& ctx, const std::string& path);

// One table of the document with its key path ("scene[0].liquid"). Getters
// leave `out` unchanged when the key is absent.
class TableReader {
 public:
  TableReader(const Context& ctx, const toml::table& table, std::string path)
      : ctx_(ctx), table_(table), path_(std::move(path)) {}

  // The first unknown key in file order, if any.
  [[nodiscard]] Result<void> allow_only(std::initializer_list<std::string_view> keys) const;

  [[nodiscard]] Result<void> get(std::string_view key, int& out, long long lo, long long hi) const;
  [[nodiscard]] Result<void> get(std::string_view key, std::uint32_t& out) const;
  [[nodiscard]] Result<void> get(std::string_view key, double& out, const Range& range) const;
  [[nodiscard]] Result<void> get(std::string_view key, bool& out) const;
  [[nodiscard]] Result<void> get(std::string_view key, std::string& out) const;
  [[nodiscard]] Result<void> get_duration(std::string_view key, double& out, const Range& range) const;
  // A choice, named as the setting's module spells it (core/enum_names.h):
  // parsed here, once.
  template <class E, std::size_t N>
  [[nodiscard]] Result<void> get_enum(std::string_view key, E& out, const std::array<EnumName<E>, N>& names) const {
    std::string text;
    STFX_TRY(get_choice(key, text, names_of<E>(names),
                        [&](const std::string& t) { return enum_from<E>(names, t).has_value(); }));
    if (!text.empty()) out = *enum_from<E>(names, text);
    return {};
  }
  // A file path, resolved against the config's folder.
  [[nodiscard]] Result<void> get_path(std::string_view key, std::string& out) const;
  // get_path(), and where the key is ("FILE:LINE:COLUMN: path.key") for a
  // later check_input_file().
  [[nodiscard]] Result<void> get_path_with_place(std::string_view key, std::string& out, std::string& place) const;
  // nullptr when absent; an error when present but not a table.
  [[nodiscard]] Result<const toml::table*> table(std::string_view key) const;
  [[nodiscard]] Result<const toml::array*> array(std::string_view key) const;

  [[nodiscard]] const toml::node* node(std::string_view key) const { return table_.get(key); }
  [[nodiscard]] bool has(std::string_view key) const { return table_.contains(key); }
  [[nodiscard]] std::string sub(std::string_view key) const;
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const Context& context() const { return ctx_; }
  [[nodiscard]] const toml::table& raw() const { return table_; }
  // An error about the table itself, or about a key missing from it.
  [[nodiscard]] Error error(const std::string& path, const std::string& problem) const;
  [[nodiscard]] Error error_at_key(std::string_view key, const std::string& problem) const;

 private:
  // The string under `key` into `out` when `known(it)`; else the error
  // "... is not a choice (expected EXPECTED)" at the key. Absent: nothing.
  [[nodiscard]] Result<void> get_choice(std::string_view key, std::string& out, const std::string& expected,
                                        const std::function<bool(const std::string&)>& known) const;

  const Context& ctx_;
  const toml::table& table_;
  std::string path_;
};

// A file a config names must exist and be readable now: "PLACE: no such file:
// PATH" otherwise (PLACE from get_path_with_place). Empty paths pass.
Result<void> check_input_file(const std::string& path, const std::string& place);

}  // namespace stfx::toml_reading
