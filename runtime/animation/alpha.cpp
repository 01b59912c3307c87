#include "runtime/animation/alpha.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vergence::runtime {
namespace {

// Position along a ramp of duration d that accelerates for r, cruises, and decelerates for r
// (a trapezoidal velocity profile covering distance 1): the j3d ramp equations.
double ramp(double t, double d, double r) {
    if (t >= d) return 1.0;
    if (r <= 0) return t / d;
    const double v = 1.0 / (d - r);  // cruise speed
    const double a = v / r;  // acceleration
    if (t < r) return 0.5 * a * t * t;
    if (t < d - r) return v * (t - 0.5 * r);
    const double u = d - t;
    return 1.0 - 0.5 * a * u * u;
}

}  // namespace

Alpha::Alpha(const Params& p) : p_(p) {
    if ((p_.mode & (kIncreasing | kDecreasing)) == 0) throw std::invalid_argument("Alpha: no mode");
    if (p_.loop_count == 0 || p_.loop_count < -1) throw std::invalid_argument("Alpha: loop count");
    if (p_.increasing < 0 || p_.decreasing < 0 || p_.at_one < 0 || p_.at_zero < 0 || p_.increasing_ramp < 0 ||
        p_.decreasing_ramp < 0 || p_.phase_delay < 0)
        throw std::invalid_argument("Alpha: negative duration");
    if (period() <= 0) throw std::invalid_argument("Alpha: zero period");
    p_.increasing_ramp = std::min(p_.increasing_ramp, p_.increasing / 2);
    p_.decreasing_ramp = std::min(p_.decreasing_ramp, p_.decreasing / 2);
}

Alpha::Alpha(int loop_count, Duration increasing)
    : Alpha([&] {
          Params p;
          p.loop_count = loop_count;
          p.increasing = increasing;
          return p;
      }()) {}

Duration Alpha::period() const {
    Duration d = 0;
    if (p_.mode & kIncreasing) d += p_.increasing + p_.at_one;
    if (p_.mode & kDecreasing) d += p_.decreasing + p_.at_zero;
    return d;
}

bool Alpha::finished(Time t) const {
    if (p_.loop_count < 0) return false;
    const Time stop = p_.start_time + p_.trigger_time + p_.phase_delay + p_.loop_count * period();
    return t >= stop;
}

double Alpha::value(Time t) const {
    const bool inc = p_.mode & kIncreasing, dec = p_.mode & kDecreasing;
    const Time begin = p_.start_time + p_.trigger_time + p_.phase_delay;
    if (t <= begin) return inc ? 0.0 : 1.0;
    if (finished(t)) return (inc && !dec) ? 1.0 : 0.0;
    const double x = to_seconds((t - begin) % period());
    const double up = to_seconds(p_.increasing), up_r = to_seconds(p_.increasing_ramp);
    const double down = to_seconds(p_.decreasing), down_r = to_seconds(p_.decreasing_ramp);
    if (inc && !dec) return ramp(x, up, up_r);
    if (!inc && dec) return 1.0 - ramp(x, down, down_r);
    if (x < up) return ramp(x, up, up_r);
    const double one = to_seconds(p_.at_one);
    if (x < up + one) return 1.0;
    const double y = x - up - one;
    if (y >= down) return 0.0;
    return 1.0 - ramp(y, down, down_r);
}

}  // namespace vergence::runtime
