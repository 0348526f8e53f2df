// Source specs and the factory that opens them.
//
//   file:PATH[?loop=1&fps=25&format=qcif&yuv=176x144&size=WxH]
//   virtual:NAME[?size=640x360&fps=30&seed=1]     NAME: shapes | walker | noise
//
// A spec without a scheme is a file path. `size=` scales any source to that
// size (so a fallback matches its primary). Later issues add v4l2: and
// libcamera:. Every error is BadInput naming the spec and the problem.
//
// Ownership: every factory returns a unique_ptr the caller owns; a wrapper
// (make_fallback_source) takes ownership of the sources given to it.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "live/frame_source.h"

namespace stfx {

struct SourceSpec {
  std::string text;                                         // as given, for messages
  std::string scheme;                                       // "file", "virtual"
  std::string target;                                       // the path or the scene name
  std::vector<std::pair<std::string, std::string>> params;  // in order given

  [[nodiscard]] const std::string* param(const std::string& key) const;
};

Result<SourceSpec> parse_source_spec(const std::string& text);

struct SourceOpenOptions {
  // Deliver frames of exactly this size (scaled), e.g. a fallback matching its
  // primary; nullopt: the source's own size (or its spec's size=).
  std::optional<std::pair<int, int>> size;
};

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec, const SourceOpenOptions& options = {});

// Plays `primary` until it fails or ends, then `fallback` (opened up front to
// the primary's size by the caller), logging the switch once. Timestamps stay
// strictly increasing across the switch.
std::unique_ptr<FrameSource> make_fallback_source(std::unique_ptr<FrameSource> primary,
                                                  std::unique_ptr<FrameSource> fallback);

}  // namespace stfx
