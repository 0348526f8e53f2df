// stfx preview INPUT: an interactive window for finding sampling planes. The
// left half is the volume view (MIP, on --renderer) with the planes drawn into it,
// the right half the front plane's resampled frame. Keys: arrows orbit
// (azimuth / elevation +-5 degrees), +/- zoom, w/s move the front plane +-1
// frame along t, a/d tilt it about x (+-5 degrees), space plays the sliced
// video (the plane moving along t), r reverses, . steps, p saves the planes
// (--save-planes), Esc or closing the window quits.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <thread>

#include <glm/geometric.hpp>

#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "clip_renderers.h"
#include "commands.h"
#include "geometry/plane_file.h"
#include "io/load.h"
#include "presenters/window_presenter.h"
#include "sampling/colour.h"
#include "sampling/frame_sampler.h"
#include "view/view.h"

namespace stfx::cli {
namespace {

// On screen over the view until h hides it (h shows it again).
constexpr std::array<const char*, 5> kHelpLines = {
    "arrows: orbit the view     + -: zoom",
    "w s: move the front plane along t     a d: tilt it",
    "space: play the sliced video     r: reverse     . : step",
    "p: save the planes     Esc or q: quit",
    "h: hide this help",
};

// The help over the top left of `frame` (RGB): white text on a darkened box,
// drawn with OpenCV's own Hershey font (no font files needed).
void draw_help(Frame& frame) {
  cv::Mat pixels(frame.format.height, frame.format.width, CV_8UC3, frame.planes[0].pixels.data());
  constexpr double kScale = 0.5;
  constexpr int kLine = 18;
  const int box_height = std::min(frame.format.height, 10 + kLine * static_cast<int>(kHelpLines.size()));
  const int box_width = std::min(frame.format.width, 490);
  cv::Mat box = pixels(cv::Rect(0, 0, box_width, box_height));
  box *= 0.3;
  for (std::size_t k = 0; k < kHelpLines.size(); ++k) {
    cv::putText(pixels, kHelpLines[k], cv::Point(8, 20 + kLine * static_cast<int>(k)), cv::FONT_HERSHEY_SIMPLEX, kScale,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

// Shown by `stfx preview --help` and printed when the window opens.
constexpr const char* kPreviewKeys =
    "Keys in the window: arrows orbit the view, + and - zoom, w and s move the front plane along t, a and d tilt it, "
    "space plays the sliced video, r reverses it, . steps one frame, p saves the planes (--save-planes), Esc or q "
    "quits, h hides or shows this help on screen.";

struct PreviewArguments {
  std::string input;
  std::string frames;
  std::string planes_file;
  std::string save_planes = "preview.plane";
  std::string renderer = "software";
  bool fullscreen = false;
  int threads = 0;
  InputArguments in;
};

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

// The front plane's state as the keys change it: where it crosses t at the
// frame's top-left corner and its tilt about x. The plane is rebuilt from
// these so that tilting back and forth is exact.
struct FrontPlane {
  double t = 0;
  double tilt = 0;  // degrees
  Plane base;       // u kept from the loaded plane (its spacing)

  [[nodiscard]] Plane plane() const {
    const double length = glm::length(base.v);
    const glm::dvec3 v{0, length * std::cos(tilt * kDegree), length * std::sin(tilt * kDegree)};
    return plane_from_axes({base.origin.x, base.origin.y, t}, base.u, v);
  }
};

int run_preview(const PreviewArguments& args) {
  auto options = input_options(args.in);
  if (!options) return report(options.error());
  auto budget = memory_budget(args.in);
  if (!budget) return report(budget.error());
  FrameRange range;
  if (!args.frames.empty()) {
    auto parsed = parse_frame_range(args.frames);
    if (!parsed) return report(parsed.error());
    range = *parsed;
  }
  std::vector<Plane> planes;
  if (!args.planes_file.empty()) {
    auto read = read_plane_file(args.planes_file);
    if (!read) return report(read.error());
    planes = std::move(read.value());
  }
  auto reader = open_reader(args.input, *options);
  if (!reader) return report(reader.error());
  const bool yuv = (*reader)->info().format.model == ColourModel::Yuv420;
  // The view's renderer, and for a YUV clip three more for its components
  // (an interleaved clip's slice is sampled on the viewer itself).
  auto viewer = open_clip_renderers(args.renderer, 1);
  if (!viewer) return report(viewer.error());
  ClipRenderers components;
  if (yuv) {
    auto opened = open_clip_renderers(viewer->kind, 3);
    if (!opened) return report(opened.error());
    components = std::move(opened.value());
  }
  auto loaded = load_clip(**reader, args.input, range, *budget);
  if (!loaded) return report(loaded.error());
  Clip& clip = *loaded;
  const int width = clip.format.width;
  const int height = clip.format.height;
  const int depth = clip.depth();
  if (depth < 1) return report(bad_input(args.input + ": no frames to preview"));
  if (yuv) {
    auto rgb = rgb_volume(clip, *budget);
    if (!rgb) return report(rgb.error());
    if (auto held = viewer->first().adopt(std::move(rgb.value())); !held) return report(held.error());
    if (auto held = hand_over(clip, components); !held) return report(held.error());
  } else {
    if (auto held = hand_over(clip, *viewer); !held) return report(held.error());
  }

  // Without a plane file the front plane starts as the middle frame.
  FrontPlane front;
  front.base =
      planes.empty() ? plane_from_axes({-0.5, -0.5, std::floor(depth / 2.0)}, {1, 0, 0}, {0, 1, 0}) : planes.front();
  front.t = front.base.origin.z;
  if (planes.empty()) planes.push_back(front.base);

  PresenterOptions shown;
  shown.title = "stfx";
  shown.fullscreen = args.fullscreen;
  shown.q_quits = true;
  auto presenter = make_window_presenter(shown);
  if (!presenter) return report(presenter.error());
  std::fprintf(stderr, "stfx: %s\n", kPreviewKeys);

  const int threads = worker_threads(args.threads);
  ViewSettings settings;
  settings.mode = ViewMode::Mip;
  settings.outline = true;
  settings.width = width;
  settings.height = height;
  settings.threads = args.threads;
  FrameSampler sampler(yuv ? components.borrowed() : viewer->borrowed(), clip.format, clip.format,
                       Interpolation::Linear, 0, threads);

  // The window shows one RGB frame: the view on the left, the slice on the right.
  Frame shown_frame;
  shown_frame.allocate({2 * width, height, ColourModel::Rgb});
  Frame slice;
  slice.allocate(clip.format);
  Frame slice_rgb;
  slice_rgb.allocate({width, height, ColourModel::Rgb});
  Image view;

  bool dirty = true;
  bool help_shown = true;
  bool playing = false;
  int direction = 1;
  std::vector<int> keys;
  const auto move_t = [&](double delta) {
    front.t = std::clamp(front.t + delta, 0.0, static_cast<double>(depth - 1));
    dirty = true;
  };
  for (;;) {
    keys.clear();
    const bool quit = (*presenter)->poll_events(&keys);
    // Keys before a quit in the same batch still count (p then Esc saves).
    for (const int key : keys) {
      switch (key) {
        case kKeyLeft:
          settings.camera.azimuth -= 5;
          break;
        case kKeyRight:
          settings.camera.azimuth += 5;
          break;
        case kKeyUp:
          settings.camera.elevation += 5;
          break;
        case kKeyDown:
          settings.camera.elevation -= 5;
          break;
        case '+':
          settings.camera.zoom *= 1.1;
          break;
        case '-':
          settings.camera.zoom /= 1.1;
          break;
        case 'w':
          move_t(1);
          break;
        case 's':
          move_t(-1);
          break;
        case 'a':
          front.tilt -= 5;
          break;
        case 'd':
          front.tilt += 5;
          break;
        case ' ':
          playing = !playing;
          break;
        case 'r':
          direction = -direction;
          break;
        case '.':
          move_t(direction);
          break;
        case 'h':
          help_shown = !help_shown;
          break;
        case 'p': {
          planes.front() = front.plane();  // the keys just before p count
          auto saved = write_plane_file(args.save_planes, planes, true);
          if (!saved) return report(saved.error());
          std::fprintf(stderr, "stfx: saved %zu planes to %s\n", planes.size(), args.save_planes.c_str());
          break;
        }
        default:
          continue;
      }
      dirty = true;
    }
    if (quit) break;
    if (playing) {
      // The sliced video loops at either end.
      double t = front.t + direction;
      if (t > depth - 1) t = 0;
      if (t < 0) t = depth - 1;
      front.t = t;
      dirty = true;
    }
    if (dirty) {
      planes.front() = front.plane();
      settings.planes = planes;
      auto rendered = viewer->first().render_view(settings, view);
      if (!rendered) return report(rendered.error());
      if (auto sampled = sampler.sample(planes.front(), slice); !sampled) return report(sampled.error());
      convert_frame(slice, slice_rgb);
      const std::size_t half = static_cast<std::size_t>(width) * 3;
      for (int y = 0; y < height; ++y) {
        std::memcpy(shown_frame.planes[0].row(y), view.row(y), half);
        std::memcpy(shown_frame.planes[0].row(y) + half, slice_rgb.planes[0].row(y), half);
      }
      if (help_shown) draw_help(shown_frame);
      dirty = false;
    }
    auto presented = (*presenter)->present(shown_frame);
    if (!presented) return report(presented.error());
    // About 30 updates a second: enough for orbiting, and the played video's rate.
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
  }
  return kExitOk;
}

}  // namespace

Command add_preview_command(CLI::App& app) {
  auto args = std::make_shared<PreviewArguments>();
  CLI::App* sub = app.add_subcommand("preview", "Interactive window: volume view and the front plane's frame");
  sub->add_option("INPUT", args->input, "video, image sequence, .y4m, .qcif, .y, .raw")->required();
  sub->add_option("--frames", args->frames, "input frames A:B (A to B-1)");
  sub->add_option("--renderer", args->renderer,
                  "software (default) | gles | volumepro[?options] | auto: what renders the view and the slice");
  sub->add_option("--planes", args->planes_file, "plane file to start from (default: the middle frame)");
  sub->add_option("--save-planes", args->save_planes, "where p saves the planes (default preview.plane)");
  sub->add_flag("--fullscreen", args->fullscreen, "fullscreen on the desktop");
  add_threads_option(*sub, args->threads, "worker threads (default: all cores)");
  add_input_options(*sub, args->in);
  sub->footer(kPreviewKeys);
  return {sub, [args] { return run_preview(*args); }};
}

}  // namespace stfx::cli
