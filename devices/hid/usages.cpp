#include "devices/hid/usages.h"

#include <cstdio>

namespace vergence::devices::hid {

std::string channel_name(std::uint32_t u) {
    switch (u) {
        case kX: return "x";
        case kY: return "y";
        case kZ: return "z";
        case kRx: return "rx";
        case kRy: return "ry";
        case kRz: return "rz";
        case kSlider: return "slider";
        case kDial: return "dial";
        case kWheel: return "wheel";
        case kSteering: return "steering";
        case kAccelerator: return "accelerator";
        case kBrake: return "brake";
        default: break;
    }
    const std::uint16_t page = static_cast<std::uint16_t>(u >> 16), id = static_cast<std::uint16_t>(u);
    char buf[32];
    if (page == kPageButton && id) return "button " + std::to_string(id);
    if (page == kPageGame) {
        std::snprintf(buf, sizeof buf, "game 0x%02x", id);
        return buf;
    }
    if (page == kPageConsumer) {
        std::snprintf(buf, sizeof buf, "consumer 0x%03x", id);
        return buf;
    }
    return "";
}

}  // namespace vergence::devices::hid
