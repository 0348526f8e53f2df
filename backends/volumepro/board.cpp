// The board's context and memory (board.h): options, capacity and
// downsampling, the rolling slots, lookup-table checks, and the render calls
// that bring the encodings up to date before shear-warp.
#include "volumepro/board.h"

#include <omp.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "core/memory_budget.h"
#include "view/view.h"
#include "volumepro/board_memory.h"
#include "volumepro/shear_warp.h"

namespace stfx::volumepro {

namespace {

bool parse_int(std::string_view text, int& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc() && ptr == end;
}

// "WxHxD" (their product) or a voxel count.
Result<std::uint64_t> parse_capacity(std::string_view text) {
  std::uint64_t voxels = 1;
  int factors = 0;
  bool ok = !text.empty();
  while (ok && !text.empty()) {
    const std::size_t x = text.find('x');
    std::uint64_t value = 0;
    const std::string_view part = text.substr(0, x);
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    ok = ec == std::errc() && ptr == part.data() + part.size() && value >= 1 && value <= (std::uint64_t{1} << 40);
    voxels *= value;
    ok = ok && voxels <= (std::uint64_t{1} << 40);
    ++factors;
    text = x == std::string_view::npos ? std::string_view{} : text.substr(x + 1);
    if (x != std::string_view::npos && text.empty()) ok = false;
  }
  if (!ok || (factors != 1 && factors != 3)) {
    return bad_input("volumepro: capacity must be WxHxD or a number of voxels (1 .. 2^40)");
  }
  return voxels;
}

std::string extent_text(const Extent& e) {
  return std::to_string(e.x) + "x" + std::to_string(e.y) + "x" + std::to_string(e.t);
}

std::uint64_t voxel_count(const Extent& e) {
  return static_cast<std::uint64_t>(e.x) * static_cast<std::uint64_t>(e.y) * static_cast<std::uint64_t>(e.t);
}

int ceil_div(int a, int b) {
  return (a + b - 1) / b;
}

int thread_count(int requested) {
  return requested > 0 ? requested : std::max(1, omp_get_max_threads());
}

}  // namespace

Result<BoardConfig> parse_board_options(std::string_view options) {
  BoardConfig config;
  while (!options.empty()) {
    const std::size_t amp = options.find('&');
    const std::string_view item = options.substr(0, amp);
    options = amp == std::string_view::npos ? std::string_view{} : options.substr(amp + 1);
    const std::size_t eq = item.find('=');
    const std::string_view key = item.substr(0, eq);
    const std::string_view value = eq == std::string_view::npos ? std::string_view{} : item.substr(eq + 1);
    if (key == "capacity") {
      auto capacity = parse_capacity(value);
      if (!capacity) return capacity.error();
      config.capacity = *capacity;
    } else if (key == "downsample") {
      if (value != "0" && value != "1") return bad_input("volumepro: downsample must be 0 or 1");
      config.downsample = value == "1";
    } else if (key == "threads") {
      if (!parse_int(value, config.threads) || config.threads < 0 || config.threads > 1024) {
        return bad_input("volumepro: threads must be 0..1024");
      }
    } else if (key == "lut") {
      if (value != "8" && value != "12") return bad_input("volumepro: lut must be 8 or 12 (bits)");
      config.lut_bits = value == "12" ? 12 : 8;
    } else {
      return bad_input("volumepro: unknown option '" + std::string(key) +
                       "' (expected capacity=WxHxD, downsample=0|1, threads=N, lut=8|12)");
    }
  }
  return config;
}

std::string describe(const BoardConfig& config) {
  const auto side = static_cast<std::uint64_t>(std::llround(std::cbrt(static_cast<double>(config.capacity))));
  const std::string cube = side * side * side == config.capacity ? " (" + std::to_string(side) + "^3)" : "";
  return "capacity " + std::to_string(config.capacity) + " voxels" + cube + " of any shape, " +
         (config.downsample ? "downsamples larger volumes" : "refuses larger volumes") + ", " +
         std::to_string(config.lut_bits) + "-bit lookup tables";
}

Result<void> check_lut(const Lut& lut) {
  const std::size_t n = lut.opacity.size();
  if (n != 256 && n != 4096) {
    return bad_input("volumepro LUT: " + std::to_string(n) +
                     " entries; an 8-bit table has 256 and a 12-bit table 4096");
  }
  if (lut.colour.size() != n) {
    return bad_input("volumepro LUT: " + std::to_string(n) + " opacities but " + std::to_string(lut.colour.size()) +
                     " colours");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const float o = lut.opacity[i];
    if (!(o >= 0.0f && o <= 1.0f)) {
      return bad_input("volumepro LUT: the opacity of entry " + std::to_string(i) + " is " + std::to_string(o) +
                       ", not in [0, 1]");
    }
  }
  return {};
}

int lut_bits(const Lut& lut) {
  return lut.opacity.size() == 4096 ? 12 : 8;
}

glm::dvec3 BoardMemory::offset() const {
  glm::dvec3 o{(factor.x - 1) * 0.5, (factor.y - 1) * 0.5, 0};
  if (factor.t > 1 && pushed > 0) {
    // Slot t holds the mean of a group of factor.t frames (by push index);
    // it sits at the group's middle, in the caller's time order.
    const auto newest_group = static_cast<double>((pushed - 1) / static_cast<std::uint64_t>(factor.t));
    const double oldest_group = newest_group - (count - 1);
    const double oldest_frame = static_cast<double>(pushed - std::min<std::uint64_t>(pushed, frames));
    o.z = oldest_group * factor.t + (factor.t - 1) * 0.5 - oldest_frame;
  }
  return o;
}

Board::Board(const BoardConfig& config) : config_(config), memory_(std::make_unique<BoardMemory>()) {}
Board::~Board() = default;
Board::Board(Board&&) noexcept = default;
Board& Board::operator=(Board&&) noexcept = default;

Result<void> Board::allocate(const PlaneLayout& layout, int frames) {
  if (layout.channels < 1 || layout.channels > 4 || layout.sample_bytes != 1) {
    return bad_input("volumepro: the board holds 8-bit voxels of 1 to 4 channels");
  }
  if (layout.width < 1 || layout.height < 1 || frames < 1) return bad_input("volumepro: the volume is empty");
  const Extent want{layout.width, layout.height, frames};
  const std::uint64_t capacity = config_.capacity;
  if (std::max({want.x, want.y, want.t}) > kMaxSide && !config_.downsample) {
    return bad_input("volumepro: a " + extent_text(want) + " volume is over the board's " + std::to_string(kMaxSide) +
                     " voxels on one side; use --renderer 'volumepro?downsample=1'");
  }
  // The factors: none when it fits; else spatial (up to 4 per side), else the
  // same on all three axes (slots then hold the mean of f frames, plus one
  // for the group being filled).
  Extent factor{1, 1, 1};
  const auto fits = [&](const Extent& f) {
    const Extent board{ceil_div(want.x, f.x), ceil_div(want.y, f.y), f.t == 1 ? want.t : ceil_div(want.t, f.t) + 1};
    return voxel_count(board) <= capacity && std::max({board.x, board.y, board.t}) <= kMaxSide;
  };
  if (!fits(factor)) {
    if (!config_.downsample) {
      return bad_input("volumepro: a " + extent_text(want) + " volume (" + std::to_string(voxel_count(want)) +
                       " voxels) exceeds the board's capacity of " + std::to_string(capacity) +
                       " voxels; use --renderer 'volumepro?downsample=1' or a larger capacity=WxHxD");
    }
    for (int f = 2; !fits(factor); ++f) {
      factor = f <= 4 ? Extent{f, f, 1} : Extent{f - 2, f - 2, f - 2};
      if (factor.x > std::max(want.x, want.y) && factor.t > want.t) {
        return bad_input("volumepro: no downsampling of a " + extent_text(want) + " volume fits " +
                         std::to_string(capacity) + " voxels");
      }
    }
  }
  BoardMemory m;
  m.frame = layout;
  m.frames = frames;
  m.factor = factor;
  m.nx = ceil_div(layout.width, m.factor.x);
  m.ny = ceil_div(layout.height, m.factor.y);
  m.channels = layout.channels;
  m.slots = m.factor.t == 1 ? frames : ceil_div(frames, m.factor.t) + 1;
  const std::size_t voxels = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny);
  m.pitch = (voxels * static_cast<std::size_t>(m.channels) + 63) / 64 * 64;
  // Raw voxels, luminance and one full encoding (8 bytes a voxel), claimed
  // against physical memory before anything is allocated.
  const std::uint64_t bytes = static_cast<std::uint64_t>(m.slots) * (m.pitch + voxels * 9) + Volume::kTailPadding;
  MemoryBudget budget = MemoryBudget::from_physical_ram();
  STFX_TRY(budget.reserve(bytes, "the volumepro board's memory"));
  m.raw.assign(static_cast<std::size_t>(m.slots) * m.pitch + Volume::kTailPadding, 0);
  m.stamp.assign(static_cast<std::size_t>(m.slots), 0);
  m.lum.assign(static_cast<std::size_t>(m.slots), std::vector<std::uint8_t>(voxels, 0));
  if (m.factor.t > 1) m.sum.assign(voxels * static_cast<std::size_t>(m.channels), 0);
  m.classification = memory_->classification;
  m.classified = memory_->classified;
  m.class_version = memory_->class_version;
  *memory_ = std::move(m);
  return {};
}

