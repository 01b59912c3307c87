// Time on Vergence's one monotonic timeline: int64_t nanoseconds.
// Conversions live here so that no file writes 1e9 by hand.
#pragma once

#include <cmath>
#include <cstdint>

namespace vergence {

using Time = std::int64_t;  // nanoseconds on the runtime timeline
using Duration = std::int64_t;  // nanoseconds

inline constexpr Duration kNanosPerSecond = 1'000'000'000;
inline constexpr Duration kNanosPerMilli = 1'000'000;

constexpr double to_seconds(Duration d) { return static_cast<double>(d) * 1e-9; }
constexpr double to_millis(Duration d) { return static_cast<double>(d) * 1e-6; }
inline Duration from_seconds(double s) { return static_cast<Duration>(std::llround(s * 1e9)); }

// The n-th tick of a grid of `rate_hz` ticks per second that starts at `origin`, rounded to
// the nearest nanosecond. Computed from n, never by adding periods, so it never drifts.
inline Time grid_time(Time origin, std::int64_t n, double rate_hz) {
    return origin + static_cast<Time>(std::llround(static_cast<double>(n) * 1e9 / rate_hz));
}

// How many ticks of the grid lie in [origin, t], i.e. the largest n with grid_time(n) <= t,
// plus one. Exact for the rounding grid_time uses.
std::int64_t grid_ticks_until(Time origin, Time t, double rate_hz);

}  // namespace vergence
