#include "runtime/display/headless_display.h"

#include "runtime/render/compositor.h"

namespace vergence::runtime {

Result<std::unique_ptr<HeadlessDisplay>> HeadlessDisplay::create(stereo::Extent eye_size, stereo::OutputMode mode,
                                                                 bool single_pass) {
    auto context = create_headless_context();
    if (!context) return context.error();
    auto output = StereoOutput::create(eye_size, mode, single_pass);
    if (!output) return output.error();
    return std::unique_ptr<HeadlessDisplay>(new HeadlessDisplay(std::move(*context), std::move(*output)));
}

HeadlessDisplay::HeadlessDisplay(std::unique_ptr<GlContext> context, StereoOutput output)
    : context_(std::move(context)), output_(std::move(output)) {}

HeadlessDisplay::~HeadlessDisplay() = default;

void HeadlessDisplay::compose() {
    const stereo::Extent size = output_.frame_size();
    if (!frame_ || frame_->size() != size) frame_ = std::make_unique<RenderTarget>(size, RenderTarget::Format::rgba8);
    output_.compose(frame_->framebuffer(), size, false);
}

void HeadlessDisplay::finish() { glFinish(); }

const Image* HeadlessDisplay::frame_image(std::size_t) {
    read_pixels(frame_->framebuffer(), frame_->size(), frame_image_, GL_COLOR_ATTACHMENT0);
    return &frame_image_;
}

}  // namespace vergence::runtime
