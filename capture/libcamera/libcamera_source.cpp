// libcamera: with libcamera 0.0.3's API (Debian 12).
#include "libcamera/libcamera_source.h"

#include <spdlog/spdlog.h>
#include <sys/mman.h>

#include <libcamera/libcamera.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <ostream>
#include <streambuf>
#include <thread>
#include <utility>

#include "libcamera/libcamera_options.h"
#include "spec_params.h"
#include "v4l2/pixel_converter.h"

namespace stfx::capture {

namespace {

namespace lc = libcamera;

constexpr double kCallDeadline = 3.0;   // acquire, configure, allocate, stop, release, listing
constexpr double kStartDeadline = 5.0;  // the manager's start (enumeration), a camera's start (sensor power-up)

// What a call that missed its deadline still holds: kept for ever, since the
// stuck libcamera thread may touch it when (if) it returns.
void abandon(std::shared_ptr<void> held) {
  static std::mutex mutex;
  static auto* graveyard = new std::vector<std::shared_ptr<void>>();  // never freed, on purpose
  const std::lock_guard lock(mutex);
  graveyard->push_back(std::move(held));
}

// Runs calls on one worker thread and waits for each with a deadline. After a
// call misses its deadline the runner is stuck: later calls fail at once.
class CallRunner {
 public:
  CallRunner() : shared_(std::make_shared<Shared>()) {
    thread_ = std::thread([shared = shared_] { work(*shared); });
  }
  CallRunner(const CallRunner&) = delete;
  CallRunner& operator=(const CallRunner&) = delete;
  ~CallRunner() {
    {
      const std::lock_guard lock(shared_->mutex);
      shared_->quit = true;
    }
    shared_->wake.notify_all();
    if (stuck_) {
      thread_.detach();  // it holds the shared state; it ends when (if) the call returns
    } else {
      thread_.join();
    }
  }

  [[nodiscard]] bool stuck() const { return stuck_; }

  template <class T>
  Result<T> call(const std::string& what, double seconds, std::function<T()> function) {
    if (stuck_) return internal_error(what + ": not tried, an earlier libcamera call never returned");
    auto task = std::make_shared<std::packaged_task<T()>>(std::move(function));
    std::future<T> done = task->get_future();
    {
      const std::lock_guard lock(shared_->mutex);
      shared_->queue.emplace_back([task] { (*task)(); });
    }
    shared_->wake.notify_one();
    if (done.wait_for(std::chrono::duration<double>(seconds)) != std::future_status::ready) {
      stuck_ = true;
      return internal_error(what + " did not return within " + rate_text(seconds) + " s");
    }
    return done.get();
  }

 private:
  struct Shared {
    std::mutex mutex;
    std::condition_variable wake;
    std::deque<std::function<void()>> queue;
    bool quit = false;
  };
  static void work(Shared& shared) {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock lock(shared.mutex);
        shared.wake.wait(lock, [&] { return shared.quit || !shared.queue.empty(); });
        if (shared.queue.empty()) return;
        job = std::move(shared.queue.front());
        shared.queue.pop_front();
      }
      job();
    }
  }

  std::shared_ptr<Shared> shared_;
  std::thread thread_;
  bool stuck_ = false;
};

// libcamera's own log is for its developers: its errors go to our log (as
// errors), the rest (no IPA modules here, its version) to debug. A user who
// set LIBCAMERA_LOG_LEVELS or LIBCAMERA_LOG_FILE gets libcamera's logging
// as libcamera does it. (0.0.3's logSetLevel reaches only the categories
// already created, so the stream is the dependable hook.)
class LogForwarder final : public std::streambuf {
 protected:
  std::streamsize xsputn(const char* text, std::streamsize count) override {
    const std::lock_guard lock(mutex_);
    for (std::streamsize k = 0; k < count; ++k) put(text[k]);
    return count;
  }
  int_type overflow(int_type c) override {
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    const std::lock_guard lock(mutex_);
    put(traits_type::to_char_type(c));
    return c;
  }

