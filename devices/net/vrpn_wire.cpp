#include "devices/net/vrpn_wire.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

namespace vergence::devices::net {

namespace {

constexpr std::string_view kMagicPrefix = "vrpn: ver. ";

std::uint32_t get_u32(const std::uint8_t* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
std::int32_t get_i32(const std::uint8_t* p) { return static_cast<std::int32_t>(get_u32(p)); }
// vrpn_ntohd: a big-endian IEEE double (vrpn_Shared.C:203-237).
double get_f64(const std::uint8_t* p) {
    const std::uint64_t bits = (std::uint64_t{get_u32(p)} << 32) | get_u32(p + 4);
    return std::bit_cast<double>(bits);
}
void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    out.push_back(static_cast<std::uint8_t>(v >> 24));
    out.push_back(static_cast<std::uint8_t>(v >> 16));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
    out.push_back(static_cast<std::uint8_t>(v));
}

// Doubles from `p` into `out`, false if any is NaN or infinite.
bool get_finite(const std::uint8_t* p, double* out, int n) {
    for (int i = 0; i < n; ++i) {
        out[i] = get_f64(p + 8 * i);
        if (!std::isfinite(out[i])) return false;
    }
    return true;
}

// The tracker layout: int32 sensor, int32 filler, then `n` doubles.
bool decode_tracker(std::span<const std::uint8_t> payload, std::size_t size, std::int32_t& sensor, double* v, int n) {
    if (payload.size() != size) return false;
    sensor = get_i32(payload.data());
    return sensor >= 0 && get_finite(payload.data() + 8, v, n);
}

}  // namespace

VrpnCookie make_vrpn_cookie(char log_mode) {
    VrpnCookie c{};
    std::string text = std::string(kMagicPrefix) + std::string(kVrpnVersion) + "  ";
    text.push_back(log_mode);
    std::copy(text.begin(), text.end(), c.begin());  // 19 bytes, then 5 NULs
    return c;
}

VrpnCookieCheck check_vrpn_cookie(std::span<const std::uint8_t> cookie) {
    // The major version is what lies up to the last '.' of our own "vrpn: ver. 07.38".
    const std::string ours = std::string(kMagicPrefix) + std::string(kVrpnVersion);
    const std::size_t major = ours.rfind('.') + 1;
    if (cookie.size() < kVrpnCookieSize) return VrpnCookieCheck::refused;
    if (!std::equal(ours.begin(), ours.begin() + static_cast<std::ptrdiff_t>(major), cookie.begin()))
        return VrpnCookieCheck::refused;
    return std::equal(ours.begin(), ours.end(), cookie.begin()) ? VrpnCookieCheck::exact : VrpnCookieCheck::other_minor;
}

std::string vrpn_cookie_text(std::span<const std::uint8_t> cookie) {
    std::string text;
    for (std::uint8_t b : cookie.first(std::min(cookie.size(), kVrpnCookieSize))) {
        if (b == 0) break;
        text.push_back(b >= 0x20 && b < 0x7f ? static_cast<char>(b) : '?');
    }
    return text;
}

VrpnHeader decode_vrpn_header(const std::uint8_t* bytes) {
    VrpnHeader h;
    h.length = get_u32(bytes);
    h.tv_sec = get_u32(bytes + 4);
    h.tv_usec = get_i32(bytes + 8);
    h.sender = get_i32(bytes + 12);
    h.type = get_i32(bytes + 16);
    h.sequence = get_u32(bytes + 20);
    return h;
}

std::vector<std::uint8_t> encode_vrpn_message(const VrpnHeader& header, std::span<const std::uint8_t> payload) {
    const auto length = static_cast<std::uint32_t>(kVrpnHeaderSize + payload.size());
    std::vector<std::uint8_t> out;
    out.reserve(vrpn_padded_size(length));
    put_u32(out, length);
    put_u32(out, header.tv_sec);
    put_u32(out, static_cast<std::uint32_t>(header.tv_usec));
    put_u32(out, static_cast<std::uint32_t>(header.sender));
    put_u32(out, static_cast<std::uint32_t>(header.type));
    put_u32(out, header.sequence);
    out.insert(out.end(), payload.begin(), payload.end());
    out.resize(vrpn_padded_size(length), 0);
    return out;
}

namespace {

// A system message: `type`, the header's sender field `sender`, `text` and its NUL after `prefix`.
std::vector<std::uint8_t> encode_system(std::int32_t type, std::int32_t sender, std::vector<std::uint8_t> prefix,
                                        std::string_view text, std::uint32_t tv_sec, std::int32_t tv_usec) {
    prefix.insert(prefix.end(), text.begin(), text.end());
    prefix.push_back(0);
    return encode_vrpn_message({0, tv_sec, tv_usec, sender, type, 0}, prefix);
}

}  // namespace

std::vector<std::uint8_t> encode_vrpn_name_description(std::int32_t type, std::int32_t id, std::string_view name,
                                                       std::uint32_t tv_sec, std::int32_t tv_usec) {
    std::vector<std::uint8_t> length;
    put_u32(length, static_cast<std::uint32_t>(name.size() + 1));
    return encode_system(type, id, std::move(length), name, tv_sec, tv_usec);
}

std::vector<std::uint8_t> encode_vrpn_udp_description(std::uint16_t port, std::string_view ip, std::uint32_t tv_sec,
                                                      std::int32_t tv_usec) {
    return encode_system(kVrpnUdpDescription, port, {}, ip, tv_sec, tv_usec);
}

std::vector<std::uint8_t> encode_vrpn_lob(std::string_view ip, std::uint16_t tcp_port) {
    const std::string text = std::string(ip) + " " + std::to_string(tcp_port);
    std::vector<std::uint8_t> out(text.begin(), text.end());
    out.push_back(0);
    return out;
}

void VrpnStreamFramer::feed(std::span<const std::uint8_t> bytes) {
    if (failed_) return;
    // Drop what was handed on before it grows: at most one message's worth stays buffered.
    if (start_ > 0 && start_ >= buffer_.size() / 2) {
        buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
        start_ = 0;
    }
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    if (cookie_pending_ && buffered() >= kVrpnCookieSize) {
        VrpnCookie c;
        std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(start_), kVrpnCookieSize, c.begin());
        cookie_ = c;
        cookie_pending_ = false;
        start_ += kVrpnCookieSize;
    }
}

