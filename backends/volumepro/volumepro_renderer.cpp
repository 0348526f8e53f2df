#include "volumepro/volumepro_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "live/delay_sampler.h"
#include "live/live_volume.h"
#include "sampling/resampler.h"
#include "sampling/surface_resampler.h"
#include "view/view.h"

namespace stfx {

namespace volumepro {

Classification classification_for(const ViewSettings& s, int channels, int lut_bits) {
  Classification c;
  const int entries = lut_bits == 12 ? 4096 : 256;
  const double scale = lut_bits == 12 ? 1.0 / 16 : 1.0;
  const ThresholdWindow window = threshold_window(s);
  const TransferFunction& tf = s.transfer;
  c.lut.opacity.resize(static_cast<std::size_t>(entries));
  c.lut.colour.resize(static_cast<std::size_t>(entries));
  for (int e = 0; e < entries; ++e) {
    const double l = e * scale;  // the luminance of the entry
    double opacity = 0;
    if (s.mode == ViewMode::Iso) {
      opacity = l >= s.iso ? 1 : 0;
    } else if (l >= tf.opacity_low) {
      opacity = l >= tf.opacity_high ? tf.opacity_max
                                     : tf.opacity_max * (l - tf.opacity_low) / (tf.opacity_high - tf.opacity_low);
    }
    if (!window.contains(l)) opacity = 0;
    c.lut.opacity[static_cast<std::size_t>(e)] = static_cast<float>(opacity);
    for (std::size_t k = 0; k < 3; ++k) {
      const double colour = s.mode == ViewMode::Iso
                                ? 255.0
                                : tf.color_low[k] + (tf.color_high[k] - tf.color_low[k]) * std::min(l, 255.0) / 255.0;
      c.lut.colour[static_cast<std::size_t>(e)][k] =
          static_cast<std::uint8_t>(std::clamp(std::lround(colour), 0L, 255L));
    }
  }
  c.voxel_colour = s.color && channels >= 3;
  c.normals = s.mode == ViewMode::Iso;
  return c;
}

}  // namespace volumepro

namespace {

using volumepro::Board;
using volumepro::BoardConfig;
using volumepro::Classification;
using volumepro::RayMode;
using volumepro::RenderParams;

bool same(const Classification& a, const Classification& b) {
  return a.lut.opacity == b.lut.opacity && a.lut.colour == b.lut.colour && a.voxel_colour == b.voxel_colour &&
         a.gradient_opacity == b.gradient_opacity && a.gradient_table == b.gradient_table && a.normals == b.normals;
}

class VolumeProRenderer final : public Renderer {
 public:
  explicit VolumeProRenderer(const BoardConfig& config) : board_(config) {}

  [[nodiscard]] const char* name() const override { return "volumepro"; }

  Result<void> allocate(const PlaneLayout& layout, int capacity) override {
    if (capacity < 1) return bad_input("volumepro renderer: capacity must be at least 1");
    STFX_TRY(board_.allocate(layout, capacity));
    layout_ = layout;
    capacity_ = capacity;
    pushed_ = 0;
    ages_.assign(static_cast<std::size_t>(capacity), nullptr);
    in_order_.assign(static_cast<std::size_t>(capacity), nullptr);
    return {};
  }

  Result<void> push(const std::uint8_t* pixels) override {
    if (capacity_ == 0) return internal_error("volumepro renderer: push before allocate");
    STFX_TRY(board_.update_slice(pixels));
    ++pushed_;
    return {};
  }

  [[nodiscard]] int depth() const override { return static_cast<int>(std::min<long long>(pushed_, capacity_)); }
  [[nodiscard]] int capacity() const override { return capacity_; }

  // The plane in board voxels (the identity unless downsampled), sampled by
  // the CPU resampler from the resident voxels.
  Result<void> resample(const Plane& plane, const SampleSettings& settings, Image& out) override {
    if (out.layout.channels != layout_.channels) {
      return internal_error("volumepro renderer: output channels differ from the volume's");
    }
    if (pushed_ == 0) return internal_error("volumepro renderer: resample before the first push");
    const glm::dvec3 s = board_.spacing();
    const glm::dvec3 o = board_.offset();
    Plane mapped = plane;
    mapped.origin = (plane.origin - o) / s;
    mapped.u = plane.u / s;
    mapped.v = plane.v / s;
    VolumeView voxels = board_.voxels();
    if (s.z == 1.0 && o.z == 0.0) {
      // Frames kept whole along t: the ring's extent with the rolling
      // buffer's clamping while it fills, as every renderer samples it.
      fill_ring_tables(voxels, ages_, in_order_);
      voxels.depth = capacity_;
      voxels.frames = in_order_.data();
    }
    stfx::resample(voxels, mapped, out, settings);
    return {};
  }

