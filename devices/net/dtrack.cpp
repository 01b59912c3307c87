#include "devices/net/dtrack.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <glm/mat3x3.hpp>

#include "devices/net/clock_offset.h"

namespace vergence::devices::net {

namespace {

// Bounds that no DTrack installation comes near; beyond them a line is malformed, so that a
// hostile datagram cannot make the parser or the receiver hold more than a few KiB per id.
constexpr std::int64_t kMaxCount = 4096;  // bodies, flysticks or markers in one line
constexpr std::int64_t kMaxId = 9999;
constexpr std::int64_t kMaxButtons = 256;
constexpr std::int64_t kMaxControllers = 64;
constexpr std::size_t kMaxBlock = kMaxButtons / 32 + kMaxControllers;
constexpr double kSecondsPerDay = 86400;

bool to_double(std::string_view t, double& v) {
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    return ec == std::errc() && end == t.data() + t.size() && std::isfinite(v);
}

bool to_int(std::string_view t, std::int64_t& v) {
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    return ec == std::errc() && end == t.data() + t.size() && !t.empty();
}

// One line after its keyword: bare numbers and [ ] blocks of numbers, separated by spaces.
class LineReader {
public:
    explicit LineReader(std::string_view s) : s_(s) {}

    bool integer(std::int64_t& v) { return to_int(token(), v); }
    bool number(double& v) { return to_double(token(), v); }
    // "[t0 t1 ...]" with exactly `n` tokens (n <= kMaxBlock) into out.
    bool block(std::size_t n, std::array<std::string_view, kMaxBlock>& out) {
        skip();
        if (pos_ >= s_.size() || s_[pos_] != '[') return false;
        ++pos_;
        for (std::size_t i = 0;; ++i) {
            skip();
            if (pos_ < s_.size() && s_[pos_] == ']') {
                ++pos_;
                return i == n;
            }
            if (i == n) return false;  // an extra field
            out[i] = token();
            if (out[i].empty()) return false;  // a missing bracket or a stray '['
        }
    }
    bool doubles(std::size_t n, double* v) {
        std::array<std::string_view, kMaxBlock> t;
        if (!block(n, t)) return false;
        for (std::size_t i = 0; i < n; ++i)
            if (!to_double(t[i], v[i])) return false;
        return true;
    }
    bool at_end() {
        skip();
        return pos_ == s_.size();
    }

private:
    void skip() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
    }
    std::string_view token() {
        skip();
        const std::size_t start = pos_;
        while (pos_ < s_.size() && s_[pos_] != ' ' && s_[pos_] != '\t' && s_[pos_] != '[' && s_[pos_] != ']') ++pos_;
        return s_.substr(start, pos_ - start);
    }

