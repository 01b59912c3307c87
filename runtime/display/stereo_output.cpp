#include "runtime/display/stereo_output.h"

namespace vergence::runtime {

using stereo::OutputMode;

Result<StereoOutput> StereoOutput::create(stereo::Extent eye_size, OutputMode mode) {
    auto c = Compositor::create();
    if (!c) return c.error();
    return StereoOutput(std::move(*c), eye_size, mode);
}

StereoOutput::StereoOutput(std::unique_ptr<Compositor> compositor, stereo::Extent eye_size, OutputMode mode)
    : compositor_(std::move(compositor)), eye_size_(eye_size), mode_(mode) {}

RenderTarget& StereoOutput::eye_target(std::unique_ptr<RenderTarget>& target) {
    if (!target) target = std::make_unique<RenderTarget>(eye_size_, RenderTarget::Format::linear_with_depth);
    return *target;
}

std::span<const View> StereoOutput::views(const stereo::EyeViews& eyes) {
    views_.clear();
    const stereo::EyesNeeded need = stereo::eyes_needed(mode_);
    if (need.centre) views_.push_back({eyes.centre, &eye_target(left_)});
    if (need.left) views_.push_back({eyes.left, &eye_target(left_)});
    if (need.right) views_.push_back({eyes.right, &eye_target(right_)});
    return views_;
}

void StereoOutput::compose(GLuint framebuffer, stereo::Extent out, bool window) {
    if (mode_ == OutputMode::quad_buffer) {
        compositor_->compose(OutputMode::left, left_.get(), nullptr, 0, out, GL_BACK_LEFT);
        compositor_->compose(OutputMode::left, right_.get(), nullptr, 0, out, GL_BACK_RIGHT);
        return;
    }
    if (window) glDrawBuffer(GL_BACK);
    const RenderTarget* first = views_.empty() ? nullptr : views_[0].target;
    const RenderTarget* second = views_.size() > 1 ? views_[1].target : nullptr;
    compositor_->compose(mode_, first, second, framebuffer, out);
}

void StereoOutput::compose_eyes(GLuint left_framebuffer, GLuint right_framebuffer, stereo::Extent out) {
    compositor_->compose(OutputMode::left, left_.get(), nullptr, left_framebuffer, out);
    compositor_->compose(OutputMode::left, right_.get(), nullptr, right_framebuffer, out);
}

const Image& StereoOutput::view_image(std::size_t i) {
    // An eye image holds linear colour: encode it through the compositor's one-eye layout.
    if (!eye_output_) eye_output_ = std::make_unique<RenderTarget>(eye_size_, RenderTarget::Format::rgba8);
    compositor_->compose(OutputMode::left, views_.at(i).target, nullptr, eye_output_->framebuffer(), eye_size_);
    read_pixels(eye_output_->framebuffer(), eye_size_, eye_image_);
    return eye_image_;
}

}  // namespace vergence::runtime
