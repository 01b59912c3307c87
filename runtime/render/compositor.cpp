#include "runtime/render/compositor.h"

#include <cstring>
#include <string>

namespace vergence::runtime {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
void main() {
    // One triangle covering the viewport.
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";

// One program per layout (LAYOUT is defined in front of this source): a software rasterizer
// runs every branch of a shader, so the layouts must not share one. Eye images are linear;
// the result is sRGB-encoded here, exactly (llvmpipe's own sRGB conversions approximate).
constexpr const char* kFragmentShader = R"(
uniform sampler2D u_left;
uniform sampler2D u_right;
uniform ivec2 u_size;      // output size in pixels
uniform mat3 u_left_m;     // anaglyph matrices
uniform mat3 u_right_m;
out vec4 frag_color;

vec3 encode_srgb(vec3 c) {  // IEC 61966-2-1
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
vec3 L(ivec2 p) { return texelFetch(u_left, p, 0).rgb; }
vec3 R(ivec2 p) { return texelFetch(u_right, p, 0).rgb; }

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    int row_from_top = u_size.y - 1 - px.y;
    vec3 c;
#if LAYOUT == 0  // one eye
    c = L(px);
#elif LAYOUT == 1  // side by side, full width
    int half_w = u_size.x / 2;
    c = px.x < half_w ? L(px) : R(ivec2(px.x - half_w, px.y));
#elif LAYOUT == 2  // top-bottom, full height, left on top
    int half_h = u_size.y / 2;
    c = px.y >= half_h ? L(ivec2(px.x, px.y - half_h)) : R(px);
#elif LAYOUT == 3  // anaglyph
    c = u_left_m * L(px) + u_right_m * R(px);
#elif LAYOUT == 4  // rows from the top: even left
    c = (row_from_top & 1) == 0 ? L(px) : R(px);
#elif LAYOUT == 5  // columns from the left: even left
    c = (px.x & 1) == 0 ? L(px) : R(px);
#elif LAYOUT == 6  // checkerboard: (x + row) even left
    c = ((px.x + row_from_top) & 1) == 0 ? L(px) : R(px);
#elif LAYOUT == 7  // side by side, half width (filtered)
    vec2 uv = gl_FragCoord.xy / vec2(u_size);
    c = uv.x < 0.5 ? texture(u_left, vec2(uv.x * 2.0, uv.y)).rgb
                   : texture(u_right, vec2(uv.x * 2.0 - 1.0, uv.y)).rgb;
#elif LAYOUT == 8  // top-bottom, half height (filtered)
    vec2 uv = gl_FragCoord.xy / vec2(u_size);
    c = uv.y >= 0.5 ? texture(u_left, vec2(uv.x, uv.y * 2.0 - 1.0)).rgb
                    : texture(u_right, vec2(uv.x, uv.y * 2.0)).rgb;
#endif
    frag_color = vec4(encode_srgb(c), 1.0);
}
)";

Compositor::Layout layout_of(stereo::OutputMode m) {
    using stereo::OutputMode;
    switch (m) {
        case OutputMode::side_by_side: return Compositor::Layout::side_by_side;
        case OutputMode::side_by_side_half: return Compositor::Layout::side_by_side_half;
        case OutputMode::top_bottom: return Compositor::Layout::top_bottom;
        case OutputMode::top_bottom_half: return Compositor::Layout::top_bottom_half;
        case OutputMode::anaglyph:
        case OutputMode::anaglyph_plain: return Compositor::Layout::matrix;
        case OutputMode::row_interlaced: return Compositor::Layout::rows;
        case OutputMode::column_interlaced: return Compositor::Layout::columns;
        case OutputMode::checkerboard: return Compositor::Layout::checkerboard;
        default: return Compositor::Layout::single;
    }
}

}  // namespace

Result<std::unique_ptr<Compositor>> Compositor::create() {
    std::unique_ptr<Compositor> c(new Compositor());
    for (int i = 0; i < kLayoutCount; ++i) {
        const std::string src = "#version 330 core\n#define LAYOUT " + std::to_string(i) + "\n" + kFragmentShader;
        auto program = GlProgram::build("compose", kVertexShader, src.c_str());
        if (!program) return program.error();
        Program& p = c->programs_[i];
        p.program = std::move(*program);
        p.size = p.program.uniform("u_size");
        p.left_m = p.program.uniform("u_left_m");
        p.right_m = p.program.uniform("u_right_m");
        glUseProgram(p.program.id());
        glUniform1i(p.program.uniform("u_left"), 0);
        glUniform1i(p.program.uniform("u_right"), 1);
    }
    glUseProgram(0);
    glGenVertexArrays(1, &c->vao_);
    return c;
}

Compositor::~Compositor() { glDeleteVertexArrays(1, &vao_); }

void Compositor::compose(stereo::OutputMode mode, const RenderTarget* left, const RenderTarget* right,
                         GLuint framebuffer, stereo::Extent out, GLenum draw_buffer) {
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    if (draw_buffer != GL_NONE) glDrawBuffer(draw_buffer);
    glViewport(0, 0, out.width, out.height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_FRAMEBUFFER_SRGB);
    const Layout layout = layout_of(mode);
    const Program& p = programs_[static_cast<int>(layout)];
    glUseProgram(p.program.id());
    glUniform2i(p.size, out.width, out.height);
    if (layout == Layout::matrix) {
        const bool plain = mode == stereo::OutputMode::anaglyph_plain;
        // Published row-major; transpose = GL_TRUE gives GLSL's M * v the published meaning.
        glUniformMatrix3fv(p.left_m, 1, GL_TRUE,
                           (plain ? stereo::kPlainRedCyanLeft : stereo::kDuboisRedCyanLeft).data());
        glUniformMatrix3fv(p.right_m, 1, GL_TRUE,
                           (plain ? stereo::kPlainRedCyanRight : stereo::kDuboisRedCyanRight).data());
    }
    const GLuint textures[2] = {left->texture(), (right ? right : left)->texture()};
    for (GLuint unit = 0; unit < 2; ++unit) {
        glActiveTexture(GL_TEXTURE0 + unit);
        glBindTexture(GL_TEXTURE_2D, textures[unit]);
    }
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glActiveTexture(GL_TEXTURE0);
}

Image read_pixels(GLuint framebuffer, stereo::Extent size, GLenum read_buffer) {
    Image img;
    read_pixels(framebuffer, size, img, read_buffer);
    return img;
}

void read_pixels(GLuint framebuffer, stereo::Extent size, Image& img, GLenum read_buffer) {
    img.width = size.width;
    img.height = size.height;
    img.rgba.resize(static_cast<std::size_t>(size.width) * size.height * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
    glReadBuffer(read_buffer);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, size.width, size.height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
    // GL's rows run bottom up; images run top down.
    const std::size_t row = static_cast<std::size_t>(size.width) * 4;
    std::vector<std::uint8_t> tmp(row);
    for (int y = 0; y < size.height / 2; ++y) {
        std::uint8_t* a = &img.rgba[y * row];
        std::uint8_t* b = &img.rgba[(size.height - 1 - y) * row];
        std::memcpy(tmp.data(), a, row);
        std::memcpy(a, b, row);
        std::memcpy(b, tmp.data(), row);
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
}

}  // namespace vergence::runtime
