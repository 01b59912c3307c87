// The run's flags (every program's, `vergence demo`'s among them): registered, checked and
// turned into RunOptions, and a run command given as words parsed.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "application/display_file.h"
#include "application/net_devices.h"
#include "application/run_options.h"
#include "runtime/frame_loop.h"

namespace vergence::application {
namespace {

// The display rate and the fixed update rate; FrameLoop runs at most max_steps_per_frame
// updates a frame, so a faster update rate drops steps in every frame (and counts them).
constexpr NumberRange kRateRange{1, 1000, "Hz"};
constexpr NumberRange kUpdateRateRange{1, 10000, "Hz"};
constexpr int kMaxStepsPerFrame = runtime::FrameLoopConfig{}.max_steps_per_frame;

// --display: the file loaded and checked, and what it sets where no flag was typed: the IPD,
// the tracker transform, and the head (a still tracker at the file's head).
Status apply_display_file(RunOptions& o, const RunFlags& f) {
    if (o.cluster && o.display_path.empty())
        return Error{"--cluster needs --display FILE.json: its screens say which node (rank) draws which"};
    if (o.display_path.empty()) return {};
    if (o.xr) return Error{"--display does not go with --xr: a headset is its own display"};
    for (const CLI::Option* opt : f.not_with_display)
        if (opt->count() > 0)
            return Error{opt->get_name() + " does not go with --display: the display file gives each screen's"};
    auto file = load_display_file(o.display_path);
    if (!file) return file.error();
    if (f.ipd->count() == 0) o.ipd_mm = file->ipd_mm;
    if (f.tracker->count() == 0) o.tracker = "sim:still";
    const TrackerTransform& t = file->tracker_transform;
    if (f.tracker_transform->count() == 0 &&
        (t.translation != glm::dvec3(0.0) || t.rotation != glm::dquat(1, 0, 0, 0))) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", t.translation.x, t.translation.y,
                      t.translation.z, t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w);
        o.tracker_transform = buf;
    }
    o.room = std::make_shared<const DisplayFile>(std::move(*file));
    return {};
}

}  // namespace

