// Selecting an object in a clip (issue 18: effects on one object): seeds are
// boxes or points at one frame, given on the command line as
//   --box 'x,y,w,h@t'   pixels x .. x + w - 1, y .. y + h - 1 of frame t
//   --point 'x,y@t'     pixel (x, y) of frame t
// (integers: pixels from the frame's top left, frames from the first frame
// of the loaded range). Positive seeds mark the object, negative ones
// (--exclude-box, --exclude-point) what is not part of it.
//
// Every problem is one BadInput line naming the option and its text:
// "--box '10,10,0,5@3': width and height must be at least 1".
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace stfx {

struct Seed {
  enum class Kind { Box, Point };
  Kind kind = Kind::Point;
  bool positive = true;
  int x = 0;  // a point: its pixel; a box: its top-left pixel
  int y = 0;
  int width = 1;  // a point: 1 x 1
  int height = 1;
  int frame = 0;
  std::string option;  // as given, for messages: "--box '10,10,40,30@20'"
};

// Parses one seed's text for `option` ("--box", "--point", "--exclude-box"
// or "--exclude-point"); checks only its own syntax and ranges.
Result<Seed> parse_seed(const std::string& option, const std::string& text);

// The clip a seed must fall in: its frame size and frame count.
struct SeedClip {
  int width = 0;
  int height = 0;
  int frames = 0;
};

// Checks a seed against the clip: inside the frame (a box wholly), at a
// frame the clip has.
Result<void> check_seed(const Seed& seed, const SeedClip& clip);

// Text given on the command line as messages quote it: control characters
// escaped (\n, \xNN), so that a message stays one line whatever was given.
std::string escape_for_message(const std::string& text);

// All seeds of a command: at least one positive, each checked.
Result<void> check_seeds(const std::vector<Seed>& seeds, const SeedClip& clip);

// A seed written back: its option ("--box", "--exclude-point", ...) and its
// text ("x,y,w,h@t" or "x,y@t"), which parse_seed() reads as the same seed.
const char* seed_option(const Seed& seed);
std::string seed_text(const Seed& seed);

// A seeds file (what `stfx preview` saves, `stfx segment --seeds` reads):
// one seed a line as its command-line option and text, e.g.
//   --box 120,80,40,60@20
//   --exclude-point 10,12@20
// with blank lines and lines starting with # ignored.
std::string seeds_file_text(const std::vector<Seed>& seeds);
// The seeds of a file's text; a bad line is BadInput "PATH:LINE: problem".
Result<std::vector<Seed>> parse_seeds_file(const std::string& path, std::string_view text);

}  // namespace stfx
