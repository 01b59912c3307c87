// Java 3D's Alpha: maps time onto [0, 1] through an optional phase delay, an increasing ramp,
// a time at one, a decreasing ramp and a time at zero, repeated loop_count times (-1: for
// ever). Ramps accelerate and decelerate with constant acceleration over their ramp
// duration (at most half the ramp), as javax.media.j3d.Alpha.value() does.
#pragma once

#include <cstdint>

#include "base/time.h"

namespace vergence::runtime {

class Alpha {
public:
    enum Mode : unsigned { kIncreasing = 1, kDecreasing = 2 };

    struct Params {
        int loop_count = -1;  // -1: loop for ever
        unsigned mode = kIncreasing;  // kIncreasing, kDecreasing or both
        Time start_time = 0;  // the base of all the times below
        Duration trigger_time = 0;
        Duration phase_delay = 0;
        Duration increasing = kNanosPerSecond;  // increasingAlphaDuration
        Duration increasing_ramp = 0;  // acceleration time at each end
        Duration at_one = 0;
        Duration decreasing = 0;
        Duration decreasing_ramp = 0;
        Duration at_zero = 0;
    };

    Alpha() : Alpha(Params{}) {}
    explicit Alpha(const Params& p);
    // Java 3D's Alpha(loopCount, increasingAlphaDuration).
    Alpha(int loop_count, Duration increasing);

    double value(Time t) const;
    // True once the last loop has ended (never for loop_count -1).
    bool finished(Time t) const;
    const Params& params() const { return p_; }

private:
    Duration period() const;
    Params p_;
};

}  // namespace vergence::runtime
