#include "devices/hub.h"

#include <algorithm>

namespace vergence::devices {

namespace {
constexpr Duration kReadTimeout = 100 * kNanosPerMilli;  // bounds how long an unplug waits for a reader
constexpr int kMaxPumpPerUpdate = 1 << 20;  // a runaway device cannot hang update()
}  // namespace

bool DeviceMatch::matches(const DeviceDescriptor& d) const {
    return (path.empty() || path == d.path) && (serial.empty() || serial == d.serial) &&
           (role.empty() || role == d.role);
}

// ---- DeviceProxy --------------------------------------------------------------------------

void DeviceProxy::bind(DeviceHandle h, const DeviceDescriptor& d, const std::vector<ChannelInfo>& channels,
                       const GamepadLayout& gamepad) {
    handle_ = h;
    connected_ = true;
    ++binds_;
    descriptor_ = d;
    gamepad_ = gamepad;
    // A device that comes back with the same channels keeps its history and last values.
    const bool same =
        channels.size() == channels_.size() &&
        std::equal(channels.begin(), channels.end(), channels_.begin(),
                   [](const ChannelInfo& a, const ChannelInfo& b) { return a.kind == b.kind && a.name == b.name; });
    if (same) return;
    channels_ = channels;
    last_.assign(channels.size(), std::nullopt);
    histories_.clear();
    histories_.resize(channels.size());
    for (std::size_t i = 0; i < channels.size(); ++i)
        if (channels[i].kind == ChannelKind::pose) histories_[i] = std::make_unique<PoseHistory>();
}

void DeviceProxy::apply(const Sample& s) {
    if (s.channel >= last_.size()) return;
    last_[s.channel] = s;
    if (auto& h = histories_[s.channel]) h->add(s.device_time != kNoDeviceTime ? s.device_time : s.arrival, s.pose);
}

int DeviceProxy::index_of(std::string_view channel) const {
    for (std::size_t i = 0; i < channels_.size(); ++i)
        if (channels_[i].name == channel) return static_cast<int>(i);
    return -1;
}

std::optional<Sample> DeviceProxy::last_at(int i) const {
    return i < 0 || static_cast<std::size_t>(i) >= last_.size() ? std::nullopt : last_[static_cast<std::size_t>(i)];
}

std::optional<Sample> DeviceProxy::last(std::string_view channel) const { return last_at(index_of(channel)); }

std::optional<double> DeviceProxy::axis(std::string_view channel) const {
    const auto s = last(channel);
    return s ? std::optional<double>(s->value) : std::nullopt;
}

bool DeviceProxy::button(std::string_view channel) const {
    // Only a button channel is a button: an Xbox pad's button "y" must not be read from a
    // gamepad's axis "y".
    const int i = index_of(channel);
    if (i < 0 || channels_[static_cast<std::size_t>(i)].kind != ChannelKind::button) return false;
    const auto& s = last_[static_cast<std::size_t>(i)];
    return s && s->value != 0;
}

std::optional<Sample> DeviceProxy::last(GamepadButton b) const { return last_at(gamepad_.button(b).channel); }

std::optional<Sample> DeviceProxy::last(GamepadAxis a) const { return last_at(gamepad_.axis(a).channel); }

bool DeviceProxy::pressed(GamepadButton b) const {
    const auto s = last(b);
    return s && GamepadLayout::pressed(gamepad_.button(b), s->value);
}

double DeviceProxy::value(GamepadAxis a) const {
    const auto s = last(a);
    return s ? GamepadLayout::value(gamepad_.axis(a), s->value) : 0;
}

const PoseHistory* DeviceProxy::poses(std::string_view channel) const {
    for (std::size_t i = 0; i < channels_.size(); ++i)
        if (channels_[i].kind == ChannelKind::pose && (channel.empty() || channels_[i].name == channel))
            return histories_[i].get();
    return nullptr;
}

// ---- DeviceHub ----------------------------------------------------------------------------

DeviceHub::DeviceHub(Clock& clock, Mode mode) : clock_(clock), mode_(mode) {}

DeviceHub::~DeviceHub() {
    // The listener's owner may be going too (a member declared after the hub): the last
    // samples drained while the devices close are not handed out.
    listener_ = nullptr;
    for (std::uint32_t i = 0; i < slots_.size(); ++i)
        if (slots_[i]->device) unbind(i, "");
}

void DeviceHub::add_driver(std::unique_ptr<Driver> driver) { drivers_.push_back(std::move(driver)); }
void DeviceHub::add_source(std::unique_ptr<DeviceSource> source) { sources_.push_back(std::move(source)); }

Driver* DeviceHub::driver_for(const DeviceDescriptor& d) const {
    Driver* best = nullptr;
    int best_score = -1;
    for (const auto& drv : drivers_)
        for (const ProbeKey& k : drv->probes())
            if (k.matches(d) && k.specificity() > best_score) {
                best = drv.get();
                best_score = k.specificity();
            }
    return best;
}

std::optional<std::uint32_t> DeviceHub::find(const DeviceDescriptor& d) const {
    for (std::uint32_t i = 0; i < slots_.size(); ++i)
        if (slots_[i]->device && slots_[i]->device->descriptor().path == d.path) return i;
    return std::nullopt;
}

void DeviceHub::bind(DeviceSource* source, const DeviceDescriptor& d) {
    if (find(d)) return;  // already bound
    Driver* drv = driver_for(d);
    if (!drv) {
        messages_.push_back(d.path + ": no driver for " + std::string(transport_kind_name(d.transport)) + " device " +
                            d.name);
        return;
    }
    auto transport = source->open(d);
    if (!transport) {
        messages_.push_back(d.path + ": " + transport.error().message);
        return;
    }
    Transport t = std::move(*transport);
    if (tap_) t = tap_->wrap(d, std::move(t));
    auto device = drv->open(d, std::move(t));
    if (!device) {
        messages_.push_back(d.path + ": " + std::string(drv->name()) + ": " + device.error().message);
        return;
    }
    // Reuse a free slot (its generation moves on) or add one.
    std::uint32_t index = 0;
    while (index < slots_.size() && slots_[index]->device) ++index;
    if (index == slots_.size()) slots_.push_back(std::make_unique<Slot>());
    Slot& slot = *slots_[index];
    slot.device = std::move(*device);
    slot.source = source;
    slot.last.assign(slot.device->channels().size(), std::nullopt);
    slot.stop = false;
    slot.gone = false;
    slot.error.reset();
    const DeviceHandle handle{index, slot.generation};
    for (DeviceProxy& p : proxies_)
        if (!p.connected() && p.match().matches(slot.device->descriptor()))
            p.bind(handle, slot.device->descriptor(), slot.device->channels(), slot.device->gamepad());
    if (mode_ == Mode::threaded) {
        slot.reader = std::thread([&slot] {
            while (!slot.stop.load(std::memory_order_acquire)) {
                auto r = slot.device->read_input(kReadTimeout);
                if (!r) {
                    std::lock_guard lock(slot.error_mutex);
                    slot.error = r.error().message;
                    slot.gone.store(true, std::memory_order_release);
                    return;
                }
            }
        });
    }
}

void DeviceHub::unbind(std::uint32_t index, const std::string& why) {
    Slot& slot = *slots_[index];
    slot.stop.store(true, std::memory_order_release);
    if (slot.reader.joinable()) slot.reader.join();
    drain(slot, index);  // what was read before it went
    const DeviceHandle handle{index, slot.generation};
    for (DeviceProxy& p : proxies_)
        if (p.connected() && p.handle() == handle) p.connected_ = false;
    if (!why.empty()) messages_.push_back(slot.device->descriptor().path + ": " + why);
    gone_overflows_ += slot.device->ring().overflows();
    slot.device.reset();
    slot.last.clear();
    ++slot.generation;
}

void DeviceHub::drain(Slot& slot, std::uint32_t index) {
    for (std::string& w : slot.device->take_warnings()) messages_.push_back(slot.device->descriptor().path + ": " + w);
    const DeviceHandle handle{index, slot.generation};
    const std::string status = slot.device->status();
    for (DeviceProxy& p : proxies_)
        if (p.connected() && p.handle() == handle) p.status_ = status;
    Sample s;
    while (slot.device->ring().pop(s)) {
        if (s.channel < slot.last.size()) slot.last[s.channel] = s;
        if (listener_) listener_(handle, s);
        for (DeviceProxy& p : proxies_)
            if (p.connected() && p.handle() == handle) p.apply(s);
    }
}

void DeviceHub::update(Time now) {
    // Hotplug: removals first, so that a device that went and came back rebinds.
    for (auto& src : sources_) {
        for (const HotplugEvent& e : src->poll(now)) {
            if (e.kind == HotplugEvent::Kind::removed) {
                if (auto i = find(e.device)) unbind(*i, "removed");
            } else {
                bind(src.get(), e.device);
            }
        }
    }
    for (std::uint32_t i = 0; i < slots_.size(); ++i) {
        Slot& slot = *slots_[i];
        if (!slot.device) continue;
        if (mode_ == Mode::pumped) {
            for (int n = 0; n < kMaxPumpPerUpdate; ++n) {
                auto r = slot.device->read_input(0);
                if (!r) {
                    slot.error = r.error().message;
                    slot.gone = true;
                    break;
                }
                if (!*r) break;
                // Keep room: a long gap between updates must not overflow the ring.
                if (slot.device->ring().size() > slot.device->ring().capacity() / 2) drain(slot, i);
            }
        }
        if (slot.gone.load(std::memory_order_acquire)) {
            std::string why;
            {
                std::lock_guard lock(slot.error_mutex);
                why = slot.error.value_or("gone");
            }
            unbind(i, why);
            continue;
        }
        drain(slot, i);
    }
}

std::vector<DeviceSummary> DeviceHub::devices() const {
    std::vector<DeviceSummary> out;
    for (std::uint32_t i = 0; i < slots_.size(); ++i) {
        const Slot& slot = *slots_[i];
        if (!slot.device) continue;
        out.push_back({DeviceHandle{i, slot.generation}, slot.device->descriptor(), slot.device->driver(),
                       slot.device->channels(), slot.device->emitted(), slot.device->ring().overflows(),
                       slot.device->status(), slot.device->gamepad()});
    }
    return out;
}

bool DeviceHub::is_stale(DeviceHandle h) const {
    return h.index >= slots_.size() || !slots_[h.index]->device || slots_[h.index]->generation != h.generation;
}

const std::vector<std::optional<Sample>>* DeviceHub::channel_state(DeviceHandle h) const {
    return is_stale(h) ? nullptr : &slots_[h.index]->last;
}

DeviceProxy& DeviceHub::proxy(const DeviceMatch& m) {
    DeviceProxy& p = proxies_.emplace_back(m);
    for (std::uint32_t i = 0; i < slots_.size(); ++i) {
        const Slot& slot = *slots_[i];
        if (slot.device && m.matches(slot.device->descriptor())) {
            p.bind({i, slot.generation}, slot.device->descriptor(), slot.device->channels(), slot.device->gamepad());
            break;
        }
    }
    return p;
}

std::uint64_t DeviceHub::overflows() const {
    std::uint64_t n = gone_overflows_;
    for (const auto& slot : slots_)
        if (slot->device) n += slot->device->ring().overflows();
    return n;
}

Status DeviceHub::set_output(DeviceHandle h, std::string_view name, double value) {
    if (is_stale(h)) return Error{"the device is gone"};
    return slots_[h.index]->device->set_output(name, value);
}

std::vector<std::string> DeviceHub::take_messages() {
    std::vector<std::string> out;
    out.swap(messages_);
    return out;
}

}  // namespace vergence::devices
