#include "runtime/render/render_target.h"

#include <stdexcept>

namespace vergence::runtime {

RenderTarget::RenderTarget(stereo::Extent size, Format format) : size_(size) {
    glGenTextures(1, &color_);
    glBindTexture(GL_TEXTURE_2D, color_);
    if (format == Format::linear_with_depth)
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, size.width, size.height, 0, GL_RGBA, GL_HALF_FLOAT, nullptr);
    else glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, size.width, size.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    // Linear filtering: the half-width and half-height modes sample between texels.
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_, 0);
    if (format == Format::linear_with_depth) {
        glGenRenderbuffers(1, &depth_);
        glBindRenderbuffer(GL_RENDERBUFFER, depth_);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size.width, size.height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    }
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) throw std::runtime_error("RenderTarget: framebuffer incomplete");
}

RenderTarget::~RenderTarget() {
    for (auto& v : views_) v.reset();  // views go before the array they view
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    glDeleteTextures(1, &color_);
    if (depth_) glDeleteRenderbuffers(1, &depth_);
    if (depth_texture_) glDeleteTextures(1, &depth_texture_);
}

bool layered_stereo_supported() {
    const bool layer = epoxy_has_gl_extension("GL_ARB_shader_viewport_layer_array") ||
                       epoxy_has_gl_extension("GL_AMD_vertex_shader_layer");
    const bool views = epoxy_gl_version() >= 43 || (epoxy_has_gl_extension("GL_ARB_texture_view") &&
                                                    epoxy_has_gl_extension("GL_ARB_texture_storage"));
    return layer && views;
}

std::unique_ptr<RenderTarget> RenderTarget::layered(stereo::Extent size) {
    std::unique_ptr<RenderTarget> t(new RenderTarget(size));
    t->layers_ = 2;
    glGenTextures(1, &t->color_);
    glBindTexture(GL_TEXTURE_2D_ARRAY, t->color_);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_RGBA16F, size.width, size.height, 2);
    glGenTextures(1, &t->depth_texture_);
    glBindTexture(GL_TEXTURE_2D_ARRAY, t->depth_texture_);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_DEPTH_COMPONENT24, size.width, size.height, 2);
    glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    for (int i = 0; i < 2; ++i) {
        std::unique_ptr<RenderTarget> v(new RenderTarget(size));
        glGenTextures(1, &v->color_);
        glTextureView(v->color_, GL_TEXTURE_2D, t->color_, GL_RGBA16F, 0, 1, static_cast<GLuint>(i), 1);
        glBindTexture(GL_TEXTURE_2D, v->color_);
        // As a plain eye image samples (the half-size modes sample between texels).
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        t->views_[i] = std::move(v);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    glGenFramebuffers(1, &t->fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, t->fbo_);
    glFramebufferTexture(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, t->color_, 0);
    glFramebufferTexture(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, t->depth_texture_, 0);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) throw std::runtime_error("RenderTarget: layered framebuffer incomplete");
    return t;
}

}  // namespace vergence::runtime
