// The piece config (runtime/control/config.h, docs/config.md): defaults, the
// two plane forms, durations as strings, relative paths, every kind of error
// with its exact FILE:LINE:COLUMN and key path, and dump -> parse round trips.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "control/config.h"
#include "test_support.h"

namespace stfx {
namespace {

namespace fs = std::filesystem;

Config parse_ok(const std::string& text, const std::string& name = "piece.toml") {
  auto config = parse_config(text, name);
  EXPECT_TRUE(config) << config.error().message;
  return config ? *config : Config{};
}

std::string error_of(const std::string& text, const std::string& name = "piece.toml") {
  auto config = parse_config(text, name);
  EXPECT_FALSE(config) << "accepted:\n" << text;
  if (config) return "";
  EXPECT_EQ(config.error().kind, ErrorKind::BadInput);
  EXPECT_EQ(config.error().message.find('\n'), std::string::npos) << config.error().message;
  return config.error().message;
}

// ---- defaults ----------------------------------------------------------------

TEST(Config, EmptyFileIsAllDefaultsWithOnePassthroughScene) {
  const Config c = parse_ok("");
  EXPECT_EQ(c.path, "piece.toml");
  EXPECT_EQ(c.source.spec, "virtual:shapes?size=640x360&fps=30");
  EXPECT_EQ(c.source.fallback, "");
  EXPECT_EQ(c.buffer.frames, 120);
  EXPECT_EQ(c.buffer.step, 1);
  EXPECT_TRUE(c.buffer.prefill);
  EXPECT_EQ(c.render.threads, 0);
  EXPECT_EQ(c.render.interpolation, Interpolation::Linear);
  EXPECT_EQ(c.output.status_file, "");
  EXPECT_EQ(c.presence.mode, PresenceMode::None);
  EXPECT_EQ(c.presence.osc.port, 7770);
  EXPECT_EQ(c.presence.osc.address, "127.0.0.1");
  EXPECT_DOUBLE_EQ(c.presence.tracker.scale, 0.25);
  ASSERT_EQ(c.scenes.size(), 1U);
  EXPECT_EQ(c.scenes[0].name, "passthrough");
  EXPECT_EQ(c.scenes[0].effect, EffectKind::Passthrough);
  EXPECT_DOUBLE_EQ(c.scenes[0].duration, 30.0);
  EXPECT_DOUBLE_EQ(c.scenes[0].transition, 1.0);
  EXPECT_EQ(c.playlist.order, PlaylistOrder::Sequence);
  EXPECT_TRUE(c.playlist.loop);
  EXPECT_EQ(c.playlist.seed, 1U);
  EXPECT_TRUE(c.schedule.open.empty());
  EXPECT_EQ(c.schedule.idle, "black");
  EXPECT_EQ(c.clock.virtual_start, "");
}

TEST(Config, ScenesGetNumberedNamesAndDefaults) {
  const Config c = parse_ok(
      "[[scene]]\n"
      "effect = \"liquid-time\"\n"
      "[[scene]]\n"
      "name = \"sweep\"\n"
      "effect = \"planes\"\n"
      "[[scene]]\n");
  ASSERT_EQ(c.scenes.size(), 3U);
  EXPECT_EQ(c.scenes[0].name, "scene-1");
  EXPECT_EQ(c.scenes[1].name, "sweep");
  EXPECT_EQ(c.scenes[2].name, "scene-3");
  EXPECT_EQ(c.scenes[2].effect, EffectKind::Passthrough);
  EXPECT_DOUBLE_EQ(c.scenes[0].liquid.depth, 60.0);
  EXPECT_DOUBLE_EQ(c.scenes[0].liquid.radius, 0.15);
  EXPECT_EQ(c.scenes[1].planes.mode, PlaneMode::Fixed);
  EXPECT_EQ(c.scenes[1].time_map.polarity, MapPolarity::BlackOldest);
}

TEST(Config, DefaultsThatDependOnOtherValuesAreClamped) {
  // The default transition (1 s) and liquid depth (60 frames) never exceed
  // the scene's duration and the buffer.
  const Config c = parse_ok("[buffer]\nframes = 30\n[[scene]]\nduration = 0.5\neffect = \"liquid-time\"\n");
  EXPECT_DOUBLE_EQ(c.scenes[0].transition, 0.5);
  EXPECT_DOUBLE_EQ(c.scenes[0].liquid.depth, 29.0);
}

TEST(Config, NumbersConvertWhereExact) {
  const Config c = parse_ok("[buffer]\nframes = 64.0\n[presence.tracker]\nthreshold = 20\n");
  EXPECT_EQ(c.buffer.frames, 64);
  EXPECT_DOUBLE_EQ(c.presence.tracker.threshold, 20.0);
}

// ---- planes ------------------------------------------------------------------

TEST(Config, ShortFormPlaneIsCentredOnItsAge) {
  const Config c = parse_ok(
      "[[scene]]\neffect = \"planes\"\n"
      "[scene.planes]\n"
      "front = { age = 30, tilt_x = 60, tilt_y = -10 }\n"
      "back = { tilt_y = 4 }\n");
  const PlaneConfig& f = c.scenes[0].planes.front;
  EXPECT_TRUE(f.short_form);
  EXPECT_DOUBLE_EQ(f.age, 30.0);
  EXPECT_DOUBLE_EQ(f.tilt_x, 60.0);
  EXPECT_DOUBLE_EQ(f.tilt_y, -10.0);
  EXPECT_EQ(f.u, (std::array<double, 3>{1.0, 0.0, 60.0}));
  EXPECT_EQ(f.v, (std::array<double, 3>{0.0, 1.0, -10.0}));
  EXPECT_EQ(f.origin, (std::array<double, 3>{0.0, 0.0, 30.0 - 30.0 + 5.0}));
  // The centre of the frame (origin + u/2 + v/2) is at `age`.
  EXPECT_DOUBLE_EQ(f.origin[2] + f.u[2] / 2 + f.v[2] / 2, 30.0);
  const PlaneConfig& b = c.scenes[0].planes.back;
  EXPECT_TRUE(b.short_form);
  EXPECT_DOUBLE_EQ(b.age, 0.0);
  EXPECT_EQ(b.origin, (std::array<double, 3>{0.0, 0.0, -2.0}));
}

TEST(Config, FullFormPlaneAndPlaneLists) {
  const Config c = parse_ok(
      "[[scene]]\neffect = \"planes\"\n"
      "[scene.planes]\n"
      "mode = \"interpolate\"\n"
      "front = { origin = [0.5, 0, 10], u = [0, 1, 0], v = [1, 0, 20] }\n"
      "planes = [ { age = 5 }, { origin = [0, 0, 1] } ]\n"
      "slices = 10\naxes = \"slerp\"\nconstrain = true\ncycle = \"ping-pong\"\n");
  const PlanesConfig& p = c.scenes[0].planes;
  EXPECT_FALSE(p.front.short_form);
  EXPECT_EQ(p.front.origin, (std::array<double, 3>{0.5, 0.0, 10.0}));
  EXPECT_EQ(p.front.u, (std::array<double, 3>{0.0, 1.0, 0.0}));
  EXPECT_EQ(p.front.v, (std::array<double, 3>{1.0, 0.0, 20.0}));
  ASSERT_EQ(p.planes.size(), 2U);
  EXPECT_TRUE(p.planes[0].short_form);
  EXPECT_DOUBLE_EQ(p.planes[0].origin[2], 5.0);
  EXPECT_FALSE(p.planes[1].short_form);
  EXPECT_EQ(p.planes[1].u, (std::array<double, 3>{1.0, 0.0, 0.0}));  // the default axes
  EXPECT_EQ(p.slices, 10);
  EXPECT_EQ(p.axes, AxesInterpolation::Slerp);
  EXPECT_TRUE(p.constrain);
  EXPECT_EQ(p.cycle, PlaneCycle::PingPong);
}

// ---- durations and paths -----------------------------------------------------

TEST(Config, DurationsAcceptUnits) {
  const Config c = parse_ok(
      "[presence.osc]\ntimeout = \"500ms\"\n"
      "[[scene]]\nduration = \"2m\"\ntransition = \"30s\"\n"
      "[scene.liquid]\nattack = \"250ms\"\nrelax = \"1m30s\"\n"
      "[[scene]]\nduration = \"1h\"\ntransition = 2.5\n");
  EXPECT_DOUBLE_EQ(c.presence.osc.timeout, 0.5);
  EXPECT_DOUBLE_EQ(c.scenes[0].duration, 120.0);
  EXPECT_DOUBLE_EQ(c.scenes[0].transition, 30.0);
  EXPECT_DOUBLE_EQ(c.scenes[0].liquid.attack, 0.25);
  EXPECT_DOUBLE_EQ(c.scenes[0].liquid.relax, 90.0);
  EXPECT_DOUBLE_EQ(c.scenes[1].duration, 3600.0);
  EXPECT_DOUBLE_EQ(c.scenes[1].transition, 2.5);
}

TEST(Config, RenderPrewarmIsADurationUpTo100ms) {
  EXPECT_DOUBLE_EQ(parse_ok("").render.prewarm, 0.002);
  EXPECT_DOUBLE_EQ(parse_ok("[render]\nprewarm = \"3ms\"\n").render.prewarm, 0.003);
  EXPECT_DOUBLE_EQ(parse_ok("[render]\nprewarm = 0\n").render.prewarm, 0.0);
  EXPECT_NE(error_of("[render]\nprewarm = \"1s\"\n").find("render.prewarm"), std::string::npos);
}

TEST(Config, RelativePathsResolveAgainstTheConfigFolder) {
  const Config c = parse_ok(
      "[source]\nspec = \"file:clips/a.mp4?loop=1&fps=25\"\nfallback = \"b.mp4\"\n"
      "[output]\nstatus_file = \"../status.txt\"\n"
      "[[scene]]\n[scene.time_map]\nimage = \"maps/ramp.png\"\n",
      "/gallery/piece/piece.toml");
  EXPECT_EQ(c.source.spec, "file:/gallery/piece/clips/a.mp4?loop=1&fps=25");
  EXPECT_EQ(c.source.fallback, "/gallery/piece/b.mp4");
  EXPECT_EQ(c.output.status_file, "/gallery/status.txt");
  EXPECT_EQ(c.scenes[0].time_map.image, "/gallery/piece/maps/ramp.png");
}

TEST(Config, AbsolutePathsAndOtherSchemesStay) {
  const Config c = parse_ok(
      "[source]\nspec = \"virtual:walker?size=320x180&fps=25&seed=3\"\nfallback = \"file:/media/b.mp4\"\n"
      "[[scene]]\n[scene.time_map]\nimage = \"/maps/ramp.png\"\n",
      "/gallery/piece.toml");
  EXPECT_EQ(c.source.spec, "virtual:walker?size=320x180&fps=25&seed=3");
  EXPECT_EQ(c.source.fallback, "file:/media/b.mp4");
  EXPECT_EQ(c.scenes[0].time_map.image, "/maps/ramp.png");
}

TEST(Config, LoadConfigReadsTheFileAndResolvesNextToIt) {
  test::ScratchDir dir;
  const std::string file = dir.file("piece.toml");
  test::write_file(file, "[source]\nspec = \"clip.mp4\"\n[[scene]]\nname = \"a\"\n[[scene]]\nname = \"b\"\n");
  auto c = load_config(file);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->path, file);
  EXPECT_EQ(c->source.spec, (fs::absolute(dir.path()) / "clip.mp4").lexically_normal().string());
  EXPECT_EQ(c->scenes.size(), 2U);

