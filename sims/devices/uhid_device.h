// A HID device made in the kernel from user space, through /dev/uhid (linux/uhid.h), as
// hid-tools' hid-replay makes one: the kernel's HID core parses its descriptor, a HID driver
// (hid-generic, hid-sony, ...) binds, and a hidraw node appears, exactly as for a device on a
// bus. Input reports are injected with input(); the kernel's requests for feature reports
// (a driver's calibration read, HIDIOCGFEATURE on the hidraw node) are answered from
// `features`, by report ID; set-report requests are acknowledged and kept.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "base/clock.h"
#include "devices/hid_transport.h"
#include "devices/record/hid_recorder.h"

namespace vergence::sims {

class UhidDevice {
public:
    static Result<std::unique_ptr<UhidDevice>> create(const devices::HidDeviceInfo& info,
                                                      std::span<const std::uint8_t> descriptor,
                                                      std::map<std::uint8_t, std::vector<std::uint8_t>> features = {});
    ~UhidDevice();  // destroys the device: its hidraw node goes
    UhidDevice(const UhidDevice&) = delete;
    UhidDevice& operator=(const UhidDevice&) = delete;

    Status input(std::span<const std::uint8_t> report);
    // Plays a recording's input reports at their recorded times from `epoch`.
    Status play(const std::vector<devices::record::HidEvent>& events, Clock& clock, Time epoch);

    bool opened() const { return opened_.load(); }  // some reader has the device open
    std::size_t feature_requests() const { return feature_requests_.load(); }
    std::vector<std::vector<std::uint8_t>> outputs() const;  // output and set-feature reports

private:
    UhidDevice(int fd, std::map<std::uint8_t, std::vector<std::uint8_t>> features);
    void serve();

    int fd_;
    std::map<std::uint8_t, std::vector<std::uint8_t>> features_;
    std::atomic<bool> stop_{false}, opened_{false};
    std::atomic<std::size_t> feature_requests_{0};
    mutable std::mutex mutex_;
    std::vector<std::vector<std::uint8_t>> outputs_;
    std::thread thread_;
};

}  // namespace vergence::sims