    std::string_view s_;
    std::size_t pos_ = 0;
};

// A count or id in range.
bool bounded(LineReader& r, std::int64_t max, std::int64_t& v) { return r.integer(v) && v >= 0 && v <= max; }

// A proper rotation, to the six decimals DTrack writes: columns orthonormal, determinant +1.
bool is_rotation(const glm::dmat3& m) {
    const glm::dmat3 e = glm::transpose(m) * m;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (std::abs(e[c][r] - (c == r ? 1.0 : 0.0)) > 1e-2) return false;
    return glm::determinant(m) > 0;
}

// [sx sy sz (eta theta phi)][b0 ... b8]: position in mm, the matrix column by column. An
// untracked target's matrix may be zeros (the manual says so for flysticks); a tracked one's
// must be a rotation.
bool read_pose(LineReader& r, bool with_angles, bool tracked, glm::dvec3& position_mm, glm::dmat3& rotation) {
    double s[6], b[9];
    if (!r.doubles(with_angles ? 6 : 3, s) || !r.doubles(9, b)) return false;
    position_mm = {s[0], s[1], s[2]};
    for (int c = 0; c < 3; ++c) rotation[c] = {b[3 * c], b[3 * c + 1], b[3 * c + 2]};
    if (!tracked) rotation = glm::dmat3(1.0);
    return !tracked || is_rotation(rotation);
}

bool unique_ids(std::vector<int> ids) {
    std::sort(ids.begin(), ids.end());
    return std::adjacent_find(ids.begin(), ids.end()) == ids.end();
}

// 6d <n> [id qu][sx sy sz eta theta phi][b0 ... b8] ... (manual B.2.3; DTrackParser::parseLine_6d)
bool parse_6d(LineReader& r, DtrackFrame& f) {
    std::int64_t n;
    if (!bounded(r, kMaxCount, n)) return false;
    std::vector<DtrackBody> bodies;
    std::vector<int> ids;
    std::array<std::string_view, kMaxBlock> t;
    for (std::int64_t i = 0; i < n; ++i) {
        DtrackBody b;
        std::int64_t id;
        if (!r.block(2, t) || !to_int(t[0], id) || id < 0 || id > kMaxId || !to_double(t[1], b.quality)) return false;
        b.id = static_cast<int>(id);
        if (!read_pose(r, true, b.quality >= 0, b.position_mm, b.rotation)) return false;
        bodies.push_back(b);
        ids.push_back(b.id);
    }
    if (!r.at_end() || !unique_ids(ids)) return false;
    f.bodies.insert(f.bodies.end(), bodies.begin(), bodies.end());
    return true;
}

// One flystick's [bt0 ... ct0 ...]: ceil(nbt / 32) button words, bit j of word k button
// 32 k + j, then nct controllers (manual B.2.5; DTrackParser::parseLine_6df2).
bool read_flystick_inputs(LineReader& r, DtrackFlystick& s, std::int64_t nbt, std::int64_t nct) {
    const std::size_t words = static_cast<std::size_t>((nbt + 31) / 32);
    std::array<std::string_view, kMaxBlock> t;
    if (!r.block(words + static_cast<std::size_t>(nct), t)) return false;
    s.buttons.assign(static_cast<std::size_t>(nbt), false);
    for (std::size_t w = 0; w < words; ++w) {
        std::int64_t bits;
        if (!to_int(t[w], bits) || bits < 0 || bits > 0xffffffffLL) return false;
        for (std::size_t j = 0; j < 32 && 32 * w + j < s.buttons.size(); ++j) s.buttons[32 * w + j] = (bits >> j) & 1;
    }
    s.controllers.resize(static_cast<std::size_t>(nct));
    for (std::size_t c = 0; c < s.controllers.size(); ++c)
        if (!to_double(t[words + c], s.controllers[c]) || std::abs(s.controllers[c]) > 1.0 + 1e-6) return false;
    return true;
}

// 6df2 <defined> <n> [id qu nbt nct][sx sy sz][b0 ... b8][bt0 ... ct0 ...] ...
bool parse_6df2(LineReader& r, DtrackFrame& f) {
    std::int64_t defined, n;
    if (!bounded(r, kMaxCount, defined) || !bounded(r, defined, n)) return false;
    std::vector<DtrackFlystick> sticks;
    std::array<std::string_view, kMaxBlock> t;
    for (std::int64_t i = 0; i < n; ++i) {
        DtrackFlystick s;
        std::int64_t id, nbt, nct;
        if (!r.block(4, t) || !to_int(t[0], id) || !to_double(t[1], s.quality) || !to_int(t[2], nbt) ||
            !to_int(t[3], nct))
            return false;
        // The SDK takes the i-th flystick to have id i (it rejects the line otherwise).
        if (id != i || nbt < 0 || nbt > kMaxButtons || nct < 0 || nct > kMaxControllers) return false;
        s.id = static_cast<int>(id);
        if (!read_pose(r, false, s.quality >= 0, s.position_mm, s.rotation)) return false;
        if (!read_flystick_inputs(r, s, nbt, nct)) return false;
        sticks.push_back(std::move(s));
    }
    if (!r.at_end()) return false;
    for (auto& s : sticks) f.flysticks.push_back(std::move(s));
    return true;
}

// 3d <n> [id qu][x y z] ... (DTrackParser::parseLine_3d): counted, not kept.
bool parse_3d(LineReader& r, DtrackFrame& f) {
    std::int64_t n;
    if (!bounded(r, kMaxCount, n)) return false;
    std::array<std::string_view, kMaxBlock> t;
    for (std::int64_t i = 0; i < n; ++i) {
        std::int64_t id;
        double q, x[3];
        if (!r.block(2, t) || !to_int(t[0], id) || id < 0 || !to_double(t[1], q) || !r.doubles(3, x)) return false;
    }
    if (!r.at_end()) return false;
    f.markers += static_cast<int>(n);
    return true;
}

// fr <n>, ts <s>, 6dcal <n>: one number each.
bool parse_scalar(std::string_view key, LineReader& r, DtrackFrame& f) {
    if (key == "fr") {
        std::int64_t v;
        if (!r.integer(v) || v < 0 || !r.at_end()) return false;
        f.frame = static_cast<std::uint64_t>(v);
    } else if (key == "ts") {
        // Seconds since midnight UTC (manual B.2.2); 86400 and a little more for a leap second.
        double v;
        if (!r.number(v) || v < 0 || v > kSecondsPerDay + 1 || !r.at_end()) return false;
        f.timestamp_s = v;
    } else {
        std::int64_t v;
        if (!bounded(r, kMaxCount, v) || !r.at_end()) return false;
        f.calibrated_bodies = static_cast<int>(v);
    }
    return true;
}

enum class LineKind { scalar, bodies, flysticks, markers, other };

LineKind kind_of(std::string_view key) {
    if (key == "fr" || key == "ts" || key == "6dcal") return LineKind::scalar;
    if (key == "6d") return LineKind::bodies;
    if (key == "6df2") return LineKind::flysticks;
    if (key == "3d") return LineKind::markers;
    return LineKind::other;  // 6df, 6di, 6dmt, 6dmt2, 6dmtr, 6dj, gl, glcal, and what comes later
}

void parse_line(std::string_view line, DtrackFrame& f) {
    const std::size_t space = line.find_first_of(" \t");
    const std::string_view key = line.substr(0, space);
    const LineKind kind = kind_of(key);
    if (kind == LineKind::other) {
        ++f.skipped_lines;
        return;
    }
    LineReader r(space == std::string_view::npos ? std::string_view() : line.substr(space));
    bool ok = false;
    switch (kind) {
        case LineKind::scalar: ok = parse_scalar(key, r, f); break;
        case LineKind::bodies: ok = parse_6d(r, f); break;
        case LineKind::flysticks: ok = parse_6df2(r, f); break;
        case LineKind::markers: ok = parse_3d(r, f); break;
        case LineKind::other: break;
    }
    if (!ok) ++f.malformed_lines;
}

}  // namespace