  auto missing = load_config(dir.file("nope.toml"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind, ErrorKind::BadInput);
  EXPECT_EQ(missing.error().message, dir.file("nope.toml") + ": no such file");
}

TEST(Config, ScheduleAndClock) {
  const Config c = parse_ok(
      "[[scene]]\nname = \"calm\"\n"
      "[schedule]\nopen = [\"10:00-18:00\", \"20:00-02:00\", \"9:30-24:00\"]\ndays = [\"sat\", \"sun\"]\n"
      "idle = \"calm\"\n"
      "[clock]\nvirtual_start = 2026-12-13T09:59:30\n");
  EXPECT_EQ(c.schedule.open.size(), 3U);
  EXPECT_EQ(c.schedule.days, (std::vector<std::string>{"sat", "sun"}));
  EXPECT_EQ(c.schedule.idle, "calm");
  EXPECT_EQ(c.clock.virtual_start, "2026-12-13T09:59:30");
  EXPECT_EQ(parse_ok("[clock]\nvirtual_start = \"2028-02-29T23:00:00\"\n").clock.virtual_start, "2028-02-29T23:00:00");
}

TEST(Config, AnimatableParamsPerEffect) {
  EXPECT_EQ(animatable_params(EffectKind::Planes),
            (std::vector<std::string>{"front.age", "front.tilt_x", "front.tilt_y", "back.age", "back.tilt_x",
                                      "back.tilt_y", "step"}));
  EXPECT_EQ(animatable_params(EffectKind::TimeMap), (std::vector<std::string>{"gain", "offset", "depth"}));
  EXPECT_EQ(animatable_params(EffectKind::LiquidTime),
            (std::vector<std::string>{"depth", "radius", "attack", "relax"}));
  EXPECT_EQ(animatable_params(EffectKind::Visitors), (std::vector<std::string>{"attack", "relax", "hold"}));
  EXPECT_TRUE(animatable_params(EffectKind::Passthrough).empty());
}

TEST(Config, VisitorEffect) {
  const Config c = parse_ok(
      "[buffer]\nframes = 60\n[[scene]]\neffect = \"visitors\"\n[scene.visitors]\nmode = \"echo\"\ncopies = 4\n"
      "spacing = 10\nsize = 0.1\naspect = 3\nmargin = 0.05\nafter = \"250ms\"\nevery = 2\nhold = \"1m\"\n"
      "attack = 0.5\nrelax = 4\nfield_divisor = 8\nkey = 0\n");
  const VisitorEffectConfig& v = c.scenes[0].visitors;
  EXPECT_EQ(c.scenes[0].effect, EffectKind::Visitors);
  EXPECT_EQ(v.mode, VisitorMode::Echo);
  EXPECT_EQ(v.copies, 4);
  EXPECT_EQ(v.spacing, 10);
  EXPECT_DOUBLE_EQ(v.size, 0.1);
  EXPECT_DOUBLE_EQ(v.aspect, 3.0);
  EXPECT_DOUBLE_EQ(v.margin, 0.05);
  EXPECT_DOUBLE_EQ(v.after, 0.25);
  EXPECT_DOUBLE_EQ(v.every, 2.0);
  EXPECT_DOUBLE_EQ(v.hold, 60.0);
  EXPECT_DOUBLE_EQ(v.attack, 0.5);
  EXPECT_DOUBLE_EQ(v.relax, 4.0);
  EXPECT_EQ(v.field_divisor, 8);
  EXPECT_EQ(v.key, 0);
  // A short buffer's default spacing fits it (3 copies in 10 frames: 3 apart).
  EXPECT_EQ(parse_ok("[buffer]\nframes = 10\n[[scene]]\neffect = \"visitors\"\n").scenes[0].visitors.spacing, 3);
}

TEST(ConfigErrors, VisitorEffect) {
  EXPECT_EQ(error_of("[[scene]]\n[scene.visitors]\nmode = \"melt\"\n"),
            "piece.toml:3:8: scene[0].visitors.mode: \"melt\" is not a choice (expected freeze, echo or remove)");
  EXPECT_EQ(error_of("[buffer]\nframes = 30\n[[scene]]\n[scene.visitors]\nmode = \"echo\"\ncopies = 4\nspacing = 8\n"),
            "piece.toml:7:11: scene[0].visitors.spacing: copies * spacing = 32 frames does not fit the 30-frame "
            "buffer (expected at most 29)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.visitors]\ncopies = 16\n"),
            "piece.toml:3:10: scene[0].visitors.copies: 16 is out of range (expected 1..15)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.visitors]\nrelax = 0\n"),
            "piece.toml:3:9: scene[0].visitors.relax: 0 is out of range (expected 0.01..600)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.visitors]\nshape = \"round\"\n"),
            "piece.toml:3:1: scene[0].visitors.shape: unknown key (expected one of mode, size, aspect, margin, after, "
            "every, hold, copies, spacing, attack, relax, field_divisor or key)");
  EXPECT_EQ(error_of("[[scene]]\neffect = \"visitors\"\n[[scene.animate]]\nparam = \"depth\"\nkeys = [[0, 1]]\n"),
            "piece.toml:4:9: scene[0].animate[0].param: \"depth\" cannot be animated in effect visitors (expected "
            "attack, relax or hold)");
}

