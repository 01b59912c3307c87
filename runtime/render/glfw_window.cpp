#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

// GLFW's native access (glfw3native.h with GLFW_EXPOSE_NATIVE_X11 and _GLX), declared here with
// the same ABI (Display* and GLXContext are pointers, GLXWindow an XID): that header pulls in
// Xrandr's development headers, which nothing else needs.
extern "C" {
void* glfwGetX11Display(void);
unsigned long glfwGetGLXWindow(GLFWwindow* window);
void* glfwGetGLXContext(GLFWwindow* window);
}

#include <cstdlib>
#include <string>

#include "runtime/render/gl_context.h"

namespace vergence::runtime {
namespace {

std::string glfw_error() {
    const char* what = nullptr;
    glfwGetError(&what);
    return what ? what : "unknown GLFW error";
}

class GlfwContext final : public GlContext {
public:
    GlfwContext(GLFWwindow* w, std::function<void(Key)> on_key, bool stereo)
        : window_(w), on_key_(std::move(on_key)), stereo_(stereo) {
        glfwSetWindowUserPointer(window_, this);
        glfwSetKeyCallback(window_, &GlfwContext::key_callback);
        // A click shorter than a frame still counts as pressed at the next poll.
        glfwSetInputMode(window_, GLFW_STICKY_MOUSE_BUTTONS, GLFW_TRUE);
    }
    // GLFW stays initialized for the process, as the EGL display does: glfwTerminate would
    // unload Mesa's driver, which then leaves two of its allocations behind unreachable.
    ~GlfwContext() override { glfwDestroyWindow(window_); }
    bool has_window() const override { return true; }
    bool has_stereo_buffers() const override { return stereo_; }
    stereo::Extent framebuffer_extent() const override {
        int w = 0, h = 0;
        glfwGetFramebufferSize(window_, &w, &h);
        return {w, h};
    }
    void poll_events() override { glfwPollEvents(); }
    MouseState mouse() const override {
        MouseState m;
        glfwGetCursorPos(window_, &m.x, &m.y);
        glfwGetWindowSize(window_, &m.window.width, &m.window.height);
        m.left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
        m.right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
        m.middle = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
        return m;
    }
    bool close_requested() const override { return glfwWindowShouldClose(window_); }
    void swap_buffers() override { glfwSwapBuffers(window_); }
    void make_current() override { glfwMakeContextCurrent(window_); }
    GLFWwindow* window() const { return window_; }
    std::string description() const override { return "GLFW window: " + current_gl_description(); }
    Glx glx() const override { return {glfwGetX11Display(), glfwGetGLXWindow(window_), glfwGetGLXContext(window_)}; }

private:
    static void key_callback(GLFWwindow* w, int key, int, int action, int) {
        if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
        auto* self = static_cast<GlfwContext*>(glfwGetWindowUserPointer(w));
        if (!self->on_key_) return;
        switch (key) {
            case GLFW_KEY_LEFT_BRACKET: self->on_key_(Key::ipd_down); break;
            case GLFW_KEY_RIGHT_BRACKET: self->on_key_(Key::ipd_up); break;
            case GLFW_KEY_MINUS: self->on_key_(Key::convergence_near); break;
            case GLFW_KEY_EQUAL: self->on_key_(Key::convergence_far); break;
            case GLFW_KEY_M: self->on_key_(Key::next_mode); break;
            case GLFW_KEY_A: self->on_key_(Key::auto_parallax); break;
            case GLFW_KEY_F: self->on_key_(Key::next_fog); break;
            case GLFW_KEY_ESCAPE:
            case GLFW_KEY_Q: self->on_key_(Key::quit); break;
            default: break;
        }
    }

    GLFWwindow* window_;
    std::function<void(Key)> on_key_;
    bool stereo_;
};

}  // namespace

bool display_available() {
    const char* d = std::getenv("DISPLAY");
    return d && *d;
}

Result<std::unique_ptr<GlContext>> create_window_context(const WindowOptions& options) {
    if (!display_available()) return Error{"no display: DISPLAY is not set (use --headless)"};
    glfwInitHint(GLFW_JOYSTICK_HAT_BUTTONS, GLFW_FALSE);
    if (!glfwInit()) return Error{"cannot open a window: " + glfw_error()};
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    glfwWindowHint(GLFW_STEREO, options.quad_buffer ? GLFW_TRUE : GLFW_FALSE);
    // A monitor named that is not there is an error; fullscreen takes the monitor's own mode.
    GLFWmonitor* monitor = nullptr;
    if (options.monitor || options.fullscreen) {
        int count = 0;
        GLFWmonitor** monitors = glfwGetMonitors(&count);
        const int index = options.monitor.value_or(0);
        if (index < 0 || index >= count)
            return Error{"cannot open a window on monitor " + std::to_string(index) + ": the display has " +
                         std::to_string(count) + " monitor" + (count == 1 ? "" : "s")};
        monitor = monitors[index];
    }
    GLFWwindow* shared = options.share ? static_cast<const GlfwContext*>(options.share)->window() : nullptr;
    GLFWwindow* w = glfwCreateWindow(options.size.width, options.size.height, options.title.c_str(),
                                     options.fullscreen ? monitor : nullptr, shared);
    if (!w) {
        const std::string why = glfw_error();
        if (!shared) glfwTerminate();
        if (options.quad_buffer)
            return Error{
                "quad-buffer stereo is not available: this display offers no stereo "
                "OpenGL visual (" +
                why + "); use one of: " + stereo::output_mode_list(false)};
        return Error{"cannot open a window: " + why};
    }
    if (!options.fullscreen && (options.position || monitor)) {
        int x = 0, y = 0;
        if (monitor) glfwGetMonitorPos(monitor, &x, &y);
        if (options.position) {
            x += (*options.position)[0];
            y += (*options.position)[1];
        }
        glfwSetWindowPos(w, x, y);
    }
    glfwMakeContextCurrent(w);
    glfwSwapInterval(options.vsync ? 1 : 0);  // without vsync the frame loop paces frames itself
    return std::unique_ptr<GlContext>(std::make_unique<GlfwContext>(w, options.on_key, options.quad_buffer));
}

}  // namespace vergence::runtime
