#include "tests/support/vrpn_peer.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <numbers>
#include <thread>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "base/clock.h"
#include "base/time.h"

namespace vergence::test {

namespace {

// System message types (VRPN.md "System messages"; vrpn_Connection.h:104-108).
constexpr std::int32_t kSenderDescription = -1;
constexpr std::int32_t kTypeDescription = -2;
constexpr std::int32_t kUdpDescription = -3;
constexpr std::size_t kHeaderBytes = 24;
constexpr std::size_t kDatagramBytes = 1472;  // one Ethernet MTU's UDP payload
constexpr std::size_t kCookieBytes = 24;
constexpr std::uint32_t kMaxClientMessage = 1 << 20;

// Our type ids: the four connection types VRPN registers first (ids 0-3, VRPN.md pitfall 6),
// then the device types by the names of vrpn_Tracker.C, vrpn_Button.C, vrpn_Analog.C and
// vrpn_BaseClass.C. kUnknownType is never described: the garbage mode's unknown type id.
enum Type : std::int32_t {
    kPosQuat = 4,
    kVelocity,
    kAcceleration,
    kButtonChange,
    kButtonStates,
    kAnalogChannel,
    kPing,
    kPong,
    kText,
    kTypeCount,
    kUnknownType = 77,
};
const char* const kTypeNames[kTypeCount] = {"VRPN_Connection_Got_First_Connection",
                                            "VRPN_Connection_Got_Connection",
                                            "VRPN_Connection_Dropped_Connection",
                                            "VRPN_Connection_Dropped_Last_Connection",
                                            "vrpn_Tracker Pos_Quat",
                                            "vrpn_Tracker Velocity",
                                            "vrpn_Tracker Acceleration",
                                            "vrpn_Button Change",
                                            "vrpn_Button States",
                                            "vrpn_Analog Channel",
                                            "vrpn_Base ping_message",
                                            "vrpn_Base pong_message",
                                            "vrpn_Base text_message"};
constexpr std::int32_t kGarbageSender = 99;  // the sender id of the description without NUL

struct WallTime {
    std::int64_t sec = 0, usec = 0;
};

// Header times are the sender's wall clock (VRPN.md pitfall 5: gettimeofday).
WallTime wall_now() {
    timeval tv{};
    ::gettimeofday(&tv, nullptr);
    return {tv.tv_sec, tv.tv_usec};
}

void put32(std::string& b, std::uint32_t v) {
    const std::uint32_t n = htonl(v);
    b.append(reinterpret_cast<const char*>(&n), 4);
}

// A big-endian IEEE double (vrpn_htond, vrpn_Shared.C:203-237).
void put_double(std::string& b, double d) {
    std::uint64_t u = 0;
    std::memcpy(&u, &d, 8);
    for (int i = 7; i >= 0; --i) b.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
}

std::uint32_t get32(const char* p) {
    std::uint32_t n = 0;
    std::memcpy(&n, p, 4);
    return ntohl(n);
}

std::string name_payload(const std::string& name, bool with_nul = true) {
    std::string b;
    put32(b, static_cast<std::uint32_t>(name.size() + (with_nul ? 1 : 0)));
    b += name;
    if (with_nul) b.push_back('\0');
    return b;
}

struct Message {
    std::int32_t sender = 0;
    std::int32_t type = 0;
    std::string payload;
    bool low_latency = false;
    WallTime time;
};

// marshall_message (VRPN.md "Message framing"): length counts the unpadded payload; the
// padding up to 8 is left as junk, as VRPN does not clear it.
std::string marshal(const Message& m, std::uint32_t sequence) {
    std::string b;
    put32(b, static_cast<std::uint32_t>(kHeaderBytes + m.payload.size()));
    put32(b, static_cast<std::uint32_t>(m.time.sec));
    put32(b, static_cast<std::uint32_t>(m.time.usec));
    put32(b, static_cast<std::uint32_t>(m.sender));
    put32(b, static_cast<std::uint32_t>(m.type));
    put32(b, sequence);
    b += m.payload;
    for (std::size_t i = 0; b.size() % 8 != 0; ++i) b.push_back(static_cast<char>(0xa5 ^ i));
    return b;
}

std::string pos_quat_payload(int sensor, const VrpnSensorPose& p, std::size_t keep = 64) {
    std::string b;
    put32(b, static_cast<std::uint32_t>(sensor));
    put32(b, static_cast<std::uint32_t>(sensor));  // the filler is a copy of the sensor (VRPN.md)
    for (double v : p.pos) put_double(b, v);
    for (double v : p.quat) put_double(b, v);
    b.resize(keep);
    return b;
}

std::array<double, 4> quat_mul(const std::array<double, 4>& a, const std::array<double, 4>& b) {
    return {
        a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1], a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
        a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3], a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

std::string addr_text(const sockaddr_in& a) {
    char ip[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
    return std::string(ip) + ":" + std::to_string(ntohs(a.sin_port));
}

sockaddr_in loopback(int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
}

int bound_socket(int type, int port) {
    const int fd = ::socket(AF_INET, type | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    const sockaddr_in a = loopback(port);
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

int local_port(int fd) {
    sockaddr_in a{};
    socklen_t n = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    return ntohs(a.sin_port);
}

void set_send_timeout(int fd, double s) {
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(s);
    tv.tv_usec = static_cast<suseconds_t>((s - static_cast<double>(tv.tv_sec)) * 1e6);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

struct Connection {
    int fd = -1;
    int udp_fd = -1;  // lob mode: our inbound UDP socket, also what low-latency traffic leaves by
    std::string addr;
    std::string lob_key;  // "<ip> <port>" of the lob that made it (lob mode)
    bool tcp_only = true;
    bool ready = false;  // past the cookie exchange
    bool udp_known = false;
    sockaddr_in udp_to{};
    std::string in;
    std::uint32_t tcp_sequence = 0, udp_sequence = 0;
    std::map<std::int32_t, std::string> their_senders, their_types;
    std::string drop_reason;  // set: to be closed
};

struct DeviceClock {
    Time origin = 0;
    double rate_hz = 1;
    std::int64_t n = 0;  // the next tick
    Time due() const { return grid_time(origin, n, rate_hz); }
};

}  // namespace

VrpnSensorPose VrpnCircleMotion::at(int sensor, double t_s) const {
    const double phase = 2 * std::numbers::pi * orbit_hz * t_s + sensor * phase_step_rad;
    const double half = std::numbers::pi * spin_hz * t_s;
    VrpnSensorPose p;
    p.pos = {radius_m * std::cos(phase), radius_m * std::sin(phase), base_z_m + sensor * spacing_m};
    p.quat = {0, 0, std::sin(half), std::cos(half)};
    return p;
}

std::string vrpn_cookie(const std::string& version) {
    std::string c = "vrpn: ver. " + version + "  0";  // two spaces, then the log mode
    c.resize(kCookieBytes, '\0');
    return c;
}

struct VrpnPeer::Impl {
    VrpnPeerConfig config;
    int port = 0;
    int tcp_listen = -1, udp_lob = -1;
    int wake[2] = {-1, -1};
    std::FILE* log = nullptr;
    std::vector<std::string> senders;  // our sender names by id
    std::vector<Connection> connections;
    std::vector<DeviceClock> tracker_clocks, analog_clocks;
    std::vector<std::vector<int>> button_states;
    std::vector<std::pair<std::size_t, VrpnButtonEvent>> button_script;  // (device, event), by time
    std::size_t next_button = 0;
    SteadyClock clock;
    Time start_time = 0;
    std::thread thread;
    std::atomic<bool> stopping{false};
    std::atomic<int> ready_count{0};
    std::atomic<std::int64_t> ticks{0};
    std::atomic<double> restart_pause{-1};
    std::atomic<int> restarts_done{0};
    std::mutex fds_mutex;  // guards live_fds: stop() shuts them down from another thread
    std::vector<int> live_fds;

    void log_line(const char* kind, const WallTime& t, const std::string& rest) {
        if (log)
            std::fprintf(log, "%s %lld.%06lld %s\n", kind, static_cast<long long>(t.sec),
                         static_cast<long long>(t.usec), rest.c_str());
    }
    static std::string g(double v) {
        char b[32];
        std::snprintf(b, sizeof b, "%.17g", v);
        return b;
    }

    Status listen_on(int wanted);
    void close_all();
    void run();
    void serve_once();
    void poll_sockets(Time until);
    void accept_tcp();
    void read_lob();
    void read_connection(Connection& c);
    void handle_client_message(Connection& c, std::int32_t sender, std::int32_t type, const std::string& payload);
    void on_ready(Connection& c);
    void add_connection(int fd, const sockaddr_in& from, bool tcp_only, const std::string& lob_key);
    void remember_fd(int fd);
    void forget_fd(int fd);
    void send_tcp(Connection& c, const std::string& bytes);
    // Delivers messages to every ready connection; returns how many had them.
    int deliver(const std::vector<Message>& messages, bool udp_garbage = false);
    void tick_tracker(std::size_t k, double t_s);
    void tick_analog(std::size_t k, double t_s);
    void fire_button(std::size_t device, const VrpnButtonEvent& e);
    void garbage_messages(std::vector<Message>& out, std::int32_t tracker_sender);
    Message states_message(std::size_t device);
    std::int32_t sender_id(const std::string& name) const;
    void do_restart(double pause_s);
    void reap();
};

void VrpnPeer::Impl::remember_fd(int fd) {
    std::lock_guard lock(fds_mutex);
    live_fds.push_back(fd);
}

void VrpnPeer::Impl::forget_fd(int fd) {
    std::lock_guard lock(fds_mutex);
    live_fds.erase(std::remove(live_fds.begin(), live_fds.end(), fd), live_fds.end());
}

Status VrpnPeer::Impl::listen_on(int wanted) {
    // TCP and UDP on one number (VRPN.md "What a server looks like"); 0 tries free TCP ports
    // until UDP has the same one free.
    for (int attempt = 0; attempt < 50; ++attempt) {
        const int t = bound_socket(SOCK_STREAM, wanted);
        if (t < 0) continue;
        const int p = local_port(t);
        const int u = bound_socket(SOCK_DGRAM, p);
        if (u < 0 || ::listen(t, 16) != 0) {
            ::close(t);
            if (u >= 0) ::close(u);
            if (wanted != 0) break;
            continue;
        }
        tcp_listen = t;
        udp_lob = u;
        port = p;
        log_line("listening", wall_now(), std::to_string(p));
        return {};
    }
    return Error{"vrpn_peer: cannot listen on TCP and UDP 127.0.0.1:" + std::to_string(wanted) + ": " +
                 std::strerror(errno)};
}

std::int32_t VrpnPeer::Impl::sender_id(const std::string& name) const {
    for (std::size_t i = 0; i < senders.size(); ++i)
        if (senders[i] == name) return static_cast<std::int32_t>(i);
    return -1;
}

void VrpnPeer::Impl::add_connection(int fd, const sockaddr_in& from, bool tcp_only, const std::string& lob_key) {
    set_send_timeout(fd, config.send_timeout_s);
    if (config.send_buffer_bytes > 0)
        ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &config.send_buffer_bytes, sizeof config.send_buffer_bytes);
    Connection c;
    c.fd = fd;
    c.addr = addr_text(from);
    c.tcp_only = tcp_only;
    c.lob_key = lob_key;
    remember_fd(fd);
    log_line("connect", wall_now(), std::string(tcp_only ? "tcp " : "lob ") + c.addr);
    connections.push_back(std::move(c));
    // Each side sends its cookie at once (VRPN.md "Cookie").
    send_tcp(connections.back(), vrpn_cookie(config.wrong_cookie ? "08.00" : "07.38"));
}

void VrpnPeer::Impl::send_tcp(Connection& c, const std::string& bytes) {
    // Blocking, as VRPN's is (vrpn_Connection.C:3369-3381), up to SO_SNDTIMEO.
    std::size_t done = 0;
    while (done < bytes.size() && c.drop_reason.empty()) {
        const ssize_t n = ::send(c.fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
        if (n > 0) {
            done += static_cast<std::size_t>(n);
        } else if (n < 0 && errno == EINTR) {
            continue;
        } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            c.drop_reason = "send_timeout";
        } else {
            c.drop_reason = stopping ? "stopping" : "send_error";
        }
    }
}

void VrpnPeer::Impl::accept_tcp() {
    sockaddr_in from{};
    socklen_t n = sizeof from;
    const int fd = ::accept4(tcp_listen, reinterpret_cast<sockaddr*>(&from), &n, SOCK_CLOEXEC);
    if (fd < 0) return;
    // A client that connects to the TCP port is a tcp:// client: no UDP ever (VRPN.md).
    add_connection(fd, from, true, "");
}

void VrpnPeer::Impl::read_lob() {
    char buf[512];
    sockaddr_in from{};
    socklen_t n = sizeof from;
    const ssize_t got = ::recvfrom(udp_lob, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &n);
    if (got <= 0) return;
    buf[got] = '\0';
    // "<ip> <port>\0", read with sscanf("%199s %d"); ports below 1024 refused (:5864-5885).
    char ip[200] = {};
    int tcp_port = 0;
    if (std::sscanf(buf, "%199s %d", ip, &tcp_port) != 2 || tcp_port < 1024 || tcp_port > 65535) {
        log_line("lob_refused", wall_now(), std::string(buf));
        return;
    }
    const std::string key = std::string(ip) + " " + std::to_string(tcp_port);
    for (const Connection& c : connections)
        if (c.lob_key == key && c.drop_reason.empty()) return;  // a re-lob of one we answered
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(tcp_port));
    if (::inet_pton(AF_INET, ip, &to.sin_addr) != 1) {
        log_line("lob_refused", wall_now(), std::string(buf));
        return;
    }
    // The connect-back (:5961), given 2 s.
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) return;
    int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    if (rc != 0 && errno == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        int err = 0;
        socklen_t len = sizeof err;
        if (::poll(&p, 1, 2000) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0) rc = 0;
    }
    if (rc != 0) {
        ::close(fd);
        log_line("drop", wall_now(), addr_text(to) + " connect_failed");
        return;
    }
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    add_connection(fd, to, false, key);
}

void VrpnPeer::Impl::read_connection(Connection& c) {
    char buf[8192];
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n == 0) {
        c.drop_reason = "closed_by_client";
        return;
    }
    if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c.drop_reason = "recv_error";
        return;
    }
    c.in.append(buf, static_cast<std::size_t>(n));
    if (!c.ready) {
        if (c.in.size() < kCookieBytes) return;
        // Only up to the last '.' counts: the major version (:2688-2719).
        const std::string theirs = c.in.substr(0, kCookieBytes);
        const std::string ours = vrpn_cookie();
        const std::size_t major = ours.rfind('.', 16) + 1;
        c.in.erase(0, kCookieBytes);
        if (!config.wrong_cookie && theirs.compare(0, major, ours, 0, major) != 0) {
            c.drop_reason = "bad_cookie";
            return;
        }
        on_ready(c);
    }
    while (c.drop_reason.empty() && c.in.size() >= kHeaderBytes) {
        const std::uint32_t length = get32(c.in.data());
        if (length < kHeaderBytes || length > kMaxClientMessage) {
            c.drop_reason = "bad_length";
            return;
        }
        const std::size_t padded = (length + 7) / 8 * 8;
        if (c.in.size() < padded) return;
        const auto sender = static_cast<std::int32_t>(get32(c.in.data() + 12));
        const auto type = static_cast<std::int32_t>(get32(c.in.data() + 16));
        const std::string payload = c.in.substr(kHeaderBytes, length - kHeaderBytes);
        c.in.erase(0, padded);
        handle_client_message(c, sender, type, payload);
    }
}

