#include "control/controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace stfx {
namespace {

const char* const kDays[7] = {"mon", "tue", "wed", "thu", "fri", "sat", "sun"};

// "H:MM" or "HH:MM" in minutes since midnight, -1 when malformed; 24:00
// only as an end.
int parse_clock_time(const std::string& text, std::size_t begin, std::size_t end, bool is_end) {
  const std::size_t colon = text.find(':', begin);
  if (colon == std::string::npos || colon >= end) return -1;
  const std::size_t hour_digits = colon - begin;
  if (hour_digits < 1 || hour_digits > 2 || end - colon != 3) return -1;
  int value[2] = {0, 0};
  for (std::size_t k = begin; k < end; ++k) {
    if (k == colon) continue;
    if (text[k] < '0' || text[k] > '9') return -1;
    int& v = k < colon ? value[0] : value[1];
    v = v * 10 + (text[k] - '0');
  }
  if (value[1] > 59) return -1;
  if (value[0] > 24 || (value[0] == 24 && (value[1] != 0 || !is_end))) return -1;
  return value[0] * 60 + value[1];
}

// A small deterministic generator (the same order on every platform, unlike
// std::shuffle's unspecified algorithm).
std::uint32_t next_random(std::uint64_t& state) {
  state = state * 6364136223846793005ULL + 1442695040888963407ULL;
  return static_cast<std::uint32_t>(state >> 33);
}

}  // namespace

bool parse_opening_hours(const std::string& text, int& start_minutes, int& end_minutes) {
  const std::size_t dash = text.find('-');
  if (dash == std::string::npos) return false;
  start_minutes = parse_clock_time(text, 0, dash, false);
  end_minutes = parse_clock_time(text, dash + 1, text.size(), true);
  return start_minutes >= 0 && end_minutes >= 0 && start_minutes != end_minutes;
}

Result<Schedule> Schedule::create(const ScheduleConfig& config) {
  Schedule schedule;
  for (const std::string& text : config.open) {
    Range range;
    if (!parse_opening_hours(text, range.start, range.end)) {
      return bad_input("schedule.open: \"" + text + "\" is not HH:MM-HH:MM");
    }
    schedule.ranges_.push_back(range);
  }
  if (!config.days.empty()) {
    for (bool& day : schedule.days_) day = false;
    for (const std::string& day : config.days) {
      bool known = false;
      for (int d = 0; d < 7; ++d) {
        if (day == kDays[d]) {
          schedule.days_[d] = true;
          known = true;
        }
      }
      if (!known) return bad_input("schedule.days: \"" + day + "\" is not one of mon..sun");
    }
  }
  return schedule;
}

bool Schedule::is_open(const LocalTime& when) const {
  const double minute = when.seconds / 60.0;
  const int today = ((when.weekday % 7) + 7) % 7;
  const int yesterday = (today + 6) % 7;
  if (ranges_.empty()) return days_[today];
  for (const Range& r : ranges_) {
    if (r.start < r.end) {
      if (days_[today] && minute >= r.start && minute < r.end) return true;
    } else {  // wraps past midnight: the evening part belongs to today, the morning part to yesterday's opening
      if (days_[today] && minute >= r.start) return true;
      if (days_[yesterday] && minute < r.end) return true;
    }
  }
  return false;
}

Result<Timeline> Timeline::create(const Config& config) {
  if (config.scenes.empty()) return internal_error("timeline: no scenes");
  Timeline t;
  for (const SceneConfig& scene : config.scenes) {
    if (!(scene.duration > 0.0)) return bad_input("scene " + scene.name + ": duration must be > 0");
    t.durations_.push_back(scene.duration);
    t.transitions_.push_back(std::clamp(scene.transition, 0.0, scene.duration));
  }
  t.cycle_length_ = std::accumulate(t.durations_.begin(), t.durations_.end(), 0.0);
  t.loop_ = config.playlist.loop;
  t.shuffle_ = config.playlist.order == PlaylistOrder::Shuffle;
  t.seed_ = config.playlist.seed;
  for (std::vector<int>* order : {&t.previous_order_, &t.order_, &t.next_order_, &t.scratch_}) {
    order->resize(config.scenes.size());
  }
  return t;
}

