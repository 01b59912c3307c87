// `vergence demo`: a demo scene viewed through the stereo rig from a simulated tracker, in a
// window or headless to PNG frames, driven by the frame loop.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include <glm/gtc/matrix_transform.hpp>

#include "base/clock.h"
#include "devices/pose.h"
#include "runtime/app/options.h"
#include "runtime/app/output_dir.h"
#include "runtime/app/stats_report.h"
#include "runtime/frame_loop.h"
#include "runtime/frame_stats.h"
#include "runtime/render/compositor.h"
#include "runtime/render/gl_context.h"
#include "runtime/render/renderer.h"
#include "runtime/scene/depth_range.h"
#include "sims/scenes/demo_scenes.h"
#include "sims/simulated_tracker.h"
#include "stereo/parallax.h"
#include "stereo/rig.h"

namespace vergence::app {
namespace {

using stereo::OutputMode;

constexpr std::int64_t kDefaultHeadlessFrames = 180;

Result<std::unique_ptr<sims::SimulatedTracker>> make_tracker(const std::string& spec, double screen_distance) {
    using sims::SimulatedTracker;
    if (spec == "sim:still")
        return std::make_unique<SimulatedTracker>(SimulatedTracker::still({0, 0, screen_distance}));
    if (spec == "sim:orbit") {
        // The head circles 15 cm around its place in front of the screen, parallel to it,
        // once every 12 s, always looking at the screen's centre: motion parallax through the
        // screen as a window.
        sims::OrbitMotion m;
        m.centre = {0, 0, screen_distance};
        m.axis = {0, 0, 1};
        m.radius_m = 0.15;
        m.period_s = 12.0;
        m.look_at = glm::dvec3(0.0);
        return std::make_unique<SimulatedTracker>(SimulatedTracker::orbit(m));
    }
    if (spec == "sim:wobble") {
        sims::WobbleMotion m;
        m.base = {0, 0, screen_distance};
        return std::make_unique<SimulatedTracker>(SimulatedTracker::wobble(m));
    }
    return Error{"unknown tracker '" + spec + "'; choose one of: sim:still, sim:orbit, sim:wobble"};
}

class ProgressBar {
public:
    ProgressBar(std::int64_t total, bool enabled) : total_(total), enabled_(enabled) {}
    void update(std::int64_t done) {
        if (!enabled_ || (done % 5 != 0 && done != total_)) return;
        constexpr int kWidth = 40;
        const int filled = static_cast<int>(kWidth * done / total_);
        std::fprintf(stderr, "\r[%.*s%*s] %lld/%lld frames", filled,
                     "########################################", kWidth - filled, "",
                     static_cast<long long>(done), static_cast<long long>(total_));
        if (done == total_) std::fprintf(stderr, "\n");
    }

private:
    std::int64_t total_;
    bool enabled_;
};

// Everything one demo run holds; the frame loop drives it.
class DemoClient final : public runtime::FrameClient {
public:
    DemoClient(const DemoOptions& o, sims::DemoScene demo, std::unique_ptr<devices::PoseSource> tracker,
               stereo::StereoRig rig, runtime::GlContext& gl, std::unique_ptr<runtime::Renderer> renderer,
               std::unique_ptr<runtime::Compositor> compositor, std::optional<OutputDir> out,
               Clock& stopwatch, std::int64_t frame_count, Time epoch)
        : o_(o), epoch_(epoch), demo_(std::move(demo)), tracker_(std::move(tracker)), rig_(std::move(rig)), gl_(gl),
          renderer_(std::move(renderer)), compositor_(std::move(compositor)), out_(std::move(out)),
          stopwatch_(stopwatch), mode_(o.mode), auto_parallax_(o.auto_parallax),
          progress_(frame_count, !gl.has_window() && frame_count >= 300 && isatty(STDERR_FILENO)) {}

    void fixed_update(std::int64_t, Time t, double) override {
        const Duration t0 = thread_cpu_time();
        demo_.scene->update(t - epoch_);  // scene animation time counts from the run's start
        update_ns_ += thread_cpu_time() - t0;
    }

