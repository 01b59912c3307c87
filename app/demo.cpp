// `vergence demo` (and `record`, `replay`): a demo scene viewed through the stereo rig from a
// head tracker behind the device hub, in a window or headless to PNG frames, driven by the
// frame loop; a controller flies the viewer and switches the stereo.
#include <pthread.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>

#include <glm/gtc/matrix_transform.hpp>

#include "base/clock.h"
#include "base/stop_request.h"
#include "devices/pose.h"
#include "interaction/pick_behaviors.h"
#include "interaction/pick_rays.h"
#include "interaction/pick_world.h"
#include "app/demo_devices.h"
#include "app/expected.h"
#include "app/demo_options.h"
#include "app/options.h"
#include "app/output_dir.h"
#include "app/stats_report.h"
#include "runtime/frame_loop.h"
#include "runtime/frame_stats.h"
#include "runtime/render/compositor.h"
#include "runtime/render/gl_context.h"
#include "runtime/render/renderer.h"
#include "runtime/scene/depth_range.h"
#include "runtime/scene/shapes.h"
#include "sims/scenes/demo_scenes.h"
#include "stereo/parallax.h"
#include "stereo/rig.h"

namespace vergence::app {
namespace {

using stereo::OutputMode;

constexpr std::int64_t kDefaultHeadlessFrames = 180;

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
    // Ends the bar's line when the run stops before its last frame.
    void stopped(std::int64_t done) {
        if (enabled_ && done != total_) std::fprintf(stderr, "\n");
    }

private:
    std::int64_t total_;
    bool enabled_;
};

// Threads started in its scope (the hub's device readers, libusb's event thread) inherit a
// signal mask with SIGINT and SIGTERM blocked, so a stop signal always reaches the frame
// loop's thread and never interrupts a reader's blocking read (hidapi reports an EINTR from
// poll as a failed read, and the hub would drop the device). A signal that comes meanwhile
// waits and is taken when the scope ends.
class StopSignalsBlocked {
public:
    StopSignalsBlocked() {
        sigset_t stop;
        sigemptyset(&stop);
        sigaddset(&stop, SIGINT);
        sigaddset(&stop, SIGTERM);
        pthread_sigmask(SIG_BLOCK, &stop, &saved_);
    }
    ~StopSignalsBlocked() { pthread_sigmask(SIG_SETMASK, &saved_, nullptr); }
    StopSignalsBlocked(const StopSignalsBlocked&) = delete;
    StopSignalsBlocked& operator=(const StopSignalsBlocked&) = delete;

private:
    sigset_t saved_;
};

// Everything one demo run holds; the frame loop drives it.
class DemoClient final : public runtime::FrameClient {
public:
    DemoClient(const DemoOptions& o, sims::DemoScene demo, DemoDevices& devices, stereo::StereoRig rig,
               runtime::GlContext* gl, std::unique_ptr<runtime::Renderer> renderer,
               std::unique_ptr<runtime::Compositor> compositor, std::optional<OutputDir> out,
               Clock& stopwatch, std::int64_t frame_count, Time epoch, double screen_distance_m)
        : o_(o), epoch_(epoch), demo_(std::move(demo)), devices_(devices), rig_(std::move(rig)), gl_(gl),
          renderer_(std::move(renderer)), compositor_(std::move(compositor)), out_(std::move(out)),
          stopwatch_(stopwatch), mode_(o.mode), auto_parallax_(o.auto_parallax), rest_distance_m_(screen_distance_m),
          keep_outputs_(!o.check_expected.empty() || !o.write_expected.empty()),
          summary_(out_ ? FrameSummary::kUnbounded : FrameSummary::kDefaultCapacity),
          progress_(frame_count, !(gl && gl->has_window()) && frame_count >= 300 && isatty(STDERR_FILENO)) {}

