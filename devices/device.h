// The device model: what a device is (its descriptor), what reaches it (a transport), what
// makes sense of it (a driver, chosen through the hub's probe table), and what it produces
// (samples on channels, pushed into its ring by whichever thread reads it).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "devices/can_transport.h"
#include "devices/gamepad.h"
#include "devices/hid_transport.h"
#include "devices/pose_stream.h"
#include "devices/sample.h"
#include "devices/spsc_ring.h"
#include "devices/usb_transport.h"

namespace vergence::devices {

enum class TransportKind : std::uint8_t { hid, usb, can, pose };
std::string_view transport_kind_name(TransportKind k);

// What enumeration and hotplug report about a device, before any driver has it.
struct DeviceDescriptor {
    std::string path;  // bus path: /dev/hidraw3, vcan0, sim:controller, replay:DIR/head.tum
    std::string serial;
    std::string name;
    std::string role;  // what the application uses it for: "head", "controller" (may be empty)
    std::string source;  // the DeviceSource that found it
    TransportKind transport = TransportKind::hid;
    std::uint16_t bus = 0;  // HID: Linux BUS_* type
    std::uint16_t vendor = 0, product = 0;
    std::uint16_t usage_page = 0, usage = 0;  // HID: the top-level application collection
    // USB: the interface a driver would claim (class, subclass, protocol, number).
    std::uint8_t interface_class = 0, interface_subclass = 0, interface_protocol = 0, interface_number = 0;
};

// The one transport a device is reached through (exactly one member is set).
struct Transport {
    std::unique_ptr<HidTransport> hid;
    std::unique_ptr<UsbTransport> usb;
    std::unique_ptr<CanTransport> can;
    std::unique_ptr<PoseStream> pose;
    TransportKind kind() const;
};

// One opened device, owned by the hub. read_input() runs on the device's reader thread (or,
// with a virtual clock, on the frame loop's thread); it parses what the transport delivers
// and emits samples into the ring.
class Device {
public:
    Device(DeviceDescriptor descriptor, std::string driver, std::vector<ChannelInfo> channels,
           std::size_t ring_capacity = 1024);
    virtual ~Device() = default;
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    const DeviceDescriptor& descriptor() const { return descriptor_; }
    const std::string& driver() const { return driver_; }
    const std::vector<ChannelInfo>& channels() const { return channels_; }
    // Which channels the standard gamepad controls are read from (empty: not a gamepad).
    const GamepadLayout& gamepad() const { return gamepad_; }

    // Reads and parses one batch of input, waiting at most `timeout` for it. True when input
    // came, false on timeout, an error when the device is gone.
    virtual Result<bool> read_input(Duration timeout) = 0;

    // Outputs the device takes (rumble, LEDs), and setting one; called from the frame loop's
    // thread while the reader thread reads. Devices without outputs refuse.
    virtual std::vector<ChannelInfo> outputs() const { return {}; }
    virtual Status set_output(std::string_view name, double value);

    SpscRing<Sample>& ring() { return ring_; }
    std::uint64_t emitted() const { return emitted_.load(std::memory_order_relaxed); }
    // What the driver noticed and worked around (a calibration it could not read), one line
    // each, taken by the hub into its messages.
    std::vector<std::string> take_warnings();
    void warn(std::string message);  // from the driver, on any thread
    // The device's condition: empty while all is well, otherwise one word or phrase that
    // says what is wrong ("stale: ...", "bus-off"). A change is also reported as a warning.
    void set_status(std::string status);
    std::string status() const;

protected:
    // Pushes a sample (counting it, or counting the overflow when the ring is full).
    void emit(const Sample& s);
    // An axis or button value, emitted only when it differs from the channel's last one
    // (or always, for relative axes whose every report counts).
    void emit_value(std::uint16_t channel, double v, Time arrival, bool always = false);
    int channel_index(std::string_view name) const;  // -1 when absent
    // Publishes the driver's gamepad table (devices/gamepad.h), resolved against channels().
    void set_gamepad(std::span<const GamepadBinding> table) { gamepad_ = GamepadLayout(table, channels_); }
    // Publishes a layout resolved elsewhere (a mirrored device takes its master's).
    void set_gamepad(const GamepadLayout& layout) { gamepad_ = layout; }

private:
    DeviceDescriptor descriptor_;
    std::string driver_;
    std::vector<ChannelInfo> channels_;
    GamepadLayout gamepad_;
    SpscRing<Sample> ring_;
    std::atomic<std::uint64_t> emitted_{0};
    std::vector<double> last_values_;  // emit_value's, NaN until the first
    mutable std::mutex warnings_mutex_;
    std::vector<std::string> warnings_;
    std::string status_;
};

// A raw-channel sample of a transport frame (cut at kMaxRawBytes and flagged when longer).
Sample raw_sample(std::uint16_t channel, Time arrival, std::span<const std::uint8_t> bytes);

// One row of the probe table: which descriptors a driver takes. Unset fields match anything;
// among matching rows the most specific wins.
struct ProbeKey {
    TransportKind transport = TransportKind::hid;
    std::optional<std::uint16_t> vendor, product, usage_page, usage;
    std::optional<std::uint8_t> interface_class, interface_subclass, interface_protocol;  // USB
    std::optional<std::string> name;  // the descriptor's name (CAN devices, described by the user)
    bool matches(const DeviceDescriptor& d) const;
    int specificity() const;
};

class Driver {
public:
    virtual ~Driver() = default;
    virtual std::string_view name() const = 0;
    virtual std::vector<ProbeKey> probes() const = 0;
    virtual Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) = 0;
};

struct HotplugEvent {
    enum class Kind { added, removed } kind = Kind::added;
    DeviceDescriptor device;
};

// Finds devices and reports them coming and going: a simulated bus, a recorded session, a
// udev monitor. The first poll reports every device already present as added.
class DeviceSource {
public:
    virtual ~DeviceSource() = default;
    virtual std::string_view name() const = 0;
    virtual std::vector<HotplugEvent> poll(Time now) = 0;
    virtual Result<Transport> open(const DeviceDescriptor& d) = 0;
};

// Sees every transport the hub opens before a driver gets it; the recorder wraps them.
class TransportTap {
public:
    virtual ~TransportTap() = default;
    virtual Transport wrap(const DeviceDescriptor& d, Transport t) = 0;
};

}  // namespace vergence::devices
