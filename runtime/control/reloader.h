// Reloading an edited piece without stalling the frames: the config is read,
// checked and built into a Piece on a worker thread while the run loop keeps
// showing frames; the loop swaps it in at a frame boundary
// (run_loop.cpp). A config of 20k scenes then never freezes the output nor
// starves the watchdog. Under the virtual clock the work is done at once, on
// the frame thread, so that replays stay bit-identical.
//
// Ownership: take() transfers the built Piece (a unique_ptr) to the caller.
// The renderer is borrowed; building a piece never calls it (piece.h), so a
// GPU context that belongs to the frame thread is only used there.
#pragma once

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "control/config.h"
#include "control/piece.h"
#include "core/result.h"
#include "stv/frame.h"

namespace stfx {

class Renderer;

// A config file's identity for change detection (mtime and size).
struct FileStamp {
  std::int64_t mtime_ns = -1;
  std::int64_t size = -1;
  bool operator==(const FileStamp&) const = default;
};

FileStamp stamp_of(const std::string& path);

struct ReloadOutcome {
  FileStamp stamp;      // of the file that was read
  bool forced = false;  // SIGHUP, not an edit
  // The checked config and its piece, or the reason the edit is rejected.
  Result<Config> config = Config{};
  std::unique_ptr<Piece> piece;
};

class Reloader {
 public:
  // `delay`: seconds the worker waits before reading (tests of a slow reload).
  // `adjust`: applied to each config read (the command line's overrides), may be null.
  Reloader(std::string path, FrameFormat format, Renderer& renderer, std::uint64_t memory_budget, bool synchronous,
           std::function<Result<void>(Config&)> adjust = {}, double delay = 0.0);
  ~Reloader();  // waits for a job under way
  Reloader(const Reloader&) = delete;
  Reloader& operator=(const Reloader&) = delete;

  [[nodiscard]] bool busy() const { return job_.valid(); }
  // Starts reading the file (stamped `stamp`); ignored while busy().
  void start(FileStamp stamp, bool forced);
  // The finished job, or nullopt while none is finished.
  std::optional<ReloadOutcome> take();

 private:
  ReloadOutcome work(FileStamp stamp, bool forced) const;

  std::string path_;
  FrameFormat format_;
  Renderer& renderer_;
  std::uint64_t memory_budget_;
  bool synchronous_;
  std::function<Result<void>(Config&)> adjust_;
  double delay_;
  std::future<ReloadOutcome> job_;
};

}  // namespace stfx
