#include "control/reloader.h"

#include <sys/stat.h>

#include <chrono>
#include <thread>

namespace stfx {

FileStamp stamp_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec,
          static_cast<std::int64_t>(st.st_size)};
}

Reloader::Reloader(std::string path, FrameFormat format, Renderer& renderer, std::uint64_t memory_budget,
                   bool synchronous, std::function<Result<void>(Config&)> adjust, double delay)
    : path_(std::move(path)),
      format_(format),
      renderer_(renderer),
      memory_budget_(memory_budget),
      synchronous_(synchronous),
      adjust_(std::move(adjust)),
      delay_(delay) {}

Reloader::~Reloader() {
  if (job_.valid()) job_.wait();
}

ReloadOutcome Reloader::work(FileStamp stamp, bool forced) const {
  if (delay_ > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_));
  ReloadOutcome outcome;
  outcome.stamp = stamp;
  outcome.forced = forced;
  outcome.config = load_config(path_);
  if (outcome.config) {
    if (auto files = check_config_files(*outcome.config); !files) outcome.config = files.error();
  }
  if (outcome.config && adjust_) {
    if (auto adjusted = adjust_(*outcome.config); !adjusted) outcome.config = adjusted.error();
  }
  if (outcome.config) {
    auto piece = Piece::create(*outcome.config, format_, renderer_, memory_budget_);
    if (piece) {
      outcome.piece = std::move(piece.value());
    } else {
      outcome.config = piece.error();
    }
  }
  return outcome;
}

void Reloader::start(FileStamp stamp, bool forced) {
  if (busy()) return;
  if (synchronous_) {
    std::promise<ReloadOutcome> done;
    done.set_value(work(stamp, forced));
    job_ = done.get_future();
    return;
  }
  job_ = std::async(std::launch::async, [this, stamp, forced] { return work(stamp, forced); });
}

std::optional<ReloadOutcome> Reloader::take() {
  if (!job_.valid()) return std::nullopt;
  if (job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
  return job_.get();
}

}  // namespace stfx
