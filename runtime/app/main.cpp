// The vergence command line: demo, rig, record, replay, devices. Bad input prints one line
// on stderr and exits 2.
#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "base/version.h"
#include "devices/record/session.h"
#include "runtime/app/can_decode.h"
#include "runtime/app/hid_decode.h"
#include "runtime/app/options.h"

namespace {

using namespace vergence;

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

// The demo's flags as typed, before they are checked.
struct DemoFlags {
    std::string mode = "anaglyph", size, screen, clock;
    bool list = false, headless = false, window = false, no_frames = false, no_render = false;
};

// Registers the demo flags on a command (demo itself, and the demo command of record and
// replay). A flag given twice takes the last value, so that replay can override what a
// session recorded.
void add_demo_options(CLI::App& d, app::DemoOptions& demo, DemoFlags& f) {
    auto last = [](CLI::Option* o) { o->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); };
    d.add_option("scene", demo.scene, "Scene to show (vergence demo --list)");
    d.add_flag("--list", f.list, "List the demo scenes");
    last(d.add_option("--stereo", f.mode, "Output mode: " + stereo::output_mode_list())->capture_default_str());
    last(d.add_option("--ipd", demo.ipd_mm, "Interpupillary distance, mm")->capture_default_str());
    last(d.add_option("--convergence", demo.convergence_m, "Zero-parallax distance from the eyes, m (default: the screen)"));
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
    last(d.add_option("--frames", demo.frames, "Frames to run (headless default 180; window: until closed)"));
    last(d.add_option("--rate", demo.rate_hz, "Display rate, Hz")->capture_default_str());
    last(d.add_option("--update-rate", demo.update_rate_hz, "Fixed update rate, Hz")->capture_default_str());
    auto* hl = d.add_flag("--headless", f.headless, "Render offscreen through EGL, write PNG frames");
    auto* wn = d.add_flag("--window", f.window, "Open a window (needs a display)");
    hl->excludes(wn);
    last(d.add_option("--out", demo.out_dir, "Output folder (default vergence-out/<scene>)"));
    last(d.add_option("--particles", demo.particles, "demo sparkler: about N sparks alive (default 2000)"));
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
Status finish_demo_options(app::DemoOptions& demo, const DemoFlags& f, const CLI::App& d) {
    auto m = app::parse_mode(f.mode);
    if (!m) return m.error();
    demo.mode = *m;
    if (!f.size.empty()) {
        auto s = app::parse_size("--size", f.size);
        if (!s) return s.error();
        demo.size = *s;
    }
    if (!f.screen.empty()) {
        auto s = app::parse_numbers<3>("--screen", f.screen);
        if (!s) return s.error();
        if (!((*s)[0] > 0 && (*s)[1] > 0 && (*s)[2] > 0))
            return Error{"--screen " + f.screen + ": width, height and distance must be positive"};
        demo.screen = *s;
    }
    if (!(demo.ipd_mm >= 0 && demo.ipd_mm <= 200)) return Error{"--ipd must be between 0 and 200 mm"};
    if (demo.convergence_m && !(*demo.convergence_m > 0))
        return Error{"--convergence must be a positive distance in metres"};
    if (!(demo.rate_hz > 0 && demo.rate_hz <= 1000)) return Error{"--rate must be in (0, 1000] Hz"};
    if (!(demo.update_rate_hz > 0 && demo.update_rate_hz <= 10000))
        return Error{"--update-rate must be in (0, 10000] Hz"};
    if (d.count("--frames") && demo.frames < 0) return Error{"--frames must be 0 or more"};
    if (!demo.can_log.empty() && demo.can_device.empty()) return Error{"--can-log needs --can (the device the log is for)"};
    demo.write_frames = !f.no_frames && !f.no_render;
    demo.render = !f.no_render;
    demo.display = f.headless ? app::Display::headless : (f.window ? app::Display::window : app::Display::automatic);
    if (f.clock == "virtual") demo.clock = app::ClockKind::virtual_clock;
    else if (f.clock == "steady") demo.clock = app::ClockKind::steady;
    else if (!f.clock.empty()) return Error{"--clock " + f.clock + ": choose virtual or steady"};
    return {};
}

// Parses a demo command given as words ("demo", "helicopter", "--size", ...).
Result<app::DemoOptions> parse_demo_command(std::vector<std::string> words, const std::string& context) {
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
    if (auto s = finish_demo_options(demo, f, d); !s) return s.error();
    return demo;
}

int frames_for(double duration_s, double rate_hz) { return static_cast<int>(std::ceil(duration_s * rate_hz)); }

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
    auto* r = cli.add_subcommand("rig", "Print the stereo rig's eyes for one head position");
    r->add_flag("--json", rig.json, "Print JSON");
    r->add_option("--ipd", rig.ipd_mm, "Interpupillary distance, mm")->capture_default_str();
    auto* rs = r->add_option("--screen", rig_screen, "Screen W,H,D (default 0.6,0.3375,0.65)");
    r->add_option("--head", rig_head, "Head position X,Y,Z in metres (default 0,0,D)");
    r->add_option("--convergence", rig.convergence_m, "Zero-parallax distance from the eyes, m");
    r->add_option("--near", rig.near_m, "Near clip distance, m")->capture_default_str();
    r->add_option("--far", rig.far_m, "Far clip distance, m")->capture_default_str();
    auto* rh = r->add_flag("--hmd", rig.hmd, "A head-mounted display instead of a screen");
    auto* rf = r->add_option("--fov", rig_fov, "HMD field of view L,R,U,D in degrees (left, down negative)");
    rh->excludes(rs);
    rf->needs(rh);

