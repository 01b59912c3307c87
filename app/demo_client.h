// One demo run as the frame loop drives it (runtime/frame_loop.h): at each slot's opening the
// devices are drained and the controller's buttons acted on; each fixed step the pointers,
// the scene and the flying viewer move; each frame the head pose is latched at the predicted
// display time, the stereo rig makes the eyes, the display gives the views to render, and the
// frame is composed, read back, written and presented. What the run keeps (records, outputs,
// pick events, audio) is handed to the end of run_demo.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "app/demo_audio.h"
#include "app/demo_controls.h"
#include "app/demo_devices.h"
#include "app/demo_options.h"
#include "app/demo_pointers.h"
#include "app/expected.h"
#include "app/output_dir.h"
#include "app/stats_report.h"
#include "runtime/display/display.h"
#include "runtime/frame_loop.h"
#include "runtime/frame_stats.h"
#include "runtime/render/renderer.h"
#include "sims/scenes/demo_scenes.h"
#include "stereo/parallax.h"
#include "stereo/rig.h"

namespace vergence::app {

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

// What a demo run is made of, handed to its client.
struct DemoSetup {
    const DemoOptions& options;
    sims::DemoScene demo;
    DemoDevices& devices;
    stereo::StereoRig rig;
    runtime::Display* display = nullptr;  // null: --no-render
    std::unique_ptr<runtime::Renderer> renderer;  // with a display
    std::optional<OutputDir> out;  // frames and stats.json go here
    Clock& stopwatch;  // the frame's wall-clock times
    std::int64_t frame_count = 0;  // for the progress bar
    Time epoch = 0;  // the run's start: scene time 0
    double screen_distance_m = 0;  // where the head rests before a tracker speaks
    std::unique_ptr<DemoAudio> audio;  // --audio
};

class DemoClient final : public runtime::FrameClient {
public:
    explicit DemoClient(DemoSetup setup);

    void begin_frame(const runtime::FrameTiming&) override;
    void fixed_update(std::int64_t step, Time t, double dt) override;
    void frame(const runtime::FrameTiming& timing) override;
    bool running() const override { return !quit_ && !error_ && !(window() && display_->close_requested()); }

    // A key typed in the window.
    void on_key(runtime::Key k);

    // Every frame's record when there is an output folder (for stats.json), else none.
    const std::vector<runtime::FrameRecord>& records() const { return records_; }
    const FrameSummary& summary() const { return summary_; }
    const std::vector<PickEventRecord>& pick_events() const { return pointers_.pick_events(); }
    std::vector<MovedNode> moved() const { return pointers_.moved(); }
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
    void fly(double dt);
    devices::PoseSample latch_head(Time display_time) const;
    void update_viewer(const stereo::EyeViews& eyes);
    stereo::ParallaxViewing check_parallax(const devices::PoseSample& head, stereo::EyeViews& eyes,
                                           runtime::FrameRecord& rec);
    void render(const devices::PoseSample& head, const stereo::EyeViews& eyes, std::int64_t index,
                runtime::FrameRecord& rec, FrameClock& clock);
    FrameOutput frame_output(const runtime::FrameTiming& timing, const devices::PoseSample& head, std::uint64_t hash);
    void write(const Status& s) {
        if (!s && !error_) error_ = s.error();
    }
    void warn_budget(const stereo::ParallaxReport& r);

    const DemoOptions& o_;
    Time epoch_;
    sims::DemoScene demo_;
    DemoDevices& devices_;
    stereo::StereoRig rig_;
    runtime::Display* display_;  // null: --no-render
    std::unique_ptr<runtime::Renderer> renderer_;
    std::optional<OutputDir> out_;
    Clock& stopwatch_;
    stereo::OutputMode mode_;
    bool auto_parallax_;
    double rest_distance_m_;
    bool keep_outputs_;
    FrameSummary summary_;
    ControllerMapping controls_;
    DeviceOutputs device_outputs_;
    DemoPointers pointers_;
    std::unique_ptr<DemoAudio> audio_;
    glm::dvec3 centre_eye_{0.0};  // tracking space, at the last frame
    double pixels_per_radian_ = 1000;  // of an eye image at the centre eye, at the last frame
    std::vector<FrameOutput> outputs_;
    stereo::ParallaxBudget budget_;
    std::vector<runtime::DrawItem> items_;
    std::vector<runtime::FrameRecord> records_;
    std::optional<Time> last_start_;
    Duration update_ns_ = 0;
    double screen_distance_m_ = kDefaultScreen[2];
    std::int64_t frames_written_ = 0;
    bool quit_ = false;
    bool warned_ = false;
    ProgressBar progress_;
    std::optional<Error> error_;
};

}  // namespace vergence::app
