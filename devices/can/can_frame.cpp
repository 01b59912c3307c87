#include "devices/can/can_frame.h"

#include <algorithm>

namespace vergence::devices {

namespace {
constexpr std::uint32_t kEff = 0x80000000u, kRtr = 0x40000000u, kErr = 0x20000000u;
}

bool CanFrame::operator==(const CanFrame& o) const {
    return id == o.id && extended == o.extended && rtr == o.rtr && error == o.error && fd == o.fd &&
           brs == o.brs && esi == o.esi && len == o.len &&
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
    if (filters.empty()) return true;
    const std::uint32_t id = can_id_with_flags(f);
    for (const CanFilter& flt : filters) {
        const bool match = (id & flt.mask) == (flt.id & flt.mask);
        if (match != flt.inverted) return true;
    }
    return false;
}

bool valid_fd_length(std::size_t len) {
    return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

}  // namespace vergence::devices
