// What a run takes (an application's command line, and `vergence demo`, `record` and
// `replay`, which run the demo scenes), the flags that set it, and the entry points a
// program's run, record and replay commands share.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "application/application.h"
#include "application/cli_flags.h"
#include "application/options.h"
#include "base/result.h"
#include "stereo/output_mode.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace vergence::devices::replay {
class ReplaySource;
}  // namespace vergence::devices::replay

namespace vergence::application {

struct DisplayFile;

enum class DisplayKind { automatic, headless, window };
enum class ClockKind { automatic, virtual_clock, steady };

struct RunOptions {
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
    std::string out_dir;  // empty: vergence-out/<application name>
    bool auto_parallax = false;
    bool save_eyes = false;
    bool write_frames = true;
    bool render = true;  // false: no OpenGL; the loop, devices and rig still run
    bool single_pass = true;  // both eyes in one pass where the GL can (--two-pass: each its own)
    bool late_latch = false;  // latch the head again just before the draw (the devices drained again)
    bool vsync = false;  // a window swaps at the display's vertical blank (swap interval 1)
    // Draw only the frames whose index is a multiple of this; the others run everything but
    // the drawing (no GL work, no PNG, hash 0), so the update is the same as at 1.
    std::int64_t render_every = 1;
    std::string controller;  // sim:SCRIPT, hid, hid:/dev/hidrawN
    std::string hand;  // sim:FILE: a tracked hand controller's path (TUM, tracking metres); vrpn:, dtrack:
    std::string tracker_transform;  // TX,TY,TZ,QX,QY,QZ,QW: network trackers' space in tracking space
    std::string controller_map;  // a network controller's buttons and axes as gamepad controls (JSON)
    std::string can_device;  // a CAN device description (JSON, docs/DEVICES.md)
    std::string can_log;  // play this candump log on the CAN device's interface instead of the bus
    bool xr = false;  // the active OpenXR runtime's headset is the display, head and hands
    std::string display_path;  // --display FILE.json: the room's screens (display_file.h)
    std::shared_ptr<const DisplayFile> room;  // the file, loaded and checked with the flags
    bool cluster = false;  // one rank of an MPI job (--cluster): rank 0 owns devices and clock
    bool collide = false;  // the viewer collides with the scene and slides along it
    std::string fog;  // none, linear, exp, exp2: the scene's fog mode (empty: the scene's own)
    std::string audio;  // render the scene's sounds into this WAV file
    // record / replay
    std::string record_dir;  // record every device's stream into this session folder
    std::vector<std::string> command;  // the run's command line, kept in session.json
    std::string replay_dir;  // replay every device of this session
    double replay_speed = 1.0;  // 0: as fast as possible
    std::string check_expected;  // compare per-frame outputs with this file
    std::string write_expected;  // write per-frame outputs to this file
};

// The name a recorded session gives its copy of the CAN description (`record ... --can`).
inline constexpr const char* kSessionCanDevice = "can-device.json";

// The run's flags as typed, before they are checked.
struct RunFlags {
    std::string mode = "anaglyph", size, screen, clock;
    bool headless = false, window = false, no_frames = false, no_render = false, two_pass = false;
    NumericFlags numbers;
    CLI::Option* update_rate = nullptr;
    // The flags a headset makes meaningless, each with the reason --xr refuses it.
    std::vector<std::pair<CLI::Option*, const char*>> not_with_xr;
    // What a display file gives each screen instead (--stereo, --size, --screen), and the
    // flags whose default the file sets when they are not typed.
    std::vector<CLI::Option*> not_with_display;
    CLI::Option *tracker = nullptr, *ipd = nullptr, *tracker_transform = nullptr;
};

// Registers the run's flags on a command (a program's own line, `vergence demo`, and the
// run command of record and replay). A flag given twice takes the last value, so that a
// replay can override what a session recorded. `name`: what --help calls the output folder's
// last part ("<name>", the demo's "<scene>").
void add_run_options(CLI::App& cli, RunOptions& o, RunFlags& f, const std::string& name = "<name>");
// Checks the flags and fills in what they mean; an error is the one line to print.
// `update_rate_typed`: --update-rate was given on this command line (only then must it fit
// the display rate, so sessions recorded with a low --rate replay as they ran).
Status finish_run_options(RunOptions& o, const RunFlags& f, bool update_rate_typed);

// A program's run command as words, after its first (the program's name, or "demo"): the
// run flags and, through `extra`, the program's own (the demo's scene and scene flags, checked
// by `check` after the parse). `context` starts each error ("record", "replay"); `typed`: the
// words given on this command line (a replay's come after the recorded ones).
Result<RunOptions> parse_run_words(std::vector<std::string> words, const std::string& context,
                                   const std::vector<std::string>& typed,
                                   const std::function<void(CLI::App&)>& extra = {},
                                   const std::function<Status()>& check = {});

// An application ready to run: the program's own (owned) or one it was handed.
struct PreparedRun {
    RunOptions options;
    std::unique_ptr<Application> owned;
    Application* app = nullptr;
};
// How a program turns its run command's words (its first word included) into a run.
using ParseRun = std::function<Result<PreparedRun>(const std::vector<std::string>& words, const std::string& context,
                                                   const std::vector<std::string>& typed)>;

// `record --out DIR [--duration S] [--] WORDS...` and `replay DIR [--speed X | --max-speed]
// [--check FILE] [--write-expected FILE] [flags]` for any program (record_replay.cpp).
struct RecordFlags {
    std::string out;
    std::optional<double> duration;
    std::vector<std::string> command;  // the run command, its first word the program's
    NumericFlags numbers;
    CLI::Option* duration_option = nullptr;
};
CLI::App* add_record_flags(CLI::App& cli, RecordFlags& f, const std::string& usage);
int run_record(RecordFlags& f, const ParseRun& parse);

struct ReplayFlags {
    std::string dir, check_file, expected_out;
    double speed = 1.0;
    bool max_speed = false;
    NumericFlags numbers;
};
CLI::App* add_replay_flags(CLI::App& cli, ReplayFlags& f, const std::string& usage);
// `program`: the first word a session's command must have ("demo", or the application's name).
int run_replay(const ReplayFlags& f, const std::vector<std::string>& typed, const std::string& program,
               const ParseRun& parse);

// How many frames a replay runs: those whose display time is at or before the session's end
// at the replay's rate (frame n is shown at slot n + 1, runtime/frame_loop.h), at most
// `frames` when that is not 0 (replay --frames). A finished session ends at its duration_s,
// its last frame's display time: at the recorded rate, exactly the frames it ran, at another
// rate the same length of time. A session cut short (SIGKILL, a crash) never wrote its end:
// its streams say where it ended, and the replay says so once instead of freezing the head
// for the rest of the command. A session written before sessions kept their frame count
// (`frames` 0 with a duration) runs `frames`, its command's.
Result<std::int64_t> replay_frames(const devices::replay::ReplaySource& replay, std::int64_t frames, double rate_hz,
                                   const std::string& dir);

// What every program does first: the heap and Mesa set up for frame loops (run_main.cpp).
void configure_process();

// Runs an application with these options (a recording with record_dir, a replay with
// replay_dir); the exit status.
int run_application(Application& app, const RunOptions& options);

}  // namespace vergence::application
