// The frame benchmark of docs/PERFORMANCE.md: the helicopter demo headless, stereo
// (anaglyph) in one pass and in two (--two-pass), and mono, alternating in one run so all see
// the same machine. Reports median
// and p99 of the CPU time (update, culling, draw submission: main-thread CPU time), the GPU
// time (waiting for llvmpipe until glFinish returns), their total, and the read-back; and
// the stereo/mono ratio of the medians. The first frames of each run (shader compilation)
// are left out.
//
//   frame_bench [--size 1280x720] [--frames 300] [--rounds 3] [--warmup 10] [--glthread on|off]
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

namespace {

struct Series {
    std::vector<double> cpu, gpu, total, output, with_output;
};

void add_run(const nlohmann::json& s, int warmup, Series& out) {
    const auto& frames = s["per_frame"];
    for (std::size_t i = static_cast<std::size_t>(warmup); i < frames.size(); ++i) {
        const auto& f = frames[i];
        const double cpu = f["update_ms"].get<double>() + f["render_cpu_ms"].get<double>();
        const double gpu = f["gpu_ms"].get<double>();
        out.cpu.push_back(cpu);
        out.gpu.push_back(gpu);
        out.total.push_back(cpu + gpu);
        out.output.push_back(f["output_ms"].get<double>());
        out.with_output.push_back(cpu + gpu + f["output_ms"].get<double>());
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::string size = "1280x720";
    int frames = 300, rounds = 3, warmup = 10;
    std::string glthread = "on";
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--size") size = v;
        else if (k == "--frames") frames = std::atoi(v.c_str());
        else if (k == "--rounds") rounds = std::atoi(v.c_str());
        else if (k == "--warmup") warmup = std::atoi(v.c_str());
        else if (k == "--glthread") glthread = v;
        else {
            std::fprintf(stderr,
                         "usage: frame_bench [--size WxH] [--frames N] [--rounds R] [--warmup W] "
                         "[--glthread on|off]\n");
            return 2;
        }
    }
    std::map<std::string, Series> series;
    std::string context;
    // Stereo drawn in one pass (the default where the GL can) and in two (--two-pass), and mono.
    const std::string kModes[] = {"anaglyph", "anaglyph-two-pass", "mono"};
    for (int r = 0; r < rounds; ++r)
        for (const std::string& mode : kModes) {
            const std::string dir = test::scratch_dir("frame_bench_" + mode);
            std::vector<std::string> cmd = {test::vergence_binary(),
                                            "demo",
                                            "helicopter",
                                            "--headless",
                                            "--stereo",
                                            mode == "mono" ? "mono" : "anaglyph",
                                            "--size",
                                            size,
                                            "--frames",
                                            std::to_string(frames),
                                            "--no-frames",
                                            "--out",
                                            dir};
            if (mode == "anaglyph-two-pass") cmd.push_back("--two-pass");
            const auto p = test::run_process(cmd, {{"mesa_glthread", glthread == "on" ? "true" : "false"}});
            if (p.exit_code != 0) {
                std::fprintf(stderr, "vergence failed: %s\n", p.err.c_str());
                return 1;
            }
            std::ifstream in(dir + "/stats.json");
            const auto s = nlohmann::json::parse(in);
            context = s["context"].get<std::string>();
            add_run(s, warmup, series[mode]);
        }
    std::printf(
        "helicopter, %s per eye, %d rounds x %d frames per mode (first %d of each run left out), "
        "Mesa GL thread %s\n",
        size.c_str(), rounds, frames, warmup, glthread.c_str());
    std::printf("%s\n\n", context.c_str());
    std::printf(
        "| mode | CPU median | CPU p99 | GPU median | GPU p99 | CPU+GPU median | CPU+GPU p99 | read-back median |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    std::map<std::string, runtime::Percentiles> total, with_output;
    for (const std::string& mode : kModes) {
        const Series& s = series[mode];
        const auto cpu = runtime::percentiles(s.cpu), gpu = runtime::percentiles(s.gpu);
        total[mode] = runtime::percentiles(s.total);
        with_output[mode] = runtime::percentiles(s.with_output);
        std::printf("| %s | %.3f ms | %.3f ms | %.2f ms | %.2f ms | %.2f ms | %.2f ms | %.2f ms |\n", mode.c_str(),
                    cpu.median, cpu.p99, gpu.median, gpu.p99, total[mode].median, total[mode].p99,
                    runtime::percentiles(s.output).median);
    }
    for (const std::string stereo : {"anaglyph", "anaglyph-two-pass"}) {
        std::printf("\n%s/mono, median CPU+GPU: %.3f\n", stereo.c_str(), total[stereo].median / total["mono"].median);
        std::printf("%s/mono, median CPU+GPU+read-back: %.3f\n", stereo.c_str(),
                    with_output[stereo].median / with_output["mono"].median);
    }
    std::printf("\none pass/two passes, median CPU+GPU: %.3f\n",
                total["anaglyph"].median / total["anaglyph-two-pass"].median);
    return 0;
}
