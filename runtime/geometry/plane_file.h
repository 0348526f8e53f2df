// The thesis's plane orientation files (Figures 13 and 14):
//
//   num_planes 3
//   start_plane 0
//   normal 0 0 1
//   origin -0.5 -0.5 0
//   point1 1 0 0
//   point2 0 1 0
//   end_plane 0
//   ...
//
// Reading accepts blank lines, '#' comments and any field order inside a
// block; writing produces exactly the thesis's layout. Two optional lines
// outside the blocks (stfx's, so that a preset runs alone; files without them
// are thesis files as before) say how to make the output frames:
//
//   slices 51          # N output frames (as --slices)
//   mode interpolate   # explicit | parallel | interpolate (as --mode)
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "geometry/plane.h"

namespace stfx {

struct PlaneFile {
  std::vector<Plane> planes;
  std::optional<int> slices;  // the file's 'slices N'
  std::string mode;           // the file's 'mode ...'; empty when it has none
};

// `name` is used in error messages ("name:LINE: problem").
Result<PlaneFile> parse_plane_file_with_settings(std::string_view text, const std::string& name);
Result<PlaneFile> read_plane_file_with_settings(const std::string& path);
// The planes only (the settings lines are checked, then dropped).
Result<std::vector<Plane>> parse_plane_file(std::string_view text, const std::string& name);
Result<std::vector<Plane>> read_plane_file(const std::string& path);

// Numbers in their shortest exact form: "-0.5", "0", "100".
std::string format_plane_file(const std::vector<Plane>& planes);
// Atomic (temporary name, then rename); refuses an existing file without force.
Result<void> write_plane_file(const std::string& path, const std::vector<Plane>& planes, bool force);

// "1.5" for 1.5, "0" for -0; shortest text that reads back to the same double.
std::string format_number(double value);

}  // namespace stfx
