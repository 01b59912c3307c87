// The sender-clock estimator (devices/net/clock_offset.h) against arrival sequences whose
// offset and delays are known: the fastest report's delay is what remains, jitter above it
// does not reach the times, no time lies after its arrival, times strictly increase, and a
// stepped sender clock is followed within one window.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "devices/net/clock_offset.h"

namespace vergence::devices::net {
namespace {

constexpr Duration kMs = 1'000'000;

TEST(OffsetEstimator, TheFastestDelayIsKeptAndJitterAboveItIsRemoved) {
    // The sender's clock is 5 s behind ours; reports every 10 ms; delays 1 ms plus a
    // jitter of 0..3 ms that repeats; the first report is the fastest (1 ms).
    OffsetEstimator e;
    const Duration offset = 5'000 * kMs;
    const Duration jitter[] = {0, 3 * kMs, 1 * kMs, 2 * kMs};
    for (int i = 0; i < 400; ++i) {
        const Time sent = 100'000 * kMs + i * 10 * kMs;  // on the sender's clock
        const Time arrival = sent + offset + 1 * kMs + jitter[i % 4];
        const Time t = e.place(sent, arrival);
        // The time is the send time on our clock plus the smallest delay: 1 ms, exactly.
        EXPECT_EQ(t, sent + offset + 1 * kMs) << i;
        EXPECT_LE(t, arrival);
    }
    EXPECT_EQ(e.offset(), offset + 1 * kMs);
}

TEST(OffsetEstimator, TimesStrictlyIncreaseAndFollowTheirArrivalOnlyWithinADatagram) {
    OffsetEstimator e(100 * kMs);
    Time last = INT64_MIN;
    // The same send time twice, and two reports of one datagram (one arrival) whose sender
    // times the estimate would put after it: they may lie 1 ns apart past it, no more.
    const std::vector<std::pair<Time, Time>> reports = {
        {0, 10 * kMs}, {0, 10 * kMs}, {5 * kMs, 12 * kMs}, {6 * kMs, 12 * kMs}, {7 * kMs, 13 * kMs}};
    const Time allowed[] = {10 * kMs, 10 * kMs + 1, 12 * kMs, 12 * kMs + 1, 13 * kMs};
    for (std::size_t i = 0; i < reports.size(); ++i) {
        const Time t = e.place(reports[i].first, reports[i].second);
        EXPECT_LE(t, allowed[i]) << i;
        EXPECT_GT(t, last) << i;
        last = t;
    }
}

TEST(OffsetEstimator, ASteppedSenderClockIsFollowedWithinAWindow) {
    // After 1 s the sender's clock steps back by 2 s (d grows by 2 s): the old minimum leaves
    // the 500 ms window and the new offset takes over.
    OffsetEstimator e(500 * kMs);
    Time t = 0;
    for (int i = 0; i < 100; ++i) t = e.place(i * 10 * kMs, i * 10 * kMs + 1 * kMs);
    EXPECT_EQ(e.offset(), 1 * kMs);
    for (int i = 100; i < 200; ++i) t = e.place(i * 10 * kMs - 2'000 * kMs, i * 10 * kMs + 1 * kMs);
    EXPECT_EQ(e.offset(), 2'001 * kMs);
    EXPECT_EQ(t, 199 * 10 * kMs + 1 * kMs);
}

TEST(OffsetEstimator, ArrivalsAloneAreMadeStrictlyIncreasing) {
    OffsetEstimator e;
    EXPECT_EQ(e.place_arrival(100), 100);
    EXPECT_EQ(e.place_arrival(100), 101);
    EXPECT_EQ(e.place_arrival(50), 102);
    EXPECT_EQ(e.place_arrival(200), 200);
}

}  // namespace
}  // namespace vergence::devices::net
