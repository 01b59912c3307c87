// The generic HID controller driver: joysticks, gamepads and multi-axis controllers
// (Generic Desktop application collections 0x04, 0x05, 0x08). It reads the report
// descriptor and maps what it finds onto channels: axes (Generic Desktop X..Wheel,
// Simulation steering, accelerator and brake) normalized by their logical range, buttons
// (the Button page, variable or array), hat switches as two axes ("hat x", "hat y" in
// -1, 0, 1), and every input report on the raw channel "report".
#pragma once

#include "devices/device.h"

namespace vergence::devices::hid {

struct GenericOptions {
    double dead_zone = 0.0;  // for centred axes: |v| below it reads 0, the rest rescaled to [-1, 1]
};

class GenericDriver final : public Driver {
public:
    explicit GenericDriver(GenericOptions o = {}) : options_(o) {}
    std::string_view name() const override { return "hid-generic"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) override;

private:
    GenericOptions options_;
};

// Normalizes a logical value: centred axes to [-1, 1] with the dead zone, one-sided ones
// (accelerator, brake) to [0, 1].
double normalize_axis(std::int64_t v, std::int64_t lmin, std::int64_t lmax, bool one_sided, double dead_zone);

}  // namespace vergence::devices::hid
