#include "runtime/display/xr_display.h"

#include <glm/gtc/matrix_transform.hpp>

#include "stereo/frustum.h"

namespace vergence::runtime {

Result<std::unique_ptr<XrDisplay>> XrDisplay::create(const XrDisplayOptions& options) {
    std::unique_ptr<XrDisplay> d(new XrDisplay());
    d->options_ = options;
    auto context = create_headless_context();
    if (!context) return context.error();
    d->context_ = std::move(*context);
    auto compositor = Compositor::create();
    if (!compositor) return compositor.error();
    d->compositor_ = std::move(*compositor);
    auto session = xr::Session::create(options.application_name);
    if (!session) return session.error();
    d->session_ = std::move(*session);
    return d;
}

XrDisplay::~XrDisplay() {
    if (!compose_fbos_.empty()) glDeleteFramebuffers(static_cast<GLsizei>(compose_fbos_.size()), compose_fbos_.data());
    session_.reset();  // its swapchain textures live in the context
    scratch_.reset();
    targets_.clear();
    compositor_.reset();
}

std::string XrDisplay::description() const {
    return "OpenXR: " + session_->runtime_name() + " on " + context_->description();
}

// Events first: a READY session is begun there; then the runtime's next frame.
std::optional<Time> XrDisplay::wait_frame() {
    for (int polls = 0; polls < 1000 && !session_->over() && !error_; ++polls) {
        fail(session_->poll_events());
        if (session_->running()) break;
    }
    if (!session_->running() || error_) return std::nullopt;
    auto f = session_->wait_frame();
    if (!f) {
        fail(f.error());
        return std::nullopt;
    }
    frame_ = std::move(*f);
    return frame_.display_time;
}

void XrDisplay::begin_frame(Time) {
    if (session_->running()) fail(session_->begin_frame());
}

std::span<const View> XrDisplay::views(const ViewRequest&) {
    views_.clear();
    if (!should_render()) return views_;
    for (std::size_t i = 0; i < frame_.views.size() && i < session_->view_count(); ++i) {
        const xr::EyeView& v = frame_.views[i];
        stereo::Eye eye;
        eye.name = i == 0 ? stereo::EyeName::left : stereo::EyeName::right;
        eye.position = v.position;
        eye.frustum = stereo::frustum_from_fov({v.angle_left, v.angle_right, v.angle_up, v.angle_down}, options_.near_m,
                                               options_.far_m);
        eye.view = glm::inverse(glm::translate(glm::dmat4(1.0), v.position) * glm::mat4_cast(v.orientation));
        eye.projection = stereo::projection_matrix(eye.frustum);
        if (targets_.size() <= i) targets_.resize(i + 1);
        const stereo::Extent size = output_extent(i);
        if (!targets_[i] || targets_[i]->size().width != size.width || targets_[i]->size().height != size.height)
            targets_[i] = std::make_unique<RenderTarget>(size, RenderTarget::Format::linear_with_depth);
        views_.push_back({eye, targets_[i].get(), 0});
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
    if (session_->running()) fail(session_->end_frame(frame_));
}

stereo::Extent XrDisplay::output_extent(std::size_t view) const {
    const auto size = session_->view_size(view);
    return {size.first, size.second};
}

void XrDisplay::request_exit() { fail(session_->request_exit()); }

}  // namespace vergence::runtime
