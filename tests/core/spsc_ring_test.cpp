#include <gtest/gtest.h>

#include <thread>

#include "tgboa/core/spsc_ring.hpp"

namespace tgboa::core {
namespace {

TEST(SpscRing, DropNewestCountsWhatItRefuses) {
  SpscRing<int> ring(4, FullPolicy::kDropNewest);
  auto go = [] { return true; };
  for (int i = 0; i < 6; ++i) ring.push(i, go);
  EXPECT_EQ(ring.pushed(), 4u);
  EXPECT_EQ(ring.dropped(), 2u);
  int v = -1;
  ASSERT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 0);  // the oldest is kept, the newest were refused
}

TEST(SpscRing, BlockPolicyLosesNothingBetweenThreads) {
  SpscRing<int> ring(8, FullPolicy::kBlock);
  constexpr int kItems = 100000;
  std::thread producer([&] {
    for (int i = 0; i < kItems; ++i) ring.push(i, [] { return true; });
  });
  long long sum = 0;
  int expected = 0;
  bool in_order = true;
  for (int n = 0; n < kItems; ++n) {
    int v = 0;
    while (!ring.pop(v, std::chrono::milliseconds(100))) {
    }
    in_order = in_order && v == expected++;
    sum += v;
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(sum, static_cast<long long>(kItems) * (kItems - 1) / 2);
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(SpscRing, BlockedProducerGivesUpWhenToldToStop) {
  SpscRing<int> ring(2, FullPolicy::kBlock);
  auto go = [] { return true; };
  ring.push(1, go);
  ring.push(2, go);
  int polls = 0;
  EXPECT_FALSE(ring.push(3, [&] { return ++polls < 3; }));
  EXPECT_EQ(ring.dropped(), 1u);
  EXPECT_GE(ring.blocked(), 1u);
}

}  // namespace
}  // namespace tgboa::core