    void frame(const runtime::FrameTiming& timing) override {
        const Time start = stopwatch_.now();
        const Duration cpu_start = thread_cpu_time();
        runtime::FrameRecord rec;
        rec.index = timing.index;
        rec.display_time = timing.display_time;
        rec.fixed_steps = timing.fixed_steps;
        rec.dropped_slots = timing.dropped_slots;
        rec.interval_ms = last_start_ ? to_millis(start - *last_start_) : 0.0;
        rec.update_ms = to_millis(update_ns_);
        update_ns_ = 0;
        last_start_ = start;

        if (gl_.has_window()) gl_.poll_events();

        // Latch the head pose as late as possible: at the predicted display time.
        const devices::PoseSample head = tracker_->at(timing.display_time);
        stereo::EyeViews eyes = rig_.eyes(head.pose.position, head.pose.orientation);
        demo_.scene->collect(items_);

        // Parallax of what the centre eye sees; in automatic mode the eye separation shrinks
        // until the scene fits the budget.
        const glm::dmat4 tracking_from_world = demo_.platform.tracking_from_world();
        stereo::ParallaxViewing viewing;
        viewing.ipd_m = rig_.ipd();
        viewing.screen_distance_m = std::max(rig_.screen().distance(eyes.centre.position), 1e-3);
        viewing.convergence_m = rig_.convergence().value_or(viewing.screen_distance_m);
        screen_distance_m_ = viewing.screen_distance_m;
        viewing.screen_width_m = rig_.screen().width_m();
        viewing.screen_width_px = o_.size.width;
        const auto range = runtime::visible_depth_range(items_, eyes.centre.view * tracking_from_world,
                                                        eyes.centre.frustum);
        if (auto_parallax_ && range) {
            const double e = stereo::fit_eye_separation(viewing, range->near_m, range->far_m, budget_);
            rig_.set_separation_scale(rig_.ipd() > 0 ? std::clamp(e / rig_.ipd(), 1e-3, 1.0) : 1.0);
            eyes = rig_.eyes(head.pose.position, head.pose.orientation);
        }
        viewing.eye_separation_m = eyes.eye_separation_m;
        if (range) {
            const auto report = stereo::parallax_report(viewing, range->near_m, range->far_m, budget_);
            rec.parallax_near_mm = report.nearest.mm;
            rec.parallax_far_mm = report.farthest.mm;
            rec.parallax_near_deg = report.nearest.degrees;
            rec.parallax_far_deg = report.farthest.degrees;
            rec.over_budget = report.over_budget();
            warn_budget(report);
        }

        // Render the eyes the mode needs, then compose.
        const stereo::EyesNeeded need = stereo::eyes_needed(mode_);
        const stereo::Extent frame_size = stereo::composed_extent(mode_, o_.size);
        auto render_eye = [&](const stereo::Eye& eye, std::unique_ptr<runtime::RenderTarget>& target) {
            if (!target)
                target = std::make_unique<runtime::RenderTarget>(o_.size,
                                                                 runtime::RenderTarget::Format::linear_with_depth);
            runtime::EyeCamera cam;
            cam.view_from_world = eye.view * tracking_from_world;
            cam.projection = eye.projection;
            cam.eye_world = glm::dvec3(demo_.platform.world_from_tracking() * glm::dvec4(eye.position, 1.0));
            const auto counts = renderer_->render(*demo_.scene, items_, cam, *target);
            rec.drawn += counts.drawn;
            rec.culled += counts.culled;
            rec.triangles += counts.triangles;
        };
        runtime::RenderTarget* first = nullptr;
        runtime::RenderTarget* second = nullptr;
        if (need.centre) {
            render_eye(eyes.centre, left_target_);
            first = left_target_.get();
        }
        if (need.left) {
            render_eye(eyes.left, left_target_);
            first = left_target_.get();
        }
        if (need.right) {
            render_eye(eyes.right, right_target_);
            if (first) second = right_target_.get();
            else first = right_target_.get();
        }
        GLuint output_fbo = 0;
        stereo::Extent output_size = frame_size;
        if (gl_.has_window()) {
            output_size = gl_.framebuffer_extent();
        } else {
            if (!output_ || output_->size() != frame_size)
                output_ = std::make_unique<runtime::RenderTarget>(frame_size, runtime::RenderTarget::Format::rgba8);
            output_fbo = output_->framebuffer();
        }
        if (mode_ == OutputMode::quad_buffer) {
            compositor_->compose(OutputMode::left, left_target_.get(), nullptr, 0, output_size, GL_BACK_LEFT);
            compositor_->compose(OutputMode::left, right_target_.get(), nullptr, 0, output_size, GL_BACK_RIGHT);
        } else {
            if (gl_.has_window()) glDrawBuffer(GL_BACK);
            compositor_->compose(mode_, first, second, output_fbo, output_size);
        }
        const Duration cpu_submitted = thread_cpu_time();
        glFinish();
        const Time finished = stopwatch_.now();

        // Read back and write what the user asked for.
        if (!gl_.has_window() || out_) {
            const GLenum buffer = !gl_.has_window() ? GL_COLOR_ATTACHMENT0
                                  : mode_ == OutputMode::quad_buffer ? GL_BACK_LEFT
                                                                     : GL_BACK;
            runtime::read_pixels(output_fbo, output_size, frame_image_, buffer);
            rec.hash = runtime::image_hash(frame_image_);
            if (out_ && o_.write_frames) {
                write(runtime::write_png(out_->file(numbered("frame", timing.index)), frame_image_));
                ++frames_written_;
            }
            if (out_ && o_.save_eyes) {
                if (need.left || need.centre) write_eye("left", timing.index, *left_target_);
                if (need.right) write_eye("right", timing.index, *right_target_);
            }
        }
        if (gl_.has_window()) gl_.swap_buffers();
        const Time end = stopwatch_.now();

        // CPU: this thread's own time (llvmpipe's threads and waits for them excluded);
        // GPU: the rest of the time until glFinish returned.
        rec.render_cpu_ms = to_millis(cpu_submitted - cpu_start);
        rec.gpu_ms = std::max(0.0, to_millis(finished - start) - rec.render_cpu_ms);
        rec.output_ms = to_millis(end - finished);
        rec.frame_ms = to_millis(end - start) + rec.update_ms;
        rec.mode = std::string(stereo::mode_name(mode_));
        rec.ipd_mm = rig_.ipd() * 1000.0;
        rec.eye_separation_mm = eyes.eye_separation_m * 1000.0;
        rec.convergence_m = viewing.convergence_m;
        records_.push_back(rec);
        progress_.update(timing.index + 1);
    }

