// The OpenCV tracker on real footage (people walking one by one through a
// white room, tests/data/media): positions against hand-measured ones, nobody
// in the empty room, stable ids, config checks, and its cost per frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/format.h"
#include "presence/tracker.h"
#include "test_support.h"

namespace stfx {
namespace {

constexpr const char* kClip = "tests/data/media/one-by-one-person-detection.mp4";

struct Measured {
  int frame = 0;
  double x = 0.0;
  double y = 0.0;
};

// tests/data/tracker_positions.txt: "frame x y" per line, # comments.
std::vector<Measured> measured_positions() {
  std::ifstream in(test::source_path("tests/data/tracker_positions.txt"));
  std::vector<Measured> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Measured m;
    if (fields >> m.frame >> m.x >> m.y) out.push_back(m);
  }
  return out;
}

// Runs the tracker over frames [0, frames) of the clip; one snapshot per frame.
std::vector<PresenceSnapshot> track_clip(const TrackerConfig& config, int frames) {
  auto reader = open_reader(test::source_path(kClip), InputOptions{});
  EXPECT_TRUE(reader.has_value()) << reader.error().message;
  if (!reader) return {};
  EXPECT_EQ((*reader)->info().format.model, ColourModel::Rgb);
  auto tracker = make_tracker_presence(config);
  EXPECT_TRUE(tracker.has_value()) << tracker.error().message;
  if (!tracker) return {};
  Frame frame;
  frame.allocate((*reader)->info().format);
  std::vector<PresenceSnapshot> out;
  const double fps = (*reader)->info().fps;
  for (int n = 0; n < frames; ++n) {
    auto more = (*reader)->read(frame);
    EXPECT_TRUE(more.has_value()) << more.error().message;
    if (!more || !*more) break;
    const double t = n / fps;
    (*tracker)->on_frame(frame, t);
    PresenceSnapshot snapshot;
    (*tracker)->current(t, snapshot);
    out.push_back(snapshot);
  }
  return out;
}

std::string describe(const PresenceSnapshot& s) {
  std::string text;
  for (std::size_t i = 0; i < s.count; ++i) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, " [id %d %.3f,%.3f w %.2f]", s.visitors[i].id,
                  static_cast<double>(s.visitors[i].x), static_cast<double>(s.visitors[i].y),
                  static_cast<double>(s.visitors[i].weight));
    text += buffer;
  }
  return text.empty() ? " nobody" : text;
}

// The visitor nearest to (x, y); nullptr when nobody is there.
const Visitor* nearest(const PresenceSnapshot& s, double x, double y) {
  const Visitor* best = nullptr;
  double best_d2 = 0.0;
  for (std::size_t i = 0; i < s.count; ++i) {
    const double dx = s.visitors[i].x - x;
    const double dy = s.visitors[i].y - y;
    if (best == nullptr || dx * dx + dy * dy < best_d2) {
      best = &s.visitors[i];
      best_d2 = dx * dx + dy * dy;
    }
  }
  return best;
}

// The clip up to frame 260: the empty room (0..56), the first visitor walking
// in, standing, leaving (57..204), the empty room again, the second visitor
// walking in (225..).
constexpr int kFrames = 260;
constexpr double kTolerance = 0.08;  // of the frame, per axis

TEST(PresenceTracker, FollowsTheWalkingVisitorOnRealFootage) {
  const auto measured = measured_positions();
  ASSERT_GE(measured.size(), 5u) << "tests/data/tracker_positions.txt";
  const auto snapshots = track_clip(TrackerConfig{}, kFrames);
  ASSERT_EQ(snapshots.size(), static_cast<std::size_t>(kFrames));
  std::map<int, std::int32_t> id_at;
  for (const Measured& m : measured) {
    ASSERT_LT(m.frame, kFrames);
    const PresenceSnapshot& s = snapshots[static_cast<std::size_t>(m.frame)];
    const Visitor* v = nearest(s, m.x, m.y);
    ASSERT_NE(v, nullptr) << "frame " << m.frame << ": nobody reported";
    EXPECT_NEAR(v->x, m.x, kTolerance) << "frame " << m.frame << ":" << describe(s);
    EXPECT_NEAR(v->y, m.y, kTolerance) << "frame " << m.frame << ":" << describe(s);
    EXPECT_GT(v->weight, 0.5f) << "frame " << m.frame << ": a whole person is a big blob";
    id_at[m.frame] = v->id;
  }
  // One visitor keeps one id while walking; the next one gets another.
  EXPECT_EQ(id_at[236], id_at[240]);
  EXPECT_EQ(id_at[240], id_at[244]);
  EXPECT_NE(id_at[188], id_at[236]);
}

TEST(PresenceTracker, ReportsNobodyInTheEmptyRoom) {
  const auto snapshots = track_clip(TrackerConfig{}, 225);
  ASSERT_EQ(snapshots.size(), 225u);
  // Frame 0 trains the model; 206..222 follow the first visitor's exit.
  for (int n = 0; n <= 56; ++n) {
    EXPECT_EQ(snapshots[static_cast<std::size_t>(n)].count, 0u)
        << "frame " << n << ":" << describe(snapshots[static_cast<std::size_t>(n)]);
  }
  for (int n = 206; n <= 222; ++n) {
    EXPECT_EQ(snapshots[static_cast<std::size_t>(n)].count, 0u)
        << "frame " << n << ":" << describe(snapshots[static_cast<std::size_t>(n)]);
  }
}

