// `vergence demo`: its options (also the demo command of `record` and `replay`), checked and
// turned into DemoOptions; the run itself is demo_run.cpp.
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "app/cli_flags.h"
#include "app/commands.h"
#include "app/demo_options.h"
#include "runtime/frame_loop.h"

namespace vergence::app {
namespace {

// The demo's flags as typed, before they are checked.
struct DemoFlags {
    std::string mode = "anaglyph", size, screen, clock;
    bool list = false, headless = false, window = false, no_frames = false, no_render = false;
    NumericFlags numbers;
    CLI::Option* update_rate = nullptr;
};

// The display rate and the fixed update rate; FrameLoop runs at most max_steps_per_frame
// updates a frame, so a faster update rate drops steps in every frame (and counts them).
constexpr NumberRange kRateRange{1, 1000, "Hz"};
constexpr NumberRange kUpdateRateRange{1, 10000, "Hz"};
constexpr int kMaxStepsPerFrame = runtime::FrameLoopConfig{}.max_steps_per_frame;

// Registers the demo flags on a command (demo itself, and the demo command of record and
// replay). A flag given twice takes the last value, so that replay can override what a
// session recorded.
void add_demo_options(CLI::App& d, DemoOptions& demo, DemoFlags& f) {
    auto last = [](CLI::Option* o) { o->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); };
    d.add_option("scene", demo.scene, "Scene to show (vergence demo --list)");
    d.add_flag("--list", f.list, "List the demo scenes");
    last(d.add_option("--stereo", f.mode, "Output mode: " + stereo::output_mode_list())->capture_default_str());
    f.numbers.number(d, "--ipd", demo.ipd_mm, kIpdRange, "Interpupillary distance, mm");
    f.numbers.number(d, "--convergence", demo.convergence_m, kConvergenceRange,
                     "Zero-parallax distance from the eyes, m (default: the screen)");
    last(d.add_option("--screen", f.screen, "Screen W,H,D: W x H metres, viewer at distance D"));
    last(d.add_option(
              "--tracker", demo.tracker,
              "Head tracker: sim:still, sim:orbit, sim:wobble, replay:DIR, hid (a HID head tracker), hid:/dev/hidrawN")
             ->capture_default_str());
    last(d.add_option("--controller", demo.controller,
                      "A controller: sim:SCRIPT (simulated, driven by a script), hid (any HID game controller), "
                      "hid:/dev/hidrawN, usb (a USB pad: the wired Xbox 360 protocol)"));
    last(d.add_option(
        "--hand", demo.hand,
        "A tracked hand controller: sim:FILE, its path as a TUM trajectory (tracking metres, seconds from the start); "
        "it points, and the controller's buttons 5-8 grab, translate, rotate and zoom what it points at"));
    last(d.add_option("--can", demo.can_device,
                      "A CAN device described in JSON (docs/DEVICES.md): its interface, DBC and mapping"));
    last(d.add_option("--can-log", demo.can_log,
                      "With --can: play this candump log on the device's interface instead of the live bus"));
    last(d.add_option("--model", demo.model, "demo gltf: a glTF 2.0 model (.gltf or .glb)"));
    last(d.add_option("--clip", demo.clip, "demo gltf: the animation to play (default: the model's first)"));
    last(d.add_option("--skinning", demo.skinning,
                      "demo gltf: lbs (linear blend, on the GPU) or dqs (dual quaternion, on the CPU)")
             ->check(CLI::IsMember({"lbs", "dqs"})));
    last(d.add_option("--size", f.size, "Each eye's image, WxH pixels (default 960x540)"));
    f.numbers.whole(d, "--frames", demo.frames, 0, kMaxFrames,
                    "Frames to run (headless default 180; window: until closed)");
    f.numbers.number(d, "--rate", demo.rate_hz, kRateRange, "Display rate, Hz");
    f.update_rate = f.numbers.number(d, "--update-rate", demo.update_rate_hz, kUpdateRateRange,
                                     "Fixed update rate, Hz (given: at most 12 times --rate)");
    auto* hl = d.add_flag("--headless", f.headless, "Render offscreen through EGL, write PNG frames");
    auto* wn = d.add_flag("--window", f.window, "Open a window (needs a display)");
    hl->excludes(wn);
    last(d.add_option("--out", demo.out_dir, "Output folder (default vergence-out/<scene>)"));
    f.numbers.whole(d, "--particles", demo.particles, 1, 10'000'000,
                    "demo sparkler: about N sparks alive (default 2000)");
    last(d.add_option("--fog", demo.fog, "The scene's fog: none, linear, exp or exp2 (F cycles them in a window)")
             ->check(CLI::IsMember({"none", "linear", "exp", "exp2"})));
    last(d.add_option(
        "--audio", demo.audio,
        "Render the scene's sounds (spatial, heard from the centre eye) into this WAV file, in step with the frames"));
    d.add_flag("--collide", demo.collide, "The viewer (a capsule) stops at what it flies into and slides along it");
    d.add_flag("--auto-parallax", demo.auto_parallax, "Scale the eye separation to fit the parallax budget");
    d.add_flag("--save-eyes", demo.save_eyes, "Also write each eye's image (left_N.png, right_N.png)");
    d.add_flag("--no-frames", f.no_frames, "Do not write PNG frames (hashes and stats.json still are)");
    d.add_flag("--no-render", f.no_render,
               "Run the devices, the frame loop and the rig without drawing (no OpenGL; frame hashes are 0)");
    last(d.add_option("--clock", f.clock, "virtual (headless default) or steady (window default)"));
}

// Checks the demo flags and fills in what they mean; an error is the one line to print.
// `update_rate_typed`: --update-rate was given on this command line. Only then must it fit
// the display rate: the default 120 Hz with a low --rate (below 10 Hz) runs as it always did,
// the loop dropping and counting the steps beyond 12 a frame, so sessions recorded so replay.
Status finish_demo_options(DemoOptions& demo, const DemoFlags& f, bool update_rate_typed) {
    if (auto s = f.numbers.check(); !s) return s;
    auto m = parse_mode(f.mode);
    if (!m) return m.error();
    demo.mode = *m;
    if (!f.size.empty()) {
        auto s = parse_size("--size", f.size);
        if (!s) return s.error();
        demo.size = *s;
    }
    if (!f.screen.empty()) {
        auto s = parse_numbers<3>("--screen", f.screen, kScreenComponents);
        if (!s) return s.error();
        demo.screen = *s;
    }
    if (update_rate_typed && demo.update_rate_hz > kMaxStepsPerFrame * demo.rate_hz) {
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "--update-rate %g with --rate %g: at most %d fixed updates run per frame, so the update rate "
                      "may be at most %g Hz; give --update-rate %g or less, or --rate %g or more (or leave "
                      "--update-rate out: the loop then drops the steps beyond %d a frame and counts them)",
                      demo.update_rate_hz, demo.rate_hz, kMaxStepsPerFrame, kMaxStepsPerFrame * demo.rate_hz,
                      kMaxStepsPerFrame * demo.rate_hz, demo.update_rate_hz / kMaxStepsPerFrame, kMaxStepsPerFrame);
        return Error{buf};
    }
    if (!demo.can_log.empty() && demo.can_device.empty())
        return Error{"--can-log needs --can (the device the log is for)"};
    demo.write_frames = !f.no_frames && !f.no_render;
    demo.render = !f.no_render;
    demo.display = f.headless ? DisplayKind::headless : (f.window ? DisplayKind::window : DisplayKind::automatic);
    if (f.clock == "virtual") demo.clock = ClockKind::virtual_clock;
    else if (f.clock == "steady") demo.clock = ClockKind::steady;
    else if (!f.clock.empty()) return Error{"--clock " + f.clock + ": choose virtual or steady"};
    return {};
}

}  // namespace

