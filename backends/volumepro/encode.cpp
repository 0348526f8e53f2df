// Classification and run-length encoding of the board's slots
// (board_memory.h): per voxel, the table's opacity (times the gradient
// modulation) and colour, the quantised gradient direction; then, per line,
// the runs of non-transparent voxels. Only slots whose signature changed are
// redone.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "view/view.h"
#include "volumepro/board_memory.h"

namespace stfx::volumepro {

namespace {

bool needs_gradient(const Classification& c) {
  return c.gradient_opacity || c.normals;
}

std::array<std::uint64_t, 4> signature_of(const BoardMemory& m, int t) {
  const bool gradient = needs_gradient(m.classification);
  const auto slot = static_cast<std::size_t>(m.slot_of(t));
  const std::uint64_t before = gradient && t > 0 ? m.stamp[static_cast<std::size_t>(m.slot_of(t - 1))] : 0;
  const std::uint64_t after = gradient && t + 1 < m.count ? m.stamp[static_cast<std::size_t>(m.slot_of(t + 1))] : 0;
  return {m.stamp[slot], before, after, m.class_version};
}

int thread_count(int requested) {
  return requested > 0 ? requested : std::max(1, omp_get_max_threads());
}

// Per classification: the 12-bit opacity of each table entry.
struct Tables {
  int bits = 8;
  std::vector<std::uint16_t> opacity;
};

Tables make_tables(const Classification& c) {
  Tables tables;
  tables.bits = lut_bits(c.lut);
  tables.opacity.resize(c.lut.opacity.size());
  for (std::size_t i = 0; i < c.lut.opacity.size(); ++i) {
    tables.opacity[i] = static_cast<std::uint16_t>(std::lround(static_cast<double>(c.lut.opacity[i]) * kOpacityOne));
  }
  return tables;
}

// The classified voxels of the slot at time t, dense (x fastest).
void classify_slot(const BoardMemory& m, const Tables& tables, int t, std::vector<Voxel>& out) {
  const Classification& c = m.classification;
  const std::size_t slot = static_cast<std::size_t>(m.slot_of(t));
  const std::uint8_t* lum = m.lum[slot].data();
  const std::uint8_t* raw = m.raw_slot(static_cast<int>(slot));
  const std::uint8_t* before = m.lum[static_cast<std::size_t>(m.slot_of(std::max(t - 1, 0)))].data();
  const std::uint8_t* after = m.lum[static_cast<std::size_t>(m.slot_of(std::min(t + 1, m.count - 1)))].data();
  const bool gradient = needs_gradient(c);
  const bool own_colour = c.voxel_colour && m.channels >= 3;
  const auto ch = static_cast<std::size_t>(m.channels);
  const glm::dvec3 world_step = 1.0 / m.spacing();  // gradient per world voxel
  const int nx = m.nx;
  const int ny = m.ny;
  for (int y = 0; y < ny; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(nx);
    const std::size_t up = static_cast<std::size_t>(std::max(y - 1, 0)) * static_cast<std::size_t>(nx);
    const std::size_t down = static_cast<std::size_t>(std::min(y + 1, ny - 1)) * static_cast<std::size_t>(nx);
    for (int x = 0; x < nx; ++x) {
      const std::size_t p = row + static_cast<std::size_t>(x);
      const std::uint8_t* voxel = raw + p * ch;
      std::size_t index = lum[p];
      if (tables.bits == 12) {
        const float l = m.channels >= 3 ? voxel_luminance(voxel, m.channels) : static_cast<float>(voxel[0]);
        index = static_cast<std::size_t>(std::clamp(std::lround(16.0f * l), 0L, 4095L));
      }
      Voxel v{tables.opacity[index], kNoNormal, 0, 0, 0, 0};
      if (gradient) {
        const std::size_t left = row + static_cast<std::size_t>(std::max(x - 1, 0));
        const std::size_t right = row + static_cast<std::size_t>(std::min(x + 1, nx - 1));
        const glm::dvec3 g{
            0.5 * (lum[right] - lum[left]) * world_step.x,
            0.5 * (lum[down + static_cast<std::size_t>(x)] - lum[up + static_cast<std::size_t>(x)]) * world_step.y,
            0.5 * (after[p] - before[p]) * world_step.z};
        if (c.gradient_opacity) {
          const auto magnitude = static_cast<std::size_t>(std::min(255L, std::lround(glm::length(g))));
          const double modulated = static_cast<double>(c.lut.opacity[index]) * c.gradient_table[magnitude];
          v.opacity = static_cast<std::uint16_t>(std::lround(modulated * kOpacityOne));
        }
        if (c.normals) v.normal = encode_normal(-g);
      }
      if (v.opacity != 0) {
        if (own_colour) {
          v.r = voxel[0];
          v.g = voxel[1];
          v.b = voxel[2];
        } else {
          const auto& colour = c.lut.colour[index];
          v.r = colour[0];
          v.g = colour[1];
          v.b = colour[2];
        }
      }
      out[p] = v;
    }
  }
}

// Runs of one line: `count` voxels at `voxel(k)`.
template <class At>
void encode_line(SlotLines& lines, int count, At&& at) {
  int k = 0;
  while (k < count) {
    while (k < count && at(k).opacity == 0) ++k;
    if (k == count) break;
    const int start = k;
    const auto first = static_cast<std::uint32_t>(lines.voxels.size());
    while (k < count && at(k).opacity != 0) lines.voxels.push_back(at(k++));
    lines.spans.push_back({static_cast<std::uint16_t>(start), static_cast<std::uint16_t>(k - start), first});
  }
  lines.first.push_back(static_cast<std::uint32_t>(lines.spans.size()));
}

void encode_slot(const std::vector<Voxel>& dense, int nx, int ny, int layout, SlotLines& lines) {
  lines.first.clear();
  lines.spans.clear();
  lines.voxels.clear();
  lines.first.push_back(0);
  if (layout == 0) {
    for (int y = 0; y < ny; ++y) {
      const Voxel* row = dense.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(nx);
      encode_line(lines, nx, [&](int x) -> const Voxel& { return row[x]; });
    }
  } else {
    for (int x = 0; x < nx; ++x) {
      encode_line(lines, ny, [&](int y) -> const Voxel& {
        return dense[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x)];
      });
    }
  }
}

}  // namespace

