// stfx render INPUT --object MASK --object-effect EFFECT -o OUTPUT (issue
// 18): the clip and the object's mask (stfx segment's, or any grey video or
// sequence of the clip's size and frames) are loaded, the camera's motion is
// estimated unless it is fixed, and each output frame is composed per
// component by segment/object_compositor.h.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/interrupt.h"
#include "io/load.h"
#include "object_render.h"
#include "object_surface.h"
#include "sampling/colour.h"
#include "segment/camera_motion.h"
#include "segment/object_compositor.h"
#include "segment/object_effect.h"

namespace stfx::cli {

Result<std::vector<std::uint8_t>> load_object_mask(const std::string& mask_path, const std::string& frames,
                                                   const Clip& clip, MemoryBudget& budget) {
  // The mask is its own file: the input's --format and --yuv are not its.
  auto reader = open_reader(mask_path, InputOptions{});
  if (!reader) return reader.error();
  const FrameFormat format = (*reader)->info().format;
  if (format.width != clip.format.width || format.height != clip.format.height) {
    return bad_input(mask_path + ": the mask is " + std::to_string(format.width) + "x" + std::to_string(format.height) +
                     ", the clip " + std::to_string(clip.format.width) + "x" + std::to_string(clip.format.height) +
                     ": it must be the clip's own (stfx segment)");
  }
  auto loaded = load_clip(**reader, mask_path, FrameRange{}, budget);
  if (!loaded) return loaded.error();
  if (loaded->depth() != clip.depth()) {
    return bad_input(mask_path + ": the mask has " + std::to_string(loaded->depth()) + " frames, the clip " +
                     std::to_string(clip.depth()) + (frames.empty() ? std::string() : " (--frames " + frames + ")") +
                     ": give the same frames as when segmenting");
  }
  // The first channel (grey or luma) of each frame, rows packed.
  const VolumeView view = loaded->components.front().view();
  const std::size_t pixels = static_cast<std::size_t>(view.width) * view.height;
  const std::uint64_t bytes = static_cast<std::uint64_t>(pixels) * static_cast<std::uint64_t>(view.depth);
  STFX_TRY(budget.reserve(bytes, "the object's mask"));
  std::vector<std::uint8_t> mask(bytes);
  for (int t = 0; t < view.depth; ++t) {
    for (int y = 0; y < view.height; ++y) {
      for (int x = 0; x < view.width; ++x) {
        mask[pixels * t + static_cast<std::size_t>(y) * view.width + x] = view.frames[t][view.voxel_offset(x, y)];
      }
    }
  }
  return mask;
}

namespace {

ObjectSpan span_of(const std::vector<std::uint8_t>& mask, int width, int height, int depth) {
  ObjectSpan span;
  span.depth = depth;
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  for (int t = 0; t < depth; ++t) {
    const auto* first = mask.data() + pixels * t;
    if (std::any_of(first, first + pixels, [](std::uint8_t m) { return m >= 128; })) {
      if (span.first < 0) span.first = t;
      span.last = t;
    }
  }
  return span;
}

}  // namespace

int run_object_render(const ObjectRenderArguments& args) {
  auto effect = parse_object_effect(args.effect);
  if (!effect) return report(effect.error());
  auto camera = parse_camera_kind(args.camera);
  if (!camera) return report(camera.error());
  if (args.feather < 0 || args.feather > 16) return report(bad_input("--feather must be 0..16 pixels"));
  auto input = clip_input(args.in, args.frames);
  if (!input) return report(input.error());
  MemoryBudget& budget = input->budget;
  for (const std::string* other : {&args.input, &args.mask}) {
    if (auto same = check_output_is_not_input(*other, args.output); !same) return report(same.error());
  }
  auto reader = open_reader(args.input, input->options);
  if (!reader) return report(reader.error());
  const StreamInfo info = (*reader)->info();
  std::size_t input_frames = 0;
  if (info.frame_count) {
    auto selected = checked_frames(input->range, *info.frame_count, args.input);
    if (!selected) return report(selected.error());
    input_frames = *selected;
  }
  auto model = output_model_for(args.output, info.format.model);
  if (!model) return report(model.error());
  const FrameFormat out_format{info.format.width, info.format.height, *model};
  auto writer =
      open_writer(args.output, out_format, OutputOptions{args.force, info.fps, input_frames, args.codec, args.crf});
  if (!writer) return report(writer.error());
  warn_if_reduced(args.input, info);

  install_interrupt_handlers();
  const bool show = progress_wanted(args.progress);
  auto loaded = load_clip_with_progress(**reader, args.input, input->range, budget, input_frames, show);
  if (!loaded) return report(loaded.error());
  Clip clip = std::move(*loaded);
  auto mask = load_object_mask(args.mask, args.frames, clip, budget);
  if (!mask) return report(mask.error());
  const int depth = clip.depth();
  const ObjectSpan span = span_of(*mask, clip.format.width, clip.format.height, depth);
  if (auto checked = check_object_effect(*effect, span); !checked) {
    return report(bad_input(args.mask + ": " + checked.error().message));
  }
  const int threads = worker_threads(args.threads);
  auto estimated = camera_motion_for(*camera, clip.components.front().view(), *mask, threads, args.input);
  if (!estimated) return report(estimated.error());
  const CameraMotion& motion = *estimated;

  // One compositor per component; a YUV clip's chroma gets the mask and
  // the motion at its size.
  CompositorOptions compositor_options;
  compositor_options.feather = args.feather;
  compositor_options.threads = threads;
  // The luma (or the one interleaved plane) borrows the mask and the
  // motion; both chroma planes share one copy made at their size.
  std::vector<std::uint8_t> chroma_mask;
  CameraMotion chroma_motion;
  std::vector<ObjectCompositor> compositors;
  for (const Volume& component : clip.components) {
    const VolumeView view = component.view();
    const bool full = view.width == clip.format.width && view.height == clip.format.height;
    if (!full && chroma_mask.empty()) {
      const std::uint64_t bytes =
          static_cast<std::uint64_t>(view.width) * view.height * static_cast<std::uint64_t>(depth);
      if (auto fits = budget.reserve(bytes, "the object's chroma mask"); !fits) return report(fits.error());
      chroma_mask = resize_mask(*mask, clip.format.width, clip.format.height, depth, view.width, view.height);
      chroma_motion = motion.scaled(static_cast<double>(view.width) / clip.format.width,
                                    static_cast<double>(view.height) / clip.format.height);
    }
    auto made = ObjectCompositor::create(view, full ? std::span<const std::uint8_t>(*mask) : chroma_mask,
                                         full ? motion : chroma_motion, compositor_options, budget);
    if (!made) return report(made.error());
    compositors.push_back(std::move(*made));
  }

  // The surface effect samples the clip and the mask on its surfaces.
  std::unique_ptr<ObjectOnSurface> on_surface;
  if (effect->kind == ObjectEffect::Kind::Surface) {
    auto opened = ObjectOnSurface::open(args.renderer, effect->surface, args.input, input->options, input->range, clip,
                                        *mask, threads, budget);
    if (!opened) return report(opened.error());
    on_surface = std::move(*opened);
  }

  Frame composed;
  composed.allocate(clip.format);
  Frame converted;
  if (out_format.model != clip.format.model) converted.allocate(out_format);
  Progress progress("rendering", static_cast<std::size_t>(depth), show);
  for (int k = 0; k < depth; ++k) {
    if (interrupted()) return report(interrupted_error(std::string(interrupt_name()) + "; no output was written"));
    if (on_surface) {
      if (auto sampled = on_surface->sample(k); !sampled) return report(sampled.error());
      for (std::size_t c = 0; c < compositors.size(); ++c) {
        std::uint8_t* plane = composed.planes[c].pixels.data();
        compositors[c].background(k, plane);
        compositors[c].paint(on_surface->image().planes[c].pixels.data(), on_surface->alpha().planes[c].pixels.data(),
                             plane);
      }
    } else {
      for (std::size_t c = 0; c < compositors.size(); ++c) {
        compositors[c].compose(*effect, span, k, composed.planes[c].pixels.data());
      }
    }
    const Frame* written = &composed;
    if (out_format.model != clip.format.model) {
      convert_frame(composed, converted, threads);
      written = &converted;
    }
    if (auto done = (*writer)->write(*written); !done) return report(done.error());
    progress.update(static_cast<std::size_t>(k) + 1);
  }
  if (auto finished = (*writer)->finish(); !finished) return report(finished.error());
  progress.done();
  std::size_t never_free = 0;
  for (const ObjectCompositor& c : compositors) never_free += c.stats().never_free;
  if (never_free > 0) {
    spdlog::warn("{}: {} pixels of the object's places were never free of it: they keep the object", args.mask,
                 never_free);
  }
  std::printf("stfx: wrote %s of %dx%d %s to %s (%s on the object in frames %d..%d, camera %s)\n",
              count_of(static_cast<std::size_t>(depth), "frame").c_str(), out_format.width, out_format.height,
              to_string(out_format.model).c_str(), args.output.c_str(), args.effect.c_str(), span.first, span.last,
              motion.fixed() ? "fixed" : "moving");
  return kExitOk;
}

}  // namespace stfx::cli
