// The factories: open a spec through the table, the fallback wrapper, and
// the supervisor for live specs.
#include "sources.h"

#include <optional>

#include <spdlog/spdlog.h>

#include "fallback_source.h"
#include "live_source.h"
#include "source_table.h"
#include "spec_params.h"
#include "supervisor.h"

namespace stfx {

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec_text, const SourceOpenOptions& options) {
  auto spec = parse_source_spec(spec_text);
  if (!spec) return spec.error();
  if (options.size && (options.size->first < 1 || options.size->second < 1)) {
    return capture::spec_error(*spec, "asked for frames of " + std::to_string(options.size->first) + "x" +
                                          std::to_string(options.size->second));
  }
  return capture::find_source(spec->scheme)->open(*spec, options);
}

std::unique_ptr<FrameSource> make_fallback_source(std::unique_ptr<FrameSource> primary,
                                                  std::unique_ptr<FrameSource> fallback) {
  return capture::make_fallback(std::move(primary), std::move(fallback));
}

bool is_live_spec(const std::string& text) {
  auto spec = parse_source_spec(text);
  return spec && capture::find_source(spec->scheme)->live_opener != nullptr;
}

namespace capture {

Result<std::unique_ptr<LiveOpener>> make_live_opener(const SourceSpec& spec, Clock& clock) {
  const SourceEntry* entry = find_source(spec.scheme);
  if (entry == nullptr || entry->live_opener == nullptr) {
    return internal_error("source \"" + spec.text + "\" is not a camera (v4l2:, libcamera:, faulty:)");
  }
  return entry->live_opener(spec, clock);
}

}  // namespace capture

namespace {

// The frame size a live spec asks for (size=, also under faulty:).
std::optional<Size2> asked_size(const SourceSpec& spec) {
  if (spec.scheme == "faulty") {
    auto inner = parse_source_spec(spec.target);
    return inner ? asked_size(*inner) : std::nullopt;
  }
  auto size = capture::size_param(spec, "size");
  return size ? *size : std::nullopt;
}

}  // namespace

Result<std::unique_ptr<FrameSource>> open_supervised_source(const std::string& spec_text,
                                                            const std::string& fallback_text,
                                                            const SourceOpenOptions& options,
                                                            const SupervisorTiming& timing) {
  if (!is_live_spec(spec_text)) {
    auto primary = open_source(spec_text, options);
    if (!primary) return primary.error();
    if (fallback_text.empty()) return std::move(primary.value());
    const FrameFormat& format = primary.value()->info().format;
    SourceOpenOptions matched = options;
    matched.size = std::make_pair(format.width, format.height);
    auto fallback = open_source(fallback_text, matched);
    if (!fallback) return fallback.error();
    return make_fallback_source(std::move(primary.value()), std::move(fallback.value()));
  }
  auto spec = parse_source_spec(spec_text);
  if (!spec) return spec.error();
  // One clock for the supervisor, the opener and every source they open.
  std::shared_ptr<Clock> clock;
  if (options.clock != nullptr) {
    clock = std::shared_ptr<Clock>(options.clock, [](Clock*) {});
  } else {
    clock = std::make_shared<SteadyClock>();
  }
  SourceOpenOptions open_options = options;
  open_options.clock = clock.get();
  auto opener = capture::make_live_opener(*spec, *clock);
  if (!opener) return opener.error();
  bool absent = false;
  auto primary = (*opener)->open(open_options, absent);
  if (!primary && !absent) return primary.error();

  // The frame size: the camera's; else the open option, size=, the
  // fallback's own, 640x360.
  std::unique_ptr<FrameSource> fallback;
  std::optional<std::pair<int, int>> size;
  if (primary) {
    const FrameFormat& format = (*primary)->info().format;
    size = std::make_pair(format.width, format.height);
  } else if (options.size) {
    size = options.size;
  } else if (auto asked = asked_size(*spec)) {
    size = std::make_pair(asked->width, asked->height);
  }
  if (!fallback_text.empty()) {
    SourceOpenOptions fallback_options = open_options;
    fallback_options.size = size;
    auto opened = open_source(fallback_text, fallback_options);
    if (!opened) return opened.error();
    fallback = std::move(*opened);
    if (!size) size = std::make_pair(fallback->info().format.width, fallback->info().format.height);
  }
  if (!size) size = std::make_pair(640, 360);
  const FrameFormat format{size->first, size->second, ColourModel::Rgb};
  const double fps = primary ? (*primary)->info().fps : fallback ? fallback->info().fps : 30.0;
  if (!primary) {
    spdlog::warn("source {}: {}; starting with {} and waiting for it", spec_text, primary.error().message,
                 fallback ? fallback->info().description : "a black frame");
  }
  std::unique_ptr<capture::LiveSource> camera = primary ? std::move(*primary) : nullptr;
  return std::unique_ptr<FrameSource>(capture::make_supervisor(
      std::move(*opener), std::move(camera), std::move(fallback), format, fps, clock, open_options, timing));
}

}  // namespace stfx
