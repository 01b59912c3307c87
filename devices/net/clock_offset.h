// A sender's clock moved onto Vergence's timeline. A network tracker stamps each report with
// its own clock (VRPN: the server's gettimeofday; DTrack: its `ts` line), which is not
// synchronised with ours. The arrival time of report i is a_i = s_i + offset + delay_i, with
// the network delay never below some minimum: d_i = a_i - s_i is smallest for the reports that
// were fastest. The offset is estimated as the minimum of d over the last `window` of
// arrivals (a monotonic queue, O(1) per report), and a report's time is s_i + that estimate:
// jitter above the fastest report's delay does not reach it, it never lies after its arrival,
// and it follows a drifting or stepped sender clock within one window. Times are made strictly
// increasing (at least 1 ns apart), which the reports of one datagram (one arrival) may only
// be by lying 1 ns apart after it. The error bound is in docs/DEVICES.md ("Network trackers").
#pragma once

#include <deque>
#include <utility>

#include "base/time.h"

namespace vergence::devices::net {

class OffsetEstimator {
public:
    explicit OffsetEstimator(Duration window = 2'000'000'000) : window_(window) {}
    // The timeline time of a report the sender stamped `sender_time` and that arrived at
    // `arrival` (both nanoseconds; the sender's on its own clock).
    Time place(Time sender_time, Time arrival);
    // A report without a sender time: its arrival, strictly increasing.
    Time place_arrival(Time arrival);
    // The current estimate of arrival - sender time (its minimum over the window).
    Duration offset() const { return mins_.empty() ? 0 : mins_.front().second; }

private:
    Duration window_;
    std::deque<std::pair<Time, Duration>> mins_;  // (arrival, d), d increasing from the front
    Time last_ = INT64_MIN;
};

}  // namespace vergence::devices::net
