#include "sims/devices/simulated_source.h"

namespace vergence::sims {

void SimulatedSource::add(devices::DeviceDescriptor d, Opener open, bool plugged) {
    d.source = "sim";
    entries_.push_back({d, std::move(open), false});
    if (plugged) plug(d.path);
}

SimulatedSource::Entry* SimulatedSource::find(const std::string& path) {
    for (auto& e : entries_)
        if (e.descriptor.path == path) return &e;
    return nullptr;
}

void SimulatedSource::plug(const std::string& path) {
    Entry* e = find(path);
    if (!e || e->plugged) return;
    e->plugged = true;
    pending_.push_back({devices::HotplugEvent::Kind::added, e->descriptor});
}

void SimulatedSource::unplug(const std::string& path) {
    Entry* e = find(path);
    if (!e || !e->plugged) return;
    e->plugged = false;
    pending_.push_back({devices::HotplugEvent::Kind::removed, e->descriptor});
}

std::vector<devices::HotplugEvent> SimulatedSource::poll(Time) {
    std::vector<devices::HotplugEvent> out;
    out.swap(pending_);
    return out;
}

Result<devices::Transport> SimulatedSource::open(const devices::DeviceDescriptor& d) {
    Entry* e = find(d.path);
    if (!e || !e->plugged) return Error{"not plugged in"};
    return e->open();
}

}  // namespace vergence::sims
