// The network test peers checked against the protocol facts with raw sockets, not Vergence's
// clients: the VRPN peer against shared/protocols/VRPN.md (cookie bytes, version check, the
// order of descriptions, message framing, both connection modes, which channel carries what),
// the DTrack sender against ART's DTrack2 output format (line shapes, mm, the matrix of a
// rotation worked out by hand).
#include <cmath>
#include <cstring>
#include <ctime>
#include <map>
#include <numbers>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>
#include <csignal>

#include <gtest/gtest.h>

#include "base/clock.h"
#include "tests/support/dtrack_sender.h"
#include "tests/support/process.h"
#include "tests/support/vrpn_peer.h"

namespace vergence::test {
namespace {

// ---- raw sockets ----

struct Fd {
    int fd = -1;
    explicit Fd(int f = -1) : fd(f) {}
    Fd(Fd&& o) noexcept : fd(o.fd) { o.fd = -1; }
    Fd& operator=(Fd&& o) noexcept {
        std::swap(fd, o.fd);
        return *this;
    }
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

sockaddr_in loopback(int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
}

int port_of(int fd) {
    sockaddr_in a{};
    socklen_t n = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    return ntohs(a.sin_port);
}

Fd tcp_connect(int port, int rcvbuf = 0) {
    Fd s(::socket(AF_INET, SOCK_STREAM, 0));
    if (rcvbuf > 0) ::setsockopt(s.fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    const sockaddr_in a = loopback(port);
    EXPECT_EQ(::connect(s.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
    return s;
}

Fd udp_bound() {
    Fd s(::socket(AF_INET, SOCK_DGRAM, 0));
    const sockaddr_in a = loopback(0);
    EXPECT_EQ(::bind(s.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    return s;
}

bool readable(int fd, double timeout_s) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, static_cast<int>(timeout_s * 1000)) == 1;
}

// Up to n bytes within timeout_s; fewer at EOF or timeout. `eof` tells which.
std::string recv_exact(int fd, std::size_t n, double timeout_s, bool* eof = nullptr) {
    std::string out;
    const double end = to_seconds(SteadyClock{}.now()) + timeout_s;
    while (out.size() < n) {
        const double left = end - to_seconds(SteadyClock{}.now());
        if (left <= 0 || !readable(fd, left)) break;
        char buf[4096];
        const ssize_t got = ::recv(fd, buf, std::min(sizeof buf, n - out.size()), 0);
        if (got <= 0) {
            if (eof) *eof = true;
            break;
        }
        out.append(buf, static_cast<std::size_t>(got));
    }
    return out;
}

void send_all(int fd, const std::string& b) {
    ASSERT_EQ(::send(fd, b.data(), b.size(), MSG_NOSIGNAL), ssize_t(b.size()));
}

// ---- VRPN by hand (VRPN.md "Message framing") ----

std::uint32_t be32(const std::string& b, std::size_t at) {
    return (std::uint32_t(std::uint8_t(b[at])) << 24) | (std::uint32_t(std::uint8_t(b[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(b[at + 2])) << 8) | std::uint32_t(std::uint8_t(b[at + 3]));
}

double be_double(const std::string& b, std::size_t at) {
    std::uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u = (u << 8) | std::uint8_t(b[at + i]);
    double d = 0;
    std::memcpy(&d, &u, 8);
    return d;
}

void put_be32(std::string& b, std::uint32_t v) {
    for (int i = 3; i >= 0; --i) b.push_back(char((v >> (8 * i)) & 0xff));
}

struct Msg {
    std::uint32_t length = 0, sec = 0, usec = 0, sequence = 0;
    std::int32_t sender = 0, type = 0;
    std::string payload;  // unpadded
    std::string padding;
};

// A client message: header, payload, padding to 8 (zeros: the peer must not care).
std::string frame(std::int32_t sender, std::int32_t type, const std::string& payload) {
    std::string b;
    put_be32(b, std::uint32_t(24 + payload.size()));
    put_be32(b, 0);
    put_be32(b, 0);
    put_be32(b, std::uint32_t(sender));
    put_be32(b, std::uint32_t(type));
    put_be32(b, 0);
    b += payload;
    b.resize((b.size() + 7) / 8 * 8, '\0');
    return b;
}

std::string name_payload(const std::string& name) {
    std::string b;
    put_be32(b, std::uint32_t(name.size() + 1));
    return b + name + '\0';
}

// Whole messages from the front of `bytes` (consumed); a partial one stays.
std::vector<Msg> take_messages(std::string& bytes) {
    std::vector<Msg> out;
    while (bytes.size() >= 24) {
        Msg m;
        m.length = be32(bytes, 0);
        const std::size_t padded = (m.length + 7) / 8 * 8;
        if (m.length < 24 || bytes.size() < padded) break;
        m.sec = be32(bytes, 4);
        m.usec = be32(bytes, 8);
        m.sender = std::int32_t(be32(bytes, 12));
        m.type = std::int32_t(be32(bytes, 16));
        m.sequence = be32(bytes, 20);
        m.payload = bytes.substr(24, m.length - 24);
        m.padding = bytes.substr(m.length, padded - m.length);
        bytes.erase(0, padded);
        out.push_back(m);
    }
    return out;
}

const std::string kCookie0738("vrpn: ver. 07.38  0\0\0\0\0\0", 24);

// A VRPN client on one TCP socket: the server's name tables and what has come.
struct Client {
    Fd tcp;
    std::string pending;
    std::vector<Msg> got;
    std::map<std::int32_t, std::string> senders, types;

    // Reads for timeout_s (or until `enough` holds), keeping the name tables.
    void pump(double timeout_s, const std::function<bool()>& enough = {}) {
        const double end = to_seconds(SteadyClock{}.now()) + timeout_s;
        while (!(enough && enough())) {
            const double left = end - to_seconds(SteadyClock{}.now());
            if (left <= 0 || !readable(tcp.fd, left)) return;
            char buf[65536];
            const ssize_t n = ::recv(tcp.fd, buf, sizeof buf, 0);
            if (n <= 0) return;
            pending.append(buf, std::size_t(n));
            for (Msg& m : take_messages(pending)) {
                const std::string name = m.payload.size() > 4 ? m.payload.substr(4).c_str() : "";
                if (m.type == -1) senders[m.sender] = name;
                if (m.type == -2) types[m.sender] = name;
                got.push_back(std::move(m));
            }
        }
    }
    std::vector<Msg> of(const std::string& type_name) const {
        std::vector<Msg> out;
        for (const Msg& m : got)
            if (m.type >= 0 && types.count(m.type) && types.at(m.type) == type_name) out.push_back(m);
        return out;
    }
};

// Connects to TCP port, trades cookies; the peer's cookie is left in `cookie`.
Client tcp_client(int port, std::string* cookie = nullptr, const std::string& ours = kCookie0738) {
    Client c;
    c.tcp = tcp_connect(port);
    send_all(c.tcp.fd, ours);
    const std::string theirs = recv_exact(c.tcp.fd, 24, 5);
    if (cookie) *cookie = theirs;
    return c;
}

// The test's own script: sensor s on a circle of 0.5 m at z = 1 + 0.1 s, phase w t, turned
// about z by 2 w t, so that quat (z, w) = (sin w t, cos w t) = (y, x) / 0.5 whatever t was.
constexpr double kOmega = 2.0;
VrpnSensorPose circle_pose(int s, double t) {
    VrpnSensorPose p;
    p.pos = {0.5 * std::cos(kOmega * t), 0.5 * std::sin(kOmega * t), 1.0 + 0.1 * s};
    p.quat = {0, 0, std::sin(kOmega * t), std::cos(kOmega * t)};
    return p;
}

VrpnPeerConfig tracker_config(int sensors, double rate_hz, const std::string& log = "") {
    VrpnPeerConfig c;
    VrpnTrackerConfig t;
    t.name = "Tracker0";
    t.sensors = sensors;
    t.rate_hz = rate_hz;
    t.pose = circle_pose;
    c.trackers.push_back(t);
    c.log_path = log;
    return c;
}

std::unique_ptr<VrpnPeer> start_peer(VrpnPeerConfig c) {
    Result<std::unique_ptr<VrpnPeer>> p = VrpnPeer::start(std::move(c));
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().message);
    return p.ok() ? std::move(p.value()) : nullptr;
}

struct PosQuat {
    std::int32_t sensor = 0, filler = 0;
    double pos[3] = {}, quat[4] = {};
};

PosQuat decode_pos_quat(const Msg& m) {
    PosQuat q;
    q.sensor = std::int32_t(be32(m.payload, 0));
    q.filler = std::int32_t(be32(m.payload, 4));
    for (int i = 0; i < 3; ++i) q.pos[i] = be_double(m.payload, 8 + 8 * i);
    for (int i = 0; i < 4; ++i) q.quat[i] = be_double(m.payload, 32 + 8 * i);
    return q;
}

void expect_on_the_circle(const PosQuat& q) {
    EXPECT_EQ(q.filler, q.sensor);  // VRPN's filler is a copy of the sensor
    EXPECT_NEAR(std::hypot(q.pos[0], q.pos[1]), 0.5, 1e-12);
    EXPECT_EQ(q.pos[2], 1.0 + 0.1 * q.sensor);
    EXPECT_EQ(q.quat[0], 0.0);
    EXPECT_EQ(q.quat[1], 0.0);
    EXPECT_NEAR(q.quat[2], q.pos[1] / 0.5, 1e-12);
    EXPECT_NEAR(q.quat[3], q.pos[0] / 0.5, 1e-12);
}

double wall_now_s() {
    timeval tv{};
    ::gettimeofday(&tv, nullptr);
    return double(tv.tv_sec) + double(tv.tv_usec) * 1e-6;
}

TEST(VrpnPeer, SendsTheCookieOf0738) {
    auto peer = start_peer(tracker_config(1, 100));
    ASSERT_TRUE(peer);
    Fd s = tcp_connect(peer->port());
    // "vrpn: ver. 07.38", two spaces, log mode '0', five NUL: 24 bytes (VRPN.md "Cookie").
    EXPECT_EQ(recv_exact(s.fd, 24, 5), std::string("vrpn: ver. 07.38  0\0\0\0\0\0", 24));
    EXPECT_EQ(vrpn_cookie("08.00"), std::string("vrpn: ver. 08.00  0\0\0\0\0\0", 24));
}

TEST(VrpnPeer, DropsAClientOfMajorVersion08) {
    auto peer = start_peer(tracker_config(1, 100));
    ASSERT_TRUE(peer);
    Fd s = tcp_connect(peer->port());
    send_all(s.fd, std::string("vrpn: ver. 08.00  0\0\0\0\0\0", 24));
    bool eof = false;
    const std::string got = recv_exact(s.fd, 1 << 20, 5, &eof);
    EXPECT_TRUE(eof) << "the peer should close the connection";
    EXPECT_EQ(got.substr(0, 24), kCookie0738);
    EXPECT_EQ(got.size(), 24u) << "nothing after the cookie for a client of another major version";
}

TEST(VrpnPeer, AcceptsAClientOfMinorVersion35) {
    auto peer = start_peer(tracker_config(1, 100));
    ASSERT_TRUE(peer);
    Client c = tcp_client(peer->port(), nullptr, std::string("vrpn: ver. 07.35  0\0\0\0\0\0", 24));
    c.pump(5, [&] { return !c.of("vrpn_Tracker Pos_Quat").empty(); });
    EXPECT_FALSE(c.of("vrpn_Tracker Pos_Quat").empty());
    EXPECT_TRUE(wait_until([&] { return peer->connections() == 1; }, 5));
}

TEST(VrpnPeer, TcpClientGetsDescriptionsThenScriptedPosQuatOnTcp) {
    const std::string dir = scratch_dir("net_peers_tcp");
    VrpnPeerConfig config = tracker_config(2, 100, dir + "/vrpn.log");
    config.buttons.push_back({"Button0", 3, {}});
    config.analogs.push_back({"Analog0", 2, 50, [](double t) { return std::vector<double>{t, -2 * t}; }});
    auto peer = start_peer(config);
    ASSERT_TRUE(peer);
    std::string cookie;
    Client c = tcp_client(peer->port(), &cookie);
    EXPECT_EQ(cookie, kCookie0738);
    c.pump(5, [&] { return c.of("vrpn_Tracker Pos_Quat").size() >= 20 && c.of("vrpn_Analog Channel").size() >= 3; });

    // Sender descriptions, then type descriptions, then anything else (VRPN.md :4121-4126).
    ASSERT_GE(c.got.size(), 10u);
    std::size_t i = 0;
    while (i < c.got.size() && c.got[i].type == -1) ++i;
    EXPECT_EQ(i, 4u) << "VRPN Control, Tracker0, Button0, Analog0";
    while (i < c.got.size() && c.got[i].type == -2) ++i;
    for (std::size_t k = i; k < c.got.size(); ++k) EXPECT_GE(c.got[k].type, 0) << "message " << k;
    EXPECT_EQ(c.senders[0], "VRPN Control");
    // A sender description: length = 24 + 4 + strlen + 1, unpadded; padding junk, not zeros.
    for (const Msg& m : c.got) {
        if (m.type != -1 || c.senders[m.sender] != "Tracker0") continue;
        EXPECT_EQ(m.length, 24u + 4 + 9);
        EXPECT_EQ(be32(m.payload, 0), 9u);
        EXPECT_EQ(m.padding.size(), 3u);
        EXPECT_NE(m.padding, std::string(3, '\0'));
    }
    // The sequence counts every TCP message from 0.
    for (std::size_t k = 0; k < c.got.size(); ++k) EXPECT_EQ(c.got[k].sequence, k);

    // Button States first after the descriptions: n = 3, all released.
    const std::vector<Msg> states = c.of("vrpn_Button States");
    ASSERT_EQ(states.size(), 1u);
    EXPECT_EQ(states[0].payload, std::string("\0\0\0\3\0\0\0\0\0\0\0\0\0\0\0\0", 16));

    const std::vector<Msg> reports = c.of("vrpn_Tracker Pos_Quat");
    ASSERT_GE(reports.size(), 20u);
    const double now = wall_now_s();
    for (const Msg& m : reports) {
        EXPECT_EQ(m.length, 24u + 64);
        EXPECT_EQ(c.senders[m.sender], "Tracker0");
        EXPECT_NEAR(double(m.sec) + m.usec * 1e-6, now, 5.0);  // the wall clock
        EXPECT_LT(m.usec, 1000000u);
        expect_on_the_circle(decode_pos_quat(m));
    }
    // Channel: float64 count, then the values: (t, -2 t).
    for (const Msg& m : c.of("vrpn_Analog Channel")) {
        ASSERT_EQ(m.length, 24u + 24);
        EXPECT_EQ(be_double(m.payload, 0), 2.0);
        EXPECT_EQ(be_double(m.payload, 16), -2 * be_double(m.payload, 8));
    }

    // What came equals what the log says was served, bit for bit, header times included.
    peer->stop();
    std::istringstream log(file_text(dir + "/vrpn.log"));
    std::map<std::string, std::vector<double>> served;  // "sec.usec sensor" -> pos, quat
    for (std::string line; std::getline(log, line);) {
        std::istringstream in(line);
        std::string kind, when, name;
        double t = 0;
        int sensor = 0;
        in >> kind >> when >> t >> name >> sensor;
        if (kind != "pos_quat") continue;
        std::vector<double> v(7);
        for (double& d : v) in >> d;
        served[when + " " + std::to_string(sensor)] = v;
    }
    for (const Msg& m : reports) {
        char when[40];
        std::snprintf(when, sizeof when, "%u.%06u", m.sec, m.usec);
        const PosQuat q = decode_pos_quat(m);
        const auto it = served.find(std::string(when) + " " + std::to_string(q.sensor));
        ASSERT_NE(it, served.end()) << when;
        for (int k = 0; k < 3; ++k) EXPECT_EQ(it->second[k], q.pos[k]);
        for (int k = 0; k < 4; ++k) EXPECT_EQ(it->second[3 + k], q.quat[k]);
    }
}

// A default-mode client: a TCP listener, a lob to the peer's UDP port, the connect-back.
struct LobClient {
    Client c;
    Fd udp;  // ours, named in our UDP_DESCRIPTION
    Msg peer_udp_description;
};

LobClient lob_connect(int peer_port) {
    LobClient l;
    Fd listener(::socket(AF_INET, SOCK_STREAM, 0));
    const sockaddr_in a = loopback(0);
    EXPECT_EQ(::bind(listener.fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(::listen(listener.fd, 1), 0);
    Fd lob = udp_bound();
    const std::string text = "127.0.0.1 " + std::to_string(port_of(listener.fd)) + std::string(1, '\0');
    const sockaddr_in to = loopback(peer_port);
    ::sendto(lob.fd, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    EXPECT_TRUE(readable(listener.fd, 5)) << "no connect-back";
    l.c.tcp = Fd(::accept(listener.fd, nullptr, nullptr));
    send_all(l.c.tcp.fd, kCookie0738);
    EXPECT_EQ(recv_exact(l.c.tcp.fd, 24, 5), kCookie0738);
    l.c.pump(5, [&] { return !l.c.got.empty(); });
    if (!l.c.got.empty()) l.peer_udp_description = l.c.got.front();
    l.udp = udp_bound();
    return l;
}

void send_udp_description(LobClient& l) {
    // Type -3: the sender field holds our UDP port, the payload our IP (VRPN.md :3413-3449).
    send_all(l.c.tcp.fd, frame(port_of(l.udp.fd), -3, std::string("127.0.0.1") + '\0'));
}

std::vector<std::string> datagrams(int fd, std::size_t count, double timeout_s) {
    std::vector<std::string> out;
    while (out.size() < count && readable(fd, timeout_s)) {
        char buf[65536];
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n > 0) out.emplace_back(buf, std::size_t(n));
    }
    return out;
}

TEST(VrpnPeer, LobMakesItConnectBackAndUdpDescriptionMovesReportsToUdp) {
    VrpnPeerConfig config = tracker_config(3, 100);
    config.buttons.push_back({"Button0", 2, {{1.0, 1, 1}, {1.2, 1, 0}}});
    auto peer = start_peer(config);
    ASSERT_TRUE(peer);
    LobClient l = lob_connect(peer->port());
    // Not TCP-only: the peer's UDP_DESCRIPTION comes first, naming its UDP port and IP.
    EXPECT_EQ(l.peer_udp_description.type, -3);
    EXPECT_GT(l.peer_udp_description.sender, 0);
    EXPECT_EQ(l.peer_udp_description.payload, std::string("127.0.0.1") + '\0');
    // Before our UDP_DESCRIPTION the reports come on TCP.
    l.c.pump(5, [&] { return l.c.of("vrpn_Tracker Pos_Quat").size() >= 3; });
    ASSERT_GE(l.c.of("vrpn_Tracker Pos_Quat").size(), 3u);
    EXPECT_TRUE(datagrams(l.udp.fd, 1, 0.2).empty());

    send_udp_description(l);
    const std::vector<std::string> d = datagrams(l.udp.fd, 10, 5);
    ASSERT_EQ(d.size(), 10u);
    std::optional<double> first_udp;
    for (std::string bytes : d) {
        const std::vector<Msg> in = take_messages(bytes);
        EXPECT_TRUE(bytes.empty()) << "a datagram holds whole messages";
        EXPECT_GE(in.size(), 3u) << "one tick's three sensors packed in one datagram";
        std::uint32_t previous = 0;
        for (std::size_t k = 0; k < in.size(); ++k) {
            EXPECT_EQ(l.c.types[in[k].type], "vrpn_Tracker Pos_Quat");
            expect_on_the_circle(decode_pos_quat(in[k]));
            if (!first_udp) first_udp = in[k].sec + in[k].usec * 1e-6;
            if (k > 0) {
                EXPECT_EQ(in[k].sequence, previous + 1) << "the UDP channel's own counter";
            }
            previous = in[k].sequence;
        }
    }
    // Button changes stay on TCP (reliable), and no report made after the first on UDP comes on TCP.
    l.c.pump(5, [&] { return l.c.of("vrpn_Button Change").size() >= 2; });
    const std::vector<Msg> changes = l.c.of("vrpn_Button Change");
    ASSERT_EQ(changes.size(), 2u);
    EXPECT_EQ(changes[0].payload, std::string("\0\0\0\1\0\0\0\1", 8));
    EXPECT_EQ(changes[1].payload, std::string("\0\0\0\1\0\0\0\0", 8));
    ASSERT_TRUE(first_udp);
    for (const Msg& m : l.c.of("vrpn_Tracker Pos_Quat")) EXPECT_LE(m.sec + m.usec * 1e-6, *first_udp);
}

TEST(VrpnPeer, RefusesALobToAPortBelow1024AndATcpClientNeverGetsUdp) {
    const std::string dir = scratch_dir("net_peers_lob");
    auto peer = start_peer(tracker_config(1, 100, dir + "/vrpn.log"));
    ASSERT_TRUE(peer);
    Fd lob = udp_bound();
    const std::string text = std::string("127.0.0.1 80") + '\0';
    const sockaddr_in to = loopback(peer->port());
    ::sendto(lob.fd, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    EXPECT_TRUE(wait_until([&] { return file_text(dir + "/vrpn.log").find("lob_refused") != std::string::npos; }, 5));

    Client c = tcp_client(peer->port());
    Fd udp = udp_bound();
    send_all(c.tcp.fd, frame(port_of(udp.fd), -3, std::string("127.0.0.1") + '\0'));
    c.pump(1.0);
    EXPECT_TRUE(datagrams(udp.fd, 1, 0.3).empty()) << "tcp:// mode: nothing over UDP ever";
    EXPECT_GE(c.of("vrpn_Tracker Pos_Quat").size(), 20u);
}

TEST(VrpnPeer, AnswersAPingWithAPongAndButtonStates) {
    VrpnPeerConfig config = tracker_config(1, 10);
    config.buttons.push_back({"Button0", 2, {}});
    auto peer = start_peer(config);
    ASSERT_TRUE(peer);
    Client c = tcp_client(peer->port());
    c.pump(2, [&] { return !c.of("vrpn_Button States").empty(); });
    // Our own names first, then a ping from our Button0 (VRPN.md "Minimal client").
    send_all(c.tcp.fd, frame(0, -1, name_payload("Button0")) + frame(0, -2, name_payload("vrpn_Base ping_message")) +
                           frame(0, 0, ""));
    c.pump(5, [&] { return c.of("vrpn_Button States").size() >= 2 && !c.of("vrpn_Base pong_message").empty(); });
    EXPECT_EQ(c.of("vrpn_Base pong_message").size(), 1u);
    EXPECT_EQ(c.of("vrpn_Button States").size(), 2u);
}

TEST(VrpnPeer, RestartClosesEverySocketAndListensAgainOnTheSamePort) {
    auto peer = start_peer(tracker_config(1, 100));
    ASSERT_TRUE(peer);
    const int port = peer->port();
    Client c = tcp_client(port);
    c.pump(2, [&] { return !c.of("vrpn_Tracker Pos_Quat").empty(); });
    peer->restart(0.3);
    bool eof = false;
    recv_exact(c.tcp.fd, 1 << 24, 5, &eof);
    EXPECT_TRUE(eof);
    EXPECT_EQ(peer->port(), port);
    std::string cookie;
    Client again = tcp_client(port, &cookie);
    EXPECT_EQ(cookie, kCookie0738);
}

TEST(VrpnPeer, WrongCookieModeSendsVersion08) {
    VrpnPeerConfig config = tracker_config(1, 100);
    config.wrong_cookie = true;
    auto peer = start_peer(config);
    ASSERT_TRUE(peer);
    std::string cookie;
    Client c = tcp_client(peer->port(), &cookie);
    EXPECT_EQ(cookie, std::string("vrpn: ver. 08.00  0\0\0\0\0\0", 24));
}

TEST(VrpnPeer, GarbageModeSendsEachMalformedMessage) {
    VrpnPeerConfig config = tracker_config(1, 100);
    config.garbage = true;
    config.garbage_every_ticks = 2;
    auto peer = start_peer(config);
    ASSERT_TRUE(peer);
    Client c = tcp_client(peer->port());
    c.pump(1.0);
    bool unknown = false, no_nul = false;
    for (const Msg& m : c.got) {
        unknown = unknown || m.type == 77;
        no_nul = no_nul || (m.type == -1 && m.payload == std::string("\0\0\0\x08Garbage0", 12));
    }
    EXPECT_TRUE(unknown);
    EXPECT_TRUE(no_nul);
    bool short_one = false, nan_one = false;
    for (const Msg& m : c.of("vrpn_Tracker Pos_Quat")) {
        short_one = short_one || m.length == 24 + 40;
        nan_one = nan_one || (m.length == 88 && std::isnan(decode_pos_quat(m).pos[0]));
    }
    EXPECT_TRUE(short_one);
    EXPECT_TRUE(nan_one);

    // Over UDP: a datagram that ends in a cut message, and one whose length claims 1 MiB.
    LobClient l = lob_connect(peer->port());
    send_udp_description(l);
    bool truncated = false, oversized = false;
    for (std::string bytes : datagrams(l.udp.fd, 40, 3)) {
        take_messages(bytes);
        if (bytes.size() >= 4 && be32(bytes, 0) == (1u << 20)) oversized = true;
        else if (!bytes.empty()) truncated = true;
    }
    EXPECT_TRUE(truncated);
    EXPECT_TRUE(oversized);
}

TEST(VrpnPeer, StopsPromptlyWhileBlockedOnAClientThatDoesNotRead) {
    VrpnPeerConfig config = tracker_config(16, 1000);
    config.send_buffer_bytes = 4096;
    auto peer = start_peer(config);
    ASSERT_TRUE(peer);
    Fd s = tcp_connect(peer->port(), 2048);
    send_all(s.fd, kCookie0738);
    // 1.4 MB/s against small buffers at both ends: the peer's send blocks, as VRPN's does.
    const std::int64_t before = peer->tracker_ticks();
    SteadyClock clock;
    clock.sleep_until(clock.now() + 1500 * kNanosPerMilli);
    EXPECT_LT(peer->tracker_ticks() - before, 1400) << "a client that does not read stalls the peer";
    const Time t0 = clock.now();
    peer->stop();
    EXPECT_LT(to_seconds(clock.now() - t0), 1.0);
}

TEST(VrpnTestServer, WritesItsPortServesAndEndsOnSigterm) {
    const std::string dir = scratch_dir("net_peers_cli");
    BackgroundProcess server({VERGENCE_VRPN_TEST_SERVER, "--port", "0", "--port-file", dir + "/port", "--tracker",
                              "Tracker0:2:100", "--buttons", "Button0:4:0.2@0=1", "--analog", "Analog0:2:50:0=0.5/0.25",
                              "--log", dir + "/log"});
    ASSERT_TRUE(server.started());
    ASSERT_TRUE(wait_until([&] { return !file_text(dir + "/port").empty(); }, 10));
    const int port = std::stoi(file_text(dir + "/port"));
    Client c = tcp_client(port);
    c.pump(5, [&] { return c.of("vrpn_Analog Channel").size() >= 2; });
    ASSERT_FALSE(c.of("vrpn_Analog Channel").empty());
    EXPECT_EQ(be_double(c.of("vrpn_Analog Channel")[0].payload, 8), 0.5);
    server.signal(SIGTERM);
    const ProcessResult r = server.wait();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(file_text(dir + "/log").find("pos_quat "), std::string::npos);

    const ProcessResult bad = run_process({VERGENCE_VRPN_TEST_SERVER, "--tracker", "Tracker0:x:100"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("'x' is not a whole number"), std::string::npos) << bad.err;
    const ProcessResult timed = run_process({VERGENCE_VRPN_TEST_SERVER, "--duration", "0.2"});
    EXPECT_EQ(timed.exit_code, 0) << timed.err;
}

// ---- DTrack ----

std::vector<std::string> crlf_lines(const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start < text.size()) {
        const std::size_t at = text.find("\r\n", start);
        EXPECT_NE(at, std::string::npos) << "every line ends in CR LF";
        if (at == std::string::npos) break;
        out.push_back(text.substr(start, at - start));
        start = at + 2;
    }
    return out;
}

DtrackSenderConfig hand_config() {
    DtrackSenderConfig c;
    // Body 0 at (0.1, -0.2, 1.5) m turned 90 degrees about z: R = [0 -1 0; 1 0 0; 0 0 1],
    // so by columns b = (0 1 0) (-1 0 0) (0 0 1), and eta = theta = 0, phi = atan2(-R01, R00) = 90.
    c.bodies.push_back({0, dtrack_spinning({0.1, -0.2, 1.5}, {0, 0, 1}, 90, 0), {}, 1.0});
    c.bodies.push_back({3, dtrack_spinning({0, 0, 1}, {1, 0, 0}, 0, 0), {{2.0, 3.0}}, 1.0});
    DtrackFlystickConfig f;
    f.pose = dtrack_spinning({0.25, 0, 1}, {0, 0, 1}, 0, 0);
    f.presses = {{1, {1.0, 2.0}}, {7, {1.5, 2.5}}};
    f.joystick = [](double) { return std::vector<double>{0.5, -0.25}; };
    f.lost = {{4.0, 5.0}};
    c.flysticks.push_back(f);
    c.markers.push_back({5, [](double) { return std::array<double, 3>{1, 2, 3}; }, 1.0});
    c.skip_line = true;
    return c;
}

TEST(DtrackSender, FrameTextAsWorkedOutByHand) {
    const DtrackSenderConfig c = hand_config();
    const std::string id = "[1.000000 0.000000 0.000000 0.000000 1.000000 0.000000 0.000000 0.000000 1.000000]";
    EXPECT_EQ(dtrack_frame_text(c, 7, 1.6, 43200.25),
              "fr 7\r\n"
              "ts 43200.250000\r\n"
              "6dcal 2\r\n"
              "6d 2 [0 1.000][100.000 -200.000 1500.000 0.0000 0.0000 90.0000]"
              "[0.000000 1.000000 0.000000 -1.000000 0.000000 0.000000 0.000000 0.000000 1.000000] "
              "[3 1.000][0.000 0.000 1000.000 0.0000 0.0000 0.0000]" +
                  id +
                  "\r\n"
                  "6df2 1 1 [0 1.000 8 2][250.000 0.000 1000.000]" +
                  id +
                  "[130 0.50 -0.25]\r\n"
                  "3d 1 [5 1.000][1000.000 2000.000 3000.000]\r\n"
                  "6dmt 0\r\n");
    // Body 3 lost in [2, 3): out of the 6d line, still counted by 6dcal; button 1 released.
    const std::vector<std::string> at2 = crlf_lines(dtrack_frame_text(c, 8, 2.0, 1));
    EXPECT_EQ(at2[2], "6dcal 2");
    EXPECT_EQ(at2[3].substr(0, 13), "6d 1 [0 1.000");
    EXPECT_NE(at2[4].find("][128 0.50 -0.25]"), std::string::npos) << at2[4];
    DtrackSenderConfig listed = c;
    listed.list_lost_bodies = true;
    const std::vector<std::string> l2 = crlf_lines(dtrack_frame_text(listed, 8, 2.0, 1));
    EXPECT_NE(l2[3].find(" [3 -1.000][0.000 0.000 0.000 0.0000 0.0000 0.0000][0.000000 0.000000 0.000000 "
                         "0.000000 0.000000 0.000000 0.000000 0.000000 0.000000]"),
              std::string::npos)
        << l2[3];
    // The flystick lost in [4, 5): quality -1 and zeros, its buttons and joystick still there.
    const std::vector<std::string> at4 = crlf_lines(dtrack_frame_text(c, 9, 4.5, 1));
    EXPECT_EQ(at4[4],
              "6df2 1 1 [0 -1.000 8 2][0.000 0.000 0.000][0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 "
              "0.000000 0.000000 0.000000][0 0.50 -0.25]");
}

TEST(DtrackSender, AnglesAreThoseOfTheMatrixAsTheManualDefinesThem) {
    DtrackSenderConfig c;
    c.bodies.push_back({0, dtrack_spinning({0, 0, 0}, {1, 2, 3}, 40, 0), {}, 1.0});
    const std::vector<std::string> lines = crlf_lines(dtrack_frame_text(c, 0, 0, 0));
    const std::regex six_d(R"(6d 1 \[0 1\.000\]\[(\S+) (\S+) (\S+) (\S+) (\S+) (\S+)\]\[([^\]]+)\])");
    std::smatch m;
    ASSERT_TRUE(std::regex_match(lines[3], m, six_d)) << lines[3];
    const double deg = std::numbers::pi / 180;
    const double eta = std::stod(m[4]) * deg, theta = std::stod(m[5]) * deg, phi = std::stod(m[6]) * deg;
    std::istringstream in(m[7].str());
    double b[9];
    for (double& v : b) in >> v;
    // R = Rx(eta) Ry(theta) Rz(phi), multiplied out; b0 b1 b2 is R's first column.
    const double ce = std::cos(eta), se = std::sin(eta), ct = std::cos(theta), st = std::sin(theta), cp = std::cos(phi),
                 sp = std::sin(phi);
    const double r[3][3] = {{ct * cp, -ct * sp, st},
                            {ce * sp + se * st * cp, ce * cp - se * st * sp, -se * ct},
                            {se * sp - ce * st * cp, se * cp + ce * st * sp, ce * ct}};
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) EXPECT_NEAR(b[3 * col + row], r[row][col], 2e-6) << row << "," << col;
    // And the matrix is the rotation of 40 degrees about (1, 2, 3): its axis is fixed by it.
    const double n = std::sqrt(14.0), ax[3] = {1 / n, 2 / n, 3 / n};
    for (int row = 0; row < 3; ++row)
        EXPECT_NEAR(b[row] * ax[0] + b[3 + row] * ax[1] + b[6 + row] * ax[2], ax[row], 2e-6);
    EXPECT_NEAR((b[0] + b[4] + b[8] - 1) / 2, std::cos(40 * deg), 2e-6);
}

TEST(DtrackSender, DatagramsOnUdpHaveTheDocumentedLineShapes) {
    Fd udp = udp_bound();
    DtrackSenderConfig c = hand_config();
    c.port = port_of(udp.fd);
    c.rate_hz = 100;
    c.first_frame = 1000;
    const std::string dir = scratch_dir("net_peers_dtrack");
    c.log_path = dir + "/dtrack.log";
    Result<std::unique_ptr<DtrackSender>> sender = DtrackSender::start(c);
    ASSERT_TRUE(sender.ok()) << sender.error().message;
    const std::vector<std::string> d = datagrams(udp.fd, 5, 5);
    (*sender)->stop();
    ASSERT_EQ(d.size(), 5u);
    const std::regex fr(R"(fr (\d+))"), ts(R"(ts (\d+\.\d{6}))"), cal(R"(6dcal \d+)");
    const std::string num = R"(-?\d+\.)";
    const std::regex body(R"(6d \d+( \[\d+ -?\d\.\d{3}\]\[()" + num + R"(\d{3} ){3}()" + num + R"(\d{4} ?){3}\]\[()" +
                          num + R"(\d{6} ?){9}\])*)");
    const std::regex fly(R"(6df2 \d+ \d+( \[\d+ -?\d\.\d{3} \d+ \d+\]\[()" + num + R"(\d{3} ?){3}\]\[()" + num +
                         R"(\d{6} ?){9}\]\[\d+( -?\d\.\d{2})*\])*)");
    const std::regex three_d(R"(3d \d+( \[\d+ \d\.\d{3}\]\[()" + num + R"(\d{3} ?){3}\])*)");
    long previous = -1;
    for (const std::string& text : d) {
        const std::vector<std::string> lines = crlf_lines(text);
        ASSERT_EQ(lines.size(), 7u) << text;
        std::smatch m;
        ASSERT_TRUE(std::regex_match(lines[0], m, fr)) << lines[0];
        const long frame = std::stol(m[1]);
        EXPECT_GE(frame, 1000);
        if (previous >= 0) {
            EXPECT_EQ(frame, previous + 1);
        }
        previous = frame;
        ASSERT_TRUE(std::regex_match(lines[1], m, ts)) << lines[1];
        // Seconds since midnight UTC, within a few seconds of now (a midnight between wraps).
        const double since_midnight = std::fmod(wall_now_s(), 86400);
        const double diff = std::fabs(std::stod(m[1]) - since_midnight);
        EXPECT_TRUE(diff < 5 || diff > 86395) << lines[1];
        EXPECT_TRUE(std::regex_match(lines[2], cal)) << lines[2];
        EXPECT_TRUE(std::regex_match(lines[3], body)) << lines[3];
        EXPECT_TRUE(std::regex_match(lines[4], fly)) << lines[4];
        EXPECT_TRUE(std::regex_match(lines[5], three_d)) << lines[5];
        EXPECT_EQ(lines[6], "6dmt 0");
        EXPECT_NE(lines[3].find("[100.000 -200.000 1500.000 0.0000 0.0000 90.0000]"), std::string::npos);
    }
    EXPECT_NE(file_text(c.log_path).find("6df2 1 1 [0 1.000 8 2][250.000 0.000 1000.000]"), std::string::npos);
}

TEST(DtrackTestSender, SendsForItsDurationAndRejectsABadOption) {
    Fd udp = udp_bound();
    const std::string port = std::to_string(port_of(udp.fd));
    const ProcessResult r =
        run_process({VERGENCE_DTRACK_TEST_SENDER, "--port", port, "--rate", "50", "--body",
                     "id=0,pos=0.1/-0.2/1.5,deg=90", "--flystick", "press=0@0-10,joy=1/-1", "--duration", "0.3"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::vector<std::string> d = datagrams(udp.fd, 5, 1);
    ASSERT_GE(d.size(), 5u);
    EXPECT_NE(d[0].find("\r\n6d 1 [0 1.000][100.000 -200.000 1500.000 0.0000 0.0000 90.0000]"), std::string::npos)
        << d[0];
    EXPECT_NE(d[0].find("[1 1.00 -1.00]\r\n"), std::string::npos) << d[0];
    const ProcessResult bad = run_process({VERGENCE_DTRACK_TEST_SENDER, "--port", port, "--body", "pos=1/2"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("should be 3 numbers"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace vergence::test
