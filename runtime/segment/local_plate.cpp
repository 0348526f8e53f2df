#include "segment/local_plate.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace stfx {
namespace {

// The ((n - 1) / 2)-th smallest of v's first n (n >= 1).
std::uint8_t lower_median(std::array<std::uint8_t, PlateSampler::kMostSamples>& v, int n) {
  if (n <= 2) return std::min(v[0], v[n - 1]);
  if (n == 3) return std::max(std::min(v[0], v[1]), std::min(std::max(v[0], v[1]), v[2]));
  std::nth_element(v.begin(), v.begin() + (n - 1) / 2, v.begin() + n);
  return v[static_cast<std::size_t>((n - 1) / 2)];
}

// The lower median per channel of `count` samples stored one after another
// (channels bytes each) into `value`.
void median_of(const std::uint8_t* samples, int count, int channels, std::uint8_t* value) {
  for (int c = 0; c < channels; ++c) {
    std::array<std::uint8_t, PlateSampler::kMostSamples> v{};
    for (int k = 0; k < count; ++k) v[static_cast<std::size_t>(k)] = samples[k * channels + c];
    value[c] = lower_median(v, count);
  }
}

// map_point with one division: the plate maps every sample (a few ulps
// apart from map_point's, far below a pixel's 1/256).
inline MappedPoint map_quickly(const Homography& h, double x, double y) {
  const double inverse = 1.0 / (h[6] * x + h[7] * y + h[8]);
  return {(h[0] * x + h[1] * y + h[2]) * inverse, (h[3] * x + h[4] * y + h[5]) * inverse};
}

}  // namespace

PlateSampler::PlateSampler(const VolumeView& volume, std::span<const std::uint8_t> blocked, const CameraMotion& motion,
                           int samples, int stride)
    : volume_(volume),
      blocked_(blocked),
      motion_(&motion),
      samples_(std::clamp(samples, 1, kMostSamples)),
      stride_(std::max(1, stride)),
      from_frame_(static_cast<std::size_t>(volume.depth), identity_homography()),
      shift_(static_cast<std::size_t>(volume.depth), PixelShift{}) {
  // With stride 1, each pixel's (or scene point's) blocked frames, where
  // they are one run (an object passes once), let a point find its free
  // frames without visiting the run (sample_runs()).
  if (blocked.empty() || stride_ != 1) return;
  if (!motion.fixed()) {
    build_mosaic(motion);
    return;
  }
  const std::size_t pixels = static_cast<std::size_t>(volume.width) * volume.height;
  first_blocked_.assign(pixels, -1);
  last_blocked_.assign(pixels, -1);
  one_run_.assign(pixels, 1);
  for (int t = 0; t < volume.depth; ++t) {
    const std::uint8_t* frame = blocked.data() + pixels * static_cast<std::size_t>(t);
    for (std::size_t p = 0; p < pixels; ++p) {
      if (frame[p] == 0) continue;
      if (first_blocked_[p] < 0) {
        first_blocked_[p] = t;
      } else if (last_blocked_[p] != t - 1) {
        one_run_[p] = 0;
      }
      last_blocked_[p] = t;
    }
  }
}

