// One [[scene]] of a piece's config: its effect, the effect's tables and the
// animation tracks, checked against docs/config.md.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "control/config_scene.h"

namespace stfx::toml_reading {

namespace {

Result<std::array<double, 3>> read_vec3(const Context& ctx, const toml::node& node, const std::string& path,
                                        const char* shape) {
  auto array = array_value(ctx, node, path);
  if (!array) return array.error();
  const toml::array& a = **array;
  if (a.size() != 3)
    return error_at(ctx, node.source(), path,
                    "got " + std::to_string(a.size()) + " numbers (expected 3: " + std::string(shape) + ")");
  std::array<double, 3> out{};
  for (std::size_t k = 0; k < 3; ++k) {
    auto value = number_value(ctx, *a.get(k), path + "[" + std::to_string(k) + "]", Range{});
    if (!value) return value.error();
    out[k] = *value;
  }
  return out;
}

Result<PlaneConfig> read_plane(const Context& ctx, const toml::node& node, const std::string& path) {
  const auto* table = node.as_table();
  if (table == nullptr)
    return error_at(ctx, node.source(), path,
                    "got " + type_name(node) + " (expected { age, tilt_x, tilt_y } or { origin, u, v })");
  const TableReader t(ctx, *table, path);
  STFX_TRY(t.allow_only({"age", "tilt_x", "tilt_y", "origin", "u", "v"}));
  const bool any_short = t.has("age") || t.has("tilt_x") || t.has("tilt_y");
  const bool any_full = t.has("origin") || t.has("u") || t.has("v");
  if (any_short && any_full)
    return t.error(path,
                   "mixes the short form (age, tilt_x, tilt_y) with the full form (origin, u, v) (expected one of "
                   "the two)");
  PlaneConfig plane;
  if (any_full) {
    plane.short_form = false;
    if (const toml::node* n = t.node("origin")) {
      auto v = read_vec3(ctx, *n, t.sub("origin"), "[x, y, age]");
      if (!v) return v.error();
      plane.origin = *v;
    }
    if (const toml::node* n = t.node("u")) {
      auto v = read_vec3(ctx, *n, t.sub("u"), "[dx, dy, dage] across the width");
      if (!v) return v.error();
      plane.u = *v;
    }
    if (const toml::node* n = t.node("v")) {
      auto v = read_vec3(ctx, *n, t.sub("v"), "[dx, dy, dage] down the height");
      if (!v) return v.error();
      plane.v = *v;
    }
    const glm::dvec3 u(plane.u[0], plane.u[1], plane.u[2]);
    const glm::dvec3 v(plane.v[0], plane.v[1], plane.v[2]);
    if (u == glm::dvec3(0)) return t.error_at_key("u", "is zero (the step across the width must not be)");
    if (v == glm::dvec3(0)) return t.error_at_key("v", "is zero (the step down the height must not be)");
    if (glm::cross(u, v) == glm::dvec3(0)) {
      return t.error_at_key("v", "is parallel to u (the two steps must span a plane)");
    }
    return plane;
  }
  plane.short_form = true;
  STFX_TRY(t.get("age", plane.age, Range{}));
  STFX_TRY(t.get("tilt_x", plane.tilt_x, Range{}));
  STFX_TRY(t.get("tilt_y", plane.tilt_y, Range{}));
  plane.u = {1.0, 0.0, plane.tilt_x};
  plane.v = {0.0, 1.0, plane.tilt_y};
  plane.origin = {0.0, 0.0, plane.age - plane.tilt_x / 2.0 - plane.tilt_y / 2.0};
  return plane;
}

Result<void> read_planes(const TableReader& t, PlanesConfig& planes) {
  STFX_TRY(t.allow_only({"mode", "front", "back", "planes", "slices", "step", "axes", "constrain", "cycle"}));
  STFX_TRY(t.get_enum("mode", planes.mode, kPlaneModes));
  if (const toml::node* n = t.node("front")) {
    auto plane = read_plane(t.context(), *n, t.sub("front"));
    if (!plane) return plane.error();
    planes.front = *plane;
  }
  if (const toml::node* n = t.node("back")) {
    auto plane = read_plane(t.context(), *n, t.sub("back"));
    if (!plane) return plane.error();
    planes.back = *plane;
  }
  auto list = t.array("planes");
  if (!list) return list.error();
  if (*list != nullptr) {
    for (std::size_t k = 0; k < (*list)->size(); ++k) {
      auto plane = read_plane(t.context(), *(*list)->get(k), t.sub("planes") + "[" + std::to_string(k) + "]");
      if (!plane) return plane.error();
      planes.planes.push_back(*plane);
    }
  }
  STFX_TRY(t.get("slices", planes.slices, 1, 100000));
  STFX_TRY(t.get("step", planes.step, Range{}));
  STFX_TRY(t.get_enum("axes", planes.axes, kAxesInterpolations));
  STFX_TRY(t.get("constrain", planes.constrain));
  STFX_TRY(t.get_enum("cycle", planes.cycle, kPlaneCycles));
  const std::size_t needed = planes.mode == PlaneMode::Explicit ? 1 : 0;  // interpolate runs front -> planes... -> back
  if (planes.planes.size() < needed) {
    const std::string problem = "mode " + std::string(name_of<PlaneMode>(kPlaneModes, planes.mode)) +
                                " needs at least " + std::to_string(needed) + " plane" + (needed == 1 ? "" : "s") +
                                ", got " + std::to_string(planes.planes.size()) +
                                " (expected planes = [ { age = ... }, ... ])";
    if (t.has("planes")) return t.error_at_key("planes", problem);
    return t.error(t.sub("planes"), problem);
  }
  return {};
}

Result<void> read_time_map(const TableReader& t, TimeMapConfig& map) {
  STFX_TRY(t.allow_only({"image", "generator", "polarity", "depth", "gain", "offset", "invert", "fit", "shutter",
                         "noise_scale", "seed", "slit_width"}));
  STFX_TRY(t.get_path_with_place("image", map.image, map.image_place));
  STFX_TRY(t.get_enum("generator", map.generator, kMapGenerators));
  STFX_TRY(t.get_enum("polarity", map.polarity, kMapPolarities));
  STFX_TRY(t.get("depth", map.depth, Range{}));
  STFX_TRY(t.get("gain", map.gain, Range{}));
  STFX_TRY(t.get("offset", map.offset, Range{}));
  STFX_TRY(t.get("invert", map.invert));
  STFX_TRY(t.get_enum("fit", map.fit, kMapFits));
  STFX_TRY(t.get("shutter", map.shutter, 1, 64));
  STFX_TRY(t.get("noise_scale", map.noise_scale, Range{0.001, 1.0}));
  STFX_TRY(t.get("seed", map.seed));
  STFX_TRY(t.get("slit_width", map.slit_width, 1, 4096));
  return {};
}

Result<void> read_liquid(const TableReader& t, int buffer_frames, LiquidConfig& liquid) {
  STFX_TRY(t.allow_only(
      {"depth", "radius", "falloff", "attack", "relax", "diffusion", "ripple", "field_divisor", "shutter"}));
  STFX_TRY(t.get("depth", liquid.depth, Range{0.0, static_cast<double>(buffer_frames - 1)}));
  STFX_TRY(t.get("radius", liquid.radius, Range{0.0, 1.0}));
  STFX_TRY(t.get_enum("falloff", liquid.falloff, kFalloffs));
  STFX_TRY(t.get_duration("attack", liquid.attack, Range{0.0, 60.0}));
  STFX_TRY(t.get_duration("relax", liquid.relax, Range{0.01, 600.0}));
  STFX_TRY(t.get("diffusion", liquid.diffusion, Range{0.0, 1.0}));
  STFX_TRY(t.get("ripple", liquid.ripple, Range{0.0, 1.0}));
  STFX_TRY(t.get("field_divisor", liquid.field_divisor, 1, 64));
  STFX_TRY(t.get("shutter", liquid.shutter, 1, 64));
  return {};
}

Result<void> read_visitors(const TableReader& t, int buffer_frames, VisitorEffectConfig& visitors) {
  STFX_TRY(t.allow_only({"mode", "size", "aspect", "margin", "after", "every", "hold", "copies", "spacing", "attack",
                         "relax", "field_divisor", "key"}));
  STFX_TRY(t.get_enum("mode", visitors.mode, kVisitorModes));
  STFX_TRY(t.get("size", visitors.size, Range{0.0, 1.0}));
  STFX_TRY(t.get("aspect", visitors.aspect, Range{0.1, 10.0}));
  STFX_TRY(t.get("margin", visitors.margin, Range{0.0, 0.5}));
  STFX_TRY(t.get_duration("after", visitors.after, Range{0.0, 60.0}));
  STFX_TRY(t.get_duration("every", visitors.every, Range{0.0, 3600.0}));
  STFX_TRY(t.get_duration("hold", visitors.hold, Range{0.0, 3600.0}));
  STFX_TRY(t.get("copies", visitors.copies, 1, 15));
  STFX_TRY(t.get("spacing", visitors.spacing, 1, std::max(1, buffer_frames - 1)));
  if (visitors.mode == VisitorMode::Echo && visitors.copies * visitors.spacing > buffer_frames - 1) {
    return t.error_at_key(t.has("spacing") ? "spacing" : "copies",
                          "copies * spacing = " + std::to_string(visitors.copies * visitors.spacing) +
                              " frames does not fit the " + std::to_string(buffer_frames) +
                              "-frame buffer (expected at most " + std::to_string(buffer_frames - 1) + ")");
  }
  STFX_TRY(t.get_duration("attack", visitors.attack, Range{0.0, 60.0}));
  STFX_TRY(t.get_duration("relax", visitors.relax, Range{0.01, 600.0}));
  STFX_TRY(t.get("field_divisor", visitors.field_divisor, 1, 64));
  STFX_TRY(t.get("key", visitors.key, 0, 127));
  return {};
}

// The surface effect's settings (its file is read when the piece is made).
Result<void> read_surface_effect(const TableReader& t, int buffer_frames, SurfaceEffectConfig& surface) {
  STFX_TRY(t.allow_only({"file", "size", "cycle", "presence", "depth", "radius", "falloff", "attack", "relax"}));
  if (!t.has("file")) return t.error(t.sub("file"), "missing (expected file = \"SURFACES.toml\", a surface file)");
  STFX_TRY(t.get_path_with_place("file", surface.file, surface.file_place));
  if (t.has("size")) {
    auto size = t.array("size");
    if (!size) return size.error();
    if ((*size)->size() != 2) return t.error_at_key("size", "expected [width, height] of the file's frame");
    for (std::size_t k = 0; k < 2; ++k) {
      auto side = integer_value(t.context(), *(*size)->get(k), t.sub("size") + "[" + std::to_string(k) + "]", 1, 32768);
      if (!side) return side.error();
      surface.size[k] = static_cast<int>(*side);
    }
  }
  STFX_TRY(t.get_enum("cycle", surface.cycle, kPlaneCycles));
  STFX_TRY(t.get("presence", surface.presence));
  STFX_TRY(t.get("depth", surface.depth, Range{0.0, static_cast<double>(buffer_frames - 1)}));
  STFX_TRY(t.get("radius", surface.radius, Range{0.0, 1.0}));
  STFX_TRY(t.get_enum("falloff", surface.falloff, kFalloffs));
  STFX_TRY(t.get_duration("attack", surface.attack, Range{0.0, 60.0}));
  STFX_TRY(t.get_duration("relax", surface.relax, Range{0.01, 600.0}));
  return {};
}

// The values an animated parameter may take (the same as its key's range).
Range param_range(EffectKind effect, const std::string& param, int buffer_frames) {
  if (effect == EffectKind::LiquidTime || effect == EffectKind::Surface) {
    if (param == "depth") return Range{0.0, static_cast<double>(buffer_frames - 1)};
    if (param == "radius") return Range{0.0, 1.0};
    if (param == "attack") return Range{0.0, 60.0};
    if (param == "relax") return Range{0.01, 600.0};
  }
  if (effect == EffectKind::Visitors) {
    if (param == "attack") return Range{0.0, 60.0};
    if (param == "relax") return Range{0.01, 600.0};
    if (param == "hold") return Range{0.0, 3600.0};
  }
  return Range{};
}

Result<void> read_track(const TableReader& t, const std::string& scene_path, const SceneConfig& scene,
                        int buffer_frames, EaseTrack& track) {
  const Context& ctx = t.context();
  STFX_TRY(t.allow_only({"param", "keys", "ease", "repeat"}));
  const std::vector<std::string> params = animatable_params(scene.effect);
  const std::string effect(name_of<EffectKind>(kEffectKinds, scene.effect));
  const std::string expected =
      params.empty() ? "(expected no [[scene.animate]]: effect " + effect + " has no animatable parameters)"
      : scene.effect == EffectKind::Surface
          ? "(expected " + or_list(params) + " or a surface's number, e.g. surface[0].points[5].age)"
          : "(expected " + or_list(params) + ")";
  if (!t.has("param")) return t.error(t.sub("param"), "missing " + expected);
  STFX_TRY(t.get("param", track.param));
  const bool surface_number = scene.effect == EffectKind::Surface && is_surface_param(track.param);
  if (std::find(params.begin(), params.end(), track.param) == params.end() && !surface_number)
    return t.error_at_key("param", in_quotes(track.param) + " cannot be animated in effect " + effect + " " + expected);
  const bool front = track.param.rfind("front.", 0) == 0;
  const bool back = track.param.rfind("back.", 0) == 0;
  if ((front && !scene.planes.front.short_form) || (back && !scene.planes.back.short_form))
    return t.error_at_key("param", in_quotes(track.param) + " animates the short form but " + scene_path + ".planes." +
                                       (front ? "front" : "back") +
                                       " is given in the full form (expected { age, tilt_x, tilt_y })");
  if (!t.has("keys")) return t.error(t.sub("keys"), "missing (expected keys = [[seconds, value], ...])");
  auto keys = t.array("keys");
  if (!keys) return keys.error();
  if ((*keys)->empty()) return t.error_at_key("keys", "no keyframes (expected at least one [seconds, value])");
  const Range values = param_range(scene.effect, track.param, buffer_frames);
  for (std::size_t k = 0; k < (*keys)->size(); ++k) {
    const toml::node& node = *(*keys)->get(k);
    const std::string path = t.sub("keys") + "[" + std::to_string(k) + "]";
    auto pair = array_value(ctx, node, path);
    if (!pair) return pair.error();
    if ((*pair)->size() != 2)
      return error_at(ctx, node.source(), path,
                      "got " + std::to_string((*pair)->size()) + " numbers (expected [seconds, value])");
    auto at = number_value(ctx, *(*pair)->get(0), path + "[0]", Range{0.0, kInf});
    if (!at) return at.error();
    if (!track.keys.empty() && !(*at > track.keys.back()[0]))
      return error_at(ctx, (*pair)->get(0)->source(), path + "[0]",
                      "time " + format_number(*at) + " is not after the previous key's " +
                          format_number(track.keys.back()[0]) + " (expected increasing times)");
    auto value = number_value(ctx, *(*pair)->get(1), path + "[1]", values);
    if (!value) return value.error();
    track.keys.push_back({*at, *value});
  }
  STFX_TRY(t.get_enum("ease", track.ease, kEases));
  STFX_TRY(t.get_enum("repeat", track.repeat, kRepeats));
  return {};
}

}  // namespace

void fit_defaults_to_buffer(int buffer_frames, SceneConfig& scene) {
  const double deepest = static_cast<double>(buffer_frames - 1);
  scene.liquid.depth = std::min(scene.liquid.depth, deepest);
  scene.surface.depth = std::min(scene.surface.depth, deepest);
  scene.visitors.spacing = std::min(scene.visitors.spacing, std::max(1, (buffer_frames - 1) / scene.visitors.copies));
}

Result<void> read_scene(const Context& ctx, const toml::table& table, std::size_t index, int buffer_frames,
                        SceneConfig& scene) {
  const TableReader t(ctx, table, "scene[" + std::to_string(index) + "]");
  STFX_TRY(t.allow_only(
      {"name", "effect", "duration", "transition", "planes", "time_map", "liquid", "surface", "visitors", "animate"}));
  scene.name = "scene-" + std::to_string(index + 1);
  STFX_TRY(t.get("name", scene.name));
  if (scene.name.empty()) return t.error_at_key("name", "empty name (expected a name, or no name key)");
  STFX_TRY(t.get_enum("effect", scene.effect, kEffectKinds));
  STFX_TRY(t.get_duration("duration", scene.duration, Range{0.0, kInf, true}));
  if (t.has("transition")) {
    STFX_TRY(t.get_duration("transition", scene.transition, Range{0.0, kInf}));
    if (scene.transition > scene.duration)
      return t.error_at_key("transition", format_number(scene.transition) + " is longer than the duration " +
                                              format_number(scene.duration) + " (expected 0.." +
                                              format_number(scene.duration) + ")");
  } else {
    scene.transition = std::min(scene.transition, scene.duration);
  }

  auto planes = t.table("planes");
  if (!planes) return planes.error();
  if (*planes != nullptr) STFX_TRY(read_planes(TableReader(ctx, **planes, t.sub("planes")), scene.planes));

  auto time_map = t.table("time_map");
  if (!time_map) return time_map.error();
  if (*time_map != nullptr) STFX_TRY(read_time_map(TableReader(ctx, **time_map, t.sub("time_map")), scene.time_map));

  fit_defaults_to_buffer(buffer_frames, scene);
  auto liquid = t.table("liquid");
  if (!liquid) return liquid.error();
  if (*liquid != nullptr)
    STFX_TRY(read_liquid(TableReader(ctx, **liquid, t.sub("liquid")), buffer_frames, scene.liquid));

  auto surface = t.table("surface");
  if (!surface) return surface.error();
  if (*surface != nullptr) {
    STFX_TRY(read_surface_effect(TableReader(ctx, **surface, t.sub("surface")), buffer_frames, scene.surface));
  }
  if (scene.effect == EffectKind::Surface && scene.surface.file.empty()) {
    return t.error(t.sub("surface"),
                   "missing (effect = \"surface\" needs [scene.surface] with file = \"SURFACES.toml\")");
  }

  auto visitors = t.table("visitors");
  if (!visitors) return visitors.error();
  if (*visitors != nullptr)
    STFX_TRY(read_visitors(TableReader(ctx, **visitors, t.sub("visitors")), buffer_frames, scene.visitors));

  auto animate = t.array("animate");
  if (!animate) return animate.error();
  if (*animate != nullptr) {
    for (std::size_t k = 0; k < (*animate)->size(); ++k) {
      const toml::node& node = *(*animate)->get(k);
      const std::string path = t.sub("animate") + "[" + std::to_string(k) + "]";
      const auto* track_table = node.as_table();
      if (track_table == nullptr)
        return error_at(ctx, node.source(), path, "got " + type_name(node) + " (expected a table [[scene.animate]])");
      EaseTrack track;
      STFX_TRY(read_track(TableReader(ctx, *track_table, path), t.path(), scene, buffer_frames, track));
      scene.animate.push_back(std::move(track));
    }
  }
  return {};
}

}  // namespace stfx::toml_reading
