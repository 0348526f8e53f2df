// The vocabulary every source folder shares: a parsed source spec and the
// options a source is opened with. The table of schemes (which folder opens
// which) is source_table.h; the factories are sources.h.
//
//   file:PATH[?loop=1&fps=25&format=qcif&yuv=176x144&size=WxH]
//   virtual:NAME[?size=640x360&fps=30&seed=1]     NAME: shapes | walker | noise
//   v4l2:/dev/videoN[?size=WxH&fps=F&format=yuyv|nv12|mjpeg|rgb24|bgr24|grey&buffers=N]
//   libcamera:ID[?size=WxH&fps=F&format=...]       (when built with libcamera)
//   faulty:INNER[?drop=P&delay-ms=D&error-every=K&unplug-at=F&replug-after=S&cycles=N&fault-seed=N]
//
// A spec without a scheme is a file path. `size=` scales any source to that
// size (so a fallback matches its primary). Every error is BadInput naming
// the spec and the problem.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/result.h"
#include "live/frame_source.h"  // what every source is

namespace stfx {

class Clock;

struct SourceSpec {
  std::string text;    // as given, for messages
  std::string scheme;  // a scheme of the table: "file", "virtual", "v4l2", "libcamera", "faulty"
  std::string target;  // the path, the scene name, the camera; faulty: the inner spec
  std::vector<std::pair<std::string, std::string>> params;  // in order given

  [[nodiscard]] const std::string* param(const std::string& key) const;
};

// Parses and checks a spec (its parameters' values included, so a bad spec
// fails when a config is read rather than when the source is opened).
Result<SourceSpec> parse_source_spec(const std::string& text);

struct SourceOpenOptions {
  // Deliver frames of exactly this size (scaled), e.g. a fallback matching its
  // primary; nullopt: the source's own size (or its spec's size=).
  std::optional<std::pair<int, int>> size;
  // The time base of live sources, the fault wrapper's delays and unplug
  // times, and the supervisor; nullptr: real time (a steady clock). Tests
  // give a VirtualClock so that hours of outages take milliseconds.
  Clock* clock = nullptr;
};

}  // namespace stfx
