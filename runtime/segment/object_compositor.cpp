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

inline std::uint8_t blend(std::uint8_t over, std::uint8_t under, float alpha) {
  return static_cast<std::uint8_t>(std::lround(alpha * over + (1.0F - alpha) * under));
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
  const std::uint64_t scratch = static_cast<std::uint64_t>(pixels) * (2 + volume.channels);
  STFX_TRY(budget.reserve(mask.size() + scratch, "the object effect's masks"));
  ObjectCompositor c;
  c.volume_ = volume;
  c.mask_ = mask;
  c.motion_ = &motion;
  c.options_ = options;
  c.blocked_.resize(mask.size());
  c.alpha_.resize(pixels);
  c.work_.resize(pixels);
  c.source_.resize(pixels * static_cast<std::size_t>(volume.channels));
  const cv::Mat grow = cv::getStructuringElement(cv::MORPH_RECT, {2 * options.margin + 1, 2 * options.margin + 1});
  for (int t = 0; t < volume.depth; ++t) {
    const std::size_t at = pixels * static_cast<std::size_t>(t);
    const cv::Mat object = wrap(volume.height, volume.width, CV_8U, const_cast<std::uint8_t*>(mask.data() + at));
    cv::Mat blocked = wrap(volume.height, volume.width, CV_8U, c.blocked_.data() + at);
    cv::compare(object, 128, blocked, cv::CMP_GE);
    cv::dilate(blocked, blocked, grow);
  }
  c.plate_ = std::make_unique<PlateSampler>(volume, c.blocked_, motion, options.plate_samples);
  return c;
}

void ObjectCompositor::compose(const ObjectEffect& effect, const ObjectSpan& span, int k, std::uint8_t* out) {
  if (frame_unchanged(effect, span, k)) {
    cv::Mat rows = wrap(volume_.height, volume_.width, CV_8UC(volume_.channels), out);
    frame_rows(volume_, k, rows);
    return;
  }
  background(k, out);
  std::array<ObjectLayer, kMaxObjectLayers> layers{};
  const int count = object_layers(effect, span, k, layers);
  for (int i = 0; i < count; ++i)
    paste(layers[static_cast<std::size_t>(i)].source, k, layers[static_cast<std::size_t>(i)].opacity, out);
}

void ObjectCompositor::background(int k, std::uint8_t* out) {
  const int w = volume_.width;
  const int h = volume_.height;
  cv::Mat rows = wrap(h, w, CV_8UC(volume_.channels), out);
  frame_rows(volume_, k, rows);
  // The plate's cover: the mask grown by feather + 1, then faded over
  // 2 * feather + 1 pixels.
  const int f = options_.feather;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const cv::Mat object =
      wrap(h, w, CV_8U, const_cast<std::uint8_t*>(mask_.data() + pixels * static_cast<std::size_t>(k)));
  cv::Mat grown = wrap(h, w, CV_8U, work_.data());
  cv::compare(object, 128, grown, cv::CMP_GE);
  cv::dilate(grown, grown, cv::getStructuringElement(cv::MORPH_RECT, {2 * f + 3, 2 * f + 3}));
  cv::Mat cover = wrap(h, w, CV_8U, alpha_.data());
  cv::boxFilter(grown, cover, CV_8U, {2 * f + 1, 2 * f + 1});
  fill_plate(k, out);
}

void ObjectCompositor::fill_plate(int k, std::uint8_t* out) {
  const int w = volume_.width;
  const int channels = volume_.channels;
  plate_->begin_frame(k);
  std::size_t never_free = 0;
#pragma omp parallel for schedule(dynamic, 8) num_threads(std::max(1, options_.threads)) reduction(+ : never_free)
  for (int y = 0; y < volume_.height; ++y) {
    std::array<std::uint8_t, PlateSampler::kMostChannels> value{};
    for (int x = 0; x < w; ++x) {
      const std::uint8_t cover = alpha_[static_cast<std::size_t>(y) * w + x];
      if (cover == 0) continue;
      if (!plate_->sample(x, y, value.data())) {
        ++never_free;
        continue;
      }
      std::uint8_t* pixel = out + (static_cast<std::size_t>(y) * w + x) * channels;
      const float alpha = cover / 255.0F;
      for (int c = 0; c < channels; ++c) pixel[c] = blend(value[c], pixel[c], alpha);
    }
  }
  stats_.never_free += never_free;
}

