#include "faulty/faulty_source.h"

#include <linux/videodev2.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <random>
#include <string_view>
#include <utility>

#include "sources.h"
#include "spec_params.h"
#include "v4l2/v4l2_source.h"

namespace stfx::capture {

namespace {

constexpr std::array<std::string_view, 7> kFaultKeys{"drop",         "delay-ms", "error-every", "unplug-at",
                                                     "replug-after", "cycles",   "fault-seed"};

}  // namespace

// The schedule and counters one faulty: spec shares between its opener, its
// device layer and every source it opens.
class FaultState {
 public:
  FaultState(FaultPlan plan, Clock& clock, std::string what)
      : plan_(plan), clock_(clock), what_(std::move(what)), random_(plan.seed) {}

  bool unplugged() {
    if (unplugged_ && plan_.replug_after >= 0 && clock_.now() >= unplugged_at_ + plan_.replug_after) {
      unplugged_ = false;
      frames_since_plug_ = 0;
      ++counters_.replugs;
      spdlog::debug("faulty: {} plugged back in (rehearsal {})", what_, counters_.replugs);
    }
    return unplugged_;
  }

  void delivered() {
    ++counters_.frames;
    ++frames_since_plug_;
    if (plan_.unplug_at != 0 && !unplugged_ && frames_since_plug_ >= plan_.unplug_at &&
        (plan_.cycles == 0 || counters_.unplugs < plan_.cycles)) {
      unplugged_ = true;
      unplugged_at_ = clock_.now();
      ++counters_.unplugs;
      spdlog::debug("faulty: {} unplugged after {} frames (rehearsal {})", what_, frames_since_plug_,
                    counters_.unplugs);
    }
  }

  bool drop() {
    if (plan_.drop <= 0) return false;
    if (std::uniform_real_distribution<double>(0.0, 1.0)(random_) >= plan_.drop) return false;
    ++counters_.dropped;
    return true;
  }

  bool error_due() {
    if (plan_.error_every == 0) return false;
    if (++reads_ % plan_.error_every != 0) return false;
    ++counters_.errors;
    return true;
  }

  [[nodiscard]] const FaultPlan& plan() const { return plan_; }
  [[nodiscard]] const FaultCounters& counters() const { return counters_; }
  [[nodiscard]] const std::string& what() const { return what_; }

 private:
  FaultPlan plan_;
  Clock& clock_;
  std::string what_;
  std::mt19937_64 random_;
  bool unplugged_ = false;
  double unplugged_at_ = 0;
  std::uint64_t frames_since_plug_ = 0;
  std::uint64_t reads_ = 0;
  FaultCounters counters_;
};

namespace {

class FaultyLayer final : public v4l2::DeviceLayer {
 public:
  FaultyLayer(std::shared_ptr<v4l2::DeviceLayer> inner, std::shared_ptr<FaultState> state)
      : inner_(std::move(inner)), state_(std::move(state)) {}

  int open(const std::string& path, int flags) override {
    if (state_->unplugged()) {
      errno = ENOENT;
      return -1;
    }
    return inner_->open(path, flags);
  }
  int close(int fd) override { return inner_->close(fd); }
  int ioctl(int fd, unsigned long request, void* argument) override {
    if (state_->unplugged()) {
      errno = ENODEV;
      return -1;
    }
    const int result = inner_->ioctl(fd, request, argument);
    if (result == 0 && request == VIDIOC_DQBUF && state_->error_due()) {
      static_cast<v4l2_buffer*>(argument)->flags |= V4L2_BUF_FLAG_ERROR;
    }
    return result;
  }
  int poll(struct pollfd* fds, nfds_t count, int timeout_ms) override {
    if (state_->unplugged()) {
      for (nfds_t k = 0; k < count; ++k) fds[k].revents = POLLERR | POLLHUP | POLLPRI;
      return static_cast<int>(count);
    }
    return inner_->poll(fds, count, timeout_ms);
  }
  void* mmap(std::size_t length, int protection, int flags, int fd, off_t offset) override {
    if (state_->unplugged()) {
      errno = ENODEV;
      return MAP_FAILED;
    }
    return inner_->mmap(length, protection, flags, fd, offset);
  }
  int munmap(void* address, std::size_t length) override { return inner_->munmap(address, length); }
  bool exists(const std::string& path) override { return !state_->unplugged() && inner_->exists(path); }
  std::vector<std::string> nodes() override { return inner_->nodes(); }
  [[nodiscard]] std::string name() const override { return "faulty " + inner_->name(); }
  Clock& clock() override { return inner_->clock(); }

 private:
  std::shared_ptr<v4l2::DeviceLayer> inner_;
  std::shared_ptr<FaultState> state_;
};

// A file or virtual source delivered like a camera: at its own rate on the
// clock, waiting no longer than the read's deadline.
class PacedAdapter final : public LiveSource {
 public:
  PacedAdapter(std::unique_ptr<FrameSource> inner, Clock& clock) : inner_(std::move(inner)), clock_(clock) {
    info_ = inner_->info();
    info_.live = true;
  }

