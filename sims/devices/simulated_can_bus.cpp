#include "sims/devices/simulated_can_bus.h"

#include <algorithm>
#include <chrono>

namespace vergence::sims {

class SimulatedCanBus::Endpoint final : public devices::CanTransport {
public:
    Endpoint(SimulatedCanBus& bus, bool receive_own) : bus_(bus), receive_own_(receive_own) {}
    ~Endpoint() override { bus_.detach(this); }
    const std::string& interface_name() const override { return bus_.interface_; }

    Result<std::optional<devices::CanFrame>> read(Duration timeout) override {
        std::unique_lock lock(bus_.mutex_);
        if (queue_.empty() && timeout > 0) {
            // A real clock waits on the bus; a virtual one has nothing to wait for.
            ready_.wait_for(lock, std::chrono::nanoseconds(timeout), [&] { return !queue_.empty(); });
        }
        if (queue_.empty()) return std::optional<devices::CanFrame>();
        devices::CanFrame f = queue_.front();
        queue_.pop_front();
        return std::optional<devices::CanFrame>(f);
    }
    Status write(const devices::CanFrame& f) override {
        // As vcan: the raw socket takes any FD length up to 64 (a controller would pad it to
        // the next DLC's length; vcan passes it as it is).
        if (f.fd && f.len > 64) return Error{"a CAN FD frame carries at most 64 bytes"};
        if (!f.fd && f.len > 8) return Error{"a classic CAN frame carries at most 8 bytes"};
        bus_.send(this, f);
        return {};
    }
    Status set_filters(std::span<const devices::CanFilter> filters) override {
        std::lock_guard lock(bus_.mutex_);
        filters_.assign(filters.begin(), filters.end());
        return {};
    }

    // Under the bus's lock.
    void deliver(const devices::CanFrame& f, bool own) {
        if (own && !receive_own_) return;
        if (!devices::filters_pass(filters_, f)) return;
        queue_.push_back(f);
        ready_.notify_one();
    }

private:
    SimulatedCanBus& bus_;
    bool receive_own_;
    std::vector<devices::CanFilter> filters_;
    std::deque<devices::CanFrame> queue_;
    std::condition_variable ready_;
};

std::unique_ptr<devices::CanTransport> SimulatedCanBus::connect(bool receive_own) {
    auto e = std::make_unique<Endpoint>(*this, receive_own);
    std::lock_guard lock(mutex_);
    endpoints_.push_back(e.get());
    return e;
}

void SimulatedCanBus::send(Endpoint* from, devices::CanFrame f) {
    f.arrival = clock_.now();
    std::lock_guard lock(mutex_);
    ++sent_;
    for (Endpoint* e : endpoints_) e->deliver(f, e == from);
}

void SimulatedCanBus::detach(Endpoint* e) {
    std::lock_guard lock(mutex_);
    endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), e), endpoints_.end());
}

std::uint64_t SimulatedCanBus::frames_sent() const {
    std::lock_guard lock(mutex_);
    return sent_;
}

}  // namespace vergence::sims
