// One screen's stereo output: the eye images an output mode needs (each its own linear
// RGBA16F framebuffer with depth) and the compositor that makes the mode's frame of them. The
// headless and window displays each have one; a multi-screen display would have one per screen.
// Needs a current OpenGL 3.3 core context for its whole life.
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include "base/result.h"
#include "runtime/display/display.h"
#include "runtime/render/compositor.h"

namespace vergence::runtime {

class StereoOutput {
public:
    // `single_pass`: draw both eyes in one pass where the context can (layered_stereo_supported).
    static Result<StereoOutput> create(stereo::Extent eye_size, stereo::OutputMode mode, bool single_pass = false);
    bool single_pass() const { return single_pass_; }

    void set_mode(stereo::OutputMode mode) { mode_ = mode; }
    stereo::OutputMode mode() const { return mode_; }
    stereo::Extent eye_size() const { return eye_size_; }
    // The composed frame's size for the current mode (side-by-side: two eyes wide).
    stereo::Extent frame_size() const { return stereo::composed_extent(mode_, eye_size_); }

    // The eyes the mode needs, each with its framebuffer: mono's centre eye and the left eye
    // are drawn into the left image, the right eye into the right.
    std::span<const View> views(const stereo::EyeViews& eyes);
    // Composes this frame's views into `framebuffer` (0: a window's) of size `out`; a window's
    // quad-buffer mode writes each eye into its own back buffer.
    void compose(GLuint framebuffer, stereo::Extent out, bool window);
    // Each eye on its own (the one-eye layout) into its own framebuffer of size `out`: a
    // quad-buffer screen's two images where they are not a window's back buffers.
    void compose_eyes(GLuint left_framebuffer, GLuint right_framebuffer, stereo::Extent out);
    // View i (as views() returned) encoded to sRGB through the compositor's one-eye layout.
    const Image& view_image(std::size_t i);

private:
    StereoOutput(std::unique_ptr<Compositor> compositor, stereo::Extent eye_size, stereo::OutputMode mode,
                 bool single_pass);
    RenderTarget& eye_target(std::unique_ptr<RenderTarget>& target);
    // The image a view was drawn into (a layered target's layer).
    static const RenderTarget* image(const View& v) {
        return v.target ? &v.target->layer(std::max(v.layer, 0)) : nullptr;
    }
    const RenderTarget* eye_image(bool right) const;

    std::unique_ptr<Compositor> compositor_;
    stereo::Extent eye_size_;
    stereo::OutputMode mode_;
    bool single_pass_ = false;
    std::vector<View> views_;
    std::unique_ptr<RenderTarget> left_, right_, both_, eye_output_;  // both_: single-pass, layered
    Image eye_image_;
};

}  // namespace vergence::runtime
