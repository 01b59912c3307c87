#include "devices/can_transport.h"

#include <algorithm>
#include <cstdio>

namespace vergence::devices {

namespace {
constexpr std::uint32_t kEff = 0x80000000u, kRtr = 0x40000000u, kErr = 0x20000000u;
}

bool CanFrame::operator==(const CanFrame& o) const {
    return id == o.id && extended == o.extended && rtr == o.rtr && error == o.error && fd == o.fd && brs == o.brs &&
           esi == o.esi && fd_flag8 == o.fd_flag8 && len == o.len && len8_dlc == o.len8_dlc &&
           std::equal(data.begin(), data.begin() + (rtr ? 0 : len), o.data.begin());
}

std::uint32_t can_id_with_flags(const CanFrame& f) {
    std::uint32_t id = f.id;
    if (f.extended) id |= kEff;
    if (f.rtr) id |= kRtr;
    if (f.error) id |= kErr;
    return id;
}

bool filters_pass(std::span<const CanFilter> filters, const CanFrame& f) {
    // The kernel matches error frames against CAN_RAW_ERR_FILTER, never the id filters.
    if (filters.empty() || f.error) return true;
    const std::uint32_t id = can_id_with_flags(f);
    for (const CanFilter& flt : filters) {
        const bool match = (id & flt.mask) == (flt.id & flt.mask);
        if (match != flt.inverted) return true;
    }
    return false;
}

CanErrorReport describe_error_frame(const CanFrame& f) {
    // Bits of the error class (the id) and the data bytes, from linux/can/error.h.
    CanErrorReport r;
    const std::uint32_t c = f.id;
    auto byte = [&](std::size_t i) { return i < f.len ? f.data[i] : std::uint8_t{0}; };
    if (c & 0x001) r.conditions.push_back("transmit timeout");
    if (c & 0x002)
        r.conditions.push_back(byte(0) ? "lost arbitration at bit " + std::to_string(byte(0)) : "lost arbitration");
    if (c & 0x004) {
        const std::uint8_t d = byte(1);
        if (d & 0x01) r.conditions.push_back("receive buffer overflow");
        if (d & 0x02) r.conditions.push_back("transmit buffer overflow");
        if (d & 0x30) {
            r.state = "error-passive";
            r.conditions.push_back(std::string("error passive (") + (d & 0x10 ? (d & 0x20 ? "rx, tx" : "rx") : "tx") +
                                   ")");
        } else if (d & 0x0c) {
            r.state = "error-warning";
            r.conditions.push_back(std::string("error warning (") + (d & 0x04 ? (d & 0x08 ? "rx, tx" : "rx") : "tx") +
                                   ")");
        }
        if (d & 0x40) {
            r.state = "error-active";
            r.conditions.push_back("back to error active");
        }
        if (!d) r.conditions.push_back("controller problem");
    }
    if (c & 0x008) {
        static const char* const kTypes[] = {"single bit",
                                             "frame format",
                                             "bit stuffing",
                                             "dominant bit",
                                             "recessive bit",
                                             "bus overload",
                                             "active error announcement",
                                             "on transmission"};
        std::string what = "protocol violation";
        std::string types;
        for (int b = 0; b < 8; ++b)
            if (byte(2) >> b & 1) types += (types.empty() ? "" : ", ") + std::string(kTypes[b]);
        if (!types.empty()) what += " (" + types + ")";
        r.conditions.push_back(what);
    }
    if (c & 0x010) r.conditions.push_back("transceiver problem");
    if (c & 0x020) r.conditions.push_back("no ACK on transmission");
    if (c & 0x040) {
        r.state = "bus-off";
        r.conditions.push_back("bus off");
    }
    if (c & 0x080) r.conditions.push_back("bus error");
    if (c & 0x100) {
        r.state = "restarted";
        r.conditions.push_back("controller restarted");
    }
    if (c & 0x200)
        r.conditions.push_back("error counters tx " + std::to_string(byte(6)) + ", rx " + std::to_string(byte(7)));
    if (r.conditions.empty())
        r.conditions.push_back("error frame of class 0x" + [&] {
            char buf[16];
            std::snprintf(buf, sizeof buf, "%x", c);
            return std::string(buf);
        }());
    return r;
}

bool valid_fd_length(std::size_t len) {
    return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

}  // namespace vergence::devices
