// The effective config as TOML: every key written out, defaults included, in
// the order of docs/config.md, so that parse_config(dump_config(c)) gives c
// back. Floats are written in the shortest form that reads back exactly.
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "control/config.h"

namespace stfx {

namespace {

class Writer {
 public:
  void header(const std::string& name) {
    if (!out_.empty()) out_ += '\n';
    out_ += "[" + name + "]\n";
  }
  void array_header(const std::string& name) {
    if (!out_.empty()) out_ += '\n';
    out_ += "[[" + name + "]]\n";
  }
  void comment(const std::string& text) { out_ += "# " + text + "\n"; }
  void raw(const std::string& key, const std::string& value) { out_ += key + " = " + value + "\n"; }
  void value(const std::string& key, const std::string& text) { raw(key, str(text)); }
  void value(const std::string& key, const char* text) { raw(key, str(text)); }
  void value(const std::string& key, double number) { raw(key, num(number)); }
  void value(const std::string& key, int number) { raw(key, std::to_string(number)); }
  void value(const std::string& key, std::uint32_t number) { raw(key, std::to_string(number)); }
  void value(const std::string& key, bool flag) { raw(key, flag ? "true" : "false"); }
  // A choice, spelled by its module's names.
  template <class E, std::size_t N>
  void value(const std::string& key, E choice, const std::array<EnumName<E>, N>& names) {
    raw(key, str(std::string(name_of<E>(names, choice))));
  }

  // An array whose elements are already TOML text; one a line when long.
  void list(const std::string& key, const std::vector<std::string>& items) {
    std::size_t length = 0;
    for (const std::string& item : items) length += item.size() + 2;
    if (length + key.size() < 100) {
      std::string text = "[";
      for (std::size_t k = 0; k < items.size(); ++k) text += (k > 0 ? ", " : "") + items[k];
      raw(key, text + "]");
      return;
    }
    out_ += key + " = [\n";
    for (const std::string& item : items) out_ += "  " + item + ",\n";
    out_ += "]\n";
  }

  static std::string str(const std::string& text) {
    std::string out = "\"";
    for (const char c : text) {
      switch (c) {
        case '"':
          out += "\\\"";
          break;
        case '\\':
          out += "\\\\";
          break;
        case '\n':
          out += "\\n";
          break;
        case '\t':
          out += "\\t";
          break;
        case '\r':
          out += "\\r";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
            char code[8];
            std::snprintf(code, sizeof code, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
            out += code;
          } else {
            out += c;
          }
      }
    }
    return out + "\"";
  }

  // Shortest exact form, always recognisable as a float ("30.0", "0.15", "1e+20").
  static std::string num(double number) {
    if (std::isnan(number)) return "nan";
    if (std::isinf(number)) return number > 0 ? "inf" : "-inf";
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, number);
    std::string text(buffer, result.ptr);
    if (text.find_first_of(".e") == std::string::npos) text += ".0";
    return text;
  }

  static std::string numbers(const double* values, std::size_t count) {
    std::string text = "[";
    for (std::size_t k = 0; k < count; ++k) text += (k > 0 ? ", " : "") + num(values[k]);
    return text + "]";
  }

  [[nodiscard]] const std::string& text() const { return out_; }

