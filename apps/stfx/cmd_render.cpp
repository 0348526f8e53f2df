// stfx render INPUT -o OUTPUT: the thesis's algorithm end to end. Load the
// STV, build the N sampling planes (explicit, parallel or interpolated front
// to back) or surfaces (a surface file: warped, parallel or explicit), sample
// one output frame per plane or surface, write them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "cli_common.h"
#include "clip_renderers.h"
#include "commands.h"
#include "core/atomic_output.h"
#include "core/interrupt.h"
#include "geometry/plane_file.h"
#include "geometry/slicing.h"
#include "geometry/surface_file.h"
#include "io/load.h"
#include "object_render.h"
#include "sampling/colour.h"
#include "sampling/frame_sampler.h"
#include "sampling/surface_frames.h"

namespace stfx::cli {

namespace {

struct RenderArguments {
  std::string input;
  std::string output;
  std::string planes_file;
  std::string front;
  std::string back;
  std::string mode;
  std::optional<int> slices;  // not given: one frame per key plane
  std::string axes = "linear";
  bool constrain_z = false;
  std::string interp = "linear";
  std::string size;
  int background = 0;
  std::string frames;
  int threads = 0;
  std::string renderer = "software";
  bool force = false;
  bool progress = false;
  std::string save_planes;
  std::string surfaces_file;
  std::string save_surfaces;
  double scale = 1.0;
  ObjectRenderArguments object;  // --object: an effect on one object
  std::string codec;
  int crf = -1;
  InputArguments in;
};

// The key planes, and the plane file's own slices/mode (the options win).
Result<PlaneFile> key_planes(const RenderArguments& args) {
  if (!args.planes_file.empty() && !args.front.empty()) return bad_input("give either --planes or --front, not both");
  if (!args.planes_file.empty()) {
    if (!args.back.empty()) return bad_input("--back goes with --front, not with --planes");
    return read_plane_file_with_settings(args.planes_file);
  }
  if (args.front.empty()) return bad_input("no sampling planes: give --planes FILE or --front 'O;U;V'");
  PlaneFile keys;
  auto front = parse_plane_argument(args.front, "--front");
  if (!front) return front.error();
  keys.planes.push_back(*front);
  if (!args.back.empty()) {
    auto back = parse_plane_argument(args.back, "--back");
    if (!back) return back.error();
    keys.planes.push_back(*back);
  }
  return keys;
}

Result<SliceOptions> slice_options(const RenderArguments& args, std::size_t key_count) {
  SliceOptions options;
  options.slices = args.slices.value_or(0);
  options.constrain_t = args.constrain_z;
  if (args.axes == "linear") {
    options.axes = AxesInterpolation::Linear;
  } else if (args.axes == "slerp") {
    options.axes = AxesInterpolation::Slerp;
  } else {
    return bad_input("--axes: '" + args.axes + "' is not one of linear, slerp");
  }
  if (args.mode.empty()) {
    // Default: one frame per plane, unless --slices asks for more.
    options.mode = !args.slices ? SliceMode::Explicit : (key_count >= 2 ? SliceMode::Interpolate : SliceMode::Parallel);
  } else if (args.mode == "explicit") {
    options.mode = SliceMode::Explicit;
  } else if (args.mode == "parallel") {
    options.mode = SliceMode::Parallel;
  } else if (args.mode == "interpolate") {
    options.mode = SliceMode::Interpolate;
  } else {
    return bad_input("--mode: '" + args.mode + "' is not one of explicit, parallel, interpolate");
  }
  return options;
}

// --surfaces goes alone: the plane options do not apply to it.
Result<void> check_surface_options(const RenderArguments& args) {
  if (args.surfaces_file.empty()) {
    if (!args.save_surfaces.empty()) return bad_input("--save-surfaces goes with --surfaces");
    return {};
  }
  const std::pair<bool, const char*> planes_only[] = {{!args.planes_file.empty(), "--planes"},
                                                      {!args.front.empty(), "--front"},
                                                      {!args.back.empty(), "--back"},
                                                      {!args.mode.empty(), "--mode"},
                                                      {args.axes != "linear", "--axes"},
                                                      {args.constrain_z, "--constrain-z"},
                                                      {!args.save_planes.empty(), "--save-planes"}};
  for (const auto& [given, name] : planes_only) {
    if (given) return bad_input(std::string(name) + " is for planes: give either --surfaces or plane options");
  }
  return {};
}

// The clip's frames along each plane, through the renderers that hold its
// components, into the writer.
Result<void> render_planes(FrameSampler& sampler, const std::vector<Plane>& planes, Frame& frame, FrameWriter& writer,
                           Progress& progress) {
  for (std::size_t k = 0; k < planes.size(); ++k) {
    if (interrupted()) return interrupted_error(std::string(interrupt_name()) + "; no output was written");
    STFX_TRY(sampler.sample(planes[k], frame));
    STFX_TRY(writer.write(frame));
    progress.update(k + 1);
  }
  return {};
}

Result<void> render_surfaces(SurfaceFrames& frames, int count, Frame& frame, FrameWriter& writer, Progress& progress) {
  for (int k = 0; k < count; ++k) {
    if (interrupted()) return interrupted_error(std::string(interrupt_name()) + "; no output was written");
    STFX_TRY(frames.sample(k, frame));
    STFX_TRY(writer.write(frame));
    progress.update(static_cast<std::size_t>(k) + 1);
  }
  return {};
}

// --object goes with its own options only: the frames are the input's.
int run_render_object(const RenderArguments& args) {
  const std::pair<bool, const char*> sampling_only[] = {{!args.planes_file.empty(), "--planes"},
                                                        {!args.front.empty(), "--front"},
                                                        {!args.back.empty(), "--back"},
                                                        {!args.mode.empty(), "--mode"},
                                                        {args.slices.has_value(), "--slices"},
                                                        {args.axes != "linear", "--axes"},
                                                        {args.constrain_z, "--constrain-z"},
                                                        {args.interp != "linear", "--interp"},
                                                        {!args.size.empty(), "--size"},
                                                        {args.scale != 1.0, "--scale"},
                                                        {!args.save_planes.empty(), "--save-planes"},
                                                        {!args.surfaces_file.empty(), "--surfaces"},
                                                        {!args.save_surfaces.empty(), "--save-surfaces"}};
  for (const auto& [given, name] : sampling_only) {
    if (given)
      return report(
          bad_input(std::string(name) + " does not go with --object (an object effect keeps the clip's frames)"));
  }
  if (args.object.effect.empty()) return report(bad_input("--object needs --object-effect EFFECT"));
  ObjectRenderArguments object = args.object;
  object.input = args.input;
  object.output = args.output;
  object.frames = args.frames;
  object.threads = args.threads;
  object.force = args.force;
  object.progress = args.progress;
  object.codec = args.codec;
  object.crf = args.crf;
  object.renderer = args.renderer;
  object.in = args.in;
  return run_object_render(object);
}

int run_render(const RenderArguments& args) {
  if (!args.object.mask.empty()) return run_render_object(args);
  if (!args.object.effect.empty()) return report(bad_input("--object-effect goes with --object MASK"));
  if (args.object.camera != "auto" || args.object.feather != 1) {
    return report(bad_input("--camera and --feather go with --object MASK"));
  }
  if (args.slices && *args.slices < 1)
    return report(
        bad_input("--slices " + std::to_string(*args.slices) + ": must be at least 1 (the number of output frames)"));
  if (args.background < 0 || args.background > 255) return report(bad_input("--background must be 0..255"));
  auto options = input_options(args.in);
  if (!options) return report(options.error());
  auto budget = memory_budget(args.in);
  if (!budget) return report(budget.error());
  auto interpolation = parse_interpolation(args.interp);
  if (!interpolation) return report(interpolation.error());
  FrameRange range;
  if (!args.frames.empty()) {
    auto parsed = parse_frame_range(args.frames);
    if (!parsed) return report(parsed.error());
    range = *parsed;
  }
  if (auto checked = check_surface_options(args); !checked) return report(checked.error());
  const bool surfaces = !args.surfaces_file.empty();
  std::optional<SurfaceFile> surface_file;
  std::vector<Plane> planes;
  if (surfaces) {
    auto file = read_surface_file(args.surfaces_file, *budget);
    if (!file) return report(file.error());
    surface_file = std::move(*file);
  } else {
    auto keys = key_planes(args);
    if (!keys) return report(keys.error());
    RenderArguments effective = args;
    if (!effective.slices) effective.slices = keys->slices;
    if (effective.mode.empty()) effective.mode = keys->mode;
    auto slicing = slice_options(effective, keys->planes.size());
    if (!slicing) return report(slicing.error());
    auto made = make_slices(keys->planes, *slicing);
    if (!made) return report(made.error());
    planes = std::move(*made);
  }
  if (!(args.scale > 0 && args.scale <= 1024)) return report(bad_input("--scale must be a number in (0, 1024]"));
  for (Plane& plane : planes) {  // S times coarser pixels over the same region
    plane.u *= args.scale;
    plane.v *= args.scale;
  }
  if (auto same = check_output_is_not_input(args.input, args.output); !same) return report(same.error());
  for (const std::string* saved : {&args.save_planes, &args.save_surfaces}) {
    if (saved->empty()) continue;
    if (auto same = check_output_is_not_input(args.input, *saved); !same) return report(same.error());
    if (auto same = check_distinct_outputs(args.output, *saved); !same) return report(same.error());
    if (auto may = check_may_write(*saved, args.force); !may) return report(may.error());
  }

  auto reader = open_reader(args.input, *options);
  if (!reader) return report(reader.error());
  const StreamInfo info = (*reader)->info();
  std::size_t input_frames = 0;
  if (info.frame_count) {
    auto selected = checked_frames(range, *info.frame_count, args.input);
    if (!selected) return report(selected.error());
    input_frames = *selected;
  }
  // The surfaces' frames: their count is known before loading (the
  // volume's extent is the header's).
  std::optional<SurfacePath> path;
  if (surfaces) {
    const VolumeExtent extent{info.format.width, info.format.height, static_cast<int>(input_frames)};
    auto made = SurfacePath::create(surface_file->surfaces, surface_file->between,
                                    args.slices.value_or(surface_file->slices.value_or(0)), extent);
    if (!made) return report(bad_input(args.surfaces_file + ": " + made.error().message));
    path = std::move(*made);
  }
  const std::size_t output_frames = surfaces ? static_cast<std::size_t>(path->slices()) : planes.size();

  FrameFormat out_format{std::max(1, static_cast<int>(std::lround(info.format.width / args.scale))),
                         std::max(1, static_cast<int>(std::lround(info.format.height / args.scale))),
                         info.format.model};
  if (!args.size.empty()) {
    auto size = parse_size(args.size, "--size");
    if (!size) return report(size.error());
    out_format.width = size->width;
    out_format.height = size->height;
  }
  auto model = output_model_for(args.output, info.format.model);
  if (!model) return report(model.error());
  out_format.model = *model;

  // The renderers (one per component) and the output are chosen before
  // loading: a refusal costs nothing.
  auto renderers = open_clip_renderers(args.renderer, info.format.plane_count());
  if (!renderers) return report(renderers.error());
  // The output frame (and a frame in the clip's model when the output's
  // differs) are held beside the clip: claimed from the same budget before
  // anything is allocated.
  const auto clip_size = info.frame_count ? clip_bytes(info, range) : std::optional<std::uint64_t>(0);
  if (!clip_size) return report(bad_input(args.input + ": its size overflows"));
  // Sides are at most 32768 (parse_size): these products fit in 64 bits.
  const std::uint64_t frames_held = out_format.frame_bytes() + FrameSampler::scratch_bytes(info.format, out_format) +
                                    (surfaces ? SurfaceFrames::grid_bytes(info.format, out_format) : 0);
  if (auto fits = budget->reserve(frames_held + *clip_size, "the clip and the output frame (--size " +
                                                                std::to_string(out_format.width) + "x" +
                                                                std::to_string(out_format.height) + ")");
      !fits) {
    return report(fits.error());
  }
  budget->release(frames_held + *clip_size);
  if (auto fits = budget->reserve(frames_held, "the output frame"); !fits) return report(fits.error());

  // Open the output before loading: a refused output costs nothing.
  auto writer =
      open_writer(args.output, out_format, OutputOptions{args.force, info.fps, output_frames, args.codec, args.crf});
  if (!writer) return report(writer.error());
  warn_if_reduced(args.input, info);

  install_interrupt_handlers();
  const bool show = progress_wanted(args.progress);
  // Loaded in the order the renderer samples fastest (strips for the CPU
  // resampler, rows for a device that copies them in).
  auto loaded =
      load_clip_with_progress(**reader, args.input, range, *budget, input_frames, show,
                              renderers->first().preferred_order(*interpolation, info.format.channels(), planes));
  if (!loaded) return report(loaded.error());
  Clip clip = std::move(*loaded);
  const int depth = clip.depth();
  if (auto held = hand_over(clip, *renderers); !held) return report(held.error());

  FrameSampler sampler(renderers->borrowed(), clip.format, out_format, *interpolation,
                       static_cast<std::uint8_t>(args.background), worker_threads(args.threads));
  Frame frame;
  frame.allocate(out_format);
  Progress progress("rendering", output_frames, show);
  if (surfaces) {
    SurfaceFrames frames(*path, sampler, worker_threads(args.threads));
    if (auto written = render_surfaces(frames, path->slices(), frame, **writer, progress); !written) {
      return report(written.error());
    }
  } else if (auto written = render_planes(sampler, planes, frame, **writer, progress); !written) {
    return report(written.error());
  }
  // The plane or surface file is written with the frames, after every
  // check: a failed render leaves neither.
  if (!args.save_planes.empty()) {
    auto saved = write_plane_file(args.save_planes, planes, args.force);
    if (!saved) return report(saved.error());
  }
  if (!args.save_surfaces.empty()) {
    SurfaceFile used = *surface_file;
    used.slices = path->slices();
    auto saved = write_surface_file(args.save_surfaces, used, args.force);
    if (!saved) return report(saved.error());
  }
  auto finished = (*writer)->finish();
  if (!finished) return report(finished.error());
  progress.done();
  std::printf("stfx: wrote %s of %dx%d %s to %s (from %s)\n", count_of(output_frames, "frame").c_str(),
              out_format.width, out_format.height, to_string(out_format.model).c_str(), args.output.c_str(),
              count_of(static_cast<std::size_t>(depth), "input frame").c_str());
  return kExitOk;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArguments>();
  CLI::App* sub =
      app.add_subcommand("render", "Sample the spatio-temporal volume along planes or surfaces into new frames");
  sub->add_option("INPUT", args->input, "video, image sequence, .y4m, .qcif, .y, .raw")->required();
  sub->add_option("-o,--output", args->output, "dir/%04d.png, out.mp4/.mkv, out.y4m, out.y, out.yuv, out.raw")
      ->required();
  sub->add_option("--planes", args->planes_file, "plane file (thesis Figure 13 format)");
  sub->add_option("--front", args->front, "front plane 'ox,oy,ot;ux,uy,ut;vx,vy,vt' (origin; x step; y step)");
  sub->add_option("--back", args->back, "back plane, same form as --front");
  sub->add_option("--mode", args->mode, "explicit | parallel | interpolate (default: explicit without --slices)");
  sub->add_option("--slices", args->slices, "number of output frames N");
  sub->add_option("--axes", args->axes, "axis interpolation: linear (thesis) | slerp (rigid)");
  sub->add_flag("--constrain-z", args->constrain_z, "planes advance along t, not their normal (thesis 5.4.4)");
  sub->add_option("--interp", args->interp, "nearest | linear | cubic");
  sub->add_option("--size", args->size, "output size WxH (default: the input's)");
  sub->add_option("--background", args->background, "grey level 0..255 outside the volume (default 0)");
  sub->add_option("--frames", args->frames, "input frames A:B (A to B-1)");
  add_threads_option(*sub, args->threads, "worker threads (default: all cores)");
  sub->add_option("--renderer", args->renderer,
                  "software (default) | gles | volumepro[?options] | auto (the first that can do the job here)");
  sub->add_flag("--force", args->force, "overwrite existing outputs");
  sub->add_flag("--progress", args->progress, "show progress even when stderr is not a terminal");
  sub->add_option("--scale", args->scale,
                  "output pixels S times the planes' steps (2: half-size output of the same region)");
  sub->add_option("--save-planes", args->save_planes, "also write the N generated planes as a plane file");
  sub->add_option("--surfaces", args->surfaces_file,
                  "surface file (TOML: planes, heightfields, quadrics, bezier, nurbs, meshes; docs/formats.md)");
  sub->add_option("--save-surfaces", args->save_surfaces,
                  "also write the surface file as rendered (its slices filled in)");
  sub->add_option("--object", args->object.mask, "an object's mask (stfx segment): apply --object-effect to it");
  sub->add_option(
      "--object-effect", args->object.effect,
      "standstill@T | reverse | speed:K | remove | echo:K,D | surface:FILE (the object only; the rest plays on)");
  sub->add_option("--camera", args->object.camera,
                  "with --object: auto (default: estimated, fixed when it does not move) | fixed | moving");
  sub->add_option("--feather", args->object.feather, "with --object: pixels of the object's soft edge (default 1)");
  add_video_options(*sub, args->codec, args->crf);
  add_input_options(*sub, args->in);
  return {sub, [args] { return run_render(*args); }};
}

}  // namespace stfx::cli
