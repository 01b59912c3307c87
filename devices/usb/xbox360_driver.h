// The wired Xbox 360 controller protocol over USB (interface class 0xFF, subclass 0x5D,
// protocol 0x01; Microsoft's 045e:028e and the many pads that copy it), after the Linux
// kernel's drivers/input/joystick/xpad.c: 20-byte reports on the interrupt IN endpoint,
// LED and rumble commands on the interrupt OUT endpoint. Read with asynchronous transfers
// (two IN transfers always in flight) through UsbTransport, so libusb, a simulated device or
// a recorded session drive it alike.
//
// Channels: "left x", "left y", "right x", "right y" (-1..1, y down as for the HID pads),
// "lt", "rt" (0..1), "hat x", "hat y" (the d-pad; north is y = -1), buttons "a", "b", "x",
// "y", "lb", "rb", "back", "start", "guide", "ls", "rs", and the raw "report".
// Outputs: "rumble strong", "rumble weak" (0..1, the left and right motors) and "led"
// (xpad.c's LED commands 0..15: 0 off, 6..9 one quadrant on, 10 rotate, ...). The driver
// lights quadrant 1 (command 2, "blink, then on") when it opens the pad, as xpad does.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "devices/device.h"

namespace vergence::devices::usb {

inline constexpr std::uint16_t kMicrosoftVendor = 0x045e, kXbox360Controller = 0x028e;

struct Xbox360Input {
    std::int16_t lx = 0, ly = 0, rx = 0, ry = 0;  // as sent: y positive up
    std::uint8_t lt = 0, rt = 0;
    std::uint8_t buttons_lo = 0, buttons_hi = 0;  // report bytes 2 and 3
};

// A 20-byte input report (type 0x00, length 0x14); nullopt for other messages.
std::optional<Xbox360Input> parse_xbox360_report(std::span<const std::uint8_t> report);
// The OUT reports: rumble (00 08 00 strong weak 00 00 00) and LED (01 03 command).
std::vector<std::uint8_t> xbox360_rumble(std::uint8_t strong, std::uint8_t weak);
std::vector<std::uint8_t> xbox360_led(std::uint8_t command);

class Xbox360Driver final : public Driver {
public:
    std::string_view name() const override { return "xbox360"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) override;
};

}  // namespace vergence::devices::usb
