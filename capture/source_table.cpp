#include "source_table.h"

#include <string>

#include "faulty/faulty_source.h"
#include "file/file_source.h"
#include "libcamera/libcamera_options.h"
#include "libcamera/libcamera_source.h"
#include "live_source.h"
#include "v4l2/v4l2_source.h"
#include "virtual/virtual_source.h"

namespace stfx::capture {
namespace {

// The option parsers return the options; the table only needs their verdict.
template <auto Parse>
Result<void> checked(const SourceSpec& spec) {
  STFX_TRY(Parse(spec));
  return {};
}

Result<std::unique_ptr<LiveOpener>> v4l2_opener(const SourceSpec& spec, Clock& /*clock*/) {
  auto opener = make_v4l2_opener(spec, v4l2::current_device_layer());
  if (!opener) return internal_error("source \"" + spec.text + "\": not a v4l2: spec");
  return opener;
}

}  // namespace

const std::vector<SourceEntry>& source_table() {
  static const std::vector<SourceEntry> table{
      {"file", "no path after 'file:'", false, checked<file_source_options>, open_file_source, nullptr},
      {"virtual", "no scene after 'virtual:'", false, checked<virtual_source_options>, open_virtual_source, nullptr},
      {"v4l2", "no device after 'v4l2:' (e.g. v4l2:/dev/video0)", false, checked<v4l2_source_options>, open_v4l2_source,
       v4l2_opener},
      {"libcamera", "no camera after 'libcamera:' (stfx devices lists them)", false, checked<libcamera_source_options>,
       open_libcamera_source, make_libcamera_opener},
      // Checked by the parser itself: the wrapper's keys and the inner spec.
      {"faulty", "no source after 'faulty:'", true, nullptr, open_faulty_source, make_faulty_opener},
  };
  return table;
}

const SourceEntry* find_source(std::string_view scheme) {
  for (const SourceEntry& entry : source_table()) {
    if (scheme == entry.scheme) return &entry;
  }
  return nullptr;
}

std::string known_schemes() {
  std::string out;
  for (const SourceEntry& entry : source_table()) out += (out.empty() ? "" : ", ") + std::string(entry.scheme) + ":";
  return out;
}

}  // namespace stfx::capture