  [[nodiscard]] const SourceInfo& info() const override { return info_; }

  ReadStatus read(Frame& frame, double& timestamp, double timeout, std::string& why) override {
    const double now = clock_.now();
    const double interval = 1.0 / info_.fps;
    if (!started_) {
      start_ = now;
      started_ = true;
    }
    double due = start_ + static_cast<double>(index_) * interval;
    if (due < now - 1.0) {  // fell behind (nobody read for a while): no burst of old frames
      start_ = now - static_cast<double>(index_) * interval;
      due = now;
    }
    if (due > now + timeout) {
      clock_.wait_until(now + timeout);
      why = info_.description + ": no frame within " + rate_text(timeout) + " s";
      return ReadStatus::Timeout;
    }
    clock_.wait_until(due);
    const double stamp = static_cast<double>(index_) * interval;
    ++index_;
    double inner_timestamp = 0;
    auto got = inner_->next(frame, inner_timestamp);
    if (!got) {
      why = got.error().message;
      return ReadStatus::Transient;
    }
    if (!*got) {
      why = info_.description + ": ended";
      return ReadStatus::Gone;
    }
    timestamp = stamp;
    return ReadStatus::Frame;
  }

 protected:
  [[nodiscard]] double now() const override { return clock_.now(); }

 private:
  std::unique_ptr<FrameSource> inner_;
  Clock& clock_;
  SourceInfo info_;
  bool started_ = false;
  double start_ = 0;
  std::uint64_t index_ = 0;
};

class FaultySource final : public LiveSource, public DmabufSource {
 public:
  FaultySource(std::unique_ptr<LiveSource> inner, std::shared_ptr<FaultState> state, bool device_level, Clock& clock)
      : inner_(std::move(inner)), state_(std::move(state)), device_level_(device_level), clock_(clock) {
    info_ = inner_->info();
    info_.live = true;
    info_.description = "faulty " + info_.description;
  }

  [[nodiscard]] const SourceInfo& info() const override { return info_; }

  ReadStatus read(Frame& frame, double& timestamp, double timeout, std::string& why) override {
    // A V4L2 inner meets its unplug in the device layer; any other is told here.
    if (!device_level_ && state_->unplugged()) {
      why = "faulty: " + state_->what() + " unplugged (a rehearsal)";
      return ReadStatus::Gone;
    }
    const double deadline = clock_.now() + std::max(0.0, timeout);
    for (;;) {
      if (!device_level_ && state_->error_due()) {
        why = "faulty: an injected error (frame " + std::to_string(state_->counters().frames + 1) + ")";
        return ReadStatus::Transient;
      }
      const ReadStatus status = inner_->read(frame, timestamp, std::max(0.0, deadline - clock_.now()), why);
      if (status != ReadStatus::Frame) return status;
      if (state_->drop()) {
        if (clock_.now() >= deadline) {
          why = "faulty: " + state_->what() + ": every frame dropped for " + rate_text(timeout) + " s";
          return ReadStatus::Timeout;
        }
        continue;
      }
      const double delay = state_->plan().delay_ms / 1000.0;
      if (delay > 0) {
        const double due = clock_.now() + delay;
        if (due > deadline) {
          clock_.wait_until(deadline);
          why = "faulty: " + state_->what() + ": a frame delayed past the deadline";
          return ReadStatus::Timeout;
        }
        clock_.wait_until(due);
      }
      state_->delivered();
      return ReadStatus::Frame;
    }
  }

  bool enable_dmabuf(std::string& why) override {
    auto* inner = dynamic_cast<DmabufSource*>(inner_.get());
    if (inner == nullptr) {
      why = inner_->info().description + ": no DMABUF export";
      return false;
    }
    return inner->enable_dmabuf(why);
  }
  [[nodiscard]] const DmabufFrame* current_dmabuf() const override {
    const auto* inner = dynamic_cast<const DmabufSource*>(inner_.get());
    return inner == nullptr ? nullptr : inner->current_dmabuf();
  }

 protected:
  [[nodiscard]] double now() const override { return clock_.now(); }

 private:
  std::unique_ptr<LiveSource> inner_;
  std::shared_ptr<FaultState> state_;
  bool device_level_;
  Clock& clock_;
  SourceInfo info_;
};

class FaultyOpener final : public LiveOpener {
 public:
  FaultyOpener(SourceSpec spec, SourceSpec inner, std::shared_ptr<FaultState> state,
               std::unique_ptr<LiveOpener> inner_opener, bool device_level, Clock& clock)
      : spec_(std::move(spec)),
        inner_(std::move(inner)),
        state_(std::move(state)),
        inner_opener_(std::move(inner_opener)),
        device_level_(device_level),
        clock_(clock) {}

