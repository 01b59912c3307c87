// What a frame waits for (docs/PERFORMANCE.md): the time from the head pose's latch to the
// frame's predicted display time (stats.json's latch_to_display_ms), with the simulated 1 kHz
// tracker (sim:orbit) on the steady clock, where the loop sleeps to each display slot as a
// display with vsync would make it wait (headless; and in a window with --vsync under
// xvfb-run, which has no vertical blank of its own, when it is installed): the latch at the
// frame's start against --late-latch (the devices read again and the head latched just before
// the draw), alternating in one run, at 1280x720 and 320x180 per eye, 90 Hz.
//
//   latch_bench [--frames 300] [--rounds 3] [--warmup 10]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/frame_stats.h"
#include "tests/support/process.h"

using namespace vergence;

int main(int argc, char** argv) {
    int frames = 300, rounds = 3, warmup = 10;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--frames") frames = std::atoi(v.c_str());
        else if (k == "--rounds") rounds = std::atoi(v.c_str());
        else if (k == "--warmup") warmup = std::atoi(v.c_str());
        else {
            std::fprintf(stderr, "usage: latch_bench [--frames N] [--rounds R] [--warmup W]\n");
            return 2;
        }
    }
    const bool xvfb = test::run_process({"sh", "-c", "command -v xvfb-run"}).exit_code == 0;
    std::map<std::string, std::vector<double>> latch, frame;
    const std::string sizes[] = {"1280x720", "320x180"};
    for (int r = 0; r < rounds; ++r)
        for (const std::string& size : sizes)
            for (const std::string where : {"headless", "window"})
                for (const bool late : {false, true}) {
                    if (where == "window" && !xvfb) continue;
                    const std::string key = size + " " + where + (late ? " late latch" : " latch at the start");
                    const std::string dir = test::scratch_dir("latch_bench");
                    std::string cmd =
                        "\"$VERGENCE\" demo helicopter --tracker sim:orbit --clock steady --rate 90 "
                        "--size " +
                        size + " --frames " + std::to_string(frames) + " --no-frames --out " + dir +
                        (late ? " --late-latch" : "") + (where == "window" ? " --window --vsync" : " --headless");
                    if (where == "window") cmd = "xvfb-run -a -s '-screen 0 2600x800x24' sh -c '" + cmd + "'";
                    const auto p = test::run_process({"sh", "-c", cmd}, {{"VERGENCE", test::vergence_binary()}});
                    if (p.exit_code != 0) {
                        std::fprintf(stderr, "latch_bench: %s\n", p.err.c_str());
                        return 1;
                    }
                    std::ifstream in(dir + "/stats.json");
                    const auto s = nlohmann::json::parse(in);
                    const auto& f = s["per_frame"];
                    for (std::size_t i = static_cast<std::size_t>(warmup); i < f.size(); ++i) {
                        latch[key].push_back(f[i]["latch_to_display_ms"].get<double>());
                        frame[key].push_back(f[i]["frame_ms"].get<double>());
                    }
                }
    std::printf(
        "helicopter, sim:orbit at 1 kHz, steady clock, 90 Hz (a slot every 11.111 ms), %d rounds x %d frames\n\n",
        rounds, frames);
    std::printf("| run | latch to display median | p99 | frame median |\n|---|---|---|---|\n");
    for (const auto& [key, v] : latch) {
        const auto p = runtime::percentiles(v), fp = runtime::percentiles(frame[key]);
        std::printf("| %s | %.3f ms | %.3f ms | %.2f ms |\n", key.c_str(), p.median, p.p99, fp.median);
    }
    std::printf("\n");
    for (const std::string& size : sizes)
        for (const std::string where : {"headless", "window"}) {
            const std::string early = size + " " + where + " latch at the start",
                              late = size + " " + where + " late latch";
            if (!latch.count(early)) continue;
            std::printf("%s %s: the late latch takes %.3f ms off the median\n", size.c_str(), where.c_str(),
                        runtime::percentiles(latch[early]).median - runtime::percentiles(latch[late]).median);
        }
    return 0;
}