Result<DemoOptions> parse_demo_command(std::vector<std::string> words, const std::string& context,
                                       const std::vector<std::string>& typed) {
    if (words.empty() || words.front() != "demo")
        return Error{context + ": expected a demo command ('demo <scene> ...')"};
    DemoOptions demo;
    DemoFlags f;
    CLI::App d{"demo"};
    add_demo_options(d, demo, f);
    words.erase(words.begin());
    std::vector<std::string> reversed(words.rbegin(), words.rend());  // CLI11 takes them last first
    try {
        d.parse(reversed);
    } catch (const CLI::ParseError& e) {
        return Error{context + ": " + one_line(e.what())};
    }
    if (f.list) return Error{context + ": --list is not a demo to run"};
    if (auto s = finish_demo_options(demo, f, names_flag(typed, "--update-rate")); !s)
        return Error{context + ": " + s.error().message};
    return demo;
}

Command add_demo_command(CLI::App& cli) {
    struct State {
        DemoOptions demo;
        DemoFlags flags;
    };
    auto s = std::make_shared<State>();
    auto* d = cli.add_subcommand("demo", "Run a demo scene in stereo, in a window or headless to PNG");
    add_demo_options(*d, s->demo, s->flags);
    return {d, [s] {
                if (s->flags.list) {
                    list_demos();
                    return 0;
                }
                if (auto st = finish_demo_options(s->demo, s->flags, s->flags.update_rate->count() > 0); !st)
                    return fail(st.error().message);
                return run_demo(s->demo);
            }};
}

}  // namespace vergence::app
