#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <string>

#include "runtime/render/gl_context.h"

namespace vergence::runtime {
namespace {

std::string egl_error(const char* what) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " (EGL error 0x%04x)", eglGetError());
    return std::string(what) + buf;
}

class EglContext final : public GlContext {
public:
    EglContext(EGLDisplay display, EGLContext context) : display_(display), context_(context) {}
    // The display stays initialized for the process: terminating it unloads Mesa's driver,
    // and the next context would load it again (and LeakSanitizer then sees the driver's
    // per-load allocations as leaks from an unmapped library).
    ~EglContext() override {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display_, context_);
    }
    bool has_window() const override { return false; }
    std::string description() const override { return "EGL surfaceless: " + current_gl_description(); }

private:
    EGLDisplay display_;
    EGLContext context_;
};

}  // namespace

std::string current_gl_description() {
    auto str = [](GLenum e) {
        const auto* s = reinterpret_cast<const char*>(glGetString(e));
        return std::string(s ? s : "?");
    };
    return str(GL_RENDERER) + ", " + str(GL_VERSION);
}

Result<std::unique_ptr<GlContext>> create_headless_context() {
    // eglGetPlatformDisplayEXT rather than the EGL 1.5 entry point: libepoxy cannot tell the
    // EGL version before a display exists, and EGL_EXT_platform_base is a client extension.
    const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!client_ext || std::string(client_ext).find("EGL_MESA_platform_surfaceless") == std::string::npos)
        return Error{
            "no OpenGL context: EGL has no Mesa surfaceless platform "
            "(install libegl-mesa0 and libgl1-mesa-dri)"};
    EGLDisplay display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) return Error{egl_error("no OpenGL context: no EGL display")};
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) return Error{egl_error("no OpenGL context: eglInitialize failed")};
    const std::string ext = eglQueryString(display, EGL_EXTENSIONS);
    if (ext.find("EGL_KHR_surfaceless_context") == std::string::npos) {
        eglTerminate(display);
        return Error{"no OpenGL context: EGL lacks EGL_KHR_surfaceless_context"};
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        eglTerminate(display);
        return Error{egl_error("no OpenGL context: desktop OpenGL is not available through EGL")};
    }
    const EGLint attribs[] = {
        EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
        EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (context == EGL_NO_CONTEXT) {
        eglTerminate(display);
        return Error{egl_error("no OpenGL context: cannot create an OpenGL 3.3 core context")};
    }
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
        eglDestroyContext(display, context);
        eglTerminate(display);
        return Error{egl_error("no OpenGL context: eglMakeCurrent failed")};
    }
    return std::unique_ptr<GlContext>(std::make_unique<EglContext>(display, context));
}

}  // namespace vergence::runtime
