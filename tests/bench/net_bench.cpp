// The network tracker benchmark of docs/PERFORMANCE.md (issue 17): on loopback, 8 trackers at
// 1 kHz each through VRPN (the default mode: reports over UDP) and through ART DTrack, into a
// threaded DeviceHub as application/net_devices builds a network device (a DeviceSource whose
// devices are PoseFeeds fed from the clients' sinks, read by the pose-stream driver), here for 8.
// For each path and each rate of the hub's update() (1 kHz; 90 Hz, as a demo's frame loop calls
// it; 10 kHz, where the wait for the next update is at most 0.1 ms and what remains is the
// pipeline's own time), during a window of --seconds: the reports the peers served, the reports that reached the
// channel state (the hub's sample listener), how many were lost, and the time from the socket
// read (NetEvent::arrival) to the update() that applied the report, with the reader thread's part
// alone (arrival to the push into the feed).
//
// Each report carries the time it is for (its script time t_s) as its x position and its device
// as y, so that served and received are counted over the same reports: the peers' pose scripts
// count what they serve with t_s in the window, the listener what arrives with t_s in it.
//   net_bench [--seconds S] [--vrpn-sensors]
// --vrpn-sensors: one VRPN tracker with 8 sensors instead of 8 trackers of 1 sensor. Prints
// markdown tables for docs/PERFORMANCE.md; exits 2 when a served report did not arrive.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "application/push_feeds.h"
#include "devices/hub.h"
#include "devices/net/dtrack.h"
#include "devices/net/vrpn_client.h"
#include "devices/pose_driver.h"
#include "runtime/frame_stats.h"
#include "tests/support/dtrack_sender.h"
#include "tests/support/vrpn_peer.h"

using namespace vergence;
using devices::net::NetEvent;

namespace {

constexpr int kTrackers = 8;
constexpr double kRateHz = 1000;
constexpr double kSettleS = 1.0;  // after every device has a sample: VRPN's UDP description is in
constexpr double kDrainS = 0.3;  // after the window, for the reports still on their way

[[noreturn]] void fail(const std::string& message) {
    std::fprintf(stderr, "net_bench: %s\n", message.c_str());
    std::exit(1);
}

// The reports counted: those whose script time t_s lies in [from, from + seconds), by tick (a
// DTrack position is written in mm to 3 decimals, so t_s comes back within 1 us, not exactly).
// `from` is set on the bench's thread once every device is live; the peers' threads read it.
struct Window {
    std::atomic<double> from{std::numeric_limits<double>::infinity()};
    std::int64_t ticks = 10'000;  // seconds * rate
    // The report's tick in the window (0 .. ticks - 1), or -1 outside it.
    std::int64_t tick(double t_s) const {
        const double f = from.load(std::memory_order_relaxed);
        if (!std::isfinite(f)) return -1;
        const std::int64_t k = std::llround((t_s - f) * kRateHz);
        return k >= 0 && k < ticks ? k : -1;
    }
};

// Reports served in the window, per device; each peer's script runs on the peer's thread.
struct Served {
    std::array<std::atomic<std::int64_t>, kTrackers> n{};
    void count(const Window& w, int device, double t_s) {
        if (device >= 0 && device < kTrackers && w.tick(t_s) >= 0) n[device].fetch_add(1, std::memory_order_relaxed);
    }
    std::int64_t total() const {
        std::int64_t s = 0;
        for (const auto& v : n) s += v.load();
        return s;
    }
};

// One client (a VRPN device or the DTrack port) and the devices its events feed.
struct Link {
    std::vector<int> devices;  // added when it connects
    bool by_sensor = false;  // a report's sensor (body) is its device; else devices[0] gets sensor 0
    std::unique_ptr<devices::net::VrpnClient> vrpn;
    std::unique_ptr<devices::net::DtrackReceiver> dtrack;
    // Arrival to the push, in-window reports, on its reader thread only: every report, and the
    // first of each datagram (DTrack's later bodies wait for the pushes of those before them).
    std::vector<double> reader_us, first_us;
    Time last_arrival = 0;
};

// The devices of net_devices' NetSource, 8 of them: a pose feed each, added when its client
// connects, fed on the client's reader thread as NetSource::feed_pose does (the identity transform).
class BenchSource final : public devices::DeviceSource {
public:
    BenchSource(Clock& clock, const Window& window) : clock_(clock), window_(window) {
        for (int d = 0; d < kTrackers; ++d) {
            feeds_[d] = std::make_unique<application::PoseFeed>();
            devices::DeviceDescriptor& desc = descriptors_[d];
            desc.path = "bench:tracker" + std::to_string(d);
            desc.name = "network tracker " + std::to_string(d);
            desc.role = "tracker" + std::to_string(d);
            desc.source = "bench";
            desc.transport = devices::TransportKind::pose;
        }
    }
    ~BenchSource() override {
        for (auto& l : links_) {  // their threads stop before the feeds go
            l->vrpn.reset();
            l->dtrack.reset();
        }
    }
    std::string_view name() const override { return "bench"; }
    std::vector<devices::HotplugEvent> poll(Time) override {
        const std::lock_guard lock(mutex_);
        std::vector<devices::HotplugEvent> out;
        out.swap(pending_);
        return out;
    }
    Result<devices::Transport> open(const devices::DeviceDescriptor& d) override {
        for (int i = 0; i < kTrackers; ++i)
            if (descriptors_[i].path == d.path) return feeds_[i]->transport(d.role);
        return Error{"no such device: " + d.path};
    }

