#include "sims/devices/simulated_usb.h"

#include <algorithm>

namespace vergence::sims {

Result<std::uint64_t> SimulatedUsbTransport::submit(const devices::UsbTransfer& t) {
    std::lock_guard lock(mutex_);
    const std::uint64_t id = next_id_++;
    if (t.type == devices::UsbTransferType::interrupt && t.in()) {
        waiting_in_.push_back({id, t.length});
    } else {
        sent_.push_back(t);
        done_.push_back({id, clock_.now(), devices::UsbStatus::completed, {}});
    }
    return id;
}

Result<std::optional<devices::UsbCompletion>> SimulatedUsbTransport::next_completion(Duration timeout) {
    std::unique_lock lock(mutex_);
    auto due_report = [&]() -> std::optional<Time> {
        if (waiting_in_.empty() || next_report_ >= reports_.size()) return std::nullopt;
        return epoch_ + reports_[next_report_].t;
    };
    if (done_.empty()) {
        if (auto due = due_report()) {
            Time now = clock_.now();
            if (*due > now && timeout > 0) {
                lock.unlock();
                clock_.sleep_until(std::min(*due, now + timeout));
                lock.lock();
                now = clock_.now();
            }
            if (*due <= now) {
                const auto [id, length] = waiting_in_.front();
                waiting_in_.pop_front();
                std::vector<std::uint8_t> data = reports_[next_report_++].data;
                const bool overflow = data.size() > length;
                if (overflow) data.resize(length);
                done_.push_back({id, *due, overflow ? devices::UsbStatus::overflow : devices::UsbStatus::completed,
                                 std::move(data)});
            }
        } else if (timeout > 0) {
            lock.unlock();
            clock_.sleep_until(clock_.now() + timeout);
            lock.lock();
        }
    }
    if (done_.empty()) return std::optional<devices::UsbCompletion>();
    devices::UsbCompletion c = std::move(done_.front());
    done_.pop_front();
    return std::optional<devices::UsbCompletion>(std::move(c));
}

std::vector<devices::UsbTransfer> SimulatedUsbTransport::sent() const {
    std::lock_guard lock(mutex_);
    return sent_;
}

}  // namespace vergence::sims
