// The effective configuration of a piece (`stfx run CONFIG`): plain values
// with their defaults. config_parse.cpp reads it from TOML (toml++), checking
// every key, type and range against the schema of docs/config.md, and
// config_dump.cpp writes it back as TOML with every default filled in.
//
// Units: times in seconds, ages and delays in frames of the rolling buffer
// (0 = the newest frame), positions and sizes on the frame normalised to
// [0, 1] (x left to right, y top to bottom) so a piece runs on any source size.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"

namespace stfx {

// ---- sources ---------------------------------------------------------------

struct SourceConfig {
  std::string spec = "virtual:shapes?size=640x360&fps=30";  // the embedded default
  std::string fallback;                                     // empty: none
};

struct BufferConfig {
  int frames = 120;     // capacity of the rolling STV, 2..4096
  int step = 1;         // keep every step-th input frame, 1..1000
  bool prefill = true;  // fill the whole buffer with the first frame
};

struct RenderConfig {
  int threads = 0;                       // 0: every core
  std::string interpolation = "linear";  // nearest | linear | cubic (planes)
  // Seconds before a frame is expected that the worker threads are woken to
  // wait for it spinning (and after which they give up), 0..0.1; 0: off.
  // Only with the real clock and more than one thread (control/team_warmer.h).
  double prewarm = 0.002;
};

struct OutputConfig {
  std::string status_file;  // empty: the status line goes to stderr
};

// ---- presence (Liquid Time) -----------------------------------------------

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

struct PresenceConfig {
  std::string mode = "none";  // none | tracker | osc | script
  TrackerConfig tracker;
  OscConfig osc;
  std::vector<ScriptedVisitor> script;
};

// ---- effects ---------------------------------------------------------------

// A sampling plane in (x, y, age): origin is the point at the output's top-left
// corner, u spans the output's full width and v its full height. The frame
// itself is origin (0, 0, age), u (1, 0, 0), v (0, 1, 0). The short form
// { age, tilt_x, tilt_y } is the plane through age `age` at the centre whose
// age grows by tilt_x across the width and tilt_y down the height.
struct PlaneConfig {
  std::array<double, 3> origin{0.0, 0.0, 0.0};
  std::array<double, 3> u{1.0, 0.0, 0.0};
  std::array<double, 3> v{0.0, 1.0, 0.0};
  // The short form's values when it was used (kept for animation and dump).
  bool short_form = true;
  double age = 0.0;
  double tilt_x = 0.0;
  double tilt_y = 0.0;
};

struct PlanesConfig {
  std::string mode = "fixed";  // fixed (front only) | explicit | parallel | interpolate
  PlaneConfig front;
  PlaneConfig back;
  std::vector<PlaneConfig> planes;  // explicit: cycled one per output frame; interpolate: piecewise through them
  int slices = 60;                  // output frames per sweep (parallel, interpolate), 1..100000
  double step = 1.0;                // parallel: age step between slices along the normal
  std::string axes = "linear";      // linear | slerp (interpolate)
  bool constrain = false;           // interpolate: keep every slice's t extent (--constrain-z)
  std::string cycle = "loop";       // loop | ping-pong
};

struct TimeMapConfig {
  std::string image;  // a map image (8/16-bit or float); empty: the generator
  // Where the config names the image ("FILE:LINE:COLUMN: scene[0].time_map.image"),
  // for check_config_files(); not a setting (not dumped).
  std::string image_place;
  std::string generator = "horizontal";  // horizontal | vertical | radial | noise | slit-scan
  std::string polarity =
      "black-oldest";   // black-oldest (TouchDesigner) | white-oldest | grey-now (After Effects: 128 = no shift)
  double depth = -1.0;  // frames a full-scale value delays; < 0: the buffer's capacity - 1
  double gain = 1.0;    // delay = gain * mapped + offset, in frames
  double offset = 0.0;
  bool invert = false;
  std::string fit = "stretch";  // stretch | centre (when the map's size differs from the frame's)
  int shutter = 1;              // temporal box filter over this many frames, 1..64
  double noise_scale = 0.1;     // noise: feature size as a fraction of the width, 0.001..1
  std::uint32_t seed = 1;       // noise
  int slit_width = 4;           // slit-scan: pixels per one-frame step, 1..4096
};

struct LiquidConfig {
  double depth = 60.0;             // frames a visitor pushes the image into the past, 0..buffer-1
  double radius = 0.15;            // of the frame width, 0..1
  std::string falloff = "smooth";  // smooth | linear | gaussian
  double attack = 0.3;             // time constant of sinking under a visitor, seconds, 0..60
  double relax = 2.0;              // time constant of healing once the visitor left, seconds, 0.01..600
  double diffusion = 0.0;          // spreading of the delay field per second, 0..1
  double ripple = 0.0;             // strength of pond-like waves, 0..1
  int field_divisor = 8;           // the delay field runs at 1/divisor of the frame size, 1..64
  int shutter = 1;                 // as the time map's
};

struct EaseTrack {                          // a parameter animated by keyframes
  std::string param;                        // "front.tilt_x", "gain", "depth", ...
  std::vector<std::array<double, 2>> keys;  // [seconds since the scene started, value], times increasing
  std::string ease = "in-out";              // linear | in | out | in-out | step
  std::string repeat = "hold";              // hold | loop | ping-pong
};

struct SceneConfig {
  std::string name;
  std::string effect = "passthrough";  // passthrough | planes | time-map | liquid-time
  double duration = 30.0;              // seconds, > 0
  double transition = 1.0;             // crossfade into the next scene, seconds, 0..duration
  PlanesConfig planes;
  TimeMapConfig time_map;
  LiquidConfig liquid;
  std::vector<EaseTrack> animate;
};

struct PlaylistConfig {
  std::string order = "sequence";  // sequence | shuffle (seeded: the same every run)
  bool loop = true;                // false: stay on the last scene
  std::uint32_t seed = 1;
};

struct ScheduleConfig {
  // Opening hours "HH:MM-HH:MM" (local time), any number; empty: always open.
  std::vector<std::string> open;
  std::vector<std::string> days;  // mon..sun; empty: every day
  std::string idle = "black";     // outside opening hours: black or a scene name
};

struct ClockConfig {
  // The local date and time the virtual clock starts at ("2026-12-13T09:59:30"),
  // for replays and tests of the schedule; empty: the wall clock at start.
  std::string virtual_start;
};

// ---- the technicians' status page -----------------------------------------

struct StatusConfig {
  // "HOST:PORT", "[IPV6]:PORT" or "PORT" (on 127.0.0.1); HOST may be
  // "localhost" or "*" (every interface); port 0: any free one (logged).
  // Empty: no status page.
  std::string listen;
  // Asked of every request as ?token=... or "Authorization: Bearer ...";
  // required when `listen` is not a loopback address. Empty: none (loopback only).
  std::string token;
};

// A parsed `listen`: a numeric host (IPv4 dotted or IPv6) and a port.
struct ListenAddress {
  std::string host;  // "127.0.0.1", "0.0.0.0", "::1", ...
  int port = 0;      // 0..65535
  bool ipv6 = false;
  bool loopback = true;  // 127.0.0.0/8 or ::1
};
// BadInput with the problem (no file position) for a malformed one.
Result<ListenAddress> parse_listen_address(const std::string& text);
inline constexpr std::size_t kMinStatusTokenLength = 16;

struct Config {
  std::string path;  // the file it came from (for messages and hot reload)
  SourceConfig source;
  BufferConfig buffer;
  RenderConfig render;
  OutputConfig output;
  PresenceConfig presence;
  std::vector<SceneConfig> scenes;  // at least one
  PlaylistConfig playlist;
  ScheduleConfig schedule;
  ClockConfig clock;
  StatusConfig status;
};

// Parameters an EaseTrack may name, per effect (config_parse checks them).
std::vector<std::string> animatable_params(const std::string& effect);

// Reads and validates a config file. Errors are BadInput and one line:
// "FILE:LINE:COLUMN: KEY.PATH: problem (expected ...)".
Result<Config> load_config(const std::string& path);

// Every file the config names that must exist now (the time maps' images):
// BadInput "FILE:LINE:COLUMN: scene[0].time_map.image: no such file: PATH"
// when one does not, is not a regular file or cannot be read. `config check`,
// `run` and every reload check them; load_config() does not (a config is
// read, dumped and tested on machines without its files).
Result<void> check_config_files(const Config& config);
// The same for text already in memory; `name` stands for the file in messages.
Result<Config> parse_config(const std::string& text, const std::string& name);
// The effective configuration as TOML, every default written out; parsing it
// again gives the same Config.
std::string dump_config(const Config& config);

}  // namespace stfx
