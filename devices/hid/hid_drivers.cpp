#include "devices/hid/hid_drivers.h"

#include "devices/hid/dk2_driver.h"
#include "devices/hid/generic_driver.h"
#include "devices/hid/sony_driver.h"

namespace vergence::devices::hid {

std::vector<std::unique_ptr<Driver>> hid_drivers() {
    std::vector<std::unique_ptr<Driver>> d;
    d.push_back(std::make_unique<GenericDriver>());
    d.push_back(std::make_unique<MultiAxisDriver>());
    d.push_back(std::make_unique<DualShock4Driver>());
    d.push_back(std::make_unique<DualSenseDriver>());
    d.push_back(std::make_unique<Dk2Driver>());
    return d;
}

}  // namespace vergence::devices::hid
