// stfx preview INPUT: an interactive window for finding sampling planes and
// surfaces. The left half is the volume view (MIP, on --renderer) with the
// planes or surfaces drawn into it, the right half the selected one's
// resampled frame. Keys: arrows orbit (azimuth / elevation +-5 degrees), +/-
// zoom, w/s move the selected plane or surface +-1 frame along t, a/d tilt a
// plane about x (+-5 degrees), b or Tab selects the next one (front, back),
// space plays the sliced video (the selected one moving along t), r
// reverses, . steps, p saves (--save-planes, or --save-surfaces with
// --surfaces), Esc or closing the window quits. The mouse drags the selected
// one's handles in the view (plane corners, control points: thesis 3.2.3),
// the left button in the view plane, the right button or Shift+left along t.
// On the right half, while it shows one whole frame, the left button drags a
// box round an object (Shift: round what is not the object; u takes the last
// back): seeds for `stfx segment`, printed as they are made and saved by p
// to --save-seeds (preview_seeds.h).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "clip_renderers.h"
#include "commands.h"
#include "core/atomic_output.h"
#include "core/enum_names.h"
#include "geometry/plane_file.h"
#include "geometry/surface_file.h"
#include "io/load.h"
#include "presenters/window_presenter.h"
#include "preview_seeds.h"
#include "sampling/colour.h"
#include "sampling/frame_sampler.h"
#include "sampling/surface_frames.h"
#include "view/surface_editor.h"
#include "view/view.h"

