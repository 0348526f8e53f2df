// Reading a piece's config from TOML (toml++): every key, type and range is
// checked against the schema of docs/config.md; the first problem becomes one
// BadInput line "FILE:LINE:COLUMN: KEY.PATH: problem (expected ...)".
// toml++ reports syntax errors as toml::parse_error; they are caught here and
// nothing else escapes.
#include <arpa/inet.h>
#include <netinet/in.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <new>
#include <regex>
#include <sstream>
#include <string>
#include <system_error>
#include <unordered_map>
#include <vector>

#include "control/config.h"
#include "control/config_scene.h"
#include "control/controller.h"
#include "core/text_file.h"
#include "core/toml_reader.h"

namespace stfx {

std::vector<std::string> animatable_params(EffectKind effect) {
  switch (effect) {
    case EffectKind::Planes:
      return {"front.age", "front.tilt_x", "front.tilt_y", "back.age", "back.tilt_x", "back.tilt_y", "step"};
    case EffectKind::TimeMap:
      return {"gain", "offset", "depth"};
    case EffectKind::LiquidTime:
    case EffectKind::Surface:
      return {"depth", "radius", "attack", "relax"};
    case EffectKind::Visitors:
      return {"attack", "relax", "hold"};
    case EffectKind::Passthrough:
      break;
  }
  return {};
}

bool is_surface_param(const std::string& name) {
  static const std::regex pattern(
      R"(surface\[[0-9]+\]\.(points\[[0-9]+\]\.(x|y|age)|t_black|t_white|value|coefficients\[[0-9]\]|(origin|u|v)\.(x|y|age)))");
  return std::regex_match(name, pattern);
}

Result<ListenAddress> parse_listen_address(const std::string& text) {
  auto bad = [&text](const std::string& why) {
    return bad_input(toml_reading::in_quotes(text) + " " + why +
                     R"( (expected "PORT", "HOST:PORT" or "[IPV6]:PORT", e.g. "127.0.0.1:8088"))");
  };
  ListenAddress address;
  std::string host = "127.0.0.1";
  std::string port = text;
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      return bad("has no \"]:PORT\" after the IPv6 address");
    host = text.substr(1, close - 1);
    port = text.substr(close + 2);
    address.ipv6 = true;
  } else if (const std::size_t colon = text.rfind(':'); colon != std::string::npos) {
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stol(port) > 65535)
    return bad("has no port 0..65535");
  address.port = static_cast<int>(std::stol(port));
  if (address.ipv6) {
    in6_addr bytes{};
    if (::inet_pton(AF_INET6, host.c_str(), &bytes) != 1) return bad("has no valid IPv6 address");
    address.loopback = IN6_IS_ADDR_LOOPBACK(&bytes) != 0;
  } else {
    if (host == "localhost") host = "127.0.0.1";
    if (host == "*") host = "0.0.0.0";
    in_addr bytes{};
    // inet_pton takes exactly the dotted quad (no "1", no "0x7f.1").
    if (::inet_pton(AF_INET, host.c_str(), &bytes) != 1)
      return bad("has no valid host (a numeric IPv4 address, localhost or *)");
    address.loopback = (ntohl(bytes.s_addr) >> 24) == 127;
  }
  address.host = host;
  return address;
}

