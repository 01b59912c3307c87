// The window display path: a GLFW window whose framebuffer the output mode is composed into,
// shown by swapping its buffers (paced by the frame loop's clock, not by vsync). With capture,
// each frame is also read back from the back buffer before the swap (`demo --window --out`).
#pragma once

#include <memory>

#include "base/result.h"
#include "runtime/display/display.h"
#include "runtime/display/stereo_output.h"

namespace vergence::runtime {

struct WindowDisplayOptions {
    WindowOptions window;  // size, title, key callback; quad_buffer follows the mode
    stereo::Extent eye_size{960, 540};
    stereo::OutputMode mode = stereo::OutputMode::anaglyph;
    bool capture = false;  // read every frame back (frame_image)
    bool single_pass = false;  // both eyes in one pass where the context can
    bool vsync = false;  // swap interval 1
};

class WindowDisplay final : public Display {
public:
    static Result<std::unique_ptr<WindowDisplay>> create(const WindowDisplayOptions& options);
    ~WindowDisplay() override;

    std::string description() const override { return context_->description(); }
    bool single_pass() const override { return output_.single_pass(); }
    void begin_frame(Time) override { context_->poll_events(); }
    void set_output_mode(stereo::OutputMode mode) override { output_.set_mode(mode); }
    std::span<const View> views(const ViewRequest& request) override { return output_.views(request.eyes); }
    void compose() override { output_.compose(0, context_->framebuffer_extent(), true); }
    void finish() override;
    const Image* frame_image(std::size_t screen) override;
    const Image& view_image(std::size_t i) override { return output_.view_image(i); }
    void present() override { context_->swap_buffers(); }
    stereo::Extent output_extent(std::size_t) const override { return context_->framebuffer_extent(); }
    bool has_window() const override { return true; }
    MouseState mouse() const override { return context_->mouse(); }
    bool close_requested() const override { return context_->close_requested(); }

private:
    WindowDisplay(std::unique_ptr<GlContext> context, StereoOutput output, bool capture);

    std::unique_ptr<GlContext> context_;  // first in, last out: the GL objects below need it
    StereoOutput output_;
    bool capture_;
    Image frame_image_;
};

}  // namespace vergence::runtime
