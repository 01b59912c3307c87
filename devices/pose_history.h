// A ring of timestamped poses per tracker, asked for a pose at any time: the exact sample,
// an interpolation between two (lerp, slerp), a prediction beyond the newest (position
// p + v dt, orientation q * exp(w dt / 2), dt capped at the horizon), or invalid (before the
// oldest pose kept, or nothing yet). Single-threaded: the frame loop fills and queries it.
#pragma once

#include <cstddef>
#include <vector>

#include "base/time.h"
#include "devices/pose.h"

namespace vergence::devices {

class PoseHistory final : public PoseSource {
public:
    // Keeps at least `capacity` samples (default: 4 s at 1 kHz).
    explicit PoseHistory(std::size_t capacity = 4096, Duration prediction_horizon = 50 * kNanosPerMilli);

    // Adds a pose; one older than the newest is ignored (returns false), one at the newest's
    // time replaces it.
    bool add(Time t, const Pose& pose);
    PoseSample at(Time t) const override;

    bool empty() const { return count_ == 0; }
    std::size_t size() const { return count_; }
    Time oldest() const;
    Time newest() const;
    Duration horizon() const { return horizon_; }
    void set_horizon(Duration h) { horizon_ = h; }
    void clear() { count_ = 0; }

private:
    struct Entry {
        Time t;
        Pose pose;
    };
    const Entry& entry(std::size_t i) const;  // 0 = oldest
    std::vector<Entry> ring_;
    std::size_t start_ = 0, count_ = 0;
    Duration horizon_;
};

// The pose `dt` seconds after `p` by its velocities (those marked valid).
Pose predict(const Pose& p, double dt_s);
// The pose at fraction u in [0, 1] between a and b: lerp positions and velocities, slerp
// orientations along the shorter arc.
Pose interpolate(const Pose& a, const Pose& b, double u);

}  // namespace vergence::devices