 private:
  void put(char c) {
    if (c != '\n') {
      if (line_.size() < 4096) line_ += c;
      return;
    }
    // "[time] [thread] SEVERITY Category file:line message"
    const bool error = line_.find(" ERROR ") != std::string::npos || line_.find(" FATAL ") != std::string::npos;
    std::size_t start = line_.rfind("] ");
    start = start == std::string::npos ? 0 : start + 2;
    if (error) {
      spdlog::error("libcamera: {}", line_.substr(start));
    } else {
      spdlog::debug("libcamera: {}", line_.substr(start));
    }
    line_.clear();
  }
  std::mutex mutex_;
  std::string line_;
};

void quiet_libcamera_logs() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (std::getenv("LIBCAMERA_LOG_LEVELS") != nullptr || std::getenv("LIBCAMERA_LOG_FILE") != nullptr) return;
    static auto* forwarder = new LogForwarder();        // for ever: libcamera logs until exit
    static auto* stream = new std::ostream(forwarder);  // NOLINT(cppcoreguidelines-owning-memory)
    lc::logSetStream(stream, false);
  });
}

// The one CameraManager of the process (libcamera allows one), shared by
// every source and listing while any uses it.
class Manager {
 public:
  static Result<std::shared_ptr<Manager>> get() {
    static std::mutex mutex;
    static std::weak_ptr<Manager> current;
    const std::lock_guard lock(mutex);
    if (auto existing = current.lock()) return existing;
    quiet_libcamera_logs();
    auto manager = std::shared_ptr<Manager>(new Manager());
    auto cm = std::make_shared<lc::CameraManager>();
    auto started =
        manager->runner_.call<int>("libcamera: CameraManager::start()", kStartDeadline, [cm] { return cm->start(); });
    if (!started) {
      abandon(cm);
      return started.error();
    }
    if (*started != 0) return internal_error("libcamera: CameraManager::start() failed: " + errno_name(-*started));
    manager->cm_ = std::move(cm);
    current = manager;
    return manager;
  }

  Manager(const Manager&) = delete;
  Manager& operator=(const Manager&) = delete;
  ~Manager() {
    if (!cm_) return;
    auto cm = cm_;
    if (!runner_.stuck()) {
      auto stopped = runner_.call<int>("libcamera: CameraManager::stop()", kCallDeadline, [cm] {
        cm->stop();
        return 0;
      });
      if (!stopped) spdlog::warn("{}", stopped.error().message);
    }
    if (runner_.stuck()) abandon(cm_);
  }

  lc::CameraManager& cm() { return *cm_; }
  CallRunner& runner() { return runner_; }

  static std::string errno_name(int error) {
    return std::string(std::strerror(error)) + " (errno " + std::to_string(error) + ")";
  }

  // "libcamera v0.0.3 sees no cameras" / "cameras: 0: ID (model), ..."
  std::string camera_list() {
    const auto cameras = cm_->cameras();
    if (cameras.empty()) return "libcamera " + lc::CameraManager::version() + " sees no cameras";
    std::string text = "cameras:";
    for (std::size_t k = 0; k < cameras.size(); ++k) {
      text += (k == 0 ? " " : ", ") + std::to_string(k) + ": " + cameras[k]->id();
    }
    return text;
  }

  std::shared_ptr<lc::Camera> find(const std::string& id) {
    if (auto camera = cm_->get(id)) return camera;
    if (!id.empty() && std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
        id.size() < 4) {
      const auto cameras = cm_->cameras();
      const auto index = static_cast<std::size_t>(std::stoul(id));
      if (index < cameras.size()) return cameras[index];
    }
    return nullptr;
  }

 private:
  Manager() = default;
  CallRunner runner_;  // declared first: destroyed after cm_ is let go
  std::shared_ptr<lc::CameraManager> cm_;
};

