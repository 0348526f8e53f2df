// Logging of `stfx run` for months of unattended running (spdlog):
//  - to the journal (sd_journal_send, with priorities) when stderr is
//    connected to it ($JOURNAL_STREAM names stderr's device and inode, as
//    systemd sets it), else to stderr as "stfx: LEVEL: message";
//  - rate limited: the same message (digits ignored, so "frame 1234" and
//    "frame 1235" count as one) passes at most `burst` times per `interval`;
//    the rest are counted and summed up as "MESSAGE (suppressed K times in
//    the last N s)" once the interval is over (at the next message, or at
//    flush/exit);
//  - every warning and error also becomes the status board's "last error"
//    (before the rate limit, so its time is that of the latest one).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

#include <spdlog/sinks/base_sink.h>

#include "control/status_board.h"

namespace stfx {

// Passes messages on to `target` under the rate limit above. Time is the
// message's own timestamp (log_msg::time), so tests drive it with made-up
// times.
class RateLimitedSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  RateLimitedSink(std::shared_ptr<spdlog::sinks::sink> target, std::chrono::milliseconds interval, int burst);
  ~RateLimitedSink() override;
  RateLimitedSink(const RateLimitedSink&) = delete;
  RateLimitedSink& operator=(const RateLimitedSink&) = delete;

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override;

 private:
  struct Entry {
    spdlog::log_clock::time_point window_start;
    int passed = 0;
    std::int64_t suppressed = 0;
    spdlog::level::level_enum level = spdlog::level::info;
    std::string last_text;  // the latest suppressed message, for the summary
  };
  // Summaries of the windows that ended by `now` (all of them when `all`).
  void summarise(spdlog::log_clock::time_point now, bool all);
  void forward(spdlog::level::level_enum level, spdlog::log_clock::time_point time, const std::string& text);

  std::shared_ptr<spdlog::sinks::sink> target_;
  std::chrono::milliseconds interval_;
  int burst_;
  std::unordered_map<std::string, Entry> entries_;
};

// Every warning and error, as the board's last error.
class LastErrorSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit LastErrorSink(std::shared_ptr<StatusBoard> board) : board_(std::move(board)) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override {}

 private:
  std::shared_ptr<StatusBoard> board_;
};

// True when stderr is the journal's stream ($JOURNAL_STREAM = "DEV:INODE" of fd 2).
bool stderr_is_journal();

struct LoggingOptions {
  bool journal = false;  // sd_journal_send instead of stderr
  std::chrono::milliseconds interval{10000};
  int burst = 3;
  std::shared_ptr<StatusBoard> board;  // nullptr: no last error kept
  spdlog::level::level_enum level = spdlog::level::info;
};

// Makes spdlog's default logger the one above.
void install_service_logging(const LoggingOptions& options);

}  // namespace stfx
