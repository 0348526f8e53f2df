#include "io/video_probe.h"

extern "C" {
#include <libavutil/display.h>
}

#include <algorithm>
#include <cmath>

namespace stfx::io {

PacketScan scan_packets(AVFormatContext* input, int stream) {
  PacketScan scan;
  AVPacket* packet = av_packet_alloc();
  if (packet == nullptr) return scan;
  const AVRational base = input->streams[stream]->time_base;
  while (av_read_frame(input, packet) >= 0) {
    if (packet->stream_index == stream && (packet->flags & AV_PKT_FLAG_DISCARD) == 0) {
      ++scan.frames;
      const std::int64_t when = packet->pts != AV_NOPTS_VALUE ? packet->pts : packet->dts;
      if (when != AV_NOPTS_VALUE) scan.times.push_back(static_cast<double>(when) * av_q2d(base));
    }
    av_packet_unref(packet);
  }
  av_packet_free(&packet);
  return scan;
}

namespace {

bool near(double a, double b) {
  return std::abs(a - b) <= 0.002 * b;
}

bool plausible(double fps) {
  return std::isfinite(fps) && fps > 0.0 && fps <= 10000.0;
}

}  // namespace

double mean_frame_rate(const std::vector<double>& times, const std::vector<double>& stated) {
  double mean = 0.0;
  if (times.size() >= 2) {
    const auto [low, high] = std::minmax_element(times.begin(), times.end());
    const double span = *high - *low;
    if (span > 0.0) mean = static_cast<double>(times.size() - 1) / span;
  }
  if (!plausible(mean)) {
    for (const double rate : stated) {
      if (plausible(rate)) return rate;
    }
    return 25.0;
  }
  for (const double rate : stated) {
    if (plausible(rate) && near(mean, rate)) return rate;
  }
  const double whole = std::round(mean);
  if (whole >= 1.0 && near(mean, whole)) return whole;
  const double ntsc = std::round(mean * 1.001) * 1000.0 / 1001.0;
  if (ntsc > 0.0 && near(mean, ntsc)) return ntsc;
  return mean;
}

std::string Orientation::describe() const {
  if (xx == 1 && yy == 1) return "none";
  if (xx == -1 && yy == 1) return "flipped horizontally";
  if (xx == 1 && yy == -1) return "flipped vertically";
  if (xx == -1 && yy == -1) return "rotated 180 degrees";
  if (xy == 1 && yx == -1) return "rotated 90 degrees clockwise";
  if (xy == -1 && yx == 1) return "rotated 90 degrees counter-clockwise";
  if (xy == 1 && yx == 1) return "transposed (rotated 90 degrees counter-clockwise, then flipped vertically)";
  return "anti-transposed (rotated 90 degrees clockwise, then flipped vertically)";
}

std::optional<Orientation> orientation_from_display_matrix(const std::int32_t* matrix, double& unsupported_degrees) {
  Orientation o;
  if (matrix == nullptr) return o;
  // As ffmpeg's autorotate: the clockwise angle shown, then the flips the
  // matrix's signs ask for.
  const double raw = av_display_rotation_get(matrix);
  if (!std::isfinite(raw)) return o;
  double theta = -std::round(raw);
  theta -= 360.0 * std::floor(theta / 360.0 + 0.9 / 360.0);
  if (std::abs(theta - 90.0) < 1.0) {
    if (matrix[3] > 0) {  // transpose: cclock_flip
      o = {0, 1, 1, 0};
    } else {  // clock
      o = {0, 1, -1, 0};
    }
  } else if (std::abs(theta - 180.0) < 1.0) {
    o = {matrix[0] < 0 ? -1 : 1, 0, 0, matrix[4] < 0 ? -1 : 1};
  } else if (std::abs(theta - 270.0) < 1.0) {
    if (matrix[3] < 0) {  // clock_flip
      o = {0, -1, -1, 0};
    } else {  // cclock
      o = {0, -1, 1, 0};
    }
  } else if (std::abs(theta) < 1.0 || std::abs(theta - 360.0) < 1.0) {
    o = {1, 0, 0, matrix[4] < 0 ? -1 : 1};
  } else {
    unsupported_degrees = theta;
    return std::nullopt;
  }
  return o;
}

void apply_orientation(const Orientation& o, const std::uint8_t* stored, int stride, int width, int height,
                       int channels, std::uint8_t* out) {
  const int out_width = o.swaps_axes() ? height : width;
  const int out_height = o.swaps_axes() ? width : height;
  const int x0 = (o.xx < 0 || o.xy < 0) ? width - 1 : 0;
  const int y0 = (o.yx < 0 || o.yy < 0) ? height - 1 : 0;
  const auto c = static_cast<std::ptrdiff_t>(channels);
  // Steps through the stored frame for one step of x along an output row.
  const std::ptrdiff_t step = o.xx * c + static_cast<std::ptrdiff_t>(o.yx) * stride;
  for (int y = 0; y < out_height; ++y) {
    const int sx = o.xy * y + x0;
    const int sy = o.yy * y + y0;
    const std::uint8_t* from = stored + static_cast<std::ptrdiff_t>(sy) * stride + sx * c;
    std::uint8_t* to = out + static_cast<std::ptrdiff_t>(y) * out_width * c;
    for (int x = 0; x < out_width; ++x, from += step, to += c) {
      for (std::ptrdiff_t k = 0; k < c; ++k) to[k] = from[k];
    }
  }
}

}  // namespace stfx::io
