// Surface files (docs/formats.md, "Surface files"): TOML naming the key
// surfaces of a render and how the frames between them are made.
//
//   slices = 30            # N output frames (optional; --slices overrides)
//   between = "warp"       # warp | parallel | explicit
//   [[surface]]            # the first is the front, the last the back
//   kind = "bezier"
//   size = [4, 4]          # m x n control points, row by row (v outer, u inner)
//   points = [[-0.5, -0.5, 10], [255, -0.5, 12], ...]
//
// Every problem is one BadInput line "FILE:LINE:COLUMN: surface[K].key:
// problem (expected ...)". Map images and meshes are read with the file,
// their paths relative to its folder.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "geometry/surface.h"
#include "geometry/surface_grid.h"

namespace stfx {

struct SurfaceFile {
  std::vector<Surface> surfaces;
  std::optional<int> slices;
  Between between = Between::Warp;
};

inline constexpr std::uint64_t kMaxSurfaceFileBytes = std::uint64_t{64} << 20;

// `name` is the file's path: messages name it, relative paths resolve
// against its folder. Map images count against `budget`.
Result<SurfaceFile> parse_surface_file(std::string_view text, const std::string& name, MemoryBudget& budget);
Result<SurfaceFile> read_surface_file(const std::string& path, MemoryBudget& budget);

// The file as TOML that reads back to the same surfaces (numbers in their
// shortest exact form, map and mesh paths absolute).
std::string format_surface_file(const SurfaceFile& file);
// Atomic (temporary name, then rename); refuses an existing file without force.
Result<void> write_surface_file(const std::string& path, const SurfaceFile& file, bool force);

}  // namespace stfx