    Link& add_link(std::vector<int> devices, bool by_sensor) {
        links_.push_back(std::make_unique<Link>());
        links_.back()->devices = std::move(devices);
        links_.back()->by_sensor = by_sensor;
        links_.back()->reader_us.reserve(static_cast<std::size_t>(window_.ticks) * kTrackers + 1024);
        links_.back()->first_us.reserve(static_cast<std::size_t>(window_.ticks) * kTrackers + 1024);
        return *links_.back();
    }
    devices::net::NetSink sink(Link& link) {
        return [this, &link](const NetEvent& ev) { on_event(link, ev); };
    }
    const std::vector<std::unique_ptr<Link>>& links() const { return links_; }

private:
    void on_event(Link& link, const NetEvent& ev) {
        if (ev.kind == NetEvent::Kind::connected || ev.kind == NetEvent::Kind::disconnected) {
            const std::lock_guard lock(mutex_);
            for (int d : link.devices)
                pending_.push_back({ev.kind == NetEvent::Kind::connected ? devices::HotplugEvent::Kind::added
                                                                         : devices::HotplugEvent::Kind::removed,
                                    descriptors_[d]});
            return;
        }
        if (ev.kind != NetEvent::Kind::pose || ev.flystick || !ev.pose.tracked) return;
        int device = -1;
        if (link.by_sensor) {
            if (std::find(link.devices.begin(), link.devices.end(), ev.sensor) != link.devices.end())
                device = ev.sensor;
        } else if (ev.sensor == 0) {
            device = link.devices.front();
        }
        if (device < 0) return;
        devices::PoseReading r;
        r.arrival = ev.arrival;
        r.sample.time = ev.time;
        r.sample.origin = devices::PoseOrigin::exact;
        r.sample.pose.position = ev.pose.position;
        r.sample.pose.orientation = ev.pose.orientation;
        r.sample.pose.validity = devices::kPositionValid | devices::kOrientationValid;
        const Time pushed = clock_.now();
        feeds_[device]->push(r);
        const bool first = ev.arrival != link.last_arrival;
        link.last_arrival = ev.arrival;
        if (window_.tick(ev.pose.position.x) < 0) return;
        const double us = to_seconds(pushed - ev.arrival) * 1e6;
        link.reader_us.push_back(us);
        if (first) link.first_us.push_back(us);
    }

    Clock& clock_;
    const Window& window_;
    std::array<std::unique_ptr<application::PoseFeed>, kTrackers> feeds_;
    std::array<devices::DeviceDescriptor, kTrackers> descriptors_;
    std::mutex mutex_;
    std::vector<devices::HotplugEvent> pending_;
    std::vector<std::unique_ptr<Link>> links_;
};

// The kernel's count of UDP datagrams dropped for a full receive buffer (every socket of the host).
long long udp_rcvbuf_errors() {
    std::ifstream in("/proc/net/snmp");
    std::string header, values, line;
    while (std::getline(in, line)) {
        if (line.rfind("Udp:", 0) != 0) continue;
        if (header.empty()) {
            header = line;
        } else {
            values = line;
            break;
        }
    }
    std::istringstream h(header), v(values);
    std::string name, value;
    while (h >> name && v >> value)
        if (name == "RcvbufErrors") return std::atoll(value.c_str());
    return -1;
}

std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string one, five, fifteen;
    in >> one >> five >> fifteen;
    return one + " " + five + " " + fifteen;
}

struct PathFigures {
    std::string path, update;
    std::int64_t nominal = 0, served = 0, received = 0, duplicates = 0;
    std::uint64_t overflows = 0;
    long long udp_drops = 0;
    runtime::Percentiles latency, reader, first;
};

enum class Path { vrpn, vrpn_sensors, dtrack };

