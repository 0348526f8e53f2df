// Shared by the tests that drive run_piece(): the software renderer a run
// samples through, sinks that record what the loop wrote (hashes, or whole
// pixels) and the presence factory of a piece with no visitors.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "control/run_loop.h"
#include "software/software_renderer.h"

namespace stfx::test {

// Run options whose renderer is this test's software renderer (one per
// process: every run's piece allocates its own buffer in it).
inline RunOptions software_run() {
  static SoftwareRenderer renderer;
  RunOptions options;
  options.renderer = &renderer;
  return options;
}

// Each frame's frame_hash(), in order.
class HashSink final : public FrameSink {
 public:
  Result<void> write(const Frame& frame) override {
    hashes.push_back(frame_hash(frame));
    return {};
  }
  Result<void> finish() override { return {}; }
  std::vector<std::uint64_t> hashes;
};

// Each frame's first plane, copied, in order.
class CopySink final : public FrameSink {
 public:
  Result<void> write(const Frame& frame) override {
    frames.push_back(frame.planes[0].pixels);
    return {};
  }
  Result<void> finish() override { return {}; }
  std::vector<std::vector<std::uint8_t>> frames;
};

inline Result<std::unique_ptr<PresenceProvider>> no_presence(const Config& /*config*/) {
  return std::unique_ptr<PresenceProvider>(std::make_unique<NoPresence>());
}

}  // namespace stfx::test
