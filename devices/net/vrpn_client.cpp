#include "devices/net/vrpn_client.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "devices/net/vrpn_wire.h"

namespace vergence::devices::net {

namespace {

constexpr std::string_view kForms = "the forms are NAME@HOST[:PORT][#SENSOR] and NAME@tcp://HOST[:PORT][#SENSOR]";

Error address_error(std::string_view spec, std::string_view what) {
    return Error{"vrpn address '" + std::string(spec) + "': " + std::string(what) + "; " + std::string(kForms)};
}

// A decimal number in [lo, hi], the whole of `text`.
std::optional<long> parse_number(std::string_view text, long lo, long hi) {
    long v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) return std::nullopt;
    return v;
}

}  // namespace

Result<VrpnAddress> parse_vrpn_address(std::string_view spec) {
    VrpnAddress a;
    const std::size_t at = spec.find('@');
    if (at == std::string_view::npos) return address_error(spec, "no '@' between the device name and the host");
    a.device = std::string(spec.substr(0, at));
    if (a.device.empty()) return address_error(spec, "the device name before '@' is empty");
    if (a.device.size() >= kVrpnMaxName) return address_error(spec, "the device name is longer than 99 characters");
    std::string_view rest = spec.substr(at + 1);
    if (const std::size_t hash = rest.rfind('#'); hash != std::string_view::npos) {
        const auto sensor = parse_number(rest.substr(hash + 1), 0, 1 << 20);
        if (!sensor) return address_error(spec, "the sensor after '#' is not a number from 0");
        a.sensor = static_cast<int>(*sensor);
        a.sensor_given = true;
        rest = rest.substr(0, hash);
    }
    // VRPN's schemes: tcp:// (one TCP connection) and x-vrpn:// (the default mode, spelled out).
    if (rest.starts_with("tcp://")) {
        a.tcp_only = true;
        rest.remove_prefix(6);
    } else if (rest.starts_with("x-vrpn://")) {
        rest.remove_prefix(9);
    } else if (rest.find("://") != std::string_view::npos) {
        return address_error(spec, "the only schemes are tcp:// and x-vrpn://");
    }
    if (const std::size_t colon = rest.find(':'); colon != std::string_view::npos) {
        const auto port = parse_number(rest.substr(colon + 1), 1, 65535);
        if (!port) return address_error(spec, "the port after ':' is not a number from 1 to 65535");
        a.port = static_cast<std::uint16_t>(*port);
        rest = rest.substr(0, colon);
    }
    if (rest.empty()) return address_error(spec, "the host after '@' is empty");
    if (rest.find_first_of("/@ ") != std::string_view::npos)
        return address_error(spec, "the host '" + std::string(rest) + "' is not a name or an IPv4 address");
    a.host = std::string(rest);
    return a;
}

namespace {

constexpr Duration kMs = kNanosPerMilli;
constexpr Duration kLobInterval = 2000 * kMs;  // VRPN re-lobs every ~2 s (vrpn_Connection.C:3087-3093)
constexpr Duration kConnectTimeout = 2000 * kMs;
constexpr Duration kCookieTimeout = 5000 * kMs;
constexpr Duration kBackoffFirst = 250 * kMs;
constexpr Duration kBackoffMax = 2000 * kMs;

std::string errno_text(std::string_view what) { return std::string(what) + ": " + std::strerror(errno); }

// A socket closed when it goes.
class Fd {
public:
    Fd() = default;
    explicit Fd(int fd) : fd_(fd) {}
    Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
    Fd& operator=(Fd&& o) noexcept {
        if (this != &o) {
            reset();
            fd_ = std::exchange(o.fd_, -1);
        }
        return *this;
    }
    ~Fd() { reset(); }
    int get() const { return fd_; }
    bool ok() const { return fd_ >= 0; }
    void reset() {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }

private:
    int fd_ = -1;
};

Fd make_socket(int type) { return Fd(::socket(AF_INET, type | SOCK_NONBLOCK | SOCK_CLOEXEC, 0)); }

std::string ip_text(const sockaddr_in& a) {
    char buf[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
    return buf;
}

sockaddr_in socket_name(int fd) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return a;
}

int poll_ms(Duration d) { return static_cast<int>(std::clamp<Duration>((d + kMs - 1) / kMs, 0, 1000)); }

// One connection: its sockets, its framer and its reading of the device.
struct Session {
    Session(const std::string& device, Time after) : reader(device, after) {}
    Fd tcp, udp;
    VrpnStreamFramer framer{true};
    VrpnDeviceReader reader;
};

}  // namespace

