// A simulated USB device behind UsbTransport: interrupt IN transfers complete with scripted
// reports at their times, OUT and control transfers complete at once and are kept for the
// test or the peer to inspect. Enough to drive a USB driver and its recording without
// hardware; the virtual hardware lane adds a real kernel beneath.
#pragma once

#include <deque>
#include <mutex>
#include <vector>

#include "base/clock.h"
#include "devices/usb_transport.h"

namespace vergence::sims {

struct UsbReport {
    Time t = 0;  // from the device's epoch
    std::vector<std::uint8_t> data;
};

class SimulatedUsbTransport final : public devices::UsbTransport {
public:
    SimulatedUsbTransport(devices::UsbDeviceInfo info, std::vector<UsbReport> in_reports, Clock& clock, Time epoch)
        : info_(std::move(info)), reports_(std::move(in_reports)), clock_(clock), epoch_(epoch) {}
    const devices::UsbDeviceInfo& info() const override { return info_; }
    Result<std::uint64_t> submit(const devices::UsbTransfer& t) override;
    Result<std::optional<devices::UsbCompletion>> next_completion(Duration timeout) override;
    // OUT and control transfers the host sent, oldest first.
    std::vector<devices::UsbTransfer> sent() const;

private:
    devices::UsbDeviceInfo info_;
    std::vector<UsbReport> reports_;
    Clock& clock_;
    Time epoch_;
    std::size_t next_report_ = 0;
    std::uint64_t next_id_ = 1;
    mutable std::mutex mutex_;
    std::deque<std::pair<std::uint64_t, std::uint16_t>> waiting_in_;  // IN transfers: id, length
    std::deque<devices::UsbCompletion> done_;
    std::vector<devices::UsbTransfer> sent_;
};

}  // namespace vergence::sims
