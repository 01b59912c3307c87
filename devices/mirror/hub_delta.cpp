// The wire format of a HubDelta (hub_mirror.h): written and read field by field, never as a
// struct's memory, so that it means the same on every rank whatever its compiler's padding.
#include <algorithm>
#include <bit>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <unordered_set>

#include "devices/mirror/hub_mirror.h"

namespace vergence::devices::mirror {

namespace {

constexpr std::uint8_t kMagic[4] = {'V', 'H', 'D', '1'};
constexpr std::size_t kMaxString = 4096, kMaxChannels = 4096;
constexpr std::uint8_t kValuePart = 1, kPosePart = 2, kImuPart = 4, kRawPart = 8;
constexpr std::uint8_t kAllParts = kValuePart | kPosePart | kImuPart | kRawPart;

// The fewest bytes an element can take: what a count must leave room for.
constexpr std::size_t kHandleBytes = 8;
constexpr std::size_t kStringBytes = 2;
constexpr std::size_t kChannelBytes = 1 + 2 * kStringBytes + 16;
constexpr std::size_t kGamepadBytes = (kGamepadButtons + kGamepadAxes) * 3;
constexpr std::size_t kAddedBytes = kHandleBytes + 5 * kStringBytes + 1 + 5 * 2 + 4 + kStringBytes + 2 + kGamepadBytes;
constexpr std::size_t kStatusBytes = kHandleBytes + kStringBytes;
constexpr std::size_t kSampleBytes = kHandleBytes + 8 + 8 + 2 + 1 + 1;

std::uint64_t handle_key(DeviceHandle h) { return std::uint64_t{h.index} << 32 | h.generation; }

// ---- writing --------------------------------------------------------------------------------

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
    using U = std::make_unsigned_t<T>;
    const U u = static_cast<U>(v);
    for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
}

void put_f64(std::vector<std::uint8_t>& out, double v) { put(out, std::bit_cast<std::uint64_t>(v)); }

void put_vec3(std::vector<std::uint8_t>& out, const glm::dvec3& v) {
    put_f64(out, v.x);
    put_f64(out, v.y);
    put_f64(out, v.z);
}

void put_string(std::vector<std::uint8_t>& out, const std::string& s) {
    if (s.size() > kMaxString)
        throw std::length_error("hub delta: a string of " + std::to_string(s.size()) + " bytes (at most 4096)");
    put(out, static_cast<std::uint16_t>(s.size()));
    out.insert(out.end(), s.begin(), s.end());
}

void put_handle(std::vector<std::uint8_t>& out, DeviceHandle h) {
    put(out, h.index);
    put(out, h.generation);
}

void put_count(std::vector<std::uint8_t>& out, std::size_t n) {
    if (n > UINT32_MAX) throw std::length_error("hub delta: more than 2^32 - 1 entries");
    put(out, static_cast<std::uint32_t>(n));
}

void put_source(std::vector<std::uint8_t>& out, const GamepadLayout::Source& s) {
    put(out, static_cast<std::int16_t>(s.channel));
    put(out, static_cast<std::int8_t>(s.sign));
}

void put_device(std::vector<std::uint8_t>& out, const MirroredDevice& m) {
    put_handle(out, m.handle);
    const DeviceDescriptor& d = m.descriptor;
    for (const std::string* s : {&d.path, &d.serial, &d.name, &d.role, &d.source}) put_string(out, *s);
    put(out, static_cast<std::uint8_t>(d.transport));
    for (std::uint16_t v : {d.bus, d.vendor, d.product, d.usage_page, d.usage}) put(out, v);
    for (std::uint8_t v : {d.interface_class, d.interface_subclass, d.interface_protocol, d.interface_number})
        put(out, v);
    put_string(out, m.driver);
    if (m.channels.size() > kMaxChannels)
        throw std::length_error("hub delta: " + d.path + " has " + std::to_string(m.channels.size()) +
                                " channels (at most 4096)");
    put(out, static_cast<std::uint16_t>(m.channels.size()));
    for (const ChannelInfo& c : m.channels) {
        put(out, static_cast<std::uint8_t>(c.kind));
        put_string(out, c.name);
        put_string(out, c.unit);
        put_f64(out, c.min);
        put_f64(out, c.max);
    }
    for (std::size_t i = 0; i < kGamepadButtons; ++i) put_source(out, m.gamepad.button(static_cast<GamepadButton>(i)));
    for (std::size_t i = 0; i < kGamepadAxes; ++i) put_source(out, m.gamepad.axis(static_cast<GamepadAxis>(i)));
}

void put_pose(std::vector<std::uint8_t>& out, const Pose& p) {
    put_vec3(out, p.position);
    for (double v : {p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z}) put_f64(out, v);
    put_vec3(out, p.linear_velocity);
    put_vec3(out, p.angular_velocity);
    put(out, p.validity);
}

void put_imu(std::vector<std::uint8_t>& out, const ImuReading& r) {
    put_vec3(out, r.accel_mps2);
    put_vec3(out, r.gyro_radps);
    put_vec3(out, r.mag_ut);
    put(out, r.valid);
}

void put_raw(std::vector<std::uint8_t>& out, const RawFrame& r) {
    if (r.size > kMaxRawBytes)
        throw std::length_error("hub delta: a raw frame of " + std::to_string(r.size) + " bytes (at most 128)");
    // Every non-zero byte, also past `size`: the reader zero-fills the rest, so nothing is lost.
    const auto last = std::find_if(r.bytes.rbegin(), r.bytes.rend(), [](std::uint8_t b) { return b != 0; });
    const auto n = static_cast<std::uint8_t>(r.bytes.rend() - last);
    put(out, r.size);
    put(out, static_cast<std::uint8_t>(r.truncated ? 1 : 0));
    put(out, n);
    out.insert(out.end(), r.bytes.begin(), r.bytes.begin() + n);
}

// The bytes a default Sample's part takes: a part that encodes to them is left out.
template <class F>
std::vector<std::uint8_t> default_bytes(F&& put_part) {
    std::vector<std::uint8_t> b;
    put_part(b, Sample{});
    return b;
}

void put_sample(std::vector<std::uint8_t>& out, DeviceHandle h, const Sample& s) {
    using PutPart = void (*)(std::vector<std::uint8_t>&, const Sample&);
    static constexpr std::pair<std::uint8_t, PutPart> kParts[] = {
        {kValuePart, [](std::vector<std::uint8_t>& o, const Sample& x) { put_f64(o, x.value); }},
        {kPosePart, [](std::vector<std::uint8_t>& o, const Sample& x) { put_pose(o, x.pose); }},
        {kImuPart, [](std::vector<std::uint8_t>& o, const Sample& x) { put_imu(o, x.imu); }},
        {kRawPart, [](std::vector<std::uint8_t>& o, const Sample& x) { put_raw(o, x.raw); }},
    };
    static const std::vector<std::uint8_t> kDefaults[] = {
        default_bytes(kParts[0].second), default_bytes(kParts[1].second), default_bytes(kParts[2].second),
        default_bytes(kParts[3].second)};
    put_handle(out, h);
    put(out, s.arrival);
    put(out, s.device_time);
    put(out, s.channel);
    put(out, static_cast<std::uint8_t>(s.kind));
    const std::size_t parts_at = out.size();
    put(out, std::uint8_t{0});
    std::uint8_t parts = 0;
    for (std::size_t i = 0; i < std::size(kParts); ++i) {
        const std::size_t at = out.size();
        kParts[i].second(out, s);
        if (out.size() - at == kDefaults[i].size() &&
            std::equal(kDefaults[i].begin(), kDefaults[i].end(), out.begin() + at))
            out.resize(at);
        else parts |= kParts[i].first;
    }
    out[parts_at] = parts;
}

// ---- reading --------------------------------------------------------------------------------

// Reads fields in order; the first that cannot be read records an error at its offset, and
// every read after it fails too.
class Reader {
public:
    explicit Reader(std::span<const std::uint8_t> b) : b_(b) {}
    std::size_t offset() const { return pos_; }
    std::size_t left() const { return b_.size() - pos_; }
    bool failed() const { return error_.has_value(); }
    Error error() const { return *error_; }

