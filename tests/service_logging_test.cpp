// Logging for months of unattended running (service/logging.h): the rate
// limit on a made-up clock (each message's own time), the digits-blind
// notion of "the same message", the summary of what was suppressed, the
// bound on what is tracked; the last error on the status board; and telling
// whether stderr is the journal from $JOURNAL_STREAM.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/details/log_msg.h>
#include <spdlog/sinks/base_sink.h>

#include "control/status_board.h"
#include "logging.h"

namespace stfx {
namespace {

using namespace std::chrono_literals;

// Keeps "LEVEL|payload" of every message it is given.
class ListSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::vector<std::string> lines;

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    lines.push_back(std::string(spdlog::level::to_string_view(msg.level).data()) + "|" +
                    std::string(msg.payload.data(), msg.payload.size()));
  }
  void flush_() override {}
};

class RateLimit : public testing::Test {
 protected:
  void log(double seconds, const std::string& text, spdlog::level::level_enum level = spdlog::level::warn) {
    spdlog::details::log_msg msg(spdlog::source_loc{}, "stfx", level, text);
    msg.time = t0_ + std::chrono::duration_cast<spdlog::log_clock::duration>(std::chrono::duration<double>(seconds));
    limited_->log(msg);
  }
  std::shared_ptr<ListSink> target_ = std::make_shared<ListSink>();
  std::unique_ptr<RateLimitedSink> limited_ = std::make_unique<RateLimitedSink>(target_, 10s, 2);
  spdlog::log_clock::time_point t0_ = spdlog::log_clock::time_point{} + std::chrono::hours(24 * 365 * 50);
};

TEST_F(RateLimit, TheSameMessagePassesBurstTimesPerIntervalThenASummary) {
  for (int k = 0; k < 100; ++k) log(k * 0.05, "source: read failed");  // 5 s of a flood
  ASSERT_EQ(target_->lines.size(), 2U);
  EXPECT_EQ(target_->lines[0], "warning|source: read failed");
  EXPECT_EQ(target_->lines[1], "warning|source: read failed");
  // The window ends at 10 s: the next message brings the summary first.
  log(10.5, "source: read failed");
  ASSERT_EQ(target_->lines.size(), 4U);
  EXPECT_EQ(target_->lines[2], "warning|source: read failed (suppressed 98 times in the last 10 s)");
  EXPECT_EQ(target_->lines[3], "warning|source: read failed");
}

TEST_F(RateLimit, DigitsDoNotMakeAMessageNew) {
  for (int k = 0; k < 50; ++k)
    log(k * 0.1, "frame " + std::to_string(1000 + k) + " late by " + std::to_string(k) + " ms");
  ASSERT_EQ(target_->lines.size(), 2U);
  EXPECT_EQ(target_->lines[1], "warning|frame 1001 late by 1 ms");
  log(11.0, "something else");
  ASSERT_EQ(target_->lines.size(), 4U);
  // The summary quotes the latest suppressed one.
  EXPECT_EQ(target_->lines[2], "warning|frame 1049 late by 49 ms (suppressed 48 times in the last 10 s)");
  EXPECT_EQ(target_->lines[3], "warning|something else");
}

TEST_F(RateLimit, DifferentMessagesAndLevelsAreCountedApart) {
  for (int k = 0; k < 5; ++k) {
    log(k, "a");
    log(k, "b");
    log(k, "a", spdlog::level::err);
  }
  EXPECT_EQ(target_->lines,
            (std::vector<std::string>{"warning|a", "warning|b", "error|a", "warning|a", "warning|b", "error|a"}));
}

TEST_F(RateLimit, AQuietIntervalStartsAfresh) {
  log(0, "reloaded piece.toml", spdlog::level::info);
  log(3, "reloaded piece.toml", spdlog::level::info);
  log(13, "reloaded piece.toml", spdlog::level::info);
  log(30, "reloaded piece.toml", spdlog::level::info);
  EXPECT_EQ(target_->lines.size(), 4U) << "nothing suppressed, nothing summed up";
}

TEST_F(RateLimit, PendingSummariesComeOutAtTheEnd) {
  for (int k = 0; k < 7; ++k) log(k * 0.1, "camera gone");
  limited_.reset();  // the process exits: the count is not lost
  ASSERT_EQ(target_->lines.size(), 3U);
  EXPECT_EQ(target_->lines[2], "warning|camera gone (suppressed 5 times in the last 10 s)");
}

TEST_F(RateLimit, ATimeGoingBackwardsStartsANewWindow) {
  for (int k = 0; k < 4; ++k) log(100 + k * 0.1, "x");
  log(50, "x");  // the wall clock was set back
  ASSERT_EQ(target_->lines.size(), 4U);
  EXPECT_EQ(target_->lines[2], "warning|x (suppressed 2 times in the last 10 s)");
  EXPECT_EQ(target_->lines[3], "warning|x");
}

TEST_F(RateLimit, ManyDistinctMessagesStayBounded) {
  // More distinct messages than are tracked: all pass (none is lost), the
  // memory stays bounded.
  for (int k = 0; k < 3000; ++k)
    log(0.001 * k, "distinct message " + std::string(1, static_cast<char>('a' + k % 26)) +
                       std::string(static_cast<std::size_t>(k / 26 + 1), 'z'));
  EXPECT_EQ(target_->lines.size(), 3000U);
}

TEST(LastError, WarningsAndErrorsBecomeTheBoardsLastError) {
  auto board = std::make_shared<StatusBoard>();
  LastErrorSink sink(board);
  auto send = [&sink](spdlog::level::level_enum level, const char* text) {
    sink.log(spdlog::details::log_msg(spdlog::source_loc{}, "stfx", level, text));
  };
  send(spdlog::level::info, "reloaded");
  EXPECT_EQ(board->read().last_error_uptime, -1.0);
  send(spdlog::level::warn, "reload rejected: piece.toml:3:1: buffer.frams: unknown key");
  StatusSnapshot s = board->read();
  EXPECT_EQ(s.last_error, "reload rejected: piece.toml:3:1: buffer.frams: unknown key");
  EXPECT_GE(s.last_error_uptime, 0.0);
  send(spdlog::level::err, "source gone");
  send(spdlog::level::debug, "noise");
  EXPECT_EQ(board->read().last_error, "source gone");
}

TEST(Journal, StderrIsTheJournalOnlyWhenJournalStreamNamesIt) {
  struct stat st {};
  ASSERT_EQ(::fstat(STDERR_FILENO, &st), 0);
  const std::string mine = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  const char* saved = std::getenv("JOURNAL_STREAM");
  const std::string keep = saved != nullptr ? saved : "";
  ::unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(stderr_is_journal());
  ::setenv("JOURNAL_STREAM", mine.c_str(), 1);
  EXPECT_TRUE(stderr_is_journal());
  ::setenv("JOURNAL_STREAM", (std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1)).c_str(), 1);
  EXPECT_FALSE(stderr_is_journal()) << "stderr redirected elsewhere: not the journal";
  ::setenv("JOURNAL_STREAM", "garbage", 1);
  EXPECT_FALSE(stderr_is_journal());
  if (saved != nullptr) {
    ::setenv("JOURNAL_STREAM", keep.c_str(), 1);
  } else {
    ::unsetenv("JOURNAL_STREAM");
  }
}

}  // namespace
}  // namespace stfx
