// A source of simulated devices for the hub: each entry is a descriptor and a way to open
// its transport. Devices can be plugged and unplugged at run time, as a hotplug test or a
// user at the keyboard would.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "devices/device.h"

namespace vergence::sims {

class SimulatedSource final : public devices::DeviceSource {
public:
    using Opener = std::function<Result<devices::Transport>()>;

    std::string_view name() const override { return "sim"; }
    // Adds a device, plugged in unless `plugged` is false. Its descriptor's path names it.
    void add(devices::DeviceDescriptor d, Opener open, bool plugged = true);
    void plug(const std::string& path);
    void unplug(const std::string& path);

    std::vector<devices::HotplugEvent> poll(Time now) override;
    Result<devices::Transport> open(const devices::DeviceDescriptor& d) override;

private:
    struct Entry {
        devices::DeviceDescriptor descriptor;
        Opener open;
        bool plugged = false;
    };
    Entry* find(const std::string& path);
    std::vector<Entry> entries_;
    std::vector<devices::HotplugEvent> pending_;
};

}  // namespace vergence::sims