void add_run_options(CLI::App& d, RunOptions& o, RunFlags& f, const std::string& name) {
    auto last = [](CLI::Option* opt) {
        opt->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
        return opt;
    };
    // What a headset decides itself, so that the flag has no meaning with --xr.
    auto not_xr = [&f](CLI::Option* opt, const char* why) { f.not_with_xr.emplace_back(opt, why); };
    constexpr const char* kRuntimeEyes = "the headset's eyes, their separation and optics are the runtime's";
    auto* stereo_mode =
        last(d.add_option("--stereo", f.mode, "Output mode: " + stereo::output_mode_list())->capture_default_str());
    not_xr(stereo_mode, "a headset shows each eye its own image");
    f.ipd = f.numbers.number(d, "--ipd", o.ipd_mm, kIpdRange,
                             "Interpupillary distance, mm (default 63, or the --display file's)");
    not_xr(f.ipd, kRuntimeEyes);
    not_xr(f.numbers.number(d, "--convergence", o.convergence_m, kConvergenceRange,
                            "Zero-parallax distance from the eyes, m (default: the screen)"),
           kRuntimeEyes);
    auto* screen = last(d.add_option("--screen", f.screen, "Screen W,H,D: W x H metres, viewer at distance D"));
    not_xr(screen, "a headset's views are the runtime's, not a screen's");
    last(d.add_option("--display", o.display_path,
                      "FILE.json: the screens of a CAVE, a powerwall or a desk (docs/FORMATS.md \"Display files\"), "
                      "each rendered from the one head, into OUT/<screen>/ or a window per screen"));
    d.add_flag("--cluster", o.cluster,
               "With --display, under mpirun: this process is one rank of the cluster; rank 0 owns the devices, "
               "recordings and clock and sends each frame's inputs, every rank renders its node's screens");
    d.add_flag("--xr", o.xr,
               "Render to a headset through the active OpenXR runtime (its views, timing and controllers; "
               "`vergence xr-info` says which runtime that is); in a window, the window mirrors it");
    f.tracker =
        last(d.add_option("--tracker", o.tracker,
                          "Head tracker: sim:still, sim:orbit, sim:wobble, replay:DIR, hid (a HID head tracker), "
                          "hid:/dev/hidrawN, vrpn:NAME@HOST[:PORT][#SENSOR], vrpn:NAME@tcp://HOST:PORT[#SENSOR] "
                          "(VRPN), dtrack:[ADDR:]PORT[#BODY] (ART DTrack); with --display the default is "
                          "sim:still at the file's head")
                 ->capture_default_str());
    not_xr(f.tracker, "the head is the headset's");
    not_xr(last(d.add_option("--controller", o.controller,
                             "A controller: sim:SCRIPT (simulated, driven by a script), hid (any HID game controller), "
                             "hid:/dev/hidrawN, usb (a USB pad: the wired Xbox 360 protocol), vrpn:NAME@HOST[:PORT] "
                             "(a VRPN device's buttons and analogs), dtrack:[ADDR:]PORT#FLYSTICK")),
           "the controllers are the headset's (the right one is the controller)");
    not_xr(last(d.add_option("--hand", o.hand,
                             "A tracked hand controller: sim:FILE, its path as a TUM trajectory (tracking metres, "
                             "seconds from the start), or a network tracker's sensor (vrpn:..., dtrack:...#BODY); "
                             "it points, and the application's bindings (the demo's: "
                             "shoulders and triggers) grab, translate, rotate and zoom what it points at")),
           "the hands are the headset's controllers (the right one's aim is the hand)");
    last(d.add_option("--can", o.can_device,
                      "A CAN device described in JSON (docs/DEVICES.md): its interface, DBC and mapping"));
    last(d.add_option("--can-log", o.can_log,
                      "With --can: play this candump log on the device's interface instead of the live bus"));
    f.tracker_transform = last(d.add_option("--tracker-transform", o.tracker_transform,
                                            "TX,TY,TZ,QX,QY,QZ,QW: where a network tracker's (VRPN, DTrack) space "
                                            "sits in tracking space (metres, then a unit quaternion): its poses p "
                                            "become R p + t (default: the --display file's)"));
    not_xr(f.tracker_transform, "the head and hands are the headset's");
    last(d.add_option("--controller-map", o.controller_map,
                      "FILE.json: which gamepad control each of a network controller's buttons and analog "
                      "channels is (docs/FORMATS.md); without it they are numbered"));
    auto* size = last(d.add_option("--size", f.size, "Each eye's image, WxH pixels (default 960x540)"));
    not_xr(size, "each eye renders at the runtime's recommended size");
    f.not_with_display = {stereo_mode, size, screen};
    f.numbers.whole(d, "--frames", o.frames, 0, kMaxFrames,
                    "Frames to run (headless default 180; window: until closed)");
    not_xr(f.numbers.number(d, "--rate", o.rate_hz, kRateRange, "Display rate, Hz"),
           "the runtime paces the frames (xrWaitFrame)");
    f.update_rate = f.numbers.number(d, "--update-rate", o.update_rate_hz, kUpdateRateRange,
                                     "Fixed update rate, Hz (given: at most 12 times --rate)");
    auto* hl = d.add_flag("--headless", f.headless, "Render offscreen through EGL, write PNG frames");
    auto* wn = d.add_flag("--window", f.window, "Open a window (needs a display)");
    hl->excludes(wn);
    last(d.add_option("--out", o.out_dir, "Output folder (default vergence-out/" + name + ")"));
    last(d.add_option("--fog", o.fog, "The scene's fog: none, linear, exp or exp2 (F cycles them in a window)")
             ->check(CLI::IsMember({"none", "linear", "exp", "exp2"})));
    last(d.add_option(
        "--audio", o.audio,
        "Render the scene's sounds (spatial, heard from the centre eye) into this WAV file, in step with the frames"));
    d.add_flag("--collide", o.collide, "The viewer (a capsule) stops at what it flies into and slides along it");
    not_xr(d.add_flag("--auto-parallax", o.auto_parallax, "Scale the eye separation to fit the parallax budget"),
           kRuntimeEyes);
    d.add_flag("--save-eyes", o.save_eyes, "Also write each eye's image (left_N.png, right_N.png)");
    d.add_flag("--late-latch", o.late_latch,
               "Latch the head pose again just before the draw (the devices read once more), not only "
               "at the frame's start: the pose drawn is nearer its display time");
    d.add_flag("--vsync", o.vsync,
               "In a window, swap at the display's vertical blank (swap interval 1; the loop still paces to its "
               "display slots)");
    d.add_flag("--two-pass", f.two_pass,
               "Draw each eye in a pass of its own (by default both eyes are drawn in one pass, each object "
               "instanced twice into a two-layer target, where the OpenGL context can: the same pixels)");
    d.add_flag("--no-frames", f.no_frames, "Do not write PNG frames (hashes and stats.json still are)");
    f.numbers.whole(d, "--render-every", o.render_every, 1, kMaxFrames,
                    "Draw only every Nth frame (frames 0, N, 2N, ...); the others run the devices, the loop and the "
                    "rig but draw nothing (frame hash 0, no PNG)");
    not_xr(d.add_flag("--no-render", f.no_render,
                      "Run the devices, the frame loop and the rig without drawing (no OpenGL; frame hashes are 0)"),
           "a headset needs frames");
    not_xr(last(d.add_option("--clock", f.clock, "virtual (headless default) or steady (window default)")),
           "an OpenXR run lives on the runtime's clock (CLOCK_MONOTONIC)");
}

