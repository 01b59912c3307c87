// Where OpenGL 3.3 core contexts come from: EGL on Mesa's surfaceless platform (no display
// server) or a GLFW window. The renderer is the same for both.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "base/result.h"
#include "stereo/output_mode.h"

namespace vergence::runtime {

// The mouse over a window as of the last poll_events: the cursor in window pixels (x right,
// y down, from the top-left corner), the window's size in the same pixels, the buttons.
struct MouseState {
    double x = 0, y = 0;
    stereo::Extent window{};
    bool left = false, right = false, middle = false;
};

class GlContext {
public:
    virtual ~GlContext() = default;
    virtual bool has_window() const = 0;
    // The window's default framebuffer (0 without a window).
    virtual stereo::Extent framebuffer_extent() const { return {}; }
    virtual bool has_stereo_buffers() const { return false; }
    virtual void poll_events() {}
    virtual MouseState mouse() const { return {}; }
    virtual bool close_requested() const { return false; }
    virtual void swap_buffers() {}
    // Makes this context current on the calling thread (a multi-window display renders in its
    // first window's context and presents in each window's own).
    virtual void make_current() {}
    // "EGL surfaceless: llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6"
    virtual std::string description() const = 0;
    // A GLX window's X display (Display*), its GLX drawable and context (GLXContext), for
    // OpenXR's Xlib binding; all null for an EGL context.
    struct Glx {
        void* display = nullptr;
        unsigned long drawable = 0;
        void* context = nullptr;
    };
    virtual Glx glx() const { return {}; }
};

// A context with no window: render into framebuffer objects only.
Result<std::unique_ptr<GlContext>> create_headless_context();

// Keys the runtime reacts to in a window (GLFW key codes are mapped onto these).
enum class Key { ipd_down, ipd_up, convergence_near, convergence_far, next_mode, auto_parallax, next_fog, quit };

struct WindowOptions {
    stereo::Extent size{960, 540};
    std::string title = "Vergence";
    bool quad_buffer = false;  // ask for a stereo (GL_BACK_LEFT/RIGHT) visual
    std::function<void(Key)> on_key;
    std::optional<std::array<int, 2>> position;  // the window's top-left corner, screen pixels
    std::optional<int> monitor;  // the monitor it opens on (GLFW's order; 0 the primary)
    bool fullscreen = false;  // fullscreen on that monitor (the primary when none is named)
    const GlContext* share = nullptr;  // a window context whose objects (textures) it shares
    bool vsync = false;  // swap interval 1: swaps wait for the vertical blank
};

// True when a display server is reachable ($DISPLAY set).
bool display_available();
Result<std::unique_ptr<GlContext>> create_window_context(const WindowOptions& options);

// Renderer, version and profile strings of the current context.
std::string current_gl_description();

}  // namespace vergence::runtime
