// Image sequences through OpenImageIO: a printf pattern ("frames/%04d.png"),
// a folder of images sorted naturally, or a single image file.
//
// Pixels are always read and written as 8 bits per channel. Alpha is kept
// unassociated (straight) both ways ("oiio:UnassociatedAlpha"), so RGBA and
// grey+alpha files round-trip exactly instead of being premultiplied.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <set>
#include <string_view>
#include <system_error>
#include <vector>

#include "core/atomic_output.h"
#include "io/binary_file.h"
#include "io/readers_writers.h"

namespace stfx::io {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

std::string upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::toupper(c); });
  return text;
}

// A file name with one printf integer conversion: %d, %4d or %04d.
struct NamePattern {
  std::string folder;  // "" for the current folder
  std::string prefix;  // file name part before the conversion
  std::string suffix;  // file name part after it
  int width = 0;
  bool zero_pad = false;

  [[nodiscard]] std::string file_name(long long number) const {
    std::string digits = std::to_string(number);
    if (static_cast<int>(digits.size()) < width) {
      digits.insert(0, static_cast<std::size_t>(width) - digits.size(), zero_pad ? '0' : ' ');
    }
    return prefix + digits + suffix;
  }
  [[nodiscard]] std::string path(long long number) const {
    return folder.empty() ? file_name(number) : (fs::path(folder) / file_name(number)).string();
  }
  // The number a file name of this pattern stands for.
  [[nodiscard]] std::optional<long long> number_of(const std::string& name) const {
    if (name.size() <= prefix.size() + suffix.size()) return std::nullopt;
    if (name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
    if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return std::nullopt;
    const std::string middle = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    std::size_t start = middle.find_first_not_of(' ');
    if (start == std::string::npos || middle.size() - start > 15) return std::nullopt;
    long long number = 0;
    for (std::size_t i = start; i < middle.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(middle[i]))) return std::nullopt;
      number = number * 10 + (middle[i] - '0');
    }
    if (file_name(number) != name) return std::nullopt;  // "007" is not a name of %d
    return number;
  }
};

// nullopt with no error: the path has no '%'.
Result<std::optional<NamePattern>> parse_pattern(const std::string& path) {
  if (path.find('%') == std::string::npos) return std::optional<NamePattern>{};
  const fs::path p(path);
  const std::string name = p.filename().string();
  const std::string folder = p.parent_path().string();
  if (folder.find('%') != std::string::npos || name.find('%') == std::string::npos) {
    return bad_input(path + ": the number pattern (such as %04d) must be in the file name, not the folder");
  }
  const std::size_t percent = name.find('%');
  std::size_t i = percent + 1;
  NamePattern pattern;
  pattern.folder = folder;
  if (i < name.size() && name[i] == '0') {
    pattern.zero_pad = true;
    ++i;
  }
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) {
    pattern.width = pattern.width * 10 + (name[i] - '0');
    if (pattern.width > 18) return bad_input(path + ": number pattern too wide");
    ++i;
  }
  if (i >= name.size() || name[i] != 'd') {
    return bad_input(path + ": '%' must start a number pattern such as %04d or %d");
  }
  pattern.prefix = name.substr(0, percent);
  pattern.suffix = name.substr(i + 1);
  if (pattern.suffix.find('%') != std::string::npos) return bad_input(path + ": only one number pattern is allowed");
  return std::optional<NamePattern>{pattern};
}

bool exists_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// Natural order: runs of digits compare as numbers ("2.png" < "10.png").
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < a.size() && j < b.size()) {
    const auto ca = static_cast<unsigned char>(a[i]);
    const auto cb = static_cast<unsigned char>(b[j]);
    if (std::isdigit(ca) && std::isdigit(cb)) {
      std::size_t ei = i;
      std::size_t ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      std::size_t si = i;
      std::size_t sj = j;
      while (si + 1 < ei && a[si] == '0') ++si;
      while (sj + 1 < ej && b[sj] == '0') ++sj;
      const std::string_view na(a.data() + si, ei - si);
      const std::string_view nb(b.data() + sj, ej - sj);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ei;
      j = ej;
      continue;
    }
    const int la = std::tolower(ca);
    const int lb = std::tolower(cb);
    if (la != lb) return la < lb;
    ++i;
    ++j;
  }
  if ((i < a.size()) != (j < b.size())) return j < b.size();
  return a < b;  // equal up to case and zero padding
}

