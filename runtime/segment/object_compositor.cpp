#include "segment/object_compositor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "segment/frame_mats.h"

namespace stfx {
namespace {

constexpr int kMostPlateSamples = PlateSampler::kMostSamples;
constexpr int kMostChannels = PlateSampler::kMostChannels;

cv::Mat wrap(int height, int width, int type, std::uint8_t* data) {
  return {height, width, type, data};
}

// Frame t of `mask` (width x height frames) over `roi`, 255 where >= 128,
// into `scratch` (roi's size).
cv::Mat binary_in(std::span<const std::uint8_t> mask, int width, int height, int t, const cv::Rect& roi,
                  std::uint8_t* scratch) {
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  const cv::Mat frame =
      wrap(height, width, CV_8U, const_cast<std::uint8_t*>(mask.data() + pixels * static_cast<std::size_t>(t)));
  cv::Mat out = wrap(roi.height, roi.width, CV_8U, scratch);
  cv::compare(frame(roi), 128, out, cv::CMP_GE);
  return out;
}

// Rounded half up (the sum is never negative): no libm call per channel.
inline std::uint8_t blend(std::uint8_t over, std::uint8_t under, float alpha) {
  const float value = alpha * over + (1.0F - alpha) * under;
  return static_cast<std::uint8_t>(value + 0.5F);  // NOLINT(bugprone-incorrect-roundings): never negative
}

}  // namespace

Result<ObjectCompositor> ObjectCompositor::create(const VolumeView& volume, std::span<const std::uint8_t> mask,
                                                  const CameraMotion& motion, const CompositorOptions& options,
                                                  MemoryBudget& budget) {
  const std::size_t pixels = static_cast<std::size_t>(volume.width) * volume.height;
  if (mask.size() != pixels * static_cast<std::size_t>(volume.depth)) {
    return bad_input("the object mask is " + std::to_string(mask.size()) + " bytes, the clip's frames need " +
                     std::to_string(pixels * static_cast<std::size_t>(volume.depth)));
  }
  if (!motion.fixed() && motion.to_reference.size() != static_cast<std::size_t>(volume.depth)) {
    return bad_input("the camera motion does not cover the clip's frames");
  }
  if (volume.channels > kMostChannels) return bad_input("object effects take 1 to 4 channels");
  if (options.feather < 0 || options.feather > 16) return bad_input("the feather must be 0..16 pixels");
  if (options.margin < 0 || options.margin > 16) return bad_input("the plate's margin must be 0..16 pixels");
  if (options.plate_samples < 1 || options.plate_samples > kMostPlateSamples) {
    return bad_input("the plate takes 1.." + std::to_string(kMostPlateSamples) + " samples");
  }
  // Per pixel of a frame, at most: the cover, work and opaque masks (3), the
  // cached alphas (kMaxObjectLayers + 1), the plate's points, values and
  // flags (8 + channels + 1), its sampler's scratch per point and blocked
  // runs; the blocked mask itself is the mask's size.
  const std::uint64_t per_pixel = 3 + (kMaxObjectLayers + 1) + (8 + volume.channels + 1);
  const std::uint64_t scratch = static_cast<std::uint64_t>(pixels) *
                                    (per_pixel + PlateSampler::points_bytes(options.plate_samples, volume.channels)) +
                                PlateSampler::runs_bytes(volume, !motion.fixed());
  STFX_TRY(budget.reserve(mask.size() + scratch, "the object effect's masks"));
  ObjectCompositor c;
  c.volume_ = volume;
  c.mask_ = mask;
  c.motion_ = &motion;
  c.options_ = options;
  c.blocked_.resize(mask.size());
  c.boxes_.resize(static_cast<std::size_t>(volume.depth));
  c.cover_.resize(pixels);
  c.work_.resize(pixels);
  c.opaque_.assign(pixels, 0);
  const cv::Mat grow = cv::getStructuringElement(cv::MORPH_RECT, {2 * options.margin + 1, 2 * options.margin + 1});
  for (int t = 0; t < volume.depth; ++t) {
    const std::size_t at = pixels * static_cast<std::size_t>(t);
    const cv::Mat object = wrap(volume.height, volume.width, CV_8U, const_cast<std::uint8_t*>(mask.data() + at));
    cv::Mat blocked = wrap(volume.height, volume.width, CV_8U, c.blocked_.data() + at);
    cv::compare(object, 128, blocked, cv::CMP_GE);
    const cv::Rect box = cv::boundingRect(blocked);
    c.boxes_[static_cast<std::size_t>(t)] = {box.x, box.y, box.width, box.height};
    if (!box.empty()) cv::dilate(blocked, blocked, grow);
  }
  c.plate_ = std::make_unique<PlateSampler>(volume, c.blocked_, motion, options.plate_samples);
  return c;
}

ObjectCompositor::Box ObjectCompositor::grown(const Box& box, int by) const {
  if (box.empty()) return {};
  const int x0 = std::max(0, box.x - by);
  const int y0 = std::max(0, box.y - by);
  const int x1 = std::min(volume_.width, box.x + box.width + by);
  const int y1 = std::min(volume_.height, box.y + box.height + by);
  return {x0, y0, x1 - x0, y1 - y0};
}

void ObjectCompositor::compose(const ObjectEffect& effect, const ObjectSpan& span, int k, std::uint8_t* out) {
  if (frame_unchanged(effect, span, k)) {
    cv::Mat rows = wrap(volume_.height, volume_.width, CV_8UC(volume_.channels), out);
    frame_rows(volume_, k, rows);
    return;
  }
  std::array<ObjectLayer, kMaxObjectLayers> layers{};
  const int count = object_layers(effect, span, k, layers);
  // Where the last copy lands opaque, every value under it is replaced:
  // neither the plate nor the copies before it need be made there.
  const ObjectLayer* top = count > 0 ? &layers[static_cast<std::size_t>(count - 1)] : nullptr;
  const bool covers = top != nullptr && top->opacity == 1.0F;
  if (covers) mark_opaque(top->source, k);
  fill_plate(k, covers, out);
  for (int i = 0; i < count; ++i) {
    const ObjectLayer& layer = layers[static_cast<std::size_t>(i)];
    paste(layer.source, k, layer.opacity, covers && i + 1 < count, out);
  }
  if (covers) clear_opaque();
}

void ObjectCompositor::background(int k, std::uint8_t* out) {
  fill_plate(k, false, out);
}

void ObjectCompositor::fill_plate(int k, bool skip_opaque, std::uint8_t* out) {
  const int w = volume_.width;
  const int h = volume_.height;
  const int channels = volume_.channels;
  cv::Mat rows = wrap(h, w, CV_8UC(channels), out);
  frame_rows(volume_, k, rows);
  const int f = options_.feather;
  // The plate's cover: the mask grown by feather + 1, then faded over
  // 2 * feather + 1 pixels; all within the object's box grown by 2f + 3.
  const Box box = grown(boxes_[static_cast<std::size_t>(k)], 2 * f + 3);
  if (box.empty()) return;
  cv::Mat grown_mask = binary_in(mask_, w, h, k, {box.x, box.y, box.width, box.height}, work_.data());
  cv::dilate(grown_mask, grown_mask, cv::getStructuringElement(cv::MORPH_RECT, {2 * f + 3, 2 * f + 3}));
  cv::Mat cover = wrap(box.height, box.width, CV_8U, cover_.data());
  cv::boxFilter(grown_mask, cover, CV_8U, {2 * f + 1, 2 * f + 1});
  points_.clear();
  for (int y = 0; y < box.height; ++y) {
    const std::uint8_t* c = cover.ptr<std::uint8_t>(y);
    const std::uint8_t* opaque = opaque_.data() + static_cast<std::size_t>(box.y + y) * w + box.x;
    for (int x = 0; x < box.width; ++x) {
      if (c[x] != 0 && !(skip_opaque && opaque[x] != 0)) points_.push_back({box.x + x, box.y + y});
    }
  }
  values_.resize(points_.size() * static_cast<std::size_t>(channels));
  found_.resize(points_.size());
  plate_->begin_frame(k);
  stats_.never_free += plate_->sample_points(points_, values_.data(), found_.data(), options_.threads);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (found_[i] == 0) continue;
    const auto [x, y] = points_[i];
    const float alpha = cover.at<std::uint8_t>(y - box.y, x - box.x) / 255.0F;
    std::uint8_t* pixel = out + (static_cast<std::size_t>(y) * w + x) * channels;
    for (int c = 0; c < channels; ++c) pixel[c] = blend(values_[i * channels + c], pixel[c], alpha);
  }
}

