// stfx info INPUT: dimensions, channels, frame count, fps, memory it needs.
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "io/load.h"

namespace stfx::cli {

namespace {

struct InfoArguments {
  std::string input;
  InputArguments in;
};

int run_info(const InfoArguments& args) {
  auto options = input_options(args.in);
  if (!options) return report(options.error());
  auto budget = memory_budget(args.in);
  if (!budget) return report(budget.error());
  auto reader = open_reader(args.input, *options);
  if (!reader) return report(reader.error());
  const StreamInfo& info = (*reader)->info();
  std::printf("input:      %s\n", args.input.c_str());
  std::printf("format:     %s\n", info.description.c_str());
  std::printf("size:       %dx%d\n", info.format.width, info.format.height);
  std::printf("colour:     %s", to_string(info.format.model).c_str());
  if (info.format.model == ColourModel::Yuv420) {
    const PlaneLayout chroma = info.format.plane(1);
    std::printf(" (Y %dx%d, U and V %dx%d)", info.format.width, info.format.height, chroma.width, chroma.height);
  } else {
    std::printf(" (%d channel%s", info.format.channels(), info.format.channels() == 1 ? "" : "s");
    if (info.source_bits > 8) {
      std::printf("; %d-bit source, processed at 8 bits)", info.source_bits);
    } else {
      std::printf(", 8 bit)");
    }
  }
  if (info.format.model == ColourModel::Yuv420 && info.source_bits > 8) {
    std::printf(" (%d-bit source, processed at 8 bits)", info.source_bits);
  }
  if (!info.display_transform.empty()) {
    std::printf("\norientation: %s", info.display_transform.c_str());
    if (info.display_transform_applied) {
      std::printf(" (applied, as players show it; --no-autorotate keeps the stored frames)");
    } else if (!args.in.no_autorotate) {
      std::printf(" (not applied)");
    } else {
      std::printf(" (not applied: --no-autorotate)");
    }
  }
  std::printf("\nframes:     ");
  if (info.frame_count) {
    std::printf("%zu\n", *info.frame_count);
  } else {
    std::printf("unknown\n");
  }
  std::printf("fps:        %g\n", info.fps);
  const auto bytes = clip_bytes(info, FrameRange{});
  if (bytes) {
    std::printf("memory:     %s as a volume (%llu bytes); budget %s\n", human_bytes(*bytes).c_str(),
                static_cast<unsigned long long>(*bytes), human_bytes(budget->limit()).c_str());
    if (*bytes > budget->limit())
      std::printf("            (over the budget: render it with --frames or a larger --memory-budget)\n");
  }
  return kExitOk;
}

}  // namespace

Command add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArguments>();
  CLI::App* sub = app.add_subcommand("info", "Describe an input: size, channels, frames, fps, memory it needs");
  sub->add_option("INPUT", args->input, "video, image sequence (dir/%04d.png or a folder), .y4m, .qcif, .y, .raw")
      ->required();
  add_input_options(*sub, args->in);
  return {sub, [args] { return run_info(*args); }};
}

}  // namespace stfx::cli
