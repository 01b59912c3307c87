// The OpenXR display path (runtime/xr/xr_session.h): the runtime paces the frames (wait_frame
// gives xrWaitFrame's predicted display time on CLOCK_MONOTONIC), the views are the runtime's
// eyes at that time (xr_eyes: their poses and asymmetric fields of view through the stereo
// rig's HMD mode, which the client passes in the request), each eye renders into its own
// target at the recommended size, and
// compose writes each into its swapchain image (sRGB-encoded, as the headless frames are) and,
// where the runtime takes depth (XR_KHR_composition_layer_depth), its depth into the depth
// swapchain's; present is xrEndFrame with one projection layer, or none when the runtime says
// not to render.
// The session's end (the runtime's exit, a loss) is close_requested().
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "base/result.h"
#include "runtime/display/display.h"
#include "runtime/render/compositor.h"
#include "runtime/xr/xr_session.h"

namespace vergence::runtime {

struct XrDisplayOptions {
    std::string application_name = "vergence";
    // Keep each frame as the headset got it: frame_image(0) is both eyes side by side, as the
    // headless path composes side-by-side (tests, --save-eyes, replay checks).
    bool capture = false;
    // A desktop mirror: a GLFW window (its GLX context bound through the Xlib binding) that
    // shows both eyes side by side after each frame is submitted; its keys go to on_key, and
    // closing it (Esc) ends the run.
    bool mirror = false;
    std::function<void(Key)> on_key;
};

// Where the runtime's base space sits in Vergence's tracking space: its origin where a viewer
// rests in front of the screen rig, (0, 0, rest_distance_m), and STAGE's floor 1.6 m (a
// standing eye height) below that point, so that a scene made for the screen surrounds a
// headset's user as it faces a monitor's.
glm::dvec3 xr_tracking_offset(const std::string& base_space, double rest_distance_m);
// The eyes of a frame's views (left, right; the centre between them), moved by `offset` into
// tracking space: each view's field of view and its pose relative to the head (the views'
// midpoint, the left view's orientation) made into matrices by the stereo rig's HMD mode.
stereo::EyeViews xr_eyes(std::span<const xr::EyeView> views, const glm::dvec3& offset, double near_m, double far_m);

class XrDisplay final : public Display {
public:
    static Result<std::unique_ptr<XrDisplay>> create(const XrDisplayOptions& options);
    ~XrDisplay() override;

    std::string description() const override;
    bool paced() const override { return true; }
    std::optional<Time> wait_frame() override;
    void begin_frame(Time display_time) override;
    bool should_render() const override { return frame_.should_render && frame_.views_valid; }
    void set_output_mode(stereo::OutputMode) override {}  // a headset shows each eye to its own
    std::span<const View> views(const ViewRequest& request) override;
    void compose() override;
    void finish() override;
    const Image* frame_image(std::size_t) override;
    const Image& view_image(std::size_t i) override;
    void present() override;
    stereo::Extent output_extent(std::size_t) const override;
    bool close_requested() const override {
        return session_->over() || error_.has_value() || context_->close_requested();
    }

    // Ends the session as the specification orders (the run's end: --frames, Esc, SIGINT):
    // xrRequestExitSession, then empty frames and events until EXITING, at most `timeout`.
    void close(Duration timeout);
    // The first error the session met (the run then ends), if any.
    const std::optional<Error>& error() const { return error_; }
    const xr::Session& session() const { return *session_; }
    xr::Session& session() { return *session_; }
    const xr::Frame& frame() const { return frame_; }
    // The last frame's time from xrWaitFrame returning to xrEndFrame returning (steady clock).
    Duration wait_to_end() const { return wait_to_end_; }

private:
    XrDisplay() = default;
    void fail(const Status& s) {
        if (!s && !error_) error_ = s.error();
    }

    std::unique_ptr<GlContext> context_;  // first in, last out: the GL objects below need it
    std::unique_ptr<Compositor> compositor_;
    std::unique_ptr<xr::Session> session_;
    XrDisplayOptions options_;
    std::vector<std::unique_ptr<RenderTarget>> targets_;  // each eye's, linear with depth
    std::unique_ptr<RenderTarget> scratch_;  // view_image's sRGB copy
    std::unique_ptr<RenderTarget> captured_;  // frame_image's, both eyes
    Image frame_image_;
    std::vector<GLuint> compose_fbos_;  // per view: the acquired swapchain image is attached
    std::vector<GLuint> depth_fbos_;  // per view: the acquired depth image is attached
    std::vector<View> views_;
    Image view_image_;
    xr::Frame frame_;
    Time waited_ = 0;  // when xrWaitFrame returned
    Duration wait_to_end_ = 0;
    std::optional<Error> error_;
};

}  // namespace vergence::runtime
