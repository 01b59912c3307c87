#include "runtime/display/stereo_output.h"

namespace vergence::runtime {

using stereo::OutputMode;

Result<StereoOutput> StereoOutput::create(stereo::Extent eye_size, OutputMode mode, bool single_pass) {
    auto c = Compositor::create();
    if (!c) return c.error();
    return StereoOutput(std::move(*c), eye_size, mode, single_pass && layered_stereo_supported());
}

StereoOutput::StereoOutput(std::unique_ptr<Compositor> compositor, stereo::Extent eye_size, OutputMode mode,
                           bool single_pass)
    : compositor_(std::move(compositor)), eye_size_(eye_size), mode_(mode), single_pass_(single_pass) {}

RenderTarget& StereoOutput::eye_target(std::unique_ptr<RenderTarget>& target) {
    if (!target) target = std::make_unique<RenderTarget>(eye_size_, RenderTarget::Format::linear_with_depth);
    return *target;
}

// Both eyes: in one pass into the two layers of one target where single-pass is on, else each
// into its own; one eye (mono's centre, left, right) into the left image.
std::span<const View> StereoOutput::views(const stereo::EyeViews& eyes) {
    views_.clear();
    const stereo::EyesNeeded need = stereo::eyes_needed(mode_);
    if (need.left && need.right && single_pass_) {
        if (!both_) both_ = RenderTarget::layered(eye_size_);
        views_.push_back({eyes.left, both_.get(), 0, 0});
        views_.push_back({eyes.right, both_.get(), 0, 1});
        return views_;
    }
    if (need.centre) views_.push_back({eyes.centre, &eye_target(left_)});
    if (need.left) views_.push_back({eyes.left, &eye_target(left_)});
    if (need.right) views_.push_back({eyes.right, &eye_target(right_)});
    return views_;
}

const RenderTarget* StereoOutput::eye_image(bool right) const {
    for (const View& v : views_)
        if ((v.eye.name == stereo::EyeName::right) == right) return image(v);
    return nullptr;
}

void StereoOutput::compose(GLuint framebuffer, stereo::Extent out, bool window) {
    if (mode_ == OutputMode::quad_buffer) {
        compositor_->compose(OutputMode::left, eye_image(false), nullptr, 0, out, GL_BACK_LEFT);
        compositor_->compose(OutputMode::left, eye_image(true), nullptr, 0, out, GL_BACK_RIGHT);
        return;
    }
    if (window) glDrawBuffer(GL_BACK);
    const RenderTarget* first = views_.empty() ? nullptr : image(views_[0]);
    const RenderTarget* second = views_.size() > 1 ? image(views_[1]) : nullptr;
    compositor_->compose(mode_, first, second, framebuffer, out);
}

void StereoOutput::compose_eyes(GLuint left_framebuffer, GLuint right_framebuffer, stereo::Extent out) {
    compositor_->compose(OutputMode::left, eye_image(false), nullptr, left_framebuffer, out);
    compositor_->compose(OutputMode::left, eye_image(true), nullptr, right_framebuffer, out);
}

const Image& StereoOutput::view_image(std::size_t i) {
    // An eye image holds linear colour: encode it through the compositor's one-eye layout.
    if (!eye_output_) eye_output_ = std::make_unique<RenderTarget>(eye_size_, RenderTarget::Format::rgba8);
    compositor_->compose(OutputMode::left, image(views_.at(i)), nullptr, eye_output_->framebuffer(), eye_size_);
    read_pixels(eye_output_->framebuffer(), eye_size_, eye_image_);
    return eye_image_;
}

}  // namespace vergence::runtime
