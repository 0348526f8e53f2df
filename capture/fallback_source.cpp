#include "fallback_source.h"

#include <spdlog/spdlog.h>

#include <optional>
#include <string>
#include <utility>

namespace stfx::capture {

namespace {

class FallbackSource final : public FrameSource {
 public:
  FallbackSource(std::unique_ptr<FrameSource> primary, std::unique_ptr<FrameSource> fallback)
      : primary_(std::move(primary)), fallback_(std::move(fallback)) {
    // The runner allocates its frame to info().format once, so the wrapper
    // presents the primary's format; the caller opened the fallback to match.
    info_ = primary_->info();
    info_.description = primary_->info().description + ", falling back to " + fallback_->info().description;
  }

  [[nodiscard]] const SourceInfo& info() const override { return info_; }
  // The primary until it ended or failed, then the fallback.
  [[nodiscard]] std::string_view now_playing() const override {
    return switched_ ? fallback_->now_playing() : primary_->now_playing();
  }

  Result<bool> next(Frame& frame, double& timestamp) override {
    if (!switched_) {
      auto got = primary_->next(frame, timestamp);
      if (got && *got) {
        last_primary_ = timestamp;
        return true;
      }
      switch_to_fallback(got ? std::string("ended") : got.error().message);
    }
    if (fallback_->info().format != info_.format) {
      return internal_error("fallback " + fallback_->info().description + " does not deliver the primary's frame size");
    }
    double fallback_time = 0;
    auto got = fallback_->next(frame, fallback_time);
    if (!got || !*got) return got;
    // Shift the fallback's clock so its first frame comes one primary frame
    // period after the primary's last (or at 0 when the primary gave none).
    if (!first_fallback_) first_fallback_ = fallback_time;
    timestamp = offset_ + (fallback_time - *first_fallback_);
    return true;
  }

 private:
  void switch_to_fallback(const std::string& reason) {
    switched_ = true;
    if (last_primary_) offset_ = *last_primary_ + 1.0 / info_.fps;
    spdlog::warn("source {}: {}; continuing with {}", primary_->info().description, reason,
                 fallback_->info().description);
  }

  std::unique_ptr<FrameSource> primary_;
  std::unique_ptr<FrameSource> fallback_;
  SourceInfo info_;
  bool switched_ = false;
  std::optional<double> last_primary_;
  std::optional<double> first_fallback_;
  double offset_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> make_fallback(std::unique_ptr<FrameSource> primary,
                                           std::unique_ptr<FrameSource> fallback) {
  return std::make_unique<FallbackSource>(std::move(primary), std::move(fallback));
}

}  // namespace stfx::capture
