// A display path: where the frames go. The frame loop's client drives one the same way for
// every output: it begins a frame with the frame's predicted display time, asks for the views
// to render (each an eye's pose and projection with the target to render it into), renders
// them, and submits: compose, finish, read back what is kept, present. Implementations here:
// headless (an EGL surfaceless context, frames read back to images; headless_display.h), a
// window (GLFW; window_display.h), and OpenXR (xr_display.h), which paces the loop:
// xrWaitFrame's predicted display time is the frame's (runtime/frame_loop.h), the views are
// the runtime's, present is xrEndFrame; and multi-screen (multi_screen_display.h), several
// screens (a CAVE's walls) each with its own eyes from the one head pose (ViewRequest::screens),
// output mode and image folder or window; each view says its screen.
// A view carries a pose, never a device: runtime/ knows no devices/.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/clock.h"
#include "runtime/render/gl_context.h"
#include "runtime/render/image.h"
#include "runtime/render/render_target.h"
#include "stereo/output_mode.h"
#include "stereo/rig.h"

namespace vergence::runtime {

// One view to render this frame: where the eye is and how it sees (the stereo rig's matrices,
// or a runtime's), and the framebuffer to render it into.
struct View {
    stereo::Eye eye;  // position (tracking metres), view, projection, frustum
    RenderTarget* target = nullptr;  // owned by the display, valid until the next views()
    std::size_t screen = 0;  // which of the display's screens (outputs) the view is for
    // Single-pass stereo: this eye's layer of a layered target (RenderTarget::layered) that the
    // view after it (layer 1) shares, both drawn in one pass; -1: a target of its own.
    int layer = -1;
};

// What a frame's views are made from: the head pose latched at the frame's display time
// (tracking space, metres) and the eyes the application's stereo rig made of it (its screen).
struct ViewRequest {
    glm::dvec3 head_position{0.0};
    glm::dquat head_orientation{1, 0, 0, 0};
    const stereo::EyeViews& eyes;
    // A multi-screen display's: each of its screens' eyes, in its order (empty elsewhere).
    std::span<const stereo::EyeViews> screens{};
};

class Display {
public:
    virtual ~Display() = default;

    // What draws: "EGL surfaceless: llvmpipe ..." or "GLFW window: ..." (stats.json's context).
    virtual std::string description() const = 0;
    // Whether a frame's two eyes are drawn in one pass (views with layers 0 and 1).
    virtual bool single_pass() const { return false; }
    // A display that paces the frames itself (OpenXR's xrWaitFrame; paced() true) waits for
    // the next one and gives its predicted display time, or nullopt when no more will come;
    // where the frame loop's clock paces (headless, a window) paced() is false.
    virtual bool paced() const { return false; }
    virtual std::optional<Time> wait_frame() { return std::nullopt; }
    // The frame to be seen at display_time begins (a window takes its input events here).
    virtual void begin_frame(Time display_time) = 0;
    // Whether this frame is drawn at all (OpenXR's shouldRender); false: no views are asked
    // for and the submission is empty.
    virtual bool should_render() const { return true; }
    // The stereo output mode of the frames from now on (stereo/output_mode.h): which eyes are
    // rendered and how they are composed.
    virtual void set_output_mode(stereo::OutputMode mode) = 0;
    // The views to render this frame, in the order to render them.
    virtual std::span<const View> views(const ViewRequest& request) = 0;
    // After the views are rendered: composes them into the output and hands it to the GPU.
    virtual void compose() = 0;
    // Waits until the GPU has finished the frame (glFinish): the end of the frame's GPU time.
    virtual void finish() = 0;
    // The screens (outputs) the display drives: one for headless and a window, one per wall
    // of a multi-screen display; a screen's name names its image folder ("" for the one).
    virtual std::size_t screen_count() const { return 1; }
    virtual std::string screen_name(std::size_t screen) const { return screen == 0 ? "" : std::to_string(screen); }
    // A screen's composed frame read back (RGBA8, sRGB bytes, top row first), or nullptr where
    // the frame is not read (a window without capture). Reused from frame to frame.
    virtual const Image* frame_image(std::size_t screen) = 0;
    // View i of this frame as an image (RGBA8 sRGB, the eye's size). Reused.
    virtual const Image& view_image(std::size_t i) = 0;
    // Shows the frame: a window swaps its buffers.
    virtual void present() = 0;

    // A screen's output size in pixels: a window's framebuffer, or the composed frame.
    virtual stereo::Extent output_extent(std::size_t screen) const = 0;
    // A window's: whether there is one, its mouse as of begin_frame, and whether it was asked
    // to close.
    virtual bool has_window() const { return false; }
    virtual MouseState mouse() const { return {}; }
    virtual bool close_requested() const { return false; }
};

}  // namespace vergence::runtime
