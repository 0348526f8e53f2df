// The spec parser and the factory: which folder opens which scheme.
#include "sources.h"

#include <array>
#include <optional>
#include <string_view>

#include <spdlog/spdlog.h>

#include "fallback_source.h"
#include "faulty/faulty_source.h"
#include "file/file_source.h"
#include "io/binary_file.h"
#include "libcamera/libcamera_options.h"
#include "libcamera/libcamera_source.h"
#include "live_source.h"
#include "spec_params.h"
#include "supervisor.h"
#include "v4l2/v4l2_source.h"
#include "virtual/virtual_source.h"

namespace stfx {

namespace {

constexpr std::array<std::string_view, 5> kSchemes{"file", "virtual", "v4l2", "libcamera", "faulty"};

// Length of the "scheme" in "scheme:rest" when the text starts with one (a
// lowercase word then ':'); nullopt for a plain path such as "clips/a.mp4".
std::optional<std::size_t> scheme_length(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  if (text[0] < 'a' || text[0] > 'z') return std::nullopt;
  for (std::size_t i = 0; i < colon; ++i) {
    const char c = text[i];
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) return std::nullopt;
  }
  return colon;
}

Result<void> parse_params(SourceSpec& spec, std::string_view query) {
  using capture::spec_error;
  if (query.empty()) return spec_error(spec, "nothing after '?' (expected key=value&key=value)");
  for (;;) {
    const std::size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    const std::size_t equals = item.find('=');
    if (item.empty()) return spec_error(spec, "empty parameter (a stray '&')");
    if (equals == std::string_view::npos) {
      return spec_error(spec, "parameter '" + io::printable(item) + "' has no value (expected key=value)");
    }
    std::string key(item.substr(0, equals));
    std::string value(item.substr(equals + 1));
    if (key.empty())
      return spec_error(spec, "parameter '" + io::printable(item) + "' has no name (expected key=value)");
    if (value.empty()) return spec_error(spec, "parameter '" + io::printable(key) + "' has an empty value");
    if (spec.param(key) != nullptr) return spec_error(spec, "parameter '" + io::printable(key) + "' is given twice");
    spec.params.emplace_back(std::move(key), std::move(value));
    if (amp == std::string_view::npos) return {};
    query = query.substr(amp + 1);
  }
}

}  // namespace

const std::string* SourceSpec::param(const std::string& key) const {
  for (const auto& [name, value] : params) {
    if (name == key) return &value;
  }
  return nullptr;
}

namespace {

// faulty:INNER?QUERY: the wrapper's keys come out of the query, the rest go
// back to the inner spec, which is then parsed as any spec.
Result<void> parse_faulty(SourceSpec& spec, const std::string& rest) {
  using capture::spec_error;
  const std::size_t question = rest.find('?');
  std::string inner = rest.substr(0, question);
  if (inner.empty()) return spec_error(spec, "no source after 'faulty:'");
  if (question != std::string::npos) {
    SourceSpec all;
    all.text = spec.text;
    STFX_TRY(parse_params(all, std::string_view(rest).substr(question + 1)));
    std::string inner_query;
    for (auto& [key, value] : all.params) {
      if (capture::is_fault_key(key)) {
        spec.params.emplace_back(key, value);
      } else {
        inner_query += (inner_query.empty() ? "?" : "&") + key + "=" + value;
      }
    }
    inner += inner_query;
  }
  auto parsed = parse_source_spec(inner);
  if (!parsed) {
    return spec_error(spec, "the source under faulty: does not parse: " + parsed.error().message);
  }
  if (parsed->scheme == "faulty") return spec_error(spec, "faulty: under faulty: (give all the faults to one)");
  spec.target = inner;
  auto plan = capture::fault_plan(spec);
  if (!plan) return plan.error();
  return {};
}

}  // namespace