struct Named {
  PixelCode code;
  lc::PixelFormat format;
};
// V4L2's RGB3 (bytes R, G, B) is DRM's and libcamera's BGR888.
const std::array<Named, 6> kFormats{{{PixelCode::Yuyv, lc::formats::YUYV},
                                     {PixelCode::Nv12, lc::formats::NV12},
                                     {PixelCode::Rgb24, lc::formats::BGR888},
                                     {PixelCode::Bgr24, lc::formats::RGB888},
                                     {PixelCode::Mjpeg, lc::formats::MJPEG},
                                     {PixelCode::Grey, lc::formats::R8}}};

std::optional<PixelCode> code_of(const lc::PixelFormat& format) {
  for (const Named& named : kFormats) {
    if (named.format == format) return named.code;
  }
  return std::nullopt;
}

lc::PixelFormat format_of(PixelCode code) {
  for (const Named& named : kFormats) {
    if (named.code == code) return named.format;
  }
  return {};
}

std::string location_of(const lc::Camera& camera) {
  const auto location = camera.properties().get(lc::properties::Location);
  if (!location) return "";
  switch (*location) {
    case lc::properties::CameraLocationFront:
      return "front";
    case lc::properties::CameraLocationBack:
      return "back";
    case lc::properties::CameraLocationExternal:
      return "external";
    default:
      return "";
  }
}

std::string model_of(const lc::Camera& camera) {
  const auto model = camera.properties().get(lc::properties::Model);
  return model ? *model : "";
}

// Everything libcamera's thread touches, kept alive by shared_ptr so that an
// abandoned source cannot leave it dangling.
struct Completion {
  std::mutex mutex;
  std::condition_variable done;
  std::deque<lc::Request*> completed;
  bool disconnected = false;

  void on_request(lc::Request* request) {
    {
      const std::lock_guard lock(mutex);
      completed.push_back(request);
    }
    done.notify_one();
  }
  void on_disconnect() {
    {
      const std::lock_guard lock(mutex);
      disconnected = true;
    }
    done.notify_all();
  }
};

struct Mapping {
  void* address = nullptr;
  std::size_t length = 0;
  const std::uint8_t* data = nullptr;  // plane 0
};

class LibcameraSource final : public LiveSource {
 public:
  LibcameraSource(std::shared_ptr<Manager> manager, std::string what, Clock& clock)
      : manager_(std::move(manager)),
        what_(std::move(what)),
        clock_(clock),
        completion_(std::make_shared<Completion>()) {}
  LibcameraSource(const LibcameraSource&) = delete;
  LibcameraSource& operator=(const LibcameraSource&) = delete;
  ~LibcameraSource() override { shutdown(); }

  Result<void> start(const LibcameraOptions& options, const SourceOpenOptions& open_options, bool& absent,
                     std::string& negotiation, bool& adjusted);

  [[nodiscard]] const SourceInfo& info() const override { return info_; }
  ReadStatus read(Frame& frame, double& timestamp, double timeout, std::string& why) override;

 protected:
  [[nodiscard]] double now() const override { return clock_.now(); }

 private:
  void requeue(lc::Request* request) {
    request->reuse(lc::Request::ReuseBuffers);
    if (camera_->queueRequest(request) != 0) spdlog::debug("{}: queueRequest failed", what_);
  }
  void shutdown();

  std::shared_ptr<Manager> manager_;
  std::string what_;
  Clock& clock_;
  std::shared_ptr<Completion> completion_;
  std::shared_ptr<lc::Camera> camera_;
  bool acquired_ = false;
  bool started_ = false;
  bool connected_ = false;
  std::shared_ptr<lc::CameraConfiguration> config_;
  std::shared_ptr<lc::FrameBufferAllocator> allocator_;
  lc::Stream* stream_ = nullptr;
  std::vector<std::unique_ptr<lc::Request>> requests_;
  std::vector<Mapping> mappings_;
  std::optional<PixelConverter> converter_;
  PixelCode code_ = PixelCode::Yuyv;
  SourceInfo info_;
  std::optional<std::uint64_t> first_ns_;
  double last_timestamp_ = -1;
};

