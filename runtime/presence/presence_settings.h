// The presence module's settings, one struct per kind of visitor source
// ([presence.tracker], [presence.osc], [[presence.script]], docs/config.md):
// declared here, where the sources' interface lives (the OSC source itself is
// capture/osc/), and composed by control/config.h.
#pragma once

#include <string>
#include <vector>

namespace stfx {

struct TrackerConfig {
  double scale = 0.25;  // the frame is downscaled by this before background subtraction, 0.05..1
  int history =
      1500;  // MOG2 history in frames, 1..10000 (a still visitor fades into the background after about a tenth of it)
  double threshold = 16.0;  // MOG2 variance threshold, 1..1000
  double min_area = 0.002;  // smallest blob kept, as a fraction of the frame area, 0..1
  int max_visitors = 4;     // largest blobs kept, 1..16
  double smoothing = 0.5;   // position smoothing between frames, 0 (none) .. 0.99
};

struct OscConfig {
  int port = 7770;                    // UDP, 1..65535
  std::string address = "127.0.0.1";  // bind address: loopback unless opened on purpose
  double timeout = 1.0;               // a visitor not refreshed for this long is gone, seconds
};

// One scripted visitor: present from the first key to the last, at the
// linearly interpolated position; absent outside that time range.
struct ScriptedVisitor {
  struct Key {
    double at = 0.0;  // seconds since the run started
    double x = 0.5;
    double y = 0.5;
  };
  std::vector<Key> keys;  // at least one, times increasing
  double weight = 1.0;
};

}  // namespace stfx
