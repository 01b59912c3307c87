// An application's run (a program's own, `vergence demo`'s, and record and replay, which are
// runs too): the options checked against each other and every file the run touches checked
// before anything runs; the clocks, the devices, the application's scene, the display and the
// renderer; the frame loop over an AppClient; then what the run writes at its end (stats.json,
// the audio, the expected outputs, the summary, a replay's check).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "application/app_client.h"
#include "application/cluster_run.h"
#include "application/display_file.h"
#include "application/expected.h"
#include "application/options.h"
#include "application/output_dir.h"
#include "application/run_context.h"
#include "application/run_devices.h"
#include "application/run_options.h"
#include "application/signal_block.h"
#include "application/stats_report.h"
#include "base/clock.h"
#include "base/stop_request.h"
#include "runtime/cluster/cluster.h"
#include "runtime/display/headless_display.h"
#include "runtime/display/multi_screen_display.h"
#include "runtime/display/window_display.h"
#include "runtime/display/xr_display.h"
#include "runtime/frame_loop.h"
#include "runtime/render/renderer.h"
#include "stereo/rig.h"

namespace vergence::application {
namespace {

using stereo::OutputMode;

constexpr std::int64_t kDefaultHeadlessFrames = 180;

// The physical set-up: a screen W x H at distance D; by default 0.6 m wide with the eye
// images' aspect, 0.65 m away.
std::array<double, 3> run_screen(const RunOptions& o) {
    std::array<double, 3> screen = o.screen.value_or(
        std::array<double, 3>{kDefaultScreen[0], kDefaultScreen[0] * o.size.height / o.size.width, kDefaultScreen[2]});
    if (o.screen &&
        std::abs(screen[0] / screen[1] - double(o.size.width) / o.size.height) > 0.01 * screen[0] / screen[1])
        std::fprintf(stderr,
                     "%s: warning: --size %dx%d does not have the screen's aspect "
                     "(%.3f x %.3f m): pixels will not be square\n",
                     program_name(), o.size.width, o.size.height, screen[0], screen[1]);
    return screen;
}

// The rig: a display file's screens, or the one screen of --screen.
stereo::StereoRig run_rig(const RunOptions& o, const std::array<double, 3>& screen) {
    auto rig =
        o.room ? display_rig(*o.room) : stereo::StereoRig::for_screen(stereo::centred_screen(screen[0], screen[1]));
    rig.set_ipd(o.ipd_mm / 1000.0);
    rig.set_convergence(o.convergence_m);
    rig.set_clip(0.02, 200.0);
    return rig;
}

// Where the head rests and the simulated trackers move: before the screen at its distance, or
// a display file's head (by default a screen distance before its first screen's centre).
ViewerRest viewer_rest(const RunOptions& o, const std::array<double, 3>& screen) {
    ViewerRest r;
    r.head = {0.0, 0.0, screen[2]};
    if (!o.room) return r;
    const stereo::Screen& first = o.room->screens.front().corners;
    r.look_at = first.centre();
    r.axis = first.normal();
    r.head = o.room->head.value_or(first.centre() + kDefaultScreen[2] * first.normal());
    return r;
}

// The display file's screens a node draws (all of them on one machine, node -1), by index.
std::vector<std::size_t> node_screens(const RunOptions& o, int node) {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; o.room && i < o.room->screens.size(); ++i)
        if (node < 0 || o.room->screens[i].node == node) out.push_back(i);
    return out;
}

// Every file and folder the run reads or writes, checked before anything runs, so a bad one
// fails at once and not after the whole run; nothing in them changes until start(). A failure
// before the first frame takes back the folders the run made and leaves what was in them
// before as it was.
struct RunFiles {
    ExpectedOutputs expected;  // --check
    std::optional<SessionFolder> session;
    std::vector<SessionFolder::File> session_files;
    std::optional<OutputDir> out;
    std::vector<OutputDir> screen_out;  // a display file's: OUT/<screen>/ for each screen drawn here
    std::vector<std::size_t> screens;  // which of the file's screens those are
    runtime::cluster::Cluster* cluster = nullptr;  // a cluster's rank
    bool cluster_started = false;  // every rank has said it is ready

