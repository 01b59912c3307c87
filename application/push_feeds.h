// Devices whose reports the run pushes itself, from whatever thread has them (a headset's
// head and controllers, a network tracker's reader thread): a pose stream and a HID gamepad
// fed from queues. Each is a transport like any other, so the hub's drivers read them and a
// recording keeps them (TUM, hid-recorder) as it keeps every device.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "devices/device.h"

namespace vergence::application {

class PoseFeed {
public:
    PoseFeed();
    ~PoseFeed();
    void push(const devices::PoseReading& reading);
    // What the device's status says from now on ("" while all is well).
    void set_status(const std::string& status);
    // A transport reading what is pushed from now on (one per plug of the device).
    devices::Transport transport(const std::string& name) const;

    struct Queue;

private:
    std::shared_ptr<Queue> q_;
};

class HidFeed {
public:
    HidFeed(devices::HidDeviceInfo info, std::vector<std::uint8_t> descriptor);
    ~HidFeed();
    void push(devices::HidReport report);
    // What the device's status says from now on ("" while all is well).
    void set_status(const std::string& status);
    devices::Transport transport() const;
    const devices::HidDeviceInfo& info() const { return info_; }

    struct Queue;

private:
    devices::HidDeviceInfo info_;
    std::vector<std::uint8_t> descriptor_;
    std::shared_ptr<Queue> q_;
};

}  // namespace vergence::application