    bool running() const override { return !quit_ && !error_ && !(gl_.has_window() && gl_.close_requested()); }

    void on_key(runtime::Key k) {
        switch (k) {
            case runtime::Key::ipd_down: rig_.set_ipd(std::max(0.0, rig_.ipd() - 0.001)); break;
            case runtime::Key::ipd_up: rig_.set_ipd(std::min(0.1, rig_.ipd() + 0.001)); break;
            case runtime::Key::convergence_near:
            case runtime::Key::convergence_far: {
                // From the screen (the default zero-parallax plane) in 10 % steps.
                const double current = rig_.convergence().value_or(screen_distance_m_);
                rig_.set_convergence(k == runtime::Key::convergence_near ? current / 1.1 : current * 1.1);
                break;
            }
            case runtime::Key::next_mode: mode_ = stereo::next_output_mode(mode_); break;
            case runtime::Key::auto_parallax:
                auto_parallax_ = !auto_parallax_;
                if (!auto_parallax_) rig_.set_separation_scale(1.0);
                break;
            case runtime::Key::quit: quit_ = true; break;
        }
    }

    const std::vector<runtime::FrameRecord>& records() const { return records_; }
    std::int64_t frames_written() const { return frames_written_; }
    const std::optional<Error>& error() const { return error_; }

private:
    static std::string numbered(const char* stem, std::int64_t i) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%s_%05lld.png", stem, static_cast<long long>(i));
        return buf;
    }
    // An eye image holds linear colour: encode it through the compositor's one-eye layout.
    void write_eye(const char* stem, std::int64_t index, const runtime::RenderTarget& eye) {
        if (!eye_output_)
            eye_output_ = std::make_unique<runtime::RenderTarget>(o_.size, runtime::RenderTarget::Format::rgba8);
        compositor_->compose(OutputMode::left, &eye, nullptr, eye_output_->framebuffer(), o_.size);
        runtime::read_pixels(eye_output_->framebuffer(), o_.size, eye_image_);
        write(runtime::write_png(out_->file(numbered(stem, index)), eye_image_));
    }
    void write(const Status& s) {
        if (!s && !error_) error_ = s.error();
    }
    void warn_budget(const stereo::ParallaxReport& r) {
        if (r.over_budget() && !warned_) {
            std::fprintf(stderr,
                         "vergence: warning: parallax over budget (crossed %.1f mm / %.2f deg, "
                         "uncrossed %.1f mm / %.2f deg; limits %.1f deg each): use --auto-parallax, "
                         "--convergence or a smaller --ipd\n",
                         r.nearest.mm, r.nearest.degrees, r.farthest.mm, r.farthest.degrees,
                         budget_.crossed_deg);
            warned_ = true;
        }
    }