    // The slot has opened: drain the devices, then act on controller buttons (on press).
    void begin_frame(const runtime::FrameTiming&) override {
        {
            const StopSignalsBlocked blocked;  // a device bound now starts its reader thread
            devices_.hub->update(devices_.hub->clock().now());
        }
        for (const std::string& m : devices_.hub->take_messages()) std::fprintf(stderr, "vergence: %s\n", m.c_str());
        const devices::DeviceProxy& c = *devices_.controller;
        // Generic gamepads number their buttons; Sony's and Xbox pads have names.
        const bool b1 = c.button("button 1") || c.button("cross") || c.button("a"),
                   b2 = c.button("button 2") || c.button("square") || c.button("x"),
                   b3 = c.button("button 3") || c.button("triangle") || c.button("y");
        if (b1 && !buttons_[0]) mode_ = stereo::next_output_mode(mode_);
        if (b2 && !buttons_[1]) rig_.set_ipd(std::max(0.0, rig_.ipd() - 0.001));
        if (b3 && !buttons_[2]) rig_.set_ipd(std::min(0.1, rig_.ipd() + 0.001));
        buttons_ = {b1, b2, b3};
        // A tracked hand's buttons (on the controller), held: the first of grab, translate,
        // rotate, zoom. The change takes effect from the fixed step at the time it arrived
        // (the frame's steps may lie before it).
        using interaction::Manipulation;
        static constexpr std::array<std::pair<const char*, Manipulation>, 10> kHandButtons{{
            {"button 5", Manipulation::grab},      {"l1", Manipulation::grab},      {"lb", Manipulation::grab},
            {"button 6", Manipulation::translate}, {"r1", Manipulation::translate}, {"rb", Manipulation::translate},
            {"button 7", Manipulation::rotate},    {"l2 button", Manipulation::rotate},
            {"button 8", Manipulation::zoom},      {"r2 button", Manipulation::zoom}}};
        Manipulation held = Manipulation::none;
        Time latest = 0;
        for (const auto& [name, m] : kHandButtons) {
            const auto s = c.last(name);
            if (!s || s->kind != devices::ChannelKind::button) continue;
            latest = std::max(latest, s->arrival);
            if (s->value != 0 && held == Manipulation::none) held = m;
        }
        const Manipulation queued = held_changes_.empty() ? hand_held_ : held_changes_.back().second;
        if (held != queued) held_changes_.emplace_back(latest, held);
    }

    void fixed_update(std::int64_t step, Time t, double dt) override {
        const Duration t0 = thread_cpu_time();
        interact(step, t);                 // pick behaviours move objects first,
        demo_.scene->update(t - epoch_);  // then the scene animates (and tests collisions); its time counts from the run's start
        fly(dt);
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

        if (window()) gl_->poll_events();

        // Latch the head pose as late as possible: at the predicted display time. Until a
        // tracker has said anything, the head rests in front of the screen.
        devices::PoseSample head;
        if (const devices::PoseHistory* h = devices_.head->poses()) head = h->at(timing.display_time);
        // A 3-DOF tracker (an IMU) gives orientation only: its head rests there and turns.
        if (head.origin == devices::PoseOrigin::invalid || !(head.pose.validity & devices::kPositionValid))
            head.pose.position = {0, 0, rest_distance_m_};
        if (head.origin == devices::PoseOrigin::invalid || !(head.pose.validity & devices::kOrientationValid))
            head.pose.orientation = glm::dquat(1, 0, 0, 0);
        feed_outputs(head.pose);
        stereo::EyeViews eyes = rig_.eyes(head.pose.position, head.pose.orientation);
        centre_eye_ = eyes.centre.position;
        // Billboards, levels of detail and particle quads follow the centre eye, so both
        // eyes see the same; the view's axes are the screen's (Kooima's projection).
        {
            const glm::dmat4 w = demo_.platform.world_from_tracking();
            const glm::dmat3 axes = glm::transpose(glm::dmat3(eyes.centre.view));  // tracking axes of the view
            runtime::Viewer viewer;
            viewer.eye = glm::dvec3(w * glm::dvec4(eyes.centre.position, 1.0));
            viewer.right = glm::normalize(demo_.platform.orientation * axes[0]);
            viewer.up = glm::normalize(demo_.platform.orientation * axes[1]);
            viewer.pixels_per_radian = o_.size.width * std::max(rig_.screen().distance(eyes.centre.position), 1e-3) /
                                       rig_.screen().width_m();
            pixels_per_radian_ = viewer.pixels_per_radian;
            demo_.scene->update_view(viewer);
            if (audio_) {
                const glm::dvec3 forward = -glm::normalize(demo_.platform.orientation * axes[2]);
                audio_->set_listener(viewer.eye, forward, viewer.up);
            }
        }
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

        Time finished = stopwatch_.now();
        Duration cpu_submitted = thread_cpu_time();
        const stereo::EyesNeeded need = stereo::eyes_needed(mode_);
        if (gl_) {
            // Render the eyes the mode needs, then compose.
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
            if (window()) {
                output_size = gl_->framebuffer_extent();
            } else {
                if (!output_ || output_->size() != frame_size)
                    output_ = std::make_unique<runtime::RenderTarget>(frame_size, runtime::RenderTarget::Format::rgba8);
                output_fbo = output_->framebuffer();
            }
            if (mode_ == OutputMode::quad_buffer) {
                compositor_->compose(OutputMode::left, left_target_.get(), nullptr, 0, output_size, GL_BACK_LEFT);
                compositor_->compose(OutputMode::left, right_target_.get(), nullptr, 0, output_size, GL_BACK_RIGHT);
            } else {
                if (window()) glDrawBuffer(GL_BACK);
                compositor_->compose(mode_, first, second, output_fbo, output_size);
            }
            cpu_submitted = thread_cpu_time();
            glFinish();
            finished = stopwatch_.now();

            // Read back and write what the user asked for.
            if (!window() || out_) {
                const GLenum buffer = !window() ? GL_COLOR_ATTACHMENT0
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

        }
        if (window()) gl_->swap_buffers();
        const Time end = stopwatch_.now();

        // CPU: this thread's own time (llvmpipe's threads and waits for them excluded);
        // GPU: the rest of the time until glFinish returned.
        rec.render_cpu_ms = to_millis(cpu_submitted - cpu_start);
        rec.gpu_ms = std::max(0.0, to_millis(finished - start) - rec.render_cpu_ms);
        rec.output_ms = to_millis(end - finished);
        rec.frame_ms = to_millis(end - start) + rec.update_ms;
        rec.mode = std::string(stereo::mode_name(mode_));
        rec.fog = std::string(runtime::fog_mode_name(demo_.scene->fog.mode));
        rec.ipd_mm = rig_.ipd() * 1000.0;
        rec.eye_separation_mm = eyes.eye_separation_m * 1000.0;
        rec.convergence_m = viewing.convergence_m;
        // A frame's record and outputs stay only where something writes them (stats.json in the
        // output folder; --write-expected, --check): a window run without those, which may
        // run for hours, keeps only the summary's bounded share.
        summary_.add(rec);
        if (out_) records_.push_back(rec);
        if (keep_outputs_) outputs_.push_back(frame_output(timing, head, rec.hash));
        if (audio_) mix_audio(timing.index);
        progress_.update(timing.index + 1);
    }

    bool running() const override { return !quit_ && !error_ && !(window() && gl_->close_requested()); }
    bool window() const { return gl_ && gl_->has_window(); }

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
            case runtime::Key::next_fog: {
                // none -> linear -> exp -> exp2 -> none
                runtime::FogMode& f = demo_.scene->fog.mode;
                f = static_cast<runtime::FogMode>((static_cast<int>(f) + 1) % 4);
                break;
            }
            case runtime::Key::quit: quit_ = true; break;
        }
    }

