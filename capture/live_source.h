// Live sources (cameras, and the fault wrapper that rehearses their failures):
// a FrameSource whose reads have a deadline and whose failures say what kind
// they are, so the supervisor (supervisor.h) can tell a stall from a device
// that is gone.
//
// Ownership: as for every FrameSource; the DMABUF descriptors a DmabufSource
// hands out stay the source's (the caller dup()s one it wants to keep).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "live/clock.h"
#include "live/frame_source.h"
#include "source_spec.h"

namespace stfx::capture {

enum class ReadStatus {
  Frame,      // `frame` and `timestamp` were filled
  Timeout,    // no frame within the deadline (a stalled camera)
  Transient,  // a failed frame (EIO, a corrupt buffer, a bad JPEG): the next may work
  Gone,       // the device went away (ENODEV) or stopped for good: close and reopen
};

const char* to_string(ReadStatus status);

// The steady clock live sources use when SourceOpenOptions gives none.
Clock& real_clock();

// The deadline of FrameSource::next() on a live source: no frame within a
// second is a stall.
inline constexpr double kLiveReadTimeout = 1.0;

class LiveSource : public FrameSource {
 public:
  // Waits at most `timeout` seconds (0: only what is ready now) for the next
  // frame. On anything but Frame, `why` says what happened in one line;
  // `frame` may then hold a frame that was dropped (the fault wrapper) or a
  // partly decoded one (a broken JPEG), never a wrong size.
  virtual ReadStatus read(Frame& frame, double& timestamp, double timeout, std::string& why) = 0;

  // read() with kLiveReadTimeout; transient failures are retried within that
  // second; a stall or a vanished device is an Internal error.
  Result<bool> next(Frame& frame, double& timestamp) final;

 protected:
  // For next()'s retry loop: seconds on the source's time base.
  [[nodiscard]] virtual double now() const = 0;
};

// How the supervisor (re)opens a live source: the spec, parsed once, and a
// cheap presence check it makes while the device is away.
class LiveOpener {
 public:
  virtual ~LiveOpener() = default;
  // Opens the source; on failure `absent` says whether the device is simply
  // not there (unplugged, not yet plugged in: worth waiting for) rather than
  // unusable as asked (a format it does not offer, no permission).
  // `options.size`: frames of that size (the supervisor's, fixed at start).
  virtual Result<std::unique_ptr<LiveSource>> open(const SourceOpenOptions& options, bool& absent) = 0;
  // Whether the device is there now, without opening it; nullopt when that
  // cannot be told.
  virtual std::optional<bool> present() = 0;
  [[nodiscard]] virtual const std::string& spec() const = 0;
};

// The opener of a live spec (v4l2:, libcamera:, faulty:), on `clock` (which
// must outlive it); an error for any other scheme.
Result<std::unique_ptr<LiveOpener>> make_live_opener(const SourceSpec& spec, Clock& clock);

// The camera's buffers as DMABUF: DmabufSource (live/frame_source.h).
using stfx::DmabufFrame;
using stfx::DmabufPlane;
using stfx::DmabufSource;

}  // namespace stfx::capture