std::uint16_t encode_normal(const glm::dvec3& direction) {
  const double l1 = std::abs(direction.x) + std::abs(direction.y) + std::abs(direction.z);
  if (!(l1 > 1e-12)) return kNoNormal;
  double u = direction.x / l1;
  double v = direction.y / l1;
  if (direction.z < 0) {
    const double fu = (1 - std::abs(v)) * (u >= 0 ? 1 : -1);
    const double fv = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    u = fu;
    v = fv;
  }
  const auto quantise = [](double a) {
    return std::clamp(static_cast<int>(std::lround((a * 0.5 + 0.5) * (kNormalSide - 1))), 0, kNormalSide - 1);
  };
  return static_cast<std::uint16_t>(quantise(v) * kNormalSide + quantise(u));
}

glm::dvec3 decode_normal(std::uint16_t code) {
  if (code >= kNoNormal) return glm::dvec3(0);
  const double u = (code % kNormalSide) / double{kNormalSide - 1} * 2 - 1;
  const double v = (code / kNormalSide) / double{kNormalSide - 1} * 2 - 1;
  glm::dvec3 n{u, v, 1 - std::abs(u) - std::abs(v)};
  if (n.z < 0) {
    const double fu = (1 - std::abs(v)) * (u >= 0 ? 1 : -1);
    const double fv = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    n.x = fu;
    n.y = fv;
  }
  return glm::normalize(n);
}

void update_encoding(BoardMemory& m, int layout, int threads) {
  auto& slots = m.lines[static_cast<std::size_t>(layout)];
  slots.resize(static_cast<std::size_t>(m.slots));
  std::vector<int> todo;
  for (int t = 0; t < m.count; ++t) {
    if (slots[static_cast<std::size_t>(m.slot_of(t))].signature != signature_of(m, t)) todo.push_back(t);
  }
  if (todo.empty()) return;
  const Tables tables = make_tables(m.classification);
  const int n = static_cast<int>(todo.size());
#pragma omp parallel num_threads(std::min(thread_count(threads), n))
  {
    std::vector<Voxel> dense(static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny));
#pragma omp for schedule(dynamic, 1)
    for (int k = 0; k < n; ++k) {
      const int t = todo[static_cast<std::size_t>(k)];
      classify_slot(m, tables, t, dense);
      SlotLines& lines = slots[static_cast<std::size_t>(m.slot_of(t))];
      encode_slot(dense, m.nx, m.ny, layout, lines);
      lines.signature = signature_of(m, t);
    }
  }
  m.stats.slices_encoded += static_cast<std::uint64_t>(n);
  m.stats.voxels_classified += static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(m.nx) * m.ny;
}

void update_fields(BoardMemory& m, int layout, bool rgb, int threads) {
  const int first = layout == 0 ? 1 : 0;
  const int last = rgb && m.channels >= 3 ? 3 : 0;
  if (first > last) return;
  const std::size_t voxels = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny);
  const auto ch = static_cast<std::size_t>(m.channels);
  for (int f = first; f <= last; ++f)
    m.fields[static_cast<std::size_t>(layout)][static_cast<std::size_t>(f)].resize(static_cast<std::size_t>(m.slots));
#pragma omp parallel for schedule(dynamic, 1) num_threads(thread_count(threads))
  for (int t = 0; t < m.count; ++t) {
    const auto slot = static_cast<std::size_t>(m.slot_of(t));
    for (int f = first; f <= last; ++f) {
      Field& field = m.fields[static_cast<std::size_t>(layout)][static_cast<std::size_t>(f)][slot];
      if (field.stamp == m.stamp[slot]) continue;
      field.data.resize(voxels);
      const std::uint8_t* lum = m.lum[slot].data();
      const std::uint8_t* raw = m.raw_slot(static_cast<int>(slot));
      const auto value = [&](std::size_t p) { return f == 0 ? lum[p] : raw[p * ch + static_cast<std::size_t>(f - 1)]; };
      for (int y = 0; y < m.ny; ++y) {
        for (int x = 0; x < m.nx; ++x) {
          const std::size_t p =
              static_cast<std::size_t>(y) * static_cast<std::size_t>(m.nx) + static_cast<std::size_t>(x);
          const std::size_t q =
              layout == 0 ? p
                          : static_cast<std::size_t>(x) * static_cast<std::size_t>(m.ny) + static_cast<std::size_t>(y);
          field.data[q] = value(p);
        }
      }
      field.stamp = m.stamp[slot];
    }
  }
}

}  // namespace stfx::volumepro