void PlateSampler::build_mosaic(const CameraMotion& motion) {
  const int w = volume_.width;
  const int h = volume_.height;
  double lo_x = 0;
  double lo_y = 0;
  double hi_x = w - 1;
  double hi_y = h - 1;
  for (const Homography& to_reference : motion.to_reference) {
    for (const auto& [cx, cy] : {std::pair{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}}) {
      const MappedPoint m = map_point(to_reference, cx, cy);
      if (!(std::abs(m.x) < 1e6 && std::abs(m.y) < 1e6)) return;  // a degenerate motion: no mosaic
      lo_x = std::min(lo_x, m.x);
      lo_y = std::min(lo_y, m.y);
      hi_x = std::max(hi_x, m.x);
      hi_y = std::max(hi_y, m.y);
    }
  }
  mosaic_x0_ = static_cast<int>(std::floor(lo_x)) - 1;
  mosaic_y0_ = static_cast<int>(std::floor(lo_y)) - 1;
  mosaic_w_ = static_cast<int>(std::ceil(hi_x)) + 2 - mosaic_x0_;
  mosaic_h_ = static_cast<int>(std::ceil(hi_y)) + 2 - mosaic_y0_;
  const auto pixels = static_cast<std::size_t>(w) * h;
  const auto cells = static_cast<std::size_t>(mosaic_w_) * mosaic_h_;
  // A long pan or a zoom makes the union large: beyond kMosaicFrames
  // frames' worth, each point visits its frames one by one instead.
  if (cells > static_cast<std::size_t>(kMosaicFrames) * pixels) {
    mosaic_w_ = mosaic_h_ = 0;
    return;
  }
  first_blocked_.assign(cells, -1);
  last_blocked_.assign(cells, -1);
  one_run_.assign(cells, 1);
  run_bits_.assign(cells, 0);
  for (int t = 0; t < volume_.depth; ++t) {
    const std::uint8_t* frame = blocked_.data() + pixels * static_cast<std::size_t>(t);
    const Homography& m = motion.to_reference[static_cast<std::size_t>(t)];
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* row = frame + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        if (row[x] == 0) continue;
        const MappedPoint r = map_point(m, x, y);
        const double rx = std::floor(r.x + 0.5) - mosaic_x0_;
        const double ry = std::floor(r.y + 0.5) - mosaic_y0_;
        // Inside by construction (the union of the frames' corners, with a
        // margin); checked, as a projective map's rounding is not.
        if (!(rx >= 0 && ry >= 0 && rx < mosaic_w_ && ry < mosaic_h_)) continue;
        const std::size_t p =
            static_cast<std::size_t>(ry) * static_cast<std::size_t>(mosaic_w_) + static_cast<std::size_t>(rx);
        std::uint64_t& bits = run_bits_[p];
        if (first_blocked_[p] < 0) {
          first_blocked_[p] = t;
          bits = 1;
        } else {
          if (last_blocked_[p] < t - 1) one_run_[p] = 0;
          const int after = t - first_blocked_[p];
          if (bits != 0) bits = after < kBitsFrames ? bits | std::uint64_t{1} << after : 0;
        }
        last_blocked_[p] = t;
      }
    }
  }
}

bool PlateSampler::mosaic_index(int x, int y, std::size_t& index) const {
  if (mosaic_w_ == 0) return false;
  const MappedPoint r = map_quickly(to_reference_, x, y);
  const double cx = std::floor(r.x + 0.5) - mosaic_x0_;
  const double cy = std::floor(r.y + 0.5) - mosaic_y0_;
  if (!(cx >= 0 && cy >= 0 && cx < mosaic_w_ && cy < mosaic_h_)) return false;
  index = static_cast<std::size_t>(cy) * static_cast<std::size_t>(mosaic_w_) + static_cast<std::size_t>(cx);
  return true;
}

PlateSampler::FrameOrder::FrameOrder(const PlateSampler& sampler, std::size_t run)
    : frame_(sampler.frame_),
      depth_(sampler.volume_.depth),
      first_(sampler.first_blocked_[run]),
      last_(sampler.last_blocked_[run]),
      one_run_(sampler.one_run_[run] != 0),
      bits_(sampler.run_bits_.empty() ? 0 : sampler.run_bits_[run]) {
  below_ = free_below(frame_);
  above_ = free_above(below_ == frame_ ? frame_ + 1 : frame_);
}

