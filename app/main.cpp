// The vergence command line: demo, rig, record, replay, devices. Bad input prints one line
// on stderr and exits 2.
#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>

#include "base/version.h"
#include "devices/record/session.h"
#include "app/can_decode.h"
#include "app/demo_devices.h"
#include "app/hid_decode.h"
#include "app/options.h"
#include "runtime/frame_loop.h"

namespace {

using namespace vergence;

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

// Numeric flags are taken as text and converted after the parse by the one check in
// options.h (parse_number, parse_whole_number): finite, in range, and an error that repeats
// the flag and what was typed. (CLI11's own conversion lets NaN through range checks and
// turns "-5" for an unsigned flag into 18446744073709551611.)
class NumericFlags {
public:
    CLI::Option* number(CLI::App& app, const std::string& flag, double& target, app::NumberRange range,
                        const std::string& help) {
        return add(app, flag, help, "NUMBER", format(target), [&target, range](const std::string& f, const std::string& t) -> Status {
            auto v = app::parse_number(f, t, range);
            if (!v) return v.error();
            target = *v;
            return {};
        });
    }
    CLI::Option* number(CLI::App& app, const std::string& flag, std::optional<double>& target, app::NumberRange range,
                        const std::string& help) {
        return add(app, flag, help, "NUMBER", "", [&target, range](const std::string& f, const std::string& t) -> Status {
            auto v = app::parse_number(f, t, range);
            if (!v) return v.error();
            target = *v;
            return {};
        });
    }
    template <class Int>
    CLI::Option* whole(CLI::App& app, const std::string& flag, Int& target, std::int64_t min, std::int64_t max,
                       const std::string& help) {
        return add(app, flag, help, "INT", "", [&target, min, max](const std::string& f, const std::string& t) -> Status {
            auto v = app::parse_whole_number(f, t, min, max);
            if (!v) return v.error();
            target = static_cast<Int>(*v);
            return {};
        });
    }
    // Converts every flag that was given; the first error.
    Status check() const {
        for (const Entry& e : entries_)
            if (e.option->count())
                if (auto s = e.store(e.flag, e.text); !s) return s;
        return {};
    }

private:
    struct Entry {
        std::string flag, text;
        CLI::Option* option = nullptr;
        std::function<Status(const std::string&, const std::string&)> store;
    };
    static std::string format(double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v);
        return buf;
    }
    CLI::Option* add(CLI::App& app, const std::string& flag, const std::string& help, const std::string& type,
                     const std::string& shown, std::function<Status(const std::string&, const std::string&)> store) {
        Entry& e = entries_.emplace_back();
        e.flag = flag;
        e.store = std::move(store);
        // A flag given twice takes the last value, so that replay can override what a
        // session recorded.
        e.option = app.add_option(flag, e.text, help)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)->type_name(type);
        if (!shown.empty()) e.option->default_str(shown);
        return e.option;
    }
    std::deque<Entry> entries_;  // CLI11 writes into each entry's text: addresses stay put
};

// Lengths, distances and rates the flags accept.
constexpr app::NumberRange kIpdRange{0, 200, "mm"};
constexpr app::NumberRange kConvergenceRange{0.01, 10000, "m"};
constexpr app::NumberRange kScreenSideRange{0.01, 100, "m"};
constexpr std::array<app::NumberComponent, 3> kScreenComponents{
    {{"W", kScreenSideRange}, {"H", kScreenSideRange}, {"D", kScreenSideRange}}};
// Seconds into a scene or clip, either way of 0 (before a clip's first key is its first pose):
// what a nanosecond Time holds.
constexpr app::NumberRange kTimeRange{-9.2e9, 9.2e9, "s"};

// The demo's flags as typed, before they are checked.
struct DemoFlags {
    std::string mode = "anaglyph", size, screen, clock;
    bool list = false, headless = false, window = false, no_frames = false, no_render = false;
    NumericFlags numbers;
    CLI::Option* update_rate = nullptr;
};

