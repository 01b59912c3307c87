// The multi-screen and cluster benchmark of docs/PERFORMANCE.md, all in one run:
//  1. The frame's input message (application/cluster_frame.h) with real devices' streams: a
//     head tracker, two hands (1 kHz pose streams, as the simulated trackers and the network
//     trackers deliver them) and a gamepad (the scripted controller), frame by frame through
//     the hub and the master's HubRecorder at 90 Hz: its bytes (median, p99, max), and with the
//     head alone.
//  2. The CAVE's four walls on one machine against its front wall alone (the helicopter demo,
//     each wall 640x640 per eye, side by side): the frame's wall time, median, and the cost per
//     extra screen; alternating, --rounds times.
//  3. The same four walls on 2 and 4 ranks under mpirun on this machine (each rank its node's
//     walls): each rank's broadcast and swap-barrier time per frame (median, p99) and their
//     share of the frame, and the master's frame time.
// The first --warmup frames of each run (shader compilation) are left out.
//
//   cluster_bench [--frames 120] [--rounds 3] [--warmup 10]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "application/cluster_frame.h"
#include "application/run_devices.h"
#include "application/run_options.h"
#include "base/clock.h"
#include "devices/mirror/hub_mirror.h"
#include "runtime/frame_stats.h"
#include "sims/devices/simulated_source.h"
#include "sims/devices/simulated_tracker.h"
#include "sims/devices/tracker_stream.h"
#include "tests/support/process.h"

using namespace vergence;
using nlohmann::json;

namespace {

void print_percentiles(const char* what, std::vector<double> v, const char* unit) {
    const runtime::Percentiles p = runtime::percentiles(std::move(v));
    std::printf("  %-44s median %9.3f  p99 %9.3f  max %9.3f %s\n", what, p.median, p.p99, p.max, unit);
}

// 1. The message's bytes: the hub of a run with these devices, 90 frames a second.
std::vector<double> message_bytes(bool hands_and_pad, int frames) {
    application::RunOptions o;
    o.tracker = "sim:orbit";
    const std::string ex = test::source_dir() + "/examples/interaction/";
    if (hands_and_pad) {
        o.hand = "sim:" + ex + "hand.tum";
        o.controller = "sim:" + ex + "buttons.txt";
    }
    VirtualClock clock(0);
    auto dd = application::make_run_devices(o, clock, true, 0, application::ViewerRest{});
    if (!dd) {
        std::fprintf(stderr, "cluster_bench: %s\n", dd.error().message.c_str());
        std::exit(1);
    }
    if (hands_and_pad) {
        // The second hand: the first's path mirrored, a pose stream of its own at 1 kHz.
        sims::OrbitMotion m;
        m.centre = {-0.15, -0.05, 0.3};
        m.radius_m = 0.05;
        m.period_s = 3;
        devices::DeviceDescriptor d;
        d.path = "sim:left-hand";
        d.role = "left-hand";
        d.transport = devices::TransportKind::pose;
        dd->sims->add(d, [&clock, m]() -> Result<devices::Transport> {
            devices::Transport tr;
            tr.pose = std::make_unique<sims::TrackerStream>("left-hand", sims::SimulatedTracker::orbit(m),
                                                            application::kTrackerRateHz, clock, 0);
            return tr;
        });
    }
    devices::mirror::HubRecorder recorder(*dd->hub);
    std::vector<double> bytes;
    for (int i = 0; i < frames; ++i) {
        const Time now = static_cast<Time>(1e9 * (i + 1) / 90.0);
        clock.set(now);
        dd->hub->update(now);
        application::ClusterFrame f;
        f.timing.index = i;
        f.timing.display_time = now + static_cast<Time>(1e9 / 90.0);
        f.timing.fixed_steps = i % 3 == 2 ? 2 : 1;  // 120 Hz steps in 90 Hz frames
        for (int s = 0; s < f.timing.fixed_steps; ++s) f.steps.emplace_back(i + s, now);
        f.devices = recorder.take();
        if (i >= 2) bytes.push_back(static_cast<double>(application::encode_cluster_frame(f).size()));
    }
    return bytes;
}

// A display file of the CAVE's walls (examples/displays/cave.json's corners), small enough for
// llvmpipe, on `nodes` ranks; `walls` of them.
std::string cave(const std::string& dir, int walls, int nodes) {
    const char* screens[] = {
        R"("name": "front", "lower_left": [-1.5, 0, -1.5], "lower_right": [1.5, 0, -1.5], "upper_left": [-1.5, 3, -1.5])",
        R"("name": "left", "lower_left": [-1.5, 0, 1.5], "lower_right": [-1.5, 0, -1.5], "upper_left": [-1.5, 3, 1.5])",
        R"("name": "right", "lower_left": [1.5, 0, -1.5], "lower_right": [1.5, 0, 1.5], "upper_left": [1.5, 3, -1.5])",
        R"("name": "floor", "lower_left": [-1.5, 0, 1.5], "lower_right": [1.5, 0, 1.5], "upper_left": [-1.5, 0, -1.5])"};
    std::string s;
    for (int i = 0; i < walls; ++i)
        s += std::string(i ? ", {" : "{") + screens[i] + R"(, "size": [640, 640], "mode": "side-by-side", "node": )" +
             std::to_string(i * nodes / walls) + "}";
    const std::string path = dir + "/cave-" + std::to_string(walls) + "-" + std::to_string(nodes) + ".json";
    std::ofstream(path) << R"({"screens": [)" << s << R"(], "head": [0.3, 1.6, 0.2]})";
    return path;
}

std::vector<std::string> demo(const std::string& display, const std::string& out, int frames) {
    return {"demo",     "helicopter",           "--display",   display,      "--tracker", "sim:orbit",
            "--frames", std::to_string(frames), "--no-frames", "--headless", "--out",     out};
}

json stats(const std::string& path) {
    std::ifstream in(path);
    return json::parse(in);
}

}  // namespace

