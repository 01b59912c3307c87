#include <gtest/gtest.h>

#include "runtime/frame_stats.h"

namespace vergence::runtime {
namespace {

TEST(Percentiles, LinearBetweenClosestRanksLikeNumpy) {
    // numpy.percentile(range(1, 101), q): 50 -> 50.5, 95 -> 95.05, 99 -> 99.01.
    std::vector<double> v;
    for (int i = 100; i >= 1; --i) v.push_back(i);
    const Percentiles p = percentiles(v);
    EXPECT_DOUBLE_EQ(p.median, 50.5);
    EXPECT_NEAR(p.p95, 95.05, 1e-12);
    EXPECT_NEAR(p.p99, 99.01, 1e-12);
    EXPECT_DOUBLE_EQ(p.max, 100);
    EXPECT_DOUBLE_EQ(p.mean, 50.5);
    EXPECT_DOUBLE_EQ(percentiles({7.0}).p99, 7.0);
    EXPECT_DOUBLE_EQ(percentiles({}).median, 0.0);
}

TEST(HashHex, SixteenDigits) {
    EXPECT_EQ(hash_hex(0), "0000000000000000");
    EXPECT_EQ(hash_hex(0xdeadbeefULL), "00000000deadbeef");
}

}  // namespace
}  // namespace vergence::runtime
