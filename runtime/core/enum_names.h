// The names of an enum's values as a config file spells them, declared once
// beside the enum (in the module that owns the setting) and used by the
// config reader (parsed once, at load), the config dump and messages.
#pragma once

#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stfx {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

// The spelling of `value` ("" if the table lacks it: a bug caught by tests).
template <class E>
constexpr std::string_view name_of(std::span<const EnumName<E>> names, E value) {
  for (const EnumName<E>& n : names) {
    if (n.value == value) return n.name;
  }
  return {};
}

template <class E>
std::optional<E> enum_from(std::span<const EnumName<E>> names, std::string_view text) {
  for (const EnumName<E>& n : names) {
    if (n.name == text) return n.value;
  }
  return std::nullopt;
}

// "a, b or c" for messages: any sized range of strings or string views.
template <class Names>
std::string or_list(const Names& names) {
  std::string out;
  std::size_t k = 0;
  for (const auto& name : names) {
    if (k > 0) out += k + 1 == std::size(names) ? " or " : ", ";
    out += name;
    ++k;
  }
  return out;
}

// The spellings of an enum's values as or_list() writes them.
// (No std::views here: Debian 12's clang cannot compile libstdc++ 12's
// ranges, and the fuzz build is clang.)
template <class E>
std::string names_of(std::span<const EnumName<E>> names) {
  std::vector<std::string_view> spellings;
  spellings.reserve(names.size());
  for (const EnumName<E>& n : names) spellings.push_back(n.name);
  return or_list(spellings);
}

}  // namespace stfx
