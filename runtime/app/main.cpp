// The vergence command line: demo, rig. Bad input prints one line on stderr and exits 2.
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

#include "base/version.h"
#include "runtime/app/options.h"

namespace {

using namespace vergence;

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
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
    std::string mode = "anaglyph", size, screen, display_headless;
    bool list = false, headless = false, window = false;
    std::string clock;
    auto* d = cli.add_subcommand("demo", "Run a demo scene in stereo, in a window or headless to PNG");
    d->add_option("scene", demo.scene, "Scene to show (vergence demo --list)");
    d->add_flag("--list", list, "List the demo scenes");
    d->add_option("--stereo", mode, "Output mode: " + stereo::output_mode_list())->capture_default_str();
    d->add_option("--ipd", demo.ipd_mm, "Interpupillary distance, mm")->capture_default_str();
    d->add_option("--convergence", demo.convergence_m,
                  "Zero-parallax distance from the eyes, m (default: the screen)");
    d->add_option("--screen", screen, "Screen W,H,D: W x H metres, viewer at distance D");
    d->add_option("--tracker", demo.tracker, "Head tracker: sim:still, sim:orbit, sim:wobble")
        ->capture_default_str();
    d->add_option("--size", size, "Each eye's image, WxH pixels (default 960x540)");
    d->add_option("--frames", demo.frames, "Frames to run (headless default 180; window: until closed)");
    d->add_option("--rate", demo.rate_hz, "Display rate, Hz")->capture_default_str();
    d->add_option("--update-rate", demo.update_rate_hz, "Fixed update rate, Hz")->capture_default_str();
    auto* hl = d->add_flag("--headless", headless, "Render offscreen through EGL, write PNG frames");
    auto* wn = d->add_flag("--window", window, "Open a window (needs a display)");
    hl->excludes(wn);
    d->add_option("--out", demo.out_dir, "Output folder (default vergence-out/<scene>)");
    d->add_flag("--auto-parallax", demo.auto_parallax, "Scale the eye separation to fit the parallax budget");
    d->add_flag("--save-eyes", demo.save_eyes, "Also write each eye's image (left_N.png, right_N.png)");
    bool no_frames = false;
    d->add_flag("--no-frames", no_frames, "Do not write PNG frames (hashes and stats.json still are)");
    d->add_option("--clock", clock, "virtual (headless default) or steady (window default)");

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

    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return cli.exit(e);  // --help, --version
        return app::fail(one_line(e.what()) + " (see vergence --help)");
    }

    if (*d) {
        if (list) {
            app::list_demos();
            return 0;
        }
        auto m = app::parse_mode(mode);
        if (!m) return app::fail(m.error().message);
        demo.mode = *m;
        if (!size.empty()) {
            auto s = app::parse_size("--size", size);
            if (!s) return app::fail(s.error().message);
            demo.size = *s;
        }
        if (!screen.empty()) {
            auto s = app::parse_numbers<3>("--screen", screen);
            if (!s) return app::fail(s.error().message);
            if (!((*s)[0] > 0 && (*s)[1] > 0 && (*s)[2] > 0))
                return app::fail("--screen " + screen + ": width, height and distance must be positive");
            demo.screen = *s;
        }
        if (!(demo.ipd_mm >= 0 && demo.ipd_mm <= 200))
            return app::fail("--ipd must be between 0 and 200 mm");
        if (demo.convergence_m && !(*demo.convergence_m > 0))
            return app::fail("--convergence must be a positive distance in metres");
        if (!(demo.rate_hz > 0 && demo.rate_hz <= 1000)) return app::fail("--rate must be in (0, 1000] Hz");
        if (!(demo.update_rate_hz > 0 && demo.update_rate_hz <= 10000))
            return app::fail("--update-rate must be in (0, 10000] Hz");
        if (d->count("--frames") && demo.frames < 0) return app::fail("--frames must be 0 or more");
        demo.write_frames = !no_frames;
        demo.display = headless ? app::Display::headless
                                : (window ? app::Display::window : app::Display::automatic);
        if (clock == "virtual") demo.clock = app::ClockKind::virtual_clock;
        else if (clock == "steady") demo.clock = app::ClockKind::steady;
        else if (!clock.empty()) return app::fail("--clock " + clock + ": choose virtual or steady");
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
    return app::fail("a command is needed: demo or rig (see vergence --help)");
}
