#include "sims/devices/tracker_stream.h"

#include <algorithm>

namespace vergence::sims {

TrackerStream::TrackerStream(std::string name, SimulatedTracker tracker, double rate_hz, Clock& clock, Time epoch)
    : name_(std::move(name)), tracker_(std::move(tracker)), rate_hz_(rate_hz), clock_(clock), epoch_(epoch) {
    // Start at the first sample not in the past.
    next_ = std::max<std::int64_t>(0, grid_ticks_until(epoch_, clock_.now() - 1, rate_hz_));
}

Result<std::optional<devices::PoseReading>> TrackerStream::read(Duration timeout) {
    const Time due = grid_time(epoch_, next_, rate_hz_);
    Time now = clock_.now();
    if (due > now) {
        if (timeout <= 0) return std::optional<devices::PoseReading>();
        clock_.sleep_until(std::min(due, now + timeout));
        now = clock_.now();
        if (due > now) return std::optional<devices::PoseReading>();
    }
    ++next_;
    return std::optional<devices::PoseReading>(devices::PoseReading{now, tracker_.at(due)});
}

}  // namespace vergence::sims
