// What the vergence commands take, and the parsers for their composite values. Every parser
// returns an Error whose message names the flag and the value, in one line.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/result.h"
#include "stereo/output_mode.h"

namespace vergence::app {

enum class Display { automatic, headless, window };
enum class ClockKind { automatic, virtual_clock, steady };

struct DemoOptions {
    std::string scene = "helicopter";
    stereo::OutputMode mode = stereo::OutputMode::anaglyph;
    double ipd_mm = 63.0;
    std::optional<double> convergence_m;
    std::optional<std::array<double, 3>> screen;  // W, H, D metres
    std::string tracker = "sim:orbit";
    stereo::Extent size{960, 540};  // each eye
    std::int64_t frames = -1;       // -1: default (headless 180, window until closed)
    double rate_hz = 90.0;
    double update_rate_hz = 120.0;
    Display display = Display::automatic;
    ClockKind clock = ClockKind::automatic;
    std::string out_dir;  // empty: vergence-out/<scene>
    bool auto_parallax = false;
    bool save_eyes = false;
    bool write_frames = true;
    bool render = true;           // false: no OpenGL; the loop, devices and rig still run
    std::string controller;       // sim:SCRIPT, hid, hid:/dev/hidrawN
    std::string hand;             // sim:FILE: a tracked hand controller's path (TUM, tracking metres)
    std::string can_device;       // a CAN device description (JSON, docs/DEVICES.md)
    std::string can_log;          // play this candump log on the CAN device's interface instead of the bus
    std::string model, clip;      // demo gltf: the glTF file and its animation
    std::string skinning = "lbs"; // demo gltf: lbs (on the GPU) or dqs (on the CPU)
    bool collide = false;         // the viewer collides with the scene and slides along it
    std::size_t particles = 0;    // demo sparkler: about this many sparks alive (0: the scene's default)
    std::string fog;              // none, linear, exp, exp2: the scene's fog mode (empty: the scene's own)
    std::string audio;            // render the scene's sounds into this WAV file
    // vergence record / replay
    std::string record_dir;       // record every device's stream into this session folder
    std::vector<std::string> command;  // the demo command line, kept in session.json
    std::string replay_dir;       // replay every device of this session
    double replay_speed = 1.0;    // 0: as fast as possible
    std::string check_expected;   // compare per-frame outputs with this file
    std::string write_expected;   // write per-frame outputs to this file
};

struct RigOptions {
    bool json = false;
    double ipd_mm = 63.0;
    std::optional<std::array<double, 3>> screen;
    std::optional<std::array<double, 3>> head;
    std::optional<double> convergence_m;
    double near_m = 0.05, far_m = 100.0;
    bool hmd = false;
    std::optional<std::array<double, 4>> fov_deg;  // L, R, U, D
};

struct SkinOptions {
    std::string model, clip, method = "lbs";
    double time_s = 0;
    bool json = false;
};
int run_skin(const SkinOptions& options);

struct PickOptions {
    std::string scene, model, clip, ray;
    double time_s = 0;
    bool all = false, both_sides = false, json = false;
};
int run_pick(const PickOptions& options);

inline constexpr std::array<double, 3> kDefaultScreen = {0.60, 0.3375, 0.65};

// ---- numbers typed on the command line ----
// Every numeric flag goes through parse_number or parse_whole_number: the text must be a
// finite number inside the flag's range, and an error repeats the flag and the text and says
// what is expected ("--rate 1e-10: out of range; expected 1 to 1000 Hz"). A negative count is
// an error, never a huge unsigned value.

// The values a flag (or one component of it) accepts: min to max, min itself refused when
// `above_min`.
struct NumberRange {
    double min = 0, max = 0;
    const char* unit = "";   // said after the range: "Hz", "mm", "m", "s"
    bool above_min = false;  // (min, max] instead of [min, max]
};

Result<double> parse_number(const std::string& flag, const std::string& typed, const NumberRange& range);
// Digits with an optional '-' (no fraction, exponent or hex), from min to max.
Result<std::int64_t> parse_whole_number(const std::string& flag, const std::string& typed, std::int64_t min,
                                        std::int64_t max);

// One component of a comma-separated value: its name for messages and its range.
struct NumberComponent {
    const char* name;
    NumberRange range;
};
// N comma-separated numbers, each in its component's range: "0.6,0.34,0.65".
template <std::size_t N>
Result<std::array<double, N>> parse_numbers(const std::string& flag, const std::string& text,
                                            const std::array<NumberComponent, N>& components);
// The same with any finite number in each component.
template <std::size_t N>
Result<std::array<double, N>> parse_numbers(const std::string& flag, const std::string& text);

// A screen or head geometry in metres: sizes and distances from 1 mm to 1 km.
inline constexpr NumberRange kLengthRange{0.001, 1000, "m"};

// Frames a run may have: a run with an output folder keeps each frame's record until the end
// for stats.json (a few hundred bytes; a 20,000-frame --no-render run peaks at 29 MB), a
// replay with --write-expected or --check each frame's outputs too, so a counted run is
// bounded; 1,000,000 frames is over 3 hours at 90 Hz. A window without --out keeps only
// the summary's bounded share (FrameSummary) and may run until closed (--frames 0).
inline constexpr std::int64_t kMaxFrames = 1'000'000;
// The frames of `duration_s` at `rate_hz` (rounded up), or an error naming `what` (the flag
// and the text typed, or the file the duration came from) when that is not 1..kMaxFrames.
Result<std::int64_t> frames_for_duration(const std::string& what, double duration_s, double rate_hz);

// "960x540": each side 16..8192 pixels.
Result<stereo::Extent> parse_size(const std::string& flag, const std::string& text);
Result<stereo::OutputMode> parse_mode(const std::string& text);

int run_demo(const DemoOptions& options);
// hid, usb: list the hidraw devices, the USB interfaces, and their drivers instead of the
// demo's devices.
int run_devices(const DemoOptions& options, bool json, bool hid = false, bool usb = false);
// The name a recorded session gives its copy of the CAN description (`record -- demo --can`).
inline constexpr const char* kSessionCanDevice = "can-device.json";
int run_rig(const RigOptions& options);
void list_demos();

// The one-line error every command prints for bad input; returns the exit status 2.
int fail(const std::string& message);

}  // namespace vergence::app
