// One application's run as the frame loop drives it (runtime/frame_loop.h): at each slot's
// opening the devices are drained and the controller's bindings acted on; each fixed step the
// pointers, the scene's behaviours and the application's own step run; each frame the
// application's frame hook runs, the head pose is latched at the predicted display time, the
// stereo rig makes the eyes, the display gives the views to render, and the frame is composed,
// read back, written and presented. What the run keeps (records, outputs, pick events, audio)
// is handed to the end of run_application.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "application/application.h"
#include "application/device_outputs.h"
#include "application/expected.h"
#include "application/output_dir.h"
#include "application/pointers.h"
#include "application/run_audio.h"
#include "application/run_context.h"
#include "application/run_devices.h"
#include "application/run_options.h"
#include "application/stats_report.h"
#include "application/xr_run.h"
#include "runtime/display/display.h"
#include "runtime/frame_loop.h"
#include "runtime/frame_stats.h"
#include "runtime/render/renderer.h"
#include "stereo/parallax.h"
#include "stereo/rig.h"

namespace vergence::application {

// A line of # on stderr for a long headless run at a terminal.
class ProgressBar {
public:
    ProgressBar(std::int64_t total, bool enabled) : total_(total), enabled_(enabled) {}
    void update(std::int64_t done);
    // Ends the bar's line when the run stops before its last frame.
    void stopped(std::int64_t done);

private:
    std::int64_t total_;
    bool enabled_;
};

// The distance a headset's optics focus at, which OpenXR does not say: assumed 1.5 m, a
// typical headset's.
inline constexpr double kHmdFocalDistanceM = 1.5;

// What a run is made of, handed to its client.
struct ClientSetup {
    const RunOptions& options;
    Application& app;
    RunContext& context;  // the application's scene, rig, bindings and pointers
    RunDevices& devices;
    runtime::Display* display = nullptr;  // null: --no-render
    std::unique_ptr<runtime::Renderer> renderer;  // with a display
    std::optional<OutputDir> out;  // frames and stats.json go here
    Clock& stopwatch;  // the frame's wall-clock times
    std::int64_t frame_count = 0;  // for the progress bar
    Time epoch = 0;  // the run's start: scene time 0
    glm::dvec3 rest_head{0.0};  // where the head rests before a tracker speaks
    std::unique_ptr<RunAudio> audio;  // --audio
    XrPacer* xr = nullptr;  // an OpenXR run or its replay: it paces the frames and gives the views
    // A display file's run: each of the rig's screens' output width in pixels (every screen's
    // parallax is measured, so that the eye separation is the room's), which of them the
    // display draws (its screen i is the rig's screens[i]), and their output folders.
    std::vector<int> screen_widths_px;
    std::vector<std::size_t> screens;
    std::vector<OutputDir> screen_out;
    std::size_t mouse_screen = 0;  // the rig's screen whose window the mouse is in (a cluster's: the master's first)
};

class AppClient final : public runtime::FrameClient {
public:
    explicit AppClient(ClientSetup setup);

    void begin_frame(const runtime::FrameTiming&) override;
    void fixed_update(std::int64_t step, Time t, double dt) override;
    void frame(const runtime::FrameTiming& timing) override;
    bool running() const override {
        return !quit_ && !ctx_.quit_requested() && !error_ && !(window() && display_->close_requested()) &&
               !(display_ && display_->paced() && display_->close_requested());
    }
    bool paced() const override { return xr_ != nullptr; }
    std::optional<Time> wait_frame() override { return xr_->wait_frame(); }

    // A key typed in the window.
    void on_key(runtime::Key k);
    // A cluster's rank: the mouse the pointers follow is the master window's, as set here each
    // frame (none: no mouse pointer), whatever this rank's own window says; and the swap
    // barrier runs before each present.
    void share_inputs(std::function<void()> swap_barrier) {
        shared_inputs_ = true;
        swap_barrier_ = std::move(swap_barrier);
    }
    void set_mouse(std::optional<runtime::MouseState> m) { shared_mouse_ = m; }
    // A worker's: the run's start on the master's timeline (scene time 0), as the master sends it.
    void set_epoch(Time epoch) { epoch_ = epoch; }
    // This rank's window's mouse, as of its last poll; none without a window.
    std::optional<runtime::MouseState> window_mouse() const {
        return window() ? std::optional(display_->mouse()) : std::nullopt;
    }

