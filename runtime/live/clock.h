// Time for the live runtime. Real pacing sleeps until a frame is due; the
// virtual clock never sleeps and advances by exactly 1/fps per input frame, so
// a replay is bit-identical on every run.
#pragma once

#include <chrono>
#include <thread>

namespace stfx {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds since the run started.
  [[nodiscard]] virtual double now() const = 0;
  // Returns when now() >= seconds (real clock) or at once (virtual clock).
  virtual void wait_until(double seconds) = 0;
  // The virtual clock jumps to `seconds`; the real clock ignores it.
  virtual void advance_to(double seconds) = 0;
  [[nodiscard]] virtual bool is_virtual() const = 0;
};

class VirtualClock final : public Clock {
 public:
  [[nodiscard]] double now() const override { return now_; }
  void wait_until(double seconds) override { advance_to(seconds); }
  void advance_to(double seconds) override {
    if (seconds > now_) now_ = seconds;
  }
  [[nodiscard]] bool is_virtual() const override { return true; }

 private:
  double now_ = 0.0;
};

class SteadyClock final : public Clock {
 public:
  SteadyClock() : start_(std::chrono::steady_clock::now()) {}
  [[nodiscard]] double now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void wait_until(double seconds) override {
    std::this_thread::sleep_until(start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double>(seconds)));
  }
  void advance_to(double /*seconds*/) override {}
  [[nodiscard]] bool is_virtual() const override { return false; }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace stfx