// Fisher-Yates with a generator seeded by (seed, cycle), so a cycle's order
// depends on its number only. With three or more scenes, a cycle never starts
// with the scene the previous one ended on (no fade into itself); the swap
// of the first two never changes the last.
void Timeline::draw(std::int64_t cycle, std::vector<int>& order) const {
  std::iota(order.begin(), order.end(), 0);
  if (!shuffle_ || order.size() < 3 || cycle < 0) return;
  auto shuffled = [&](std::int64_t c, std::vector<int>& out) {
    std::iota(out.begin(), out.end(), 0);
    std::uint64_t state =
        (static_cast<std::uint64_t>(seed_) << 32) ^ (static_cast<std::uint64_t>(c) * 0x9E3779B97F4A7C15ULL);
    for (std::size_t i = out.size() - 1; i > 0; --i) {
      const std::size_t j = next_random(state) % (i + 1);
      std::swap(out[i], out[j]);
    }
  };
  shuffled(cycle, order);
  if (cycle == 0) return;
  shuffled(cycle - 1, scratch_);
  if (order.front() == scratch_.back()) std::swap(order[0], order[1]);
}

void Timeline::order_for_cycle(std::int64_t cycle) {
  if (cycle == cycle_) return;
  cycle_ = cycle;
  draw(cycle - 1, previous_order_);
  draw(cycle, order_);
  draw(cycle + 1, next_order_);
}

TimelinePoint Timeline::at(double seconds) {
  TimelinePoint p;
  const auto n = static_cast<int>(durations_.size());
  const double t = std::max(0.0, seconds);
  if (n == 1) {  // one scene: runs on, never restarts
    p.scene = 0;
    p.scene_time = t;
    return p;
  }
  std::int64_t cycle = static_cast<std::int64_t>(std::floor(t / cycle_length_));
  double local = t - static_cast<double>(cycle) * cycle_length_;
  if (!loop_ && cycle >= 1) {
    cycle = 0;
    local = cycle_length_ + (t - cycle_length_);  // past the end: the last scene holds
  }
  order_for_cycle(cycle);
  int position = 0;
  double begin = 0.0;
  while (position + 1 < n &&
         local >= begin + durations_[static_cast<std::size_t>(order_[static_cast<std::size_t>(position)])]) {
    begin += durations_[static_cast<std::size_t>(order_[static_cast<std::size_t>(position)])];
    ++position;
  }
  const int scene = order_[static_cast<std::size_t>(position)];
  // It started fading in during the previous scene's transition.
  double lead = 0.0;
  if (position > 0) {
    lead = transitions_[static_cast<std::size_t>(order_[static_cast<std::size_t>(position - 1)])];
  } else if (cycle > 0) {
    lead = transitions_[static_cast<std::size_t>(previous_order_.back())];
  }
  p.scene = scene;
  p.scene_time = local - begin + lead;
  p.instance = cycle * n + position;
  const double duration = durations_[static_cast<std::size_t>(scene)];
  const double transition = transitions_[static_cast<std::size_t>(scene)];
  const bool has_next = position + 1 < n || loop_;
  const double fade_start = begin + duration - transition;
  if (has_next) {
    p.upcoming = position + 1 < n ? order_[static_cast<std::size_t>(position) + 1] : next_order_.front();
    p.upcoming_in = std::max(0.0, fade_start - local);
  }
  if (has_next && transition > 0.0 && local >= fade_start) {
    p.weight = std::clamp((local - fade_start) / transition, 0.0, 1.0);
    p.next = position + 1 < n ? order_[static_cast<std::size_t>(position) + 1] : next_order_.front();
    p.next_time = local - fade_start;
    p.next_instance = p.instance + 1;
  }
  return p;
}

}  // namespace stfx