Status finish_run_options(RunOptions& o, const RunFlags& f, bool update_rate_typed) {
    if (auto s = f.numbers.check(); !s) return s;
    if (o.xr)
        for (const auto& [option, why] : f.not_with_xr)
            if (option->count() > 0) return Error{option->get_name() + " does not go with --xr: " + why};
    // Refused only beyond 1, so that a script may give --render-every 1 to any run.
    if (o.render_every > 1 && (o.xr || f.no_render))
        return Error{"--render-every " + std::to_string(o.render_every) + " does not go with " +
                     (o.xr ? "--xr: a headset needs a frame drawn for every display period"
                           : "--no-render: nothing is drawn anyway (every frame's hash is 0)")};
    if (auto s = apply_display_file(o, f); !s) return s;
    if (o.late_latch && o.cluster)
        return Error{"--late-latch does not go with --cluster: the ranks update from the frame's start"};
    if (o.late_latch && o.xr) return Error{"--late-latch does not go with --xr: the runtime predicts the pose"};
    auto m = parse_mode(f.mode);
    if (!m) return m.error();
    o.mode = *m;
    if (!f.size.empty()) {
        auto s = parse_size("--size", f.size);
        if (!s) return s.error();
        o.size = *s;
    }
    if (!f.screen.empty()) {
        auto s = parse_numbers<3>("--screen", f.screen, kScreenComponents);
        if (!s) return s.error();
        o.screen = *s;
    }
    if (update_rate_typed && o.update_rate_hz > kMaxStepsPerFrame * o.rate_hz) {
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "--update-rate %g with --rate %g: at most %d fixed updates run per frame, so the update rate "
                      "may be at most %g Hz; give --update-rate %g or less, or --rate %g or more (or leave "
                      "--update-rate out: the loop then drops the steps beyond %d a frame and counts them)",
                      o.update_rate_hz, o.rate_hz, kMaxStepsPerFrame, kMaxStepsPerFrame * o.rate_hz,
                      kMaxStepsPerFrame * o.rate_hz, o.update_rate_hz / kMaxStepsPerFrame, kMaxStepsPerFrame);
        return Error{buf};
    }
    if (!o.can_log.empty() && o.can_device.empty()) return Error{"--can-log needs --can (the device the log is for)"};
    if (!o.tracker_transform.empty())
        if (auto t = parse_tracker_transform(o.tracker_transform); !t) return t.error();
    if (!o.controller_map.empty() && !net_spec(o.controller))
        return Error{"--controller-map is for a network controller (--controller vrpn:... or dtrack:...)"};
    o.write_frames = !f.no_frames && !f.no_render;
    if (o.xr) o.mode = stereo::OutputMode::side_by_side;  // how a headset run's frames are kept
    if (o.room) {  // the first screen's, for what names one mode and size (stats.json's run)
        o.mode = o.room->screens.front().mode;
        o.size = o.room->screens.front().size;
    }
    o.render = !f.no_render;
    o.single_pass = !f.two_pass;
    o.display = f.headless ? DisplayKind::headless : (f.window ? DisplayKind::window : DisplayKind::automatic);
    if (f.clock == "virtual") o.clock = ClockKind::virtual_clock;
    else if (f.clock == "steady") o.clock = ClockKind::steady;
    else if (!f.clock.empty()) return Error{"--clock " + f.clock + ": choose virtual or steady"};
    return {};
}

Result<RunOptions> parse_run_words(std::vector<std::string> words, const std::string& context,
                                   const std::vector<std::string>& typed, const std::function<void(CLI::App&)>& extra,
                                   const std::function<Status()>& check) {
    RunOptions o;
    RunFlags f;
    CLI::App d{"run"};
    add_run_options(d, o, f);
    if (extra) extra(d);
    std::vector<std::string> reversed(words.rbegin(), words.rend());  // CLI11 takes them last first
    try {
        d.parse(reversed);
    } catch (const CLI::ParseError& e) {
        return Error{context + ": " + one_line(e.what())};
    }
    if (check)
        if (auto s = check(); !s) return Error{context + ": " + s.error().message};
    if (auto s = finish_run_options(o, f, names_flag(typed, "--update-rate")); !s)
        return Error{context + ": " + s.error().message};
    return o;
}

}  // namespace vergence::application