TEST(Config, ScriptedVisitorsAndTracks) {
  const Config c = parse_ok(
      "[presence]\nmode = \"script\"\n"
      "[[presence.script]]\nweight = 0.5\nkeys = [[0, 0.1, 0.5], [10, 0.9, 0.5]]\n"
      "[[scene]]\neffect = \"planes\"\n"
      "[[scene.animate]]\nparam = \"front.tilt_x\"\nkeys = [[0, 0], [5, 60.5]]\nease = \"linear\"\n"
      "repeat = \"ping-pong\"\n");
  ASSERT_EQ(c.presence.script.size(), 1U);
  EXPECT_DOUBLE_EQ(c.presence.script[0].weight, 0.5);
  ASSERT_EQ(c.presence.script[0].keys.size(), 2U);
  EXPECT_DOUBLE_EQ(c.presence.script[0].keys[1].at, 10.0);
  EXPECT_DOUBLE_EQ(c.presence.script[0].keys[1].x, 0.9);
  ASSERT_EQ(c.scenes[0].animate.size(), 1U);
  const EaseTrack& t = c.scenes[0].animate[0];
  EXPECT_EQ(t.param, "front.tilt_x");
  EXPECT_EQ(t.keys[1], (std::array<double, 2>{5.0, 60.5}));
  EXPECT_EQ(t.ease, Ease::Linear);
  EXPECT_EQ(t.repeat, Repeat::PingPong);
}

