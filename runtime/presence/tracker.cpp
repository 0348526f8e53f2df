#include "presence/tracker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

namespace stfx {
namespace {

constexpr std::size_t kCapacity = PresenceSnapshot::kMaxVisitors;
// A blob covering this fraction of the frame pushes with full weight; a
// person at gallery distance covers a few percent of a wide shot.
constexpr double kFullWeightArea = 0.04;
// A blob further than this (normalised) from every previous visitor is a new
// visitor: at 10..30 fps nobody crosses a fifth of the frame between frames.
constexpr double kMaxJump = 0.2;
// A visitor whose blob is missing for up to this many frames keeps its id when
// it reappears nearby (a person standing still fades into the background
// model for a moment, a blob splits for one frame); it is not reported meanwhile.
constexpr int kMaxMissed = 5;
// How fast the exposure reference follows the background, per frame.
constexpr double kReferenceRate = 0.05;
constexpr int kDiffBins = 511;  // -255..255

struct Track {
  double x = 0.0;
  double y = 0.0;
  float weight = 0.0f;
  std::int32_t id = 0;
  int missed = 0;      // frames since the blob was last seen
  double width = 0.0;  // the blob's box, fractions of the frame's width and height
  double height = 0.0;
};

struct Blob {
  double x = 0.0;
  double y = 0.0;
  double area = 0.0;   // fraction of the frame
  double width = 0.0;  // its box, fractions of the frame's width and height
  double height = 0.0;
};

Result<void> check_range(const char* key, double value, double low, double high) {
  if (!(value >= low && value <= high)) {
    return bad_input("presence.tracker." + std::string(key) + ": " + std::to_string(value) +
                     " is out of range (expected " + std::to_string(low) + ".." + std::to_string(high) + ")");
  }
  return {};
}

int cv_type_for(const Frame& frame) {
  const int channels = frame.format.model == ColourModel::Yuv420 ? 1 : frame.planes[0].layout.channels;
  return CV_8UC(channels);
}

class TrackerPresence final : public PresenceProvider {
 public:
  explicit TrackerPresence(const TrackerConfig& config) : config_(config) {
    // Kernels scale with the working size only through config.scale; 3x3
    // opening removes speckle, 7x7 closing joins a body's parts (dark trousers
    // against a dark floor split a person in two otherwise).
    open_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
    close_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7));
  }

  void on_frame(const Frame& frame, double /*seconds*/) override {
    const Image& plane = frame.planes[0];
    if (plane.layout.width <= 0 || plane.layout.height <= 0 || plane.layout.sample_bytes != 1 ||
        plane.pixels.size() < plane.layout.bytes()) {
      latest_.clear();
      return;
    }
    const int type = cv_type_for(frame);
    if (plane.layout.width != input_width_ || plane.layout.height != input_height_ || type != input_type_) {
      restart(plane.layout.width, plane.layout.height, type);
    }
    // A header on the frame's own bytes: nothing is copied. OpenCV's API is
    // not const-correct; the frame is only read.
    const cv::Mat input(
        plane.layout.height, plane.layout.width, type,
        const_cast<std::uint8_t*>(plane.pixels.data()),  // NOLINT(cppcoreguidelines-pro-type-const-cast)
        plane.layout.row_bytes());
    cv::resize(input, small_, small_.size(), 0.0, 0.0, cv::INTER_AREA);
    const cv::Mat* model_input = &small_;
    // Alpha carries no motion; MOG2 would model it as one more colour.
    if (type == CV_8UC4) {
      cv::cvtColor(small_, small_model_, cv::COLOR_RGBA2RGB);
      model_input = &small_model_;
    } else if (type == CV_8UC2) {
      cv::extractChannel(small_, small_model_, 0);
      model_input = &small_model_;
    }
    compensate_exposure(*model_input);
    subtractor_->apply(compensated_, foreground_);
    // The reference learns only where nothing moves, so visitors do not
    // count as a change of exposure.
    cv::bitwise_not(foreground_, still_);
    cv::accumulateWeighted(compensated_, reference_, kReferenceRate, still_);
    cv::morphologyEx(foreground_, cleaned_, cv::MORPH_OPEN, open_kernel_);
    cv::morphologyEx(cleaned_, foreground_, cv::MORPH_CLOSE, close_kernel_);
    const int labels = cv::connectedComponentsWithStats(foreground_, labels_, stats_, centroids_, 8, CV_32S);
    if (++frames_seen_ == 1) {
      // MOG2 has no model before its first frame and calls everything
      // foreground; nobody can be told from the room yet.
      latest_.clear();
      return;
    }
    collect_blobs(labels);
    associate();
    report();
  }

  void current(double /*seconds*/, PresenceSnapshot& out) override { out = latest_; }

