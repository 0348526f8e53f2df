#include "supervisor.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "spec_params.h"

namespace stfx::capture {

const char* to_string(Supervisor::State state) {
  switch (state) {
    case Supervisor::State::Live:
      return "live";
    case Supervisor::State::Waiting:
      return "waiting";
    case Supervisor::State::Closed:
      return "closed";
  }
  return "?";
}

namespace {

class SupervisorImpl final : public Supervisor {
 public:
  SupervisorImpl(std::unique_ptr<LiveOpener> opener, std::unique_ptr<LiveSource> primary,
                 std::unique_ptr<FrameSource> fallback, const FrameFormat& format, double fps,
                 std::shared_ptr<Clock> clock, SourceOpenOptions reopen, const SupervisorTiming& timing)
      : clock_(std::move(clock)),
        opener_(std::move(opener)),
        primary_(std::move(primary)),
        fallback_(std::move(fallback)),
        reopen_(reopen),
        timing_(timing) {
    reopen_.size = std::make_pair(format.width, format.height);
    reopen_.clock = clock_.get();
    info_.format = format;
    info_.fps = fps;
    info_.live = true;
    fallback_text_ = fallback_ ? fallback_->info().description : "the last frame (no fallback)";
    info_.description =
        opener_->spec() + " (supervised" + (fallback_ ? ", falling back to " + fallback_text_ : "") + ")";
    // Made once: now_playing() is asked once a second and allocates nothing.
    camera_text_ = "the camera " + opener_->spec();
    waiting_text_ = fallback_text_ + " (fallback: the camera " + opener_->spec() + " is silent)";
    closed_text_ = fallback_text_ + " (fallback: the camera " + opener_->spec() + " is away, reopening)";
    const double now = clock_->now();
    if (primary_) {
      state_ = State::Live;
      last_live_ = now;
    } else {
      // Absent at start: the fallback until the camera turns up.
      state_ = State::Closed;
      left_live_ = now;
      backoff_ = timing_.backoff_min;
      next_attempt_ = now + backoff_;
      next_presence_check_ = now + timing_.presence_check;
      was_present_ = false;
    }
  }

  [[nodiscard]] const SourceInfo& info() const override { return info_; }
  [[nodiscard]] State state() const override { return state_; }
  [[nodiscard]] std::string_view now_playing() const override {
    return state_ == State::Live ? camera_text_ : state_ == State::Waiting ? waiting_text_ : closed_text_;
  }
  [[nodiscard]] const Stats& stats() const override { return stats_; }
  [[nodiscard]] const LiveOpener& opener() const override { return *opener_; }

  Result<bool> next(Frame& frame, double& timestamp) override {
    frame.allocate(info_.format);
    std::string why;
    double source_time = 0;
    if (state_ == State::Live) {
      const double deadline = clock_->now() + timing_.stall;
      for (;;) {
        const ReadStatus status = primary_->read(frame, source_time, std::max(0.0, deadline - clock_->now()), why);
        if (status == ReadStatus::Frame) return deliver_live(source_time, timestamp);
        if (status == ReadStatus::Transient && clock_->now() < deadline) {
          // One bad frame is no stall; a pause keeps a source that fails at
          // once from spinning until the deadline.
          clock_->wait_until(std::min(deadline, clock_->now() + 0.01));
          continue;
        }
        if (status == ReadStatus::Gone) {
          lose(why);
        } else {
          stall(why);
        }
        break;
      }
    } else if (state_ == State::Waiting) {
      const ReadStatus status = primary_->read(frame, source_time, 0.0, why);
      if (status == ReadStatus::Frame) return come_back(source_time, timestamp);
      if (status == ReadStatus::Gone) {
        lose(why);
      } else if (clock_->now() - last_live_ >= timing_.silent_reopen) {
        spdlog::warn("source {}: still no frame after {} s; closing it and opening it again", opener_->spec(),
                     rate_text(timing_.silent_reopen));
        close_primary();
        next_attempt_ = clock_->now();  // at once: it is there, only silent
      }
    }
    if (state_ == State::Closed && try_reopen()) {
      // Opened: its first frame, if one is ready, is used now.
      const ReadStatus status = primary_->read(frame, source_time, 0.0, why);
      if (status == ReadStatus::Frame) return come_back(source_time, timestamp);
      if (status == ReadStatus::Gone) lose(why);
    }
    return deliver_fallback(frame, timestamp);
  }

