// The OpenXR benchmark of docs/PERFORMANCE.md: the helicopter demo through the suite's test
// runtime (its default headset: 1280x1440 per eye, a 90 Hz period it does not wait for),
// recorded, and the headless replay of that recording (the same views at the same size, both
// eyes composed side by side and read back), alternating in one run so both see the same
// machine and draw the same pixels. Reports the median and p99 of the CPU time (update, culling, draw
// submission and, for the headset, the OpenXR calls between xrWaitFrame and xrEndFrame:
// main-thread CPU time), the GPU time (waiting for llvmpipe until glFinish returns), the
// headless read-back, and the headset's time from xrWaitFrame returning to xrEndFrame
// returning; and the headset/headless ratios of the medians. The first frames of each run
// (shader compilation) are left out.
//
//   xr_bench [--frames 200] [--rounds 3] [--warmup 10]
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
    std::vector<double> cpu, gpu, total, output, wait_to_end;
};

void add_run(const nlohmann::json& s, int warmup, Series& out) {
    const auto& frames = s["per_frame"];
    for (std::size_t i = static_cast<std::size_t>(warmup); i < frames.size(); ++i) {
        const auto& f = frames[i];
        const double cpu = f["update_ms"].get<double>() + f["render_cpu_ms"].get<double>();
        out.cpu.push_back(cpu);
        out.gpu.push_back(f["gpu_ms"].get<double>());
        out.total.push_back(cpu + f["gpu_ms"].get<double>());
        out.output.push_back(f["output_ms"].get<double>());
    }
    if (!s.contains("xr")) return;
    const auto& xr = s["xr"]["frames"];
    for (std::size_t i = static_cast<std::size_t>(warmup); i < xr.size(); ++i)
        if (xr[i].contains("wait_to_end_ms")) out.wait_to_end.push_back(xr[i]["wait_to_end_ms"].get<double>());
}

}  // namespace

int main(int argc, char** argv) {
    int frames = 200, rounds = 3, warmup = 10;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--frames") frames = std::atoi(v.c_str());
        else if (k == "--rounds") rounds = std::atoi(v.c_str());
        else if (k == "--warmup") warmup = std::atoi(v.c_str());
        else {
            std::fprintf(stderr, "usage: xr_bench [--frames N] [--rounds R] [--warmup W]\n");
            return 2;
        }
    }
    if (frames <= warmup || rounds < 1) {
        std::fprintf(stderr, "xr_bench: --frames must exceed --warmup, --rounds at least 1\n");
        return 2;
    }
    const std::map<std::string, std::string> xr_env = {{"XR_RUNTIME_JSON", VERGENCE_XR_TEST_RUNTIME_JSON}};
    std::map<std::string, Series> series;
    std::map<std::string, std::string> context;
    const std::vector<std::string> paths = {"xr", "headless"};  // the headset, its headless replay
    for (int r = 0; r < rounds; ++r) {
        const std::string session = test::scratch_dir("xr_bench_session") + "/session";  // recorded, replayed
        for (const std::string& path : paths) {
            const std::string dir = test::scratch_dir("xr_bench_" + path);
            std::vector<std::string> command = {test::vergence_binary()};
            if (path == "xr")
                for (const std::string& a :
                     {std::string("record"), std::string("--out"), session, std::string("--"), std::string("demo"),
                      std::string("helicopter"), std::string("--xr"), std::string("--frames"), std::to_string(frames),
                      std::string("--out"), dir})
                    command.push_back(a);
            else
                for (const std::string& a : {std::string("replay"), session, std::string("--max-speed"),
                                             std::string("--no-frames"), std::string("--out"), dir})
                    command.push_back(a);
            const auto p = test::run_process(command, path == "xr" ? xr_env : std::map<std::string, std::string>{});
            if (p.exit_code != 0) {
                std::fprintf(stderr, "vergence (%s) failed: %s\n", path.c_str(), p.err.c_str());
                return 1;
            }
            std::ifstream in(dir + "/stats.json");
            const auto s = nlohmann::json::parse(in);
            context[path] = s["context"].get<std::string>();
            add_run(s, warmup, series[path]);
        }
    }
    std::printf("helicopter, 1280x1440 per eye, %d rounds x %d frames per path (first %d of each run left out)\n",
                rounds, frames, warmup);
    for (const std::string& path : paths) std::printf("%s: %s\n", path.c_str(), context[path].c_str());
    std::printf(
        "\n| path | CPU median | CPU p99 | GPU median | GPU p99 | CPU+GPU median | read-back median | "
        "xrWaitFrame to xrEndFrame median | p99 |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    std::map<std::string, runtime::Percentiles> cpu, total;
    for (const std::string& path : paths) {
        const Series& s = series[path];
        cpu[path] = runtime::percentiles(s.cpu);
        total[path] = runtime::percentiles(s.total);
        const auto gpu = runtime::percentiles(s.gpu);
        std::printf("| %s | %.3f ms | %.3f ms | %.2f ms | %.2f ms | %.2f ms | %.2f ms |", path.c_str(),
                    cpu[path].median, cpu[path].p99, gpu.median, gpu.p99, total[path].median,
                    runtime::percentiles(s.output).median);
        if (s.wait_to_end.empty()) {
            std::printf(" | |\n");
        } else {
            const auto w = runtime::percentiles(s.wait_to_end);
            std::printf(" %.2f ms | %.2f ms |\n", w.median, w.p99);
        }
    }
    std::printf("\nheadset/headless, median CPU: %.3f\n", cpu["xr"].median / cpu["headless"].median);
    std::printf("headset/headless, median CPU+GPU: %.3f\n", total["xr"].median / total["headless"].median);
    return 0;
}
