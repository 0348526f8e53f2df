// Internal: the factory of each format, chosen by format.cpp. Each returns
// BadInput errors that name the file (and the line or frame where it can).
#pragma once

#include <memory>
#include <string>

#include "io/format.h"

namespace stfx::io {

// Frame dimensions above this are refused before anything is allocated.
inline constexpr int kMaxDimension = 32768;
// "PATH: frame size WxH is ..." when a header gives an impossible size.
Result<void> validate_frame_size(const std::string& path, long long width, long long height);
// Internal error when a caller gives a writer frames of another format.
Result<void> check_frame_format(const std::string& path, const FrameFormat& expected, const FrameFormat& got);

// An OpenImageIO message as one line (newlines folded, never empty).
std::string oiio_message(std::string text);

// Image sequences (OpenImageIO): a printf pattern ("frames/%04d.png") or a
// folder of images sorted naturally (2.png before 10.png).
Result<std::unique_ptr<FrameReader>> open_image_sequence_reader(const std::string& path);
// Writes frame k to the pattern's k-th name (numbering starts at 0); a name
// without a pattern takes a single frame. Grey, grey+alpha, RGB, RGBA.
Result<std::unique_ptr<FrameWriter>> open_image_sequence_writer(const std::string& path, const FrameFormat& format,
                                                                const OutputOptions& options);

// Video files (FFmpeg): any container/codec FFmpeg reads, decoded to 8-bit
// grey, grey+alpha, RGB or RGBA as the source is; `autorotate` applies the
// display matrix.
Result<std::unique_ptr<FrameReader>> open_video_reader(const std::string& path, bool autorotate = true);
// MP4/MKV/MOV: H.264 (libx264) where the encoder exists, else a lossless
// fallback; accepts Grey, RGB, RGBA and YUV 4:2:0 frames (YUV goes to the
// encoder without conversion).
Result<std::unique_ptr<FrameWriter>> open_video_writer(const std::string& path, const FrameFormat& format,
                                                       const OutputOptions& options);

// `out.gif` (no pattern): every frame into one animated GIF (RGB or RGBA),
// shown at options.fps, looping.
Result<std::unique_ptr<FrameWriter>> open_animated_gif_writer(const std::string& path, const FrameFormat& format,
                                                              const OutputOptions& options);

// YUV4MPEG2, 4:2:0 (C420, C420jpeg, C420paldv, C420mpeg2) and Cmono.
Result<std::unique_ptr<FrameReader>> open_y4m_reader(const std::string& path);
Result<std::unique_ptr<FrameWriter>> open_y4m_writer(const std::string& path, const FrameFormat& format,
                                                     const OutputOptions& options);

// Headerless planar 4:2:0, Y then U then V per frame: standard QCIF (176x144)
// or any size given by --yuv.
Result<std::unique_ptr<FrameReader>> open_planar_yuv_reader(const std::string& path, Size2 size);
Result<std::unique_ptr<FrameWriter>> open_planar_yuv_writer(const std::string& path, const FrameFormat& format,
                                                            const OutputOptions& options);

// Separated QCIF: NAME.y, NAME.u, NAME.v, one plane per file, all frames
// (thesis 5.4.1.3). Only NAME.y (no .u/.v beside it) reads as grey.
Result<std::unique_ptr<FrameReader>> open_separated_yuv_reader(const std::string& y_path, Size2 size);
Result<std::unique_ptr<FrameWriter>> open_separated_yuv_writer(const std::string& y_path, const FrameFormat& format,
                                                               const OutputOptions& options);

// Raw single-channel volume DATA with its description DATA+"id" (thesis
// 5.4.1.2, Figures 36 and 37).
Result<std::unique_ptr<FrameReader>> open_raw_volume_reader(const std::string& path);
Result<std::unique_ptr<FrameWriter>> open_raw_volume_writer(const std::string& path, const FrameFormat& format,
                                                            const OutputOptions& options);

}  // namespace stfx::io
