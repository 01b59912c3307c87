// The master's side of the mirror (hub_mirror.h): what one update of a hub did, from its
// device list and the samples its listener sees.
#include <algorithm>

#include "devices/mirror/hub_mirror.h"

namespace vergence::devices::mirror {

namespace {

DeviceHandle handle_of(const DeviceSummary& d) { return d.handle; }
DeviceHandle handle_of(const std::pair<DeviceHandle, std::string>& known) { return known.first; }

template <class List>
bool lists(const List& list, DeviceHandle h) {
    return std::any_of(list.begin(), list.end(), [h](const auto& e) { return handle_of(e) == h; });
}

MirroredDevice mirrored(const DeviceSummary& d) { return {d.handle, d.descriptor, d.driver, d.channels, d.gamepad}; }

}  // namespace

HubRecorder::HubRecorder(DeviceHub& hub) : hub_(hub) {
    hub_.set_sample_listener([this](DeviceHandle h, const Sample& s) { on_sample(h, s); });
}

HubRecorder::~HubRecorder() { hub_.set_sample_listener(nullptr); }

void HubRecorder::on_sample(DeviceHandle h, const Sample& s) {
    samples_.emplace_back(h, s);
    if (lists(known_, h) || lists(seen_, h)) return;
    // A device bound since the last take: what it is, while the hub still has it (one that
    // fails in this update is gone by take(), but the hub drains it before letting it go).
    for (DeviceSummary& d : hub_.devices())
        if (d.handle == h) {
            seen_.push_back(std::move(d));
            return;
        }
}

HubDelta HubRecorder::take() {
    HubDelta delta;
    const std::vector<DeviceSummary> now = hub_.devices();
    for (const auto& [h, status] : known_)
        if (!lists(now, h)) delta.removed.push_back(h);
    std::vector<const DeviceSummary*> added;
    for (const DeviceSummary& d : now)
        if (!lists(known_, d.handle)) added.push_back(&d);
    // Those that came and went within the update: bound, then unbound when a read failed.
    for (const DeviceSummary& d : seen_)
        if (!lists(now, d.handle)) {
            added.push_back(&d);
            delta.removed.push_back(d.handle);
        }
    // The hub binds into the lowest free slot, so slot order is the order it bound them in
    // (unless a device went between two binds of one update and freed a lower slot).
    std::stable_sort(added.begin(), added.end(),
                     [](const DeviceSummary* a, const DeviceSummary* b) { return a->handle.index < b->handle.index; });
    for (const DeviceSummary* d : added) {
        delta.added.push_back(mirrored(*d));
        if (!d->status.empty()) delta.statuses.emplace_back(d->handle, d->status);
    }
    for (const auto& [h, status] : known_)
        for (const DeviceSummary& d : now)
            if (d.handle == h && d.status != status) delta.statuses.emplace_back(h, d.status);

    known_.clear();
    for (const DeviceSummary& d : now) known_.emplace_back(d.handle, d.status);
    seen_.clear();
    delta.samples = std::move(samples_);
    samples_.clear();
    return delta;
}

}  // namespace vergence::devices::mirror