// Lower-case extensions (without the dot) OIIO has a reader for.
std::set<std::string> readable_extensions() {
  std::set<std::string> out;
  std::string list;
  OIIO::getattribute("extension_list", list);
  // "tiff:tif,tiff;png:png;..."
  std::size_t pos = 0;
  while (pos < list.size()) {
    std::size_t end = list.find(';', pos);
    if (end == std::string::npos) end = list.size();
    const std::string entry = list.substr(pos, end - pos);
    const std::size_t colon = entry.find(':');
    std::size_t p = colon == std::string::npos ? 0 : colon + 1;
    while (p < entry.size()) {
      std::size_t comma = entry.find(',', p);
      if (comma == std::string::npos) comma = entry.size();
      if (comma > p) out.insert(lower(entry.substr(p, comma - p)));
      p = comma + 1;
    }
    pos = end + 1;
  }
  return out;
}

Result<std::vector<std::string>> list_pattern(const std::string& path, const NamePattern& pattern) {
  std::optional<long long> first;
  if (exists_file(pattern.path(0))) {
    first = 0;
  } else if (exists_file(pattern.path(1))) {
    first = 1;
  } else {
    std::error_code ec;
    const fs::path folder = pattern.folder.empty() ? fs::path(".") : fs::path(pattern.folder);
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
      const auto number = pattern.number_of(it->path().filename().string());
      if (number && (!first || *number < *first) && exists_file(it->path().string())) first = number;
    }
  }
  if (!first) return bad_input(path + ": no file matches this pattern");
  std::vector<std::string> files;
  for (long long n = *first; exists_file(pattern.path(n)); ++n) files.push_back(pattern.path(n));
  return files;
}

Result<std::vector<std::string>> list_folder(const std::string& path) {
  const std::set<std::string> extensions = readable_extensions();
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;
    std::string ext = lower(it->path().extension().string());
    if (ext.size() < 2 || extensions.count(ext.substr(1)) == 0) continue;
    names.push_back(name);
  }
  if (ec) return bad_input(path + ": cannot list the folder: " + ec.message());
  if (names.empty()) return bad_input(path + ": the folder holds no image files");
  std::sort(names.begin(), names.end(), natural_less);
  std::vector<std::string> files;
  files.reserve(names.size());
  for (const std::string& name : names) files.push_back((fs::path(path) / name).string());
  return files;
}

OIIO::ImageSpec read_config() {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  return config;
}

