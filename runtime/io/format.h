// Readers and writers of every frame format stfx handles.
//
// Ownership: open_reader()/open_writer() transfer a unique_ptr to the caller.
// Frames passed to write() are borrowed for the call only.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "core/result.h"
#include "stv/frame.h"

namespace stfx {

// Forces how an input is read when its name does not tell (--format).
enum class InputFormat { Auto, Qcif, Yuv420, Y4m, Raw };

struct Size2 {
  int width = 0;
  int height = 0;
};

struct InputOptions {
  InputFormat format = InputFormat::Auto;
  std::optional<Size2> yuv_size;  // --yuv WxH: frame size of headerless YUV inputs
  // Videos: apply the display matrix (rotation, flips) as players do;
  // false (--no-autorotate) keeps the stored orientation.
  bool autorotate = true;
};

struct StreamInfo {
  FrameFormat format;
  double fps = 25.0;  // 25 when the file does not say
  // Exact when the format tells it (file size, header, sequence length),
  // otherwise the best estimate the container gives; nullopt when unknown.
  std::optional<std::size_t> frame_count;
  std::string description;  // "PNG image sequence", "H.264 in MP4", ...
  // Bits per sample in the file. Volumes hold 8: deeper sources are reduced
  // on read (info says so, render warns).
  int source_bits = 8;
  // The file's display matrix in words ("rotated 90 degrees clockwise"),
  // empty when it has none; applied (format is the displayed size) or not.
  std::string display_transform;
  bool display_transform_applied = false;
};

class FrameReader {
 public:
  virtual ~FrameReader() = default;
  [[nodiscard]] virtual const StreamInfo& info() const = 0;
  // Fills `frame` (allocate()d to info().format by the caller) with the next
  // frame. Returns false at the end of the stream.
  virtual Result<bool> read(Frame& frame) = 0;
  // Skips `count` frames; default reads and discards them.
  virtual Result<void> skip(std::size_t count);
};

// Chooses the reader from options.format, else from the name:
//   %d pattern or folder -> image sequence (OIIO), .y4m, .qcif, .yuv (needs
//   --yuv), .y (separated planes), .raw/.vol/... with PATH+"id" beside it,
//   any other file FFmpeg opens -> video.
Result<std::unique_ptr<FrameReader>> open_reader(const std::string& path, const InputOptions& options);

struct OutputOptions {
  bool force = false;           // overwrite existing outputs
  double fps = 25.0;            // for video and y4m
  std::size_t frame_count = 0;  // frames that will be written (sequences check every name)
  // Video codec: h264 | hevc | vp9 | av1 | prores | ffv1, or an FFmpeg encoder
  // name; empty: the container's default (H.264 in mp4/mkv/mov, VP9 then AV1
  // in webm, else lossless). See video_writer.cpp.
  std::string video_codec;
  // Constant rate factor (lower: better, larger): -1 is each codec's default
  // (H.264/HEVC 18, VP9 31, AV1 30); ProRes and FFV1 ignore it.
  int crf = -1;
};

class FrameWriter {
 public:
  virtual ~FrameWriter() = default;  // unfinished: temporaries are removed
  // The format frames must have when given to write().
  [[nodiscard]] virtual const FrameFormat& format() const = 0;
  virtual Result<void> write(const Frame& frame) = 0;
  // Flushes and renames every output into place.
  virtual Result<void> finish() = 0;
};

// The colour model a path stores for a source of model `source`:
// image/video outputs keep grey/RGB/RGBA and turn YUV into RGB; .y4m and .y
// store YUV 4:2:0 (.y of a grey source: luma only); .raw stores grey.
Result<ColourModel> output_model_for(const std::string& path, ColourModel source);

// Opens a writer of frames of `format` (its model must be
// output_model_for(path, ...)). Refuses existing outputs without force and
// standard QCIF (thesis 5.4.1.1) with a pointer to separated output.
Result<std::unique_ptr<FrameWriter>> open_writer(const std::string& path, const FrameFormat& format,
                                                 const OutputOptions& options);

}  // namespace stfx