void ObjectCompositor::paint(const std::uint8_t* image, const std::uint8_t* alpha, std::uint8_t* out) const {
  const std::size_t pixels = static_cast<std::size_t>(volume_.width) * volume_.height;
  const int channels = volume_.channels;
#pragma omp parallel for schedule(static) num_threads(std::max(1, options_.threads))
  for (std::size_t p = 0; p < pixels; ++p) {
    if (alpha[p] == 0) continue;
    const float a = alpha[p] / 255.0F;
    for (int c = 0; c < channels; ++c) out[p * channels + c] = blend(image[p * channels + c], out[p * channels + c], a);
  }
}

const ObjectCompositor::CachedAlpha& ObjectCompositor::alpha_of(int source) {
  ++uses_;
  CachedAlpha* entry = &cache_[0];
  for (CachedAlpha& cached : cache_) {
    if (cached.source == source) {
      cached.used = uses_;
      return cached;
    }
    if (cached.used < entry->used) entry = &cached;  // the least recently used
  }
  // The mask shrunk by feather, then faded over 2 * feather + 1 pixels
  // (opaque from feather + 1 inside the edge, 0 outside), in its box grown
  // by feather + 1 (at the frame's edge the box stops, as the frame does).
  const int f = options_.feather;
  const int w = volume_.width;
  const int h = volume_.height;
  entry->source = source;
  entry->used = uses_;
  entry->box = grown(boxes_[static_cast<std::size_t>(source)], f + 1);
  if (entry->box.empty()) return *entry;
  const Box& box = entry->box;
  cv::Mat shrunk = binary_in(mask_, w, h, source, {box.x, box.y, box.width, box.height}, work_.data());
  if (f > 0) cv::erode(shrunk, shrunk, cv::getStructuringElement(cv::MORPH_RECT, {2 * f + 1, 2 * f + 1}));
  entry->alpha.resize(static_cast<std::size_t>(box.width) * box.height);
  cv::Mat alpha = wrap(box.height, box.width, CV_8U, entry->alpha.data());
  cv::boxFilter(shrunk, alpha, CV_8U, {2 * f + 1, 2 * f + 1});
  return *entry;
}