  bool enable_dmabuf(std::string& why) override {
    dmabuf_wanted_ = true;
    auto* camera = primary_ ? dynamic_cast<DmabufSource*>(primary_.get()) : nullptr;
    if (camera == nullptr) {
      why = opener_->spec() + ": no DMABUF export" + (primary_ ? "" : " while the camera is away");
      return false;
    }
    return camera->enable_dmabuf(why);
  }

  [[nodiscard]] const DmabufFrame* current_dmabuf() const override {
    if (!from_camera_ || !primary_) return nullptr;
    const auto* camera = dynamic_cast<const DmabufSource*>(primary_.get());
    return camera == nullptr ? nullptr : camera->current_dmabuf();
  }

 private:
  Result<bool> deliver_live(double source_time, double& timestamp) {
    // The camera's own timestamps, moved onto the supervisor's time line at
    // each (re)entry so they carry on from what went before.
    if (rebase_) {
      offset_ = std::max(clock_->now(), last_timestamp_ + 1e-6) - source_time;
      rebase_ = false;
    }
    double stamp = offset_ + source_time;
    if (stamp <= last_timestamp_) stamp = last_timestamp_ + 1e-6;
    last_timestamp_ = stamp;
    timestamp = stamp;
    last_live_ = clock_->now();
    from_camera_ = true;
    delivered_ = true;
    ++stats_.live_frames;
    return true;
  }

  Result<bool> come_back(double source_time, double& timestamp) {
    const double away = clock_->now() - left_live_;
    stats_.longest_away = std::max(stats_.longest_away, away);
    ++stats_.returns;
    spdlog::info("source {}: back after {} s; leaving {}", opener_->spec(), rate_text(std::round(away * 10) / 10),
                 fallback_text_);
    state_ = State::Live;
    held_valid_ = false;
    rebase_ = true;
    return deliver_live(source_time, timestamp);
  }

  void stall(const std::string& why) {
    ++stats_.stalls;
    left_live_ = clock_->now();
    state_ = State::Waiting;
    spdlog::warn("source {}: {}; showing {} until it is back", opener_->spec(), why, fallback_text_);
  }

  // The camera is gone: close it and schedule the first reopening.
  void lose(const std::string& why) {
    ++stats_.losses;
    if (state_ == State::Live) {
      left_live_ = clock_->now();
      spdlog::warn("source {}: {}; showing {} and reopening it (backoff {} s up to {} s)", opener_->spec(), why,
                   fallback_text_, rate_text(timing_.backoff_min), rate_text(timing_.backoff_max));
    } else {
      spdlog::warn("source {}: {}; reopening it (backoff {} s up to {} s)", opener_->spec(), why,
                   rate_text(timing_.backoff_min), rate_text(timing_.backoff_max));
    }
    close_primary();
    next_attempt_ = clock_->now() + timing_.backoff_min;
  }

  void close_primary() {
    primary_.reset();
    state_ = State::Closed;
    from_camera_ = false;
    backoff_ = timing_.backoff_min;
    next_presence_check_ = clock_->now() + timing_.presence_check;
    was_present_ = true;  // until a check sees the node missing
  }

  // In Closed: the presence check and, when due, one reopening.
  bool try_reopen() {
    const double now = clock_->now();
    if (now >= next_presence_check_) {
      ++stats_.presence_checks;
      // On a fixed grid, not from whenever the check happened to run.
      next_presence_check_ = std::max(next_presence_check_ + timing_.presence_check, now);
      const std::optional<bool> present = opener_->present();
      if (present) {
        // The node reappeared: try now, and from the shortest backoff.
        if (*present && !was_present_) {
          next_attempt_ = now;
          backoff_ = timing_.backoff_min;
        }
        was_present_ = *present;
      }
    }
    if (now < next_attempt_) return false;
    ++stats_.open_attempts;
    bool absent = false;
    auto opened = opener_->open(reopen_, absent);
    if (!opened) {
      if (opened.error().message != last_failure_) {
        spdlog::debug("source {}: reopening failed: {}", opener_->spec(), opened.error().message);
        last_failure_ = opened.error().message;
      }
      if (absent) was_present_ = false;
      next_attempt_ = clock_->now() + backoff_;
      backoff_ = std::min(timing_.backoff_max, backoff_ * 2);
      return false;
    }
    last_failure_.clear();
    primary_ = std::move(*opened);
    if (primary_->info().format != info_.format) {
      // Opened at reopen_.size, so this is a source that ignores it: refuse.
      spdlog::warn("source {}: reopened at {}x{}, not {}x{}; closing it", opener_->spec(),
                   primary_->info().format.width, primary_->info().format.height, info_.format.width,
                   info_.format.height);
      close_primary();
      next_attempt_ = clock_->now() + timing_.backoff_max;
      return false;
    }
    if (dmabuf_wanted_) {
      std::string why;
      if (auto* camera = dynamic_cast<DmabufSource*>(primary_.get()); camera != nullptr)
        (void)camera->enable_dmabuf(why);
    }
    state_ = State::Waiting;
    last_live_ = clock_->now();  // the silence count starts again
    return true;
  }