Result<void> LibcameraSource::start(const LibcameraOptions& options, const SourceOpenOptions& open_options,
                                    bool& absent, std::string& negotiation, bool& adjusted) {
  absent = false;
  adjusted = false;
  CallRunner& runner = manager_->runner();
  camera_ = manager_->find(options.id);
  if (!camera_) {
    absent = true;
    return internal_error(what_ + ": no camera \"" + options.id + "\" (" + manager_->camera_list() + ")");
  }
  auto camera = camera_;
  auto acquired =
      runner.call<int>(what_ + ": Camera::acquire()", kCallDeadline, [camera] { return camera->acquire(); });
  if (!acquired) return acquired.error();
  if (*acquired != 0) {
    return internal_error(what_ + ": cannot acquire the camera: " + Manager::errno_name(-*acquired) +
                          (*acquired == -EBUSY ? " (another program has it?)" : ""));
  }
  acquired_ = true;
  completion_ = std::make_shared<Completion>();
  camera_->requestCompleted.connect(completion_.get(), &Completion::on_request);
  camera_->disconnected.connect(completion_.get(), &Completion::on_disconnect);
  connected_ = true;

  auto generated = runner.call<std::unique_ptr<lc::CameraConfiguration>>(
      what_ + ": Camera::generateConfiguration()", kCallDeadline,
      [camera] { return camera->generateConfiguration({lc::StreamRole::VideoRecording}); });
  if (!generated) return generated.error();
  if (!*generated || (*generated)->empty())
    return internal_error(what_ + ": the camera proposes no video configuration");
  config_ = std::shared_ptr<lc::CameraConfiguration>(std::move(*generated));
  lc::StreamConfiguration& stream = config_->at(0);
  const std::string proposed = stream.toString();
  if (options.format) stream.pixelFormat = format_of(*options.format);
  if (options.size)
    stream.size = lc::Size(static_cast<unsigned>(options.size->width), static_cast<unsigned>(options.size->height));
  stream.bufferCount = 4;
  const std::string asked = stream.toString();
  lc::CameraConfiguration::Status status = config_->validate();
  if (status != lc::CameraConfiguration::Invalid && !options.format && !code_of(stream.pixelFormat)) {
    // The camera's own choice is one the source cannot convert: the first it
    // also offers that the source can.
    for (const Named& named : kFormats) {
      const auto offered = stream.formats().pixelformats();
      if (std::find(offered.begin(), offered.end(), named.format) == offered.end()) continue;
      stream.pixelFormat = named.format;
      status = config_->validate();
      break;
    }
  }
  if (status == lc::CameraConfiguration::Invalid) {
    return bad_input(what_ + ": invalid: the camera cannot do " + asked + " (it proposed " + proposed + ")");
  }
  const auto code = code_of(stream.pixelFormat);
  if (!code) {
    return bad_input(what_ + ": invalid: the camera gives " + stream.pixelFormat.toString() +
                     ", which libcamera: does not take (it takes YUYV, NV12, BGR888, RGB888, MJPEG, R8)");
  }
  code_ = *code;
  adjusted = status == lc::CameraConfiguration::Adjusted;
  negotiation = what_ + " \"" + model_of(*camera_) + "\": " + stream.toString() +
                (adjusted ? " (adjusted: asked " + asked + ")" : " (valid)");

  auto configured = runner.call<int>(what_ + ": Camera::configure()", kCallDeadline,
                                     [camera, config = config_] { return camera->configure(config.get()); });
  if (!configured) return configured.error();
  if (*configured != 0)
    return internal_error(what_ + ": Camera::configure() failed: " + Manager::errno_name(-*configured));
  stream_ = stream.stream();

  allocator_ = std::make_shared<lc::FrameBufferAllocator>(camera_);
  auto allocated = runner.call<int>(what_ + ": FrameBufferAllocator::allocate()", kCallDeadline,
                                    [allocator = allocator_, s = stream_] { return allocator->allocate(s); });
  if (!allocated) return allocated.error();
  if (*allocated < 2) return internal_error(what_ + ": the camera gave " + std::to_string(*allocated) + " buffer(s)");

  const int width = static_cast<int>(stream.size.width);
  const int height = static_cast<int>(stream.size.height);
  for (const auto& buffer : allocator_->buffers(stream_)) {
    const auto& planes = buffer->planes();
    if (planes.empty()) return internal_error(what_ + ": a buffer without planes");
    std::size_t length = 0;
    for (const auto& plane : planes) {
      if (plane.fd.get() != planes[0].fd.get())
        return internal_error(what_ + ": buffers with a plane per descriptor are not supported");
      length = std::max<std::size_t>(length, static_cast<std::size_t>(plane.offset) + plane.length);
    }
    if (planes.size() > 1 &&
        planes[1].offset != planes[0].offset + static_cast<unsigned>(stream.stride) * static_cast<unsigned>(height)) {
      return internal_error(what_ + ": the chroma plane does not follow the luma plane");
    }
    void* address = ::mmap(nullptr, length, PROT_READ, MAP_SHARED, planes[0].fd.get(), 0);
    if (address == MAP_FAILED) return internal_error(what_ + ": cannot map a frame buffer");
    mappings_.push_back(Mapping{address, length, static_cast<const std::uint8_t*>(address) + planes[0].offset});
    std::unique_ptr<lc::Request> request = camera_->createRequest(mappings_.size() - 1);
    if (!request || request->addBuffer(stream_, buffer.get()) != 0)
      return internal_error(what_ + ": cannot make a capture request");
    requests_.push_back(std::move(request));
  }

  const Size2 out = delivered_size(options, open_options, width, height);
  auto converter =
      PixelConverter::create(PixelLayout{code_, width, height, stream.stride}, out.width, out.height, what_);
  if (!converter) return converter.error();
  converter_.emplace(std::move(*converter));

  auto controls = std::make_shared<lc::ControlList>(lc::controls::controls);
  double fps = options.fps.value_or(30.0);
  if (options.fps) {
    if (camera_->controls().count(lc::controls::FrameDurationLimits.id()) > 0) {
      const auto frame_us = static_cast<std::int64_t>(1e6 / *options.fps);
      controls->set(lc::controls::FrameDurationLimits, {frame_us, frame_us});
    } else {
      negotiation += "; the camera does not take a frame rate";
    }
  }
  auto begun = runner.call<int>(what_ + ": Camera::start()", kStartDeadline,
                                [camera, controls] { return camera->start(controls.get()); });
  if (!begun) return begun.error();
  if (*begun != 0) return internal_error(what_ + ": Camera::start() failed: " + Manager::errno_name(-*begun));
  started_ = true;
  for (auto& request : requests_) {
    if (camera_->queueRequest(request.get()) != 0) return internal_error(what_ + ": cannot queue a capture request");
  }
  info_.format = converter_->output();
  info_.fps = fps;
  info_.live = true;
  info_.description = what_ + " \"" + model_of(*camera_) + "\" " + stream.toString();
  return {};
}

