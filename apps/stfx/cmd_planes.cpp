// stfx planes FILE: a plane file's planes in words; exit 2 if malformed.
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "geometry/plane_file.h"

namespace stfx::cli {

Command add_planes_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("planes", "Print a plane file's planes in words (exit 2 if malformed)");
  sub->add_option("FILE", *file, "plane file (thesis Figure 13 format)")->required();
  return {sub, [file] {
            auto planes = read_plane_file(*file);
            if (!planes) return report(planes.error());
            std::printf("%s: %zu plane%s\n", file->c_str(), planes->size(), planes->size() == 1 ? "" : "s");
            for (std::size_t k = 0; k < planes->size(); ++k) {
              std::printf("plane %zu: %s\n", k, describe((*planes)[k]).c_str());
            }
            return kExitOk;
          }};
}

}  // namespace stfx::cli