namespace toml_reading {
namespace {

// file:REL and bare relative paths are resolved; other schemes are kept.
std::string resolve_spec(const Context& ctx, const std::string& spec) {
  if (spec.empty()) return spec;
  std::size_t k = 0;
  while (k < spec.size() &&
         (std::isalnum(static_cast<unsigned char>(spec[k])) != 0 || spec[k] == '+' || spec[k] == '-' || spec[k] == '.'))
    ++k;
  const bool has_scheme =
      k > 1 && k < spec.size() && spec[k] == ':' && std::isalpha(static_cast<unsigned char>(spec[0])) != 0;
  std::string prefix;
  std::string rest = spec;
  if (has_scheme) {
    if (spec.compare(0, k, "file") != 0) return spec;
    prefix = "file:";
    rest = spec.substr(k + 1);
  }
  const std::size_t query = rest.find('?');
  const std::string path = rest.substr(0, query);
  const std::string tail = query == std::string::npos ? "" : rest.substr(query);
  if (path.empty()) return spec;
  return prefix + resolve_path(ctx, path) + tail;
}

Result<void> read_source(const TableReader& t, SourceConfig& source) {
  STFX_TRY(t.allow_only({"spec", "fallback"}));
  STFX_TRY(t.get("spec", source.spec));
  if (source.spec.empty())
    return t.error_at_key("spec", R"(empty (expected a source such as "file:clip.mp4" or "virtual:shapes"))");
  STFX_TRY(t.get("fallback", source.fallback));
  source.spec = resolve_spec(t.context(), source.spec);
  source.fallback = resolve_spec(t.context(), source.fallback);
  return {};
}

Result<void> read_buffer(const TableReader& t, BufferConfig& buffer) {
  STFX_TRY(t.allow_only({"frames", "step", "prefill"}));
  STFX_TRY(t.get("frames", buffer.frames, 2, 4096));
  STFX_TRY(t.get("step", buffer.step, 1, 1000));
  STFX_TRY(t.get("prefill", buffer.prefill));
  return {};
}

Result<void> read_render(const TableReader& t, RenderConfig& render) {
  STFX_TRY(t.allow_only({"threads", "interpolation", "prewarm"}));
  STFX_TRY(t.get("threads", render.threads, 0, 1024));
  STFX_TRY(t.get_enum("interpolation", render.interpolation, kInterpolations));
  STFX_TRY(t.get_duration("prewarm", render.prewarm, Range{0.0, 0.1}));
  return {};
}

Result<void> read_output(const TableReader& t, OutputConfig& output) {
  STFX_TRY(t.allow_only({"status_file"}));
  STFX_TRY(t.get_path("status_file", output.status_file));
  return {};
}

Result<void> read_status(const TableReader& t, StatusConfig& status) {
  STFX_TRY(t.allow_only({"listen", "token"}));
  STFX_TRY(t.get("listen", status.listen));
  STFX_TRY(t.get("token", status.token));
  if (!status.token.empty()) {
    // Never echoed in a message: it is a secret.
    if (status.token.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-._~") !=
        std::string::npos)
      return t.error_at_key("token",
                            "has a character that is not URL-safe (expected letters, digits, '-', '.', '_' "
                            "or '~')");
    if (status.token.size() < kMinStatusTokenLength)
      return t.error_at_key("token", "is " + std::to_string(status.token.size()) +
                                         " characters long (expected at least " +
                                         std::to_string(kMinStatusTokenLength) + ")");
  }
  if (status.listen.empty()) return {};
  auto address = parse_listen_address(status.listen);
  if (!address) return t.error_at_key("listen", address.error().message);
  if (!address->loopback && status.token.empty())
    return t.error(t.sub("token"), "missing (expected a token of at least " + std::to_string(kMinStatusTokenLength) +
                                       " characters: " + in_quotes(status.listen) +
                                       " opens the status page beyond this machine)");
  return {};
}

Result<void> read_tracker(const TableReader& t, TrackerConfig& tracker) {
  STFX_TRY(t.allow_only({"scale", "history", "threshold", "min_area", "max_visitors", "smoothing"}));
  STFX_TRY(t.get("scale", tracker.scale, Range{0.05, 1.0}));
  STFX_TRY(t.get("history", tracker.history, 1, 10000));
  STFX_TRY(t.get("threshold", tracker.threshold, Range{1.0, 1000.0}));
  STFX_TRY(t.get("min_area", tracker.min_area, Range{0.0, 1.0}));
  STFX_TRY(t.get("max_visitors", tracker.max_visitors, 1, 16));
  STFX_TRY(t.get("smoothing", tracker.smoothing, Range{0.0, 0.99}));
  return {};
}

Result<void> read_osc(const TableReader& t, OscConfig& osc) {
  STFX_TRY(t.allow_only({"port", "address", "timeout"}));
  STFX_TRY(t.get("port", osc.port, 1, 65535));
  STFX_TRY(t.get("address", osc.address));
  if (osc.address.empty()) return t.error_at_key("address", R"(empty (expected an address such as "127.0.0.1"))");
  STFX_TRY(t.get_duration("timeout", osc.timeout, Range{0.0, kInf, true}));
  return {};
}

Result<void> read_visitor(const TableReader& t, ScriptedVisitor& visitor) {
  const Context& ctx = t.context();
  STFX_TRY(t.allow_only({"keys", "weight"}));
  STFX_TRY(t.get("weight", visitor.weight, Range{0.0, kInf}));
  if (!t.has("keys")) return t.error(t.sub("keys"), "missing (expected keys = [[seconds, x, y], ...])");
  auto keys = t.array("keys");
  if (!keys) return keys.error();
  if ((*keys)->empty()) return t.error_at_key("keys", "no keys (expected at least one [seconds, x, y])");
  for (std::size_t k = 0; k < (*keys)->size(); ++k) {
    const toml::node& node = *(*keys)->get(k);
    const std::string path = t.sub("keys") + "[" + std::to_string(k) + "]";
    auto triple = array_value(ctx, node, path);
    if (!triple) return triple.error();
    if ((*triple)->size() != 3)
      return error_at(ctx, node.source(), path,
                      "got " + std::to_string((*triple)->size()) + " numbers (expected [seconds, x, y])");
    auto at = number_value(ctx, *(*triple)->get(0), path + "[0]", Range{0.0, kInf});
    if (!at) return at.error();
    if (!visitor.keys.empty() && !(*at > visitor.keys.back().at))
      return error_at(ctx, (*triple)->get(0)->source(), path + "[0]",
                      "time " + format_number(*at) + " is not after the previous key's " +
                          format_number(visitor.keys.back().at) + " (expected increasing times)");
    auto x = number_value(ctx, *(*triple)->get(1), path + "[1]", Range{0.0, 1.0});
    if (!x) return x.error();
    auto y = number_value(ctx, *(*triple)->get(2), path + "[2]", Range{0.0, 1.0});
    if (!y) return y.error();
    visitor.keys.push_back({*at, *x, *y});
  }
  return {};
}

Result<void> read_presence(const TableReader& t, PresenceConfig& presence) {
  const Context& ctx = t.context();
  STFX_TRY(t.allow_only({"mode", "tracker", "osc", "script"}));
  STFX_TRY(t.get_enum("mode", presence.mode, kPresenceModes));
  auto tracker = t.table("tracker");
  if (!tracker) return tracker.error();
  if (*tracker != nullptr) STFX_TRY(read_tracker(TableReader(ctx, **tracker, t.sub("tracker")), presence.tracker));
  auto osc = t.table("osc");
  if (!osc) return osc.error();
  if (*osc != nullptr) STFX_TRY(read_osc(TableReader(ctx, **osc, t.sub("osc")), presence.osc));
  auto script = t.array("script");
  if (!script) return script.error();
  if (*script != nullptr) {
    for (std::size_t k = 0; k < (*script)->size(); ++k) {
      const toml::node& node = *(*script)->get(k);
      const std::string path = t.sub("script") + "[" + std::to_string(k) + "]";
      const auto* table = node.as_table();
      if (table == nullptr)
        return error_at(ctx, node.source(), path, "got " + type_name(node) + " (expected a table [[presence.script]])");
      ScriptedVisitor visitor;
      STFX_TRY(read_visitor(TableReader(ctx, *table, path), visitor));
      presence.script.push_back(std::move(visitor));
    }
  }
  if (presence.mode == PresenceMode::Script && presence.script.empty())
    return t.error_at_key("mode", "mode script without visitors (expected at least one [[presence.script]])");
  return {};
}

Result<void> read_playlist(const TableReader& t, PlaylistConfig& playlist) {
  STFX_TRY(t.allow_only({"order", "loop", "seed"}));
  STFX_TRY(t.get_enum("order", playlist.order, kPlaylistOrders));
  STFX_TRY(t.get("loop", playlist.loop));
  STFX_TRY(t.get("seed", playlist.seed));
  return {};
}

// "H:MM" or "HH:MM"; 24:00 only as an end. Minutes since midnight or -1.
Result<void> read_schedule(const TableReader& t, ScheduleConfig& schedule) {
  const Context& ctx = t.context();
  STFX_TRY(t.allow_only({"open", "days", "idle"}));
  auto open = t.array("open");
  if (!open) return open.error();
  if (*open != nullptr) {
    for (std::size_t k = 0; k < (*open)->size(); ++k) {
      const toml::node& node = *(*open)->get(k);
      const std::string path = t.sub("open") + "[" + std::to_string(k) + "]";
      auto text = string_value(ctx, node, path);
      if (!text) return text.error();
      int from = 0;
      int to = 0;
      if (!parse_opening_hours(*text, from, to))
        return error_at(ctx, node.source(), path,
                        in_quotes(*text) + R"( is not an opening time (expected "HH:MM-HH:MM", e.g. "10:00-18:00"))");
      schedule.open.push_back(*text);
    }
  }
  auto days = t.array("days");
  if (!days) return days.error();
  if (*days != nullptr) {
    static const std::vector<std::string> kDays = {"mon", "tue", "wed", "thu", "fri", "sat", "sun"};
    for (std::size_t k = 0; k < (*days)->size(); ++k) {
      const toml::node& node = *(*days)->get(k);
      const std::string path = t.sub("days") + "[" + std::to_string(k) + "]";
      auto text = string_value(ctx, node, path);
      if (!text) return text.error();
      if (std::find(kDays.begin(), kDays.end(), *text) == kDays.end())
        return error_at(ctx, node.source(), path,
                        in_quotes(*text) + " is not a day (expected mon, tue, wed, thu, fri, sat or sun)");
      schedule.days.push_back(*text);
    }
  }
  STFX_TRY(t.get("idle", schedule.idle));
  return {};
}

bool valid_local_datetime(const std::string& s) {
  // YYYY-MM-DDTHH:MM:SS
  if (s.size() != 19 || s[4] != '-' || s[7] != '-' || s[10] != 'T' || s[13] != ':' || s[16] != ':') return false;
  auto number = [&](std::size_t at, std::size_t n, int& out) {
    out = 0;
    for (std::size_t k = at; k < at + n; ++k) {
      if (s[k] < '0' || s[k] > '9') return false;
      out = out * 10 + (s[k] - '0');
    }
    return true;
  };
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  if (!number(0, 4, year) || !number(5, 2, month) || !number(8, 2, day) || !number(11, 2, hour) ||
      !number(14, 2, minute) || !number(17, 2, second))
    return false;
  if (month < 1 || month > 12 || day < 1 || hour > 23 || minute > 59 || second > 59) return false;
  static const int kDaysIn[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  const int days = month == 2 && !leap ? 28 : kDaysIn[month - 1];
  return day <= days;
}

Result<void> read_clock(const TableReader& t, ClockConfig& clock) {
  STFX_TRY(t.allow_only({"virtual_start"}));
  const toml::node* n = t.node("virtual_start");
  if (n == nullptr) return {};
  const std::string expected = R"((expected a local date and time "YYYY-MM-DDTHH:MM:SS", e.g. "2026-12-13T09:59:30"))";
  if (const auto* dt = n->as_date_time()) {
    const toml::date_time& v = dt->get();
    if (v.offset.has_value()) return t.error_at_key("virtual_start", "has a time zone offset " + expected);
    char text[32];
    std::snprintf(text, sizeof text, "%04u-%02u-%02uT%02u:%02u:%02u", static_cast<unsigned>(v.date.year),
                  static_cast<unsigned>(v.date.month), static_cast<unsigned>(v.date.day),
                  static_cast<unsigned>(v.time.hour), static_cast<unsigned>(v.time.minute),
                  static_cast<unsigned>(v.time.second));
    clock.virtual_start = text;
    if (!valid_local_datetime(clock.virtual_start))
      return t.error_at_key("virtual_start", "is not a valid date and time " + expected);
    return {};
  }
  auto text = string_value(t.context(), *n, t.sub("virtual_start"));
  if (!text) return t.error_at_key("virtual_start", "got " + type_name(*n) + " " + expected);
  if (!text->empty() && !valid_local_datetime(*text))
    return t.error_at_key("virtual_start", in_quotes(*text) + " is not a date and time " + expected);
  clock.virtual_start = *text;
  return {};
}

template <class Section, class Reader>
Result<void> section(const TableReader& root, std::string_view key, Section& out, Reader reader) {
  auto table = root.table(key);
  if (!table) return table.error();
  if (*table == nullptr) return {};
  return reader(TableReader(root.context(), **table, std::string(key)), out);
}

Result<void> read_scenes(const TableReader& root, int buffer_frames, std::vector<SceneConfig>& scenes) {
  const Context& ctx = root.context();
  const toml::node* node = root.node("scene");
  if (node == nullptr) {
    SceneConfig scene;
    scene.name = "passthrough";
    scene.effect = EffectKind::Passthrough;
    // The same clamp as a written [[scene]] gets (read_scene): without it the
    // dump of a short buffer's config did not parse (found by fuzz/config_fuzz).
    toml_reading::fit_defaults_to_buffer(buffer_frames, scene);
    scenes.push_back(scene);
    return {};
  }
  const auto* array = node->as_array();
  if (array == nullptr)
    return error_at(ctx, node->source(), "scene", "got " + type_name(*node) + " (expected [[scene]] tables)");
  if (array->empty()) return error_at(ctx, node->source(), "scene", "no scenes (expected at least one [[scene]])");
  // Names seen so far, with their index: unique names are checked in one pass
  // (a linear scan per scene made 50k scenes take 33 s).
  std::unordered_map<std::string, std::size_t> seen;
  seen.reserve(array->size());
  for (std::size_t k = 0; k < array->size(); ++k) {
    const toml::node& element = *array->get(k);
    if (!element.is_table())
      return error_at(ctx, element.source(), "scene[" + std::to_string(k) + "]",
                      "got " + type_name(element) + " (expected a table [[scene]])");
    const toml::table& table = *element.as_table();
    SceneConfig scene;
    STFX_TRY(read_scene(ctx, table, k, buffer_frames, scene));
    if (const auto [at, fresh] = seen.emplace(scene.name, k); !fresh) {
      const toml::node* name = table.get("name");
      return error_at(ctx, name != nullptr ? name->source() : table.source(), "scene[" + std::to_string(k) + "].name",
                      in_quotes(scene.name) + " is already the name of scene[" + std::to_string(at->second) +
                          "] (expected unique names)");
    }
    scenes.push_back(std::move(scene));
  }
  return {};
}

Result<Config> read_config(const Context& ctx, const toml::table& document) {
  Config config;
  const TableReader root(ctx, document, "");
  STFX_TRY(root.allow_only(
      {"source", "buffer", "render", "output", "presence", "scene", "playlist", "schedule", "clock", "status"}));
  STFX_TRY(section(root, "source", config.source, read_source));
  STFX_TRY(section(root, "buffer", config.buffer, read_buffer));
  STFX_TRY(section(root, "render", config.render, read_render));
  STFX_TRY(section(root, "output", config.output, read_output));
  STFX_TRY(section(root, "presence", config.presence, read_presence));
  STFX_TRY(read_scenes(root, config.buffer.frames, config.scenes));
  STFX_TRY(section(root, "playlist", config.playlist, read_playlist));
  STFX_TRY(section(root, "schedule", config.schedule, read_schedule));
  STFX_TRY(section(root, "clock", config.clock, read_clock));
  STFX_TRY(section(root, "status", config.status, read_status));

  const std::string& idle = config.schedule.idle;
  const bool idle_ok = idle == "black" || std::any_of(config.scenes.begin(), config.scenes.end(),
                                                      [&](const SceneConfig& s) { return s.name == idle; });
  if (!idle_ok) {
    std::string names = "black";
    constexpr std::size_t kListed = 10;  // one readable line, however many scenes
    for (std::size_t k = 0; k < config.scenes.size() && k < kListed; ++k) names += ", " + config.scenes[k].name;
    if (config.scenes.size() > kListed) names += ", ... (" + std::to_string(config.scenes.size()) + " scenes)";
    const toml::node* schedule = document.get("schedule");
    const toml::node* n = schedule != nullptr ? schedule->as_table()->get("idle") : nullptr;
    return error_at(ctx, n != nullptr ? n->source() : document.source(), "schedule.idle",
                    in_quotes(idle) + " is not a scene (expected one of " + names + ")");
  }
  return config;
}

}  // namespace
}  // namespace toml_reading

Result<Config> parse_config(const std::string& text, const std::string& name) {
  using namespace toml_reading;
  Context ctx;
  ctx.file = name;
  ctx.dir = std::filesystem::path(name).parent_path().string();
  try {
    auto document = parse_document(ctx, text);
    if (!document) return document.error();
    auto config = read_config(ctx, *document);
    if (!config) return config.error();
    config->path = name;
    return config;
  } catch (const std::bad_alloc&) {
    return internal_error(name + ": out of memory while reading the config");
  } catch (const std::exception& e) {
    return internal_error(name + ": " + e.what());
  }
}

Result<void> check_config_files(const Config& config) {
  for (const SceneConfig& scene : config.scenes) {
    STFX_TRY(toml_reading::check_input_file(scene.time_map.image, scene.time_map.image_place));
    STFX_TRY(toml_reading::check_input_file(scene.surface.file, scene.surface.file_place));
  }
  return {};
}

Result<Config> load_config(const std::string& path) {
  auto text = read_text_file(path, std::uint64_t{64} << 20, "config (.toml file)");
  if (!text) return text.error();
  return parse_config(*text, path);
}

}  // namespace stfx
