#include "stop_guard.h"

#include <utility>

namespace stfx {

StopGuard::StopGuard(const std::atomic<bool>& stop, std::chrono::milliseconds grace, std::function<void()> on_timeout)
    : stop_(stop), grace_(grace), on_timeout_(std::move(on_timeout)), thread_([this] { watch(); }) {}

StopGuard::~StopGuard() {
  finished();
  if (thread_.joinable()) thread_.join();
}

void StopGuard::finished() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
  }
  changed_.notify_all();
}

void StopGuard::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  // The flag is set from a signal handler, which cannot notify: it is polled.
  while (!finished_ && !stop_.load()) changed_.wait_for(lock, std::chrono::milliseconds(20));
  if (finished_) return;
  if (changed_.wait_for(lock, grace_, [this] { return finished_; })) return;
  lock.unlock();
  on_timeout_();
}

}  // namespace stfx
