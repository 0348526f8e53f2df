// Which input frames go into the rolling buffer, and how many times:
//  - step K (buffer.step): only every K-th offered frame is kept (a longer
//    time window for the same memory);
//  - prefill (buffer.prefill): the first kept frame fills the whole buffer,
//    so effects reaching deep into the past see the scene from the first
//    output frame.
// The buffer itself lives in the renderer (render/renderer.h); the piece asks
// the intake before each push.
#pragma once

#include <cstdint>

namespace stfx {

struct IntakeOptions {
  int capacity = 120;  // buffer.frames
  int step = 1;        // buffer.step, >= 1
  bool prefill = true;
};

class FrameIntake {
 public:
  explicit FrameIntake(const IntakeOptions& options = {}) : options_(options) {}

  // How many times the next offered frame is pushed: 0 (skipped by the
  // step), capacity (the first kept frame into an empty buffer, prefilled)
  // or 1. `held`: frames the buffer holds now.
  int copies_of_next(int held) {
    const std::uint64_t index = offered_++;
    if (index % static_cast<std::uint64_t>(options_.step) != 0) return 0;
    return held == 0 && options_.prefill ? options_.capacity : 1;
  }

  [[nodiscard]] const IntakeOptions& options() const { return options_; }
  [[nodiscard]] std::uint64_t offered() const { return offered_; }

 private:
  IntakeOptions options_;
  std::uint64_t offered_ = 0;
};

}  // namespace stfx
