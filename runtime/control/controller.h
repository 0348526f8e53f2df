// The controller's timeline: which scene plays at a given time, how far into
// it, and the crossfade into the next one; and whether the piece is open
// (opening hours). Pure arithmetic on the config, no effects, no clocks: the
// caller passes the run time and the local time of day.
//
// Playlist: scenes in order (or a seeded shuffle per cycle), each for its
// duration; during the last `transition` seconds of a scene the next one fades
// in, already running (its scene time starts when its fade-in starts). With
// loop = false the last scene stays. A playlist of one scene never restarts.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "control/config.h"
#include "core/result.h"

namespace stfx {

struct LocalTime {
  int weekday = 0;       // 0 = Monday .. 6 = Sunday
  double seconds = 0.0;  // since local midnight
};

struct TimelinePoint {
  int scene = 0;              // index into Config::scenes
  double scene_time = 0.0;    // seconds since that scene started (its fade-in included)
  std::int64_t instance = 0;  // changes whenever the scene (re)starts
  int next = -1;              // the scene fading in, or -1
  double next_time = 0.0;
  std::int64_t next_instance = 0;
  double weight = 0.0;  // of `next`, 0..1
  // The scene that comes after `scene` (-1: none, a single scene or the end of
  // a playlist that does not loop) and the seconds until it starts fading in
  // (0 while it does), for the status page.
  int upcoming = -1;
  double upcoming_in = 0.0;
};

// "HH:MM-HH:MM" (or H:MM) in minutes since midnight: the start 00:00..23:59,
// the end 00:00..24:00, not equal to the start; an end before the start wraps
// past midnight. The config parser and Schedule share this one reading.
bool parse_opening_hours(const std::string& text, int& start_minutes, int& end_minutes);

class Schedule {
 public:
  static Result<Schedule> create(const ScheduleConfig& config);
  [[nodiscard]] bool is_open(const LocalTime& when) const;

 private:
  struct Range {
    int start = 0;  // minutes since midnight
    int end = 0;    // may be <= start: the range wraps past midnight
  };
  std::vector<Range> ranges_;
  bool days_[7] = {true, true, true, true, true, true, true};
};

class Timeline {
 public:
  static Result<Timeline> create(const Config& config);
  // Not const: a shuffled playlist draws the order of a new cycle in place.
  TimelinePoint at(double seconds);

 private:
  void order_for_cycle(std::int64_t cycle);
  void draw(std::int64_t cycle, std::vector<int>& order) const;

  std::vector<double> durations_;
  std::vector<double> transitions_;
  std::vector<int> previous_order_;  // the orders of cycles cycle_ - 1, cycle_, cycle_ + 1
  std::vector<int> order_;
  std::vector<int> next_order_;
  mutable std::vector<int> scratch_;
  std::int64_t cycle_ = -1;
  double cycle_length_ = 0.0;
  bool loop_ = true;
  bool shuffle_ = false;
  std::uint32_t seed_ = 1;
};

}  // namespace stfx