void VrpnPeer::Impl::handle_client_message(Connection& c, std::int32_t sender, std::int32_t type,
                                           const std::string& payload) {
    auto text = [&](std::size_t from) {
        const std::string s = payload.substr(std::min(from, payload.size()));
        return s.substr(0, s.find('\0'));
    };
    if (type == kSenderDescription) {
        c.their_senders[sender] = text(4);
    } else if (type == kTypeDescription) {
        c.their_types[sender] = text(4);
    } else if (type == kUdpDescription) {
        // The sender field holds the client's UDP port, the payload its IP (:3413-3449). A
        // tcp:// endpoint uses no UDP at all (:3818, :4088).
        if (c.tcp_only) return;
        sockaddr_in to{};
        to.sin_family = AF_INET;
        to.sin_port = htons(static_cast<std::uint16_t>(sender));
        if (::inet_pton(AF_INET, text(0).c_str(), &to.sin_addr) != 1) return;
        c.udp_to = to;
        c.udp_known = true;
        log_line("udp", wall_now(), addr_text(to));
    } else if (type >= 0 && c.their_types[type] == kTypeNames[kPing]) {
        const std::string name = c.their_senders[sender];
        const std::int32_t ours = sender_id(name);
        if (ours < 0) return;
        const WallTime now = wall_now();
        std::string out = marshal({ours, kPong, "", false, now}, c.tcp_sequence++);
        log_line("pong", now, name);
        // A button answers a ping with its States too (vrpn_Button.C:441-453).
        for (std::size_t b = 0; b < config.buttons.size(); ++b)
            if (config.buttons[b].name == name) out += marshal(states_message(b), c.tcp_sequence++);
        send_tcp(c, out);
    }
}