std::optional<VrpnMessage> VrpnStreamFramer::next() {
    if (failed_ || cookie_pending_ || buffered() < kVrpnHeaderSize) return std::nullopt;
    const std::uint8_t* p = buffer_.data() + start_;
    const VrpnHeader h = decode_vrpn_header(p);
    if (!vrpn_length_ok(h.length)) {
        failed_ = true;
        bad_length_ = h.length;
        return std::nullopt;
    }
    const std::size_t total = vrpn_padded_size(h.length);
    if (buffered() < total) return std::nullopt;
    VrpnMessage m{h, std::vector<std::uint8_t>(p + kVrpnHeaderSize, p + h.length)};
    start_ += total;
    if (start_ == buffer_.size()) {
        buffer_.clear();
        start_ = 0;
    }
    return m;
}

VrpnDatagram split_vrpn_datagram(std::span<const std::uint8_t> datagram) {
    VrpnDatagram out;
    std::size_t at = 0;
    while (at < datagram.size()) {
        const std::size_t left = datagram.size() - at;
        if (left < kVrpnHeaderSize) {
            out.malformed = true;
            break;
        }
        const VrpnHeader h = decode_vrpn_header(datagram.data() + at);
        if (!vrpn_length_ok(h.length) || h.length > left) {
            out.malformed = true;
            break;
        }
        const std::uint8_t* p = datagram.data() + at;
        out.messages.push_back({h, std::vector<std::uint8_t>(p + kVrpnHeaderSize, p + h.length)});
        at += std::min(vrpn_padded_size(h.length), left);
    }
    return out;
}

std::optional<std::string> decode_vrpn_name(std::span<const std::uint8_t> payload) {
    if (payload.size() < 4) return std::nullopt;
    const std::uint32_t len = get_u32(payload.data());  // strlen + 1
    if (len < 1 || len > kVrpnMaxName || len > payload.size() - 4) return std::nullopt;
    const std::uint8_t* name = payload.data() + 4;
    if (name[len - 1] != 0) return std::nullopt;
    const std::string text(reinterpret_cast<const char*>(name), len - 1);
    if (text.find('\0') != std::string::npos) return std::nullopt;
    return text;
}

std::optional<std::string> decode_vrpn_udp_description(std::span<const std::uint8_t> payload) {
    const auto nul = std::find(payload.begin(), payload.end(), std::uint8_t{0});
    if (nul == payload.end() || nul - payload.begin() >= static_cast<std::ptrdiff_t>(kVrpnMaxName)) return std::nullopt;
    return std::string(payload.begin(), nul);
}

bool VrpnNameTable::define(std::int32_t id, std::string name) {
    if (id < 0) return false;
    auto it = names_.find(id);
    if (it != names_.end()) {
        it->second = std::move(name);
        return true;
    }
    if (names_.size() >= kMaxEntries) return false;
    names_.emplace(id, std::move(name));
    return true;
}

const std::string* VrpnNameTable::find(std::int32_t id) const {
    auto it = names_.find(id);
    return it == names_.end() ? nullptr : &it->second;
}