    bool fail(std::size_t at, const std::string& what) {
        if (!error_) error_ = Error{"hub delta: byte " + std::to_string(at) + ": " + what};
        return false;
    }

    template <class T>
    bool get(T& v, const char* what) {
        if (error_) return false;
        if (left() < sizeof(T))
            return fail(pos_, std::string(what) + " is cut off (" + std::to_string(left()) + " of " +
                                  std::to_string(sizeof(T)) + " bytes left)");
        using U = std::make_unsigned_t<T>;
        U u = 0;
        for (std::size_t i = 0; i < sizeof(T); ++i) u = static_cast<U>(u | U{b_[pos_ + i]} << (8 * i));
        v = static_cast<T>(u);
        pos_ += sizeof(T);
        return true;
    }

    bool f64(double& v, const char* what) {
        std::uint64_t u = 0;
        if (!get(u, what)) return false;
        v = std::bit_cast<double>(u);
        return true;
    }

    bool vec3(glm::dvec3& v, const char* what) { return f64(v.x, what) && f64(v.y, what) && f64(v.z, what); }

    bool string(std::string& s, const char* what) {
        const std::size_t at = pos_;
        std::uint16_t n = 0;
        if (!get(n, what)) return false;
        if (n > kMaxString) return fail(at, std::string(what) + " of " + std::to_string(n) + " bytes (at most 4096)");
        if (n > left())
            return fail(at,
                        std::string(what) + " of " + std::to_string(n) + " bytes, " + std::to_string(left()) + " left");
        s.assign(reinterpret_cast<const char*>(b_.data() + pos_), n);
        pos_ += n;
        return true;
    }