Message VrpnPeer::Impl::states_message(std::size_t device) {
    Message m;
    m.sender = sender_id(config.buttons[device].name);
    m.type = kButtonStates;
    m.time = wall_now();
    put32(m.payload, static_cast<std::uint32_t>(button_states[device].size()));
    std::string states;
    for (int s : button_states[device]) {
        put32(m.payload, static_cast<std::uint32_t>(s));
        states += " " + std::to_string(s);
    }
    log_line("button_states", m.time,
             config.buttons[device].name + " " + std::to_string(button_states[device].size()) + states);
    return m;
}

void VrpnPeer::Impl::on_ready(Connection& c) {
    const WallTime now = wall_now();
    std::string out;
    if (!c.tcp_only) {
        // Not TCP-only: a UDP inbound socket and its UDP_DESCRIPTION first (:4088-4108).
        c.udp_fd = bound_socket(SOCK_DGRAM, 0);
        if (c.udp_fd >= 0) {
            remember_fd(c.udp_fd);
            out += marshal({local_port(c.udp_fd), kUdpDescription, std::string("127.0.0.1") + '\0', false, now},
                           c.tcp_sequence++);
        }
    }
    for (std::size_t i = 0; i < senders.size(); ++i)
        out += marshal({static_cast<std::int32_t>(i), kSenderDescription, name_payload(senders[i]), false, now},
                       c.tcp_sequence++);
    for (std::int32_t i = 0; i < kTypeCount; ++i)
        out += marshal({i, kTypeDescription, name_payload(kTypeNames[i]), false, now}, c.tcp_sequence++);
    // Every button device's States to every new connection (vrpn_Button.C:145-153).
    for (std::size_t b = 0; b < config.buttons.size(); ++b) out += marshal(states_message(b), c.tcp_sequence++);
    c.ready = true;
    send_tcp(c, out);
}

