#include "devices/device.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace vergence::devices {

std::string_view channel_kind_name(ChannelKind k) {
    switch (k) {
        case ChannelKind::pose: return "pose";
        case ChannelKind::button: return "button";
        case ChannelKind::axis: return "axis";
        case ChannelKind::imu: return "imu";
        case ChannelKind::raw: return "raw";
    }
    return "?";
}

std::string_view transport_kind_name(TransportKind k) {
    switch (k) {
        case TransportKind::hid: return "hid";
        case TransportKind::usb: return "usb";
        case TransportKind::can: return "can";
        case TransportKind::pose: return "pose";
    }
    return "?";
}

TransportKind Transport::kind() const {
    if (usb) return TransportKind::usb;
    if (can) return TransportKind::can;
    if (pose) return TransportKind::pose;
    return TransportKind::hid;
}

Device::Device(DeviceDescriptor descriptor, std::string driver, std::vector<ChannelInfo> channels,
               std::size_t ring_capacity)
    : descriptor_(std::move(descriptor)), driver_(std::move(driver)), channels_(std::move(channels)),
      ring_(ring_capacity) {}

Sample raw_sample(std::uint16_t channel, Time arrival, std::span<const std::uint8_t> bytes) {
    Sample s;
    s.kind = ChannelKind::raw;
    s.channel = channel;
    s.arrival = arrival;
    s.raw.size = static_cast<std::uint16_t>(std::min(bytes.size(), kMaxRawBytes));
    s.raw.truncated = bytes.size() > kMaxRawBytes;
    std::copy_n(bytes.begin(), s.raw.size, s.raw.bytes.begin());
    return s;
}

void Device::emit(const Sample& s) {
    if (ring_.push(s)) emitted_.fetch_add(1, std::memory_order_relaxed);
}

void Device::emit_value(std::uint16_t channel, double v, Time arrival, bool always) {
    if (last_values_.size() != channels_.size()) last_values_.assign(channels_.size(), std::nan(""));
    if (!always && last_values_[channel] == v) return;
    last_values_[channel] = v;
    Sample s;
    s.kind = channels_[channel].kind;
    s.channel = channel;
    s.arrival = arrival;
    s.value = v;
    emit(s);
}

Status Device::set_output(std::string_view name, double) {
    return Error{descriptor_.path + ": " + driver_ + " has no output '" + std::string(name) + "'"};
}

void Device::warn(std::string message) {
    std::lock_guard lock(warnings_mutex_);
    warnings_.push_back(std::move(message));
}

void Device::set_status(std::string status) {
    std::lock_guard lock(warnings_mutex_);
    if (status == status_) return;
    warnings_.push_back(status.empty() ? "recovered (was " + status_ + ")" : status);
    status_ = std::move(status);
}

std::string Device::status() const {
    std::lock_guard lock(warnings_mutex_);
    return status_;
}

std::vector<std::string> Device::take_warnings() {
    std::lock_guard lock(warnings_mutex_);
    return std::exchange(warnings_, {});
}

int Device::channel_index(std::string_view name) const {
    for (std::size_t i = 0; i < channels_.size(); ++i)
        if (channels_[i].name == name) return static_cast<int>(i);
    return -1;
}

bool ProbeKey::matches(const DeviceDescriptor& d) const {
    return d.transport == transport && (!vendor || *vendor == d.vendor) && (!product || *product == d.product) &&
           (!usage_page || *usage_page == d.usage_page) && (!usage || *usage == d.usage) &&
           (!interface_class || *interface_class == d.interface_class) &&
           (!interface_subclass || *interface_subclass == d.interface_subclass) &&
           (!interface_protocol || *interface_protocol == d.interface_protocol) && (!name || *name == d.name);
}

int ProbeKey::specificity() const {
    return (vendor ? 8 : 0) + (product ? 4 : 0) + (usage_page ? 2 : 0) + (usage ? 1 : 0) + (interface_class ? 2 : 0) +
           (interface_subclass ? 1 : 0) + (interface_protocol ? 1 : 0) + (name ? 16 : 0);
}

}  // namespace vergence::devices
