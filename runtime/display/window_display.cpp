#include "runtime/display/window_display.h"

#include "runtime/render/compositor.h"

namespace vergence::runtime {

Result<std::unique_ptr<WindowDisplay>> WindowDisplay::create(const WindowDisplayOptions& options) {
    WindowOptions wo = options.window;
    wo.quad_buffer = options.mode == stereo::OutputMode::quad_buffer;
    wo.vsync = options.vsync;
    auto context = create_window_context(wo);
    if (!context) return context.error();
    auto output = StereoOutput::create(options.eye_size, options.mode, options.single_pass);
    if (!output) return output.error();
    return std::unique_ptr<WindowDisplay>(new WindowDisplay(std::move(*context), std::move(*output), options.capture));
}

WindowDisplay::WindowDisplay(std::unique_ptr<GlContext> context, StereoOutput output, bool capture)
    : context_(std::move(context)), output_(std::move(output)), capture_(capture) {}

WindowDisplay::~WindowDisplay() = default;

void WindowDisplay::finish() { glFinish(); }

const Image* WindowDisplay::frame_image(std::size_t) {
    if (!capture_) return nullptr;
    // A quad-buffer frame is read from its left back buffer.
    const GLenum buffer = output_.mode() == stereo::OutputMode::quad_buffer ? GL_BACK_LEFT : GL_BACK;
    read_pixels(0, context_->framebuffer_extent(), frame_image_, buffer);
    return &frame_image_;
}

}  // namespace vergence::runtime
