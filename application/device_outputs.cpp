#include "application/device_outputs.h"

#include <cstdio>

#include <glm/gtc/quaternion.hpp>

#include "application/options.h"

namespace vergence::application {

void DeviceOutputs::feed(RunDevices& devices, const devices::Pose& head) {
    const devices::DeviceProxy& c = *devices.controller;
    if (devices.can_outputs.empty() || !c.connected()) return;
    const glm::dvec3 e = glm::eulerAngles(head.orientation);  // pitch (x), yaw (y), roll (z)
    for (const auto& out : devices.can_outputs) {
        std::optional<double> v;
        if (out.from == "steering.centering") v = -5.0 * c.axis("steering").value_or(0);
        else if (out.from == "head.position.x") v = head.position.x;
        else if (out.from == "head.position.y") v = head.position.y;
        else if (out.from == "head.position.z") v = head.position.z;
        else if (out.from == "head.pitch") v = glm::degrees(e.x);
        else if (out.from == "head.yaw") v = glm::degrees(e.y);
        else if (out.from == "head.roll") v = glm::degrees(-e.z);
        if (!v) continue;
        if (Status st = devices.hub->set_output(c.handle(), out.name, *v); !st && !warned_) {
            std::fprintf(stderr, "%s: %s\n", program_name(), st.error().message.c_str());
            warned_ = true;
        }
    }
}

}  // namespace vergence::application