ReadStatus LibcameraSource::read(Frame& frame, double& timestamp, double timeout, std::string& why) {
  if (!started_) {
    why = what_ + ": not streaming";
    return ReadStatus::Gone;
  }
  lc::Request* request = nullptr;
  {
    std::unique_lock lock(completion_->mutex);
    completion_->done.wait_for(lock, std::chrono::duration<double>(std::max(0.0, timeout)),
                               [&] { return completion_->disconnected || !completion_->completed.empty(); });
    if (completion_->disconnected) {
      why = what_ + ": the camera was disconnected";
      return ReadStatus::Gone;
    }
    if (completion_->completed.empty()) {
      why = what_ + ": no frame within " + rate_text(timeout) + " s";
      return ReadStatus::Timeout;
    }
    // The newest frame; older ones go straight back to the camera.
    request = completion_->completed.back();
    completion_->completed.pop_back();
    while (!completion_->completed.empty()) {
      lc::Request* old = completion_->completed.front();
      completion_->completed.pop_front();
      lock.unlock();
      if (old->status() != lc::Request::RequestCancelled) requeue(old);
      lock.lock();
    }
  }
  if (request->status() == lc::Request::RequestCancelled) {
    why = what_ + ": a request was cancelled (the camera is stopping)";
    return ReadStatus::Gone;
  }
  lc::FrameBuffer* buffer = request->findBuffer(stream_);
  const lc::FrameMetadata& metadata = buffer->metadata();
  if (metadata.status != lc::FrameMetadata::FrameSuccess || request->cookie() >= mappings_.size()) {
    requeue(request);
    why = what_ + ": a frame came back with an error";
    return ReadStatus::Transient;
  }
  const Mapping& mapping = mappings_[request->cookie()];
  std::size_t bytes =
      mapping.length - static_cast<std::size_t>(mapping.data - static_cast<const std::uint8_t*>(mapping.address));
  if (code_ == PixelCode::Mjpeg && !metadata.planes().empty())
    bytes = std::min<std::size_t>(bytes, metadata.planes()[0].bytesused);
  std::string problem;
  const bool ok = converter_->convert(mapping.data, bytes, frame, problem);
  const std::uint64_t ns = metadata.timestamp;
  requeue(request);
  if (!ok) {
    why = what_ + ": " + problem;
    return ReadStatus::Transient;
  }
  if (!first_ns_) first_ns_ = ns;
  double relative = static_cast<double>(ns - *first_ns_) * 1e-9;
  if (relative <= last_timestamp_) relative = last_timestamp_ + 1e-6;
  last_timestamp_ = relative;
  timestamp = relative;
  return ReadStatus::Frame;
}