void ObjectCompositor::mark_opaque(int source, int k) {
  walk(source, k, 1.0F, Walk::Mark, nullptr);
}

void ObjectCompositor::clear_opaque() {
  const Box& box = opaque_box_;
  for (int y = box.y; y < box.y + box.height; ++y) {
    std::fill_n(opaque_.begin() + static_cast<std::ptrdiff_t>(y) * volume_.width + box.x, box.width, std::uint8_t{0});
  }
  opaque_box_ = {};
}

void ObjectCompositor::paste(int source, int k, float opacity, bool skip_opaque, std::uint8_t* out) {
  walk(source, k, opacity, skip_opaque ? Walk::PaintUncovered : Walk::Paint, out);
}

void ObjectCompositor::walk(int source, int k, float opacity, Walk mode, std::uint8_t* out) {
  const int w = volume_.width;
  const int h = volume_.height;
  const int channels = volume_.channels;
  const CachedAlpha& cached = alpha_of(source);
  const Box& box = cached.box;
  if (box.empty()) return;
  const std::uint8_t* alpha = cached.alpha.data();
  const std::uint8_t* frame = volume_.frames[source];
  const Homography to_source = motion_->between(k, source);
  if (const auto shift = whole_pixel_shift(to_source, w, h)) {
    // A fixed camera (no shift), or a pan by whole pixels: no resampling.
    // Output (x, y) reads the source at (x + dx, y + dy).
    const int x_first = std::max(0, box.x - shift->dx);
    const int x_end = std::min(w, box.x + box.width - shift->dx);
    const int y_first = std::max(0, box.y - shift->dy);
    const int y_end = std::min(h, box.y + box.height - shift->dy);
    if (mode == Walk::Mark) opaque_box_ = {x_first, y_first, x_end - x_first, y_end - y_first};
#pragma omp parallel for schedule(static) num_threads(std::max(1, options_.threads))
    for (int y = y_first; y < y_end; ++y) {
      const int sy = y + shift->dy;
      const std::uint8_t* alpha_row = alpha + static_cast<std::size_t>(sy - box.y) * box.width - box.x;
      std::uint8_t* opaque_row = opaque_.data() + static_cast<std::size_t>(y) * w;
      for (int x = x_first; x < x_end; ++x) {
        if (mode == Walk::PaintUncovered && opaque_row[x] != 0) continue;
        const int sx = x + shift->dx;
        const std::uint8_t a = alpha_row[sx];
        if (a == 0) continue;
        const float weight = a / 255.0F * opacity;
        if (mode == Walk::Mark) {
          opaque_row[x] = weight == 1.0F ? 1 : 0;
          continue;
        }
        const std::uint8_t* voxel = frame + volume_.voxel_offset(sx, sy);
        std::uint8_t* pixel = out + (static_cast<std::size_t>(y) * w + x) * channels;
        for (int c = 0; c < channels; ++c) pixel[c] = blend(voxel[c], pixel[c], weight);
      }
    }
    return;
  }
  // Where each output pixel was in frame `source`, sampled linearly.
  const Homography to_k = motion_->between(source, k);
  double lo_x = w;
  double lo_y = h;
  double hi_x = -1;
  double hi_y = -1;
  for (const auto& [cx, cy] : {std::pair{box.x, box.y},
                               {box.x + box.width, box.y},
                               {box.x, box.y + box.height},
                               {box.x + box.width, box.y + box.height}}) {
    const MappedPoint m = map_point(to_k, cx, cy);
    lo_x = std::min(lo_x, m.x);
    lo_y = std::min(lo_y, m.y);
    hi_x = std::max(hi_x, m.x);
    hi_y = std::max(hi_y, m.y);
  }
  const int x_first = std::max(0, static_cast<int>(std::floor(lo_x)) - 1);
  const int y_first = std::max(0, static_cast<int>(std::floor(lo_y)) - 1);
  const int x_last = std::min(w - 1, static_cast<int>(std::ceil(hi_x)) + 1);
  const int y_last = std::min(h - 1, static_cast<int>(std::ceil(hi_y)) + 1);
  // The cached alpha, 0 outside its box.
  const auto alpha_at = [&](int px, int py) -> double {
    if (px < box.x || py < box.y || px >= box.x + box.width || py >= box.y + box.height) return 0;
    return alpha[static_cast<std::size_t>(py - box.y) * box.width + (px - box.x)];
  };
  const Homography& m = to_source;
  if (mode == Walk::Mark) opaque_box_ = {x_first, y_first, x_last + 1 - x_first, y_last + 1 - y_first};
#pragma omp parallel for schedule(static) num_threads(std::max(1, options_.threads))
  for (int y = y_first; y <= y_last; ++y) {
    std::uint8_t* opaque_row = opaque_.data() + static_cast<std::size_t>(y) * w;
    // Along a row the homography's numerators and denominator grow by a
    // constant per pixel: one division a pixel, no products.
    double num_x = m[0] * x_first + m[1] * y + m[2];
    double num_y = m[3] * x_first + m[4] * y + m[5];
    double den = m[6] * x_first + m[7] * y + m[8];
    for (int x = x_first; x <= x_last; ++x, num_x += m[0], num_y += m[3], den += m[6]) {
      if (mode == Walk::PaintUncovered && opaque_row[x] != 0) continue;
      const double qx = num_x / den;
      const double qy = num_y / den;
      if (!(qx >= 0 && qy >= 0 && qx <= w - 1 && qy <= h - 1)) continue;
      const auto [x0, y0, x1, y1, fx_wide, fy_wide] = linear_taps(qx, qy, w, h);
      // Weights in float: 8-bit values blended, the double's digits buy nothing.
      const auto fx = static_cast<float>(fx_wide);
      const auto fy = static_cast<float>(fy_wide);
      const auto lerp = [&](float a, float b, float c, float d) {
        const float top = a + (b - a) * fx;
        return top + (c + (d - c) * fx - top) * fy;
      };
      // The four alpha taps: straight from the cache when all lie in its box.
      float a = 0;
      if (x0 >= box.x && y0 >= box.y && x1 < box.x + box.width && y1 < box.y + box.height) {
        const std::uint8_t* top = alpha + static_cast<std::size_t>(y0 - box.y) * box.width + (x0 - box.x);
        const std::uint8_t* bottom = top + static_cast<std::ptrdiff_t>(y1 - y0) * box.width;
        if ((top[0] | top[x1 - x0] | bottom[0] | bottom[x1 - x0]) == 0) continue;
        a = lerp(top[0], top[x1 - x0], bottom[0], bottom[x1 - x0]);
      } else {
        a = static_cast<float>(lerp(static_cast<float>(alpha_at(x0, y0)), static_cast<float>(alpha_at(x1, y0)),
                                    static_cast<float>(alpha_at(x0, y1)), static_cast<float>(alpha_at(x1, y1))));
      }
      if (a <= 0) continue;
      const float weight = a / 255.0F * opacity;
      if (mode == Walk::Mark) {
        opaque_row[x] = weight == 1.0F ? 1 : 0;
        continue;
      }
      std::uint8_t* pixel = out + (static_cast<std::size_t>(y) * w + x) * channels;
      const std::uint8_t* v00 = frame + volume_.voxel_offset(x0, y0);
      const std::uint8_t* v10 = frame + volume_.voxel_offset(x1, y0);
      const std::uint8_t* v01 = frame + volume_.voxel_offset(x0, y1);
      const std::uint8_t* v11 = frame + volume_.voxel_offset(x1, y1);
      for (int c = 0; c < channels; ++c) {
        const float value = lerp(v00[c], v10[c], v01[c], v11[c]);
        const auto rounded = static_cast<std::uint8_t>(value + 0.5F);  // NOLINT(bugprone-incorrect-roundings)
        pixel[c] = blend(rounded, pixel[c], weight);
      }
    }
  }
}
std::vector<std::uint8_t> resize_mask(std::span<const std::uint8_t> mask, int width, int height, int depth,
                                      int plane_width, int plane_height) {
  const std::size_t in_pixels = static_cast<std::size_t>(width) * height;
  const std::size_t out_pixels = static_cast<std::size_t>(plane_width) * plane_height;
  std::vector<std::uint8_t> out(out_pixels * static_cast<std::size_t>(depth));
  for (int t = 0; t < depth; ++t) {
    const cv::Mat from = wrap(height, width, CV_8U, const_cast<std::uint8_t*>(mask.data() + in_pixels * t));
    cv::Mat to = wrap(plane_height, plane_width, CV_8U, out.data() + out_pixels * t);
    cv::resize(from, to, to.size(), 0, 0, cv::INTER_AREA);
  }
  return out;
}

}  // namespace stfx