    // Every frame's record when there is an output folder (for stats.json), else none.
    const std::vector<runtime::FrameRecord>& records() const { return records_; }
    const FrameSummary& summary() const { return summary_; }
    const std::vector<PickEventRecord>& pick_events() const { return pick_events_; }
    // Where the pick behaviours left what they moved (world matrices), in order of first move.
    std::vector<MovedNode> moved() const {
        std::vector<MovedNode> out;
        for (const runtime::Transform* t : moved_) out.push_back({t->name(), runtime::world_matrix(*t)});
        return out;
    }
    // Every frame's outputs with --write-expected or --check, else none.
    const std::vector<FrameOutput>& outputs() const { return outputs_; }
    void set_audio(std::unique_ptr<runtime::AudioRenderer> a, runtime::WavWriter wav) {
        audio_ = std::move(a);
        wav_.emplace(std::move(wav));
        for (const runtime::SceneSound& s : demo_.scene->sounds) audio_->add(s.sound);
    }
    // The WAV file's header, then the file in place.
    Status finish_audio() { return wav_->finish(); }
    std::uint64_t audio_frames() const { return audio_mixed_; }
    std::int64_t frames_written() const { return frames_written_; }
    const std::optional<Error>& error() const { return error_; }
    void stopped(std::int64_t frames_run) { progress_.stopped(frames_run); }

private:
    // Controller axes fly the viewer: x strafes, y moves forward (stick up is negative),
    // rz (a Sony pad's right stick) turns; a 3D mouse's navigation twist moves and turns
    // directly. 0.5 m/s and 45 degrees/s of the tracking space at full deflection.
    // What a CAN description's outputs are fed from ("from"): the head pose, or a centring
    // torque of 5 Nm per unit of steering for a force-feedback wheel.
    void feed_outputs(const devices::Pose& head) {
        const devices::DeviceProxy& c = *devices_.controller;
        if (devices_.can_outputs.empty() || !c.connected()) return;
        const glm::dvec3 e = glm::eulerAngles(head.orientation);  // pitch (x), yaw (y), roll (z)
        for (const auto& out : devices_.can_outputs) {
            std::optional<double> v;
            if (out.from == "steering.centering") v = -5.0 * c.axis("steering").value_or(0);
            else if (out.from == "head.position.x") v = head.position.x;
            else if (out.from == "head.position.y") v = head.position.y;
            else if (out.from == "head.position.z") v = head.position.z;
            else if (out.from == "head.pitch") v = glm::degrees(e.x);
            else if (out.from == "head.yaw") v = glm::degrees(e.y);
            else if (out.from == "head.roll") v = glm::degrees(-e.z);
            if (!v) continue;
            if (Status st = devices_.hub->set_output(c.handle(), out.name, *v); !st && !output_warned_) {
                std::fprintf(stderr, "vergence: %s\n", st.error().message.c_str());
                output_warned_ = true;
            }
        }
    }

