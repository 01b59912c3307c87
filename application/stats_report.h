// The summary a run prints and writes as stats.json (format in docs/FORMATS.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "base/result.h"
#include "interaction/pick_behaviors.h"
#include "runtime/frame_stats.h"

namespace vergence::application {

struct PickEventRecord {
    std::string pointer;  // "hand" or "mouse"
    interaction::ManipulationEvent event;
};
struct MovedNode {
    std::string name;
    glm::dmat4 world{1.0};
};

struct RunInfo {
    std::string scene, mode, tracker, clock, context, output_dir;
    std::string stereo_pass = "two";  // "single": both eyes in one pass, "two": each its own
    int eye_width = 0, eye_height = 0, frame_width = 0, frame_height = 0;
    double display_rate_hz = 0, update_rate_hz = 0;
    double ipd_mm = 0;
    bool auto_parallax = false;
    std::int64_t render_every = 1;  // only frames 0, N, 2N, ... were drawn
    std::int64_t fixed_steps = 0, dropped_steps = 0, late_frames = 0, dropped_slots = 0;
    std::int64_t frames_written = 0;
    std::string stopped_by;  // "SIGINT" or "SIGTERM" when a signal ended the run early
    std::vector<PickEventRecord> pick_events;  // what the pick behaviours did
    std::vector<MovedNode> moved;  // and where they left what they moved
    std::optional<std::string> xr;  // a headset's run: stats.json's "xr" object, as JSON text
    std::optional<std::string> cluster;  // a cluster's rank: stats.json's "cluster" object, as JSON text
    std::string screen;  // a display file's screen: the one this stats.json is for
    std::vector<std::string> screen_dirs;  // a display file's run: each drawn screen's folder
};

// What the printed summary needs of a run's frames, in bounded memory, so that a run kept
// only for its summary (a window with --frames 0 and no --out) does not grow: counts and
// parallax extremes over every frame, and each frame's six timings (update, render CPU, GPU,
// output, frame, interval) up to `capacity` frames, then a uniform sample of that many
// (reservoir sampling, Vitter's Algorithm R, with a fixed seed). The default 65,536 frames is
// 12 minutes at 90 Hz and 3 MB; to that length the percentiles are exact, beyond it a sample's
// (window runs have a steady clock, whose timings differ run to run anyway).
class FrameSummary {
public:
    static constexpr std::size_t kDefaultCapacity = 65'536;
    static constexpr std::size_t kUnbounded = ~std::size_t{0};  // every frame (stats.json keeps them too)
    static constexpr std::size_t kMetrics = 6;
    explicit FrameSummary(std::size_t capacity = kDefaultCapacity) : capacity_(capacity) {}

    void add(const runtime::FrameRecord& f);
    std::int64_t frames() const { return frames_; }
    // Metric m (in the printed order) over the frames held; the first frame's interval (0,
    // there is no frame before it) is left out.
    runtime::Percentiles percentiles(std::size_t m) const;
    std::size_t held() const { return timings_.size(); }

    std::int64_t over_budget = 0;
    double near_mm = 0, near_deg = 0, far_mm = 0, far_deg = 0;  // most crossed, most uncrossed
    double eye_separation_mm = 0;  // the last frame's

private:
    std::size_t capacity_;
    std::int64_t frames_ = 0;
    std::vector<std::array<double, kMetrics>> timings_;
    bool first_held_ = false;  // timings_[0] is the first frame's
    std::uint64_t rng_ = 0x9e3779b97f4a7c15;  // splitmix64 state: the sample is the same run to run
};

Status write_stats_json(const std::string& path, const RunInfo& info, const std::vector<runtime::FrameRecord>& frames);
void print_summary(const RunInfo& info, const FrameSummary& frames);

}  // namespace vergence::application
