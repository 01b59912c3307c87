// An offscreen framebuffer: a colour texture and a depth buffer. Eye images hold linear
// colour in half floats (RGBA16F): llvmpipe's sRGB texture decode is an approximation (up to
// 2.5 % off in the darks, measured), which linear-light composition such as the anaglyph
// matrices would magnify. The composed frame is RGBA8 holding sRGB-encoded bytes, ready to
// read back.
#pragma once

#include <epoxy/gl.h>

#include <memory>

#include "stereo/output_mode.h"

namespace vergence::runtime {

class RenderTarget {
public:
    enum class Format { linear_with_depth, rgba8 };
    RenderTarget(stereo::Extent size, Format format);
    ~RenderTarget();
    RenderTarget(const RenderTarget&) = delete;
    RenderTarget& operator=(const RenderTarget&) = delete;

    // Both eyes' images in one target, drawn in one pass (single-pass stereo: each draw
    // instanced twice, the instance choosing its eye's layer, gl_Layer): a two-layer array of
    // linear colour and of depth, layered on one framebuffer, and a 2D view of each colour
    // layer (layer(i)) for what samples an eye's image. Needs layered_stereo_supported().
    static std::unique_ptr<RenderTarget> layered(stereo::Extent size);

    GLuint framebuffer() const { return fbo_; }
    GLuint texture() const { return color_; }
    stereo::Extent size() const { return size_; }
    int layers() const { return layers_; }
    // A layered target's layer i as a target of its own (its texture a view of that layer; no
    // framebuffer); a plain target's layer 0 is itself.
    const RenderTarget& layer(int i) const { return layers_ == 1 ? *this : *views_[i]; }

private:
    explicit RenderTarget(stereo::Extent size) : size_(size) {}
    stereo::Extent size_;
    GLuint fbo_ = 0, color_ = 0, depth_ = 0, depth_texture_ = 0;
    int layers_ = 1;
    std::unique_ptr<RenderTarget> views_[2];
};

// Whether this context draws both eyes in one pass: a vertex shader may write gl_Layer
// (GL_ARB_shader_viewport_layer_array, or GL_AMD_vertex_shader_layer) and a layer may be viewed
// as a texture of its own (OpenGL 4.3 or GL_ARB_texture_view, with immutable storage).
bool layered_stereo_supported();

}  // namespace vergence::runtime