PathFigures run(Path path, double update_hz, double seconds) {
    SteadyClock clock;
    Window window;
    window.ticks = std::llround(seconds * kRateHz);
    Served served;
    const long long drops_before = udp_rcvbuf_errors();

    auto owned = std::make_unique<BenchSource>(clock, window);
    BenchSource& source = *owned;
    std::unique_ptr<test::VrpnPeer> peer;
    std::unique_ptr<test::DtrackSender> sender;
    if (path == Path::dtrack) {
        Link& link = source.add_link({0, 1, 2, 3, 4, 5, 6, 7}, true);
        auto receiver = devices::net::DtrackReceiver::start({"127.0.0.1", 0, std::nullopt}, clock, source.sink(link));
        if (!receiver) fail(receiver.error().message);
        link.dtrack = std::move(*receiver);
        test::DtrackSenderConfig config;
        config.port = link.dtrack->port();
        config.rate_hz = kRateHz;
        for (int b = 0; b < kTrackers; ++b) {
            test::DtrackBodyConfig body;
            body.id = b;
            body.pose = [&served, &window, b](double t_s) {
                served.count(window, b, t_s);
                return test::DtrackPose{{t_s, static_cast<double>(b), 1.0}};
            };
            config.bodies.push_back(std::move(body));
        }
        auto started = test::DtrackSender::start(std::move(config));
        if (!started) fail(started.error().message);
        sender = std::move(*started);
    } else {
        test::VrpnPeerConfig config;
        const bool one_tracker = path == Path::vrpn_sensors;
        for (int k = 0; k < (one_tracker ? 1 : kTrackers); ++k) {
            test::VrpnTrackerConfig t;
            t.name = "Tracker" + std::to_string(k);
            t.sensors = one_tracker ? kTrackers : 1;
            t.rate_hz = kRateHz;
            t.pose = [&served, &window, k, one_tracker](int sensor, double t_s) {
                const int device = one_tracker ? sensor : k;
                served.count(window, device, t_s);
                return test::VrpnSensorPose{{t_s, static_cast<double>(device), 1.0}, {0, 0, 0, 1}};
            };
            config.trackers.push_back(std::move(t));
        }
        auto started = test::VrpnPeer::start(std::move(config));
        if (!started) fail(started.error().message);
        peer = std::move(*started);
        for (int k = 0; k < (one_tracker ? 1 : kTrackers); ++k) {
            Link& link = one_tracker ? source.add_link({0, 1, 2, 3, 4, 5, 6, 7}, true) : source.add_link({k}, false);
            const std::string spec = "Tracker" + std::to_string(k) + "@127.0.0.1:" + std::to_string(peer->port());
            auto address = devices::net::parse_vrpn_address(spec);
            if (!address) fail(address.error().message);
            auto client = devices::net::VrpnClient::start(*address, clock, source.sink(link));
            if (!client) fail(client.error().message);
            link.vrpn = std::move(*client);
        }
    }

    devices::DeviceHub hub(clock, devices::DeviceHub::Mode::threaded);
    hub.add_driver(std::make_unique<devices::PoseStreamDriver>());
    hub.add_source(std::move(owned));
    const auto ticks = static_cast<std::size_t>(window.ticks);
    std::array<std::vector<std::uint8_t>, kTrackers> seen;
    for (auto& s : seen) s.assign(ticks, 0);
    std::array<bool, kTrackers> live{};
    std::vector<double> latency_us;
    latency_us.reserve(ticks * kTrackers);
    std::int64_t duplicates = 0;
    double newest_t_s = -1;
    hub.set_sample_listener([&](devices::DeviceHandle, const devices::Sample& s) {
        if (s.kind != devices::ChannelKind::pose) return;
        const Time applied = clock.now();
        const double t_s = s.pose.position.x;
        const auto device = static_cast<int>(std::lround(s.pose.position.y));
        if (device < 0 || device >= kTrackers) return;
        live[device] = true;
        newest_t_s = std::max(newest_t_s, t_s);
        const std::int64_t tick = window.tick(t_s);
        if (tick < 0) return;
        if (seen[device][tick]) {
            ++duplicates;
            return;
        }
        seen[device][tick] = 1;
        latency_us.push_back(to_seconds(applied - s.arrival) * 1e6);
    });

    // The hub's update on this thread at update_hz, on a grid (a late one skips ahead, as a loop
    // would).
    const Time origin = clock.now();
    std::int64_t n = 0;
    const Time give_up = origin + from_seconds(seconds + 20);
    bool window_set = false;
    Time settled = 0;
    for (;;) {
        const Time now = clock.now();
        hub.update(now);
        if (now > give_up) fail("gave up: the devices did not all come, or the window did not close");
        if (!window_set && std::all_of(live.begin(), live.end(), [](bool b) { return b; })) {
            if (settled == 0) settled = now + from_seconds(kSettleS);
            if (now >= settled) {
                // From a whole second of script time well past the newest report, so that the
                // peers have not served any of it yet.
                window.from = std::ceil(newest_t_s + 0.5);
                window_set = true;
            }
        }
        if (window_set && newest_t_s >= window.from.load() + seconds + kDrainS) break;
        n = std::max(n + 1, grid_ticks_until(origin, clock.now(), update_hz));
        clock.sleep_until(grid_time(origin, n, update_hz));
    }

    PathFigures r;
    r.path = path == Path::dtrack ? "DTrack (UDP)"
             : path == Path::vrpn ? "VRPN (UDP), 8 trackers"
                                  : "VRPN (UDP), 8 sensors";
    char update[32];
    std::snprintf(update, sizeof update, update_hz >= 1000 ? "%.0f kHz" : "%.0f Hz",
                  update_hz >= 1000 ? update_hz / 1000 : update_hz);
    r.update = update;
    r.nominal = static_cast<std::int64_t>(ticks) * kTrackers;
    r.served = served.total();
    for (const auto& s : seen) r.received += std::count_if(s.begin(), s.end(), [](std::uint8_t v) { return v != 0; });
    r.duplicates = duplicates;
    r.overflows = hub.overflows();
    r.latency = runtime::percentiles(latency_us);
    std::vector<double> reader, first;
    for (const auto& l : source.links()) {
        reader.insert(reader.end(), l->reader_us.begin(), l->reader_us.end());
        first.insert(first.end(), l->first_us.begin(), l->first_us.end());
    }
    r.reader = runtime::percentiles(reader);
    r.first = runtime::percentiles(first);
    hub.set_sample_listener(nullptr);
    peer.reset();
    sender.reset();
    r.udp_drops = udp_rcvbuf_errors() - drops_before;
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    double seconds = 10;
    bool sensors = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--seconds" && i + 1 < argc) {
            seconds = std::atof(argv[++i]);
            if (!(seconds > 0 && seconds <= 600)) fail("--seconds takes a number of seconds, 0 to 600");
        } else if (a == "--vrpn-sensors") {
            sensors = true;
        } else {
            fail("unknown argument " + a + " (usage: net_bench [--seconds S] [--vrpn-sensors])");
        }
    }
    const Path vrpn = sensors ? Path::vrpn_sensors : Path::vrpn;
    const std::string load_before = load_average();
    std::vector<PathFigures> results;
    for (const Path p : {vrpn, Path::dtrack})
        for (const double hz : {1000.0, 90.0, 10'000.0}) {
            results.push_back(run(p, hz, seconds));
            const PathFigures& r = results.back();
            std::fprintf(stderr, "%s, update %s: %lld of %lld received\n", r.path.c_str(), r.update.c_str(),
                         static_cast<long long>(r.received), static_cast<long long>(r.served));
        }
    std::printf("command: %s", argv[0]);
    for (int i = 1; i < argc; ++i) std::printf(" %s", argv[i]);
    std::printf("\nload average before: %s, after: %s\n", load_before.c_str(), load_average().c_str());
    std::printf("8 trackers at %.0f Hz, a window of %g s for each row, on loopback\n\n", kRateHz, seconds);
    std::printf(
        "| path | hub update | served | received | lost | arrival to channel median | p99 | max |\n"
        "|---|---|---|---|---|---|---|---|\n");
    for (const PathFigures& r : results)
        std::printf("| %s | %s | %lld of %lld | %lld | %lld | %.3f ms | %.3f ms | %.3f ms |\n", r.path.c_str(),
                    r.update.c_str(), static_cast<long long>(r.served), static_cast<long long>(r.nominal),
                    static_cast<long long>(r.received), static_cast<long long>(r.served - r.received),
                    r.latency.median / 1e3, r.latency.p99 / 1e3, r.latency.max / 1e3);
    std::printf(
        "\nThe reader thread's part (arrival to the push into the feed):\n\n"
        "| path | hub update | every report median | p99 | a datagram's first report median | p99 |\n"
        "|---|---|---|---|---|---|\n");
    for (const PathFigures& r : results)
        std::printf("| %s | %s | %.1f us | %.1f us | %.1f us | %.1f us |\n", r.path.c_str(), r.update.c_str(),
                    r.reader.median, r.reader.p99, r.first.median, r.first.p99);
    std::printf("\n");
    for (const PathFigures& r : results)
        std::printf("%s, %s: %lld duplicates, %llu ring overflows, %lld UDP receive-buffer drops (host-wide)\n",
                    r.path.c_str(), r.update.c_str(), static_cast<long long>(r.duplicates),
                    static_cast<unsigned long long>(r.overflows), r.udp_drops);
    bool lost = false;
    for (const PathFigures& r : results) lost = lost || r.served != r.received;
    return lost ? 2 : 0;
}