TEST(PresenceTracker, RejectsBadConfig) {
  const auto rejected = [](auto change, const std::string& key) {
    TrackerConfig config;
    change(config);
    auto tracker = make_tracker_presence(config);
    ASSERT_FALSE(tracker.has_value()) << key;
    EXPECT_EQ(tracker.error().kind, ErrorKind::BadInput);
    EXPECT_NE(tracker.error().message.find("presence.tracker." + key), std::string::npos) << tracker.error().message;
  };
  rejected([](TrackerConfig& c) { c.scale = 0.0; }, "scale");
  rejected([](TrackerConfig& c) { c.scale = 1.5; }, "scale");
  rejected([](TrackerConfig& c) { c.history = 0; }, "history");
  rejected([](TrackerConfig& c) { c.threshold = 0.5; }, "threshold");
  rejected([](TrackerConfig& c) { c.min_area = -0.1; }, "min_area");
  rejected([](TrackerConfig& c) { c.max_visitors = 17; }, "max_visitors");
  rejected([](TrackerConfig& c) { c.smoothing = 1.0; }, "smoothing");
  rejected([](TrackerConfig& c) { c.smoothing = std::nan(""); }, "smoothing");
  EXPECT_TRUE(make_tracker_presence(TrackerConfig{}).has_value());
}

// A dark square over a checkered floor, drawn into `frame` (RGB).
void draw_square(const Frame& background, Frame& frame, int cx, int cy, int size) {
  frame.planes[0].pixels = background.planes[0].pixels;  // same size: no allocation
  for (int y = std::max(0, cy - size / 2); y < std::min(frame.format.height, cy + size / 2); ++y) {
    std::uint8_t* row = frame.planes[0].row(y);
    for (int x = std::max(0, cx - size / 2); x < std::min(frame.format.width, cx + size / 2); ++x) {
      row[3 * x] = row[3 * x + 1] = row[3 * x + 2] = 20;
    }
  }
}

TEST(PresenceTracker, FollowsASyntheticVisitorAt720p) {
  auto tracker = make_tracker_presence(TrackerConfig{});  // scale 0.25
  ASSERT_TRUE(tracker.has_value());
  constexpr int kWidth = 1280;
  constexpr int kHeight = 720;
  Frame room;
  room.allocate(FrameFormat{kWidth, kHeight, ColourModel::Rgb});
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const auto grey = static_cast<std::uint8_t>(150 + ((x / 16 + y / 16) % 2) * 40);
      room.planes[0].row(y)[3 * x] = room.planes[0].row(y)[3 * x + 1] = room.planes[0].row(y)[3 * x + 2] = grey;
    }
  }
  for (int k = 0; k < 30; ++k) (*tracker)->on_frame(room, k / 30.0);  // learn the room
  // Three crossings of the frame on separate rows, 20 pixels a frame: a dark
  // square that stays on the same pixels for long (or passes them again and
  // again) becomes part of MOG2's background, as a still visitor does.
  constexpr int kPerCrossing = 55;
  Frame frame = room;
  std::vector<double> ms;
  PresenceSnapshot s;
  for (int k = 0; k < 3 * kPerCrossing; ++k) {
    const int cx = 60 + 20 * (k % kPerCrossing);
    const int cy = 200 + 160 * (k / kPerCrossing);
    draw_square(room, frame, cx, cy, 160);
    const auto start = std::chrono::steady_clock::now();
    (*tracker)->on_frame(frame, 1.0 + k / 30.0);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    (*tracker)->current(1.0 + k / 30.0, s);
    if (k % kPerCrossing >= 5) {
      ASSERT_EQ(s.count, 1u) << "frame " << k << ":" << describe(s);
      // Smoothing 0.5 lags one step (20 pixels) behind.
      EXPECT_NEAR(s.visitors[0].x, (cx - 20 + 0.5) / kWidth, 0.01) << "frame " << k;
      EXPECT_NEAR(s.visitors[0].y, (cy + 0.5) / kHeight, 0.01) << "frame " << k;
      EXPECT_EQ(s.visitors[0].id, 1 + k / kPerCrossing) << "frame " << k;
      // The blob's box: the square's 160 x 160 within 20 pixels (12 %; in
      // the first crossing's first frames the young background model cuts
      // the box to 142), once it has been wholly in the frame for a few
      // frames (the box is smoothed as the position is).
      if (cx >= 80 + 3 * 20 && cx + 80 <= kWidth) {
        EXPECT_NEAR(s.visitors[0].width * kWidth, 160.0, 20.0) << "frame " << k;
        EXPECT_NEAR(s.visitors[0].height * kHeight, 160.0, 20.0) << "frame " << k;
      }
    }
  }
  std::sort(ms.begin(), ms.end());
  std::printf("tracker cost per 1280x720 frame (scale 0.25): median %.2f ms, 90th percentile %.2f ms\n",
              ms[ms.size() / 2], ms[ms.size() * 9 / 10]);
  // The cost is measured in bench/live_bench (BM_Tracker), never asserted here.
}

}  // namespace
}  // namespace stfx
