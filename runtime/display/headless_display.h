// The headless display path: an EGL context on Mesa's surfaceless platform (no display
// server), each frame composed into an offscreen RGBA8 framebuffer and read back, for PNG
// frames and frame hashes.
#pragma once

#include <memory>

#include "base/result.h"
#include "runtime/display/display.h"
#include "runtime/display/stereo_output.h"

namespace vergence::runtime {

class HeadlessDisplay final : public Display {
public:
    // `eye_size`: each eye's image; `mode`: the output mode to start with.
    // `single_pass`: both eyes in one pass where the context can (StereoOutput).
    static Result<std::unique_ptr<HeadlessDisplay>> create(stereo::Extent eye_size, stereo::OutputMode mode,
                                                           bool single_pass = false);
    ~HeadlessDisplay() override;

    std::string description() const override { return context_->description(); }
    bool single_pass() const override { return output_.single_pass(); }
    void begin_frame(Time) override {}
    void set_output_mode(stereo::OutputMode mode) override { output_.set_mode(mode); }
    std::span<const View> views(const ViewRequest& request) override { return output_.views(request.eyes); }
    void compose() override;
    void finish() override;
    const Image* frame_image(std::size_t screen) override;
    const Image& view_image(std::size_t i) override { return output_.view_image(i); }
    void present() override {}
    stereo::Extent output_extent(std::size_t) const override { return output_.frame_size(); }

private:
    HeadlessDisplay(std::unique_ptr<GlContext> context, StereoOutput output);

    std::unique_ptr<GlContext> context_;  // first in, last out: the GL objects below need it
    StereoOutput output_;
    std::unique_ptr<RenderTarget> frame_;  // the composed frame, resized with the mode
    Image frame_image_;
};

}  // namespace vergence::runtime