int VrpnPeer::Impl::deliver(const std::vector<Message>& messages, bool udp_garbage) {
    int had = 0;
    for (Connection& c : connections) {
        if (!c.ready || !c.drop_reason.empty()) continue;
        ++had;
        std::string tcp;
        std::vector<std::string> datagrams;
        const bool udp = c.udp_known && c.udp_fd >= 0;
        for (const Message& m : messages) {
            // LOW_LATENCY over UDP only once the client sent a UDP_DESCRIPTION (:3285).
            if (m.low_latency && udp) {
                std::string bytes = marshal(m, c.udp_sequence++);
                if (datagrams.empty() || datagrams.back().size() + bytes.size() > kDatagramBytes)
                    datagrams.emplace_back();
                datagrams.back() += bytes;
            } else {
                tcp += marshal(m, c.tcp_sequence++);
            }
        }
        if (udp_garbage && udp && !messages.empty()) {
            // A datagram's end: a message cut short, then a header claiming far more than is there.
            Message cut = messages.front();
            cut.type = kPosQuat;
            cut.payload = pos_quat_payload(0, VrpnSensorPose{});
            std::string bytes = marshal(cut, c.udp_sequence++).substr(0, 40);
            Message huge = cut;
            huge.payload = std::string(8, '\x5a');
            std::string big = marshal(huge, c.udp_sequence++);
            big.replace(0, 4, std::string("\x00\x10\x00\x00", 4));  // length 1 MiB
            if (datagrams.empty()) datagrams.emplace_back();
            datagrams.back() += bytes;
            datagrams.emplace_back(big);
        }
        for (const std::string& d : datagrams)
            ::sendto(c.udp_fd, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&c.udp_to), sizeof c.udp_to);
        if (!tcp.empty()) send_tcp(c, tcp);
    }
    return had;
}

