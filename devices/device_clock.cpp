#include "devices/device_clock.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vergence::devices {

DeviceClock::DeviceClock(double period_ns, int bits) : period_ns_(period_ns), modulus_(std::uint64_t{1} << bits) {
    if (bits < 1 || bits > 63 || !(period_ns > 0)) throw std::invalid_argument("DeviceClock: bad period or width");
}

Time DeviceClock::map(std::uint64_t ticks, Time arrival) {
    const std::uint64_t raw = ticks % modulus_;
    if (last_raw_ && raw < *last_raw_) ++wraps_;  // the counter went round
    last_raw_ = raw;
    const double unwrapped = static_cast<double>(wraps_ * modulus_ + raw);
    const Duration device = static_cast<Duration>(std::llround(unwrapped * period_ns_));
    const Duration offset = arrival - device;
    offset_ = offset_ ? std::min(*offset_, offset) : offset;
    return device + *offset_;
}

}  // namespace vergence::devices