Result<SourceSpec> parse_source_spec(const std::string& text) {
  SourceSpec spec;
  spec.text = text;
  if (text.empty()) return capture::spec_error(spec, "empty source (expected file:PATH or virtual:NAME)");
  const auto scheme_end = scheme_length(text);
  if (!scheme_end) {
    // A plain path is taken whole, '?' included: parameters need file:.
    spec.scheme = "file";
    spec.target = text;
    return spec;
  }
  spec.scheme = text.substr(0, *scheme_end);
  bool known = false;
  for (const std::string_view scheme : kSchemes) known = known || spec.scheme == scheme;
  if (!known) {
    return capture::spec_error(spec, "unknown scheme '" + io::printable(spec.scheme) +
                                         ":' (known: file:, virtual:, v4l2:, libcamera:, faulty:; write a path "
                                         "containing ':' as file:PATH)");
  }
  const std::string rest = text.substr(*scheme_end + 1);
  if (spec.scheme == "faulty") {
    STFX_TRY(parse_faulty(spec, rest));
    return spec;
  }
  const std::size_t question = rest.find('?');
  spec.target = rest.substr(0, question);
  if (spec.target.empty()) {
    const char* missing = spec.scheme == "file"      ? "no path after 'file:'"
                          : spec.scheme == "virtual" ? "no scene after 'virtual:'"
                          : spec.scheme == "v4l2"    ? "no device after 'v4l2:' (e.g. v4l2:/dev/video0)"
                                                     : "no camera after 'libcamera:' (stfx devices lists them)";
    return capture::spec_error(spec, missing);
  }
  if (question != std::string::npos) STFX_TRY(parse_params(spec, std::string_view(rest).substr(question + 1)));
  // Check the values now, so a bad spec fails when the config is read rather
  // than when the source is opened.
  if (spec.scheme == "file") {
    STFX_TRY(capture::file_source_options(spec));
  } else if (spec.scheme == "virtual") {
    STFX_TRY(capture::virtual_source_options(spec));
  } else if (spec.scheme == "v4l2") {
    STFX_TRY(capture::v4l2_source_options(spec));
  } else {
    STFX_TRY(capture::libcamera_source_options(spec));
  }
  return spec;
}

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec_text, const SourceOpenOptions& options) {
  auto spec = parse_source_spec(spec_text);
  if (!spec) return spec.error();
  if (options.size && (options.size->first < 1 || options.size->second < 1)) {
    return capture::spec_error(*spec, "asked for frames of " + std::to_string(options.size->first) + "x" +
                                          std::to_string(options.size->second));
  }
  if (spec->scheme == "file") return capture::open_file_source(*spec, options);
  if (spec->scheme == "virtual") return capture::open_virtual_source(*spec, options);
  if (spec->scheme == "v4l2") return capture::open_v4l2_source(*spec, options);
  if (spec->scheme == "libcamera") return capture::open_libcamera_source(*spec, options);
  return capture::open_faulty_source(*spec, options);
}

std::unique_ptr<FrameSource> make_fallback_source(std::unique_ptr<FrameSource> primary,
                                                  std::unique_ptr<FrameSource> fallback) {
  return capture::make_fallback(std::move(primary), std::move(fallback));
}

bool is_live_spec(const std::string& text) {
  auto spec = parse_source_spec(text);
  return spec && (spec->scheme == "v4l2" || spec->scheme == "libcamera" || spec->scheme == "faulty");
}

namespace capture {

Result<std::unique_ptr<LiveOpener>> make_live_opener(const SourceSpec& spec, Clock& clock) {
  if (spec.scheme == "v4l2") {
    auto opener = make_v4l2_opener(spec, v4l2::current_device_layer());
    if (!opener) return internal_error("source \"" + spec.text + "\": not a v4l2: spec");
    return opener;
  }
  if (spec.scheme == "libcamera") return make_libcamera_opener(spec, clock);
  if (spec.scheme == "faulty") return make_faulty_opener(spec, clock);
  return internal_error("source \"" + spec.text + "\" is not a camera (v4l2:, libcamera:, faulty:)");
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
