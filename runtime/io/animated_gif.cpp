// `-o out.gif`: every frame into one animated GIF, through OpenImageIO's GIF
// writer (one subimage a frame, a palette made for each frame from its own
// colours, the delay from the frame rate). Encoded in memory and written
// with every error checked, under a temporary name, as the other outputs.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <array>
#include <cmath>
#include <vector>

#include "core/atomic_output.h"
#include "io/binary_file.h"
#include "io/readers_writers.h"

namespace stfx::io {

namespace {

class AnimatedGifWriter final : public FrameWriter {
 public:
  AnimatedGifWriter(std::string path, FrameFormat format, double fps)
      : path_(std::move(path)), format_(format), fps_(fps) {}

  Result<void> open() {
    temp_ = outputs_.add(path_);
    out_ = OIIO::ImageOutput::create(path_);
    if (!out_) return bad_input(path_ + ": this OpenImageIO writes no GIF: " + oiio_message(OIIO::geterror()));
    if (out_->supports("multiimage") == 0 || out_->supports("appendsubimage") == 0) {
      return bad_input(path_ + ": this OpenImageIO's GIF writer takes one frame only; write dir/%04d.gif or a video");
    }
    in_memory_ = out_->supports("ioproxy") != 0 && out_->set_ioproxy(&proxy_);
    return {};
  }

  [[nodiscard]] const FrameFormat& format() const override { return format_; }

  Result<void> write(const Frame& frame) override {
    if (finished_) return internal_error(path_ + ": write() after finish()");
    STFX_TRY(check_frame_format(path_, format_, frame.format));
    OIIO::ImageSpec spec(format_.width, format_.height, format_.channels(), OIIO::TypeDesc::UINT8);
    // The delay is in hundredths of a second: the rate as the nearest ratio.
    const std::array<int, 2> rate = {static_cast<int>(std::lround(fps_ * 1000.0)), 1000};
    spec.attribute("FramesPerSecond", OIIO::TypeRational, rate.data());
    spec.attribute("gif:LoopCount", 0);  // forever
    const auto mode = frames_ == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendSubimage;
    if (!out_->open(temp_, spec, mode)) return failed(out_->geterror());
    if (!out_->write_image(OIIO::TypeDesc::UINT8, frame.planes[0].pixels.data())) return failed(out_->geterror());
    ++frames_;
    return {};
  }

  Result<void> finish() override {
    if (finished_) return internal_error(path_ + ": finish() twice");
    finished_ = true;
    if (frames_ == 0) return internal_error(path_ + ": no frames to write");
    if (!out_->close()) return failed(out_->geterror());
    if (in_memory_) {
      auto file = OutputFile::create(temp_, path_);
      if (!file) return file.error();
      STFX_TRY(file->write(encoded_.data(), encoded_.size()));
      STFX_TRY(file->close());
    } else {
      auto in = OIIO::ImageInput::open(temp_);
      if (!in) return io_error(path_ + ": cannot write: the written file does not read back (a full disk?)");
      in->close();
    }
    return outputs_.commit();
  }

 private:
  Error failed(const std::string& why) const { return io_error(path_ + ": cannot write: " + oiio_message(why)); }

  AtomicOutputs outputs_;  // first member: removes the temporary last
  std::string path_;
  FrameFormat format_;
  double fps_;
  std::string temp_;
  std::vector<unsigned char> encoded_;
  OIIO::Filesystem::IOVecOutput proxy_{encoded_};
  std::unique_ptr<OIIO::ImageOutput> out_;  // after the proxy it writes into: destroyed first
  bool in_memory_ = false;
  std::size_t frames_ = 0;
  bool finished_ = false;
};

}  // namespace

Result<std::unique_ptr<FrameWriter>> open_animated_gif_writer(const std::string& path, const FrameFormat& format,
                                                              const OutputOptions& options) {
  if (format.model != ColourModel::Rgb && format.model != ColourModel::Rgba) {
    return internal_error(path + ": a GIF takes RGB or RGBA frames, not " + to_string(format.model));
  }
  STFX_TRY(validate_frame_size(path, format.width, format.height));
  if (!std::isfinite(options.fps) || options.fps <= 0.0 || options.fps > 100.0) {
    return bad_input(path + ": a GIF shows at most 100 frames a second (the input's rate is " +
                     std::to_string(options.fps) + ")");
  }
  STFX_TRY(check_may_write(path, options.force));
  try {
    auto writer = std::make_unique<AnimatedGifWriter>(path, format, options.fps);
    STFX_TRY(writer->open());
    return std::unique_ptr<FrameWriter>(std::move(writer));
  } catch (const std::exception& e) {
    return internal_error(path + ": " + oiio_message(e.what()));
  }
}

}  // namespace stfx::io
