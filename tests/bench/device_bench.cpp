// The device-layer benchmarks of docs/PERFORMANCE.md:
//   ring       SPSC ring throughput, one producer and one consumer thread (samples/s)
//   staleness  with a simulated 1 kHz tracker on its own reader thread and the frame loop at
//              90 Hz on the real clock, the age of the newest sample each frame latched
//   replay     a 60 s recorded session replayed --max-speed headless: session time / wall
//              time and ms a frame, every frame at 320x180 and at 32x18, --render-every 4
//              and 10 at 320x180, --render-every 4 at 32x18, and --no-render
//   device_bench [ring|staleness|replay]...   (all three by default)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "devices/hub.h"
#include "devices/pose_driver.h"
#include "runtime/frame_loop.h"
#include "runtime/frame_stats.h"
#include "sims/devices/simulated_source.h"
#include "sims/devices/tracker_stream.h"
#include "tests/support/process.h"

using namespace vergence;

namespace {

template <class T>
double ring_rate(std::size_t n) {
    devices::SpscRing<T> ring(1024);
    SteadyClock clock;
    const Time t0 = clock.now();
    std::thread producer([&] {
        T v{};
        for (std::size_t i = 0; i < n; ++i)
            while (!ring.push(v)) std::this_thread::yield();
    });
    T out{};
    for (std::size_t got = 0; got < n;)
        if (ring.pop(out)) ++got;
    producer.join();
    return static_cast<double>(n) / to_seconds(clock.now() - t0);
}

void ring() {
    std::vector<double> small, samples;
    for (int run = 0; run < 5; ++run) {
        small.push_back(ring_rate<std::uint64_t>(20'000'000));
        samples.push_back(ring_rate<devices::Sample>(5'000'000));
    }
    std::printf("ring: 8-byte items %.1f M/s, devices::Sample (%zu bytes) %.1f M/s (median of 5 runs)\n",
                runtime::percentiles(small).median / 1e6, sizeof(devices::Sample),
                runtime::percentiles(samples).median / 1e6);
}

// A frame loop client that only drains the hub and looks at the head's newest sample.
struct StalenessClient final : runtime::FrameClient {
    devices::DeviceHub& hub;
    devices::DeviceProxy& head;
    Clock& clock;
    std::vector<double> ages_ms;
    StalenessClient(devices::DeviceHub& h, devices::DeviceProxy& p, Clock& c) : hub(h), head(p), clock(c) {}
    void begin_frame(const runtime::FrameTiming&) override {
        const Time now = clock.now();
        hub.update(now);
        if (const devices::PoseHistory* poses = head.poses(); poses && !poses->empty())
            ages_ms.push_back(to_millis(now - poses->newest()));
    }
    void fixed_update(std::int64_t, Time, double) override {}
    void frame(const runtime::FrameTiming&) override {}
};

void staleness() {
    SteadyClock clock;
    devices::DeviceHub hub(clock, devices::DeviceHub::Mode::threaded);
    hub.add_driver(std::make_unique<devices::PoseStreamDriver>());
    auto src = std::make_unique<sims::SimulatedSource>();
    devices::DeviceDescriptor d;
    d.path = "sim:tracker";
    d.role = "head";
    d.transport = devices::TransportKind::pose;
    const Time epoch = clock.now();
    src->add(d, [&clock, epoch]() -> Result<devices::Transport> {
        devices::Transport t;
        t.pose = std::make_unique<sims::TrackerStream>("head", sims::SimulatedTracker::still({0, 0, 0.65}), 1000.0,
                                                       clock, epoch);
        return t;
    });
    hub.add_source(std::move(src));
    devices::DeviceProxy& head = hub.proxy({"", "", "head"});
    StalenessClient client(hub, head, clock);
    runtime::FrameLoopConfig cfg;
    cfg.frame_count = 900;  // 10 s at 90 Hz
    runtime::FrameLoop loop(clock, cfg);
    loop.run(client);
    client.ages_ms.erase(client.ages_ms.begin(),
                         client.ages_ms.begin() + std::min<std::size_t>(10, client.ages_ms.size()));
    const auto p = runtime::percentiles(client.ages_ms);
    std::printf(
        "staleness: newest head sample at latch, 1 kHz tracker thread, 90 Hz loop, %zu frames: median %.3f ms, "
        "p99 %.3f ms, max %.3f ms; overflows %llu\n",
        client.ages_ms.size(), p.median, p.p99, p.max, static_cast<unsigned long long>(hub.overflows()));
}

double wall_of(const std::vector<std::string>& args) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = test::run_process(args);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.exit_code != 0) std::fprintf(stderr, "%s\n", r.err.c_str());
    return wall;
}