namespace stfx::cli {
namespace {

// On screen over the view until h hides it (h shows it again).
constexpr std::array<const char*, 9> kHelpLines = {
    "arrows: orbit the view     + -: zoom",
    "w s: move the selected one along t     a d: tilt a plane",
    "mouse: drag a corner or control point",
    "   right button or Shift: along t     b or Tab: next one",
    "on a frame (right): drag a box round the object",
    "   Shift: not the object     u: take the last box back",
    "space: play the sliced video     r: reverse     . : step",
    "p: save     Esc or q: quit",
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
    "Keys in the window: arrows orbit the view, + and - zoom, w and s move the selected plane or surface along t, a "
    "and d tilt a plane, b or Tab selects the next one (the front, the back), space plays the sliced video, r "
    "reverses it, . steps one frame, p saves the planes (--save-planes) or surfaces (--save-surfaces), Esc or q "
    "quits, h hides or shows this help on screen. The mouse drags the selected one's plane corners or control "
    "points in the view: the left button in the view plane, the right button or Shift+left along t. While the right "
    "half shows one whole frame (the plane untilted at a frame), the left button drags a box round an object there, "
    "Shift+left one round what is not the object, and u takes the last box back: the boxes are printed as stfx "
    "segment's --box and --exclude-box options, and p also saves them to --save-seeds (default preview.seeds) for "
    "stfx segment --seeds.";

struct PreviewArguments {
  std::string input;
  std::string frames;
  std::string planes_file;
  std::string save_planes;
  std::string surfaces_file;
  std::string save_surfaces;
  std::string save_seeds;
  std::string renderer = "software";
  bool fullscreen = false;
  bool force = false;
  int threads = 0;
  InputArguments in;
};

// Handles are drawn and picked within this many view pixels.
constexpr double kHandleRadius = 8.0;

// The selected one's handles as small squares over the view (RGB): yellow,
// the dragged one filled red.
void draw_handles(const ViewGeometry& geometry, const std::vector<glm::dvec3>& handles, int dragged, Image& view) {
  cv::Mat pixels(view.layout.height, view.layout.width, CV_8UC3, view.pixels.data());
  for (std::size_t k = 0; k < handles.size(); ++k) {
    double px = 0;
    double py = 0;
    if (!geometry.project(handles[k], px, py)) continue;
    if (!(std::abs(px) < 1e6 && std::abs(py) < 1e6)) continue;
    const cv::Point centre(static_cast<int>(std::floor(px)), static_cast<int>(std::floor(py)));
    const bool held = static_cast<int>(k) == dragged;
    cv::rectangle(pixels, centre - cv::Point(3, 3), centre + cv::Point(3, 3),
                  held ? cv::Scalar(255, 0, 0) : cv::Scalar(255, 255, 0), held ? cv::FILLED : 1);
  }
}

// Which one the keys and the mouse edit, over the bottom left of the view.
void draw_status(const SurfaceEditor& editor, Frame& frame) {
  cv::Mat pixels(frame.format.height, frame.format.width, CV_8UC3, frame.planes[0].pixels.data());
  const std::size_t k = editor.selected();
  const char* place = k == 0 ? "front" : (k + 1 == editor.count() ? "back" : "between");
  const std::string text = std::string(place) + " (" + std::to_string(k + 1) + " of " + std::to_string(editor.count()) +
                           "): " + std::string(name_of<SurfaceKind>(kSurfaceKinds, editor.surface(k).kind));
  cv::putText(pixels, text, cv::Point(8, frame.format.height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

// p writes over a file only with --force: a save path that exists when the
// preview starts is refused before the window opens, so no edit is lost.
Result<void> check_save_path(const std::string& path, bool force, const char* option) {
  std::error_code error;
  if (!force && std::filesystem::exists(path, error)) {
    return bad_input(path + ": exists; p would overwrite it: give --force or another " + option);
  }
  return {};
}

Result<void> check_preview_options(PreviewArguments& args) {
  // A seeds file named on purpose is checked now, as the others; the default
  // one when p saves (an old preview.seeds then stays, with a message).
  if (!args.save_seeds.empty()) STFX_TRY(check_save_path(args.save_seeds, args.force, "--save-seeds"));
  if (!args.surfaces_file.empty()) {
    if (!args.planes_file.empty()) return bad_input("--planes and --surfaces: give one of them");
    if (!args.save_planes.empty())
      return bad_input("--save-planes goes with planes: with --surfaces, p saves to --save-surfaces");
    if (args.save_surfaces.empty()) args.save_surfaces = "preview.surfaces.toml";
    return check_save_path(args.save_surfaces, args.force, "--save-surfaces");
  }
  if (!args.save_surfaces.empty()) return bad_input("--save-surfaces goes with --surfaces");
  if (args.save_planes.empty()) args.save_planes = "preview.plane";
  return check_save_path(args.save_planes, args.force, "--save-planes");
}

// Writes what p saves: the planes, or the surface file with its keys as edited.
Result<void> save_edits(const PreviewArguments& args, const SurfaceEditor& editor, const SurfaceFile* file) {
  if (file != nullptr) {
    SurfaceFile edited = *file;
    edited.surfaces = editor.surfaces();
    // An explicit file makes one frame per surface: a back added with b
    // changes its count.
    if (edited.between == Between::Explicit && edited.slices) {
      edited.slices = static_cast<int>(edited.surfaces.size());
    }
    STFX_TRY(write_surface_file(args.save_surfaces, edited, true));
    std::fprintf(stderr, "stfx: saved %zu surfaces to %s\n", edited.surfaces.size(), args.save_surfaces.c_str());
    return {};
  }
  std::vector<Plane> planes;
  for (const Surface& surface : editor.surfaces()) planes.push_back(surface.plane);
  STFX_TRY(write_plane_file(args.save_planes, planes, true));
  std::fprintf(stderr, "stfx: saved %zu planes to %s\n", planes.size(), args.save_planes.c_str());
  return {};
}

// p's seeds: written beside the planes when any box was drawn. A default
// path that exists is left alone (the boxes are on stderr too).
void save_seeds(const PreviewArguments& args, const SeedPicker& picker) {
  if (picker.seeds().empty()) return;
  const std::string path = args.save_seeds.empty() ? "preview.seeds" : args.save_seeds;
  auto saved = write_text_atomically(path, seeds_file_text(picker.seeds()), args.force || !args.save_seeds.empty(),
                                     "seeds file");
  if (!saved) {
    std::fprintf(stderr, "stfx: seeds not saved: %s (give --save-seeds FILE or --force)\n",
                 saved.error().message.c_str());
    return;
  }
  std::fprintf(stderr, "stfx: saved %zu seeds to %s (stfx segment --seeds %s)\n", picker.seeds().size(), path.c_str(),
               path.c_str());
}

// What the window shows of the edited planes or surfaces: the lines in the
// view and the selected one's frame. Surfaces are sampled through a path of
// the keys (one frame each) whose numbers follow the edits.
class PreviewSampling {
 public:
  PreviewSampling(FrameSampler& sampler, const VolumeExtent& extent, bool surfaces, int threads)
      : sampler_(sampler), extent_(extent), surfaces_(surfaces), threads_(threads) {}

  Result<void> update(const SurfaceEditor& editor, ViewSettings& settings, Frame& slice) {
    const auto keys = editor.surfaces();
    settings.planes.clear();
    settings.lines.clear();
    if (!surfaces_) {
      for (const Surface& key : keys) settings.planes.push_back(key.plane);
      return sampler_.sample(keys[editor.selected()].plane, slice);
    }
    for (std::size_t k = 0; k < keys.size(); ++k) {
      add_wireframe([&](double u, double v) { return evaluate(keys[k], extent_, u, v); }, 8, 64, overlay_colour(k),
                    settings.lines);
    }
    // The path's keys take the edits in place; a key added (b on a single
    // surface) makes a new path.
    if (!path_ || path_->keys().size() != keys.size()) {
      auto made = SurfacePath::create(keys, Between::Explicit, 0, extent_);
      if (!made) return made.error();
      frames_.reset();
      path_.emplace(std::move(made.value()));
      frames_.emplace(*path_, sampler_, threads_);
    } else {
      std::copy(keys.begin(), keys.end(), path_->mutable_keys().begin());
    }
    return frames_->sample(static_cast<int>(editor.selected()), slice);
  }

 private:
  FrameSampler& sampler_;
  VolumeExtent extent_;
  bool surfaces_;
  int threads_;
  std::optional<SurfacePath> path_;
  std::optional<SurfaceFrames> frames_;
};

int run_preview(PreviewArguments args) {
  if (auto checked = check_preview_options(args); !checked) return report(checked.error());
  auto input = clip_input(args.in, args.frames);
  if (!input) return report(input.error());
  const InputOptions& options = input->options;
  MemoryBudget& budget = input->budget;
  const FrameRange& range = input->range;
  std::vector<Plane> planes;
  if (!args.planes_file.empty()) {
    auto read = read_plane_file(args.planes_file);
    if (!read) return report(read.error());
    planes = std::move(read.value());
  }
  std::optional<SurfaceFile> surface_file;
  if (!args.surfaces_file.empty()) {
    auto read = read_surface_file(args.surfaces_file, budget);
    if (!read) return report(read.error());
    surface_file = std::move(read.value());
  }
  auto reader = open_reader(args.input, options);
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
  auto loaded = load_clip(**reader, args.input, range, budget);
  if (!loaded) return report(loaded.error());
  Clip& clip = *loaded;
  const int width = clip.format.width;
  const int height = clip.format.height;
  const int depth = clip.depth();
  if (depth < 1) return report(bad_input(args.input + ": no frames to preview"));
  const VolumeExtent extent{width, height, depth};
  if (surface_file) {
    // The file's own path must make sense for this clip (what p saves is rendered with it).
    auto path =
        SurfacePath::create(surface_file->surfaces, surface_file->between, surface_file->slices.value_or(0), extent);
    if (!path) return report(bad_input(args.surfaces_file + ": " + path.error().message));
  }
  if (yuv) {
    auto rgb = rgb_volume(clip, budget);
    if (!rgb) return report(rgb.error());
    if (auto held = viewer->first().adopt(std::move(rgb.value())); !held) return report(held.error());
    if (auto held = hand_over(clip, components); !held) return report(held.error());
  } else {
    if (auto held = hand_over(clip, *viewer); !held) return report(held.error());
  }

  // Without a file the front plane starts as the middle frame.
  std::vector<Surface> keys;
  if (surface_file) {
    keys = surface_file->surfaces;
  } else {
    if (planes.empty()) planes.push_back(plane_from_axes({-0.5, -0.5, std::floor(depth / 2.0)}, {1, 0, 0}, {0, 1, 0}));
    for (const Plane& plane : planes) keys.push_back(surface_of_plane(plane));
  }
  SurfaceEditor editor(std::move(keys), extent);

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
  PreviewSampling sampling(sampler, extent, surface_file.has_value(), threads);

  // The window shows one RGB frame: the view on the left, the slice on the right.
  Frame shown_frame;
  shown_frame.allocate({2 * width, height, ColourModel::Rgb});
  Frame slice;
  slice.allocate(clip.format);
  Frame slice_rgb;
  slice_rgb.allocate({width, height, ColourModel::Rgb});
  Image view;

  SeedPicker picker(width, height);
  auto frame_on_right = [&] { return frame_shown(editor.surface(editor.selected()), depth); };
  bool dirty = true;
  bool help_shown = true;
  bool playing = false;
  int direction = 1;
  const double last_frame = depth - 1;
  std::vector<InputEvent> events;
  for (;;) {
    events.clear();
    const bool quit = (*presenter)->poll_events(&events);
    const std::uint64_t version = editor.version();
    // The view as the events find it (an orbit key before a press in the
    // same batch counts).
    const auto geometry = [&] { return view_geometry(settings.camera, width, height, depth, width, height); };
    // Events before a quit in the same batch still count (p then Esc saves).
    for (const InputEvent& event : events) {
      switch (event.kind) {
        case InputEvent::Kind::Press:
          // Over the view (the window's left half): the handles.
          if (event.x < width && (event.button == kButtonLeft || event.button == kButtonRight)) {
            editor.press(geometry(), event.x, event.y, event.button == kButtonRight || event.shift, kHandleRadius);
          } else if (event.x >= width && event.button == kButtonLeft &&
                     !picker.press(event.x - width, event.y, event.shift, frame_on_right())) {
            std::fprintf(stderr,
                         "stfx: a box needs the right half to show one whole frame: untilt the plane (a, d) and "
                         "move it to a frame (w, s)\n");
          }
          continue;
        case InputEvent::Kind::Move:
          if (picker.drag(event.x - width, event.y)) {
            dirty = true;
          } else {
            editor.drag(geometry(), event.x, event.y);
          }
          continue;
        case InputEvent::Kind::Release:
          if (picker.dragging()) {
            if (auto seed = picker.release()) std::fprintf(stderr, "stfx: %s\n", seed->option.c_str());
            dirty = true;
            continue;
          }
          if (editor.dragged() >= 0) dirty = true;
          editor.release();
          continue;
        case InputEvent::Kind::Key:
          break;
      }
      switch (event.key) {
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
          editor.move_along_t(1, last_frame);
          break;
        case 's':
          editor.move_along_t(-1, last_frame);
          break;
        case 'a':
          editor.tilt(-5);
          break;
        case 'd':
          editor.tilt(5);
          break;
        case 'b':
        case kKeyTab:
          editor.select_next();
          break;
        case ' ':
          playing = !playing;
          break;
        case 'r':
          direction = -direction;
          break;
        case '.':
          editor.play_step(direction, last_frame);
          break;
        case 'h':
          help_shown = !help_shown;
          break;
        case 'u':
          if (picker.undo()) std::fprintf(stderr, "stfx: took the last box back (%zu left)\n", picker.seeds().size());
          break;
        case 'p':
          if (auto saved = save_edits(args, editor, surface_file ? &*surface_file : nullptr); !saved) {
            return report(saved.error());
          }
          save_seeds(args, picker);
          break;
        default:
          continue;
      }
      dirty = true;
    }
    if (quit) break;
    if (playing) editor.play_step(direction, last_frame);
    if (dirty || editor.version() != version) {
      if (auto updated = sampling.update(editor, settings, slice); !updated) return report(updated.error());
      auto rendered = viewer->first().render_view(settings, view);
      if (!rendered) return report(rendered.error());
      draw_handles(geometry(), editor.handles(), editor.dragged(), view);
      convert_frame(slice, slice_rgb);
      const std::size_t half = static_cast<std::size_t>(width) * 3;
      for (int y = 0; y < height; ++y) {
        std::memcpy(shown_frame.planes[0].row(y), view.row(y), half);
        std::memcpy(shown_frame.planes[0].row(y) + half, slice_rgb.planes[0].row(y), half);
      }
      picker.draw(shown_frame, width, frame_on_right());
      if (help_shown) draw_help(shown_frame);
      draw_status(editor, shown_frame);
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
  CLI::App* sub = app.add_subcommand(
      "preview", "Interactive window: volume view and a plane's or surface's frame, edited with the mouse");
  sub->add_option("INPUT", args->input, "video, image sequence, .y4m, .qcif, .y, .raw")->required();
  sub->add_option("--frames", args->frames, "input frames A:B (A to B-1)");
  sub->add_option("--renderer", args->renderer,
                  "software (default) | gles | volumepro[?options] | auto: what renders the view and the slice");
  sub->add_option("--planes", args->planes_file, "plane file to start from (default: the middle frame)");
  sub->add_option("--save-planes", args->save_planes, "where p saves the planes (default preview.plane)");
  sub->add_option("--surfaces", args->surfaces_file, "surface file to edit instead of planes (docs/formats.md)");
  sub->add_option("--save-surfaces", args->save_surfaces,
                  "where p saves the edited surface file (default preview.surfaces.toml)");
  sub->add_option("--save-seeds", args->save_seeds,
                  "where p saves the boxes dragged on a frame, for stfx segment --seeds (default preview.seeds)");
  sub->add_flag("--force", args->force, "let p overwrite a save file that already exists");
  sub->add_flag("--fullscreen", args->fullscreen, "fullscreen on the desktop");
  add_threads_option(*sub, args->threads, "worker threads (default: all cores)");
  add_input_options(*sub, args->in);
  sub->footer(kPreviewKeys);
  return {sub, [args] { return run_preview(*args); }};
}

}  // namespace stfx::cli
