// The generic HID controller drivers: joysticks and gamepads (Generic Desktop application
// collections 0x04 and 0x05, "hid-generic") and multi-axis controllers such as 3D mice
// (0x08, "hid-3dmouse"). They read the report descriptor and map what they find onto
// channels:
//   - axes: Generic Desktop X, Y, Z, Rx, Ry, Rz, Slider, Dial, Wheel and Simulation Controls
//     steering, rudder, throttle, accelerator, brake and clutch, normalized by their logical
//     range (centred ones to -1..1 with an optional dead zone, pedals and throttle to 0..1),
//     relative axes in counts per report;
//   - buttons: the Button page, and one-bit Game Controls and Consumer controls (variable or
//     array fields);
//   - hat switches as "hat x", "hat y" in -1, 0, 1 (north is y = -1, as evdev's ABS_HAT0Y);
//   - every input report on the raw channel "report".
// A multi-axis controller also gets a pose channel "navigation" whose velocities are the
// six axes as a twist in tracking space (docs/DEVICES.md), whether the device sends
// translation and rotation in separate reports or all six in one.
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

class MultiAxisDriver final : public Driver {
public:
    explicit MultiAxisDriver(GenericOptions o = {}) : options_(o) {}
    std::string_view name() const override { return "hid-3dmouse"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) override;

private:
    GenericOptions options_;
};

// Normalizes a logical value: centred axes to [-1, 1] with the dead zone, one-sided ones
// (accelerator, brake) to [0, 1].
double normalize_axis(std::int64_t v, std::int64_t lmin, std::int64_t lmax, bool one_sided, double dead_zone);

}  // namespace vergence::devices::hid
