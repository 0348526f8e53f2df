// The effective configuration of a piece (`stfx run CONFIG`): plain values
// with their defaults, composed of the settings each module declares (live/
// for the effects and animation, presence/ and capture/osc/ for visitors);
// every choice is an enum, parsed once at load. config_parse.cpp reads it from TOML (toml++), checking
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

#include "core/enum_names.h"
#include "core/result.h"
#include "live/easing.h"
#include "live/liquid_settings.h"
#include "live/plane_settings.h"
#include "live/surface_settings.h"
#include "live/time_map_settings.h"
#include "live/visitor_settings.h"
#include "presence/presence_settings.h"
#include "sampling/resampler.h"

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
  int threads = 0;                                      // 0: every core
  Interpolation interpolation = Interpolation::Linear;  // nearest | linear | cubic (planes)
  // Seconds before a frame is expected that the worker threads are woken to
  // wait for it spinning (and after which they give up), 0..0.1; 0: off.
  // Only with the real clock and more than one thread (control/team_warmer.h).
  double prewarm = 0.002;
};

struct OutputConfig {
  std::string status_file;  // empty: the status line goes to stderr
};

// ---- presence (Liquid Time) -----------------------------------------------

// Where visitors come from (the settings of each: presence/, capture/osc/).
enum class PresenceMode { None, Tracker, Osc, Script };
inline constexpr std::array<EnumName<PresenceMode>, 4> kPresenceModes{{{PresenceMode::None, "none"},
                                                                       {PresenceMode::Tracker, "tracker"},
                                                                       {PresenceMode::Osc, "osc"},
                                                                       {PresenceMode::Script, "script"}}};

struct PresenceConfig {
  PresenceMode mode = PresenceMode::None;
  TrackerConfig tracker;
  OscConfig osc;
  std::vector<ScriptedVisitor> script;
};

// ---- effects ---------------------------------------------------------------

// The effects a scene can show (live/: each declares its settings).
enum class EffectKind { Passthrough, Planes, TimeMap, LiquidTime, Surface, Visitors };
inline constexpr std::array<EnumName<EffectKind>, 6> kEffectKinds{{{EffectKind::Passthrough, "passthrough"},
                                                                   {EffectKind::Planes, "planes"},
                                                                   {EffectKind::TimeMap, "time-map"},
                                                                   {EffectKind::LiquidTime, "liquid-time"},
                                                                   {EffectKind::Surface, "surface"},
                                                                   {EffectKind::Visitors, "visitors"}}};

struct SceneConfig {
  std::string name;
  EffectKind effect = EffectKind::Passthrough;
  double duration = 30.0;   // seconds, > 0
  double transition = 1.0;  // crossfade into the next scene, seconds, 0..duration
  PlanesConfig planes;
  TimeMapConfig time_map;
  LiquidConfig liquid;
  SurfaceEffectConfig surface;
  VisitorEffectConfig visitors;
  std::vector<EaseTrack> animate;
};

enum class PlaylistOrder { Sequence, Shuffle };  // shuffle: seeded, the same every run
inline constexpr std::array<EnumName<PlaylistOrder>, 2> kPlaylistOrders{
    {{PlaylistOrder::Sequence, "sequence"}, {PlaylistOrder::Shuffle, "shuffle"}}};

struct PlaylistConfig {
  PlaylistOrder order = PlaylistOrder::Sequence;
  bool loop = true;  // false: stay on the last scene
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
// The surface effect's also include the numbers of its file's surfaces,
// named by pattern (is_surface_param()): which exist is known once the
// file is read, when the piece is made.
std::vector<std::string> animatable_params(EffectKind effect);
// "surface[K].points[N].x|y|age", "surface[K].t_black|t_white",
// "surface[K].value", "surface[K].coefficients[I]", "surface[K].origin|u|v.x|y|age".
bool is_surface_param(const std::string& name);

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