int PlateSampler::FrameOrder::next() {
  if (one_run_) {
    // Two fronts moving out from the frame, each jumping over the run
    // [first, last]; the nearer one is taken.
    if (below_ < 0 && above_ >= depth_) return -1;
    const bool take_below = below_ >= 0 && (above_ >= depth_ || frame_ - below_ <= above_ - frame_);
    const int j = take_below ? below_ : above_;
    if (take_below) {
      below_ = free_below(below_ - 1);
    } else {
      above_ = free_above(above_ + 1);
    }
    return j;
  }
  // k, k - 1, k + 1, k - 2, ... as sample() visits them, less the frames
  // the bits have blocked.
  for (; step_ <= 2 * depth_; ++step_) {
    const int j = frame_ + ((step_ & 1) != 0 ? -(step_ + 1) / 2 : step_ / 2);
    if (j < 0 || j >= depth_) continue;
    const int after = j - first_;
    if (after >= 0 && after < kBitsFrames && ((bits_ >> after) & 1U) != 0) continue;
    ++step_;
    return j;
  }
  return -1;
}

bool PlateSampler::sample_runs(int x, int y, std::size_t run, std::uint8_t* value) const {
  const bool moving = !motion_->fixed();
  const int channels = volume_.channels;
  FrameOrder order(*this, run);
  Samples found_values{};
  int found = 0;
  const std::size_t offset = volume_.voxel_offset(x, y);
  for (int j = 0; found < samples_ && (j = order.next()) >= 0;) {
    if (moving) {
      // The mosaic's runs are rounded in frame 0's pixels: the frame's own
      // mask has the last word (and the point may lie outside that frame).
      take_free(j, x, y, found_values, found);
      continue;
    }
    const std::uint8_t* voxel = volume_.frames[j] + offset;
    for (int c = 0; c < channels; ++c) found_values[c][found] = voxel[c];
    ++found;
  }
  if (found == 0) return false;
  for (int c = 0; c < channels; ++c) value[c] = lower_median(found_values[c], found);
  return true;
}

int PlateSampler::candidates(std::size_t run, int* out) const {
  FrameOrder order(*this, run);
  int count = 0;
  for (int j = 0; count < samples_ && (j = order.next()) >= 0;) out[count++] = j;
  return count;
}

