// Particle update throughput and the sparkler's frame time (docs/PERFORMANCE.md).
//   particle_bench [--frames N]
// 1. The update alone (ParticleSystem::advance: the exact step under gravity and drag) on
//    100,000 and 1,000,000 particles, against a plain loop over an array of structs (p += v dt;
//    v += g dt), in the same run: particle updates per second, median of 7.
// 2. A whole step at steady state (the update, deaths, births) with 100,000 alive.
// 3. `vergence demo sparkler --particles N` headless in anaglyph stereo at 960x540 for 10,000
//    and 100,000 particles, the sparks as instanced sprites and as CPU-built quads
//    (--particle-quads): frame time, update (the fixed steps), the CPU and GPU shares of the
//    render (docs/FORMATS.md) and the bytes uploaded, medians and p99 over the frames after the
//    first 30.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "base/clock.h"
#include "runtime/effects/particles.h"
#include "runtime/frame_stats.h"
#include "sims/scenes/demo_scenes.h"
#include "tests/support/process.h"

using namespace vergence;

namespace {

struct Plain {
    glm::vec3 p, v;
};

double median_rate(std::size_t n, int repeats, auto&& body) {
    SteadyClock clock;
    std::vector<double> rates;
    body();  // warm up
    for (int run = 0; run < 7; ++run) {
        const Time t0 = clock.now();
        for (int r = 0; r < repeats; ++r) body();
        rates.push_back(static_cast<double>(n) * repeats / to_seconds(clock.now() - t0));
    }
    return runtime::percentiles(rates).median;
}

void update_throughput(std::size_t n) {
    runtime::EmitterParams e = sims::sparkler_emitter(n);
    e.max_particles = n;
    e.lifetime = 1e9;  // nobody dies while timed
    e.lifetime_variance = 0;
    e.rate = static_cast<double>(n) * 1000;  // all born in the first step
    e.rate_variance = 0;
    runtime::ParticleSystem s(e, 1);
    s.step(0.001);
    const int repeats = static_cast<int>(20'000'000 / n);
    const double ours = median_rate(s.count(), repeats, [&] { s.advance(1.0 / 120); });
    std::vector<Plain> plain(n);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    for (auto& q : plain) q = {{0, 0, 0}, {u(rng), u(rng), u(rng)}};
    const glm::vec3 g(0, -4, 0);
    const float dt = 1.0f / 120;
    const double base = median_rate(n, repeats, [&] {
        for (Plain& q : plain) {
            q.p += q.v * dt;
            q.v += g * dt;
        }
    });
    std::printf(
        "update, %zu particles: %.0f M/s (exact gravity + drag step, SoA); plain loop (AoS Euler) %.0f M/s; "
        "ratio %.2f  [%g %g]\n",
        s.count(), ours / 1e6, base / 1e6, ours / base, static_cast<double>(s.particles().y[7]),
        static_cast<double>(plain[7].p.y));
}

void steady_step(std::size_t n) {
    runtime::ParticleSystem s(sims::sparkler_emitter(n), 1);
    for (int i = 0; i < 240; ++i) s.step(1.0 / 120);  // two seconds: births and deaths balance
    const double rate = median_rate(s.count(), 200, [&] { s.step(1.0 / 120); });
    std::printf("whole step (update, deaths, births) at steady state, about %zu alive: %.0f M particles/s\n", s.count(),
                rate / 1e6);
}

// One sparkler run: its sparks as instanced sprites, or (`quads`) as quads built on the CPU.
void sparkler_frames(std::size_t n, int frames, bool quads) {
    const std::string dir = test::scratch_dir("particle_bench_" + std::to_string(n));
    std::vector<std::string> cmd = {test::vergence_binary(),
                                    "demo",
                                    "sparkler",
                                    "--particles",
                                    std::to_string(n),
                                    "--headless",
                                    "--size",
                                    "960x540",
                                    "--frames",
                                    std::to_string(frames),
                                    "--no-frames",
                                    "--out",
                                    dir};
    if (quads) cmd.push_back("--particle-quads");
    const auto p = test::run_process(cmd);
    if (p.exit_code != 0) {
        std::fprintf(stderr, "vergence failed: %s\n", p.err.c_str());
        std::exit(1);
    }
    std::ifstream in(dir + "/stats.json");
    const auto j = nlohmann::json::parse(in);
    std::vector<double> frame, update, cpu, gpu, upload;
    for (std::size_t i = 30; i < j["per_frame"].size(); ++i) {
        const auto& f = j["per_frame"][i];
        frame.push_back(f["frame_ms"].get<double>());
        update.push_back(f["update_ms"].get<double>());
        cpu.push_back(f["render_cpu_ms"].get<double>());
        gpu.push_back(f["gpu_ms"].get<double>());
        upload.push_back(f["upload_bytes"].get<double>());
    }
    const auto fr = runtime::percentiles(frame);
    // Sparks in the last frame: its triangles beside the stick's (the first frame's), 2 a spark and 2 eyes.
    const long stick = j["per_frame"][0]["triangles"].get<long>();
    std::printf("| %zu | %s | %.2f ms | %.2f ms | %.2f ms | %.2f ms | %.2f ms | %.2f MB | %ld |\n", n,
                quads ? "quads (CPU)" : "instanced sprites", fr.median, fr.p99, runtime::percentiles(update).median,
                runtime::percentiles(cpu).median, runtime::percentiles(gpu).median,
                runtime::percentiles(upload).median / 1e6,
                (j["per_frame"].back()["triangles"].get<long>() - stick) / 4);
}

}  // namespace

int main(int argc, char** argv) {
    int frames = 150;
    for (int i = 1; i + 1 < argc; i += 2)
        if (std::string(argv[i]) == "--frames") frames = std::atoi(argv[i + 1]);
    for (std::size_t n : {100'000u, 1'000'000u}) update_throughput(n);
    steady_step(100'000);
    std::printf("\nsparkler, 960x540 per eye, anaglyph, %d frames (first 30 left out)\n\n", frames);
    std::printf(
        "| particles | drawn as | frame median | frame p99 | update median | render CPU median | GPU median | upload "
        "median | sparks in the last frame |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    // Instanced sprites against the quads of before, alternating.
    for (std::size_t n : {10'000u, 100'000u})
        for (const bool quads : {false, true}) sparkler_frames(n, frames, quads);
    return 0;
}