    // ---- record ----
    std::string record_out;
    double record_duration = 0;
    std::vector<std::string> record_command;
    auto* rec = cli.add_subcommand("record", "Record every device's stream while a demo runs: record --out DIR -- demo ...");
    rec->add_option("--out", record_out, "Session folder to write")->required();
    rec->add_option("--duration", record_duration, "Seconds to record (sets the demo's --frames)");
    rec->add_option("command", record_command, "The demo command after --: demo <scene> [demo flags]")->required();

    // ---- replay ----
    std::string replay_dir, check_file, expected_out;
    double speed = 1.0;
    bool max_speed = false;
    auto* rp = cli.add_subcommand("replay", "Replay a recorded session through the same drivers: replay DIR [demo flags]");
    rp->add_option("session", replay_dir, "The session folder")->required();
    auto* sp = rp->add_option("--speed", speed, "Replay at this many times real time (default 1)");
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
    hd->add_option("--device", hid_decode.device, "Which device (its D: number) of a recording with several");

    // ---- can-decode ----
    app::CanDecodeOptions can_decode;
    auto* cd = cli.add_subcommand("can-decode", "Decode CAN frames from a candump log or a live interface through a DBC");
    cd->add_option("--dbc", can_decode.dbc, "The DBC file that says what the frames mean (without it: the frames only)");
    auto* cd_log = cd->add_option("--log", can_decode.log, "A candump -l log (- for standard input; the default)");
    cd->add_option("--iface", can_decode.iface, "A live SocketCAN interface (vcan0, can0)")->excludes(cd_log);
    cd->add_flag("--json", can_decode.json, "One JSON object per frame (docs/FORMATS.md)");
    cd->add_option("--count", can_decode.count, "Live: stop after this many frames");

    // ---- skin ----
    app::SkinOptions skin;
    auto* sk = cli.add_subcommand("skin", "Print a glTF model's CPU-skinned meshes at a time");
    sk->add_option("--model", skin.model, "A glTF 2.0 file (.gltf or .glb)")->required();
    sk->add_option("--clip", skin.clip, "The animation (default: the model's first)");
    sk->add_option("--time", skin.time_s, "Seconds into the clip")->required();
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
    pk->add_option("--time", pick.time_s, "Seconds into the scene or clip")->capture_default_str();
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
        if (auto s = finish_demo_options(demo, demo_flags, *d); !s) return app::fail(s.error().message);
        return app::run_demo(demo);
    }
    if (*r) {
        if (!rig_screen.empty()) {
            auto s = app::parse_numbers<3>("--screen", rig_screen);
            if (!s) return app::fail(s.error().message);
            rig.screen = *s;
        }
        if (!rig_head.empty()) {
            auto s = app::parse_numbers<3>("--head", rig_head);
            if (!s) return app::fail(s.error().message);
            rig.head = *s;
        }
        if (!rig_fov.empty()) {
            auto s = app::parse_numbers<4>("--fov", rig_fov);
            if (!s) return app::fail(s.error().message);
            rig.fov_deg = *s;
        }
        return app::run_rig(rig);
    }
    if (*rec) {
        if (rec->count("--duration") && !(record_duration > 0)) return app::fail("--duration must be positive");
        auto parsed = parse_demo_command(record_command, "record");
        if (!parsed) return app::fail(parsed.error().message);
        if (rec->count("--duration")) {
            parsed->frames = frames_for(record_duration, parsed->rate_hz);
            record_command.push_back("--frames");
            record_command.push_back(std::to_string(parsed->frames));
        }
        auto prepared = app::prepare_session_dir(record_out);
        if (!prepared) return app::fail(prepared.error().message);
        parsed->record_dir = *prepared;
        if (!parsed->can_device.empty()) {
            // The session keeps its own copy of the CAN description and DBC, so it replays
            // wherever it goes; the recorded command names the copy.
            auto copy = app::copy_can_device(parsed->can_device, *prepared);
            if (!copy) return app::fail(copy.error().message);
            for (std::size_t i = 0; i + 1 < record_command.size(); ++i)
                if (record_command[i] == "--can") record_command[i + 1] = *copy;
        }
        parsed->command = record_command;
        return app::run_demo(*parsed);
    }
    if (*rp) {
        auto session = devices::record::read_session(replay_dir);
        if (!session) return app::fail(session.error().message);
        std::vector<std::string> words = session->demo;
        if (words.empty()) words = {"demo", "helicopter"};
        for (const std::string& extra : rp->remaining()) words.push_back(extra);
        auto parsed = parse_demo_command(words, "replay");
        if (!parsed) return app::fail(parsed.error().message);
        parsed->replay_dir = replay_dir;
        // A session's CAN description lives in the session folder.
        if (!parsed->can_device.empty() && parsed->can_device.find('/') == std::string::npos)
            parsed->can_device = replay_dir + "/" + parsed->can_device;
        parsed->replay_speed = max_speed ? 0.0 : speed;
        if (!(speed > 0)) return app::fail("--speed must be positive (or use --max-speed)");
        parsed->check_expected = check_file;
        parsed->write_expected = expected_out;
        if (parsed->frames < 0 && session->duration_s > 0)
            parsed->frames = frames_for(session->duration_s, parsed->rate_hz);
        return app::run_demo(*parsed);
    }
    if (*dv) {
        if (!dev_session.empty()) dev_opts.tracker = "replay:" + dev_session;
        return app::run_devices(dev_opts, devices_json, devices_hid, devices_usb);
    }
    if (*hd) return app::run_hid_decode(hid_decode);
    if (*cd) return app::run_can_decode(can_decode);
    if (*sk) return app::run_skin(skin);
    if (*pk) return app::run_pick(pick);
    return app::fail("a command is needed: demo, rig, record, replay, devices, hid-decode, can-decode, skin or pick (see vergence --help)");
}