void VrpnPeer::Impl::garbage_messages(std::vector<Message>& out, std::int32_t tracker_sender) {
    const WallTime now = wall_now();
    Message unknown{tracker_sender, kUnknownType, std::string(16, '\x11'), false, now};
    out.push_back(unknown);
    log_line("garbage", now, "unknown_type");
    out.push_back({kGarbageSender, kSenderDescription, name_payload("Garbage0", false), false, now});
    log_line("garbage", now, "sender_no_nul");
    out.push_back({tracker_sender, kPosQuat, pos_quat_payload(0, VrpnSensorPose{}, 40), true, now});
    log_line("garbage", now, "short_pos_quat");
    VrpnSensorPose nan_pose;
    nan_pose.pos = {std::nan(""), std::nan(""), std::nan("")};
    out.push_back({tracker_sender, kPosQuat, pos_quat_payload(0, nan_pose), true, now});
    log_line("garbage", now, "nan_pos_quat");
}

void VrpnPeer::Impl::tick_tracker(std::size_t k, double t_s) {
    const VrpnTrackerConfig& tr = config.trackers[k];
    const std::int32_t sender = sender_id(tr.name);
    const VrpnPoseScript pose = tr.pose ? tr.pose : [](int s, double t) { return VrpnCircleMotion{}.at(s, t); };
    std::vector<Message> out;
    std::vector<std::string> lines;
    for (int s = 0; s < tr.sensors; ++s) {
        const VrpnSensorPose p = pose(s, t_s);
        Message m{sender, kPosQuat, pos_quat_payload(s, p), true, wall_now()};
        char when[48];
        std::snprintf(when, sizeof when, "%lld.%06lld", static_cast<long long>(m.time.sec),
                      static_cast<long long>(m.time.usec));
        std::string line = std::string("pos_quat ") + when + " " + g(t_s) + " " + tr.name + " " + std::to_string(s);
        for (double v : p.pos) line += " " + g(v);
        for (double v : p.quat) line += " " + g(v);
        lines.push_back(line);
        out.push_back(std::move(m));
        if (!tr.velocity) continue;
        // Velocity (vrpn_Tracker.C:577-628): vel, the rotation over dt, then dt.
        const double dt = 1.0 / tr.rate_hz;
        const VrpnSensorPose q = pose(s, t_s + dt);
        const std::array<double, 4> inv{-p.quat[0], -p.quat[1], -p.quat[2], p.quat[3]};
        const std::array<double, 4> dq = quat_mul(q.quat, inv);
        Message v{sender, kVelocity, "", true, wall_now()};
        put32(v.payload, static_cast<std::uint32_t>(s));
        put32(v.payload, static_cast<std::uint32_t>(s));
        std::string vline = "velocity " + std::string(when) + " " + g(t_s) + " " + tr.name + " " + std::to_string(s);
        for (int i = 0; i < 3; ++i) {
            const double vel = (q.pos[i] - p.pos[i]) / dt;
            put_double(v.payload, vel);
            vline += " " + g(vel);
        }
        for (double d : dq) {
            put_double(v.payload, d);
            vline += " " + g(d);
        }
        put_double(v.payload, dt);
        vline += " " + g(dt);
        lines.push_back(vline);
        out.push_back(std::move(v));
    }
    const bool garbage = config.garbage && (ticks + 1) % config.garbage_every_ticks == 0;
    if (deliver(out) > 0) {
        ++ticks;
        for (const std::string& l : lines)
            if (log) std::fprintf(log, "%s\n", l.c_str());
        if (garbage) {
            std::vector<Message> bad;
            garbage_messages(bad, sender);
            deliver(bad, true);
        }
    }
}