    void fly(double dt) {
        const devices::DeviceProxy& c = *devices_.controller;
        if (!c.connected()) return;
        auto axis = [&](const char* a, const char* b) { return c.axis(a).value_or(c.axis(b).value_or(0)); };
        // A device whose messages stopped (a CAN bus gone quiet) steers nothing.
        if (c.status().rfind("stale", 0) == 0) return;
        glm::dvec3 move(axis("x", "left x"), 0, axis("y", "left y"));
        double yaw_rate = -axis("rz", "right x");
        if (const auto steering = c.axis("steering")) {
            // A wheel and pedals: the wheel turns the view (right is clockwise from above),
            // the throttle drives forward and the brake backs off.
            yaw_rate = -*steering;
            move = {0, 0, -(c.axis("throttle").value_or(0) - c.axis("brake").value_or(0))};
        }
        if (const auto nav = c.last("navigation")) {
            move = nav->pose.linear_velocity;
            yaw_rate = nav->pose.angular_velocity.y;
        }
        runtime::ViewPlatform& p = demo_.platform;
        const double speed = 0.5 * p.world_units_per_metre * dt;
        const glm::dvec3 delta = p.orientation * (move * speed);
        if (o_.collide && glm::length(delta) > 0) {
            // The viewer is a capsule 0.25 m in radius and 1 m tall (in tracking metres)
            // around the tracking origin, sliding along what it meets.
            pick_world_.sync(*demo_.scene);
            p.origin = pick_world_.slide(p.origin, delta, 0.25 * p.world_units_per_metre, 0.5 * p.world_units_per_metre);
        } else {
            p.origin += delta;
        }
        const double turn = yaw_rate * glm::radians(45.0) * dt;
        if (turn != 0) p.orientation = glm::normalize(glm::angleAxis(turn, glm::dvec3(0, 1, 0)) * p.orientation);
    }

    // The pointers this step: a tracked hand (with the controller's buttons 5-8) and, in a
    // window, the mouse (left rotates, right translates, middle zooms, as in Java 3D).
    void interact(std::int64_t step, Time t) {
        while (!held_changes_.empty() && held_changes_.front().first <= t) {
            hand_held_ = held_changes_.front().second;
            held_changes_.pop_front();
        }
        const runtime::ViewPlatform& p = demo_.platform;
        const glm::dmat4 w = p.world_from_tracking();
        const devices::PoseHistory* h = devices_.hand->connected() ? devices_.hand->poses() : nullptr;
        if (h) {
            const devices::PoseSample s = h->at(t);
            if (s.origin != devices::PoseOrigin::invalid && (s.pose.validity & devices::kPositionValid)) {
                interaction::Pointer ptr;
                ptr.position = glm::dvec3(w * glm::dvec4(s.pose.position, 1.0));
                ptr.orientation = p.orientation * s.pose.orientation;
                ptr.ray = interaction::ray_from_pose(ptr.position, ptr.orientation);
                ptr.held = hand_held_;
                show_pointer(ptr);
                report("hand", hand_behaviors_.update(*demo_.scene, ptr, step), hand_behaviors_.target());
            }
        }
        if (window()) {
            const runtime::MouseState m = gl_->mouse();
            if (m.window.width <= 0 || m.window.height <= 0) return;
            const stereo::Screen& sc = rig_.screen();
            interaction::Pointer ptr;
            ptr.cursor = glm::dvec2(m.x, m.y);
            ptr.ray = interaction::mouse_ray(sc, centre_eye_, interaction::screen_point(mode_, m.window, *ptr.cursor), p);
            ptr.position = ptr.ray.origin;
            ptr.orientation = p.orientation;
            ptr.screen_right = p.orientation * glm::normalize(sc.lower_right - sc.lower_left);
            ptr.screen_up = p.orientation * glm::normalize(sc.upper_left - sc.lower_left);
            using interaction::Manipulation;
            ptr.held = m.left ? Manipulation::rotate : m.right ? Manipulation::translate : m.middle ? Manipulation::zoom
                                                                                                  : Manipulation::none;
            // Java 3D's PickCanvas tolerance: two pixels of the eye image around the cursor.
            mouse_behaviors_.set_tolerance(2 / pixels_per_radian_);
            report("mouse", mouse_behaviors_.update(*demo_.scene, ptr, step), mouse_behaviors_.target());
        }
    }

    // This frame's share of the audio: the sounds where their nodes are now, mixed up to the
    // end of the frame's slot (sample counts rounded on the whole run's timeline).
    void mix_audio(std::int64_t index) {
        for (std::size_t i = 0; i < demo_.scene->sounds.size(); ++i) {
            const runtime::SceneSound& s = demo_.scene->sounds[i];
            const glm::dmat4 m = s.at ? runtime::world_matrix(*s.at) : glm::dmat4(1.0);
            audio_->sound(i).position = glm::dvec3(m * glm::dvec4(s.sound.position, 1.0));
        }
        const auto until = static_cast<std::uint64_t>(std::llround(static_cast<double>(index + 1) * audio_->rate() / o_.rate_hz));
        if (until <= audio_mixed_) return;
        audio_samples_.clear();
        audio_->render(static_cast<std::size_t>(until - audio_mixed_), audio_samples_);
        audio_mixed_ = until;
        if (auto s = wav_->append(audio_samples_); !s && !error_) error_ = s.error();
    }