DtrackFrame parse_dtrack(std::string_view datagram) {
    DtrackFrame f;
    // The SDK reads up to a NUL; lines end in CR LF, a bare LF or CR ends one as well.
    datagram = datagram.substr(0, datagram.find('\0'));
    std::size_t pos = 0;
    while (pos < datagram.size()) {
        std::size_t end = datagram.find_first_of("\r\n", pos);
        if (end == std::string_view::npos) end = datagram.size();
        const std::string_view line = datagram.substr(pos, end - pos);
        pos = end + 1;
        if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
        ++f.lines;
        parse_line(line, f);
    }
    return f;
}

glm::dquat rotation_quaternion(const glm::dmat3& m) {
    // Shepperd (1978), "Quaternion from rotation matrix", J. Guidance and Control 1(3): the
    // component of largest magnitude first, from the trace or a diagonal element, the others
    // from sums and differences of the off-diagonal elements. glm: m[column][row].
    const double t = m[0][0] + m[1][1] + m[2][2];
    glm::dquat q;
    if (t >= m[0][0] && t >= m[1][1] && t >= m[2][2]) {
        const double s = 2 * std::sqrt(std::max(1 + t, 0.0));
        q = {s / 4, (m[1][2] - m[2][1]) / s, (m[2][0] - m[0][2]) / s, (m[0][1] - m[1][0]) / s};
    } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
        const double s = 2 * std::sqrt(std::max(1 + m[0][0] - m[1][1] - m[2][2], 0.0));
        q = {(m[1][2] - m[2][1]) / s, s / 4, (m[1][0] + m[0][1]) / s, (m[2][0] + m[0][2]) / s};
    } else if (m[1][1] >= m[2][2]) {
        const double s = 2 * std::sqrt(std::max(1 - m[0][0] + m[1][1] - m[2][2], 0.0));
        q = {(m[2][0] - m[0][2]) / s, (m[1][0] + m[0][1]) / s, s / 4, (m[2][1] + m[1][2]) / s};
    } else {
        const double s = 2 * std::sqrt(std::max(1 - m[0][0] - m[1][1] + m[2][2], 0.0));
        q = {(m[0][1] - m[1][0]) / s, (m[2][0] + m[0][2]) / s, (m[2][1] + m[1][2]) / s, s / 4};
    }
    const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!(n > 1e-12) || !std::isfinite(n)) return {1, 0, 0, 0};
    q = {q.w / n, q.x / n, q.y / n, q.z / n};
    return q.w < 0 ? glm::dquat(-q.w, -q.x, -q.y, -q.z) : q;
}