  Result<bool> deliver_fallback(Frame& frame, double& timestamp) {
    from_camera_ = false;
    ++stats_.fallback_frames;
    double interval = 1.0 / info_.fps;
    bool filled = false;
    if (fallback_ && !fallback_failed_) {
      double fallback_time = 0;
      auto got = fallback_->next(frame, fallback_time);
      if (got && *got && frame.format == info_.format) {
        filled = true;
        interval = 1.0 / fallback_->info().fps;
      } else {
        fallback_failed_ = true;
        spdlog::warn("source {}: the fallback {} {}; holding the last frame", opener_->spec(), fallback_text_,
                     !got ? "failed: " + got.error().message : (*got ? "has the wrong size" : "ended"));
        held_valid_ = false;
      }
    }
    if (!filled) {
      if (!held_valid_) {
        // The caller's frame holds the last one delivered (the run loop
        // reuses one frame); black when nothing came yet.
        held_ = frame;
        if (!delivered_) {
          for (Image& plane : held_.planes) std::fill(plane.pixels.begin(), plane.pixels.end(), std::uint8_t{0});
        }
        held_valid_ = true;
      }
      // Only the planes the format uses are filled (an RGB frame's others are
      // empty: memcpy must not see their null data).
      for (std::size_t p = 0; p < frame.planes.size() && p < held_.planes.size(); ++p) {
        auto& to = frame.planes[p].pixels;
        const auto& from = held_.planes[p].pixels;
        if (!from.empty() && to.size() == from.size()) std::memcpy(to.data(), from.data(), from.size());
      }
    }
    // Paced at the fallback's rate, but never behind the clock (a consumer
    // that fell behind is not made to catch up).
    const double stamp = std::max(last_timestamp_ + interval, clock_->now());
    last_timestamp_ = stamp;
    timestamp = stamp;
    rebase_ = true;
    delivered_ = true;
    return true;
  }

  // Declared first, destroyed last: the sources below may use it.
  std::shared_ptr<Clock> clock_;
  std::unique_ptr<LiveOpener> opener_;
  std::unique_ptr<LiveSource> primary_;
  std::unique_ptr<FrameSource> fallback_;
  std::string camera_text_;
  std::string waiting_text_;
  std::string closed_text_;
  SourceOpenOptions reopen_;
  SupervisorTiming timing_;
  SourceInfo info_;
  std::string fallback_text_;
  State state_ = State::Live;
  Stats stats_;

  double last_live_ = 0;  // when the camera last gave a frame (or was reopened)
  double left_live_ = 0;  // when the current outage began
  double backoff_ = 1.0;
  double next_attempt_ = 0;
  double next_presence_check_ = 0;
  bool was_present_ = true;
  std::string last_failure_;

  double last_timestamp_ = -1;
  double offset_ = 0;
  bool rebase_ = true;
  bool from_camera_ = false;
  bool delivered_ = false;
  bool fallback_failed_ = false;
  bool held_valid_ = false;
  bool dmabuf_wanted_ = false;
  Frame held_;
};

}  // namespace

std::unique_ptr<Supervisor> make_supervisor(std::unique_ptr<LiveOpener> opener, std::unique_ptr<LiveSource> primary,
                                            std::unique_ptr<FrameSource> fallback, const FrameFormat& format,
                                            double fps, std::shared_ptr<Clock> clock, SourceOpenOptions reopen,
                                            const SupervisorTiming& timing) {
  if (!clock) clock = std::make_shared<SteadyClock>();
  return std::make_unique<SupervisorImpl>(std::move(opener), std::move(primary), std::move(fallback), format, fps,
                                          std::move(clock), reopen, timing);
}

}  // namespace stfx::capture