// ---- errors: one line, FILE:LINE:COLUMN: KEY.PATH: problem (expected ...) ------

TEST(ConfigErrors, OutOfRange) {
  EXPECT_EQ(error_of("[[scene]]\n[[scene]]\n[scene.liquid]\nradius = 1.5\n"),
            "piece.toml:4:10: scene[1].liquid.radius: 1.5 is out of range (expected 0..1)");
  EXPECT_EQ(error_of("[buffer]\nframes = 5000\n"),
            "piece.toml:2:10: buffer.frames: 5000 is out of range (expected 2..4096)");
  EXPECT_EQ(error_of("[buffer]\nframes = 30\n[[scene]]\n[scene.liquid]\ndepth = 30\n"),
            "piece.toml:5:9: scene[0].liquid.depth: 30 is out of range (expected 0..29)");
  EXPECT_EQ(error_of("[[scene]]\nduration = 0\n"),
            "piece.toml:2:12: scene[0].duration: 0 is out of range (expected > 0)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.liquid]\nrelax = \"20m\"\n"),
            "piece.toml:3:9: scene[0].liquid.relax: \"20m\" is out of range (expected 0.01..600 seconds)");
  EXPECT_EQ(error_of("[presence.tracker]\nscale = nan\n"),
            "piece.toml:2:9: presence.tracker.scale: nan is not a finite number (expected 0.05..1)");
}

TEST(ConfigErrors, UnknownKeysAnywhere) {
  EXPECT_EQ(error_of("[buffer]\nframes = 10\nfrmes = 3\n"),
            "piece.toml:3:1: buffer.frmes: unknown key (expected one of frames, step or prefill)");
  EXPECT_EQ(error_of("colour = 1\n"),
            "piece.toml:1:1: colour: unknown key (expected one of source, buffer, render, output, presence, scene, "
            "playlist, schedule, clock or status)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.planes]\nfront = { age = 3, tilt = 2 }\n"),
            "piece.toml:3:20: scene[0].planes.front.tilt: unknown key (expected one of age, tilt_x, tilt_y, "
            "origin, u or v)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.timemap]\n"),
            "piece.toml:2:8: scene[0].timemap: unknown key (expected one of name, effect, duration, transition, "
            "planes, time_map, liquid, surface, visitors or animate)");
  // The first unknown key in file order, not in alphabetical order.
  EXPECT_EQ(error_of("[render]\nzz = 1\naa = 2\n").substr(0, 24), "piece.toml:2:1: render.z");
}