std::size_t PlateSampler::sample_mosaic_points(std::span<const Point> points, std::uint8_t* values, std::uint8_t* found,
                                               int threads) {
  const std::size_t n = points.size();
  const int channels = volume_.channels;
  const int depth = volume_.depth;
  const auto slots = static_cast<std::size_t>(samples_);
  if (frames_of_.size() < n * slots) {
    frames_of_.resize(n * slots);
    taken_.resize(n * slots);
    order_.resize(n * slots);
    read_.resize(n * slots * static_cast<std::size_t>(channels));
  }
  if (counts_.size() < n) counts_.resize(n);
  // Chunks of points handed out as threads free up; each thread sorts its
  // chunk with its own frame table (how many of the chunk's slots each
  // frame has, then where they go).
  constexpr std::size_t kChunk = 2048;
  const auto parts = static_cast<std::int64_t>((n + kChunk - 1) / kChunk);
  const auto table = static_cast<std::size_t>(depth) + 1;
  const int workers = std::max(1, threads);
  if (per_frame_.size() < static_cast<std::size_t>(workers) * table) {
    per_frame_.resize(static_cast<std::size_t>(workers) * table);
  }
  std::size_t missing = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(workers) reduction(+ : missing)
  for (std::int64_t part = 0; part < parts; ++part) {
    const std::size_t first = static_cast<std::size_t>(part) * kChunk;
    const std::size_t end = std::min(n, first + kChunk);
    std::uint32_t* starts = per_frame_.data() + static_cast<std::size_t>(omp_get_thread_num()) * table;
    std::fill_n(starts, table, 0U);
    // 1. Each point's frames, as sample() would visit them, without
    // visiting them (no map, no read); none: the point takes sample().
    for (std::size_t i = first; i < end; ++i) {
      std::size_t run = 0;
      const bool mosaic = mosaic_index(points[i].x, points[i].y, run) && (one_run_[run] != 0 || run_bits_[run] != 0);
      counts_[i] = static_cast<std::uint8_t>(mosaic ? candidates(run, frames_of_.data() + i * slots) : 0);
      for (int s = 0; s < counts_[i]; ++s) ++starts[static_cast<std::size_t>(frames_of_[i * slots + s]) + 1];
    }
    // 2. Frame by frame (a counting sort), each frame's points in row
    // order: its rows and its mask are read in order.
    for (std::size_t j = 1; j < table; ++j) starts[j] += starts[j - 1];
    std::uint32_t* sorted = order_.data() + first * slots;
    for (std::size_t i = first; i < end; ++i) {
      for (int s = 0; s < counts_[i]; ++s) {
        const std::size_t slot = i * slots + static_cast<std::size_t>(s);
        sorted[starts[static_cast<std::size_t>(frames_of_[slot])]++] = static_cast<std::uint32_t>(slot);
      }
    }
    const std::uint32_t total = starts[table - 2];  // the fill moved each start to the next one's
    for (std::uint32_t q = 0; q < total; ++q) {
      const std::uint32_t slot = sorted[q];
      const Point& point = points[slot / slots];
      const int j = frames_of_[slot];
      double qx = 0;
      double qy = 0;
      taken_[slot] = free_at(j, point.x, point.y, qx, qy) ? 1 : 0;
      if (taken_[slot] != 0) read_at(j, qx, qy, read_.data() + static_cast<std::size_t>(slot) * channels);
    }
    // 3. A point whose frames were all free has the samples sample() takes;
    // one with a frame outside the picture or not free there, or without
    // the mosaic, goes through sample().
    for (std::size_t i = first; i < end; ++i) {
      const int count = counts_[i];
      bool all = count > 0;
      for (int s = 0; s < count && all; ++s) all = taken_[i * slots + static_cast<std::size_t>(s)] != 0;
      if (!all) {
        found[i] = sample(points[i].x, points[i].y, values + i * channels) ? 1 : 0;
        missing += found[i] == 0 ? 1 : 0;
        continue;
      }
      found[i] = 1;
      median_of(read_.data() + i * slots * channels, count, channels, values + i * channels);
    }
  }
  return missing;
}

void PlateSampler::begin_frame(int k) {
  frame_ = k;
  if (motion_->fixed()) return;
  to_reference_ = motion_->to_reference[static_cast<std::size_t>(k)];
  for (int j = 0; j < volume_.depth; ++j) {
    from_frame_[static_cast<std::size_t>(j)] = motion_->between(k, j);
    shift_[static_cast<std::size_t>(j)] =
        whole_pixel_shift(from_frame_[static_cast<std::size_t>(j)], volume_.width, volume_.height);
  }
}

bool PlateSampler::free_at(int j, int x, int y, double& qx, double& qy) const {
  const std::optional<PixelShift>& shift = shift_[static_cast<std::size_t>(j)];
  if (shift) {
    qx = x + shift->dx;
    qy = y + shift->dy;
  } else {
    const MappedPoint q = map_quickly(from_frame_[static_cast<std::size_t>(j)], x, y);
    qx = q.x;
    qy = q.y;
  }
  const int w = volume_.width;
  const int h = volume_.height;
  if (!(qx >= 0 && qy >= 0 && qx <= w - 1 && qy <= h - 1)) return false;
  if (blocked_.empty()) return true;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  // Nearest pixel; qx, qy >= 0 here, so adding a half and truncating rounds
  // (half up) without a libm call per visit.
  const auto nx = static_cast<std::size_t>(qx + 0.5);  // NOLINT(bugprone-incorrect-roundings): never negative
  const auto ny = static_cast<std::size_t>(qy + 0.5);  // NOLINT(bugprone-incorrect-roundings): never negative
  return blocked_[pixels * static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(w) + nx] == 0;
}