 private:
  std::string out_;
};

std::string strings(const std::vector<std::string>& items) {
  std::string text = "[";
  for (std::size_t k = 0; k < items.size(); ++k) text += (k > 0 ? ", " : "") + Writer::str(items[k]);
  return text + "]";
}

std::string plane_text(const PlaneConfig& plane) {
  if (plane.short_form)
    return "{ age = " + Writer::num(plane.age) + ", tilt_x = " + Writer::num(plane.tilt_x) +
           ", tilt_y = " + Writer::num(plane.tilt_y) + " }";
  return "{ origin = " + Writer::numbers(plane.origin.data(), 3) + ", u = " + Writer::numbers(plane.u.data(), 3) +
         ", v = " + Writer::numbers(plane.v.data(), 3) + " }";
}

void write_presence(Writer& w, const PresenceConfig& presence) {
  w.header("presence");
  w.value("mode", presence.mode, kPresenceModes);
  w.header("presence.tracker");
  w.value("scale", presence.tracker.scale);
  w.value("history", presence.tracker.history);
  w.value("threshold", presence.tracker.threshold);
  w.value("min_area", presence.tracker.min_area);
  w.value("max_visitors", presence.tracker.max_visitors);
  w.value("smoothing", presence.tracker.smoothing);
  w.header("presence.osc");
  w.value("port", presence.osc.port);
  w.value("address", presence.osc.address);
  w.value("timeout", presence.osc.timeout);
  for (const ScriptedVisitor& visitor : presence.script) {
    w.array_header("presence.script");
    w.value("weight", visitor.weight);
    std::vector<std::string> keys;
    keys.reserve(visitor.keys.size());
    for (const ScriptedVisitor::Key& key : visitor.keys) {
      const std::array<double, 3> values{key.at, key.x, key.y};
      keys.push_back(Writer::numbers(values.data(), values.size()));
    }
    w.list("keys", keys);
  }
}

void write_scene(Writer& w, const SceneConfig& scene) {
  w.array_header("scene");
  w.value("name", scene.name);
  w.value("effect", scene.effect, kEffectKinds);
  w.value("duration", scene.duration);
  w.value("transition", scene.transition);

  const PlanesConfig& planes = scene.planes;
  w.header("scene.planes");
  w.value("mode", planes.mode, kPlaneModes);
  w.raw("front", plane_text(planes.front));
  w.raw("back", plane_text(planes.back));
  std::vector<std::string> list;
  list.reserve(planes.planes.size());
  for (const PlaneConfig& plane : planes.planes) list.push_back(plane_text(plane));
  w.list("planes", list);
  w.value("slices", planes.slices);
  w.value("step", planes.step);
  w.value("axes", planes.axes, kAxesInterpolations);
  w.value("constrain", planes.constrain);
  w.value("cycle", planes.cycle, kPlaneCycles);

  const TimeMapConfig& map = scene.time_map;
  w.header("scene.time_map");
  w.value("image", map.image);
  w.value("generator", map.generator, kMapGenerators);
  w.value("polarity", map.polarity, kMapPolarities);
  w.value("depth", map.depth);
  w.value("gain", map.gain);
  w.value("offset", map.offset);
  w.value("invert", map.invert);
  w.value("fit", map.fit, kMapFits);
  w.value("shutter", map.shutter);
  w.value("noise_scale", map.noise_scale);
  w.value("seed", map.seed);
  w.value("slit_width", map.slit_width);

  const LiquidConfig& liquid = scene.liquid;
  w.header("scene.liquid");
  w.value("depth", liquid.depth);
  w.value("radius", liquid.radius);
  w.value("falloff", liquid.falloff, kFalloffs);
  w.value("attack", liquid.attack);
  w.value("relax", liquid.relax);
  w.value("diffusion", liquid.diffusion);
  w.value("ripple", liquid.ripple);
  w.value("field_divisor", liquid.field_divisor);
  w.value("shutter", liquid.shutter);

  const VisitorEffectConfig& visitors = scene.visitors;
  w.header("scene.visitors");
  w.value("mode", visitors.mode, kVisitorModes);
  w.value("size", visitors.size);
  w.value("aspect", visitors.aspect);
  w.value("margin", visitors.margin);
  w.value("after", visitors.after);
  w.value("every", visitors.every);
  w.value("hold", visitors.hold);
  w.value("copies", visitors.copies);
  w.value("spacing", visitors.spacing);
  w.value("attack", visitors.attack);
  w.value("relax", visitors.relax);
  w.value("field_divisor", visitors.field_divisor);
  w.value("key", visitors.key);

  const SurfaceEffectConfig& surface = scene.surface;
  w.header("scene.surface");
  w.value("file", surface.file);
  if (surface.size[0] > 0) {
    const double size[2] = {static_cast<double>(surface.size[0]), static_cast<double>(surface.size[1])};
    w.raw("size", Writer::numbers(size, 2));
  }
  w.value("cycle", surface.cycle, kPlaneCycles);
  w.value("presence", surface.presence);
  w.value("depth", surface.depth);
  w.value("radius", surface.radius);
  w.value("falloff", surface.falloff, kFalloffs);
  w.value("attack", surface.attack);
  w.value("relax", surface.relax);

  for (const EaseTrack& track : scene.animate) {
    w.array_header("scene.animate");
    w.value("param", track.param);
    std::vector<std::string> keys;
    keys.reserve(track.keys.size());
    for (const std::array<double, 2>& key : track.keys) keys.push_back(Writer::numbers(key.data(), key.size()));
    w.list("keys", keys);
    w.value("ease", track.ease, kEases);
    w.value("repeat", track.repeat, kRepeats);
  }
}

}  // namespace

std::string dump_config(const Config& config) {
  Writer w;
  std::string origin = config.path;
  for (char& c : origin)
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  w.comment("stfx config: the effective configuration" + (origin.empty() ? "" : " of " + origin) +
            ", every default written out (docs/config.md)");
  w.header("source");
  w.value("spec", config.source.spec);
  w.value("fallback", config.source.fallback);

  w.header("buffer");
  w.value("frames", config.buffer.frames);
  w.value("step", config.buffer.step);
  w.value("prefill", config.buffer.prefill);

  w.header("render");
  w.value("threads", config.render.threads);
  w.value("interpolation", config.render.interpolation, kInterpolations);
  w.value("prewarm", config.render.prewarm);

  w.header("output");
  w.value("status_file", config.output.status_file);

  write_presence(w, config.presence);
  for (const SceneConfig& scene : config.scenes) write_scene(w, scene);

  w.header("playlist");
  w.value("order", config.playlist.order, kPlaylistOrders);
  w.value("loop", config.playlist.loop);
  w.value("seed", config.playlist.seed);

  w.header("schedule");
  w.raw("open", strings(config.schedule.open));
  w.raw("days", strings(config.schedule.days));
  w.value("idle", config.schedule.idle);

  w.header("clock");
  w.value("virtual_start", config.clock.virtual_start);

  w.header("status");
  w.value("listen", config.status.listen);
  w.value("token", config.status.token);
  return w.text();
}

}  // namespace stfx
