// Scales RGB frames to a fixed size (libswscale, bilinear), for `size=` and
// SourceOpenOptions::size. Everything is set up at create(), so scale() does
// no allocation of ours per frame.
//
// Ownership: the scaler owns its SwsContext; frames are borrowed per call.
#pragma once

#include <memory>
#include <string>

#include "core/result.h"
#include "stv/frame.h"

struct SwsContext;

namespace stfx::capture {

class FrameScaler {
 public:
  // `from` and `to` must both be ColourModel::Rgb. `what` names the source in errors.
  static Result<FrameScaler> create(const FrameFormat& from, const FrameFormat& to, const std::string& what);

  FrameScaler(FrameScaler&&) noexcept = default;
  FrameScaler& operator=(FrameScaler&&) noexcept = default;
  ~FrameScaler();

  // `in` of the `from` format into `out` (allocate()d here to `to`: reused).
  void scale(const Frame& in, Frame& out) const;
  [[nodiscard]] const FrameFormat& to() const { return to_; }

 private:
  struct ContextDeleter {
    void operator()(SwsContext* context) const;
  };
  FrameScaler(std::unique_ptr<SwsContext, ContextDeleter> context, FrameFormat from, FrameFormat to);

  std::unique_ptr<SwsContext, ContextDeleter> context_;
  FrameFormat from_;
  FrameFormat to_;
};

}  // namespace stfx::capture