Result<std::unique_ptr<OIIO::ImageInput>> open_image(const std::string& file) {
  const OIIO::ImageSpec config = read_config();
  auto in = OIIO::ImageInput::open(file, &config);
  if (!in) return bad_input(file + ": cannot read the image: " + oiio_message(OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.deep) return bad_input(file + ": deep images are not supported");
  if (spec.depth != 1)
    return bad_input(file + ": volume images (depth " + std::to_string(spec.depth) + ") are not supported");
  if (spec.nchannels < 1) return bad_input(file + ": the image has no channels");
  STFX_TRY(validate_frame_size(file, spec.width, spec.height));
  return in;
}

class ImageSequenceReader final : public FrameReader {
 public:
  ImageSequenceReader(std::vector<std::string> files, int file_channels, StreamInfo info)
      : files_(std::move(files)), file_channels_(file_channels), info_(std::move(info)) {}

  [[nodiscard]] const StreamInfo& info() const override { return info_; }

  Result<bool> read(Frame& frame) override {
    if (next_ >= files_.size()) return false;
    const std::string& file = files_[next_];
    try {
      auto in = open_image(file);
      if (!in) return in.error();
      const OIIO::ImageSpec& spec = (*in)->spec();
      const FrameFormat& want = info_.format;
      if (spec.width != want.width || spec.height != want.height) {
        return bad_input(file + ": size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                         " differs from the first image's " + std::to_string(want.width) + "x" +
                         std::to_string(want.height));
      }
      if (spec.nchannels != file_channels_) {
        return bad_input(file + ": " + std::to_string(spec.nchannels) + " channels, the first image has " +
                         std::to_string(file_channels_));
      }
      if (!(frame.format == want)) frame.allocate(want);
      if (!(*in)->read_image(0, 0, 0, want.channels(), OIIO::TypeDesc::UINT8, frame.planes[0].pixels.data())) {
        return bad_input(file + ": cannot read the pixels: " + oiio_message((*in)->geterror()));
      }
      (*in)->close();
    } catch (const std::exception& e) {
      return bad_input(file + ": cannot read the image: " + oiio_message(e.what()));
    }
    ++next_;
    return true;
  }

  Result<void> skip(std::size_t count) override {
    next_ += std::min(count, files_.size() - next_);
    return {};
  }

 private:
  std::vector<std::string> files_;
  int file_channels_ = 0;
  StreamInfo info_;
  std::size_t next_ = 0;
};

Result<std::unique_ptr<FrameReader>> open_reader_impl(const std::string& path) {
  auto pattern = parse_pattern(path);
  if (!pattern) return pattern.error();
  std::vector<std::string> files;
  std::error_code ec;
  bool single = false;
  if (*pattern) {
    auto listed = list_pattern(path, **pattern);
    if (!listed) return listed.error();
    files = std::move(*listed);
  } else if (fs::is_directory(path, ec)) {
    auto listed = list_folder(path);
    if (!listed) return listed.error();
    files = std::move(*listed);
  } else if (exists_file(path)) {
    files.push_back(path);
    single = true;
  } else {
    return bad_input(path + ": no such file or folder");
  }

  auto first = open_image(files.front());
  if (!first) return first.error();
  const OIIO::ImageSpec& spec = (*first)->spec();
  StreamInfo info;
  info.format = FrameFormat{spec.width, spec.height, model_for_channels(spec.nchannels)};
  info.fps = 25.0;
  info.frame_count = files.size();
  info.source_bits = spec.get_int_attribute("oiio:BitsPerSample", static_cast<int>(spec.format.size()) * 8);
  const std::string kind = upper((*first)->format_name());
  if (single) {
    info.description = kind + " image";
  } else {
    info.description =
        kind + " image sequence, " + std::to_string(files.size()) + (files.size() == 1 ? " file" : " files");
  }
  if (spec.nchannels > 4) {
    info.description += " (" + std::to_string(spec.nchannels) + " channels, the first 4 read as RGBA)";
  }
  const int channels = spec.nchannels;
  (*first)->close();
  return std::unique_ptr<FrameReader>(new ImageSequenceReader(std::move(files), channels, std::move(info)));
}

class ImageSequenceWriter final : public FrameWriter {
 public:
  ImageSequenceWriter(std::string path, std::optional<NamePattern> pattern, FrameFormat format,
                      const OutputOptions& options)
      : path_(std::move(path)),
        pattern_(std::move(pattern)),
        format_(format),
        force_(options.force),
        checked_(options.frame_count) {}

  [[nodiscard]] const FrameFormat& format() const override { return format_; }

  Result<void> write(const Frame& frame) override {
    if (finished_) return internal_error(path_ + ": write() after finish()");
    STFX_TRY(io::check_frame_format(path_, format_, frame.format));
    if (!pattern_ && written_ > 0) {
      return bad_input(path_ + ": more than one frame needs a numbered pattern such as out/%04d.png");
    }
    const std::string name = pattern_ ? pattern_->path(static_cast<long long>(written_)) : path_;
    if (written_ >= checked_) STFX_TRY(check_may_write(name, force_));
    const std::string temp = outputs_.add(name);
    try {
      STFX_TRY(write_image(name, temp, frame));
    } catch (const std::exception& e) {
      return internal_error(name + ": cannot write: " + oiio_message(e.what()));
    }
    ++written_;
    return {};
  }

  Result<void> finish() override {
    if (finished_) return committed_ ? Result<void>{} : internal_error(path_ + ": finishing failed before");
    finished_ = true;
    STFX_TRY(outputs_.commit());
    committed_ = true;
    // Written over a longer sequence (--force): the old frames after ours
    // would read back as part of it. They go; a gap ends the old run.
    if (pattern_ && force_) {
      for (auto k = static_cast<long long>(written_); exists_file(pattern_->path(k)); ++k) {
        std::error_code ec;
        fs::remove(pattern_->path(k), ec);
        if (ec) return io_error(pattern_->path(k) + ": cannot remove the old frame: " + ec.message());
      }
    }
    return {};
  }

 private:
  OIIO::ImageSpec spec() const {
    const int channels = format_.channels();
    OIIO::ImageSpec spec(format_.width, format_.height, channels, OIIO::TypeDesc::UINT8);
    if (format_.model == ColourModel::Grey) spec.channelnames = {"Y"};
    if (format_.model == ColourModel::GreyAlpha) spec.channelnames = {"Y", "A"};
    if (format_.model == ColourModel::GreyAlpha || format_.model == ColourModel::Rgba) {
      spec.alpha_channel = channels - 1;
      spec.attribute("oiio:UnassociatedAlpha", 1);
    }
    return spec;
  }

  // Writes `frame` to `temp` (the hidden name of `name`). OIIO's writers do
  // not all report a failed write (PNG on a full disk closes "fine" with a
  // truncated file), so where the format takes an IO proxy the image is
  // encoded in memory and written here with every error checked; elsewhere
  // the file OIIO wrote is read back, and a file that does not decode is a
  // failed write. Errors are the system's (exit 3), never silent.
  Result<void> write_image(const std::string& name, const std::string& temp, const Frame& frame) {
    auto out = OIIO::ImageOutput::create(name);
    if (!out) return bad_input(name + ": no image format writes this name: " + oiio_message(OIIO::geterror()));
    const OIIO::ImageSpec image_spec = spec();
    const auto failed = [&](const std::string& why) { return io_error(name + ": cannot write: " + oiio_message(why)); };
    std::vector<unsigned char> encoded;
    OIIO::Filesystem::IOVecOutput proxy(encoded);
    const bool in_memory = out->supports("ioproxy") != 0 && out->set_ioproxy(&proxy);
    if (!out->open(temp, image_spec)) return failed(out->geterror());
    if (!out->write_image(OIIO::TypeDesc::UINT8, frame.planes[0].pixels.data())) return failed(out->geterror());
    if (!out->close()) return failed(out->geterror());
    if (in_memory) {
      auto file = OutputFile::create(temp, name);
      if (!file) return file.error();
      STFX_TRY(file->write(encoded.data(), encoded.size()));
      return file->close();
    }
    return check_reads_back(name, temp);
  }

  static Result<void> check_reads_back(const std::string& name, const std::string& temp) {
    auto in = OIIO::ImageInput::open(temp);
    std::vector<std::uint8_t> pixels;
    bool ok = in != nullptr;
    if (ok) {
      const OIIO::ImageSpec& spec = in->spec();
      pixels.resize(static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height) *
                    static_cast<std::size_t>(spec.nchannels));
      ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data());
      in->close();
    }
    if (!ok) {
      (void)OIIO::geterror();
      return io_error(name + ": cannot write: the written file does not read back (a full disk?)");
    }
    return {};
  }

  AtomicOutputs outputs_;  // first member: removes the temporaries last
  std::string path_;
  std::optional<NamePattern> pattern_;
  FrameFormat format_;
  bool force_ = false;
  std::size_t checked_ = 0;  // names 0..checked_-1 passed check_may_write at open
  std::size_t written_ = 0;
  bool finished_ = false;
  bool committed_ = false;
};