int main(int argc, char** argv) {
    int frames = 120, rounds = 3, warmup = 10;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--frames") frames = std::atoi(v.c_str());
        else if (k == "--rounds") rounds = std::atoi(v.c_str());
        else if (k == "--warmup") warmup = std::atoi(v.c_str());
        else {
            std::fprintf(stderr, "usage: cluster_bench [--frames N] [--rounds R] [--warmup W]\n");
            return 2;
        }
    }
    if (frames <= warmup) {
        std::fprintf(stderr, "cluster_bench: --frames must be more than --warmup\n");
        return 2;
    }
    const std::string dir = test::scratch_dir("cluster_bench");

    std::printf("The frame's input message (ClusterFrame), %d frames at 90 Hz:\n", frames);
    print_percentiles("head (1 kHz)", message_bytes(false, frames), "bytes");
    print_percentiles("head, two hands (1 kHz each) and a gamepad", message_bytes(true, frames), "bytes");

    // 2 and 3, alternating so that every configuration sees the same machine.
    std::vector<double> one_screen, four_walls;
    std::map<int, std::map<int, std::vector<double>>> broadcast, barrier, share;  // ranks -> rank -> values
    std::map<int, std::vector<double>> master_frame;  // ranks -> the master's frame (with its broadcast)
    const char* rank_screen[] = {"front", "left", "right", "floor"};
    for (int round = 0; round < rounds; ++round) {
        for (int walls : {1, 4}) {
            const std::string out = dir + "/one-" + std::to_string(walls);
            std::vector<std::string> argv_ = {test::vergence_binary()};
            for (const std::string& a : demo(cave(dir, walls, 1), out, frames)) argv_.push_back(a);
            const auto r = test::run_process(argv_);
            if (r.exit_code != 0) {
                std::fprintf(stderr, "cluster_bench: %s\n", r.err.c_str());
                return 1;
            }
            const json s = stats(out + "/front/stats.json");
            for (std::size_t i = warmup; i < s["per_frame"].size(); ++i)
                (walls == 1 ? one_screen : four_walls).push_back(s["per_frame"][i]["frame_ms"].get<double>());
        }
        for (int ranks : {2, 4}) {
            const std::string out = dir + "/ranks-" + std::to_string(ranks);
            std::vector<std::string> argv_ = {VERGENCE_MPIRUN, "--oversubscribe", "-n", std::to_string(ranks),
                                              test::vergence_binary()};
            for (const std::string& a : demo(cave(dir, 4, ranks), out, frames)) argv_.push_back(a);
            argv_.push_back("--cluster");
            const auto r = test::run_process(argv_, test::mpirun_env());
            if (r.exit_code != 0) {
                std::fprintf(stderr, "cluster_bench: %s\n", r.err.c_str());
                return 1;
            }
            for (int rank = 0; rank < ranks; ++rank) {
                // A rank's first screen: walls i * ranks / 4 == rank.
                const json s = stats(out + "/" + rank_screen[rank * 4 / ranks] + "/stats.json");
                const json& c = s["cluster"]["per_frame"];
                const json& f = s["per_frame"];
                for (std::size_t i = warmup; i < c.size() && i < f.size(); ++i) {
                    const double b = c[i]["broadcast_ms"].get<double>(), w = c[i]["barrier_ms"].get<double>();
                    broadcast[ranks][rank].push_back(b);
                    barrier[ranks][rank].push_back(w);
                    share[ranks][rank].push_back(100.0 * (b + w) / (f[i]["frame_ms"].get<double>() + b));
                    if (rank == 0) master_frame[ranks].push_back(f[i]["frame_ms"].get<double>() + b);
                }
            }
        }
    }
    std::printf("\nThe CAVE on one machine (helicopter, 640x640 per eye side by side, %d rounds of %d frames):\n",
                rounds, frames);
    const double one = runtime::percentiles(one_screen).median, four = runtime::percentiles(four_walls).median;
    print_percentiles("front wall alone: frame", one_screen, "ms");
    print_percentiles("four walls: frame", four_walls, "ms");
    std::printf("  four walls / one: %.2f; each extra screen %.3f ms (%.2f of the first)\n", four / one,
                (four - one) / 3, (four - one) / 3 / one);
    for (int ranks : {2, 4}) {
        std::printf("\nThe four walls on %d ranks (mpirun --oversubscribe on this machine):\n", ranks);
        print_percentiles("rank 0 frame (with its broadcast)", master_frame[ranks], "ms");
        for (int rank = 0; rank < ranks; ++rank) {
            char what[64];
            std::snprintf(what, sizeof what, "rank %d broadcast", rank);
            print_percentiles(what, broadcast[ranks][rank], "ms");
            std::snprintf(what, sizeof what, "rank %d swap barrier", rank);
            print_percentiles(what, barrier[ranks][rank], "ms");
            std::snprintf(what, sizeof what, "rank %d (broadcast + barrier) / frame", rank);
            print_percentiles(what, share[ranks][rank], "%");
        }
    }
    return 0;
}