    bool bytes(std::uint8_t* out, std::size_t n, const char* what) {
        if (error_) return false;
        if (n > left())
            return fail(pos_,
                        std::string(what) + " of " + std::to_string(n) + " bytes, " + std::to_string(left()) + " left");
        std::memcpy(out, b_.data() + pos_, n);
        pos_ += n;
        return true;
    }

    // A u32 count of elements of at least `each` bytes: no more than the rest could hold.
    bool count(std::size_t& n, std::size_t each, const char* what) {
        const std::size_t at = pos_;
        std::uint32_t c = 0;
        if (!get(c, what)) return false;
        if (c > left() / each)
            return fail(at, std::to_string(c) + " " + what + " need at least " +
                                std::to_string(c * std::uint64_t{each}) + " bytes, " + std::to_string(left()) +
                                " left");
        n = c;
        return true;
    }

    bool handle(DeviceHandle& h) {
        return get(h.index, "a handle's index") && get(h.generation, "a handle's generation");
    }

private:
    std::span<const std::uint8_t> b_;
    std::size_t pos_ = 0;
    std::optional<Error> error_;
};

bool read_kind(Reader& r, ChannelKind& k) {
    const std::size_t at = r.offset();
    std::uint8_t v = 0;
    if (!r.get(v, "a channel kind")) return false;
    if (v > static_cast<std::uint8_t>(ChannelKind::raw))
        return r.fail(at, "channel kind " + std::to_string(v) + " (0 pose .. 4 raw)");
    k = static_cast<ChannelKind>(v);
    return true;
}

bool read_source(Reader& r, std::size_t channels, GamepadLayout::Source& s) {
    const std::size_t at = r.offset();
    std::int16_t channel = 0;
    std::int8_t sign = 0;
    if (!r.get(channel, "a gamepad control's channel") || !r.get(sign, "a gamepad control's sign")) return false;
    if (channel < -1 || (channel >= 0 && static_cast<std::size_t>(channel) >= channels))
        return r.fail(at, "gamepad channel " + std::to_string(channel) + " of a device with " +
                              std::to_string(channels) + " channels");
    if (sign < -1 || sign > 1) return r.fail(at + 2, "gamepad sign " + std::to_string(sign) + " (-1, 0 or 1)");
    s = {channel, sign};
    return true;
}

bool read_device(Reader& r, MirroredDevice& m) {
    DeviceDescriptor& d = m.descriptor;
    if (!r.handle(m.handle) || !r.string(d.path, "a path") || !r.string(d.serial, "a serial") ||
        !r.string(d.name, "a name") || !r.string(d.role, "a role") || !r.string(d.source, "a source"))
        return false;
    const std::size_t transport_at = r.offset();
    std::uint8_t transport = 0;
    if (!r.get(transport, "a transport")) return false;
    if (transport > static_cast<std::uint8_t>(TransportKind::pose))
        return r.fail(transport_at, "transport " + std::to_string(transport) + " (0 hid .. 3 pose)");
    d.transport = static_cast<TransportKind>(transport);
    if (!r.get(d.bus, "a bus") || !r.get(d.vendor, "a vendor") || !r.get(d.product, "a product") ||
        !r.get(d.usage_page, "a usage page") || !r.get(d.usage, "a usage") ||
        !r.get(d.interface_class, "an interface class") || !r.get(d.interface_subclass, "an interface subclass") ||
        !r.get(d.interface_protocol, "an interface protocol") || !r.get(d.interface_number, "an interface number") ||
        !r.string(m.driver, "a driver"))
        return false;
    const std::size_t channels_at = r.offset();
    std::uint16_t n = 0;
    if (!r.get(n, "a channel count")) return false;
    if (n > kMaxChannels) return r.fail(channels_at, std::to_string(n) + " channels (at most 4096)");
    if (n > r.left() / kChannelBytes)
        return r.fail(channels_at, std::to_string(n) + " channels need at least " + std::to_string(n * kChannelBytes) +
                                       " bytes, " + std::to_string(r.left()) + " left");
    m.channels.resize(n);
    for (ChannelInfo& c : m.channels)
        if (!read_kind(r, c.kind) || !r.string(c.name, "a channel name") || !r.string(c.unit, "a channel unit") ||
            !r.f64(c.min, "a channel minimum") || !r.f64(c.max, "a channel maximum"))
            return false;
    std::array<GamepadLayout::Source, kGamepadButtons> buttons;
    std::array<GamepadLayout::Source, kGamepadAxes> axes;
    for (auto& s : buttons)
        if (!read_source(r, n, s)) return false;
    for (auto& s : axes)
        if (!read_source(r, n, s)) return false;
    m.gamepad = GamepadLayout(buttons, axes);
    return true;
}

bool read_sample(Reader& r, DeviceHandle& h, Sample& s) {
    if (!r.handle(h) || !r.get(s.arrival, "an arrival time") || !r.get(s.device_time, "a device time") ||
        !r.get(s.channel, "a channel") || !read_kind(r, s.kind))
        return false;
    const std::size_t parts_at = r.offset();
    std::uint8_t parts = 0;
    if (!r.get(parts, "a sample's parts")) return false;
    if (parts & ~kAllParts) return r.fail(parts_at, "sample parts " + std::to_string(parts) + " (bits 1, 2, 4, 8)");
    if ((parts & kValuePart) && !r.f64(s.value, "a value")) return false;
    if (parts & kPosePart) {
        Pose& p = s.pose;
        if (!r.vec3(p.position, "a position") || !r.f64(p.orientation.w, "an orientation") ||
            !r.f64(p.orientation.x, "an orientation") || !r.f64(p.orientation.y, "an orientation") ||
            !r.f64(p.orientation.z, "an orientation") || !r.vec3(p.linear_velocity, "a linear velocity") ||
            !r.vec3(p.angular_velocity, "an angular velocity") || !r.get(p.validity, "a pose validity"))
            return false;
    }
    if (parts & kImuPart) {
        ImuReading& m = s.imu;
        if (!r.vec3(m.accel_mps2, "an acceleration") || !r.vec3(m.gyro_radps, "an angular rate") ||
            !r.vec3(m.mag_ut, "a magnetic field") || !r.get(m.valid, "an imu validity"))
            return false;
    }
    if (parts & kRawPart) {
        const std::size_t at = r.offset();
        std::uint8_t truncated = 0, n = 0;
        if (!r.get(s.raw.size, "a raw size") || !r.get(truncated, "a raw truncation flag") ||
            !r.get(n, "a raw byte count"))
            return false;
        if (s.raw.size > kMaxRawBytes) return r.fail(at, "raw size " + std::to_string(s.raw.size) + " (at most 128)");
        if (truncated > 1) return r.fail(at + 2, "raw truncation flag " + std::to_string(truncated) + " (0 or 1)");
        if (n > kMaxRawBytes) return r.fail(at + 3, "raw byte count " + std::to_string(n) + " (at most 128)");
        s.raw.truncated = truncated != 0;
        if (!r.bytes(s.raw.bytes.data(), n, "raw bytes")) return false;
    }
    return true;
}

// Whether a handle was already listed (an added or removed device listed twice).
bool twice(Reader& r, std::unordered_set<std::uint64_t>& seen, DeviceHandle h, std::size_t at, const char* list) {
    if (seen.insert(handle_key(h)).second) return false;
    r.fail(at, "device " + std::to_string(h.index) + "." + std::to_string(h.generation) + " " + list + " twice");
    return true;
}

}  // namespace