void ObjectCompositor::paint(const std::uint8_t* image, const std::uint8_t* alpha, float opacity,
                             std::uint8_t* out) const {
  const std::size_t pixels = static_cast<std::size_t>(volume_.width) * volume_.height;
  const int channels = volume_.channels;
  for (std::size_t p = 0; p < pixels; ++p) {
    if (alpha[p] == 0) continue;
    const float a = alpha[p] / 255.0F * opacity;
    for (int c = 0; c < channels; ++c) {
      out[p * channels + c] = blend(image[p * channels + c], out[p * channels + c], a);
    }
  }
}

void ObjectCompositor::paste(int source, int k, float opacity, std::uint8_t* out) {
  const int w = volume_.width;
  const int h = volume_.height;
  const int channels = volume_.channels;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  // The copy's alpha: the mask shrunk by feather, then faded over
  // 2 * feather + 1 pixels (opaque from feather + 1 inside the edge, 0 outside).
  const int f = options_.feather;
  const cv::Mat object =
      wrap(h, w, CV_8U, const_cast<std::uint8_t*>(mask_.data() + pixels * static_cast<std::size_t>(source)));
  cv::Mat shrunk = wrap(h, w, CV_8U, work_.data());
  cv::compare(object, 128, shrunk, cv::CMP_GE);
  if (f > 0) cv::erode(shrunk, shrunk, cv::getStructuringElement(cv::MORPH_RECT, {2 * f + 1, 2 * f + 1}));
  cv::Mat alpha = wrap(h, w, CV_8U, alpha_.data());
  cv::boxFilter(shrunk, alpha, CV_8U, {2 * f + 1, 2 * f + 1});
  cv::Mat image = wrap(h, w, CV_8UC(channels), source_.data());
  frame_rows(volume_, source, image);
  const Homography to_source = motion_->between(k, source);
  if (const auto shift = whole_pixel_shift(to_source, w, h)) {
    // A fixed camera (no shift), or a pan by whole pixels: no resampling.
    const int x_first = std::max(0, -shift->dx);
    const int x_end = std::min(w, w - shift->dx);
#pragma omp parallel for schedule(static) num_threads(std::max(1, options_.threads))
    for (int y = std::max(0, -shift->dy); y < std::min(h, h - shift->dy); ++y) {
      const std::size_t from = static_cast<std::size_t>(y + shift->dy) * w + shift->dx;
      const std::size_t to = static_cast<std::size_t>(y) * w;
      for (int x = x_first; x < x_end; ++x) {
        const std::uint8_t a = alpha_[from + x];
        if (a == 0) continue;
        const float weight = a / 255.0F * opacity;
        for (int c = 0; c < channels; ++c) {
          out[(to + x) * channels + c] =
              blend(source_[(from + x) * channels + c], out[(to + x) * channels + c], weight);
        }
      }
    }
    return;
  }
  // Where each output pixel was in frame `source`, sampled linearly.
  const cv::Rect box = cv::boundingRect(alpha);
  if (box.empty()) return;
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
#pragma omp parallel for schedule(static) num_threads(std::max(1, options_.threads))
  for (int y = y_first; y <= y_last; ++y) {
    for (int x = x_first; x <= x_last; ++x) {
      const auto [qx, qy] = map_point(to_source, x, y);
      if (!(qx >= 0 && qy >= 0 && qx <= w - 1 && qy <= h - 1)) continue;
      const int x0 = std::min(static_cast<int>(qx), std::max(0, w - 2));
      const int y0 = std::min(static_cast<int>(qy), std::max(0, h - 2));
      const int x1 = std::min(x0 + 1, w - 1);
      const int y1 = std::min(y0 + 1, h - 1);
      const double fx = qx - x0;
      const double fy = qy - y0;
      const auto at = [&](int px, int py) { return static_cast<std::size_t>(py) * w + px; };
      const auto lerp = [&](double a, double b, double c, double d) {
        const double top = a + (b - a) * fx;
        return top + (c + (d - c) * fx - top) * fy;
      };
      const double a = lerp(alpha_[at(x0, y0)], alpha_[at(x1, y0)], alpha_[at(x0, y1)], alpha_[at(x1, y1)]);
      if (a <= 0) continue;
      std::uint8_t* pixel = out + at(x, y) * channels;
      const float weight = static_cast<float>(a / 255.0) * opacity;
      for (int c = 0; c < channels; ++c) {
        const auto s = [&](int px, int py) { return static_cast<double>(source_[at(px, py) * channels + c]); };
        const double value = lerp(s(x0, y0), s(x1, y0), s(x0, y1), s(x1, y1));
        pixel[c] = blend(static_cast<std::uint8_t>(std::lround(value)), pixel[c], weight);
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
