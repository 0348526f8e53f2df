#include "geometry/plane_file.h"

#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/atomic_output.h"
#include "core/text_file.h"

namespace stfx {

namespace {

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t pos = 0;
  while (pos < line.size()) {
    while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r')) ++pos;
    const std::size_t start = pos;
    while (pos < line.size() && line[pos] != ' ' && line[pos] != '\t' && line[pos] != '\r') ++pos;
    if (pos > start) words.push_back(line.substr(start, pos - start));
  }
  return words;
}

std::optional<double> parse_double(std::string_view word) {
  double value = 0;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (ec != std::errc() || ptr != word.data() + word.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer(std::string_view word) {
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (ec != std::errc() || ptr != word.data() + word.size()) return std::nullopt;
  return value;
}

enum Field { kNormal, kOrigin, kPoint1, kPoint2, kFieldCount };
constexpr std::array<std::string_view, kFieldCount> kFieldNames = {"normal", "origin", "point1", "point2"};

class PlaneFileParser {
 public:
  explicit PlaneFileParser(std::string name) : name_(std::move(name)) {}

  Result<PlaneFile> parse(std::string_view text) {
    std::size_t pos = 0;
    while (pos <= text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      ++line_;
      std::string_view line = text.substr(pos, end - pos);
      if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
      STFX_TRY(take_line(split_words(line)));
      pos = end + 1;
    }
    return finish();
  }

 private:
  Error fail(const std::string& problem) const {
    return bad_input(name_ + ":" + std::to_string(line_) + ": " + problem);
  }

  Result<void> take_line(const std::vector<std::string_view>& words) {
    if (words.empty()) return {};
    const std::string_view key = words[0];
    if (key == "num_planes") return take_num_planes(words);
    if (!declared_count_) return fail("expected 'num_planes N' before '" + std::string(key) + "'");
    if (key == "slices") return take_slices(words);
    if (key == "mode") return take_mode(words);
    if (key == "start_plane") return take_start(words);
    if (key == "end_plane") return take_end(words);
    for (int f = 0; f < kFieldCount; ++f) {
      if (key == kFieldNames[static_cast<std::size_t>(f)]) return take_vector(static_cast<Field>(f), words);
    }
    return fail("unknown keyword '" + std::string(key) +
                "' (expected num_planes, slices, mode, start_plane, normal, origin, point1, point2 or end_plane)");
  }

  Result<void> take_num_planes(const std::vector<std::string_view>& words) {
    if (declared_count_) return fail("second 'num_planes'");
    if (words.size() != 2) return fail("'num_planes' takes one whole number");
    const auto count = parse_integer(words[1]);
    if (!count || *count < 1 || *count > 1000000) {
      return fail("'" + std::string(words[1]) + "' is not a plane count (a whole number from 1)");
    }
    declared_count_ = *count;
    return {};
  }

  // Optional (stfx): the frames to make and how, so that a preset runs alone.
  Result<void> take_slices(const std::vector<std::string_view>& words) {
    if (in_block_) return fail("'slices' inside plane " + std::to_string(block_id_) + " (it belongs outside blocks)");
    if (file_.slices) return fail("second 'slices'");
    const auto count = words.size() == 2 ? parse_integer(words[1]) : std::nullopt;
    if (!count || *count < 1 || *count > 1000000) {
      return fail("'slices' takes the number of output frames (a whole number from 1 to 1000000)");
    }
    file_.slices = static_cast<int>(*count);
    return {};
  }

  Result<void> take_mode(const std::vector<std::string_view>& words) {
    if (in_block_) return fail("'mode' inside plane " + std::to_string(block_id_) + " (it belongs outside blocks)");
    if (!file_.mode.empty()) return fail("second 'mode'");
    if (words.size() != 2 || (words[1] != "explicit" && words[1] != "parallel" && words[1] != "interpolate")) {
      return fail("'mode' takes one of explicit, parallel, interpolate");
    }
    file_.mode = std::string(words[1]);
    return {};
  }

  Result<void> take_start(const std::vector<std::string_view>& words) {
    if (in_block_) return fail("'start_plane' inside plane " + std::to_string(block_id_) + " (missing end_plane)");
    if (words.size() != 2) return fail("'start_plane' takes the plane's id");
    const auto id = parse_integer(words[1]);
    if (!id) return fail("'" + std::string(words[1]) + "' is not a plane id (a whole number)");
    in_block_ = true;
    block_id_ = *id;
    block_line_ = line_;
    have_.fill(false);
    current_ = Plane{};
    return {};
  }

  Result<void> take_vector(Field field, const std::vector<std::string_view>& words) {
    const std::string field_name(kFieldNames[static_cast<std::size_t>(field)]);
    if (!in_block_) return fail("'" + field_name + "' outside a start_plane/end_plane block");
    if (have_[static_cast<std::size_t>(field)])
      return fail("plane " + std::to_string(block_id_) + " has two '" + field_name + "' lines");
    if (words.size() != 4) {
      return fail("'" + field_name + "' takes three numbers (X Y Z), got " + std::to_string(words.size() - 1));
    }
    glm::dvec3 value;
    for (int k = 0; k < 3; ++k) {
      const auto number = parse_double(words[static_cast<std::size_t>(k) + 1]);
      if (!number) {
        return fail("'" + std::string(words[static_cast<std::size_t>(k) + 1]) + "' in '" + field_name +
                    "' is not a finite number");
      }
      value[k] = *number;
    }
    switch (field) {
      case kNormal:
        current_.normal = value;
        break;
      case kOrigin:
        current_.origin = value;
        break;
      case kPoint1:
        current_.u = value;
        break;
      case kPoint2:
        current_.v = value;
        break;
      case kFieldCount:
        break;
    }
    have_[static_cast<std::size_t>(field)] = true;
    return {};
  }

  Result<void> take_end(const std::vector<std::string_view>& words) {
    if (!in_block_) return fail("'end_plane' without start_plane");
    if (words.size() != 2) return fail("'end_plane' takes the plane's id");
    const auto id = parse_integer(words[1]);
    if (!id || *id != block_id_) {
      return fail("'end_plane " + std::string(words[1]) + "' closes plane " + std::to_string(block_id_) +
                  " (the ids must match)");
    }
    for (int f = 0; f < kFieldCount; ++f) {
      if (!have_[static_cast<std::size_t>(f)]) {
        return fail("plane " + std::to_string(block_id_) + " (from line " + std::to_string(block_line_) + ") has no '" +
                    std::string(kFieldNames[static_cast<std::size_t>(f)]) + "' line");
      }
    }
    const double n = std::sqrt(current_.normal.x * current_.normal.x + current_.normal.y * current_.normal.y +
                               current_.normal.z * current_.normal.z);
    if (n == 0) return fail("plane " + std::to_string(block_id_) + " has a zero normal");
    const bool u_zero = current_.u == glm::dvec3(0);
    const bool v_zero = current_.v == glm::dvec3(0);
    if (u_zero || v_zero) {
      return fail("plane " + std::to_string(block_id_) + " has a zero " + (u_zero ? "point1" : "point2") +
                  " (the per-pixel step of the output's " + (u_zero ? "x" : "y") + " axis)");
    }
    if (glm::cross(current_.u, current_.v) == glm::dvec3(0)) {
      return fail("plane " + std::to_string(block_id_) +
                  " has parallel point1 and point2 (the output's x and y steps must span a plane)");
    }
    planes_.push_back(current_);
    in_block_ = false;
    return {};
  }

  Result<PlaneFile> finish() {
    if (!declared_count_) return bad_input(name_ + ":1: not a plane file (no 'num_planes N')");
    if (in_block_) {
      return bad_input(name_ + ":" + std::to_string(line_) + ": plane " + std::to_string(block_id_) + " (from line " +
                       std::to_string(block_line_) + ") has no end_plane");
    }
    if (static_cast<long long>(planes_.size()) != *declared_count_) {
      return bad_input(name_ + ":" + std::to_string(line_) + ": num_planes says " + std::to_string(*declared_count_) +
                       " but the file has " + std::to_string(planes_.size()) + " plane blocks");
    }
    file_.planes = std::move(planes_);
    return std::move(file_);
  }

  std::string name_;
  int line_ = 0;
  std::optional<long long> declared_count_;
  bool in_block_ = false;
  long long block_id_ = 0;
  int block_line_ = 0;
  std::array<bool, kFieldCount> have_{};
  Plane current_;
  std::vector<Plane> planes_;
  PlaneFile file_;
};

}  // namespace

Result<PlaneFile> parse_plane_file_with_settings(std::string_view text, const std::string& name) {
  return PlaneFileParser(name).parse(text);
}

Result<std::vector<Plane>> parse_plane_file(std::string_view text, const std::string& name) {
  auto file = parse_plane_file_with_settings(text, name);
  if (!file) return file.error();
  return std::move(file->planes);
}

Result<PlaneFile> read_plane_file_with_settings(const std::string& path) {
  auto text = read_text_file(path, std::uint64_t{64} << 20, "plane file");
  if (!text) return text.error();
  return parse_plane_file_with_settings(*text, path);
}

Result<std::vector<Plane>> read_plane_file(const std::string& path) {
  auto file = read_plane_file_with_settings(path);
  if (!file) return file.error();
  return std::move(file->planes);
}

std::string format_number(double value) {
  if (value == 0) return "0";  // also turns -0 into 0
  std::array<char, 64> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return std::string(buf.data(), ec == std::errc() ? ptr : buf.data());
}

std::string format_plane_file(const std::vector<Plane>& planes) {
  std::string out = "num_planes " + std::to_string(planes.size()) + "\n";
  const auto vec = [](const glm::dvec3& v) {
    return format_number(v.x) + " " + format_number(v.y) + " " + format_number(v.z) + "\n";
  };
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const Plane& p = planes[k];
    out += "start_plane " + std::to_string(k) + "\n";
    out += "normal " + vec(p.normal);
    out += "origin " + vec(p.origin);
    out += "point1 " + vec(p.u);
    out += "point2 " + vec(p.v);
    out += "end_plane " + std::to_string(k) + "\n";
  }
  return out;
}

Result<void> write_plane_file(const std::string& path, const std::vector<Plane>& planes, bool force) {
  return write_text_atomically(path, format_plane_file(planes), force, "plane file");
}

}  // namespace stfx
