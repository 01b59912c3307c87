#include "devices/net/clock_offset.h"

#include <algorithm>

namespace vergence::devices::net {

Time OffsetEstimator::place(Time sender_time, Time arrival) {
    const Duration d = arrival - sender_time;
    // The window's minimum: drop what has left the window and what this report undercuts.
    while (!mins_.empty() && mins_.front().first < arrival - window_) mins_.pop_front();
    while (!mins_.empty() && mins_.back().second >= d) mins_.pop_back();
    mins_.emplace_back(arrival, d);
    // Never after its arrival (the estimate is at most this report's own d).
    const Time t = std::min(sender_time + mins_.front().second, arrival);
    last_ = std::max(t, last_ == INT64_MIN ? t : last_ + 1);
    return last_;
}

Time OffsetEstimator::place_arrival(Time arrival) {
    last_ = last_ == INT64_MIN ? arrival : std::max(arrival, last_ + 1);
    return last_;
}

}  // namespace vergence::devices::net