TEST(ConfigErrors, WrongTypes) {
  EXPECT_EQ(error_of("[buffer]\nframes = \"many\"\n"),
            "piece.toml:2:10: buffer.frames: got a string (expected an integer 2..4096)");
  EXPECT_EQ(error_of("[buffer]\nstep = 2.5\n"),
            "piece.toml:2:8: buffer.step: 2.5 is not a whole number (expected an integer 1..1000)");
  EXPECT_EQ(error_of("[buffer]\nprefill = 1\n"),
            "piece.toml:2:11: buffer.prefill: got an integer (expected true or false)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.liquid]\nradius = \"big\"\n"),
            "piece.toml:3:10: scene[0].liquid.radius: got a string (expected a number 0..1)");
  EXPECT_EQ(error_of("buffer = 3\n"), "piece.toml:1:10: buffer: got an integer (expected a table)");
  EXPECT_EQ(error_of("[scene]\nname = \"a\"\n"), "piece.toml:1:1: scene: got a table (expected [[scene]] tables)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.planes]\nfront = { origin = [1, 2] }\n"),
            "piece.toml:3:20: scene[0].planes.front.origin: got 2 numbers (expected 3: [x, y, age])");
  EXPECT_EQ(error_of("[[scene]]\nduration = \"30 seconds\"\n"),
            "piece.toml:2:12: scene[0].duration: \"30 seconds\" is not a duration (expected seconds, or a string "
            "like \"30s\", \"2m\", \"1h\", \"500ms\")");
}

TEST(ConfigErrors, EnumValues) {
  EXPECT_EQ(error_of("[render]\ninterpolation = \"bicubic\"\n"),
            "piece.toml:2:17: render.interpolation: \"bicubic\" is not a choice (expected nearest, linear or cubic)");
  EXPECT_EQ(error_of("[[scene]]\neffect = \"melt\"\n"),
            "piece.toml:2:10: scene[0].effect: \"melt\" is not a choice (expected passthrough, planes, time-map, "
            "liquid-time, surface or visitors)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.time_map]\npolarity = \"grey\"\n"),
            "piece.toml:3:12: scene[0].time_map.polarity: \"grey\" is not a choice (expected black-oldest, "
            "white-oldest or grey-now)");
}

TEST(ConfigErrors, KeyframeTimesMustIncrease) {
  EXPECT_EQ(error_of("[[scene]]\neffect = \"time-map\"\n[[scene.animate]]\nparam = \"gain\"\n"
                     "keys = [[0, 1], [2, 3], [2, 4]]\n"),
            "piece.toml:5:26: scene[0].animate[0].keys[2][0]: time 2 is not after the previous key's 2 (expected "
            "increasing times)");
  EXPECT_EQ(error_of("[[presence.script]]\nkeys = [[5, 0.5, 0.5], [1, 0.5, 0.5]]\n"),
            "piece.toml:2:25: presence.script[0].keys[1][0]: time 1 is not after the previous key's 5 (expected "
            "increasing times)");
  EXPECT_EQ(error_of("[[presence.script]]\nkeys = [[0, 1.5, 0.5]]\n"),
            "piece.toml:2:13: presence.script[0].keys[0][1]: 1.5 is out of range (expected 0..1)");
  EXPECT_EQ(error_of("[[presence.script]]\nweight = 2\n"),
            "piece.toml:1:1: presence.script[0].keys: missing (expected keys = [[seconds, x, y], ...])");
}

TEST(ConfigErrors, AnimatedParams) {
  EXPECT_EQ(error_of("[[scene]]\neffect = \"time-map\"\n[[scene.animate]]\nparam = \"radius\"\nkeys = [[0, 1]]\n"),
            "piece.toml:4:9: scene[0].animate[0].param: \"radius\" cannot be animated in effect time-map (expected "
            "gain, offset or depth)");
  EXPECT_EQ(error_of("[[scene]]\n[[scene.animate]]\nparam = \"gain\"\nkeys = [[0, 1]]\n"),
            "piece.toml:3:9: scene[0].animate[0].param: \"gain\" cannot be animated in effect passthrough (expected "
            "no [[scene.animate]]: effect passthrough has no animatable parameters)");
  EXPECT_EQ(error_of("[[scene]]\neffect = \"planes\"\n[scene.planes]\nfront = { origin = [0, 0, 5] }\n"
                     "[[scene.animate]]\nparam = \"front.tilt_x\"\nkeys = [[0, 1]]\n"),
            "piece.toml:6:9: scene[0].animate[0].param: \"front.tilt_x\" animates the short form but "
            "scene[0].planes.front is given in the full form (expected { age, tilt_x, tilt_y })");
  // back.* is fine while only the front plane is in the full form.
  parse_ok(
      "[[scene]]\neffect = \"planes\"\n[scene.planes]\nfront = { origin = [0, 0, 5] }\n"
      "[[scene.animate]]\nparam = \"back.age\"\nkeys = [[0, 1]]\n");
  EXPECT_EQ(error_of("[[scene]]\neffect = \"liquid-time\"\n[[scene.animate]]\nkeys = [[0, 1]]\n"),
            "piece.toml:3:1: scene[0].animate[0].param: missing (expected depth, radius, attack or relax)");
  EXPECT_EQ(error_of("[[scene]]\neffect = \"liquid-time\"\n[[scene.animate]]\nparam = \"radius\"\n"
                     "keys = [[0, 0.5], [1, 2]]\n"),
            "piece.toml:5:23: scene[0].animate[0].keys[1][1]: 2 is out of range (expected 0..1)");
}