// ---- The address ----

namespace {

Error address_error(std::string_view spec, std::string_view what) {
    return Error{"dtrack address \"" + std::string(spec) + "\": " + std::string(what) +
                 "; expected [ADDR:]PORT[#ID], e.g. 5000, 0.0.0.0:5000 or 127.0.0.1:5000#1 (ADDR an IPv4 "
                 "address, PORT 1..65535 or 0 for any free port, ID a body or flystick number from 0)"};
}

bool digits(std::string_view s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The value of a string of digits, or max + 1 where it is larger than max (max < INT_MAX).
std::optional<int> number_up_to(std::string_view s, int max) {
    if (!digits(s)) return std::nullopt;
    int v = 0;
    for (const char c : s)
        if ((v = v * 10 + (c - '0')) > max) return max + 1;
    return v;
}

bool is_dotted_quad(std::string_view s) {
    for (int part = 0; part < 4; ++part) {
        const std::size_t dot = part < 3 ? s.find('.') : s.size();
        if (dot == std::string_view::npos) return false;
        const std::string_view p = s.substr(0, dot);
        const std::optional<int> v = number_up_to(p, 255);
        if (!v || *v > 255 || (p.size() > 1 && p[0] == '0')) return false;
        s = dot < s.size() ? s.substr(dot + 1) : std::string_view();
    }
    return true;
}

}  // namespace

Result<DtrackAddress> parse_dtrack_address(std::string_view spec) {
    DtrackAddress a;
    std::string_view rest = spec;
    if (const std::size_t hash = rest.find('#'); hash != std::string_view::npos) {
        const std::optional<int> id = number_up_to(rest.substr(hash + 1), 1'000'000);
        if (!id || *id > 1'000'000) return address_error(spec, "the ID after '#' is not a non-negative integer");
        a.id = *id;
        rest = rest.substr(0, hash);
    }
    if (const std::size_t colon = rest.rfind(':'); colon != std::string_view::npos) {
        const std::string_view addr = rest.substr(0, colon);
        if (!is_dotted_quad(addr)) return address_error(spec, "\"" + std::string(addr) + "\" is not an IPv4 address");
        a.bind = std::string(addr);
        rest = rest.substr(colon + 1);
    }
    if (rest.empty()) return address_error(spec, "no PORT");
    const std::optional<int> port = number_up_to(rest, 65535);
    if (!port) return address_error(spec, "the PORT is not a number");
    if (*port > 65535) return address_error(spec, "the PORT is above 65535");
    a.port = static_cast<std::uint16_t>(*port);
    return a;
}

// ---- The receiver ----

struct DtrackReceiver::Impl {
    Impl(Clock& c, NetSink s) : clock(c), sink(std::move(s)) {}
    ~Impl() {
        if (fd >= 0) ::close(fd);
    }

    void run();
    void on_datagram(std::string_view text, Time arrival, const std::string& from);
    void on_silence(Time now);
    Time sender_time(double ts_s);
    void flystick_events(const DtrackFlystick& s, const std::function<void(NetEvent)>& emit);

    Clock& clock;
    NetSink sink;
    int fd = -1;
    std::uint16_t port = 0;
    std::string where;  // ADDR:PORT, for messages
    std::atomic<bool> stop{false};
    std::thread thread;
    mutable std::mutex mutex;
    NetStats stats;  // under mutex

