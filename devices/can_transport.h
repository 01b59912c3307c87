// CAN as SocketCAN carries it (linux/can.h): frames with 11- or 29-bit identifiers, remote
// and error frames, CAN FD with bit-rate switch and error-state indicator, up to 64 data
// bytes; the kernel's filters; and the transport CAN drivers read and write through
// (SocketCAN in devices/can/, simulated in sims/devices/, replayed in devices/replay/).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/result.h"
#include "base/time.h"

namespace vergence::devices {

struct CanFrame {
    Time arrival = 0;  // runtime timeline
    std::uint32_t id = 0;  // without flag bits; for error frames the error class bits
    bool extended = false;  // 29-bit identifier
    bool rtr = false;  // remote transmission request (classic only)
    bool error = false;  // error frame (CAN_ERR_FLAG)
    bool fd = false;  // CAN FD frame
    bool brs = false;  // FD: bit-rate switch
    bool esi = false;  // FD: error-state indicator
    bool fd_flag8 = false;  // FD: flags bit 0x08, which linux/can.h leaves undefined; kept as read
    std::uint8_t len = 0;  // data length in bytes (0..8, FD 0..64); for RTR the requested DLC
    // Classic frames of length 8 (data or remote): the raw DLC 9..15 the sender put on the wire
    // (linux/can.h len8_dlc, CAN_CTRLMODE_CC_LEN8_DLC), else 0.
    std::uint8_t len8_dlc = 0;
    std::array<std::uint8_t, 64> data{};
    std::int64_t kernel_ns = 0;  // the kernel's receive time (SO_TIMESTAMP, CLOCK_REALTIME ns); 0 when none

    std::span<const std::uint8_t> bytes() const { return {data.data(), rtr ? 0u : len}; }
    bool operator==(const CanFrame& o) const;
};

// SocketCAN's filter: a data or remote frame passes when (frame_id & mask) == (id & mask), where the ids
// carry the EFF/RTR flag bits as in struct can_filter; `inverted` is CAN_INV_FILTER. Error
// frames always pass: the kernel sends them by CAN_RAW_ERR_FILTER, which these transports
// leave open.
struct CanFilter {
    std::uint32_t id = 0, mask = 0;
    bool inverted = false;
};

// The frame's identifier with SocketCAN's flag bits (CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG).
std::uint32_t can_id_with_flags(const CanFrame& f);
bool filters_pass(std::span<const CanFilter> filters, const CanFrame& f);
// What an error frame (linux/can/error.h) says: the controller state it reports, if any
// ("bus-off", "error-passive", "error-warning", "error-active" after recovery, "restarted"),
// and every condition it carries in words ("lost arbitration at bit 3", "no ACK", ...).
struct CanErrorReport {
    std::string state;  // empty when the frame reports no state change
    std::vector<std::string> conditions;  // never empty for an error frame
};
CanErrorReport describe_error_frame(const CanFrame& f);

// The FD lengths a DLC can encode: 0..8, 12, 16, 20, 24, 32, 48, 64.
bool valid_fd_length(std::size_t len);

class CanTransport {
public:
    virtual ~CanTransport() = default;
    virtual const std::string& interface_name() const = 0;
    // The next frame that passes the filters, waiting at most `timeout`; nullopt when none.
    // An error means the interface is gone.
    virtual Result<std::optional<CanFrame>> read(Duration timeout) = 0;
    virtual Status write(const CanFrame& frame) = 0;
    // Empty: receive everything.
    virtual Status set_filters(std::span<const CanFilter> filters) = 0;
};

}  // namespace vergence::devices
