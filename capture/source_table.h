// The ordered table of source schemes, one folder each (as the renderers'
// backends/renderer_table.h): what each scheme's target is called, how its
// parameters are checked, how it opens, and whether it is a live camera
// (opened under the supervisor, supervisor.h).
//
// Ownership: every opener returns a unique_ptr the caller owns.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "live/frame_source.h"
#include "source_spec.h"

namespace stfx::capture {

class LiveOpener;

struct SourceEntry {
  const char* scheme;          // "file", "virtual", ...
  const char* missing_target;  // the error when nothing follows "scheme:"
  // The target is itself a spec with the scheme's own parameters mixed in
  // (faulty:INNER?...), parsed by the spec parser; false: TARGET?PARAMS.
  bool wraps_a_spec;
  // Checks the parameters' values at parse time (null: none to check).
  Result<void> (*check)(const SourceSpec& spec);
  Result<std::unique_ptr<FrameSource>> (*open)(const SourceSpec& spec, const SourceOpenOptions& options);
  // A camera: how the supervisor (re)opens it; null: not live.
  Result<std::unique_ptr<LiveOpener>> (*live_opener)(const SourceSpec& spec, Clock& clock);
};

// The explicit, ordered table.
const std::vector<SourceEntry>& source_table();

// The entry of `scheme`, or nullptr.
const SourceEntry* find_source(std::string_view scheme);

// "file:, virtual:, v4l2:, libcamera:, faulty:" for messages.
std::string known_schemes();

}  // namespace stfx::capture
