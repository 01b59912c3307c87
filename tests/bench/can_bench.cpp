// The CAN benchmarks of docs/PERFORMANCE.md:
//   decode   an 8-signal message mixing Intel and Motorola byte orders (signed and unsigned,
//            crossing bytes) decoded through its CompiledMessage on one core: frames per
//            second, median of 5 runs of 20 M frames; and the same through decode_frame (id
//            lookup, a DecodedMessage per frame with labels) for comparison
//   lane     inside the virtual hardware lane (sims/vm/vergence-vm): cangen's load on vcan0
//            read by SocketCanTransport, frames per second with none lost (against the
//            sequence in cangen's incrementing data); then the example wheel
//            (examples/can/wheel.json) on the hub, `cansend` sending a steering frame every
//            10 ms: latency from the frame's kernel receive time to the channel update the
//            runtime drains, median and p99
//   can_bench [decode|lane] [seconds]      (decode by default; the lane load runs `seconds`, 10)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.h"
#include "devices/can/can_device.h"
#include "devices/can/dbc.h"
#include "devices/can/dbc_codec.h"
#include "devices/can/socketcan.h"
#include "devices/hub.h"
#include "runtime/frame_stats.h"
#include "tests/support/process.h"

using namespace vergence;
using namespace vergence::devices;

namespace {

// Eight signals over 8 bytes, both byte orders, some crossing bytes, some signed.
constexpr const char* kBenchDbc = R"(VERSION ""
BO_ 256 Mixed8: 8 ECU
 SG_ I16 : 0|16@1- (0.1,0) [0|0] "" X
 SG_ I4 : 16|4@1+ (1,0) [0|0] "" X
 SG_ I12 : 20|12@1+ (0.5,-100) [0|0] "" X
 SG_ M10 : 39|10@0+ (0.1,0) [0|0] "" X
 SG_ M6 : 45|6@0- (1,0) [0|0] "" X
 SG_ M8 : 55|8@0+ (1,0) [0|0] "" X
 SG_ I3 : 56|3@1+ (1,0) [0|0] "" X
 SG_ M5 : 63|5@0+ (2,1) [0|0] "" X
)";