TEST(ConfigErrors, PlaneForms) {
  EXPECT_EQ(error_of("[[scene]]\n[scene.planes]\nback = { age = 3, u = [1, 0, 0] }\n"),
            "piece.toml:3:8: scene[0].planes.back: mixes the short form (age, tilt_x, tilt_y) with the full form "
            "(origin, u, v) (expected one of the two)");
  EXPECT_EQ(error_of("[[scene]]\n[scene.planes]\nmode = \"explicit\"\n"),
            "piece.toml:2:1: scene[0].planes.planes: mode explicit needs at least 1 plane, got 0 (expected planes = "
            "[ { age = ... }, ... ])");
  EXPECT_EQ(error_of("[[scene]]\n[scene.planes]\nplanes = [ { age = 1 }, 3 ]\n"),
            "piece.toml:3:25: scene[0].planes.planes[1]: got an integer (expected { age, tilt_x, tilt_y } or "
            "{ origin, u, v })");
}

TEST(ConfigErrors, SceneLevelChecks) {
  EXPECT_EQ(error_of("[[scene]]\nduration = 10\ntransition = 12\n"),
            "piece.toml:3:14: scene[0].transition: 12 is longer than the duration 10 (expected 0..10)");
  EXPECT_EQ(error_of("[[scene]]\nname = \"a\"\n[[scene]]\nname = \"a\"\n"),
            "piece.toml:4:8: scene[1].name: \"a\" is already the name of scene[0] (expected unique names)");
  EXPECT_EQ(error_of("[[scene]]\nname = \"scene-2\"\n[[scene]]\n"),
            "piece.toml:3:1: scene[1].name: \"scene-2\" is already the name of scene[0] (expected unique names)");
  EXPECT_EQ(error_of("[[scene]]\nname = \"a\"\n[schedule]\nidle = \"b\"\n"),
            "piece.toml:4:8: schedule.idle: \"b\" is not a scene (expected one of black, a)");
  EXPECT_EQ(error_of("[presence]\nmode = \"script\"\n"),
            "piece.toml:2:8: presence.mode: mode script without visitors (expected at least one [[presence.script]])");
}

TEST(ConfigErrors, ScheduleAndClock) {
  EXPECT_EQ(error_of("[schedule]\nopen = [\"10:00-18:00\", \"10-18\"]\n"),
            "piece.toml:2:24: schedule.open[1]: \"10-18\" is not an opening time (expected \"HH:MM-HH:MM\", e.g. "
            "\"10:00-18:00\")");
  EXPECT_NE(error_of("[schedule]\nopen = [\"10:60-18:00\"]\n").find("schedule.open[0]"), std::string::npos);
  EXPECT_NE(error_of("[schedule]\nopen = [\"24:00-02:00\"]\n").find("schedule.open[0]"), std::string::npos);
  EXPECT_EQ(error_of("[schedule]\ndays = [\"monday\"]\n"),
            "piece.toml:2:9: schedule.days[0]: \"monday\" is not a day (expected mon, tue, wed, thu, fri, sat or sun)");
  EXPECT_EQ(error_of("[clock]\nvirtual_start = \"2026-02-30T10:00:00\"\n"),
            "piece.toml:2:17: clock.virtual_start: \"2026-02-30T10:00:00\" is not a date and time (expected a local "
            "date and time \"YYYY-MM-DDTHH:MM:SS\", e.g. \"2026-12-13T09:59:30\")");
}

TEST(ConfigErrors, TomlSyntax) {
  EXPECT_EQ(error_of("[buffer]\nframes = = 3\n"),
            "piece.toml:2:10: TOML syntax error: could not determine value type (while parsing value)");
  const std::string duplicate = error_of("[buffer]\nframes = 3\nframes = 4\n");
  EXPECT_EQ(duplicate.rfind("piece.toml:3:", 0), 0U) << duplicate;
  EXPECT_NE(duplicate.find("TOML syntax error"), std::string::npos) << duplicate;
  const std::string string_error = error_of("[source]\nspec = \"abc\n", "dir/x.toml");
  EXPECT_EQ(string_error.rfind("dir/x.toml:2:", 0), 0U) << string_error;
}

