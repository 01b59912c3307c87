// A source of timestamped poses with no transport bytes of its own beneath it: a simulated
// tracker, or a recorded TUM trajectory being replayed.
#pragma once

#include <optional>
#include <string>

#include "base/result.h"
#include "devices/pose.h"

namespace vergence::devices {

struct PoseReading {
    Time arrival = 0;  // when the stream delivered it, runtime timeline
    PoseSample sample;  // the pose and the time it is for
};

class PoseStream {
public:
    virtual ~PoseStream() = default;
    virtual const std::string& name() const = 0;
    // The next pose, waiting at most `timeout`; nullopt when none is due. An error means the
    // source is gone.
    virtual Result<std::optional<PoseReading>> read(Duration timeout) = 0;
    // The stream's condition as the device's status: empty while all is well ("not tracked"
    // while an optical tracker has lost the body).
    virtual std::string status() const { return {}; }
};

}  // namespace vergence::devices