    // The hand's ray, drawn: a thin unlit cylinder 0.5 m long from the hand along its -z,
    // on no pick layer (so it is neither picked nor in the way).
    void show_pointer(const interaction::Pointer& p) {
        if (!pointer_) {
            const double scale = demo_.platform.world_units_per_metre, length = 0.5 * scale;
            pointer_ = demo_.scene->root().add(std::make_unique<runtime::Transform>("hand pointer"));
            auto* along = pointer_->add(std::make_unique<runtime::Transform>(
                "hand ray", glm::rotate(glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -length / 2)), -M_PI / 2, glm::dvec3(1, 0, 0))));
            runtime::Material m;
            m.unlit = true;
            m.diffuse = {0.2f, 0.9f, 1.0f};
            auto mesh = std::make_shared<const runtime::Mesh>(runtime::make_cylinder(0.002 * scale, length, 8));
            along->add(std::make_unique<runtime::Shape>("hand ray", mesh, m))->set_layers(0);
        }
        pointer_->set_matrix(glm::translate(glm::dmat4(1.0), p.position) * glm::mat4_cast(p.orientation));
    }

    void report(const char* pointer, const std::vector<interaction::ManipulationEvent>& events, const runtime::Transform* target) {
        for (const auto& e : events) {
            const char* kind = e.kind == interaction::ManipulationEvent::Kind::pick ? "pick" : "drop";
            std::printf("%s %s: %s (%s) by the %s at step %lld, [%.4f, %.4f, %.4f]\n", kind,
                        std::string(interaction::manipulation_name(e.manipulation)).c_str(), e.node.c_str(), e.shape.c_str(),
                        pointer, static_cast<long long>(e.step), e.point.x, e.point.y, e.point.z);
            pick_events_.push_back({pointer, e});
        }
        if (target && std::find(moved_.begin(), moved_.end(), target) == moved_.end()) moved_.push_back(target);
    }

    FrameOutput frame_output(const runtime::FrameTiming& timing, const devices::PoseSample& head, std::uint64_t hash) {
        FrameOutput f;
        f.index = timing.index;
        f.display_time = timing.display_time - epoch_;
        f.head_position = head.pose.position;
        f.head_orientation = head.pose.orientation;
        f.head_origin = std::string(devices::pose_origin_name(head.origin));
        for (const auto& d : devices_.hub->devices()) {
            const auto* state = devices_.hub->channel_state(d.handle);
            const std::string dev = d.descriptor.role.empty() ? d.descriptor.path : d.descriptor.role;
            for (std::size_t i = 0; state && i < d.channels.size(); ++i) {
                const auto kind = d.channels[i].kind;
                if ((kind == devices::ChannelKind::axis || kind == devices::ChannelKind::button) && (*state)[i])
                    f.channels[dev + "/" + d.channels[i].name] = (*state)[i]->value;
            }
        }
        f.hash = hash;
        return f;
    }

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
    DemoDevices& devices_;
    stereo::StereoRig rig_;
    runtime::GlContext* gl_;  // null: --no-render
    std::unique_ptr<runtime::Renderer> renderer_;
    std::unique_ptr<runtime::Compositor> compositor_;
    std::optional<OutputDir> out_;
    Clock& stopwatch_;
    OutputMode mode_;
    bool auto_parallax_;
    double rest_distance_m_;
    bool keep_outputs_;
    FrameSummary summary_;
    std::array<bool, 3> buttons_{};
    bool output_warned_ = false;
    interaction::PickWorld pick_world_;  // --collide: the viewer slides along the scene; picking
    interaction::PickBehaviors hand_behaviors_{pick_world_}, mouse_behaviors_{pick_world_};
    interaction::Manipulation hand_held_ = interaction::Manipulation::none;
    std::deque<std::pair<Time, interaction::Manipulation>> held_changes_;  // from when
    glm::dvec3 centre_eye_{0.0};  // tracking space, at the last frame
    double pixels_per_radian_ = 1000;  // of an eye image at the centre eye, at the last frame
    std::vector<PickEventRecord> pick_events_;
    std::vector<const runtime::Transform*> moved_;
    runtime::Transform* pointer_ = nullptr;  // the hand's ray, once a hand is seen
    std::unique_ptr<runtime::AudioRenderer> audio_;  // --audio
    std::optional<runtime::WavWriter> wav_;          // where the sound goes, as it is mixed
    std::vector<float> audio_samples_;               // this frame's, stereo, interleaved
    std::uint64_t audio_mixed_ = 0;                  // sample frames so far
    std::vector<FrameOutput> outputs_;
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

