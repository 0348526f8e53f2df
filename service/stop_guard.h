// The last resort of a prompt stop. The run loop ends within a frame once
// its stop flag is set (SIGTERM), but a source blocked inside next() (a
// camera that stopped delivering, a hung driver) never gets back to it. The
// guard watches the flag from its own thread: if the run has not finished
// `grace` after the flag was set, it calls `on_timeout` (stfx run logs and
// exits at once, so systemd's stop never waits for SIGKILL).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace stfx {

class StopGuard {
 public:
  StopGuard(const std::atomic<bool>& stop, std::chrono::milliseconds grace, std::function<void()> on_timeout);
  ~StopGuard();  // finished() and join
  StopGuard(const StopGuard&) = delete;
  StopGuard& operator=(const StopGuard&) = delete;

  // The run ended: on_timeout will not be called.
  void finished();

 private:
  void watch();

  const std::atomic<bool>& stop_;
  std::chrono::milliseconds grace_;
  std::function<void()> on_timeout_;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool finished_ = false;
  std::thread thread_;
};

}  // namespace stfx
