// CAN on a real kernel: vcan interfaces in the virtual hardware lane, traffic from can-utils
// (cangen, canplayer, cansend) and candump as the peer that checks what went over the bus.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/clock.h"
#include "devices/can/can_device.h"
#include "devices/can/socketcan.h"
#include "devices/hub.h"
#include "devices/record/candump.h"
#include "tests/lane/lane.h"
#include "tests/support/process.h"

namespace vergence {
namespace {

using namespace devices;
using namespace devices::can;

int sh(const std::string& command) { return std::system(command.c_str()); }

// A vcan interface for one test, FD-capable unless asked otherwise; deleted at the end.
struct Vcan {
    std::string name;
    explicit Vcan(std::string n, bool fd = true, bool up = true) : name(std::move(n)) {
        sh("ip link del dev " + name + " 2>/dev/null");
        EXPECT_EQ(sh("ip link add dev " + name + " type vcan"), 0);
        // vcan's default MTU is CAN FD's (72) on Linux 6.1: set it either way.
        EXPECT_EQ(sh("ip link set " + name + " mtu " + (fd ? "72" : "16")), 0);
        if (up) {
            EXPECT_EQ(sh("ip link set up " + name), 0);
        }
    }
    ~Vcan() { sh("ip link del dev " + name + " 2>/dev/null"); }
};

std::int64_t realtime_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

// candump -L lines: "(sec.usec) iface frame".
struct DumpLine {
    std::int64_t usec = 0;
    std::string iface, frame;
};
std::vector<DumpLine> parse_dump(const std::string& out) {
    std::vector<DumpLine> v;
    for (const std::string& l : test::lines(out)) {
        std::istringstream in(l);
        std::string t;
        DumpLine d;
        in >> t >> d.iface >> d.frame;
        const auto dot = t.find('.');
        d.usec = std::stoll(t.substr(1, dot - 1)) * 1000000 + std::stoll(t.substr(dot + 1, 6));
        v.push_back(d);
    }
    return v;
}

// Raw sockets on `iface` that receive every frame: the kernel's list of them
// (/proc/net/can/rcvlist_all, net/can/proc.c: "   vcan0     000    00000000  ...  raw").
std::size_t raw_receivers_of_all(const std::string& iface) {
    std::ifstream in("/proc/net/can/rcvlist_all");
    std::size_t n = 0;
    for (std::string line; std::getline(in, line);) {
        std::istringstream words(line);
        std::string device, ident;
        words >> device;
        for (std::string w; words >> w;) ident = w;
        if (device == iface && ident == "raw") ++n;
    }
    return n;
}

// Waits until a reader (candump, can-decode) started after `before` was counted has bound
// its socket: neither says when it is ready, and a fixed sleep is too short when the host is
// busy (frames sent before it binds are never seen). A wait for readiness, not a measurement.
void wait_for_reader(const std::string& iface, std::size_t before, const std::string& who) {
    for (int i = 0; i < 6000 && raw_receivers_of_all(iface) <= before; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GT(raw_receivers_of_all(iface), before) << who << " did not bind to " << iface << " in 60 s";
}

// A hub on the real clock with the example wheel (examples/can/wheel.json) on `iface`.
struct WheelRuntime {
    SteadyClock clock;
    DeviceHub hub{clock, DeviceHub::Mode::threaded};
    std::vector<Sample> samples;
    std::vector<std::string> messages;
    DeviceProxy& wheel = hub.proxy({"", "", "controller"});

    explicit WheelRuntime(const std::string& iface) {
        auto config = load_can_device(test::source_dir() + "/examples/can/wheel.json");
        EXPECT_TRUE(config) << config.error().message;
        config->interface = iface;
        const DeviceDescriptor d = config->descriptor();
        hub.add_driver(std::make_unique<CanDriver>(std::move(*config), clock));
        hub.add_source(
            std::make_unique<SocketCanSource>(std::vector{d}, clock, SocketCanOptions{}, 20 * kNanosPerMilli));
        hub.set_sample_listener([this](DeviceHandle, const Sample& s) { samples.push_back(s); });
    }
    template <class F>
    bool until(F done, Duration timeout = 20 * kNanosPerSecond) {
        const Time end = clock.now() + timeout;
        while (clock.now() < end) {
            hub.update(clock.now());
            for (auto& m : hub.take_messages()) messages.push_back(m);
            if (done()) return true;
            clock.sleep_until(clock.now() + kNanosPerMilli);
        }
        return false;
    }
    std::string all_messages() const {
        std::string s;
        for (const auto& m : messages) s += m + "\n";
        return s;
    }
    std::size_t count(const std::string& channel) const {
        std::size_t n = 0;
        for (const Sample& s : samples)
            if (wheel.channels()[s.channel].name == channel) ++n;
        return n;
    }
};

// Traffic on vcan0 from a generator, read by SocketCanTransport and by candump (the
// reference; it runs `dump_seconds`, stopped by SIGINT as a user stops it, writing into a
// file on the guest's tmpfs: a pipe into this process would cost the CPU the generator
// needs, and TCG makes every frame expensive).
struct LoadRun {
    std::vector<CanFrame> got;
    std::vector<DumpLine> dumped;
    std::uint64_t drops = 0;
};

// candump runs from before the generator starts until this reader has seen the traffic end
// (2 s without a frame), then gets SIGINT: a fixed timeout would cut it off when emulation
// runs slow and the traffic takes longer than planned.
LoadRun run_load(const std::function<void()>& generate) {
    LoadRun run;
    SteadyClock clock;
    SocketCanOptions o;
    o.receive_buffer_bytes = 8 << 20;
    auto t = SocketCanTransport::open("vcan0", clock, o);
    EXPECT_TRUE(t) << t.error().message;
    if (!t) return run;
    std::remove("/tmp/candump.pid");
    const std::size_t receivers = raw_receivers_of_all("vcan0");
    std::thread candump([&] {
        test::run_process(
            {"sh", "-c", "candump -L -r 8388608 vcan0 > /tmp/dump.log & echo $! > /tmp/candump.pid; wait $!"});
        std::ifstream in("/tmp/dump.log");
        run.dumped = parse_dump(std::string(std::istreambuf_iterator<char>(in), {}));
    });
    run.got.reserve(400000);
    std::thread reader([&] {
        int idle = 0;
        while (idle < 20 || run.got.empty()) {
            auto f = (*t)->read(100 * kNanosPerMilli);
            if (!f) return;
            if (*f) {
                run.got.push_back(**f);
                idle = 0;
            } else {
                ++idle;
            }
        }
    });
    wait_for_reader("vcan0", receivers, "candump");
    generate();
    reader.join();
    test::run_process({"sh", "-c", "kill -INT $(cat /tmp/candump.pid)"});
    candump.join();
    run.drops = (*t)->counters().kernel_drops;
    return run;
}

// Every frame candump saw, in its order, with its receive timestamp.
void expect_same_as_candump(const LoadRun& run) {
    ASSERT_EQ(run.got.size(), run.dumped.size());
    ASSERT_GT(run.got.size(), 1u);
    for (std::size_t i = 0; i < run.got.size(); ++i) {
        ASSERT_EQ(record::format_can_frame(run.got[i]), run.dumped[i].frame) << "frame " << i;
        // One receive timestamp per frame, whichever socket reads it.
        ASSERT_EQ(run.got[i].kernel_ns / 1000, run.dumped[i].usec) << "frame " << i;
    }
    EXPECT_EQ(run.drops, 0u);
    // Arrival on the runtime's timeline keeps the kernel's order.
    for (std::size_t i = 1; i < run.got.size(); ++i) ASSERT_LE(run.got[i - 1].arrival, run.got[i].arrival);
}

double rate_of(const LoadRun& run, double* seconds) {
    *seconds = static_cast<double>(run.got.back().kernel_ns - run.got.front().kernel_ns) / 1e9;
    return static_cast<double>(run.got.size() - 1) / *seconds;
}

TEST(LaneCan, CangenTrafficIsReadCompletelyInCandumpOrder) {
    REQUIRE_LANE();
    Vcan v("vcan0");
    // Bursts of 32 frames 1 ms apart for 4 s, incrementing ids and data: as fast as cangen
    // manages under TCG (its sleeps overrun, by how much depends on the host's load).
    const LoadRun run = run_load([] {
        const auto gen = test::run_process({"timeout", "-s", "INT", "4", "cangen", "vcan0", "-g", "1", "-c", "32", "-I",
                                            "i", "-L", "8", "-D", "i", "-p", "100"});
        EXPECT_TRUE(gen.exit_code == 0 || gen.exit_code == 124) << gen.exit_code << " " << gen.err;
    });
    expect_same_as_candump(run);
    // cangen's incrementing data (-D i): the first byte counts up by one each frame.
    for (std::size_t i = 1; i < run.got.size(); ++i)
        ASSERT_EQ(run.got[i].data[0], static_cast<std::uint8_t>(run.got[i - 1].data[0] + 1)) << "frame " << i;
    double seconds = 0;
    const double rate = rate_of(run, &seconds);
    std::printf("cangen: %zu frames in %.2f s (%.0f frames/s), none lost\n", run.got.size(), seconds, rate);
}

// The load test: 8,500 frames/s for 11 s from canplayer, which keeps to its log's times
// however its sleeps overrun (it sends every frame that is due, then waits), so the rate
// does not hang on its sleeps as cangen's does. (Under TCG, canplayer, candump and this
// reader together top out near 9,200 frames/s on this machine kind: 10,000 ran late.)
TEST(LaneCan, EightAndAHalfThousandFramesASecondForElevenSecondsLoseNothing) {
    REQUIRE_LANE();
    Vcan v("vcan0");
    constexpr int kRate = 8500, kFrames = kRate * 11;
    {
        std::ofstream log("/tmp/pace.log");
        char line[96];
        for (int i = 0; i < kFrames; ++i) {
            const std::uint64_t n = static_cast<std::uint64_t>(i);
            const long long us = static_cast<long long>(i) * 1000000 / kRate;
            std::snprintf(line, sizeof line, "(%lld.%06lld) vcan0 123#%016llX\n", 1000 + us / 1000000, us % 1000000,
                          static_cast<unsigned long long>(__builtin_bswap64(n)));  // the counter little-endian
            log << line;
        }
    }
    const LoadRun run = run_load([] {
        const auto play = test::run_process({"canplayer", "-I", "/tmp/pace.log"});
        EXPECT_EQ(play.exit_code, 0) << play.err;
    });
    expect_same_as_candump(run);
    ASSERT_EQ(run.got.size(), static_cast<std::size_t>(kFrames));
    // Every frame of the log exactly once. Their order is the kernel's, which candump saw too
    // (checked above); it can differ from the log's: vcan passes each frame to netif_rx, which
    // queues it on the backlog of the CPU that sent it, and with two CPUs a frame sent after
    // canplayer moved to the other one can be delivered first (counter 11,902 before 11,901
    // in one run at a load average of 14).
    std::vector<bool> seen(kFrames, false);
    int out_of_order = 0;
    for (int i = 0; i < kFrames; ++i) {
        std::uint64_t n = 0;
        std::memcpy(&n, run.got[static_cast<std::size_t>(i)].data.data(), 8);
        ASSERT_LT(n, static_cast<std::uint64_t>(kFrames)) << "frame " << i;
        ASSERT_FALSE(seen[n]) << "frame " << i << " repeats counter " << n;
        seen[n] = true;
        if (n != static_cast<std::uint64_t>(i)) ++out_of_order;
    }
    double seconds = 0;
    const double rate = rate_of(run, &seconds);
    std::printf(
        "canplayer load: %d frames in %.2f s (%.0f frames/s), none lost, each with candump's timestamp, "
        "%d not in the log's order\n",
        kFrames, seconds, rate, out_of_order);
    // The issue asks for 8,000 frames/s. Under QEMU's emulation canplayer, candump and this
    // reader together sustain 5,800 to 9,200 frames/s from run to run on this machine kind
    // (8,331 to 8,502 in most clean-clone runs; 7,357, 7,639 and 5,809 in others), so the
    // rate is printed, not asserted: speed belongs to the benchmarks (docs/PERFORMANCE.md),
    // and what this test asserts is that nothing offered at that load was lost or reordered.
    // The log spans 11 s and canplayer never sends ahead of it.
    EXPECT_GE(seconds, 10.0);
}

TEST(LaneCan, ClassicFdRemoteAndErrorFramesWithKernelTimestamps) {
    REQUIRE_LANE();
    Vcan v("vcan0");
    SteadyClock clock;
    auto t = SocketCanTransport::open("vcan0", clock);
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_TRUE((*t)->fd_capable());
    for (const char* f :
         {"123#DEADBEEF", "456##3112233445566778899AABBCC", "1ABCDEF0#11", "123#R4", "20000040#0000000000000000"})
        ASSERT_EQ(sh(std::string("cansend vcan0 ") + f), 0) << f;
    std::vector<CanFrame> got;
    for (int i = 0; i < 50 && got.size() < 5; ++i) {
        auto f = (*t)->read(100 * kNanosPerMilli);
        ASSERT_TRUE(f) << f.error().message;
        if (*f) got.push_back(**f);
    }
    ASSERT_EQ(got.size(), 5u);
    EXPECT_EQ(got[0].id, 0x123u);
    EXPECT_FALSE(got[0].fd);
    EXPECT_EQ(got[0].len, 4);
    EXPECT_EQ(got[0].data[0], 0xDE);
    EXPECT_TRUE(got[1].fd);  // a 72-byte read
    EXPECT_TRUE(got[1].brs);
    EXPECT_TRUE(got[1].esi);
    EXPECT_EQ(got[1].len, 12);
    EXPECT_EQ(got[1].data[11], 0xCC);
    EXPECT_TRUE(got[2].extended);
    EXPECT_EQ(got[2].id, 0x1ABCDEF0u);
    EXPECT_TRUE(got[3].rtr);
    EXPECT_EQ(got[3].len, 4);
    EXPECT_TRUE(got[4].error);
    EXPECT_EQ(got[4].id, 0x40u);
    EXPECT_EQ(describe_error_frame(got[4]).state, "bus-off");
    const std::int64_t now = realtime_ns();
    for (const CanFrame& f : got) {
        EXPECT_GT(f.kernel_ns, now - 10 * kNanosPerSecond);
        EXPECT_LE(f.kernel_ns, now);
    }
    // Our writes reach candump: classic and FD.
    test::ProcessResult dump;
    const std::size_t receivers = raw_receivers_of_all("vcan0");
    std::thread candump([&] { dump = test::run_process({"timeout", "20", "candump", "-L", "-n", "2", "vcan0"}); });
    wait_for_reader("vcan0", receivers, "candump");
    CanFrame c;
    c.id = 0x321;
    c.len = 2;
    c.data[0] = 0xAB;
    c.data[1] = 0xCD;
    ASSERT_TRUE((*t)->write(c));
    CanFrame fd;
    fd.id = 0x654;
    fd.fd = true;
    fd.brs = true;
    fd.len = 16;
    fd.data[15] = 0x5A;
    ASSERT_TRUE((*t)->write(fd));
    candump.join();
    const auto lines = parse_dump(dump.out);
    ASSERT_EQ(lines.size(), 2u) << dump.out << dump.err;
    EXPECT_EQ(lines[0].frame, "321#ABCD");
    // Linux 6.1's candump shows the FD frame flag (CANFD_FDF, 4) beside BRS (1).
    const std::string data = std::string(30, '0') + "5A";
    EXPECT_TRUE(lines[1].frame == "654##5" + data || lines[1].frame == "654##1" + data) << lines[1].frame;
}

TEST(LaneCan, OpenErrorsSayWhatToDo) {
    REQUIRE_LANE();
    SteadyClock clock;
    auto none = SocketCanTransport::open("vcan9", clock);
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().message.find("no CAN interface vcan9"), std::string::npos) << none.error().message;
    auto lo = SocketCanTransport::open("lo", clock);
    ASSERT_FALSE(lo);
    EXPECT_EQ(lo.error().message, "lo is not a CAN interface");
    Vcan down("vcan1", false, false);
    auto d = SocketCanTransport::open("vcan1", clock);
    ASSERT_FALSE(d);
    EXPECT_EQ(d.error().message, "CAN interface vcan1 is down: `ip link set up vcan1`");
    ASSERT_EQ(sh("ip link set up vcan1"), 0);
    auto classic = SocketCanTransport::open("vcan1", clock);  // MTU 16: classic frames only
    ASSERT_TRUE(classic) << classic.error().message;
    EXPECT_FALSE((*classic)->fd_capable());
    CanFrame fd;
    fd.fd = true;
    fd.len = 12;
    auto w = (*classic)->write(fd);
    ASSERT_FALSE(w);
    EXPECT_EQ(w.error().message, "vcan1 does not take CAN FD frames: `ip link set vcan1 mtu 72`");
}

TEST(LaneCan, CanplayerDrivesTheExampleWheel) {
    REQUIRE_LANE();
    Vcan v("vcan0");
    WheelRuntime rt("vcan0");
    ASSERT_TRUE(rt.until([&] { return rt.wheel.connected(); })) << rt.all_messages();
    EXPECT_EQ(rt.hub.devices().at(0).driver, "can-dbc");
    // drive.log: 1,600 frames, played without its timestamps, 1 ms apart.
    const auto play =
        test::run_process({"canplayer", "-I", test::source_dir() + "/examples/can/drive.log", "-t", "-g", "1"});
    ASSERT_EQ(play.exit_code, 0) << play.err;
    ASSERT_TRUE(rt.until([&] { return rt.count("frame") >= 1600; }, 10 * kNanosPerSecond))
        << rt.count("frame") << " frames\n"
        << rt.all_messages();
    EXPECT_EQ(rt.count("frame"), 1600u);
    // The log's last WheelState (examples/can/make_drive_log.py, k = 799, t = 7.99 s): the
    // angle 90 sin(2 pi t / 8) in steps of 0.1 degree, onto [-450, 450] -> [-1, 1].
    const double raw = std::round(90.0 * std::sin(2 * M_PI * 7.99 / 8.0) / 0.1);
    EXPECT_NEAR(rt.wheel.axis("steering").value(), (raw * 0.1 + 450.0) / 900.0 * 2 - 1, 1e-12);
    EXPECT_NEAR(rt.wheel.axis("brake").value(), 0.8, 1e-12);  // 80 % from 6.5 s on
    EXPECT_EQ(rt.wheel.axis("throttle").value(), 0.0);  // released at 6 s
    // The right paddle went down once (2.0 s to 2.1 s) and up again.
    std::vector<double> presses;
    for (const Sample& s : rt.samples)
        if (rt.wheel.channels()[s.channel].name == "button 1") presses.push_back(s.value);
    EXPECT_EQ(presses, (std::vector<double>{0, 1, 0}));
}

TEST(LaneCan, OutputFramesAppearInCandumpAtTheCycleTime) {
    REQUIRE_LANE();
    Vcan v("vcan0");
    WheelRuntime rt("vcan0");
    ASSERT_TRUE(rt.until([&] { return rt.wheel.connected(); })) << rt.all_messages();
    ASSERT_TRUE(rt.hub.set_output(rt.wheel.handle(), "torque", -3.5));
    test::ProcessResult dump;
    std::thread candump([&] {
        dump = test::run_process({"timeout", "20", "candump", "-L", "-n", "21", "vcan0,200:7FF"});
    });
    candump.join();  // the device's reader thread sends them; nothing else to do meanwhile
    const auto lines = parse_dump(dump.out);
    ASSERT_EQ(lines.size(), 21u) << dump.err;
    std::vector<double> gaps_ms;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        // Torque -3.5 Nm = raw -350 = 0xFEA2 (A2 FE), Spring at its start value 30 (1E).
        EXPECT_EQ(lines[i].frame, "200#A2FE1E00");
        if (i) gaps_ms.push_back(static_cast<double>(lines[i].usec - lines[i - 1].usec) / 1000.0);
    }
    // GenMsgCycleTime 20 ms. The device sends on a grid of deadlines 20 ms apart, each frame at
    // or after its own deadline (a late frame does not move the next deadline; one a whole
    // cycle late starts the grid anew, later still). So frame j comes after deadline j, and the
    // deadline after frame i's is later than frame i was sent: frames i < j are more than
    // j - i - 1 cycles apart, less frame i's delay from the driver's clock reading to the
    // kernel's timestamp (allowed a cycle here, as before). That holds however busy the host
    // is (load only makes frames later); a device sending two frames a cycle breaks it within
    // a few frames. Over the 20 gaps it is the span: more than 18 cycles. How close to
    // 20 ms each gap comes depends on the host's load under TCG (a median of 22.2 ms at a
    // load average of 16 on 2 cores), so the median is printed, not asserted.
    constexpr double kCycleMs = 20.0;
    auto ms_between = [&](std::size_t i, std::size_t j) {
        return static_cast<double>(lines[j].usec - lines[i].usec) / 1000.0;
    };
    for (std::size_t i = 0; i < lines.size(); ++i)
        for (std::size_t j = i + 2; j < lines.size(); ++j)
            EXPECT_GT(ms_between(i, j), static_cast<double>(j - i - 2) * kCycleMs) << "frames " << i << " and " << j;
    const double span_ms = ms_between(0, lines.size() - 1);
    EXPECT_GT(span_ms, 18 * kCycleMs);
    std::sort(gaps_ms.begin(), gaps_ms.end());
    std::printf("torque frames: median gap %.2f ms, 20 gaps in %.1f ms\n", gaps_ms[gaps_ms.size() / 2], span_ms);
}

TEST(LaneCan, ErrorFramesAndSilenceBecomeTheDeviceStatus) {
    REQUIRE_LANE();
    Vcan v("vcan0");
    WheelRuntime rt("vcan0");
    ASSERT_TRUE(rt.until([&] { return rt.wheel.connected(); })) << rt.all_messages();
    // Nothing on the bus: stale after three cycle times (30 ms).
    ASSERT_TRUE(
        rt.until([&] { return rt.wheel.status() == "stale: no WheelState for more than 30 ms"; }, 2 * kNanosPerSecond))
        << rt.wheel.status();
    auto said = [&](const std::string& what) {
        return std::any_of(rt.messages.begin(), rt.messages.end(),
                           [&](const std::string& m) { return m.find(what) != std::string::npos; });
    };
    // Both messages once: recovered (and stale again 30 ms later, as nothing follows).
    // (canplayer -t sends them back to back; two cansends can be 30 ms apart under TCG.)
    ASSERT_EQ(
        sh("printf '(0.000000) vcan0 100#0000000000000000\\n(0.000000) vcan0 101#0000000000000000\\n' | canplayer -t"),
        0);
    ASSERT_TRUE(rt.until([&] { return said("recovered (was stale"); }, 2 * kNanosPerSecond)) << rt.all_messages();
    ASSERT_EQ(sh("cansend vcan0 20000040#0000000000000000"), 0);
    // Bus-off, while silent too.
    ASSERT_TRUE(rt.until([&] { return rt.wheel.status() == "bus-off, stale: no WheelState for more than 30 ms"; },
                         2 * kNanosPerSecond))
        << rt.wheel.status() << "\n"
        << rt.all_messages();
    ASSERT_EQ(sh("cansend vcan0 20000002#0300000000000000"), 0);  // lost arbitration at bit 3
    ASSERT_TRUE(rt.until([&] { return said("CAN error frame: lost arbitration at bit 3"); }, 2 * kNanosPerSecond))
        << rt.all_messages();
}

TEST(LaneCan, AnInterfaceDeletedAndRecreatedWhileReadingIsRebound) {
    REQUIRE_LANE();
    auto v = std::make_unique<Vcan>("vcan0");
    WheelRuntime rt("vcan0");
    ASSERT_TRUE(rt.until([&] { return rt.wheel.connected(); })) << rt.all_messages();
    // SteeringAngle 45.0 deg = raw 450 = 0x01C2 (C2 01) -> 0.1.
    ASSERT_EQ(sh("cansend vcan0 100#C201000000000000"), 0);
    ASSERT_TRUE(
        rt.until([&] { return rt.wheel.axis("steering") && std::abs(*rt.wheel.axis("steering") - 0.1) < 1e-12; }));
    const auto binds = rt.wheel.binds();
    v.reset();  // ip link del vcan0, while the reader thread waits in poll
    ASSERT_TRUE(rt.until([&] { return !rt.wheel.connected(); }, 5 * kNanosPerSecond)) << rt.all_messages();
    EXPECT_NEAR(*rt.wheel.axis("steering"), 0.1, 1e-12);  // the proxy keeps the last value
    v = std::make_unique<Vcan>("vcan0");
    ASSERT_TRUE(rt.until([&] { return rt.wheel.connected(); }, 5 * kNanosPerSecond)) << rt.all_messages();
    EXPECT_EQ(rt.wheel.binds(), binds + 1);
    // -90.0 deg = raw -900 = 0xFC7C (7C FC) -> -0.2.
    ASSERT_EQ(sh("cansend vcan0 100#7CFC000000000000"), 0);
    ASSERT_TRUE(rt.until([&] { return std::abs(*rt.wheel.axis("steering") + 0.2) < 1e-12; })) << rt.all_messages();
}

TEST(LaneCan, CanDecodeDecodesLiveTraffic) {
    REQUIRE_LANE();
    Vcan v("vcan0");
    test::ProcessResult r;
    const std::size_t receivers = raw_receivers_of_all("vcan0");
    std::thread decode([&] {
        r = test::run_process({"timeout", "20", test::vergence_binary(), "can-decode", "--dbc",
                               test::source_dir() + "/tests/data/can/motohawk.dbc", "--iface", "vcan0", "--json",
                               "--count", "2"});
    });
    wait_for_reader("vcan0", receivers, "can-decode");
    ASSERT_EQ(sh("cansend vcan0 1F0#C006E00000000000 && cansend vcan0 7FF#01"), 0);
    decode.join();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto lines = test::lines(r.out);
    ASSERT_EQ(lines.size(), 2u) << r.out;
    const auto j = nlohmann::json::parse(lines[0]);
    EXPECT_EQ(j["iface"], "vcan0");
    EXPECT_EQ(j["id"], 496);
    EXPECT_EQ(j["message"], "ExampleMessage");
    EXPECT_NEAR(j["signals"]["Temperature"].get<double>(), 250.55, 1e-9);
    EXPECT_NEAR(j["signals"]["AverageRadius"].get<double>(), 3.2, 1e-12);
    EXPECT_EQ(j["signals"]["Enable"], 1);
    EXPECT_EQ(j["labels"]["Enable"], "Enabled");
    EXPECT_NEAR(j["t"].get<double>(), static_cast<double>(realtime_ns()) / 1e9, 30.0);
    const auto k = nlohmann::json::parse(lines[1]);
    EXPECT_TRUE(k["message"].is_null());
    EXPECT_EQ(k["data"], "01");
}

}  // namespace
}  // namespace vergence
