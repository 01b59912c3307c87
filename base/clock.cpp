#include "base/clock.h"

#include <cerrno>
#include <ctime>
#include <stdexcept>

namespace vergence {

std::int64_t grid_ticks_until(Time origin, Time t, double rate_hz) {
    if (t < origin) return 0;
    // Estimate, then correct against grid_time's own rounding so the two always agree.
    auto n = static_cast<std::int64_t>(std::floor(to_seconds(t - origin) * rate_hz));
    while (n > 0 && grid_time(origin, n, rate_hz) > t) --n;
    while (grid_time(origin, n + 1, rate_hz) <= t) ++n;
    return n + 1;
}

Time SteadyClock::now() const {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<Time>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;
}

void SteadyClock::sleep_until(Time t) {
    timespec ts{};
    ts.tv_sec = t / kNanosPerSecond;
    ts.tv_nsec = t % kNanosPerSecond;
    while (now() < t) {
        int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        if (rc != 0 && rc != EINTR) return;
    }
}

Duration thread_cpu_time() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<Duration>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;
}

Duration realtime_age(std::int64_t realtime_ns) {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<Duration>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec - realtime_ns;
}

PacedClock::PacedClock(Time start, double speed)
    : virtual_(start), start_(start), real_start_(steady_.now()), speed_(speed) {
    if (!(speed > 0)) throw std::invalid_argument("PacedClock: speed must be positive");
}

void PacedClock::sleep_until(Time t) {
    if (t <= virtual_.now()) return;
    steady_.sleep_until(real_start_ + static_cast<Time>(static_cast<double>(t - start_) / speed_));
    virtual_.set(t);
}

void VirtualClock::sleep_until(Time t) {
    if (t > now_) now_ = t;
}

void VirtualClock::advance(Duration d) {
    if (d < 0) throw std::logic_error("VirtualClock::advance: negative duration");
    now_ += d;
}

void VirtualClock::set(Time t) {
    if (t < now_) throw std::logic_error("VirtualClock::set: time may not run backwards");
    now_ = t;
}

}  // namespace vergence
