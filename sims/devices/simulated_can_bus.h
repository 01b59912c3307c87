// An in-process CAN bus with vcan's semantics: a frame written by one endpoint reaches every
// other endpoint whose filters pass it (SocketCAN's CAN_RAW_LOOPBACK), and the sender itself
// only when it asked to receive its own messages (CAN_RAW_RECV_OWN_MSGS, off by default).
// Endpoints are CanTransports, so drivers use them as they use SocketCAN.
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "base/clock.h"
#include "devices/can_transport.h"

namespace vergence::sims {

class SimulatedCanBus {
public:
    SimulatedCanBus(std::string interface, Clock& clock) : interface_(std::move(interface)), clock_(clock) {}
    // A new endpoint on the bus. The bus must outlive it.
    std::unique_ptr<devices::CanTransport> connect(bool receive_own = false);
    std::uint64_t frames_sent() const;

private:
    class Endpoint;
    friend class Endpoint;
    void send(Endpoint* from, devices::CanFrame f);
    void detach(Endpoint* e);

    std::string interface_;
    Clock& clock_;
    mutable std::mutex mutex_;
    std::vector<Endpoint*> endpoints_;
    std::uint64_t sent_ = 0;
};

}  // namespace vergence::sims
