#include "logging.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

namespace stfx {
namespace {

constexpr std::size_t kMaxTracked = 1024;  // distinct messages followed at once

// The message with every run of digits as '#': what "the same message" means.
std::string key_of(spdlog::level::level_enum level, spdlog::string_view_t text) {
  std::string key;
  key.reserve(text.size() + 2);
  key.push_back(static_cast<char>('0' + static_cast<int>(level)));
  bool in_digits = false;
  for (const char c : text) {
    const bool digit = std::isdigit(static_cast<unsigned char>(c)) != 0;
    if (digit && in_digits) continue;
    key.push_back(digit ? '#' : c);
    in_digits = digit;
  }
  return key;
}

}  // namespace

RateLimitedSink::RateLimitedSink(std::shared_ptr<spdlog::sinks::sink> target, std::chrono::milliseconds interval,
                                 int burst)
    : target_(std::move(target)), interval_(interval), burst_(burst < 1 ? 1 : burst) {}

RateLimitedSink::~RateLimitedSink() {
  try {
    const std::lock_guard<std::mutex> lock(mutex_);
    summarise(spdlog::log_clock::now(), true);
    target_->flush();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

void RateLimitedSink::forward(spdlog::level::level_enum level, spdlog::log_clock::time_point time,
                              const std::string& text) {
  spdlog::details::log_msg out(spdlog::source_loc{}, "stfx", level, text);
  out.time = time;
  target_->log(out);
}

void RateLimitedSink::summarise(spdlog::log_clock::time_point now, bool all) {
  for (auto it = entries_.begin(); it != entries_.end();) {
    Entry& e = it->second;
    const bool over = all || now - e.window_start >= interval_ || now < e.window_start;
    if (!over) {
      ++it;
      continue;
    }
    if (e.suppressed > 0) {
      const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(interval_).count();
      char tail[96];
      std::snprintf(tail, sizeof tail, " (suppressed %" PRId64 " time%s in the last %lld s)", e.suppressed,
                    e.suppressed == 1 ? "" : "s", static_cast<long long>(seconds));
      forward(e.level, now, e.last_text + tail);
    }
    it = entries_.erase(it);
  }
}

void RateLimitedSink::sink_it_(const spdlog::details::log_msg& msg) {
  const auto now = msg.time;
  summarise(now, false);
  std::string key = key_of(msg.level, msg.payload);
  auto found = entries_.find(key);
  if (found == entries_.end()) {
    if (entries_.size() < kMaxTracked) {
      Entry e;
      e.window_start = now;
      e.passed = 1;
      e.level = msg.level;
      entries_.emplace(std::move(key), std::move(e));
    }
    target_->log(msg);
    return;
  }
  Entry& e = found->second;
  if (e.passed < burst_) {
    ++e.passed;
    target_->log(msg);
    return;
  }
  ++e.suppressed;
  e.last_text.assign(msg.payload.data(), msg.payload.size());
}

void RateLimitedSink::flush_() {
  target_->flush();
}

void LastErrorSink::sink_it_(const spdlog::details::log_msg& msg) {
  if (msg.level < spdlog::level::warn || msg.level == spdlog::level::off) return;
  board_->note_error(std::string_view(msg.payload.data(), msg.payload.size()));
}

bool stderr_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  unsigned long long dev = 0;
  unsigned long long ino = 0;
  if (std::sscanf(stream, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (::fstat(STDERR_FILENO, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev && static_cast<unsigned long long>(st.st_ino) == ino;
}

void install_service_logging(const LoggingOptions& options) {
  std::shared_ptr<spdlog::sinks::sink> target;
  if (options.journal) {
    // The journal keeps level and time itself: the message alone.
    target = std::make_shared<spdlog::sinks::systemd_sink_mt>("stfx");
  } else {
    target = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    target->set_pattern("stfx: %l: %v");
  }
  std::vector<spdlog::sink_ptr> sinks;
  if (options.board != nullptr) sinks.push_back(std::make_shared<LastErrorSink>(options.board));
  sinks.push_back(std::make_shared<RateLimitedSink>(target, options.interval, options.burst));
  auto logger = std::make_shared<spdlog::logger>("stfx", sinks.begin(), sinks.end());
  logger->set_level(options.level);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(std::move(logger));
}

}  // namespace stfx
