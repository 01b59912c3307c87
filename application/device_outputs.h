// What a run sends back to a device's outputs (a CAN description's "from", docs/DEVICES.md):
// the head pose, or a centring torque of 5 Nm per unit of steering for a force-feedback wheel.
#pragma once

#include "application/run_devices.h"
#include "devices/pose.h"

namespace vergence::application {

// Fed each frame; a failed write is said once.
class DeviceOutputs {
public:
    void feed(RunDevices& devices, const devices::Pose& head);

private:
    bool warned_ = false;
};

}  // namespace vergence::application