  // Surface points, as planes: mapped into board voxels (into a grid kept
  // for the next call) and sampled by the CPU from the resident voxels.
  Result<void> resample_points(const SurfaceGrid& points, const SampleSettings& settings, Image& out) override {
    if (out.layout.channels != layout_.channels) {
      return internal_error("volumepro renderer: output channels differ from the volume's");
    }
    if (pushed_ == 0) return internal_error("volumepro renderer: resample_points before the first push");
    const glm::dvec3 s = board_.spacing();
    const glm::dvec3 o = board_.offset();
    VolumeView voxels = board_.voxels();
    if (s.z == 1.0 && o.z == 0.0) {
      fill_ring_tables(voxels, ages_, in_order_);
      voxels.depth = capacity_;
      voxels.frames = in_order_.data();
    }
    if (s == glm::dvec3(1.0) && o == glm::dvec3(0.0)) return stfx::resample_points(voxels, points, out, settings);
    if (mapped_.width != points.width || mapped_.height != points.height) {
      mapped_.allocate(points.width, points.height);
    }
    for (std::size_t k = 0; k < points.x.size(); ++k) {
      if (points.x[k] == kNoPoint) {
        mapped_.x[k] = kNoPoint;
        continue;
      }
      const glm::dvec3 p = (glm::dvec3(points.x[k], points.y[k], points.t[k]) / kGridOne - o) / s;
      mapped_.x[k] = static_cast<std::int32_t>(std::llround(p.x * kGridOne));
      mapped_.y[k] = static_cast<std::int32_t>(std::llround(p.y * kGridOne));
      mapped_.t[k] = static_cast<std::int32_t>(std::llround(p.z * kGridOne));
    }
    return stfx::resample_points(voxels, mapped_, out, settings);
  }

  // Per-pixel delays are no board feature: the renderer samples them from
  // the resident voxels with the shared delay loop (live/delay_sampler.h),
  // as the software renderer does, so both give the same bytes. A board that
  // holds the volume downsampled has no full-resolution frames to give.
  Result<void> sample_delays(const DelayRequest& request, Image& out) override {
    if (layout_.channels != 3 || out.layout.channels != 3) {
      return bad_input("volumepro renderer: time maps sample RGB volumes");
    }
    if (pushed_ == 0) return internal_error("volumepro renderer: sample_delays before the first push");
    if (request.map == nullptr) return bad_input("volumepro renderer: sample_delays without a delay map");
    const VolumeView voxels = board_.voxels();
    const std::size_t packed = static_cast<std::size_t>(out.layout.width) * 3;
    if (voxels.width != out.layout.width || voxels.height != out.layout.height || !voxels.rows() ||
        voxels.row_bytes != packed) {
      return bad_input("volumepro renderer: the board holds " + std::to_string(voxels.width) + "x" +
                       std::to_string(voxels.height) + " frames for a " + std::to_string(out.layout.width) + "x" +
                       std::to_string(out.layout.height) +
                       " time map (downsampled to fit its memory); time maps need them at full size");
    }
    fill_ring_tables(voxels, ages_, in_order_);
    sample_mapped_frame(
        {ages_.data(), static_cast<int>(ages_.size()) - 1, out.layout.width, out.layout.height, request.shutter},
        request.map, request.scale, request.offset, request.threads, out.pixels.data());
    return {};
  }

  Result<void> render_view(const ViewSettings& settings, Image& out) override {
    STFX_TRY(check_view_settings(settings));
    if (pushed_ == 0) return bad_input("volumepro renderer: a volume view needs at least one frame");
    const int w = layout_.width;
    const int h = layout_.height;
    const int d = depth();
    const int width = settings.width > 0 ? settings.width : w;
    const int height = settings.height > 0 ? settings.height : h;
    const ViewGeometry g = view_geometry(settings.camera, w, h, d, width, height);

    RenderParams params;
    params.mode = settings.mode == ViewMode::Mip     ? RayMode::Mip
                  : settings.mode == ViewMode::MinIp ? RayMode::MinIp
                                                     : RayMode::Composite;
    if (params.mode == RayMode::Composite) {
      const Classification wanted = volumepro::classification_for(settings, layout_.channels, board_.config().lut_bits);
      if (!classified_ || !same(wanted, classification_)) {
        STFX_TRY(board_.set_classification(wanted));
        classification_ = wanted;
        classified_ = true;
      }
      params.shading.enabled = settings.mode == ViewMode::Iso;
    } else {
      const ThresholdWindow window = threshold_window(settings);
      params.window_low = window.low;
      params.window_high = window.high;
      params.per_channel = settings.color && layout_.channels >= 3;
    }
    // The view in board voxels: world = spacing * voxel + offset.
    const glm::dvec3 s = board_.spacing();
    const glm::dvec3 o = board_.offset();
    params.view.width = width;
    params.view.height = height;
    params.view.origin = (g.screen_point(0, 0) - o) / s;
    params.view.right = g.spacing * g.right / s;
    params.view.down = g.spacing * g.down / s;
    params.view.forward = g.forward / s;
    params.view.perspective = g.perspective;
    params.view.eye = (g.eye - o) / s;
    params.background = settings.background;
    params.threads = settings.threads;
    STFX_TRY(board_.render(params, out));
    draw_view_segments(g, view_segments(settings, w, h, d), out);
    return {};
  }

 private:
  Board board_;
  PlaneLayout layout_;
  int capacity_ = 0;
  long long pushed_ = 0;
  std::vector<const std::uint8_t*> ages_;      // age-ordered resident frames, clamped to those held
  std::vector<const std::uint8_t*> in_order_;  // the same in time order over the capacity
  SurfaceGrid mapped_;                         // resample_points' points in board voxels (a downsampled board)
  Classification classification_;
  bool classified_ = false;
};

}  // namespace

std::unique_ptr<Renderer> make_volumepro_renderer(const volumepro::BoardConfig& config) {
  return std::make_unique<VolumeProRenderer>(config);
}

Result<std::unique_ptr<Renderer>> open_volumepro_renderer(std::string_view options) {
  auto config = volumepro::parse_board_options(options);
  if (!config) return config.error();
  return make_volumepro_renderer(*config);
}

}  // namespace stfx
