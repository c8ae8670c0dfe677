#include <gtest/gtest.h>

#include "tgboa/pipeline/replan_policy.hpp"

namespace tgboa::pipeline {
namespace {

vision::Occupancy free_except(std::initializer_list<int> blocked_ids) {
  vision::Occupancy o;
  o.region_count = 13;
  for (int i = 0; i < 13; ++i) o.free[static_cast<std::size_t>(i)] = true;
  for (const int id : blocked_ids) o.free[static_cast<std::size_t>(id - 1)] = false;
  return o;
}

TEST(ReplanPolicy, KeepsTheFlownRegionWhileItStaysFree) {
  ReplanPolicy p(2);
  EXPECT_EQ(p.update(free_except({}), 6).flown_index, 6);  // first frame: adopt R7
  // The selector now prefers R1, but R7 is still free: keep flying R7.
  const auto d = p.update(free_except({}), 0);
  EXPECT_EQ(d.flown_index, 6);
  EXPECT_FALSE(d.switched);
}

TEST(ReplanPolicy, FollowingTheSelectorSwitchesToAPreferredFreeRegionAfterConfirmFrames) {
  ReplanPolicy p(2, /*follow_selector=*/true);
  p.update(free_except({}), 6);
  EXPECT_EQ(p.update(free_except({}), 0).flown_index, 6);  // preferred once: not yet
  const auto d = p.update(free_except({}), 0);              // twice: back towards the goal
  EXPECT_EQ(d.flown_index, 0);
  EXPECT_TRUE(d.switched);
  EXPECT_EQ(p.update(free_except({}), 6).flown_index, 0);  // a one-frame preference does not flip it
  EXPECT_EQ(p.update(free_except({}), 0).flown_index, 0);
}

TEST(ReplanPolicy, APreferredRegionWaitsForTheDwellButABlockedOneDoesNot) {
  constexpr std::int64_t kS = 1'000'000'000;
  ReplanPolicy p(1, /*follow_selector=*/true, /*better_dwell_ns=*/2 * kS);
  p.update(free_except({}), 3, 0);
  EXPECT_EQ(p.update(free_except({}), 0, kS).flown_index, 3);  // preferred, but flown for 1 s only
  EXPECT_EQ(p.update(free_except({}), 0, 2 * kS).flown_index, 0);  // 2 s: back towards the goal
  EXPECT_EQ(p.update(free_except({1}), 6, 2 * kS + 1).flown_index, 6);  // blocked: switch at once
}

TEST(ReplanPolicy, SwitchesAfterTheTargetIsBlockedForConfirmFrames) {
  ReplanPolicy p(3);
  p.update(free_except({}), 6);
  EXPECT_EQ(p.update(free_except({7}), 0).flown_index, 6);  // blocked 1
  EXPECT_EQ(p.update(free_except({7}), 0).flown_index, 6);  // blocked 2
  const auto d = p.update(free_except({7}), 0);             // blocked 3: switch (Fig. 12 f7 -> f1)
  EXPECT_EQ(d.flown_index, 0);
  EXPECT_TRUE(d.switched);
  EXPECT_EQ(p.current_index(), 0);
}

TEST(ReplanPolicy, AOneFrameGlitchDoesNotReplan) {
  ReplanPolicy p(2);
  p.update(free_except({}), 6);
  p.update(free_except({7}), 0);
  EXPECT_EQ(p.update(free_except({}), 0).flown_index, 6);  // free again: counter reset
  EXPECT_EQ(p.update(free_except({7}), 0).flown_index, 6);
}

TEST(ReplanPolicy, HoldsWhenNothingIsFreeAndLeavesHoldWhenSomethingIs) {
  ReplanPolicy p(1);
  p.update(free_except({}), 2);
  const auto hold = p.update(free_except({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13}), -1);
  EXPECT_EQ(hold.flown_index, -1);
  EXPECT_TRUE(hold.switched);
  const auto go = p.update(free_except({}), 11);
  EXPECT_EQ(go.flown_index, 11);
  EXPECT_TRUE(go.switched);
}

}  // namespace
}  // namespace tgboa::pipeline