std::optional<VrpnPosQuat> decode_vrpn_pos_quat(std::span<const std::uint8_t> payload) {
    VrpnPosQuat r;
    double v[7];
    if (!decode_tracker(payload, 64, r.sensor, v, 7)) return std::nullopt;
    r.position = {v[0], v[1], v[2]};
    r.orientation = glm::dquat(v[6], v[3], v[4], v[5]);  // wire order x y z w
    return r;
}

std::optional<VrpnTrackerRate> decode_vrpn_tracker_rate(std::span<const std::uint8_t> payload) {
    VrpnTrackerRate r;
    double v[8];
    if (!decode_tracker(payload, 72, r.sensor, v, 8)) return std::nullopt;
    r.linear = {v[0], v[1], v[2]};
    r.rotation = glm::dquat(v[6], v[3], v[4], v[5]);
    r.dt_s = v[7];
    return r;
}

std::optional<VrpnButtonChange> decode_vrpn_button_change(std::span<const std::uint8_t> payload) {
    if (payload.size() != 8) return std::nullopt;
    VrpnButtonChange c{get_i32(payload.data()), get_i32(payload.data() + 4)};
    if (c.button < 0 || c.button >= kVrpnMaxButtons) return std::nullopt;
    return c;
}

std::optional<std::vector<std::int32_t>> decode_vrpn_button_states(std::span<const std::uint8_t> payload) {
    if (payload.size() < 4) return std::nullopt;
    const std::int32_t n = get_i32(payload.data());
    if (n < 0 || n > kVrpnMaxButtons || payload.size() < 4 + 4 * static_cast<std::size_t>(n)) return std::nullopt;
    std::vector<std::int32_t> states(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < states.size(); ++i) states[i] = get_i32(payload.data() + 4 + 4 * i);
    return states;
}

std::optional<std::vector<double>> decode_vrpn_analog_channel(std::span<const std::uint8_t> payload) {
    if (payload.size() < 8) return std::nullopt;
    const double count = get_f64(payload.data());  // a float64 count (vrpn_Analog.C:54-68)
    if (!(count >= 0 && count <= kVrpnMaxChannels) || count != std::floor(count)) return std::nullopt;
    const auto n = static_cast<std::size_t>(count);
    if (payload.size() < 8 + 8 * n) return std::nullopt;
    std::vector<double> values(n);
    if (!get_finite(payload.data() + 8, values.data(), static_cast<int>(n))) return std::nullopt;
    return values;
}

std::optional<glm::dvec3> vrpn_angular_velocity(const VrpnTrackerRate& rate, const glm::dquat& orientation) {
    const auto body = unit_quaternion(orientation);
    if (!(rate.dt_s > 0) || !body || std::abs(glm::length(rate.rotation) - 1) > 1e-3) return std::nullopt;
    glm::dquat q = glm::normalize(rate.rotation);
    if (q.w < 0) q = -q;  // the shorter way round: angle in [0, pi]
    const glm::dvec3 v(q.x, q.y, q.z);
    const double s = glm::length(v);
    // angle about the unit axis v/s is 2 atan2(s, w); near zero the axis times angle is 2 v.
    const glm::dvec3 rotvec = s < 1e-12 ? 2.0 * v : v * (2 * std::atan2(s, q.w) / s);
    // The rotation is about the tracker's axes (the delta acts on the left); in the body's
    // own frame that is R^T w, R the body's orientation.
    const glm::dvec3 w = glm::conjugate(*body) * (rotvec / rate.dt_s);
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) return std::nullopt;  // a tiny dt
    return w;
}

std::optional<glm::dquat> unit_quaternion(const glm::dquat& q) {
    // Scaled by its largest component first, so that neither 1e-200 nor 1e200 over- or underflows.
    const double m = std::max({std::abs(q.w), std::abs(q.x), std::abs(q.y), std::abs(q.z)});
    if (!(m > 0) || !std::isfinite(m)) return std::nullopt;
    // One that is a unit already, to a double's rounding, is kept as sent: a recording then
    // holds the server's very numbers.
    const double length = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (std::abs(length - 1.0) < 1e-12) return q;
    return glm::normalize(q / m);
}

namespace {

constexpr std::size_t kMaxSensors = 256;  // sensors listed in NetStats and remembered for Velocity

NetEvent pose_event(const VrpnPosQuat& p) {
    NetEvent e;
    e.kind = NetEvent::Kind::pose;
    e.sensor = p.sensor;
    e.pose.position = p.position;
    e.pose.orientation = p.orientation;
    return e;
}

}  // namespace

VrpnDeviceReader::VrpnDeviceReader(std::string device, Time after) : device_(std::move(device)), last_time_(after) {}

