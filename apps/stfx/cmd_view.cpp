// stfx view INPUT -o view.png: the STV seen as a volume (ray casting), with
// the bounding box and the sampling planes drawn into it, so that one sees the
// spatio-temporal objects and where the planes cut them (thesis 5.4.7/5.4.8).
// Optionally also the front plane's resampled frame (--front-plane-image).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "cli_common.h"
#include "clip_renderers.h"
#include "commands.h"
#include "core/interrupt.h"
#include "geometry/plane_file.h"
#include "geometry/surface_file.h"
#include "io/load.h"
#include "object_render.h"
#include "sampling/colour.h"
#include "sampling/frame_sampler.h"
#include "view/view.h"

namespace stfx::cli {

namespace {

struct ViewArguments {
  std::string input;
  std::string output;
  std::string renderer = "auto";
  std::string mode = "composite";
  double threshold_min = ViewSettings::kUnset;
  double threshold_max = ViewSettings::kUnset;
  double threshold_range = ViewSettings::kUnset;
  double iso = 128;
  std::string object;  // --object MASK: only the object's voxels
  bool color = false;
  double azimuth = 0;
  double elevation = 0;
  double zoom = 1;
  bool perspective = false;
  std::string size;
  std::string planes_file;
  std::string surfaces_file;
  bool outline = false;
  std::string front_plane_image;
  std::string frames;
  double step = 1;
  int threads = 0;
  bool force = false;
  InputArguments in;
};

Result<ViewSettings> view_settings(const ViewArguments& args, const StreamInfo& info) {
  ViewSettings settings;
  auto mode = parse_view_mode(args.mode);
  if (!mode) return mode.error();
  settings.mode = *mode;
  settings.threshold_min = args.threshold_min;
  settings.threshold_max = args.threshold_max;
  settings.threshold_range = args.threshold_range;
  settings.iso = args.iso;
  settings.color = args.color;
  settings.camera = {args.azimuth, args.elevation, args.zoom, args.perspective};
  settings.width = info.format.width;
  settings.height = info.format.height;
  if (!args.size.empty()) {
    auto size = parse_size(args.size, "--size");
    if (!size) return size.error();
    settings.width = size->width;
    settings.height = size->height;
  }
  settings.outline = args.outline;
  if (!args.planes_file.empty()) {
    auto planes = read_plane_file(args.planes_file);
    if (!planes) return planes.error();
    settings.planes = std::move(planes.value());
  }
  settings.step = args.step;
  settings.threads = args.threads;
  STFX_TRY(check_view_settings(settings));
  return settings;
}

// The surfaces of a surface file as wireframes in the view: its front and
// back (every surface for between = "explicit"), 8 x 8 cells, each in the
// next overlay colour after the planes'.
Result<void> add_surface_lines(const SurfaceFile& file, const VolumeExtent& extent, ViewSettings& settings) {
  auto path = SurfacePath::create(file.surfaces, file.between, file.slices.value_or(0), extent);
  if (!path) return path.error();
  std::vector<int> frames;
  if (file.between == Between::Explicit) {
    for (int k = 0; k < path->slices(); ++k) frames.push_back(k);
  } else {
    frames = {0, path->slices() - 1};
  }
  for (std::size_t n = 0; n < frames.size(); ++n) {
    const int k = frames[n];
    add_wireframe([&](double u, double v) { return path->point(k, u, v); }, 8, 64,
                  overlay_colour(settings.planes.size() + n), settings.lines);
  }
  return {};
}

Result<std::unique_ptr<FrameWriter>> open_image_writer(const std::string& path, const FrameFormat& source, bool force,
                                                       FrameFormat& format) {
  auto model = output_model_for(path, source.model);
  if (!model) return model.error();
  format = {source.width, source.height, *model};
  OutputOptions options;
  options.force = force;
  options.frame_count = 1;
  return open_writer(path, format, options);
}

// Writes the frame (converted to the writer's model); finish() comes later,
// once every output of the command is written, so that a failure leaves none.
Result<void> write_one(FrameWriter& writer, const Frame& frame) {
  Frame converted;
  const Frame* out = &frame;
  if (!(writer.format() == frame.format)) {
    converted.allocate(writer.format());
    convert_frame(frame, converted);
    out = &converted;
  }
  return writer.write(*out);
}

// The volume `stfx view --object` shows: the clip's voxels (as RGB for a
// YUV clip) where the mask is >= 128, 0 elsewhere; for an iso view the
// mask itself (255 inside).
Result<Volume> object_volume(const Clip& clip, const std::vector<std::uint8_t>& mask, bool iso, MemoryBudget& budget) {
  const std::size_t depth = static_cast<std::size_t>(clip.depth());
  const std::size_t pixels = static_cast<std::size_t>(clip.format.width) * clip.format.height;
  std::optional<Volume> rgb;
  if (!iso && clip.format.model == ColourModel::Yuv420) {
    auto made = rgb_volume(clip, budget);
    if (!made) return made.error();
    rgb = std::move(*made);
  }
  const Volume& source = rgb ? *rgb : clip.components.front();
  const PlaneLayout layout = iso ? PlaneLayout{clip.format.width, clip.format.height, 1} : source.layout();
  auto created = Volume::create(layout, depth, budget, clip.source + " (its object's voxels)");
  if (!created) return created.error();
  std::vector<std::uint8_t> frame(layout.bytes());
  const auto channels = static_cast<std::size_t>(layout.channels);
  for (std::size_t t = 0; t < depth; ++t) {
    const std::uint8_t* object = mask.data() + pixels * t;
    if (iso) {
      for (std::size_t p = 0; p < pixels; ++p) frame[p] = object[p] >= 128 ? 255 : 0;
    } else {
      (void)source.copy_rows_at(t, frame.data());
      for (std::size_t p = 0; p < pixels; ++p) {
        if (object[p] < 128) std::fill_n(frame.data() + p * channels, channels, std::uint8_t{0});
      }
    }
    created->push(frame.data());
  }
  return std::move(*created);
}

int run_view(const ViewArguments& args) {
  if (!args.object.empty() && !args.front_plane_image.empty()) {
    return report(bad_input("--front-plane-image does not go with --object (the view shows only the object)"));
  }
  if (args.threshold_min != ViewSettings::kUnset && args.threshold_max != ViewSettings::kUnset &&
      args.threshold_min > args.threshold_max) {
    return report(bad_input("--threshold-min " + std::to_string(static_cast<int>(args.threshold_min)) +
                            " is above --threshold-max " + std::to_string(static_cast<int>(args.threshold_max)) +
                            ": no voxel could be shown"));
  }
  if (!args.front_plane_image.empty() && args.planes_file.empty()) {
    return report(bad_input("--front-plane-image needs --planes (its first plane is the front plane)"));
  }
  auto input = clip_input(args.in, args.frames);
  if (!input) return report(input.error());
  const InputOptions& options = input->options;
  MemoryBudget& budget = input->budget;
  const FrameRange& range = input->range;
  if (auto same = check_output_is_not_input(args.input, args.output); !same) return report(same.error());
  if (!args.front_plane_image.empty()) {
    if (auto same = check_output_is_not_input(args.input, args.front_plane_image); !same) return report(same.error());
    if (auto same = check_distinct_outputs(args.output, args.front_plane_image); !same) return report(same.error());
  }
  auto reader = open_reader(args.input, options);
  if (!reader) return report(reader.error());
  const StreamInfo info = (*reader)->info();
  auto settings = view_settings(args, info);
  if (!settings) return report(settings.error());
  if (!args.front_plane_image.empty() && settings->planes.empty()) {
    return report(bad_input(args.planes_file + ": no planes, so no front plane for --front-plane-image"));
  }

  // The renderer and the outputs are chosen before loading: a refusal costs
  // nothing. It views an RGB (or grey) volume; a YUV clip is viewed
  // converted to RGB.
  auto viewer = open_clip_renderers(args.renderer, 1);
  if (!viewer) return report(viewer.error());
  FrameFormat view_format;
  auto writer =
      open_image_writer(args.output, {settings->width, settings->height, ColourModel::Rgb}, args.force, view_format);
  if (!writer) return report(writer.error());
  std::unique_ptr<FrameWriter> front_writer;
  FrameFormat front_format;
  if (!args.front_plane_image.empty()) {
    auto opened = open_image_writer(args.front_plane_image, info.format, args.force, front_format);
    if (!opened) return report(opened.error());
    front_writer = std::move(opened.value());
  }

  // Surfaces are read before loading (a bad file costs nothing) and drawn
  // once the clip's extent is known.
  std::optional<SurfaceFile> surfaces;
  if (!args.surfaces_file.empty()) {
    auto file = read_surface_file(args.surfaces_file, budget);
    if (!file) return report(file.error());
    surfaces = std::move(*file);
  }

  warn_if_reduced(args.input, info);
  install_interrupt_handlers();
  auto loaded = load_clip(**reader, args.input, range, budget);
  if (!loaded) return report(loaded.error());
  Clip& clip = *loaded;
  const int depth = clip.depth();
  if (surfaces) {
    if (auto drawn = add_surface_lines(*surfaces, {clip.format.width, clip.format.height, depth}, *settings); !drawn) {
      return report(bad_input(args.surfaces_file + ": " + drawn.error().message));
    }
  }
  // The front plane is sampled from the clip's own components: on the viewer
  // itself for an interleaved clip, on three more of its kind (Y, U, V) for YUV.
  ClipRenderers sampled;
  if (clip.format.model == ColourModel::Yuv420 && args.object.empty()) {
    auto rgb = rgb_volume(clip, budget);
    if (!rgb) return report(rgb.error());
    if (auto held = viewer->first().adopt(std::move(rgb.value())); !held) return report(held.error());
    if (front_writer) {
      auto opened = open_clip_renderers(viewer->kind, 3);
      if (!opened) return report(opened.error());
      sampled = std::move(opened.value());
      if (auto held = hand_over(clip, sampled); !held) return report(held.error());
    }
  } else if (args.object.empty()) {
    if (auto held = hand_over(clip, *viewer); !held) return report(held.error());
  }
  if (!args.object.empty()) {
    // The spatio-temporal object inside the volume (thesis 2.2.3): its own
    // voxels, the rest empty (transparent from --threshold-min 1 unless
    // given); in iso mode the mask's surface at 128.
    auto mask = load_object_mask(args.object, args.frames, clip, budget);
    if (!mask) return report(mask.error());
    auto volume = object_volume(clip, *mask, settings->mode == ViewMode::Iso, budget);
    if (!volume) return report(volume.error());
    if (auto held = viewer->first().adopt(std::move(*volume)); !held) return report(held.error());
    if (settings->mode != ViewMode::Iso && args.threshold_min == ViewSettings::kUnset) settings->threshold_min = 1;
  }

  Image image;
  auto rendered = viewer->first().render_view(*settings, image);
  if (!rendered) return report(rendered.error());
  Frame frame;
  frame.format = {image.layout.width, image.layout.height, ColourModel::Rgb};
  frame.planes[0] = std::move(image);
  auto written = write_one(**writer, frame);
  if (!written) return report(written.error());

  if (front_writer) {
    const ClipRenderers& holders = sampled.components.empty() ? *viewer : sampled;
    FrameSampler sampler(holders.borrowed(), clip.format, front_format, Interpolation::Linear, 0,
                         worker_threads(args.threads));
    Frame front;
    front.allocate(front_format);
    if (auto done = sampler.sample(settings->planes.front(), front); !done) return report(done.error());
    auto front_written = write_one(*front_writer, front);
    if (!front_written) return report(front_written.error());
  }
  // Both written (or the one): only now do they take their names.
  if (auto finished = (*writer)->finish(); !finished) return report(finished.error());
  if (front_writer) {
    if (auto finished = front_writer->finish(); !finished) return report(finished.error());
  }
  std::printf("stfx: wrote a %dx%d %s view of %dx%dx%d to %s\n", settings->width, settings->height,
              to_string(settings->mode), clip.format.width, clip.format.height, depth, args.output.c_str());
  return kExitOk;
}

}  // namespace

Command add_view_command(CLI::App& app) {
  auto args = std::make_shared<ViewArguments>();
  CLI::App* sub = app.add_subcommand("view", "Render the spatio-temporal volume as a volume (ray casting) to an image");
  sub->add_option("INPUT", args->input, "video, image sequence, .y4m, .qcif, .y, .raw")->required();
  sub->add_option("-o,--output", args->output, "the view image (view.png)")->required();
  sub->add_option("--renderer", args->renderer, "a renderer of `stfx backends`, or auto (default)");
  sub->add_option("--mode", args->mode, "composite | mip | minip | iso (default composite)");
  sub->add_option("--threshold-min", args->threshold_min, "ignore voxels whose luminance is below A");
  sub->add_option("--threshold-max", args->threshold_max, "ignore voxels whose luminance is above B");
  sub->add_option("--threshold-range", args->threshold_range, "only voxels within +-5 of C");
  sub->add_option("--iso", args->iso, "iso mode: the surface at luminance V (default 128)");
  sub->add_flag("--color", args->color,
                "colour from the voxels (RGB and YUV inputs); without it the view is grey (luminance)");
  sub->add_option("--azimuth", args->azimuth, "degrees about y (90: looking along +x)");
  sub->add_option("--elevation", args->elevation, "degrees about x (90: looking down along +y)");
  sub->add_option("--zoom", args->zoom, "scale (default 1: the frame fills the view)");
  sub->add_flag("--perspective", args->perspective, "pinhole camera (default orthographic)");
  sub->add_option("--size", args->size, "view size WxH (default: the frame size)");
  sub->add_option("--planes", args->planes_file, "plane file whose planes are drawn (thesis Figure 13 format)");
  sub->add_option("--surfaces", args->surfaces_file,
                  "surface file whose front and back surfaces are drawn as wireframes (docs/formats.md)");
  sub->add_flag("--outline", args->outline, "draw the volume's bounding box");
  sub->add_option("--front-plane-image", args->front_plane_image, "also write the front plane resampled to this image");
  sub->add_option("--object", args->object,
                  "an object's mask (stfx segment): view only its voxels (--mode iso: its surface)");
  sub->add_option("--frames", args->frames, "input frames A:B (A to B-1)");
  sub->add_option("--step", args->step, "sample distance along rays in voxels (default 1)");
  add_threads_option(*sub, args->threads, "worker threads (default: all cores)");
  sub->add_flag("--force", args->force, "overwrite existing outputs");
  add_input_options(*sub, args->in);
  return {sub, [args] { return run_view(*args); }};
}

}  // namespace stfx::cli
