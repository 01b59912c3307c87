// A recorded headset run's frames (xr-frames.tsv, docs/FORMATS.md): each frame's display
// time, the runtime's timing and the views as xrLocateViews gave them, so that a replay
// renders the same eyes without a runtime.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "base/text_lines.h"
#include "base/time.h"
#include "runtime/xr/xr_session.h"

namespace vergence::application {

// The name of a recorded XR session's frames file.
inline constexpr const char* kSessionXrFrames = "xr-frames.tsv";

// One frame as the runtime gave it.
struct XrFrameRecord {
    Time display_time = 0;  // on the run's timeline (CLOCK_MONOTONIC live)
    std::int64_t predicted_display_time = 0;  // the runtime's XrTime
    std::int64_t predicted_display_period = 0;  // ns
    bool should_render = false;
    int width = 0, height = 0;  // each view's image (the swapchain's)
    std::string base_space;  // "local" or "stage"
    std::vector<runtime::xr::EyeView> views;
    double wait_to_end_ms = -1;  // a live frame's xrWaitFrame return to xrEndFrame return (not recorded)
};

// xr-frames.tsv (docs/FORMATS.md): a comment line, then a line per frame, tab-separated:
// t (seconds since the run's start, nine decimals), predicted_display_time, period,
// should_render (0/1), width, height, base space, then per view px py pz qx qy qz qw left
// right up down; numbers written so that they read back exactly.
class XrFramesWriter {
public:
    static Result<XrFramesWriter> create(const std::string& path);
    Status write(Duration since_start, const XrFrameRecord& f);

private:
    explicit XrFramesWriter(LineWriter w) : out_(std::move(w)) {}
    LineWriter out_;
};
// Every frame of a session's file; an error names the file and line. A last line without a
// newline (a recording cut short) is dropped with a warning.
struct XrFrames {
    std::vector<XrFrameRecord> frames;  // display_time: since the run's start
    std::vector<std::string> warnings;
};
Result<XrFrames> read_xr_frames(const std::string& path);
// The same from a file's text; `origin` names it in messages.
Result<XrFrames> parse_xr_frames(std::string_view text, const std::string& origin);

}  // namespace vergence::application
