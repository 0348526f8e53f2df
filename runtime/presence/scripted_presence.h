// Scripted presence: visitors that follow keyframed tracks from the config,
// for rehearsals, demos and tests without a camera or an OSC sender.
#pragma once

#include <memory>
#include <vector>

#include "live/presence.h"
#include "presence/presence_settings.h"

namespace stfx {

// Each visitor is present from its first key's time to its last key's time
// (inclusive) at the linearly interpolated position, absent outside; its id is
// its index + 1. Only the first PresenceSnapshot::kMaxVisitors visitors are
// reported. Keys are expected as config_parse checks them (at least one, times
// increasing); a visitor without keys is never present.
std::unique_ptr<PresenceProvider> make_scripted_presence(std::vector<ScriptedVisitor> visitors);

}  // namespace stfx
