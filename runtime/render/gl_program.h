// A linked GLSL program; compile and link errors come back as messages with the log.
#pragma once

#include <epoxy/gl.h>

#include <string>

#include "base/result.h"

namespace vergence::runtime {

class GlProgram {
public:
    GlProgram() = default;
    ~GlProgram();
    GlProgram(GlProgram&& o) noexcept : id_(o.id_) { o.id_ = 0; }
    GlProgram& operator=(GlProgram&& o) noexcept;
    GlProgram(const GlProgram&) = delete;
    GlProgram& operator=(const GlProgram&) = delete;

    static Result<GlProgram> build(const char* name, const char* vertex_src, const char* fragment_src);
    GLuint id() const { return id_; }
    GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }

private:
    GLuint id_ = 0;
};

}  // namespace vergence::runtime