    void abandon_out() const {
        for (const OutputDir& d : screen_out) d.abandon();
        if (out) out->abandon();
    }
    bool in_cluster() const { return cluster && cluster->size() > 1; }
    // The error, once the folders are taken back; the exit status. A cluster's rank says who
    // it is. Until the ranks have agreed to start, a failing rank says so at the next agreement
    // (agree()), where every other rank learns of it and ends too (ended_start()); after that
    // a failure ends the job (fail_after_start()).
    int fail_before_run(const std::string& message) const {
        if (in_cluster()) {
            if (cluster_started) fail_after_start(message);
            const int status = fail(cluster->where() + ": " + message);
            cluster->all(false);
            ended_start();
            return status;
        }
        abandon_out();
        if (session) session->abandon();
        return fail(message);
    }
    // Every rank is ready to go on (a cluster's agreement; always, on one machine).
    bool agree() const { return !in_cluster() || cluster->all(true); }
    // Another rank could not start: this one takes back what it made, the room's folder last,
    // once every rank has taken back its own.
    int ended_start() const {
        for (const OutputDir& d : screen_out) d.abandon();
        if (session) session->abandon();
        cluster->barrier();
        if (out) out->abandon();
        return 1;
    }
    [[noreturn]] void fail_after_start(const std::string& message) const {
        abandon_out();
        cluster->abort(message);
    }
};

Status check_run_files(const RunOptions& o, RunFiles& f) {
    if (!o.check_expected.empty()) {
        auto e = read_expected(o.check_expected);
        if (!e) return Error{"--check: " + e.error().message};
        // A headset's replay draws at the recorded views' size, which no flag changes.
        if (o.render && !o.xr)
            if (auto s = check_expected_size(o.check_expected, *e, o.size); !s)
                return Error{"--check: " + s.error().message};
        f.expected = std::move(*e);
    }
    if (!o.write_expected.empty())
        if (auto s = check_expected_output(o.write_expected); !s)
            return Error{"--write-expected: " + s.error().message};
    if (!o.audio.empty())
        if (auto s = check_output_file(o.audio); !s) return Error{"--audio: " + s.error().message};
    // A recording's folder: an earlier session there stays whole until the recording starts.
    if (!o.record_dir.empty()) {
        auto session = SessionFolder::check(o.record_dir);
        if (!session) return session.error();
        f.session = std::move(*session);
        if (!o.can_device.empty()) {
            auto files = session_can_files(o.can_device);
            if (!files) return files.error();
            f.session_files = std::move(*files);
        }
    }
    return {};
}

// The run's timeline: replays run on a virtual clock, paced to --speed (0: as fast as the
// machine allows); headless runs on a virtual one; windows and real devices (hid), which live
// in real time, on the steady clock. The stopwatch times each frame's work.
struct RunClocks {
    RunClocks(const RunOptions& o, bool on_virtual_time)
        : virtual_time(on_virtual_time), paced(0, o.replay_speed > 0 ? o.replay_speed : 1.0),
          timeline(!o.replay_dir.empty() && o.replay_speed > 0 ? static_cast<Clock&>(paced)
                   : on_virtual_time                           ? static_cast<Clock&>(virtual_clock)
                                                               : steady) {}
    bool virtual_time;
    SteadyClock stopwatch;
    VirtualClock virtual_clock{0};
    PacedClock paced;
    SteadyClock steady;
    Clock& timeline;
};

// The run's devices (the hub, its sources, the proxies the application reads); a replay's warnings
// said, and its frame count made the session's length at this rate (`frames`).
Result<RunDevices> open_devices(const RunOptions& o, RunClocks& clocks, Time epoch, const ViewerRest& rest, bool window,
                                std::int64_t& frames) {
    auto devices = [&] {
        const StopSignalsBlocked blocked;  // sources may start threads (libusb's events)
        return make_run_devices(o, clocks.timeline, clocks.virtual_time, epoch, rest);
    }();
    if (!devices || !devices->replay) return devices;
    for (const std::string& w : devices->replay->warnings())
        std::fprintf(stderr, "%s: warning: %s\n", program_name(), w.c_str());
    // A replay of a headset's run runs its recorded frames (XrPacer), not a rate's.
    if (!o.replay_dir.empty() && !o.xr) {
        auto n = replay_frames(*devices->replay, frames, o.rate_hz, o.replay_dir);
        if (!n) return n.error();
        frames = *n;
        if (!window && frames == 0) return Error{"--frames 0 (until closed) needs a window"};
    }
    return devices;
}

// --fog: the scene's fog mode, whatever the application set.
void apply_fog(const RunOptions& o, runtime::Scene& scene) {
    if (o.fog.empty()) return;
    for (int m = 0; m < 4; ++m)
        if (runtime::fog_mode_name(static_cast<runtime::FogMode>(m)) == o.fog)
            scene.fog.mode = static_cast<runtime::FogMode>(m);
}

// The display path (a window, headless, or a headset) and the renderer, the scene's meshes
// and programs prepared. `on_key` receives a window's keys. A replay of a headset's run
// (`xr_replay`) renders headless at the recorded views' size, both eyes side by side as the
// headset run's frames are kept.
struct Drawing {
    std::unique_ptr<runtime::Display> display;
    runtime::XrDisplay* xr = nullptr;  // the display, when it is a headset
    std::unique_ptr<runtime::Renderer> renderer;
};
Result<Drawing> open_display(const RunOptions& o, const std::string& name, bool window, bool capture,
                             runtime::Scene& scene, std::function<void(runtime::Key)> on_key, const XrPacer* xr_replay,
                             const std::vector<std::size_t>& screens) {
    Drawing d;
    if (o.room) {
        runtime::MultiScreenDisplayOptions mo;
        for (std::size_t i : screens) {
            const DisplayScreen& s = o.room->screens[i];
            mo.screens.push_back({s.name, s.size, s.mode, s.position, s.monitor, s.fullscreen});
        }
        mo.windows = window;
        mo.capture = capture;
        mo.title = "Vergence: " + name;
        mo.on_key = std::move(on_key);
        mo.single_pass = o.single_pass;
        auto m = runtime::MultiScreenDisplay::create(mo);
        if (!m) return m.error();
        d.display = std::move(*m);
    } else if (o.xr && !xr_replay) {
        runtime::XrDisplayOptions xo;
        xo.application_name = name;
        xo.capture = capture;
        xo.mirror = window;  // a headset's run in a window: the window mirrors it
        xo.on_key = on_key;
        auto x = runtime::XrDisplay::create(xo);
        if (!x) return x.error();
        d.xr = x->get();
        d.display = std::move(*x);
    } else if (xr_replay) {
        auto h = runtime::HeadlessDisplay::create({xr_replay->width(), xr_replay->height()}, OutputMode::side_by_side);
        if (!h) return h.error();
        d.display = std::move(*h);
    } else if (window) {
        runtime::WindowDisplayOptions wo;
        wo.window.size = stereo::composed_extent(o.mode, o.size);
        wo.window.title = "Vergence: " + name;
        wo.window.on_key = std::move(on_key);
        wo.eye_size = o.size;
        wo.mode = o.mode;
        wo.capture = capture;
        wo.single_pass = o.single_pass;
        wo.vsync = o.vsync;
        auto w = runtime::WindowDisplay::create(wo);
        if (!w) return w.error();
        d.display = std::move(*w);
    } else {
        auto h = runtime::HeadlessDisplay::create(o.size, o.mode, o.single_pass);
        if (!h) return h.error();
        d.display = std::move(*h);
    }
    auto r = runtime::Renderer::create();
    if (!r) return r.error();
    std::vector<runtime::DrawItem> items;
    scene.collect(items);
    if (Status prepared = (*r)->prepare(scene, items, d.display->single_pass()); !prepared) return prepared.error();
    d.renderer = std::move(*r);
    return d;
}

// A window or headless: --window, --headless, or a window where a display server is reachable;
// none with --no-render. A headset's run in a window mirrors it there. The error to print when
// the flags do not fit.
Result<bool> choose_window(const RunOptions& o) {
    bool window = o.display == DisplayKind::window;
    if (o.display == DisplayKind::automatic) window = runtime::display_available();
    if (!o.render && o.display == DisplayKind::window) return Error{"--no-render and --window exclude each other"};
    if (!o.render) window = false;
    if (o.xr && !o.replay_dir.empty()) window = false;  // a headset run's replay renders headless
    // A display file's quad-buffer screen headless keeps its left eye as its frame.
    if (o.mode == OutputMode::quad_buffer && !window && !o.room)
        return Error{
            "quad-buffer stereo needs a window with a stereo OpenGL visual, and headless EGL "
            "has none; use one of: " +
            stereo::output_mode_list(false)};
    return window;
}

// Everything before the first frame has passed: the run starts. An earlier run's frames go,
// and the recording begins, an earlier session in its folder giving way to it. (A stop asked
// for already ends the run before its first frame: nothing is recorded then, and an earlier
// session stays.)
Status start_outputs(const RunOptions& o, RunFiles& files, RunDevices& devices, Clock& timeline, Time epoch) {
    if (files.session && stop_requested()) {
        files.session->abandon();
        files.session.reset();
    }
    if (files.session) {
        const Status started = files.session->start(files.session_files, [&]() -> Status {
            auto rec = devices::record::SessionRecorder::create(files.session->path(), timeline, epoch, o.command);
            if (!rec) return rec.error();
            devices.recorder = std::move(*rec);
            return {};
        });
        if (!started) return started;
        devices.hub->set_tap(devices.recorder.get());
    }
    if (files.out) files.out->start();
    for (OutputDir& d : files.screen_out) d.start();
    return {};
}

// The devices close first: their reader threads end and the streams they were recording are
// complete before the session says how long it was.
Status close_devices(RunDevices& devices, const runtime::FrameLoop& loop) {
    devices.hub.reset();
    if (!devices.recorder) return {};
    const Status finished = devices.recorder->finish(loop.last_display_time(), loop.frames());
    for (const std::string& m : devices.recorder->take_messages())
        std::fprintf(stderr, "%s: warning: %s\n", program_name(), m.c_str());
    if (!finished)
        return Error{finished.error().message + " (the streams are complete; the session replays as one cut short)"};
    return {};
}

// After the loop: what the run writes and prints, and a replay's check; the exit status. From
// here on a failure takes back the output folder; a recording is complete and stays.
int finish_run(const RunOptions& o, const std::string& name, const LoopCounts& loop, AppClient& client,
               const RunClocks& clocks, const runtime::Display* display, const XrPacer* xr, RunFiles& files,
               int stop_signal, const ClusterMaster* master, std::optional<std::string> cluster_costs) {
    const std::optional<OutputDir>& out = files.out;
    std::vector<FrameOutput>& expected = files.expected.frames;
    auto fail_after_run = [&](const std::string& message) {
        files.abandon_out();
        return fail(message);
    };
    if (client.error()) return fail_after_run(client.error()->message);
    RunInfo ri;
    ri.scene = name;
    ri.mode = std::string(stereo::mode_name(o.mode));
    ri.tracker = o.tracker;
    ri.clock = clocks.virtual_time ? "virtual" : "steady";
    ri.context = display ? display->description() : "none (--no-render)";
    ri.stereo_pass = display && display->single_pass() ? "single" : "two";
    ri.output_dir = out ? out->path() : "";
    const stereo::Extent eye = xr ? stereo::Extent{xr->width(), xr->height()} : o.size;
    ri.eye_width = eye.width;
    ri.eye_height = eye.height;
    // A window's framebuffer as it is; otherwise the frame of the mode the run started in.
    const stereo::Extent fs =
        display && display->has_window() ? display->output_extent(0) : stereo::composed_extent(o.mode, eye);
    ri.frame_width = fs.width;
    ri.frame_height = fs.height;
    ri.display_rate_hz = o.rate_hz;
    ri.update_rate_hz = o.update_rate_hz;
    ri.ipd_mm = o.ipd_mm;
    ri.auto_parallax = o.auto_parallax;
    ri.render_every = o.render_every;
    ri.fixed_steps = loop.fixed_steps;
    ri.dropped_steps = loop.dropped_steps;
    ri.late_frames = loop.late_frames;
    ri.dropped_slots = loop.dropped_slots;
    ri.frames_written = client.frames_written();
    ri.pick_events = client.pick_events();
    ri.moved = client.moved();
    if (stop_signal) ri.stopped_by = stop_signal_name(stop_signal);
    if (xr) ri.xr = xr->stats_json();
    ri.cluster = std::move(cluster_costs);
    if (out && files.screen_out.empty())
        if (auto s = write_stats_json(out->file("stats.json"), ri, client.records()); !s)
            return fail_after_run(s.error().message);
    // A display file's screens: each its own stats.json in its folder, with its mode and size.
    for (const OutputDir& d : files.screen_out) ri.screen_dirs.push_back(d.path());
    for (std::size_t i = 0; i < files.screen_out.size(); ++i) {
        RunInfo si = ri;
        si.screen_dirs.clear();
        const std::size_t index = files.screens.at(i);
        const DisplayScreen& screen = o.room->screens[index];
        si.output_dir = files.screen_out[i].path();
        si.mode = std::string(stereo::mode_name(screen.mode));
        si.eye_width = screen.size.width;
        si.eye_height = screen.size.height;
        const stereo::Extent f = display && display->has_window() ? display->output_extent(i)
                                                                  : stereo::composed_extent(screen.mode, screen.size);
        si.frame_width = f.width;
        si.frame_height = f.height;
        si.screen = screen.name;
        if (auto s = write_stats_json(files.screen_out[i].file("stats.json"), si, client.records(i)); !s)
            return fail_after_run(s.error().message);
    }
    if (!o.audio.empty())
        if (auto s = client.finish_audio(); !s) return fail_after_run(s.error().message);
    if (!o.write_expected.empty())
        if (auto s = write_expected(o.write_expected, client.outputs(), o.render ? std::optional(eye) : std::nullopt);
            !s)
            return fail_after_run(s.error().message);
    // A cluster's workers write their screens' stats.json; the master prints the summary.
    if (files.cluster && !files.cluster->master()) return 0;
    print_summary(ri, client.summary());
    if (master)
        std::printf("  cluster: %d ranks, each drawing its node's screens; a frame's inputs took at most %zu bytes\n",
                    files.cluster->size(), master->max_bytes());
    if (!o.audio.empty())
        std::printf("  audio:  %s (%llu sample frames at 48000 Hz, stereo)\n", o.audio.c_str(),
                    static_cast<unsigned long long>(client.audio_frames()));
    if (!o.check_expected.empty()) {
        // A stopped replay is checked as far as it ran.
        const std::vector<FrameOutput>& actual = client.outputs();
        if (stop_signal && expected.size() > actual.size()) expected.resize(actual.size());
        // A file from before expected.json kept its size cannot say why every hash differs.
        std::string note;
        if (o.render && !files.expected.eye_size)
            note = " (" + o.check_expected +
                   " does not say the eye size its hashes were drawn at; hashes compare only at that size, and this "
                   "run draws " +
                   std::to_string(eye.width) + "x" + std::to_string(eye.height) + ")";
        if (auto diff = first_difference(expected, actual, note)) {
            std::fprintf(stderr, "%s: replay check failed against %s: %s\n", program_name(), o.check_expected.c_str(),
                         diff->c_str());
            return 1;
        }
        // Hashes are compared where both runs drew the frame (--no-render, --render-every).
        const std::size_t hashed = hashes_compared(expected, actual);
        std::string hashes;
        if (hashed == 0) hashes = "; no frame hashes: no frame was drawn by both runs";
        else if (hashed < actual.size()) hashes = "; frame hashes at the " + std::to_string(hashed) + " both runs drew";
        std::printf("  check: all %zu frames equal %s%s%s\n", actual.size(), o.check_expected.c_str(), hashes.c_str(),
                    stop_signal ? " (as far as the stopped run went)" : "");
    }
    return 0;
}

}  // namespace

