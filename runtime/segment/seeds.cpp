#include "segment/seeds.h"

#include <charconv>
#include <cstdint>

namespace stfx {
namespace {

// The comma-separated integers before '@' and the frame after it.
bool split_numbers(const std::string& text, std::vector<long long>& numbers, long long& frame) {
  const auto at = text.find('@');
  if (at == std::string::npos || text.find('@', at + 1) != std::string::npos) return false;
  const auto parse = [](const char* first, const char* last, long long& value) {
    const auto [ptr, ec] = std::from_chars(first, last, value);
    return ec == std::errc() && ptr == last && first != last;
  };
  const char* p = text.data();
  const char* end = text.data() + at;
  while (true) {
    const char* comma = p;
    while (comma != end && *comma != ',') ++comma;
    long long value = 0;
    if (!parse(p, comma, value)) return false;
    numbers.push_back(value);
    if (comma == end) break;
    p = comma + 1;
  }
  return parse(text.data() + at + 1, text.data() + text.size(), frame);
}

constexpr long long kLargest = INT32_MAX;

}  // namespace

std::string escape_for_message(const std::string& text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (byte < 0x20 || byte == 0x7f) {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

Result<Seed> parse_seed(const std::string& option, const std::string& text) {
  Seed seed;
  seed.positive = option.rfind("--exclude-", 0) != 0;
  seed.kind = option.find("box") != std::string::npos ? Seed::Kind::Box : Seed::Kind::Point;
  seed.option = option + " '" + escape_for_message(text) + "'";
  const bool box = seed.kind == Seed::Kind::Box;
  const auto fail = [&](const std::string& problem) { return bad_input(seed.option + ": " + problem); };
  std::vector<long long> numbers;
  long long frame = 0;
  if (!split_numbers(text, numbers, frame) || numbers.size() != (box ? 4U : 2U)) {
    return fail(box ? "expected x,y,w,h@t (integers: pixels and a frame)"
                    : "expected x,y@t (integers: a pixel and a frame)");
  }
  for (const long long n : numbers) {
    if (n < 0) return fail("coordinates must be 0 or more (pixels from the frame's top left)");
    if (n > kLargest) return fail(std::to_string(n) + " is too large for a pixel");
  }
  if (frame < 0) return fail("the frame must be 0 or more");
  if (frame > kLargest) return fail(std::to_string(frame) + " is too large for a frame");
  seed.x = static_cast<int>(numbers[0]);
  seed.y = static_cast<int>(numbers[1]);
  if (box) {
    if (numbers[2] < 1 || numbers[3] < 1) return fail("width and height must be at least 1");
    seed.width = static_cast<int>(numbers[2]);
    seed.height = static_cast<int>(numbers[3]);
  }
  seed.frame = static_cast<int>(frame);
  return seed;
}

Result<void> check_seed(const Seed& seed, const SeedClip& clip) {
  const auto fail = [&](const std::string& problem) { return bad_input(seed.option + ": " + problem); };
  if (seed.frame >= clip.frames) {
    return fail("frame " + std::to_string(seed.frame) + " is past the end (the clip has " +
                std::to_string(clip.frames) +
                (clip.frames == 1 ? " frame)" : " frames, 0.." + std::to_string(clip.frames - 1) + ")"));
  }
  // In 64 bits: x + width cannot overflow.
  const long long right = static_cast<long long>(seed.x) + seed.width;
  const long long bottom = static_cast<long long>(seed.y) + seed.height;
  if (right > clip.width || bottom > clip.height) {
    return fail(std::string(seed.kind == Seed::Kind::Box ? "the box reaches" : "the point lies") + " outside the " +
                std::to_string(clip.width) + "x" + std::to_string(clip.height) + " frame");
  }
  return {};
}

Result<void> check_seeds(const std::vector<Seed>& seeds, const SeedClip& clip) {
  bool positive = false;
  for (const Seed& seed : seeds) {
    STFX_TRY(check_seed(seed, clip));
    positive = positive || seed.positive;
  }
  if (!positive) return bad_input("no object chosen: give --box 'x,y,w,h@t' or --point 'x,y@t'");
  return {};
}

const char* seed_option(const Seed& seed) {
  const bool box = seed.kind == Seed::Kind::Box;
  return seed.positive ? (box ? "--box" : "--point") : (box ? "--exclude-box" : "--exclude-point");
}

std::string seed_text(const Seed& seed) {
  std::string text = std::to_string(seed.x) + "," + std::to_string(seed.y);
  if (seed.kind == Seed::Kind::Box) text += "," + std::to_string(seed.width) + "," + std::to_string(seed.height);
  return text + "@" + std::to_string(seed.frame);
}

std::string seeds_file_text(const std::vector<Seed>& seeds) {
  std::string text = "# stfx seeds: one a line, as stfx segment's options (stfx segment --seeds FILE)\n";
  for (const Seed& seed : seeds) text += std::string(seed_option(seed)) + " " + seed_text(seed) + "\n";
  return text;
}

Result<std::vector<Seed>> parse_seeds_file(const std::string& path, std::string_view text) {
  std::vector<Seed> seeds;
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    line = line.substr(first, line.find_last_not_of(" \t") + 1 - first);
    const std::string where = escape_for_message(path) + ":" + std::to_string(line_number) + ": ";
    const std::size_t space = line.find_first_of(" \t");
    const std::string option = line.substr(0, space);
    if (option != "--box" && option != "--point" && option != "--exclude-box" && option != "--exclude-point") {
      return bad_input(where + "'" + escape_for_message(option) +
                       "' is not a seed (expected --box, --point, --exclude-box or --exclude-point and its text)");
    }
    const std::string value = space == std::string::npos ? "" : line.substr(line.find_first_not_of(" \t", space));
    auto seed = parse_seed(option, value);
    if (!seed) return bad_input(where + seed.error().message);
    seeds.push_back(std::move(*seed));
  }
  return seeds;
}

}  // namespace stfx
