// Internal: what the video reader learns about a stream before decoding it
// (video.cpp): the frames that will decode, the mean frame rate, the display
// orientation and the source bit depth. Pure functions where possible, so that
// tests check them without a file.
#pragma once

extern "C" {
#include <libavformat/avformat.h>
}

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stfx::io {

// The demuxer's view of the stream: every packet that will produce a frame.
// Packets an edit list cuts away (AV_PKT_FLAG_DISCARD: decoded only as
// references, never shown) are not counted, as FFmpeg's decoder drops their
// frames.
struct PacketScan {
  std::size_t frames = 0;
  // Presentation times of the counted packets, in seconds (those without one
  // are left out).
  std::vector<double> times;
};

// One demux pass over `input`'s stream `stream` (no decoding); the caller
// reopens the input afterwards.
PacketScan scan_packets(AVFormatContext* input, int stream);

// The rate stfx uses for a video, one rule for every container: the mean rate
// of the presentation times, (n - 1) / (last - first). Where a rate the
// container states (`stated`, e.g. avg_frame_rate or r_frame_rate), a whole
// number or an NTSC rate (N * 1000 / 1001) lies within 0.2 % of the mean,
// that exact value is used (millisecond timestamps of Matroska give 29.997 for
// 30). Without two distinct times: the first valid stated rate, else 25.
double mean_frame_rate(const std::vector<double>& times, const std::vector<double>& stated);

// How stored pixels are shown (the stream's display matrix, as ffmpeg's
// autorotate applies it): output pixel (x, y) of an output of
// out_width x out_height shows stored pixel
//   (sx, sy) = (xx * x + xy * y + x0, yx * x + yy * y + y0).
// The offsets are 0 or the stored size - 1, whichever keeps (sx, sy) inside.
struct Orientation {
  int xx = 1, xy = 0, yx = 0, yy = 1;  // each row has exactly one +-1
  [[nodiscard]] bool identity() const { return xx == 1 && xy == 0 && yx == 0 && yy == 1; }
  [[nodiscard]] bool swaps_axes() const { return xx == 0; }
  // "rotated 90 degrees clockwise", "flipped vertically", "none", ...
  [[nodiscard]] std::string describe() const;
};

// nullopt when the matrix is not a multiple of 90 degrees (with flips): then
// `unsupported_degrees` gets the angle, so that the caller can say it is not
// applied. A null matrix is the identity.
std::optional<Orientation> orientation_from_display_matrix(const std::int32_t* matrix, double& unsupported_degrees);

// Copies the packed `channels`-byte pixels of a stored frame (width x height,
// `stride` bytes a row) into `out` (the oriented frame, rows packed).
void apply_orientation(const Orientation& o, const std::uint8_t* stored, int stride, int width, int height,
                       int channels, std::uint8_t* out);

}  // namespace stfx::io
