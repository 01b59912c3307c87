// An OpenXR session on Vergence's OpenGL context (XR_KHR_opengl_enable): the headless EGL
// context through XR_MNDX_egl_enable, or a GLFW window's GLX context through the Xlib
// binding. The runtime's head-mounted display, the session's state machine as the
// specification's "Session Lifecycle" orders it (READY: begin; STOPPING: end; EXITING or
// LOSS_PENDING: over), and its frames: xrWaitFrame's predicted display time, converted to
// CLOCK_MONOTONIC with XR_KHR_convert_timespec_time, and each eye's pose and field of view
// located at that time in the session's base space (STAGE where the runtime has it, else
// LOCAL), with the head and controllers of xr_input.h; a swapchain per view at the runtime's
// recommended size (GL_SRGB8_ALPHA8: the bytes are sRGB-encoded, as Vergence's composed
// frames are), with a depth swapchain where the runtime takes depth, and frames submitted as
// one projection layer of the images drawn, or none.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/result.h"
#include "base/time.h"
#include "runtime/render/gl_context.h"
#include "runtime/xr/xr_input.h"

namespace vergence::runtime::xr {

// One eye as xrLocateViews gave it: its pose in LOCAL (metres) and its field of view (the
// tangents' angles, radians; left and down normally negative).
struct EyeView {
    glm::dvec3 position{0.0};  // in the base space
    glm::dquat orientation{1, 0, 0, 0};
    double angle_left = 0, angle_right = 0, angle_up = 0, angle_down = 0;
};

struct Frame {
    std::int64_t predicted_display_time = 0;  // the runtime's XrTime
    double near_z = 0, far_z = 0;  // the views' clip planes as drawn (a depth layer's range; equal: none)
    std::int64_t predicted_display_period = 0;  // nanoseconds
    Time display_time = 0;  // the same instant on CLOCK_MONOTONIC
    bool should_render = false;
    bool views_valid = false;  // the orientation of every view is known
    std::vector<EyeView> views;
};

class Session {
public:
    // The context must be current on this thread (the frame loop's): the EGL context, or the
    // GLX window's whose handles `glx` holds (GlContext::glx(); all null: EGL).
    static Result<std::unique_ptr<Session>> create(const std::string& application_name, const GlContext::Glx& glx = {});
    ~Session();

    // Handles every event the runtime has queued: a READY session is begun, a STOPPING one
    // ended; EXITING, LOSS_PENDING and an instance about to be lost end it for good.
    Status poll_events();
    bool running() const;  // between xrBeginSession and xrEndSession: run frames
    bool over() const;  // nothing more will come

    Result<Frame> wait_frame();
    Status begin_frame();
    // The image of view `view`'s swapchain to draw this frame into: acquired and waited for;
    // a GL_TEXTURE_2D of the view's size holding sRGB-encoded bytes, and where the runtime
    // takes depth (XR_KHR_composition_layer_depth), the depth swapchain's GL_DEPTH_COMPONENT24
    // texture of the same size (0 otherwise). Release it when drawn.
    struct Image {
        unsigned texture = 0, depth = 0;
        int width = 0, height = 0;
    };
    Result<Image> acquire(std::size_t view);
    Status release(std::size_t view);
    std::size_t view_count() const;
    // View `view`'s swapchain size (the runtime's recommended), width and height.
    std::pair<int, int> view_size(std::size_t view) const;
    // Ends the frame: with every view's image released this frame, one projection layer of
    // them with the frame's views (each with its depth and the frame's near_z and far_z where
    // the runtime takes depth); otherwise no layer (shouldRender false, or nothing drawn).
    Status end_frame(const Frame& frame);
    // The head and the controllers at the frame's predicted display time (after wait_frame).
    Result<InputState> sync_input(const Frame& frame);
    // A haptic pulse on a hand's controller (nothing where none is bound).
    Status pulse(Hand hand, std::int64_t duration_ns, float amplitude);
    // The base space: "stage" or "local".
    const std::string& base_space() const;

    // Asks the runtime to stop the session (Esc, --frames, SIGINT); it then steps down to
    // STOPPING and EXITING through poll_events.
    Status request_exit();

    // The states the session entered, in order, as lower-case names ("ready", "focused").
    const std::vector<std::string>& states() const;
    std::int64_t frames_submitted() const;
    std::string runtime_name() const;
    std::string runtime_version() const;  // "major.minor.patch"

    struct Impl;

private:
    explicit Session(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// The name of a session state as states() gives it.
std::string session_state_name(int state);

}  // namespace vergence::runtime::xr
