// Google Benchmark micro-benchmarks of the CPU work in a frame: the rig's eyes, the scene
// traversal with bounds, the depth range for the parallax report, an Alpha evaluation.
//   cpu_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "runtime/animation/interpolators.h"
#include "runtime/scene/depth_range.h"
#include "sims/scenes/demo_scenes.h"
#include "stereo/rig.h"

using namespace vergence;

static void BM_RigEyes(benchmark::State& state) {
    auto rig = stereo::StereoRig::for_screen(stereo::centred_screen(0.6, 0.3375));
    rig.set_convergence(0.5);
    const glm::dquat q = glm::angleAxis(0.1, glm::dvec3(0, 1, 0));
    double x = 0;
    for (auto _ : state) {
        auto eyes = rig.eyes({x, 0.01, 0.65}, q);
        benchmark::DoNotOptimize(eyes);
        x += 1e-6;
    }
}
BENCHMARK(BM_RigEyes);

static void BM_HelicopterUpdateAndCollect(benchmark::State& state) {
    sims::DemoScene demo = sims::build_helicopter();
    std::vector<runtime::DrawItem> items;
    Time t = 0;
    for (auto _ : state) {
        demo.scene->update(t);
        demo.scene->collect(items);
        benchmark::DoNotOptimize(items.data());
        t += 8'333'333;
    }
    state.counters["shapes"] = static_cast<double>(items.size());
}
BENCHMARK(BM_HelicopterUpdateAndCollect);

static void BM_HelicopterDepthRange(benchmark::State& state) {
    sims::DemoScene demo = sims::build_helicopter();
    std::vector<runtime::DrawItem> items;
    demo.scene->collect(items);
    auto rig = stereo::StereoRig::for_screen(stereo::centred_screen(0.6, 0.3375));
    rig.set_clip(0.02, 200);
    const auto eyes = rig.eyes({0, 0, 0.65}, glm::dquat(1, 0, 0, 0));
    const glm::dmat4 view = eyes.centre.view * demo.platform.tracking_from_world();
    for (auto _ : state) {
        auto r = runtime::visible_depth_range(items, view, eyes.centre.frustum);
        benchmark::DoNotOptimize(r);
    }
}
BENCHMARK(BM_HelicopterDepthRange);

static void BM_AlphaValue(benchmark::State& state) {
    runtime::Alpha::Params p;
    p.mode = runtime::Alpha::kIncreasing | runtime::Alpha::kDecreasing;
    p.increasing = p.decreasing = kNanosPerSecond;
    p.increasing_ramp = p.decreasing_ramp = kNanosPerSecond / 4;
    const runtime::Alpha a(p);
    Time t = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(a.value(t));
        t += 1'000'003;
    }
}
BENCHMARK(BM_AlphaValue);

BENCHMARK_MAIN();
