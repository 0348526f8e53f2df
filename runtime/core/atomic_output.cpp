#include "core/atomic_output.h"

#include <fstream>

#include <unistd.h>

#include <filesystem>
#include <system_error>

namespace stfx {

namespace fs = std::filesystem;

Result<void> check_may_write(const std::string& path, bool force) {
  std::error_code ec;
  if (!force && fs::exists(fs::path(path), ec)) {
    return bad_input(path + ": exists (use --force to overwrite)");
  }
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    return bad_input(path + ": folder " + parent.string() + " does not exist");
  }
  return {};
}

AtomicOutputs::AtomicOutputs(AtomicOutputs&& other) noexcept : entries_(std::move(other.entries_)) {
  other.entries_.clear();
}

AtomicOutputs& AtomicOutputs::operator=(AtomicOutputs&& other) noexcept {
  if (this != &other) {
    abandon();
    entries_ = std::move(other.entries_);
    other.entries_.clear();
  }
  return *this;
}

AtomicOutputs::~AtomicOutputs() {
  abandon();
}

std::string AtomicOutputs::add(const std::string& final_path) {
  const fs::path path(final_path);
  fs::path temp = path.parent_path() /
                  ("." + path.stem().string() + ".stfx-part-" + std::to_string(::getpid()) + path.extension().string());
  entries_.push_back({final_path, temp.string()});
  return entries_.back().temp_path;
}

Result<void> AtomicOutputs::commit() {
  for (const Entry& entry : entries_) {
    std::error_code ec;
    fs::rename(entry.temp_path, entry.final_path, ec);
    if (ec) {
      return io_error(entry.final_path + ": cannot move finished output into place: " + ec.message());
    }
  }
  entries_.clear();
  return {};
}

void AtomicOutputs::abandon() {
  for (const Entry& entry : entries_) {
    std::error_code ec;
    fs::remove(entry.temp_path, ec);
  }
  entries_.clear();
}

Result<void> write_text_atomically(const std::string& path, std::string_view text, bool force,
                                   const std::string& what) {
  STFX_TRY(check_may_write(path, force));
  AtomicOutputs outputs;
  const std::string temp = outputs.add(path);
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) return internal_error(path + ": cannot write the " + what);
  }
  return outputs.commit();
}

}  // namespace stfx