void LibcameraSource::shutdown() {
  CallRunner& runner = manager_->runner();
  auto camera = camera_;
  bool ok = !runner.stuck();
  if (started_ && ok) {
    auto stopped = runner.call<int>(what_ + ": Camera::stop()", kCallDeadline, [camera] { return camera->stop(); });
    if (!stopped) {
      spdlog::warn("{}", stopped.error().message);
      ok = false;
    }
  }
  started_ = false;
  if (!ok) {
    // libcamera may still use these: keep them for ever.
    abandon(camera_);
    abandon(allocator_);
    abandon(config_);
    abandon(completion_);
    auto requests = std::make_shared<std::vector<std::unique_ptr<lc::Request>>>(std::move(requests_));
    abandon(requests);
    return;
  }
  if (connected_) {
    camera_->requestCompleted.disconnect(completion_.get());
    camera_->disconnected.disconnect(completion_.get());
  }
  requests_.clear();
  for (const Mapping& mapping : mappings_) ::munmap(mapping.address, mapping.length);
  mappings_.clear();
  if (allocator_ && stream_ != nullptr) {
    auto allocator = allocator_;
    auto* stream = stream_;
    (void)runner.call<int>(what_ + ": FrameBufferAllocator::free()", kCallDeadline,
                           [allocator, stream] { return allocator->free(stream); });
  }
  allocator_.reset();
  if (acquired_ && !runner.stuck()) {
    auto released =
        runner.call<int>(what_ + ": Camera::release()", kCallDeadline, [camera] { return camera->release(); });
    if (!released) spdlog::warn("{}", released.error().message);
  }
  acquired_ = false;
  if (runner.stuck()) {
    abandon(camera_);
    abandon(config_);
  }
  camera_.reset();
}

Result<std::unique_ptr<LiveSource>> open_camera(const LibcameraOptions& options, const std::string& what,
                                                const SourceOpenOptions& open_options, bool& absent,
                                                std::string& negotiation, bool& adjusted) {
  absent = false;
  auto manager = Manager::get();
  if (!manager) return manager.error();
  Clock& clock = open_options.clock != nullptr ? *open_options.clock : real_clock();
  auto source = std::make_unique<LibcameraSource>(std::move(*manager), what, clock);
  auto started = source->start(options, open_options, absent, negotiation, adjusted);
  if (!started) return started.error();
  return std::unique_ptr<LiveSource>(std::move(source));
}

