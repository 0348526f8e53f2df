// Keeps the render's OpenMP team awake around the moment the next input frame
// is expected, so the effect's parallel loops do not first wake sleeping
// threads: libgomp spins a few ms after a parallel region, then sleeps in the
// kernel, and a region that has to wake it from there started its second
// thread 1.8 ms late on the 2-vCPU development VM (2 us while it still spun;
// a condition variable's wake took 20 us there).
//
// The run loop waits for every frame (FrameSource::next() and the pacing
// wait) inside run(): with a team of more than one thread and an arrival
// expected, the wait runs as thread 0 of a `#pragma omp parallel` region of
// the render's size, while the other threads sleep (a timed condition
// variable wait) until `lead` before the expected arrival, then spin (pause
// instructions on an atomic) until the wait returns or `lead` after the
// arrival has passed. A frame that does not come in that window moves the
// window on by one interval, twice; after that the threads block until the
// wait returns (a stalled or vanished camera costs no CPU). The region then
// ends with the threads still spinning in libgomp's barrier, which the
// render's regions right after find them in.
//
//  - Expected arrival: the previous arrival plus the frame interval, its
//    phase smoothed over the arrivals (a camera's jitter), or what the wait
//    tells expect() once it knows (a file source knows when its frame is due
//    as soon as next() returned).
//  - Sharing a CPU: a spinning thread offers its CPU now and then
//    (sched_yield), and thread 0 gives its CPU up until every thread has
//    seen the frame, so a thread queued behind another on a busy machine is
//    not held up for a scheduler tick.
//  - Nesting: OpenMP code inside the wait runs nested, on one thread. No
//    source opens OpenMP regions on the calling thread (capture/: V4L2
//    conversion, the libswscale scaler, FFmpeg and libcamera use their own
//    threads or none).
//  - The wait runs on the calling thread (the encountering thread is thread
//    0), so thread-local state, signals and errors behave as without; an
//    exception is carried out of the region and rethrown.
//  - Nothing allocated per frame; one lock/notify per frame on the caller.
//  - Plain call (no team, no region): one thread, lead 0, no arrival
//    expected yet (the first frame).
//
// Ownership: the counters are borrowed for the warmer's lifetime.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <type_traits>
#include <utility>

namespace stfx {

// Readable from any thread while the run goes on.
struct WarmCounters {
  std::atomic<std::int64_t> waits{0};    // waits run inside a region (with a team kept awake)
  std::atomic<std::int64_t> warm{0};     // ... that ended with a thread spinning
  std::atomic<std::int64_t> cold{0};     // ... that ended with none (the frame was early, or late past the windows)
  std::atomic<std::int64_t> expired{0};  // spin windows that passed without the wait ending
  std::atomic<std::int64_t> parked{0};   // waits the threads gave up on: blocked until it ended
  std::atomic<std::int64_t> spin_ns{0};  // time spent spinning, all threads together
  std::atomic<int> spinning{0};          // threads spinning now
};

class TeamWarmer {
 public:
  using Steady = std::chrono::steady_clock;
  static constexpr int kRearms = 2;  // windows moved on by an interval before the threads block

  // `lead`: seconds before (and after) the expected arrival the threads spin,
  // at most half the interval; 0: off. `interval`: seconds between frames.
  TeamWarmer(double lead, double interval, WarmCounters& counters);

  // Calls wait() on this thread (see above) and returns its result (void, or
  // a default-constructible type). `threads`: the render's team size.
  template <class Wait>
  auto run(int threads, Wait&& wait) {
    using R = decltype(wait());
    if constexpr (std::is_void_v<R>) {
      auto call = [&wait] { wait(); };
      run_erased(
          threads, [](void* f) { (*static_cast<decltype(call)*>(f))(); }, &call);
    } else {
      R result{};
      auto call = [&wait, &result] { result = wait(); };
      run_erased(
          threads, [](void* f) { (*static_cast<decltype(call)*>(f))(); }, &call);
      return result;
    }
  }

  // From inside wait(): the frame will be there at `at`; the threads sleep
  // until `lead` before it.
  void expect(Steady::time_point at);
  [[nodiscard]] bool enabled() const { return lead_.count() > 0; }
  // A new lead (a reloaded config), from the next wait on.
  void set_lead(double lead);

 private:
  void run_erased(int threads, void (*call)(void*), void* wait);
  void keep_awake();
  void spin(Steady::time_point until, std::uint64_t generation);

  Steady::duration lead_{};
  Steady::duration interval_{};
  WarmCounters& counters_;
  bool known_ = false;  // an arrival is expected (after the first wait)
  Steady::time_point next_;

  // Shared with the team during a region: target_ under mutex_.
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> done_{false};
  std::atomic<int> left_{0};                  // threads that saw done_
  std::atomic<std::uint64_t> generation_{0};  // bumped by expect()
  Steady::time_point target_;
};

}  // namespace stfx
