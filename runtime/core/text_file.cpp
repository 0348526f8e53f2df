#include "core/text_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace stfx {

namespace fs = std::filesystem;

std::string file_problem(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    return !ec || ec == std::errc::no_such_file_or_directory ? "no such file" : "cannot open: " + ec.message();
  }
  if (fs::is_directory(status)) return "is a folder";
  if (!fs::is_regular_file(status)) return "is not a regular file (a FIFO, device or socket)";
  if (::access(path.c_str(), R_OK) != 0) return std::string("cannot read: ") + std::strerror(errno);
  return "";
}

Result<std::string> read_text_file(const std::string& path, std::uint64_t limit, std::string_view what) {
  if (const std::string problem = file_problem(path); !problem.empty()) {
    return bad_input(path + ": " + problem + (problem == "is a folder" ? ", not a " + std::string(what) : ""));
  }
  std::error_code ec;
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