class LibcameraOpener final : public LiveOpener {
 public:
  LibcameraOpener(SourceSpec spec, LibcameraOptions options) : spec_(std::move(spec)), options_(std::move(options)) {}

  Result<std::unique_ptr<LiveSource>> open(const SourceOpenOptions& open_options, bool& absent) override {
    std::string negotiation;
    bool adjusted = false;
    auto source = open_camera(options_, "libcamera:" + options_.id, open_options, absent, negotiation, adjusted);
    if (source && negotiation != last_negotiation_) {
      if (adjusted) {
        spdlog::warn("{}", negotiation);
      } else {
        spdlog::info("{}", negotiation);
      }
      last_negotiation_ = negotiation;
    }
    return source;
  }

  std::optional<bool> present() override {
    if (!manager_) {
      auto manager = Manager::get();
      if (!manager) return std::nullopt;
      manager_ = std::move(*manager);
    }
    return manager_->find(options_.id) != nullptr;
  }

  [[nodiscard]] const std::string& spec() const override { return spec_.text; }

 private:
  SourceSpec spec_;
  LibcameraOptions options_;
  std::shared_ptr<Manager> manager_;
  std::string last_negotiation_;
};

}  // namespace

Result<std::vector<LibcameraCameraInfo>> list_libcamera_cameras() {
  auto manager = Manager::get();
  if (!manager) return manager.error();
  std::vector<LibcameraCameraInfo> list;
  for (const auto& camera : (*manager)->cm().cameras()) {
    LibcameraCameraInfo info;
    info.id = camera->id();
    info.model = model_of(*camera);
    info.location = location_of(*camera);
    auto generated = (*manager)->runner().call<std::unique_ptr<lc::CameraConfiguration>>(
        "libcamera: Camera::generateConfiguration()", kCallDeadline,
        [camera] { return camera->generateConfiguration({lc::StreamRole::VideoRecording}); });
    if (generated && *generated && !(*generated)->empty()) {
      const lc::StreamFormats& formats = (*generated)->at(0).formats();
      for (const lc::PixelFormat& format : formats.pixelformats()) {
        LibcameraStreamFormat entry;
        entry.pixel_format = format.toString();
        entry.supported = code_of(format).has_value();
        const auto sizes = formats.sizes(format);
        if (sizes.empty()) {
          entry.sizes.push_back(formats.range(format).toString());
        } else {
          for (const lc::Size& size : sizes) entry.sizes.push_back(size.toString());
        }
        info.formats.push_back(std::move(entry));
      }
    }
    list.push_back(std::move(info));
  }
  return list;
}

std::string describe_libcamera_cameras(const std::vector<LibcameraCameraInfo>& cameras) {
  std::string text;
  for (const LibcameraCameraInfo& camera : cameras) {
    text += "libcamera:" + camera.id;
    if (!camera.model.empty()) text += "  \"" + camera.model + "\"";
    if (!camera.location.empty()) text += " (" + camera.location + ")";
    text += "\n";
    for (const LibcameraStreamFormat& format : camera.formats) {
      text += "  " + format.pixel_format + (format.supported ? "" : " (not converted)") + ":";
      for (const std::string& size : format.sizes) text += " " + size;
      text += "\n";
    }
  }
  return text;
}

Result<std::unique_ptr<FrameSource>> open_libcamera_source(const SourceSpec& spec, const SourceOpenOptions& options) {
  auto parsed = libcamera_source_options(spec);
  if (!parsed) return parsed.error();
  LibcameraOpener opener(spec, *parsed);
  bool absent = false;
  auto source = opener.open(options, absent);
  if (!source) return source.error();
  return std::unique_ptr<FrameSource>(std::move(*source));
}

Result<std::unique_ptr<LiveOpener>> make_libcamera_opener(const SourceSpec& spec, Clock& /*clock*/) {
  auto parsed = libcamera_source_options(spec);
  if (!parsed) return parsed.error();
  return std::unique_ptr<LiveOpener>(std::make_unique<LibcameraOpener>(spec, std::move(*parsed)));
}

}  // namespace stfx::capture