    const DemoOptions& o_;
    Time epoch_;
    sims::DemoScene demo_;
    std::unique_ptr<devices::PoseSource> tracker_;
    stereo::StereoRig rig_;
    runtime::GlContext& gl_;
    std::unique_ptr<runtime::Renderer> renderer_;
    std::unique_ptr<runtime::Compositor> compositor_;
    std::optional<OutputDir> out_;
    Clock& stopwatch_;
    OutputMode mode_;
    bool auto_parallax_;
    stereo::ParallaxBudget budget_;
    std::vector<runtime::DrawItem> items_;
    std::unique_ptr<runtime::RenderTarget> left_target_, right_target_, output_, eye_output_;
    std::vector<runtime::FrameRecord> records_;
    runtime::Image frame_image_, eye_image_;  // read-back storage, reused
    std::optional<Time> last_start_;
    Duration update_ns_ = 0;
    double screen_distance_m_ = kDefaultScreen[2];
    std::int64_t frames_written_ = 0;
    bool quit_ = false;
    bool warned_ = false;
    ProgressBar progress_;
    std::optional<Error> error_;
};

}  // namespace

void list_demos() {
    for (const auto& d : sims::demo_scenes())
        std::printf("%-12s %s\n", std::string(d.name).c_str(), std::string(d.description).c_str());
}