// How many frames a replay runs: those whose display time is at or before the session's end
// at the replay's rate (frame n is shown at slot n + 1, runtime/frame_loop.h), at most
// `frames` when that is not 0 (replay --frames). A finished session ends at its duration_s,
// its last frame's display time: at the recorded rate, exactly the frames it ran, at another
// rate the same length of time. A session cut short (SIGKILL, a crash) never wrote its end:
// its streams say where it ended, and the replay says so once instead of freezing the head
// for the rest of the command. A session written before sessions kept their frame count
// (`frames` 0 with a duration) runs `frames`, its command's.
Result<std::int64_t> replay_frames(const devices::replay::ReplaySource& replay, std::int64_t frames, double rate_hz,
                                   const std::string& dir) {
    const devices::record::Session& s = replay.session();
    if (s.finished() && s.frames == 0) return frames;
    const Time end = s.finished() ? from_seconds(s.duration_s) : replay.duration();
    const std::int64_t covered = grid_ticks_until(0, end, rate_hz) - 1;
    const std::string ends = devices::record::format_seconds(end) + " s";
    if (covered == 0 && !s.finished())
        return Error{replay.last_stream() + " ends at " + ends +
                     ": the session was cut short before its first frame was shown; there is nothing to replay"};
    if (covered == 0) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "ends at %s, before the first frame at --rate %g is shown (at %.9g s); "
                      "nothing to replay at this rate: give a higher --rate", ends.c_str(), rate_hz, 1 / rate_hz);
        return Error{dir + "/session.json: the session " + buf};
    }
    if (frames != 0 && frames <= covered) return frames;
    if (covered > kMaxFrames) {
        char buf[200];
        std::snprintf(buf, sizeof buf, " at %g Hz: %lld frames to the session's end at %s; a run has 1 to %lld frames: "
                      "give --frames or a lower --rate", rate_hz, static_cast<long long>(covered), ends.c_str(),
                      static_cast<long long>(kMaxFrames));
        return Error{"replay " + dir + buf};
    }
    if (!s.finished()) {
        char when[32];
        std::snprintf(when, sizeof when, "%.3f", to_seconds(end));
        std::fprintf(stderr, "vergence: warning: %s ends at %s s; the session was cut short: replaying %lld frames\n",
                     replay.last_stream().c_str(), when, static_cast<long long>(covered));
    }
    return covered;
}

}  // namespace

void list_demos() {
    for (const auto& d : sims::demo_scenes())
        std::printf("%-12s %s\n", std::string(d.name).c_str(), std::string(d.description).c_str());
    std::printf("%-12s %s\n", "gltf", "any glTF 2.0 model (--model FILE [--clip NAME]), animated");
}