void PlateSampler::read_at(int j, double qx, double qy, std::uint8_t* out) const {
  const std::uint8_t* frame = volume_.frames[j];
  const int channels = volume_.channels;
  if (shift_[static_cast<std::size_t>(j)]) {
    // Whole-pixel positions inside the frame (>= 0): + 0.5 and truncation round.
    const std::uint8_t* voxel = frame + volume_.voxel_offset(static_cast<int>(qx + 0.5),   // NOLINT
                                                             static_cast<int>(qy + 0.5));  // NOLINT
    for (int c = 0; c < channels; ++c) out[c] = voxel[c];
    return;
  }
  const auto [x0, y0, x1, y1, fx_wide, fy_wide] = linear_taps(qx, qy, volume_.width, volume_.height);
  const auto fx = static_cast<float>(fx_wide);  // 8-bit values: float weights suffice
  const auto fy = static_cast<float>(fy_wide);
  const std::uint8_t* a = frame + volume_.voxel_offset(x0, y0);
  // Rows packed: the other taps are steps from the first (no strip to cross).
  const bool rows = volume_.strip_width == 0;
  const std::uint8_t* b =
      rows ? a + static_cast<std::ptrdiff_t>(x1 - x0) * channels : frame + volume_.voxel_offset(x1, y0);
  const std::uint8_t* c0 =
      rows ? a + static_cast<std::ptrdiff_t>(y1 - y0) * static_cast<std::ptrdiff_t>(volume_.row_bytes)
           : frame + volume_.voxel_offset(x0, y1);
  const std::uint8_t* c1 = rows ? c0 + (b - a) : frame + volume_.voxel_offset(x1, y1);
  const auto lerp = [&](int c) {
    const float top = a[c] + (b[c] - a[c]) * fx;
    const float bottom = c0[c] + (c1[c] - c0[c]) * fx;
    out[c] = static_cast<std::uint8_t>(top + (bottom - top) * fy + 0.5F);  // NOLINT(bugprone-incorrect-roundings): >= 0
  };
  if (channels == 3) {  // RGB, the common case: unrolled
    lerp(0);
    lerp(1);
    lerp(2);
    return;
  }
  for (int c = 0; c < channels; ++c) lerp(c);
}

bool PlateSampler::take_free(int j, int x, int y, Samples& samples, int& found) const {
  double qx = 0;
  double qy = 0;
  if (!free_at(j, x, y, qx, qy)) return false;
  std::array<std::uint8_t, kMostChannels> read{};
  read_at(j, qx, qy, read.data());
  for (int c = 0; c < volume_.channels; ++c)
    samples[static_cast<std::size_t>(c)][static_cast<std::size_t>(found)] = read[static_cast<std::size_t>(c)];
  ++found;
  return true;
}

bool PlateSampler::sample(int x, int y, std::uint8_t* value) const {
  if (!one_run_.empty()) {
    std::size_t run = static_cast<std::size_t>(y) * volume_.width + x;
    if (motion_->fixed()) {
      if (one_run_[run] != 0) return sample_runs(x, y, run, value);
    } else if (mosaic_index(x, y, run)) {
      if (one_run_[run] != 0 || run_bits_[run] != 0) return sample_runs(x, y, run, value);
    }
  }
  const int channels = volume_.channels;
  const int depth = volume_.depth;
  Samples found_values{};
  int found = 0;
  const int reach = depth / stride_ + 1;
  for (int i = 0; i <= 2 * reach && found < samples_; ++i) {
    // k, k - s, k + s, k - 2s, ...
    const int j = frame_ + stride_ * ((i & 1) != 0 ? -(i + 1) / 2 : i / 2);
    if (j < 0 || j >= depth) continue;
    take_free(j, x, y, found_values, found);
  }
  if (found == 0) return false;
  for (int c = 0; c < channels; ++c) value[c] = lower_median(found_values[c], found);
  return true;
}

