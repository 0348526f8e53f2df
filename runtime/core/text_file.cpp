#include "core/text_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace stfx {

namespace fs = std::filesystem;

Result<std::string> read_text_file(const std::string& path, std::uint64_t limit, std::string_view what) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    if (!ec || ec == std::errc::no_such_file_or_directory) return bad_input(path + ": no such file");
    return bad_input(path + ": cannot open: " + ec.message());
  }
  if (fs::is_directory(status)) return bad_input(path + ": is a folder, not a " + std::string(what));
  if (!fs::is_regular_file(status)) {
    return bad_input(path + ": is not a regular file (a FIFO, device or socket cannot be read as a " +
                     std::string(what) + ")");
  }
  const auto size = fs::file_size(path, ec);
  if (!ec && size > limit) {
    return bad_input(path + ": is " + std::to_string(size) + " bytes, too large for a " + std::string(what));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return bad_input(path + ": cannot open the " + std::string(what));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return bad_input(path + ": cannot read the " + std::string(what));
  return text.str();
}

}  // namespace stfx
