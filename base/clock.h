// The one way Vergence reads time. SteadyClock is CLOCK_MONOTONIC; VirtualClock is advanced
// by its owner (headless runs, replay, tests). Nothing outside base/ reads the OS clock.
#pragma once

#include "base/time.h"

namespace vergence {

class Clock {
public:
    virtual ~Clock() = default;
    virtual Time now() const = 0;
    // Blocks (or, for a virtual clock, jumps) until now() >= t. Returns at once if t is past.
    virtual void sleep_until(Time t) = 0;
};

// CLOCK_MONOTONIC in nanoseconds.
class SteadyClock final : public Clock {
public:
    Time now() const override;
    void sleep_until(Time t) override;
};

// A clock that moves only when told to. sleep_until() jumps forward, so a loop paced by it
// runs as fast as the machine allows while seeing exactly the times it would see live.
class VirtualClock final : public Clock {
public:
    explicit VirtualClock(Time start = 0) : now_(start) {}
    Time now() const override { return now_; }
    void sleep_until(Time t) override;
    void advance(Duration d);  // d >= 0
    void set(Time t);  // t >= now(); time never runs backwards

private:
    Time now_;
};

// A virtual clock that keeps pace with real time at `speed` times its rate: sleep_until(t)
// waits until (t - start) / speed of real time has passed since it was made, then jumps to
// t. Times seen are exactly those a VirtualClock would give; only the wall time differs.
class PacedClock final : public Clock {
public:
    PacedClock(Time start, double speed);
    Time now() const override { return virtual_.now(); }
    void sleep_until(Time t) override;

private:
    VirtualClock virtual_;
    SteadyClock steady_;
    Time start_, real_start_;
    double speed_;
};

// CPU time the calling thread has consumed (CLOCK_THREAD_CPUTIME_ID), for measurements that
// must not count time spent waiting, such as CPU cost per frame. Not a timeline.
Duration thread_cpu_time();

// How long ago a CLOCK_REALTIME stamp was (kernel receive timestamps, SO_TIMESTAMP), so a
// driver can place it on its clock's timeline as now() - age. Not a timeline itself.
Duration realtime_age(std::int64_t realtime_ns);

}  // namespace vergence
