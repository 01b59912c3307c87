// SocketCAN: the kernel's CAN sockets (Documentation/networking/can.rst). A raw socket
// bound to one interface, with the kernel's id filters, CAN FD frames, error frames and
// receive timestamps; non-blocking, waited on with poll. And a DeviceSource that presents a
// configured CAN device while its interface exists and is up, so an interface that goes away
// and comes back is re-bound like an unplugged device.
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "base/clock.h"
#include "devices/device.h"

namespace vergence::devices::can {

struct SocketCanOptions {
    bool fd = true;  // CAN_RAW_FD_FRAMES: receive and send FD frames (when the MTU allows)
    bool error_frames = true;  // CAN_RAW_ERR_FILTER: every error class
    bool receive_own = false;  // CAN_RAW_RECV_OWN_MSGS
    int receive_buffer_bytes = 1 << 20;  // SO_RCVBUF, so bursts at 8 kHz and more wait in the kernel
};

struct SocketCanCounters {
    std::uint64_t received = 0, sent = 0;
    std::uint64_t send_retries = 0;  // ENOBUFS: the interface's transmit queue was full
    std::uint64_t send_failures = 0;  // given up after retrying
    std::uint64_t kernel_drops = 0;  // SO_RXQ_OVFL: frames the socket's buffer had no room for
};

class SocketCanTransport final : public CanTransport {
public:
    // Clear errors for: no CAN in the kernel, no such interface, not a CAN interface, the
    // interface down, permission denied.
    static Result<std::unique_ptr<SocketCanTransport>> open(const std::string& interface, Clock& clock,
                                                            SocketCanOptions options = {});
    ~SocketCanTransport() override;

    const std::string& interface_name() const override { return interface_; }
    // A frame's arrival is its kernel receive time on `clock`'s timeline. An error when the
    // interface is gone (ENODEV); an interface taken down only stops the traffic.
    Result<std::optional<CanFrame>> read(Duration timeout) override;
    // Retries while the transmit queue is full (ENOBUFS), waiting for room up to 100 ms.
    Status write(const CanFrame& frame) override;
    Status set_filters(std::span<const CanFilter> filters) override;

    bool fd_capable() const { return fd_; }  // the interface's MTU takes FD frames (72)
    SocketCanCounters counters() const;
    int ifindex() const { return ifindex_; }

private:
    SocketCanTransport(int fd, std::string interface, int ifindex, bool fd_frames, Clock& clock)
        : sock_(fd), interface_(std::move(interface)), ifindex_(ifindex), fd_(fd_frames), clock_(clock) {}
    Status receive_batch(bool* got_any);
    int sock_;
    std::string interface_;
    int ifindex_;
    bool fd_;
    Clock& clock_;
    Time last_arrival_ = 0;
    std::deque<CanFrame> pending_;  // received in a batch, not yet handed out
    std::atomic<std::uint64_t> received_{0}, sent_{0}, retries_{0}, failures_{0}, drops_{0};
};

// The interface's index when it exists and is up; 0 when missing or down.
int can_interface_up(const std::string& interface);

// Linux's rule for interface names (net/core/dev.c dev_valid_name): 1 to 15 bytes, not "."
// or "..", no '/', ':' or white space.
bool valid_interface_name(std::string_view name);
inline constexpr const char* kInterfaceNameRule = "1 to 15 characters, no '/', ':' or spaces";

// Presents each device whose interface exists and is up; checks every `poll_interval` of the
// timeline. An interface deleted and re-created between two checks has a new index: the
// device is reported removed and added again.
class SocketCanSource final : public DeviceSource {
public:
    SocketCanSource(std::vector<DeviceDescriptor> devices, Clock& clock, SocketCanOptions options = {},
                    Duration poll_interval = 100 * kNanosPerMilli);
    std::string_view name() const override { return "socketcan"; }
    std::vector<HotplugEvent> poll(Time now) override;
    Result<Transport> open(const DeviceDescriptor& d) override;

private:
    struct Entry {
        DeviceDescriptor device;
        int ifindex = 0;  // 0 while absent
    };
    std::vector<Entry> entries_;
    Clock& clock_;
    SocketCanOptions options_;
    Duration interval_;
    bool checked_ = false;
    Time next_check_ = 0;
};

}  // namespace vergence::devices::can