// Whether `flag` is among the words typed ("--flag VALUE" or "--flag=VALUE").
bool names_flag(const std::vector<std::string>& words, const std::string& flag) {
    for (const std::string& w : words)
        if (w == flag || w.rfind(flag + "=", 0) == 0) return true;
    return false;
}

// The display rate and the fixed update rate; FrameLoop runs at most max_steps_per_frame
// updates a frame, so a faster update rate drops steps in every frame (and counts them).
constexpr app::NumberRange kRateRange{1, 1000, "Hz"};
constexpr app::NumberRange kUpdateRateRange{1, 10000, "Hz"};
constexpr int kMaxStepsPerFrame = runtime::FrameLoopConfig{}.max_steps_per_frame;

// Registers the demo flags on a command (demo itself, and the demo command of record and
// replay). A flag given twice takes the last value, so that replay can override what a
// session recorded.
void add_demo_options(CLI::App& d, app::DemoOptions& demo, DemoFlags& f) {
    auto last = [](CLI::Option* o) { o->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); };
    d.add_option("scene", demo.scene, "Scene to show (vergence demo --list)");
    d.add_flag("--list", f.list, "List the demo scenes");
    last(d.add_option("--stereo", f.mode, "Output mode: " + stereo::output_mode_list())->capture_default_str());
    f.numbers.number(d, "--ipd", demo.ipd_mm, kIpdRange, "Interpupillary distance, mm");
    f.numbers.number(d, "--convergence", demo.convergence_m, kConvergenceRange,
                     "Zero-parallax distance from the eyes, m (default: the screen)");
    last(d.add_option("--screen", f.screen, "Screen W,H,D: W x H metres, viewer at distance D"));
    last(d.add_option("--tracker", demo.tracker, "Head tracker: sim:still, sim:orbit, sim:wobble, replay:DIR, hid (a HID head tracker), hid:/dev/hidrawN")
             ->capture_default_str());
    last(d.add_option("--controller", demo.controller, "A controller: sim:SCRIPT (simulated, driven by a script), hid (any HID game controller), hid:/dev/hidrawN, usb (a USB pad: the wired Xbox 360 protocol)"));
    last(d.add_option("--hand", demo.hand, "A tracked hand controller: sim:FILE, its path as a TUM trajectory (tracking metres, seconds from the start); it points, and the controller's buttons 5-8 grab, translate, rotate and zoom what it points at"));
    last(d.add_option("--can", demo.can_device, "A CAN device described in JSON (docs/DEVICES.md): its interface, DBC and mapping"));
    last(d.add_option("--can-log", demo.can_log, "With --can: play this candump log on the device's interface instead of the live bus"));
    last(d.add_option("--model", demo.model, "demo gltf: a glTF 2.0 model (.gltf or .glb)"));
    last(d.add_option("--clip", demo.clip, "demo gltf: the animation to play (default: the model's first)"));
    last(d.add_option("--skinning", demo.skinning, "demo gltf: lbs (linear blend, on the GPU) or dqs (dual quaternion, on the CPU)")
             ->check(CLI::IsMember({"lbs", "dqs"})));
    last(d.add_option("--size", f.size, "Each eye's image, WxH pixels (default 960x540)"));
    f.numbers.whole(d, "--frames", demo.frames, 0, app::kMaxFrames, "Frames to run (headless default 180; window: until closed)");
    f.numbers.number(d, "--rate", demo.rate_hz, kRateRange, "Display rate, Hz");
    f.update_rate = f.numbers.number(d, "--update-rate", demo.update_rate_hz, kUpdateRateRange,
                                     "Fixed update rate, Hz (given: at most 12 times --rate)");
    auto* hl = d.add_flag("--headless", f.headless, "Render offscreen through EGL, write PNG frames");
    auto* wn = d.add_flag("--window", f.window, "Open a window (needs a display)");
    hl->excludes(wn);
    last(d.add_option("--out", demo.out_dir, "Output folder (default vergence-out/<scene>)"));
    f.numbers.whole(d, "--particles", demo.particles, 1, 10'000'000, "demo sparkler: about N sparks alive (default 2000)");
    last(d.add_option("--fog", demo.fog, "The scene's fog: none, linear, exp or exp2 (F cycles them in a window)")
             ->check(CLI::IsMember({"none", "linear", "exp", "exp2"})));
    last(d.add_option("--audio", demo.audio, "Render the scene's sounds (spatial, heard from the centre eye) into this WAV file, in step with the frames"));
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
Status finish_demo_options(app::DemoOptions& demo, const DemoFlags& f, bool update_rate_typed) {
    if (auto s = f.numbers.check(); !s) return s;
    auto m = app::parse_mode(f.mode);
    if (!m) return m.error();
    demo.mode = *m;
    if (!f.size.empty()) {
        auto s = app::parse_size("--size", f.size);
        if (!s) return s.error();
        demo.size = *s;
    }
    if (!f.screen.empty()) {
        auto s = app::parse_numbers<3>("--screen", f.screen, kScreenComponents);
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
    if (!demo.can_log.empty() && demo.can_device.empty()) return Error{"--can-log needs --can (the device the log is for)"};
    demo.write_frames = !f.no_frames && !f.no_render;
    demo.render = !f.no_render;
    demo.display = f.headless ? app::Display::headless : (f.window ? app::Display::window : app::Display::automatic);
    if (f.clock == "virtual") demo.clock = app::ClockKind::virtual_clock;
    else if (f.clock == "steady") demo.clock = app::ClockKind::steady;
    else if (!f.clock.empty()) return Error{"--clock " + f.clock + ": choose virtual or steady"};
    return {};
}

// Parses a demo command given as words ("demo", "helicopter", "--size", ...); `typed`: the
// words given on this command line (a replay's come after the recorded ones).
Result<app::DemoOptions> parse_demo_command(std::vector<std::string> words, const std::string& context,
                                            const std::vector<std::string>& typed) {
    if (words.empty() || words.front() != "demo") return Error{context + ": expected a demo command ('demo <scene> ...')"};
    app::DemoOptions demo;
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

}  // namespace

int main(int argc, char** argv) {
    // Frame-sized buffers (ours and llvmpipe's) come from the heap and are reused: glibc
    // would otherwise map fresh pages for each one every frame, and page faults are costly
    // (on this project's virtual machines they cost more than the rendering).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    // Mesa's GL thread takes the driver's work (llvmpipe's vertex stage included) off the
    // frame loop's thread, as a hardware driver's own thread would. The user's setting wins.
    if (!std::getenv("mesa_glthread")) {
        setenv("mesa_glthread", "true", 0);
        // Mesa announces every option set from the environment on stderr; "silent" stops it.
        setenv("MESA_DEBUG", "silent", 0);
    }

    CLI::App cli{"Vergence: stereoscopic VR runtime with real device I/O"};
    cli.set_version_flag("--version", std::string("vergence ") + kVersion);
    cli.require_subcommand(0, 1);

    // ---- demo ----
    app::DemoOptions demo;
    DemoFlags demo_flags;
    auto* d = cli.add_subcommand("demo", "Run a demo scene in stereo, in a window or headless to PNG");
    add_demo_options(*d, demo, demo_flags);

    // ---- rig ----
    app::RigOptions rig;
    std::string rig_screen, rig_head, rig_fov;
    NumericFlags rig_numbers;
    auto* r = cli.add_subcommand("rig", "Print the stereo rig's eyes for one head position");
    r->add_flag("--json", rig.json, "Print JSON");
    rig_numbers.number(*r, "--ipd", rig.ipd_mm, kIpdRange, "Interpupillary distance, mm");
    auto* rs = r->add_option("--screen", rig_screen, "Screen W,H,D (default 0.6,0.3375,0.65)");
    r->add_option("--head", rig_head, "Head position X,Y,Z in metres (default 0,0,D)");
    rig_numbers.number(*r, "--convergence", rig.convergence_m, kConvergenceRange, "Zero-parallax distance from the eyes, m");
    rig_numbers.number(*r, "--near", rig.near_m, {0.001, 1000, "m"}, "Near clip distance, m");
    rig_numbers.number(*r, "--far", rig.far_m, {0.001, 1e6, "m"}, "Far clip distance, m (beyond --near)");
    auto* rh = r->add_flag("--hmd", rig.hmd, "A head-mounted display instead of a screen");
    auto* rf = r->add_option("--fov", rig_fov, "HMD field of view L,R,U,D in degrees (left, down negative)");
    rh->excludes(rs);
    rf->needs(rh);

    // ---- record ----
    std::string record_out;
    std::optional<double> record_duration;
    std::vector<std::string> record_command;
    NumericFlags record_numbers;
    auto* rec = cli.add_subcommand("record", "Record every device's stream while a demo runs: record --out DIR -- demo ...");
    rec->add_option("--out", record_out, "Session folder to write")->required();
    auto* rec_duration = record_numbers.number(*rec, "--duration", record_duration, {0, 1e9, "s", true},
                                               "Seconds to record, rounded up to whole frames (sets the demo's --frames)");
    rec->add_option("command", record_command, "The demo command after --: demo <scene> [demo flags]")->required();

    // ---- replay ----
    std::string replay_dir, check_file, expected_out;
    double speed = 1.0;
    bool max_speed = false;
    NumericFlags replay_numbers;
    auto* rp = cli.add_subcommand("replay", "Replay a recorded session through the same drivers: replay DIR [demo flags]");
    rp->add_option("session", replay_dir, "The session folder")->required();
    auto* sp = replay_numbers.number(*rp, "--speed", speed, {0.01, 1000, "times real time"},
                                     "Replay at this many times real time (default 1)");
    auto* ms = rp->add_flag("--max-speed", max_speed, "Replay as fast as the machine allows");
    sp->excludes(ms);
    rp->add_option("--check", check_file, "Compare each frame's outputs with this file; exit 1 at the first difference");
    rp->add_option("--write-expected", expected_out, "Write each frame's outputs to this file");
    rp->allow_extras();

    // ---- devices ----
    bool devices_json = false;
    app::DemoOptions dev_opts;
    dev_opts.tracker = "sim:still";
    std::string dev_session;
    auto* dv = cli.add_subcommand("devices", "List the devices the hub sees");
    dv->add_flag("--json", devices_json, "Print JSON");
    dv->add_option("--tracker", dev_opts.tracker, "Simulated head tracker (sim:still, sim:orbit, sim:wobble)")
        ->capture_default_str();
    dv->add_option("--controller", dev_opts.controller, "A simulated controller: sim:SCRIPT");
    dv->add_option("--session", dev_session, "A recorded session's devices");
    bool devices_hid = false;
    dv->add_flag("--hid", devices_hid, "List the HID devices (hidraw) and the driver each would get");
    bool devices_usb = false;
    dv->add_flag("--usb", devices_usb, "List the USB interfaces (libusb) and the driver each would get");

    // ---- hid-decode ----
    app::HidDecodeOptions hid_decode;
    auto* hd = cli.add_subcommand("hid-decode",
                                  "Print a HID report descriptor item by item and its report layouts: hid-decode SOURCE");
    hd->add_option("source", hid_decode.source,
                   "A descriptor file (binary or hex bytes), a hid-recorder file, - for standard input, or /dev/hidrawN")
        ->required();
    hd->add_flag("--json", hid_decode.json, "Print the report layouts as JSON (docs/FORMATS.md)");
    hd->add_flag("--events", hid_decode.events,
                 "Decode the input reports too: a recording's E: lines, or a hidraw node's reports as they come");
    NumericFlags hid_decode_numbers;
    hid_decode_numbers.whole(*hd, "--device", hid_decode.device, 0, std::numeric_limits<int>::max(),
                             "Which device (its D: number) of a recording with several");

    // ---- can-decode ----
    app::CanDecodeOptions can_decode;
    auto* cd = cli.add_subcommand("can-decode", "Decode CAN frames from a candump log or a live interface through a DBC");
    cd->add_option("--dbc", can_decode.dbc, "The DBC file that says what the frames mean (without it: the frames only)");
    auto* cd_log = cd->add_option("--log", can_decode.log, "A candump -l log (- for standard input; the default)");
    cd->add_option("--iface", can_decode.iface, "A live SocketCAN interface (vcan0, can0)")->excludes(cd_log);
    cd->add_flag("--json", can_decode.json, "One JSON object per frame (docs/FORMATS.md)");
    NumericFlags can_decode_numbers;
    can_decode_numbers.whole(*cd, "--count", can_decode.count, 0, std::numeric_limits<long long>::max(),
                             "Stop after this many frames (of a log or live)");

    // ---- skin ----
    app::SkinOptions skin;
    auto* sk = cli.add_subcommand("skin", "Print a glTF model's CPU-skinned meshes at a time");
    sk->add_option("--model", skin.model, "A glTF 2.0 file (.gltf or .glb)")->required();
    sk->add_option("--clip", skin.clip, "The animation (default: the model's first)");
    NumericFlags skin_numbers;
    skin_numbers.number(*sk, "--time", skin.time_s, kTimeRange, "Seconds into the clip")->required();
    sk->add_option("--method", skin.method, "lbs (linear blend) or dqs (dual quaternion)")
        ->check(CLI::IsMember({"lbs", "dqs"}))
        ->capture_default_str();
    sk->add_flag("--json", skin.json, "Print {\"meshes\": [{\"name\", \"positions\", \"normals\"}]}");

    // ---- pick ----
    app::PickOptions pick;
    auto* pk = cli.add_subcommand("pick", "Cast one ray into a demo scene or a glTF model and print the hits");
    pk->add_option("scene", pick.scene, "A demo scene (vergence demo --list)");
    pk->add_option("--model", pick.model, "A glTF 2.0 model instead of a scene");
    pk->add_option("--clip", pick.clip, "The model's animation (default: its first)");
    NumericFlags pick_numbers;
    pick_numbers.number(*pk, "--time", pick.time_s, kTimeRange, "Seconds into the scene or clip");
    pk->add_option("--ray", pick.ray, "OX,OY,OZ,DX,DY,DZ in world coordinates")->required();
    pk->add_flag("--all", pick.all, "Every hit, nearest first (default: the nearest)");
    pk->add_flag("--both-sides", pick.both_sides, "Hit single-sided faces from behind too");
    pk->add_flag("--json", pick.json, "Print {\"hits\": [{\"node\", \"distance\", \"point\", \"normal\", \"triangle\"}]}");

    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return cli.exit(e);  // --help, --version
        return app::fail(one_line(e.what()) + " (see vergence --help)");
    }

    if (*d) {
        if (demo_flags.list) {
            app::list_demos();
            return 0;
        }
        if (auto s = finish_demo_options(demo, demo_flags, demo_flags.update_rate->count() > 0); !s)
            return app::fail(s.error().message);
        return app::run_demo(demo);
    }
    if (*r) {
        if (auto s = rig_numbers.check(); !s) return app::fail(s.error().message);
        if (!rig_screen.empty()) {
            auto s = app::parse_numbers<3>("--screen", rig_screen, kScreenComponents);
            if (!s) return app::fail(s.error().message);
            rig.screen = *s;
        }
        if (!rig_head.empty()) {
            constexpr app::NumberRange kPlace{-1000, 1000, "m"};
            auto s = app::parse_numbers<3>("--head", rig_head, {{{"X", kPlace}, {"Y", kPlace}, {"Z", kPlace}}});
            if (!s) return app::fail(s.error().message);
            rig.head = *s;
        }
        if (!rig_fov.empty()) {
            constexpr app::NumberRange kAngle{-90, 90, "degrees"};
            auto s = app::parse_numbers<4>("--fov", rig_fov, {{{"L", kAngle}, {"R", kAngle}, {"U", kAngle}, {"D", kAngle}}});
            if (!s) return app::fail(s.error().message);
            rig.fov_deg = *s;
        }
        return app::run_rig(rig);
    }
    if (*rec) {
        if (auto s = record_numbers.check(); !s) return app::fail(s.error().message);
        auto parsed = parse_demo_command(record_command, "record", record_command);
        if (!parsed) return app::fail(parsed.error().message);
        if (record_duration) {
            auto frames = app::frames_for_duration("record --duration " + rec_duration->as<std::string>(),
                                                   *record_duration, parsed->rate_hz);
            if (!frames) return app::fail(frames.error().message);
            parsed->frames = *frames;
            record_command.push_back("--frames");
            record_command.push_back(std::to_string(parsed->frames));
        }
        // run_demo checks the session folder, and touches an earlier session there only when
        // the recording starts.
        parsed->record_dir = record_out;
        if (!parsed->can_device.empty()) {
            // The session keeps its own copy of the CAN description and DBC, so it replays
            // wherever it goes; the recorded command names the copy.
            for (std::size_t i = 0; i < record_command.size(); ++i) {
                if (record_command[i] == "--can" && i + 1 < record_command.size()) record_command[i + 1] = app::kSessionCanDevice;
                else if (record_command[i].rfind("--can=", 0) == 0) record_command[i] = std::string("--can=") + app::kSessionCanDevice;
            }
        }
        parsed->command = record_command;
        return app::run_demo(*parsed);
    }
    if (*rp) {
        if (auto s = replay_numbers.check(); !s) return app::fail(s.error().message);
        if (auto s = app::check_session_folder("replay " + replay_dir, replay_dir); !s) return app::fail(s.error().message);
        auto session = devices::record::read_session(replay_dir);
        if (!session) return app::fail(session.error().message);
        std::vector<std::string> words = session->demo;
        if (words.empty()) words = {"demo", "helicopter"};
        const std::vector<std::string> typed = rp->remaining();
        words.insert(words.end(), typed.begin(), typed.end());
        auto parsed = parse_demo_command(words, "replay", typed);
        if (!parsed) return app::fail(parsed.error().message);
        parsed->replay_dir = replay_dir;
        // A session's CAN description lives in the session folder.
        if (!parsed->can_device.empty() && parsed->can_device.find('/') == std::string::npos)
            parsed->can_device = replay_dir + "/" + parsed->can_device;
        parsed->replay_speed = max_speed ? 0.0 : speed;
        parsed->check_expected = check_file;
        parsed->write_expected = expected_out;
        // A replay runs to the session's end at its own --rate (run_demo), whatever frame count
        // the recorded command had at the recorded rate; --frames given to replay bounds it.
        // A session from before sessions kept their frame count (none, but a duration_s)
        // replays its command's frames.
        if (!names_flag(typed, "--frames") && (session->frames > 0 || !session->finished())) {
            parsed->frames = 0;
        } else if (parsed->frames < 0 && session->duration_s > 0) {
            char duration[32];
            std::snprintf(duration, sizeof duration, "%g", session->duration_s);
            auto frames = app::frames_for_duration(replay_dir + "/session.json: duration_s " + duration,
                                                   session->duration_s, parsed->rate_hz);
            if (!frames) return app::fail(frames.error().message);
            parsed->frames = *frames;
        }
        return app::run_demo(*parsed);
    }
    if (*dv) {
        if (!dev_session.empty()) {
            if (auto s = app::check_session_folder("--session " + dev_session, dev_session); !s)
                return app::fail(s.error().message);
            dev_opts.tracker = "replay:" + dev_session;
        }
        return app::run_devices(dev_opts, devices_json, devices_hid, devices_usb);
    }
    for (const auto& [command, numbers] : {std::pair{hd, &hid_decode_numbers}, std::pair{cd, &can_decode_numbers},
                                           std::pair{sk, &skin_numbers}, std::pair{pk, &pick_numbers}})
        if (*command)
            if (auto s = numbers->check(); !s) return app::fail(s.error().message);
    if (*hd) return app::run_hid_decode(hid_decode);
    if (*cd) return app::run_can_decode(can_decode);
    if (*sk) return app::run_skin(skin);
    if (*pk) return app::run_pick(pick);
    return app::fail("a command is needed: demo, rig, record, replay, devices, hid-decode, can-decode, skin or pick (see vergence --help)");
}
