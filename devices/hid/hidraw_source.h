// Real HID devices through hidapi's hidraw backend (Debian's libhidapi-hidraw0, 0.13):
//   - HidapiTransport: one opened device. Input reports come from hid_read_timeout on the
//     device's reader thread, stamped on arrival with the hub's clock; output and feature
//     reports carry their report ID in byte 0 (0 for devices without IDs); the report
//     descriptor comes from the node's HIDIOCGRDESC (hidapi 0.13 has no call for it).
//   - HidrawSource: enumeration and hotplug. hidapi returns one entry per top-level
//     collection, all with the same path: the source keeps one per path (preferring a game
//     controller's collection). hidapi has no hotplug API, so a libudev monitor on the
//     hidraw subsystem reports nodes coming and going. A node that udev has only just
//     created may not have its permissions yet: the source retries opening it with backoff
//     before it presents the device, and a node it still cannot open names the udev rule.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "base/clock.h"
#include "devices/device.h"

namespace vergence::devices::hid {

class HidapiTransport final : public HidTransport {
public:
    // Opens `path` (a /dev/hidraw node). `info` is what enumeration found; the node's ioctls
    // fill in what it lacks.
    static Result<std::unique_ptr<HidapiTransport>> open(const std::string& path, Clock& clock,
                                                         HidDeviceInfo info = {});
    ~HidapiTransport() override;

    const HidDeviceInfo& info() const override { return info_; }
    Result<std::vector<std::uint8_t>> report_descriptor() override { return descriptor_; }
    Result<std::optional<HidReport>> read(Duration timeout) override;
    Status write(std::span<const std::uint8_t> report) override;
    Result<std::vector<std::uint8_t>> get_feature(std::uint8_t report_id, std::size_t length) override;
    Status set_feature(std::span<const std::uint8_t> report) override;

private:
    HidapiTransport(void* dev, Clock& clock, HidDeviceInfo info, std::vector<std::uint8_t> descriptor);
    std::string error_text() const;

    void* dev_;  // hid_device*
    Clock& clock_;
    HidDeviceInfo info_;
    std::vector<std::uint8_t> descriptor_;
    std::vector<std::uint8_t> buffer_;
};

// One hidraw device as enumeration sees it.
struct HidrawEntry {
    DeviceDescriptor descriptor;
    HidDeviceInfo info;
};

// Every hidraw device hidapi enumerates, one per path.
std::vector<HidrawEntry> enumerate_hidraw();

struct HidrawSourceOptions {
    std::string only_path;  // present just this node (empty: every wanted one)
    // Which devices to present (the hub's probe table, typically); all when unset.
    std::function<bool(const DeviceDescriptor&)> wanted;
    // The role a device gets; unset: default_role (devices/device_identity.h), "head" for
    // head trackers (Oculus), "controller" for the rest. `wanted` sees the device with its role.
    std::function<std::string(const DeviceDescriptor&)> role_of;
    // Opening a new node: the delays between tries (udev may not have set its permissions).
    std::vector<Duration> retry_delays = {0,
                                          20 * kNanosPerMilli,
                                          50 * kNanosPerMilli,
                                          100 * kNanosPerMilli,
                                          200 * kNanosPerMilli,
                                          400 * kNanosPerMilli,
                                          800 * kNanosPerMilli,
                                          1600 * kNanosPerMilli};
};

class HidrawSource final : public DeviceSource {
public:
    static Result<std::unique_ptr<HidrawSource>> create(Clock& clock, HidrawSourceOptions options);
    ~HidrawSource() override;
    std::string_view name() const override { return "hidraw"; }
    std::vector<HotplugEvent> poll(Time now) override;
    Result<Transport> open(const DeviceDescriptor& d) override;

private:
    struct Pending {
        HidrawEntry entry;
        std::size_t tries = 0;
        Time next_try = 0;
        std::string last_error;
    };
    HidrawSource(Clock& clock, HidrawSourceOptions options) : clock_(clock), options_(std::move(options)) {}
    void consider(const HidrawEntry& e, Time now);
    void try_pending(Time now, std::vector<HotplugEvent>& events);
    void read_monitor(Time now, std::vector<HotplugEvent>& events);

    Clock& clock_;
    HidrawSourceOptions options_;
    void* udev_ = nullptr;  // struct udev*
    void* monitor_ = nullptr;  // struct udev_monitor*
    bool enumerated_ = false;
    std::vector<Pending> pending_;
    std::map<std::string, DeviceDescriptor> present_;  // announced, by path
    std::map<std::string, std::unique_ptr<HidapiTransport>> opened_;  // opened while probing, not yet taken
};

}  // namespace vergence::devices::hid
