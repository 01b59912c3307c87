// Per-frame statistics and their summary: timings measured with a real clock, plus what the
// frame showed (its hash, the eye separation, the parallax report).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/time.h"

namespace vergence::runtime {

struct FrameRecord {
    std::int64_t index = 0;
    Time display_time = 0;  // predicted display time, timeline ns
    int fixed_steps = 0;
    std::int64_t dropped_slots = 0;
    bool late = false;
    double update_ms = 0;  // fixed updates, main-thread CPU time
    // Main-thread CPU time for latching, culling, the parallax report, draw submission and
    // composition: what the frame costs the CPU, with the GPU's work excluded.
    double render_cpu_ms = 0;
    // Wall time from the start of rendering until glFinish returned, less render_cpu_ms: the
    // time spent waiting for the GPU (with llvmpipe: its rasterizer threads).
    double gpu_ms = 0;
    double output_ms = 0;  // read-back, hashing and image writing
    double frame_ms = 0;  // the whole frame, wall clock
    double interval_ms = 0;  // since the previous frame began, wall clock (0 for the first)
    std::uint64_t hash = 0;  // of the composed frame's pixels (0: not read back)
    double eye_separation_mm = 0;
    double ipd_mm = 0;
    double convergence_m = 0;
    std::string mode;
    std::string fog;  // the scene's fog mode this frame
    double parallax_near_mm = 0, parallax_far_mm = 0;
    double parallax_near_deg = 0, parallax_far_deg = 0;
    bool over_budget = false;
    int drawn = 0, culled = 0;  // shapes drawn and culled, summed over the eyes
    std::int64_t triangles = 0;  // triangles submitted, summed over the eyes
    int draw_calls = 0;  // draw calls made (single-pass stereo: one for both eyes)
    std::int64_t upload_bytes = 0;  // vertex, index and sprite data sent to the GL
    // From the head pose's latch (on the run's clock) to the frame's predicted display time.
    double latch_to_display_ms = 0;
};

struct Percentiles {
    double median = 0, p95 = 0, p99 = 0, max = 0, mean = 0;
};

// Percentiles with linear interpolation between closest ranks (numpy's default).
Percentiles percentiles(std::vector<double> values);

std::string hash_hex(std::uint64_t h);

}  // namespace vergence::runtime
