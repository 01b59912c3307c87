// The usages the drivers know by name (HID Usage Tables 1.3).
#pragma once

#include <cstdint>
#include <string>

namespace vergence::devices::hid {

constexpr std::uint32_t usage(std::uint16_t page, std::uint16_t id) { return std::uint32_t{page} << 16 | id; }

inline constexpr std::uint16_t kPageGenericDesktop = 0x01, kPageSimulation = 0x02, kPageGame = 0x05, kPageButton = 0x09,
                               kPageConsumer = 0x0C, kPageVendorFirst = 0xFF00;
inline constexpr std::uint32_t kJoystick = usage(kPageGenericDesktop, 0x04),
                               kGamepad = usage(kPageGenericDesktop, 0x05),
                               kMultiAxis = usage(kPageGenericDesktop, 0x08), kX = usage(kPageGenericDesktop, 0x30),
                               kY = usage(kPageGenericDesktop, 0x31), kZ = usage(kPageGenericDesktop, 0x32),
                               kRx = usage(kPageGenericDesktop, 0x33), kRy = usage(kPageGenericDesktop, 0x34),
                               kRz = usage(kPageGenericDesktop, 0x35), kSlider = usage(kPageGenericDesktop, 0x36),
                               kDial = usage(kPageGenericDesktop, 0x37), kWheel = usage(kPageGenericDesktop, 0x38),
                               kHat = usage(kPageGenericDesktop, 0x39), kSteering = usage(kPageSimulation, 0xC8),
                               kAccelerator = usage(kPageSimulation, 0xC4), kBrake = usage(kPageSimulation, 0xC5),
                               kClutch = usage(kPageSimulation, 0xC6), kRudder = usage(kPageSimulation, 0xBA),
                               kThrottle = usage(kPageSimulation, 0xBB);

// Names for dumps, after the HID Usage Tables 1.3: "Generic Desktop", "X", "Button 3",
// "Vendor Usage 0x21". Usages without a name in the table print as page and hex ID.
std::string page_name(std::uint16_t page);
std::string usage_name(std::uint32_t usage);

// The channel name a generic driver gives a usage ("x", "button 3", "steering", "play/pause",
// "consumer 0x0b5"), or "" for usages it does not map.
std::string channel_name(std::uint32_t usage);

}  // namespace vergence::devices::hid
