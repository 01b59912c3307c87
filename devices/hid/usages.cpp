#include "devices/hid/usages.h"

#include <cctype>
#include <cstdio>
#include <utility>

namespace vergence::devices::hid {
namespace {

struct Named {
    std::uint32_t usage;
    const char* name;
};

// HID Usage Tables 1.3: the pages and usages that game controllers, 3D mice and trackers use.
constexpr Named kUsageNames[] = {
    {0x010001, "Pointer"},
    {0x010002, "Mouse"},
    {0x010004, "Joystick"},
    {0x010005, "Gamepad"},
    {0x010006, "Keyboard"},
    {0x010007, "Keypad"},
    {0x010008, "Multi-axis Controller"},
    {0x010030, "X"},
    {0x010031, "Y"},
    {0x010032, "Z"},
    {0x010033, "Rx"},
    {0x010034, "Ry"},
    {0x010035, "Rz"},
    {0x010036, "Slider"},
    {0x010037, "Dial"},
    {0x010038, "Wheel"},
    {0x010039, "Hat Switch"},
    {0x01003A, "Counted Buffer"},
    {0x01003B, "Byte Count"},
    {0x01003D, "Start"},
    {0x01003E, "Select"},
    {0x010040, "Vx"},
    {0x010041, "Vy"},
    {0x010042, "Vz"},
    {0x010043, "Vbrx"},
    {0x010044, "Vbry"},
    {0x010045, "Vbrz"},
    {0x010046, "Vno"},
    {0x010080, "System Control"},
    {0x010090, "D-pad Up"},
    {0x010091, "D-pad Down"},
    {0x010092, "D-pad Right"},
    {0x010093, "D-pad Left"},
    {0x0200BA, "Rudder"},
    {0x0200BB, "Throttle"},
    {0x0200C4, "Accelerator"},
    {0x0200C5, "Brake"},
    {0x0200C6, "Clutch"},
    {0x0200C8, "Steering"},
    {0x050001, "3D Game Controller"},
    {0x050020, "Point of View"},
    {0x050021, "Turn Right/Left"},
    {0x050022, "Pitch Forward/Backward"},
    {0x050023, "Roll Right/Left"},
    {0x050024, "Move Right/Left"},
    {0x050025, "Move Forward/Backward"},
    {0x050026, "Move Up/Down"},
    {0x050027, "Lean Right/Left"},
    {0x050028, "Lean Forward/Backward"},
    {0x080001, "Num Lock"},
    {0x080002, "Caps Lock"},
    {0x080003, "Scroll Lock"},
    {0x0C0001, "Consumer Control"},
    {0x0C00B0, "Play"},
    {0x0C00B1, "Pause"},
    {0x0C00B5, "Scan Next Track"},
    {0x0C00B6, "Scan Previous Track"},
    {0x0C00B7, "Stop"},
    {0x0C00CD, "Play/Pause"},
    {0x0C00E2, "Mute"},
    {0x0C00E9, "Volume Increment"},
    {0x0C00EA, "Volume Decrement"},
    {0x0C0223, "AC Home"},
    {0x0C0224, "AC Back"},
};

constexpr std::pair<std::uint16_t, const char*> kPageNames[] = {
    {0x01, "Generic Desktop"},
    {0x02, "Simulation Controls"},
    {0x03, "VR Controls"},
    {0x04, "Sport Controls"},
    {0x05, "Game Controls"},
    {0x06, "Generic Device Controls"},
    {0x07, "Keyboard/Keypad"},
    {0x08, "LED"},
    {0x09, "Button"},
    {0x0A, "Ordinal"},
    {0x0B, "Telephony"},
    {0x0C, "Consumer"},
    {0x0D, "Digitizers"},
    {0x0E, "Haptics"},
    {0x0F, "Physical Input Device"},
    {0x14, "Auxiliary Display"},
    {0x20, "Sensors"},
    {0x59, "Lighting And Illumination"},
    {0x84, "Power Device"},
    {0x85, "Battery System"},
};

std::string hex(const char* format, unsigned v) {
    char buf[48];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

}  // namespace

std::string page_name(std::uint16_t page) {
    for (const auto& [p, name] : kPageNames)
        if (p == page) return name;
    if (page >= kPageVendorFirst) return hex("Vendor Defined Page 0x%04X", page);
    return hex("Usage Page 0x%04X", page);
}

std::string usage_name(std::uint32_t u) {
    for (const Named& n : kUsageNames)
        if (n.usage == u) return n.name;
    const auto page = static_cast<std::uint16_t>(u >> 16);
    const unsigned id = u & 0xFFFF;
    if (page == kPageButton) return id ? "Button " + std::to_string(id) : "No Button Pressed";
    if (page == 0x0A) return "Instance " + std::to_string(id);
    if (page >= kPageVendorFirst) return hex("Vendor Usage 0x%02x", id);
    return page_name(page) + hex(" 0x%02x", id);
}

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
        case kClutch: return "clutch";
        case kRudder: return "rudder";
        case kThrottle: return "throttle";
        default: break;
    }
    const std::uint16_t page = static_cast<std::uint16_t>(u >> 16), id = static_cast<std::uint16_t>(u);
    if (page == kPageButton && id) return "button " + std::to_string(id);
    if (page != kPageGame && page != kPageConsumer) return "";
    for (const Named& n : kUsageNames) {
        if (n.usage != u) continue;
        std::string name = n.name;
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return name;
    }
    return hex(page == kPageGame ? "game 0x%02x" : "consumer 0x%03x", id);
}

}  // namespace vergence::devices::hid
