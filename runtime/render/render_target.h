// An offscreen framebuffer: a colour texture and a depth buffer. Eye images hold linear
// colour in half floats (RGBA16F): llvmpipe's sRGB texture decode is an approximation (up to
// 2.5 % off in the darks, measured), which linear-light composition such as the anaglyph
// matrices would magnify. The composed frame is RGBA8 holding sRGB-encoded bytes, ready to
// read back.
#pragma once

#include <epoxy/gl.h>

#include "stereo/output_mode.h"

namespace vergence::runtime {

class RenderTarget {
public:
    enum class Format { linear_with_depth, rgba8 };
    RenderTarget(stereo::Extent size, Format format);
    ~RenderTarget();
    RenderTarget(const RenderTarget&) = delete;
    RenderTarget& operator=(const RenderTarget&) = delete;

    GLuint framebuffer() const { return fbo_; }
    GLuint texture() const { return color_; }
    stereo::Extent size() const { return size_; }

private:
    stereo::Extent size_;
    GLuint fbo_ = 0, color_ = 0, depth_ = 0;
};

}  // namespace vergence::runtime