// The steps of a run in the order that keeps a failure from costing the user anything: each
// check before what it guards, the user's earlier outputs replaced only once the run starts.
// Long, because it is that order, written out once.
int run_application(Application& app, const RunOptions& o) {
    // From here a first SIGINT or SIGTERM only asks the run to end (a second ends it at once).
    install_stop_handlers();
    const std::string name = app.name();
    if (name.empty() || name.find_first_of("/ \t\n") != std::string::npos || name == "." || name == "..")
        return fail("the application's name() is '" + name +
                    "': it must be one word (no spaces or '/'), for its output folder");
    Result<bool> in_window = choose_window(o);
    if (!in_window) return fail(in_window.error().message);
    const bool window = *in_window;
    const std::array<double, 3> screen = run_screen(o);
    stereo::StereoRig rig = run_rig(o, screen);
    const ViewerRest rest = viewer_rest(o, screen);
    // A headset runs until its session ends (the runtime's exit, SIGINT), or its replay until
    // its recorded frames do.
    std::int64_t frames = o.frames >= 0 ? o.frames : (window || o.xr ? 0 : kDefaultHeadlessFrames);
    if (!window && !o.xr && frames == 0 && o.replay_dir.empty())
        return fail("--frames 0 (until closed) needs a window");

    // A cluster's rank: the file's nodes must be the job's ranks; rank 0 is the master, the
    // others mirror its devices and draw their screens. Refused alike on every rank.
    std::unique_ptr<runtime::cluster::Cluster> cluster;
    if (o.cluster) {
        if (!o.check_expected.empty() || !o.write_expected.empty() || !o.audio.empty())
            return fail(
                "--check, --write-expected and --audio do not go with --cluster: replay the session on one "
                "machine, which draws the same frames");
        auto c = runtime::cluster::Cluster::join();
        if (!c) return fail(c.error().message);
        cluster = std::move(*c);
        if (cluster->size() != o.room->nodes)
            return fail(o.display_path + ": its screens are for " + std::to_string(o.room->nodes) +
                        " node(s), ranks 0 to " + std::to_string(o.room->nodes - 1) + ", but the job has " +
                        std::to_string(cluster->size()) + " rank(s): run it with mpirun -n " +
                        std::to_string(o.room->nodes));
    }
    const bool worker = cluster && !cluster->master();
    const int node = cluster ? cluster->rank() : -1;

    RunFiles files;
    files.cluster = cluster.get();
    if (!worker)
        if (Status s = check_run_files(o, files); !s) return files.fail_before_run(s.error().message);
    const bool real_devices = uses_real_devices(o);
    if (real_devices && o.clock == ClockKind::virtual_clock)
        return files.fail_before_run(
            "--clock virtual cannot read real devices (--controller/--tracker hid...): use --clock steady");
    // A headset's run lives on the runtime's clock (CLOCK_MONOTONIC); its replay, virtual.
    RunClocks clocks(
        o, !o.replay_dir.empty() || (!o.xr && (o.clock == ClockKind::virtual_clock ||
                                               (o.clock == ClockKind::automatic && !window && !real_devices))));
    Clock& timeline = clocks.timeline;
    const Time epoch = timeline.now();  // the run's start: the loop's origin, time 0 of the streams
    // A worker's devices are the master's, mirrored each frame.
    auto devices =
        worker ? make_mirror_devices(clocks.virtual_clock) : open_devices(o, clocks, epoch, rest, window, frames);
    if (!devices) return files.fail_before_run(devices.error().message);
    runtime::FrameLoopConfig cfg;
    cfg.display_rate_hz = o.rate_hz;
    cfg.update_rate_hz = o.update_rate_hz;
    cfg.frame_count = frames;
    runtime::FrameLoop loop(timeline, cfg, epoch);

    // Output folder: always headless, only with --out in a window.
    // A display file's screens: each in its own folder, OUT/<screen>/, a cluster's ranks each
    // making their own screens' (the master the room's folder too).
    // On a cluster the master makes the room's folder before the others make theirs in it.
    const bool out_folder = !window || !o.out_dir.empty();
    const std::string out_path = o.out_dir.empty() ? "vergence-out/" + name : o.out_dir;
    if (out_folder && !worker) {
        auto dir = OutputDir::prepare(out_path);
        if (!dir) return files.fail_before_run(dir.error().message);
        files.out = std::move(*dir);
    }
    if (!files.agree()) {
        files.ended_start();
        return fail(cluster->where() + ": another rank could not start (its reason is above); ending");
    }
    if (out_folder) {
        const std::string& path = out_path;
        files.screens = node_screens(o, node);
        for (std::size_t i : files.screens) {
            auto sub = OutputDir::prepare(path + "/" + o.room->screens[i].name);
            if (!sub) return files.fail_before_run(sub.error().message);
            files.screen_out.push_back(std::move(*sub));
        }
    }

    // The application builds its scene and binds its inputs; then the renderer prepares it.
    RunContext context(*devices, std::move(rig), o.mode, o.collide);
    if (o.xr || o.room) context.fix_output_mode();  // a headset's, each screen's own
    Status built;
    try {
        built = app.build(context);
    } catch (const std::exception& e) {
        built = Error{name + ": build() threw: " + e.what()};
    }
    if (!built) return files.fail_before_run(built.error().message);
    apply_fog(o, context.scene());
    std::unique_ptr<XrPacer> xr;
    if (o.xr && !o.replay_dir.empty()) {
        auto p = XrPacer::replay(o.replay_dir, timeline, epoch, screen[2]);
        if (!p) return files.fail_before_run(p.error().message);
        xr = std::move(*p);
    }
    AppClient* client_ptr = nullptr;
    ClusterMaster* master_ptr = nullptr;
    Drawing drawing;
    if (o.render) {
        // A headset's frames are read back only where something keeps them.
        const bool capture = o.xr ? o.save_eyes || !o.check_expected.empty() || !o.write_expected.empty()
                                  : files.out.has_value() || !files.screen_out.empty();
        auto d = open_display(
            o, name, window, capture, context.scene(),
            // A cluster's keys are the master's, acting on every rank at the next frame.
            [&client_ptr, &master_ptr, worker](runtime::Key k) {
                if (master_ptr) master_ptr->key(k);
                else if (client_ptr && !worker) client_ptr->on_key(k);
            },
            xr.get(), node_screens(o, node));
        if (!d) return files.fail_before_run(d.error().message);
        drawing = std::move(*d);
    }
    if (drawing.xr) {
        auto p = XrPacer::live(*drawing.xr, *devices->xr_inputs, epoch, screen[2]);
        if (!p) return files.fail_before_run(p.error().message);
        xr = std::move(*p);
        context.set_haptics([pacer = xr.get()](std::string_view role, double seconds, double amplitude) {
            const bool right = role == "hand" || role == "right";
            if (!right && role != "left") return;
            const double s = std::isfinite(seconds) ? std::clamp(seconds, 0.0, 10.0) : 0.0;
            pacer->pulse(right ? runtime::xr::Hand::right : runtime::xr::Hand::left, static_cast<std::int64_t>(s * 1e9),
                         static_cast<float>(std::isfinite(amplitude) ? std::clamp(amplitude, 0.0, 1.0) : 0.0));
        });
    }
    context.seal();
    std::unique_ptr<RunAudio> audio;
    if (!o.audio.empty()) {
        auto a = RunAudio::create(o.audio, context.scene(), o.rate_hz);
        if (!a) return files.fail_before_run(a.error().message);
        audio = std::move(*a);
    }
    ClientSetup setup{o,
                      app,
                      context,
                      *devices,
                      drawing.display.get(),
                      std::move(drawing.renderer),
                      files.out,
                      clocks.stopwatch,
                      frames,
                      loop.origin(),
                      rest.head,
                      std::move(audio),
                      xr.get(),
                      {},
                      {},
                      {}};
    if (o.room) {
        for (const DisplayScreen& s : o.room->screens) setup.screen_widths_px.push_back(s.size.width);
        setup.screens = node_screens(o, node);
        setup.screen_out = files.screen_out;
        // The mouse is in the first window of the master's (on one machine, the first screen's).
        if (cluster) setup.mouse_screen = node_screens(o, 0).front();
    }
    AppClient client(std::move(setup));
    client_ptr = &client;
    std::unique_ptr<ClusterMaster> master;
    ClusterCosts cluster_costs;
    if (cluster) {
        // The swap barrier, timed: its cost is the frame's whose broadcast came last.
        client.share_inputs([c = cluster.get(), &cluster_costs] {
            const auto t0 = std::chrono::steady_clock::now();
            c->barrier();
            if (!cluster_costs.frames.empty())
                cluster_costs.frames.back().barrier_ms =
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        });
        if (!worker)
            master = std::make_unique<ClusterMaster>(client, *cluster, *devices->hub, loop.origin(), cluster_costs);
        master_ptr = master.get();
    }

    // Every rank is ready, or none starts.
    if (!files.agree()) {
        files.ended_start();
        return fail(cluster->where() + ": another rank could not start (its reason is above); ending");
    }
    files.cluster_started = files.in_cluster();
    // Everything before the first frame has passed: the run starts.
    if (Status s = start_outputs(o, files, *devices, timeline, epoch); !s)
        return files.fail_before_run(s.error().message);
    if (xr && files.session && o.replay_dir.empty())
        if (Status s = xr->record(files.session->path()); !s) return files.fail_before_run(s.error().message);

    // SIGINT or SIGTERM ends the run before its next frame, and it closes as at its end.
    // An exception out of the application's hooks ends the run as an error does: the devices
    // close (a recording is complete as far as it went), the output folder is taken back.
    runtime::LoopEnd end = runtime::LoopEnd::client;
    std::optional<std::string> thrown;
    LoopCounts counts;
    try {
        if (worker)
            run_worker(client, *cluster, *devices->mirror, cluster_costs, counts,
                       [&files](const std::string& m) { files.fail_after_start(m); });
        else
            end = loop.run(master ? static_cast<runtime::FrameClient&>(*master) : client,
                           [] { return stop_requested() != 0; });
    } catch (const std::exception& e) {
        thrown = e.what();
    }
    client_ptr = nullptr;
    master_ptr = nullptr;
    if (!worker)
        counts = {loop.frames(),
                  loop.fixed_steps(),
                  loop.dropped_steps(),
                  loop.late_frames(),
                  loop.dropped_slots(),
                  loop.last_display_time(),
                  end == runtime::LoopEnd::stopped ? stop_requested() : 0};
    if (thrown && worker)
        files.fail_after_start(name + ": an exception at frame " + std::to_string(counts.frames) + ": " + *thrown);
    if (master) master->release_hub();
    // A headset's session ends as the specification orders, whatever ended the run.
    const Status xr_closed = xr ? xr->close() : Status{};
    const int stop_signal = counts.stop_signal;
    if (stop_signal && !worker && !thrown) {
        client.stopped(loop.frames());
        const std::string of = frames > 0 ? " of " + std::to_string(frames) : "";
        std::fprintf(
            stderr,
            "%s: stopped by %s at frame %lld%s; the %lld frames run are written and closed as at a normal end\n",
            program_name(), stop_signal_name(stop_signal), static_cast<long long>(loop.frames()), of.c_str(),
            static_cast<long long>(loop.frames()));
    }
    const Status closed = close_devices(*devices, loop);
    // The master tells every rank how the run ended: a failure here takes back their screens too.
    if (master) master->end(counts, thrown || client.error() || !closed || !xr_closed);
    if (worker && counts.master_failed) {
        files.abandon_out();
        return fail(cluster->where() +
                    ": the master's run failed (its reason is above); this rank's screens are "
                    "taken back");
    }
    if (thrown) {
        files.abandon_out();
        return fail(name + ": an exception at frame " + std::to_string(loop.frames()) + ": " + *thrown +
                    (closed ? "" : "; " + closed.error().message));
    }
    if (!closed) {
        files.abandon_out();
        return fail(closed.error().message);
    }
    if (!xr_closed) {
        files.abandon_out();
        return fail(xr_closed.error().message);
    }
    return finish_run(o, name, counts, client, clocks, drawing.display.get(), xr.get(), files, stop_signal,
                      master.get(),
                      cluster ? std::optional(cluster_costs.json(cluster->rank(), cluster->size())) : std::nullopt);
}

}  // namespace vergence::application