std::size_t PlateSampler::fill(std::uint8_t* out, int threads) const {
  const int w = volume_.width;
  const int channels = volume_.channels;
  std::size_t missing = 0;
#pragma omp parallel for schedule(dynamic, 8) num_threads(std::max(1, threads)) reduction(+ : missing)
  for (int y = 0; y < volume_.height; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* value = out + (static_cast<std::size_t>(y) * w + x) * channels;
      if (sample(x, y, value)) continue;
      const std::uint8_t* own = volume_.frames[frame_] + volume_.voxel_offset(x, y);
      std::copy(own, own + channels, value);
      ++missing;
    }
  }
  return missing;
}

std::size_t PlateSampler::sample_points(std::span<const Point> points, std::uint8_t* values, std::uint8_t* found,
                                        int threads) {
  const std::size_t n = points.size();
  const int channels = volume_.channels;
  // (The mosaic's slots are numbered in 32 bits.)
  const bool slots_fit = n * static_cast<std::size_t>(samples_) < std::numeric_limits<std::uint32_t>::max();
  if (!one_run_.empty() && !motion_->fixed() && slots_fit) return sample_mosaic_points(points, values, found, threads);
  if (!one_run_.empty()) {
    // Runs to jump (a fixed camera, or a mosaic too large to number):
    // point by point, each at the cost of its samples.
    std::size_t missing = 0;
#pragma omp parallel for schedule(static) num_threads(std::max(1, threads)) reduction(+ : missing)
    for (std::size_t i = 0; i < n; ++i) {
      found[i] = sample(points[i].x, points[i].y, values + i * channels) ? 1 : 0;
      missing += found[i] == 0 ? 1 : 0;
    }
    return missing;
  }
  const std::size_t stride = static_cast<std::size_t>(kMostSamples) * channels;
  if (gathered_.size() < n * stride) gathered_.resize(n * stride);
  if (counts_.size() < n) counts_.resize(n);
  if (pending_.size() < n) pending_.resize(n);
  const int depth = volume_.depth;
  const int reach = depth / stride_ + 1;
  // Chunks of points handed out as threads free up: how many frames a point
  // needs to visit varies along the object (where it stood long, many), so
  // equal halves left one thread waiting.
  constexpr std::size_t kChunk = 1024;
  const auto parts = static_cast<std::int64_t>((n + kChunk - 1) / kChunk);
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, threads))
  for (std::int64_t part = 0; part < parts; ++part) {
    // Each chunk its own slice of the points, all frames.
    const std::size_t first = static_cast<std::size_t>(part) * kChunk;
    const std::size_t end = std::min(n, first + kChunk);
    std::size_t left = end - first;
    for (std::size_t i = 0; i < left; ++i) {
      pending_[first + i] = static_cast<std::uint32_t>(first + i);
      counts_[first + i] = 0;
    }
    for (int i = 0; i <= 2 * reach && left > 0; ++i) {
      const int j = frame_ + stride_ * ((i & 1) != 0 ? -(i + 1) / 2 : i / 2);
      if (j < 0 || j >= depth) continue;
      for (std::size_t q = 0; q < left; ++q) {
        const std::uint32_t index = pending_[first + q];
        double qx = 0;
        double qy = 0;
        if (!free_at(j, points[index].x, points[index].y, qx, qy)) continue;
        read_at(j, qx, qy, gathered_.data() + index * stride + static_cast<std::size_t>(counts_[index]) * channels);
        ++counts_[index];
      }
      // The points done leave the list, the rest keep their order (rows:
      // each frame is then read in order).
      std::size_t kept = 0;
      for (std::size_t q = 0; q < left; ++q) {
        const std::uint32_t index = pending_[first + q];
        if (counts_[index] < samples_) pending_[first + kept++] = index;
      }
      left = kept;
    }
  }
  std::size_t missing = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int count = counts_[i];
    found[i] = count > 0 ? 1 : 0;
    if (count == 0) {
      ++missing;
      continue;
    }
    median_of(gathered_.data() + i * stride, count, channels, values + i * channels);
  }
  return missing;
}

}  // namespace stfx