void encode(const HubDelta& delta, std::vector<std::uint8_t>& out) {
    out.insert(out.end(), std::begin(kMagic), std::end(kMagic));
    put_count(out, delta.removed.size());
    for (DeviceHandle h : delta.removed) put_handle(out, h);
    put_count(out, delta.added.size());
    for (const MirroredDevice& m : delta.added) put_device(out, m);
    put_count(out, delta.statuses.size());
    for (const auto& [h, status] : delta.statuses) {
        put_handle(out, h);
        put_string(out, status);
    }
    put_count(out, delta.samples.size());
    for (const auto& [h, s] : delta.samples) put_sample(out, h, s);
}

Result<HubDelta> decode(std::span<const std::uint8_t> bytes) {
    Reader r(bytes);
    std::uint8_t magic[4] = {};
    if (!r.bytes(magic, 4, "the magic number")) return r.error();
    if (!std::equal(std::begin(magic), std::end(magic), std::begin(kMagic)))
        return Error{"hub delta: byte 0: not a hub delta (no VHD1 magic number)"};
    HubDelta d;
    std::size_t n = 0;
    std::unordered_set<std::uint64_t> seen;
    if (!r.count(n, kHandleBytes, "removed devices")) return r.error();
    d.removed.resize(n);
    for (DeviceHandle& h : d.removed) {
        const std::size_t at = r.offset();
        if (!r.handle(h) || twice(r, seen, h, at, "removed")) return r.error();
    }
    seen.clear();
    if (!r.count(n, kAddedBytes, "added devices")) return r.error();
    d.added.resize(n);
    for (MirroredDevice& m : d.added) {
        const std::size_t at = r.offset();
        if (!read_device(r, m) || twice(r, seen, m.handle, at, "added")) return r.error();
    }
    if (!r.count(n, kStatusBytes, "statuses")) return r.error();
    d.statuses.resize(n);
    for (auto& [h, status] : d.statuses)
        if (!r.handle(h) || !r.string(status, "a status")) return r.error();
    if (!r.count(n, kSampleBytes, "samples")) return r.error();
    d.samples.resize(n);
    for (auto& [h, s] : d.samples)
        if (!read_sample(r, h, s)) return r.error();
    if (r.left() > 0)
        return Error{"hub delta: byte " + std::to_string(r.offset()) + ": " + std::to_string(r.left()) +
                     " bytes after the delta's end"};
    return d;
}

}  // namespace vergence::devices::mirror
