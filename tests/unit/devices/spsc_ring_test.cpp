#include <gtest/gtest.h>

#include <thread>

#include "devices/spsc_ring.h"

namespace vergence::devices {
namespace {

TEST(SpscRing, FifoAndPowerOfTwoCapacity) {
    SpscRing<int> r(5);
    EXPECT_EQ(r.capacity(), 8u);
    for (int i = 0; i < 8; ++i) EXPECT_TRUE(r.push(i));
    int v = -1;
    for (int i = 0; i < 8; ++i) {
        ASSERT_TRUE(r.pop(v));
        EXPECT_EQ(v, i);
    }
    EXPECT_FALSE(r.pop(v));
}

TEST(SpscRing, OverflowIsCountedNotSilent) {
    SpscRing<int> r(4);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.push(i));
    EXPECT_FALSE(r.push(99));
    EXPECT_FALSE(r.push(100));
    EXPECT_EQ(r.overflows(), 2u);
    int v = 0;
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, 0);  // the oldest kept; the dropped ones were the newest
    EXPECT_TRUE(r.push(5));
    EXPECT_EQ(r.overflows(), 2u);
}

TEST(SpscRing, TwoThreadsLoseNothingWhenTheConsumerKeepsUp) {
    SpscRing<std::uint64_t> r(256);
    constexpr std::uint64_t kN = 2'000'000;
    std::uint64_t retries = 0;
    std::thread producer([&] {
        for (std::uint64_t i = 0; i < kN; ++i)
            while (!r.push(i)) ++retries;  // full: try again (each try is an overflow)
    });
    std::uint64_t expected = 0, v = 0;
    while (expected < kN)
        if (r.pop(v)) {
            ASSERT_EQ(v, expected);
            ++expected;
        }
    producer.join();
    EXPECT_EQ(r.overflows(), retries);
}

}  // namespace
}  // namespace vergence::devices