void decode() {
    auto db = can::parse_dbc(kBenchDbc, "bench.dbc");
    if (!db) {
        std::fprintf(stderr, "%s\n", db.error().message.c_str());
        std::exit(1);
    }
    const can::Message& m = db->messages.at(0);
    std::mt19937 rng(1);
    std::vector<CanFrame> frames(1024);
    for (CanFrame& f : frames) {
        f.id = m.id;
        f.len = 8;
        for (std::size_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
    }
    const can::CompiledMessage c(m);
    std::vector<double> out(c.size());
    SteadyClock clock;
    constexpr int kFrames = 20'000'000;
    std::vector<double> rates, slow_rates;
    double sink = 0;
    for (int run = 0; run < 5; ++run) {
        const Time t0 = clock.now();
        for (int i = 0; i < kFrames; ++i) {
            c.decode(frames[static_cast<std::size_t>(i) & 1023].bytes(), out);
            sink += out[7];
        }
        rates.push_back(kFrames / to_seconds(clock.now() - t0));
        const Time t1 = clock.now();
        constexpr int kSlow = 2'000'000;
        for (int i = 0; i < kSlow; ++i) {
            const auto d = can::decode_frame(*db, frames[static_cast<std::size_t>(i) & 1023]);
            sink += d->signals[7].value;
        }
        slow_rates.push_back(kSlow / to_seconds(clock.now() - t1));
    }
    const auto p = runtime::percentiles(rates), q = runtime::percentiles(slow_rates);
    std::printf(
        "decode: %zu signals, CompiledMessage %.1f M frames/s (median of 5 x 20 M); decode_frame %.2f M frames/s "
        "(median of 5 x 2 M)  [%g]\n",
        c.size(), p.median / 1e6, q.median / 1e6, sink > 0 ? 0.0 : 1.0);
}

int sh(const std::string& c) { return std::system(c.c_str()); }

void lane(double seconds) {
    sh("ip link del dev vcan0 2>/dev/null; ip link add dev vcan0 type vcan && ip link set vcan0 mtu 72 && ip link set "
       "up vcan0");
    SteadyClock clock;
    {
        can::SocketCanOptions o;
        o.receive_buffer_bytes = 8 << 20;
        auto t = can::SocketCanTransport::open("vcan0", clock, o);
        if (!t) {
            std::fprintf(stderr, "%s\n", t.error().message.c_str());
            std::exit(1);
        }
        std::vector<CanFrame> got;
        got.reserve(1 << 20);
        std::thread reader([&] {
            int idle = 0;
            while (idle < 20 || got.empty()) {
                auto f = (*t)->read(100 * kNanosPerMilli);
                if (!f) return;
                if (*f) {
                    got.push_back(**f);
                    idle = 0;
                } else {
                    ++idle;
                }
            }
        });
        char cmd[160];
        std::snprintf(cmd, sizeof cmd, "timeout -s INT %.0f cangen vcan0 -g 1 -c 32 -I i -L 8 -D i -p 100", seconds);
        sh(cmd);
        reader.join();
        std::size_t lost = 0;
        for (std::size_t i = 1; i < got.size(); ++i)
            lost += static_cast<std::uint8_t>(got[i].data[0] - got[i - 1].data[0] - 1);
        const double span =
            got.size() > 1 ? static_cast<double>(got.back().kernel_ns - got.front().kernel_ns) / 1e9 : 0;
        std::printf(
            "lane read: %zu frames in %.2f s, %.0f frames/s, %zu lost (sequence gaps), %llu dropped by the socket\n",
            got.size(), span, span > 0 ? static_cast<double>(got.size() - 1) / span : 0.0, lost,
            static_cast<unsigned long long>((*t)->counters().kernel_drops));
    }
    // Latency: the example wheel on the hub, a steering frame every 10 ms from cansend.
    auto config = can::load_can_device(test::source_dir() + "/examples/can/wheel.json");
    if (!config) {
        std::fprintf(stderr, "%s\n", config.error().message.c_str());
        std::exit(1);
    }
    const DeviceDescriptor d = config->descriptor();
    DeviceHub hub(clock, DeviceHub::Mode::threaded);
    hub.add_driver(std::make_unique<can::CanDriver>(std::move(*config), clock));
    hub.add_source(std::make_unique<can::SocketCanSource>(std::vector{d}, clock));
    std::vector<double> latency_us;
    hub.set_sample_listener([&](DeviceHandle, const Sample& s) {
        if (s.kind == ChannelKind::axis && s.channel == 0)
            latency_us.push_back(to_seconds(clock.now() - s.arrival) * 1e6);
    });
    DeviceProxy& wheel = hub.proxy({"", "", "controller"});
    while (!wheel.connected()) {
        hub.update(clock.now());
        clock.sleep_until(clock.now() + kNanosPerMilli);
    }
    constexpr int kSends = 500;
    std::thread sender([] {
        for (int i = 0; i < kSends; ++i) {
            char cmd[96];
            // A new steering angle each time (raw i, little-endian), so each frame updates the channel.
            std::snprintf(cmd, sizeof cmd, "cansend vcan0 100#%02X%02X000000000000", i & 0xFF, (i >> 8) & 0xFF);
            sh(cmd);
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    });
    const Time end = clock.now() + 60 * kNanosPerSecond;
    while (latency_us.size() < kSends && clock.now() < end)
        hub.update(clock.now());  // the frame loop, as fast as it goes
    sender.join();
    const auto p = runtime::percentiles(latency_us);
    std::printf(
        "lane latency: %zu steering frames from cansend, kernel receive to channel update: median %.0f us, p99 %.0f "
        "us\n",
        latency_us.size(), p.median, p.p99);
    sh("ip link del dev vcan0");
}

}  // namespace

int main(int argc, char** argv) {
    const std::string what = argc > 1 ? argv[1] : "decode";
    const double seconds = argc > 2 ? std::atof(argv[2]) : 10.0;
    if (what == "decode") decode();
    else if (what == "lane") lane(seconds);
    else {
        std::fprintf(stderr, "usage: can_bench [decode|lane] [seconds]\n");
        return 2;
    }
    return 0;
}