void VrpnDeviceReader::place(NetEvent& e, const VrpnHeader& h, Time arrival, std::vector<NetEvent>& out,
                             NetStats& stats) {
    const Time t = estimator_.place(vrpn_time_ns(h), arrival);
    last_time_ = last_time_ == INT64_MIN ? t : std::max(t, last_time_ + 1);
    e.time = last_time_;
    e.arrival = arrival;
    if (e.kind == NetEvent::Kind::pose) {
        auto it = std::lower_bound(stats.sensors.begin(), stats.sensors.end(), e.sensor);
        if ((it == stats.sensors.end() || *it != e.sensor) && stats.sensors.size() < kMaxSensors)
            stats.sensors.insert(it, e.sensor);
    }
    out.push_back(std::move(e));
}

void VrpnDeviceReader::read(const VrpnMessage& m, Time arrival, std::vector<NetEvent>& out, NetStats& stats) {
    const VrpnHeader& h = m.header;
    ++stats.messages;
    switch (h.type) {
        case kVrpnSenderDescription:
        case kVrpnTypeDescription: {
            auto name = decode_vrpn_name(m.payload);
            VrpnNameTable& table = h.type == kVrpnSenderDescription ? senders_ : types_;
            if (!name || !table.define(h.sender, std::move(*name))) ++stats.malformed;
            return;
        }
        case kVrpnUdpDescription:  // the server's own UDP port: this client sends it nothing
            if (!decode_vrpn_udp_description(m.payload)) ++stats.malformed;
            return;
        case kVrpnLogDescription:
        case kVrpnDisconnectMessage: return;
        default: break;
    }
    if (h.type < 0) {
        ++stats.unknown;
        return;
    }
    const std::string* sender = senders_.find(h.sender);
    const std::string* type = types_.find(h.type);
    if (sender != nullptr && *sender != device_) return;  // another device's traffic
    if (sender == nullptr || type == nullptr) {
        ++stats.unknown;  // ids not described yet: VRPN drops these too (vrpn_Connection.C:4321)
        return;
    }
    read_device(m, *type, arrival, out, stats);
}

void VrpnDeviceReader::read_device(const VrpnMessage& m, std::string_view type, Time arrival,
                                   std::vector<NetEvent>& out, NetStats& stats) {
    NetEvent e;
    if (type == kVrpnTrackerPosQuat) {
        auto r = decode_vrpn_pos_quat(m.payload);
        const auto unit = r ? unit_quaternion(r->orientation) : std::nullopt;
        if (!unit) {
            ++stats.malformed;
            return;
        }
        r->orientation = *unit;
        if (last_pose_.size() < kMaxSensors || last_pose_.contains(r->sensor)) last_pose_[r->sensor] = *r;
        e = pose_event(*r);
        place(e, m.header, arrival, out, stats);
    } else if (type == kVrpnTrackerVelocity) {
        const auto r = decode_vrpn_tracker_rate(m.payload);
        if (!r) {
            ++stats.malformed;
            return;
        }
        const auto it = last_pose_.find(r->sensor);
        if (it == last_pose_.end()) return;  // no pose yet to go with
        e = pose_event(it->second);
        e.pose.linear_velocity = r->linear;
        e.pose.angular_velocity = vrpn_angular_velocity(*r, it->second.orientation);
        place(e, m.header, arrival, out, stats);
    } else if (type == kVrpnTrackerAcceleration) {
        if (!decode_vrpn_tracker_rate(m.payload)) ++stats.malformed;
    } else if (type == kVrpnButtonChange) {
        const auto c = decode_vrpn_button_change(m.payload);
        if (!c) {
            ++stats.malformed;
            return;
        }
        const auto i = static_cast<std::size_t>(c->button);
        if (buttons_.size() <= i) buttons_.resize(i + 1, 0);
        buttons_[i] = c->state;
        e.kind = NetEvent::Kind::button;
        e.index = c->button;
        e.pressed = c->state != 0;
        place(e, m.header, arrival, out, stats);
    } else if (type == kVrpnButtonStates) {
        const auto states = decode_vrpn_button_states(m.payload);
        if (!states) {
            ++stats.malformed;
            return;
        }
        for (std::size_t i = 0; i < states->size(); ++i) {
            const bool pressed = (*states)[i] != 0;
            if (have_states_ && i < buttons_.size() && (buttons_[i] != 0) == pressed) continue;
            NetEvent b;
            b.kind = NetEvent::Kind::button;
            b.index = static_cast<int>(i);
            b.pressed = pressed;
            place(b, m.header, arrival, out, stats);
        }
        buttons_ = *states;
        have_states_ = true;
    } else if (type == kVrpnAnalogChannel) {
        auto values = decode_vrpn_analog_channel(m.payload);
        if (!values) {
            ++stats.malformed;
            return;
        }
        e.kind = NetEvent::Kind::analog;
        e.values = std::move(*values);
        place(e, m.header, arrival, out, stats);
    } else {
        ++stats.unknown;  // text messages, pings, dials, ...
    }
}

}  // namespace vergence::devices::net