Result<void> Board::update_slice(const std::uint8_t* pixels) {
  BoardMemory& m = *memory_;
  if (m.slots == 0) return internal_error("volumepro: update_slice before allocate");
  const int ft = m.factor.t;
  const bool new_slot = ft == 1 || m.pushed % static_cast<std::uint64_t>(ft) == 0;
  int slot = 0;
  if (new_slot) {
    if (m.count < m.slots) {
      slot = m.slot_of(m.count);
      ++m.count;
    } else {
      slot = m.head;
      m.head = (m.head + 1) % m.slots;
    }
    m.group_frames = 0;
    std::fill(m.sum.begin(), m.sum.end(), 0U);
  } else {
    slot = m.slot_of(m.count - 1);
  }
  std::uint8_t* out = m.raw.data() + static_cast<std::size_t>(slot) * m.pitch;
  const auto ch = static_cast<std::size_t>(m.channels);
  const std::size_t row_bytes = m.frame.row_bytes();
  if (m.factor.x == 1 && m.factor.y == 1 && ft == 1) {
    std::memcpy(out, pixels, m.frame.bytes());
  } else {
    // Box means of factor.x x factor.y voxels (fewer at the edges), and of
    // the group's frames so far.
    ++m.group_frames;
    for (int by = 0; by < m.ny; ++by) {
      const int y0 = by * m.factor.y;
      const int y1 = std::min(y0 + m.factor.y, m.frame.height);
      for (int bx = 0; bx < m.nx; ++bx) {
        const int x0 = bx * m.factor.x;
        const int x1 = std::min(x0 + m.factor.x, m.frame.width);
        const std::size_t v =
            static_cast<std::size_t>(by) * static_cast<std::size_t>(m.nx) + static_cast<std::size_t>(bx);
        for (std::size_t c = 0; c < ch; ++c) {
          std::uint32_t total = 0;
          for (int y = y0; y < y1; ++y) {
            const std::uint8_t* row = pixels + static_cast<std::size_t>(y) * row_bytes;
            for (int x = x0; x < x1; ++x) total += row[static_cast<std::size_t>(x) * ch + c];
          }
          std::uint32_t n = static_cast<std::uint32_t>((y1 - y0) * (x1 - x0));
          if (ft > 1) {
            m.sum[v * ch + c] += total;
            total = m.sum[v * ch + c];
            n *= static_cast<std::uint32_t>(m.group_frames);
          }
          out[v * ch + c] = static_cast<std::uint8_t>((total + n / 2) / n);
        }
      }
    }
  }
  std::uint8_t* lum = m.lum[static_cast<std::size_t>(slot)].data();
  const std::size_t voxels = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny);
  if (m.channels < 3) {
    for (std::size_t v = 0; v < voxels; ++v) lum[v] = out[v * ch];
  } else {
    for (std::size_t v = 0; v < voxels; ++v) {
      lum[v] = static_cast<std::uint8_t>(std::clamp(std::lround(voxel_luminance(out + v * ch, m.channels)), 0L, 255L));
    }
  }
  m.stamp[static_cast<std::size_t>(slot)] = m.next_stamp++;
  ++m.pushed;
  m.time_order.resize(static_cast<std::size_t>(m.count));
  for (int t = 0; t < m.count; ++t) m.time_order[static_cast<std::size_t>(t)] = m.raw_slot(m.slot_of(t));
  return {};
}