  Result<std::unique_ptr<LiveSource>> open(const SourceOpenOptions& options, bool& absent) override {
    absent = false;
    if (!device_level_ && state_->unplugged()) {
      absent = true;
      return internal_error("faulty: " + inner_.text + " is unplugged (a rehearsal)");
    }
    std::unique_ptr<LiveSource> source;
    if (inner_opener_) {
      auto opened = inner_opener_->open(options, absent);
      if (!opened) return opened.error();
      source = std::move(*opened);
    } else {
      SourceOpenOptions inner_options = options;
      inner_options.clock = &clock_;
      auto opened = open_source(inner_.text, inner_options);
      if (!opened) return opened.error();
      source = std::make_unique<PacedAdapter>(std::move(*opened), clock_);
    }
    return std::unique_ptr<LiveSource>(
        std::make_unique<FaultySource>(std::move(source), state_, device_level_, clock_));
  }

  std::optional<bool> present() override {
    if (device_level_) return inner_opener_->present();
    if (state_->unplugged()) return false;
    return inner_opener_ ? inner_opener_->present() : std::optional<bool>(true);
  }

  [[nodiscard]] const std::string& spec() const override { return spec_.text; }
  [[nodiscard]] const FaultCounters& counters() const { return state_->counters(); }

 private:
  SourceSpec spec_;
  SourceSpec inner_;
  std::shared_ptr<FaultState> state_;
  std::unique_ptr<LiveOpener> inner_opener_;
  bool device_level_;
  Clock& clock_;
};

}  // namespace

bool is_fault_key(const std::string& key) {
  return std::find(kFaultKeys.begin(), kFaultKeys.end(), key) != kFaultKeys.end();
}

Result<FaultPlan> fault_plan(const SourceSpec& spec) {
  FaultPlan plan;
  auto drop = number_param(spec, "drop", 0.0, 1.0);
  if (!drop) return drop.error();
  plan.drop = drop->value_or(0.0);
  auto delay = number_param(spec, "delay-ms", 0.0, 60000.0);
  if (!delay) return delay.error();
  plan.delay_ms = delay->value_or(0.0);
  auto error_every = count_param(spec, "error-every");
  if (!error_every) return error_every.error();
  plan.error_every = error_every->value_or(0);
  auto unplug_at = count_param(spec, "unplug-at");
  if (!unplug_at) return unplug_at.error();
  plan.unplug_at = unplug_at->value_or(0);
  auto replug = number_param(spec, "replug-after", 0.0, 86400.0);
  if (!replug) return replug.error();
  plan.replug_after = replug->value_or(-1.0);
  if (*replug && plan.unplug_at == 0) return spec_error(spec, "replug-after= needs unplug-at=");
  auto cycles = count_param(spec, "cycles");
  if (!cycles) return cycles.error();
  plan.cycles = cycles->value_or(1);
  if (*cycles && plan.unplug_at == 0) return spec_error(spec, "cycles= needs unplug-at=");
  auto seed = count_param(spec, "fault-seed");
  if (!seed) return seed.error();
  plan.seed = seed->value_or(1);
  return plan;
}

Result<std::unique_ptr<LiveOpener>> make_faulty_opener(const SourceSpec& spec, Clock& clock) {
  auto plan = fault_plan(spec);
  if (!plan) return plan.error();
  auto inner = parse_source_spec(spec.target);
  if (!inner) return inner.error();
  auto state = std::make_shared<FaultState>(*plan, clock, inner->text);
  std::unique_ptr<LiveOpener> inner_opener;
  bool device_level = false;
  if (inner->scheme == "v4l2") {
    device_level = true;
    inner_opener = make_v4l2_opener(*inner, std::make_shared<FaultyLayer>(v4l2::current_device_layer(), state));
  } else if (is_live_spec(inner->text)) {
    auto opened = make_live_opener(*inner, clock);
    if (!opened) return opened.error();
    inner_opener = std::move(*opened);
  }
  return std::unique_ptr<LiveOpener>(std::make_unique<FaultyOpener>(spec, std::move(*inner), std::move(state),
                                                                    std::move(inner_opener), device_level, clock));
}

Result<std::unique_ptr<FrameSource>> open_faulty_source(const SourceSpec& spec, const SourceOpenOptions& options) {
  Clock& clock = options.clock != nullptr ? *options.clock : real_clock();
  auto opener = make_faulty_opener(spec, clock);
  if (!opener) return opener.error();
  bool absent = false;
  auto source = (*opener)->open(options, absent);
  if (!source) return source.error();
  return std::unique_ptr<FrameSource>(std::move(*source));
}

const FaultCounters* fault_counters(const LiveOpener& opener) {
  const auto* faulty = dynamic_cast<const FaultyOpener*>(&opener);
  return faulty == nullptr ? nullptr : &faulty->counters();
}

}  // namespace stfx::capture
