// The worker's side of the mirror (hub_mirror.h): a source that reports the master's devices
// coming and going, a driver that opens each as a device emitting the master's samples, and
// the map from the master's handles to them.
#include <deque>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "devices/mirror/hub_mirror.h"

namespace vergence::devices::mirror {

namespace {
// The largest ring a driver asks for (a CAN device's): a device the master unbound by hotplug
// had at most that many samples left to drain.
constexpr std::size_t kRingCapacity = 4096;
std::uint64_t handle_key(DeviceHandle h) { return std::uint64_t{h.index} << 32 | h.generation; }
}  // namespace

namespace detail {

class MirrorDevice;

// One device of the master's, from its add to its removal.
struct MirrorEntry {
    MirroredDevice device;
    std::string status;
    std::deque<Sample> queue;  // to emit as the hub reads the device
    bool ending = false;  // the master unbound it after reading it: fail once the queue is out
    bool offered = false;  // reported as added in the next poll
    MirrorDevice* live = nullptr;  // while the hub has it bound
};

struct MirrorState {
    std::unordered_map<std::uint64_t, std::shared_ptr<MirrorEntry>> entries;  // by the master's handle
    std::vector<std::shared_ptr<MirrorEntry>> to_unbind, to_bind;  // the next poll's events
    std::vector<std::shared_ptr<MirrorEntry>> offered;  // reported as added, not yet opened
    std::shared_ptr<MirrorEntry> opening;  // between the source's open() and the driver's
    std::uint64_t dropped = 0;
};

// A device of the master's as the worker's hub has it: its channels and layout, and the
// master's samples.
class MirrorDevice final : public Device {
public:
    explicit MirrorDevice(std::shared_ptr<MirrorEntry> e)
        : Device(e->device.descriptor, e->device.driver, e->device.channels, kRingCapacity), entry_(std::move(e)) {
        set_gamepad(entry_->device.gamepad);
        if (!entry_->status.empty()) set_status(entry_->status);
        entry_->live = this;
    }
    ~MirrorDevice() override { entry_->live = nullptr; }

    // The queued samples, unchanged, up to half the ring: past that the hub drains it.
    Result<bool> read_input(Duration) override {
        if (entry_->queue.empty()) {
            if (entry_->ending) return Error{"unbound on the master"};
            return false;
        }
        while (!entry_->queue.empty() && ring().size() <= ring().capacity() / 2) {
            emit(entry_->queue.front());
            entry_->queue.pop_front();
        }
        return true;
    }

    // Moves the queue into the ring, for the hub to drain as it unbinds the device; false
    // (nothing moved) when it does not fit.
    bool preload() {
        if (entry_->queue.size() > ring().capacity() - ring().size()) return false;
        for (const Sample& s : entry_->queue) emit(s);
        entry_->queue.clear();
        return true;
    }

private:
    std::shared_ptr<MirrorEntry> entry_;
};

}  // namespace detail

namespace {

using detail::MirrorDevice;
using detail::MirrorEntry;
using detail::MirrorState;

class MirrorDriver final : public Driver {
public:
    explicit MirrorDriver(std::shared_ptr<MirrorState> state) : state_(std::move(state)) {}
    std::string_view name() const override { return "mirror"; }

    // A row with every field of each device about to be bound: more specific than any other
    // driver's, so that a worker hub with drivers of its own still binds the mirror's.
    std::vector<ProbeKey> probes() const override {
        std::vector<ProbeKey> keys;
        for (const auto& e : state_->offered) {
            const DeviceDescriptor& d = e->device.descriptor;
            ProbeKey k;
            k.transport = d.transport;
            k.vendor = d.vendor;
            k.product = d.product;
            k.usage_page = d.usage_page;
            k.usage = d.usage;
            k.interface_class = d.interface_class;
            k.interface_subclass = d.interface_subclass;
            k.interface_protocol = d.interface_protocol;
            k.name = d.name;
            keys.push_back(std::move(k));
        }
        return keys;
    }

    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport) override {
        std::shared_ptr<MirrorEntry> e = std::exchange(state_->opening, nullptr);
        if (!e || e->device.descriptor.path != d.path) return Error{"not a mirrored device"};
        return std::unique_ptr<Device>(std::make_unique<MirrorDevice>(std::move(e)));
    }

private:
    std::shared_ptr<MirrorState> state_;
};

}  // namespace

