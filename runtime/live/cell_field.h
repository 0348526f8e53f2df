// A coarse field over a frame, one value per cell of divisor x divisor
// pixels, read bilinearly between cell centres: Liquid Time's delays and
// the visitor effect's opacity (live/liquid_time.h, live/visitor_effect.h).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace stfx {

// Per frame column: the left cell of its bilinear pair and the right one's
// weight (0 with a single column of cells).
struct CellColumns {
  std::vector<int> cell;
  std::vector<float> weight;
};

inline CellColumns cell_columns(int width, int divisor, int cells_w) {
  CellColumns columns;
  columns.cell.resize(static_cast<std::size_t>(width));
  columns.weight.resize(static_cast<std::size_t>(width));
  for (int x = 0; x < width; ++x) {
    const double f = std::clamp((x + 0.5) / divisor - 0.5, 0.0, cells_w - 1.0);
    const int cell = std::min(static_cast<int>(f), std::max(0, cells_w - 2));
    columns.cell[static_cast<std::size_t>(x)] = cell;
    columns.weight[static_cast<std::size_t>(x)] = cells_w > 1 ? static_cast<float>(f - cell) : 0.0f;
  }
  return columns;
}

// Frame row y's upper row of cells, the lower one and the lower's weight.
struct CellRow {
  int top = 0;
  int bottom = 0;
  float weight = 0.0f;
};

inline CellRow cell_row(int y, int divisor, int cells_h) {
  const double f = std::clamp((y + 0.5) / divisor - 0.5, 0.0, cells_h - 1.0);
  const int top = std::min(static_cast<int>(f), std::max(0, cells_h - 2));
  return {top, std::min(top + 1, cells_h - 1), static_cast<float>(f - top)};
}

// The field (cells_w x cells_h, rows packed) at a normalised position of a
// width x height frame, bilinear between cell centres, clamped at the edges.
inline double cell_field_at(const std::vector<float>& field, int cells_w, int cells_h, int divisor, int width,
                            int height, double x, double y) {
  const double fx = std::clamp(x * width / divisor - 0.5, 0.0, cells_w - 1.0);
  const double fy = std::clamp(y * height / divisor - 0.5, 0.0, cells_h - 1.0);
  const int x0 = static_cast<int>(fx);
  const int y0 = static_cast<int>(fy);
  const int x1 = std::min(x0 + 1, cells_w - 1);
  const int y1 = std::min(y0 + 1, cells_h - 1);
  auto at = [&](int cx, int cy) { return static_cast<double>(field[static_cast<std::size_t>(cy) * cells_w + cx]); };
  const double top = at(x0, y0) + (at(x1, y0) - at(x0, y0)) * (fx - x0);
  const double bottom = at(x0, y1) + (at(x1, y1) - at(x0, y1)) * (fx - x0);
  return top + (bottom - top) * (fy - y0);
}

}  // namespace stfx
