// The device side of a wired Xbox 360 controller, served through FunctionFS (usb_f_fs): the
// lane's way of giving the libusb driver a real usbfs device. The peer mounts the function's
// functionfs instance, writes its descriptors (one vendor-class interface, 0xFF/0x5D/0x01,
// with an interrupt IN and an interrupt OUT endpoint, as the pad has) and strings to ep0,
// then, once the gadget is bound, answers the host: input reports from a script at their
// times on the IN endpoint (each write waits for the host to ask), and every OUT report the
// host sends (LED, rumble) kept for the test. I/O waits across an unplug and goes on after
// the replug, as the pad's firmware would.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.h"
#include "sims/devices/simulated_hid.h"

namespace vergence::sims {

class Xbox360Peer {
public:
    // Mounts functionfs instance `instance` (the gadget's ffs.<instance> function) at
    // `mount_dir` and writes the descriptors. Bind the gadget after this.
    static Result<std::unique_ptr<Xbox360Peer>> create(const std::string& instance, const std::string& mount_dir);
    ~Xbox360Peer();
    Xbox360Peer(const Xbox360Peer&) = delete;
    Xbox360Peer& operator=(const Xbox360Peer&) = delete;

    // Starts serving: report i goes out at epoch + reports[i].t (or as soon after as the
    // host asks); after the last, the last report repeats as the pad would keep reporting.
    Status start(std::vector<RawHidReport> reports, Clock& clock, Time epoch);
    std::size_t reports_sent() const { return sent_.load(); }
    std::vector<Time> sent_times() const;
    Time sent_time(std::size_t i) const;  // when report i went out, 0 before
    std::vector<std::vector<std::uint8_t>> received() const;  // OUT reports, oldest first
    bool enabled() const { return enabled_.load(); }  // the host has configured the interface
    void stop();

private:
    Xbox360Peer(std::string mount_dir, int ep0) : dir_(std::move(mount_dir)), ep0_(ep0) {}
    void serve_ep0();
    void serve_in(Clock& clock, Time epoch);
    void serve_out();

    std::string dir_;
    int ep0_ = -1, in_ = -1, out_ = -1;
    std::vector<RawHidReport> reports_;
    std::atomic<bool> stop_{false}, enabled_{false};
    std::atomic<std::size_t> sent_{0};
    mutable std::mutex mutex_;
    std::vector<Time> sent_times_;
    std::vector<std::vector<std::uint8_t>> received_;
    std::thread ep0_thread_, in_thread_, out_thread_;
};

// A 20-byte wired Xbox 360 input report (xpad.c's layout), for scripts and tests.
std::vector<std::uint8_t> xbox360_report(std::int16_t lx, std::int16_t ly, std::int16_t rx, std::int16_t ry,
                                         std::uint8_t lt, std::uint8_t rt, std::uint8_t buttons_lo,
                                         std::uint8_t buttons_hi);

}  // namespace vergence::sims