// Found by fuzz/config_fuzz: a TOML escape ("\n", "\u0001") in a string or a
// quoted key, or a raw '\r' in a syntax error, came out raw inside the
// message, breaking the one-line rule: they are spelled back as escapes.
TEST(ConfigErrors, ControlCharactersInUserTextStayEscaped) {
  EXPECT_EQ(error_of("[schedule]\nopen = [\"10:00-2\\n\\t\\u0001\\\\\"]\n"),
            "piece.toml:2:9: schedule.open[0]: \"10:00-2\\n\\t\\u0001\\\\\" is not an opening time (expected "
            "\"HH:MM-HH:MM\", e.g. \"10:00-18:00\")");
  EXPECT_EQ(error_of("[buffer]\n\"fr\\nmes\" = 3\n"),
            "piece.toml:2:1: buffer.\"fr\\nmes\": unknown key (expected one of frames, step or prefill)");
  EXPECT_EQ(error_of("[[scene]]\neffect = \"time\\rmap\"\n").find('\r'), std::string::npos);
  // And in what toml++ quotes back from a syntax error (a raw carriage return).
  EXPECT_EQ(error_of("[playlist]\nloop = fa\rse\n"),
            "piece.toml:2:10: TOML syntax error: expected 'false', saw 'fa\\r' (while parsing boolean)");
}

// ---- dump --------------------------------------------------------------------

void expect_round_trip(const std::string& text, const std::string& name) {
  SCOPED_TRACE(text);
  auto first = parse_config(text, name);
  ASSERT_TRUE(first) << first.error().message;
  const std::string dumped = dump_config(*first);
  auto second = parse_config(dumped, name);
  ASSERT_TRUE(second) << second.error().message << "\n" << dumped;
  EXPECT_EQ(dump_config(*second), dumped);
  ASSERT_EQ(second->scenes.size(), first->scenes.size());
  for (std::size_t k = 0; k < first->scenes.size(); ++k) {
    const PlanesConfig& a = first->scenes[k].planes;
    const PlanesConfig& b = second->scenes[k].planes;
    EXPECT_EQ(a.front.origin, b.front.origin);
    EXPECT_EQ(a.front.u, b.front.u);
    EXPECT_EQ(a.front.v, b.front.v);
    EXPECT_EQ(a.front.short_form, b.front.short_form);
    EXPECT_EQ(a.back.origin, b.back.origin);
    EXPECT_EQ(a.planes.size(), b.planes.size());
  }
  EXPECT_EQ(first->source.spec, second->source.spec);
  EXPECT_EQ(first->schedule.open, second->schedule.open);
}

TEST(ConfigDump, RoundTrips) {
  expect_round_trip("", "piece.toml");
  expect_round_trip(
      "[source]\nspec = \"file:clip \\\"1\\\".mp4?loop=1\"\nfallback = \"virtual:noise?seed=4\"\n"
      "[buffer]\nframes = 300\nstep = 2\nprefill = false\n"
      "[render]\nthreads = 4\ninterpolation = \"cubic\"\nprewarm = \"1ms\"\n"
      "[output]\nstatus_file = \"status.txt\"\n"
      "[presence]\nmode = \"script\"\n[presence.tracker]\nscale = 0.1\n[presence.osc]\nport = 9000\ntimeout = \"3s\"\n"
      "[[presence.script]]\nkeys = [[0, 0.1, 0.2], [1.5, 0.3, 0.4], [3, 0.5, 0.6], [4, 0.7, 0.8], [5, 0.9, 1]]\n"
      "[[presence.script]]\nweight = 0.25\nkeys = [[2, 0.5, 0.5]]\n"
      "[[scene]]\nname = \"sweep\"\neffect = \"planes\"\nduration = \"1m\"\ntransition = 0.1\n"
      "[scene.planes]\nmode = \"interpolate\"\nfront = { age = 30, tilt_x = 60 }\n"
      "back = { origin = [0.1, 0.2, 0.3], u = [1, 0, 1e-7], v = [0, 1, 1e20] }\n"
      "planes = [ { age = 1 }, { age = 2, tilt_y = 3 }, { origin = [0, 0, 1] } ]\n"
      "[[scene.animate]]\nparam = \"front.age\"\nkeys = [[0, 0], [10, 119]]\nrepeat = \"loop\"\n"
      "[[scene.animate]]\nparam = \"step\"\nkeys = [[0, 0.1]]\nease = \"step\"\n"
      "[[scene]]\neffect = \"time-map\"\n[scene.time_map]\nimage = \"/maps/m.exr\"\ngenerator = \"noise\"\n"
      "polarity = \"grey-now\"\nseed = 4294967295\n"
      "[[scene]]\neffect = \"liquid-time\"\n[scene.liquid]\ndepth = 100\nradius = 0.3333333333333333\n"
      "relax = \"500ms\"\n"
      "[playlist]\norder = \"shuffle\"\nloop = false\nseed = 7\n"
      "[schedule]\nopen = [\"10:00-18:00\", \"20:00-02:00\"]\ndays = [\"mon\", \"fri\"]\nidle = \"sweep\"\n"
      "[clock]\nvirtual_start = \"2026-12-13T09:59:30\"\n",
      "/gallery/piece.toml");
  expect_round_trip("[buffer]\nframes = 10\n[[scene]]\neffect = \"liquid-time\"\nduration = 0.25\n", "rel/p.toml");
}

// Found by fuzz/config_fuzz: with no [[scene]] and a buffer under 61 frames
// the implicit scene kept the 60-frame liquid depth, so the dump (every
// default written out) was refused as out of range when read again.
TEST(ConfigDump, TheImplicitSceneOfAShortBufferRoundTrips) {
  const Config c = parse_ok("[buffer]\nframes = 45\n");
  ASSERT_EQ(c.scenes.size(), 1U);
  EXPECT_DOUBLE_EQ(c.scenes[0].liquid.depth, 44.0);
  expect_round_trip("[buffer]\nframes = 45\n", "piece.toml");
  expect_round_trip("[buffer]\nframes = 2\n", "piece.toml");
}

