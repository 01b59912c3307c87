#include "application/app_client.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "application/display_file.h"
#include "application/options.h"
#include "application/signal_block.h"
#include "devices/pose.h"
#include "runtime/display/xr_display.h"
#include "runtime/scene/depth_range.h"

namespace vergence::application {

using stereo::OutputMode;

void ProgressBar::update(std::int64_t done) {
    if (!enabled_ || (done % 5 != 0 && done != total_)) return;
    constexpr int kWidth = 40;
    const int filled = static_cast<int>(kWidth * done / total_);
    std::fprintf(stderr, "\r[%.*s%*s] %lld/%lld frames", filled, "########################################",
                 kWidth - filled, "", static_cast<long long>(done), static_cast<long long>(total_));
    if (done == total_) std::fprintf(stderr, "\n");
}

void ProgressBar::stopped(std::int64_t done) {
    if (enabled_ && done != total_) std::fprintf(stderr, "\n");
}

AppClient::AppClient(ClientSetup setup)
    : o_(setup.options), epoch_(setup.epoch), app_(setup.app), ctx_(setup.context), devices_(setup.devices),
      rig_(ctx_.rig()), display_(setup.display), renderer_(std::move(setup.renderer)), out_(std::move(setup.out)),
      stopwatch_(setup.stopwatch), auto_parallax_(o_.auto_parallax), rest_head_(setup.rest_head),
      screen_widths_px_(std::move(setup.screen_widths_px)), screens_(std::move(setup.screens)),
      screen_out_(std::move(setup.screen_out)), mouse_screen_(setup.mouse_screen),
      keep_outputs_(!o_.check_expected.empty() || !o_.write_expected.empty()),
      summary_(out_ ? FrameSummary::kUnbounded : FrameSummary::kDefaultCapacity), audio_(std::move(setup.audio)),
      xr_(setup.xr), progress_(setup.frame_count, !window() && setup.frame_count >= 300 && isatty(STDERR_FILENO)) {
    if (screen_widths_px_.empty()) screen_widths_px_.push_back(o_.size.width);
    if (screens_.empty()) screens_.push_back(0);
    room_eyes_.resize(rig_.screen_count());
    records_.resize(screens_.size());
}

// The slot has opened: drain the devices, then act on the controller's bindings.
void AppClient::begin_frame(const runtime::FrameTiming&) {
    {
        const StopSignalsBlocked blocked;  // a device bound now starts its reader thread
        devices_.hub->update(devices_.hub->clock().now());
    }
    if (xr_) xr_->after_drain();  // this frame's headset input reaches the next frame, as in its replay
    for (const std::string& m : devices_.hub->take_messages())
        std::fprintf(stderr, "%s: %s\n", program_name(), m.c_str());
    ctx_.apply_bindings();
}

void AppClient::fixed_update(std::int64_t step, Time t, double dt) {
    const Duration t0 = thread_cpu_time();
    // Pick behaviours move objects first,
    if (const std::optional<runtime::MouseState> m = shared_inputs_ ? shared_mouse_ : window_mouse()) {
        const stereo::OutputMode mode = o_.room ? o_.room->screens.at(mouse_screen_).mode : ctx_.output_mode();
        const MousePointer mouse{*m, rig_.screen(mouse_screen_), centre_eye_, mode, mouse_pixels_per_radian_};
        ctx_.pointers().update(step, t, ctx_.scene(), ctx_.platform(), *devices_.hand, &mouse);
    } else {
        ctx_.pointers().update(step, t, ctx_.scene(), ctx_.platform(), *devices_.hand, nullptr);
    }
    // then the scene animates (and tests collisions), its time counted from the run's start,
    ctx_.scene().update(t - epoch_);
    // then the application takes its own step.
    app_.fixed_update(ctx_, {step, t - epoch_, dt});
    update_ns_ += thread_cpu_time() - t0;
}

void AppClient::frame(const runtime::FrameTiming& timing) {
    FrameClock clock;
    clock.start = stopwatch_.now();
    clock.cpu_start = thread_cpu_time();
    runtime::FrameRecord rec;
    rec.index = timing.index;
    rec.display_time = timing.display_time;
    rec.fixed_steps = timing.fixed_steps;
    rec.dropped_slots = timing.dropped_slots;
    rec.interval_ms = last_start_ ? to_millis(clock.start - *last_start_) : 0.0;
    rec.update_ms = to_millis(update_ns_);
    update_ns_ = 0;
    last_start_ = clock.start;

    if (display_) display_->begin_frame(timing.display_time);
    app_.frame(ctx_, {timing.index, timing.display_time - epoch_});
    const Time latched = devices_.hub->clock().now();
    devices::PoseSample head = latch_head(timing.display_time);
    rec.latch_to_display_ms = to_millis(timing.display_time - latched);
    device_outputs_.feed(devices_, head.pose);
    // A headset's eyes are the runtime's views of this frame; a screen's, the rig's: every
    // screen's of the room, from the one head pose.
    if (xr_) room_eyes_[0] = runtime::xr_eyes(xr_->frame().views, xr_->offset(), rig_.near_clip(), rig_.far_clip());
    else
        for (std::size_t i = 0; i < room_eyes_.size(); ++i)
            room_eyes_[i] = rig_.eyes(head.pose.position, head.pose.orientation, i);
    // The view-dependent scene (billboards, levels of detail, particles) follows the first
    // screen's centre eye, one state for the whole room.
    update_viewer(room_eyes_[0]);
    ctx_.scene().collect(items_);
    frame_recs_.assign(screens_.size(), rec);
    check_parallax(head, frame_recs_);

    // --late-latch: the devices read once more and the head latched again just before the draw;
    // what the frame drew from (the scene's view, the parallax) stays the first latch's.
    if (o_.late_latch && display_) {
        {
            const StopSignalsBlocked blocked;
            devices_.hub->update(devices_.hub->clock().now());
        }
        const Time relatched = devices_.hub->clock().now();
        head = latch_head(timing.display_time);
        for (std::size_t d = 0; d < screens_.size(); ++d)
            drawn_eyes_[d] = rig_.eyes(head.pose.position, head.pose.orientation, screens_[d]);
        for (runtime::FrameRecord& r : frame_recs_) r.latch_to_display_ms = to_millis(timing.display_time - relatched);
    }

    clock.finished = stopwatch_.now();
    clock.cpu_submitted = thread_cpu_time();
    // A frame the runtime says not to render is submitted empty (and a replay of it draws
    // nothing either). A frame --render-every skips does no GL work and presents nothing.
    const bool draw = display_ && timing.index % o_.render_every == 0;
    if (draw && (!xr_ || xr_->frame().should_render)) render(head, timing.index, frame_recs_, clock);
    else if (draw) display_->present();
    const Time end = stopwatch_.now();

    // CPU: this thread's own time (llvmpipe's threads and waits for them excluded);
    // GPU: the rest of the time until glFinish returned.
    for (std::size_t d = 0; d < frame_recs_.size(); ++d) {
        runtime::FrameRecord& r = frame_recs_[d];
        r.render_cpu_ms = to_millis(clock.cpu_submitted - clock.cpu_start);
        r.gpu_ms = std::max(0.0, to_millis(clock.finished - clock.start) - r.render_cpu_ms);
        r.output_ms = to_millis(end - clock.finished);
        r.frame_ms = to_millis(end - clock.start) + r.update_ms;
        r.mode = std::string(stereo::mode_name(o_.room ? o_.room->screens.at(screens_[d]).mode : ctx_.output_mode()));
        r.fog = std::string(runtime::fog_mode_name(ctx_.scene().fog.mode));
        r.ipd_mm = rig_.ipd() * 1000.0;
    }
    // A frame's record and outputs stay only where something writes them (stats.json in the
    // output folder; --write-expected, --check): a window run without those, which may
    // run for hours, keeps only the summary's bounded share. The summary is the first screen's
    // frame with every screen's draws; the frame's hash, every screen's combined.
    runtime::FrameRecord all = frame_recs_[0];
    for (std::size_t i = 1; i < frame_recs_.size(); ++i) {
        all.drawn += frame_recs_[i].drawn;
        all.culled += frame_recs_[i].culled;
        all.triangles += frame_recs_[i].triangles;
        all.draw_calls += frame_recs_[i].draw_calls;
        all.upload_bytes += frame_recs_[i].upload_bytes;
        all.hash = (all.hash ^ frame_recs_[i].hash) * 0x100000001b3ULL;
    }
    summary_.add(all);
    if (out_ || !screen_out_.empty())
        for (std::size_t i = 0; i < frame_recs_.size(); ++i) records_[i].push_back(frame_recs_[i]);
    if (keep_outputs_) outputs_.push_back(frame_output(timing, head, all.hash));
    if (audio_) write(audio_->mix(timing.index, ctx_.scene()));
    progress_.update(timing.index + 1);
}

// Latched as late as possible: at the predicted display time. Until a tracker has said
// anything, the head rests in front of the screen.
devices::PoseSample AppClient::latch_head(Time display_time) const {
    devices::PoseSample head;
    if (const devices::PoseHistory* h = devices_.head->poses()) head = h->at(display_time);
    // A 3-DOF tracker (an IMU) gives orientation only: its head rests there and turns.
    if (head.origin == devices::PoseOrigin::invalid || !(head.pose.validity & devices::kPositionValid))
        head.pose.position = rest_head_;
    if (head.origin == devices::PoseOrigin::invalid || !(head.pose.validity & devices::kOrientationValid))
        head.pose.orientation = glm::dquat(1, 0, 0, 0);
    return head;
}

// Billboards, levels of detail and particle quads follow the centre eye, so both eyes see
// the same; the view's axes are the screen's (Kooima's projection). The listener too.
void AppClient::update_viewer(const stereo::EyeViews& eyes) {
    centre_eye_ = eyes.centre.position;
    const glm::dmat4 w = ctx_.platform().world_from_tracking();
    const glm::dmat3 axes = glm::transpose(glm::dmat3(eyes.centre.view));  // tracking axes of the view
    runtime::Viewer viewer;
    viewer.eye = glm::dvec3(w * glm::dvec4(eyes.centre.position, 1.0));
    viewer.right = glm::normalize(ctx_.platform().orientation * axes[0]);
    viewer.up = glm::normalize(ctx_.platform().orientation * axes[1]);
    viewer.pixels_per_radian =
        screen_widths_px_[0] * std::max(rig_.screen().distance(eyes.centre.position), 1e-3) / rig_.screen().width_m();
    pixels_per_radian_ = viewer.pixels_per_radian;
    const stereo::Screen& mouse_screen = rig_.screen(mouse_screen_);
    mouse_pixels_per_radian_ = screen_widths_px_.at(mouse_screen_) *
                               std::max(mouse_screen.distance(eyes.centre.position), 1e-3) / mouse_screen.width_m();
    ctx_.scene().update_view(viewer);
    if (audio_) audio_->listen(viewer.eye, -glm::normalize(ctx_.platform().orientation * axes[2]), viewer.up);
}

// Parallax of what each screen's centre eye sees; in automatic mode the eye separation
// shrinks until the scene fits the budget on every screen (one separation for the room, so
// the walls agree at their seams), and the eyes are made again.
void AppClient::check_parallax(const devices::PoseSample& head, std::vector<runtime::FrameRecord>& recs) {
    const glm::dmat4 tracking_from_world = ctx_.platform().tracking_from_world();
    const std::size_t n = room_eyes_.size();
    std::vector<stereo::ParallaxViewing> viewing(n);
    std::vector<std::optional<runtime::DepthRange>> ranges(n);
    std::optional<double> fitted;
    for (std::size_t i = 0; i < n; ++i) {
        const stereo::EyeViews& eyes = room_eyes_[i];
        viewing[i] = xr_ ? hmd_viewing(eyes) : screen_viewing(i);
        ranges[i] = runtime::visible_depth_range(items_, eyes.centre.view * tracking_from_world, eyes.centre.frustum);
        if (auto_parallax_ && ranges[i]) {
            const double e = stereo::fit_eye_separation(viewing[i], ranges[i]->near_m, ranges[i]->far_m, budget_);
            fitted = std::min(fitted.value_or(e), e);
        }
    }
    if (!xr_) screen_distance_m_ = viewing[0].screen_distance_m;
    if (fitted) {
        rig_.set_separation_scale(rig_.ipd() > 0 ? std::clamp(*fitted / rig_.ipd(), 1e-3, 1.0) : 1.0);
        for (std::size_t i = 0; i < n; ++i) room_eyes_[i] = rig_.eyes(head.pose.position, head.pose.orientation, i);
    }
    drawn_eyes_.resize(screens_.size());
    for (std::size_t d = 0; d < screens_.size(); ++d) {
        const std::size_t i = screens_[d];
        runtime::FrameRecord& rec = recs[d];
        drawn_eyes_[d] = room_eyes_[i];
        viewing[i].eye_separation_m = room_eyes_[i].eye_separation_m;
        rec.eye_separation_mm = room_eyes_[i].eye_separation_m * 1000.0;
        rec.convergence_m = viewing[i].convergence_m;
        if (!ranges[i]) continue;
        const auto report = stereo::parallax_report(viewing[i], ranges[i]->near_m, ranges[i]->far_m, budget_);
        rec.parallax_near_mm = report.nearest.mm;
        rec.parallax_far_mm = report.farthest.mm;
        rec.parallax_near_deg = report.nearest.degrees;
        rec.parallax_far_deg = report.farthest.degrees;
        rec.over_budget = report.over_budget();
        // Its remedies (--auto-parallax, --convergence, --ipd) are the runtime's on a headset.
        if (!xr_) warn_budget(report);
    }
}

// A screen seen from the centre eye: its distance (to its plane), width in metres and pixels.
stereo::ParallaxViewing AppClient::screen_viewing(std::size_t rig_screen) const {
    stereo::ParallaxViewing v;
    const stereo::Screen& screen = rig_.screen(rig_screen);
    v.ipd_m = rig_.ipd();
    v.screen_distance_m = std::max(screen.distance(room_eyes_[rig_screen].centre.position), 1e-3);
    v.convergence_m = rig_.convergence().value_or(v.screen_distance_m);
    v.screen_width_m = screen.width_m();
    v.screen_width_px = screen_widths_px_.at(rig_screen);
    return v;
}

// A headset's optics show each eye's image as a virtual screen at their focal distance, where
// the eyes focus whatever they converge on: that screen is what the parallax is measured on
// (P = e D (1/F - 1/z) with D = F, so the degrees are the vergence-accommodation mismatch),
// its width the left view's field of view at that distance, the separation the views'.
stereo::ParallaxViewing AppClient::hmd_viewing(const stereo::EyeViews& eyes) const {
    stereo::ParallaxViewing v;
    v.eye_separation_m = v.ipd_m = glm::length(eyes.right.position - eyes.left.position);
    v.screen_distance_m = v.convergence_m = kHmdFocalDistanceM;
    const stereo::Frustum& f = eyes.left.frustum;
    v.screen_width_m = (f.right - f.left) / f.near * kHmdFocalDistanceM;
    v.screen_width_px = xr_->width();
    return v;
}

namespace {

std::string numbered(const char* stem, std::int64_t i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s_%05lld.png", stem, static_cast<long long>(i));
    return buf;
}

}  // namespace

// The display's views rendered (each screen's into its record), composed and finished; then
// what the user asked for is read back and written, each screen's into its folder, and the
// frame is presented.
void AppClient::render(const devices::PoseSample& head, std::int64_t index, std::vector<runtime::FrameRecord>& recs,
                       FrameClock& clock) {
    display_->set_output_mode(ctx_.output_mode());
    const glm::dmat4 tracking_from_world = ctx_.platform().tracking_from_world();
    const std::span<const runtime::View> views =
        display_->views({head.pose.position, head.pose.orientation, drawn_eyes_[0], drawn_eyes_});
    auto camera = [&](const runtime::View& v) {
        runtime::EyeCamera cam;
        cam.view_from_world = v.eye.view * tracking_from_world;
        cam.projection = v.eye.projection;
        cam.eye_world = glm::dvec3(ctx_.platform().world_from_tracking() * glm::dvec4(v.eye.position, 1.0));
        return cam;
    };
    for (std::size_t i = 0; i < views.size(); ++i) {
        const runtime::View& v = views[i];
        runtime::DrawCounts counts;
        // A pair of views in the two layers of one target: both eyes in one pass.
        if (v.layer == 0 && i + 1 < views.size() && views[i + 1].layer == 1 && views[i + 1].target == v.target) {
            const runtime::EyeCamera both[2] = {camera(v), camera(views[i + 1])};
            counts = renderer_->render_stereo(ctx_.scene(), items_, both, *v.target);
            ++i;
        } else {
            counts = renderer_->render(ctx_.scene(), items_, camera(v), *v.target);
        }
        runtime::FrameRecord& rec = recs.at(v.screen);
        rec.drawn += counts.drawn;
        rec.culled += counts.culled;
        rec.triangles += counts.triangles;
        rec.draw_calls += counts.draw_calls;
        rec.upload_bytes += counts.upload_bytes;
    }
    display_->compose();
    clock.cpu_submitted = thread_cpu_time();
    display_->finish();
    clock.finished = stopwatch_.now();

    for (std::size_t s = 0; s < recs.size(); ++s) {
        const runtime::Image* image = display_->frame_image(s);
        if (!image) continue;
        recs[s].hash = runtime::image_hash(*image);
        OutputDir* dir = screen_dir(s);
        if (dir && o_.write_frames) {
            write(runtime::write_png(dir->file(numbered("frame", index)), *image));
            if (s == 0) ++frames_written_;
        }
        // Each eye image as left_N.png and right_N.png (a mono frame's centre eye is its left).
        for (std::size_t i = 0; dir && o_.save_eyes && i < views.size(); ++i) {
            if (views[i].screen != s) continue;
            const char* stem = views[i].eye.name == stereo::EyeName::right ? "right" : "left";
            write(runtime::write_png(dir->file(numbered(stem, index)), display_->view_image(i)));
        }
    }
    if (swap_barrier_) swap_barrier_();
    display_->present();
}

void AppClient::on_key(runtime::Key k) {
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
        case runtime::Key::next_mode: ctx_.set_output_mode(stereo::next_output_mode(ctx_.output_mode())); break;
        case runtime::Key::auto_parallax:
            auto_parallax_ = !auto_parallax_;
            if (!auto_parallax_) rig_.set_separation_scale(1.0);
            break;
        case runtime::Key::next_fog: {
            // none -> linear -> exp -> exp2 -> none
            runtime::FogMode& f = ctx_.scene().fog.mode;
            f = static_cast<runtime::FogMode>((static_cast<int>(f) + 1) % 4);
            break;
        }
        case runtime::Key::quit: quit_ = true; break;
    }
}

FrameOutput AppClient::frame_output(const runtime::FrameTiming& timing, const devices::PoseSample& head,
                                    std::uint64_t hash) {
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

void AppClient::warn_budget(const stereo::ParallaxReport& r) {
    if (r.over_budget() && !warned_) {
        std::fprintf(stderr,
                     "%s: warning: parallax over budget (crossed %.1f mm / %.2f deg, "
                     "uncrossed %.1f mm / %.2f deg; limits %.1f deg each): use --auto-parallax, "
                     "--convergence or a smaller --ipd\n",
                     program_name(), r.nearest.mm, r.nearest.degrees, r.farthest.mm, r.farthest.degrees,
                     budget_.crossed_deg);
        warned_ = true;
    }
}

}  // namespace vergence::application
