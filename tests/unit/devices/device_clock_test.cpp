#include <gtest/gtest.h>

#include "devices/device_clock.h"

namespace vergence::devices {
namespace {

TEST(DeviceClock, UnwrapsTheCounterAndAbsorbsJitter) {
    // A 16-bit counter of 5 us ticks wraps every 327.68 ms. Samples are taken every 4 ms
    // (800 ticks) and arrive 1 ms later, plus 0..0.5 ms of jitter on some of them.
    DeviceClock c(5000.0, 16);
    const Time start = 10 * kNanosPerSecond;
    Time last = 0;
    for (int k = 0; k < 500; ++k) {  // 2 s: six wraps
        const std::uint64_t ticks = (1234 + 800ull * k) % 65536;
        const Time taken = start + Time{k} * 4 * kNanosPerMilli;
        const Time arrival = taken + kNanosPerMilli + (k % 3 == 1 ? 500'000 : 0);
        const Time mapped = c.map(ticks, arrival);
        if (k > 0) {
            EXPECT_EQ(mapped - last, 4 * kNanosPerMilli) << k;  // device spacing kept exactly
        }
        EXPECT_LE(mapped, arrival);  // never after it arrived
        // The constant 1 ms latency cannot be seen from either side: samples land where the
        // fastest deliveries put them, so only the jitter remains between arrival and mapping.
        EXPECT_EQ(arrival - mapped, k % 3 == 1 ? 500'000 : 0) << k;
        last = mapped;
    }
    EXPECT_EQ(c.wraps(), 6u);
}

}  // namespace
}  // namespace vergence::devices