TEST(ConfigDump, WritesEveryDefaultInAStableOrder) {
  const std::string text = dump_config(parse_ok(""));
  const char* keys[] = {"[source]",
                        "spec = \"virtual:shapes?size=640x360&fps=30\"",
                        "[buffer]",
                        "frames = 120",
                        "[render]",
                        "[output]",
                        "[presence]",
                        "[presence.tracker]",
                        "[presence.osc]",
                        "[[scene]]",
                        "name = \"passthrough\"",
                        "duration = 30.0",
                        "[scene.planes]",
                        "front = { age = 0.0, tilt_x = 0.0, tilt_y = 0.0 }",
                        "[scene.time_map]",
                        "depth = -1.0",
                        "[scene.liquid]",
                        "[playlist]",
                        "[schedule]",
                        "open = []",
                        "idle = \"black\"",
                        "[clock]",
                        "[status]",
                        "listen = \"\""};
  std::size_t at = 0;
  for (const char* key : keys) {
    const std::size_t found = text.find(key, at);
    ASSERT_NE(found, std::string::npos) << key << " after offset " << at << " in\n" << text;
    at = found;
  }
  EXPECT_EQ(dump_config(parse_ok("")), text);
}

TEST(ConfigDump, StatusPageRoundTrips) {
  expect_round_trip("[status]\nlisten = \"127.0.0.1:8088\"\n", "piece.toml");
  expect_round_trip("[status]\nlisten = \"*:8088\"\ntoken = \"abcdefghijklmnop-_.~0123\"\n", "piece.toml");
  const Config c = parse_ok("[status]\nlisten = \"[::1]:0\"\n");
  EXPECT_EQ(c.status.listen, "[::1]:0");
  EXPECT_NE(dump_config(c).find("[status]\nlisten = \"[::1]:0\"\ntoken = \"\"\n"), std::string::npos);
}

TEST(ConfigErrors, StatusPage) {
  EXPECT_EQ(error_of("[status]\nlisten = \"0.0.0.0:80\"\n"),
            "piece.toml:1:1: status.token: missing (expected a token of at least 16 characters: \"0.0.0.0:80\" "
            "opens the status page beyond this machine)");
  EXPECT_EQ(error_of("[status]\nlisten = 8088\n"),
            "piece.toml:2:10: status.listen: got an integer (expected a string)");
  EXPECT_EQ(error_of("[status]\nlisten = \"127.0.0.1:99999\"\n"),
            "piece.toml:2:10: status.listen: \"127.0.0.1:99999\" has no port 0..65535 (expected \"PORT\", "
            "\"HOST:PORT\" or \"[IPV6]:PORT\", e.g. \"127.0.0.1:8088\")");
}

TEST(ConfigDump, FullFormPlanesStayFull) {
  const Config c = parse_ok("[[scene]]\n[scene.planes]\nfront = { origin = [0, 0, 4] }\n");
  const std::string text = dump_config(c);
  EXPECT_NE(text.find("front = { origin = [0.0, 0.0, 4.0], u = [1.0, 0.0, 0.0], v = [0.0, 1.0, 0.0] }"),
            std::string::npos)
      << text;
}

// Every choice a config can make has one spelling, read back to the same
// value: the tables the reader, the dump and the messages share.
template <class E, std::size_t N>
void expect_one_spelling_each(const std::array<EnumName<E>, N>& names) {
  for (std::size_t k = 0; k < N; ++k) {
    EXPECT_FALSE(names[k].name.empty());
    EXPECT_EQ(enum_from<E>(names, names[k].name), names[k].value) << names[k].name;
    EXPECT_EQ(name_of<E>(names, names[k].value), names[k].name);
    for (std::size_t j = 0; j < k; ++j) {
      EXPECT_NE(names[j].name, names[k].name);
      EXPECT_NE(names[j].value, names[k].value) << names[k].name;
    }
  }
  EXPECT_FALSE(enum_from<E>(names, "no-such-choice"));
}

TEST(ConfigChoices, EveryChoiceHasOneSpellingThatReadsBack) {
  expect_one_spelling_each(kInterpolations);
  expect_one_spelling_each(kPresenceModes);
  expect_one_spelling_each(kEffectKinds);
  expect_one_spelling_each(kPlaylistOrders);
  expect_one_spelling_each(kPlaneModes);
  expect_one_spelling_each(kPlaneCycles);
  expect_one_spelling_each(kAxesInterpolations);
  expect_one_spelling_each(kMapGenerators);
  expect_one_spelling_each(kMapPolarities);
  expect_one_spelling_each(kMapFits);
  expect_one_spelling_each(kFalloffs);
  expect_one_spelling_each(kEases);
  expect_one_spelling_each(kRepeats);
  EXPECT_EQ(names_of<Ease>(kEases), "linear, in, out, in-out or step");
}

}  // namespace
}  // namespace stfx
