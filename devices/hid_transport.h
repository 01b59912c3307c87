// How HID drivers reach a device: input reports in, output and feature reports out, and the
// report descriptor. hidapi implements it for hardware; sims/ and devices/replay/ for
// simulated and recorded devices. Drivers never know which one feeds them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/result.h"
#include "base/time.h"

namespace vergence::devices {

struct HidDeviceInfo {
    std::string path;  // /dev/hidraw3, sim:controller, replay:DIR/controller.hid
    std::string name;  // the device's product string (hid-recorder's N: line)
    std::string phys;  // physical path (P: line), may be empty
    std::string serial;
    std::uint16_t bus = 3;  // Linux BUS_* type: 3 USB, 5 Bluetooth, 6 virtual
    std::uint16_t vendor = 0, product = 0;
};

struct HidReport {
    Time arrival = 0;  // when the transport received it, runtime timeline
    std::vector<std::uint8_t> data;  // as hidraw delivers it: report ID first when numbered
};

class HidTransport {
public:
    virtual ~HidTransport() = default;
    virtual const HidDeviceInfo& info() const = 0;
    virtual Result<std::vector<std::uint8_t>> report_descriptor() = 0;
    // The next input report, waiting at most `timeout`; nullopt when none came in time. An
    // error means the device is gone.
    virtual Result<std::optional<HidReport>> read(Duration timeout) = 0;
    // An output report; byte 0 is the report ID (0 when the device has none).
    virtual Status write(std::span<const std::uint8_t> report) = 0;
    // Feature reports, report ID in byte 0 both ways.
    virtual Result<std::vector<std::uint8_t>> get_feature(std::uint8_t report_id, std::size_t length) = 0;
    virtual Status set_feature(std::span<const std::uint8_t> report) = 0;
    // The transport's condition as the device's status: empty while all is well (a network
    // controller's "skipping malformed reports").
    virtual std::string status() const { return {}; }
};

}  // namespace vergence::devices
