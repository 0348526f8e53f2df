// Outputs are written under a temporary name beside their final path and
// renamed into place only when complete, so an interrupted or failed render
// never leaves a half-written file where a finished one is expected, and an
// existing output is never touched without --force.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace stfx {

// Fails with BadInput "PATH: exists (use --force to overwrite)" when
// `path` exists and `force` is false.
Result<void> check_may_write(const std::string& path, bool force);

// `text` written to `path` under a temporary name and renamed when complete;
// refuses an existing file without force. Errors name the path and `what`
// ("plane file", "surface file").
Result<void> write_text_atomically(const std::string& path, std::string_view text, bool force, const std::string& what);

// A set of files that become visible together. Each add() returns the
// temporary path to write; commit() renames them all; destruction without
// commit() removes the temporaries. Not copyable; movable.
class AtomicOutputs {
 public:
  AtomicOutputs() = default;
  AtomicOutputs(const AtomicOutputs&) = delete;
  AtomicOutputs& operator=(const AtomicOutputs&) = delete;
  AtomicOutputs(AtomicOutputs&& other) noexcept;
  AtomicOutputs& operator=(AtomicOutputs&& other) noexcept;
  ~AtomicOutputs();

  // Temporary path for `final_path`: same folder, hidden, keeps the extension
  // ("dir/.name.stfx-part-PID.ext") so libraries that look at it still work.
  std::string add(const std::string& final_path);
  Result<void> commit();
  void abandon();  // removes the temporaries now

 private:
  struct Entry {
    std::string final_path;
    std::string temp_path;
  };
  std::vector<Entry> entries_;
};

}  // namespace stfx