Result<std::unique_ptr<FrameWriter>> open_writer_impl(const std::string& path, const FrameFormat& format,
                                                      const OutputOptions& options) {
  if (format.model == ColourModel::Yuv420) {
    return bad_input(path + ": image files take grey, grey+alpha, RGB or RGBA frames, not YUV 4:2:0");
  }
  STFX_TRY(validate_frame_size(path, format.width, format.height));
  auto pattern = parse_pattern(path);
  if (!pattern) return pattern.error();
  if (!*pattern && options.frame_count > 1) {
    return bad_input(path + ": " + std::to_string(options.frame_count) +
                     " frames need a numbered pattern such as out/%04d.png");
  }
  const std::string first_name = *pattern ? (*pattern)->path(0) : path;
  {
    auto probe = OIIO::ImageOutput::create(first_name);
    if (!probe) return bad_input(first_name + ": no image format writes this name: " + oiio_message(OIIO::geterror()));
  }
  const std::size_t names = *pattern ? options.frame_count : std::min<std::size_t>(options.frame_count, 1);
  for (std::size_t k = 0; k < names; ++k) {
    STFX_TRY(check_may_write(*pattern ? (*pattern)->path(static_cast<long long>(k)) : path, options.force));
  }
  return std::unique_ptr<FrameWriter>(new ImageSequenceWriter(path, std::move(*pattern), format, options));
}

}  // namespace

std::string oiio_message(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text.empty() ? std::string("unknown error") : text;
}

Result<std::unique_ptr<FrameReader>> open_image_sequence_reader(const std::string& path) {
  try {
    return open_reader_impl(path);
  } catch (const std::exception& e) {
    return internal_error(path + ": " + oiio_message(e.what()));
  }
}

Result<std::unique_ptr<FrameWriter>> open_image_sequence_writer(const std::string& path, const FrameFormat& format,
                                                                const OutputOptions& options) {
  try {
    return open_writer_impl(path, format, options);
  } catch (const std::exception& e) {
    return internal_error(path + ": " + oiio_message(e.what()));
  }
}

}  // namespace stfx::io