int run_demo(const DemoOptions& o) {
    // From here a first SIGINT or SIGTERM only asks the run to end (a second ends it at once).
    install_stop_handlers();
    const sims::DemoInfo* info = sims::find_demo(o.scene);
    if (!info && o.scene != "gltf") {
        std::string names;
        for (const auto& d : sims::demo_scenes()) names += (names.empty() ? "" : ", ") + std::string(d.name);
        return fail("unknown scene '" + o.scene + "'; choose one of: " + names + ", gltf (vergence demo --list)");
    }
    if (o.scene == "gltf" && o.model.empty()) return fail("demo gltf needs --model FILE (a .gltf or .glb)");
    if (o.scene != "gltf" && (!o.model.empty() || !o.clip.empty())) return fail("--model and --clip are for demo gltf");
    if (o.particles && o.scene != "sparkler") return fail("--particles is for demo sparkler");
    if (o.particles > 10'000'000) return fail("--particles " + std::to_string(o.particles) + ": at most 10000000");
    // The model first: a bad file fails before any window opens.
    std::optional<sims::DemoScene> gltf_scene;
    if (o.scene == "gltf") {
        auto s = sims::build_gltf(o.model, o.clip, o.skinning == "dqs");
        if (!s) return fail(s.error().message);
        gltf_scene = std::move(*s);
    }
    bool window = o.display == DisplayKind::window;
    if (o.display == DisplayKind::automatic) window = runtime::display_available();
    if (!o.render && o.display == DisplayKind::window) return fail("--no-render and --window exclude each other");
    if (!o.render) window = false;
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

    std::int64_t frames = o.frames >= 0 ? o.frames : (window ? 0 : kDefaultHeadlessFrames);
    if (!window && frames == 0 && o.replay_dir.empty()) return fail("--frames 0 (until closed) needs a window");

    // Every file and folder the run reads or writes is checked before anything runs, so a bad
    // one fails at once and not after the whole run; nothing in them changes yet.
    std::vector<FrameOutput> expected;
    if (!o.check_expected.empty()) {
        auto e = read_expected(o.check_expected);
        if (!e) return fail("--check: " + e.error().message);
        expected = std::move(*e);
    }
    if (!o.write_expected.empty())
        if (auto s = check_expected_output(o.write_expected); !s) return fail("--write-expected: " + s.error().message);
    if (!o.audio.empty())
        if (auto s = check_output_file(o.audio); !s) return fail("--audio: " + s.error().message);
    // A recording's folder: an earlier session there stays whole until the recording starts.
    std::optional<SessionFolder> session;
    std::vector<SessionFolder::File> session_files;
    if (!o.record_dir.empty()) {
        auto f = SessionFolder::check(o.record_dir);
        if (!f) return fail(f.error().message);
        session = std::move(*f);
        if (!o.can_device.empty()) {
            auto files = session_can_files(o.can_device);
            if (!files) {
                session->abandon();
                return fail(files.error().message);
            }
            session_files = std::move(*files);
        }
    }
    std::optional<OutputDir> out;
    // A failure before the first frame takes back the folders the run made and leaves what
    // was in them before as it was.
    auto fail_before_run = [&](const std::string& message) {
        if (out) out->abandon();
        if (session) session->abandon();
        return fail(message);
    };

    // Replays run on a virtual clock, paced to --speed (0: as fast as the machine allows).
    // Real devices (hid) live in real time: they need the steady clock.
    const bool real_devices = uses_real_devices(o);
    if (real_devices && o.clock == ClockKind::virtual_clock)
        return fail_before_run("--clock virtual cannot read real devices (--controller/--tracker hid...): use --clock steady");
    const bool virtual_time = !o.replay_dir.empty() || o.clock == ClockKind::virtual_clock ||
                              (o.clock == ClockKind::automatic && !window && !real_devices);
    SteadyClock stopwatch;
    VirtualClock virtual_clock(0);
    PacedClock paced_clock(0, o.replay_speed > 0 ? o.replay_speed : 1.0);
    SteadyClock steady;
    Clock& timeline = !o.replay_dir.empty() && o.replay_speed > 0 ? static_cast<Clock&>(paced_clock)
                      : virtual_time                             ? static_cast<Clock&>(virtual_clock)
                                                                 : steady;
    const Time epoch = timeline.now();  // the run's start: the loop's origin, time 0 of the streams
    auto devices = [&] {
        const StopSignalsBlocked blocked;  // sources may start threads (libusb's events)
        return make_demo_devices(o, timeline, virtual_time, epoch, screen[2]);
    }();
    if (!devices) return fail_before_run(devices.error().message);
    if (devices->replay) {
        for (const std::string& w : devices->replay->warnings()) std::fprintf(stderr, "vergence: warning: %s\n", w.c_str());
        if (!o.replay_dir.empty()) {
            auto n = replay_frames(*devices->replay, frames, o.rate_hz, o.replay_dir);
            if (!n) return fail_before_run(n.error().message);
            frames = *n;
            if (!window && frames == 0) return fail_before_run("--frames 0 (until closed) needs a window");
        }
    }
    runtime::FrameLoopConfig cfg;
    cfg.display_rate_hz = o.rate_hz;
    cfg.update_rate_hz = o.update_rate_hz;
    cfg.frame_count = frames;
    runtime::FrameLoop loop(timeline, cfg, epoch);

    // Output folder: always headless, only with --out in a window.
    if (!window || !o.out_dir.empty()) {
        auto dir = OutputDir::prepare(o.out_dir.empty() ? "vergence-out/" + o.scene : o.out_dir);
        if (!dir) return fail_before_run(dir.error().message);
        out = std::move(*dir);
    }

    DemoClient* client_ptr = nullptr;
    std::unique_ptr<runtime::GlContext> gl;
    std::unique_ptr<runtime::Renderer> renderer;
    std::unique_ptr<runtime::Compositor> compositor;
    sims::DemoScene demo = gltf_scene ? std::move(*gltf_scene)
                           : o.particles ? sims::build_sparkler_with(o.particles)
                                         : info->build();
    if (!o.fog.empty()) {
        for (int m = 0; m < 4; ++m)
            if (runtime::fog_mode_name(static_cast<runtime::FogMode>(m)) == o.fog) demo.scene->fog.mode = static_cast<runtime::FogMode>(m);
    }
    if (o.render) {
        auto ctx = Result<std::unique_ptr<runtime::GlContext>>(Error{""});
        if (window) {
            runtime::WindowOptions wo;
            wo.size = stereo::composed_extent(o.mode, o.size);
            wo.title = "Vergence: " + o.scene;
            wo.quad_buffer = o.mode == OutputMode::quad_buffer;
            wo.on_key = [&client_ptr](runtime::Key k) {
                if (client_ptr) client_ptr->on_key(k);
            };
            ctx = runtime::create_window_context(wo);
        } else {
            ctx = runtime::create_headless_context();
        }
        if (!ctx) return fail_before_run(ctx.error().message);
        gl = std::move(*ctx);
        auto r = runtime::Renderer::create();
        auto c = runtime::Compositor::create();
        std::vector<runtime::DrawItem> items;
        demo.scene->collect(items);
        const Status prepared = r ? (*r)->prepare(*demo.scene, items) : Status(r.error());
        if (!r || !c || !prepared)
            return fail_before_run(!r ? r.error().message : !c ? c.error().message : prepared.error().message);
        renderer = std::move(*r);
        compositor = std::move(*c);
    }
    DemoClient client(o, std::move(demo), *devices, std::move(rig), gl.get(), std::move(renderer), std::move(compositor),
                      out, stopwatch, frames, loop.origin(), screen[2]);
    client_ptr = &client;
    if (!o.audio.empty()) {
        auto a = runtime::AudioRenderer::create_loopback();
        if (!a) return fail_before_run(a.error().message);
        auto wav = runtime::WavWriter::create(o.audio, (*a)->rate());
        if (!wav) return fail_before_run("--audio: " + wav.error().message);
        client.set_audio(std::move(*a), std::move(*wav));
    }

    // Everything before the first frame has passed: the run starts. An earlier run's frames
    // go, and the recording begins, an earlier session in its folder giving way to it. (A
    // stop asked for already ends the run before its first frame: nothing is recorded then,
    // and an earlier session stays.)
    if (session && stop_requested()) {
        session->abandon();
        session.reset();
    }
    if (session) {
        const Status started = session->start(session_files, [&]() -> Status {
            auto rec = devices::record::SessionRecorder::create(session->path(), timeline, epoch, o.command);
            if (!rec) return rec.error();
            devices->recorder = std::move(*rec);
            return {};
        });
        if (!started) return fail_before_run(started.error().message);
        devices->hub->set_tap(devices->recorder.get());
    }
    if (out) out->start();

    // SIGINT or SIGTERM ends the run before its next frame, and it closes as at its end.
    const runtime::LoopEnd end = loop.run(client, [] { return stop_requested() != 0; });
    client_ptr = nullptr;
    const int stop_signal = end == runtime::LoopEnd::stopped ? stop_requested() : 0;
    if (stop_signal) {
        client.stopped(loop.frames());
        const std::string of = frames > 0 ? " of " + std::to_string(frames) : "";
        std::fprintf(stderr, "vergence: stopped by %s at frame %lld%s; the %lld frames run are written and closed as at a normal end\n",
                     stop_signal_name(stop_signal), static_cast<long long>(loop.frames()), of.c_str(),
                     static_cast<long long>(loop.frames()));
    }
    // The devices close first: their reader threads end and the streams they were recording
    // are complete before the session says how long it was.
    devices->hub.reset();
    if (devices->recorder) {
        const Status finished = devices->recorder->finish(loop.last_display_time(), loop.frames());
        for (const std::string& m : devices->recorder->take_messages())
            std::fprintf(stderr, "vergence: warning: %s\n", m.c_str());
        if (!finished) {
            if (out) out->abandon();
            return fail(finished.error().message + " (the streams are complete; the session replays as one cut short)");
        }
    }

    // From here on a failure takes back the output folder; the recording is complete and stays.
    auto fail_after_run = [&](const std::string& message) {
        if (out) out->abandon();
        return fail(message);
    };
    if (client.error()) return fail_after_run(client.error()->message);
    RunInfo ri;
    ri.scene = o.scene;
    ri.mode = std::string(stereo::mode_name(o.mode));
    ri.tracker = o.tracker;
    ri.clock = virtual_time ? "virtual" : "steady";
    ri.context = gl ? gl->description() : "none (--no-render)";
    ri.output_dir = out ? out->path() : "";
    ri.eye_width = o.size.width;
    ri.eye_height = o.size.height;
    const stereo::Extent fs = window && gl ? gl->framebuffer_extent() : stereo::composed_extent(o.mode, o.size);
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
    ri.pick_events = client.pick_events();
    ri.moved = client.moved();
    if (stop_signal) ri.stopped_by = stop_signal_name(stop_signal);
    if (out)
        if (auto s = write_stats_json(out->file("stats.json"), ri, client.records()); !s) return fail_after_run(s.error().message);
    if (!o.audio.empty())
        if (auto s = client.finish_audio(); !s) return fail_after_run(s.error().message);
    if (!o.write_expected.empty())
        if (auto s = write_expected(o.write_expected, client.outputs()); !s) return fail_after_run(s.error().message);
    print_summary(ri, client.summary());
    if (!o.audio.empty())
        std::printf("  audio:  %s (%llu sample frames at 48000 Hz, stereo)\n", o.audio.c_str(),
                    static_cast<unsigned long long>(client.audio_frames()));
    if (!o.check_expected.empty()) {
        // A stopped replay is checked as far as it ran.
        const std::vector<FrameOutput>& actual = client.outputs();
        if (stop_signal && expected.size() > actual.size()) expected.resize(actual.size());
        if (auto diff = first_difference(expected, actual)) {
            std::fprintf(stderr, "vergence: replay check failed against %s: %s\n", o.check_expected.c_str(), diff->c_str());
            return 1;
        }
        std::printf("  check: all %zu frames equal %s%s\n", actual.size(), o.check_expected.c_str(),
                    stop_signal ? " (as far as the stopped run went)" : "");
    }
    return 0;
}

}  // namespace vergence::app