int run_demo(const DemoOptions& o) {
    const sims::DemoInfo* info = sims::find_demo(o.scene);
    if (!info) {
        std::string names;
        for (const auto& d : sims::demo_scenes()) names += (names.empty() ? "" : ", ") + std::string(d.name);
        return fail("unknown scene '" + o.scene + "'; choose one of: " + names + " (vergence demo --list)");
    }
    bool window = o.display == Display::window;
    if (o.display == Display::automatic) window = runtime::display_available();
    if (o.mode == OutputMode::quad_buffer && !window)
        return fail("quad-buffer stereo needs a window with a stereo OpenGL visual, and headless EGL "
                    "has none; use one of: " + stereo::output_mode_list(false));

    // The physical set-up: a screen W x H at distance D; by default 0.6 m wide with the eye
    // images' aspect, 0.65 m away.
    std::array<double, 3> screen = o.screen.value_or(std::array<double, 3>{
        kDefaultScreen[0], kDefaultScreen[0] * o.size.height / o.size.width, kDefaultScreen[2]});
    if (o.screen && std::abs(screen[0] / screen[1] - double(o.size.width) / o.size.height) > 0.01 *
                                                                                           screen[0] / screen[1])
        std::fprintf(stderr, "vergence: warning: --size %dx%d does not have the screen's aspect "
                             "(%.3f x %.3f m): pixels will not be square\n",
                     o.size.width, o.size.height, screen[0], screen[1]);
    auto rig = stereo::StereoRig::for_screen(stereo::centred_screen(screen[0], screen[1]));
    rig.set_ipd(o.ipd_mm / 1000.0);
    rig.set_convergence(o.convergence_m);
    rig.set_clip(0.02, 200.0);

    auto tracker = make_tracker(o.tracker, screen[2]);
    if (!tracker) return fail(tracker.error().message);

    const std::int64_t frames =
        o.frames >= 0 ? o.frames : (window ? 0 : kDefaultHeadlessFrames);
    if (!window && frames == 0) return fail("--frames 0 (until closed) needs a window");

    // Output folder: always headless, only with --out in a window.
    std::optional<OutputDir> out;
    if (!window || !o.out_dir.empty()) {
        auto dir = OutputDir::prepare(o.out_dir.empty() ? "vergence-out/" + o.scene : o.out_dir);
        if (!dir) return fail(dir.error().message);
        out = std::move(*dir);
    }

    DemoClient* client_ptr = nullptr;
    std::unique_ptr<runtime::GlContext> gl;
    if (window) {
        runtime::WindowOptions wo;
        wo.size = stereo::composed_extent(o.mode, o.size);
        wo.title = "Vergence: " + o.scene;
        wo.quad_buffer = o.mode == OutputMode::quad_buffer;
        wo.on_key = [&client_ptr](runtime::Key k) {
            if (client_ptr) client_ptr->on_key(k);
        };
        auto ctx = runtime::create_window_context(wo);
        if (!ctx) {
            if (out) out->abandon();
            return fail(ctx.error().message);
        }
        gl = std::move(*ctx);
    } else {
        auto ctx = runtime::create_headless_context();
        if (!ctx) {
            if (out) out->abandon();
            return fail(ctx.error().message);
        }
        gl = std::move(*ctx);
    }
    auto renderer = runtime::Renderer::create();
    auto compositor = runtime::Compositor::create();
    if (!renderer || !compositor) {
        if (out) out->abandon();
        return fail(!renderer ? renderer.error().message : compositor.error().message);
    }

    const bool virtual_time =
        o.clock == ClockKind::virtual_clock || (o.clock == ClockKind::automatic && !window);
    SteadyClock stopwatch;
    VirtualClock virtual_clock(0);
    SteadyClock steady;
    Clock& timeline = virtual_time ? static_cast<Clock&>(virtual_clock) : steady;
    runtime::FrameLoopConfig cfg;
    cfg.display_rate_hz = o.rate_hz;
    cfg.update_rate_hz = o.update_rate_hz;
    cfg.frame_count = frames;
    runtime::FrameLoop loop(timeline, cfg);
    (*tracker)->set_epoch(loop.origin());

    sims::DemoScene demo = info->build();
    {
        std::vector<runtime::DrawItem> items;
        demo.scene->collect(items);
        if (auto s = (*renderer)->prepare(*demo.scene, items); !s) {
            if (out) out->abandon();
            return fail(s.error().message);
        }
    }
    DemoClient client(o, std::move(demo), std::move(*tracker), std::move(rig), *gl, std::move(*renderer),
                      std::move(*compositor), out, stopwatch, frames, loop.origin());
    client_ptr = &client;
    loop.run(client);
    client_ptr = nullptr;

    if (client.error()) {
        if (out) out->abandon();
        return fail(client.error()->message);
    }
    RunInfo ri;
    ri.scene = o.scene;
    ri.mode = std::string(stereo::mode_name(o.mode));
    ri.tracker = o.tracker;
    ri.clock = virtual_time ? "virtual" : "steady";
    ri.context = gl->description();
    ri.output_dir = out ? out->path() : "";
    ri.eye_width = o.size.width;
    ri.eye_height = o.size.height;
    const stereo::Extent fs = window ? gl->framebuffer_extent() : stereo::composed_extent(o.mode, o.size);
    ri.frame_width = fs.width;
    ri.frame_height = fs.height;
    ri.display_rate_hz = o.rate_hz;
    ri.update_rate_hz = o.update_rate_hz;
    ri.ipd_mm = o.ipd_mm;
    ri.auto_parallax = o.auto_parallax;
    ri.fixed_steps = loop.fixed_steps();
    ri.dropped_steps = loop.dropped_steps();
    ri.late_frames = loop.late_frames();
    ri.dropped_slots = loop.dropped_slots();
    ri.frames_written = client.frames_written();
    if (out) {
        if (auto s = write_stats_json(out->file("stats.json"), ri, client.records()); !s)
            return fail(s.error().message);
    }
    print_summary(ri, client.records());
    return 0;
}

}  // namespace vergence::app
