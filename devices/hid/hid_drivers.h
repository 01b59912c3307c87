// Every HID driver, for a hub to register: the generic controller, 3D mouse, DualShock 4,
// DualSense and DK2-style tracker drivers. The probe table picks the most specific one for a
// device (vendor and product before usage page and usage).
#pragma once

#include <memory>
#include <vector>

#include "devices/device.h"

namespace vergence::devices::hid {

std::vector<std::unique_ptr<Driver>> hid_drivers();

}  // namespace vergence::devices::hid
