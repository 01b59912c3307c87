// A simulated tracker as a device: its pure pose function sampled at a fixed rate on the
// runtime timeline (sample k at epoch + k / rate), delivered as a pose stream. On a real
// clock read() sleeps until the next sample is due, as a tracker's reader thread would.
#pragma once

#include <string>

#include "base/clock.h"
#include "devices/pose_stream.h"
#include "sims/devices/simulated_tracker.h"

namespace vergence::sims {

class TrackerStream final : public devices::PoseStream {
public:
    TrackerStream(std::string name, SimulatedTracker tracker, double rate_hz, Clock& clock, Time epoch);
    const std::string& name() const override { return name_; }
    Result<std::optional<devices::PoseReading>> read(Duration timeout) override;

private:
    std::string name_;
    SimulatedTracker tracker_;
    double rate_hz_;
    Clock& clock_;
    Time epoch_;
    std::int64_t next_ = 0;  // index of the next sample
};

}  // namespace vergence::sims
