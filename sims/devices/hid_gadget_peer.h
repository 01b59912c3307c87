// The device side of a HID gadget (sims/usb_gadget.h): writes input reports into the
// gadget's /dev/hidgN at their times, as the firmware of a real gamepad would send them,
// and records when each write went out (the lane's latency benchmark compares those times
// with the runtime's, on the same clock). A write waits while the host is not polling (no
// one has the hidraw node open): reports queue, none are dropped.
#pragma once

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.h"
#include "sims/devices/simulated_hid.h"

namespace vergence::sims {

class HidGadgetPeer {
public:
    HidGadgetPeer(std::string hidg_path, std::vector<RawHidReport> reports, Clock& clock)
        : path_(std::move(hidg_path)), reports_(std::move(reports)), clock_(clock) {}
    ~HidGadgetPeer() { stop(); }

    // Starts writing: report i at epoch + reports[i].t.
    Status start(Time epoch);
    // Waits until every report is written (or writing failed); false on a failure.
    bool wait();
    void stop();

    // When each report's write returned (0 until it did).
    const std::vector<Time>& written() const { return written_; }
    std::size_t count_written() const { return done_.load(); }
    const std::string& error() const { return error_; }

private:
    std::string path_;
    std::vector<RawHidReport> reports_;
    Clock& clock_;
    std::vector<Time> written_;
    std::atomic<std::size_t> done_{0};
    std::atomic<bool> stop_{false};
    std::thread thread_;
    int fd_ = -1;
    std::string error_;
};

// The input reports a simulated HID device with this configuration sends for its script,
// in order, stamped with their times from its epoch (the script played on a virtual clock).
std::vector<RawHidReport> scripted_reports(const SimulatedHidConfig& config);

}  // namespace vergence::sims
