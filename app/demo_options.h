// What `vergence demo` takes (and `record` and `replay`, which run a demo), and the entry
// points they share: the demo command's words parsed, and the run.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "app/options.h"
#include "base/result.h"
#include "stereo/output_mode.h"

namespace vergence::devices::replay {
class ReplaySource;
}  // namespace vergence::devices::replay

namespace vergence::app {

enum class DisplayKind { automatic, headless, window };
enum class ClockKind { automatic, virtual_clock, steady };

struct DemoOptions {
    std::string scene = "helicopter";
    stereo::OutputMode mode = stereo::OutputMode::anaglyph;
    double ipd_mm = 63.0;
    std::optional<double> convergence_m;
    std::optional<std::array<double, 3>> screen;  // W, H, D metres
    std::string tracker = "sim:orbit";
    stereo::Extent size{960, 540};  // each eye
    std::int64_t frames = -1;  // -1: default (headless 180, window until closed)
    double rate_hz = 90.0;
    double update_rate_hz = 120.0;
    DisplayKind display = DisplayKind::automatic;
    ClockKind clock = ClockKind::automatic;
    std::string out_dir;  // empty: vergence-out/<scene>
    bool auto_parallax = false;
    bool save_eyes = false;
    bool write_frames = true;
    bool render = true;  // false: no OpenGL; the loop, devices and rig still run
    std::string controller;  // sim:SCRIPT, hid, hid:/dev/hidrawN
    std::string hand;  // sim:FILE: a tracked hand controller's path (TUM, tracking metres)
    std::string can_device;  // a CAN device description (JSON, docs/DEVICES.md)
    std::string can_log;  // play this candump log on the CAN device's interface instead of the bus
    std::string model, clip;  // demo gltf: the glTF file and its animation
    std::string skinning = "lbs";  // demo gltf: lbs (on the GPU) or dqs (on the CPU)
    bool collide = false;  // the viewer collides with the scene and slides along it
    std::size_t particles = 0;  // demo sparkler: about this many sparks alive (0: the scene's default)
    std::string fog;  // none, linear, exp, exp2: the scene's fog mode (empty: the scene's own)
    std::string audio;  // render the scene's sounds into this WAV file
    // vergence record / replay
    std::string record_dir;  // record every device's stream into this session folder
    std::vector<std::string> command;  // the demo command line, kept in session.json
    std::string replay_dir;  // replay every device of this session
    double replay_speed = 1.0;  // 0: as fast as possible
    std::string check_expected;  // compare per-frame outputs with this file
    std::string write_expected;  // write per-frame outputs to this file
};

// The name a recorded session gives its copy of the CAN description (`record -- demo --can`).
inline constexpr const char* kSessionCanDevice = "can-device.json";

// Parses a demo command given as words ("demo", "helicopter", "--size", ...); `context`
// starts each error ("record", "replay"); `typed`: the words given on this command line (a
// replay's come after the recorded ones).
Result<DemoOptions> parse_demo_command(std::vector<std::string> words, const std::string& context,
                                       const std::vector<std::string>& typed);

// How many frames a replay runs: those whose display time is at or before the session's end
// at the replay's rate (frame n is shown at slot n + 1, runtime/frame_loop.h), at most
// `frames` when that is not 0 (replay --frames). A finished session ends at its duration_s,
// its last frame's display time: at the recorded rate, exactly the frames it ran, at another
// rate the same length of time. A session cut short (SIGKILL, a crash) never wrote its end:
// its streams say where it ended, and the replay says so once instead of freezing the head
// for the rest of the command. A session written before sessions kept their frame count
// (`frames` 0 with a duration) runs `frames`, its command's.
// Defined in replay_command.cpp; run_demo asks it once the replay source is open.
Result<std::int64_t> replay_frames(const devices::replay::ReplaySource& replay, std::int64_t frames, double rate_hz,
                                   const std::string& dir);

// Runs a demo (a recording with record_dir, a replay with replay_dir); the exit status.
int run_demo(const DemoOptions& options);
// Prints the scenes (`vergence demo --list`).
void list_demos();

}  // namespace vergence::app