 private:
  // Cameras adjust exposure when a dark or bright visitor enters: the whole
  // room shifts by ten or twenty levels, and MOG2 would report the room as
  // one big visitor. The shift is measured per channel as the median
  // difference to a reference of the still background (a visitor covers far
  // less than half the frame, so the median ignores them) and removed before
  // MOG2 sees the frame.
  void compensate_exposure(const cv::Mat& input) {
    const int channels = input.channels();
    if (frames_seen_ == 0) input.convertTo(reference_, reference_.type());
    for (auto& bins : histogram_) bins.fill(0);
    for (int y = 0; y < input.rows; ++y) {
      const std::uint8_t* in = input.ptr<std::uint8_t>(y);
      const float* ref = reference_.ptr<float>(y);
      for (int x = 0; x < input.cols; ++x) {
        for (int c = 0; c < channels; ++c, ++in, ++ref) {
          const int bin = static_cast<int>(*in) - static_cast<int>(std::lround(*ref)) + 255;
          ++histogram_[static_cast<std::size_t>(c)][static_cast<std::size_t>(bin)];
        }
      }
    }
    const int half = input.rows * input.cols / 2;
    std::array<int, 3> offset{};
    for (int c = 0; c < channels; ++c) {
      const auto& bins = histogram_[static_cast<std::size_t>(c)];
      int seen = 0;
      int bin = 0;
      while (bin < kDiffBins - 1 && (seen += bins[static_cast<std::size_t>(bin)]) <= half) ++bin;
      offset[static_cast<std::size_t>(c)] = bin - 255;
    }
    for (int y = 0; y < input.rows; ++y) {
      const std::uint8_t* in = input.ptr<std::uint8_t>(y);
      std::uint8_t* out = compensated_.ptr<std::uint8_t>(y);
      for (int x = 0; x < input.cols; ++x) {
        for (int c = 0; c < channels; ++c, ++in, ++out) {
          *out = cv::saturate_cast<std::uint8_t>(static_cast<int>(*in) - offset[static_cast<std::size_t>(c)]);
        }
      }
    }
  }

  void restart(int width, int height, int type) {
    input_width_ = width;
    input_height_ = height;
    input_type_ = type;
    const int small_width = std::max(1, static_cast<int>(std::lround(width * config_.scale)));
    const int small_height = std::max(1, static_cast<int>(std::lround(height * config_.scale)));
    small_.create(small_height, small_width, type);
    const int model_channels = type == CV_8UC1 || type == CV_8UC2 ? 1 : 3;
    if (type == CV_8UC2 || type == CV_8UC4) small_model_.create(small_height, small_width, CV_8UC(model_channels));
    compensated_.create(small_height, small_width, CV_8UC(model_channels));
    reference_.create(small_height, small_width, CV_32FC(model_channels));
    foreground_.create(small_height, small_width, CV_8UC1);
    still_.create(small_height, small_width, CV_8UC1);
    cleaned_.create(small_height, small_width, CV_8UC1);
    labels_.create(small_height, small_width, CV_32S);
    subtractor_ = cv::createBackgroundSubtractorMOG2(config_.history, config_.threshold, /*detectShadows=*/false);
    track_count_ = 0;
    frames_seen_ = 0;
    latest_.clear();
  }

  // The largest max_visitors components of at least min_area, largest first.
  void collect_blobs(int labels) {
    blob_count_ = 0;
    const double frame_area = static_cast<double>(small_.rows) * static_cast<double>(small_.cols);
    const auto limit = static_cast<std::size_t>(config_.max_visitors);
    for (int label = 1; label < labels; ++label) {  // 0 is the background
      const double area = stats_.at<int>(label, cv::CC_STAT_AREA) / frame_area;
      if (area < config_.min_area || area <= 0.0) continue;
      if (blob_count_ == limit && area <= blobs_[blob_count_ - 1].area) continue;
      // Insertion into the sorted top list; it holds at most 16 entries.
      std::size_t at = std::min(blob_count_, limit - 1);
      if (blob_count_ < limit) ++blob_count_;
      while (at > 0 && blobs_[at - 1].area < area) {
        blobs_[at] = blobs_[at - 1];
        --at;
      }
      // Centroids are in pixel indices; +0.5 puts them on pixel centres so
      // that the normalised frame spans exactly [0, 1].
      blobs_[at] = Blob{(centroids_.at<double>(label, 0) + 0.5) / small_.cols,
                        (centroids_.at<double>(label, 1) + 0.5) / small_.rows, area,
                        static_cast<double>(stats_.at<int>(label, cv::CC_STAT_WIDTH)) / small_.cols,
                        static_cast<double>(stats_.at<int>(label, cv::CC_STAT_HEIGHT)) / small_.rows};
    }
  }