void VrpnPeer::Impl::tick_analog(std::size_t k, double t_s) {
    const VrpnAnalogConfig& an = config.analogs[k];
    std::vector<double> values;
    if (an.values) {
        values = an.values(t_s);
    } else {
        for (int i = 0; i < an.channels; ++i) values.push_back(i + std::sin(std::numbers::pi * t_s));
    }
    // Channel: float64 count, then the values (vrpn_Analog.C:54-68); LOW_LATENCY by default.
    Message m{sender_id(an.name), kAnalogChannel, "", true, wall_now()};
    put_double(m.payload, static_cast<double>(values.size()));
    std::string rest = g(t_s) + " " + an.name + " " + std::to_string(values.size());
    for (double v : values) {
        put_double(m.payload, v);
        rest += " " + g(v);
    }
    if (deliver({m}) > 0) log_line("analog", m.time, rest);
}

void VrpnPeer::Impl::fire_button(std::size_t device, const VrpnButtonEvent& e) {
    std::vector<int>& states = button_states[device];
    if (e.button >= 0 && e.button < static_cast<int>(states.size())) states[e.button] = e.state;
    // Change: int32 button, int32 state; always reliable (vrpn_Button.C:80-90, 299-310).
    Message m{sender_id(config.buttons[device].name), kButtonChange, "", false, wall_now()};
    put32(m.payload, static_cast<std::uint32_t>(e.button));
    put32(m.payload, static_cast<std::uint32_t>(e.state));
    if (deliver({m}) > 0)
        log_line("button", m.time,
                 g(e.t_s) + " " + config.buttons[device].name + " " + std::to_string(e.button) + " " +
                     std::to_string(e.state));
}

