// libFuzzer target for VRPN's wire protocol (devices/net/vrpn_wire.h): an input is a TCP byte
// stream, read with and without the cookie ahead of it, fed whole and in small pieces, and
// also a UDP datagram. Every message handed on is no longer than its input and agrees with
// its header; every payload goes through every decoder, whose numbers must be finite and
// whose names are NUL-free and under 100 bytes; the device reader's events have finite
// numbers and strictly increasing times (else abort). Seeded with hand-built streams.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "devices/net/vrpn_wire.h"

using namespace vergence::devices::net;

namespace {

void check_finite(double v) {
    if (!std::isfinite(v)) std::abort();
}

void check_name(const std::optional<std::string>& name) {
    if (name && (name->size() >= kVrpnMaxName || name->find('\0') != std::string::npos)) std::abort();
}

void decode_all(std::span<const std::uint8_t> p) {
    check_name(decode_vrpn_name(p));
    check_name(decode_vrpn_udp_description(p));
    if (auto r = decode_vrpn_pos_quat(p)) {
        for (int i = 0; i < 3; ++i) check_finite(r->position[i]);
        for (int i = 0; i < 4; ++i) check_finite(r->orientation[i]);
        if (r->sensor < 0) std::abort();
    }
    if (auto r = decode_vrpn_tracker_rate(p)) {
        for (int i = 0; i < 3; ++i) check_finite(r->linear[i]);
        check_finite(r->dt_s);
        if (auto w = vrpn_angular_velocity(*r, r->rotation))
            for (int i = 0; i < 3; ++i) check_finite((*w)[i]);
    }
    if (auto c = decode_vrpn_button_change(p); c && (c->button < 0 || c->button >= kVrpnMaxButtons)) std::abort();
    if (auto s = decode_vrpn_button_states(p); s && 4 + 4 * s->size() > p.size()) std::abort();
    if (auto a = decode_vrpn_analog_channel(p)) {
        if (8 + 8 * a->size() > p.size()) std::abort();
        for (double v : *a) check_finite(v);
    }
}

struct Reading {
    VrpnDeviceReader reader{"Tracker0"};
    NetStats stats;
    std::vector<NetEvent> events;
    vergence::Time arrival = 1'000'000;

    void read(const VrpnMessage& m, std::size_t input_size) {
        if (m.header.length != kVrpnHeaderSize + m.payload.size() || m.header.length > input_size) std::abort();
        decode_all(m.payload);
        reader.read(m, arrival, events, stats);
        arrival += 1'000'000;
    }
    void check() const {
        vergence::Time last = INT64_MIN;
        for (const NetEvent& e : events) {
            if (e.time <= last) std::abort();
            last = e.time;
            for (int i = 0; i < 3; ++i) check_finite(e.pose.position[i]);
            for (int i = 0; i < 4; ++i) check_finite(e.pose.orientation[i]);
            if (e.pose.angular_velocity)
                for (int i = 0; i < 3; ++i) check_finite((*e.pose.angular_velocity)[i]);
            for (double v : e.values) check_finite(v);
        }
        if (stats.malformed + stats.unknown > stats.messages) std::abort();
    }
};

// The messages of `data` fed in pieces of `piece` bytes (0: whole).
std::vector<VrpnMessage> frame(std::span<const std::uint8_t> data, bool cookie_first, std::size_t piece) {
    VrpnStreamFramer f(cookie_first);
    std::vector<VrpnMessage> out;
    std::size_t fed = 0;
    while (fed < data.size()) {
        const std::size_t n = piece == 0 ? data.size() : std::min(piece, data.size() - fed);
        f.feed(data.subspan(fed, n));
        fed += n;
        while (auto m = f.next()) out.push_back(std::move(*m));
        if (f.failed()) break;
    }
    if (f.buffered() > data.size()) std::abort();
    return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> input(data, size);
    for (const bool cookie_first : {true, false}) {
        const std::vector<VrpnMessage> whole = frame(input, cookie_first, 0);
        // Pieces give the same messages as the whole.
        const std::vector<VrpnMessage> pieces = frame(input, cookie_first, size % 13 + 1);
        if (pieces.size() != whole.size()) std::abort();
        for (std::size_t i = 0; i < whole.size(); ++i)
            if (pieces[i].payload != whole[i].payload || pieces[i].header.type != whole[i].header.type) std::abort();
        Reading r;
        for (const VrpnMessage& m : whole) r.read(m, size);
        r.check();
    }
    if (input.size() >= kVrpnCookieSize) (void)check_vrpn_cookie(input.first(kVrpnCookieSize));
    Reading udp;
    for (const VrpnMessage& m : split_vrpn_datagram(input).messages) udp.read(m, size);
    udp.check();
    return 0;
}
