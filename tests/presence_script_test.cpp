// Scripted presence: present from the first key to the last (inclusive),
// linearly interpolated between keys, absent outside; id = index + 1.
#include <gtest/gtest.h>

#include <vector>

#include "presence/scripted_presence.h"

namespace stfx {
namespace {

ScriptedVisitor track(std::vector<ScriptedVisitor::Key> keys, double weight = 1.0) {
  ScriptedVisitor v;
  v.keys = std::move(keys);
  v.weight = weight;
  return v;
}

PresenceSnapshot at(PresenceProvider& p, double seconds) {
  PresenceSnapshot s;
  s.count = 99 % PresenceSnapshot::kMaxVisitors;  // stale content must be cleared
  p.current(seconds, s);
  return s;
}

TEST(PresenceScript, InterpolatesBetweenKeysAndIsAbsentOutside) {
  auto p = make_scripted_presence({track({{1.0, 0.0, 0.2}, {3.0, 1.0, 0.6}, {4.0, 0.5, 0.6}}, 0.7)});
  EXPECT_EQ(at(*p, 0.999).count, 0u);
  EXPECT_EQ(at(*p, 4.001).count, 0u);
  EXPECT_EQ(at(*p, -10.0).count, 0u);

  auto s = at(*p, 1.0);  // the first key is inclusive
  ASSERT_EQ(s.count, 1u);
  EXPECT_FLOAT_EQ(s.visitors[0].x, 0.0f);
  EXPECT_FLOAT_EQ(s.visitors[0].y, 0.2f);
  EXPECT_EQ(s.visitors[0].id, 1);
  EXPECT_FLOAT_EQ(s.visitors[0].weight, 0.7f);

  s = at(*p, 2.0);  // half way along the first segment
  ASSERT_EQ(s.count, 1u);
  EXPECT_FLOAT_EQ(s.visitors[0].x, 0.5f);
  EXPECT_FLOAT_EQ(s.visitors[0].y, 0.4f);

  s = at(*p, 3.0);  // exactly on the middle key
  ASSERT_EQ(s.count, 1u);
  EXPECT_FLOAT_EQ(s.visitors[0].x, 1.0f);
  EXPECT_FLOAT_EQ(s.visitors[0].y, 0.6f);

  s = at(*p, 3.5);
  ASSERT_EQ(s.count, 1u);
  EXPECT_FLOAT_EQ(s.visitors[0].x, 0.75f);

  s = at(*p, 4.0);  // the last key is inclusive
  ASSERT_EQ(s.count, 1u);
  EXPECT_FLOAT_EQ(s.visitors[0].x, 0.5f);
  EXPECT_FLOAT_EQ(s.visitors[0].y, 0.6f);
}

TEST(PresenceScript, SeveralVisitorsKeepTheirIndexAsId) {
  auto p = make_scripted_presence({track({{0.0, 0.1, 0.1}, {10.0, 0.1, 0.1}}),
                                   track({{5.0, 0.9, 0.9}, {6.0, 0.8, 0.8}}), track({{2.0, 0.3, 0.3}})});
  auto s = at(*p, 1.0);
  ASSERT_EQ(s.count, 1u);
  EXPECT_EQ(s.visitors[0].id, 1);

  s = at(*p, 2.0);  // a single key: present at that instant only
  ASSERT_EQ(s.count, 2u);
  EXPECT_EQ(s.visitors[1].id, 3);
  EXPECT_FLOAT_EQ(s.visitors[1].x, 0.3f);
  EXPECT_EQ(at(*p, 2.01).count, 1u);

  s = at(*p, 5.5);
  ASSERT_EQ(s.count, 2u);
  EXPECT_EQ(s.visitors[1].id, 2);
  EXPECT_FLOAT_EQ(s.visitors[1].x, 0.85f);
  EXPECT_EQ(at(*p, 6.5).count, 1u);
  EXPECT_EQ(at(*p, 10.5).count, 0u);
}

TEST(PresenceScript, ClampsToTheFrameAndIgnoresFrames) {
  auto p = make_scripted_presence({track({{0.0, -0.5, 1.5}, {1.0, -0.5, 1.5}}, 3.0), track({})});
  Frame frame;
  p->on_frame(frame, 0.5);
  const auto s = at(*p, 0.5);
  ASSERT_EQ(s.count, 1u);  // the visitor without keys is never there
  EXPECT_FLOAT_EQ(s.visitors[0].x, 0.0f);
  EXPECT_FLOAT_EQ(s.visitors[0].y, 1.0f);
  EXPECT_FLOAT_EQ(s.visitors[0].weight, 1.0f);
}

TEST(PresenceScript, ReportsAtMostTheSnapshotCapacity) {
  std::vector<ScriptedVisitor> many(PresenceSnapshot::kMaxVisitors + 3, track({{0.0, 0.5, 0.5}, {1.0, 0.5, 0.5}}));
  auto p = make_scripted_presence(many);
  const auto s = at(*p, 0.5);
  EXPECT_EQ(s.count, PresenceSnapshot::kMaxVisitors);
  EXPECT_EQ(s.visitors[PresenceSnapshot::kMaxVisitors - 1].id, static_cast<int>(PresenceSnapshot::kMaxVisitors));
}

}  // namespace
}  // namespace stfx
