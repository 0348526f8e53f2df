// FFmpeg's log, routed (ffmpeg_util.h): kept instead of printed.
#include <cstdarg>
#include <mutex>
#include <string>

#include "io/ffmpeg_util.h"

namespace stfx::io::ffmpeg {

namespace {

std::mutex g_mutex;
std::string g_last;  // guarded by g_mutex

extern "C" void keep_log_line(void* context, int level, const char* format, va_list arguments) {
  if (level > AV_LOG_ERROR) return;
  std::array<char, 1024> line{};
  int print_prefix = 1;
  av_log_format_line2(context, level, format, arguments, line.data(), static_cast<int>(line.size()), &print_prefix);
  std::string text(line.data());
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  // "[h264 @ 0x55d...] no frame!" -> "h264: no frame!": the address means nothing to a user.
  if (!text.empty() && text.front() == '[') {
    const std::size_t at = text.find(" @ ");
    const std::size_t close = text.find("] ");
    if (at != std::string::npos && close != std::string::npos && at < close) {
      text = text.substr(1, at - 1) + ": " + text.substr(close + 2);
    }
  }
  if (text.empty()) return;
  const std::lock_guard<std::mutex> lock(g_mutex);
  g_last = text;
}

}  // namespace

void quiet_logs() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(keep_log_line); });
}

std::string take_log() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (g_last.empty()) return "";
  std::string out = "; FFmpeg: " + g_last;
  g_last.clear();
  return out;
}

}  // namespace stfx::io::ffmpeg