void VrpnPeer::Impl::reap() {
    for (auto it = connections.begin(); it != connections.end();) {
        if (it->drop_reason.empty()) {
            ++it;
            continue;
        }
        log_line("drop", wall_now(), it->addr + " " + it->drop_reason);
        forget_fd(it->fd);
        ::close(it->fd);
        if (it->udp_fd >= 0) {
            forget_fd(it->udp_fd);
            ::close(it->udp_fd);
        }
        it = connections.erase(it);
    }
    int n = 0;
    for (const Connection& c : connections) n += c.ready ? 1 : 0;
    ready_count = n;
}

void VrpnPeer::Impl::close_all() {
    for (Connection& c : connections)
        if (c.drop_reason.empty()) c.drop_reason = stopping ? "stopping" : "restart";
    reap();
    if (tcp_listen >= 0) ::close(tcp_listen);
    if (udp_lob >= 0) ::close(udp_lob);
    tcp_listen = udp_lob = -1;
}

void VrpnPeer::Impl::do_restart(double pause_s) {
    log_line("restart", wall_now(), g(pause_s));
    close_all();
    if (log) std::fflush(log);
    // The pause, cut short by stop().
    const Time until = clock.now() + from_seconds(pause_s);
    while (!stopping && clock.now() < until) {
        pollfd p{wake[0], POLLIN, 0};
        ::poll(&p, 1, static_cast<int>(std::max<Duration>(1, (until - clock.now()) / kNanosPerMilli)));
        char drain[64];
        while (::read(wake[0], drain, sizeof drain) > 0) {}
    }
    // The same port again; a port another process took meanwhile is tried for 5 s.
    const Time give_up = clock.now() + 5 * kNanosPerSecond;
    while (!stopping && !listen_on(port).ok() && clock.now() < give_up)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

void VrpnPeer::Impl::poll_sockets(Time until) {
    std::vector<pollfd> fds;
    fds.push_back({wake[0], POLLIN, 0});
    if (tcp_listen >= 0) fds.push_back({tcp_listen, POLLIN, 0});
    if (udp_lob >= 0) fds.push_back({udp_lob, POLLIN, 0});
    const std::size_t first_connection = fds.size();
    const std::size_t polled_connections = connections.size();
    for (const Connection& c : connections) fds.push_back({c.fd, POLLIN, 0});
    for (const Connection& c : connections)
        if (c.udp_fd >= 0) fds.push_back({c.udp_fd, POLLIN, 0});
    const Duration wait = std::max<Duration>(0, until - clock.now());
    timespec ts{static_cast<time_t>(wait / kNanosPerSecond), static_cast<long>(wait % kNanosPerSecond)};
    if (::ppoll(fds.data(), fds.size(), &ts, nullptr) <= 0) return;
    if (fds[0].revents) {
        char drain[64];
        while (::read(wake[0], drain, sizeof drain) > 0) {}
    }
    for (std::size_t i = 1; i < first_connection; ++i) {
        if (!fds[i].revents) continue;
        if (fds[i].fd == tcp_listen) accept_tcp();
        if (fds[i].fd == udp_lob) read_lob();
    }
    // Connections may have been appended since: read only the ones polled.
    std::size_t i = first_connection;
    for (std::size_t k = 0; k < polled_connections; ++k, ++i)
        if (fds[i].revents && fds[i].fd == connections[k].fd) read_connection(connections[k]);
    for (; i < fds.size(); ++i) {
        if (!fds[i].revents) continue;
        char discard[2048];
        while (::recv(fds[i].fd, discard, sizeof discard, MSG_DONTWAIT) > 0) {}
    }
}

void VrpnPeer::Impl::serve_once() {
    const double pause = restart_pause.exchange(-1);
    if (pause >= 0) {
        do_restart(pause);
        ++restarts_done;
    }
    Time next = clock.now() + 50 * kNanosPerMilli;
    for (const DeviceClock& d : tracker_clocks) next = std::min(next, d.due());
    for (const DeviceClock& d : analog_clocks) next = std::min(next, d.due());
    if (next_button < button_script.size())
        next = std::min(next, start_time + from_seconds(button_script[next_button].second.t_s));
    poll_sockets(next);
    const Time now = clock.now();
    auto run_due = [&](std::vector<DeviceClock>& clocks, auto&& tick) {
        for (std::size_t k = 0; k < clocks.size(); ++k) {
            DeviceClock& d = clocks[k];
            if (d.due() > now) continue;
            tick(k, to_seconds(d.due() - start_time));
            // One tick a turn; a peer that fell behind skips to the present (as VRPN's devices do).
            d.n = std::max(d.n + 1, grid_ticks_until(d.origin, now, d.rate_hz));
        }
    };
    run_due(tracker_clocks, [&](std::size_t k, double t) { tick_tracker(k, t); });
    run_due(analog_clocks, [&](std::size_t k, double t) { tick_analog(k, t); });
    while (next_button < button_script.size() &&
           start_time + from_seconds(button_script[next_button].second.t_s) <= now) {
        fire_button(button_script[next_button].first, button_script[next_button].second);
        ++next_button;
    }
    reap();
    if (log) std::fflush(log);
}

void VrpnPeer::Impl::run() {
    while (!stopping) serve_once();
    close_all();
    if (log) std::fflush(log);
}

Result<std::unique_ptr<VrpnPeer>> VrpnPeer::start(VrpnPeerConfig config) {
    auto impl = std::make_unique<Impl>();
    Impl& p = *impl;
    p.config = std::move(config);
    if (!p.config.log_path.empty()) {
        p.log = std::fopen(p.config.log_path.c_str(), "w");
        if (!p.log) return Error{"vrpn_peer: cannot write the log " + p.config.log_path + ": " + std::strerror(errno)};
    }
    p.senders.push_back("VRPN Control");  // sender 0, as VRPN's (vrpn_CONTROL)
    for (const auto& t : p.config.trackers) p.senders.push_back(t.name);
    for (const auto& b : p.config.buttons) p.senders.push_back(b.name);
    for (const auto& a : p.config.analogs) p.senders.push_back(a.name);
    for (const auto& t : p.config.trackers)
        if (t.rate_hz <= 0 || t.sensors < 0) return Error{"vrpn_peer: tracker " + t.name + " needs a rate > 0"};
    for (const auto& a : p.config.analogs)
        if (a.rate_hz <= 0) return Error{"vrpn_peer: analog " + a.name + " needs a rate > 0"};
    if (p.config.garbage_every_ticks < 1) p.config.garbage_every_ticks = 1;
    if (::pipe2(p.wake, O_CLOEXEC | O_NONBLOCK) != 0) return Error{"vrpn_peer: pipe2 failed"};
    if (Status s = p.listen_on(p.config.port); !s) {
        ::close(p.wake[0]);
        ::close(p.wake[1]);
        return s.error();
    }
    p.start_time = p.clock.now();
    for (const auto& t : p.config.trackers) p.tracker_clocks.push_back({p.start_time, t.rate_hz, 0});
    for (const auto& a : p.config.analogs) p.analog_clocks.push_back({p.start_time, a.rate_hz, 0});
    for (std::size_t b = 0; b < p.config.buttons.size(); ++b) {
        p.button_states.emplace_back(static_cast<std::size_t>(std::max(0, p.config.buttons[b].buttons)), 0);
        for (const VrpnButtonEvent& e : p.config.buttons[b].script) p.button_script.emplace_back(b, e);
    }
    std::stable_sort(p.button_script.begin(), p.button_script.end(),
                     [](const auto& a, const auto& b) { return a.second.t_s < b.second.t_s; });
    if (p.log) std::fflush(p.log);
    p.thread = std::thread([&p] { p.run(); });
    return std::unique_ptr<VrpnPeer>(new VrpnPeer(std::move(impl)));
}

VrpnPeer::VrpnPeer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

VrpnPeer::~VrpnPeer() {
    stop();
    ::close(impl_->wake[0]);
    ::close(impl_->wake[1]);
    if (impl_->log) std::fclose(impl_->log);
}

int VrpnPeer::port() const { return impl_->port; }
int VrpnPeer::connections() const { return impl_->ready_count; }
std::int64_t VrpnPeer::tracker_ticks() const { return impl_->ticks; }

void VrpnPeer::restart(double pause_s) {
    if (!impl_->thread.joinable()) return;
    const int before = impl_->restarts_done;
    impl_->restart_pause = std::max(0.0, pause_s);
    const char one = 1;
    [[maybe_unused]] ssize_t w = ::write(impl_->wake[1], &one, 1);
    while (impl_->restarts_done == before && !impl_->stopping)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

void VrpnPeer::stop() {
    if (!impl_->thread.joinable()) return;
    impl_->stopping = true;
    const char one = 1;
    [[maybe_unused]] ssize_t w = ::write(impl_->wake[1], &one, 1);
    {
        // Wakes a send blocked on a client that does not read; the serve thread closes the fds.
        std::lock_guard lock(impl_->fds_mutex);
        for (int fd : impl_->live_fds) ::shutdown(fd, SHUT_RDWR);
    }
    impl_->thread.join();
}

}  // namespace vergence::test