// A stats.json summary's mean of one metric (ms).
double summary_mean(const std::string& stats, const char* metric) {
    std::ifstream in(stats);
    return nlohmann::json::parse(in)["summary"][metric]["mean"].get<double>();
}

void replay() {
    const std::string dir = test::scratch_dir("replay_bench");
    const std::string script = dir + "/pad.txt";
    {
        // The viewer flies back and forth and from side to side, staying over the scene, and
        // presses a button now and then: a minute of someone looking around.
        std::ofstream out(script);
        for (int k = 0; k < 30; ++k) {
            out << 2 * k << " axis y " << (k % 2 ? 0.3 : -0.3) << "\n";
            out << 2 * k + 1 << " axis x " << (k % 4 < 2 ? 0.25 : -0.25) << "\n";
            if (k % 10 == 5) out << 2 * k + 1 << " press 2\n" << 2 * k + 1.2 << " release 2\n";
        }
    }
    const std::string v = test::vergence_binary();
    wall_of({v, "record", "--out", dir + "/session", "--duration", "60", "--", "demo", "helicopter", "--controller",
             "sim:" + script, "--size", "320x180", "--no-frames", "--out", dir + "/rec"});
    // The ways a replay test can pay for its pixels, each --max-speed headless anaglyph, the
    // process's start (GL context, scene, shaders) included.
    struct Mode {
        const char* name;
        std::vector<std::string> flags;
        std::vector<double> walls;
    };
    std::vector<Mode> modes = {
        {"every frame, 320x180", {"--headless", "--size", "320x180"}, {}},
        {"every frame, 32x18", {"--headless", "--size", "32x18"}, {}},
        {"--render-every 4, 320x180", {"--headless", "--size", "320x180", "--render-every", "4"}, {}},
        {"--render-every 10, 320x180", {"--headless", "--size", "320x180", "--render-every", "10"}, {}},
        {"--render-every 4, 32x18", {"--headless", "--size", "32x18", "--render-every", "4"}, {}},
        {"--no-render", {"--no-render"}, {}}};
    for (int run = 0; run < 3; ++run)
        for (std::size_t m = 0; m < modes.size(); ++m) {
            std::vector<std::string> args = {
                v, "replay", dir + "/session", "--max-speed", "--no-frames", "--out", dir + "/m" + std::to_string(m)};
            args.insert(args.end(), modes[m].flags.begin(), modes[m].flags.end());
            modes[m].walls.push_back(wall_of(args));
        }
    std::ifstream in(dir + "/m0/stats.json");
    const double frames = nlohmann::json::parse(in)["frames"].get<double>();
    std::printf(
        "replay: 60 s session (1 kHz head, gamepad, %.0f frames at 90 Hz), --max-speed headless anaglyph, "
        "median of 3 runs:\n",
        frames);
    for (const Mode& m : modes) {
        const double wall = runtime::percentiles(m.walls).median;
        std::printf("  %-28s %6.1fx real time  %6.3f ms a frame\n", m.name, 60.0 / wall, wall * 1000 / frames);
    }
    // Where a frame's time goes, from each mode's last stats.json (means over every frame, ms).
    std::printf("  means a frame (ms):            update  render CPU  GPU (glFinish)  read-back+hash   frame\n");
    for (std::size_t m = 0; m < modes.size(); ++m) {
        const std::string stats = dir + "/m" + std::to_string(m) + "/stats.json";
        std::printf("  %-28s %8.3f %11.3f %15.3f %15.3f %7.3f\n", modes[m].name, summary_mean(stats, "update_ms"),
                    summary_mean(stats, "render_cpu_ms"), summary_mean(stats, "gpu_ms"),
                    summary_mean(stats, "output_ms"), summary_mean(stats, "frame_ms"));
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> which(argv + 1, argv + argc);
    if (which.empty()) which = {"ring", "staleness", "replay"};
    for (const auto& w : which) {
        if (w == "ring") ring();
        else if (w == "staleness") staleness();
        else if (w == "replay") replay();
        else {
            std::fprintf(stderr, "usage: device_bench [ring|staleness|replay]...\n");
            return 2;
        }
    }
    return 0;
}
