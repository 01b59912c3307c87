// The device hub: drivers register with a probe table, sources report devices coming and
// going, and the hub binds each device to the most specific driver, reads it (a reader
// thread per device, or with a virtual clock on the caller's thread), and drains the
// samples into channel state and proxies once per frame.
//
// Application code holds DeviceHandles ({index, generation}: a handle kept after an unplug
// is detected as stale, never dereferenced) or DeviceProxies, which keep the last values,
// flagged disconnected, while a device is away and rebind when it returns (matched by bus
// path, serial or role).
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.h"
#include "devices/device.h"
#include "devices/pose_history.h"

namespace vergence::devices {

struct DeviceHandle {
    std::uint32_t index = UINT32_MAX;
    std::uint32_t generation = 0;
    bool operator==(const DeviceHandle&) const = default;
};

// Which device a proxy wants: every field that is set must match.
struct DeviceMatch {
    std::string path, serial, role;
    bool matches(const DeviceDescriptor& d) const;
};

class DeviceHub;

class DeviceProxy {
public:
    explicit DeviceProxy(DeviceMatch m) : match_(std::move(m)) {}
    const DeviceMatch& match() const { return match_; }
    bool connected() const { return connected_; }
    DeviceHandle handle() const { return handle_; }
    std::uint64_t binds() const { return binds_; }  // how often it was bound (1 on first plug)
    const DeviceDescriptor& descriptor() const { return descriptor_; }  // of the last device bound
    const std::vector<ChannelInfo>& channels() const { return channels_; }
    // The bound device's condition as of the last update (empty: all is well; "stale: ..."
    // when a CAN device's messages stopped coming).
    const std::string& status() const { return status_; }

    // The last value of a channel by name; kept while the device is away.
    std::optional<Sample> last(std::string_view channel) const;
    std::optional<double> axis(std::string_view channel) const;
    bool button(std::string_view channel) const;
    // The standard gamepad controls (devices/gamepad.h), through the bound device's layout:
    // false and 0 for a control the pad lacks or a device that is no gamepad.
    bool pressed(GamepadButton b) const;
    double value(GamepadAxis a) const;
    // The last sample of the channel a control is read from (its arrival time, for ordering).
    std::optional<Sample> last(GamepadButton b) const;
    std::optional<Sample> last(GamepadAxis a) const;
    const GamepadLayout& gamepad() const { return gamepad_; }
    // The pose history of a pose channel (the first one when no name is given), or nullptr.
    const PoseHistory* poses(std::string_view channel = {}) const;

private:
    friend class DeviceHub;
    void bind(DeviceHandle h, const DeviceDescriptor& d, const std::vector<ChannelInfo>& channels,
              const GamepadLayout& gamepad);
    void apply(const Sample& s);
    int index_of(std::string_view channel) const;
    std::optional<Sample> last_at(int channel) const;  // nullopt for -1 or out of range

    DeviceMatch match_;
    bool connected_ = false;
    DeviceHandle handle_;
    std::uint64_t binds_ = 0;
    std::string status_;
    DeviceDescriptor descriptor_;
    std::vector<ChannelInfo> channels_;
    GamepadLayout gamepad_;
    // The last sample per channel since this proxy bound, whichever device it was: kept while
    // the device is away and across a return with the same channels. Not the hub's
    // channel_state (the live device's since it bound, gone with it); see Slot::last.
    std::vector<std::optional<Sample>> last_;
    std::vector<std::unique_ptr<PoseHistory>> histories_;  // per channel, pose channels only
};

struct DeviceSummary {
    DeviceHandle handle;
    DeviceDescriptor descriptor;
    std::string driver;
    std::vector<ChannelInfo> channels;
    std::uint64_t samples = 0, overflows = 0;
    std::string status;  // Device::status(): empty while all is well
    GamepadLayout gamepad;  // Device::gamepad(): empty for a device that is no gamepad
};

class DeviceHub {
public:
    enum class Mode {
        pumped,  // devices are read on the caller's thread in update() (virtual clock)
        threaded,  // one reader thread per device (real clock)
    };
    DeviceHub(Clock& clock, Mode mode);
    ~DeviceHub();
    DeviceHub(const DeviceHub&) = delete;
    DeviceHub& operator=(const DeviceHub&) = delete;

    void add_driver(std::unique_ptr<Driver> driver);
    void add_source(std::unique_ptr<DeviceSource> source);
    void set_tap(TransportTap* tap) { tap_ = tap; }
    // Sees every sample as update() drains it, in order (tests, tools that log a stream);
    // not called while the hub is destroyed.
    using SampleListener = std::function<void(DeviceHandle, const Sample&)>;
    void set_sample_listener(SampleListener l) { listener_ = std::move(l); }
    // Sends an output (rumble, a LED) to a live device: what its driver names in outputs().
    Status set_output(DeviceHandle h, std::string_view name, double value);

    // Once per frame: hotplug events, devices that failed, (pumped) reading every device up
    // to now, then draining every ring into state and proxies.
    void update(Time now);

    std::vector<DeviceSummary> devices() const;
    // Whether a registered driver's probe table takes this device.
    bool has_driver(const DeviceDescriptor& d) const { return driver_for(d) != nullptr; }
    std::string driver_name(const DeviceDescriptor& d) const {
        const Driver* drv = driver_for(d);
        return drv ? std::string(drv->name()) : std::string();
    }
    bool is_stale(DeviceHandle h) const;
    // The last sample of each channel of a live device; nullptr for a stale handle.
    const std::vector<std::optional<Sample>>* channel_state(DeviceHandle h) const;
    // A proxy for the device that matches; the hub owns it and it lives as long as the hub.
    DeviceProxy& proxy(const DeviceMatch& m);

    std::uint64_t overflows() const;  // over every device, live or gone
    // One line per thing that went wrong with a device (failed open, unplugged mid-read).
    std::vector<std::string> take_messages();
    Mode mode() const { return mode_; }
    Clock& clock() { return clock_; }

private:
    struct Slot {
        std::uint32_t generation = 0;
        std::unique_ptr<Device> device;  // null when free
        // channel_state(): the last sample per channel of this device since it bound, cleared
        // when it goes. Both this and a proxy's last_ are written in drain(), on the caller's
        // thread; they differ in what they cover, so neither can be read from the other
        // without changing what callers see: a proxy keeps the values of a device that went
        // (and of the one before, when a device returns with the same channels), and a proxy
        // made after its device bound starts empty, while this starts at the bind.
        std::vector<std::optional<Sample>> last;
        std::thread reader;
        std::atomic<bool> stop{false}, gone{false};
        std::mutex error_mutex;
        std::optional<std::string> error;
        DeviceSource* source = nullptr;
    };
    void bind(DeviceSource* source, const DeviceDescriptor& d);
    void unbind(std::uint32_t index, const std::string& why);
    void drain(Slot& slot, std::uint32_t index);
    Driver* driver_for(const DeviceDescriptor& d) const;
    std::optional<std::uint32_t> find(const DeviceDescriptor& d) const;

    Clock& clock_;
    Mode mode_;
    TransportTap* tap_ = nullptr;
    SampleListener listener_;
    std::vector<std::unique_ptr<Driver>> drivers_;
    std::vector<std::unique_ptr<DeviceSource>> sources_;
    std::deque<std::unique_ptr<Slot>> slots_;
    std::deque<DeviceProxy> proxies_;
    std::uint64_t gone_overflows_ = 0;
    std::vector<std::string> messages_;
};

}  // namespace vergence::devices
