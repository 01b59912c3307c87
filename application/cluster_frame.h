// A cluster's frame message (--cluster; application/cluster_run.h): what rank 0 sends every
// rank each frame so that all of them update alike, and the end of the run with its counts.
// The wire form: a header of fixed-width little-endian fields (docs/FORMATS.md "Cluster
// frames"), then the hub's delta (devices/mirror/hub_mirror.h).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "base/result.h"
#include "devices/mirror/hub_mirror.h"
#include "runtime/frame_loop.h"
#include "runtime/render/gl_context.h"

namespace vergence::application {

// What the loop counted, the same on every rank (stats.json's fixed_steps and the rest).
struct LoopCounts {
    std::int64_t frames = 0, fixed_steps = 0, dropped_steps = 0, late_frames = 0, dropped_slots = 0;
    Time last_display_time = 0;
    int stop_signal = 0;  // the signal that ended the run early (SIGINT, SIGTERM), or 0
    bool master_failed = false;  // the master's run ended in an error: every rank takes its screens back
};

// One frame's inputs, as rank 0 sends them; `end` instead: the run is over, with its counts.
struct ClusterFrame {
    bool end = false;
    LoopCounts counts;  // end only
    runtime::FrameTiming timing;
    Time epoch = 0;  // the run's start on the master's timeline: scene time 0
    std::vector<std::pair<std::int64_t, Time>> steps;  // the fixed steps: number, time
    double step_dt_s = 0;
    std::vector<runtime::Key> keys;  // typed in the master's window since the last frame
    std::optional<runtime::MouseState> mouse;  // the master window's mouse
    devices::mirror::HubDelta devices;
};

// decode: an error naming the byte offset for anything malformed.
std::vector<std::uint8_t> encode_cluster_frame(const ClusterFrame& f);
Result<ClusterFrame> decode_cluster_frame(std::span<const std::uint8_t> bytes);

}  // namespace vergence::application