MirrorSource::MirrorSource() : state_(std::make_shared<MirrorState>()) {}
MirrorSource::~MirrorSource() = default;

std::uint64_t MirrorSource::dropped() const { return state_->dropped; }

void MirrorSource::feed(const HubDelta& delta) {
    MirrorState& st = *state_;
    // Devices the hub let go of, or never bound (one whose path a bound device still had).
    std::erase_if(st.entries, [](const auto& e) { return !e.second->live && !e.second->offered; });
    st.offered.clear();

    for (const MirroredDevice& m : delta.added) {
        auto [it, fresh] = st.entries.try_emplace(handle_key(m.handle));
        if (!fresh) continue;  // added twice: the first stands
        it->second = std::make_shared<MirrorEntry>();
        it->second->device = m;
        it->second->offered = true;
        st.to_bind.push_back(it->second);
    }
    const auto entry = [&st](DeviceHandle h) -> MirrorEntry* {
        const auto it = st.entries.find(handle_key(h));
        return it == st.entries.end() ? nullptr : it->second.get();
    };
    for (const auto& [h, status] : delta.statuses) {
        MirrorEntry* e = entry(h);
        if (!e) {
            ++st.dropped;
            continue;
        }
        e->status = status;
        if (e->live) e->live->set_status(status);
    }
    for (const auto& [h, s] : delta.samples) {
        if (MirrorEntry* e = entry(h)) e->queue.push_back(s);
        else ++st.dropped;
    }
    // A device the master unbound in its hotplug step took what its ring held; one that failed
    // while being read (or was bound within the update) is read out, then fails likewise.
    for (DeviceHandle h : delta.removed) {
        const auto it = st.entries.find(handle_key(h));
        if (it == st.entries.end()) continue;
        MirrorEntry& e = *it->second;
        if (e.live && e.live->preload()) st.to_unbind.push_back(it->second);
        else e.ending = true;
    }
}

std::vector<HotplugEvent> MirrorSource::poll(Time) {
    MirrorState& st = *state_;
    std::vector<HotplugEvent> events;
    for (const auto& e : st.to_unbind) events.push_back({HotplugEvent::Kind::removed, e->device.descriptor});
    for (const auto& e : st.to_bind) {
        events.push_back({HotplugEvent::Kind::added, e->device.descriptor});
        e->offered = false;
        st.offered.push_back(e);
    }
    st.to_unbind.clear();
    st.to_bind.clear();
    return events;
}

Result<Transport> MirrorSource::open(const DeviceDescriptor& d) {
    MirrorState& st = *state_;
    for (auto it = st.offered.begin(); it != st.offered.end(); ++it)
        if ((*it)->device.descriptor.path == d.path) {
            st.opening = *it;
            st.offered.erase(it);
            return Transport{};  // the device reads its queue: no transport beneath it
        }
    return Error{"not a mirrored device"};
}

MirrorSource& add_mirror(DeviceHub& hub) {
    if (hub.mode() != DeviceHub::Mode::pumped)
        throw std::invalid_argument("add_mirror: the worker's hub must be pumped (DeviceHub::Mode::pumped)");
    std::unique_ptr<MirrorSource> source(new MirrorSource());
    MirrorSource& s = *source;
    hub.add_driver(std::make_unique<MirrorDriver>(s.state_));
    hub.add_source(std::move(source));
    return s;
}

}  // namespace vergence::devices::mirror