struct VrpnClient::Impl {
    VrpnAddress address;
    Clock& clock;
    NetSink sink;
    sockaddr_in server{};
    Fd wake;  // an eventfd the destructor writes to stop the thread at once
    std::atomic<bool> stopping{false};
    mutable std::mutex mutex;
    NetStats stats;
    bool receiving = false;
    bool ever_connected = false;  // a connection after the first counts as a reconnect
    Time last_time = INT64_MIN;  // times strictly increase across connections too
    std::thread thread;

    Impl(const VrpnAddress& a, Clock& c, NetSink s) : address(a), clock(c), sink(std::move(s)) {}

    std::string where() const { return address.host + ":" + std::to_string(address.port); }
    void set_state(std::string state) {
        std::lock_guard lock(mutex);
        stats.state = std::move(state);
    }
    template <class F>
    void count(F&& f) {
        std::lock_guard lock(mutex);
        f(stats);
    }

    // Waits until `fd` has `events` (or the wake fd fires or `until` passes). True if it has.
    bool wait_for(int fd, short events, Time until) {
        while (!stopping) {
            const Duration left = until - clock.now();
            if (left <= 0) return false;
            pollfd p[2] = {{wake.get(), POLLIN, 0}, {fd, events, 0}};
            const int n = ::poll(p, fd >= 0 ? 2 : 1, poll_ms(left));
            if (n < 0 && errno != EINTR) return false;
            if (n > 0 && p[1].revents != 0) return true;
        }
        return false;
    }

    bool send_all(int fd, std::span<const std::uint8_t> bytes, std::string& reason) {
        const Time until = clock.now() + kConnectTimeout;
        while (!bytes.empty()) {
            const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
            if (n > 0) {
                bytes = bytes.subspan(static_cast<std::size_t>(n));
            } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
                if (!wait_for(fd, POLLOUT, until)) {
                    reason = "the server did not take what was sent within 2 s";
                    return false;
                }
            } else {
                reason = errno_text("send to " + where());
                return false;
            }
        }
        return true;
    }

    Fd connect_tcp(std::string& reason);
    Fd connect_back(std::string& reason);
    void serve(Session& s, std::string& reason, bool& connected);
    bool read_tcp(Session& s, std::string& reason, bool& connected);
    void read_udp(Session& s);
    bool on_cookie(Session& s, std::string& reason);
    void handle(Session& s, const VrpnMessage& m, Time arrival);
    void run();
};

Fd VrpnClient::Impl::connect_tcp(std::string& reason) {
    set_state("connecting to " + where());
    Fd fd = make_socket(SOCK_STREAM);
    if (!fd.ok()) {
        reason = errno_text("socket");
        return {};
    }
    if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&server), sizeof server) != 0 && errno != EINPROGRESS) {
        reason = errno_text("cannot connect to " + where());
        return {};
    }
    if (!wait_for(fd.get(), POLLOUT, clock.now() + kConnectTimeout)) {
        reason = "no answer from " + where() + " within 2 s";
        return {};
    }
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
        reason = "cannot connect to " + where() + ": " + std::strerror(err);
        return {};
    }
    return fd;
}