    // Reader thread only.
    OffsetEstimator estimator;
    bool connected = false, ever_connected = false;
    Time last_arrival = 0;
    std::optional<Time> last_sender;  // ns since the first day's midnight
    Time day_offset = 0;
    std::map<int, std::vector<bool>> buttons;  // by flystick id, as last reported
    std::set<int> sensors;
};

namespace {

constexpr Duration kSilence = kNanosPerSecond;  // no datagram for this long: disconnected
constexpr int kPollMs = 100;  // how soon the thread sees a stop request

NetPose to_pose(double quality, const glm::dvec3& position_mm, const glm::dmat3& rotation) {
    NetPose p;
    p.tracked = quality >= 0;
    if (p.tracked) {
        p.position = position_mm / 1000.0;
        p.orientation = rotation_quaternion(rotation);
    }
    return p;
}

std::string bind_advice(int err) {
    switch (err) {
        case EADDRINUSE: return " (another program, or another dtrack source, has this port: pick another PORT)";
        case EADDRNOTAVAIL:
            return " (not an address of this machine: use one of its own, 0.0.0.0 for all, or leave ADDR out)";
        case EACCES: return " (ports below 1024 need privileges: pick a PORT above 1023 and set DTrack's output to it)";
        default: return "";
    }
}

}  // namespace

Time DtrackReceiver::Impl::sender_time(double ts_s) {
    // ts restarts at 0 at midnight UTC (manual B.2.2): a step back of more than half a day is
    // the next day, not the clock running backwards.
    Time t = from_seconds(ts_s) + day_offset;
    if (last_sender && t < *last_sender - from_seconds(kSecondsPerDay / 2)) {
        day_offset += from_seconds(kSecondsPerDay);
        t += from_seconds(kSecondsPerDay);
    }
    last_sender = t;
    return t;
}

void DtrackReceiver::Impl::flystick_events(const DtrackFlystick& s, const std::function<void(NetEvent)>& emit) {
    NetEvent e;
    e.kind = NetEvent::Kind::pose;
    e.sensor = s.id;
    e.flystick = true;
    e.pose = to_pose(s.quality, s.position_mm, s.rotation);
    emit(e);
    // Buttons that changed since the last datagram; on the first, those pressed.
    std::vector<bool>& last = buttons[s.id];
    for (std::size_t i = 0; i < s.buttons.size(); ++i) {
        const bool before = i < last.size() && last[i];
        if (s.buttons[i] == before) continue;
        NetEvent b;
        b.kind = NetEvent::Kind::button;
        b.sensor = s.id;
        b.flystick = true;
        b.index = static_cast<int>(i);
        b.pressed = s.buttons[i];
        emit(b);
    }
    last = s.buttons;
    if (s.controllers.empty()) return;
    NetEvent a;
    a.kind = NetEvent::Kind::analog;
    a.sensor = s.id;
    a.flystick = true;
    a.values = s.controllers;
    emit(a);
}

void DtrackReceiver::Impl::on_datagram(std::string_view text, Time arrival, const std::string& from) {
    const DtrackFrame f = parse_dtrack(text);
    const std::optional<Time> sent = f.timestamp_s ? std::optional<Time>(sender_time(*f.timestamp_s)) : std::nullopt;
    const bool connecting = !connected;
    last_arrival = arrival;
    for (const DtrackBody& b : f.bodies) sensors.insert(b.id);
    for (const DtrackFlystick& s : f.flysticks) sensors.insert(s.id);
    {
        // Before the events, so that whoever sees an event sees the stats that include it.
        const std::lock_guard lock(mutex);
        stats.messages += static_cast<std::uint64_t>(f.lines);
        stats.malformed += static_cast<std::uint64_t>(f.malformed_lines);
        stats.unknown += static_cast<std::uint64_t>(f.skipped_lines);
        if (stats.sensors.size() != sensors.size()) stats.sensors.assign(sensors.begin(), sensors.end());
        stats.state = "receiving";
        if (connecting && ever_connected) ++stats.reconnects;
    }
    connected = ever_connected = true;

    const auto emit = [&](NetEvent e) {
        e.arrival = arrival;
        e.time = sent ? estimator.place(*sent, arrival) : estimator.place_arrival(arrival);
        sink(e);
    };
    if (connecting) {
        NetEvent c;
        c.kind = NetEvent::Kind::connected;
        c.detail = "DTrack datagrams from " + from + " on " + where;
        emit(c);
    }
    for (const DtrackBody& b : f.bodies) {
        NetEvent e;
        e.kind = NetEvent::Kind::pose;
        e.sensor = b.id;
        e.pose = to_pose(b.quality, b.position_mm, b.rotation);
        emit(e);
    }
    // DTrack leaves a calibrated body it does not see out of the 6d line (its SDK reads every
    // body as not tracked before each 6d line): those of the 6dcal count that are missing are
    // not tracked.
    if (f.calibrated_bodies)
        for (int id = 0; id < *f.calibrated_bodies && id < 4096; ++id) {
            const bool listed =
                std::any_of(f.bodies.begin(), f.bodies.end(), [id](const DtrackBody& b) { return b.id == id; });
            if (listed) continue;
            NetEvent e;
            e.kind = NetEvent::Kind::pose;
            e.sensor = id;
            e.pose = to_pose(-1, glm::dvec3(0.0), glm::dmat3(1.0));
            emit(e);
        }
    for (const DtrackFlystick& s : f.flysticks) flystick_events(s, emit);
}

void DtrackReceiver::Impl::on_silence(Time now) {
    if (!connected || now - last_arrival < kSilence) return;
    connected = false;
    {
        const std::lock_guard lock(mutex);
        stats.state = "silent";
    }
    NetEvent e;
    e.kind = NetEvent::Kind::disconnected;
    e.arrival = now;
    e.time = estimator.place_arrival(now);
    e.detail = "no DTrack datagram on " + where + " for 1 s";
    sink(e);
}

void DtrackReceiver::Impl::run() {
    std::vector<char> buffer(65536);  // the largest UDP payload fits
    while (!stop.load(std::memory_order_relaxed)) {
        pollfd p{fd, POLLIN, 0};
        const int r = ::poll(&p, 1, kPollMs);
        if (r < 0 && errno != EINTR) {
            const std::lock_guard lock(mutex);
            stats.state = std::string("failed: ") + std::strerror(errno);
            return;
        }
        if (r > 0 && (p.revents & POLLIN)) {
            sockaddr_in peer{};
            socklen_t len = sizeof peer;
            const ssize_t n =
                ::recvfrom(fd, buffer.data(), buffer.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&peer), &len);
            const Time arrival = clock.now();
            if (n >= 0) {
                char ip[INET_ADDRSTRLEN] = "?";
                ::inet_ntop(AF_INET, &peer.sin_addr, ip, sizeof ip);
                on_datagram(std::string_view(buffer.data(), static_cast<std::size_t>(n)), arrival,
                            std::string(ip) + ":" + std::to_string(ntohs(peer.sin_port)));
            }
        }
        on_silence(clock.now());
    }
}

