#include "control/team_warmer.h"

#include <omp.h>
#include <sched.h>

#include <algorithm>
#include <exception>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define STFX_PAUSE() _mm_pause()
#elif defined(__aarch64__)
#define STFX_PAUSE() asm volatile("yield" ::: "memory")
#else
#define STFX_PAUSE() std::atomic_signal_fence(std::memory_order_seq_cst)
#endif

namespace stfx {
namespace {

TeamWarmer::Steady::duration duration_of(double seconds) {
  if (!(seconds > 0.0) || !(seconds < 1e6)) return {};  // NaN, none, or an unusable interval
  return std::chrono::duration_cast<TeamWarmer::Steady::duration>(std::chrono::duration<double>(seconds));
}

std::int64_t nanoseconds(TeamWarmer::Steady::duration d) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
}

}  // namespace

TeamWarmer::TeamWarmer(double lead, double interval, WarmCounters& counters)
    : interval_(duration_of(interval)), counters_(counters) {
  set_lead(lead);
}

void TeamWarmer::set_lead(double lead) {
  lead_ = std::min(duration_of(lead), interval_ / 2);
}

void TeamWarmer::expect(Steady::time_point at) {
  if (!enabled()) return;
  {
    const std::lock_guard lock(mutex_);
    target_ = at;
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
}

void TeamWarmer::run_erased(int threads, void (*call)(void*), void* wait) {
  if (threads <= 1 || !enabled()) {
    call(wait);
    known_ = false;
    return;
  }
  if (!known_) {
    call(wait);
    next_ = Steady::now() + interval_;
    known_ = true;
    return;
  }
  {
    const std::lock_guard lock(mutex_);
    target_ = next_;
    done_.store(false, std::memory_order_relaxed);
    left_.store(0, std::memory_order_relaxed);
  }
  counters_.waits.fetch_add(1, std::memory_order_relaxed);
  std::exception_ptr failure;
  Steady::time_point done_at;  // when the wait returned
#pragma omp parallel num_threads(threads)
  {
    if (omp_get_thread_num() == 0) {
      try {
        call(wait);
      } catch (...) {
        failure = std::current_exception();
      }
      done_at = Steady::now();
      // Classified before the threads are told: spinning now, or asleep.
      if (counters_.spinning.load(std::memory_order_acquire) > 0) {
        counters_.warm.fetch_add(1, std::memory_order_relaxed);
      } else {
        counters_.cold.fetch_add(1, std::memory_order_relaxed);
      }
      {
        const std::lock_guard lock(mutex_);
        done_.store(true, std::memory_order_release);
      }
      wake_.notify_all();
      // Until every thread has seen it, giving up the CPU: a thread woken
      // from its sleep may be queued on this CPU, and libgomp's barrier at
      // the region's end would spin (ms) before letting it run.
      const int others = omp_get_num_threads() - 1;
      while (left_.load(std::memory_order_acquire) < others) sched_yield();
    } else {
      keep_awake();
      left_.fetch_add(1, std::memory_order_release);
    }
  }
  // The next arrival one interval on, its phase following the arrivals
  // smoothly (a camera keeps its own schedule, each frame with some jitter);
  // far off (a stall, frames queued behind a slow render): from this one.
  const auto error = done_at - target_;
  if (error < lead_ && error > -lead_) {
    next_ = target_ + interval_ + error / 4;
  } else {
    next_ = done_at + interval_;
  }
  if (failure) std::rethrow_exception(failure);
}

// A thread other than 0: asleep until `lead_` before the target, spinning
// until `lead_` after it, the window moved on kRearms times, then blocked;
// done_ ends it at any point, expect() starts it over on the new target.
void TeamWarmer::keep_awake() {
  std::unique_lock lock(mutex_);
  std::uint64_t generation = generation_.load(std::memory_order_acquire);
  Steady::time_point target = target_;
  int rearms = 0;
  auto woken = [this, &generation] {
    return done_.load(std::memory_order_acquire) || generation_.load(std::memory_order_acquire) != generation;
  };
  for (;;) {
    if (done_.load(std::memory_order_acquire)) return;
    if (generation_.load(std::memory_order_acquire) != generation) {
      generation = generation_.load(std::memory_order_acquire);
      target = target_;
      rearms = 0;
    }
    if (Steady::now() < target - lead_) {
      wake_.wait_until(lock, target - lead_, woken);
      continue;  // done, a new target or the time to spin: looked at again
    }
    lock.unlock();
    spin(target + lead_, generation);
    lock.lock();
    if (woken()) continue;
    counters_.expired.fetch_add(1, std::memory_order_relaxed);
    if (rearms < kRearms) {
      ++rearms;
      target += interval_;
      continue;
    }
    counters_.parked.fetch_add(1, std::memory_order_relaxed);
    wake_.wait(lock, woken);
  }
}

void TeamWarmer::spin(Steady::time_point until, std::uint64_t generation) {
  counters_.spinning.fetch_add(1, std::memory_order_acq_rel);
  const auto from = Steady::now();
  auto now = from;
  for (unsigned round = 1; !done_.load(std::memory_order_acquire) &&
                           generation_.load(std::memory_order_relaxed) == generation && now < until;
       ++round) {
    // The flag at each pause, the clock every 32 (about a microsecond), and
    // every 8th time the CPU offered: on a machine short of CPUs thread 0
    // may be queued behind this one, and its frame with it.
    for (int k = 0; k < 32 && !done_.load(std::memory_order_acquire); ++k) STFX_PAUSE();
    if (round % 8 == 0) sched_yield();
    now = Steady::now();
  }
  counters_.spinning.fetch_sub(1, std::memory_order_acq_rel);
  counters_.spin_ns.fetch_add(nanoseconds(now - from), std::memory_order_relaxed);
}

}  // namespace stfx
