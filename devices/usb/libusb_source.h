// Real USB devices through libusb (Debian's 1.0.26):
//   - one libusb context per source, with one event thread that runs libusb's event loop
//     (transfer completions and hotplug callbacks happen there);
//   - LibusbTransport: a claimed interface, with asynchronous transfers: submit() queues a
//     libusb transfer, its completion callback (on the event thread) puts the result where
//     next_completion() finds it;
//   - LibusbSource: enumeration and hotplug through libusb's hotplug callbacks. A callback
//     only queues the event (libusb forbids synchronous I/O there: LIBUSB_ERROR_BUSY); the
//     hub's poll() reads the device's descriptors, names the interfaces a driver wants and
//     presents them; open() claims the interface (detaching a kernel driver if one has it).
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "base/clock.h"
#include "devices/device.h"

namespace vergence::devices::usb {

class LibusbContext;

struct LibusbSourceOptions {
    // Which interfaces to present (the hub's probe table, typically); all when unset.
    std::function<bool(const DeviceDescriptor&)> wanted;
    std::string role = "controller";  // the role presented devices get
};

class LibusbSource final : public DeviceSource {
public:
    static Result<std::unique_ptr<LibusbSource>> create(Clock& clock, LibusbSourceOptions options);
    ~LibusbSource() override;
    std::string_view name() const override { return "libusb"; }
    std::vector<HotplugEvent> poll(Time now) override;
    Result<Transport> open(const DeviceDescriptor& d) override;

    struct Queued {
        bool arrived = false;
        void* device = nullptr;  // libusb_device*, referenced
    };
    void enqueue(Queued q);  // from the hotplug callback, on libusb's event thread

private:
    LibusbSource(Clock& clock, LibusbSourceOptions o) : clock_(clock), options_(std::move(o)) {}
    std::vector<DeviceDescriptor> describe(void* device) const;

    Clock& clock_;
    LibusbSourceOptions options_;
    std::shared_ptr<LibusbContext> context_;
    int hotplug_handle_ = 0;
    std::mutex mutex_;
    std::deque<Queued> queue_;  // from the hotplug callback
    struct Present {
        void* device;  // libusb_device*, referenced
        DeviceDescriptor descriptor;
    };
    std::map<std::string, Present> present_;  // by path
};

// Every USB interface libusb sees, described as a source would present it (for
// `vergence devices --usb`).
std::vector<DeviceDescriptor> enumerate_usb();

}  // namespace vergence::devices::usb