    // Every frame's record when there is an output folder (for stats.json), else none; with a
    // display file, one list per screen the display draws.
    const std::vector<runtime::FrameRecord>& records(std::size_t screen = 0) const { return records_.at(screen); }
    std::size_t screens() const { return records_.size(); }
    const FrameSummary& summary() const { return summary_; }
    const std::vector<PickEventRecord>& pick_events() const { return ctx_.pointers().pick_events(); }
    std::vector<MovedNode> moved() const { return ctx_.pointers().moved(); }
    // Every frame's outputs with --write-expected or --check, else none.
    const std::vector<FrameOutput>& outputs() const { return outputs_; }
    Status finish_audio() { return audio_->finish(); }
    std::uint64_t audio_frames() const { return audio_ ? audio_->frames() : 0; }
    std::int64_t frames_written() const { return frames_written_; }
    const std::optional<Error>& error() const { return error_; }
    void stopped(std::int64_t frames_run) { progress_.stopped(frames_run); }

private:
    // The times a frame's record is made of, wall clock and this thread's CPU.
    struct FrameClock {
        Time start = 0, finished = 0;
        Duration cpu_start = 0, cpu_submitted = 0;
    };
    bool window() const { return display_ && display_->has_window(); }
    devices::PoseSample latch_head(Time display_time) const;
    void update_viewer(const stereo::EyeViews& eyes);
    // Every rig screen's parallax (room_eyes_), the separation fitted over all of them in
    // automatic mode; each drawn screen's record gets its own screen's report.
    void check_parallax(const devices::PoseSample& head, std::vector<runtime::FrameRecord>& recs);
    stereo::ParallaxViewing screen_viewing(std::size_t rig_screen) const;
    stereo::ParallaxViewing hmd_viewing(const stereo::EyeViews& eyes) const;
    void render(const devices::PoseSample& head, std::int64_t index, std::vector<runtime::FrameRecord>& recs,
                FrameClock& clock);
    OutputDir* screen_dir(std::size_t screen) {
        return screen_out_.empty() ? (out_ ? &*out_ : nullptr) : &screen_out_[screen];
    }
    FrameOutput frame_output(const runtime::FrameTiming& timing, const devices::PoseSample& head, std::uint64_t hash);
    void write(const Status& s) {
        if (!s && !error_) error_ = s.error();
    }
    void warn_budget(const stereo::ParallaxReport& r);

    const RunOptions& o_;
    Time epoch_;
    Application& app_;
    RunContext& ctx_;
    RunDevices& devices_;
    stereo::StereoRig& rig_;
    runtime::Display* display_;  // null: --no-render
    std::unique_ptr<runtime::Renderer> renderer_;
    std::optional<OutputDir> out_;
    Clock& stopwatch_;
    bool auto_parallax_;
    glm::dvec3 rest_head_;
    std::vector<int> screen_widths_px_;  // per rig screen
    std::vector<std::size_t> screens_;  // the display's screen i is the rig's screens_[i]
    std::vector<OutputDir> screen_out_;  // per display screen (a display file's); else out_
    std::size_t mouse_screen_;
    double mouse_pixels_per_radian_ = 1000;  // of the mouse's screen at the centre eye, at the last frame
    std::vector<stereo::EyeViews> room_eyes_;  // this frame's, per rig screen
    std::vector<stereo::EyeViews> drawn_eyes_;  // this frame's, per display screen
    std::vector<runtime::FrameRecord> frame_recs_;  // this frame's, per display screen
    bool keep_outputs_;
    FrameSummary summary_;
    DeviceOutputs device_outputs_;
    std::unique_ptr<RunAudio> audio_;
    XrPacer* xr_;
    glm::dvec3 centre_eye_{0.0};  // tracking space, at the last frame
    double pixels_per_radian_ = 1000;  // of an eye image at the centre eye, at the last frame
    std::vector<FrameOutput> outputs_;
    stereo::ParallaxBudget budget_;
    std::vector<runtime::DrawItem> items_;
    std::vector<std::vector<runtime::FrameRecord>> records_;  // per display screen
    std::optional<Time> last_start_;
    Duration update_ns_ = 0;
    double screen_distance_m_ = kDefaultScreen[2];
    std::int64_t frames_written_ = 0;
    bool quit_ = false;
    bool warned_ = false;
    bool shared_inputs_ = false;
    std::optional<runtime::MouseState> shared_mouse_;
    std::function<void()> swap_barrier_;
    ProgressBar progress_;
    std::optional<Error> error_;
};

}  // namespace vergence::application
