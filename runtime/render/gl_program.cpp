#include "runtime/render/gl_program.h"

#include <algorithm>
#include <vector>

namespace vergence::runtime {
namespace {

std::string shader_log(GLuint s) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> buf(static_cast<std::size_t>(std::max(len, 1)));
    glGetShaderInfoLog(s, len, nullptr, buf.data());
    return buf.data();
}

Result<GLuint> compile(const char* name, GLenum type, const char* src) {
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        std::string log = shader_log(s);
        glDeleteShader(s);
        return Error{std::string("shader ") + name + " does not compile: " + log};
    }
    return s;
}

}  // namespace

GlProgram::~GlProgram() {
    if (id_) glDeleteProgram(id_);
}

GlProgram& GlProgram::operator=(GlProgram&& o) noexcept {
    if (this != &o) {
        if (id_) glDeleteProgram(id_);
        id_ = o.id_;
        o.id_ = 0;
    }
    return *this;
}

Result<GlProgram> GlProgram::build(const char* name, const char* vertex_src, const char* fragment_src) {
    auto vs = compile(name, GL_VERTEX_SHADER, vertex_src);
    if (!vs) return vs.error();
    auto fs = compile(name, GL_FRAGMENT_SHADER, fragment_src);
    if (!fs) {
        glDeleteShader(*vs);
        return fs.error();
    }
    GlProgram p;
    p.id_ = glCreateProgram();
    glAttachShader(p.id_, *vs);
    glAttachShader(p.id_, *fs);
    glLinkProgram(p.id_);
    glDeleteShader(*vs);
    glDeleteShader(*fs);
    GLint ok = 0;
    glGetProgramiv(p.id_, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(p.id_, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> buf(static_cast<std::size_t>(std::max(len, 1)));
        glGetProgramInfoLog(p.id_, len, nullptr, buf.data());
        return Error{std::string("shader ") + name + " does not link: " + buf.data()};
    }
    return p;
}

}  // namespace vergence::runtime
