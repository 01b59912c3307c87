#include "runtime/display/xr_display.h"

#include <glm/gtc/quaternion.hpp>

#include "base/clock.h"
#include "base/stop_request.h"
#include "stereo/frustum.h"
#include "stereo/rig.h"

namespace vergence::runtime {

Result<std::unique_ptr<XrDisplay>> XrDisplay::create(const XrDisplayOptions& options) {
    std::unique_ptr<XrDisplay> d(new XrDisplay());
    d->options_ = options;
    WindowOptions wo;
    wo.title = "Vergence: " + options.application_name + " (OpenXR mirror)";
    wo.on_key = options.on_key;
    auto context = options.mirror ? create_window_context(wo) : create_headless_context();
    if (!context) return context.error();
    d->context_ = std::move(*context);
    auto compositor = Compositor::create();
    if (!compositor) return compositor.error();
    d->compositor_ = std::move(*compositor);
    auto session = xr::Session::create(options.application_name, d->context_->glx());
    if (!session) return session.error();
    d->session_ = std::move(*session);
    return d;
}

XrDisplay::~XrDisplay() {
    for (const auto* fbos : {&compose_fbos_, &depth_fbos_})
        if (!fbos->empty()) glDeleteFramebuffers(static_cast<GLsizei>(fbos->size()), fbos->data());
    session_.reset();  // its swapchain textures live in the context
    scratch_.reset();
    targets_.clear();
    compositor_.reset();
}

std::string XrDisplay::description() const {
    return "OpenXR: " + session_->runtime_name() + " " + session_->runtime_version() + " on " + context_->description();
}

// Events first: a READY session is begun there. A session not running yet (IDLE until the
// runtime is ready, a headset not worn) or any more (STOPPING, until EXITING) is polled every
// 5 ms, as long as it takes or until SIGINT or SIGTERM; then the runtime's next frame.
std::optional<Time> XrDisplay::wait_frame() {
    SteadyClock clock;
    for (;;) {
        fail(session_->poll_events());
        if (session_->running() || session_->over() || error_ || stop_requested()) break;
        clock.sleep_until(clock.now() + 5'000'000);
    }
    if (!session_->running() || error_) return std::nullopt;
    auto f = session_->wait_frame();
    waited_ = clock.now();
    if (!f) {
        fail(f.error());
        return std::nullopt;
    }
    frame_ = std::move(*f);
    return frame_.display_time;
}

void XrDisplay::begin_frame(Time) {
    context_->poll_events();  // a mirror window's keys and close button
    if (session_->running()) fail(session_->begin_frame());
}

std::span<const View> XrDisplay::views(const ViewRequest& request) {
    views_.clear();
    if (!should_render()) return views_;
    const stereo::Eye* eyes[2] = {&request.eyes.left, &request.eyes.right};
    for (std::size_t i = 0; i < 2 && i < session_->view_count(); ++i) {
        if (targets_.size() <= i) targets_.resize(i + 1);
        const stereo::Extent size = output_extent(i);
        if (!targets_[i] || targets_[i]->size().width != size.width || targets_[i]->size().height != size.height)
            targets_[i] = std::make_unique<RenderTarget>(size, RenderTarget::Format::linear_with_depth);
        views_.push_back({*eyes[i], targets_[i].get(), 0});
    }
    return views_;
}

// Each eye into its swapchain image, as the headless path composes a single eye (`left`):
// linear light encoded to sRGB bytes, which the runtime reads the GL_SRGB8_ALPHA8 image as.
void XrDisplay::compose() {
    for (std::size_t i = 0; i < views_.size() && !error_; ++i) {
        auto image = session_->acquire(i);
        if (!image) {
            fail(image.error());
            return;
        }
        // One framebuffer per view, made once; this frame's image attached to it.
        if (compose_fbos_.size() <= i) compose_fbos_.resize(i + 1, 0);
        if (compose_fbos_[i] == 0) glGenFramebuffers(1, &compose_fbos_[i]);
        const GLuint fbo = compose_fbos_[i];
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, image->texture, 0);
        glDisable(GL_FRAMEBUFFER_SRGB);  // the compositor writes the encoded bytes itself
        compositor_->compose(stereo::OutputMode::left, views_[i].target, nullptr, fbo, {image->width, image->height});
        if (image->depth) {
            // The eye's depth as drawn (both GL_DEPTH_COMPONENT24, the same size: a blit).
            if (depth_fbos_.size() <= i) depth_fbos_.resize(i + 1, 0);
            if (depth_fbos_[i] == 0) glGenFramebuffers(1, &depth_fbos_[i]);
            glBindFramebuffer(GL_DRAW_FRAMEBUFFER, depth_fbos_[i]);
            glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, image->depth, 0);
            glBindFramebuffer(GL_READ_FRAMEBUFFER, views_[i].target->framebuffer());
            glBlitFramebuffer(0, 0, image->width, image->height, 0, 0, image->width, image->height, GL_DEPTH_BUFFER_BIT,
                              GL_NEAREST);
        }
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        fail(session_->release(i));
    }
}