// The default mode: listen on the local address that routes to the server, lob "<ip> <port>"
// to the server's UDP port every 2 s, and accept the server's connection back.
Fd VrpnClient::Impl::connect_back(std::string& reason) {
    // A connected UDP socket names the local address that routes to the server.
    sockaddr_in local{};
    {
        Fd route = make_socket(SOCK_DGRAM);
        if (!route.ok() || ::connect(route.get(), reinterpret_cast<const sockaddr*>(&server), sizeof server) != 0) {
            reason = errno_text("no route to " + where());
            return {};
        }
        local = socket_name(route.get());
    }
    // The lobs go from an unconnected socket: a connected one would swallow the next lob to
    // report the ICMP "port unreachable" of a server not up yet.
    Fd lob = make_socket(SOCK_DGRAM);
    Fd listener = make_socket(SOCK_STREAM);
    local.sin_port = 0;
    if (!lob.ok() || !listener.ok() ||
        ::bind(listener.get(), reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0 ||
        ::listen(listener.get(), 1) != 0) {
        reason = errno_text("cannot listen on " + ip_text(local));
        return {};
    }
    const std::uint16_t port = ntohs(socket_name(listener.get()).sin_port);
    const std::vector<std::uint8_t> datagram = encode_vrpn_lob(ip_text(local), port);
    set_state("waiting for the server to connect back (lobbed to " + where() + ", listening on " + ip_text(local) +
              ":" + std::to_string(port) + ")");
    while (!stopping) {
        // A lob that cannot go (no route yet) is tried again with the next.
        (void)::sendto(lob.get(), datagram.data(), datagram.size(), MSG_NOSIGNAL,
                       reinterpret_cast<const sockaddr*>(&server), sizeof server);
        const Time next_lob = clock.now() + kLobInterval;
        while (!stopping && wait_for(listener.get(), POLLIN, next_lob)) {
            sockaddr_in peer{};
            socklen_t len = sizeof peer;
            Fd fd(::accept4(listener.get(), reinterpret_cast<sockaddr*>(&peer), &len, SOCK_NONBLOCK | SOCK_CLOEXEC));
            // Only the server may connect back; anyone else is turned away.
            if (fd.ok() && peer.sin_addr.s_addr == server.sin_addr.s_addr) return fd;
        }
    }
    return {};
}

void VrpnClient::Impl::handle(Session& s, const VrpnMessage& m, Time arrival) {
    std::vector<NetEvent> out;
    {
        std::lock_guard lock(mutex);
        s.reader.read(m, arrival, out, stats);
        if (!out.empty() && !receiving) {
            receiving = true;
            stats.state = "receiving " + address.device + " from " + where();
        }
    }
    last_time = s.reader.last_time();
    for (const NetEvent& e : out) sink(e);
}

bool VrpnClient::Impl::on_cookie(Session& s, std::string& reason) {
    const VrpnCookie& c = *s.framer.cookie();
    if (check_vrpn_cookie(c) == VrpnCookieCheck::refused) {
        reason = "the server's cookie '" + vrpn_cookie_text(c) + "' is not VRPN version 07.x";
        return false;
    }
    if (address.tcp_only) return true;
    // Ask for the low-latency reports over UDP, on the address the server connected back to.
    const sockaddr_in local = socket_name(s.tcp.get());
    sockaddr_in bind_to = local;
    bind_to.sin_port = 0;
    s.udp = make_socket(SOCK_DGRAM);
    if (!s.udp.ok() || ::bind(s.udp.get(), reinterpret_cast<const sockaddr*>(&bind_to), sizeof bind_to) != 0) {
        reason = errno_text("cannot open a UDP socket on " + ip_text(local));
        return false;
    }
    const std::uint16_t port = ntohs(socket_name(s.udp.get()).sin_port);
    const auto message = encode_vrpn_udp_description(port, ip_text(local), 0, 0);
    return send_all(s.tcp.get(), message, reason);
}

bool VrpnClient::Impl::read_tcp(Session& s, std::string& reason, bool& connected) {
    std::uint8_t buf[65536];
    for (int round = 0; round < 16; ++round) {  // then give UDP and the wake fd a turn
        const ssize_t n = ::recv(s.tcp.get(), buf, sizeof buf, 0);
        const Time arrival = clock.now();
        if (n == 0) {
            reason = "the server closed the connection";
            return false;
        }
        if (n < 0) {
            if (errno == EAGAIN || errno == EINTR) return true;
            reason = errno_text("read from " + where());
            return false;
        }
        const bool had_cookie = s.framer.cookie().has_value();
        s.framer.feed({buf, static_cast<std::size_t>(n)});
        if (!had_cookie && s.framer.cookie()) {
            if (!on_cookie(s, reason)) return false;
            connected = true;
            if (ever_connected) count([](NetStats& st) { ++st.reconnects; });
            ever_connected = true;
            set_state("connected to " + where());
            NetEvent e;
            e.kind = NetEvent::Kind::connected;
            e.arrival = arrival;
            e.time = arrival;
            e.detail = address.tcp_only ? "TCP to " + where() : "connected back from " + where() + ", reports over UDP";
            sink(e);
        }
        while (auto m = s.framer.next()) handle(s, *m, arrival);
        if (s.framer.failed()) {
            count([](NetStats& st) { ++st.malformed; });
            reason = "framing error: a message length of " + std::to_string(s.framer.bad_length()) + " bytes";
            return false;
        }
    }
    return true;
}

void VrpnClient::Impl::read_udp(Session& s) {
    std::uint8_t buf[65536];
    for (int round = 0; round < 64; ++round) {
        sockaddr_in from{};
        socklen_t len = sizeof from;
        const ssize_t n = ::recvfrom(s.udp.get(), buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
        const Time arrival = clock.now();
        if (n < 0) return;  // EAGAIN: drained; an error: the TCP side will tell
        if (from.sin_addr.s_addr != server.sin_addr.s_addr) continue;  // not the server's
        const VrpnDatagram d = split_vrpn_datagram({buf, static_cast<std::size_t>(n)});
        for (const VrpnMessage& m : d.messages) handle(s, m, arrival);
        if (d.malformed) count([](NetStats& st) { ++st.malformed; });
    }
}

void VrpnClient::Impl::serve(Session& s, std::string& reason, bool& connected) {
    if (!send_all(s.tcp.get(), make_vrpn_cookie(), reason)) return;
    const Time cookie_until = clock.now() + kCookieTimeout;
    while (!stopping) {
        pollfd p[3] = {{wake.get(), POLLIN, 0}, {s.tcp.get(), POLLIN, 0}, {s.udp.get(), POLLIN, 0}};
        const nfds_t nfds = s.udp.ok() ? 3 : 2;
        const int n = ::poll(p, nfds, connected ? 1000 : poll_ms(cookie_until - clock.now()));
        if (n < 0 && errno != EINTR) {
            reason = errno_text("poll");
            return;
        }
        if (p[1].revents != 0 && !read_tcp(s, reason, connected)) return;
        if (nfds == 3 && p[2].revents != 0) read_udp(s);
        if (!connected && clock.now() >= cookie_until) {
            reason = "no cookie from " + where() + " within 5 s";
            return;
        }
    }
}

void VrpnClient::Impl::run() {
    Duration backoff = kBackoffFirst;
    while (!stopping) {
        std::string reason;
        Session s(address.device, last_time);
        s.tcp = address.tcp_only ? connect_tcp(reason) : connect_back(reason);
        bool connected = false;
        if (s.tcp.ok()) {
            serve(s, reason, connected);
            if (connected) {
                NetEvent e;
                e.kind = NetEvent::Kind::disconnected;
                e.arrival = e.time = clock.now();
                e.detail = stopping ? "the client stopped" : reason;
                sink(e);
                backoff = kBackoffFirst;
                receiving = false;
            }
        }
        if (stopping) break;
        set_state("disconnected: " + reason + "; retrying in " + std::to_string(backoff / kMs) + " ms");
        wait_for(-1, 0, clock.now() + backoff);
        backoff = std::min(2 * backoff, kBackoffMax);
    }
}

VrpnClient::VrpnClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

VrpnClient::~VrpnClient() {
    impl_->stopping = true;
    const std::uint64_t one = 1;
    (void)::write(impl_->wake.get(), &one, sizeof one);
    if (impl_->thread.joinable()) impl_->thread.join();
}

NetStats VrpnClient::stats() const {
    std::lock_guard lock(impl_->mutex);
    return impl_->stats;
}

Result<std::unique_ptr<VrpnClient>> VrpnClient::start(const VrpnAddress& address, Clock& clock, NetSink sink) {
    auto impl = std::make_unique<Impl>(address, clock, std::move(sink));
    impl->server.sin_family = AF_INET;
    impl->server.sin_port = htons(address.port);
    if (::inet_pton(AF_INET, address.host.c_str(), &impl->server.sin_addr) != 1) {
        addrinfo hints{};
        hints.ai_family = AF_INET;  // VRPN is IPv4 only
        hints.ai_socktype = SOCK_STREAM;
        addrinfo* found = nullptr;
        const int rc = ::getaddrinfo(address.host.c_str(), nullptr, &hints, &found);
        if (rc != 0 || found == nullptr) {
            return Error{"vrpn: cannot resolve '" + address.host + "' to an IPv4 address (" + ::gai_strerror(rc) +
                         "); give the server's name or IPv4 address"};
        }
        impl->server.sin_addr = reinterpret_cast<const sockaddr_in*>(found->ai_addr)->sin_addr;
        ::freeaddrinfo(found);
    }
    impl->wake = Fd(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
    if (!impl->wake.ok()) return Error{errno_text("vrpn: eventfd")};
    impl->stats.state = "starting";
    Impl* raw = impl.get();
    impl->thread = std::thread([raw] { raw->run(); });
    return std::unique_ptr<VrpnClient>(new VrpnClient(std::move(impl)));
}

}  // namespace vergence::devices::net
