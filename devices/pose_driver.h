// The driver for pose streams (simulated trackers, replayed TUM trajectories): one pose
// channel, named after the device's role ("head") or "pose".
#pragma once

#include "devices/device.h"

namespace vergence::devices {

class PoseStreamDriver final : public Driver {
public:
    std::string_view name() const override { return "pose-stream"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) override;
};

}  // namespace vergence::devices
