// Composes eye images into the output frame for a stereo output mode (see
// stereo/output_mode.h for what each mode means). Runs as one full-screen pass; the result is
// sRGB-encoded RGBA8. Needs a current OpenGL 3.3 core context for its whole life.
#pragma once

#include <memory>

#include "base/result.h"
#include "runtime/render/gl_program.h"
#include "runtime/render/image.h"
#include "runtime/render/render_target.h"
#include "stereo/output_mode.h"

namespace vergence::runtime {

class Compositor {
public:
    static Result<std::unique_ptr<Compositor>> create();
    ~Compositor();

    // Composes into `framebuffer` (0: the window's) of size `out`. `left` and `right` are
    // the eye images the mode needs (for left, right and mono only `left` is read).
    // draw_buffer selects GL_BACK_LEFT or GL_BACK_RIGHT for quad-buffer; GL_NONE otherwise.
    void compose(stereo::OutputMode mode, const RenderTarget* left, const RenderTarget* right, GLuint framebuffer,
                 stereo::Extent out, GLenum draw_buffer = GL_NONE);

    enum class Layout {
        single,
        side_by_side,
        top_bottom,
        matrix,
        rows,
        columns,
        checkerboard,
        side_by_side_half,
        top_bottom_half
    };

private:
    static constexpr int kLayoutCount = 9;
    struct Program {
        GlProgram program;
        GLint size = -1, left_m = -1, right_m = -1;
    };
    Compositor() = default;
    Program programs_[kLayoutCount];
    GLuint vao_ = 0;
};

// Reads back the bound read framebuffer (rows flipped so that the top row comes first).
Image read_pixels(GLuint framebuffer, stereo::Extent size, GLenum read_buffer = GL_COLOR_ATTACHMENT0);
// The same into an image whose storage is reused from frame to frame.
void read_pixels(GLuint framebuffer, stereo::Extent size, Image& into, GLenum read_buffer = GL_COLOR_ATTACHMENT0);

}  // namespace vergence::runtime