Result<std::unique_ptr<DtrackReceiver>> DtrackReceiver::start(const DtrackAddress& address, Clock& clock,
                                                              NetSink sink) {
    auto impl = std::make_unique<Impl>(clock, std::move(sink));
    impl->where = address.bind + ":" + std::to_string(address.port);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(address.port);
    if (::inet_pton(AF_INET, address.bind.c_str(), &sa.sin_addr) != 1)
        return Error{"dtrack: \"" + address.bind + "\" is not an IPv4 address (use e.g. 127.0.0.1 or 0.0.0.0)"};
    impl->fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (impl->fd < 0) return Error{"dtrack: cannot open a UDP socket: " + std::string(std::strerror(errno))};
    if (::bind(impl->fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
        const int err = errno;
        return Error{"dtrack: cannot bind UDP " + impl->where + ": " + std::strerror(err) + bind_advice(err)};
    }
    socklen_t len = sizeof sa;
    ::getsockname(impl->fd, reinterpret_cast<sockaddr*>(&sa), &len);
    impl->port = ntohs(sa.sin_port);
    impl->where = address.bind + ":" + std::to_string(impl->port);
    impl->stats.state = "waiting for the server";
    Impl* raw = impl.get();
    impl->thread = std::thread([raw] { raw->run(); });
    return std::unique_ptr<DtrackReceiver>(new DtrackReceiver(std::move(impl)));
}

DtrackReceiver::DtrackReceiver(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

DtrackReceiver::~DtrackReceiver() {
    impl_->stop.store(true);
    if (impl_->thread.joinable()) impl_->thread.join();
}

NetStats DtrackReceiver::stats() const {
    const std::lock_guard lock(impl_->mutex);
    return impl_->stats;
}

std::uint16_t DtrackReceiver::port() const { return impl_->port; }

}  // namespace vergence::devices::net