  // Greedy nearest-neighbour matching of this frame's blobs to the known
  // tracks: the closest pair first, each used once. Enough for a handful of
  // visitors; a Hungarian solver buys nothing at this size.
  void associate() {
    std::array<bool, kCapacity> blob_used{};
    std::array<bool, kCapacity> track_used{};
    for (;;) {
      double best = kMaxJump * kMaxJump;
      std::size_t best_blob = kCapacity;
      std::size_t best_track = kCapacity;
      for (std::size_t b = 0; b < blob_count_; ++b) {
        if (blob_used[b]) continue;
        for (std::size_t t = 0; t < track_count_; ++t) {
          if (track_used[t]) continue;
          const double dx = blobs_[b].x - tracks_[t].x;
          const double dy = blobs_[b].y - tracks_[t].y;
          const double d2 = dx * dx + dy * dy;
          if (d2 < best) {
            best = d2;
            best_blob = b;
            best_track = t;
          }
        }
      }
      if (best_blob == kCapacity) break;
      blob_used[best_blob] = true;
      track_used[best_track] = true;
      Track& track = tracks_[best_track];
      const double keep = config_.smoothing;
      track.x = keep * track.x + (1.0 - keep) * blobs_[best_blob].x;
      track.y = keep * track.y + (1.0 - keep) * blobs_[best_blob].y;
      track.weight = weight_of(blobs_[best_blob].area);
      track.width = keep * track.width + (1.0 - keep) * blobs_[best_blob].width;
      track.height = keep * track.height + (1.0 - keep) * blobs_[best_blob].height;
      track.missed = 0;
    }
    // Tracks not seen age out; the survivors are compacted in place.
    std::size_t kept = 0;
    for (std::size_t t = 0; t < track_count_; ++t) {
      if (!track_used[t] && ++tracks_[t].missed > kMaxMissed) continue;
      tracks_[kept++] = tracks_[t];
    }
    track_count_ = kept;
    // New visitors: new ids, unsmoothed start.
    for (std::size_t b = 0; b < blob_count_; ++b) {
      if (blob_used[b]) continue;
      if (track_count_ == kCapacity) drop_most_missed();
      if (track_count_ == kCapacity) break;
      tracks_[track_count_++] =
          Track{blobs_[b].x, blobs_[b].y, weight_of(blobs_[b].area), next_id(), 0, blobs_[b].width, blobs_[b].height};
    }
  }

  void drop_most_missed() {
    std::size_t worst = kCapacity;
    for (std::size_t t = 0; t < track_count_; ++t) {
      if (tracks_[t].missed > 0 && (worst == kCapacity || tracks_[t].missed > tracks_[worst].missed)) worst = t;
    }
    if (worst == kCapacity) return;
    tracks_[worst] = tracks_[track_count_ - 1];
    --track_count_;
  }

  std::int32_t next_id() {
    // Ids stay positive; after 2^31 visitors they start again at 1.
    if (next_id_ == std::numeric_limits<std::int32_t>::max()) next_id_ = 1;
    return next_id_++;
  }

  static float weight_of(double area) { return static_cast<float>(std::clamp(area / kFullWeightArea, 0.0, 1.0)); }

  void report() {
    latest_.clear();
    for (std::size_t t = 0; t < track_count_; ++t) {
      const Track& track = tracks_[t];
      if (track.missed > 0) continue;
      latest_.add(Visitor{static_cast<float>(std::clamp(track.x, 0.0, 1.0)),
                          static_cast<float>(std::clamp(track.y, 0.0, 1.0)), track.weight, track.id,
                          static_cast<float>(std::clamp(track.width, 0.0, 1.0)),
                          static_cast<float>(std::clamp(track.height, 0.0, 1.0))});
    }
  }

  TrackerConfig config_;
  int input_width_ = 0;
  int input_height_ = 0;
  int input_type_ = -1;
  cv::Ptr<cv::BackgroundSubtractorMOG2> subtractor_;
  cv::Mat small_;
  cv::Mat small_model_;  // alpha dropped
  cv::Mat compensated_;
  cv::Mat reference_;  // the still background, float for slow averaging
  std::array<std::array<int, kDiffBins>, 3> histogram_{};
  cv::Mat foreground_;
  cv::Mat still_;
  cv::Mat cleaned_;
  cv::Mat labels_;
  cv::Mat stats_;
  cv::Mat centroids_;
  cv::Mat open_kernel_;
  cv::Mat close_kernel_;
  std::array<Blob, kCapacity> blobs_{};
  std::size_t blob_count_ = 0;
  std::array<Track, kCapacity> tracks_{};
  std::size_t track_count_ = 0;
  std::int32_t next_id_ = 1;
  long frames_seen_ = 0;  // since the last restart
  PresenceSnapshot latest_;
};

}  // namespace

Result<std::unique_ptr<PresenceProvider>> make_tracker_presence(const TrackerConfig& config) {
  STFX_TRY(check_range("scale", config.scale, 0.05, 1.0));
  STFX_TRY(check_range("history", config.history, 1, 10000));
  STFX_TRY(check_range("threshold", config.threshold, 1.0, 1000.0));
  STFX_TRY(check_range("min_area", config.min_area, 0.0, 1.0));
  STFX_TRY(check_range("max_visitors", config.max_visitors, 1, static_cast<double>(kCapacity)));
  STFX_TRY(check_range("smoothing", config.smoothing, 0.0, 0.99));
  return std::unique_ptr<PresenceProvider>(std::make_unique<TrackerPresence>(config));
}

}  // namespace stfx
