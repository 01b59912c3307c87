// Maps a device's own timestamps onto the runtime timeline. Devices count time in ticks of
// a fixed period on a counter that wraps (the DualShock 4's is 16 bits of 5.33 us); the
// mapper unwraps the counter and places tick 0 so that no sample arrives before it was
// taken: the offset is the smallest (arrival - device time) seen, which follows the
// fastest delivery and ignores transport jitter that only ever adds delay.
#pragma once

#include <cstdint>
#include <optional>

#include "base/time.h"

namespace vergence::devices {

class DeviceClock {
public:
    // period_ns: one tick; bits: width of the device's counter (1..63).
    DeviceClock(double period_ns, int bits);
    // The timeline time of a sample stamped `ticks` that arrived at `arrival`.
    Time map(std::uint64_t ticks, Time arrival);
    std::uint64_t wraps() const { return wraps_; }

private:
    double period_ns_;
    std::uint64_t modulus_;
    std::optional<std::uint64_t> last_raw_;
    std::uint64_t wraps_ = 0;
    std::optional<Duration> offset_;
};

}  // namespace vergence::devices
