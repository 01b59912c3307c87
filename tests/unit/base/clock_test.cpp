#include <gtest/gtest.h>

#include "base/clock.h"

namespace vergence {
namespace {

TEST(Grid, TicksAreRoundedFromTheirIndexAndNeverDrift) {
    // 90 Hz: 1e9/90 = 11111111.1 ns, so tick n is round(n * 11111111.1).
    EXPECT_EQ(grid_time(0, 1, 90.0), 11111111);
    EXPECT_EQ(grid_time(0, 5, 90.0), 55555556);
    EXPECT_EQ(grid_time(0, 90, 90.0), 1'000'000'000);
    EXPECT_EQ(grid_time(0, 90 * 3600, 90.0), 3600LL * 1'000'000'000);  // an hour, exact
    EXPECT_EQ(grid_time(500, 2, 120.0), 500 + 16666667);
}

TEST(Grid, TicksUntilCountsTicksAtOrBeforeTime) {
    // Ticks at 0, 8333333, 16666667, 25000000, ... (120 Hz).
    EXPECT_EQ(grid_ticks_until(0, -1, 120.0), 0);
    EXPECT_EQ(grid_ticks_until(0, 0, 120.0), 1);
    EXPECT_EQ(grid_ticks_until(0, 8333332, 120.0), 1);
    EXPECT_EQ(grid_ticks_until(0, 8333333, 120.0), 2);
    EXPECT_EQ(grid_ticks_until(0, 25'000'000, 120.0), 4);
    EXPECT_EQ(grid_ticks_until(0, 1'000'000'000, 120.0), 121);
    for (std::int64_t n = 0; n < 5000; ++n) {
        const Time t = grid_time(7, n, 59.94);
        ASSERT_EQ(grid_ticks_until(7, t, 59.94), n + 1) << n;
        ASSERT_EQ(grid_ticks_until(7, t - 1, 59.94), n) << n;
    }
}

TEST(VirtualClock, MovesOnlyForwardAndOnlyWhenTold) {
    VirtualClock c(100);
    EXPECT_EQ(c.now(), 100);
    c.sleep_until(50);  // the past: no change
    EXPECT_EQ(c.now(), 100);
    c.sleep_until(250);
    EXPECT_EQ(c.now(), 250);
    c.advance(10);
    EXPECT_EQ(c.now(), 260);
    EXPECT_THROW(c.set(259), std::logic_error);
    EXPECT_THROW(c.advance(-1), std::logic_error);
}

TEST(SteadyClock, IsMonotonicAndSleepsAtLeastUntilTheDeadline) {
    SteadyClock c;
    const Time a = c.now();
    c.sleep_until(a + 2'000'000);
    const Time b = c.now();
    EXPECT_GE(b, a + 2'000'000);
}

TEST(ThreadCpuTime, GrowsWithWorkButNotWithSleep) {
    const Duration a = thread_cpu_time();
    SteadyClock c;
    c.sleep_until(c.now() + 20'000'000);  // 20 ms asleep
    const Duration b = thread_cpu_time();
    EXPECT_LT(b - a, 10'000'000);
    volatile double x = 0;
    for (int i = 0; i < 20'000'000; ++i) x = x + i * 0.5;
    EXPECT_GT(thread_cpu_time(), b);
}

}  // namespace
}  // namespace vergence
