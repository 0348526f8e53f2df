// stfx segment INPUT (--box 'x,y,w,h@t' | --point 'x,y@t' ...) -o MASK: the
// chosen object's spatio-temporal object as a mask (segment/segment.h: the
// difference method, with a panning camera's motion compensated), written as a grey video, image
// sequence, .y4m or raw (+ .id) volume, 255 where the object is.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "core/interrupt.h"
#include "core/text_file.h"
#include "io/format.h"
#include "io/load.h"
#include "segment/segment.h"

namespace stfx::cli {
namespace {

struct SegmentArguments {
  std::string input;
  std::string output;
  std::string frames;
  std::vector<std::string> boxes;
  std::vector<std::string> points;
  std::vector<std::string> exclude_boxes;
  std::vector<std::string> exclude_points;
  std::string seeds_file;
  int threshold = 25;
  std::string camera = "auto";
  std::string plate_frames;
  std::string shadows = "background";
  bool no_refine = false;
  bool force = false;
  int threads = 0;
  InputArguments in;
};

// A seeds file holds a handful of lines (stfx preview writes one a box).
constexpr std::uint64_t kSeedsFileLimit = 1U << 20;

Result<std::vector<Seed>> parse_seeds(const SegmentArguments& args) {
  std::vector<Seed> seeds;
  const std::pair<const char*, const std::vector<std::string>*> given[] = {{"--box", &args.boxes},
                                                                           {"--point", &args.points},
                                                                           {"--exclude-box", &args.exclude_boxes},
                                                                           {"--exclude-point", &args.exclude_points}};
  for (const auto& [option, texts] : given) {
    for (const std::string& text : *texts) {
      auto seed = parse_seed(option, text);
      if (!seed) return seed.error();
      seeds.push_back(*seed);
    }
  }
  if (!args.seeds_file.empty()) {
    auto text = read_text_file(args.seeds_file, kSeedsFileLimit, "a seeds file");
    if (!text) return text.error();
    auto from_file = parse_seeds_file(args.seeds_file, *text);
    if (!from_file) return from_file.error();
    seeds.insert(seeds.end(), from_file->begin(), from_file->end());
  }
  if (std::none_of(seeds.begin(), seeds.end(), [](const Seed& s) { return s.positive; })) {
    return bad_input(
        args.seeds_file.empty()
            ? "no object chosen: give --box 'x,y,w,h@t' or --point 'x,y@t'"
            : "no object chosen: give --box 'x,y,w,h@t' or --point 'x,y@t', or a --box or --point line in " +
                  escape_for_message(args.seeds_file));
  }
  return seeds;
}

int run_segment(const SegmentArguments& args) {
  if (args.threshold < 1 || args.threshold > 254) return report(bad_input("--threshold must be 1..254"));
  auto seeds = parse_seeds(args);
  if (!seeds) return report(seeds.error());
  auto camera = parse_camera_kind(args.camera);
  if (!camera) return report(camera.error());
  // --plate-frames is read now (a typo costs nothing), checked against the
  // clip once it is loaded.
  std::optional<FrameRange> plate_range;
  if (!args.plate_frames.empty()) {
    auto parsed = parse_frame_range(args.plate_frames);
    if (!parsed) {
      // The range parser speaks of --frames: this is --plate-frames.
      std::string message = parsed.error().message;
      if (message.rfind("--frames", 0) == 0) message = message.substr(std::string_view("--frames").size());
      return report(bad_input("--plate-frames" + message));
    }
    plate_range = *parsed;
  }
  if (args.shadows != "object" && args.shadows != "background") {
    return report(bad_input("--shadows: '" + args.shadows + "' is not one of object, background"));
  }
  auto input = clip_input(args.in, args.frames);
  if (!input) return report(input.error());
  const InputOptions& options = input->options;
  MemoryBudget& budget = input->budget;
  const FrameRange& range = input->range;
  if (auto same = check_output_is_not_input(args.input, args.output); !same) return report(same.error());
  auto reader = open_reader(args.input, options);
  if (!reader) return report(reader.error());
  const StreamInfo info = (*reader)->info();
  install_interrupt_handlers();
  auto loaded = load_clip(**reader, args.input, range, budget);
  if (!loaded) return report(loaded.error());
  Clip& clip = *loaded;
  if (clip.depth() < 1) return report(bad_input(args.input + ": no frames to segment"));
  // A YUV clip is segmented on its luma (full resolution); grey and colour
  // clips on all their channels.
  const VolumeView view = clip.components.front().view();
  // The output is opened (an existing one refused) before the slow part.
  const FrameFormat format{view.width, view.height, ColourModel::Grey};
  OutputOptions output;
  output.force = args.force;
  output.fps = info.fps > 0 ? info.fps : 25.0;
  output.frame_count = static_cast<std::size_t>(view.depth);
  auto writer = open_writer(args.output, format, output);
  if (!writer) return report(writer.error());
  SegmentOptions segment_options;
  segment_options.threshold = args.threshold;
  segment_options.camera = *camera;
  segment_options.shadows_are_background = args.shadows == "background";
  segment_options.refine = !args.no_refine;
  if (plate_range) {
    const FrameRange& plate = *plate_range;
    const std::size_t end = plate.end.value_or(static_cast<std::size_t>(view.depth));
    if (plate.first >= end || end > static_cast<std::size_t>(view.depth)) {
      return report(bad_input("--plate-frames " + args.plate_frames + ": must be frames of the " +
                              std::to_string(view.depth) + " loaded (0.." + std::to_string(view.depth - 1) + ")"));
    }
    segment_options.plate_first = static_cast<int>(plate.first);
    segment_options.plate_end = static_cast<int>(end);
  }
  segment_options.threads = worker_threads(args.threads);
  auto mask = segment_object(view, *seeds, segment_options, budget);
  if (!mask) return report(mask.error());

  Frame frame;
  frame.allocate(format);
  for (int t = 0; t < mask->depth; ++t) {
    if (interrupted()) return report(interrupted_error(std::string(interrupt_name()) + "; no output was written"));
    std::copy(mask->frame(t), mask->frame(t) + frame.planes[0].pixels.size(), frame.planes[0].pixels.begin());
    if (auto written = (*writer)->write(frame); !written) return report(written.error());
  }
  if (auto finished = (*writer)->finish(); !finished) return report(finished.error());
  if (mask->first < 0) {
    std::printf("stfx: wrote an empty mask of %d frames to %s\n", mask->depth, args.output.c_str());
  } else {
    std::printf("stfx: wrote the object's mask (frames %d..%d of %d, camera %s) to %s\n", mask->first, mask->last,
                mask->depth, mask->camera_moved ? "moving" : "fixed", args.output.c_str());
  }
  return kExitOk;
}

}  // namespace

Command add_segment_command(CLI::App& app) {
  auto args = std::make_shared<SegmentArguments>();
  CLI::App* sub = app.add_subcommand("segment", "A chosen object's mask through the clip (fixed or panning camera)");
  sub->add_option("INPUT", args->input, "video, image sequence, .y4m, .qcif, .y, .raw")->required();
  sub->add_option("-o,--output", args->output, "the mask: grey video, image sequence, .y4m or .raw (+ .id)")
      ->required();
  sub->add_option("--box", args->boxes, "the object: a box 'x,y,w,h@t' (pixels, frame) on it")->allow_extra_args(false);
  sub->add_option("--point", args->points, "the object: a point 'x,y@t' on it")->allow_extra_args(false);
  sub->add_option("--exclude-box", args->exclude_boxes, "not the object: a box 'x,y,w,h@t'")->allow_extra_args(false);
  sub->add_option("--exclude-point", args->exclude_points, "not the object: a point 'x,y@t'")->allow_extra_args(false);
  sub->add_option("--seeds", args->seeds_file,
                  "a seeds file: one --box, --point, --exclude-box or --exclude-point a line (stfx preview saves one)");
  sub->add_option("--threshold", args->threshold, "levels a pixel differs from the clean plate to move (default 25)");
  sub->add_option(
      "--camera", args->camera,
      "auto (default: estimated, fixed when it does not move) | fixed | moving (panning: plates follow it)");
  sub->add_option("--plate-frames", args->plate_frames,
                  "A:B: frames without the object, the first clean plate's (fixed camera; for an object that stays "
                  "still most of the clip)");
  sub->add_option("--shadows", args->shadows,
                  "background (default, colour clips: evenly darkened or lightened places that add no texture are "
                  "shadows or thrown light, not the object) | object (they are part of it; also for a plain grey "
                  "object on white)");
  sub->add_flag("--no-refine", args->no_refine, "skip GrabCut's refinement of each frame's edges (colour clips)");
  sub->add_option("--frames", args->frames, "input frames A:B (A to B-1); seeds count frames from A");
  sub->add_flag("--force", args->force, "overwrite an existing output");
  add_threads_option(*sub, args->threads, "worker threads (default: all cores)");
  add_input_options(*sub, args->in);
  sub->footer(
      "Each seed option may be given more than once, one seed each. Seeds count pixels from the frame's top "
      "left and frames from the first loaded frame (--frames A:B: from A). A YUV clip is segmented on its "
      "luma.");
  return {sub, [args] { return run_segment(*args); }};
}

}  // namespace stfx::cli