Extent Board::dims() const {
  return {memory_->nx, memory_->ny, memory_->count};
}
int Board::channels() const {
  return memory_->channels;
}
glm::dvec3 Board::spacing() const {
  return memory_->spacing();
}
glm::dvec3 Board::offset() const {
  return memory_->offset();
}

VolumeView Board::voxels() const {
  const BoardMemory& m = *memory_;
  VolumeView view;
  view.width = m.nx;
  view.height = m.ny;
  view.channels = m.channels;
  view.row_bytes = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.channels);
  view.depth = m.count;
  view.frames = m.time_order.data();
  return view;
}

Result<void> Board::set_classification(const Classification& classification) {
  STFX_TRY(check_lut(classification.lut));
  if (classification.gradient_opacity) {
    for (std::size_t i = 0; i < classification.gradient_table.size(); ++i) {
      const float g = classification.gradient_table[i];
      if (!(g >= 0.0f && g <= 1.0f)) {
        return bad_input("volumepro: the gradient opacity table's entry " + std::to_string(i) + " is " +
                         std::to_string(g) + ", not in [0, 1]");
      }
    }
  }
  BoardMemory& m = *memory_;
  m.classification = classification;
  m.classified = true;
  ++m.class_version;
  return {};
}

Result<void> Board::render_base_plane(const RenderParams& params, BasePlane& base) {
  BoardMemory& m = *memory_;
  if (m.count == 0) return bad_input("volumepro: the board holds no slices yet");
  const ViewTransform& view = params.view;
  if (view.width < 1 || view.height < 1 || view.width > 32768 || view.height > 32768) {
    return bad_input("volumepro: the image must be 1..32768 pixels on each side");
  }
  if (params.mode == RayMode::Composite && !m.classified) {
    return bad_input("volumepro: composite needs a classification (set_classification)");
  }
  if (params.shading.enabled && (params.mode != RayMode::Composite || !m.classification.normals)) {
    return bad_input("volumepro: shading needs composite mode and a classification that keeps normals");
  }
  if (params.cut.enabled &&
      (!(glm::length(params.cut.normal) > 0) || !(params.cut.thickness >= 0) || !(params.cut.falloff >= 0))) {
    return bad_input("volumepro: the cut plane needs a normal, thickness >= 0 and falloff >= 0");
  }
  const int threads = thread_count(params.threads > 0 ? params.threads : config_.threads);
  const int axis = principal_axis(view);
  const int layout = layout_for_axis(axis);
  if (params.mode == RayMode::Composite) {
    update_encoding(m, layout, threads);
  } else {
    update_fields(m, layout, params.per_channel, threads);
  }
  m.stats.principal_axis = axis;
  return shear_warp(m, params, threads, base);
}

void Board::warp(const BasePlane& base, const RenderParams& params, Image& out) const {
  warp_base_plane(base, params, thread_count(params.threads > 0 ? params.threads : config_.threads), out);
}

Result<void> Board::render(const RenderParams& params, Image& out) {
  BasePlane base;
  STFX_TRY(render_base_plane(params, base));
  warp(base, params, out);
  return {};
}

const BoardStats& Board::stats() const {
  return memory_->stats;
}

}  // namespace stfx::volumepro