void XrDisplay::finish() { glFinish(); }

const Image& XrDisplay::view_image(std::size_t i) {
    if (i >= views_.size()) return view_image_;
    const stereo::Extent size = views_[i].target->size();
    if (!scratch_ || scratch_->size().width != size.width || scratch_->size().height != size.height)
        scratch_ = std::make_unique<RenderTarget>(size, RenderTarget::Format::rgba8);
    compositor_->compose(stereo::OutputMode::left, views_[i].target, nullptr, scratch_->framebuffer(), size);
    read_pixels(scratch_->framebuffer(), size, view_image_);
    return view_image_;
}

void XrDisplay::present() {
    if (!views_.empty()) {
        frame_.near_z = views_[0].eye.frustum.near;
        frame_.far_z = views_[0].eye.frustum.far;
    }
    if (session_->running()) fail(session_->end_frame(frame_));
    wait_to_end_ = SteadyClock().now() - waited_;
    // The mirror after the submission, so that it never delays the headset's frame.
    if (options_.mirror && views_.size() == 2) {
        compositor_->compose(stereo::OutputMode::side_by_side, views_[0].target, views_[1].target, 0,
                             context_->framebuffer_extent());
        context_->swap_buffers();
    }
}

stereo::Extent XrDisplay::output_extent(std::size_t view) const {
    const auto size = session_->view_size(view);
    return {size.first, size.second};
}

const Image* XrDisplay::frame_image(std::size_t) {
    if (!options_.capture || views_.size() != 2) return nullptr;
    const stereo::Extent eye = views_[0].target->size();
    const stereo::Extent size = stereo::composed_extent(stereo::OutputMode::side_by_side, eye);
    if (!captured_ || captured_->size().width != size.width || captured_->size().height != size.height)
        captured_ = std::make_unique<RenderTarget>(size, RenderTarget::Format::rgba8);
    compositor_->compose(stereo::OutputMode::side_by_side, views_[0].target, views_[1].target, captured_->framebuffer(),
                         size);
    read_pixels(captured_->framebuffer(), size, frame_image_);
    return &frame_image_;
}

void XrDisplay::close(Duration timeout) {
    if (session_->over()) return;
    fail(session_->request_exit());
    SteadyClock clock;
    const Time until = clock.now() + timeout;
    while (!session_->over() && !error_ && clock.now() < until) {
        fail(session_->poll_events());
        if (!session_->running()) {
            clock.sleep_until(clock.now() + 5'000'000);  // STOPPING ended the session: EXITING comes
            continue;
        }
        auto f = session_->wait_frame();  // until STOPPING comes, frames go on, empty
        if (!f) {
            fail(f.error());
            break;
        }
        fail(session_->begin_frame());
        fail(session_->end_frame(*f));
    }
}

glm::dvec3 xr_tracking_offset(const std::string& base_space, double rest_distance_m) {
    return {0.0, base_space == "stage" ? -1.6 : 0.0, rest_distance_m};
}

stereo::EyeViews xr_eyes(std::span<const xr::EyeView> views, const glm::dvec3& offset, double near_m, double far_m) {
    stereo::EyeViews out;
    if (views.size() < 2) return out;
    const glm::dvec3 head = (views[0].position + views[1].position) * 0.5;
    const glm::dquat q = glm::normalize(views[0].orientation);
    const glm::dquat inv = glm::conjugate(q);
    auto fov = [](const xr::EyeView& v) {
        return stereo::FovAngles{v.angle_left, v.angle_right, v.angle_up, v.angle_down};
    };
    stereo::StereoRig rig = stereo::StereoRig::for_hmd(fov(views[0]), fov(views[1]));
    rig.set_clip(near_m, far_m);
    rig.set_hmd_eye_offsets(inv * (views[0].position - head), inv * (views[1].position - head));
    return rig.eyes(head + offset, q);
}

}  // namespace vergence::runtime
